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

std::unique_ptr<System> build_system(const dyn_model *m, bool with_gravity, bool with_restraints) {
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
    S->gravity = std::make_unique<Force::Gravity>(S->forces, S->matter, m->gravity);
  }
  bool any_restraint = false;
  for (const ModelQ &q : m->qs) {
    any_restraint = any_restraint || q.restraint || q.min_restraint || q.max_restraint;
  }
  if (any_restraint && with_restraints) Force::Custom(S->forces, new RestraintForce(S.get()));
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
  return S.kin(q).X_G[seg];
}

namespace {

bool point_active(const PathPoint &P, const double *q) {
  for (const PathRange &r : P.ranges) {
    if (q[r.iq] < r.lo_si || q[r.iq] > r.hi_si) return false;
  }
  return true;
}

}  // namespace

const KinCache &System::kin(const double *q) const {
  const int nq = (int)m->qs.size(), ns = (int)m->segs.size();
  const State &st = cur();
  // positions are a pure function of q for a given System, whichever State holds them
  bool same = kc.valid && (int)kc.q.size() == nq;
  for (int i = 0; same && i < nq; i++) same = kc.q[i] == q[i];
  if (same) return kc;
  kc.q.assign(q, q + nq);
  kc.X_G.resize(ns);
  kc.X_GH.resize(ns);
  kc.X_HS.assign(ns, Transform());
  kc.kw.assign((size_t)ns * nq, Vec3(0));
  kc.kv.assign((size_t)ns * nq, Vec3(0));
  for (int s = 0; s < ns; s++) {
    const ModelSegment &g = m->segs[s];
    if (g.host != s) continue;
    kc.X_GH[s] = matter.getMobilizedBody(mobod[s]).getBodyTransform(st);
    kc.X_G[s] = kc.X_GH[s];
  }
  for (int s = 0; s < ns; s++) {
    const ModelSegment &g = m->segs[s];
    if (!g.kinematic) continue;
    const JointChain &c = m->joints[g.parent_joint].chain;
    kc.X_GH[s] = kc.X_GH[g.host];
    kc.X_HS[s] = c.transform(q);
    kc.X_G[s] = kc.X_GH[s] * kc.X_HS[s];
    for (int j = 0; j < nq; j++) {
      if (!c.depends_on(j)) continue;
      SpatialVec col;
      c.jacobian(q, &j, 1, &col);  // in the host frame at the segment origin
      kc.kw[(size_t)s * nq + j] = col[0];
      kc.kv[(size_t)s * nq + j] = col[1] - col[0] % kc.X_HS[s].p();
    }
  }
  kc.tw_w.assign(nq, Vec3(0));
  kc.tw_v.assign(nq, Vec3(0));
  if (!m->use_function_based) {
    for (int j = 0; j < nq; j++) {
      const ModelJoint &J = m->joints[m->qs[j].joint];
      const Transform &X_GP = kc.X_G[J.parent];
      const Vec3 pM = kc.X_G[J.child].p();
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
      kc.tw_w[j] = w;
      kc.tw_v[j] = vM - w % pM;
    }
  }
  kc.valid = true;
  return kc;
}

void eval_path(const System &S, const ModelMuscle &mm, const double *q, PathEval &pe) {
  const dyn_model *m = S.m;
  const KinCache &K = S.kin(q);
  const int nq = (int)m->qs.size();
  pe.pts_G.clear();
  pe.host.clear();
  pe.pts_host.clear();
  pe.index.clear();
  pe.dlocal.clear();
  pe.length = 0;
  for (size_t i = 0; i < mm.points.size(); i++) {
    const PathPoint &P = mm.points[i];
    if (!point_active(P, q)) continue;
    const ModelSegment &g = m->segs[P.segment];
    Vec3 p = P.p, dp[64];
    const bool moving = P.moving[0] || P.moving[1] || P.moving[2];
    for (int j = 0; moving && j < nq; j++) dp[j] = Vec3(0);
    for (int c = 0; c < 3; c++) {
      if (!P.moving[c]) continue;
      const int iq = P.moving_iq[c];
      double sc = m->qs[iq].user_per_si, d1 = 0;
      p[c] = dyn_function_eval(P.moving[c], q[iq] * sc, &d1, nullptr);
      dp[iq][c] = d1 * sc;
    }
    Vec3 ph = g.kinematic ? K.X_HS[P.segment] * p : p;  // in the host body frame
    Vec3 pG = K.X_GH[P.segment] * ph;
    if (!pe.pts_G.empty()) pe.length += (pG - pe.pts_G.back()).norm();
    pe.pts_G.push_back(pG);
    pe.host.push_back(P.host);
    pe.pts_host.push_back(ph);
    pe.index.push_back((int)i);
    // motion of the point relative to its host body per unit dq_j, in ground
    for (int j = 0; j < nq; j++) {
      Vec3 d = moving ? dp[j] : Vec3(0);
      if (g.kinematic) {
        d = K.X_HS[P.segment].R() * d + K.kw[(size_t)P.segment * nq + j] % ph +
            K.kv[(size_t)P.segment * nq + j];
      }
      pe.dlocal.push_back(K.X_GH[P.segment].R() * d);
    }
  }
}


