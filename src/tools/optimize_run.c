/* optimize_run.c -- dyn_optimizer_run: global sampling + multi-start NLopt refinement on a
 * pthread pool, deterministic for a seed whatever the thread count.
 *
 * Why our own global phase: NLopt's global methods (CRS2, ISRES, DIRECT) call the objective one
 * point at a time, so they cannot use more than one core. The global phase is therefore a
 * seeded Latin-hypercube sample (McKay, Beckman & Conover 1979: each variable's [0, 1] cut into
 * n strata, one point per stratum, strata paired by independent random permutations), whose
 * points are independent and evaluated by all threads. Each point's result goes to its own
 * slot, so the ranking (objective, then index) does not depend on which thread ran what.
 * The local phase is K independent NLopt runs (Powell's BOBYQA, or Rowan's Subplex) from the K
 * best distinct sample points; each run is serial and deterministic, runs go to threads from a
 * queue, and their results are combined in start order. A final Levenberg-Marquardt polish on
 * the trajectory residuals (optimize_lm.c) starts from the best point and from the other local
 * results, 40 % of the budget. Only the progress report (the "best so far" at some wall time)
 * depends on timing.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <nlopt.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "common/dyn_internal.h"
#include "tools/cmaes_glue.h"
#include "tools/optimize_internal.h"
#include "tools/tools_internal.h"


/* ------------------------------------------------------------------------------------------ */
/* seeded generator: splitmix64 (Steele, Lea & Flood 2014), explicit state, no globals          */

