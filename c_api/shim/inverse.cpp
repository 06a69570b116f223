// inverse.cpp -- the inverse-dynamics operations of the model engine (dyn_model_engine,
// src/model/handle.h) over Simbody: tau = M udot + c - applied (gravity, restraints, muscle
// tensions, external loads) by Simbody's residual at one frame, and the reaction of joints with
// those torques applied (docs/model.md#conventions-of-sdfast). The loop over frames, the checks
// and the outputs are C (src/sim/inverse.c, docs/model.md#where-the-calc-code-lives).
#include "internal.hpp"

using namespace SimTK;

namespace {

struct Inverse {
  const dyn_model *m = nullptr;   // the model whose kept system this may be (inverse_close)
  std::unique_ptr<dyn::System> S;
  Vector mob, ud, res;
  Vector_<SpatialVec> bodies, ext;
  Vector_<SpatialVec> A;          // per mobilized body: its acceleration at the frame's udot
  std::vector<const MobilizedBody *> mobod;  // per mobilized body: Simbody's handle
  std::vector<Transform> X_GB;    // per mobilized body: its pose at the frame's state
  std::vector<Vec3> w;            // per mobilized body: its angular velocity there
  std::vector<int> parent;        // per mobilized body: its parent's index
  std::vector<Vec3> p_BM;         // per mobilized body: its M frame's origin in the body
  // per mobilized body, for dyn_reactions_free_body (src/model/reaction.c): its M a +
  // gyroscopic - applied force, origin, M frame's offset, subtree sum, reaction
  std::vector<double> own, o, mo, sum, rf;
  dyn_mkin Kp{};                  // the poses alone at the frame's q (dyn_mkin_eval_poses)
  bool gravity = false;           // gravity applied (the system always has the element)
  bool reactions = false;         // inverse_reactions follows the frames
  const dyn_mkin *K = nullptr;    // the kinematics inverse_frame gave last
  ~Inverse() { dyn_mkin_free(&Kp); }
};

// Simbody's per-body quantities for every mobilizer's reaction at the frame's udot I.ud and body
// forces I.bodies on the state's realized velocity kinematics, without forward dynamics: Newton-Euler
// on each body from Simbody's accelerations, inertias and gyroscopic forces, summed from the
// tips to the base in C (dyn_reactions_free_body, docs/model.md#reactions)
void body_terms(Inverse &I) {
  const dyn::System &S = *I.S;
  const State &st = S.state;
  if (I.ud.size() > 0) {
    S.matter.calcBodyAccelerationFromUDot(st, I.ud, I.A);
  } else {
    I.A = SpatialVec(Vec3(0), Vec3(0));  // no mobilities: Simbody's operators index u[0]
  }
  for (int b = 1; b < (int)I.mobod.size(); b++) {
    const MobilizedBody &mb = *I.mobod[b];
    const SpatialVec F = mb.getBodySpatialInertiaInGround(st) * I.A[b] +
                         S.matter.getGyroscopicForce(st, MobilizedBodyIndex(b)) - I.bodies[b];
    const Vec3 m = I.X_GB[b].R() * I.p_BM[b];
    for (int i = 0; i < 3; i++) {
      I.own[6 * b + i] = F[0][i];
      I.own[6 * b + 3 + i] = F[1][i];
      I.o[3 * b + i] = I.X_GB[b].p()[i];
      I.mo[3 * b + i] = m[i];
    }
    I.w[b] = mb.getBodyAngularVelocity(st);
  }
}

// every body's pose at the frame's state (I.X_GB), read from Simbody once; the kinematics at q:
// S.kin's in full when the muscles' paths need it, else the bodies' poses (Simbody's) and, with
// chains, the kinematic segments' from the C chains; without chains only the bodies' entries of
// X_G are set, which is all that gravity reads
const dyn_mkin &poses(Inverse &I, const double *q, bool full, bool chains) {
  const dyn::System &S = *I.S;
  for (int b = 0; b < (int)I.X_GB.size(); b++) {
    I.X_GB[b] = I.mobod[b]->getBodyTransform(S.state);
  }
  if (full) return S.kin(S.state, q);
  for (int s = 0; s < S.mm->nseg; s++) {
    if (S.welded[s]) {
      I.Kp.X_G[s] = S.X_weld[s];  // part of Ground (docs/model.md#ground-welds)
    } else if (!S.mm->seg[s].kinematic) {
      dyn::to_xform(I.X_GB[S.mobod[s]], I.Kp.X_G[s]);
    }
  }
  if (chains) dyn_mkin_eval_poses(&I.Kp, S.mm, q, I.Kp.X_G);
  return I.Kp;
}

}  // namespace

