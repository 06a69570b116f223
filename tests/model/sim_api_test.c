/* sim_api_test.c -- the dyn_sim accessors of src/sim/api.c that ask the engine for udot, the
 * pose and joint reactions, over a hand-made engine (no Simbody) that records what it is given
 * and answers marked values, its pose the kick model's C kinematics at its q. Checked: the
 * argument checks; udot is the engine's; the muscle states are the state's a and lm with the
 * muscle model's outputs at the pose's path (against the path length, moment arms by central
 * differences and the muscle model called by hand), kept while the state is the same;
 * muscles off gives zero states without asking the engine; a reaction gets the state's q, the
 * muscle tensions of the states (zero with muscles off) and the load callback's loads at the
 * state's time; a failing load or excitation callback or engine is reported. */
#include <string.h>

#include "check.h"
#include "model_fixture.h"
#include "sim/ode.h"

enum { NQ = 2, NMAX = 64 };

static struct {
  double t, q[NQ], F_seen[NMAX], L_seen;
  int nstates, ij_seen, nload_seen, F_null, fail;
} E;

static double op_get_qu(void *ctx, double *q, double *u) {
  (void)ctx;
  for (int i = 0; i < NQ; i++) {
    if (q) q[i] = E.q[i];
    if (u) u[i] = -E.q[i];
  }
  return E.t;
}

static dyn_status op_udot(void *ctx, double *udot, dyn_error *err) {
  (void)ctx;
  if (E.fail) return dyn_error_set(err, DYN_ERR_INTERNAL, NULL, 0, "hand: failed");
  for (int i = 0; i < NQ; i++) udot[i] = 7.0 + i;
  return DYN_OK;
}

static int nmus;  /* the model's muscles */
static fixture *X; /* the model of the pose */
static double Y[2 * NQ + 2 * NMAX]; /* the engine state y: q's, u's (as the model's), a, lm */
static void op_get_y(void *ctx, double *t, double *y) {
  (void)ctx;
  *t = E.t;
  memcpy(y, Y, sizeof Y);
}
static const dyn_mkin *op_pose(void *ctx, double *q, char *why, size_t n) {
  (void)ctx;
  E.nstates++;
  if (E.fail) {
    snprintf(why, n, "hand: failed");
    return NULL;
  }
  for (int i = 0; i < NQ; i++) q[i] = E.q[i];
  dyn_mkin_eval(&X->K, &X->m, q, NULL);
  return &X->K;
}

static dyn_status op_reaction(void *ctx, int ij, const double *q, const double *F,
                              const dyn_segment_load *L, int nload, dyn_reaction *out,
                              double *muscle_part, dyn_error *err) {
  (void)ctx, (void)muscle_part;
  if (E.fail) return dyn_error_set(err, DYN_ERR_INTERNAL, NULL, 0, "hand: failed");
  E.ij_seen = ij;
  E.nload_seen = nload;
  E.F_null = F == NULL;
  for (int im = 0; F && im < nmus; im++) E.F_seen[im] = F[im];
  E.L_seen = L ? L[nload - 1].force_N[1] : -1;
  out->contact_force_N[0] = q[0] + 10 * q[1];
  return DYN_OK;
}

static const dyn_sim_ops kOps = {.get_y = op_get_y,
                                 .get_qu = op_get_qu,
                                 .pose = op_pose,
                                 .udot = op_udot,
                                 .reaction = op_reaction};

static int fail_excite;
static int excite(double t, int nmuscle, double *e, void *ud) {
  (void)t, (void)ud;
  for (int i = 0; i < nmuscle; i++) e[i] = 0.2 + 0.1 * i;
  return fail_excite;
}

static int fail_load;
static int loads(double t, int nload, dyn_segment_load *L, void *ud) {
  (void)ud;
  for (int l = 0; l < nload; l++) L[l].force_N[1] = t + l; /* marks the time it was asked at */
  return fail_load;
}

