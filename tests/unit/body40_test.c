/* body40_test.c -- the big benchmark model (models/body40, scripts/make_body_model.py) is what
 * benchmarks/README.md says (40 coordinates, 88 muscles of 2 to 5 points), and its forward run
 * agrees across three independent routes over 0.05 s from the default pose:
 *   A: CVODE, right-hand side through Simbody's operators (muscles as F r mobility forces),
 *      structured Jacobian, sparse (KLU) Newton solves (models this big use them);
 *   B: CVODE with its own difference-quotient Jacobian and dense solves;
 *   C: Simbody's RK-Merson on the full force subsystem (muscles as point forces on bodies).
 * A and B share the right-hand side but not the linear algebra; C shares neither the force
 * application nor the integrator. */
#include <math.h>

#include "check.h"
#include "dynsim.h"

#define NQ 40

static void run(const dyn_model *m, dyn_integrator integ, int dq, double tol, double *q) {
  dyn_sim_def d = dyn_sim_def_default();
  d.integrator = integ;
  d.accuracy = tol;
  d.cvode_dq_jacobian = dq;
  d.max_step_s = 0.01;
  dyn_error err;
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  CHECK(s != NULL);
  if (!s) return;
  for (int k = 0; k < 5; k++) CHECK_STATUS(dyn_sim_step(s, 0.01), DYN_OK);
  CHECK_STATUS(dyn_sim_get_q(s, q, NQ), DYN_OK);
  dyn_sim_destroy(s);
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load("models/body40/body40.jnt", "models/body40/body40.msl", &err);
  CHECK(m != NULL);
  if (!m) return check_summary();
  CHECK(dyn_model_nq(m) == NQ);
  CHECK(dyn_model_nmuscle(m) == 88);
  double zero[NQ] = {0}, pts[3 * 8];
  for (int im = 0; im < dyn_model_nmuscle(m); im++) {
    int n = 0;
    CHECK_STATUS(dyn_model_calc_muscle_path(m, zero, NQ, im, pts, 8, &n, &err), DYN_OK);
    CHECK(n >= 2 && n <= 5);
  }
  double qa[NQ], qb[NQ], qc[NQ];
  run(m, DYN_INTEGRATOR_CVODE, 0, 1e-6, qa);
  run(m, DYN_INTEGRATOR_CVODE, 1, 1e-6, qb);
  run(m, DYN_INTEGRATOR_RK_MERSON, 0, 1e-8, qc);
  double dab = 0, dac = 0, dbc = 0;
  for (int i = 0; i < NQ; i++) {
    dab = fmax(dab, fabs(qa[i] - qb[i]));
    dac = fmax(dac, fabs(qa[i] - qc[i]));
    dbc = fmax(dbc, fabs(qb[i] - qc[i]));
  }
  printf("max |dq| over 0.05 s (rad or m): A-B %.3g, A-C %.3g, B-C %.3g\n", dab, dac, dbc);
  /* CVODE at 1e-6 controls each step's local error to ~1e-6 of the state; over 0.05 s and
   * ~100 steps the routes may part by a few times that. 1e-4 leaves room for the integrators'
   * error but not for a wrong force: one muscle's F r with the wrong sign or a dropped
   * Jacobian block moves some coordinate by far more (100 N at a 5 cm moment arm on a
   * 0.1 kg m^2 segment: 50 rad/s^2, 0.06 rad in 0.05 s). */
  CHECK(dab < 1e-4);
  CHECK(dac < 1e-4);
  CHECK(dbc < 1e-4);
  dyn_model_destroy(m);
  return check_summary();
}
