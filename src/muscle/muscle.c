/* muscle.c -- parts shared by both muscle laws: defaults, parameter checks, constant-thickness
 * pennation, and the per-law dispatch of the state derivatives. See muscle.h for units. */
#include <math.h>

#include "common/dyn_internal.h"
#include "muscle/muscle.h"

dyn_muscle_params dyn_muscle_params_default(dyn_muscle_law law) {
  dyn_muscle_params p;
  p.law = law;
  p.F0_N = 0.0;
  p.L0_m = 0.0;
  p.Ls_m = 0.0;
  p.alpha0_rad = 0.0;
  /* max_contraction_velocity 10 L0/s (docs/formats.md#msl-muscle-keywords defaults,
   * docs/leg-data.md#muscle-architecture) */
  p.vmax_L0_per_s = 10.0;
  /* model 4 built-in defaults (docs/formats.md#msl-muscle-keywords, SIMM test/dynamic.msl
   * defaultmuscle) */
  p.timescale_s = 0.1;
  p.c1 = 7.667;
  p.c2 = 1.459854;
  p.damping = 0.1;
  p.tendon = p.active = p.passive = p.fv = NULL;
  p.eq_file_passive = 0;
  p.lm_min_norm = 0.01;
  if (law == DYN_MUSCLE_THELEN2003_GAIT2392) {
    /* the values written in the OpenSim gait2392 model files
     * (docs/leg-data.md#thelen-2003-parameters) */
    p.thelen.tendon_strain_F0 = 0.033;
    p.thelen.muscle_strain_F0 = 0.6;
    p.thelen.k_active = 0.5;
    p.thelen.k_passive = 4.0;
    p.thelen.Af = 0.3;
    p.thelen.Flen = 1.8;
    p.thelen.tau_act_s = 0.01;
    p.thelen.tau_deact_s = 0.04;
  } else {
    /* Thelen 2003 (J. Biomech. Eng. 125:70-77), young adults, as the defaults of OpenSim's
       Thelen2003Muscle class (constructProperties): docs/muscle-laws.md */
    p.thelen.tendon_strain_F0 = 0.04;
    p.thelen.muscle_strain_F0 = 0.6;
    p.thelen.k_active = 0.45;
    p.thelen.k_passive = 5.0;
    p.thelen.Af = 0.25;
    p.thelen.Flen = 1.4;
    p.thelen.tau_act_s = 0.015;
    p.thelen.tau_deact_s = 0.05;
  }
  p.thelen.a_min = 0.01;     /* both: OpenSim minimum_activation */
  p.thelen.fv_extrap = 0.95; /* both: OpenSim fv_linear_extrap_threshold */
  return p;
}

/* value must be finite and > 0 (or >= 0 when allow_zero) */
static int bad_pos(double v, int allow_zero) {
  return !isfinite(v) || (allow_zero ? v < 0.0 : v <= 0.0);
}

