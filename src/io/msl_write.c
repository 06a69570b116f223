/* msl_write.c -- write a dyn_msl_file as a SIMM muscle file that dyn_msl_read reads back equal
 * (F5). Dialect written (2005 style): begindynamicparameters, functions with an f<N> number
 * as typed blocks, defaultmuscle with the values it sets, then every muscle with all its
 * (inherited) parameters. Curves equal to the defaultmuscle's (same function) or to the SIMM
 * built-in defaults are omitted so that they are inherited again on reading; other anonymous
 * curves and excitations are written as begin...curve / beginexcitation blocks. Numbers use
 * the fewest digits that read back exactly; pair numbers never use an exponent
 * (docs/formats.md#numbers). Pennation is written in degrees. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/io_internal.h"
#include "io/msl_defaults.h"

#define DEG_PER_RAD (180.0 / 3.14159265358979323846)

static const char *num(char *buf, double v) {
  dyn_fmt_double(buf, 40, v);
  return buf;
}

static void write_pairs(FILE *fp, const dyn_function *f) {
  char xb[DYN_FMT_FIXED_SIZE], yb[DYN_FMT_FIXED_SIZE];
  for (int i = 0; i < f->n; i++) {
    dyn_fmt_fixed(xb, sizeof xb, f->x[i]);
    dyn_fmt_fixed(yb, sizeof yb, f->y[i]);
    fprintf(fp, "(%s, %s)\n", xb, yb);
  }
}

static const char *kind_word(dyn_function_kind k) {
  switch (k) {
    case DYN_FUNC_LINEAR:
      return "linearfunction";
    case DYN_FUNC_STEP:
      return "stepfunction";
    case DYN_FUNC_GCV:
      return "gcvspline";
    default:
      return "naturalcubicspline";
  }
}

static int same_points(const dyn_function *a, const dyn_function *b) {
  if (a->n != b->n || a->kind != b->kind) return 0;
  for (int i = 0; i < a->n; i++) {
    if (a->x[i] != b->x[i] || a->y[i] != b->y[i]) return 0;
  }
  return 1;
}

static const char *const curve_block[4] = {"tendonforcelengthcurve", "activeforcelengthcurve",
                                           "passiveforcelengthcurve", "forcevelocitycurve"};
static const char *const curve_ref[4] = {"tendon_force_length_curve", "active_force_length_curve",
                                         "passive_force_length_curve", "force_velocity_curve"};

static int curve_of(const dyn_msl_muscle *mu, int c) {
  return c == 0 ? mu->tendon_curve : c == 1 ? mu->active_curve : c == 2 ? mu->passive_curve
                                                                      : mu->fv_curve;
}

static void write_curve(FILE *fp, const dyn_msl_file *m, const dyn_msl_muscle *mu,
                        const dyn_msl_muscle *dflt, const dyn_function *builtin, int c) {
  int idx = curve_of(mu, c);
  if (idx < 0 || idx >= m->nfunction) return;
  if (dflt && mu != dflt && curve_of(dflt, c) == idx) return; /* inherited */
  const dyn_function *f = &m->functions[idx];
  if (f->id < 0 && builtin && same_points(f, builtin)) return; /* the SIMM default again */
  if (f->id >= 0) {
    fprintf(fp, "%s f%d\n", curve_ref[c], f->id);
  } else {
    fprintf(fp, "begin%s\n", curve_block[c]);
    write_pairs(fp, f);
    fprintf(fp, "end%s\n", curve_block[c]);
  }
}

static int is_model4_name(const char *s) {
  return !strcmp(s, "timescale") || !strcmp(s, "activation1") || !strcmp(s, "activation2") ||
         !strcmp(s, "damping") || !strcmp(s, "activation");
}

