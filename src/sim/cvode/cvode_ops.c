/* cvode_ops.c -- see cvode_ops.h. The arithmetic CVODE runs on every step, compiled with the
 * library's flags, through SUNDIALS' ops tables (docs/model.md#cvode-arithmetic).
 *
 * Debian 12's SUNDIALS 6.4.1 (static and shared libraries alike) is built without
 * optimisation: its serial N_Vector and dense-matrix routines keep every variable on the stack
 * (objdump of N_VLinearSum_Serial). Each routine here computes exactly what the routine it
 * replaces computes, with the same floating-point operations in the same order, so a run's
 * numbers are bit-identical (tests/unit/cvode_ops_test.c compares both on random inputs). */
#include "cvode_ops.h"

#include <math.h>

#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#ifdef DYN_CV_HAVE_KLU
#include <sunmatrix/sunmatrix_sparse.h>
#endif

/* ---- N_Vector (serial): element-wise loops ---------------------------------------------- */

static sunindextype len(N_Vector v) { return NV_LENGTH_S(v); }
static realtype *dat(N_Vector v) { return NV_DATA_S(v); }

/* The forms of z = a x + b y SUNDIALS' serial vector evaluates: c u + v, c u - v, c (u + v),
 * c (u - v), u + v, u - v, a x + b y. They differ at most in the sign of a zero result. */
typedef enum { kAxpy, kAxmy, kScaleSum, kScaleDiff, kSum, kDiff, kFull } lin_form;

static void lin(lin_form f, realtype c, realtype d, const realtype *u, const realtype *v,
                realtype *z, sunindextype n) {
  switch (f) {
    case kAxpy:
      for (sunindextype i = 0; i < n; i++) z[i] = c * u[i] + v[i];
      break;
    case kAxmy:
      for (sunindextype i = 0; i < n; i++) z[i] = c * u[i] - v[i];
      break;
    case kScaleSum:
      for (sunindextype i = 0; i < n; i++) z[i] = c * (u[i] + v[i]);
      break;
    case kScaleDiff:
      for (sunindextype i = 0; i < n; i++) z[i] = c * (u[i] - v[i]);
      break;
    case kSum:
      for (sunindextype i = 0; i < n; i++) z[i] = u[i] + v[i];
      break;
    case kDiff:
      for (sunindextype i = 0; i < n; i++) z[i] = u[i] - v[i];
      break;
    case kFull:
      for (sunindextype i = 0; i < n; i++) z[i] = c * u[i] + d * v[i];
      break;
  }
}

/* z = a x + b y in the form SUNDIALS picks for these coefficients and this aliasing, so even
 * the sign of a zero is the same */
static void linear_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  const realtype *xd = dat(x), *yd = dat(y);
  realtype *zd = dat(z);
  if (b == 1 && z == y) { /* y += a x */
    if (a == 1) {
      lin(kSum, 0, 0, yd, xd, zd, n);
    } else if (a == -1) {
      lin(kDiff, 0, 0, yd, xd, zd, n);
    } else {
      lin(kAxpy, a, 0, xd, yd, zd, n);
    }
  } else if (a == 1 && z == x) { /* x += b y */
    if (b == 1) {
      lin(kSum, 0, 0, xd, yd, zd, n);
    } else if (b == -1) {
      lin(kDiff, 0, 0, xd, yd, zd, n);
    } else {
      lin(kAxpy, b, 0, yd, xd, zd, n);
    }
  } else if (a == 1 && b == 1) {
    lin(kSum, 0, 0, xd, yd, zd, n);
  } else if (a == 1 && b == -1) {
    lin(kDiff, 0, 0, xd, yd, zd, n);
  } else if (a == -1 && b == 1) {
    lin(kDiff, 0, 0, yd, xd, zd, n);
  } else if (a == 1) {
    lin(kAxpy, b, 0, yd, xd, zd, n);
  } else if (b == 1) {
    lin(kAxpy, a, 0, xd, yd, zd, n);
  } else if (a == -1) {
    lin(kAxmy, b, 0, yd, xd, zd, n);
  } else if (b == -1) {
    lin(kAxmy, a, 0, xd, yd, zd, n);
  } else if (a == b) {
    lin(kScaleSum, a, 0, xd, yd, zd, n);
  } else if (a == -b) {
    lin(kScaleDiff, a, 0, xd, yd, zd, n);
  } else {
    lin(kFull, a, b, xd, yd, zd, n);
  }
}

