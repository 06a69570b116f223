/* run.c -- dyn_run_params: the Dynamics Pipeline's simulation.exe over the public API.
 *
 * Flow (docs/formats.md#ktx-prescribed, docs/formats.md#params-file): read params -> load the model
 * (joint_file, docs/formats.md#params-joint-file) -> read the kinetics file -> if every coordinate
 * has position data the run is inverse dynamics (torques that reproduce the smoothed motion), else
 * a forward simulation from the gencoord initialisation lines, driven by the muscle excitations and
 * any `<q>_torque` kinetics columns -> write the output motion (docs/formats.md#output-motion) and
 * output kinetics file (docs/formats.md#output-kinetics). Units: files in degrees (rotational
 * gencoords), API in radians; conversion with the model's user_per_si factor, here and nowhere else
 * in the run.
 */
#define _DEFAULT_SOURCE
#define _POSIX_C_SOURCE 200809L
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common/dyn_internal.h"
#include "dynsim_tools.h"
#include "tools/tools_internal.h"

#define RUN_MAGIC 0x7a11

dyn_run_def dyn_run_def_default(void) {
  dyn_run_def d;
  memset(&d, 0, sizeof d);
  d.integrator = -1;
  d.tolerance = 0;
  d.muscle_law = -1;
  d.equilibrium = -1;
  d.internal_magic = RUN_MAGIC;
  return d;
}

void dyn_run_result_free(dyn_run_result *r) {
  if (!r) return;
  dyn_motion_free(&r->motion);
  free(r->warning_list);
  memset(r, 0, sizeof *r);
}

/* ------------------------------------------------------------------------------------------ */
/* output table                                                                                */

dyn_status dyn_table_add_column(dyn_table *t, const char *fmt, ...) {
  if (t->status) return t->status;
  if (t->ncol == t->capcol) {
    int cap = t->capcol ? 2 * t->capcol : 16;
    char **n = realloc(t->names, sizeof(char *) * (size_t)cap);
    if (!n) return t->status = DYN_ERR_NOMEM;
    t->names = n;
    t->capcol = cap;
  }
  char buf[256];
  va_list ap;
  va_start(ap, fmt);
  int len = vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (len < 0 || (size_t)len >= sizeof buf) return t->status = DYN_ERR_LIMIT;
  t->names[t->ncol] = dyn_strdup(buf);
  if (!t->names[t->ncol]) return t->status = DYN_ERR_NOMEM;
  t->ncol++;
  return DYN_OK;
}

dyn_status dyn_table_check(const dyn_table *t, dyn_error *err) {
  if (t->status == DYN_OK) return DYN_OK;
  return dyn_error_set(err, t->status, NULL, 0, "output columns: %s",
                       t->status == DYN_ERR_LIMIT ? "a column name is longer than 255 characters"
                                                  : "out of memory");
}

double *dyn_table_new_row(dyn_table *t) {
  if (t->nrow == t->caprow) {
    int cap = t->caprow ? 2 * t->caprow : 128;
    double *d = realloc(t->data, sizeof(double) * (size_t)cap * (size_t)t->ncol);
    if (!d) return NULL;
    t->data = d;
    t->caprow = cap;
  }
  double *row = t->data + (size_t)t->nrow * (size_t)t->ncol;
  for (int i = 0; i < t->ncol; i++) row[i] = 0;
  t->nrow++;
  return row;
}

void dyn_table_to_motion(dyn_table *t, dyn_motion *mot) {
  memset(mot, 0, sizeof *mot);
  mot->name = dyn_strdup("sd_motion");
  mot->ncol = t->ncol;
  mot->nrow = t->nrow;
  mot->colnames = t->names;
  mot->data = t->data;
  mot->in_degrees = 1;
  mot->otherdata = -1;
  if (t->nrow > 0) {
    mot->has_range = 1;
    mot->range[0] = t->data[0];
    mot->range[1] = t->data[(size_t)(t->nrow - 1) * (size_t)t->ncol];
  }
  memset(t, 0, sizeof *t);
}

void dyn_table_free(dyn_table *t) {
  for (int i = 0; i < t->ncol; i++) free(t->names[i]);
  free(t->names);
  free(t->data);
  memset(t, 0, sizeof *t);
}

/* ------------------------------------------------------------------------------------------ */
/* kinetics input -> per-coordinate functions                                                  */

