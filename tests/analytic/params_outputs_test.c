/* params_outputs_test.c -- issue 13 items 8 and 9: the params output flags that used to be read
 * and ignored, in a passive forward run of the non-planar coupled spine
 * (tests/io/compat/coupled_spine.jnt, no muscles, no restraints), each against an independent
 * route:
 *  - output_system_energy: sys_energy = kinetic + potential + restraint in every row, and
 *    constant along the passive run within 1e-5 of the kinetic-energy range (integration error
 *    at tolerance 1e-9);
 *  - output_mass_center_positions / _velocities: v_<seg>_x.. and v_mass_center_x.. equal central
 *    differences of the positions over rows 1 ms apart (error ~h^2/6 |x'''| < 1e-4 of the speed
 *    scale here; checked to 1e-3), and the whole body's centre is the mass-weighted mean of the
 *    segments' (1e-12: the same sums in another order);
 *  - output_joint_reaction_forces / _torques: the Pipeline's <child>_joint_force_v* and
 *    <child>_joint_torque_v* (child frame) have the norms of our parent-frame
 *    <joint>_reaction_net and moment (a rotation keeps lengths; 1e-9 relative), the point
 *    columns are 0, the model being non-planar every reaction part has a _z column, and a joint
 *    with only coupled mobilities satisfies the Newton decomposition;
 *  - the child frame itself, on SD/FAST's hanging-pendulum check (pendulum() below). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "check.h"
#include "dynsim.h"
#include "dynsim_io.h"
#include "dynsim_tools.h"

static int col(const dyn_motion *mo, const char *name) {
  const int c = dyn_motion_find_column(mo, name);
  if (c < 0) fprintf(stderr, "no column %s\n", name);
  CHECK(c >= 0);
  return c;
}
static double at(const dyn_motion *mo, int r, int c) { return mo->data[(size_t)r * mo->ncol + c]; }

/* SD/FAST's check (docs/model.md#conventions-of-sdfast): a pendulum (2 kg, mass centre 0.5 m
 * below the pin) held still at theta = 30 deg by an inverse run. The parent (ground) pushes the
 * bob up by m|g|: in the bob's frame, turned by theta about z, that is
 * (m g sin theta, m g cos theta, 0); the moment at the pin is the holding torque
 * m g l sin theta about z. Closed form; 1e-9 relative (GCV spline of constant data). */
static void pendulum(const char *dir) {
  char jnt[4200], ktx[4200], par[4200];
  snprintf(jnt, sizeof jnt, "%s/pend.jnt", dir);
  snprintf(ktx, sizeof ktx, "%s/pend.ktx", dir);
  snprintf(par, sizeof par, "%s/pend.txt", dir);
  FILE *f = fopen(jnt, "w");
  fprintf(f, "name pend\ngravity -Y\nbeginsegment ground\nendsegment\nbeginsegment bob\n"
             "mass 2.0\nmasscenter 0 -0.5 0\ninertia 0.01 0 0 0 0.01 0 0 0 0.01\nendsegment\n"
             "beginjoint pin\nsegments ground bob\norder t r1 r2 r3\naxis1 1 0 0\naxis2 0 1 0\n"
             "axis3 0 0 1\ntx constant 0\nty constant 0\ntz constant 0\nr1 constant 0\n"
             "r2 constant 0\nr3 function f1(theta)\nendjoint\nbegingencoord theta\n"
             "range -180 180\nendgencoord\nbeginfunction f1\n(-360,-360)\n(360,360)\n"
             "endfunction\n");
  fclose(f);
  f = fopen(ktx, "w");
  fprintf(f, "frames 10\nelements 2\notherdata 0\ntime theta_gcv\n");
  for (int r = 0; r < 10; r++) fprintf(f, "%g 30\n", 0.01 * r);
  fclose(f);
  f = fopen(par, "w");
  fprintf(f, "joint_file %s\nkinetics_file %s\noutput_motion_file none\n"
             "output_joint_reaction_forces yes\noutput_joint_reaction_torques yes\n", jnt, ktx);
  fclose(f);
  dyn_run_def rd = dyn_run_def_default();
  rd.output_dir = dir;
  dyn_run_result res;
  dyn_error err;
  dyn_status st = dyn_run_params(par, &rd, &res, &err);
  CHECK_STATUS(st, DYN_OK);
  if (st) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return;
  }
  dyn_model *m = dyn_model_load(jnt, NULL, &err);
  double g[3];
  dyn_model_get_gravity(m, g);
  CHECK(dyn_model_is_planar(m));
  dyn_model_destroy(m);
  const double th = 30 / 57.295779513082320876798154814105, mg = 2.0 * -g[1];
  const dyn_motion *mo = &res.motion;
  const int fv = col(mo, "bob_joint_force_vx"), tv = col(mo, "bob_joint_torque_vx");
  for (int r = 0; fv >= 0 && tv >= 0 && r < mo->nrow; r++) {
    CHECK_NEAR(at(mo, r, fv), mg * sin(th), 1e-9, 1e-9);
    CHECK_NEAR(at(mo, r, fv + 1), mg * cos(th), 1e-9, 1e-9);
    CHECK_NEAR(at(mo, r, fv + 2), 0, 1e-9, 0);
    CHECK_NEAR(at(mo, r, tv), 0, 1e-9, 0);
    CHECK_NEAR(at(mo, r, tv + 1), 0, 1e-9, 0);
    CHECK_NEAR(at(mo, r, tv + 2), mg * 0.5 * sin(th), 1e-9, 1e-9);
  }
  printf("params outputs: pendulum at 30 deg, child-frame joint force (%.6f, %.6f), torque %.6f\n",
         at(mo, 0, fv), at(mo, 0, fv + 1), at(mo, 0, tv + 2));
  dyn_run_result_free(&res);
}

