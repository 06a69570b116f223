/* muscle_thelen_sets_test.c -- the two Thelen 2003 constant sets (docs/muscle-laws.md) and
 * per-muscle constants from a muscle file's dynamic parameters.
 *
 * 1. Each set's defaults are the numbers docs/muscle-laws.md cites (typed here independently).
 * 2. At 20 states per set, the library's activation derivative, tendon force and fibre velocity
 *    equal an evaluation written here from Thelen 2003 (J. Biomech. Eng. 125:70-77), in the
 *    form OpenSim's Thelen2003Muscle uses (equation numbers not checked against the paper):
 *      activation  da/dt = (e - a)/tau, tau = tau_act (0.5 + 1.5 a) (e > a),
 *                                          tau_deact / (0.5 + 1.5 a) (otherwise)
 *      passive     fPE = (exp(kPE (l - 1)/e0M) - 1)/(exp(kPE) - 1)
 *      active      fL = exp(-(l - 1)^2 / gamma)
 *      tendon      fT = Ftoe/(exp(ktoe) - 1) (exp(ktoe e/etoe) - 1) for e <= etoe,
 *                  klin (e - etoe) + Ftoe above, Ftoe = 0.33, ktoe = 3, klin = 0.67/(e0T - etoe),
 *                  etoe = 99 e0T e^3/(166 e^3 - 67) (continuity of value and slope at etoe)
 *      velocity    vM = (0.25 + 0.75 a) vmax (F - a fL)/b, F = fT/cos(alpha) - fPE,
 *                  b = a fL + F/Af (F <= a fL), (2 + 2/Af)(a fL Flen - F)/(Flen - 1) else
 *    States are drawn (fixed LCG) inside the region where these formulas apply unmodified:
 *    a in [0.05, 1] (above the 0.01 floor), 0 < F < 0.95 Flen a fL (below the linear
 *    extrapolation), l > 1 where fPE is used. Tolerance 1e-10 relative: the two evaluations
 *    differ only in operation order (expm1 vs exp - 1), ~1e-15, with margin.
 * 3. A muscle file's `activation_time_constant` etc. (declared dynamic parameters, inherited from
 *    defaultmuscle) reach the simulation: from a = 0 with e = 1, Thelen's activation separates,
 *      t = tau_act (-1.5 a - 2 ln(1 - a)),
 *    so the activation after 5 ms identifies tau_act (to the integrator's accuracy: 1e-4 relative
 *    at tolerance 1e-8).
 */
#include <math.h>
#include <string.h>

#include "check.h"
#include "dynsim.h"
#include "muscle/muscle.h"

typedef struct set {
  double tau_act, tau_deact, e0T, e0M, gamma, kPE, Af, Flen;
} set;

static double tendon(const set *c, double e) {
  if (e <= 0) return 0;
  double etoe = 99 * c->e0T * exp(3.0) / (166 * exp(3.0) - 67);
  if (e <= etoe) return 0.33 / (exp(3.0) - 1) * (exp(3 * e / etoe) - 1);
  return 0.67 / (c->e0T - etoe) * (e - etoe) + 0.33;
}

static unsigned long lcg = 12345;
static double uni(double lo, double hi) {
  lcg = lcg * 6364136223846793005UL + 1442695040888963407UL;
  return lo + (hi - lo) * (double)(lcg >> 11) / 9007199254740992.0;
}

static void check_set(dyn_muscle_law law, const set *c) {
  dyn_muscle_params p = dyn_muscle_params_default(law);
  const dyn_thelen_params *t = &p.thelen;
  /* 1. the documented constants, exact copies of decimal literals */
  CHECK(t->tau_act_s == c->tau_act && t->tau_deact_s == c->tau_deact);
  CHECK(t->tendon_strain_F0 == c->e0T && t->muscle_strain_F0 == c->e0M);
  CHECK(t->k_active == c->gamma && t->k_passive == c->kPE);
  CHECK(t->Af == c->Af && t->Flen == c->Flen);
  CHECK(t->a_min == 0.01 && t->fv_extrap == 0.95);
  p.F0_N = 500;
  p.L0_m = 0.09;
  p.Ls_m = 0.25;
  p.alpha0_rad = 8 * M_PI / 180;
  p.vmax_L0_per_s = 10;
  CHECK_STATUS(dyn_muscle_params_check(&p, "m", NULL), DYN_OK);
  int n = 0;
  while (n < 20) {
    double a = uni(0.05, 1), e = uni(0, 1), l = uni(0.6, 1.5), strain = uni(0, 1.5 * c->e0T);
    double lm = l * p.L0_m, alpha = asin(sin(p.alpha0_rad) / l), ca = cos(alpha);
    double lmt = p.Ls_m * (1 + strain) + lm * ca;
    double fT = tendon(c, strain), fL = exp(-(l - 1) * (l - 1) / c->gamma);
    double fPE = l > 1 ? (exp(c->kPE * (l - 1) / c->e0M) - 1) / (exp(c->kPE) - 1) : 0;
    double F = fT / ca - fPE, afl = a * fL;
    if (!(F > 0 && F < 0.95 * c->Flen * afl)) continue; /* outside the unmodified region */
    double b = F <= afl ? afl + F / c->Af
                        : (2 + 2 / c->Af) * (afl * c->Flen - F) / (c->Flen - 1);
    double vm = (0.25 + 0.75 * a) * p.vmax_L0_per_s * p.L0_m * (F - afl) / b;
    double tau = e > a ? c->tau_act * (0.5 + 1.5 * a) : c->tau_deact / (0.5 + 1.5 * a);
    double adot, lmdot;
    double Fn = dyn_muscle_derivs(&p, e, a, lm, lmt, 0, &adot, &lmdot, NULL);
    CHECK_NEAR(adot, (e - a) / tau, 1e-12, 1e-10);
    CHECK_NEAR(Fn, fT * p.F0_N, 1e-9, 1e-10);
    CHECK_NEAR(lmdot, vm, 1e-12, 1e-10);
    n++;
  }
}

