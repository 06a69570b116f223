/* inverse_test.c -- the frame loop of dyn_model_calc_inverse_dynamics and
 * dyn_inverse_dynamics_rot (src/sim/inverse.c) over a hand-made engine (no Simbody) that
 * answers tau = a - tau_r - sum F - nload (a stand-in the test can predict) and gives each
 * joint's reaction as a force from its frame's q[0] and its joint, which the decomposition
 * (src/model/reaction.c) turns into the parent's frame. Checked: each frame gets its own q, u, a,
 * restraint torques, muscle tensions and loads; the rotations are the C kinematics at q; the
 * reactions go to the masked joints only, or to reaction_joint; bad frames, engine failures and
 * a missing engine are reported, with the system closed every time. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "common/dyn_internal.h"
#include "model_fixture.h"
#include "sim/sim.h"
#include "tools/tools_internal.h"

typedef struct hand_inv {
  const dyn_mmodel *mm;
  dyn_mkin K;
  int reactions;
  double q0; /* the last frame's q[0] */
} hand_inv;

static int alive, nframes, fail_at = -1; /* systems open; frames computed; failing frame */

static dyn_status h_open(const dyn_model *m, int gravity, int reactions, void **out,
                         dyn_error *err) {
  (void)gravity;
  (void)err;
  hand_inv *I = calloc(1, sizeof *I);
  CHECK(I && dyn_mkin_init(&I->K, &m->mm) == DYN_OK);
  I->mm = &m->mm;
  I->reactions = reactions;
  *out = I;
  alive++;
  return DYN_OK;
}

static void h_close(void *inv) {
  hand_inv *I = inv;
  dyn_mkin_free(&I->K);
  free(I);
  alive--;
}

static dyn_status h_frame(void *inv, const double *q, const double *u, const double *a,
                          const double *tau_r, const double *F, const dyn_segment_load *L,
                          int nload, double *tau, const dyn_mkin **K, dyn_error *err) {
  hand_inv *I = inv;
  (void)u;
  I->q0 = q[0];
  if (nframes++ == fail_at) return dyn_error_set(err, DYN_ERR_INTERNAL, NULL, 0, "hand: failed");
  double sF = 0;
  for (int im = 0; F && im < I->mm->nmuscle; im++) sF += F[im];
  for (int i = 0; i < I->mm->nq; i++) tau[i] = a[i] - (tau_r ? tau_r[i] : 0) - sF - (L ? nload : 0);
  if (K) {
    dyn_mkin_eval(&I->K, I->mm, q, NULL);
    *K = &I->K;
  }
  return DYN_OK;
}

static dyn_status h_reactions(void *inv, double *rf, double *a_com, dyn_error *err) {
  hand_inv *I = inv;
  (void)a_com, (void)err;
  CHECK(I->reactions);
  for (int j = 0; j < I->mm->njoint; j++) rf[6 * j + 3] = I->q0 + 100 * j; /* force, x */
  return DYN_OK;
}

/* the contact force reaction() gives for joint j at the frame whose q[0] is q0: the hand
 * engine's (q0 + 100 j, 0, 0) in ground, in the parent's frame at q (K) */
static void expected_contact(const fixture *x, int j, double q0, double out[3]) {
  const double *R = x->K.X_G[x->m.joint[j].parent].R;
  for (int i = 0; i < 3; i++) out[i] = R[i] * (q0 + 100 * j);
}

static const dyn_model_engine inv_hand = {.inverse_open = h_open,
                                          .inverse_close = h_close,
                                          .inverse_frame = h_frame,
                                          .inverse_reactions = h_reactions};

enum { NF = 4, MAXQ = 8 };

