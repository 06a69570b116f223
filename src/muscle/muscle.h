/* muscle.h -- muscle mathematics of the C core: SIMM/Pipeline muscle model 4 (= the lab's
 * model 8, docs/formats.md#onset-offset-and-level) and Thelen 2003. Pure functions: no allocation,
 * no globals, no printing. Cross-file internal header (never installed, STYLE N5); used by the
 * Simbody force element.
 *
 * Units: SI in and out (m, m/s, s, N, rad). Normalised quantities are marked "~" in comments:
 *   l~  = lm / L0            normalised fibre length, dimensionless
 *   F~  = F / F0             normalised force, dimensionless
 *   v~  (model 4)            fibre velocity in L0 per timescale: vm = v~ * L0 / timescale
 *   vN  (Thelen)             fibre velocity in vmax: vm = vN * vmax * L0
 * Sources: docs/formats.md and docs/model.md; muscle-law constants: docs/muscle-laws.md.
 *
 * Thread safety: every function is reentrant; params are read only.
 */
#ifndef DYN_MUSCLE_H
#define DYN_MUSCLE_H

#include "dynsim.h"
#include "dynsim_io.h"

#ifdef __cplusplus
extern "C" {
#endif

#ifndef M_PI /* C99 without POSIX extensions does not define it */
#define M_PI 3.14159265358979323846
#endif

/* cos(alpha) and F~_T count as zero below this in the near-90-degree branch (SIMM
 * EQUAL_WITHIN_ERROR; the value 1e-10 is OpenSim's ERROR_LIMIT, S2's own value is not stored) */
#define DYN_MUSCLE_ERROR_LIMIT 1e-10

/* Which equations a muscle uses: dyn_muscle_law (DYN_MUSCLE_SIMM4, DYN_MUSCLE_THELEN2003) is
 * public, in c_api/dynsim_model.h. */

/* 1 for both Thelen 2003 constant sets (the equations are the same) */
#define DYN_MUSCLE_IS_THELEN(law) \
  ((law) == DYN_MUSCLE_THELEN2003 || (law) == DYN_MUSCLE_THELEN2003_GAIT2392)

/* Thelen 2003 constants; the defaults of each set and their sources are in
 * dyn_muscle_params_default and docs/muscle-laws.md (values in brackets: thelen2003 /
 * thelen2003-gait2392). All dimensionless unless a unit is given. */
typedef struct dyn_thelen_params {
  double tendon_strain_F0;  /* FmaxTendonStrain: tendon strain at F0 (0.04 / 0.033) */
  double muscle_strain_F0;  /* FmaxMuscleStrain: passive fibre strain at F0 (0.6 / 0.6) */
  double k_active;          /* KshapeActive: Gaussian width of active FL (0.45 / 0.5) */
  double k_passive;         /* KshapePassive: exponential shape of passive FL (5 / 4) */
  double Af;                /* force-velocity shape factor (0.25 / 0.3) */
  double Flen;              /* max normalised eccentric force (1.4 / 1.8), > 1 */
  double tau_act_s;         /* activation time constant, s (0.015 / 0.01) */
  double tau_deact_s;       /* deactivation time constant, s (0.05 / 0.04) */
  double a_min;             /* activation floor inside the inverse force-velocity law (0.01,
                               OpenSim Thelen2003Muscle minimum_activation); the activation
                               state itself is not clamped here */
  double fv_extrap;         /* linear extrapolation of the inverse FV above
                               fv_extrap * Flen * a * fL (0.95, OpenSim
                               fv_linear_extrap_threshold) */
} dyn_thelen_params;

/* Per-muscle parameters. Immutable while simulating; curves are borrowed (not owned). */
typedef struct dyn_muscle_params {
  dyn_muscle_law law;
  double F0_N;           /* max isometric force, N, > 0 */
  double L0_m;           /* optimal fibre length, m, > 0 */
  double Ls_m;           /* tendon slack length, m, > 0 */
  double alpha0_rad;     /* pennation at optimal length, rad, in [0, pi/2) */
  double vmax_L0_per_s;  /* Thelen: max contraction velocity, L0/s (10); unused by model 4 */
  /* model 4 (docs/model.md#muscle-model-4) */
  double timescale_s;    /* `timescale`, s (0.1) */
  double c1, c2;         /* `activation1`, `activation2`, dimensionless (7.667, 1.459854) */
  double damping;        /* `damping` d, dimensionless, > 0 (0.1) */
  const dyn_function *tendon;  /* model 4: F~_T(strain); Nullable for Thelen */
  const dyn_function *active;  /* model 4: F~_A(l~); Nullable for Thelen */
  const dyn_function *passive; /* file passive curve F~_P(l~): NOT used by the model-4 dynamics;
                                  only by the equilibrium when eq_file_passive = 1. Nullable */
  const dyn_function *fv;      /* file force-velocity curve: unused by model 4
                                  (docs/model.md#muscle-model-4 item 3) and by Thelen; kept for
                                  reporting. Nullable */
  int eq_file_passive;   /* model 4 equilibrium: 0 (default) use the dynamics' passive law
                            e^{8(l~-1)}/e^4 so the initial state is a zero-velocity equilibrium
                            of the dynamics; 1 use the file passive curve as the Pipeline's
                            inits.c does (docs/model.md#muscle-model-4 item 7; then lmdot(0) != 0 in
                            general) */
  double lm_min_norm;    /* lower end of the equilibrium search, in L0 (0.01): the fibre is never
                            placed shorter than max(L0 sin(alpha0), lm_min_norm * L0) */
  dyn_thelen_params thelen;
} dyn_muscle_params;

/* Everything computed on the way to the derivatives, for reporting. */
typedef struct dyn_muscle_out {
  double lm_norm;     /* l~ = lm / L0 */
  double alpha_rad;   /* pennation, rad */
  double cos_alpha;   /* cos(alpha) */
  double lt_m;        /* tendon length lmt - lm cos(alpha), m */
  double strain;      /* tendon strain (lt - Ls) / Ls, dimensionless */
  double fT;          /* F~_T normalised tendon force (before the >= 0 clamp of the output) */
  double fA;          /* active force-length factor (>= 0) */
  double fP;          /* passive fibre force F~_P */
  double fV;          /* velocity-dependent fibre force F~_V = F~_T / cos(alpha) - F~_P
                         (0 in the near-90-degree branches, where it is undefined) */
  double vm_norm;     /* v~ (model 4, L0/timescale) or vN (Thelen, vmax L0) */
  double vm_mps;      /* fibre velocity dlm/dt, m/s */
  double F_N;         /* tendon force F~_T F0 clamped >= 0, N */
  int branch;         /* dyn_muscle_branch that produced vm */
} dyn_muscle_out;

/* Which part of the inverse force-velocity law produced the fibre velocity. */
typedef enum dyn_muscle_branch {
  DYN_BRANCH_DAMPING = 0,     /* model 4: F~_V < -d, v~ = F~_V / d; Thelen: F <= 0 extrapolation */
  DYN_BRANCH_SHORTENING = 1,  /* concentric branch */
  DYN_BRANCH_LENGTHENING = 2, /* eccentric branch */
  DYN_BRANCH_EXTRAP = 3,      /* Thelen: linear extrapolation above fv_extrap Flen a fL */
  DYN_BRANCH_PENN90_ZERO = 4, /* cos(alpha) ~ 0 and F~_T ~ 0: vm = 0 */
  DYN_BRANCH_PENN90_STIFF = 5 /* cos(alpha) ~ 0, tendon pulling: stiff-tendon estimate */
} dyn_muscle_branch;

/* Defaults: model 4 constants of docs/formats.md#msl-muscle-keywords (timescale 0.1, activation1
 * 7.667, activation2 1.459854, damping 0.1, vmax 10) and Thelen constants of
 * docs/leg-data.md#thelen-2003-parameters; F0, L0, Ls, alpha0 and the curves are zero/NULL and must
 * be set. */
dyn_muscle_params dyn_muscle_params_default(dyn_muscle_law law);

/* Validate p (finite, positive where required, curves present for model 4). `name` is the
 * muscle name used in the message (Nullable). Returns DYN_OK or DYN_ERR_VALUE (number out of
 * range) / DYN_ERR_MISSING (a required curve is NULL), with err (Nullable) filled. */
dyn_status dyn_muscle_params_check(const dyn_muscle_params *p, const char *name, dyn_error *err);

/* ---- shared geometry (muscle.c) ---------------------------------------------------------- */

/* Pennation with constant fibre thickness (docs/model.md#muscle-model-4 item 2): alpha =
 * asin(sin(alpha0) / l~); 0 when sin(alpha0) <= 0, pi/2 when l~ <= sin(alpha0). rad. */
double dyn_muscle_pennation(double lm_norm, double alpha0_rad);

/* Fibre velocity (m/s) when the fibre is perpendicular to the tendon (cos(alpha) ~ 0,
 * docs/model.md#muscle-model-4 item 5), shared by both laws: 0 with a slack tendon (|fT| <=
 * DYN_MUSCLE_ERROR_LIMIT), else the stiff-tendon estimate. Sets *branch to DYN_BRANCH_PENN90_ZERO
 * or _STIFF. */
double dyn_muscle_penn90_velocity(const dyn_muscle_params *p, double lmt, double vmt, double fT,
                                  int *branch);

/* State derivatives of one muscle (dispatch on p->law).
 * In: e excitation [0, 1]; a activation; lm fibre length, m (> 0); lmt musculotendon length, m;
 * vmt musculotendon lengthening speed, m/s (only used by the near-90-degree branch).
 * Out: *adot 1/s, *lmdot m/s (both Nullable), out (Nullable).
 * Returns the tendon force in N, clamped >= 0 (docs/model.md#muscle-model-4 item 6). */
double dyn_muscle_derivs(const dyn_muscle_params *p, double e, double a, double lm, double lmt,
                         double vmt, double *adot, double *lmdot, dyn_muscle_out *out);

/* ---- SIMM model 4 pieces (simm4.c), docs/model.md#muscle-model-4 ----------------------------- */

/* da/dt, 1/s (docs/model.md#muscle-model-4 item 1). */
double dyn_muscle_simm4_activation_deriv(double e, double a, double c1, double c2, double tau_s);
/* Passive fibre force e^{8(l~-1)} / e^4, dimensionless (docs/model.md#muscle-model-4 item 3). */
double dyn_muscle_simm4_passive(double lm_norm);
/* Normalised tendon force from the tendon curve, 0 for negative strain
 * (docs/model.md#muscle-model-4 item 3). */
double dyn_muscle_simm4_tendon(const dyn_function *tendon, double strain);
/* Active force-length factor from the curve, clamped >= 0 (docs/model.md#muscle-model-4 item 3). */
double dyn_muscle_simm4_active(const dyn_function *active, double lm_norm);
/* Inverse force-velocity with damping: v~ from F~_V, A = a F~_A, d (docs/model.md#muscle-model-4
 * item 4). branch (Nullable) receives DYN_BRANCH_DAMPING / _SHORTENING / _LENGTHENING. */
double dyn_muscle_simm4_fv_inverse(double fV, double A, double d, int *branch);
/* The forward law it inverts (derived in simm4.c): F~_V(v~), for tests and reporting. */
double dyn_muscle_simm4_fv_forward(double v, double A, double d);
double dyn_muscle_simm4_derivs(const dyn_muscle_params *p, double e, double a, double lm,
                               double lmt, double vmt, double *adot, double *lmdot,
                               dyn_muscle_out *out);

/* ---- Thelen 2003 pieces (thelen2003.c), docs/leg-data.md#thelen-2003-parameters -------------- */

/* da/dt, 1/s, first-order with activation-dependent time constant. */
double dyn_thelen_activation_deriv(const dyn_thelen_params *t, double e, double a);
/* Active force-length exp(-(l~-1)^2 / k_active). */
double dyn_thelen_active_fl(const dyn_thelen_params *t, double lm_norm);
/* Passive force-length (exp(k_passive (l~-1) / e0M) - 1) / (exp(k_passive) - 1) for l~ > 1,
 * 0 otherwise. */
double dyn_thelen_passive_fl(const dyn_thelen_params *t, double lm_norm);
/* Tendon force-length (exponential toe, then linear), 0 for strain <= 0. */
double dyn_thelen_tendon_fl(const dyn_thelen_params *t, double strain);
/* Strain at the end of the toe region, e_toe = 99 e0 e^3 / (166 e^3 - 67). */
double dyn_thelen_toe_strain(const dyn_thelen_params *t);
/* Inverse force-velocity: vN (units of vmax L0) from the normalised velocity-dependent fibre
 * force F = a fL fV, activation a (floored at a_min) and fL. branch Nullable. */
double dyn_thelen_fv_inverse(const dyn_thelen_params *t, double a, double fl, double F,
                             int *branch);
double dyn_thelen_derivs(const dyn_muscle_params *p, double e, double a, double lm, double lmt,
                         double vmt, double *adot, double *lmdot, dyn_muscle_out *out);

/* ---- static equilibrium for the initial fibre length (equilibrium.c) ----------------------- */

typedef enum dyn_muscle_eq_kind {
  DYN_EQ_TAUT = 0,   /* root found: tendon force = fibre force cos(alpha) at zero velocity */
  DYN_EQ_SLACK = 1,  /* lmt too short for a taut tendon even with the fibre at its floor:
                        lm = floor length, tendon force 0 (no equilibrium exists) */
  DYN_EQ_FLOOR = 2   /* tendon taut at the floor but weaker than the fibre there: no root
                        above the floor; lm = floor length (rigid-tendon limit) */
} dyn_muscle_eq_kind;

typedef struct dyn_muscle_eq_info {
  dyn_muscle_eq_kind kind;
  int iterations;      /* residual evaluations in the root finder */
  double residual_N;   /* F_T - (a fA + fP) F0 cos(alpha) at the returned lm, N */
  double F_N;          /* tendon force at the returned lm, N (>= 0) */
  double lm_lo_m, lm_hi_m; /* the bracket searched, m */
} dyn_muscle_eq_info;

/* Fibre length at which the muscle is in static equilibrium (fibre velocity 0) for a given
 * musculotendon length lmt (m) and activation a in [0, 1]:
 *   F~_T(lmt - lm cos(alpha)) = (a' F~_A(l~) + F~_P(l~)) cos(alpha)
 * (a' = a for model 4, max(a, a_min) for Thelen). A bracketing root finder (Illinois regula
 * falsi with bisection safeguard) on lm in [max(L0 sin(alpha0), lm_min_norm L0), fibre length at
 * which the tendon is just slack]; see equilibrium.c for why a root exists there.
 * Out: *lm_out, m; info (Nullable). Returns DYN_OK (also for DYN_EQ_SLACK/FLOOR, which are
 * reported in info->kind), DYN_ERR_VALUE for a non-finite lmt or a outside [0, 1] or invalid
 * params, DYN_ERR_INTERNAL if the iteration limit is hit (a bug). err Nullable. */
dyn_status dyn_muscle_calc_equilibrium(const dyn_muscle_params *p, double lmt, double a,
                                       double *lm_out, dyn_muscle_eq_info *info, dyn_error *err);

/* The normalised equilibrium residual F~_T - (a' F~_A + F~_P) cos(alpha) at fibre length lm
 * (m); the quantity dyn_muscle_calc_equilibrium drives to zero. */
double dyn_muscle_eq_residual(const dyn_muscle_params *p, double lmt, double a, double lm);

#ifdef __cplusplus
}
#endif

#endif /* DYN_MUSCLE_H */
