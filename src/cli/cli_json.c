/* cli_json.c -- the JSON output helpers of `describe --json` and `geometry --json`. */
#include <math.h>
#include <stdio.h>

#include "cli.h"

void cli_json_str(const char *s) {
  putchar('"');
  for (; s && *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\') printf("\\%c", c);
    else if (c < 0x20) printf("\\u%04x", c);
    else putchar(c);
  }
  putchar('"');
}

void cli_json_num(double v) {
  if (isfinite(v)) printf("%.10g", v);
  else printf("null");
}
