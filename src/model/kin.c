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

/* twist of kinematic segment s relative to its host per coordinate its joint depends on */
static void kinematic_twists(dyn_mkin *K, const dyn_mmodel *m, int s, const double *q) {
  const dyn_chain *c = &m->joint[m->seg[s].parent_joint].chain;
  const int nq = m->nq;
  memset(K->kw + (size_t)s * nq * 3, 0, (size_t)nq * 3 * sizeof(double));
  memset(K->kv + (size_t)s * nq * 3, 0, (size_t)nq * 3 * sizeof(double));
  for (int j = 0; j < nq; j++) {
    if (!dyn_chain_depends_on(c, j)) continue;
    double col[6], wxp[3];
    dyn_chain_jacobian(c, q, &j, 1, col);  /* in the host frame at the segment origin */
    double *kw = K->kw + ((size_t)s * nq + j) * 3, *kv = K->kv + ((size_t)s * nq + j) * 3;
    cross(col, K->X_HS[s].p, wxp);
    for (int i = 0; i < 3; i++) {
      kw[i] = col[i];
      kv[i] = col[3 + i] - wxp[i];
    }
  }
}

/* ground-frame twist at the ground origin of joint J's H column for coordinate j */
static void joint_twist(const dyn_mkin *K, const dyn_mjoint *J, int j, const double *q,
                        double *tw_w, double *tw_v) {
  const dyn_xform *X_GP = &K->X_G[J->parent];
  const double *pM = K->X_G[J->child].p;
  double w[3], vM[3] = {0, 0, 0}, wxp[3];
  if (J->kind == DYN_JOINT_PIN) {
    dyn_rot_apply(X_GP->R, J->pin_axis, w);  /* a pin's H column: rotation about its axis */
  } else {
    double col[6];
    dyn_chain_jacobian(&J->chain, q, &j, 1, col);  /* in F = parent frame, at M's origin */
    dyn_rot_apply(X_GP->R, col, w);
    dyn_rot_apply(X_GP->R, col + 3, vM);
  }
  cross(w, pM, wxp);
  for (int i = 0; i < 3; i++) {
    tw_w[i] = w[i];
    tw_v[i] = vM[i] - wxp[i];
  }
}

/* ground-frame twist of coordinate j at the ground origin, through the joint owning it */
static void coordinate_twist(dyn_mkin *K, const dyn_mmodel *m, int j, const double *q) {
  joint_twist(K, &m->joint[m->q[j].joint], j, q, K->tw_w + 3 * j, K->tw_v + 3 * j);
}

int dyn_mkin_holds(const dyn_mkin *K, const dyn_mmodel *m, const double *q) {
  return K->valid && (m->nq == 0 || memcmp(K->q, q, (size_t)m->nq * sizeof *q) == 0);
}

void dyn_mkin_eval(dyn_mkin *K, const dyn_mmodel *m, const double *q, const dyn_xform *X_body) {
  const int nq = m->nq;
  if (dyn_mkin_holds(K, m, q)) return;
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
    dyn_chain_transform(&J->chain, q, &X_FM);
    dyn_xform_compose(&K->X_G[J->parent], &X_FM, &K->X_G[J->child]);
    if (J->kind == DYN_JOINT_KINEMATIC) {
      K->X_GH[J->child] = K->X_GH[J->parent];
      K->X_HS[J->child] = X_FM;
      kinematic_twists(K, m, J->child, q);
    } else {
      K->X_GH[J->child] = K->X_G[J->child];
    }
  }
  for (int j = 0; j < nq; j++) coordinate_twist(K, m, j, q);
  for (int ij = 0; m->nshadow > 0 && ij < m->njoint; ij++) {  /* coupled mobilities */
    const dyn_mjoint *J = &m->joint[ij];
    for (int k = 0; k < J->nshadow; k++) {
      const size_t o = ((size_t)ij * 6 + k) * 3;
      joint_twist(K, J, J->shadow[k], q, K->sw_w + o, K->sw_v + o);
    }
  }
  K->valid = 1;
}
