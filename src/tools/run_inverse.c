/* run_inverse.c -- the inverse-dynamics half of dyn_run_params (docs/formats.md#ktx-prescribed):
 * every coordinate prescribed by the smoothed kinetics data; the joint torques tau = M(q) q'' +
 * C(q, q') - (gravity + restraints) come from Simbody's residual-force computation. */
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "tools/tools_internal.h"

dyn_status dyn_run_inverse(dyn_run_ctx *c, dyn_run_result *res, dyn_error *err) {
  const dyn_model *m = c->m;
  const int nq = dyn_model_nq(m);
  if (c->p->muscle_file && dyn_model_nmuscle(m) > 0) {
    return dyn_error_set(err, DYN_ERR_UNSUPPORTED, c->params_path, c->p->muscle_file_line,
                         "inverse dynamics with a muscle file: muscle forces along a prescribed "
                         "motion are not supported yet; remove muscle_file for the lab's "
                         "inverse-dynamics run (the torques are then the net joint moments)");
  }
  /* docs/formats.md#ktx-prescribed: start, end and step come from the data */
  const double start = c->kin.t0, end = c->kin.t1;
  const double step = (end - start) / (c->kin.nframe - 1);
  const int n = dyn_run_row_count(start, end, step);
  double *q = malloc(sizeof(double) * (size_t)n * nq), *u = malloc(sizeof(double) * (size_t)n * nq);
  double *a = malloc(sizeof(double) * (size_t)n * nq), *tau = malloc(sizeof(double) * (size_t)n * nq);
  dyn_table t;
  memset(&t, 0, sizeof t);
  dyn_reaction *reac = NULL;
  unsigned char *mask = NULL;
  dyn_segment_load *loads = NULL;
  double *rot = NULL;
  dyn_status st = DYN_OK;
  if (!q || !u || !a || !tau) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  for (int r = 0; r < n; r++) {
    double tr = dyn_run_row_time(start, end, step, r, n);
    for (int i = 0; i < nq; i++) {
      dyn_kin_eval(&c->kin, m, i, tr, &q[r * nq + i], &u[r * nq + i], &a[r * nq + i]);
    }
  }
  /* external loads of the kinetics file at the frame times (docs/formats.md#ktx-element-names) */
  const int nl = c->kin.nload;
  if (nl > 0) {
    loads = calloc((size_t)n * nl, sizeof *loads);
    if (!loads) {
      st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
      goto done;
    }
    for (int r = 0; r < n; r++) {
      dyn_kin_eval_loads(&c->kin, dyn_run_row_time(start, end, step, r, n), loads + (size_t)r * nl);
    }
  }
  if ((st = dyn_run_report(c, 0.2, "inverse", err)) != DYN_OK) goto done;
  dyn_inverse_def idef = dyn_inverse_def_default();
  idef.loads = loads;
  idef.nload = nl;
  const int nj = dyn_model_njoint(m), ns = dyn_model_nsegment(m);
  const int want_reac = c->p->output_joint_reaction_forces || c->p->output_joint_reaction_torques;
  /* one pass over the frames: the torques, every segment's rotation (the child-frame reaction
   * columns) and every joint's reaction with those torques applied (docs/model.md#reactions),
   * all from one Simbody system (the one the model kept from its assembly at load) and one
   * state with its velocity kinematics realized per frame */
  if (want_reac) {
    rot = malloc(sizeof(double) * 9 * ((size_t)n * ns + 1));
    reac = calloc((size_t)n * nj + 1, sizeof *reac);
    mask = calloc((size_t)nj + 1, 1);
    if (!rot || !reac || !mask) {
      st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
      goto done;
    }
    for (int ij = 0; ij < nj; ij++) mask[ij] = (unsigned char)dyn_joint_has_mobilities(m, ij);
  }
  st = dyn_inverse_dynamics_rot(m, &idef, n, q, u, a, nq, tau, rot, reac, mask, err);
  if (st) goto done;
  if ((st = dyn_run_report(c, 0.9, "inverse", err)) != DYN_OK) goto done;
  /* columns: time, q (deg), q_vel, q_acc (the smoothed kinematics), q_torque (N m) */
  dyn_table_add_column(&t, "time");
  for (int i = 0; i < nq; i++) dyn_table_add_column(&t, "%s", dyn_model_q_name(m, i));
  for (int i = 0; i < nq; i++) dyn_table_add_column(&t, "%s_vel", dyn_model_q_name(m, i));
  for (int i = 0; i < nq; i++) dyn_table_add_column(&t, "%s_acc", dyn_model_q_name(m, i));
  for (int i = 0; i < nq; i++) dyn_table_add_column(&t, "%s_torque", dyn_model_q_name(m, i));
  if (c->p->output_joint_reaction_forces) dyn_reaction_columns(&t, m, nl > 0);
  dyn_extra_columns(&t, m, c->p);
  if ((st = dyn_table_check(&t, err)) != DYN_OK) goto done;
  for (int r = 0; r < n; r++) {
    double *row = dyn_table_new_row(&t);
    if (!row) {
      st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
      goto done;
    }
    row[0] = dyn_run_row_time(start, end, step, r, n);
    for (int i = 0; i < nq; i++) {
      dyn_q_info qi;
      dyn_model_get_q_info(m, i, &qi);
      row[1 + i] = q[r * nq + i] * qi.user_per_si;
      row[1 + nq + i] = u[r * nq + i] * qi.user_per_si;
      row[1 + 2 * nq + i] = a[r * nq + i] * qi.user_per_si;
      row[1 + 3 * nq + i] = tau[r * nq + i];
    }
    int k = 1 + 4 * nq;
    if (c->p->output_joint_reaction_forces) {
      k += dyn_reaction_fill(row + k, m, reac + (size_t)r * nj, NULL, nl > 0);
    }
    if (dyn_extra_fill_rot(row + k, m, c->p, q + (size_t)r * nq, u + (size_t)r * nq,
                           want_reac ? reac + (size_t)r * nj : NULL,
                           rot ? rot + (size_t)r * 9 * ns : NULL, err) < 0) {
      st = err ? err->code : DYN_ERR_INTERNAL;
      goto done;
    }
  }
  dyn_table_to_motion(&t, &res->motion);
  res->nrow = n;
  if ((st = dyn_run_report(c, 1.0, "writing", err)) != DYN_OK) goto done;
  st = dyn_run_write_outputs(c, res, step, err);
done:
  free(rot);
  free(reac);
  free(mask);
  free(loads);
  dyn_table_free(&t);
  free(q);
  free(u);
  free(a);
  free(tau);
  return st;
}
