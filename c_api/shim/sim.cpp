// sim.cpp -- dyn_sim: one Simbody system per simulation with a muscle force element per muscle
// (states a and lm as Simbody z variables), excitations, applied-torque callbacks, and three
// integrators (CVODE in its own library, Simbody's RK-Merson and CPodes).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "cvode_driver.h"
#include "internal.hpp"

extern "C" {
#include "muscle/muscle.h"
}

using namespace SimTK;

struct dyn_sim;

namespace {

constexpr int kMagic = 0x51de;

struct CallbackFailure : std::runtime_error {
  CallbackFailure() : std::runtime_error("user callback returned non-zero") {}
};

// per-muscle outputs of the last force evaluation (a Stage::Dynamics cache entry)
struct MuscleCache {
  double e = 0, adot = 0, lmdot = 0, lmt = 0, F = 0;
  dyn_muscle_out out{};
};

}  // namespace

struct dyn_sim {
  const dyn_model *m = nullptr;
  dyn_sim_def def{};
  std::unique_ptr<dyn::System> S;
  std::vector<dyn_muscle_params> params;
  std::vector<ZIndex> zix;                  // per muscle: first of (a, lm)
  std::vector<CacheEntryIndex> cacheix;     // per muscle
  std::vector<Force::Custom> muscle_forces;
  std::unique_ptr<Integrator> integ;
  std::unique_ptr<TimeStepper> ts;
  dyn_cv *cv = nullptr;
  std::vector<double> y, atol;
  dyn_error err{};
  long warnings[DYN_WARN_COUNT] = {0};
  // excitation memo (a sim is used by one thread at a time)
  double exc_t = NAN;
  std::vector<double> exc;
  bool callback_failed = false;
  std::vector<int> active_points;  // per muscle, after the last step (DYN_WARN_PATH_SWITCH)
  // known discontinuity times of the inputs (sorted, merged), and the time at which inputs are
  // evaluated as their left limit while the integrator approaches the next one
  std::vector<double> breaks;
  double clamp_t = INFINITY;
  // CVODE root functions q - knot of gencoord-abscissa step excitations (muscle and knot of
  // each), and per muscle the abscissa its excitation is held at until the next root (NAN: q)
  std::vector<int> root_m, root_k;
  std::vector<double> lock_x;
  long rhs_extra = 0;  // Simbody integrators: realizations of the integrators replaced so far
  // CVODE right-hand side through Simbody's operators (fast_rhs); false when the matter has
  // constraints, which M^-1 alone ignores
  bool fast = true;
  SimTK::Vector mob, res, udot;          // scratch (nu): applied mobility forces, residual, udot
  SimTK::Vector_<SimTK::SpatialVec> bodies;  // scratch (nbody): applied body forces
  std::vector<double> r;                 // scratch (nq): one muscle's moment arms
  std::vector<dyn_segment_load> loads;   // scratch (nload)
  ~dyn_sim() { dyn_cv_destroy(cv); }
};

