/* anim_render.c -- the model drawn with cairo in the sagittal plane (ground x right =
 * anterior, y up; z, the medio-lateral axis, is dropped), at one fixed scale that fits every
 * frame. Each segment is an outline (the light convex hull of its origin, its children's joint
 * centres and its muscle attachment points) with a bone line from its origin to each child
 * joint centre, or, for a segment without children (the shank + foot), to its most distal
 * attachment; joint centres are circles and the centre of mass of each massive segment is the
 * usual quartered disc. Muscles are polylines through their active path points, coloured
 * blue (0) .. red (1) by activation or by force. Part of the drawing module (draw.h). */
#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "draw.h"

/* ---- scene ----------------------------------------------------------------------------- */

#define MAX_LOCAL 64

struct anim_scene {
  const dyn_model *m;
  int nq, nseg, nmus, w, h;
  double *pos, *rot;      /* (nseg x 3), (nseg x 9) scratch */
  double *pts;            /* (maxpts x 3) scratch */
  int maxpts;
  int *parent_seg;        /* (nseg) segment carrying each segment's joint, -1 for ground */
  int *nlocal;            /* (nseg) attachment points per segment */
  double *local;          /* (nseg x MAX_LOCAL x 3) in the segment frame, m */
  double *com;            /* (nseg x 3) */
  double *mass;           /* (nseg) */
  int ground;
  double scale, xmid, ymid;  /* px per m, and the world point at the image centre */
  const dyn_jnt_file *jnt;   /* Nullable: its wrap objects are drawn */
};

void anim_scene_destroy(anim_scene *sc) {
  if (!sc) return;
  free(sc->pos);
  free(sc->rot);
  free(sc->pts);
  free(sc->parent_seg);
  free(sc->nlocal);
  free(sc->local);
  free(sc->com);
  free(sc->mass);
  free(sc);
}

static void to_ground(const anim_scene *sc, int s, const double *p, double *g) {
  const double *R = sc->rot + 9 * s, *o = sc->pos + 3 * s;
  for (int i = 0; i < 3; i++) g[i] = o[i] + R[3 * i] * p[0] + R[3 * i + 1] * p[1] + R[3 * i + 2] * p[2];
}

static dyn_status poses(anim_scene *sc, const double *q, dyn_error *err) {
  return dyn_model_calc_segment_poses(sc->m, q, sc->nq, sc->pos, sc->rot, sc->nseg, err);
}

/* every point drawn at pose q goes through this (bounding box and drawing alike) */
typedef void (*point_fn)(void *ctx, double x, double y);

static void bbox_point(void *ctx, double x, double y) {
  double *b = ctx;
  if (x < b[0]) b[0] = x;
  if (x > b[1]) b[1] = x;
  if (y < b[2]) b[2] = y;
  if (y > b[3]) b[3] = y;
}

static dyn_status visit_points(anim_scene *sc, const double *q, point_fn fn, void *ctx,
                               dyn_error *err) {
  dyn_status st = poses(sc, q, err);
  if (st != DYN_OK) return st;
  for (int s = 0; s < sc->nseg; s++) {
    if (s == sc->ground) continue;
    fn(ctx, sc->pos[3 * s], sc->pos[3 * s + 1]);
    for (int i = 0; i < sc->nlocal[s]; i++) {
      double g[3];
      to_ground(sc, s, sc->local + 3 * ((size_t)s * MAX_LOCAL + i), g);
      fn(ctx, g[0], g[1]);
    }
  }
  for (int im = 0; im < sc->nmus; im++) {
    int np = 0;
    st = dyn_model_calc_muscle_path(sc->m, q, sc->nq, im, sc->pts, sc->maxpts, &np, err);
    if (st != DYN_OK) return st;
    for (int i = 0; i < np; i++) fn(ctx, sc->pts[3 * i], sc->pts[3 * i + 1]);
  }
  return DYN_OK;
}

