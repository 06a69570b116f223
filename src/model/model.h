/* model.h -- the resolved model in plain C (no Simbody): coordinates, joints with their
 * mobilizer kinds, segments (kinematic ones with their host), muscles with resolved path
 * points; SIMM joint-chain kinematics with derivatives in q; one kinematics evaluation per q
 * shared by every path; muscle path geometry. The shim (c_api/shim/) builds the Simbody system
 * from a dyn_mmodel and calls these functions from its mobilizer and force elements.
 * docs/model-layer.md describes the data structures and the kinematic-segment treatment.
 * Internal: never installed. All quantities SI (m, kg, rad). */
#ifndef DYN_MODEL_H
#define DYN_MODEL_H

#include <stddef.h>

#include "dynsim_io.h"
#include "dynsim_model.h"
#include "muscle/muscle.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- rigid transforms ------------------------------------------------------------------- */

/* x_A = R x_B + p for frame B given in frame A; R row-major (3 x 3), p (3). */
typedef struct dyn_xform {
  double R[9];
  double p[3];
} dyn_xform;

void dyn_xform_identity(dyn_xform *X);
/* out = A * B (out may alias neither) */
void dyn_xform_compose(const dyn_xform *A, const dyn_xform *B, dyn_xform *out);
/* out = X * p (a point), out = R * v (a direction); out may not alias the input */
void dyn_xform_point(const dyn_xform *X, const double p[3], double out[3]);
void dyn_rot_apply(const double R[9], const double v[3], double out[3]);
/* rotation by angle (rad) about the unit axis u, row-major */
void dyn_rot_axis_angle(const double u[3], double angle, double R[9]);

/* ---- SIMM joint chains (docs/formats.md#jnt-joints) ------------------------------------------ */

/* One DOF of a joint: constant `value`, or value = scale_out * f(q[iq] * user_per_si). */
typedef struct dyn_mdof {
  int is_function;
  double value;           /* constant, SI */
  const dyn_function *f;  /* the function (owned by the jnt file) */
  int iq;                 /* model coordinate driving it */
  double user_per_si;     /* of that coordinate */
  double scale_out;       /* pi/180 for rotations, 1 for translations */
} dyn_mdof;

/* value, d/dq and d2/dq2 (q = the SI coordinate); q may be NULL for a constant DOF */
void dyn_mdof_eval(const dyn_mdof *d, const double *q, double *v, double *d1, double *d2);

/* Four elementary factors in `order` (0 translation, 1..3 rotation about axis[k-1]), body
 * fixed: X_FM = product of the factors; dof = tx ty tz r1 r2 r3. */
typedef struct dyn_chain {
  int order[4];
  double axis[3][3];  /* unit axes of r1, r2, r3 */
  dyn_mdof dof[6];
} dyn_chain;

/* One elementary factor of a walked chain (chain.c): rotation about or translation along dir
 * from origin (both in F), its value and derivatives, the coordinate driving it (-1 constant). */
typedef struct dyn_chain_factor {
  int rot;
  double dir[3];
  double origin[3];
  double v, v1, v2;
  int iq;
} dyn_chain_factor;
/* A chain walked at one q: its factors and X_FM, from which the H and HDot columns follow
 * without walking it again (a caller keeping it per q pays one walk for all three). */
typedef struct dyn_chain_walked {
  int nf;
  dyn_chain_factor f[6];
  dyn_xform X;
} dyn_chain_walked;

/* All chain functions take q indexed by model coordinate (only the chain's own entries are
 * read); q may be NULL for a chain of constants. */
void dyn_chain_transform(const dyn_chain *c, const double *q, dyn_xform *X_FM);
/* H columns for the coordinates iqs (n): cols (n x 6) = (angular, linear of M's origin) in F
 * per unit rate of each coordinate. */
void dyn_chain_jacobian(const dyn_chain *c, const double *q, const int *iqs, int n,
                        double *cols);
/* walk the chain at q once; then the columns from the walk (the same numbers as
 * dyn_chain_jacobian / dyn_chain_hdot at that q) */
void dyn_chain_walk(const dyn_chain *c, const double *q, dyn_chain_walked *w);
void dyn_chain_walked_jacobian(const dyn_chain_walked *w, const int *iqs, int n, double *cols);
void dyn_chain_walked_hdot(const dyn_chain_walked *w, const double *qdot, const int *iqs, int n,
                           double *cols);
