/* optimize_nodes_test.c -- `--excitation nodes:N` (dyn_optimize_def.nodes) recovers a motion
 * made by known node excitations (issue 11 item 3; slow: ctest label `slow`, bounded budget).
 *
 * The target is made by the `dynsim run` route: dyn_optimizer_save writes the known node values
 * as a linear_function excitation of time into a muscle file and runs the params copy with
 * dyn_run_params, so the target does not come from the optimizer's own excitation callback.
 * Known excitations (kick model, 0 .. 0.4 s, hip -10 deg, knee 70 deg at rest; 4 nodes at
 * 0, 0.1333, 0.2667, 0.4 s): rect_fem 0.2 0.9 0.5 0.1, med_gas 0.6 0.2 0.4 0.8; every other
 * muscle off (kick.msl). The search starts from the static guess, never from the known values.
 *
 * Checks, each with its reason:
 *  - the default method with nodes:4 reproduces the target to RMS <= 0.02 deg at the params'
 *    tolerance (the target is exact for these 8 numbers, so anything above the integrator's
 *    noise, ~1e-3 deg at 1e-6, means the search did not find them; 0.02 leaves room for a
 *    budget-limited stop);
 *  - the found node values match the known ones within 0.05 (an excitation error of 0.05 over
 *    a 0.13 s node interval moves the knee by ~0.1 deg, far above the RMS bound, so a match in
 *    motion implies a match in values to about this size for nodes 1 .. 3; node 0 at t = 0 is
 *    seen through the activation lag only, hence checked at 0.1);
 *  - the static guess in nodes form is a valid start (node values in [0, 1]) and the search
 *    is never worse than it.
 * Budget: max_evals 1200 simulations of 0.4 s on 2 threads. Measured (seed 1, 2 threads, machine
 * at load ~9): guess 1.46 deg -> 0.0008 deg after 108 evaluations (guess + one LM polish, no
 * CMA-ES run needed), 14 s wall; found rect_fem 0.200 0.900 0.500 0.096, med_gas 0.600 0.200
 * 0.400 0.798. The known values score 2e-11 deg: the callback and the linear_function route agree. */
#define _DEFAULT_SOURCE
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim_optimize.h"

int main(void) {
  char tmp[] = "/tmp/dyn_nodes_test_XXXXXX", jnt[PATH_MAX], msl[PATH_MAX];
  char params[300], rest[300], target[300], tmsl[300], tpar[300];
  CHECK(mkdtemp(tmp) != NULL);
  CHECK(realpath("models/kick/kick.jnt", jnt) != NULL);
  CHECK(realpath("models/kick/kick.msl", msl) != NULL);
  snprintf(params, sizeof params, "%s/params.txt", tmp);
  snprintf(rest, sizeof rest, "%s/rest.mot", tmp);
  snprintf(target, sizeof target, "%s/target.mot", tmp);
  snprintf(tmsl, sizeof tmsl, "%s/target.msl", tmp);
  snprintf(tpar, sizeof tpar, "%s/target_params.txt", tmp);
  FILE *f = fopen(params, "w");
  fprintf(f, "joint_file %s\nmuscle_file %s\nkinetics_file none\noutput_motion_file none\n"
             "start_time 0.0\nend_time 0.4\nstep_size 0.01\nhip_flexion -10.0 0.0\n"
             "knee_flexion 70.0 0.0\n", jnt, msl);
  fclose(f);
  f = fopen(rest, "w");
  fprintf(f, "name t\ndatacolumns 3\ndatarows 2\nendheader\ntime hip_flexion knee_flexion\n"
             "0 -10 70\n0.4 -10 70\n");
  fclose(f);
  static const char *const mus[2] = {"rect_fem", "med_gas"};
  const double known[8] = {0.2, 0.9, 0.5, 0.1, 0.6, 0.2, 0.4, 0.8};
  dyn_error err;
  dyn_optimize_def d = dyn_optimize_def_default();
  d.muscles = mus;
  d.nmuscle = 2;
  d.nodes = 4;
  d.threads = 2;
  d.max_evals = 1200;
  dyn_optimizer *o = dyn_optimizer_create(params, rest, &d, &err);
  CHECK(o != NULL);
  if (!o) return check_summary();
  CHECK(dyn_optimizer_nx(o) == 8);
  CHECK_STATUS(dyn_optimizer_save(o, known, 8, tmsl, target, tpar, NULL, &err), DYN_OK);
  dyn_optimizer_destroy(o);

  o = dyn_optimizer_create(params, target, &d, &err);
  CHECK(o != NULL);
  if (!o) return check_summary();
  /* the objective at the known values: the optimizer's callback against the run's motion (two
     routes to the same excitation, so only the integrator separates them) */
  dyn_optimize_eval ek;
  CHECK_STATUS(dyn_optimizer_evaluate(o, known, 8, 1, &ek, NULL, 0, &err), DYN_OK);
  printf("known nodes against the target: %.2e deg\n", ek.rms_deg);
  /* same equations and tolerance, but not the same steps since CVODE is no longer restarted at
     every report (issue 18): measured 1.2e-4 deg at the params' 1e-6 (below 1e-6 while it was
     restarted). An integrator difference, not an excitation one: with the params at 1e-8 and
     1e-10 it fell to 8.6e-6 and 9.3e-8 deg. 1e-3 deg stays 20 x below the fit's bound 0.02. */
  CHECK(ek.rms_deg <= 1e-3);
  dyn_optimize_result r;
  CHECK_STATUS(dyn_optimizer_run(o, NULL, &r, &err), DYN_OK);
  printf("static guess %.3f deg -> %.4f deg, %ld evaluations, %d CMA-ES runs, %.1f s\n",
         r.static_eval.rms_deg, r.best.rms_deg, r.evaluations, r.cmaes_runs, r.wall_s);
  for (int j = 0; j < 2; j++) {
    printf("  %-9s found", mus[j]);
    for (int k = 0; k < 4; k++) printf(" %.3f", r.x[4 * j + k]);
    printf("   guess");
    for (int k = 0; k < 4; k++) printf(" %.3f", r.static_x[4 * j + k]);
    printf("\n");
  }
  CHECK(r.has_static);
  for (int i = 0; i < 8; i++) CHECK(r.static_x[i] >= 0 && r.static_x[i] <= 1);
  CHECK(!r.best.failed);
  CHECK(r.best.rms_deg <= r.static_eval.rms_deg + 0.05);
  CHECK(r.best.rms_deg <= 0.02);
  for (int i = 0; i < 8; i++) CHECK(fabs(r.x[i] - known[i]) <= (i % 4 == 0 ? 0.1 : 0.05));
  CHECK(r.evaluations <= d.max_evals + 3);
  dyn_optimize_result_free(&r);
  dyn_optimizer_destroy(o);
  CHECK(check_remove_dir(tmp) == 0);
  return check_summary();
}
