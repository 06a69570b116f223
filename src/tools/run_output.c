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

/* joints with mobilities: their own coordinates, or coupled copies (a massive patella, the
 * vertebrae of a spread spine roll; docs/model.md#coupled-coordinates) */
int dyn_joint_has_mobilities(const dyn_model *m, int ij) {
  dyn_joint_info ji;
  return dyn_model_get_joint_info(m, ij, &ji) == DYN_OK && ji.kind != DYN_JOINT_WELD &&
         ji.kind != DYN_JOINT_KINEMATIC;
}

static int has_coordinates(const dyn_model *m, int ij) { return dyn_joint_has_mobilities(m, ij); }

/* per joint J (parent-frame components, N): J_reaction_x/y/z/net = contact (bone-on-bone)
 * load on the child from the parent; J_resultant_x/y/net = muscles lumped as joint torques;
 * decomposition of the contact load: J_reaction_gravity_x/y, J_reaction_inertial_x/y,
 * J_reaction_muscles_x/y (sum), J_reaction_external_x/y (runs with external loads) and
 * J_reaction_<muscle>_x/y per crossing muscle. A model that is not planar
 * (dyn_model_is_planar) has a _z column after every _y. */
static void add_xyz(dyn_table *t, int z, const char *j, const char *what) {
  dyn_table_add_column(t, "%s_%s_x", j, what);
  dyn_table_add_column(t, "%s_%s_y", j, what);
  if (z) dyn_table_add_column(t, "%s_%s_z", j, what);
}

dyn_status dyn_reaction_columns(dyn_table *t, const dyn_model *m, int with_external) {
  const int z = !dyn_model_is_planar(m);
  char part[300];
  for (int ij = 0; ij < dyn_model_njoint(m); ij++) {
    if (!has_coordinates(m, ij)) continue;
    const char *j = dyn_model_joint_name(m, ij);
    const char *c3[] = {"x", "y", "z", "net"};
    for (int i = 0; i < 4; i++) dyn_table_add_column(t, "%s_reaction_%s", j, c3[i]);
    add_xyz(t, z, j, "resultant");
    dyn_table_add_column(t, "%s_resultant_net", j);
    const char *parts[] = {"gravity", "inertial", "muscles"};
    for (int p = 0; p < 3; p++) {
      snprintf(part, sizeof part, "reaction_%s", parts[p]);
      add_xyz(t, z, j, part);
    }
    if (with_external) add_xyz(t, z, j, "reaction_external");
    for (int im = 0; im < dyn_model_nmuscle(m); im++) {
      if (!dyn_model_muscle_crosses(m, im, ij)) continue;
      snprintf(part, sizeof part, "reaction_%s", dyn_model_muscle_name(m, im));
      add_xyz(t, z, j, part);
    }
  }
  return t->status;
}

int dyn_reaction_fill(double *row, const dyn_model *m, const dyn_reaction *r,
                      const double *muscle_part, int with_external) {
  int k = 0;
  const int nm = dyn_model_nmuscle(m), nc = dyn_model_is_planar(m) ? 2 : 3;
  for (int ij = 0; ij < dyn_model_njoint(m); ij++) {
    if (!has_coordinates(m, ij)) continue;
    const dyn_reaction *x = &r[ij];
    const double *c = x->contact_force_N, *res = x->resultant_force_N;
    row[k++] = c[0];
    row[k++] = c[1];
    row[k++] = c[2];
    row[k++] = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    for (int i = 0; i < nc; i++) row[k++] = res[i];
    row[k++] = sqrt(res[0] * res[0] + res[1] * res[1] + res[2] * res[2]);
    double mus[3] = {0, 0, 0};
    for (int im = 0; im < nm && muscle_part; im++) {
      for (int i = 0; i < 3; i++) mus[i] += muscle_part[((size_t)ij * nm + im) * 3 + i];
    }
    for (int i = 0; i < nc; i++) row[k++] = x->gravity_part_N[i];
    for (int i = 0; i < nc; i++) row[k++] = x->inertial_part_N[i];
    for (int i = 0; i < nc; i++) row[k++] = mus[i];
    if (with_external) {
      for (int i = 0; i < nc; i++) row[k++] = x->external_part_N[i];
    }
    for (int im = 0; im < nm; im++) {
      if (!dyn_model_muscle_crosses(m, im, ij)) continue;
      for (int i = 0; i < nc; i++) {
        row[k++] = muscle_part ? muscle_part[((size_t)ij * nm + im) * 3 + i] : 0;
      }
    }
  }
  return k;
}

/* docs/formats.md#output-motion: the Pipeline's own reaction columns, per joint with
 * coordinates named by its child segment, in the CHILD frame (SD/FAST's sdreac convention):
 * <child>_joint_force_px,py,pz (the point, written as 0 0 0), _vx,vy,vz (the contact force);
 * <child>_joint_torque_vx,vy,vz (the contact moment at the child's joint origin). Then the
 * mass centres (<seg>_px/py/pz per segment with mass, mass_center_px/py/pz for the whole body;
 * velocities v_<seg>_x/y/z, v_mass_center_x/y/z; ground frame, m and m/s) and the energies
 * (kinetic_energy, potential_energy, restraint_energy, sys_energy; J). */
