/* ode.c -- the sim's ODE, its Jacobian and its integration by CVODE (ode.h), over the engine
 * operations of c_api/shim/sim.cpp (docs/model.md#integrators). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/ode.h"

/* CVODE tolerance of the activations relative to the run's accuracy (relative and absolute;
 * docs/model.md#integrators). At 1 the activation error on a smooth decay reached 3.0e-6 at
 * accuracy 1e-6; issue 18 asks for 1e-7. Measured (tests/unit/discontinuity_test.c): 1/100
 * gives 1.7e-7 at worst, 1/300 6.4e-8, 1/1000 9.9e-9. */
static const double kActivationTol = 1.0 / 1000;

/* From this many states on (q, u and muscle states), CVODE solves its Newton systems with the
 * sparse direct solver (KLU) on the Jacobian's pattern (dyn_sim_jacobian_pattern): a muscle's
 * states enter only its own derivatives and the accelerations, so for many muscles most of the
 * matrix is zero. Below it the dense solver is cheaper (the kick has 18 states). */
enum { kSparseMinStates = 64 };

/* CVODE's default Jacobian age (steps) */
enum { kJacobianAge = 51 };

/* CVODE root restarts within one step before the step fails (an excitation jumping without end) */
enum { kMaxRootsPerStep = 1000000 };
/* internal steps of RK-Merson or CPodes between two stops (a report or an excitation edge): at
 * 1e-6 and 10-ms reports the kick takes about 10, body40 with RK-Merson about 15 (741
 * right-hand sides in 0.1 s). As CVODE's own limit (cvode_driver.c): an extreme state (a
 * fuzzed 1e12 deg/s against a stiff restraint) or an accuracy too tight for it must fail, not
 * run for ever. */
enum { kSimbodyStepLimit = 20000 };

dyn_status dyn_simode_init(dyn_simode *o, dyn_simcore *c, const dyn_sim_ops *ops, void *ctx,
                           int n, int nQ, int nU, const int *q_uindex, const int *first,
                           int fast, dyn_path *path) {
  memset(o, 0, sizeof *o);
  o->c = c;
  o->mm = &c->m->mm;
  o->ops = ops;
  o->ctx = ctx;
  o->n = n;
  o->nQ = nQ;
  o->nU = nU;
  o->nq = o->mm->nq;
  o->q_uindex = q_uindex;
  o->fast = fast;
  o->path = path;
  const size_t nd = 4 * (size_t)n + 3 * (size_t)nU + 4 * ((size_t)o->nq + 1);
  o->y = malloc(sizeof(double) * nd);
  o->first = malloc(sizeof(int) * ((size_t)c->nmuscle + (size_t)c->nroot + 1));
  if (!o->y || !o->first || dyn_marms_init(&o->arms, o->mm) != DYN_OK) return DYN_ERR_NOMEM;
  o->dirs = o->first + c->nmuscle;
  o->y0 = o->y + n;
  o->atol = o->y0 + n;
  o->rtol = o->atol + n;
  o->mob = o->rtol + n;
  o->g = o->mob + nU;
  o->x = o->g + nU;
  o->r = o->x + nU;
  o->q = o->r + o->nq + 1;
  o->u = o->q + o->nq + 1;
  o->tau = o->u + o->nq + 1;
  for (int im = 0; im < c->nmuscle; im++) o->first[im] = first[im];
  return DYN_OK;
}

void dyn_simode_free(dyn_simode *o) {
  dyn_cv_destroy(o->cv);
  dyn_marms_free(&o->arms);
  free(o->y);
  free(o->first);
  free(o->cvmap);
  free(o->yf);
  memset(o, 0, sizeof *o);
}

/* muscle im's path length at q, its moment arms into o->r (nq): kept per muscle while q over
 * its coordinate list is unchanged (dyn_marms, src/model/path.c), else from its path at K */
static double muscle_arms(dyn_simode *o, const dyn_mkin *K, int im, const double *q) {
  double L;
  const double *kept = dyn_marms_get(&o->arms, o->mm, im, q, &L);
  if (kept) {
    memcpy(o->r, kept, sizeof(double) * (size_t)o->nq);
    return L;
  }
  dyn_path_eval(o->mm, K, im, q, o->path);
  dyn_path_moment_arms(o->mm, K, o->path, o->r);
  dyn_marms_put(&o->arms, o->mm, im, q, o->path->length, o->r);
  return o->path->length;
}

