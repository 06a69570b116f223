/* sim_api_test.c -- the dyn_sim accessors of src/sim/api.c that ask the engine for udot, the
 * muscle states and joint reactions, over a hand-made engine (no Simbody) that records what it
 * is given and answers marked values. Checked: the argument checks; udot and the states are the
 * engine's; muscles off gives zero states without asking the engine; a reaction gets the
 * state's q, the muscle tensions of the states (zero with muscles off) and the load callback's
 * loads at the state's time; a failing load callback or engine is reported. */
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

static int nmus; /* the model's muscles */
static dyn_status op_muscle_states(void *ctx, dyn_muscle_state *ms, dyn_error *err) {
  (void)ctx, (void)err;
  E.nstates++;
  for (int im = 0; im < nmus; im++) ms[im] = (dyn_muscle_state){0.1, 0.2, 0.3, 0.4, 0.5, 10.0 + im};
  return DYN_OK;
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

static const dyn_sim_ops kOps = {.get_qu = op_get_qu,
                                 .udot = op_udot,
                                 .muscle_states = op_muscle_states,
                                 .reaction = op_reaction};

static int fail_load;
static int loads(double t, int nload, dyn_segment_load *L, void *ud) {
  (void)ud;
  for (int l = 0; l < nload; l++) L[l].force_N[1] = t + l; /* marks the time it was asked at */
  return fail_load;
}

/* a dyn_sim over the hand engine (muscles on or off, two loads) */
static int make(dyn_sim *h, const struct dyn_model *md, int muscles) {
  dyn_sim_def d = dyn_sim_def_default();
  d.muscles = muscles;
  d.load = loads;
  d.nload = 2;
  dyn_error err;
  memset(h, 0, sizeof *h);
  if (dyn_simcore_init(&h->c, md, &d, &err) != DYN_OK) return 0;
  h->o.ops = &kOps;
  return 1;
}

int main(void) {
  fixture x;
  if (!load(&x, "models/kick/kick.jnt", "data/kick_guess.msl")) return check_summary();
  struct dyn_model md = fixture_handle(&x);
  nmus = x.m.nmuscle;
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
  CHECK(E.nstates == 1 && ms[nmus - 1].F == 10.0 + nmus - 1 && ms[0].a == 0.2);
  CHECK_STATUS(dyn_sim_get_muscle_states(&h, ms, nmus - 1), DYN_ERR_BAD_ARG);

  /* the reaction: q of the state, tensions of the states, loads at the state's time */
  CHECK_STATUS(dyn_sim_calc_reaction(&h, 1, &r, NULL, 0), DYN_OK);
  CHECK(E.ij_seen == 1 && E.nload_seen == 2 && !E.F_null);
  CHECK(r.contact_force_N[0] == 0.5 - 15.0);
  for (int im = 0; im < nmus; im++) CHECK(E.F_seen[im] == 10.0 + im);
  CHECK(E.L_seen == 0.25 + 1); /* the last load, asked at t = 0.25 s (no input time offset) */
  double part[3 * NMAX];
  CHECK_STATUS(dyn_sim_calc_reaction(&h, 1, &r, part, nmus + 1), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_sim_calc_reaction(&h, x.m.njoint, &r, NULL, 0), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_sim_calc_reaction(&h, -1, &r, NULL, 0), DYN_ERR_BAD_ARG);
  fail_load = 1;
  CHECK_STATUS(dyn_sim_calc_reaction(&h, 0, &r, NULL, 0), DYN_ERR_CALLBACK);
  CHECK(strstr(dyn_sim_error(&h)->message, "load callback") != NULL);
  fail_load = 0;
  E.fail = 1;
  CHECK_STATUS(dyn_sim_calc_reaction(&h, 0, &r, NULL, 0), DYN_ERR_INTERNAL);
  CHECK_STATUS(dyn_sim_get_udot(&h, ud, NQ), DYN_ERR_INTERNAL);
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
