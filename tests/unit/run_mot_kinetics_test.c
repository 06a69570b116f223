/* run_mot_kinetics_test.c -- a .mot kinetics file (docs/formats.md#ktx-layout: the suffix decides
 * the format) drives the same inverse-dynamics run as the lab's .ktx: the data of data/inverse.ktx
 * written as a SIMM motion WITHOUT a time column, whose rows are spread over its `range` line
 * (docs/formats.md#mot-data-and-range: row i at r0 + i (r1 - r0) / (n - 1)), gives the same
 * torques. Exact up to the printed digits of the copied data (the .ktx has 6 decimals; %.10g here
 * keeps them): 1e-9 N m. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim_tools.h"

int main(void) {
  char dir[] = "/tmp/dyn_motkinXXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  char jnt[4096], mot[4200], par[4200];
  CHECK(realpath("models/kick/kick.jnt", jnt) != NULL);
  dyn_ktx k;
  dyn_error err;
  CHECK_STATUS(dyn_ktx_read("data/inverse.ktx", NULL, 0, &k, &err), DYN_OK);
  snprintf(mot, sizeof mot, "%s/angles.mot", dir);
  FILE *f = fopen(mot, "w");
  int it = 0, ih = 1, ik = 2; /* time hip_flexion_gcv_10 knee_flexion_gcv_10 ... */
  CHECK(!strcmp(k.names[it], "time") && !strcmp(k.names[ih], "hip_flexion_gcv_10"));
  fprintf(f, "name angles\ndatacolumns 2\ndatarows %d\nrange %.10g %.10g\nendheader\n"
             "hip_flexion_gcv_10 knee_flexion_gcv_10\n", k.nframes, k.data[it],
          k.data[(size_t)(k.nframes - 1) * k.ncol + it]);
  for (int r = 0; r < k.nframes; r++) {
    fprintf(f, "%.10g %.10g\n", k.data[(size_t)r * k.ncol + ih], k.data[(size_t)r * k.ncol + ik]);
  }
  fclose(f);
  snprintf(par, sizeof par, "%s/p.txt", dir);
  f = fopen(par, "w");
  fprintf(f, "joint_file %s\nkinetics_file %s\noutput_motion_file none\n", jnt, mot);
  fclose(f);
  dyn_run_def d = dyn_run_def_default();
  d.output_dir = dir;
  dyn_run_result a, b;
  CHECK_STATUS(dyn_run_params("data/params_inverse.txt", &d, &a, &err), DYN_OK);
  CHECK_STATUS(dyn_run_params(par, &d, &b, &err), DYN_OK);
  if (err.code) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  CHECK(a.inverse && b.inverse && a.nrow == b.nrow);
  const char *cols[] = {"time", "hip_flexion_torque", "knee_flexion_torque"};
  for (int c = 0; c < 3 && a.nrow == b.nrow; c++) {
    int ca = dyn_motion_find_column(&a.motion, cols[c]), cb = dyn_motion_find_column(&b.motion, cols[c]);
    CHECK(ca >= 0 && cb >= 0);
    for (int r = 0; ca >= 0 && cb >= 0 && r < a.nrow; r++) {
      CHECK_NEAR(b.motion.data[(size_t)r * b.motion.ncol + cb],
                 a.motion.data[(size_t)r * a.motion.ncol + ca], 1e-9, 0);
    }
  }
  dyn_run_result_free(&a);
  dyn_run_result_free(&b);
  dyn_ktx_free(&k);
  if (check_remove_dir(dir) != 0) fprintf(stderr, "could not remove %s\n", dir);
  return check_summary();
}
