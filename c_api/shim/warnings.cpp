// warnings.cpp -- the model's reader warnings (dynsim_model.h: dyn_model_warning_count,
// dyn_model_warning): the joint file's list, then the muscle file's.
#include "internal.hpp"

extern "C" int dyn_model_warning_count(const dyn_model *m) {
  if (!m) return 0;
  return m->jnt.nwarning + (m->has_msl ? m->msl.nwarning : 0);
}

extern "C" dyn_status dyn_model_warning(const dyn_model *m, int i, const char **file, int *line,
                                        const char **text) {
  if (!m || i < 0 || i >= dyn_model_warning_count(m)) return DYN_ERR_BAD_ARG;
  const dyn_read_warning *w =
      i < m->jnt.nwarning ? &m->jnt.warning_list[i] : &m->msl.warning_list[i - m->jnt.nwarning];
  if (file) *file = w->file;
  if (line) *line = w->line;
  if (text) *text = w->text;
  return DYN_OK;
}
