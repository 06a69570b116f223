/* reaction_split_test.c -- src/model/reaction.c without Simbody:
 *  1. dyn_reactions_free_body on random trees (parent[b] < b) of 6 bodies with random forces,
 *     origins and M frames: each body's reaction equals the direct sum over its subtree of the
 *     bodies' forces, their moments moved to its M frame ((o_c - P) x f_c), which is not the
 *     recursion the code uses;
 *  2. dyn_joint_reaction_split on the kick at random poses, each part against its definition
 *     written out by hand with the kick's segments named: the contact load is rf in the parent's
 *     frame; the gravity part -(m_femur + m_tibia) g at the hip and -m_tibia g at the knee; the
 *     inertial part sum m a_com over the same segments, the massless patella and the segments
 *     proximal to the joint ignored (their a_com set huge); the external part minus a tibia load
 *     (at the knee and the hip) and no pelvis load; the resultant the contact plus the pulls of
 *     the muscles, each muscle's part minus its pull (dyn_path_pull) in the parent's frame, zero
 *     for a muscle that does not cross the joint (dyn_mmodel's distal flags). Round-off of a few
 *     products and sums: 1e-12 of the loads' size. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "model/model.h"
#include "model_fixture.h"

static double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

enum { NB = 6 };

static void free_body(void) {
  unsigned seed = 11;
  for (int trial = 0; trial < 50; trial++) {
    int parent[NB] = {-1};
    double o[NB * 3], mo[NB * 3], own[NB * 6], sum[NB * 6], rf[NB * 6];
    for (int b = 0; b < NB; b++) {
      if (b > 0) parent[b] = (int)urand(&seed, 0, b - 1e-9); /* 0 .. b-1 */
      for (int i = 0; i < 3; i++) {
        o[3 * b + i] = b ? urand(&seed, -1, 1) : 0;
        mo[3 * b + i] = urand(&seed, -0.2, 0.2);
      }
      for (int i = 0; i < 6; i++) own[6 * b + i] = urand(&seed, -100, 100);
    }
    dyn_reactions_free_body(NB, parent, o, mo, own, sum, rf);
    for (int b = 1; b < NB; b++) {
      double P[3], M[3] = {0, 0, 0}, f[3] = {0, 0, 0};
      for (int i = 0; i < 3; i++) P[i] = o[3 * b + i] + mo[3 * b + i];
      for (int c = b; c < NB; c++) {
        int in = 0; /* c in b's subtree: b on c's path to the ground */
        for (int a = c; a > 0 && !in; a = parent[a]) in = a == b;
        if (!in) continue;
        const double *Fc = own + 6 * c, r[3] = {o[3 * c] - P[0], o[3 * c + 1] - P[1],
                                                o[3 * c + 2] - P[2]};
        M[0] += Fc[0] + r[1] * Fc[5] - r[2] * Fc[4];
        M[1] += Fc[1] + r[2] * Fc[3] - r[0] * Fc[5];
        M[2] += Fc[2] + r[0] * Fc[4] - r[1] * Fc[3];
        for (int i = 0; i < 3; i++) f[i] += Fc[3 + i];
      }
      for (int i = 0; i < 3; i++) {
        CHECK_NEAR(rf[6 * b + i], M[i], 1e-12 * 600, 0); /* |M| up to ~600 N m */
        CHECK_NEAR(rf[6 * b + 3 + i], f[i], 1e-12 * 600, 0);
      }
    }
  }
}

static int segment(const dyn_mmodel *m, const char *name) {
  for (int s = 0; s < m->nseg; s++) {
    if (strcmp(m->seg[s].name, name) == 0) return s;
  }
  CHECK(0);
  return 0;
}

/* R^T v: ground -> the frame of orientation R */
static void to_frame(const double R[9], const double v[3], double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = R[i] * v[0] + R[3 + i] * v[1] + R[6 + i] * v[2];
}

static void near3(const double *x, const double *ref, double scale) {
  for (int i = 0; i < 3; i++) CHECK_NEAR(x[i], ref[i], 1e-12 * scale, 0);
}

