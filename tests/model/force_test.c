/* force_test.c -- src/model/force.c without Simbody:
 *  1. virtual work: the point forces of tension F (dyn_path_point_forces) plus the generalized
 *     forces of points moving on their bodies (dyn_path_local_forces) make the generalized
 *     force F r_j, with r_j = -dL/dq_j by central differences of the path length, for every
 *     kick muscle at random poses (the patella's points move on the tibia's body);
 *  2. each point force pair cancels (equal and opposite along the piece), and its moment is
 *     (P - o_host) x f by hand;
 *  3. dyn_path_pull on a hand-made three-point path: the pull on a distal set is F times the
 *     unit vectors of the crossing pieces, signed toward the outside, and 0 for F = 0. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "model/model.h"
#include "model_fixture.h"

static double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

/* generalized force on coordinate j of the spatial force (moment about o, f) on host segment
 * `host`: tw_w . (M_o + o x f) + tw_v . f when the host is distal to coordinate j's joint */
static double generalized(const fixture *x, int j, int host, const double o[3],
                          const double M[3], const double f[3]) {
  const dyn_mmodel *m = &x->m;
  if (!m->distal[(size_t)m->q[j].joint * m->nseg + host]) return 0;
  const double M0[3] = {M[0] + o[1] * f[2] - o[2] * f[1], M[1] + o[2] * f[0] - o[0] * f[2],
                        M[2] + o[0] * f[1] - o[1] * f[0]};
  const double *w = x->K.tw_w + 3 * j, *v = x->K.tw_v + 3 * j;
  return w[0] * M0[0] + w[1] * M0[1] + w[2] * M0[2] + v[0] * f[0] + v[1] * f[1] + v[2] * f[2];
}

static void virtual_work(void) {
  fixture x;
  if (!load(&x, "models/kick/kick.jnt", "data/kick_nominal.msl")) return;
  CHECK(x.m.nshadow == 0); /* the twists below are the coordinates' own */
  const int nq = x.m.nq;
  dyn_point_force pf[64];
  unsigned seed = 3;
  const double F = 250.0;
  for (int trial = 0; trial < 20; trial++) {
    const double q[2] = {urand(&seed, -0.8, 1.5), urand(&seed, 0.05, 2.0)};
    for (int im = 0; im < x.m.nmuscle; im++) {
      double Q[2] = {0, 0};
      length(&x, im, q);
      CHECK(2 * (x.pe.n - 1) <= 64);
      const int n = dyn_path_point_forces(&x.pe, &x.K, F, pf);
      CHECK(n % 2 == 0 && n <= 2 * (x.pe.n - 1));
      for (int i = 0; i < n; i++) {
        const double *o = x.K.X_GH[pf[i].host].p;
        for (int j = 0; j < nq; j++) Q[j] += generalized(&x, j, pf[i].host, o, pf[i].moment, pf[i].f);
      }
      for (int i = 0; i + 1 < n; i += 2) {
        /* 0: the same products negated */
        for (int c = 0; c < 3; c++) CHECK(pf[i].f[c] == -pf[i + 1].f[c]);
        CHECK_NEAR(sqrt(pf[i].f[0] * pf[i].f[0] + pf[i].f[1] * pf[i].f[1] +
                        pf[i].f[2] * pf[i].f[2]), F, 1e-12 * F, 0); /* |e| = 1 to round-off */
      }
      dyn_path_local_forces(&x.pe, F, Q);
      for (int j = 0; j < nq; j++) {
        /* r by central differences (h = 1e-6: truncation ~1e-13 m, round-off ~1e-10 m), so
         * F r to 250 x 1e-8 */
        double lp, lm;
        CHECK_NEAR(Q[j], F * arm_fd(&x, im, q, j, 1e-6, &lp, &lm), F * 1e-8, 0);
      }
    }
  }
  /* the moment by hand for the first force of muscle 0 at the default pose */
  const double q0[2] = {x.m.q[0].default_value, x.m.q[1].default_value};
  length(&x, 0, q0);
  if (dyn_path_point_forces(&x.pe, &x.K, F, pf) > 0) {
    int k = 0;
    while (x.pe.host[k] == x.pe.host[k + 1]) k++;
    const double *P = x.pe.pts_G + 3 * k, *o = x.K.X_GH[x.pe.host[k]].p, *f = pf[0].f;
    const double r[3] = {P[0] - o[0], P[1] - o[1], P[2] - o[2]};
    CHECK(pf[0].host == x.pe.host[k]);
    CHECK_NEAR(pf[0].moment[0], r[1] * f[2] - r[2] * f[1], 1e-12, 0); /* same products */
    CHECK_NEAR(pf[0].moment[1], r[2] * f[0] - r[0] * f[2], 1e-12, 0);
    CHECK_NEAR(pf[0].moment[2], r[0] * f[1] - r[1] * f[0], 1e-12, 0);
  }
  unload(&x);
}

static void pull(void) {
  /* points (0,0,0) on segment 0, (3,4,0) on segment 1, (3,4,12) on segment 2; set {1} */
  double pts[9] = {0, 0, 0, 3, 4, 0, 3, 4, 12};
  int host[3] = {0, 1, 2};
  dyn_path pe;
  memset(&pe, 0, sizeof pe);
  pe.n = 3;
  pe.pts_G = pts;
  pe.host = host;
  const char in[3] = {0, 1, 0};
  double M[3];
  dyn_path_pull(&pe, 10.0, in, M);
  /* point 1 is pulled back along -(3,4,0)/5 and on along (0,0,12)/12 */
  CHECK_NEAR(M[0], -6.0, 1e-14, 0);
  CHECK_NEAR(M[1], -8.0, 1e-14, 0);
  CHECK_NEAR(M[2], 10.0, 1e-14, 0);
  const char in2[3] = {0, 1, 1}; /* only the first piece crosses */
  dyn_path_pull(&pe, 10.0, in2, M);
  CHECK_NEAR(M[0], -6.0, 1e-14, 0);
  CHECK_NEAR(M[1], -8.0, 1e-14, 0);
  CHECK_NEAR(M[2], 0.0, 1e-14, 0);
  dyn_path_pull(&pe, 0.0, in, M);
  CHECK(M[0] == 0 && M[1] == 0 && M[2] == 0);
}

int main(void) {
  virtual_work();
  pull();
  return check_summary();
}
