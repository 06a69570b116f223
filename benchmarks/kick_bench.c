/* kick_bench.c -- wall time of the 1-s muscle-driven nominal kick (models/kick + the excitation
 * pattern of data/kick_nominal.msl, from the wind-up posture) for each integrator, with the
 * number of right-hand-side evaluations and ms per simulated second; plus a fixed pure-C
 * reference workload measured in the same run (1e6 FMM spline evaluations), so results from
 * different machines compare as ratios. Prints CSV (STYLE P1); never a pass/fail test.
 *   build/benchmarks/kick_bench [runs] [tolerance]   (run from the repo root)
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "dynsim.h"
#include "dynsim_io.h"

#ifndef DYN_COMMIT
#define DYN_COMMIT "unknown"
#endif
#ifndef DYN_BUILD_TYPE
#define DYN_BUILD_TYPE "unknown"
#endif

static double now_ms(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static double reference_ms(void) {
  dyn_function f = {0};
  double x[6] = {0, 1, 2, 3, 4, 5}, y[6] = {0, 1, 0, 2, 1, 3};
  f.id = -1;
  f.kind = DYN_FUNC_NATURAL_CUBIC;
  f.n = 6;
  f.x = x;
  f.y = y;
  dyn_function_prepare(&f);
  double best = 1e300, sink = 0;
  for (int r = 0; r < 5; r++) {
    double t0 = now_ms();
    for (int i = 0; i < 1000000; i++) sink += dyn_function_eval(&f, (i % 5000) * 1e-3, NULL, NULL);
    double dt = now_ms() - t0;
    if (dt < best) best = dt;
  }
  free(f.coef);
  if (sink == 42.0) printf("#");
  return best;
}

int main(int argc, char **argv) {
  int runs = argc > 1 ? atoi(argv[1]) : 5;
  double tol = argc > 2 ? atof(argv[2]) : 1e-6;
  dyn_error err;
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", "data/kick_nominal.msl", &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 2;
  }
  double q0[2];
  q0[dyn_model_find_q(m, "hip_flexion")] = -25 / 57.29577951308232;
  q0[dyn_model_find_q(m, "knee_flexion")] = 100 / 57.29577951308232;
  double ref = reference_ms();
  const char *machine = getenv("DYN_MACHINE") ? getenv("DYN_MACHINE") : "unknown";
  printf("case,integrator,tolerance,muscles,steps,rhs,wall_ms,ms_per_sim_s,ratio_to_ref,ref_ms,"
         "machine,compiler,build_type,commit\n");
  for (int integ = 0; integ < 3; integ++) {
    double best = 1e300;
    long rhs = 0;
    for (int r = 0; r < runs + 1; r++) { /* first run is the warm-up */
      dyn_sim_def d = dyn_sim_def_default();
      d.integrator = (dyn_integrator)integ;
      d.accuracy = tol;
      d.max_step_s = 0.01;
      d.q0 = q0;
      double t0 = now_ms();
      dyn_sim *s = dyn_sim_create(m, &d, &err);
      if (!s) {
        fprintf(stderr, "%s\n", err.message);
        return 3;
      }
      for (int k = 0; k < 100; k++) {
        if (dyn_sim_step(s, 0.01) != DYN_OK) {
          fprintf(stderr, "%s\n", dyn_sim_error(s)->message);
          return 3;
        }
      }
      double dt = now_ms() - t0;
      rhs = dyn_sim_rhs_count(s);
      dyn_sim_destroy(s);
      if (r > 0 && dt < best) best = dt;
    }
    printf("kick_1s,%s,%g,%d,100,%ld,%.3f,%.3f,%.3f,%.3f,%s,%s,%s,%s\n", dyn_integrator_name(integ),
           tol, dyn_model_nmuscle(m), rhs, best, best, best / ref, ref, machine,
#if defined(__clang__)
           "clang " __clang_version__,
#elif defined(__GNUC__)
           "gcc " __VERSION__,
#else
           "unknown",
#endif
           DYN_BUILD_TYPE, DYN_COMMIT);
  }
  dyn_model_destroy(m);
  return 0;
}
