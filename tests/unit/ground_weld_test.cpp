// ground_weld_test.cpp -- segments welded to ground are part of Simbody's Ground
// (docs/model.md#ground-welds): the system built that way against the same model built with a
// MobilizedBody::Weld for each of them (build_system's merge_welds = false: Simbody's own
// route for their poses, velocities, dynamics and, through calcMobilizerReactionForces, their
// reactions).
// The model is the kick with its ground weld moved off the identity (a translation and three
// rotations), a massive plate welded to the pelvis (a chain of welds) carrying a flap on a
// custom joint (a mobilizer whose parent frame is the plate's fixed pose), a massive toe welded
// to the tibia (a weld deeper in the tree: not merged), the kick's muscles (several attach to
// the pelvis) and loads on the pelvis, the plate and the tibia. At random states, merged and
// unmerged must give
//  - every segment's pose (System::kin) and a point's velocity on every segment;
//  - the kinetic energy, the forward dynamics' udot and the inverse-dynamics residual;
//  - every joint's reaction, every part, from the sims' route (dyn::joint_reaction at a state
//    realized through Acceleration with the tensions and loads applied by a force element);
//  - and the inverse run's reactions (dyn_inverse_dynamics_rot, every joint) at the unmerged
//    forward udot, against the unmerged sim route.
// Tolerances: the two systems are the same mechanics with the products of fixed transforms
// associated differently (round-off ~1e-16 relative), so poses and velocities within 1e-13 (m,
// m/s at |u| <= 2), udot within 1e-9 relative, reactions within 1e-10 W (W the weight, N) and
// 1e-10 W x 1 m; a dropped term (say the pelvis's weight, 116 N) shows up at 1e2 N.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "internal.hpp"

extern "C" {
#include "check.h"
#include "tools/tools_internal.h"
}

using namespace SimTK;

namespace {

double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

void insert_before(std::string &t, const std::string &at, const std::string &what) {
  const size_t k = t.find(at);
  CHECK(k != std::string::npos);
  if (k != std::string::npos) t.insert(k, what);
}

// the kick's joint file with the changes above, written to path
bool write_model(const char *path) {
  std::ifstream in("models/kick/kick.jnt");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string t = ss.str();
  const std::string zero = "tx constant 0.0\nty constant 0.0\ntz constant 0.0\n"
                           "r1 constant 0.0\nr2 constant 0.0\nr3 constant 0.0\n";
  const size_t k = t.find(zero, t.find("beginjoint ground_pelvis"));
  if (k == std::string::npos) return false;
  t.replace(k, zero.size(), "tx constant 0.12\nty constant 0.93\ntz constant -0.05\n"
                            "r1 constant 12.0\nr2 constant -7.0\nr3 constant 25.0\n");
  insert_before(t, "/**********************************  JOINTS",
                "beginsegment plate\nmass 2.5\nmasscenter 0.03 0.05 -0.02\n"
                "inertia 0.02 0.001 0.0  0.001 0.03 0.002  0.0 0.002 0.025\nendsegment\n\n"
                "beginsegment flap\nmass 1.2\nmasscenter 0.1 0.0 0.01\n"
                "inertia 0.004 0.0 0.0  0.0 0.006 0.0  0.0 0.0 0.005\nendsegment\n\n"
                "beginsegment toe\nmass 0.8\nmasscenter 0.05 0.0 0.0\n"
                "inertia 0.001 0.0 0.0  0.0 0.002 0.0  0.0 0.0 0.002\nendsegment\n\n");
  insert_before(t, "/*********************************  GENCOORDS",
                "beginjoint pelvis_plate\nsegments pelvis plate\norder t r1 r2 r3\n"
                "axis1 1.0 0.0 0.0\naxis2 0.0 1.0 0.0\naxis3 0.0 0.0 1.0\n"
                "tx constant -0.1\nty constant 0.2\ntz constant 0.05\n"
                "r1 constant 30.0\nr2 constant 10.0\nr3 constant -20.0\nendjoint\n\n"
                "beginjoint plate_flap\nsegments plate flap\norder t r3 r1 r2\n"
                "axis1 1.0 0.0 0.0\naxis2 0.0 1.0 0.0\naxis3 0.0 0.0 1.0\n"
                "tx constant 0.15\nty constant 0.0\ntz constant 0.02\n"
                "r1 constant 15.0\nr2 constant 0.0\nr3 function f1(flap)\nendjoint\n\n"
                "beginjoint tibia_toe\nsegments tibia toe\norder t r1 r2 r3\n"
                "axis1 1.0 0.0 0.0\naxis2 0.0 1.0 0.0\naxis3 0.0 0.0 1.0\n"
                "tx constant 0.1\nty constant -0.45\ntz constant 0.0\n"
                "r1 constant 0.0\nr2 constant 0.0\nr3 constant 5.0\nendjoint\n\n");
  insert_before(t, "/*********************************  FUNCTIONS",
                "begingencoord flap\nrange -60.0 60.0\ndefault_value 0.0\nendgencoord\n\n");
  std::ofstream out(path);
  out << t;
  return (bool)out;
}

// the tensions and loads of a state, applied as a sim's force element applies them
struct Applied {
  std::vector<double> F;
  std::vector<dyn_segment_load> L;
};

class AppliedForce : public Force::Custom::Implementation {
 public:
  AppliedForce(const dyn::System *S, const Applied *a) : S_(S), a_(a) {}
  void calcForce(const State &st, Vector_<SpatialVec> &bodies, Vector_<Vec3> &,
                 Vector &mobility) const override {
    const double *q = dyn::state_q(*S_, st);
    for (int im = 0; im < S_->mm->nmuscle; im++) {
      dyn::apply_path_force(*S_, st, S_->eval_path(st, im, q), q, a_->F[im], bodies, mobility);
    }
    for (const dyn_segment_load &l : a_->L) dyn::apply_segment_load(*S_, st, q, l, bodies);
  }
  Real calcPotentialEnergy(const State &) const override { return 0; }

