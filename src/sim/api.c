/* api.c -- the dyn_sim functions of dynsim_model.h over the engine table and operations
 * (ode.h): creation with the initial state, destruction, errors, warnings, counters, stepping,
 * state access, udot, the muscle states, joint reactions and muscle equilibrium. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/ode.h"

/* y (the engine state's, in o->y) with the model coordinates (off 0) or speeds (off nQ) x
 * written, back into the engine with the coupled mobilities copied */
static dyn_status put_model(dyn_sim *s, const double *x, int off) {
  dyn_simode *o = &s->o;
  for (int i = 0; i < o->nq; i++) o->y[off + o->q_uindex[i]] = x[i];
  if (o->ops->set_y(o->ctx, o->y, o->q, o->u) == 0) return DYN_OK;
  return dyn_simcore_fail(&s->c, DYN_ERR_INTERNAL, "the multibody engine failed at the state");
}

/* the def's initial state at t0: q, u, the activations; the muscles equilibrated */
static dyn_status initial_state(dyn_sim *s) {
  dyn_simode *o = &s->o;
  const dyn_sim_def *d = &s->c.def;
  double t;
  o->ops->get_y(o->ctx, &t, o->y);
  dyn_simcore_initial_state(&s->c, o->q, o->u);
  for (int i = 0; i < o->nq; i++) o->y[o->nQ + o->q_uindex[i]] = o->u[i];
  for (int im = 0; im < s->c.nmuscle; im++) o->y[o->first[im]] = d->a0 ? d->a0[im] : 0.0;
  o->ops->put_y(o->ctx, d->t0_s, o->y);
  const dyn_status st = put_model(s, o->q, 0);
  return st == DYN_OK ? dyn_sim_equilibrate_muscles(s) : st;
}

dyn_sim *dyn_sim_create_with(const dyn_sim_engine_table *e, const dyn_model *m,
                             const dyn_sim_def *def, dyn_error *err) {
  dyn_error_clear(err);
  const dyn_sim_def d = def ? *def : dyn_sim_def_default();
  if (dyn_sim_check_def(m, &d, err) != DYN_OK) return NULL;
  dyn_sim *h = calloc(1, sizeof *h);
  if (!h) {
    dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    return NULL;
  }
  h->engine = e;
  if (dyn_simcore_init(&h->c, m, &d, err) == DYN_OK && e->open(h, err) == DYN_OK) {
    h->ms = malloc(((size_t)h->c.nmuscle + 1) * sizeof *h->ms);
    h->ms_y = malloc(((size_t)h->o.n + 1) * sizeof *h->ms_y);
    if (!h->ms || !h->ms_y) {
      dyn_simcore_fail(&h->c, DYN_ERR_NOMEM, "out of memory");
    } else if (initial_state(h) == DYN_OK && dyn_simode_start(&h->o) == DYN_OK) {
      return h;
    }
    dyn_error_copy(err, &h->c.err);
  }
  dyn_sim_destroy(h);
  return NULL;
}

void dyn_sim_destroy(dyn_sim *s) {
  if (!s) return;
  if (s->eng) s->engine->close(s->eng);
  dyn_simode_free(&s->o);
  dyn_simcore_free(&s->c);
  free(s->ms), free(s->ms_y);
  free(s);
}

const dyn_error *dyn_sim_error(const dyn_sim *s) { return s ? &s->c.err : NULL; }

long dyn_sim_warning_count(const dyn_sim *s, dyn_warning w) {
  if (!s || w < 0 || w >= DYN_WARN_COUNT) return 0;
  return s->c.warnings[w];
}

double dyn_sim_time_s(const dyn_sim *s) {
  return s ? s->o.ops->get_qu(s->o.ctx, NULL, NULL) : NAN;
}

dyn_status dyn_sim_get_cvode_stats(const dyn_sim *s, dyn_cvode_stats *out) {
  if (!s || !out) return DYN_ERR_BAD_ARG;
  return dyn_simode_cvode_stats(&s->o, out);
}

long dyn_sim_rhs_count(const dyn_sim *s) {
  if (!s) return 0;
  return s->o.cv ? dyn_cv_nrhs(s->o.cv) : s->o.ops->simbody_rhs(s->o.ctx);
}

dyn_status dyn_sim_step(dyn_sim *s, double dt_s) {
  if (!s) return DYN_ERR_BAD_ARG;
  s->ms_ok = 0;
  return dyn_simode_step(&s->o, dt_s);
}

