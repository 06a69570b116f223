/* engine.c -- the one-line reason inside a multibody-engine exception's text (Simbody's
 * "SimTK Exception thrown at file:line / Error detected by method: reason / (Required condition
 * ...)" becomes "reason"), so no engine source location or multi-line dump reaches a user's
 * message (c_api/shim/internal.hpp, DYN_SHIM_CATCH). Plain string work; no Simbody. */
#include <string.h>

#include "common/dyn_internal.h"

const char *dyn_engine_reason(const char *what, char *buf, size_t n) {
  if (!what) what = "";
  const char *r = what;
  if (strncmp(what, "SimTK Exception", 15) == 0) {
    const char *d = strstr(what, "Error detected by");
    const char *c = d ? strstr(d, ": ") : NULL;
    const char *nl = d ? strchr(d, '\n') : NULL;
    if (c && (!nl || c < nl)) {
      r = c + 2;
    } else if (d) {
      r = d;
    } else {
      const char *first = strchr(what, '\n');
      r = first ? first + 1 : what;
    }
  }
  while (*r == ' ' || *r == '\t' || *r == '\n') r++;
  size_t k = 0;
  for (; r[k] && r[k] != '\n' && k + 1 < n; k++) buf[k] = r[k];
  while (k > 0 && (buf[k - 1] == ' ' || buf[k - 1] == '\t')) k--;
  if (n) buf[k] = 0;
  return buf;
}
