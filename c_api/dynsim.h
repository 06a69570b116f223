/* dynsim.h -- the public C API of dynsim: status codes, errors, version, models, simulations.
 *
 * dynsim simulates muscle-driven SIMM models (flagship: the 2-DOF kicking leg) over Simbody.
 * C99, no Simbody or C++ types. SI units everywhere (m, kg, s, N, N*m, rad); degrees exist
 * only in files (see dynsim_io.h).
 *
 * Thread safety: a dyn_model is immutable after dyn_model_load and may be read from any number
 * of threads at once. A dyn_sim is used by one thread at a time; different sims of one model
 * may run concurrently (each owns its own Simbody System). tests/unit/thread_test.c backs this.
 */
#ifndef DYNSIM_H
#define DYNSIM_H

#include <stddef.h>

/* DYN_API marks every function of the public API: the library is built with hidden symbol
 * visibility and exports exactly the functions declared with it. For users it changes nothing. */
#if defined(_WIN32)
#define DYN_API
#elif defined(__GNUC__) || defined(__clang__)
#define DYN_API __attribute__((visibility("default")))
#else
#define DYN_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------- */
/* version                                                                                   */

#define DYN_VERSION_MAJOR 0
#define DYN_VERSION_MINOR 1
#define DYN_VERSION_PATCH 0
#define DYN_VERSION_NUMBER (DYN_VERSION_MAJOR * 10000 + DYN_VERSION_MINOR * 100 + DYN_VERSION_PATCH)
#define DYN_VERSION_STRING "0.1.0"

/* Version number of the library actually linked (compare with DYN_VERSION_NUMBER). */
DYN_API int dyn_version_number(void);
/* Version string of the library actually linked, e.g. "0.1.0". Static storage. */
DYN_API const char *dyn_version_string(void);

/* ---------------------------------------------------------------------------------------- */
/* status codes: listed once; published values are never renumbered                         */

#define DYN_STATUS_LIST(X)                                                                   \
  X(DYN_OK, 0, "success")                                                                    \
  X(DYN_ERR_IO, 1, "a file could not be opened, read or written")                            \
  X(DYN_ERR_PARSE, 2, "malformed input: an unexpected or missing token")                     \
  X(DYN_ERR_VALUE, 3, "a number is malformed, not finite or out of its allowed range")       \
  X(DYN_ERR_UNDEFINED, 4, "a reference to a name that is not defined")                       \
  X(DYN_ERR_DUPLICATE, 5, "a name is defined twice")                                         \
  X(DYN_ERR_MISSING, 6, "a required keyword or value is missing")                            \
  X(DYN_ERR_UNSUPPORTED, 7, "a feature of the format that dynsim does not support")          \
  X(DYN_ERR_BAD_ARG, 8, "an invalid argument was passed to a function")                      \
  X(DYN_ERR_MODEL, 9, "the model is invalid or cannot be assembled")                         \
  X(DYN_ERR_STEP, 10, "the simulation failed (integrator failure or range violation)")      \
  X(DYN_ERR_CALLBACK, 11, "a user callback returned non-zero")                               \
  X(DYN_ERR_NOMEM, 12, "out of memory")                                                      \
  X(DYN_ERR_INTERNAL, 13, "internal error (a bug in dynsim)")                                \
  X(DYN_ERR_LIMIT, 14, "the input exceeds a built-in limit")                                 \
  X(DYN_ERR_DATA, 15, "bad data: column count, time axis or values")                         \
  X(DYN_ERR_PREPROC, 16, "preprocessor error (#if/#include/#define/{expr})")

typedef enum dyn_status {
#define DYN_STATUS_ENUM_(name, value, text) name = value,
  DYN_STATUS_LIST(DYN_STATUS_ENUM_)
#undef DYN_STATUS_ENUM_
} dyn_status;

/* The sentence for a status code; "unknown status" for values not in the list. Static. */
DYN_API const char *dyn_status_string(dyn_status code);
/* The enum name of a status code, e.g. "DYN_ERR_PARSE". Static. */
DYN_API const char *dyn_status_name(dyn_status code);

/* Error detail: where and why. Filled by constructors (Nullable out-parameter) and kept on
 * handles for methods. file is "" and line 0 when they do not apply. */
typedef struct dyn_error {
  dyn_status code;    /* DYN_OK when there is no error */
  char file[512];     /* input file the error is about, or "" */
  int line;           /* 1-based line in that file, or 0 */
  char message[1024]; /* what was expected and what was found */
} dyn_error;

/* Clear an error to DYN_OK. Nullable: err. */
DYN_API void dyn_error_clear(dyn_error *err);

/* Warning counters (A11): recoverable oddities counted per handle. */
typedef enum dyn_warning {
  DYN_WARN_UNKNOWN_KEYWORD = 0, /* a keyword skipped while reading */
  DYN_WARN_ROUNDED_BRACE,       /* a {expr} result changed > 1 % by SIMM's 6-decimal rounding */
  DYN_WARN_EXCITATION_CLAMP,    /* an excitation outside [0, 1] was clamped */
  DYN_WARN_PATH_SWITCH,         /* a conditional path point switched on or off */
  DYN_WARN_FIBER_CLAMP,         /* a fiber length was clamped to its minimum */
  DYN_WARN_EXTRAPOLATION,       /* reserved, never counted so far: a function evaluated
                                   outside its knots (kept so later values keep their numbers) */
  DYN_WARN_EQUILIBRIUM_FALLBACK, /* a muscle's initial equilibrium had no clean root under the
                                   chosen rule (dyn_sim_def.equilibrium); the other was used */
  DYN_WARN_COUNT
} dyn_warning;

#ifdef __cplusplus
}
#endif

#include "dynsim_model.h"

#endif /* DYNSIM_H */
