/* jnt_read.c -- SIMM joint file (.jnt) reader (docs/formats.md#joint-file).
 *
 * Dialect accepted (F4):
 *  - the file is preprocessed (docs/formats.md#preprocessing: C comments, #define, {expr}, #if,
 *    #include); then tokens are separated by any blanks, LF or CRLF; a token starting with '#'
 *    skips the rest of its line; keywords are case-sensitive; blank lines are irrelevant.
 *  - top level: `name <rest of line>`; beginsegment/endsegment, beginjoint/endjoint,
 *    begingencoord/endgencoord, function blocks (beginfunction, beginnaturalcubicspline,
 *    beginlinearfunction, beginstepfunction, begingcvspline with f<N>; a redefinition replaces
 *    the earlier one and counts a DYN_WARN_UNKNOWN_KEYWORD warning), gravity X|-X|+X|Y|...|zero|
 *    none (magnitude 9.80665, default -Y), muscle_file <file>, beginwrapobject/endwrapobject.
 *    Display / IK / contact blocks (any other `begin<x>`) are skipped to `end<x>`; display
 *    keywords (length_units, motion_file, bone_path, background_color, marker_*, solver_*,
 *    window_*, ...) skip their line. Any other keyword is counted as DYN_WARN_UNKNOWN_KEYWORD
 *    and skipped alone (docs/formats.md#unknown-keywords).
 *  - segment: mass, masscenter x y z, inertia (9 numbers, row-major); display keywords skip
 *    their line, beginfiles/endfiles and other begin blocks are skipped. An asymmetric,
 *    non-finite or indefinite inertia (negative moment) is DYN_ERR_VALUE at its line; one that
 *    breaks the triangle inequality is repaired with a warning (check_inertia).
 *  - joint: segments p c; order (a permutation of t r1 r2 r3); axis1..3 x y z (normalised, zero
 *    is an error; default x, y, z, but all three are required when a rotation is a function or a
 *    non-zero constant); tx ty tz r1 r2 r3 each `constant <v>` or `function f<N>(<gencoord>)`
 *    (blanks allowed in the parentheses), all six required; loopjoint, show, type, pretransform,
 *    mocap_segment ignored.
 *  - gencoord: range a b (sorted), default_value, keys (ignored), wrap, clamped [yes/no],
 *    unclamped, locked [yes/no], restraint f<N>, minrestraint f<N>, maxrestraint f<N>,
 *    active [yes/no], pd_stiffness v, tolerance/visible/mocap_* ignored, begingroups skipped.
 *  - names: compared with the docs/formats.md#names mapping (non-alphanumerics count as '_');
 *    errors quote the original spelling.
 * After reading (docs/formats.md#jnt-joints): the identity DOF of each gencoord is the first DOF
 * (joint order, then tx ty tz r1 r2 r3) driven by it whose function has 2 points with y = x at both
 * (slope +1) or y = -x at both (slope -1); it sets `rotational` (r1..r3) and user_per_si (180/pi or
 * 1, negative for slope -1). A gencoord without one is rotational. Ranges and defaults are then
 * converted to SI; rotation constants are converted from degrees. The ground segment is the one
 * named `ground`, else the first.
 * Errors (code: case): DYN_ERR_PARSE syntax; DYN_ERR_VALUE bad number, zero axis, bad gravity;
 * DYN_ERR_UNDEFINED function/gencoord/segment not defined; DYN_ERR_DUPLICATE name defined twice
 * or DOF given twice; DYN_ERR_MISSING DOF, axis or segments missing, no segment at all.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/io_internal.h"

#define DEG_PER_RAD (180.0 / 3.14159265358979323846)

static const char *const dof_names[6] = {"tx", "ty", "tz", "r1", "r2", "r3"};

/* references resolved after reading */
typedef struct jpend {
  char *parent, *child; /* segment names */
  int seg_line;
  char *gc[6];          /* gencoord names of function DOFs */
  int fid[6];           /* function ids of function DOFs */
  int axis_given[3];
} jpend;

typedef struct gpend {
  int fid[3];  /* restraint, min, max: function ids or -1 */
  int fline[3];
  int has_default, default_line;
  double range_user[2], default_user;
} gpend;

typedef struct reader {
  dyn_lexer lx;
  dyn_jnt_file *j;
  dyn_error *err;
  int capseg, capjnt, capgc, capfn, capwrap;
  jpend *jp;
  int capjp;
  gpend *gp;
  int capgp;
  char **wseg; /* wrap object segment names */
  int capws;
} reader;

static dyn_status nomem(reader *r) { return dyn_lex_error(&r->lx, r->err, DYN_ERR_NOMEM, "out of memory"); }

#define SHOWN(t) (int)(strlen(t) > 60 ? 60 : strlen(t)), (t)

/* "'tok'" (at most 60 characters) or "end of file", for messages */
static const char *quote(const char *t, char *buf, size_t n) { return dyn_lex_quote(t, buf, n); }

static int starts_with(const char *s, const char *p) { return !strncmp(s, p, strlen(p)); }

/* skip a `begin<x>` block to its `end<x>` (nested blocks of the same name counted) */
static dyn_status skip_block(reader *r, const char *begin_tok) {
  return dyn_lex_skip_block(&r->lx, begin_tok, r->err);
}

/* a top-level block keyword inside another block: the block was not closed */
static dyn_status check_nested(reader *r, const char *t, const char *end_kw, const char *what,
                               const char *name, int line) {
  static const char *const top[] = {"beginsegment", "beginjoint", "begingencoord",
                                    "beginwrapobject", "beginfunction", "beginnaturalcubicspline",
                                    "beginlinearfunction", "beginstepfunction", "begingcvspline"};
  for (size_t i = 0; i < sizeof top / sizeof top[0]; i++) {
    if (!strcmp(t, top[i])) {
      return dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                           "expected '%s' to close %s '%s' (line %d), found '%s'", end_kw, what,
                           name, line, t);
    }
  }
  return DYN_OK;
}