anim_scene *anim_scene_create(const dyn_model *m, const dyn_msl_file *msl, int w, int h,
                              const anim_track *const *tracks, int ntrack, dyn_error *err) {
  anim_scene *sc = calloc(1, sizeof *sc);
  if (!sc) return NULL;
  sc->m = m;
  sc->nq = dyn_model_nq(m);
  sc->nseg = dyn_model_nsegment(m);
  sc->nmus = dyn_model_nmuscle(m);
  sc->w = w;
  sc->h = h;
  sc->maxpts = 1;
  for (int im = 0; im < sc->nmus; im++) {
    dyn_muscle_info mi;
    if (dyn_model_get_muscle_info(m, im, &mi) == DYN_OK && mi.npoint + 2 * mi.nwrap > sc->maxpts) {
      sc->maxpts = mi.npoint + 2 * mi.nwrap;  /* tangent points of wrap objects */
    }
  }
  size_t ns = (size_t)sc->nseg;
  sc->pos = calloc(ns * 3 + 3, sizeof(double));
  sc->rot = calloc(ns * 9 + 9, sizeof(double));
  sc->pts = calloc((size_t)sc->maxpts * 3, sizeof(double));
  sc->parent_seg = calloc(ns + 1, sizeof(int));
  sc->nlocal = calloc(ns + 1, sizeof(int));
  sc->local = calloc(ns * MAX_LOCAL * 3 + 3, sizeof(double));
  sc->com = calloc(ns * 3 + 3, sizeof(double));
  sc->mass = calloc(ns + 1, sizeof(double));
  if (!sc->pos || !sc->rot || !sc->pts || !sc->parent_seg || !sc->nlocal || !sc->local ||
      !sc->com || !sc->mass) {
    anim_scene_destroy(sc);
    if (err) {
      dyn_error_clear(err);
      err->code = DYN_ERR_NOMEM;
      snprintf(err->message, sizeof err->message, "out of memory");
    }
    return NULL;
  }

  /* tree and inertial facts */
  sc->ground = -1;
  for (int s = 0; s < sc->nseg; s++) {
    dyn_segment_info si;
    dyn_model_get_segment_info(m, s, &si);
    sc->mass[s] = si.mass_kg;
    memcpy(sc->com + 3 * s, si.com_m, sizeof si.com_m);
    sc->parent_seg[s] = -1;
    if (si.parent_joint >= 0) {
      dyn_joint_info ji;
      dyn_model_get_joint_info(m, si.parent_joint, &ji);
      sc->parent_seg[s] = ji.parent;
    } else if (sc->ground < 0) {
      sc->ground = s;
    }
  }

  /* attachment points with constant coordinates, from the muscle file (segment frames, m) */
  for (int im = 0; msl && im < msl->nmuscle; im++) {
    const dyn_msl_muscle *mu = &msl->muscles[im];
    for (int ip = 0; ip < mu->npoint; ip++) {
      const dyn_msl_point *pt = &mu->points[ip];
      int s = pt->segment ? dyn_model_find_segment(m, pt->segment) : -1;
      if (s < 0 || sc->nlocal[s] >= MAX_LOCAL || pt->moving[0] >= 0 || pt->moving[1] >= 0 ||
          pt->moving[2] >= 0) {
        continue;
      }
      double *d = sc->local + 3 * ((size_t)s * MAX_LOCAL + sc->nlocal[s]);
      for (int i = 0; i < 3; i++) d[i] = pt->p_m[i];
      sc->nlocal[s]++;
    }
  }

  /* fixed scale: the bounding box of every frame of every track, 8 % margin */
  double b[4] = {INFINITY, -INFINITY, INFINITY, -INFINITY};
  for (int k = 0; k < ntrack; k++) {
    for (int f = 0; f < tracks[k]->nframe; f++) {
      if (visit_points(sc, tracks[k]->q + (size_t)f * sc->nq, bbox_point, b, err) != DYN_OK) {
        anim_scene_destroy(sc);
        return NULL;
      }
    }
  }
  if (!(b[1] > b[0])) b[0] -= 0.5, b[1] += 0.5;
  if (!(b[3] > b[2])) b[2] -= 0.5, b[3] += 0.5;
  double avail_w = w * 0.84, avail_h = (h - 70) * 0.84;  /* 70 px for the key strip */
  sc->scale = fmin(avail_w / (b[1] - b[0]), avail_h / (b[3] - b[2]));
  sc->xmid = 0.5 * (b[0] + b[1]);
  sc->ymid = 0.5 * (b[2] + b[3]);
  return sc;
}

