/* coupled_test.c -- issue 13 item 4: a MASSIVE kinematic segment is exact. The fixture
 * tests/io/compat/patella_knee.jnt is a planar hip (q1) and knee (q2), pins about +z, with a
 * 0.0975 kg patella whose pose in the tibia is a function of the knee angle only:
 * origin s(q2) = (sx0 + sx1 q2, sy0 + sy1 q2), rotation k q2 (k = 1/2). dynsim gives it a
 * body on a mobilizer of its own, coupled to the knee (docs/model.md#coupled-coordinates).
 *
 * Hand derivation (R(phi) the 2-D rotation, J = R(90 deg), d/dphi R = R J, J^2 = -1):
 *   angles  phi1 = q1 (femur), phi2 = q1 + q2 (tibia), phi3 = q1 + (1 + k) q2 (patella)
 *   femur COM    p1 = R(phi1) c1
 *   knee centre  o2 = R(phi1) d,       d = (0, -0.4)
 *   tibia COM    p2 = o2 + R(phi2) c2
 *   patella      o3 = o2 + R(phi2) s(q2),   p3 = o3 + R(phi3) c3
 * For P = R(phi) v(t):  P'' = phi'' R J v - phi'^2 R v + 2 phi' R J v' + R v''  and
 * dP/dq_i = (dphi/dq_i) R J v + R dv/dq_i, with v' = s1 q2', v'' = s1 q2'' for v = s.
 * Kane: tau_i = sum_b [ m_b (a_b - g) . dp_b/dq_i + Izz_b phi_b'' dphi_b/dq_i ].
 * Checks:
 *  1. inverse-dynamics torques = the hand tau at 200 random states, 1e-9 relative (both exact
 *     up to round-off ~1e-14); the old lumped treatment (patella fixed in the tibia at the
 *     default knee angle) differs from the hand tau by more than 1e-4 relative somewhere, so
 *     the check can tell the two apart;
 *  2. the hip reaction (inverse run, torques applied) = sum_b m_b (a_b - g) over all three
 *     bodies (Newton on everything distal to the hip), 1e-9 relative: the constraint's load
 *     reaches the hip through the knee;
 *  3. a passive forward run (no torques) conserves the hand energy
 *     E = sum_b 1/2 m_b |p_b'|^2 + 1/2 Izz_b phi_b'^2 - m_b g . p_b, with CVODE and with
 *     RK-Merson: drift below 1e-5 of the kinetic-energy scale at accuracy 1e-8 (integration
 *     error only; with a wrong patella inertia the run follows other equations and E drifts by
 *     ~1e-3 of that scale);
 *  4. dyn_sim_set_q and dyn_sim_set_u on a sim created at the default state carry the patella's
 *     copy of the knee angle along: the accelerations Simbody then gives make the hand torques
 *     of the passive leg zero, 1e-9 of m g l (about 1e-15 N m found; with the copy left at the
 *     default state, 6e-3 N m). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dynsim.h"

#define DEG (180.0 / 3.14159265358979323846)
#define FIX "tests/io/compat/patella_knee.jnt"

static void rot(double phi, const double v[2], double out[2]) {
  out[0] = cos(phi) * v[0] - sin(phi) * v[1];
  out[1] = sin(phi) * v[0] + cos(phi) * v[1];
}
static void rotJ(double phi, const double v[2], double out[2]) {
  const double jv[2] = {-v[1], v[0]};
  rot(phi, jv, out);
}
static double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

/* the fixture's numbers */
static const double M[3] = {7.0, 3.5, 0.0975}, IZ[3] = {0.12, 0.05, 0.00012};
static const double C[3][2] = {{0, -0.17}, {0, -0.18}, {0.01, 0.02}}, D[2] = {0, -0.4};
static const double G[2] = {0, -9.80665};
static const double KP = 0.5;

typedef struct hand {
  double a[3][2], P[3][2][2], w[3], al[3], dphi[3][2], v[3][2], p[3][2];
} hand;

/* P = R(phi) v with v' and v'' ; adds acceleration, position and velocity parts */
static void term(double phi, double w, double al, const double v[2], const double v1[2],
                 const double v2[2], double acc[2], double pos[2], double vel[2]) {
  double Rv[2], RJv[2], RJv1[2], Rv1[2], Rv2[2];
  rot(phi, v, Rv);
  rotJ(phi, v, RJv);
  rotJ(phi, v1, RJv1);
  rot(phi, v1, Rv1);
  rot(phi, v2, Rv2);
  for (int i = 0; i < 2; i++) {
    acc[i] += al * RJv[i] - w * w * Rv[i] + 2 * w * RJv1[i] + Rv2[i];
    pos[i] += Rv[i];
    vel[i] += w * RJv[i] + Rv1[i];
  }
}

