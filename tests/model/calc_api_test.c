/* calc_api_test.c -- the model-level calc functions of src/model/calc_api.c over a hand-made
 * engine (hand_engine.h, no Simbody). Checked: moment arms against differences of the
 * lengths, path points against the length, the gravity potential against the whole mass
 * centre, mass-centre velocities against differences of the positions, argument and engine
 * failures, that every posed system is released; loading through the table (dyn_model_load_with). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "common/dyn_internal.h"
#include "hand_engine.h"
#include "model_fixture.h"

/* lengths and moment arms: r = -dL/dq by central differences of the lengths (h = 1e-6:
 * truncation ~h^2 |L'''| ~ 1e-12 m, round-off ~1e-16 * 0.5 m / h ~ 1e-10 m) */
static void geometry(fixture *x, const dyn_model *md) {
  const int nq = x->m.nq, nm = x->m.nmuscle;
  const double q[2] = {0.4, -0.7};
  double *lmt = calloc(nm, sizeof *lmt), *r = calloc((size_t)nm * nq, sizeof *r);
  CHECK(dyn_model_calc_muscle_geometry(md, q, nq, lmt, nm, r, NULL) == DYN_OK);
  for (int im = 0; im < nm; im++) {
    CHECK_NEAR(lmt[im], length(x, im, q), 0, 0); /* the same C path at the same kinematics */
    for (int j = 0; j < nq; j++) {
      double qp[2] = {q[0], q[1]}, qm[2] = {q[0], q[1]};
      qp[j] += 1e-6;
      qm[j] -= 1e-6;
      const double rfd = -(length(x, im, qp) - length(x, im, qm)) / 2e-6;
      CHECK_NEAR(r[(size_t)im * nq + j], rfd, 1e-8, 0);
    }
  }
  dyn_error e;
  CHECK(dyn_model_calc_muscle_geometry(md, q, nq, lmt, nm + 1, r, &e) == DYN_ERR_BAD_ARG);
  CHECK(strstr(e.message, "muscles") != NULL);
  free(lmt);
  free(r);
}

/* the path points of each muscle: the polyline's length is the path length where no wrap
 * object adds an arc (the kick's muscles have none: exact up to summation order, 1e-12 m) */
static void paths(fixture *x, const dyn_model *md) {
  const double q[2] = {-0.2, 1.1};
  double pts[3 * 64];
  for (int im = 0; im < x->m.nmuscle; im++) {
    int np = -1;
    CHECK(dyn_model_calc_muscle_path(md, q, 2, im, pts, 64, &np, NULL) == DYN_OK);
    CHECK(np >= 2);
    double L = 0;
    for (int k = 0; k + 1 < np; k++) {
      double d2 = 0;
      for (int i = 0; i < 3; i++) d2 += pow(pts[3 * (k + 1) + i] - pts[3 * k + i], 2);
      L += sqrt(d2);
    }
    if (x->m.muscle[im].nwrap == 0) CHECK_NEAR(L, length(x, im, q), 1e-12, 0);
    int np2 = 0;
    CHECK(dyn_model_calc_muscle_path(md, q, 2, im, pts, np - 1, &np2, NULL) == DYN_ERR_BAD_ARG);
  }
  int np = 0;
  CHECK(dyn_model_calc_muscle_path(md, q, 2, x->m.nmuscle, pts, 64, &np, NULL) ==
        DYN_ERR_BAD_ARG);
}

