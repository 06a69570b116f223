// model.cpp -- the model handle's engine (dyn_model_engine, src/model/handle.h) over Simbody:
// a system posed at one state, its kinetic energy and station velocities, the GCV fit and the
// trial assembly at load, inverse dynamics (inverse.cpp); and dyn_model_load over it. Loading,
// the queries and the calc functions themselves are C (src/model/query.c, calc_api.c).
#include "internal.hpp"

using namespace SimTK;

namespace {

dyn_status pose(const dyn_model *m, const double *q, const double *u, void **out,
                const dyn_mkin **K, dyn_error *err) {
  *out = nullptr;
  DYN_SHIM_TRY
  auto S = dyn::build_system(m, false);
  dyn::finish_system(*S);
  dyn::set_state_q(*S, q);
  S->sys.realize(S->state, Stage::Position);
  if (u) {
    dyn::set_state_u(*S, u);
    S->sys.realize(S->state, Stage::Velocity);
  }
  *K = &S->kin(S->state, q);  // paths and poses use the engine's body poses, as a sim does
  *out = S.release();
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

void release(void *pose) { delete static_cast<dyn::System *>(pose); }

dyn_status kinetic_energy(void *pose, double *ke, dyn_error *err) {
  DYN_SHIM_TRY
  const dyn::System &S = *static_cast<dyn::System *>(pose);
  *ke = S.matter.calcKineticEnergy(S.state);
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

dyn_status station_velocity(void *pose, int s, const double ch[3], double v[3], dyn_error *err) {
  DYN_SHIM_TRY
  const dyn::System &S = *static_cast<dyn::System *>(pose);
  const Vec3 vG = S.matter.getMobilizedBody(S.mobod[s])
                      .findStationVelocityInGround(S.state, Vec3(ch[0], ch[1], ch[2]));
  for (int i = 0; i < 3; i++) v[i] = vG[i];
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}

// assemble once: Simbody-level problems at load (the message: src/model/query.c); the system
// is the one the model's inverse calls then borrow (inverse.cpp), so a run's inverse dynamics
// does not build it again
dyn_status assemble(const dyn_model *m, void **spare) {
  if (spare) *spare = nullptr;
  try {
    void *I = dyn::inverse_make(m);
    if (spare) {
      *spare = I;
    } else {
      dyn::inverse_free(I);
    }
    return DYN_OK;
  } catch (const std::exception &) {
    return DYN_ERR_MODEL;
  } catch (...) {
    return DYN_ERR_INTERNAL;
  }
}

const dyn_model_engine engine = {pose,
                                 release,
                                 kinetic_energy,
                                 station_velocity,
                                 dyn_function_fit_gcv,
                                 assemble,
                                 dyn::inverse_open,
                                 dyn::inverse_close,
                                 dyn::inverse_free,
                                 dyn::inverse_frame,
                                 dyn::inverse_reactions};

}  // namespace

extern "C" dyn_model *dyn_model_load(const char *jnt_path, const char *msl_path, dyn_error *err) {
  return dyn_model_load_with(&engine, jnt_path, msl_path, err);
}
