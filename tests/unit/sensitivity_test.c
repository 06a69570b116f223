/* sensitivity_test.c -- dyn_sensitivity_run (src/tools/sensitivity.c, c_api/dynsim_sensitivity.h):
 * 1. the nominal case is the inverse-dynamics run: its peak |tau|, time of peak and RMS equal
 *    those computed from dyn_run_params' own output for the same params;
 * 2. perturbations of size zero (offset 0, cut-off = the column's own 10 Hz, time scale 1)
 *    reproduce the nominal bit for bit (same code path, determinism);
 * 3. the time-scale case rests on a property of the docs/model.md#gcv-smoothing smoothing spline:
 *    data stamped t/k and smoothed at k f_c give exactly the time-scaled spline (p scales as k^-5,
 *    which is what the GCVSPL penalty needs for the fit to be invariant), checked directly here;
 * 4. noise: seeded and deterministic, sd > 0, trials counted; a different seed differs;
 * 5. errors: unknown gencoord, sigma <= 0, k <= 0, uninitialised def, a forward params file. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim.h"
#include "dynsim_io.h"
#include "dynsim_sensitivity.h"
#include "dynsim_tools.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define P "data/params_inverse.txt"

static const dyn_sens_stat *stat(const dyn_sensitivity_result *r, int ic, int iq) {
  return &r->stat[(size_t)ic * r->nq + iq];
}

static int same_stats(const dyn_sensitivity_result *r, int ic) {
  for (int i = 0; i < r->nq; i++) {
    const dyn_sens_stat *a = stat(r, 0, i), *b = stat(r, ic, i);
    if (a->peak != b->peak || a->t_peak_s != b->t_peak_s || a->rms != b->rms) return 0;
  }
  return 1;
}

static void test_nominal_is_the_run(void) {
  dyn_error err;
  dyn_sens_case c[3] = {{DYN_SENS_OFFSET, "hip_flexion", 0.0},
                        {DYN_SENS_CUTOFF, NULL, 10.0}, /* inverse.ktx columns are _gcv_10 */
                        {DYN_SENS_TIME_SCALE, NULL, 1.0}};
  dyn_sensitivity_def d = dyn_sensitivity_def_default();
  d.cases = c;
  d.ncase = 3;
  dyn_sensitivity_result r;
  dyn_status st = dyn_sensitivity_run(P, &d, &r, &err);
  if (st) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  CHECK_STATUS(st, DYN_OK);
  if (st) return;
  CHECK(r.ncase == 4 && r.nq == 2);
  CHECK(r.kind[0] == DYN_SENS_NOMINAL && !strcmp(r.labels[0], "nominal"));
  CHECK(!strcmp(r.labels[1], "offset hip_flexion +0 deg"));
  CHECK(!strcmp(r.labels[2], "cutoff 10 Hz"));
  CHECK(!strcmp(r.labels[3], "time x1"));
  for (int ic = 1; ic < 4; ic++) CHECK(same_stats(&r, ic)); /* == on purpose: determinism */

  /* the same numbers from dyn_run_params' output motion (written into a temp dir) */
  char dir[64] = "/tmp/dynsim_sens_XXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  dyn_run_def rd = dyn_run_def_default();
  rd.output_dir = dir;
  dyn_run_result run;
  CHECK_STATUS(dyn_run_params(P, &rd, &run, &err), DYN_OK);
  remove(run.output_motion);
  remove(run.output_kinetics);
  CHECK(rmdir(dir) == 0);
  const int it = dyn_motion_find_column(&run.motion, "time");
  for (int i = 0; i < 2; i++) {
    char name[64];
    snprintf(name, sizeof name, "%s_torque", r.q_names[i]);
    int c2 = dyn_motion_find_column(&run.motion, name);
    CHECK(c2 >= 0);
    if (c2 < 0) continue;
    double peak = -1, tp = 0, ss = 0;
    for (int row = 0; row < run.motion.nrow; row++) {
      double v = run.motion.data[(size_t)row * run.motion.ncol + c2];
      if (fabs(v) > peak) {
        peak = fabs(v);
        tp = run.motion.data[(size_t)row * run.motion.ncol + it];
      }
      ss += v * v;
    }
    printf("nominal %s: peak %.6f N m at %.2f s, RMS %.6f N m\n", r.q_names[i],
           stat(&r, 0, i)->peak, stat(&r, 0, i)->t_peak_s, stat(&r, 0, i)->rms);
    /* same functions, same engine, same frames: round-off only (1e-12 relative) */
    CHECK_NEAR(stat(&r, 0, i)->peak, peak, 0, 1e-12);
    CHECK_NEAR(stat(&r, 0, i)->t_peak_s, tp, 1e-12, 0);
    CHECK_NEAR(stat(&r, 0, i)->rms, sqrt(ss / run.motion.nrow), 0, 1e-12);
    CHECK(r.nframe == run.motion.nrow);
  }
  dyn_run_result_free(&run);
  dyn_sensitivity_result_free(&r);
}

