/* wrap_dynamics_test.c -- wrapping muscles in the dynamics (issue 14), on the test model
 * tests/model/fixtures/wraplimb (shoulder, elbow, knee, patella wraps):
 * 1. it loads, and inverse dynamics runs (static pose: the joint torques hold the weight,
 *    finite);
 * 2. the forces really reach the bodies: at states of a forward run with excited wrapping
 *    muscles, the joint torques inverse dynamics needs for the forward accelerations (muscles
 *    not given to it) equal sum_m F_m r_m, with r = -dL/dq (checked against central
 *    differences in tests/model/wrap_test.c). The point forces the engine applies include
 *    those at the tangent points on the wrap objects' segments; leaving them out would break
 *    the equality at every coordinate between a wrap segment and the muscle's ends.
 *    1e-8 relative, as in tests/analytic/forward_test.c (same computation in two routes);
 * 3. energy: with passive (unexcited) muscles the skeleton's energy E = 1/2 u'M u + potential
 *    changes only by the work of the muscle tensions, so E(t) + int F dL = E(0). A Hill
 *    muscle is not a lossless spring (its fibre is damped), so this balance is the check;
 *    int F dL is a trapezoid sum over the sampling steps (accuracy 1e-9). The muscles run the
 *    Thelen law here: SIMM model 4's piecewise fibre-velocity law puts kinks in F(t) that
 *    make the trapezoid sum converge at first order only (measured: 2.3e-4 J at 0.5 ms,
 *    4.8e-4 J at 1 ms, the same with and without wrapping). Bounds below, for the wrapped
 *    model and for the same muscles with their wrapobject lines removed;
 * 4. reactions: along the run, knee and shoulder contact forces equal the inertial, gravity
 *    and per-muscle parts (1e-8 relative, as tests/analytic/reaction_test.c), wrapping
 *    muscles crossing the joint. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim.h"

#define JNT "tests/model/fixtures/wraplimb.jnt"
#define MSL "tests/model/fixtures/wraplimb.msl"

static int exc_on(double t, int n, double *e, void *ud) {
  (void)t;
  for (int i = 0; i < n; i++) e[i] = *(const double *)ud;
  return 0;
}

/* the muscle file without its wrapobject lines (the no-wrap twin of the energy check) */
static dyn_model *load_unwrapped(void) {
  FILE *in = fopen(MSL, "r");
  char path[] = "/tmp/dyn_nowrapXXXXXX";
  int fd = mkstemp(path);
  FILE *out = fdopen(fd, "w");
  char line[1024];
  while (in && out && fgets(line, sizeof line, in)) {
    if (!strncmp(line, "wrapobject", 10)) continue;
    fputs(line, out);
  }
  if (in) fclose(in);
  if (out) fclose(out);
  dyn_error err;
  dyn_model *m = dyn_model_load(JNT, path, &err);
  if (!m) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  unlink(path);
  return m;
}

static double energy(const dyn_model *m, const double *q, const double *u) {
  const int nq = dyn_model_nq(m);
  double z[8] = {0}, t1[8], t0[8];
  dyn_error err;
  dyn_inverse_def d = dyn_inverse_def_default();
  dyn_model_calc_inverse_dynamics(m, &d, 1, q, z, u, nq, t1, &err);
  dyn_model_calc_inverse_dynamics(m, &d, 1, q, z, z, nq, t0, &err);
  double ke = 0;
  for (int j = 0; j < nq; j++) ke += 0.5 * u[j] * (t1[j] - t0[j]);
  int ns = dyn_model_nsegment(m);
  double pos[3 * 16], R[9 * 16], g[3], pe = 0;
  dyn_model_calc_segment_poses(m, q, nq, pos, R, ns, &err);
  dyn_model_get_gravity(m, g);
  for (int s = 0; s < ns; s++) {
    dyn_segment_info si;
    dyn_model_get_segment_info(m, s, &si);
    for (int i = 0; i < 3; i++) {
      double c = pos[3 * s + i];
      for (int j = 0; j < 3; j++) c += R[9 * s + 3 * i + j] * si.com_m[j];
      pe -= si.mass_kg * g[i] * c;
    }
  }
  return ke + pe;
}

