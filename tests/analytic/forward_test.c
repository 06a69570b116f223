/* forward_test.c -- forward dynamics of the kick model against independent references.
 * 1. Passive swing with the muscles removed and the joint restraints stripped from the model:
 *    total energy E = 1/2 u'M u - sum m g.p_com is conserved. M u is obtained through inverse
 *    dynamics (tau(q, 0, u) - tau(q, 0, 0) = M u), the potential from segment poses, so the
 *    check shares nothing with the integrator. Bound: drift <= 1e-5 of the energy scale at
 *    accuracy 1e-8 (local error ~1e-8 per step over ~1e3 steps), and it shrinks with accuracy.
 * 2. Activation dynamics inside a sim: SIMM model 4 with excitation 1 from a = 0 follows
 *    a(t) = 1 - exp(-(c1 + c2) t / tau) (docs/model.md#muscle-model-4 item 1; the equation is
 *    linear in a when e = 1 >= a); decay with e = 0 follows a0 exp(-c2 t / tau).
 * 3. Inverse dynamics on forward accelerations: at states of a muscle-driven kick, the
 *    joint torques that inverse dynamics needs (muscles not given to it) equal the muscle
 *    generalized forces sum_m r_m F_m that drove the sim (1e-8 relative).
 * 4. The three integrators give the same kick at accuracy 1e-8 (0.01 deg).
 * 5. Failures: a callback that fails stops the step with DYN_ERR_CALLBACK; a NaN torque
 *    gives DYN_ERR_STEP naming the time; the sim stays at its last good time.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim.h"

#define DEG 57.29577951308232

static dyn_model *load_without_restraints(void) {
  FILE *in = fopen("models/kick/kick.jnt", "r");
  char path[] = "/tmp/dyn_norestraintXXXXXX";
  int fd = mkstemp(path);
  FILE *out = fdopen(fd, "w");
  char line[1024];
  while (in && fgets(line, sizeof line, in)) {
    const char *p = line;
    while (*p == ' ' || *p == '\t') p++;
    if (!strncmp(p, "minrestraint", 12) || !strncmp(p, "maxrestraint", 12) ||
        !strncmp(p, "restraint", 9)) {
      continue;
    }
    fputs(line, out);
  }
  if (in) fclose(in);
  fclose(out);
  dyn_error err;
  dyn_model *m = dyn_model_load(path, NULL, &err);
  if (!m) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  unlink(path);
  return m;
}

static double energy(const dyn_model *m, const double *q, const double *u) {
  double z[2] = {0, 0}, t1[2], t0[2];
  dyn_error err;
  dyn_inverse_def d = dyn_inverse_def_default();
  d.include_restraints = 0;
  dyn_model_calc_inverse_dynamics(m, &d, 1, q, z, u, 2, t1, &err);
  dyn_model_calc_inverse_dynamics(m, &d, 1, q, z, z, 2, t0, &err);
  double ke = 0.5 * (u[0] * (t1[0] - t0[0]) + u[1] * (t1[1] - t0[1]));
  int ns = dyn_model_nsegment(m);
  double pos[3 * 16], R[9 * 16], g[3], pe = 0;
  dyn_model_calc_segment_poses(m, q, 2, pos, R, ns, &err);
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

static double passive_drift(const dyn_model *m, double accuracy, double *scale_out) {
  double q0[2] = {40 / DEG, 70 / DEG}, q[2], u[2];
  dyn_sim_def d = dyn_sim_def_default();
  d.muscles = 0;
  d.accuracy = accuracy;
  d.q0 = q0;
  d.enforce_ranges = 0; /* the stripped model swings freely */
  dyn_error err;
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  if (!s) return NAN;
  double u0[2] = {0, 0};
  double E0 = energy(m, q0, u0), worst = 0, kemax = 0;
  for (int k = 0; k < 100; k++) {
    if (dyn_sim_step(s, 0.01) != DYN_OK) {
      fprintf(stderr, "%s\n", dyn_sim_error(s)->message);
      dyn_sim_destroy(s);
      return NAN;
    }
    dyn_sim_get_q(s, q, 2);
    dyn_sim_get_u(s, u, 2);
    double E = energy(m, q, u);
    worst = fmax(worst, fabs(E - E0));
    double z0[2] = {0, 0};
    kemax = fmax(kemax, E - energy(m, q, z0));
  }
  dyn_sim_destroy(s);
  *scale_out = kemax;
  return worst;
}

typedef struct exc_const {
  double e;
} exc_const;
static int constant_exc(double t, int n, double *e, void *ud) {
  for (int i = 0; i < n; i++) e[i] = ((exc_const *)ud)->e;
  return 0;
}
static int failing_exc(double t, int n, double *e, void *ud) {
  for (int i = 0; i < n; i++) e[i] = 0;
  return t > 0.02 ? 1 : 0;
}
static int nan_torque(double t, int nq, const double *q, const double *u, double *tau, void *ud) {
  for (int i = 0; i < nq; i++) tau[i] = t > 0.02 ? NAN : 0;
  return 0;
}

