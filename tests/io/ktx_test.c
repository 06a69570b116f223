/* ktx_test.c -- dyn_ktx_read / dyn_ktx_write / dyn_ktx_classify (src/io/ktx.c): header keys
 * in any order with synonyms, element widths from segment names, short rows ending the data,
 * every malformed fixture tests/io/bad/ktx_* (code, line, message), the longest-prefix grammar
 * of docs/formats.md#ktx-element-names and a write -> read round trip. Run from the repo root. */
#include <stdlib.h>
#include <unistd.h>

#include "check.h"
#include "error_check.h"
#include "dynsim_io.h"

/* fixture values are short decimals: strtod returns the double nearest the literal, so the
 * comparison is exact up to nothing; 1e-12 relative only absorbs nothing-but-rounding */
#define TOL 1e-12

static const char *const segs[] = {"ground", "thigh", "shank", "foot"};
static const char *const gcs[] = {"hip", "hip_flexion", "knee_flexion"};

static dyn_status read_ok(const char *path, dyn_ktx *k) {
  dyn_error e;
  dyn_status st = dyn_ktx_read(path, segs, 4, k, &e);
  if (st != DYN_OK) fprintf(stderr, "%s:%d: %s\n", e.file, e.line, e.message);
  return st;
}

static void test_read(void) {
  dyn_ktx k;
  CHECK_STATUS(read_ok("tests/io/good/ktx_inverse.ktx", &k), DYN_OK);
  CHECK(k.nframes == 3 && k.nelements == 5 && k.otherdata == 1 && k.enforce_constraints == 1);
  CHECK(k.ncol == 10); /* time, 2 positions, 1 other, foot_force = 6 */
  if (k.nelements == 5 && k.ncol == 10 && k.nframes == 3) {
    CHECK(k.width[4] == 6 && k.offset[4] == 4 && k.width[3] == 1 && k.offset[3] == 3);
    CHECK(!strcmp(k.names[1], "hip_flexion_gcv_10"));
    CHECK_NEAR(k.data[2 * 10 + 9], 95.0, 0, TOL);
    CHECK_NEAR(k.data[1 * 10 + 1], 11.0, 0, TOL);
    CHECK(k.line_of_first_row == 8);
  }
  dyn_ktx_free(&k);
  dyn_ktx_free(&k);
  dyn_ktx_free(NULL);

  /* without segment names foot_force is one number, so the rows are too long */
  dyn_error e;
  CHECK_STATUS(dyn_ktx_read("tests/io/good/ktx_inverse.ktx", NULL, 0, &k, &e), DYN_ERR_DATA);
  CHECK(e.line == 8);
  CHECK_STR_CONTAINS(e.message, "frame 1: expected 5 numbers on the line, found more");

  CHECK_STATUS(read_ok("tests/io/good/ktx_order.ktx", &k), DYN_OK);
  CHECK(k.nframes == 2 && k.nelements == 2 && k.otherdata == 0 && k.enforce_constraints == 0);
  if (k.nframes == 2) CHECK_NEAR(k.data[3], 4.0, 0, TOL);
  dyn_ktx_free(&k);

  /* the 3rd row has too few numbers: it and everything after it is dropped */
  CHECK_STATUS(read_ok("tests/io/good/ktx_short.ktx", &k), DYN_OK);
  CHECK(k.nframes == 2 && k.ncol == 3);
  dyn_ktx_free(&k);

  /* end of file before `frames` frames, CRLF */
  CHECK_STATUS(read_ok("tests/io/good/ktx_eof.ktx", &k), DYN_OK);
  CHECK(k.nframes == 2);
  if (k.nframes == 2) CHECK_NEAR(k.data[3], 2.0, 0, TOL);
  dyn_ktx_free(&k);
}

typedef struct bad_case {
  const char *file;
  dyn_status code;
  int line;
  const char *msg;
} bad_case;

