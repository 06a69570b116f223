/* kick_model_test.c -- models/kick/kick.jnt + kick.msl against the published model tables of
 * the team's leg data page (docs/leg-data.md#validation-tables), through the
 * public API only (dyn_model_load, dyn_model_get_segment_info, dyn_model_calc_segment_poses,
 * dyn_model_calc_muscle_geometry).
 *
 * The reference tables were computed by the data set's author from the Delp 1990 SIMM leg
 * model with patella (OpenSim BothLegs.jnt/.msl export, "S6") with their own implementation
 * of the joint transforms and the FMM spline -- not by dynsim. Our model uses the S6 knee,
 * patella and path numbers with the knee angle mirrored (knee_flexion = -r_knee_angle), so:
 *  (a) the tibia origin in the femur frame must equal docs/leg-data.md#knee-joint (Delp knots);
 *  (b) knee moment arms equal docs/leg-data.md#moment-arms-knee, sign flipped: the table is about
 *      knee_angle_r (negative in flexion), ours about knee_flexion (positive in flexion),
 *      r = -dL/dq in both, so r_ours = -r_table and an extensor has a NEGATIVE moment arm;
 *  (c) hip moment arms must equal docs/leg-data.md#moment-arms-hip (same hip_flexion sign in both);
 *  (d) segment masses, COMs and inertias must equal docs/leg-data.md#segments-of-gait2392 /
 *      docs/leg-data.md#composite-shank-and-foot, and the leg COM in ground must follow from them
 *      and the published joint offsets;
 *  (e) musculotendon lengths at angles 0 must equal docs/leg-data.md#neutral-lengths (S6 column).
 * Lumped actuators (vasti, hamstrings, iliopsoas) use the unmodified path of one Delp muscle
 * (vas_int, bifemlh, psoas), so their geometry is tested against that muscle's column; only
 * their force parameters are lumped (models/README.md). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "dynsim.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

#define JNT "models/kick/kick.jnt"
#define MSL "models/kick/kick.msl"

/* docs/leg-data.md#knee-joint (table to 6 digits): knee flexion (deg),
 * tx, ty (m) of the tibia origin in the femur frame, FMM spline through the Delp 1990 points. */
static const double knee_table[][3] = {
    {0, -0.00525, -0.396},         {10, -0.0031, -0.3966},        {20, -0.001, -0.3976},
    {30, 0.000722619, -0.399},     {40, 0.00212, -0.40082},       {50, 0.00329077, -0.403009},
    {60, 0.0041, -0.405493},       {70, 0.00438556, -0.4082},     {80, 0.00411, -0.411057},
    {90, 0.00325948, -0.413995},   {100, 0.00179, -0.416945},     {110, -0.000348491, -0.419836},
    {120, -0.0032, -0.4226},
};

/* docs/leg-data.md#moment-arms-knee (Delp 1990 with patella, hip 0, ankle 0), m, about knee_angle_r
 * (positive = EXTENSION): knee flexion deg, rect_fem, vas_int, bifemlh, bifemsh, med_gas. */
static const double knee_ma_table[][6] = {
    {0, 0.04588, 0.04468, -0.01132, -0.003008, -0.01667},
    {10, 0.04896, 0.04573, -0.01982, -0.01098, -0.01728},
    {20, 0.05003, 0.04539, -0.02796, -0.01856, -0.01722},
    {30, 0.04963, 0.04475, -0.03518, -0.02538, -0.01583},
    {40, 0.04708, 0.04272, -0.04138, -0.03182, -0.01438},
    {50, 0.04376, 0.04021, -0.04676, -0.03794, -0.01438},
    {60, 0.03981, 0.0373, -0.05106, -0.04323, -0.01482},
    {70, 0.03534, 0.03403, -0.05404, -0.04756, -0.01475},
    {80, 0.02993, 0.02996, -0.0555, -0.05089, -0.0146},
    {90, 0.02687, 0.02764, -0.05529, -0.05293, -0.01428},
    {100, 0.02442, 0.02535, -0.05326, -0.05343, -0.01368},
    {110, 0.02168, 0.02285, -0.04939, -0.05217, -0.01294},
};
static const char *const knee_ma_muscles[5] = {"rect_fem", "vasti", "hamstrings", "bifemsh",
                                               "med_gas"};

/* docs/leg-data.md#moment-arms-hip (Delp 1990, knee 0, ankle 0), m, positive = hip FLEXION: hip
 * flexion deg, rect_fem, psoas, glut_max2, bifemlh. */