static uint64_t splitmix64(uint64_t *s) {
  uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
static double rand01(uint64_t *s) { return (double)(splitmix64(s) >> 11) * 0x1.0p-53; }

/* ------------------------------------------------------------------------------------------ */
/* shared run state                                                                            */

typedef struct local_out {
  double f;          /* best objective of the run */
  double *u;         /* (nx) its point */
  long evals, failures;
} local_out;

typedef struct run_state {
  const dyn_optimizer *o;
  const dyn_optimize_def *d;
  int nx;
  int nrow_h;        /* rows of the current horizon stage */
  /* phase 1 */
  int ng;
  double *gu;        /* (ng x nx) sample points */
  double *gf;        /* (ng) objectives */
  int *gfail;        /* (ng) */
  /* phase 2 */
  int nstart;
  const double **start_u; /* (starts) */
  long local_budget;
  local_out *lo;     /* (nstart) */
  double *carry;     /* (nstart x nx) start points of a stage > 1 */
  int nstage, stage;
  /* task queue and progress, under mu */
  pthread_mutex_t mu;
  pthread_cond_t cv;
  int ntask, next_task, done_task, running;
  int phase;
  long evals, failures;
  double best_f, best_rms;
  int stop;          /* progress callback asked to stop */
  dyn_status worker_status;
  dyn_error worker_err;
  /* CMAES method */
  int nthread;
  double t_start, deadline; /* dyn_now_s() values; deadline 0 = none */
  int cap;                  /* rows allocated in gu, gf, gfail */
  double handover;          /* stop the CMA-ES run once a point scores below this, deg */
  int handed_over;
  int timed_out;
} run_state;

/* one evaluation at the search tolerance, with progress bookkeeping */
static double eval_u(run_state *rs, const double *u, int *failed) {
  dyn_optimize_eval ev;
  dyn_error err;
  double *x = malloc(sizeof(double) * (size_t)rs->nx);
  dyn_status st = x ? DYN_OK : dyn_error_set(&err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  if (x) {
    dyn_opt_u_to_x(rs->o, u, x);
    st = dyn_opt_evaluate_rows(rs->o, x, rs->nx, 0, rs->nrow_h, &ev, &err);
    free(x);
  }
  pthread_mutex_lock(&rs->mu);
  rs->evals++;
  if (st != DYN_OK && rs->worker_status == DYN_OK) {
    rs->worker_status = st;
    rs->worker_err = err;
  }
  if (st == DYN_OK && ev.failed) rs->failures++;
  if (st == DYN_OK && ev.objective < rs->best_f) {
    rs->best_f = ev.objective;
    rs->best_rms = ev.rms_deg;
  }
  pthread_mutex_unlock(&rs->mu);
  *failed = st != DYN_OK || ev.failed;
  /* an internal error (never a failed simulation) scores like a failure and stops the run */
  return st == DYN_OK ? ev.objective : 2 * rs->o->def.failure_penalty_deg;
}

static int should_stop(run_state *rs) {
  pthread_mutex_lock(&rs->mu);
  int s = rs->stop || rs->worker_status != DYN_OK;
  pthread_mutex_unlock(&rs->mu);
  return s;
}

/* phase 2: one NLopt run */
typedef struct local_ctx {
  run_state *rs;
  local_out *out;
  nlopt_opt opt;
} local_ctx;

static double local_objective(unsigned n, const double *u, double *grad, void *ud) {
  (void)n;
  (void)grad; /* derivative-free methods only */
  local_ctx *c = ud;
  if (c->out->evals >= c->rs->local_budget || should_stop(c->rs)) {
    nlopt_force_stop(c->opt);
    return c->out->f * c->out->f;
  }
  int failed;
  double f = eval_u(c->rs, u, &failed);
  c->out->evals++;
  /* NLopt sees f^2 (same minimizer, f >= 0): smooth at a zero-residual optimum, where the
     quadratic models of BOBYQA fit it much better than the cone of an RMS */
  double f2 = f * f;
  c->out->failures += failed;
  /* keep the run's best ourselves: the first of equal values wins, as in NLopt */
  if (f < c->out->f) {
    c->out->f = f;
    memcpy(c->out->u, u, sizeof(double) * n);
  }
  return f2;
}

static void run_local(run_state *rs, int k) {
  local_out *out = &rs->lo[k];
  const int nx = rs->nx;
  out->f = HUGE_VAL;
  memcpy(out->u, rs->start_u[k], sizeof(double) * (size_t)nx);
  nlopt_opt opt = nlopt_create(rs->d->local == DYN_OPT_LOCAL_SBPLX ? NLOPT_LN_SBPLX : NLOPT_LN_BOBYQA,
                               (unsigned)nx);
  if (!opt) {
    pthread_mutex_lock(&rs->mu);
    if (rs->worker_status == DYN_OK) {
      rs->worker_status = dyn_error_set(&rs->worker_err, DYN_ERR_INTERNAL, NULL, 0,
                                        "nlopt_create failed");
    }
    pthread_mutex_unlock(&rs->mu);
    return;
  }
  local_ctx c = {rs, out, opt};
  double *lb = malloc(sizeof(double) * 4 * (size_t)nx), *ub = lb + nx, *step = ub + nx;
  double *u = step + nx;
  if (!lb) {
    nlopt_destroy(opt);
    pthread_mutex_lock(&rs->mu);
    if (rs->worker_status == DYN_OK) {
      rs->worker_status = dyn_error_set(&rs->worker_err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    }
    pthread_mutex_unlock(&rs->mu);
    return;
  }
  for (int i = 0; i < nx; i++) {
    lb[i] = 0;
    ub[i] = 1;
    step[i] = rs->d->local_step;
    u[i] = rs->start_u[k][i];
  }
  nlopt_set_lower_bounds(opt, lb);
  nlopt_set_upper_bounds(opt, ub);
  nlopt_set_initial_step(opt, step);
  nlopt_set_min_objective(opt, local_objective, &c);
  /* budget enforced in local_objective too (force_stop), so NLopt's count cannot overrun */
  nlopt_set_maxeval(opt, (int)rs->local_budget);
  nlopt_set_ftol_abs(opt, rs->d->ftol_abs_deg * rs->d->ftol_abs_deg);
  nlopt_set_xtol_abs1(opt, 1e-6); /* 1e-6 of a range: 1 us of a 1 s span */
  double f;
  nlopt_optimize(opt, u, &f); /* any stop reason is fine: we keep the best point seen */
  nlopt_destroy(opt);
  free(lb);
}

/* a worker: take tasks until the queue of the current phase is empty */
static void *worker(void *arg) {
  run_state *rs = arg;
  for (;;) {
    pthread_mutex_lock(&rs->mu);
    int k = rs->next_task < rs->ntask && !rs->stop && rs->worker_status == DYN_OK
                ? rs->next_task++
                : -1;
    pthread_mutex_unlock(&rs->mu);
    if (k < 0) break;
    if (rs->phase == 1) {
      int failed;
      rs->gf[k] = eval_u(rs, rs->gu + (size_t)k * rs->nx, &failed);
      rs->gfail[k] = failed;
    } else {
      run_local(rs, k);
    }
    pthread_mutex_lock(&rs->mu);
    rs->done_task++;
    pthread_cond_broadcast(&rs->cv);
    pthread_mutex_unlock(&rs->mu);
  }
  pthread_mutex_lock(&rs->mu);
  rs->running--;
  pthread_cond_broadcast(&rs->cv);
  pthread_mutex_unlock(&rs->mu);
  return NULL;
}

static int report(run_state *rs, double t_start) {
  const dyn_optimize_def *d = rs->d;
  if (!d->progress) return 0;
  dyn_optimize_progress p;
  pthread_mutex_lock(&rs->mu);
  p.phase = rs->phase;
  p.stage = rs->stage;
  p.nstage = rs->nstage;
  p.horizon_s = rs->o->t[rs->nrow_h - 1];
  p.evaluations = rs->evals;
  p.failures = rs->failures;
  p.best_objective = rs->best_f;
  p.best_rms_deg = rs->best_rms;
  pthread_mutex_unlock(&rs->mu);
  p.max_evaluations = d->max_evals;
  p.elapsed_s = dyn_now_s() - t_start;
  return d->progress(&p, d->user_data);
}

/* run ntask tasks of `phase` on nthread workers; the calling thread reports progress */
static dyn_status run_phase(run_state *rs, int phase, int ntask, int nthread, double t_start,
                            dyn_error *err) {
  rs->phase = phase;
  rs->ntask = ntask;
  rs->next_task = 0;
  rs->done_task = 0;
  int n = nthread < ntask ? nthread : ntask; /* sized by the run: no fixed cap */
  pthread_t *th = malloc(sizeof *th * (size_t)(n > 0 ? n : 1));
  if (!th) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  rs->running = 0;
  for (int i = 0; i < n; i++) {
    if (pthread_create(&th[i], NULL, worker, rs) != 0) {
      /* fewer threads: the queue still gets done by those that started */
      if (i == 0) {
        free(th);
        return dyn_error_set(err, DYN_ERR_INTERNAL, NULL, 0, "cannot start a worker thread");
      }
      n = i;
      break;
    }
    pthread_mutex_lock(&rs->mu);
    rs->running++;
    pthread_mutex_unlock(&rs->mu);
  }
  double interval = rs->d->progress_interval_s > 0 ? rs->d->progress_interval_s : 0.25;
  for (;;) {
    pthread_mutex_lock(&rs->mu);
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    double when = ts.tv_sec + 1e-9 * ts.tv_nsec + interval;
    ts.tv_sec = (time_t)when;
    ts.tv_nsec = (long)((when - (double)ts.tv_sec) * 1e9);
    int rc = 0;
    while (rs->running > 0 && rc != ETIMEDOUT) rc = pthread_cond_timedwait(&rs->cv, &rs->mu, &ts);
    int finished = rs->running == 0;
    pthread_mutex_unlock(&rs->mu);
    if (report(rs, t_start) != 0) {
      pthread_mutex_lock(&rs->mu);
      rs->stop = 1;
      pthread_mutex_unlock(&rs->mu);
    }
    if (finished) break;
  }
  for (int i = 0; i < n; i++) pthread_join(th[i], NULL);
  free(th);
  return DYN_OK;
}

/* Latin hypercube of n points in [0, 1]^dim, written to pts (n x stride) at column off */
static void latin_hypercube(uint64_t *state, int n, int dim, double *pts, int stride, int off,
                            int *perm) {
  for (int i = 0; i < dim; i++) {
    for (int k = 0; k < n; k++) perm[k] = k;
    for (int k = n - 1; k > 0; k--) { /* Fisher-Yates */
      int j = (int)(splitmix64(state) % (uint64_t)(k + 1));
      int t = perm[k];
      perm[k] = perm[j];
      perm[j] = t;
    }
    for (int k = 0; k < n; k++) pts[(size_t)k * stride + off + i] = (perm[k] + rand01(state)) / n;
  }
}

/* A muscle is "tested" by horizon t_h if its pulse in the incumbent u starts before t_h with a
 * non-zero level and duration: the data up to t_h then say something about its three numbers.
 * Untested muscles of later stages are resampled, tested ones keep the incumbent's values. */
static int tested(const dyn_optimizer *o, const double *u, int j, double t_h) {
  /* muscle j's pulse as dyn_opt_u_to_x maps it */
  const double T = o->t1_s - o->t0_s, *uj = u + 3 * j;
  const double on = o->t0_s + fmin(1, fmax(0, uj[0])) * T;
  const double off = fmin(on + fmin(1, fmax(0, uj[1])) * T, o->t1_s);
  return on < t_h && off > on && fmin(1, fmax(0, uj[2])) > 0.02;
}

/* stage sample: stage 1 = point 0 (the muscle file's pulses) + a Latin hypercube of the whole
 * cube; stage s > 1 = the carried points + points made from the best carried one (inc) with
 * the triples of its untested muscles replaced by a Latin hypercube of their sub-cube */
static int make_sample(run_state *rs, int stage, uint64_t *state, const double *carry, int ncarry,
                       const double *inc, double t_prev, int *perm) {
  const dyn_optimizer *o = rs->o;
  const int nx = rs->nx, ng = rs->ng;
  int n = 0;
  if (stage == 1) {
    dyn_opt_x_to_u(o, o->x0, rs->gu);
    n = 1;
    if (ng > 1) latin_hypercube(state, ng - 1, nx, rs->gu + nx, nx, 0, perm);
    return ng;
  }
  for (int k = 0; k < ncarry && n < ng; k++, n++) {
    memcpy(rs->gu + (size_t)n * nx, carry + (size_t)k * nx, sizeof(double) * (size_t)nx);
  }
  int nfree = ng - n;
  if (nfree <= 0) return n;
  for (int k = 0; k < nfree; k++) memcpy(rs->gu + (size_t)(n + k) * nx, inc, sizeof(double) * nx);
  int anyfree = 0;
  for (int j = 0; j < o->nopt; j++) {
    if (tested(o, inc, j, t_prev)) continue;
    latin_hypercube(state, nfree, 3, rs->gu + (size_t)n * nx, nx, 3 * j, perm);
    anyfree = 1;
  }
  /* every muscle tested: perturb all around the incumbent instead (+-0.1, clipped) */
  if (!anyfree) {
    latin_hypercube(state, nfree, nx, rs->gu + (size_t)n * nx, nx, 0, perm);
    for (int k = 0; k < nfree; k++) {
      double *p = rs->gu + (size_t)(n + k) * nx;
      for (int i = 0; i < nx; i++) p[i] = fmin(1, fmax(0, inc[i] + 0.2 * (p[i] - 0.5)));
    }
  }
  return ng;
}

typedef struct rank {
  double f;
  int i;
} rank;
static int rank_cmp(const void *a, const void *b) {
  const rank *x = a, *y = b;
  if (x->f < y->f) return -1;
  if (x->f > y->f) return 1;
  return x->i < y->i ? -1 : x->i > y->i;
}

static int online_cores(void) {
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n < 1 ? 1 : n > 65536 ? 65536 : (int)n;
}

static int horizon_rows(const dyn_optimizer *o, int stage, int nstage) {
  int n = stage >= nstage ? o->nrow : (int)((stage * (long)o->nrow + nstage - 1) / nstage);
  return n < 2 ? 2 : n;
}

/* ------------------------------------------------------------------------------------------ */
/* the default method: static guess, IPOP-CMA-ES (cmaes_pagmo.cpp), LM polish                  */

/* CMA-ES batch: the generation's points scored by all threads, each into its own slot */
static int batch_eval(void *ud, int n, int dim, const double *x, double *f) {
  run_state *rs = ud;
  if (n > rs->cap) {
    double *gu = realloc(rs->gu, sizeof(double) * (size_t)n * dim);
    if (gu) rs->gu = gu;
    double *gf = realloc(rs->gf, sizeof(double) * (size_t)n);
    if (gf) rs->gf = gf;
    int *gfail = realloc(rs->gfail, sizeof(int) * (size_t)n);
    if (gfail) rs->gfail = gfail;
    if (!gu || !gf || !gfail) {
      rs->worker_status = dyn_error_set(&rs->worker_err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
      return 1;
    }
    rs->cap = n;
  }
  memcpy(rs->gu, x, sizeof(double) * (size_t)n * dim);
  for (int k = 0; k < n; k++) rs->gf[k] = HUGE_VAL;
  dyn_error err;
  if (run_phase(rs, 1, n, rs->nthread, rs->t_start, &err) != DYN_OK) {
    rs->worker_status = err.code;
    rs->worker_err = err;
    return 1;
  }
  for (int k = 0; k < n; k++) {
    f[k] = rs->gf[k];
    if (rs->handover > 0 && f[k] < rs->handover) rs->handed_over = 1;
  }
  if (rs->deadline > 0 && dyn_now_s() >= rs->deadline) rs->timed_out = 1;
  return rs->stop || rs->worker_status != DYN_OK || rs->timed_out || rs->handed_over;
}

/* progress during a polish: the evaluations and RMS so far, reported at most every
   progress_interval_s (from this thread, the one that called dyn_optimizer_run) */
typedef struct lm_tick_ctx {
  run_state *rs;
  long evals0;
  double last;
  int full;          /* 1 when the polish fits the whole span (its RMS is a "best so far") */
} lm_tick_ctx;

static int lm_tick(void *ud, long evals, double sumsq, int nres) {
  lm_tick_ctx *c = ud;
  run_state *rs = c->rs;
  double rms = nres > 0 ? sqrt(sumsq / nres) : HUGE_VAL;
  pthread_mutex_lock(&rs->mu);
  rs->evals = c->evals0 + evals;
  if (c->full && rms < rs->best_f) {
    rs->best_f = rms;
    rs->best_rms = rms;
  }
  pthread_mutex_unlock(&rs->mu);
  double now = dyn_now_s(), iv = rs->d->progress_interval_s > 0 ? rs->d->progress_interval_s : 0.25;
  if (now - c->last >= iv) {
    c->last = now;
    if (report(rs, rs->t_start) != 0) rs->stop = 1;
  }
  return rs->stop;
}

/* one LM polish from u over the first nrow target rows (updated when it improves; *f its
   objective over those rows at the polish tolerance), stopping early once the RMS over them is
   at most stop_rms_deg (0 = to convergence) */
static dyn_status polish_rows(dyn_optimizer *o, const dyn_optimize_def *d, run_state *rs,
                              int nrow, double stop_rms_deg, double *u, double *f, long budget,
                              long *used, dyn_optimize_result *out, dyn_error *err) {
  *f = HUGE_VAL;
  if (rs->stop || rs->timed_out || budget <= rs->nx + 3 || d->weight_vel != 0 || d->effort != 0) {
    return DYN_OK;
  }
  long le = 0, lf = 0;
  rs->phase = 2;
  if (report(rs, rs->t_start) != 0) rs->stop = 1;
  pthread_mutex_lock(&rs->mu);
  lm_tick_ctx tc = {rs, rs->evals, dyn_now_s(), nrow >= o->nrow};
  pthread_mutex_unlock(&rs->mu);
  dyn_status st = dyn_opt_lm(o, nrow, u, f, budget, stop_rms_deg, rs->nthread, rs->deadline,
                             lm_tick, &tc, &le, &lf, err);
  *used += le;
  out->local_evaluations += le;
  out->failures += lf;
  if (rs->deadline > 0 && dyn_now_s() >= rs->deadline) rs->timed_out = 1;
  pthread_mutex_lock(&rs->mu);
  rs->evals = tc.evals0 + le;
  if (tc.full && *f < rs->best_f) rs->best_f = *f;
  pthread_mutex_unlock(&rs->mu);
  return st;
}

static dyn_status polish(dyn_optimizer *o, const dyn_optimize_def *d, run_state *rs, double *u,
                         double *f, long budget, long *used, dyn_optimize_result *out,
                         dyn_error *err) {
  return polish_rows(o, d, rs, o->nrow, 0, u, f, budget, used, out, err);
}

/* Horizon continuation: LM on the rows up to k/nstage of the span for k = 1 .. nstage (each
 * early stage at most stage_cap evaluations, the last one the rest of budget), each
 * stage from the last one's point, the early stages stopped once their RMS is below done_deg.
 * Why: an error in an early pulse grows through the rest of the motion, so over the whole span
 * the late rows dominate the residuals and a Gauss-Newton step from a fair guess can trade the
 * early pulses for the late ones, into another basin (issue 11's first kick: the guess is within
 * 0.03 of the truth in every number, the polish over the whole span ends at 2.09 deg, the
 * two-stage one at 0.0002 deg). Fitting the early motion first pins the early pulses. The
 * stages' evaluations are shorter simulations (they stop at the horizon). *f: the objective of
 * the final, whole-span stage. */
static dyn_status polish_staged(dyn_optimizer *o, const dyn_optimize_def *d, run_state *rs,
                                int nstage, long stage_cap, double *u, double *f, long budget,
                                long *used, dyn_optimize_result *out, dyn_error *err) {
  *f = HUGE_VAL;
  const long used0 = *used;
  for (int k = 1; k <= nstage; k++) {
    const int last = k == nstage;
    int nrow = last ? o->nrow : (int)((long)o->nrow * k / nstage);
    /* an early stage gets up to one polish's share (it usually stops sooner, at done_deg);
       the last one what is left */
    long left = budget - (*used - used0), share = last || stage_cap > left ? left : stage_cap;
    if (nrow < 2) continue;
    dyn_status st = polish_rows(o, d, rs, nrow, last ? 0 : d->done_deg, u, f, share, used, out,
                                err);
    if (st) return st;
    if (!last) *f = HUGE_VAL; /* not comparable with a whole-span objective */
  }
  return DYN_OK;
}

/* run_cmaes with its four (nx) work vectors */
static dyn_status run_cmaes_in(dyn_optimizer *o, const dyn_optimize_def *d, run_state *rs,
                               dyn_optimize_result *out, double *u0, double *ubest, double *ucand,
                               double *x0, dyn_error *err) {
  const int nx = rs->nx;
  dyn_status st = DYN_OK;
  rs->nrow_h = o->nrow;
  rs->nstage = 0; /* no horizon stages: stage counts the CMA-ES runs (dynsim_optimize.h) */
  rs->stage = 0;
  /* 1. the first guess: static optimization (no simulation), else the muscle file's pulses */
  memcpy(x0, o->x0, sizeof(double) * (size_t)nx);
  if (d->use_static) {
    dyn_optimize_static so;
    if ((st = dyn_optimizer_static(o, &so, err)) != DYN_OK) return st;
    memcpy(x0, so.x, sizeof(double) * (size_t)nx);
    memcpy(out->static_x, so.x, sizeof(double) * (size_t)nx);
    out->has_static = 1;
    out->static_max_residual_Nm = so.max_residual_Nm;
    out->static_nfeasible = so.nfeasible;
    out->static_nframe = so.nframe;
    dyn_optimize_static_free(&so);
  }
  dyn_opt_x_to_u(o, x0, u0);
  dyn_optimize_eval ev;
  dyn_opt_u_to_x(o, u0, x0);
  if ((st = dyn_optimizer_evaluate(o, x0, nx, 0, &ev, NULL, 0, err)) != DYN_OK) return st;
  out->static_eval = ev;
  out->cmaes_best = ev;
  long used = 1;
  out->global_evaluations = 1;
  out->failures += ev.failed;
  double fbest = ev.objective, fcma = HUGE_VAL, fp;
  memcpy(ubest, u0, sizeof(double) * (size_t)nx);
  pthread_mutex_lock(&rs->mu);
  rs->evals = 1;
  rs->best_f = ev.objective;
  rs->best_rms = ev.rms_deg;
  pthread_mutex_unlock(&rs->mu);
  const long lm_cap = d->polish_evals > 0 ? d->polish_evals : 30L * (nx + 2);

  /* 2. LM polish of the guess itself: enough when the guess lies in the right basin */
  memcpy(ucand, u0, sizeof(double) * (size_t)nx);
  long cap = lm_cap < d->max_evals - used ? lm_cap : d->max_evals - used;
  if ((st = polish(o, d, rs, ucand, &fp, cap, &used, out, err)) != DYN_OK) return st;
  if (fp < fbest) {
    fbest = fp;
    memcpy(ubest, ucand, sizeof(double) * (size_t)nx);
  }
  /* 2b. not there yet: horizon continuation from the guess (polish_staged), first in two
     stages, then in three. The whole-span polish and the two schedules end in different basins
     from one guess: on held-out kicks (random_kicks.h, seed 11) that the whole-span polish
     missed, two stages found kicks 5, 20, 27, 30 and three stages kicks 5, 20, 21, 23, 27;
     each costs about as much as one whole-span polish, a CMA-ES run ten times that. */
  const long cont_budget = d->max_evals / 2; /* both schedules together: CMA-ES keeps half */
  long cont_used = 0;
  for (int ns = 2; ns <= 3 && fbest > d->done_deg && !rs->stop && !rs->timed_out; ns++) {
    memcpy(ucand, u0, sizeof(double) * (size_t)nx);
    long left = cont_budget - cont_used, used0 = used;
    cap = ns * lm_cap < left ? ns * lm_cap : left;
    if ((st = polish_staged(o, d, rs, ns, lm_cap, ucand, &fp, cap, &used, out, err)) != DYN_OK) {
      return st;
    }
    cont_used += used - used0;
    if (fp < fbest) {
      fbest = fp;
      memcpy(ubest, ucand, sizeof(double) * (size_t)nx);
    }
  }

  /* 3. until done_deg is reached or the budget is spent: IPOP-CMA-ES (Auger & Hansen 2005)
     runs from the guess (not from the polished point: tried, it kept the searches in the
     polish's local minimum, kick 1 of the held-out set went from 0.0003 to 0.38 deg), each
     with twice the population and a wider initial step than the last; each run hands over to an LM polish once its best is below handover_deg (or when it
     converges or its share of the budget is spent) */
  const int lambda0 = 4 + (int)floor(3.0 * log((double)nx)); /* Hansen's default */
  for (int r = 0; fbest > d->done_deg && !rs->stop && !rs->timed_out; r++) {
    long left = d->max_evals - used - 2;
    dyn_opt_cmaes_def cd;
    cd.dim = nx;
    cd.lambda = lambda0 << (r < 5 ? r : 5);
    if (cd.lambda < 5) cd.lambda = 5;
    cd.sigma0 = fmin(0.5, d->sigma0 * (1.0 + 0.5 * r));
    cd.ftol = 1e-4; /* deg: a generation spread below this = converged */
    cd.xtol = 1e-5; /* of the unit cube: 10 us of a 1 s span */
    cd.seed = (unsigned)(d->seed * 1000003UL + (unsigned long)r);
    cd.max_evals = left - (left > 2 * lm_cap ? lm_cap : left / 3);
    if (cd.max_evals < 2 * cd.lambda) break;
    long ev_r = 0;
    double fr;
    pthread_mutex_lock(&rs->mu);
    rs->phase = 1;
    rs->stage = r + 1;
    pthread_mutex_unlock(&rs->mu);
    rs->handover = d->handover_deg;
    rs->handed_over = 0;
    int rc = dyn_opt_cmaes_run(&cd, u0, out->static_eval.objective, batch_eval, rs, ucand, &fr,
                               &ev_r);
    rs->handover = 0;
    used += ev_r;
    out->global_evaluations += ev_r;
    out->cmaes_evaluations += ev_r;
    out->cmaes_runs++;
    if (rs->worker_status != DYN_OK) {
      if (err) *err = rs->worker_err;
      return rs->worker_status;
    }
    if (rc == -2) {
      return dyn_error_set(err, DYN_ERR_UNSUPPORTED, NULL, 0,
                           "CMA-ES needs the pagmo module, which could not be loaded: %s",
                           dyn_opt_cmaes_load_error());
    }
    if (rc < 0) return dyn_error_set(err, DYN_ERR_INTERNAL, NULL, 0, "pagmo CMA-ES failed");
    if (fr < fcma) {
      fcma = fr;
      dyn_opt_u_to_x(o, ucand, x0);
      if ((st = dyn_optimizer_evaluate(o, x0, nx, 0, &out->cmaes_best, NULL, 0, err)) != DYN_OK) {
        return st;
      }
      used++;
      out->global_evaluations++;
    }
    if (fr < fbest) {
      fbest = fr;
      memcpy(ubest, ucand, sizeof(double) * (size_t)nx);
    }
    left = d->max_evals - used - 2;
    if ((st = polish(o, d, rs, ucand, &fp, lm_cap < left ? lm_cap : left, &used, out, err))) {
      return st;
    }
    if (fp < fbest) {
      fbest = fp;
      memcpy(ubest, ucand, sizeof(double) * (size_t)nx);
    }
    if (ev_r == 0) break;
  }
  pthread_mutex_lock(&rs->mu);
  out->failures += rs->failures;
  pthread_mutex_unlock(&rs->mu);
  dyn_opt_u_to_x(o, ubest, out->x);
  out->time_limited = rs->timed_out;
  return DYN_OK;
}

static dyn_status run_cmaes(dyn_optimizer *o, const dyn_optimize_def *d, run_state *rs,
                            dyn_optimize_result *out, dyn_error *err) {
  const int nx = rs->nx;
  double *work = malloc(sizeof(double) * 4 * (size_t)nx);
  if (!work) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  double *u0 = work, *ubest = u0 + nx, *ucand = ubest + nx, *x0 = ucand + nx;
  dyn_status st = run_cmaes_in(o, d, rs, out, u0, ubest, ucand, x0, err);
  free(work);
  return st;
}

dyn_status dyn_optimizer_run(dyn_optimizer *o, const dyn_optimize_def *def,
                             dyn_optimize_result *out, dyn_error *err) {
  dyn_error_clear(err);
  if (!o || !out) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "NULL argument");
  memset(out, 0, sizeof *out);
  const dyn_optimize_def *d = def ? def : &o->def;
  dyn_status st = dyn_opt_check_def(d, err);
  if (st) return st;
  /* the result's arrays, sized by the request (dyn_optimize_result_free) */
  out->nx = dyn_opt_nx(o);
  out->ncoord = o->ncoord;
  out->x = calloc((size_t)out->nx, sizeof(double));
  out->static_x = calloc((size_t)out->nx, sizeof(double));
  out->rms_coord_deg = calloc((size_t)out->ncoord, sizeof(double));
  if (!out->x || !out->static_x || !out->rms_coord_deg) {
    dyn_optimize_result_free(out);
    return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  }
  const double t_start = dyn_now_s();
  run_state rs;
  memset(&rs, 0, sizeof rs);
  rs.o = o;
  rs.d = d;
  rs.nx = dyn_opt_nx(o);
  rs.best_f = HUGE_VAL;
  rs.best_rms = HUGE_VAL;
  pthread_mutex_init(&rs.mu, NULL);
  pthread_cond_init(&rs.cv, NULL);
  const int nx = rs.nx;
  int nthread = d->threads > 0 ? d->threads : online_cores();
  out->threads = nthread;
  out->nmuscle = o->nopt;
  out->best_start = -1;
  rs.nthread = nthread;
  rs.t_start = t_start;
  rs.deadline = d->time_limit_s > 0 ? t_start + d->time_limit_s : 0;

  /* budget: a share for the final Levenberg-Marquardt polish; of the rest, the global share
     split over the stages, the remainder over stages x starts */
  const long lm_budget = d->local == DYN_OPT_LOCAL_NONE ? 0 : lround(0.4 * (double)d->max_evals);
  const long search_evals = d->max_evals - lm_budget;
  rs.nstage = d->stages < 1 ? 1 : d->stages > 20 ? 20 : d->stages;
  long ng = lround(d->global_fraction * (double)search_evals / rs.nstage);
  rs.ng = (int)(ng < 1 ? 1 : ng > 1000000 ? 1000000 : ng);
  int kmax = d->local == DYN_OPT_LOCAL_NONE ? 0 : d->starts;
  /* local budget per start: stage s gets a share proportional to s (later horizons are the
     harder fits: more variables tested, the final stage decides the result) */
  const long local_total = search_evals - (long)rs.ng * rs.nstage;
  const long weight_sum = (long)rs.nstage * (rs.nstage + 1) / 2;
  if (kmax <= 0 || local_total / ((long)kmax * weight_sum) <= 0) kmax = 0;
  rs.gu = malloc(sizeof(double) * (size_t)rs.ng * nx);
  rs.gf = malloc(sizeof(double) * (size_t)rs.ng);
  rs.gfail = calloc((size_t)rs.ng, sizeof(int));
  int *perm = malloc(sizeof(int) * (size_t)rs.ng);
  rank *rk = malloc(sizeof(rank) * (size_t)rs.ng);
  rs.lo = calloc((size_t)kmax + 1, sizeof(local_out));
  rs.start_u = calloc((size_t)kmax + 1, sizeof *rs.start_u);
  double *lo_u = malloc(sizeof(double) * ((size_t)kmax + 1) * nx); /* the local runs' points */
  rs.carry = malloc(sizeof(double) * ((size_t)kmax + 1) * nx);
  double *bestu = malloc(sizeof(double) * 2 * (size_t)nx), *cand = bestu + nx;
  if (!rs.gu || !rs.gf || !rs.gfail || !perm || !rk || !rs.lo || !rs.start_u || !lo_u ||
      !rs.carry || !bestu) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  rs.cap = rs.ng;
  if (d->method == DYN_OPT_METHOD_CMAES) {
    st = run_cmaes(o, d, &rs, out, err);
    if (st) goto done;
    goto final;
  }
  uint64_t state = (uint64_t)d->seed;
  int ncarry = 0;
  double best_f = HUGE_VAL, t_prev = o->t0_s;
  for (int stg = 1; stg <= rs.nstage && !rs.stop; stg++) {
    rs.nrow_h = horizon_rows(o, stg, rs.nstage);
    rs.local_budget = kmax > 0 ? local_total * stg / ((long)kmax * weight_sum) : 0;
    /* "best so far" is per horizon: objectives of different horizons do not compare */
    pthread_mutex_lock(&rs.mu);
    rs.stage = stg;
    rs.best_f = HUGE_VAL;
    rs.best_rms = HUGE_VAL;
    pthread_mutex_unlock(&rs.mu);
    /* global: the stage sample, scored in parallel on this stage's horizon */
    int n = make_sample(&rs, stg, &state, rs.carry, ncarry, bestu, t_prev, perm);
    if ((st = run_phase(&rs, 1, n, nthread, t_start, err)) != DYN_OK) goto done;
    if (rs.worker_status != DYN_OK) goto worker_failed;
    int ndone = rs.stop ? rs.next_task : n; /* tasks taken = tasks done after the join */
    out->global_evaluations += ndone;
    for (int i = 0; i < ndone; i++) {
      rk[i].f = rs.gf[i];
      rk[i].i = i;
      out->failures += rs.gfail[i];
    }
    if (ndone == 0) break;
    qsort(rk, (size_t)ndone, sizeof *rk, rank_cmp);
    best_f = rk[0].f;
    memcpy(bestu, rs.gu + (size_t)rk[0].i * nx, sizeof(double) * (size_t)nx);
    out->best_start = -1;

    /* local: from the best sample points at least 0.1 apart (max-norm, unit cube) */
    int ns = 0;
    for (int r = 0; r < ndone && ns < kmax && !rs.stop; r++) {
      const double *c = rs.gu + (size_t)rk[r].i * nx;
      int near = 0;
      for (int k = 0; k < ns && !near; k++) {
        double dmax = 0;
        for (int i = 0; i < nx; i++) dmax = fmax(dmax, fabs(c[i] - rs.start_u[k][i]));
        near = dmax < 0.1;
      }
      if (!near) rs.start_u[ns++] = c;
    }
    rs.nstart = ns;
    memset(rs.lo, 0, sizeof(local_out) * ((size_t)kmax + 1));
    for (int k = 0; k <= kmax; k++) rs.lo[k].u = lo_u + (size_t)k * nx;
    if (ns > 0 && !rs.stop) {
      if ((st = run_phase(&rs, 2, ns, nthread, t_start, err)) != DYN_OK) goto done;
      if (rs.worker_status != DYN_OK) goto worker_failed;
    }
    /* combine in start order: strictly better wins, so ties keep the earlier candidate */
    ncarry = 0;
    for (int k = 0; k < ns; k++) {
      out->local_evaluations += rs.lo[k].evals;
      out->failures += rs.lo[k].failures;
      if (rs.lo[k].evals == 0) continue;
      memcpy(rs.carry + (size_t)ncarry++ * nx, rs.lo[k].u, sizeof(double) * (size_t)nx);
      if (rs.lo[k].f < best_f) {
        best_f = rs.lo[k].f;
        memcpy(bestu, rs.lo[k].u, sizeof(double) * (size_t)nx);
        out->best_start = k;
      }
    }
    out->starts = ns;
    t_prev = o->t[rs.nrow_h - 1];
  }

  /* polish: Levenberg-Marquardt on the angle residuals (optimize_lm.c), when the objective is
     the angle RMS alone (velocity and effort terms are not least-squares residuals here) */
  if (!rs.stop && lm_budget > 0 && d->weight_vel == 0 && d->effort == 0) {
    /* from the best point and from every other local result of the last stage (the fit has
       near-equivalent local minima: a level traded for a duration); best result wins, ties
       keep the earlier start, so the outcome does not depend on the thread count */
    int nlm = ncarry + 1;
    long per = lm_budget / nlm;
    for (int k = 0; k < nlm; k++) {
      long le = 0, lf = 0;
      double fk = HUGE_VAL;
      memcpy(cand, k == 0 ? bestu : rs.carry + (size_t)(k - 1) * nx, sizeof(double) * nx);
      if (k > 0) {
        double dmax = 0;
        for (int i = 0; i < nx; i++) dmax = fmax(dmax, fabs(cand[i] - bestu[i]));
        if (dmax < 1e-9) continue; /* the best point itself */
      }
      st = dyn_opt_lm(o, o->nrow, cand, &fk, per, 0, nthread, rs.deadline, NULL, NULL, &le, &lf,
                      err);
      out->local_evaluations += le;
      out->failures += lf;
      if (st) goto done;
      if (fk < best_f) {
        best_f = fk;
        memcpy(bestu, cand, sizeof(double) * nx);
      }
    }
  }

  /* final: the best point of the last stage at the search and at the params' tolerance */
  dyn_opt_u_to_x(o, bestu, out->x);
final:
  st = dyn_optimizer_evaluate(o, out->x, nx, 0, &out->best_search, NULL, 0, err);
  if (st == DYN_OK) {
    st = dyn_optimizer_evaluate(o, out->x, nx, 1, &out->best, out->rms_coord_deg, out->ncoord, err);
  }
  if (st) goto done;
  out->evaluations = out->global_evaluations + out->local_evaluations + 2;
  out->failures += out->best_search.failed + out->best.failed;
  rs.phase = 3;
  pthread_mutex_lock(&rs.mu);
  rs.nrow_h = o->nrow;
  rs.evals += 2;
  rs.best_f = out->best.objective;
  rs.best_rms = out->best.rms_deg;
  pthread_mutex_unlock(&rs.mu);
  if (report(&rs, t_start) != 0) rs.stop = 1;
  st = rs.stop ? dyn_error_set(err, DYN_ERR_CALLBACK, NULL, 0,
                               "the progress callback stopped the optimization")
               : DYN_OK;
  goto done;
worker_failed:
  st = rs.worker_status;
  dyn_error_copy(err, &rs.worker_err);
done:
  out->wall_s = dyn_now_s() - t_start;
  free(rs.gu);
  free(rs.gf);
  free(rs.gfail);
  free(perm);
  free(rk);
  free(rs.lo);
  free(rs.start_u);
  free(lo_u);
  free(rs.carry);
  free(bestu);
  pthread_mutex_destroy(&rs.mu);
  pthread_cond_destroy(&rs.cv);
  return st;
}

void dyn_optimize_result_free(dyn_optimize_result *r) {
  if (!r) return;
  free(r->x);
  free(r->static_x);
  free(r->rms_coord_deg);
  memset(r, 0, sizeof *r);
}
