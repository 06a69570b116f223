/* msl_defaults.h -- SIMM default muscle curves (msl_defaults.c). Internal to src/io. */
#ifndef DYN_IO_MSL_DEFAULTS_H
#define DYN_IO_MSL_DEFAULTS_H

#include "dynsim_io.h"

typedef enum dyn_msl_curve {
  DYN_MSL_CURVE_TENDON = 0, /* x tendon strain, y F/F0 */
  DYN_MSL_CURVE_ACTIVE,     /* x lM/L0, y F/F0 */
  DYN_MSL_CURVE_PASSIVE,    /* x lM/L0, y F/F0 */
  DYN_MSL_CURVE_FV          /* x normalised fiber velocity, y force factor */
} dyn_msl_curve;

/* Fill f (zeroed or freed before) with a prepared anonymous natural-cubic copy of the default
 * curve. Returns DYN_OK, DYN_ERR_NOMEM or DYN_ERR_BAD_ARG. */
dyn_status dyn_msl_default_curve(dyn_msl_curve which, dyn_function *f);

#endif
