/* optimize_lm.c -- Levenberg-Marquardt polish of the excitation search.
 *
 * Why: the objective is the RMS of the angle errors r_k(u) (deg) over all target rows; near a
 * solution it is a cone |r| (hard for derivative-free quadratic-model or simplex methods, whose
 * progress stalls around a degree here), while r itself is smooth in the pulse parameters. So
 * the last phase treats the fit as the least-squares problem it is: minimize |r(u)|^2 over the
 * unit cube with Levenberg-Marquardt (Levenberg 1944, Marquardt 1963; Marquardt's diagonal
 * scaling), steps (J'J + lambda diag(J'J)) du = -J'r, J by forward differences of the
 * simulated trajectory. Parallel and deterministic: the nx + 1 simulations of a Jacobian, and the
 * two trial steps (lambda and 10 lambda) of an iteration, are independent evaluations written to
 * fixed slots, whatever the thread count. Bounds: trial points are clipped to the cube.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "tools/optimize_internal.h"
#include "tools/tools_internal.h"

typedef struct lm_task {
  const dyn_optimizer *o;
  int nrow;
  double *u;         /* (nx) */
  double *x;         /* (nx) scratch: u mapped to pulses */
  double *r;         /* (nres) */
  dyn_optimize_eval ev;
  dyn_status st;
  dyn_error err;
} lm_task;

typedef struct lm_pool {
  lm_task *t;
  int n, next;
  pthread_mutex_t mu;
} lm_pool;

static void run_task(lm_task *t) {
  dyn_opt_u_to_x(t->o, t->u, t->x);
  t->st = dyn_opt_evaluate_resid(t->o, t->x, dyn_opt_nx(t->o), 2, t->nrow, t->r, NULL, &t->ev,
                                 &t->err);
}

static void *worker(void *arg) {
  lm_pool *p = arg;
  for (;;) {
    pthread_mutex_lock(&p->mu);
    int i = p->next < p->n ? p->next++ : -1;
    pthread_mutex_unlock(&p->mu);
    if (i < 0) return NULL;
    run_task(&p->t[i]);
  }
}

/* evaluate n tasks on nthread threads (results in their own slots) */
static void run_all(lm_task *t, int n, int nthread) {
  lm_pool p = {t, n, 0, PTHREAD_MUTEX_INITIALIZER};
  int nt = nthread < n ? nthread : n; /* one thread per task at most, the caller is one */
  pthread_t *th = nt > 1 ? malloc(sizeof *th * (size_t)nt) : NULL;
  if (!th) nt = 1; /* no memory for thread ids: the caller does every task itself */
  int started = 0;
  for (int i = 1; i < nt; i++) {
    if (pthread_create(&th[started], NULL, worker, &p) == 0) started++;
  }
  worker(&p);
  for (int i = 0; i < started; i++) pthread_join(th[i], NULL);
  free(th);
}

static double sumsq(const double *r, int n) {
  double s = 0;
  for (int i = 0; i < n; i++) s += r[i] * r[i];
  return s;
}

/* solve A x = b (n x n symmetric positive definite) by Cholesky; 0 on success */
static int cholesky_solve(double *A, double *b, int n) {
  for (int j = 0; j < n; j++) {
    double d = A[j * n + j];
    for (int k = 0; k < j; k++) d -= A[j * n + k] * A[j * n + k];
    if (!(d > 0)) return -1;
    d = sqrt(d);
    A[j * n + j] = d;
    for (int i = j + 1; i < n; i++) {
      double s = A[i * n + j];
      for (int k = 0; k < j; k++) s -= A[i * n + k] * A[j * n + k];
      A[i * n + j] = s / d;
    }
  }
  for (int i = 0; i < n; i++) {
    double s = b[i];
    for (int k = 0; k < i; k++) s -= A[i * n + k] * b[k];
    b[i] = s / A[i * n + i];
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = b[i];
    for (int k = i + 1; k < n; k++) s -= A[k * n + i] * b[k];
    b[i] = s / A[i * n + i];
  }
  return 0;
}

