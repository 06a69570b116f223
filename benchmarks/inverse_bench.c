/* inverse_bench.c -- sections of the inverse-dynamics run `dynsim run data/params_inverse.txt`
 * (models/kick, 100 frames, GCV fit, torques and the reaction decomposition), each timed with
 * clock_gettime, with the fixed pure-C reference workload of kick_bench (1e6 FMM spline
 * evaluations) timed right before each round, so loaded or different machines compare as
 * ratios. Medians of `runs` rounds after a warm-up. Prints CSV (STYLE P1); never a pass/fail test.
 * Sections:
 *   run_total   dyn_run_params on the params file (reading, GCV fit, run, writing)
 *   run_inside  its wall_s: the run itself, after the files are read and fitted (the issue's
 *               "inside the run")
 *   model_load  dyn_model_load of models/kick/kick.jnt
 *   gcv_fit     dyn_function_fit_gcv of two 100-sample signals (the two gencoords)
 *   torques     dyn_model_calc_inverse_dynamics, 100 frames, one call
 *   reactions   the same with reaction_joint, once per joint (one call each over the frames)
 *   poses100    dyn_model_calc_segment_poses at 100 frames (what the child-frame reaction
 *               columns cost per frame before they took the rotations from the torque pass)
 *   proc_true   spawning and reaping /bin/true (the floor of any process)
 *   proc_version  the whole process `dynsim --version` (start-up: dynamic linking, the shared
 *               libraries' static initializers, exit)
 *   proc_run    the whole process `dynsim run data/params_inverse.txt --quiet --out-dir DIR`;
 *               proc_run - run_total is what the command costs around the library call
 *   (the CLI is build/bin/dynsim, or $DYN_CLI; the proc_ sections are NaN without it)
 *   build/benchmarks/inverse_bench [runs] [output_dir]   (run from the repo root; outputs go to
 *   output_dir, default /tmp)
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "dynsim.h"
#include "dynsim_io.h"
#include "dynsim_tools.h"
#include "bench_common.h"

#ifndef DYN_COMMIT
#define DYN_COMMIT "unknown"
#endif
#ifndef DYN_BUILD_TYPE
#define DYN_BUILD_TYPE "unknown"
#endif

enum { NF = 100, NSEC = 10 };
static const char *sec_name[NSEC] = {"run_total", "run_inside",  "model_load", "gcv_fit",
                                     "torques",   "reactions",   "poses100",   "proc_true",
                                     "proc_version", "proc_run"};
extern char **environ;

/* wall ms of running argv to its end (stdout and stderr to /dev/null), NAN on failure */
static double process_ms(char *const argv[]) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid;
  int st = 0;
  double t0 = now_ms();
  int rc = posix_spawn(&pid, argv[0], &fa, NULL, argv, environ);
  if (rc == 0 && waitpid(pid, &st, 0) != pid) rc = -1;
  double dt = now_ms() - t0;
  posix_spawn_file_actions_destroy(&fa);
  return (rc == 0 && WIFEXITED(st) && WEXITSTATUS(st) == 0) ? dt : NAN;
}

/* the three process sections into ms[7..9] */
static void processes(double *ms, const char *outdir) {
  const char *cli = getenv("DYN_CLI") ? getenv("DYN_CLI") : "build/bin/dynsim";
  char *t[] = {"/bin/true", NULL};
  char *v[] = {(char *)cli, "--version", NULL};
  char *r[] = {(char *)cli, "run", "data/params_inverse.txt", "--quiet", "--out-dir",
               (char *)outdir, NULL};
  int have = access(cli, X_OK) == 0;
  ms[7] = process_ms(t);
  ms[8] = have ? process_ms(v) : NAN;
  ms[9] = have ? process_ms(r) : NAN;
}

