/* path.c -- muscle path geometry (docs/formats.md#msl-path-points): active points (conditional
 * ranges), moving points, kinematic-segment points, length, moment arms r = -dL/dq, and the
 * generalized forces of the points' motion relative to their bodies. Inputs: one dyn_mkin
 * evaluation. Wrap objects add tangent points and surface arcs (wrap.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/model.h"

dyn_status dyn_path_init(dyn_path *pe, const dyn_mmodel *m) {
  memset(pe, 0, sizeof *pe);
  const size_t np = (size_t)m->max_points + 1, nq = (size_t)m->nq;
  pe->nq = m->nq;
  pe->pts_G = calloc(np * 3, sizeof *pe->pts_G);
  pe->pts_host = calloc(np * 3, sizeof *pe->pts_host);
  pe->host = calloc(np, sizeof *pe->host);
  pe->index = calloc(np, sizeof *pe->index);
  pe->dlocal = calloc(np * nq * 3 + 1, sizeof *pe->dlocal);
  pe->dp = calloc(nq * 3 + 1, sizeof *pe->dp);
  pe->wrapuse = calloc(np, sizeof *pe->wrapuse);
  pe->arc = calloc(np, sizeof *pe->arc);
  pe->local = calloc(np, sizeof *pe->local);
  pe->segq = calloc((size_t)m->nseg * nq + 1, sizeof *pe->segq);
  pe->nsegq = calloc((size_t)m->nseg + 1, sizeof *pe->nsegq);
  if (!pe->pts_G || !pe->pts_host || !pe->host || !pe->index || !pe->dlocal || !pe->dp ||
      !pe->wrapuse || !pe->arc || !pe->local || !pe->segq || !pe->nsegq) {
    dyn_path_free(pe);
    return DYN_ERR_NOMEM;
  }
  for (int s = 0; s < m->nseg; s++) {
    for (int j = 0; j < m->nq; j++) {
      if (m->distal[(size_t)m->q[j].joint * m->nseg + s]) pe->segq[(size_t)s * nq + pe->nsegq[s]++] = j;
    }
  }
  return DYN_OK;
}

void dyn_path_free(dyn_path *pe) {
  if (!pe) return;
  free(pe->pts_G);
  free(pe->pts_host);
  free(pe->host);
  free(pe->index);
  free(pe->dlocal);
  free(pe->dp);
  free(pe->wrapuse);
  free(pe->arc);
  free(pe->local);
  free(pe->segq);
  free(pe->nsegq);
  memset(pe, 0, sizeof *pe);
}

int dyn_point_active(const dyn_mpoint *P, const double *q) {
  for (int i = 0; i < P->nrange; i++) {
    const dyn_mrange *r = &P->ranges[i];
    if (q[r->iq] < r->lo_si || q[r->iq] > r->hi_si) return 0;
  }
  return 1;
}

static void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

/* coordinates of point P in its segment, with d/dq into pe->dp; returns 1 if it moves */
static int point_coordinates(const dyn_mmodel *m, const dyn_mpoint *P, const double *q,
                             double p[3], double *dp) {
  const int moving = P->moving[0] || P->moving[1] || P->moving[2];
  memcpy(p, P->p, 3 * sizeof(double));
  if (moving) memset(dp, 0, (size_t)m->nq * 3 * sizeof(double));
  for (int c = 0; c < 3; c++) {
    if (!P->moving[c]) continue;
    const int iq = P->moving_iq[c];
    const double sc = m->q[iq].user_per_si;
    double d1 = 0;
    p[c] = dyn_function_eval(P->moving[c], q[iq] * sc, &d1, NULL);
    dp[3 * iq + c] = d1 * sc;
  }
  return moving;
}

