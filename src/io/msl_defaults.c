/* msl_defaults.c -- SIMM default muscle curves used when neither a muscle nor defaultmuscle
 * gives one (docs/formats.md#msl-muscle-keywords, brief of io-model).
 *
 * Source: SIMM "Dynamic Mocap Model" defaultmuscle, MusculoGraphics (c) 2003-4,
 * opensim-org/opensim-core @ fd778c8ab81cea4e4f39a0ae65e8cbbf3480370d,
 * OpenSim/Utilities/simmToOpenSim/test/dynamic.msl (the same point lists are in leg_r.msl of
 * that commit; Delp et al. 1990, IEEE TBME 37(8):757-767, curves as shipped with SIMM), as
 * listed in docs/leg-data.md#simm-default-curves. This file was generated from our team's
 * machine-readable transcription of those lists (no number retyped).
 * Axes: tendon x = strain (lT - Ls)/Ls; active/passive x = lM/L0; force-velocity x = fiber
 * velocity * timescale / L0 (-1 = max shortening); y = F/F0 (fv: force factor). All are SIMM
 * natural cubic (FMM) splines. */
#include <stdlib.h>
#include <string.h>

#include "io/msl_defaults.h"

static const double tendon_xy[17][2] = {
    {-1.0, 0.0}, {-0.002, 0.0}, {-0.001, 0.0}, {0.0, 0.0}, {0.00131, 0.0108}, {0.00281, 0.0257},
    {0.00431, 0.0435}, {0.00581, 0.0652}, {0.00731, 0.0915}, {0.00881, 0.123}, {0.0103, 0.161},
    {0.0118, 0.208}, {0.0123, 0.227}, {9.2, 345.0}, {9.201, 345.0}, {9.202, 345.0}, {12.0, 345.0},
};
static const double active_xy[15][2] = {
    {0.0, 0.0}, {0.401, 0.0}, {0.402, 0.0}, {0.4035, 0.0}, {0.52725, 0.226667},
    {0.62875, 0.636667}, {0.71875, 0.856667}, {0.86125, 0.95}, {1.045, 0.993333}, {1.2175, 0.77},
    {1.43875, 0.246667}, {1.61875, 0.0}, {1.62, 0.0}, {1.621, 0.0}, {2.0, 0.0},
};
static const double passive_xy[13][2] = {
    {0.8, 0.0}, {0.998, 0.0}, {0.999, 0.0}, {1.0, 0.0}, {1.1, 0.035}, {1.2, 0.12}, {1.3, 0.26},
    {1.4, 0.55}, {1.5, 1.17}, {1.6, 2.0}, {1.601, 2.0}, {1.602, 2.0}, {2.0, 2.0},
};
static const double fv_xy[42][2] = {
    {-1.001, 0.0}, {-1.0, 0.0}, {-0.95, 0.010417}, {-0.9, 0.021739}, {-0.85, 0.034091},
    {-0.8, 0.047619}, {-0.75, 0.0625}, {-0.7, 0.078947}, {-0.65, 0.097222}, {-0.6, 0.117647},
    {-0.55, 0.140625}, {-0.5, 0.166667}, {-0.45, 0.196429}, {-0.4, 0.230769}, {-0.35, 0.270833},
    {-0.3, 0.318182}, {-0.25, 0.375}, {-0.2, 0.444444}, {-0.15, 0.53125}, {-0.1, 0.642857},
    {-0.05, 0.791667}, {0.0, 1.0}, {0.05, 1.482014}, {0.1, 1.601571}, {0.15, 1.655791},
    {0.2, 1.686739}, {0.25, 1.706751}, {0.3, 1.720753}, {0.35, 1.731099}, {0.4, 1.739055},
    {0.45, 1.745365}, {0.5, 1.75049}, {0.55, 1.754736}, {0.6, 1.758312}, {0.65, 1.761364},
    {0.7, 1.763999}, {0.75, 1.766298}, {0.8, 1.768321}, {0.85, 1.770115}, {0.9, 1.771717},
    {0.95, 1.773155}, {1.0, 1.774455},
};

static dyn_status make(dyn_function *f, const double (*xy)[2], int n) {
  memset(f, 0, sizeof *f);
  f->id = -1;
  f->kind = DYN_FUNC_NATURAL_CUBIC;
  f->n = n;
  f->x = malloc((size_t)n * sizeof(double));
  f->y = malloc((size_t)n * sizeof(double));
  if (!f->x || !f->y) {
    dyn_function_free(f);
    return DYN_ERR_NOMEM;
  }
  for (int i = 0; i < n; i++) {
    f->x[i] = xy[i][0];
    f->y[i] = xy[i][1];
  }
  dyn_status rc = dyn_function_prepare(f);
  if (rc != DYN_OK) dyn_function_free(f);
  return rc;
}

#define NPTS(a) ((int)(sizeof(a) / sizeof((a)[0])))

dyn_status dyn_msl_default_curve(dyn_msl_curve which, dyn_function *f) {
  switch (which) {
    case DYN_MSL_CURVE_TENDON:
      return make(f, tendon_xy, NPTS(tendon_xy));
    case DYN_MSL_CURVE_ACTIVE:
      return make(f, active_xy, NPTS(active_xy));
    case DYN_MSL_CURVE_PASSIVE:
      return make(f, passive_xy, NPTS(passive_xy));
    case DYN_MSL_CURVE_FV:
      return make(f, fv_xy, NPTS(fv_xy));
  }
  memset(f, 0, sizeof *f);
  return DYN_ERR_BAD_ARG;
}
