/* fuzz_msl.c -- libFuzzer target for dyn_msl_read (src/io/msl_read.c). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fuzz_write_input(data, size, ".msl");
  if (!path) return 0;
  dyn_msl_file m;
  dyn_error err;
  if (dyn_msl_read(path, &m, &err) != DYN_OK) fuzz_check_zeroed(&m, sizeof m);
  dyn_msl_free(&m);
  return 0;
}
