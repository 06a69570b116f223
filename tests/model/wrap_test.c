/* wrap_test.c -- src/model/wrap.c without Simbody (issue 14):
 *  1. a string over a fixed cylinder (tests/model/fixtures/wrapfixed): length and moment arm
 *     against the hand closed form over a sweep of the pin angle, through the angles where
 *     wrapping starts and stops;
 *  2. the same over a fixed sphere, the string out of the plane of the pin;
 *  3. quadrant +x: a cylinder that must not wrap from the -x side (it wraps the +x way, also
 *     when the straight line passes clear on the -x side; never when it passes clear of +x);
 *  4. an ellipsoid with equal radii equals the sphere;
 *  4a. an ellipsoid with unequal radii (geodesic shooting): ends in a principal plane give the
 *     arc of the plane ellipse, checked against Simpson quadrature of its arc length; tangent
 *     points on the surface with the straight pieces tangent there; a nearly round ellipsoid
 *     agrees with the sphere;
 *  4b. the wrap frame's orientation from xyz_space_rotation, xyz_body_rotation and
 *     rotationaxis + rotationangle against hand-multiplied matrices, and it survives the
 *     writer (which writes xyz_body_rotation);
 *  5. tests/model/fixtures/wraplimb (shoulder, elbow, knee, patella; two objects meeting on one
 *     piece): r = -dL/dq by central differences at 100 random poses, for several seeds, on
 *     every muscle; and each muscle does wrap at a share of those poses. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "model/model.h"
#include "model_fixture.h"

#define PI 3.14159265358979323846

static int wrapped(const dyn_path *pe) {
  for (int k = 0; k < pe->n; k++) {
    if (pe->wrapuse[k] >= 0) return 1;
  }
  return 0;
}

/* 1. cylinder radius R = 0.04 about z at the origin; P = (0.1, 0, 0.02) fixed, S = Rz(q)
 * (0.08, 0, -0.03). In the xy projection the angle between P and S is D = |q| (|q| < pi), the
 * tangent half-angles are bP = acos(R/0.1), bS = acos(R/0.08); the string is straight while
 * D <= bP + bS, else it is the two tangents plus the arc R (D - bP - bS). Unrolled onto the
 * plane the helical path is straight, so L = sqrt(L2^2 + dz^2), dz = -0.05, where L2 is the
 * projected length (law of cosines when straight). r = -dL/dq = -(L2/L) dL2/dq. */
static void cylinder_sweep(void) {
  fixture x;
  if (!load(&x, "tests/model/fixtures/wrapfixed.jnt", "tests/model/fixtures/wrapfixed.msl")) {
    return;
  }
  const double R = 0.04, dP = 0.1, dS = 0.08, dz = -0.05;
  const double bP = acos(R / dP), bS = acos(R / dS), on = bP + bS;
  /* a sweep from -3.1 to 3.1 rad plus the two boundary angles and their neighbours */
  double qs[80];
  int nqs = 0;
  for (int i = 0; i <= 61; i++) qs[nqs++] = -3.1 + 6.2 * i / 61.0;
  const double edge[] = {on, -on, on + 1e-9, on - 1e-9, -on + 1e-9, -on - 1e-9, on + 1e-4,
                         on - 1e-4};
  for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++) qs[nqs++] = edge[i];
  int nwrap = 0, nstraight = 0;
  for (int i = 0; i < nqs; i++) {
    const double q = qs[i], D = fabs(q), sg = q < 0 ? -1 : 1;
    double L2, dL2;
    if (D <= on) {
      L2 = sqrt(dP * dP + dS * dS - 2 * dP * dS * cos(D));
      dL2 = sg * dP * dS * sin(D) / L2;
    } else {
      L2 = sqrt(dP * dP - R * R) + sqrt(dS * dS - R * R) + R * (D - on);
      dL2 = sg * R;
    }
    const double L = hypot(L2, dz), r_ref = -(L2 / L) * dL2;
    double r[1];
    /* 1e-9 m: the bound; the closed form and the code differ only in round-off
     * (~1e-16 m) except within 1e-9 rad of the boundary, where the two branches agree to
     * second order (the tangent-line limit) */
    CHECK_NEAR(length(&x, 0, &q), L, 1e-9, 0);
    dyn_path_moment_arms(&x.m, &x.K, &x.pe, r);
    CHECK_NEAR(r[0], r_ref, 1e-9, 0);
    if (wrapped(&x.pe)) {
      nwrap++;
    } else {
      nstraight++;
    }
  }
  CHECK(nwrap > 10 && nstraight > 10);  /* the sweep saw both regimes */
  /* the boundary: the length's slope continuous (the tangent line): one-sided slopes over
   * 1e-7 rad agree to the curvature term, |L''| h ~ 1e-8 m */
  {
    const double h = 1e-7, qa = on - h, qb = on + h, q0 = on;
    const double s1 = (length(&x, 0, &q0) - length(&x, 0, &qa)) / h;
    const double s2 = (length(&x, 0, &qb) - length(&x, 0, &q0)) / h;
    CHECK_NEAR(s1, s2, 1e-6, 0);
  }
  unload(&x);
}

