/* fuzz_jnt.c -- libFuzzer target for dyn_jnt_read (src/io/jnt_read.c). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fuzz_write_input(data, size, ".jnt");
  if (!path) return 0;
  dyn_jnt_file j;
  dyn_error err;
  if (dyn_jnt_read(path, &j, &err) != DYN_OK) fuzz_check_zeroed(&j, sizeof j);
  dyn_jnt_free(&j);
  return 0;
}