dyn_status dyn_muscle_params_check(const dyn_muscle_params *p, const char *name,
                                   dyn_error *err) {
  const char *nm = name ? name : "(unnamed)";
  if (!p) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "muscle %s: params is NULL", nm);
  struct {
    const char *what;
    double v;
    int allow_zero;
  } pos[] = {
      {"max_force (N)", p->F0_N, 0},
      {"optimal_fiber_length (m)", p->L0_m, 0},
      {"tendon_slack_length (m)", p->Ls_m, 0},
      {"lm_min_norm", p->lm_min_norm, 1},
  };
  for (size_t i = 0; i < sizeof pos / sizeof pos[0]; i++) {
    if (bad_pos(pos[i].v, pos[i].allow_zero)) {
      return dyn_error_set(err, DYN_ERR_VALUE, NULL, 0, "muscle %s: expected %s %s, found %.10g",
                           nm, pos[i].what, pos[i].allow_zero ? ">= 0" : "> 0", pos[i].v);
    }
  }
  if (!isfinite(p->alpha0_rad) || p->alpha0_rad < 0.0 || p->alpha0_rad >= 0.5 * M_PI) {
    return dyn_error_set(err, DYN_ERR_VALUE, NULL, 0,
                         "muscle %s: expected pennation_angle in [0, 90) deg, found %.10g deg", nm,
                         p->alpha0_rad * 180.0 / M_PI);
  }
  if (p->law == DYN_MUSCLE_SIMM4) {
    struct {
      const char *what;
      double v;
      int allow_zero;
    } m4[] = {
        {"timescale (s)", p->timescale_s, 0},
        {"activation1", p->c1, 1},
        {"activation2", p->c2, 0},
        {"damping", p->damping, 0},
    };
    for (size_t i = 0; i < sizeof m4 / sizeof m4[0]; i++) {
      if (bad_pos(m4[i].v, m4[i].allow_zero)) {
        return dyn_error_set(err, DYN_ERR_VALUE, NULL, 0,
                             "muscle %s (model 4): expected %s %s, found %.10g", nm, m4[i].what,
                             m4[i].allow_zero ? ">= 0" : "> 0", m4[i].v);
      }
    }
    if (!p->tendon || !p->active) {
      return dyn_error_set(err, DYN_ERR_MISSING, NULL, 0,
                           "muscle %s (model 4): expected a %s curve, found none", nm,
                           !p->tendon ? "tendon force-length" : "active force-length");
    }
    if (p->eq_file_passive && !p->passive) {
      return dyn_error_set(err, DYN_ERR_MISSING, NULL, 0,
                           "muscle %s (model 4): expected a passive force-length curve for the "
                           "initial equilibrium, found none",
                           nm);
    }
  } else if (DYN_MUSCLE_IS_THELEN(p->law)) {
    const dyn_thelen_params *t = &p->thelen;
    struct {
      const char *what;
      double v;
    } th[] = {
        {"max_contraction_velocity (L0/s)", p->vmax_L0_per_s},
        {"FmaxTendonStrain", t->tendon_strain_F0},
        {"FmaxMuscleStrain", t->muscle_strain_F0},
        {"KshapeActive", t->k_active},
        {"KshapePassive", t->k_passive},
        {"Af", t->Af},
        {"activation time constant (s)", t->tau_act_s},
        {"deactivation time constant (s)", t->tau_deact_s},
        {"minimum activation", t->a_min},
        {"FV extrapolation threshold", t->fv_extrap},
    };
    for (size_t i = 0; i < sizeof th / sizeof th[0]; i++) {
      if (bad_pos(th[i].v, 0)) {
        return dyn_error_set(err, DYN_ERR_VALUE, NULL, 0,
                             "muscle %s (Thelen 2003): expected %s > 0, found %.10g", nm,
                             th[i].what, th[i].v);
      }
    }
    if (!isfinite(t->Flen) || t->Flen <= 1.0) {
      return dyn_error_set(err, DYN_ERR_VALUE, NULL, 0,
                           "muscle %s (Thelen 2003): expected Flen > 1, found %.10g", nm, t->Flen);
    }
    if (t->fv_extrap >= 1.0 || t->a_min > 1.0) {
      return dyn_error_set(err, DYN_ERR_VALUE, NULL, 0,
                           "muscle %s (Thelen 2003): expected FV extrapolation threshold < 1 and "
                           "minimum activation <= 1, found %.10g and %.10g",
                           nm, t->fv_extrap, t->a_min);
    }
  } else {
    return dyn_error_set(err, DYN_ERR_VALUE, NULL, 0,
                         "muscle %s: expected muscle law 0 (model 4), 1 or 2 (Thelen), found %d",
                         nm,
                         (int)p->law);
  }
  return DYN_OK;
}

/* Constant fibre thickness w = L0 sin(alpha0) (SIMM calc_pennation, docs/model.md#muscle-model-4
 * item 2; also OpenSim MuscleFixedWidthPennationModel):
 *   sin(alpha) = sin(alpha0) / l~, alpha = 0 if the ratio <= 0, 90 deg if the ratio >= 1. */
double dyn_muscle_pennation(double lm_norm, double alpha0_rad) {
  double s0 = sin(alpha0_rad);
  if (s0 <= 0.0) return 0.0;
  if (lm_norm <= s0) return 0.5 * M_PI; /* includes l~ <= 0: fibre squeezed to its width */
  return asin(s0 / lm_norm);
}

double dyn_muscle_derivs(const dyn_muscle_params *p, double e, double a, double lm, double lmt,
                         double vmt, double *adot, double *lmdot, dyn_muscle_out *out) {
  if (DYN_MUSCLE_IS_THELEN(p->law)) {
    return dyn_thelen_derivs(p, e, a, lm, lmt, vmt, adot, lmdot, out);
  }
  return dyn_muscle_simm4_derivs(p, e, a, lm, lmt, vmt, adot, lmdot, out);
}

double dyn_muscle_penn90_velocity(const dyn_muscle_params *p, double lmt, double vmt, double fT,
                                  int *branch) {
  if (fabs(fT) <= DYN_MUSCLE_ERROR_LIMIT) {
    /* item 5: fibre perpendicular and tendon slack: the fibre stays at its width */
    *branch = DYN_BRANCH_PENN90_ZERO;
    return 0.0;
  }
  /* item 5, stiff-tendon estimate (S2 derivs.c, S5 computeStateDerivatives): with the tendon at
   * slack length the fibre would be new_lm = sqrt(h^2 + w^2), h = lmt - Ls, w = L0 sin(alpha0),
   * and would follow the musculotendon speed projected on itself: vm = vmt cos(alpha(new_lm)).
   * (S5 forms h from the normalised lmt minus the absolute Ls; we keep units consistent.) */
  const double L0 = p->L0_m;
  double h = lmt - p->Ls_m, w = L0 * sin(p->alpha0_rad);
  double new_ln = sqrt(h * h + w * w) / L0;
  *branch = DYN_BRANCH_PENN90_STIFF;
  return vmt * cos(dyn_muscle_pennation(new_ln, p->alpha0_rad));
}
