/* sim_create_test.c -- dyn_sim_create_with, dyn_sim_destroy and dyn_sim_set_q / _u of
 * src/sim/api.c over a hand-made engine (no Simbody): the kick model's kinematics and paths from
 * src/model, the engine's coordinates in reversed order (q_uindex = {1, 0}) so the
 * model-to-engine mapping is exercised, RK-Merson so the start is the engine's own. Checked:
 *  1. the initial state: t0, the def's q0 and u0 at the engine's indices, the activations a0
 *     (or 0), each fibre length in equilibrium (its derivative at the path length, at rest, is
 *     zero: the definition, checked through the muscle model, not the equilibrium solver), the
 *     state handed back through set_y (which copies coupled mobilities), the integrator started;
 *  2. set_q and set_u write only their half, restart the integrator, check their arguments;
 *  3. a def that fails its check never opens the engine; an engine that fails to open gives
 *     NULL with its message; destroy closes the engine once. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "model_fixture.h"
#include "muscle/muscle.h"
#include "sim/ode.h"

enum { NQ = 2, NMAX = 32 };

static const int kUindex[NQ] = {1, 0};

struct dyn_sim_engine {
  fixture *x;
  double t, y[NMAX];
  int n, nset, nstart, nopen, nclose, fail_open;
};
static struct dyn_sim_engine E;

static void model_q(const double *y, double *q, double *u) {
  for (int i = 0; i < NQ; i++) {
    q[i] = y[kUindex[i]];
    if (u) u[i] = y[NQ + kUindex[i]];
  }
}

static int op_set_y(void *ctx, const double *y, double *q, double *u) {
  (void)ctx;
  memcpy(E.y, y, sizeof(double) * (size_t)E.n);
  model_q(y, q, u);
  E.nset++;
  return 0;
}
static void op_get_y(void *ctx, double *t, double *y) {
  (void)ctx;
  *t = E.t;
  memcpy(y, E.y, sizeof(double) * (size_t)E.n);
}
static void op_put_y(void *ctx, double t, const double *y) {
  (void)ctx;
  E.t = t;
  memcpy(E.y, y, sizeof(double) * (size_t)E.n);
}
static double op_get_qu(void *ctx, double *q, double *u) {
  (void)ctx, (void)q, (void)u;
  return E.t;
}
static const dyn_mkin *op_pose(void *ctx, double *q, char *why, size_t n) {
  (void)ctx, (void)why, (void)n;
  model_q(E.y, q, NULL);
  dyn_mkin_eval(&E.x->K, &E.x->m, q, NULL);
  return &E.x->K;
}
static int op_simbody_start(void *ctx, int max_steps, char *why, size_t n) {
  (void)ctx, (void)max_steps, (void)why, (void)n;
  E.nstart++;
  return 0;
}

static const dyn_sim_ops kOps = {.set_y = op_set_y,
                                 .get_y = op_get_y,
                                 .put_y = op_put_y,
                                 .get_qu = op_get_qu,
                                 .pose = op_pose,
                                 .simbody_start = op_simbody_start};

/* the engine state before the sim's initial state: marked values everywhere */
static dyn_status hand_open(dyn_sim *h, dyn_error *err) {
  E.nopen++;
  if (E.fail_open) return dyn_error_set(err, DYN_ERR_INTERNAL, NULL, 0, "hand: cannot open");
  h->eng = &E;
  E.n = 2 * NQ + 2 * h->c.nmuscle;
  for (int k = 0; k < E.n; k++) E.y[k] = -9.0;
  E.t = -1;
  int first[NMAX];
  for (int im = 0; im < h->c.nmuscle; im++) first[im] = 2 * NQ + 2 * im;
  if (dyn_simode_init(&h->o, &h->c, &kOps, &E, E.n, NQ, NQ, kUindex, first, 1, &E.x->pe) !=
      DYN_OK) {
    return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  }
  return DYN_OK;
}
static void hand_close(struct dyn_sim_engine *e) {
  CHECK(e == &E);
  E.nclose++;
}
static const dyn_sim_engine_table kEngine = {hand_open, hand_close};

