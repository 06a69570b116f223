// calc.cpp -- model-level geometry of the C API (muscle lengths and moment arms, segment poses,
// path points) through src/model on a posed system. Each call builds its own Simbody system,
// so these functions are thread-safe on a const model.
#include <cmath>
#include <cstring>

#include "internal.hpp"

using namespace SimTK;

namespace {

dyn_status check_q(const dyn_model *m, const double *q, int nq, dyn_error *err) {
  if (!m || !q) return dyn::fail(err, DYN_ERR_BAD_ARG, "model or q is NULL");
  if (nq != m->mm.nq) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "nq is %d, the model has %d coordinates", nq, m->mm.nq);
  }
  for (int i = 0; i < nq; i++) {
    if (!std::isfinite(q[i])) {
      return dyn::fail(err, DYN_ERR_BAD_ARG, "q[%d] (%s) is not finite", i, m->mm.q[i].name);
    }
  }
  return DYN_OK;
}

// a system posed at q: paths and poses use the engine's body poses, exactly as a sim does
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
  dyn_status st = check_q(m, q, nq, err);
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
  dyn_status st = check_q(m, q, nq, err);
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

const char *dyn_model_muscle_wrap_name(const dyn_model *m, int im, int k) {
  if (!m || im < 0 || im >= m->mm.nmuscle) return NULL;
  const dyn_mmuscle &M = m->mm.muscle[im];
  if (k < 0 || k >= M.nwrap) return NULL;
  return m->mm.wrap[M.wraps[k].iw].name;
}

dyn_status dyn_model_calc_muscle_wraps(const dyn_model *m, const double *q, int nq, int im,
                                       int *wrapping, double *tangent, int nwrap,
                                       dyn_error *err) {
  dyn_status st = check_q(m, q, nq, err);
  if (st) return st;
  if (im < 0 || im >= m->mm.nmuscle || !wrapping || nwrap != m->mm.muscle[im].nwrap) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "bad muscle index %d, NULL output or nwrap %d", im,
                     nwrap);
  }
  DYN_SHIM_TRY
  auto S = posed_system(m, q);
  const dyn_path &pe = S->eval_path(S->state, im, q);
  for (int k = 0; k < nwrap; k++) {
    wrapping[k] = 0;
    for (int c = 0; tangent && c < 6; c++) tangent[6 * k + c] = NAN;
  }
  for (int i = 0; i + 1 < pe.n; i++) {
    const int k = pe.wrapuse[i];
    if (k < 0 || k >= nwrap || pe.wrapuse[i + 1] != k) continue;
    wrapping[k] = 1;
    if (tangent) memcpy(tangent + 6 * k, pe.pts_G + 3 * i, 6 * sizeof(double));
    i++;
  }
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_inverse_def dyn_inverse_def_default(void) {
  dyn_inverse_def d;
  memset(&d, 0, sizeof d);
  d.include_gravity = 1;
  d.include_restraints = 1;
  d.reaction_joint = -1;
  d.internal_magic = 0x1d5e;
  return d;
}

}  // extern "C"
