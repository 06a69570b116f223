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
  int nodes;                      /* def.nodes: 0 = one pulse per muscle, N >= 2 nodes */
  int nper;                       /* design variables per muscle: 3, or nodes */
  int *im;                        /* (nopt) their model indices */
  char **mname;                   /* (nopt) */
  int ncoord;
  int *iq;                        /* (ncoord) compared coordinates, model indices */
  char **cname;                   /* (ncoord) */
  double *user_per_si;            /* (nq) file unit per SI unit */
  opt_base_exc *base;             /* (nm) */
  double *x0;                     /* (nx) the muscle file's pulses */
  /* initial state and run settings from the params file */
  double *q0, *u0, *a0, *lm0;     /* (nq), (nq), (nm), (nm); a0/lm0 NULL when not given */
  double t0_s, step_s, t_end_s; /* start_time, step_size, end_time of the params */
  int integrator;
  double tol_search, tol_final, tol_polish;
  dyn_equilibrium equilibrium;    /* the params' `equilibrium` rule (default model) */
  /* jump times of the muscles not optimized (their pulse edges, time step-function knots),
     declared to every sim with the optimized pulses' edges (dyn_sim_def.discontinuity_s) */
  double *base_jump;
  int nbase_jump;
  /* target rows (t >= t0_s), degrees */
  int nrow;
  double *t;                      /* (nrow) s */
  double *qt, *ut;                /* (nrow x ncoord) deg, deg/s */
  double t1_s;                    /* last target time */
};

/* design variables of an optimizer: nper per optimized muscle */
static inline int dyn_opt_nx(const dyn_optimizer *o) { return o->nper * o->nopt; }
/* time of node k of the nodes parametrization, s */
double dyn_opt_node_time(const dyn_optimizer *o, int k);
/* piecewise-linear excitation through the nodes v (o->nodes values) at t, clipped to [0, 1] */
double dyn_opt_node_excitation(const dyn_optimizer *o, const double *v, double t);

/* map the unit-cube search variables u (nx) to x: (onset, offset, level) per muscle, or the
   node values (u itself, clipped) */
void dyn_opt_u_to_x(const dyn_optimizer *o, const double *u, double *x);
/* and back (x clipped first); used for the start point */
void dyn_opt_x_to_u(const dyn_optimizer *o, const double *x, double *u);

/* dyn_optimizer_evaluate over the first nrow_max target rows only (the horizon stages) */
dyn_status dyn_opt_evaluate_rows(const dyn_optimizer *o, const double *x, int nx,
                                 int accuracy_final, int nrow_max, dyn_optimize_eval *out,
                                 dyn_error *err);
/* the same, also filling resid (Nullable, nrow_max x ncoord, deg): q_sim - q_target per row
 * and coordinate (rows not reached by a failed simulation are left unchanged), and rms_coord
 * (Nullable, ncoord, deg) */
dyn_status dyn_opt_evaluate_resid(const dyn_optimizer *o, const double *x, int nx,
                                  int accuracy_final, int nrow_max, double *resid,
                                  double *rms_coord, dyn_optimize_eval *out, dyn_error *err);
/* Levenberg-Marquardt polish of u (unit cube, nx) on the angle residuals of the first nrow
 * target rows
 * (optimize_lm.c); deterministic for any nthread; at most budget evaluations; stops at
 * deadline (dyn_now_s() value, 0 = none) and once the angle RMS over those rows is at most
 * stop_rms_deg (0 = run to convergence); tick (Nullable) is called before every iteration
 * with the evaluations so far and the current sum of squared residuals (deg^2, nres of them); updates u and
 * *f (objective, deg) when it improves; counts evaluations and failures. */
typedef int (*dyn_opt_lm_tick)(void *ud, long evals, double sumsq, int nres);
dyn_status dyn_opt_lm(const dyn_optimizer *o, int nrow, double *u, double *f, long budget,
                      double stop_rms_deg, int nthread, double deadline, dyn_opt_lm_tick tick,
                      void *tick_ud, long *evals, long *failures, dyn_error *err);
/* q, u, udot (nt x nq, SI) of the target at t_s (optimize_save.c): natural cubic splines
 * through the target angles; coordinates not compared stay at their initial value, at rest */
dyn_status dyn_opt_target_kinematics(const dyn_optimizer *o, const double *t_s, int nt, double *q,
                                     double *u, double *a, dyn_error *err);
/* the muscle file's excitations of all model muscles at t (nm), as the search's simulations
 * use them for the muscles it does not optimize (optimize.c) */
void dyn_opt_base_excitation(const dyn_optimizer *o, double t, int nm, double *e);
/* static optimization pieces (optimize_static.c): inverse of model 4's activation dynamics,
 * e in [0, 1]; least-squares pulse through samples e[k * stride] at t (n), x = (onset, offset,
 * level) */
double dyn_opt_invert_activation(double a, double adot, double c1, double c2, double tau_s);
void dyn_opt_fit_pulse(const double *t, const double *e, int n, int stride, double t_end,
                       double *x);
/* the same through activation samples, the pulse's activation from model 4's dynamics
 * starting at a_start (the fit the guess uses) */
/* least-squares piecewise-linear curve through samples e[k * stride] at t (n): the o->nodes
   node values, clipped to [0, 1], into v */
void dyn_opt_fit_nodes(const dyn_optimizer *o, const double *t, const double *e, int n,
                       int stride, double *v);
void dyn_opt_fit_pulse_activation(const double *t, const double *a, int n, int stride,
                                  double t_end, double a_start, double c1, double c2,
                                  double tau_s, double *x);
/* the parameters (law, constants, curves borrowed from the model) a sim gives model muscle im
   (src/sim/def.c); DYN_ERR_BAD_ARG for a bad index */
struct dyn_muscle_params;
dyn_status dyn_sim_muscle_params_internal(const dyn_model *m, int im, struct dyn_muscle_params *p);
/* check a def's fields (optimize.c) */
dyn_status dyn_opt_check_def(const dyn_optimize_def *d, dyn_error *err);

#endif