static void unknown_keyword(reader *r) {
  r->j->warnings[DYN_WARN_UNKNOWN_KEYWORD]++;
  dyn_io_warn(&r->j->warning_list, &r->j->nwarning, dyn_lex_file(&r->lx), dyn_lex_line(&r->lx),
              "unknown keyword '%.60s' skipped", r->lx.tok ? r->lx.tok : "");
}

/* a yes/no after a flag keyword is optional: `clamped` alone means yes */
static dyn_status read_flag(reader *r, const char *kw, int *v) {
  if (dyn_lex_more_on_line(&r->lx)) {
    int line;
    const char *p = dyn_lex_peek(&r->lx, &line);
    int b;
    if (p && dyn_parse_bool(p, &b)) {
      dyn_lex_next(&r->lx);
      *v = b;
      return DYN_OK;
    }
  }
  (void)kw;
  *v = 1;
  return DYN_OK;
}

static dyn_status read_name_arg(reader *r, const char *kw, const char *what, char **out) {
  const char *t;
  dyn_status rc = dyn_lex_read_name(&r->lx, what, kw, &t, r->err);
  if (rc != DYN_OK) return rc;
  free(*out);
  *out = dyn_strdup(t);
  return *out ? DYN_OK : nomem(r);
}

/* ---- functions ----------------------------------------------------------------------- */
static dyn_status read_function(reader *r, const char *begin_tok) {
  dyn_function f;
  dyn_status rc = dyn_lex_read_function_block(&r->lx, begin_tok, &f, r->err);
  if (rc != DYN_OK) return rc;
  const int id = f.id;
  dyn_jnt_file *j = r->j;
  int old = dyn_jnt_find_function(j, id);
  if (old >= 0) {
    /* a redefinition replaces the earlier one, with a warning (docs/formats.md#function-blocks) */
    dyn_function_free(&j->functions[old]);
    j->functions[old] = f;
    j->warnings[DYN_WARN_UNKNOWN_KEYWORD]++;
    dyn_io_warn(&j->warning_list, &j->nwarning, dyn_lex_file(&r->lx), f.line,
                "function f%d defined again: this definition replaces the earlier one", id);
    return DYN_OK;
  }
  if (dyn_grow((void **)&j->functions, &r->capfn, j->nfunction + 1, sizeof(dyn_function))) {
    dyn_function_free(&f);
    return nomem(r);
  }
  j->functions[j->nfunction++] = f;
  return DYN_OK;
}

/* ---- segment ------------------------------------------------------------------------- */
static int is_display_kw(const char *t) {
  static const char *const kws[] = {
      "bone", "material", "scale", "shadow", "drawmode", "axes", "show_masscenter",
      "show_inertia", "marker", "force_matte", "gait_scale", "shadow_color", "bone_path",
      "length_units", "translation_units", "force_units", "motion_file", "background_color",
      "MV_gear", "motion_speed", "loop_tolerance", "constraint_tolerance", "visible", "keys",
      "tolerance", "show", "type", "mocap_segment", "htr_o", "htr_x", "htr_y", "bone_file",
      "camera", "inverse_kinematics_solver", "default_camera", "deform_axes", "deform_axes_size",
      "contact_object", "enforce_loops", "enforce_constraints", "marker_radius",
      "marker_visibility", "cross_section", "bone_scale"};
  for (size_t i = 0; i < sizeof kws / sizeof kws[0]; i++) {
    if (!strcmp(t, kws[i])) return 1;
  }
  return starts_with(t, "marker_") || starts_with(t, "solver_") || starts_with(t, "window_") ||
         starts_with(t, "htr_") || starts_with(t, "mocap_") || starts_with(t, "deform");
}

static dyn_status read_numbers(reader *r, const char *kw, double *v, int n) {
  for (int i = 0; i < n; i++) {
    dyn_status rc = dyn_lex_read_double(&r->lx, kw, &v[i], r->err);
    if (rc != DYN_OK) return rc;
  }
  return DYN_OK;
}

/* ---- inertia (docs/formats.md#jnt-segments) ------------------------------------------ */

/* eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations: a = V diag(l) V^T,
 * V column-wise. A diagonal matrix needs no rotation, so its axes and moments come back
 * exactly. */
static void sym3_eigen(const double a_in[9], double l[3], double V[9]) {
  double a[9];
  memcpy(a, a_in, sizeof a);
  for (int i = 0; i < 9; i++) V[i] = i % 4 == 0 ? 1.0 : 0.0;
  for (int sweep = 0; sweep < 50; sweep++) {
    double off = fabs(a[1]) + fabs(a[2]) + fabs(a[5]);
    if (off == 0.0) break;
    for (int p = 0; p < 2; p++) {
      for (int q = p + 1; q < 3; q++) {
        double apq = a[3 * p + q];
        if (apq == 0.0) continue;
        double theta = (a[3 * q + q] - a[3 * p + p]) / (2 * apq);
        double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1));
        double c = 1 / sqrt(t * t + 1), sn = t * c;
        for (int k = 0; k < 3; k++) { /* a <- J^T a J, columns then rows */
          double akp = a[3 * k + p], akq = a[3 * k + q];
          a[3 * k + p] = c * akp - sn * akq;
          a[3 * k + q] = sn * akp + c * akq;
        }
        for (int k = 0; k < 3; k++) {
          double apk = a[3 * p + k], aqk = a[3 * q + k];
          a[3 * p + k] = c * apk - sn * aqk;
          a[3 * q + k] = sn * apk + c * aqk;
        }
        for (int k = 0; k < 3; k++) {
          double vkp = V[3 * k + p], vkq = V[3 * k + q];
          V[3 * k + p] = c * vkp - sn * vkq;
          V[3 * k + q] = sn * vkp + c * vkq;
        }
      }
    }
  }
  for (int i = 0; i < 3; i++) l[i] = a[4 * i];
}

