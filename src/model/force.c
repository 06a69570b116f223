/* force.c -- a muscle's tension as forces on bodies: the point forces its path applies to the
 * host bodies (the shim adds them to Simbody's body forces) and the net pull on a distal set
 * (the reaction decomposition, docs/model.md#reactions). Arithmetic on an evaluated dyn_path;
 * no Simbody. The generalized forces of points moving on their bodies are
 * dyn_path_local_forces (path.c). */
#include <math.h>

#include "model/model.h"

/* unit vector from a to b, as the length-normalised difference */
static void unit(const double *a, const double *b, double e[3]) {
  const double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (int i = 0; i < 3; i++) e[i] = d[i] / n;
}

int dyn_path_point_forces(const dyn_path *pe, const dyn_mkin *K, double F,
                          dyn_point_force *out) {
  int n = 0;
  for (int k = 0; k + 1 < pe->n; k++) {
    if (pe->host[k] == pe->host[k + 1]) continue; /* same body: no net force */
    double e[3];
    unit(pe->pts_G + 3 * k, pe->pts_G + 3 * k + 3, e);
    for (int side = 0; side < 2; side++) { /* a force f at P on body B: (moment about B, f) */
      const int kk = k + side;
      dyn_point_force *o = &out[n++];
      const double s = side ? -F : F;
      const double *P = pe->pts_G + 3 * kk, *org = K->X_GH[pe->host[kk]].p;
      const double r[3] = {P[0] - org[0], P[1] - org[1], P[2] - org[2]};
      o->host = pe->host[kk];
      for (int i = 0; i < 3; i++) o->f[i] = s * e[i];
      o->moment[0] = r[1] * o->f[2] - r[2] * o->f[1];
      o->moment[1] = r[2] * o->f[0] - r[0] * o->f[2];
      o->moment[2] = r[0] * o->f[1] - r[1] * o->f[0];
    }
  }
  return n;
}

void dyn_path_pull(const dyn_path *pe, double F, const char *in, double out[3]) {
  out[0] = out[1] = out[2] = 0;
  if (F == 0) return;
  for (int k = 0; k + 1 < pe->n; k++) {
    const int a = in[pe->host[k]] != 0, b = in[pe->host[k + 1]] != 0;
    if (a == b) continue;
    double e[3];
    unit(pe->pts_G + 3 * k, pe->pts_G + 3 * k + 3, e);
    const double s = a ? F : -F; /* pull on the distal point */
    for (int i = 0; i < 3; i++) out[i] += s * e[i];
  }
}

int dyn_gravity_force(const dyn_mmodel *mm, const dyn_mkin *K, int s, double moment[3],
                      double f[3]) {
  const dyn_mseg *g = &mm->seg[s];
  if (g->kinematic || !(g->mass_kg > 0)) return 0;
  double r[3]; /* body origin -> mass centre, in ground */
  dyn_rot_apply(K->X_G[s].R, g->com, r);
  for (int i = 0; i < 3; i++) f[i] = g->mass_kg * mm->gravity[i];
  moment[0] = r[1] * f[2] - r[2] * f[1];
  moment[1] = r[2] * f[0] - r[0] * f[2];
  moment[2] = r[0] * f[1] - r[1] * f[0];
  return 1;
}