/* 2. sphere radius R = 0.035 at the origin; P = (0.06, 0.02, 0.03) fixed, S = Rz(q) S0,
 * S0 = (0.05, -0.03, -0.04). The string lies in the plane of the centre, P and S; with D the
 * angle between P and S (cos D = P.S / |P||S|) it is straight while D <= bP + bS, else
 * L = sqrt(|P|^2 - R^2) + sqrt(|S|^2 - R^2) + R (D - bP - bS). dS/dq = z x S, so
 * dD/dq = -P.(z x S) / (|P||S| sin D) and straight dL/dq = (S - P).(z x S) / L. */
static void sphere_sweep(void) {
  fixture x;
  if (!load(&x, "tests/model/fixtures/wrapfixed.jnt", "tests/model/fixtures/wrapfixed.msl")) {
    return;
  }
  const double R = 0.035, P[3] = {0.06, 0.02, 0.03}, S0[3] = {0.05, -0.03, -0.04};
  const double nP = sqrt(P[0] * P[0] + P[1] * P[1] + P[2] * P[2]);
  const double nS = sqrt(S0[0] * S0[0] + S0[1] * S0[1] + S0[2] * S0[2]);
  const double on = acos(R / nP) + acos(R / nS);
  int nwrap = 0, nstraight = 0;
  double prevD = 0, qprev = 0;
  for (int i = 0; i <= 400; i++) {
    const double q = -PI + 2 * PI * i / 400.0, c = cos(q), s = sin(q);
    const double S[3] = {c * S0[0] - s * S0[1], s * S0[0] + c * S0[1], S0[2]};
    const double zxS[3] = {-S[1], S[0], 0};
    const double cD = (P[0] * S[0] + P[1] * S[1] + P[2] * S[2]) / (nP * nS), D = acos(cD);
    double L, dL;
    if (D <= on) {
      const double d[3] = {S[0] - P[0], S[1] - P[1], S[2] - P[2]};
      L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      dL = (d[0] * zxS[0] + d[1] * zxS[1]) / L;
    } else {
      L = sqrt(nP * nP - R * R) + sqrt(nS * nS - R * R) + R * (D - on);
      dL = -R * (P[0] * zxS[0] + P[1] * zxS[1]) / (nP * nS * sin(D));
    }
    double r[1];
    /* 1e-9 m as for the cylinder (round-off apart from the acos near D = pi, not reached:
     * D stays below 2.95 rad here) */
    CHECK_NEAR(length(&x, 1, &q), L, 1e-9, 0);
    dyn_path_moment_arms(&x.m, &x.K, &x.pe, r);
    CHECK_NEAR(r[0], -dL, 1e-9, 0);
    if (wrapped(&x.pe)) {
      nwrap++;
    } else {
      nstraight++;
    }
    /* where D crosses the boundary: bisect for the angle and check the length there from both
     * sides (the two branches meet: continuity, 1e-12 m) */
    if (i > 0 && (prevD - on) * (D - on) < 0) {
      double a = qprev, b = q;
      for (int it = 0; it < 60; it++) {
        const double mq = 0.5 * (a + b), cm = cos(mq), sm = sin(mq);
        const double Sm[3] = {cm * S0[0] - sm * S0[1], sm * S0[0] + cm * S0[1], S0[2]};
        const double Dm =
            acos((P[0] * Sm[0] + P[1] * Sm[1] + P[2] * Sm[2]) / (nP * nS));
        if ((Dm - on) * (prevD - on) > 0) {
          a = mq;
        } else {
          b = mq;
        }
      }
      const double La = length(&x, 1, &a), Lb = length(&x, 1, &b);
      CHECK_NEAR(La, Lb, 1e-12, 0);
    }
    prevD = D;
    qprev = q;
  }
  CHECK(nwrap > 20 && nstraight > 20);
  unload(&x);
}

