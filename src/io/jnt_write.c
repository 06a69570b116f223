/* jnt_write.c -- write a dyn_jnt_file as a SIMM joint file that dyn_jnt_read reads back equal
 * (F5). Dialect written: the 2005 one (docs/formats.md#dialects): `name`, `gravity`, `muscle_file`,
 * then segments, joints, gencoords, functions (typed begin keywords: beginnaturalcubicspline,
 * beginlinearfunction, beginstepfunction, begingcvspline), wrap objects. Numbers are printed
 * with the fewest digits that read back exactly (%.15g or %.17g); pair numbers never use an
 * exponent (docs/formats.md#numbers). SI values are converted back to file units (degrees for
 * rotation constants, ranges and defaults of rotational gencoords, wrap rotations); function knots
 * are written unchanged. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/io_internal.h"

#define DEG_PER_RAD (180.0 / 3.14159265358979323846)

static const char *num(char *buf, double v) {
  dyn_fmt_double(buf, 40, v);
  return buf;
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

/* write one function block; `name` is e.g. "f5" (jnt) or "" (msl curve blocks) */
static void write_pairs(FILE *fp, const dyn_function *f) {
  char xb[DYN_FMT_FIXED_SIZE], yb[DYN_FMT_FIXED_SIZE];
  for (int i = 0; i < f->n; i++) {
    dyn_fmt_fixed(xb, sizeof xb, f->x[i]);
    dyn_fmt_fixed(yb, sizeof yb, f->y[i]);
    fprintf(fp, "(%s, %s)\n", xb, yb);
  }
}

static const char *gravity_word(const double g[3]) {
  static const char *const w[3][2] = {{"X", "-X"}, {"Y", "-Y"}, {"Z", "-Z"}};
  if (g[0] == 0 && g[1] == 0 && g[2] == 0) return "zero";
  for (int a = 0; a < 3; a++) {
    int b = (a + 1) % 3, c = (a + 2) % 3;
    if (g[b] == 0 && g[c] == 0 && fabs(fabs(g[a]) - 9.80665) <= 1e-12) return w[a][g[a] < 0];
  }
  return NULL;
}

static dyn_status check(const dyn_jnt_file *j, const char *path, dyn_error *err) {
  if (!gravity_word(j->gravity)) {
    return dyn_error_set(err, DYN_ERR_VALUE, path, 0,
                         "gravity (%g, %g, %g) is not along an axis with magnitude 9.80665; the "
                         "SIMM gravity keyword cannot express it", j->gravity[0], j->gravity[1],
                         j->gravity[2]);
  }
  for (int i = 0; i < j->nsegment; i++) {
    if (!j->segments[i].name || !j->segments[i].name[0]) {
      return dyn_error_set(err, DYN_ERR_VALUE, path, 0, "segment %d has no name", i);
    }
  }
  for (int i = 0; i < j->nfunction; i++) {
    if (j->functions[i].id < 0 || j->functions[i].n < 1) {
      return dyn_error_set(err, DYN_ERR_VALUE, path, 0,
                           "function %d has no f<N> number or no points", i);
    }
  }
  for (int i = 0; i < j->njoint; i++) {
    const dyn_jnt_joint *jt = &j->joints[i];
    if (jt->parent < 0 || jt->parent >= j->nsegment || jt->child < 0 ||
        jt->child >= j->nsegment) {
      return dyn_error_set(err, DYN_ERR_VALUE, path, 0, "joint '%s': bad segment index",
                           jt->name ? jt->name : "?");
    }
    for (int k = 0; k < 6; k++) {
      const dyn_jnt_dof *d = &jt->dof[k];
      if (d->kind == DYN_DOF_FUNCTION &&
          (d->function < 0 || d->function >= j->nfunction || d->gencoord < 0 ||
           d->gencoord >= j->ngencoord)) {
        return dyn_error_set(err, DYN_ERR_VALUE, path, 0,
                             "joint '%s': DOF %d has a bad function or gencoord index",
                             jt->name ? jt->name : "?", k);
      }
    }
  }
  for (int i = 0; i < j->ngencoord; i++) {
    const dyn_jnt_gencoord *g = &j->gencoords[i];
    int fr[3] = {g->restraint, g->min_restraint, g->max_restraint};
    for (int k = 0; k < 3; k++) {
      if (fr[k] >= j->nfunction) {
        return dyn_error_set(err, DYN_ERR_VALUE, path, 0, "gencoord '%s': bad restraint index",
                             g->name ? g->name : "?");
      }
    }
    if (!(g->user_per_si != 0 && isfinite(g->user_per_si))) {
      return dyn_error_set(err, DYN_ERR_VALUE, path, 0, "gencoord '%s': user_per_si is zero",
                           g->name ? g->name : "?");
    }
  }
  for (int i = 0; i < j->nwrap; i++) {
    if (j->wraps[i].segment < 0 || j->wraps[i].segment >= j->nsegment) {
      return dyn_error_set(err, DYN_ERR_VALUE, path, 0, "wrap object %d: bad segment index", i);
    }
  }
  return DYN_OK;
}

