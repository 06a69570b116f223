/* kick_bench.c -- wall time of the 1-s muscle-driven nominal kick (models/kick + the excitation
 * pattern of data/kick_nominal.msl, from the wind-up posture) for each integrator, with the
 * number of right-hand-side evaluations and ms per simulated second; plus a fixed pure-C
 * reference workload measured in the same run (1e6 FMM spline evaluations), so results from
 * different machines compare as ratios. Prints CSV (STYLE P1); never a pass/fail test.
 * Wall times are medians of `runs` runs after a warm-up; the reference is timed right before
 * each run and ratio_to_ref is the median of the per-run ratios (the machine may be shared).
 *   build/benchmarks/kick_bench [runs] [tolerance] [integrator]   (run from the repo root)
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dynsim.h"
#include "dynsim_io.h"
#include "bench_common.h"

#ifndef DYN_COMMIT
#define DYN_COMMIT "unknown"
#endif
#ifndef DYN_BUILD_TYPE
#define DYN_BUILD_TYPE "unknown"
#endif

int main(int argc, char **argv) {
  int runs = argc > 1 ? atoi(argv[1]) : 5;
  double tol = argc > 2 ? atof(argv[2]) : 1e-6;
  const char *only = argc > 3 ? argv[3] : NULL; /* one integrator by name */
  if (runs < 1 || runs > 1000) runs = 5;
  dyn_error err;
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", "data/kick_nominal.msl", &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 2;
  }
  double q0[2];
  bench_kick_q0(m, q0);
  const char *machine = getenv("DYN_MACHINE") ? getenv("DYN_MACHINE") : "unknown";
  printf("case,integrator,tolerance,muscles,steps,rhs,wall_ms,ms_per_sim_s,ratio_to_ref,ref_ms,"
         "machine,compiler,build_type,commit,min_ms,us_per_rhs\n");
  double *wall = malloc(sizeof(double) * (size_t)runs);
  double *ratio = malloc(sizeof(double) * (size_t)runs);
  double *refs = malloc(sizeof(double) * (size_t)runs);
  for (int integ = 0; integ < 3; integ++) {
    if (only && strcmp(only, dyn_integrator_name((dyn_integrator)integ)) != 0) continue;
    long rhs = 0;
    for (int r = 0; r < runs + 1; r++) { /* first run is the warm-up */
      /* the reference right before each run, so each ratio sees the same machine load */
      double ref = reference_once_ms();
      double dt = bench_kick_once(m, q0, (dyn_integrator)integ, tol, &rhs, NULL);
      if (dt < 0) return 3;
      if (r > 0) {
        wall[r - 1] = dt;
        ratio[r - 1] = dt / ref;
        refs[r - 1] = ref;
      }
    }
    double mn = wall[0];
    for (int r = 1; r < runs; r++) mn = wall[r] < mn ? wall[r] : mn;
    double med = median(wall, runs), medr = median(ratio, runs), medref = median(refs, runs);
    printf("kick_1s,%s,%g,%d,100,%ld,%.3f,%.3f,%.3f,%.3f,%s,%s,%s,%s,%.3f,%.3f\n",
           dyn_integrator_name((dyn_integrator)integ), tol, dyn_model_nmuscle(m), rhs, med, med,
           medr, medref, machine,
#if defined(__clang__)
           "clang " __clang_version__,
#elif defined(__GNUC__)
           "gcc " __VERSION__,
#else
           "unknown",
#endif
           DYN_BUILD_TYPE, DYN_COMMIT, mn, 1e3 * med / (double)rhs);
  }
  free(wall);
  free(ratio);
  free(refs);
  dyn_model_destroy(m);
  return 0;
}
