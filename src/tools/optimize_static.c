/* optimize_static.c -- the first guess of the excitation search: static optimization along the
 * target motion, then activation dynamics inverted, then one pulse per muscle fitted
 * (dynsim_optimize.h, dyn_optimizer_static).
 *
 * Method (OpenSim's Static Optimization followed by the excitation step of Computed Muscle
 * Control, in our own implementation):
 *  1. Target kinematics q, u, udot at each target row from natural cubic splines through the
 *     target angles; the inverse-dynamics torques tau of the model (gravity, restraints,
 *     muscles off) along them.
 *  2. Per row, the tendon force of each muscle as a function of its activation along the
 *     target kinematics, from the muscle's own law and parameters exactly as the simulation
 *     resolves them from the model (dyn_sim_muscle_params_internal: model 4 with the file's
 *     curves, docs/model.md#muscle-model-4, or Thelen 2003 with its per-muscle constants): the
 *     tendon in static equilibrium with the fibre (tendon_force below), the fibre speed taken as
 *     the RIGID-tendon one, vmt cos(alpha). (A fully rigid tendon,
 *     tendon length = slack length, put the fibres of the long-tendon muscles up to 0.14 L0 too
 *     long at the kick's wind-up and their exponential passive forces several times too large.)
 *  3. Per row: minimize sum a_i^2 subject to sum_i r_ci(q) F_i(a_i) = tau_c - (torque of the
 *     muscles not chosen, at their muscle-file excitation taken as activation) for every
 *     compared coordinate c, 0 <= a <= 1, with NLopt SLSQP (Kraft 1988). A first SLSQP solve
 *     minimizes the squared torque mismatch over the box; when it cannot reach zero the row is
 *     infeasible, its least-squares activations are kept and the residual is reported.
 *  4. Excitations by inverting the activation dynamics (Thelen 2003: invert_thelen_activation;
 *     model 4, docs/model.md#muscle-model-4 item 1)
 *     with central differences of a in time: for da/dt >= 0 the root e >= a of
 *     c1 e^2 + (c2 - c1 a) e - c2 a - tau da/dt = 0, else e = a + tau da/dt / c2; clipped to
 *     [0, 1].
 *  5. One pulse per muscle fitted by least squares to the ACTIVATIONS (Thelen muscles: to the
 *     excitations; nodes: the least-squares piecewise-linear curve through the excitations,
 *     dyn_opt_fit_nodes): the pulse's activation
 *     is model 4's activation dynamics integrated exactly between rows; onset and offset range
 *     over the target rows, the level over a grid of 0.02. (Fitting the excitations instead,
 *     dyn_opt_fit_pulse, follows the frame-to-frame noise that differentiation amplifies.)
 */
#include <math.h>
#include <nlopt.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "muscle/muscle.h"
#include "tools/optimize_internal.h"

/* the parameters the simulation gives model muscle im (its law, constants and curves, as the
   sim resolves them from the model; curves borrowed from the model) */
static dyn_status muscle_params(const dyn_optimizer *o, int im, dyn_muscle_params *p,
                                dyn_error *err) {
  dyn_status st = dyn_sim_muscle_params_internal(o->m, im, p);
  if (st) return dyn_error_set(err, st, NULL, 0, "no muscle %d in the model", im);
  return dyn_muscle_params_check(p, dyn_model_muscle_name(o->m, im), err);
}

/* Tendon force (N) of a muscle at activation a, musculotendon length lmt (m) and lengthening
 * speed vmt (m/s), with the muscle's own law (dyn_muscle_derivs: model 4, docs/model.md#muscle-
 * model-4 items 2-4, or Thelen 2003): the fibre length at which the law's fibre velocity equals
 * the rigid-tendon one, d(lm)/dt = vmt cos(alpha) (the tendon's own stretch rate is neglected),
 * by bisection on lm between the fibre's width and the length at which the tendon is just
 * slack. The law's fibre velocity falls as lm grows (the tendon shortens, its force drops, the
 * passive force rises), so the root is bracketed when one exists. 0 when the tendon is slack. */