static void initial_state(fixture *x, const struct dyn_model *md) {
  const double q0[NQ] = {0.35, 1.05}, u0[NQ] = {1.5, -2.0};
  const int nm = x->m.nmuscle;
  double a0[NMAX];
  for (int im = 0; im < nm; im++) a0[im] = 0.2 + 0.7 * im / nm;
  dyn_sim_def d = dyn_sim_def_default();
  d.integrator = DYN_INTEGRATOR_RK_MERSON;
  d.q0 = q0;
  d.u0 = u0;
  d.a0 = a0;
  d.t0_s = 0.25;
  memset(&E, 0, sizeof E);
  E.x = x;
  dyn_error err;
  dyn_sim *s = dyn_sim_create_with(&kEngine, md, &d, &err);
  CHECK(s != NULL);
  if (!s) return;
  CHECK(E.nopen == 1 && E.nstart == 1 && E.nset >= 1);
  CHECK(E.t == 0.25 && dyn_sim_time_s(s) == 0.25);
  CHECK(E.y[1] == q0[0] && E.y[0] == q0[1] && E.y[3] == u0[0] && E.y[2] == u0[1]);
  for (int im = 0; im < nm; im++) {
    const double a = E.y[2 * NQ + 2 * im], lm = E.y[2 * NQ + 2 * im + 1];
    CHECK(a == a0[im]);
    /* equilibrium: the fibre does not move at the path length of q0 with the tendon at rest.
     * 1e-9 m/s: the kick's muscles give 1e-14 to 1e-12 here, and 0.01 to 0.7 m/s with the
     * fibre 1 % longer, so a wrong length or path length cannot pass */
    const double lmt = length(x, im, q0);
    double lmdot = NAN;
    dyn_muscle_derivs(&s->c.params[im], 0.0, a, lm, lmt, 0.0, NULL, &lmdot, NULL);
    CHECK(lm > 0 && fabs(lmdot) < 1e-9);
  }

  /* set_q and set_u: their half only, the integrator restarted */
  const double q1[NQ] = {-0.1, 0.7}, u1[NQ] = {0.3, 0.4};
  double lm0 = E.y[2 * NQ + 1];
  CHECK_STATUS(dyn_sim_set_q(s, q1, NQ), DYN_OK);
  CHECK(E.y[1] == q1[0] && E.y[0] == q1[1] && E.y[3] == u0[0] && E.y[2] == u0[1]);
  CHECK(E.nstart == 2 && E.y[2 * NQ + 1] == lm0 && E.t == 0.25);
  CHECK_STATUS(dyn_sim_set_u(s, u1, NQ), DYN_OK);
  CHECK(E.y[1] == q1[0] && E.y[0] == q1[1] && E.y[3] == u1[0] && E.y[2] == u1[1]);
  CHECK(E.nstart == 3);
  CHECK_STATUS(dyn_sim_set_q(s, q1, NQ + 1), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_sim_set_u(s, NULL, NQ), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_sim_set_q(NULL, q1, NQ), DYN_ERR_BAD_ARG);
  CHECK(E.nstart == 3);
  dyn_sim_destroy(s);
  CHECK(E.nclose == 1);
  dyn_sim_destroy(NULL);

  /* no a0: activations 0 */
  d.a0 = NULL;
  s = dyn_sim_create_with(&kEngine, md, &d, &err);
  CHECK(s != NULL && E.y[2 * NQ] == 0.0 && E.y[2 * NQ + 2 * (nm - 1)] == 0.0);
  dyn_sim_destroy(s);
}

static void failures(fixture *x, const struct dyn_model *md) {
  memset(&E, 0, sizeof E);
  E.x = x;
  dyn_sim_def d = dyn_sim_def_default();
  d.accuracy = 0; /* refused by the def check, before the engine */
  dyn_error err;
  CHECK(dyn_sim_create_with(&kEngine, md, &d, &err) == NULL && err.code == DYN_ERR_BAD_ARG);
  CHECK(E.nopen == 0);
  d = dyn_sim_def_default();
  d.integrator = DYN_INTEGRATOR_RK_MERSON;
  E.fail_open = 1;
  CHECK(dyn_sim_create_with(&kEngine, md, &d, &err) == NULL && err.code == DYN_ERR_INTERNAL);
  CHECK(strstr(err.message, "hand: cannot open") != NULL);
  CHECK(E.nopen == 1 && E.nclose == 0 && E.nstart == 0);
  CHECK(dyn_sim_create_with(&kEngine, md, &d, NULL) == NULL); /* err Nullable */
}

int main(void) {
  fixture x;
  if (!load(&x, "models/kick/kick.jnt", "data/kick_guess.msl")) return check_summary();
  struct dyn_model md = fixture_handle(&x);
  if (x.m.nq != NQ || x.m.nmuscle < 2 || 2 * NQ + 2 * x.m.nmuscle > NMAX) {
    CHECK(!"the kick model's sizes");
    return check_summary();
  }
  initial_state(&x, &md);
  failures(&x, &md);
  unload(&x);
  return check_summary();
}
