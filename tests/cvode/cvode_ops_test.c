/* cvode_ops_test.c -- src/sim/cvode/cvode_ops.c against SUNDIALS' own routines, bit for bit:
 * every replaced N_Vector operation on random vectors (lengths 1..40, the coefficients SUNDIALS
 * branches on: 1, -1, a == b, a == -b, zero; outputs aliased to an input), the dense matrix's
 * c A + I, copy and clone, and the LU factor and solve (random and nearly singular matrices,
 * pivots compared, a singular matrix refused the same way), and the sparse matrix's zero, copy,
 * c A + I and clone (whole storage compared; a missing diagonal and a too-small copy target
 * go to SUNDIALS' own routines). Bit-identical is the claim the
 * module makes (its header): a kick's trajectory must not change by one ulp. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#ifdef DYN_CV_HAVE_KLU
#include <sunmatrix/sunmatrix_sparse.h>
#endif

#include "check.h"
#include "sim/cvode/cvode_ops.h"

static uint64_t rng = 88172645463325252ull;
static double urand(void) { /* xorshift64, uniform in [-1, 1) */
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return (double)(rng >> 11) / 4503599627370496.0 - 1.0;
}

/* a random entry with a spread of magnitudes, some exact zeros and ones */
static double entry(void) {
  const double u = urand();
  if (u < -0.9) return 0.0;
  if (u > 0.95) return 1.0;
  return urand() * pow(10.0, 6.0 * urand());
}

static int same_bits(const double *a, const double *b, sunindextype n) {
  return memcmp(a, b, sizeof(double) * (size_t)n) == 0;
}

/* a reference vector (SUNDIALS' table) and a fast one (ours), same length and contents */
typedef struct pair {
  N_Vector ref, fast;
} pair;

static pair make(SUNContext ctx, sunindextype n) {
  pair p = {N_VNew_Serial(n, ctx), N_VNew_Serial(n, ctx)};
  dyn_cv_fast_vector(p.fast);
  for (sunindextype i = 0; i < n; i++) NV_Ith_S(p.ref, i) = NV_Ith_S(p.fast, i) = entry();
  return p;
}

static void drop(pair p) {
  N_VDestroy(p.ref);
  N_VDestroy(p.fast);
}

static int agree(pair p) { return same_bits(NV_DATA_S(p.ref), NV_DATA_S(p.fast), NV_LENGTH_S(p.ref)); }

