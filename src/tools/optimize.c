/* optimize.c -- the objective of the excitation optimizer (dynsim_optimize.h): a params file's
 * forward run with rectangular pulses for the optimized muscles, compared with a target motion
 * at the target's rows. The search itself is in optimize_run.c.
 *
 * Units: the API takes onset/offset in s and level dimensionless; errors are reported in file
 * units (degrees, deg/s), converted with the model's user_per_si factor, as in run_forward.c.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "tools/optimize_internal.h"
#include "tools/tools_internal.h"

#define OPT_MAGIC 0x0b7e

static double clip(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }
static double clip01(double v) { return clip(v, 0, 1); }

static const char *const default_muscles[] = {"rect_fem", "glut_max2", "med_gas"};
static const char *const default_coords[] = {"hip_flexion", "knee_flexion"};

dyn_optimize_def dyn_optimize_def_default(void) {
  dyn_optimize_def d;
  memset(&d, 0, sizeof d);
  d.weight_vel = 0;
  d.effort = 0;
  d.failure_penalty_deg = 1e4;
  d.integrator = -1;
  d.tolerance = 1e-7;
  d.threads = 0;
  d.seed = 1;
  d.max_evals = 800;
  d.global_fraction = 0.3;
  d.starts = 2;
  d.stages = 3;
  d.local = DYN_OPT_LOCAL_SBPLX;
  d.local_step = 0.1;
  d.ftol_abs_deg = 1e-4;
  d.progress_interval_s = 0.25;
  d.method = DYN_OPT_METHOD_CMAES;
  d.polish_tolerance = 1e-7;
  d.time_limit_s = 0;
  d.handover_deg = 0.3;
  d.done_deg = 0.01;
  d.polish_evals = 0;
  d.use_static = 1;
  d.sigma0 = 0.15;
  d.max_evals = 2000;
  d.internal_magic = OPT_MAGIC;
  return d;
}

void dyn_optimizer_destroy(dyn_optimizer *o) {
  if (!o) return;
  free(o->params_path);
  free(o->target_path);
  free(o->jnt_path);
  free(o->msl_path);
  dyn_model_destroy(o->m);
  for (int i = 0; o->mname && i < o->nopt; i++) free(o->mname[i]);
  for (int i = 0; o->cname && i < o->ncoord; i++) free(o->cname[i]);
  free(o->mname);
  free(o->cname);
  free(o->im);
  free(o->iq);
  free(o->x0);
  if (o->base) {
    for (int i = 0; i < o->nm; i++) dyn_function_free(&o->base[i].f);
  }
  free(o->base);
  free(o->base_jump);
  free(o->user_per_si);
  free(o->q0);
  free(o->u0);
  free(o->a0);
  free(o->lm0);
  free(o->t);
  free(o->qt);
  free(o->ut);
  free(o);
}

/* check the def's fields (shared with dyn_optimizer_run) */
dyn_status dyn_opt_check_def(const dyn_optimize_def *d, dyn_error *err) {
  if (d->internal_magic != OPT_MAGIC) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "dyn_optimize_def not initialised with dyn_optimize_def_default()");
  }
  if (d->muscles && d->nmuscle < 1) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "nmuscle must be >= 1, found %d",
                         d->nmuscle);
  }
  if (d->coords && d->ncoord < 1) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "ncoord must be >= 1, found %d",
                         d->ncoord);
  }
  if (!(d->weight_vel >= 0) || !(d->effort >= 0) || !(d->failure_penalty_deg > 0) ||
      !isfinite(d->weight_vel) || !isfinite(d->effort) || !isfinite(d->failure_penalty_deg)) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "weight_vel and effort must be finite and >= 0, failure_penalty_deg > 0");
  }
  if (d->threads < 0 || d->max_evals < 1 || !(d->global_fraction > 0 && d->global_fraction <= 1) ||
      d->starts < 0 || !(d->local_step > 0 && d->local_step <= 1) || !(d->ftol_abs_deg >= 0) ||
      (int)d->local < 0 || d->local > DYN_OPT_LOCAL_NONE || !(d->time_limit_s >= 0) ||
      (int)d->method < 0 || d->method > DYN_OPT_METHOD_SAMPLING ||
      !(d->sigma0 > 0 && d->sigma0 <= 1) || !(d->polish_tolerance >= 0) ||
      !(d->handover_deg >= 0) || !(d->done_deg >= 0) || d->polish_evals < 0) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "run options out of range: threads >= 0, max_evals >= 1, global_fraction "
                         "in (0, 1], starts >= 0, local_step in (0, 1], ftol_abs_deg >= 0, "
                         "time_limit_s >= 0, sigma0 in (0, 1], polish_tolerance >= 0, method known");
  }
  if (d->nodes != 0 && d->nodes < 2) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "nodes must be 0 (one pulse) or >= 2, "
                         "found %d", d->nodes);
  }
  if (d->nodes != 0 && d->method == DYN_OPT_METHOD_SAMPLING) {
    return dyn_error_set(err, DYN_ERR_UNSUPPORTED, NULL, 0,
                         "the sampling method searches pulses only: nodes need method cmaes");
  }
  return DYN_OK;
}

