/* path_test.c -- src/model/kin.c and path.c without Simbody:
 *  1. "flex" of tests/model/fixtures/planar2: length and moment arms against hand geometry of
 *     the two-link arm (L = |a + R(q2) b - b|, independent of q1);
 *  2. "cond" (conditional point, moving point, point on a kinematic segment): the active point
 *     count follows the range, and r = -dL/dq equals central differences of the length;
 *  3. the kick model (patella kinematic segment, conditional points): r = -dL/dq by central
 *     differences at random poses;
 *  4. the generalized force of the points moving on their bodies vanishes for "flex";
 *  5. models/body40 (40 coordinates, a free pelvis, kinematic patellae, conditional points):
 *     r = -dL/dq by central differences over every coordinate at random poses, and off each
 *     muscle's coordinate list (dyn_mmuscle.coord) r is exactly 0 and the length does not
 *     change at all; on it but off the crossed ones (dyn_mmuscle.cross) r is round-off. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "model/model.h"
#include "model_fixture.h"

/* r_j = -dL/dq_j by central differences (h = 1e-6 rad: truncation ~h^2 L''' ~ 1e-13 m,
 * round-off ~1e-16 / h = 1e-10 m) against the analytic arms, to 1e-8 m */
static void check_arms_fd(fixture *x, int im, const double *q) {
  const int nq = x->m.nq;
  double r[16];
  length(x, im, q);
  dyn_path_moment_arms(&x->m, &x->K, &x->pe, r);
  for (int j = 0; j < nq; j++) {
    double lp, lm;
    CHECK_NEAR(r[j], arm_fd(x, im, q, j, 1e-6, &lp, &lm), 1e-8, 0);
  }
}

static double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

static void planar(void) {
  fixture x;
  if (!load(&x, "tests/model/fixtures/planar2.jnt", "tests/model/fixtures/planar2.msl")) return;
  CHECK(x.m.nq == 2 && x.m.nmuscle == 2);
  const double b[2] = {0.03, -0.1}, a[2] = {0, -0.3}, kDeg = 180 / 3.14159265358979323846;
  unsigned seed = 5;
  for (int trial = 0; trial < 40; trial++) {
    const double q[2] = {urand(&seed, -2, 2), urand(&seed, -2.5, 2.5)};
    const double c = cos(q[1]), s = sin(q[1]);
    /* link2's point in link1's frame minus link1's point */
    const double d[2] = {a[0] + c * b[0] - s * b[1] - b[0], a[1] + s * b[0] + c * b[1] - b[1]};
    const double L = hypot(d[0], d[1]);
    const double dRb[2] = {-s * b[0] - c * b[1], c * b[0] - s * b[1]};  /* d(R b)/dq2 */
    double r[2];
    CHECK_NEAR(length(&x, 0, q), L, 1e-15, 0);  /* the same few products: round-off */
    dyn_path_moment_arms(&x.m, &x.K, &x.pe, r);
    CHECK_NEAR(r[0], 0, 1e-15, 0);  /* both points rotate with q1 */
    CHECK_NEAR(r[1], -(d[0] * dRb[0] + d[1] * dRb[1]) / L, 1e-14, 0);
    double tau[2] = {0, 0};
    dyn_path_local_forces(&x.pe, 100.0, tau);  /* no point moves on its body */
    CHECK(tau[0] == 0 && tau[1] == 0);

    length(&x, 1, q);
    const int inside = q[1] >= 0 && q[1] <= 45 / kDeg;
    CHECK(x.pe.n == (inside ? 4 : 3));
    check_arms_fd(&x, 1, q);
  }
  unload(&x);
}

static void kick(void) {
  fixture x;
  if (!load(&x, "models/kick/kick.jnt", "data/kick_nominal.msl")) return;
  unsigned seed = 17;
  for (int trial = 0; trial < 30; trial++) {
    const double q[2] = {urand(&seed, -0.8, 1.5), urand(&seed, 0.05, 2.0)};
    for (int im = 0; im < x.m.nmuscle; im++) check_arms_fd(&x, im, q);
  }
  unload(&x);
}

static void body40(void) {
  fixture x;
  if (!load(&x, "models/body40/body40.jnt", "models/body40/body40.msl")) return;
  enum { NQ = 40 };
  CHECK(x.m.nq == NQ);
  if (x.m.nq != NQ) {
    unload(&x);
    return;
  }
  unsigned seed = 40;
  long listed = 0, rigid = 0, off = 0;
  for (int trial = 0; trial < 4; trial++) {
    double q[NQ], r[NQ];
    for (int j = 0; j < NQ; j++) {  /* inside every range (translations within +-0.5 m) */
      const double lo = fmax(x.m.q[j].range[0], -0.5), hi = fmin(x.m.q[j].range[1], 0.5);
      q[j] = urand(&seed, lo, hi);
    }
    for (int im = 0; im < x.m.nmuscle; im++) {
      const dyn_mmuscle *M = &x.m.muscle[im];
      length(&x, im, q);
      dyn_path_moment_arms(&x.m, &x.K, &x.pe, r);
      for (int j = 0, t = 0, c = 0; j < NQ; j++) {
        const int in = t < M->ncoord && M->coord[t] == j;
        const int crossed = c < M->ncross && M->cross[c] == j;
        if (in) t++;
        if (crossed) c++;
        CHECK(in || !crossed);  /* cross is a subset of coord */
        double lp, lm;
        const double fd = arm_fd(&x, im, q, j, 1e-6, &lp, &lm);
        /* check_arms_fd's tolerance: truncation ~h^2 times the third derivative of L (paths
         * under 2 m), round-off ~1e-16 / h */
        CHECK_NEAR(r[j], fd, 1e-8, 0);
        if (!in) {
          /* no point, wrap object or kinematic segment of the path moves with q_j */
          CHECK(r[j] == 0 && lp == lm);
          off++;
        } else if (!crossed) {
          /* q_j turns all of the path's bodies together: a rigid motion, r_j is 0 up to the
           * round-off of its ~10 terms of size |g| |dP| < 2 m (1e-12) */
          CHECK_NEAR(r[j], 0, 1e-12, 0);
          rigid++;
        } else {
          listed++;
        }
      }
    }
  }
  /* a muscle crosses 1 to 3 joints; every point moves with the free pelvis and the joints
   * above its segments */
  printf("body40: moment arms checked: %ld crossed, %ld rigid, %ld off the list\n", listed,
         rigid, off);
  CHECK(listed > 0 && rigid > listed && off > listed);
  unload(&x);
}

int main(void) {
  planar();
  kick();
  body40();
  return check_summary();
}
