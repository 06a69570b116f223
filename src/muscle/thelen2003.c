/* thelen2003.c -- Thelen 2003 muscle: D. G. Thelen, "Adjustment of muscle mechanics model
 * parameters to simulate dynamic contractions in older adults", J. Biomech. Eng. 125 (2003)
 * 70-77, as implemented in OpenSim's Thelen2003Muscle (calcfse, calcfpe, calcfal, calcdlceN)
 * and MuscleFirstOrderActivationDynamicModel; equations and constants as written out in
 * docs/leg-data.md#thelen-2003-parameters and docs/leg-data.md#activation-dynamics.
 * States: activation a and fibre length lm, like model 4, so the force element can switch laws
 * per muscle. Pennation uses the same constant-thickness rule (OpenSim
 * MuscleFixedWidthPennationModel). No fibre damping. */
#include <float.h>
#include <math.h>

#include "muscle/muscle.h"

/* Activation (docs/leg-data.md#activation-dynamics; Thelen 2003 activation dynamics, OpenSim
 * MuscleFirstOrderActivationDynamicModel):
 *   da/dt = (e - a) / tau,  tau = tau_act (0.5 + 1.5 a)    if e > a
 *                           tau = tau_deact / (0.5 + 1.5 a) otherwise. */
double dyn_thelen_activation_deriv(const dyn_thelen_params *t, double e, double a) {
  double tau = (e > a) ? t->tau_act_s * (0.5 + 1.5 * a) : t->tau_deact_s / (0.5 + 1.5 * a);
  return (e - a) / tau;
}

/* Active force-length (docs/leg-data.md#thelen-2003-parameters; Thelen 2003, OpenSim calcfal):
 *   fL(l~) = exp(-(l~ - 1)^2 / KshapeActive). */
double dyn_thelen_active_fl(const dyn_thelen_params *t, double lm_norm) {
  double x = lm_norm - 1.0;
  return exp(-x * x / t->k_active);
}

/* Passive force-length (docs/leg-data.md#thelen-2003-parameters; Thelen 2003, OpenSim calcfpe):
 *   fPE(l~) = (exp(KshapePassive (l~ - 1) / FmaxMuscleStrain) - 1) / (exp(KshapePassive) - 1)
 * for l~ > 1, 0 otherwise (the formula would be negative below l~ = 1). fPE = 1 at
 * l~ = 1 + FmaxMuscleStrain. */
double dyn_thelen_passive_fl(const dyn_thelen_params *t, double lm_norm) {
  if (!(lm_norm > 1.0)) return 0.0;
  return expm1(t->k_passive * (lm_norm - 1.0) / t->muscle_strain_F0) / expm1(t->k_passive);
}

/* Toe-region end (docs/leg-data.md#thelen-2003-parameters, OpenSim calcfse): e_toe = 99 e0 e^3 /
 * (166 e^3 - 67), chosen so that the exponential toe and the linear part meet with equal slope and
 * fT(e0) = 1. */
double dyn_thelen_toe_strain(const dyn_thelen_params *t) {
  double e3 = exp(3.0);
  return 99.0 * t->tendon_strain_F0 * e3 / (166.0 * e3 - 67.0);
}

/* Tendon force-length (docs/leg-data.md#thelen-2003-parameters; OpenSim Thelen2003Muscle::calcfse),
 * strain e, e0 = FmaxTendonStrain, k_toe = 3, F_toe = 0.33, k_lin = 0.67 / (e0 - e_toe):
 *   fT = 0                                              e <= 0
 *   fT = F_toe / (e^k_toe - 1) (exp(k_toe e / e_toe) - 1)  0 < e <= e_toe
 *   fT = k_lin (e - e_toe) + F_toe                      e > e_toe. */
double dyn_thelen_tendon_fl(const dyn_thelen_params *t, double strain) {
  const double k_toe = 3.0, F_toe = 0.33;
  if (!(strain > 0.0)) return 0.0;
  double e_toe = dyn_thelen_toe_strain(t);
  if (strain <= e_toe) return F_toe / expm1(k_toe) * expm1(k_toe * strain / e_toe);
  double k_lin = 0.67 / (t->tendon_strain_F0 - e_toe);
  return k_lin * (strain - e_toe) + F_toe;
}