/* params' `<name> <numbers>` lines -> initial q, u (SI), activations and fiber lengths, by the
 * run's own rule (dyn_run_apply_inits, docs/formats.md#params-initial-state); a0/lm0 stay NULL when
 * no line gives them */
static dyn_status read_inits(dyn_optimizer *o, const dyn_params *p, dyn_error *err) {
  o->a0 = calloc((size_t)o->nm + 1, sizeof(double));
  o->lm0 = calloc((size_t)o->nm + 1, sizeof(double));
  if (!o->a0 || !o->lm0) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  int has_a0 = 0, has_lm0 = 0;
  dyn_status st = dyn_run_apply_inits(o->m, p, o->q0, o->u0, o->a0, &has_a0, o->lm0, &has_lm0, err);
  if (!has_a0) {
    free(o->a0);
    o->a0 = NULL;
  }
  if (!has_lm0) {
    free(o->lm0);
    o->lm0 = NULL;
  }
  return st;
}

/* the muscle file's excitations of the muscles that are not optimized */
static dyn_status read_base_excitations(dyn_optimizer *o, dyn_error *err) {
  dyn_msl_file msl;
  dyn_status st = dyn_msl_read(o->msl_path, &msl, err);
  if (st) return st;
  for (int im = 0; im < o->nm && st == DYN_OK; im++) {
    int k = dyn_msl_find_muscle(&msl, dyn_model_muscle_name(o->m, im));
    if (k < 0) continue;
    const dyn_msl_muscle *mu = &msl.muscles[k];
    opt_base_exc *b = &o->base[im];
    if (mu->has_pulse) {
      b->kind = 1;
      b->onset_s = mu->onset_s;
      b->offset_s = mu->offset_s;
      b->level = mu->level;
    } else if (mu->excitation >= 0) {
      int is_opt = 0;
      for (int j = 0; j < o->nopt; j++) is_opt |= o->im[j] == im;
      if (!is_opt && mu->excitation_abscissa && strcmp(mu->excitation_abscissa, "time")) {
        st = dyn_error_set(err, DYN_ERR_UNSUPPORTED, o->msl_path, mu->line,
                           "muscle \"%s\": excitation as a function of \"%s\" is not supported "
                           "by optimize (time only)", mu->name, mu->excitation_abscissa);
        break;
      }
      b->kind = 2;
      st = dyn_function_copy(&b->f, &msl.functions[mu->excitation]);
    }
  }
  /* jump times of the muscles not optimized, as the sim collects them for the muscle file's
     own excitations (0 before a step function's first knot) */
  int cap = 0;
  for (int im = 0; im < o->nm && st == DYN_OK; im++) {
    const opt_base_exc *b = &o->base[im];
    cap += b->kind == 1 ? 2 : b->kind == 2 && b->f.kind == DYN_FUNC_STEP ? b->f.n : 0;
  }
  if (st == DYN_OK && !(o->base_jump = malloc(sizeof(double) * ((size_t)cap + 1)))) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  }
  for (int im = 0; im < o->nm && st == DYN_OK; im++) {
    const opt_base_exc *b = &o->base[im];
    int is_opt = 0;
    for (int j = 0; j < o->nopt; j++) is_opt |= o->im[j] == im;
    if (is_opt) continue;
    if (b->kind == 1 && b->level != 0 && b->offset_s > b->onset_s) {
      o->base_jump[o->nbase_jump++] = b->onset_s;
      o->base_jump[o->nbase_jump++] = b->offset_s;
    } else if (b->kind == 2 && b->f.kind == DYN_FUNC_STEP) {
      double prev = 0;
      for (int k = 0; k < b->f.n; k++) {
        if (b->f.y[k] != prev) o->base_jump[o->nbase_jump++] = b->f.x[k];
        prev = b->f.y[k];
      }
    }
  }
  /* start point: the optimized muscles' own pulses (zeros without one) */
  for (int j = 0; j < o->nopt && st == DYN_OK; j++) {
    const opt_base_exc *b = &o->base[o->im[j]];
    o->x0[3 * j + 0] = b->kind == 1 ? b->onset_s : 0;
    o->x0[3 * j + 1] = b->kind == 1 ? b->offset_s : 0;
    o->x0[3 * j + 2] = b->kind == 1 ? b->level : 0;
  }
  dyn_msl_free(&msl);
  return st;
}

