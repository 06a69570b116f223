/* dynsim_model.h -- models (immutable) and simulations (mutable), included by dynsim.h.
 *
 * Coordinates: one generalized coordinate per SIMM gencoord that is the identity DOF of a
 * joint, in joint-file order of first use; q in rad (rotational) or m, u = dq/dt.
 * Muscles: file order of the .msl (defaultmuscle excluded).
 * Arrays go through caller buffers with explicit lengths; shapes are written (nq), (nmuscle x nq)
 * (row-major). A wrong length returns DYN_ERR_BAD_ARG.
 */
#ifndef DYNSIM_MODEL_H
#define DYNSIM_MODEL_H

#include "dynsim.h" /* dyn_status, dyn_error, DYN_API; dynsim.h includes this file at its end */

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================================== */
/* model                                                                                     */

struct dyn_function; /* dynsim_io.h */
typedef struct dyn_model dyn_model;

/* CONSTRUCTOR. Load a SIMM joint file and (Nullable) muscle file and assemble the model.
 * Returns NULL on failure with err (Nullable) filled: file, line, message.
 * Destroy with dyn_model_destroy after every sim of it is destroyed. */
DYN_API dyn_model *dyn_model_load(const char *jnt_path, const char *msl_path, dyn_error *err);
/* DESTRUCTOR. NULL is a no-op. */
DYN_API void dyn_model_destroy(dyn_model *m);

/* METHODS: the warnings of the model's files (joint file first, then muscle file), each with
 * its file, line (0 when none applies) and text, e.g. "gencoord q: default_value 120 is outside
 * its range [-90, 90] (used as given)". Count: 0 for NULL. dyn_model_warning fills the
 * Nullable outputs (strings owned by the model) and returns DYN_OK, or DYN_ERR_BAD_ARG if m is
 * NULL or i is not in [0, count). */
DYN_API int dyn_model_warning_count(const dyn_model *m);
DYN_API dyn_status dyn_model_warning(const dyn_model *m, int i, const char **file, int *line,
                             const char **text);

/* METHODS: sizes and names. Names are owned by the model. */
DYN_API int dyn_model_nq(const dyn_model *m);
DYN_API int dyn_model_nsegment(const dyn_model *m);
DYN_API int dyn_model_njoint(const dyn_model *m);
DYN_API int dyn_model_nmuscle(const dyn_model *m);
DYN_API const char *dyn_model_q_name(const dyn_model *m, int iq); /* NULL if out of range */
DYN_API const char *dyn_model_segment_name(const dyn_model *m, int iseg);
DYN_API const char *dyn_model_joint_name(const dyn_model *m, int ijoint);
DYN_API const char *dyn_model_muscle_name(const dyn_model *m, int imuscle);
DYN_API int dyn_model_find_q(const dyn_model *m, const char *name);        /* -1 if absent */
DYN_API int dyn_model_find_segment(const dyn_model *m, const char *name);
DYN_API int dyn_model_find_muscle(const dyn_model *m, const char *name);

/* Gencoord facts. Nullable out-pointers. */
typedef struct dyn_q_info {
  int rotational;        /* 1: rad, 0: m */
  double user_per_si;    /* file unit per SI unit: 180/pi (rotational) or 1; always positive,
                            since the coordinate is the gencoord itself (a slope -1 identity
                            DOF is handled inside the joint) */
  double range[2];       /* SI */
  double default_value;  /* SI */
  int locked, clamped;
  int joint;             /* joint whose mobilizer owns it */
} dyn_q_info;
DYN_API dyn_status dyn_model_get_q_info(const dyn_model *m, int iq, dyn_q_info *info);

/* Segment inertial properties (patella mass handling: see models/README.md). */
typedef struct dyn_segment_info {
  double mass_kg;
  double com_m[3];      /* in the segment frame */
  double inertia[9];    /* kg m^2 about the COM, segment axes, row-major */
  int parent_joint;     /* joint whose child it is, -1 for ground */
  int kinematic;        /* 1 if its pose is a function of another joint's gencoord only
                           (e.g. the patella): no mobilizer of its own */
} dyn_segment_info;
DYN_API dyn_status dyn_model_get_segment_info(const dyn_model *m, int iseg, dyn_segment_info *info);

