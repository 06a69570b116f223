/* equilibrium.c -- static equilibrium of a muscle for its initial fibre length.
 *
 * Problem (docs/model.md#muscle-model-4 item 7, made robust): given lmt and a in [0, 1], find lm
 * with zero fibre velocity, i.e. with the velocity-dependent force equal to the isometric one:
 *   r(lm) = F~_T(strain(lm)) - (a' F~_A(l~) + F~_P(l~)) cos(alpha(l~)) = 0
 *   strain = (lmt - lm cos(alpha) - Ls) / Ls,  lm cos(alpha) = sqrt(lm^2 - w^2),  w = L0 sin a0.
 * For model 4 at v~ = 0 the inverse force-velocity law gives F~_V = A (simm4.c), so r = 0 is
 * exactly a rest point of the fibre dynamics when F~_P is the dynamics' own e^{8(l~-1)}/e^4
 * (default). The Pipeline's inits.c instead uses the file's passive curve
 * (docs/model.md#muscle-model-4 item 7); eq_file_passive = 1 reproduces that (curve clamped >= 0),
 * at the price of a non-zero initial lmdot. For Thelen,
 * a' = max(a, a_min) because the inverse FV law uses that activation (thelen2003.c).
 *
 * Why a bracket always exists. Let lo = max(w, lm_min_norm L0) and hi = sqrt((lmt-Ls)^2 + w^2)
 * (the fibre length at which the tendon is exactly slack). The projection sqrt(lm^2 - w^2) grows
 * with lm, so the tendon strain, hence F~_T, does not increase with lm.
 *   - If lmt - sqrt(lo^2 - w^2) <= Ls the tendon is slack for every admissible lm: no
 *     equilibrium with a taut tendon exists. We return lm = lo with force 0 (DYN_EQ_SLACK);
 *     with the fibre at its floor this is the configuration the Pipeline's clamps give
 *     ("tendon never shorter than Ls, fibre never shorter than L0 sin(alpha0)").
 *   - Otherwise r(hi) = 0 - fibre(hi) <= 0. At lo = w the fibre is perpendicular, cos(alpha) = 0
 *     and r(lo) = F~_T >= 0, so a sign change lies in [lo, hi]. If the floor lm_min_norm L0 is
 *     above w, r(lo) may be < 0: the tendon is too compliant to balance the fibre even at the
 *     floor (rigid-tendon limit); we return lm = lo (DYN_EQ_FLOOR).
 * With a = 0 r is monotone (F~_T non-increasing, F~_P cos(alpha) increasing); with a > 0 the
 * descending active limb can break monotonicity, but a bracketing method still converges to a
 * sign change, i.e. to a root.
 *
 * Root finder: Illinois regula falsi (Dowell & Jarratt 1971) with a bisection step whenever two
 * consecutive steps fail to halve the bracket, stopped at |r| <= 1e-12 (normalised) or a
 * bracket of a few ulps. */
#include <float.h>
#include <math.h>

#include "common/dyn_internal.h"
#include "muscle/muscle.h"

/* |r| (normalised by F0) accepted as converged: far below the 1e-8 F0 the tests require */
static const double RES_TOL = 1e-12;
static const int MAX_ITER = 200;

double dyn_muscle_eq_residual(const dyn_muscle_params *p, double lmt, double a, double lm) {
  double ln = lm / p->L0_m;
  double alpha = dyn_muscle_pennation(ln, p->alpha0_rad);
  double ca = alpha >= 0.5 * M_PI ? 0.0 : cos(alpha);
  double strain = (lmt - lm * ca - p->Ls_m) / p->Ls_m;
  double fT, fiber;
  if (DYN_MUSCLE_IS_THELEN(p->law)) {
    const dyn_thelen_params *t = &p->thelen;
    double aa = a > t->a_min ? a : t->a_min;
    fT = dyn_thelen_tendon_fl(t, strain);
    fiber = aa * dyn_thelen_active_fl(t, ln) + dyn_thelen_passive_fl(t, ln);
  } else {
    fT = dyn_muscle_simm4_tendon(p->tendon, strain);
    double fP;
    if (p->eq_file_passive) {
      /* file curve clamped >= 0 like the active one: the SIMM passive spline
       * (docs/leg-data.md#simm-default-curves) dips below 0 between its knots 0.8 and 0.998, which
       * would leave no root */
      fP = fmax(dyn_function_eval(p->passive, ln, NULL, NULL), 0.0);
    } else {
      fP = dyn_muscle_simm4_passive(ln);
    }
    fiber = a * dyn_muscle_simm4_active(p->active, ln) + fP;
  }
  return fT - fiber * ca;
}