/* g (nU, engine order) += f r of muscle im, over its coordinate list (r is exactly 0 off it) */
static void add_arms(const dyn_simode *o, int im, double f, double *g) {
  const dyn_mmuscle *M = &o->mm->muscle[im];
  for (int k = 0; k < (M->coord ? M->ncoord : o->nq); k++) {
    const int j = M->coord ? M->coord[k] : k;
    g[o->q_uindex[j]] += f * o->r[j];
  }
}

dyn_status dyn_sim_muscle_eval(dyn_simcore *c, const dyn_mkin *K, dyn_path *path, double *r,
                               int im, double t, const double *q, const double *u, double a,
                               double lm, dyn_muscle_eval *out) {
  const dyn_mmodel *mm = &c->m->mm;
  dyn_path_eval(mm, K, im, q, path);
  dyn_path_moment_arms(mm, K, path, r);
  return dyn_simcore_muscle(c, im, t, q, u, r, path->length, a, lm, out);
}

/* the generalized forces tau (nq, per model coordinate) added to the mobility forces */
static void add_mobility(const dyn_simode *o, const double *tau) {
  for (int j = 0; j < o->nq; j++) o->mob[o->q_uindex[j]] += tau[j];
}

/* The right-hand side through the engine's operators on a state realized only through
 * Velocity; no force element runs (docs/model.md#integrators). */
static int fast_rhs(dyn_simode *o, double t, const double *y, double *ydot) {
  dyn_simcore *c = o->c;
  if (o->ops->set_y(o->ctx, y, o->q, o->u) != 0) return 1;
  const dyn_mkin *K = o->ops->kin(o->ctx, o->q);
  if (!K) return 1;
  for (int i = 0; i < o->nU; i++) o->mob[i] = 0;
  for (int i = o->nQ + o->nU; i < o->n; i++) ydot[i] = 0;
  /* muscles: the tension as the mobility forces F r, the states' derivatives */
  for (int im = 0; im < c->nmuscle; im++) {
    const int ia = o->first[im];
    dyn_muscle_eval ev;
    const double L = muscle_arms(o, K, im, o->q);
    const dyn_status rc = dyn_simcore_muscle(c, im, t, o->q, o->u, o->r, L, y[ia], y[ia + 1], &ev);
    if (rc == DYN_ERR_CALLBACK) return -1;
    if (rc != DYN_OK) return 1;  /* non-finite: CVODE cuts the step */
    add_arms(o, im, ev.F, o->mob);
    ydot[ia] = ev.adot;
    ydot[ia + 1] = ev.lmdot;
  }
  /* restraints, then the torque callback, as mobility forces; the load callback's loads */
  dyn_mmodel_restraints(o->mm, o->q, o->tau);
  add_mobility(o, o->tau);
  if (c->def.torque) {
    if (dyn_simcore_torques(c, t, o->q, o->u, o->tau) != DYN_OK) return -1;
    add_mobility(o, o->tau);
  }
  const int nload = c->def.load && c->def.nload > 0 ? c->def.nload : 0;
  if (nload > 0 && dyn_simcore_loads(c, t) != DYN_OK) return -1;
  return o->ops->accel(o->ctx, o->q, o->mob, c->loads, nload, ydot) != 0;
}

int dyn_simode_rhs(double t, const double *y, double *ydot, void *ud) {
  dyn_simode *o = ud;
  const int rc = o->fast ? fast_rhs(o, t, y, ydot) : o->ops->full_rhs(o->ctx, t, y, ydot);
  if (rc != 0) return rc;  /* trial Newton states can be wild (docs/model.md#integrators) */
  for (int i = 0; i < o->n; i++) {
    if (!isfinite(ydot[i])) return 1;  /* recoverable: CVODE cuts the step */
  }
  return 0;
}