dyn_status dyn_jnt_write(const char *path, const dyn_jnt_file *j, dyn_error *err) {
  if (!path || !j) return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "NULL argument");
  dyn_status rc = check(j, path, err);
  if (rc != DYN_OK) return rc;
  dyn_atomic_file af;
  rc = dyn_atomic_open(&af, path, err);
  if (rc != DYN_OK) return rc;
  FILE *fp = af.fp;
  char a[40], b[40], c[40];
  static const char *const dof_names[6] = {"tx", "ty", "tz", "r1", "r2", "r3"};
  static const char *const order_names[4] = {"t", "r1", "r2", "r3"};

  fprintf(fp, "/* written by dynsim %s */\n", DYN_VERSION_STRING);
  if (j->name) fprintf(fp, "name %s\n", j->name);
  fprintf(fp, "gravity %s\n", gravity_word(j->gravity));
  if (j->muscle_file) fprintf(fp, "muscle_file %s\n", j->muscle_file);

  for (int i = 0; i < j->nsegment; i++) {
    const dyn_jnt_segment *s = &j->segments[i];
    fprintf(fp, "\nbeginsegment %s\n", s->name);
    fprintf(fp, "mass %s\n", num(a, s->mass_kg));
    fprintf(fp, "masscenter %s %s %s\n", num(a, s->com_m[0]), num(b, s->com_m[1]),
            num(c, s->com_m[2]));
    fprintf(fp, "inertia");
    for (int k = 0; k < 9; k++) fprintf(fp, " %s", num(a, s->inertia[k]));
    fprintf(fp, "\nendsegment\n");
  }

  for (int i = 0; i < j->njoint; i++) {
    const dyn_jnt_joint *jt = &j->joints[i];
    fprintf(fp, "\nbeginjoint %s\n", jt->name);
    fprintf(fp, "segments %s %s\n", j->segments[jt->parent].name, j->segments[jt->child].name);
    fprintf(fp, "order");
    for (int k = 0; k < 4; k++) {
      int o = jt->order[k];
      fprintf(fp, " %s", order_names[o >= 0 && o < 4 ? o : k]);
    }
    fprintf(fp, "\n");
    for (int ax = 0; ax < 3; ax++) {
      fprintf(fp, "axis%d %s %s %s\n", ax + 1, num(a, jt->axis[ax][0]), num(b, jt->axis[ax][1]),
              num(c, jt->axis[ax][2]));
    }
    for (int k = 0; k < 6; k++) {
      const dyn_jnt_dof *d = &jt->dof[k];
      if (d->kind == DYN_DOF_FUNCTION) {
        fprintf(fp, "%s function f%d(%s)\n", dof_names[k], j->functions[d->function].id,
                j->gencoords[d->gencoord].name);
      } else {
        fprintf(fp, "%s constant %s\n", dof_names[k],
                num(a, k >= 3 ? d->value * DEG_PER_RAD : d->value));
      }
    }
    fprintf(fp, "endjoint\n");
  }

  for (int i = 0; i < j->ngencoord; i++) {
    const dyn_jnt_gencoord *g = &j->gencoords[i];
    double lo = g->range[0] * g->user_per_si, hi = g->range[1] * g->user_per_si;
    fprintf(fp, "\nbegingencoord %s\n", g->name);
    fprintf(fp, "range %s %s\n", num(a, fmin(lo, hi)), num(b, fmax(lo, hi)));
    fprintf(fp, "default_value %s\n", num(a, g->default_value * g->user_per_si));
    fprintf(fp, "clamped %s\n", g->clamped ? "yes" : "no");
    fprintf(fp, "locked %s\n", g->locked ? "yes" : "no");
    if (g->wrap) fprintf(fp, "wrap\n");
    if (g->restraint >= 0) fprintf(fp, "restraint f%d\n", j->functions[g->restraint].id);
    if (g->min_restraint >= 0) fprintf(fp, "minrestraint f%d\n", j->functions[g->min_restraint].id);
    if (g->max_restraint >= 0) fprintf(fp, "maxrestraint f%d\n", j->functions[g->max_restraint].id);
    fprintf(fp, "active %s\n", g->restraint_active ? "yes" : "no");
    if (g->pd_stiffness != 0) fprintf(fp, "pd_stiffness %s\n", num(a, g->pd_stiffness));
    fprintf(fp, "endgencoord\n");
  }

  for (int i = 0; i < j->nfunction; i++) {
    const dyn_function *f = &j->functions[i];
    const char *w = kind_word(f->kind);
    fprintf(fp, "\nbegin%s f%d\n", w, f->id);
    if (f->kind == DYN_FUNC_GCV && f->cutoff_hz != 0) fprintf(fp, "cutoff %s\n", num(a, f->cutoff_hz));
    write_pairs(fp, f);
    fprintf(fp, "end%s\n", w);
  }

  for (int i = 0; i < j->nwrap; i++) {
    const dyn_jnt_wrap *w = &j->wraps[i];
    fprintf(fp, "\nbeginwrapobject %s\n", w->name);
    if (w->type) fprintf(fp, "wraptype %s\n", w->type);
    fprintf(fp, "segment %s\n", j->segments[w->segment].name);
    int nr = w->radius[2] != 0 ? 3 : w->radius[1] != 0 ? 2 : 1;
    fprintf(fp, "radius");
    for (int k = 0; k < nr; k++) fprintf(fp, " %s", num(a, w->radius[k]));
    fprintf(fp, "\n");
    if (w->height_m != 0) fprintf(fp, "height %s\n", num(a, w->height_m));
    fprintf(fp, "translation %s %s %s\n", num(a, w->translation_m[0]), num(b, w->translation_m[1]),
            num(c, w->translation_m[2]));
    fprintf(fp, "xyz_body_rotation %s %s %s\n", num(a, w->rotation_rad[0] * DEG_PER_RAD),
            num(b, w->rotation_rad[1] * DEG_PER_RAD), num(c, w->rotation_rad[2] * DEG_PER_RAD));
    if (w->quadrant_axis >= 0 && w->quadrant_axis < 3) {
      fprintf(fp, "quadrant %c%c\n", w->quadrant_sign < 0 ? '-' : '+', "xyz"[w->quadrant_axis]);
    }
    if (!w->active) fprintf(fp, "active no\n");
    if (w->method == DYN_WRAP_MIDPOINT || w->method == DYN_WRAP_AXIAL) {
      fprintf(fp, "wrapmethod %s\n", w->method == DYN_WRAP_MIDPOINT ? "midpoint" : "axial");
    }
    fprintf(fp, "endwrapobject\n");
  }
  return dyn_atomic_commit(&af, err);
}
