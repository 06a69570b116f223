/* fuzz_run.c -- libFuzzer target past the readers: a fuzzed params file is run
 * (dyn_run_params) against the kick model (models/kick/kick.jnt + kick.msl, given as the run's
 * model and muscles), outputs into a private directory. Inputs whose run would be long (more
 * than 0.2 s of simulated time) or that name a kinetics file (a fuzzed path could be any file
 * on the machine) are skipped after reading; everything else must end in DYN_OK or a
 * refusal with a reason, without a crash, sanitizer report or hang. */
#include <sys/stat.h>

#include "dynsim.h"
#include "dynsim_tools.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fuzz_write_input(data, size, ".txt");
  if (!path) return 0;
  dyn_params p;
  dyn_error err;
  if (dyn_params_read(path, &p, &err) != DYN_OK) return 0;
  int skip = p.kinetics_file != NULL || p.end_time_s - p.start_time_s > 0.2;
  dyn_params_free(&p);
  if (skip) return 0;
  static char outdir[300];
  if (!outdir[0]) {
    snprintf(outdir, sizeof outdir, "%s.out", path);
    mkdir(outdir, 0755);
  }
  dyn_run_def def = dyn_run_def_default();
  def.model_jnt = DYN_SOURCE_DIR "/models/kick/kick.jnt";
  def.muscle_file = DYN_SOURCE_DIR "/models/kick/kick.msl";
  def.output_dir = outdir;
  dyn_run_result res;
  dyn_status st = dyn_run_params(path, &def, &res, &err);
  if (st != DYN_OK && err.code == DYN_OK) abort(); /* a failure must say why */
  if (st == DYN_OK) dyn_run_result_free(&res);
  return 0;
}
