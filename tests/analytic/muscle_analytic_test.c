/* muscle_analytic_test.c -- hand-derived cases for the muscle mathematics (STYLE T3).
 * Each case states its derivation; none uses numbers produced by dynsim itself. */
#include <math.h>

#include "check.h"
#include "muscle/muscle.h"
#include "unit/muscle_test_curves.h"

typedef double (*rate_fn)(double a, const void *ctx);

/* classic RK4 for da/dt = f(a) from a0 over n steps of h */
static double rk4(rate_fn f, const void *ctx, double a0, double h, int n) {
  double a = a0;
  for (int i = 0; i < n; i++) {
    double k1 = f(a, ctx), k2 = f(a + 0.5 * h * k1, ctx), k3 = f(a + 0.5 * h * k2, ctx);
    double k4 = f(a + h * k3, ctx);
    a += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return a;
}

typedef struct act_ctx {
  double e;
  const dyn_muscle_params *p;
} act_ctx;
static double simm4_rate(double a, const void *c) {
  const act_ctx *x = c;
  return dyn_muscle_simm4_activation_deriv(x->e, a, x->p->c1, x->p->c2, x->p->timescale_s);
}
static double thelen_rate(double a, const void *c) {
  const act_ctx *x = c;
  return dyn_thelen_activation_deriv(&x->p->thelen, x->e, a);
}

/* Model 4 activation (docs/model.md#muscle-model-4 item 1) under constant excitation.
 * Rise, e = 1, a(0) = 0: e >= a always, da/dt = (1 - a)(c1 + c2)/tau, linear with rate
 *   lambda = (c1 + c2)/tau, so a(t) = 1 - exp(-lambda t).
 * Decay, e = 0, a(0) = a0: da/dt = -a c2/tau, so a(t) = a0 exp(-c2 t/tau).
 * RK4 with h = 1e-4 s: h lambda = 0.009, global error ~ (h lambda)^4 / 120 * lambda t
 * ~ 1e-11; tolerance 1e-9. */
static void test_simm4_activation(void) {
  dyn_muscle_params p = dyn_muscle_params_default(DYN_MUSCLE_SIMM4);
  act_ctx up = {1.0, &p}, down = {0.0, &p};
  double lam = (p.c1 + p.c2) / p.timescale_s, h = 1e-4;
  const double times[] = {0.005, 0.011, 0.03, 0.1};
  for (int i = 0; i < 4; i++) {
    int n = (int)lround(times[i] / h);
    CHECK_NEAR(rk4(simm4_rate, &up, 0.0, h, n), 1.0 - exp(-lam * n * h), 1e-9, 0.0);
    CHECK_NEAR(rk4(simm4_rate, &down, 0.8, h, n), 0.8 * exp(-p.c2 / p.timescale_s * n * h), 1e-9,
               0.0);
  }
  /* the time constants of docs/leg-data.md#activation-dynamics: rise tau/(c1 + c2) = 0.0109567 s,
   * decay tau/c2 = 0.0685 s (4-digit reference: 1e-4 relative) */
  CHECK_NEAR(1.0 / lam, 0.0109567, 0.0, 1e-4);
  CHECK_NEAR(p.timescale_s / p.c2, 0.0685, 0.0, 1e-3);
}

/* Thelen activation (docs/leg-data.md#activation-dynamics) under constant excitation.
 * Rise, e = 1, a(0) = 0: da/dt = (1 - a) / (tau_a (0.5 + 1.5 a)). Separate variables:
 *   (0.5 + 1.5 a)/(1 - a) = 2/(1 - a) - 1.5, so t = tau_a (-2 ln(1 - a) - 1.5 a);
 * a(t) solved from that by Newton.
 * Decay, e = 0, a(0) = 1: da/dt = -a (0.5 + 1.5 a)/tau_d. Partial fractions
 *   1/(a (0.5 + 1.5 a)) = 2/a - 3/(0.5 + 1.5 a), integral 2 ln(a/(0.5 + 1.5 a)) = -t/tau_d + C,
 * with a(0) = 1: a/(0.5 + 1.5 a) = g = 0.5 exp(-t/(2 tau_d)), so a = 0.5 g/(1 - 1.5 g).
 * RK4 with h = 1e-5 s (fastest rate 1/(0.5 tau_a) = 200/s, h rate = 2e-3): error ~1e-13;
 * tolerance 1e-9. */
static void test_thelen_activation(void) {
  dyn_muscle_params p = dyn_muscle_params_default(DYN_MUSCLE_THELEN2003_GAIT2392);
  const double ta = p.thelen.tau_act_s, td = p.thelen.tau_deact_s, h = 1e-5;
  act_ctx up = {1.0, &p}, down = {0.0, &p};
  const double times[] = {0.002, 0.01, 0.04};
  for (int i = 0; i < 3; i++) {
    int n = (int)lround(times[i] / h);
    double t = n * h, a = 0.5;
    for (int it = 0; it < 60; it++) {
      double g = ta * (-2.0 * log(1.0 - a) - 1.5 * a) - t, dg = ta * (2.0 / (1.0 - a) - 1.5);
      a -= g / dg;
      if (a <= 0.0) a = 1e-9;
      if (a >= 1.0) a = 1.0 - 1e-15;
    }
    CHECK_NEAR(rk4(thelen_rate, &up, 0.0, h, n), a, 1e-9, 0.0);
    double g = 0.5 * exp(-t / (2.0 * td));
    CHECK_NEAR(rk4(thelen_rate, &down, 1.0, h, n), 0.5 * g / (1.0 - 1.5 * g), 1e-9, 0.0);
  }
}

/* Isometric state at optimal fibre length, model 4. Curves chosen so every factor is known:
 * active parabola through (0.5, 0), (1, 1), (1.5, 0) (the FMM spline through 3 points is that
 * parabola, docs/formats.md#function-evaluation), linear tendon fT = k strain with k = 40.
 * lm = L0: l~ = 1, alpha = alpha0, fA = 1, fP = e^{8*0 - 4} = e^-4. With a = 1 (A = 1) the
 * fibre is at rest (v~ = 0, inverse FV at F~_V = A) when F~_V = fT/cos(alpha0) - fP = 1, i.e.
 *   fT = (1 + e^-4) cos(alpha0), strain = fT/k, lmt = L0 cos(alpha0) + Ls (1 + strain).
 * Then F = F0 (1 + e^-4) cos(alpha0) and dlm/dt = 0. (Without passive force this is the
 * textbook F = F0 cos(alpha0).) Tolerances: F to 1e-9 N (round-off of ~1e3 N values),
 * lmdot to 1e-12 m/s (the quadratic has c ~ 1e-16). */
static void test_simm4_isometric(void) {
  const double par[] = {0.5, 0.0, 1.0, 1.0, 1.5, 0.0};
  const double lin[] = {0.0, 0.0, 1.0, 40.0};
  dyn_function act = mtc_make(DYN_FUNC_NATURAL_CUBIC, par, 3);
  dyn_function ten = mtc_make(DYN_FUNC_LINEAR, lin, 2);
  const double alphas[] = {0.0, 10.0 * M_PI / 180.0, 25.0 * M_PI / 180.0};
  for (int i = 0; i < 3; i++) {
    dyn_muscle_params p = dyn_muscle_params_default(DYN_MUSCLE_SIMM4);
    p.F0_N = 1000.0;
    p.L0_m = 0.1;
    p.Ls_m = 0.25;
    p.alpha0_rad = alphas[i];
    p.tendon = &ten;
    p.active = &act;
    double ca = cos(alphas[i]), fT = (1.0 + exp(-4.0)) * ca;
    double lmt = p.L0_m * ca + p.Ls_m * (1.0 + fT / 40.0), lmdot;
    dyn_muscle_out o;
    double F = dyn_muscle_derivs(&p, 1.0, 1.0, p.L0_m, lmt, 0.0, NULL, &lmdot, &o);
    CHECK_NEAR(F, 1000.0 * (1.0 + exp(-4.0)) * ca, 1e-9, 0.0);
    CHECK_NEAR(lmdot, 0.0, 1e-12, 0.0);
    CHECK_NEAR(o.alpha_rad, alphas[i], 1e-15, 0.0);
    /* the equilibrium solver finds the same state from lmt (1e-12 m, see
     * muscle_equilibrium_test.c for the residual-to-length bound) */
    double lm;
    CHECK_STATUS(dyn_muscle_calc_equilibrium(&p, lmt, 1.0, &lm, NULL, NULL), DYN_OK);
    CHECK_NEAR(lm, p.L0_m, 1e-12, 0.0);
  }
  /* passive only: a = 0, lm = 1.5 L0, alpha0 = 0: fP = 1 balances fT = 1 at strain 1/40, so
   * lmt = 1.5 L0 + Ls (1 + 1/40) gives F = F0 and lmdot = 0 */
  dyn_muscle_params p = dyn_muscle_params_default(DYN_MUSCLE_SIMM4);
  p.F0_N = 500.0;
  p.L0_m = 0.1;
  p.Ls_m = 0.25;
  p.tendon = &ten;
  p.active = &act;
  double lmdot;
  double F = dyn_muscle_derivs(&p, 0.0, 0.0, 0.15, 0.15 + 0.25 * 1.025, 0.0, NULL, &lmdot, NULL);
  CHECK_NEAR(F, 500.0, 1e-9, 0.0);
  CHECK_NEAR(lmdot, 0.0, 1e-12, 0.0);
  dyn_function_free(&act);
  dyn_function_free(&ten);
}

/* Isometric state at optimal length, Thelen: fL(1) = 1, fPE(1) = 0, so with a = 1 rest needs
 * fT = cos(alpha0) (> 0.33: linear tendon region), strain = e_toe + (fT - 0.33)/k_lin,
 * k_lin = 0.67/(e0 - e_toe). Then F = F0 cos(alpha0) exactly (alpha0 = 0: F = F0, the
 * textbook case of STYLE T3) and lmdot = 0. Tolerances as above. */
static void test_thelen_isometric(void) {
  const double alphas[] = {0.0, 10.0 * M_PI / 180.0};
  for (int i = 0; i < 2; i++) {
    dyn_muscle_params p = dyn_muscle_params_default(DYN_MUSCLE_THELEN2003_GAIT2392);
    p.F0_N = 1000.0;
    p.L0_m = 0.1;
    p.Ls_m = 0.25;
    p.alpha0_rad = alphas[i];
    double ca = cos(alphas[i]), etoe = dyn_thelen_toe_strain(&p.thelen);
    double strain = etoe + (ca - 0.33) * (0.033 - etoe) / 0.67;
    double lmt = p.L0_m * ca + p.Ls_m * (1.0 + strain), lmdot;
    double F = dyn_muscle_derivs(&p, 1.0, 1.0, p.L0_m, lmt, 0.0, NULL, &lmdot, NULL);
    CHECK_NEAR(F, 1000.0 * ca, 1e-9, 0.0);
    CHECK_NEAR(lmdot, 0.0, 1e-12, 0.0);
    double lm;
    CHECK_STATUS(dyn_muscle_calc_equilibrium(&p, lmt, 1.0, &lm, NULL, NULL), DYN_OK);
    CHECK_NEAR(lm, p.L0_m, 1e-12, 0.0);
  }
}

/* Model 4 force-velocity branch continuity (docs/model.md#muscle-model-4 item 4). At F~_V = A both
 * quadratics have c = 0 and give v~ = 0; at F~_V = -d the damping line gives -1 and the shortening
 * quadratic has b = 1 - X, c = -X (X = kv (A + d)/d), discriminant (1 + X)^2, root -1.
 * Left and right limits (F -+ 1e-13) must agree to 1e-9 (the slope |dv/dF| <= 1/d = 20 moves
 * v by < 1e-11). */
static void test_fv_continuity(void) {
  const double As[] = {0.0, 0.01, 0.3, 1.0, 1.4};
  const double ds[] = {0.05, 0.1, 1.0};
  for (int i = 0; i < 5; i++) {
    for (int j = 0; j < 3; j++) {
      double A = As[i], d = ds[j], eps = 1e-13;
      double l = dyn_muscle_simm4_fv_inverse(A - eps, A, d, NULL);
      double r = dyn_muscle_simm4_fv_inverse(A + eps, A, d, NULL);
      CHECK_NEAR(l, r, 1e-9, 0.0);
      CHECK_NEAR(l, 0.0, 1e-9, 0.0);
      l = dyn_muscle_simm4_fv_inverse(-d - eps, A, d, NULL);
      r = dyn_muscle_simm4_fv_inverse(-d + eps, A, d, NULL);
      CHECK_NEAR(l, r, 1e-9, 0.0);
      CHECK_NEAR(r, -1.0, 1e-9, 0.0);
    }
  }
  /* unloaded fibre (F~_V = 0) with A = 1 and negligible damping: the Hill branch
   * A (1 + v)/(1 - v/kv) = 0 gives v~ = -1, i.e. L0/timescale = 10 L0/s, the max contraction
   * velocity. With d = 1e-6 the root moves by O(d): tolerance 1e-5. */
  CHECK_NEAR(dyn_muscle_simm4_fv_inverse(0.0, 1.0, 1e-6, NULL), -1.0, 1e-5, 0.0);
  /* Hill shortening with A = 1, small d: at v~ = -kv the force is (1 - kv)/2 (hyperbola);
   * inverse at that force gives -kv + O(d) */
  CHECK_NEAR(dyn_muscle_simm4_fv_inverse(0.5 * (1.0 - 0.15), 1.0, 1e-7, NULL), -0.15, 1e-5, 0.0);
}

/* Thelen force-velocity (docs/leg-data.md#thelen-2003-parameters, eqs. 6-7): at v = 0 the force
 * factor is 1, i.e. the inverse law returns vN = 0 at F = a fL; at F = 0 it returns -(0.25 + 0.75
 * a), the maximum shortening velocity (vmax at a = 1). At the eccentric asymptote F -> Flen a fL
 * the velocity grows without bound; the linear extrapolation keeps it finite and increasing. */
static void test_thelen_fv(void) {
  dyn_muscle_params p = dyn_muscle_params_default(DYN_MUSCLE_THELEN2003_GAIT2392);
  const dyn_thelen_params *t = &p.thelen;
  const double as[] = {0.05, 0.5, 1.0};
  for (int i = 0; i < 3; i++) {
    CHECK_NEAR(dyn_thelen_fv_inverse(t, as[i], 0.9, as[i] * 0.9, NULL), 0.0, 1e-15, 0.0);
    CHECK_NEAR(dyn_thelen_fv_inverse(t, as[i], 0.9, 0.0, NULL), -(0.25 + 0.75 * as[i]), 1e-12,
               0.0);
    double v1 = dyn_thelen_fv_inverse(t, as[i], 0.9, 1.8 * as[i] * 0.9, NULL);
    double v2 = dyn_thelen_fv_inverse(t, as[i], 0.9, 2.0 * as[i] * 0.9, NULL);
    CHECK(isfinite(v1) && v2 > v1 && v1 > 0.0);
  }
}

int main(void) {
  test_simm4_activation();
  test_thelen_activation();
  test_simm4_isometric();
  test_thelen_isometric();
  test_fv_continuity();
  test_thelen_fv();
  return check_summary();
}