static void write_muscle(FILE *fp, const dyn_msl_file *m, const dyn_msl_muscle *mu,
                         const dyn_msl_muscle *dflt, const dyn_function *builtin) {
  char a[40], b[40];
  char xb[DYN_FMT_FIXED_SIZE], yb[DYN_FMT_FIXED_SIZE];
  static const char *const fmt_word[4] = {"step_function", "spline_fit", "linear_function",
                                          "gcv_spline"};
  int is_default = mu == dflt;
  fprintf(fp, "\nbeginmuscle %s\n", mu->name);
  if (!is_default || mu->npoint) {
    fprintf(fp, "beginpoints\n");
    for (int i = 0; i < mu->npoint; i++) {
      const dyn_msl_point *p = &mu->points[i];
      for (int k = 0; k < 3; k++) {
        if (p->moving[k] >= 0 && p->moving[k] < m->nfunction && p->moving_gc[k]) {
          fprintf(fp, "f%d(%s) ", m->functions[p->moving[k]].id, p->moving_gc[k]);
        } else {
          fprintf(fp, "%s ", num(a, p->p_m[k]));
        }
      }
      fprintf(fp, "segment %s", p->segment ? p->segment : "?");
      if (p->nrange > 0) {
        fprintf(fp, " ranges %d", p->nrange);
        for (int k = 0; k < p->nrange; k++) {
          dyn_fmt_fixed(xb, sizeof xb, p->ranges[k].lo);
          dyn_fmt_fixed(yb, sizeof yb, p->ranges[k].hi);
          fprintf(fp, " %s (%s, %s)", p->ranges[k].gencoord, xb, yb);
        }
      }
      fprintf(fp, "\n");
    }
    fprintf(fp, "endpoints\n");
  }
  /* numbers: NAN (unset in the defaultmuscle) is not written */
  struct {
    const char *kw;
    double v;
  } nums[] = {{"max_force", mu->max_force_N},
              {"optimal_fiber_length", mu->opt_fiber_length_m},
              {"tendon_slack_length", mu->tendon_slack_length_m},
              {"pennation_angle", mu->pennation_rad * DEG_PER_RAD},
              {"max_contraction_velocity", mu->max_contraction_velocity},
              {"timescale", mu->timescale_s},
              {"activation1", mu->activation1},
              {"activation2", mu->activation2},
              {"damping", mu->damping},
              {"activation", mu->activation}};
  for (size_t i = 0; i < sizeof nums / sizeof nums[0]; i++) {
    if (!isnan(nums[i].v)) fprintf(fp, "%s %s\n", nums[i].kw, num(a, nums[i].v));
  }
  if (mu->model > 0) fprintf(fp, "muscle_model %d\n", mu->model);
  for (int k = 0; k < m->ndynamic; k++) {
    if (mu->dyn_params && !isnan(mu->dyn_params[k]) && !is_model4_name(m->dynamic_params[k])) {
      fprintf(fp, "%s %s\n", m->dynamic_params[k], num(b, mu->dyn_params[k]));
    }
  }
  for (int k = 0; k < 4; k++) write_curve(fp, m, mu, dflt, builtin ? &builtin[k] : NULL, k);
  int ef = mu->excitation_format >= 0 && mu->excitation_format <= 3 ? (int)mu->excitation_format : 0;
  int exc = mu->excitation;
  if (exc >= 0 && exc < m->nfunction) {
    const dyn_function *f = &m->functions[exc];
    const char *ab = mu->excitation_abscissa ? mu->excitation_abscissa : "time";
    fprintf(fp, "excitation_format %s\n", fmt_word[ef]);
    if (f->id >= 0) {
      fprintf(fp, "excitation f%d(%s)\n", f->id, ab);
    } else {
      fprintf(fp, "beginexcitation %s\n", ab);
      write_pairs(fp, f);
      fprintf(fp, "endexcitation\n");
    }
  }
  static const char *const wm[] = {"", " hybrid", " midpoint", " axial"};
  for (int k = 0; k < mu->nwrap; k++) {
    const int im = mu->wrap_method ? mu->wrap_method[k] : 0;
    fprintf(fp, "wrapobject %s%s", mu->wrap_objects[k], wm[im >= 0 && im < 4 ? im : 0]);
    if (mu->wrap_range && mu->wrap_range[2 * k] > 0) {
      fprintf(fp, " range %d %d", mu->wrap_range[2 * k], mu->wrap_range[2 * k + 1]);
    }
    fprintf(fp, "\n");
  }
  if (!mu->output) fprintf(fp, "output no\n");
  fprintf(fp, "endmuscle\n");
}

dyn_status dyn_msl_write(const char *path, const dyn_msl_file *m, dyn_error *err) {
  if (!path || !m) return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "NULL argument");
  for (int i = 0; i < m->nmuscle; i++) {
    if (!m->muscles[i].name || !m->muscles[i].name[0]) {
      return dyn_error_set(err, DYN_ERR_VALUE, path, 0, "muscle %d has no name", i);
    }
  }
  dyn_function builtin[4];
  memset(builtin, 0, sizeof builtin);
  for (int k = 0; k < 4; k++) {
    if (dyn_msl_default_curve((dyn_msl_curve)k, &builtin[k]) != DYN_OK) {
      for (int j = 0; j < k; j++) dyn_function_free(&builtin[j]);
      return dyn_error_set(err, DYN_ERR_NOMEM, path, 0, "out of memory");
    }
  }
  dyn_atomic_file af;
  dyn_status rc = dyn_atomic_open(&af, path, err);
  if (rc != DYN_OK) {
    for (int k = 0; k < 4; k++) dyn_function_free(&builtin[k]);
    return rc;
  }
  FILE *fp = af.fp;
  fprintf(fp, "/* written by dynsim %s */\n", DYN_VERSION_STRING);
  if (m->ndynamic > 0) {
    fprintf(fp, "begindynamicparameters\n");
    for (int k = 0; k < m->ndynamic; k++) fprintf(fp, "%s\n", m->dynamic_params[k]);
    fprintf(fp, "enddynamicparameters\n");
  }
  for (int i = 0; i < m->nfunction; i++) {
    const dyn_function *f = &m->functions[i];
    if (f->id < 0) continue;
    const char *w = kind_word(f->kind);
    fprintf(fp, "\nbegin%s f%d\n", w, f->id);
    if (f->kind == DYN_FUNC_GCV && f->cutoff_hz != 0) {
      char a[40];
      fprintf(fp, "cutoff %s\n", num(a, f->cutoff_hz));
    }
    write_pairs(fp, f);
    fprintf(fp, "end%s\n", w);
  }
  if (m->default_muscle) write_muscle(fp, m, m->default_muscle, m->default_muscle, builtin);
  for (int i = 0; i < m->nmuscle; i++) write_muscle(fp, m, &m->muscles[i], m->default_muscle, builtin);
  for (int k = 0; k < 4; k++) dyn_function_free(&builtin[k]);
  return dyn_atomic_commit(&af, err);
}
