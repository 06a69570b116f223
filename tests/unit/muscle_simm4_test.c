/* muscle_simm4_test.c -- unit tests of src/muscle/simm4.c and muscle.c (SIMM model 4,
 * docs/model.md#muscle-model-4): each formula against values worked out by hand from those
 * equations. */
#include <math.h>

#include "check.h"
#include "common/dyn_internal.h"
#include "muscle/muscle.h"
#include "unit/muscle_test_curves.h"

/* Values below are computed by hand with ~1e-15 relative round-off; 1e-12 absolute/relative
 * leaves three orders of magnitude for libm differences. */
#define TIGHT 1e-12

static void test_activation(void) {
  const double c1 = 7.667, c2 = 1.459854, tau = 0.1;
  /* e >= a: (e - a)(c1 e + c2)/tau = 0.8 * 9.126854 / 0.1 = 73.014832 */
  CHECK_NEAR(dyn_muscle_simm4_activation_deriv(1.0, 0.2, c1, c2, tau), 73.014832, TIGHT, TIGHT);
  /* e < a: (e - a) c2 / tau = -0.2 * 1.459854 / 0.1 = -2.919708 */
  CHECK_NEAR(dyn_muscle_simm4_activation_deriv(0.3, 0.5, c1, c2, tau), -2.919708, TIGHT, TIGHT);
  /* e == a takes the rise branch and gives exactly 0 */
  CHECK(dyn_muscle_simm4_activation_deriv(0.4, 0.4, c1, c2, tau) == 0.0);
  /* docs/model.md#muscle-model-4 item 1: the S1 comment "c1 = 6.25, c2 = 2.0833, tau = 0.1 give 12
   * ms and 48 ms": rise time constant tau/(c1 + c2) = 0.1/8.3333 = 0.012 s, decay tau/c2 = 0.048 s.
   * Check the rates at a = 0, e = 1 (1/0.012 = 83.333) and a = 1, e = 0 (-1/0.048 = -20.8).
   * Tolerance 1e-3 relative: the comment's numbers have 4-5 digits. */
  CHECK_NEAR(dyn_muscle_simm4_activation_deriv(1.0, 0.0, 6.25, 2.0833, 0.1), 1.0 / 0.012, 0.0,
             1e-3);
  CHECK_NEAR(dyn_muscle_simm4_activation_deriv(0.0, 1.0, 6.25, 2.0833, 0.1), -1.0 / 0.048, 0.0,
             1e-3);
}

static void test_pennation(void) {
  const double a30 = M_PI / 6.0;
  /* at l~ = 1 the pennation is alpha0 */
  CHECK_NEAR(dyn_muscle_pennation(1.0, a30), a30, TIGHT, 0.0);
  /* l~ = 2: sin(alpha) = 0.5/2 = 0.25 */
  CHECK_NEAR(dyn_muscle_pennation(2.0, a30), asin(0.25), TIGHT, 0.0);
  /* l~ <= sin(alpha0) = 0.5: 90 deg (ratio >= 1). (l~ = 0.5 itself is not tested: sin(pi/6)
   * rounds to 0.49999999999999994, so the ratio is just below 1.) */
  CHECK(dyn_muscle_pennation(sin(a30), a30) == 0.5 * M_PI);
  CHECK(dyn_muscle_pennation(0.49, a30) == 0.5 * M_PI);
  CHECK(dyn_muscle_pennation(0.3, a30) == 0.5 * M_PI);
  CHECK(dyn_muscle_pennation(-1.0, a30) == 0.5 * M_PI);
  /* alpha0 = 0: always 0 */
  CHECK(dyn_muscle_pennation(0.7, 0.0) == 0.0);
  CHECK(dyn_muscle_pennation(0.0, 0.0) == 0.0);
  /* constant thickness: l~ sin(alpha) = sin(alpha0) for l~ = 1.3 */
  CHECK_NEAR(1.3 * sin(dyn_muscle_pennation(1.3, a30)), 0.5, TIGHT, 0.0);
}

