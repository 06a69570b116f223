/* anim.h -- 'dynsim animate' / 'view' helpers (CLI level): motion -> model coordinates
 * (anim_track.c), and the table of the drawing module (src/cli/draw/: a cairo drawing of the
 * model in the sagittal plane and a GIF writer over giflib), which 'dynsim animate' loads when
 * it runs, so the other commands start without cairo, X11 and giflib (anim_load.c). */
#ifndef DYN_CLI_ANIM_H
#define DYN_CLI_ANIM_H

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

/* ---- the drawing module (libdynsim_draw) ----------------------------------------------- */

typedef struct anim_scene anim_scene; /* the model's drawing at one fixed scale */
typedef struct anim_frame anim_frame; /* one w x h image, cairo ARGB32 */
typedef struct anim_gif anim_gif;     /* an animated GIF being written */

typedef struct anim_draw_api {
  /* Build the scene of model m (msl: Nullable, the muscle file read again for the attachment
   * points that outline the segments) for a w x h image that fits every frame of `tracks`
   * (ntrack) at one fixed scale. */
  anim_scene *(*scene_create)(const dyn_model *m, const dyn_msl_file *msl, int w, int h,
                              const anim_track *const *tracks, int ntrack, dyn_error *err);
  void (*scene_destroy)(anim_scene *sc);
  /* Draw the wrap objects of jnt (Nullable; kept, not copied: it must outlive sc). */
  void (*scene_set_wraps)(anim_scene *sc, const dyn_jnt_file *jnt);
  anim_frame *(*frame_create)(int w, int h); /* NULL: out of memory */
  void (*frame_destroy)(anim_frame *f);
  /* Draw frame k of `tr` (with frame k of `ghost`, Nullable, in light grey behind it) into f,
   * with the time stamp and a colour key; `caption` (Nullable) goes top right. */
  dyn_status (*scene_draw)(anim_scene *sc, anim_frame *f, const anim_track *tr, int k,
                           const anim_track *ghost, const char *caption, dyn_error *err);
  /* f's pixels (B, G, R, A bytes on this little-endian machine), stride bytes per row */
  const unsigned char *(*frame_pixels)(anim_frame *f, int *stride);
  int (*frame_write_png)(anim_frame *f, const char *path); /* 0 or -1 */
  /* An animated GIF (looping) of w x h frames shown delay_cs hundredths of a second each;
   * frames from ARGB32 pixels, quantized to a fixed 256-colour palette (6x6x6 cube + 40
   * greys). NULL / -1 on failure (message in err); close finishes the file and frees g. */
  anim_gif *(*gif_open)(const char *path, int w, int h, int delay_cs, dyn_error *err);
  int (*gif_add)(anim_gif *g, const unsigned char *argb, int stride, dyn_error *err);
  int (*gif_close)(anim_gif *g, dyn_error *err);
} anim_draw_api;

/* The module's table: opened on the first call (anim_load.c), NULL when it cannot be (the
 * loader's reason into why, n bytes). */
const anim_draw_api *anim_draw_load(char *why, size_t n);

#endif
