/* main.c -- dynsim CLI entry: version check, global options, subcommand dispatch. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "plot_util.h"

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
    /* the CLI checks its own arguments (exit 1) before calling the library, so a library
       DYN_ERR_BAD_ARG is about what the inputs asked for (an output that is an input, a
       value a params file gave): an input error */
    case DYN_ERR_BAD_ARG: return EXIT_INPUT;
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
          "\n'dynsim <command> --help' describes each command.\n"
          "Every command takes --strict: each warning about a file it reads (printed as\n"
          "'dynsim: warning: file:line: text' otherwise) is an error, exit 2.\n\n"
          "exit codes: 0 ok, 1 usage error, 2 input error (file:line in the message),\n"
          "            3 simulation failure, 4 internal error.\n");
}

int cli_guard_output(const char *out, const char *params, const char *const *inputs,
                     int ninputs) {
  const char *all[16];
  int n = 0;
  for (int i = 0; i < ninputs && n < 12; i++) all[n++] = inputs[i];
  dyn_params p;
  dyn_error err;
  int have_params = params && dyn_params_read(params, &p, &err) == DYN_OK;
  if (params) all[n++] = params;
  if (have_params) {
    all[n++] = p.joint_file;
    all[n++] = p.muscle_file;
    all[n++] = p.kinetics_file;
  }
  dyn_status st = dyn_output_check(out, all, n, &err);
  if (have_params) dyn_params_free(&p);
  if (st != DYN_OK) {
    cli_print_error(&err);
    return cli_exit_code(st);
  }
  return EXIT_OK;
}

int cli_strict = 0;

void cli_print_warning(const char *file, int line, const char *text) {
  char where[600];
  if (line > 0) snprintf(where, sizeof where, "%s:%d", file, line);
  else snprintf(where, sizeof where, "%s", file);
  if (cli_strict) fprintf(stderr, "dynsim: %s: %s (warning; an error under --strict)\n", where, text);
  else fprintf(stderr, "dynsim: warning: %s: %s\n", where, text);
}

int cli_print_model_warnings(const dyn_model *m) {
  const int n = dyn_model_warning_count(m);
  fflush(stdout);
  for (int i = 0; i < n; i++) {
    const char *file = "", *text = "";
    int line = 0;
    if (dyn_model_warning(m, i, &file, &line, &text) != DYN_OK) continue;
    cli_print_warning(file, line, text);
  }
  return n;
}

int cli_model_warnings(const dyn_model *m) {
  return cli_print_model_warnings(m) > 0 && cli_strict ? EXIT_INPUT : EXIT_OK;
}

int cli_strict_params(const char *params) {
  if (!cli_strict || !params) return EXIT_OK;
  dyn_params p;
  dyn_error err;
  if (dyn_params_read(params, &p, &err) != DYN_OK) return EXIT_OK;
  int n = 0;
  for (int i = 0; i < p.nwarning; i++) {
    cli_print_warning(p.warning_list[i].file, p.warning_list[i].line, p.warning_list[i].text);
    n++;
  }
  if (p.joint_file) {
    dyn_model *m = dyn_model_load(p.joint_file, p.muscle_file, &err);
    if (m) n += cli_print_model_warnings(m);
    dyn_model_destroy(m);
  }
  if (p.kinetics_file) {
    /* the reader's own warnings (rows, frames); segment names do not change them */
    dyn_motion mot;
    dyn_ktx k;
    const char *dot = strrchr(p.kinetics_file, '.');
    if (dot && (!strcmp(dot, ".mot") || !strcmp(dot, ".sto"))) {
      if (dyn_motion_read(p.kinetics_file, &mot, &err) == DYN_OK) {
        for (int i = 0; i < mot.nwarning; i++, n++) {
          cli_print_warning(mot.warning_list[i].file, mot.warning_list[i].line,
                            mot.warning_list[i].text);
        }
        dyn_motion_free(&mot);
      }
    } else if (dyn_ktx_read(p.kinetics_file, NULL, 0, &k, &err) == DYN_OK) {
      for (int i = 0; i < k.nwarning; i++, n++) {
        cli_print_warning(k.warning_list[i].file, k.warning_list[i].line, k.warning_list[i].text);
      }
      dyn_ktx_free(&k);
    }
  }
  dyn_params_free(&p);
  if (n > 0) {
    cli_errorf("--strict: %d warning%s counted as error%s", n, n == 1 ? "" : "s", n == 1 ? "" : "s");
    return EXIT_INPUT;
  }
  return EXIT_OK;
}

/* SIGINT, SIGTERM, SIGHUP, SIGPIPE: remove every temporary output, exit 128+n (no partial
 * file is ever left behind, nothing complete is replaced) */
static void on_signal(int sig) {
  dyn_output_remove_temporaries();
  cli_remove_temporaries();
  _exit(128 + sig);
}

static void install_signal_handlers(void) {
  const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE};
  for (int i = 0; i < 4; i++) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(sigs[i], &sa, NULL);
  }
}

/* a command's stdout must have reached its destination (describe --json > /dev/full) */
static int finish_stdout(int rc) {
  int bad = fflush(stdout) != 0 || ferror(stdout);
  int e = errno;
  if (fclose(stdout) != 0 && !bad) bad = 1, e = errno;
  if (bad) {
    cli_errorf("cannot write standard output: %s", strerror(e));
    return rc == EXIT_OK ? EXIT_INPUT : rc;
  }
  return rc;
}

int main(int argc, char **argv) {
  install_signal_handlers();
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
    return finish_stdout(EXIT_OK);
  }
  if (!strcmp(argv[1], "--version")) {
    printf("dynsim %s (library %s, header %s)\n", DYN_VERSION_STRING, dyn_version_string(),
           DYN_VERSION_STRING);
    return finish_stdout(EXIT_OK);
  }
  for (int i = 0; i < ncommand; i++) {
    if (!strcmp(argv[1], commands[i].name)) {
      /* --strict is common to every subcommand: taken out here, anywhere after the name */
      int n = 2;
      for (int k = 2; k < argc; k++) {
        if (!strcmp(argv[k], "--")) {
          while (k < argc) argv[n++] = argv[k++];
          break;
        }
        if (!strcmp(argv[k], "--strict")) cli_strict = 1;
        else argv[n++] = argv[k];
      }
      argv[n] = NULL;
      argc = n;
      return finish_stdout(commands[i].fn(argc - 1, argv + 1));
    }
  }
  cli_errorf("unknown command '%s' (see dynsim --help)", argv[1]);
  return EXIT_USAGE;
}
