/* cmd_geometry.c -- 'dynsim geometry' (not implemented yet: exits 4 and says so). */
#include "cli.h"

int cmd_geometry(int argc, char **argv) {
  (void)argc;
  (void)argv;
  cli_errorf("'geometry' is not implemented yet");
  return EXIT_INTERNAL;
}