static double tendon_force(const dyn_muscle_params *p, double lmt, double vmt, double a) {
  const double L0 = p->L0_m, Ls = p->Ls_m, w = L0 * sin(p->alpha0_rad);
  const double xmax = lmt - Ls;
  if (!(xmax > 0)) return 0;
  double lo = fmax(w * (1 + 1e-9), p->lm_min_norm * L0), hi = sqrt(xmax * xmax + w * w);
  if (!(hi > lo)) return 0;
  double F = 0;
  for (int it = 0; it < 60; it++) {
    double lm = 0.5 * (lo + hi), lmdot = 0;
    dyn_muscle_out mo;
    dyn_muscle_derivs(p, a, a, lm, lmt, vmt, NULL, &lmdot, &mo);
    if (lmdot - vmt * mo.cos_alpha > 0) {
      lo = lm;
    } else {
      hi = lm;
    }
  }
  dyn_muscle_out mo;
  double lmdot;
  F = dyn_muscle_derivs(p, a, a, 0.5 * (lo + hi), lmt, vmt, NULL, &lmdot, &mo);
  return F > 0 ? F : 0;
}

/* one row's problem: h_c(a) = sum_i R[c n + i] F_i(a_i) - tau_c; arrays sized by the request
   (so_row_alloc), reused from row to row */
typedef struct so_row {
  int n, nc;
  double *R;                     /* (nc x n) moment arms, m */
  double *tau, *scale;           /* (nc) N m */
  const dyn_muscle_params **p;   /* (n) */
  double *lmt, *vmt;             /* (n) m, m/s */
  double *g, *lb, *ub, *a1;      /* (n) scratch of the solves */
  double *tol, *h;               /* (nc) scratch */
  void *block;                   /* the one allocation behind the arrays */
} so_row;

static int so_row_alloc(so_row *r, int n, int nc) {
  memset(r, 0, sizeof *r);
  r->n = n;
  r->nc = nc;
  const size_t nd = (size_t)nc * n + 4 * (size_t)nc + 7 * (size_t)n;
  char *b = malloc(sizeof(double) * nd + sizeof(*r->p) * (size_t)n);
  if (!b) return -1;
  r->block = b;
  double *d = (double *)b;
  r->R = d;
  d += (size_t)nc * n;
  r->tau = d;
  r->scale = d + nc;
  r->tol = d + 2 * nc;
  r->h = d + 3 * nc;
  d += 4 * (size_t)nc;
  r->lmt = d;
  r->vmt = d + n;
  r->g = d + 2 * n;
  r->lb = d + 3 * n;
  r->ub = d + 4 * n;
  r->a1 = d + 5 * n;
  /* d + 6 n: spare (keeps the pointer block aligned after an odd count) */
  r->p = (const dyn_muscle_params **)(b + sizeof(double) * nd);
  return 0;
}

static double row_h(const so_row *r, int c, const double *a, double *grad) {
  double h = -r->tau[c];
  for (int i = 0; i < r->n; i++) {
    double ai = a[i] < 0 ? 0 : a[i] > 1 ? 1 : a[i];
    h += r->R[(size_t)c * r->n + i] * tendon_force(r->p[i], r->lmt[i], r->vmt[i], ai);
    if (grad) {
      /* central difference in a (inward at the bounds) */
      double h1 = 1e-6, lo = ai - h1 < 0 ? 0 : ai - h1, hi = ai + h1 > 1 ? 1 : ai + h1;
      double dF = tendon_force(r->p[i], r->lmt[i], r->vmt[i], hi) -
                  tendon_force(r->p[i], r->lmt[i], r->vmt[i], lo);
      grad[i] = r->R[(size_t)c * r->n + i] * dF / (hi - lo);
    }
  }
  return h;
}

/* phase 1: sum_c (h_c / scale_c)^2 + 1e-6 sum a^2 (the small effort term picks one point of a
   flat valley, so the phase-2 start is well defined) */