void dyn_kin_free(dyn_kin *k) {
  free(k->warning_list);
  k->warning_list = NULL;
  k->nwarning = 0;
  for (int l = 0; l < k->nload; l++) {
    for (int c = 0; c < 6; c++) dyn_function_free(&k->ext[l].comp[c]);
  }
  free(k->ext);
  k->ext = NULL;
  k->nload = 0;
  for (int i = 0; k->exc && i < k->nmuscle; i++) dyn_function_free(&k->exc[i]);
  free(k->exc);
  k->exc = NULL;
  if (!k->pos) return;
  for (int i = 0; i < k->nq; i++) {
    dyn_function_free(&k->pos[i]);
    dyn_function_free(&k->vel[i]);
    dyn_function_free(&k->acc[i]);
    dyn_function_free(&k->torque[i]);
  }
  free(k->pos);
  free(k->vel);
  free(k->acc);
  free(k->torque);
  memset(k, 0, sizeof *k);
}

static const char *suffix(const char *path) {
  const char *dot = strrchr(path, '.');
  return dot ? dot : "";
}

static dyn_function_kind tag_kind(dyn_ktx_tag tag) {
  switch (tag) {
    case DYN_TAG_LIN: return DYN_FUNC_LINEAR;
    case DYN_TAG_SPL: return DYN_FUNC_NATURAL_CUBIC;
    case DYN_TAG_GCV: return DYN_FUNC_GCV;
    default: return DYN_FUNC_STEP;
  }
}

/* make f from (x, y) samples per the column's tag (docs/formats.md#ktx-element-names); an error
 * names file:line, line being the one that names the columns */
static dyn_status make_function(dyn_function *f, const double *x, const double *y, int n,
                                dyn_ktx_element el, int lowpass, const char *file, int line,
                                const char *col, dyn_error *err) {
  memset(f, 0, sizeof *f);
  f->id = -1;
  f->n = n;
  f->x = malloc(sizeof(double) * (size_t)n);
  f->y = malloc(sizeof(double) * (size_t)n);
  if (!f->x || !f->y) {
    dyn_function_free(f);
    return dyn_error_set(err, DYN_ERR_NOMEM, file, 0, "out of memory");
  }
  memcpy(f->x, x, sizeof(double) * (size_t)n);
  memcpy(f->y, y, sizeof(double) * (size_t)n);
  dyn_status st;
  if (el.tag == DYN_TAG_GCV && lowpass) {
    /* OpenSim's route: zero-lag Butterworth at the cut-off, then an interpolating spline */
    if (el.cutoff_hz > 0) {
      st = dyn_lowpass_butter3(f->y, n, x[1] - x[0], el.cutoff_hz, err);
      if (st) {
        dyn_function_free(f);
        return st;
      }
    }
    f->kind = DYN_FUNC_NATURAL_CUBIC;
    st = dyn_function_prepare(f);
  } else if (el.tag == DYN_TAG_GCV) {
    st = dyn_function_fit_gcv(f, el.cutoff_hz, err);
  } else {
    f->kind = tag_kind(el.tag);
    st = dyn_function_prepare(f);
  }
  if (st != DYN_OK) {
    if (err && err->code == DYN_OK) dyn_error_set(err, st, file, line, "cannot fit column");
    char msg[sizeof err->message + 300];
    if (err) {
      snprintf(msg, sizeof msg, "column \"%s\": %s", col, err->message);
      dyn_error_set(err, st, file, line, "%s", msg);
    }
    dyn_function_free(f);
  }
  return st;
}

dyn_status dyn_kin_load(dyn_kin *k, const char *path, const dyn_model *m, double start,
                        double end, int lowpass, dyn_error *err) {
  return dyn_kin_load_ex(k, path, m, start, end, lowpass, 0, err);
}