/* WELD: no coordinate, constant transform; PIN: one rotation about a fixed axis, nothing else
 * moving; CUSTOM: any other joint with own coordinates (SIMM joint kinematics); KINEMATIC: no
 * own coordinate, moved by another joint's gencoord (e.g. the patella). SLIDER is reserved and
 * never produced: a joint with one translational coordinate is CUSTOM. */
typedef enum dyn_joint_kind {
  DYN_JOINT_WELD = 0, DYN_JOINT_PIN, DYN_JOINT_SLIDER, DYN_JOINT_CUSTOM, DYN_JOINT_KINEMATIC
} dyn_joint_kind;
typedef struct dyn_joint_info {
  dyn_joint_kind kind;  /* mobilizer used */
  int parent, child;    /* segments */
  int nmobility;        /* coordinates owned */
  int first_q;          /* index of its first coordinate, -1 if none */
} dyn_joint_info;
DYN_API dyn_status dyn_model_get_joint_info(const dyn_model *m, int ijoint, dyn_joint_info *info);
/* Human-readable joint kind: "weld", "pin", "slider", "custom", "kinematic". */
DYN_API const char *dyn_joint_kind_name(dyn_joint_kind kind);

typedef enum dyn_muscle_law {
  DYN_MUSCLE_SIMM4 = 0,   /* SIMM/Pipeline model 4 (and the lab's model 8),
                             docs/model.md#muscle-model-4 */
  DYN_MUSCLE_THELEN2003 = 1, /* Thelen 2003 with the paper's / OpenSim Thelen2003Muscle class
                                constants (docs/muscle-laws.md) */
  DYN_MUSCLE_THELEN2003_GAIT2392 = 2 /* the same equations with the constants written in the
                                OpenSim gait2392 model files */
} dyn_muscle_law;
/* "simm4", "thelen2003", "thelen2003-gait2392"; NULL if unknown. */
DYN_API const char *dyn_muscle_law_name(dyn_muscle_law law);
/* Parse a law name as above; -1 if unknown. */
DYN_API int dyn_muscle_law_from_name(const char *name);

typedef struct dyn_muscle_info {
  double max_force_N, opt_fiber_length_m, tendon_slack_length_m, pennation_rad;
  double max_contraction_velocity;   /* L0/s */
  double timescale_s, activation1, activation2, damping;
  int model;                         /* file muscle_model */
  dyn_muscle_law law;
  int has_pulse; double onset_s, offset_s, level;  /* onset/offset/level excitation */
  int npoint;
  int nwrap;  /* its `wrapobject` lines; its path at a pose has at most npoint + 2 nwrap points
                 (dyn_model_calc_muscle_path: tangent points included) */
} dyn_muscle_info;
DYN_API dyn_status dyn_model_get_muscle_info(const dyn_model *m, int imuscle,
                                             dyn_muscle_info *info);

/* Gravity vector in ground, m/s^2 (3). */
DYN_API dyn_status dyn_model_get_gravity(const dyn_model *m, double g[3]);

/* METHOD. Muscle-tendon lengths (nmuscle, m) and moment arms r = -dL/dq (nmuscle x nq, m or
 * dimensionless for translational q) at pose q (nq). Nullable: r. Thread-safe. */
DYN_API dyn_status dyn_model_calc_muscle_geometry(const dyn_model *m, const double *q, int nq,
                                                  double *lmt, int nmuscle, double *r,
                                                  dyn_error *err);

/* METHOD. Mechanical energy at the state (q, u) (nq each, SI), docs/model.md#energy-and-mass-centres:
 * energy[0] kinetic energy of every body (J); [1] gravitational potential -sum m_b g . c_b (J,
 * c_b the mass centres in ground, zero at the ground origin); [2] restraint potential (J):
 * per coordinate minus the integral of its restraint generalized force from its default value
 * to q (Gauss-Legendre quadrature); [3] their sum. Thread-safe. */
DYN_API dyn_status dyn_model_calc_energy(const dyn_model *m, const double *q, const double *u,
                                         int nq, double energy[4], dyn_error *err);

