/* dynsim_io.h -- readers and writers for the SIMM / Dynamics Pipeline text formats:
 * joint file (.jnt), muscle file (.msl), motion (.mot), kinetics (.ktx), params.txt,
 * and the SIMM function types they share. Plain C structs, no Simbody.
 *
 * The grammar accepted is the one of docs/formats.md (cited as "docs/<page>.md#<section>").
 * Every reader: returns DYN_OK or a status code and fills `err` (Nullable) with
 * file, 1-based line and "expected X, found Y"; on failure the output struct is left zeroed
 * (nothing to free). Every *_free(NULL-or-zeroed) is a no-op. Writers write to a temporary
 * file in the target directory and rename it over the target only on success.
 *
 * Units (F3). Readers convert degrees to radians where the reader alone knows a number is an
 * angle (pennation, gencoord ranges/defaults once the gencoord type is resolved, joint rotation
 * constants). Two documented exceptions keep file units because their unit depends on a
 * model the reader does not see: (1) dyn_function knots (x in the abscissa's user unit --
 * degrees for rotational gencoords, s for time; y in the DOF's user unit), converted by the
 * model builder with the factors stored alongside; (2) dyn_motion / dyn_ktx data columns,
 * stored as written (in_degrees says what the header claimed) and converted by the engine,
 * which knows which columns are angles.
 */
#ifndef DYNSIM_IO_H
#define DYNSIM_IO_H

#include "dynsim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================================== */
/* functions (docs/formats.md#functions)                                                    */

typedef enum dyn_function_kind {
  DYN_FUNC_NATURAL_CUBIC = 0, /* FMM "SPLINE" (docs/formats.md#function-evaluation); also
                                 `beginfunction` */
  DYN_FUNC_LINEAR = 1,
  DYN_FUNC_STEP = 2,
  DYN_FUNC_GCV = 3, /* quintic smoothing spline; coefficients from dyn_function_fit_gcv */
} dyn_function_kind;

/* A tabulated function of one variable, in file units. After dyn_function_prepare (readers
 * call it) `coef` holds per-knot Taylor coefficients so that on [x[k], x[k+1])
 *   f(x) = sum_{j=0..5} coef[6k + j] * (x - x[k])^j.
 * Outside [x[0], x[n-1]]: linear extrapolation with the end slope (cubic, linear, GCV); step
 * functions hold y[0] below (or 0 when step_zero_below is set: excitations,
 * docs/formats.md#function-evaluation) and y[n-1] above. */
typedef struct dyn_function {
  int id;                 /* N of f<N>; -1 for anonymous (curves, excitations, data) */
  dyn_function_kind kind; /* interpolation kind */
  int n;                  /* number of knots, >= 2 (>= 6 for GCV) */
  double *x;              /* (n) strictly increasing knots, file units; owned */
  double *y;              /* (n) values, file units; owned */
  double *coef;           /* (n x 6) Taylor coefficients, see above; owned */
  double cutoff_hz;       /* GCV only: cut-off frequency, Hz; <= 0 means interpolating */
  int step_zero_below;    /* step only: value below x[0] is 0 instead of y[0] */
  int line;               /* line of the begin keyword in its file, 0 if made in code */
} dyn_function;

/* Compute coef for NATURAL_CUBIC, LINEAR and STEP from x, y (FMM algorithm for the cubic:
 * n = 2 line, n = 3 parabola, n >= 4 end third derivatives from divided differences).
 * Returns DYN_ERR_VALUE if n < 2 or x is not strictly increasing. GCV functions are fitted by
 * dyn_function_fit_gcv (in the library, via Simbody's GCVSPL port). */
DYN_API dyn_status dyn_function_prepare(dyn_function *f);

/* Evaluate f and its first two derivatives at x. Nullable: d1, d2. */
DYN_API double dyn_function_eval(const dyn_function *f, double x, double *d1, double *d2);

/* Deep copy; dst must be zeroed or freed. */
DYN_API dyn_status dyn_function_copy(dyn_function *dst, const dyn_function *src);

/* Free the arrays and zero the struct. Nullable: f. */
DYN_API void dyn_function_free(dyn_function *f);

/* ======================================================================================== */
/* joint file .jnt (docs/formats.md#joint-file)                                             */

typedef enum dyn_dof_kind { DYN_DOF_CONSTANT = 0, DYN_DOF_FUNCTION = 1 } dyn_dof_kind;

