/* equilibrium_choice_test.c -- the two initial-equilibrium rules of SIMM model-4 muscles
 * (dyn_sim_def.equilibrium, docs/muscle-laws.md) at the kick's start pose (models/kick +
 * data/kick_nominal.msl, hip -10 deg, knee 70 deg, a = 0).
 *
 * The real check: each rule's fibre length satisfies its own static force balance, evaluated
 * here from the muscle file's curves (read with dyn_msl_read, not through the sim):
 *   F~_T((lmt - lm cos(alpha) - Ls)/Ls) = F~_P(lm/L0) cos(alpha),  sin(alpha) = sin(alpha0) L0/lm
 * with F~_P = e^{8(l-1)}/e^4 for MODEL and the file's passive curve (clamped >= 0) for PIPELINE
 * (docs/model.md#muscle-model-4 items 3 and 7). Bound 1e-8 (normalised by F0): the root finder
 * stops at 1e-12, and lmt comes from the sim's path (the same number both sides).
 * A muscle with no clean root under the file curve falls back to MODEL (its fibre length is then
 * bit-identical to the MODEL sim's) and is counted as DYN_WARN_EQUILIBRIUM_FALLBACK.
 * Sanity only: the sizes of the differences the issue measured (rect_fem 0.637 mm, iliopsoas
 * 0.189 mm, med_gas 0.057 mm the other way), to 10 %. (We read the issue's "shorter" as the
 * file-curve equilibrium being the shorter one: MODEL - PIPELINE = +0.637 mm here.)
 * Fallback: tests/unit/fixtures/eq_fallback.msl has no clean root under its file curve.
 */
#include <math.h>
#include <string.h>

#include "check.h"
#include "dynsim.h"
#include "dynsim_io.h"

static double file_curve(const dyn_msl_file *f, int k, double x) {
  return k >= 0 ? dyn_function_eval(&f->functions[k], x, NULL, NULL) : NAN;
}

int main(void) {
  dyn_error err;
  const char *msl = "data/kick_nominal.msl";
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", msl, &err);
  dyn_msl_file f;
  CHECK(m != NULL);
  CHECK_STATUS(dyn_msl_read(msl, &f, &err), DYN_OK);
  if (!m) return check_summary();
  const int nm = dyn_model_nmuscle(m);
  double q0[2];
  q0[dyn_model_find_q(m, "hip_flexion")] = -10 / 57.29577951308232;
  q0[dyn_model_find_q(m, "knee_flexion")] = 70 / 57.29577951308232;
  dyn_muscle_state sm[16], sp[16];
  dyn_sim_def d = dyn_sim_def_default();
  d.q0 = q0;
  dyn_sim *a = dyn_sim_create(m, &d, &err);
  d.equilibrium = DYN_EQUILIBRIUM_PIPELINE;
  dyn_sim *b = dyn_sim_create(m, &d, &err);
  CHECK(a && b && nm <= 16);
  if (!a || !b) return check_summary();
  CHECK_STATUS(dyn_sim_get_muscle_states(a, sm, nm), DYN_OK);
  CHECK_STATUS(dyn_sim_get_muscle_states(b, sp, nm), DYN_OK);
  CHECK(dyn_sim_warning_count(a, DYN_WARN_EQUILIBRIUM_FALLBACK) == 0);
  int fallbacks = 0;
  for (int i = 0; i < nm; i++) {
    const char *name = dyn_model_muscle_name(m, i);
    const dyn_msl_muscle *mu = &f.muscles[dyn_msl_find_muscle(&f, name)];
    const double L0 = mu->opt_fiber_length_m, Ls = mu->tendon_slack_length_m;
    for (int rule = 0; rule < 2; rule++) {
      const dyn_muscle_state *s = rule ? &sp[i] : &sm[i];
      CHECK(s->lmt == sm[i].lmt); /* same pose, same path: determinism */
      if (rule && s->lm == sm[i].lm) {
        fallbacks++;
        printf("%-10s no clean root under the file curve: model rule used\n", name);
        continue;
      }
      double l = s->lm / L0, sa = sin(mu->pennation_rad) / l, ca = sqrt(1 - sa * sa);
      double strain = (s->lmt - s->lm * ca - Ls) / Ls;
      double fT = strain > 0 ? file_curve(&f, mu->tendon_curve, strain) : 0;
      double fP = rule ? fmax(file_curve(&f, mu->passive_curve, l), 0) : exp(8 * (l - 1)) / exp(4);
      CHECK_NEAR(fT - fP * ca, 0, 1e-8, 0);
    }
    printf("%-10s lm model %.6f m, pipeline %.6f m, model - pipeline %+.3f mm\n", name, sm[i].lm,
           sp[i].lm, (sm[i].lm - sp[i].lm) * 1e3);
    const double issue_mm = !strcmp(name, "rect_fem")    ? 0.637
                            : !strcmp(name, "iliopsoas") ? 0.189
                            : !strcmp(name, "med_gas")   ? -0.057
                                                         : NAN;
    if (!isnan(issue_mm)) CHECK_NEAR((sm[i].lm - sp[i].lm) * 1e3, issue_mm, 0, 0.1);
  }
  CHECK(dyn_sim_warning_count(b, DYN_WARN_EQUILIBRIUM_FALLBACK) == fallbacks);
  dyn_sim_destroy(a);
  dyn_sim_destroy(b);
  dyn_msl_free(&f);
  dyn_model_destroy(m);

  /* the fallback: counted once, and the MODEL rule's fibre length exactly */
  m = dyn_model_load("tests/unit/fixtures/bad_models/two_link.jnt",
                     "tests/unit/fixtures/eq_fallback.msl", &err);
  CHECK(m != NULL);
  if (!m) return check_summary();
  double q1[2] = {0.0, 45.0 / 57.29577951308232};
  d = dyn_sim_def_default();
  d.q0 = q1;
  d.enforce_ranges = 0;
  a = dyn_sim_create(m, &d, &err);
  d.equilibrium = DYN_EQUILIBRIUM_PIPELINE;
  b = dyn_sim_create(m, &d, &err);
  CHECK(a && b);
  if (a && b) {
    CHECK_STATUS(dyn_sim_get_muscle_states(a, sm, 1), DYN_OK);
    CHECK_STATUS(dyn_sim_get_muscle_states(b, sp, 1), DYN_OK);
    CHECK(dyn_sim_warning_count(b, DYN_WARN_EQUILIBRIUM_FALLBACK) == 1);
    CHECK(dyn_sim_warning_count(a, DYN_WARN_EQUILIBRIUM_FALLBACK) == 0);
    CHECK(sp[0].lm == sm[0].lm);
    printf("fallback muscle: lm %.6f m (model rule), tendon force %.4g N\n", sp[0].lm, sp[0].F);
  }
  dyn_sim_destroy(a);
  dyn_sim_destroy(b);
  dyn_model_destroy(m);
  return check_summary();
}
