/* simm4.c -- SIMM Dynamics Pipeline muscle model 4 (L. M. Schutte's 2-state model; the lab's
 * model 8 uses the same equations, docs/model.md#muscle-model-8). States: activation a and fibre
 * length lm. Every formula is docs/model.md#muscle-model-4 (items 1-6), which transcribes S1/S2
 * derivs.c and gmc.c and agrees with OpenSim's Schutte1993Muscle_Deprecated.cpp (S5). Normalised
 * time is t / tau with tau = timescale. */
#include <math.h>

#include "muscle/muscle.h"

/* inverse force-velocity constants (docs/model.md#muscle-model-4 item 4; kv = 0.15 as in S2 and S5,
 * not the 2007 student copy's 0.3) */
static const double KV = 0.15;
static const double SLOPE_K = 0.13;
static const double FMAX = 1.4;

/* Activation (docs/model.md#muscle-model-4 item 1):
 *   da/dt = (e - a)(c1 e + c2) / tau   if e >= a
 *   da/dt = (e - a) c2 / tau           otherwise. */
double dyn_muscle_simm4_activation_deriv(double e, double a, double c1, double c2, double tau_s) {
  if (e >= a) return (e - a) * (c1 * e + c2) / tau_s;
  return (e - a) * c2 / tau_s;
}

/* Passive fibre force of model 4 (docs/model.md#muscle-model-4 item 3; S5 calcNonzeroPassiveForce):
 *   F~_P = e^{8 (l~ - 1)} / e^4     (= 1 at l~ = 1.5; the file's passive curve is not used). */
double dyn_muscle_simm4_passive(double lm_norm) { return exp(8.0 * (lm_norm - 1.0) - 4.0); }

/* Tendon force (docs/model.md#muscle-model-4 item 3): F~_T = tendon curve(strain) for strain >= 0,
 * else 0. */
double dyn_muscle_simm4_tendon(const dyn_function *tendon, double strain) {
  if (!(strain >= 0.0)) return 0.0;
  return dyn_function_eval(tendon, strain, NULL, NULL);
}

/* Active force-length (docs/model.md#muscle-model-4 item 3): F~_A = active curve(l~), clamped >=
 * 0. */
double dyn_muscle_simm4_active(const dyn_function *active, double lm_norm) {
  double f = dyn_function_eval(active, lm_norm, NULL, NULL);
  return f > 0.0 ? f : 0.0;
}

/* Inverse force-velocity with damping (docs/model.md#muscle-model-4 item 4; S5 calcFiberVelocity).
 * With F = F~_V = F~_T / cos(alpha) - F~_P, A = a F~_A, d = damping:
 *   F < -d:  v~ = F / d
 *   F <  A:  c = kv (F - A) / d,  b = -kv (F / kv + A + d) / d,  v~ = (-b - sqrt(b^2 - 4c)) / 2
 *   else:    c = -(s_k kv / (d (kv + 1))) (F - A),
 *            b = -(F / d - f_max A / d - s_k kv / (kv + 1)),  v~ = (-b + sqrt(b^2 - 4c)) / 2.
 * Each branch is the root of v~^2 + b v~ + c = 0 for the forward law below; the branches meet at
 * F = -d (v~ = -1) and F = A (v~ = 0). */
double dyn_muscle_simm4_fv_inverse(double fV, double A, double d, int *branch) {
  double v;
  int br;
  if (fV < -d) {
    v = fV / d;
    br = DYN_BRANCH_DAMPING;
  } else if (fV < A) {
    double c = KV * (fV - A) / d;
    double b = -KV * (fV / KV + A + d) / d;
    v = (-b - sqrt(b * b - 4.0 * c)) / 2.0;
    br = DYN_BRANCH_SHORTENING;
  } else {
    double c = -(SLOPE_K * KV / (d * (KV + 1.0))) * (fV - A);
    double b = -(fV / d - FMAX * A / d - SLOPE_K * KV / (KV + 1.0));
    v = (-b + sqrt(b * b - 4.0 * c)) / 2.0;
    br = DYN_BRANCH_LENGTHENING;
  }
  if (branch) *branch = br;
  return v;
}

/* Forward law inverted above (derived here by expanding the quadratics; not in the sources):
 *   v~ <= -1:      F~_V = d v~
 *   -1 < v~ < 0:   F~_V = A (1 + v~) / (1 - v~ / kv) + d v~        (Hill hyperbola + damping)
 *   v~ >= 0:       F~_V = A (f_max v~ + s) / (v~ + s) + d v~,  s = s_k kv / (kv + 1).
 * Check: the middle line times (1 - v~/kv) gives v~^2 + b v~ + c = 0 with the b, c of the
 * shortening branch; the last one times (v~ + s) gives those of the lengthening branch. */
double dyn_muscle_simm4_fv_forward(double v, double A, double d) {
  if (v <= -1.0) return d * v;
  if (v < 0.0) return A * (1.0 + v) / (1.0 - v / KV) + d * v;
  double s = SLOPE_K * KV / (KV + 1.0);
  return A * (FMAX * v + s) / (v + s) + d * v;
}

double dyn_muscle_simm4_derivs(const dyn_muscle_params *p, double e, double a, double lm,
                               double lmt, double vmt, double *adot, double *lmdot,
                               dyn_muscle_out *out) {
  const double L0 = p->L0_m, Ls = p->Ls_m, tau = p->timescale_s;

  /* item 1: activation */
  double da = dyn_muscle_simm4_activation_deriv(e, a, p->c1, p->c2, tau);

  /* item 2: geometry. l~ = lm / L0, alpha = asin(sin(alpha0) / l~),
   * lt = lmt - lm cos(alpha), strain = (lt - Ls) / Ls */
  double ln = lm / L0;
  double alpha = dyn_muscle_pennation(ln, p->alpha0_rad);
  double ca = cos(alpha);
  if (alpha >= 0.5 * M_PI) ca = 0.0; /* cos(pi/2) is 6e-17 in floating point */
  double lt = lmt - lm * ca;
  double strain = (lt - Ls) / Ls;

  /* item 3: normalised forces */
  double fT = dyn_muscle_simm4_tendon(p->tendon, strain);
  double fP = dyn_muscle_simm4_passive(ln);
  double fA = dyn_muscle_simm4_active(p->active, ln);

  /* items 4-5: normalised fibre velocity v~ (L0 per timescale) */
  double fV = 0.0, v;
  int branch;
  if (fabs(ca) <= DYN_MUSCLE_ERROR_LIMIT) {
    /* item 5: in normalised units v~ = vm tau / L0 */
    v = dyn_muscle_penn90_velocity(p, lmt, vmt, fT, &branch) * tau / L0;
  } else {
    /* item 4: F~_V = F~_T / cos(alpha) - F~_P, A = a F~_A */
    fV = fT / ca - fP;
    v = dyn_muscle_simm4_fv_inverse(fV, a * fA, p->damping, &branch);
  }
  /* item 4: dlm/dt = v~ L0 / tau */
  double vm = v * L0 / tau;

  /* item 6: output force F~_T F0 clamped >= 0 */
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
    out->fA = fA;
    out->fP = fP;
    out->fV = fV;
    out->vm_norm = v;
    out->vm_mps = vm;
    out->F_N = F;
    out->branch = branch;
  }
  return F;
}
