/* handle.h -- struct dyn_model, the public model handle (c_api/dynsim.h): the read files, the
 * resolved model of resolve.c and the engine table, immutable after dyn_model_load (query.c).
 * Defined in C so that the query (query.c) and calc (calc_api.c) functions and the simulation
 * core (src/sim/) read it without Simbody. Internal: never installed. */
#ifndef DYN_MODEL_HANDLE_H
#define DYN_MODEL_HANDLE_H

#include "model/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The multibody engine's part of loading a model (query.c) and of the model-level calc
 * functions (calc_api.c): a system of the model posed at one state, its joint kinematics
 * there, its kinetic energy and station velocities; the GCV fit and a trial assembly.
 * c_api/shim/model.cpp provides it over Simbody (dyn_model_load puts it in the handle);
 * tests/model/calc_api_test.c hand-makes one. No operation lets an exception out. */
typedef struct dyn_model_engine {
  /* *pose: a system of m posed at q (realized through Position) and, u Nullable, at speeds u
   * (through Velocity); *K its joint kinematics at q, with the segments that are bodies where
   * the engine has them (src/model/kin.c); both valid until release (*pose), which is NULL
   * after a failure. */
  dyn_status (*pose)(const struct dyn_model *m, const double *q, const double *u, void **pose,
                     const dyn_mkin **K, dyn_error *err);
  void (*release)(void *pose);
  /* kinetic energy (J) of every body at the posed speeds */
  dyn_status (*kinetic_energy)(void *pose, double *ke, dyn_error *err);
  /* velocity in ground (3) of the point ch (3, its frame) fixed on segment s's host body */
  dyn_status (*station_velocity)(void *pose, int s, const double ch[3], double v[3],
                                 dyn_error *err);
  /* at load (dyn_model_load_with): fit the GCV function f to its samples at cutoff_hz
   * (docs/model.md#gcv-smoothing); assemble m's system once, so that problems only the
   * engine sees are reported at load: DYN_OK, DYN_ERR_MODEL when it refuses m, DYN_ERR_INTERNAL
   * for an unknown failure (dyn_model_load_with writes the message). *spare (Nullable: the
   * engine keeps nothing) gets what inverse_open would give for m, the assembled system kept
   * for the model's inverse calls (dyn_model_borrow_inverse), freed by inverse_free. */
  dyn_status (*fit_gcv)(dyn_function *f, double cutoff_hz, dyn_error *err);
  dyn_status (*assemble)(const struct dyn_model *m, void **spare);
  /* inverse dynamics (src/sim/inverse.c, c_api/shim/inverse.cpp): *inv a system of m with
   * gravity applied when `gravity`, restraints not applied (the caller passes them as tau_r),
   * ready for inverse_reactions when `reactions`; NULL after a failure. Ended by
   * inverse_close: the model's kept system (assemble's spare) goes back to the model, any
   * other is freed (inverse_free). */
  dyn_status (*inverse_open)(const struct dyn_model *m, int gravity, int reactions, void **inv,
                             dyn_error *err);
  void (*inverse_close)(void *inv);
  void (*inverse_free)(void *inv);
  /* one frame at q, u, accelerations a (nq): tau (nq) the mobility forces that give a with the
   * applied forces, which are gravity, tau_r (Nullable, nq: the restraint torques), the muscle
   * tensions F (Nullable, nmuscle) along their paths and the loads L (nload, Nullable);
   * K (Nullable): *K the joint kinematics at q, valid until the next call */
  dyn_status (*inverse_frame)(void *inv, const double *q, const double *u, const double *a,
                              const double *tau_r, const double *F, const dyn_segment_load *L,
                              int nload, double *tau, const dyn_mkin **K, dyn_error *err);
  /* after inverse_frame at the same frame, with its tau applied, what the joint reactions
   * (dyn_joint_reaction_split, reaction.c) take from the engine: rf (njoint x 6) every
   * joint's reaction on its child at its M frame, moment then force, in ground (zero for a
   * joint without a mobilizer; for one whose child is part of the engine's ground, the C sum
   * of docs/model.md#ground-welds), and a_com (nseg x 3) the mass-centre accelerations of the
   * massive segments that are bodies (other entries untouched), both in ground */
  dyn_status (*inverse_reactions)(void *inv, double *rf, double *a_com, dyn_error *err);
} dyn_model_engine;

