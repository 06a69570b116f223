/* kin.c -- one kinematics evaluation per q: every segment pose (joint chains composed from
 * the ground out, parents first), the motion of kinematic segments within their hosts, and
 * the coordinate twists in ground used by the moment arms. */
#include <stdlib.h>
#include <string.h>

#include "model/model.h"

dyn_status dyn_mkin_init(dyn_mkin *K, const dyn_mmodel *m) {
  memset(K, 0, sizeof *K);
  const size_t nq = (size_t)m->nq, ns = (size_t)m->nseg;
  K->nq = m->nq;
  K->nseg = m->nseg;
  K->q = calloc(nq + 1, sizeof *K->q);
  K->X_G = calloc(ns, sizeof *K->X_G);
  K->X_GH = calloc(ns, sizeof *K->X_GH);
  K->X_HS = calloc(ns, sizeof *K->X_HS);
  K->kw = calloc(ns * nq * 3 + 1, sizeof *K->kw);
  K->kv = calloc(ns * nq * 3 + 1, sizeof *K->kv);
  K->tw_w = calloc(nq * 3 + 1, sizeof *K->tw_w);
  K->tw_v = calloc(nq * 3 + 1, sizeof *K->tw_v);
  const size_t nsw = m->nshadow > 0 ? (size_t)m->njoint * 18 : 1;
  K->sw_w = calloc(nsw, sizeof *K->sw_w);
  K->sw_v = calloc(nsw, sizeof *K->sw_v);
  if (!K->q || !K->X_G || !K->X_GH || !K->X_HS || !K->kw || !K->kv || !K->tw_w || !K->tw_v ||
      !K->sw_w || !K->sw_v) {
    dyn_mkin_free(K);
    return DYN_ERR_NOMEM;
  }
  return DYN_OK;
}

void dyn_mkin_free(dyn_mkin *K) {
  if (!K) return;
  free(K->q);
  free(K->X_G);
  free(K->X_GH);
  free(K->X_HS);
  free(K->kw);
  free(K->kv);
  free(K->tw_w);
  free(K->tw_v);
  free(K->sw_w);
  free(K->sw_v);
  memset(K, 0, sizeof *K);
}

static void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

/* twist of kinematic segment s relative to its host per coordinate its joint depends on, from
 * the joint's H columns cols (6 per coordinate js[0..n-1], host frame at the segment origin) */
static void kinematic_twists(dyn_mkin *K, const dyn_mmodel *m, int s, const int *js, int n,
                             const double *cols) {
  const int nq = m->nq;
  memset(K->kw + (size_t)s * nq * 3, 0, (size_t)nq * 3 * sizeof(double));
  memset(K->kv + (size_t)s * nq * 3, 0, (size_t)nq * 3 * sizeof(double));
  for (int t = 0; t < n; t++) {
    const int j = js[t];
    const double *col = cols + 6 * t;
    double wxp[3];
    double *kw = K->kw + ((size_t)s * nq + j) * 3, *kv = K->kv + ((size_t)s * nq + j) * 3;
    cross(col, K->X_HS[s].p, wxp);
    for (int i = 0; i < 3; i++) {
      kw[i] = col[i];
      kv[i] = col[3 + i] - wxp[i];
    }
  }
}

/* ground-frame twist at the ground origin of joint J's H column col (6, in F at M's origin;
 * NULL for a pin: rotation about its axis) */
static void joint_twist_col(const dyn_mkin *K, const dyn_mjoint *J, const double *col,
                            double *tw_w, double *tw_v) {
  const dyn_xform *X_GP = &K->X_G[J->parent];
  const double *pM = K->X_G[J->child].p;
  double w[3], vM[3] = {0, 0, 0}, wxp[3];
  if (!col) {
    dyn_rot_apply(X_GP->R, J->pin_axis, w);  /* a pin's H column: rotation about its axis */
  } else {
    dyn_rot_apply(X_GP->R, col, w);
    dyn_rot_apply(X_GP->R, col + 3, vM);
  }
  cross(w, pM, wxp);
  for (int i = 0; i < 3; i++) {
    tw_w[i] = w[i];
    tw_v[i] = vM[i] - wxp[i];
  }
}