/* A segment's inertia as written: asymmetric, non-positive-semidefinite (a negative principal
 * moment) or non-finite is an error at the inertia line. One that breaks the triangle
 * inequality (the two smaller principal moments sum to less than the largest; SD/FAST and the
 * Pipeline accepted it, Simbody does not) is repaired with a warning: each smaller moment is
 * raised by half the deficit, about its own principal axis, so the largest moment and its
 * axis are kept exactly (the planar dynamics about that axis do not change). */
static dyn_status check_inertia(reader *r, dyn_jnt_segment *s, int line) {
  double *I = s->inertia, big = 0;
  for (int i = 0; i < 9; i++) {
    if (!isfinite(I[i])) {
      return dyn_error_set(r->err, DYN_ERR_VALUE, dyn_lex_file(&r->lx), line,
                           "segment '%s': expected a finite inertia, found %g", s->name, I[i]);
    }
    if (fabs(I[i]) > big) big = fabs(I[i]);
  }
  if (big == 0) return DYN_OK;
  const int pr[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int k = 0; k < 3; k++) {
    int a = pr[k][0], b = pr[k][1];
    double x = I[3 * a + b], y = I[3 * b + a];
    /* 1e-9 of the largest entry: values as written with up to 9 significant digits */
    if (fabs(x - y) > 1e-9 * big) {
      return dyn_error_set(r->err, DYN_ERR_VALUE, dyn_lex_file(&r->lx), line,
                           "segment '%s': expected a symmetric inertia, found I%d%d = %.10g but "
                           "I%d%d = %.10g", s->name, a + 1, b + 1, x, b + 1, a + 1, y);
    }
    I[3 * a + b] = I[3 * b + a] = 0.5 * (x + y);
  }
  for (int k = 0; k < 3; k++) {
    if (I[4 * k] < 0) {
      return dyn_error_set(r->err, DYN_ERR_VALUE, dyn_lex_file(&r->lx), line,
                           "segment '%s': expected moments of inertia >= 0, found I%d%d = %.10g",
                           s->name, k + 1, k + 1, I[4 * k]);
    }
  }
  double l[3], V[9];
  sym3_eigen(I, l, V);
  int o[3] = {0, 1, 2}; /* principal moments in increasing order */
  for (int i = 0; i < 2; i++) {
    for (int k = 0; k < 2 - i; k++) {
      if (l[o[k]] > l[o[k + 1]]) {
        int t = o[k];
        o[k] = o[k + 1];
        o[k + 1] = t;
      }
    }
  }
  const double lmax = l[o[2]];
  /* round-off of the decomposition: 1e-12 of the largest moment */
  if (l[o[0]] < -1e-12 * lmax) {
    return dyn_error_set(r->err, DYN_ERR_VALUE, dyn_lex_file(&r->lx), line,
                         "segment '%s': expected a positive semi-definite inertia, found a "
                         "principal moment of %.10g (moments %.10g %.10g %.10g)", s->name,
                         l[o[0]], l[o[0]], l[o[1]], l[o[2]]);
  }
  const double deficit = lmax - l[o[0]] - l[o[1]];
  if (deficit <= 1e-12 * lmax) return DYN_OK; /* inside the engine's own allowance */
  /* half the deficit to each smaller moment, plus 4 ulp of the largest so that the sum is not
     below it after rounding */
  const double raise = 0.5 * deficit + 4 * DBL_EPSILON * lmax;
  for (int k = 0; k < 2; k++) {
    const double *v = &V[o[k]]; /* column o[k]: v[0], v[3], v[6] */
    for (int a = 0; a < 3; a++) {
      for (int b = 0; b < 3; b++) I[3 * a + b] += raise * v[3 * a] * v[3 * b];
    }
  }
  dyn_io_warn(&r->j->warning_list, &r->j->nwarning, dyn_lex_file(&r->lx), line,
              "segment '%s': inertia breaks the triangle inequality (principal moments %.7g %.7g "
              "%.7g as written); the two smaller are raised by %.7g each, the largest is kept",
              s->name, l[o[0]], l[o[1]], l[o[2]], raise);
  return DYN_OK;
}

static dyn_status read_segment(reader *r) {
  dyn_jnt_file *j = r->j;
  int line = dyn_lex_line(&r->lx);
  const char *t;
  dyn_status rc = dyn_lex_read_name(&r->lx, "a segment name", "beginsegment", &t, r->err);
  if (rc != DYN_OK) return rc;
  int dup = dyn_jnt_find_segment(j, t);
  if (dup >= 0) {
    return dyn_lex_error(&r->lx, r->err, DYN_ERR_DUPLICATE,
                         "segment '%.*s' defined twice (first at line %d)", SHOWN(t),
                         j->segments[dup].line);
  }
  if (dyn_grow((void **)&j->segments, &r->capseg, j->nsegment + 1, sizeof(dyn_jnt_segment))) {
    return nomem(r);
  }
  dyn_jnt_segment *s = &j->segments[j->nsegment++];
  memset(s, 0, sizeof *s);
  s->line = line;
  s->name = dyn_strdup(t);
  if (!s->name) return nomem(r);
  int inertia_line = 0;
  for (;;) {
    t = dyn_lex_next(&r->lx);
    if (!t) {
      return dyn_error_set(r->err, DYN_ERR_PARSE, dyn_lex_file(&r->lx), line,
                           "expected 'endsegment' to close segment '%s', found end of file",
                           s->name);
    }
    if (!strcmp(t, "endsegment")) {
      return inertia_line ? check_inertia(r, s, inertia_line) : DYN_OK;
    }
    if (!strcmp(t, "mass")) {
      rc = dyn_lex_read_double(&r->lx, "mass", &s->mass_kg, r->err);
      if (rc == DYN_OK && s->mass_kg < 0) {
        rc = dyn_lex_error(&r->lx, r->err, DYN_ERR_VALUE, "segment '%s': mass %.10g is negative",
                           s->name, s->mass_kg);
      }
    } else if (!strcmp(t, "masscenter")) {
      rc = read_numbers(r, "masscenter", s->com_m, 3);
    } else if (!strcmp(t, "inertia")) {
      inertia_line = dyn_lex_line(&r->lx);
      rc = read_numbers(r, "inertia", s->inertia, 9);
    } else if ((rc = check_nested(r, t, "endsegment", "segment", s->name, line)) != DYN_OK) {
      /* error set */
    } else if (starts_with(t, "begin")) {
      rc = skip_block(r, t);
    } else if (is_display_kw(t)) {
      dyn_lex_skip_line(&r->lx);
    } else {
      unknown_keyword(r);
    }
    if (rc != DYN_OK) return rc;
  }
}

