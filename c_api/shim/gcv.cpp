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
  // value and derivatives at an interior point of each piece: the 5th derivative jumps at knots
  std::vector<double> d(6 * (size_t)n);
  for (int k = 0; k < n; k++) {
    Vector arg(1, dyn_gcv_expansion_point(f, k));
    d[6 * k] = sp.calcValue(arg);
    for (int j = 1; j <= 5; j++) d[6 * k + j] = sp.calcDerivative(Array_<int>((unsigned)j, 0), arg);
  }
  return dyn_gcv_store(f, cutoff_hz, d.data(), err);
  DYN_SHIM_CATCH(err)
}