static const double hip_ma_table[][5] = {
    {-20, 0.02997, 0.02468, -0.05832, -0.04141}, {-10, 0.03663, 0.02822, -0.05755, -0.04973},
    {0, 0.04246, 0.03153, -0.05565, -0.0561},    {10, 0.04729, 0.03456, -0.05296, -0.06041},
    {20, 0.05093, 0.03729, -0.04965, -0.06266},  {30, 0.05324, 0.03966, -0.04583, -0.06292},
    {40, 0.05403, 0.04161, -0.04157, -0.06131},  {50, 0.05318, 0.04302, -0.03693, -0.058},
    {60, 0.05059, 0.04368, -0.03197, -0.05318},  {70, 0.04621, 0.04303, -0.02674, -0.04705},
    {80, 0.04005, 0.03943, -0.02128, -0.0398},   {90, 0.03226, 0.02727, -0.01565, -0.03165},
    {100, 0.02306, -0.002965, -0.00989, -0.02281},
};
static const char *const hip_ma_muscles[4] = {"rect_fem", "iliopsoas", "glut_max2", "hamstrings"};

/* docs/leg-data.md#neutral-lengths, Delp 1990 (S6) column: musculotendon length at all angles 0,
 * m. */
static const struct {
  const char *muscle;
  double lmt_m;
} lmt_table[] = {
    {"rect_fem", 0.41046}, {"vasti", 0.18213},   {"hamstrings", 0.44076}, {"bifemsh", 0.25878},
    {"med_gas", 0.45172},  {"glut_max2", 0.20951}, {"iliopsoas", 0.2576},
};

/* Moment-arm tolerance: the tables are printed to 4 significant digits (rounding <= 5e-6 m) and
 * were made by central differences (h = 1e-6 rad). 2e-5 m = 4x the rounding, leaving room for a
 * different but accurate differentiation in dynsim; still 50x tighter than the 1 mm the issue
 * asks for, so a wrong path point (>= 0.1 mm shifts) or a mirrored range fails. */
#define MA_TOL_M 2e-5
/* Length tolerance: docs/leg-data.md#neutral-lengths prints 5 significant digits (rounding <= 5e-6
 * m). */
#define LMT_TOL_M 1e-5

static int nq, nmus, nseg, iq_hip, iq_knee;

/* Pose of segment iseg at (hip, knee) in rad: pos (3) in ground, rot (9) row-major. */
static int segment_pose(const dyn_model *m, double hip, double knee, int iseg, double pos[3],
                        double rot[9]) {
  double q[2], P[64 * 3], R[64 * 9];
  dyn_error err;
  if (nseg > 64 || nq != 2) return -1;
  q[iq_hip] = hip;
  q[iq_knee] = knee;
  if (dyn_model_calc_segment_poses(m, q, nq, P, R, nseg, &err) != DYN_OK) {
    fprintf(stderr, "calc_segment_poses: %s\n", err.message);
    return -1;
  }
  memcpy(pos, P + 3 * iseg, 3 * sizeof(double));
  memcpy(rot, R + 9 * iseg, 9 * sizeof(double));
  return 0;
}

/* Lengths (nmus) and moment arms (nmus x nq) at (hip, knee) in rad. */
static int geometry(const dyn_model *m, double hip, double knee, double *lmt, double *r) {
  double q[2];
  dyn_error err;
  q[iq_hip] = hip;
  q[iq_knee] = knee;
  if (dyn_model_calc_muscle_geometry(m, q, nq, lmt, nmus, r, &err) != DYN_OK) {
    fprintf(stderr, "calc_muscle_geometry: %s\n", err.message);
    return -1;
  }
  return 0;
}

