/* muscle_thelen_test.c -- unit tests of src/muscle/thelen2003.c against values worked out by
 * hand from the Thelen 2003 equations of docs/leg-data.md#thelen-2003-parameters,
 * docs/leg-data.md#activation-dynamics with its parameters (FmaxTendonStrain 0.033,
 * FmaxMuscleStrain 0.6, KshapeActive 0.5, KshapePassive 4, Af 0.3, Flen 1.8, tau_act 0.01 s,
 * tau_deact 0.04 s: the thelen2003-gait2392 set). */
#include <math.h>

#include "check.h"
#include "muscle/muscle.h"
#include "unit/muscle_test_curves.h"

/* closed forms evaluated with ~1e-15 relative round-off; 1e-12 leaves margin for libm */
#define TIGHT 1e-12

static void test_activation(const dyn_thelen_params *t) {
  /* e = 1, a = 0: tau = 0.01 * 0.5 = 0.005 s, da/dt = 1/0.005 = 200 */
  CHECK_NEAR(dyn_thelen_activation_deriv(t, 1.0, 0.0), 200.0, TIGHT, TIGHT);
  /* e = 0, a = 1: tau = 0.04 / 2 = 0.02 s, da/dt = -1/0.02 = -50 */
  CHECK_NEAR(dyn_thelen_activation_deriv(t, 0.0, 1.0), -50.0, TIGHT, TIGHT);
  /* e = 0.8, a = 0.4: tau = 0.01 * 1.1 = 0.011, da/dt = 0.4/0.011 */
  CHECK_NEAR(dyn_thelen_activation_deriv(t, 0.8, 0.4), 0.4 / 0.011, TIGHT, TIGHT);
  /* e = a: 0 */
  CHECK(dyn_thelen_activation_deriv(t, 0.5, 0.5) == 0.0);
}

static void test_force_length(const dyn_thelen_params *t) {
  /* active Gaussian: 1 at l~ = 1, e^-1 at l~ = 1 +- sqrt(0.5) */
  CHECK_NEAR(dyn_thelen_active_fl(t, 1.0), 1.0, TIGHT, 0.0);
  CHECK_NEAR(dyn_thelen_active_fl(t, 1.0 + sqrt(0.5)), exp(-1.0), TIGHT, 0.0);
  CHECK_NEAR(dyn_thelen_active_fl(t, 1.0 - sqrt(0.5)), exp(-1.0), TIGHT, 0.0);
  /* passive: 0 for l~ <= 1, 1 at l~ = 1 + e0M = 1.6, and at 1.3 (exponent 4*0.3/0.6 = 2):
   * (e^2 - 1)/(e^4 - 1) = 1/(e^2 + 1) */
  CHECK(dyn_thelen_passive_fl(t, 0.8) == 0.0);
  CHECK(dyn_thelen_passive_fl(t, 1.0) == 0.0);
  CHECK_NEAR(dyn_thelen_passive_fl(t, 1.6), 1.0, TIGHT, TIGHT);
  CHECK_NEAR(dyn_thelen_passive_fl(t, 1.3), 1.0 / (exp(2.0) + 1.0), TIGHT, TIGHT);
}

