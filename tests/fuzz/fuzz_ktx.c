/* fuzz_ktx.c -- libFuzzer target for dyn_ktx_read (with two segment names, so 6- and 3-wide
 * elements occur), dyn_ktx_classify on every element name, and the write -> read round trip. */
#include "fuzz_common.h"

static const char *const segs[] = {"ground", "foot"};
static const char *const gcs[] = {"hip", "hip_flexion", "knee"};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fuzz_write_input(data, size, ".ktx");
  if (!path) return 0;
  dyn_ktx k;
  dyn_error err;
  if (dyn_ktx_read(path, segs, 2, &k, &err) != DYN_OK) {
    fuzz_check_zeroed(&k, sizeof k);
    return 0;
  }
  for (int i = 0; i < k.nelements; i++) {
    dyn_ktx_element e = dyn_ktx_classify(k.names[i], gcs, 3, segs, 2);
    if (e.quantity == DYN_KTX_SEG_FORCE && k.width[i] != 6) abort();
  }
  if (dyn_ktx_write(fuzz_out_, &k, &err) == DYN_OK) {
    dyn_ktx r;
    if (dyn_ktx_read(fuzz_out_, segs, 2, &r, &err) != DYN_OK) abort();
    if (r.nframes != k.nframes || r.ncol != k.ncol || r.nelements != k.nelements) abort();
    dyn_ktx_free(&r);
    unlink(fuzz_out_);
  }
  dyn_ktx_free(&k);
  return 0;
}