/* (a) tibia origin in the femur frame: p = R_gf^T (p_tibia - p_femur), hip 0. */
static void test_knee_translation(const dyn_model *m) {
  int ifem = dyn_model_find_segment(m, "femur"), itib = dyn_model_find_segment(m, "tibia");
  size_t n = sizeof knee_table / sizeof knee_table[0];
  CHECK(ifem >= 0 && itib >= 0);
  if (ifem < 0 || itib < 0) return;
  for (size_t k = 0; k < n; k++) {
    double pf[3], Rf[9], pt[3], Rt[9], d[3], local[3];
    if (segment_pose(m, 0.0, knee_table[k][0] * DEG, ifem, pf, Rf) ||
        segment_pose(m, 0.0, knee_table[k][0] * DEG, itib, pt, Rt)) {
      CHECK(0);
      return;
    }
    for (int i = 0; i < 3; i++) d[i] = pt[i] - pf[i];
    for (int j = 0; j < 3; j++) local[j] = Rf[0 + j] * d[0] + Rf[3 + j] * d[1] + Rf[6 + j] * d[2];
    /* 1e-6 m: the JSON table has 6 significant digits (rounding <= 5e-7 m) */
    CHECK_NEAR(local[0], knee_table[k][1], 1e-6, 0);
    CHECK_NEAR(local[1], knee_table[k][2], 1e-6, 0);
    CHECK_NEAR(local[2], 0.0, 1e-12, 0); /* planar knee: tz is the constant 0 */
    /* tibia rotated by knee_flexion about -z of the femur: R_ft = Rz(-q) */
    {
      double q = knee_table[k][0] * DEG, Rft01 = 0;
      /* (R_gf^T R_gt)[0][1] = sum_i Rf[i][0] Rt[i][1] = sin(q) for Rz(-q) */
      for (int i = 0; i < 3; i++) Rft01 += Rf[3 * i + 0] * Rt[3 * i + 1];
      CHECK_NEAR(Rft01, sin(q), 1e-12, 0); /* exact trigonometry, round-off only */
    }
  }
}

/* (b) knee moment arms about knee_flexion, hip 0, 0..110 deg. */
static void test_knee_moment_arms(const dyn_model *m) {
  double lmt[64], r[64 * 2];
  int im[5];
  size_t n = sizeof knee_ma_table / sizeof knee_ma_table[0];
  for (int j = 0; j < 5; j++) {
    im[j] = dyn_model_find_muscle(m, knee_ma_muscles[j]);
    CHECK(im[j] >= 0);
    if (im[j] < 0) return;
  }
  for (size_t k = 0; k < n; k++) {
    if (geometry(m, 0.0, knee_ma_table[k][0] * DEG, lmt, r)) {
      CHECK(0);
      return;
    }
    for (int j = 0; j < 5; j++) {
      double got = r[im[j] * nq + iq_knee];
      double ref = -knee_ma_table[k][1 + j]; /* knee_angle_r -> knee_flexion: sign flips */
      if (fabs(got - ref) > MA_TOL_M)
        fprintf(stderr, "knee %g deg, %s:\n", knee_ma_table[k][0], knee_ma_muscles[j]);
      CHECK_NEAR(got, ref, MA_TOL_M, 0);
    }
  }
  /* sign convention spelled out once: at 30 deg the vasti extend (r < 0), hamstrings flex */
  if (!geometry(m, 0.0, 30 * DEG, lmt, r)) {
    CHECK(r[im[1] * nq + iq_knee] < 0);
    CHECK(r[im[2] * nq + iq_knee] > 0);
  }
}

/* (c) hip moment arms, knee 0, -20..100 deg. */
static void test_hip_moment_arms(const dyn_model *m) {
  double lmt[64], r[64 * 2];
  int im[4];
  size_t n = sizeof hip_ma_table / sizeof hip_ma_table[0];
  for (int j = 0; j < 4; j++) {
    im[j] = dyn_model_find_muscle(m, hip_ma_muscles[j]);
    CHECK(im[j] >= 0);
    if (im[j] < 0) return;
  }
  for (size_t k = 0; k < n; k++) {
    if (geometry(m, hip_ma_table[k][0] * DEG, 0.0, lmt, r)) {
      CHECK(0);
      return;
    }
    for (int j = 0; j < 4; j++) {
      double got = r[im[j] * nq + iq_hip], ref = hip_ma_table[k][1 + j];
      if (fabs(got - ref) > MA_TOL_M)
        fprintf(stderr, "hip %g deg, %s:\n", hip_ma_table[k][0], hip_ma_muscles[j]);
      CHECK_NEAR(got, ref, MA_TOL_M, 0);
    }
  }
  /* uniarticular muscles have no moment arm about the other joint: exact zero expected up to
   * finite-difference round-off of a length that does not change (1e-9 m) */
  if (!geometry(m, 0.3, 0.5, lmt, r)) {
    CHECK_NEAR(r[dyn_model_find_muscle(m, "glut_max2") * nq + iq_knee], 0.0, 1e-9, 0);
    CHECK_NEAR(r[dyn_model_find_muscle(m, "iliopsoas") * nq + iq_knee], 0.0, 1e-9, 0);
    CHECK_NEAR(r[dyn_model_find_muscle(m, "vasti") * nq + iq_hip], 0.0, 1e-9, 0);
    CHECK_NEAR(r[dyn_model_find_muscle(m, "bifemsh") * nq + iq_hip], 0.0, 1e-9, 0);
    CHECK_NEAR(r[dyn_model_find_muscle(m, "med_gas") * nq + iq_hip], 0.0, 1e-9, 0);
  }
}