void dyn_path_eval(const dyn_mmodel *m, const dyn_mkin *K, int im, const double *q,
                   dyn_path *pe) {
  const dyn_mmuscle *M = &m->muscle[im];
  const int nq = m->nq;
  pe->n = 0;
  pe->im = im;
  pe->coord = M->coord;
  pe->ncoord = M->coord ? M->ncoord : nq;
  pe->length = 0;
  for (int i = 0; i < M->npoint; i++) {
    const dyn_mpoint *P = &M->points[i];
    if (!dyn_point_active(P, q)) continue;
    const int s = P->segment, kin = m->seg[s].kinematic, k = pe->n;
    double p[3], ph[3], *pG = pe->pts_G + 3 * k;
    const int moving = point_coordinates(m, P, q, p, pe->dp);
    if (kin) {
      dyn_xform_point(&K->X_HS[s], p, ph);  /* in the host body frame */
    } else {
      memcpy(ph, p, sizeof ph);
    }
    dyn_xform_point(&K->X_GH[s], ph, pG);
    if (k > 0) {
      const double *a = pG - 3;
      pe->length += sqrt((pG[0] - a[0]) * (pG[0] - a[0]) + (pG[1] - a[1]) * (pG[1] - a[1]) +
                         (pG[2] - a[2]) * (pG[2] - a[2]));
    }
    memcpy(pe->pts_host + 3 * k, ph, sizeof ph);
    pe->host[k] = P->host;
    pe->index[k] = i;
    pe->wrapuse[k] = -1;
    pe->arc[k] = 0;
    /* motion of the point relative to its host body per unit dq_j, in ground (none for a
     * fixed point on a body: local 0, its dlocal row is not read) */
    pe->local[k] = moving || kin;
    for (int t = 0; t < pe->ncoord && (moving || kin); t++) {
      const int j = pe->coord ? pe->coord[t] : t;
      double d[3] = {0, 0, 0};
      if (moving) memcpy(d, pe->dp + 3 * j, sizeof d);
      if (kin) {
        double Rd[3], wxp[3];
        const double *kw = K->kw + ((size_t)s * nq + j) * 3, *kv = K->kv + ((size_t)s * nq + j) * 3;
        dyn_rot_apply(K->X_HS[s].R, d, Rd);
        cross(kw, ph, wxp);
        for (int c = 0; c < 3; c++) d[c] = Rd[c] + wxp[c] + kv[c];
      }
      dyn_rot_apply(K->X_GH[s].R, d, pe->dlocal + ((size_t)k * nq + j) * 3);
    }
    pe->n++;
  }
  if (M->nwrap > 0) dyn_wrap_path(m, K, im, pe);
}

static void add_unit(double *g, const double *from, const double *to, double sign) {
  double e[3] = {to[0] - from[0], to[1] - from[1], to[2] - from[2]};
  const double n = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  for (int i = 0; i < 3; i++) g[i] += sign * (e[i] / n);
}

void dyn_path_gradient(const dyn_path *pe, int k, double g[3]) {
  g[0] = g[1] = g[2] = 0;
  /* an arc piece lies on one body: its length does not change with that body's motion */
  if (k > 0 && !(pe->arc[k - 1] > 0)) add_unit(g, pe->pts_G + 3 * (k - 1), pe->pts_G + 3 * k, 1.0);
  if (k + 1 < pe->n && !(pe->arc[k] > 0)) {
    add_unit(g, pe->pts_G + 3 * k, pe->pts_G + 3 * (k + 1), -1.0);
  }
}

void dyn_path_moment_arms(const dyn_mmodel *m, const dyn_mkin *K, const dyn_path *pe,
                          double *r) {
  const int nq = m->nq;
  const int *cs = pe->coord, nc = pe->ncoord;
  for (int j = 0; j < nq; j++) r[j] = 0;
  /* dL/dq_j = sum_k g_k . dP_k/dq_j, dP/dq = motion of the host body (twist) + motion
   * within it (moving points, kinematic segments) */
  for (int k = 0; k < pe->n; k++) {
    double g[3];
    const double *P = pe->pts_G + 3 * k;
    dyn_path_gradient(pe, k, g);
    if (!pe->local[k]) {
      /* a fixed point on its body moves only with the coordinates its body is distal to; the
       * others would subtract g . 0 = +-0, which leaves r as it is (r is never -0), so
       * skipping them is exact; dP starts at +0 as the general loop's zero row does */
      const int h = pe->host[k], *js = pe->segq + (size_t)h * nq;
      for (int t = 0; t < pe->nsegq[h]; t++) {
        const int j = js[t];
        double dP[3] = {0.0, 0.0, 0.0}, wxp[3];
        cross(K->tw_w + 3 * j, P, wxp);
        for (int i = 0; i < 3; i++) dP[i] += wxp[i] + K->tw_v[3 * j + i];
        r[j] -= g[0] * dP[0] + g[1] * dP[1] + g[2] * dP[2];
      }
    }
    /* a point moving on its body: only the muscle's coordinates move it, the others would
     * subtract g . 0 as above */
    for (int t = 0; pe->local[k] && t < nc; t++) {
      const int j = cs ? cs[t] : t;
      double dP[3];
      memcpy(dP, pe->dlocal + ((size_t)k * nq + j) * 3, sizeof dP);
      if (m->distal[(size_t)m->q[j].joint * m->nseg + pe->host[k]]) {
        double wxp[3];
        cross(K->tw_w + 3 * j, P, wxp);
        for (int i = 0; i < 3; i++) dP[i] += wxp[i] + K->tw_v[3 * j + i];
      }
      r[j] -= g[0] * dP[0] + g[1] * dP[1] + g[2] * dP[2];
    }
    /* coupled mobilities: a coordinate also turns the joints it drives without owning them */
    for (int ij = 0; m->nshadow > 0 && ij < m->njoint; ij++) {
      const dyn_mjoint *J = &m->joint[ij];
      if (J->nshadow == 0 || !m->distal[(size_t)ij * m->nseg + pe->host[k]]) continue;
      for (int s = 0; s < J->nshadow; s++) {
        const size_t o = ((size_t)ij * 6 + s) * 3;
        double dP[3];
        cross(K->sw_w + o, P, dP);
        for (int i = 0; i < 3; i++) dP[i] += K->sw_v[o + i];
        r[J->shadow[s]] -= g[0] * dP[0] + g[1] * dP[1] + g[2] * dP[2];
      }
    }
  }
}