dyn_status dyn_kin_load_ex(dyn_kin *k, const char *path, const dyn_model *m, double start,
                           double end, int lowpass, int torques_only, dyn_error *err) {
  memset(k, 0, sizeof *k);
  const int nq = dyn_model_nq(m), nseg = dyn_model_nsegment(m);
  const char **qn = calloc((size_t)nq + 1, sizeof *qn), **sn = calloc((size_t)nseg + 1, sizeof *sn);
  if (!qn || !sn) {
    free(qn);
    free(sn);
    return dyn_error_set(err, DYN_ERR_NOMEM, path, 0, "out of memory");
  }
  for (int i = 0; i < nq; i++) qn[i] = dyn_model_q_name(m, i);
  for (int i = 0; i < nseg; i++) sn[i] = dyn_model_segment_name(m, i);

  /* read either format into names + rows (docs/formats.md#ktx-layout: the suffix decides) */
  int nrow = 0, ncolumns = 0, first_line = 0, names_line = 0, in_degrees = 1;
  char **names = NULL;
  const double *data = NULL;
  int *offset = NULL, *width = NULL;
  dyn_ktx ktx;
  dyn_motion mot;
  memset(&ktx, 0, sizeof ktx);
  memset(&mot, 0, sizeof mot);
  int is_mot = !strcmp(suffix(path), ".mot") || !strcmp(suffix(path), ".sto");
  dyn_status st;
  int nel = 0, rowlen = 0;
  if (is_mot) {
    st = dyn_motion_read(path, &mot, err);
    if (st) goto fail_names;
    names = mot.colnames;
    nel = mot.ncol;
    rowlen = mot.ncol;
    nrow = mot.nrow;
    data = mot.data;
    in_degrees = mot.in_degrees;
    first_line = mot.line_of_first_row;
    names_line = mot.line_of_names;
    k->warning_list = mot.warning_list; /* rows fewer or more than datarows, a cut row */
    k->nwarning = mot.nwarning;
    mot.warning_list = NULL;
    mot.nwarning = 0;
  } else {
    st = dyn_ktx_read(path, sn, nseg, &ktx, err);
    if (st) goto fail_names;
    names = ktx.names;
    nel = ktx.nelements;
    rowlen = ktx.ncol;
    nrow = ktx.nframes;
    data = ktx.data;
    offset = ktx.offset;
    width = ktx.width;
    first_line = ktx.line_of_first_row;
    names_line = ktx.line_of_names;
    k->warning_list = ktx.warning_list; /* a short frame, fewer frames than announced */
    k->nwarning = ktx.nwarning;
    ktx.warning_list = NULL;
    ktx.nwarning = 0;
  }
  (void)ncolumns;
  k->names_line = names_line;
  k->nq = nq;
  k->pos = calloc((size_t)nq, sizeof(dyn_function));
  k->vel = calloc((size_t)nq, sizeof(dyn_function));
  k->acc = calloc((size_t)nq, sizeof(dyn_function));
  k->torque = calloc((size_t)nq, sizeof(dyn_function));
  k->nmuscle = dyn_model_nmuscle(m);
  k->exc = calloc((size_t)k->nmuscle + 1, sizeof(dyn_function));
  double *x = malloc(sizeof(double) * (size_t)(nrow > 0 ? nrow : 1));
  double *y = malloc(sizeof(double) * (size_t)(nrow > 0 ? nrow : 1));
  if (!k->pos || !k->vel || !k->acc || !k->torque || !k->exc || !x || !y) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, path, 0, "out of memory");
    goto done;
  }
  if (nrow < 2) {
    st = dyn_error_set(err, DYN_ERR_DATA, path, first_line,
                       "kinetics data need at least 2 frames, found %d", nrow);
    goto done;
  }
  /* abscissa: a time column, else frames spread over [start, end]
   * (docs/formats.md#ktx-element-names) */
  int tcol = -1;
  for (int e = 0; e < nel; e++) {
    dyn_ktx_element el = dyn_ktx_classify(names[e], qn, nq, sn, nseg);
    if (el.quantity == DYN_KTX_TIME) tcol = offset ? offset[e] : e;
  }
  /* a .mot without a time column spreads its rows over its `range` line
   * (docs/formats.md#mot-data-and-range: §5.3) */
  if (tcol < 0 && is_mot && mot.has_range && mot.range[1] > mot.range[0]) {
    start = mot.range[0];
    end = mot.range[1];
  }
  for (int r = 0; r < nrow; r++) {
    x[r] = tcol >= 0 ? data[(size_t)r * rowlen + tcol]
                     : (end > start ? start + (end - start) * r / (nrow - 1) : (double)r);
    if (r > 0 && !(x[r] > x[r - 1])) {
      st = dyn_error_set(err, DYN_ERR_DATA, path, first_line + r,
                         "time must increase: %.9g follows %.9g", x[r], x[r - 1]);
      goto done;
    }
  }
  k->t0 = x[0];
  k->t1 = x[nrow - 1];
  k->nframe = nrow;
  for (int e = 0; e < nel; e++) {
    dyn_ktx_element el = dyn_ktx_classify(names[e], qn, nq, sn, nseg);
    if (torques_only && el.quantity == DYN_KTX_Q_TORQUE && el.tag == DYN_TAG_STEP) {
      /* an inverse-dynamics output (`<q>_torque`, no tag) applied as torques: interpolate
         with the quintic spline (`_gcv` without cut-off), not as steps */
      el.tag = DYN_TAG_GCV;
      el.cutoff_hz = -1;
    }
    dyn_function *dst = NULL;
    switch (el.quantity) {
      case DYN_KTX_POS: dst = &k->pos[el.index]; break;
      case DYN_KTX_VEL: dst = &k->vel[el.index]; break;
      case DYN_KTX_ACC: dst = &k->acc[el.index]; break;
      case DYN_KTX_Q_TORQUE: dst = &k->torque[el.index]; break;
      case DYN_KTX_SEG_FORCE:
      case DYN_KTX_SEG_TORQUE: {
        /* docs/formats.md#ktx-element-names: <seg>_force = point (3) then force (3), <seg>_torque =
           torque (3), in the segment frame (point from the segment origin), SI; each number a
           function of time */
        if (torques_only) continue;
        const int w = el.quantity == DYN_KTX_SEG_FORCE ? 6 : 3;
        dyn_kin_load_t *nl = realloc(k->ext, sizeof *nl * (size_t)(k->nload + 1));
        if (!nl) {
          st = dyn_error_set(err, DYN_ERR_NOMEM, path, 0, "out of memory");
          goto done;
        }
        k->ext = nl;
        dyn_kin_load_t *L = &k->ext[k->nload++];
        memset(L, 0, sizeof *L);
        L->segment = el.index;
        L->is_torque = w == 3;
        for (int c = 0; c < w; c++) {
          for (int r = 0; r < nrow; r++) {
            y[r] = data[(size_t)r * rowlen + (offset ? offset[e] : e) + c];
            if (!isfinite(y[r])) {
              st = dyn_error_set(err, DYN_ERR_DATA, path, first_line + r,
                                 "element \"%s\": value %d is not finite", names[e], c + 1);
              goto done;
            }
          }
          st = make_function(&L->comp[c], x, y, nrow, el, lowpass, path, names_line, names[e],
                             err);
          if (st) goto done;
        }
        continue;
      }
      default: {
        /* a column named as a muscle: its excitation (forward runs) */
        const int im = torques_only ? -1 : dyn_model_find_muscle(m, names[e]);
        if (im < 0 || k->exc[im].x) {
          k->nother++;
          continue;
        }
        dst = &k->exc[im];
        break;
      }
    }
    if (dst->x) {
      st = dyn_error_set(err, DYN_ERR_DUPLICATE, path, names_line,
                         "element \"%s\" duplicates an earlier column for the same quantity",
                         names[e]);
      goto done;
    }
    int col = offset ? offset[e] : e;
    (void)width;
    dyn_q_info qi;
    memset(&qi, 0, sizeof qi);
    qi.user_per_si = 1;
    if (dst < k->exc || dst >= k->exc + k->nmuscle) dyn_model_get_q_info(m, el.index, &qi);
    /* torques are N m whatever the gencoord; angles: degrees unless the .mot says radians */
    double scale = el.quantity == DYN_KTX_Q_TORQUE ? 1.0 : (in_degrees ? 1.0 : qi.user_per_si);
    if (dst >= k->exc && dst < k->exc + k->nmuscle) scale = 1.0;  /* excitation, 0..1 */
    for (int r = 0; r < nrow; r++) {
      y[r] = data[(size_t)r * rowlen + col] * scale;
      if (!isfinite(y[r])) {
        st = dyn_error_set(err, DYN_ERR_DATA, path, first_line + r,
                           "element \"%s\": value is not finite", names[e]);
        goto done;
      }
    }
    st = make_function(dst, x, y, nrow, el, lowpass, path, names_line, names[e], err);
    if (st) goto done;
    if (dst >= k->exc && dst < k->exc + k->nmuscle) k->nexc++;
    if (el.quantity == DYN_KTX_POS) k->npos++;
    if (el.quantity == DYN_KTX_Q_TORQUE) k->ntorque++;
  }
  st = DYN_OK;
