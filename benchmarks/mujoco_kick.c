/* mujoco_kick.c -- issue 12's reference: the 1-s nominal kick in MuJoCo (C API, RK4 at 1 ms) on
 * the equivalent leg, timed side by side with dynsim's kick (CVODE 1e-6, kick_bench's run) in
 * the same process, run after run, so both see the same machine load. Built only when CMake
 * finds libmujoco-dev; never part of ctest, never pass/fail. Prints CSV (STYLE P1).
 *   build/benchmarks/mujoco_kick [runs]        (run from the repository root)
 *
 * The MuJoCo model is generated from the dynsim model (models/kick/kick.jnt +
 * data/kick_nominal.msl), written as MJCF to a temporary file:
 * - pelvis welded to the world; femur on a hinge about +z at the hip centre; shank+foot on a
 *   hinge about -z at the tibia origin's place in the default pose (knee 0). APPROXIMATION: the
 *   planar knee's translation splines (up to 12 mm over 0-70 deg), the patella and the
 *   conditional via points are not modelled; patella points ride on the tibia where they are
 *   in the default pose, and a via point is kept only if it is active in the default pose.
 * - masses, mass centres, full inertia matrices and gravity read through the dynsim API.
 * - each muscle a MuJoCo `muscle` actuator (rigid tendon, MuJoCo's own FL/FV/FP curves) over a
 *   spatial tendon through sites at the path points: normalized fibre length
 *   (L - Ls) / (L0 cos a0), force scale F0 cos a0 (constant pennation), vmax 10 L0/s, fvmax 1.4
 *   (SIMM model 4's), fpmax 0.2 (SIMM's passive curve at 1.3 L0), active curve zero below 0.4
 *   and above 1.62 L0 (data/kick_nominal.msl), time constants timescale/(c1+c2) and
 *   timescale/c2 (the rates of docs/model.md#muscle-model-4 item 1 at full excitation).
 *   APPROXIMATION: no tendon compliance, no fibre damping, MuJoCo's activation law.
 * - joint ranges as MuJoCo limits (dynsim: spline restraint torques past the range).
 * - excitation: the same onset/offset/level pulses (the kick's muscle file has a pulse for
 *   every muscle), held over each 1-ms step.
 * So the trajectory difference mixes the model approximations above with MuJoCo's
 * integration error; both are printed separately (err_* columns, degrees, max over the 100
 * frames at 10 ms of hip and knee). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* mkstemps */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <mujoco/mujoco.h>

#include "dynsim.h"
#include "dynsim_io.h"
#include "bench_common.h"

#ifndef DYN_COMMIT
#define DYN_COMMIT "unknown"
#endif

#define NFRAME 100
#define DEG 57.29577951308232

static double load_average(void) {
  double l = -1;
  FILE *f = fopen("/proc/loadavg", "r");
  if (f) {
    if (fscanf(f, "%lf", &l) != 1) l = -1;
    fclose(f);
  }
  return l;
}

/* the excitation pulses of the muscle file, read once (a muscle without a pulse gets none) */
typedef struct {
  double onset, offset, level;
} pulse;

static int read_pulses(const dyn_model *m, pulse *p) {
  for (int i = 0; i < dyn_model_nmuscle(m); i++) {
    dyn_muscle_info mi;
    dyn_model_get_muscle_info(m, i, &mi);
    if (!mi.has_pulse && dyn_model_muscle_excitation(m, i, NULL)) return 1; /* not supported */
    p[i].onset = mi.has_pulse ? mi.onset_s : 0;
    p[i].offset = mi.has_pulse ? mi.offset_s : 0;
    p[i].level = mi.has_pulse ? mi.level : 0;
  }
  return 0;
}

/* body of each active path point of muscle im at pose q: 0 pelvis (the world), 1 femur, 2 tibia
 * (tibia and patella points), found by which coordinate moves it; its ground position in pts.
 * Returns the point count, -1 if the active set changes within 1e-6 rad of q. */
static int path_owners(const dyn_model *m, const double q[2], int im, double *pts, int *owner) {
  double dp[2][3 * 16];
  int np = 0, n2 = 0;
  dyn_error err;
  if (dyn_model_calc_muscle_path(m, q, 2, im, pts, 16, &np, &err) != DYN_OK) return -1;
  for (int j = 0; j < 2; j++) {
    double qj[2] = {q[0], q[1]};
    qj[j] += 1e-6;
    if (dyn_model_calc_muscle_path(m, qj, 2, im, dp[j], 16, &n2, &err) != DYN_OK || n2 != np)
      return -1;
  }
  for (int p = 0; p < np; p++) {
    double mh = 0, mk = 0;
    for (int c = 0; c < 3; c++) {
      mh = fmax(mh, fabs(dp[0][3 * p + c] - pts[3 * p + c]));
      mk = fmax(mk, fabs(dp[1][3 * p + c] - pts[3 * p + c]));
    }
    owner[p] = mk > 1e-12 ? 2 : mh > 1e-12 ? 1 : 0;
  }
  return np;
}