/* Jacobian columns of muscle k's (a, lm): only muscle k's own derivatives and the
 * accelerations depend on them; d(udot)/dz_k = M^-1 r_k dF_k/dz_k because muscle k enters the
 * equations of motion only as the generalized force F_k r_k (r_k = moment arms, a function of
 * q), and d(adot, lmdot, F)/dz_k are difference quotients of the muscle model alone
 * (dyn_simcore_muscle_jacobian). */
static int jac_muscle_columns(dyn_simode *o, double t, const double *y, double *J) {
  dyn_simcore *c = o->c;
  if (o->ops->set_y(o->ctx, y, o->q, o->u) != 0) return 1;
  const double *e = dyn_simcore_excitations(c, t, o->q);
  const dyn_mkin *K = e ? o->ops->kin(o->ctx, o->q) : NULL;
  if (!K) return 1;
  for (int im = 0; im < c->nmuscle; im++) {
    const double L = muscle_arms(o, K, im, o->q);
    const int ia = o->first[im];
    double dz[6];
    const double a = dyn_simcore_activation(c, im, t, y[ia]); /* docs/model.md#exact-activation */
    dyn_simcore_muscle_jacobian(c, im, e[im], o->r, o->u, L, a, y[ia + 1], dz);
    for (int i = 0; i < o->nU; i++) o->g[i] = 0;
    add_arms(o, im, 1.0, o->g);
    if (o->ops->minv(o->ctx, o->g, o->x) != 0) return 1;  /* d(udot)/dF_k */
    for (int col = 0; col < 2; col++) {
      double *Jc = J + (size_t)(ia + col) * o->n;
      Jc[ia] = dz[3 * col];
      Jc[ia + 1] = dz[3 * col + 1];
      for (int j = 0; j < o->nU; j++) Jc[o->nQ + j] = o->x[j] * dz[3 * col + 2];
    }
  }
  return 0;
}

/* The Jacobian by structure (CVODE otherwise spends n right-hand sides per Jacobian on
 * difference quotients): q and u columns by forward differences (nQ + nU right-hand sides),
 * the muscle columns above. */
int dyn_simode_jac(double t, const double *y, const double *fy, double *J, void *ud) {
  dyn_simode *o = ud;
  for (size_t k = 0; k < (size_t)o->n * o->n; k++) J[k] = 0;
  const int rc = dyn_sim_fd_columns(dyn_simode_rhs, o, t, y, fy, o->n, o->nQ + o->nU, J);
  return rc != 0 ? rc : jac_muscle_columns(o, t, y, J);
}

/* model coordinates (and speeds, Nullable) of y */
static void y_to_qu(const dyn_simode *o, const double *y, double *q, double *u) {
  for (int i = 0; i < o->nq; i++) {
    q[i] = y[o->q_uindex[i]];
    if (u) u[i] = y[o->nQ + o->q_uindex[i]];
  }
}

/* CVODE root functions (dyn_simcore_roots): the abscissa of each gencoord step excitation
 * minus one of its knots */
static int cvode_root(double t, const double *y, double *g, void *ud) {
  dyn_simode *o = ud;
  (void)t;
  y_to_qu(o, y, o->q, NULL);
  dyn_simcore_roots(o->c, o->q, g);
  return 0;
}

/* hold each root muscle's excitation on its current piece (dyn_simcore_lock_pieces) at the
 * state in o->y */
static void lock_pieces(dyn_simode *o, const int *dirs) {
  y_to_qu(o, o->y, o->q, NULL);
  dyn_simcore_lock_pieces(o->c, o->q, dirs);
}

/* ---- CVODE's states: y without the exact activations ------------------------------------ */

/* CVODE's y (ncv) into the full y (n): the exact activations stay at their values in o->y (the
 * anchor's, which no right-hand side reads; constant, so the engine state keeps them) */
static void expand_y(const dyn_simode *o, const double *ycv, double *y) {
  memcpy(y, o->y, sizeof(double) * (size_t)o->n);
  for (int k = 0; k < o->ncv; k++) y[o->cvmap[k]] = ycv[k];
}