namespace dyn {

// the system and per-body arrays of m's inverse calls; throws std::exception on failure.
// Gravity's element is always there (inverse_open's flag says whether it is applied);
// restraints are applied as mobility forces (inverse_frame's tau_r), never twice.
void *inverse_make(const dyn_model *m) {
  auto I = std::make_unique<Inverse>();
  I->m = m;
  I->S = build_system(m, true, false);
  finish_system(*I->S);
  const int nu = I->S->state.getNU(), nb = I->S->matter.getNumBodies();
  for (Vector *v : {&I->mob, &I->ud, &I->res}) v->resize(nu);
  for (Vector_<SpatialVec> *v : {&I->bodies, &I->ext, &I->A}) v->resize(nb);
  for (std::vector<double> *v : {&I->own, &I->sum, &I->rf}) v->assign(6 * (size_t)nb, 0.0);
  for (std::vector<double> *v : {&I->o, &I->mo}) v->assign(3 * (size_t)nb, 0.0);
  I->X_GB.resize(nb);
  I->w.assign(nb, Vec3(0));
  if (dyn_mkin_init(&I->Kp, &m->mm) != DYN_OK) throw std::bad_alloc();
  // the tree and each body's M frame, once (fixed from Stage::Instance on)
  I->S->sys.realize(I->S->state, Stage::Instance);
  I->parent.assign(nb, -1);
  I->p_BM.assign(nb, Vec3(0));
  I->mobod.assign(nb, &I->S->matter.getGround());
  for (int b = 1; b < nb; b++) {
    const MobilizedBody &mb = I->S->matter.getMobilizedBody(MobilizedBodyIndex(b));
    I->mobod[b] = &mb;
    I->parent[b] = mb.getParentMobilizedBody().getMobilizedBodyIndex();
    I->p_BM[b] = mb.getOutboardFrame(I->S->state).p();
  }
  return I.release();
}

// the model's kept system when no other call has it (dyn_model_borrow_inverse: the one
// assembled at load), else a new one
dyn_status inverse_open(const dyn_model *m, int gravity, int reactions, void **out,
                        dyn_error *err) {
  *out = nullptr;
  DYN_SHIM_TRY
  Inverse *I = static_cast<Inverse *>(dyn_model_borrow_inverse(m));
  if (!I) I = static_cast<Inverse *>(inverse_make(m));
  I->gravity = gravity != 0;
  I->reactions = reactions != 0;
  *out = I;
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

void inverse_close(void *inv) {
  Inverse *I = static_cast<Inverse *>(inv);
  if (I && !dyn_model_return_inverse(I->m, I)) delete I;
}

void inverse_free(void *inv) { delete static_cast<Inverse *>(inv); }

dyn_status inverse_frame(void *inv, const double *q, const double *u, const double *a,
                         const double *tau_r, const double *F, const dyn_segment_load *L,
                         int nload, double *tau, const dyn_mkin **K, dyn_error *err) {
  DYN_SHIM_TRY
  Inverse &I = *static_cast<Inverse *>(inv);
  System &S = *I.S;
  const int nq = S.mm->nq;
  set_state_q(S, q);
  set_state_u(S, u);
  // the matter's position and velocity kinematics alone: poses, velocities, H, the spatial
  // inertias and the velocity-dependent terms, all the residual and the reactions read, without
  // every subsystem's stage bookkeeping (docs/model.md#integrators)
  S.matter.realizePositionKinematics(S.state);
  S.matter.realizeVelocityKinematics(S.state);
  // the engine poses dyn_model_calc_segment_poses gives: they serve gravity, the rotations and
  // the reactions
  I.K = &poses(I, q, F != nullptr, K || I.reactions);
  I.mob = 0;
  I.bodies = SpatialVec(Vec3(0), Vec3(0));
  if (I.gravity) add_gravity(S, *I.K, I.bodies);
  for (int i = 0; tau_r && i < nq; i++) I.mob[S.q_uindex[i]] += tau_r[i];
  for (int im = 0; F && im < S.mm->nmuscle; im++) {  // tensions along their paths at q
    if (F[im] != 0) apply_path_force(S, S.state, S.eval_path(S.state, im, q), q, F[im], I.bodies,
                                     I.mob);
  }
  I.ext = SpatialVec(Vec3(0), Vec3(0));
  for (int l = 0; L && l < nload; l++) apply_segment_load(S, S.state, q, L[l], I.ext);
  I.bodies += I.ext;
  I.ud = 0;
  for (int i = 0; i < nq; i++) I.ud[S.q_uindex[i]] = a[i];
  for (const auto &c : S.shadow_slots) I.ud[c.first] = a[c.second];
  // the applied forces on the segments welded to ground, for their reactions
  if (I.reactions && S.nwelded > 0 &&
      dyn_ground_weld_loads(S.mm, S.welded.data(), I.K, q, I.gravity, F, L, nload, &S.path,
                            S.weld_own.data()) != DYN_OK) {
    throw std::bad_alloc();
  }
  // no mobilities (every segment welded to ground): no torques, and Simbody's residual would
  // index u[0]; the reactions still follow (docs/model.md#ground-welds)
  if (I.ud.size() > 0) {
    S.matter.calcResidualForceIgnoringConstraints(S.state, I.mob, I.bodies, I.ud, I.res);
  }
  // a coupled mobility's residual is carried by its coordinate (docs/model.md#coupled-coordinates)
  fold_coupled(S, I.res);
  for (int i = 0; i < nq; i++) tau[i] = I.res[S.q_uindex[i]];
  if (K) *K = I.K;
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_status inverse_reactions(void *inv, double *rf, double *a_com, dyn_error *err) {
  DYN_SHIM_TRY
  Inverse &I = *static_cast<Inverse *>(inv);
  body_terms(I);  // from inverse_frame's udot and body forces
  dyn_reactions_free_body((int)I.mobod.size(), I.parent.data(), I.o.data(), I.mo.data(),
                          I.own.data(), I.sum.data(), I.rf.data());
  joint_reactions_of(*I.S, I.rf.data(), rf);
  if (I.S->nwelded > 0) {  // docs/model.md#ground-welds
    dyn_reactions_ground_welds(I.S->mm, I.S->welded.data(), I.K, I.S->weld_own.data(), rf);
  }
  com_accelerations(*I.S, I.A, I.w, *I.K, a_com);
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

}  // namespace dyn
