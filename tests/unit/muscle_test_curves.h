/* muscle_test_curves.h -- curves and muscle parameters shared by the muscle tests (header-only,
 * static inline functions, so unused ones do not warn; included by tests/unit/muscle_*_test.c
 * and tests/analytic/muscle_*_test.c).
 *
 * SIMM curves: the SIMM 2003-04 dynamic-model defaultmuscle curves, copied from
 * docs/leg-data.md#simm-default-curves (S7 dynamic.msl); natural cubic (FMM) splines as
 * SIMM evaluates them (docs/formats.md#function-evaluation). Muscles: the 7-muscle model card of
 * docs/leg-data.md#model-card (S2 gait10dof18musc lumped values). */
#ifndef DYN_MUSCLE_TEST_CURVES_H
#define DYN_MUSCLE_TEST_CURVES_H

#include <stdlib.h>
#include <string.h>

#include "dynsim_io.h"
#include "muscle/muscle.h"

/* Build a prepared function of the given kind from points (x0, y0, x1, y1, ...). Aborts the
 * test program on failure (a broken fixture is not a test result). */
static inline dyn_function mtc_make(dyn_function_kind kind, const double *xy, int n) {
  dyn_function f;
  memset(&f, 0, sizeof f);
  f.id = -1;
  f.kind = kind;
  f.n = n;
  f.x = malloc((size_t)n * sizeof(double));
  f.y = malloc((size_t)n * sizeof(double));
  if (!f.x || !f.y) abort();
  for (int i = 0; i < n; i++) {
    f.x[i] = xy[2 * i];
    f.y[i] = xy[2 * i + 1];
  }
  if (dyn_function_prepare(&f) != DYN_OK) abort();
  return f;
}

static const double MTC_SIMM_TENDON[] = {
    -1, 0, -0.002, 0, -0.001, 0, 0, 0, 0.00131, 0.0108, 0.00281, 0.0257, 0.00431, 0.0435,
    0.00581, 0.0652, 0.00731, 0.0915, 0.00881, 0.123, 0.0103, 0.161, 0.0118, 0.208,
    0.0123, 0.227, 9.2, 345, 9.201, 345, 9.202, 345, 12, 345};
static const double MTC_SIMM_ACTIVE[] = {
    0, 0, 0.401, 0, 0.402, 0, 0.4035, 0, 0.52725, 0.226667, 0.62875, 0.636667,
    0.71875, 0.856667, 0.86125, 0.95, 1.045, 0.993333, 1.2175, 0.77, 1.43875, 0.246667,
    1.61875, 0, 1.62, 0, 1.621, 0, 2, 0};
static const double MTC_SIMM_PASSIVE[] = {
    0.8, 0, 0.998, 0, 0.999, 0, 1, 0, 1.1, 0.035, 1.2, 0.12, 1.3, 0.26, 1.4, 0.55,
    1.5, 1.17, 1.6, 2, 1.601, 2, 1.602, 2, 2, 2};

typedef struct mtc_curves {
  dyn_function tendon, active, passive;
} mtc_curves;

static inline mtc_curves mtc_simm_curves(void) {
  mtc_curves c;
  c.tendon = mtc_make(DYN_FUNC_NATURAL_CUBIC, MTC_SIMM_TENDON,
                      (int)(sizeof MTC_SIMM_TENDON / sizeof(double) / 2));
  c.active = mtc_make(DYN_FUNC_NATURAL_CUBIC, MTC_SIMM_ACTIVE,
                      (int)(sizeof MTC_SIMM_ACTIVE / sizeof(double) / 2));
  c.passive = mtc_make(DYN_FUNC_NATURAL_CUBIC, MTC_SIMM_PASSIVE,
                       (int)(sizeof MTC_SIMM_PASSIVE / sizeof(double) / 2));
  return c;
}

static inline void mtc_free_curves(mtc_curves *c) {
  dyn_function_free(&c->tendon);
  dyn_function_free(&c->active);
  dyn_function_free(&c->passive);
}

/* model card of docs/leg-data.md#model-card: name, F0 N, L0 m, Ls m, pennation deg */
typedef struct mtc_muscle {
  const char *name;
  double F0, L0, Ls, pen_deg;
} mtc_muscle;
static const mtc_muscle MTC_MUSCLES[] = {
    {"rect_fem", 1169, 0.114, 0.31, 5},  {"vasti", 5000, 0.087, 0.136, 3},
    {"iliopsoas", 2342, 0.1, 0.16, 8},   {"glut_max", 1944, 0.147, 0.127, 0},
    {"hamstrings", 2700, 0.109, 0.326, 0}, {"bifemsh", 804, 0.173, 0.089, 23},
    {"gastroc", 2500, 0.06, 0.39, 17},
};
#define MTC_NMUSCLE ((int)(sizeof MTC_MUSCLES / sizeof MTC_MUSCLES[0]))

static inline dyn_muscle_params mtc_params(dyn_muscle_law law, const mtc_muscle *m,
                                    const mtc_curves *c) {
  dyn_muscle_params p = dyn_muscle_params_default(law);
  p.F0_N = m->F0;
  p.L0_m = m->L0;
  p.Ls_m = m->Ls;
  p.alpha0_rad = m->pen_deg * M_PI / 180.0;
  if (c) {
    p.tendon = &c->tendon;
    p.active = &c->active;
    p.passive = &c->passive;
  }
  return p;
}

#endif
