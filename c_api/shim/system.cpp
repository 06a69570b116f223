// system.cpp -- build a Simbody system from a dyn_model: bodies, mobilizers (Weld, Pin fast
// path, the SIMM custom mobilizer, or the FunctionBased oracle), gravity, restraints; state
// access; segment poses; muscle path geometry and force spreading.
#include <cmath>

#include "internal.hpp"

using namespace SimTK;

namespace dyn {

namespace {

// The SIMM joint as MobilizedBody::Custom (see joint.cpp for the formulas).
class SimmMobilizer : public MobilizedBody::Custom::Implementation {
 public:
  SimmMobilizer(SimbodyMatterSubsystem &matter, const System *S, int ij)
      : Implementation(matter, (int)S->m->joints[ij].qs.size(), (int)S->m->joints[ij].qs.size(), 0),
        m_(S->m), S_(S), ij_(ij) {}
  Implementation *clone() const override { return new SimmMobilizer(*this); }

  Transform calcMobilizerTransformFromQ(const State &, int nq, const Real *q) const override {
    double qf[64];
    full(q, qf);
    return J().chain.transform(qf);
  }
  SpatialVec multiplyByHMatrix(const State &s, int nu, const Real *u) const override {
    double qf[64];
    SpatialVec cols[6];
    columns(s, qf, cols);
    SpatialVec V(Vec3(0), Vec3(0));
    for (int j = 0; j < nu; j++) V += cols[j] * u[j];
    return V;
  }
  void multiplyByHTranspose(const State &s, const SpatialVec &F, int nu, Real *f) const override {
    double qf[64];
    SpatialVec cols[6];
    columns(s, qf, cols);
    for (int j = 0; j < nu; j++) f[j] = ~cols[j][0] * F[0] + ~cols[j][1] * F[1];
  }
  SpatialVec multiplyByHDotMatrix(const State &s, int nu, const Real *u) const override {
    SpatialVec cols[6];
    hdot(s, cols);
    SpatialVec A(Vec3(0), Vec3(0));
    for (int j = 0; j < nu; j++) A += cols[j] * u[j];
    return A;
  }
  void multiplyByHDotTranspose(const State &s, const SpatialVec &F, int nu,
                               Real *f) const override {
    SpatialVec cols[6];
    hdot(s, cols);
    for (int j = 0; j < nu; j++) f[j] = ~cols[j][0] * F[0] + ~cols[j][1] * F[1];
  }
  // N = N^-1 = identity (qdot = u), NDot = 0
  void multiplyByN(const State &, bool, int nIn, const Real *in, int, Real *out) const override {
    for (int i = 0; i < nIn; i++) out[i] = in[i];
  }
  void multiplyByNInv(const State &, bool, int nIn, const Real *in, int,
                      Real *out) const override {
    for (int i = 0; i < nIn; i++) out[i] = in[i];
  }
  void multiplyByNDot(const State &, bool, int nIn, const Real *, int nOut,
                      Real *out) const override {
    for (int i = 0; i < nOut; i++) out[i] = 0;
  }

 private:
  const ModelJoint &J() const { return m_->joints[ij_]; }
  void full(const Real *q, double *qf) const {
    for (size_t i = 0; i < m_->qs.size(); i++) qf[i] = 0;
    const std::vector<int> &qs = J().qs;
    for (size_t i = 0; i < qs.size(); i++) qf[qs[i]] = q[i];
  }
  // this joint's q and u straight from the state (no Vector copies: this is the hot path)
  void gather(const Vector &x, double *xf) const {
    for (size_t i = 0; i < m_->qs.size(); i++) xf[i] = 0;
    for (int iq : J().qs) xf[iq] = x[S_->q_uindex[iq]];
  }
  void columns(const State &s, double *qf, SpatialVec *cols) const {
    gather(s.getQ(), qf);
    J().chain.jacobian(qf, J().qs.data(), (int)J().qs.size(), cols);
  }
  void hdot(const State &s, SpatialVec *cols) const {
    double qf[64], uf[64];
    gather(s.getQ(), qf);
    gather(s.getU(), uf);
    J().chain.hdot_columns(qf, uf, J().qs.data(), (int)J().qs.size(), cols);
  }
  const dyn_model *m_;
  const System *S_;
  int ij_;
};

// One SIMM DOF as a SimTK::Function of the joint's own coordinates (FunctionBased oracle).
class DofFunction : public SimTK::Function {
 public:
  DofFunction(const dyn_model *m, const Dof &d, const std::vector<int> &qs)
      : m_(m), d_(d), qs_(qs) {}
  Real calcValue(const Vector &x) const override {
    double qf[64], v, d1, d2;
    full(x, qf);
    d_.eval(qf, &v, &d1, &d2);
    return v;
  }
  Real calcDerivative(const Array_<int> &comp, const Vector &x) const override {
    double qf[64], v, d1, d2;
    full(x, qf);
    d_.eval(qf, &v, &d1, &d2);
    for (int c : comp) {
      if (!d_.is_function || qs_[c] != d_.iq) return 0;
    }
    return comp.size() == 1 ? d1 : comp.size() == 2 ? d2 : 0.0;
  }
  int getArgumentSize() const override { return (int)qs_.size(); }
  int getMaxDerivativeOrder() const override { return 2; }

