// system.cpp -- build a Simbody system from the resolved model (src/model): bodies,
// mobilizers (Weld, Pin, the SIMM custom mobilizer over the C joint kinematics), gravity,
// restraints; state access; path and load forces onto bodies.
#include "internal.hpp"

extern "C" {
#include "model/mobilizer.h"
}

using namespace SimTK;

namespace dyn {

namespace {

SpatialVec spatial(const double *c) {
  return SpatialVec(Vec3(c[0], c[1], c[2]), Vec3(c[3], c[4], c[5]));
}

// The SIMM joint as MobilizedBody::Custom over dyn_mobilizer (src/model/mobilizer.c: the
// chain's X_FM, H and HDot, kept while the joint's q and u stay the same). Mobility i is
// coordinate mb_.iq[i]: the own ones first, then the coupled copies. qdot = u, no angles:
// Simbody's default N = identity and NDot = 0 hold.
class SimmMobilizer : public MobilizedBody::Custom::Implementation {
 public:
  SimmMobilizer(SimbodyMatterSubsystem &matter, const System *S, int ij)
      : Implementation(matter, S->mm->joint[ij].nq + S->mm->joint[ij].nshadow,
                       S->mm->joint[ij].nq + S->mm->joint[ij].nshadow, 0),
        S_(S), ij_(ij) {
    init();
  }
  SimmMobilizer(const SimmMobilizer &o) : Implementation(o), S_(o.S_), ij_(o.ij_) { init(); }
  SimmMobilizer &operator=(const SimmMobilizer &) = delete;
  ~SimmMobilizer() override { dyn_mobilizer_free(&mb_); }
  Implementation *clone() const override { return new SimmMobilizer(*this); }

  Transform calcMobilizerTransformFromQ(const State &, int, const Real *q) const override {
    return to_transform(*dyn_mobilizer_transform(&mb_, q));
  }
  SpatialVec multiplyByHMatrix(const State &s, int nu, const Real *u) const override {
    return combine(columns(s, false), nu, u);
  }
  void multiplyByHTranspose(const State &s, const SpatialVec &F, int nu, Real *f) const override {
    project(columns(s, false), F, nu, f);
  }
  SpatialVec multiplyByHDotMatrix(const State &s, int nu, const Real *u) const override {
    return combine(columns(s, true), nu, u);
  }
  void multiplyByHDotTranspose(const State &s, const SpatialVec &F, int nu,
                               Real *f) const override {
    project(columns(s, true), F, nu, f);
  }

 private:
  void init() {
    if (dyn_mobilizer_init(&mb_, S_->mm, ij_) != DYN_OK) {
      dyn_mobilizer_free(&mb_);
      throw std::bad_alloc();
    }
  }
  // H (or HDot) columns at the state's q (and u): this joint's entries straight from the state
  const double *columns(const State &s, bool dot) const {
    const Vector &Q = s.getQ(), &U = s.getU();
    const int u0 = S_->joint_u0[ij_];
    double q[12], u[12];
    for (int i = 0; i < mb_.n; i++) {
      q[i] = Q[u0 + i];
      if (dot) u[i] = U[u0 + i];
    }
    return dyn_mobilizer_columns(&mb_, q, dot ? u : nullptr);
  }
  static SpatialVec combine(const double *cols, int nu, const Real *u) {
    SpatialVec V(Vec3(0), Vec3(0));
    for (int j = 0; j < nu; j++) V += spatial(cols + 6 * j) * u[j];
    return V;
  }
  static void project(const double *cols, const SpatialVec &F, int nu, Real *f) {
    for (int j = 0; j < nu; j++) {
      SpatialVec c = spatial(cols + 6 * j);
      f[j] = ~c[0] * F[0] + ~c[1] * F[1];
    }
  }
  const System *S_;
  int ij_;
  mutable dyn_mobilizer mb_;
};

// restraint torques (src/model/resolve.c) as a force element, in the System's scratch
class RestraintForce : public Force::Custom::Implementation {
 public:
  explicit RestraintForce(const System *S) : S_(S) {}
  void calcForce(const State &s, Vector_<SpatialVec> &, Vector_<Vec3> &,
                 Vector &mobilityForces) const override {
    dyn_mmodel_restraints(S_->mm, state_q(*S_, s), S_->tau.data());
    for (int i = 0; i < S_->mm->nq; i++) mobilityForces[S_->q_uindex[i]] += S_->tau[i];
  }
  Real calcPotentialEnergy(const State &) const override { return 0; }

