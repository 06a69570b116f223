// calc.cpp -- model-level computations of the C API (geometry, poses, inverse dynamics, GCV).
// Each call builds its own Simbody system, so these functions are thread-safe on a const model.
#include <cmath>
#include <cstring>

#include "internal.hpp"

using namespace SimTK;

namespace {

dyn_status check_q(const dyn_model *m, const double *q, int nq, dyn_error *err) {
  if (!m || !q) return dyn::fail(err, DYN_ERR_BAD_ARG, "model or q is NULL");
  if (nq != (int)m->qs.size()) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "nq is %d, the model has %d coordinates", nq,
                     (int)m->qs.size());
  }
  for (int i = 0; i < nq; i++) {
    if (!std::isfinite(q[i])) {
      return dyn::fail(err, DYN_ERR_BAD_ARG, "q[%d] (%s) is not finite", i, m->qs[i].name.c_str());
    }
  }
  return DYN_OK;
}

std::unique_ptr<dyn::System> posed_system(const dyn_model *m, const double *q) {
  auto S = dyn::build_system(m, false);
  dyn::finish_system(*S);
  dyn::set_state_q(*S, q);
  S->sys.realize(S->state, Stage::Position);
  return S;
}

}  // namespace

extern "C" {

dyn_status dyn_model_calc_muscle_geometry(const dyn_model *m, const double *q, int nq,
                                          double *lmt, int nmuscle, double *r, dyn_error *err) {
  dyn_status st = check_q(m, q, nq, err);
  if (st) return st;
  if (nmuscle != (int)m->muscles.size() || (!lmt && nmuscle > 0)) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "nmuscle is %d, the model has %d muscles", nmuscle,
                     (int)m->muscles.size());
  }
  DYN_SHIM_TRY
  auto S = posed_system(m, q);
  dyn::PathEval pe;
  for (int im = 0; im < nmuscle; im++) {
    dyn::eval_path(*S, m->muscles[im], q, pe);
    lmt[im] = pe.length;
    if (r) dyn::path_moment_arms(*S, m->muscles[im], q, pe, r + (size_t)im * nq);
  }
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_status dyn_model_calc_segment_poses(const dyn_model *m, const double *q, int nq, double *pos,
                                        double *rot, int nsegment, dyn_error *err) {
  dyn_status st = check_q(m, q, nq, err);
  if (st) return st;
  if (nsegment != (int)m->segs.size()) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "nsegment is %d, the model has %d segments", nsegment,
                     (int)m->segs.size());
  }
  DYN_SHIM_TRY
  auto S = posed_system(m, q);
  for (int is = 0; is < nsegment; is++) {
    Transform X = dyn::segment_pose(*S, is, q);
    for (int i = 0; i < 3; i++) {
      if (pos) pos[3 * is + i] = X.p()[i];
      for (int j = 0; j < 3; j++) {
        if (rot) rot[9 * is + 3 * i + j] = X.R()[i][j];
      }
    }
  }
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_status dyn_model_calc_muscle_path(const dyn_model *m, const double *q, int nq, int im,
                                      double *pts, int max_points, int *npoint, dyn_error *err) {
  dyn_status st = check_q(m, q, nq, err);
  if (st) return st;
  if (im < 0 || im >= (int)m->muscles.size() || !pts || !npoint) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "bad muscle index %d or NULL output", im);
  }
  DYN_SHIM_TRY
  auto S = posed_system(m, q);
  dyn::PathEval pe;
  dyn::eval_path(*S, m->muscles[im], q, pe);
  if ((int)pe.pts_G.size() > max_points) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "muscle %s has %d active points, buffer holds %d",
                     m->muscles[im].name.c_str(), (int)pe.pts_G.size(), max_points);
  }
  for (size_t k = 0; k < pe.pts_G.size(); k++) {
    for (int i = 0; i < 3; i++) pts[3 * k + i] = pe.pts_G[k][i];
  }
  *npoint = (int)pe.pts_G.size();
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_inverse_def dyn_inverse_def_default(void) {
  dyn_inverse_def d;
  memset(&d, 0, sizeof d);
  d.include_gravity = 1;
  d.include_restraints = 1;
  d.muscle_force_N = nullptr;
  d.reaction_joint = -1;
  d.reactions = nullptr;
  d.loads = nullptr;
  d.nload = 0;
  d.internal_magic = 0x1d5e;
  return d;
}

