/* cmaes_glue.h -- the C side of the pagmo CMA-ES glue (cmaes_pagmo.cpp), never installed. */
#ifndef DYN_CMAES_GLUE_H
#define DYN_CMAES_GLUE_H

/* Evaluate n points x (n x dim, unit cube) into f (n); return nonzero to stop the run. */
typedef int (*dyn_opt_batch_fn)(void *ud, int n, int dim, const double *x, double *f);

typedef struct dyn_opt_cmaes_def {
  int dim;          /* variables, all in [0, 1] */
  int lambda;       /* offspring per generation (population size), >= 5 */
  double sigma0;    /* initial step size, in units of the cube */
  double ftol, xtol; /* pagmo's stopping tolerances (objective spread, step size) */
  unsigned seed;
  long max_evals;   /* budget of this run; whole generations only */
} dyn_opt_cmaes_def;

/* One CMA-ES run from the mean x0 (dim) whose objective is f0. Writes the best point seen and
 * its objective (the start if nothing beat it) and the evaluations made. Returns 0 (pagmo's
 * own stop or the budget), 1 (fn asked to stop), -1 (an exception in pagmo) or -2 (the pagmo
 * module could not be loaded: dyn_opt_cmaes_load_error says why).
 *
 * pagmo lives in its own module, libdynsim_pagmo.so (cmaes_pagmo.cpp, whose entry point is
 * dyn_opt_cmaes_run_impl), which cmaes_load.c opens on the first CMA-ES run: loading libpagmo
 * (its static initialisers, boost and TBB) costs about 50 ms, which every process that links
 * libdynsim paid before the first frame, whether it optimized or not. */
int dyn_opt_cmaes_run(const dyn_opt_cmaes_def *d, const double *x0, double f0,
                      dyn_opt_batch_fn fn, void *ud, double *xbest, double *fbest, long *evals);
const char *dyn_opt_cmaes_load_error(void);

#endif
