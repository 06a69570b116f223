/* mot_test.c -- dyn_motion_read / dyn_motion_write (src/io/mot_read.c, mot_write.c): both
 * header forms of docs/formats.md#motion-file, names spanning lines, first value on the names line,
 * CRLF, preprocessing, truncation, every malformed fixture tests/io/bad/mot_* (code, line,
 * message), the byte-exact header of docs/formats.md#output-motion and write -> read round trips.
 * Run from the repo root. */
#include <stdlib.h>
#include <unistd.h>

#include "check.h"
#include "error_check.h"
#include "dynsim_io.h"

/* values in the fixtures are short decimals: strtod gives the nearest double, so the only
 * error against the C literal is none at all; 1e-12 relative leaves room for nothing else */
#define TOL 1e-12

static dyn_status read_ok(const char *path, dyn_motion *m) {
  dyn_error e;
  dyn_status st = dyn_motion_read(path, m, &e);
  if (st != DYN_OK) fprintf(stderr, "%s:%d: %s\n", e.file, e.line, e.message);
  return st;
}

static double at(const dyn_motion *m, int r, int c) { return m->data[r * m->ncol + c]; }

static void test_simm(void) {
  dyn_motion m;
  CHECK_STATUS(read_ok("tests/io/good/mot_simm.mot", &m), DYN_OK);
  CHECK(m.name && !strcmp(m.name, "kick forward   run")); /* rest of line, inner blanks kept */
  CHECK(m.ncol == 4 && m.nrow == 3);
  CHECK(!m.opensim_header && m.in_degrees == 1 && m.otherdata == 1 && m.has_range);
  CHECK_NEAR(m.range[1], 0.02, 0, TOL);
  CHECK_NEAR(m.calc_derivatives, 0.01, 0, TOL);
  if (m.ncol == 4 && m.nrow == 3) {
    CHECK(!strcmp(m.colnames[0], "time") && !strcmp(m.colnames[2], "knee_flexion") &&
          !strcmp(m.colnames[3], "rect_fem_frc"));
    CHECK_NEAR(at(&m, 0, 0), 0.0, 0, TOL); /* first value on the line of the last name */
    CHECK_NEAR(at(&m, 0, 3), 150.0, 0, TOL);
    CHECK_NEAR(at(&m, 2, 2), -18.0, 0, TOL);
    CHECK_NEAR(at(&m, 2, 3), 152.0, 0, TOL);
    CHECK(m.line_of_first_row == 23);
  }
  CHECK(dyn_motion_find_column(&m, "knee_flexion") == 2);
  CHECK(dyn_motion_find_column(&m, "nope") == -1);
  dyn_motion_free(&m);
  dyn_motion_free(&m);
  dyn_motion_free(NULL);
}

static void test_other_forms(void) {
  dyn_motion m;
  CHECK_STATUS(read_ok("tests/io/good/mot_opensim.mot", &m), DYN_OK);
  CHECK(m.opensim_header == 1 && m.in_degrees == 0);
  CHECK(m.name && !strcmp(m.name, "Kick trial 3"));
  CHECK(m.ncol == 3 && m.nrow == 2 && m.otherdata == -1 && !m.has_range);
  if (m.nrow == 2) CHECK_NEAR(at(&m, 1, 2), -0.3, 0, TOL);
  dyn_motion_free(&m);

  CHECK_STATUS(read_ok("tests/io/good/mot_pipeline2000.mot", &m), DYN_OK);
  CHECK(m.ncol == 2 && m.nrow == 2 && dyn_motion_find_column(&m, "time") == -1);
  if (m.nrow == 2) CHECK_NEAR(at(&m, 1, 1), 4.0, 0, TOL);
  dyn_motion_free(&m);

  /* fewer rows than datarows: truncated to the complete rows */
  CHECK_STATUS(read_ok("tests/io/good/mot_truncated.mot", &m), DYN_OK);
  CHECK(m.nrow == 2 && m.ncol == 2);
  dyn_motion_free(&m);

  CHECK_STATUS(read_ok("tests/io/good/mot_crlf.mot", &m), DYN_OK);
  CHECK(m.nrow == 2 && m.ncol == 2 && m.name && !strcmp(m.name, "crlf"));
  if (m.nrow == 2) CHECK_NEAR(at(&m, 1, 0), 0.5, 0, TOL);
  dyn_motion_free(&m);

  /* #define and {expr} of the preprocessor reach the data */
  CHECK_STATUS(read_ok("tests/io/good/mot_define.mot", &m), DYN_OK);
  if (m.nrow == 2) {
    CHECK_NEAR(at(&m, 0, 0), 0.25, 0, TOL);
    CHECK_NEAR(at(&m, 0, 1), 3.0, 0, TOL);
  }
  dyn_motion_free(&m);

  /* no datarows: rows to the end */
  CHECK_STATUS(read_ok("tests/io/good/mot_norows.mot", &m), DYN_OK);
  CHECK(m.nrow == 3);
  dyn_motion_free(&m);
}