static void vconst(realtype c, N_Vector z) {
  realtype *zd = dat(z);
  for (sunindextype i = 0, n = len(z); i < n; i++) zd[i] = c;
}

static void prod(N_Vector x, N_Vector y, N_Vector z) {
  const realtype *xd = dat(x), *yd = dat(y);
  realtype *zd = dat(z);
  for (sunindextype i = 0, n = len(x); i < n; i++) zd[i] = xd[i] * yd[i];
}

static void vdiv(N_Vector x, N_Vector y, N_Vector z) {
  const realtype *xd = dat(x), *yd = dat(y);
  realtype *zd = dat(z);
  for (sunindextype i = 0, n = len(x); i < n; i++) zd[i] = xd[i] / yd[i];
}

static void scale(realtype c, N_Vector x, N_Vector z) {
  const realtype *xd = dat(x);
  realtype *zd = dat(z);
  for (sunindextype i = 0, n = len(x); i < n; i++) zd[i] = c * xd[i];
}

static void vabs(N_Vector x, N_Vector z) {
  const realtype *xd = dat(x);
  realtype *zd = dat(z);
  for (sunindextype i = 0, n = len(x); i < n; i++) zd[i] = fabs(xd[i]);
}

static void inv(N_Vector x, N_Vector z) {
  const realtype *xd = dat(x);
  realtype *zd = dat(z);
  for (sunindextype i = 0, n = len(x); i < n; i++) zd[i] = 1.0 / xd[i];
}

static void add_const(N_Vector x, realtype b, N_Vector z) {
  const realtype *xd = dat(x);
  realtype *zd = dat(z);
  for (sunindextype i = 0, n = len(x); i < n; i++) zd[i] = xd[i] + b;
}

static realtype dot(N_Vector x, N_Vector y) {
  const realtype *xd = dat(x), *yd = dat(y);
  realtype s = 0;
  for (sunindextype i = 0, n = len(x); i < n; i++) s += xd[i] * yd[i];
  return s;
}

static realtype max_norm(N_Vector x) {
  const realtype *xd = dat(x);
  realtype m = 0;
  for (sunindextype i = 0, n = len(x); i < n; i++) {
    if (fabs(xd[i]) > m) m = fabs(xd[i]);
  }
  return m;
}

