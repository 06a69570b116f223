/* optimize_test.c -- the excitation optimizer (src/tools/optimize*.c): argument and input
 * errors, the objective's definition, failed simulations counted and penalized (not fatal),
 * and determinism: dyn_optimizer_run with 2 threads gives bit-identical results to 1 thread.
 *
 * Fixtures are written at run time into a temporary directory: a params file for the kick
 * (models/kick, hip -25 deg, knee 100 deg at rest, 0 .. 0.4 s, step 0.01 s), a target made
 * by dyn_optimizer_save (= the `dynsim run` route, independent of the optimizer's own
 * simulation loop), and a copy of kick.jnt without its joint-limit restraints (so that the
 * range check of the simulation fails when a muscle drives the knee past 0 deg).
 * Budgets are small (<= 60 evaluations of 0.4 s simulations per run) so the test takes a few
 * seconds on 2 cores, and ~3x that under ASan. */
#define _DEFAULT_SOURCE
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim_optimize.h"
#include "dynsim_tools.h"

static char tmp[256];

static void write_params(const char *path, const char *jnt, const char *msl, double end) {
  FILE *f = fopen(path, "w");
  fprintf(f, "joint_file %s\nmuscle_file %s\nkinetics_file none\noutput_motion_file none\n"
             "start_time 0.0\nend_time %g\nstep_size 0.01\noutput_gencoord_values yes\n"
             "hip_flexion -25.0 0.0\nknee_flexion 100.0 0.0\n",
          jnt, msl, end);
  fclose(f);
}

/* kick.jnt without minrestraint/maxrestraint lines */
static void write_free_jnt(const char *src, const char *dst) {
  FILE *in = fopen(src, "r"), *out = fopen(dst, "w");
  char line[4096];
  while (fgets(line, sizeof line, in)) {
    const char *p = line;
    while (*p == ' ' || *p == '\t') p++;
    if (!strncmp(p, "minrestraint", 12) || !strncmp(p, "maxrestraint", 12)) continue;
    fputs(line, out);
  }
  fclose(in);
  fclose(out);
}

