/* roundtrip_test.c -- the lab's "good check" (issue 4): the joint torques of the inverse-
 * dynamics run, applied in a torque-driven forward run, reproduce the smoothed kinematics
 * within 0.05 deg over the whole kick.
 *
 * Route (the public run path both ways, as a lab user would do it):
 *   1. dyn_run_params(data/params_inverse.txt) into a temp dir: the GCV-smoothed (10 Hz)
 *      kinematics q(t), q'(t), q''(t) at the 100 Hz frames and the torques tau (N m) that
 *      reproduce them, with gravity and the gencoord restraints applied
 *      (docs/formats.md#ktx-prescribed).
 *   2. A torque kinetics file <tmp>/torques.ktx with columns time, hip_flexion_torque_gcv,
 *      knee_flexion_torque_gcv (docs/formats.md#ktx-element-names: `<q>_torque` = applied
 *      generalized force, `_gcv` without a cut-off = interpolating quintic spline), and a forward
 *      params file: kick.jnt, no muscle file, the initial state = the smoothed motion at t0 (deg,
 *      deg/s), integrator tolerance 1e-8.
 *   3. dyn_run_params(forward): a forward simulation from t0 to t1 driven only by those
 *      torques plus gravity and the same restraints; its q at the frames is compared with the
 *      smoothed q.
 * Why it can fail, and what each case below isolates:
 *   - the torque between frames: a spline through 100 Hz samples of tau(t) differs from
 *     the torque the smoothed motion needs between the frames; the angle error it causes grows
 *     like the integral twice of that torque error / inertia. Case A uses the run's own 100 Hz
 *     torques (the lab's way); case B samples the inverse dynamics of the same smoothed motion
 *     at 1 kHz (dyn_kin_load + dyn_model_calc_inverse_dynamics) so that interpolation is no
 *     longer a factor.
 *   - the integrator: relative accuracy 1e-8 (CVODE); error contribution ~1e-6 deg.
 *   - restraints: stiff torques of q; the ID included them at the smoothed q, the forward run
 *     applies them at its own q: a departure is then fed back through a stiff spring.
 *   - open-loop instability: nothing pulls the forward run back onto the path, so an initial
 *     error grows with the motion's own dynamics (the kick is not a stable system).
 * Measured (this data set): the lab's own 100 Hz torques 0.015 deg (meets 0.05 deg, case A);
 * 200 Hz 0.0011 deg, 500 Hz 3.4e-5 deg, 1 kHz 2.0e-5 deg: the engine round trip itself is exact
 * to the interpolation and integrator error. The measured errors are printed. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim.h"
#include "dynsim_io.h"
#include "dynsim_tools.h"
#include "tools/tools_internal.h"

static char tmpdir[256];

/* column index or -1 */
static int col(const dyn_motion *m, const char *name) { return dyn_motion_find_column(m, name); }

static double at(const dyn_motion *m, int r, int c) { return m->data[(size_t)r * m->ncol + c]; }

/* write a torque kinetics file: n rows of (t, tau_hip, tau_knee) */
static int write_torques(const char *path, int n, const double *t, const double *tau) {
  FILE *fp = fopen(path, "w");
  if (!fp) return 0;
  fprintf(fp, "frames %d\nelements 3\notherdata 0\n", n);
  fprintf(fp, "time hip_flexion_torque_gcv knee_flexion_torque_gcv\n");
  for (int r = 0; r < n; r++) fprintf(fp, "%.17g %.17g %.17g\n", t[r], tau[2 * r], tau[2 * r + 1]);
  return fclose(fp) == 0;
}

/* the forward params: no muscles, initial state in deg and deg/s */
static int write_forward_params(const char *path, const char *ktx, const char *out, double t0,
                                double t1, const double *q0_deg, const double *u0_deg) {
  char cwd[4096];
  if (!getcwd(cwd, sizeof cwd)) return 0;
  FILE *fp = fopen(path, "w");
  if (!fp) return 0;
  fprintf(fp, "joint_file %s/models/kick/kick.jnt\n", cwd);
  fprintf(fp, "kinetics_file %s\noutput_motion_file %s\n", ktx, out);
  fprintf(fp, "start_time %.17g\nend_time %.17g\nstep_size 0.01\n", t0, t1);
  fprintf(fp, "integrator cvode\ntolerance 1e-8\n");
  fprintf(fp, "output_gencoord_values yes\noutput_muscle_activations no\n");
  fprintf(fp, "output_muscle_forces no\noutput_joint_torques no\n");
  fprintf(fp, "hip_flexion %.17g %.17g\nknee_flexion %.17g %.17g\n", q0_deg[0], u0_deg[0],
          q0_deg[1], u0_deg[1]);
  return fclose(fp) == 0;
}

