/* sensitivity.c -- dyn_sensitivity_run: joint moments of the inverse-dynamics run under
 * perturbed kinematics (c_api/dynsim_sensitivity.h; issue 4, the lab's first objective).
 *
 * Flow: read the params and load the model exactly as dyn_run_params does; read the kinetics
 * file with dyn_kin_load (lowpass off) so that its checks and file:line errors are the run's,
 * and so that pos[i].x / pos[i].y hold the raw samples (file units) and pos[i].kind /
 * cutoff_hz the column's tag. Each evaluation copies the samples, perturbs them, fits them
 * again as make_function in run.c does (GCV spline of docs/model.md#gcv-smoothing, or Butterworth +
 * interpolating cubic, or the column's own step/linear/cubic kind), evaluates q, q', q'' at the
 * data's frames (dyn_kin_eval, docs/formats.md#ktx-prescribed) and calls
 * dyn_model_calc_inverse_dynamics with the run's defaults (gravity and restraints on, muscles
 * off). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "dynsim_sensitivity.h"
#include "tools/tools_internal.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define SENS_MAGIC 0x5e45

dyn_sensitivity_def dyn_sensitivity_def_default(void) {
  dyn_sensitivity_def d;
  memset(&d, 0, sizeof d);
  d.trials = 20;
  d.seed = 1;
  d.internal_magic = SENS_MAGIC;
  return d;
}

static void free_strings(char **s, int n) {
  if (!s) return;
  for (int i = 0; i < n; i++) free(s[i]);
  free(s);
}

void dyn_sensitivity_result_free(dyn_sensitivity_result *r) {
  if (!r) return;
  free_strings(r->q_names, r->nq);
  free_strings(r->labels, r->ncase);
  free(r->q_user_per_si);
  free(r->kind);
  free(r->case_q);
  free(r->value);
  free(r->ntrial);
  free(r->stat);
  memset(r, 0, sizeof *r);
}

/* ------------------------------------------------------------------------------------------ */
/* seeded normal deviates: splitmix64 (Steele, Lea, Flood 2014) + Box-Muller                   */

typedef struct rng {
  unsigned long long s;
  int has_spare;
  double spare;
} rng;

