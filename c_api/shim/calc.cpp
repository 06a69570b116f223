// calc.cpp -- the engine of the model-level calc functions (dyn_model_engine, src/model/
// handle.h): a Simbody system posed at one state, its kinetic energy and station velocities.
// The calc functions themselves (checks, loops, outputs) are src/model/calc_api.c.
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

}  // namespace

namespace dyn {
const dyn_model_engine calc_engine = {pose, release, kinetic_energy, station_velocity};
}
