/* bench_common.h -- what every benchmark shares: a monotonic clock, the fixed pure-C reference
 * workload that each figure is divided by (measured in the same run; benchmarks/README.md), and
 * the median of a set of runs, and the 1-s kick run of kick_bench (shared with mujoco_kick).
 * Header-only: each benchmark is one translation unit. */
#ifndef DYN_BENCH_COMMON_H
#define DYN_BENCH_COMMON_H

#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "dynsim.h"
#include "dynsim_io.h"

static inline double now_ms(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* the fixed pure-C reference workload: 1e6 FMM spline evaluations, one timing in ms */
static inline double reference_once_ms(void) {
  dyn_function f = {0};
  double x[6] = {0, 1, 2, 3, 4, 5}, y[6] = {0, 1, 0, 2, 1, 3};
  f.id = -1;
  f.kind = DYN_FUNC_NATURAL_CUBIC;
  f.n = 6;
  f.x = x;
  f.y = y;
  dyn_function_prepare(&f);
  double sink = 0, t0 = now_ms();
  for (int i = 0; i < 1000000; i++) sink += dyn_function_eval(&f, (i % 5000) * 1e-3, NULL, NULL);
  double dt = now_ms() - t0;
  free(f.coef);
  if (sink == 42.0) printf("#");
  return dt;
}

static inline int bench_cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* median of v[0..n-1] (sorts v) */
static inline double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, bench_cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* the wind-up posture of kick.jnt and data/params_forward.txt: hip -10 deg, knee 70 deg, at rest */
static inline void bench_kick_q0(const dyn_model *m, double q0[2]) {
  q0[dyn_model_find_q(m, "hip_flexion")] = -10 / 57.29577951308232;
  q0[dyn_model_find_q(m, "knee_flexion")] = 70 / 57.29577951308232;
}

/* One 1-s kick of model m from q0 (kick_bench's run: sim creation and fibre equilibrium
 * included, 100 output steps of 10 ms, internal step capped at 10 ms). Returns the wall ms, or
 * a negative value on failure (message on stderr); *rhs gets the right-hand sides; q_out
 * (Nullable, 100 x nq) the coordinates at t = 0.01 .. 1 s. */
static inline double bench_kick_once(const dyn_model *m, const double *q0, dyn_integrator integ,
                                     double tol, long *rhs, double *q_out) {
  dyn_error err;
  dyn_sim_def d = dyn_sim_def_default();
  d.integrator = integ;
  d.accuracy = tol;
  d.max_step_s = 0.01;
  d.q0 = q0;
  int nq = dyn_model_nq(m);
  double t0 = now_ms();
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  if (!s) {
    fprintf(stderr, "%s\n", err.message);
    return -1;
  }
  for (int k = 0; k < 100; k++) {
    if (dyn_sim_step(s, 0.01) != DYN_OK) {
      fprintf(stderr, "%s\n", dyn_sim_error(s)->message);
      dyn_sim_destroy(s);
      return -1;
    }
    if (q_out) dyn_sim_get_q(s, q_out + (size_t)k * (size_t)nq, nq);
  }
  double dt = now_ms() - t0;
  if (rhs) *rhs = dyn_sim_rhs_count(s);
  dyn_sim_destroy(s);
  return dt;
}

#endif
