/* geometry_test.c -- muscle moment arms of the kick model: the shim's analytic r = -dL/dq
 * (station Jacobians + moving-point and patella derivatives) against central differences of
 * the path length, and sign conventions (knee_flexion positive in flexion: a knee extensor has
 * a negative knee moment arm). */
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "dynsim.h"

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", "models/kick/kick.msl", &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 1;
  }
  const int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m);
  CHECK(nq == 2 && nm >= 3);
  int ih = dyn_model_find_q(m, "hip_flexion"), ik = dyn_model_find_q(m, "knee_flexion");
  double *L = malloc(sizeof(double) * nm), *Lp = malloc(sizeof(double) * nm);
  double *Lm = malloc(sizeof(double) * nm), *r = malloc(sizeof(double) * nm * nq);
  double pts[3 * 64], ptsp[3 * 64], ptsm[3 * 64];
  const double h = 1e-6; /* rad: truncation ~h^2 L''' ~1e-13 m, round-off ~1e-16 m / h = 1e-10 m */
  int compared = 0, skipped = 0;
  double worst = 0;
  for (double hip = -20; hip <= 100; hip += 15) {
    for (double knee = 0; knee <= 115; knee += 5) {
      double q[2];
      q[ih] = hip / 57.29577951308232;
      q[ik] = knee / 57.29577951308232;
      CHECK_STATUS(dyn_model_calc_muscle_geometry(m, q, nq, L, nm, r, &err), DYN_OK);
      for (int j = 0; j < nq; j++) {
        double qp[2] = {q[0], q[1]}, qm[2] = {q[0], q[1]};
        qp[j] += h;
        qm[j] -= h;
        CHECK_STATUS(dyn_model_calc_muscle_geometry(m, qp, nq, Lp, nm, NULL, &err), DYN_OK);
        CHECK_STATUS(dyn_model_calc_muscle_geometry(m, qm, nq, Lm, nm, NULL, &err), DYN_OK);
        for (int im = 0; im < nm; im++) {
          int n0, np, nn;
          dyn_model_calc_muscle_path(m, q, nq, im, pts, 64, &n0, &err);
          dyn_model_calc_muscle_path(m, qp, nq, im, ptsp, 64, &np, &err);
          dyn_model_calc_muscle_path(m, qm, nq, im, ptsm, 64, &nn, &err);
          if (n0 != np || n0 != nn) { /* a conditional via point switches inside +-h */
            skipped++;
            continue;
          }
          double r_fd = -(Lp[im] - Lm[im]) / (2 * h);
          CHECK_NEAR(r[im * nq + j], r_fd, 1e-7, 0); /* issue 3: <= 1e-7 m */
          double e = fabs(r[im * nq + j] - r_fd);
          if (e > worst) worst = e;
          compared++;
        }
      }
    }
  }
  printf("moment arms vs central differences: %d compared, %d skipped at path switches, worst "
         "%.3g m\n", compared, skipped, worst);
  CHECK(compared > 100);
  /* signs at hip 0, knee 60: rect_fem flexes the hip and extends the knee; med_gas flexes the
     knee; glut_max2 extends the hip */
  double q[2];
  q[ih] = 0;
  q[ik] = 60 / 57.29577951308232;
  dyn_model_calc_muscle_geometry(m, q, nq, L, nm, r, &err);
  int rf = dyn_model_find_muscle(m, "rect_fem"), mg = dyn_model_find_muscle(m, "med_gas"),
      gm = dyn_model_find_muscle(m, "glut_max2");
  CHECK(rf >= 0 && mg >= 0 && gm >= 0);
  if (rf >= 0 && mg >= 0 && gm >= 0) {
    CHECK(r[rf * nq + ih] > 0 && r[rf * nq + ik] < 0);
    CHECK(r[mg * nq + ik] > 0);
    CHECK(r[gm * nq + ih] < 0);
  }
  free(L); free(Lp); free(Lm); free(r);
  dyn_model_destroy(m);
  return check_summary();
}