static void check_vectors(SUNContext ctx) {
  const double coef[] = {1.0, -1.0, 0.0, 0.5, -2.5, 3.0};
  for (int rep = 0; rep < 400; rep++) {
    const sunindextype n = 1 + rep % 40;
    pair x = make(ctx, n), y = make(ctx, n), z = make(ctx, n), w = make(ctx, n);
    const double a = rep % 3 ? coef[rep % 6] : urand(), b0 = coef[(rep / 6) % 6];
    const double b = rep % 5 == 0 ? a : rep % 7 == 0 ? -a : b0;
    /* z = a x + b y, into a third vector and aliased to x and to y */
    N_VLinearSum(a, x.ref, b, y.ref, z.ref);
    N_VLinearSum(a, x.fast, b, y.fast, z.fast);
    CHECK(agree(z));
    N_VLinearSum(a, x.ref, b, y.ref, y.ref);
    N_VLinearSum(a, x.fast, b, y.fast, y.fast);
    CHECK(agree(y));
    N_VLinearSum(a, x.ref, b, y.ref, x.ref);
    N_VLinearSum(a, x.fast, b, y.fast, x.fast);
    CHECK(agree(x));
    N_VScale(a, x.ref, z.ref);
    N_VScale(a, x.fast, z.fast);
    CHECK(agree(z));
    N_VScale(b, z.ref, z.ref);
    N_VScale(b, z.fast, z.fast);
    CHECK(agree(z));
    N_VProd(x.ref, y.ref, z.ref);
    N_VProd(x.fast, y.fast, z.fast);
    CHECK(agree(z));
    N_VDiv(x.ref, w.ref, z.ref);
    N_VDiv(x.fast, w.fast, z.fast);
    CHECK(agree(z));
    N_VAbs(y.ref, z.ref);
    N_VAbs(y.fast, z.fast);
    CHECK(agree(z));
    N_VAddConst(y.ref, b, z.ref);
    N_VAddConst(y.fast, b, z.fast);
    CHECK(agree(z));
    N_VCompare(0.5, x.ref, z.ref);
    N_VCompare(0.5, x.fast, z.fast);
    CHECK(agree(z));
    N_VConst(a, z.ref);
    N_VConst(a, z.fast);
    CHECK(agree(z));
    const booleantype t1 = N_VInvTest(w.ref, z.ref), t2 = N_VInvTest(w.fast, z.fast);
    CHECK(t1 == t2);
    if (t1) CHECK(agree(z));
    N_VAbs(w.ref, w.ref); /* nonzero for Inv: |w| + 1 */
    N_VAbs(w.fast, w.fast);
    N_VAddConst(w.ref, 1.0, w.ref);
    N_VAddConst(w.fast, 1.0, w.fast);
    N_VInv(w.ref, z.ref);
    N_VInv(w.fast, z.fast);
    CHECK(agree(z));
    const double r[] = {N_VWrmsNorm(x.ref, w.ref), N_VMaxNorm(y.ref), N_VMin(y.ref),
                        N_VDotProd(x.ref, y.ref), N_VWSqrSumLocal(x.ref, w.ref)};
    const double f[] = {N_VWrmsNorm(x.fast, w.fast), N_VMaxNorm(y.fast), N_VMin(y.fast),
                        N_VDotProd(x.fast, y.fast), N_VWSqrSumLocal(x.fast, w.fast)};
    CHECK(same_bits(r, f, 5));
    /* CVODE's work vectors are clones: they keep the table */
    N_Vector c = N_VClone(x.fast);
    CHECK(c && c->ops->nvlinearsum == x.fast->ops->nvlinearsum &&
          c->ops->nvlinearsum != x.ref->ops->nvlinearsum);
    N_VDestroy(c);
    drop(x);
    drop(y);
    drop(z);
    drop(w);
  }
}

static void fill(SUNMatrix A, SUNMatrix B, sunindextype n, int kind) {
  for (sunindextype j = 0; j < n; j++) {
    for (sunindextype i = 0; i < n; i++) {
      double v = entry();
      if (kind == 1 && j == n - 1) v = SM_ELEMENT_D(A, i, 0) * 3.0 + 1e-13 * urand();  /* nearly singular */
      if (kind == 2 && j == n - 1) v = 0.0; /* singular: a zero column */
      SM_ELEMENT_D(A, i, j) = SM_ELEMENT_D(B, i, j) = v;
    }
  }
}

static void check_dense(SUNContext ctx) {
  for (int rep = 0; rep < 300; rep++) {
    const sunindextype n = 1 + rep % 20;
    const int kind = rep % 10 == 3 ? 2 : rep % 10 == 7 && n > 1 ? 1 : 0;
    N_Vector v = N_VNew_Serial(n, ctx);
    SUNMatrix A = SUNDenseMatrix(n, n, ctx), B = SUNDenseMatrix(n, n, ctx);
    SUNLinearSolver LA = SUNLinSol_Dense(v, A, ctx), LB = SUNLinSol_Dense(v, B, ctx);
    dyn_cv_fast_dense(B, LB);
    fill(A, B, n, kind);
    const double c = urand();
    CHECK(SUNMatScaleAddI(c, A) == 0 && SUNMatScaleAddI(c, B) == 0);
    CHECK(same_bits(SM_DATA_D(A), SM_DATA_D(B), n * n));
    if (kind == 2) { /* back to a zero column after c A + I */
      for (sunindextype i = 0; i < n; i++) SM_ELEMENT_D(A, i, n - 1) = SM_ELEMENT_D(B, i, n - 1) = 0;
    }
    SUNMatrix Bc = SUNMatClone(B); /* CVODE's saved Jacobian */
    CHECK(Bc && Bc->ops->copy == B->ops->copy && Bc->ops->copy != A->ops->copy);
    CHECK(SUNMatCopy(B, Bc) == 0 && same_bits(SM_DATA_D(B), SM_DATA_D(Bc), n * n));
    const int sa = SUNLinSolSetup(LA, A), sb = SUNLinSolSetup(LB, B);
    CHECK(sa == sb);
    CHECK(SUNLinSolLastFlag(LA) == SUNLinSolLastFlag(LB));
    if (kind == 2) CHECK(sa == SUNLS_LUFACT_FAIL);
    if (sa == 0) {
      CHECK(same_bits(SM_DATA_D(A), SM_DATA_D(B), n * n));
      CHECK(memcmp(((SUNLinearSolverContent_Dense)LA->content)->pivots,
                   ((SUNLinearSolverContent_Dense)LB->content)->pivots,
                   sizeof(sunindextype) * (size_t)n) == 0);
      pair b = make(ctx, n), x = make(ctx, n);
      CHECK(SUNLinSolSolve(LA, A, x.ref, b.ref, 0) == 0 && SUNLinSolSolve(LB, B, x.fast, b.fast, 0) == 0);
      CHECK(agree(x));
      CHECK(SUNLinSolSolve(LA, A, b.ref, b.ref, 0) == 0 && SUNLinSolSolve(LB, B, b.fast, b.fast, 0) == 0);
      CHECK(agree(b) && agree(x) && same_bits(NV_DATA_S(b.ref), NV_DATA_S(x.ref), n));
      drop(b);
      drop(x);
    }
    SUNMatDestroy(Bc);
    SUNLinSolFree(LA);
    SUNLinSolFree(LB);
    SUNMatDestroy(A);
    SUNMatDestroy(B);
    N_VDestroy(v);
  }
}