/* a dyn_sim over the hand engine (muscles on or off, two loads): the ODE's buffers that the
 * accessors use, y's muscle states a = 0.3 + 0.05 im and lm 2 % below the static equilibrium at
 * the engine's q (a taut tendon: every tension > 0) */
static int make(dyn_sim *h, const struct dyn_model *md, int muscles) {
  static double q[NQ + 1], u[NQ + 1], r[NQ + 1], ms_y[2 * NQ + 2 * NMAX];
  static int first[NMAX];
  static dyn_muscle_state ms[NMAX];
  dyn_sim_def d = dyn_sim_def_default();
  d.muscles = muscles;
  d.excitation = excite;
  d.load = loads;
  d.nload = 2;
  dyn_error err;
  memset(h, 0, sizeof *h);
  if (dyn_simcore_init(&h->c, md, &d, &err) != DYN_OK) return 0;
  dyn_simode *o = &h->o;
  o->ops = &kOps;
  o->mm = &X->m;
  o->nq = NQ;
  o->n = 2 * NQ + 2 * h->c.nmuscle;
  h->ms = ms, h->ms_y = ms_y;
  o->y = Y, o->q = q, o->u = u, o->r = r, o->first = first, o->path = &X->pe;
  for (int im = 0; im < h->c.nmuscle; im++) {
    first[im] = 2 * NQ + 2 * im;
    Y[first[im]] = 0.3 + 0.05 * im;
    double lm;
    if (dyn_simcore_equilibrate(&h->c, im, length(X, im, E.q), Y[first[im]], &lm)) return 0;
    Y[first[im] + 1] = 0.98 * lm;
  }
  return 1;
}

/* the muscle states against the path length, its moment arms by central differences and the
 * muscle model by hand, at the engine's q and u = -q (op_get_qu) */
static void check_states(dyn_sim *h, const dyn_muscle_state *ms) {
  for (int im = 0; im < nmus; im++) {
    const double a = Y[2 * NQ + 2 * im], lm = Y[2 * NQ + 2 * im + 1];
    const double L = length(X, im, E.q);
    double vmt = 0;
    for (int j = 0; j < NQ; j++) {
      double lp, lmn;
      vmt -= arm_fd(X, im, E.q, j, 1e-6, &lp, &lmn) * -E.q[j]; /* lengthening -sum r u */
    }
    double adot, lmdot;
    const double F = dyn_muscle_derivs(&h->c.params[im], 0.2 + 0.1 * im, a, lm, L, vmt, &adot,
                                       &lmdot, NULL);
    /* the state's a and lm, the excitation, and the path length (the same C path): exact */
    CHECK(ms[im].a == a && ms[im].lm == lm && ms[im].e == 0.2 + 0.1 * im && ms[im].lmt == L);
    /* vmt through central-difference moment arms (h = 1e-6 rad: ~1e-10 m of round-off over h,
     * times |u| <= 1.5 rad/s) and the force-velocity slope: ~1e-6 N and m/s */
    CHECK(F > 0);
    CHECK_NEAR(ms[im].F, F, 1e-6, 1e-8);
    CHECK_NEAR(ms[im].vm, lmdot, 1e-6, 1e-6);
  }
}

