/* run_reference_test.c -- the bundled lab runs against their stored references (STYLE T5):
 * dyn_run_params(data/params_inverse.txt) vs tests/regression/reference/std_inverse.mot and
 * data/params_forward.txt vs std_forward.mot, column by column within the per-column
 * tolerances of the .tol file beside each reference (its comments say why). The references are
 * rebuilt by scripts/make_regression_refs.sh; a changed reference is reviewed as a diff. This
 * is a regression net, not a correctness check: the physics is checked in tests/analytic. */
#define _DEFAULT_SOURCE
#include <fnmatch.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim_tools.h"

static double tolerance(const char *tolfile, const char *col) {
  FILE *f = fopen(tolfile, "r");
  char pat[256];
  double tol = NAN;
  char line[512];
  while (f && fgets(line, sizeof line, f)) {
    if (line[0] == '#' || line[0] == '\n') continue;
    if (sscanf(line, "%255s %lf", pat, &tol) == 2 && fnmatch(pat, col, 0) == 0) break;
    tol = NAN;
  }
  if (f) fclose(f);
  return tol;
}

static void compare(const char *params, const char *ref, const char *tolfile, const char *dir) {
  dyn_run_def d = dyn_run_def_default();
  d.output_dir = dir;
  dyn_run_result res;
  dyn_error err;
  CHECK_STATUS(dyn_run_params(params, &d, &res, &err), DYN_OK);
  dyn_motion m;
  CHECK_STATUS(dyn_motion_read(ref, &m, &err), DYN_OK);
  /* the reference's columns first, unchanged; after them only the Pipeline-named reaction
   * columns added later (<child>_joint_force_* / _joint_torque_*, docs/formats.md#output-motion) */
  CHECK(res.motion.ncol >= m.ncol && res.motion.nrow == m.nrow);
  for (int c = m.ncol; c < res.motion.ncol; c++) {
    CHECK(strstr(res.motion.colnames[c], "_joint_force_") ||
          strstr(res.motion.colnames[c], "_joint_torque_"));
  }
  const int nc = res.motion.ncol;
  int worst_col = -1;
  double worst = 0;
  for (int c = 0; c < m.ncol && res.motion.ncol >= m.ncol && res.motion.nrow == m.nrow; c++) {
    CHECK(!strcmp(m.colnames[c], res.motion.colnames[c]));
    double tol = tolerance(tolfile, m.colnames[c]);
    CHECK(isfinite(tol));
    for (int r = 0; r < m.nrow; r++) {
      double a = res.motion.data[(size_t)r * nc + c], b = m.data[(size_t)r * m.ncol + c];
      if (!(fabs(a - b) <= tol)) {
        fprintf(stderr, "%s: column %s row %d: %.10g vs reference %.10g (tol %g)\n", ref,
                m.colnames[c], r, a, b, tol);
        CHECK(0);
        break;
      }
      if (fabs(a - b) / (tol > 0 ? tol : 1) > worst) {
        worst = fabs(a - b) / (tol > 0 ? tol : 1);
        worst_col = c;
      }
    }
  }
  printf("%s: %d columns x %d rows, worst |diff|/tol %.3g (%s)\n", ref, m.ncol, m.nrow, worst,
         worst_col >= 0 ? m.colnames[worst_col] : "-");
  dyn_motion_free(&m);
  dyn_run_result_free(&res);
}

int main(void) {
  char dir[] = "/tmp/dyn_refXXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  compare("data/params_inverse.txt", "tests/regression/reference/std_inverse.mot",
          "tests/regression/reference/std_inverse.tol", dir);
  compare("data/params_forward.txt", "tests/regression/reference/std_forward.mot",
          "tests/regression/reference/std_forward.tol", dir);
  if (check_remove_dir(dir) != 0) fprintf(stderr, "could not remove %s\n", dir);
  return check_summary();
}
