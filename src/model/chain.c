/* chain.c -- SIMM joint-chain kinematics (docs/formats.md#jnt-joints), plain C.
 *
 * A SIMM joint is four elementary factors applied in `order`, body-fixed: the translation
 * t = (tx, ty, tz) along the current axes, and rotations r_i about axis_i (current frame).
 * Every DOF is a constant or a function of one model coordinate. With each factor k written
 * as a unit twist S_k (rotation: (a_k, a_k x (p - o_k)); translation: (0, d_k), all in F, a_k
 * and d_k the factor's axis carried along by the earlier rotations, o_k the origin it acts
 * at):
 *   V_FM = sum_k vdot_k S_k(p_M),            vdot_k = v_k'(q) qdot
 *   H column j = sum_{k driven by q_j} v_k' S_k(p_M)
 *   HDot u = sum_k v_k'' qdot^2 S_k + sum_k vdot_k dS_k/dt,
 *   dS_k/dt (rotation) = (w_<k x a_k, (w_<k x a_k) x (p_M - o_k) + a_k x (pdot_M - odot_k)),
 *   dS_k/dt (translation) = (0, w_<k x d_k),
 * where w_<k and odot_k are the angular velocity and origin velocity of the frame the factor
 * acts in (docs/model-layer.md). */
#include <math.h>
#include <string.h>

#include "model/model.h"

void dyn_xform_identity(dyn_xform *X) {
  memset(X, 0, sizeof *X);
  X->R[0] = X->R[4] = X->R[8] = 1.0;
}

static void mat_mul(const double *A, const double *B, double *C) {
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) {
      C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
    }
  }
}

void dyn_rot_apply(const double R[9], const double v[3], double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
}

void dyn_xform_point(const dyn_xform *X, const double p[3], double out[3]) {
  dyn_rot_apply(X->R, p, out);
  for (int i = 0; i < 3; i++) out[i] += X->p[i];
}

void dyn_xform_compose(const dyn_xform *A, const dyn_xform *B, dyn_xform *out) {
  mat_mul(A->R, B->R, out->R);
  dyn_xform_point(A, B->p, out->p);
}

/* Through the unit quaternion (cos a/2, sin a/2 u): the same rounding as the engine's
 * angle-axis rotations, so C and engine poses agree bit for bit where both exist. */
void dyn_rot_axis_angle(const double u_in[3], double angle, double R[9]) {
  const double nn = sqrt(u_in[0] * u_in[0] + u_in[1] * u_in[1] + u_in[2] * u_in[2]);
  const double u[3] = {u_in[0] / nn, u_in[1] / nn, u_in[2] / nn};
  const double c = cos(angle / 2), s = sin(angle / 2);
  const double w = c, x = s * u[0], y = s * u[1], z = s * u[2];
  const double ww = w * w, xx = x * x, yy = y * y, zz = z * z;
  const double wx = w * x, wy = w * y, wz = w * z, xy = x * y, xz = x * z, yz = y * z;
  R[0] = ww + xx - yy - zz;
  R[1] = 2 * (xy - wz);
  R[2] = 2 * (xz + wy);
  R[3] = 2 * (xy + wz);
  R[4] = ww - xx + yy - zz;
  R[5] = 2 * (yz - wx);
  R[6] = 2 * (xz - wy);
  R[7] = 2 * (yz + wx);
  R[8] = ww - xx - yy + zz;
}

void dyn_mdof_eval(const dyn_mdof *d, const double *q, double *v, double *d1, double *d2) {
  if (!d->is_function) {
    *v = d->value;
    *d1 = 0;
    *d2 = 0;
    return;
  }
  double fd1 = 0, fd2 = 0;
  double fv = dyn_function_eval(d->f, q[d->iq] * d->user_per_si, &fd1, &fd2);
  *v = d->scale_out * fv;
  *d1 = d->scale_out * fd1 * d->user_per_si;
  *d2 = d->scale_out * fd2 * d->user_per_si * d->user_per_si;
}

typedef dyn_chain_factor factor;

static void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

/* walk the chain: fills up to 6 factors, returns their count, X = X_FM */
static int walk(const dyn_chain *c, const double *q, factor *fs, dyn_xform *X) {
  double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, o[3] = {0, 0, 0};
  int n = 0;
  for (int step = 0; step < 4; step++) {
    const int kind = c->order[step];
    if (kind == 0) {
      for (int comp = 0; comp < 3; comp++) {
        factor *f = &fs[n++];
        const double e[3] = {comp == 0, comp == 1, comp == 2};
        f->rot = 0;
        dyn_mdof_eval(&c->dof[comp], q, &f->v, &f->v1, &f->v2);
        f->iq = c->dof[comp].is_function ? c->dof[comp].iq : -1;
        dyn_rot_apply(R, e, f->dir);
        memcpy(f->origin, o, sizeof o);
        for (int i = 0; i < 3; i++) o[i] += f->dir[i] * f->v;
      }
    } else {
      factor *f = &fs[n++];
      const dyn_mdof *d = &c->dof[2 + kind];
      double Rk[9], Rn[9];
      f->rot = 1;
      dyn_mdof_eval(d, q, &f->v, &f->v1, &f->v2);
      f->iq = d->is_function ? d->iq : -1;
      dyn_rot_apply(R, c->axis[kind - 1], f->dir);
      memcpy(f->origin, o, sizeof o);
      /* a constant zero rotation (a SIMM joint's unused r1/r2) leaves R as it is: its
       * quaternion is (1, 0) and R I = R up to the sign of zero entries */
      if (!d->is_function && d->value == 0.0) continue;
      dyn_rot_axis_angle(c->axis[kind - 1], f->v, Rk);
      mat_mul(R, Rk, Rn);
      memcpy(R, Rn, sizeof R);
    }
  }
  memcpy(X->R, R, sizeof R);
  memcpy(X->p, o, sizeof o);
  return n;
}