/* (d) masses, COMs, inertias (docs/leg-data.md#segments-of-gait2392 femur,
 * docs/leg-data.md#composite-shank-and-foot; patella massless) and the leg COM in ground. */
static void test_mass_properties(const dyn_model *m) {
  int ifem = dyn_model_find_segment(m, "femur"), itib = dyn_model_find_segment(m, "tibia");
  int ipat = dyn_model_find_segment(m, "patella");
  dyn_segment_info fem, tib, pat;
  CHECK(ifem >= 0 && itib >= 0 && ipat >= 0);
  if (ifem < 0 || itib < 0 || ipat < 0) return;
  CHECK_STATUS(dyn_model_get_segment_info(m, ifem, &fem), DYN_OK);
  CHECK_STATUS(dyn_model_get_segment_info(m, itib, &tib), DYN_OK);
  CHECK_STATUS(dyn_model_get_segment_info(m, ipat, &pat), DYN_OK);
  /* values are copied from the file, so only decimal-to-binary round-off: 1e-12 relative */
  CHECK_NEAR(fem.mass_kg, 9.3014, 0, 1e-12);
  CHECK_NEAR(fem.com_m[1], -0.17, 0, 1e-12);
  CHECK_NEAR(fem.inertia[8], 0.1412, 0, 1e-12);
  CHECK_NEAR(tib.mass_kg, 5.2741, 0, 1e-12);
  /* docs/leg-data.md#composite-shank-and-foot prints 5 significant digits: 0.018903, -0.26336,
   * 0.13707 */
  CHECK_NEAR(tib.com_m[0], 0.018903, 5e-7, 0);
  CHECK_NEAR(tib.com_m[1], -0.26336, 5e-6, 0);
  CHECK_NEAR(tib.inertia[8], 0.13707, 5e-6, 0);
  CHECK_NEAR(tib.inertia[1], 0.018732, 5e-7, 0); /* Ixy matrix element,
                                                    docs/leg-data.md#composite-shank-and-foot */
  CHECK_NEAR(pat.mass_kg, 0.0, 0, 0);
  CHECK(pat.kinematic == 1);
  /* total leg mass: 9.3014 + 5.2741 + 0 (docs/leg-data.md#segments-of-gait2392,
   * docs/leg-data.md#composite-shank-and-foot) */
  CHECK_NEAR(fem.mass_kg + tib.mass_kg + pat.mass_kg, 14.5755, 1e-12, 0);

  /* leg COM in ground at (hip 30, knee 60) from published numbers only: hip centre
   * h = (-0.0707, -0.0661, 0.0835) (docs/leg-data.md#hip-joint); femur rotated Rz(30); tibia origin
   * at t(60) = (0.0041, -0.405493, 0) in the femur frame (docs/leg-data.md#knee-joint, a Delp knot
   * for tx); tibia rotated Rz(30 - 60) in ground. */
  {
    const double h[3] = {-0.0707, -0.0661, 0.0835};
    const double cf[3] = {0.0, -0.17, 0.0}, ct[3] = {0.018903, -0.26336, 0.001528};
    const double tk[3] = {0.0041, -0.405493, 0.0};
    double a = 30 * DEG, b = (30 - 60) * DEG, ref[3], got[3] = {0, 0, 0};
    double ca = cos(a), sa = sin(a), cb = cos(b), sb = sin(b), mf = 9.3014, mt = 5.2741;
    double pfem[3], Rfem[9], ptib[3], Rtib[9];
    double gf[3] = {h[0] + ca * cf[0] - sa * cf[1], h[1] + sa * cf[0] + ca * cf[1], h[2]};
    double ko[3] = {h[0] + ca * tk[0] - sa * tk[1], h[1] + sa * tk[0] + ca * tk[1], h[2]};
    double gt[3] = {ko[0] + cb * ct[0] - sb * ct[1], ko[1] + sb * ct[0] + cb * ct[1],
                    ko[2] + ct[2]};
    for (int i = 0; i < 3; i++) ref[i] = (mf * gf[i] + mt * gt[i]) / (mf + mt);
    if (segment_pose(m, 30 * DEG, 60 * DEG, ifem, pfem, Rfem) ||
        segment_pose(m, 30 * DEG, 60 * DEG, itib, ptib, Rtib)) {
      CHECK(0);
      return;
    }
    for (int i = 0; i < 3; i++) {
      double cfg = pfem[i], ctg = ptib[i];
      for (int j = 0; j < 3; j++) {
        cfg += Rfem[3 * i + j] * fem.com_m[j];
        ctg += Rtib[3 * i + j] * tib.com_m[j];
      }
      got[i] = (fem.mass_kg * cfg + tib.mass_kg * ctg) / (fem.mass_kg + tib.mass_kg);
    }
    /* 1e-6 m: ty(60) is printed to 6 significant digits (5e-7 m), COM digits of
     * docs/leg-data.md#composite-shank-and-foot */
    for (int i = 0; i < 3; i++) CHECK_NEAR(got[i], ref[i], 1e-6, 0);
  }
}

