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
dyn_sim_def dyn_sim_def_default(void) {
  dyn_sim_def d;
  memset(&d, 0, sizeof d);
  d.integrator = DYN_INTEGRATOR_CVODE;
  d.accuracy = 1e-6;
  d.max_step_s = 0;
  d.muscles = 1;
  d.enforce_ranges = 1;
  d.internal_magic = DYN_SIM_DEF_MAGIC;
  return d;
}

dyn_status dyn_sim_check_def(const dyn_model *m, const dyn_sim_def *d, dyn_error *err) {
  if (!m) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "dyn_sim_create: model is NULL");
  if (d->internal_magic != DYN_SIM_DEF_MAGIC) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "dyn_sim_def not initialised with dyn_sim_def_default()");
  }
  if (!dyn_integrator_name(d->integrator) || !(d->accuracy > 0 && d->accuracy < 1)) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "bad integrator (%d) or accuracy (%g)",
                         (int)d->integrator, d->accuracy);
  }
  if (m->mm.nq == 0) { /* nothing can move: the integrators have no state to work on */
    return dyn_error_set(err, DYN_ERR_MODEL, m->jnt.path, 0,
                         "expected a model with at least one coordinate to simulate (a gencoord "
                         "of a joint that is not welded), found none");
  }
  return DYN_OK;
}

const char *dyn_integrator_name(dyn_integrator integ) {
  switch (integ) {
    case DYN_INTEGRATOR_CVODE: return "cvode";
    case DYN_INTEGRATOR_RK_MERSON: return "rk_merson";
    case DYN_INTEGRATOR_CPODES: return "cpodes";
  }
  return NULL;
}

const char *dyn_muscle_law_name(dyn_muscle_law law) {
  switch (law) {
    case DYN_MUSCLE_SIMM4: return "simm4";
    case DYN_MUSCLE_THELEN2003: return "thelen2003";
    case DYN_MUSCLE_THELEN2003_GAIT2392: return "thelen2003-gait2392";
  }
  return NULL;
}

int dyn_muscle_law_from_name(const char *name) {
  if (!name) return -1;
  for (int i = 0; i < 3; i++) {
    if (!strcmp(name, dyn_muscle_law_name((dyn_muscle_law)i))) return i;
  }
  return -1;
}

int dyn_integrator_from_name(const char *name) {
  if (!name) return -1;
  for (int i = 0; i < 3; i++) {
    if (!strcmp(name, dyn_integrator_name((dyn_integrator)i))) return i;
  }
  return -1;
}

/* Thelen 2003 constants a muscle file may set per muscle as dynamic parameters (declared in
 * begindynamicparameters, inherited from defaultmuscle like any other; docs/muscle-laws.md).
 * The names are OpenSim's Thelen2003Muscle property names. */
static const struct {
  const char *name;
  size_t offset; /* of the field in dyn_thelen_params */
} kThelenKeys[] = {
    {"activation_time_constant", offsetof(dyn_thelen_params, tau_act_s)},
    {"deactivation_time_constant", offsetof(dyn_thelen_params, tau_deact_s)},
    {"FmaxTendonStrain", offsetof(dyn_thelen_params, tendon_strain_F0)},
    {"FmaxMuscleStrain", offsetof(dyn_thelen_params, muscle_strain_F0)},
    {"KshapeActive", offsetof(dyn_thelen_params, k_active)},
    {"KshapePassive", offsetof(dyn_thelen_params, k_passive)},
    {"Af", offsetof(dyn_thelen_params, Af)},
    {"Flen", offsetof(dyn_thelen_params, Flen)},
    {"minimum_activation", offsetof(dyn_thelen_params, a_min)},
    {"fv_linear_extrap_threshold", offsetof(dyn_thelen_params, fv_extrap)},
};

dyn_muscle_params dyn_sim_muscle_params(const dyn_model *m, int im, dyn_muscle_law law) {
  const dyn_mmuscle *M = &m->mm.muscle[im];
  dyn_muscle_params p = dyn_mmuscle_params(M, law);
  for (int k = 0; M->src && M->src->dyn_params && k < m->msl.ndynamic; k++) {
    const double v = M->src->dyn_params[k];
    if (isnan(v)) continue;
    for (size_t i = 0; i < sizeof kThelenKeys / sizeof kThelenKeys[0]; i++) {
      if (!strcmp(m->msl.dynamic_params[k], kThelenKeys[i].name)) {
        *(double *)((char *)&p.thelen + kThelenKeys[i].offset) = v;
      }
    }
  }
  return p;
}

/* Internal (declared in src/tools/optimize_internal.h): the parameters a sim gives muscle im
 * under the muscle file's law, so the optimizer's static guess models the same muscle */
dyn_status dyn_sim_muscle_params_internal(const dyn_model *m, int im, dyn_muscle_params *p) {
  if (!m || !p || im < 0 || im >= m->mm.nmuscle) return DYN_ERR_BAD_ARG;
  *p = dyn_sim_muscle_params(m, im, m->mm.muscle[im].info.law);
  return DYN_OK;
}
