/* optimize_save.c -- outputs of the excitation optimizer: the muscle file with the found pulses
 * (docs/formats.md#onset-offset-and-level dynamic parameters onset/offset/level), a params copy
 * that runs it, the forward run of that copy (`dynsim run`, with per-muscle joint torques r*F), and
 * the inverse-dynamics torques of the target motion for comparison. */
#define _DEFAULT_SOURCE
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "dynsim_tools.h"
#include "tools/optimize_internal.h"
#include "tools/tools_internal.h"

/* the reader's lists (msl_read.c, docs/formats.md#onset-offset-and-level), first match wins */
static const char *const onset_names[] = {"onset", "onset_time", "excitation_onset", "exc_onset",
                                          "start_time", NULL};
static const char *const offset_names[] = {"offset", "offset_time", "excitation_offset",
                                           "exc_offset", "end_time", "stop_time", NULL};
static const char *const level_names[] = {"level", "excitation_level", "activation_level",
                                          "exc_level", NULL};

static int find_dynamic(const dyn_msl_file *m, const char *name) {
  for (int k = 0; k < m->ndynamic; k++) {
    if (!strcmp(m->dynamic_params[k], name)) return k;
  }
  return -1;
}

/* declare a dynamic parameter (NAN for every muscle); returns its index or -1 (no memory) */
static int add_dynamic(dyn_msl_file *m, const char *name) {
  char **names = realloc(m->dynamic_params, sizeof(char *) * (size_t)(m->ndynamic + 1));
  if (!names) return -1;
  m->dynamic_params = names;
  if (!(names[m->ndynamic] = dyn_strdup(name))) return -1;
  for (int i = -1; i < m->nmuscle; i++) {
    dyn_msl_muscle *mu = i < 0 ? m->default_muscle : &m->muscles[i];
    if (!mu) continue;
    double *v = realloc(mu->dyn_params, sizeof(double) * (size_t)(m->ndynamic + 1));
    if (!v) return -1;
    if (!mu->dyn_params) {
      for (int k = 0; k < m->ndynamic; k++) v[k] = NAN;
    }
    v[m->ndynamic] = NAN;
    mu->dyn_params = v;
  }
  return m->ndynamic++;
}

/* index of the parameter the reader will take for this muscle (first declared name with a
 * value, else the first declared name, else a new declaration of names[0]) */
static int param_slot(dyn_msl_file *m, const dyn_msl_muscle *mu, const char *const *names) {
  int first = -1;
  for (int i = 0; names[i]; i++) {
    int k = find_dynamic(m, names[i]);
    if (k < 0) continue;
    if (mu->dyn_params && !isnan(mu->dyn_params[k])) return k;
    if (first < 0) first = k;
  }
  return first >= 0 ? first : add_dynamic(m, names[0]);
}

/* nodes: muscle k's excitation becomes a linear_function of time through the node values
   (held after the last node until the params' end_time, where a linear function would
   extrapolate); its pulse parameters, if any, are cleared and model 8 becomes model 4 */
static dyn_status set_nodes(const dyn_optimizer *o, dyn_msl_file *msl, int k, const double *v,
                            dyn_error *err) {
  const int N = o->nodes, n = N + (o->t_end_s > o->t1_s + 1e-9);
  dyn_function *fs = realloc(msl->functions, sizeof *fs * (size_t)(msl->nfunction + 1));
  if (!fs) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  msl->functions = fs;
  dyn_function *f = &fs[msl->nfunction];
  memset(f, 0, sizeof *f);
  f->id = -1;
  f->kind = DYN_FUNC_LINEAR;
  f->n = n;
  f->x = malloc(sizeof(double) * (size_t)n);
  f->y = malloc(sizeof(double) * (size_t)n);
  if (!f->x || !f->y) {
    free(f->x);
    free(f->y);
    return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  }
  for (int i = 0; i < N; i++) {
    f->x[i] = dyn_opt_node_time(o, i);
    f->y[i] = v[i];
  }
  if (n > N) {
    f->x[N] = o->t_end_s;
    f->y[N] = v[N - 1];
  }
  dyn_status st = dyn_function_prepare(f);
  if (st) {
    free(f->x);
    free(f->y);
    free(f->coef);
    return dyn_error_set(err, st, NULL, 0, "cannot build the node excitation");
  }
  msl->nfunction++;
  dyn_msl_muscle *mu = &msl->muscles[k];
  char *ab = dyn_strdup("time");
  if (!ab) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  free(mu->excitation_abscissa);
  mu->excitation_abscissa = ab;
  mu->excitation = msl->nfunction - 1;
  mu->excitation_format = DYN_EXC_LINEAR;
  mu->has_pulse = 0;
  if (mu->model == 8) mu->model = 4;
  const char *const *lists[3] = {onset_names, offset_names, level_names};
  for (int c = 0; c < 3; c++) {
    for (int i = 0; lists[c][i]; i++) {
      int d = find_dynamic(msl, lists[c][i]);
      if (d >= 0 && mu->dyn_params) mu->dyn_params[d] = NAN;
    }
  }
  return DYN_OK;
}

