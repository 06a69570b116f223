// sim.cpp -- the engine half of a dyn_sim: one Simbody system per simulation with one force
// element for the muscles (states a and lm as Simbody z variables) and the torque and load
// callbacks, and Simbody's integrators RK-Merson and CPodes. The ODE, its Jacobian and the
// CVODE driving are plain C (src/sim/ode.c) over the engine operations below (kOps); creation,
// the initial state and the calls are src/sim/api.c, the rest of the sim src/sim/core.c.
#include <cmath>

#include "internal.hpp"

extern "C" {
#include "sim/ode.h"
}

using namespace SimTK;

// The Simbody half of a dyn_sim (src/sim/ode.h holds the handle and its C half): the system,
// the muscles' z and cache indices, Simbody's integrators, the operations' scratch.
struct dyn_sim_engine {
  explicit dyn_sim_engine(dyn_sim *h) : c(h->c) {}
  dyn_simcore &c;  // def, muscles, inputs, warnings, error (src/sim/core.c)
  std::unique_ptr<dyn::System> S;
  ZIndex z0;                 // the muscles' (a, lm) pairs in the force subsystem's z, from here
  CacheEntryIndex cacheix;   // the muscles' dyn_muscle_eval (nmuscle)
  std::unique_ptr<Integrator> integ;
  // no constraints and qdot = u for every mobilizer: op_set_y realizes only the matter's
  // position and velocity kinematics, which is all the fast rhs's operators read
  bool kinematics_only = false;
  long rhs_extra = 0;  // Simbody integrators: realizations of the integrators replaced so far
  SimTK::Vector mob, res, udot, g, x;    // scratch (nu): the engine operations' in- and outputs
  SimTK::Vector_<SimTK::SpatialVec> bodies;  // scratch (nbody): applied body forces
  std::vector<double> r;                 // scratch (nq + 1): one muscle's moment arms
  int za(int im) const { return z0 + 2 * im; }  // muscle im's a in that z (lm follows)
};
using Engine = dyn_sim_engine;

namespace {

struct CallbackFailure : std::runtime_error {
  CallbackFailure() : std::runtime_error("user callback returned non-zero") {}
};

using Evals = Value<std::vector<dyn_muscle_eval>>;

// The muscles and the torque and load callbacks as one Simbody force element (Simbody's
// integrators, and every realization of the Acceleration stage: udot, reactions). Each
// tension acts as point forces on the host bodies, so Simbody's mobilizer reactions are the
// bone-on-bone loads (reaction.cpp); then the torques and the loads, in the CVODE rhs's order.
class ModelForce : public Force::Custom::Implementation {
 public:
  explicit ModelForce(Engine *s) : s_(s) {}
  void realizeTopology(State &st) const override {
    const int n = s_->c.nmuscle;
    if (n == 0) return;
    // every a and lm is set at creation (src/sim/api.c: the def's a0, the muscle equilibrium)
    s_->z0 = s_->S->forces.allocateZ(st, Vector(2 * n, 0.0));
    s_->cacheix = s_->S->forces.allocateCacheEntry(
        st, Stage::Dynamics, new Evals(std::vector<dyn_muscle_eval>((size_t)n)));
  }
  void calcForce(const State &st, Vector_<SpatialVec> &bodyForces, Vector_<Vec3> &,
                 Vector &mobilityForces) const override {
    const dyn::System &S = *s_->S;
    const double *q = dyn::state_q(S, st), *u = dyn::state_u(S, st);
    const Vector &z = S.forces.getZ(st);
    for (int im = 0; im < s_->c.nmuscle; im++) {
      dyn_muscle_eval &c = Evals::updDowncast(S.forces.updCacheEntry(st, s_->cacheix)).upd()[im];
      const dyn_status rc = dyn_sim_muscle_eval(&s_->c, &S.kin(st, q), &S.path, s_->r.data(), im,
                                                st.getTime(), q, u, z[s_->za(im)],
                                                z[s_->za(im) + 1], &c);
      if (rc == DYN_ERR_CALLBACK) throw CallbackFailure();
      if (rc != DYN_OK) {
        throw dyn::StateFailure(std::string("muscle ") + S.mm->muscle[im].name +
                                ": non-finite force or state derivative");
      }
      dyn::apply_path_force(S, st, S.path, q, c.F, bodyForces, mobilityForces);
    }
    if (s_->c.def.torque) {
      if (dyn_simcore_torques(&s_->c, st.getTime(), q, u, S.tau.data())) throw CallbackFailure();
      for (int i = 0; i < S.mm->nq; i++) mobilityForces[S.q_uindex[i]] += S.tau[i];
    }
    if (s_->c.def.load && s_->c.def.nload > 0) {
      if (dyn_simcore_loads(&s_->c, st.getTime()) != DYN_OK) throw CallbackFailure();
      for (int l = 0; l < s_->c.def.nload; l++) {
        dyn::apply_segment_load(S, st, q, s_->c.loads[l], bodyForces);
      }
    }
  }
  void realizeAcceleration(const State &st) const override {
    if (s_->c.nmuscle == 0) return;
    Vector &zdot = s_->S->forces.updZDot(st);
    // the muscles' outputs at calcForce's evaluation (the cache entry)
    const std::vector<dyn_muscle_eval> &ev = Evals::downcast(
        s_->S->forces.getCacheEntry(st, s_->cacheix)).get();
    for (int im = 0; im < s_->c.nmuscle; im++) {
      const dyn_muscle_eval &c = ev[im];
      zdot[s_->za(im)] = c.adot;
      zdot[s_->za(im) + 1] = c.lmdot;
    }
  }
  Real calcPotentialEnergy(const State &) const override { return 0; }

