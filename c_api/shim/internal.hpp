// internal.hpp -- definitions shared by the C++ shim: the dyn_model description (immutable,
// SI, validated), the SIMM joint chain used by the custom mobilizer, and the per-simulation
// Simbody system. Only c_api/shim/*.cpp include Simbody (STYLE L2).
#ifndef DYN_SHIM_INTERNAL_HPP
#define DYN_SHIM_INTERNAL_HPP

#include <memory>
#include <string>
#include <vector>

#include "Simbody.h"
#include "dynsim.h"
#include "dynsim_io.h"

extern "C" {
#include "common/dyn_internal.h"
}

namespace dyn {

constexpr double kDegPerRad = 57.295779513082320876798154814105;

// One DOF of a SIMM joint, resolved to SI: value = scale_out * f(q_user), q_user = q[iq] * user_per_si.
struct Dof {
  bool is_function = false;
  double value = 0;           // constant, SI
  const dyn_function *f = nullptr;
  int iq = -1;                // model coordinate driving it
  double user_per_si = 1;     // of that coordinate
  double scale_out = 1;       // pi/180 for rotations, 1 for translations
  // value and first two derivatives with respect to the SI coordinate
  void eval(const double *q, double *v, double *d1, double *d2) const;
};

// SIMM joint transform: four elementary factors (t, r1, r2, r3) in `order`, body-fixed
// (spec §3.3). Factor kinds: 0 translation (tx, ty, tz along the current axes), 1..3 rotation
// about axis_i (in the current frame).
struct JointChain {
  int order[4] = {0, 1, 2, 3};
  SimTK::Vec3 axis[3];
  Dof dof[6];  // tx ty tz r1 r2 r3

  SimTK::Transform transform(const double *q) const;
  // Spatial velocity of frame M in F (angular, linear of M origin) per unit rate of SI
  // coordinate iq, at point p_F (a point fixed in M, given in F). Used for H and moving points.
  // Fills H columns for the listed coordinates.
  void jacobian(const double *q, const int *iqs, int n, SimTK::SpatialVec *cols) const;
  // Columns of HDot (d/dt of the H columns) at q with coordinate rates qdot (full arrays).
  void hdot_columns(const double *q, const double *qdot, const int *iqs, int n,
                    SimTK::SpatialVec *cols) const;
  // Velocity of M (spatial, in F) for full-model rates qdot.
  SimTK::SpatialVec velocity(const double *q, const double *qdot) const;
  // d(point fixed in M, expressed in F)/dq_iq for a point p_M given in M coordinates.
  SimTK::Vec3 point_derivative(const double *q, int iq, const SimTK::Vec3 &p_M) const;
  bool depends_on(int iq) const;
  bool all_constant() const;
};

struct ModelQ {
  std::string name;
  int gencoord = -1;  // index in jnt.gencoords
  int joint = -1;     // model joint owning it
  bool rotational = true;
  double user_per_si = kDegPerRad;
  double range[2] = {0, 0};
  double default_value = 0;
  bool locked = false, clamped = true;
  const dyn_function *restraint = nullptr, *min_restraint = nullptr, *max_restraint = nullptr;
};

struct ModelJoint {
  int jnt_index = -1;
  std::string name;
  dyn_joint_kind kind = DYN_JOINT_CUSTOM;
  int parent = -1, child = -1;  // segments
  std::vector<int> qs;          // model coordinates owned, mobility order
  JointChain chain;
  // fast-path data for PIN: rotation axis (in F) and constant translation before it
  SimTK::Vec3 pin_axis{0, 0, 1};
  SimTK::Vec3 pin_offset{0, 0, 0};
};

struct ModelSegment {
  std::string name;
  int jnt_index = -1;
  int parent_joint = -1;  // model joint whose child it is (-1 ground)
  bool kinematic = false; // pose given by a joint with no own mobilities
  int host = -1;          // segment carrying it (itself unless kinematic)
  double mass_kg = 0;
  SimTK::Vec3 com{0, 0, 0};
  SimTK::Mat33 inertia{0};  // about COM
  double lumped_mass_kg = 0;  // kinematic children's mass lumped here (models/README.md)
};

struct PathRange { int iq; double lo_si, hi_si; };

struct PathPoint {
  int segment = -1;            // as written
  int host = -1;               // segment carrying it (kinematic -> its host)
  SimTK::Vec3 p{0, 0, 0};      // constant coordinates in `segment`
  const dyn_function *moving[3] = {nullptr, nullptr, nullptr};
  int moving_iq[3] = {-1, -1, -1};
  std::vector<PathRange> ranges;
  int line = 0;
};

struct ModelMuscle {
  std::string name;
  std::vector<PathPoint> points;
  dyn_muscle_info info{};
  const dyn_msl_muscle *src = nullptr;  // in msl
  const dyn_function *tendon = nullptr, *active = nullptr, *passive = nullptr, *fv = nullptr;
  const dyn_function *excitation = nullptr;
  int excitation_iq = -1;  // -1: time abscissa
  bool excitation_step_zero_below = true;
};

}  // namespace dyn

struct dyn_model {
  dyn_jnt_file jnt{};
  dyn_msl_file msl{};
  bool has_msl = false;
  std::vector<dyn::ModelQ> qs;
  std::vector<dyn::ModelJoint> joints;    // in build order (parents first)
  std::vector<dyn::ModelSegment> segs;    // same order as jnt.segments
  std::vector<dyn::ModelMuscle> muscles;
  SimTK::Vec3 gravity{0, -9.80665, 0};
  int ground = 0;
  bool use_function_based = false;  // test oracle: FunctionBased instead of Custom mobilizers
  std::vector<std::vector<char>> distal;  // per joint: segments distal to it (incl. its child)
};

