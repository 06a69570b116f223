/* inverse.c -- dyn_model_calc_inverse_dynamics (dynsim_model.h) and its tools variant
 * dyn_inverse_dynamics_rot (src/tools/tools_internal.h): the argument checks, the loop over
 * frames, the restraint torques and the outputs (torques, segment rotations, joint reactions).
 * The multibody engine computes one frame's residual and the reactions with those torques
 * applied (dyn_model_engine's inverse operations, src/model/handle.h;
 * docs/model.md#where-the-calc-code-lives). */
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "model/handle.h"
#include "sim/sim.h"
#include "tools/tools_internal.h"

dyn_status dyn_inverse_dynamics_rot(const dyn_model *m, const dyn_inverse_def *def, int nframe,
                                    const double *q, const double *u, const double *udot,
                                    int nq, double *tau, double *rot, dyn_reaction *reac_all,
                                    const unsigned char *joint_mask, dyn_error *err) {
  const dyn_inverse_def d = def ? *def : dyn_inverse_def_default();
  dyn_status st = dyn_inverse_check_args(m, &d, nframe, q, u, udot, nq, tau, err);
  if (st != DYN_OK) return st;
  const dyn_model_engine *e = m->engine;
  if (!e || !e->inverse_open) {
    return dyn_error_set(err, DYN_ERR_UNSUPPORTED, NULL, 0, "the model has no dynamics engine");
  }
  /* every joint joint_mask names into reac_all, else (reactions given) reaction_joint's */
  const unsigned char *mask = reac_all ? joint_mask : NULL;
  const int one = !mask && d.reactions && d.reaction_joint >= 0;
  const int nmus = m->mm.nmuscle, nseg = m->mm.nseg, nj = m->mm.njoint;
  const int reac = mask || one;
  double *tau_r = NULL; /* restraint torques (nq), applied as mobility forces */
  double *rf = NULL, *a_com = NULL; /* the engine's part of the reactions (handle.h) */
  dyn_path path;
  memset(&path, 0, sizeof path);
  if ((d.include_restraints && !(tau_r = malloc((size_t)(nq > 0 ? nq : 1) * sizeof *tau_r))) ||
      (reac && (!(rf = calloc((size_t)nj * 6 + 1, sizeof *rf)) ||
                !(a_com = calloc((size_t)nseg * 3 + 1, sizeof *a_com)) ||
                (d.muscle_force_N && dyn_path_init(&path, &m->mm) != DYN_OK)))) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  void *inv = NULL;
  st = e->inverse_open(m, d.include_gravity != 0, reac, &inv, err);
  for (int f = 0; st == DYN_OK && f < nframe; f++) {
    const size_t o = (size_t)f * nq;
    st = dyn_inverse_check_frame(m, f, q + o, u + o, udot + o, err);
    if (st != DYN_OK) break;
    if (tau_r) dyn_mmodel_restraints(&m->mm, q + o, tau_r);
    const double *F = d.muscle_force_N ? d.muscle_force_N + (size_t)f * nmus : NULL;
    const dyn_segment_load *L = d.loads ? d.loads + (size_t)f * d.nload : NULL;
    const dyn_mkin *K = NULL;
    st = e->inverse_frame(inv, q + o, u + o, udot + o, tau_r, F, L, d.nload, tau + o,
                          rot || reac ? &K : NULL, err);
    if (st != DYN_OK) break;
    /* segment orientations at q, the engine poses dyn_model_calc_segment_poses gives */
    for (int is = 0; rot && is < nseg; is++) {
      memcpy(rot + ((size_t)f * nseg + is) * 9, K->X_G[is].R, 9 * sizeof(double));
    }
    if (!reac || (st = e->inverse_reactions(inv, rf, a_com, err)) != DYN_OK) continue;
    /* every joint joint_mask names into reac_all, else reaction_joint's */
    for (int ij = mask ? 0 : d.reaction_joint; ij < (mask ? nj : d.reaction_joint + 1); ij++) {
      if (mask && !mask[ij]) continue;
      dyn_joint_reaction_split(&m->mm, K, q + o, ij, rf + 6 * ij, a_com, F, L, d.nload, &path,
                               mask ? reac_all + (size_t)f * nj + ij : &d.reactions[f], NULL);
    }
  }
  if (inv) e->inverse_close(inv);
done:
  dyn_path_free(&path);
  free(a_com);
  free(rf);
  free(tau_r);
  return st;
}

dyn_status dyn_model_calc_inverse_dynamics(const dyn_model *m, const dyn_inverse_def *def,
                                           int nframe, const double *q, const double *u,
                                           const double *udot, int nq, double *tau,
                                           dyn_error *err) {
  return dyn_inverse_dynamics_rot(m, def, nframe, q, u, udot, nq, tau, NULL, NULL, NULL, err);
}