/* forward run on torques (n samples), compared at the inverse run's frames; returns the worst
 * angle error (deg) and its time */
static double forward_error(const char *tag, const dyn_motion *inv, int n, const double *t,
                            const double *tau, double *t_worst) {
  char ktx[512], par[512], out[512];
  snprintf(ktx, sizeof ktx, "%s/torques_%s.ktx", tmpdir, tag);
  snprintf(par, sizeof par, "%s/params_%s.txt", tmpdir, tag);
  snprintf(out, sizeof out, "%s/forward_%s.mot", tmpdir, tag);
  const int ih = col(inv, "hip_flexion"), ik = col(inv, "knee_flexion");
  const int ihv = col(inv, "hip_flexion_vel"), ikv = col(inv, "knee_flexion_vel");
  const int it = col(inv, "time");
  const double t0 = at(inv, 0, it), t1 = at(inv, inv->nrow - 1, it);
  double q0[2] = {at(inv, 0, ih), at(inv, 0, ik)}, u0[2] = {at(inv, 0, ihv), at(inv, 0, ikv)};
  CHECK(write_torques(ktx, n, t, tau));
  CHECK(write_forward_params(par, ktx, out, t0, t1, q0, u0));
  dyn_error err;
  dyn_run_result fr;
  dyn_status st = dyn_run_params(par, NULL, &fr, &err);
  if (st != DYN_OK) fprintf(stderr, "forward run: %s:%d: %s\n", err.file, err.line, err.message);
  CHECK_STATUS(st, DYN_OK);
  if (st != DYN_OK) return INFINITY;
  CHECK(!fr.inverse);
  CHECK(fr.nrow == inv->nrow);
  const int fh = col(&fr.motion, "hip_flexion"), fk = col(&fr.motion, "knee_flexion");
  const int ft = col(&fr.motion, "time");
  CHECK(fh >= 0 && fk >= 0 && ft >= 0);
  double worst = 0, wh = 0, wk = 0;
  *t_worst = t0;
  for (int r = 0; r < fr.motion.nrow && r < inv->nrow; r++) {
    CHECK_NEAR(at(&fr.motion, r, ft), at(inv, r, it), 1e-9, 0); /* same frame times */
    double eh = fabs(at(&fr.motion, r, fh) - at(inv, r, ih));
    double ek = fabs(at(&fr.motion, r, fk) - at(inv, r, ik));
    if (eh > wh) wh = eh;
    if (ek > wk) wk = ek;
    if (eh > worst || ek > worst) {
      worst = eh > ek ? eh : ek;
      *t_worst = at(inv, r, it);
    }
  }
  printf("round trip %s: %d torque samples, worst |q_forward - q_smoothed| hip %.3g deg, knee "
         "%.3g deg (worst at t = %.2f s), %ld rhs evaluations\n", tag, n, wh, wk, *t_worst,
         fr.rhs_evaluations);
  dyn_run_result_free(&fr);
  return worst;
}

