// reaction.cpp -- what a joint's reaction and its decomposition (src/model/reaction.c,
// docs/model.md#reactions) take from Simbody, in bulk: every model joint's mobilizer reaction
// and every segment's mass-centre acceleration.
#include "internal.hpp"

using namespace SimTK;

namespace dyn {

void joint_reactions_of(const System &S, const double *rf, double *rj) {
  for (int ij = 0; ij < S.mm->njoint; ij++) {
    const MobilizedBodyIndex b = S.joint_mobod[ij];
    for (int i = 0; i < 6; i++) rj[6 * ij + i] = b.isValid() ? rf[6 * b + i] : 0.0;
  }
}

void com_accelerations(const System &S, const Vector_<SpatialVec> &A, const std::vector<Vec3> &w,
                       const dyn_mkin &K, double *a_com) {
  for (int s = 0; s < S.mm->nseg; s++) {
    const dyn_mseg &b = S.mm->seg[s];
    if (b.kinematic || b.mass_kg == 0) continue;  // not read (src/model/reaction.c)
    double r[3];  // body origin -> mass centre, in ground
    dyn_rot_apply(K.X_G[s].R, b.com, r);
    const Vec3 a = shiftAccelerationBy(A[S.mobod[s]], w[S.mobod[s]], Vec3(r[0], r[1], r[2]))[1];
    for (int i = 0; i < 3; i++) a_com[3 * s + i] = a[i];
  }
}

void joint_reaction(const System &S, const State &st, int ij, const double *q,
                    const double *tension, dyn_reaction *out, double *muscle_part,
                    const dyn_segment_load *loads, int nload) {
  const int nb = S.matter.getNumBodies();
  Vector_<SpatialVec> rf, A(nb);
  std::vector<Vec3> w(nb);
  S.matter.calcMobilizerReactionForces(st, rf);
  for (int b = 0; b < nb; b++) {
    const MobilizedBody &mb = S.matter.getMobilizedBody(MobilizedBodyIndex(b));
    A[b] = mb.getBodyAcceleration(st);
    w[b] = mb.getBodyAngularVelocity(st);
  }
  std::vector<double> rfb(6 * (size_t)nb), rj(6 * (size_t)S.mm->njoint);
  std::vector<double> a_com(3 * (size_t)S.mm->nseg);
  for (int b = 0; b < nb; b++) {
    for (int i = 0; i < 6; i++) rfb[6 * b + i] = rf[b][i / 3][i % 3];
  }
  const dyn_mkin &K = S.kin(st, q);
  joint_reactions_of(S, rfb.data(), rj.data());
  if (S.nwelded > 0 && S.welded[S.mm->joint[ij].child]) {  // docs/model.md#ground-welds
    if (dyn_ground_weld_loads(S.mm, S.welded.data(), &K, q, S.gravity != nullptr, tension,
                              loads, nload, &S.path, S.weld_own.data()) != DYN_OK) {
      throw std::bad_alloc();
    }
    dyn_reactions_ground_welds(S.mm, S.welded.data(), &K, S.weld_own.data(), rj.data());
  }
  com_accelerations(S, A, w, K, a_com.data());
  dyn_joint_reaction_split(S.mm, &K, q, ij, rj.data() + 6 * ij, a_com.data(), tension, loads,
                           nload, &S.path, out, muscle_part);
}

}  // namespace dyn