/* ---- joint --------------------------------------------------------------------------- */
static dyn_status read_dof(reader *r, dyn_jnt_joint *jt, jpend *p, int k) {
  dyn_jnt_dof *d = &jt->dof[k];
  const char *kw = dof_names[k];
  if (d->line) {
    return dyn_lex_error(&r->lx, r->err, DYN_ERR_DUPLICATE,
                         "joint '%s': '%s' given twice (first at line %d)", jt->name, kw, d->line);
  }
  d->line = dyn_lex_line(&r->lx);
  const char *t = dyn_lex_next(&r->lx);
  if (t && !strcmp(t, "constant")) {
    d->kind = DYN_DOF_CONSTANT;
    d->function = d->gencoord = -1;
    char after[32];
    snprintf(after, sizeof after, "%s constant", kw);
    return dyn_lex_read_double(&r->lx, after, &d->value, r->err);
  }
  if (t && !strcmp(t, "function")) {
    char after[32];
    snprintf(after, sizeof after, "%s function", kw);
    d->kind = DYN_DOF_FUNCTION;
    d->function = d->gencoord = -1;
    return dyn_lex_read_funcref(&r->lx, NULL, after, &p->fid[k], &p->gc[k], r->err);
  }
  if (!t) {
    return dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                         "expected 'constant <value>' or 'function f<N>(<gencoord>)' after '%s', "
                         "found end of file", kw);
  }
  return dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                       "expected 'constant <value>' or 'function f<N>(<gencoord>)' after '%s', "
                       "found '%.*s'", kw, SHOWN(t));
}

static dyn_status read_order(reader *r, dyn_jnt_joint *jt) {
  int seen[4] = {0, 0, 0, 0};
  for (int i = 0; i < 4; i++) {
    const char *t = dyn_lex_next(&r->lx);
    int v = -1;
    char qb[72];
    if (t && !strcmp(t, "t")) v = 0;
    if (t && !strcmp(t, "r1")) v = 1;
    if (t && !strcmp(t, "r2")) v = 2;
    if (t && !strcmp(t, "r3")) v = 3;
    if (v < 0 || seen[v]) {
      return dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                           "expected a permutation of 't r1 r2 r3' after 'order', found %s",
                           quote(t, qb, sizeof qb));
    }
    seen[v] = 1;
    jt->order[i] = v;
  }
  return DYN_OK;
}