/* target rows at or after start_time: time and the compared columns in degrees */
static dyn_status read_target(dyn_optimizer *o, dyn_error *err) {
  dyn_motion mot;
  dyn_status st = dyn_motion_read(o->target_path, &mot, err);
  if (st) return st;
  int tc = dyn_motion_find_column(&mot, "time");
  int *col = malloc(sizeof(int) * 2 * (size_t)o->ncoord), *vcol = col + o->ncoord;
  if (!col) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  if (tc < 0) {
    st = dyn_error_set(err, DYN_ERR_DATA, o->target_path, mot.line_of_names,
                       "expected a \"time\" column in the target motion, found none");
    goto done;
  }
  for (int c = 0; c < o->ncoord; c++) {
    char vname[300];
    col[c] = dyn_motion_find_column(&mot, o->cname[c]);
    snprintf(vname, sizeof vname, "%s_vel", o->cname[c]);
    vcol[c] = dyn_motion_find_column(&mot, vname);
    if (col[c] < 0) {
      /* the line of the column names (dyn_motion.line_of_names) */
      st = dyn_error_set(err, DYN_ERR_DATA, o->target_path, mot.line_of_names,
                         "expected a \"%s\" column in the target motion (a compared gencoord), "
                         "found none", o->cname[c]);
      goto done;
    }
  }
  int first = 0;
  while (first < mot.nrow && mot.data[(size_t)first * mot.ncol + tc] < o->t0_s - 1e-9) first++;
  o->nrow = mot.nrow - first;
  if (o->nrow < 2) {
    /* the target ends before (or just at) the params' start: name its last row */
    const int last = mot.nrow - 1;
    st = dyn_error_set(err, DYN_ERR_DATA, o->target_path,
                       last >= 0 ? mot.line_of_first_row + last : mot.line_of_names,
                       "expected at least 2 target rows at or after start_time %.9g s of %s, "
                       "found %d (the target ends at %.9g s)", o->t0_s, o->params_path, o->nrow,
                       last >= 0 ? mot.data[(size_t)last * mot.ncol + tc] : NAN);
    goto done;
  }
  o->t = malloc(sizeof(double) * (size_t)o->nrow);
  o->qt = malloc(sizeof(double) * (size_t)o->nrow * o->ncoord);
  o->ut = malloc(sizeof(double) * (size_t)o->nrow * o->ncoord);
  if (!o->t || !o->qt || !o->ut) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  for (int r = 0; r < o->nrow; r++) {
    const double *row = mot.data + (size_t)(first + r) * mot.ncol;
    o->t[r] = row[tc];
    if (r > 0 && !(o->t[r] > o->t[r - 1])) {
      st = dyn_error_set(err, DYN_ERR_DATA, o->target_path, mot.line_of_first_row + first + r,
                         "time must increase: %.9g follows %.9g", o->t[r], o->t[r - 1]);
      goto done;
    }
    for (int c = 0; c < o->ncoord; c++) {
      /* angles in degrees unless the header says radians (F3) */
      double s = mot.in_degrees ? 1.0 : o->user_per_si[o->iq[c]];
      o->qt[(size_t)r * o->ncoord + c] = row[col[c]] * s;
      o->ut[(size_t)r * o->ncoord + c] = vcol[c] >= 0 ? row[vcol[c]] * s : NAN;
      if (!isfinite(o->qt[(size_t)r * o->ncoord + c])) {
        st = dyn_error_set(err, DYN_ERR_DATA, o->target_path, mot.line_of_first_row + first + r,
                           "column \"%s\": value is not finite", o->cname[c]);
        goto done;
      }
    }
  }
  /* velocities without a column: central differences (one-sided at the ends) */
  for (int c = 0; c < o->ncoord; c++) {
    if (vcol[c] >= 0) continue;
    for (int r = 0; r < o->nrow; r++) {
      int a = r > 0 ? r - 1 : r, b = r + 1 < o->nrow ? r + 1 : r;
      o->ut[(size_t)r * o->ncoord + c] =
          (o->qt[(size_t)b * o->ncoord + c] - o->qt[(size_t)a * o->ncoord + c]) / (o->t[b] - o->t[a]);
    }
  }
  o->t1_s = o->t[o->nrow - 1];
  if (o->t1_s > o->t_end_s + 1e-9) {
    int r = o->nrow - 1;
    while (r > 0 && o->t[r - 1] > o->t_end_s + 1e-9) r--;
    st = dyn_error_set(err, DYN_ERR_DATA, o->target_path, mot.line_of_first_row + first + r,
                       "expected target times within the params' span [%.9g, %.9g] s "
                       "(start_time, end_time of %s), found %.9g s", o->t0_s, o->t_end_s,
                       o->params_path, o->t[r]);
  }
done:
  free(col);
  dyn_motion_free(&mot);
  return st;
}