done:
  free(x);
  free(y);
  dyn_ktx_free(&ktx);
  dyn_motion_free(&mot);
  if (st) dyn_kin_free(k);
fail_names:
  free(qn);
  free(sn);
  return st;
}

/* q, u, udot (SI) of coordinate i at t from the kinetics functions (docs/formats.md#ktx-prescribed
 * priority: explicit column, else derivative of the splined lower-order column; step data give
 * 0) */
void dyn_kin_eval(const dyn_kin *k, const dyn_model *m, int i, double t, double *q, double *u,
                  double *udot) {
  dyn_q_info qi;
  dyn_model_get_q_info(m, i, &qi);
  double d1 = 0, d2 = 0;
  double v = dyn_function_eval(&k->pos[i], t, &d1, &d2);
  if (k->pos[i].kind == DYN_FUNC_STEP) d1 = d2 = 0;
  if (k->vel[i].x) {
    double a = 0;
    d1 = dyn_function_eval(&k->vel[i], t, &a, NULL);
    d2 = k->vel[i].kind == DYN_FUNC_STEP ? 0 : a;
  }
  if (k->acc[i].x) d2 = dyn_function_eval(&k->acc[i], t, NULL, NULL);
  *q = v / qi.user_per_si;
  *u = d1 / qi.user_per_si;
  *udot = d2 / qi.user_per_si;
}