namespace {

// Time at which the inputs (excitations, torque and load callbacks) are evaluated for an
// integrator time t: t itself, except at and just before the next known discontinuity b, where
// it is b - break_delta(b), so every evaluation of the step that ends at b sees the value the
// input has before its jump (the left limit; piecewise-constant inputs are exact there).
double input_time(const dyn_sim *s, double t) { return t < s->clamp_t ? t : s->clamp_t; }

// excitation of every muscle at time t (and q for gencoord abscissas), clamped to [0, 1]
const double *excitations(dyn_sim *s, double t, const double *q) {
  const dyn_model *m = s->m;
  t = input_time(s, t);
  const int nm = m->mm.nmuscle;
  if (s->def.excitation) {
    if (t == s->exc_t) return s->exc.data();
    if (s->def.excitation(t, nm, s->exc.data(), s->def.user_data) != 0) {
      s->callback_failed = true;
      throw CallbackFailure();
    }
    s->exc_t = t;
  } else {
    bool time_only = true;
    for (int i = 0; i < nm; i++) time_only = time_only && m->mm.muscle[i].excitation_iq < 0;
    if (time_only && t == s->exc_t) return s->exc.data();
    s->exc_t = time_only ? t : NAN;
    for (int i = 0; i < nm; i++) {
      const dyn_mmuscle &M = m->mm.muscle[i];
      double e = 0;
      if (M.info.has_pulse) {
        // docs/formats.md#onset-offset-and-level: level for onset <= t < offset, else 0
        e = (t >= M.info.onset_s && t < M.info.offset_s) ? M.info.level : 0.0;
      } else if (M.excitation) {
        double x = M.excitation_iq < 0 ? t : q[M.excitation_iq] * m->mm.q[M.excitation_iq].user_per_si;
        if (M.excitation_iq >= 0 && !s->lock_x.empty() && std::isfinite(s->lock_x[i])) x = s->lock_x[i];
        e = dyn_function_eval(M.excitation, x, nullptr, nullptr);
        if (M.excitation->kind == DYN_FUNC_STEP && x < M.excitation->x[0]) e = 0;  // docs/formats.md#msl-excitations
      }
      s->exc[i] = e;
    }
  }
  for (int i = 0; i < nm; i++) {
    double &e = s->exc[i];
    if (!(e >= 0.0) || e > 1.0) {
      s->warnings[DYN_WARN_EXCITATION_CLAMP]++;
      e = e > 1.0 ? 1.0 : 0.0;
    }
  }
  return s->exc.data();
}

// Muscle im at time t, (q, u) (model coordinates) and states (a, lm): its path, moment arms
// into r (nq), lengthening velocity dL/dt = -sum r_j u_j, excitation and the muscle model's
// derivatives into c; returns the path (valid until the next path evaluation).
const dyn_path &muscle_eval(dyn_sim *s, const State &st, int im, double t, const double *q,
                            const double *u, double a, double lm, double *r, MuscleCache &c) {
  const dyn::System &S = *s->S;
  const dyn_path &pe = S.eval_path(st, im, q);
  dyn_path_moment_arms(S.mm, &S.kin(st, q), &pe, r);
  double vmt = 0;
  for (int j = 0; j < S.mm->nq; j++) vmt -= r[j] * u[j];
  c.e = excitations(s, t, q)[im];
  c.lmt = pe.length;
  c.F = dyn_muscle_derivs(&s->params[im], c.e, a, lm, pe.length, vmt, &c.adot, &c.lmdot, &c.out);
  if (!std::isfinite(c.F) || !std::isfinite(c.adot) || !std::isfinite(c.lmdot)) {
    throw std::runtime_error(std::string("muscle ") + S.mm->muscle[im].name +
                             ": non-finite force or state derivative");
  }
  return pe;
}

// the torque callback's generalized forces at (t, q, u), added to mob
void add_torques(dyn_sim *s, double t, const double *q, const double *u, Vector &mob) {
  const dyn::System &S = *s->S;
  const int nq = S.mm->nq;
  double *tau = S.tau.data();
  for (int i = 0; i < nq; i++) tau[i] = 0;
  if (s->def.torque(input_time(s, t), nq, q, u, tau, s->def.user_data) != 0) {
    s->callback_failed = true;
    throw CallbackFailure();
  }
  for (int i = 0; i < nq; i++) mob[S.q_uindex[i]] += tau[i];
}

// the load callback's segment loads at (t, q), added to the bodies' spatial forces
void add_loads(dyn_sim *s, const State &st, double t, const double *q,
               Vector_<SpatialVec> &bodies) {
  s->loads.resize(s->def.nload);
  for (auto &L : s->loads) memset(&L, 0, sizeof L);
  if (s->def.load(input_time(s, t), (int)s->loads.size(), s->loads.data(), s->def.user_data) != 0) {
    s->callback_failed = true;
    throw CallbackFailure();
  }
  for (const auto &L : s->loads) dyn::apply_segment_load(*s->S, st, q, L, bodies);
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
    z0[1] = s_->params[im_].L0_m;
    s_->zix[im_] = s_->S->forces.allocateZ(st, z0);
    s_->cacheix[im_] =
        s_->S->forces.allocateCacheEntry(st, Stage::Dynamics, new Value<MuscleCache>());
  }
  void calcForce(const State &st, Vector_<SpatialVec> &bodyForces, Vector_<Vec3> &,
                 Vector &mobilityForces) const override {
    const dyn::System &S = *s_->S;
    const double *q = dyn::state_q(S, st), *u = dyn::state_u(S, st);
    const Vector &z = S.forces.getZ(st);
    MuscleCache &c = Value<MuscleCache>::updDowncast(S.forces.updCacheEntry(st, s_->cacheix[im_]));
    s_->r.resize(S.mm->nq + 1);
    const dyn_path &pe = muscle_eval(s_, st, im_, st.getTime(), q, u, z[s_->zix[im_]],
                                     z[s_->zix[im_] + 1], s_->r.data(), c);
    dyn::apply_path_force(S, st, pe, q, c.F, bodyForces, mobilityForces);
  }
  void realizeAcceleration(const State &st) const override {
    const MuscleCache &c =
        Value<MuscleCache>::downcast(s_->S->forces.getCacheEntry(st, s_->cacheix[im_]));
    Vector &zdot = s_->S->forces.updZDot(st);
    zdot[s_->zix[im_]] = c.adot;
    zdot[s_->zix[im_] + 1] = c.lmdot;
  }
  Real calcPotentialEnergy(const State &) const override { return 0; }

 private:
  dyn_sim *s_;
  int im_;
};

class TorqueForce : public Force::Custom::Implementation {
 public:
  explicit TorqueForce(dyn_sim *s) : s_(s) {}
  void calcForce(const State &st, Vector_<SpatialVec> &, Vector_<Vec3> &,
                 Vector &mobilityForces) const override {
    const dyn::System &S = *s_->S;
    add_torques(s_, st.getTime(), dyn::state_q(S, st), dyn::state_u(S, st), mobilityForces);
  }
  Real calcPotentialEnergy(const State &) const override { return 0; }

 private:
  dyn_sim *s_;
};

class LoadForce : public Force::Custom::Implementation {
 public:
  explicit LoadForce(dyn_sim *s) : s_(s) {}
  void calcForce(const State &st, Vector_<SpatialVec> &bodyForces, Vector_<Vec3> &,
                 Vector &) const override {
    add_loads(s_, st, st.getTime(), dyn::state_q(*s_->S, st), bodyForces);
  }
  Real calcPotentialEnergy(const State &) const override { return 0; }

 private:
  dyn_sim *s_;
};

