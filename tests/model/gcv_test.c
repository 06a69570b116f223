/* gcv_test.c -- src/io/gcv.c (the Simbody-free part of the GCV fit):
 *  1. dyn_gcv_shift: a quintic given about xm, re-expanded about xm - h, has the same values at
 *     random points (Horner in both forms);
 *  2. dyn_gcv_expansion_point: interval midpoints, the last knot's the last interval's;
 *  3. the smoothing parameter by hand, p = (sqrt 2 - 1) / (T (2 pi fc)^6), 0 without cutoff;
 *  4. the sample checks: too few, non-finite, not increasing;
 *  5. dyn_gcv_store: a quintic's value and derivatives at each expansion point (by hand) give a
 *     dyn_function that evaluates to the quintic everywhere (dyn_function_eval). */
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "dynsim_model.h"
#include "io/gcv.h"

static double horner(const double c[6], double t) {
  double v = 0;
  for (int j = 5; j >= 0; j--) v = v * t + c[j];
  return v;
}

int main(void) {
  const double c[6] = {0.3, -1.2, 2.5, 0.7, -3.1, 1.9};
  const double xm = 0.45, h = 0.05;
  double d[6];
  dyn_gcv_shift(c, h, d);
  for (int k = 0; k <= 10; k++) {
    const double x = -0.2 + 0.1 * k;
    /* values ~10 at most, round-off of a few products: 1e-13 */
    CHECK_NEAR(horner(d, x - (xm - h)), horner(c, x - xm), 1e-13, 0);
  }
  dyn_gcv_shift(c, 0, d); /* no shift: the same coefficients */
  for (int i = 0; i < 6; i++) CHECK(d[i] == c[i]);

  double x[7] = {0, 0.1, 0.3, 0.6, 1.0, 1.5, 2.1}, y[7] = {0, 1, 0, 1, 0, 1, 0};
  dyn_function f = {0};
  f.n = 7;
  f.x = x;
  f.y = y;
  CHECK(dyn_gcv_expansion_point(&f, 0) == 0.5 * 0.1); /* a halving is exact */
  CHECK_NEAR(dyn_gcv_expansion_point(&f, 3), 0.8, 1e-15, 0); /* one sum, one halving */
  CHECK_NEAR(dyn_gcv_expansion_point(&f, 6), 1.8, 1e-15, 0);

  const double pi = 3.14159265358979323846, fc = 6.0, T = 0.01;
  CHECK_NEAR(dyn_gcv_smoothing_parameter(fc, T), (sqrt(2.0) - 1) / (T * pow(2 * pi * fc, 6)),
             0, 1e-15); /* the same formula: round-off */
  CHECK(dyn_gcv_smoothing_parameter(0, T) == 0);

  dyn_error err;
  CHECK_STATUS(dyn_gcv_check(&f, &err), DYN_OK);
  CHECK_STATUS(dyn_gcv_check(NULL, &err), DYN_ERR_BAD_ARG);
  f.n = 5;
  CHECK_STATUS(dyn_gcv_check(&f, &err), DYN_ERR_DATA);
  CHECK_STR_CONTAINS(err.message, "at least 6 samples, got 5");
  f.n = 7;
  y[2] = NAN;
  CHECK_STATUS(dyn_gcv_check(&f, &err), DYN_ERR_DATA);
  CHECK_STR_CONTAINS(err.message, "sample 2 is not finite");
  y[2] = 0;
  x[4] = 0.6;
  CHECK_STATUS(dyn_gcv_check(&f, NULL), DYN_ERR_DATA); /* err Nullable */
  CHECK_STATUS(dyn_gcv_check(&f, &err), DYN_ERR_DATA);
  CHECK_STR_CONTAINS(err.message, "not strictly increasing at sample 4");

  /* P(x) = sum c_j x^j; its derivative i at x is sum_j c_j j! / (j - i)! x^(j - i) */
  x[4] = 1.0;
  double dv[7 * 6];
  for (int k = 0; k < 7; k++) {
    const double xe = dyn_gcv_expansion_point(&f, k);
    for (int i = 0; i < 6; i++) {
      double s = 0;
      for (int j = i; j < 6; j++) {
        double fall = 1;
        for (int r = 0; r < i; r++) fall *= j - r;
        s += c[j] * fall * pow(xe, j - i);
      }
      dv[6 * k + i] = s;
    }
  }
  CHECK_STATUS(dyn_gcv_store(&f, 6.0, dv, &err), DYN_OK);
  CHECK(f.kind == DYN_FUNC_GCV && f.cutoff_hz == 6.0 && f.coef != NULL);
  for (int k = 0; k <= 20; k++) {
    const double xe = 0.1 * k;
    /* |P| < 30 on [0, 2]; the re-expansions' round-off is about 1e-14: 1e-12 */
    CHECK_NEAR(dyn_function_eval(&f, xe, NULL, NULL), horner(c, xe), 1e-12, 0);
  }
  free(f.coef);
  return check_summary();
}
