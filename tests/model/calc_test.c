/* calc_test.c -- src/model/calc.c without Simbody, each against an independent route:
 *  1. restraint potential: zero at the defaults, and with the kick's hip and knee past their
 *     stops equal to -int tau ds by Simpson's rule on the smooth pieces;
 *  2. gravity potential: -dV/dq_j equals the generalized gravity force
 *     sum_b m_b g . (tw_w,j x c_b + tw_v,j) from the coordinate twists;
 *  3. the patella (a kinematic segment): its centre's velocity relative to the tibia equals
 *     R_GH d(ch)/dt by central differences of its host-frame coordinates along q + u t;
 *  4. a segment load as a spatial force on its host: the same power under a rigid motion;
 *  5. mass centre of hand-set segment centres; wrap tangent points of a hand-made path; the
 *     q checks; a segment's inertia about its origin and a joint's coordinate slot by hand. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "model/handle.h"
#include "model_fixture.h"

static double restraint_pe(const dyn_mmodel *m, const double *q) {
  double v = NAN;
  CHECK_STATUS(dyn_mmodel_restraint_potential(m, q, &v), DYN_OK);
  return v;
}

/* -int_{d}^{q_i} tau_i ds for coordinate i alone (the others at their defaults: each
 * restraint depends on its own coordinate), by composite Simpson split at the range ends where
 * the stop functions switch on, so each piece is smooth */
static double simpson_potential(const dyn_mmodel *m, int i, double qi) {
  double qs[2] = {m->q[0].default_value, m->q[1].default_value}, tau[2];
  double cut[4] = {m->q[i].default_value, 0, 0, qi};
  int nc = 1;
  for (int k = 0; k < 2; k++) {
    const double r = m->q[i].range[k];
    if ((r - cut[0]) * (r - qi) < 0) cut[nc++] = r;
  }
  if (nc == 3 && fabs(cut[2] - cut[0]) < fabs(cut[1] - cut[0])) {
    const double t = cut[1];
    cut[1] = cut[2];
    cut[2] = t;
  }
  cut[nc] = qi;
  double v = 0;
  for (int p = 0; p < nc; p++) {
    const int n = 2000;
    const double a = cut[p], h = (cut[p + 1] - a) / n;
    for (int k = 0; k <= n; k++) {
      qs[i] = a + k * h;
      dyn_mmodel_restraints(m, qs, tau);
      v -= tau[i] * h / 3 * (k == 0 || k == n ? 1 : k % 2 ? 4 : 2);
    }
  }
  return v;
}

static void restraint(fixture *x) {
  const dyn_mmodel *m = &x->m;
  const double qd[2] = {m->q[0].default_value, m->q[1].default_value};
  CHECK(restraint_pe(m, qd) == 0); /* an empty integral */
  /* past the stops: below the hip's range, above the knee's */
  const double q[2] = {m->q[0].range[0] - 0.15, m->q[1].range[1] + 0.1};
  double tau[2];
  dyn_mmodel_restraints(m, q, tau);
  CHECK(tau[0] != 0 && tau[1] != 0);
  const double ref = simpson_potential(m, 0, q[0]) + simpson_potential(m, 1, q[1]);
  /* the library's 64 Gauss panels straddle the kink where a stop switches on, so its rule is
   * only second order there: measured 6.4e-6 relative on the kick's stops; 1e-4 relative. The
   * Simpson reference on smooth pieces is good to ~1e-12. */
  CHECK_NEAR(restraint_pe(m, q), ref, 0, 1e-4);
  CHECK(ref > 0); /* the stops push back: work is stored */
}

static void gravity(fixture *x) {
  const dyn_mmodel *m = &x->m;
  const double q[2] = {0.4, 1.1};
  double qq[2];
  dyn_mkin_eval(&x->K, m, q, NULL);
  for (int j = 0; j < m->nq; j++) {
    double Q = 0;
    for (int s = 0; s < m->nseg; s++) {
      const dyn_mseg *b = &m->seg[s];
      if (b->kinematic || b->mass_kg == 0 || !m->distal[(size_t)m->q[j].joint * m->nseg + s]) {
        continue;
      }
      double c[3];
      dyn_xform_point(&x->K.X_G[s], b->com, c);
      const double *w = x->K.tw_w + 3 * j, *v = x->K.tw_v + 3 * j;
      const double dc[3] = {w[1] * c[2] - w[2] * c[1] + v[0], w[2] * c[0] - w[0] * c[2] + v[1],
                            w[0] * c[1] - w[1] * c[0] + v[2]};
      for (int i = 0; i < 3; i++) Q += b->mass_kg * m->gravity[i] * dc[i];
    }
    const double h = 1e-6;
    memcpy(qq, q, sizeof qq);
    qq[j] = q[j] + h;
    dyn_mkin_eval(&x->K, m, qq, NULL);
    const double vp = dyn_mmodel_gravity_potential(m, &x->K);
    qq[j] = q[j] - h;
    dyn_mkin_eval(&x->K, m, qq, NULL);
    const double vm = dyn_mmodel_gravity_potential(m, &x->K);
    dyn_mkin_eval(&x->K, m, q, NULL);
    /* truncation ~h^2 V''' ~ 1e-11 J, round-off ~1e-16 * 100 J / h = 1e-8 N m */
    CHECK_NEAR(-(vp - vm) / (2 * h), Q, 1e-7, 0);
  }
}