int main(void) {
  fixture x;
  if (!load(&x, "models/kick/kick.jnt", "data/kick_nominal.msl")) return check_summary();
  struct dyn_model md = fixture_handle(&x);
  md.engine = &inv_hand;
  const int nq = x.m.nq, nm = x.m.nmuscle, nj = x.m.njoint, ns = x.m.nseg;
  CHECK(nq <= MAXQ && nj >= 2 && dyn_mmodel_has_restraints(&x.m));
  double q[NF * MAXQ], u[NF * MAXQ], a[NF * MAXQ], tau[NF * MAXQ];
  for (int k = 0; k < NF * nq; k++) q[k] = 0.3 * sin(k + 1.0), u[k] = k, a[k] = 10.0 * k;
  double *F = calloc((size_t)NF * nm, sizeof *F);
  for (int k = 0; k < NF * nm; k++) F[k] = k;
  dyn_segment_load L[NF * 2];
  memset(L, 0, sizeof L);

  /* the torques: every frame its own a, restraint torques at its own q, tensions and loads;
   * exact (the same operations in the same order as the hand engine) */
  dyn_inverse_def d = dyn_inverse_def_default();
  d.muscle_force_N = F;
  d.loads = L;
  d.nload = 2;
  double *rot = calloc((size_t)NF * ns * 9, sizeof *rot);
  CHECK(dyn_inverse_dynamics_rot(&md, &d, NF, q, u, a, nq, tau, rot, NULL, NULL, NULL) == DYN_OK);
  for (int f = 0; f < NF; f++) {
    double tr[MAXQ], sF = 0;
    dyn_mmodel_restraints(&x.m, q + f * nq, tr);
    for (int im = 0; im < nm; im++) sF += F[f * nm + im];
    for (int i = 0; i < nq; i++) CHECK_NEAR(tau[f * nq + i], a[f * nq + i] - tr[i] - sF - 2, 0, 0);
    dyn_mkin_eval(&x.K, &x.m, q + f * nq, NULL);
    for (int is = 0; is < ns; is++) {
      for (int k = 0; k < 9; k++) CHECK_NEAR(rot[(f * ns + is) * 9 + k], x.K.X_G[is].R[k], 0, 0);
    }
  }
  CHECK(alive == 0);

  /* without restraints, tensions and loads: tau = a */
  dyn_inverse_def d0 = dyn_inverse_def_default();
  d0.include_restraints = 0;
  CHECK(dyn_model_calc_inverse_dynamics(&md, &d0, NF, q, u, a, nq, tau, NULL) == DYN_OK);
  for (int k = 0; k < NF * nq; k++) CHECK_NEAR(tau[k], a[k], 0, 0);

  /* reactions: reaction_joint's per frame; with a mask, every masked joint's and no other */
  dyn_reaction one[NF], all[NF * 16];
  memset(one, 0, sizeof one);
  memset(all, 0, sizeof all);
  CHECK(nj <= 16);
  d0.reaction_joint = 1;
  d0.reactions = one;
  CHECK(dyn_model_calc_inverse_dynamics(&md, &d0, NF, q, u, a, nq, tau, NULL) == DYN_OK);
  double c[3];
  for (int f = 0; f < NF; f++) {
    dyn_mkin_eval(&x.K, &x.m, q + f * nq, NULL);
    expected_contact(&x, 1, q[f * nq], c);
    for (int i = 0; i < 3; i++) CHECK_NEAR(one[f].contact_force_N[i], c[i], 0, 0);
  }
  unsigned char mask[16] = {0};
  mask[0] = 1;
  memset(one, 0, sizeof one);
  CHECK(dyn_inverse_dynamics_rot(&md, &d0, NF, q, u, a, nq, tau, NULL, all, mask, NULL) ==
        DYN_OK);
  for (int f = 0; f < NF; f++) {
    dyn_mkin_eval(&x.K, &x.m, q + f * nq, NULL);
    expected_contact(&x, 0, q[f * nq], c);
    for (int i = 0; i < 3; i++) CHECK_NEAR(all[f * nj].contact_force_N[i], c[i], 0, 0);
    for (int j = 1; j < nj; j++) CHECK(all[f * nj + j].contact_force_N[0] == 0);
    CHECK(one[f].contact_force_N[0] == 0); /* the mask takes the place of reaction_joint */
  }

  /* a non-finite frame stops the loop there; an engine failure is passed on; both close */
  dyn_error e;
  q[2 * nq] = NAN;
  nframes = 0;
  CHECK(dyn_model_calc_inverse_dynamics(&md, &d0, NF, q, u, a, nq, tau, &e) == DYN_ERR_BAD_ARG);
  CHECK(strstr(e.message, "frame 2") != NULL && nframes == 2 && alive == 0);
  q[2 * nq] = 0;
  nframes = 0;
  fail_at = 1;
  CHECK(dyn_model_calc_inverse_dynamics(&md, &d0, NF, q, u, a, nq, tau, &e) == DYN_ERR_INTERNAL);
  CHECK(nframes == 2 && alive == 0);
  md.engine = NULL;
  CHECK(dyn_model_calc_inverse_dynamics(&md, &d0, NF, q, u, a, nq, tau, &e) ==
        DYN_ERR_UNSUPPORTED);
  free(F);
  free(rot);
  unload(&x);
  return check_summary();
}