/* Thelen 2003 eqs. 6-7 solved for velocity (docs/leg-data.md#thelen-2003-parameters; OpenSim
 * calcdlceN), F = a fL fV the velocity-dependent normalised fibre force, afl = a fL, k = 0.25 +
 *   0.75 a: vN = k (F - afl) / b,  b = afl + F / Af                              F <= afl
 *                          (shortening) b = (2 + 2/Af)(afl Flen - F) / (Flen - 1)     F >  afl
 *                          (lengthening)
 * Singular points handled as OpenSim does, by linear extrapolation with the slope dvN/dF at the
 * switch point F0: for F <= 0 (F0 = 0) and for F >= fv_extrap Flen afl (F0 = that value):
 *   vN = vN(F0) + dvN/dF(F0) (F - F0),  dvN/dF = k / b - k (F - afl) / b^2 * db/dF. */
static double fv_branch(double F, double afl, double k, const dyn_thelen_params *t,
                        double *dvdF) {
  double b, db;
  if (F <= afl) {
    b = afl + F / t->Af;
    db = 1.0 / t->Af;
  } else {
    b = (2.0 + 2.0 / t->Af) * (afl * t->Flen - F) / (t->Flen - 1.0);
    db = -(2.0 + 2.0 / t->Af) / (t->Flen - 1.0);
  }
  if (dvdF) *dvdF = k / b - k * (F - afl) / (b * b) * db;
  return k * (F - afl) / b;
}

double dyn_thelen_fv_inverse(const dyn_thelen_params *t, double a, double fl, double F,
                             int *branch) {
  /* activation floor a_min inside the law (OpenSim clamps the activation state at 0.01) */
  double aa = a > t->a_min ? a : t->a_min;
  double afl = aa * fl;
  if (!(afl > DBL_MIN)) afl = DBL_MIN; /* fL underflows only for |l~ - 1| > 19 */
  double k = 0.25 + 0.75 * aa;
  double v, slope;
  double F_hi = t->fv_extrap * t->Flen * afl;
  int br;
  if (F <= 0.0) {
    v = fv_branch(0.0, afl, k, t, &slope) + slope * F;
    br = DYN_BRANCH_DAMPING;
  } else if (F >= F_hi) {
    v = fv_branch(F_hi, afl, k, t, &slope) + slope * (F - F_hi);
    br = DYN_BRANCH_EXTRAP;
  } else {
    v = fv_branch(F, afl, k, t, NULL);
    br = F <= afl ? DYN_BRANCH_SHORTENING : DYN_BRANCH_LENGTHENING;
  }
  if (branch) *branch = br;
  return v;
}

double dyn_thelen_derivs(const dyn_muscle_params *p, double e, double a, double lm, double lmt,
                         double vmt, double *adot, double *lmdot, dyn_muscle_out *out) {
  const dyn_thelen_params *t = &p->thelen;
  const double L0 = p->L0_m, Ls = p->Ls_m, vscale = p->vmax_L0_per_s * p->L0_m;

  double da = dyn_thelen_activation_deriv(t, e, a);

  /* geometry as model 4 (constant thickness): lt = lmt - lm cos(alpha), strain = (lt-Ls)/Ls */
  double ln = lm / L0;
  double alpha = dyn_muscle_pennation(ln, p->alpha0_rad);
  double ca = alpha >= 0.5 * M_PI ? 0.0 : cos(alpha);
  double lt = lmt - lm * ca;
  double strain = (lt - Ls) / Ls;

  double fT = dyn_thelen_tendon_fl(t, strain);
  double fL = dyn_thelen_active_fl(t, ln);
  double fP = dyn_thelen_passive_fl(t, ln);

  double fV = 0.0, vm;
  int branch;
  if (fabs(ca) <= DYN_MUSCLE_ERROR_LIMIT) {
    /* fibre perpendicular to the tendon: same treatment as model 4 (docs/model.md#muscle-model-4
     * item 5), since Thelen's equilibrium F = fT / cos(alpha) is singular there; dynsim choice */
    vm = dyn_muscle_penn90_velocity(p, lmt, vmt, fT, &branch);
  } else {
    /* equilibrium along the tendon: a fL fV = fT / cos(alpha) - fPE (Thelen 2003) */
    fV = fT / ca - fP;
    vm = dyn_thelen_fv_inverse(t, a, fL, fV, &branch) * vscale;
  }

  double F = fT * p->F0_N;
  if (!(F > 0.0)) F = 0.0;
  if (adot) *adot = da;
  if (lmdot) *lmdot = vm;
  if (out) {
    out->lm_norm = ln;
    out->alpha_rad = alpha;
    out->cos_alpha = ca;
    out->lt_m = lt;
    out->strain = strain;
    out->fT = fT;
    out->fA = fL;
    out->fP = fP;
    out->fV = fV;
    out->vm_norm = vm / vscale;
    out->vm_mps = vm;
    out->F_N = F;
    out->branch = branch;
  }
  return F;
}
