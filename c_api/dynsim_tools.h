/* dynsim_tools.h -- whole runs as library calls: the Pipeline's simulation.exe (`dynsim run`),
 * so that lab code and the CLI do exactly the same thing. C99; uses dynsim.h and dynsim_io.h. */
#ifndef DYNSIM_TOOLS_H
#define DYNSIM_TOOLS_H

#include "dynsim.h"
#include "dynsim_io.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Progress of a run: fraction in [0, 1] of the rows (forward: simulated time; inverse: the
 * phases kinematics, dynamics, reactions, rows), and what is being done ("forward",
 * "inverse", "writing"). Called once per output row at most; return 0 to go on, non-zero to
 * stop the run (DYN_ERR_CALLBACK, nothing written). */
typedef int (*dyn_run_progress_fn)(double fraction, const char *phase, void *progress_data);
/* Called with each warning of the run's input files as it is found (params, joint and muscle
 * files, then the kinetics or torque file), so a caller sees them even when the run then fails;
 * w is valid during the call only. */
typedef void (*dyn_run_warning_fn)(const dyn_read_warning *w, void *warning_data);

typedef struct dyn_run_def {
  const char *model_jnt;      /* Nullable: joint file overriding the params' joint_file */
  const char *muscle_file;    /* Nullable: muscle file overriding the params' muscle_file */
  const char *output_dir;     /* Nullable: directory for outputs named relatively; default:
                                 the params file's directory */
  int integrator;             /* -1 = params/default; else a dyn_integrator */
  double tolerance;           /* <= 0 = params/default */
  int lowpass;                /* inverse: 0 = docs/model.md#gcv-smoothing GCV spline (default); 1 =
                                 zero-lag 3rd-order Butterworth at the cut-off, then an
                                 interpolating spline (OpenSim's inverse-dynamics filter) */
  const char *torque_file;    /* Nullable: a .mot/.ktx whose `<q>_torque` columns (e.g. the
                                 inverse run's output) drive a forward run from the file's first
                                 q and q_vel, over its time span: the lab's round-trip check.
                                 Untagged torque columns are quintic-interpolated. */
  int no_muscles;             /* 1 = ignore the muscle file (torque-driven runs) */
  int muscle_law;             /* -1 = the muscle file's (SIMM model 4/8); else a dyn_muscle_law
                                 for every muscle (e.g. DYN_MUSCLE_THELEN2003) */
  int equilibrium;            /* -1 = params/default; else a dyn_equilibrium (initial fibre
                                 lengths of SIMM model-4 muscles) */
  dyn_excitation_fn excitation; /* Nullable: excitations from code (forward runs) */
  void *user_data;
  dyn_run_progress_fn progress; /* Nullable: progress reports (the library never prints) */
  void *progress_data;        /* passed to progress */
  int strict;                 /* 1 = every warning of the params, model and kinetics files is an
                                 error (DYN_ERR_VALUE at the first one's file:line; nothing is
                                 run or written); default 0 */
  dyn_run_warning_fn warning; /* Nullable: each warning as it is found, also on a failed run
                                 (whose result holds nothing); the same as result.warning_list */
  void *warning_data;         /* passed to warning */
  int internal_magic;
} dyn_run_def;
DYN_API dyn_run_def dyn_run_def_default(void);

typedef struct dyn_run_result {
  int inverse;                /* 1 inverse-dynamics run, 0 forward */
  int nrow;                   /* rows written */
  char output_motion[4096];   /* path written, or "" */
  char output_kinetics[4096]; /* path written, or "" */
  long rhs_evaluations;       /* forward runs */
  double wall_s;              /* wall-clock time of the simulation part */
  dyn_motion motion;          /* the output motion, SI-free file units (deg), owned by the
                                 result: free with dyn_run_result_free */
  dyn_read_warning *warning_list; /* (nwarning) every warning of the run's input files (params,
                                     joint, muscle and kinetics files) with file:line and text;
                                     owned by the result */
  int nwarning;
} dyn_run_result;
DYN_API void dyn_run_result_free(dyn_run_result *r);

/* Run a params file: inverse dynamics when every coordinate is prescribed by the kinetics
 * file (docs/formats.md#ktx-prescribed), else a forward simulation (muscle-driven and/or
 * torque-driven by `<q>_torque` kinetics columns). Writes the output files the params name
 * (atomically; never over one of the inputs). Nullable: def (defaults), result. On failure
 * result is left empty (nothing to free; its motion is only valid after DYN_OK); the warnings
 * found before the failure reach def->warning. */
DYN_API dyn_status dyn_run_params(const char *params_path, const dyn_run_def *def,
                                  dyn_run_result *result, dyn_error *err);

#ifdef __cplusplus
}
#endif

#endif
