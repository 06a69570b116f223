/* dynsim_sensitivity.h -- sensitivity of inverse-dynamics joint moments to perturbations of the
 * task kinematics (the kicking lab's first objective; `dynsim sensitivity PARAMS`).
 *
 * Starting from an inverse-dynamics params file (every gencoord prescribed by the kinetics
 * file, docs/formats.md#ktx-prescribed, e.g. data/params_inverse.txt), each case perturbs the
 * measured angle samples (or the way they are smoothed), smooths them again exactly as `dynsim run`
 * does (docs/formats.md#ktx-element-names, docs/model.md#gcv-smoothing: the column's own tag, GCV
 * cut-off or the Butterworth route), computes the joint torques tau = M(q) q'' + C(q, q') -
 * (gravity + restraints) at the data's frames and reports, per coordinate, the peak |tau|, the time
 * of that peak and the RMS of tau over the frames, and their change against the unperturbed
 * (nominal) run.
 *
 * Cases:
 *   OFFSET      constant offset added to every sample of one coordinate (or all);
 *   NOISE       independent Gaussian noise of standard deviation sigma added to every sample
 *               of one coordinate (or all), repeated over `trials` seeded trials: the result
 *               is the mean and sample standard deviation over the trials;
 *   CUTOFF      every position column smoothed at this cut-off (GCV spline of
 *               docs/model.md#gcv-smoothing, or the zero-lag Butterworth when lowpass = 1) instead
 *               of its own `_gcv_N` tag;
 *   TIME_SCALE  the same motion k times faster (k > 1) or slower: frame times become
 *               t0 + (t - t0) / k and cut-offs become k * f_c, so the smoothed motion is
 *               exactly the nominal one time-scaled (the GCV penalty p scales as k^-5, which is
 *               what the docs/model.md#gcv-smoothing formula gives for T / k and k f_c), and only
 *               the dynamics change: velocities scale by k, accelerations by k^2.
 * Determinism: the same params, def and seed give bit-identical results (a local splitmix64
 * generator + Box-Muller per case; no global state). Thread-safe: different calls share
 * nothing.
 *
 * Units: SI in the API (rad or m for offsets and sigma, Hz, s, N m or N for torques); the
 * result's labels and the CSV writer use file units (degrees), as the kinetics files do.
 */
#ifndef DYNSIM_SENSITIVITY_H
#define DYNSIM_SENSITIVITY_H

#include "dynsim.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum dyn_sens_kind {
  DYN_SENS_NOMINAL = 0, /* unperturbed (always case 0 of a result) */
  DYN_SENS_OFFSET = 1,
  DYN_SENS_NOISE = 2,
  DYN_SENS_CUTOFF = 3,
  DYN_SENS_TIME_SCALE = 4
} dyn_sens_kind;

typedef struct dyn_sens_case {
  dyn_sens_kind kind;
  const char *q_name; /* OFFSET, NOISE: the gencoord perturbed; Nullable: NULL = every one */
  double value;       /* OFFSET: offset, rad (m for a translational gencoord);
                         NOISE: sigma, rad (m), > 0; CUTOFF: Hz, > 0;
                         TIME_SCALE: k, dimensionless, > 0 (k > 1: faster) */
} dyn_sens_case;

typedef struct dyn_sensitivity_def {
  const dyn_sens_case *cases; /* Nullable (ncase): NULL or ncase = 0 = the standard sweep:
                                 offsets +-2 deg per gencoord, noise 0.5 and 1 deg on every
                                 gencoord, cut-offs 6, 8, 12, 15 Hz, time scales 0.9, 1.1 */
  int ncase;
  int trials;                 /* trials per NOISE case, >= 1; default 20 */
  unsigned long seed;         /* noise seed; default 1 */
  int lowpass;                /* as dyn_run_def.lowpass: 0 GCV spline (default), 1 Butterworth */
  const char *model_jnt;      /* Nullable: joint file overriding the params' joint_file */
  int internal_magic;
} dyn_sensitivity_def;
/* Defaults as documented above. */
DYN_API dyn_sensitivity_def dyn_sensitivity_def_default(void);

/* Statistics of one coordinate's torque over the frames of one case. For NOISE cases the
 * values are means over the trials and *_sd the sample standard deviations (0 otherwise). */
typedef struct dyn_sens_stat {
  double peak, peak_sd;       /* max over frames of |tau|, N m (N) */
  double t_peak_s, t_peak_sd_s; /* time of that peak, s */
  double rms, rms_sd;         /* sqrt(mean over frames of tau^2), N m (N) */
  double d_peak_pct;          /* 100 (peak - nominal peak) / nominal peak, % */
  double d_rms_pct;           /* 100 (rms - nominal rms) / nominal rms, % */
} dyn_sens_stat;

typedef struct dyn_sensitivity_result {
  int ncase;              /* cases, the nominal first */
  int nq;                 /* coordinates */
  char **q_names;         /* (nq) owned */
  double *q_user_per_si;  /* (nq) file unit per SI unit of each gencoord (180/pi for angles) */
  dyn_sens_kind *kind;    /* (ncase) */
  int *case_q;            /* (ncase) perturbed coordinate, -1 = all or not applicable */
  double *value;          /* (ncase) case value, SI as in dyn_sens_case */
  int *ntrial;            /* (ncase) evaluations averaged (trials for NOISE, else 1) */
  char **labels;          /* (ncase) owned, e.g. "offset hip_flexion +2 deg" (file units) */
  dyn_sens_stat *stat;    /* (ncase x nq) row-major */
  int nframe;             /* frames per evaluation (the nominal run's) */
} dyn_sensitivity_result;
/* DESTRUCTOR of the result's storage; zeroes it. Nullable. */
DYN_API void dyn_sensitivity_result_free(dyn_sensitivity_result *r);

/* METHOD. Run the nominal case and every case of def (Nullable: defaults) on the
 * inverse-dynamics params file at params_path; fill res (freed with
 * dyn_sensitivity_result_free, also zeroed on failure). Writes no file.
 * Errors: those of dyn_run_params for the same params file (file:line), plus
 * DYN_ERR_UNSUPPORTED if the run is not inverse dynamics with position columns only (a
 * kinetics file with explicit _vel/_acc columns cannot be perturbed consistently) or names a
 * muscle file, DYN_ERR_BAD_ARG for a bad case (unknown gencoord, sigma <= 0, k <= 0, ...). */
DYN_API dyn_status dyn_sensitivity_run(const char *params_path, const dyn_sensitivity_def *def,
                                       dyn_sensitivity_result *res, dyn_error *err);

/* METHOD. Write res as CSV (one row per case and coordinate; header line first; values in file
 * units: degrees, Hz, s, N m), atomically. */
DYN_API dyn_status dyn_sensitivity_write_csv(const char *path, const dyn_sensitivity_result *res,
                                             dyn_error *err);

#ifdef __cplusplus
}
#endif

#endif /* DYNSIM_SENSITIVITY_H */