static double lsq_obj(unsigned n, const double *a, double *grad, void *ud) {
  const so_row *r = ud;
  double f = 0, *g = r->g;
  if (grad) memset(grad, 0, sizeof(double) * n);
  for (int c = 0; c < r->nc; c++) {
    double h = row_h(r, c, a, grad ? g : NULL) / r->scale[c];
    f += h * h;
    if (grad) {
      for (unsigned i = 0; i < n; i++) grad[i] += 2 * h * g[i] / r->scale[c];
    }
  }
  for (unsigned i = 0; i < n; i++) {
    f += 1e-6 * a[i] * a[i];
    if (grad) grad[i] += 2e-6 * a[i];
  }
  return f;
}

static double effort_obj(unsigned n, const double *a, double *grad, void *ud) {
  (void)ud;
  double f = 0;
  for (unsigned i = 0; i < n; i++) {
    f += a[i] * a[i];
    if (grad) grad[i] = 2 * a[i];
  }
  return f;
}

static void eq_constraints(unsigned m, double *res, unsigned n, const double *a, double *grad,
                           void *ud) {
  const so_row *r = ud;
  for (unsigned c = 0; c < m; c++) {
    res[c] = row_h(r, (int)c, a, grad ? grad + (size_t)c * n : NULL) / r->scale[c];
    if (grad) {
      for (unsigned i = 0; i < n; i++) grad[(size_t)c * n + i] /= r->scale[c];
    }
  }
}

/* solve one row; a (n) in: start, out: solution; returns 1 if feasible */
static int solve_row(const so_row *r, double *a, double *hres) {
  const unsigned n = (unsigned)r->n;
  double *lb = r->lb, *ub = r->ub, *tol = r->tol, f;
  for (unsigned i = 0; i < n; i++) {
    lb[i] = 0;
    ub[i] = 1;
  }
  nlopt_opt p1 = nlopt_create(NLOPT_LD_SLSQP, n);
  if (!p1) return 0;
  nlopt_set_lower_bounds(p1, lb);
  nlopt_set_upper_bounds(p1, ub);
  nlopt_set_min_objective(p1, lsq_obj, (void *)r);
  nlopt_set_ftol_abs(p1, 1e-14);
  nlopt_set_xtol_abs1(p1, 1e-10);
  nlopt_set_maxeval(p1, 500);
  nlopt_optimize(p1, a, &f);
  nlopt_destroy(p1);
  /* feasible when the torque mismatch is below 1e-4 of the scale on every coordinate */
  int feasible = 1;
  for (int c = 0; c < r->nc; c++) feasible &= fabs(row_h(r, c, a, NULL)) <= 1e-4 * r->scale[c];
  if (feasible) {
    double *a1 = r->a1;
    memcpy(a1, a, sizeof(double) * n);
    nlopt_opt p2 = nlopt_create(NLOPT_LD_SLSQP, n);
    if (p2) {
      for (int c = 0; c < r->nc; c++) tol[c] = 1e-9;
      nlopt_set_lower_bounds(p2, lb);
      nlopt_set_upper_bounds(p2, ub);
      nlopt_set_min_objective(p2, effort_obj, NULL);
      nlopt_add_equality_mconstraint(p2, (unsigned)r->nc, eq_constraints, (void *)r, tol);
      nlopt_set_ftol_rel(p2, 1e-12);
      nlopt_set_xtol_abs1(p2, 1e-10);
      nlopt_set_maxeval(p2, 500);
      nlopt_result rc = nlopt_optimize(p2, a1, &f);
      nlopt_destroy(p2);
      int ok = rc > 0;
      for (int c = 0; c < r->nc && ok; c++) ok = fabs(row_h(r, c, a1, NULL)) <= 1e-6 * r->scale[c];
      for (unsigned i = 0; i < n && ok; i++) ok = a1[i] >= 0 && a1[i] <= 1;
      if (ok) memcpy(a, a1, sizeof(double) * n); /* else keep the feasible phase-1 point */
    }
  }
  for (int c = 0; c < r->nc; c++) hres[c] = -row_h(r, c, a, NULL); /* tau - sum r F */
  return feasible;
}