/* METHOD. Mass centres in ground at (q, u) (nq each, SI): pos and vel ((nsegment + 1) x 3, m
 * and m/s): row s the mass centre of segment s (its origin for a massless one), the last row
 * the whole body's. u Nullable (then vel is not written); vel Nullable. Thread-safe. */
DYN_API dyn_status dyn_model_calc_mass_centers(const dyn_model *m, const double *q,
                                               const double *u, int nq, double *pos,
                                               double *vel, int nsegment, dyn_error *err);

/* METHOD. Pose of every segment in ground at q (nq): pos (nsegment x 3, m) of the segment
 * origin, rot (nsegment x 9, row-major R_ground_segment). Thread-safe. */
DYN_API dyn_status dyn_model_calc_segment_poses(const dyn_model *m, const double *q, int nq,
                                                double *pos, double *rot, int nsegment,
                                                dyn_error *err);

/* METHOD. Active path points of muscle im at q, in ground (max_points x 3, m), with the tangent
 * points of its wrap objects in path order; *npoint gets the count. DYN_ERR_BAD_ARG if
 * max_points is too small (npoint + 2 nwrap of dyn_muscle_info always suffices). */
DYN_API dyn_status dyn_model_calc_muscle_path(const dyn_model *m, const double *q, int nq, int im,
                                              double *pts, int max_points, int *npoint,
                                              dyn_error *err);

/* The wrap object named by `wrapobject` line k (0 .. nwrap-1) of muscle im, or NULL. */
DYN_API const char *dyn_model_muscle_wrap_name(const dyn_model *m, int im, int k);
/* METHOD. The wrap objects of muscle im at q (docs/formats.md#wrap-objects): wrapping (nwrap)
 * 1 where line k's object wraps the path at q, else 0; tangent (nwrap x 6, m, Nullable) its
 * two tangent points in ground, where the path meets and leaves the surface, NAN when not
 * wrapping. nwrap must be the muscle's (dyn_muscle_info). */
DYN_API dyn_status dyn_model_calc_muscle_wraps(const dyn_model *m, const double *q, int nq,
                                               int im, int *wrapping, double *tangent, int nwrap,
                                               dyn_error *err);

/* ---------------------------------------------------------------------------------------- */
/* external loads (docs/formats.md#ktx-element-names: `<segment>_force` and `<segment>_torque`
 * kinetics elements)     */

/* A load on a segment: a force applied at a point plus a free torque, all in the SEGMENT's own
 * frame, the point measured from the segment origin (not the mass centre). */
typedef struct dyn_segment_load {
  int segment;          /* segment index; the ground segment takes no load */
  double point_m[3];    /* application point, m, segment frame */
  double force_N[3];    /* force, N, segment frame */
  double torque_Nm[3];  /* free torque, N m, segment frame */
} dyn_segment_load;

/* ---------------------------------------------------------------------------------------- */
/* inverse dynamics on arrays (no files)                                                     */

typedef struct dyn_inverse_def {
  int include_gravity;       /* default 1 */
  int include_restraints;    /* gencoord restraint torques, default 1 */
  const double *muscle_force_N; /* Nullable (nframe x nmuscle): muscle tensions applied as
                                   point forces along their paths; NULL = muscles off */
  const struct dyn_segment_load *loads; /* Nullable (nframe x nload): external loads applied */
  int nload;                    /* loads per frame */
  int reaction_joint;           /* joint whose reaction load to compute, -1 = none (default) */
  struct dyn_reaction *reactions; /* Nullable (nframe): reaction of reaction_joint per frame,
                                   with the torques tau applied as mobility forces */
  int internal_magic;
} dyn_inverse_def;
DYN_API dyn_inverse_def dyn_inverse_def_default(void);

struct dyn_reaction; /* below */
/* METHOD. tau (nframe x nq) = M(q) udot + C(q,u) - applied generalized forces: the joint
 * torques (N m, N) that reproduce the motion q, u, udot (each nframe x nq, SI). Nullable: def
 * (defaults). Thread-safe: the call borrows the System the model kept from its assembly at
 * load when no other call has it, else builds its own. */
