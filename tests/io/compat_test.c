/* compat_test.c -- SIMM-era quirks that must load, with a file:line warning that says what was
 * changed (issue "every SIMM and Pipeline file loads as SIMM did"). The fixtures are our own,
 * under tests/io/compat/:
 *  - pelvis_triangle.jnt: an inertia that breaks the triangle inequality is repaired, keeping
 *    Izz exactly; the inverse-dynamics torque of the pin about z equals the hand derivation
 *    with the inertia as written;
 *  - nested_braces.jnt: {expr} rounded at every brace level, innermost first (acpp);
 *  - two_plates.mot, extra_rows.mot, few_rows.mot: repeated column names, more rows than
 *    datarows, fewer rows and a row cut by the end of the file;
 *  - short_frame.ktx, few_frames.ktx: a short frame ends the data, fewer frames than `frames`.
 * Run from the repo root. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dynsim.h"
#include "dynsim_io.h"
#include "dynsim_model.h"

static const char *kDir = "tests/io/compat/";

static void path_of(char *buf, size_t n, const char *name) { snprintf(buf, n, "%s%s", kDir, name); }

/* the i-th warning's line and text contain what is expected */
static void check_warning(const dyn_read_warning *w, int n, int i, const char *file, int line,
                          const char *text) {
  CHECK(i < n);
  if (i >= n) return;
  CHECK_STR_CONTAINS(w[i].file, file);
  CHECK(w[i].line == line);
  if (w[i].line != line) fprintf(stderr, "  warning line %d, expected %d\n", w[i].line, line);
  CHECK_STR_CONTAINS(w[i].text, text);
}

static void test_triangle(void) {
  char p[256];
  path_of(p, sizeof p, "pelvis_triangle.jnt");
  dyn_error err;
  dyn_model *m = dyn_model_load(p, NULL, &err);
  if (!m) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  CHECK(m != NULL);
  if (!m) return;
  /* one warning, at the inertia line (13), naming the segment and the values as written */
  CHECK(dyn_model_warning_count(m) == 1);
  const char *file = NULL, *text = NULL;
  int line = 0;
  CHECK_STATUS(dyn_model_warning(m, 0, &file, &line, &text), DYN_OK);
  CHECK(line == 13);
  CHECK_STR_CONTAINS(file, "pelvis_triangle.jnt");
  CHECK_STR_CONTAINS(text, "segment 'pelvis'");
  CHECK_STR_CONTAINS(text, "0.7153 1.396 2.58");
  dyn_segment_info si;
  int ip = dyn_model_find_segment(m, "pelvis");
  CHECK_STATUS(dyn_model_get_segment_info(m, ip, &si), DYN_OK);
  /* Izz kept bit for bit; Ixx and Iyy raised by half the deficit d = 2.58 - 1.396 - 0.7153
   * each (plus 4 DBL_EPSILON of Izz = 2.3e-15, hence 3e-15 absolute); off-diagonals stay 0 */
  const double d = 2.58 - 1.396 - 0.7153;
  CHECK(si.inertia[8] == 2.58);
  CHECK_NEAR(si.inertia[0], 1.396 + d / 2, 3e-15, 0);
  CHECK_NEAR(si.inertia[4], 0.7153 + d / 2, 3e-15, 0);
  CHECK(si.inertia[1] == 0 && si.inertia[2] == 0 && si.inertia[5] == 0);
  CHECK(si.inertia[0] + si.inertia[4] >= si.inertia[8]);
  /* pin about z through the origin: tau = (Izz + m (cx^2 + cy^2)) qdd + m g px(q), with
   * px = cx cos q - cy sin q the mass centre's x in ground (gravity -Y, 9.80665 m/s^2); a
   * single axis has no velocity term. The inertia as written gives the same Izz. */
  const double mass = 10.0, cx = 0.05, cy = -0.1, g = 9.80665, Izz = 2.58;
  double q[3] = {0.0, 0.4, -1.1}, u[3] = {0.0, 2.0, -3.0}, a[3] = {1.5, -0.7, 4.0}, tau[3];
  dyn_status st = dyn_model_calc_inverse_dynamics(m, NULL, 3, q, u, a, 1, tau, &err);
  CHECK_STATUS(st, DYN_OK);
  for (int k = 0; k < 3 && st == DYN_OK; k++) {
    double px = cx * cos(q[k]) - cy * sin(q[k]);
    double ref = (Izz + mass * (cx * cx + cy * cy)) * a[k] + mass * g * px;
    /* torques of order 10 N m from double arithmetic through Simbody: 1e-12 relative */
    CHECK_NEAR(tau[k], ref, 1e-12, 1e-12);
  }
  dyn_model_destroy(m);
}