static const bad_case bad[] = {
    {"ktx_nocount.ktx", DYN_ERR_MISSING, 2, "expected \"otherdata <n>\" in the header, found end of file"},
    {"ktx_badkey.ktx", DYN_ERR_PARSE, 2, "expected frames, elements, otherdata or enforce_constraints, found \"nframes\""},
    {"ktx_long.ktx", DYN_ERR_DATA, 6, "frame 2: expected 2 numbers on the line, found more (\"3\")"},
    {"ktx_text.ktx", DYN_ERR_DATA, 6, "frame 2, value 2 (element \"q\"): expected a finite number, found \"x\""},
    {"ktx_nan.ktx", DYN_ERR_DATA, 5, "found \"NaN\""},
    {"ktx_time.ktx", DYN_ERR_DATA, 7, "frame 3: expected time > 1 (strictly increasing), found 0.5"},
    {"ktx_extra.ktx", DYN_ERR_DATA, 6, "expected end of data after 1 frames (frames), found \"1\""},
    {"ktx_names.ktx", DYN_ERR_DATA, 4, "expected 3 element names (elements), found end of file after 2"},
    {"ktx_badcount.ktx", DYN_ERR_VALUE, 1, "\"frames\""},
    {"ktx_elements0.ktx", DYN_ERR_VALUE, 3, "\"elements\" <= 10000, found 0"},
    {"ktx_bool.ktx", DYN_ERR_VALUE, 1, "enforce_constraints"},
    {"ktx_numname.ktx", DYN_ERR_DATA, 4, "found the number \"0\" after 1 names"},
};

static void test_bad(void) {
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    char path[256];
    snprintf(path, sizeof path, "tests/io/bad/%s", bad[i].file);
    dyn_ktx k;
    dyn_error e;
    memset(&k, 0x5a, sizeof k); /* must come back zeroed */
    check_error(path, dyn_ktx_read(path, segs, 4, &k, &e), &e, bad[i].code, NULL, bad[i].line,
                bad[i].msg);
    CHECK(!strcmp(e.file, path));
    CHECK(k.names == NULL && k.data == NULL && k.nframes == 0);
  }
  dyn_ktx k;
  dyn_error e;
  CHECK_STATUS(dyn_ktx_read("tests/io/bad/missing.ktx", NULL, 0, &k, &e), DYN_ERR_IO);
  CHECK_STATUS(dyn_ktx_read("tests/io/good/ktx_order.ktx", NULL, 2, &k, &e), DYN_ERR_BAD_ARG);
}

static dyn_ktx_element cl(const char *name) { return dyn_ktx_classify(name, gcs, 3, segs, 4); }

static void test_classify(void) {
  dyn_ktx_element e = cl("hip_flexion_gcv_10"); /* docs/formats.md#ktx-element-names example */
  CHECK(e.quantity == DYN_KTX_POS && e.index == 1 && e.tag == DYN_TAG_GCV && !e.decimal_cutoff);
  CHECK(e.cutoff_hz == 10.0); /* exact: integer */
  CHECK(cl("hip_flexion_vel_bogus").quantity == DYN_KTX_OTHER); /* docs/formats.md#ktx-element-names
                                                                   example */
  e = cl("knee_flexion_vel_spl");
  CHECK(e.quantity == DYN_KTX_VEL && e.index == 2 && e.tag == DYN_TAG_SPL);
  /* longest prefix: hip_flexion, not hip + "_flexion_vel" leftovers */
  e = cl("hip_flexion_vel");
  CHECK(e.quantity == DYN_KTX_VEL && e.index == 1 && e.tag == DYN_TAG_STEP && e.cutoff_hz == -1);
  e = cl("hip_vel");
  CHECK(e.quantity == DYN_KTX_VEL && e.index == 0);
  e = cl("hip_flexion_acc_lin");
  CHECK(e.quantity == DYN_KTX_ACC && e.index == 1 && e.tag == DYN_TAG_LIN);
  e = cl("knee_flexion_torque");
  CHECK(e.quantity == DYN_KTX_Q_TORQUE && e.index == 2 && e.tag == DYN_TAG_STEP);
  e = cl("hip_flexion_gcv");
  CHECK(e.quantity == DYN_KTX_POS && e.tag == DYN_TAG_GCV && e.cutoff_hz == -1);
  e = cl("hip_flexion_gcv_7.5"); /* decimals: accepted with the flag
                                    (docs/formats.md#ktx-element-names PROP) */
  CHECK(e.quantity == DYN_KTX_POS && e.tag == DYN_TAG_GCV && e.decimal_cutoff == 1);
  CHECK_NEAR(e.cutoff_hz, 7.5, 0, TOL);
  CHECK(cl("hip_flexion_gcv_").quantity == DYN_KTX_OTHER);
  CHECK(cl("hip_flexion_gcv_1e2").quantity == DYN_KTX_OTHER);
  CHECK(cl("hip_flexion_gcv_7.").quantity == DYN_KTX_OTHER);
  CHECK(cl("hip_flexionx").quantity == DYN_KTX_OTHER);
  CHECK(cl("hip_flexion_spl_lin").quantity == DYN_KTX_OTHER);
  e = cl("foot_force");
  CHECK(e.quantity == DYN_KTX_SEG_FORCE && e.index == 3 && e.tag == DYN_TAG_STEP);
  e = cl("ground_torque_gcv_6");
  CHECK(e.quantity == DYN_KTX_SEG_TORQUE && e.index == 0 && e.cutoff_hz == 6.0);
  CHECK(cl("thigh_forcex").quantity == DYN_KTX_OTHER);
  CHECK(cl("thigh").quantity == DYN_KTX_OTHER); /* a bare segment name is not an element */
  e = cl("time");
  CHECK(e.quantity == DYN_KTX_TIME && e.index == -1);
  CHECK(cl("time_spl").quantity == DYN_KTX_OTHER);
  /* docs/formats.md#names: non-alphanumerics compare as '_' */
  e = cl("hip-flexion_spl");
  CHECK(e.quantity == DYN_KTX_POS && e.index == 1 && e.tag == DYN_TAG_SPL);
  CHECK(dyn_ktx_classify("hip_flexion", NULL, 0, NULL, 0).quantity == DYN_KTX_OTHER);
  CHECK(dyn_ktx_classify(NULL, gcs, 3, segs, 4).quantity == DYN_KTX_OTHER);
}