/* the sites of body b's path points at pose q, in the body's frame (origin o, rotation R
 * row-major ground_body); 0 on success */
static int write_sites(FILE *f, const dyn_model *m, const double q[2], int b, const double o[3],
                       const double R[9]) {
  for (int im = 0; im < dyn_model_nmuscle(m); im++) {
    double pts[3 * 16];
    int owner[16];
    int np = path_owners(m, q, im, pts, owner);
    if (np < 2) return 1;
    for (int p = 0; p < np; p++) {
      if (owner[p] != b) continue;
      double d[3] = {pts[3 * p] - o[0], pts[3 * p + 1] - o[1], pts[3 * p + 2] - o[2]}, l[3];
      for (int i = 0; i < 3; i++) l[i] = R[i] * d[0] + R[3 + i] * d[1] + R[6 + i] * d[2];
      fprintf(f, "  <site name=\"%s_%d\" pos=\"%.17g %.17g %.17g\"/>\n",
              dyn_model_muscle_name(m, im), p, l[0], l[1], l[2]);
    }
  }
  return 0;
}

static void write_inertial(FILE *f, const dyn_segment_info *si) {
  fprintf(f, "   <inertial pos=\"%.17g %.17g %.17g\" mass=\"%.17g\" fullinertia=\"%.17g %.17g "
             "%.17g %.17g %.17g %.17g\"/>\n", si->com_m[0], si->com_m[1], si->com_m[2],
          si->mass_kg, si->inertia[0], si->inertia[4], si->inertia[8], si->inertia[1],
          si->inertia[2], si->inertia[5]);
}