/* segment poses: the origins and rotations where the joint chains put them, row by row */
static void poses(fixture *x, const dyn_model *md) {
  const int ns = x->m.nseg;
  const double q[2] = {0.9, -0.3};
  double *pos = calloc(3 * (size_t)ns, sizeof *pos), *rot = calloc(9 * (size_t)ns, sizeof *rot);
  CHECK(dyn_model_calc_segment_poses(md, q, 2, pos, rot, ns, NULL) == DYN_OK);
  dyn_mkin_eval(&x->K, &x->m, q, NULL);
  for (int s = 0; s < ns; s++) {
    /* R orthonormal: each row a unit vector (round-off, 1e-14) */
    for (int r = 0; r < 3; r++) {
      CHECK_NEAR(pow(rot[9 * s + 3 * r], 2) + pow(rot[9 * s + 3 * r + 1], 2) +
                     pow(rot[9 * s + 3 * r + 2], 2), 1, 1e-14, 0);
    }
    for (int i = 0; i < 3; i++) CHECK_NEAR(pos[3 * s + i], x->K.X_G[s].p[i], 0, 0);
    for (int i = 0; i < 9; i++) CHECK_NEAR(rot[9 * s + i], x->K.X_G[s].R[i], 0, 0);
  }
  CHECK(dyn_model_calc_segment_poses(md, q, 2, pos, rot, ns - 1, NULL) == DYN_ERR_BAD_ARG);
  free(pos);
  free(rot);
}

/* energy: [0] the engine's, [1] = -M g . P with P the whole mass centre (a linear function of
 * the segments' centres: round-off, 1e-12 J), [3] the sum; mass-centre velocities against
 * central differences of the positions along u (h = 1e-6: ~1e-10 m/s) */
static void energy_and_mass_centers(fixture *x, const dyn_model *md) {
  const int ns = x->m.nseg;
  const double q[2] = {0.3, 0.9}, u[2] = {1.5, -2.0};
  double E[4];
  CHECK(dyn_model_calc_energy(md, q, u, 2, E, NULL) == DYN_OK);
  CHECK_NEAR(E[0], 0.5 * (u[0] * u[0] + u[1] * u[1]), 0, 0);
  double *pos = calloc(3 * (size_t)(ns + 1), sizeof *pos);
  double *vel = calloc(3 * (size_t)(ns + 1), sizeof *vel);
  double *pp = calloc(3 * (size_t)(ns + 1), sizeof *pp);
  double *pm = calloc(3 * (size_t)(ns + 1), sizeof *pm);
  CHECK(dyn_model_calc_mass_centers(md, q, u, 2, pos, vel, ns, NULL) == DYN_OK);
  double M = 0;
  for (int s = 0; s < ns; s++) M += x->m.seg[s].kinematic ? 0 : x->m.seg[s].mass_kg;
  double pg = 0;
  for (int i = 0; i < 3; i++) pg -= M * x->m.gravity[i] * pos[3 * ns + i];
  CHECK(M > 0);
  CHECK_NEAR(E[1], pg, 1e-12, 1e-12);
  double pr = 0;
  CHECK(dyn_mmodel_restraint_potential(&x->m, q, &pr) == DYN_OK);
  CHECK_NEAR(E[2], pr, 0, 0);
  CHECK_NEAR(E[3], E[0] + E[1] + E[2], 0, 0);
  const double h = 1e-6, qp[2] = {q[0] + h * u[0], q[1] + h * u[1]},
               qm[2] = {q[0] - h * u[0], q[1] - h * u[1]};
  CHECK(dyn_model_calc_mass_centers(md, qp, NULL, 2, pp, NULL, ns, NULL) == DYN_OK);
  CHECK(dyn_model_calc_mass_centers(md, qm, NULL, 2, pm, NULL, ns, NULL) == DYN_OK);
  int kinematic = 0;
  for (int s = 0; s <= ns; s++) {
    if (s < ns) kinematic += x->m.seg[s].kinematic;
    for (int i = 0; i < 3; i++) {
      CHECK_NEAR(vel[3 * s + i], (pp[3 * s + i] - pm[3 * s + i]) / (2 * h), 1e-7, 0);
    }
  }
  CHECK(kinematic > 0); /* the patella: its motion within the femur is included */
  fail_velocity = 1;
  dyn_error e;
  CHECK(dyn_model_calc_mass_centers(md, q, u, 2, pos, vel, ns, &e) == DYN_ERR_INTERNAL);
  CHECK(strstr(e.message, "hand: no velocity") != NULL);
  fail_velocity = 0;
  CHECK(dyn_model_calc_energy(md, q, NULL, 2, E, NULL) == DYN_ERR_BAD_ARG);
  free(pos);
  free(vel);
  free(pp);
  free(pm);
}

