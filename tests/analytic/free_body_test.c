/* free_body_test.c -- a rigid body on a 6-DOF SIMM joint (tests/unit/fixtures/free_body.jnt:
 * `order t r1 r2 r3`, six identity DOFs): the generic custom mobilizer with six coordinates.
 * With the mass centre at the body origin, the translations are a free fall whatever the body
 * does: y(t) = y0 + v0 t - g t^2 / 2, x(t) = x0 + vx t (exact; tolerance 1e-7 m from the
 * integrator at accuracy 1e-9 over 1 s). The rotation is torque-free (Euler's equations): the
 * rotational kinetic energy 1/2 u'M u of the rotation coordinates is conserved (1e-6 relative)
 * while the Euler angles and their rates change non-trivially (a tumbling body with three
 * distinct principal moments). M u comes from inverse dynamics, independent of the integrator.
 */
#include <math.h>

#include "check.h"
#include "dynsim.h"

static double rot_ke(const dyn_model *m, const double *q, const double *u) {
  double z[6] = {0}, ur[6] = {0}, t1[6], t0[6];
  for (int i = 3; i < 6; i++) ur[i] = u[i];
  dyn_inverse_def d = dyn_inverse_def_default();
  d.include_gravity = 0;
  dyn_error err;
  dyn_model_calc_inverse_dynamics(m, &d, 1, q, z, ur, 6, t1, &err);
  dyn_model_calc_inverse_dynamics(m, &d, 1, q, z, z, 6, t0, &err);
  double ke = 0;
  for (int i = 3; i < 6; i++) ke += 0.5 * ur[i] * (t1[i] - t0[i]);
  return ke;
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load("tests/unit/fixtures/free_body.jnt", NULL, &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 1;
  }
  CHECK(dyn_model_nq(m) == 6);
  dyn_joint_info ji;
  CHECK_STATUS(dyn_model_get_joint_info(m, 0, &ji), DYN_OK);
  CHECK(ji.kind == DYN_JOINT_CUSTOM && ji.nmobility == 6);
  const char *names[6] = {"px", "py", "pz", "rx", "ry", "rz"};
  for (int i = 0; i < 6; i++) CHECK(dyn_model_find_q(m, names[i]) == i);
  double q0[6] = {0.1, 2.0, -0.3, 0.2, 0.1, -0.4}, u0[6] = {0.5, 3.0, 0.0, 2.0, -1.0, 3.0};
  dyn_sim_def d = dyn_sim_def_default();
  d.integrator = DYN_INTEGRATOR_RK_MERSON;
  d.accuracy = 1e-9;
  d.q0 = q0;
  d.u0 = u0;
  d.muscles = 0;
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  CHECK(s != NULL);
  const double g = 9.80665, ke0 = rot_ke(m, q0, u0);
  double worst_y = 0, worst_ke = 0, q[6], u[6];
  for (int k = 1; s && k <= 100; k++) {
    CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
    double t = 0.01 * k;
    dyn_sim_get_q(s, q, 6);
    dyn_sim_get_u(s, u, 6);
    worst_y = fmax(worst_y, fabs(q[1] - (q0[1] + u0[1] * t - 0.5 * g * t * t)));
    worst_y = fmax(worst_y, fabs(q[0] - (q0[0] + u0[0] * t)));
    worst_ke = fmax(worst_ke, fabs(rot_ke(m, q, u) - ke0) / ke0);
  }
  printf("free body: translation error %.3g m, rotational energy drift %.3g (relative); final "
         "Euler rates %.3f %.3f %.3f rad/s\n", worst_y, worst_ke, u[3], u[4], u[5]);
  CHECK(worst_y <= 1e-7);
  CHECK(worst_ke <= 1e-6);
  /* the body tumbles: the Euler rates are not constant (torque-free motion of an asymmetric
     body), so the check above exercised the rotational coupling, not a trivial spin */
  CHECK(fabs(u[3] - u0[3]) + fabs(u[4] - u0[4]) + fabs(u[5] - u0[5]) > 0.1);
  dyn_sim_destroy(s);
  dyn_model_destroy(m);
  return check_summary();
}