// Thelen 2003 constants a muscle file may set per muscle as dynamic parameters (declared in
// begindynamicparameters, inherited from defaultmuscle like any other; docs/muscle-laws.md).
// The names are OpenSim's Thelen2003Muscle property names.
struct ThelenKey {
  const char *name;
  double dyn_thelen_params::*field;
};
const ThelenKey kThelenKeys[] = {
    {"activation_time_constant", &dyn_thelen_params::tau_act_s},
    {"deactivation_time_constant", &dyn_thelen_params::tau_deact_s},
    {"FmaxTendonStrain", &dyn_thelen_params::tendon_strain_F0},
    {"FmaxMuscleStrain", &dyn_thelen_params::muscle_strain_F0},
    {"KshapeActive", &dyn_thelen_params::k_active},
    {"KshapePassive", &dyn_thelen_params::k_passive},
    {"Af", &dyn_thelen_params::Af},
    {"Flen", &dyn_thelen_params::Flen},
    {"minimum_activation", &dyn_thelen_params::a_min},
    {"fv_linear_extrap_threshold", &dyn_thelen_params::fv_extrap},
};

dyn_muscle_params muscle_params(const dyn_model *m, const dyn_mmuscle &M, dyn_muscle_law law) {
  dyn_muscle_params p = dyn_mmuscle_params(&M, law);
  for (int k = 0; M.src && M.src->dyn_params && k < m->msl.ndynamic; k++) {
    double v = M.src->dyn_params[k];
    if (std::isnan(v)) continue;
    for (const ThelenKey &key : kThelenKeys) {
      if (!strcmp(m->msl.dynamic_params[k], key.name)) p.thelen.*key.field = v;
    }
  }
  return p;
}