static unsigned long long splitmix64(unsigned long long *s) {
  unsigned long long z = (*s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/* uniform in (0, 1): 53 random bits, never 0 */
static double uniform01(rng *g) {
  return ((double)(splitmix64(&g->s) >> 11) + 0.5) / 9007199254740992.0;
}

/* standard normal: Box-Muller, z0 = sqrt(-2 ln u1) cos(2 pi u2), z1 = ... sin(...) */
static double normal01(rng *g) {
  if (g->has_spare) {
    g->has_spare = 0;
    return g->spare;
  }
  double u1 = uniform01(g), u2 = uniform01(g);
  double rad = sqrt(-2.0 * log(u1));
  g->spare = rad * sin(2 * M_PI * u2);
  g->has_spare = 1;
  return rad * cos(2 * M_PI * u2);
}

/* ------------------------------------------------------------------------------------------ */
/* one evaluation                                                                              */

typedef struct sens_ctx {
  const dyn_model *m;
  const dyn_kin *kin;   /* raw samples (lowpass off) */
  int lowpass;
  int nq;
} sens_ctx;

/* per-evaluation perturbation */
typedef struct perturb {
  double *offset;       /* (nq) file units added to every sample */
  double *sigma;        /* (nq) file units, noise sd; 0 = none */
  rng *g;               /* Nullable unless a sigma is set */
  double cutoff_hz;     /* > 0: override every position column's smoothing */
  double k;             /* time scale */
} perturb;

/* fit f (x, y already set, f->kind = the column's kind) as run.c make_function does */
static dyn_status fit(dyn_function *f, dyn_function_kind kind, double cutoff_hz, int lowpass,
                      dyn_error *err) {
  if (kind == DYN_FUNC_GCV && lowpass) {
    if (cutoff_hz > 0) {
      dyn_status st = dyn_lowpass_butter3(f->y, f->n, f->x[1] - f->x[0], cutoff_hz, err);
      if (st) return st;
    }
    f->kind = DYN_FUNC_NATURAL_CUBIC;
    return dyn_function_prepare(f);
  }
  if (kind == DYN_FUNC_GCV) return dyn_function_fit_gcv(f, cutoff_hz, err);
  f->kind = kind;
  return dyn_function_prepare(f);
}

/* stats (nq) of the torques of one perturbed evaluation */
static dyn_status evaluate(const sens_ctx *c, const perturb *pt, dyn_sens_stat *out,
                           dyn_error *err) {
  const dyn_kin *k0 = c->kin;
  const int nq = c->nq, nf = k0->nframe;
  dyn_function *pos = calloc((size_t)nq, sizeof *pos);
  dyn_function *none = calloc((size_t)nq, sizeof *none); /* vel/acc/torque: absent */
  const double t0 = k0->t0, t1 = t0 + (k0->t1 - t0) / pt->k;
  const double step = (t1 - t0) / (nf - 1);
  const int n = dyn_run_row_count(t0, t1, step);
  double *q = malloc(sizeof(double) * (size_t)n * nq), *u = malloc(sizeof(double) * (size_t)n * nq);
  double *a = malloc(sizeof(double) * (size_t)n * nq);
  double *tau = malloc(sizeof(double) * (size_t)n * nq);
  dyn_status st = DYN_OK;
  if (!pos || !none || !q || !u || !a || !tau) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  for (int i = 0; i < nq; i++) {
    const dyn_function *src = &k0->pos[i];
    dyn_function *f = &pos[i];
    f->id = -1;
    f->n = src->n;
    f->x = malloc(sizeof(double) * (size_t)src->n);
    f->y = malloc(sizeof(double) * (size_t)src->n);
    if (!f->x || !f->y) {
      st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
      goto done;
    }
    /* perturb the samples: x -> t0 + (x - t0) / k, y -> y + offset + sigma N(0, 1) */
    for (int r = 0; r < src->n; r++) {
      f->x[r] = t0 + (src->x[r] - t0) / pt->k;
      f->y[r] = src->y[r] + pt->offset[i];
      if (pt->sigma[i] > 0) f->y[r] += pt->sigma[i] * normal01(pt->g);
    }
    dyn_function_kind kind = src->kind;
    double fc = src->cutoff_hz;
    if (pt->cutoff_hz > 0) {
      kind = DYN_FUNC_GCV;
      fc = pt->cutoff_hz;
    }
    if (kind == DYN_FUNC_GCV && fc > 0) fc *= pt->k; /* same motion, same relative smoothing */
    st = fit(f, kind, fc, c->lowpass, err);
    if (st) goto done;
  }
  /* q, u, udot (SI) at the frames, docs/formats.md#ktx-prescribed, as run_inverse.c does */
  dyn_kin kin = *k0;
  kin.pos = pos;
  kin.vel = kin.acc = kin.torque = none;
  kin.t1 = t1;
  for (int r = 0; r < n; r++) {
    double tr = dyn_run_row_time(t0, t1, step, r, n);
    for (int i = 0; i < nq; i++) {
      dyn_kin_eval(&kin, c->m, i, tr, &q[r * nq + i], &u[r * nq + i], &a[r * nq + i]);
    }
  }
  dyn_inverse_def idef = dyn_inverse_def_default();
  st = dyn_model_calc_inverse_dynamics(c->m, &idef, n, q, u, a, nq, tau, err);
  if (st) goto done;
  for (int i = 0; i < nq; i++) {
    double peak = -1, tp = t0, ss = 0;
    for (int r = 0; r < n; r++) {
      double v = tau[r * nq + i];
      if (fabs(v) > peak) {
        peak = fabs(v);
        tp = dyn_run_row_time(t0, t1, step, r, n);
      }
      ss += v * v;
    }
    memset(&out[i], 0, sizeof out[i]);
    out[i].peak = peak;
    out[i].t_peak_s = tp;
    out[i].rms = sqrt(ss / n);
  }
done:
  if (pos) {
    for (int i = 0; i < nq; i++) dyn_function_free(&pos[i]);
  }
  free(pos);
  free(none);
  free(q);
  free(u);
  free(a);
  free(tau);
  return st;
}

/* ------------------------------------------------------------------------------------------ */

static int find_q(const dyn_model *m, const char *name) {
  return name ? dyn_model_find_q(m, name) : -1;
}

/* the standard sweep of the header (needs the model's gencoords) */
static int standard_cases(const dyn_model *m, dyn_sens_case *out, int max) {
  const double deg = M_PI / 180;
  int n = 0, nq = dyn_model_nq(m);
  for (int i = 0; i < nq && n + 2 <= max; i++) {
    dyn_q_info qi;
    dyn_model_get_q_info(m, i, &qi);
    const double d = qi.rotational ? 2 * deg : 0.002; /* 2 deg, or 2 mm for a slider */
    out[n++] = (dyn_sens_case){DYN_SENS_OFFSET, dyn_model_q_name(m, i), +d};
    out[n++] = (dyn_sens_case){DYN_SENS_OFFSET, dyn_model_q_name(m, i), -d};
  }
  const double sig[2] = {0.5 * deg, 1.0 * deg}, fc[4] = {6, 8, 12, 15}, ks[2] = {0.9, 1.1};
  for (int j = 0; j < 2 && n < max; j++) out[n++] = (dyn_sens_case){DYN_SENS_NOISE, NULL, sig[j]};
  for (int j = 0; j < 4 && n < max; j++) out[n++] = (dyn_sens_case){DYN_SENS_CUTOFF, NULL, fc[j]};
  for (int j = 0; j < 2 && n < max; j++) {
    out[n++] = (dyn_sens_case){DYN_SENS_TIME_SCALE, NULL, ks[j]};
  }
  return n;
}

/* human-readable label in file units */
static char *make_label(const dyn_model *m, const dyn_sens_case *cs, int iq) {
  char buf[256];
  dyn_q_info qi = {0};
  if (iq >= 0) dyn_model_get_q_info(m, iq, &qi);
  const double f = iq >= 0 ? fabs(qi.user_per_si) : 180 / M_PI;
  const char *unit = iq >= 0 && !qi.rotational ? "m" : "deg";
  const char *who = iq >= 0 ? dyn_model_q_name(m, iq) : "all";
  switch (cs->kind) {
    case DYN_SENS_OFFSET:
      snprintf(buf, sizeof buf, "offset %s %+g %s", who, cs->value * f, unit);
      break;
    case DYN_SENS_NOISE:
      snprintf(buf, sizeof buf, "noise %s %g %s", who, cs->value * f, unit);
      break;
    case DYN_SENS_CUTOFF: snprintf(buf, sizeof buf, "cutoff %g Hz", cs->value); break;
    case DYN_SENS_TIME_SCALE: snprintf(buf, sizeof buf, "time x%g", cs->value); break;
    default: snprintf(buf, sizeof buf, "nominal"); break;
  }
  return dyn_strdup(buf);
}

static dyn_status check_case(const dyn_model *m, const dyn_sens_case *cs, int ic, dyn_error *err) {
  const double v = cs->value;
  switch (cs->kind) {
    case DYN_SENS_OFFSET:
    case DYN_SENS_NOISE:
      if (cs->q_name && dyn_model_find_q(m, cs->q_name) < 0) {
        return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                             "sensitivity case %d: unknown gencoord \"%s\"", ic, cs->q_name);
      }
      if (!isfinite(v) || (cs->kind == DYN_SENS_NOISE && !(v > 0))) {
        return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                             "sensitivity case %d: %s must be finite%s, found %g", ic,
                             cs->kind == DYN_SENS_NOISE ? "noise sigma" : "offset",
                             cs->kind == DYN_SENS_NOISE ? " and > 0" : "", v);
      }
      return DYN_OK;
    case DYN_SENS_CUTOFF:
    case DYN_SENS_TIME_SCALE:
      if (!(v > 0) || !isfinite(v)) {
        return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                             "sensitivity case %d: %s must be > 0, found %g", ic,
                             cs->kind == DYN_SENS_CUTOFF ? "cut-off (Hz)" : "time scale", v);
      }
      return DYN_OK;
    case DYN_SENS_NOMINAL: return DYN_OK;
  }
  return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "sensitivity case %d: unknown kind %d", ic,
                       (int)cs->kind);
}

