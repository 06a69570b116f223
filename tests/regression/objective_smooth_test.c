/* objective_smooth_test.c -- issue 18 part 1: the optimizer's objective is smooth in a pulse
 * time once the integrator stops exactly at the pulse edges (the optimizer's sims declare them,
 * dyn_sim_def.discontinuity_s). Slow (ctest label `slow`): 2 x 201 short simulations.
 *
 * Target: a forward run (dyn_optimizer_save -> dyn_run_params, the `dynsim run` route) of the
 * kick model over 0 .. 0.4 s with known pulses (rect_fem 0.05-0.20 s @ 0.8, glut_max2 0.20-0.35
 * @ 0.6, med_gas 0.00-0.30 @ 0.6). Scan: rect_fem's onset over +-1 ms around the known one in
 * 0.01 ms steps (201 points, the sampling), the other numbers at their known values;
 * then glut_max2's offset the same way (another muscle and an off-edge: measured 7.4e-6 deg).
 * On another target (the first hand-made kick over 0.4 s) rect_fem's offset scanned
 * the same way gave 2.9e-5 deg, monotone (measured once, 2026-12-22; not part of the test).
 *
 * Expected, from the physics: the motion depends smoothly on the onset (the ODE solution is a
 * smooth function of the time at which a constant input switches on), so the RMS against the
 * target is monotone on each side of its minimum and its second differences at h = 1e-5 s are
 * f'' h^2, far below 1e-4 deg for a slope of ~0.01 deg per ms. What breaks this is integrator
 * noise of the size of its tolerance. Checked, at the optimizer's search tolerance and at its
 * polish tolerance (dyn_optimize_def_default().tolerance and .polish_tolerance, both 1e-7; one
 * scan when they are equal): monotone on each side of the minimum and |second difference| <= 1e-4 deg (the
 * issue's bound) except within 2 samples of the minimum (the RMS has a corner there: |x| at its
 * zero); the objective rises by more than 10 x that bound over 1 ms (a real slope, so the
 * checks can fail). Measured at 1e-7: 7.1e-5 deg with the activations at 1/1000 of the accuracy
 * (docs/model.md#integrators), 2.3e-4 deg without; 1e-8 gives 3.2e-5, 5e-8 5.3e-5, 2e-7 1.4e-4.
 * Measured and printed, not checked: the same scan at 1e-5 (the search tolerance until
 * 2026-12-22), where CVODE's order choices and Newton stopping make the objective jagged at the 1e-2 deg
 * level (docs/muscle-laws.md#excitation-discontinuities-and-the-integrator).  */
#define _DEFAULT_SOURCE
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim_optimize.h"

enum { NS = 201 };

/* scan pulse number j (0: rect_fem's onset, 4: glut_max2's offset) over +-1 ms; returns the
   index of the minimum; fills max |d2| off the minimum and the number of monotonicity breaks */
static int scan(dyn_optimizer *o, const double *xk, int j, double *f, double *maxd2,
                int *breaks) {
  dyn_error err;
  for (int i = 0; i < NS; i++) {
    double x[9];
    memcpy(x, xk, sizeof x);
    x[j] = xk[j] - 1e-3 + i * 1e-5;
    dyn_optimize_eval ev;
    CHECK_STATUS(dyn_optimizer_evaluate(o, x, 9, 0, &ev, NULL, 0, &err), DYN_OK);
    f[i] = ev.objective;
  }
  int imin = 0;
  for (int i = 1; i < NS; i++) imin = f[i] < f[imin] ? i : imin;
  *maxd2 = 0;
  *breaks = 0;
  for (int i = 1; i + 1 < NS; i++) {
    if (abs(i - imin) <= 2) continue;
    *maxd2 = fmax(*maxd2, fabs(f[i + 1] - 2 * f[i] + f[i - 1]));
  }
  for (int i = 0; i + 1 < NS; i++) {
    if (i + 1 <= imin && !(f[i + 1] <= f[i])) (*breaks)++;
    if (i >= imin && !(f[i + 1] >= f[i])) (*breaks)++;
  }
  return imin;
}

