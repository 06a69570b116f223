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
 * every edge (first), and the largest over 0.2 s reported every 0.02 s (worst) */
typedef struct errs {
  double first, worst, first_steps, worst_steps;
} errs;

static errs run(dyn_model *m, dyn_integrator integ, int callback, int declare) {
  static const double tp[] = {0, 0.0123, 0.0177}, ep[] = {0, 0.8, 0};
  static const double ts[] = {0, 0.0131, 0.0161, 0.0191}, es[] = {0, 0.5, 0.9, 0};
  static const double edges[] = {0.0177, 0.0123}; /* any order */
  errs r = {0, 0, 0, 0};
  dyn_error err;
  double q0[2] = {0.0, 45.0 / 57.29577951308232};
  dyn_sim_def d = dyn_sim_def_default();
  d.integrator = integ;
  d.accuracy = 1e-6;
  d.max_step_s = 0.02; /* as a run does: the reporting interval caps the step */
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
  for (int k = 1; s && k <= 10; k++) {
    CHECK_STATUS(dyn_sim_step(s, 0.02), DYN_OK);
    double t = dyn_sim_time_s(s);
    CHECK_STATUS(dyn_sim_get_muscle_states(s, ms, 2), DYN_OK);
    double e0 = fabs(ms[0].a - a_closed(tp, ep, 3, t));
    double e1 = callback ? 0 : fabs(ms[1].a - a_closed(ts, es, 4, t));
    if (k == 1) {
      r.first = e0;
      r.first_steps = e1;
    }
    r.worst = fmax(r.worst, e0);
    r.worst_steps = fmax(r.worst_steps, e1);
  }
  dyn_sim_destroy(s);
  return r;
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load("tests/unit/fixtures/bad_models/two_link.jnt",
                                "tests/unit/fixtures/pulse.msl", &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 1;
  }
  /* CVODE at the default tolerance 1e-6. At the report closing the interval with all the
   * edges the error is the integrator's own: its local-error weight for a ~ 0.26 there is
   * rtol a + atol = 1.3e-6 (measured 1.2e-7 with the stops, 1.15e-6 when the edges are stepped
   * over), so 3e-7 leaves margin for a platform's round-off and fails if an edge is crossed.
   * Over the whole run the global error of BDF at rtol 1e-6 reaches a few 1e-6 on the smooth
   * decay (measured 2.6e-6 with or without stops), and the step-function muscle, at a ~ 0.6
   * with three edges, is at 3e-6 already at 0.02 s: bound 1e-5 for those. */
  errs f = run(m, DYN_INTEGRATOR_CVODE, 0, 0);
  printf("cvode, file pulse: |a - closed form| at 0.02 s %.3g, max %.3g; step function %.3g, "
         "%.3g\n", f.first, f.worst, f.first_steps, f.worst_steps);
  CHECK_NEAR(f.first, 0, 3e-7, 0);
  CHECK_NEAR(f.worst, 0, 1e-5, 0);
  CHECK_NEAR(f.worst_steps, 0, 1e-5, 0);
  /* an excitation callback with its edges declared: the same accuracy */
  errs c = run(m, DYN_INTEGRATOR_CVODE, 1, 1);
  printf("cvode, callback with declared edges: %.3g, max %.3g\n", c.first, c.worst);
  CHECK_NEAR(c.first, 0, 3e-7, 0);
  /* undeclared edges are stepped over: the error the stops remove (it must be larger, or this
   * test would not see a regression of the edge stops) */
  errs u = run(m, DYN_INTEGRATOR_CVODE, 1, 0);
  printf("cvode, callback without declared edges: %.3g, max %.3g\n", u.first, u.worst);
  CHECK(u.first > 3 * c.first);
  /* RK-Merson's error control is tighter in effect (measured ~1e-8 at accuracy 1e-6): the
   * issue's 1e-7 holds over the whole run */
  errs k = run(m, DYN_INTEGRATOR_RK_MERSON, 0, 0);
  printf("rk_merson: %.3g, max %.3g; steps %.3g, %.3g\n", k.first, k.worst, k.first_steps,
         k.worst_steps);
  CHECK_NEAR(k.worst, 0, 1e-7, 0);
  CHECK_NEAR(k.worst_steps, 0, 1e-7, 0);
  /* CPodes (BDF like CVODE): tolerance-level, bound as CVODE's whole-run bound */
  errs p = run(m, DYN_INTEGRATOR_CPODES, 0, 0);
  printf("cpodes: %.3g, max %.3g; steps %.3g, %.3g\n", p.first, p.worst, p.first_steps,
         p.worst_steps);
  CHECK_NEAR(p.worst, 0, 1e-5, 0);
  CHECK_NEAR(p.worst_steps, 0, 1e-5, 0);
  dyn_model_destroy(m);
  return check_summary();
}