static void test_passive(void) {
  /* e^{8(l~-1)}/e^4: 1 at l~ = 1.5, e^-4 at 1, e^-2 at 1.25 */
  CHECK_NEAR(dyn_muscle_simm4_passive(1.5), 1.0, TIGHT, TIGHT);
  CHECK_NEAR(dyn_muscle_simm4_passive(1.0), 0.018315638888734179, TIGHT, TIGHT);
  CHECK_NEAR(dyn_muscle_simm4_passive(1.25), exp(-2.0), TIGHT, TIGHT);
}

static void test_curves(const mtc_curves *c) {
  /* negative strain gives 0 whatever the curve says (the linear test curve is -0.3 there) */
  const double lin[] = {-1.0, -30.0, 1.0, 30.0};
  dyn_function t = mtc_make(DYN_FUNC_LINEAR, lin, 2);
  CHECK(dyn_muscle_simm4_tendon(&t, -0.01) == 0.0);
  CHECK_NEAR(dyn_muscle_simm4_tendon(&t, 0.02), 0.6, TIGHT, TIGHT);
  /* the SIMM tendon spline passes through its knots: 0.0652 at strain 0.00581, 0.227 at
   * 0.0123 (knots reproduce up to round-off of the FMM solve, 1e-12) */
  CHECK_NEAR(dyn_muscle_simm4_tendon(&c->tendon, 0.00581), 0.0652, TIGHT, 0.0);
  CHECK_NEAR(dyn_muscle_simm4_tendon(&c->tendon, 0.0123), 0.227, TIGHT, 0.0);
  /* active: knot value 0.993333 at l~ = 1.045 */
  CHECK_NEAR(dyn_muscle_simm4_active(&c->active, 1.045), 0.993333, TIGHT, 0.0);
  /* active clamp >= 0: a line through (0,-1), (1,1) is -0.5 at 0.25 -> 0 */
  const double neg[] = {0.0, -1.0, 1.0, 1.0};
  dyn_function a = mtc_make(DYN_FUNC_LINEAR, neg, 2);
  CHECK(dyn_muscle_simm4_active(&a, 0.25) == 0.0);
  CHECK_NEAR(dyn_muscle_simm4_active(&a, 0.75), 0.5, TIGHT, 0.0);
  dyn_function_free(&t);
  dyn_function_free(&a);
}

static void test_fv_inverse(void) {
  int br = -1;
  /* damping branch F < -d: v = F/d = -0.5/0.1 = -5 */
  CHECK_NEAR(dyn_muscle_simm4_fv_inverse(-0.5, 0.8, 0.1, &br), -5.0, TIGHT, TIGHT);
  CHECK(br == DYN_BRANCH_DAMPING);
  /* shortening branch with A = 0, d = 0.1, F = -0.05 (hand): c = 0.15(-0.05)/0.1 = -0.075,
   * b = -0.15(-0.05/0.15 + 0.1)/0.1 = 0.35, sqrt(b^2 - 4c) = sqrt(0.4225) = 0.65,
   * v = (-0.35 - 0.65)/2 = -0.5 (= F/d: with no activation only damping remains) */
  CHECK_NEAR(dyn_muscle_simm4_fv_inverse(-0.05, 0.0, 0.1, &br), -0.5, TIGHT, TIGHT);
  CHECK(br == DYN_BRANCH_SHORTENING);
  /* shortening with A = 0.8, d = 0.1 at F = 0.8*0.5/(1 + 0.5/0.15) - 0.05 = 0.4/(13/3) - 0.05
   * = 1.2/13 - 0.05 (hand, Hill + damping at v = -0.5): v = -0.5 */
  CHECK_NEAR(dyn_muscle_simm4_fv_inverse(1.2 / 13.0 - 0.05, 0.8, 0.1, &br), -0.5, TIGHT, TIGHT);
  CHECK(br == DYN_BRANCH_SHORTENING);
  /* lengthening, A = 1, d = 0.1 at v = 1 (hand): s = 0.13*0.15/1.15 = 0.0195/1.15,
   * F = (1.4 + s)/(1 + s) + 0.1 */
  double s = 0.0195 / 1.15;
  CHECK_NEAR(dyn_muscle_simm4_fv_inverse((1.4 + s) / (1.0 + s) + 0.1, 1.0, 0.1, &br), 1.0, TIGHT,
             TIGHT);
  CHECK(br == DYN_BRANCH_LENGTHENING);
  /* v = 0 exactly at F = A (c = 0 in both quadratics) */
  CHECK_NEAR(dyn_muscle_simm4_fv_inverse(0.7, 0.7, 0.1, &br), 0.0, 1e-15, 0.0);
  CHECK(br == DYN_BRANCH_LENGTHENING);
  /* round trip inverse(forward(v)) = v over all branches, several A and d; 1e-10: the
   * quadratic formula loses up to ~1e-12 relative when b^2 >> 4c */
  const double As[] = {0.0, 0.05, 0.5, 1.0};
  const double ds[] = {0.05, 0.1, 0.5};
  for (int i = 0; i < 4; i++) {
    for (int j = 0; j < 3; j++) {
      for (double v = -3.0; v <= 3.0; v += 0.0625) {
        double F = dyn_muscle_simm4_fv_forward(v, As[i], ds[j]);
        CHECK_NEAR(dyn_muscle_simm4_fv_inverse(F, As[i], ds[j], NULL), v, 1e-10, 1e-10);
      }
    }
  }
}

