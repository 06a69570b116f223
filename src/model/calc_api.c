/* calc_api.c -- the model-level calc functions of the C API (dynsim_model.h): muscle lengths
 * and moment arms, segment poses, path points, wrap tangents, energies and mass centres at one
 * state. Argument checks, loops and output assembly are here; the multibody engine only poses
 * a system and answers kinetic energy and station velocities (dyn_model_engine, handle.h;
 * c_api/shim/model.cpp over Simbody). Each call poses its own system, so these functions are
 * thread-safe on a const model. */
#include <string.h>

#include "common/dyn_internal.h"
#include "model/handle.h"

/* One call's posed system: the engine's pose and kinematics, and a path buffer. */
typedef struct posed {
  const dyn_model_engine *e;
  void *pose;
  const dyn_mkin *K;
  dyn_path pe;
} posed;

static void unpose(posed *P) {
  dyn_path_free(&P->pe);
  if (P->pose) P->e->release(P->pose);
}

/* pose m's engine at q (u Nullable); with_path: also a path buffer. Paths and poses use the
 * engine's body poses, as a sim does. unpose after success and failure alike. */
static dyn_status pose(posed *P, const dyn_model *m, const double *q, const double *u,
                       int with_path, dyn_error *err) {
  memset(P, 0, sizeof *P);
  P->e = m->engine;
  if (!P->e) {
    return dyn_error_set(err, DYN_ERR_UNSUPPORTED, NULL, 0, "the model has no dynamics engine");
  }
  if (with_path && dyn_path_init(&P->pe, &m->mm) != DYN_OK) {
    return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  }
  return P->e->pose(m, q, u, &P->pose, &P->K, err);
}

static const dyn_path *path(posed *P, const dyn_model *m, int im, const double *q) {
  dyn_path_eval(&m->mm, P->K, im, q, &P->pe);
  return &P->pe;
}

dyn_status dyn_model_calc_muscle_geometry(const dyn_model *m, const double *q, int nq,
                                          double *lmt, int nmuscle, double *r, dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (nmuscle != m->mm.nmuscle || (!lmt && nmuscle > 0)) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "nmuscle is %d, the model has %d muscles",
                         nmuscle, m->mm.nmuscle);
  }
  posed P;
  st = pose(&P, m, q, NULL, 1, err);
  for (int im = 0; st == DYN_OK && im < nmuscle; im++) {
    const dyn_path *pe = path(&P, m, im, q);
    lmt[im] = pe->length;
    if (r) dyn_path_moment_arms(&m->mm, P.K, pe, r + (size_t)im * nq);
  }
  unpose(&P);
  return st;
}

dyn_status dyn_model_calc_segment_poses(const dyn_model *m, const double *q, int nq, double *pos,
                                        double *rot, int nsegment, dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (nsegment != m->mm.nseg) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "nsegment is %d, the model has %d segments", nsegment, m->mm.nseg);
  }
  posed P;
  st = pose(&P, m, q, NULL, 0, err);
  for (int is = 0; st == DYN_OK && is < nsegment; is++) {
    if (pos) memcpy(pos + 3 * is, P.K->X_G[is].p, 3 * sizeof(double));
    if (rot) memcpy(rot + 9 * is, P.K->X_G[is].R, 9 * sizeof(double));
  }
  unpose(&P);
  return st;
}

dyn_status dyn_model_calc_muscle_path(const dyn_model *m, const double *q, int nq, int im,
                                      double *pts, int max_points, int *npoint, dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (im < 0 || im >= m->mm.nmuscle || !pts || !npoint) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "bad muscle index %d or NULL output",
                         im);
  }
  posed P;
  st = pose(&P, m, q, NULL, 1, err);
  if (st == DYN_OK) {
    const dyn_path *pe = path(&P, m, im, q);
    if (pe->n > max_points) {
      st = dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "muscle %s has %d active points, buffer holds %d",
                         m->mm.muscle[im].name, pe->n, max_points);
    } else {
      memcpy(pts, pe->pts_G, 3 * (size_t)pe->n * sizeof(double));
      *npoint = pe->n;
    }
  }
  unpose(&P);
  return st;
}

dyn_status dyn_model_calc_energy(const dyn_model *m, const double *q, const double *u, int nq,
                                 double energy[4], dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (!u || !energy) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "u or energy is NULL");
  st = dyn_model_check_q(m, u, nq, err);
  if (st) return st;
  posed P;
  st = pose(&P, m, q, u, 0, err);
  if (st == DYN_OK) st = P.e->kinetic_energy(P.pose, &energy[0], err);
  if (st == DYN_OK) {
    energy[1] = dyn_mmodel_gravity_potential(&m->mm, P.K);
    if (dyn_mmodel_restraint_potential(&m->mm, q, &energy[2]) != DYN_OK) {
      st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    }
    energy[3] = energy[0] + energy[1] + energy[2];
  }
  unpose(&P);
  return st;
}

/* the velocity in ground (3) of segment s's mass centre c (ground) at the posed speeds u: its
 * host body's station velocity, plus for a kinematic segment its motion within the host */
static dyn_status mass_center_velocity(posed *P, const dyn_model *m, int s, const double c[3],
                                       const double *u, double v[3], dyn_error *err) {
  const dyn_mseg *b = &m->mm.seg[s];
  if (!b->kinematic) return P->e->station_velocity(P->pose, s, b->com, v, err);
  double ch[3];
  dyn_mkin_host_point(P->K, s, c, ch);
  dyn_status st = P->e->station_velocity(P->pose, s, ch, v, err);
  if (st == DYN_OK) dyn_mkin_add_local_velocity(P->K, s, ch, u, v);
  return st;
}

dyn_status dyn_model_calc_mass_centers(const dyn_model *m, const double *q, const double *u,
                                       int nq, double *pos, double *vel, int nsegment,
                                       dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (!pos || nsegment != m->mm.nseg) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "pos is NULL or nsegment is %d, the model has %d segments", nsegment,
                         m->mm.nseg);
  }
  if (u) st = dyn_model_check_q(m, u, nq, err);
  if (st) return st;
  posed P;
  st = pose(&P, m, q, u, 0, err);
  for (int s = 0; st == DYN_OK && s < nsegment; s++) {
    double *c = pos + 3 * s;
    dyn_xform_point(&P.K->X_G[s], m->mm.seg[s].com, c);  /* a kinematic one's on its host */
    if (u && vel) st = mass_center_velocity(&P, m, s, c, u, vel + 3 * s, err);
  }
  if (st == DYN_OK) {
    dyn_mmodel_mass_center(&m->mm, pos, u && vel ? vel : NULL, pos + 3 * nsegment,
                           vel ? vel + 3 * nsegment : NULL);
  }
  unpose(&P);
  return st;
}

dyn_status dyn_model_calc_muscle_wraps(const dyn_model *m, const double *q, int nq, int im,
                                       int *wrapping, double *tangent, int nwrap,
                                       dyn_error *err) {
  dyn_status st = dyn_model_check_q(m, q, nq, err);
  if (st) return st;
  if (im < 0 || im >= m->mm.nmuscle || !wrapping || nwrap != m->mm.muscle[im].nwrap) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "bad muscle index %d, NULL output or nwrap %d", im, nwrap);
  }
  posed P;
  st = pose(&P, m, q, NULL, 1, err);
  if (st == DYN_OK) dyn_path_wrap_tangents(path(&P, m, im, q), nwrap, wrapping, tangent);
  unpose(&P);
  return st;
}