// Write y's q and u into the State only where they changed, so a change of u alone (the
// Jacobian's u columns) keeps the Position stage realized; then realize through Velocity.
void set_y_through_velocity(dyn::System &S, const double *y) {
  State &st = S.state;
  const int nQ = st.getNQ(), nU = st.getNU(), nZ = st.getNZ();
  const Vector &Q = st.getQ(), &U = st.getU(), &Z = st.getZ();
  int k = 0;
  while (k < nQ && Q[k] == y[k]) k++;
  if (k < nQ) {
    Vector &Qw = st.updQ();
    for (int i = 0; i < nQ; i++) Qw[i] = y[i];
  }
  k = 0;
  while (k < nU && U[k] == y[nQ + k]) k++;
  if (k < nU) {
    Vector &Uw = st.updU();
    for (int i = 0; i < nU; i++) Uw[i] = y[nQ + i];
  }
  k = 0;
  while (k < nZ && Z[k] == y[nQ + nU + k]) k++;
  if (k < nZ) {
    Vector &Zw = st.updZ();
    for (int i = 0; i < nZ; i++) Zw[i] = y[nQ + nU + i];
  }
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
  const int zy = st.getZStart() + S.forces.getZStart(st);
  MuscleCache c;
  for (size_t im = 0; im < s->zix.size(); im++) {
    const int ia = zy + s->zix[im];
    muscle_eval(s, st, (int)im, t, q, u, y[ia], y[ia + 1], s->r.data(), c);
    for (int j = 0; j < nq; j++) s->mob[S.q_uindex[j]] += c.F * s->r[j];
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

// CVODE root functions: the abscissa of each gencoord step excitation minus one of its knots
int cvode_root(double t, const double *y, double *g, void *ud) {
  (void)t;
  const dyn_sim *s = (const dyn_sim *)ud;
  const dyn_mmodel &mm = s->m->mm;
  for (size_t j = 0; j < s->root_m.size(); j++) {
    const dyn_mmuscle &M = mm.muscle[s->root_m[j]];
    const int iq = M.excitation_iq;
    g[j] = y[s->S->q_uindex[iq]] * mm.q[iq].user_per_si - M.excitation->x[s->root_k[j]];
  }
  return 0;
}

double break_delta(double b);

// Hold each root muscle's excitation on the piece its abscissa is in now, so no step sees its
// jump (the root ends the segment first); after a root, dirs (+1/-1 per root function) put the
// muscles at that knot on the piece they enter.
void lock_pieces(dyn_sim *s, const int *dirs) {
  if (s->root_m.empty()) return;
  const dyn_mmodel &mm = s->m->mm;
  const double *q = dyn::state_q(*s->S, s->S->state);
  s->lock_x.assign(mm.nmuscle, NAN);
  for (size_t j = 0; j < s->root_m.size(); j++) {
    const int iq = mm.muscle[s->root_m[j]].excitation_iq;
    s->lock_x[s->root_m[j]] = q[iq] * mm.q[iq].user_per_si;
  }
  for (size_t j = 0; dirs && j < s->root_m.size(); j++) {
    const double xk = mm.muscle[s->root_m[j]].excitation->x[s->root_k[j]];
    if (dirs[j] != 0) s->lock_x[s->root_m[j]] = xk + dirs[j] * break_delta(xk);
  }
}

// Jacobian of the sim's ODE, exploiting its structure (CVODE otherwise spends n = 2 nq +
// 2 nmuscle right-hand sides per Jacobian on difference quotients):
//   columns of q and u: forward differences of the full right-hand side (2 nq evaluations);
//   columns of muscle i's (a, lm): only muscle i's own derivatives and the accelerations
//   depend on them; d(udot)/dz_i = M^-1 r_i dF_i/dz_i because muscle i enters the equations of
//   motion only as the generalized force F_i r_i (r_i = moment arms, a function of q), and
//   d(adot, lmdot)/dz_i are difference quotients of the muscle model alone (cheap).
int cvode_jac(double t, const double *y, const double *fy, double *J, void *ud) {
  dyn_sim *s = (dyn_sim *)ud;
  dyn::System &S = *s->S;
  const int n = (int)s->y.size();
  std::vector<double> yy(y, y + n), f1(n);
  for (int k = 0; k < n * n; k++) J[k] = 0;
  const int nqY = S.state.getNQ(), nuY = S.state.getNU();
  const int nq = S.mm->nq;
  for (int c = 0; c < nqY + nuY; c++) {
    const double h = 1.4901161193847656e-08 * std::max(1.0, std::fabs(y[c]));
    yy[c] = y[c] + h;
    int rc = cvode_rhs(t, yy.data(), f1.data(), s);
    yy[c] = y[c];
    if (rc != 0) return rc;
    for (int i = 0; i < n; i++) J[(size_t)c * n + i] = (f1[i] - fy[i]) / h;
  }
  try {
    State &st = S.state;
    set_y_through_velocity(S, y);
    const double *q = dyn::state_q(S, st), *u = dyn::state_u(S, st);
    std::vector<double> r(nq + 1);
    const double *e = excitations(s, t, q);
    const int zy = st.getZStart() + S.forces.getZStart(st);
    Vector g(nuY), x(nuY);
    for (size_t im = 0; im < s->zix.size(); im++) {
      const dyn_path &pe = S.eval_path(st, (int)im, q);
      dyn_path_moment_arms(S.mm, &S.kin(st, q), &pe, r.data());
      double vmt = 0;
      for (int j = 0; j < nq; j++) vmt -= r[j] * u[j];
      const int ia = zy + s->zix[im], il = ia + 1;
      const double a = y[ia], lm = y[il];
      const dyn_muscle_params &p = s->params[im];
      double ad0, ld0, ad1, ld1;
      const double F0 = dyn_muscle_derivs(&p, e[im], a, lm, pe.length, vmt, &ad0, &ld0, nullptr);
      g = 0;
      for (int j = 0; j < nq; j++) g[S.q_uindex[j]] = r[j];
      S.matter.multiplyByMInv(st, g, x);  // d(udot)/dF_i
      for (int col = 0; col < 2; col++) {
        const double base = col ? lm : a;
        const double h = 1.4901161193847656e-08 * std::max(col ? p.L0_m : 1.0, std::fabs(base));
        const double F1 = col ? dyn_muscle_derivs(&p, e[im], a, lm + h, pe.length, vmt, &ad1, &ld1, nullptr)
                              : dyn_muscle_derivs(&p, e[im], a + h, lm, pe.length, vmt, &ad1, &ld1, nullptr);
        double *Jc = J + (size_t)(col ? il : ia) * n;
        Jc[ia] = (ad1 - ad0) / h;
        Jc[il] = (ld1 - ld0) / h;
        const double dF = (F1 - F0) / h;
        for (int j = 0; j < nuY; j++) Jc[nqY + j] = x[j] * dF;
      }
    }
    return 0;
  } catch (...) {
    return 1;
  }
}

// From this many states on (q, u and muscle states), CVODE solves its Newton systems with the
// sparse direct solver (KLU) on the Jacobian's pattern: a muscle's states enter only its own
// derivatives and the accelerations, so for many muscles most of the matrix is zero. Below it
// the dense solver is cheaper (the kick has 18 states).
constexpr int kSparseMinStates = 64;

// the pattern of cvode_jac (CSC): q and u columns full; muscle i's (a, lm) columns the u rows
// and its own two rows. Stays dense when this build has no KLU.
void set_sparse(dyn_sim *s) {
  const State &st = s->S->state;
  const int n = st.getNY(), nqu = st.getNQ() + st.getNU(), nQ = st.getNQ(), nU = st.getNU();
  const int zy = st.getZStart() + s->S->forces.getZStart(st);
  std::vector<int> colptr(n + 1, 0), rowind;
  std::vector<int> owner(n, -1);  // muscle state -> index of its muscle's first state
  for (size_t im = 0; im < s->zix.size(); im++) {
    owner[zy + s->zix[im]] = owner[zy + s->zix[im] + 1] = zy + s->zix[im];
  }
  for (int c = 0; c < n; c++) {
    if (c < nqu || owner[c] < 0) {
      for (int i = 0; i < n; i++) rowind.push_back(i);
    } else {
      for (int i = nQ; i < nQ + nU; i++) rowind.push_back(i);
      rowind.push_back(owner[c]);
      rowind.push_back(owner[c] + 1);
    }
    colptr[c + 1] = (int)rowind.size();
  }
  dyn_cv_set_sparse(s->cv, cvode_jac, colptr.data(), rowind.data());
}

dyn_status sim_fail(dyn_sim *s, dyn_status code, const char *fmt, ...) DYN_PRINTF(3, 4);
dyn_status sim_fail(dyn_sim *s, dyn_status code, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  dyn_error_vset(&s->err, code, nullptr, 0, fmt, ap);
  va_end(ap);
  return code;
}

void describe_state(dyn_sim *s, char *buf, size_t n) {
  const dyn::System &S = *s->S;
  dyn_mmodel_describe_state(S.mm, dyn::state_q(S, S.state), dyn::state_u(S, S.state), buf, n);
}

// CVODE tolerance of the activations relative to the run's accuracy (relative and absolute;
// docs/model.md#integrators). At 1 the activation error on a smooth decay reached 3.0e-6 at
// accuracy 1e-6; issue 18 asks for 1e-7. Measured (tests/unit/discontinuity_test.c): 1/100
// gives 1.7e-7 at worst, 1/300 6.4e-8, 1/1000 9.9e-9.
constexpr double kActivationTol = 1.0 / 1000;

// (re)start the chosen integrator from S->state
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
        (!s->root_m.empty() && dyn_cv_set_roots(s->cv, (int)s->root_m.size(), cvode_root) != 0)) {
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
  s->integ->setInternalStepLimit(1000000);
  if (s->def.max_step_s > 0) s->integ->setMaximumStepSize(s->def.max_step_s);
  s->ts = std::make_unique<TimeStepper>(S.sys, *s->integ);
  s->ts->initialize(S.state);
  return DYN_OK;
}

// Half-width of a discontinuity, s: while approaching b, inputs are evaluated at
// b - break_delta(b) (their left limit). Wider than the round-off allowance of step functions
// (1e-12 of the knot span, src/io/function.c) for spans up to 100 s; a smooth input moves by a
// negligible amount over it. Discontinuities closer than twice this are merged.
double break_delta(double b) { return 1e-10 * (1 + std::fabs(b)); }

// first known discontinuity after t (INFINITY if none); one within 2 break_delta of t counts
// as reached
double next_break(const dyn_sim *s, double t) {
  for (double b : s->breaks) {
    if (b > t + 2 * break_delta(b)) return b;
  }
  return INFINITY;
}

// The discontinuity times of a sim: the def's (those of its callbacks) and, when the muscle
// file's excitations drive the muscles, their pulse edges (docs/formats.md#onset-offset-and-level)
// and the knots of time-abscissa step functions where the value changes
// (docs/formats.md#msl-excitations: 0 before the first knot). Gencoord-abscissa step functions
// give CVODE root functions instead (their jump times depend on the motion; docs/model.md#integrators).
void collect_breaks(dyn_sim *s) {
  const dyn_sim_def &d = s->def;
  std::vector<double> b;
  for (int i = 0; d.discontinuity_s && i < d.ndiscontinuity; i++) {
    if (std::isfinite(d.discontinuity_s[i])) b.push_back(d.discontinuity_s[i]);
  }
  for (int im = 0; d.muscles && !d.excitation && im < s->m->mm.nmuscle; im++) {
    const dyn_mmuscle &M = s->m->mm.muscle[im];
    if (M.info.has_pulse) {
      if (M.info.level != 0 && M.info.offset_s > M.info.onset_s) {
        b.push_back(M.info.onset_s);
        b.push_back(M.info.offset_s);
      }
    } else if (M.excitation && M.excitation_iq < 0 && M.excitation->kind == DYN_FUNC_STEP) {
      double prev = 0;
      for (int k = 0; k < M.excitation->n; k++) {
        if (M.excitation->y[k] != prev) b.push_back(M.excitation->x[k]);
        prev = M.excitation->y[k];
      }
    } else if (M.excitation && M.excitation->kind == DYN_FUNC_STEP &&
               d.integrator == DYN_INTEGRATOR_CVODE) {
      // a gencoord abscissa: its jumps are roots of q - knot (docs/model.md#integrators)
      double prev = 0;
      for (int k = 0; k < M.excitation->n; k++) {
        if (M.excitation->y[k] != prev) {
          s->root_m.push_back(im);
          s->root_k.push_back(k);
        }
        prev = M.excitation->y[k];
      }
    }
  }
  std::sort(b.begin(), b.end());
  s->breaks.clear();
  for (double x : b) {
    if (s->breaks.empty() || x - s->breaks.back() > 2 * break_delta(x)) s->breaks.push_back(x);
  }
}

// Simbody integrators: advance to te exactly, never past `limit` (>= te)
void simbody_advance(dyn_sim *s, double te, double limit) {
  dyn::System &S = *s->S;
  for (int guard = 0; guard < 100000000; guard++) {
    if (s->integ->getTime() >= te) break;
    Integrator::SuccessfulStepStatus st = s->integ->stepTo(te, limit);
    if (st == Integrator::EndOfSimulation) throw std::runtime_error("integrator ended early");
    if (st == Integrator::ReachedReportTime || st == Integrator::ReachedScheduledEvent) break;
  }
  S.state = s->integ->getState();
  if (std::fabs(S.state.getTime() - te) > 1e-12 * (1 + std::fabs(te))) {
    throw std::runtime_error("integrator stopped early");
  }
}

// docs/formats.md#jnt-gencoords: leaving the range on a side without a restraint stops the run
dyn_status check_ranges(dyn_sim *s) {
  const dyn::System &S = *s->S;
  return dyn_mmodel_check_ranges(S.mm, dyn::state_q(S, S.state), S.state.getTime(), &s->err);
}

}  // namespace

