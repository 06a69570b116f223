/* core.c -- the part of a simulation that needs no Simbody (sim.h): muscle parameters,
 * excitations and the user callbacks at the input time, the discontinuities of the inputs and
 * the integration segments between them, one muscle's contribution to the ODE and its
 * Jacobian columns, the initial fibre lengths, the warnings. ode.c calls these from the CVODE
 * right-hand side, Jacobian and step, c_api/shim/sim.cpp from its force elements. */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim.h"

dyn_status dyn_simcore_fail(dyn_simcore *c, dyn_status code, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  dyn_error_vset(&c->err, code, NULL, 0, fmt, ap);
  va_end(ap);
  return code;
}

double dyn_sim_break_delta(double b) {
  /* wider than the round-off allowance of step functions (1e-12 of the knot span,
   * src/io/function.c) for spans up to 100 s; a smooth input moves by a negligible amount */
  return 1e-10 * (1 + fabs(b));
}

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* The discontinuity times of a sim: the def's (those of its callbacks) and, when the muscle
 * file's excitations drive the muscles, their pulse edges
 * (docs/formats.md#onset-offset-and-level) and the knots of time-abscissa step functions where
 * the value changes (docs/formats.md#msl-excitations: 0 before the first knot). Sorted; those
 * closer than 2 break_delta merged. Gencoord-abscissa step functions give CVODE root functions
 * instead (root_m, root_k: their jump times depend on the motion; docs/model.md#integrators). */
static dyn_status collect_breaks(dyn_simcore *c) {
  const dyn_sim_def *d = &c->def;
  const dyn_mmodel *mm = &c->m->mm;
  size_t cap = (size_t)(d->discontinuity_s ? d->ndiscontinuity : 0) + 1;
  for (int im = 0; im < mm->nmuscle; im++) {
    cap += 2 + (mm->muscle[im].excitation ? (size_t)mm->muscle[im].excitation->n : 0);
  }
  double *b = malloc(sizeof(double) * cap);
  if (!b) return DYN_ERR_NOMEM;
  int n = 0;
  for (int i = 0; d->discontinuity_s && i < d->ndiscontinuity; i++) {
    if (isfinite(d->discontinuity_s[i])) b[n++] = d->discontinuity_s[i];
  }
  for (int im = 0; d->muscles && !d->excitation && im < mm->nmuscle; im++) {
    const dyn_mmuscle *M = &mm->muscle[im];
    if (M->info.has_pulse) {
      if (M->info.level != 0 && M->info.offset_s > M->info.onset_s) {
        b[n++] = M->info.onset_s;
        b[n++] = M->info.offset_s;
      }
    } else if (M->excitation && M->excitation_iq < 0 && M->excitation->kind == DYN_FUNC_STEP) {
      double prev = 0;
      for (int k = 0; k < M->excitation->n; k++) {
        if (M->excitation->y[k] != prev) b[n++] = M->excitation->x[k];
        prev = M->excitation->y[k];
      }
    } else if (M->excitation && M->excitation->kind == DYN_FUNC_STEP &&
               d->integrator == DYN_INTEGRATOR_CVODE) {
      /* a gencoord abscissa: its jumps are roots of q - knot (docs/model.md#integrators) */
      double prev = 0;
      for (int k = 0; k < M->excitation->n; k++) {
        if (M->excitation->y[k] != prev) {
          c->root_m[c->nroot] = im;
          c->root_k[c->nroot++] = k;
        }
        prev = M->excitation->y[k];
      }
    }
  }
  qsort(b, (size_t)n, sizeof *b, cmp_double);
  c->nbreak = 0;
  for (int i = 0; i < n; i++) {
    if (c->nbreak == 0 || b[i] - b[c->nbreak - 1] > 2 * dyn_sim_break_delta(b[i])) {
      b[c->nbreak++] = b[i];
    }
  }
  c->breaks = b;
  return DYN_OK;
}

/* Muscle im's excitation is constant between the sim's known discontinuities
 * (collect_breaks): no callback, and a pulse, a step function of time, or none (0). */
static int piecewise_constant_excitation(const dyn_simcore *c, int im) {
  const dyn_mmuscle *M = &c->m->mm.muscle[im];
  if (c->def.excitation) return 0;
  if (M->info.has_pulse || !M->excitation) return 1;
  return M->excitation_iq < 0 && M->excitation->kind == DYN_FUNC_STEP;
}

dyn_status dyn_simcore_init(dyn_simcore *c, const dyn_model *m, const dyn_sim_def *d,
                            dyn_error *err) {
  memset(c, 0, sizeof *c);
  c->m = m;
  c->def = *d;
  c->exc_t = NAN;
  c->clamp_t = INFINITY;
  const int nm = m->mm.nmuscle;
  c->exc_time_only = 1; /* fixed for the sim: computed once here, not per right-hand side */
  for (int i = 0; i < nm; i++) {
    c->exc_time_only = c->exc_time_only && m->mm.muscle[i].excitation_iq < 0;
  }
  c->exc = calloc((size_t)nm + 1, sizeof(double));
  c->active_points = malloc(sizeof(int) * ((size_t)nm + 1));
  c->params = calloc((size_t)nm + 1, sizeof(dyn_muscle_params));
  c->loads = calloc((size_t)(d->load && d->nload > 0 ? d->nload : 0) + 1, sizeof *c->loads);
  size_t nknot = 1;
  for (int im = 0; im < nm; im++) {
    if (m->mm.muscle[im].excitation) nknot += (size_t)m->mm.muscle[im].excitation->n;
  }
  c->root_m = malloc(sizeof(int) * nknot);
  c->root_k = malloc(sizeof(int) * nknot);
  c->lock_x = malloc(sizeof(double) * ((size_t)nm + 1));
  c->exact_act = calloc((size_t)nm + 1, 1);
  c->act0 = calloc((size_t)nm + 1, sizeof(double));
  c->anchor_t = NAN;
  if (!c->exc || !c->active_points || !c->params || !c->loads || !c->root_m || !c->root_k ||
      !c->lock_x || !c->exact_act || !c->act0 || collect_breaks(c) != DYN_OK) {
    return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  }
  c->def.discontinuity_s = NULL; /* copied; the caller's array need not outlive create */
  c->def.ndiscontinuity = 0;
  for (int im = 0; im < nm; im++) {
    c->active_points[im] = -1;
    c->lock_x[im] = NAN;
  }
  for (int im = 0; d->muscles && im < nm; im++) {
    const dyn_mmuscle *M = &m->mm.muscle[im];
    const dyn_muscle_law law = d->muscle_law ? d->muscle_law[im] : M->info.law;
    if (!dyn_muscle_law_name(law)) {
      return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "muscle %s: unknown muscle law %d",
                           M->name, (int)law);
    }
    c->params[im] = dyn_sim_muscle_params(m, im, law);
    dyn_status st = dyn_muscle_params_check(&c->params[im], M->name, err);
    if (st != DYN_OK) return st;
    c->nmuscle = im + 1;
    c->exact_act[im] = law == DYN_MUSCLE_SIMM4 && piecewise_constant_excitation(c, im);
    c->nexact += c->exact_act[im];
  }
  return DYN_OK;
}

void dyn_simcore_free(dyn_simcore *c) {
  free(c->exc);
  free(c->active_points);
  free(c->params);
  free(c->loads);
  free(c->breaks);
  free(c->root_m);
  free(c->root_k);
  free(c->lock_x);
  free(c->exact_act);
  free(c->act0);
  c->exact_act = NULL;
  c->act0 = NULL;
  c->root_m = c->root_k = NULL;
  c->lock_x = NULL;
  c->exc = NULL;
  c->active_points = NULL;
  c->params = NULL;
  c->loads = NULL;
  c->breaks = NULL;
}

double dyn_simcore_next_break(const dyn_simcore *c, double t) {
  for (int i = 0; i < c->nbreak; i++) {
    const double b = c->breaks[i];
    if (b > t + 2 * dyn_sim_break_delta(b)) return b;
  }
  return INFINITY;
}

void dyn_simcore_segment(dyn_simcore *c, double t, double tout, double *te, int *restart,
                         double *limit) {
  const double b = dyn_simcore_next_break(c, t);
  /* (b infinite: no discontinuity left, no restart; break_delta(b) is infinite then too) */
  const int near_end = isfinite(b) && fabs(b - tout) <= 2 * dyn_sim_break_delta(b);
  const int at_break = b < tout || near_end;
  *te = (at_break && !near_end) ? b : tout;
  *restart = at_break;
  *limit = at_break ? *te : b;
  c->clamp_t = isfinite(b) ? b - dyn_sim_break_delta(b) : INFINITY;
}

void dyn_simcore_roots(const dyn_simcore *c, const double *q, double *g) {
  const dyn_mmodel *mm = &c->m->mm;
  for (int j = 0; j < c->nroot; j++) {
    const dyn_mmuscle *M = &mm->muscle[c->root_m[j]];
    const int iq = M->excitation_iq;
    g[j] = q[iq] * mm->q[iq].user_per_si - M->excitation->x[c->root_k[j]];
  }
}

void dyn_simcore_lock_pieces(dyn_simcore *c, const double *q, const int *dirs) {
  if (c->nroot == 0) return;
  const dyn_mmodel *mm = &c->m->mm;
  for (int im = 0; im < mm->nmuscle; im++) c->lock_x[im] = NAN;
  for (int j = 0; j < c->nroot; j++) {
    const int iq = mm->muscle[c->root_m[j]].excitation_iq;
    c->lock_x[c->root_m[j]] = q[iq] * mm->q[iq].user_per_si;
  }
  for (int j = 0; dirs && j < c->nroot; j++) {
    const double xk = mm->muscle[c->root_m[j]].excitation->x[c->root_k[j]];
    if (dirs[j] != 0) c->lock_x[c->root_m[j]] = xk + dirs[j] * dyn_sim_break_delta(xk);
  }
}

double dyn_simcore_input_time(const dyn_simcore *c, double t) {
  return t < c->clamp_t ? t : c->clamp_t;
}

/* *v clamped to [0, 1] (NaN -> 0); 1 when it was outside */
static int clamp_unit(double *v) {
  if (*v >= 0.0 && *v <= 1.0) return 0;
  *v = *v > 1.0 ? 1.0 : 0.0;
  return 1;
}

/* muscle im's excitation from the muscle file at time t and q */
static double file_excitation(const dyn_simcore *c, int im, double t, const double *q) {
  const dyn_mmodel *mm = &c->m->mm;
  const dyn_mmuscle *M = &mm->muscle[im];
  if (M->info.has_pulse) {
    /* docs/formats.md#onset-offset-and-level: level for onset <= t < offset, else 0 */
    return (t >= M->info.onset_s && t < M->info.offset_s) ? M->info.level : 0.0;
  }
  if (!M->excitation) return 0;
  double x = M->excitation_iq < 0 ? t : q[M->excitation_iq] * mm->q[M->excitation_iq].user_per_si;
  if (M->excitation_iq >= 0 && isfinite(c->lock_x[im])) x = c->lock_x[im]; /* a held piece */
  const double e = dyn_function_eval(M->excitation, x, NULL, NULL);
  /* docs/formats.md#msl-excitations: a step function is 0 before its first knot */
  return M->excitation->kind == DYN_FUNC_STEP && x < M->excitation->x[0] ? 0 : e;
}

const double *dyn_simcore_excitations(dyn_simcore *c, double t, const double *q) {
  const dyn_mmodel *mm = &c->m->mm;
  const int nm = mm->nmuscle;
  t = dyn_simcore_input_time(c, t);
  if (c->def.excitation) {
    if (t == c->exc_t) return c->exc;
    if (c->def.excitation(t, nm, c->exc, c->def.user_data) != 0) {
      c->callback_failed = 1;
      return NULL;
    }
    c->exc_t = t;
  } else {
    if (c->exc_time_only && t == c->exc_t) return c->exc;
    c->exc_t = c->exc_time_only ? t : NAN;
    for (int i = 0; i < nm; i++) c->exc[i] = file_excitation(c, i, t, q);
  }
  for (int i = 0; i < nm; i++) c->warnings[DYN_WARN_EXCITATION_CLAMP] += clamp_unit(&c->exc[i]);
  return c->exc;
}

/* lengthening velocity of a path with moment arms r at rates u: -sum r_j u_j */
static double lengthening(const dyn_simcore *c, const double *r, const double *u) {
  double vmt = 0;
  for (int j = 0; j < c->m->mm.nq; j++) vmt -= r[j] * u[j];
  return vmt;
}

void dyn_simcore_anchor(dyn_simcore *c, double t, const double *y, const int *first) {
  c->anchor_t = t;
  for (int im = 0; im < c->nmuscle; im++) c->act0[im] = y[first[im]];
}

int dyn_simcore_activation_is_exact(const dyn_simcore *c, int im) {
  return c->exact_act[im] && !isnan(c->anchor_t);
}

/* docs/model.md#exact-activation: with e constant since the anchor (t0, a0), model 4's
 * activation law is linear in a with one rate k on the whole interval (a moves towards e and
 * never crosses it, so the branch of e >= a is that of e >= a0):
 *   a(t) = e + (a0 - e) exp(-k (t - t0)),  k = (c1 e + c2) / tau if e >= a0, else c2 / tau. */
static double exact_activation(const dyn_simcore *c, int im, double t, double e) {
  const dyn_muscle_params *p = &c->params[im];
  const double a0 = c->act0[im];
  const double k = (e >= a0 ? p->c1 * e + p->c2 : p->c2) / p->timescale_s;
  return e + (a0 - e) * exp(-k * (t - c->anchor_t));
}

double dyn_simcore_activation(dyn_simcore *c, int im, double t, double a) {
  if (!dyn_simcore_activation_is_exact(c, im)) return a;
  /* an exact muscle's excitation is a function of time alone (no q) */
  double e = file_excitation(c, im, dyn_simcore_input_time(c, t), NULL);
  clamp_unit(&e); /* as dyn_simcore_excitations (which counts the clamps, once per evaluation) */
  return exact_activation(c, im, t, e);
}

dyn_status dyn_simcore_muscle(dyn_simcore *c, int im, double t, const double *q,
                              const double *u, const double *r, double lmt, double a, double lm,
                              dyn_muscle_eval *out) {
  const double vmt = lengthening(c, r, u);
  const double *e = dyn_simcore_excitations(c, t, q);
  if (!e) return DYN_ERR_CALLBACK;
  if (dyn_simcore_activation_is_exact(c, im)) a = exact_activation(c, im, t, e[im]);
  out->e = e[im];
  out->lmt = lmt;
  out->F = dyn_muscle_derivs(&c->params[im], out->e, a, lm, lmt, vmt, &out->adot, &out->lmdot,
                             &out->out);
  if (!isfinite(out->F) || !isfinite(out->adot) || !isfinite(out->lmdot)) return DYN_ERR_STEP;
  return DYN_OK;
}

void dyn_simcore_muscle_jacobian(const dyn_simcore *c, int im, double e, const double *r,
                                 const double *u, double lmt, double a, double lm, double J[6]) {
  const dyn_muscle_params *p = &c->params[im];
  const double vmt = lengthening(c, r, u);
  double ad0, ld0, ad1, ld1;
  const double F0 = dyn_muscle_derivs(p, e, a, lm, lmt, vmt, &ad0, &ld0, NULL);
  /* the right-hand side does not read an exact activation's state: its column is zero (and
     the caller passes the exact a) */
  const int first = dyn_simcore_activation_is_exact(c, im);
  J[0] = J[1] = J[2] = 0;
  for (int col = first; col < 2; col++) {
    const double base = col ? lm : a, scale = col ? p->L0_m : 1.0;
    const double h = 1.4901161193847656e-08 * (scale < fabs(base) ? fabs(base) : scale);
    const double F1 = col ? dyn_muscle_derivs(p, e, a, lm + h, lmt, vmt, &ad1, &ld1, NULL)
                          : dyn_muscle_derivs(p, e, a + h, lm, lmt, vmt, &ad1, &ld1, NULL);
    J[3 * col] = (ad1 - ad0) / h;
    J[3 * col + 1] = (ld1 - ld0) / h;
    J[3 * col + 2] = (F1 - F0) / h;
  }
}

dyn_status dyn_simcore_torques(dyn_simcore *c, double t, const double *q, const double *u,
                               double *tau) {
  const int nq = c->m->mm.nq;
  for (int i = 0; i < nq; i++) tau[i] = 0;
  if (c->def.torque(dyn_simcore_input_time(c, t), nq, q, u, tau, c->def.user_data) != 0) {
    c->callback_failed = 1;
    return DYN_ERR_CALLBACK;
  }
  return DYN_OK;
}

dyn_status dyn_simcore_loads(dyn_simcore *c, double t) {
  memset(c->loads, 0, sizeof *c->loads * (size_t)c->def.nload);
  if (c->def.load(dyn_simcore_input_time(c, t), c->def.nload, c->loads, c->def.user_data) != 0) {
    c->callback_failed = 1;
    return DYN_ERR_CALLBACK;
  }
  return DYN_OK;
}

dyn_status dyn_simcore_equilibrate(dyn_simcore *c, int im, double lmt, double a, double *lm) {
  clamp_unit(&a);
  dyn_muscle_eq_info info;
  /* DYN_EQUILIBRIUM_PIPELINE: balance with the file's passive curve where that has a clean
   * root (a taut tendon and |residual| <= 1e-8 F0), else fall back to the dynamics' own law */
  dyn_muscle_params *p = &c->params[im];
  const int want_file = c->def.equilibrium == DYN_EQUILIBRIUM_PIPELINE && p->law == DYN_MUSCLE_SIMM4;
  p->eq_file_passive = want_file && p->passive;
  dyn_status st = DYN_OK;
  if (p->eq_file_passive) {
    dyn_error e2;
    st = dyn_muscle_calc_equilibrium(p, lmt, a, lm, &info, &e2);
    if (st != DYN_OK || info.kind != DYN_EQ_TAUT || !(fabs(info.residual_N) <= 1e-8 * p->F0_N)) {
      p->eq_file_passive = 0;
    }
  }
  if (want_file && !p->eq_file_passive) c->warnings[DYN_WARN_EQUILIBRIUM_FALLBACK]++;
  if (!p->eq_file_passive) st = dyn_muscle_calc_equilibrium(p, lmt, a, lm, &info, &c->err);
  if (st != DYN_OK) return st;
  if (info.kind != DYN_EQ_TAUT) c->warnings[DYN_WARN_FIBER_CLAMP]++;
  return DYN_OK;
}

void dyn_simcore_path_points(dyn_simcore *c, int im, int n) {
  /* docs/formats.md#msl-path-points: conditional points switching are counted */
  if (c->active_points[im] >= 0 && n != c->active_points[im]) {
    c->warnings[DYN_WARN_PATH_SWITCH]++;
  }
  c->active_points[im] = n;
}

int dyn_sim_fd_columns(int (*f)(double t, const double *y, double *ydot, void *ud), void *ud,
                       double t, const double *y, const double *fy, int n, int ncol, double *J) {
  double *yy = malloc(sizeof(double) * 2 * (size_t)n);
  if (!yy) return 1; /* recoverable for CVODE: it retries */
  double *f1 = yy + n;
  memcpy(yy, y, sizeof(double) * (size_t)n);
  int rc = 0;
  for (int col = 0; rc == 0 && col < ncol; col++) {
    const double h = 1.4901161193847656e-08 * (1.0 < fabs(y[col]) ? fabs(y[col]) : 1.0);
    yy[col] = y[col] + h;
    rc = f(t, yy, f1, ud);
    yy[col] = y[col];
    for (int i = 0; rc == 0 && i < n; i++) J[(size_t)col * n + i] = (f1[i] - fy[i]) / h;
  }
  free(yy);
  return rc;
}

void dyn_simcore_initial_state(const dyn_simcore *c, double *q, double *u) {
  const dyn_mmodel *mm = &c->m->mm;
  for (int i = 0; i < mm->nq; i++) {
    q[i] = c->def.q0 ? c->def.q0[i] : mm->q[i].default_value;
    u[i] = c->def.u0 ? c->def.u0[i] : 0.0;
  }
}

void dyn_sim_jacobian_pattern(int n, int nQ, int nU, const int *first, int nmuscle,
                              const char *dep, int *colptr, int *rowind) {
  int nnz = 0;
  colptr[0] = 0;
  for (int col = 0; col < n; col++) {
    int owner = -1; /* the y index of the a of the muscle whose state this column is */
    for (int k = 0; k < nmuscle && col >= nQ + nU; k++) {
      if (col == first[k] || col == first[k] + 1) owner = first[k];
    }
    if (owner < 0) {
      const int mob = col < nQ ? col : col - nQ; /* the mobility of a q or u column */
      for (int i = 0; i < n; i++) {
        int k = -1; /* the muscle whose state row i is */
        for (int kk = 0; dep && i >= nQ + nU && kk < nmuscle && k < 0; kk++) {
          if (i == first[kk] || i == first[kk] + 1) k = kk;
        }
        if (k < 0 || dep[(size_t)k * nU + mob]) rowind[nnz++] = i;
      }
    } else {
      for (int i = nQ; i < nQ + nU; i++) rowind[nnz++] = i;
      rowind[nnz++] = owner;
      rowind[nnz++] = owner + 1;
    }
    colptr[col + 1] = nnz;
  }
}