/* mean and sample sd of v[0..n-1] (sd 0 for n = 1) */
static void mean_sd(const double *v, int n, double *mean, double *sd) {
  double s = 0, ss = 0;
  for (int i = 0; i < n; i++) s += v[i];
  *mean = s / n;
  for (int i = 0; i < n; i++) ss += (v[i] - *mean) * (v[i] - *mean);
  *sd = n > 1 ? sqrt(ss / (n - 1)) : 0.0;
}

static dyn_status alloc_result(dyn_sensitivity_result *r, const dyn_model *m, int ncase) {
  const int nq = dyn_model_nq(m);
  r->ncase = ncase;
  r->nq = nq;
  r->q_names = calloc((size_t)nq + 1, sizeof(char *));
  r->q_user_per_si = calloc((size_t)nq + 1, sizeof(double));
  r->kind = calloc((size_t)ncase, sizeof *r->kind);
  r->case_q = calloc((size_t)ncase, sizeof(int));
  r->value = calloc((size_t)ncase, sizeof(double));
  r->ntrial = calloc((size_t)ncase, sizeof(int));
  r->labels = calloc((size_t)ncase, sizeof(char *));
  r->stat = calloc((size_t)ncase * nq + 1, sizeof *r->stat);
  if (!r->q_names || !r->q_user_per_si || !r->kind || !r->case_q || !r->value || !r->ntrial ||
      !r->labels || !r->stat) {
    return DYN_ERR_NOMEM;
  }
  for (int i = 0; i < nq; i++) {
    dyn_q_info qi;
    dyn_model_get_q_info(m, i, &qi);
    r->q_user_per_si[i] = qi.user_per_si;
    if (!(r->q_names[i] = dyn_strdup(dyn_model_q_name(m, i)))) return DYN_ERR_NOMEM;
  }
  return DYN_OK;
}