/* the factor's unit twist at point p (6: angular, linear) */
static void twist(const factor *f, const double p[3], double S[6]) {
  if (f->rot) {
    double d[3] = {p[0] - f->origin[0], p[1] - f->origin[1], p[2] - f->origin[2]};
    memcpy(S, f->dir, 3 * sizeof(double));
    cross(f->dir, d, S + 3);
  } else {
    S[0] = S[1] = S[2] = 0;
    memcpy(S + 3, f->dir, 3 * sizeof(double));
  }
}

void dyn_chain_transform(const dyn_chain *c, const double *q, dyn_xform *X_FM) {
  factor fs[6];
  walk(c, q, fs, X_FM);
}

void dyn_chain_jacobian(const dyn_chain *c, const double *q, const int *iqs, int n,
                        double *cols) {
  dyn_chain_transform_jacobian(c, q, iqs, n, NULL, cols);
}

void dyn_chain_walk(const dyn_chain *c, const double *q, dyn_chain_walked *w) {
  w->nf = walk(c, q, w->f, &w->X);
}

void dyn_chain_transform_jacobian(const dyn_chain *c, const double *q, const int *iqs, int n,
                                  dyn_xform *X_FM, double *cols) {
  dyn_chain_walked w;
  dyn_chain_walk(c, q, &w);
  if (X_FM) *X_FM = w.X;
  dyn_chain_walked_jacobian(&w, iqs, n, cols);
}

void dyn_chain_walked_jacobian(const dyn_chain_walked *w, const int *iqs, int n, double *cols) {
  const factor *fs = w->f;
  const dyn_xform X = w->X;
  const int nf = w->nf;
  for (int j = 0; j < n; j++) {
    double *col = cols + 6 * j;
    memset(col, 0, 6 * sizeof(double));
    for (int k = 0; k < nf; k++) {
      if (fs[k].iq != iqs[j]) continue;
      double S[6];
      twist(&fs[k], X.p, S);
      for (int i = 0; i < 6; i++) col[i] += fs[k].v1 * S[i];
    }
  }
}

void dyn_chain_hdot(const dyn_chain *c, const double *q, const double *qdot, const int *iqs,
                    int n, double *cols) {
  dyn_chain_walked w;
  dyn_chain_walk(c, q, &w);
  dyn_chain_walked_hdot(&w, qdot, iqs, n, cols);
}

void dyn_chain_walked_hdot(const dyn_chain_walked *wk, const double *qdot, const int *iqs, int n,
                           double *cols) {
  const factor *fs = wk->f;
  const dyn_xform X = wk->X;
  const int nf = wk->nf;
  double vdot[6], S[6], pMdot[3] = {0, 0, 0}, w[3] = {0, 0, 0};
  for (int k = 0; k < nf; k++) {
    vdot[k] = fs[k].iq >= 0 ? fs[k].v1 * qdot[fs[k].iq] : 0.0;
    twist(&fs[k], X.p, S);
    for (int i = 0; i < 3; i++) pMdot[i] += vdot[k] * S[3 + i];
  }
  memset(cols, 0, 6 * (size_t)n * sizeof(double));
  /* HDot_j = sum_{k driven by q_j} (v_k'' qdot_j S_k + v_k' dS_k/dt) */
  for (int k = 0; k < nf; k++) {
    const factor *f = &fs[k];
    if (f->iq >= 0) {
      double odot[3] = {0, 0, 0}, adot[3], Sdot[6] = {0, 0, 0, 0, 0, 0};
      for (int mm = 0; mm < k; mm++) {
        twist(&fs[mm], f->origin, S);
        for (int i = 0; i < 3; i++) odot[i] += vdot[mm] * S[3 + i];
      }
      cross(w, f->dir, adot);
      if (f->rot) {
        double d[3], dv[3], t1[3], t2[3];
        for (int i = 0; i < 3; i++) {
          d[i] = X.p[i] - f->origin[i];
          dv[i] = pMdot[i] - odot[i];
        }
        cross(adot, d, t1);
        cross(f->dir, dv, t2);
        for (int i = 0; i < 3; i++) {
          Sdot[i] = adot[i];
          Sdot[3 + i] = t1[i] + t2[i];
        }
      } else {
        memcpy(Sdot + 3, adot, sizeof adot);
      }
      twist(f, X.p, S);
      const double a = f->v2 * qdot[f->iq];
      for (int j = 0; j < n; j++) {
        if (iqs[j] != f->iq) continue;
        for (int i = 0; i < 6; i++) cols[6 * j + i] += a * S[i] + f->v1 * Sdot[i];
      }
    }
    if (f->rot) {
      for (int i = 0; i < 3; i++) w[i] += vdot[k] * f->dir[i];
    }
  }
}

int dyn_chain_depends_on(const dyn_chain *c, int iq) {
  for (int k = 0; k < 6; k++) {
    if (c->dof[k].is_function && c->dof[k].iq == iq) return 1;
  }
  return 0;
}

int dyn_chain_all_constant(const dyn_chain *c) {
  for (int k = 0; k < 6; k++) {
    if (c->dof[k].is_function) return 0;
  }
  return 1;
}
