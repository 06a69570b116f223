/* external_load_test.c -- external segment loads (docs/formats.md#ktx-element-names: `<seg>_force`
 * = point then force, `<seg>_torque`, segment frame, point from the segment origin).
 * 1. Anti-gravity: a force -m_s g applied at each segment's mass centre cancels gravity, so at
 *    any pose and at rest inverse dynamics needs no joint torque (1e-9 N m) and the hip carries
 *    nothing (contact 1e-9 of the weight), with the decomposition gravity + external = 0.
 * 2. The same loads through a sim's load callback: the leg stays at rest (udot 1e-9).
 * 3. A free torque T about z on the tibia: the knee and hip torques drop by exactly T_z's
 *    projection on each joint axis (knee axis -z: +T; hip axis +z: -T), i.e.
 *    tau_loaded = tau - (axis . T) for both joints (1e-9 N m).
 * 4. The run tool reads a `tibia_force` element of a .ktx (6 numbers) and gives the same torques
 *    as the API with the same load (1e-9 N m). */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim_tools.h"

static int nseg_loaded;
static dyn_segment_load antigrav[8];

static void make_antigravity(const dyn_model *m, const double *q) {
  double g[3], pos[3 * 16], R[9 * 16];
  dyn_error err;
  dyn_model_get_gravity(m, g);
  int ns = dyn_model_nsegment(m);
  dyn_model_calc_segment_poses(m, q, dyn_model_nq(m), pos, R, ns, &err);
  nseg_loaded = 0;
  for (int s = 0; s < ns; s++) {
    dyn_segment_info si;
    dyn_model_get_segment_info(m, s, &si);
    if (si.mass_kg <= 0 || si.parent_joint < 0) continue;
    dyn_segment_load *L = &antigrav[nseg_loaded++];
    memset(L, 0, sizeof *L);
    L->segment = s;
    for (int i = 0; i < 3; i++) {
      L->point_m[i] = si.com_m[i];
      /* force in the segment frame: R^T (-m g) */
      double f = 0;
      for (int j = 0; j < 3; j++) f += R[9 * s + 3 * j + i] * (-si.mass_kg * g[j]);
      L->force_N[i] = f;
    }
  }
}