 private:
  void full(const Vector &x, double *qf) const {
    for (size_t i = 0; i < m_->qs.size(); i++) qf[i] = 0;
    for (size_t i = 0; i < qs_.size(); i++) qf[qs_[i]] = x[(int)i];
  }
  const dyn_model *m_;
  Dof d_;
  std::vector<int> qs_;
};

MobilizedBody function_based(MobilizedBody &parent, const Body &body, const dyn_model *m,
                             const ModelJoint &J) {
  const JointChain &c = J.chain;
  if (c.order[0] != 0) {
    throw std::runtime_error("FunctionBased oracle needs the translation first in `order`");
  }
  Array_<const SimTK::Function *> fs(6);
  Array_<Array_<int>> idx(6);
  Array_<Vec3> axes(6);
  for (int k = 0; k < 3; k++) {
    int r = c.order[1 + k];  // rotation sequence r_a r_b r_c (body-fixed)
    fs[k] = new DofFunction(m, c.dof[2 + r], J.qs);
    axes[k] = c.axis[r - 1];
    fs[3 + k] = new DofFunction(m, c.dof[k], J.qs);
    axes[3 + k] = Vec3(k == 0, k == 1, k == 2);
  }
  for (int k = 0; k < 6; k++) {
    for (size_t i = 0; i < J.qs.size(); i++) idx[k].push_back((int)i);
  }
  return MobilizedBody::FunctionBased(parent, Transform(), body, Transform(), (int)J.qs.size(),
                                      fs, idx, axes);
}

// restraint torques as a force element
class RestraintForce : public Force::Custom::Implementation {
 public:
  explicit RestraintForce(const System *S) : S_(S) {}
  void calcForce(const State &s, Vector_<SpatialVec> &, Vector_<Vec3> &,
                 Vector &mobilityForces) const override {
    const dyn_model *m = S_->m;
    double q[64], tau[64];
    for (size_t i = 0; i < m->qs.size(); i++) q[i] = s.getQ()[S_->q_uindex[i]];
    restraint_forces(m, q, tau);
    for (size_t i = 0; i < m->qs.size(); i++) mobilityForces[S_->q_uindex[i]] += tau[i];
  }
  Real calcPotentialEnergy(const State &) const override { return 0; }

