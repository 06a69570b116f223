/* optimize_many_muscles_test.c -- the optimizer has no fixed capacities (issues 11 and 15):
 * every muscle of models/body40 (88 muscles, 264 design variables; the old limit was 16 muscles
 * and 8 compared coordinates) with 4 compared coordinates, as `dynsim optimize --muscles all`
 * asks for it (slow: ctest label `slow`; with 0.03 s and 100 simulations it took 82 s of CPU).
 *
 * The params: body40 from its default pose at rest, 0.02 s, step 0.01 s; the target is that
 * run's own motion (the muscle file's excitations are all off before 0.1 s, so it is the
 * passive motion). Checked:
 *  - the sizes: nx = 3 x 88, the static guess has 88 activations per row in [0, 1], the
 *    result's arrays hold nx and ncoord values;
 *  - the search runs (a short budget: the guess, one CMA-ES run of one generation) and keeps
 *    its best: never worse than the guess (0.05 deg: final at the params' tolerance, the guess at
 *    the search tolerance);
 *  - the written muscle file carries the found pulse of each of the 88 muscles: read back with
 *    the muscle-file reader, equal to the result within the writer's printed precision (1e-9 s,
 *    %.10g);
 *  - the per-coordinate RMS of dyn_optimizer_evaluate recombines to its rms_deg (quadratic
 *    mean over 4 coordinates, to rounding).
 */
#define _DEFAULT_SOURCE
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim_io.h"
#include "dynsim_optimize.h"
#include "dynsim_tools.h"

int main(void) {
  char tmp[] = "/tmp/dyn_many_muscles_XXXXXX", jnt[PATH_MAX], msl[PATH_MAX];
  CHECK(mkdtemp(tmp) != NULL);
  CHECK(realpath("models/body40/body40.jnt", jnt) != NULL);
  CHECK(realpath("models/body40/body40.msl", msl) != NULL);
  char params[400], target[400], omsl[400], omot[400], opar[400];
  snprintf(params, sizeof params, "%s/params.txt", tmp);
  snprintf(target, sizeof target, "%s/target.mot", tmp);
  snprintf(omsl, sizeof omsl, "%s/opt.msl", tmp);
  snprintf(omot, sizeof omot, "%s/opt.mot", tmp);
  snprintf(opar, sizeof opar, "%s/opt_params.txt", tmp);
  FILE *f = fopen(params, "w");
  CHECK(f != NULL);
  if (!f) return check_summary();
  fprintf(f, "joint_file %s\nmuscle_file %s\nkinetics_file none\noutput_motion_file %s\n"
             "start_time 0.0\nend_time 0.02\nstep_size 0.01\noutput_gencoord_values yes\n",
          jnt, msl, target);
  fclose(f);
  dyn_error err;
  dyn_run_result run;
  CHECK_STATUS(dyn_run_params(params, NULL, &run, &err), DYN_OK);
  dyn_run_result_free(&run);

  static const char *const coords[4] = {"hip_flexion_r", "knee_flexion_r", "hip_flexion_l",
                                        "knee_flexion_l"};
  dyn_optimize_def d = dyn_optimize_def_default();
  d.muscles = NULL;
  d.nmuscle = -1; /* every muscle of the model */
  d.coords = coords;
  d.ncoord = 4;
  d.threads = 2;
  d.max_evals = 63; /* the guess, then one CMA-ES run of one generation (lambda = 20) */
  dyn_optimizer *o = dyn_optimizer_create(params, target, &d, &err);
  CHECK(o != NULL);
  if (!o) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return check_summary();
  }
  const int nm = dyn_model_nmuscle(dyn_optimizer_model(o)), nx = dyn_optimizer_nx(o);
  printf("body40: %d muscles, nx = %d, %d compared coordinates\n", nm, nx,
         dyn_optimizer_ncoord(o));
  CHECK(nm == 88 && nx == 3 * 88 && dyn_optimizer_ncoord(o) == 4);
  CHECK(dyn_optimizer_muscle_name(o, 87) != NULL && dyn_optimizer_muscle_name(o, 88) == NULL);

  dyn_optimize_static so;
  CHECK_STATUS(dyn_optimizer_static(o, &so, &err), DYN_OK);
  CHECK(so.nmuscle == 88 && so.nx == nx && so.nframe == 3 && so.x != NULL);
  int in01 = 1;
  for (int i = 0; i < so.nframe * so.nmuscle; i++) {
    in01 &= so.activation[i] >= 0 && so.activation[i] <= 1;
  }
  CHECK(in01);
  dyn_optimize_static_free(&so);

  double *x0 = malloc(sizeof(double) * (size_t)nx), rc[4];
  CHECK_STATUS(dyn_optimizer_get_initial_x(o, x0, nx), DYN_OK);
  dyn_optimize_eval ev;
  CHECK_STATUS(dyn_optimizer_evaluate(o, x0, nx, 0, &ev, rc, 4, &err), DYN_OK);
  double s2 = 0;
  for (int c = 0; c < 4; c++) s2 += rc[c] * rc[c];
  CHECK_NEAR(ev.rms_deg, sqrt(s2 / 4), 1e-12, 1e-12);
  free(x0);

  dyn_optimize_result r;
  CHECK_STATUS(dyn_optimizer_run(o, NULL, &r, &err), DYN_OK);
  printf("guess %.4f deg -> %.4f deg, %ld simulations, %d CMA-ES runs, %.1f s wall\n",
         r.static_eval.rms_deg, r.best.rms_deg, r.evaluations, r.cmaes_runs, r.wall_s);
  CHECK(r.nmuscle == 88 && r.nx == nx && r.ncoord == 4);
  CHECK(r.x != NULL && r.static_x != NULL && r.rms_coord_deg != NULL);
  CHECK(r.has_static && !r.best.failed);
  CHECK(r.best.rms_deg <= r.static_eval.rms_deg + 0.05);
  CHECK(r.evaluations <= d.max_evals + 3);

  /* the written muscle file: every optimized muscle's pulse, as found (clipped into the span) */
  CHECK_STATUS(dyn_optimizer_save(o, r.x, nx, omsl, omot, opar, NULL, &err), DYN_OK);
  dyn_msl_file mf;
  CHECK_STATUS(dyn_msl_read(omsl, &mf, &err), DYN_OK);
  int same = 0;
  for (int j = 0; j < 88; j++) {
    int k = dyn_msl_find_muscle(&mf, dyn_optimizer_muscle_name(o, j));
    if (k < 0 || !mf.muscles[k].has_pulse) continue;
    const double *p = r.x + 3 * j;
    same += fabs(mf.muscles[k].onset_s - p[0]) <= 1e-9 && fabs(mf.muscles[k].offset_s - p[1]) <= 1e-9 &&
            fabs(mf.muscles[k].level - p[2]) <= 1e-9;
  }
  printf("written pulses equal to the result: %d of 88\n", same);
  CHECK(same == 88);
  dyn_msl_free(&mf);
  dyn_optimize_result_free(&r);
  dyn_optimizer_destroy(o);
  if (check_remove_dir(tmp) != 0) fprintf(stderr, "could not remove %s\n", tmp);
  return check_summary();
}