int main(void) {
  fixture x;
  if (!load(&x, "models/kick/kick.jnt", "data/kick_guess.msl")) return check_summary();
  struct dyn_model md = fixture_handle(&x);
  nmus = x.m.nmuscle;
  X = &x;
  CHECK(x.m.nq == NQ && nmus > 0 && nmus <= NMAX);
  E.t = 0.25, E.q[0] = 0.5, E.q[1] = -1.5;
  dyn_sim h;
  CHECK(make(&h, &md, 1));

  double ud[NQ];
  dyn_muscle_state ms[NMAX];
  dyn_reaction r;
  CHECK_STATUS(dyn_sim_get_udot(&h, ud, NQ), DYN_OK);
  CHECK(ud[0] == 7.0 && ud[1] == 8.0);
  CHECK_STATUS(dyn_sim_get_udot(&h, ud, NQ + 1), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_sim_get_udot(NULL, ud, NQ), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_sim_get_muscle_states(&h, ms, nmus), DYN_OK);
  CHECK(E.nstates == 1);
  check_states(&h, ms);
  /* asked again at the same state: the copy, the engine's pose not asked again; a new fibre
   * length: computed again */
  dyn_muscle_state ms2[NMAX];
  CHECK_STATUS(dyn_sim_get_muscle_states(&h, ms2, nmus), DYN_OK);
  CHECK(E.nstates == 1 && memcmp(ms2, ms, sizeof *ms * (size_t)nmus) == 0);
  const double lm0 = Y[2 * NQ + 1];
  Y[2 * NQ + 1] = 0.99 * lm0;
  CHECK_STATUS(dyn_sim_get_muscle_states(&h, ms2, nmus), DYN_OK);
  CHECK(E.nstates == 2 && ms2[0].lm == 0.99 * lm0 && ms2[0].F != ms[0].F);
  check_states(&h, ms2);
  Y[2 * NQ + 1] = lm0;
  CHECK_STATUS(dyn_sim_get_muscle_states(&h, ms, nmus - 1), DYN_ERR_BAD_ARG);

  /* the reaction: q of the state, tensions of the states, loads at the state's time */
  CHECK_STATUS(dyn_sim_calc_reaction(&h, 1, &r, NULL, 0), DYN_OK);
  CHECK(E.ij_seen == 1 && E.nload_seen == 2 && !E.F_null);
  CHECK(r.contact_force_N[0] == 0.5 - 15.0);
  for (int im = 0; im < nmus; im++) CHECK(E.F_seen[im] == ms[im].F);
  CHECK(E.L_seen == 0.25 + 1); /* the last load, asked at t = 0.25 s (no input time offset) */
  double part[3 * NMAX];
  CHECK_STATUS(dyn_sim_calc_reaction(&h, 1, &r, part, nmus + 1), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_sim_calc_reaction(&h, x.m.njoint, &r, NULL, 0), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_sim_calc_reaction(&h, -1, &r, NULL, 0), DYN_ERR_BAD_ARG);
  fail_load = 1;
  CHECK_STATUS(dyn_sim_calc_reaction(&h, 0, &r, NULL, 0), DYN_ERR_CALLBACK);
  CHECK(strstr(dyn_sim_error(&h)->message, "load callback") != NULL);
  fail_load = 0;
  fail_excite = 1;
  E.t = 0.375; /* the excitations are asked once per time */
  CHECK_STATUS(dyn_sim_get_muscle_states(&h, ms, nmus), DYN_ERR_CALLBACK);
  CHECK(strstr(dyn_sim_error(&h)->message, "excitation callback") != NULL);
  fail_excite = 0;
  E.t = 0.25;
  E.fail = 1;
  CHECK_STATUS(dyn_sim_calc_reaction(&h, 0, &r, NULL, 0), DYN_ERR_INTERNAL);
  CHECK_STATUS(dyn_sim_get_udot(&h, ud, NQ), DYN_ERR_INTERNAL);
  CHECK_STATUS(dyn_sim_get_muscle_states(&h, ms, nmus), DYN_ERR_INTERNAL);
  CHECK(strstr(dyn_sim_error(&h)->message, "hand: failed") != NULL);
  E.fail = 0;
  dyn_simcore_free(&h.c);

  /* muscles off: zero states and tensions, the engine not asked for states */
  CHECK(make(&h, &md, 0));
  E.nstates = 0;
  ms[0].F = 99;
  CHECK_STATUS(dyn_sim_get_muscle_states(&h, ms, nmus), DYN_OK);
  CHECK(ms[0].F == 0 && ms[nmus - 1].a == 0 && E.nstates == 0);
  CHECK_STATUS(dyn_sim_calc_reaction(&h, 0, &r, NULL, 0), DYN_OK);
  CHECK(E.nstates == 0 && !E.F_null);
  for (int im = 0; im < nmus; im++) CHECK(E.F_seen[im] == 0);
  dyn_simcore_free(&h.c);
  unload(&x);
  return check_summary();
}
