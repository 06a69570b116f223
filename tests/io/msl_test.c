/* msl_test.c -- the .msl reader and writer (docs/formats.md#muscle-file): tests/io/good/msl_leg.msl
 * and every malformed fixture tests/io/bad/msl_*.msl (code, line, message; STYLE T6). Expected
 * values are read off the fixture by hand; built-in defaults are the numbers of
 * docs/formats.md#msl-muscle-keywords. Tolerances: == for numbers copied from the file; 1e-12
 * relative where a deg->rad conversion or a spline evaluation at a knot is involved (a few
 * ulps). */
#include <stdlib.h>

#include "check.h"
#include "error_check.h"
#include "io/io_internal.h"

#define D2R (3.14159265358979323846 / 180.0)

static int dyn_index(const dyn_msl_file *m, const char *name) {
  for (int i = 0; i < m->ndynamic; i++) {
    if (!strcmp(m->dynamic_params[i], name)) return i;
  }
  return -1;
}

static const dyn_function *fn(const dyn_msl_file *m, int i) {
  return (i >= 0 && i < m->nfunction) ? &m->functions[i] : NULL;
}

static int same_function(const dyn_function *a, const dyn_function *b) {
  if (!a || !b || a->n != b->n || a->kind != b->kind || a->id != b->id) return 0;
  for (int i = 0; i < a->n; i++) {
    if (a->x[i] != b->x[i] || a->y[i] != b->y[i]) return 0;
  }
  return 1;
}