void dyn_kin_eval_loads(const dyn_kin *k, double t, dyn_segment_load *out) {
  for (int l = 0; l < k->nload; l++) {
    const dyn_kin_load_t *L = &k->ext[l];
    dyn_segment_load *o = &out[l];
    memset(o, 0, sizeof *o);
    o->segment = L->segment;
    for (int c = 0; c < 3; c++) {
      if (L->is_torque) {
        o->torque_Nm[c] = dyn_function_eval(&L->comp[c], t, NULL, NULL);
      } else {
        o->point_m[c] = dyn_function_eval(&L->comp[c], t, NULL, NULL);
        o->force_N[c] = dyn_function_eval(&L->comp[3 + c], t, NULL, NULL);
      }
    }
  }
}

int dyn_kin_prescribes(const dyn_kin *k, int i) {
  if (!k->pos || !k->pos[i].x) return 0;
  int vel = k->vel[i].x || k->pos[i].kind != DYN_FUNC_STEP;
  int acc = k->acc[i].x || (k->vel[i].x && k->vel[i].kind != DYN_FUNC_STEP) ||
            k->pos[i].kind != DYN_FUNC_STEP;
  return vel && acc;
}

/* ------------------------------------------------------------------------------------------ */

int dyn_run_row_count(double start, double end, double step) {
  /* docs/formats.md#output-motion: one row at start, one per step, plus a final partial step */
  return (int)floor((end - start) / step + 1.99999);
}

double dyn_run_row_time(double start, double end, double step, int i, int n) {
  return i == n - 1 ? end : start + i * step;
}

/* an output must never replace one of the inputs */
dyn_status dyn_check_not_input(const char *out, const char *const *inputs, int n, dyn_error *err) {
  return dyn_output_check(out, inputs, n, err); /* the one guard of every output */
}

double dyn_now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

dyn_status dyn_run_report(const dyn_run_ctx *c, double fraction, const char *phase,
                          dyn_error *err) {
  if (!c->def->progress || c->def->progress(fraction, phase, c->def->progress_data) == 0) {
    return DYN_OK;
  }
  return dyn_error_set(err, DYN_ERR_CALLBACK, NULL, 0, "the progress callback stopped the run");
}

/* append n warnings to the result's list (out of memory drops them, as dyn_io_warn does) and
   hand each to the def's warning callback */
static void take_warnings(dyn_run_result *res, const dyn_run_def *d, const dyn_read_warning *w,
                          int n) {
  if (n <= 0) return;
  for (int i = 0; d->warning && i < n; i++) d->warning(&w[i], d->warning_data);
  dyn_read_warning *nl = realloc(res->warning_list, sizeof *nl * (size_t)(res->nwarning + n));
  if (!nl) return;
  memcpy(nl + res->nwarning, w, sizeof *nl * (size_t)n);
  res->warning_list = nl;
  res->nwarning += n;
}

