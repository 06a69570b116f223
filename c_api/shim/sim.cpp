// sim.cpp -- dyn_sim: one Simbody system per simulation with a muscle force element per muscle
// (states a and lm as Simbody z variables) and one for the torque and load callbacks, and three
// integrators (CVODE in its own library, Simbody's RK-Merson and CPodes). Everything that needs
// no Simbody -- def checks, muscle parameters, excitations, the inputs' discontinuities, the
// muscle part of the ODE and its Jacobian, warnings -- is src/sim/core.c (the dyn_simcore c).
#include <cmath>
#include <cstring>

#include "cvode_driver.h"
#include "internal.hpp"

extern "C" {
#include "sim/sim.h"
}

using namespace SimTK;

namespace {

struct CallbackFailure : std::runtime_error {
  CallbackFailure() : std::runtime_error("user callback returned non-zero") {}
};

}  // namespace

struct dyn_sim {
  dyn_simcore c{};                 // def, muscles, inputs, warnings, error (src/sim/core.c)
  dyn_sim_def &def = c.def;
  dyn_error &err = c.err;
  std::unique_ptr<dyn::System> S;
  std::vector<ZIndex> zix;                  // per muscle: first of (a, lm)
  std::vector<CacheEntryIndex> cacheix;     // per muscle: its dyn_muscle_eval
  std::unique_ptr<Integrator> integ;
  std::unique_ptr<TimeStepper> ts;
  dyn_cv *cv = nullptr;
  std::vector<double> y, atol;
  long rhs_extra = 0;  // Simbody integrators: realizations of the integrators replaced so far
  // CVODE right-hand side through Simbody's operators (fast_rhs); false when the matter has
  // constraints, which M^-1 alone ignores
  bool fast = true;
  SimTK::Vector mob, res, udot;          // scratch (nu): applied mobility forces, residual, udot
  SimTK::Vector_<SimTK::SpatialVec> bodies;  // scratch (nbody): applied body forces
  std::vector<double> r;                 // scratch (nq): one muscle's moment arms
  dyn_marms arms{};                      // each muscle's length and moment arms at its q
  ~dyn_sim() {
    dyn_marms_free(&arms);
    dyn_cv_destroy(cv);
    dyn_simcore_free(&c);
  }
};

#define sim_fail(s, ...) dyn_simcore_fail(&(s)->c, __VA_ARGS__)