dyn_optimizer *dyn_optimizer_create(const char *params_path, const char *target_mot,
                                    const dyn_optimize_def *def, dyn_error *err) {
  dyn_error local_err; /* err is Nullable; inner calls' codes are read back from it */
  if (!err) err = &local_err;
  dyn_error_clear(err);
  dyn_optimize_def d = def ? *def : dyn_optimize_def_default();
  if (!params_path || !target_mot) {
    dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "params_path and target_mot must not be NULL");
    return NULL;
  }
  if (dyn_opt_check_def(&d, err) != DYN_OK) return NULL;
  dyn_optimizer *o = calloc(1, sizeof *o);
  const char **all_names = NULL; /* --muscles all: the model's names */
  dyn_params p;
  memset(&p, 0, sizeof p);
  dyn_status st = DYN_ERR_NOMEM;
  if (!o) goto fail;
  o->params_path = dyn_strdup(params_path);
  o->target_path = dyn_strdup(target_mot);
  if (!o->params_path || !o->target_path) goto fail;
  if ((st = dyn_params_read(params_path, &p, err)) != DYN_OK) goto fail;
  if (!p.joint_file || !p.muscle_file) {
    st = dyn_error_set(err, DYN_ERR_MISSING, params_path, 0,
                       "optimize needs a joint_file and a muscle_file in the params file");
    goto fail;
  }
  if (p.kinetics_file) {
    st = dyn_error_set(err, DYN_ERR_UNSUPPORTED, params_path, 0,
                       "optimize needs a muscle-driven forward run: expected \"kinetics_file "
                       "none\", found \"%s\"", p.kinetics_file);
    goto fail;
  }
  o->jnt_path = dyn_strdup(p.joint_file);
  o->msl_path = dyn_strdup(p.muscle_file);
  if (!o->jnt_path || !o->msl_path) goto fail;
  o->m = dyn_model_load(p.joint_file, p.muscle_file, err);
  if (!o->m) {
    st = err ? err->code : DYN_ERR_MODEL;
    goto fail;
  }
  o->nq = dyn_model_nq(o->m);
  o->nm = dyn_model_nmuscle(o->m);
  o->user_per_si = calloc((size_t)o->nq + 1, sizeof(double));
  o->q0 = calloc((size_t)o->nq + 1, sizeof(double));
  o->u0 = calloc((size_t)o->nq + 1, sizeof(double));
  o->base = calloc((size_t)o->nm + 1, sizeof *o->base);
  if (!o->user_per_si || !o->q0 || !o->u0 || !o->base) goto fail;
  for (int i = 0; i < o->nq; i++) {
    dyn_q_info qi;
    dyn_model_get_q_info(o->m, i, &qi);
    o->user_per_si[i] = qi.user_per_si;
    o->q0[i] = qi.default_value;
  }
  /* optimized muscles and compared coordinates, sized by the request (or the model) */
  if (!d.muscles && d.nmuscle < 0) { /* every muscle of the model */
    if (o->nm < 1) {
      st = dyn_error_set(err, DYN_ERR_MODEL, o->msl_path, 0,
                         "expected at least one muscle to optimize, found none in the model");
      goto fail;
    }
    if (!(all_names = malloc(sizeof *all_names * (size_t)o->nm))) goto fail;
    for (int j = 0; j < o->nm; j++) all_names[j] = dyn_model_muscle_name(o->m, j);
    d.muscles = all_names;
    d.nmuscle = o->nm;
  }
  const char *const *mn = d.muscles ? d.muscles : default_muscles;
  const char *const *cn = d.coords ? d.coords : default_coords;
  int nmn = d.muscles ? d.nmuscle : 3, ncn = d.coords ? d.ncoord : 2;
  o->nodes = d.nodes;
  o->nper = d.nodes ? d.nodes : 3;
  o->im = malloc(sizeof(int) * (size_t)nmn);
  o->mname = calloc((size_t)nmn, sizeof(char *));
  o->iq = malloc(sizeof(int) * (size_t)ncn);
  o->cname = calloc((size_t)ncn, sizeof(char *));
  o->x0 = calloc((size_t)nmn * o->nper, sizeof(double));
  st = DYN_ERR_NOMEM;
  if (!o->im || !o->mname || !o->iq || !o->cname || !o->x0) goto fail;
  for (int j = 0; j < nmn; j++) {
    o->im[j] = mn[j] ? dyn_model_find_muscle(o->m, mn[j]) : -1;
    if (o->im[j] < 0) {
      st = dyn_error_set(err, DYN_ERR_UNDEFINED, o->msl_path, 0,
                         "expected a muscle of the model to optimize, found \"%s\"",
                         mn[j] ? mn[j] : "(null)");
      goto fail;
    }
    for (int k = 0; k < j; k++) {
      if (o->im[k] == o->im[j]) {
        st = dyn_error_set(err, DYN_ERR_DUPLICATE, NULL, 0, "muscle \"%s\" listed twice", mn[j]);
        goto fail;
      }
    }
    if (!(o->mname[j] = dyn_strdup(mn[j]))) goto fail;
    o->nopt = j + 1;
  }
  free(all_names);
  all_names = NULL;
  for (int c = 0; c < ncn; c++) {
    o->iq[c] = cn[c] ? dyn_model_find_q(o->m, cn[c]) : -1;
    if (o->iq[c] < 0) {
      st = dyn_error_set(err, DYN_ERR_UNDEFINED, o->jnt_path, 0,
                         "expected a gencoord of the model to compare, found \"%s\"",
                         cn[c] ? cn[c] : "(null)");
      goto fail;
    }
    if (!(o->cname[c] = dyn_strdup(cn[c]))) goto fail;
    o->ncoord = c + 1;
  }
  if ((st = read_inits(o, &p, err)) != DYN_OK) goto fail;
  o->t0_s = p.start_time_s;
  o->t_end_s = p.end_time_s;
  o->step_s = p.step_size_s;
  int integ = d.integrator >= 0 ? d.integrator
                                : (p.integrator ? dyn_integrator_from_name(p.integrator) : 0);
  o->integrator = integ < 0 ? DYN_INTEGRATOR_CVODE : integ;
  o->tol_final = p.tolerance > 0 ? p.tolerance : 1e-6;
  o->tol_search = d.tolerance > 0 ? d.tolerance : o->tol_final;
  o->tol_polish = d.polish_tolerance > 0 ? d.polish_tolerance : o->tol_final;
  /* the run's own equilibrium rule (run_forward.c does the same), so the search simulates
     the motion `dynsim run` of the saved params copy makes */
  o->equilibrium = p.equilibrium == DYN_EQUILIBRIUM_PIPELINE ? DYN_EQUILIBRIUM_PIPELINE
                                                               : DYN_EQUILIBRIUM_MODEL;
  if ((st = read_base_excitations(o, err)) != DYN_OK) goto fail;
  if ((st = read_target(o, err)) != DYN_OK) goto fail;
  if (o->nodes) { /* start point: the muscle file's excitations at the node times */
    double *e = malloc(sizeof(double) * ((size_t)o->nm + 1));
    if (!e) goto fail;
    for (int k = 0; k < o->nodes; k++) {
      dyn_opt_base_excitation(o, dyn_opt_node_time(o, k), o->nm, e);
      for (int j = 0; j < o->nopt; j++) o->x0[o->nodes * j + k] = clip01(e[o->im[j]]);
    }
    free(e);
  }
  d.muscles = NULL;
  d.coords = NULL;
  o->def = d;
  dyn_params_free(&p);
  return o;
