/* cmaes_load.c -- dyn_opt_cmaes_run (cmaes_glue.h): opens the pagmo module
 * (libdynsim_pagmo.so, built from cmaes_pagmo.cpp) on the first CMA-ES run and forwards to its
 * dyn_opt_cmaes_run_impl. The module is found by the dynamic linker's own search from
 * libdynsim (its RUNPATH is $ORIGIN once installed, the build's lib/ in the build tree), or
 * from the program that linked libdynsim.a. Opening it once per process is thread-safe
 * (pthread_once); it is never closed. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "tools/cmaes_glue.h"

#ifndef DYN_PAGMO_MODULE
#define DYN_PAGMO_MODULE "libdynsim_pagmo.so"
#endif

typedef int (*cmaes_impl_fn)(const dyn_opt_cmaes_def *, const double *, double, dyn_opt_batch_fn,
                             void *, double *, double *, long *);

static pthread_once_t load_once = PTHREAD_ONCE_INIT;
static cmaes_impl_fn impl;
static char load_error[512];

static void load(void) {
  void *h = dlopen(DYN_PAGMO_MODULE, RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    snprintf(load_error, sizeof load_error, "%s", dlerror());
    return;
  }
  void *sym = dlsym(h, "dyn_opt_cmaes_run_impl");
  if (!sym) {
    snprintf(load_error, sizeof load_error, "%s: %s", DYN_PAGMO_MODULE, dlerror());
    return;
  }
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