/* the model's warnings (joint file, then muscle file) */
static void take_model_warnings(dyn_run_result *res, const dyn_run_def *d, const dyn_model *m) {
  const int n = dyn_model_warning_count(m);
  for (int i = 0; i < n; i++) {
    dyn_read_warning w;
    const char *file = "", *text = "";
    memset(&w, 0, sizeof w);
    if (dyn_model_warning(m, i, &file, &w.line, &text) != DYN_OK) continue;
    snprintf(w.file, sizeof w.file, "%s", file ? file : "");
    snprintf(w.text, sizeof w.text, "%s", text ? text : "");
    take_warnings(res, d, &w, 1);
  }
}

/* docs/formats.md#params-initial-state: a muscle's initial activation outside [0, 1] (model 4's
   activation law is written for [0, 1]) is used as given, with a warning */
static void take_activation_warnings(dyn_run_result *res, const dyn_run_def *d,
                                     const dyn_params *p, const dyn_model *m) {
  for (int k = 0; k < p->ninit; k++) {
    const dyn_params_init *in = &p->inits[k];
    if (in->nv < 1 || dyn_model_find_q(m, in->name) >= 0 || dyn_model_find_muscle(m, in->name) < 0) {
      continue;
    }
    if (in->v[0] >= 0.0 && in->v[0] <= 1.0) continue;
    dyn_read_warning w;
    memset(&w, 0, sizeof w);
    snprintf(w.file, sizeof w.file, "%s", p->path ? p->path : "");
    w.line = in->line;
    snprintf(w.text, sizeof w.text, "muscle \"%s\": initial activation %g is outside [0, 1]; "
             "used as given", in->name, in->v[0]);
    take_warnings(res, d, &w, 1);
  }
}