/* the fast solver solves: residual of a random well-conditioned system against n eps |A||x| */
static void check_solves(SUNContext ctx) {
  const sunindextype n = 11; /* the kick's Newton system */
  for (int rep = 0; rep < 50; rep++) {
    N_Vector v = N_VNew_Serial(n, ctx);
    SUNMatrix A = SUNDenseMatrix(n, n, ctx), K = SUNDenseMatrix(n, n, ctx);
    SUNLinearSolver L = SUNLinSol_Dense(v, A, ctx);
    dyn_cv_fast_dense(A, L);
    for (sunindextype j = 0; j < n; j++) {
      for (sunindextype i = 0; i < n; i++) SM_ELEMENT_D(A, i, j) = SM_ELEMENT_D(K, i, j) = urand() + (i == j ? 4 : 0);
    }
    pair b = make(ctx, n), x = make(ctx, n);
    CHECK(SUNLinSolSetup(L, A) == 0 && SUNLinSolSolve(L, A, x.fast, b.fast, 0) == 0);
    for (sunindextype i = 0; i < n; i++) {
      double r = -NV_Ith_S(b.fast, i), s = 0;
      for (sunindextype j = 0; j < n; j++) {
        r += SM_ELEMENT_D(K, i, j) * NV_Ith_S(x.fast, j);
        s += fabs(SM_ELEMENT_D(K, i, j) * NV_Ith_S(x.fast, j));
      }
      CHECK(fabs(r) <= 4.0 * (double)n * 2.2e-16 * (s + fabs(NV_Ith_S(b.fast, i))));
    }
    drop(b);
    drop(x);
    SUNLinSolFree(L);
    SUNMatDestroy(A);
    SUNMatDestroy(K);
    N_VDestroy(v);
  }
}

#ifdef DYN_CV_HAVE_KLU
/* a random n x n CSC matrix with capacity cap >= its entries; every diagonal stored unless
 * skip_diag names a column (then that one is missing) */
static void sparse_fill(SUNMatrix A, sunindextype n, sunindextype skip_diag, uint64_t seed) {
  rng = seed;
  sunindextype nz = 0, cap = SM_NNZ_S(A);
  for (sunindextype k = 0; k < cap; k++) { /* old contents over the whole storage */
    SM_DATA_S(A)[k] = 7.0 + (double)k;
    SM_INDEXVALS_S(A)[k] = k % n;
  }
  for (sunindextype j = 0; j < n; j++) {
    SM_INDEXPTRS_S(A)[j] = nz;
    for (sunindextype i = 0; i < n && nz < cap; i++) {
      const int keep = (i == j && j != skip_diag) || (i != j && urand() > 0.4);
      if (!keep) continue;
      SM_INDEXVALS_S(A)[nz] = i;
      SM_DATA_S(A)[nz++] = entry();
    }
  }
  SM_INDEXPTRS_S(A)[n] = nz;
}

