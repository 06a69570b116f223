/* cli.h -- the dynsim command-line tool: one file per subcommand (src/cli/cmd_*.c).
 * The CLI only parses argv, calls the library, writes outputs and maps statuses to exit codes
 * (STYLE C1/C2). It includes only the public headers c_api/dynsim*.h. */
#ifndef DYN_CLI_H
#define DYN_CLI_H

#include "dynsim.h"
#include "dynsim_io.h"

/* exit codes (C2) */
enum { EXIT_OK = 0, EXIT_USAGE = 1, EXIT_INPUT = 2, EXIT_SIM = 3, EXIT_INTERNAL = 4 };

/* Map a library status to the documented exit code. */
int cli_exit_code(dyn_status st);
/* Print "dynsim: file:line: message" (or without file/line) to stderr. */
void cli_print_error(const dyn_error *err);
/* Print "dynsim: <fmt>" to stderr. */
void cli_errorf(const char *fmt, ...);

/* The one output guard of the CLI (dynsim_io.h dyn_output_check): EXIT_OK if `out` may be
 * written, else the refusal is printed and its exit code (2) returned. Inputs: the ninputs
 * files, plus params (Nullable) and the joint, muscle and kinetics files it names. */
int cli_guard_output(const char *out, const char *params, const char *const *inputs,
                     int ninputs);

/* Print every warning of the model's files as "dynsim: warning: file:line: text" on stderr;
 * returns how many. */
int cli_print_model_warnings(const dyn_model *m);

/* --strict (any position after the subcommand; main.c removes it from argv): every warning of
 * the files a command reads is an error, exit 2. */
extern int cli_strict;
/* One warning on stderr: "dynsim: warning: file:line: text", or under --strict
 * "dynsim: file:line: text (warning; an error under --strict)". */
void cli_print_warning(const char *file, int line, const char *text);
/* The model's warnings (cli_print_model_warnings); EXIT_INPUT under --strict when there are any,
 * else EXIT_OK. */
int cli_model_warnings(const dyn_model *m);
/* Under --strict: load the params file's model (joint and muscle file) and kinetics file and
 * print their warnings; EXIT_INPUT when there are any. EXIT_OK without --strict (nothing is
 * read) or when the files cannot be read (the command itself then reports that). */
int cli_strict_params(const char *params);

/* JSON output helpers (cli_json.c): a string literal (escaped), a number (%.10g; non-finite
 * values become null, JSON has no NaN) */
void cli_json_str(const char *s);
void cli_json_num(double v);

/* subcommands: argv[0] is the subcommand name */
int cmd_run(int argc, char **argv);
int cmd_check(int argc, char **argv);
int cmd_describe(int argc, char **argv);
int cmd_geometry(int argc, char **argv);
int cmd_optimize(int argc, char **argv);
int cmd_sensitivity(int argc, char **argv);
int cmd_plot(int argc, char **argv);
int cmd_animate(int argc, char **argv);
int cmd_view(int argc, char **argv);

#endif