DYN_API dyn_status dyn_model_calc_inverse_dynamics(const dyn_model *m, const dyn_inverse_def *def,
                                                   int nframe, const double *q, const double *u,
                                                   const double *udot, int nq, double *tau,
                                                   dyn_error *err);

/* ---------------------------------------------------------------------------------------- */
/* GCV smoothing splines (Woltring's GCVSPL as ported in Simbody's SplineFitter;
 * docs/model.md#gcv-smoothing)     */

/* The smoothing parameter of a quintic (M = 3) GCVSPL spline that acts as a -3 dB low-pass at
 * cutoff_hz for samples dt_s apart: p = (sqrt(2) - 1) / (dt_s (2 pi cutoff_hz)^6); 0 (an
 * interpolating spline) when cutoff_hz <= 0. */
DYN_API double dyn_gcv_smoothing_parameter(double cutoff_hz, double dt_s);

/* METHOD. Fit the quintic smoothing spline to f->x, f->y (n >= 6, x strictly increasing) with
 * the cut-off of docs/model.md#gcv-smoothing (dt = x[1] - x[0]); fills f->coef (n x 6 Taylor
 * coefficients), sets f->kind = DYN_FUNC_GCV and f->cutoff_hz. dyn_function_eval then evaluates it
 * (linear extrapolation outside the knots). */
DYN_API dyn_status dyn_function_fit_gcv(struct dyn_function *f, double cutoff_hz, dyn_error *err);

/* ======================================================================================== */
/* simulation                                                                                */

typedef struct dyn_sim dyn_sim;

/* Excitation callback (A10): fill e (nmuscle, 0..1) at time t_s; return 0 on success. */
typedef int (*dyn_excitation_fn)(double t_s, int nmuscle, double *e, void *user_data);
/* External load callback: fill loads (nload, segment index included) at t_s; return 0. */
typedef int (*dyn_load_fn)(double t_s, int nload, struct dyn_segment_load *loads, void *user_data);
/* Applied generalized force callback: tau (nq, N m or N) at t_s, q, u; return 0 on success. */
typedef int (*dyn_torque_fn)(double t_s, int nq, const double *q, const double *u, double *tau,
                             void *user_data);

typedef enum dyn_integrator {
  DYN_INTEGRATOR_CVODE = 0,     /* SUNDIALS CVODE, BDF + Newton + dense (default) */
  DYN_INTEGRATOR_RK_MERSON = 1, /* Simbody explicit Runge-Kutta-Merson */
  DYN_INTEGRATOR_CPODES = 2     /* Simbody's CPodes, BDF */
} dyn_integrator;
/* "cvode", "rk_merson", "cpodes"; NULL for an unknown value. */
DYN_API const char *dyn_integrator_name(dyn_integrator integ);
/* Parse a name as above; returns -1 if unknown. */
DYN_API int dyn_integrator_from_name(const char *name);

/* Which passive fibre force balances the tendon in the initial static equilibrium of SIMM
 * model-4 muscles (Thelen muscles always use their own law). */
typedef enum dyn_equilibrium {
  DYN_EQUILIBRIUM_MODEL = 0,    /* the dynamics' own passive law e^{8(l-1)}/e^4: the initial state
                                   is a rest point of the fibre dynamics (default) */
  DYN_EQUILIBRIUM_PIPELINE = 1  /* the muscle file's passive curve, as the Pipeline's inits.c
                                   (docs/model.md#muscle-model-4 item 7); a muscle without a clean
                                   root there falls back to MODEL and counts
                                   DYN_WARN_EQUILIBRIUM_FALLBACK */
} dyn_equilibrium;