static void test_tendon(const dyn_thelen_params *t) {
  double e3 = exp(3.0);
  double etoe = 99.0 * 0.033 * e3 / (166.0 * e3 - 67.0);
  CHECK_NEAR(dyn_thelen_toe_strain(t), etoe, TIGHT, TIGHT);
  /* e_toe ~ 0.609 e0 (docs/leg-data.md#thelen-2003-parameters); 1e-3 relative: the reference gives
   * 3 digits */
  CHECK_NEAR(dyn_thelen_toe_strain(t) / 0.033, 0.609, 0.0, 1e-3);
  CHECK(dyn_thelen_tendon_fl(t, -0.01) == 0.0);
  CHECK(dyn_thelen_tendon_fl(t, 0.0) == 0.0);
  /* F_toe = 0.33 at e_toe, 1 at e0 (k_lin = 0.67/(e0 - e_toe)) */
  CHECK_NEAR(dyn_thelen_tendon_fl(t, etoe), 0.33, TIGHT, TIGHT);
  CHECK_NEAR(dyn_thelen_tendon_fl(t, 0.033), 1.0, TIGHT, TIGHT);
  /* half the toe: 0.33/(e^3 - 1) (e^1.5 - 1) */
  CHECK_NEAR(dyn_thelen_tendon_fl(t, 0.5 * etoe), 0.33 / (e3 - 1.0) * (exp(1.5) - 1.0), TIGHT,
             TIGHT);
  /* slope continuity at e_toe: one-sided differences with h = 1e-7 agree to 1e-5 relative
   * (each has truncation error ~ f'' h / 2 ~ 1e-5 of the slope on the toe side, 0 on the
   * linear side) */
  double h = 1e-7;
  double sl = (dyn_thelen_tendon_fl(t, etoe) - dyn_thelen_tendon_fl(t, etoe - h)) / h;
  double sr = (dyn_thelen_tendon_fl(t, etoe + h) - dyn_thelen_tendon_fl(t, etoe)) / h;
  CHECK_NEAR(sl, 0.67 / (0.033 - etoe), 0.0, 1e-5);
  CHECK_NEAR(sr, 0.67 / (0.033 - etoe), 0.0, 1e-5);
}

static void test_fv(const dyn_thelen_params *t) {
  int br;
  /* v = 0 where F = a fL (fV = 1): both branches give 0 */
  CHECK_NEAR(dyn_thelen_fv_inverse(t, 1.0, 1.0, 1.0, &br), 0.0, 1e-15, 0.0);
  CHECK_NEAR(dyn_thelen_fv_inverse(t, 0.5, 0.8, 0.4, NULL), 0.0, 1e-15, 0.0);
  /* F = 0 (isotonic zero load), a = 1, fL = 1: v = k(0 - 1)/1 = -1 (max shortening);
   * a = 0.5: k = 0.625, v = -0.625 */
  CHECK_NEAR(dyn_thelen_fv_inverse(t, 1.0, 1.0, 0.0, NULL), -1.0, TIGHT, TIGHT);
  CHECK_NEAR(dyn_thelen_fv_inverse(t, 0.5, 1.0, 0.0, NULL), -0.625, TIGHT, TIGHT);
  /* concentric, a = fL = 1, F = 0.5: b = 1 + 0.5/0.3 = 8/3, v = -0.5/(8/3) = -0.1875 */
  CHECK_NEAR(dyn_thelen_fv_inverse(t, 1.0, 1.0, 0.5, &br), -0.1875, TIGHT, TIGHT);
  CHECK(br == DYN_BRANCH_SHORTENING);
  /* eccentric, F = 1.4: b = (2 + 2/0.3)(1.8 - 1.4)/0.8 = (26/3)(0.5) = 13/3, v = 0.4/(13/3) */
  CHECK_NEAR(dyn_thelen_fv_inverse(t, 1.0, 1.0, 1.4, &br), 1.2 / 13.0, TIGHT, TIGHT);
  CHECK(br == DYN_BRANCH_LENGTHENING);
  /* below F = 0: linear with slope dv/dF(0) = k/afl (1 + 1/Af) = 13/3 (a = fL = 1) */
  CHECK_NEAR(dyn_thelen_fv_inverse(t, 1.0, 1.0, -0.3, &br), -1.0 - 0.3 * 13.0 / 3.0, TIGHT,
             TIGHT);
  CHECK(br == DYN_BRANCH_DAMPING);
  /* continuity (left/right limits agree to 1e-9) at F = 0, F = a fL and
   * F = 0.95 Flen a fL, for a few a and fL; steps of +-1e-12 afl move v by about
   * 2e-12 (0.25 + 0.75 a)(1 + 1/Af) < 1e-11 since the slope scales as 1/afl */
  const double as[] = {0.0, 0.01, 0.3, 1.0};
  const double fls[] = {0.05, 0.5, 1.0};
  for (int i = 0; i < 4; i++) {
    for (int j = 0; j < 3; j++) {
      double aa = as[i] > 0.01 ? as[i] : 0.01, afl = aa * fls[j];
      double pts[] = {0.0, afl, 0.95 * 1.8 * afl};
      for (int k = 0; k < 3; k++) {
        double d = 1e-12 * afl;
        CHECK_NEAR(dyn_thelen_fv_inverse(t, as[i], fls[j], pts[k] - d, NULL),
                   dyn_thelen_fv_inverse(t, as[i], fls[j], pts[k] + d, NULL), 1e-9, 0.0);
      }
    }
  }
  /* activation floor: a = 0 behaves as a = a_min */
  CHECK(dyn_thelen_fv_inverse(t, 0.0, 0.7, 0.002, NULL) ==
        dyn_thelen_fv_inverse(t, 0.01, 0.7, 0.002, NULL));
  /* above the extrapolation threshold the curve is linear: equal second differences */
  double F0 = 0.95 * 1.8, v1 = dyn_thelen_fv_inverse(t, 1.0, 1.0, F0 + 0.1, &br);
  double v2 = dyn_thelen_fv_inverse(t, 1.0, 1.0, F0 + 0.2, NULL);
  double v3 = dyn_thelen_fv_inverse(t, 1.0, 1.0, F0 + 0.3, NULL);
  CHECK(br == DYN_BRANCH_EXTRAP);
  CHECK_NEAR(v3 - 2.0 * v2 + v1, 0.0, 1e-12, 0.0);
  CHECK(v1 > 0.0 && v2 > v1);
}