/* both from one walk of the chain (the same numbers as the two calls); X_FM Nullable */
void dyn_chain_transform_jacobian(const dyn_chain *c, const double *q, const int *iqs, int n,
                                  dyn_xform *X_FM, double *cols);
/* d/dt of the H columns at q with coordinate rates qdot (indexed like q): cols (n x 6). */
void dyn_chain_hdot(const dyn_chain *c, const double *q, const double *qdot, const int *iqs,
                    int n, double *cols);
int dyn_chain_depends_on(const dyn_chain *c, int iq);
int dyn_chain_all_constant(const dyn_chain *c);

/* ---- the resolved model ----------------------------------------------------------------- */

typedef struct dyn_mq {
  const char *name;  /* the gencoord's (owned by the jnt file) */
  int gencoord;      /* index in jnt.gencoords */
  int joint;         /* model joint owning it */
  int rotational;
  double user_per_si;
  double range[2], default_value;  /* SI */
  int locked, clamped;
  const dyn_function *restraint, *min_restraint, *max_restraint;  /* Nullable */
} dyn_mq;

typedef struct dyn_mjoint {
  int jnt_index;       /* in jnt.joints */
  const char *name;
  dyn_joint_kind kind;
  int parent, child;   /* segments */
  int nq;              /* coordinates owned (<= 6: each is the identity DOF of one DOF) */
  int q[6];            /* model coordinates owned, mobility order */
  /* coupled mobilities (docs/model.md#coupled-coordinates): coordinates owned by another
   * joint that drive DOFs of this one. Mobility nq + k of its mobilizer is a copy of
   * coordinate shadow[k], held equal to it by a constraint; 0 for kinematic joints. */
  int nshadow;
  int shadow[6];
  dyn_chain chain;
  double pin_axis[3], pin_offset[3];  /* PIN: rotation axis in F, constant translation first */
} dyn_mjoint;

typedef struct dyn_mseg {
  const char *name;
  int parent_joint;  /* model joint whose child it is (-1 ground) */
  int kinematic;     /* pose given by a joint with no own coordinates (e.g. the patella) */
  int host;          /* segment whose body carries it (itself unless kinematic) */
  double mass_kg, com[3], inertia[9];  /* of the body: kinematic children lumped in */
  double lumped_mass_kg;               /* kinematic children's mass lumped here (always 0:
                                          a massive one gets a coupled body instead) */
} dyn_mseg;

typedef struct dyn_mrange {
  int iq;
  double lo_si, hi_si;
} dyn_mrange;

typedef struct dyn_mpoint {
  int segment;        /* as written */
  int host;           /* segment carrying it (kinematic segment -> its host) */
  double p[3];        /* constant coordinates in `segment` */
  const dyn_function *moving[3];  /* Nullable per coordinate */
  int moving_iq[3];
  int nrange;
  dyn_mrange *ranges; /* (nrange) active while every range holds */
  int line;
} dyn_mpoint;

/* A wrap object (docs/formats.md#wrap-objects): a surface fixed in a segment. Its frame W is
 * placed in the segment by X_SW; the surface is centred at W's origin (cylinder axis = W's z,
 * torus axis = W's z). */
typedef enum dyn_wrap_type {
  DYN_WRAPOBJ_SPHERE = 0, DYN_WRAPOBJ_CYLINDER, DYN_WRAPOBJ_ELLIPSOID, DYN_WRAPOBJ_TORUS
} dyn_wrap_type;

typedef struct dyn_mwrap {
  const char *name;     /* the jnt file's */
  dyn_wrap_type type;
  int segment, host;    /* segment as written; the body carrying it */
  dyn_xform X_SW;       /* wrap frame in the segment frame */
  double radius[3];     /* m: sphere/cylinder r; ellipsoid rx ry rz; torus r_in r_out */
  int quad_axis, quad_sign;  /* -1 0: all sides; else axis 0..2 of W and side +1/-1 */
  int active, method;   /* `active`; dyn_wrap_method */
  int line;
} dyn_mwrap;

/* one `wrapobject` line of a muscle */
typedef struct dyn_mwrapuse {
  int iw;      /* model wrap object */
  int method;  /* dyn_wrap_method actually used (the muscle's, else the object's) */
  int p1, p2;  /* 0-based point range (p1 < p2), or -1 -1: the whole path */
} dyn_mwrapuse;

