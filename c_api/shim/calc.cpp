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

dyn_status dyn_model_calc_energy(const dyn_model *m, const double *q, const double *u, int nq,
                                 double energy[4], dyn_error *err) {
  dyn_status st = check_q(m, q, nq, err);
  if (st) return st;
  if (!u || !energy) return dyn::fail(err, DYN_ERR_BAD_ARG, "u or energy is NULL");
  st = check_q(m, u, nq, err);
  if (st) return st;
  DYN_SHIM_TRY
  auto S = posed_system(m, q);
  dyn::set_state_u(*S, u);
  S->sys.realize(S->state, Stage::Velocity);
  const dyn_mmodel *mm = &m->mm;
  energy[0] = S->matter.calcKineticEnergy(S->state);
  double pg = 0;
  const dyn_mkin &K = S->kin(S->state, q);
  for (int s = 0; s < mm->nseg; s++) {
    const dyn_mseg &b = mm->seg[s];
    if (b.kinematic || b.mass_kg == 0) continue;  // kinematic segments are massless
    double c[3];
    dyn_xform_point(&K.X_G[s], b.com, c);
    for (int i = 0; i < 3; i++) pg -= b.mass_kg * mm->gravity[i] * c[i];
  }
  energy[1] = pg;
  // restraint potential: -int_{q_def}^{q} tau_r ds per coordinate along the straight line from
  // the defaults (each restraint depends on its own coordinate only); 5-point Gauss-Legendre
  // on 64 panels (the restraint functions are cubic pieces: well below 1e-12 relative)
  static const double xg[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                               0.5384693101056831, 0.9061798459386640};
  static const double wg[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                               0.4786286704993665, 0.2369268850561891};
  std::vector<double> qt(nq + 1), tau(nq + 1);
  double pr = 0;
  const int npanel = 64;
  for (int p = 0; p < npanel; p++) {
    for (int g = 0; g < 5; g++) {
      const double t = (p + 0.5 + 0.5 * xg[g]) / npanel;
      for (int i = 0; i < nq; i++) qt[i] = mm->q[i].default_value + t * (q[i] - mm->q[i].default_value);
      dyn_mmodel_restraints(mm, qt.data(), tau.data());
      for (int i = 0; i < nq; i++) {
        pr -= tau[i] * (q[i] - mm->q[i].default_value) * 0.5 * wg[g] / npanel;
      }
    }
  }
  energy[2] = pr;
  energy[3] = energy[0] + energy[1] + energy[2];
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_status dyn_model_calc_mass_centers(const dyn_model *m, const double *q, const double *u,
                                       int nq, double *pos, double *vel, int nsegment,
                                       dyn_error *err) {
  dyn_status st = check_q(m, q, nq, err);
  if (st) return st;
  if (!pos || nsegment != m->mm.nseg) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "pos is NULL or nsegment is %d, the model has %d "
                     "segments", nsegment, m->mm.nseg);
  }
  if (u) st = check_q(m, u, nq, err);
  if (st) return st;
  DYN_SHIM_TRY
  auto S = posed_system(m, q);
  if (u) {
    dyn::set_state_u(*S, u);
    S->sys.realize(S->state, Stage::Velocity);
  }
  const dyn_mmodel *mm = &m->mm;
  const dyn_mkin &K = S->kin(S->state, q);
  Vec3 P(0), V(0);
  double mt = 0;
  for (int s = 0; s < mm->nseg; s++) {
    const dyn_mseg &b = mm->seg[s];
    const dyn_xform &X = K.X_G[s];
    // a kinematic segment's own mass centre, carried by its host (massless: weight 0)
    double c[3];
    dyn_xform_point(&X, b.com, c);
    for (int i = 0; i < 3; i++) pos[3 * s + i] = c[i];
    Vec3 v(0);
    if (u && vel) {
      const MobilizedBody &mb = S->matter.getMobilizedBody(S->mobod[s]);
      if (b.kinematic) {
        // moves with its host plus its own motion within it: the host's station velocity of
        // the point, plus sum_j (dP/dq_j within the host) u_j
        const dyn_xform &XH = K.X_GH[s];
        double ch[3], rel[3], dl[3];
        const double *uu = dyn::state_u(*S, S->state);
        for (int i = 0; i < 3; i++) rel[i] = c[i] - XH.p[i];
        // host-frame coordinates of the point: R_GH^T (c - o_H)
        for (int i = 0; i < 3; i++) {
          ch[i] = XH.R[i] * rel[0] + XH.R[3 + i] * rel[1] + XH.R[6 + i] * rel[2];
        }
        v = mb.findStationVelocityInGround(S->state, Vec3(ch[0], ch[1], ch[2]));
        for (int j = 0; j < nq; j++) {
          const double *kw = K.kw + ((size_t)s * nq + j) * 3, *kv = K.kv + ((size_t)s * nq + j) * 3;
          const double d[3] = {kw[1] * ch[2] - kw[2] * ch[1] + kv[0],
                               kw[2] * ch[0] - kw[0] * ch[2] + kv[1],
                               kw[0] * ch[1] - kw[1] * ch[0] + kv[2]};
          dyn_rot_apply(XH.R, d, dl);
          for (int i = 0; i < 3; i++) v[i] += dl[i] * uu[j];
        }
      } else {
        v = mb.findStationVelocityInGround(S->state, Vec3(b.com[0], b.com[1], b.com[2]));
      }
      for (int i = 0; i < 3; i++) vel[3 * s + i] = v[i];
    }
    if (b.mass_kg > 0) {
      P += b.mass_kg * Vec3(c[0], c[1], c[2]);
      V += b.mass_kg * v;
      mt += b.mass_kg;
    }
  }
  for (int i = 0; i < 3; i++) {
    pos[3 * nsegment + i] = mt > 0 ? P[i] / mt : 0.0;
    if (u && vel) vel[3 * nsegment + i] = mt > 0 ? V[i] / mt : 0.0;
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
