/* scene_test.c -- src/model/scene.c (the playback scene of dyn_model_view_motion) without
 * Simbody, against the geometry it draws:
 *  1. the kick: a joint sphere at each massive non-ground segment's origin, a bone line from
 *     each massive parent to it, and for the end segment a line to twice its COM offset;
 *  2. every point of every wrap outline lies on its object's surface (sphere, ellipsoid,
 *     cylinder and torus in the wraplimb and wrapring fixtures), checked in the wrap frame;
 *  3. a path polyline coloured blue (value 0) .. red (1), muscle red without a value;
 *  4. dyn_scene_frame over a hand-made engine (hand_engine.h) gives exactly the primitives of
 *     the poses, paths and wraps put in by hand; the view's argument check. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "hand_engine.h"
#include "model/scene.h"
#include "model_fixture.h"

static void poses(fixture *x, dyn_scene *sc, const double *q) {
  dyn_mkin_eval(&x->K, &x->m, q, NULL);
  for (int s = 0; s < x->m.nseg; s++) {
    memcpy(sc->pos + 3 * s, x->K.X_G[s].p, 3 * sizeof(double));
    memcpy(sc->rot + 9 * s, x->K.X_G[s].R, 9 * sizeof(double));
  }
}

static double dist(const double *a, const double *b) {
  return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
              (a[2] - b[2]) * (a[2] - b[2]));
}

static void bones(void) {
  fixture x;
  if (!load(&x, "models/kick/kick.jnt", "data/kick_nominal.msl")) return;
  struct dyn_model md = fixture_handle(&x);
  dyn_scene sc;
  CHECK_STATUS(dyn_scene_init(&sc, &md), DYN_OK);
  const double q[2] = {0.5, 1.2};
  poses(&x, &sc, q);
  CHECK_STATUS(dyn_scene_add_bones(&sc), DYN_OK);
  int spheres = 0, lines = 0, massive = 0, links = 0;
  for (int s = 0; s < x.m.nseg; s++) {
    const int pj = x.m.seg[s].parent_joint;
    if (pj < 0 || x.j.segments[s].mass_kg <= 0) continue;
    massive++;
    if (x.j.segments[x.m.joint[pj].parent].mass_kg > 0) links++;
  }
  for (int i = 0; i < sc.nprim; i++) sc.prim[i].sphere ? spheres++ : lines++;
  CHECK(massive >= 2);
  CHECK(spheres == massive);
  /* the parent-child links plus one line per massive segment without massive children */
  int ends = 0;
  for (int s = 0; s < x.m.nseg; s++) {
    if (x.m.seg[s].parent_joint >= 0 && x.j.segments[s].mass_kg > 0 && !sc.has_child[s]) ends++;
  }
  CHECK(ends >= 1 && lines == links + ends);
  /* the first primitives are the end lines: length twice the COM offset (round-off) */
  for (int i = 0; i < ends; i++) {
    int s = -1;
    for (int k = 0; k < x.m.nseg; k++) {
      if (dist(sc.prim[i].a, sc.pos + 3 * k) == 0) s = k;
    }
    CHECK(s >= 0);
    if (s < 0) continue;
    const double *c = x.j.segments[s].com_m, z[3] = {0, 0, 0};
    CHECK_NEAR(dist(sc.prim[i].a, sc.prim[i].b), 2 * dist(c, z), 1e-14, 0);
  }
  dyn_scene_free(&sc);
  unload(&x);
}

/* the implicit surface of wrap object w at wrap-frame point p, in metres (0 on it) */
static double surface(const dyn_mwrap *w, const double p[3]) {
  const double *r = w->radius;
  switch (w->type) {
    case DYN_WRAPOBJ_SPHERE: return sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - r[0];
    case DYN_WRAPOBJ_ELLIPSOID:
      return r[0] * (sqrt(p[0] * p[0] / (r[0] * r[0]) + p[1] * p[1] / (r[1] * r[1]) +
                          p[2] * p[2] / (r[2] * r[2])) - 1);
    case DYN_WRAPOBJ_CYLINDER: return hypot(p[0], p[1]) - r[0];
    case DYN_WRAPOBJ_TORUS: return hypot(hypot(p[0], p[1]) - r[1], p[2]) - r[0];
  }
  return NAN;
}

