// internal.hpp -- definitions shared by the C++ shim: the dyn_model handle (the read files plus
// the resolved model of src/model, immutable, SI) and the per-simulation Simbody system. Only
// c_api/shim/*.cpp include Simbody (STYLE L2); the model, kinematics and path geometry are C.
#ifndef DYN_SHIM_INTERNAL_HPP
#define DYN_SHIM_INTERNAL_HPP

#include <memory>
#include <vector>

#include "Simbody.h"
#include "dynsim.h"
#include "dynsim_io.h"

extern "C" {
#include "common/dyn_internal.h"
#include "model/handle.h"  // struct dyn_model: the read files and the resolved model
#include "model/model.h"
}

namespace dyn {

// A state the model cannot be evaluated at (a muscle's force or state derivative not finite,
// e.g. from an absurd initial activation): a simulation failure (DYN_ERR_STEP), not an engine
// fault
struct StateFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Test hook (tests/unit/function_based_oracle.hpp): makes the mobilizer of joint J, which has
// no coupled mobilities, in place of Simbody's Pin and the SIMM custom mobilizer; X_PF the
// joint's parent frame in parent's body (identity unless the parent is welded to ground)
using MobilizerFactory = SimTK::MobilizedBody (*)(SimTK::MobilizedBody &parent,
                                                  const SimTK::Transform &X_PF,
                                                  const SimTK::Body &body, const dyn_mmodel *mm,
                                                  const dyn_mjoint &J);

// A Simbody system built from a model: one per sim / per calc call (STYLE S3).
struct System {
  SimTK::MultibodySystem sys;
  SimTK::SimbodyMatterSubsystem matter;
  SimTK::GeneralForceSubsystem forces;
  std::unique_ptr<SimTK::Force::Gravity> gravity;  // handle (the subsystem owns the element)
  std::vector<SimTK::MobilizedBodyIndex> mobod;  // per segment: host body's mobilized body
  // segments welded to ground, part of Simbody's Ground (docs/model.md#ground-welds): flags
  // and fixed poses in ground (nseg; dyn_mmodel_ground_welds); nwelded 0: none merged
  std::vector<char> welded;
  std::vector<dyn_xform> X_weld;
  int nwelded = 0;
  mutable std::vector<double> weld_own;  // scratch (nseg x 6): their applied forces
  std::vector<SimTK::MobilizedBodyIndex> joint_mobod;  // per model joint (kinematic: invalid)
  std::vector<int> q_uindex;  // per model coordinate: its index in the State's u (and q)
  std::vector<int> joint_u0;  // per model joint: its mobilizer's first index in u (-1 none)
  // coupled mobilities (docs/model.md#coupled-coordinates): every copy as (State index, model
  // coordinate it copies)
  std::vector<std::pair<int, int>> shadow_slots;
  SimTK::State state;
  const dyn_model *m;
  const dyn_mmodel *mm;
  // one kinematics evaluation per q, shared by every path, pose and load (src/model/kin.c)
  mutable dyn_mkin kc{};
  mutable dyn_path path{};   // scratch for one muscle path
  mutable std::vector<double> qs, us, tau;  // scratch (nq): q, u read from a State; forces
  mutable std::vector<dyn_xform> body_poses;  // scratch (nseg)
  mutable std::vector<dyn_point_force> pf;    // scratch: one path's point forces
  MobilizerFactory custom = nullptr;          // nullptr: the shipped mobilizers
  // kinematics at q; st holds q realized through Position: its body poses are used, so paths
  // see the bodies exactly where the engine has them (system.cpp)
  const dyn_mkin &kin(const SimTK::State &st, const double *q) const;
  // the muscle's path at q (in `path`, valid until the next call)
  const dyn_path &eval_path(const SimTK::State &st, int im, const double *q) const {
    dyn_path_eval(mm, &kin(st, q), im, q, &path);
    return path;
  }
  explicit System(const dyn_model *model);
  ~System();
};

// Build the system: bodies, mobilizers, gravity, restraints (a force element; inverse
// dynamics passes with_restraints = false and applies them itself as mobility forces).
// Muscles are added by the caller (sims). merge_welds false (tests): a Weld body for every
// segment welded to ground too. Throws std::exception on failure.
std::unique_ptr<System> build_system(const dyn_model *m, bool with_gravity,
                                     bool with_restraints = true,
                                     MobilizerFactory custom = nullptr, bool merge_welds = true);
void finish_system(System &S);  // realizeTopology, the model order of the State (q: callers)

// model coordinates (and speeds) into and out of S.state or another State of S
void set_state_q(System &S, const double *q);
void set_state_u(System &S, const double *u);
void get_state_q(const System &S, double *q);
void get_state_u(const System &S, double *u);
// copy each coordinate's q and u into its coupled mobilities in st (an integrator's trial
// state is then on the constraint manifold; no-op without couplings)
void couple_state(const System &S, SimTK::State &st);
// generalized forces per mobility f (State u order) -> per coordinate: each coupled
// mobility's entry added to its coordinate's and zeroed (virtual work of q_copy = q)
void fold_coupled(const System &S, SimTK::Vector &f);
const double *state_q(const System &S, const SimTK::State &st);  // into S.qs
const double *state_u(const System &S, const SimTK::State &st);  // into S.us

SimTK::Transform to_transform(const dyn_xform &X);
void to_xform(const SimTK::Transform &X, dyn_xform &out);  // and back
// Pose of a segment in ground at q
SimTK::Transform segment_pose(const System &S, const SimTK::State &st, int seg, const double *q);

// Apply tension F along the evaluated path pe as point forces on host bodies, plus the
// generalized forces of points moving on their bodies, so the generalized force is F r exactly.
void apply_path_force(const System &S, const SimTK::State &st, const dyn_path &pe,
                      const double *q, double F,
                      SimTK::Vector_<SimTK::SpatialVec> &bodyForces,
                      SimTK::Vector &mobilityForces);

// joint reaction of model joint ij at the Acceleration-realized state st (reaction.cpp, its
// decomposition src/model/reaction.c); tension (nmuscle, N) Nullable = no muscle forces;
// muscle_part Nullable (nmuscle x 3)
void joint_reaction(const System &S, const SimTK::State &st, int ij, const double *q,
                    const double *tension, dyn_reaction *out, double *muscle_part,
                    const dyn_segment_load *loads = nullptr, int nload = 0);
// what dyn_joint_reaction_split takes from Simbody: rj (njoint x 6) every model joint's
// reaction from rf (nb x 6, per mobilized body, calcMobilizerReactionForces' convention; zero
// for a joint without one, which the caller fills for the ground welds:
// docs/model.md#ground-welds); a_com (nseg x 3) the mass-centre accelerations of the massive segments
// that are bodies, from the body accelerations A and angular velocities w (per body), the
// centres placed by K
void joint_reactions_of(const System &S, const double *rf, double *rj);
void com_accelerations(const System &S, const SimTK::Vector_<SimTK::SpatialVec> &A,
                       const std::vector<SimTK::Vec3> &w, const dyn_mkin &K, double *a_com);

// add gravity on every body at K (src/model/force.c: the system's gravity element's forces)
void add_gravity(const System &S, const dyn_mkin &K, SimTK::Vector_<SimTK::SpatialVec> &bodyForces);

// add an external segment load (segment frame) to the host body's spatial force
void apply_segment_load(const System &S, const SimTK::State &st, const double *q,
                        const dyn_segment_load &L,
                        SimTK::Vector_<SimTK::SpatialVec> &bodyForces);

// the inverse-dynamics operations of the model engine (inverse.cpp; dyn_model_engine,
// src/model/handle.h); inverse_make builds what inverse_open lends (throws std::exception),
// the system the model keeps from its assembly at load
void *inverse_make(const dyn_model *m);
dyn_status inverse_open(const dyn_model *m, int gravity, int reactions, void **inv,
                        dyn_error *err);
void inverse_close(void *inv);
void inverse_free(void *inv);
dyn_status inverse_frame(void *inv, const double *q, const double *u, const double *a,
                         const double *tau_r, const double *F, const dyn_segment_load *L,
                         int nload, double *tau, const dyn_mkin **K, dyn_error *err);
dyn_status inverse_reactions(void *inv, double *rf, double *a_com, dyn_error *err);

}  // namespace dyn

// exceptions -> dyn_error (the one-line reason inside an engine exception's text:
// src/common/engine.c)
#define DYN_SHIM_TRY try {
#define DYN_SHIM_CATCH(err)                                                                  \
  }                                                                                          \
  catch (const std::bad_alloc &) {                                                           \
    return dyn_error_set(err, DYN_ERR_NOMEM, nullptr, 0, "out of memory");                   \
  }                                                                                          \
  catch (const dyn::StateFailure &e) {                                                       \
    return dyn_error_set(err, DYN_ERR_STEP, nullptr, 0, "the simulation failed: %s",         \
                         e.what());                                                          \
  }                                                                                          \
  catch (const std::exception &e) {                                                          \
    char why_[512];                                                                          \
    return dyn_error_set(err, DYN_ERR_INTERNAL, nullptr, 0, "the multibody engine failed: %s", \
                         dyn_engine_reason(e.what(), why_, sizeof why_));                    \
  }                                                                                          \
  catch (...) {                                                                              \
    return dyn_error_set(err, DYN_ERR_INTERNAL, nullptr, 0, "unknown C++ exception");        \
  }

#endif