static int cv_rhs(double t, const double *ycv, double *ydotcv, void *ud) {
  dyn_simode *o = ud;
  expand_y(o, ycv, o->yf);
  const int rc = dyn_simode_rhs(t, o->yf, o->ff, o);
  for (int k = 0; rc == 0 && k < o->ncv; k++) ydotcv[k] = o->ff[o->cvmap[k]];
  return rc;
}

/* the full Jacobian at the expanded state, then CVODE's rows and columns of it (the exact
 * activations' rows and columns are zero: nothing reads them, and their rates depend on t only) */
static int cv_jac(double t, const double *ycv, const double *fycv, double *Jcv, void *ud) {
  dyn_simode *o = ud;
  expand_y(o, ycv, o->yj);
  for (int i = 0; i < o->n; i++) o->fj[i] = 0;
  for (int k = 0; k < o->ncv; k++) o->fj[o->cvmap[k]] = fycv[k];
  const int rc = dyn_simode_jac(t, o->yj, o->fj, o->Jf, o);
  for (int l = 0; rc == 0 && l < o->ncv; l++) {
    const double *col = o->Jf + (size_t)o->cvmap[l] * o->n;
    for (int k = 0; k < o->ncv; k++) Jcv[(size_t)l * o->ncv + k] = col[o->cvmap[k]];
  }
  return rc;
}

/* CVODE's states (cvmap, ncv) and scratch; ncv = n when no activation is exact */
static dyn_status cv_states(dyn_simode *o) {
  dyn_simcore *c = o->c;
  const int n = o->n;
  o->cvmap = malloc(sizeof(int) * (size_t)n);
  if (!o->cvmap) return DYN_ERR_NOMEM;
  char *skip = calloc((size_t)n, 1);
  if (!skip) return DYN_ERR_NOMEM;
  for (int im = 0; im < c->nmuscle; im++) skip[o->first[im]] = dyn_simcore_activation_is_exact(c, im);
  o->ncv = 0;
  for (int i = 0; i < n; i++) {
    if (!skip[i]) o->cvmap[o->ncv++] = i;
  }
  free(skip);
  if (o->ncv == n) return DYN_OK;
  o->yf = malloc(sizeof(double) * (5 * (size_t)n + (size_t)n * n));
  if (!o->yf) return DYN_ERR_NOMEM;
  o->ff = o->yf + n;
  o->yj = o->ff + n;
  o->fj = o->yj + n;
  o->ycv = o->fj + n;
  o->Jf = o->ycv + n;
  return DYN_OK;
}

/* y (n) into CVODE's states (ncv) */
static const double *to_cv(dyn_simode *o, const double *y) {
  if (o->ncv == o->n) return y;
  for (int k = 0; k < o->ncv; k++) o->ycv[k] = y[o->cvmap[k]];
  return o->ycv;
}

static void set_sparse(dyn_simode *o) {
  const int n = o->n, m = o->ncv;
  int *colptr = malloc(sizeof(int) * ((size_t)n + 1 + (size_t)n * n + (size_t)n));
  if (!colptr) return;  /* the dense solver stays */
  int *rowind = colptr + n + 1, *inv = rowind + (size_t)n * n;
  /* a muscle's rows depend on the q and u of the coordinates it crosses (and its excitation's) */
  const int nm = o->c->nmuscle, nU = o->nU;
  char *dep = o->nQ == nU ? malloc((size_t)nm * nU + 1) : NULL;
  for (int im = 0; dep && im < nm; im++) {
    const dyn_mmuscle *M = &o->mm->muscle[im];
    char *d = dep + (size_t)im * nU;
    memset(d, M->coord ? 0 : 1, (size_t)nU);
    for (int k = 0; M->coord && k < M->ncross; k++) d[o->q_uindex[M->cross[k]]] = 1;
    if (M->excitation_iq >= 0) d[o->q_uindex[M->excitation_iq]] = 1;
  }
  dyn_sim_jacobian_pattern(n, o->nQ, nU, o->first, nm, dep, colptr, rowind);
  free(dep);
  if (m < n) {  /* the pattern of CVODE's rows and columns, in place (rows stay ascending) */
    for (int i = 0; i < n; i++) inv[i] = -1;
    for (int k = 0; k < m; k++) inv[o->cvmap[k]] = k;
    int nnz = 0;
    for (int l = 0; l < m; l++) {
      const int from = colptr[o->cvmap[l]], to = colptr[o->cvmap[l] + 1];
      colptr[l] = nnz;
      for (int p = from; p < to; p++) {
        if (inv[rowind[p]] >= 0) rowind[nnz++] = inv[rowind[p]];
      }
    }
    colptr[m] = nnz;
  }
  dyn_cv_set_sparse(o->cv, m < n ? cv_jac : dyn_simode_jac, colptr, rowind);
  free(colptr);
}