/* run the cases on the loaded model and kinetics */
static dyn_status run_cases(const sens_ctx *c, const dyn_sensitivity_def *d,
                            const dyn_sens_case *cases, int ncase, dyn_sensitivity_result *r,
                            dyn_error *err) {
  const dyn_model *m = c->m;
  const int nq = c->nq;
  dyn_status st = alloc_result(r, m, ncase + 1);
  if (st) return dyn_error_set(err, st, NULL, 0, "out of memory");
  r->nframe = c->kin->nframe;
  const int maxtrial = d->trials;
  dyn_sens_stat *trial = calloc((size_t)maxtrial * nq, sizeof *trial);
  double *v = calloc((size_t)maxtrial, sizeof(double));
  double *off = calloc((size_t)nq + 1, sizeof *off), *sig = calloc((size_t)nq + 1, sizeof *sig);
  if (!trial || !v || !off || !sig) {
    free(off);
    free(sig);
    free(trial);
    free(v);
    return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  }
  for (int ic = 0; ic <= ncase; ic++) {
    dyn_sens_case cs = ic == 0 ? (dyn_sens_case){DYN_SENS_NOMINAL, NULL, 0} : cases[ic - 1];
    const int iq = find_q(m, cs.q_name);
    r->kind[ic] = cs.kind;
    r->case_q[ic] = iq;
    r->value[ic] = cs.value;
    if (!(r->labels[ic] = make_label(m, &cs, iq))) {
      st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
      break;
    }
    /* the perturbation in file units */
    perturb pt = {off, sig, NULL, 0, 1};
    for (int i = 0; i < nq; i++) {
      const int hit = iq < 0 || iq == i;
      const double f = fabs(r->q_user_per_si[i]);
      off[i] = cs.kind == DYN_SENS_OFFSET && hit ? cs.value * r->q_user_per_si[i] : 0;
      sig[i] = cs.kind == DYN_SENS_NOISE && hit ? cs.value * f : 0;
    }
    if (cs.kind == DYN_SENS_CUTOFF) pt.cutoff_hz = cs.value;
    if (cs.kind == DYN_SENS_TIME_SCALE) pt.k = cs.value;
    /* one stream per case: seed and case index mixed, so the cases do not share deviates */
    rng g = {(unsigned long long)d->seed * 0x9E3779B97F4A7C15ULL + (unsigned long long)ic, 0, 0};
    pt.g = &g;
    const int ntr = cs.kind == DYN_SENS_NOISE ? maxtrial : 1;
    r->ntrial[ic] = ntr;
    for (int t = 0; t < ntr && !st; t++) st = evaluate(c, &pt, trial + (size_t)t * nq, err);
    if (st) break;
    for (int i = 0; i < nq; i++) {
      dyn_sens_stat *o = &r->stat[(size_t)ic * nq + i];
      for (int t = 0; t < ntr; t++) v[t] = trial[t * nq + i].peak;
      mean_sd(v, ntr, &o->peak, &o->peak_sd);
      for (int t = 0; t < ntr; t++) v[t] = trial[t * nq + i].t_peak_s;
      mean_sd(v, ntr, &o->t_peak_s, &o->t_peak_sd_s);
      for (int t = 0; t < ntr; t++) v[t] = trial[t * nq + i].rms;
      mean_sd(v, ntr, &o->rms, &o->rms_sd);
      const dyn_sens_stat *nom = &r->stat[i];
      o->d_peak_pct = nom->peak > 0 ? 100 * (o->peak - nom->peak) / nom->peak : 0;
      o->d_rms_pct = nom->rms > 0 ? 100 * (o->rms - nom->rms) / nom->rms : 0;
    }
  }
  free(off);
  free(sig);
  free(trial);
  free(v);
  return st;
}