extern "C" {

// Internal (not exported; declared in src/tools/optimize_internal.h): the parameters a sim gives
// muscle im under the muscle file's law, so the optimizer's static guess models the same muscle
dyn_status dyn_sim_muscle_params_internal(const dyn_model *m, int im, dyn_muscle_params *p) {
  if (!m || !p || im < 0 || im >= m->mm.nmuscle) return DYN_ERR_BAD_ARG;
  const dyn_mmuscle &M = m->mm.muscle[im];
  *p = muscle_params(m, M, M.info.law);
  return DYN_OK;
}

const char *dyn_integrator_name(dyn_integrator integ) {
  switch (integ) {
    case DYN_INTEGRATOR_CVODE: return "cvode";
    case DYN_INTEGRATOR_RK_MERSON: return "rk_merson";
    case DYN_INTEGRATOR_CPODES: return "cpodes";
  }
  return nullptr;
}

const char *dyn_muscle_law_name(dyn_muscle_law law) {
  switch (law) {
    case DYN_MUSCLE_SIMM4: return "simm4";
    case DYN_MUSCLE_THELEN2003: return "thelen2003";
    case DYN_MUSCLE_THELEN2003_GAIT2392: return "thelen2003-gait2392";
  }
  return nullptr;
}

int dyn_muscle_law_from_name(const char *name) {
  if (!name) return -1;
  for (int i = 0; i < 3; i++) {
    if (!strcmp(name, dyn_muscle_law_name((dyn_muscle_law)i))) return i;
  }
  return -1;
}

int dyn_integrator_from_name(const char *name) {
  if (!name) return -1;
  for (int i = 0; i < 3; i++) {
    if (!strcmp(name, dyn_integrator_name((dyn_integrator)i))) return i;
  }
  return -1;
}

dyn_sim_def dyn_sim_def_default(void) {
  dyn_sim_def d;
  memset(&d, 0, sizeof d);
  d.integrator = DYN_INTEGRATOR_CVODE;
  d.accuracy = 1e-6;
  d.max_step_s = 0;
  d.muscles = 1;
  d.enforce_ranges = 1;
  d.internal_magic = kMagic;
  return d;
}

dyn_sim *dyn_sim_create(const dyn_model *m, const dyn_sim_def *def, dyn_error *err) {
  dyn_error_clear(err);
  dyn_sim_def d = def ? *def : dyn_sim_def_default();
  if (!m) {
    dyn_error_set(err, DYN_ERR_BAD_ARG, nullptr, 0, "dyn_sim_create: model is NULL");
    return nullptr;
  }
  if (d.internal_magic != kMagic) {
    dyn_error_set(err, DYN_ERR_BAD_ARG, nullptr, 0,
                  "dyn_sim_def not initialised with dyn_sim_def_default()");
    return nullptr;
  }
  if (!dyn_integrator_name(d.integrator) || !(d.accuracy > 0 && d.accuracy < 1)) {
    dyn_error_set(err, DYN_ERR_BAD_ARG, nullptr, 0, "bad integrator (%d) or accuracy (%g)",
                  (int)d.integrator, d.accuracy);
    return nullptr;
  }
  if (m->mm.nq == 0) { /* nothing can move: the integrators have no state to work on */
    dyn_error_set(err, DYN_ERR_MODEL, m->jnt.path, 0,
                  "expected a model with at least one coordinate to simulate (a gencoord of a "
                  "joint that is not welded), found none");
    return nullptr;
  }
  dyn_sim *s = nullptr;
  try {
    s = new dyn_sim();
    s->m = m;
    s->def = d;
    s->S = dyn::build_system(m, true);
    const int nm = m->mm.nmuscle;
    const int nq = m->mm.nq;
    s->exc.assign(nm, 0);
    if (d.muscles) {
      s->zix.resize(nm);
      s->cacheix.resize(nm);
      for (int im = 0; im < nm; im++) {
        const dyn_mmuscle &M = m->mm.muscle[im];
        dyn_muscle_law law = d.muscle_law ? d.muscle_law[im] : M.info.law;
        if (!dyn_muscle_law_name(law)) {
          dyn_error_set(err, DYN_ERR_BAD_ARG, nullptr, 0, "muscle %s: unknown muscle law %d",
                        M.name, (int)law);
          delete s;
          return nullptr;
        }
        s->params.push_back(muscle_params(m, M, law));
        dyn_status st = dyn_muscle_params_check(&s->params[im], M.name, err);
        if (st != DYN_OK) {
          delete s;
          return nullptr;
        }
        s->muscle_forces.push_back(Force::Custom(s->S->forces, new MuscleForce(s, im)));
      }
    }
    if (d.torque) Force::Custom(s->S->forces, new TorqueForce(s));
    if (d.load && d.nload > 0) Force::Custom(s->S->forces, new LoadForce(s));
    dyn::finish_system(*s->S);
    s->fast = s->S->matter.getNumConstraints() == 0;
    State &st = s->S->state;
    st.setTime(d.t0_s);
    std::vector<double> q(nq), u(nq, 0.0);
    for (int i = 0; i < nq; i++) q[i] = d.q0 ? d.q0[i] : m->mm.q[i].default_value;
    if (d.u0) {
      for (int i = 0; i < nq; i++) u[i] = d.u0[i];
    }
    dyn::set_state_q(*s->S, q.data());
    dyn::set_state_u(*s->S, u.data());
    if (d.muscles && nm > 0) {
      Vector &z = s->S->forces.updZ(st);
      for (int im = 0; im < nm; im++) z[s->zix[im]] = d.a0 ? d.a0[im] : 0.0;
      if (dyn_sim_equilibrate_muscles(s) != DYN_OK) {
        dyn_error_copy(err, &s->err);
        delete s;
        return nullptr;
      }
    }
    collect_breaks(s);
    s->def.discontinuity_s = nullptr;  // copied; the caller's array need not outlive create
    s->def.ndiscontinuity = 0;
    if (start_integrator(s) != DYN_OK) {
      dyn_error_copy(err, &s->err);
      delete s;
      return nullptr;
    }
    return s;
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
  return s->warnings[w];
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
  const double t0 = S.state.getTime(), tout = t0 + dt_s;
  const Vector saved = S.state.getY();  // t0 and y restore the state after a failure
  auto restore = [&]() {
    S.state.setTime(t0);
    S.state.updY() = saved;
  };
  s->callback_failed = false;
  s->exc_t = NAN;  // the caller may have changed what the excitation callback returns
  char buf[1024];
  try {
    // one segment per known discontinuity inside (t0, tout]: the integrator stops exactly at
    // each and restarts from the same state, so no step spans a jump (with none: one segment)
    double t = t0;
    long nroot = 0;
    for (;;) {
      const double b = next_break(s, t);
      // (b infinite: no discontinuity left, no restart; break_delta(b) is infinite then too)
      const bool near_end = std::isfinite(b) && std::fabs(b - tout) <= 2 * break_delta(b);
      const bool at_break = b < tout || near_end;
      const double te = (at_break && !near_end) ? b : tout;
      s->clamp_t = std::isfinite(b) ? b - break_delta(b) : INFINITY;
      if (s->cv) {
        double treached = t;
        std::vector<double> y(s->y.size());
        int flag = dyn_cv_advance(s->cv, te, &treached, y.data(), buf, sizeof buf);
        if (flag < 0) {
          s->clamp_t = INFINITY;
          restore();
          start_integrator(s);
          char st[512];
          describe_state(s, st, sizeof st);
          return sim_fail(s, s->callback_failed ? DYN_ERR_CALLBACK : DYN_ERR_STEP,
                          "%s; last good state t = %.9g s: %s (deg, deg/s)", buf, t0, st);
        }
        const bool root = flag == DYN_CV_ROOT;
        S.state.setTime(root ? treached : te);
        Vector &Y = S.state.updY();
        for (int i = 0; i < Y.size(); i++) Y[i] = y[i];
        s->y = y;
        if (root) {  // a gencoord excitation's jump: restart on its new piece
          std::vector<int> dirs(s->root_m.size());
          dyn_cv_root_info(s->cv, dirs.data());
          if (start_integrator(s) != DYN_OK) throw std::runtime_error(s->err.message);
          lock_pieces(s, dirs.data());
          if (++nroot > 1000000) throw std::runtime_error("excitation jumps without end");
          if (treached < te) {
            t = treached;
            continue;
          }
        }
      } else {
        // never past the next discontinuity (nor past te when te is one)
        simbody_advance(s, te, at_break ? te : b);
      }
      if (at_break) {
        s->clamp_t = INFINITY;
        if (start_integrator(s) != DYN_OK) throw std::runtime_error(s->err.message);
      }
      if (te == tout) break;
      t = te;
    }
    s->clamp_t = INFINITY;
    S.sys.realize(S.state, Stage::Position);  // paths below; queries realize what they need
  } catch (const std::exception &e) {
    bool cb = s->callback_failed;
    s->clamp_t = INFINITY;
    restore();
    start_integrator(s);
    char st[512], why[512];
    describe_state(s, st, sizeof st);
    return sim_fail(s, cb ? DYN_ERR_CALLBACK : DYN_ERR_STEP,
                    "integration from t = %.9g s failed: %s; state: %s (deg, deg/s)", t0,
                    dyn::engine_reason(e.what(), why, sizeof why), st);
  }
  // conditional path points that switched on or off during the step
  // (docs/formats.md#msl-path-points: counted)
  if (!s->zix.empty()) {
    const double *q = dyn::state_q(S, S.state);
    s->active_points.resize(S.mm->nmuscle, -1);
    for (int im = 0; im < S.mm->nmuscle; im++) {
      const int n = S.eval_path(S.state, im, q).n;
      if (s->active_points[im] >= 0 && n != s->active_points[im]) {
        s->warnings[DYN_WARN_PATH_SWITCH]++;
      }
      s->active_points[im] = n;
    }
  }
  if (s->def.enforce_ranges) {
    dyn_status st = check_ranges(s);
    if (st != DYN_OK) return st;
  }
  return DYN_OK;
}

dyn_status dyn_sim_get_q(const dyn_sim *s, double *q, int nq) {
  if (!s || !q || nq != s->m->mm.nq) return DYN_ERR_BAD_ARG;
  dyn::get_state_q(*s->S, q);
  return DYN_OK;
}

dyn_status dyn_sim_get_u(const dyn_sim *s, double *u, int nq) {
  if (!s || !u || nq != s->m->mm.nq) return DYN_ERR_BAD_ARG;
  dyn::get_state_u(*s->S, u);
  return DYN_OK;
}

dyn_status dyn_sim_get_udot(dyn_sim *s, double *udot, int nq) {
  if (!s || !udot || nq != s->m->mm.nq) return DYN_ERR_BAD_ARG;
  DYN_SHIM_TRY
  s->S->sys.realize(s->S->state, Stage::Acceleration);
  const Vector &ud = s->S->state.getUDot();
  for (int i = 0; i < nq; i++) udot[i] = ud[s->S->q_uindex[i]];
  return DYN_OK;
  DYN_SHIM_CATCH(&s->err)
}

dyn_status dyn_sim_set_q(dyn_sim *s, const double *q, int nq) {
  if (!s || !q || nq != s->m->mm.nq) return DYN_ERR_BAD_ARG;
  dyn::set_state_q(*s->S, q);
  return start_integrator(s);
}

dyn_status dyn_sim_set_u(dyn_sim *s, const double *u, int nq) {
  if (!s || !u || nq != s->m->mm.nq) return DYN_ERR_BAD_ARG;
  dyn::set_state_u(*s->S, u);
  return start_integrator(s);
}

static dyn_status set_z(dyn_sim *s, const double *v, int n, int off) {
  if (!s || !v || n != s->m->mm.nmuscle || s->zix.empty()) return DYN_ERR_BAD_ARG;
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
  for (size_t im = 0; im < s->zix.size(); im++) {
    const dyn_path &pe = S.eval_path(S.state, (int)im, q);
    double lm = 0;
    dyn_muscle_eq_info info;
    double a = std::min(1.0, std::max(0.0, (double)z[s->zix[im]]));
    // DYN_EQUILIBRIUM_PIPELINE: balance with the file's passive curve where that has a clean
    // root (a taut tendon and |residual| <= 1e-8 F0), else fall back to the dynamics' own law
    dyn_muscle_params &p = s->params[im];
    const bool want_file =
        s->def.equilibrium == DYN_EQUILIBRIUM_PIPELINE && p.law == DYN_MUSCLE_SIMM4;
    p.eq_file_passive = want_file && p.passive;
    dyn_status st = DYN_OK;
    if (p.eq_file_passive) {
      dyn_error e2;
      st = dyn_muscle_calc_equilibrium(&p, pe.length, a, &lm, &info, &e2);
      if (st != DYN_OK || info.kind != DYN_EQ_TAUT ||
          !(std::fabs(info.residual_N) <= 1e-8 * p.F0_N)) {
        p.eq_file_passive = 0;
      }
    }
    if (want_file && !p.eq_file_passive) s->warnings[DYN_WARN_EQUILIBRIUM_FALLBACK]++;
    if (!p.eq_file_passive) {
      st = dyn_muscle_calc_equilibrium(&p, pe.length, a, &lm, &info, &s->err);
    }
    if (st != DYN_OK) return st;
    if (info.kind != DYN_EQ_TAUT) s->warnings[DYN_WARN_FIBER_CLAMP]++;
    z[s->zix[im] + 1] = lm;
  }
  S.sys.realize(S.state, Stage::Position);
  return s->ts || s->cv ? start_integrator(s) : DYN_OK;
  DYN_SHIM_CATCH(&s->err)
}

dyn_status dyn_sim_get_muscle_states(dyn_sim *s, dyn_muscle_state *ms, int n) {
  if (!s || !ms || n != s->m->mm.nmuscle) return DYN_ERR_BAD_ARG;
  if (s->zix.empty()) {
    memset(ms, 0, sizeof *ms * (size_t)n);
    return DYN_OK;
  }
  DYN_SHIM_TRY
  dyn::System &S = *s->S;
  S.sys.realize(S.state, Stage::Acceleration);
  const Vector &z = S.forces.getZ(S.state);
  for (int im = 0; im < n; im++) {
    const MuscleCache &c = Value<MuscleCache>::downcast(S.forces.getCacheEntry(S.state, s->cacheix[im]));
    ms[im].e = c.e;
    ms[im].a = z[s->zix[im]];
    ms[im].lm = z[s->zix[im] + 1];
    ms[im].vm = c.lmdot;
    ms[im].lmt = c.lmt;
    ms[im].F = c.F;
  }
  return DYN_OK;
  DYN_SHIM_CATCH(&s->err)
}

dyn_status dyn_sim_calc_reaction(dyn_sim *s, int ij, dyn_reaction *out, double *muscle_part,
                                 int nmuscle) {
  if (!s || !out || ij < 0 || ij >= s->m->mm.njoint ||
      (muscle_part && nmuscle != s->m->mm.nmuscle)) {
    return DYN_ERR_BAD_ARG;
  }
  DYN_SHIM_TRY
  dyn::System &S = *s->S;
  S.sys.realize(S.state, Stage::Acceleration);
  std::vector<double> q(S.mm->nq + 1), F(S.mm->nmuscle, 0.0);
  dyn::get_state_q(S, q.data());
  for (size_t im = 0; im < s->cacheix.size(); im++) {
    F[im] = Value<MuscleCache>::downcast(S.forces.getCacheEntry(S.state, s->cacheix[im])).get().F;
  }
  std::vector<dyn_segment_load> loads(s->def.load ? s->def.nload : 0);
  if (!loads.empty() &&
      s->def.load(S.state.getTime(), (int)loads.size(), loads.data(), s->def.user_data) != 0) {
    return sim_fail(s, DYN_ERR_CALLBACK, "the load callback returned non-zero");
  }
  dyn::joint_reaction(S, S.state, ij, q.data(), F.empty() ? nullptr : F.data(), out, muscle_part,
                      loads.empty() ? nullptr : loads.data(), (int)loads.size());
  return DYN_OK;
  DYN_SHIM_CATCH(&s->err)
}

dyn_status dyn_sim_get_moment_arms(dyn_sim *s, double *r, int nmuscle, int nq) {
  if (!s || !r || nmuscle != s->m->mm.nmuscle || nq != s->m->mm.nq) {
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
