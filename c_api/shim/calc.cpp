// calc.cpp -- model-level geometry of the C API (muscle lengths and moment arms, segment poses,
// path points, energies, mass centres) on a posed system; the arithmetic is src/model (path.c,
// kin.c, calc.c), the engine adds kinetic energy and station velocities. Each call builds its
// own Simbody system, so these functions are thread-safe on a const model.
#include <cstring>

#include "internal.hpp"

using namespace SimTK;

namespace {

// a system posed at q (and u): paths and poses use the engine's body poses, as a sim does
std::unique_ptr<dyn::System> posed_system(const dyn_model *m, const double *q,
                                          const double *u = nullptr) {
  auto S = dyn::build_system(m, false);
  dyn::finish_system(*S);
  dyn::set_state_q(*S, q);
  S->sys.realize(S->state, Stage::Position);
  if (u) {
    dyn::set_state_u(*S, u);
    S->sys.realize(S->state, Stage::Velocity);
  }
  return S;
}

}  // namespace

extern "C" {

dyn_status dyn_model_calc_muscle_geometry(const dyn_model *m, const double *q, int nq,
                                          double *lmt, int nmuscle, double *r, dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (nmuscle != m->mm.nmuscle || (!lmt && nmuscle > 0)) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "nmuscle is %d, the model has %d muscles", nmuscle,
                     m->mm.nmuscle);
  }
  DYN_SHIM_TRY
  auto S = posed_system(m, q);
  for (int im = 0; im < nmuscle; im++) {
    const dyn_path &pe = S->eval_path(S->state, im, q);
    lmt[im] = pe.length;
    if (r) dyn_path_moment_arms(S->mm, &S->kin(S->state, q), &pe, r + (size_t)im * nq);
  }
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_status dyn_model_calc_segment_poses(const dyn_model *m, const double *q, int nq, double *pos,
                                        double *rot, int nsegment, dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (nsegment != m->mm.nseg) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "nsegment is %d, the model has %d segments", nsegment,
                     m->mm.nseg);
  }
  DYN_SHIM_TRY
  auto S = posed_system(m, q);
  const dyn_mkin &K = S->kin(S->state, q);
  for (int is = 0; is < nsegment; is++) {
    if (pos) memcpy(pos + 3 * is, K.X_G[is].p, 3 * sizeof(double));
    if (rot) memcpy(rot + 9 * is, K.X_G[is].R, 9 * sizeof(double));
  }
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_status dyn_model_calc_muscle_path(const dyn_model *m, const double *q, int nq, int im,
                                      double *pts, int max_points, int *npoint, dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (im < 0 || im >= m->mm.nmuscle || !pts || !npoint) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "bad muscle index %d or NULL output", im);
  }
  DYN_SHIM_TRY
  auto S = posed_system(m, q);
  const dyn_path &pe = S->eval_path(S->state, im, q);
  if (pe.n > max_points) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "muscle %s has %d active points, buffer holds %d",
                     m->mm.muscle[im].name, pe.n, max_points);
  }
  memcpy(pts, pe.pts_G, 3 * (size_t)pe.n * sizeof(double));
  *npoint = pe.n;
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_status dyn_model_calc_energy(const dyn_model *m, const double *q, const double *u, int nq,
                                 double energy[4], dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (!u || !energy) return dyn::fail(err, DYN_ERR_BAD_ARG, "u or energy is NULL");
  st = dyn_model_check_q(m, u, nq, err);
  if (st) return st;
  DYN_SHIM_TRY
  auto S = posed_system(m, q, u);
  energy[0] = S->matter.calcKineticEnergy(S->state);
  energy[1] = dyn_mmodel_gravity_potential(&m->mm, &S->kin(S->state, q));
  if (dyn_mmodel_restraint_potential(&m->mm, q, &energy[2]) != DYN_OK) throw std::bad_alloc();
  energy[3] = energy[0] + energy[1] + energy[2];
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_status dyn_model_calc_mass_centers(const dyn_model *m, const double *q, const double *u,
                                       int nq, double *pos, double *vel, int nsegment,
                                       dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (!pos || nsegment != m->mm.nseg) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "pos is NULL or nsegment is %d, the model has %d "
                     "segments", nsegment, m->mm.nseg);
  }
  if (u) st = dyn_model_check_q(m, u, nq, err);
  if (st) return st;
  DYN_SHIM_TRY
  auto S = posed_system(m, q, u);
  const dyn_mkin &K = S->kin(S->state, q);
  for (int s = 0; s < nsegment; s++) {
    const dyn_mseg &b = m->mm.seg[s];
    double *c = pos + 3 * s, ch[3];
    dyn_xform_point(&K.X_G[s], b.com, c);  // a kinematic segment's own centre, on its host
    if (!u || !vel) continue;
    const MobilizedBody &mb = S->matter.getMobilizedBody(S->mobod[s]);
    if (b.kinematic) dyn_mkin_host_point(&K, s, c, ch);
    const Vec3 v = mb.findStationVelocityInGround(
        S->state, b.kinematic ? Vec3(ch[0], ch[1], ch[2]) : Vec3(b.com[0], b.com[1], b.com[2]));
    for (int i = 0; i < 3; i++) vel[3 * s + i] = v[i];
    // a kinematic segment also moves within its host
    if (b.kinematic) dyn_mkin_add_local_velocity(&K, s, ch, dyn::state_u(*S, S->state), vel + 3 * s);
  }
  dyn_mmodel_mass_center(&m->mm, pos, u && vel ? vel : nullptr, pos + 3 * nsegment,
                         vel ? vel + 3 * nsegment : nullptr);
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_status dyn_model_calc_muscle_wraps(const dyn_model *m, const double *q, int nq, int im,
                                       int *wrapping, double *tangent, int nwrap,
                                       dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (im < 0 || im >= m->mm.nmuscle || !wrapping || nwrap != m->mm.muscle[im].nwrap) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "bad muscle index %d, NULL output or nwrap %d", im,
                     nwrap);
  }
  DYN_SHIM_TRY
  auto S = posed_system(m, q);
  dyn_path_wrap_tangents(&S->eval_path(S->state, im, q), nwrap, wrapping, tangent);
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

}  // extern "C"