/* One of the six DOFs of a SIMM joint, in order tx ty tz r1 r2 r3 (index 0..5). */
typedef struct dyn_jnt_dof {
  dyn_dof_kind kind;
  double value;  /* CONSTANT: m for tx..tz, rad for r1..r3 */
  int function;  /* FUNCTION: index into dyn_jnt_file.functions */
  int gencoord;  /* FUNCTION: index into dyn_jnt_file.gencoords */
  int line;      /* line of the keyword */
} dyn_jnt_dof;

typedef struct dyn_jnt_segment {
  char *name;         /* as written; owned */
  double mass_kg;     /* default 0 */
  double com_m[3];    /* mass centre in the segment frame, m */
  double inertia[9];  /* kg m^2 about the COM, segment axes, row-major */
  int line;
} dyn_jnt_segment;

typedef struct dyn_jnt_joint {
  char *name;           /* owned */
  int parent, child;    /* segment indices */
  int order[4];         /* 0 = t, 1 = r1, 2 = r2, 3 = r3, in the order written */
  double axis[3][3];    /* unit rotation axes of r1, r2, r3 (parent-frame, carried along) */
  dyn_jnt_dof dof[6];   /* tx ty tz r1 r2 r3 */
  int line;
} dyn_jnt_joint;

typedef struct dyn_jnt_gencoord {
  char *name;            /* owned */
  int rotational;        /* 1 if its identity DOF is r1..r3, 0 if tx..tz
                            (docs/formats.md#jnt-joints) */
  double user_per_si;    /* file unit per SI unit: 180/pi (rotational) or 1, times -1 if the
                            identity DOF has slope -1 (docs/formats.md#jnt-joints conversion
                            factor) */
  int joint, dof;        /* the joint and DOF (0..5) that "is" this gencoord; -1 if none */
  double range[2];       /* [min, max], SI (rad or m) */
  double default_value;  /* SI; 0 clipped into the range when not given */
  int clamped, locked, wrap;  /* flags; clamped defaults to 1 */
  int restraint;         /* function index or -1 (`restraint`) */
  int min_restraint;     /* function index or -1 (`minrestraint`) */
  int max_restraint;     /* function index or -1 (`maxrestraint`) */
  int restraint_active;  /* `active`, default 1 */
  double pd_stiffness;   /* `pd_stiffness`, 0 if absent */
  int line;
} dyn_jnt_gencoord;

/* `wrapmethod` (docs/formats.md#wrap-objects); DYN_WRAP_DEFAULT in a muscle's `wrapobject` line
 * means the object's own method. */
typedef enum dyn_wrap_method {
  DYN_WRAP_DEFAULT = 0, DYN_WRAP_HYBRID = 1, DYN_WRAP_MIDPOINT = 2, DYN_WRAP_AXIAL = 3
} dyn_wrap_method;

typedef struct dyn_jnt_wrap {
  char *name;       /* owned */
  char *type;       /* sphere | cylinder | ellipsoid | torus; owned */
  int segment;      /* segment index */
  double radius[3]; /* as given (unused entries 0), m */
  double height_m;  /* cylinder */
  double translation_m[3];
  double rotation_rad[3];  /* xyz body rotation (any of the rotation keywords, converted) */
  double R[9];      /* orientation of the wrap frame in the segment frame, row-major */
  int quadrant_axis;  /* -1 `all` (default), 0..2 = x, y, z */
  int quadrant_sign;  /* +1 or -1 with an axis, 0 for `all` */
  int active;         /* `active`, default 1 */
  int method;         /* dyn_wrap_method (`wrapmethod`), default DYN_WRAP_HYBRID */
  int line;
} dyn_jnt_wrap;

/* One reader warning, where and what: "file:line: text" (line 0 if none applies). */
typedef struct dyn_read_warning {
  char file[512];
  int line;
  char text[256];
} dyn_read_warning;

typedef struct dyn_jnt_file {
  char *path;              /* as given to the reader; owned */
  char *name;              /* `name` line or NULL */
  double gravity[3];       /* m/s^2 in ground; default (0, -9.80665, 0) */
  dyn_jnt_segment *segments; int nsegment;
  dyn_jnt_joint *joints;     int njoint;
  dyn_jnt_gencoord *gencoords; int ngencoord;
  dyn_function *functions;   int nfunction;  /* every f<N>, in definition order */
  dyn_jnt_wrap *wraps;       int nwrap;
  int ground;              /* index of the ground segment */
  char *muscle_file;       /* `muscle_file` keyword or NULL; owned */
  int warnings[DYN_WARN_COUNT];
  dyn_read_warning *warning_list; /* (nwarning) each warning with file:line and text; owned */
  int nwarning;
} dyn_jnt_file;

