// model.cpp -- dyn_model_load and dyn_model_destroy: read the files (src/model/query.c), fit
// GCV functions (gcv.cpp), resolve the model in C (src/model/resolve.c), then assemble a Simbody
// system once to catch engine-level problems. The query functions are src/model/query.c.
#include "internal.hpp"

namespace {

// GCV functions (begingcvspline, gcv_spline excitations) are fitted at load
// (docs/model.md#gcv-smoothing)
dyn_status fit_gcv(dyn_function *fs, int nf, const char *path, dyn_error *err) {
  for (int i = 0; i < nf; i++) {
    if (fs[i].kind != DYN_FUNC_GCV) continue;
    dyn_error e2;
    dyn_status st = dyn_function_fit_gcv(&fs[i], fs[i].cutoff_hz, &e2);
    if (st != DYN_OK) return dyn_error_set(err, st, path, fs[i].line, "GCV spline: %s", e2.message);
  }
  return DYN_OK;
}

dyn_status read_and_resolve(dyn_model *m, const char *jnt_path, const char *msl_path,
                            dyn_error *err) {
  dyn_status st = dyn_model_read_files(m, jnt_path, msl_path, err);
  if (st == DYN_OK) st = fit_gcv(m->jnt.functions, m->jnt.nfunction, m->jnt.path, err);
  if (st == DYN_OK) st = fit_gcv(m->msl.functions, m->msl.nfunction, m->msl.path, err);
  if (st == DYN_OK) st = dyn_mmodel_resolve(&m->mm, &m->jnt, m->has_msl ? &m->msl : nullptr, err);
  return st;
}

}  // namespace

extern "C" {

dyn_model *dyn_model_load(const char *jnt_path, const char *msl_path, dyn_error *err) {
  dyn_error_clear(err);
  if (!jnt_path) {
    dyn_error_set(err, DYN_ERR_BAD_ARG, nullptr, 0, "dyn_model_load: jnt_path is NULL");
    return nullptr;
  }
  dyn_model *m = nullptr;
  try {
    m = new dyn_model();
    m->engine = &dyn::calc_engine;
    if (read_and_resolve(m, jnt_path, msl_path, err) == DYN_OK) {
      auto S = dyn::build_system(m, true);  // assemble once: Simbody-level problems at load
      dyn::finish_system(*S);
      return m;
    }
  } catch (const std::exception &) {
    // the engine's own text (SimTK file names, origin-shifted numbers) means nothing to a user
    // and never reaches a message; the readers and src/model check what they can name first
    dyn_error_set(err, DYN_ERR_MODEL, jnt_path, 0,
                  "expected a model the dynamics engine can assemble, found one it refuses "
                  "(no segment, joint or gencoord check of dynsim failed; please report the "
                  "file)");
  } catch (...) {
    dyn_error_set(err, DYN_ERR_INTERNAL, jnt_path, 0, "unknown exception while loading");
  }
  dyn_model_destroy(m);
  return nullptr;
}

void dyn_model_destroy(dyn_model *m) {
  if (!m) return;
  dyn_model_free_contents(m);
  delete m;
}

}  // extern "C"
