/* cmd_animate.c -- 'dynsim animate' (not implemented yet: exits 4 and says so). */
#include "cli.h"

int cmd_animate(int argc, char **argv) {
  (void)argc;
  (void)argv;
  cli_errorf("'animate' is not implemented yet");
  return EXIT_INTERNAL;
}