dyn_status dyn_run_params(const char *params_path, const dyn_run_def *def, dyn_run_result *result,
                          dyn_error *err) {
  dyn_error local_err; /* err is Nullable; inner calls' codes are read back from it */
  if (!err) err = &local_err;
  dyn_error_clear(err);
  dyn_run_def d = def ? *def : dyn_run_def_default();
  if (d.internal_magic != RUN_MAGIC) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "dyn_run_def not initialised with dyn_run_def_default()");
  }
  dyn_run_result local;
  dyn_run_result *res = result ? result : &local;
  memset(res, 0, sizeof *res);
  dyn_params p;
  dyn_status st = dyn_params_read(params_path, &p, err);
  if (st) return st;
  take_warnings(res, &d, p.warning_list, p.nwarning);
  dyn_run_ctx ctx;
  memset(&ctx, 0, sizeof ctx);
  ctx.p = &p;
  ctx.def = &d;
  ctx.params_path = params_path;
  const char *jnt = d.model_jnt ? d.model_jnt : p.joint_file;
  const char *msl = d.muscle_file ? d.muscle_file : p.muscle_file;
  if (d.no_muscles) msl = NULL;
  if (!jnt) {
    st = dyn_error_set(err, DYN_ERR_MISSING, params_path, 0,
                       "the params file names no joint_file and no model was given "
                       "(dynsim run --model FILE.jnt)");
    goto done;
  }
  ctx.m = dyn_model_load(jnt, msl, err);
  if (!ctx.m) {
    st = err ? err->code : DYN_ERR_MODEL;
    goto done;
  }
  take_model_warnings(res, &d, ctx.m);
  take_activation_warnings(res, &d, &p, ctx.m);
  /* docs/formats.md#params-keys: a non-keyword name must be a segment, gencoord or muscle, in
   * either run mode */
  for (int k = 0; k < p.ninit; k++) {
    const dyn_params_init *in = &p.inits[k];
    if (dyn_model_find_q(ctx.m, in->name) < 0 && dyn_model_find_muscle(ctx.m, in->name) < 0 &&
        dyn_model_find_segment(ctx.m, in->name) < 0) {
      st = dyn_error_set(err, DYN_ERR_UNDEFINED, params_path, in->line,
                         "Unknown string (%s) found in params file: not a keyword, segment, "
                         "gencoord or muscle of the model", in->name);
      goto done;
    }
  }
  if (d.torque_file) {
    /* the lab's check: joint torques (e.g. of an inverse run) drive a forward run from the
       file's own first state; positions in the file only give that state */
    st = dyn_kin_load_ex(&ctx.kin, d.torque_file, ctx.m, p.start_time_s, p.end_time_s, 0, 1, err);
    if (st) goto done;
    take_warnings(res, &d, ctx.kin.warning_list, ctx.kin.nwarning);
    if (ctx.kin.ntorque == 0) {
      st = dyn_error_set(err, DYN_ERR_DATA, d.torque_file, ctx.kin.names_line,
                         "no <gencoord>_torque columns to apply");
      goto done;
    }
    const int nqk = dyn_model_nq(ctx.m);
    ctx.has_state0 = calloc((size_t)nqk + 1, sizeof *ctx.has_state0);
    ctx.q0_torque = calloc((size_t)nqk + 1, sizeof *ctx.q0_torque);
    ctx.u0_torque = calloc((size_t)nqk + 1, sizeof *ctx.u0_torque);
    if (!ctx.has_state0 || !ctx.q0_torque || !ctx.u0_torque) {
      st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
      goto done;
    }
    for (int i = 0; i < nqk; i++) {
      double q, u, a;
      if (!ctx.kin.pos[i].x) continue;
      dyn_kin_eval(&ctx.kin, ctx.m, i, ctx.kin.t0, &q, &u, &a);
      ctx.q0_torque[i] = q;
      ctx.u0_torque[i] = u;
      ctx.has_state0[i] = 1;
      dyn_function_free(&ctx.kin.pos[i]);
      dyn_function_free(&ctx.kin.vel[i]);
      dyn_function_free(&ctx.kin.acc[i]);
    }
    ctx.kin.npos = 0;
    ctx.torque_span = 1;
  } else if (p.kinetics_file) {
    st = dyn_kin_load(&ctx.kin, p.kinetics_file, ctx.m, p.start_time_s, p.end_time_s, d.lowpass,
                      err);
    if (st) goto done;
    take_warnings(res, &d, ctx.kin.warning_list, ctx.kin.nwarning);
  }
  if (d.strict && res->nwarning > 0) {
    const dyn_read_warning *w = &res->warning_list[0];
    st = dyn_error_set(err, DYN_ERR_VALUE, w->file, w->line,
                       "%s (a warning, an error under strict mode%s)", w->text,
                       res->nwarning > 1 ? "; and more" : "");
    goto done;
  }
  int nq = dyn_model_nq(ctx.m), nprescribed = 0;
  for (int i = 0; i < nq; i++) nprescribed += ctx.kin.pos ? dyn_kin_prescribes(&ctx.kin, i) : 0;
  if (nprescribed > 0 && nprescribed < nq) {
    st = dyn_error_set(err, DYN_ERR_UNSUPPORTED, p.kinetics_file, ctx.kin.names_line,
                       "the kinetics file prescribes %d of the model's %d coordinates; mixed "
                       "prescribed/free runs are not supported (prescribe all for inverse "
                       "dynamics, none for a forward run)", nprescribed, nq);
    goto done;
  }
  {
    const char *inputs[] = {params_path, jnt, msl, p.kinetics_file, d.torque_file};
    const char *outs[] = {p.output_motion_file, p.output_kinetics_file};
    for (int i = 0; i < 2; i++) {
      if (outs[i] && (st = dyn_check_not_input(outs[i], inputs, 5, err)) != DYN_OK) goto done;
    }
    if ((st = dyn_output_check_distinct(outs, 2, err)) != DYN_OK) goto done;
  }
  double t0 = dyn_now_s();
  res->inverse = nprescribed == nq && nq > 0;
  st = res->inverse ? dyn_run_inverse(&ctx, res, err) : dyn_run_forward(&ctx, res, err);
  res->wall_s = dyn_now_s() - t0;
done:
  free(ctx.has_state0);
  free(ctx.q0_torque);
  free(ctx.u0_torque);
  dyn_kin_free(&ctx.kin);
  dyn_model_destroy(ctx.m);
  dyn_params_free(&p);
  /* a failed run hands back nothing to free (its motion may already have been built) */
  if (!result || st != DYN_OK) dyn_run_result_free(result ? result : &local);
  return st;
}
