/* fuzz_params.c -- libFuzzer target for dyn_params_read (src/io/params.c). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fuzz_write_input(data, size, ".txt");
  if (!path) return 0;
  dyn_params p;
  dyn_error err;
  if (dyn_params_read(path, &p, &err) != DYN_OK) fuzz_check_zeroed(&p, sizeof p);
  dyn_params_free(&p);
  return 0;
}