static int loads_cb(double t, int n, dyn_segment_load *loads, void *ud) {
  for (int i = 0; i < n; i++) loads[i] = antigrav[i];
  return 0;
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", NULL, &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 1;
  }
  int hip = -1;
  for (int j = 0; j < dyn_model_njoint(m); j++) {
    if (!strcmp(dyn_model_joint_name(m, j), "hip")) hip = j;
  }
  const double W = (9.3014 + 5.2741) * 9.80665;
  double q[2] = {0.5, 1.1}, z[2] = {0, 0}, tau[2];
  make_antigravity(m, q);
  CHECK(nseg_loaded >= 2); /* femur and tibia (and the welded pelvis if it has mass) */
  dyn_reaction r;
  dyn_inverse_def d = dyn_inverse_def_default();
  d.loads = antigrav;
  d.nload = nseg_loaded;
  d.reaction_joint = hip;
  d.reactions = &r;
  CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &d, 1, q, z, z, 2, tau, &err), DYN_OK);
  CHECK_NEAR(tau[0], 0, 1e-9, 0);
  CHECK_NEAR(tau[1], 0, 1e-9, 0);
  for (int i = 0; i < 3; i++) {
    CHECK_NEAR(r.contact_force_N[i], 0, 1e-9 * W, 0);
    CHECK_NEAR(r.gravity_part_N[i] + r.external_part_N[i], 0, 1e-9 * W, 0);
  }
  CHECK_NEAR(r.external_part_N[1], -W, 0, 1e-9);

  /* 2. through a sim */
  dyn_sim_def sd = dyn_sim_def_default();
  sd.muscles = 0;
  sd.q0 = q;
  sd.load = loads_cb;
  sd.nload = nseg_loaded;
  dyn_sim *s = dyn_sim_create(m, &sd, &err);
  CHECK(s != NULL);
  if (s) {
    double ud[2];
    CHECK_STATUS(dyn_sim_get_udot(s, ud, 2), DYN_OK);
    CHECK_NEAR(ud[0], 0, 1e-9, 0);
    CHECK_NEAR(ud[1], 0, 1e-9, 0);
    CHECK_STATUS(dyn_sim_calc_reaction(s, hip, &r, NULL, 0), DYN_OK);
    CHECK_NEAR(r.contact_force_N[1], 0, 1e-9 * W, 0);
    dyn_sim_destroy(s);
  }

  /* 3. a free torque on the tibia */
  int tib = dyn_model_find_segment(m, "tibia");
  double u[2] = {1.0, -2.0}, a[2] = {3.0, 5.0}, t0[2], t1[2];
  dyn_inverse_def d0 = dyn_inverse_def_default();
  CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &d0, 1, q, u, a, 2, t0, &err), DYN_OK);
  dyn_segment_load T = {tib, {0, 0, 0}, {0, 0, 0}, {0, 0, 7.5}};
  d0.loads = &T;
  d0.nload = 1;
  CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &d0, 1, q, u, a, 2, t1, &err), DYN_OK);
  /* the tibia frame's z is the pelvis z (planar model): hip axis +z, knee axis -z */
  CHECK_NEAR(t1[0], t0[0] - 7.5, 1e-9, 0);
  CHECK_NEAR(t1[1], t0[1] + 7.5, 1e-9, 0);

  /* 4. the run tool with a tibia_force element */
  char dir[] = "/tmp/dyn_extXXXXXX", jnt[4096], ktxp[4200], par[4200];
  CHECK(mkdtemp(dir) != NULL);
  CHECK(realpath("models/kick/kick.jnt", jnt) != NULL);
  dyn_ktx k;
  CHECK_STATUS(dyn_ktx_read("data/inverse.ktx", NULL, 0, &k, &err), DYN_OK);
  snprintf(ktxp, sizeof ktxp, "%s/loaded.ktx", dir);
  FILE *f = fopen(ktxp, "w");
  fprintf(f, "frames %d\nelements 4\notherdata 0\ntime hip_flexion_gcv_10 knee_flexion_gcv_10 "
             "tibia_force\n", k.nframes);
  const double P[3] = {0.01, -0.2, 0.0}, F[3] = {20.0, -35.0, 0.0};
  for (int rr = 0; rr < k.nframes; rr++) {
    fprintf(f, "%.10g %.10g %.10g %g %g %g %g %g %g\n", k.data[(size_t)rr * k.ncol],
            k.data[(size_t)rr * k.ncol + 1], k.data[(size_t)rr * k.ncol + 2], P[0], P[1], P[2],
            F[0], F[1], F[2]);
  }
  fclose(f);
  snprintf(par, sizeof par, "%s/p.txt", dir);
  f = fopen(par, "w");
  fprintf(f, "joint_file %s\nkinetics_file %s\noutput_motion_file none\n", jnt, ktxp);
  fclose(f);
  dyn_run_def rd = dyn_run_def_default();
  rd.output_dir = dir;
  dyn_run_result res;
  CHECK_STATUS(dyn_run_params(par, &rd, &res, &err), DYN_OK);
  if (err.code) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  int cq = dyn_motion_find_column(&res.motion, "hip_flexion"), cv = dyn_motion_find_column(&res.motion, "hip_flexion_vel");
  int ca = dyn_motion_find_column(&res.motion, "hip_flexion_acc"), ct = dyn_motion_find_column(&res.motion, "hip_flexion_torque");
  CHECK(res.inverse && cq >= 0 && ct >= 0);
  dyn_segment_load L = {tib, {P[0], P[1], P[2]}, {F[0], F[1], F[2]}, {0, 0, 0}};
  for (int rr = 0; res.inverse && rr < res.nrow; rr += 9) {
    const double *row = res.motion.data + (size_t)rr * res.motion.ncol;
    double qq[2], uu[2], aa[2], tt[2];
    for (int j = 0; j < 2; j++) {
      qq[j] = row[cq + j] / 57.29577951308232;
      uu[j] = row[cv + j] / 57.29577951308232;
      aa[j] = row[ca + j] / 57.29577951308232;
    }
    dyn_inverse_def dl = dyn_inverse_def_default();
    dl.loads = &L;
    dl.nload = 1;
    CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &dl, 1, qq, uu, aa, 2, tt, &err), DYN_OK);
    /* 1e-6 N m: the .mot prints 17 significant digits of q, u, a; torques ~100 N m */
    CHECK_NEAR(row[ct], tt[0], 1e-6, 0);
    CHECK_NEAR(row[ct + 1], tt[1], 1e-6, 0);
  }
  dyn_run_result_free(&res);
  dyn_ktx_free(&k);
  if (check_remove_dir(dir) != 0) fprintf(stderr, "cannot remove %s\n", dir);
  dyn_model_destroy(m);
  return check_summary();
}
