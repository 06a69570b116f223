/* reaction.c -- a joint's reaction load in its parent segment's frame and its decomposition by
 * Newton's law on the joint's distal subtree (docs/model.md#reactions):
 *   F_contact + sum_m M_m + sum_b m_b g + F_ext = sum_b m_b a_b   (bodies b distal to the joint)
 * where M_m is the net force muscle m applies to the subtree through the path pieces that
 * cross the joint and F_ext the external loads on distal segments. Hence F_contact = inertial
 * + gravity + external + sum_m muscle_m with inertial = sum m_b a_b, gravity = -sum m_b g,
 * external = -F_ext, muscle_m = -M_m; the resultant joint force (muscles lumped as joint
 * torques, as an inverse-dynamics-only tool reports it) is F_contact + sum_m M_m. The engine
 * gives the joint's reaction and the mass-centre accelerations (c_api/shim/reaction.cpp). */
#include <stdlib.h>

#include "model/handle.h" /* dyn_segment_load_spatial */
#include "model/model.h"

/* out = R^T v: a ground vector in the frame whose orientation in ground is R (sign -1: the
 * negated result, -(R^T v); Simbody's R^T (-v) evaluates the same, signed zeros included) */
static void rot_inverse(const double R[9], const double v[3], double sign, double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = sign * (R[i] * v[0] + R[3 + i] * v[1] + R[6 + i] * v[2]);
}

void dyn_joint_reaction_split(const dyn_mmodel *mm, const dyn_mkin *K, const double *q, int ij,
                              const double *rf, const double *a_com, const double *tension,
                              const dyn_segment_load *loads, int nload, dyn_path *path,
                              dyn_reaction *out, double *muscle_part) {
  const double *R_GP = K->X_G[mm->joint[ij].parent].R;
  const char *in = mm->distal + (size_t)ij * mm->nseg;
  double G[3] = {0, 0, 0}, I[3] = {0, 0, 0}, Msum[3] = {0, 0, 0}, Fext[3] = {0, 0, 0};
  /* gravity and motion of the distal bodies (kinematic segments are lumped in their hosts) */
  for (int s = 0; s < mm->nseg; s++) {
    const dyn_mseg *b = &mm->seg[s];
    if (!in[s] || b->kinematic || b->mass_kg == 0) continue;
    for (int i = 0; i < 3; i++) {
      G[i] += b->mass_kg * mm->gravity[i];
      I[i] += b->mass_kg * a_com[3 * s + i];
    }
  }
  for (int im = 0; im < mm->nmuscle; im++) { /* muscles crossing the joint */
    double Mm[3] = {0, 0, 0};
    const double F = tension ? tension[im] : 0.0;
    if (F != 0) {
      dyn_path_eval(mm, K, im, q, path);
      dyn_path_pull(path, F, in, Mm);
    }
    for (int i = 0; i < 3; i++) Msum[i] += Mm[i];
    if (muscle_part) rot_inverse(R_GP, Mm, -1, muscle_part + 3 * im);
  }
  for (int l = 0; loads && l < nload; l++) { /* external loads on distal segments */
    const dyn_segment_load *L = &loads[l];
    if (L->segment < 0 || L->segment >= mm->nseg || !in[L->segment]) continue;
    double f[3];
    dyn_rot_apply(K->X_G[L->segment].R, L->force_N, f);
    for (int i = 0; i < 3; i++) Fext[i] += f[i];
  }
  const double zero[3] = {0, 0, 0}, *M_G = rf ? rf : zero, *F_G = rf ? rf + 3 : zero;
  double v[3];
  rot_inverse(R_GP, F_G, 1, out->contact_force_N);
  rot_inverse(R_GP, M_G, 1, out->contact_moment_Nm);
  for (int i = 0; i < 3; i++) v[i] = F_G[i] + Msum[i];
  rot_inverse(R_GP, v, 1, out->resultant_force_N);
  rot_inverse(R_GP, G, -1, out->gravity_part_N);
  rot_inverse(R_GP, I, 1, out->inertial_part_N);
  rot_inverse(R_GP, Fext, -1, out->external_part_N);
}

/* out = F shifted from its point by r: the same force, its moment less r x f */
static void shift_force(const double *F, const double r[3], double *out) {
  const double *f = F + 3;
  out[0] = F[0] - (r[1] * f[2] - r[2] * f[1]);
  out[1] = F[1] - (r[2] * f[0] - r[0] * f[2]);
  out[2] = F[2] - (r[0] * f[1] - r[1] * f[0]);
  for (int i = 3; i < 6; i++) out[i] = F[i];
}

