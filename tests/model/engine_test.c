/* engine_test.c -- src/common/engine.c: the one-line reason of an engine exception's text, on
 * hand-written texts in Simbody's layout and others. */
#include <string.h>

#include "check.h"
#include "common/dyn_internal.h"

int main(void) {
  char buf[64];
  const char *simtk =
      "SimTK Exception thrown at State.cpp:123:\n"
      "  Error detected by Simbody method State::getQ(): the stage is too low  \n"
      "  (Required condition 'stage >= Model' was not met.)\n";
  CHECK(strcmp(dyn_engine_reason(simtk, buf, sizeof buf), "the stage is too low") == 0);
  /* "Error detected by" without ": " on its line: that line */
  const char *nocolon = "SimTK Exception thrown at x.cpp:1:\nError detected by Foo\nmore: here";
  CHECK(strcmp(dyn_engine_reason(nocolon, buf, sizeof buf), "Error detected by Foo") == 0);
  /* a SimTK text without the phrase: its second line */
  CHECK(strcmp(dyn_engine_reason("SimTK Exception at a:1\n  why it failed\nrest", buf,
                                 sizeof buf), "why it failed") == 0);
  /* any other text: its first line, trimmed */
  CHECK(strcmp(dyn_engine_reason("  bad_alloc \nsecond", buf, sizeof buf), "bad_alloc") == 0);
  CHECK(strcmp(dyn_engine_reason(NULL, buf, sizeof buf), "") == 0);
  /* truncated to the buffer: n - 1 characters and the terminator */
  char small[5];
  CHECK(strcmp(dyn_engine_reason("abcdefgh", small, sizeof small), "abcd") == 0);
  return check_summary();
}
