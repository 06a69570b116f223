/* jnt_test.c -- the .jnt reader and writer (docs/formats.md#joint-file), on tests/io/good/jnt_*.jnt
 * and every malformed fixture tests/io/bad/jnt_*.jnt (code, line and message, STYLE T6).
 * Expected values are read off the fixture text by hand (degrees converted with 180/pi).
 * Tolerances: 1e-12 relative on values that pass through one deg<->rad conversion (a few ulps);
 * == where the number is copied unchanged from the file. */
#include <stdlib.h>

#include "check.h"
#include "error_check.h"
#include "io/io_internal.h"

#define D2R (3.14159265358979323846 / 180.0)

static void test_leg(void) {
  dyn_jnt_file j;
  dyn_error err;
  dyn_error_clear(&err);
  CHECK_STATUS(dyn_jnt_read("tests/io/good/jnt_leg.jnt", &j, &err), DYN_OK);
  if (err.code) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  CHECK(j.name && !strcmp(j.name, "Kick test model")); /* rest of line */
  CHECK(j.muscle_file && !strcmp(j.muscle_file, "jnt_leg.msl"));
  CHECK(j.gravity[0] == 0 && j.gravity[1] == -9.80665 && j.gravity[2] == 0);
  CHECK(j.nsegment == 4); /* `never` is inside #if 0 */
  CHECK(j.ground == 0 && !strcmp(j.segments[0].name, "ground"));
  int femur = dyn_jnt_find_segment(&j, "femur");
  CHECK(femur == 2);
  if (femur >= 0) {
    /* {0.1416 * 75} = 10.62, printed as 10.620000 by the preprocessor: exact */
    CHECK(j.segments[femur].mass_kg == 10.62);
    CHECK(j.segments[femur].com_m[1] == -0.17);
    CHECK(j.segments[femur].inertia[4] == 0.0351 && j.segments[femur].inertia[8] == 0.1412);
  }
  CHECK(j.segments[3].mass_kg == 3.7075); /* '#' mid-line comment dropped "99" */
  CHECK(j.warnings[DYN_WARN_UNKNOWN_KEYWORD] == 1); /* frobnicate */
  CHECK(j.warnings[DYN_WARN_ROUNDED_BRACE] == 0);
  CHECK(j.njoint == 3);
  if (j.njoint == 3) {
    const dyn_jnt_joint *hip = &j.joints[1], *knee = &j.joints[2];
    CHECK(hip->parent == 1 && hip->child == 2);
    CHECK(hip->order[0] == 0 && hip->order[1] == 3 && hip->order[2] == 1 && hip->order[3] == 2);
    CHECK(hip->axis[2][2] == 1.0); /* (0 0 2) normalised */
    CHECK(hip->dof[0].kind == DYN_DOF_CONSTANT && hip->dof[0].value == -0.0707);
    CHECK_NEAR(hip->dof[4].value, 90 * D2R, 0, 1e-12); /* r2 constant 90 deg -> rad */
    CHECK(hip->dof[5].kind == DYN_DOF_FUNCTION);
    CHECK(j.functions[hip->dof[5].function].id == 1);
    CHECK(hip->dof[5].gencoord == dyn_jnt_find_gencoord(&j, "hip_flexion"));
    CHECK(knee->axis[2][2] == -1.0);
    CHECK(j.functions[knee->dof[1].function].id == 3);
    CHECK(j.functions[knee->dof[1].function].kind == DYN_FUNC_LINEAR);
    CHECK(knee->dof[5].line == 86);
  }
  CHECK(j.ngencoord == 2);
  if (j.ngencoord == 2) {
    const dyn_jnt_gencoord *h = &j.gencoords[0], *k = &j.gencoords[1];
    /* hip: identity f1 (slope +1) at r3 of joint 1 */
    CHECK(h->joint == 1 && h->dof == 5 && h->rotational == 1);
    CHECK_NEAR(h->user_per_si, 180.0 / 3.14159265358979323846, 0, 1e-15);
    CHECK_NEAR(h->range[0], -30 * D2R, 0, 1e-12); /* "range 120 -30" sorted */
    CHECK_NEAR(h->range[1], 120 * D2R, 0, 1e-12);
    CHECK_NEAR(h->default_value, 10 * D2R, 0, 1e-12);
    CHECK(h->clamped == 1 && h->locked == 0 && h->restraint_active == 1 && h->restraint == -1);
    /* knee: identity f4 has slope -1 -> user_per_si negative, SI range flipped */
    CHECK(k->joint == 2 && k->dof == 5 && k->rotational == 1);
    CHECK_NEAR(k->user_per_si, -180.0 / 3.14159265358979323846, 0, 1e-15);
    CHECK_NEAR(k->range[0], -120 * D2R, 0, 1e-12);
    CHECK_NEAR(k->range[1], 0.0, 1e-15, 0);
    CHECK(k->default_value == 0.0); /* 0 clipped into [0, 120] */
    CHECK(k->clamped == 0 && k->locked == 0 && k->wrap == 1 && k->restraint_active == 0);
    CHECK(k->min_restraint >= 0 && j.functions[k->min_restraint].id == 10);
    CHECK(k->max_restraint == k->min_restraint);
    CHECK(j.functions[k->min_restraint].kind == DYN_FUNC_STEP);
    CHECK(k->pd_stiffness == 100);
  }
  CHECK(j.nfunction == 6);
  int f11 = dyn_jnt_find_function(&j, 11);
  CHECK(f11 >= 0 && j.functions[f11].kind == DYN_FUNC_GCV && j.functions[f11].cutoff_hz == 6 &&
        j.functions[f11].n == 6);
  int f2 = dyn_jnt_find_function(&j, 2);
  CHECK(f2 >= 0 && j.functions[f2].n == 5 && j.functions[f2].x[3] == 90 &&
        j.functions[f2].y[3] == 0.00410); /* pair split over two lines */
  CHECK(dyn_jnt_find_function(&j, 5) == -1);
  CHECK(dyn_jnt_find_segment(&j, "no_such") == -1);
  CHECK(j.nwrap == 1);
  if (j.nwrap == 1) {
    CHECK(j.wraps[0].segment == femur && !strcmp(j.wraps[0].type, "cylinder"));
    CHECK(j.wraps[0].radius[0] == 0.05 && j.wraps[0].height_m == 0.2);
    CHECK_NEAR(j.wraps[0].rotation_rad[2], 90 * D2R, 0, 1e-12);
  }

  /* round trip: write -> read -> equal (F5) */
  char path[4096];
  const char *dir = getenv("DYN_BUILD_DIR");
  snprintf(path, sizeof path, "%s/jnt_roundtrip.jnt", dir ? dir : "/tmp");
  CHECK_STATUS(dyn_jnt_write(path, &j, &err), DYN_OK);
  dyn_jnt_file b;
  CHECK_STATUS(dyn_jnt_read(path, &b, &err), DYN_OK);
  if (err.code) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  CHECK(b.nsegment == j.nsegment && b.njoint == j.njoint && b.ngencoord == j.ngencoord &&
        b.nfunction == j.nfunction && b.nwrap == j.nwrap && b.ground == j.ground);
  CHECK(b.name && !strcmp(b.name, j.name));
  for (int i = 0; i < b.nsegment && i < j.nsegment; i++) {
    CHECK(!strcmp(b.segments[i].name, j.segments[i].name));
    CHECK(b.segments[i].mass_kg == j.segments[i].mass_kg);
    for (int k = 0; k < 9; k++) CHECK(b.segments[i].inertia[k] == j.segments[i].inertia[k]);
  }
  for (int i = 0; i < b.njoint && i < j.njoint; i++) {
    for (int k = 0; k < 4; k++) CHECK(b.joints[i].order[k] == j.joints[i].order[k]);
    for (int k = 0; k < 6; k++) {
      CHECK(b.joints[i].dof[k].kind == j.joints[i].dof[k].kind);
      CHECK_NEAR(b.joints[i].dof[k].value, j.joints[i].dof[k].value, 1e-300, 1e-14);
      CHECK(b.joints[i].dof[k].function == j.joints[i].dof[k].function);
      CHECK(b.joints[i].dof[k].gencoord == j.joints[i].dof[k].gencoord);
    }
  }
  for (int i = 0; i < b.ngencoord && i < j.ngencoord; i++) {
    const dyn_jnt_gencoord *x = &b.gencoords[i], *y = &j.gencoords[i];
    CHECK(x->joint == y->joint && x->dof == y->dof && x->user_per_si == y->user_per_si);
    CHECK_NEAR(x->range[0], y->range[0], 1e-300, 1e-14);
    CHECK_NEAR(x->range[1], y->range[1], 1e-300, 1e-14);
    CHECK_NEAR(x->default_value, y->default_value, 1e-300, 1e-14);
    CHECK(x->clamped == y->clamped && x->locked == y->locked && x->wrap == y->wrap &&
          x->restraint == y->restraint && x->min_restraint == y->min_restraint &&
          x->max_restraint == y->max_restraint && x->restraint_active == y->restraint_active &&
          x->pd_stiffness == y->pd_stiffness);
  }
  for (int i = 0; i < b.nfunction && i < j.nfunction; i++) {
    const dyn_function *x = &b.functions[i], *y = &j.functions[i];
    CHECK(x->id == y->id && x->kind == y->kind && x->n == y->n && x->cutoff_hz == y->cutoff_hz);
    for (int k = 0; k < x->n && k < y->n; k++) CHECK(x->x[k] == y->x[k] && x->y[k] == y->y[k]);
  }
  dyn_jnt_free(&b);
  remove(path);
  dyn_jnt_free(&j);
  CHECK(j.segments == NULL && j.nsegment == 0);
  dyn_jnt_free(&j); /* idempotent */
  dyn_jnt_free(NULL);
}