/* ---- drawing --------------------------------------------------------------------------- */

typedef struct px { double x, y; } px;

static px world_to_px(const anim_scene *sc, double x, double y) {
  px p = {0.5 * sc->w + sc->scale * (x - sc->xmid), 0.5 * (sc->h - 70) - sc->scale * (y - sc->ymid)};
  return p;
}

static double cross(px o, px a, px b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

static int px_less(const void *a, const void *b) {
  const px *p = a, *q = b;
  if (p->x != q->x) return p->x < q->x ? -1 : 1;
  return p->y < q->y ? -1 : p->y > q->y ? 1 : 0;
}

/* convex hull (Andrew's monotone chain) of p (n), written to h; returns its size */
static int hull(px *p, int n, px *h) {
  qsort(p, (size_t)n, sizeof *p, px_less);
  int k = 0;
  for (int i = 0; i < n; i++) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) k--;
    h[k++] = p[i];
  }
  for (int i = n - 2, t = k + 1; i >= 0; i--) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) k--;
    h[k++] = p[i];
  }
  return k > 1 ? k - 1 : k;
}

/* blue (0) .. purple .. red (1) */
static void value_colour(double v, double *rgb) {
  rgb[0] = 0.10 + 0.85 * v;
  rgb[1] = 0.10 + 0.15 * (1 - fabs(2 * v - 1));
  rgb[2] = 0.90 - 0.80 * v;
}

/* distal end of a segment's bone line when it has no child: its farthest attachment */
static int distal_point(const anim_scene *sc, int s, double *g) {
  double best = 0;
  int found = 0;
  for (int i = 0; i < sc->nlocal[s]; i++) {
    const double *p = sc->local + 3 * ((size_t)s * MAX_LOCAL + i);
    double d = p[0] * p[0] + p[1] * p[1];
    if (d > best) {
      best = d;
      to_ground(sc, s, p, g);
      found = 1;
    }
  }
  return found;
}

/* bone lines from each segment origin to its children (or its distal point) */
static void bone_lines(const anim_scene *sc, cairo_t *cr) {
  for (int s = 0; s < sc->nseg; s++) {
    if (s == sc->ground || sc->mass[s] <= 0) continue;
    px o = world_to_px(sc, sc->pos[3 * s], sc->pos[3 * s + 1]);
    int nchild = 0;
    for (int c = 0; c < sc->nseg; c++) {
      if (sc->parent_seg[c] != s || sc->mass[c] <= 0) continue;
      px e = world_to_px(sc, sc->pos[3 * c], sc->pos[3 * c + 1]);
      cairo_move_to(cr, o.x, o.y);
      cairo_line_to(cr, e.x, e.y);
      nchild++;
    }
    double g[3];
    if (nchild == 0 && distal_point(sc, s, g)) {
      px e = world_to_px(sc, g[0], g[1]);
      cairo_move_to(cr, o.x, o.y);
      cairo_line_to(cr, e.x, e.y);
    }
  }
  cairo_stroke(cr);
}