static dyn_mwrap make_wrap(dyn_wrap_type type, double r, int axis, int sign) {
  dyn_mwrap w;
  memset(&w, 0, sizeof w);
  w.type = type;
  w.radius[0] = w.radius[1] = w.radius[2] = r;
  w.quad_axis = axis;
  w.quad_sign = sign;
  w.active = 1;
  dyn_xform_identity(&w.X_SW);
  return w;
}

static double path_len(const double P[3], const double T1[3], const double T2[3],
                       const double S[3], double arc) {
  double a = 0, b = 0;
  for (int i = 0; i < 3; i++) {
    a += (T1[i] - P[i]) * (T1[i] - P[i]);
    b += (S[i] - T2[i]) * (S[i] - T2[i]);
  }
  return sqrt(a) + arc + sqrt(b);
}

/* 3. unit cylinder, P = (x0, 3, 0), S = (x0, -3, 0): the two arcs around +x and -x. P is at
 * polar angle aP = atan2(3, x0), S at -aP; the arc around +x spans 2 aP, around -x 2 pi - 2 aP,
 * minus 2 b, b = acos(1/|P|) (hand geometry). */
static void quadrant(void) {
  const dyn_mwrap plus_x = make_wrap(DYN_WRAPOBJ_CYLINDER, 1.0, 0, +1);
  const dyn_mwrap all = make_wrap(DYN_WRAPOBJ_CYLINDER, 1.0, -1, 0);
  int seen_far = 0, seen_cross = 0, seen_clear = 0;
  for (int i = 0; i <= 60; i++) {
    const double x0 = -3.0 + 6.0 * i / 60.0 + 1e-3;  /* avoid x0 = 0 exactly (tie) */
    const double P[3] = {x0, 3, 0}, S[3] = {x0, -3, 0}, d = hypot(x0, 3);
    const double aP = atan2(3, x0), b = acos(1 / d), lt = 2 * sqrt(d * d - 1);
    double T1[3], T2[3], arc;
    const int w = dyn_wrap_solve(&plus_x, P, S, T1, T2, &arc);
    /* quadrant +x: wraps exactly while the +x arc is positive (x0 < 1), and then on +x */
    CHECK(w == (2 * aP - 2 * b > 0));
    if (w) {
      CHECK(T1[0] >= -1e-12 && T2[0] >= -1e-12);
      CHECK_NEAR(arc, 2 * aP - 2 * b, 1e-12, 0);  /* round-off of the same angles */
      CHECK_NEAR(path_len(P, T1, T2, S, arc), lt + 2 * aP - 2 * b, 1e-12, 0);
      if (x0 < -1) seen_far++;  /* the line clears the -x side: wraps the far (+x) way */
      if (fabs(x0) < 1) seen_cross++;
    } else {
      seen_clear++;
    }
    /* no quadrant: the shorter arc, only where the line crosses the cylinder */
    const int wa = dyn_wrap_solve(&all, P, S, T1, T2, &arc);
    CHECK(wa == (fabs(x0) < 1));
    if (wa) {
      const double phi = fmin(2 * aP, 2 * PI - 2 * aP) - 2 * b;
      CHECK_NEAR(arc, phi, 1e-12, 0);
      CHECK(x0 < 0 ? T1[0] < 0 : T1[0] > 0);
    }
  }
  CHECK(seen_far > 0 && seen_cross > 0 && seen_clear > 0);
}

/* 4. an ellipsoid with three equal radii is the sphere: same tangent points and arc (exactly:
 * the same construction) at random ends, and also when an end is inside (no wrap) */