/* tendon force at lm, N, clamped >= 0 (the value the dynamics would report) */
static double tendon_force(const dyn_muscle_params *p, double lmt, double lm) {
  dyn_muscle_out o;
  return dyn_muscle_derivs(p, 0.0, 0.0, lm, lmt, 0.0, NULL, NULL, &o);
}

dyn_status dyn_muscle_calc_equilibrium(const dyn_muscle_params *p, double lmt, double a,
                                       double *lm_out, dyn_muscle_eq_info *info,
                                       dyn_error *err) {
  dyn_muscle_eq_info inf = {DYN_EQ_TAUT, 0, 0.0, 0.0, 0.0, 0.0};
  if (!p || !lm_out) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "muscle equilibrium: expected non-NULL params and lm_out");
  }
  dyn_status st = dyn_muscle_params_check(p, NULL, err);
  if (st != DYN_OK) return st;
  if (!isfinite(lmt)) {
    return dyn_error_set(err, DYN_ERR_VALUE, NULL, 0,
                         "muscle equilibrium: expected a finite musculotendon length, found %g",
                         lmt);
  }
  if (!(a >= 0.0 && a <= 1.0)) {
    return dyn_error_set(err, DYN_ERR_VALUE, NULL, 0,
                         "muscle equilibrium: expected activation in [0, 1], found %.10g", a);
  }

  /* bracket [lo, hi], see the top comment */
  double w = p->L0_m * sin(p->alpha0_rad);
  double lo = fmax(w, p->lm_min_norm * p->L0_m);
  double proj_lo = sqrt(fmax(lo * lo - w * w, 0.0));
  inf.lm_lo_m = lo;
  double lm;
  if (lmt - proj_lo <= p->Ls_m) {
    inf.kind = DYN_EQ_SLACK;
    lm = lo;
  } else {
    double h = lmt - p->Ls_m;
    double hi = sqrt(h * h + w * w);
    inf.lm_hi_m = hi;
    double f_lo = dyn_muscle_eq_residual(p, lmt, a, lo);
    double f_hi = dyn_muscle_eq_residual(p, lmt, a, hi);
    inf.iterations = 2;
    if (f_lo < 0.0) {
      inf.kind = DYN_EQ_FLOOR;
      lm = lo;
    } else if (f_lo <= RES_TOL) {
      lm = lo;
    } else if (f_hi >= -RES_TOL) {
      /* fibre force vanishes where the tendon goes slack (a ~ 0 with no passive force there) */
      lm = hi;
    } else {
      /* Illinois: x0 < x1, g0 > 0 > g1 are the (possibly halved) values used for the secant;
       * f0, f1 the true residuals */
      double x0 = lo, x1 = hi, g0 = f_lo, g1 = f_hi, f0 = f_lo, f1 = f_hi;
      int side = 0, slow = 0, done = 0;
      double width_prev = x1 - x0;
      for (int it = 0; it < MAX_ITER && !done; it++) {
        double x = (slow >= 2) ? 0.5 * (x0 + x1) : x0 + g0 * (x1 - x0) / (g0 - g1);
        if (!(x > x0 && x < x1)) x = 0.5 * (x0 + x1);
        double fx = dyn_muscle_eq_residual(p, lmt, a, x);
        inf.iterations++;
        if (fabs(fx) <= RES_TOL) {
          x0 = x1 = x;
          f0 = f1 = fx;
          done = 1;
          break;
        }
        if (fx < 0.0) {
          x1 = x;
          g1 = f1 = fx;
          if (side == -1) g0 *= 0.5; /* same end retained twice: halve its value */
          side = -1;
        } else {
          x0 = x;
          g0 = f0 = fx;
          if (side == +1) g1 *= 0.5;
          side = +1;
        }
        /* bisection safeguard: count steps that did not halve the bracket */
        double width = x1 - x0;
        if (width > 0.5 * width_prev) {
          slow++;
        } else {
          slow = 0;
          width_prev = width;
        }
        if (width <= 4.0 * DBL_EPSILON * x1) done = 1;
      }
      if (!done) {
        return dyn_error_set(err, DYN_ERR_INTERNAL, NULL, 0,
                             "muscle equilibrium: no convergence in %d iterations for lmt = %.10g "
                             "m, a = %.10g (bracket [%.17g, %.17g] m)",
                             MAX_ITER, lmt, a, x0, x1);
      }
      lm = fabs(f0) <= fabs(f1) ? x0 : x1;
    }
  }
  inf.residual_N = dyn_muscle_eq_residual(p, lmt, a, lm) * p->F0_N;
  inf.F_N = tendon_force(p, lmt, lm);
  *lm_out = lm;
  if (info) *info = inf;
  return DYN_OK;
}
