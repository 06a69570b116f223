/* scene.c -- the playback scene of dyn_model_view_motion as primitives in ground (scene.h):
 * arithmetic on segment poses, muscle paths and wrap frames; no Simbody. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "model/scene.h"

static const double kPi = 3.14159265358979323846;
static const double kBone[3] = {0.45, 0.42, 0.38}, kJoint[3] = {0.2, 0.2, 0.2};
static const double kMuscle[3] = {0.65, 0.12, 0.12}, kWrap[3] = {0.25, 0.45, 0.75};

void dyn_scene_value_colour(double v, double rgb[3]) {
  rgb[0] = 0.10 + 0.85 * v;
  rgb[1] = 0.10 + 0.15 * (1 - fabs(2 * v - 1));
  rgb[2] = 0.90 - 0.80 * v;
}

dyn_status dyn_scene_init(dyn_scene *sc, const dyn_model *m) {
  memset(sc, 0, sizeof *sc);
  sc->m = m;
  const dyn_mmodel *mm = &m->mm;
  const int ns = mm->nseg;
  sc->nseg = ns;
  sc->maxp = 1;
  for (int im = 0; im < mm->nmuscle; im++) {
    const dyn_muscle_info *mi = &mm->muscle[im].info;
    if (mi->npoint + 2 * mi->nwrap > sc->maxp) sc->maxp = mi->npoint + 2 * mi->nwrap;
  }
  sc->parent = malloc(sizeof(int) * (size_t)(ns + 1));
  sc->has_child = calloc((size_t)ns + 1, sizeof(int));
  sc->pos = calloc(3 * (size_t)ns + 1, sizeof(double));
  sc->rot = calloc(9 * (size_t)ns + 1, sizeof(double));
  sc->pts = calloc(3 * (size_t)sc->maxp, sizeof(double));
  if (!sc->parent || !sc->has_child || !sc->pos || !sc->rot || !sc->pts) {
    dyn_scene_free(sc);
    return DYN_ERR_NOMEM;
  }
  for (int s = 0; s < ns; s++) {
    const int pj = mm->seg[s].parent_joint;
    sc->parent[s] = pj >= 0 ? mm->joint[pj].parent : -1;
  }
  /* the file's masses (dyn_model_get_segment_info), not the lumped ones */
  for (int s = 0; s < ns; s++) {
    if (sc->parent[s] >= 0 && m->jnt.segments[s].mass_kg > 0) sc->has_child[sc->parent[s]] = 1;
  }
  return DYN_OK;
}

void dyn_scene_free(dyn_scene *sc) {
  free(sc->parent);
  free(sc->has_child);
  free(sc->pos);
  free(sc->rot);
  free(sc->pts);
  free(sc->prim);
  memset(sc, 0, sizeof *sc);
}

void dyn_scene_clear(dyn_scene *sc) { sc->nprim = 0; }

static dyn_scene_prim *add(dyn_scene *sc, int sphere, const double *a, const double *b,
                           double size, const double rgb[3]) {
  if (sc->nprim == sc->cap) {
    const int cap = sc->cap ? 2 * sc->cap : 64;
    dyn_scene_prim *p = realloc(sc->prim, sizeof *p * (size_t)cap);
    if (!p) return NULL;
    sc->prim = p;
    sc->cap = cap;
  }
  dyn_scene_prim *p = &sc->prim[sc->nprim++];
  p->sphere = sphere;
  for (int i = 0; i < 3; i++) {
    p->a[i] = a[i];
    p->b[i] = b ? b[i] : a[i];
    p->rgb[i] = rgb[i];
  }
  p->size = size;
  return p;
}

dyn_status dyn_scene_add_bones(dyn_scene *sc) {
  const dyn_jnt_segment *js = sc->m->jnt.segments;
  for (int s = 0; s < sc->nseg; s++) {
    if (sc->parent[s] < 0 || js[s].mass_kg <= 0 || sc->has_child[s]) continue;
    const double *R = &sc->rot[9 * s], *c = js[s].com_m, *o = &sc->pos[3 * s];
    double e[3];
    for (int i = 0; i < 3; i++) {
      e[i] = o[i] + 2 * (R[3 * i] * c[0] + R[3 * i + 1] * c[1] + R[3 * i + 2] * c[2]);
    }
    if (!add(sc, 0, o, e, 8, kBone)) return DYN_ERR_NOMEM;
  }
  for (int c = 0; c < sc->nseg; c++) {
    const int p = sc->parent[c];
    if (p < 0 || js[c].mass_kg <= 0) continue;
    if (!add(sc, 1, &sc->pos[3 * c], NULL, 0.015, kJoint)) return DYN_ERR_NOMEM;
    if (js[p].mass_kg > 0 && !add(sc, 0, &sc->pos[3 * p], &sc->pos[3 * c], 8, kBone)) {
      return DYN_ERR_NOMEM;
    }
  }
  return DYN_OK;
}

dyn_status dyn_scene_add_path(dyn_scene *sc, int np, const double *value) {
  double rgb[3] = {kMuscle[0], kMuscle[1], kMuscle[2]};
  if (value) dyn_scene_value_colour(*value, rgb);
  for (int i = 0; i + 1 < np; i++) {
    if (!add(sc, 0, &sc->pts[3 * i], &sc->pts[3 * i + 3], 3, rgb)) return DYN_ERR_NOMEM;
  }
  return DYN_OK;
}

/* the curve c(t) = o + a cos t + b sin t, 0 <= t <= span, in the wrap frame of w, as 48 lines
 * in ground */
