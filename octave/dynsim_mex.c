/* dynsim_mex.c -- the MEX gateway of dynsim for Octave and MATLAB, over the public C API only.
 *
 * Build: Octave  mkoctfile --mex -I<c_api> -L<libdir> -ldynsim dynsim_mex.c
 *        MATLAB  mex -I<c_api> -L<libdir> -ldynsim dynsim_mex.c
 * (CMake does the Octave build into build/octave when mkoctfile is found.) One gateway serves
 * every command; the M-files next to this one (dynsim_run.m, dynsim_geometry.m,
 * dynsim_inverse.m, dynsim_simulate.m, dynsim_evaluate.m) are the documented entry points:
 *
 *   dynsim_mex('run', params, name, value, ...)         -> struct of columns, info struct
 *   dynsim_mex('geometry', jnt, msl, q)                 -> lmt (nm x 1), r (nm x nq), names
 *   dynsim_mex('inverse', jnt, msl, q, qd, qdd)         -> tau (nframe x nq)
 *   dynsim_mex('simulate', jnt, msl, q0, u0, t_end, dt, excitation) -> struct of columns
 *   dynsim_mex('evaluate_init', params, target, name, value, ...) -> x0, muscle names, span
 *   dynsim_mex('evaluate', x [, final])                 -> objective, info struct
 *   dynsim_mex('evaluate_close')
 *   dynsim_mex('read_mot', path)                        -> struct of columns (file units)
 *
 * Arrays are column-major here and row-major in the C API; frames are rows. Errors are raised
 * with identifier dynsim:<DYN_STATUS_NAME> and message "file:line: message" (as the CLI
 * prints them), after every C handle of the call is freed.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mex.h"

#include "dynsim.h"
#include "dynsim_io.h"
#include "dynsim_optimize.h"
#include "dynsim_tools.h"

/* ---- errors --------------------------------------------------------------------------------- */
/* raise error(struct('message', msg, 'identifier', id)): unlike mexErrMsgIdAndTxt, Octave then
 * adds no "dynsim_mex: " before the message, so it starts with file:line as in MATLAB */
static void raise(const char *id, const char *msg) {
  const char *keys[2] = {"message", "identifier"};
  mxArray *s = mxCreateStructMatrix(1, 1, 2, keys);
  mxSetField(s, 0, "message", mxCreateString(msg));
  mxSetField(s, 0, "identifier", mxCreateString(id));
  mexCallMATLAB(0, NULL, 1, &s, "error");
  mexErrMsgIdAndTxt(id, "%s", msg); /* not reached */
}

static void throw_error(const dyn_error *e) {
  char id[96], msg[2048];
  snprintf(id, sizeof id, "dynsim:%s", dyn_status_name(e->code));
  if (e->file[0] && e->line > 0) {
    snprintf(msg, sizeof msg, "%s:%d: %s", e->file, e->line, e->message);
  } else if (e->file[0]) {
    snprintf(msg, sizeof msg, "%s: %s", e->file, e->message);
  } else {
    snprintf(msg, sizeof msg, "%s", e->message);
  }
  raise(id, msg);
}

static void throw_arg(const char *fmt, const char *what) {
  char msg[512];
  snprintf(msg, sizeof msg, fmt, what);
  raise("dynsim:DYN_ERR_BAD_ARG", msg);
}

/* a string argument (mxFree it), or NULL for [] when nullable */
static char *str_arg(const mxArray *a, const char *what, int nullable) {
  if (nullable && mxIsEmpty(a)) return NULL;
  if (!mxIsChar(a)) throw_arg("%s: expected a string", what);
  return mxArrayToString(a);
}

static double scalar_arg(const mxArray *a, const char *what) {
  if (!mxIsDouble(a) || mxIsComplex(a) || mxGetNumberOfElements(a) != 1)
    throw_arg("%s: expected a real scalar", what);
  return mxGetScalar(a);
}