void dyn_path_local_forces(const dyn_path *pe, double F, double *tau) {
  const int nq = pe->nq;
  /* outside the coordinate list (ascending) every row is zero: corr stays +0 there, as the
   * full loop left it (corr - F g . 0 = corr, corr is never -0) */
  for (int j = 0, t = 0; j < nq; j++) {
    double corr = 0;
    const int listed = !pe->coord || (t < pe->ncoord && pe->coord[t] == j);
    if (listed && pe->coord) t++;
    for (int k = 0; listed && k < pe->n; k++) {
      double g[3];
      if (!pe->local[k]) continue; /* a zero row: corr - F g . 0 = corr (corr is never -0) */
      const double *d = pe->dlocal + ((size_t)k * nq + j) * 3;
      dyn_path_gradient(pe, k, g);
      corr -= F * (g[0] * d[0] + g[1] * d[1] + g[2] * d[2]);
    }
    tau[j] += corr;
  }
}

dyn_status dyn_marms_init(dyn_marms *C, const dyn_mmodel *m) {
  memset(C, 0, sizeof *C);
  const size_t nm = (size_t)m->nmuscle, nq = (size_t)m->nq;
  C->nmuscle = m->nmuscle;
  C->nq = m->nq;
  C->valid = calloc(nm + 1, 1);
  C->key = calloc(nm * nq + 1, sizeof *C->key);
  C->length = calloc(nm + 1, sizeof *C->length);
  C->r = calloc(nm * nq + 1, sizeof *C->r);
  if (!C->valid || !C->key || !C->length || !C->r) {
    dyn_marms_free(C);
    return DYN_ERR_NOMEM;
  }
  return DYN_OK;
}

void dyn_marms_free(dyn_marms *C) {
  if (!C) return;
  free(C->valid);
  free(C->key);
  free(C->length);
  free(C->r);
  memset(C, 0, sizeof *C);
}

const double *dyn_marms_get(const dyn_marms *C, const dyn_mmodel *m, int im, const double *q,
                            double *length) {
  const dyn_mmuscle *M = &m->muscle[im];
  if (!C->valid || !C->valid[im] || !M->coord) return NULL;
  const double *key = C->key + (size_t)im * C->nq;
  /* bit equality (memcmp, not ==): -0 and +0 or two NaNs would give different paths */
  for (int t = 0; t < M->ncoord; t++) {
    if (memcmp(&key[t], &q[M->coord[t]], sizeof *q) != 0) return NULL;
  }
  *length = C->length[im];
  return C->r + (size_t)im * C->nq;
}

void dyn_marms_put(dyn_marms *C, const dyn_mmodel *m, int im, const double *q, double length,
                   const double *r) {
  const dyn_mmuscle *M = &m->muscle[im];
  if (!C->valid || !M->coord) return;
  double *key = C->key + (size_t)im * C->nq;
  for (int t = 0; t < M->ncoord; t++) key[t] = q[M->coord[t]];
  C->length[im] = length;
  memcpy(C->r + (size_t)im * C->nq, r, (size_t)C->nq * sizeof *r);
  C->valid[im] = 1;
}
