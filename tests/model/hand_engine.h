/* hand_engine.h -- a hand-made engine table (dyn_model_engine, src/model/handle.h) for the
 * tests of src/model/ without Simbody: the segments where the C joint chains put them
 * (dyn_mkin_eval), a kinetic energy 1/2 u.u (a stand-in the tests know), station velocities by
 * central differences of the host's pose along u (h = 1e-6: ~1e-10 m/s), GCV "fits" that
 * leave the samples alone and an assembly that accepts. Counters and failure switches let a
 * test see what was called and make an operation fail. At most 8 coordinates. */
#ifndef DYN_TEST_HAND_ENGINE_H
#define DYN_TEST_HAND_ENGINE_H

#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "model/handle.h"

/* the hand-made engine: one dyn_mkin per pose; counts poses alive */
typedef struct hand_pose {
  const dyn_mmodel *mm;
  dyn_mkin K;
  double q[8], u[8];
  int has_u;
} hand_pose;

static int alive, fail_pose, fail_velocity; /* poses alive; failure switches */

static dyn_status hand_pose_at(const dyn_model *m, const double *q, const double *u, void **out,
                               const dyn_mkin **K, dyn_error *err) {
  *out = NULL;
  if (fail_pose) return dyn_error_set(err, DYN_ERR_INTERNAL, NULL, 0, "hand engine: no pose");
  hand_pose *P = calloc(1, sizeof *P);
  if (!P || m->mm.nq > 8 || dyn_mkin_init(&P->K, &m->mm) != DYN_OK) {
    free(P);
    return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "hand engine: out of memory");
  }
  P->mm = &m->mm;
  memcpy(P->q, q, m->mm.nq * sizeof *q);
  if (u) memcpy(P->u, u, m->mm.nq * sizeof *u);
  P->has_u = u != NULL;
  dyn_mkin_eval(&P->K, &m->mm, q, NULL);
  *K = &P->K;
  *out = P;
  alive++;
  return DYN_OK;
}

static void hand_release(void *pose) {
  hand_pose *P = pose;
  dyn_mkin_free(&P->K);
  free(P);
  alive--;
}

static dyn_status hand_kinetic_energy(void *pose, double *ke, dyn_error *err) {
  hand_pose *P = pose;
  if (!P->has_u) return dyn_error_set(err, DYN_ERR_INTERNAL, NULL, 0, "no speeds posed");
  *ke = 0;
  for (int i = 0; i < P->mm->nq; i++) *ke += 0.5 * P->u[i] * P->u[i];
  return DYN_OK;
}

/* d/dt of X_GH(q + t u) ch at t = 0, central differences (h = 1e-6) */
static dyn_status hand_station_velocity(void *pose, int s, const double ch[3], double v[3],
                                        dyn_error *err) {
  hand_pose *P = pose;
  if (fail_velocity) return dyn_error_set(err, DYN_ERR_INTERNAL, NULL, 0, "hand: no velocity");
  const double h = 1e-6;
  double qt[8], pp[3], pm[3];
  dyn_mkin K;
  if (dyn_mkin_init(&K, P->mm) != DYN_OK) return DYN_ERR_NOMEM;
  for (int sgn = -1; sgn <= 1; sgn += 2) {
    for (int i = 0; i < P->mm->nq; i++) qt[i] = P->q[i] + sgn * h * P->u[i];
    dyn_mkin_eval(&K, P->mm, qt, NULL);
    dyn_xform_point(&K.X_GH[s], ch, sgn < 0 ? pm : pp);
  }
  for (int i = 0; i < 3; i++) v[i] = (pp[i] - pm[i]) / (2 * h);
  dyn_mkin_free(&K);
  return DYN_OK;
}

/* the load operations: count the GCV fits and assemblies, fail on request */
static int nfit, nassemble, fail_fit, fail_assemble;

static dyn_status hand_fit_gcv(dyn_function *f, double cutoff_hz, dyn_error *err) {
  nfit++;
  if (fail_fit) return dyn_error_set(err, DYN_ERR_VALUE, NULL, 0, "hand: no fit");
  f->cutoff_hz = cutoff_hz; /* the hand fit leaves the samples as they are */
  return DYN_OK;
}

static dyn_status hand_assemble(const dyn_model *m, void **spare) {
  (void)m;
  (void)spare; /* keeps nothing */
  nassemble++;
  if (fail_assemble) return fail_assemble == 1 ? DYN_ERR_MODEL : DYN_ERR_INTERNAL;
  return DYN_OK;
}

/* no inverse operations: tests/model/inverse_test.c has a hand engine of its own for them */
static const dyn_model_engine hand = {.pose = hand_pose_at,
                                      .release = hand_release,
                                      .kinetic_energy = hand_kinetic_energy,
                                      .station_velocity = hand_station_velocity,
                                      .fit_gcv = hand_fit_gcv,
                                      .assemble = hand_assemble};

#endif