int main(void) {
  char jnt[PATH_MAX], msl[PATH_MAX], params[PATH_MAX], target[PATH_MAX], path[PATH_MAX];
  char tmsl[PATH_MAX], tpar[PATH_MAX], freejnt[PATH_MAX], fparams[PATH_MAX];
  snprintf(tmp, sizeof tmp, "/tmp/dyn_optimize_test_XXXXXX");
  CHECK(mkdtemp(tmp) != NULL);
  CHECK(realpath("models/kick/kick.jnt", jnt) != NULL);
  CHECK(realpath("models/kick/kick.msl", msl) != NULL);
  snprintf(params, sizeof params, "%s/params.txt", tmp);
  write_params(params, jnt, msl, 0.4);
  dyn_error err;

  /* a target from known pulses, made through dyn_run_params */
  snprintf(target, sizeof target, "%s/target.mot", tmp);
  snprintf(tmsl, sizeof tmsl, "%s/target.msl", tmp);
  snprintf(tpar, sizeof tpar, "%s/target_params.txt", tmp);
  dyn_optimize_def d = dyn_optimize_def_default();
  /* a placeholder target to create the optimizer: the kick's own initial rows are enough */
  snprintf(path, sizeof path, "%s/rest.mot", tmp);
  {
    FILE *f = fopen(path, "w");
    fprintf(f, "name t\ndatacolumns 3\ndatarows 2\nrange 0 0.4\nendheader\n"
               "time hip_flexion knee_flexion\n0 -25 100\n0.4 -25 100\n");
    fclose(f);
  }
  dyn_optimizer *o = dyn_optimizer_create(params, path, &d, &err);
  CHECK(o != NULL);
  if (!o) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return check_summary();
  }
  CHECK(dyn_optimizer_nx(o) == 9);
  CHECK(!strcmp(dyn_optimizer_muscle_name(o, 0), "rect_fem"));
  CHECK(!strcmp(dyn_optimizer_muscle_name(o, 2), "med_gas"));
  CHECK(dyn_optimizer_muscle_name(o, 3) == NULL);
  CHECK(!strcmp(dyn_optimizer_coord_name(o, 1), "knee_flexion"));
  double t0, t1;
  dyn_optimizer_get_span(o, &t0, &t1);
  CHECK(t0 == 0.0 && t1 == 0.4); /* exact: copied from the files */
  const double xt[9] = {0.02, 0.20, 0.9, 0.15, 0.35, 0.7, 0.10, 0.30, 0.5};
  dyn_run_result run;
  CHECK_STATUS(dyn_optimizer_save(o, xt, 9, tmsl, target, tpar, &run, &err), DYN_OK);
  CHECK(run.nrow == 41);
  dyn_run_result_free(&run);

  /* the muscle file written has the pulses (docs/formats.md#onset-offset-and-level), read back
   * within %.10g printing */
  dyn_msl_file mf;
  CHECK_STATUS(dyn_msl_read(tmsl, &mf, &err), DYN_OK);
  int k = dyn_msl_find_muscle(&mf, "glut_max2");
  CHECK(k >= 0 && mf.muscles[k].has_pulse);
  if (k >= 0) {
    CHECK_NEAR(mf.muscles[k].onset_s, 0.15, 1e-12, 0); /* round-trip of a %.10g+ number */
    CHECK_NEAR(mf.muscles[k].offset_s, 0.35, 1e-12, 0);
    CHECK_NEAR(mf.muscles[k].level, 0.7, 1e-12, 0);
  }
  dyn_msl_free(&mf);

  /* outputs that resolve to an input are refused, nothing written */
  CHECK_STATUS(dyn_optimizer_save(o, xt, 9, msl, target, tpar, NULL, &err), DYN_ERR_BAD_ARG);
  CHECK_STR_CONTAINS(err.message, "refusing to overwrite an input");
  CHECK_STATUS(dyn_optimizer_check_outputs(o, tmsl, params, tpar, &err), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_optimizer_check_outputs(o, tmsl, tmsl, tpar, &err), DYN_ERR_BAD_ARG);
  dyn_optimizer_destroy(o);

  /* the objective: at the pulses that made the target, the error is integration noise only
     (same model and tolerance, different step sequence: 1e-3 deg is 10x what we see) */
  o = dyn_optimizer_create(params, target, &d, &err);
  CHECK(o != NULL);
  if (!o) return check_summary();
  dyn_optimize_eval ev, ev2;
  CHECK_STATUS(dyn_optimizer_evaluate(o, xt, 9, 1, &ev, NULL, 0, &err), DYN_OK);
  CHECK(!ev.failed);
  CHECK_NEAR(ev.rms_deg, 0, 1e-3, 0);
  /* effort E = sum level^2 duration / span (header), exact arithmetic on the clipped pulses */
  CHECK_NEAR(ev.effort, (0.81 * 0.18 + 0.49 * 0.20 + 0.25 * 0.20) / 0.4, 1e-12, 0);
  /* all off: the leg swings under gravity alone; a different motion by > 1 deg RMS */
  const double x0[9] = {0};
  double rc[2];
  CHECK_STATUS(dyn_optimizer_evaluate(o, x0, 9, 0, &ev, rc, 2, &err), DYN_OK);
  CHECK(!ev.failed && ev.rms_deg > 1.0);
  /* the combined RMS is the quadratic mean of the per-coordinate RMS (2 coordinates) */
  CHECK_NEAR(ev.rms_deg, sqrt(0.5 * (rc[0] * rc[0] + rc[1] * rc[1])), 1e-12, 1e-12);
  CHECK(ev.peak_deg >= rc[0] && ev.peak_deg >= rc[1]);
  /* the per-coordinate buffer must have ncoord entries */
  CHECK_STATUS(dyn_optimizer_evaluate(o, x0, 9, 0, &ev, rc, 1, &err), DYN_ERR_BAD_ARG);
  /* offset <= onset is no pulse: same as all off, bit for bit */
  const double xe[9] = {0.3, 0.1, 1, 0.3, 0.1, 1, 0.3, 0.3, 1};
  CHECK_STATUS(dyn_optimizer_evaluate(o, xe, 9, 0, &ev2, NULL, 0, &err), DYN_OK);
  CHECK(ev2.objective == ev.objective);
  /* evaluation errors */
  CHECK_STATUS(dyn_optimizer_evaluate(o, xt, 8, 0, &ev, NULL, 0, &err), DYN_ERR_BAD_ARG);
  CHECK_STR_CONTAINS(err.message, "expected nx = 3 * 3 optimized muscles = 9, found 8");
  const double xn[9] = {NAN};
  CHECK_STATUS(dyn_optimizer_evaluate(o, xn, 9, 0, &ev, NULL, 0, &err), DYN_ERR_BAD_ARG);

  /* determinism (T7): 2 threads == 1 thread, bit for bit */
  dyn_optimize_def r1 = dyn_optimize_def_default();
  r1.max_evals = 150; /* 15 guess + polish, <= 75 horizon continuation, then CMA-ES */
  r1.stages = 2;
  r1.seed = 7;
  r1.threads = 1;
  /* the default method: static guess, one short LM polish (14 evaluations), then CMA-ES gets
     the rest, so the seed matters; done_deg 0 = never stop early */
  r1.polish_evals = 14;
  r1.done_deg = 0;
  /* start from the muscle file's (all-off) pulses, far from the target, so that CMA-ES's
     seeded offspring improve on the start and the seed shows in the result */
  r1.use_static = 0;
  dyn_optimize_def r2 = r1;
  r2.threads = 2;
  dyn_optimize_result a, b;
  CHECK_STATUS(dyn_optimizer_run(o, &r1, &a, &err), DYN_OK);
  CHECK_STATUS(dyn_optimizer_run(o, &r2, &b, &err), DYN_OK);
  CHECK(a.threads == 1 && b.threads == 2);
  CHECK(a.nx == 9 && b.nx == 9 && a.ncoord == 2);
  CHECK(memcmp(a.x, b.x, sizeof *a.x * 9) == 0);
  CHECK(a.best.rms_deg == b.best.rms_deg && a.best.objective == b.best.objective);
  CHECK(a.evaluations == b.evaluations && a.failures == b.failures);
  CHECK(a.evaluations <= r1.max_evals + 2); /* budget + the 2 final evaluations */
  /* it did something: better than all-off */
  CHECK(a.best.rms_deg < ev2.rms_deg);
  /* onset <= offset within the span */
  for (int j = 0; j < 3; j++) CHECK(a.x[3 * j] <= a.x[3 * j + 1] && a.x[3 * j + 1] <= 0.4);
  /* a different seed is a different sample (and, almost surely, a different point) */
  r1.seed = 8;
  dyn_optimize_result_free(&b);
  CHECK_STATUS(dyn_optimizer_run(o, &r1, &b, &err), DYN_OK);
  CHECK(memcmp(a.x, b.x, sizeof *a.x * 9) != 0);
  CHECK(a.cmaes_runs >= 1 && a.cmaes_evaluations > 0);
  /* the first session's method too: 2 threads == 1 thread */
  r1.method = DYN_OPT_METHOD_SAMPLING;
  r1.seed = 7;
  r2 = r1;
  r2.threads = 2;
  dyn_optimize_result_free(&a);
  dyn_optimize_result_free(&b);
  CHECK_STATUS(dyn_optimizer_run(o, &r1, &a, &err), DYN_OK);
  CHECK_STATUS(dyn_optimizer_run(o, &r2, &b, &err), DYN_OK);
  CHECK(memcmp(a.x, b.x, sizeof *a.x * 9) == 0 && a.best.objective == b.best.objective);
  dyn_optimize_result_free(&a);
  dyn_optimize_result_free(&b);
  dyn_optimize_result_free(NULL); /* a no-op */
  dyn_optimizer_destroy(o);

  /* failed simulations: without restraints, the knee leaves its range [0, 120] deg when
     rect_fem extends it at full level (range check, docs/formats.md#jnt-gencoords) -> penalized,
     counted */
  snprintf(freejnt, sizeof freejnt, "%s/free.jnt", tmp);
  snprintf(fparams, sizeof fparams, "%s/free_params.txt", tmp);
  write_free_jnt(jnt, freejnt);
  write_params(fparams, freejnt, msl, 0.4);
  o = dyn_optimizer_create(fparams, target, &d, &err);
  CHECK(o != NULL);
  if (o) {
    const double xw[9] = {0, 0.4, 1, 0, 0, 0, 0, 0, 0};
    CHECK_STATUS(dyn_optimizer_evaluate(o, xw, 9, 0, &ev, NULL, 0, &err), DYN_OK);
    CHECK(ev.failed == 1);
    CHECK(ev.t_reached_s < 0.4);
    /* penalty = 1e4 deg * (2 - fraction of the span reached): in (1e4, 2e4] */
    CHECK(ev.objective > 1e4 && ev.objective <= 2e4 && isfinite(ev.objective));
    dyn_optimize_def rf = dyn_optimize_def_default();
    rf.max_evals = 40;
    rf.stages = 1;
    rf.threads = 2;
    CHECK_STATUS(dyn_optimizer_run(o, &rf, &a, &err), DYN_OK);
    /* gravity alone swings the unrestrained knee past 0 deg from 100 deg, so most or all
       points fail; the run still completes, counts them and returns a finite objective */
    CHECK(a.failures > 0);
    CHECK(a.failures <= a.evaluations);
    CHECK(isfinite(a.best.objective));
    CHECK(a.best.failed == (a.best.objective >= 1e4));
    dyn_optimize_result_free(&a);
    dyn_optimizer_destroy(o);
  } else {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  }

  /* creation errors */
  dyn_optimize_def bad;
  memset(&bad, 0, sizeof bad);
  CHECK(dyn_optimizer_create(params, target, &bad, &err) == NULL);
  CHECK(err.code == DYN_ERR_BAD_ARG);
  const char *nomuscle[] = {"rect_fem", "no_such_muscle"};
  dyn_optimize_def dm = dyn_optimize_def_default();
  dm.muscles = nomuscle;
  dm.nmuscle = 2;
  CHECK(dyn_optimizer_create(params, target, &dm, &err) == NULL);
  CHECK(err.code == DYN_ERR_UNDEFINED);
  CHECK_STR_CONTAINS(err.message, "found \"no_such_muscle\"");
  const char *nocoord[] = {"ankle_angle"};
  dyn_optimize_def dc = dyn_optimize_def_default();
  dc.coords = nocoord;
  dc.ncoord = 1;
  CHECK(dyn_optimizer_create(params, target, &dc, &err) == NULL);
  CHECK(err.code == DYN_ERR_UNDEFINED);
  snprintf(path, sizeof path, "%s/notime.mot", tmp);
  {
    FILE *f = fopen(path, "w");
    fprintf(f, "name t\ndatacolumns 2\ndatarows 2\nendheader\nhip_flexion knee_flexion\n"
               "-25 100\n-25 100\n");
    fclose(f);
  }
  CHECK(dyn_optimizer_create(params, path, NULL, &err) == NULL);
  CHECK(err.code == DYN_ERR_DATA);
  CHECK_STR_CONTAINS(err.message, "expected a \"time\" column");
  dyn_optimizer_destroy(NULL);

  if (check_remove_dir(tmp) != 0) fprintf(stderr, "could not remove %s\n", tmp);
  return check_summary();
}