/* inverse of model 4's activation dynamics (docs/model.md#muscle-model-4 item 1) */
double dyn_opt_invert_activation(double a, double adot, double c1, double c2, double tau_s) {
  double e;
  if (adot >= 0) {
    /* (e - a)(c1 e + c2) = tau adot, root e >= a */
    double A = c1, B = c2 - c1 * a, C = -c2 * a - tau_s * adot;
    e = A > 0 ? (-B + sqrt(B * B - 4 * A * C)) / (2 * A) : a + tau_s * adot / c2;
  } else {
    e = a + tau_s * adot / c2;
  }
  return e < 0 ? 0 : e > 1 ? 1 : e;
}

/* inverse of Thelen 2003's activation dynamics (dyn_thelen_activation_deriv: da/dt = (e - a) /
   tau, tau = tau_act (0.5 + 1.5 a) when e > a, tau_deact / (0.5 + 1.5 a) otherwise; the sign of
   da/dt picks the branch), clipped to [0, 1] */
static double invert_thelen_activation(const dyn_thelen_params *t, double a, double adot) {
  double e = adot > 0 ? a + adot * t->tau_act_s * (0.5 + 1.5 * a)
                      : a + adot * t->tau_deact_s / (0.5 + 1.5 * a);
  return e < 0 ? 0 : e > 1 ? 1 : e;
}

/* least-squares pulse [t_i, t_j) at level L through samples e (n); x = onset, offset, level */
void dyn_opt_fit_pulse(const double *t, const double *e, int n, int stride, double t_end,
                       double *x) {
  double *S = malloc(sizeof(double) * (size_t)(n + 1));
  double total2 = 0;
  x[0] = t[0];
  x[1] = t[0];
  x[2] = 0;
  if (!S) return;
  S[0] = 0;
  for (int k = 0; k < n; k++) {
    S[k + 1] = S[k] + e[(size_t)k * stride];
    total2 += e[(size_t)k * stride] * e[(size_t)k * stride];
  }
  double best = total2; /* no pulse */
  for (int i = 0; i < n; i++) {
    for (int j = i + 1; j <= n; j++) {
      double sw = S[j] - S[i], nw = j - i, L = sw / nw;
      L = L < 0 ? 0 : L > 1 ? 1 : L;
      double err = total2 - 2 * L * sw + L * L * nw;
      if (err < best - 1e-15) {
        best = err;
        x[0] = t[i];
        x[1] = j < n ? t[j] : t_end;
        x[2] = L;
      }
    }
  }
  free(S);
}

/* least-squares pulse through ACTIVATION samples a (n, stride): the pulse's activation is
 * model 4's activation dynamics (docs/model.md#muscle-model-4 item 1) from a_start, integrated
 * exactly row to row (with e constant on a row interval, da/dt = (e - a) k with k = (c1 e + c2) /
 * tau when e >= a, c2 / tau otherwise, and a never crosses e, so a(t + h) = e + (a - e) exp(-k h));
 * onset and offset on target rows, level on a grid of 0.02 */