static dyn_status curve(dyn_scene *sc, const dyn_mwrap *w, const double o[3], const double a[3],
                        const double b[3], double span) {
  const double *R = &sc->rot[9 * w->segment], *org = &sc->pos[3 * w->segment];
  double prev[3] = {0, 0, 0};  /* set at k = 0 (gcc -O3 cannot see it) */
  for (int k = 0; k <= 48; k++) {
    const double t = span * k / 48.0;
    double pw[3], ps[3], g[3];
    for (int i = 0; i < 3; i++) pw[i] = o[i] + a[i] * cos(t) + b[i] * sin(t);
    const double *RW = w->X_SW.R;
    for (int i = 0; i < 3; i++) {
      ps[i] = w->X_SW.p[i] + RW[3 * i] * pw[0] + RW[3 * i + 1] * pw[1] + RW[3 * i + 2] * pw[2];
    }
    for (int i = 0; i < 3; i++) {
      g[i] = org[i] + R[3 * i] * ps[0] + R[3 * i + 1] * ps[1] + R[3 * i + 2] * ps[2];
    }
    if (k && !add(sc, 0, prev, g, 1, kWrap)) return DYN_ERR_NOMEM;
    memcpy(prev, g, sizeof prev);
  }
  return DYN_OK;
}

/* the outline curves of one wrap object: three great ellipses of a sphere or ellipsoid; a
 * cylinder's end circles (one radius from the centre: the model keeps no height) and four
 * generators; a torus's inner and outer equators and four tube circles */
static dyn_status outline(dyn_scene *sc, const dyn_mwrap *w) {
  const double r0 = w->radius[0], r1 = w->radius[1], z0[3] = {0, 0, 0};
  dyn_status st = DYN_OK;
  if (w->type == DYN_WRAPOBJ_SPHERE || w->type == DYN_WRAPOBJ_ELLIPSOID) {
    const int sph = w->type == DYN_WRAPOBJ_SPHERE;
    const double ex[3] = {r0, 0, 0}, ey[3] = {0, sph ? r0 : r1, 0};
    const double ez[3] = {0, 0, sph ? r0 : w->radius[2]};
    st = curve(sc, w, z0, ex, ey, 2 * kPi);
    if (!st) st = curve(sc, w, z0, ey, ez, 2 * kPi);
    if (!st) st = curve(sc, w, z0, ez, ex, 2 * kPi);
  } else if (w->type == DYN_WRAPOBJ_CYLINDER) {
    const double ex[3] = {r0, 0, 0}, ey[3] = {0, r0, 0}, down[3] = {0, 0, -r0};
    for (int e = -1; !st && e <= 1; e += 2) {
      const double o[3] = {0, 0, e * r0};
      st = curve(sc, w, o, ex, ey, 2 * kPi);
    }
    for (int k = 0; !st && k < 4; k++) {
      const double o[3] = {r0 * cos(k * kPi / 2), r0 * sin(k * kPi / 2), 0};
      st = curve(sc, w, o, down, z0, kPi);
    }
  } else if (w->type == DYN_WRAPOBJ_TORUS) {
    for (int e = -1; !st && e <= 1; e += 2) {
      const double a[3] = {r1 + e * r0, 0, 0}, b[3] = {0, r1 + e * r0, 0};
      st = curve(sc, w, z0, a, b, 2 * kPi);
    }
    for (int k = 0; !st && k < 4; k++) {
      const double c = cos(k * kPi / 2), sn = sin(k * kPi / 2);
      const double o[3] = {r1 * c, r1 * sn, 0}, a[3] = {r0 * c, r0 * sn, 0}, b[3] = {0, 0, r0};
      st = curve(sc, w, o, a, b, 2 * kPi);
    }
  }
  return st;
}

dyn_status dyn_scene_add_wraps(dyn_scene *sc) {
  const dyn_mmodel *mm = &sc->m->mm;
  for (int i = 0; i < mm->nwrap; i++) {
    const dyn_mwrap *w = &mm->wrap[i];
    if (w->segment < 0 || w->segment >= sc->nseg) continue;
    dyn_status st = outline(sc, w);
    if (st != DYN_OK) return st;
  }
  return DYN_OK;
}

dyn_status dyn_scene_frame(dyn_scene *sc, const double *q, const double *value) {
  const dyn_model *m = sc->m;
  const int nq = dyn_model_nq(m);
  dyn_scene_clear(sc);
  dyn_status st = dyn_model_calc_segment_poses(m, q, nq, sc->pos, sc->rot, sc->nseg, NULL);
  if (st == DYN_OK) st = dyn_scene_add_bones(sc);
  for (int im = 0; st == DYN_OK && im < dyn_model_nmuscle(m); im++) {
    int np = 0;
    if (dyn_model_calc_muscle_path(m, q, nq, im, sc->pts, sc->maxp, &np, NULL) != DYN_OK) {
      continue;
    }
    st = dyn_scene_add_path(sc, np, value ? value + im : NULL);
  }
  return st == DYN_OK ? dyn_scene_add_wraps(sc) : st;
}

dyn_status dyn_scene_check_view(const dyn_model *m, int nframe, const double *t_s,
                                const double *q, int nq, const double *muscle_value,
                                int nmuscle, double slowdown, int loops, const char *display,
                                dyn_error *err) {
  if (!m || nframe < 1 || !t_s || !q || nq != dyn_model_nq(m) ||
      (muscle_value && nmuscle != dyn_model_nmuscle(m)) || !(slowdown > 0) || loops < 1) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "dyn_model_view_motion: bad argument (nq %d, model %d)", nq,
                         m ? dyn_model_nq(m) : -1);
  }
  if (!display || !*display) {
    return dyn_error_set(err, DYN_ERR_UNSUPPORTED, NULL, 0, "no display (DISPLAY is not set): "
                         "the Simbody visualizer needs an X server");
  }
  return DYN_OK;
}
