/* bench_common.h -- what every benchmark shares: a monotonic clock, the fixed pure-C reference
 * workload that each figure is divided by (measured in the same run; benchmarks/README.md), and
 * the median of a set of runs. Header-only: each benchmark is one translation unit. */
#ifndef DYN_BENCH_COMMON_H
#define DYN_BENCH_COMMON_H

#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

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

#endif