/* a real double matrix with ncol columns (ncol < 0: any) -> row-major copy (mxFree it) */
static double *rows_arg(const mxArray *a, int ncol, int *nrow, const char *what) {
  if (!mxIsDouble(a) || mxIsComplex(a)) throw_arg("%s: expected a real double matrix", what);
  mwSize m = mxGetM(a), n = mxGetN(a);
  if (ncol >= 0 && (int)n != ncol) {
    char msg[256];
    snprintf(msg, sizeof msg, "%s: expected %d columns, found %d", what, ncol, (int)n);
    raise("dynsim:DYN_ERR_BAD_ARG", msg);
  }
  const double *p = mxGetPr(a);
  double *out = mxMalloc(sizeof(double) * (m * n + 1));
  for (mwSize i = 0; i < m; i++)
    for (mwSize j = 0; j < n; j++) out[i * n + j] = p[j * m + i];
  *nrow = (int)m;
  return out;
}

/* row-major (nrow x ncol) -> new column-major matrix */
static mxArray *matrix_out(const double *v, int nrow, int ncol) {
  mxArray *a = mxCreateDoubleMatrix(nrow, ncol, mxREAL);
  double *p = mxGetPr(a);
  for (int i = 0; i < nrow; i++)
    for (int j = 0; j < ncol; j++) p[(size_t)j * nrow + i] = v[(size_t)i * ncol + j];
  return a;
}

/* a valid struct field name from a column name: letters, digits, _; starts with a letter */
static void field_name(const char *col, char *out, size_t n) {
  size_t k = 0;
  if (!((col[0] >= 'a' && col[0] <= 'z') || (col[0] >= 'A' && col[0] <= 'Z'))) out[k++] = 'x';
  for (const char *c = col; *c && k + 1 < n && k < 63; c++) {
    int ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9');
    out[k++] = ok ? *c : '_';
  }
  out[k] = 0;
}

/* struct with one column vector field per column of a row-major table */
static mxArray *columns_struct(int nrow, int ncol, char **names, const double *data) {
  mxArray *s = mxCreateStructMatrix(1, 1, 0, NULL);
  for (int c = 0; c < ncol; c++) {
    char f[64];
    field_name(names[c], f, sizeof f);
    int idx = mxGetFieldNumber(s, f);
    if (idx < 0) idx = mxAddField(s, f);
    mxArray *v = mxCreateDoubleMatrix(nrow, 1, mxREAL);
    double *p = mxGetPr(v);
    for (int r = 0; r < nrow; r++) p[r] = data[(size_t)r * ncol + c];
    mxSetFieldByNumber(s, 0, idx, v);
  }
  return s;
}

static void set_field(mxArray *s, const char *name, mxArray *v) {
  int idx = mxGetFieldNumber(s, name);
  if (idx < 0) idx = mxAddField(s, name);
  mxSetFieldByNumber(s, 0, idx, v);
}

static mxArray *cellstr(int n, const char *(*get)(const void *, int), const void *h) {
  mxArray *c = mxCreateCellMatrix(1, n);
  for (int i = 0; i < n; i++) mxSetCell(c, i, mxCreateString(get(h, i)));
  return c;
}

