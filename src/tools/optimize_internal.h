/* optimize_internal.h -- shared internals of the excitation optimizer (src/tools/optimize*.c),
 * never installed. */
#ifndef DYN_OPTIMIZE_INTERNAL_H
#define DYN_OPTIMIZE_INTERNAL_H

#include "dynsim_io.h"
#include "dynsim_optimize.h"

/* the excitation of one muscle that is not optimized, as the muscle file gives it */
typedef struct opt_base_exc {
  int kind;             /* 0 none (e = 0), 1 pulse, 2 function of time */
  double onset_s, offset_s, level;
  dyn_function f;       /* kind 2: deep copy of the muscle file's excitation */
} opt_base_exc;

struct dyn_optimizer {
  dyn_optimize_def def;           /* as given (muscles/coords pointers not kept) */
  char *params_path, *target_path, *jnt_path, *msl_path;
  dyn_model *m;
  int nq, nm;                     /* model sizes */
  int nopt;                       /* optimized muscles */
  int im[DYN_OPTIMIZE_MAX_MUSCLES];   /* their model indices */
  char *mname[DYN_OPTIMIZE_MAX_MUSCLES];
  int ncoord;
  int iq[DYN_OPTIMIZE_MAX_COORDS];    /* compared coordinates, model indices */
  char *cname[DYN_OPTIMIZE_MAX_COORDS];
  double *user_per_si;            /* (nq) file unit per SI unit */
  opt_base_exc *base;             /* (nm) */
  double x0[3 * DYN_OPTIMIZE_MAX_MUSCLES]; /* the muscle file's pulses */
  /* initial state and run settings from the params file */
  double *q0, *u0, *a0, *lm0;     /* (nq), (nq), (nm), (nm); a0/lm0 NULL when not given */
  double t0_s, step_s;
  int integrator;
  double tol_search, tol_final;
  /* target rows (t >= t0_s), degrees */
  int nrow;
  double *t;                      /* (nrow) s */
  double *qt, *ut;                /* (nrow x ncoord) deg, deg/s */
  double t1_s;                    /* last target time */
};

/* map the unit-cube search variables u (3 nopt) to x = (onset, offset, level) per muscle */
void dyn_opt_u_to_x(const dyn_optimizer *o, const double *u, double *x);
/* and back (x clipped first); used for the start point */
void dyn_opt_x_to_u(const dyn_optimizer *o, const double *x, double *u);

/* dyn_optimizer_evaluate over the first nrow_max target rows only (the horizon stages) */
dyn_status dyn_opt_evaluate_rows(const dyn_optimizer *o, const double *x, int nx,
                                 int accuracy_final, int nrow_max, dyn_optimize_eval *out,
                                 dyn_error *err);
/* the same, also filling resid (nrow_max x ncoord, deg): q_sim - q_target per row and
 * coordinate (rows not reached by a failed simulation are left unchanged) */
dyn_status dyn_opt_evaluate_resid(const dyn_optimizer *o, const double *x, int nx,
                                  int accuracy_final, int nrow_max, double *resid,
                                  dyn_optimize_eval *out, dyn_error *err);
/* Levenberg-Marquardt polish of u (unit cube, nx) on the angle residuals of the first nrow
 * target rows
 * (optimize_lm.c); deterministic for any nthread; at most budget evaluations; updates u and
 * *f (objective, deg) when it improves; counts evaluations and failures. */
dyn_status dyn_opt_lm(const dyn_optimizer *o, int nrow, double *u, double *f, long budget,
                      int nthread, long *evals, long *failures, dyn_error *err);
/* check a def's fields (optimize.c) */
dyn_status dyn_opt_check_def(const dyn_optimize_def *d, dyn_error *err);

#endif
