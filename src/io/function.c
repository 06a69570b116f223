/* function.c -- SIMM tabulated functions (docs/formats.md#function-evaluation): FMM "SPLINE" cubic,
 * linear, step, and evaluation of any kind from per-knot Taylor coefficients (degree <= 5, so GCV
 * quintics fitted elsewhere evaluate here too).
 *
 * Storage (dynsim_io.h): on [x[k], x[k+1]) f(x) = sum_{j=0..5} coef[6k+j] (x - x[k])^j.
 * Outside [x[0], x[n-1]]: linear extrapolation with the end slope (d2 = 0 there,
 * docs/formats.md#function-evaluation "second derivative returned as b*accel, i.e. 0"), except step
 * functions, which hold y[0] (or 0 with step_zero_below) below and y[n-1] above, derivatives 0.
 *
 * Cubic: G. E. Forsythe, M. A. Malcolm, C. B. Moler, "Computer Methods for Mathematical
 * Computations", Prentice-Hall 1977, subroutine SPLINE pp. 77-78 (the algorithm SIMM's
 * mathtools.c / function.c and OpenSim's SimmSpline.cpp implement):
 *   n = 2: the straight line; n = 3: end conditions give one parabola; n >= 4: the third
 *   derivative at each end equals that of the cubic through the 4 end points (divided
 *   differences). So the FMM spline reproduces any cubic exactly when n >= 4.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dynsim_io.h"

/* FMM SPLINE: fills b, c, d (n each) so s(x) = y[i] + b[i]dx + c[i]dx^2 + d[i]dx^3.
 * Translated from the Fortran with 0-based indices; x strictly increasing, n >= 2. */
