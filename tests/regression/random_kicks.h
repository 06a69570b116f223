/* random_kicks.h -- the seeded generator of held-out kicks (issue 11): pulses for rect_fem,
 * glut_max2 and med_gas drawn uniformly from the boxes below, and the target motion made by a
 * forward run of data/params_forward.txt (its model, start state and time step) with them.
 * Used by tests/regression/optimize_heldout_test.c and benchmarks/optimize_heldout.c; header
 * only, so both build it the same way.
 *
 *   muscle      onset (s)    duration (s)   level
 *   rect_fem    0 - 0.10     0.15 - 0.35    0.5 - 1
 *   glut_max2   0.20 - 0.45  0.20 - 0.40    0.3 - 1
 *   med_gas     0 - 0.15     0.40 - 0.80    0.4 - 1
 */
#ifndef DYN_RANDOM_KICKS_H
#define DYN_RANDOM_KICKS_H

#include <stdint.h>
#include <stdio.h>

#include "dynsim_optimize.h"

static const char *const random_kick_muscles[3] = {"rect_fem", "glut_max2", "med_gas"};

/* splitmix64 (Steele, Lea & Flood 2014) */
static uint64_t random_kick_next(uint64_t *s) {
  uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/* kick k (0, 1, ...) of generator seed: x = (onset s, offset s, level) x 3 muscles */
static void random_kick_pulses(uint64_t seed, int k, double x[9]) {
  static const double box[3][6] = {{0.00, 0.10, 0.15, 0.35, 0.5, 1.0},
                                   {0.20, 0.45, 0.20, 0.40, 0.3, 1.0},
                                   {0.00, 0.15, 0.40, 0.80, 0.4, 1.0}};
  uint64_t s = seed * 0x100000001b3ULL + (uint64_t)k * 0x9e3779b97f4a7c15ULL;
  for (int j = 0; j < 3; j++) {
    double r[3];
    for (int i = 0; i < 3; i++) r[i] = (double)(random_kick_next(&s) >> 11) * 0x1.0p-53;
    double on = box[j][0] + r[0] * (box[j][1] - box[j][0]);
    double dur = box[j][2] + r[1] * (box[j][3] - box[j][2]);
    x[3 * j + 0] = on;
    x[3 * j + 1] = on + dur;
    x[3 * j + 2] = box[j][4] + r[2] * (box[j][5] - box[j][4]);
  }
}

/* Write kick k's target motion to dir/kick<k>.mot (and its .msl and params copy beside it) by
 * a forward run of params (data/params_forward.txt) through dyn_optimizer_save, the `dynsim
 * run` route. rest_mot: any target covering the params' span (only its time span is used to
 * set the run's length). Returns DYN_OK or the error. */
static dyn_status random_kick_write(const char *params, const char *rest_mot, const char *dir,
                                    uint64_t seed, int k, double x[9], char *mot_path,
                                    size_t mot_len, dyn_error *err) {
  char msl[1024], par[1024];
  random_kick_pulses(seed, k, x);
  snprintf(mot_path, mot_len, "%s/kick%02d.mot", dir, k);
  snprintf(msl, sizeof msl, "%s/kick%02d.msl", dir, k);
  snprintf(par, sizeof par, "%s/kick%02d_params.txt", dir, k);
  dyn_optimize_def d = dyn_optimize_def_default();
  d.muscles = random_kick_muscles;
  d.nmuscle = 3;
  dyn_optimizer *o = dyn_optimizer_create(params, rest_mot, &d, err);
  if (!o) return err ? err->code : DYN_ERR_INTERNAL;
  dyn_status st = dyn_optimizer_save(o, x, 9, msl, mot_path, par, NULL, err);
  dyn_optimizer_destroy(o);
  return st;
}

#endif
