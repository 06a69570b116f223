/* msl_read.c -- SIMM / Dynamics Pipeline muscle file (.msl) reader (docs/formats.md#muscle-file).
 *
 * Dialect accepted (F4):
 *  - preprocessed like the joint file (docs/formats.md#preprocessing); blanks separate tokens, LF
 *    or CRLF; a token starting with '#' skips the rest of its line; keywords are case-sensitive.
 *  - top level: begindynamicparameters <names> enddynamicparameters; beginmuscle defaultmuscle
 *    ... endmuscle (at most one); beginmuscle <name> ... endmuscle; function blocks
 *    beginfunction / beginnaturalcubicspline / beginlinearfunction / beginstepfunction /
 *    begingcvspline f<N> (used by moving points and `..._curve f<N>` / `excitation f<N>(x)`
 *    references; a redefinition replaces the earlier one and counts DYN_WARN_UNKNOWN_KEYWORD);
 *    other begin<x> blocks are skipped to end<x>; other keywords are counted as
 *    DYN_WARN_UNKNOWN_KEYWORD and skipped alone.
 *  - muscle block: beginpoints ... endpoints with one point per line
 *      <x|f<N>(gc)> <y|f<N>(gc)> <z|f<N>(gc)> segment <seg> [ranges <n> (<gc> (<lo>, <hi>))*n]
 *      [range <gc> (<lo>, <hi>)]     (lo/hi sorted, file units)
 *    max_force, optimal_fiber_length, tendon_slack_length, pennation_angle (degrees, 0 <= a <
 *    90), max_contraction_velocity, muscle_model <1-10>, excitation_format step_function |
 *    spline_fit | natural_cubic | linear_function | gcv_spline, beginexcitation [<abscissa>]
 *    ... endexcitation (abscissa default `time`), excitation f<N>(<abscissa>),
 *    begin{tendonforcelength,activeforcelength,passiveforcelength,forcevelocity}curve blocks,
 *    {tendon_force_length,active_force_length,passive_force_length,force_velocity}_curve f<N>,
 *    wrapobject <name> [hybrid|midpoint|axial] [range p1 p2], activation <a>, output yes/no,
 *    begingroups ... endgroups, min/max_thickness, min/max_material, visible (ignored), and
 *    `<declared dynamic parameter> <value>`. The model-4 constants timescale, activation1,
 *    activation2, damping are accepted even when not declared (superset of the Pipeline).
 * After reading: every muscle inherits unset parameters, curves, excitation (format and
 * points), dynamic parameters and model number from defaultmuscle, then the built-in defaults
 * of docs/formats.md#msl-muscle-keywords (timescale 0.1, activation1 7.667, activation2 1.459854,
 * damping 0.1, model 4, max_contraction_velocity 10, pennation 0) and the SIMM default curves
 * (msl_defaults.c). Excitation points are interpolated with the muscle's excitation_format (step
 * functions give 0 before the first point, docs/formats.md#msl-excitations). Model-8 muscles with
 * onset, offset and level (names of docs/formats.md#onset-offset-and-level, first match wins;
 * `activation` last for the level) get has_pulse. Errors: DYN_ERR_PARSE syntax; DYN_ERR_VALUE bad
 * or out-of-range number; DYN_ERR_MISSING F0/L0/Ls (naming the muscle and its line) or a partial
 * onset/offset/level; DYN_ERR_UNDEFINED f<N> not defined in this file; DYN_ERR_DUPLICATE muscle
 * defined twice; DYN_ERR_UNSUPPORTED muscle model other than 4 or 8.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/io_internal.h"
#include "io/msl_defaults.h"

#define DEG_PER_RAD (180.0 / 3.14159265358979323846)
#define SHOWN(t) (int)(strlen(t) > 60 ? 60 : strlen(t)), (t)

enum { C_TENDON = 0, C_ACTIVE, C_PASSIVE, C_FV, NCURVE };

static const char *const curve_block[NCURVE] = {
    "begintendonforcelengthcurve", "beginactiveforcelengthcurve",
    "beginpassiveforcelengthcurve", "beginforcevelocitycurve"};
static const char *const curve_end[NCURVE] = {
    "endtendonforcelengthcurve", "endactiveforcelengthcurve", "endpassiveforcelengthcurve",
    "endforcevelocitycurve"};
static const char *const curve_ref[NCURVE] = {"tendon_force_length_curve",
                                              "active_force_length_curve",
                                              "passive_force_length_curve", "force_velocity_curve"};
static const char *const curve_what[NCURVE] = {"tendon force-length curve",
                                               "active force-length curve",
                                               "passive force-length curve",
                                               "force-velocity curve"};

/* onset/offset/level names of docs/formats.md#onset-offset-and-level, first match wins */
static const char *const onset_names[] = {"onset", "onset_time", "excitation_onset", "exc_onset",
                                          "start_time", NULL};
static const char *const offset_names[] = {"offset", "offset_time", "excitation_offset",
                                           "exc_offset", "end_time", "stop_time", NULL};
static const char *const level_names[] = {"level", "excitation_level", "activation_level",
                                          "exc_level", NULL};

/* per-muscle bookkeeping resolved after reading */
typedef struct mpend {
  int model_line, format_line, line;
  int has_model, has_format, has_output;
  int curve_fid[NCURVE], curve_line[NCURVE]; /* `..._curve f<N>` references, -1 if none */
  int exc_fid, exc_line;                     /* `excitation f<N>(x)`, -1 if none */
  int exc_block;                             /* 1 if beginexcitation (function is anonymous) */
  int *pt_fid;                               /* (npoint x 3) moving-point function ids or -1 */
  int *pt_line;                              /* (npoint) */
  int cappt;
} mpend;

typedef struct reader {
  dyn_lexer lx;
  dyn_msl_file *m;
  dyn_error *err;
  int capfn, capmus, capdyn;
  mpend *mp;       /* (nmuscle) */
  int capmp;
  mpend dp;        /* of the default muscle */
  int default_curve[NCURVE]; /* index of built-in default curves once created, else -1 */
} reader;

static dyn_status nomem(reader *r) {
  return dyn_lex_error(&r->lx, r->err, DYN_ERR_NOMEM, "out of memory");
}

