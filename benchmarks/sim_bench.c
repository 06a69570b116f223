/* sim_bench.c -- wall time of a forward run of any model with its muscle file's excitations
 * (CVODE unless told), for the big benchmark case models/body40 and for the slopes of
 * benchmarks/README.md: right-hand sides, Jacobians, ms per simulated second, us per
 * right-hand side (whole run / rhs: Jacobian difference quotients count as right-hand sides,
 * linear algebra is included), and the ratio to the pure-C reference workload of kick_bench
 * timed right before each run (median of per-run ratios). Prints CSV; never a pass/fail test.
 *   build/benchmarks/sim_bench JNT MSL [runs] [tolerance] [muscles 0|1] [seconds] [integrator]
 * (MSL `none`: the joint file alone).
 * Starts at the joint file's default pose, muscles at activation 0 and fibre equilibrium. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dynsim.h"
#include "dynsim_io.h"
#include "bench_common.h"

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr,
            "usage: sim_bench JNT MSL [runs] [tolerance] [muscles] [seconds] [integrator]\n");
    return 1;
  }
  int runs = argc > 3 ? atoi(argv[3]) : 5;
  double tol = argc > 4 ? atof(argv[4]) : 1e-6;
  int muscles = argc > 5 ? atoi(argv[5]) : 1;
  double tend = argc > 6 ? atof(argv[6]) : 1.0;
  int integ = argc > 7 ? dyn_integrator_from_name(argv[7]) : DYN_INTEGRATOR_CVODE;
  if (runs < 1 || runs > 1000 || !(tend > 0) || integ < 0) {
    fprintf(stderr, "sim_bench: bad runs, seconds or integrator\n");
    return 1;
  }
  dyn_error err;
  /* MSL "none": a joint file alone (no muscles) */
  dyn_model *m = dyn_model_load(argv[1], strcmp(argv[2], "none") ? argv[2] : NULL, &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 2;
  }
  double *wall = malloc(sizeof(double) * (size_t)runs);
  double *ratio = malloc(sizeof(double) * (size_t)runs);
  long rhs = 0, jac = 0, steps = 0, convfail = 0, errfail = 0;
  const int nstep = (int)(tend / 0.01 + 0.5);
  for (int r = 0; r < runs + 1; r++) { /* first run is the warm-up */
    double ref = reference_once_ms();
    dyn_sim_def d = dyn_sim_def_default();
    d.integrator = (dyn_integrator)integ;
    d.accuracy = tol;
    d.max_step_s = 0.01;
    d.muscles = muscles;
    double t0 = now_ms();
    dyn_sim *s = dyn_sim_create(m, &d, &err);
    if (!s) {
      fprintf(stderr, "%s\n", err.message);
      return 3;
    }
    for (int k = 0; k < nstep; k++) {
      if (dyn_sim_step(s, 0.01) != DYN_OK) {
        fprintf(stderr, "%s\n", dyn_sim_error(s)->message);
        return 3;
      }
    }
    double dt = now_ms() - t0;
    dyn_cvode_stats cs;
    rhs = dyn_sim_rhs_count(s);
    memset(&cs, 0, sizeof cs);
    dyn_sim_get_cvode_stats(s, &cs);
    jac = cs.jacobians;
    steps = cs.steps;
    convfail = cs.convergence_failures;
    errfail = cs.error_test_failures;
    dyn_sim_destroy(s);
    if (r > 0) {
      wall[r - 1] = dt;
      ratio[r - 1] = dt / ref;
    }
  }
  double med = median(wall, runs), medr = median(ratio, runs);
  printf("model,nq,muscles,integrator,tolerance,sim_s,rhs,jacobians,wall_ms,ms_per_sim_s,"
         "us_per_rhs,ratio_to_ref,steps,convergence_failures,error_test_failures\n");
  printf("%s,%d,%d,%s,%g,%g,%ld,%ld,%.3f,%.3f,%.3f,%.3f,%ld,%ld,%ld\n", argv[1], dyn_model_nq(m),
         muscles ? dyn_model_nmuscle(m) : 0, dyn_integrator_name((dyn_integrator)integ), tol,
         nstep * 0.01, rhs, jac, med, med / (nstep * 0.01), 1e3 * med / (double)rhs, medr, steps,
         convfail, errfail);
  free(wall);
  free(ratio);
  dyn_model_destroy(m);
  return 0;
}