/* worst |E + W - E0| over 0.4 s of a passive run; *scale the largest kinetic energy */
static double balance_drift(const dyn_model *m, double dt, double *scale) {
  const int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m);
  double q0[8], u0[8] = {0.5, -0.3, 1.0, 0.8, -1.5}, q[8], u[8];
  for (int j = 0; j < nq; j++) {
    dyn_q_info qi;
    dyn_model_get_q_info(m, j, &qi);
    q0[j] = qi.default_value;
  }
  const double zero = 0;
  dyn_sim_def d = dyn_sim_def_default();
  d.excitation = exc_on;
  d.user_data = (void *)&zero;
  d.accuracy = 1e-9;
  d.q0 = q0;
  d.u0 = u0;
  d.enforce_ranges = 0;
  dyn_muscle_law laws[16];
  for (int i = 0; i < 16; i++) laws[i] = DYN_MUSCLE_THELEN2003;
  d.muscle_law = laws;  /* smooth in its state (model 4's fibre law has kinks) */
  dyn_error err;
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  if (!s) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return NAN;
  }
  dyn_muscle_state ms0[16], ms1[16];
  dyn_sim_get_muscle_states(s, ms0, nm);
  const double E0 = energy(m, q0, u0);
  double W = 0, worst = 0;
  const int nstep = (int)(0.4 / dt + 0.5);
  *scale = 0;
  for (int k = 0; k < nstep; k++) {
    if (dyn_sim_step(s, dt) != DYN_OK) {
      fprintf(stderr, "%s\n", dyn_sim_error(s)->message);
      dyn_sim_destroy(s);
      return NAN;
    }
    dyn_sim_get_muscle_states(s, ms1, nm);
    dyn_sim_get_q(s, q, nq);
    dyn_sim_get_u(s, u, nq);
    for (int im = 0; im < nm; im++) {
      W += 0.5 * (ms0[im].F + ms1[im].F) * (ms1[im].lmt - ms0[im].lmt);
      ms0[im] = ms1[im];
    }
    double z[8] = {0};
    const double E = energy(m, q, u);
    *scale = fmax(*scale, E - energy(m, q, z));
    worst = fmax(worst, fabs(E + W - E0));
  }
  dyn_sim_destroy(s);
  return worst;
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load(JNT, MSL, &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 1;
  }
  const int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m);
  CHECK(nq == 5 && nm == 9);

  /* 1. inverse dynamics at the default pose, at rest */
  {
    double q[8], z[8] = {0}, tau[8];
    for (int j = 0; j < nq; j++) {
      dyn_q_info qi;
      dyn_model_get_q_info(m, j, &qi);
      q[j] = qi.default_value;
    }
    CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, NULL, 1, q, z, z, nq, tau, &err), DYN_OK);
    for (int j = 0; j < nq; j++) CHECK(isfinite(tau[j]));
  }

  /* 2 and 4. a forward run with every muscle excited */
  {
    const double e = 0.3;
    dyn_sim_def d = dyn_sim_def_default();
    d.excitation = exc_on;
    d.user_data = (void *)&e;
    d.accuracy = 1e-8;
    d.enforce_ranges = 0;
    dyn_sim *s = dyn_sim_create(m, &d, &err);
    CHECK(s != NULL);
    int knee = -1, shoulder = -1;
    for (int j = 0; j < dyn_model_njoint(m); j++) {
      if (!strcmp(dyn_model_joint_name(m, j), "knee")) knee = j;
      if (!strcmp(dyn_model_joint_name(m, j), "shoulder")) shoulder = j;
    }
    CHECK(knee >= 0 && shoulder >= 0);
    dyn_muscle_state ms[16];
    double r[16 * 8], part[16 * 3], worst_q = 0, worst_r = 0;
    int wraps_seen = 0;
    for (int f = 0; s && f < 25; f++) {
      if (f && dyn_sim_step(s, 0.004) != DYN_OK) {
        fprintf(stderr, "step failed: %s\n", dyn_sim_error(s)->message);
        CHECK(0);
        break;
      }
      double q[8], u[8], ud[8], tau[8];
      dyn_sim_get_q(s, q, nq);
      dyn_sim_get_u(s, u, nq);
      dyn_sim_get_udot(s, ud, nq);
      dyn_sim_get_muscle_states(s, ms, nm);
      dyn_sim_get_moment_arms(s, r, nm, nq);
      for (int im = 0; im < nm; im++) {
        dyn_muscle_info mi;
        int w[4] = {0};
        dyn_model_get_muscle_info(m, im, &mi);
        CHECK_STATUS(dyn_model_calc_muscle_wraps(m, q, nq, im, w, NULL, mi.nwrap, &err), DYN_OK);
        for (int k = 0; k < mi.nwrap; k++) wraps_seen += w[k];
      }
      CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, NULL, 1, q, u, ud, nq, tau, &err), DYN_OK);
      for (int j = 0; j < nq; j++) {
        double Q = 0, scale = 1;
        for (int im = 0; im < nm; im++) {
          Q += ms[im].F * r[im * nq + j];
          scale = fmax(scale, fabs(ms[im].F * r[im * nq + j]));
        }
        CHECK_NEAR(tau[j], Q, 1e-8 * scale, 0);
        worst_q = fmax(worst_q, fabs(tau[j] - Q) / scale);
      }
      const int joints[2] = {knee, shoulder};
      for (int ij = 0; ij < 2; ij++) {
        dyn_reaction rc;
        CHECK_STATUS(dyn_sim_calc_reaction(s, joints[ij], &rc, part, nm), DYN_OK);
        double scale = 1;
        for (int i = 0; i < 3; i++) scale = fmax(scale, fabs(rc.contact_force_N[i]));
        for (int i = 0; i < 3; i++) {
          double sum = rc.inertial_part_N[i] + rc.gravity_part_N[i] + rc.external_part_N[i];
          for (int im = 0; im < nm; im++) sum += part[3 * im + i];
          CHECK_NEAR(sum, rc.contact_force_N[i], 1e-8 * scale, 0);
          worst_r = fmax(worst_r, fabs(sum - rc.contact_force_N[i]) / scale);
        }
      }
    }
    printf("wraplimb forward run: %d wrap contacts seen over 25 frames; inverse torques vs "
           "sum F r: worst %.3g relative; reaction sums: worst %.3g relative\n", wraps_seen,
           worst_q, worst_r);
    CHECK(wraps_seen > 25);  /* the run did wrap (several muscles at most frames) */
    dyn_sim_destroy(s);
  }

  /* 3. energy balance with passive muscles, wrapped and not */
  {
    double scale_w = 0, scale_n = 0, scale2 = 0;
    const double dw2 = balance_drift(m, 0.001, &scale2);
    const double dw = balance_drift(m, 0.0005, &scale_w);
    dyn_model *plain = load_unwrapped();
    CHECK(plain != NULL);
    const double dn = plain ? balance_drift(plain, 0.0005, &scale_n) : NAN;
    printf("passive run energy balance |E + int F dL - E0| over 0.4 s: wrapped %.3g J (sampled "
           "every 1 ms: %.3g J), unwrapped %.3g J (kinetic energy up to %.3g J and %.3g J)\n",
           dw, dw2, dn, scale_w, scale_n);
    CHECK(isfinite(dw) && isfinite(dw2) && isfinite(dn));
    /* the residual is the trapezoid error of int F dL, second order in the sampling step
     * (it falls by 4 when the step halves), and the no-wrap twin shows the same size; bound
     * 1e-5 of the kinetic energy, as the passive swing of tests/analytic/forward_test.c. A
     * wrap force not reaching the wrap segment would leave a residual of the order of its
     * work, F R dtheta ~ 20 N x 0.03 m x 1 rad ~ 0.6 J, that does not shrink with the step. */
    CHECK(dw < 0.35 * dw2);
    CHECK(dw <= 1e-5 * scale_w);
    CHECK(dn <= 1e-5 * scale_n);
    dyn_model_destroy(plain);
  }
  dyn_model_destroy(m);
  return check_summary();
}
