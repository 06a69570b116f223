/* chain100_test.c -- no fixed capacity: a generated chain of 100 identical pin links (100
 * gencoords, 101 segments, more than the old limit of 64) loads, and its inverse dynamics at
 * rest equals the gravity torques by hand: tau_i = g sum_{k >= i} m (x_com_k - x_joint_i),
 * the moment about joint i of the weights of the links beyond it. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dynsim.h"
#include "dynsim_model.h"

enum { N = 100 };
static const double kLen = 0.1, kMass = 1.0, kG = 9.80665;

static int write_chain(const char *path) {
  FILE *f = fopen(path, "w");
  if (!f) return 0;
  fprintf(f, "name chain%d\ngravity -Y\nbeginsegment ground\nendsegment\n", N);
  for (int i = 0; i < N; i++) {
    fprintf(f, "beginsegment l%d\nmass %g\nmasscenter 0 %g 0\n", i, kMass, -kLen / 2);
    fprintf(f, "inertia 0.001 0 0 0 0.0001 0 0 0 0.001\nendsegment\n");
  }
  for (int i = 0; i < N; i++) {
    fprintf(f, "beginjoint j%d\n", i);
    if (i) {
      fprintf(f, "segments l%d l%d\n", i - 1, i);
    } else {
      fprintf(f, "segments ground l0\n");
    }
    fprintf(f, "order t r1 r2 r3\n");
    fprintf(f, "axis1 1 0 0\naxis2 0 1 0\naxis3 0 0 1\ntx constant 0\nty constant %g\n",
            i ? -kLen : 0.0);
    fprintf(f, "tz constant 0\nr1 constant 0\nr2 constant 0\nr3 function f1(q%d)\nendjoint\n", i);
  }
  for (int i = 0; i < N; i++) fprintf(f, "begingencoord q%d\nrange -180 180\nendgencoord\n", i);
  fprintf(f, "beginfunction f1\n(-360,-360)\n(360,360)\nendfunction\n");
  return fclose(f) == 0;
}

int main(void) {
  char dir[] = "/tmp/dynsim_chain100_XXXXXX", path[64];
  CHECK(mkdtemp(dir) != NULL);
  snprintf(path, sizeof path, "%s/chain.jnt", dir);
  CHECK(write_chain(path));
  dyn_error err;
  dyn_model *m = dyn_model_load(path, NULL, &err);
  if (!m) fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
  CHECK(m != NULL);
  CHECK(dyn_model_nq(m) == N && dyn_model_nsegment(m) == N + 1);
  double q[N], u[N] = {0}, a[N] = {0}, tau[N];
  double x_joint[N + 1];  /* x of joint i (and of the chain's end) in ground */
  unsigned s = 3;
  double th = 0;
  x_joint[0] = 0;
  double xc[N];
  for (int i = 0; i < N; i++) {
    s = s * 1103515245u + 12345u;
    q[i] = 0.3 * (((s >> 8) & 0xffff) / 65535.0 - 0.5);  /* relative angles, rad */
    th += q[i];
    /* link i points along -y rotated by th: COM at half length, next joint at full length */
    xc[i] = x_joint[i] + 0.5 * kLen * sin(th);
    x_joint[i + 1] = x_joint[i] + kLen * sin(th);
  }
  if (m) {
    /* model coordinate k is gencoord q<k> (identity DOFs in joint order) */
    double qm[N];
    char name[16];
    for (int i = 0; i < N; i++) {
      snprintf(name, sizeof name, "q%d", i);
      CHECK(dyn_model_find_q(m, name) == i);
      qm[i] = q[i];
    }
    CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, NULL, 1, qm, u, a, N, tau, &err), DYN_OK);
    for (int i = 0; i < N; i++) {
      double ref = 0;
      for (int k = i; k < N; k++) ref += kMass * kG * (xc[k] - x_joint[i]);
      /* torques up to ~50 N m; 1e-10 relative: two exact computations, round-off ~1e-13 */
      CHECK_NEAR(tau[i], ref, 1e-9, 1e-10);
    }
  }
  dyn_model_destroy(m);
  unlink(path);
  rmdir(dir);
  return check_summary();
}
