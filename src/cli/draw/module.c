/* module.c -- the drawing module's one export: the table of anim.h over the scene, a cairo
 * image per frame and the GIF writer. Built as libdynsim_draw (CMakeLists.txt), with cairo
 * and giflib linked here only. */
#include <stdlib.h>

#include "draw.h"

struct anim_frame {
  cairo_surface_t *surf;
  cairo_t *cr;
};

static anim_frame *frame_create(int w, int h) {
  anim_frame *f = calloc(1, sizeof *f);
  if (!f) return NULL;
  f->surf = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  f->cr = cairo_create(f->surf);
  if (cairo_status(f->cr) != CAIRO_STATUS_SUCCESS) {
    cairo_destroy(f->cr);
    cairo_surface_destroy(f->surf);
    free(f);
    return NULL;
  }
  return f;
}

static void frame_destroy(anim_frame *f) {
  if (!f) return;
  cairo_destroy(f->cr);
  cairo_surface_destroy(f->surf);
  free(f);
}

static dyn_status scene_draw(anim_scene *sc, anim_frame *f, const anim_track *tr, int k,
                             const anim_track *ghost, const char *caption, dyn_error *err) {
  return anim_scene_draw(sc, f->cr, tr, k, ghost, caption, err);
}

static const unsigned char *frame_pixels(anim_frame *f, int *stride) {
  cairo_surface_flush(f->surf);
  *stride = cairo_image_surface_get_stride(f->surf);
  return cairo_image_surface_get_data(f->surf);
}

static int frame_write_png(anim_frame *f, const char *path) {
  return cairo_surface_write_to_png(f->surf, path) == CAIRO_STATUS_SUCCESS ? 0 : -1;
}

static const anim_draw_api kApi = {anim_scene_create, anim_scene_destroy, anim_scene_set_wraps,
                                   frame_create,      frame_destroy,      scene_draw,
                                   frame_pixels,      frame_write_png,    anim_gif_open,
                                   anim_gif_add,      anim_gif_close};

__attribute__((visibility("default"))) const anim_draw_api *dyn_anim_draw_module(void) {
  return &kApi;
}