 private:
  const System *S_;
};

Mat33 rotation_inertia_about_origin(const ModelSegment &g) {
  // Simbody's Inertia is about the body origin: I_o = I_com + m (|c|^2 E - c c^T)
  Mat33 E(1);
  return g.inertia + g.mass_kg * ((~g.com * g.com) * E - g.com * ~g.com);
}

}  // namespace

System::System(const dyn_model *model) : matter(sys), forces(sys), m(model) {}

std::unique_ptr<System> build_system(const dyn_model *m, bool with_gravity) {
  auto S = std::make_unique<System>(m);
  S->mobod.assign(m->segs.size(), MobilizedBodyIndex());
  S->joint_mobod.assign(m->joints.size(), MobilizedBodyIndex());
  S->mobod[m->ground] = GroundIndex;
  for (size_t ij = 0; ij < m->joints.size(); ij++) {
    const ModelJoint &J = m->joints[ij];
    const ModelSegment &cs = m->segs[J.child];
    if (J.kind == DYN_JOINT_KINEMATIC) {
      S->mobod[J.child] = S->mobod[cs.host];
      continue;
    }
    MobilizedBody &parent = S->matter.updMobilizedBody(S->mobod[J.parent]);
    Mat33 Io = rotation_inertia_about_origin(cs);
    Body::Rigid body(MassProperties(cs.mass_kg, cs.com,
                                    cs.mass_kg > 0 ? Inertia(Io) : Inertia(0)));
    MobilizedBody mb;
    if (J.kind == DYN_JOINT_WELD) {
      mb = MobilizedBody::Weld(parent, J.chain.transform(nullptr), body, Transform());
    } else if (J.kind == DYN_JOINT_PIN && !m->use_function_based) {
      Rotation R0(UnitVec3(J.pin_axis), ZAxis);  // maps M's z onto the pin axis
      mb = MobilizedBody::Pin(parent, Transform(R0, J.pin_offset), body, Transform(R0, Vec3(0)));
    } else if (m->use_function_based) {
      mb = function_based(parent, body, m, J);
    } else {
      mb = MobilizedBody::Custom(parent, new SimmMobilizer(S->matter, S.get(), (int)ij), body);
    }
    S->mobod[J.child] = mb.getMobilizedBodyIndex();
    S->joint_mobod[ij] = mb.getMobilizedBodyIndex();
  }
  if (with_gravity) {
    S->gravity = new Force::Gravity(S->forces, S->matter, m->gravity);
  }
  bool any_restraint = false;
  for (const ModelQ &q : m->qs) {
    any_restraint = any_restraint || q.restraint || q.min_restraint || q.max_restraint;
  }
  if (any_restraint) Force::Custom(S->forces, new RestraintForce(S.get()));
  return S;
}

void finish_system(System &S) {
  S.state = S.sys.realizeTopology();
  const dyn_model *m = S.m;
  S.q_uindex.assign(m->qs.size(), -1);
  for (size_t ij = 0; ij < m->joints.size(); ij++) {
    const ModelJoint &J = m->joints[ij];
    if (!S.joint_mobod[ij].isValid() || J.qs.empty()) continue;
    const MobilizedBody &mb = S.matter.getMobilizedBody(S.joint_mobod[ij]);
    int u0 = mb.getFirstUIndex(S.state);
    for (size_t i = 0; i < J.qs.size(); i++) S.q_uindex[J.qs[i]] = u0 + (int)i;
  }
  std::vector<double> q0(m->qs.size());
  for (size_t i = 0; i < q0.size(); i++) q0[i] = m->qs[i].default_value;
  set_state_q(S, q0.data());
}

void set_state_q(System &S, const double *q) {
  Vector &Q = S.state.updQ();
  for (size_t i = 0; i < S.q_uindex.size(); i++) Q[S.q_uindex[i]] = q[i];
}
void set_state_u(System &S, const double *u) {
  Vector &U = S.state.updU();
  for (size_t i = 0; i < S.q_uindex.size(); i++) U[S.q_uindex[i]] = u[i];
}
void get_state_q(const System &S, double *q) {
  for (size_t i = 0; i < S.q_uindex.size(); i++) q[i] = S.state.getQ()[S.q_uindex[i]];
}
void get_state_u(const System &S, double *u) {
  for (size_t i = 0; i < S.q_uindex.size(); i++) u[i] = S.state.getU()[S.q_uindex[i]];
}

Transform segment_pose(const System &S, int seg, const double *q) {
  const ModelSegment &g = S.m->segs[seg];
  const MobilizedBody &mb = S.matter.getMobilizedBody(S.mobod[g.host]);
  Transform X = mb.getBodyTransform(S.cur());
  if (g.kinematic) X = X * S.m->joints[g.parent_joint].chain.transform(q);
  return X;
}

namespace {

bool point_active(const PathPoint &P, const double *q) {
  for (const PathRange &r : P.ranges) {
    if (q[r.iq] < r.lo_si || q[r.iq] > r.hi_si) return false;
  }
  return true;
}

// point in its own segment frame and its derivative wrt coordinate iq (segment frame)
Vec3 point_local(const dyn_model *m, const PathPoint &P, const double *q, int iq, Vec3 *d) {
  Vec3 p = P.p;
  if (d) *d = Vec3(0);
  for (int c = 0; c < 3; c++) {
    if (!P.moving[c]) continue;
    double s = m->qs[P.moving_iq[c]].user_per_si, d1 = 0;
    p[c] = dyn_function_eval(P.moving[c], q[P.moving_iq[c]] * s, &d1, nullptr);
    if (d && P.moving_iq[c] == iq) (*d)[c] = d1 * s;
  }
  return p;
}

}  // namespace

void eval_path(const System &S, const ModelMuscle &mm, const double *q, PathEval &pe) {
  const dyn_model *m = S.m;
  pe.pts_G.clear();
  pe.host.clear();
  pe.pts_host.clear();
  pe.index.clear();
  pe.length = 0;
  for (size_t i = 0; i < mm.points.size(); i++) {
    const PathPoint &P = mm.points[i];
    if (!point_active(P, q)) continue;
    Vec3 p = point_local(m, P, q, -1, nullptr);
    const ModelSegment &g = m->segs[P.segment];
    if (g.kinematic) p = m->joints[g.parent_joint].chain.transform(q) * p;
    const MobilizedBody &mb = S.matter.getMobilizedBody(S.mobod[P.host]);
    Vec3 pG = mb.getBodyTransform(S.cur()) * p;
    if (!pe.pts_G.empty()) pe.length += (pG - pe.pts_G.back()).norm();
    pe.pts_G.push_back(pG);
    pe.host.push_back(P.host);
    pe.pts_host.push_back(p);
    pe.index.push_back((int)i);
  }
  const int nq = (int)m->qs.size();
  pe.dlocal.assign(pe.pts_G.size() * nq, Vec3(0));
  for (size_t k = 0; k < pe.pts_G.size(); k++) {
    const PathPoint &P = mm.points[pe.index[k]];
    const ModelSegment &g = m->segs[P.segment];
    bool moving = P.moving[0] || P.moving[1] || P.moving[2];
    if (!moving && !g.kinematic) continue;
    const Rotation &R = S.matter.getMobilizedBody(S.mobod[P.host]).getBodyRotation(S.cur());
    for (int j = 0; j < nq; j++) {
      Vec3 dp;
      Vec3 p = point_local(m, P, q, j, &dp);
      if (g.kinematic) {
        const JointChain &c = m->joints[g.parent_joint].chain;
        if (!c.depends_on(j) && dp == Vec3(0)) continue;
        dp = c.transform(q).R() * dp + c.point_derivative(q, j, p);
      }
      pe.dlocal[k * nq + j] = R * dp;
    }
  }
}

void coordinate_twists(const System &S, const double *q, Twists &tw) {
  const dyn_model *m = S.m;
  const int nq = (int)m->qs.size();
  tw.w.assign(nq, Vec3(0));
  tw.v.assign(nq, Vec3(0));
  tw.use_jacobian = m->use_function_based;
  if (tw.use_jacobian) return;
  for (int j = 0; j < nq; j++) {
    const ModelJoint &J = m->joints[m->qs[j].joint];
    const Transform X_GP = S.matter.getMobilizedBody(S.mobod[J.parent]).getBodyTransform(S.cur());
    const Vec3 pM = S.matter.getMobilizedBody(S.mobod[J.child]).getBodyOriginLocation(S.cur());
    Vec3 w, vM;
    if (J.kind == DYN_JOINT_PIN) {
      w = X_GP.R() * J.pin_axis;  // H column of a pin: rotation about its axis at M
      vM = Vec3(0);
    } else {
      SpatialVec col;
      J.chain.jacobian(q, &j, 1, &col);  // in F = parent frame, at M origin
      w = X_GP.R() * col[0];
      vM = X_GP.R() * col[1];
    }
    tw.w[j] = w;
    tw.v[j] = vM - w % pM;
  }
}


void path_moment_arms(const System &S, const ModelMuscle &mm, const double *q, const PathEval &pe,
                      double *r, const Twists *twp) {
  const dyn_model *m = S.m;
  const int nq = (int)m->qs.size();
  const int np = (int)pe.pts_G.size();
  Twists local;
  if (!twp) {
    coordinate_twists(S, q, local);
    twp = &local;
  }
  const Twists &tw = *twp;
  for (int j = 0; j < nq; j++) r[j] = 0;
  // dL/dq_j = sum_k g_k . dP_k/dq_j with g_k = dL/dP_k = e_{k-1} - e_k (unit vectors along
  // the path); dP/dq = motion of the host body (twist) + motion within it (moving points)
  for (int k = 0; k < np; k++) {
    Vec3 g(0);
    if (k > 0) g += (pe.pts_G[k] - pe.pts_G[k - 1]).normalize();
    if (k + 1 < np) g -= (pe.pts_G[k + 1] - pe.pts_G[k]).normalize();
    RowVector_<Vec3> JS;
    if (tw.use_jacobian && S.mobod[pe.host[k]] != GroundIndex) {
      S.matter.calcStationJacobian(S.cur(), S.mobod[pe.host[k]], pe.pts_host[k], JS);
    }
    for (int j = 0; j < nq; j++) {
      Vec3 dP = pe.dlocal[(size_t)k * nq + j];
      if (tw.use_jacobian) {
        if (JS.size() > 0) dP += JS[S.q_uindex[j]];
      } else if (m->distal[m->qs[j].joint][pe.host[k]]) {
        dP += tw.w[j] % pe.pts_G[k] + tw.v[j];
      }
      r[j] -= ~g * dP;
    }
  }
}

void apply_path_force(const System &S, const ModelMuscle &mm, const double *q, const PathEval &pe,
                      const double *r, double F, Vector_<SpatialVec> &bodyForces,
                      Vector &mobilityForces) {
  const dyn_model *m = S.m;
  const int nq = (int)m->qs.size();
  const int np = (int)pe.pts_G.size();
  // point forces: each point is pulled toward its neighbours along the path
  for (int k = 0; k + 1 < np; k++) {
    if (pe.host[k] == pe.host[k + 1]) continue;  // same body: no net force (spec §4.3)
    Vec3 e = (pe.pts_G[k + 1] - pe.pts_G[k]).normalize();
    if (S.mobod[pe.host[k]] != GroundIndex) {
      S.matter.getMobilizedBody(S.mobod[pe.host[k]])
          .applyForceToBodyPoint(S.cur(), pe.pts_host[k], F * e, bodyForces);
    }
    if (S.mobod[pe.host[k + 1]] != GroundIndex) {
      S.matter.getMobilizedBody(S.mobod[pe.host[k + 1]])
          .applyForceToBodyPoint(S.cur(), pe.pts_host[k + 1], -F * e, bodyForces);
    }
  }
  // virtual-work correction for points that move relative to their body (moving points,
  // kinematic segments such as the patella): Q_j = F r_j exactly (simbody-notes.md)
  for (int j = 0; j < nq; j++) {
    double corr = 0;
    for (int k = 0; k < np; k++) {
      Vec3 g(0);
      if (k > 0) g += (pe.pts_G[k] - pe.pts_G[k - 1]).normalize();
      if (k + 1 < np) g -= (pe.pts_G[k + 1] - pe.pts_G[k]).normalize();
      corr -= F * (~g * pe.dlocal[(size_t)k * nq + j]);
    }
    mobilityForces[S.q_uindex[j]] += corr;
  }
  (void)r;
}

void restraint_forces(const dyn_model *m, const double *q, double *tau) {
  for (size_t i = 0; i < m->qs.size(); i++) {
    const ModelQ &c = m->qs[i];
    const double s = c.user_per_si;
    const double qu = q[i] * s;
    double t = 0;
    // spec §3.4: restraint over the whole range; min/max restraints outside it (user units)
    if (c.restraint) t += dyn_function_eval(c.restraint, qu, nullptr, nullptr);
    if (c.min_restraint && q[i] < c.range[0]) {
      t += dyn_function_eval(c.min_restraint, c.range[0] * s - qu, nullptr, nullptr);
    }
    if (c.max_restraint && q[i] > c.range[1]) {
      t -= dyn_function_eval(c.max_restraint, qu - c.range[1] * s, nullptr, nullptr);
    }
    tau[i] = t;
  }
}

}  // namespace dyn