namespace dyn {


// Positions of everything at one q, computed once and shared by all muscles of one force
// evaluation (the path code would otherwise query Simbody's cache hundreds of times).
struct KinCache {
  bool valid = false;
  std::vector<double> q;
  std::vector<SimTK::Transform> X_G;   // per segment: segment frame in ground
  std::vector<SimTK::Transform> X_GH;  // per segment: its host body frame in ground
  std::vector<SimTK::Transform> X_HS;  // per kinematic segment: segment in host (else identity)
  // per kinematic segment and coordinate j: twist of the segment relative to its host, in the
  // host frame at the host origin: d(p_host)/dq_j = w x p_host + v for a point fixed in it
  std::vector<SimTK::Vec3> kw, kv;     // (nseg x nq)
  // partial velocities of the coordinates as ground-frame twists at the ground origin: a point
  // P fixed on a body distal to coordinate j moves dP/dq_j = tw_w[j] x P + tw_v[j]
  std::vector<SimTK::Vec3> tw_w, tw_v; // (nq)
};

// A Simbody system built from a model: one per sim / per calc call (STYLE S3).
struct System {
  SimTK::MultibodySystem sys;
  SimTK::SimbodyMatterSubsystem matter;
  SimTK::GeneralForceSubsystem forces;
  std::unique_ptr<SimTK::Force::Gravity> gravity;  // handle (the subsystem owns the element)
  std::vector<SimTK::MobilizedBodyIndex> mobod;  // per segment: host body's mobilized body
  std::vector<SimTK::MobilizedBodyIndex> joint_mobod;  // per model joint: child's body (kinematic: invalid)
  std::vector<int> q_uindex;  // per model coordinate: its index in the State's u (and q)
  SimTK::State state;
  const SimTK::State *view = nullptr;  // state being realized by an integrator, if not `state`
  const SimTK::State &cur() const { return view ? *view : state; }
  mutable KinCache kc;
  // the kinematics cache for q at the current (Position-realized) state
  const KinCache &kin(const double *q) const;
  const dyn_model *m;
  explicit System(const dyn_model *model);
};

// Build the system: bodies, mobilizers, gravity, restraints (a force element; inverse
// dynamics passes with_restraints = false and applies them itself as mobility forces). Muscles are added by the caller
// (sims) when needed. Throws std::exception on failure.
std::unique_ptr<System> build_system(const dyn_model *m, bool with_gravity,
                                     bool with_restraints = true);
void finish_system(System &S);  // realizeTopology + default state

// set all model coordinates (and speeds) into S.state; realize as needed afterwards.
void set_state_q(System &S, const double *q);
void set_state_u(System &S, const double *u);
void get_state_q(const System &S, double *q);
void get_state_u(const System &S, double *u);

// Pose of a segment (host transform composed with the kinematic joint) in ground; needs Position.
SimTK::Transform segment_pose(const System &S, int seg, const double *q);

// Muscle path evaluation at the current (Position-realized) state, q = model coordinates.
struct PathEval {
  std::vector<SimTK::Vec3> pts_G;     // active points in ground
  std::vector<int> host;              // their host segments
  std::vector<SimTK::Vec3> pts_host;  // in host frame
  std::vector<int> index;             // index into muscle.points
  std::vector<SimTK::Vec3> dlocal;    // (npts x nq) motion of each point relative to its host
                                      // body per unit dq_j, in ground (moving points, patella)
  double length = 0;
};

void eval_path(const System &S, const ModelMuscle &mm, const double *q, PathEval &pe);
// moment arms r = -dL/dq (nq), needs Position stage
void path_moment_arms(const System &S, const ModelMuscle &mm, const double *q, const PathEval &pe,
                      double *r);
// Apply tension F along the path as point forces on host bodies, plus the mobility-force
// correction for moving/kinematic points so the generalized force equals F*r exactly.
void apply_path_force(const System &S, const ModelMuscle &mm, const double *q, const PathEval &pe,
                      double F, SimTK::Vector_<SimTK::SpatialVec> &bodyForces,
                      SimTK::Vector &mobilityForces);

// joint reaction of model joint ij at the Acceleration-realized state (reaction.cpp);
// tension (nmuscle, N) Nullable = no muscle forces; muscle_part Nullable (nmuscle x 3)
void joint_reaction(const System &S, int ij, const double *q, const double *tension,
                    dyn_reaction *out, double *muscle_part, const dyn_segment_load *loads = nullptr,
                    int nload = 0);
std::vector<char> distal_segments(const dyn_model *m, int ij);

// add an external segment load (segment frame) to the host body's spatial force; needs Position
void apply_segment_load(const System &S, const double *q, const dyn_segment_load &L,
                        SimTK::Vector_<SimTK::SpatialVec> &bodyForces);

// restraint generalized forces (nq) at q, u
void restraint_forces(const dyn_model *m, const double *q, double *tau);

// exceptions -> dyn_error
dyn_status fail(dyn_error *err, dyn_status code, const char *fmt, ...);

}  // namespace dyn

#define DYN_SHIM_TRY try {
#define DYN_SHIM_CATCH(err)                                                                  \
  }                                                                                          \
  catch (const std::bad_alloc &) {                                                           \
    return dyn::fail(err, DYN_ERR_NOMEM, "out of memory");                                   \
  }                                                                                          \
  catch (const std::exception &e) {                                                          \
    return dyn::fail(err, DYN_ERR_INTERNAL, "Simbody: %s", e.what());                        \
  }                                                                                          \
  catch (...) {                                                                              \
    return dyn::fail(err, DYN_ERR_INTERNAL, "unknown C++ exception");                        \
  }

#endif
