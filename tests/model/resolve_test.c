/* resolve_test.c -- src/model/resolve.c without Simbody: topology of small fixtures (who owns
 * which coordinate, mobilizer kinds, kinematic segments and hosts, welds, distal sets), a
 * massive kinematic segment on a coupled mobilizer instead of lumped, joints with coupled
 * mobilities, and the refusals (loop, reversed joint, unconnected segment, a gencoord that
 * moves only massless segments) with file:line. */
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

/* a massive kinematic segment is no longer lumped: "cap" (0.5 kg, pose a function of q2) gets
 * a body on j3's mobilizer, whose one mobility is a coupled copy of q2 (owned by j2) */
static void planar_coupled(void) {
  dyn_jnt_file j;
  dyn_mmodel m;
  dyn_error err;
  CHECK_STATUS(dyn_jnt_read("tests/model/fixtures/planar2.jnt", &j, &err), DYN_OK);
  CHECK_STATUS(dyn_mmodel_resolve(&m, &j, NULL, &err), DYN_OK);
  const int l2 = seg(&j, "link2"), cap = seg(&j, "cap"), tip = seg(&j, "tip");
  CHECK(!m.seg[cap].kinematic && m.seg[cap].host == cap);
  const dyn_mjoint *J3 = &m.joint[m.seg[cap].parent_joint];
  CHECK(J3->kind == DYN_JOINT_CUSTOM && J3->nq == 0 && J3->nshadow == 1 && J3->shadow[0] == 1);
  CHECK(m.nshadow == 1 && m.q[1].joint == m.seg[l2].parent_joint);
  CHECK(!m.seg[tip].kinematic && m.joint[m.seg[tip].parent_joint].kind == DYN_JOINT_WELD);
  /* nothing lumped: link2 keeps its own mass properties exactly */
  CHECK(m.seg[l2].mass_kg == 1.0 && m.seg[l2].lumped_mass_kg == 0.0);
  CHECK(m.seg[l2].com[1] == -0.1 && m.seg[l2].inertia[8] == 0.01);
  CHECK(m.seg[cap].mass_kg == 0.5);
  dyn_mmodel_free(&m);
  dyn_jnt_free(&j);
}

/* models once refused, now coupled: a joint with its own coordinate and a DOF of another
 * joint's (j2: q2 own, q1 coupled), and a gencoord that is nobody's identity DOF (q9: owned by
 * j2, the first joint it drives, through its non-identity function) */
static void coupled_loads(void) {
  dyn_jnt_file j;
  dyn_mmodel m;
  dyn_error err;
  CHECK_STATUS(dyn_jnt_read("tests/unit/fixtures/bad_models/foreign_dof.jnt", &j, &err), DYN_OK);
  CHECK_STATUS(dyn_mmodel_resolve(&m, &j, NULL, &err), DYN_OK);
  CHECK(m.nq == 2 && m.joint[1].nq == 1 && m.joint[1].q[0] == 1 && m.joint[1].nshadow == 1 &&
        m.joint[1].shadow[0] == 0 && m.joint[1].kind == DYN_JOINT_CUSTOM);
  dyn_mmodel_free(&m);
  dyn_jnt_free(&j);
  CHECK_STATUS(dyn_jnt_read("tests/unit/fixtures/bad_models/no_identity.jnt", &j, &err), DYN_OK);
  CHECK_STATUS(dyn_mmodel_resolve(&m, &j, NULL, &err), DYN_OK);
  CHECK(m.nq == 2 && !strcmp(m.q[1].name, "q9") && m.q[1].joint == 1 && m.joint[1].nq == 1 &&
        m.joint[1].nshadow == 0 && m.joint[1].kind == DYN_JOINT_CUSTOM && m.nshadow == 0);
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
  planar_coupled();
  coupled_loads();
  refusal("loop.jnt", DYN_ERR_UNSUPPORTED, "closed loops");
  refusal("reversed.jnt", DYN_ERR_UNSUPPORTED, "ground segment cannot be a child");
  refusal("unconnected.jnt", DYN_ERR_MODEL, "not connected");
  refusal("only_kinematic.jnt", DYN_ERR_MODEL, "moves only massless segments");
  return check_summary();
}