/* ---- run ------------------------------------------------------------------------------------ */
static void cmd_run(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  if (nrhs < 1 || nrhs % 2 == 0)
    throw_arg("%s: expected PARAMS then name/value pairs", "dynsim_run");
  char *params = str_arg(prhs[0], "params", 0);
  dyn_run_def def = dyn_run_def_default();
  for (int i = 1; i + 1 < nrhs; i += 2) {
    char *k = str_arg(prhs[i], "option name", 0);
    const mxArray *v = prhs[i + 1];
    if (!strcmp(k, "output_dir"))
      def.output_dir = str_arg(v, k, 1);
    else if (!strcmp(k, "model_jnt"))
      def.model_jnt = str_arg(v, k, 1);
    else if (!strcmp(k, "muscle_file"))
      def.muscle_file = str_arg(v, k, 1);
    else if (!strcmp(k, "torque_file"))
      def.torque_file = str_arg(v, k, 1);
    else if (!strcmp(k, "tolerance"))
      def.tolerance = scalar_arg(v, k);
    else if (!strcmp(k, "lowpass"))
      def.lowpass = (int)scalar_arg(v, k);
    else if (!strcmp(k, "no_muscles"))
      def.no_muscles = (int)scalar_arg(v, k);
    else if (!strcmp(k, "integrator")) {
      char *s = str_arg(v, k, 0);
      def.integrator = dyn_integrator_from_name(s);
      if (def.integrator < 0) throw_arg("integrator: unknown name '%s'", s);
    } else if (!strcmp(k, "muscle_law")) {
      char *s = str_arg(v, k, 0);
      def.muscle_law = dyn_muscle_law_from_name(s);
      if (def.muscle_law < 0) throw_arg("muscle_law: unknown name '%s'", s);
    } else {
      throw_arg("dynsim_run: unknown option '%s'", k);
    }
  }
  dyn_run_result r;
  dyn_error err;
  if (dyn_run_params(params, &def, &r, &err) != DYN_OK) throw_error(&err);
  plhs[0] = columns_struct(r.motion.nrow, r.motion.ncol, r.motion.colnames, r.motion.data);
  if (nlhs > 1) {
    mxArray *info = mxCreateStructMatrix(1, 1, 0, NULL);
    set_field(info, "inverse", mxCreateDoubleScalar(r.inverse));
    set_field(info, "nrow", mxCreateDoubleScalar(r.nrow));
    set_field(info, "output_motion", mxCreateString(r.output_motion));
    set_field(info, "output_kinetics", mxCreateString(r.output_kinetics));
    set_field(info, "rhs_evaluations", mxCreateDoubleScalar((double)r.rhs_evaluations));
    set_field(info, "wall_s", mxCreateDoubleScalar(r.wall_s));
    mxArray *cols = mxCreateCellMatrix(1, r.motion.ncol);
    for (int c = 0; c < r.motion.ncol; c++)
      mxSetCell(cols, c, mxCreateString(r.motion.colnames[c]));
    set_field(info, "columns", cols);
    plhs[1] = info;
  }
  dyn_run_result_free(&r);
}

static void cmd_read_mot(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  if (nrhs != 1) throw_arg("%s: expected (PATH)", "dynsim_read_mot");
  char *path = str_arg(prhs[0], "path", 0);
  dyn_motion mot;
  dyn_error err;
  if (dyn_motion_read(path, &mot, &err) != DYN_OK) throw_error(&err);
  plhs[0] = columns_struct(mot.nrow, mot.ncol, mot.colnames, mot.data);
  dyn_motion_free(&mot);
}

/* ---- models --------------------------------------------------------------------------------- */
static dyn_model *load_model(const mxArray *jnt, const mxArray *msl) {
  char *j = str_arg(jnt, "joint file", 0), *m = str_arg(msl, "muscle file", 1);
  dyn_error err;
  dyn_model *model = dyn_model_load(j, m, &err);
  if (!model) throw_error(&err);
  return model;
}

static const char *muscle_name(const void *m, int i) { return dyn_model_muscle_name(m, i); }
static const char *q_name(const void *m, int i) { return dyn_model_q_name(m, i); }

static void cmd_geometry(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  if (nrhs != 3) throw_arg("%s: expected (JNT, MSL, q)", "dynsim_geometry");
  dyn_model *m = load_model(prhs[0], prhs[1]);
  int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m);
  if (!mxIsDouble(prhs[2]) || (int)mxGetNumberOfElements(prhs[2]) != nq) {
    dyn_model_destroy(m);
    throw_arg("%s: expected q with one value per gencoord (rad or m)", "dynsim_geometry");
  }
  double *lmt = mxMalloc(sizeof(double) * (nm * (1 + nq) + 1)), *r = lmt + nm;
  dyn_error err;
  dyn_status st = dyn_model_calc_muscle_geometry(m, mxGetPr(prhs[2]), nq, lmt, nm, r, &err);
  if (st == DYN_OK) {
    plhs[0] = matrix_out(lmt, nm, 1);
    if (nlhs > 1) plhs[1] = matrix_out(r, nm, nq);
    if (nlhs > 2) plhs[2] = cellstr(nm, muscle_name, m);
    if (nlhs > 3) plhs[3] = cellstr(nq, q_name, m);
  }
  dyn_model_destroy(m);
  if (st != DYN_OK) throw_error(&err);
}

