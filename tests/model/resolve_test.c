/* resolve_test.c -- src/model/resolve.c without Simbody: topology of small fixtures (who owns
 * which coordinate, mobilizer kinds, kinematic segments and hosts, welds, distal sets), the
 * mass lumping of a kinematic segment by hand, and the refusals (loop, reversed joint,
 * unconnected segment, foreign DOF, missing identity DOF) with file:line. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "model/model.h"

static int seg(const dyn_jnt_file *j, const char *name) { return dyn_jnt_find_segment(j, name); }

static void kick(void) {
  dyn_jnt_file j;
  dyn_msl_file f;
  dyn_mmodel m;
  dyn_error err;
  CHECK_STATUS(dyn_jnt_read("models/kick/kick.jnt", &j, &err), DYN_OK);
  CHECK_STATUS(dyn_msl_read("data/kick_nominal.msl", &f, &err), DYN_OK);
  CHECK_STATUS(dyn_mmodel_resolve(&m, &j, &f, &err), DYN_OK);
  CHECK(m.nq == 2 && m.njoint == 4 && m.nmuscle == 7);
  CHECK(!strcmp(m.q[0].name, "hip_flexion") && !strcmp(m.q[1].name, "knee_flexion"));
  const int pel = seg(&j, "pelvis"), fem = seg(&j, "femur"), tib = seg(&j, "tibia"),
            pat = seg(&j, "patella");
  /* build order: parents first */
  CHECK(m.joint[0].kind == DYN_JOINT_WELD && m.joint[0].child == pel);
  CHECK(m.joint[1].kind == DYN_JOINT_PIN && m.joint[1].child == fem && m.joint[1].nq == 1);
  CHECK(m.joint[2].kind == DYN_JOINT_CUSTOM && m.joint[2].child == tib && m.joint[2].q[0] == 1);
  CHECK(m.joint[3].kind == DYN_JOINT_KINEMATIC && m.joint[3].nq == 0);
  CHECK(m.seg[pat].kinematic && m.seg[pat].host == tib && m.seg[tib].host == tib);
  CHECK(m.q[0].joint == 1 && m.q[1].joint == 2);
  /* the knee's distal set: tibia and patella, not femur */
  const char *in = m.distal + (size_t)2 * m.nseg;
  CHECK(in[tib] && in[pat] && !in[fem] && !in[pel]);
  /* vasti's last point is on the patella: carried by the tibia */
  const dyn_mmuscle *v = NULL;
  for (int im = 0; im < m.nmuscle; im++) {
    if (!strcmp(m.muscle[im].name, "vasti")) v = &m.muscle[im];
  }
  CHECK(v && v->points[v->npoint - 1].segment == pat && v->points[v->npoint - 1].host == tib);
  CHECK(v && v->points[2].nrange == 1 && v->points[2].ranges[0].iq == 1);
  dyn_mmodel_free(&m);
  dyn_msl_free(&f);
  dyn_jnt_free(&j);
}

static void planar_lumping(void) {
  dyn_jnt_file j;
  dyn_mmodel m;
  dyn_error err;
  CHECK_STATUS(dyn_jnt_read("tests/model/fixtures/planar2.jnt", &j, &err), DYN_OK);
  CHECK_STATUS(dyn_mmodel_resolve(&m, &j, NULL, &err), DYN_OK);
  const int l2 = seg(&j, "link2"), cap = seg(&j, "cap"), tip = seg(&j, "tip");
  CHECK(m.seg[cap].kinematic && m.seg[cap].host == l2);
  CHECK(!m.seg[tip].kinematic && m.joint[m.seg[tip].parent_joint].kind == DYN_JOINT_WELD);
  /* by hand at the default q2 = 30 deg: cap origin (0.04 * 30/180, -0.2) in link2, its COM
   * 0.01 further along x; lumped mass 1.5 kg at the weighted mean */
  const double ck[2] = {0.04 * 30.0 / 180.0 + 0.01, -0.2};
  const double c[2] = {(0.0 + 0.5 * ck[0]) / 1.5, (-0.1 + 0.5 * ck[1]) / 1.5};
  const double dh[2] = {0 - c[0], -0.1 - c[1]}, dk[2] = {ck[0] - c[0], ck[1] - c[1]};
  const double Izz = 0.01 + 1.0 * (dh[0] * dh[0] + dh[1] * dh[1]) + 0.001 +
                     0.5 * (dk[0] * dk[0] + dk[1] * dk[1]);
  const double Ixy = -(1.0 * dh[0] * dh[1] + 0.5 * dk[0] * dk[1]);
  /* 1e-15: the same handful of products */
  CHECK_NEAR(m.seg[l2].mass_kg, 1.5, 1e-15, 0);
  CHECK_NEAR(m.seg[l2].lumped_mass_kg, 0.5, 1e-15, 0);
  CHECK_NEAR(m.seg[l2].com[0], c[0], 1e-15, 0);
  CHECK_NEAR(m.seg[l2].com[1], c[1], 1e-15, 0);
  CHECK_NEAR(m.seg[l2].inertia[8], Izz, 1e-15, 0);
  CHECK_NEAR(m.seg[l2].inertia[1], Ixy, 1e-15, 0);
  CHECK_NEAR(m.seg[l2].inertia[3], Ixy, 1e-15, 0);
  dyn_mmodel_free(&m);
  dyn_jnt_free(&j);
}

static void refusal(const char *file, dyn_status code, const char *words) {
  dyn_jnt_file j;
  dyn_mmodel m;
  dyn_error err;
  char path[256];
  snprintf(path, sizeof path, "tests/unit/fixtures/bad_models/%s", file);
  if (dyn_jnt_read(path, &j, &err) != DYN_OK) {
    CHECK_STATUS(err.code, code);  /* the reader refuses some of these already */
    CHECK_STR_CONTAINS(err.message, words);
    return;
  }
  CHECK_STATUS(dyn_mmodel_resolve(&m, &j, NULL, &err), code);
  CHECK_STR_CONTAINS(err.message, words);
  CHECK(err.line > 0 && strstr(err.file, file) != NULL);
  CHECK(m.q == NULL && m.nq == 0);  /* nothing left to free */
  dyn_jnt_free(&j);
}

int main(void) {
  kick();
  planar_lumping();
  refusal("loop.jnt", DYN_ERR_UNSUPPORTED, "closed loops");
  refusal("reversed.jnt", DYN_ERR_UNSUPPORTED, "ground segment cannot be a child");
  refusal("unconnected.jnt", DYN_ERR_MODEL, "not connected");
  refusal("foreign_dof.jnt", DYN_ERR_UNSUPPORTED, "another joint's gencoord");
  refusal("no_identity.jnt", DYN_ERR_MODEL, "identity DOF");
  return check_summary();
}