dyn_status dyn_sim_get_q(const dyn_sim *s, double *q, int nq) {
  if (!s || !q || nq != s->c.m->mm.nq) return DYN_ERR_BAD_ARG;
  s->o.ops->get_qu(s->o.ctx, q, NULL);
  return DYN_OK;
}

dyn_status dyn_sim_get_u(const dyn_sim *s, double *u, int nq) {
  if (!s || !u || nq != s->c.m->mm.nq) return DYN_ERR_BAD_ARG;
  s->o.ops->get_qu(s->o.ctx, NULL, u);
  return DYN_OK;
}

/* the model coordinates (u 0) or speeds (u 1) from x (nq), the integrator restarted */
static dyn_status set_qu(dyn_sim *s, const double *x, int nq, int u) {
  if (!s || !x || nq != s->c.m->mm.nq) return DYN_ERR_BAD_ARG;
  double t;
  s->o.ops->get_y(s->o.ctx, &t, s->o.y);
  s->ms_ok = 0;
  dyn_status st = put_model(s, x, u ? s->o.nQ : 0);
  return st == DYN_OK ? dyn_simode_start(&s->o) : st;
}

dyn_status dyn_sim_set_q(dyn_sim *s, const double *q, int nq) { return set_qu(s, q, nq, 0); }

dyn_status dyn_sim_set_u(dyn_sim *s, const double *u, int nq) { return set_qu(s, u, nq, 1); }

/* muscle states z (a: off 0, lm: off 1) of every muscle from v (n), the integrator restarted */
static dyn_status set_z(dyn_sim *s, const double *v, int n, int off) {
  if (!s || !v || n != s->c.m->mm.nmuscle || s->c.nmuscle == 0) return DYN_ERR_BAD_ARG;
  dyn_simode *o = &s->o;
  double t;
  o->ops->get_y(o->ctx, &t, o->y);
  for (int im = 0; im < n; im++) o->y[o->first[im] + off] = v[im];
  o->ops->put_y(o->ctx, t, o->y);
  s->ms_ok = 0;
  return dyn_simode_start(o);
}

dyn_status dyn_sim_set_activation(dyn_sim *s, const double *a, int n) { return set_z(s, a, n, 0); }

dyn_status dyn_sim_set_fiber_length(dyn_sim *s, const double *lm, int n) {
  return set_z(s, lm, n, 1);
}

/* the engine state realized through Position and its kinematics, or NULL with the engine's
 * failure in s->c.err */
static const dyn_mkin *pose(dyn_sim *s) {
  char why[512];
  const dyn_mkin *K = s->o.ops->pose(s->o.ctx, s->o.q, why, sizeof why);
  if (!K) dyn_simcore_fail(&s->c, DYN_ERR_INTERNAL, "the multibody engine failed: %s", why);
  return K;
}

/* every muscle's state at the engine state: its a and lm, the muscle model at its path, as the
 * engine's force element evaluates it (dyn_sim_muscle_eval); the copy in s->ms while it holds */
static dyn_status muscle_states(dyn_sim *s, dyn_muscle_state *ms) {
  dyn_simode *o = &s->o;
  const size_t nm = (size_t)s->c.nmuscle, ny = (size_t)o->n;
  double t;
  o->ops->get_y(o->ctx, &t, o->y);
  if (s->ms_ok && t == s->ms_t && memcmp(o->y, s->ms_y, ny * sizeof *o->y) == 0) {
    memcpy(ms, s->ms, nm * sizeof *ms);
    return DYN_OK;
  }
  s->ms_ok = 0;
  const dyn_mkin *K = pose(s);
  if (!K) return s->c.err.code;
  o->ops->get_qu(o->ctx, NULL, o->u);
  for (int im = 0; im < s->c.nmuscle; im++) {
    const double a = o->y[o->first[im]], lm = o->y[o->first[im] + 1];
    dyn_muscle_eval ev;
    const dyn_status st =
        dyn_sim_muscle_eval(&s->c, K, o->path, o->r, im, t, o->q, o->u, a, lm, &ev);
    if (st == DYN_ERR_CALLBACK) {
      return dyn_simcore_fail(&s->c, st, "the excitation callback returned non-zero");
    }
    if (st != DYN_OK) {
      return dyn_simcore_fail(&s->c, st, "the simulation failed: muscle %s: %s",
                              o->mm->muscle[im].name, "non-finite force or state derivative");
    }
    ms[im] = (dyn_muscle_state){ev.e, a, lm, ev.lmdot, ev.lmt, ev.F};
  }
  memcpy(s->ms, ms, nm * sizeof *ms);
  memcpy(s->ms_y, o->y, ny * sizeof *o->y);
  s->ms_t = t;
  s->ms_ok = 1;
  return DYN_OK;
}

