/* cvode_ops.h -- CVODE's per-step arithmetic (the serial N_Vector's element-wise operations,
 * the dense and sparse matrices' copy, zero and c A + I, the dense LU solver's factor and solve) compiled with
 * the library, installed into SUNDIALS' own objects through their ops tables
 * (docs/model.md#cvode-arithmetic). Same results, bit for bit, as SUNDIALS' routines. */
#ifndef DYN_CVODE_OPS_H
#define DYN_CVODE_OPS_H

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nvector.h>

/* v must be a serial N_Vector; its clones inherit the table */
void dyn_cv_fast_vector(N_Vector v);
/* A a dense SUNMatrix, LS the dense solver (SUNLinSol_Dense) made on it */
void dyn_cv_fast_dense(SUNMatrix A, SUNLinearSolver LS);

#ifdef DYN_CV_HAVE_KLU
/* A a CSC SUNSparseMatrix (the KLU path): zero, copy, c A + I, clone */
void dyn_cv_fast_sparse(SUNMatrix A);
#endif

#endif
