/* simode_test.c -- src/sim/ode.c without Simbody, over a hand-made engine (the dyn_sim_ops table
 * below): the kick model's kinematics and paths from src/model, a constant symmetric mass
 * matrix M, a constant generalized gravity force G, no velocity-dependent forces, and the
 * engine's coordinates in reversed order (q_uindex = {1, 0}), so the model-to-engine mapping is
 * exercised.
 *  1. the right-hand side against a hand derivation: qdot = u; udot = M^-1 (sum_m F_m r_m +
 *     tau_restraint + tau_callback + G), r = -dL/dq by central differences of the path length,
 *     F, adot, lmdot from the muscle model at vmt = -sum r u; a failing torque callback is < 0;
 *  2. the structured Jacobian against central differences of the right-hand side;
 *  3. steps through CVODE (dyn_simode_step) against a fine RK4 of the same right-hand side,
 *     and a failing callback: DYN_ERR_CALLBACK, the state back at the step's start. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "model_fixture.h"
#include "sim/ode.h"

enum { NQ = 2, NMAX = 32 };

typedef struct engine {
  fixture *x;
  double t, y[NMAX];       /* the engine state */
  double M[NQ][NQ], G[NQ]; /* engine order */
  int n, calls;
} engine;

static const int kUindex[NQ] = {1, 0};

static void minv2(const engine *E, const double *f, double *x) {
  const double a = E->M[0][0], b = E->M[0][1], d = E->M[1][1], det = a * d - b * b;
  x[0] = (d * f[0] - b * f[1]) / det;
  x[1] = (a * f[1] - b * f[0]) / det;
}

static void model_qu(const double *y, double *q, double *u) {
  for (int i = 0; i < NQ; i++) {
    q[i] = y[kUindex[i]];
    if (u) u[i] = y[NQ + kUindex[i]];
  }
}

static int op_set_y(void *ctx, const double *y, double *q, double *u) {
  engine *E = ctx;
  memcpy(E->y, y, sizeof(double) * (size_t)E->n);
  model_qu(y, q, u);
  dyn_mkin_eval(&E->x->K, &E->x->m, q, NULL);
  E->calls++;
  return 0;
}
static void op_get_y(void *ctx, double *t, double *y) {
  engine *E = ctx;
  *t = E->t;
  memcpy(y, E->y, sizeof(double) * (size_t)E->n);
}
static void op_put_y(void *ctx, double t, const double *y) {
  engine *E = ctx;
  E->t = t;
  memcpy(E->y, y, sizeof(double) * (size_t)E->n);
}
static const dyn_mkin *op_pose(void *ctx, double *q, char *why, size_t n) {
  engine *E = ctx;
  (void)why;
  (void)n;
  model_qu(E->y, q, NULL);
  dyn_mkin_eval(&E->x->K, &E->x->m, q, NULL);
  return &E->x->K;
}
static const dyn_mkin *op_kin(void *ctx, const double *q) {
  (void)q;
  return &((engine *)ctx)->x->K;
}
static int op_accel(void *ctx, const double *q, const double *mob,
                    const dyn_segment_load *loads, int nload, double *ydot) {
  engine *E = ctx;
  (void)q;
  (void)loads;
  CHECK(nload == 0);
  const double f[NQ] = {mob[0] + E->G[0], mob[1] + E->G[1]};
  for (int k = 0; k < NQ; k++) ydot[k] = E->y[NQ + k];
  minv2(E, f, ydot + NQ);
  return 0;
}
static int op_minv(void *ctx, const double *g, double *x) {
  minv2(ctx, g, x);
  return 0;
}
/* the engine's own integrators and the constrained route are not part of this engine */
static int op_full_rhs(void *ctx, double t, const double *y, double *ydot) {
  (void)ctx, (void)t, (void)y, (void)ydot;
  CHECK(!"full_rhs called");
  return 1;
}
static int op_simbody_start(void *ctx, int max_steps, char *why, size_t n) {
  (void)ctx, (void)max_steps;
  CHECK(!"simbody_start called");
  snprintf(why, n, "not this engine");
  return 1;
}
static int op_simbody_advance(void *ctx, double te, double limit, char *why, size_t n) {
  (void)te, (void)limit;
  return op_simbody_start(ctx, 0, why, n);
}

