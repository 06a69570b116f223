/* discontinuity_test.c -- the integrator stops exactly at known excitation jumps (model 8 pulse
 * edges, time step-function knots, and the times an excitation callback declares in
 * dyn_sim_def.discontinuity_s), so activation stays at integrator accuracy even when a whole
 * pulse lies inside one reporting interval.
 *
 * Reference: model 4 activation (docs/model.md#muscle-model-4 item 1) with a piecewise-constant
 * excitation has a closed form on each piece. With e constant from t_k and a(t_k) = a_k:
 *   e >= a: da/dt = (e - a)(c1 e + c2)/tau  ->  a(t) = e - (e - a_k) exp(-(c1 e + c2)(t - t_k)/tau)
 *   e <  a: da/dt = (e - a) c2/tau          ->  a(t) = e + (a_k - e) exp(-c2 (t - t_k)/tau)
 * and a approaches e without crossing it, so the branch holds over the whole piece. The
 * activation equation does not involve the fibre or the skeleton, so this is exact for the sim.
 */
#include <math.h>

#include "check.h"
#include "dynsim.h"

static const double TAU = 0.1, C1 = 7.667, C2 = 1.459854; /* tests/unit/fixtures/pulse.msl */

/* closed-form a(t) from a(0) = 0 for e = ev[k] on [tk[k], tk[k+1]) (tk[0] = 0; e = ev[nk-1]
   after the last) */
static double a_closed(const double *tk, const double *ev, int nk, double t) {
  double a = 0;
  for (int k = 0; k < nk; k++) {
    double t0 = tk[k], t1 = k + 1 < nk ? tk[k + 1] : INFINITY;
    if (t <= t0) break;
    double dt = (t < t1 ? t : t1) - t0, e = ev[k];
    double rate = e >= a ? (C1 * e + C2) / TAU : C2 / TAU;
    a = e - (e - a) * exp(-rate * dt);
  }
  return a;
}

/* the pulse of m_pulse as a callback, muscle 1 (m_steps) off */
static int pulse_cb(double t, int n, double *e, void *ud) {
  (void)ud;
  for (int i = 0; i < n; i++) e[i] = 0;
  e[0] = (t >= 0.0123 && t < 0.0177) ? 0.8 : 0.0;
  return 0;
}

/* |a_sim - a_closed| of both muscles at the report t = 0.02 that closes the interval holding
 * every edge (first), and the largest over all the reports of the 0.2 s run (worst); the
 * CVODE error-test failures of the run (CVODE only) */
typedef struct errs {
  double first, worst, first_steps, worst_steps;
  long etf;
} errs;

static errs run(dyn_model *m, dyn_integrator integ, int callback, int declare, double report) {
  static const double tp[] = {0, 0.0123, 0.0177}, ep[] = {0, 0.8, 0};
  static const double ts[] = {0, 0.0131, 0.0161, 0.0191}, es[] = {0, 0.5, 0.9, 0};
  static const double edges[] = {0.0177, 0.0123}; /* any order */
  errs r = {0, 0, 0, 0, 0};
  dyn_error err;
  double q0[2] = {0.0, 45.0 / 57.29577951308232};
  dyn_sim_def d = dyn_sim_def_default();
  d.integrator = integ;
  d.accuracy = 1e-6;
  d.max_step_s = report; /* as a run does: the reporting interval caps the step */
  d.q0 = q0;
  d.enforce_ranges = 0;
  if (callback) d.excitation = pulse_cb;
  if (declare) {
    d.discontinuity_s = edges;
    d.ndiscontinuity = 2;
  }
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  CHECK(s != NULL);
  dyn_muscle_state ms[2];
  const int nrep = (int)(0.2 / report + 0.5);
  for (int k = 1; s && k <= nrep; k++) {
    CHECK_STATUS(dyn_sim_step(s, report), DYN_OK);
    double t = dyn_sim_time_s(s);
    CHECK_STATUS(dyn_sim_get_muscle_states(s, ms, 2), DYN_OK);
    double e0 = fabs(ms[0].a - a_closed(tp, ep, 3, t));
    double e1 = callback ? 0 : fabs(ms[1].a - a_closed(ts, es, 4, t));
    if (t <= 0.02 + 1e-12) {
      r.first = e0;
      r.first_steps = e1;
    }
    r.worst = fmax(r.worst, e0);
    r.worst_steps = fmax(r.worst_steps, e1);
  }
  dyn_cvode_stats st;
  if (s && dyn_sim_get_cvode_stats(s, &st) == DYN_OK) r.etf = st.error_test_failures;
  dyn_sim_destroy(s);
  return r;
}

