/* draw.h -- inside the drawing module (libdynsim_draw, loaded by 'dynsim animate'): the
 * scene over cairo (anim_render.c), the GIF writer (anim_gif.c) and the table the CLI gets
 * (module.c). */
#ifndef DYN_CLI_DRAW_H
#define DYN_CLI_DRAW_H

#include <cairo.h>

#include "anim.h"

anim_scene *anim_scene_create(const dyn_model *m, const dyn_msl_file *msl, int w, int h,
                              const anim_track *const *tracks, int ntrack, dyn_error *err);
void anim_scene_destroy(anim_scene *sc);
void anim_scene_set_wraps(anim_scene *sc, const dyn_jnt_file *jnt);
dyn_status anim_scene_draw(anim_scene *sc, cairo_t *cr, const anim_track *tr, int k,
                           const anim_track *ghost, const char *caption, dyn_error *err);

anim_gif *anim_gif_open(const char *path, int w, int h, int delay_cs, dyn_error *err);
int anim_gif_add(anim_gif *g, const unsigned char *argb, int stride, dyn_error *err);
int anim_gif_close(anim_gif *g, dyn_error *err);

#endif
