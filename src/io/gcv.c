/* gcv.c -- sample checks, the smoothing parameter and the per-knot re-expansion of a GCV spline
 * fit into dyn_function's form (gcv.h, docs/model.md#gcv-smoothing); no Simbody. */
#include <math.h>
#include <stdlib.h>

#include "common/dyn_internal.h"
#include "dynsim_model.h"
#include "io/gcv.h"

double dyn_gcv_smoothing_parameter(double cutoff_hz, double dt_s) {
  /* docs/model.md#gcv-smoothing: p = (sqrt(2) - 1) / (T (2 pi f_c)^(2M)), M = 3 */
  if (!(cutoff_hz > 0)) return 0.0;
  return (sqrt(2.0) - 1.0) / (dt_s * pow(2.0 * 3.14159265358979323846 * cutoff_hz, 6.0));
}

dyn_status dyn_gcv_check(const dyn_function *f, dyn_error *err) {
  if (!f || !f->x || !f->y) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "NULL function");
  const int n = f->n;
  if (n < 6) {
    return dyn_error_set(err, DYN_ERR_DATA, NULL, 0,
                         "a GCV spline needs at least 6 samples, got %d", n);
  }
  for (int i = 0; i < n; i++) {
    if (!isfinite(f->x[i]) || !isfinite(f->y[i])) {
      return dyn_error_set(err, DYN_ERR_DATA, NULL, 0, "sample %d is not finite", i);
    }
    if (i > 0 && !(f->x[i] > f->x[i - 1])) {
      return dyn_error_set(err, DYN_ERR_DATA, NULL, 0,
                           "abscissa not strictly increasing at sample %d", i);
    }
  }
  return DYN_OK;
}

double dyn_gcv_expansion_point(const dyn_function *f, int k) {
  const int last = k == f->n - 1;
  const double a = last ? f->x[k - 1] : f->x[k], b = last ? f->x[k] : f->x[k + 1];
  return 0.5 * (a + b);
}

void dyn_gcv_shift(const double c[6], double h, double out[6]) {
  /* binomial re-expansion: (t - h)^j = sum_i C(j,i) t^i (-h)^(j-i) */
  for (int i = 0; i < 6; i++) {
    double s = 0;
    for (int j = i; j < 6; j++) {
      double binom = 1;
      for (int r = 0; r < i; r++) binom = binom * (j - r) / (r + 1);
      s += c[j] * binom * pow(-h, j - i);
    }
    out[i] = s;
  }
}

dyn_status dyn_gcv_store(dyn_function *f, double cutoff_hz, const double *d, dyn_error *err) {
  double *coef = realloc(f->coef, sizeof(double) * 6 * (size_t)f->n);
  if (!coef) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  f->coef = coef;
  for (int k = 0; k < f->n; k++) {
    double c[6], fact = 1;
    c[0] = d[6 * k];
    for (int j = 1; j <= 5; j++) {
      fact *= j;
      c[j] = d[6 * k + j] / fact;
    }
    dyn_gcv_shift(c, dyn_gcv_expansion_point(f, k) - f->x[k], coef + 6 * k);
  }
  f->kind = DYN_FUNC_GCV;
  f->cutoff_hz = cutoff_hz;
  return DYN_OK;
}
