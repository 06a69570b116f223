/* wrap_torus_test.c -- torus wrap objects (src/model/wrap.c, docs/formats.md#wrap-objects):
 *  1. a path in a meridian plane of the torus: by the mirror symmetry across that plane the
 *     path stays in it and wraps the tube's circle (centre at r_out, radius r_in) on the side
 *     facing the axis; length and tangent points against the hand plane construction, also
 *     with the whole case turned about the torus axis;
 *     a line crossing the outer face or passing clear outside the ring is held in the ring
 *     (SIMM's torus is always threaded) and checked the same way;
 *  2. no wrap for lines through the hole clear of the tube;
 *  3. tests/model/fixtures/wrapring (a muscle threading a tilted ring on a pin chain):
 *     r = -dL/dq by central differences at 100 random poses, and the muscle wraps at a share
 *     of them. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "model/model.h"
#include "model_fixture.h"

#define PI 3.14159265358979323846

static dyn_mwrap torus(double r_in, double r_out) {
  dyn_mwrap w;
  memset(&w, 0, sizeof w);
  w.type = DYN_WRAPOBJ_TORUS;
  w.radius[0] = r_in;
  w.radius[1] = r_out;
  w.quad_axis = -1;
  w.active = 1;
  dyn_xform_identity(&w.X_SW);
  return w;
}

static double dist(const double a[3], const double b[3]) {
  return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
              (a[2] - b[2]) * (a[2] - b[2]));
}

/* distance of a point from the torus surface (tube radius r, ring radius R) */
static double off_surface(const double T[3], double r, double R) {
  return fabs(hypot(hypot(T[0], T[1]) - R, T[2]) - r);
}

/* 1. r_in = 0.02, r_out = 0.05; P = (px, 0, pz), S = (sx, 0, sz) in the xz plane. In that
 * plane the tube is the circle centred at C = (0.05, 0) of radius r = 0.02; P' = P - C,
 * S' = S - C with P' above (z > 0) and S' below. Hand plane wrap on the axis side (through
 * -x): tangent lengths sqrt(d^2 - r^2), half-angles b = acos(r / d), the angle D from P' to S'
 * through -x, D = atan2(S'z, S'x) + 2 pi - atan2(P'z, P'x), arc r (D - bP - bS). Checked also
 * with the whole case turned about the torus axis. */
static void meridian_case(double px, double pz, double sx, double sz) {
  const double r = 0.02, R = 0.05;
  const dyn_mwrap w = torus(r, R);
  const double Pp[2] = {px - R, pz}, Sp[2] = {sx - R, sz};
  const double dP = hypot(Pp[0], Pp[1]), dS = hypot(Sp[0], Sp[1]);
  const double D = atan2(Sp[1], Sp[0]) + 2 * PI - atan2(Pp[1], Pp[0]);
  const double phi = D - acos(r / dP) - acos(r / dS);
  const double L_hand = sqrt(dP * dP - r * r) + sqrt(dS * dS - r * r) + r * phi;
  CHECK(phi > 0.1);  /* the case does wrap, by a good margin */
  for (int k = 0; k < 5; k++) {
    const double be = 0.7 * k, c = cos(be), s = sin(be);
    const double P[3] = {px * c, px * s, pz}, S[3] = {sx * c, sx * s, sz};
    double T1[3], T2[3], arc = 0;
    CHECK(dyn_wrap_solve(&w, P, S, T1, T2, &arc));
    /* 1e-12 m: the ring angle is found to ~1e-8 rad at a maximum of the length, which moves
     * the length by ~1e-17 m; the rest is round-off of the same plane construction */
    CHECK_NEAR(arc, r * phi, 1e-12, 0);
    CHECK_NEAR(dist(P, T1) + arc + dist(T2, S), L_hand, 1e-12, 0);
    /* tangent points on the torus, in the plane of P and S (1e-8 m: at a flat maximum the
     * search finds the ring angle to ~sqrt(eps L / E'') ~ 1e-7 rad, times 0.05 m) */
    CHECK_NEAR(off_surface(T1, r, R), 0, 1e-8, 0);
    CHECK_NEAR(off_surface(T2, r, R), 0, 1e-8, 0);
    CHECK_NEAR(-s * T1[0] + c * T1[1], 0, 1e-8, 0);
    CHECK_NEAR(-s * T2[0] + c * T2[1], 0, 1e-8, 0);
    /* on the axis side of the tube */
    CHECK(hypot(T1[0], T1[1]) < R && hypot(T2[0], T2[1]) < R);
  }
}