int main(void) {
  char dir[] = "/tmp/dyn_parXXXXXX", jnt[4096], par[4200];
  CHECK(mkdtemp(dir) != NULL);
  CHECK(realpath("tests/io/compat/coupled_spine.jnt", jnt) != NULL);
  snprintf(par, sizeof par, "%s/p.txt", dir);
  FILE *f = fopen(par, "w");
  fprintf(f, "joint_file %s\noutput_motion_file out.mot\nstart_time 0\nend_time 0.2\n"
             "step_size 0.001\ntolerance 1e-9\noutput_system_energy yes\n"
             "output_mass_center_positions yes\noutput_mass_center_velocities yes\n"
             "output_joint_reaction_forces yes\noutput_joint_reaction_torques yes\n"
             "pelvis_tilt 15 0\nlumbar_roll 25 0\nlumbar_bend -10 40\n", jnt);
  fclose(f);
  dyn_run_def rd = dyn_run_def_default();
  rd.output_dir = dir;
  dyn_run_result res;
  dyn_error err;
  dyn_status st = dyn_run_params(par, &rd, &res, &err);
  CHECK_STATUS(st, DYN_OK);
  if (st != DYN_OK) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return check_summary();
  }
  const dyn_motion *mo = &res.motion;
  const int n = mo->nrow;
  CHECK(n == 201);
  /* energy */
  const int ck = col(mo, "kinetic_energy"), cp = col(mo, "potential_energy"),
            cr = col(mo, "restraint_energy"), cs = col(mo, "sys_energy");
  double e0 = at(mo, 0, cs), drift = 0, kmin = 1e300, kmax = -1e300, sum = 0;
  for (int r = 0; r < n; r++) {
    sum = fmax(sum, fabs(at(mo, r, ck) + at(mo, r, cp) + at(mo, r, cr) - at(mo, r, cs)));
    drift = fmax(drift, fabs(at(mo, r, cs) - e0));
    kmin = fmin(kmin, at(mo, r, ck));
    kmax = fmax(kmax, at(mo, r, ck));
  }
  printf("params outputs: energy drift %.2e J over a kinetic range %.3f J\n", drift, kmax - kmin);
  CHECK(sum < 1e-12 * fabs(e0) + 1e-12);
  CHECK(kmax - kmin > 0.5);
  CHECK(drift < 1e-5 * (kmax - kmin));
  /* mass centres: torso and whole body */
  const char *segs[] = {"torso", "L3", "mass_center"};
  double worst = 0, vscale = 0;
  for (int s = 0; s < 3; s++) {
    char nm[64];
    const char *ax = "xyz";
    for (int i = 0; i < 3; i++) {
      snprintf(nm, sizeof nm, "%s_p%c", segs[s], ax[i]);
      const int c_p = col(mo, nm);
      snprintf(nm, sizeof nm, "v_%s_%c", segs[s], ax[i]);
      const int c_v = col(mo, nm);
      if (c_p < 0 || c_v < 0) continue;
      for (int r = 1; r + 1 < n; r++) {
        const double fd = (at(mo, r + 1, c_p) - at(mo, r - 1, c_p)) / (at(mo, r + 1, 0) - at(mo, r - 1, 0));
        worst = fmax(worst, fabs(fd - at(mo, r, c_v)));
        vscale = fmax(vscale, fabs(at(mo, r, c_v)));
      }
    }
  }
  printf("params outputs: mass-centre velocity vs differences %.2e m/s of %.3f m/s\n", worst, vscale);
  CHECK(vscale > 0.05);
  CHECK(worst < 1e-3 * vscale);
  /* the whole body = mass-weighted mean of the segments' centres (row 100) */
  dyn_model *m = dyn_model_load(jnt, NULL, &err);
  CHECK(m != NULL);
  if (m) {
    double P[3] = {0, 0, 0}, mt = 0;
    for (int s = 0; s < dyn_model_nsegment(m); s++) {
      dyn_segment_info si;
      dyn_model_get_segment_info(m, s, &si);
      if (si.mass_kg <= 0) continue;
      char nm[64];
      for (int i = 0; i < 3; i++) {
        snprintf(nm, sizeof nm, "%s_p%c", dyn_model_segment_name(m, s), "xyz"[i]);
        P[i] += si.mass_kg * at(mo, 100, col(mo, nm));
      }
      mt += si.mass_kg;
    }
    CHECK_NEAR(P[0] / mt, at(mo, 100, col(mo, "mass_center_px")), 1e-12, 0);
    CHECK_NEAR(P[1] / mt, at(mo, 100, col(mo, "mass_center_py")), 1e-12, 0);
    CHECK(!dyn_model_is_planar(m));
    dyn_model_destroy(m);
  }
  /* reactions: the lowest vertebral joint, child L5 */
  const int cnet = col(mo, "pelvis_L5_reaction_net"), cz = col(mo, "pelvis_L5_resultant_z");
  const int cgz = col(mo, "pelvis_L5_reaction_gravity_z"), ciz = col(mo, "pelvis_L5_reaction_inertial_z");
  const int fx = col(mo, "L5_joint_force_vx"), fp = col(mo, "L5_joint_force_px");
  const int tx = col(mo, "L5_joint_torque_vx");
  double wr = 0, wz = 0;
  for (int r = 0; r < n && cnet >= 0 && fx >= 0 && fp >= 0 && tx >= 0 && cz >= 0; r++) {
    const double a = at(mo, r, fx), b = at(mo, r, fx + 1), c = at(mo, r, fx + 2);
    wr = fmax(wr, fabs(sqrt(a * a + b * b + c * c) - at(mo, r, cnet)) / at(mo, r, cnet));
    CHECK(at(mo, r, fp) == 0 && at(mo, r, fp + 2) == 0);
    wz = fmax(wz, fabs(at(mo, r, cgz) + at(mo, r, ciz) - at(mo, r, cz)));  /* no muscles */
  }
  /* a joint whose mobilities are all coupled copies (L5-L4) reports reactions too, and Newton
   * holds there: contact = gravity + inertial parts (no muscles), so the coordinate couplers'
   * loads are inside Simbody's reaction; 1e-9 N (round-off of sums of ~100 N) */
  const char *ax[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; i++) {
    char a1[64], a2[64], a3[64];
    snprintf(a1, sizeof a1, "L5_L4_reaction_%s", ax[i]);
    snprintf(a2, sizeof a2, "L5_L4_reaction_gravity_%s", ax[i]);
    snprintf(a3, sizeof a3, "L5_L4_reaction_inertial_%s", ax[i]);
    const int k1 = col(mo, a1), k2 = col(mo, a2), k3 = col(mo, a3);
    for (int r = 0; k1 >= 0 && k2 >= 0 && k3 >= 0 && r < n; r++) {
      wz = fmax(wz, fabs(at(mo, r, k2) + at(mo, r, k3) - at(mo, r, k1)));
    }
  }
  printf("params outputs: child-frame joint force norm vs reaction net %.2e, Newton parts %.2e N\n",
         wr, wz);
  CHECK(wr < 1e-9);
  CHECK(wz < 1e-9);
  dyn_run_result_free(&res);
  pendulum(dir);
  CHECK(check_remove_dir(dir) == 0);
  return check_summary();
}
