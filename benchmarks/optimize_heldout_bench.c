/* optimize_heldout_bench.c -- the held-out test of the excitation search (issue 11) at scale:
 * N random kicks from tests/regression/random_kicks.h (seed 11), each found by
 * dyn_optimizer_run with the defaults of `dynsim optimize` (seed 1, all cores), from
 * data/params_forward.txt. Writes one CSV row per kick (known pulses, static-guess RMS, final
 * RMS, evaluations, wall time) and a summary (success rate at RMS <= 0.5 deg, wall-time
 * quantiles) to stdout.
 *
 * usage: optimize_heldout_bench [N [FIRST [THREADS [OUT.csv [--targets-only]]]]]
 * (run from the repository root; --targets-only writes the targets to /tmp/dyn_heldout_* and
 * keeps them, without optimizing)
 */
#define _DEFAULT_SOURCE
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../tests/regression/random_kicks.h"
#include "dynsim_optimize.h"

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

int main(int argc, char **argv) {
  int n = argc > 1 ? atoi(argv[1]) : 50, first = argc > 2 ? atoi(argv[2]) : 0;
  int threads = argc > 3 ? atoi(argv[3]) : 0;
  const char *csv = argc > 4 && strcmp(argv[4], "-") ? argv[4] : NULL;
  int targets_only = argc > 5 && !strcmp(argv[5], "--targets-only");
  char tmp[] = "/tmp/dyn_heldout_XXXXXX", rest[300], params[PATH_MAX];
  if (!mkdtemp(tmp) || !realpath("data/params_forward.txt", params)) {
    fprintf(stderr, "run from the repository root\n");
    return 2;
  }
  snprintf(rest, sizeof rest, "%s/rest.mot", tmp);
  FILE *f = fopen(rest, "w");
  fprintf(f, "name t\ndatacolumns 3\ndatarows 2\nendheader\ntime hip_flexion knee_flexion\n"
             "0 -10 70\n1 -10 70\n");
  fclose(f);
  FILE *out = csv ? fopen(csv, "w") : stdout;
  if (!out) return 2;
  fprintf(out, "kick,rf_on,rf_off,rf_lev,gm_on,gm_off,gm_lev,mg_on,mg_off,mg_lev,static_rms_deg,"
               "static_feasible_rows,rows,cmaes_rms_deg,final_rms_deg,evaluations,cmaes_runs,"
               "failures,wall_s,found\n");
  double *wall = calloc((size_t)n + 1, sizeof(double)), *srms = calloc((size_t)n + 1, sizeof(double));
  double *frms = calloc((size_t)n + 1, sizeof(double));
  int ok = 0, done = 0;
  for (int k = first; k < first + n; k++) {
    double xk[9];
    char mot[600];
    dyn_error err;
    if (random_kick_write(params, rest, tmp, 11, k, xk, mot, sizeof mot, &err) != DYN_OK) {
      fprintf(stderr, "kick %d: %s\n", k, err.message);
      continue;
    }
    if (targets_only) {
      printf("%s\n", mot);
      continue;
    }
    dyn_optimize_def d = dyn_optimize_def_default();
    d.threads = threads;
    dyn_optimizer *o = dyn_optimizer_create(params, mot, &d, &err);
    dyn_optimize_result r;
    if (!o || dyn_optimizer_run(o, NULL, &r, &err) != DYN_OK) {
      fprintf(stderr, "kick %d: %s\n", k, err.message);
      dyn_optimizer_destroy(o);
      continue;
    }
    fprintf(out, "%d", k);
    for (int i = 0; i < 9; i++) fprintf(out, ",%.4f", xk[i]);
    fprintf(out, ",%.4f,%d,%d,%.4f,%.4f,%ld,%d,%ld,%.2f,", r.static_eval.rms_deg,
            r.static_nfeasible, r.static_nframe, r.cmaes_best.rms_deg, r.best.rms_deg,
            r.evaluations, r.cmaes_runs, r.failures, r.wall_s);
    for (int i = 0; i < 9; i++) fprintf(out, "%s%.4f", i ? " " : "", r.x[i]);
    fprintf(out, "\n");
    fflush(out);
    fprintf(stderr, "kick %2d: static %.3f deg, cma %.3f, final %.4f deg, %ld evals, %.1f s\n", k,
            r.static_eval.rms_deg, r.cmaes_best.rms_deg, r.best.rms_deg, r.evaluations, r.wall_s);
    wall[done] = r.wall_s;
    srms[done] = r.static_eval.rms_deg;
    frms[done] = r.best.rms_deg;
    ok += r.best.rms_deg <= 0.5;
    done++;
    dyn_optimize_result_free(&r);
    dyn_optimizer_destroy(o);
  }
  if (done > 0) {
    qsort(wall, (size_t)done, sizeof(double), cmp_double);
    qsort(srms, (size_t)done, sizeof(double), cmp_double);
    qsort(frms, (size_t)done, sizeof(double), cmp_double);
    printf("# summary: %d of %d kicks at RMS <= 0.5 deg (%.0f %%)\n", ok, done, 100.0 * ok / done);
    printf("# wall s: min %.1f, median %.1f, 90th %.1f, max %.1f\n", wall[0], wall[done / 2],
           wall[(int)(0.9 * (done - 1))], wall[done - 1]);
    printf("# final RMS deg: median %.4f, 90th %.4f, max %.4f\n", frms[done / 2],
           frms[(int)(0.9 * (done - 1))], frms[done - 1]);
    printf("# static-guess RMS deg: median %.3f, 90th %.3f, max %.3f\n", srms[done / 2],
           srms[(int)(0.9 * (done - 1))], srms[done - 1]);
  }
  if (csv) fclose(out);
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
  if (!targets_only && system(cmd) != 0) fprintf(stderr, "could not remove %s\n", tmp);
  free(wall);
  free(srms);
  free(frms);
  return 0;
}
