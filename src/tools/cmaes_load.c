/* cmaes_load.c -- dyn_opt_cmaes_run (cmaes_glue.h): opens the pagmo module
 * (libdynsim_pagmo.so, built from cmaes_pagmo.cpp) on the first CMA-ES run and forwards to its
 * dyn_opt_cmaes_run_impl. Where it looks, in order:
 *  1. the directory of the object that holds this code (dladdr): libdynsim.so's own directory,
 *     where `cmake --install` and the build tree put the module;
 *  2. the plain file name, through the dynamic loader's search (the calling program's RUNPATH,
 *     LD_LIBRARY_PATH, the system directories): a program that linked libdynsim.a;
 *  3. the configured install libdir, then the build tree's lib/ (sanitizer runtimes intercept
 *     dlopen, which hides the caller's RUNPATH from step 2).
 * Opening it happens once per process (pthread_once); it is never closed. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "tools/cmaes_glue.h"

#ifndef DYN_PAGMO_MODULE
#define DYN_PAGMO_MODULE "libdynsim_pagmo.so"
#endif
#ifndef DYN_PAGMO_INSTALL_DIR
#define DYN_PAGMO_INSTALL_DIR ""
#endif
#ifndef DYN_PAGMO_BUILD_DIR
#define DYN_PAGMO_BUILD_DIR ""
#endif

typedef int (*cmaes_impl_fn)(const dyn_opt_cmaes_def *, const double *, double, dyn_opt_batch_fn,
                             void *, double *, double *, long *);

static pthread_once_t load_once = PTHREAD_ONCE_INIT;
static cmaes_impl_fn impl;
static char load_error[512];

/* dlopen dir/DYN_PAGMO_MODULE (dir "" = the plain name); NULL with the reason kept */
static void *open_in(const char *dir) {
  char path[4096];
  if (dir[0]) {
    if (snprintf(path, sizeof path, "%s/%s", dir, DYN_PAGMO_MODULE) >= (int)sizeof path) {
      return NULL;
    }
  } else {
    snprintf(path, sizeof path, "%s", DYN_PAGMO_MODULE);
  }
  void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
  if (!h && !load_error[0]) snprintf(load_error, sizeof load_error, "%s", dlerror());
  return h;
}

static void load(void) {
  void *h = NULL;
  Dl_info info;
  if (dladdr((void *)&dyn_opt_cmaes_load_error, &info) && info.dli_fname) {
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", info.dli_fname);
    char *slash = strrchr(dir, '/');
    if (slash) {
      *slash = '\0';
      h = open_in(dir);
    }
  }
  if (!h) h = open_in("");
  if (!h && DYN_PAGMO_INSTALL_DIR[0]) h = open_in(DYN_PAGMO_INSTALL_DIR);
  if (!h && DYN_PAGMO_BUILD_DIR[0]) h = open_in(DYN_PAGMO_BUILD_DIR);
  if (!h) return; /* load_error: the first failure's reason */
  void *sym = dlsym(h, "dyn_opt_cmaes_run_impl");
  if (!sym) {
    snprintf(load_error, sizeof load_error, "%s: %s", DYN_PAGMO_MODULE, dlerror());
    return;
  }
  load_error[0] = '\0';
  memcpy(&impl, &sym, sizeof impl); /* object to function pointer, as POSIX dlsym intends */
}

int dyn_opt_cmaes_run(const dyn_opt_cmaes_def *d, const double *x0, double f0,
                      dyn_opt_batch_fn fn, void *ud, double *xbest, double *fbest, long *evals) {
  pthread_once(&load_once, load);
  if (!impl) return -2;
  return impl(d, x0, f0, fn, ud, xbest, fbest, evals);
}

const char *dyn_opt_cmaes_load_error(void) {
  pthread_once(&load_once, load);
  return load_error;
}