typedef struct dyn_mmuscle {
  const char *name;
  int npoint;
  dyn_mpoint *points;  /* (npoint) */
  int nwrap;
  dyn_mwrapuse *wraps; /* (nwrap) in file order */
  dyn_muscle_info info;
  const dyn_msl_muscle *src;
  const dyn_function *tendon, *active, *passive, *fv, *excitation;  /* passive..: Nullable */
  int excitation_iq;   /* -1: time abscissa */
  /* Two coordinate lists, ascending (resolve.c muscle_coords;
   * docs/model-layer.md#per-muscle-coordinates). coord: the coordinates that move any of the
   * path's points -- those whose joint a point's, wrap object's or kinematic segment's host
   * body is distal to, the coordinates of its moving points, of its conditional points'
   * ranges, of the kinematic joints carrying its points, and coupled mobilities; off it the
   * moment arms are exactly 0 and skipping it changes no bit. cross: the subset the length
   * depends on -- a coordinate turning every host body together moves the path rigidly, its
   * moment arm is 0 up to round-off -- for the Jacobian's sparsity. */
  int ncoord;
  int *coord;          /* (ncoord) */
  int ncross;
  int *cross;          /* (ncross) */
} dyn_mmuscle;

typedef struct dyn_mmodel {
  int nq, njoint, nseg, nmuscle, ground;
  dyn_mq *q;            /* (nq) */
  dyn_mjoint *joint;    /* (njoint) in build order: parents first */
  dyn_mseg *seg;        /* (nseg) same order as jnt.segments */
  dyn_mmuscle *muscle;  /* (nmuscle) */
  char *distal;         /* (njoint x nseg): segment s is distal to joint j (incl. its child) */
  double gravity[3];    /* m/s^2 */
  int nshadow;          /* coupled mobilities over all joints (0: no constraints) */
  int max_points;       /* largest muscle point count plus 2 per wrap object it uses */
  int nwrap;
  dyn_mwrap *wrap;      /* (nwrap) every wrap object of the jnt file, same order */
} dyn_mmodel;

/* Resolve a read joint file (and muscle file, Nullable) into m (zeroed first). On failure
 * returns the status with err (Nullable) naming file:line, and m holds nothing to free. The
 * files must outlive m (names and functions point into them). */
dyn_status dyn_mmodel_resolve(dyn_mmodel *m, const dyn_jnt_file *j, const dyn_msl_file *f,
                              dyn_error *err);
void dyn_mmodel_free(dyn_mmodel *m);
/* restraint generalized forces tau (nq, N m or N) at q (nq, SI), docs/formats.md#jnt-gencoords */
void dyn_mmodel_restraints(const dyn_mmodel *m, const double *q, double *tau);

/* ---- rules about a state (state.c) ------------------------------------------------------ */

/* the muscle-model parameters of muscle M under `law` */
dyn_muscle_params dyn_mmuscle_params(const dyn_mmuscle *M, dyn_muscle_law law);
/* docs/formats.md#jnt-gencoords: DYN_ERR_STEP (err Nullable) if a coordinate is not finite or left
 * its range on a side without a restraint at time t_s; q (nq, SI) */
dyn_status dyn_mmodel_check_ranges(const dyn_mmodel *m, const double *q, double t_s,
                                   dyn_error *err);
/* "name = value (rate value), ..." in user units into buf (n bytes) */
void dyn_mmodel_describe_state(const dyn_mmodel *m, const double *q, const double *u, char *buf,
                               size_t n);
/* The engine's state layout (docs/model.md#coupled-coordinates): u0 (njoint) the first state
 * index of each joint's mobilizer (< 0: none, e.g. kinematic), whose mobilities are its own
 * coordinates, then its coupled copies. Into q_uindex (nq) each coordinate's state index; into
 * copies (2 x m->nshadow) each copy's state index and the coordinate it copies, joint order. */
void dyn_mmodel_state_index(const dyn_mmodel *m, const int *u0, int *q_uindex, int *copies);
/* Coupled copy k of m (0 <= k < m->nshadow, joint order), held equal to its coordinate by a
 * constraint: the joint carrying it and its mobility there (after the joint's own), the joint
 * owning the coordinate and the coordinate's mobility there */