static void test_nested_braces(void) {
  char p[256];
  path_of(p, sizeof p, "nested_braces.jnt");
  dyn_jnt_file j;
  dyn_error err;
  dyn_status st = dyn_jnt_read(p, &j, &err);
  if (st) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  CHECK_STATUS(st, DYN_OK);
  if (st) return;
  int is = dyn_jnt_find_segment(&j, "link");
  /* acpp: THIRD -> 0.333333, then {0.333333 * 3} -> 0.999999 (rounding the outer brace only
   * would give 1.000000) */
  CHECK(j.segments[is].mass_kg == 0.999999);
  /* TINY = {{1/3} * 1e-5}: inner 0.333333, outer 3.33333e-6 -> 0.000003 (a 10 % change, so
   * a warning at line 12), then {0.000003 * 1e5} = 0.3 */
  CHECK_NEAR(j.segments[is].com_m[1], 0.3, 1e-15, 0);
  CHECK(j.warnings[DYN_WARN_ROUNDED_BRACE] == 1);
  check_warning(j.warning_list, j.nwarning, 0, "nested_braces.jnt", 12, "rounded to 0.000003");
  dyn_jnt_free(&j);
}

static double at(const dyn_motion *m, int r, int c) { return m->data[r * m->ncol + c]; }

static void test_motions(void) {
  char p[256];
  dyn_motion m;
  dyn_error err;
  /* repeated names load; a lookup by name is ambiguous (-2); name#k picks the k-th */
  path_of(p, sizeof p, "two_plates.mot");
  CHECK_STATUS(dyn_motion_read(p, &m, &err), DYN_OK);
  CHECK(m.ncol == 8 && m.nrow == 2 && m.nwarning == 0);
  CHECK(dyn_motion_find_column(&m, "ground_force_px") == -2);
  CHECK(dyn_motion_find_column(&m, "ground_force_px#1") == 2);
  CHECK(dyn_motion_find_column(&m, "ground_force_px#2") == 5);
  CHECK(dyn_motion_find_column(&m, "ground_force_px#3") == -1);
  CHECK(dyn_motion_find_column(&m, "knee") == 1);
  if (m.nrow == 2) CHECK(at(&m, 1, 7) == 25);
  dyn_motion_free(&m);

  /* 4 rows for datarows 3: the first 3 are read, a warning at the extra row's line (11) */
  path_of(p, sizeof p, "extra_rows.mot");
  CHECK_STATUS(dyn_motion_read(p, &m, &err), DYN_OK);
  CHECK(m.nrow == 3);
  if (m.nrow == 3) CHECK(at(&m, 2, 1) == 3);
  check_warning(m.warning_list, m.nwarning, 0, "extra_rows.mot", 11,
                "datarows 3, but 2 more values follow (1 rows of 2)");
  dyn_motion_free(&m);

  /* datarows 5, 3 complete rows, then a row of 2 of 3 values at line 11 */
  path_of(p, sizeof p, "few_rows.mot");
  CHECK_STATUS(dyn_motion_read(p, &m, &err), DYN_OK);
  CHECK(m.nrow == 3);
  CHECK(m.nwarning == 1);
  check_warning(m.warning_list, m.nwarning, 0, "few_rows.mot", 11,
                "row 4 has 2 of 3 values (end of file); the 3 complete rows are used");
  dyn_motion_free(&m);

  /* fewer rows than datarows (no cut row): a warning at the datarows line */
  CHECK_STATUS(dyn_motion_read("tests/io/good/mot_truncated.mot", &m, &err), DYN_OK);
  CHECK(m.nrow == 2 && m.nwarning == 1);
  if (m.nwarning == 1) CHECK_STR_CONTAINS(m.warning_list[0].text, "but the file has 2 rows");
  dyn_motion_free(&m);
}

static void test_kinetics(void) {
  char p[256];
  dyn_ktx k;
  dyn_error err;
  /* frame 4 (line 8) has 1 of 2 numbers: the data end there, 3 frames of 6 are used and the
   * 4 values after it are ignored */
  path_of(p, sizeof p, "short_frame.ktx");
  CHECK_STATUS(dyn_ktx_read(p, NULL, 0, &k, &err), DYN_OK);
  CHECK(k.nframes == 3);
  check_warning(k.warning_list, k.nwarning, 0, "short_frame.ktx", 8,
                "frame 4 has 1 of 2 numbers, which ends the data: 3 of frames 6 are used, the 4 "
                "values after it are ignored");
  dyn_ktx_free(&k);
  /* frames 5, 3 in the file: a warning at the frames line (1) */
  path_of(p, sizeof p, "few_frames.ktx");
  CHECK_STATUS(dyn_ktx_read(p, NULL, 0, &k, &err), DYN_OK);
  CHECK(k.nframes == 3);
  check_warning(k.warning_list, k.nwarning, 0, "few_frames.ktx", 1,
                "frames 5, but the file has 3 frames; the 3 frames are used");
  dyn_ktx_free(&k);
}

int main(void) {
  test_triangle();
  test_nested_braces();
  test_motions();
  test_kinetics();
  return check_summary();
}
