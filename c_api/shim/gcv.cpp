// gcv.cpp -- quintic GCV smoothing splines through Simbody's SplineFitter (a port of
// Woltring's GCVSPL), converted to the per-knot Taylor form of dyn_function by
// src/io/gcv.c (docs/model.md#gcv-smoothing).
#include "internal.hpp"

extern "C" {
#include "io/gcv.h"
}

using namespace SimTK;

extern "C" dyn_status dyn_function_fit_gcv(dyn_function *f, double cutoff_hz, dyn_error *err) {
  dyn_status st = dyn_gcv_check(f, err);
  if (st != DYN_OK) return st;
  const int n = f->n;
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
  if (!coef) return dyn_error_set(err, DYN_ERR_NOMEM, nullptr, 0, "out of memory");
  f->coef = coef;
  for (int k = 0; k < n; k++) {
    // Taylor coefficients at an interior point xm of the piece (the 5th derivative jumps at
    // the knots), re-expanded about x[k]
    const double xm = dyn_gcv_expansion_point(f, k);
    double c[6], fact = 1;
    Vector arg(1, xm);
    c[0] = sp.calcValue(arg);
    for (int j = 1; j <= 5; j++) {
      fact *= j;
      c[j] = sp.calcDerivative(Array_<int>((unsigned)j, 0), arg) / fact;
    }
    dyn_gcv_shift(c, xm - f->x[k], coef + 6 * k);
  }
  f->kind = DYN_FUNC_GCV;
  f->cutoff_hz = cutoff_hz;
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}