static void check_leg(const dyn_msl_file *m) {
  CHECK(m->ndynamic == 7 && dyn_index(m, "offset") == 5);
  CHECK(m->nmuscle == 4);
  CHECK(m->warnings[DYN_WARN_UNKNOWN_KEYWORD] == 1); /* frobnicate */
  const dyn_msl_muscle *d = m->default_muscle;
  CHECK(d != NULL);
  if (d) {
    CHECK(d->max_force_N == 500.0); /* {F0 / 2} -> 500.000000 */
    CHECK(d->timescale_s == 0.2 && d->model == 4);
    CHECK(isnan(d->opt_fiber_length_m)); /* unset fields stay NAN in the default */
  }
  if (m->nmuscle != 4) return;
  const dyn_msl_muscle *a = &m->muscles[0], *o = &m->muscles[1], *p8 = &m->muscles[2],
                       *pa = &m->muscles[3];
  /* inherit_all: defaultmuscle, then built-in defaults of docs/formats.md#msl-muscle-keywords */
  CHECK(!strcmp(a->name, "inherit_all") && a->line == 41);
  CHECK(a->max_force_N == 500.0 && a->opt_fiber_length_m == 0.1 && a->tendon_slack_length_m == 0.2);
  CHECK(a->pennation_rad == 0.0 && a->max_contraction_velocity == 10.0);
  CHECK(a->timescale_s == 0.2); /* from defaultmuscle */
  CHECK(a->activation1 == 7.667 && a->activation2 == 1.459854 && a->damping == 0.1);
  CHECK(a->model == 4 && a->excitation_format == DYN_EXC_SPLINE && a->has_pulse == 0);
  CHECK(a->dyn_params && a->dyn_params[dyn_index(m, "timescale")] == 0.2);
  CHECK(a->dyn_params && isnan(a->dyn_params[dyn_index(m, "onset_time")]));
  const dyn_function *ex = fn(m, a->excitation);
  CHECK(ex && ex->n == 4 && ex->kind == DYN_FUNC_NATURAL_CUBIC && ex->y[2] == 1.0);
  CHECK(a->excitation_abscissa && !strcmp(a->excitation_abscissa, "time"));
  CHECK(d && a->active_curve == d->active_curve && a->active_curve >= 0);
  /* SIMM default curves (msl_defaults.c, docs/leg-data.md#simm-default-curves) */
  const dyn_function *tc = fn(m, a->tendon_curve), *pc = fn(m, a->passive_curve),
                     *fv = fn(m, a->fv_curve);
  CHECK(tc && tc->n == 17 && tc->x[16] == 12.0 && tc->y[13] == 345.0);
  CHECK(pc && pc->n == 13 && pc->x[10] == 1.601);
  CHECK(fv && fv->n > 30);
  if (fv) CHECK_NEAR(dyn_function_eval(fv, 0.0, NULL, NULL), 1.0, 1e-12, 0); /* knot (0, 1) */
  CHECK(a->npoint == 3);
  if (a->npoint == 3) {
    const dyn_msl_point *p1 = &a->points[1], *p2 = &a->points[2];
    CHECK(a->points[0].p_m[2] == 0.03 && !strcmp(a->points[0].segment, "femur"));
    CHECK(a->points[0].moving[0] == -1 && a->points[0].nrange == 0);
    CHECK(p1->nrange == 2 && p1->line == 44);
    if (p1->nrange == 2) {
      CHECK(!strcmp(p1->ranges[0].gencoord, "knee_angle") && p1->ranges[0].lo == 30 &&
            p1->ranges[0].hi == 120); /* (120, 30) sorted */
      CHECK(!strcmp(p1->ranges[1].gencoord, "hip_flexion") && p1->ranges[1].lo == -10);
    }
    const dyn_function *mv = fn(m, p2->moving[0]);
    CHECK(mv && mv->id == 7);
    CHECK(p2->moving_gc[0] && !strcmp(p2->moving_gc[0], "knee_angle"));
    CHECK(p2->moving[1] == -1 && p2->p_m[1] == 0.5);
    CHECK(p2->nrange == 1 && p2->ranges[0].hi == 90);
  }
  CHECK(a->nwrap == 1 && !strcmp(a->wrap_objects[0], "cyl"));
  CHECK(a->nwrap == 1 && a->wrap_method[0] == DYN_WRAP_HYBRID && a->wrap_range[0] == 1 &&
        a->wrap_range[1] == 2);
  CHECK(a->output == 0);
  /* own_values */
  CHECK(o->max_force_N == 800 && o->opt_fiber_length_m == 0.08);
  CHECK_NEAR(o->pennation_rad, 30 * D2R, 0, 1e-12);
  CHECK(o->max_contraction_velocity == 8 && o->timescale_s == 0.15 && o->activation1 == 6.25 &&
        o->activation2 == 2.0833 && o->damping == 0.05);
  CHECK(o->excitation_format == DYN_EXC_STEP);
  const dyn_function *oe = fn(m, o->excitation);
  CHECK(oe && oe->kind == DYN_FUNC_STEP && oe->step_zero_below == 1);
  if (oe) {
    /* docs/formats.md#msl-excitations: 0 before the first point, last value before t, holds
     * after */
    CHECK(dyn_function_eval(oe, -0.1, NULL, NULL) == 0.0);
    CHECK(dyn_function_eval(oe, 0.15, NULL, NULL) == 1.0);
    CHECK(dyn_function_eval(oe, 0.35, NULL, NULL) == 0.0);
  }
  const dyn_function *ot = fn(m, o->tendon_curve);
  CHECK(ot && ot->n == 2 && ot->x[1] == 0.033);
  CHECK(fn(m, o->passive_curve) && fn(m, o->passive_curve)->id == 7);
  CHECK(d && o->active_curve == d->active_curve);
  CHECK(o->output == 1);
  /* model 8 pulses (docs/formats.md#onset-offset-and-level) */
  CHECK(p8->model == 8 && p8->has_pulse == 1);
  CHECK(p8->onset_s == 0.05 && p8->offset_s == 0.25 && p8->level == 0.9);
  CHECK(fn(m, p8->excitation) && fn(m, p8->excitation)->id == 8 &&
        fn(m, p8->excitation)->kind == DYN_FUNC_LINEAR);
  CHECK(pa->has_pulse == 1 && pa->onset_s == 0.0 && pa->offset_s == 0.1 && pa->level == 0.7);
  CHECK(pa->activation == 0.7);
  CHECK(dyn_msl_find_muscle(m, "pulse8_activation") == 3);
  CHECK(dyn_msl_find_muscle(m, "defaultmuscle") == -1);
}

