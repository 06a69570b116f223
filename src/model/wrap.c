/* wrap.c -- muscle wrapping over SIMM wrap objects (docs/formats.md#wrap-objects).
 *
 * A wrap object acts on one straight piece P-S of a muscle's path. When the piece would cross
 * the surface (or, with a quadrant, pass on the forbidden side), the piece becomes the taut
 * path P -> T1, the shortest surface curve T1 -> T2, T2 -> S. T1 and T2 become points of the
 * path fixed in the wrap object's segment (index -1), so the existing gradient, moment-arm and
 * force code applies to them unchanged: the path is the shortest one, so moving T1 and T2 along
 * the surface changes the length only to second order, and the length's derivative is that of
 * the path with T1 and T2 held in the wrap segment (envelope theorem). The arc T1-T2 lies on
 * one body and transmits no force of its own; the forces at T1 and T2 are the surface's load.
 *
 * Closed forms (wrap frame W; the plane problem is a circle of radius R, P at distance dP,
 * tangent half-angle bP = acos(R/dP), likewise S):
 *   sphere: the path lies in the plane of the centre, P and S; on the side going the angle
 *     D (0 <= D < 2 pi) from P to S, the arc is phi = D - bP - bS; it wraps while phi > 0.
 *   cylinder (axis z, infinite): the same circle problem in the xy projection; unrolled, the
 *     taut path is a straight line, so z grows in proportion to the projected length.
 * At phi = 0 the wrapped path is the straight line tangent to the surface, so the length and
 * its first derivative are continuous where wrapping starts and stops.
 *   ellipsoid (unequal radii): geodesic shooting, Newton on two unknowns to 1e-12 (below).
 *   torus: SIMM's cylinder at the binding ring angle, golden-section search (below).
 */
#include <math.h>
#include <string.h>

#include "model/model.h"

#define WRAP_PI 3.14159265358979323846
#define WRAP_ITER_MAX 200    /* passes of the adjacent-objects iteration */
#define WRAP_ITER_TOL 1e-13  /* m: tangent points moved less than this in one pass */

static double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

static double dist3(const double a[3], const double b[3]) {
  const double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  return sqrt(dot3(d, d));
}

/* the circle problem on one side: +1 counter-clockwise (angles increasing), -1 clockwise.
 * P at polar angle aP, S at aP + dccw (0 <= dccw < 2 pi). */
static void circle_side(double R, double dP, double dS, double aP, double dccw, int side,
                        double *th1, double *th2, double *phi) {
  const double bP = acos(R / dP), bS = acos(R / dS);
  if (side > 0) {
    *phi = dccw - bP - bS;
    *th1 = aP + bP;
    *th2 = aP + dccw - bS;
  } else {
    *phi = (2 * WRAP_PI - dccw) - bP - bS;
    *th1 = aP - bP;
    *th2 = aP + dccw + bS - 2 * WRAP_PI;
  }
}

/* the side to wrap on, in the plane spanned by the unit vectors u, v (wrap frame): the
 * quadrant's side (the arc whose midpoint lies further along the quadrant axis), else the
 * shorter arc; returns +1/-1 and the angles of that side */
static int choose_side(const dyn_mwrap *w, const double u[3], const double v[3], double R,
                       double dP, double dS, double aP, double dccw, double *th1, double *th2,
                       double *phi) {
  double t1[2], t2[2], ph[2];
  circle_side(R, dP, dS, aP, dccw, +1, &t1[0], &t2[0], &ph[0]);
  circle_side(R, dP, dS, aP, dccw, -1, &t1[1], &t2[1], &ph[1]);
  int pick = ph[0] <= ph[1] ? 0 : 1;
  if (w->quad_axis >= 0 && w->quad_axis < 3) {
    double score[2];
    for (int i = 0; i < 2; i++) {
      const double tm = 0.5 * (t1[i] + t2[i]);
      score[i] = w->quad_sign * (cos(tm) * u[w->quad_axis] + sin(tm) * v[w->quad_axis]);
    }
    /* ties (the quadrant axis normal to the plane of wrapping): the shorter arc */
    if (fabs(score[0] - score[1]) > 1e-12) pick = score[0] > score[1] ? 0 : 1;
  }
  *th1 = t1[pick];
  *th2 = t2[pick];
  *phi = ph[pick];
  return pick ? -1 : 1;
}