static void split(void) {
  fixture x;
  if (!load(&x, "models/kick/kick.jnt", "data/kick_nominal.msl")) return;
  const dyn_mmodel *m = &x.m;
  const int nm = m->nmuscle, ns = m->nseg;
  const int pelvis = segment(m, "pelvis"), femur = segment(m, "femur");
  const int tibia = segment(m, "tibia"), patella = segment(m, "patella");
  CHECK(nm <= 16 && ns <= 8 && m->seg[patella].mass_kg == 0 && m->seg[patella].kinematic);
  const int hip = m->seg[femur].parent_joint, knee = m->seg[tibia].parent_joint;
  unsigned seed = 5;
  int crossing = 0, idle = 0;
  for (int trial = 0; trial < 20; trial++) {
    const double q[2] = {urand(&seed, -0.8, 1.5), urand(&seed, 0.05, 2.0)};
    dyn_mkin_eval(&x.K, m, q, NULL);
    double a_com[8 * 3], rf[6], F[16];
    for (int k = 0; k < ns * 3; k++) a_com[k] = 1e9; /* must not be read */
    for (int i = 0; i < 3; i++) {
      a_com[3 * femur + i] = urand(&seed, -20, 20);
      a_com[3 * tibia + i] = urand(&seed, -20, 20);
    }
    for (int i = 0; i < 6; i++) rf[i] = urand(&seed, -500, 500);
    for (int im = 0; im < nm; im++) F[im] = im == 1 ? 0 : urand(&seed, 10, 900);
    dyn_segment_load L[2] = {{tibia, {0.01, -0.2, 0}, {30, -80, 20}, {0, 0, 0}},
                             {pelvis, {0, 0, 0}, {500, 500, 500}, {0, 0, 0}}};
    for (int pass = 0; pass < 2; pass++) {
      const int ij = pass ? knee : hip;
      const double *R = x.K.X_G[m->joint[ij].parent].R;
      dyn_reaction r;
      double part[16 * 3];
      dyn_joint_reaction_split(m, &x.K, q, ij, rf, a_com, F, L, 2, &x.pe, &r, part);
      double e[3], v[3];
      to_frame(R, rf + 3, e);
      near3(r.contact_force_N, e, 500);
      to_frame(R, rf, e);
      near3(r.contact_moment_Nm, e, 500);
      const double mass = m->seg[tibia].mass_kg + (pass ? 0 : m->seg[femur].mass_kg);
      for (int i = 0; i < 3; i++) v[i] = -mass * m->gravity[i];
      to_frame(R, v, e);
      near3(r.gravity_part_N, e, 200);
      for (int i = 0; i < 3; i++) {
        v[i] = m->seg[tibia].mass_kg * a_com[3 * tibia + i] +
               (pass ? 0 : m->seg[femur].mass_kg * a_com[3 * femur + i]);
      }
      to_frame(R, v, e);
      near3(r.inertial_part_N, e, 500);
      dyn_rot_apply(x.K.X_G[tibia].R, L[0].force_N, v);
      for (int i = 0; i < 3; i++) v[i] = -v[i];
      to_frame(R, v, e);
      near3(r.external_part_N, e, 100);
      double res[3]; /* resultant - contact = the pulls = -(sum of the muscle parts) */
      for (int i = 0; i < 3; i++) res[i] = r.contact_force_N[i];
      for (int im = 0; im < nm; im++) {
        double pull[3] = {0, 0, 0};
        const char *in = m->distal + (size_t)ij * ns;
        dyn_path_eval(m, &x.K, im, q, &x.pe);
        int crosses = 0;
        for (int k = 0; k + 1 < x.pe.n; k++) crosses |= in[x.pe.host[k]] != in[x.pe.host[k + 1]];
        dyn_path_pull(&x.pe, F[im], in, pull);
        for (int i = 0; i < 3; i++) pull[i] = -pull[i];
        to_frame(R, pull, e);
        near3(part + 3 * im, e, 1000);
        const double n = sqrt(part[3 * im] * part[3 * im] + part[3 * im + 1] * part[3 * im + 1] +
                              part[3 * im + 2] * part[3 * im + 2]);
        if (crosses && F[im] != 0) {
          crossing++;
          CHECK(n > 1e-3 * F[im] && n <= 2 * F[im] * (1 + 1e-12)); /* one or two pieces */
        } else {
          idle++;
          CHECK(n == 0);
        }
        for (int i = 0; i < 3; i++) res[i] -= part[3 * im + i];
      }
      near3(r.resultant_force_N, res, 5000);
    }
    /* no mobilizer: the contact load is zero; no tensions, no loads: those parts are zero */
    dyn_reaction r0;
    dyn_joint_reaction_split(m, &x.K, q, hip, NULL, a_com, NULL, NULL, 0, &x.pe, &r0, NULL);
    for (int i = 0; i < 3; i++) {
      CHECK(r0.contact_force_N[i] == 0 && r0.contact_moment_Nm[i] == 0);
      CHECK(r0.resultant_force_N[i] == 0 && r0.external_part_N[i] == 0);
    }
  }
  CHECK(crossing > 0 && idle > 0); /* both kinds of muscle were seen */
  unload(&x);
}

int main(void) {
  free_body();
  split();
  return check_summary();
}
