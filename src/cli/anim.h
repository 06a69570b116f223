/* anim.h -- 'dynsim animate' / 'view' helpers (CLI level): motion -> model coordinates,
 * a cairo drawing of the model in the sagittal plane, and a GIF writer over giflib. */
#ifndef DYN_CLI_ANIM_H
#define DYN_CLI_ANIM_H

#include <cairo.h>

#include "dynsim.h"
#include "dynsim_io.h"

/* ---- motion sampled on the model ------------------------------------------------------- */

/* A motion resampled at frame times: q in SI (rad) per model coordinate, and per muscle a
 * colour value 0..1 (activation, or force / the largest force of the motion). */
typedef struct anim_track {
  int nframe, nq, nmuscle;
  double *t;          /* (nframe) s */
  double *q;          /* (nframe x nq) SI */
  double *value;      /* (nframe x nmuscle) 0..1, NULL when the motion has neither column */
  int value_is_force; /* 1: value = force / force_max_N */
  double force_max_N;
} anim_track;

/* Sample motion `mot` (file units: deg unless mot->in_degrees is 0) at the times `t`
 * (nframe; NULL = the motion's own rows) for model m. A gencoord without a column keeps its
 * default value (a note on stderr); no gencoord column at all is DYN_ERR_DATA. want_values = 0
 * skips the muscle colours (the ghost). */
dyn_status anim_track_make(const dyn_model *m, const dyn_motion *mot, const char *path,
                           const double *t, int nframe, int want_values, anim_track *out,
                           dyn_error *err);
void anim_track_free(anim_track *tr);

/* ---- drawing --------------------------------------------------------------------------- */

typedef struct anim_scene anim_scene;

/* Build the scene of model m (msl: Nullable, the muscle file read again for the attachment
 * points that outline the segments) for a w x h image that fits every frame of `tracks`
 * (ntrack) at one fixed scale. */
anim_scene *anim_scene_create(const dyn_model *m, const dyn_msl_file *msl, int w, int h,
                              const anim_track *const *tracks, int ntrack, dyn_error *err);
void anim_scene_destroy(anim_scene *sc);
/* Draw the wrap objects of jnt (Nullable; kept, not copied: it must outlive sc) as outlines. */
void anim_scene_set_wraps(anim_scene *sc, const dyn_jnt_file *jnt);

/* Draw frame k of `tr` (with frame k of `ghost`, Nullable, in light grey behind it) into cr,
 * with the time stamp and a colour key; `caption` (Nullable) goes top right. */
dyn_status anim_scene_draw(anim_scene *sc, cairo_t *cr, const anim_track *tr, int k,
                           const anim_track *ghost, const char *caption, dyn_error *err);

/* ---- GIF ------------------------------------------------------------------------------- */

typedef struct anim_gif anim_gif;

/* Open an animated GIF (looping) of w x h frames shown delay_cs hundredths of a second each.
 * NULL on failure (message in err). */
anim_gif *anim_gif_open(const char *path, int w, int h, int delay_cs, dyn_error *err);
/* Add one frame from cairo ARGB32 pixels (stride bytes per row), quantized to the fixed
 * 256-colour palette (6x6x6 cube + 40 greys). */
int anim_gif_add(anim_gif *g, const unsigned char *argb, int stride, dyn_error *err);
/* Finish the file and free g; returns 0 or -1 (err filled). NULL is a no-op. */
int anim_gif_close(anim_gif *g, dyn_error *err);

#endif