static const char *quote(const char *t, char *buf, size_t n) { return dyn_lex_quote(t, buf, n); }

static int starts_with(const char *s, const char *p) { return !strncmp(s, p, strlen(p)); }

static dyn_status skip_block(reader *r, const char *begin_tok) {
  return dyn_lex_skip_block(&r->lx, begin_tok, r->err);
}

static int add_function(reader *r, dyn_function *f) {
  dyn_msl_file *m = r->m;
  if (dyn_grow((void **)&m->functions, &r->capfn, m->nfunction + 1, sizeof(dyn_function))) {
    return -1;
  }
  m->functions[m->nfunction] = *f;
  memset(f, 0, sizeof *f);
  return m->nfunction++;
}

static int find_function(const dyn_msl_file *m, int id) {
  for (int i = 0; i < m->nfunction; i++) {
    if (m->functions[i].id == id) return i;
  }
  return -1;
}

static int find_dynamic(const dyn_msl_file *m, const char *name) {
  for (int i = 0; i < m->ndynamic; i++) {
    if (!strcmp(m->dynamic_params[i], name)) return i;
  }
  return -1;
}

/* ---- top-level function blocks ------------------------------------------------------- */
static dyn_status read_function(reader *r, const char *begin_tok) {
  dyn_function f;
  dyn_status rc = dyn_lex_read_function_block(&r->lx, begin_tok, &f, r->err);
  if (rc != DYN_OK) return rc;
  const int id = f.id;
  int old = find_function(r->m, id);
  if (old >= 0) {
    dyn_function_free(&r->m->functions[old]);
    r->m->functions[old] = f;
    r->m->warnings[DYN_WARN_UNKNOWN_KEYWORD]++;
    dyn_io_warn(&r->m->warning_list, &r->m->nwarning, dyn_lex_file(&r->lx), f.line,
                "function f%d defined again: this definition replaces the earlier one", id);
    return DYN_OK;
  }
  if (add_function(r, &f) < 0) {
    dyn_function_free(&f);
    return nomem(r);
  }
  return DYN_OK;
}

/* ---- points -------------------------------------------------------------------------- */
static dyn_status read_range(reader *r, dyn_msl_point *p, const char *kw) {
  dyn_msl_range *nr = realloc(p->ranges, (size_t)(p->nrange + 1) * sizeof *nr);
  if (!nr) return nomem(r);
  p->ranges = nr;
  dyn_msl_range *g = &p->ranges[p->nrange];
  memset(g, 0, sizeof *g);
  const char *t;
  dyn_status rc = dyn_lex_read_name(&r->lx, "a gencoord name", kw, &t, r->err);
  if (rc != DYN_OK) return rc;
  g->gencoord = dyn_strdup(t);
  if (!g->gencoord) return nomem(r);
  p->nrange++;
  rc = dyn_lex_read_pair(&r->lx, g->gencoord, &g->lo, &g->hi, r->err);
  if (rc == DYN_OK && g->lo > g->hi) {
    double tmp = g->lo;
    g->lo = g->hi;
    g->hi = tmp;
  }
  return rc;
}

static dyn_status read_point(reader *r, dyn_msl_muscle *mu, mpend *mp, const char *first) {
  if (dyn_grow((void **)&mu->points, &mp->cappt, mu->npoint + 1, sizeof(dyn_msl_point))) {
    return nomem(r);
  }
  int *fid = realloc(mp->pt_fid, (size_t)(mu->npoint + 1) * 3 * sizeof(int));
  if (!fid) return nomem(r);
  mp->pt_fid = fid;
  int *pl = realloc(mp->pt_line, (size_t)(mu->npoint + 1) * sizeof(int));
  if (!pl) return nomem(r);
  mp->pt_line = pl;
  dyn_msl_point *p = &mu->points[mu->npoint];
  int ip = mu->npoint++;
  memset(p, 0, sizeof *p);
  p->line = dyn_lex_line(&r->lx);
  mp->pt_line[ip] = p->line;
  static const char *const coord[3] = {"x", "y", "z"};
  dyn_status rc = DYN_OK;
  for (int c = 0; c < 3 && rc == DYN_OK; c++) {
    p->moving[c] = -1;
    mp->pt_fid[3 * ip + c] = -1;
    const char *t = c == 0 ? first : dyn_lex_next(&r->lx);
    char qb[72], after[64];
    snprintf(after, sizeof after, "point %s coordinate of muscle %s", coord[c], mu->name);
    if (!t) {
      return dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                           "expected a number or f<N>(<gencoord>) for the %s, found end of file",
                           after);
    }
    if (t[0] == 'f' && t[1] >= '0' && t[1] <= '9') {
      char tb[128];
      snprintf(tb, sizeof tb, "%s", t);
      rc = dyn_lex_read_funcref(&r->lx, tb, after, &mp->pt_fid[3 * ip + c], &p->moving_gc[c],
                                r->err);
      continue;
    }
    double v;
    if (!dyn_parse_number(t, &v) || !isfinite(v)) {
      return dyn_lex_error(&r->lx, r->err, DYN_ERR_VALUE,
                           "expected a number or f<N>(<gencoord>) for the %s, found %s", after,
                           quote(t, qb, sizeof qb));
    }
    p->p_m[c] = v;
  }
  if (rc != DYN_OK) return rc;
  const char *t = dyn_lex_next(&r->lx);
  char qb[72];
  if (!t || strcmp(t, "segment")) {
    return dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                         "muscle %s: expected 'segment <name>' after the point coordinates, "
                         "found %s", mu->name, quote(t, qb, sizeof qb));
  }
  rc = dyn_lex_read_name(&r->lx, "a segment name", "segment", &t, r->err);
  if (rc != DYN_OK) return rc;
  p->segment = dyn_strdup(t);
  if (!p->segment) return nomem(r);
  /* optional ranges on the same line */
  while (dyn_lex_more_on_line(&r->lx)) {
    t = dyn_lex_next(&r->lx);
    if (!strcmp(t, "ranges")) {
      int n;
      rc = dyn_lex_read_int(&r->lx, "ranges", &n, r->err);
      if (rc == DYN_OK && (n < 1 || n > 64)) {
        rc = dyn_lex_error(&r->lx, r->err, DYN_ERR_VALUE,
                           "expected 1 to 64 gencoord ranges after 'ranges', found %d", n);
      }
      for (int i = 0; i < n && rc == DYN_OK; i++) rc = read_range(r, p, "ranges");
    } else if (!strcmp(t, "range")) {
      rc = read_range(r, p, "range");
    } else {
      rc = dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                         "muscle %s: expected 'ranges', 'range' or the end of the point line, "
                         "found %s", mu->name, quote(t, qb, sizeof qb));
    }
    if (rc != DYN_OK) return rc;
  }
  return DYN_OK;
}

