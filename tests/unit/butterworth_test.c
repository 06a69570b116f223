/* butterworth_test.c -- the zero-lag 3rd-order Butterworth low-pass (dyn_lowpass_butter3,
 * src/tools/filter.c; `dynsim run --lowpass butterworth`, OpenSim's inverse-dynamics filter).
 *
 * One pass of a 3rd-order Butterworth has |H(f)|^2 = 1 / (1 + (f/fc)^6) (with the bilinear
 * transform pre-warped at fc this holds exactly at fc and closely for f << fs); forward +
 * backward squares it: gain G(f) = |H(f)|^2, so G(fc) = 1/2 exactly, and the phase cancels.
 * Records are long (4 s at 1000 Hz) and gains are measured by least squares in the middle
 * (1 .. 3 s) so that the end padding does not enter. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "check.h"
#include "tools/tools_internal.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define FS 1000.0
#define N 4000

/* amplitude and phase (rad) of the f_hz component of y on samples [i0, i1) */
static void fit_sine(const double *y, double f_hz, int i0, int i1, double *amp, double *phase) {
  double ss = 0, cc = 0, sc = 0, ys = 0, yc = 0;
  for (int i = i0; i < i1; i++) {
    double t = i / FS, s = sin(2 * M_PI * f_hz * t), c = cos(2 * M_PI * f_hz * t);
    ss += s * s;
    cc += c * c;
    sc += s * c;
    ys += y[i] * s;
    yc += y[i] * c;
  }
  double det = ss * cc - sc * sc, a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
  *amp = sqrt(a * a + b * b);
  *phase = atan2(b, a); /* y ~ amp sin(w t + phase) */
}

/* gain and phase shift of the filter for a unit sine at f_hz */
static void response(double f_hz, double fc, double *gain, double *phase) {
  static double y[N];
  for (int i = 0; i < N; i++) y[i] = sin(2 * M_PI * f_hz * i / FS);
  CHECK_STATUS(dyn_lowpass_butter3(y, N, 1 / FS, fc, NULL), DYN_OK);
  fit_sine(y, f_hz, N / 4, 3 * N / 4, gain, phase);
}

int main(void) {
  const double fc = 10;
  double g, ph;

  /* well below the cut-off: 1 Hz, G = 1/(1 + 1e-6) -> 1 within 1e-6; tolerance 1e-4 */
  response(1, fc, &g, &ph);
  printf("1 Hz: gain %.7f, phase %.2e rad\n", g, ph);
  CHECK_NEAR(g, 1.0, 1e-4, 0);
  /* zero lag: the forward and backward phases cancel; a lag of one sample at 1 Hz would be
   * 2 pi / 1000 = 6e-3 rad, tolerance 1e-4 rad (0.016 sample) */
  CHECK_NEAR(ph, 0.0, 1e-4, 0);

  /* at the cut-off: G(fc) = 1/2 (|H|^2 of a 3rd-order Butterworth at fc, twice -3 dB); the
   * pre-warped bilinear design makes it exact at fc, so only round-off and the least-squares
   * fit remain: tolerance 1e-4 (a design without pre-warping would give ~0.49 here) */
  response(fc, fc, &g, &ph);
  printf("10 Hz (fc): gain %.7f, phase %.2e rad\n", g, ph);
  CHECK_NEAR(g, 0.5, 1e-4, 0);
  CHECK_NEAR(ph, 0.0, 1e-4, 0);

  /* 3 Hz: G = 1/(1 + 0.3^6) = 0.99927 (analog prototype; the bilinear warping at f << fs
   * changes it by < 1e-5) -- tolerance 1e-4 */
  response(3, fc, &g, &ph);
  printf("3 Hz: gain %.7f (analog 1/(1+0.3^6) = %.7f)\n", g, 1 / (1 + pow(0.3, 6)));
  CHECK_NEAR(g, 1 / (1 + pow(0.3, 6)), 1e-4, 0);

  /* well above: 50 Hz = 5 fc, G = 1/(1 + 5^6) = 6.4e-5; bilinear warping only attenuates
   * more above fc. Bound 1e-4 (a single pass would leave 8e-3, a 2nd-order filter 1.6e-3) */
  response(50, fc, &g, &ph);
  printf("50 Hz: gain %.3e (analog %.3e)\n", g, 1 / (1 + pow(5, 6)));
  CHECK(g < 1e-4);

  /* peak positions unchanged: a symmetric Gaussian pulse (sd 50 ms) centred at 2.000 s keeps
   * its peak at the same sample, and its centroid moves by < 1e-6 s (a causal one-way filter
   * would delay it by its group delay, ~ 1/(2 pi fc) * 2 = 32 ms at DC for 3rd order) */
  static double y[N];
  for (int i = 0; i < N; i++) {
    double t = i / FS - 2.0;
    y[i] = exp(-0.5 * t * t / (0.05 * 0.05));
  }
  CHECK_STATUS(dyn_lowpass_butter3(y, N, 1 / FS, fc, NULL), DYN_OK);
  int imax = 0;
  double sw = 0, swt = 0;
  for (int i = 0; i < N; i++) {
    if (y[i] > y[imax]) imax = i;
    sw += y[i];
    swt += y[i] * i / FS;
  }
  printf("pulse: peak at sample %d (2000 expected), centroid %.9f s\n", imax, swt / sw);
  CHECK(imax == 2000);
  CHECK_NEAR(swt / sw, 2.0, 1e-6, 0);

  /* constant input passes unchanged (DC gain 1, steady-state start): tolerance 1e-12 */
  for (int i = 0; i < N; i++) y[i] = 3.25;
  CHECK_STATUS(dyn_lowpass_butter3(y, N, 1 / FS, fc, NULL), DYN_OK);
  CHECK_NEAR(y[0], 3.25, 1e-12, 0);
  CHECK_NEAR(y[N / 2], 3.25, 1e-12, 0);
  CHECK_NEAR(y[N - 1], 3.25, 1e-12, 0);

  /* bad arguments: cut-off at or above Nyquist, too few samples */
  dyn_error err;
  CHECK_STATUS(dyn_lowpass_butter3(y, N, 1 / FS, 500, &err), DYN_ERR_DATA);
  CHECK_STR_CONTAINS(err.message, "Nyquist");
  CHECK_STATUS(dyn_lowpass_butter3(y, 3, 1 / FS, fc, &err), DYN_ERR_DATA);
  return check_summary();
}