/* Read a joint file (preprocessed, docs/formats.md#lexical-rules). On success *out owns
 * everything. */
DYN_API dyn_status dyn_jnt_read(const char *path, dyn_jnt_file *out, dyn_error *err);
/* Write a joint file that dyn_jnt_read reads back equal (within %.10g). */
DYN_API dyn_status dyn_jnt_write(const char *path, const dyn_jnt_file *jnt, dyn_error *err);
DYN_API void dyn_jnt_free(dyn_jnt_file *jnt);
/* Index of a name, or -1. */
DYN_API int dyn_jnt_find_segment(const dyn_jnt_file *jnt, const char *name);
DYN_API int dyn_jnt_find_gencoord(const dyn_jnt_file *jnt, const char *name);
DYN_API int dyn_jnt_find_function(const dyn_jnt_file *jnt, int id);

/* ======================================================================================== */
/* muscle file .msl (docs/formats.md#muscle-file)                                           */

typedef struct dyn_msl_range {
  char *gencoord;   /* owned */
  double lo, hi;    /* file units (degrees for rotational gencoords), lo <= hi after sorting */
} dyn_msl_range;

typedef struct dyn_msl_point {
  double p_m[3];       /* constant coordinates in the segment frame, m */
  int moving[3];       /* -1, or index into dyn_msl_file.functions: coordinate = f(gencoord) */
  char *moving_gc[3];  /* gencoord name of each moving coordinate or NULL; owned */
  char *segment;       /* owned */
  dyn_msl_range *ranges; int nrange;  /* active while every range holds */
  int line;
} dyn_msl_point;

typedef enum dyn_excitation_format {
  DYN_EXC_STEP = 0, DYN_EXC_SPLINE = 1, DYN_EXC_LINEAR = 2, DYN_EXC_GCV = 3
} dyn_excitation_format;

/* Unset numeric fields are NAN in the raw file (before inheritance). After dyn_msl_read every
 * muscle has inherited from defaultmuscle and the built-in defaults of
 * docs/formats.md#msl-muscle-keywords. */
typedef struct dyn_msl_muscle {
  char *name;                    /* owned */
  dyn_msl_point *points; int npoint;
  double max_force_N;            /* F0 */
  double opt_fiber_length_m;     /* L0 */
  double tendon_slack_length_m;  /* Ls */
  double pennation_rad;          /* alpha0 */
  double max_contraction_velocity; /* optimal fiber lengths per second */
  int model;                     /* muscle_model as written (1-based), e.g. 4 or 8 */
  double timescale_s, activation1, activation2, damping; /* model 4 constants */
  double activation;             /* SIMM `activation` keyword (display), NAN if absent */
  /* curves: index into dyn_msl_file.functions or -1 */
  int tendon_curve, active_curve, passive_curve, fv_curve;
  /* excitation */
  dyn_excitation_format excitation_format;
  int excitation;                /* function index or -1 */
  char *excitation_abscissa;     /* "time" or a gencoord name; owned; NULL if no excitation */
  int has_pulse;                 /* onset/offset/level given
                                    (docs/formats.md#onset-offset-and-level) */
  double onset_s, offset_s, level;
  double *dyn_params;            /* (ndynamic) values of declared dynamic parameters, NAN unset */
  char **wrap_objects; int nwrap; /* names; owned */
  int *wrap_method;              /* (nwrap) dyn_wrap_method of each `wrapobject` line; owned */
  int *wrap_range;               /* (nwrap x 2) `range p1 p2` (1-based points), 0 0 if none */
  int *wrap_line;                /* (nwrap) line of each `wrapobject`; owned */
  int output;                    /* `output yes/no`, default 1 */
  int line;
} dyn_msl_muscle;

typedef struct dyn_msl_file {
  char *path;                     /* owned */
  char **dynamic_params; int ndynamic;  /* declared names, file order */
  dyn_function *functions; int nfunction; /* curves, excitations, moving-point functions */
  dyn_msl_muscle *default_muscle; /* NULL if absent */
  dyn_msl_muscle *muscles; int nmuscle;   /* file order, defaultmuscle excluded */
  int warnings[DYN_WARN_COUNT];
  dyn_read_warning *warning_list; /* (nwarning) each warning with file:line and text; owned */
  int nwarning;
} dyn_msl_file;

DYN_API dyn_status dyn_msl_read(const char *path, dyn_msl_file *out, dyn_error *err);
DYN_API dyn_status dyn_msl_write(const char *path, const dyn_msl_file *msl, dyn_error *err);
DYN_API void dyn_msl_free(dyn_msl_file *msl);
DYN_API int dyn_msl_find_muscle(const dyn_msl_file *msl, const char *name);

