/* chain_test.c -- src/model/chain.c without Simbody, against independent references:
 *  1. transforms of tests/unit/fixtures/three_axis.jnt (body-fixed `order t r3 r1 r2` with
 *     skewed axes; `order r1 t r2 r3` with a slope -1 identity DOF) equal a hand composition
 *     with Rodrigues' formula (the code goes through quaternions: a second route);
 *  2. H columns equal central differences of the transform in each coordinate;
 *  3. HDot columns equal central differences of H along q(t) = q + u t. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "model/model.h"

static void rodrigues(const double a[3], double th, double R[9]) {
  const double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const double x = a[0] / n, y = a[1] / n, z = a[2] / n, c = cos(th), s = sin(th), t = 1 - c;
  const double M[9] = {t * x * x + c,     t * x * y - s * z, t * x * z + s * y,
                       t * x * y + s * z, t * y * y + c,     t * y * z - s * x,
                       t * x * z - s * y, t * y * z + s * x, t * z * z + c};
  memcpy(R, M, sizeof M);
}

static void rot_x(const double a[3], double th, dyn_xform *X) {
  dyn_xform_identity(X);
  rodrigues(a, th, X->R);
}

static double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

static double xdiff(const dyn_xform *A, const dyn_xform *B) {
  double d = 0;
  for (int i = 0; i < 9; i++) d = fmax(d, fabs(A->R[i] - B->R[i]));
  for (int i = 0; i < 3; i++) d = fmax(d, fabs(A->p[i] - B->p[i]));
  return d;
}

/* (omega, v) of X(q + h e) - X(q - h e) over 2h, in F, at M's origin */
static void fd_column(const dyn_chain *c, const double *q, int nq, int j, double h,
                      const double *dir, double col[6]) {
  double qp[8], qm[8];
  for (int i = 0; i < nq; i++) {
    qp[i] = q[i] + h * (dir ? dir[i] : i == j);
    qm[i] = q[i] - h * (dir ? dir[i] : i == j);
  }
  dyn_xform Xp, Xm, X0;
  dyn_chain_transform(c, qp, &Xp);
  dyn_chain_transform(c, qm, &Xm);
  dyn_chain_transform(c, q, &X0);
  double Rd[9], W[9];
  for (int i = 0; i < 9; i++) Rd[i] = (Xp.R[i] - Xm.R[i]) / (2 * h);
  for (int r = 0; r < 3; r++) {  /* W = Rdot R^T = skew(omega) */
    for (int k = 0; k < 3; k++) {
      W[3 * r + k] = 0;
      for (int l = 0; l < 3; l++) W[3 * r + k] += Rd[3 * r + l] * X0.R[3 * k + l];
    }
  }
  col[0] = W[7];
  col[1] = W[2];
  col[2] = W[3];
  for (int i = 0; i < 3; i++) col[3 + i] = (Xp.p[i] - Xm.p[i]) / (2 * h);
}

