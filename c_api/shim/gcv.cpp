// gcv.cpp -- quintic GCV smoothing splines through Simbody's SplineFitter (a port of
// Woltring's GCVSPL), converted to the per-knot Taylor form of dyn_function
// (docs/model.md#gcv-smoothing).
#include <cmath>

#include "internal.hpp"

using namespace SimTK;

extern "C" {

double dyn_gcv_smoothing_parameter(double cutoff_hz, double dt_s) {
  // docs/model.md#gcv-smoothing: p = (sqrt(2) - 1) / (T (2 pi f_c)^(2M)), M = 3
  if (!(cutoff_hz > 0)) return 0.0;
  return (std::sqrt(2.0) - 1.0) / (dt_s * std::pow(2.0 * Pi * cutoff_hz, 6.0));
}

dyn_status dyn_function_fit_gcv(dyn_function *f, double cutoff_hz, dyn_error *err) {
  if (!f || !f->x || !f->y) return dyn::fail(err, DYN_ERR_BAD_ARG, "NULL function");
  const int n = f->n;
  if (n < 6) {
    return dyn::fail(err, DYN_ERR_DATA, "a GCV spline needs at least 6 samples, got %d", n);
  }
  for (int i = 0; i < n; i++) {
    if (!std::isfinite(f->x[i]) || !std::isfinite(f->y[i])) {
      return dyn::fail(err, DYN_ERR_DATA, "sample %d is not finite", i);
    }
    if (i > 0 && !(f->x[i] > f->x[i - 1])) {
      return dyn::fail(err, DYN_ERR_DATA, "abscissa not strictly increasing at sample %d", i);
    }
  }
  DYN_SHIM_TRY
  Vector x(n), y(n);
  for (int i = 0; i < n; i++) {
    x[i] = f->x[i];
    y[i] = f->y[i];
  }
  const double p = dyn_gcv_smoothing_parameter(cutoff_hz, f->x[1] - f->x[0]);
  SplineFitter<Real> fitter = SplineFitter<Real>::fitForSmoothingParameter(5, x, y, p);
  const Spline_<Real> &sp = fitter.getSpline();
  double *coef = (double *)realloc(f->coef, sizeof(double) * 6 * (size_t)n);
  if (!coef) return dyn::fail(err, DYN_ERR_NOMEM, "out of memory");
  f->coef = coef;
  for (int k = 0; k < n; k++) {
    // Taylor expansion at an interior point xm of the interval (the 5th derivative jumps at the
    // knots), re-expanded about x[k]: P(x) = sum_j c_j (x - xm)^j, x - xm = (x - x_k) - h
    const bool last = k == n - 1;
    const double a = last ? f->x[k - 1] : f->x[k], b = last ? f->x[k] : f->x[k + 1];
    const double xm = 0.5 * (a + b), h = xm - f->x[k];
    double c[6];
    Vector arg(1, xm);
    c[0] = sp.calcValue(arg);
    double fact = 1;
    for (int j = 1; j <= 5; j++) {
      fact *= j;
      Array_<int> comp((unsigned)j, 0);
      c[j] = sp.calcDerivative(comp, arg) / fact;
    }
    // binomial re-expansion: (t - h)^j = sum_i C(j,i) t^i (-h)^(j-i)
    for (int i = 0; i < 6; i++) {
      double s = 0;
      for (int j = i; j < 6; j++) {
        double binom = 1;
        for (int r = 0; r < i; r++) binom = binom * (j - r) / (r + 1);
        s += c[j] * binom * std::pow(-h, j - i);
      }
      coef[6 * k + i] = s;
    }
  }
  f->kind = DYN_FUNC_GCV;
  f->cutoff_hz = cutoff_hz;
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

}  // extern "C"