static void outlines(const anim_scene *sc, cairo_t *cr) {
  px pts[MAX_LOCAL + 64], h[MAX_LOCAL + 65];
  for (int s = 0; s < sc->nseg; s++) {
    if (s == sc->ground) continue;
    int n = 0;
    pts[n++] = world_to_px(sc, sc->pos[3 * s], sc->pos[3 * s + 1]);
    for (int c = 0; c < sc->nseg && n < 64; c++) {
      if (sc->parent_seg[c] == s) pts[n++] = world_to_px(sc, sc->pos[3 * c], sc->pos[3 * c + 1]);
    }
    for (int i = 0; i < sc->nlocal[s]; i++) {
      double g[3];
      to_ground(sc, s, sc->local + 3 * ((size_t)s * MAX_LOCAL + i), g);
      pts[n++] = world_to_px(sc, g[0], g[1]);
    }
    int k = hull(pts, n, h);
    if (k < 3) continue;
    cairo_move_to(cr, h[0].x, h[0].y);
    for (int i = 1; i < k; i++) cairo_line_to(cr, h[i].x, h[i].y);
    cairo_close_path(cr);
    cairo_set_source_rgb(cr, 0.95, 0.92, 0.84);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.62, 0.57, 0.47);
    cairo_set_line_width(cr, 1.2);
    cairo_stroke(cr);
  }
}

void anim_scene_set_wraps(anim_scene *sc, const dyn_jnt_file *jnt) { sc->jnt = jnt; }

/* one closed or open curve of a wrap object: c(t) = o + a cos t + b sin t (wrap frame),
 * t over [0, span], drawn in the image plane */
static void wrap_curve(const anim_scene *sc, cairo_t *cr, int s, const dyn_jnt_wrap *w,
                       const double o[3], const double a[3], const double b[3], double span) {
  for (int k = 0; k <= 48; k++) {
    const double t = span * k / 48.0, c = cos(t), sn = sin(t);
    double pw[3], ps[3], g[3];
    for (int i = 0; i < 3; i++) pw[i] = o[i] + a[i] * c + b[i] * sn;
    for (int i = 0; i < 3; i++) {
      ps[i] = w->translation_m[i] + w->R[3 * i] * pw[0] + w->R[3 * i + 1] * pw[1] +
              w->R[3 * i + 2] * pw[2];
    }
    to_ground(sc, s, ps, g);
    px p = world_to_px(sc, g[0], g[1]);
    if (k == 0) cairo_move_to(cr, p.x, p.y);
    else cairo_line_to(cr, p.x, p.y);
  }
  cairo_stroke(cr);
}

/* wrap objects as outlines: three principal sections (sphere, ellipsoid), the end circles and
 * four lines along the height (cylinder), the inner and outer rings and four tube sections
 * (torus) */