static void kinematic_velocity(fixture *x) {
  const dyn_mmodel *m = &x->m;
  int pat = -1;
  for (int s = 0; s < m->nseg; s++) {
    if (m->seg[s].kinematic) pat = s;
  }
  CHECK(pat >= 0);
  if (pat < 0) return;
  const double q[2] = {0.3, 0.9}, u[2] = {1.5, -2.0};
  double c[3], ch[3], v[3] = {0, 0, 0};
  dyn_mkin_eval(&x->K, m, q, NULL);
  dyn_xform_point(&x->K.X_G[pat], m->seg[pat].com, c);
  dyn_mkin_host_point(&x->K, pat, c, ch);
  dyn_mkin_add_local_velocity(&x->K, pat, ch, u, v);
  double R[9];
  memcpy(R, x->K.X_GH[pat].R, sizeof R);
  const double h = 1e-6;
  double chp[3], chm[3];
  for (int sgn = -1; sgn <= 1; sgn += 2) {
    const double qt[2] = {q[0] + sgn * h * u[0], q[1] + sgn * h * u[1]};
    dyn_mkin_eval(&x->K, m, qt, NULL);
    dyn_xform_point(&x->K.X_G[pat], m->seg[pat].com, c);
    dyn_mkin_host_point(&x->K, pat, c, sgn < 0 ? chm : chp);
  }
  double d[3], vfd[3];
  for (int i = 0; i < 3; i++) d[i] = (chp[i] - chm[i]) / (2 * h);
  dyn_rot_apply(R, d, vfd);
  /* truncation ~h^2 |ch'''| u^3 ~ 1e-11 m/s, round-off ~1e-16 * 0.5 m / h ~ 1e-10 m/s */
  for (int i = 0; i < 3; i++) CHECK_NEAR(v[i], vfd[i], 1e-8, 0);
}

static void mass_center(void) {
  dyn_mseg seg[3];
  memset(seg, 0, sizeof seg);
  seg[0].mass_kg = 0; /* ground */
  seg[1].mass_kg = 1;
  seg[2].mass_kg = 3;
  dyn_mmodel mm;
  memset(&mm, 0, sizeof mm);
  mm.nseg = 3;
  mm.seg = seg;
  const double pos[9] = {9, 9, 9, 1, 0, 0, 0, 4, 0}, vel[9] = {9, 9, 9, 0, 0, 2, 0, 0, -2};
  double P[3], V[3];
  dyn_mmodel_mass_center(&mm, pos, vel, P, V);
  /* (1 (1,0,0) + 3 (0,4,0)) / 4, (1 (0,0,2) + 3 (0,0,-2)) / 4; exact in binary */
  CHECK(P[0] == 0.25 && P[1] == 3.0 && P[2] == 0);
  CHECK(V[0] == 0 && V[1] == 0 && V[2] == -1.0);
  V[0] = 7;
  dyn_mmodel_mass_center(&mm, pos, NULL, P, V);
  CHECK(V[0] == 7); /* no velocities: V untouched */
}

/* parallel axes by hand: a 2 kg body with I_com = diag(1, 2, 3) and its centre at (1, 2, 0):
 * I_o = I_com + 2 (5 E - c c^T) = [[9, -4, 0], [-4, 4, 0], [0, 0, 13]] (exact in binary) */
static void origin_inertia(void) {
  dyn_mseg g;
  memset(&g, 0, sizeof g);
  g.mass_kg = 2;
  g.com[0] = 1;
  g.com[1] = 2;
  g.inertia[0] = 1;
  g.inertia[4] = 2;
  g.inertia[8] = 3;
  double Io[9];
  dyn_mseg_origin_inertia(&g, Io);
  const double want[9] = {9, -4, 0, -4, 4, 0, 0, 0, 13};
  for (int k = 0; k < 9; k++) CHECK(Io[k] == want[k]);
  dyn_mjoint J;
  memset(&J, 0, sizeof J);
  J.nq = 2;
  J.q[0] = 4;
  J.q[1] = 1;
  CHECK(dyn_mjoint_slot(&J, 1) == 1 && dyn_mjoint_slot(&J, 4) == 0 && dyn_mjoint_slot(&J, 2) == -1);
}

