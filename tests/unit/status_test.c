/* status_test.c -- every status code has a distinct name and sentence; version agrees;
 * dynsim.h and dynsim_io.h compile on their own (this file includes nothing else first). */
#include "dynsim.h"
#include "dynsim_io.h"
#include "check.h"

int main(void) {
  CHECK(dyn_version_number() == DYN_VERSION_NUMBER);
  CHECK(!strcmp(dyn_version_string(), DYN_VERSION_STRING));
  int codes[] = {
#define X_(name, value, text) value,
      DYN_STATUS_LIST(X_)
#undef X_
  };
  int n = (int)(sizeof codes / sizeof codes[0]);
  for (int i = 0; i < n; i++) {
    CHECK(codes[i] == i); /* published values are dense and never renumbered */
    CHECK(strcmp(dyn_status_string((dyn_status)i), "unknown status") != 0);
    for (int j = 0; j < i; j++) {
      CHECK(strcmp(dyn_status_string((dyn_status)i), dyn_status_string((dyn_status)j)) != 0);
    }
  }
  CHECK(!strcmp(dyn_status_string((dyn_status)999), "unknown status"));
  CHECK(!strcmp(dyn_status_name(DYN_ERR_PARSE), "DYN_ERR_PARSE"));
  dyn_error e;
  dyn_error_clear(&e);
  CHECK(e.code == DYN_OK && e.line == 0 && e.file[0] == 0);
  dyn_error_clear(NULL);
  return check_summary();
}