static void test_leg(void) {
  dyn_msl_file m;
  dyn_error err;
  dyn_error_clear(&err);
  CHECK_STATUS(dyn_msl_read("tests/io/good/msl_leg.msl", &m, &err), DYN_OK);
  if (err.code) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  check_leg(&m);

  /* round trip (F5): write -> read -> the same muscles, points, curves and excitations */
  char path[4096];
  const char *dir = getenv("DYN_BUILD_DIR");
  snprintf(path, sizeof path, "%s/msl_roundtrip.msl", dir ? dir : "/tmp");
  CHECK_STATUS(dyn_msl_write(path, &m, &err), DYN_OK);
  dyn_msl_file b;
  CHECK_STATUS(dyn_msl_read(path, &b, &err), DYN_OK);
  if (err.code) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  CHECK(b.nmuscle == m.nmuscle && b.ndynamic == m.ndynamic);
  b.warnings[DYN_WARN_UNKNOWN_KEYWORD] = 1; /* the writer drops the unknown keyword */
  b.muscles[0].line = 41;                   /* lines differ, values must not */
  if (b.nmuscle > 0 && b.muscles[0].npoint > 1) b.muscles[0].points[1].line = 44;
  check_leg(&b);
  for (int i = 0; i < b.nmuscle && i < m.nmuscle; i++) {
    const dyn_msl_muscle *x = &b.muscles[i], *y = &m.muscles[i];
    CHECK(!strcmp(x->name, y->name) && x->npoint == y->npoint && x->model == y->model);
    CHECK(x->max_force_N == y->max_force_N && x->opt_fiber_length_m == y->opt_fiber_length_m &&
          x->tendon_slack_length_m == y->tendon_slack_length_m);
    CHECK_NEAR(x->pennation_rad, y->pennation_rad, 1e-300, 1e-14);
    CHECK(x->timescale_s == y->timescale_s && x->activation1 == y->activation1 &&
          x->activation2 == y->activation2 && x->damping == y->damping &&
          x->max_contraction_velocity == y->max_contraction_velocity);
    CHECK(x->excitation_format == y->excitation_format && x->has_pulse == y->has_pulse);
    CHECK(same_function(fn(&b, x->excitation), fn(&m, y->excitation)) ||
          (x->excitation < 0 && y->excitation < 0));
    CHECK(same_function(fn(&b, x->tendon_curve), fn(&m, y->tendon_curve)));
    CHECK(same_function(fn(&b, x->active_curve), fn(&m, y->active_curve)));
    CHECK(same_function(fn(&b, x->passive_curve), fn(&m, y->passive_curve)));
    CHECK(same_function(fn(&b, x->fv_curve), fn(&m, y->fv_curve)));
    for (int k = 0; k < m.ndynamic; k++) {
      double u = x->dyn_params[k], v = y->dyn_params[k];
      CHECK((isnan(u) && isnan(v)) || u == v);
    }
  }
  dyn_msl_free(&b);
  remove(path);
  dyn_msl_free(&m);
  CHECK(m.muscles == NULL && m.nmuscle == 0);
  dyn_msl_free(NULL);
}

/* no defaultmuscle at all: the built-in defaults alone (docs/formats.md#msl-muscle-keywords) */
static void test_builtin(void) {
  dyn_msl_file m;
  dyn_error err;
  CHECK_STATUS(dyn_msl_read("tests/io/good/msl_minimal.msl", &m, &err), DYN_OK);
  CHECK(m.nmuscle == 1 && m.default_muscle == NULL && m.ndynamic == 0);
  if (m.nmuscle == 1) {
    const dyn_msl_muscle *u = &m.muscles[0];
    CHECK(u->timescale_s == 0.1 && u->activation1 == 7.667 && u->activation2 == 1.459854 &&
          u->damping == 0.1 && u->model == 4 && u->max_contraction_velocity == 10 &&
          u->pennation_rad == 0);
    CHECK(u->excitation == -1 && u->excitation_abscissa == NULL && u->has_pulse == 0);
    CHECK(u->tendon_curve >= 0 && u->active_curve >= 0 && u->passive_curve >= 0 && u->fv_curve >= 0);
    CHECK(isnan(u->activation));
  }
  dyn_msl_free(&m);
}

typedef struct bad_case {
  const char *path;
  dyn_status code;
  int line;
  const char *msg;
} bad_case;