static dyn_status read_points(reader *r, dyn_msl_muscle *mu, mpend *mp) {
  int line = dyn_lex_line(&r->lx);
  for (;;) {
    const char *t = dyn_lex_next(&r->lx);
    if (!t) {
      return dyn_error_set(r->err, DYN_ERR_PARSE, dyn_lex_file(&r->lx), line,
                           "muscle %s: expected 'endpoints' to close 'beginpoints', found end of "
                           "file", mu->name);
    }
    if (!strcmp(t, "endpoints")) return DYN_OK;
    int fid;
    char fb[64];
    snprintf(fb, sizeof fb, "%.*s", (int)strcspn(t, "("), t);
    if (!strchr("0123456789.+-", t[0]) && !dyn_parse_function_name(fb, &fid)) {
      char qb[72];
      return dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                           "muscle %s: expected a point line or 'endpoints' (beginpoints at line "
                           "%d), found %s", mu->name, line, quote(t, qb, sizeof qb));
    }
    char tb[128];
    snprintf(tb, sizeof tb, "%s", t);
    dyn_status rc = read_point(r, mu, mp, tb);
    if (rc != DYN_OK) return rc;
  }
}

/* ---- muscle block -------------------------------------------------------------------- */
static void muscle_init(dyn_msl_muscle *mu, mpend *mp) {
  memset(mu, 0, sizeof *mu);
  memset(mp, 0, sizeof *mp);
  mu->max_force_N = mu->opt_fiber_length_m = mu->tendon_slack_length_m = NAN;
  mu->pennation_rad = mu->max_contraction_velocity = NAN;
  mu->timescale_s = mu->activation1 = mu->activation2 = mu->damping = NAN;
  mu->activation = NAN;
  mu->onset_s = mu->offset_s = mu->level = NAN;
  mu->tendon_curve = mu->active_curve = mu->passive_curve = mu->fv_curve = -1;
  mu->excitation = -1;
  mu->output = 1;
  for (int c = 0; c < NCURVE; c++) mp->curve_fid[c] = -1;
  mp->exc_fid = -1;
}

static int *curve_slot(dyn_msl_muscle *mu, int c) {
  switch (c) {
    case C_TENDON:
      return &mu->tendon_curve;
    case C_ACTIVE:
      return &mu->active_curve;
    case C_PASSIVE:
      return &mu->passive_curve;
    default:
      return &mu->fv_curve;
  }
}

static dyn_status read_param(reader *r, const char *kw, double *v, double lo, double hi,
                             int lo_open, const char *range_text, const char *muscle) {
  dyn_status rc = dyn_lex_read_double(&r->lx, kw, v, r->err);
  if (rc != DYN_OK) return rc;
  if (*v < lo || (lo_open && *v == lo) || *v > hi) {
    return dyn_lex_error(&r->lx, r->err, DYN_ERR_VALUE,
                         "muscle %s: %s %.10g is out of range (expected %s)", muscle, kw, *v,
                         range_text);
  }
  return DYN_OK;
}

static dyn_status set_dynamic(reader *r, dyn_msl_muscle *mu, const char *name, double v) {
  int k = find_dynamic(r->m, name);
  if (k < 0) return DYN_OK;
  if (!mu->dyn_params) {
    mu->dyn_params = malloc((size_t)(r->m->ndynamic ? r->m->ndynamic : 1) * sizeof(double));
    if (!mu->dyn_params) return nomem(r);
    for (int i = 0; i < r->m->ndynamic; i++) mu->dyn_params[i] = NAN;
  }
  mu->dyn_params[k] = v;
  return DYN_OK;
}

/* `wrapobject <name> [hybrid|midpoint|axial] [range p1 p2]` (docs/formats.md#wrap-objects);
 * the range is checked against the points at the end of the muscle (finish_muscle) */
static dyn_status read_wrapobject(reader *r, dyn_msl_muscle *mu) {
  const char *t;
  char qb[80];
  const int line = dyn_lex_line(&r->lx);
  dyn_status rc = dyn_lex_read_name(&r->lx, "a wrap object name", "wrapobject", &t, r->err);
  if (rc != DYN_OK) return rc;
  const int n = mu->nwrap;
  char **w = realloc(mu->wrap_objects, (size_t)(n + 1) * sizeof(char *));
  if (w) mu->wrap_objects = w;
  int *wm = realloc(mu->wrap_method, (size_t)(n + 1) * sizeof(int));
  if (wm) mu->wrap_method = wm;
  int *wr = realloc(mu->wrap_range, (size_t)(n + 1) * 2 * sizeof(int));
  if (wr) mu->wrap_range = wr;
  int *wl = realloc(mu->wrap_line, (size_t)(n + 1) * sizeof(int));
  if (wl) mu->wrap_line = wl;
  if (!w || !wm || !wr || !wl) return nomem(r);
  w[n] = dyn_strdup(t);
  if (!w[n]) return nomem(r);
  wm[n] = DYN_WRAP_DEFAULT;
  wr[2 * n] = wr[2 * n + 1] = 0;
  wl[n] = line;
  mu->nwrap++;
  while (rc == DYN_OK && dyn_lex_more_on_line(&r->lx)) {
    t = dyn_lex_next(&r->lx);
    if (!strcmp(t, "hybrid")) {
      wm[n] = DYN_WRAP_HYBRID;
    } else if (!strcmp(t, "midpoint")) {
      wm[n] = DYN_WRAP_MIDPOINT;
    } else if (!strcmp(t, "axial")) {
      wm[n] = DYN_WRAP_AXIAL;
    } else if (!strcmp(t, "range")) {
      rc = dyn_lex_read_int(&r->lx, "range", &wr[2 * n], r->err);
      if (rc == DYN_OK) rc = dyn_lex_read_int(&r->lx, "range", &wr[2 * n + 1], r->err);
    } else {
      rc = dyn_lex_error(&r->lx, r->err, DYN_ERR_VALUE,
                         "expected hybrid, midpoint, axial or 'range p1 p2' after 'wrapobject "
                         "%s', found %s", w[n], quote(t, qb, sizeof qb));
    }
  }
  return rc;
}