typedef struct bad_case {
  const char *file;
  dyn_status code;
  int line;
  const char *msg;
} bad_case;

static const bad_case bad[] = {
    {"mot_noendheader.mot", DYN_ERR_MISSING, 5, "expected \"endheader\", found end of file"},
    {"mot_nocolumns.mot", DYN_ERR_MISSING, 3, "expected \"datacolumns <n>\""},
    {"mot_text.mot", DYN_ERR_DATA, 6, "row 2, column \"q\": expected a finite number, found \"abc\""},
    {"mot_nan.mot", DYN_ERR_DATA, 6, "found \"nan\""},
    {"mot_inf.mot", DYN_ERR_DATA, 5, "row 1, column \"q\": expected a finite number, found \"inf\""},
    {"mot_time.mot", DYN_ERR_DATA, 7, "row 3: expected time > 0.5 (strictly increasing), found 0.5"},
    {"mot_fewnames.mot", DYN_ERR_DATA, 5, "found the number \"0\" after 2 names"},
    {"mot_badcount.mot", DYN_ERR_VALUE, 2, "datacolumns"},
    {"mot_negrows.mot", DYN_ERR_VALUE, 3, "expected \"datarows\" >= 0, found -1"},
    {"mot_indegrees.mot", DYN_ERR_VALUE, 2, "expected inDegrees=yes|no, found \"inDegrees=maybe\""},
    {"mot_toomanycols.mot", DYN_ERR_LIMIT, 1, "expected at most 10000 columns"},
    {"mot_range.mot", DYN_ERR_VALUE, 3, "range"},
};

static void test_bad(void) {
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    char path[256];
    snprintf(path, sizeof path, "tests/io/bad/%s", bad[i].file);
    dyn_motion m;
    dyn_error e;
    memset(&m, 0x5a, sizeof m); /* must come back zeroed */
    check_error(path, dyn_motion_read(path, &m, &e), &e, bad[i].code, NULL, bad[i].line,
                bad[i].msg);
    CHECK(!strcmp(e.file, path));
    CHECK(m.data == NULL && m.colnames == NULL && m.name == NULL && m.nrow == 0);
  }
  dyn_motion m;
  dyn_error e;
  CHECK(dyn_motion_read("tests/io/bad/missing_file.mot", &m, &e) == DYN_ERR_IO);
}

static char *slurp(const char *path) {
  FILE *fp = fopen(path, "rb");
  if (!fp) return NULL;
  static char buf[1 << 16];
  size_t n = fread(buf, 1, sizeof buf - 1, fp);
  buf[n] = '\0';
  fclose(fp);
  return buf;
}

static void tmp_path(char *buf, size_t cap, const char *name) {
  const char *dir = getenv("DYN_BUILD_DIR");
  snprintf(buf, cap, "%s/%s", dir && dir[0] ? dir : "/tmp", name);
}

