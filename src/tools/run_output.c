/* run_output.c -- write a run's output motion (docs/formats.md#output-motion) and output kinetics
 * (docs/formats.md#output-kinetics) files. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "tools/tools_internal.h"

static const char *out_path(dyn_run_ctx *c, const char *name, char *buf, size_t n) {
  if (!name || !c->def->output_dir) return name;
  const char *base = strrchr(name, '/');
  snprintf(buf, n, "%s/%s", c->def->output_dir, base ? base + 1 : name);
  return buf;
}

static dyn_status write_outputs(dyn_run_ctx *c, dyn_run_result *res, double step,
                                dyn_error *err);

/* all or nothing: both files are renamed into place only when both were written */
dyn_status dyn_run_write_outputs(dyn_run_ctx *c, dyn_run_result *res, double step,
                                 dyn_error *err) {
  dyn_output_batch_begin();
  dyn_status st = write_outputs(c, res, step, err);
  dyn_status st2 = dyn_output_batch_end(st == DYN_OK, st == DYN_OK ? err : NULL);
  if (st == DYN_OK) st = st2;
  if (st != DYN_OK) res->output_motion[0] = res->output_kinetics[0] = '\0';
  return st;
}

static dyn_status write_outputs(dyn_run_ctx *c, dyn_run_result *res, double step,
                                dyn_error *err) {
  char buf[4096];
  const char *motion = out_path(c, c->p->output_motion_file, buf, sizeof buf);
  if (motion) {
    dyn_status st = dyn_motion_write(motion, &res->motion, step, err);
    if (st) return st;
    snprintf(res->output_motion, sizeof res->output_motion, "%s", motion);
  }
  const char *kin = out_path(c, c->p->output_kinetics_file, buf, sizeof buf);
  if (!kin) return DYN_OK;
  /* docs/formats.md#output-kinetics: time and q, q_vel, q_acc per coordinate, user units; dynsim
   * appends the muscle columns the output flags asked for (activations, <m>_len, <m>_fib_len,
   * <m>_fib_vel, <m>_frc), so a forward run's muscle states are in the kinetics file too
   * (README). */
  const dyn_model *m = c->m;
  const int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m);
  int *src = calloc((size_t)res->motion.ncol + 1 + 3 * (size_t)nq, sizeof(int));
  dyn_ktx k;
  memset(&k, 0, sizeof k);
  if (!src) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  int ne = 0;
  const char **names = calloc((size_t)res->motion.ncol + 1 + 3 * (size_t)nq, sizeof(char *));
  char(*buf3)[256] = calloc(3 * (size_t)nq + 1, sizeof *buf3);
  dyn_status st = DYN_OK;
  if (!names || !buf3) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  names[ne] = "time";
  src[ne++] = dyn_motion_find_column(&res->motion, "time");
  for (int i = 0; i < nq; i++) {
    const char *suf[3] = {"", "_vel", "_acc"};
    for (int j = 0; j < 3; j++) {
      snprintf(buf3[3 * i + j], sizeof buf3[0], "%s%s", dyn_model_q_name(m, i), suf[j]);
      names[ne] = buf3[3 * i + j];
      src[ne++] = dyn_motion_find_column(&res->motion, buf3[3 * i + j]);
    }
  }
  for (int col = 0; col < res->motion.ncol; col++) {
    const char *cn = res->motion.colnames[col];
    for (int im = 0; im < nm; im++) {
      const char *mn = dyn_model_muscle_name(m, im);
      size_t L = strlen(mn);
      if (strncmp(cn, mn, L) != 0) continue;
      const char *rest = cn + L;
      if (!*rest || !strcmp(rest, "_len") || !strcmp(rest, "_fib_len") ||
          !strcmp(rest, "_fib_vel") || !strcmp(rest, "_frc")) {
        names[ne] = cn;
        src[ne++] = col;
        break;
      }
    }
  }
  k.nframes = res->motion.nrow;
  k.nelements = ne;
  k.otherdata = ne - (3 * nq + 1);
  k.enforce_constraints = 1;
  k.names = calloc((size_t)k.nelements, sizeof(char *));
  k.width = calloc((size_t)k.nelements, sizeof(int));
  k.offset = calloc((size_t)k.nelements, sizeof(int));
  k.ncol = k.nelements;
  k.data = calloc((size_t)k.nframes * (size_t)k.ncol + 1, sizeof(double));
  if (!k.names || !k.width || !k.offset || !k.data) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  for (int e = 0; e < k.nelements; e++) {
    k.names[e] = dyn_strdup(names[e]);
    k.width[e] = 1;
    k.offset[e] = e;
    if (!k.names[e]) {
      st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
      goto done;
    }
  }
  for (int r = 0; r < k.nframes; r++) {
    for (int e = 0; e < k.nelements; e++) {
      k.data[(size_t)r * k.ncol + e] =
          src[e] >= 0 ? res->motion.data[(size_t)r * res->motion.ncol + src[e]] : 0.0;
    }
  }
  st = dyn_ktx_write(kin, &k, err);
  if (st == DYN_OK) snprintf(res->output_kinetics, sizeof res->output_kinetics, "%s", kin);