static void cmd_inverse(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  if (nrhs != 5) throw_arg("%s: expected (JNT, MSL, q, qd, qdd)", "dynsim_inverse");
  dyn_model *m = load_model(prhs[0], prhs[1]);
  int nq = dyn_model_nq(m), n[3];
  double *q = NULL, *u = NULL, *ud = NULL;
  const char *bad = NULL;
  for (int k = 0; k < 3 && !bad; k++) {
    if (!mxIsDouble(prhs[2 + k]) || (int)mxGetN(prhs[2 + k]) != nq ||
        mxGetM(prhs[2 + k]) != mxGetM(prhs[2]))
      bad = k == 0 ? "q" : k == 1 ? "qd" : "qdd";
  }
  if (bad) {
    dyn_model_destroy(m);
    throw_arg("dynsim_inverse: %s must be nframe x nq like q (rad, rad/s, rad/s^2)", bad);
  }
  q = rows_arg(prhs[2], nq, &n[0], "q");
  u = rows_arg(prhs[3], nq, &n[1], "qd");
  ud = rows_arg(prhs[4], nq, &n[2], "qdd");
  double *tau = mxMalloc(sizeof(double) * ((size_t)n[0] * nq + 1));
  dyn_error err;
  dyn_status st = dyn_model_calc_inverse_dynamics(m, NULL, n[0], q, u, ud, nq, tau, &err);
  dyn_model_destroy(m);
  if (st != DYN_OK) throw_error(&err);
  plhs[0] = matrix_out(tau, n[0], nq);
}

/* ---- simulate ------------------------------------------------------------------------------- */
typedef struct exc_ctx {
  int kind;          /* 0 none, 1 pulses (nm x 3: onset, offset, level), 2 table, 3 handle */
  const double *tab; /* kind 1: (nm x 3) row-major; kind 2: (nrow x (1 + nm)) row-major */
  int nrow, nm;
  const mxArray *fn;
  int failed;      /* the function handle raised an error ... */
  double t_failed; /* ... at this time */
  char msg[1024];  /* ... with this message */
} exc_ctx;

static int excite(double t, int nm, double *e, void *user) {
  exc_ctx *c = user;
  if (c->kind == 1) {
    for (int i = 0; i < nm; i++) {
      const double *p = c->tab + 3 * i;
      e[i] = (t >= p[0] && t < p[1]) ? p[2] : 0.0;
    }
  } else if (c->kind == 2) { /* piecewise linear in time, held constant outside the rows */
    int w = 1 + nm, k = 0;
    while (k + 1 < c->nrow && c->tab[(k + 1) * w] <= t) k++;
    const double *a = c->tab + k * w, *b = k + 1 < c->nrow ? a + w : a;
    double s = (b[0] > a[0] && t > a[0]) ? (t - a[0]) / (b[0] - a[0]) : 0.0;
    if (s > 1) s = 1;
    for (int i = 0; i < nm; i++) e[i] = a[1 + i] + s * (b[1 + i] - a[1 + i]);
  } else {
    mxArray *in[2] = {(mxArray *)c->fn, mxCreateDoubleScalar(t)}, *out[2] = {NULL, NULL};
    mexCallMATLAB(2, out, 2, in, "dynsim_call_excitation"); /* never raises */
    mxDestroyArray(in[1]);
    if (!mxIsEmpty(out[1])) {
      mxGetString(out[1], c->msg, sizeof c->msg);
      c->failed = 1;
      c->t_failed = t;
      mxDestroyArray(out[0]);
      mxDestroyArray(out[1]);
      return 1;
    }
    mxDestroyArray(out[1]);
    int ok = mxIsDouble(out[0]) && (int)mxGetNumberOfElements(out[0]) == nm;
    if (ok) memcpy(e, mxGetPr(out[0]), sizeof(double) * nm);
    mxDestroyArray(out[0]);
    if (!ok) return 2;
  }
  return 0;
}