static const bad_case bad[] = {
    {"tests/io/bad/msl_missing_l0.msl", DYN_ERR_MISSING, 8, "muscle rf: missing 'optimal_fiber_length'"},
    {"tests/io/bad/msl_missing_f0.msl", DYN_ERR_MISSING, 7, "missing 'max_force'"},
    {"tests/io/bad/msl_model_5.msl", DYN_ERR_UNSUPPORTED, 15, "muscle model 5 not supported"},
    {"tests/io/bad/msl_model_default_2.msl", DYN_ERR_UNSUPPORTED, 7, "muscle model 2 not supported"},
    {"tests/io/bad/msl_model_range.msl", DYN_ERR_VALUE, 15, "expected a muscle model 1 to 10, found 11"},
    {"tests/io/bad/msl_dup_muscle.msl", DYN_ERR_DUPLICATE, 16, "muscle 'rf' defined twice"},
    {"tests/io/bad/msl_dup_default.msl", DYN_ERR_DUPLICATE, 16, "defaultmuscle defined twice"},
    {"tests/io/bad/msl_bad_number.msl", DYN_ERR_VALUE, 6, "expected a number after 'max_force', found '5OO'"},
    {"tests/io/bad/msl_neg_force.msl", DYN_ERR_VALUE, 6, "out of range"},
    {"tests/io/bad/msl_bad_pennation.msl", DYN_ERR_VALUE, 15, "pennation_angle 95 is out of range"},
    {"tests/io/bad/msl_undef_curve.msl", DYN_ERR_UNDEFINED, 15, "uses f3, which is not defined"},
    {"tests/io/bad/msl_undef_moving.msl", DYN_ERR_UNDEFINED, 11, "a moving point uses f4"},
    {"tests/io/bad/msl_short_point.msl", DYN_ERR_VALUE, 10, "expected a number or f<N>(<gencoord>) for the point z coordinate of muscle rf, found 'segment'"},
    {"tests/io/bad/msl_point_no_segment.msl", DYN_ERR_PARSE, 10, "expected 'segment <name>'"},
    {"tests/io/bad/msl_point_junk.msl", DYN_ERR_PARSE, 10, "found 'extra'"},
    {"tests/io/bad/msl_bad_range_pair.msl", DYN_ERR_PARSE, 10, "(10 20)"},
    {"tests/io/bad/msl_ranges_zero.msl", DYN_ERR_VALUE, 10, "found 0"},
    {"tests/io/bad/msl_bad_format.msl", DYN_ERR_VALUE, 15, "found 'wobbly'"},
    {"tests/io/bad/msl_gcv_few.msl", DYN_ERR_VALUE, 16, "needs at least 6"},
    {"tests/io/bad/msl_bad_exc_pair.msl", DYN_ERR_PARSE, 17, "expected '(x, y)'"},
    {"tests/io/bad/msl_exc_twice.msl", DYN_ERR_DUPLICATE, 19, "a second excitation"},
    {"tests/io/bad/msl_curve_one_point.msl", DYN_ERR_VALUE, 15, "active force-length curve of muscle rf has 1 point"},
    {"tests/io/bad/msl_partial_pulse.msl", DYN_ERR_MISSING, 8, "missing offset"},
    {"tests/io/bad/msl_pulse_reversed.msl", DYN_ERR_VALUE, 8, "is before onset"},
    {"tests/io/bad/msl_unterminated_muscle.msl", DYN_ERR_PARSE, 7, "expected 'endmuscle' to close muscle defaultmuscle (line 5), found 'beginmuscle'"},
    {"tests/io/bad/msl_unterminated_points.msl", DYN_ERR_PARSE, 12, "expected a point line or 'endpoints' (beginpoints at line 9), found 'optimal_fiber_length'"},
    {"tests/io/bad/msl_dyn_after_muscle.msl", DYN_ERR_PARSE, 17, "must come before"},
    {"tests/io/bad/msl_bad_curve_ref.msl", DYN_ERR_PARSE, 15, "expected a function name f<N> after 'tendon_force_length_curve', found '3'"},
    /* per-muscle Thelen constants out of the law's range, at their line (hand-written fixtures) */
    {"tests/io/bad/msl_thelen_flen.msl", DYN_ERR_VALUE, 14, "muscle rf: expected Flen > 1 (Thelen 2003), found 0.9"},
    {"tests/io/bad/msl_thelen_tau.msl", DYN_ERR_VALUE, 14, "expected activation_time_constant > 0 (Thelen 2003), found -0.01"},
};

static void test_bad(void) {
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    dyn_msl_file m;
    dyn_error err;
    dyn_error_clear(&err);
    dyn_status rc = dyn_msl_read(bad[i].path, &m, &err);
    check_error(bad[i].path, rc, &err, bad[i].code, bad[i].path + 13, bad[i].line, bad[i].msg);
    CHECK(m.muscles == NULL && m.nmuscle == 0 && m.functions == NULL && m.path == NULL);
  }
}

int main(void) {
  test_leg();
  test_builtin();
  test_bad();
  return check_summary();
}
