/* main.c -- dynsim CLI entry: version check, global options, subcommand dispatch. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"

typedef struct command {
  const char *name;
  int (*fn)(int argc, char **argv);
  const char *summary;
} command;

static const command commands[] = {
    {"run", cmd_run, "run PARAMS: inverse or forward simulation as the params file says"},
    {"check", cmd_check, "check FILE...: parse .jnt .msl .mot .ktx params files, one line each"},
    {"describe", cmd_describe, "describe JNT [MSL] [--json]: model summary"},
    {"geometry", cmd_geometry, "geometry JNT MSL --at q=deg,...: muscle lengths, moment arms"},
    {"optimize", cmd_optimize, "optimize PARAMS --target MOT: find excitations for a motion"},
    {"sensitivity", cmd_sensitivity, "sensitivity PARAMS: joint moments under perturbed kinematics"},
    {"plot", cmd_plot, "plot FILE... [-o out.png|svg|pdf]: plot columns against time"},
    {"animate", cmd_animate, "animate JNT MSL MOT -o kick.gif: render the motion"},
    {"view", cmd_view, "view JNT MSL MOT: live playback in the Simbody visualizer"},
};
static const int ncommand = (int)(sizeof commands / sizeof commands[0]);

int cli_exit_code(dyn_status st) {
  switch (st) {
    case DYN_OK: return EXIT_OK;
    case DYN_ERR_BAD_ARG: return EXIT_USAGE;
    case DYN_ERR_STEP:
    case DYN_ERR_CALLBACK: return EXIT_SIM;
    case DYN_ERR_INTERNAL:
    case DYN_ERR_NOMEM: return EXIT_INTERNAL;
    default: return EXIT_INPUT;
  }
}

void cli_print_error(const dyn_error *err) {
  if (err->file[0] && err->line > 0) {
    fprintf(stderr, "dynsim: %s:%d: %s\n", err->file, err->line, err->message);
  } else if (err->file[0]) {
    fprintf(stderr, "dynsim: %s: %s\n", err->file, err->message);
  } else {
    fprintf(stderr, "dynsim: %s\n", err->message[0] ? err->message : dyn_status_string(err->code));
  }
}

void cli_errorf(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("dynsim: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

static void usage(FILE *out) {
  fprintf(out,
          "usage: dynsim <command> [options]\n"
          "       dynsim --help | --version\n\n"
          "Muscle-driven simulation of SIMM models (the kicking lab) over Simbody.\n"
          "Files use SIMM units (degrees); the C API uses SI (radians).\n\n"
          "commands:\n");
  for (int i = 0; i < ncommand; i++) fprintf(out, "  %-12s %s\n", commands[i].name, commands[i].summary);
  fprintf(out,
          "\n'dynsim <command> --help' describes each command.\n\n"
          "exit codes: 0 ok, 1 usage error, 2 input error (file:line in the message),\n"
          "            3 simulation failure, 4 internal error.\n");
}

int main(int argc, char **argv) {
  /* header and library must match (A12) */
  if (dyn_version_number() != DYN_VERSION_NUMBER) {
    fprintf(stderr, "dynsim: library version %s does not match header version %s\n",
            dyn_version_string(), DYN_VERSION_STRING);
    return EXIT_INTERNAL;
  }
  if (argc < 2) {
    usage(stderr);
    return EXIT_USAGE;
  }
  if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
    usage(stdout);
    return EXIT_OK;
  }
  if (!strcmp(argv[1], "--version")) {
    printf("dynsim %s (library %s, header %s)\n", DYN_VERSION_STRING, dyn_version_string(),
           DYN_VERSION_STRING);
    return EXIT_OK;
  }
  for (int i = 0; i < ncommand; i++) {
    if (!strcmp(argv[1], commands[i].name)) return commands[i].fn(argc - 1, argv + 1);
  }
  cli_errorf("unknown command '%s' (see dynsim --help)", argv[1]);
  return EXIT_USAGE;
}