/* a new CVODE from the state in o->y at t: fiber lengths (~0.1 m) get a tighter absolute
 * tolerance than angles (~1 rad), integrated activations a tighter relative and absolute one
 * (kActivationTol); exact activations are not CVODE's states (cv_states) */
static dyn_status create_cvode(dyn_simode *o, double t) {
  dyn_simcore *c = o->c;
  const double acc = c->def.accuracy;
  for (int i = 0; i < o->n; i++) o->atol[i] = o->rtol[i] = acc;
  for (int im = 0; im < c->nmuscle; im++) {
    const int zi = o->first[im];
    o->atol[zi + 1] = 0.1 * acc;
    o->atol[zi] = o->rtol[zi] = kActivationTol * acc;
  }
  if (cv_states(o) != DYN_OK) return dyn_simcore_fail(c, DYN_ERR_NOMEM, "out of memory");
  const int whole = o->ncv == o->n;
  for (int k = 0; k < o->ncv; k++) {  /* in place: cvmap[k] >= k */
    o->atol[k] = o->atol[o->cvmap[k]];
    o->rtol[k] = o->rtol[o->cvmap[k]];
  }
  char buf[512];
  o->cv = dyn_cv_create(o->ncv, t, to_cv(o, o->y), acc, o->atol, c->def.max_step_s,
                        whole ? dyn_simode_rhs : cv_rhs, o, buf, sizeof buf);
  if (!o->cv) return dyn_simcore_fail(c, DYN_ERR_STEP, "%s", buf);
  if (!c->def.cvode_dq_jacobian) dyn_cv_set_jac(o->cv, whole ? dyn_simode_jac : cv_jac);
  if (dyn_cv_set_rtol(o->cv, o->rtol) != 0 ||
      (c->nroot > 0 && dyn_cv_set_roots(o->cv, c->nroot, cvode_root) != 0)) {
    return dyn_simcore_fail(c, DYN_ERR_STEP, "CVODE per-state tolerances or root functions failed");
  }
  lock_pieces(o, NULL);
  if (!c->def.cvode_dq_jacobian && o->ncv >= kSparseMinStates) set_sparse(o);
  /* Our Jacobian costs nQ + nU right-hand sides (its difference quotients) and a step about
   * 1.3: renewing it at CVODE's default age (51 steps) spent about half of body40's run on
   * Jacobians (92 right-hand sides each). Renewed at least every 2 (nQ + nU) steps, it costs at
   * most about 0.4 of the steps' own right-hand sides; the kick (2 + 2) keeps 51. The age
   * does not touch the error control, only how fast Newton converges (body40, 1 simulated s:
   * 82 -> 30 Jacobians, 5825 -> 5750 right-hand sides; docs/model.md#integrators). */
  if (!c->def.cvode_dq_jacobian) {
    const long age = 2L * (o->nQ + o->nU);
    if (age > kJacobianAge) dyn_cv_set_jac_age(o->cv, age);
  }
  return DYN_OK;
}

/* after an advance to t: the exact activations (docs/model.md#exact-activation) into y (n), in
 * place of the integrated copies no right-hand side reads */
static void exact_activations(dyn_simode *o, double t, double *y) {
  dyn_simcore *c = o->c;
  for (int im = 0; c->nexact > 0 && im < c->nmuscle; im++) {
    y[o->first[im]] = dyn_simcore_activation(c, im, t, y[o->first[im]]);
  }
}