static void cmd_simulate(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  if (nrhs < 6 || nrhs > 7)
    throw_arg("%s: expected (JNT, MSL, q0, u0, t_end, dt [, excitation])", "dynsim_simulate");
  double t_end = scalar_arg(prhs[4], "t_end"), dt = scalar_arg(prhs[5], "dt");
  if (!(dt > 0)) throw_arg("%s: expected dt > 0", "dynsim_simulate");
  dyn_model *m = load_model(prhs[0], prhs[1]);
  int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m);
  exc_ctx ctx = {0, NULL, 0, nm, NULL, 0, 0.0, ""};
  const mxArray *x = nrhs == 7 ? prhs[6] : NULL;
  const char *bad = NULL;
  double *tab = NULL;
  if (!mxIsEmpty(prhs[2]) && (int)mxGetNumberOfElements(prhs[2]) != nq)
    bad = "q0: expected nq values";
  if (!mxIsEmpty(prhs[3]) && (int)mxGetNumberOfElements(prhs[3]) != nq)
    bad = "u0: expected nq values";
  if (!bad && x && !mxIsEmpty(x)) {
    if (mxIsClass(x, "function_handle")) {
      ctx.kind = 3;
      ctx.fn = x;
    } else if (mxIsStruct(x)) { /* pulses: s.<muscle> = [onset offset level] */
      ctx.kind = 1;
      tab = mxCalloc(3 * nm + 1, sizeof(double));
      for (int f = 0; f < mxGetNumberOfFields(x) && !bad; f++) {
        const char *name = mxGetFieldNameByNumber(x, f);
        int im = dyn_model_find_muscle(m, name);
        const mxArray *v = mxGetFieldByNumber(x, 0, f);
        if (im < 0)
          bad = "excitation: a pulse field names no muscle of the model";
        else if (!mxIsDouble(v) || mxGetNumberOfElements(v) != 3)
          bad = "excitation: a pulse is [onset_s offset_s level]";
        else
          memcpy(tab + 3 * im, mxGetPr(v), 3 * sizeof(double));
      }
    } else if (mxIsDouble(x) && (int)mxGetN(x) == 1 + nm && mxGetM(x) >= 1) {
      ctx.kind = 2;
      tab = rows_arg(x, 1 + nm, &ctx.nrow, "excitation");
    } else {
      bad =
          "excitation: expected [], a pulse struct, an [t e1..e_nmuscle] matrix or a function "
          "handle";
    }
  }
  if (bad) {
    dyn_model_destroy(m);
    throw_arg("dynsim_simulate: %s", bad);
  }
  ctx.tab = tab;
  dyn_sim_def def = dyn_sim_def_default();
  if (!mxIsEmpty(prhs[2])) def.q0 = mxGetPr(prhs[2]);
  if (!mxIsEmpty(prhs[3])) def.u0 = mxGetPr(prhs[3]);
  if (ctx.kind) {
    def.excitation = excite;
    def.user_data = &ctx;
  }
  dyn_error err;
  dyn_sim *s = dyn_sim_create(m, &def, &err);
  int nstep = s ? (int)ceil((t_end - dyn_sim_time_s(s)) / dt - 1e-9) : 0;
  if (nstep < 0) nstep = 0;
  int w = 1 + 2 * nq + 2 * nm, nrow = 0;
  double *data = mxMalloc(sizeof(double) * ((size_t)(nstep + 1) * w + 1));
  dyn_muscle_state *ms = mxMalloc(sizeof(dyn_muscle_state) * (nm + 1));
  dyn_status st = s ? DYN_OK : err.code;
  for (int k = 0; s && k <= nstep; k++) {
    if (k > 0 && (st = dyn_sim_step(s, dt)) != DYN_OK) {
      err = *dyn_sim_error(s);
      break;
    }
    double *row = data + (size_t)nrow++ * w;
    row[0] = dyn_sim_time_s(s);
    dyn_sim_get_q(s, row + 1, nq);
    dyn_sim_get_u(s, row + 1 + nq, nq);
    dyn_sim_get_muscle_states(s, ms, nm);
    for (int i = 0; i < nm; i++) {
      row[1 + 2 * nq + i] = ms[i].a;
      row[1 + 2 * nq + nm + i] = ms[i].F;
    }
  }
  /* column names as Python's Sim.run: time, q, <q>_vel, <m>_act, <m>_frc */
  char **names = mxMalloc(sizeof(char *) * w);
  char *buf = mxMalloc((size_t)w * 300);
  for (int c = 0; c < w; c++) {
    names[c] = buf + (size_t)c * 300;
    if (c == 0)
      snprintf(names[c], 300, "time");
    else if (c <= nq)
      snprintf(names[c], 300, "%s", dyn_model_q_name(m, c - 1));
    else if (c <= 2 * nq)
      snprintf(names[c], 300, "%s_vel", dyn_model_q_name(m, c - 1 - nq));
    else if (c <= 2 * nq + nm)
      snprintf(names[c], 300, "%s_act", dyn_model_muscle_name(m, c - 1 - 2 * nq));
    else
      snprintf(names[c], 300, "%s_frc", dyn_model_muscle_name(m, c - 1 - 2 * nq - nm));
  }
  dyn_sim_destroy(s);
  dyn_model_destroy(m);
  if (ctx.failed) {
    char msg[1536];
    snprintf(msg, sizeof msg, "excitation function failed at t = %g s: %s", ctx.t_failed, ctx.msg);
    raise("dynsim:DYN_ERR_CALLBACK", msg);
  }
  if (st != DYN_OK) throw_error(&err);
  plhs[0] = columns_struct(nrow, w, names, data);
}