/* spin.jnt + spin_q.msl: q1 = u0 t exactly (nothing acts about the axis), so the gencoord
 * step excitation's jumps come at known times, 5, 6.2 and 20 deg over u0; the closed form from
 * those. Returns the largest |a - closed form| over the reports of 0.2 s (every 0.02 s: the
 * first two jumps share one interval) and the largest |q1 - u0 t| in *qerr. */
static double spin_run(dyn_integrator integ, double *qerr, long *etf) {
  static const double ev[] = {0, 0.8, 0.3, 0};
  const double u0 = 2.0, deg_s = u0 * 57.29577951308232;
  const double tk[] = {0, 5.0 / deg_s, 6.2 / deg_s, 20.0 / deg_s};
  dyn_error err;
  dyn_model *m =
      dyn_model_load("tests/unit/fixtures/spin.jnt", "tests/unit/fixtures/spin_q.msl", &err);
  CHECK(m != NULL);
  if (!m) return INFINITY;
  double q0[1] = {0.0}, u0v[1] = {u0}, worst = 0;
  dyn_sim_def d = dyn_sim_def_default();
  d.integrator = integ;
  d.accuracy = 1e-6;
  d.max_step_s = 0.02;
  d.q0 = q0;
  d.u0 = u0v;
  d.enforce_ranges = 0;
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  CHECK(s != NULL);
  *qerr = 0;
  for (int k = 1; s && k <= 10; k++) {
    CHECK_STATUS(dyn_sim_step(s, 0.02), DYN_OK);
    const double t = dyn_sim_time_s(s);
    dyn_muscle_state ms[1];
    double q[1];
    CHECK_STATUS(dyn_sim_get_muscle_states(s, ms, 1), DYN_OK);
    CHECK_STATUS(dyn_sim_get_q(s, q, 1), DYN_OK);
    worst = fmax(worst, fabs(ms[0].a - a_closed(tk, ev, 4, t)));
    *qerr = fmax(*qerr, fabs(q[0] - u0 * t));
  }
  dyn_cvode_stats st;
  *etf = s && dyn_sim_get_cvode_stats(s, &st) == DYN_OK ? st.error_test_failures : -1;
  dyn_sim_destroy(s);
  dyn_model_destroy(m);
  return worst;
}

/* dyn_sim_set_activation mid-run re-anchors the closed form: from a = (0.5, 0.2) set at
 * t = 0.1 s (both excitations 0 by then) the activations decay as a e^{-c2 (t - 0.1)/tau};
 * returns the largest difference over the reports to 0.2 s */