fail:
  if (st == DYN_ERR_NOMEM) dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  free(all_names);
  dyn_params_free(&p);
  dyn_optimizer_destroy(o);
  return NULL;
}

int dyn_optimizer_nx(const dyn_optimizer *o) { return o ? dyn_opt_nx(o) : 0; }
const char *dyn_optimizer_muscle_name(const dyn_optimizer *o, int i) {
  return o && i >= 0 && i < o->nopt ? o->mname[i] : NULL;
}
int dyn_optimizer_ncoord(const dyn_optimizer *o) { return o ? o->ncoord : 0; }
const char *dyn_optimizer_coord_name(const dyn_optimizer *o, int i) {
  return o && i >= 0 && i < o->ncoord ? o->cname[i] : NULL;
}
void dyn_optimizer_get_span(const dyn_optimizer *o, double *t_start_s, double *t_end_s) {
  if (t_start_s) *t_start_s = o ? o->t0_s : 0;
  if (t_end_s) *t_end_s = o ? o->t1_s : 0;
}
dyn_status dyn_optimizer_get_initial_x(const dyn_optimizer *o, double *x, int nx) {
  if (!o || !x || nx != dyn_opt_nx(o)) return DYN_ERR_BAD_ARG;
  memcpy(x, o->x0, sizeof(double) * (size_t)nx);
  return DYN_OK;
}


