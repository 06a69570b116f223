/* mobilizer_test.c -- src/model/mobilizer.c (the custom mobilizer's cached chain) without
 * Simbody: for every custom joint of the kick model and of fixtures/planar2 (a coupled copy
 * among its mobilities), X_FM, H and HDot through the cache equal the joint chain evaluated
 * afresh (dyn_chain_transform, dyn_chain_jacobian, dyn_chain_hdot: the same arithmetic, so
 * bit for bit) over a sequence of states that repeats, changes one coordinate, and changes
 * only a rate; a stale cache would return the previous state's numbers. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "model/mobilizer.h"
#include "model_fixture.h"

/* compare the cache at mobility values q (and u) with fresh chain evaluations */
static void same_as_chain(dyn_mobilizer *mb, const dyn_mmodel *m, const double *q,
                          const double *u) {
  double qm[16] = {0}, um[16] = {0}, H[36], Hd[36];
  for (int i = 0; i < mb->n; i++) {
    qm[mb->iq[i]] = q[i];
    um[mb->iq[i]] = u[i];
  }
  CHECK(m->nq < 16);
  dyn_xform X;
  dyn_chain_transform(&mb->J->chain, qm, &X);
  dyn_chain_jacobian(&mb->J->chain, qm, mb->iq, mb->n, H);
  dyn_chain_hdot(&mb->J->chain, qm, um, mb->iq, mb->n, Hd);
  const dyn_xform *Xc = dyn_mobilizer_transform(mb, q);
  CHECK(memcmp(Xc->R, X.R, sizeof X.R) == 0 && memcmp(Xc->p, X.p, sizeof X.p) == 0);
  const double *Hc = dyn_mobilizer_columns(mb, q, NULL);
  CHECK(memcmp(Hc, H, 6 * (size_t)mb->n * sizeof *H) == 0);
  const double *Hdc = dyn_mobilizer_columns(mb, q, u);
  CHECK(memcmp(Hdc, Hd, 6 * (size_t)mb->n * sizeof *Hd) == 0);
  /* the H columns again, after HDot, without a transform first */
  CHECK(memcmp(dyn_mobilizer_columns(mb, q, NULL), H, 6 * (size_t)mb->n * sizeof *H) == 0);
}

static int custom_joints(const char *jnt, const char *msl, int *coupled) {
  fixture x;
  if (!load(&x, jnt, msl)) return 0;
  int n = 0;
  for (int ij = 0; ij < x.m.njoint; ij++) {
    if (x.m.joint[ij].kind != DYN_JOINT_CUSTOM) continue;
    dyn_mobilizer mb;
    CHECK_STATUS(dyn_mobilizer_init(&mb, &x.m, ij), DYN_OK);
    CHECK(mb.n == x.m.joint[ij].nq + x.m.joint[ij].nshadow && mb.n >= 1 && mb.n <= 6);
    *coupled += x.m.joint[ij].nshadow > 0;
    double q[6], u[6];
    for (int i = 0; i < 6; i++) {
      q[i] = 0.3 + 0.2 * i;
      u[i] = 1.0 - 0.4 * i;
    }
    same_as_chain(&mb, &x.m, q, u);
    same_as_chain(&mb, &x.m, q, u); /* repeated: from the cache */
    q[mb.n - 1] += 0.25;            /* one coordinate changed */
    same_as_chain(&mb, &x.m, q, u);
    u[0] = -2.5; /* only a rate changed: HDot must follow, H and X_FM not */
    same_as_chain(&mb, &x.m, q, u);
    q[mb.n - 1] -= 0.25; /* back to the first state */
    same_as_chain(&mb, &x.m, q, u);
    dyn_mobilizer_free(&mb);
    n++;
  }
  unload(&x);
  return n;
}

int main(void) {
  int coupled = 0;
  CHECK(custom_joints("models/kick/kick.jnt", "data/kick_nominal.msl", &coupled) >= 1);
  CHECK(custom_joints("tests/model/fixtures/planar2.jnt", "tests/model/fixtures/planar2.msl",
                      &coupled) >= 1);
  CHECK(coupled >= 1);
  return check_summary();
}
