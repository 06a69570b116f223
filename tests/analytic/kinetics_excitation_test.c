/* kinetics_excitation_test.c -- issue 13 item 8: a kinetics-file column named as a muscle is that
 * muscle's excitation in a forward run (the 2005 Pipeline, docs/formats.md#msl-excitations).
 * Independent route: the forward kick of data/params_forward.txt, whose muscles follow the
 * onset/offset/level pulses of data/kick_guess.msl, is run again with a kinetics file whose
 * rect_fem column is that same pulse written as data (0 before the onset, the level from the
 * onset, 0 from the offset: the step rule). Both runs integrate the same equations with the same
 * breakpoints, so every output column agrees to the integrators' error. The muscle-file route
 * has its activations in closed form (docs/model.md#exact-activation), the kinetics route
 * (a callback) integrates them, so both run at accuracy 1e-9: at 1e-6 the two differed by
 * 3.5e-3 of the acceleration range where the knee reaches its stop (0.61 s), each of them
 * within that of a 1e-11 run. Checked to 1e-4 of each column's range. With the column's level
 * set to 0 instead, the rect_fem activation changes by more than 0.1: the column really drives
 * the muscle. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dynsim.h"
#include "dynsim_io.h"
#include "dynsim_tools.h"

static const double kAccuracy = 1e-9; /* see above */

static dyn_status run(const char *dir, const char *ktx, double level, dyn_run_result *res) {
  char jnt[4096], msl[4096], par[4300], kp[4300];
  if (!realpath("models/kick/kick.jnt", jnt) || !realpath("data/kick_guess.msl", msl)) {
    return DYN_ERR_IO;
  }
  dyn_error err;
  dyn_model *m = dyn_model_load(jnt, msl, &err);
  if (!m) return err.code;
  const int im = dyn_model_find_muscle(m, "rect_fem");
  dyn_muscle_info mi;
  dyn_model_get_muscle_info(m, im, &mi);
  dyn_model_destroy(m);
  if (!mi.has_pulse) return DYN_ERR_MODEL;
  snprintf(kp, sizeof kp, "%s/%s", dir, ktx);
  FILE *f = NULL;
  if (ktx[0]) {
    f = fopen(kp, "w");
    if (!f) return DYN_ERR_IO;
    /* the step function's knots (an onset at 0 needs no leading 0 row) */
    const double lv = level < 0 ? mi.level : level;
    const int lead = mi.onset_s > 0;
    fprintf(f, "frames %d\nelements 2\notherdata 1\ntime rect_fem\n", 3 + lead);
    if (lead) fprintf(f, "0 0\n");
    fprintf(f, "%.17g %.17g\n%.17g 0\n2 0\n", mi.onset_s, lv, mi.offset_s);
    fclose(f);
  }
  snprintf(par, sizeof par, "%s/p_%s.txt", dir, ktx);
  f = fopen(par, "w");
  fprintf(f, "joint_file %s\nmuscle_file %s\nkinetics_file %s\noutput_motion_file none\n"
             "start_time 0\nend_time 1\nstep_size 0.01\nhip_flexion -10 0\nknee_flexion 70 0\n",
          jnt, msl, ktx[0] ? kp : "none");
  fclose(f);
  dyn_run_def rd = dyn_run_def_default();
  rd.output_dir = dir;
  rd.tolerance = kAccuracy;
  dyn_status st = dyn_run_params(par, &rd, res, &err);
  if (st) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  return st;
}

int main(void) {
  char dir[] = "/tmp/dyn_kexXXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  dyn_run_result a, b, c;
  CHECK_STATUS(run(dir, "", 0, &a), DYN_OK);        /* the muscle file's pulses */
  CHECK_STATUS(run(dir, "same.ktx", -1, &b), DYN_OK);  /* -1: the muscle file's level */
  CHECK_STATUS(run(dir, "off.ktx", 0, &c), DYN_OK);
  CHECK(a.motion.ncol == b.motion.ncol && a.motion.nrow == b.motion.nrow);
  double worst = 0;
  for (int col = 1; col < a.motion.ncol && a.motion.ncol == b.motion.ncol; col++) {
    double lo = 1e300, hi = -1e300, d = 0;
    for (int r = 0; r < a.motion.nrow; r++) {
      const double x = a.motion.data[(size_t)r * a.motion.ncol + col];
      lo = fmin(lo, x);
      hi = fmax(hi, x);
      d = fmax(d, fabs(x - b.motion.data[(size_t)r * a.motion.ncol + col]));
    }
    if (hi > lo) worst = fmax(worst, d / (hi - lo));
  }
  const int ca = dyn_motion_find_column(&a.motion, "rect_fem");
  double off = 0;
  for (int r = 0; ca >= 0 && r < a.motion.nrow; r++) {
    off = fmax(off, fabs(a.motion.data[(size_t)r * a.motion.ncol + ca] -
                         c.motion.data[(size_t)r * c.motion.ncol + ca]));
  }
  printf("kinetics excitation: same pulse as data vs muscle file %.2e of range; level 0 changes "
         "rect_fem activation by %.3f\n", worst, off);
  CHECK(ca >= 0);
  CHECK(worst < 1e-4);
  CHECK(off > 0.1);
  dyn_run_result_free(&a);
  dyn_run_result_free(&b);
  dyn_run_result_free(&c);
  CHECK(check_remove_dir(dir) == 0);
  return check_summary();
}
