/* gcv_test.c -- the quintic GCV smoothing spline (dyn_gcv_smoothing_parameter,
 * dyn_function_fit_gcv; docs/model.md#gcv-smoothing, Woltring's GCVSPL through Simbody's
 * SplineFitter).
 *
 * 1. The cut-off -> p formula against the two numbers printed in docs/model.md#gcv-smoothing.
 * 2. Smoothing a known signal plus seeded Gaussian noise recovers the signal and its
 *    derivative, to the accuracy a 10 Hz low-pass can give (derivation of each bound below).
 * 3. A long, densely sampled sine at f_c is scaled by ~1/sqrt(2) in one pass (the spline acts
 *    like H(w) = 1 / (1 + (w / w0)^6) with H(w_c) = 1/sqrt(2), docs/model.md#gcv-smoothing).
 * 4. p = 0 (cut-off <= 0) interpolates the data.
 * Prints the measured numbers so that a reviewer sees the margins. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dynsim.h"
#include "dynsim_io.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* seeded standard normal deviates (splitmix64 + Box-Muller): the test's own, fixed stream */
static unsigned long long rng_state = 12345;
static double uniform01(void) {
  unsigned long long z = (rng_state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}
static double normal01(void) {
  return sqrt(-2 * log(uniform01())) * cos(2 * M_PI * uniform01());
}

/* a function with n samples at fs Hz from t = 0 */
static void make_samples(dyn_function *f, int n, double fs) {
  memset(f, 0, sizeof *f);
  f->id = -1;
  f->n = n;
  f->x = malloc(sizeof(double) * (size_t)n);
  f->y = malloc(sizeof(double) * (size_t)n);
  for (int i = 0; i < n; i++) f->x[i] = i / fs;
}

/* least-squares amplitude of the f_hz sinusoid in g(t) on [ta, tb], sampled every dt */
static double amplitude(const dyn_function *f, double f_hz, double ta, double tb, double dt) {
  double sc = 0, ss = 0, cc = 0, ys = 0, yc = 0;
  for (double t = ta; t <= tb; t += dt) {
    double y = dyn_function_eval(f, t, NULL, NULL), s = sin(2 * M_PI * f_hz * t),
           c = cos(2 * M_PI * f_hz * t);
    ss += s * s;
    cc += c * c;
    sc += s * c;
    ys += y * s;
    yc += y * c;
  }
  /* solve [ss sc; sc cc] [a; b] = [ys; yc] */
  double det = ss * cc - sc * sc, a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
  return sqrt(a * a + b * b);
}

static void test_formula(void) {
  /* docs/model.md#gcv-smoothing prints 6.732015e-10 and 8.657427e-09: agree to half a unit of the
   * last printed digit (0.5e-16 and 0.5e-15) */
  double p1 = dyn_gcv_smoothing_parameter(10, 0.01), p2 = dyn_gcv_smoothing_parameter(6, 1.0 / 60);
  printf("p(10 Hz, 100 Hz) = %.7e, p(6 Hz, 60 Hz) = %.7e\n", p1, p2);
  CHECK_NEAR(p1, 6.732015e-10, 0.5e-16, 0);
  CHECK_NEAR(p2, 8.657427e-09, 0.5e-15, 0);
  /* the formula by hand: (sqrt 2 - 1) / (T (2 pi fc)^6), and 0 for fc <= 0 */
  CHECK_NEAR(p1, (sqrt(2) - 1) / (0.01 * pow(2 * M_PI * 10, 6)), 0, 1e-14);
  CHECK(dyn_gcv_smoothing_parameter(0, 0.01) == 0);
  CHECK(dyn_gcv_smoothing_parameter(-1, 0.01) == 0);
}

static void test_noisy_signal(void) {
  /* truth g(t) = sin(2 pi t) + 0.5 sin(2 pi 2.5 t) over 3 s at 100 Hz, plus N(0, sigma^2),
   * sigma = 0.01; smoothed at 10 Hz as the lab smooths its angles */
  const int n = 300;
  const double fs = 100, sigma = 0.01, fc = 10;
  dyn_function f;
  make_samples(&f, n, fs);
  rng_state = 12345;
  for (int i = 0; i < n; i++) {
    double t = f.x[i];
    f.y[i] = sin(2 * M_PI * t) + 0.5 * sin(2 * M_PI * 2.5 * t) + sigma * normal01();
  }
  CHECK_STATUS(dyn_function_fit_gcv(&f, fc, NULL), DYN_OK);
  CHECK(f.kind == DYN_FUNC_GCV);
  /* error of the fit and of its derivative against the truth, in the middle (0.5 .. 2.5 s,
   * away from the end effects of the natural-spline boundary), on a 1 ms grid */
  double se = 0, sv = 0, sraw = 0;
  int k = 0;
  for (double t = 0.5; t <= 2.5; t += 0.001, k++) {
    double d1;
    double y = dyn_function_eval(&f, t, &d1, NULL);
    double g = sin(2 * M_PI * t) + 0.5 * sin(2 * M_PI * 2.5 * t);
    double gd = 2 * M_PI * cos(2 * M_PI * t) + 0.5 * 2 * M_PI * 2.5 * cos(2 * M_PI * 2.5 * t);
    se += (y - g) * (y - g);
    sv += (d1 - gd) * (d1 - gd);
  }
  for (int i = 50; i < 250; i++) {
    double g = sin(2 * M_PI * f.x[i]) + 0.5 * sin(2 * M_PI * 2.5 * f.x[i]);
    sraw += (f.y[i] - g) * (f.y[i] - g);
  }
  double rms = sqrt(se / k), rms_v = sqrt(sv / k), rms_raw = sqrt(sraw / 200);
  printf("noisy signal: raw noise RMS %.5f, fit error RMS %.5f (%.2f sigma), derivative error "
         "RMS %.4f /s\n", rms_raw, rms, rms / sigma, rms_v);
  /* white noise of sd sigma spread evenly over 0 .. 50 Hz passes a low-pass of |H|^2 =
   * 1/(1 + (f/f0)^6)^2 (f0 = 10.6 Hz for fc = 10 Hz) with noise bandwidth ~ 0.93 f0 ~ 9.9 Hz,
   * so the residual is ~ sigma sqrt(9.9/50) = 0.44 sigma; the signal (<= 2.5 Hz) passes with
   * |1 - H| < 2e-4 of its amplitude (< 0.03 sigma). Bound: 0.6 sigma (a wrong p by 2x in the
   * cut-off moves the residual by ~ sqrt 2, i.e. beyond it; no smoothing gives 1 sigma). */
  CHECK(rms < 0.6 * sigma);
  /* derivative: the noise passed, differentiated: sigma 2 pi sqrt(int_0^fc f^2 df / 50 Hz) =
   * sigma 2 pi sqrt(fc^3 / 150) = 0.16 /s for a brick-wall filter at 10 Hz; the smooth roll-off
   * passes a little more. Bound 0.25 /s = 1.6 % of the truth's peak slope (15.7 /s). */
  CHECK(rms_v < 0.25);
  dyn_function_free(&f);
}

static void test_sine_at_cutoff(void) {
  /* a sine at f_c = 10 Hz sampled at 1000 Hz (fc/fs = 0.01: the Butterworth equivalence of
   * docs/model.md#gcv-smoothing is derived for fc << fs) and at the lab's 100 Hz, for 4 s;
   * amplitude measured by least squares in 1 .. 3 s, away from the end effects of the
   * natural-spline boundary */
  const double fc = 10;
  const double fss[2] = {1000, 100};
  for (int j = 0; j < 2; j++) {
    const double fs = fss[j];
    const int n = (int)(4 * fs);
    dyn_function f;
    make_samples(&f, n, fs);
    for (int i = 0; i < n; i++) f.y[i] = sin(2 * M_PI * fc * f.x[i]);
    CHECK_STATUS(dyn_function_fit_gcv(&f, fc, NULL), DYN_OK);
    double amp = amplitude(&f, fc, 1.0, 3.0, 1.0 / fs);
    printf("sine at f_c = 10 Hz, fs = %g Hz: amplitude after one pass %.7f (1/sqrt 2 = %.7f)\n",
           fs, amp, 1 / sqrt(2));
    /* H = 1/(1 + x), x = (w/w0)^6 = p (2 pi fc)^6 T: at x = sqrt 2 - 1, dH/dx = -1/(1 + x)^2
     * = -0.5, so an error e in p moves the amplitude by 0.5 * 0.414 e = 0.21 e. The
     * equivalence is the continuous-time limit; its sampling error is expected O((fc/fs)^2)
     * -- measured 1e-8 at fc/fs = 0.01 and 5e-7 at the lab's fc/fs = 0.1. Tolerance 1e-4
     * (then p is right to ~0.05 %, and one pass vs OpenSim's two -- amplitude 0.5 -- is far
     * outside). */
    CHECK_NEAR(amp, 1 / sqrt(2), 1e-4, 0);
    dyn_function_free(&f);
  }
}

static void test_interpolation(void) {
  /* p = 0: the spline goes through the data (GCVSPL clamps p e to >= 1e-15, so "through"
   * means to ~1e-12 of the data scale; tolerance 1e-9) */
  const int n = 40;
  dyn_function f;
  make_samples(&f, n, 100);
  rng_state = 99;
  for (int i = 0; i < n; i++) f.y[i] = normal01();
  CHECK_STATUS(dyn_function_fit_gcv(&f, 0, NULL), DYN_OK);
  double worst = 0;
  for (int i = 0; i < n; i++) {
    double e = fabs(dyn_function_eval(&f, f.x[i], NULL, NULL) - f.y[i]);
    if (e > worst) worst = e;
  }
  printf("p = 0: worst |s(x_i) - y_i| = %.3g\n", worst);
  CHECK(worst < 1e-9);
  /* cut-off -1 (a bare `_gcv` tag, docs/formats.md#ktx-element-names) is also interpolating */
  CHECK_STATUS(dyn_function_fit_gcv(&f, -1, NULL), DYN_OK);
  CHECK_NEAR(dyn_function_eval(&f, f.x[7], NULL, NULL), f.y[7], 1e-9, 0);
  dyn_function_free(&f);

  /* bad input: fewer than 6 samples, non-increasing x (docs/model.md#gcv-smoothing: GCVSPL error
   * codes 1, 2) */
  dyn_error err;
  make_samples(&f, 5, 100);
  for (int i = 0; i < 5; i++) f.y[i] = i;
  CHECK_STATUS(dyn_function_fit_gcv(&f, 10, &err), DYN_ERR_DATA);
  dyn_function_free(&f);
  make_samples(&f, 8, 100);
  for (int i = 0; i < 8; i++) f.y[i] = i;
  f.x[4] = f.x[3];
  CHECK_STATUS(dyn_function_fit_gcv(&f, 10, &err), DYN_ERR_DATA);
  CHECK_STR_CONTAINS(err.message, "increasing");
  dyn_function_free(&f);
}

int main(void) {
  test_formula();
  test_noisy_signal();
  test_sine_at_cutoff();
  test_interpolation();
  return check_summary();
}