static long op_simbody_rhs(void *ctx) {
  (void)ctx;
  CHECK(!"simbody_rhs called");
  return 0;
}
static double op_get_qu(void *ctx, double *q, double *u) {
  const engine *E = ctx;
  double qq[NQ], uu[NQ];
  model_qu(E->y, q ? q : qq, u ? u : uu);
  return E->t;
}

static const dyn_sim_ops kOps = {
    .set_y = op_set_y, .get_y = op_get_y, .put_y = op_put_y, .get_qu = op_get_qu,
    .pose = op_pose, .kin = op_kin, .accel = op_accel, .minv = op_minv, .full_rhs = op_full_rhs,
    .simbody_start = op_simbody_start, .simbody_advance = op_simbody_advance,
    .simbody_rhs = op_simbody_rhs};

static int excite(double t, int nmuscle, double *e, void *ud) {
  (void)t, (void)ud;
  for (int i = 0; i < nmuscle; i++) e[i] = 0.2 + 0.1 * i;
  return 0;
}
static int fail_after;  /* the torque callback fails when this many calls remain (< 0: never) */
static int torque(double t, int nq, const double *q, const double *u, double *tau, void *ud) {
  (void)ud;
  if (fail_after >= 0 && fail_after-- == 0) return 1;
  for (int i = 0; i < nq; i++) tau[i] = 3.0 * sin(10 * t) - 2.0 * q[i] - 0.5 * u[i];
  return 0;
}

/* an ODE over the kick model: core, engine, state (q, u model: hip 20 deg, knee 60 deg) */
typedef struct setup {
  dyn_simcore c;
  dyn_simode o;
  engine E;
} setup;

static int make(setup *S, fixture *x, const struct dyn_model *md, int muscles) {
  dyn_sim_def d = dyn_sim_def_default();
  d.excitation = excite;
  d.torque = torque;
  d.muscles = muscles;
  d.accuracy = 1e-8;
  dyn_error err;
  memset(S, 0, sizeof *S);
  CHECK_STATUS(dyn_simcore_init(&S->c, md, &d, &err), DYN_OK);
  CHECK(md->mm.nq == NQ);
  engine *E = &S->E;
  E->x = x;
  E->n = 2 * NQ + 2 * S->c.nmuscle;
  E->M[0][0] = 1.3, E->M[0][1] = E->M[1][0] = 0.2, E->M[1][1] = 0.4; /* kg m^2 */
  E->G[0] = -4.0, E->G[1] = 1.5;                                     /* N m */
  int first[NMAX];
  for (int im = 0; im < S->c.nmuscle; im++) first[im] = 2 * NQ + 2 * im;
  const double q[NQ] = {0.35, 1.05}, u[NQ] = {1.5, -2.0};
  for (int i = 0; i < NQ; i++) {
    E->y[kUindex[i]] = q[i];
    E->y[NQ + kUindex[i]] = u[i];
  }
  for (int im = 0; im < S->c.nmuscle; im++) {
    E->y[first[im]] = 0.25; /* between the excitations: da/dt has a kink at a = e */
    E->y[first[im] + 1] = S->c.params[im].L0_m;
  }
  fail_after = -1;
  return dyn_simode_init(&S->o, &S->c, &kOps, E, E->n, NQ, NQ, kUindex, first, 1, &x->pe) ==
         DYN_OK;
}

static void destroy(setup *S) {
  dyn_simode_free(&S->o);
  dyn_simcore_free(&S->c);
}