/* derivs with hand-checkable curves: active parabola 1 - 4(l~-1)^2 (FMM through 3 points is
 * that parabola, docs/formats.md#function-evaluation), linear tendon fT = 40 strain */
static void test_derivs(void) {
  const double par[] = {0.5, 0.0, 1.0, 1.0, 1.5, 0.0};
  const double lin[] = {0.0, 0.0, 1.0, 40.0};
  dyn_function act = mtc_make(DYN_FUNC_NATURAL_CUBIC, par, 3);
  dyn_function ten = mtc_make(DYN_FUNC_LINEAR, lin, 2);
  CHECK_NEAR(dyn_function_eval(&act, 1.25, NULL, NULL), 0.75, TIGHT, 0.0);
  dyn_muscle_params p = dyn_muscle_params_default(DYN_MUSCLE_SIMM4);
  p.F0_N = 1000.0;
  p.L0_m = 0.1;
  p.Ls_m = 0.2;
  p.alpha0_rad = M_PI / 6.0;
  p.tendon = &ten;
  p.active = &act;
  CHECK_STATUS(dyn_muscle_params_check(&p, "m", NULL), DYN_OK);

  /* lm = 1.25 L0: sin(alpha) = 0.5/1.25 = 0.4, cos = sqrt(0.84); lmt = 0.33:
   * lt = 0.33 - 0.125 sqrt(0.84), strain = (lt - 0.2)/0.2, fT = 40 strain,
   * fP = e^{8*0.25 - 4} = e^-2, fA = 0.75, F_V = fT/cos - fP, A = a fA */
  double ca = sqrt(0.84), lt = 0.33 - 0.125 * ca, strain = (lt - 0.2) / 0.2;
  double fT = 40.0 * strain, fV = fT / ca - exp(-2.0);
  double e = 0.6, a = 0.3, adot, lmdot;
  dyn_muscle_out o;
  double F = dyn_muscle_derivs(&p, e, a, 0.125, 0.33, 0.0, &adot, &lmdot, &o);
  CHECK_NEAR(o.lm_norm, 1.25, TIGHT, 0.0);
  CHECK_NEAR(o.cos_alpha, ca, TIGHT, 0.0);
  CHECK_NEAR(o.lt_m, lt, TIGHT, 0.0);
  CHECK_NEAR(o.strain, strain, TIGHT, 0.0);
  CHECK_NEAR(o.fT, fT, 1e-11, 0.0);
  CHECK_NEAR(o.fP, exp(-2.0), TIGHT, TIGHT);
  CHECK_NEAR(o.fA, 0.75, TIGHT, 0.0);
  CHECK_NEAR(o.fV, fV, 1e-11, 0.0);
  CHECK_NEAR(F, fT * 1000.0, 1e-8, 0.0);
  CHECK_NEAR(adot, (e - a) * (7.667 * e + 1.459854) / 0.1, TIGHT, TIGHT);
  /* lmdot = v~ L0/tau with v~ = inverse FV (tested above) */
  double v = dyn_muscle_simm4_fv_inverse(fV, a * 0.75, 0.1, NULL);
  CHECK_NEAR(lmdot, v * 0.1 / 0.1, 1e-11, 1e-11);
  CHECK_NEAR(o.vm_mps, lmdot, 0.0, 0.0);
  CHECK(o.branch == DYN_BRANCH_LENGTHENING || o.branch == DYN_BRANCH_SHORTENING);

  /* compressed tendon: force clamped to 0 (and fT = 0 for negative strain) */
  F = dyn_muscle_derivs(&p, 0.0, 0.0, 0.1, 0.25, 0.0, NULL, &lmdot, &o);
  CHECK(F == 0.0 && o.fT == 0.0);
  CHECK(lmdot < 0.0); /* only the passive force acts: the fibre shortens */

  /* near 90 deg, tendon slack (lmt = 0.15 < Ls): lmdot = 0 */
  F = dyn_muscle_derivs(&p, 1.0, 1.0, 0.04, 0.15, 0.3, NULL, &lmdot, &o);
  CHECK(o.branch == DYN_BRANCH_PENN90_ZERO);
  CHECK(lmdot == 0.0 && F == 0.0);
  /* near 90 deg, tendon pulling (lmt = 0.32, lm = 0.04 < w = 0.05 so lt = 0.32): stiff-tendon
   * estimate h = 0.32 - 0.2 = 0.12, new lm = sqrt(0.12^2 + 0.05^2) = 0.13,
   * cos(alpha) = 0.12/0.13 = 12/13, lmdot = vmt 12/13 */
  F = dyn_muscle_derivs(&p, 1.0, 1.0, 0.04, 0.32, 0.3, NULL, &lmdot, &o);
  CHECK(o.branch == DYN_BRANCH_PENN90_STIFF);
  CHECK_NEAR(lmdot, 0.3 * 12.0 / 13.0, TIGHT, TIGHT);
  CHECK_NEAR(F, 40.0 * 0.6 * 1000.0, 1e-8, TIGHT);
  dyn_function_free(&act);
  dyn_function_free(&ten);
}