static int solve_sphere(const dyn_mwrap *w, double R, const double P[3], const double S[3],
                        double T1[3], double T2[3], double *arc) {
  const double dP = sqrt(dot3(P, P)), dS = sqrt(dot3(S, S));
  if (!(dP > R) || !(dS > R)) return 0;  /* an end on or inside the surface: no wrap */
  double n[3], u[3], v[3];
  cross3(P, S, n);
  double nn = sqrt(dot3(n, n));
  if (nn < 1e-12 * dP * dS) {
    /* P, centre and S on one line: any plane through them; take the one holding the
     * quadrant axis (or the W axis least aligned with P) */
    int a = w->quad_axis;
    if (a < 0) {
      a = 0;
      for (int i = 1; i < 3; i++) {
        if (fabs(P[i]) < fabs(P[a])) a = i;
      }
    }
    const double e[3] = {a == 0, a == 1, a == 2};
    cross3(P, e, n);
    nn = sqrt(dot3(n, n));
    if (!(nn > 0)) {
      const double e2[3] = {a == 1, a == 2, a == 0};
      cross3(P, e2, n);
      nn = sqrt(dot3(n, n));
    }
  }
  for (int i = 0; i < 3; i++) {
    n[i] /= nn;
    u[i] = P[i] / dP;
  }
  cross3(n, u, v);
  double dccw = atan2(dot3(S, v), dot3(S, u));
  if (dccw < 0) dccw += 2 * WRAP_PI;
  double th1, th2, phi;
  choose_side(w, u, v, R, dP, dS, 0.0, dccw, &th1, &th2, &phi);
  if (!(phi > 0)) return 0;
  for (int i = 0; i < 3; i++) {
    T1[i] = R * (cos(th1) * u[i] + sin(th1) * v[i]);
    T2[i] = R * (cos(th2) * u[i] + sin(th2) * v[i]);
  }
  *arc = R * phi;
  return 1;
}

static int solve_cylinder(const dyn_mwrap *w, const double P[3], const double S[3],
                          double T1[3], double T2[3], double *arc) {
  const double R = w->radius[0];
  const double dP = hypot(P[0], P[1]), dS = hypot(S[0], S[1]);
  if (!(dP > R) || !(dS > R)) return 0;
  const double u[3] = {1, 0, 0}, v[3] = {0, 1, 0};
  const double aP = atan2(P[1], P[0]);
  double dccw = atan2(P[0] * S[1] - P[1] * S[0], P[0] * S[0] + P[1] * S[1]);
  if (dccw < 0) dccw += 2 * WRAP_PI;
  double th1, th2, phi;
  choose_side(w, u, v, R, dP, dS, aP, dccw, &th1, &th2, &phi);
  if (!(phi > 0)) return 0;
  /* unrolled: z proportional to the projected length along the path */
  const double l1 = sqrt(dP * dP - R * R), l2 = sqrt(dS * dS - R * R), la = R * phi;
  const double lp = l1 + la + l2, dz = S[2] - P[2];
  T1[0] = R * cos(th1);
  T1[1] = R * sin(th1);
  T1[2] = P[2] + dz * l1 / lp;
  T2[0] = R * cos(th2);
  T2[1] = R * sin(th2);
  T2[2] = P[2] + dz * (l1 + la) / lp;
  *arc = hypot(la, T2[2] - T1[2]);
  return 1;
}

/* ---- ellipsoid: geodesic shooting ------------------------------------------------------- */

/* With radii a, the surface F = sum x_i^2 / a_i^2 - 1 = 0. A geodesic (unit speed) obeys
 * x'' = -(x' . H x' / |g|^2) g with g = (x_i / a_i^2), H = diag(1 / a_i^2) (F's gradient and
 * Hessian over 2). The tangent points from P form the plane section sum x_i P_i / a_i^2 = 1
 * (P's horizon); in coordinates scaled by 1/a it is a circle on the unit sphere, so T1 is one
 * angle theta. From T1 the geodesic starts along T1 - P; after length s it must end at T2 on
 * S's horizon, heading at S. Newton on (theta, s) solves those two conditions. */
#define ELL_STEPS 400      /* RK4 steps over the geodesic */
#define ELL_TOL 1e-12      /* both residuals (dimensionless) */
#define ELL_ITER 60