/* the LM system on the free variables only: M = A_ff + lam (diag A_ff + floor), rhs -g_f;
   dx (nx) gets the step, 0 on the fixed variables; 0 on success */
static int lm_step(const double *A, const double *g, const int *fr, int nf, int nx, double lam,
                   double floor, double *M, double *b, double *dx) {
  for (int a = 0; a < nf; a++) {
    for (int c = 0; c < nf; c++) M[a * nf + c] = A[fr[a] * nx + fr[c]];
    M[a * nf + a] += lam * (A[fr[a] * nx + fr[a]] + floor);
    b[a] = -g[fr[a]];
  }
  for (int a = 0; a < nx; a++) dx[a] = 0;
  if (cholesky_solve(M, b, nf) != 0) return -1;
  for (int a = 0; a < nf; a++) dx[fr[a]] = b[a];
  return 0;
}

dyn_status dyn_opt_lm(const dyn_optimizer *o, int nrow, double *u, double *f, long budget,
                      double stop_rms_deg, int nthread, double deadline, dyn_opt_lm_tick tick,
                      void *tick_ud, long *evals, long *failures, dyn_error *err) {
  if (nrow > o->nrow || nrow < 1) nrow = o->nrow;
  const int nx = dyn_opt_nx(o), nres = nrow * o->ncoord;
  if (nx < 1 || budget < nx + 3 || nres < 1) return DYN_OK;
  const int ntask = nx + 2;
  const size_t nx2 = (size_t)nx * nx;
  lm_task *t = calloc((size_t)ntask, sizeof *t);
  double *rbuf = calloc((size_t)ntask * nres, sizeof(double));
  double *ubuf = calloc((size_t)ntask * 2 * nx, sizeof(double));
  double *r0 = malloc(sizeof(double) * (size_t)nres);
  double *J = malloc(sizeof(double) * (size_t)nres * nx);
  /* A, M, then g, b, dx (nx each), the free list */
  double *work = malloc(sizeof(double) * (2 * nx2 + 3 * (size_t)nx));
  int *fr = malloc(sizeof(int) * (size_t)nx);
  dyn_status st = DYN_OK;
  if (!t || !rbuf || !ubuf || !r0 || !J || !work || !fr) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  double *A = work, *M = A + nx2, *g = M + nx2, *b = g + nx, *dx = b + nx;
  for (int i = 0; i < ntask; i++) {
    t[i].o = o;
    t[i].nrow = nrow;
    t[i].r = rbuf + (size_t)i * nres;
    t[i].u = ubuf + (size_t)i * 2 * nx;
    t[i].x = t[i].u + nx;
  }
  /* the start point's residuals */
  memcpy(t[0].u, u, sizeof(double) * nx);
  run_all(t, 1, 1);
  (*evals)++;
  if (t[0].st != DYN_OK) {
    st = t[0].st;
    dyn_error_copy(err, &t[0].err);
    goto done;
  }
  if (t[0].ev.failed) {
    (*failures)++;
    goto done;
  }
  memcpy(r0, t[0].r, sizeof(double) * nres);
  double F = sumsq(r0, nres), lambda = 1e-2;
  const double h = 1e-3; /* of each variable's range: 1 ms of a 1 s span, 0.001 of a level */
  for (int iter = 0; iter < 100 && *evals + nx + 2 <= budget; iter++) {
    if (stop_rms_deg > 0 && F <= stop_rms_deg * stop_rms_deg * nres) break; /* close enough */
    if (deadline > 0 && dyn_now_s() >= deadline) break; /* time_limit_s */
    if (tick && tick(tick_ud, *evals, F, nres) != 0) break; /* progress; nonzero = stop */
    /* Jacobian: forward differences, stepping inward at the upper bound */
    for (int j = 0; j < nx; j++) {
      memcpy(t[j].u, u, sizeof(double) * nx);
      t[j].u[j] += u[j] + h <= 1.0 ? h : -h;
    }
    run_all(t, nx, nthread);
    *evals += nx;
    int bad = 0;
    for (int j = 0; j < nx; j++) {
      if (t[j].st != DYN_OK) {
        st = t[j].st;
        dyn_error_copy(err, &t[j].err);
        goto done;
      }
      if (t[j].ev.failed) {
        (*failures)++;
        bad = 1;
      }
      const double hj = t[j].u[j] - u[j];
      for (int k = 0; k < nres; k++) J[(size_t)k * nx + j] = (t[j].r[k] - r0[k]) / hj;
    }
    if (bad) break;
    double dmax = 0;
    for (int a = 0; a < nx; a++) {
      g[a] = 0;
      for (int k = 0; k < nres; k++) g[a] += J[(size_t)k * nx + a] * r0[k];
      for (int c = 0; c < nx; c++) {
        double s = 0;
        for (int k = 0; k < nres; k++) s += J[(size_t)k * nx + a] * J[(size_t)k * nx + c];
        A[a * nx + c] = s;
      }
      dmax = fmax(dmax, A[a * nx + a]);
    }
    /* bounds by an active set: a variable on its bound whose descent direction points out of
       the cube is held there, and the step solves the system of the others (clipping the full
       step instead let a variable pinned at a bound bend every step: on issue 11's first kick
       the polish crawled along rect_fem's level = 1 at ~1e-4 deg per iteration, 2.09 deg after
       400 simulations) */
    int nf = 0;
    for (int a = 0; a < nx; a++) {
      if ((u[a] <= 0 && g[a] > 0) || (u[a] >= 1 && g[a] < 0)) continue;
      fr[nf++] = a;
    }
    if (nf == 0) break; /* a vertex of the cube with every descent direction outward */
    /* two trial steps, lambda and 10 lambda, evaluated together */
    int accepted = 0;
    for (int tries = 0; tries < 6 && !accepted && *evals + 2 <= budget; tries++) {
      for (int c = 0; c < 2; c++) {
        double lam = lambda * (c ? 10.0 : 1.0);
        lm_task *tc = &t[nx + c];
        memcpy(tc->u, u, sizeof(double) * nx);
        if (lm_step(A, g, fr, nf, nx, lam, 1e-9 * dmax + 1e-12, M, b, dx) == 0) {
          for (int a = 0; a < nx; a++) tc->u[a] = fmin(1.0, fmax(0.0, u[a] + dx[a]));
        }
      }
      run_all(t + nx, 2, nthread);
      *evals += 2;
      int best = -1;
      double Fb = F;
      for (int c = 0; c < 2; c++) {
        lm_task *tc = &t[nx + c];
        if (tc->st != DYN_OK) {
          st = tc->st;
          dyn_error_copy(err, &tc->err);
          goto done;
        }
        if (tc->ev.failed) {
          (*failures)++;
          continue;
        }
        double Fc = sumsq(tc->r, nres);
        if (Fc < Fb) { /* strictly better; the smaller lambda wins ties */
          Fb = Fc;
          best = c;
        }
      }
      if (best >= 0) {
        double rel = (F - Fb) / F;
        memcpy(u, t[nx + best].u, sizeof(double) * nx);
        memcpy(r0, t[nx + best].r, sizeof(double) * nres);
        F = Fb;
        *f = t[nx + best].ev.objective;
        lambda = fmax(1e-7, (best ? 10.0 * lambda : lambda) / 3.0);
        accepted = 1;
        if (rel < 1e-7) iter = 1000; /* converged */
      } else {
        lambda *= 100.0;
        if (lambda > 1e8) break;
      }
    }
    if (!accepted) break;
  }
done:
  free(t);
  free(rbuf);
  free(ubuf);
  free(r0);
  free(J);
  free(work);
  free(fr);
  return st;
}