void dyn_mmodel_copy(const dyn_mmodel *m, int k, int *joint, int *slot, int *owner, int *own);

/* ---- one kinematics evaluation per q ----------------------------------------------------- */

/* Every segment pose and the coordinate twists at one q, computed once (dyn_mkin_eval) and
 * shared by all muscle paths, poses and loads of one force evaluation. */
typedef struct dyn_mkin {
  int nq, nseg, valid;
  double *q;         /* (nq) the q it holds */
  dyn_xform *X_G;    /* (nseg) segment frame in ground */
  dyn_xform *X_GH;   /* (nseg) its host body's frame in ground */
  dyn_xform *X_HS;   /* (nseg) segment in host (identity unless kinematic) */
  /* (nseg x nq x 3) twist of a kinematic segment relative to its host, host frame at the host
   * origin: a point p_H fixed in it moves dp_H/dq_j = kw x p_H + kv */
  double *kw, *kv;
  /* (nq x 3) coordinate twists in ground at the ground origin: a point P on a body distal to
   * coordinate j moves dP/dq_j = tw_w x P + tw_v */
  double *tw_w, *tw_v;
  /* (njoint x 6 x 3) the same twist for joint ij's coupled mobility k (coordinate
   * joint[ij].shadow[k]), for points on bodies distal to joint ij */
  double *sw_w, *sw_v;
} dyn_mkin;

dyn_status dyn_mkin_init(dyn_mkin *K, const dyn_mmodel *m);
void dyn_mkin_free(dyn_mkin *K);
/* 1 if K already holds exactly this q (nq) */
int dyn_mkin_holds(const dyn_mkin *K, const dyn_mmodel *m, const double *q);
/* evaluate at q (nq); returns at once when K already holds this q. X_body (nseg) Nullable: the
 * poses in ground of the segments that are bodies (kinematic entries ignored), as an engine
 * computed them; NULL composes the joint chains from the ground out. */
void dyn_mkin_eval(dyn_mkin *K, const dyn_mmodel *m, const double *q, const dyn_xform *X_body);
/* only the poses of dyn_mkin_eval (X_G, X_GH, X_HS, the same values), without the twists,
 * for callers that need no moment arms or point motions (inverse dynamics' rotations and
 * reactions); K is left not valid, so a later dyn_mkin_eval at any q evaluates in full.
 * X_body may be K->X_G itself (the bodies' poses written there first). */
void dyn_mkin_eval_poses(dyn_mkin *K, const dyn_mmodel *m, const double *q,
                         const dyn_xform *X_body);

/* ---- muscle path geometry (docs/formats.md#msl-path-points) ---------------------------------- */

/* One muscle's active path at one q. Capacity from the model (dyn_path_init). */
typedef struct dyn_path {
  int nq, n;         /* coordinates; active points */
  int im;            /* the muscle dyn_path_eval evaluated */
  int ncoord;        /* its coordinate list (dyn_mmuscle.coord; all nq for a hand-built
                        model without one): dlocal rows hold only these coordinates */
  const int *coord;  /* (ncoord) Nullable: 0 .. nq-1 */
  double *pts_G;     /* (n x 3) active points in ground */
  double *pts_host;  /* (n x 3) in their host body frame */
  int *host;         /* (n) host segments */
  int *index;        /* (n) index into the muscle's points */
  double *dlocal;    /* (n x nq x 3) motion of each point relative to its host body per unit
                        dq_j, in ground (moving points, kinematic segments); a row is valid
                        only where local[k] is 1, and there only for j in coord */
  int *local;        /* (n) 1 if point k moves relative to its host body (dlocal row set),
                        0 for a fixed point on a body (its row is zero and is not written) */
  int *segq, *nsegq; /* (nseg x nq), (nseg): the coordinates j whose joint segment s is
                        distal to (m->distal), ascending; from dyn_path_init */
  double length;     /* m */
  double *dp;        /* (nq x 3) scratch: a moving point's coordinates per unit dq_j */
  /* wrapping (wrap.c): tangent points are points of the path too, fixed in the wrap object's
   * segment, with index -1 */
  int *wrapuse;      /* (n) the muscle's wrap use a tangent point belongs to, -1 for points */
  double *arc;       /* (n) > 0: the piece from point k to k+1 is this surface arc (m), not
                        the straight chord (their hosts are equal, so it carries no force) */
} dyn_path;