static void test_write_roundtrip(void) {
  char path[512];
  const char *dir = getenv("DYN_BUILD_DIR");
  snprintf(path, sizeof path, "%s/ktx_test_roundtrip.ktx", dir && dir[0] ? dir : "/tmp");
  const char *names[] = {"time", "hip_flexion", "hip_flexion_vel", "hip_flexion_acc",
                         "foot_force"};
  int width[] = {1, 1, 1, 1, 6};
  int offset[] = {0, 1, 2, 3, 4};
  double data[2 * 10] = {0.0,  -20.0, 1.5,  -3.25, 0.1, 0.2, 0.3, 10, 20, 30,
                         0.01, 3.141592653589793, 1e-7, 2.0, 0, 0, 0, -1, -2, 1234567.891};
  dyn_ktx k;
  memset(&k, 0, sizeof k);
  k.nframes = 2;
  k.nelements = 5;
  k.otherdata = 0;
  k.enforce_constraints = 1;
  k.names = (char **)names;
  k.width = width;
  k.offset = offset;
  k.ncol = 10;
  k.data = data;
  dyn_error e;
  CHECK_STATUS(dyn_ktx_write(path, &k, &e), DYN_OK);
  FILE *fp = fopen(path, "rb");
  char text[4096] = "";
  if (fp) {
    size_t n = fread(text, 1, sizeof text - 1, fp);
    text[n] = '\0';
    fclose(fp);
  }
  /* docs/formats.md#output-kinetics layout, typed from the spec: counts, blank line, time alone,
   * then the triple */
  CHECK(!strncmp(text,
                 "frames 2\nelements 5\notherdata 0\n\ntime\n"
                 "hip_flexion hip_flexion_vel hip_flexion_acc\nfoot_force\n",
                 strlen("frames 2\nelements 5\notherdata 0\n\ntime\n"
                        "hip_flexion hip_flexion_vel hip_flexion_acc\nfoot_force\n")));
  dyn_ktx r;
  CHECK_STATUS(read_ok(path, &r), DYN_OK);
  CHECK(r.nframes == 2 && r.nelements == 5 && r.ncol == 10 && r.otherdata == 0);
  if (r.nframes == 2 && r.ncol == 10) {
    for (int i = 0; i < 5; i++) CHECK(!strcmp(r.names[i], names[i]) && r.width[i] == width[i]);
    /* the writer prints the shortest form that reads back identically: bit-exact round trip */
    for (int j = 0; j < 20; j++) CHECK(r.data[j] == data[j]);
  }
  dyn_ktx_free(&r);

  /* enforce_constraints no survives the round trip */
  k.enforce_constraints = 0;
  CHECK_STATUS(dyn_ktx_write(path, &k, &e), DYN_OK);
  CHECK_STATUS(read_ok(path, &r), DYN_OK);
  CHECK(r.enforce_constraints == 0 && r.nframes == 2);
  dyn_ktx_free(&r);

  /* inconsistent struct and non-finite data are refused */
  k.ncol = 9;
  CHECK_STATUS(dyn_ktx_write(path, &k, &e), DYN_ERR_BAD_ARG);
  k.ncol = 10;
  data[5] = INFINITY;
  CHECK_STATUS(dyn_ktx_write(path, &k, &e), DYN_ERR_VALUE);
  unlink(path);
}

int main(void) {
  test_read();
  test_bad();
  test_classify();
  test_write_roundtrip();
  return check_summary();
}