/* the same for coordinate j of joint J, its own column from a walk of J's chain */
static void joint_twist(const dyn_mkin *K, const dyn_mjoint *J, int j, const double *q,
                        double *tw_w, double *tw_v) {
  double col[6];
  if (J->kind != DYN_JOINT_PIN) dyn_chain_jacobian(&J->chain, q, &j, 1, col);
  joint_twist_col(K, J, J->kind == DYN_JOINT_PIN ? NULL : col, tw_w, tw_v);
}

/* ground-frame twists of every coordinate joint ij owns, its columns from one walk */
static void owned_twists(dyn_mkin *K, const dyn_mmodel *m, int ij, const double *q) {
  const dyn_mjoint *J = &m->joint[ij];
  double cols[6 * 6];
  if (J->nq == 0) return;
  if (J->kind != DYN_JOINT_PIN) dyn_chain_jacobian(&J->chain, q, J->q, J->nq, cols);
  for (int k = 0; k < J->nq; k++) {
    const int j = J->q[k];
    joint_twist_col(K, J, J->kind == DYN_JOINT_PIN ? NULL : cols + 6 * k, K->tw_w + 3 * j,
                    K->tw_v + 3 * j);
  }
}

int dyn_mkin_holds(const dyn_mkin *K, const dyn_mmodel *m, const double *q) {
  return K->valid && (m->nq == 0 || memcmp(K->q, q, (size_t)m->nq * sizeof *q) == 0);
}

/* every segment's pose (X_G, X_GH, X_HS) at q; with twists, also each kinematic segment's
 * twists in its host from the same walk of its chain */
static void poses(dyn_mkin *K, const dyn_mmodel *m, const double *q, const dyn_xform *X_body,
                  int twists) {
  const int nq = m->nq;
  if (nq > 0) memcpy(K->q, q, (size_t)nq * sizeof *q);
  for (int s = 0; s < m->nseg; s++) {
    dyn_xform_identity(&K->X_HS[s]);
    if (X_body && !m->seg[s].kinematic) {
      K->X_G[s] = X_body[s];
    } else {
      dyn_xform_identity(&K->X_G[s]);
    }
    K->X_GH[s] = K->X_G[s];
  }
  for (int ij = 0; ij < m->njoint; ij++) {  /* build order: parents first */
    const dyn_mjoint *J = &m->joint[ij];
    dyn_xform X_FM;
    if (X_body && J->kind != DYN_JOINT_KINEMATIC) continue;
    if (J->kind == DYN_JOINT_KINEMATIC && twists) {
      /* its pose and its H columns for the coordinates it depends on, from one walk */
      int js[6], n = 0;
      double cols[6 * 6];
      for (int j = 0; j < nq && n < 6; j++) {
        if (dyn_chain_depends_on(&J->chain, j)) js[n++] = j;
      }
      dyn_chain_transform_jacobian(&J->chain, q, js, n, &X_FM, cols);
      dyn_xform_compose(&K->X_G[J->parent], &X_FM, &K->X_G[J->child]);
      K->X_GH[J->child] = K->X_GH[J->parent];
      K->X_HS[J->child] = X_FM;
      kinematic_twists(K, m, J->child, js, n, cols);
    } else {
      dyn_chain_transform(&J->chain, q, &X_FM);
      dyn_xform_compose(&K->X_G[J->parent], &X_FM, &K->X_G[J->child]);
      if (J->kind == DYN_JOINT_KINEMATIC) {
        K->X_GH[J->child] = K->X_GH[J->parent];
        K->X_HS[J->child] = X_FM;
      } else {
        K->X_GH[J->child] = K->X_G[J->child];
      }
    }
  }
}

void dyn_mkin_eval_poses(dyn_mkin *K, const dyn_mmodel *m, const double *q,
                         const dyn_xform *X_body) {
  K->valid = 0;
  poses(K, m, q, X_body, 0);
}

void dyn_mkin_eval(dyn_mkin *K, const dyn_mmodel *m, const double *q, const dyn_xform *X_body) {
  if (dyn_mkin_holds(K, m, q)) return;
  poses(K, m, q, X_body, 1);
  for (int ij = 0; ij < m->njoint; ij++) owned_twists(K, m, ij, q);
  for (int ij = 0; m->nshadow > 0 && ij < m->njoint; ij++) {  /* coupled mobilities */
    const dyn_mjoint *J = &m->joint[ij];
    for (int k = 0; k < J->nshadow; k++) {
      const size_t o = ((size_t)ij * 6 + k) * 3;
      joint_twist(K, J, J->shadow[k], q, K->sw_w + o, K->sw_v + o);
    }
  }
  K->valid = 1;
}