dyn_status dyn_sim_equilibrate_muscles(dyn_sim *s) {
  if (!s) return DYN_ERR_BAD_ARG;
  if (s->c.nmuscle == 0) return DYN_OK;
  dyn_simode *o = &s->o;
  const dyn_mkin *K = pose(s);
  if (!K) return s->c.err.code;
  double t;
  o->ops->get_y(o->ctx, &t, o->y);
  dyn_status st = DYN_OK;
  for (int im = 0; st == DYN_OK && im < s->c.nmuscle; im++) {
    dyn_path_eval(o->mm, K, im, o->q, o->path);
    double lm = 0;
    st = dyn_simcore_equilibrate(&s->c, im, o->path->length, o->y[o->first[im]], &lm);
    if (st == DYN_OK) o->y[o->first[im] + 1] = lm;
  }
  o->ops->put_y(o->ctx, t, o->y);  /* the muscles before a failing one stay equilibrated */
  s->ms_ok = 0;                    /* and their muscle model may have changed (the law) */
  if (st != DYN_OK) return st;
  return o->cv || o->started ? dyn_simode_start(o) : DYN_OK;
}

dyn_status dyn_sim_get_moment_arms(dyn_sim *s, double *r, int nmuscle, int nq) {
  if (!s || !r || nmuscle != s->c.m->mm.nmuscle || nq != s->c.m->mm.nq) {
    return DYN_ERR_BAD_ARG;
  }
  const dyn_mkin *K = pose(s);
  if (!K) return s->c.err.code;
  for (int im = 0; im < nmuscle; im++) {
    dyn_path_eval(s->o.mm, K, im, s->o.q, s->o.path);
    dyn_path_moment_arms(s->o.mm, K, s->o.path, r + (size_t)im * nq);
  }
  return DYN_OK;
}

dyn_status dyn_sim_get_udot(dyn_sim *s, double *udot, int nq) {
  if (!s || !udot || nq != s->c.m->mm.nq) return DYN_ERR_BAD_ARG;
  return s->o.ops->udot(s->o.ctx, udot, &s->c.err);
}

dyn_status dyn_sim_get_muscle_states(dyn_sim *s, dyn_muscle_state *ms, int n) {
  if (!s || !ms || n != s->c.m->mm.nmuscle) return DYN_ERR_BAD_ARG;
  if (s->c.nmuscle == 0) { /* muscles off: no states, no forces */
    memset(ms, 0, sizeof *ms * (size_t)n);
    return DYN_OK;
  }
  return muscle_states(s, ms);
}

dyn_status dyn_sim_calc_reaction(dyn_sim *s, int ij, dyn_reaction *out, double *muscle_part,
                                 int nmuscle) {
  const dyn_mmodel *mm = s ? &s->c.m->mm : NULL;
  if (!s || !out || ij < 0 || ij >= mm->njoint || (muscle_part && nmuscle != mm->nmuscle)) {
    return DYN_ERR_BAD_ARG;
  }
  /* the state's q and the muscle tensions (0 with muscles off), the loads at its time */
  const size_t nm = (size_t)mm->nmuscle;
  double *q = malloc((size_t)(mm->nq + 1) * sizeof *q);
  double *F = nm ? calloc(nm, sizeof *F) : NULL;
  dyn_muscle_state *ms = nm ? malloc(nm * sizeof *ms) : NULL;
  if (!q || (nm && (!F || !ms))) {
    free(q), free(F), free(ms);
    return dyn_simcore_fail(&s->c, DYN_ERR_NOMEM, "out of memory");
  }
  const double t = s->o.ops->get_qu(s->o.ctx, q, NULL);
  dyn_status st = DYN_OK;
  if (s->c.nmuscle > 0 && (st = muscle_states(s, ms)) == DYN_OK) {
    for (size_t im = 0; im < nm; im++) F[im] = ms[im].F;
  }
  const int nload = s->c.def.load ? s->c.def.nload : 0;
  if (st == DYN_OK && nload > 0 && dyn_simcore_loads(&s->c, t) != DYN_OK) {
    st = dyn_simcore_fail(&s->c, DYN_ERR_CALLBACK, "the load callback returned non-zero");
  }
  if (st == DYN_OK) {
    st = s->o.ops->reaction(s->o.ctx, ij, q, F, nload > 0 ? s->c.loads : NULL, nload, out,
                            muscle_part, &s->c.err);
  }
  free(q), free(F), free(ms);
  return st;
}