double dyn_opt_node_time(const dyn_optimizer *o, int k) {
  if (k >= o->nodes - 1) return o->t1_s;
  return o->t0_s + (o->t1_s - o->t0_s) * k / (o->nodes - 1);
}

double dyn_opt_node_excitation(const dyn_optimizer *o, const double *v, double t) {
  const int n = o->nodes;
  const double h = (o->t1_s - o->t0_s) / (n - 1);
  double s = (t - o->t0_s) / h;
  if (!(s > 0)) return clip(v[0], 0, 1);
  if (s >= n - 1) return clip(v[n - 1], 0, 1);
  int k = (int)s;
  if (k > n - 2) k = n - 2;
  double w = s - k;
  return clip((1 - w) * v[k] + w * v[k + 1], 0, 1);
}

void dyn_opt_u_to_x(const dyn_optimizer *o, const double *u, double *x) {
  const double T = o->t1_s - o->t0_s;
  if (o->nodes) {
    for (int i = 0; i < dyn_opt_nx(o); i++) x[i] = clip(u[i], 0, 1);
    return;
  }
  for (int j = 0; j < o->nopt; j++) {
    double on = o->t0_s + clip(u[3 * j], 0, 1) * T;
    x[3 * j + 0] = on;
    x[3 * j + 1] = fmin(on + clip(u[3 * j + 1], 0, 1) * T, o->t1_s);
    x[3 * j + 2] = clip(u[3 * j + 2], 0, 1);
  }
}

void dyn_opt_x_to_u(const dyn_optimizer *o, const double *x, double *u) {
  const double T = o->t1_s - o->t0_s;
  if (o->nodes) {
    for (int i = 0; i < dyn_opt_nx(o); i++) u[i] = clip(x[i], 0, 1);
    return;
  }
  for (int j = 0; j < o->nopt; j++) {
    double on = clip(x[3 * j], o->t0_s, o->t1_s), off = clip(x[3 * j + 1], o->t0_s, o->t1_s);
    u[3 * j + 0] = (on - o->t0_s) / T;
    u[3 * j + 1] = off > on ? (off - on) / T : 0;
    u[3 * j + 2] = clip(x[3 * j + 2], 0, 1);
  }
}

/* excitation callback of one evaluation */
typedef struct exc_ctx {
  const dyn_optimizer *o;
  double *pulse; /* (nx) clipped (onset, offset, level), or the node values (o->nodes per
                    muscle) */
} exc_ctx;

void dyn_opt_base_excitation(const dyn_optimizer *o, double t, int nm, double *e) {
  for (int im = 0; im < nm; im++) {
    const opt_base_exc *b = &o->base[im];
    if (b->kind == 1) {
      e[im] = (t >= b->onset_s && t < b->offset_s) ? b->level : 0.0;
    } else if (b->kind == 2) {
      e[im] = dyn_function_eval(&b->f, t, NULL, NULL);
      if (b->f.kind == DYN_FUNC_STEP && t < b->f.x[0]) e[im] = 0; /* docs/formats.md#msl-excitations */
    } else {
      e[im] = 0;
    }
  }
}