/* hand kinematics; lumped = patella frozen in the tibia at knee angle q2_fixed */
static void kinematics(const double q[2], const double u[2], const double a[2], int lumped,
                       double q2_fixed, hand *h) {
  const double sx0 = 0.045, sx1 = -0.03 / 180 * DEG, sy0 = -0.04, sy1 = -0.04 / 180 * DEG;
  const double qk = lumped ? q2_fixed : q[1];
  const double s[2] = {sx0 + sx1 * qk, sy0 + sy1 * qk};
  const double s1[2] = {lumped ? 0 : sx1 * u[1], lumped ? 0 : sy1 * u[1]};
  const double s2[2] = {lumped ? 0 : sx1 * a[1], lumped ? 0 : sy1 * a[1]};
  const double ds[2] = {lumped ? 0 : sx1, lumped ? 0 : sy1}, z[2] = {0, 0};
  const double phi[3] = {q[0], q[0] + q[1], q[0] + q[1] + KP * qk};
  const double kk = lumped ? 0 : KP;
  h->w[0] = u[0], h->w[1] = u[0] + u[1], h->w[2] = u[0] + (1 + kk) * u[1];
  h->al[0] = a[0], h->al[1] = a[0] + a[1], h->al[2] = a[0] + (1 + kk) * a[1];
  const double dphi[3][2] = {{1, 0}, {1, 1}, {1, 1 + kk}};
  memcpy(h->dphi, dphi, sizeof dphi);
  memset(h->a, 0, sizeof h->a);
  memset(h->p, 0, sizeof h->p);
  memset(h->v, 0, sizeof h->v);
  memset(h->P, 0, sizeof h->P);
  double o2a[2] = {0, 0}, o2p[2] = {0, 0}, o2v[2] = {0, 0};
  term(phi[0], h->w[0], h->al[0], C[0], z, z, h->a[0], h->p[0], h->v[0]);
  term(phi[0], h->w[0], h->al[0], D, z, z, o2a, o2p, o2v);
  for (int b = 1; b < 3; b++) {
    memcpy(h->a[b], o2a, sizeof o2a);
    memcpy(h->p[b], o2p, sizeof o2p);
    memcpy(h->v[b], o2v, sizeof o2v);
  }
  term(phi[1], h->w[1], h->al[1], C[1], z, z, h->a[1], h->p[1], h->v[1]);
  term(phi[1], h->w[1], h->al[1], s, s1, s2, h->a[2], h->p[2], h->v[2]);
  term(phi[2], h->w[2], h->al[2], C[2], z, z, h->a[2], h->p[2], h->v[2]);
  /* partial velocities */
  double t[2];
  for (int i = 0; i < 2; i++) {
    const double e1 = i == 0;  /* dphi1/dq_i */
    rotJ(phi[0], C[0], t);
    for (int c = 0; c < 2; c++) h->P[0][i][c] = e1 * t[c];
    double o2[2];
    rotJ(phi[0], D, o2);
    for (int c = 0; c < 2; c++) o2[c] *= e1;
    rotJ(phi[1], C[1], t);
    for (int c = 0; c < 2; c++) h->P[1][i][c] = o2[c] + t[c];  /* dphi2/dq_i = 1 */
    double Rs[2], RJs[2], dsi[2] = {i == 1 ? ds[0] : 0, i == 1 ? ds[1] : 0};
    rotJ(phi[1], s, RJs);
    rot(phi[1], dsi, Rs);
    rotJ(phi[2], C[2], t);
    for (int c = 0; c < 2; c++) {
      h->P[2][i][c] = o2[c] + RJs[c] + Rs[c] + dphi[2][i] * t[c];
    }
  }
}

static void hand_tau(const hand *h, double tau[2]) {
  for (int i = 0; i < 2; i++) {
    tau[i] = 0;
    for (int b = 0; b < 3; b++) {
      tau[i] += M[b] * ((h->a[b][0] - G[0]) * h->P[b][i][0] + (h->a[b][1] - G[1]) * h->P[b][i][1]);
      tau[i] += IZ[b] * h->al[b] * h->dphi[b][i];
    }
  }
}

static double hand_energy(const double q[2], const double u[2]) {
  hand h;
  const double z[2] = {0, 0};
  kinematics(q, u, z, 0, 0, &h);
  double E = 0;
  for (int b = 0; b < 3; b++) {
    E += 0.5 * M[b] * (h.v[b][0] * h.v[b][0] + h.v[b][1] * h.v[b][1]) +
         0.5 * IZ[b] * h.w[b] * h.w[b] - M[b] * (G[0] * h.p[b][0] + G[1] * h.p[b][1]);
  }
  return E;
}