static void test_time_scaled_spline(void) {
  /* f fitted to (x, y) at fc; g fitted to (x/k, y) at k fc: g(t/k) = f(t), g'(t/k) = k f'(t).
   * GCVSPL minimises sum (y - s)^2 + p int (s''')^2 dx; with x' = x/k the integral scales by
   * k^5, and p(k fc, T/k) = p(fc, T) / k^5 -- the same problem, so the same spline up to
   * round-off in the band solver (tolerance 1e-9 relative to the data scale of 1). */
  const int n = 60;
  const double k = 1.1, fc = 10;
  dyn_function f, g;
  memset(&f, 0, sizeof f);
  memset(&g, 0, sizeof g);
  f.n = g.n = n;
  f.x = malloc(sizeof(double) * n);
  f.y = malloc(sizeof(double) * n);
  g.x = malloc(sizeof(double) * n);
  g.y = malloc(sizeof(double) * n);
  for (int i = 0; i < n; i++) {
    f.x[i] = 0.01 * i;
    g.x[i] = f.x[i] / k;
    f.y[i] = g.y[i] = sin(2 * M_PI * 2 * f.x[i]) + 0.05 * ((i * 7919) % 13 - 6) / 6.0;
  }
  CHECK_STATUS(dyn_function_fit_gcv(&f, fc, NULL), DYN_OK);
  CHECK_STATUS(dyn_function_fit_gcv(&g, k * fc, NULL), DYN_OK);
  double worst = 0, worst_d = 0;
  for (double t = 0; t <= 0.59; t += 0.0037) {
    double fd, gd;
    double fv = dyn_function_eval(&f, t, &fd, NULL), gv = dyn_function_eval(&g, t / k, &gd, NULL);
    worst = fmax(worst, fabs(fv - gv));
    worst_d = fmax(worst_d, fabs(gd - k * fd) / (k * 2 * M_PI * 2));
  }
  printf("time-scaled spline: worst |g(t/k) - f(t)| = %.2e, derivative %.2e (relative)\n", worst,
         worst_d);
  CHECK(worst < 1e-9);
  CHECK(worst_d < 1e-9);
  dyn_function_free(&f);
  dyn_function_free(&g);
}

static void test_noise(void) {
  dyn_error err;
  dyn_sens_case c[2] = {{DYN_SENS_NOISE, NULL, 0.5 * M_PI / 180},
                        {DYN_SENS_NOISE, "knee_flexion", 0.5 * M_PI / 180}};
  dyn_sensitivity_def d = dyn_sensitivity_def_default();
  d.cases = c;
  d.ncase = 2;
  d.trials = 6;
  d.seed = 42;
  dyn_sensitivity_result a, b, o;
  CHECK_STATUS(dyn_sensitivity_run(P, &d, &a, &err), DYN_OK);
  CHECK_STATUS(dyn_sensitivity_run(P, &d, &b, &err), DYN_OK);
  d.seed = 43;
  CHECK_STATUS(dyn_sensitivity_run(P, &d, &o, &err), DYN_OK);
  if (a.stat && b.stat && o.stat) {
    CHECK(a.ntrial[1] == 6 && a.ntrial[0] == 1);
    CHECK(!strcmp(a.labels[1], "noise all 0.5 deg"));
    CHECK(!strcmp(a.labels[2], "noise knee_flexion 0.5 deg"));
    /* deterministic: == on purpose */
    CHECK(memcmp(a.stat, b.stat, sizeof *a.stat * (size_t)a.ncase * a.nq) == 0);
    /* another seed: other deviates, other means (a tie to all digits is not credible) */
    CHECK(stat(&a, 1, 0)->peak != stat(&o, 1, 0)->peak);
    /* noise spreads the results (sd > 0) and is not a no-op */
    CHECK(stat(&a, 1, 0)->peak_sd > 0 && stat(&a, 1, 1)->rms_sd > 0);
    CHECK(stat(&a, 1, 0)->rms != stat(&a, 0, 0)->rms);
    printf("noise 0.5 deg x 6: hip peak %.3f +- %.3f N m (nominal %.3f)\n", stat(&a, 1, 0)->peak,
           stat(&a, 1, 0)->peak_sd, stat(&a, 0, 0)->peak);
  }
  dyn_sensitivity_result_free(&a);
  dyn_sensitivity_result_free(&b);
  dyn_sensitivity_result_free(&o);
}

static void test_errors(void) {
  dyn_error err;
  dyn_sensitivity_result r;
  dyn_sensitivity_def d = dyn_sensitivity_def_default();
  dyn_sens_case bad[4] = {{DYN_SENS_OFFSET, "ankle", 0.01},
                          {DYN_SENS_NOISE, NULL, 0.0},
                          {DYN_SENS_TIME_SCALE, NULL, -1},
                          {DYN_SENS_CUTOFF, NULL, 0}};
  const char *msg[4] = {"unknown gencoord \"ankle\"", "noise sigma must be finite and > 0",
                        "time scale must be > 0", "cut-off (Hz) must be > 0"};
  for (int i = 0; i < 4; i++) {
    d.cases = &bad[i];
    d.ncase = 1;
    CHECK_STATUS(dyn_sensitivity_run(P, &d, &r, &err), DYN_ERR_BAD_ARG);
    CHECK_STR_CONTAINS(err.message, msg[i]);
    CHECK(r.stat == NULL && r.ncase == 0); /* zeroed on failure */
  }
  dyn_sensitivity_def raw;
  memset(&raw, 0, sizeof raw);
  CHECK_STATUS(dyn_sensitivity_run(P, &raw, &r, &err), DYN_ERR_BAD_ARG);
  /* data/params.txt is a forward template: no kinetics file */
  CHECK_STATUS(dyn_sensitivity_run("data/params.txt", NULL, &r, &err), DYN_ERR_MISSING);
  CHECK_STR_CONTAINS(err.message, "inverse-dynamics params file");
  /* the run's own file:line errors come through */
  d = dyn_sensitivity_def_default();
  CHECK_STATUS(dyn_sensitivity_run("tests/io/bad/run_time.txt", &d, &r, &err), DYN_ERR_DATA);
  CHECK_STR_CONTAINS(err.file, "run_time.ktx");
  CHECK(err.line == 13);
}

int main(void) {
  test_nominal_is_the_run();
  test_time_scaled_spline();
  test_noise();
  test_errors();
  return check_summary();
}