done:
  dyn_ktx_free(&k);
  free(src);
  free(names);
  free(buf3);
  return st;
}

static int has_coordinates(const dyn_model *m, int ij) {
  dyn_joint_info ji;
  return dyn_model_get_joint_info(m, ij, &ji) == DYN_OK && ji.nmobility > 0;
}

/* per joint J (parent-frame components, N): J_reaction_x/y/z/net = contact (bone-on-bone)
 * load on the child from the parent; J_resultant_x/y/net = muscles lumped as joint torques;
 * decomposition of the contact load: J_reaction_gravity_x/y, J_reaction_inertial_x/y,
 * J_reaction_muscles_x/y (sum), J_reaction_external_x/y (runs with external loads) and
 * J_reaction_<muscle>_x/y per crossing muscle. */
dyn_status dyn_reaction_columns(dyn_table *t, const dyn_model *m, int with_external) {
  for (int ij = 0; ij < dyn_model_njoint(m); ij++) {
    if (!has_coordinates(m, ij)) continue;
    const char *j = dyn_model_joint_name(m, ij);
    const char *c3[] = {"x", "y", "z", "net"};
    for (int i = 0; i < 4; i++) dyn_table_add_column(t, "%s_reaction_%s", j, c3[i]);
    dyn_table_add_column(t, "%s_resultant_x", j);
    dyn_table_add_column(t, "%s_resultant_y", j);
    dyn_table_add_column(t, "%s_resultant_net", j);
    const char *parts[] = {"gravity", "inertial", "muscles"};
    for (int p = 0; p < 3; p++) {
      dyn_table_add_column(t, "%s_reaction_%s_x", j, parts[p]);
      dyn_table_add_column(t, "%s_reaction_%s_y", j, parts[p]);
    }
    if (with_external) {
      dyn_table_add_column(t, "%s_reaction_external_x", j);
      dyn_table_add_column(t, "%s_reaction_external_y", j);
    }
    for (int im = 0; im < dyn_model_nmuscle(m); im++) {
      if (!dyn_model_muscle_crosses(m, im, ij)) continue;
      dyn_table_add_column(t, "%s_reaction_%s_x", j, dyn_model_muscle_name(m, im));
      dyn_table_add_column(t, "%s_reaction_%s_y", j, dyn_model_muscle_name(m, im));
    }
  }
  return t->status;
}

int dyn_reaction_fill(double *row, const dyn_model *m, const dyn_reaction *r,
                      const double *muscle_part, int with_external) {
  int k = 0;
  const int nm = dyn_model_nmuscle(m);
  for (int ij = 0; ij < dyn_model_njoint(m); ij++) {
    if (!has_coordinates(m, ij)) continue;
    const dyn_reaction *x = &r[ij];
    const double *c = x->contact_force_N, *res = x->resultant_force_N;
    row[k++] = c[0];
    row[k++] = c[1];
    row[k++] = c[2];
    row[k++] = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    row[k++] = res[0];
    row[k++] = res[1];
    row[k++] = sqrt(res[0] * res[0] + res[1] * res[1] + res[2] * res[2]);
    double mus[2] = {0, 0};
    for (int im = 0; im < nm && muscle_part; im++) {
      mus[0] += muscle_part[((size_t)ij * nm + im) * 3 + 0];
      mus[1] += muscle_part[((size_t)ij * nm + im) * 3 + 1];
    }
    row[k++] = x->gravity_part_N[0];
    row[k++] = x->gravity_part_N[1];
    row[k++] = x->inertial_part_N[0];
    row[k++] = x->inertial_part_N[1];
    row[k++] = mus[0];
    row[k++] = mus[1];
    if (with_external) {
      row[k++] = x->external_part_N[0];
      row[k++] = x->external_part_N[1];
    }
    for (int im = 0; im < nm; im++) {
      if (!dyn_model_muscle_crosses(m, im, ij)) continue;
      row[k++] = muscle_part ? muscle_part[((size_t)ij * nm + im) * 3 + 0] : 0;
      row[k++] = muscle_part ? muscle_part[((size_t)ij * nm + im) * 3 + 1] : 0;
    }
  }
  return k;
}