static void inverse(const dyn_model *m) {
  dyn_error err;
  dyn_inverse_def def = dyn_inverse_def_default();
  def.include_restraints = 0;
  unsigned seed = 4242;
  double worst = 0, worst_lumped = 0, worst_reac = 0;
  const int ihip = 0;  /* build order: the hip is the first joint */
  dyn_joint_info ji;
  CHECK_STATUS(dyn_model_get_joint_info(m, ihip, &ji), DYN_OK);
  CHECK(ji.child == dyn_model_find_segment(m, "femur"));
  for (int trial = 0; trial < 200; trial++) {
    double q[2], u[2], a[2], tau[2], th[2], tl[2];
    q[0] = urand(&seed, -1.0, 1.5);
    q[1] = urand(&seed, -2.0, 0.2);
    u[0] = urand(&seed, -12, 12);
    u[1] = urand(&seed, -20, 20);
    a[0] = urand(&seed, -200, 200);
    a[1] = urand(&seed, -400, 400);
    dyn_reaction r;
    def.reactions = &r;
    def.reaction_joint = ihip;
    CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &def, 1, q, u, a, 2, tau, &err), DYN_OK);
    hand h, hl;
    kinematics(q, u, a, 0, 0, &h);
    hand_tau(&h, th);
    kinematics(q, u, a, 1, -60 / DEG, &hl);
    hand_tau(&hl, tl);
    const double scale = fabs(th[0]) + fabs(th[1]);
    for (int i = 0; i < 2; i++) {
      worst = fmax(worst, fabs(tau[i] - th[i]) / scale);
      worst_lumped = fmax(worst_lumped, fabs(tl[i] - th[i]) / scale);
    }
    /* Newton on all three bodies: the hip carries sum m (a - g); parent frame = ground */
    double F[2] = {0, 0}, Fs = 0;
    for (int b = 0; b < 3; b++) {
      for (int c = 0; c < 2; c++) F[c] += M[b] * (h.a[b][c] - G[c]);
      Fs += M[b] * (fabs(h.a[b][0]) + fabs(h.a[b][1]) + 9.80665);
    }
    for (int c = 0; c < 2; c++) {
      worst_reac = fmax(worst_reac, fabs(r.contact_force_N[c] - F[c]) / Fs);
      worst_reac = fmax(worst_reac, fabs(r.inertial_part_N[c] + r.gravity_part_N[c] -
                                         r.contact_force_N[c]) / Fs);
    }
  }
  printf("massive patella: inverse vs hand %.2e, lumped vs hand %.2e, hip reaction %.2e\n",
         worst, worst_lumped, worst_reac);
  CHECK(worst < 1e-9);         /* exact up to round-off */
  CHECK(worst_lumped > 1e-4);  /* the test distinguishes the lumped approximation */
  CHECK(worst_reac < 1e-9);
}

static void passive(const dyn_model *m, dyn_integrator integ) {
  double q0[2] = {40 / DEG, -70 / DEG}, q[2], u[2], z[2] = {0, 0};
  dyn_sim_def d = dyn_sim_def_default();
  d.muscles = 0;
  d.accuracy = 1e-8;
  d.integrator = integ;
  d.q0 = q0;
  d.enforce_ranges = 0;
  dyn_error err;
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  CHECK(s != NULL);
  if (!s) {
    fprintf(stderr, "%s\n", err.message);
    return;
  }
  const double E0 = hand_energy(q0, z);
  double worst = 0, kemax = 0;
  for (int k = 0; k < 100; k++) {
    CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
    dyn_sim_get_q(s, q, 2);
    dyn_sim_get_u(s, u, 2);
    worst = fmax(worst, fabs(hand_energy(q, u) - E0));
    kemax = fmax(kemax, hand_energy(q, u) - hand_energy(q, z));
  }
  dyn_sim_destroy(s);
  printf("massive patella passive %s: energy drift %.2e J of kinetic %.3f J\n",
         dyn_integrator_name(integ), worst, kemax);
  CHECK(kemax > 1.0);  /* the leg really swings */
  CHECK(worst < 1e-5 * kemax);
}

static void set_state(const dyn_model *m) {
  const double q1[2] = {25 / DEG, -55 / DEG}, u1[2] = {1.5, -2.0};
  dyn_sim_def d = dyn_sim_def_default();
  d.muscles = 0;
  d.enforce_ranges = 0;
  dyn_error err;
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  CHECK(s != NULL);
  if (!s) return;
  double q[2], a[2], tau[2];
  CHECK_STATUS(dyn_sim_set_q(s, q1, 2), DYN_OK);
  CHECK_STATUS(dyn_sim_set_u(s, u1, 2), DYN_OK);
  CHECK_STATUS(dyn_sim_get_q(s, q, 2), DYN_OK);
  CHECK(q[0] == q1[0] && q[1] == q1[1]);
  CHECK_STATUS(dyn_sim_get_udot(s, a, 2), DYN_OK);
  hand h;
  kinematics(q1, u1, a, 0, 0, &h);
  hand_tau(&h, tau);
  const double mgl = (M[0] + M[1] + M[2]) * 9.80665 * 0.4;
  CHECK(fabs(tau[0]) < 1e-9 * mgl && fabs(tau[1]) < 1e-9 * mgl);
  dyn_sim_destroy(s);
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load(FIX, NULL, &err);
  CHECK(m != NULL);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return check_summary();
  }
  CHECK(dyn_model_nq(m) == 2);
  dyn_segment_info pi;
  CHECK_STATUS(dyn_model_get_segment_info(m, dyn_model_find_segment(m, "patella"), &pi), DYN_OK);
  CHECK(pi.mass_kg == 0.0975 && !pi.kinematic);  /* its own body, nothing lumped */
  inverse(m);
  passive(m, DYN_INTEGRATOR_CVODE);
  passive(m, DYN_INTEGRATOR_RK_MERSON);
  set_state(m);
  dyn_model_destroy(m);
  return check_summary();
}
