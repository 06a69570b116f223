/* inverse_hand_test.c -- the user's "comparison against hand-derived dynamics": inverse dynamics
 * of the kick model (models/kick) against the 2-DOF equations of motion derived by hand.
 *
 * Derivation (planar, all motion in the pelvis x-y plane; rotations about z):
 *   theta1 = hip_flexion (femur about +z at the hip centre h), theta2 = knee_flexion (tibia about
 *   -z, so its absolute angle is phi2 = theta1 - theta2). R(phi) is the 2-D rotation, J = R(90 deg),
 *   so dR(phi)/dphi = R(phi) J and J^2 = -1.
 *   Femur COM     p1 = h + R(theta1) c1
 *   Tibia origin  pk = h + R(theta1) s(theta2),  s = (sx, sy) the knee splines (femur frame)
 *   Tibia COM     p2 = pk + R(phi2) c2
 *   Accelerations (dots = time derivatives, s' = ds/dtheta2 in per-radian units):
 *     a1 = th1'' R J c1 - th1'^2 R c1
 *     a2 = th1'' R J s - th1'^2 R s + 2 th1' th2' R J s' + R (s'' th2'^2 + s' th2'')
 *          + phi2'' R2 J c2 - phi2'^2 R2 c2,            R = R(theta1), R2 = R(phi2)
 *   Partial velocities: dp1/dth1 = R J c1; dp2/dth1 = R J s + R2 J c2; dp2/dth2 = R s' - R2 J c2;
 *                       dphi1/dth1 = 1, dphi2/dth1 = 1, dphi2/dth2 = -1.
 *   Kane's equations (generalized active + inertia forces = joint torque):
 *     tau_j = sum_b [ m_b (a_b - g) . dp_b/dth_j + Izz_b phi_b'' dphi_b/dth_j ]
 *   which is tau = M(q) q'' + C(q, q') - G(q), the torque the joints must supply.
 * The patella is a massless kinematic segment in the kick model (models/README.md), so it does
 * not enter; the test checks that assumption. Restraints are switched off (they are tested
 * elsewhere) so random states may be anywhere.
 * Tolerance 1e-9 relative (issue: <= 1e-9): both routes are exact up to round-off (~1e-14);
 * the spline derivatives come from the same FMM coefficients on both sides.
 */
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "dynsim.h"
#include "dynsim_io.h"

#define DEG (180.0 / 3.14159265358979323846)

static void rot(double phi, const double v[2], double out[2]) {
  out[0] = cos(phi) * v[0] - sin(phi) * v[1];
  out[1] = sin(phi) * v[0] + cos(phi) * v[1];
}
static void rotJ(double phi, const double v[2], double out[2]) { /* R(phi) J v */
  double jv[2] = {-v[1], v[0]};
  rot(phi, jv, out);
}
static double dot(const double a[2], const double b[2]) { return a[0] * b[0] + a[1] * b[1]; }

