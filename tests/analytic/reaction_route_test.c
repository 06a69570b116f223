/* reaction_route_test.c -- the inverse run's joint reactions (docs/model.md#reactions: Newton-Euler
 * on every body from the prescribed accelerations, summed from the tips to the base, on a state
 * realized only through Velocity) against Simbody's calcMobilizerReactionForces (the
 * articulated-body recursion on a state realized through Acceleration), which a sim's
 * dyn_sim_calc_reaction reads. A sim at a random state (q within the ranges, u in [-2, 2] rad/s,
 * activations in [0.1, 0.9], one external load on the last segment) gives udot by forward
 * dynamics, the tendon forces and every joint's reaction; inverse dynamics at that (q, u, udot)
 * with those tensions and the same load must give
 *  - torques of zero: the sim applied no torques beyond restraints and muscles, which inverse
 *    dynamics applies too. |tau| <= 1e-9 W (1 m): the forward solve's round-off (measured
 *    1e-15 W m on the kick, 3e-14 on body40, 3e-12 on the coupled spine, whose constraint
 *    multipliers are solved for too);
 *  - the same reaction of every joint, every part (contact force and moment, resultant,
 *    gravity, inertial, external): the two routes are the same mechanics summed in a different
 *    order, so they differ by round-off: <= 1e-10 W (forces) and 1e-10 W (1 m) (moments), W
 *    the model's weight; what differs is the round-off of the sim's udot (measured: 1e-15 W
 *    on the kick, 7e-14 W on body40, 6e-12 W on the coupled spine, as its torques above);
 *  - and the run's route (every joint from one computation, dyn_inverse_dynamics_rot with a
 *    mask) identical to the one-joint route of dyn_model_calc_inverse_dynamics.
 * Models: the kick (planar, a kinematic patella), body40 (3-D, 40 coordinates, 88 muscles), the
 * coupled spine and the patella knee (coordinates coupled across joints by constraints,
 * docs/model.md#coupled-coordinates). The kick's ground weld has no Simbody body
 * (docs/model.md#ground-welds): both routes give its reaction by the same C sum, so its
 * agreement here shows only that they feed that sum the same inputs; its independent check is
 * tests/unit/ground_weld_test.cpp (against the model built with a Simbody weld body). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dynsim.h"
#include "tools/tools_internal.h"

enum { NSTATE = 3 };

static double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

static int one_load(double t, int nload, dyn_segment_load *loads, void *ud) {
  (void)t;
  for (int l = 0; l < nload; l++) loads[l] = *(const dyn_segment_load *)ud;
  return 0;
}

static double max_diff3(const double *a, const double *b) {
  double d = 0;
  for (int i = 0; i < 3; i++) d = fmax(d, fabs(a[i] - b[i]));
  return d;
}

static void check_model(const char *jnt, const char *msl, unsigned seed) {
  dyn_error err;
  dyn_model *m = dyn_model_load(jnt, msl, &err);
  CHECK(m != NULL);
  if (!m) {
    fprintf(stderr, "%s: %s\n", jnt, err.message);
    return;
  }
  const int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m), nj = dyn_model_njoint(m);
  const int ns = dyn_model_nsegment(m);
  double g[3], mass = 0;
  dyn_model_get_gravity(m, g);
  for (int s = 0; s < ns; s++) {
    dyn_segment_info si;
    if (dyn_model_get_segment_info(m, s, &si) == DYN_OK) mass += si.mass_kg;
  }
  const double W = mass * sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  double *q0 = malloc(sizeof(double) * 5 * (size_t)nq), *u0 = q0 + nq, *q = u0 + nq;
  double *u = q + nq, *udot = u + nq;
  double *tau = malloc(sizeof(double) * (size_t)nq);
  double *a0 = malloc(sizeof(double) * (size_t)(nm + 1)), *F = malloc(sizeof(double) * (size_t)(nm + 1));
  dyn_muscle_state *ms = malloc(sizeof *ms * (size_t)(nm + 1));
  dyn_reaction *old = malloc(sizeof *old * (size_t)nj), *all = malloc(sizeof *all * (size_t)nj);
  unsigned char *mask = malloc((size_t)nj);
  memset(mask, 1, (size_t)nj);
  double worst_f = 0, worst_m = 0, worst_tau = 0;
  for (int k = 0; k < NSTATE; k++) {
    for (int i = 0; i < nq; i++) {
      dyn_q_info qi;
      dyn_model_get_q_info(m, i, &qi);
      q0[i] = urand(&seed, qi.range[0], qi.range[1]);
      u0[i] = urand(&seed, -2, 2);
    }
    for (int i = 0; i < nm; i++) a0[i] = urand(&seed, 0.1, 0.9);
    dyn_segment_load load = {ns - 1, {0.02, -0.05, 0.01}, {30, -80, 20}, {1.5, -0.5, 2}};
    dyn_sim_def d = dyn_sim_def_default();
    d.q0 = q0;
    d.u0 = u0;
    d.a0 = nm > 0 ? a0 : NULL;
    d.load = one_load;
    d.nload = 1;
    d.user_data = &load;
    dyn_sim *s = dyn_sim_create(m, &d, &err);
    CHECK(s != NULL);
    if (!s) {
      fprintf(stderr, "%s: %s\n", jnt, err.message);
      break;
    }
    CHECK_STATUS(dyn_sim_get_q(s, q, nq), DYN_OK);
    CHECK_STATUS(dyn_sim_get_u(s, u, nq), DYN_OK);
    CHECK_STATUS(dyn_sim_get_udot(s, udot, nq), DYN_OK);
    if (nm > 0) CHECK_STATUS(dyn_sim_get_muscle_states(s, ms, nm), DYN_OK);
    for (int i = 0; i < nm; i++) F[i] = ms[i].F;
    for (int ij = 0; ij < nj; ij++) CHECK_STATUS(dyn_sim_calc_reaction(s, ij, &old[ij], NULL, nm), DYN_OK);
    dyn_sim_destroy(s);

    dyn_inverse_def id = dyn_inverse_def_default();
    id.muscle_force_N = nm > 0 ? F : NULL;
    id.loads = &load;
    id.nload = 1;
    CHECK_STATUS(dyn_inverse_dynamics_rot(m, &id, 1, q, u, udot, nq, tau, NULL, all, mask, &err),
                 DYN_OK);
    for (int i = 0; i < nq; i++) worst_tau = fmax(worst_tau, fabs(tau[i]) / W);
    for (int ij = 0; ij < nj; ij++) {
      const dyn_reaction *o = &old[ij], *n = &all[ij];
      const double df = fmax(fmax(max_diff3(n->contact_force_N, o->contact_force_N),
                                  max_diff3(n->resultant_force_N, o->resultant_force_N)),
                             fmax(fmax(max_diff3(n->gravity_part_N, o->gravity_part_N),
                                       max_diff3(n->inertial_part_N, o->inertial_part_N)),
                                  max_diff3(n->external_part_N, o->external_part_N)));
      const double dm = max_diff3(n->contact_moment_Nm, o->contact_moment_Nm);
      worst_f = fmax(worst_f, df / W);
      worst_m = fmax(worst_m, dm / W);
      CHECK(df <= 1e-10 * W);
      CHECK(dm <= 1e-10 * W * 1.0);
      /* the one-joint route: the same computation, the same bits */
      dyn_reaction one;
      id.reaction_joint = ij;
      id.reactions = &one;
      CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &id, 1, q, u, udot, nq, tau, &err), DYN_OK);
      CHECK(memcmp(&one, n, sizeof one) == 0);
      id.reaction_joint = -1;
      id.reactions = NULL;
    }
  }
  CHECK(worst_tau <= 1e-9);
  printf("%s: %d joints, %d muscles, W = %.6g N: max |tau| / W = %.3g m, reaction force "
         "differences / W = %.3g, moment / (W 1 m) = %.3g\n",
         jnt, nj, nm, W, worst_tau, worst_f, worst_m);
  free(mask);
  free(all);
  free(old);
  free(ms);
  free(F);
  free(a0);
  free(tau);
  free(q0);
  dyn_model_destroy(m);
}

int main(void) {
  check_model("models/kick/kick.jnt", "models/kick/kick.msl", 11u);
  check_model("models/body40/body40.jnt", "models/body40/body40.msl", 12u);
  check_model("tests/io/compat/coupled_spine.jnt", "tests/io/compat/coupled_spine.msl", 13u);
  check_model("tests/io/compat/patella_knee.jnt", NULL, 14u);
  return check_summary();
}