dyn_status dyn_simode_start(dyn_simode *o) {
  double t;
  o->ops->get_y(o->ctx, &t, o->y);
  dyn_simcore_anchor(o->c, t, o->y, o->first);
  if (o->c->def.integrator != DYN_INTEGRATOR_CVODE) {
    char why[512];
    const int rc = o->ops->simbody_start(o->ctx, kSimbodyStepLimit, why, sizeof why);
    if (rc == 2) return dyn_simcore_fail(o->c, DYN_ERR_STEP, "the simulation failed: %s", why);
    if (rc != 0) {
      return dyn_simcore_fail(o->c, DYN_ERR_INTERNAL, "the multibody engine failed: %s", why);
    }
    o->started = 1;
    return DYN_OK;
  }
  if (!o->cv) return create_cvode(o, t);
  if (dyn_cv_reinit(o->cv, t, to_cv(o, o->y)) != 0) {
    return dyn_simcore_fail(o->c, DYN_ERR_STEP, "CVODE re-initialisation failed");
  }
  lock_pieces(o, NULL);
  return DYN_OK;
}

/* CVODE: advance to te, or to a root before it (DYN_CV_ROOT); the engine state gets the time
 * reached (*t) and y; < 0 with CVODE's failure text in buf */
static int cvode_advance(dyn_simode *o, double te, double *t, char *buf, size_t n) {
  const int whole = o->ncv == o->n;
  const int flag = dyn_cv_advance(o->cv, te, t, whole ? o->y : o->ycv, buf, n);
  if (flag < 0) return flag;
  for (int k = 0; !whole && k < o->ncv; k++) o->y[o->cvmap[k]] = o->ycv[k];
  if (flag != DYN_CV_ROOT) *t = te;
  exact_activations(o, *t, o->y);
  o->ops->put_y(o->ctx, *t, o->y);
  return flag;
}

/* a failure of ours inside the advance: its reason into buf, as an engine failure's */
static int advance_fail(char *buf, size_t n, const char *why) {
  dyn_engine_reason(why, buf, n);
  return 2;
}

/* CVODE reached a root of a gencoord excitation's jump at the state's time: restart on its new
 * piece */
static int cvode_root_restart(dyn_simode *o, long *nroot, char *buf, size_t n) {
  dyn_cv_root_info(o->cv, o->dirs);
  if (dyn_simode_start(o) != DYN_OK) return advance_fail(buf, n, o->c->err.message);
  lock_pieces(o, o->dirs);
  if (++*nroot > kMaxRootsPerStep) return advance_fail(buf, n, "excitation jumps without end");
  return 0;
}

/* RK-Merson or CPodes to te exactly (never past limit): 0, or 2 with the reason in buf */
static int simbody_advance(dyn_simode *o, double te, double limit, char *buf, size_t n) {
  const int rc = o->ops->simbody_advance(o->ctx, te, limit, buf, n);
  if (rc == 3) {
    snprintf(buf, n, "%d internal steps without reaching t = %.9g s (extreme state, or accuracy "
             "too tight)", kSimbodyStepLimit, te);
    return 2;
  }
  if (rc != 0 && rc != 4) return 2;
  double ts;
  o->ops->get_y(o->ctx, &ts, o->y);
  if (rc == 4 || fabs(ts - te) > 1e-12 * (1 + fabs(te))) {
    snprintf(buf, n, "%s at t = %.9g s before t = %.9g s", rc == 4 ? "the integrator ended the "
             "simulation" : "the integrator stopped", ts, te);
    return 2;
  }
  if (o->c->nexact > 0) {
    exact_activations(o, ts, o->y);
    o->ops->put_y(o->ctx, ts, o->y);
  }
  return 0;
}

/* Integrate from t to tout, one segment per known discontinuity inside (dyn_simcore_segment):
 * the integrator stops exactly at each and restarts from the same state, so no step spans a
 * jump; CVODE also stops at the roots of gencoord excitations' jumps. 0; 1 with CVODE's failure
 * text in buf; 2 with another failure's reason in buf. */