static void rhs_by_hand(fixture *x, const struct dyn_model *md) {
  setup S;
  if (!make(&S, x, md, 1)) return;
  const dyn_simcore *c = &S.c;
  const double *y = S.E.y;
  double q[NQ], u[NQ];
  model_qu(y, q, u);
  double f[NQ] = {0, 0};  /* model order */
  double want[NMAX];
  for (int im = 0; im < c->nmuscle; im++) {
    const double h = 1e-6, L = length(x, im, q);
    double r[NQ], vmt = 0;
    for (int j = 0; j < NQ; j++) {
      double qp[NQ] = {q[0], q[1]}, qm[NQ] = {q[0], q[1]};
      qp[j] += h;
      qm[j] -= h;
      r[j] = -(length(x, im, qp) - length(x, im, qm)) / (2 * h);
      vmt -= r[j] * u[j];
    }
    const int ia = 2 * NQ + 2 * im;
    double adot, lmdot;
    const double F = dyn_muscle_derivs(&c->params[im], 0.2 + 0.1 * im, y[ia], y[ia + 1], L, vmt,
                                       &adot, &lmdot, NULL);
    for (int j = 0; j < NQ; j++) f[j] += F * r[j];
    want[ia] = adot;
    want[ia + 1] = lmdot;
  }
  double tau[NQ];
  dyn_mmodel_restraints(&md->mm, q, tau);
  for (int j = 0; j < NQ; j++) f[j] += tau[j] + 3.0 * sin(10 * 0.01) - 2.0 * q[j] - 0.5 * u[j];
  double fe[NQ];
  for (int j = 0; j < NQ; j++) fe[kUindex[j]] = f[j] + S.E.G[kUindex[j]];
  for (int k = 0; k < NQ; k++) want[k] = y[NQ + k];
  minv2(&S.E, fe, want + NQ);

  double ydot[NMAX], y0[NMAX];
  memcpy(y0, y, sizeof y0);
  CHECK(dyn_simode_rhs(0.01, y0, ydot, &S.o) == 0);
  /* qdot is u copied: exact */
  for (int k = 0; k < NQ; k++) CHECK(ydot[k] == want[k]);
  /* r by central differences with h = 1e-6 rad: round-off eps L / h ~ 1e-10 m, and through F
   * (up to ~1e3 N) and the force-velocity slope that gives ~1e-6 in udot (rad/s^2) and lmdot */
  for (int k = NQ; k < 2 * NQ; k++) CHECK_NEAR(ydot[k], want[k], 1e-6, 1e-8);
  for (int im = 0; im < c->nmuscle; im++) {
    const int ia = 2 * NQ + 2 * im;
    /* adot does not depend on r: the same formula, only rounding apart */
    CHECK_NEAR(ydot[ia], want[ia], 1e-12, 1e-12);
    CHECK_NEAR(ydot[ia + 1], want[ia + 1], 1e-6, 1e-6);
  }
  /* a failing user callback is unrecoverable for CVODE (< 0) */
  fail_after = 0;
  CHECK(dyn_simode_rhs(0.01, y0, ydot, &S.o) < 0);
  CHECK(S.c.callback_failed == 1);
  destroy(&S);
}

static void jacobian(fixture *x, const struct dyn_model *md) {
  setup S;
  if (!make(&S, x, md, 1)) return;
  const int n = S.E.n;
  double y[NMAX], fy[NMAX], fp[NMAX], fm[NMAX];
  static double J[NMAX * NMAX];
  memcpy(y, S.E.y, sizeof y);
  CHECK(dyn_simode_rhs(0.01, y, fy, &S.o) == 0);
  CHECK(dyn_simode_jac(0.01, y, fy, J, &S.o) == 0);
  for (int col = 0; col < n; col++) {
    const double h = 1e-6 * fmax(1.0, fabs(y[col])), yc = y[col];
    y[col] = yc + h;
    CHECK(dyn_simode_rhs(0.01, y, fp, &S.o) == 0);
    y[col] = yc - h;
    CHECK(dyn_simode_rhs(0.01, y, fm, &S.o) == 0);
    y[col] = yc;
    double scale = 0;
    for (int i = 0; i < n; i++) scale = fmax(scale, fabs((fp[i] - fm[i]) / (2 * h)));
    for (int i = 0; i < n; i++) {
      /* forward differences with h = sqrt(eps) (the library) against central ones with
       * h = 1e-6: measured at most 2.5e-6 of the column's largest entry apart (the forward
       * quotient's O(h) error on the stiff tendon columns); 1e-5 allowed */
      CHECK_NEAR(J[(size_t)col * n + i], (fp[i] - fm[i]) / (2 * h), 1e-5 * scale + 1e-9, 0);
    }
    /* a muscle state moves no q row (qdot = u) nor another muscle's rows: exactly zero */
    if (col >= 2 * NQ) {
      const int own = col - (col - 2 * NQ) % 2;
      for (int i = 0; i < n; i++) {
        if (i < NQ || (i >= 2 * NQ && i != own && i != own + 1)) {
          CHECK(J[(size_t)col * n + i] == 0);
        }
      }
    }
  }
  destroy(&S);
}

