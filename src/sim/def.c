/* def.c -- definitions of the simulation and inverse-dynamics calls: defaults (dynsim.h,
 * dynsim_model.h), argument checks, and the integrator and muscle-law name tables. */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "sim/sim.h"

enum { kInverseMagic = 0x1d5e };

dyn_inverse_def dyn_inverse_def_default(void) {
  dyn_inverse_def d;
  memset(&d, 0, sizeof d);
  d.include_gravity = 1;
  d.include_restraints = 1;
  d.reaction_joint = -1;
  d.internal_magic = kInverseMagic;
  return d;
}

dyn_status dyn_inverse_check_args(const dyn_model *m, const dyn_inverse_def *d, int nframe,
                                  const double *q, const double *u, const double *udot, int nq,
                                  const double *tau, dyn_error *err) {
  if (d->internal_magic != kInverseMagic) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "dyn_inverse_def not initialised with dyn_inverse_def_default()");
  }
  if (!m || nframe < 0 || !q || !u || !udot || !tau || d->nload < 0 ||
      (d->nload > 0 && !d->loads)) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "NULL argument or negative frame count");
  }
  if (nq != m->mm.nq) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "nq is %d, the model has %d coordinates",
                         nq, m->mm.nq);
  }
  if (d->reactions && d->reaction_joint >= m->mm.njoint) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "reaction_joint %d out of range",
                         d->reaction_joint);
  }
  return DYN_OK;
}

dyn_status dyn_inverse_check_frame(const dyn_model *m, int f, const double *q, const double *u,
                                   const double *a, dyn_error *err) {
  for (int i = 0; i < m->mm.nq; i++) {
    if (!isfinite(q[i]) || !isfinite(u[i]) || !isfinite(a[i])) {
      return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "frame %d: %s state is not finite", f,
                           m->mm.q[i].name);
    }
  }
  return DYN_OK;
}