static dyn_status read_muscle(reader *r) {
  dyn_msl_file *m = r->m;
  int line = dyn_lex_line(&r->lx);
  const char *t;
  dyn_status rc = dyn_lex_read_name(&r->lx, "a muscle name", "beginmuscle", &t, r->err);
  if (rc != DYN_OK) return rc;
  dyn_msl_muscle *mu;
  mpend *mp;
  if (!strcmp(t, "defaultmuscle")) {
    if (m->default_muscle) {
      return dyn_lex_error(&r->lx, r->err, DYN_ERR_DUPLICATE,
                           "defaultmuscle defined twice (first at line %d)",
                           m->default_muscle->line);
    }
    m->default_muscle = malloc(sizeof *m->default_muscle);
    if (!m->default_muscle) return nomem(r);
    mu = m->default_muscle;
    mp = &r->dp;
  } else {
    int dup = dyn_msl_find_muscle(m, t);
    if (dup >= 0) {
      return dyn_lex_error(&r->lx, r->err, DYN_ERR_DUPLICATE,
                           "muscle '%.60s' defined twice (first at line %d)", t,
                           m->muscles[dup].line);
    }
    if (dyn_grow((void **)&m->muscles, &r->capmus, m->nmuscle + 1, sizeof(dyn_msl_muscle)) ||
        dyn_grow((void **)&r->mp, &r->capmp, m->nmuscle + 1, sizeof(mpend))) {
      return nomem(r);
    }
    mu = &m->muscles[m->nmuscle];
    mp = &r->mp[m->nmuscle];
    m->nmuscle++;
  }
  muscle_init(mu, mp);
  mu->line = mp->line = line;
  mu->name = dyn_strdup(t);
  if (!mu->name) return nomem(r);
  char qb[72];
  for (;;) {
    t = dyn_lex_next(&r->lx);
    if (!t) {
      return dyn_error_set(r->err, DYN_ERR_PARSE, dyn_lex_file(&r->lx), line,
                           "expected 'endmuscle' to close muscle %s, found end of file", mu->name);
    }
    if (!strcmp(t, "endmuscle")) return DYN_OK;
    if (!strcmp(t, "beginmuscle") || !strcmp(t, "begindynamicparameters")) {
      return dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                           "expected 'endmuscle' to close muscle %s (line %d), found '%s'",
                           mu->name, line, t);
    }
    char kw[64];
    snprintf(kw, sizeof kw, "%s", t);
    int c = -1;
    for (int i = 0; i < NCURVE; i++) {
      if (!strcmp(kw, curve_block[i]) || !strcmp(kw, curve_ref[i])) c = i;
    }
    if (!strcmp(kw, "beginpoints")) {
      rc = read_points(r, mu, mp);
    } else if (!strcmp(kw, "max_force")) {
      rc = read_param(r, kw, &mu->max_force_N, 0, INFINITY, 1, "> 0 N", mu->name);
    } else if (!strcmp(kw, "optimal_fiber_length")) {
      rc = read_param(r, kw, &mu->opt_fiber_length_m, 0, INFINITY, 1, "> 0 m", mu->name);
    } else if (!strcmp(kw, "tendon_slack_length")) {
      rc = read_param(r, kw, &mu->tendon_slack_length_m, 0, INFINITY, 1, "> 0 m", mu->name);
    } else if (!strcmp(kw, "pennation_angle")) {
      rc = read_param(r, kw, &mu->pennation_rad, 0, 89.999999, 0, "0 <= degrees < 90", mu->name);
    } else if (!strcmp(kw, "max_contraction_velocity")) {
      rc = read_param(r, kw, &mu->max_contraction_velocity, 0, INFINITY, 1, "> 0", mu->name);
    } else if (!strcmp(kw, "timescale") || !strcmp(kw, "activation1") ||
               !strcmp(kw, "activation2") || !strcmp(kw, "damping")) {
      double *dst = kw[0] == 't' ? &mu->timescale_s
                    : kw[0] == 'd' ? &mu->damping
                    : kw[10] == '1' ? &mu->activation1 : &mu->activation2;
      /* what the model-4 law needs (dyn_muscle_params_check), at the line: activation1 >= 0,
         timescale, activation2 and damping > 0 */
      int open_lo = kw[0] != 'a' || kw[10] == '2';
      rc = read_param(r, kw, dst, 0, INFINITY, open_lo,
                      kw[0] == 't' ? "> 0 s" : open_lo ? "> 0" : ">= 0", mu->name);
      if (rc == DYN_OK) rc = set_dynamic(r, mu, kw, *dst);
    } else if (!strcmp(kw, "muscle_model")) {
      mp->model_line = dyn_lex_line(&r->lx);
      rc = dyn_lex_read_int(&r->lx, kw, &mu->model, r->err);
      if (rc == DYN_OK && (mu->model < 1 || mu->model > 10)) {
        rc = dyn_lex_error(&r->lx, r->err, DYN_ERR_VALUE,
                           "muscle %s: expected a muscle model 1 to 10, found %d", mu->name,
                           mu->model);
      }
      mp->has_model = 1;
      mp->model_line = dyn_lex_line(&r->lx);
    } else if (!strcmp(kw, "excitation_format")) {
      t = dyn_lex_next(&r->lx);
      mp->has_format = 1;
      mp->format_line = dyn_lex_line(&r->lx);
      if (t && !strcmp(t, "step_function")) {
        mu->excitation_format = DYN_EXC_STEP;
      } else if (t && (!strcmp(t, "spline_fit") || !strcmp(t, "natural_cubic") ||
                       !strcmp(t, "natural_cubic_spline"))) {
        mu->excitation_format = DYN_EXC_SPLINE;
      } else if (t && (!strcmp(t, "linear_function") || !strcmp(t, "linear"))) {
        mu->excitation_format = DYN_EXC_LINEAR;
      } else if (t && (!strcmp(t, "gcv_spline") || !strcmp(t, "gcv"))) {
        mu->excitation_format = DYN_EXC_GCV;
      } else {
        rc = dyn_lex_error(&r->lx, r->err, t ? DYN_ERR_VALUE : DYN_ERR_PARSE,
                           "expected step_function, spline_fit, natural_cubic, linear_function or "
                           "gcv_spline after 'excitation_format', found %s",
                           quote(t, qb, sizeof qb));
      }
    } else if (!strcmp(kw, "beginexcitation")) {
      int bl = dyn_lex_line(&r->lx);
      const char *abscissa = "time";
      char ab[128];
      if (!dyn_lex_at_pair(&r->lx)) {
        t = dyn_lex_next(&r->lx);
        if (!t) {
          rc = dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                             "expected an abscissa (time or a gencoord) after 'beginexcitation', "
                             "found end of file");
          break;
        }
        snprintf(ab, sizeof ab, "%s", t);
        abscissa = ab;
      }
      if (mu->excitation >= 0 || mp->exc_fid >= 0) {
        rc = dyn_error_set(r->err, DYN_ERR_DUPLICATE, dyn_lex_file(&r->lx), bl,
                           "muscle %s: a second excitation", mu->name);
        break;
      }
      dyn_function f;
      memset(&f, 0, sizeof f);
      f.id = -1;
      f.kind = DYN_FUNC_LINEAR; /* provisional; set from excitation_format after reading */
      char what[160];
      snprintf(what, sizeof what, "excitation of muscle %s", mu->name);
      rc = dyn_lex_read_function_body(&r->lx, "endexcitation", what, bl, &f, r->err);
      if (rc == DYN_OK) {
        int idx = add_function(r, &f);
        if (idx < 0) {
          dyn_function_free(&f);
          rc = nomem(r);
        } else {
          mu->excitation = idx;
          mp->exc_block = 1;
          free(mu->excitation_abscissa);
          mu->excitation_abscissa = dyn_strdup(abscissa);
          if (!mu->excitation_abscissa) rc = nomem(r);
        }
      }
    } else if (!strcmp(kw, "excitation")) {
      if (mu->excitation >= 0 || mp->exc_fid >= 0) {
        rc = dyn_lex_error(&r->lx, r->err, DYN_ERR_DUPLICATE, "muscle %s: a second excitation",
                           mu->name);
        break;
      }
      mp->exc_line = dyn_lex_line(&r->lx);
      free(mu->excitation_abscissa);
      mu->excitation_abscissa = NULL;
      rc = dyn_lex_read_funcref(&r->lx, NULL, "excitation", &mp->exc_fid,
                                &mu->excitation_abscissa, r->err);
    } else if (c >= 0 && starts_with(kw, "begin")) {
      int bl = dyn_lex_line(&r->lx);
      dyn_function f;
      memset(&f, 0, sizeof f);
      f.id = -1;
      f.kind = DYN_FUNC_NATURAL_CUBIC;
      char what[160];
      snprintf(what, sizeof what, "%s of muscle %s", curve_what[c], mu->name);
      rc = dyn_lex_read_function_body(&r->lx, curve_end[c], what, bl, &f, r->err);
      if (rc == DYN_OK) {
        int idx = add_function(r, &f);
        if (idx < 0) {
          dyn_function_free(&f);
          rc = nomem(r);
        } else {
          *curve_slot(mu, c) = idx;
          mp->curve_fid[c] = -1;
        }
      }
    } else if (c >= 0) {
      t = dyn_lex_next(&r->lx);
      int id;
      if (!t || !dyn_parse_function_name(t, &id)) {
        rc = dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                           "expected a function name f<N> after '%s', found %s", kw,
                           quote(t, qb, sizeof qb));
      } else {
        mp->curve_fid[c] = id;
        mp->curve_line[c] = dyn_lex_line(&r->lx);
        *curve_slot(mu, c) = -1;
      }
    } else if (!strcmp(kw, "wrapobject")) {
      rc = read_wrapobject(r, mu);
    } else if (!strcmp(kw, "activation")) {
      rc = dyn_lex_read_double(&r->lx, kw, &mu->activation, r->err);
      if (rc == DYN_OK) rc = set_dynamic(r, mu, kw, mu->activation);
    } else if (!strcmp(kw, "output")) {
      rc = dyn_lex_read_bool(&r->lx, kw, &mu->output, r->err);
      mp->has_output = 1;
    } else if (find_dynamic(m, kw) >= 0) {
      double v;
      rc = dyn_lex_read_double(&r->lx, kw, &v, r->err);
      /* per-muscle Thelen 2003 constants (docs/muscle-laws.md): what the law needs
         (dyn_muscle_params_check), at the line: each > 0 and finite, Flen > 1 */
      static const char *const thelen_keys[] = {
          "activation_time_constant", "deactivation_time_constant", "FmaxTendonStrain",
          "FmaxMuscleStrain", "KshapeActive", "KshapePassive", "Af", "minimum_activation",
          "fv_linear_extrap_threshold", "Flen"};
      for (size_t i = 0; rc == DYN_OK && i < sizeof thelen_keys / sizeof thelen_keys[0]; i++) {
        if (strcmp(kw, thelen_keys[i])) continue;
        const int flen = !strcmp(kw, "Flen");
        if (!isfinite(v) || v <= (flen ? 1.0 : 0.0)) {
          rc = dyn_lex_error(&r->lx, r->err, DYN_ERR_VALUE,
                             "muscle %s: expected %s %s (Thelen 2003), found %.10g", mu->name,
                             kw, flen ? "> 1" : "> 0", v);
        }
      }
      if (rc == DYN_OK) rc = set_dynamic(r, mu, kw, v);
    } else if (starts_with(kw, "begin")) {
      rc = skip_block(r, kw);
    } else if (!strcmp(kw, "min_thickness") || !strcmp(kw, "max_thickness") ||
               !strcmp(kw, "min_material") || !strcmp(kw, "max_material") ||
               !strcmp(kw, "visible") || !strcmp(kw, "material")) {
      dyn_lex_skip_line(&r->lx);
    } else {
      m->warnings[DYN_WARN_UNKNOWN_KEYWORD]++;
      dyn_io_warn(&m->warning_list, &m->nwarning, dyn_lex_file(&r->lx), dyn_lex_line(&r->lx),
                  "muscle %s: unknown keyword '%.60s' skipped", mu->name, kw);
    }
    if (rc != DYN_OK) return rc;
  }
  return rc;
}

