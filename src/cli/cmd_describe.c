/* cmd_describe.c -- 'dynsim describe' (not implemented yet: exits 4 and says so). */
#include "cli.h"

int cmd_describe(int argc, char **argv) {
  (void)argc;
  (void)argv;
  cli_errorf("'describe' is not implemented yet");
  return EXIT_INTERNAL;
}
