// inverse.cpp -- dyn_model_calc_inverse_dynamics: tau = M udot + c - applied (gravity,
// restraints, muscle tensions, external loads) by Simbody's residual, and optionally the
// reaction of one joint with those torques applied (docs/model.md#conventions-of-sdfast).
#include <cmath>
#include <cstring>

#include "internal.hpp"

extern "C" {
#include "sim/sim.h"
}

using namespace SimTK;

namespace {

struct Inverse {
  const dyn_model *m;
  const dyn_inverse_def &d;
  std::unique_ptr<dyn::System> S;
  std::unique_ptr<Force::DiscreteForces> discrete;  // handle; the subsystem owns the element
  Vector mob, ud, res;
  Vector_<SpatialVec> bodies, ext;
  Vector applied, dummy;         // scratch of reaction(), sized once (nu)
  Vector_<SpatialVec> mus, rf;   // scratch of reaction(): applied body forces, reactions (nb)
  dyn_reaction *all = nullptr;           // Nullable (nframe x njoint): every masked joint's reaction
  const unsigned char *mask = nullptr;   // (njoint) with `all`: the joints to compute
};

// muscle tensions of frame f along their paths: point forces and moving-point corrections
void add_muscles(const Inverse &I, int f, const double *q, Vector_<SpatialVec> &bodies,
                 Vector &mob) {
  const int nmus = I.m->mm.nmuscle;
  for (int im = 0; I.d.muscle_force_N && im < nmus; im++) {
    const double F = I.d.muscle_force_N[(size_t)f * nmus + im];
    if (F != 0) dyn::apply_path_force(*I.S, I.S->state, I.S->eval_path(I.S->state, im, q), q, F, bodies,
                                     mob);
  }
}

// with the torques applied, the reaction of d.reaction_joint at frame f
void reaction(Inverse &I, int f, const double *q) {
  const int nmus = I.m->mm.nmuscle;
  // applied: the joint torques plus what the residual already accounted for (restraints,
  // muscle corrections); body forces (gravity, muscles) stay applied by their elements
  I.applied = I.res;
  I.applied += I.mob;
  I.discrete->setAllMobilityForces(I.S->state, I.applied);
  I.mus = I.ext;  // external loads + muscle point forces
  I.dummy = 0;
  add_muscles(I, f, q, I.mus, I.dummy);
  I.discrete->setAllBodyForces(I.S->state, I.mus);
  I.S->sys.realize(I.S->state, Stage::Acceleration);
  const double *F = I.d.muscle_force_N ? I.d.muscle_force_N + (size_t)f * nmus : nullptr;
  const dyn_segment_load *L = I.d.loads ? I.d.loads + (size_t)f * I.d.nload : nullptr;
  if (!I.all) {
    dyn::joint_reaction(*I.S, I.S->state, I.d.reaction_joint, q, F, &I.d.reactions[f], nullptr, L,
                        I.d.nload);
    return;
  }
  // the applied forces do not depend on the joint asked for: one realized state and one
  // computation of the mobilizer reactions serve them all
  const int nj = I.m->mm.njoint;
  I.S->matter.calcMobilizerReactionForces(I.S->state, I.rf);
  for (int ij = 0; ij < nj; ij++) {
    if (!I.mask[ij]) continue;
    dyn::joint_reaction(*I.S, I.S->state, I.rf, ij, q, F, &I.all[(size_t)f * nj + ij], nullptr,
                        L, I.d.nload);
  }
}

void frame(Inverse &I, int f, const double *q, const double *u, const double *a, double *tau,
           double *rot) {
  dyn::System &S = *I.S;
  const int nq = I.m->mm.nq;
  dyn::set_state_q(S, q);
  dyn::set_state_u(S, u);
  S.sys.realize(S.state, Stage::Velocity);
  I.mob = 0;
  I.bodies = SpatialVec(Vec3(0), Vec3(0));
  if (S.gravity) I.bodies += S.gravity->getBodyForces(S.state);
  if (I.d.include_restraints) {
    dyn_mmodel_restraints(S.mm, q, S.tau.data());
    for (int i = 0; i < nq; i++) I.mob[S.q_uindex[i]] += S.tau[i];
  }
  add_muscles(I, f, q, I.bodies, I.mob);
  I.ext = SpatialVec(Vec3(0), Vec3(0));
  for (int l = 0; I.d.loads && l < I.d.nload; l++) {
    dyn::apply_segment_load(S, S.state, q, I.d.loads[(size_t)f * I.d.nload + l], I.ext);
  }
  I.bodies += I.ext;
  I.ud = 0;
  for (int i = 0; i < nq; i++) I.ud[S.q_uindex[i]] = a[i];
  for (const auto &c : S.shadow_slots) I.ud[c.first] = a[c.second];
  S.matter.calcResidualForceIgnoringConstraints(S.state, I.mob, I.bodies, I.ud, I.res);
  // a coupled mobility's residual is carried by its coordinate (docs/model.md#coupled-coordinates)
  dyn::fold_coupled(S, I.res);
  for (int i = 0; i < nq; i++) tau[i] = I.res[S.q_uindex[i]];
  if (rot) {  // segment orientations at q, the same engine poses dyn_model_calc_segment_poses gives
    const dyn_mkin &K = S.kin(S.state, q);
    for (int is = 0; is < S.mm->nseg; is++) memcpy(rot + 9 * is, K.X_G[is].R, 9 * sizeof(double));
  }
  if (I.discrete) reaction(I, f, q);
}

}  // namespace