typedef struct dyn_sim_def {
  dyn_integrator integrator;     /* default CVODE */
  double accuracy;               /* relative tolerance, default 1e-6 */
  double max_step_s;             /* internal step cap, s; 0 = none */
  int muscles;                   /* 1 = muscles active (default), 0 = ignore them */
  dyn_excitation_fn excitation;  /* Nullable: NULL = the muscle file's excitations */
  dyn_torque_fn torque;          /* Nullable: extra applied generalized forces */
  dyn_load_fn load;              /* Nullable: external segment loads ... */
  int nload;                     /* ... this many of them */
  void *user_data;               /* passed to the three callbacks above */
  const double *q0, *u0;         /* Nullable (nq): initial state, SI; NULL = defaults / 0 */
  const double *a0;              /* Nullable (nmuscle): initial activations; NULL = 0 or the
                                    excitation at t0 (model 4 rule: a = 0) */
  double t0_s;                   /* start time, default 0 */
  int enforce_ranges;            /* stop with DYN_ERR_STEP when a q leaves its range with no
                                    restraint on that side (docs/formats.md#jnt-gencoords); default
                                    1 */
  const dyn_muscle_law *muscle_law; /* Nullable (nmuscle): contraction dynamics per muscle;
                                    NULL = the muscle file's (SIMM model 4/8) */
  int cvode_dq_jacobian;         /* CVODE only: 1 = CVODE's own difference-quotient Newton
                                    matrix, solved densely, instead of the structured Jacobian
                                    (solved sparsely from 64 states on); the solution is the
                                    same within the tolerance, only convergence changes;
                                    default 0 */
  const double *discontinuity_s; /* Nullable (ndiscontinuity): times, s, at which the callbacks'
                                    outputs jump (pulse edges of an excitation callback, rows of
                                    step-interpolated torques); the integrator stops exactly at
                                    each, evaluating the inputs as their left limit on the way,
                                    and restarts from the same state. The muscle file's pulse
                                    edges and time step-function knots are added by the sim when
                                    `excitation` is NULL. Copied at create; any order. */
  int ndiscontinuity;
  dyn_equilibrium equilibrium;   /* initial fibre lengths of SIMM model-4 muscles, default
                                    DYN_EQUILIBRIUM_MODEL (docs/muscle-laws.md) */
  int internal_magic;
} dyn_sim_def;
DYN_API dyn_sim_def dyn_sim_def_default(void);

/* CONSTRUCTOR. Build a simulation (own Simbody System and State) of model m. Initial fiber
 * lengths come from static equilibrium. NULL on failure, err filled. The model must outlive
 * the sim. */
DYN_API dyn_sim *dyn_sim_create(const dyn_model *m, const dyn_sim_def *def, dyn_error *err);
/* DESTRUCTOR. NULL is a no-op. */
DYN_API void dyn_sim_destroy(dyn_sim *s);

/* METHOD. Advance by dt_s (> 0). On failure the sim stays at its last good time and
 * dyn_sim_error(s) tells the time and state that failed. */
DYN_API dyn_status dyn_sim_step(dyn_sim *s, double dt_s);
/* Error detail of the last failing call on s; valid until the next call on s. */
DYN_API const dyn_error *dyn_sim_error(const dyn_sim *s);
/* Number of warnings of one kind since creation. */
DYN_API long dyn_sim_warning_count(const dyn_sim *s, dyn_warning w);

DYN_API double dyn_sim_time_s(const dyn_sim *s);
DYN_API dyn_status dyn_sim_get_q(const dyn_sim *s, double *q, int nq);    /* (nq) */
DYN_API dyn_status dyn_sim_get_u(const dyn_sim *s, double *u, int nq);    /* (nq) */
DYN_API dyn_status dyn_sim_get_udot(dyn_sim *s, double *udot, int nq);    /* (nq) realizes accel. */
/* Set state; invalidates derived quantities; fiber lengths are NOT re-equilibrated unless
 * dyn_sim_equilibrate_muscles is called. */
DYN_API dyn_status dyn_sim_set_q(dyn_sim *s, const double *q, int nq);
DYN_API dyn_status dyn_sim_set_u(dyn_sim *s, const double *u, int nq);
DYN_API dyn_status dyn_sim_set_activation(dyn_sim *s, const double *a, int nmuscle);
DYN_API dyn_status dyn_sim_set_fiber_length(dyn_sim *s, const double *lm, int nmuscle);
DYN_API dyn_status dyn_sim_equilibrate_muscles(dyn_sim *s);