int main(void) {
  dyn_jnt_file j;
  dyn_error err;
  dyn_mmodel m;
  CHECK_STATUS(dyn_jnt_read("tests/unit/fixtures/three_axis.jnt", &j, &err), DYN_OK);
  CHECK_STATUS(dyn_mmodel_resolve(&m, &j, NULL, &err), DYN_OK);
  CHECK(m.nq == 4 && m.njoint == 2);
  const double kDeg = 180.0 / 3.14159265358979323846;
  const dyn_function *f10 = &j.functions[dyn_jnt_find_function(&j, 10)];
  const dyn_function *f11 = &j.functions[dyn_jnt_find_function(&j, 11)];
  const dyn_function *f12 = &j.functions[dyn_jnt_find_function(&j, 12)];
  const dyn_chain *c1 = &m.joint[0].chain, *c2 = &m.joint[1].chain;
  int ia = -1, ib = -1, ic = -1, id = -1;  /* coordinates are in identity-DOF order */
  for (int i = 0; i < m.nq; i++) {
    const char *n = m.q[i].name;
    *(n[0] == 'a' ? &ia : n[0] == 'b' ? &ib : n[0] == 'c' ? &ic : &id) = i;
  }
  CHECK(ia >= 0 && ib >= 0 && ic >= 0 && id >= 0);
  unsigned seed = 11;
  for (int trial = 0; trial < 30 && ia >= 0 && ib >= 0 && ic >= 0 && id >= 0; trial++) {
    double q[4];
    for (int i = 0; i < 4; i++) q[i] = urand(&seed, -1.2, 1.2);
    /* j1 by hand: T(f10(a), f11(b), 0.05) R(axis3, a) R(axis1, b) R(axis2, c) */
    const double a3[3] = {0.1, 0, 1}, a1[3] = {1, 0.2, 0}, a2[3] = {0, 1, 0.3};
    dyn_xform Ra, Rb, Rc, T, t1, t2, X1;
    rot_x(a3, q[ia], &Ra);
    rot_x(a1, q[ib], &Rb);
    rot_x(a2, q[ic], &Rc);
    dyn_xform_identity(&T);
    T.p[0] = dyn_function_eval(f10, q[ia] * kDeg, NULL, NULL);
    T.p[1] = dyn_function_eval(f11, q[ib] * kDeg, NULL, NULL);
    T.p[2] = 0.05;
    dyn_xform_compose(&T, &Ra, &t1);
    dyn_xform_compose(&t1, &Rb, &t2);
    dyn_xform_compose(&t2, &Rc, &X1);
    dyn_xform C1;
    dyn_chain_transform(c1, q, &C1);
    CHECK_NEAR(xdiff(&C1, &X1), 0, 1e-13, 0);  /* a few rotation products: round-off ~1e-16 */
    /* j2 by hand: R(z, -d) (slope -1 identity), T(0.02, f12(d), 0) in the rotated axes,
     * R(x, 10 deg) */
    const double z[3] = {0, 0, 1}, x[3] = {1, 0, 0};
    dyn_xform Rd, T2, R10, u1, X2, C2;
    rot_x(z, -q[id], &Rd);
    dyn_xform_identity(&T2);
    T2.p[0] = 0.02;
    T2.p[1] = dyn_function_eval(f12, q[id] * kDeg, NULL, NULL);
    rot_x(x, 10.0 / kDeg, &R10);
    dyn_xform_compose(&Rd, &T2, &u1);
    dyn_xform_compose(&u1, &R10, &X2);
    dyn_chain_transform(c2, q, &C2);
    CHECK_NEAR(xdiff(&C2, &X2), 0, 1e-13, 0);

    /* H against central differences; HDot against differences of H along q + u t */
    double u[4];
    for (int i = 0; i < 4; i++) u[i] = urand(&seed, -3, 3);
    for (int jj = 0; jj < 2; jj++) {
      const dyn_chain *c = jj ? c2 : c1;
      const dyn_mjoint *J = &m.joint[jj];
      double H[36], Hd[36], fd[6];
      dyn_chain_jacobian(c, q, J->q, J->nq, H);
      dyn_chain_hdot(c, q, u, J->q, J->nq, Hd);
      for (int k = 0; k < J->nq; k++) {
        /* h = 1e-5: truncation ~h^2 |X'''| ~ 1e-10, round-off ~1e-16 / h = 1e-11 */
        fd_column(c, q, 4, J->q[k], 1e-5, NULL, fd);
        for (int i = 0; i < 6; i++) CHECK_NEAR(H[6 * k + i], fd[i], 1e-8, 0);
        const double h = 1e-5;
        double qp[4], qm[4], Hp[36], Hm[36];
        for (int i = 0; i < 4; i++) {
          qp[i] = q[i] + h * u[i];
          qm[i] = q[i] - h * u[i];
        }
        dyn_chain_jacobian(c, qp, J->q, J->nq, Hp);
        dyn_chain_jacobian(c, qm, J->q, J->nq, Hm);
        /* |u| <= 3 scales the truncation to ~1e-9 */
        for (int i = 0; i < 6; i++) {
          CHECK_NEAR(Hd[6 * k + i], (Hp[6 * k + i] - Hm[6 * k + i]) / (2 * h), 1e-7, 0);
        }
      }
    }
  }
  CHECK(dyn_chain_depends_on(c1, ia) && !dyn_chain_depends_on(c1, id));
  CHECK(!dyn_chain_all_constant(c2));
  dyn_mmodel_free(&m);
  dyn_jnt_free(&j);
  return check_summary();
}