 private:
  const dyn::System *S_;
  const Applied *a_;
};

double diff3(const double *a, const double *b) {
  double d = 0;
  for (int i = 0; i < 3; i++) d = std::fmax(d, std::fabs(a[i] - b[i]));
  return d;
}

// the largest difference over a reaction's parts: forces, moments
void reaction_diff(const dyn_reaction &a, const dyn_reaction &b, double *df, double *dm) {
  *df = std::fmax(std::fmax(diff3(a.contact_force_N, b.contact_force_N),
                            diff3(a.resultant_force_N, b.resultant_force_N)),
                  std::fmax(std::fmax(diff3(a.gravity_part_N, b.gravity_part_N),
                                      diff3(a.inertial_part_N, b.inertial_part_N)),
                            diff3(a.external_part_N, b.external_part_N)));
  *dm = diff3(a.contact_moment_Nm, b.contact_moment_Nm);
}

void check_welds() {
  char path[] = "/tmp/ground_weld_test_XXXXXX";
  const int fd = mkstemp(path);
  CHECK(fd >= 0);
  if (fd < 0) return;
  close(fd);
  CHECK(write_model(path));
  dyn_error err;
  dyn_model *m = dyn_model_load(path, "models/kick/kick.msl", &err);
  remove(path);
  CHECK(m != nullptr);
  if (!m) {
    fprintf(stderr, "%s\n", err.message);
    return;
  }
  const dyn_mmodel *mm = &m->mm;
  const int nq = mm->nq, nj = mm->njoint, ns = mm->nseg, nm = mm->nmuscle;
  const int pelvis = dyn_model_find_segment(m, "pelvis"), plate = dyn_model_find_segment(m, "plate");
  const int tibia = dyn_model_find_segment(m, "tibia"), toe = dyn_model_find_segment(m, "toe");
  int weld = -1;  // ground_pelvis
  for (int ij = 0; ij < nj; ij++) {
    if (mm->joint[ij].child == pelvis) weld = ij;
  }
  CHECK(weld >= 0);
  if (weld < 0) return;
  Applied ap;
  auto A = dyn::build_system(m, true);
  auto B = dyn::build_system(m, true, true, nullptr, false);
  // merged: the pelvis and the plate, not the toe (its parent is a body); unmerged: none
  CHECK(A->nwelded == 2 && A->welded[pelvis] && A->welded[plate] && !A->welded[toe]);
  CHECK(A->mobod[pelvis] == GroundIndex && A->mobod[plate] == GroundIndex);
  CHECK(A->mobod[toe] != GroundIndex && A->mobod[toe] != A->mobod[tibia]);
  CHECK(B->nwelded == 0 && B->mobod[pelvis] != GroundIndex);
  CHECK(A->matter.getNumBodies() + 2 == B->matter.getNumBodies());
  dyn::System *sys[2] = {A.get(), B.get()};
  for (dyn::System *S : sys) {
    Force::Custom(S->forces, new AppliedForce(S, &ap));
    dyn::finish_system(*S);
  }
  double g[3], mass = 0;
  dyn_model_get_gravity(m, g);
  for (int s = 0; s < ns; s++) mass += mm->seg[s].mass_kg;
  const double W = mass * std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  std::vector<double> q(nq), u(nq), ud[2], tau(nq);
  std::vector<dyn_reaction> rs[2], inv(nj);
  std::vector<double> mp[2];
  std::vector<unsigned char> mask(nj, 1);
  double worst_pose = 0, worst_v = 0, worst_ud = 0, worst_f = 0, worst_m = 0, worst_inv = 0;
  unsigned seed = 21;
  for (int trial = 0; trial < 6; trial++) {
    for (int i = 0; i < nq; i++) {
      dyn_q_info qi;
      dyn_model_get_q_info(m, i, &qi);
      q[i] = urand(&seed, qi.range[0], qi.range[1]);
      u[i] = urand(&seed, -2, 2);
    }
    ap.F.assign(nm, 0.0);
    for (int im = 0; im < nm; im++) ap.F[im] = urand(&seed, 50, 800);
    ap.L.clear();
    for (int s : {pelvis, plate, tibia}) {
      ap.L.push_back({s, {urand(&seed, -0.1, 0.1), 0.05, 0.02}, {30, urand(&seed, -90, 90), 20},
                      {1.5, -0.5, urand(&seed, -3, 3)}});
    }
    double ke[2];
    Vector_<Vec3> vel[2];
    for (int k = 0; k < 2; k++) {
      dyn::System &S = *sys[k];
      dyn::set_state_q(S, q.data());
      dyn::set_state_u(S, u.data());
      S.sys.realize(S.state, Stage::Acceleration);
      ke[k] = S.matter.calcKineticEnergy(S.state);
      vel[k].resize(ns);
      for (int s = 0; s < ns; s++) {
        vel[k][s] = S.matter.getMobilizedBody(S.mobod[s])
                        .findStationVelocityInGround(S.state, Vec3(0.1, -0.2, 0.05));
      }
      ud[k].resize(nq);
      for (int i = 0; i < nq; i++) ud[k][i] = S.state.getUDot()[S.q_uindex[i]];
      rs[k].resize(nj);
      mp[k].assign(3 * (size_t)nj * nm + 1, 0.0);
      for (int ij = 0; ij < nj; ij++) {
        dyn::joint_reaction(S, S.state, ij, q.data(), ap.F.data(), &rs[k][ij],
                            mp[k].data() + 3 * (size_t)ij * nm, ap.L.data(), (int)ap.L.size());
      }
    }
    const dyn_mkin &KA = A->kin(A->state, q.data()), &KB = B->kin(B->state, q.data());
    for (int s = 0; s < ns; s++) {
      for (int i = 0; i < 3; i++) worst_pose = std::fmax(worst_pose, std::fabs(KA.X_G[s].p[i] - KB.X_G[s].p[i]));
      for (int i = 0; i < 9; i++) worst_pose = std::fmax(worst_pose, std::fabs(KA.X_G[s].R[i] - KB.X_G[s].R[i]));
      worst_v = std::fmax(worst_v, (vel[0][s] - vel[1][s]).norm());
    }
    CHECK_NEAR(ke[0], ke[1], 1e-12, 1e-12);
    for (int i = 0; i < nq; i++) {
      worst_ud = std::fmax(worst_ud, std::fabs(ud[0][i] - ud[1][i]) / (1 + std::fabs(ud[1][i])));
    }
    for (int ij = 0; ij < nj; ij++) {
      double df, dm;
      reaction_diff(rs[0][ij], rs[1][ij], &df, &dm);
      worst_f = std::fmax(worst_f, df);
      worst_m = std::fmax(worst_m, dm);
      for (int i = 0; i < 3 * nm; i++) {
        worst_f = std::fmax(worst_f, std::fabs(mp[0][3 * ij * nm + i] - mp[1][3 * ij * nm + i]));
      }
    }
    // the inverse run's route on the merged system at the unmerged forward udot
    dyn_inverse_def id = dyn_inverse_def_default();
    id.muscle_force_N = ap.F.data();
    id.loads = ap.L.data();
    id.nload = (int)ap.L.size();
    CHECK(dyn_inverse_dynamics_rot(m, &id, 1, q.data(), u.data(), ud[1].data(), nq, tau.data(),
                                   nullptr, inv.data(), mask.data(), &err) == DYN_OK);
    for (int i = 0; i < nq; i++) CHECK_NEAR(tau[i], 0, 1e-9 * W, 0);  // no torques were applied
    for (int ij = 0; ij < nj; ij++) {
      double df, dm;
      reaction_diff(inv[ij], rs[1][ij], &df, &dm);
      worst_inv = std::fmax(worst_inv, std::fmax(df, dm));
    }
  }
  CHECK(worst_pose <= 1e-13);
  CHECK(worst_v <= 1e-13);
  CHECK(worst_ud <= 1e-9);
  CHECK(worst_f <= 1e-10 * W);
  CHECK(worst_m <= 1e-10 * W);
  CHECK(worst_inv <= 1e-10 * W);
  // the weld's reaction is not trivial: it carries the weight of the whole model and more
  CHECK(std::sqrt(rs[1][weld].contact_force_N[0] * rs[1][weld].contact_force_N[0] +
                  rs[1][weld].contact_force_N[1] * rs[1][weld].contact_force_N[1]) > 0.1 * W);
  printf("ground welds: W = %.6g N; merged - unmerged: poses %.3g, velocities %.3g m/s, udot "
         "%.3g rel, reactions %.3g N, %.3g N m; inverse route %.3g\n",
         W, worst_pose, worst_v, worst_ud, worst_f, worst_m, worst_inv);
  dyn_model_destroy(m);
}

}  // namespace

