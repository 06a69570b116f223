/* sim.h -- the simulation core in plain C (no Simbody): definition defaults and checks, the
 * name tables, the per-sim bookkeeping a dyn_sim carries beside its Simbody system (excitations,
 * the discontinuities of the inputs, warnings, muscle parameters), and the muscle part of the
 * ODE and its Jacobian. ode.c, api.c, c_api/shim/sim.cpp and inverse.cpp are the users;
 * src/sim/README.md describes the split. Internal: never installed. */
#ifndef DYN_SIM_H
#define DYN_SIM_H

#include "common/dyn_internal.h"
#include "dynsim.h"
#include "model/handle.h"
#include "muscle/muscle.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- simulation definitions and names (def.c) ------------------------------------------- */

/* the def's magic (dyn_sim_def_default) */
enum { DYN_SIM_DEF_MAGIC = 0x51de };
/* what dyn_sim_create refuses before building anything: a NULL model, an uninitialised def,
 * an unknown integrator or an accuracy outside (0, 1), a model with no coordinate */
dyn_status dyn_sim_check_def(const dyn_model *m, const dyn_sim_def *d, dyn_error *err);
/* the parameters muscle im gets under `law`: the resolved muscle's (state.c) with the muscle
 * file's Thelen 2003 dynamic parameters (docs/muscle-laws.md) */
dyn_muscle_params dyn_sim_muscle_params(const dyn_model *m, int im, dyn_muscle_law law);

/* ---- the per-sim core (core.c) ---------------------------------------------------------- */

/* one muscle's outputs at one evaluation (the shim keeps the last one per muscle as a Simbody
 * cache entry) */
typedef struct dyn_muscle_eval {
  double e, adot, lmdot, lmt, F; /* excitation; da/dt 1/s, dlm/dt m/s; lmt m; tension N */
  dyn_muscle_out out;
} dyn_muscle_eval;

/* The part of a dyn_sim that needs no Simbody: its def, its muscles, the input bookkeeping,
 * the warnings and the error detail of dyn_sim_error. */
typedef struct dyn_simcore {
  const dyn_model *m;
  dyn_sim_def def;            /* the caller's, its discontinuity list copied into breaks */
  int nmuscle;                /* muscles with states: the model's with def.muscles, else 0 */
  dyn_muscle_params *params;  /* (nmuscle) */
  double *exc;                /* (model nmuscle) excitations of the last evaluation */
  double exc_t;               /* their input time (NaN: none held) */
  int exc_time_only;          /* 1: no muscle's file excitation is a function of a gencoord, so
                                 the excitations at one input time can be reused */
  int callback_failed;        /* a user callback returned non-zero in this step */
  int *active_points;         /* (model nmuscle) active path points after the last step, -1 */
  double *breaks;             /* (nbreak) known input discontinuities, sorted, merged */
  int nbreak;
  double clamp_t;             /* inputs are evaluated at min(t, clamp_t) (their left limit) */
  /* CVODE root functions q - knot of gencoord-abscissa step excitations (muscle and knot of
   * each), and per muscle the abscissa its excitation is held at until the next root (NaN: q) */
  int nroot;
  int *root_m, *root_k;       /* (nroot) */
  double *lock_x;             /* (model nmuscle) */
  dyn_segment_load *loads;    /* (def.nload) the load callback's last loads */
  /* Activations in closed form (docs/model.md#exact-activation): per muscle whether its
   * activation is exact (model 4 law, the muscle file's excitation constant between the known
   * discontinuities), and the anchor (t0, a0) it is exact from; set by dyn_simcore_anchor at
   * every (re)start of the integrator (anchor_t NaN: none yet, every activation integrated) */
  unsigned char *exact_act;   /* (model nmuscle) */
  double *act0;               /* (model nmuscle) */
  double anchor_t;
  int nexact;
  long warnings[DYN_WARN_COUNT];
  dyn_error err;
} dyn_simcore;

/* the core of a sim of m under def d (checked by dyn_sim_check_def): muscle parameters (each
 * law known, each parameter set valid), excitation memo, discontinuities; DYN_ERR_BAD_ARG or
 * DYN_ERR_NOMEM in err. dyn_simcore_free after success and failure alike. */
dyn_status dyn_simcore_init(dyn_simcore *c, const dyn_model *m, const dyn_sim_def *d,
                            dyn_error *err);
void dyn_simcore_free(dyn_simcore *c);
/* fill c->err and return code */
dyn_status dyn_simcore_fail(dyn_simcore *c, dyn_status code, const char *fmt, ...)
    DYN_PRINTF(3, 4);

/* Half-width of a discontinuity b (s): while approaching b, inputs are evaluated at
 * b - dyn_sim_break_delta(b). Discontinuities closer than twice this are merged. */
double dyn_sim_break_delta(double b);
/* the first known discontinuity after t (one within 2 break_delta of t counts as reached),
 * INFINITY if none */
double dyn_simcore_next_break(const dyn_simcore *c, double t);
/* The next integration segment of a step from t to tout: its end *te (the next discontinuity
 * inside, or tout), whether the integrator must restart there (*restart: a discontinuity is at
 * *te or within 2 break_delta of tout; none when no discontinuity is left), and the
 * integrator's hard limit *limit (never past the next discontinuity). Sets c->clamp_t. */
void dyn_simcore_segment(dyn_simcore *c, double t, double tout, double *te, int *restart,
                         double *limit);
/* the root functions at q (nq): per root j, the abscissa of its muscle's gencoord step
 * excitation minus its knot (docs/model.md#integrators) */
void dyn_simcore_roots(const dyn_simcore *c, const double *q, double *g);
/* Hold each root muscle's excitation on the piece its abscissa is in at q, so no step sees its
 * jump (the root ends the segment first); after a root, dirs (Nullable: +1/-1/0 per root
 * function) put the muscles at that knot on the piece they enter. */