static double set_run(dyn_model *m, dyn_integrator integ) {
  dyn_error err;
  double q0[2] = {0.0, 45.0 / 57.29577951308232}, worst = 0;
  dyn_sim_def d = dyn_sim_def_default();
  d.integrator = integ;
  d.max_step_s = 0.02;
  d.q0 = q0;
  d.enforce_ranges = 0;
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  CHECK(s != NULL);
  const double a_set[2] = {0.5, 0.2};
  for (int k = 1; s && k <= 10; k++) {
    CHECK_STATUS(dyn_sim_step(s, 0.02), DYN_OK);
    if (k == 5) CHECK_STATUS(dyn_sim_set_activation(s, a_set, 2), DYN_OK);
    const double t = dyn_sim_time_s(s);
    dyn_muscle_state ms[2];
    CHECK_STATUS(dyn_sim_get_muscle_states(s, ms, 2), DYN_OK);
    for (int i = 0; k >= 5 && i < 2; i++) {
      worst = fmax(worst, fabs(ms[i].a - a_set[i] * exp(-C2 * (t - 0.1) / TAU)));
    }
  }
  dyn_sim_destroy(s);
  return worst;
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load("tests/unit/fixtures/bad_models/two_link.jnt",
                                "tests/unit/fixtures/pulse.msl", &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 1;
  }
  /* CVODE at the default tolerance 1e-6 over the whole run (every report of 0.2 s), with both
   * pulse edges and the three steps inside the first 0.02 s interval. The muscle file's pulse
   * and time step function are constant between the stops, so the sim takes these activations
   * in closed form from its anchor at each stop (docs/model.md#exact-activation): the same
   * formula as a_closed, anchored at the same times, so they agree to rounding (measured
   * 5.6e-17; 1e-12 allows the exp chains to round differently). Integrated, they were 6.3e-9
   * and 7.7e-9. */
  errs f = run(m, DYN_INTEGRATOR_CVODE, 0, 0, 0.02);
  printf("cvode, file pulse: |a - closed form| at 0.02 s %.3g, max %.3g; step function %.3g, "
         "%.3g; %ld error-test failures\n", f.first, f.worst, f.first_steps, f.worst_steps, f.etf);
  CHECK_NEAR(f.worst, 0, 1e-12, 0);
  CHECK_NEAR(f.worst_steps, 0, 1e-12, 0);
  /* An excitation callback with its edges declared: the activations are integrated (a callback's
   * excitation is not known to be constant between its edges), with 1/1000 of the run's
   * tolerance (docs/model.md#integrators). Issue 18's bound 1e-7 (measured 9.9e-9). With the
   * run's plain tolerance this reached 6.5e-7 (and the gencoord case below 7.2e-6), so the
   * check fails if that is undone. */
  errs c = run(m, DYN_INTEGRATOR_CVODE, 1, 1, 0.02);
  printf("cvode, callback with declared edges: %.3g, max %.3g; %ld error-test failures\n",
         c.first, c.worst, c.etf);
  CHECK_NEAR(c.worst, 0, 1e-7, 0);
  /* undeclared edges are stepped over. With the activations' tight tolerance the error control
   * then still holds the error near the bound, but only by rejecting the steps that cross an
   * edge: those error-test failures are what the stops remove (if the stops regressed, the
   * declared run would show them too; measured 40 against 5) */
  errs u = run(m, DYN_INTEGRATOR_CVODE, 1, 0, 0.02);
  printf("cvode, callback without declared edges: %.3g, max %.3g; %ld error-test failures\n",
         u.first, u.worst, u.etf);
  CHECK(u.etf >= c.etf + 2);
  /* A step excitation of a gencoord: CVODE finds its jumps as roots of q - knot and restarts
   * there (docs/model.md#integrators), so the 1e-7 holds too. The motion premise
   * q1 = u0 t is checked to 1e-6 rad (CVODE's accuracy on an exactly linear solution). */
  double qerr = 0;
  long setf = 0;
  double sq = spin_run(DYN_INTEGRATOR_CVODE, &qerr, &setf);
  printf("cvode, gencoord step excitation: |a - closed form| max %.3g; |q1 - u0 t| %.3g rad; "
         "%ld error-test failures\n", sq, qerr, setf);
  CHECK_NEAR(sq, 0, 1e-7, 0);
  CHECK_NEAR(qerr, 0, 1e-6, 0);
  /* The tight activation tolerance alone would also hold the error below 1e-7 (measured 3.5e-8
   * with the roots switched off), by rejecting the steps that cross a jump: 63 error-test
   * failures against 12 with the roots. 40 separates the two. */
  CHECK(setf >= 0 && setf <= 40);
  /* RK-Merson and CPodes take the same closed form (their force elements call the same
   * muscle code, and the reported state carries the exact value): rounding, as CVODE's. Before
   * the closed form RK-Merson measured ~1e-8 and CPodes ~1e-6 here. */
  errs k = run(m, DYN_INTEGRATOR_RK_MERSON, 0, 0, 0.02);
  printf("rk_merson: %.3g, max %.3g; steps %.3g, %.3g\n", k.first, k.worst, k.first_steps,
         k.worst_steps);
  CHECK_NEAR(k.worst, 0, 1e-12, 0);
  CHECK_NEAR(k.worst_steps, 0, 1e-12, 0);
  errs p = run(m, DYN_INTEGRATOR_CPODES, 0, 0, 0.02);
  printf("cpodes: %.3g, max %.3g; steps %.3g, %.3g\n", p.first, p.worst, p.first_steps,
         p.worst_steps);
  CHECK_NEAR(p.worst, 0, 1e-12, 0);
  CHECK_NEAR(p.worst_steps, 0, 1e-12, 0);
  /* set_run: the same closed form, re-anchored at the set (rounding; 1e-12 as above) */
  for (int integ = 0; integ < 3; integ++) {
    const double w = set_run(m, (dyn_integrator)integ);
    printf("%s, activation set at 0.1 s: |a - closed form| max %.3g\n",
           dyn_integrator_name((dyn_integrator)integ), w);
    CHECK_NEAR(w, 0, 1e-12, 0);
  }
  dyn_model_destroy(m);
  return check_summary();
}
