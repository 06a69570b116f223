/* state_test.c -- src/model/state.c without Simbody on tests/model/fixtures/planar2 (ranges
 * [-180, 180] deg, no restraints): the range rule of docs/formats.md#jnt-gencoords (inside passes;
 * past either end stops with the side named; a non-finite value stops), the state description in
 * user units, the muscle parameters taken from the resolved muscle (values of planar2.msl), and
 * the engine's state layout (j1 owns q1, j2 q2, j3 has no coordinate of its own and a copy of
 * q2, j4 none: each at its mobilizer's first index). */
#include <math.h>
#include <string.h>

#include "check.h"
#include "model/model.h"

int main(void) {
  dyn_jnt_file j;
  dyn_msl_file f;
  dyn_mmodel m;
  dyn_error err;
  CHECK_STATUS(dyn_jnt_read("tests/model/fixtures/planar2.jnt", &j, &err), DYN_OK);
  CHECK_STATUS(dyn_msl_read("tests/model/fixtures/planar2.msl", &f, &err), DYN_OK);
  CHECK_STATUS(dyn_mmodel_resolve(&m, &j, &f, &err), DYN_OK);
  const double d = 3.14159265358979323846 / 180;
  double q[2] = {179 * d, -179 * d}, u[2] = {1 * d, -2 * d};
  CHECK_STATUS(dyn_mmodel_check_ranges(&m, q, 0.5, &err), DYN_OK);
  q[1] = -181 * d;
  CHECK_STATUS(dyn_mmodel_check_ranges(&m, q, 0.5, &err), DYN_ERR_STEP);
  CHECK_STR_CONTAINS(err.message, "q2 = -181 left its range [-180, 180] (deg)");
  CHECK_STR_CONTAINS(err.message, "no minimum restraint");
  q[1] = 0;
  q[0] = 181 * d;
  CHECK_STATUS(dyn_mmodel_check_ranges(&m, q, 0.5, &err), DYN_ERR_STEP);
  CHECK_STR_CONTAINS(err.message, "no maximum restraint");
  q[0] = NAN;
  CHECK_STATUS(dyn_mmodel_check_ranges(&m, q, 0.5, &err), DYN_ERR_STEP);
  CHECK_STR_CONTAINS(err.message, "q1 is not finite");
  CHECK_STATUS(dyn_mmodel_check_ranges(&m, q, 0.5, NULL), DYN_ERR_STEP);  /* err Nullable */
  q[0] = 10 * d;
  char buf[128];
  dyn_mmodel_describe_state(&m, q, u, buf, sizeof buf);
  CHECK(!strcmp(buf, "q1 = 10 (rate 1), q2 = 0 (rate -2)"));
  dyn_mmodel_describe_state(&m, q, u, buf, 8);  /* truncated, still terminated */
  CHECK(strlen(buf) == 7);
  int u0[8], qu[2] = {-1, -1}, copies[2] = {-1, -1}, j3 = -1;
  CHECK(m.njoint <= 8 && m.nshadow == 1);
  for (int ij = 0; ij < m.njoint && ij < 8; ij++) {
    u0[ij] = m.joint[ij].nq + m.joint[ij].nshadow > 0 ? 100 + 10 * ij : -1;
    if (m.joint[ij].nshadow == 1) j3 = ij;
  }
  dyn_mmodel_state_index(&m, u0, qu, copies);
  CHECK(qu[0] == u0[m.q[0].joint] && qu[1] == u0[m.q[1].joint] && qu[0] != qu[1]);
  CHECK(j3 >= 0 && copies[0] == 100 + 10 * j3 && copies[1] == 1);
  /* j3's copy is its mobility 0 (it has none of its own), q2's owner j2's mobility 0 */
  int cj = -1, cs = -1, co = -1, cown = -1;
  dyn_mmodel_copy(&m, 0, &cj, &cs, &co, &cown);
  CHECK(cj == j3 && cs == 0 && co == m.q[1].joint && co != j3 && cown == 0);
  const dyn_muscle_params p = dyn_mmuscle_params(&m.muscle[0], DYN_MUSCLE_SIMM4);
  CHECK(p.F0_N == 100 && p.L0_m == 0.1 && p.Ls_m == 0.1 && p.alpha0_rad == 0);
  CHECK(p.tendon == m.muscle[0].tendon && p.active == m.muscle[0].active &&
        p.passive == m.muscle[0].passive && p.fv == m.muscle[0].fv);
  dyn_mmodel_free(&m);
  dyn_msl_free(&f);
  dyn_jnt_free(&j);
  return check_summary();
}
