// reaction.cpp -- joint reaction loads from Simbody's mobilizer reaction forces (spec §9,
// simbody-notes.md "Reaction loads") and their decomposition by Newton's law on the distal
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

std::vector<char> distal_segments(const dyn_model *m, int ij) {
  std::vector<char> in(m->segs.size(), 0);
  in[m->joints[ij].child] = 1;
  // joints are in build order (parents first): one pass marks every descendant
  for (size_t k = 0; k < m->joints.size(); k++) {
    const ModelJoint &J = m->joints[k];
    if (in[J.parent]) in[J.child] = 1;
  }
  return in;
}

void joint_reaction(const System &S, int ij, const double *q, const double *tension,
                    dyn_reaction *out, double *muscle_part, const dyn_segment_load *loads,
                    int nload) {
  const dyn_model *m = S.m;
  const State &st = S.cur();
  const ModelJoint &J = m->joints[ij];
  Vector_<SpatialVec> rf;
  S.matter.calcMobilizerReactionForces(st, rf);
  const Rotation R_GP = segment_pose(S, J.parent, q).R();
  const std::vector<char> &in = m->distal[ij];  // precomputed at load
  Vec3 F_G(0), M_G(0);
  if (S.joint_mobod[ij].isValid()) {
    M_G = rf[S.joint_mobod[ij]][0];
    F_G = rf[S.joint_mobod[ij]][1];
  }
  // gravity and motion of the distal bodies (kinematic segments are lumped in their hosts)
  Vec3 G(0), I(0);
  for (size_t s = 0; s < m->segs.size(); s++) {
    const ModelSegment &g = m->segs[s];
    if (!in[s] || g.kinematic || g.mass_kg == 0) continue;
    const MobilizedBody &mb = S.matter.getMobilizedBody(S.mobod[s]);
    G += g.mass_kg * m->gravity;
    I += g.mass_kg * mb.findStationAccelerationInGround(st, g.com);
  }
  // muscles crossing the joint
  Vec3 Msum(0);
  PathEval pe;
  for (size_t im = 0; im < m->muscles.size(); im++) {
    Vec3 Mm(0);
    if (tension && tension[im] != 0) {
      eval_path(S, m->muscles[im], q, pe);
      for (size_t k = 0; k + 1 < pe.pts_G.size(); k++) {
        bool a = in[pe.host[k]], b = in[pe.host[k + 1]];
        if (a == b) continue;
        Vec3 e = (pe.pts_G[k + 1] - pe.pts_G[k]).normalize();
        Mm += a ? tension[im] * e : -tension[im] * e;  // pull on the distal point
      }
    }
    Msum += Mm;
    if (muscle_part) {
      Vec3 p = ~R_GP * (-Mm);
      for (int i = 0; i < 3; i++) muscle_part[3 * im + i] = p[i];
    }
  }
  // external loads on distal segments
  Vec3 Fext(0);
  for (int l = 0; loads && l < nload; l++) {
    const dyn_segment_load &L = loads[l];
    if (L.segment < 0 || L.segment >= (int)m->segs.size() || !in[L.segment]) continue;
    Fext += segment_pose(S, L.segment, q).R() * Vec3(L.force_N[0], L.force_N[1], L.force_N[2]);
  }
  Vec3 c = ~R_GP * F_G, mo = ~R_GP * M_G, res = ~R_GP * (F_G + Msum);
  Vec3 ep = ~R_GP * (-Fext);
  Vec3 gp = ~R_GP * (-G), ip = ~R_GP * I;
  for (int i = 0; i < 3; i++) {
    out->contact_force_N[i] = c[i];
    out->contact_moment_Nm[i] = mo[i];
    out->resultant_force_N[i] = res[i];
    out->gravity_part_N[i] = gp[i];
    out->inertial_part_N[i] = ip[i];
    out->external_part_N[i] = ep[i];
  }
}

}  // namespace dyn

extern "C" int dyn_model_muscle_crosses(const dyn_model *m, int im, int ij) {
  if (!m || im < 0 || im >= (int)m->muscles.size() || ij < 0 || ij >= (int)m->joints.size()) {
    return 0;
  }
  const std::vector<char> &in = m->distal[ij];  // precomputed at load
  bool inside = false, outside = false;
  for (const dyn::PathPoint &P : m->muscles[im].points) {
    (in[P.host] ? inside : outside) = true;
  }
  return inside && outside;
}
