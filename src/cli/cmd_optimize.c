/* cmd_optimize.c -- 'dynsim optimize' (not implemented yet: exits 4 and says so). */
#include "cli.h"

int cmd_optimize(int argc, char **argv) {
  (void)argc;
  (void)argv;
  cli_errorf("'optimize' is not implemented yet");
  return EXIT_INTERNAL;
}
