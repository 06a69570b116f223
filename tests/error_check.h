/* error_check.h -- the one assertion of the bad-input tests (STYLE T6): a reader, loader or
 * run returned `got` with detail `e`; it must be status `code`, at 1-based `line` of a file whose
 * name contains `file` (Nullable: not checked), with `msg` in the message. On a mismatch the
 * whole error is printed with `what` (the input), since the CHECK lines name this header. */
#ifndef DYN_TESTS_ERROR_CHECK_H
#define DYN_TESTS_ERROR_CHECK_H

#include "check.h"
#include "dynsim.h"

static void check_error(const char *what, dyn_status got, const dyn_error *e, dyn_status code,
                        const char *file, int line, const char *msg) {
  CHECK_STATUS(got, code);
  CHECK(e->code == code);
  CHECK(e->line == line);
  CHECK_STR_CONTAINS(e->message, msg);
  if (file) CHECK_STR_CONTAINS(e->file, file);
  if (got != code || e->code != code || e->line != line || !strstr(e->message, msg) ||
      (file && !strstr(e->file, file))) {
    fprintf(stderr, "  %s: got %s %s:%d: %s (expected %s at line %d)\n", what,
            dyn_status_name(got), e->file, e->line, e->message, dyn_status_name(code), line);
  }
}

#endif