static void wraps(const char *jnt, const char *msl, int *types) {
  fixture x;
  if (!load(&x, jnt, msl)) return;
  struct dyn_model md = fixture_handle(&x);
  dyn_scene sc;
  CHECK_STATUS(dyn_scene_init(&sc, &md), DYN_OK);
  double q[16] = {0};
  for (int i = 0; i < x.m.nq; i++) q[i] = 0.3 + 0.1 * i;
  poses(&x, &sc, q);
  for (int iw = 0; iw < x.m.nwrap; iw++) {
    const dyn_mwrap *w = &x.m.wrap[iw];
    types[w->type] = 1;
    dyn_scene_clear(&sc);
    /* one object at a time: the scene of a model with only this wrap object */
    dyn_mmodel one = x.m;
    one.wrap = (dyn_mwrap *)w;
    one.nwrap = 1;
    md.mm = one;
    CHECK_STATUS(dyn_scene_add_wraps(&sc), DYN_OK);
    CHECK(sc.nprim >= 3 * 48);
    const double *R = sc.rot + 9 * w->segment, *o = sc.pos + 3 * w->segment;
    for (int i = 0; i < sc.nprim; i++) {
      for (int end = 0; end < 2; end++) {
        const double *g = end ? sc.prim[i].b : sc.prim[i].a;
        double ps[3], pw[3];
        for (int k = 0; k < 3; k++) {  /* R^T (g - o) - p_SW, then R_SW^T */
          ps[k] = R[k] * (g[0] - o[0]) + R[3 + k] * (g[1] - o[1]) + R[6 + k] * (g[2] - o[2]) -
                  w->X_SW.p[k];
        }
        for (int k = 0; k < 3; k++) {
          pw[k] = w->X_SW.R[k] * ps[0] + w->X_SW.R[3 + k] * ps[1] + w->X_SW.R[6 + k] * ps[2];
        }
        /* poses ~1 m composed of a few rotations: round-off 1e-15 m; 1e-12 m */
        CHECK_NEAR(surface(w, pw), 0, 1e-12, 0);
      }
    }
  }
  md.mm = x.m;
  dyn_scene_free(&sc);
  unload(&x);
}

static void path_colour(void) {
  fixture x;
  if (!load(&x, "models/kick/kick.jnt", "data/kick_nominal.msl")) return;
  struct dyn_model md = fixture_handle(&x);
  dyn_scene sc;
  CHECK_STATUS(dyn_scene_init(&sc, &md), DYN_OK);
  CHECK(sc.maxp >= 3);
  for (int i = 0; i < 9; i++) sc.pts[i] = i;
  const double zero = 0, one = 1;
  dyn_scene_add_path(&sc, 3, &zero);
  dyn_scene_add_path(&sc, 3, &one);
  dyn_scene_add_path(&sc, 3, NULL);
  CHECK(sc.nprim == 6);
  CHECK(sc.prim[1].a[0] == 3 && sc.prim[1].b[2] == 8);
  CHECK_NEAR(sc.prim[0].rgb[2], 0.9, 1e-15, 0); /* blue */
  CHECK_NEAR(sc.prim[0].rgb[0], 0.1, 1e-15, 0);
  CHECK_NEAR(sc.prim[2].rgb[0], 0.95, 1e-15, 0); /* red */
  CHECK_NEAR(sc.prim[2].rgb[2], 0.1, 1e-15, 0);
  CHECK(sc.prim[4].rgb[0] == 0.65 && sc.prim[4].rgb[1] == 0.12);
  dyn_scene_free(&sc);
  unload(&x);
}

/* a frame of the wraplimb fixture through the calc functions equals the one built by hand
 * from the C kinematics and paths (the hand engine's poses are those: bit for bit) */