dyn_status dyn_sensitivity_run(const char *params_path, const dyn_sensitivity_def *def,
                               dyn_sensitivity_result *res, dyn_error *err) {
  dyn_error local_err; /* err is Nullable; inner calls' codes are read back from it */
  if (!err) err = &local_err;
  dyn_error_clear(err);
  if (!params_path || !res) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "NULL params path or result");
  }
  memset(res, 0, sizeof *res);
  dyn_sensitivity_def d = def ? *def : dyn_sensitivity_def_default();
  if (d.internal_magic != SENS_MAGIC) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "dyn_sensitivity_def not initialised with dyn_sensitivity_def_default()");
  }
  if (d.trials < 1 || d.trials > 100000 || d.ncase < 0 || (d.ncase > 0 && !d.cases)) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "sensitivity: trials must be 1..100000 (found %d) and cases non-NULL "
                         "when ncase > 0", d.trials);
  }
  dyn_params p;
  dyn_status st = dyn_params_read(params_path, &p, err);
  if (st) return st;
  dyn_model *m = NULL;
  dyn_kin kin;
  memset(&kin, 0, sizeof kin);
  dyn_sens_case *std_cases = NULL;
  const char *jnt = d.model_jnt ? d.model_jnt : p.joint_file;
  if (!jnt) {
    st = dyn_error_set(err, DYN_ERR_MISSING, params_path, 0,
                       "the params file names no joint_file and no model was given");
    goto done;
  }
  if (!p.kinetics_file) {
    st = dyn_error_set(err, DYN_ERR_MISSING, params_path, 0,
                       "sensitivity needs an inverse-dynamics params file: its kinetics_file must "
                       "prescribe every gencoord (docs/formats.md#ktx-prescribed)");
    goto done;
  }
  if (p.muscle_file) {
    st = dyn_error_set(err, DYN_ERR_UNSUPPORTED, params_path, p.muscle_file_line,
                       "inverse dynamics with a muscle file is not supported; remove muscle_file "
                       "(the torques are then the net joint moments)");
    goto done;
  }
  m = dyn_model_load(jnt, NULL, err);
  if (!m) {
    st = err && err->code ? err->code : DYN_ERR_MODEL;
    goto done;
  }
  const int nq = dyn_model_nq(m);
  if (nq < 1) { /* every array below is sized from the model: no upper limit */
    st = dyn_error_set(err, DYN_ERR_LIMIT, jnt, 0, "sensitivity needs at least 1 gencoord, found %d",
                       nq);
    goto done;
  }
  st = dyn_kin_load(&kin, p.kinetics_file, m, p.start_time_s, p.end_time_s, 0, err);
  if (st) goto done;
  for (int i = 0; i < nq; i++) {
    const char *qn = dyn_model_q_name(m, i);
    if (!kin.pos[i].x || !dyn_kin_prescribes(&kin, i)) {
      st = dyn_error_set(err, DYN_ERR_UNSUPPORTED, p.kinetics_file, kin.names_line,
                         "sensitivity needs position data for every gencoord; \"%s\" has none "
                         "usable (the run would not be inverse dynamics)", qn);
      goto done;
    }
    if (kin.vel[i].x || kin.acc[i].x) {
      st = dyn_error_set(err, DYN_ERR_UNSUPPORTED, p.kinetics_file, kin.names_line,
                         "gencoord \"%s\" has explicit velocity or acceleration columns: "
                         "sensitivity perturbs positions and re-derives both, so it supports "
                         "position columns only", qn);
      goto done;
    }
  }
  const dyn_sens_case *cases = d.cases;
  int ncase = d.ncase;
  if (ncase == 0) {
    std_cases = calloc((size_t)(2 * nq + 8), sizeof *std_cases);
    if (!std_cases) {
      st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
      goto done;
    }
    ncase = standard_cases(m, std_cases, 2 * nq + 8);
    cases = std_cases;
  }
  for (int ic = 0; ic < ncase; ic++) {
    if ((st = check_case(m, &cases[ic], ic, err)) != DYN_OK) goto done;
  }
  sens_ctx c = {m, &kin, d.lowpass, nq};
  st = run_cases(&c, &d, cases, ncase, res, err);