int main(void) {
  dyn_error err;
  /* 1. energy */
  dyn_model *free_leg = load_without_restraints();
  CHECK(free_leg != NULL);
  if (free_leg) {
    double scale6, scale8;
    double d6 = passive_drift(free_leg, 1e-6, &scale6);
    double d8 = passive_drift(free_leg, 1e-8, &scale8);
    printf("passive swing energy drift: %.3g J at accuracy 1e-6, %.3g J at 1e-8 (kinetic energy "
           "up to %.3g J)\n", d6, d8, scale8);
    CHECK(isfinite(d6) && isfinite(d8));
    CHECK(d8 <= 1e-5 * scale8);
    CHECK(d8 < d6); /* drift shrinks with the tolerance: it is integration error */
    dyn_model_destroy(free_leg);
  }

  dyn_model *m = dyn_model_load("models/kick/kick.jnt", "models/kick/kick.msl", &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 1;
  }
  const int nm = dyn_model_nmuscle(m);
  dyn_muscle_state *ms = malloc(sizeof *ms * nm);

  /* 2. activation: rise with e = 1 for 50 ms, then decay with e = 0 */
  {
    exc_const ec = {1.0};
    dyn_sim_def d = dyn_sim_def_default();
    d.excitation = constant_exc;
    d.user_data = &ec;
    d.accuracy = 1e-9;
    double q0[2] = {0.2, 0.8};
    d.q0 = q0;
    dyn_sim *s = dyn_sim_create(m, &d, &err);
    CHECK(s != NULL);
    dyn_muscle_info mi;
    dyn_model_get_muscle_info(m, 0, &mi);
    const double rise = (mi.activation1 + mi.activation2) / mi.timescale_s;
    const double decay = mi.activation2 / mi.timescale_s;
    for (int k = 1; s && k <= 5; k++) {
      CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
      dyn_sim_get_muscle_states(s, ms, nm);
      /* 1e-6: integrator accuracy 1e-9 relative on a state of size <= 1 */
      CHECK_NEAR(ms[0].a, 1 - exp(-rise * 0.01 * k), 1e-6, 0);
    }
    double a0 = ms[0].a;
    ec.e = 0.0;
    for (int k = 1; s && k <= 5; k++) {
      CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
      dyn_sim_get_muscle_states(s, ms, nm);
      CHECK_NEAR(ms[0].a, a0 * exp(-decay * 0.01 * k), 1e-6, 0);
    }
    dyn_sim_destroy(s);
  }

  /* 3. inverse dynamics of forward accelerations = muscle generalized forces */
  {
    exc_const ec = {0.5};
    dyn_sim_def d = dyn_sim_def_default();
    d.excitation = constant_exc;
    d.user_data = &ec;
    double q0[2] = {0.0, 1.2};
    d.q0 = q0;
    dyn_sim *s = dyn_sim_create(m, &d, &err);
    CHECK(s != NULL);
    double *r = malloc(sizeof(double) * nm * 2);
    for (int f = 0; s && f < 20; f++) {
      if (f) CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
      double q[2], u[2], ud[2], tau[2];
      dyn_sim_get_q(s, q, 2);
      dyn_sim_get_u(s, u, 2);
      dyn_sim_get_udot(s, ud, 2);
      dyn_sim_get_muscle_states(s, ms, nm);
      dyn_sim_get_moment_arms(s, r, nm, 2);
      CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, NULL, 1, q, u, ud, 2, tau, &err), DYN_OK);
      for (int j = 0; j < 2; j++) {
        double Q = 0, scale = 1;
        for (int im = 0; im < nm; im++) {
          Q += r[im * 2 + j] * ms[im].F;
          scale += fabs(r[im * 2 + j] * ms[im].F);
        }
        CHECK_NEAR(tau[j], Q, 1e-8 * scale, 0);
      }
    }
    free(r);
    dyn_sim_destroy(s);
  }

  /* 4. integrators agree */
  {
    dyn_model *mk = dyn_model_load("models/kick/kick.jnt", "data/kick_nominal.msl", &err);
    CHECK(mk != NULL);
    double q0[2] = {-25 / DEG, 100 / DEG}, traj[3][100][2];
    for (int integ = 0; mk && integ < 3; integ++) {
      dyn_sim_def d = dyn_sim_def_default();
      d.integrator = (dyn_integrator)integ;
      d.accuracy = 1e-8;
      d.max_step_s = 0.01;
      d.q0 = q0;
      dyn_sim *s = dyn_sim_create(mk, &d, &err);
      CHECK(s != NULL);
      for (int k = 0; s && k < 100; k++) {
        CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
        dyn_sim_get_q(s, traj[integ][k], 2);
      }
      dyn_sim_destroy(s);
    }
    double worst = 0;
    for (int integ = 1; mk && integ < 3; integ++) {
      for (int k = 0; k < 100; k++) {
        for (int j = 0; j < 2; j++) {
          worst = fmax(worst, fabs(traj[integ][k][j] - traj[0][k][j]) * DEG);
        }
      }
    }
    printf("CVODE vs RK-Merson vs CPodes on the nominal kick: max difference %.3g deg\n", worst);
    CHECK(worst <= 0.01); /* deg; three 1e-8 solutions of the same ODE */
    /* CVODE with its own difference-quotient Jacobian instead of the structured one
       (src/sim/ode.c dyn_simode_jac): the Newton matrix only changes convergence, not the
       solution, so both solve the same ODE to 1e-8: 0.01 deg as above */
    dyn_sim_def d = dyn_sim_def_default();
    d.accuracy = 1e-8;
    d.max_step_s = 0.01;
    d.q0 = q0;
    d.cvode_dq_jacobian = 1;
    dyn_sim *s = mk ? dyn_sim_create(mk, &d, &err) : NULL;
    double wj = 0, qq[2];
    for (int k = 0; s && k < 100; k++) {
      CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
      dyn_sim_get_q(s, qq, 2);
      for (int j = 0; j < 2; j++) wj = fmax(wj, fabs(qq[j] - traj[0][k][j]) * DEG);
    }
    /* the switch took effect: a dense difference-quotient Jacobian costs one extra rhs call per
       state per Jacobian, so jacobian_rhs is a positive multiple of jacobians; the structured
       Jacobian (the default, checked below) costs none */
    dyn_cvode_stats cs;
    CHECK_STATUS(s ? dyn_sim_get_cvode_stats(s, &cs) : DYN_ERR_BAD_ARG, DYN_OK);
    CHECK(s && cs.jacobians > 0 && cs.jacobian_rhs > 0 && cs.jacobian_rhs % cs.jacobians == 0);
    CHECK(s && cs.steps > 0 && cs.rhs > 0);
    dyn_sim_destroy(s);
    d.cvode_dq_jacobian = 0;
    s = mk ? dyn_sim_create(mk, &d, &err) : NULL;
    for (int k = 0; s && k < 10; k++) CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
    CHECK_STATUS(s ? dyn_sim_get_cvode_stats(s, &cs) : DYN_ERR_BAD_ARG, DYN_OK);
    CHECK(s && cs.jacobians > 0 && cs.jacobian_rhs == 0);
    dyn_sim_destroy(s);
    d.integrator = DYN_INTEGRATOR_RK_MERSON;
    s = mk ? dyn_sim_create(mk, &d, &err) : NULL;
    CHECK_STATUS(s ? dyn_sim_get_cvode_stats(s, &cs) : DYN_ERR_BAD_ARG, DYN_ERR_UNSUPPORTED);
    dyn_sim_destroy(s);
    d.integrator = DYN_INTEGRATOR_CVODE;
    printf("CVODE structured vs difference-quotient Jacobian: max difference %.3g deg\n", wj);
    /* the nominal kick extends the knee from 70 to 22 deg in its first 0.3 s, through 44.12 deg,
       where med_gas's conditional femur point (active for knee_flexion in [-5.73, 44.12],
       kick.msl) switches on; switches are counted (docs/formats.md#msl-path-points) */
    s = mk ? dyn_sim_create(mk, &d, &err) : NULL;
    for (int k = 0; s && k < 30; k++) CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
    CHECK(s && dyn_sim_warning_count(s, DYN_WARN_PATH_SWITCH) >= 1);
    dyn_sim_destroy(s);
    CHECK(s != NULL && wj <= 0.01);
    dyn_model_destroy(mk);
  }

  /* 5. failures */
  {
    dyn_sim_def d = dyn_sim_def_default();
    d.excitation = failing_exc;
    dyn_sim *s = dyn_sim_create(m, &d, &err);
    CHECK(s != NULL);
    CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
    CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
    CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_ERR_CALLBACK);
    CHECK_NEAR(dyn_sim_time_s(s), 0.02, 1e-12, 0);
    dyn_sim_destroy(s);
    for (int integ = 0; integ < 3; integ++) {
      d = dyn_sim_def_default();
      d.integrator = (dyn_integrator)integ;
      d.torque = nan_torque;
      d.muscles = 0;
      s = dyn_sim_create(m, &d, &err);
      CHECK(s != NULL);
      dyn_status st = DYN_OK;
      for (int k = 0; s && k < 5 && st == DYN_OK; k++) st = dyn_sim_step(s, 0.01);
      CHECK_STATUS(st, DYN_ERR_STEP);
      if (s) {
        CHECK_STR_CONTAINS(dyn_sim_error(s)->message, "t = ");
        double q[2];
        dyn_sim_get_q(s, q, 2);
        CHECK(isfinite(q[0]) && isfinite(q[1]));
        CHECK(dyn_sim_time_s(s) <= 0.03 + 1e-12);
      }
      dyn_sim_destroy(s);
    }
  }
  free(ms);
  dyn_model_destroy(m);
  return check_summary();
}