/* Per-muscle outputs at the current state, each (nmuscle). */
typedef struct dyn_muscle_state {
  double e;      /* excitation */
  double a;      /* activation */
  double lm;     /* fiber length, m */
  double vm;     /* fiber velocity, m/s */
  double lmt;    /* musculotendon length, m */
  double F;      /* tendon force, N */
} dyn_muscle_state;
DYN_API dyn_status dyn_sim_get_muscle_states(dyn_sim *s, dyn_muscle_state *ms, int nmuscle);
/* Moment arms at the current state (nmuscle x nq). */
DYN_API dyn_status dyn_sim_get_moment_arms(dyn_sim *s, double *r, int nmuscle, int nq);

/* CVODE's counters since the integrator last started: at creation, or at the first step after
 * a dyn_sim_set_* call. */
typedef struct dyn_cvode_stats {
  long steps;                /* internal steps taken */
  long rhs;                  /* right-hand-side evaluations by the integrator */
  long jacobian_rhs;         /* right-hand-side evaluations for difference-quotient Jacobians */
  long jacobians;            /* Jacobian evaluations */
  long convergence_failures; /* nonlinear (Newton) convergence failures */
  long error_test_failures;  /* local error test failures */
} dyn_cvode_stats;
/* Fill out (not Nullable) for a sim integrated by CVODE; DYN_ERR_UNSUPPORTED (out zeroed) for
 * the other integrators, DYN_ERR_BAD_ARG for NULL arguments. */
DYN_API dyn_status dyn_sim_get_cvode_stats(const dyn_sim *s, dyn_cvode_stats *out);

/* Number of right-hand-side evaluations so far (benchmarks). */
DYN_API long dyn_sim_rhs_count(const dyn_sim *s);

/* ---------------------------------------------------------------------------------------- */
/* joint reaction loads                                                                      */

/* Reaction load of one joint at the current state: the load on the child segment from the
 * parent, at the child's joint origin, expressed in the PARENT segment frame (for the hip:
 * pelvis x horizontal, y vertical). Includes the joint's own mobility forces (SD/FAST
 * convention, docs/model.md#reactions). contact = with muscles applied as forces at their
 * attachments (bone-on-bone load); resultant = muscles lumped as joint torques (what an
 * inverse-dynamics only tool reports). Decomposition (contact = sum of parts, to round-off): per
 * muscle crossing the joint, gravity, and the remainder (motion/inertial + other applied loads). */
typedef struct dyn_reaction {
  double contact_force_N[3];
  double contact_moment_Nm[3];
  double resultant_force_N[3];
  double gravity_part_N[3];      /* -(sum of distal weights): the weight the joint carries */
  double inertial_part_N[3];     /* sum of m a_com over the distal bodies (the motion part);
                                    contact = inertial + gravity + external + sum of muscle
                                    parts, by Newton's law (tests/analytic/reaction_test.c) */
  double external_part_N[3];     /* -(sum of external loads on the distal segments) */
} dyn_reaction;
/* 1 if muscle im has path points on both sides of joint ij (it can load the joint), else 0. */
DYN_API int dyn_model_muscle_crosses(const dyn_model *m, int im, int ij);
/* 1 if the model moves in its x-y plane only: gravity has no z component, no joint's tz varies
 * and every rotation that is not constant 0 is about z; else 0 (also for m NULL). Reaction
 * outputs of a non-planar model carry z components of every part (docs/formats.md#output-motion). */
DYN_API int dyn_model_is_planar(const dyn_model *m);
/* The muscle file's excitation function of muscle im (owned by the model; NULL when the muscle
 * has none, or an onset/offset/level pulse, or im is out of range); *gencoord (Nullable) is set
 * to 1 when its abscissa is a gencoord (in user units) rather than time (s), else 0. */
DYN_API const struct dyn_function *dyn_model_muscle_excitation(const dyn_model *m, int im,
                                                               int *gencoord);

/* muscle_part_N: Nullable (nmuscle x 3) force contribution of each muscle (zero for muscles
 * not crossing the joint). */
DYN_API dyn_status dyn_sim_calc_reaction(dyn_sim *s, int ijoint, dyn_reaction *out,
                                         double *muscle_part_N, int nmuscle);

#ifdef __cplusplus
}
#endif

#endif /* DYNSIM_MODEL_H */