/* ======================================================================================== */
/* motion .mot (docs/formats.md#motion-file)                                                */

typedef struct dyn_motion {
  char *name;               /* owned, may be NULL */
  int ncol, nrow;
  char **colnames;          /* (ncol) owned */
  double *data;             /* (nrow x ncol) row-major, file units */
  int in_degrees;           /* 1 unless an OpenSim header says inDegrees=no */
  int has_range; double range[2];
  int otherdata;            /* header value or -1 */
  double calc_derivatives;  /* header value or 0 */
  int opensim_header;       /* 1 if read from an OpenSim-style header */
  int line_of_first_row;    /* for data errors */
  int line_of_names;        /* line of the first column name (the header), for column errors */
  dyn_read_warning *warning_list; /* (nwarning) reader warnings with file:line (fewer or more
                                     rows than datarows, a row cut by the end of file); owned */
  int nwarning;
} dyn_motion;

DYN_API dyn_status dyn_motion_read(const char *path, dyn_motion *out, dyn_error *err);
/* Write the Pipeline header of docs/formats.md#output-motion (name sd_motion ... endheader) with
 * the given reporting step for calc_derivatives, range = first/last time (column "time" if present,
 * else range[] of the struct). Values %.10g class, TAB separated. */
DYN_API dyn_status dyn_motion_write(const char *path, const dyn_motion *mot, double step_s,
                                    dyn_error *err);
DYN_API void dyn_motion_free(dyn_motion *mot);
/* Index of the column called `name`: -1 when there is none, -2 when the name appears more than
 * once (a Pipeline file with two ground_force_* sets). `name#k` (k >= 1) picks the k-th column
 * of that name (-1 if there are fewer); a column whose name itself contains '#' is found by
 * its full name first. */
DYN_API int dyn_motion_find_column(const dyn_motion *mot, const char *name);

/* ======================================================================================== */
/* kinetics .ktx (docs/formats.md#kinetics-file)                                            */

typedef struct dyn_ktx {
  int nframes, nelements, otherdata;
  int enforce_constraints;  /* default 1 */
  char **names;             /* (nelements) owned */
  int *width;               /* (nelements) numbers per element: 1, 3 (SEG_torque) or 6 (SEG_force) */
  int *offset;              /* (nelements) first column of each element in a row */
  int ncol;                 /* numbers per row = sum of width */
  double *data;             /* (nframes x ncol) row-major, file units */
  int line_of_first_row;
  int line_of_names;        /* line of the first element name (the header), for column errors */
  dyn_read_warning *warning_list; /* (nwarning) reader warnings with file:line (fewer frames
                                     than `frames`, a short row); owned */
  int nwarning;
} dyn_ktx;

/* Element widths need the segment names of the model (`<seg>_force` takes 6 numbers,
 * `<seg>_torque` 3); pass them (Nullable when the model has none). */
DYN_API dyn_status dyn_ktx_read(const char *path, const char *const *segment_names, int nsegment,
                                dyn_ktx *out, dyn_error *err);
/* Write the output kinetics file of docs/formats.md#output-kinetics layout
 * (frames/elements/otherdata header). */
DYN_API dyn_status dyn_ktx_write(const char *path, const dyn_ktx *ktx, dyn_error *err);
DYN_API void dyn_ktx_free(dyn_ktx *ktx);

/* Classification of a kinetics element name (docs/formats.md#ktx-element-names). */
typedef enum dyn_ktx_quantity {
  DYN_KTX_OTHER = 0, DYN_KTX_TIME, DYN_KTX_POS, DYN_KTX_VEL, DYN_KTX_ACC, DYN_KTX_Q_TORQUE,
  DYN_KTX_SEG_FORCE, DYN_KTX_SEG_TORQUE
} dyn_ktx_quantity;
typedef enum dyn_ktx_tag { DYN_TAG_STEP = 0, DYN_TAG_LIN, DYN_TAG_SPL, DYN_TAG_GCV } dyn_ktx_tag;
typedef struct dyn_ktx_element {
  dyn_ktx_quantity quantity;
  int index;          /* gencoord or segment index in the lists given */
  dyn_ktx_tag tag;
  double cutoff_hz;   /* GCV: cut-off, -1 when `_gcv` has no number (no smoothing) */
  int decimal_cutoff; /* 1 if the cut-off had decimals (accepted with a warning) */
} dyn_ktx_element;
/* Classify `name` with the longest-prefix rule of docs/formats.md#ktx-element-names. Never fails:
 * unknown -> OTHER. */