void dyn_opt_fit_pulse_activation(const double *t, const double *a, int n, int stride,
                                  double t_end, double a_start, double c1, double c2,
                                  double tau_s, double *x) {
  enum { NL = 50 };
  double *sim = malloc(sizeof(double) * (size_t)(n + 1));
  double *dec = malloc(sizeof(double) * (size_t)(n + 1));
  double *rise = malloc(sizeof(double) * (size_t)(n + 1));
  double *fall = malloc(sizeof(double) * (size_t)(n + 1));
  x[0] = t[0];
  x[1] = t[0];
  x[2] = 0;
  if (!sim || !dec || !rise || !fall) goto done;
  /* no pulse: free decay from a_start */
  double best = 0, ak = a_start;
  for (int k = 0; k < n; k++) {
    if (k > 0) ak *= exp(-c2 / tau_s * (t[k] - t[k - 1]));
    dec[k] = ak;
    double d = ak - a[(size_t)k * stride];
    best += d * d;
  }
  for (int il = 1; il <= NL; il++) {
    const double L = (double)il / NL;
    for (int k = 1; k < n; k++) {
      rise[k] = exp(-(c1 * L + c2) / tau_s * (t[k] - t[k - 1]));
      fall[k] = exp(-c2 / tau_s * (t[k] - t[k - 1]));
    }
    double pre = 0;
    for (int i = 0; i < n; i++) {
      /* rows 0 .. i-1 (and row i): the free decay; the pre sum only grows with i */
      if (i > 0) {
        double d = dec[i - 1] - a[(size_t)(i - 1) * stride];
        pre += d * d;
      }
      if (pre >= best) break;
      double av = dec[i], on = (av - a[(size_t)i * stride]) * (av - a[(size_t)i * stride]);
      for (int j = i + 1; j <= n; j++) {
        /* pulse [t_i, t_j): e = L on the intervals starting at rows i .. j-1 */
        if (j < n) {
          av = L + (av - L) * (av <= L ? rise[j] : fall[j]);
          double d = av - a[(size_t)j * stride];
          on += d * d;
        }
        if (pre + on >= best) break; /* on only grows with j */
        double post = 0, ap = av;
        for (int k = j + 1; k < n && pre + on + post < best; k++) {
          ap *= fall[k];
          double d = ap - a[(size_t)k * stride];
          post += d * d;
        }
        if (pre + on + post < best - 1e-15) {
          best = pre + on + post;
          x[0] = t[i];
          x[1] = j < n ? t[j] : t_end;
          x[2] = L;
        }
      }
    }
  }
done:
  free(sim);
  free(dec);
  free(rise);
  free(fall);
}

/* least-squares piecewise-linear curve through the samples (hat functions on the node times,
   normal equations, a 1e-9 ridge for node intervals without samples), clipped to [0, 1] */
void dyn_opt_fit_nodes(const dyn_optimizer *o, const double *t, const double *e, int n,
                       int stride, double *v) {
  const int N = o->nodes;
  /* the normal equations are tridiagonal (hat functions): sub, diag, super and the rhs */
  double *T = calloc(4 * (size_t)N, sizeof(double));
  if (!T) { /* no memory: the samples' mean at every node */
    double m = 0;
    for (int k = 0; k < n; k++) m += e[(size_t)k * stride];
    for (int i = 0; i < N; i++) v[i] = n ? fmin(1, fmax(0, m / n)) : 0;
    return;
  }
  double *lo = T, *di = T + N, *up = T + 2 * N, *b = T + 3 * N;
  const double h = (o->t1_s - o->t0_s) / (N - 1);
  for (int k = 0; k < n; k++) {
    double sx = (t[k] - o->t0_s) / h;
    sx = sx < 0 ? 0 : sx > N - 1 ? N - 1 : sx;
    int i = (int)sx;
    if (i > N - 2) i = N - 2;
    double w = sx - i, ek = e[(size_t)k * stride], phi[2] = {1 - w, w};
    for (int a = 0; a < 2; a++) b[i + a] += phi[a] * ek;
    di[i] += phi[0] * phi[0];
    di[i + 1] += phi[1] * phi[1];
    up[i] += phi[0] * phi[1];
    lo[i + 1] += phi[0] * phi[1];
  }
  for (int i = 0; i < N; i++) di[i] += 1e-9;
  /* Thomas algorithm (symmetric positive definite: no pivoting needed) */
  for (int i = 1; i < N; i++) {
    double f = lo[i] / di[i - 1];
    di[i] -= f * up[i - 1];
    b[i] -= f * b[i - 1];
  }
  v[N - 1] = b[N - 1] / di[N - 1];
  for (int i = N - 2; i >= 0; i--) v[i] = (b[i] - up[i] * v[i + 1]) / di[i];
  for (int i = 0; i < N; i++) v[i] = v[i] < 0 ? 0 : v[i] > 1 ? 1 : v[i];
  free(T);
}