namespace {

dyn_status start_integrator(dyn_sim *s);

// the y index of the first muscle state
int z_start(const dyn_sim *s) {
  const State &st = s->S->state;
  return st.getZStart() + s->S->forces.getZStart(st);
}

// Muscle im's path length at q, its moment arms into r (nq): kept per muscle while q over its
// coordinates is unchanged (dyn_marms, src/model/path.c), else from its path
double muscle_arms(dyn_sim *s, const State &st, int im, const double *q, double *r) {
  const dyn::System &S = *s->S;
  double L;
  const double *kept = dyn_marms_get(&s->arms, S.mm, im, q, &L);
  if (kept) {
    std::memcpy(r, kept, sizeof(double) * S.mm->nq);
    return L;
  }
  const dyn_path &pe = S.eval_path(st, im, q);
  dyn_path_moment_arms(S.mm, &S.kin(st, q), &pe, r);
  dyn_marms_put(&s->arms, S.mm, im, q, pe.length, r);
  return pe.length;
}

// Muscle im's model at time t, (q, u), moment arms r, path length L and states (a, lm): its
// outputs into c (src/sim/core.c)
void muscle_model(dyn_sim *s, int im, double t, const double *q, const double *u, const double *r,
                  double L, double a, double lm, dyn_muscle_eval &c) {
  const dyn::System &S = *s->S;
  const dyn_status rc = dyn_simcore_muscle(&s->c, im, t, q, u, r, L, a, lm, &c);
  if (rc == DYN_ERR_CALLBACK) throw CallbackFailure();
  if (rc != DYN_OK) {
    throw std::runtime_error(std::string("muscle ") + S.mm->muscle[im].name +
                             ": non-finite force or state derivative");
  }
}

// Muscle im at time t, (q, u) (model coordinates) and states (a, lm): its path, moment arms
// into r (nq), and the muscle model's outputs into c (src/sim/core.c); returns the path.
const dyn_path &muscle_eval(dyn_sim *s, const State &st, int im, double t, const double *q,
                            const double *u, double a, double lm, double *r, dyn_muscle_eval &c) {
  const dyn::System &S = *s->S;
  const dyn_path &pe = S.eval_path(st, im, q);
  dyn_path_moment_arms(S.mm, &S.kin(st, q), &pe, r);
  muscle_model(s, im, t, q, u, r, pe.length, a, lm, c);
  return pe;
}

// the callbacks' generalized forces at (t, q, u), added to mob, and segment loads at t, added
// to the bodies' spatial forces
void add_torques(dyn_sim *s, double t, const double *q, const double *u, Vector &mob) {
  const dyn::System &S = *s->S;
  if (dyn_simcore_torques(&s->c, t, q, u, S.tau.data()) != DYN_OK) throw CallbackFailure();
  for (int i = 0; i < S.mm->nq; i++) mob[S.q_uindex[i]] += S.tau[i];
}
void add_loads(dyn_sim *s, const State &st, double t, const double *q,
               Vector_<SpatialVec> &bodies) {
  if (dyn_simcore_loads(&s->c, t) != DYN_OK) throw CallbackFailure();
  for (int l = 0; l < s->def.nload; l++) dyn::apply_segment_load(*s->S, st, q, s->c.loads[l], bodies);
}

// A muscle as a Simbody force element (Simbody's integrators, and every realization of the
// Acceleration stage: queries, reactions): its tension as point forces on the host bodies, so
// Simbody's mobilizer reactions are the bone-on-bone loads (reaction.cpp).
class MuscleForce : public Force::Custom::Implementation {
 public:
  MuscleForce(dyn_sim *s, int im) : s_(s), im_(im) {}
  void realizeTopology(State &st) const override {
    Vector z0(2);
    z0[0] = 0;
    z0[1] = s_->c.params[im_].L0_m;
    s_->zix[im_] = s_->S->forces.allocateZ(st, z0);
    s_->cacheix[im_] =
        s_->S->forces.allocateCacheEntry(st, Stage::Dynamics, new Value<dyn_muscle_eval>());
  }
  void calcForce(const State &st, Vector_<SpatialVec> &bodyForces, Vector_<Vec3> &,
                 Vector &mobilityForces) const override {
    const dyn::System &S = *s_->S;
    const double *q = dyn::state_q(S, st), *u = dyn::state_u(S, st);
    const Vector &z = S.forces.getZ(st);
    dyn_muscle_eval &c =
        Value<dyn_muscle_eval>::updDowncast(S.forces.updCacheEntry(st, s_->cacheix[im_]));
    s_->r.resize(S.mm->nq + 1);
    const dyn_path &pe = muscle_eval(s_, st, im_, st.getTime(), q, u, z[s_->zix[im_]],
                                     z[s_->zix[im_] + 1], s_->r.data(), c);
    dyn::apply_path_force(S, st, pe, q, c.F, bodyForces, mobilityForces);
  }
  void realizeAcceleration(const State &st) const override {
    const dyn_muscle_eval &c =
        Value<dyn_muscle_eval>::downcast(s_->S->forces.getCacheEntry(st, s_->cacheix[im_]));
    Vector &zdot = s_->S->forces.updZDot(st);
    zdot[s_->zix[im_]] = c.adot;
    zdot[s_->zix[im_] + 1] = c.lmdot;
  }
  Real calcPotentialEnergy(const State &) const override { return 0; }

 private:
  dyn_sim *s_;
  int im_;
};

// the torque and load callbacks as one force element (torques first, as the CVODE rhs)
class InputForce : public Force::Custom::Implementation {
 public:
  explicit InputForce(dyn_sim *s) : s_(s) {}
  void calcForce(const State &st, Vector_<SpatialVec> &bodyForces, Vector_<Vec3> &,
                 Vector &mobilityForces) const override {
    const dyn::System &S = *s_->S;
    const double *q = dyn::state_q(S, st);
    if (s_->def.torque) add_torques(s_, st.getTime(), q, dyn::state_u(S, st), mobilityForces);
    if (s_->def.load && s_->def.nload > 0) add_loads(s_, st, st.getTime(), q, bodyForces);
  }
  Real calcPotentialEnergy(const State &) const override { return 0; }