static void meridian(void) {
  meridian_case(0.04, 0.08, 0.035, -0.06);  /* the line cuts the tube's axis-side face */
  meridian_case(0.065, 0.1, 0.065, -0.1);   /* cuts the outer face: held in the ring */
  meridian_case(0.1, 0.1, 0.1, -0.1);       /* clear outside: held in the ring (SIMM) */
}

/* 2. straight lines through the hole, clear of the tube, do not wrap */
static void no_wrap(void) {
  const dyn_mwrap w = torus(0.02, 0.05);
  double T1[3], T2[3], arc;
  const double P1[3] = {0, 0, 0.1}, S1[3] = {0.01, 0, -0.1};
  const double P2[3] = {0.025, 0.01, 0.1}, S2[3] = {-0.02, -0.01, -0.1};
  CHECK(!dyn_wrap_solve(&w, P1, S1, T1, T2, &arc));
  CHECK(!dyn_wrap_solve(&w, P2, S2, T1, T2, &arc));
}

static double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

/* 3. h = 1e-7 rad: truncation h^2 L''' ~ 1e-14 m, round-off (1e-17 m of the ring-angle search
 * plus 1e-16 m) / h ~ 1e-9 m; a difference straddling the wrap boundary (C1 there) errs by at
 * most ~ L'' h / 2 ~ 5e-8 m; bound 1e-7 m (the issue's). */
static void ring_fd(unsigned seed, int *nwrapped, int *nposes) {
  fixture x;
  if (!load(&x, "tests/model/fixtures/wrapring.jnt", "tests/model/fixtures/wrapring.msl")) return;
  const int nq = x.m.nq;
  double q[4], qq[4], r[4];
  CHECK(nq == 2);
  for (int trial = 0; trial < 100; trial++) {
    for (int j = 0; j < nq; j++) q[j] = urand(&seed, x.m.q[j].range[0], x.m.q[j].range[1]);
    for (int im = 0; im < x.m.nmuscle; im++) {
      length(&x, im, q);
      for (int k = 0; k < x.pe.n; k++) {
        if (x.pe.wrapuse[k] >= 0) {
          nwrapped[im]++;
          break;
        }
      }
      nposes[im]++;
      dyn_path_moment_arms(&x.m, &x.K, &x.pe, r);
      for (int j = 0; j < nq; j++) {
        const double h = 1e-7;
        memcpy(qq, q, (size_t)nq * sizeof *q);
        qq[j] = q[j] + h;
        const double lp = length(&x, im, qq);
        qq[j] = q[j] - h;
        const double lm = length(&x, im, qq);
        CHECK_NEAR(r[j], -(lp - lm) / (2 * h), 1e-7, 0);
      }
    }
  }
  unload(&x);
}

int main(void) {
  meridian();
  no_wrap();
  int nw[2] = {0, 0}, np[2] = {0, 0};
  ring_fd(1u, nw, np);
  ring_fd(20261216u, nw, np);
  for (int im = 0; im < 2; im++) {
    printf("wrapring muscle %d: wrapped at %d of %d poses\n", im, nw[im], np[im]);
  }
  /* the threading muscle wraps at some poses and not at others */
  CHECK(nw[0] > np[0] / 10 && nw[0] < np[0]);
  return check_summary();
}
