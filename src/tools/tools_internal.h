/* tools_internal.h -- shared internals of the run tools (src/tools), never installed. */
#ifndef DYN_TOOLS_INTERNAL_H
#define DYN_TOOLS_INTERNAL_H

#include "dynsim_tools.h"

/* a growing output table (column names + rows), turned into a dyn_motion at the end. The first
 * failure of dyn_table_add_column sticks in `status` (later adds do nothing), so a caller adds
 * its columns and checks t.status once. */
typedef struct dyn_table {
  char **names;
  int ncol, capcol;
  double *data;
  int nrow, caprow;
  dyn_status status; /* DYN_OK, DYN_ERR_NOMEM, or DYN_ERR_LIMIT (a name of 256+ chars) */
} dyn_table;
dyn_status dyn_table_add_column(dyn_table *t, const char *fmt, ...);
/* t->status as an error in err (Nullable): what failed while naming the output columns */
dyn_status dyn_table_check(const dyn_table *t, dyn_error *err);
double *dyn_table_new_row(dyn_table *t); /* zeroed row of ncol, NULL if out of memory */
void dyn_table_to_motion(dyn_table *t, dyn_motion *mot); /* moves the storage */
void dyn_table_free(dyn_table *t);

/* an external load of a kinetics file: <seg>_force (point, force) or <seg>_torque */
typedef struct dyn_kin_load_t {
  int segment;
  int is_torque;
  dyn_function comp[6];  /* force: px py pz fx fy fz; torque: tx ty tz */
} dyn_kin_load_t;

/* kinetics input as functions of time, per coordinate (file units) */
typedef struct dyn_kin {
  int nload;
  dyn_kin_load_t *ext;   /* (nload) external loads */
  int nq, nframe, npos, ntorque, nother;
  double t0, t1;       /* first and last abscissa */
  int names_line;      /* line of the file's column names, for errors about its columns */
  dyn_function *pos, *vel, *acc, *torque; /* (nq) each; x == NULL where absent */
  dyn_read_warning *warning_list; /* (nwarning) the reader's warnings about the file; owned */
  int nwarning;
  /* muscle excitations: columns named exactly as a muscle (the 2005 Pipeline,
   * docs/formats.md#msl-excitations), functions of time replacing that muscle's pattern */
  int nmuscle, nexc;
  dyn_function *exc;  /* (nmuscle) x == NULL where absent */
} dyn_kin;
dyn_status dyn_kin_load(dyn_kin *k, const char *path, const dyn_model *m, double start,
                        double end, int lowpass, dyn_error *err);
/* torques_only: `<q>_torque` columns without a tag are interpolated by the quintic spline
 * (an inverse-dynamics output applied as torques) instead of as steps */
dyn_status dyn_kin_load_ex(dyn_kin *k, const char *path, const dyn_model *m, double start,
                           double end, int lowpass, int torques_only, dyn_error *err);
void dyn_kin_eval(const dyn_kin *k, const dyn_model *m, int i, double t, double *q, double *u,
                  double *udot);
int dyn_kin_prescribes(const dyn_kin *k, int i);
/* the external loads at t (nload) */
void dyn_kin_eval_loads(const dyn_kin *k, double t, dyn_segment_load *out);
void dyn_kin_free(dyn_kin *k);

typedef struct dyn_run_ctx {
  const dyn_params *p;
  const dyn_run_def *def;
  const char *params_path;
  dyn_model *m;
  dyn_kin kin;
  /* dyn_run_def.torque_file: initial state from its first row, span from its time axis */
  int torque_span;
  int *has_state0;                 /* (nq), NULL without a torque file */
  double *q0_torque, *u0_torque;   /* (nq) */
} dyn_run_ctx;

/* dyn_run_def.progress, if any: DYN_ERR_CALLBACK (err filled) when it asks to stop */
dyn_status dyn_run_report(const dyn_run_ctx *c, double fraction, const char *phase,
                          dyn_error *err);
dyn_status dyn_run_inverse(dyn_run_ctx *c, dyn_run_result *res, dyn_error *err);
dyn_status dyn_run_forward(dyn_run_ctx *c, dyn_run_result *res, dyn_error *err);
/* write res->motion to the params' output_motion_file (if any) and the
 * docs/formats.md#output-kinetics kinetics file */
dyn_status dyn_run_write_outputs(dyn_run_ctx *c, dyn_run_result *res, double step,
                                 dyn_error *err);

/* 1 if joint ij has mobilities (own coordinates or coupled copies): its reactions are reported */
int dyn_joint_has_mobilities(const dyn_model *m, int ij);
/* reaction-load columns (docs/model.md#reactions, README "Outputs") for every joint with
 * mobilities */
dyn_status dyn_reaction_columns(dyn_table *t, const dyn_model *m, int with_external);
/* fill them from per-joint reactions (njoint) and muscle parts (njoint x nmuscle x 3) */
int dyn_reaction_fill(double *row, const dyn_model *m, const dyn_reaction *r,
                      const double *muscle_part, int with_external);

/* the Pipeline's <child>_joint_force_* / _joint_torque_* columns (child frame), mass centres
 * and energies, as the params flags ask (run_output.c) */
dyn_status dyn_extra_columns(dyn_table *t, const dyn_model *m, const dyn_params *p);
int dyn_extra_fill(double *row, const dyn_model *m, const dyn_params *p, const double *q,
                   const double *u, const dyn_reaction *r, dyn_error *err);
/* the same with the segment rotations at q given (Nullable rot, nseg x 9, as
 * dyn_model_calc_segment_poses writes them): no pose computation of its own */
int dyn_extra_fill_rot(double *row, const dyn_model *m, const dyn_params *p, const double *q,
                       const double *u, const dyn_reaction *r, const double *rot, dyn_error *err);
/* src/sim/inverse.c: dyn_model_calc_inverse_dynamics that also writes the segment rotations
 * of every frame (Nullable rot, nframe x nseg x 9) from the engine state it poses anyway, and
 * (Nullable reac_all, nframe x njoint) the reaction of every joint with joint_mask[ij] set, the
 * torques applied, from one system (not one per joint) */
dyn_status dyn_inverse_dynamics_rot(const dyn_model *m, const struct dyn_inverse_def *def,
                                    int nframe, const double *q, const double *u,
                                    const double *udot, int nq, double *tau, double *rot,
                                    struct dyn_reaction *reac_all, const unsigned char *joint_mask,
                                    dyn_error *err);

/* params' `<name> <numbers>` lines (docs/formats.md#params-initial-state) -> initial q, u (SI, nq)
 * and muscle states a0, lm0 (nmuscle; *has_a0 / *has_lm0 set when any line gives them); other names
 * are errors naming the params file and line. */
/* fibre-length inits onto a sim; NaN entries keep the sim's equilibrium lengths (run_forward.c) */
dyn_status dyn_run_set_fiber_inits(dyn_sim *s, const double *lm0, int nm);
dyn_status dyn_run_apply_inits(const dyn_model *m, const dyn_params *p, double *q, double *u,
                              double *a0, int *has_a0, double *lm0, int *has_lm0, dyn_error *err);

int dyn_run_row_count(double start, double end, double step);
double dyn_run_row_time(double start, double end, double step, int i, int n);
dyn_status dyn_check_not_input(const char *out, const char *const *inputs, int n, dyn_error *err);
double dyn_now_s(void);

/* zero-lag (forward-backward) 3rd-order Butterworth low-pass, in place, samples dt_s apart */
dyn_status dyn_lowpass_butter3(double *y, int n, double dt_s, double cutoff_hz, dyn_error *err);

#endif
