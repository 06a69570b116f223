/* fuzz_common.h -- shared part of the libFuzzer targets tests/fuzz/fuzz_<format>.c: the input
 * bytes are written to a per-process temporary file and the reader is called on its path.
 *
 * Inputs containing "include" are skipped: a fuzzed `#include "/dev/stdin"` (or a FIFO)
 * would block the preprocessor on a file outside the input, which is not a reader bug.
 * The temporary path is process-global state, acceptable in a test harness (not library). */
#ifndef DYN_FUZZ_COMMON_H
#define DYN_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dynsim_io.h"

static char fuzz_path_[256];
static char fuzz_out_[256];

/* file name with the given suffix (the suffix matters to nobody but keeps files tidy) */
static const char *fuzz_write_input(const uint8_t *data, size_t size, const char *suffix) {
  if (size >= 7) {
    for (size_t i = 0; i + 7 <= size; i++) {
      if (!memcmp(data + i, "include", 7)) return NULL;
    }
  }
  if (!fuzz_path_[0]) {
    const char *dir = getenv("TMPDIR");
    snprintf(fuzz_path_, sizeof fuzz_path_, "%s/dynsim_fuzz_%ld%s", dir && dir[0] ? dir : "/tmp",
             (long)getpid(), suffix);
    snprintf(fuzz_out_, sizeof fuzz_out_, "%s/dynsim_fuzz_%ld_out%s",
             dir && dir[0] ? dir : "/tmp", (long)getpid(), suffix);
  }
  FILE *fp = fopen(fuzz_path_, "wb");
  if (!fp) abort();
  if (size && fwrite(data, 1, size, fp) != size) abort();
  if (fclose(fp) != 0) abort();
  return fuzz_path_;
}

/* a failed reader must leave its struct zeroed (dynsim_io.h contract) */
static void fuzz_check_zeroed(const void *p, size_t n) {
  const unsigned char *b = p;
  for (size_t i = 0; i < n; i++) {
    if (b[i]) abort();
  }
}

#endif