static void test_write_roundtrip(void) {
  char path[512];
  tmp_path(path, sizeof path, "mot_test_roundtrip.mot");
  const char *names[] = {"time", "hip_flexion", "knee_flexion"};
  /* short decimals and full-precision values: the writer prints %.15g, or %.17g when that is
   * needed to read back the identical double, so the round trip is bit-exact (== is tested) */
  double data[] = {0.0, -20.0, 60.0,
                   0.01, 0.1234567891, -1e-12,
                   0.02, 3.141592653589793, 123456.78901234};
  dyn_motion m;
  memset(&m, 0, sizeof m);
  m.ncol = 3;
  m.nrow = 3;
  m.colnames = (char **)names;
  m.data = data;
  dyn_error e;
  CHECK_STATUS(dyn_motion_write(path, &m, 0.01, &e), DYN_OK);

  /* header of docs/formats.md#output-motion, byte for byte (typed from the spec, not from our
   * output) */
  const char *expect =
      "name sd_motion\n"
      "datacolumns 3\n"
      "datarows 3\n"
      "range 0.000000 0.020000\n"
      "cursor 1.0 1.0 0.0\n"
      "keys m_key\n"
      "wrap\n"
      "enforce_loops no\n"
      "enforce_constraints no\n"
      "calc_derivatives 0.010000\n"
      "endheader\n"
      "\n"
      "time\thip_flexion\tknee_flexion\t\n";
  const char *text = slurp(path);
  CHECK(text && !strncmp(text, expect, strlen(expect)));
  /* rows: every value followed by a TAB */
  CHECK(text && strstr(text, "\n0.01\t0.1234567891\t-1e-12\t\n")); /* shortest forms */
  CHECK(text && strstr(text, "\n0.02\t3.1415926535897931\t123456.78901234\t\n"));

  dyn_motion r;
  CHECK_STATUS(read_ok(path, &r), DYN_OK);
  CHECK(r.ncol == 3 && r.nrow == 3 && r.name && !strcmp(r.name, "sd_motion"));
  CHECK(r.has_range && r.range[0] == 0.0);
  CHECK_NEAR(r.calc_derivatives, 0.01, 0, TOL);
  if (r.ncol == 3 && r.nrow == 3) {
    for (int c = 0; c < 3; c++) CHECK(!strcmp(r.colnames[c], names[c]));
    for (int k = 0; k < 9; k++) CHECK(r.data[k] == data[k]); /* bit-exact round trip */
  }
  dyn_motion_free(&r);

  /* no time column: range comes from the struct; name kept */
  const char *n2[] = {"q"};
  double d2[] = {1.5, 2.5};
  dyn_motion m2;
  memset(&m2, 0, sizeof m2);
  m2.name = "my motion";
  m2.ncol = 1;
  m2.nrow = 2;
  m2.colnames = (char **)n2;
  m2.data = d2;
  m2.has_range = 1;
  m2.range[0] = 0.5;
  m2.range[1] = 2.0;
  CHECK_STATUS(dyn_motion_write(path, &m2, 0.005, &e), DYN_OK);
  text = slurp(path);
  CHECK(text && strstr(text, "name my motion\n") && strstr(text, "range 0.500000 2.000000\n") &&
        strstr(text, "calc_derivatives 0.005000\n"));
  CHECK_STATUS(read_ok(path, &r), DYN_OK);
  CHECK(r.nrow == 2 && r.data && r.data[1] == 2.5 && r.name && !strcmp(r.name, "my motion"));
  dyn_motion_free(&r);

  /* a non-finite value is refused and the existing file is left as it was */
  d2[1] = NAN;
  CHECK_STATUS(dyn_motion_write(path, &m2, 0.005, &e), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(e.message, "row 2, column \"q\": expected a finite value");
  CHECK_STATUS(read_ok(path, &r), DYN_OK);
  CHECK(r.nrow == 2 && r.data && r.data[1] == 2.5);
  dyn_motion_free(&r);
  CHECK_STATUS(dyn_motion_write("/nonexistent_dir/x.mot", &m, 0.01, &e), DYN_ERR_IO);
  unlink(path);
}

int main(void) {
  test_simm();
  test_other_forms();
  test_bad();
  test_write_roundtrip();
  return check_summary();
}