 private:
  dyn_sim *s_;
};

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
// Jacobian's u columns, keeps the Position stage realized); then realize through Velocity.
void set_y_through_velocity(dyn::System &S, const double *y) {
  State &st = S.state;
  const int nQ = st.getNQ(), nU = st.getNU();
  put_changed(st.getQ(), y, [&]() -> Vector & { return st.updQ(); });
  put_changed(st.getU(), y + nQ, [&]() -> Vector & { return st.updU(); });
  put_changed(st.getZ(), y + nQ + nU, [&]() -> Vector & { return st.updZ(); });
  dyn::couple_state(S, st);  // coupled mobilities on the constraint manifold (no-op without)
  S.sys.realize(st, Stage::Velocity);
}

// The ODE's right-hand side through Simbody's operators on a state realized only through
// Velocity (docs/model.md#integrators): muscles, restraints and the torque callback as mobility
// forces (a muscle's is F r, by virtual work), gravity and loads as body forces, then
// udot = M^-1 (f_applied - c(q, u)) from Simbody's residual and M^-1 operators; each muscle's
// (adot, lmdot) straight from the muscle model. No force element runs.
void fast_rhs(dyn_sim *s, double t, const double *y, double *ydot) {
  dyn::System &S = *s->S;
  set_y_through_velocity(S, y);
  const State &st = S.state;
  const int nQ = st.getNQ(), nU = st.getNU(), nZ = st.getNZ(), nq = S.mm->nq;
  const double *q = dyn::state_q(S, st), *u = dyn::state_u(S, st);
  s->mob.resize(nU);
  s->mob = 0;
  const SpatialVec zero(Vec3(0), Vec3(0));
  s->bodies = S.gravity ? S.gravity->getBodyForces(st)
                        : Vector_<SpatialVec>(S.matter.getNumBodies(), zero);
  for (int i = nQ + nU; i < nQ + nU + nZ; i++) ydot[i] = 0;
  s->r.resize(nq + 1);
  const int zy = z_start(s);
  dyn_muscle_eval c;
  for (size_t im = 0; im < s->zix.size(); im++) {
    const int ia = zy + s->zix[im];
    const double L = muscle_arms(s, st, (int)im, q, s->r.data());
    muscle_model(s, (int)im, t, q, u, s->r.data(), L, y[ia], y[ia + 1], c);
    const dyn_mmuscle &M = S.mm->muscle[im];
    for (int k = 0; k < (M.coord ? M.ncoord : nq); k++) {  // r is exactly 0 off its coordinates
      const int j = M.coord ? M.coord[k] : k;
      s->mob[S.q_uindex[j]] += c.F * s->r[j];
    }
    ydot[ia] = c.adot;
    ydot[ia + 1] = c.lmdot;
  }
  dyn_mmodel_restraints(S.mm, q, S.tau.data());
  for (int j = 0; j < nq; j++) s->mob[S.q_uindex[j]] += S.tau[j];
  if (s->def.torque) add_torques(s, t, q, u, s->mob);
  if (s->def.load && s->def.nload > 0) add_loads(s, st, t, q, s->bodies);
  s->udot.resize(nU);
  s->udot = 0;
  S.matter.calcResidualForceIgnoringConstraints(st, s->mob, s->bodies, s->udot, s->res);
  s->res *= -1;  // f_applied - c(q, u)
  S.matter.multiplyByMInv(st, s->res, s->udot);
  const Vector &qdot = st.getQDot();
  for (int i = 0; i < nQ; i++) ydot[i] = qdot[i];
  for (int i = 0; i < nU; i++) ydot[nQ + i] = s->udot[i];
}

int cvode_rhs(double t, const double *y, double *ydot, void *ud) {
  dyn_sim *s = (dyn_sim *)ud;
  State &st = s->S->state;
  try {
    if (s->fast) {
      fast_rhs(s, t, y, ydot);
    } else {
      st.setTime(t);
      Vector &Y = st.updY();
      for (int i = 0; i < Y.size(); i++) Y[i] = y[i];
      dyn::couple_state(*s->S, st);  // coupled mobilities on the constraint manifold
      s->S->sys.realize(st, Stage::Acceleration);
      const Vector &YD = st.getYDot();
      for (int i = 0; i < YD.size(); i++) ydot[i] = YD[i];
    }
    for (int i = 0; i < st.getNY(); i++) {
      if (!std::isfinite(ydot[i])) return 1;  // recoverable: CVODE cuts the step
    }
    return 0;
  } catch (const CallbackFailure &) {
    return -1;
  } catch (...) {
    return 1;  // trial Newton states can be wild (docs/model.md#integrators)
  }
}

// Jacobian columns of muscle i's (a, lm): only muscle i's own derivatives and the
// accelerations depend on them; d(udot)/dz_i = M^-1 r_i dF_i/dz_i because muscle i enters the
// equations of motion only as the generalized force F_i r_i (r_i = moment arms, a function of
// q), and d(adot, lmdot, F)/dz_i are difference quotients of the muscle model alone
// (dyn_simcore_muscle_jacobian).
void jac_muscle_columns(dyn_sim *s, double t, const double *y, double *J, int n) {
  dyn::System &S = *s->S;
  State &st = S.state;
  set_y_through_velocity(S, y);
  const double *q = dyn::state_q(S, st), *u = dyn::state_u(S, st);
  const double *e = dyn_simcore_excitations(&s->c, t, q);
  if (!e) throw CallbackFailure();
  const int nqY = st.getNQ(), nuY = st.getNU(), nq = S.mm->nq, zy = z_start(s);
  Vector g(nuY), x(nuY);
  s->r.resize(nq + 1);
  for (size_t im = 0; im < s->zix.size(); im++) {
    const double L = muscle_arms(s, st, (int)im, q, s->r.data());
    const int ia = zy + s->zix[im];
    double dz[6];
    dyn_simcore_muscle_jacobian(&s->c, (int)im, e[im], s->r.data(), u, L, y[ia], y[ia + 1], dz);
    g = 0;
    const dyn_mmuscle &M = S.mm->muscle[im];
    for (int k = 0; k < (M.coord ? M.ncoord : nq); k++) {  // r is exactly 0 off its coordinates
      const int j = M.coord ? M.coord[k] : k;
      g[S.q_uindex[j]] = s->r[j];
    }
    S.matter.multiplyByMInv(st, g, x);  // d(udot)/dF_i
    for (int col = 0; col < 2; col++) {
      double *Jc = J + (size_t)(ia + col) * n;
      Jc[ia] = dz[3 * col];
      Jc[ia + 1] = dz[3 * col + 1];
      for (int j = 0; j < nuY; j++) Jc[nqY + j] = x[j] * dz[3 * col + 2];
    }
  }
}

// Jacobian of the sim's ODE, exploiting its structure (CVODE otherwise spends n = 2 nq +
// 2 nmuscle right-hand sides per Jacobian on difference quotients): columns of q and u are
// forward differences of the full right-hand side (2 nq evaluations); the muscle columns above.
int cvode_jac(double t, const double *y, const double *fy, double *J, void *ud) {
  dyn_sim *s = (dyn_sim *)ud;
  const int n = (int)s->y.size(), nqu = s->S->state.getNQ() + s->S->state.getNU();
  for (int k = 0; k < n * n; k++) J[k] = 0;
  const int rc = dyn_sim_fd_columns(cvode_rhs, s, t, y, fy, n, nqu, J);
  if (rc != 0) return rc;
  try {
    jac_muscle_columns(s, t, y, J, n);
    return 0;
  } catch (...) {
    return 1;
  }
}

// From this many states on (q, u and muscle states), CVODE solves its Newton systems with the
// sparse direct solver (KLU) on the Jacobian's pattern (dyn_sim_jacobian_pattern): a muscle's
// states enter only its own derivatives and the accelerations, so for many muscles most of the
// matrix is zero. Below it the dense solver is cheaper (the kick has 18 states).
constexpr int kSparseMinStates = 64;

void set_sparse(dyn_sim *s) {
  const State &st = s->S->state;
  const int n = st.getNY();
  std::vector<int> first(s->zix.size()), colptr(n + 1), rowind((size_t)n * n);
  for (size_t im = 0; im < s->zix.size(); im++) first[im] = z_start(s) + s->zix[im];
  // a muscle's rows depend on the q and u of the coordinates it crosses (and its excitation's)
  const dyn::System &S = *s->S;
  const int nU = st.getNU();
  std::vector<char> dep(s->zix.size() * nU, 1);
  for (size_t im = 0; im < s->zix.size() && st.getNQ() == nU; im++) {
    const dyn_mmuscle &M = S.mm->muscle[im];
    char *d = dep.data() + im * nU;
    for (int j = 0; M.coord && j < S.mm->nq; j++) d[S.q_uindex[j]] = 0;
    for (int k = 0; M.coord && k < M.ncross; k++) d[S.q_uindex[M.cross[k]]] = 1;
    if (M.excitation_iq >= 0) d[S.q_uindex[M.excitation_iq]] = 1;
  }
  dyn_sim_jacobian_pattern(n, st.getNQ(), nU, first.data(), (int)first.size(),
                           st.getNQ() == nU ? dep.data() : nullptr, colptr.data(), rowind.data());
  dyn_cv_set_sparse(s->cv, cvode_jac, colptr.data(), rowind.data());
}

void describe_state(dyn_sim *s, char *buf, size_t n) {
  const dyn::System &S = *s->S;
  dyn_mmodel_describe_state(S.mm, dyn::state_q(S, S.state), dyn::state_u(S, S.state), buf, n);
}

// CVODE root functions (dyn_simcore_roots): the abscissa of each gencoord step excitation
// minus one of its knots
int cvode_root(double t, const double *y, double *g, void *ud) {
  const dyn_sim *s = (const dyn_sim *)ud;
  const dyn::System &S = *s->S;
  for (int i = 0; i < S.mm->nq; i++) S.qs[i] = y[S.q_uindex[i]];
  dyn_simcore_roots(&s->c, S.qs.data(), g);
  return 0;
}

// hold each root muscle's excitation on its current piece (dyn_simcore_lock_pieces)
void lock_pieces(dyn_sim *s, const int *dirs) {
  dyn_simcore_lock_pieces(&s->c, dyn::state_q(*s->S, s->S->state), dirs);
}

// CVODE tolerance of the activations relative to the run's accuracy (relative and absolute;
// docs/model.md#integrators). At 1 the activation error on a smooth decay reached 3.0e-6 at
// accuracy 1e-6; issue 18 asks for 1e-7. Measured (tests/unit/discontinuity_test.c): 1/100
// gives 1.7e-7 at worst, 1/300 6.4e-8, 1/1000 9.9e-9.
constexpr double kActivationTol = 1.0 / 1000;

// (re)start the chosen integrator from S->state
// internal steps of RK-Merson or CPodes between two stops (a report or an excitation edge): at
// 1e-6 and 10-ms reports the kick takes about 10, body40 with RK-Merson about 15 (741 right-hand
// sides in 0.1 s)
constexpr int kSimbodyStepLimit = 20000;

dyn_status start_integrator(dyn_sim *s) {
  dyn::System &S = *s->S;
  if (s->integ) s->rhs_extra += s->integ->getNumRealizations();  // counts survive restarts
  s->ts.reset();
  s->integ.reset();
  if (s->def.integrator == DYN_INTEGRATOR_CVODE) {
    const Vector &Y = S.state.getY();
    int n = Y.size();
    s->y.assign(n, 0);
    s->atol.assign(n, s->def.accuracy);
    std::vector<double> rtol(n, s->def.accuracy);
    for (int i = 0; i < n; i++) s->y[i] = Y[i];
    // fiber lengths (~0.1 m) get a tighter absolute tolerance than angles (~1 rad); activations
    // a tighter relative and absolute one (docs/model.md#integrators: kActivationTol)
    for (size_t im = 0; im < s->zix.size(); im++) {
      int zi = S.state.getZStart() + S.forces.getZStart(S.state) + s->zix[im];
      s->atol[zi + 1] = 0.1 * s->def.accuracy;
      s->atol[zi] = rtol[zi] = kActivationTol * s->def.accuracy;
    }
    char buf[512];
    if (s->cv) {
      if (dyn_cv_reinit(s->cv, S.state.getTime(), s->y.data()) != 0) {
        return sim_fail(s, DYN_ERR_STEP, "CVODE re-initialisation failed");
      }
      lock_pieces(s, nullptr);
      return DYN_OK;
    }
    s->cv = dyn_cv_create(n, S.state.getTime(), s->y.data(), s->def.accuracy, s->atol.data(),
                          s->def.max_step_s, cvode_rhs, s, buf, sizeof buf);
    if (!s->cv) return sim_fail(s, DYN_ERR_STEP, "%s", buf);
    if (!s->def.cvode_dq_jacobian) dyn_cv_set_jac(s->cv, cvode_jac);
    if (dyn_cv_set_rtol(s->cv, rtol.data()) != 0 ||
        (s->c.nroot > 0 && dyn_cv_set_roots(s->cv, s->c.nroot, cvode_root) != 0)) {
      return sim_fail(s, DYN_ERR_STEP, "CVODE per-state tolerances or root functions failed");
    }
    lock_pieces(s, nullptr);
    if (!s->def.cvode_dq_jacobian && n >= kSparseMinStates) set_sparse(s);
    return DYN_OK;
  }
  if (s->def.integrator == DYN_INTEGRATOR_RK_MERSON) {
    s->integ = std::make_unique<RungeKuttaMersonIntegrator>(S.sys);
  } else {
    auto *cp = new CPodesIntegrator(S.sys, CPodes::BDF, CPodes::Newton);
    s->integ.reset(cp);
  }
  s->integ->setAccuracy(s->def.accuracy);
  s->integ->setInternalStepLimit(kSimbodyStepLimit);
  if (s->def.max_step_s > 0) s->integ->setMaximumStepSize(s->def.max_step_s);
  s->ts = std::make_unique<TimeStepper>(S.sys, *s->integ);
  s->ts->initialize(S.state);
  return DYN_OK;
}

// CVODE: advance to te, or to a root before it (DYN_CV_ROOT: the state is at the root's time);
// < 0 with CVODE's failure text in buf
int cvode_advance(dyn_sim *s, double te, char *buf, size_t n) {
  dyn::System &S = *s->S;
  double treached = S.state.getTime();
  std::vector<double> y(s->y.size());
  const int flag = dyn_cv_advance(s->cv, te, &treached, y.data(), buf, n);
  if (flag < 0) return flag;
  S.state.setTime(flag == DYN_CV_ROOT ? treached : te);
  Vector &Y = S.state.updY();
  for (int i = 0; i < Y.size(); i++) Y[i] = y[i];
  s->y = y;
  return flag;
}

// Simbody integrators: advance to te exactly, never past `limit` (>= te)
void simbody_advance(dyn_sim *s, double te, double limit) {
  dyn::System &S = *s->S;
  for (int guard = 0; guard < 100000000; guard++) {
    if (s->integ->getTime() >= te) break;
    Integrator::SuccessfulStepStatus st = s->integ->stepTo(te, limit);
    if (st == Integrator::EndOfSimulation) throw std::runtime_error("integrator ended early");
    if (st == Integrator::ReachedStepLimit) {
      // as CVODE's own step limit does (cvode_driver.c): an extreme state (a fuzzed 1e12 deg/s
      // against a stiff restraint) or an accuracy too tight for it must fail, not run for ever
      char why[160];
      snprintf(why, sizeof why, "%d internal steps without reaching t = %.9g s (extreme state, "
               "or accuracy too tight)", kSimbodyStepLimit, te);
      throw std::runtime_error(why);
    }
    if (st == Integrator::ReachedReportTime || st == Integrator::ReachedScheduledEvent) break;
  }
  S.state = s->integ->getState();
  if (std::fabs(S.state.getTime() - te) > 1e-12 * (1 + std::fabs(te))) {
    throw std::runtime_error("integrator stopped early");
  }
}

// CVODE reached a root of a gencoord excitation's jump at the state's time: restart on its new
// piece (at most a million per step)
void cvode_root_restart(dyn_sim *s, long &nroot) {
  std::vector<int> dirs(s->c.nroot);
  dyn_cv_root_info(s->cv, dirs.data());
  if (start_integrator(s) != DYN_OK) throw std::runtime_error(s->err.message);
  lock_pieces(s, dirs.data());
  if (++nroot > 1000000) throw std::runtime_error("excitation jumps without end");
}

// Integrate to tout, one segment per known discontinuity inside (dyn_simcore_segment): the
// integrator stops exactly at each and restarts from the same state, so no step spans a jump;
// CVODE also stops at the roots of gencoord excitations' jumps. 0, or CVODE's failure text in
// buf; engine failures throw.
int advance(dyn_sim *s, double tout, char *buf, size_t n) {
  double t = s->S->state.getTime(), te, limit;
  long nroot = 0;
  for (int restart;; t = te) {
    dyn_simcore_segment(&s->c, t, tout, &te, &restart, &limit);
    if (s->cv) {
      const int flag = cvode_advance(s, te, buf, n);
      if (flag < 0) return 1;
      if (flag == DYN_CV_ROOT) {
        cvode_root_restart(s, nroot);
        if (s->S->state.getTime() < te) {
          te = s->S->state.getTime();
          continue;
        }
      }
    } else {
      simbody_advance(s, te, limit);
    }
    if (restart) {
      s->c.clamp_t = INFINITY;
      if (start_integrator(s) != DYN_OK) throw std::runtime_error(s->err.message);
    }
    if (te == tout) return 0;
  }
}

// a failed step: back to (t0, y0), integrator restarted, the error names the last good state
dyn_status step_failed(dyn_sim *s, double t0, const Vector &y0, bool cvode, const char *why) {
  const dyn_status code = s->c.callback_failed ? DYN_ERR_CALLBACK : DYN_ERR_STEP;
  s->c.clamp_t = INFINITY;
  s->S->state.setTime(t0);
  s->S->state.updY() = y0;
  start_integrator(s);
  char st[512];
  describe_state(s, st, sizeof st);
  if (cvode) return sim_fail(s, code, "%s; last good state t = %.9g s: %s (deg, deg/s)", why, t0, st);
  return sim_fail(s, code, "integration from t = %.9g s failed: %s; state: %s (deg, deg/s)", t0,
                  why, st);
}

// the model's muscle forces, the callbacks' element, the system, the initial state
dyn_status build(dyn_sim *s) {
  const dyn_sim_def &d = s->def;
  const dyn_model *m = s->c.m;
  s->S = dyn::build_system(m, true);
  if (dyn_marms_init(&s->arms, s->S->mm) != DYN_OK) throw std::bad_alloc();
  s->zix.resize(s->c.nmuscle);
  s->cacheix.resize(s->c.nmuscle);
  for (int im = 0; im < s->c.nmuscle; im++) Force::Custom(s->S->forces, new MuscleForce(s, im));
  if (d.torque || (d.load && d.nload > 0)) Force::Custom(s->S->forces, new InputForce(s));
  dyn::finish_system(*s->S);
  s->fast = s->S->matter.getNumConstraints() == 0;
  State &st = s->S->state;
  st.setTime(d.t0_s);
  std::vector<double> q(m->mm.nq), u(m->mm.nq);
  dyn_simcore_initial_state(&s->c, q.data(), u.data());
  dyn::set_state_q(*s->S, q.data());
  dyn::set_state_u(*s->S, u.data());
  if (s->c.nmuscle > 0) {
    Vector &z = s->S->forces.updZ(st);
    for (int im = 0; im < s->c.nmuscle; im++) z[s->zix[im]] = d.a0 ? d.a0[im] : 0.0;
    dyn_status rc = dyn_sim_equilibrate_muscles(s);
    if (rc != DYN_OK) return rc;
  }
  return start_integrator(s);
}

}  // namespace