/* ---- evaluate: the optimizer's objective, one optimizer kept between calls ---------------- */
static dyn_optimizer *g_opt;

static void close_opt(void) {
  dyn_optimizer_destroy(g_opt);
  g_opt = NULL;
}

static const char *opt_muscle(const void *o, int i) { return dyn_optimizer_muscle_name(o, i); }

static void cmd_evaluate_init(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  if (nrhs < 2 || nrhs % 2)
    throw_arg("%s: expected ('init', PARAMS, TARGET, name, value, ...)", "dynsim_evaluate");
  char *params = str_arg(prhs[0], "params", 0), *target = str_arg(prhs[1], "target", 0);
  dyn_optimize_def def = dyn_optimize_def_default();
  const char **muscles = NULL, **coords = NULL; /* sized by the request (mxMalloc: freed by
                                                   Octave when the call returns or throws) */
  for (int i = 2; i + 1 < nrhs; i += 2) {
    char *k = str_arg(prhs[i], "option name", 0);
    const mxArray *v = prhs[i + 1];
    if (!strcmp(k, "muscles") || !strcmp(k, "coords")) {
      int is_m = !strcmp(k, "muscles");
      if (!mxIsCell(v) || mxIsEmpty(v))
        throw_arg("%s: expected a non-empty cell array of names", k);
      int n = (int)mxGetNumberOfElements(v);
      const char **names = mxMalloc(sizeof *names * (size_t)n);
      if (is_m) muscles = names;
      else coords = names;
      for (int j = 0; j < n; j++) names[j] = str_arg(mxGetCell(v, j), k, 0);
      if (is_m) {
        def.muscles = muscles;
        def.nmuscle = n;
      } else {
        def.coords = coords;
        def.ncoord = n;
      }
    } else if (!strcmp(k, "weight_vel"))
      def.weight_vel = scalar_arg(v, k);
    else if (!strcmp(k, "effort"))
      def.effort = scalar_arg(v, k);
    else if (!strcmp(k, "failure_penalty_deg"))
      def.failure_penalty_deg = scalar_arg(v, k);
    else if (!strcmp(k, "tolerance"))
      def.tolerance = scalar_arg(v, k);
    else
      throw_arg("dynsim_evaluate: unknown option '%s'", k);
  }
  close_opt();
  dyn_error err;
  g_opt = dyn_optimizer_create(params, target, &def, &err);
  if (!g_opt) throw_error(&err);
  mexAtExit(close_opt);
  int nx = dyn_optimizer_nx(g_opt);
  double *x = mxMalloc(sizeof(double) * (size_t)(nx > 0 ? nx : 1)), span[2];
  dyn_optimizer_get_initial_x(g_opt, x, nx);
  dyn_optimizer_get_span(g_opt, &span[0], &span[1]);
  plhs[0] = matrix_out(x, nx, 1);
  mxFree(x);
  if (nlhs > 1) plhs[1] = cellstr(nx / 3, opt_muscle, g_opt);
  if (nlhs > 2) plhs[2] = matrix_out(span, 1, 2);
}