void dyn_simcore_lock_pieces(dyn_simcore *c, const double *q, const int *dirs);
/* the time inputs are evaluated at for integrator time t: min(t, clamp_t) */
double dyn_simcore_input_time(const dyn_simcore *c, double t);

/* Every muscle's excitation at time t (and q, for gencoord abscissae; nq), clamped to [0, 1]
 * (clamps counted as DYN_WARN_EXCITATION_CLAMP): the def's callback or the muscle file's
 * pulses and functions. NULL when the callback failed (c->callback_failed set). */
const double *dyn_simcore_excitations(dyn_simcore *c, double t, const double *q);
/* Muscle im at time t with moment arms r (nq) at (q, u) and path length lmt, states (a, lm):
 * lengthening velocity vmt = -sum r_j u_j, excitation, tension and state derivatives into
 * *out. DYN_ERR_CALLBACK when the excitation callback failed, DYN_ERR_STEP for a non-finite
 * result. */
dyn_status dyn_simcore_muscle(dyn_simcore *c, int im, double t, const double *q,
                              const double *u, const double *r, double lmt, double a, double lm,
                              dyn_muscle_eval *out);
/* Anchor the exact activations (docs/model.md#exact-activation) at time t to the activation
 * states y[first[im]] of the state y the integrator (re)starts from at t. */
void dyn_simcore_anchor(dyn_simcore *c, double t, const double *y, const int *first);
/* 1 when muscle im's activation is exact (and anchored): the integrated activation state is
 * then not used by the right-hand side and needs no error control */
int dyn_simcore_activation_is_exact(const dyn_simcore *c, int im);
/* the activation muscle im has at time t: the closed form from the anchor when exact, else a
 * (the integrated state) */
double dyn_simcore_activation(dyn_simcore *c, int im, double t, double a);
/* Muscle im's Jacobian columns by forward differences of the muscle model alone at excitation
 * e, moment arms r and rates u (nq: vmt = -sum r_j u_j), path length lmt:
 * J[0..2] = d(adot, lmdot, F)/da, J[3..5] = d(adot, lmdot, F)/dlm (steps h = sqrt(eps)
 * max(1, |a|) and sqrt(eps) max(L0, |lm|)) */
void dyn_simcore_muscle_jacobian(const dyn_simcore *c, int im, double e, const double *r,
                                 const double *u, double lmt, double a, double lm, double J[6]);
/* Columns 0 .. ncol-1 of the Jacobian of f (n states) at (t, y), f(t, y) = fy, by forward
 * differences with h = sqrt(eps) max(1, |y_c|), column-major into J (n x n); the first non-zero
 * return of f is returned */
int dyn_sim_fd_columns(int (*f)(double t, const double *y, double *ydot, void *ud), void *ud,
                       double t, const double *y, const double *fy, int n, int ncol, double *J);
/* the initial coordinates and speeds (nq each) of the def: q0 or the defaults, u0 or 0 */
void dyn_simcore_initial_state(const dyn_simcore *c, double *q, double *u);
/* the torque callback's generalized forces at (t, q, u) into tau (nq, zeroed first);
 * DYN_ERR_CALLBACK when it fails (c->callback_failed set) */
dyn_status dyn_simcore_torques(dyn_simcore *c, double t, const double *q, const double *u,
                               double *tau);
/* the load callback's segment loads at t into c->loads (def.nload, zeroed first) */
dyn_status dyn_simcore_loads(dyn_simcore *c, double t);
/* Muscle im's fibre length in equilibrium at path length lmt and activation state a (clamped
 * to [0, 1]) into *lm; under DYN_EQUILIBRIUM_PIPELINE the file's passive curve where it has a
 * clean root (counted as DYN_WARN_EQUILIBRIUM_FALLBACK when not), a slack tendon counted as
 * DYN_WARN_FIBER_CLAMP; errors in c->err */
dyn_status dyn_simcore_equilibrate(dyn_simcore *c, int im, double lmt, double a, double *lm);
/* after a step: muscle im's path has n active points (a change counts DYN_WARN_PATH_SWITCH) */
void dyn_simcore_path_points(dyn_simcore *c, int im, int n);

/* The sparsity pattern (CSC) of the ODE Jacobian with n states, nQ q's then nU u's, and muscle
 * k's (a, lm) at y indices first[k], first[k] + 1: q and u columns have every q and u row and
 * muscle k's two rows where dep[k nU + i] is set for the column's mobility i (the q column
 * i < nQ, the u column nQ + i; dep (nmuscle x nU) Nullable: every row, and needs nQ == nU
 * otherwise); a muscle state's column has the u rows and its muscle's own two rows.
 * colptr (n + 1), rowind (capacity n n). */
void dyn_sim_jacobian_pattern(int n, int nQ, int nU, const int *first, int nmuscle,
                              const char *dep, int *colptr, int *rowind);

/* ---- inverse dynamics (def.c) ----------------------------------------------------------- */

/* the arguments of dyn_model_calc_inverse_dynamics: DYN_ERR_BAD_ARG (in err) for an
 * uninitialised def, a NULL array, a negative count, a wrong nq or reaction joint */
dyn_status dyn_inverse_check_args(const dyn_model *m, const dyn_inverse_def *d, int nframe,
                                  const double *q, const double *u, const double *udot, int nq,
                                  const double *tau, dyn_error *err);
/* frame f's q, u and udot (nq each) are finite, else DYN_ERR_BAD_ARG naming the coordinate */
dyn_status dyn_inverse_check_frame(const dyn_model *m, int f, const double *q, const double *u,
                                   const double *a, dyn_error *err);

#ifdef __cplusplus
}
#endif

#endif