dyn_status dyn_path_init(dyn_path *pe, const dyn_mmodel *m);
void dyn_path_free(dyn_path *pe);
int dyn_point_active(const dyn_mpoint *P, const double *q);
/* K must hold q (dyn_mkin_eval) */
void dyn_path_eval(const dyn_mmodel *m, const dyn_mkin *K, int im, const double *q,
                   dyn_path *pe);
/* wrap.c: add the wrap objects of muscle im to the active points in pe (dyn_path_eval calls
 * it), tangent points inserted, pe->length recomputed. */
void dyn_wrap_path(const dyn_mmodel *m, const dyn_mkin *K, int im, dyn_path *pe);
/* One wrap object against one straight piece from P to S, both in the wrap frame: 1 if it
 * wraps, with the tangent points T1 (from P) and T2 (toward S) and the surface length *arc
 * between them; 0 if the piece stays straight (it clears the surface, or an end is inside).
 * DYN_WRAPOBJ_ELLIPSOID with equal radii is the sphere; other ellipsoids are solved by geodesic
 * shooting (wrap.c) and ignore the quadrant (resolve.c refuses one). */
int dyn_wrap_solve(const dyn_mwrap *w, const double P[3], const double S[3], double T1[3],
                   double T2[3], double *arc);
/* g = dL/dP_k (3): unit vectors along the path, e_{k-1} - e_k (arc pieces skipped) */
void dyn_path_gradient(const dyn_path *pe, int k, double g[3]);
/* moment arms r = -dL/dq (nq, m or dimensionless); every entry is written, those outside the
 * muscle's coordinate list (dyn_mmuscle.coord) are exactly +0 */
void dyn_path_moment_arms(const dyn_mmodel *m, const dyn_mkin *K, const dyn_path *pe,
                          double *r);
/* generalized forces of tension F (N) from the points' motion relative to their bodies, added
 * to tau (nq): with the point forces on the bodies they make Q = F r exactly */
void dyn_path_local_forces(const dyn_path *pe, double F, double *tau);

/* ---- per-muscle geometry cache (path.c) -------------------------------------------------- */

/* Each muscle's path length and moment arms, kept with the q they were computed at over the
 * muscle's coordinate list (dyn_mmuscle.coord): its path depends on no other coordinate, so
 * while those are unchanged (a difference quotient over a u, or over a q the muscle does not
 * depend on) the kept numbers are the ones dyn_path_eval and dyn_path_moment_arms would give,
 * bit for bit. */
typedef struct dyn_marms {
  int nmuscle, nq;
  char *valid;     /* (nmuscle) */
  double *key;     /* (nmuscle x nq) q over the muscle's list, packed */
  double *length;  /* (nmuscle) m */
  double *r;       /* (nmuscle x nq) moment arms, every coordinate */
} dyn_marms;

dyn_status dyn_marms_init(dyn_marms *C, const dyn_mmodel *m);
void dyn_marms_free(dyn_marms *C);
/* muscle im's kept length and moment arms (r, nq) if they were computed at q (nq) over its
 * coordinate list; NULL otherwise (then compute and dyn_marms_put them) */
const double *dyn_marms_get(const dyn_marms *C, const dyn_mmodel *m, int im, const double *q,
                            double *length);
/* keep muscle im's length and moment arms r (nq) at q */
void dyn_marms_put(dyn_marms *C, const dyn_mmodel *m, int im, const double *q, double length,
                   const double *r);

/* ---- path forces on bodies (force.c) ----------------------------------------------------- */

/* One point force of a muscle's tension: on host segment `host`, the force f (N, ground) and
 * its moment about the host body's origin (N m, ground). */
typedef struct dyn_point_force {
  int host;
  double moment[3];
  double f[3];
} dyn_point_force;

/* Tension F (N) along the evaluated path pe as point forces: each piece k -> k+1 whose ends
 * lie on different hosts pulls point k toward k+1 by F e and point k+1 back by -F e (e the
 * unit vector along the piece); pieces on one host carry no net force
 * (docs/formats.md#msl-path-points). K holds the path's q (the host origins). Writes the forces
 * in piece order, the k end first, into out (capacity 2 (pe->n - 1)); returns their number. */
int dyn_path_point_forces(const dyn_path *pe, const dyn_mkin *K, double F, dyn_point_force *out);

