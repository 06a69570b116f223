/* dyn_internal.h -- cross-file internals of the C core (never installed). */
#ifndef DYN_INTERNAL_H
#define DYN_INTERNAL_H

#include <stdarg.h>
#include <stdio.h>

#include "dynsim.h"

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define DYN_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define DYN_PRINTF(a, b)
#endif

/* Fill err (Nullable) and return code. file Nullable, line 0 if unknown. */
dyn_status dyn_error_set(dyn_error *err, dyn_status code, const char *file, int line,
                         const char *fmt, ...) DYN_PRINTF(5, 6);
dyn_status dyn_error_vset(dyn_error *err, dyn_status code, const char *file, int line,
                          const char *fmt, va_list ap);

/* Copy an error detail into a Nullable out-parameter: every place that hands a stored error
 * (a sim's, a worker's) to the caller goes through this. dst NULL: no-op; src NULL: clears. */
void dyn_error_copy(dyn_error *dst, const dyn_error *src);

/* The one-line reason inside a multibody-engine exception's text what (Nullable): Simbody's
 * "SimTK Exception thrown at ... / Error detected by method: reason" gives "reason", other text
 * its first line; into buf (n chars), returned (engine.c). */
const char *dyn_engine_reason(const char *what, char *buf, size_t n);

/* strdup that returns NULL on NULL. */
char *dyn_strdup(const char *s);

/* Atomic output (no half-written files): open a temporary file next to `path`; on
 * dyn_atomic_commit, fflush/close and rename over path (or, inside a dyn_output_batch, leave
 * the rename to dyn_output_batch_end); dyn_atomic_abort removes it. A character device
 * (/dev/null) is written directly, "-" is standard output, and any other file that is not a
 * regular file is refused. Temporaries are removed by dyn_output_remove_temporaries. */
typedef struct dyn_atomic_file {
  FILE *fp;
  char tmp_path[4096];
  char path[4096];
  int slot;   /* signal-cleanup registry slot, or -1 */
  int direct; /* 0 temporary + rename, 1 device written directly, 2 stdout */
} dyn_atomic_file;
/* NULL when path may be an output (absent, regular, character device, "-"), else what it is
 * ("a directory", "a FIFO", ...). */
const char *dyn_output_kind(const char *path);
dyn_status dyn_atomic_open(dyn_atomic_file *af, const char *path, dyn_error *err);
dyn_status dyn_atomic_commit(dyn_atomic_file *af, dyn_error *err);
void dyn_atomic_abort(dyn_atomic_file *af);

/* Locale-independent strtod (the C locale's '.'), for every number we parse. */
double dyn_strtod(const char *s, char **end);
/* The one number grammar of the five readers: 1 and *v if the whole token is a decimal number
 * ([+-] digits [. digits] [e [+-] digits], a leading or trailing '.' allowed), else 0. No hex
 * floats, inf or nan. *v may be +-inf on overflow (callers require finite values). */
int dyn_parse_number(const char *tok, double *v);

#ifdef __cplusplus
}
#endif

#endif