/* write the MJCF of the equivalent leg, geometry taken at pose qpose, to path; 0 on success */
static int write_mjcf(const dyn_model *m, const double qpose[2], const char *path) {
  int nseg = dyn_model_nsegment(m), nq = dyn_model_nq(m), nmus = dyn_model_nmuscle(m);
  double *pos = calloc((size_t)nseg * 3, sizeof(double));
  double *rot = calloc((size_t)nseg * 9, sizeof(double));
  const double *q = qpose;
  dyn_error err;
  if (nq != 2 || dyn_model_calc_segment_poses(m, q, nq, pos, rot, nseg, &err) != DYN_OK) return 1;
  int pel = dyn_model_find_segment(m, "pelvis"), fem = dyn_model_find_segment(m, "femur");
  int tib = dyn_model_find_segment(m, "tibia");
  if (pel < 0 || fem < 0 || tib < 0) return 1;
  /* the MuJoCo bodies' frames must be dynsim's: pelvis = ground, femur Rz(hip), tibia
   * Rz(hip - knee) (the patella is no body: its points ride on the tibia) */
  double ang[3] = {0, q[0], q[0] - q[1]};
  int bodies[3] = {pel, fem, tib};
  for (int b = 0; b < 3; b++) {
    double c = cos(ang[b]), sn = sin(ang[b]);
    double Rz[9] = {c, -sn, 0, sn, c, 0, 0, 0, 1};
    for (int k = 0; k < 9; k++)
      if (fabs(rot[9 * bodies[b] + k] - Rz[k]) > 1e-12) {
        fprintf(stderr, "mujoco_kick: segment %d is not a z rotation of the leg\n", bodies[b]);
        return 1;
      }
  }
  for (int k = 0; k < 3; k++)
    if (pos[3 * pel + k] != 0) return 1;
  double g[3];
  dyn_model_get_gravity(m, g);
  FILE *f = fopen(path, "w");
  if (!f) return 1;
  fprintf(f, "<mujoco model=\"kick_equivalent\">\n <compiler angle=\"radian\"/>\n");
  fprintf(f, " <option timestep=\"0.001\" integrator=\"RK4\" gravity=\"%.17g %.17g %.17g\"/>\n",
          g[0], g[1], g[2]);
  fprintf(f, " <worldbody>\n");
  if (write_sites(f, m, q, 0, pos + 3 * pel, rot + 9 * pel)) return 1;
  dyn_segment_info si;
  dyn_q_info qi[2];
  dyn_model_get_q_info(m, 0, &qi[0]);
  dyn_model_get_q_info(m, 1, &qi[1]);
  dyn_model_get_segment_info(m, fem, &si);
  fprintf(f, "  <body name=\"femur\" pos=\"%.17g %.17g %.17g\">\n", pos[3 * fem],
          pos[3 * fem + 1], pos[3 * fem + 2]);
  fprintf(f, "   <joint name=\"hip_flexion\" type=\"hinge\" axis=\"0 0 1\" limited=\"true\" "
             "range=\"%.17g %.17g\"/>\n", qi[0].range[0], qi[0].range[1]);
  write_inertial(f, &si);
  if (write_sites(f, m, q, 1, pos + 3 * fem, rot + 9 * fem)) return 1;
  dyn_model_get_segment_info(m, tib, &si);
  /* the tibia origin in the femur frame at the pose: the knee's place is frozen there */
  double d[3] = {pos[3 * tib] - pos[3 * fem], pos[3 * tib + 1] - pos[3 * fem + 1],
                 pos[3 * tib + 2] - pos[3 * fem + 2]}, l[3];
  const double *Rf = rot + 9 * fem;
  for (int i = 0; i < 3; i++) l[i] = Rf[i] * d[0] + Rf[3 + i] * d[1] + Rf[6 + i] * d[2];
  fprintf(f, "   <body name=\"tibia\" pos=\"%.17g %.17g %.17g\">\n", l[0], l[1], l[2]);
  fprintf(f, "    <joint name=\"knee_flexion\" type=\"hinge\" axis=\"0 0 -1\" limited=\"true\" "
             "range=\"%.17g %.17g\"/>\n", qi[1].range[0], qi[1].range[1]);
  write_inertial(f, &si);
  if (write_sites(f, m, q, 2, pos + 3 * tib, rot + 9 * tib)) return 1;
  fprintf(f, "   </body>\n  </body>\n </worldbody>\n <tendon>\n");
  for (int im = 0; im < nmus; im++) {
    double pts[3 * 16];
    int np = 0;
    dyn_model_calc_muscle_path(m, q, nq, im, pts, 16, &np, &err);
    fprintf(f, "  <spatial name=\"%s\">", dyn_model_muscle_name(m, im));
    for (int p = 0; p < np; p++) fprintf(f, "<site site=\"%s_%d\"/>", dyn_model_muscle_name(m, im), p);
    fprintf(f, "</spatial>\n");
  }
  fprintf(f, " </tendon>\n <actuator>\n");
  for (int im = 0; im < nmus; im++) {
    dyn_muscle_info mi;
    dyn_model_get_muscle_info(m, im, &mi);
    double ca = cos(mi.pennation_rad), L0 = mi.opt_fiber_length_m * ca;
    fprintf(f, "  <muscle name=\"%s\" tendon=\"%s\" force=\"%.17g\" range=\"0.5 1.5\" "
               "lengthrange=\"%.17g %.17g\" lmin=\"0.4\" lmax=\"1.62\" vmax=\"%.17g\" "
               "fpmax=\"0.2\" fvmax=\"1.4\" timeconst=\"%.17g %.17g\"/>\n",
            dyn_model_muscle_name(m, im), dyn_model_muscle_name(m, im), mi.max_force_N * ca,
            mi.tendon_slack_length_m + 0.5 * L0, mi.tendon_slack_length_m + 1.5 * L0,
            mi.max_contraction_velocity, mi.timescale_s / (mi.activation1 + mi.activation2),
            mi.timescale_s / mi.activation2);
  }
  fprintf(f, " </actuator>\n</mujoco>\n");
  fclose(f);
  free(pos);
  free(rot);
  return 0;
}

/* one 1-s MuJoCo kick from q0 with nsub steps per ms (timestep 1 ms / nsub); wall ms; q_out
 * (Nullable, NFRAME x 2) hip, knee at every 10 ms */
static double mujoco_kick_once(const pulse *pu, mjModel *mm, mjData *md, const double *q0,
                               int nsub, double *q_out) {
  mm->opt.timestep = 1e-3 / nsub;
  double t0 = now_ms();
  mj_resetData(mm, md);
  md->qpos[0] = q0[0];
  md->qpos[1] = q0[1];
  int nstep = 1000 * nsub, per_frame = nstep / NFRAME;
  for (int k = 0; k < nstep; k++) {
    double t = k * mm->opt.timestep;
    for (int i = 0; i < mm->nu; i++) /* the left limit at an edge, as dynsim's stops */
      md->ctrl[i] = (t + 1e-9 >= pu[i].onset && t + 1e-9 < pu[i].offset) ? pu[i].level : 0.0;
    mj_step(mm, md);
    if (q_out && (k + 1) % per_frame == 0) {
      q_out[2 * ((k + 1) / per_frame - 1)] = md->qpos[0];
      q_out[2 * ((k + 1) / per_frame - 1) + 1] = md->qpos[1];
    }
  }
  return now_ms() - t0;
}