void path_moment_arms(const System &S, const ModelMuscle &mm, const double *q, const PathEval &pe,
                      double *r) {
  const dyn_model *m = S.m;
  const int nq = (int)m->qs.size();
  const int np = (int)pe.pts_G.size();
  const KinCache &K = S.kin(q);
  const bool use_jacobian = m->use_function_based;
  for (int j = 0; j < nq; j++) r[j] = 0;
  // dL/dq_j = sum_k g_k . dP_k/dq_j with g_k = dL/dP_k = e_{k-1} - e_k (unit vectors along
  // the path); dP/dq = motion of the host body (twist) + motion within it (moving points)
  for (int k = 0; k < np; k++) {
    Vec3 g(0);
    if (k > 0) g += (pe.pts_G[k] - pe.pts_G[k - 1]).normalize();
    if (k + 1 < np) g -= (pe.pts_G[k + 1] - pe.pts_G[k]).normalize();
    if (use_jacobian) {  // FunctionBased oracle: Simbody's station Jacobian
      RowVector_<Vec3> JS;
      if (S.mobod[pe.host[k]] != GroundIndex) {
        S.matter.calcStationJacobian(S.cur(), S.mobod[pe.host[k]], pe.pts_host[k], JS);
      }
      for (int j = 0; j < nq; j++) {
        Vec3 dP = pe.dlocal[(size_t)k * nq + j];
        if (JS.size() > 0) dP += JS[S.q_uindex[j]];
        r[j] -= ~g * dP;
      }
      continue;
    }
    for (int j = 0; j < nq; j++) {
      Vec3 dP = pe.dlocal[(size_t)k * nq + j];
      if (m->distal[m->qs[j].joint][pe.host[k]]) dP += K.tw_w[j] % pe.pts_G[k] + K.tw_v[j];
      r[j] -= ~g * dP;
    }
  }
}

void apply_path_force(const System &S, const ModelMuscle &mm, const double *q, const PathEval &pe,
                      double F, Vector_<SpatialVec> &bodyForces, Vector &mobilityForces) {
  const dyn_model *m = S.m;
  const int nq = (int)m->qs.size();
  const int np = (int)pe.pts_G.size();
  // point forces: each point is pulled toward its neighbours along the path
  for (int k = 0; k + 1 < np; k++) {
    if (pe.host[k] == pe.host[k + 1]) continue;  // same body: no net force (spec §4.3)
    Vec3 e = (pe.pts_G[k + 1] - pe.pts_G[k]).normalize();
    // a force f at point P on body B: body force (moment about B's origin, f) in ground
    for (int side = 0; side < 2; side++) {
      const int kk = k + side;
      const MobilizedBodyIndex b = S.mobod[pe.host[kk]];
      if (b == GroundIndex) continue;
      const Vec3 f = side ? -F * e : F * e;
      const Vec3 arm = pe.pts_G[kk] - S.kin(q).X_GH[pe.host[kk]].p();
      bodyForces[b] += SpatialVec(arm % f, f);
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
}

void apply_segment_load(const System &S, const double *q, const dyn_segment_load &L,
                        Vector_<SpatialVec> &bodyForces) {
  if (L.segment < 0 || L.segment >= (int)S.m->segs.size()) return;
  const int host = S.m->segs[L.segment].host;
  const MobilizedBodyIndex b = S.mobod[host];
  if (b == GroundIndex) return;
  const KinCache &K = S.kin(q);
  const Transform &X = K.X_G[L.segment];
  const Vec3 pG = X * Vec3(L.point_m[0], L.point_m[1], L.point_m[2]);
  const Vec3 F = X.R() * Vec3(L.force_N[0], L.force_N[1], L.force_N[2]);
  const Vec3 T = X.R() * Vec3(L.torque_Nm[0], L.torque_Nm[1], L.torque_Nm[2]);
  bodyForces[b] += SpatialVec((pG - K.X_GH[L.segment].p()) % F + T, F);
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
