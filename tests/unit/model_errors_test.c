/* model_errors_test.c -- model assembly rejects what it cannot build with a clear error naming
 * file and line (issue 3), and applies gencoord restraints as generalized forces
 * (docs/formats.md#jnt-gencoords: torque = f(range_min - q) below the range, -f(q - range_max)
 * above it, user units). */
#include <math.h>

#include "check.h"
#include "error_check.h"
#include "dynsim.h"

#define DIR "tests/unit/fixtures/bad_models/"

static void expect(const char *jnt, const char *msl, dyn_status code, const char *file, int line,
                   const char *msg) {
  dyn_error err;
  dyn_model *m = dyn_model_load(jnt, msl, &err);
  CHECK(m == NULL);
  dyn_model_destroy(m);
  check_error(jnt, err.code, &err, code, file, line, msg);
}

int main(void) {
  expect(DIR "loop.jnt", NULL, DYN_ERR_UNSUPPORTED, "loop.jnt", 39, "closed loops are not supported");
  expect(DIR "reversed.jnt", NULL, DYN_ERR_UNSUPPORTED, "reversed.jnt", 26, "reversed joints");
  expect(DIR "unconnected.jnt", NULL, DYN_ERR_MODEL, "unconnected.jnt", 8, "not connected");
  expect(DIR "only_kinematic.jnt", NULL, DYN_ERR_MODEL, "only_kinematic.jnt", 24,
         "joint \"j2\": gencoord \"q9\" is the identity DOF of no joint");
  /* wrap objects (docs/formats.md#wrap-objects): an unknown name, a bad segment, radius <= 0,
     an unknown method (joint and muscle file), a range outside the muscle's points, a torus
     with r_in >= r_out, a torus with a quadrant,
     an ellipsoid with a quadrant */
  expect(DIR "two_link.jnt", DIR "wrap_used.msl", DYN_ERR_UNDEFINED, "wrap_used.msl", 10,
         "expected a wrap object of the joint file after 'wrapobject', found \"cyl1\"");
  expect(DIR "wrap_segment.jnt", DIR "wrap_used.msl", DYN_ERR_UNDEFINED, "wrap_segment.jnt", 61,
         "segment 'shin' is not defined");
  expect(DIR "wrap_radius.jnt", DIR "wrap_used.msl", DYN_ERR_VALUE, "wrap_radius.jnt", 64,
         "expected 1 radius value > 0, found 0");
  expect(DIR "wrap_method.jnt", DIR "wrap_used.msl", DYN_ERR_VALUE, "wrap_method.jnt", 65,
         "expected hybrid, midpoint or axial after 'wrapmethod', found 'shortest'");
  expect(DIR "wrap_two_link.jnt", DIR "wrap_msl_method.msl", DYN_ERR_VALUE, "wrap_msl_method.msl",
         10, "expected hybrid, midpoint, axial or 'range p1 p2' after 'wrapobject cyl1', found "
         "'geodesic'");
  expect(DIR "wrap_two_link.jnt", DIR "wrap_range.msl", DYN_ERR_VALUE, "wrap_range.msl", 10,
         "expected 'range p1 p2' with 1 <= p1 < p2 <= 2 (the muscle's points), found 1 3");
  expect(DIR "wrap_torus_radii.jnt", DIR "wrap_ring.msl", DYN_ERR_VALUE, "wrap_torus_radii.jnt",
         64, "expected radius r_in r_out with r_in < r_out, found 0.05 0.01");
  expect(DIR "wrap_torus_quad.jnt", DIR "wrap_ring.msl", DYN_ERR_UNSUPPORTED, "wrap_ring.msl", 10,
         "a torus with a quadrant is not supported yet");
  expect(DIR "wrap_ellquad.jnt", DIR "wrap_egg.msl", DYN_ERR_UNSUPPORTED, "wrap_egg.msl", 10,
         "an ellipsoid with a quadrant is not supported yet");
  expect(DIR "two_link.jnt", DIR "unknown_segment.msl", DYN_ERR_UNDEFINED, "unknown_segment.msl", 4,
         "segment \"shin\"");
  expect(DIR "two_link.jnt", DIR "one_point.msl", DYN_ERR_MODEL, "one_point.msl", 1, "1 path points");
  expect("no/such/file.jnt", NULL, DYN_ERR_IO, "no/such/file.jnt", 0, "");

  /* restraints: the two-link model's q2 (range 0..90 deg) has min and max restraint f3 =
     spline through (0,0) (10,50) (20,200): below the range the restraint pushes q2 up by
     f3(0 - q2_deg), above it pushes down by f3(q2_deg - 90). Inverse dynamics with and without
     restraints differ by exactly that torque (1e-9 N m: same computation, round-off). */
  dyn_error err;
  /* a good torus loads (it used to be refused) */
  dyn_model *m = dyn_model_load(DIR "wrap_torus.jnt", DIR "wrap_ring.msl", &err);
  CHECK(m != NULL);
  dyn_model_destroy(m);
  m = dyn_model_load(DIR "two_link.jnt", NULL, &err);
  CHECK(m != NULL);
  if (m) {
    const double deg = 57.29577951308232;
    double qs[3] = {-7.0, 45.0, 98.0}, expect_tau[3], tf[3];
    /* f3 is the FMM spline through 3 points = the parabola through them
       (docs/formats.md#function-evaluation): 10a + 100b = 50, 20a + 400b = 200 give y = 0.5 x^2 */
    for (int k = 0; k < 3; k++) {
      double x = qs[k] < 0 ? -qs[k] : qs[k] > 90 ? qs[k] - 90 : 0;
      tf[k] = 0.5 * x * x;
      expect_tau[k] = qs[k] < 0 ? tf[k] : qs[k] > 90 ? -tf[k] : 0;
    }
    for (int k = 0; k < 3; k++) {
      double q[2] = {0.1, qs[k] / deg}, z[2] = {0, 0}, t_on[2], t_off[2];
      dyn_inverse_def d = dyn_inverse_def_default();
      CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &d, 1, q, z, z, 2, t_on, &err), DYN_OK);
      d.include_restraints = 0;
      CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &d, 1, q, z, z, 2, t_off, &err), DYN_OK);
      /* tau = ... - applied: the joint supplies less when the restraint pushes the same way */
      CHECK_NEAR(t_off[1] - t_on[1], expect_tau[k], 1e-9, 0);
      CHECK_NEAR(t_off[0] - t_on[0], 0, 1e-9, 0);
    }
    dyn_model_destroy(m);
  }
  return check_summary();
}
