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

/* strdup that returns NULL on NULL. */
char *dyn_strdup(const char *s);

/* Atomic output (no half-written files): open a temporary file next to `path`; on
 * dyn_atomic_commit, fflush/fsync/close and rename over path; dyn_atomic_abort removes it. */
typedef struct dyn_atomic_file {
  FILE *fp;
  char tmp_path[4096];
  char path[4096];
} dyn_atomic_file;
dyn_status dyn_atomic_open(dyn_atomic_file *af, const char *path, dyn_error *err);
dyn_status dyn_atomic_commit(dyn_atomic_file *af, dyn_error *err);
void dyn_atomic_abort(dyn_atomic_file *af);

/* Locale-independent strtod (the C locale's '.'), for every number we parse. */
double dyn_strtod(const char *s, char **end);

#ifdef __cplusplus
}
#endif

#endif