static void test_derivs(void) {
  dyn_muscle_params p = dyn_muscle_params_default(DYN_MUSCLE_THELEN2003_GAIT2392);
  p.F0_N = 1000.0;
  p.L0_m = 0.1;
  p.Ls_m = 0.2;
  p.alpha0_rad = 0.0;
  CHECK_STATUS(dyn_muscle_params_check(&p, "t", NULL), DYN_OK);
  /* isometric at L0, alpha0 = 0, a = 1: fL = 1, fPE = 0, so fV = 1 needs fT = 1, i.e. strain
   * e0 = 0.033: lmt = L0 + Ls (1 + e0). Then F = F0 and lmdot = 0 (to round-off of the
   * tendon formula, 1e-12 relative -> v < 1e-11 m/s) */
  double adot, lmdot;
  dyn_muscle_out o;
  double F = dyn_muscle_derivs(&p, 1.0, 1.0, 0.1, 0.1 + 0.2 * 1.033, 0.0, &adot, &lmdot, &o);
  CHECK_NEAR(F, 1000.0, 1e-8, 0.0);
  CHECK_NEAR(lmdot, 0.0, 1e-10, 0.0);
  CHECK(adot == 0.0);
  CHECK_NEAR(o.fA, 1.0, TIGHT, 0.0);
  CHECK(o.fP == 0.0);
  /* fibre longer than equilibrium (tendon force lower): shortening; vm = vN vmax L0 */
  F = dyn_muscle_derivs(&p, 1.0, 1.0, 0.1, 0.1 + 0.2 * 1.02, 0.0, NULL, &lmdot, &o);
  CHECK(lmdot < 0.0);
  CHECK_NEAR(o.vm_mps, o.vm_norm * 10.0 * 0.1, 1e-15, 1e-14);
  double v = dyn_thelen_fv_inverse(&p.thelen, 1.0, 1.0, dyn_thelen_tendon_fl(&p.thelen, 0.02),
                                   NULL);
  CHECK_NEAR(o.vm_norm, v, TIGHT, TIGHT);

  /* Thelen parameter errors */
  dyn_error err;
  dyn_muscle_params q = p;
  q.thelen.Flen = 1.0;
  CHECK_STATUS(dyn_muscle_params_check(&q, "vasti", &err), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(err.message, "Flen > 1");
  q = p;
  q.thelen.tau_act_s = -1.0;
  CHECK_STATUS(dyn_muscle_params_check(&q, "vasti", &err), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(err.message, "activation time constant");
  q = p;
  q.vmax_L0_per_s = 0.0;
  CHECK_STATUS(dyn_muscle_params_check(&q, "vasti", &err), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(err.message, "max_contraction_velocity");
}

int main(void) {
  dyn_muscle_params p = dyn_muscle_params_default(DYN_MUSCLE_THELEN2003_GAIT2392);
  test_activation(&p.thelen);
  test_force_length(&p.thelen);
  test_tendon(&p.thelen);
  test_fv(&p.thelen);
  test_derivs();
  return check_summary();
}
