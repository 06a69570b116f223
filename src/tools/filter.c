/* filter.c -- zero-lag 3rd-order Butterworth low-pass (the filter OpenSim's inverse dynamics
 * applies to coordinates before splining), offered as an alternative to the GCV spline.
 *
 * Design: analog prototype H(s) = 1 / ((s/wc + 1)((s/wc)^2 + s/wc + 1)), bilinear transform with
 * pre-warping wc = 2/dt tan(pi fc dt), as a cascade of a first-order and a second-order
 * section; run forward then backward (zero phase, magnitude squared: -6 dB at fc), with the
 * signal extended at both ends by odd reflection (2 y0 - y[k]) to limit end transients. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "tools/tools_internal.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static void run_sections(double *x, int n, const double *b1, const double *a1, const double *b2,
                         const double *a2) {
  /* first-order section, initialised at steady state for x[0] */
  double dc1 = (b1[0] + b1[1]) / (1 + a1[1]);
  double xp = x[0], yp = dc1 * x[0];
  for (int i = 0; i < n; i++) {
    double yv = b1[0] * x[i] + b1[1] * xp - a1[1] * yp;
    xp = x[i];
    yp = yv;
    x[i] = yv;
  }
  /* second-order section (direct form I), steady state for x[0] */
  double dc2 = (b2[0] + b2[1] + b2[2]) / (1 + a2[1] + a2[2]);
  double x1 = x[0], x2 = x[0], y1 = dc2 * x[0], y2 = y1;
  for (int i = 0; i < n; i++) {
    double yv = b2[0] * x[i] + b2[1] * x1 + b2[2] * x2 - a2[1] * y1 - a2[2] * y2;
    x2 = x1;
    x1 = x[i];
    y2 = y1;
    y1 = yv;
    x[i] = yv;
  }
}

dyn_status dyn_lowpass_butter3(double *y, int n, double dt_s, double cutoff_hz, dyn_error *err) {
  if (n < 4 || !(dt_s > 0) || !(cutoff_hz > 0) || cutoff_hz >= 0.5 / dt_s) {
    return dyn_error_set(err, DYN_ERR_DATA, NULL, 0,
                         "Butterworth filter needs >= 4 samples and 0 < cut-off (%g Hz) < "
                         "Nyquist (%g Hz)", cutoff_hz, 0.5 / dt_s);
  }
  /* bilinear transform with K = tan(pi fc dt) */
  double K = tan(M_PI * cutoff_hz * dt_s);
  double b1[2] = {K / (K + 1), K / (K + 1)}, a1[2] = {1, (K - 1) / (K + 1)};
  double den = K * K + K + 1;
  double b2[3] = {K * K / den, 2 * K * K / den, K * K / den};
  double a2[3] = {1, 2 * (K * K - 1) / den, (K * K - K + 1) / den};
  int pad = n - 1 < 30 ? n - 1 : 30;
  int N = n + 2 * pad;
  double *x = malloc(sizeof(double) * (size_t)N);
  if (!x) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  for (int i = 0; i < pad; i++) x[i] = 2 * y[0] - y[pad - i];
  memcpy(x + pad, y, sizeof(double) * (size_t)n);
  for (int i = 0; i < pad; i++) x[pad + n + i] = 2 * y[n - 1] - y[n - 2 - i];
  run_sections(x, N, b1, a1, b2, a2);
  for (int i = 0; i < N / 2; i++) {
    double t = x[i];
    x[i] = x[N - 1 - i];
    x[N - 1 - i] = t;
  }
  run_sections(x, N, b1, a1, b2, a2);
  for (int i = 0; i < n; i++) y[i] = x[N - 1 - pad - i];
  free(x);
  return DYN_OK;
}