int main(void) {
  char tmp[] = "/tmp/dyn_smooth_test_XXXXXX", jnt[PATH_MAX], msl[PATH_MAX];
  char params[300], rest[300], target[300], tmsl[300], tpar[300];
  CHECK(mkdtemp(tmp) != NULL);
  CHECK(realpath("models/kick/kick.jnt", jnt) != NULL);
  CHECK(realpath("models/kick/kick.msl", msl) != NULL);
  snprintf(params, sizeof params, "%s/params.txt", tmp);
  snprintf(rest, sizeof rest, "%s/rest.mot", tmp);
  snprintf(target, sizeof target, "%s/target.mot", tmp);
  snprintf(tmsl, sizeof tmsl, "%s/target.msl", tmp);
  snprintf(tpar, sizeof tpar, "%s/target_params.txt", tmp);
  FILE *fp = fopen(params, "w");
  fprintf(fp, "joint_file %s\nmuscle_file %s\nkinetics_file none\noutput_motion_file none\n"
              "start_time 0.0\nend_time 0.4\nstep_size 0.01\nhip_flexion -10.0 0.0\n"
              "knee_flexion 70.0 0.0\n", jnt, msl);
  fclose(fp);
  fp = fopen(rest, "w");
  fprintf(fp, "name t\ndatacolumns 3\ndatarows 2\nendheader\ntime hip_flexion knee_flexion\n"
              "0 -10 70\n0.4 -10 70\n");
  fclose(fp);
  const double xk[9] = {0.05, 0.20, 0.8, 0.20, 0.35, 0.6, 0.00, 0.30, 0.6};
  dyn_error err;
  dyn_optimizer *o = dyn_optimizer_create(params, rest, NULL, &err);
  CHECK(o != NULL);
  if (!o) return check_summary();
  CHECK_STATUS(dyn_optimizer_save(o, xk, 9, tmsl, target, tpar, NULL, &err), DYN_OK);
  dyn_optimizer_destroy(o);

  static double f[NS];
  double maxd2;
  int breaks;
  dyn_optimize_def d = dyn_optimize_def_default();
  const double tols[2] = {d.tolerance, d.polish_tolerance};
  const char *what[2] = {"search", "polish"};
  int imin = 0;
  const int scanned[2] = {0, 4}; /* rect_fem's onset; glut_max2's offset (another muscle, an
                                    off-edge, during the knee's swing) */
  const char *sname[2] = {"rect_fem onset", "glut_max2 offset"};
  for (int k = 0; k < 2; k++) {
    if (k == 1 && tols[1] == tols[0]) break; /* the same accuracy: the same scans */
    d.tolerance = tols[k];
    o = dyn_optimizer_create(params, target, &d, &err);
    CHECK(o != NULL);
    if (!o) return check_summary();
    for (int js = 0; js < 2; js++) {
      imin = scan(o, xk, scanned[js], f, &maxd2, &breaks);
      printf("accuracy %g (%s%s), %s: minimum %.3g deg at %+.2f ms; f(-1 ms) %.5f, f(+1 ms) "
             "%.5f deg; max |second difference| %.2e deg; %d monotonicity breaks\n",
             d.tolerance, what[k], tols[1] == tols[0] ? " and polish" : "", sname[js], f[imin],
             (imin - 100) * 0.01, f[0], f[NS - 1], maxd2, breaks);
      CHECK(maxd2 <= 1e-4);
      CHECK(breaks == 0);
      CHECK(f[0] - f[imin] > 1e-3 && f[NS - 1] - f[imin] > 1e-3);
      CHECK(abs(imin - 100) <= 20); /* the minimum near the known time (within 0.2 ms) */
    }
    dyn_optimizer_destroy(o);
  }

  d.tolerance = 1e-5; /* the former search tolerance: measured only (see the header) */
  o = dyn_optimizer_create(params, target, &d, &err);
  CHECK(o != NULL);
  if (!o) return check_summary();
  imin = scan(o, xk, 0, f, &maxd2, &breaks);
  printf("accuracy %g (not checked), rect_fem onset: minimum %.3g deg at onset %+.2f ms; max |second "
         "difference| %.2e deg; %d monotonicity breaks\n", d.tolerance, f[imin],
         (imin - 100) * 0.01, maxd2, breaks);
  dyn_optimizer_destroy(o);
  CHECK(check_remove_dir(tmp) == 0);
  return check_summary();
}
