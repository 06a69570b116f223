/* c_reference.c -- the C side of the front-end tests (tests/python, tests/octave).
 *
 *   c_reference layout           JSON: sizeof and offsetof of every field of the public
 *                                structs the Python binding mirrors (tests/python/test_layout.py)
 *   c_reference results OUTDIR   JSON: results of the C API, %.17g (exact round trip), for the
 *                                front ends to reproduce: the bundled inverse and forward runs
 *                                (outputs into OUTDIR), muscle geometry at one pose, inverse
 *                                dynamics on arrays, the README example's simulation, one
 *                                optimizer evaluation, energy and mass centres at one state,
 *                                and the wrap objects of tests/model/fixtures/wraplimb.msl.
 * Uses only the public headers in c_api/, as the front ends do. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dynsim.h"
#include "dynsim_io.h"
#include "dynsim_optimize.h"
#include "dynsim_tools.h"

#define PI 3.14159265358979323846 /* the double nearest pi, as Python's math.pi and Octave's pi */

/* ---- layout --------------------------------------------------------------------------------- */
static int first_field;
#define S_BEGIN(T)                                                                         \
  printf("%s\"%s\": {\"sizeof\": %zu, \"fields\": {", first_struct ? "" : ",\n", #T, sizeof(T)); \
  first_struct = 0;                                                                        \
  first_field = 1
#define F(T, f)                                                                       \
  printf("%s\"%s\": %zu", first_field ? "" : ", ", #f, offsetof(T, f));             \
  first_field = 0
#define S_END() printf("}}")

static void layout(void) {
  int first_struct = 1;
  printf("{\n");
  S_BEGIN(dyn_error); F(dyn_error, code); F(dyn_error, file); F(dyn_error, line);
  F(dyn_error, message); S_END();
  S_BEGIN(dyn_q_info); F(dyn_q_info, rotational); F(dyn_q_info, user_per_si);
  F(dyn_q_info, range); F(dyn_q_info, default_value); F(dyn_q_info, locked);
  F(dyn_q_info, clamped); F(dyn_q_info, joint); S_END();
  S_BEGIN(dyn_segment_info); F(dyn_segment_info, mass_kg); F(dyn_segment_info, com_m);
  F(dyn_segment_info, inertia); F(dyn_segment_info, parent_joint);
  F(dyn_segment_info, kinematic); S_END();
  S_BEGIN(dyn_joint_info); F(dyn_joint_info, kind); F(dyn_joint_info, parent);
  F(dyn_joint_info, child); F(dyn_joint_info, nmobility); F(dyn_joint_info, first_q); S_END();
  S_BEGIN(dyn_muscle_info); F(dyn_muscle_info, max_force_N);
  F(dyn_muscle_info, opt_fiber_length_m); F(dyn_muscle_info, tendon_slack_length_m);
  F(dyn_muscle_info, pennation_rad); F(dyn_muscle_info, max_contraction_velocity);
  F(dyn_muscle_info, timescale_s); F(dyn_muscle_info, activation1);
  F(dyn_muscle_info, activation2); F(dyn_muscle_info, damping); F(dyn_muscle_info, model);
  F(dyn_muscle_info, law); F(dyn_muscle_info, has_pulse); F(dyn_muscle_info, onset_s);
  F(dyn_muscle_info, offset_s); F(dyn_muscle_info, level); F(dyn_muscle_info, npoint);
  F(dyn_muscle_info, nwrap); S_END();
  S_BEGIN(dyn_segment_load); F(dyn_segment_load, segment); F(dyn_segment_load, point_m);
  F(dyn_segment_load, force_N); F(dyn_segment_load, torque_Nm); S_END();
  S_BEGIN(dyn_reaction); F(dyn_reaction, contact_force_N); F(dyn_reaction, contact_moment_Nm);
  F(dyn_reaction, resultant_force_N); F(dyn_reaction, gravity_part_N);
  F(dyn_reaction, inertial_part_N); F(dyn_reaction, external_part_N); S_END();
  S_BEGIN(dyn_inverse_def); F(dyn_inverse_def, include_gravity);
  F(dyn_inverse_def, include_restraints); F(dyn_inverse_def, muscle_force_N);
  F(dyn_inverse_def, loads); F(dyn_inverse_def, nload); F(dyn_inverse_def, reaction_joint);
  F(dyn_inverse_def, reactions); F(dyn_inverse_def, internal_magic); S_END();
  S_BEGIN(dyn_sim_def); F(dyn_sim_def, integrator); F(dyn_sim_def, accuracy);
  F(dyn_sim_def, max_step_s); F(dyn_sim_def, muscles); F(dyn_sim_def, excitation);
  F(dyn_sim_def, torque); F(dyn_sim_def, load); F(dyn_sim_def, nload);
  F(dyn_sim_def, user_data); F(dyn_sim_def, q0); F(dyn_sim_def, u0); F(dyn_sim_def, a0);
  F(dyn_sim_def, t0_s); F(dyn_sim_def, enforce_ranges); F(dyn_sim_def, muscle_law);
  F(dyn_sim_def, cvode_dq_jacobian); F(dyn_sim_def, discontinuity_s);
  F(dyn_sim_def, ndiscontinuity); F(dyn_sim_def, equilibrium);
  F(dyn_sim_def, internal_magic); S_END();
  S_BEGIN(dyn_muscle_state); F(dyn_muscle_state, e); F(dyn_muscle_state, a);
  F(dyn_muscle_state, lm); F(dyn_muscle_state, vm); F(dyn_muscle_state, lmt);
  F(dyn_muscle_state, F); S_END();
  S_BEGIN(dyn_motion); F(dyn_motion, name); F(dyn_motion, ncol); F(dyn_motion, nrow);
  F(dyn_motion, colnames); F(dyn_motion, data); F(dyn_motion, in_degrees);
  F(dyn_motion, has_range); F(dyn_motion, range); F(dyn_motion, otherdata);
  F(dyn_motion, calc_derivatives); F(dyn_motion, opensim_header);
  F(dyn_motion, line_of_first_row); F(dyn_motion, line_of_names); F(dyn_motion, warning_list);
  F(dyn_motion, nwarning);
  S_END();
  S_BEGIN(dyn_ktx); F(dyn_ktx, nframes); F(dyn_ktx, nelements); F(dyn_ktx, otherdata);
  F(dyn_ktx, enforce_constraints); F(dyn_ktx, names); F(dyn_ktx, width); F(dyn_ktx, offset);
  F(dyn_ktx, ncol); F(dyn_ktx, data); F(dyn_ktx, line_of_first_row); F(dyn_ktx, line_of_names);
  F(dyn_ktx, warning_list); F(dyn_ktx, nwarning); S_END();
  S_BEGIN(dyn_function); F(dyn_function, id); F(dyn_function, kind); F(dyn_function, n);
  F(dyn_function, x); F(dyn_function, y); F(dyn_function, coef); F(dyn_function, cutoff_hz);
  F(dyn_function, step_zero_below); F(dyn_function, line); S_END();
  S_BEGIN(dyn_read_warning); F(dyn_read_warning, file); F(dyn_read_warning, line);
  F(dyn_read_warning, text); S_END();
  S_BEGIN(dyn_run_def); F(dyn_run_def, model_jnt); F(dyn_run_def, muscle_file);
  F(dyn_run_def, output_dir); F(dyn_run_def, integrator); F(dyn_run_def, tolerance);
  F(dyn_run_def, lowpass); F(dyn_run_def, torque_file); F(dyn_run_def, no_muscles);
  F(dyn_run_def, muscle_law); F(dyn_run_def, equilibrium); F(dyn_run_def, excitation); F(dyn_run_def, user_data);
  F(dyn_run_def, progress); F(dyn_run_def, progress_data); F(dyn_run_def, strict);
  F(dyn_run_def, warning); F(dyn_run_def, warning_data); F(dyn_run_def, internal_magic); S_END();
  S_BEGIN(dyn_run_result); F(dyn_run_result, inverse); F(dyn_run_result, nrow);
  F(dyn_run_result, output_motion); F(dyn_run_result, output_kinetics);
  F(dyn_run_result, rhs_evaluations); F(dyn_run_result, wall_s); F(dyn_run_result, motion);
  F(dyn_run_result, warning_list); F(dyn_run_result, nwarning);
  S_END();
  S_BEGIN(dyn_optimize_progress); F(dyn_optimize_progress, phase);
  F(dyn_optimize_progress, stage); F(dyn_optimize_progress, nstage);
  F(dyn_optimize_progress, horizon_s); F(dyn_optimize_progress, evaluations);
  F(dyn_optimize_progress, max_evaluations); F(dyn_optimize_progress, failures);
  F(dyn_optimize_progress, best_objective); F(dyn_optimize_progress, best_rms_deg);
  F(dyn_optimize_progress, elapsed_s); S_END();
  S_BEGIN(dyn_optimize_def); F(dyn_optimize_def, muscles); F(dyn_optimize_def, nmuscle);
  F(dyn_optimize_def, coords); F(dyn_optimize_def, ncoord); F(dyn_optimize_def, weight_vel);
  F(dyn_optimize_def, effort); F(dyn_optimize_def, failure_penalty_deg);
  F(dyn_optimize_def, integrator); F(dyn_optimize_def, tolerance); F(dyn_optimize_def, threads);
  F(dyn_optimize_def, seed); F(dyn_optimize_def, max_evals);
  F(dyn_optimize_def, global_fraction); F(dyn_optimize_def, starts); F(dyn_optimize_def, stages);
  F(dyn_optimize_def, local); F(dyn_optimize_def, local_step); F(dyn_optimize_def, ftol_abs_deg);
  F(dyn_optimize_def, progress); F(dyn_optimize_def, user_data);
  F(dyn_optimize_def, progress_interval_s); F(dyn_optimize_def, internal_magic); S_END();
  S_BEGIN(dyn_optimize_eval); F(dyn_optimize_eval, objective); F(dyn_optimize_eval, rms_deg);
  F(dyn_optimize_eval, peak_deg);
  F(dyn_optimize_eval, peak_time_s); F(dyn_optimize_eval, peak_coord);
  F(dyn_optimize_eval, rms_vel_deg_s); F(dyn_optimize_eval, effort); F(dyn_optimize_eval, failed);
  F(dyn_optimize_eval, t_reached_s); S_END();
  S_BEGIN(dyn_optimize_result); F(dyn_optimize_result, nmuscle); F(dyn_optimize_result, nx);
  F(dyn_optimize_result, ncoord); F(dyn_optimize_result, x); F(dyn_optimize_result, rms_coord_deg);
  F(dyn_optimize_result, static_x);
  F(dyn_optimize_result, best); F(dyn_optimize_result, best_search);
  F(dyn_optimize_result, evaluations); F(dyn_optimize_result, global_evaluations);
  F(dyn_optimize_result, local_evaluations); F(dyn_optimize_result, failures);
  F(dyn_optimize_result, threads); F(dyn_optimize_result, starts);
  F(dyn_optimize_result, best_start); F(dyn_optimize_result, wall_s); S_END();
  printf("\n}\n");
}

/* ---- results -------------------------------------------------------------------------------- */
static void arr(const char *key, const double *v, int n, int last) {
  printf("  \"%s\": [", key);
  for (int i = 0; i < n; i++) printf("%s%.17g", i ? ", " : "", v[i]);
  printf("]%s\n", last ? "" : ",");
}

static int fail(const dyn_error *e);

/* as arr, NAN printed as NaN (which Python's json reads) */
static void arr_nan(const char *key, const double *v, int n) {
  printf("  \"%s\": [", key);
  for (int i = 0; i < n; i++) {
    if (isnan(v[i])) printf("%sNaN", i ? ", " : "");
    else printf("%s%.17g", i ? ", " : "", v[i]);
  }
  printf("],\n");
}

/* energy, mass centres and planarity of m at (q, u); the wrap objects of every muscle of
 * wraplimb at its default pose */
static int model_extras(const dyn_model *m, const double *q, const double *u) {
  dyn_error err;
  int nq = dyn_model_nq(m), ns = dyn_model_nsegment(m);
  double e[4], *pos = malloc(sizeof(double) * 6 * (ns + 1)), *vel = pos + 3 * (ns + 1);
  if (dyn_model_calc_energy(m, q, u, nq, e, &err) != DYN_OK) return fail(&err);
  if (dyn_model_calc_mass_centers(m, q, u, nq, pos, vel, ns, &err) != DYN_OK) return fail(&err);
  arr("extras_u", u, nq, 0);
  arr("energy", e, 4, 0);
  arr("mass_center_pos", pos, 3 * (ns + 1), 0);
  arr("mass_center_vel", vel, 3 * (ns + 1), 0);
  printf("  \"is_planar\": %d,\n", dyn_model_is_planar(m));
  free(pos);

  dyn_model *w = dyn_model_load("tests/model/fixtures/wraplimb.jnt",
                                "tests/model/fixtures/wraplimb.msl", &err);
  if (!w) return fail(&err);
  int wq = dyn_model_nq(w), wm = dyn_model_nmuscle(w);
  double qw[64];
  for (int i = 0; i < wq && i < 64; i++) {
    dyn_q_info qi;
    dyn_model_get_q_info(w, i, &qi);
    qw[i] = qi.default_value;
  }
  arr("wrap_q", qw, wq, 0);
  printf("  \"wrap_is_planar\": %d,\n", dyn_model_is_planar(w));
  for (int im = 0; im < wm; im++) {
    dyn_muscle_info mi;
    dyn_model_get_muscle_info(w, im, &mi);
    int wr[16];
    double tan[16 * 6];
    if (mi.nwrap > 16) { fprintf(stderr, "too many wraps\n"); return 2; }
    if (dyn_model_calc_muscle_wraps(w, qw, wq, im, wr, tan, mi.nwrap, &err) != DYN_OK)
      return fail(&err);
    printf("  \"wrap_%s_names\": [", dyn_model_muscle_name(w, im));
    for (int k = 0; k < mi.nwrap; k++)
      printf("%s\"%s\"", k ? ", " : "", dyn_model_muscle_wrap_name(w, im, k));
    printf("],\n  \"wrap_%s_wrapping\": [", dyn_model_muscle_name(w, im));
    for (int k = 0; k < mi.nwrap; k++) printf("%s%d", k ? ", " : "", wr[k]);
    printf("],\n");
    char key[300];
    snprintf(key, sizeof key, "wrap_%s_tangent", dyn_model_muscle_name(w, im));
    arr_nan(key, tan, 6 * mi.nwrap);
  }
  dyn_model_destroy(w);

  /* the excitation functions of tests/unit/fixtures/excitation.msl at x = -0.05 .. 0.5 */
  dyn_model *x = dyn_model_load("tests/unit/fixtures/bad_models/two_link.jnt",
                                "tests/unit/fixtures/excitation.msl", &err);
  if (!x) return fail(&err);
  for (int im = 0; im < dyn_model_nmuscle(x); im++) {
    int g = 0;
    const dyn_function *f = dyn_model_muscle_excitation(x, im, &g);
    if (!f) continue;
    double v[12];
    for (int k = 0; k < 12; k++) v[k] = dyn_function_eval(f, -0.05 + 0.05 * k, NULL, NULL);
    char key[300];
    snprintf(key, sizeof key, "excitation_%s", dyn_model_muscle_name(x, im));
    arr(key, v, 12, 0);
  }
  dyn_model_destroy(x);
  return 0;
}

static int fail(const dyn_error *e) {
  fprintf(stderr, "c_reference: %s:%d: %s\n", e->file, e->line, e->message);
  return 2;
}

/* one run: its column names and row-major data */
static int run(const char *key, const char *params, const char *outdir, dyn_run_result *r) {
  dyn_error err;
  dyn_run_def def = dyn_run_def_default();
  def.output_dir = outdir;
  if (dyn_run_params(params, &def, r, &err) != DYN_OK) return fail(&err);
  printf("  \"%s_columns\": [", key);
  for (int c = 0; c < r->motion.ncol; c++) printf("%s\"%s\"", c ? ", " : "", r->motion.colnames[c]);
  printf("],\n");
  char k[64];
  snprintf(k, sizeof k, "%s_data", key);
  arr(k, r->motion.data, r->motion.nrow * r->motion.ncol, 0);
  return 0;
}

static int results(const char *outdir) {
  dyn_error err;
  printf("{\n");
  dyn_run_result inv, fwd;
  if (run("inverse", "data/params_inverse.txt", outdir, &inv)) return 2;
  if (run("forward", "data/params_forward.txt", outdir, &fwd)) return 2;

  /* inverse dynamics on arrays from the inverse run's own q, q', q'' (deg -> rad) */
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", "data/kick_nominal.msl", &err);
  if (!m) return fail(&err);
  int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m), n = inv.motion.nrow;
  double *q = malloc(sizeof(double) * 4 * n * nq), *u = q + n * nq, *ud = u + n * nq,
         *tau = ud + n * nq;
  for (int i = 0; i < nq; i++) {
    char name[3][256];
    snprintf(name[0], 256, "%s", dyn_model_q_name(m, i));
    snprintf(name[1], 256, "%s_vel", dyn_model_q_name(m, i));
    snprintf(name[2], 256, "%s_acc", dyn_model_q_name(m, i));
    int col[3];
    for (int k = 0; k < 3; k++) col[k] = dyn_motion_find_column(&inv.motion, name[k]);
    if (col[0] < 0 || col[1] < 0 || col[2] < 0) { fprintf(stderr, "column missing\n"); return 2; }
    for (int f = 0; f < n; f++) {
      const double *row = inv.motion.data + f * inv.motion.ncol;
      q[f * nq + i] = row[col[0]] * PI / 180;
      u[f * nq + i] = row[col[1]] * PI / 180;
      ud[f * nq + i] = row[col[2]] * PI / 180;
    }
  }
  if (dyn_model_calc_inverse_dynamics(m, NULL, n, q, u, ud, nq, tau, &err) != DYN_OK)
    return fail(&err);
  arr("arrays_tau", tau, n * nq, 0);

  /* muscle geometry at hip 20 deg, knee 60 deg */
  double q1[2] = {20 * PI / 180, 60 * PI / 180}, *lmt = malloc(sizeof(double) * nm * (1 + nq));
  if (dyn_model_calc_muscle_geometry(m, q1, nq, lmt, nm, lmt + nm, &err) != DYN_OK)
    return fail(&err);
  arr("geometry_q", q1, 2, 0);
  arr("geometry_lmt", lmt, nm, 0);
  arr("geometry_r", lmt + nm, nm * nq, 0);
  double u1[2] = {1.5, -2.25}; /* rad/s */
  if (model_extras(m, q1, u1)) return 2;

  /* the README example's simulation, q after every 0.01 s step to 0.4 s */
  double q0[2] = {-25 / 57.29578, 100 / 57.29578}, qs[40 * 2];
  dyn_sim_def sd = dyn_sim_def_default();
  sd.q0 = q0;
  dyn_sim *s = dyn_sim_create(m, &sd, &err);
  if (!s) return fail(&err);
  for (int k = 0; k < 40; k++) {
    if (dyn_sim_step(s, 0.01) != DYN_OK) return fail(dyn_sim_error(s));
    dyn_sim_get_q(s, qs + 2 * k, 2);
  }
  arr("sim_q0", q0, 2, 0);
  arr("sim_q", qs, 80, 0);
  dyn_sim_destroy(s);

  /* one optimizer evaluation at the muscle file's pulses (search tolerance) */
  dyn_optimizer *o = dyn_optimizer_create("data/params_forward.txt", "data/kick.mot", NULL, &err);
  if (!o) return fail(&err);
  int nx = dyn_optimizer_nx(o), nc = dyn_optimizer_ncoord(o);
  double *x = malloc(sizeof(double) * (size_t)nx), *rc = malloc(sizeof(double) * (size_t)nc);
  if (!x || !rc) return 1;
  dyn_optimizer_get_initial_x(o, x, nx);
  dyn_optimize_eval ev;
  if (dyn_optimizer_evaluate(o, x, nx, 0, &ev, rc, nc, &err) != DYN_OK) return fail(&err);
  arr("opt_x", x, nx, 0);
  double evv[3] = {ev.objective, ev.rms_deg, ev.t_reached_s};
  arr("opt_eval", evv, 3, 0);
  arr("opt_rms_coord", rc, nc, 1);
  free(x);
  free(rc);
  dyn_optimizer_destroy(o);
  printf("}\n");

  free(lmt);
  free(q);
  dyn_model_destroy(m);
  dyn_run_result_free(&inv);
  dyn_run_result_free(&fwd);
  return 0;
}

int main(int argc, char **argv) {
  if (argc == 2 && !strcmp(argv[1], "layout")) {
    layout();
    return 0;
  }
  if (argc == 3 && !strcmp(argv[1], "results")) return results(argv[2]);
  fprintf(stderr, "usage: c_reference layout | results OUTDIR\n");
  return 1;
}