static double max_diff_deg(const double *a, const double *b, int n) {
  double e = 0;
  for (int i = 0; i < n; i++) e = fmax(e, fabs(a[i] - b[i]) * DEG);
  return e;
}

/* one MuJoCo leg: its geometry pose, model, data, check and trajectories */
typedef struct {
  const char *name;
  double pose[2];
  mjModel *mm;
  mjData *md;
  double compile_ms, dl, dr;
  double q1ms[2 * NFRAME], q50us[2 * NFRAME];
  double *wall, *ratio;
} leg;

static int build_leg(const dyn_model *dm, leg *L, const double q0[2]) {
  char path[] = "/tmp/mujoco_kick_XXXXXX.xml";
  int fd = mkstemps(path, 4);
  if (fd < 0) return 1;
  close(fd);
  if (write_mjcf(dm, L->pose, path) != 0) {
    fprintf(stderr, "mujoco_kick: could not write the MJCF\n");
    unlink(path);
    return 1;
  }
  char msg[1000] = "";
  double tc = now_ms();
  L->mm = mj_loadXML(path, NULL, msg, sizeof msg);
  L->compile_ms = now_ms() - tc;
  if (getenv("DYN_KEEP_MJCF"))
    fprintf(stderr, "%s: MJCF kept in %s\n", L->name, path);
  else
    unlink(path);
  if (!L->mm) {
    fprintf(stderr, "mujoco_kick: %s\n", msg);
    return 1;
  }
  L->md = mj_makeData(L->mm);
  int nmus = dyn_model_nmuscle(dm);
  if (L->mm->nu != nmus || L->mm->nv != 2) return 1;
  /* geometry check at the start pose: tendon lengths and moment arms against dynsim's paths */
  double lmt[16], r[32];
  dyn_error err;
  dyn_model_calc_muscle_geometry(dm, q0, 2, lmt, nmus, r, &err);
  mj_resetData(L->mm, L->md);
  L->md->qpos[0] = q0[0];
  L->md->qpos[1] = q0[1];
  mj_forward(L->mm, L->md);
  L->dl = L->dr = 0;
  for (int i = 0; i < nmus; i++) {
    /* MuJoCo's actuator moment (gear 1, dense nu x nv) is dL/dq; dynsim's moment arm -dL/dq */
    const double *am = L->md->actuator_moment + i * L->mm->nv;
    L->dl = fmax(L->dl, fabs(L->md->ten_length[i] - lmt[i]));
    for (int j = 0; j < 2; j++) L->dr = fmax(L->dr, fabs(-am[j] - r[i * 2 + j]));
    if (getenv("DYN_MUJOCO_TRAJ")) /* per muscle: dynsim and MuJoCo length, hip and knee arms */
      fprintf(stderr, "%s %-10s lmt %.4f %.4f r_hip %.4f %.4f r_knee %.4f %.4f\n", L->name,
              dyn_model_muscle_name(dm, i), lmt[i], L->md->ten_length[i], r[2 * i], -am[0],
              r[2 * i + 1], -am[1]);
  }
  return 0;
}