static dyn_status read_joint(reader *r) {
  dyn_jnt_file *j = r->j;
  int line = dyn_lex_line(&r->lx);
  const char *t;
  dyn_status rc = dyn_lex_read_name(&r->lx, "a joint name", "beginjoint", &t, r->err);
  if (rc != DYN_OK) return rc;
  for (int i = 0; i < j->njoint; i++) {
    if (dyn_name_eq(j->joints[i].name, t)) {
      return dyn_lex_error(&r->lx, r->err, DYN_ERR_DUPLICATE,
                           "joint '%.*s' defined twice (first at line %d)", SHOWN(t),
                           j->joints[i].line);
    }
  }
  if (dyn_grow((void **)&j->joints, &r->capjnt, j->njoint + 1, sizeof(dyn_jnt_joint)) ||
      dyn_grow((void **)&r->jp, &r->capjp, j->njoint + 1, sizeof(jpend))) {
    return nomem(r);
  }
  dyn_jnt_joint *jt = &j->joints[j->njoint];
  jpend *p = &r->jp[j->njoint];
  j->njoint++;
  memset(jt, 0, sizeof *jt);
  memset(p, 0, sizeof *p);
  jt->line = line;
  jt->parent = jt->child = -1;
  for (int i = 0; i < 4; i++) jt->order[i] = i;
  for (int a = 0; a < 3; a++) {
    for (int b = 0; b < 3; b++) jt->axis[a][b] = a == b;
  }
  for (int k = 0; k < 6; k++) jt->dof[k].function = jt->dof[k].gencoord = -1;
  jt->name = dyn_strdup(t);
  if (!jt->name) return nomem(r);
  for (;;) {
    t = dyn_lex_next(&r->lx);
    if (!t) {
      return dyn_error_set(r->err, DYN_ERR_PARSE, dyn_lex_file(&r->lx), line,
                           "expected 'endjoint' to close joint '%s', found end of file", jt->name);
    }
    if (!strcmp(t, "endjoint")) break;
    int k = -1;
    for (int i = 0; i < 6; i++) {
      if (!strcmp(t, dof_names[i])) k = i;
    }
    if (k >= 0) {
      rc = read_dof(r, jt, p, k);
    } else if (!strcmp(t, "segments")) {
      p->seg_line = dyn_lex_line(&r->lx);
      rc = read_name_arg(r, "segments", "a parent segment name", &p->parent);
      if (rc == DYN_OK) rc = read_name_arg(r, "segments", "a child segment name", &p->child);
    } else if (!strcmp(t, "order")) {
      rc = read_order(r, jt);
    } else if (!strcmp(t, "axis1") || !strcmp(t, "axis2") || !strcmp(t, "axis3")) {
      int a = t[4] - '1';
      char kw[8];
      snprintf(kw, sizeof kw, "%s", t);
      double v[3];
      rc = read_numbers(r, kw, v, 3);
      double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      if (rc == DYN_OK && !(len > 0 && isfinite(len))) {
        rc = dyn_lex_error(&r->lx, r->err, DYN_ERR_VALUE,
                           "joint '%s': %s is the zero vector; expected a rotation axis",
                           jt->name, kw);
      }
      if (rc == DYN_OK) {
        for (int b = 0; b < 3; b++) jt->axis[a][b] = v[b] / len;
        p->axis_given[a] = 1;
      }
    } else if (!strcmp(t, "pretransform")) {
      double m[16];
      rc = read_numbers(r, "pretransform", m, 16);
    } else if (!strcmp(t, "loopjoint")) {
      /* nothing */
    } else if ((rc = check_nested(r, t, "endjoint", "joint", jt->name, line)) != DYN_OK) {
      /* error set */
    } else if (starts_with(t, "begin")) {
      rc = skip_block(r, t);
    } else if (is_display_kw(t)) {
      dyn_lex_skip_line(&r->lx);
    } else {
      unknown_keyword(r);
    }
    if (rc != DYN_OK) return rc;
  }
  /* all six DOFs, the segments, and the axes of non-trivial rotations are required */
  for (int k = 0; k < 6; k++) {
    if (!jt->dof[k].line) {
      return dyn_error_set(r->err, DYN_ERR_MISSING, dyn_lex_file(&r->lx), line,
                           "joint '%s': missing '%s' (all of tx ty tz r1 r2 r3 are required)",
                           jt->name, dof_names[k]);
    }
  }
  if (!p->parent) {
    return dyn_error_set(r->err, DYN_ERR_MISSING, dyn_lex_file(&r->lx), line,
                         "joint '%s': missing 'segments <parent> <child>'", jt->name);
  }
  int nontrivial = 0;
  for (int k = 3; k < 6; k++) {
    if (jt->dof[k].kind == DYN_DOF_FUNCTION || jt->dof[k].value != 0.0) nontrivial = 1;
  }
  for (int a = 0; a < 3 && nontrivial; a++) {
    if (!p->axis_given[a]) {
      return dyn_error_set(r->err, DYN_ERR_MISSING, dyn_lex_file(&r->lx), line,
                           "joint '%s': missing 'axis%d' (axis1..3 are required when a rotation "
                           "is a function or a non-zero constant)", jt->name, a + 1);
    }
  }
  /* rotation constants: degrees -> rad (F3) */
  for (int k = 3; k < 6; k++) {
    if (jt->dof[k].kind == DYN_DOF_CONSTANT) jt->dof[k].value /= DEG_PER_RAD;
  }
  return DYN_OK;
}

/* ---- gencoord ------------------------------------------------------------------------ */
static dyn_status read_restraint(reader *r, gpend *p, int which, const char *kw) {
  const char *t = dyn_lex_next(&r->lx);
  int id;
  char qb[72];
  if (!t || !dyn_parse_function_name(t, &id)) {
    return dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                         "expected a function name f<N> after '%s', found %s", kw,
                         quote(t, qb, sizeof qb));
  }
  p->fid[which] = id;
  p->fline[which] = dyn_lex_line(&r->lx);
  return DYN_OK;
}

static dyn_status read_gencoord(reader *r) {
  dyn_jnt_file *j = r->j;
  int line = dyn_lex_line(&r->lx);
  const char *t;
  dyn_status rc = dyn_lex_read_name(&r->lx, "a gencoord name", "begingencoord", &t, r->err);
  if (rc != DYN_OK) return rc;
  int dup = dyn_jnt_find_gencoord(j, t);
  if (dup >= 0) {
    return dyn_lex_error(&r->lx, r->err, DYN_ERR_DUPLICATE,
                         "gencoord '%.*s' defined twice (first at line %d)", SHOWN(t),
                         j->gencoords[dup].line);
  }
  if (dyn_grow((void **)&j->gencoords, &r->capgc, j->ngencoord + 1, sizeof(dyn_jnt_gencoord)) ||
      dyn_grow((void **)&r->gp, &r->capgp, j->ngencoord + 1, sizeof(gpend))) {
    return nomem(r);
  }
  dyn_jnt_gencoord *g = &j->gencoords[j->ngencoord];
  gpend *p = &r->gp[j->ngencoord];
  j->ngencoord++;
  memset(g, 0, sizeof *g);
  memset(p, 0, sizeof *p);
  g->line = line;
  g->joint = g->dof = -1;
  g->clamped = 1;
  g->restraint = g->min_restraint = g->max_restraint = -1;
  g->restraint_active = 1;
  g->rotational = 1;
  g->user_per_si = DEG_PER_RAD;
  p->fid[0] = p->fid[1] = p->fid[2] = -1;
  p->range_user[0] = 0.0; /* default range [0, 90] (docs/formats.md#jnt-gencoords) */
  p->range_user[1] = 90.0;
  g->name = dyn_strdup(t);
  if (!g->name) return nomem(r);
  for (;;) {
    t = dyn_lex_next(&r->lx);
    if (!t) {
      return dyn_error_set(r->err, DYN_ERR_PARSE, dyn_lex_file(&r->lx), line,
                           "expected 'endgencoord' to close gencoord '%s', found end of file",
                           g->name);
    }
    if (!strcmp(t, "endgencoord")) break;
    if (!strcmp(t, "range")) {
      rc = read_numbers(r, "range", p->range_user, 2);
      if (rc == DYN_OK && p->range_user[0] > p->range_user[1]) {
        double tmp = p->range_user[0];
        p->range_user[0] = p->range_user[1];
        p->range_user[1] = tmp;
      }
    } else if (!strcmp(t, "default_value")) {
      rc = dyn_lex_read_double(&r->lx, "default_value", &p->default_user, r->err);
      p->has_default = 1;
      p->default_line = dyn_lex_line(&r->lx);
    } else if (!strcmp(t, "clamped")) {
      rc = read_flag(r, "clamped", &g->clamped);
    } else if (!strcmp(t, "unclamped")) {
      int v;
      rc = read_flag(r, "unclamped", &v);
      g->clamped = !v;
    } else if (!strcmp(t, "locked")) {
      rc = read_flag(r, "locked", &g->locked);
    } else if (!strcmp(t, "unlocked")) {
      int v;
      rc = read_flag(r, "unlocked", &v);
      g->locked = !v;
    } else if (!strcmp(t, "wrap")) {
      rc = read_flag(r, "wrap", &g->wrap);
    } else if (!strcmp(t, "active")) {
      rc = read_flag(r, "active", &g->restraint_active);
    } else if (!strcmp(t, "restraint")) {
      rc = read_restraint(r, p, 0, "restraint");
    } else if (!strcmp(t, "minrestraint")) {
      rc = read_restraint(r, p, 1, "minrestraint");
    } else if (!strcmp(t, "maxrestraint")) {
      rc = read_restraint(r, p, 2, "maxrestraint");
    } else if (!strcmp(t, "pd_stiffness")) {
      rc = dyn_lex_read_double(&r->lx, "pd_stiffness", &g->pd_stiffness, r->err);
    } else if ((rc = check_nested(r, t, "endgencoord", "gencoord", g->name, line)) != DYN_OK) {
      /* error set */
    } else if (starts_with(t, "begin")) {
      rc = skip_block(r, t);
    } else if (is_display_kw(t)) {
      dyn_lex_skip_line(&r->lx);
    } else {
      unknown_keyword(r);
    }
    if (rc != DYN_OK) return rc;
  }
  return DYN_OK;
}

