// mobilizer_test.cpp -- the SIMM custom mobilizer (c_api/shim/system.cpp over src/model/chain.c) against independent
// references:
//  1. body-fixed rotation order: a 3-axis joint `order t r3 r1 r2` with skewed axes equals the
//     hand-composed T(t) R(a3, q3) R(a1, q1) R(a2, q2) (Rodrigues), and a joint with the
//     translation between rotations (`order r1 t r2 r3`) and a slope -1 identity DOF;
//  2. H and HDot: body velocities and accelerations equal central finite differences of the
//     transforms along q(t) = q + u t + udot t^2 / 2;
//  3. the kick knee: Custom and MobilizedBody::FunctionBased (Simbody's own function-based
//     mobilizer, the oracle of the issue) give the same transforms, velocities and
//     inverse-dynamics residuals.
#include <cmath>
#include <cstdio>

#include "internal.hpp"
#include "function_based_oracle.hpp"

extern "C" {
#include "check.h"
}

using namespace SimTK;

static const double kDeg = 180.0 / Pi;

static Rotation rodrigues(const Vec3 &axis, double angle) {
  return Rotation(angle, UnitVec3(axis));  // Simbody's angle-axis: an independent formula
}

static double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

static Transform pose(dyn::System &S, int seg, const double *q) {
  dyn::set_state_q(S, q);
  S.sys.realize(S.state, Stage::Position);
  // Simbody's body pose (the mobilizers under test); a kinematic segment adds its joint (C)
  Transform X = S.matter.getMobilizedBody(S.mobod[seg]).getBodyTransform(S.state);
  if (S.welded[seg]) X = dyn::to_transform(S.X_weld[seg]);  // part of Ground (docs/model.md#ground-welds)
  if (S.mm->seg[seg].kinematic) X = X * dyn::to_transform(S.kin(S.state, q).X_HS[seg]);
  return X;
}

// the C route (src/model/kin.c composing the joint chains) against Simbody's body poses
static void check_c_poses(dyn::System &S, const dyn_model *m, const double *q) {
  dyn_mkin K;
  CHECK(dyn_mkin_init(&K, &m->mm) == DYN_OK);
  dyn_mkin_eval(&K, &m->mm, q, nullptr);
  for (int s = 0; s < m->mm.nseg; s++) {
    Transform Xc = dyn::to_transform(K.X_G[s]), Xs = pose(S, s, q);
    // 1e-13: a few products of rotation matrices by two routes (round-off ~1e-16)
    CHECK_NEAR((Xc.p() - Xs.p()).norm(), 0, 1e-13, 0);
    CHECK_NEAR((Xc.R().asMat33() - Xs.R().asMat33()).norm(), 0, 1e-13, 0);
  }
  dyn_mkin_free(&K);
}

static void three_axis() {
  dyn_error err;
  dyn_model *m = dyn_model_load("tests/unit/fixtures/three_axis.jnt", nullptr, &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    CHECK(m != nullptr);
    return;
  }
  CHECK(dyn_model_nq(m) == 4);
  int ia = dyn_model_find_q(m, "a"), ib = dyn_model_find_q(m, "b"), ic = dyn_model_find_q(m, "c"),
      id = dyn_model_find_q(m, "d");
  int link = dyn_model_find_segment(m, "link"), tip = dyn_model_find_segment(m, "tip");
  auto S = dyn::build_system(m, true);
  dyn::finish_system(*S);
  const dyn_function *f10 = &m->jnt.functions[dyn_jnt_find_function(&m->jnt, 10)];
  const dyn_function *f11 = &m->jnt.functions[dyn_jnt_find_function(&m->jnt, 11)];
  const dyn_function *f12 = &m->jnt.functions[dyn_jnt_find_function(&m->jnt, 12)];
  unsigned seed = 7;
  for (int trial = 0; trial < 20; trial++) {
    double q[4];
    for (double &v : q) v = urand(&seed, -1.2, 1.2);
    // hand composition of j1: T(tx, ty, tz) R(axis3, a) R(axis1, b) R(axis2, c)
    Vec3 t1(dyn_function_eval(f10, q[ia] * kDeg, nullptr, nullptr),
            dyn_function_eval(f11, q[ib] * kDeg, nullptr, nullptr), 0.05);
    Rotation R1 = rodrigues(Vec3(0.1, 0, 1), q[ia]) * rodrigues(Vec3(1, 0.2, 0), q[ib]) *
                  rodrigues(Vec3(0, 1, 0.3), q[ic]);
    Transform X1(R1, t1);
    // j2: `order r1 t r2 r3`: R(z, -d) (slope -1 identity), then t in the rotated axes, then r2
    Transform X2 = Transform(rodrigues(Vec3(0, 0, 1), -q[id]), Vec3(0)) *
                   Transform(Rotation(), Vec3(0.02, dyn_function_eval(f12, q[id] * kDeg, nullptr, nullptr), 0)) *
                   Transform(rodrigues(Vec3(1, 0, 0), 10.0 / kDeg), Vec3(0));
    Transform Xl = pose(*S, link, q), Xt = pose(*S, tip, q);
    Transform Xt_ref = X1 * X2;
    // 1e-12: both are a few products of rotation matrices (round-off ~1e-15)
    CHECK_NEAR((Xl.R().asMat33() - X1.R().asMat33()).norm(), 0, 1e-12, 0);
    CHECK_NEAR((Xl.p() - X1.p()).norm(), 0, 1e-12, 0);
    CHECK_NEAR((Xt.R().asMat33() - Xt_ref.R().asMat33()).norm(), 0, 1e-12, 0);
    CHECK_NEAR((Xt.p() - Xt_ref.p()).norm(), 0, 1e-12, 0);
    check_c_poses(*S, m, q);

    // velocities and accelerations against finite differences of the transforms
    double u[4], ud[4];
    for (double &v : u) v = urand(&seed, -3, 3);
    for (double &v : ud) v = urand(&seed, -20, 20);
    const double h = 1e-4;
    auto qt = [&](double t, double *out) {
      for (int i = 0; i < 4; i++) out[i] = q[i] + u[i] * t + 0.5 * ud[i] * t * t;
    };
    double qp[4], qm[4];
    qt(h, qp);
    qt(-h, qm);
    for (int seg : {link, tip}) {
      Transform Xp = pose(*S, seg, qp), Xm = pose(*S, seg, qm), X0 = pose(*S, seg, q);
      Vec3 v_fd = (Xp.p() - Xm.p()) / (2 * h);
      Vec3 a_fd = (Xp.p() - 2 * X0.p() + Xm.p()) / (h * h);
      Mat33 Rdot = (Xp.R().asMat33() - Xm.R().asMat33()) / (2 * h);
      Mat33 W = Rdot * ~X0.R().asMat33();  // skew(omega)
      Vec3 w_fd(W(2, 1), W(0, 2), W(1, 0));
      dyn::set_state_q(*S, q);
      dyn::set_state_u(*S, u);
      S->sys.realize(S->state, Stage::Velocity);
      const MobilizedBody &mb = S->matter.getMobilizedBody(S->mobod[seg]);
      SpatialVec V = mb.getBodyVelocity(S->state);
      Vector udv(S->state.getNU());
      for (int i = 0; i < 4; i++) udv[S->q_uindex[i]] = ud[i];
      Vector_<SpatialVec> A;
      S->matter.calcBodyAccelerationFromUDot(S->state, udv, A);
      // central differences: truncation ~h^2 |x'''| ~ 1e-7 here, round-off ~1e-16/h^2 = 1e-8
      CHECK_NEAR((V[0] - w_fd).norm(), 0, 1e-6, 0);
      CHECK_NEAR((V[1] - v_fd).norm(), 0, 1e-6, 0);
      CHECK_NEAR((A[mb.getMobilizedBodyIndex()][1] - a_fd).norm(), 0, 1e-5, 0);
    }
  }
  dyn_model_destroy(m);
}