typedef struct ell {
  double a[3], P[3], S[3];
  double c[3], e1[3], e2[3], rho;  /* P's horizon circle, scaled coordinates */
} ell;

static void ell_rhs(const double a[3], const double y[6], double dy[6]) {
  double g[3], vhv = 0, gg = 0;
  for (int i = 0; i < 3; i++) {
    const double ia = 1.0 / (a[i] * a[i]);
    g[i] = y[i] * ia;
    vhv += y[3 + i] * y[3 + i] * ia;
    gg += g[i] * g[i];
  }
  for (int i = 0; i < 3; i++) {
    dy[i] = y[3 + i];
    dy[3 + i] = -(vhv / gg) * g[i];
  }
}

static void ell_t1(const ell *E, double th, double T1[3]) {
  for (int i = 0; i < 3; i++) {
    T1[i] = E->a[i] * (E->c[i] + E->rho * (cos(th) * E->e1[i] + sin(th) * E->e2[i]));
  }
}

/* shoot from theta over length s: residuals r[2], end point and unit tangent */
static void ell_shoot(const ell *E, double th, double s, double T1[3], double T2[3],
                      double t[3], double r[2]) {
  double y[6], k1[6], k2[6], k3[6], k4[6], yt[6];
  ell_t1(E, th, T1);
  const double d = dist3(E->P, T1);
  for (int i = 0; i < 3; i++) {
    y[i] = T1[i];
    y[3 + i] = (T1[i] - E->P[i]) / d;
  }
  const double h = s / ELL_STEPS;
  for (int n = 0; n < ELL_STEPS; n++) {
    ell_rhs(E->a, y, k1);
    for (int i = 0; i < 6; i++) yt[i] = y[i] + 0.5 * h * k1[i];
    ell_rhs(E->a, yt, k2);
    for (int i = 0; i < 6; i++) yt[i] = y[i] + 0.5 * h * k2[i];
    ell_rhs(E->a, yt, k3);
    for (int i = 0; i < 6; i++) yt[i] = y[i] + h * k3[i];
    ell_rhs(E->a, yt, k4);
    for (int i = 0; i < 6; i++) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  double n[3], w[3], nxt[3], vn = sqrt(dot3(y + 3, y + 3)), gn = 0, h1 = 0;
  for (int i = 0; i < 3; i++) {
    T2[i] = y[i];
    t[i] = y[3 + i] / vn;
    n[i] = y[i] / (E->a[i] * E->a[i]);
    gn += n[i] * n[i];
    w[i] = E->S[i] - y[i];
    h1 += y[i] * E->S[i] / (E->a[i] * E->a[i]);
  }
  gn = sqrt(gn);
  for (int i = 0; i < 3; i++) n[i] /= gn;
  cross3(n, t, nxt);
  r[0] = h1 - 1;                                  /* T2 on S's horizon */
  r[1] = dot3(nxt, w) / sqrt(dot3(w, w));         /* heading at S */
}

static int solve_ellipsoid(const dyn_mwrap *w, const double P[3], const double S[3],
                           double T1[3], double T2[3], double *arc) {
  ell E;
  double Ps[3], Ss[3], U1[3], U2[3], uarc;
  memcpy(E.a, w->radius, sizeof E.a);
  memcpy(E.P, P, sizeof E.P);
  memcpy(E.S, S, sizeof E.S);
  for (int i = 0; i < 3; i++) {
    Ps[i] = P[i] / E.a[i];
    Ss[i] = S[i] / E.a[i];
  }
  /* the scaling maps lines to lines and tangency to tangency: the straight piece cuts the
   * ellipsoid exactly when its image cuts the unit sphere, and the unit sphere's tangent
   * points map to exact tangent points (the start of the iteration) */
  dyn_mwrap unit = *w;
  unit.quad_axis = -1;
  unit.quad_sign = 0;
  if (!solve_sphere(&unit, 1.0, Ps, Ss, U1, U2, &uarc)) return 0;
  const double p2 = dot3(Ps, Ps);
  E.rho = sqrt(1 - 1 / p2);
  for (int i = 0; i < 3; i++) E.c[i] = Ps[i] / p2;
  {
    double u[3], tmp[3];
    for (int i = 0; i < 3; i++) u[i] = U1[i] - E.c[i];
    const double nu = sqrt(dot3(u, u));
    for (int i = 0; i < 3; i++) E.e1[i] = u[i] / nu;
    cross3(Ps, E.e1, tmp);
    const double nt = sqrt(dot3(tmp, tmp));
    for (int i = 0; i < 3; i++) E.e2[i] = tmp[i] / nt;
  }
  /* length guess: the image of the unit sphere's arc, 32 chords */
  double th = 0, sl = 0, prev[3] = {0, 0, 0};
  {
    double n[3], v[3];
    cross3(U1, U2, n);
    double nn = sqrt(dot3(n, n));
    if (!(nn > 0)) {
      cross3(U1, E.e2, n);
      nn = sqrt(dot3(n, n));
    }
    for (int i = 0; i < 3; i++) n[i] /= nn;
    cross3(n, U1, v);
    for (int k = 0; k <= 32; k++) {
      const double ang = uarc * k / 32.0;
      double x[3];
      for (int i = 0; i < 3; i++) x[i] = E.a[i] * (cos(ang) * U1[i] + sin(ang) * v[i]);
      if (k) sl += dist3(prev, x);
      memcpy(prev, x, sizeof prev);
    }
  }
  const double scale = (E.a[0] + E.a[1] + E.a[2]) / 3;
  double t[3], r[2];
  for (int it = 0; it < ELL_ITER; it++) {
    ell_shoot(&E, th, sl, T1, T2, t, r);
    if (fabs(r[0]) < ELL_TOL && fabs(r[1]) < ELL_TOL) {
      if (dot3(t, (double[3]){S[0] - T2[0], S[1] - T2[1], S[2] - T2[2]}) <= 0) return 0;
      *arc = sl;
      return 1;
    }
    /* Jacobian by forward differences */
    double a1[3], a2[3], at[3], rt[2], rs[2];
    const double dth = 1e-7, ds = 1e-7 * scale;
    ell_shoot(&E, th + dth, sl, a1, a2, at, rt);
    ell_shoot(&E, th, sl + ds, a1, a2, at, rs);
    const double J00 = (rt[0] - r[0]) / dth, J10 = (rt[1] - r[1]) / dth;
    const double J01 = (rs[0] - r[0]) / ds, J11 = (rs[1] - r[1]) / ds;
    const double det = J00 * J11 - J01 * J10;
    if (!(fabs(det) > 0)) return 0;
    double dt = -(J11 * r[0] - J01 * r[1]) / det, dsl = -(-J10 * r[0] + J00 * r[1]) / det;
    /* damped: at most half the length and 0.5 rad per step */
    double f = 1;
    if (fabs(dsl) > 0.5 * sl) f = fmin(f, 0.5 * sl / fabs(dsl));
    if (fabs(dt) > 0.5) f = fmin(f, 0.5 / fabs(dt));
    th += f * dt;
    sl += f * dsl;
    if (!(sl > 0)) return 0;
  }
  return 0;  /* not converged: the piece stays straight (docs/formats.md#wrap-objects) */
}

/* ---- torus: SIMM's moving cylinder ------------------------------------------------------ */

/* The torus (axis W's z) has its tube centre on the ring of radius r_out in W's xy plane and
 * the tube radius r_in (radius[0] = r_in, radius[1] = r_out). A path threads the ring and
 * presses on the tube's face towards the axis. As SIMM did, the tube is replaced by a cylinder
 * of radius r_in whose axis is the ring's tangent at a ring angle al; the piece wraps that
 * cylinder on the side facing the torus axis, also when its line passes the cylinder on the
 * outer side (the torus is always threaded, like a quadrant), with contact only within r_in
 * of the ring point along the axis. The binding cylinder is the one that lengthens the piece most:
 * al maximises the excess length E(al) = wrapped - straight. A grid of TOR_GRID angles finds
 * the bracket; golden-section search narrows it (TOR_ITER steps: bracket below 1e-12 rad;
 * the maximiser is found to ~1e-7 rad where E is flat to double precision, which moves the
 * length by < 1e-15 m and the moment arms by ~1e-9 m). The maximum makes dE/dal = 0, so the
 * tangent points held in the segment give the exact derivative (envelope), as elsewhere. */
#define TOR_GRID 72
#define TOR_ITER 60

/* the cylinder at ring angle al: tangent points (W), arc, excess length; 0 if no wrap there */
static int torus_at(const dyn_mwrap *w, double al, const double P[3], const double S[3],
                    double T1[3], double T2[3], double *arc, double *excess) {
  const double c = cos(al), s = sin(al), R = w->radius[1];
  const double O[3] = {R * c, R * s, 0};
  /* cylinder frame: x towards the torus axis, y = W's z, z (the cylinder axis) = x cross y */
  const double ex[3] = {-c, -s, 0}, ey[3] = {0, 0, 1}, ez[3] = {-s, c, 0};
  double p[3], q[3], dp[3], dq[3], U1[3], U2[3];
  for (int i = 0; i < 3; i++) {
    dp[i] = P[i] - O[i];
    dq[i] = S[i] - O[i];
  }
  p[0] = dot3(ex, dp), p[1] = dot3(ey, dp), p[2] = dot3(ez, dp);
  q[0] = dot3(ex, dq), q[1] = dot3(ey, dq), q[2] = dot3(ez, dq);
  /* always on the axis side, as SIMM's hemi-cylinder (quadrant +x of this frame) */
  dyn_mwrap cyl = *w;
  cyl.type = DYN_WRAPOBJ_CYLINDER;
  cyl.quad_axis = 0;
  cyl.quad_sign = +1;
  *excess = 0;
  if (!solve_cylinder(&cyl, p, q, U1, U2, arc)) return 0;
  /* the infinite cylinder stands for the tube only near its ring point: contact further than
   * r_in along the tangent is not the tube's (the real tube has curved away there) */
  if (fabs(U1[2]) > w->radius[0] || fabs(U2[2]) > w->radius[0]) return 0;
  for (int i = 0; i < 3; i++) {
    T1[i] = O[i] + U1[0] * ex[i] + U1[1] * ey[i] + U1[2] * ez[i];
    T2[i] = O[i] + U2[0] * ex[i] + U2[1] * ey[i] + U2[2] * ez[i];
  }
  *excess = dist3(P, T1) + *arc + dist3(T2, S) - dist3(P, S);
  return 1;
}

static int solve_torus(const dyn_mwrap *w, const double P[3], const double S[3], double T1[3],
                       double T2[3], double *arc) {
  double best = 0, bal = 0, a1[3], a2[3], ar, e;
  int found = 0;
  for (int k = 0; k < TOR_GRID; k++) {
    const double al = 2 * WRAP_PI * k / TOR_GRID;
    if (torus_at(w, al, P, S, a1, a2, &ar, &e) && e > best) {
      best = e;
      bal = al;
      found = 1;
    }
  }
  if (!found) return 0;
  const double g = 0.5 * (sqrt(5.0) - 1);
  double lo = bal - 2 * WRAP_PI / TOR_GRID, hi = bal + 2 * WRAP_PI / TOR_GRID;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1, f2;
  torus_at(w, x1, P, S, a1, a2, &ar, &f1);
  torus_at(w, x2, P, S, a1, a2, &ar, &f2);
  for (int it = 0; it < TOR_ITER; it++) {
    if (f1 >= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      torus_at(w, x1, P, S, a1, a2, &ar, &f1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      torus_at(w, x2, P, S, a1, a2, &ar, &f2);
    }
  }
  double al = f1 >= f2 ? x1 : x2;
  if (!(fmax(f1, f2) >= best)) al = bal;  /* never worse than the grid's best */
  if (!torus_at(w, al, P, S, T1, T2, arc, &e) || !(e > 0)) return 0;
  return 1;
}

int dyn_wrap_solve(const dyn_mwrap *w, const double P[3], const double S[3], double T1[3],
                   double T2[3], double *arc) {
  switch (w->type) {
    case DYN_WRAPOBJ_SPHERE:
      return solve_sphere(w, w->radius[0], P, S, T1, T2, arc);
    case DYN_WRAPOBJ_CYLINDER:
      return solve_cylinder(w, P, S, T1, T2, arc);
    case DYN_WRAPOBJ_ELLIPSOID:
      if (w->radius[0] == w->radius[1] && w->radius[1] == w->radius[2]) {
        return solve_sphere(w, w->radius[0], P, S, T1, T2, arc);
      }
      return solve_ellipsoid(w, P, S, T1, T2, arc);
    case DYN_WRAPOBJ_TORUS:
      return solve_torus(w, P, S, T1, T2, arc);
    default:
      return 0;
  }
}

/* ---- the path ---------------------------------------------------------------------------- */

/* wrap frame in ground */
static void wrap_frame(const dyn_mkin *K, const dyn_mwrap *W, dyn_xform *X_GW) {
  dyn_xform_compose(&K->X_G[W->segment], &W->X_SW, X_GW);
}

static void to_local(const dyn_xform *X, const double pG[3], double out[3]) {
  const double d[3] = {pG[0] - X->p[0], pG[1] - X->p[1], pG[2] - X->p[2]};
  for (int i = 0; i < 3; i++) out[i] = X->R[i] * d[0] + X->R[3 + i] * d[1] + X->R[6 + i] * d[2];
}

/* is piece k (points k, k+1) inside use U's point range? */
static int in_range(const dyn_path *pe, const dyn_mwrapuse *U, int k) {
  if (U->p1 < 0) return 1;
  int a = k, b = k + 1;
  while (a > 0 && pe->index[a] < 0) a--;
  while (b + 1 < pe->n && pe->index[b] < 0) b++;
  return pe->index[a] >= U->p1 && pe->index[b] <= U->p2 && pe->index[a] >= 0 &&
         pe->index[b] >= 0;
}

static void move_points(dyn_path *pe, int to, int from, int count) {
  const size_t nq = (size_t)pe->nq;
  memmove(pe->pts_G + 3 * to, pe->pts_G + 3 * from, (size_t)count * 3 * sizeof(double));
  memmove(pe->pts_host + 3 * to, pe->pts_host + 3 * from, (size_t)count * 3 * sizeof(double));
  memmove(pe->host + to, pe->host + from, (size_t)count * sizeof(int));
  memmove(pe->index + to, pe->index + from, (size_t)count * sizeof(int));
  memmove(pe->wrapuse + to, pe->wrapuse + from, (size_t)count * sizeof(int));
  memmove(pe->arc + to, pe->arc + from, (size_t)count * sizeof(double));
  memmove(pe->local + to, pe->local + from, (size_t)count * sizeof(int));
  memmove(pe->dlocal + (size_t)to * nq * 3, pe->dlocal + (size_t)from * nq * 3,
          (size_t)count * nq * 3 * sizeof(double));
}

/* set point k to the wrap-frame point T of object W */
static void set_tangent_point(const dyn_mmodel *m, const dyn_mkin *K, const dyn_mwrap *W,
                              const dyn_xform *X_GW, int use, const double T[3], dyn_path *pe,
                              int k) {
  const int s = W->segment, nq = m->nq;
  double pS[3], *ph = pe->pts_host + 3 * k;
  dyn_xform_point(X_GW, T, pe->pts_G + 3 * k);
  dyn_xform_point(&W->X_SW, T, pS);
  dyn_xform_point(&K->X_HS[s], pS, ph);
  pe->host[k] = W->host;
  pe->index[k] = -1;
  pe->wrapuse[k] = use;
  pe->arc[k] = 0;
  pe->local[k] = 1; /* its row is written (zero unless the wrap object's segment is kinematic) */
  for (int t = 0; t < pe->ncoord; t++) {
    const int j = pe->coord ? pe->coord[t] : t;
    double d[3] = {0, 0, 0};
    if (m->seg[s].kinematic) {
      const double *kw = K->kw + ((size_t)s * nq + j) * 3, *kv = K->kv + ((size_t)s * nq + j) * 3;
      cross3(kw, ph, d);
      for (int c = 0; c < 3; c++) d[c] += kv[c];
    }
    dyn_rot_apply(K->X_GH[s].R, d, pe->dlocal + ((size_t)k * nq + j) * 3);
  }
}

/* solve use `use` on the piece from point a to point b (ground); 1 if it wraps */
static int solve_piece(const dyn_mwrap *W, const dyn_xform *X_GW, const double *a,
                       const double *b, double T1[3], double T2[3], double *arc) {
  double P[3], S[3];
  to_local(X_GW, a, P);
  to_local(X_GW, b, S);
  return dyn_wrap_solve(W, P, S, T1, T2, arc);
}

/* re-solve every wrapped use against its current neighbours until the tangent points settle
 * (needed only where one object's tangent point is another's end); a use that no longer wraps
 * is removed */
static void settle(const dyn_mmodel *m, const dyn_mkin *K, const dyn_mmuscle *M,
                   dyn_path *pe) {
  int adjacent = 0;
  for (int k = 0; k + 1 < pe->n; k++) {
    const int a = pe->wrapuse[k], b = pe->wrapuse[k + 1];
    if (a >= 0 && b >= 0 && a != b) adjacent = 1;
  }
  if (!adjacent) return;
  for (int pass = 0; pass < WRAP_ITER_MAX; pass++) {
    double moved = 0;
    for (int k = 1; k + 2 < pe->n; k++) {
      if (!(pe->arc[k] > 0)) continue;  /* k = T1 of a wrapped use, k + 1 its T2 */
      const int use = pe->wrapuse[k];
      const dyn_mwrap *W = &m->wrap[M->wraps[use].iw];
      dyn_xform X_GW;
      double T1[3], T2[3], arc, old1[3], old2[3];
      wrap_frame(K, W, &X_GW);
      memcpy(old1, pe->pts_G + 3 * k, sizeof old1);
      memcpy(old2, pe->pts_G + 3 * (k + 1), sizeof old2);
      if (!solve_piece(W, &X_GW, pe->pts_G + 3 * (k - 1), pe->pts_G + 3 * (k + 2), T1, T2,
                       &arc)) {
        move_points(pe, k, k + 2, pe->n - k - 2);
        pe->n -= 2;
        pe->arc[k - 1] = 0;
        moved = INFINITY;
        continue;
      }
      set_tangent_point(m, K, W, &X_GW, use, T1, pe, k);
      set_tangent_point(m, K, W, &X_GW, use, T2, pe, k + 1);
      pe->arc[k] = arc;
      const double m1 = dist3(old1, pe->pts_G + 3 * k), m2 = dist3(old2, pe->pts_G + 3 * (k + 1));
      moved = fmax(moved, fmax(m1, m2));
    }
    if (moved < WRAP_ITER_TOL) break;
  }
}

void dyn_wrap_path(const dyn_mmodel *m, const dyn_mkin *K, int im, dyn_path *pe) {
  const dyn_mmuscle *M = &m->muscle[im];
  for (int use = 0; use < M->nwrap; use++) {
    const dyn_mwrapuse *U = &M->wraps[use];
    const dyn_mwrap *W = &m->wrap[U->iw];
    if (!W->active) continue;
    dyn_xform X_GW;
    wrap_frame(K, W, &X_GW);
    /* the piece in range whose wrapping adds the least length */
    int best = -1;
    double best_inc = INFINITY, bT1[3], bT2[3], barc = 0;
    for (int k = 0; k + 1 < pe->n; k++) {
      if (pe->arc[k] > 0 || !in_range(pe, U, k)) continue;
      double T1[3], T2[3], arc;
      const double *a = pe->pts_G + 3 * k, *b = a + 3;
      if (!solve_piece(W, &X_GW, a, b, T1, T2, &arc)) continue;
      double G1[3], G2[3];
      dyn_xform_point(&X_GW, T1, G1);
      dyn_xform_point(&X_GW, T2, G2);
      const double inc = dist3(a, G1) + arc + dist3(G2, b) - dist3(a, b);
      if (inc < best_inc) {
        best_inc = inc;
        best = k;
        memcpy(bT1, T1, sizeof bT1);
        memcpy(bT2, T2, sizeof bT2);
        barc = arc;
      }
    }
    if (best < 0) continue;
    move_points(pe, best + 3, best + 1, pe->n - best - 1);
    pe->n += 2;
    set_tangent_point(m, K, W, &X_GW, use, bT1, pe, best + 1);
    set_tangent_point(m, K, W, &X_GW, use, bT2, pe, best + 2);
    pe->arc[best + 1] = barc;
  }
  settle(m, K, M, pe);
  pe->length = 0;
  for (int k = 0; k + 1 < pe->n; k++) {
    pe->length += pe->arc[k] > 0 ? pe->arc[k] : dist3(pe->pts_G + 3 * k, pe->pts_G + 3 * (k + 1));
  }
}