static dyn_status read_dynamic_params(reader *r) {
  dyn_msl_file *m = r->m;
  int line = dyn_lex_line(&r->lx);
  for (;;) {
    const char *t = dyn_lex_next(&r->lx);
    if (!t) {
      return dyn_error_set(r->err, DYN_ERR_PARSE, dyn_lex_file(&r->lx), line,
                           "expected 'enddynamicparameters', found end of file");
    }
    if (!strcmp(t, "enddynamicparameters")) return DYN_OK;
    if (find_dynamic(m, t) >= 0) continue;
    if (m->nmuscle > 0 || m->default_muscle) {
      /* existing dyn_params arrays would be too short: the block must precede the muscles */
      return dyn_lex_error(&r->lx, r->err, DYN_ERR_PARSE,
                           "begindynamicparameters must come before the first beginmuscle");
    }
    if (dyn_grow((void **)&m->dynamic_params, &r->capdyn, m->ndynamic + 1, sizeof(char *))) {
      return nomem(r);
    }
    m->dynamic_params[m->ndynamic] = dyn_strdup(t);
    if (!m->dynamic_params[m->ndynamic]) return nomem(r);
    m->ndynamic++;
  }
}

/* ---- after reading ------------------------------------------------------------------- */
static dyn_status resolve_ref(reader *r, int fid, int line, const char *what, const char *muscle,
                              int *out) {
  *out = find_function(r->m, fid);
  if (*out < 0) {
    return dyn_error_set(r->err, DYN_ERR_UNDEFINED, r->m->path, line,
                         "muscle %s: %s uses f%d, which is not defined in this muscle file",
                         muscle, what, fid);
  }
  return DYN_OK;
}

