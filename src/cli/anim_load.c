/* anim_load.c -- anim_draw_load (anim.h): opens the drawing module (libdynsim_draw.so, built
 * from src/cli/draw/) the first time 'dynsim animate' needs it. Where it looks, in order: the
 * library directory next to this program's own (bin/../lib: the build tree, or the install
 * prefix); the plain file name, through the dynamic loader's search (this program's RUNPATH);
 * then the configured install libdir and the build tree's lib/ (sanitizer runtimes intercept
 * dlopen, which hides the RUNPATH). The CLI is single-threaded; the module is never closed. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "anim.h"

#ifndef DYN_DRAW_MODULE
#define DYN_DRAW_MODULE "libdynsim_draw.so"
#endif
#ifndef DYN_DRAW_INSTALL_DIR
#define DYN_DRAW_INSTALL_DIR ""
#endif
#ifndef DYN_DRAW_BUILD_DIR
#define DYN_DRAW_BUILD_DIR ""
#endif
#ifndef DYN_DRAW_LIBDIR
#define DYN_DRAW_LIBDIR "lib" /* the install libdir relative to the prefix */
#endif

/* <this program's directory>/../DYN_DRAW_LIBDIR into dir (n bytes); "" if unknown */
static void beside_program(char *dir, size_t n) {
  char exe[4096];
  const ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
  dir[0] = '\0';
  if (k <= 0) return;
  exe[k] = '\0';
  char *slash = strrchr(exe, '/');
  if (!slash) return;
  *slash = '\0';
  if (snprintf(dir, n, "%s/../%s", exe, DYN_DRAW_LIBDIR) >= (int)n) dir[0] = '\0';
}

static void *open_module(char *why, size_t n) {
  char own[4096];
  beside_program(own, sizeof own);
  const char *dirs[] = {own, "", DYN_DRAW_INSTALL_DIR, DYN_DRAW_BUILD_DIR};
  why[0] = '\0';
  for (size_t i = 0; i < sizeof dirs / sizeof dirs[0]; i++) {
    if (i != 1 && !dirs[i][0]) continue; /* "" is the plain name only in its own place */
    char path[4096];
    if (snprintf(path, sizeof path, "%s%s%s", dirs[i], dirs[i][0] ? "/" : "", DYN_DRAW_MODULE) >=
        (int)sizeof path) {
      continue;
    }
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (h) return h;
    if (!why[0]) snprintf(why, n, "%s", dlerror()); /* the first failure's reason */
  }
  return NULL;
}

const anim_draw_api *anim_draw_load(char *why, size_t n) {
  static const anim_draw_api *api;
  if (api) return api;
  void *h = open_module(why, n);
  if (!h) return NULL;
  void *sym = dlsym(h, "dyn_anim_draw_module");
  if (!sym) {
    snprintf(why, n, "%s: %s", DYN_DRAW_MODULE, dlerror());
    return NULL;
  }
  const anim_draw_api *(*get)(void);
  memcpy(&get, &sym, sizeof get); /* object to function pointer, as POSIX dlsym intends */
  api = get();
  return api;
}