/* (e) musculotendon lengths at the anatomical position. */
static void test_neutral_lengths(const dyn_model *m) {
  double lmt[64], r[64 * 2];
  if (geometry(m, 0.0, 0.0, lmt, r)) {
    CHECK(0);
    return;
  }
  for (size_t k = 0; k < sizeof lmt_table / sizeof lmt_table[0]; k++) {
    int im = dyn_model_find_muscle(m, lmt_table[k].muscle);
    CHECK(im >= 0);
    if (im < 0) continue;
    if (fabs(lmt[im] - lmt_table[k].lmt_m) > LMT_TOL_M) fprintf(stderr, "%s:\n", lmt_table[k].muscle);
    CHECK_NEAR(lmt[im], lmt_table[k].lmt_m, LMT_TOL_M, 0);
  }
}

/* Model structure the other tests rely on. */
static int test_structure(const dyn_model *m) {
  static const char *const names[7] = {"rect_fem", "glut_max2", "med_gas",  "vasti",
                                       "hamstrings", "bifemsh", "iliopsoas"};
  nq = dyn_model_nq(m);
  nmus = dyn_model_nmuscle(m);
  nseg = dyn_model_nsegment(m);
  iq_hip = dyn_model_find_q(m, "hip_flexion");
  iq_knee = dyn_model_find_q(m, "knee_flexion");
  CHECK(nq == 2);
  CHECK(nmus == 7);
  CHECK(nseg == 5); /* ground, pelvis, femur, tibia, patella */
  CHECK(iq_hip >= 0 && iq_knee >= 0 && iq_hip != iq_knee);
  for (int j = 0; j < 7; j++) {
    dyn_muscle_info mi;
    int im = dyn_model_find_muscle(m, names[j]);
    CHECK(im >= 0);
    if (im < 0) continue;
    CHECK_STATUS(dyn_model_get_muscle_info(m, im, &mi), DYN_OK);
    CHECK(mi.model == 8);
    CHECK(mi.law == DYN_MUSCLE_SIMM4);
    /* SIMM model 4 activation constants (docs/leg-data.md#activation-dynamics), copied from the
     * file */
    CHECK_NEAR(mi.timescale_s, 0.1, 0, 1e-12);
    CHECK_NEAR(mi.activation1, 7.667, 0, 1e-12);
    CHECK_NEAR(mi.activation2, 1.459854, 0, 1e-12);
    CHECK_NEAR(mi.damping, 0.1, 0, 1e-12);
    CHECK(mi.has_pulse == 1);
    CHECK_NEAR(mi.level, 0.0, 0, 0); /* lab default: excitation off */
  }
  {
    dyn_q_info qi;
    /* knee range 0..120 deg, hip -30..120 deg (kick.jnt), 1e-12 rad round-off */
    CHECK_STATUS(dyn_model_get_q_info(m, iq_knee, &qi), DYN_OK);
    CHECK_NEAR(qi.range[0], 0.0, 1e-12, 0);
    CHECK_NEAR(qi.range[1], 120 * DEG, 1e-12, 0);
    CHECK(qi.rotational == 1);
    CHECK_STATUS(dyn_model_get_q_info(m, iq_hip, &qi), DYN_OK);
    CHECK_NEAR(qi.range[0], -30 * DEG, 1e-12, 0);
    CHECK_NEAR(qi.range[1], 120 * DEG, 1e-12, 0);
  }
  return (nq == 2 && nmus == 7 && nmus <= 64 && iq_hip >= 0 && iq_knee >= 0) ? 0 : -1;
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load(JNT, MSL, &err);
  CHECK(m != NULL);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return check_summary();
  }
  if (test_structure(m) == 0) {
    test_knee_translation(m);
    test_knee_moment_arms(m);
    test_hip_moment_arms(m);
    test_mass_properties(m);
    test_neutral_lengths(m);
  }
  dyn_model_destroy(m);
  return check_summary();
}
