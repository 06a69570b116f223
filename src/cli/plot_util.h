/* plot_util.h -- presentation helpers shared by 'dynsim plot', 'animate' and 'view' (CLI level,
 * not part of the library): result tables from .mot / .ktx files, column unit classes from the
 * column names the run tools write, subprocesses (gnuplot, ffmpeg) and atomic output files.
 * POSIX only (fork/exec, rename). */
#ifndef DYN_CLI_PLOT_UTIL_H
#define DYN_CLI_PLOT_UTIL_H

#include <stdio.h>

#include "dynsim.h"

/* A result file as columns against time, values in file units (deg, N m, N, ...). */
typedef struct plot_table {
  const char *path;    /* as given, not owned */
  char *label;         /* basename without extension, owned (legend "label:column") */
  int ncol, nrow;
  char **names;        /* (ncol) owned */
  double *data;        /* (nrow x ncol) row-major, owned */
  int itime;           /* index of the "time" column */
  int in_degrees;      /* 0 if the header said inDegrees=no (angles then in rad) */
} plot_table;

/* Read FILE.mot or FILE.ktx (by extension; anything else is read as .mot). Returns DYN_OK or
 * the reader's status with err filled; DYN_ERR_DATA if there is no "time" column or no row. */
dyn_status plot_table_read(const char *path, plot_table *t, dyn_error *err);
void plot_table_free(plot_table *t);
/* -1 if absent, -2 if the name repeats; name#k is the k-th column of that name */
int plot_table_find(const plot_table *t, const char *name);

/* Unit classes of result columns, decided from the name (see plot_unit_of). */
typedef enum plot_unit {
  PU_TIME = 0, PU_ANGLE, PU_ANGVEL, PU_ANGACC, PU_TORQUE, PU_FORCE, PU_ACTIVATION, PU_LENGTH,
  PU_SPEED, PU_OTHER, PU_NUNIT
} plot_unit;

/* Unit class of column icol of t. */
plot_unit plot_unit_of(const plot_table *t, int icol);
/* Axis unit text, e.g. "deg", "N m", "deg/s^2", "-" (dimensionless); rad-based when
 * in_degrees is 0. */
const char *plot_unit_text(plot_unit u, int in_degrees);
/* Axis quantity text, e.g. "joint angle", "joint moment", "force". */
const char *plot_unit_quantity(plot_unit u);

/* Full path of an executable found on PATH, written into buf; 0 if not found. */
int cli_find_program(const char *name, char *buf, size_t n);
/* Run argv[0] (a path) with argv, stdout to /dev/null unless keep_stdout, stderr to stderr;
 * wait. Returns the exit status, or -1 if it could not be started or was killed. */
int cli_run_program(char *const argv[], int keep_stdout);
/* Start argv with a pipe to its stdin; *pid gets the child. Returns the write end or NULL. */
FILE *cli_popen_write(char *const argv[], int *pid);
/* Close the pipe of cli_popen_write and wait; returns the exit status or -1. */
int cli_pclose_wait(FILE *f, int pid);

/* Atomic output: a fresh temporary file next to `out` whose name keeps out's extension
 * (so that gnuplot and ffmpeg see the format), created empty with O_EXCL. Returns 0 and writes
 * its name into tmp, or -1 (errno set). */
int cli_tmp_output(const char *out, char *tmp, size_t n);
/* rename(tmp, out) (a character device out, e.g. /dev/null, gets a copy instead; its
 * temporary lives in TMPDIR); on failure unlink tmp. Returns 0 or -1 (errno set). */
int cli_commit_output(const char *tmp, const char *out);
/* unlink a temporary of cli_tmp_output that will not be committed */
void cli_discard_output(const char *tmp);
/* unlink every live temporary of cli_tmp_output (async-signal-safe; for the signal handler) */
void cli_remove_temporaries(void);
/* 0 if the file of a finished plot or animation looks complete for its extension (png: ends
 * with the IEND chunk, svg: with </svg>, pdf: %%EOF, gif: the trailer byte; others: not
 * empty), -1 otherwise */
int cli_output_complete(const char *path, const char *ext);
/* Make a PDF reproducible: its /CreationDate and /ModDate become a fixed date, in place.
 * Returns 0, or -1 if the file could not be rewritten. */
int cli_pdf_fixed_dates(const char *path);
/* 1 if a and b name the same existing file (device + inode), else 0. */
int cli_same_file(const char *a, const char *b);
/* Lower-case extension of path without the dot ("" if none), in buf. */
const char *cli_extension(const char *path, char *buf, size_t n);

#endif