/* ---- wrap object --------------------------------------------------------------------- */
static dyn_status read_wrap(reader *r) {
  dyn_jnt_file *j = r->j;
  int line = dyn_lex_line(&r->lx);
  const char *t;
  dyn_status rc = dyn_lex_read_name(&r->lx, "a wrap object name", "beginwrapobject", &t, r->err);
  if (rc != DYN_OK) return rc;
  for (int i = 0; i < j->nwrap; i++) {
    if (dyn_name_eq(j->wraps[i].name, t)) {
      return dyn_lex_error(&r->lx, r->err, DYN_ERR_DUPLICATE,
                           "wrap object '%.*s' defined twice (first at line %d)", SHOWN(t),
                           j->wraps[i].line);
    }
  }
  if (dyn_grow((void **)&j->wraps, &r->capwrap, j->nwrap + 1, sizeof(dyn_jnt_wrap)) ||
      dyn_grow((void **)&r->wseg, &r->capws, j->nwrap + 1, sizeof(char *))) {
    return nomem(r);
  }
  dyn_jnt_wrap *w = &j->wraps[j->nwrap];
  char **wseg = &r->wseg[j->nwrap];
  j->nwrap++;
  memset(w, 0, sizeof *w);
  *wseg = NULL;
  w->line = line;
  w->segment = -1;
  w->name = dyn_strdup(t);
  if (!w->name) return nomem(r);
  for (;;) {
    t = dyn_lex_next(&r->lx);
    if (!t) {
      return dyn_error_set(r->err, DYN_ERR_PARSE, dyn_lex_file(&r->lx), line,
                           "expected 'endwrapobject' to close wrap object '%s', found end of file",
                           w->name);
    }
    if (!strcmp(t, "endwrapobject")) break;
    if (!strcmp(t, "wraptype")) {
      rc = read_name_arg(r, "wraptype", "sphere|cylinder|ellipsoid|torus", &w->type);
    } else if (!strcmp(t, "segment")) {
      rc = read_name_arg(r, "segment", "a segment name", wseg);
    } else if (!strcmp(t, "radius")) {
      /* 1 (sphere, cylinder), 2 (torus) or 3 (ellipsoid) numbers */
      rc = dyn_lex_read_double(&r->lx, "radius", &w->radius[0], r->err);
      for (int i = 1; i < 3 && rc == DYN_OK && dyn_lex_more_on_line(&r->lx); i++) {
        double v;
        const char *pk = dyn_lex_peek(&r->lx, NULL);
        if (!pk) break;
        if (!dyn_parse_number(pk, &v) || !isfinite(v)) break;
        dyn_lex_next(&r->lx);
        w->radius[i] = v;
      }
    } else if (!strcmp(t, "height")) {
      rc = dyn_lex_read_double(&r->lx, "height", &w->height_m, r->err);
    } else if (!strcmp(t, "translation") || !strcmp(t, "translate")) {
      rc = read_numbers(r, "translation", w->translation_m, 3);
    } else if (!strcmp(t, "xyz_body_rotation") || !strcmp(t, "xyz_space_rotation")) {
      char kw[24];
      snprintf(kw, sizeof kw, "%s", t);
      rc = read_numbers(r, kw, w->rotation_rad, 3);
      for (int i = 0; i < 3; i++) w->rotation_rad[i] /= DEG_PER_RAD;
    } else if (!strcmp(t, "rotationaxis")) {
      double v[3];
      rc = read_numbers(r, "rotationaxis", v, 3);
    } else if (!strcmp(t, "rotationangle")) {
      double v;
      rc = dyn_lex_read_double(&r->lx, "rotationangle", &v, r->err);
    } else if (!strcmp(t, "quadrant") || !strcmp(t, "wrapmethod") || !strcmp(t, "active") ||
               !strcmp(t, "visible") || !strcmp(t, "show_wrap_pts")) {
      dyn_lex_skip_line(&r->lx);
    } else if ((rc = check_nested(r, t, "endwrapobject", "wrap object", w->name, line)) != DYN_OK) {
      /* error set */
    } else {
      unknown_keyword(r);
    }
    if (rc != DYN_OK) return rc;
  }
  return DYN_OK;
}