/* deterministic uniform in [lo, hi] */
static double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", NULL, &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 1;
  }
  dyn_jnt_file jnt;
  CHECK_STATUS(dyn_jnt_read("models/kick/kick.jnt", &jnt, &err), DYN_OK);
  int ih = dyn_model_find_q(m, "hip_flexion"), ik = dyn_model_find_q(m, "knee_flexion");
  int sf = dyn_model_find_segment(m, "femur"), st = dyn_model_find_segment(m, "tibia");
  int sp = dyn_model_find_segment(m, "patella");
  CHECK(ih >= 0 && ik >= 0 && sf >= 0 && st >= 0);
  CHECK(dyn_model_nq(m) == 2);
  /* the knee joint: tx, ty functions of knee_flexion, r3 about -z (assumed below) */
  const dyn_jnt_joint *knee = NULL, *hip = NULL;
  for (int j = 0; j < jnt.njoint; j++) {
    if (jnt.joints[j].child == dyn_jnt_find_segment(&jnt, "tibia")) knee = &jnt.joints[j];
    if (jnt.joints[j].child == dyn_jnt_find_segment(&jnt, "femur")) hip = &jnt.joints[j];
  }
  CHECK(knee && hip);
  if (!knee || !hip) return check_summary();
  CHECK(knee->dof[0].kind == DYN_DOF_FUNCTION && knee->dof[1].kind == DYN_DOF_FUNCTION);
  CHECK(fabs(knee->axis[2][2] + 1) < 1e-12 && fabs(hip->axis[2][2] - 1) < 1e-12);
  const dyn_function *fx = &jnt.functions[knee->dof[0].function];
  const dyn_function *fy = &jnt.functions[knee->dof[1].function];

  dyn_segment_info fi, ti, pi;
  dyn_model_get_segment_info(m, sf, &fi);
  dyn_model_get_segment_info(m, st, &ti);
  if (sp >= 0) {
    dyn_model_get_segment_info(m, sp, &pi);
    CHECK(pi.mass_kg == 0.0); /* derivation assumes a massless patella */
  }
  double g3[3];
  dyn_model_get_gravity(m, g3);
  const double g[2] = {g3[0], g3[1]};
  const double m1 = fi.mass_kg, m2 = ti.mass_kg, I1 = fi.inertia[8], I2 = ti.inertia[8];
  const double c1[2] = {fi.com_m[0], fi.com_m[1]}, c2[2] = {ti.com_m[0], ti.com_m[1]};
  /* hip centre = femur origin in ground (independent of the hip angle) */
  int ns = dyn_model_nsegment(m);
  double *pos = malloc(sizeof(double) * 3 * ns), *R = malloc(sizeof(double) * 9 * ns);
  double q0[2] = {0, 0};
  CHECK_STATUS(dyn_model_calc_segment_poses(m, q0, 2, pos, R, ns, &err), DYN_OK);
  /* the pelvis frame is parallel to ground in the kick model (checked) */
  CHECK(fabs(R[9 * sf + 0] - 1) < 1e-12 && fabs(R[9 * sf + 4] - 1) < 1e-12);

  dyn_inverse_def def = dyn_inverse_def_default();
  def.include_restraints = 0;
  unsigned seed = 12345;
  double worst = 0;
  /* 200 moving states, then 50 static ones: holding torques = gravity torques by hand */
  for (int trial = 0; trial < 250; trial++) {
    double q[2], u[2], a[2], tau[2];
    q[ih] = urand(&seed, -0.6, 2.0);
    q[ik] = urand(&seed, 0.0, 2.0);
    u[ih] = urand(&seed, -15, 15);
    u[ik] = urand(&seed, -25, 25);
    a[ih] = urand(&seed, -300, 300);
    a[ik] = urand(&seed, -500, 500);
    if (trial >= 200) u[0] = u[1] = a[0] = a[1] = 0;
    CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &def, 1, q, u, a, 2, tau, &err), DYN_OK);

    double th1 = q[ih], th2 = q[ik], w1 = u[ih], w2 = u[ik], al1 = a[ih], al2 = a[ik];
    double phi2 = th1 - th2, w2a = w1 - w2, al2a = al1 - al2;
    double d1x, d2x, d1y, d2y;
    double s[2] = {dyn_function_eval(fx, th2 * DEG, &d1x, &d2x), dyn_function_eval(fy, th2 * DEG, &d1y, &d2y)};
    double s1[2] = {d1x * DEG, d1y * DEG}, s2[2] = {d2x * DEG * DEG, d2y * DEG * DEG};
    double t0[2], t1[2], t2[2], t3[2];
    /* femur */
    double a1[2], J1[2];
    rotJ(th1, c1, J1);
    rot(th1, c1, t0);
    for (int i = 0; i < 2; i++) a1[i] = al1 * J1[i] - w1 * w1 * t0[i];
    /* tibia */
    double a2[2], P21[2], P22[2];
    rotJ(th1, s, t0);
    rot(th1, s, t1);
    rotJ(th1, s1, t2);
    double ss[2] = {s2[0] * w2 * w2 + s1[0] * al2, s2[1] * w2 * w2 + s1[1] * al2};
    rot(th1, ss, t3);
    double J2c[2], R2c[2], Rs1[2];
    rotJ(phi2, c2, J2c);
    rot(phi2, c2, R2c);
    rot(th1, s1, Rs1);
    for (int i = 0; i < 2; i++) {
      a2[i] = al1 * t0[i] - w1 * w1 * t1[i] + 2 * w1 * w2 * t2[i] + t3[i] + al2a * J2c[i] -
              w2a * w2a * R2c[i];
      P21[i] = t0[i] + J2c[i];
      P22[i] = Rs1[i] - J2c[i];
    }
    double f1[2] = {m1 * (a1[0] - g[0]), m1 * (a1[1] - g[1])};
    double f2[2] = {m2 * (a2[0] - g[0]), m2 * (a2[1] - g[1])};
    double tau_h = dot(f1, J1) + I1 * al1 + dot(f2, P21) + I2 * al2a;
    double tau_k = dot(f2, P22) - I2 * al2a;
    /* 1e-9 relative plus 1e-9 N m absolute for torques near zero (round-off level) */
    CHECK_NEAR(tau[ih], tau_h, 1e-9, 1e-9);
    CHECK_NEAR(tau[ik], tau_k, 1e-9, 1e-9);
    double e = fmax(fabs(tau[ih] - tau_h) / (1 + fabs(tau_h)), fabs(tau[ik] - tau_k) / (1 + fabs(tau_k)));
    if (e > worst) worst = e;
  }
  printf("worst relative difference over 250 random states: %.3g\n", worst);
  free(pos);
  free(R);
  dyn_jnt_free(&jnt);
  dyn_model_destroy(m);
  return check_summary();
}