/* no engine, and an engine that cannot pose: errors, nothing left posed */
static void failures(fixture *x, dyn_model *md) {
  const double q[2] = {0, 0};
  double lmt[16];
  dyn_error e;
  fail_pose = 1;
  CHECK(dyn_model_calc_muscle_geometry(md, q, 2, lmt, x->m.nmuscle, NULL, &e) ==
        DYN_ERR_INTERNAL);
  CHECK(strstr(e.message, "no pose") != NULL);
  fail_pose = 0;
  const dyn_model_engine *keep = md->engine;
  md->engine = NULL;
  CHECK(dyn_model_calc_muscle_geometry(md, q, 2, lmt, x->m.nmuscle, NULL, &e) ==
        DYN_ERR_UNSUPPORTED);
  md->engine = keep;
  const double bad[2] = {0, NAN};
  CHECK(dyn_model_calc_segment_poses(md, bad, 2, NULL, NULL, x->m.nseg, NULL) ==
        DYN_ERR_BAD_ARG);
}

/* dyn_model_load_with: read, fit each GCV function once, resolve, assemble once; a failing
 * fit names the file and line, a failing assembly its message; nothing posed meanwhile */
static void loading(const fixture *x) {
  dyn_error e;
  nassemble = 0;
  dyn_model *m = dyn_model_load_with(&hand, "models/kick/kick.jnt", "data/kick_nominal.msl", &e);
  CHECK(m != NULL);
  if (m) {
    CHECK(nassemble == 1 && m->engine == &hand);
    CHECK(dyn_model_nq(m) == x->m.nq && dyn_model_nmuscle(m) == x->m.nmuscle);
    CHECK(dyn_model_nsegment(m) == x->m.nseg);
    dyn_model_destroy(m);
  }
  /* a refused assembly: our message, naming the joint file (the engine's text never shows) */
  fail_assemble = 1;
  m = dyn_model_load_with(&hand, "models/kick/kick.jnt", NULL, &e);
  CHECK(m == NULL && e.code == DYN_ERR_MODEL && strstr(e.file, "kick.jnt") != NULL);
  CHECK(strstr(e.message, "expected a model the dynamics engine can assemble") != NULL);
  fail_assemble = 2;
  m = dyn_model_load_with(&hand, "models/kick/kick.jnt", NULL, &e);
  CHECK(m == NULL && e.code == DYN_ERR_INTERNAL && strstr(e.message, "unknown exception") != NULL);
  fail_assemble = 0;
  nfit = 0;
  m = dyn_model_load_with(&hand, "tests/io/good/jnt_leg.jnt", NULL, &e);
  if (!m) fprintf(stderr, "%s:%d: %s\n", e.file, e.line, e.message);
  CHECK(m != NULL && nfit == 1);
  dyn_model_destroy(m);
  fail_fit = 1;
  m = dyn_model_load_with(&hand, "tests/io/good/jnt_leg.jnt", NULL, &e);
  CHECK(m == NULL && e.code == DYN_ERR_VALUE && e.line > 0);
  CHECK(strstr(e.message, "GCV spline: hand: no fit") != NULL);
  CHECK(strstr(e.file, "jnt_leg.jnt") != NULL);
  fail_fit = 0;
  CHECK(dyn_model_load_with(&hand, NULL, NULL, &e) == NULL && e.code == DYN_ERR_BAD_ARG);
  dyn_model_destroy(NULL);
}

int main(void) {
  fixture x;
  if (load(&x, "models/kick/kick.jnt", "data/kick_nominal.msl")) {
    struct dyn_model md = fixture_handle(&x);
    md.engine = &hand;
    CHECK(x.m.nq == 2 && x.m.nmuscle <= 16);
    geometry(&x, &md);
    paths(&x, &md);
    poses(&x, &md);
    energy_and_mass_centers(&x, &md);
    failures(&x, &md);
    loading(&x);
    CHECK(alive == 0);
    unload(&x);
  }
  return check_summary();
}