static void ellipsoid_sphere(void) {
  const dyn_mwrap e = make_wrap(DYN_WRAPOBJ_ELLIPSOID, 0.7, -1, 0);
  const dyn_mwrap s = make_wrap(DYN_WRAPOBJ_SPHERE, 0.7, -1, 0);
  unsigned seed = 3;
  int nw = 0;
  for (int t = 0; t < 200; t++) {
    double P[3], S[3], a1[3], a2[3], b1[3], b2[3], arc_e = -1, arc_s = -2;
    for (int i = 0; i < 3; i++) {
      seed = seed * 1103515245u + 12345u;
      P[i] = -2 + 4 * ((seed >> 8) & 0xffff) / 65535.0;
      seed = seed * 1103515245u + 12345u;
      S[i] = -2 + 4 * ((seed >> 8) & 0xffff) / 65535.0;
    }
    const int we = dyn_wrap_solve(&e, P, S, a1, a2, &arc_e);
    const int ws = dyn_wrap_solve(&s, P, S, b1, b2, &arc_s);
    CHECK(we == ws);
    if (we && ws) {
      nw++;
      CHECK(arc_e == arc_s);
      for (int i = 0; i < 3; i++) CHECK(a1[i] == b1[i] && a2[i] == b2[i]);
      /* and the tangent points are on the sphere with the tangents perpendicular to the
       * radius there (independent of the construction; 1e-12: round-off) */
      double r1 = 0, t1 = 0;
      for (int i = 0; i < 3; i++) {
        r1 += a1[i] * a1[i];
        t1 += a1[i] * (a1[i] - P[i]);
      }
      CHECK_NEAR(sqrt(r1), 0.7, 1e-12, 0);
      CHECK_NEAR(t1, 0, 1e-12, 0);
    }
  }
  CHECK(nw > 10);
}

/* 4b. orientations (tests/model/fixtures/wrapfixed.jnt): with Rx(90) = [1 0 0; 0 0 -1; 0 1 0]
 * and Ry(90) = [0 0 1; 0 1 0; -1 0 0], space 90 90 0 is Ry Rx = [0 1 0; 0 0 -1; -1 0 0], body
 * 90 90 0 is Rx Ry = [0 0 1; 1 0 0; 0 1 0], and 90 deg about z is [0 -1 0; 1 0 0; 0 0 1]. */
static void orientations(void) {
  dyn_jnt_file j, b;
  dyn_error err;
  CHECK_STATUS(dyn_jnt_read("tests/model/fixtures/wrapfixed.jnt", &j, &err), DYN_OK);
  if (err.code) return;
  const double ref[3][9] = {{0, 1, 0, 0, 0, -1, -1, 0, 0},
                            {0, 0, 1, 1, 0, 0, 0, 1, 0},
                            {0, -1, 0, 1, 0, 0, 0, 0, 1}};
  CHECK(j.nwrap == 5);
  char path[] = "/tmp/dyn_wrapjntXXXXXX";
  const int fd = mkstemp(path);
  if (fd >= 0) close(fd);
  CHECK_STATUS(dyn_jnt_write(path, &j, &err), DYN_OK);
  CHECK_STATUS(dyn_jnt_read(path, &b, &err), DYN_OK);
  remove(path);
  for (int i = 0; i < 3 && j.nwrap == 5 && b.nwrap == 5; i++) {
    /* 1e-15: sines and cosines of 90 deg; 1e-9 after the writer's %.10g angles */
    for (int k = 0; k < 9; k++) CHECK_NEAR(j.wraps[2 + i].R[k], ref[i][k], 1e-15, 0);
    for (int k = 0; k < 9; k++) CHECK_NEAR(b.wraps[2 + i].R[k], ref[i][k], 1e-9, 0);
  }
  if (j.nwrap == 5 && b.nwrap == 5) {
    const dyn_jnt_wrap *w = &j.wraps[3], *v = &b.wraps[3];
    CHECK(w->quadrant_axis == 1 && w->quadrant_sign == -1 && !w->active);
    CHECK(w->method == DYN_WRAP_AXIAL);
    CHECK(v->quadrant_axis == 1 && v->quadrant_sign == -1 && !v->active);
    CHECK(v->method == DYN_WRAP_AXIAL);
    CHECK(j.wraps[0].quadrant_axis == -1 && j.wraps[0].active);
    CHECK(j.wraps[0].method == DYN_WRAP_HYBRID);
  }
  dyn_jnt_free(&b);
  dyn_jnt_free(&j);
}