static void wrap_outlines(const anim_scene *sc, cairo_t *cr) {
  if (!sc->jnt) return;
  cairo_set_source_rgb(cr, 0.25, 0.45, 0.75);
  cairo_set_line_width(cr, 1.2);
  for (int i = 0; i < sc->jnt->nwrap; i++) {
    const dyn_jnt_wrap *w = &sc->jnt->wraps[i];
    const int s = dyn_model_find_segment(sc->m, sc->jnt->segments[w->segment].name);
    if (s < 0 || !w->type) continue;
    const double z0[3] = {0, 0, 0}, r0 = w->radius[0], r1 = w->radius[1];
    if (!strcmp(w->type, "sphere") || !strcmp(w->type, "ellipsoid")) {
      const int sph = w->type[0] == 's';
      const double rx = r0, ry = sph ? r0 : r1, rz = sph ? r0 : w->radius[2];
      const double ex[3] = {rx, 0, 0}, ey[3] = {0, ry, 0}, ez[3] = {0, 0, rz};
      wrap_curve(sc, cr, s, w, z0, ex, ey, 2 * M_PI);
      wrap_curve(sc, cr, s, w, z0, ey, ez, 2 * M_PI);
      wrap_curve(sc, cr, s, w, z0, ez, ex, 2 * M_PI);
    } else if (!strcmp(w->type, "cylinder")) {
      const double hh = 0.5 * (w->height_m > 0 ? w->height_m : 2 * r0);
      const double ex[3] = {r0, 0, 0}, ey[3] = {0, r0, 0};
      for (int e = -1; e <= 1; e += 2) {
        const double o[3] = {0, 0, e * hh};
        wrap_curve(sc, cr, s, w, o, ex, ey, 2 * M_PI);
      }
      for (int k = 0; k < 4; k++) {
        const double c = cos(k * M_PI / 2), sn = sin(k * M_PI / 2);
        const double o[3] = {r0 * c, r0 * sn, 0}, a[3] = {0, 0, -hh}, b[3] = {0, 0, 0};
        wrap_curve(sc, cr, s, w, o, a, b, M_PI);  /* cos over [0, pi]: -hh .. +hh */
      }
    } else if (!strcmp(w->type, "torus")) {
      const double ri = r0, ro = r1;
      for (int e = -1; e <= 1; e += 2) {
        const double a[3] = {ro + e * ri, 0, 0}, b[3] = {0, ro + e * ri, 0};
        wrap_curve(sc, cr, s, w, z0, a, b, 2 * M_PI);
      }
      for (int k = 0; k < 4; k++) {
        const double c = cos(k * M_PI / 2), sn = sin(k * M_PI / 2);
        const double o[3] = {ro * c, ro * sn, 0}, a[3] = {ri * c, ri * sn, 0}, b[3] = {0, 0, ri};
        wrap_curve(sc, cr, s, w, o, a, b, 2 * M_PI);
      }
    }
  }
}

static void com_symbol(cairo_t *cr, px c, double r) {
  cairo_new_path(cr);
  cairo_arc(cr, c.x, c.y, r, 0, 2 * M_PI);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.2);
  cairo_stroke(cr);
  /* two opposite black quarters */
  for (int q = 0; q < 2; q++) {
    cairo_move_to(cr, c.x, c.y);
    cairo_arc(cr, c.x, c.y, r, q * M_PI, q * M_PI + 0.5 * M_PI);
    cairo_close_path(cr);
    cairo_fill(cr);
  }
}

static void key_strip(const anim_scene *sc, cairo_t *cr, const anim_track *tr,
                      const anim_track *ghost) {
  double y0 = sc->h - 52;
  cairo_set_font_size(cr, 12);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  if (tr->value) {
    /* colour bar */
    double x0 = 16, bw = 160, bh = 12;
    for (int i = 0; i < (int)bw; i++) {
      double rgb[3];
      value_colour(i / (bw - 1), rgb);
      cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
      cairo_rectangle(cr, x0 + i, y0, 1.2, bh);
      cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    char buf[128];
    if (tr->value_is_force) snprintf(buf, sizeof buf, "muscle force  0 .. %.0f N", tr->force_max_N);
    else snprintf(buf, sizeof buf, "muscle activation  0 .. 1");
    cairo_move_to(cr, x0, y0 + bh + 16);
    cairo_show_text(cr, buf);
  }
  if (ghost) {
    double x0 = sc->w * 0.45;
    cairo_set_source_rgb(cr, 0.78, 0.78, 0.78);
    cairo_set_line_width(cr, 8);
    cairo_move_to(cr, x0, y0 + 6);
    cairo_line_to(cr, x0 + 30, y0 + 6);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_move_to(cr, x0 + 38, y0 + 10);
    cairo_show_text(cr, "ghost motion");
  }
  /* scale bar: 10 cm */
  double len = 0.10 * sc->scale, x1 = sc->w - 16, x0 = x1 - len;
  cairo_set_line_width(cr, 2);
  cairo_move_to(cr, x0, y0 + 6);
  cairo_line_to(cr, x1, y0 + 6);
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x0, y0 + 12);
  cairo_move_to(cr, x1, y0);
  cairo_line_to(cr, x1, y0 + 12);
  cairo_stroke(cr);
  cairo_move_to(cr, x0, y0 + 28);
  cairo_show_text(cr, "10 cm");
}