DYN_API dyn_ktx_element dyn_ktx_classify(const char *name, const char *const *gencoord_names,
                                         int ngc, const char *const *segment_names, int nseg);

/* ======================================================================================== */
/* params.txt (docs/formats.md#params-file)                                                 */

typedef struct dyn_params_init {
  char *name;       /* gencoord, segment or muscle name; owned */
  int kind;         /* -1: `<name> <numbers>`, a gencoord (value, velocity) or a muscle, told
                       apart against the model when the run starts (docs/formats.md#params-keys); 1:
                       `<name> mass <kg>` (nv 1); 2: `<name> inertia <9 numbers>`; 0 and 3 unused */
  double v[9]; int nv;  /* numbers as written (user units) */
  int line;
} dyn_params_init;

typedef struct dyn_params {
  char *path;                 /* owned */
  char *dir;                  /* directory of the params file (for relative paths); owned */
  /* file names: resolved against dir; NULL when absent or "none"; owned */
  char *joint_file, *muscle_file, *kinetics_file, *output_motion_file, *output_kinetics_file;
  int joint_file_line, muscle_file_line, kinetics_file_line; /* line of each key; 0 if absent */
  int verbose;
  double start_time_s, end_time_s, step_size_s;   /* defaults 0, 1, 0.01 */
  int has_start_time, has_end_time, has_step_size;
  /* output flags (docs/formats.md#params-keys), 0/1 */
  int output_gencoord_values, output_muscle_activations, output_muscle_lengths,
      output_muscle_fiber_lengths, output_muscle_fiber_velocities, output_muscle_forces,
      output_muscle_moment_arms, output_muscle_joint_torques, output_total_muscle_joint_torques,
      output_joint_torques, output_corrected_joint_torques, output_joint_reaction_forces,
      output_joint_reaction_torques, output_mass_center_positions,
      output_mass_center_velocities, output_system_energy;
  /* dynsim extensions (documented in the README): integrator name, tolerance */
  char *integrator;           /* "cvode" (default), "rk_merson", "cpodes"; owned or NULL */
  double tolerance;           /* integrator accuracy, default 1e-6 */
  int equilibrium;            /* `equilibrium model|pipeline`: a dyn_equilibrium, -1 unset */
  dyn_params_init *inits; int ninit;  /* <name> <numbers...> lines in file order */
  int warnings[DYN_WARN_COUNT];
  dyn_read_warning *warning_list; /* (nwarning) each warning with file:line and text; owned */
  int nwarning;
} dyn_params;

/* Read params.txt. Names that are not keywords are kept in `inits` (their lookup against the
 * model happens when the run starts; an unknown name is then an error naming this line). */
DYN_API dyn_status dyn_params_read(const char *path, dyn_params *out, dyn_error *err);
DYN_API void dyn_params_free(dyn_params *p);

/* ---- Output files ------------------------------------------------------------------------
 * Every writer here and every output of the CLI goes through one guard. A writer writes a
 * temporary file next to its output and renames it into place only when the whole file was
 * written; a character device (/dev/null) is written directly; "-" is standard output where a
 * writer allows it; a directory, FIFO, socket or block device is never replaced. */

/* DYN_OK if `out` may be written: it is not one of the ninputs files `inputs` (Nullable
 * entries skipped; same device and inode, so links count) and not a special file other than a
 * character device. DYN_ERR_BAD_ARG if it is an input, DYN_ERR_IO if it is a special file,
 * with `out` as err->file. */
DYN_API dyn_status dyn_output_check(const char *out, const char *const *inputs, int ninputs,
                            dyn_error *err);
/* DYN_ERR_DUPLICATE if two of the n outputs are the same file (Nullable entries skipped). */
DYN_API dyn_status dyn_output_check_distinct(const char *const *outs, int n, dyn_error *err);
/* All-or-nothing output sets, per thread: between begin and end every writer leaves its
 * finished temporary file in place; end(commit=1) renames them all, end(commit=0) removes them
 * all. Writing the same path twice inside a batch is DYN_ERR_DUPLICATE. Batches nest; the
 * outermost end decides. */
DYN_API void dyn_output_batch_begin(void);
DYN_API dyn_status dyn_output_batch_end(int commit, dyn_error *err);
/* Remove every temporary output file of the process that is not yet renamed into place.
 * Async-signal-safe: meant for a SIGINT/SIGTERM/SIGHUP/SIGPIPE handler before _exit. */
DYN_API void dyn_output_remove_temporaries(void);

#ifdef __cplusplus
}
#endif

#endif /* DYNSIM_IO_H */