/* Simpson's rule for the arc of the ellipse (a cos t, b sin t) from t0 to t1 (20000 panels:
 * error ~ h^4 times the fourth derivative, ~1e-19 m) */
static double ellipse_arc(double a, double b, double t0, double t1) {
  const int n = 20000;
  const double h = (t1 - t0) / n;
  double s = 0;
  for (int i = 0; i <= n; i++) {
    const double t = t0 + i * h, f = sqrt(a * a * sin(t) * sin(t) + b * b * cos(t) * cos(t));
    s += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
  }
  return s * h / 3;
}

/* on the surface (1e-10 in F = sum x^2/a^2 - 1: T2 ends an RK4 integration that drifts off
 * the surface by ~1e-11, i.e. ~3e-13 m) and (T - E) normal to the surface there (1e-9: the
 * residual bound of the iteration, 1e-12, times the lengths) */
static void check_tangent(const double a[3], const double T[3], const double E[3]) {
  double f = 0, gn = 0, dn = 0, dot = 0;
  for (int i = 0; i < 3; i++) {
    const double g = T[i] / (a[i] * a[i]);
    f += T[i] * T[i] / (a[i] * a[i]);
    gn += g * g;
    dn += (T[i] - E[i]) * (T[i] - E[i]);
    dot += g * (T[i] - E[i]);
  }
  CHECK_NEAR(f, 1, 1e-10, 0);
  CHECK_NEAR(dot / sqrt(gn * dn), 0, 1e-9, 0);
}

static void ellipsoid_general(void) {
  dyn_mwrap w = make_wrap(DYN_WRAPOBJ_ELLIPSOID, 0.05, -1, 0);
  w.radius[1] = 0.03;
  w.radius[2] = 0.04;
  /* in the z = 0 principal plane: the shortest path stays in it (mirror symmetry), so the
   * surface part is the plane ellipse's arc between the tangent points */
  double T1[3], T2[3], arc;
  int nplane = 0;
  for (int k = 0; k < 12; k++) {
    /* the line crosses x = 0 at y = 0.0082 + 0.00145 k: inside, clear of the centre */
    const double P[3] = {0.12, 0.03 + 0.002 * k, 0}, S[3] = {-0.1, -0.01 + 0.001 * k, 0};
    if (!dyn_wrap_solve(&w, P, S, T1, T2, &arc)) continue;
    nplane++;
    CHECK_NEAR(T1[2], 0, 1e-12, 0);
    CHECK_NEAR(T2[2], 0, 1e-12, 0);
    double t0 = atan2(T1[1] / 0.03, T1[0] / 0.05), t1 = atan2(T2[1] / 0.03, T2[0] / 0.05);
    double dt = t1 - t0;  /* the path goes either way round: the shorter way, |dt| < pi */
    while (dt > PI) dt -= 2 * PI;
    while (dt < -PI) dt += 2 * PI;
    if (dt < 0) t0 = t1;
    t1 = t0 + fabs(dt);
    /* 1e-11 m: the RK4 geodesic (400 steps of ~1e-4 m over curvature ~60 /m) */
    CHECK_NEAR(arc, ellipse_arc(0.05, 0.03, t0, t1), 1e-11, 0);
    check_tangent(w.radius, T1, P);
    check_tangent(w.radius, T2, S);
  }
  CHECK(nplane == 12);
  /* off the principal planes: tangency at both ends, never shorter than the straight line */
  unsigned seed = 11;
  int ngen = 0;
  for (int t = 0; t < 40; t++) {
    double P[3], S[3];
    for (int i = 0; i < 3; i++) {
      seed = seed * 1103515245u + 12345u;
      P[i] = 0.12 * (((seed >> 8) & 0xffff) / 65535.0 - 0.5);
      seed = seed * 1103515245u + 12345u;
      S[i] = 0.12 * (((seed >> 8) & 0xffff) / 65535.0 - 0.5);
    }
    P[0] += 0.08;
    S[0] -= 0.08;
    if (!dyn_wrap_solve(&w, P, S, T1, T2, &arc)) continue;
    ngen++;
    check_tangent(w.radius, T1, P);
    check_tangent(w.radius, T2, S);
    double d = 0;
    for (int i = 0; i < 3; i++) d += (S[i] - P[i]) * (S[i] - P[i]);
    CHECK(path_len(P, T1, T2, S, arc) >= sqrt(d) - 1e-15);
  }
  CHECK(ngen >= 10);
  /* nearly round (radii 0.03, 0.03, 0.03 + 1e-10): the sphere's arc to ~1e-10 m */
  dyn_mwrap e = make_wrap(DYN_WRAPOBJ_ELLIPSOID, 0.03, -1, 0);
  const dyn_mwrap s = make_wrap(DYN_WRAPOBJ_SPHERE, 0.03, -1, 0);
  e.radius[2] = 0.03 + 1e-10;
  const double P[3] = {0.1, 0.03, 0.05}, S[3] = {-0.08, -0.02, -0.06};
  double a_e = 0, a_s = 0, U1[3], U2[3];
  CHECK(dyn_wrap_solve(&e, P, S, T1, T2, &a_e) && dyn_wrap_solve(&s, P, S, U1, U2, &a_s));
  CHECK_NEAR(a_e, a_s, 3e-10, 0);
}