static dyn_status resolve_refs(reader *r, dyn_msl_muscle *mu, mpend *mp) {
  dyn_status rc;
  for (int c = 0; c < NCURVE; c++) {
    if (mp->curve_fid[c] < 0) continue;
    rc = resolve_ref(r, mp->curve_fid[c], mp->curve_line[c], curve_what[c], mu->name,
                     curve_slot(mu, c));
    if (rc != DYN_OK) return rc;
  }
  if (mp->exc_fid >= 0) {
    rc = resolve_ref(r, mp->exc_fid, mp->exc_line, "excitation", mu->name, &mu->excitation);
    if (rc != DYN_OK) return rc;
  }
  for (int i = 0; i < mu->npoint; i++) {
    for (int c = 0; c < 3; c++) {
      int fid = mp->pt_fid ? mp->pt_fid[3 * i + c] : -1;
      if (fid < 0) continue;
      rc = resolve_ref(r, fid, mp->pt_line[i], "a moving point", mu->name,
                       &mu->points[i].moving[c]);
      if (rc != DYN_OK) return rc;
    }
  }
  return DYN_OK;
}

static double pick(double own, double dflt, double builtin) {
  return !isnan(own) ? own : !isnan(dflt) ? dflt : builtin;
}

static dyn_function_kind exc_kind(dyn_excitation_format f) {
  switch (f) {
    case DYN_EXC_SPLINE:
      return DYN_FUNC_NATURAL_CUBIC;
    case DYN_EXC_LINEAR:
      return DYN_FUNC_LINEAR;
    case DYN_EXC_GCV:
      return DYN_FUNC_GCV;
    default:
      return DYN_FUNC_STEP;
  }
}

static dyn_excitation_format kind_format(dyn_function_kind k) {
  switch (k) {
    case DYN_FUNC_NATURAL_CUBIC:
      return DYN_EXC_SPLINE;
    case DYN_FUNC_LINEAR:
      return DYN_EXC_LINEAR;
    case DYN_FUNC_GCV:
      return DYN_EXC_GCV;
    default:
      return DYN_EXC_STEP;
  }
}

/* value of the first declared name of `names` that the muscle sets, or NAN */
static double first_param(const dyn_msl_file *m, const dyn_msl_muscle *mu,
                          const char *const *names, const char **which) {
  for (int i = 0; names[i]; i++) {
    int k = find_dynamic(m, names[i]);
    if (k >= 0 && mu->dyn_params && !isnan(mu->dyn_params[k])) {
      *which = names[i];
      return mu->dyn_params[k];
    }
  }
  return NAN;
}