static dyn_status read_gravity(reader *r) {
  const char *t = dyn_lex_next(&r->lx);
  double *g = r->j->gravity;
  const double G = 9.80665;
  if (!t) {
    return dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                         "expected X -X Y -Y Z -Z zero or none after 'gravity', found end of file");
  }
  g[0] = g[1] = g[2] = 0.0;
  const char *a = t[0] == '+' ? t + 1 : t;
  int sign = 1;
  if (a[0] == '-') {
    sign = -1;
    a++;
  }
  if (!strcmp(t, "zero") || !strcmp(t, "none")) return DYN_OK;
  if ((a[0] == 'X' || a[0] == 'Y' || a[0] == 'Z' || a[0] == 'x' || a[0] == 'y' || a[0] == 'z') &&
      a[1] == '\0') {
    int axis = (a[0] == 'X' || a[0] == 'x') ? 0 : (a[0] == 'Y' || a[0] == 'y') ? 1 : 2;
    g[axis] = sign * G;
    return DYN_OK;
  }
  return dyn_lex_error(&r->lx, r->err, DYN_ERR_VALUE,
                       "expected X -X Y -Y Z -Z zero or none after 'gravity', found '%.*s'",
                       SHOWN(t));
}

/* ---- resolution ---------------------------------------------------------------------- */
static int identity_sign(const dyn_function *f) {
  if (f->n != 2 || f->kind == DYN_FUNC_STEP) return 0;
  /* exact equality after parsing: SIMM writes the identity as e.g. (-360,-360) (360,360);
     tolerance 1e-9 relative covers values printed with 10+ digits */
  double tol0 = 1e-9 * fmax(1.0, fabs(f->x[0])), tol1 = 1e-9 * fmax(1.0, fabs(f->x[1]));
  if (fabs(f->y[0] - f->x[0]) <= tol0 && fabs(f->y[1] - f->x[1]) <= tol1) return 1;
  if (fabs(f->y[0] + f->x[0]) <= tol0 && fabs(f->y[1] + f->x[1]) <= tol1) return -1;
  return 0;
}

static dyn_status resolve(reader *r) {
  dyn_jnt_file *j = r->j;
  const char *file = r->lx.pp.nfile ? r->lx.pp.files[0] : "";
  if (j->nsegment == 0) {
    return dyn_error_set(r->err, DYN_ERR_MISSING, file, 0,
                         "no segment defined (expected at least one 'beginsegment')");
  }
  for (int ij = 0; ij < j->njoint; ij++) {
    dyn_jnt_joint *jt = &j->joints[ij];
    jpend *p = &r->jp[ij];
    jt->parent = dyn_jnt_find_segment(j, p->parent);
    jt->child = dyn_jnt_find_segment(j, p->child);
    if (jt->parent < 0 || jt->child < 0) {
      return dyn_error_set(r->err, DYN_ERR_UNDEFINED, file, p->seg_line,
                           "joint '%s': segment '%.60s' is not defined", jt->name,
                           jt->parent < 0 ? p->parent : p->child);
    }
    for (int k = 0; k < 6; k++) {
      dyn_jnt_dof *d = &jt->dof[k];
      if (d->kind != DYN_DOF_FUNCTION) continue;
      d->function = dyn_jnt_find_function(j, p->fid[k]);
      if (d->function < 0) {
        return dyn_error_set(r->err, DYN_ERR_UNDEFINED, file, d->line,
                             "joint '%s': %s uses function f%d, which is not defined", jt->name,
                             dof_names[k], p->fid[k]);
      }
      d->gencoord = dyn_jnt_find_gencoord(j, p->gc[k]);
      if (d->gencoord < 0) {
        return dyn_error_set(r->err, DYN_ERR_UNDEFINED, file, d->line,
                             "joint '%s': %s uses gencoord '%.60s', which is not defined",
                             jt->name, dof_names[k], p->gc[k]);
      }
    }
  }
  for (int ig = 0; ig < j->ngencoord; ig++) {
    dyn_jnt_gencoord *g = &j->gencoords[ig];
    gpend *p = &r->gp[ig];
    int *dst[3] = {&g->restraint, &g->min_restraint, &g->max_restraint};
    static const char *const kw[3] = {"restraint", "minrestraint", "maxrestraint"};
    for (int i = 0; i < 3; i++) {
      if (p->fid[i] < 0) continue;
      *dst[i] = dyn_jnt_find_function(j, p->fid[i]);
      if (*dst[i] < 0) {
        return dyn_error_set(r->err, DYN_ERR_UNDEFINED, file, p->fline[i],
                             "gencoord '%s': %s f%d is not defined", g->name, kw[i], p->fid[i]);
      }
    }
    /* identity DOF (docs/formats.md#jnt-joints) */
    for (int ij = 0; ij < j->njoint && g->joint < 0; ij++) {
      for (int k = 0; k < 6; k++) {
        const dyn_jnt_dof *d = &j->joints[ij].dof[k];
        if (d->kind != DYN_DOF_FUNCTION || d->gencoord != ig) continue;
        int s = identity_sign(&j->functions[d->function]);
        if (s) {
          g->joint = ij;
          g->dof = k;
          g->rotational = k >= 3;
          g->user_per_si = (k >= 3 ? DEG_PER_RAD : 1.0) * s;
          break;
        }
      }
    }
    /* SI: default clipped into the range in user units, then both converted */
    double dv = p->has_default ? p->default_user : 0.0;
    if (!p->has_default) dv = fmin(fmax(dv, p->range_user[0]), p->range_user[1]);
    if (p->has_default && (dv < p->range_user[0] || dv > p->range_user[1])) {
      dyn_io_warn(&j->warning_list, &j->nwarning, file, p->default_line,
                  "gencoord %s: default_value %.10g is outside its range [%.10g, %.10g] (used as "
                  "given)", g->name, dv, p->range_user[0], p->range_user[1]);
    }
    double a = p->range_user[0] / g->user_per_si, b = p->range_user[1] / g->user_per_si;
    g->range[0] = fmin(a, b);
    g->range[1] = fmax(a, b);
    g->default_value = dv / g->user_per_si;
  }
  for (int iw = 0; iw < j->nwrap; iw++) {
    dyn_jnt_wrap *w = &j->wraps[iw];
    if (!r->wseg[iw]) {
      return dyn_error_set(r->err, DYN_ERR_MISSING, file, w->line,
                           "wrap object '%s': missing 'segment <name>'", w->name);
    }
    w->segment = dyn_jnt_find_segment(j, r->wseg[iw]);
    if (w->segment < 0) {
      return dyn_error_set(r->err, DYN_ERR_UNDEFINED, file, w->line,
                           "wrap object '%s': segment '%.60s' is not defined", w->name,
                           r->wseg[iw]);
    }
  }
  j->ground = 0;
  for (int i = 0; i < j->nsegment; i++) {
    if (!strcmp(j->segments[i].name, "ground")) {
      j->ground = i;
      break;
    }
  }
  return DYN_OK;
}