dyn_status dyn_model_calc_inverse_dynamics(const dyn_model *m, const dyn_inverse_def *def,
                                           int nframe, const double *q, const double *u,
                                           const double *udot, int nq, double *tau,
                                           dyn_error *err) {
  dyn_inverse_def d = def ? *def : dyn_inverse_def_default();
  if (d.internal_magic != 0x1d5e) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "dyn_inverse_def not initialised with "
                                           "dyn_inverse_def_default()");
  }
  if (!m || nframe < 0 || !q || !u || !udot || !tau || d.nload < 0 || (d.nload > 0 && !d.loads)) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "NULL argument or negative frame count");
  }
  if (nq != (int)m->qs.size()) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "nq is %d, the model has %d coordinates", nq,
                     (int)m->qs.size());
  }
  const bool want_reaction = d.reactions && d.reaction_joint >= 0;
  if (want_reaction && d.reaction_joint >= (int)m->joints.size()) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "reaction_joint %d out of range", d.reaction_joint);
  }
  DYN_SHIM_TRY
  // restraints are applied below as mobility forces (include_restraints), never twice
  auto S = dyn::build_system(m, d.include_gravity != 0, false);
  // the reaction needs the torques applied as mobility forces (simbody-notes.md)
  std::unique_ptr<Force::DiscreteForces> discrete;  // handle; the subsystem owns the element
  if (want_reaction) discrete = std::make_unique<Force::DiscreteForces>(S->forces, S->matter);
  dyn::finish_system(*S);
  const int nu = S->state.getNU();
  const int nmus = (int)m->muscles.size();
  Vector mob(nu), ud(nu), res(nu);
  Vector_<SpatialVec> bodies(S->matter.getNumBodies());
  dyn::PathEval pe;
  std::vector<double> r(nq), rt(nq);
  for (int f = 0; f < nframe; f++) {
    const double *qf = q + (size_t)f * nq, *uf = u + (size_t)f * nq, *af = udot + (size_t)f * nq;
    for (int i = 0; i < nq; i++) {
      if (!std::isfinite(qf[i]) || !std::isfinite(uf[i]) || !std::isfinite(af[i])) {
        return dyn::fail(err, DYN_ERR_BAD_ARG, "frame %d: %s state is not finite", f,
                         m->qs[i].name.c_str());
      }
    }
    dyn::set_state_q(*S, qf);
    dyn::set_state_u(*S, uf);
    S->sys.realize(S->state, Stage::Velocity);
    mob = 0;
    bodies = SpatialVec(Vec3(0), Vec3(0));
    if (S->gravity) bodies += S->gravity->getBodyForces(S->state);
    if (d.include_restraints) {
      dyn::restraint_forces(m, qf, rt.data());
      for (int i = 0; i < nq; i++) mob[S->q_uindex[i]] += rt[i];
    }
    if (d.muscle_force_N) {
      for (int im = 0; im < nmus; im++) {
        double F = d.muscle_force_N[(size_t)f * nmus + im];
        if (F == 0) continue;
        dyn::eval_path(*S, m->muscles[im], qf, pe);
        dyn::apply_path_force(*S, m->muscles[im], qf, pe, F, bodies, mob);
      }
    }
    Vector_<SpatialVec> ext(S->matter.getNumBodies(), SpatialVec(Vec3(0), Vec3(0)));
    for (int l = 0; d.loads && l < d.nload; l++) {
      dyn::apply_segment_load(*S, qf, d.loads[(size_t)f * d.nload + l], ext);
    }
    bodies += ext;
    ud = 0;
    for (int i = 0; i < nq; i++) ud[S->q_uindex[i]] = af[i];
    S->matter.calcResidualForceIgnoringConstraints(S->state, mob, bodies, ud, res);
    for (int i = 0; i < nq; i++) tau[(size_t)f * nq + i] = res[S->q_uindex[i]];
    if (want_reaction) {
      // applied: the joint torques plus what the residual already accounted for (restraints,
      // muscle corrections); body forces (gravity, muscles) stay applied by their elements
      Vector all = res + mob;
      discrete->setAllMobilityForces(S->state, all);
      {
        Vector_<SpatialVec> mus = ext;  // external loads + muscle point forces
        Vector dummy(nu, 0.0);
        for (int im = 0; d.muscle_force_N && im < nmus; im++) {
          double F = d.muscle_force_N[(size_t)f * nmus + im];
          if (F == 0) continue;
          dyn::eval_path(*S, m->muscles[im], qf, pe);
          dyn::apply_path_force(*S, m->muscles[im], qf, pe, F, mus, dummy);
        }
        discrete->setAllBodyForces(S->state, mus);
      }
      S->sys.realize(S->state, Stage::Acceleration);
      dyn::joint_reaction(*S, d.reaction_joint, qf,
                          d.muscle_force_N ? d.muscle_force_N + (size_t)f * nmus : nullptr,
                          &d.reactions[f], nullptr, d.loads ? d.loads + (size_t)f * d.nload : nullptr,
                          d.nload);
    }
  }
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

}  // extern "C"