static int advance(dyn_simode *o, double t, double tout, char *buf, size_t n) {
  dyn_simcore *c = o->c;
  double te, limit;
  long nroot = 0;
  for (int restart;; t = te) {
    dyn_simcore_segment(c, t, tout, &te, &restart, &limit);
    if (o->cv) {
      double treached = t;
      const int flag = cvode_advance(o, te, &treached, buf, n);
      if (flag < 0) return 1;
      if (flag == DYN_CV_ROOT) {
        if (cvode_root_restart(o, &nroot, buf, n) != 0) return 2;
        if (treached < te) {
          te = treached;
          continue;
        }
      }
    } else if (simbody_advance(o, te, limit, buf, n) != 0) {
      return 2;
    }
    if (restart) {
      c->clamp_t = INFINITY;
      if (dyn_simode_start(o) != DYN_OK) return advance_fail(buf, n, c->err.message);
    }
    if (te == tout) return 0;
  }
}

/* a failed step: back to (t0, y0), integrator restarted, the error names the last good state */
static dyn_status step_failed(dyn_simode *o, double t0, int cvode, const char *why) {
  dyn_simcore *c = o->c;
  const dyn_status code = c->callback_failed ? DYN_ERR_CALLBACK : DYN_ERR_STEP;
  c->clamp_t = INFINITY;
  o->ops->put_y(o->ctx, t0, o->y0);
  dyn_simode_start(o);
  char st[512];
  y_to_qu(o, o->y0, o->q, o->u);
  dyn_mmodel_describe_state(o->mm, o->q, o->u, st, sizeof st);
  if (cvode) {
    return dyn_simcore_fail(c, code, "%s; last good state t = %.9g s: %s (deg, deg/s)", why, t0,
                            st);
  }
  return dyn_simcore_fail(c, code, "integration from t = %.9g s failed: %s; state: %s (deg, deg/s)",
                          t0, why, st);
}

dyn_status dyn_simode_step(dyn_simode *o, double dt_s) {
  dyn_simcore *c = o->c;
  dyn_error_clear(&c->err);
  if (!(dt_s > 0) || !isfinite(dt_s)) return dyn_simcore_fail(c, DYN_ERR_BAD_ARG, "dt must be > 0");
  double t0;
  o->ops->get_y(o->ctx, &t0, o->y0);  /* t0 and y0 restore the state after a failure */
  c->callback_failed = 0;
  c->exc_t = NAN;  /* the caller may have changed what the excitation callback returns */
  char buf[1024];
  const int rc = advance(o, t0, t0 + dt_s, buf, sizeof buf);
  if (rc != 0) return step_failed(o, t0, rc == 1, buf);
  c->clamp_t = INFINITY;
  /* conditional path points that switched on or off during the step (counted): a path
   * without wrap objects has exactly its active points, a function of q alone; a wrapping
   * path's tangent points need its geometry at the pose */
  o->ops->get_qu(o->ctx, o->q, NULL);
  const dyn_mkin *K = NULL;
  for (int im = 0; im < c->nmuscle; im++) {
    const dyn_mmuscle *M = &o->mm->muscle[im];
    int n = 0;
    if (M->nwrap == 0) {
      for (int i = 0; i < M->npoint; i++) n += dyn_point_active(&M->points[i], o->q);
    } else {
      if (!K && !(K = o->ops->pose(o->ctx, o->q, buf, sizeof buf))) return step_failed(o, t0, 0, buf);
      dyn_path_eval(o->mm, K, im, o->q, o->path);
      n = o->path->n;
    }
    dyn_simcore_path_points(c, im, n);
  }
  /* docs/formats.md#jnt-gencoords: leaving the range on a side without a restraint stops the run */
  if (!c->def.enforce_ranges) return DYN_OK;
  double t;
  o->ops->get_y(o->ctx, &t, o->y);
  return dyn_mmodel_check_ranges(o->mm, o->q, t, &c->err);
}

dyn_status dyn_simode_cvode_stats(const dyn_simode *o, dyn_cvode_stats *out) {
  memset(out, 0, sizeof *out);
  if (!o->cv) return DYN_ERR_UNSUPPORTED;
  long st[6];
  dyn_cv_stats(o->cv, st);
  out->steps = st[0];
  out->rhs = st[1];
  out->jacobian_rhs = st[2];
  out->jacobians = st[3];
  out->convergence_failures = st[4];
  out->error_test_failures = st[5];
  return DYN_OK;
}
