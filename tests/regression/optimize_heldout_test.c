/* optimize_heldout_test.c -- issue 11's held-out test, 10 of its kicks (slow: ctest label
 * `slow`, left out of the sanitizer run). Kicks 0 .. 9 of tests/regression/random_kicks.h
 * (generator seed 11, pulses drawn in the boxes) are made by forward runs of
 * data/params_forward.txt (dyn_optimizer_save -> dyn_run_params, the `dynsim run` route), and
 * dyn_optimizer_run with the defaults of `dynsim optimize` (seed 1) must find excitations that
 * reproduce each to RMS <= 0.5 deg at the params' tolerance, on at least 9 of the 10 (the
 * issue's rate: 19 of 20). The search never sees the known pulses; only the motion is checked
 * (several pulse sets can make nearly the same motion). Also: the final RMS is never worse
 * than the static guess's, and the guess and its residuals are reported.
 * Measured: see benchmarks/README.md (the same kicks are the first 10 of the 50-kick run).
 * With the horizon-continuation polish (2026-12-22, same calls from a scratch driver, load 4-7):
 * 10 of 10, kick 1 at 0.379 deg after the whole budget (a nearby local minimum), the others
 * below 0.005 deg after 102-323 simulations; kick 5 (1.09 deg before) 0.0005 deg. */
#define _DEFAULT_SOURCE
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim_optimize.h"
#include "regression/random_kicks.h"

int main(void) {
  char tmp[] = "/tmp/dyn_heldout_test_XXXXXX", rest[300], params[PATH_MAX];
  CHECK(mkdtemp(tmp) != NULL);
  CHECK(realpath("data/params_forward.txt", params) != NULL);
  snprintf(rest, sizeof rest, "%s/rest.mot", tmp);
  FILE *f = fopen(rest, "w");
  fprintf(f, "name t\ndatacolumns 3\ndatarows 2\nendheader\ntime hip_flexion knee_flexion\n"
             "0 -10 70\n1 -10 70\n");
  fclose(f);
  int ok = 0, n = 0;
  for (int k = 0; k < 10; k++) {
    double xk[9];
    char mot[600];
    dyn_error err;
    CHECK_STATUS(random_kick_write(params, rest, tmp, 11, k, xk, mot, sizeof mot, &err), DYN_OK);
    dyn_optimize_def d = dyn_optimize_def_default();
    d.threads = 2;
    dyn_optimizer *o = dyn_optimizer_create(params, mot, &d, &err);
    CHECK(o != NULL);
    if (!o) continue;
    dyn_optimize_result r;
    CHECK_STATUS(dyn_optimizer_run(o, NULL, &r, &err), DYN_OK);
    printf("kick %d: static guess %.3f deg (%d/%d rows feasible, residual <= %.2f N m) -> %.4f "
           "deg, %ld evaluations, %d CMA-ES runs, %.1f s\n", k, r.static_eval.rms_deg,
           r.static_nfeasible, r.static_nframe, r.static_max_residual_Nm, r.best.rms_deg,
           r.evaluations, r.cmaes_runs, r.wall_s);
    CHECK(r.has_static && r.static_nframe == 101);
    CHECK(!r.best.failed && isfinite(r.best.rms_deg));
    /* the search keeps the best it saw: never worse than its start (0.05 deg: the final value
       is at the params' tolerance 1e-6, the guess's at the search tolerance, 1e-7) */
    CHECK(r.best.rms_deg <= r.static_eval.rms_deg + 0.05);
    CHECK(r.evaluations <= d.max_evals + 3);
    for (int j = 0; j < 3; j++) CHECK(r.x[3 * j] <= r.x[3 * j + 1]);
    ok += r.best.rms_deg <= 0.5;
    n++;
    dyn_optimize_result_free(&r);
    dyn_optimizer_destroy(o);
  }
  printf("held-out kicks: %d of %d at RMS <= 0.5 deg\n", ok, n);
  CHECK(n == 10);
  CHECK(ok >= 9); /* issue 11: 19 of 20, i.e. at most one miss in ten */
  if (check_remove_dir(tmp) != 0) fprintf(stderr, "could not remove %s\n", tmp);
  return check_summary();
}