/* sum (x_i w_i)^2, the square formed from the product as SUNDIALS forms it */
static realtype wsqr_sum(N_Vector x, N_Vector w) {
  const realtype *xd = dat(x), *wd = dat(w);
  realtype s = 0;
  for (sunindextype i = 0, n = len(x); i < n; i++) {
    const realtype p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}

static realtype wrms_norm(N_Vector x, N_Vector w) {
  return sqrt(wsqr_sum(x, w) / (realtype)len(x));
}

static realtype vmin(N_Vector x) {
  const realtype *xd = dat(x);
  realtype m = xd[0];
  for (sunindextype i = 1, n = len(x); i < n; i++) {
    if (xd[i] < m) m = xd[i];
  }
  return m;
}

static void compare(realtype c, N_Vector x, N_Vector z) {
  const realtype *xd = dat(x);
  realtype *zd = dat(z);
  for (sunindextype i = 0, n = len(x); i < n; i++) zd[i] = fabs(xd[i]) >= c ? 1.0 : 0.0;
}

/* z = 1 / x where x is not zero; false if some x is */
static booleantype inv_test(N_Vector x, N_Vector z) {
  const realtype *xd = dat(x);
  realtype *zd = dat(z);
  booleantype ok = SUNTRUE;
  for (sunindextype i = 0, n = len(x); i < n; i++) {
    if (xd[i] == 0) {
      ok = SUNFALSE;
    } else {
      zd[i] = 1.0 / xd[i];
    }
  }
  return ok;
}

void dyn_cv_fast_vector(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = linear_sum;
  o->nvconst = vconst;
  o->nvprod = prod;
  o->nvdiv = vdiv;
  o->nvscale = scale;
  o->nvabs = vabs;
  o->nvinv = inv;
  o->nvaddconst = add_const;
  o->nvdotprod = dot;
  o->nvmaxnorm = max_norm;
  o->nvwrmsnorm = wrms_norm;
  o->nvmin = vmin;
  o->nvcompare = compare;
  o->nvinvtest = inv_test;
  o->nvwsqrsumlocal = wsqr_sum;
  o->nvdotprodlocal = dot;
  o->nvmaxnormlocal = max_norm;
  o->nvminlocal = vmin;
  o->nvinvtestlocal = inv_test;
}

/* ---- dense matrix and its LU solver ----------------------------------------------------- */

/* A = c A + I */
static int scale_add_identity(realtype c, SUNMatrix A) {
  const sunindextype m = SM_ROWS_D(A), n = SM_COLUMNS_D(A);
  for (sunindextype j = 0; j < n; j++) {
    realtype *col = SM_COLUMN_D(A, j);
    for (sunindextype i = 0; i < m; i++) col[i] *= c;
    if (j < m) col[j] += 1.0;
  }
  return SUNMAT_SUCCESS;
}

/* B = A */
static int copy(SUNMatrix A, SUNMatrix B) {
  if (SM_ROWS_D(A) != SM_ROWS_D(B) || SM_COLUMNS_D(A) != SM_COLUMNS_D(B)) {
    return SUNMAT_ILL_INPUT;
  }
  const realtype *a = SM_DATA_D(A);
  realtype *b = SM_DATA_D(B);
  for (sunindextype k = 0, n = SM_LDATA_D(A); k < n; k++) b[k] = a[k];
  return SUNMAT_SUCCESS;
}

/* LU with partial pivoting in place (column-major, n x n): the row of the largest |entry|
 * (the first of equals) in column k is swapped into row k; the multipliers are scaled by the
 * pivot's reciprocal. Returns 0, or k + 1 for a zero pivot in column k. */
static sunindextype lu_factor(realtype **a, sunindextype n, sunindextype *p) {
  for (sunindextype k = 0; k < n; k++) {
    realtype *ck = a[k];
    sunindextype l = k;
    for (sunindextype i = k + 1; i < n; i++) {
      if (fabs(ck[i]) > fabs(ck[l])) l = i;
    }
    p[k] = l;
    if (ck[l] == 0) return k + 1;
    if (l != k) {
      for (sunindextype j = 0; j < n; j++) {
        const realtype t = a[j][l];
        a[j][l] = a[j][k];
        a[j][k] = t;
      }
    }
    const realtype r = 1.0 / ck[k];
    for (sunindextype i = k + 1; i < n; i++) ck[i] *= r;
    for (sunindextype j = k + 1; j < n; j++) {
      realtype *cj = a[j];
      const realtype akj = cj[k];
      if (akj == 0) continue;
      for (sunindextype i = k + 1; i < n; i++) cj[i] -= akj * ck[i];
    }
  }
  return 0;
}

/* b = A^-1 b from lu_factor's factors and pivots */
static void lu_solve(realtype **a, sunindextype n, const sunindextype *p, realtype *b) {
  for (sunindextype k = 0; k < n; k++) {
    const sunindextype l = p[k];
    if (l != k) {
      const realtype t = b[k];
      b[k] = b[l];
      b[l] = t;
    }
  }
  for (sunindextype k = 0; k < n - 1; k++) {
    const realtype *ck = a[k];
    const realtype bk = b[k];
    for (sunindextype i = k + 1; i < n; i++) b[i] -= ck[i] * bk;
  }
  for (sunindextype k = n - 1; k > 0; k--) {
    const realtype *ck = a[k];
    b[k] /= ck[k];
    const realtype bk = b[k];
    for (sunindextype i = 0; i < k; i++) b[i] -= ck[i] * bk;
  }
  b[0] /= a[0][0];
}

#define LS_CONTENT(S) ((SUNLinearSolverContent_Dense)(S)->content)

static int ls_setup(SUNLinearSolver S, SUNMatrix A) {
  if (!S || !A) return SUNLS_MEM_NULL;
  const sunindextype n = SM_ROWS_D(A);
  if (n != SM_COLUMNS_D(A)) return SUNLS_ILL_INPUT;
  LS_CONTENT(S)->last_flag = lu_factor(SM_CONTENT_D(A)->cols, n, LS_CONTENT(S)->pivots);
  return LS_CONTENT(S)->last_flag > 0 ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
}

static int ls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype tol) {
  (void)tol;
  if (!S || !A || !x || !b) return SUNLS_MEM_NULL;
  if (x != b) N_VScale(1.0, b, x);
  lu_solve(SM_CONTENT_D(A)->cols, SM_ROWS_D(A), LS_CONTENT(S)->pivots, NV_DATA_S(x));
  LS_CONTENT(S)->last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

static void fast_matrix(SUNMatrix A);

/* a clone (CVODE keeps its saved Jacobian in one) with the same table */
static SUNMatrix clone(SUNMatrix A) {
  SUNMatrix B = SUNDenseMatrix(SM_ROWS_D(A), SM_COLUMNS_D(A), A->sunctx);
  if (B) fast_matrix(B);
  return B;
}

static void fast_matrix(SUNMatrix A) {
  A->ops->clone = clone;
  A->ops->scaleaddi = scale_add_identity;
  A->ops->copy = copy;
}

void dyn_cv_fast_dense(SUNMatrix A, SUNLinearSolver LS) {
  fast_matrix(A);
  LS->ops->setup = ls_setup;
  LS->ops->solve = ls_solve;
}

#ifdef DYN_CV_HAVE_KLU
/* ---- sparse matrix (the KLU path of big models) ----------------------------------------- */

/* every value and index 0, the column pointers too */
static int sparse_zero(SUNMatrix A) {
  const sunindextype nnz = SM_NNZ_S(A), np = SM_NP_S(A);
  realtype *v = SM_DATA_S(A);
  sunindextype *iv = SM_INDEXVALS_S(A), *ip = SM_INDEXPTRS_S(A);
  for (sunindextype k = 0; k < nnz; k++) {
    v[k] = 0;
    iv[k] = 0;
  }
  for (sunindextype k = 0; k <= np; k++) ip[k] = 0;
  return SUNMAT_SUCCESS;
}

/* B = A: A's entries, then zeros over the rest of B's storage (B's state as zero-then-copy
 * leaves it); a B too small for A goes to SUNDIALS' routine, which reallocates it */
static int sparse_copy(SUNMatrix A, SUNMatrix B) {
  const sunindextype np = SM_NP_S(A), nz = SM_INDEXPTRS_S(A)[np];
  if (SM_ROWS_S(A) != SM_ROWS_S(B) || SM_COLUMNS_S(A) != SM_COLUMNS_S(B) ||
      SM_SPARSETYPE_S(A) != SM_SPARSETYPE_S(B) || SM_NNZ_S(B) < nz) {
    return SUNMatCopy_Sparse(A, B);
  }
  const realtype *av = SM_DATA_S(A);
  const sunindextype *ai = SM_INDEXVALS_S(A), *ap = SM_INDEXPTRS_S(A);
  realtype *bv = SM_DATA_S(B);
  sunindextype *bi = SM_INDEXVALS_S(B), *bp = SM_INDEXPTRS_S(B);
  for (sunindextype k = 0; k < nz; k++) {
    bv[k] = av[k];
    bi[k] = ai[k];
  }
  for (sunindextype k = nz, n = SM_NNZ_S(B); k < n; k++) {
    bv[k] = 0;
    bi[k] = 0;
  }
  for (sunindextype k = 0; k < np; k++) bp[k] = ap[k];
  bp[np] = nz;
  return SUNMAT_SUCCESS;
}

/* A = c A + I where every diagonal entry is stored (dynsim's pattern stores them all); a matrix
 * missing one goes to SUNDIALS' routine, which inserts it */
static int sparse_scale_add_identity(realtype c, SUNMatrix A) {
  const sunindextype np = SM_NP_S(A);
  const sunindextype *iv = SM_INDEXVALS_S(A), *ip = SM_INDEXPTRS_S(A);
  if (SM_ROWS_S(A) != SM_COLUMNS_S(A)) return SUNMatScaleAddI_Sparse(c, A);
  for (sunindextype j = 0; j < np; j++) {
    sunindextype k = ip[j];
    while (k < ip[j + 1] && iv[k] != j) k++;
    if (k == ip[j + 1]) return SUNMatScaleAddI_Sparse(c, A);
  }
  realtype *v = SM_DATA_S(A);
  for (sunindextype j = 0; j < np; j++) {
    for (sunindextype k = ip[j]; k < ip[j + 1]; k++) {
      v[k] *= c;
      if (iv[k] == j) v[k] += 1.0;
    }
  }
  return SUNMAT_SUCCESS;
}

static SUNMatrix sparse_clone(SUNMatrix A) {
  SUNMatrix B = SUNSparseMatrix(SM_ROWS_S(A), SM_COLUMNS_S(A), SM_NNZ_S(A), SM_SPARSETYPE_S(A),
                                A->sunctx);
  if (B) dyn_cv_fast_sparse(B);
  return B;
}

void dyn_cv_fast_sparse(SUNMatrix A) {
  A->ops->clone = sparse_clone;
  A->ops->zero = sparse_zero;
  A->ops->copy = sparse_copy;
  A->ops->scaleaddi = sparse_scale_add_identity;
}
#endif
