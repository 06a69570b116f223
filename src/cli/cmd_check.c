/* cmd_check.c -- 'dynsim check' (not implemented yet: exits 4 and says so). */
#include "cli.h"

int cmd_check(int argc, char **argv) {
  (void)argc;
  (void)argv;
  cli_errorf("'check' is not implemented yet");
  return EXIT_INTERNAL;
}
