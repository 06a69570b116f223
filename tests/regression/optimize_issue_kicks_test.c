/* optimize_issue_kicks_test.c -- the three kicks issue 11 made by hand, found by the default
 * search (slow: ctest label `slow`). Pulses (rect_fem / glut_max2 / med_gas, onset-offset s @
 * level):
 *   1: 0.05-0.25 @ 0.8 / 0.30-0.60 @ 0.7 / 0.00-0.50 @ 0.6
 *   2: 0.00-0.35 @ 0.6 / 0.40-0.75 @ 0.4 / 0.10-0.80 @ 0.9
 *   3: 0.02-0.20 @ 1.0 / 0.25-0.55 @ 0.9 / 0.00-0.60 @ 0.5
 * Each target is made the way the held-out test makes its kicks (dyn_optimizer_save ->
 * dyn_run_params, the `dynsim run` route) from data/params_forward.txt (1 s, 101 rows), then
 * dyn_optimizer_run with the defaults of `dynsim optimize` (seed 1, 2 threads) must reproduce it.
 * The search never sees the pulses.
 *
 * Checked, per kick:
 *  - RMS <= 0.5 deg at the params' tolerance (issue 11's bound);
 *  - every found onset and offset within 5 ms and every level within 0.02 of the known pulse.
 *    Why these: the targets are exact for their 9 numbers, and on these kicks the search lands
 *    on them -- measured (seed 1, 2 threads) to 1e-4 of the truth, RMS 0.0009, 0.0003 and
 *    0.0006 deg -- so the fit is unique here and no --restarts spread is needed. The bounds are
 *    50 times that agreement yet tell another pattern apart: on kick 1, moving one number of the
 *    truth to the static guess's value (0.02-0.06 of a level, 10-30 ms of an edge) costs
 *    0.42-0.90 deg RMS for a level and 0.45-3.5 deg for an edge.
 * Measured before the horizon-continuation polish (dynsim_optimize.h, step 2): kick 1 ended at
 * 2.09 deg after the whole 2000-simulation budget (rect_fem level pinned at 1.0, glut_max2
 * 0.31-0.54 @ 0.93); kicks 2 and 3 as now. After: 369, 80 and 179 simulations (kick 1 via the
 * two-stage continuation), 28, 7 and 18 s wall at load average 11-12 on 2 cores, 10, 2.3 and
 * 5.1 s at load 4.5. */
#define _DEFAULT_SOURCE
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim_optimize.h"

static const char *const lab[3] = {"rect_fem", "glut_max2", "med_gas"};
static const double kicks[3][9] = {{0.05, 0.25, 0.8, 0.30, 0.60, 0.7, 0.00, 0.50, 0.6},
                                   {0.00, 0.35, 0.6, 0.40, 0.75, 0.4, 0.10, 0.80, 0.9},
                                   {0.02, 0.20, 1.0, 0.25, 0.55, 0.9, 0.00, 0.60, 0.5}};

int main(void) {
  char tmp[] = "/tmp/dyn_issue_kicks_XXXXXX", params[PATH_MAX];
  CHECK(mkdtemp(tmp) != NULL);
  CHECK(realpath("data/params_forward.txt", params) != NULL);
  for (int k = 0; k < 3; k++) {
    char mot[400], msl[400], par[400];
    snprintf(mot, sizeof mot, "%s/kick%d.mot", tmp, k + 1);
    snprintf(msl, sizeof msl, "%s/kick%d.msl", tmp, k + 1);
    snprintf(par, sizeof par, "%s/kick%d_params.txt", tmp, k + 1);
    dyn_error err;
    dyn_optimize_def d = dyn_optimize_def_default();
    d.muscles = lab;
    d.nmuscle = 3;
    /* data/kick.mot: any target over the params' span (only its span sets the run's length) */
    dyn_optimizer *o = dyn_optimizer_create(params, "data/kick.mot", &d, &err);
    CHECK(o != NULL);
    if (!o) return check_summary();
    CHECK_STATUS(dyn_optimizer_save(o, kicks[k], 9, msl, mot, par, NULL, &err), DYN_OK);
    dyn_optimizer_destroy(o);

    d = dyn_optimize_def_default();
    d.threads = 2;
    o = dyn_optimizer_create(params, mot, &d, &err);
    CHECK(o != NULL);
    if (!o) return check_summary();
    dyn_optimize_result r;
    CHECK_STATUS(dyn_optimizer_run(o, NULL, &r, &err), DYN_OK);
    printf("issue kick %d: guess %.3f deg -> %.4f deg (hip %.4f, knee %.4f), %ld simulations "
           "(%ld LM), %d CMA-ES runs, %.1f s wall\n", k + 1, r.static_eval.rms_deg,
           r.best.rms_deg, r.rms_coord_deg[0], r.rms_coord_deg[1], r.evaluations,
           r.local_evaluations, r.cmaes_runs, r.wall_s);
    CHECK(!r.best.failed);
    CHECK(r.best.rms_deg <= 0.5);
    CHECK(r.nx == 9 && r.ncoord == 2);
    CHECK(r.evaluations <= d.max_evals + 3);
    for (int j = 0; j < 3; j++) {
      const double *f = r.x + 3 * j, *t = kicks[k] + 3 * j;
      printf("  %-10s found %.4f %.4f %.4f   known %.4f %.4f %.4f\n", lab[j], f[0], f[1], f[2],
             t[0], t[1], t[2]);
      CHECK(fabs(f[0] - t[0]) <= 5e-3);
      CHECK(fabs(f[1] - t[1]) <= 5e-3);
      CHECK(fabs(f[2] - t[2]) <= 0.02);
    }
    dyn_optimize_result_free(&r);
    dyn_optimizer_destroy(o);
  }
  if (check_remove_dir(tmp) != 0) fprintf(stderr, "could not remove %s\n", tmp);
  return check_summary();
}