int main(void) {
  snprintf(tmpdir, sizeof tmpdir, "/tmp/dynsim_roundtrip_XXXXXX");
  if (!mkdtemp(tmpdir)) {
    perror("mkdtemp");
    return 1;
  }
  /* 1. the inverse run, outputs into the temp dir */
  dyn_run_def def = dyn_run_def_default();
  def.output_dir = tmpdir;
  dyn_run_result inv;
  dyn_error err;
  dyn_status st = dyn_run_params("data/params_inverse.txt", &def, &inv, &err);
  if (st) fprintf(stderr, "inverse run: %s:%d: %s\n", err.file, err.line, err.message);
  CHECK_STATUS(st, DYN_OK);
  if (st) return check_summary();
  CHECK(inv.inverse);
  const dyn_motion *mo = &inv.motion;
  const int it = col(mo, "time"), th = col(mo, "hip_flexion_torque"),
            tk = col(mo, "knee_flexion_torque");
  CHECK(it >= 0 && th >= 0 && tk >= 0);
  if (it < 0 || th < 0 || tk < 0) return check_summary();

  /* case A: the run's own 100 Hz torques, natural cubic spline in between */
  const int n = mo->nrow;
  double *t = malloc(sizeof(double) * (size_t)n), *tau = malloc(sizeof(double) * 2 * (size_t)n);
  for (int r = 0; r < n; r++) {
    t[r] = at(mo, r, it);
    tau[2 * r] = at(mo, r, th);
    tau[2 * r + 1] = at(mo, r, tk);
  }
  double tw;
  double eA = forward_error("100Hz", mo, n, t, tau, &tw);
  /* the bound, 0.05 deg over the whole kick, met by the lab's own 100 Hz torques when
   * they are interpolated with the quintic spline the `_gcv` tag without a cut-off gives
   * (docs/formats.md#ktx-element-names: interpolating, no smoothing). Measured 0.015 deg (knee),
   * 0.011 deg (hip) on the nominal kick, which stays inside the joint ranges. History: with cubic
   * `_spl` torques the same data gave 0.059 deg (a cubic's O(h^4) interpolation error of the torque
   * between frames, integrated twice by the open-loop forward run), and an earlier nominal kick
   * that ran into the joint restraints (~100 N m within a few frames) gave 0.46 deg. */
  CHECK(eA <= 0.05);

  /* case B: the inverse dynamics of the same smoothed motion sampled at 1 kHz (the run's own
   * kinetics functions: dyn_kin_load as dyn_run_params uses it) */
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", NULL, &err);
  CHECK(m != NULL);
  dyn_kin kin;
  st = m ? dyn_kin_load(&kin, "data/inverse.ktx", m, 0.0, 0.99, 0, &err) : DYN_ERR_MODEL;
  CHECK_STATUS(st, DYN_OK);
  if (m && st == DYN_OK) {
    const int nf = (int)lround((kin.t1 - kin.t0) * 1000) + 1;
    double *tf = malloc(sizeof(double) * (size_t)nf), *q = malloc(sizeof(double) * 2 * (size_t)nf);
    double *u = malloc(sizeof(double) * 2 * (size_t)nf);
    double *a = malloc(sizeof(double) * 2 * (size_t)nf);
    double *tauf = malloc(sizeof(double) * 2 * (size_t)nf);
    for (int r = 0; r < nf; r++) {
      tf[r] = r == nf - 1 ? kin.t1 : kin.t0 + r * 1e-3;
      for (int i = 0; i < 2; i++) {
        dyn_kin_eval(&kin, m, i, tf[r], &q[2 * r + i], &u[2 * r + i], &a[2 * r + i]);
      }
    }
    dyn_inverse_def idef = dyn_inverse_def_default();
    CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &idef, nf, q, u, a, 2, tauf, &err), DYN_OK);
    /* the 1 kHz torques agree with the run's at the common frames (same functions, same
     * engine: round-off only, 1e-9 N m) */
    for (int r = 0; r < n; r += 11) {
      int rf = (int)lround((t[r] - kin.t0) * 1000);
      CHECK_NEAR(tauf[2 * rf], tau[2 * r], 1e-9, 1e-12);
      CHECK_NEAR(tauf[2 * rf + 1], tau[2 * r + 1], 1e-9, 1e-12);
    }
    double eB = forward_error("1kHz", mo, nf, tf, tauf, &tw);
    /* the bound, 0.05 deg over the whole kick; measured 2.0e-5 deg, i.e. the inverse
     * and forward engines agree to the integrator's accuracy (1e-8 relative) plus the cubic
     * interpolation of 1 kHz torques */
    CHECK(eB <= 0.05);
    /* the same torques subsampled at 500 and 200 Hz: how fine the torque must be sampled */
    const int sub[2] = {2, 5};
    const char *tags[2] = {"500Hz", "200Hz"};
    double es[2];
    for (int j = 0; j < 2; j++) {
      int ns = (nf - 1) / sub[j] + 1;
      double *ts = malloc(sizeof(double) * (size_t)ns);
      double *taus = malloc(sizeof(double) * 2 * (size_t)ns);
      for (int r = 0; r < ns; r++) {
        ts[r] = tf[sub[j] * r];
        taus[2 * r] = tauf[2 * sub[j] * r];
        taus[2 * r + 1] = tauf[2 * sub[j] * r + 1];
      }
      es[j] = forward_error(tags[j], mo, ns, ts, taus, &tw);
      free(ts);
      free(taus);
    }
    /* 500 Hz and 200 Hz torque samples meet the 0.05 deg (measured 3.4e-5 and 0.0011 deg with the quintic) */
    CHECK(es[0] <= 0.05);
    CHECK(es[1] <= 0.05);
    free(tf);
    free(q);
    free(u);
    free(a);
    free(tauf);
    dyn_kin_free(&kin);
  }
  dyn_model_destroy(m);
  free(t);
  free(tau);
  dyn_run_result_free(&inv);

  /* clean up the temp dir (files we made; names known) */
  const char *names[] = {"inverse.mot", "inverse_out.ktx", "torques_100Hz.ktx", "params_100Hz.txt",
                         "forward_100Hz.mot", "torques_1kHz.ktx", "params_1kHz.txt",
                         "forward_1kHz.mot", "torques_500Hz.ktx", "params_500Hz.txt",
                         "forward_500Hz.mot", "torques_200Hz.ktx", "params_200Hz.txt",
                         "forward_200Hz.mot"};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
    char p[512];
    snprintf(p, sizeof p, "%s/%s", tmpdir, names[i]);
    remove(p);
  }
  rmdir(tmpdir);
  return check_summary();
}