static void kick_oracle() {
  dyn_error err;
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", nullptr, &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    CHECK(m != nullptr);
    return;
  }
  // the knee must be the custom mobilizer with one coordinate, the hip a pin
  bool custom_knee = false;
  for (int ij = 0; ij < m->mm.njoint; ij++) {
    const dyn_mjoint &J = m->mm.joint[ij];
    if (J.kind == DYN_JOINT_CUSTOM) custom_knee = custom_knee || J.nq == 1;
  }
  CHECK(custom_knee);
  auto A = dyn::build_system(m, true);
  dyn::finish_system(*A);
  auto B = dyn::build_system(m, true, true, oracle::function_based);
  dyn::finish_system(*B);
  const int nq = dyn_model_nq(m), ns = dyn_model_nsegment(m);
  unsigned seed = 99;
  for (int trial = 0; trial < 50; trial++) {
    double q[8], u[8], ud[8];
    for (int i = 0; i < nq; i++) {
      q[i] = urand(&seed, 0.0, 1.9);
      u[i] = urand(&seed, -10, 10);
      ud[i] = urand(&seed, -100, 100);
    }
    for (int s = 0; s < ns; s++) {
      Transform XA = pose(*A, s, q), XB = pose(*B, s, q);
      // 1e-13: the same spline values through two mobilizer implementations
      CHECK_NEAR((XA.p() - XB.p()).norm(), 0, 1e-13, 0);
      CHECK_NEAR((XA.R().asMat33() - XB.R().asMat33()).norm(), 0, 1e-13, 0);
    }
    check_c_poses(*A, m, q);
    Vector res[2];
    dyn::System *sys[2] = {A.get(), B.get()};
    for (int k = 0; k < 2; k++) {
      dyn::System &S = *sys[k];
      dyn::set_state_q(S, q);
      dyn::set_state_u(S, u);
      S.sys.realize(S.state, Stage::Velocity);
      Vector mob(S.state.getNU(), 0.0), udv(S.state.getNU(), 0.0), r;
      for (int i = 0; i < nq; i++) udv[S.q_uindex[i]] = ud[i];
      S.matter.calcResidualForceIgnoringConstraints(S.state, mob, S.gravity->getBodyForces(S.state),
                                                    udv, r);
      res[k] = Vector(nq);
      for (int i = 0; i < nq; i++) res[k][i] = r[S.q_uindex[i]];
    }
    for (int i = 0; i < nq; i++) {
      // 1e-10 relative: torques ~10-100 N m computed by two exact routes (round-off ~1e-13)
      CHECK_NEAR(res[0][i], res[1][i], 1e-10, 1e-10);
    }
  }
  dyn_model_destroy(m);
}

int main() {
  three_axis();
  kick_oracle();
  return check_summary();
}
