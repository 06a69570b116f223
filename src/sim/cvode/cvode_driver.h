/* cvode_driver.h -- a small CVODE (SUNDIALS 6) driver in its own shared library.
 *
 * Why a separate library: libSimTKmath exports an old private copy of SUNDIALS symbols; linked
 * into one object with CVODE 6 they clash (docs/model.md#simbody-sundials-clash). This library
 * links the SUNDIALS static archives with hidden visibility and --exclude-libs, exporting only
 * dyn_cv_*. BDF, Newton iteration, dense direct linear solver with difference-quotient Jacobian,
 * or a user Jacobian, dense or on a sparse pattern (KLU, when SUNDIALS has it). */
#ifndef DYN_CVODE_DRIVER_H
#define DYN_CVODE_DRIVER_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DYN_CV_EXPORT __attribute__((visibility("default")))

/* Right-hand side: ydot = f(t, y). Return 0 on success, > 0 for a recoverable failure (CVODE
 * retries with a smaller step), < 0 for an unrecoverable one. */
typedef int (*dyn_cv_rhs)(double t, const double *y, double *ydot, void *user_data);

/* Optional Jacobian: J (n x n, column-major: J[j*n + i] = d f_i / d y_j) at (t, y) with
 * fy = f(t, y). Same return convention as dyn_cv_rhs. */
typedef int (*dyn_cv_jac)(double t, const double *y, const double *fy, double *J, void *user_data);

/* Optional root functions: g (nroot values) at (t, y); CVODE stops where one changes sign.
 * Same return convention as dyn_cv_rhs. */
typedef int (*dyn_cv_root)(double t, const double *y, double *g, void *user_data);

typedef struct dyn_cv dyn_cv;

/* CONSTRUCTOR. n states, initial time and state, relative tolerance, absolute tolerances (n).
 * max_step <= 0: no limit. NULL on failure with a message in errbuf. */
DYN_CV_EXPORT dyn_cv *dyn_cv_create(int n, double t0, const double *y0, double rtol,
                                    const double *atol, double max_step, dyn_cv_rhs rhs,
                                    void *user_data, char *errbuf, size_t errlen);
/* Integrate to tout exactly (stop time); y gets the state there. 0 on success, DYN_CV_ROOT
 * when a root function changed sign first (then *t_reached < tout is the root and y the state
 * there), else the CVODE flag (< 0) with a message (time of failure included) in errbuf;
 * *t_reached is the last time reached. */
#define DYN_CV_ROOT 1
DYN_CV_EXPORT int dyn_cv_advance(dyn_cv *cv, double tout, double *t_reached, double *y,
                                 char *errbuf, size_t errlen);
/* Use a user Jacobian instead of CVODE's difference quotients (NULL: back to those). */
DYN_CV_EXPORT int dyn_cv_set_jac(dyn_cv *cv, dyn_cv_jac jac);
/* Recompute the Jacobian at least every `steps` steps (CVODE's default 51), for the linear
 * solver in use (call it after dyn_cv_set_sparse, which attaches a new one). */
DYN_CV_EXPORT int dyn_cv_set_jac_age(dyn_cv *cv, long steps);
/* Sparse direct linear solver (KLU) on a fixed pattern instead of the dense one: jac writes
 * the dense J as dyn_cv_jac does, and only the entries on the pattern are used (CSC: colptr
 * (n + 1), rowind (colptr[n]), rows ascending in each column). -1 when this build has no KLU
 * or on failure (the dense solver then stays). */
DYN_CV_EXPORT int dyn_cv_set_sparse(dyn_cv *cv, dyn_cv_jac jac, const int *colptr,
                                    const int *rowind);
/* A relative tolerance per component (n values) in place of the scalar one of dyn_cv_create:
 * CVODE's error weights become 1 / (rtol_i |y_i| + atol_i) (CVodeWFtolerances). Survives
 * dyn_cv_reinit. 0 on success. */
DYN_CV_EXPORT int dyn_cv_set_rtol(dyn_cv *cv, const double *rtol);
/* Root functions (nroot > 0), kept over dyn_cv_reinit. 0 on success. */
DYN_CV_EXPORT int dyn_cv_set_roots(dyn_cv *cv, int nroot, dyn_cv_root g);
/* After DYN_CV_ROOT: per root function +1 (it rose through zero), -1 (fell), 0 (no root). */
DYN_CV_EXPORT int dyn_cv_root_info(const dyn_cv *cv, int *dirs);
/* Restart from a new state (after the caller changed it). */
DYN_CV_EXPORT int dyn_cv_reinit(dyn_cv *cv, double t0, const double *y0);
DYN_CV_EXPORT long dyn_cv_nrhs(const dyn_cv *cv);
DYN_CV_EXPORT long dyn_cv_nsteps(const dyn_cv *cv);
/* Counters: steps, rhs calls by the integrator, rhs calls for difference-quotient Jacobians,
 * Jacobian evaluations, nonlinear convergence failures, error test failures. */
DYN_CV_EXPORT void dyn_cv_stats(const dyn_cv *cv, long out[6]);
/* DESTRUCTOR. NULL is a no-op. */
DYN_CV_EXPORT void dyn_cv_destroy(dyn_cv *cv);

#ifdef __cplusplus
}
#endif

#endif