extern "C" {

dyn_sim *dyn_sim_create(const dyn_model *m, const dyn_sim_def *def, dyn_error *err) {
  dyn_error_clear(err);
  const dyn_sim_def d = def ? *def : dyn_sim_def_default();
  if (dyn_sim_check_def(m, &d, err) != DYN_OK) return nullptr;
  dyn_sim *s = nullptr;
  try {
    s = new dyn_sim();
    if (dyn_simcore_init(&s->c, m, &d, err) != DYN_OK) {
      delete s;
      return nullptr;
    }
    if (build(s) == DYN_OK) return s;
    dyn_error_copy(err, &s->err);
  } catch (const std::exception &e) {
    char why[512];
    dyn_error_set(err, DYN_ERR_INTERNAL, nullptr, 0, "cannot create the simulation: %s",
                  dyn::engine_reason(e.what(), why, sizeof why));
  } catch (...) {
    dyn_error_set(err, DYN_ERR_INTERNAL, nullptr, 0, "unknown exception creating the simulation");
  }
  delete s;
  return nullptr;
}

void dyn_sim_destroy(dyn_sim *s) { delete s; }

const dyn_error *dyn_sim_error(const dyn_sim *s) { return s ? &s->err : nullptr; }

long dyn_sim_warning_count(const dyn_sim *s, dyn_warning w) {
  if (!s || w < 0 || w >= DYN_WARN_COUNT) return 0;
  return s->c.warnings[w];
}

double dyn_sim_time_s(const dyn_sim *s) { return s ? s->S->state.getTime() : NAN; }

dyn_status dyn_sim_get_cvode_stats(const dyn_sim *s, dyn_cvode_stats *out) {
  if (!s || !out) return DYN_ERR_BAD_ARG;
  std::memset(out, 0, sizeof *out);
  if (!s->cv) return DYN_ERR_UNSUPPORTED;
  long st[6];
  dyn_cv_stats(s->cv, st);
  out->steps = st[0];
  out->rhs = st[1];
  out->jacobian_rhs = st[2];
  out->jacobians = st[3];
  out->convergence_failures = st[4];
  out->error_test_failures = st[5];
  return DYN_OK;
}

long dyn_sim_rhs_count(const dyn_sim *s) {
  if (!s) return 0;
  if (s->cv) return dyn_cv_nrhs(s->cv);
  /* realizations ~ rhs evaluations, summed over the integrators replaced at restarts */
  return s->rhs_extra + (s->integ ? s->integ->getNumRealizations() : 0);
}

dyn_status dyn_sim_step(dyn_sim *s, double dt_s) {
  if (!s) return DYN_ERR_BAD_ARG;
  dyn_error_clear(&s->err);
  if (!(dt_s > 0) || !std::isfinite(dt_s)) return sim_fail(s, DYN_ERR_BAD_ARG, "dt must be > 0");
  dyn::System &S = *s->S;
  const double t0 = S.state.getTime();
  const Vector saved = S.state.getY();  // t0 and y restore the state after a failure
  s->c.callback_failed = 0;
  s->c.exc_t = NAN;  // the caller may have changed what the excitation callback returns
  char buf[1024];
  try {
    if (advance(s, t0 + dt_s, buf, sizeof buf) != 0) return step_failed(s, t0, saved, true, buf);
    s->c.clamp_t = INFINITY;
    S.sys.realize(S.state, Stage::Position);  // paths below; queries realize what they need
  } catch (const std::exception &e) {
    return step_failed(s, t0, saved, false, dyn::engine_reason(e.what(), buf, sizeof buf));
  }
  // conditional path points that switched on or off during the step (counted)
  const double *q = dyn::state_q(S, S.state);
  for (int im = 0; im < s->c.nmuscle; im++) {
    dyn_simcore_path_points(&s->c, im, S.eval_path(S.state, im, q).n);
  }
  // docs/formats.md#jnt-gencoords: leaving the range on a side without a restraint stops the run
  if (!s->def.enforce_ranges) return DYN_OK;
  return dyn_mmodel_check_ranges(S.mm, dyn::state_q(S, S.state), S.state.getTime(), &s->err);
}

dyn_status dyn_sim_get_q(const dyn_sim *s, double *q, int nq) {
  if (!s || !q || nq != s->c.m->mm.nq) return DYN_ERR_BAD_ARG;
  dyn::get_state_q(*s->S, q);
  return DYN_OK;
}

dyn_status dyn_sim_get_u(const dyn_sim *s, double *u, int nq) {
  if (!s || !u || nq != s->c.m->mm.nq) return DYN_ERR_BAD_ARG;
  dyn::get_state_u(*s->S, u);
  return DYN_OK;
}

dyn_status dyn_sim_get_udot(dyn_sim *s, double *udot, int nq) {
  if (!s || !udot || nq != s->c.m->mm.nq) return DYN_ERR_BAD_ARG;
  DYN_SHIM_TRY
  s->S->sys.realize(s->S->state, Stage::Acceleration);
  const Vector &ud = s->S->state.getUDot();
  for (int i = 0; i < nq; i++) udot[i] = ud[s->S->q_uindex[i]];
  return DYN_OK;
  DYN_SHIM_CATCH(&s->err)
}

dyn_status dyn_sim_set_q(dyn_sim *s, const double *q, int nq) {
  if (!s || !q || nq != s->c.m->mm.nq) return DYN_ERR_BAD_ARG;
  dyn::set_state_q(*s->S, q);
  return start_integrator(s);
}

dyn_status dyn_sim_set_u(dyn_sim *s, const double *u, int nq) {
  if (!s || !u || nq != s->c.m->mm.nq) return DYN_ERR_BAD_ARG;
  dyn::set_state_u(*s->S, u);
  return start_integrator(s);
}

static dyn_status set_z(dyn_sim *s, const double *v, int n, int off) {
  if (!s || !v || n != s->c.m->mm.nmuscle || s->zix.empty()) return DYN_ERR_BAD_ARG;
  Vector &z = s->S->forces.updZ(s->S->state);
  for (int im = 0; im < n; im++) z[s->zix[im] + off] = v[im];
  return start_integrator(s);
}

dyn_status dyn_sim_set_activation(dyn_sim *s, const double *a, int n) { return set_z(s, a, n, 0); }
dyn_status dyn_sim_set_fiber_length(dyn_sim *s, const double *lm, int n) {
  return set_z(s, lm, n, 1);
}

dyn_status dyn_sim_equilibrate_muscles(dyn_sim *s) {
  if (!s) return DYN_ERR_BAD_ARG;
  if (s->zix.empty()) return DYN_OK;
  DYN_SHIM_TRY
  dyn::System &S = *s->S;
  S.sys.realize(S.state, Stage::Position);
  const double *q = dyn::state_q(S, S.state);
  Vector &z = S.forces.updZ(S.state);
  for (int im = 0; im < (int)s->zix.size(); im++) {
    double lm = 0;
    const double lmt = S.eval_path(S.state, im, q).length;
    dyn_status st = dyn_simcore_equilibrate(&s->c, im, lmt, z[s->zix[im]], &lm);
    if (st != DYN_OK) return st;
    z[s->zix[im] + 1] = lm;
  }
  S.sys.realize(S.state, Stage::Position);
  return s->ts || s->cv ? start_integrator(s) : DYN_OK;
  DYN_SHIM_CATCH(&s->err)
}

dyn_status dyn_sim_get_muscle_states(dyn_sim *s, dyn_muscle_state *ms, int n) {
  if (!s || !ms || n != s->c.m->mm.nmuscle) return DYN_ERR_BAD_ARG;
  if (s->zix.empty()) {
    memset(ms, 0, sizeof *ms * (size_t)n);
    return DYN_OK;
  }
  DYN_SHIM_TRY
  dyn::System &S = *s->S;
  S.sys.realize(S.state, Stage::Acceleration);
  const Vector &z = S.forces.getZ(S.state);
  for (int im = 0; im < n; im++) {
    const dyn_muscle_eval &c =
        Value<dyn_muscle_eval>::downcast(S.forces.getCacheEntry(S.state, s->cacheix[im]));
    ms[im] = {c.e, z[s->zix[im]], z[s->zix[im] + 1], c.lmdot, c.lmt, c.F};
  }
  return DYN_OK;
  DYN_SHIM_CATCH(&s->err)
}

dyn_status dyn_sim_calc_reaction(dyn_sim *s, int ij, dyn_reaction *out, double *muscle_part,
                                 int nmuscle) {
  const dyn_mmodel *mm = s ? &s->c.m->mm : nullptr;
  if (!s || !out || ij < 0 || ij >= mm->njoint || (muscle_part && nmuscle != mm->nmuscle)) {
    return DYN_ERR_BAD_ARG;
  }
  DYN_SHIM_TRY
  dyn::System &S = *s->S;
  S.sys.realize(S.state, Stage::Acceleration);
  std::vector<double> q(mm->nq + 1), F(mm->nmuscle, 0.0);
  dyn::get_state_q(S, q.data());
  for (size_t im = 0; im < s->cacheix.size(); im++) {
    F[im] = Value<dyn_muscle_eval>::downcast(S.forces.getCacheEntry(S.state, s->cacheix[im])).get().F;
  }
  const int nload = s->def.load ? s->def.nload : 0;
  if (nload > 0 && dyn_simcore_loads(&s->c, S.state.getTime()) != DYN_OK) {
    return sim_fail(s, DYN_ERR_CALLBACK, "the load callback returned non-zero");
  }
  dyn::joint_reaction(S, S.state, ij, q.data(), F.empty() ? nullptr : F.data(), out, muscle_part,
                      nload > 0 ? s->c.loads : nullptr, nload);
  return DYN_OK;
  DYN_SHIM_CATCH(&s->err)
}

dyn_status dyn_sim_get_moment_arms(dyn_sim *s, double *r, int nmuscle, int nq) {
  if (!s || !r || nmuscle != s->c.m->mm.nmuscle || nq != s->c.m->mm.nq) {
    return DYN_ERR_BAD_ARG;
  }
  DYN_SHIM_TRY
  dyn::System &S = *s->S;
  S.sys.realize(S.state, Stage::Position);
  const double *q = dyn::state_q(S, S.state);
  for (int im = 0; im < nmuscle; im++) {
    dyn_path_moment_arms(S.mm, &S.kin(S.state, q), &S.eval_path(S.state, im, q),
                         r + (size_t)im * nq);
  }
  return DYN_OK;
  DYN_SHIM_CATCH(&s->err)
}

}  // extern "C"
