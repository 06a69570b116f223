/* gcv.h -- the Simbody-free part of fitting a GCV smoothing spline (docs/model.md#gcv-smoothing):
 * the sample checks, and turning the fitted spline's derivatives at an interval midpoint into
 * dyn_function's per-knot form. The fit itself is Simbody's SplineFitter
 * (c_api/shim/gcv.cpp). Internal: never installed. */
#ifndef DYN_IO_GCV_H
#define DYN_IO_GCV_H

#include "dynsim_io.h"

#ifdef __cplusplus
extern "C" {
#endif

/* DYN_ERR_BAD_ARG for a NULL function, DYN_ERR_DATA (in err) unless f has at least 6 finite
 * samples with strictly increasing abscissae */
dyn_status dyn_gcv_check(const dyn_function *f, dyn_error *err);
/* the point at which knot k's piece is expanded: the midpoint of [x_k, x_k+1] (of the last
 * interval for the last knot), where the quintic's 5th derivative has no jump */
double dyn_gcv_expansion_point(const dyn_function *f, int k);
/* P(x) = sum_j c_j (x - xm)^j re-expanded about x_k = xm - h: out_i = sum_{j >= i}
 * C(j, i) c_j (-h)^(j - i), so P(x) = sum_i out_i (x - x_k)^i (6 coefficients each) */
void dyn_gcv_shift(const double c[6], double h, double out[6]);
/* The fitted spline as f's per-knot form: d (n x 6) the spline's value and derivatives 1..5 at
 * each knot's expansion point, into f->coef (allocated) by dyn_gcv_shift of d_j / j!; f becomes
 * DYN_FUNC_GCV at cutoff_hz. DYN_ERR_NOMEM (err Nullable), f unchanged. */
dyn_status dyn_gcv_store(dyn_function *f, double cutoff_hz, const double *d, dyn_error *err);

#ifdef __cplusplus
}
#endif

#endif