// internal (src/tools/tools_internal.h): dyn_model_calc_inverse_dynamics that also writes each
// frame's segment rotations (Nullable rot, nframe x nseg x 9, ground from segment, row-major)
// and, with reac_all (Nullable, nframe x njoint), the reaction of every joint joint_mask names,
// all from one system and one realized state per frame
extern "C" dyn_status dyn_inverse_dynamics_rot(const dyn_model *m, const dyn_inverse_def *def,
                                               int nframe, const double *q, const double *u,
                                               const double *udot, int nq, double *tau,
                                               double *rot, dyn_reaction *reac_all,
                                               const unsigned char *joint_mask, dyn_error *err) {
  const dyn_inverse_def d = def ? *def : dyn_inverse_def_default();
  dyn_status st = dyn_inverse_check_args(m, &d, nframe, q, u, udot, nq, tau, err);
  if (st != DYN_OK) return st;
  DYN_SHIM_TRY
  // restraints are applied as mobility forces (include_restraints), never twice
  Inverse I{m, d, dyn::build_system(m, d.include_gravity != 0, false), nullptr, {}, {}, {}, {},
            {}, {}, {}, {}, {}};
  if (reac_all && joint_mask) {
    I.all = reac_all;
    I.mask = joint_mask;
  }
  if ((d.reactions && d.reaction_joint >= 0) || I.all) {
    I.discrete = std::make_unique<Force::DiscreteForces>(I.S->forces, I.S->matter);
  }
  dyn::finish_system(*I.S);
  const int nu = I.S->state.getNU(), nb = I.S->matter.getNumBodies();
  I.mob.resize(nu);
  I.ud.resize(nu);
  I.res.resize(nu);
  I.bodies.resize(nb);
  I.ext.resize(nb);
  I.applied.resize(nu);
  I.dummy.resize(nu);
  I.mus.resize(nb);
  for (int f = 0; f < nframe; f++) {
    const size_t o = (size_t)f * nq;
    st = dyn_inverse_check_frame(m, f, q + o, u + o, udot + o, err);
    if (st != DYN_OK) return st;
    frame(I, f, q + o, u + o, udot + o, tau + o, rot ? rot + (size_t)f * 9 * m->mm.nseg : nullptr);
  }
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

extern "C" dyn_status dyn_model_calc_inverse_dynamics(const dyn_model *m,
                                                      const dyn_inverse_def *def, int nframe,
                                                      const double *q, const double *u,
                                                      const double *udot, int nq, double *tau,
                                                      dyn_error *err) {
  return dyn_inverse_dynamics_rot(m, def, nframe, q, u, udot, nq, tau, nullptr, nullptr, nullptr,
                                  err);
}