static void test_params_check(const mtc_curves *c) {
  dyn_error err;
  dyn_muscle_params p = mtc_params(DYN_MUSCLE_SIMM4, &MTC_MUSCLES[0], c);
  CHECK_STATUS(dyn_muscle_params_check(&p, "rect_fem", &err), DYN_OK);
  dyn_muscle_params q = p;
  q.L0_m = 0.0;
  CHECK_STATUS(dyn_muscle_params_check(&q, "rect_fem", &err), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(err.message, "rect_fem");
  CHECK_STR_CONTAINS(err.message, "optimal_fiber_length");
  q = p;
  q.damping = 0.0;
  CHECK_STATUS(dyn_muscle_params_check(&q, "rect_fem", &err), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(err.message, "damping");
  q = p;
  q.alpha0_rad = M_PI / 2.0;
  CHECK_STATUS(dyn_muscle_params_check(&q, "rect_fem", &err), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(err.message, "found 90 deg");
  q = p;
  q.tendon = NULL;
  CHECK_STATUS(dyn_muscle_params_check(&q, "rect_fem", &err), DYN_ERR_MISSING);
  CHECK_STR_CONTAINS(err.message, "tendon force-length");
  q = p;
  q.eq_file_passive = 1;
  q.passive = NULL;
  CHECK_STATUS(dyn_muscle_params_check(&q, "rect_fem", &err), DYN_ERR_MISSING);
  q = p;
  q.law = (dyn_muscle_law)7;
  CHECK_STATUS(dyn_muscle_params_check(&q, "rect_fem", &err), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(err.message, "found 7");
  q = p;
  q.Ls_m = NAN;
  CHECK_STATUS(dyn_muscle_params_check(&q, NULL, &err), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(err.message, "tendon_slack_length");
}

int main(void) {
  mtc_curves c = mtc_simm_curves();
  test_activation();
  test_pennation();
  test_passive();
  test_curves(&c);
  test_fv_inverse();
  test_derivs();
  test_params_check(&c);
  mtc_free_curves(&c);
  return check_summary();
}