static dyn_status read_top(reader *r) {
  const char *t;
  dyn_status rc = DYN_OK;
  dyn_function_kind kind;
  const char *end_kw;
  while (rc == DYN_OK && (t = dyn_lex_next(&r->lx)) != NULL) {
    if (!strcmp(t, "beginsegment")) {
      rc = read_segment(r);
    } else if (!strcmp(t, "beginjoint")) {
      rc = read_joint(r);
    } else if (!strcmp(t, "begingencoord")) {
      rc = read_gencoord(r);
    } else if (dyn_function_begin_kind(t, &kind, &end_kw)) {
      rc = read_function(r, t);
    } else if (!strcmp(t, "beginwrapobject")) {
      rc = read_wrap(r);
    } else if (!strcmp(t, "name")) {
      free(r->j->name);
      r->j->name = NULL;
      rc = dyn_lex_rest_of_line(&r->lx, &r->j->name, r->err);
    } else if (!strcmp(t, "gravity")) {
      rc = read_gravity(r);
    } else if (!strcmp(t, "muscle_file")) {
      rc = read_name_arg(r, "muscle_file", "a file name", &r->j->muscle_file);
    } else if (starts_with(t, "begin")) {
      rc = skip_block(r, t);
    } else if (is_display_kw(t)) {
      dyn_lex_skip_line(&r->lx);
    } else {
      unknown_keyword(r);
    }
  }
  return rc;
}

dyn_status dyn_jnt_read(const char *path, dyn_jnt_file *out, dyn_error *err) {
  if (!out) return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "out is NULL");
  memset(out, 0, sizeof *out);
  if (!path) return dyn_error_set(err, DYN_ERR_BAD_ARG, "", 0, "path is NULL");
  reader r;
  memset(&r, 0, sizeof r);
  r.j = out;
  r.err = err;
  out->gravity[1] = -9.80665;
  out->ground = -1;
  dyn_status rc = dyn_lex_open(&r.lx, path, DYN_LEX_PREPROCESS, err);
  if (rc == DYN_OK) {
    out->path = dyn_strdup(path);
    rc = out->path ? read_top(&r) : nomem(&r);
  }
  if (rc == DYN_OK) rc = resolve(&r);
  if (rc == DYN_OK) dyn_pp_take_warnings(&r.lx.pp, out->warnings, &out->warning_list, &out->nwarning);
  for (int i = 0; i < out->njoint; i++) {
    free(r.jp[i].parent);
    free(r.jp[i].child);
    for (int k = 0; k < 6; k++) free(r.jp[i].gc[k]);
  }
  for (int i = 0; i < out->nwrap; i++) free(r.wseg[i]);
  free(r.jp);
  free(r.gp);
  free(r.wseg);
  dyn_lex_close(&r.lx);
  if (rc != DYN_OK) dyn_jnt_free(out);
  return rc;
}

void dyn_jnt_free(dyn_jnt_file *j) {
  if (!j) return;
  free(j->path);
  free(j->name);
  for (int i = 0; i < j->nsegment; i++) free(j->segments[i].name);
  free(j->segments);
  for (int i = 0; i < j->njoint; i++) free(j->joints[i].name);
  free(j->joints);
  for (int i = 0; i < j->ngencoord; i++) free(j->gencoords[i].name);
  free(j->gencoords);
  for (int i = 0; i < j->nfunction; i++) dyn_function_free(&j->functions[i]);
  free(j->functions);
  for (int i = 0; i < j->nwrap; i++) {
    free(j->wraps[i].name);
    free(j->wraps[i].type);
  }
  free(j->wraps);
  free(j->muscle_file);
  free(j->warning_list);
  memset(j, 0, sizeof *j);
}

int dyn_jnt_find_segment(const dyn_jnt_file *j, const char *name) {
  if (!j || !name) return -1;
  for (int i = 0; i < j->nsegment; i++) {
    if (j->segments[i].name && dyn_name_eq(j->segments[i].name, name)) return i;
  }
  return -1;
}

int dyn_jnt_find_gencoord(const dyn_jnt_file *j, const char *name) {
  if (!j || !name) return -1;
  for (int i = 0; i < j->ngencoord; i++) {
    if (j->gencoords[i].name && dyn_name_eq(j->gencoords[i].name, name)) return i;
  }
  return -1;
}

int dyn_jnt_find_function(const dyn_jnt_file *j, int id) {
  if (!j) return -1;
  for (int i = 0; i < j->nfunction; i++) {
    if (j->functions[i].id == id) return i;
  }
  return -1;
}