 private:
  const System *S_;
};

Body::Rigid rigid_body(const dyn_mseg &g) {
  double Io[9];
  dyn_mseg_origin_inertia(&g, Io);  // Simbody's Inertia is about the body origin (calc.c)
  Mat33 I;
  for (int k = 0; k < 9; k++) I(k / 3, k % 3) = Io[k];
  const Vec3 c(g.com[0], g.com[1], g.com[2]);
  return Body::Rigid(MassProperties(g.mass_kg, c, g.mass_kg > 0 ? Inertia(I) : Inertia(0)));
}

// The mobilizer of joint ij; a parent welded to ground is Ground here, its fixed pose the
// joint's parent frame (docs/model.md#ground-welds)
MobilizedBody mobilizer(System &S, int ij) {
  const dyn_mjoint &J = S.mm->joint[ij];
  MobilizedBody &parent = S.matter.updMobilizedBody(S.mobod[J.parent]);
  Body::Rigid body = rigid_body(S.mm->seg[J.child]);
  const bool on_weld = S.nwelded > 0 && S.welded[J.parent];
  const Transform X_PF = on_weld ? to_transform(S.X_weld[J.parent]) : Transform();
  if (J.kind == DYN_JOINT_WELD) {
    dyn_xform X;
    dyn_chain_transform(&J.chain, nullptr, &X);
    // a weld deeper in the tree (or merge_welds off): its parent is a body
    return MobilizedBody::Weld(parent, to_transform(X), body, Transform());
  }
  if (J.kind == DYN_JOINT_PIN && !S.custom) {
    const Vec3 axis(J.pin_axis[0], J.pin_axis[1], J.pin_axis[2]);
    const Vec3 off(J.pin_offset[0], J.pin_offset[1], J.pin_offset[2]);
    Rotation R0(UnitVec3(axis), ZAxis);  // maps M's z onto the pin axis
    const Transform X_F(R0, off);
    return MobilizedBody::Pin(parent, on_weld ? X_PF * X_F : X_F, body, Transform(R0, Vec3(0)));
  }
  if (S.custom && J.nshadow == 0) return S.custom(parent, X_PF, body, S.mm, J);
  return MobilizedBody::Custom(parent, new SimmMobilizer(S.matter, &S, ij), X_PF, body,
                               Transform());
}

// Coupled mobilities (docs/model.md#coupled-coordinates): each copy of a coordinate in another
// joint's mobilizer is held equal to it, q_copy - q_owner = 0, by a coordinate coupler, so the
// constraint force carries the copy's load to the owner exactly (virtual work).
void couple_mobilities(System &S) {
  for (int k = 0; k < S.mm->nshadow; k++) {
    int ij, slot, io, own;
    dyn_mmodel_copy(S.mm, k, &ij, &slot, &io, &own);
    Vector c(3, 0.0);
    c[0] = 1;
    c[1] = -1;
    Array_<MobilizedBodyIndex> bodies{S.joint_mobod[ij], S.joint_mobod[io]};
    Array_<MobilizerQIndex> qs{MobilizerQIndex(slot), MobilizerQIndex(own)};
    Constraint::CoordinateCoupler(S.matter, new Function::Linear(c), bodies, qs);
  }
}

}  // namespace

System::System(const dyn_model *model) : matter(sys), forces(sys), m(model), mm(&model->mm) {
  if (dyn_mkin_init(&kc, mm) != DYN_OK || dyn_path_init(&path, mm) != DYN_OK) {
    dyn_mkin_free(&kc);
    throw std::bad_alloc();
  }
  qs.assign(mm->nq + 1, 0.0);
  us.assign(mm->nq + 1, 0.0);
  tau.assign(mm->nq + 1, 0.0);
}

System::~System() {
  dyn_mkin_free(&kc);
  dyn_path_free(&path);
}

std::unique_ptr<System> build_system(const dyn_model *m, bool with_gravity, bool with_restraints,
                                     MobilizerFactory custom, bool merge_welds) {
  auto S = std::make_unique<System>(m);
  S->custom = custom;
  const dyn_mmodel *mm = &m->mm;
  S->mobod.assign(mm->nseg, MobilizedBodyIndex());
  S->joint_mobod.assign(mm->njoint, MobilizedBodyIndex());
  S->mobod[mm->ground] = GroundIndex;
  S->welded.assign(mm->nseg, 0);
  S->X_weld.resize(mm->nseg);
  if (merge_welds) S->nwelded = dyn_mmodel_ground_welds(mm, S->welded.data(), S->X_weld.data());
  S->weld_own.assign(6 * (size_t)mm->nseg, 0.0);
  for (int ij = 0; ij < mm->njoint; ij++) {
    const dyn_mjoint &J = mm->joint[ij];
    if (S->welded[J.child]) {  // part of Ground (docs/model.md#ground-welds)
      S->mobod[J.child] = GroundIndex;
      continue;
    }
    if (J.kind == DYN_JOINT_KINEMATIC) {
      S->mobod[J.child] = S->mobod[mm->seg[J.child].host];
      continue;
    }
    S->mobod[J.child] = S->joint_mobod[ij] = mobilizer(*S, ij).getMobilizedBodyIndex();
  }
  couple_mobilities(*S);
  if (with_gravity) {
    const Vec3 g(mm->gravity[0], mm->gravity[1], mm->gravity[2]);
    S->gravity = std::make_unique<Force::Gravity>(S->forces, S->matter, g);
  }
  if (with_restraints && dyn_mmodel_has_restraints(mm)) {
    Force::Custom(S->forces, new RestraintForce(S.get()));
  }
  return S;
}

void finish_system(System &S) {
  S.state = S.sys.realizeTopology();
  const dyn_mmodel *mm = S.mm;
  S.joint_u0.assign(mm->njoint, -1);
  for (int ij = 0; ij < mm->njoint; ij++) {
    const MobilizedBodyIndex b = S.joint_mobod[ij];
    if (b.isValid()) S.joint_u0[ij] = S.matter.getMobilizedBody(b).getFirstUIndex(S.state);
  }
  std::vector<int> copies(2 * (size_t)mm->nshadow + 1);
  S.q_uindex.assign(mm->nq, -1);
  dyn_mmodel_state_index(mm, S.joint_u0.data(), S.q_uindex.data(), copies.data());
  for (int k = 0; k < mm->nshadow; k++) {
    S.shadow_slots.push_back({copies[2 * k], copies[2 * k + 1]});
  }
}

namespace {

// model coordinates (or speeds) x into a State's Q (or U) v, the coupled copies included
void put_model(const System &S, const double *x, Vector &v) {
  for (size_t i = 0; i < S.q_uindex.size(); i++) v[S.q_uindex[i]] = x[i];
  for (const auto &c : S.shadow_slots) v[c.first] = x[c.second];
}
// and back: x (model order) from a State's Q (or U) v
const double *get_model(const System &S, const Vector &v, double *x) {
  for (size_t i = 0; i < S.q_uindex.size(); i++) x[i] = v[S.q_uindex[i]];
  return x;
}

}  // namespace

void set_state_q(System &S, const double *q) { put_model(S, q, S.state.updQ()); }
void set_state_u(System &S, const double *u) { put_model(S, u, S.state.updU()); }
void get_state_q(const System &S, double *q) { get_model(S, S.state.getQ(), q); }
void get_state_u(const System &S, double *u) { get_model(S, S.state.getU(), u); }
const double *state_q(const System &S, const State &st) {
  return get_model(S, st.getQ(), S.qs.data());
}
const double *state_u(const System &S, const State &st) {
  return get_model(S, st.getU(), S.us.data());
}
void couple_state(const System &S, State &st) {
  if (S.shadow_slots.empty()) return;
  Vector &Q = st.updQ();
  for (const auto &c : S.shadow_slots) Q[c.first] = Q[S.q_uindex[c.second]];
  Vector &U = st.updU();
  for (const auto &c : S.shadow_slots) U[c.first] = U[S.q_uindex[c.second]];
}
void fold_coupled(const System &S, Vector &f) {
  for (const auto &c : S.shadow_slots) {
    f[S.q_uindex[c.second]] += f[c.first];
    f[c.first] = 0;
  }
}

Transform to_transform(const dyn_xform &X) {
  Mat33 R;
  for (int r = 0; r < 3; r++) {
    for (int c = 0; c < 3; c++) R(r, c) = X.R[3 * r + c];
  }
  return Transform(Rotation(R, true), Vec3(X.p[0], X.p[1], X.p[2]));
}

void to_xform(const Transform &X, dyn_xform &out) {
  for (int r = 0; r < 3; r++) {
    for (int c = 0; c < 3; c++) out.R[3 * r + c] = X.R()[r][c];
    out.p[r] = X.p()[r];
  }
}

const dyn_mkin &System::kin(const State &st, const double *q) const {
  if (dyn_mkin_holds(&kc, mm, q)) return kc;
  body_poses.resize(mm->nseg);
  for (int s = 0; s < mm->nseg; s++) {
    if (mm->seg[s].kinematic) continue;
    if (welded[s]) {
      body_poses[s] = X_weld[s];
    } else {
      to_xform(matter.getMobilizedBody(mobod[s]).getBodyTransform(st), body_poses[s]);
    }
  }
  dyn_mkin_eval(&kc, mm, q, body_poses.data());
  return kc;
}

Transform segment_pose(const System &S, const State &st, int seg, const double *q) {
  return to_transform(S.kin(st, q).X_G[seg]);
}

void apply_path_force(const System &S, const State &st, const dyn_path &pe, const double *q,
                      double F, Vector_<SpatialVec> &bodyForces, Vector &mobilityForces) {
  // point forces on the host bodies (src/model/force.c), in piece order
  S.pf.resize(2 * (size_t)pe.n);
  const int n = dyn_path_point_forces(&pe, &S.kin(st, q), F, S.pf.data());
  for (int i = 0; i < n; i++) {
    const dyn_point_force &p = S.pf[i];
    const MobilizedBodyIndex body = S.mobod[p.host];
    if (body == GroundIndex) continue;
    bodyForces[body] += SpatialVec(Vec3(p.moment[0], p.moment[1], p.moment[2]),
                                   Vec3(p.f[0], p.f[1], p.f[2]));
  }
  // points moving on their bodies (moving points, kinematic segments): Q_j = F r_j exactly
  std::vector<double> &tau = S.tau;
  for (int j = 0; j < S.mm->nq; j++) tau[j] = 0;
  dyn_path_local_forces(&pe, F, tau.data());
  for (int j = 0; j < S.mm->nq; j++) mobilityForces[S.q_uindex[j]] += tau[j];
}

void add_gravity(const System &S, const dyn_mkin &K, Vector_<SpatialVec> &bodyForces) {
  double M[3], F[3];
  for (int s = 0; s < S.mm->nseg; s++) {
    if (S.mobod[s] == GroundIndex || !dyn_gravity_force(S.mm, &K, s, M, F)) continue;
    bodyForces[S.mobod[s]] += SpatialVec(Vec3(M[0], M[1], M[2]), Vec3(F[0], F[1], F[2]));
  }
}

void apply_segment_load(const System &S, const State &st, const double *q,
                        const dyn_segment_load &L, Vector_<SpatialVec> &bodyForces) {
  double M[3], F[3];
  const int host = dyn_segment_load_spatial(S.mm, &S.kin(st, q), &L, M, F);  // src/model/calc.c
  if (host < 0 || S.mobod[host] == GroundIndex) return;
  bodyForces[S.mobod[host]] += SpatialVec(Vec3(M[0], M[1], M[2]), Vec3(F[0], F[1], F[2]));
}

}  // namespace dyn
