/* fuzz_mot.c -- libFuzzer target for dyn_motion_read; a motion that reads is written with
 * dyn_motion_write and read back, and must come back with the same shape (F5 round trip). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fuzz_write_input(data, size, ".mot");
  if (!path) return 0;
  dyn_motion m;
  dyn_error err;
  if (dyn_motion_read(path, &m, &err) != DYN_OK) {
    fuzz_check_zeroed(&m, sizeof m);
    return 0;
  }
  if (dyn_motion_write(fuzz_out_, &m, 0.01, &err) == DYN_OK) {
    dyn_motion r;
    if (dyn_motion_read(fuzz_out_, &r, &err) != DYN_OK) abort();
    if (r.ncol != m.ncol || r.nrow != m.nrow) abort();
    for (int c = 0; c < m.ncol; c++) {
      if (strcmp(r.colnames[c], m.colnames[c])) abort();
    }
    dyn_motion_free(&r);
    unlink(fuzz_out_);
  }
  dyn_motion_free(&m);
  return 0;
}