struct dyn_model {
  dyn_jnt_file jnt;
  dyn_msl_file msl;
  int has_msl;    /* msl holds a read muscle file */
  dyn_mmodel mm;  /* resolved from jnt and msl (resolve.c) */
  const dyn_model_engine *engine;  /* the calc functions' engine (NULL: they fail) */
  /* the engine's inverse-dynamics system kept from the assembly at load (assemble's spare,
   * NULL: none), lent to one inverse call at a time: spare_busy, only through the atomics of
   * dyn_model_borrow_inverse / dyn_model_return_inverse, so calls from several threads on
   * one model stay safe (the others build their own) */
  void *spare;
  int spare_busy;
};

/* m's kept inverse system if no other call has it (then it is this caller's until
 * dyn_model_return_inverse), else NULL (the caller builds its own) */
void *dyn_model_borrow_inverse(const struct dyn_model *m);
/* give back inv if it is m's kept system (returns 1), else 0 (the caller frees it) */
int dyn_model_return_inverse(const struct dyn_model *m, void *inv);

/* dyn_model_load (dynsim.h) over the engine e: read the joint file and (msl_path Nullable) the
 * muscle file, fit their GCV functions through e->fit_gcv, resolve (resolve.c), then
 * e->assemble. NULL with err (Nullable) set on failure. The handle is freed by
 * dyn_model_destroy (query.c). */
dyn_model *dyn_model_load_with(const dyn_model_engine *e, const char *jnt_path,
                               const char *msl_path, dyn_error *err);

/* ---- the arithmetic of the model-level calc functions (calc.c) ---------------------------- */

/* DYN_ERR_BAD_ARG (in err, Nullable) unless m and q are given, nq is the model's and every
 * q[i] is finite */
dyn_status dyn_model_check_q(const dyn_model *m, const double *q, int nq, dyn_error *err);
/* gravitational potential energy (J) of the massive segments at K: -sum m_b g . c_b */
double dyn_mmodel_gravity_potential(const dyn_mmodel *mm, const dyn_mkin *K);
/* restraint potential energy (J) at q, from the default pose (into *pr); DYN_ERR_NOMEM */
dyn_status dyn_mmodel_restraint_potential(const dyn_mmodel *mm, const double *q, double *pr);
/* the point c (ground) of segment s in its host body's frame: R_GH^T (c - o_H) */
void dyn_mkin_host_point(const dyn_mkin *K, int s, const double c[3], double ch[3]);
/* add to v (3, ground) the velocity of host-frame point ch of kinematic segment s relative to
 * its host at rates u (nq): sum_j R_GH (kw_j x ch + kv_j) u_j */
void dyn_mkin_add_local_velocity(const dyn_mkin *K, int s, const double ch[3], const double *u,
                                 double v[3]);
/* the whole model's mass centre (3) and, vel Nullable, its velocity from the segments' mass
 * centres pos (nseg x 3) and velocities vel (nseg x 3): mass-weighted means (0 if massless) */
void dyn_mmodel_mass_center(const dyn_mmodel *mm, const double *pos, const double *vel,
                            double P[3], double V[3]);
/* per wrap use k < nwrap of the path's muscle: wrapping[k] 1 if it wraps at this pose, and
 * tangent (Nullable, nwrap x 6) its two tangent points in ground (NaN when it does not) */
void dyn_path_wrap_tangents(const dyn_path *pe, int nwrap, int *wrapping, double *tangent);
/* a segment's inertia (kg m^2, row-major) about its origin from the one about its mass centre:
 * I_o = I_com + m (|c|^2 E - c c^T), the form a body-origin engine takes */
void dyn_mseg_origin_inertia(const dyn_mseg *g, double Io[9]);
/* the slot of coordinate iq among joint J's own coordinates, -1 if J does not own it */
int dyn_mjoint_slot(const dyn_mjoint *J, int iq);
/* 1 if any coordinate has a restraint, minrestraint or maxrestraint function */
int dyn_mmodel_has_restraints(const dyn_mmodel *mm);
/* External load L (segment frame) as a spatial force on its segment's host body in ground:
 * force (N) and moment about the host origin (N m, the load's torque included). Returns the
 * host segment, or -1 when L names no segment of the model (the load is ignored). */
int dyn_segment_load_spatial(const dyn_mmodel *mm, const dyn_mkin *K, const dyn_segment_load *L,
                             double moment[3], double force[3]);

#ifdef __cplusplus
}
#endif

#endif
