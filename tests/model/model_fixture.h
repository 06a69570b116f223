/* model_fixture.h -- a read and resolved model with its kinematics and path buffers, for the
 * tests of src/model/ and src/sim/ (no Simbody): load(), unload(), a dyn_model handle over it
 * and the length of one muscle at q. */
#ifndef DYN_TEST_MODEL_FIXTURE_H
#define DYN_TEST_MODEL_FIXTURE_H

#include <stdio.h>
#include <string.h>

#include "check.h"
#include "model/handle.h"
#include "model/model.h"

typedef struct fixture {
  dyn_jnt_file j;
  dyn_msl_file f;
  dyn_mmodel m;
  dyn_mkin K;
  dyn_path pe;
} fixture;

/* read jnt + msl and resolve them into x; a failure is a failed check, printed as file:line */
static inline int load(fixture *x, const char *jnt, const char *msl) {
  dyn_error err;
  int ok = dyn_jnt_read(jnt, &x->j, &err) == DYN_OK && dyn_msl_read(msl, &x->f, &err) == DYN_OK &&
           dyn_mmodel_resolve(&x->m, &x->j, &x->f, &err) == DYN_OK &&
           dyn_mkin_init(&x->K, &x->m) == DYN_OK && dyn_path_init(&x->pe, &x->m) == DYN_OK;
  if (!ok) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  CHECK(ok);
  return ok;
}

static inline void unload(fixture *x) {
  dyn_path_free(&x->pe);
  dyn_mkin_free(&x->K);
  dyn_mmodel_free(&x->m);
  dyn_msl_free(&x->f);
  dyn_jnt_free(&x->j);
}

/* a model handle over x's files and resolved model (owned by x: not destroyed) */
static inline struct dyn_model fixture_handle(const fixture *x) {
  struct dyn_model md;
  memset(&md, 0, sizeof md);
  md.jnt = x->j;
  md.msl = x->f;
  md.has_msl = 1;
  md.mm = x->m;
  return md;
}

/* path length of muscle im at q (m) */
static inline double length(fixture *x, int im, const double *q) {
  dyn_mkin_eval(&x->K, &x->m, q, NULL);
  dyn_path_eval(&x->m, &x->K, im, q, &x->pe);
  return x->pe.length;
}

/* muscle im's lengths at q with q_j moved by +h and -h into *lp, *lm (q is left as it was);
 * returns the central difference -(lp - lm) / 2h, the moment arm r_j it approximates */
static inline double arm_fd(fixture *x, int im, const double *q, int j, double h, double *lp,
                            double *lm) {
  double qq[64];
  const int nq = x->m.nq < 64 ? x->m.nq : 64;
  memcpy(qq, q, (size_t)nq * sizeof *q);
  qq[j] = q[j] + h;
  *lp = length(x, im, qq);
  qq[j] = q[j] - h;
  *lm = length(x, im, qq);
  return -(*lp - *lm) / (2 * h);
}

#endif
