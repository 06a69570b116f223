/* ode.h -- the sim's ODE and its integration in plain C (no Simbody): the state layout y, the
 * right-hand side assembled from the muscles, restraints and callbacks, its structured
 * Jacobian, the CVODE driving (tolerances, sparse pattern, root functions, the advance loop
 * with its stops at input discontinuities) and the step with its failure message
 * (docs/model.md#integrators). What needs the multibody engine goes through a small table of
 * operations (dyn_sim_ops) that c_api/shim/sim.cpp provides over Simbody; tests/model/
 * simode_test.c provides a hand-made one. Internal: never installed. */
#ifndef DYN_SIM_ODE_H
#define DYN_SIM_ODE_H

#include <stddef.h>

#include "sim/cvode/cvode_driver.h"
#include "sim/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The engine's operations. ctx is the table's user data. An operation that returns int returns
 * 0 on success and non-zero when the engine failed (the state may be wild: a Newton trial):
 * -1 a user callback failed, 2 the model cannot be evaluated at the state (a muscle's force or
 * derivative not finite), 1 anything else;
 * where it takes (why, n) it writes the one-line reason there. None may let an exception out. */
typedef struct dyn_sim_ops {
  /* y (n, State order: q's, u's, then z's) into the engine state where it changed, coupled
   * mobilities copied, realized through Velocity; the model coordinates and speeds out (nq) */
  int (*set_y)(void *ctx, const double *y, double *q, double *u);
  /* the engine state's time and y (n), and y (n) back into it at time t (nothing realized) */
  void (*get_y)(void *ctx, double *t, double *y);
  void (*put_y)(void *ctx, double t, const double *y);
  /* the engine state's time; its model coordinates and speeds out (nq each, Nullable) */
  double (*get_qu)(void *ctx, double *q, double *u);
  /* the engine state realized through Position: its model coordinates out (nq), its joint
   * kinematics returned (NULL on failure) */
  const dyn_mkin *(*pose)(void *ctx, double *q, char *why, size_t n);
  /* the joint kinematics at q of the realized state (src/model/kin.c); NULL on failure */
  const dyn_mkin *(*kin)(void *ctx, const double *q);
  /* On the Velocity-realized state: ydot[0 .. nQ) = qdot and ydot[nQ .. nQ + nU) =
   * M^-1 (f - c(q, u)), f the mobility forces mob (nU) plus gravity and the segment loads
   * (nload) as body forces at q */
  int (*accel)(void *ctx, const double *q, const double *mob, const dyn_segment_load *loads,
               int nload, double *ydot);
  /* x = M^-1 g (nU each) on the Velocity-realized state */
  int (*minv)(void *ctx, const double *g, double *x);
  /* the whole ydot (n) at (t, y) through the engine's force elements (a system with
   * constraints, which M^-1 alone ignores); < 0 when a user callback failed */
  int (*full_rhs)(void *ctx, double t, const double *y, double *ydot);
  /* the engine's own integrators (RK-Merson, CPodes): (re)start from the engine state with
   * at most max_steps internal steps per advance; advance it toward te, never past limit, the
   * engine state then where it stopped: 0, 3 at the step limit, 4 when the integrator ended
   * the simulation early, else as above */
  int (*simbody_start)(void *ctx, int max_steps, char *why, size_t n);
  int (*simbody_advance)(void *ctx, double te, double limit, char *why, size_t n);
  /* their right-hand sides so far (realizations), over every restart */
  long (*simbody_rhs)(void *ctx);
  /* On the engine state realized through Acceleration (src/sim/api.c): the coordinates'
   * accelerations (nq); the reaction of joint ij at q with tensions F (Nullable, nmuscle) and
   * loads L (nload, Nullable), muscle_part Nullable (nmuscle x 3). Failures are reported in
   * err. (The muscle states are C: the muscle model at the pose's paths, src/sim/api.c.) */
  dyn_status (*udot)(void *ctx, double *udot, dyn_error *err);
  dyn_status (*reaction)(void *ctx, int ij, const double *q, const double *F,
                         const dyn_segment_load *L, int nload, dyn_reaction *out,
                         double *muscle_part, dyn_error *err);
} dyn_sim_ops;

/* The ODE of one sim: y = (q's, u's of the engine state, then z = (a, lm) per muscle). */
typedef struct dyn_simode {
  dyn_simcore *c;
  const dyn_mmodel *mm;
  const dyn_sim_ops *ops;
  void *ctx;
  int n, nQ, nU, nq;     /* states; the engine's q's and u's; model coordinates */
  const int *q_uindex;   /* (nq) the engine q (and u) index of each model coordinate */
  int *first;            /* (c->nmuscle) y index of each muscle's a (lm follows) */
  int *dirs;             /* (c->nroot) scratch: the directions of CVODE's roots */
  int fast;              /* 1: right-hand side through accel (no constraints); 0: full_rhs */
  int started;           /* the engine's integrator was started (simbody_start succeeded) */
  dyn_path *path;        /* the engine's path scratch (one muscle at a time) */
  dyn_cv *cv;            /* CVODE, when it is the integrator (after dyn_simode_start) */
  /* scratch: y, its saved copy at a step's start, CVODE tolerances (n); mobility forces, a
   * generalized force and M^-1 of it (nU); moment arms, coordinates, speeds, forces (nq + 1) */
  double *y, *y0, *atol, *rtol, *mob, *g, *x, *r, *q, *u, *tau;
  /* CVODE's states: y without the exact activations (docs/model.md#exact-activation), ncv of
   * them, cvmap[k] the y index of CVODE's k-th (ncv == n: CVODE has y itself). Scratch for
   * CVODE's callbacks: y and ydot expanded (n), CVODE's y (ncv), the full Jacobian (n x n). */
  int ncv;
  int *cvmap;
  dyn_marms arms;        /* each muscle's length and moment arms at its q (src/model/path.c) */
  double *yf, *ff, *yj, *fj, *ycv, *Jf;
} dyn_simode;