void dyn_optimize_static_free(dyn_optimize_static *s) {
  if (!s) return;
  free(s->t_s);
  free(s->activation);
  free(s->excitation);
  free(s->tau_Nm);
  free(s->other_Nm);
  free(s->musc_Nm);
  free(s->residual_Nm);
  free(s->feasible);
  free(s->x);
  memset(s, 0, sizeof *s);
}

dyn_status dyn_optimizer_static(const dyn_optimizer *o, dyn_optimize_static *out,
                                dyn_error *err) {
  dyn_error_clear(err);
  if (!o || !out) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "NULL argument");
  memset(out, 0, sizeof *out);
  const int n = o->nrow, nq = o->nq, nm = o->nm, nc = o->ncoord, no = o->nopt;
  dyn_status st = DYN_OK;
  dyn_muscle_params *mp = calloc((size_t)nm + 1, sizeof *mp);
  double *q = malloc(sizeof(double) * (size_t)n * nq), *u = malloc(sizeof(double) * (size_t)n * nq);
  double *ud = malloc(sizeof(double) * (size_t)n * nq), *tau = malloc(sizeof(double) * (size_t)n * nq);
  double *lmt = malloc(sizeof(double) * ((size_t)nm + 1));
  double *r = malloc(sizeof(double) * ((size_t)nm * nq + 1));
  double *e_other = malloc(sizeof(double) * ((size_t)nm + 1)); /* (nm) muscle-file excitations */
  out->nframe = n;
  out->nmuscle = no;
  out->ncoord = nc;
  out->t_s = malloc(sizeof(double) * (size_t)n);
  out->activation = malloc(sizeof(double) * (size_t)n * no);
  out->excitation = malloc(sizeof(double) * (size_t)n * no);
  out->tau_Nm = malloc(sizeof(double) * (size_t)n * nc);
  out->other_Nm = malloc(sizeof(double) * (size_t)n * nc);
  out->musc_Nm = malloc(sizeof(double) * (size_t)n * nc);
  out->residual_Nm = malloc(sizeof(double) * (size_t)n * nc);
  out->feasible = malloc(sizeof(int) * (size_t)n);
  out->nx = dyn_opt_nx(o);
  out->x = calloc((size_t)out->nx, sizeof(double));
  so_row row;
  double *a = calloc((size_t)no, sizeof(double)); /* the previous row's solution, 0 at first */
  if (so_row_alloc(&row, no, nc) != 0) row.block = NULL;
  if (!out->x || !a || !row.block || !mp || !q || !u || !ud || !tau || !lmt || !r || !e_other || !out->t_s || !out->activation ||
      !out->excitation || !out->tau_Nm || !out->other_Nm || !out->musc_Nm || !out->residual_Nm ||
      !out->feasible) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  for (int im = 0; im < nm && st == DYN_OK; im++) st = muscle_params(o, im, &mp[im], err);
  if (st) goto done;
  memcpy(out->t_s, o->t, sizeof(double) * (size_t)n);
  if ((st = dyn_opt_target_kinematics(o, o->t, n, q, u, ud, err)) != DYN_OK) goto done;
  if ((st = dyn_model_calc_inverse_dynamics(o->m, NULL, n, q, u, ud, nq, tau, err)) != DYN_OK) {
    goto done;
  }
  out->nfeasible = 0;
  for (int k = 0; k < n; k++) {
    const double *qk = q + (size_t)k * nq, *uk = u + (size_t)k * nq;
    if ((st = dyn_model_calc_muscle_geometry(o->m, qk, nq, lmt, nm, r, err)) != DYN_OK) goto done;
    double *eo = e_other;
    dyn_opt_base_excitation(o, o->t[k], nm, eo);
    for (int c = 0; c < nc; c++) {
      int iq = o->iq[c];
      double other = 0;
      for (int im = 0; im < nm; im++) {
        int chosen = 0;
        for (int j = 0; j < no; j++) chosen |= o->im[j] == im;
        if (chosen) continue;
        double vmt = 0;
        for (int i = 0; i < nq; i++) vmt -= r[(size_t)im * nq + i] * uk[i];
        double ae = eo ? eo[im] : 0;
        other += r[(size_t)im * nq + iq] *
                 tendon_force(&mp[im], lmt[im], vmt, ae < 0 ? 0 : ae > 1 ? 1 : ae);
      }
      out->tau_Nm[(size_t)k * nc + c] = tau[(size_t)k * nq + iq];
      out->other_Nm[(size_t)k * nc + c] = other;
      row.tau[c] = tau[(size_t)k * nq + iq] - other;
      row.scale[c] = 1.0 + fabs(tau[(size_t)k * nq + iq]);
    }
    for (int j = 0; j < no; j++) {
      int im = o->im[j];
      double vmt = 0;
      for (int i = 0; i < nq; i++) vmt -= r[(size_t)im * nq + i] * uk[i];
      row.p[j] = &mp[im];
      row.lmt[j] = lmt[im];
      row.vmt[j] = vmt;
      for (int c = 0; c < nc; c++) row.R[(size_t)c * no + j] = r[(size_t)im * nq + o->iq[c]];
    }
    double *h = row.h;
    int feas = solve_row(&row, a, h);
    out->feasible[k] = feas;
    out->nfeasible += feas;
    for (int j = 0; j < no; j++) out->activation[(size_t)k * no + j] = a[j];
    for (int c = 0; c < nc; c++) {
      out->residual_Nm[(size_t)k * nc + c] = h[c];
      out->musc_Nm[(size_t)k * nc + c] = row.tau[c] - h[c];
      if (fabs(h[c]) > out->max_residual_Nm) out->max_residual_Nm = fabs(h[c]);
    }
  }
  /* excitations: invert the activation dynamics with central differences of a */
  for (int j = 0; j < no; j++) {
    const dyn_muscle_params *p = &mp[o->im[j]];
    for (int k = 0; k < n; k++) {
      int k0 = k > 0 ? k - 1 : k, k1 = k + 1 < n ? k + 1 : k;
      double ak = out->activation[(size_t)k * no + j];
      double adot = (out->activation[(size_t)k1 * no + j] - out->activation[(size_t)k0 * no + j]) /
                    (o->t[k1] - o->t[k0]);
      out->excitation[(size_t)k * no + j] =
          DYN_MUSCLE_IS_THELEN(p->law) ? invert_thelen_activation(&p->thelen, ak, adot)
                                       : dyn_opt_invert_activation(ak, adot, p->c1, p->c2,
                                                                   p->timescale_s);
    }
    if (o->nodes) { /* nodes: the curve through the excitations */
      dyn_opt_fit_nodes(o, o->t, out->excitation + j, n, no, out->x + o->nodes * j);
      continue;
    }
    if (DYN_MUSCLE_IS_THELEN(p->law)) { /* no closed-form activation: fit the excitations */
      dyn_opt_fit_pulse(o->t, out->excitation + j, n, no, o->t1_s, out->x + 3 * j);
      continue;
    }
    double a_start = o->a0 ? o->a0[o->im[j]] : 0;
    dyn_opt_fit_pulse_activation(o->t, out->activation + j, n, no, o->t1_s, a_start, p->c1,
                                 p->c2, p->timescale_s, out->x + 3 * j);
  }
done:
  free(row.block);
  free(a);
  free(mp);
  free(q);
  free(u);
  free(ud);
  free(tau);
  free(lmt);
  free(r);
  free(e_other);
  if (st) dyn_optimize_static_free(out);
  return st;
}