static int excitation(double t, int nm, double *e, void *ud) {
  const exc_ctx *c = ud;
  const dyn_optimizer *o = c->o;
  dyn_opt_base_excitation(o, t, nm, e);
  /* docs/formats.md#onset-offset-and-level: e = level for onset <= t < offset, else 0 */
  for (int j = 0; j < o->nopt; j++) {
    if (o->nodes) { /* e linear between the nodes (dyn_optimize_def.nodes) */
      e[o->im[j]] = dyn_opt_node_excitation(o, c->pulse + o->nodes * j, t);
      continue;
    }
    const double *p = c->pulse + 3 * j;
    e[o->im[j]] = (t >= p[0] && t < p[1]) ? p[2] : 0.0;
  }
  return 0;
}

dyn_status dyn_optimizer_evaluate(const dyn_optimizer *o, const double *x, int nx,
                                  int accuracy_final, dyn_optimize_eval *out,
                                  double *rms_coord_deg, int ncoord, dyn_error *err) {
  dyn_error_clear(err);
  if (o && rms_coord_deg && ncoord != o->ncoord) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "expected ncoord = %d compared coordinates, found %d", o->ncoord, ncoord);
  }
  return dyn_opt_evaluate_resid(o, x, nx, accuracy_final, o ? o->nrow : 0, NULL, rms_coord_deg,
                                out, err);
}

dyn_status dyn_opt_evaluate_rows(const dyn_optimizer *o, const double *x, int nx,
                                 int accuracy_final, int nrow_max, dyn_optimize_eval *out,
                                 dyn_error *err) {
  return dyn_opt_evaluate_resid(o, x, nx, accuracy_final, nrow_max, NULL, NULL, out, err);
}

