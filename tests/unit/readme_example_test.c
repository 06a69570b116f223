/* readme_example_test.c -- the C example of README.md, verbatim between the markers
 * (tests/cli/readme.sh checks that the README still shows exactly this code; STYLE T8). */
/* README-EXAMPLE-BEGIN */
#include <stdio.h>
#include "dynsim.h"

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", "data/kick_nominal.msl", &err);
  if (!m) { fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message); return 2; }
  double q0[2] = {-25 / 57.29578, 100 / 57.29578};   /* hip_flexion, knee_flexion, rad */
  dyn_sim_def def = dyn_sim_def_default();            /* CVODE, accuracy 1e-6 */
  def.q0 = q0;
  dyn_sim *s = dyn_sim_create(m, &def, &err);
  while (s && dyn_sim_time_s(s) < 0.4 - 1e-9) {       /* the kick's first 0.4 s */
    if (dyn_sim_step(s, 0.01) != DYN_OK) { fprintf(stderr, "%s\n", dyn_sim_error(s)->message); break; }
  }
  double q[2] = {0, 0};
  if (s) dyn_sim_get_q(s, q, 2);
  printf("hip %.1f deg, knee %.1f deg\n", q[0] * 57.29578, q[1] * 57.29578);
  dyn_sim_destroy(s);                                  /* NULL is fine */
  dyn_model_destroy(m);
  return s ? 0 : 3;
}
/* README-EXAMPLE-END */