static void fmm_spline(int n, const double *x, const double *y, double *b, double *c,
                       double *d) {
  if (n < 3) {
    /* straight line */
    b[0] = (y[1] - y[0]) / (x[1] - x[0]);
    c[0] = d[0] = 0.0;
    b[1] = b[0];
    c[1] = d[1] = 0.0;
    return;
  }
  int nm1 = n - 1;
  /* tridiagonal system: b = diagonal, d = off-diagonal, c = right-hand side */
  d[0] = x[1] - x[0];
  c[1] = (y[1] - y[0]) / d[0];
  for (int i = 1; i < nm1; i++) {
    d[i] = x[i + 1] - x[i];
    b[i] = 2.0 * (d[i - 1] + d[i]);
    c[i + 1] = (y[i + 1] - y[i]) / d[i];
    c[i] = c[i + 1] - c[i];
  }
  /* end conditions: third derivatives at x[0] and x[n-1] from divided differences */
  b[0] = -d[0];
  b[nm1] = -d[n - 2];
  c[0] = 0.0;
  c[nm1] = 0.0;
  if (n > 3) {
    c[0] = c[2] / (x[3] - x[1]) - c[1] / (x[2] - x[0]);
    c[nm1] = c[n - 2] / (x[nm1] - x[n - 3]) - c[n - 3] / (x[n - 2] - x[n - 4]);
    c[0] = c[0] * d[0] * d[0] / (x[3] - x[0]);
    c[nm1] = -c[nm1] * d[n - 2] * d[n - 2] / (x[nm1] - x[n - 4]);
  }
  /* forward elimination */
  for (int i = 1; i < n; i++) {
    double t = d[i - 1] / b[i - 1];
    b[i] = b[i] - t * d[i - 1];
    c[i] = c[i] - t * c[i - 1];
  }
  /* back substitution */
  c[nm1] = c[nm1] / b[nm1];
  for (int i = n - 2; i >= 0; i--) {
    c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
  }
  /* polynomial coefficients */
  b[nm1] = (y[nm1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[nm1]);
  for (int i = 0; i < nm1; i++) {
    b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
    d[i] = (c[i + 1] - c[i]) / d[i];
    c[i] = 3.0 * c[i];
  }
  c[nm1] = 3.0 * c[nm1];
  d[nm1] = d[n - 2];
}

dyn_status dyn_function_prepare(dyn_function *f) {
  if (!f || f->n < 2 || !f->x || !f->y) return DYN_ERR_VALUE;
  int n = f->n;
  for (int i = 0; i < n; i++) {
    if (!isfinite(f->x[i]) || !isfinite(f->y[i])) return DYN_ERR_VALUE;
    if (i > 0 && !(f->x[i] > f->x[i - 1])) return DYN_ERR_VALUE;
  }
  if (f->kind == DYN_FUNC_GCV) {
    /* fitted by dyn_function_fit_gcv (library); only the knots are checked here */
    return n >= 6 ? DYN_OK : DYN_ERR_VALUE;
  }
  if (f->kind != DYN_FUNC_NATURAL_CUBIC && f->kind != DYN_FUNC_LINEAR &&
      f->kind != DYN_FUNC_STEP) {
    return DYN_ERR_VALUE;
  }
  if ((size_t)n > ((size_t)-1) / (6 * sizeof(double))) return DYN_ERR_NOMEM;
  double *coef = calloc((size_t)n * 6, sizeof(double));
  if (!coef) return DYN_ERR_NOMEM;
  if (f->kind == DYN_FUNC_NATURAL_CUBIC) {
    double *w = malloc((size_t)n * 3 * sizeof(double));
    if (!w) {
      free(coef);
      return DYN_ERR_NOMEM;
    }
    double *b = w, *c = w + n, *d = w + 2 * n;
    fmm_spline(n, f->x, f->y, b, c, d);
    for (int k = 0; k < n; k++) {
      coef[6 * k] = f->y[k];
      coef[6 * k + 1] = b[k];
      coef[6 * k + 2] = c[k];
      coef[6 * k + 3] = d[k];
    }
    free(w);
  } else if (f->kind == DYN_FUNC_LINEAR) {
    for (int k = 0; k < n; k++) {
      int j = k < n - 1 ? k : n - 2; /* last knot carries the last slope */
      coef[6 * k] = f->y[k];
      coef[6 * k + 1] = (f->y[j + 1] - f->y[j]) / (f->x[j + 1] - f->x[j]);
    }
  } else { /* step */
    for (int k = 0; k < n; k++) coef[6 * k] = f->y[k];
  }
  free(f->coef);
  f->coef = coef;
  return DYN_OK;
}

/* value and derivatives of the polynomial of knot k at offset h */
static double poly_eval(const double *c, double h, double *d1, double *d2) {
  double v = ((((c[5] * h + c[4]) * h + c[3]) * h + c[2]) * h + c[1]) * h + c[0];
  if (d1) *d1 = (((5.0 * c[5] * h + 4.0 * c[4]) * h + 3.0 * c[3]) * h + 2.0 * c[2]) * h + c[1];
  if (d2) *d2 = ((20.0 * c[5] * h + 12.0 * c[4]) * h + 6.0 * c[3]) * h + 2.0 * c[2];
  return v;
}

/* interval k with x[k] <= xv < x[k+1], clamped to 0..n-2 (xv inside [x0, x_{n-1}]) */
static int find_interval(const double *x, int n, double xv) {
  int lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    int mid = lo + (hi - lo) / 2;
    if (x[mid] <= xv) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

double dyn_function_eval(const dyn_function *f, double x, double *d1, double *d2) {
  if (d1) *d1 = 0.0;
  if (d2) *d2 = 0.0;
  if (!f || f->n < 1 || !f->x || !f->y || isnan(x)) return NAN;
  int n = f->n;
  if (f->kind == DYN_FUNC_STEP) {
    /* y_i of the largest i with x_i <= x; round-off allowance of 1e-12 of the knot span
       (docs/formats.md#function-evaluation "small round-off allowance"), so a time sample printed
       with fewer digits than the knot still lands on it */
    double tol = n > 1 ? 1e-12 * (f->x[n - 1] - f->x[0]) : 0.0;
    if (x + tol < f->x[0]) return f->step_zero_below ? 0.0 : f->y[0];
    int lo = 0, hi = n; /* first index with x_i > x + tol is hi */
    while (lo < hi) {
      int mid = lo + (hi - lo) / 2;
      if (f->x[mid] <= x + tol) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    return f->y[lo - 1];
  }
  if (n < 2 || !f->coef) return NAN;
  if (x < f->x[0]) {
    double s;
    poly_eval(f->coef, 0.0, &s, NULL);
    if (d1) *d1 = s;
    return f->y[0] + s * (x - f->x[0]);
  }
  if (x > f->x[n - 1]) {
    /* end slope = derivative of the last interval's polynomial at x[n-1] */
    double s, v;
    v = poly_eval(f->coef + 6 * (n - 2), f->x[n - 1] - f->x[n - 2], &s, NULL);
    if (d1) *d1 = s;
    return v + s * (x - f->x[n - 1]);
  }
  int k = find_interval(f->x, n, x);
  if (k > n - 2) k = n - 2;
  return poly_eval(f->coef + 6 * k, x - f->x[k], d1, d2);
}

dyn_status dyn_function_copy(dyn_function *dst, const dyn_function *src) {
  if (!dst || !src) return DYN_ERR_BAD_ARG;
  memset(dst, 0, sizeof *dst);
  *dst = *src;
  dst->x = dst->y = dst->coef = NULL;
  size_t n = src->n > 0 ? (size_t)src->n : 0;
  if (n) {
    dst->x = calloc(n, sizeof(double));
    dst->y = calloc(n, sizeof(double));
    if (src->coef) dst->coef = calloc(6 * n, sizeof(double));
    if (!dst->x || !dst->y || (src->coef && !dst->coef)) {
      dyn_function_free(dst);
      return DYN_ERR_NOMEM;
    }
    if (src->x) memcpy(dst->x, src->x, n * sizeof(double));
    if (src->y) memcpy(dst->y, src->y, n * sizeof(double));
    if (src->coef) memcpy(dst->coef, src->coef, 6 * n * sizeof(double));
  }
  return DYN_OK;
}

void dyn_function_free(dyn_function *f) {
  if (!f) return;
  free(f->x);
  free(f->y);
  free(f->coef);
  memset(f, 0, sizeof *f);
}