static void frame(void) {
  fixture x;
  if (!load(&x, "tests/model/fixtures/wraplimb.jnt", "tests/model/fixtures/wraplimb.msl")) {
    return;
  }
  struct dyn_model md = fixture_handle(&x);
  md.engine = &hand;
  dyn_scene sc, ref;
  CHECK_STATUS(dyn_scene_init(&sc, &md), DYN_OK);
  CHECK_STATUS(dyn_scene_init(&ref, &md), DYN_OK);
  const int nm = x.m.nmuscle;
  const double q[5] = {0.4, -0.3, 1.1, 0.7, -0.9};
  double value[16];
  CHECK(x.m.nq == 5 && nm >= 2 && nm <= 16);
  for (int im = 0; im < nm && im < 16; im++) value[im] = (double)im / nm;
  CHECK_STATUS(dyn_scene_frame(&sc, q, value), DYN_OK);
  dyn_scene_clear(&ref);
  poses(&x, &ref, q);
  CHECK_STATUS(dyn_scene_add_bones(&ref), DYN_OK);
  for (int im = 0; im < nm; im++) {
    dyn_path_eval(&x.m, &x.K, im, q, &x.pe);
    memcpy(ref.pts, x.pe.pts_G, 3 * (size_t)x.pe.n * sizeof(double));
    CHECK_STATUS(dyn_scene_add_path(&ref, x.pe.n, value + im), DYN_OK);
  }
  CHECK_STATUS(dyn_scene_add_wraps(&ref), DYN_OK);
  CHECK(sc.nprim == ref.nprim && sc.nprim > 0);
  for (int i = 0; i < sc.nprim && i < ref.nprim; i++) {
    CHECK(memcmp(&sc.prim[i], &ref.prim[i], sizeof sc.prim[i]) == 0);
  }
  CHECK(alive == 0);
  /* without an engine there are no poses: the frame fails and holds nothing */
  md.engine = NULL;
  CHECK(dyn_scene_frame(&sc, q, NULL) == DYN_ERR_UNSUPPORTED && sc.nprim == 0);
  md.engine = &hand;
  const double t[2] = {0, 0.1};
  double q2[10] = {0};
  CHECK_STATUS(dyn_scene_check_view(&md, 2, t, q2, 5, value, nm, 1, 1, ":0", NULL), DYN_OK);
  CHECK_STATUS(dyn_scene_check_view(&md, 2, t, q2, 5, value, nm + 1, 1, 1, ":0", NULL),
               DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_scene_check_view(&md, 2, t, q2, 5, NULL, nm + 1, 1, 1, ":0", NULL), DYN_OK);
  CHECK_STATUS(dyn_scene_check_view(&md, 2, t, q2, 4, NULL, 0, 1, 1, ":0", NULL), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_scene_check_view(&md, 0, t, q2, 5, NULL, 0, 1, 1, ":0", NULL), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_scene_check_view(&md, 2, t, q2, 5, NULL, 0, NAN, 1, ":0", NULL),
               DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_scene_check_view(&md, 2, t, q2, 5, NULL, 0, 1, 0, ":0", NULL), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_scene_check_view(NULL, 2, t, q2, 5, NULL, 0, 1, 1, ":0", NULL), DYN_ERR_BAD_ARG);
  /* no X server named: unsupported, after the arguments */
  dyn_error e;
  CHECK_STATUS(dyn_scene_check_view(&md, 2, t, q2, 5, NULL, 0, 1, 1, "", &e), DYN_ERR_UNSUPPORTED);
  CHECK(strstr(e.message, "DISPLAY is not set") != NULL);
  CHECK_STATUS(dyn_scene_check_view(&md, 2, t, q2, 5, NULL, 0, 1, 1, NULL, NULL),
               DYN_ERR_UNSUPPORTED);
  CHECK_STATUS(dyn_scene_check_view(&md, 0, t, q2, 5, NULL, 0, 1, 1, NULL, NULL), DYN_ERR_BAD_ARG);
  dyn_scene_free(&sc);
  dyn_scene_free(&ref);
  unload(&x);
}

int main(void) {
  bones();
  int types[8] = {0};
  wraps("tests/model/fixtures/wraplimb.jnt", "tests/model/fixtures/wraplimb.msl", types);
  wraps("tests/model/fixtures/wrapring.jnt", "tests/model/fixtures/wrapring.msl", types);
  CHECK(types[DYN_WRAPOBJ_SPHERE] && types[DYN_WRAPOBJ_CYLINDER] && types[DYN_WRAPOBJ_TORUS]);
  path_colour();
  frame();
  return check_summary();
}