static int exc_one(double t, int n, double *e, void *ud) {
  (void)t;
  (void)ud;
  for (int i = 0; i < n; i++) e[i] = 1;
  return 0;
}

int main(void) {
  /* thelen2003: OpenSim Thelen2003Muscle class defaults = the paper's young-adult values */
  const set paper = {0.015, 0.050, 0.04, 0.6, 0.45, 5.0, 0.25, 1.4};
  /* thelen2003-gait2392: the OpenSim gait2392 model files' values */
  const set gait = {0.010, 0.040, 0.033, 0.6, 0.5, 4.0, 0.3, 1.8};
  check_set(DYN_MUSCLE_THELEN2003, &paper);
  check_set(DYN_MUSCLE_THELEN2003_GAIT2392, &gait);
  CHECK(dyn_muscle_law_from_name("thelen2003-gait2392") == DYN_MUSCLE_THELEN2003_GAIT2392);
  CHECK(!strcmp(dyn_muscle_law_name(DYN_MUSCLE_THELEN2003), "thelen2003"));

  /* 3. per-muscle constants from the muscle file reach the sim */
  dyn_error err;
  dyn_model *m = dyn_model_load("tests/unit/fixtures/bad_models/two_link.jnt",
                                "tests/unit/fixtures/thelen_params.msl", &err);
  CHECK(m != NULL);
  if (!m) return check_summary();
  dyn_muscle_law laws[2] = {DYN_MUSCLE_THELEN2003, DYN_MUSCLE_THELEN2003};
  double q0[2] = {0.0, 45.0 / 57.29577951308232};
  dyn_sim_def d = dyn_sim_def_default();
  d.accuracy = 1e-8;
  d.q0 = q0;
  d.enforce_ranges = 0;
  d.muscle_law = laws;
  d.excitation = exc_one;
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  CHECK(s != NULL);
  if (s) {
    CHECK_STATUS(dyn_sim_step(s, 0.005), DYN_OK);
    dyn_muscle_state ms[2];
    CHECK_STATUS(dyn_sim_get_muscle_states(s, ms, 2), DYN_OK);
    double tau0 = 0.005 / (-1.5 * ms[0].a - 2 * log(1 - ms[0].a));
    double tau1 = 0.005 / (-1.5 * ms[1].a - 2 * log(1 - ms[1].a));
    printf("identified tau_act: %.8g s (file 0.02), %.8g s (class default 0.015)\n", tau0, tau1);
    CHECK_NEAR(tau0, 0.02, 0, 1e-4);
    CHECK_NEAR(tau1, 0.015, 0, 1e-4);
  }
  dyn_sim_destroy(s);

  /* the muscle file round trip keeps the declared constants (writer + reader) */
  dyn_msl_file f, g;
  CHECK_STATUS(dyn_msl_read("tests/unit/fixtures/thelen_params.msl", &f, &err), DYN_OK);
  CHECK_STATUS(dyn_msl_write("/tmp/dyn_thelen_params_rt.msl", &f, &err), DYN_OK);
  CHECK_STATUS(dyn_msl_read("/tmp/dyn_thelen_params_rt.msl", &g, &err), DYN_OK);
  CHECK(f.ndynamic == 3 && g.ndynamic == 3);
  for (int i = 0; i < f.nmuscle && i < g.nmuscle; i++) {
    for (int k = 0; k < f.ndynamic; k++) {
      double x = f.muscles[i].dyn_params[k], y = g.muscles[i].dyn_params[k];
      CHECK((isnan(x) && isnan(y)) || x == y); /* %.10g+ printing of short decimals: exact */
    }
  }
  dyn_msl_free(&f);
  dyn_msl_free(&g);
  remove("/tmp/dyn_thelen_params_rt.msl");
  dyn_model_destroy(m);
  return check_summary();
}