/* The net force (N, ground) tension F applies through pe to the segment set `in` (nseg flags):
 * the pull on each inside end of a piece that crosses the set's boundary. */
void dyn_path_pull(const dyn_path *pe, double F, const char *in, double out[3]);

/* Gravity on segment s's body at K as one spatial force (docs/model.md#integrators): the
 * force m g (N, ground) at the mass centre and its moment about the body's origin (N m,
 * ground), as Simbody's gravity element applies it. Returns 0 and writes nothing for a
 * kinematic or massless segment (a kinematic segment's mass is lumped in its host). */
int dyn_gravity_force(const dyn_mmodel *mm, const dyn_mkin *K, int s, double moment[3],
                      double f[3]);

/* ---- joint reactions (reaction.c, docs/model.md#reactions) ------------------------------- */

/* Joint ij's reaction and its decomposition (gravity, inertial, muscle and external parts),
 * all in the parent segment's frame, from what the engine computed at one state: rf (6, Nullable:
 * a joint without a mobilizer, zero) the reaction on the child at the joint's M frame, moment
 * then force, in ground; a_com (nseg x 3) each segment's mass-centre acceleration in ground
 * (read for the massive non-kinematic segments only); K the kinematics at q. tension
 * (nmuscle, N; Nullable: none): the path of each nonzero tension is evaluated at K into path
 * (scratch from dyn_path_init, untouched without tensions) and pulls on the distal set; only
 * K's poses are read otherwise. loads (nload, Nullable) the external loads. muscle_part
 * Nullable (nmuscle x 3): each muscle's part. */
void dyn_joint_reaction_split(const dyn_mmodel *mm, const dyn_mkin *K, const double *q, int ij,
                              const double *rf, const double *a_com, const double *tension,
                              const dyn_segment_load *loads, int nload, dyn_path *path,
                              dyn_reaction *out, double *muscle_part);
/* Every mobilized body's reaction by the free-body method (docs/model.md#reactions), nb bodies
 * of an engine's tree, body 0 the ground and parent[b] < b: own (nb x 6, moment then force, in
 * ground at the body's origin) each body's M a + gyroscopic force - applied forces at the
 * prescribed accelerations, o (nb x 3) the body origins and mo (nb x 3) each body's M frame
 * origin from its own origin, in ground. sum (nb x 6, scratch) the subtree sums at the body
 * origins; rf (nb x 6; entry 0 untouched) each body's reaction from its parent, at its M frame,
 * in ground (calcMobilizerReactionForces' convention). */
void dyn_reactions_free_body(int nb, const int *parent, const double *o, const double *mo,
                             const double *own, double *sum, double *rf);

/* ---- ground welds (reaction.c, docs/model.md#ground-welds) -------------------------------- */

/* The segments welded to the ground segment, directly or through a chain of welds, which an
 * engine may make part of its ground: welded (nseg) 1 for each, X (nseg) its fixed pose in
 * ground there (other entries untouched). Returns how many. */
int dyn_mmodel_ground_welds(const dyn_mmodel *mm, char *welded, dyn_xform *X);
/* The applied forces on each welded segment s at K (own, nseg x 6, moment about s's origin
 * then force, in ground; other entries untouched): gravity when `gravity`, the point forces of
 * the nonzero tensions (nmuscle, Nullable; paths evaluated into path, scratch from
 * dyn_path_init) and the loads (nload, Nullable) on s or the kinematic segments it hosts.
 * DYN_ERR_NOMEM if the point forces' scratch cannot be had. */
dyn_status dyn_ground_weld_loads(const dyn_mmodel *mm, const char *welded, const dyn_mkin *K,
                                 const double *q, int gravity, const double *tension,
                                 const dyn_segment_load *loads, int nload, dyn_path *path,
                                 double *own);
/* The reaction of each joint whose child is welded (rf, njoint x 6, at the child's origin,
 * moment then force, in ground; rf holds every other joint's on entry, as an engine gave
 * them): the welded segments do not move, so it is what the joints from welded segments
 * distal to it to bodies transmit (their rf) less the applied forces own on those welded
 * segments, all moved to the child's origin (docs/model.md#ground-welds). */
void dyn_reactions_ground_welds(const dyn_mmodel *mm, const char *welded, const dyn_mkin *K,
                                const double *own, double *rf);

#ifdef __cplusplus
}
#endif

#endif