static dyn_status write_msl(const dyn_optimizer *o, const double *x, const char *path,
                            dyn_error *err) {
  dyn_msl_file msl;
  dyn_status st = dyn_msl_read(o->msl_path, &msl, err);
  if (st) return st;
  for (int j = 0; j < o->nopt && st == DYN_OK && o->nodes; j++) {
    int k = dyn_msl_find_muscle(&msl, o->mname[j]);
    if (k >= 0) st = set_nodes(o, &msl, k, x + o->nodes * j, err);
  }
  for (int j = 0; j < o->nopt && st == DYN_OK && !o->nodes; j++) {
    int k = dyn_msl_find_muscle(&msl, o->mname[j]);
    int ks[3];
    for (int c = 0; c < 3 && k >= 0; c++) {
      ks[c] = param_slot(&msl, &msl.muscles[k], c == 0 ? onset_names : c == 1 ? offset_names
                                                                              : level_names);
      if (ks[c] < 0) st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    }
    if (k < 0 || st) continue;
    dyn_msl_muscle *mu = &msl.muscles[k];
    /* model 8 = model 4 equations with the pulse excitation (docs/model.md#muscle-model-8) */
    if (mu->model == 4) mu->model = 8;
    mu->has_pulse = 1;
    mu->onset_s = x[3 * j];
    mu->offset_s = x[3 * j + 1];
    mu->level = x[3 * j + 2];
    mu->dyn_params[ks[0]] = mu->onset_s;
    mu->dyn_params[ks[1]] = mu->offset_s;
    mu->dyn_params[ks[2]] = mu->level;
  }
  if (st == DYN_OK) st = dyn_msl_write(path, &msl, err);
  dyn_msl_free(&msl);
  return st;
}

static int first_word_is(const char *line, const char *const *keys) {
  while (*line == ' ' || *line == '\t') line++;
  for (int i = 0; keys[i]; i++) {
    size_t n = strlen(keys[i]);
    if (!strncmp(line, keys[i], n) && (line[n] == ' ' || line[n] == '\t' || line[n] == '\n' ||
                                       line[n] == '\r' || line[n] == 0)) {
      return 1;
    }
  }
  return 0;
}

/* the params copy: every line of the original except the file names and output flags we set,
 * then ours (absolute paths, so the copy runs from any directory) */
static dyn_status write_params(const dyn_optimizer *o, const char *msl_path, const char *mot_path,
                               const char *path, dyn_error *err) {
  static const char *const replaced[] = {"joint_file", "muscle_file", "kinetics_file",
                                         "output_motion_file", "output_kinetics_file",
                                         "output_gencoord_values", "output_muscle_activations",
                                         "output_muscle_forces", "output_muscle_joint_torques",
                                         "output_total_muscle_joint_torques", NULL};
  char absj[PATH_MAX], absm[PATH_MAX], line[4096];
  if (!realpath(o->jnt_path, absj) || !realpath(msl_path, absm)) {
    return dyn_error_set(err, DYN_ERR_IO, msl_path, 0, "cannot resolve the model file paths");
  }
  FILE *in = fopen(o->params_path, "r");
  if (!in) return dyn_error_set(err, DYN_ERR_IO, o->params_path, 0, "cannot open for reading");
  dyn_atomic_file af;
  dyn_status st = dyn_atomic_open(&af, path, err);
  if (st) {
    fclose(in);
    return st;
  }
  fprintf(af.fp, "# made by dynsim optimize from %s: the found excitations in %s\n",
          o->params_path, msl_path);
  while (fgets(line, sizeof line, in)) {
    if (!first_word_is(line, replaced)) fputs(line, af.fp);
  }
  fclose(in);
  fprintf(af.fp,
          "\n# dynsim optimize\njoint_file %s\nmuscle_file %s\nkinetics_file none\n"
          "output_motion_file %s\noutput_gencoord_values yes\noutput_muscle_activations yes\n"
          "output_muscle_forces yes\noutput_muscle_joint_torques yes\n"
          "output_total_muscle_joint_torques yes\n",
          absj, absm, mot_path);
  return dyn_atomic_commit(&af, err);
}