done:
  if (st) dyn_sensitivity_result_free(res);
  free(std_cases);
  dyn_kin_free(&kin);
  dyn_model_destroy(m);
  dyn_params_free(&p);
  return st;
}

/* ------------------------------------------------------------------------------------------ */

static const char *kind_name(dyn_sens_kind k) {
  switch (k) {
    case DYN_SENS_OFFSET: return "offset";
    case DYN_SENS_NOISE: return "noise";
    case DYN_SENS_CUTOFF: return "cutoff";
    case DYN_SENS_TIME_SCALE: return "time_scale";
    default: return "nominal";
  }
}

dyn_status dyn_sensitivity_write_csv(const char *path, const dyn_sensitivity_result *r,
                                     dyn_error *err) {
  if (!path || !r) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "NULL path or result");
  dyn_atomic_file af;
  dyn_status st = dyn_atomic_open(&af, path, err);
  if (st) return st;
  FILE *fp = af.fp;
  fprintf(fp, "case,kind,perturbed,value,value_unit,trials,gencoord,peak_abs_tau,peak_sd,"
              "t_peak_s,t_peak_sd_s,rms_tau,rms_sd,d_peak_pct,d_rms_pct\n");
  for (int ic = 0; ic < r->ncase; ic++) {
    const int iq = r->case_q[ic];
    double v = r->value[ic];
    const char *unit = "";
    if (r->kind[ic] == DYN_SENS_OFFSET || r->kind[ic] == DYN_SENS_NOISE) {
      /* file units: the perturbed gencoord's, or degrees for "all" (angles) */
      const double f = iq >= 0 ? r->q_user_per_si[iq] : 180 / M_PI;
      v *= r->kind[ic] == DYN_SENS_NOISE ? fabs(f) : f;
      unit = iq >= 0 && fabs(fabs(f) - 1) < 1e-12 ? "m" : "deg";
    } else if (r->kind[ic] == DYN_SENS_CUTOFF) {
      unit = "Hz";
    } else if (r->kind[ic] == DYN_SENS_TIME_SCALE) {
      unit = "factor";
    }
    for (int i = 0; i < r->nq; i++) {
      const dyn_sens_stat *s = &r->stat[(size_t)ic * r->nq + i];
      fprintf(fp, "\"%s\",%s,%s,%.10g,%s,%d,%s,%.10g,%.6g,%.10g,%.6g,%.10g,%.6g,%.6g,%.6g\n",
              r->labels[ic], kind_name(r->kind[ic]),
              iq >= 0 ? r->q_names[iq] : (*unit == 'd' || *unit == 'm') ? "all" : "-", v, unit,
              r->ntrial[ic], r->q_names[i], s->peak, s->peak_sd, s->t_peak_s, s->t_peak_sd_s,
              s->rms, s->rms_sd, s->d_peak_pct, s->d_rms_pct);
    }
  }
  if (ferror(fp)) {
    dyn_atomic_abort(&af);
    return dyn_error_set(err, DYN_ERR_IO, path, 0, "write failed");
  }
  return dyn_atomic_commit(&af, err);
}