static int sparse_same(SUNMatrix A, SUNMatrix B) {
  if (SM_NNZ_S(A) != SM_NNZ_S(B) || SM_NP_S(A) != SM_NP_S(B)) return 0;
  const sunindextype nnz = SM_NNZ_S(A), np = SM_NP_S(A);
  return same_bits(SM_DATA_S(A), SM_DATA_S(B), nnz) &&
         memcmp(SM_INDEXVALS_S(A), SM_INDEXVALS_S(B), sizeof(sunindextype) * (size_t)nnz) == 0 &&
         memcmp(SM_INDEXPTRS_S(A), SM_INDEXPTRS_S(B), sizeof(sunindextype) * (size_t)(np + 1)) == 0;
}

static void check_sparse(SUNContext ctx) {
  for (int rep = 0; rep < 200; rep++) {
    const sunindextype n = 1 + rep % 30, cap = n * n;
    const sunindextype skip = rep % 9 == 4 ? rep % n : -1; /* a missing diagonal */
    const uint64_t seed = 1000003ull * (uint64_t)(rep + 1);
    SUNMatrix A = SUNSparseMatrix(n, n, cap, CSC_MAT, ctx), B = SUNSparseMatrix(n, n, cap, CSC_MAT, ctx);
    dyn_cv_fast_sparse(B);
    sparse_fill(A, n, skip, seed);
    sparse_fill(B, n, skip, seed);
    CHECK(sparse_same(A, B));
    const double c = urand();
    CHECK(SUNMatScaleAddI(c, A) == SUNMatScaleAddI(c, B));
    CHECK(sparse_same(A, B));
    /* copies into a clone (CVODE's saved Jacobian), into a bigger and a too-small matrix */
    SUNMatrix Ac = SUNMatClone(A), Bc = SUNMatClone(B);
    CHECK(Bc && Bc->ops->copy == B->ops->copy && Bc->ops->copy != A->ops->copy);
    CHECK(SUNMatCopy(A, Ac) == 0 && SUNMatCopy(B, Bc) == 0 && sparse_same(Ac, Bc));
    const sunindextype small = SM_INDEXPTRS_S(A)[n] > 1 ? SM_INDEXPTRS_S(A)[n] / 2 : 1;
    SUNMatrix As = SUNSparseMatrix(n, n, small, CSC_MAT, ctx), Bs = SUNSparseMatrix(n, n, small, CSC_MAT, ctx);
    dyn_cv_fast_sparse(Bs);
    CHECK(SUNMatCopy(A, As) == SUNMatCopy(B, Bs) && sparse_same(As, Bs));
    SUNMatrix Ab = SUNSparseMatrix(n, n, cap + 7, CSC_MAT, ctx), Bb = SUNSparseMatrix(n, n, cap + 7, CSC_MAT, ctx);
    dyn_cv_fast_sparse(Bb);
    sparse_fill(Ab, n, -1, seed + 1); /* old contents to be replaced */
    sparse_fill(Bb, n, -1, seed + 1);
    CHECK(SUNMatCopy(A, Ab) == 0 && SUNMatCopy(B, Bb) == 0 && sparse_same(Ab, Bb));
    CHECK(SUNMatZero(A) == 0 && SUNMatZero(B) == 0 && sparse_same(A, B));
    SUNMatDestroy(A);
    SUNMatDestroy(B);
    SUNMatDestroy(Ac);
    SUNMatDestroy(Bc);
    SUNMatDestroy(As);
    SUNMatDestroy(Bs);
    SUNMatDestroy(Ab);
    SUNMatDestroy(Bb);
  }
}
#endif

int main(void) {
  SUNContext ctx;
  CHECK(SUNContext_Create(NULL, &ctx) == 0);
  check_vectors(ctx);
  check_dense(ctx);
  check_solves(ctx);
#ifdef DYN_CV_HAVE_KLU
  check_sparse(ctx);
#endif
  SUNContext_Free(&ctx);
  return check_summary();
}