dyn_status dyn_optimizer_save(const dyn_optimizer *o, const double *x, int nx,
                              const char *msl_path, const char *mot_path,
                              const char *params_copy_path, dyn_run_result *run,
                              dyn_error *err) {
  dyn_error_clear(err);
  if (run) memset(run, 0, sizeof *run);
  if (!o || !x || !msl_path || !mot_path || !params_copy_path) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "NULL argument");
  }
  if (nx != dyn_opt_nx(o)) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "expected nx = %d, found %d", dyn_opt_nx(o),
                         nx);
  }
  dyn_status st = dyn_optimizer_check_outputs(o, msl_path, mot_path, params_copy_path, err);
  if (st) return st;
  double *xc = malloc(sizeof(double) * 2 * (size_t)nx), *u = xc + nx;
  if (!xc) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  dyn_opt_x_to_u(o, x, u); /* clip into the span, onset <= offset (nodes: into [0, 1]) */
  dyn_opt_u_to_x(o, u, xc);
  st = write_msl(o, xc, msl_path, err);
  free(xc);
  if (st == DYN_OK) st = write_params(o, msl_path, mot_path, params_copy_path, err);
  if (st == DYN_OK) st = dyn_run_params(params_copy_path, NULL, run, err);
  return st;
}

dyn_status dyn_optimizer_check_outputs(const dyn_optimizer *o, const char *msl_path,
                                       const char *mot_path, const char *params_copy_path,
                                       dyn_error *err) {
  if (!o || !msl_path || !mot_path || !params_copy_path) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "NULL argument");
  }
  /* outputs never replace an input, nor each other */
  const char *inputs[] = {o->params_path, o->jnt_path, o->msl_path, o->target_path};
  const char *outs[] = {msl_path, mot_path, params_copy_path};
  for (int i = 0; i < 3; i++) {
    dyn_status st = dyn_check_not_input(outs[i], inputs, 4, err);
    if (st) return st;
    for (int j = 0; j < i; j++) {
      if (!strcmp(outs[i], outs[j])) {
        return dyn_error_set(err, DYN_ERR_BAD_ARG, outs[i], 0,
                             "the muscle, motion and params outputs must be different files");
      }
    }
  }
  return DYN_OK;
}

/* q, u, udot (nt x nq, SI) of the target at t_s: natural cubic splines through the target
 * angles; coordinates not compared keep their initial value, at rest (optimize_internal.h) */
dyn_status dyn_opt_target_kinematics(const dyn_optimizer *o, const double *t_s, int nt, double *q,
                                     double *u, double *a, dyn_error *err) {
  const int nq = o->nq;
  double *y = malloc(sizeof(double) * o->nrow);
  if (!y) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  dyn_status st = DYN_OK;
  for (int k = 0; k < nt; k++) {
    for (int i = 0; i < nq; i++) {
      q[(size_t)k * nq + i] = o->q0[i];
      u[(size_t)k * nq + i] = 0;
      a[(size_t)k * nq + i] = 0;
    }
  }
  for (int c = 0; c < o->ncoord && st == DYN_OK; c++) {
    dyn_function f;
    memset(&f, 0, sizeof f);
    f.id = -1;
    f.kind = DYN_FUNC_NATURAL_CUBIC;
    f.n = o->nrow;
    f.x = (double *)o->t;
    for (int r = 0; r < o->nrow; r++) y[r] = o->qt[(size_t)r * o->ncoord + c];
    f.y = y;
    f.coef = NULL; /* allocated by dyn_function_prepare */
    if ((st = dyn_function_prepare(&f)) != DYN_OK) {
      free(f.coef);
      dyn_error_set(err, st, o->target_path, 0, "cannot fit a spline to \"%s\"", o->cname[c]);
      break;
    }
    int iq = o->iq[c];
    for (int k = 0; k < nt; k++) {
      double d1, d2, v = dyn_function_eval(&f, t_s[k], &d1, &d2);
      q[(size_t)k * nq + iq] = v / o->user_per_si[iq];
      u[(size_t)k * nq + iq] = d1 / o->user_per_si[iq];
      a[(size_t)k * nq + iq] = d2 / o->user_per_si[iq];
    }
    free(f.coef);
  }
  free(y);
  return st;
}

dyn_status dyn_optimizer_calc_target_torques(const dyn_optimizer *o, const double *t_s, int nt,
                                             double *tau, int nq, dyn_error *err) {
  dyn_error_clear(err);
  if (!o || !t_s || !tau || nt < 1 || nq != o->nq) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "bad arguments (nq must be %d)",
                         o ? o->nq : 0);
  }
  double *q = calloc((size_t)nt * nq, sizeof(double)), *u = calloc((size_t)nt * nq, sizeof(double));
  double *a = calloc((size_t)nt * nq, sizeof(double));
  dyn_status st = DYN_OK;
  if (!q || !u || !a) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  st = dyn_opt_target_kinematics(o, t_s, nt, q, u, a, err);
  if (st == DYN_OK) {
    st = dyn_model_calc_inverse_dynamics(o->m, NULL, nt, q, u, a, nq, tau, err);
  }
done:
  free(q);
  free(u);
  free(a);
  return st;
}

int dyn_optimizer_nq(const dyn_optimizer *o) { return o ? o->nq : 0; }
const dyn_model *dyn_optimizer_model(const dyn_optimizer *o) { return o ? o->m : NULL; }