static dyn_status finish_muscle(reader *r, dyn_msl_muscle *mu, mpend *mp) {
  dyn_msl_file *m = r->m;
  const dyn_msl_muscle *d = m->default_muscle;
  const mpend *dp = d ? &r->dp : NULL;
  const char *file = m->path;
  /* parameters: muscle, then defaultmuscle, then built-in (docs/formats.md#msl-muscle-keywords) */
  mu->max_force_N = pick(mu->max_force_N, d ? d->max_force_N : NAN, NAN);
  mu->opt_fiber_length_m = pick(mu->opt_fiber_length_m, d ? d->opt_fiber_length_m : NAN, NAN);
  mu->tendon_slack_length_m =
      pick(mu->tendon_slack_length_m, d ? d->tendon_slack_length_m : NAN, NAN);
  static const char *const req[3] = {"max_force", "optimal_fiber_length", "tendon_slack_length"};
  double v3[3] = {mu->max_force_N, mu->opt_fiber_length_m, mu->tendon_slack_length_m};
  for (int i = 0; i < 3; i++) {
    if (isnan(v3[i])) {
      return dyn_error_set(r->err, DYN_ERR_MISSING, file, mu->line,
                           "muscle %s: missing '%s' (not given by the muscle nor by "
                           "defaultmuscle)", mu->name, req[i]);
    }
  }
  for (int k = 0; k < mu->nwrap; k++) {
    const int p1 = mu->wrap_range[2 * k], p2 = mu->wrap_range[2 * k + 1];
    if ((p1 || p2) && (p1 < 1 || p2 < 1 || p1 > mu->npoint || p2 > mu->npoint || p1 >= p2)) {
      return dyn_error_set(r->err, DYN_ERR_VALUE, file, mu->wrap_line[k],
                           "muscle %s, wrapobject %s: expected 'range p1 p2' with 1 <= p1 < p2 "
                           "<= %d (the muscle's points), found %d %d", mu->name,
                           mu->wrap_objects[k], mu->npoint, p1, p2);
    }
  }
  mu->pennation_rad = pick(mu->pennation_rad, d ? d->pennation_rad : NAN, 0.0);
  mu->max_contraction_velocity =
      pick(mu->max_contraction_velocity, d ? d->max_contraction_velocity : NAN, 10.0);
  mu->timescale_s = pick(mu->timescale_s, d ? d->timescale_s : NAN, 0.1);
  mu->activation1 = pick(mu->activation1, d ? d->activation1 : NAN, 7.667);
  mu->activation2 = pick(mu->activation2, d ? d->activation2 : NAN, 1.459854);
  mu->damping = pick(mu->damping, d ? d->damping : NAN, 0.1);
  mu->activation = pick(mu->activation, d ? d->activation : NAN, NAN);
  if (!mp->has_model) {
    mu->model = (dp && dp->has_model) ? d->model : 4;
    mp->model_line = (dp && dp->has_model) ? dp->model_line : mu->line;
  }
  if (!mp->has_output && dp && dp->has_output) mu->output = d->output;
  /* dynamic parameters */
  if (m->ndynamic > 0) {
    if (!mu->dyn_params) {
      mu->dyn_params = malloc((size_t)m->ndynamic * sizeof(double));
      if (!mu->dyn_params) return nomem(r);
      for (int i = 0; i < m->ndynamic; i++) mu->dyn_params[i] = NAN;
    }
    for (int i = 0; i < m->ndynamic; i++) {
      if (isnan(mu->dyn_params[i]) && d && d->dyn_params) mu->dyn_params[i] = d->dyn_params[i];
    }
  }
  /* curves: muscle, defaultmuscle, SIMM defaults */
  for (int c = 0; c < NCURVE; c++) {
    int *slot = curve_slot(mu, c);
    if (*slot < 0 && d) *slot = *curve_slot((dyn_msl_muscle *)d, c);
    if (*slot < 0) {
      if (r->default_curve[c] < 0) {
        dyn_function f;
        dyn_status rc = dyn_msl_default_curve((dyn_msl_curve)c, &f);
        if (rc != DYN_OK) return nomem(r);
        r->default_curve[c] = add_function(r, &f);
        if (r->default_curve[c] < 0) {
          dyn_function_free(&f);
          return nomem(r);
        }
      }
      *slot = r->default_curve[c];
    }
  }
  /* excitation: format and points from the muscle or defaultmuscle */
  if (!mp->has_format) {
    mu->excitation_format = (dp && dp->has_format) ? d->excitation_format : DYN_EXC_STEP;
  }
  int own_block = mp->exc_block;
  if (mu->excitation < 0 && d && d->excitation >= 0) {
    if (r->dp.exc_block) {
      dyn_function copy;
      if (dyn_function_copy(&copy, &m->functions[d->excitation]) != DYN_OK) return nomem(r);
      int idx = add_function(r, &copy);
      if (idx < 0) {
        dyn_function_free(&copy);
        return nomem(r);
      }
      mu->excitation = idx;
      own_block = 1;
    } else {
      mu->excitation = d->excitation;
    }
    free(mu->excitation_abscissa);
    mu->excitation_abscissa = dyn_strdup(d->excitation_abscissa);
    if (d->excitation_abscissa && !mu->excitation_abscissa) return nomem(r);
  }
  if (mu->excitation >= 0) {
    dyn_function *f = &m->functions[mu->excitation];
    if (own_block) {
      f->kind = exc_kind(mu->excitation_format);
      dyn_status rc = dyn_function_prepare(f);
      if (rc != DYN_OK) {
        return dyn_error_set(r->err, rc, file, f->line,
                             "muscle %s: excitation with %d points cannot be a %s (a GCV spline "
                             "needs at least 6)", mu->name, f->n,
                             mu->excitation_format == DYN_EXC_GCV ? "gcv_spline" : "function");
      }
    } else if (!mp->has_format && !(dp && dp->has_format)) {
      mu->excitation_format = kind_format(f->kind);
    }
    if (f->kind == DYN_FUNC_STEP) f->step_zero_below = 1; /* 0 before the first point */
  }
  /* models 4 and 8 only (docs/formats.md#muscle-model-numbers) */
  if (mu->model != 4 && mu->model != 8) {
    return dyn_error_set(r->err, DYN_ERR_UNSUPPORTED, file, mp->model_line,
                         "muscle %s: muscle model %d not supported (dynsim implements 4 and 8)",
                         mu->name, mu->model);
  }
  /* model 8 pulse: onset, offset, level (docs/formats.md#onset-offset-and-level) */
  if (mu->model == 8) {
    const char *wn = NULL, *wf = NULL, *wl = NULL;
    double on = first_param(m, mu, onset_names, &wn);
    double off = first_param(m, mu, offset_names, &wf);
    double lev = first_param(m, mu, level_names, &wl);
    if (isnan(lev) && !isnan(mu->activation)) {
      lev = mu->activation;
      wl = "activation";
    }
    int nset = !isnan(on) + !isnan(off) + !isnan(lev);
    if (nset == 3) {
      mu->has_pulse = 1;
      mu->onset_s = on;
      mu->offset_s = off;
      mu->level = lev;
      if (!(lev >= 0 && lev <= 1)) {
        r->m->warnings[DYN_WARN_EXCITATION_CLAMP]++;
        dyn_io_warn(&r->m->warning_list, &r->m->nwarning, file, mu->line,
                    "muscle %s: pulse level %.10g (%s) is outside [0, 1]; the excitation is "
                    "clamped to %g", mu->name, lev, wl, lev < 0 ? 0.0 : 1.0);
      }
      if (!(off >= on)) {
        return dyn_error_set(r->err, DYN_ERR_VALUE, file, mu->line,
                             "muscle %s: offset %.10g (%s) is before onset %.10g (%s)", mu->name,
                             off, wf, on, wn);
      }
    } else if (nset > 0) {
      return dyn_error_set(r->err, DYN_ERR_MISSING, file, mu->line,
                           "muscle %s (model 8): an excitation pulse needs onset, offset and "
                           "level; missing %s", mu->name,
                           isnan(on) ? "onset" : isnan(off) ? "offset" : "level");
    }
  }
  /* declared model-4 constants hold their effective (possibly inherited or built-in) value */
  const double eff[4] = {mu->timescale_s, mu->activation1, mu->activation2, mu->damping};
  static const char *const eff_names[4] = {"timescale", "activation1", "activation2", "damping"};
  for (int i = 0; i < 4; i++) {
    int k = find_dynamic(m, eff_names[i]);
    if (k >= 0) mu->dyn_params[k] = eff[i];
  }
  mu->pennation_rad /= DEG_PER_RAD;
  return DYN_OK;
}