static double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

/* 5. r = -dL/dq by central differences. h = 1e-7 (rad): truncation h^2 L''' ~ 1e-14 m,
 * round-off 1e-16 m / h ~ 1e-9 m; a difference straddling a wrap boundary (length C1 there,
 * L'' jumps by ~ lever^2 / R ~ 1 m) errs by at most ~ L'' h / 2 ~ 5e-8 m; bound 1e-7 m. */
/* poses where every wrap use of the muscle is engaged at once */
static int all_engaged(const dyn_path *pe, int nuse) {
  int seen = 0;
  for (int k = 0; k < pe->n; k++) {
    if (pe->wrapuse[k] >= 0) seen |= 1 << pe->wrapuse[k];
  }
  return seen == (1 << nuse) - 1;
}

static void limb_fd(unsigned seed, int *nwrapped, int *nposes, int *nboth) {
  fixture x;
  if (!load(&x, "tests/model/fixtures/wraplimb.jnt", "tests/model/fixtures/wraplimb.msl")) {
    return;
  }
  const int nq = x.m.nq;
  double q[8], qq[8], r[8];
  CHECK(nq <= 8);
  for (int trial = 0; trial < 100; trial++) {
    for (int j = 0; j < nq; j++) q[j] = urand(&seed, x.m.q[j].range[0], x.m.q[j].range[1]);
    for (int im = 0; im < x.m.nmuscle; im++) {
      length(&x, im, q);
      if (wrapped(&x.pe)) nwrapped[im]++;
      if (x.m.muscle[im].nwrap == 2 && all_engaged(&x.pe, 2)) nboth[im]++;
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

int main(int argc, char **argv) {
  cylinder_sweep();
  sphere_sweep();
  quadrant();
  ellipsoid_sphere();
  orientations();
  ellipsoid_general();
  /* several seeds; one more may be given on the command line */
  unsigned seeds[4] = {1u, 77u, 20261216u, 0};
  int nseed = 3;
  if (argc > 1) seeds[nseed++] = (unsigned)strtoul(argv[1], NULL, 10);
  int nw[16] = {0}, np[16] = {0}, nb[16] = {0};
  for (int i = 0; i < nseed; i++) limb_fd(seeds[i], nw, np, nb);
  /* every muscle of the limb model wraps at some poses and not at others (its wrap is
   * exercised, boundaries included) */
  for (int im = 0; im < 9; im++) {
    printf("wraplimb muscle %d: wrapped at %d of %d poses, both objects at %d\n", im, nw[im],
           np[im], nb[im]);
    CHECK(nw[im] > np[im] / 10);
  }
  /* vasti (knee front, then the patella sphere, on separate ranges) and hams (two objects on
   * one piece: the settling iteration) have both objects engaged at some poses */
  CHECK(nb[5] > 0 && nb[6] > 0);
  return check_summary();
}