static void wrap_tangents(void) {
  double pts[12] = {0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3};
  int wrapuse[4] = {-1, 1, 1, -1};
  dyn_path pe;
  memset(&pe, 0, sizeof pe);
  pe.n = 4;
  pe.pts_G = pts;
  pe.wrapuse = wrapuse;
  int wrapping[2] = {7, 7};
  double t[12];
  dyn_path_wrap_tangents(&pe, 2, wrapping, t);
  CHECK(wrapping[0] == 0 && wrapping[1] == 1);
  CHECK(isnan(t[0]) && isnan(t[5]));
  CHECK(t[6] == 1 && t[8] == 1 && t[9] == 2 && t[11] == 2);
  dyn_path_wrap_tangents(&pe, 1, wrapping, NULL); /* use 1 is past nwrap: ignored */
  CHECK(wrapping[0] == 0);
}

/* a load's spatial force about the host origin does the work of the force at its point plus
 * the free torque under any rigid motion (w, v_o) of the host: M.w + F.v_o =
 * F.(v_o + w x (P - o)) + (R T).w; the patella's load lands on its host, the tibia */
static void segment_load(fixture *x) {
  const dyn_mmodel *m = &x->m;
  const double q[2] = {0.3, 1.0};
  dyn_mkin_eval(&x->K, m, q, NULL);
  for (int s = 0; s < m->nseg; s++) {
    dyn_segment_load L = {s, {0.01, -0.2, 0.03}, {10, -40, 5}, {1, 2, -3}};
    double M[3], F[3], P[3], RT[3];
    const int host = dyn_segment_load_spatial(m, &x->K, &L, M, F);
    CHECK(host == m->seg[s].host);
    dyn_xform_point(&x->K.X_G[s], L.point_m, P);
    dyn_rot_apply(x->K.X_G[s].R, L.torque_Nm, RT);
    const double *o = x->K.X_GH[s].p, w[3] = {0.3, -1.1, 2.0}, v[3] = {-0.5, 0.2, 0.9};
    const double r[3] = {P[0] - o[0], P[1] - o[1], P[2] - o[2]};
    const double vp[3] = {v[0] + w[1] * r[2] - w[2] * r[1], v[1] + w[2] * r[0] - w[0] * r[2],
                          v[2] + w[0] * r[1] - w[1] * r[0]};
    double lhs = 0, rhs = 0, fn = 0;
    for (int i = 0; i < 3; i++) {
      lhs += M[i] * w[i] + F[i] * v[i];
      rhs += F[i] * vp[i] + RT[i] * w[i];
      fn += F[i] * F[i];
    }
    CHECK_NEAR(sqrt(fn), sqrt(10 * 10 + 40 * 40 + 5 * 5), 1e-12, 0); /* a rotation: |F| kept */
    CHECK_NEAR(lhs, rhs, 1e-12, 0); /* ~100 W from a few products: round-off */
  }
  dyn_segment_load bad = {m->nseg, {0}, {0}, {0}};
  double M[3], F[3];
  CHECK(dyn_segment_load_spatial(m, &x->K, &bad, M, F) == -1);
  CHECK(dyn_mmodel_has_restraints(m) == 1); /* the kick's stops */
}

static void check_q(fixture *x) {
  struct dyn_model md = fixture_handle(x);
  dyn_error err;
  double q[2] = {0.1, 0.2};
  CHECK_STATUS(dyn_model_check_q(&md, q, 2, &err), DYN_OK);
  CHECK_STATUS(dyn_model_check_q(&md, q, 3, &err), DYN_ERR_BAD_ARG);
  CHECK_STR_CONTAINS(err.message, "nq is 3, the model has 2 coordinates");
  q[1] = NAN;
  CHECK_STATUS(dyn_model_check_q(&md, q, 2, &err), DYN_ERR_BAD_ARG);
  CHECK_STR_CONTAINS(err.message, "q[1]");
  CHECK_STATUS(dyn_model_check_q(NULL, q, 2, NULL), DYN_ERR_BAD_ARG); /* err Nullable */
}

int main(void) {
  fixture x;
  if (load(&x, "models/kick/kick.jnt", "data/kick_nominal.msl")) {
    restraint(&x);
    gravity(&x);
    kinematic_velocity(&x);
    segment_load(&x);
    check_q(&x);
    unload(&x);
  }
  mass_center();
  wrap_tangents();
  origin_inertia();
  return check_summary();
}
