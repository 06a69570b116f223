/* cvode_driver.c -- see cvode_driver.h. */
#include "cvode_driver.h"
#include "cvode_ops.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#ifdef DYN_CV_HAVE_KLU
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>
#endif

struct dyn_cv {
  SUNContext ctx;
  void *mem;
  N_Vector y, atol;
  double *rtol; /* per-component relative tolerances (NULL: the scalar one, CVodeSVtolerances) */
  SUNMatrix A;
  SUNLinearSolver LS;
  int n;
  dyn_cv_rhs rhs;
  dyn_cv_jac jac;
  dyn_cv_root root;
  void *user_data;
  long acc[6]; /* dyn_cv_stats counters summed over the integrations before the last reinit */
  char msg[512]; /* last message from CVODE's error handler */
  /* sparse (KLU) mode: the pattern (CSC) and a dense scratch the user Jacobian writes into */
  int *colptr, *rowind;
  double *Jd;
};

static int rhs_adapter(realtype t, N_Vector y, N_Vector ydot, void *ud) {
  dyn_cv *cv = (dyn_cv *)ud;
  return cv->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), cv->user_data);
}

static int jac_adapter(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud, N_Vector t1,
                       N_Vector t2, N_Vector t3) {
  dyn_cv *cv = (dyn_cv *)ud;
  (void)t1;
  (void)t2;
  (void)t3;
  /* dense SUNMatrix data are column-major with leading dimension n */
  return cv->jac(t, N_VGetArrayPointer(y), N_VGetArrayPointer(fy), SUNDenseMatrix_Data(J),
                 cv->user_data);
}

#ifdef DYN_CV_HAVE_KLU
/* the user Jacobian into the dense scratch, then its entries on the pattern into J (CSC) */
static int sparse_jac_adapter(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud,
                              N_Vector t1, N_Vector t2, N_Vector t3) {
  dyn_cv *cv = (dyn_cv *)ud;
  (void)t1;
  (void)t2;
  (void)t3;
  const int n = cv->n;
  int rc = cv->jac(t, N_VGetArrayPointer(y), N_VGetArrayPointer(fy), cv->Jd, cv->user_data);
  if (rc != 0) return rc;
  sunindextype *cp = SUNSparseMatrix_IndexPointers(J), *ri = SUNSparseMatrix_IndexValues(J);
  realtype *v = SUNSparseMatrix_Data(J);
  for (int c = 0; c <= n; c++) cp[c] = cv->colptr[c];
  for (int c = 0; c < n; c++) {
    for (int k = cv->colptr[c]; k < cv->colptr[c + 1]; k++) {
      ri[k] = cv->rowind[k];
      v[k] = cv->Jd[(size_t)c * n + cv->rowind[k]];
    }
  }
  return 0;
}
#endif

int dyn_cv_set_sparse(dyn_cv *cv, dyn_cv_jac jac, const int *colptr, const int *rowind) {
#ifdef DYN_CV_HAVE_KLU
  const int n = cv->n, nnz = colptr[n];
  cv->colptr = malloc(sizeof(int) * (size_t)(n + 1));
  cv->rowind = malloc(sizeof(int) * (size_t)(nnz > 0 ? nnz : 1));
  cv->Jd = calloc((size_t)n * (size_t)n, sizeof(double));
  if (!cv->colptr || !cv->rowind || !cv->Jd) return -1;
  memcpy(cv->colptr, colptr, sizeof(int) * (size_t)(n + 1));
  memcpy(cv->rowind, rowind, sizeof(int) * (size_t)nnz);
  SUNMatrix A = SUNSparseMatrix(n, n, nnz, CSC_MAT, cv->ctx);
  if (A) dyn_cv_fast_sparse(A);
  SUNLinearSolver LS = A ? SUNLinSol_KLU(cv->y, A, cv->ctx) : NULL;
  if (!A || !LS || CVodeSetLinearSolver(cv->mem, LS, A) != CV_SUCCESS) {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    return -1;
  }
  SUNLinSolFree(cv->LS);
  SUNMatDestroy(cv->A);
  cv->LS = LS;
  cv->A = A;
  cv->jac = jac;
  return CVodeSetJacFn(cv->mem, sparse_jac_adapter) == CV_SUCCESS ? 0 : -1;
#else
  (void)cv;
  (void)jac;
  (void)colptr;
  (void)rowind;
  return -1;
#endif
}