/* classic RK4 of the ODE from (t0, y) to t1 in nstep steps */
static void rk4(dyn_simode *o, double t0, double t1, int nstep, double *y) {
  const int n = o->n;
  const double h = (t1 - t0) / nstep;
  double k1[NMAX], k2[NMAX], k3[NMAX], k4[NMAX], yt[NMAX];
  for (int s = 0; s < nstep; s++) {
    const double t = t0 + s * h;
    dyn_simode_rhs(t, y, k1, o);
    for (int i = 0; i < n; i++) yt[i] = y[i] + 0.5 * h * k1[i];
    dyn_simode_rhs(t + 0.5 * h, yt, k2, o);
    for (int i = 0; i < n; i++) yt[i] = y[i] + 0.5 * h * k2[i];
    dyn_simode_rhs(t + 0.5 * h, yt, k3, o);
    for (int i = 0; i < n; i++) yt[i] = y[i] + h * k3[i];
    dyn_simode_rhs(t + h, yt, k4, o);
    for (int i = 0; i < n; i++) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
}

static void steps(fixture *x, const struct dyn_model *md) {
  /* without muscles: the stiff tendons would need tiny RK4 steps */
  setup S;
  if (!make(&S, x, md, 0)) return;
  double yref[NMAX];
  memcpy(yref, S.E.y, sizeof yref);
  CHECK_STATUS(dyn_simode_start(&S.o), DYN_OK);
  double tt = 0;  /* the times the steps reach, summed as the steps sum them */
  for (int k = 0; k < 5; k++) {
    CHECK_STATUS(dyn_simode_step(&S.o, 0.02), DYN_OK);
    tt += 0.02;
    CHECK(S.E.t == tt);
  }
  /* 4000 RK4 steps of 25 us: error ~ h^4 ~ 1e-16 per unit time, far below CVODE's at 1e-8
   * accuracy; 1e-6 rad and rad/s allow for CVODE's global error over 0.1 s */
  rk4(&S.o, 0, tt, 4000, yref);
  for (int i = 0; i < S.E.n; i++) CHECK_NEAR(S.E.y[i], yref[i], 1e-6, 1e-6);
  /* a callback failing inside the step: DYN_ERR_CALLBACK, back at t = 0.1 exactly */
  double ysaved[NMAX];
  memcpy(ysaved, S.E.y, sizeof ysaved);
  fail_after = 5;
  CHECK_STATUS(dyn_simode_step(&S.o, 0.02), DYN_ERR_CALLBACK);
  CHECK(S.E.t == tt);
  CHECK(memcmp(S.E.y, ysaved, sizeof(double) * (size_t)S.E.n) == 0);
  CHECK_STR_CONTAINS(S.c.err.message, "last good state t = 0.1 s");
  fail_after = -1;
  CHECK_STATUS(dyn_simode_step(&S.o, 0.0), DYN_ERR_BAD_ARG);
  dyn_cvode_stats st;
  CHECK_STATUS(dyn_simode_cvode_stats(&S.o, &st), DYN_OK);
  CHECK(st.steps > 0 && st.rhs > 0);
  destroy(&S);
}

int main(void) {
  fixture x;
  if (load(&x, "models/kick/kick.jnt", "data/kick_guess.msl")) {
    struct dyn_model md = fixture_handle(&x);
    rhs_by_hand(&x, &md);
    jacobian(&x, &md);
    steps(&x, &md);
    unload(&x);
  }
  return check_summary();
}
