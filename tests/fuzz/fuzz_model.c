/* fuzz_model.c -- libFuzzer target past the readers: a fuzzed .jnt/.msl pair is assembled
 * into a model (dyn_model_load) and, when that succeeds, simulated for 10 ms (dyn_sim_create +
 * dyn_sim_step). The input is the joint file, then a line "%%msl", then the muscle file (no such
 * line: no muscles). Any crash, sanitizer report or hang is a bug; refusals are fine. */
#include "dynsim.h"
#include "fuzz_common.h"

static char fuzz_msl_[300];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static const char sep[] = "\n%%msl\n";
  size_t cut = size;
  for (size_t i = 0; i + sizeof sep - 1 <= size; i++) {
    if (!memcmp(data + i, sep, sizeof sep - 1)) {
      cut = i;
      break;
    }
  }
  const char *msl = NULL;
  if (cut < size) {
    const char *mp = fuzz_write_input(data + cut + sizeof sep - 1, size - cut - (sizeof sep - 1),
                                      ".msl");
    if (!mp) return 0;
    snprintf(fuzz_msl_, sizeof fuzz_msl_, "%s.msl", mp);
    if (rename(mp, fuzz_msl_) != 0) abort();
    msl = fuzz_msl_;
  }
  const char *jnt = fuzz_write_input(data, cut, ".jnt");
  if (!jnt) return 0;
  dyn_error err;
  dyn_model *m = dyn_model_load(jnt, msl, &err);
  if (!m) {
    if (err.code == DYN_OK) abort(); /* a failure must say why */
    return 0;
  }
  dyn_sim_def def = dyn_sim_def_default();
  def.max_step_s = 0.001;
  dyn_sim *s = dyn_sim_create(m, &def, &err);
  if (s) {
    dyn_sim_step(s, 0.01);
    dyn_sim_destroy(s);
  } else if (err.code == DYN_OK) {
    abort();
  }
  dyn_model_destroy(m);
  return 0;
}
