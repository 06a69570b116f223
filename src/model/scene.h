/* scene.h -- the playback scene of dyn_model_view_motion (c_api/shim/view.cpp) as plain
 * primitives in ground: bone lines and joint spheres from segment poses, muscle paths, wrap
 * object outlines (the same curves `dynsim animate` draws, docs/formats.md#wrap-objects), one
 * frame at a time (dyn_scene_frame); the argument check of the call. The shim turns each
 * primitive into one Simbody decoration. Internal: never installed. */
#ifndef DYN_MODEL_SCENE_H
#define DYN_MODEL_SCENE_H

#include "model/handle.h"

#ifdef __cplusplus
extern "C" {
#endif

/* a line from a to b (thickness in pixels), or a sphere at a (radius size, m) */
typedef struct dyn_scene_prim {
  int sphere;
  double a[3], b[3];
  double size;
  double rgb[3];
} dyn_scene_prim;

typedef struct dyn_scene {
  const dyn_model *m;
  int nseg, maxp;  /* segments; capacity of pts in points */
  int *parent;     /* (nseg) parent segment, -1 for ground */
  int *has_child;  /* (nseg) a massive segment hangs from it */
  double *pos;     /* (nseg x 3) segment origins in ground: filled per frame */
  double *rot;     /* (nseg x 9) segment rotations, row-major: filled per frame */
  double *pts;     /* (maxp x 3) one muscle's path: filled per muscle */
  dyn_scene_prim *prim;
  int nprim, cap;
} dyn_scene;

dyn_status dyn_scene_init(dyn_scene *sc, const dyn_model *m);
void dyn_scene_free(dyn_scene *sc);
/* start a frame: no primitives */
void dyn_scene_clear(dyn_scene *sc);
/* from pos and rot: a line from each massive segment's parent (when massive) to it and a
 * sphere at its origin; a massive segment without massive children gets a line to twice its
 * COM offset (the far end of a uniform rod with that COM) */
dyn_status dyn_scene_add_bones(dyn_scene *sc);
/* the np points in pts as a polyline, coloured by value in [0, 1] (blue .. red) or, value
 * NULL, in muscle red */
dyn_status dyn_scene_add_path(dyn_scene *sc, int np, const double *value);
/* each wrap object of the model as outline curves (from pos and rot) */
dyn_status dyn_scene_add_wraps(dyn_scene *sc);
/* one frame at q (the model's nq): clear, then the bones from the segment poses and each
 * muscle's path from dyn_model_calc_segment_poses and dyn_model_calc_muscle_path (through the
 * model's engine), coloured by value (nmuscle, Nullable: muscle red), then the wrap outlines.
 * A muscle whose path cannot be computed is left out. */
dyn_status dyn_scene_frame(dyn_scene *sc, const double *q, const double *value);
/* dyn_model_view_motion's arguments (dynsim_view.h): DYN_ERR_BAD_ARG in err (Nullable) unless
 * m, t_s and q are given, nframe >= 1, nq is the model's, nmuscle is too when muscle_value is
 * given, slowdown > 0 and loops >= 1; then DYN_ERR_UNSUPPORTED unless display (the value of
 * DISPLAY, Nullable) names an X server for the Simbody visualizer */
dyn_status dyn_scene_check_view(const dyn_model *m, int nframe, const double *t_s,
                                const double *q, int nq, const double *muscle_value,
                                int nmuscle, double slowdown, int loops, const char *display,
                                dyn_error *err);
/* blue (0) .. red (1), as the cairo animation (src/cli/anim_render.c) */
void dyn_scene_value_colour(double v, double rgb[3]);

#ifdef __cplusplus
}
#endif

#endif