static int root_adapter(realtype t, N_Vector y, realtype *g, void *ud) {
  dyn_cv *cv = (dyn_cv *)ud;
  return cv->root(t, N_VGetArrayPointer(y), g, cv->user_data);
}

int dyn_cv_set_roots(dyn_cv *cv, int nroot, dyn_cv_root g) {
  cv->root = g;
  return CVodeRootInit(cv->mem, nroot, root_adapter) == CV_SUCCESS ? 0 : -1;
}

int dyn_cv_root_info(const dyn_cv *cv, int *dirs) {
  return CVodeGetRootInfo(cv->mem, dirs) == CV_SUCCESS ? 0 : -1;
}

int dyn_cv_set_jac_age(dyn_cv *cv, long steps) {
  return CVodeSetJacEvalFrequency(cv->mem, steps) == CV_SUCCESS ? 0 : -1;
}

int dyn_cv_set_jac(dyn_cv *cv, dyn_cv_jac jac) {
  cv->jac = jac;
  return CVodeSetJacFn(cv->mem, jac ? jac_adapter : NULL) == CV_SUCCESS ? 0 : -1;
}

/* CVODE reports through this handler; the library never prints (STYLE A11) */
static void err_handler(int code, const char *module, const char *function, char *msg,
                        void *ud) {
  dyn_cv *cv = (dyn_cv *)ud;
  snprintf(cv->msg, sizeof cv->msg, "%s/%s (%d): %s", module, function, code, msg);
}

void dyn_cv_destroy(dyn_cv *cv) {
  if (!cv) return;
  if (cv->mem) CVodeFree(&cv->mem);
  if (cv->LS) SUNLinSolFree(cv->LS);
  if (cv->A) SUNMatDestroy(cv->A);
  if (cv->y) N_VDestroy(cv->y);
  if (cv->atol) N_VDestroy(cv->atol);
  if (cv->ctx) SUNContext_Free(&cv->ctx);
  free(cv->colptr);
  free(cv->rowind);
  free(cv->Jd);
  free(cv->rtol);
  free(cv);
}

dyn_cv *dyn_cv_create(int n, double t0, const double *y0, double rtol, const double *atol,
                      double max_step, dyn_cv_rhs rhs, void *user_data, char *errbuf,
                      size_t errlen) {
  dyn_cv *cv = calloc(1, sizeof *cv);
  if (!cv) {
    snprintf(errbuf, errlen, "out of memory");
    return NULL;
  }
  cv->n = n;
  cv->rhs = rhs;
  cv->user_data = user_data;
  const char *what = "SUNContext_Create";
  if (SUNContext_Create(NULL, &cv->ctx) != 0) goto fail;
  what = "N_VNew_Serial";
  cv->y = N_VNew_Serial(n, cv->ctx);
  cv->atol = N_VNew_Serial(n, cv->ctx);
  if (!cv->y || !cv->atol) goto fail;
  memcpy(N_VGetArrayPointer(cv->y), y0, sizeof(double) * (size_t)n);
  memcpy(N_VGetArrayPointer(cv->atol), atol, sizeof(double) * (size_t)n);
  dyn_cv_fast_vector(cv->y); /* before CVodeInit: CVODE's work vectors are clones of y */
  dyn_cv_fast_vector(cv->atol);
  what = "CVodeCreate";
  cv->mem = CVodeCreate(CV_BDF, cv->ctx);
  if (!cv->mem) goto fail;
  CVodeSetErrHandlerFn(cv->mem, err_handler, cv);
  what = "CVodeInit";
  if (CVodeInit(cv->mem, rhs_adapter, t0, cv->y) != CV_SUCCESS) goto fail;
  what = "CVodeSVtolerances";
  if (CVodeSVtolerances(cv->mem, rtol, cv->atol) != CV_SUCCESS) goto fail;
  CVodeSetUserData(cv->mem, cv);
  what = "SUNDenseMatrix/SUNLinSol_Dense";
  cv->A = SUNDenseMatrix(n, n, cv->ctx);
  cv->LS = cv->A ? SUNLinSol_Dense(cv->y, cv->A, cv->ctx) : NULL;
  if (!cv->A || !cv->LS) goto fail;
  dyn_cv_fast_dense(cv->A, cv->LS);
  what = "CVodeSetLinearSolver";
  if (CVodeSetLinearSolver(cv->mem, cv->LS, cv->A) != CV_SUCCESS) goto fail;
  /* steps per call, i.e. between two stops (a report or an excitation edge): the kick takes
     about 10 per 10-ms report, body40 about 90; an extreme state (tests/cli/hostile.sh) must fail
     within a second, not after minutes */
  CVodeSetMaxNumSteps(cv->mem, 50000);
  CVodeSetMaxErrTestFails(cv->mem, 20);
  CVodeSetMaxConvFails(cv->mem, 50);
  if (max_step > 0) CVodeSetMaxStep(cv->mem, max_step);
  return cv;
fail:
  snprintf(errbuf, errlen, "CVODE set-up failed in %s%s%s", what, cv->msg[0] ? ": " : "",
           cv->msg);
  dyn_cv_destroy(cv);
  return NULL;
}

