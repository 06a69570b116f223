/* cmd_run.c -- 'dynsim run' (not implemented yet: exits 4 and says so). */
#include "cli.h"

int cmd_run(int argc, char **argv) {
  (void)argc;
  (void)argv;
  cli_errorf("'run' is not implemented yet");
  return EXIT_INTERNAL;
}