 private:
  Engine *s_;
};

// ---- the engine operations of src/sim/ode.c (dyn_sim_ops) --------------------------------

// f() with every exception turned into a return value (ode.h): -1 for a failed user callback,
// 2 for a state the model cannot be evaluated at (dyn::StateFailure), 1 for anything else, its
// one-line reason into why (Nullable)
template <class F>
int guarded(char *why, size_t n, F f) {
  try {
    f();
    return 0;
  } catch (const std::exception &e) {
    if (why) dyn_engine_reason(e.what(), why, n);
    if (dynamic_cast<const CallbackFailure *>(&e)) return -1;
    return dynamic_cast<const dyn::StateFailure *>(&e) ? 2 : 1;
  } catch (...) {
    if (why) snprintf(why, n, "unknown C++ exception");
    return 1;
  }
}

// copy y into v (n) only where it differs, so an unchanged part keeps its stage realized
template <class Upd>
void put_changed(const Vector &v, const double *y, Upd upd) {
  int k = 0;
  while (k < v.size() && v[k] == y[k]) k++;
  if (k == v.size()) return;
  Vector &w = upd();
  for (int i = 0; i < w.size(); i++) w[i] = y[i];
}

// Write y's q, u and z into the State only where they changed (a change of u alone, the
// Jacobian's u columns, keeps the position kinematics realized); then realize through
// Velocity, or (kinematics_only) only the matter's position and velocity kinematics: the
// body poses and velocities, H and the velocity-dependent terms that the residual, M^-1 and
// the paths read, without the stage machinery of every subsystem (docs/model.md#integrators).
int op_set_y(void *ctx, const double *y, double *q, double *u) {
  Engine *s = (Engine *)ctx;
  dyn::System &S = *s->S;
  return guarded(nullptr, 0, [&] {
    State &st = S.state;
    const int nQ = st.getNQ(), nU = st.getNU();
    put_changed(st.getQ(), y, [&]() -> Vector & { return st.updQ(); });
    put_changed(st.getU(), y + nQ, [&]() -> Vector & { return st.updU(); });
    put_changed(st.getZ(), y + nQ + nU, [&]() -> Vector & { return st.updZ(); });
    if (s->kinematics_only) {
      if (st.getSystemStage() < Stage::Instance) S.sys.realize(st, Stage::Instance);
      S.matter.realizePositionKinematics(st);
      S.matter.realizeVelocityKinematics(st);
    } else {
      dyn::couple_state(S, st);  // coupled mobilities on the constraint manifold
      S.sys.realize(st, Stage::Velocity);
    }
    dyn::get_state_q(S, q);
    dyn::get_state_u(S, u);
  });
}

void op_get_y(void *ctx, double *t, double *y) {
  const State &st = ((Engine *)ctx)->S->state;
  *t = st.getTime();
  const Vector &Y = st.getY();
  for (int i = 0; i < Y.size(); i++) y[i] = Y[i];
}

void op_put_y(void *ctx, double t, const double *y) {
  State &st = ((Engine *)ctx)->S->state;
  st.setTime(t);
  Vector &Y = st.updY();
  for (int i = 0; i < Y.size(); i++) Y[i] = y[i];
}

double op_get_qu(void *ctx, double *q, double *u) {
  const dyn::System &S = *((Engine *)ctx)->S;
  if (q) dyn::get_state_q(S, q);
  if (u) dyn::get_state_u(S, u);
  return S.state.getTime();
}

const dyn_mkin *op_kin(void *ctx, const double *q) {
  const dyn::System &S = *((Engine *)ctx)->S;
  const dyn_mkin *K = nullptr;
  guarded(nullptr, 0, [&] { K = &S.kin(S.state, q); });
  return K;
}

const dyn_mkin *op_pose(void *ctx, double *q, char *why, size_t n) {
  dyn::System &S = *((Engine *)ctx)->S;
  const dyn_mkin *K = nullptr;
  guarded(why, n, [&] {
    S.sys.realize(S.state, Stage::Position);
    dyn::get_state_q(S, q);
    K = &S.kin(S.state, q);
  });
  return K;
}

// udot = M^-1 (f_applied - c(q, u)) from Simbody's residual and M^-1 operators
// (docs/model.md#integrators): mob as mobility forces, gravity (src/model/force.c, as the
// system's gravity element applies it) and the loads as body forces
int op_accel(void *ctx, const double *q, const double *mob, const dyn_segment_load *loads,
             int nload, double *ydot) {
  Engine *s = (Engine *)ctx;
  return guarded(nullptr, 0, [&] {
    const dyn::System &S = *s->S;
    const State &st = S.state;
    const int nQ = st.getNQ(), nU = st.getNU();
    s->mob.resize(nU);
    for (int i = 0; i < nU; i++) s->mob[i] = mob[i];
    s->bodies.resize(S.matter.getNumBodies());
    s->bodies = SpatialVec(Vec3(0), Vec3(0));
    if (S.gravity) dyn::add_gravity(S, S.kin(st, q), s->bodies);
    for (int l = 0; l < nload; l++) dyn::apply_segment_load(S, st, q, loads[l], s->bodies);
    s->udot.resize(nU);
    s->udot = 0;
    S.matter.calcResidualForceIgnoringConstraints(st, s->mob, s->bodies, s->udot, s->res);
    s->res *= -1;  // f_applied - c(q, u)
    S.matter.multiplyByMInv(st, s->res, s->udot);
    // qdot = u (kinematics_only), else the Velocity stage's qdot
    const Vector &qdot = s->kinematics_only ? st.getU() : st.getQDot();
    for (int i = 0; i < nQ; i++) ydot[i] = qdot[i];
    for (int i = 0; i < nU; i++) ydot[nQ + i] = s->udot[i];
  });
}

int op_minv(void *ctx, const double *g, double *x) {
  Engine *s = (Engine *)ctx;
  return guarded(nullptr, 0, [&] {
    const int nU = s->S->state.getNU();
    s->g.resize(nU);
    s->x.resize(nU);
    for (int i = 0; i < nU; i++) s->g[i] = g[i];
    s->S->matter.multiplyByMInv(s->S->state, s->g, s->x);
    for (int i = 0; i < nU; i++) x[i] = s->x[i];
  });
}

// the whole ydot through the force elements (a system with constraints)
int op_full_rhs(void *ctx, double t, const double *y, double *ydot) {
  dyn::System &S = *((Engine *)ctx)->S;
  return guarded(nullptr, 0, [&] {
    op_put_y(ctx, t, y);
    dyn::couple_state(S, S.state);  // coupled mobilities on the constraint manifold
    S.sys.realize(S.state, Stage::Acceleration);
    const Vector &YD = S.state.getYDot();
    for (int i = 0; i < YD.size(); i++) ydot[i] = YD[i];
  });
}

// (re)start RK-Merson or CPodes from S->state, at most max_steps internal steps per advance
int op_simbody_start(void *ctx, int max_steps, char *why, size_t n) {
  Engine *s = (Engine *)ctx;
  return guarded(why, n, [&] {
    dyn::System &S = *s->S;
    // the initial state's forces first: a state the model cannot be evaluated at then fails
    // here as itself, not wrapped in Simbody's integrator-initialisation message
    S.sys.realize(S.state, Stage::Acceleration);
    if (s->integ) s->rhs_extra += s->integ->getNumRealizations();  // counts survive restarts
    s->integ.reset();
    if (s->c.def.integrator == DYN_INTEGRATOR_RK_MERSON) {
      s->integ = std::make_unique<RungeKuttaMersonIntegrator>(S.sys);
    } else {
      s->integ = std::make_unique<CPodesIntegrator>(S.sys, CPodes::BDF, CPodes::Newton);
    }
    s->integ->setAccuracy(s->c.def.accuracy);
    s->integ->setInternalStepLimit(max_steps);
    if (s->c.def.max_step_s > 0) s->integ->setMaximumStepSize(s->c.def.max_step_s);
    s->integ->initialize(S.state);
  });
}

// Simbody integrators: toward te, never past `limit` (>= te); the state where they stopped
// into S->state; 3 at the internal step limit, 4 at the end of the simulation (ode.h)
int op_simbody_advance(void *ctx, double te, double limit, char *why, size_t n) {
  Engine *s = (Engine *)ctx;
  int stop = 0;
  const int rc = guarded(why, n, [&] {
    Integrator::SuccessfulStepStatus st = Integrator::InvalidSuccessfulStepStatus;
    while (s->integ->getTime() < te && st != Integrator::ReachedReportTime &&
           st != Integrator::ReachedScheduledEvent) {
      st = s->integ->stepTo(te, limit);
      if (st == Integrator::ReachedStepLimit || st == Integrator::EndOfSimulation) break;
    }
    stop = st == Integrator::ReachedStepLimit ? 3 : st == Integrator::EndOfSimulation ? 4 : 0;
    s->S->state = s->integ->getState();
  });
  return rc != 0 ? rc : stop;
}

// realizations ~ rhs evaluations, summed over the integrators replaced at restarts
long op_simbody_rhs(void *ctx) {
  const Engine *s = (Engine *)ctx;
  return s->rhs_extra + (s->integ ? s->integ->getNumRealizations() : 0);
}

dyn_status op_udot(void *ctx, double *udot, dyn_error *err) {
  DYN_SHIM_TRY
  const dyn::System &S = *((Engine *)ctx)->S;
  S.sys.realize(S.state, Stage::Acceleration);
  const Vector &ud = S.state.getUDot();
  for (int i = 0; i < S.mm->nq; i++) udot[i] = ud[S.q_uindex[i]];
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_status op_reaction(void *ctx, int ij, const double *q, const double *F,
                       const dyn_segment_load *L, int nload, dyn_reaction *out,
                       double *muscle_part, dyn_error *err) {
  DYN_SHIM_TRY
  const dyn::System &S = *((Engine *)ctx)->S;
  S.sys.realize(S.state, Stage::Acceleration);
  dyn::joint_reaction(S, S.state, ij, q, F, out, muscle_part, L, nload);
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

const dyn_sim_ops kOps = {op_set_y, op_get_y, op_put_y, op_get_qu, op_pose, op_kin, op_accel,
                          op_minv, op_full_rhs, op_simbody_start, op_simbody_advance,
                          op_simbody_rhs, op_udot, op_reaction};

// The Simbody half of h (dyn_sim_engine_table, ode.h): the system with the force element of
// the muscles and callbacks, and the ODE over it
dyn_status engine_open(dyn_sim *h, dyn_error *err) {
  DYN_SHIM_TRY
  Engine *s = h->eng = new Engine(h);
  s->S = dyn::build_system(h->c.m, true);
  s->r.assign(h->c.m->mm.nq + 1, 0.0);
  Force::Custom(s->S->forces, new ModelForce(s));  // with none of its inputs it adds nothing
  dyn::finish_system(*s->S);
  const State &st = s->S->state;
  std::vector<int> first(s->c.nmuscle);  // the y index of each muscle's a
  const int zy = st.getZStart() + s->S->forces.getZStart(st);
  for (int im = 0; im < s->c.nmuscle; im++) first[im] = zy + s->za(im);
  const bool fast = s->S->matter.getNumConstraints() == 0;  // M^-1 alone ignores constraints
  // every mobilizer of a sim's system (Weld, Pin, the SIMM custom mobilizer) has qdot = u
  s->kinematics_only = fast && st.getNQ() == st.getNU();
  if (dyn_simode_init(&h->o, &h->c, &kOps, s, st.getNY(), st.getNQ(), st.getNU(),
                      s->S->q_uindex.data(), first.data(), fast, &s->S->path) != DYN_OK) {
    return dyn_error_set(err, DYN_ERR_NOMEM, nullptr, 0, "out of memory");
  }
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

void engine_close(dyn_sim_engine *e) { delete e; }

const dyn_sim_engine_table kEngine = {engine_open, engine_close};

}  // namespace

extern "C" dyn_sim *dyn_sim_create(const dyn_model *m, const dyn_sim_def *def, dyn_error *err) {
  return dyn_sim_create_with(&kEngine, m, def, err);
}