int main(int argc, char **argv) {
  int runs = argc > 1 ? atoi(argv[1]) : 7;
  if (runs < 1 || runs > 1000) runs = 7;
  dyn_error err;
  dyn_model *dm = dyn_model_load("models/kick/kick.jnt", "data/kick_nominal.msl", &err);
  if (!dm) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 2;
  }
  if (dyn_model_nq(dm) != 2 || dyn_model_find_q(dm, "hip_flexion") != 0 ||
      dyn_model_find_q(dm, "knee_flexion") != 1) {
    fprintf(stderr, "mujoco_kick: expected the kick's hip_flexion, knee_flexion\n");
    return 2;
  }
  double q0[2];
  bench_kick_q0(dm, q0);
  int nmus = dyn_model_nmuscle(dm);
  pulse pu[16];
  if (nmus > 16 || read_pulses(dm, pu)) {
    fprintf(stderr, "mujoco_kick: at most 16 muscles, onset/offset/level excitations only\n");
    return 2;
  }
  /* the leg (geometry of the default pose), and the same frozen at the start pose
   * (hip -10, knee 70 deg: exact there, so the start check isolates the rest of the model) */
  leg legs[2] = {{.name = "mujoco_default_pose"}, {.name = "mujoco_start_pose"}};
  legs[1].pose[0] = q0[0];
  legs[1].pose[1] = q0[1];
  for (int v = 0; v < 2; v++) {
    if (build_leg(dm, &legs[v], q0)) return 2;
    mujoco_kick_once(pu, legs[v].mm, legs[v].md, q0, 20, legs[v].q50us);
    mujoco_kick_once(pu, legs[v].mm, legs[v].md, q0, 1, legs[v].q1ms);
    legs[v].wall = malloc(sizeof(double) * (size_t)runs);
    legs[v].ratio = malloc(sizeof(double) * (size_t)runs);
  }

  /* trajectories: dynsim at 1e-10 (the reference) and 1e-6 */
  double qd10[2 * NFRAME], qd6[2 * NFRAME];
  long rhs = 0;
  if (bench_kick_once(dm, q0, DYN_INTEGRATOR_CVODE, 1e-10, &rhs, qd10) < 0 ||
      bench_kick_once(dm, q0, DYN_INTEGRATOR_CVODE, 1e-6, &rhs, qd6) < 0)
    return 3;
  if (getenv("DYN_MUJOCO_TRAJ")) /* t, dynsim 1e-10 hip knee, each leg's hip knee (deg) */
    for (int k = 0; k < NFRAME; k++)
      fprintf(stderr, "%.2f %.6f %.6f  %.6f %.6f  %.6f %.6f\n", 0.01 * (k + 1),
              qd10[2 * k] * DEG, qd10[2 * k + 1] * DEG, legs[0].q1ms[2 * k] * DEG,
              legs[0].q1ms[2 * k + 1] * DEG, legs[1].q1ms[2 * k] * DEG,
              legs[1].q1ms[2 * k + 1] * DEG);

  /* timing: per run the reference workload, dynsim's kick, then each MuJoCo leg; the first
   * run is a warm-up */
  double *wd = malloc(sizeof(double) * (size_t)runs), *rf = malloc(sizeof(double) * (size_t)runs);
  double load0 = load_average();
  for (int k = 0; k < runs + 1; k++) {
    double ref = reference_once_ms();
    double td = bench_kick_once(dm, q0, DYN_INTEGRATOR_CVODE, 1e-6, &rhs, NULL);
    if (td < 0) return 3;
    for (int v = 0; v < 2; v++) {
      double tm = mujoco_kick_once(pu, legs[v].mm, legs[v].md, q0, 1, NULL);
      if (k > 0) {
        legs[v].wall[k - 1] = tm;
        legs[v].ratio[k - 1] = td / tm;
      }
    }
    if (k > 0) {
      wd[k - 1] = td;
      rf[k - 1] = ref;
    }
  }
  double load1 = load_average();
  const char *machine = getenv("DYN_MACHINE") ? getenv("DYN_MACHINE") : "unknown";
  double dmed = median(wd, runs), rmed = median(rf, runs);
  printf("case,runs,dynsim_ms,mujoco_ms,ratio_dynsim_to_mujoco,ref_ms,dynsim_rhs,mujoco_steps,"
         "mujoco_compile_ms,err_mujoco_vs_dynsim1e-10_deg,err_dynsim1e-6_vs_1e-10_deg,"
         "err_mujoco_1ms_vs_50us_deg,start_dlmt_m,start_dr_m,load_start,load_end,machine,commit\n");
  for (int v = 0; v < 2; v++) {
    leg *L = &legs[v];
    printf("%s,%d,%.3f,%.3f,%.3f,%.3f,%ld,1000,%.3f,%.4g,%.4g,%.4g,%.3g,%.3g,%.2f,%.2f,%s,%s\n",
           L->name, runs, dmed, median(L->wall, runs), median(L->ratio, runs), rmed, rhs,
           L->compile_ms, max_diff_deg(L->q1ms, qd10, 2 * NFRAME),
           max_diff_deg(qd6, qd10, 2 * NFRAME), max_diff_deg(L->q1ms, L->q50us, 2 * NFRAME),
           L->dl, L->dr, load0, load1, machine, DYN_COMMIT);
    free(L->wall);
    free(L->ratio);
    mj_deleteData(L->md);
    mj_deleteModel(L->mm);
  }
  free(wd);
  free(rf);
  dyn_model_destroy(dm);
  return 0;
}
