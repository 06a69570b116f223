/* cmd_plot.c -- 'dynsim plot' (not implemented yet: exits 4 and says so). */
#include "cli.h"

int cmd_plot(int argc, char **argv) {
  (void)argc;
  (void)argv;
  cli_errorf("'plot' is not implemented yet");
  return EXIT_INTERNAL;
}
