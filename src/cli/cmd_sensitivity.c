/* cmd_sensitivity.c -- 'dynsim sensitivity' (not implemented yet: exits 4 and says so). */
#include "cli.h"

int cmd_sensitivity(int argc, char **argv) {
  (void)argc;
  (void)argv;
  cli_errorf("'sensitivity' is not implemented yet");
  return EXIT_INTERNAL;
}