dyn_status anim_scene_draw(anim_scene *sc, cairo_t *cr, const anim_track *tr, int k,
                           const anim_track *ghost, const char *caption, dyn_error *err) {
  double bone_w = fmax(4, 0.022 * sc->scale);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);

  /* ghost: bone lines only, light grey, behind everything */
  if (ghost && ghost->nframe > 0) {
    int kg = k < ghost->nframe ? k : ghost->nframe - 1;
    dyn_status st = poses(sc, ghost->q + (size_t)kg * sc->nq, err);
    if (st != DYN_OK) return st;
    cairo_set_source_rgb(cr, 0.80, 0.80, 0.80);
    cairo_set_line_width(cr, bone_w * 1.6);
    bone_lines(sc, cr);
  }

  const double *q = tr->q + (size_t)k * sc->nq;
  dyn_status st = poses(sc, q, err);
  if (st != DYN_OK) return st;
  outlines(sc, cr);
  wrap_outlines(sc, cr);
  cairo_set_source_rgb(cr, 0.30, 0.28, 0.25);
  cairo_set_line_width(cr, bone_w);
  bone_lines(sc, cr);

  /* muscles */
  cairo_set_line_width(cr, fmax(2.5, 0.008 * sc->scale));
  for (int im = 0; im < sc->nmus; im++) {
    int np = 0;
    st = dyn_model_calc_muscle_path(sc->m, q, sc->nq, im, sc->pts, sc->maxpts, &np, err);
    if (st != DYN_OK) return st;
    if (np < 2) continue;
    double rgb[3] = {0.65, 0.12, 0.12};
    if (tr->value) value_colour(tr->value[(size_t)k * sc->nmus + im], rgb);
    cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
    for (int i = 0; i < np; i++) {
      px p = world_to_px(sc, sc->pts[3 * i], sc->pts[3 * i + 1]);
      if (i == 0) cairo_move_to(cr, p.x, p.y);
      else cairo_line_to(cr, p.x, p.y);
    }
    cairo_stroke(cr);
  }

  /* joint centres and centres of mass */
  for (int s = 0; s < sc->nseg; s++) {
    if (s == sc->ground || sc->mass[s] <= 0) continue;
    px o = world_to_px(sc, sc->pos[3 * s], sc->pos[3 * s + 1]);
    cairo_new_path(cr);
    cairo_arc(cr, o.x, o.y, bone_w * 0.8, 0, 2 * M_PI);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
    cairo_set_line_width(cr, 1.5);
    cairo_stroke(cr);
  }
  for (int s = 0; s < sc->nseg; s++) {
    if (s == sc->ground || sc->mass[s] <= 0) continue;
    double g[3];
    to_ground(sc, s, sc->com + 3 * s, g);
    com_symbol(cr, world_to_px(sc, g[0], g[1]), fmax(4, bone_w * 0.75));
  }

  /* text */
  char buf[64];
  cairo_select_font_face(cr, "Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 15);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  snprintf(buf, sizeof buf, "t = %.3f s", tr->t[k]);
  cairo_move_to(cr, 14, 24);
  cairo_show_text(cr, buf);
  if (caption) {
    cairo_text_extents_t ext;
    cairo_set_font_size(cr, 12);
    cairo_text_extents(cr, caption, &ext);
    cairo_move_to(cr, sc->w - 14 - ext.x_advance, 22);
    cairo_show_text(cr, caption);
  }
  cairo_set_font_size(cr, 11);
  cairo_move_to(cr, 14, 42);
  cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
  cairo_show_text(cr, "sagittal view, anterior to the right");
  key_strip(sc, cr, tr, ghost);
  return DYN_OK;
}