/* The ODE of the sim whose core is c: n states, nQ + nU of them the engine's q's and u's,
 * q_uindex (nq) kept by pointer, first (c->nmuscle) copied, path kept by pointer.
 * DYN_ERR_NOMEM; dyn_simode_free after success and failure alike. */
dyn_status dyn_simode_init(dyn_simode *o, dyn_simcore *c, const dyn_sim_ops *ops, void *ctx,
                           int n, int nQ, int nU, const int *q_uindex, const int *first,
                           int fast, dyn_path *path);
void dyn_simode_free(dyn_simode *o);

/* Muscle im at time t, (q, u) and states (a, lm) with the kinematics K of q: its path (into
 * path), moment arms (into r, nq) and the muscle model's outputs (dyn_simcore_muscle). */
dyn_status dyn_sim_muscle_eval(dyn_simcore *c, const dyn_mkin *K, dyn_path *path, double *r,
                               int im, double t, const double *q, const double *u, double a,
                               double lm, dyn_muscle_eval *out);

/* The right-hand side ydot = f(t, y) (dyn_cv_rhs: user data o): each muscle's tension F as the
 * mobility forces F r (virtual work) and its (adot, lmdot) from the muscle model, restraints
 * and the torque callback as mobility forces, gravity and the load callback's loads as body
 * forces, then accel. 0; > 0 recoverable (an engine failure or a non-finite value); < 0 a user
 * callback failed. */
int dyn_simode_rhs(double t, const double *y, double *ydot, void *o);
/* Its Jacobian (dyn_cv_jac): the q and u columns by forward differences of the right-hand
 * side; muscle k's two columns from that muscle alone, d(udot)/dz_k = M^-1 r_k dF_k/dz_k. */
int dyn_simode_jac(double t, const double *y, const double *fy, double *J, void *o);

/* (Re)start the def's integrator from the engine state: CVODE with its tolerances, Jacobian,
 * root functions and, from 64 states on, the sparse solver; else simbody_start. Errors in
 * o->c->err. */
dyn_status dyn_simode_start(dyn_simode *o);
/* Advance by dt_s > 0 (dyn_sim_step): one segment per known input discontinuity inside, CVODE
 * restarted at each root of a gencoord excitation; after it the path switches are counted and,
 * with enforce_ranges, the gencoord ranges checked. On failure the state is back at the step's
 * start, the integrator restarted, and o->c->err names the last good state. */
dyn_status dyn_simode_step(dyn_simode *o, double dt_s);
/* CVODE's counters (dyn_sim_get_cvode_stats); DYN_ERR_UNSUPPORTED (zeros) with another
 * integrator */
dyn_status dyn_simode_cvode_stats(const dyn_simode *o, dyn_cvode_stats *out);

/* The engine half of a sim (c_api/shim/sim.cpp over Simbody; tests: hand-made ones): open
 * builds h's engine (h->eng) from its core h->c and the ODE over it (dyn_simode_init on h->o),
 * its failure in err; close frees the engine. */
struct dyn_sim_engine;
typedef struct dyn_sim_engine_table {
  dyn_status (*open)(struct dyn_sim *h, dyn_error *err);
  void (*close)(struct dyn_sim_engine *eng);
} dyn_sim_engine_table;

/* The sim handle (dynsim.h): its C half and the engine's. src/sim/api.c creates it
 * (dyn_sim_create_with) and answers the calls through the engine operations. */
struct dyn_sim {
  dyn_simcore c;
  dyn_simode o;
  const dyn_sim_engine_table *engine;
  struct dyn_sim_engine *eng;
  /* the muscle states (c.nmuscle) last computed, at the engine's time ms_t and y ms_y (o.n);
   * ms_ok while they hold: a reaction per joint asks for them again at the same state, and
   * each restart or new state clears it (src/sim/api.c) */
  dyn_muscle_state *ms;
  double *ms_y, ms_t;
  int ms_ok;
};

/* dyn_sim_create over the engine e: the def checked, the core, the engine opened, the def's
 * initial state (dyn_simcore_initial_state, activations a0 or 0) at t0, the muscles
 * equilibrated, the integrator started. NULL with err (Nullable) set on failure. */
dyn_sim *dyn_sim_create_with(const dyn_sim_engine_table *e, const dyn_model *m,
                             const dyn_sim_def *def, dyn_error *err);

#ifdef __cplusplus
}
#endif

#endif