static dyn_status read_top(reader *r) {
  const char *t;
  dyn_status rc = DYN_OK;
  dyn_function_kind kind;
  const char *end_kw;
  while (rc == DYN_OK && (t = dyn_lex_next(&r->lx)) != NULL) {
    if (!strcmp(t, "beginmuscle")) {
      rc = read_muscle(r);
    } else if (!strcmp(t, "begindynamicparameters")) {
      rc = read_dynamic_params(r);
    } else if (dyn_function_begin_kind(t, &kind, &end_kw)) {
      char tb[64];
      snprintf(tb, sizeof tb, "%s", t);
      rc = read_function(r, tb);
    } else if (starts_with(t, "begin")) {
      char tb[128];
      snprintf(tb, sizeof tb, "%s", t);
      rc = skip_block(r, tb);
    } else {
      r->m->warnings[DYN_WARN_UNKNOWN_KEYWORD]++;
      dyn_io_warn(&r->m->warning_list, &r->m->nwarning, dyn_lex_file(&r->lx),
                  dyn_lex_line(&r->lx), "unknown keyword '%.60s' skipped", t);
    }
  }
  return rc;
}

static void free_muscle(dyn_msl_muscle *mu) {
  free(mu->name);
  for (int i = 0; i < mu->npoint; i++) {
    dyn_msl_point *p = &mu->points[i];
    for (int c = 0; c < 3; c++) free(p->moving_gc[c]);
    free(p->segment);
    for (int k = 0; k < p->nrange; k++) free(p->ranges[k].gencoord);
    free(p->ranges);
  }
  free(mu->points);
  free(mu->excitation_abscissa);
  free(mu->dyn_params);
  for (int i = 0; i < mu->nwrap; i++) free(mu->wrap_objects[i]);
  free(mu->wrap_objects);
  free(mu->wrap_method);
  free(mu->wrap_range);
  free(mu->wrap_line);
}

dyn_status dyn_msl_read(const char *path, dyn_msl_file *out, dyn_error *err) {
  if (!out) return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "out is NULL");
  memset(out, 0, sizeof *out);
  if (!path) return dyn_error_set(err, DYN_ERR_BAD_ARG, "", 0, "path is NULL");
  reader r;
  memset(&r, 0, sizeof r);
  r.m = out;
  r.err = err;
  for (int c = 0; c < NCURVE; c++) r.default_curve[c] = -1;
  dyn_status rc = dyn_lex_open(&r.lx, path, DYN_LEX_PREPROCESS, err);
  if (rc == DYN_OK) {
    out->path = dyn_strdup(path);
    rc = out->path ? read_top(&r) : nomem(&r);
  }
  if (rc == DYN_OK && out->default_muscle) rc = resolve_refs(&r, out->default_muscle, &r.dp);
  for (int i = 0; i < out->nmuscle && rc == DYN_OK; i++) rc = resolve_refs(&r, &out->muscles[i], &r.mp[i]);
  for (int i = 0; i < out->nmuscle && rc == DYN_OK; i++) rc = finish_muscle(&r, &out->muscles[i], &r.mp[i]);
  if (rc == DYN_OK && out->default_muscle && !isnan(out->default_muscle->pennation_rad)) {
    out->default_muscle->pennation_rad /= DEG_PER_RAD;
  }
  if (rc == DYN_OK) dyn_pp_take_warnings(&r.lx.pp, out->warnings, &out->warning_list, &out->nwarning);
  if (rc == DYN_OK && out->nmuscle == 0) { /* any text file parses as a muscle file of nothing */
    out->warnings[DYN_WARN_UNKNOWN_KEYWORD]++;
    dyn_io_warn(&out->warning_list, &out->nwarning, path, 0,
                "no muscle defined (expected at least one 'beginmuscle')");
  }
  for (int i = 0; i < out->nmuscle; i++) {
    free(r.mp[i].pt_fid);
    free(r.mp[i].pt_line);
  }
  free(r.dp.pt_fid);
  free(r.dp.pt_line);
  free(r.mp);
  dyn_lex_close(&r.lx);
  if (rc != DYN_OK) dyn_msl_free(out);
  return rc;
}

void dyn_msl_free(dyn_msl_file *m) {
  if (!m) return;
  free(m->path);
  for (int i = 0; i < m->ndynamic; i++) free(m->dynamic_params[i]);
  free(m->dynamic_params);
  for (int i = 0; i < m->nfunction; i++) dyn_function_free(&m->functions[i]);
  free(m->functions);
  if (m->default_muscle) {
    free_muscle(m->default_muscle);
    free(m->default_muscle);
  }
  for (int i = 0; i < m->nmuscle; i++) free_muscle(&m->muscles[i]);
  free(m->muscles);
  free(m->warning_list);
  memset(m, 0, sizeof *m);
}

int dyn_msl_find_muscle(const dyn_msl_file *m, const char *name) {
  if (!m || !name) return -1;
  for (int i = 0; i < m->nmuscle; i++) {
    if (m->muscles[i].name && !strcmp(m->muscles[i].name, name)) return i;
  }
  return -1;
}