/* one round of every section into ms[NSEC]; returns 0 on success */
static int round_once(double *ms, const char *outdir) {
  dyn_error err = {0};
  dyn_run_def d = dyn_run_def_default();
  d.output_dir = outdir;
  dyn_run_result res;
  memset(&res, 0, sizeof res);
  double t0 = now_ms();
  if (dyn_run_params("data/params_inverse.txt", &d, &res, &err) != DYN_OK) {
    fprintf(stderr, "inverse_bench: %s\n", err.message);
    return 1;
  }
  ms[0] = now_ms() - t0;
  ms[1] = 1e3 * res.wall_s;
  dyn_run_result_free(&res);

  t0 = now_ms();
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", NULL, &err);
  ms[2] = now_ms() - t0;
  if (!m) {
    fprintf(stderr, "inverse_bench: %s\n", err.message);
    return 1;
  }
  const int nq = dyn_model_nq(m), nj = dyn_model_njoint(m), ns = dyn_model_nsegment(m);

  /* a smooth synthetic motion over 0..0.99 s (timing only; the values do not matter) */
  double x[NF], y[2][NF];
  double *q = malloc(sizeof(double) * NF * nq), *u = malloc(sizeof(double) * NF * nq);
  double *a = malloc(sizeof(double) * NF * nq), *tau = malloc(sizeof(double) * NF * nq);
  double *pos = malloc(sizeof(double) * 3 * ns), *rot = malloc(sizeof(double) * 9 * ns);
  dyn_reaction *rj = malloc(sizeof *rj * NF);
  for (int f = 0; f < NF; f++) {
    x[f] = 0.01 * f;
    for (int i = 0; i < nq; i++) {
      const double w = 3 + i;
      q[f * nq + i] = 0.5 * sin(w * x[f]);
      u[f * nq + i] = 0.5 * w * cos(w * x[f]);
      a[f * nq + i] = -0.5 * w * w * sin(w * x[f]);
    }
    y[0][f] = 0.5 * sin(3 * x[f]) + 0.01 * sin(97.0 * f);
    y[1][f] = 0.7 * cos(4 * x[f]) + 0.01 * cos(89.0 * f);
  }

  t0 = now_ms();
  for (int k = 0; k < 2; k++) {
    dyn_function g = {0};
    g.id = -1;
    g.n = NF;
    g.x = x;
    g.y = y[k];
    if (dyn_function_fit_gcv(&g, 10.0, &err) != DYN_OK) return 1;
    free(g.coef);
  }
  ms[3] = now_ms() - t0;

  dyn_inverse_def idef = dyn_inverse_def_default();
  t0 = now_ms();
  if (dyn_model_calc_inverse_dynamics(m, &idef, NF, q, u, a, nq, tau, &err) != DYN_OK) return 1;
  ms[4] = now_ms() - t0;

  t0 = now_ms();
  for (int ij = 0; ij < nj; ij++) {
    dyn_inverse_def rdef = dyn_inverse_def_default();
    rdef.reaction_joint = ij;
    rdef.reactions = rj;
    if (dyn_model_calc_inverse_dynamics(m, &rdef, NF, q, u, a, nq, tau, &err) != DYN_OK) return 1;
  }
  ms[5] = now_ms() - t0;

  t0 = now_ms();
  for (int f = 0; f < NF; f++) {
    if (dyn_model_calc_segment_poses(m, q + f * nq, nq, pos, rot, ns, &err) != DYN_OK) return 1;
  }
  ms[6] = now_ms() - t0;

  free(q);
  free(u);
  free(a);
  free(tau);
  free(pos);
  free(rot);
  free(rj);
  dyn_model_destroy(m);
  processes(ms, outdir);
  return 0;
}

int main(int argc, char **argv) {
  const int runs = argc > 1 ? atoi(argv[1]) : 9;
  const char *outdir = argc > 2 ? argv[2] : "/tmp";
  if (runs < 1) {
    fprintf(stderr, "usage: inverse_bench [runs >= 1] [output_dir]\n");
    return 2;
  }
  double *v = malloc(sizeof(double) * (size_t)runs * (2 * NSEC + 1)), ms[NSEC];
  double *refs = v + (size_t)runs * 2 * NSEC;
  if (!v || round_once(ms, outdir)) return 1; /* warm-up */
  for (int r = 0; r < runs; r++) {
    refs[r] = reference_once_ms();
    if (round_once(ms, outdir)) return 1;
    for (int s = 0; s < NSEC; s++) {
      v[(size_t)s * runs + r] = ms[s];
      v[(size_t)(NSEC + s) * runs + r] = ms[s] / refs[r];
    }
  }
  const double medref = median(refs, runs);
  printf("section,median_ms,ratio_to_ref,ref_ms,runs,build_type,commit\n");
  for (int s = 0; s < NSEC; s++) {
    printf("%s,%.4f,%.5f,%.3f,%d,%s,%s\n", sec_name[s], median(v + (size_t)s * runs, runs),
           median(v + (size_t)(NSEC + s) * runs, runs), medref, runs, DYN_BUILD_TYPE, DYN_COMMIT);
  }
  free(v);
  return 0;
}
