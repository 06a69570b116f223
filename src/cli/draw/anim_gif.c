/* anim_gif.c -- animated GIF over giflib 5 (Debian libgif-dev): one global fixed palette, a
 * NETSCAPE2.0 loop block, a graphics control block (delay) per frame. Quantization is a
 * nearest-colour lookup table on 5-bit RGB (no dithering: the frames are line drawings on
 * white, and antialiased edges only need a close colour). */
#include <gif_lib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "draw.h"

struct anim_gif {
  GifFileType *gif;
  int w, h, delay_cs;
  unsigned char lut[32 * 32 * 32];  /* 5-bit RGB -> palette index */
  GifByteType *line;                /* (w) */
  GifColorType pal[256];
};

static void set_error(dyn_error *err, const char *what, int code) {
  if (!err) return;
  memset(err, 0, sizeof *err);
  err->code = DYN_ERR_IO;
  snprintf(err->message, sizeof err->message, "GIF: %s: %s", what,
           code ? GifErrorString(code) : "failed");
}

/* palette: 6x6x6 cube (levels 0, 51, ..., 255), then 40 greys between the cube's greys */
static void make_palette(anim_gif *g) {
  int n = 0;
  for (int r = 0; r < 6; r++) {
    for (int gg = 0; gg < 6; gg++) {
      for (int b = 0; b < 6; b++) {
        g->pal[n].Red = (GifByteType)(51 * r);
        g->pal[n].Green = (GifByteType)(51 * gg);
        g->pal[n].Blue = (GifByteType)(51 * b);
        n++;
      }
    }
  }
  for (int k = 0; n < 256; k++, n++) {
    /* 8 greys in each of the 5 gaps of the cube's grey axis */
    int v = 51 * (k / 8) + (51 * (k % 8 + 1)) / 9;
    g->pal[n].Red = g->pal[n].Green = g->pal[n].Blue = (GifByteType)v;
  }
  for (int r = 0; r < 32; r++) {
    for (int gg = 0; gg < 32; gg++) {
      for (int b = 0; b < 32; b++) {
        int R = r * 255 / 31, G = gg * 255 / 31, B = b * 255 / 31;
        long best = -1;
        int bi = 0;
        for (int i = 0; i < 256; i++) {
          long dr = R - g->pal[i].Red, dg = G - g->pal[i].Green, db = B - g->pal[i].Blue;
          long d = 3 * dr * dr + 4 * dg * dg + 2 * db * db;  /* rough perceptual weights */
          if (best < 0 || d < best) {
            best = d;
            bi = i;
          }
        }
        g->lut[(r << 10) | (gg << 5) | b] = (unsigned char)bi;
      }
    }
  }
}

anim_gif *anim_gif_open(const char *path, int w, int h, int delay_cs, dyn_error *err) {
  anim_gif *g = calloc(1, sizeof *g);
  if (!g || !(g->line = malloc((size_t)w))) {
    free(g);
    set_error(err, "out of memory", 0);
    return NULL;
  }
  g->w = w;
  g->h = h;
  g->delay_cs = delay_cs;
  make_palette(g);
  int code = 0;
  g->gif = EGifOpenFileName(path, false, &code);
  if (!g->gif) {
    set_error(err, path, code);
    free(g->line);
    free(g);
    return NULL;
  }
  EGifSetGifVersion(g->gif, true);  /* GIF89a: needed for the delay and loop blocks */
  ColorMapObject *cmap = GifMakeMapObject(256, g->pal);
  int ok = cmap && EGifPutScreenDesc(g->gif, w, h, 8, 0, cmap) == GIF_OK;
  GifFreeMapObject(cmap);
  /* loop forever: NETSCAPE2.0 application extension, sub-block {1, count lo, count hi} */
  static const GifByteType loop[3] = {1, 0, 0};
  ok = ok && EGifPutExtensionLeader(g->gif, APPLICATION_EXT_FUNC_CODE) == GIF_OK &&
       EGifPutExtensionBlock(g->gif, 11, "NETSCAPE2.0") == GIF_OK &&
       EGifPutExtensionBlock(g->gif, 3, loop) == GIF_OK &&
       EGifPutExtensionTrailer(g->gif) == GIF_OK;
  if (!ok) {
    set_error(err, "cannot write the header", g->gif->Error);
    EGifCloseFile(g->gif, &code);
    free(g->line);
    free(g);
    return NULL;
  }
  return g;
}

int anim_gif_add(anim_gif *g, const unsigned char *argb, int stride, dyn_error *err) {
  GraphicsControlBlock gcb = {DISPOSAL_UNSPECIFIED, false, g->delay_cs, NO_TRANSPARENT_COLOR};
  GifByteType ext[4];
  size_t n = EGifGCBToExtension(&gcb, ext);
  if (EGifPutExtension(g->gif, GRAPHICS_EXT_FUNC_CODE, (int)n, ext) != GIF_OK ||
      EGifPutImageDesc(g->gif, 0, 0, g->w, g->h, false, NULL) != GIF_OK) {
    set_error(err, "cannot write a frame", g->gif->Error);
    return -1;
  }
  for (int y = 0; y < g->h; y++) {
    /* cairo ARGB32 is native-endian 32-bit 0xAARRGGBB; opaque frames (white background) */
    const unsigned int *px = (const unsigned int *)(const void *)(argb + (size_t)y * stride);
    for (int x = 0; x < g->w; x++) {
      unsigned int v = px[x];
      unsigned int r = (v >> 16) & 255, gg = (v >> 8) & 255, b = v & 255;
      g->line[x] = g->lut[((r >> 3) << 10) | ((gg >> 3) << 5) | (b >> 3)];
    }
    if (EGifPutLine(g->gif, g->line, g->w) != GIF_OK) {
      set_error(err, "cannot write a frame", g->gif->Error);
      return -1;
    }
  }
  return 0;
}

int anim_gif_close(anim_gif *g, dyn_error *err) {
  if (!g) return 0;
  int code = 0;
  int rc = EGifCloseFile(g->gif, &code) == GIF_OK ? 0 : -1;
  if (rc) set_error(err, "cannot finish the file", code);
  free(g->line);
  free(g);
  return rc;
}