dyn_status dyn_extra_columns(dyn_table *t, const dyn_model *m, const dyn_params *p) {
  for (int ij = 0; ij < dyn_model_njoint(m); ij++) {
    dyn_joint_info ji;
    if (!has_coordinates(m, ij) || dyn_model_get_joint_info(m, ij, &ji) != DYN_OK) continue;
    const char *c = dyn_model_segment_name(m, ji.child);
    const char *pv[] = {"px", "py", "pz", "vx", "vy", "vz"};
    for (int i = 0; p->output_joint_reaction_forces && i < 6; i++) {
      dyn_table_add_column(t, "%s_joint_force_%s", c, pv[i]);
    }
    for (int i = 3; p->output_joint_reaction_torques && i < 6; i++) {
      dyn_table_add_column(t, "%s_joint_torque_%s", c, pv[i]);
    }
  }
  const int ns = dyn_model_nsegment(m);
  for (int pass = 0; pass < 2; pass++) {
    if (!(pass ? p->output_mass_center_velocities : p->output_mass_center_positions)) continue;
    for (int s = 0; s <= ns; s++) {
      dyn_segment_info si;
      if (s < ns && (dyn_model_get_segment_info(m, s, &si) != DYN_OK || si.mass_kg <= 0)) continue;
      const char *name = s < ns ? dyn_model_segment_name(m, s) : "mass_center";
      if (pass) {
        add_xyz(t, 1, "v", name);
      } else {
        dyn_table_add_column(t, "%s_px", name);
        dyn_table_add_column(t, "%s_py", name);
        dyn_table_add_column(t, "%s_pz", name);
      }
    }
  }
  if (p->output_system_energy) {
    dyn_table_add_column(t, "kinetic_energy");
    dyn_table_add_column(t, "potential_energy");
    dyn_table_add_column(t, "restraint_energy");
    dyn_table_add_column(t, "sys_energy");
  }
  return t->status;
}

/* fill the columns of dyn_extra_columns at state (q, u) (nq, SI) with the reactions r (njoint;
 * Nullable when neither reaction flag is set); returns the count, or -1 with err set */
int dyn_extra_fill(double *row, const dyn_model *m, const dyn_params *p, const double *q,
                   const double *u, const dyn_reaction *r, dyn_error *err) {
  return dyn_extra_fill_rot(row, m, p, q, u, r, NULL, err);
}

int dyn_extra_fill_rot(double *row, const dyn_model *m, const dyn_params *p, const double *q,
                       const double *u, const dyn_reaction *r, const double *rot_given,
                       dyn_error *err) {
  const int nq = dyn_model_nq(m), ns = dyn_model_nsegment(m);
  const int reac = p->output_joint_reaction_forces || p->output_joint_reaction_torques;
  const int centres = p->output_mass_center_positions || p->output_mass_center_velocities;
  /* scratch only for what is not given: the rotations (with the poses' origins), the centres */
  const int poses = reac && !rot_given;
  double *rot = poses ? calloc(9 * (size_t)ns + 1, sizeof *rot) : NULL;
  double *pos = poses || centres ? calloc(6 * (size_t)ns + 7, sizeof *pos) : NULL;
  double *vel = pos ? pos + 3 * (size_t)ns + 3 : NULL;
  int k = 0;
  if ((poses && !rot) || ((poses || centres) && !pos)) {
    dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    k = -1;
    goto done;
  }
  if (reac) {
    if (poses && dyn_model_calc_segment_poses(m, q, nq, pos, rot, ns, err) != DYN_OK) {
      k = -1;
      goto done;
    }
    const double *R = rot_given ? rot_given : rot;
    for (int ij = 0; r && ij < dyn_model_njoint(m); ij++) {
      dyn_joint_info ji;
      if (!has_coordinates(m, ij) || dyn_model_get_joint_info(m, ij, &ji) != DYN_OK) continue;
      /* parent frame -> child frame: R_GC^T R_GP v */
      const double *RP = R + 9 * ji.parent, *RC = R + 9 * ji.child;
      double v[2][3], g[3];
      for (int w = 0; w < 2; w++) {
        const double *src = w ? r[ij].contact_moment_Nm : r[ij].contact_force_N;
        for (int i = 0; i < 3; i++) g[i] = RP[3 * i] * src[0] + RP[3 * i + 1] * src[1] + RP[3 * i + 2] * src[2];
        for (int i = 0; i < 3; i++) v[w][i] = RC[i] * g[0] + RC[3 + i] * g[1] + RC[6 + i] * g[2];
      }
      if (p->output_joint_reaction_forces) {
        row[k++] = 0;
        row[k++] = 0;
        row[k++] = 0;
        for (int i = 0; i < 3; i++) row[k++] = v[0][i];
      }
      if (p->output_joint_reaction_torques) {
        for (int i = 0; i < 3; i++) row[k++] = v[1][i];
      }
    }
  }
  if (centres) {
    if (dyn_model_calc_mass_centers(m, q, u, nq, pos, vel, ns, err) != DYN_OK) {
      k = -1;
      goto done;
    }
    for (int pass = 0; pass < 2; pass++) {
      if (!(pass ? p->output_mass_center_velocities : p->output_mass_center_positions)) continue;
      for (int s = 0; s <= ns; s++) {
        dyn_segment_info si;
        if (s < ns && (dyn_model_get_segment_info(m, s, &si) != DYN_OK || si.mass_kg <= 0)) continue;
        for (int i = 0; i < 3; i++) row[k++] = (pass ? vel : pos)[3 * s + i];
      }
    }
  }
  if (p->output_system_energy) {
    double e[4];
    if (dyn_model_calc_energy(m, q, u, nq, e, err) != DYN_OK) {
      k = -1;
      goto done;
    }
    for (int i = 0; i < 4; i++) row[k++] = e[i];
  }
done:
  free(rot);
  free(pos);
  return k;
}