// A model with no coordinate at all: the pelvis welded to ground off the identity (moved to
// (0.1, 0.9, 0) m and turned 30 deg about z). Inverse dynamics has no torque to give, but the
// weld's reaction is the pelvis's weight alone, by hand: on the pelvis at its origin, in ground
// axes, force -m g = (0, m g0, 0) and moment -(c x m g) with c the mass centre's offset from the
// origin in ground axes, R_z(30 deg) (-0.0707, 0, 0): moment z = c_x m g0. Within 1e-12 W.
void check_weld_only() {
  const char *text =
      "name weld_only\ngravity -Y\n"
      "beginsegment ground\nmass 0.0\nmasscenter 0 0 0\ninertia 0 0 0 0 0 0 0 0 0\nendsegment\n"
      "beginsegment pelvis\nmass 11.777\nmasscenter -0.0707 0.0 0.0\n"
      "inertia 0.1028 0 0 0 0.0871 0 0 0 0.0579\nendsegment\n"
      "beginjoint ground_pelvis\nsegments ground pelvis\norder t r3 r1 r2\n"
      "axis1 1 0 0\naxis2 0 1 0\naxis3 0 0 1\ntx constant 0.1\nty constant 0.9\n"
      "tz constant 0.0\nr1 constant 0.0\nr2 constant 0.0\nr3 constant 30.0\nendjoint\n";
  char path[] = "/tmp/ground_weld_only_XXXXXX";
  const int fd = mkstemp(path);
  CHECK(fd >= 0);
  if (fd < 0) return;
  CHECK(write(fd, text, strlen(text)) == (ssize_t)strlen(text));
  close(fd);
  dyn_error err;
  dyn_model *m = dyn_model_load(path, nullptr, &err);
  remove(path);
  CHECK(m != nullptr && dyn_model_nq(m) == 0);
  if (!m) return;
  dyn_inverse_def d = dyn_inverse_def_default();
  dyn_reaction r;
  d.reaction_joint = 0;
  d.reactions = &r;
  double none = 0;
  const dyn_status st = dyn_model_calc_inverse_dynamics(m, &d, 1, &none, &none, &none, 0, &none,
                                                        &err);
  CHECK(st == DYN_OK);
  if (st != DYN_OK) fprintf(stderr, "%s\n", err.message);
  const double g0 = 9.80665, mass = 11.777, W = mass * g0;
  // c_x of the mass centre's offset in ground axes; c_y does not enter (the weight is along y)
  const double cx = -0.0707 * std::cos(M_PI / 6);
  const double F[3] = {0, W, 0}, M[3] = {0, 0, cx * W};  // -(c x (0, -W, 0))
  for (int i = 0; st == DYN_OK && i < 3; i++) {
    CHECK_NEAR(r.contact_force_N[i], F[i], 1e-12 * W, 0);
    CHECK_NEAR(r.gravity_part_N[i], F[i], 1e-12 * W, 0);
    CHECK_NEAR(r.inertial_part_N[i], 0, 1e-12 * W, 0);
    CHECK_NEAR(r.contact_moment_Nm[i], M[i], 1e-12 * W, 0);
  }
  dyn_model_destroy(m);
}

int main() {
  check_weld_only();
  check_welds();
  return check_summary();
}
