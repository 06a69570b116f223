/* excitation_test.c -- muscle excitations in a sim (docs/formats.md#msl-excitations): step
 * functions (0 before the first point, last value held), linear and natural-cubic curves of time, a
 * gencoord abscissa (user units: degrees), clamping to [0, 1] counted as warnings, and excitations
 * from code. The reference values are the hand evaluations of the curves written beside each check
 * (exact up to round-off: 1e-12). */
#include <math.h>

#include "check.h"
#include "dynsim.h"

static int from_code(double t, int n, double *e, void *ud) {
  for (int i = 0; i < n; i++) e[i] = 0.1 * i + t;
  return 0;
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load("tests/unit/fixtures/bad_models/two_link.jnt",
                                "tests/unit/fixtures/excitation.msl", &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 1;
  }
  const int nm = dyn_model_nmuscle(m);
  CHECK(nm == 5);
  double q0[2] = {0.0, 45.0 / 57.29577951308232};
  dyn_sim_def d = dyn_sim_def_default();
  d.q0 = q0;
  d.enforce_ranges = 0;
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  CHECK(s != NULL);
  dyn_muscle_state ms[5];
  double t = 0;
  for (int k = 0; s && k < 8; k++) {
    if (k) CHECK_STATUS(dyn_sim_step(s, 0.05), DYN_OK);
    t = dyn_sim_time_s(s);
    CHECK_STATUS(dyn_sim_get_muscle_states(s, ms, nm), DYN_OK);
    /* step: 0 on [0, 0.1), 0.6 on [0.1, 0.3), 0.2 from 0.3 on */
    double e_step = t < 0.1 - 1e-12 ? 0.0 : t < 0.3 - 1e-12 ? 0.6 : 0.2;
    CHECK_NEAR(ms[0].e, e_step, 1e-12, 0);
    /* linear: 5 t up to 0.2 s, then 1 - 2.5 (t - 0.2), extrapolated with the last slope */
    double e_lin = t <= 0.2 ? 5 * t : 1.0 - 2.5 * (t - 0.2);
    CHECK_NEAR(ms[1].e, fmin(1.0, fmax(0.0, e_lin)), 1e-12, 0);
    /* natural cubic through collinear points is the line 0.1 + t (FMM is exact on lines) */
    CHECK_NEAR(ms[2].e, 0.1 + t, 1e-12, 0);
    /* clamped: -0.5 + 4 t, limited to [0, 1] */
    CHECK_NEAR(ms[4].e, fmin(1.0, fmax(0.0, -0.5 + 4 * t)), 1e-12, 0);
  }
  /* gencoord abscissa: e = 0.9 * q2_deg / 90 at the current knee angle */
  double q[2];
  if (s) {
    dyn_sim_get_q(s, q, 2);
    CHECK_NEAR(ms[3].e, 0.01 * q[1] * 57.29577951308232, 1e-12, 0);
    CHECK(dyn_sim_warning_count(s, DYN_WARN_EXCITATION_CLAMP) > 0);
  }
  dyn_sim_destroy(s);
  /* from code: the callback replaces the file's excitations */
  d.excitation = from_code;
  s = dyn_sim_create(m, &d, &err);
  CHECK(s != NULL);
  if (s) {
    CHECK_STATUS(dyn_sim_step(s, 0.1), DYN_OK);
    dyn_sim_get_muscle_states(s, ms, nm);
    for (int i = 0; i < nm; i++) CHECK_NEAR(ms[i].e, 0.1 * i + 0.1, 1e-12, 0);
  }
  dyn_sim_destroy(s);
  dyn_model_destroy(m);
  return check_summary();
}