dyn_status dyn_opt_evaluate_resid(const dyn_optimizer *o, const double *x, int nx,
                                  int accuracy_final, int nrow_max, double *resid,
                                  double *rms_coord, dyn_optimize_eval *out, dyn_error *err) {
  dyn_error_clear(err);
  if (!o || !x || !out) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "NULL argument");
  if (nx != dyn_opt_nx(o)) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "expected nx = %d * %d optimized muscles = %d, found %d", o->nper,
                         o->nopt, dyn_opt_nx(o), nx);
  }
  for (int i = 0; i < nx; i++) {
    if (!isfinite(x[i])) {
      return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "x[%d] is not finite", i);
    }
  }
  memset(out, 0, sizeof *out);
  exc_ctx ctx;
  ctx.o = o;
  /* one block: the clipped pulses (nx), then the squared errors per coordinate (ncoord) */
  double *scratch = calloc((size_t)nx + (size_t)o->ncoord, sizeof(double));
  if (!scratch) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  ctx.pulse = scratch;
  double *sq = scratch + nx;
  double T = o->t1_s - o->t0_s, E = 0;
  for (int j = 0; j < o->nopt && o->nodes; j++) {
    /* E = integral of e^2 over the span / T; e linear on each of the N - 1 intervals */
    double *v = ctx.pulse + o->nodes * j;
    for (int k = 0; k < o->nodes; k++) v[k] = clip(x[o->nodes * j + k], 0, 1);
    for (int k = 0; k + 1 < o->nodes; k++) {
      E += (v[k] * v[k] + v[k] * v[k + 1] + v[k + 1] * v[k + 1]) / (3.0 * (o->nodes - 1));
    }
  }
  for (int j = 0; j < o->nopt && !o->nodes; j++) {
    double on = clip(x[3 * j], o->t0_s, o->t1_s), off = clip(x[3 * j + 1], o->t0_s, o->t1_s);
    double lev = clip(x[3 * j + 2], 0, 1);
    ctx.pulse[3 * j] = on;
    ctx.pulse[3 * j + 1] = off;
    ctx.pulse[3 * j + 2] = lev;
    if (off > on) E += lev * lev * (off - on) / T;
  }
  out->effort = E;

  dyn_sim_def sd = dyn_sim_def_default();
  sd.integrator = (dyn_integrator)o->integrator;
  /* 2 = the polish's tolerance (internal): see polish_tolerance in dynsim_optimize.h */
  sd.accuracy = accuracy_final == 2 ? o->tol_polish : accuracy_final ? o->tol_final : o->tol_search;
  /* as run_forward.c: the reporting interval bounds the internal step */
  sd.max_step_s = o->step_s;
  sd.q0 = o->q0;
  sd.u0 = o->u0;
  sd.a0 = o->a0;
  sd.t0_s = o->t0_s;
  sd.muscles = 1;
  sd.excitation = excitation;
  sd.user_data = &ctx;
  sd.equilibrium = o->equilibrium;
  double *q = calloc((size_t)o->nq + 1, sizeof *q), *u = calloc((size_t)o->nq + 1, sizeof *u);
  /* every jump of the excitations: the integrator stops exactly at each, so the objective is
     as smooth in the pulse times as the integrator accuracy allows (issue 18 part 1) */
  double *jump = malloc(sizeof(double) * ((size_t)o->nbase_jump + 2 * (size_t)o->nopt + 1));
  if (!q || !u || !jump) {
    free(q);
    free(u);
    free(jump);
    free(scratch);
    return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  }
  int njump = o->nbase_jump;
  if (njump) memcpy(jump, o->base_jump, sizeof(double) * (size_t)njump);
  for (int j = 0; j < o->nopt && !o->nodes; j++) { /* node curves are continuous */
    const double *p = ctx.pulse + 3 * j;
    if (p[1] > p[0] && p[2] != 0) {
      jump[njump++] = p[0];
      jump[njump++] = p[1];
    }
  }
  sd.discontinuity_s = jump;
  sd.ndiscontinuity = njump;
  dyn_sim *s = dyn_sim_create(o->m, &sd, NULL);
  free(jump); /* copied by dyn_sim_create */
  int failed = s == NULL;
  if (s && o->lm0 && dyn_run_set_fiber_inits(s, o->lm0, o->nm) != DYN_OK) failed = 1;

  /* walk the target rows; sums in row order (bitwise reproducible) */
  double squ = 0;
  int nrow = 0;
  out->t_reached_s = o->t0_s;
  out->peak_time_s = o->t0_s;
  const int nr = nrow_max < o->nrow ? nrow_max : o->nrow;
  for (int r = 0; r < nr && !failed; r++) {
    double dt = o->t[r] - dyn_sim_time_s(s);
    if (dt > 1e-12 && dyn_sim_step(s, dt) != DYN_OK) {
      failed = 1;
      break;
    }
    dyn_sim_get_q(s, q, o->nq);
    dyn_sim_get_u(s, u, o->nq);
    for (int c = 0; c < o->ncoord; c++) {
      int iq = o->iq[c];
      double eq = q[iq] * o->user_per_si[iq] - o->qt[(size_t)r * o->ncoord + c];
      double eu = u[iq] * o->user_per_si[iq] - o->ut[(size_t)r * o->ncoord + c];
      if (!isfinite(eq) || !isfinite(eu)) {
        failed = 1;
        break;
      }
      sq[c] += eq * eq;
      squ += eu * eu;
      if (resid) resid[(size_t)r * o->ncoord + c] = eq;
      if (fabs(eq) > out->peak_deg) {
        out->peak_deg = fabs(eq);
        out->peak_time_s = o->t[r];
        out->peak_coord = c;
      }
    }
    if (failed) break;
    nrow++;
    out->t_reached_s = o->t[r];
  }
  dyn_sim_destroy(s);
  free(q);
  free(u);
  double sum = 0;
  for (int c = 0; c < o->ncoord; c++) {
    if (rms_coord) rms_coord[c] = nrow ? sqrt(sq[c] / nrow) : 0;
    sum += sq[c];
  }
  free(scratch);
  out->rms_deg = nrow ? sqrt(sum / ((double)nrow * o->ncoord)) : 0;
  out->rms_vel_deg_s = nrow ? sqrt(squ / ((double)nrow * o->ncoord)) : 0;
  out->failed = failed;
  if (failed) {
    double Th = o->t[nr - 1] - o->t0_s;
    double frac = Th > 0 ? (out->t_reached_s - o->t0_s) / Th : 0;
    out->objective = o->def.failure_penalty_deg * (2.0 - frac);
  } else {
    out->objective = out->rms_deg + o->def.weight_vel * out->rms_vel_deg_s + o->def.effort * E;
  }
  return DYN_OK;
}