/* CVODE's error weights with a relative tolerance per component: w_i = 1 / (rtol_i |y_i| + atol_i)
   (CVODE's own formula, with rtol_i in place of its one scalar) */
static int ewt_fn(N_Vector yv, N_Vector wv, void *ud) {
  const dyn_cv *cv = (const dyn_cv *)ud;
  const double *y = N_VGetArrayPointer(yv), *atol = N_VGetArrayPointer(cv->atol);
  double *w = N_VGetArrayPointer(wv);
  for (int i = 0; i < cv->n; i++) {
    const double d = cv->rtol[i] * fabs(y[i]) + atol[i];
    if (!(d > 0)) return -1;
    w[i] = 1.0 / d;
  }
  return 0;
}

int dyn_cv_set_rtol(dyn_cv *cv, const double *rtol) {
  if (!cv->rtol) cv->rtol = malloc(sizeof(double) * (size_t)cv->n);
  if (!cv->rtol) return -1;
  memcpy(cv->rtol, rtol, sizeof(double) * (size_t)cv->n);
  return CVodeWFtolerances(cv->mem, ewt_fn) == CV_SUCCESS ? 0 : -1;
}

int dyn_cv_advance(dyn_cv *cv, double tout, double *t_reached, double *y, char *errbuf,
                   size_t errlen) {
  realtype t = 0;
  cv->msg[0] = '\0';
  CVodeSetStopTime(cv->mem, tout);
  int flag = CVode(cv->mem, tout, cv->y, &t, CV_NORMAL);
  *t_reached = t;
  memcpy(y, N_VGetArrayPointer(cv->y), sizeof(double) * (size_t)cv->n);
  if (flag < 0) {
    snprintf(errbuf, errlen, "CVODE failed at t = %.9g s: %s", (double)t,
             cv->msg[0] ? cv->msg : CVodeGetReturnFlagName(flag));
    return flag;
  }
  return flag == CV_ROOT_RETURN ? DYN_CV_ROOT : 0;
}

/* CVODE's own counters since the last (re)init: steps, rhs, linear-solver rhs, Jacobians,
   nonlinear convergence failures, error-test failures */
static void cv_counters(const dyn_cv *cv, long out[6]) {
  for (int i = 0; i < 6; i++) out[i] = 0;
  CVodeGetNumSteps(cv->mem, &out[0]);
  CVodeGetNumRhsEvals(cv->mem, &out[1]);
  CVodeGetNumLinRhsEvals(cv->mem, &out[2]);
  CVodeGetNumJacEvals(cv->mem, &out[3]);
  CVodeGetNumNonlinSolvConvFails(cv->mem, &out[4]);
  CVodeGetNumErrTestFails(cv->mem, &out[5]);
}

int dyn_cv_reinit(dyn_cv *cv, double t0, const double *y0) {
  memcpy(N_VGetArrayPointer(cv->y), y0, sizeof(double) * (size_t)cv->n);
  /* CVodeReInit (and the linear solver's set-up after it) restart CVODE's counters */
  long now[6];
  cv_counters(cv, now);
  for (int i = 0; i < 6; i++) cv->acc[i] += now[i];
  return CVodeReInit(cv->mem, t0, cv->y) == CV_SUCCESS ? 0 : -1;
}

long dyn_cv_nrhs(const dyn_cv *cv) {
  long st[6];
  dyn_cv_stats(cv, st);
  return st[1] + st[2];
}

long dyn_cv_nsteps(const dyn_cv *cv) {
  long st[6];
  dyn_cv_stats(cv, st);
  return st[0];
}

void dyn_cv_stats(const dyn_cv *cv, long out[6]) {
  cv_counters(cv, out);
  for (int i = 0; i < 6; i++) out[i] += cv->acc[i];
}
