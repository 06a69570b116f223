/* cmd_view.c -- 'dynsim view' (not implemented yet: exits 4 and says so). */
#include "cli.h"

int cmd_view(int argc, char **argv) {
  (void)argc;
  (void)argv;
  cli_errorf("'view' is not implemented yet");
  return EXIT_INTERNAL;
}
