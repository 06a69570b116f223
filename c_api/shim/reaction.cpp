// reaction.cpp -- joint reaction loads from mobilizer reaction forces (docs/model.md#reactions,
// docs/model.md#conventions-of-sdfast) and their decomposition by Newton's law on the distal
// subtree of the joint:
//   F_contact + sum_m M_m + sum_b m_b g = sum_b m_b a_b     (bodies b distal to the joint)
// where M_m is the net force muscle m applies to the subtree through the path segments that
// cross the joint. Hence F_contact = inertial + gravity + sum_m muscle_m with
//   inertial = sum m_b a_b, gravity = -sum m_b g, muscle_m = -M_m,
// and the resultant joint force (muscles lumped as joint torques, as an inverse-dynamics-only
// tool reports it) = F_contact + sum_m M_m. Everything is expressed in the parent segment frame.
#include <cmath>

#include "internal.hpp"

using namespace SimTK;

namespace dyn {

namespace {

// net force muscle im (tension F) applies to the distal set `in` (src/model/force.c)
Vec3 muscle_pull(const System &S, const State &st, int im, const double *q, double F, const char *in) {
  if (F == 0) return Vec3(0);
  double M[3];
  dyn_path_pull(&S.eval_path(st, im, q), F, in, M);
  return Vec3(M[0], M[1], M[2]);
}

void put(const Vec3 &v, double *out) {
  for (int i = 0; i < 3; i++) out[i] = v[i];
}

}  // namespace

void joint_reaction(const System &S, const State &st, int ij, const double *q,
                    const double *tension, dyn_reaction *out, double *muscle_part,
                    const dyn_segment_load *loads, int nload) {
  Vector_<SpatialVec> rf;
  S.matter.calcMobilizerReactionForces(st, rf);
  joint_reaction(S, st, rf, nullptr, ij, q, tension, out, muscle_part, loads, nload);
}

void joint_reaction(const System &S, const State &st, const Vector_<SpatialVec> &rf,
                    const Vector_<SpatialVec> *A, int ij, const double *q, const double *tension,
                    dyn_reaction *out, double *muscle_part, const dyn_segment_load *loads,
                    int nload) {
  const dyn_mmodel *mm = S.mm;
  const dyn_mjoint &J = mm->joint[ij];
  const Rotation R_GP = segment_pose(S, st, J.parent, q).R();
  const char *in = mm->distal + (size_t)ij * mm->nseg;  // precomputed at load
  Vec3 F_G(0), M_G(0);
  if (S.joint_mobod[ij].isValid()) {
    M_G = rf[S.joint_mobod[ij]][0];
    F_G = rf[S.joint_mobod[ij]][1];
  }
  // gravity and motion of the distal bodies (kinematic segments are lumped in their hosts)
  const Vec3 g(mm->gravity[0], mm->gravity[1], mm->gravity[2]);
  Vec3 G(0), I(0);
  for (int s = 0; s < mm->nseg; s++) {
    const dyn_mseg &b = mm->seg[s];
    if (!in[s] || b.kinematic || b.mass_kg == 0) continue;
    const MobilizedBody &mb = S.matter.getMobilizedBody(S.mobod[s]);
    G += b.mass_kg * g;
    const Vec3 r = mb.getBodyRotation(st) * Vec3(b.com[0], b.com[1], b.com[2]);  // its COM
    const SpatialVec &A_GB = A ? (*A)[S.mobod[s]] : mb.getBodyAcceleration(st);
    I += b.mass_kg * shiftAccelerationBy(A_GB, mb.getBodyAngularVelocity(st), r)[1];
  }
  Vec3 Msum(0);  // muscles crossing the joint
  for (int im = 0; im < mm->nmuscle; im++) {
    const Vec3 Mm = muscle_pull(S, st, im, q, tension ? tension[im] : 0.0, in);
    Msum += Mm;
    if (muscle_part) put(~R_GP * (-Mm), muscle_part + 3 * im);
  }
  Vec3 Fext(0);  // external loads on distal segments
  for (int l = 0; loads && l < nload; l++) {
    const dyn_segment_load &L = loads[l];
    if (L.segment < 0 || L.segment >= mm->nseg || !in[L.segment]) continue;
    Fext += segment_pose(S, st, L.segment, q).R() * Vec3(L.force_N[0], L.force_N[1], L.force_N[2]);
  }
  put(~R_GP * F_G, out->contact_force_N);
  put(~R_GP * M_G, out->contact_moment_Nm);
  put(~R_GP * (F_G + Msum), out->resultant_force_N);
  put(~R_GP * (-G), out->gravity_part_N);
  put(~R_GP * I, out->inertial_part_N);
  put(~R_GP * (-Fext), out->external_part_N);
}

}  // namespace dyn