void dyn_reactions_free_body(int nb, const int *parent, const double *o, const double *mo,
                             const double *own, double *sum, double *rf) {
  for (int k = 0; k < 6 * nb; k++) sum[k] = 0;
  for (int b = nb - 1; b > 0; b--) { /* a parent's index is below its child's */
    const int p = parent[b];
    double *S = sum + 6 * b, shifted[6];
    for (int i = 0; i < 6; i++) S[i] += own[6 * b + i];
    double r[3]; /* the body's origin -> its parent's */
    for (int i = 0; i < 3; i++) r[i] = o[3 * p + i] - o[3 * b + i];
    shift_force(S, r, shifted);
    for (int i = 0; i < 6; i++) sum[6 * p + i] += shifted[i];
    shift_force(S, mo + 3 * b, rf + 6 * b);
  }
}

/* ---- ground welds (docs/model.md#ground-welds) ---------------------------------------------- */

int dyn_mmodel_ground_welds(const dyn_mmodel *mm, char *welded, dyn_xform *X) {
  int n = 0;
  for (int s = 0; s < mm->nseg; s++) welded[s] = 0;
  for (int ij = 0; ij < mm->njoint; ij++) { /* build order: a parent before its children */
    const dyn_mjoint *J = &mm->joint[ij];
    if (J->kind != DYN_JOINT_WELD || (J->parent != mm->ground && !welded[J->parent])) continue;
    dyn_xform X_PC;
    dyn_chain_transform(&J->chain, NULL, &X_PC);
    if (J->parent == mm->ground) {
      X[J->child] = X_PC;
    } else {
      dyn_xform_compose(&X[J->parent], &X_PC, &X[J->child]);
    }
    welded[J->child] = 1;
    n++;
  }
  return n;
}

/* own[6 s ..] += the spatial force (M about s's origin, f) */
static void add_at(double *own, int s, const double M[3], const double f[3]) {
  for (int i = 0; i < 3; i++) {
    own[6 * s + i] += M[i];
    own[6 * s + 3 + i] += f[i];
  }
}

dyn_status dyn_ground_weld_loads(const dyn_mmodel *mm, const char *welded, const dyn_mkin *K,
                                 const double *q, int gravity, const double *tension,
                                 const dyn_segment_load *loads, int nload, dyn_path *path,
                                 double *own) {
  double M[3], f[3];
  for (int s = 0; s < mm->nseg; s++) {
    if (!welded[s]) continue;
    for (int i = 0; i < 6; i++) own[6 * s + i] = 0;
    if (gravity && dyn_gravity_force(mm, K, s, M, f)) add_at(own, s, M, f);
  }
  dyn_point_force *pf = NULL;
  int cap = 0;
  for (int im = 0; tension && im < mm->nmuscle; im++) {
    if (tension[im] == 0) continue;
    dyn_path_eval(mm, K, im, q, path);
    if (2 * path->n > cap) {
      free(pf);
      cap = 2 * path->n;
      if (!(pf = malloc(sizeof *pf * (size_t)cap))) return DYN_ERR_NOMEM;
    }
    const int n = dyn_path_point_forces(path, K, tension[im], pf);
    for (int k = 0; k < n; k++) {
      if (welded[pf[k].host]) add_at(own, pf[k].host, pf[k].moment, pf[k].f);
    }
  }
  free(pf);
  for (int l = 0; loads && l < nload; l++) {
    const int host = dyn_segment_load_spatial(mm, K, &loads[l], M, f);
    if (host >= 0 && welded[host]) add_at(own, host, M, f);
  }
  return DYN_OK;
}

void dyn_reactions_ground_welds(const dyn_mmodel *mm, const char *welded, const dyn_mkin *K,
                                const double *own, double *rf) {
  for (int ij = 0; ij < mm->njoint; ij++) {
    const int c = mm->joint[ij].child;
    if (!welded[c]) continue;
    const char *in = mm->distal + (size_t)ij * mm->nseg;
    const double *oc = K->X_G[c].p;
    double *R = rf + 6 * ij, shifted[6], r[3];
    for (int i = 0; i < 6; i++) R[i] = 0;
    for (int s = 0; s < mm->nseg; s++) { /* the welded segments' own terms: - applied */
      if (!in[s] || !welded[s]) continue;
      double neg[6];
      for (int i = 0; i < 6; i++) neg[i] = -own[6 * s + i];
      for (int i = 0; i < 3; i++) r[i] = oc[i] - K->X_G[s].p[i];
      shift_force(neg, r, shifted);
      for (int i = 0; i < 6; i++) R[i] += shifted[i];
    }
    for (int jj = 0; jj < mm->njoint; jj++) { /* bodies hanging from welded segments */
      const dyn_mjoint *J = &mm->joint[jj];
      const int h = mm->seg[J->parent].host;
      if (J->kind == DYN_JOINT_KINEMATIC || welded[J->child] || !welded[h] || !in[h]) continue;
      for (int i = 0; i < 3; i++) r[i] = oc[i] - K->X_G[J->child].p[i];
      shift_force(rf + 6 * jj, r, shifted);
      for (int i = 0; i < 6; i++) R[i] += shifted[i];
    }
  }
}