static void cmd_evaluate(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  if (!g_opt)
    throw_arg("%s: call dynsim_evaluate('init', PARAMS, TARGET) first", "dynsim_evaluate");
  if (nrhs < 1 || !mxIsDouble(prhs[0]) || mxIsComplex(prhs[0]))
    throw_arg("%s: expected x, a real vector (onset_s, offset_s, level per muscle)",
              "dynsim_evaluate");
  int fin = nrhs > 1 ? (int)scalar_arg(prhs[1], "final") : 0;
  dyn_optimize_eval ev;
  dyn_error err;
  const int nc = dyn_optimizer_ncoord(g_opt);
  double *rc = mxMalloc(sizeof(double) * (size_t)(nc > 0 ? nc : 1));
  if (dyn_optimizer_evaluate(g_opt, mxGetPr(prhs[0]), (int)mxGetNumberOfElements(prhs[0]), fin, &ev,
                             rc, nc, &err) != DYN_OK)
    throw_error(&err);
  plhs[0] = mxCreateDoubleScalar(ev.objective);
  if (nlhs > 1) {
    mxArray *s = mxCreateStructMatrix(1, 1, 0, NULL);
    set_field(s, "objective", mxCreateDoubleScalar(ev.objective));
    set_field(s, "rms_deg", mxCreateDoubleScalar(ev.rms_deg));
    set_field(s, "rms_coord_deg", matrix_out(rc, 1, nc));
    set_field(s, "peak_deg", mxCreateDoubleScalar(ev.peak_deg));
    set_field(s, "peak_time_s", mxCreateDoubleScalar(ev.peak_time_s));
    set_field(s, "rms_vel_deg_s", mxCreateDoubleScalar(ev.rms_vel_deg_s));
    set_field(s, "effort", mxCreateDoubleScalar(ev.effort));
    set_field(s, "failed", mxCreateDoubleScalar(ev.failed));
    set_field(s, "t_reached_s", mxCreateDoubleScalar(ev.t_reached_s));
    plhs[1] = s;
  }
  mxFree(rc);
}

/* ---- gateway -------------------------------------------------------------------------------- */
void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  if (nrhs < 1 || !mxIsChar(prhs[0])) throw_arg("%s: expected a command name first", "dynsim_mex");
  char cmd[32];
  mxGetString(prhs[0], cmd, sizeof cmd);
  nrhs--;
  prhs++;
  if (!strcmp(cmd, "run"))
    cmd_run(nlhs, plhs, nrhs, prhs);
  else if (!strcmp(cmd, "geometry"))
    cmd_geometry(nlhs, plhs, nrhs, prhs);
  else if (!strcmp(cmd, "inverse"))
    cmd_inverse(nlhs, plhs, nrhs, prhs);
  else if (!strcmp(cmd, "simulate"))
    cmd_simulate(nlhs, plhs, nrhs, prhs);
  else if (!strcmp(cmd, "evaluate_init"))
    cmd_evaluate_init(nlhs, plhs, nrhs, prhs);
  else if (!strcmp(cmd, "evaluate"))
    cmd_evaluate(nlhs, plhs, nrhs, prhs);
  else if (!strcmp(cmd, "evaluate_close"))
    close_opt();
  else if (!strcmp(cmd, "read_mot"))
    cmd_read_mot(nlhs, plhs, nrhs, prhs);
  else if (!strcmp(cmd, "version"))
    plhs[0] = mxCreateString(dyn_version_string());
  else
    throw_arg("dynsim_mex: unknown command '%s'", cmd);
}