static void test_crlf(void) {
  dyn_jnt_file j;
  dyn_error err;
  CHECK_STATUS(dyn_jnt_read("tests/io/good/jnt_crlf.jnt", &j, &err), DYN_OK);
  CHECK(j.nsegment == 2 && j.segments[1].mass_kg == 2.5 && j.njoint == 1);
  /* all rotations constant 0: axes default to x, y, z */
  CHECK(j.njoint == 1 && j.joints[0].axis[1][1] == 1.0);
  CHECK(j.joints[0].line == 6);
  dyn_jnt_free(&j);
}

typedef struct bad_case {
  const char *path;
  dyn_status code;
  int line;
  const char *msg;
} bad_case;

static const bad_case bad[] = {
    {"tests/io/bad/jnt_missing_dof.jnt", DYN_ERR_MISSING, 8, "missing 'r2'"},
    {"tests/io/bad/jnt_undef_function.jnt", DYN_ERR_UNDEFINED, 19, "f9"},
    {"tests/io/bad/jnt_undef_gencoord.jnt", DYN_ERR_UNDEFINED, 19, "gencoord 'hip_flex'"},
    {"tests/io/bad/jnt_undef_segment.jnt", DYN_ERR_UNDEFINED, 9, "segment 'thihg'"},
    {"tests/io/bad/jnt_dup_segment.jnt", DYN_ERR_DUPLICATE, 8, "segment 'thigh' defined twice (first at line 4)"},
    {"tests/io/bad/jnt_dup_gencoord.jnt", DYN_ERR_DUPLICATE, 33, "gencoord 'hip-flexion' defined twice"},
    {"tests/io/bad/jnt_dup_dof.jnt", DYN_ERR_DUPLICATE, 15, "'tx' given twice"},
    {"tests/io/bad/jnt_zero_axis.jnt", DYN_ERR_VALUE, 12, "zero vector"},
    {"tests/io/bad/jnt_missing_axis.jnt", DYN_ERR_MISSING, 8, "missing 'axis1'"},
    {"tests/io/bad/jnt_bad_number.jnt", DYN_ERR_VALUE, 5, "expected a number after 'mass', found '7..76'"},
    {"tests/io/bad/jnt_short_inertia.jnt", DYN_ERR_VALUE, 8, "expected a number after 'inertia', found 'endsegment'"},
    {"tests/io/bad/jnt_bad_order.jnt", DYN_ERR_PARSE, 10, "permutation"},
    {"tests/io/bad/jnt_bad_dof.jnt", DYN_ERR_PARSE, 14, "expected 'constant <value>' or 'function f<N>(<gencoord>)' after 'tx', found 'fixed'"},
    {"tests/io/bad/jnt_bad_funcref.jnt", DYN_ERR_PARSE, 19, "expected 'f<N>(<gencoord>)' after 'r3 function'"},
    {"tests/io/bad/jnt_unterminated.jnt", DYN_ERR_PARSE, 5, "expected 'endsegment'"},
    {"tests/io/bad/jnt_one_point.jnt", DYN_ERR_VALUE, 29, "at least 2"},
    {"tests/io/bad/jnt_decreasing.jnt", DYN_ERR_VALUE, 32, "must increase"},
    {"tests/io/bad/jnt_bad_pair.jnt", DYN_ERR_VALUE, 31, "two numbers"},
    {"tests/io/bad/jnt_bad_gravity.jnt", DYN_ERR_VALUE, 2, "found 'W'"},
    {"tests/io/bad/jnt_bad_function_name.jnt", DYN_ERR_PARSE, 29, "expected a function name f<N> after 'beginfunction', found 'g2'"},
    {"tests/io/bad/jnt_undef_restraint.jnt", DYN_ERR_UNDEFINED, 23, "minrestraint f7"},
    {"tests/io/bad/jnt_unterminated_if.jnt", DYN_ERR_PREPROC, 11, "#endif"},
    {"tests/io/bad/jnt_bad_brace.jnt", DYN_ERR_PREPROC, 5, "{7.76 *}"},
    {"tests/io/bad/jnt_no_segment.jnt", DYN_ERR_MISSING, 0, "no segment"},
    {"tests/io/bad/jnt_missing_segments.jnt", DYN_ERR_MISSING, 8, "missing 'segments"},
    {"tests/io/bad/jnt_asym_inertia.jnt", DYN_ERR_VALUE, 7, "segment 'thigh': expected a symmetric inertia, found I12 = 0.02 but I21 = 0.03"},
    {"tests/io/bad/jnt_neg_inertia.jnt", DYN_ERR_VALUE, 7, "segment 'thigh': expected moments of inertia >= 0, found I22 = -0.1"},
    {"tests/io/bad/jnt_indef_inertia.jnt", DYN_ERR_VALUE, 7, "segment 'thigh': expected a positive semi-definite inertia, found a principal moment of -0.1"},
    {"tests/io/bad/no_such_file.jnt", DYN_ERR_IO, 0, "cannot open"},
};

static void test_bad(void) {
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    dyn_jnt_file j;
    dyn_error err;
    dyn_error_clear(&err);
    dyn_status rc = dyn_jnt_read(bad[i].path, &j, &err);
    /* the original file is named (bad[i].path + 13 skips "tests/io/bad/") */
    check_error(bad[i].path, rc, &err, bad[i].code, bad[i].path + 13, bad[i].line, bad[i].msg);
    /* the output is zeroed on failure (nothing to free) */
    CHECK(j.segments == NULL && j.nsegment == 0 && j.functions == NULL && j.path == NULL);
  }
}

int main(void) {
  test_leg();
  test_crlf();
  test_bad();
  return check_summary();
}
