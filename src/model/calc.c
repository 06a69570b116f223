/* calc.c -- the arithmetic of the model-level calc functions (calc_api.c) on one
 * kinematics evaluation: argument checks, potential energies, mass centres, the motion of a
 * kinematic segment's points within their host, wrap tangent points of a path. No Simbody;
 * the engine supplies only kinetic energy and the host bodies' station velocities. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "model/handle.h"

dyn_status dyn_model_check_q(const dyn_model *m, const double *q, int nq, dyn_error *err) {
  if (!m || !q) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "model or q is NULL");
  if (nq != m->mm.nq) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0,
                         "nq is %d, the model has %d coordinates", nq, m->mm.nq);
  }
  for (int i = 0; i < nq; i++) {
    if (!isfinite(q[i])) {
      return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "q[%d] (%s) is not finite", i,
                           m->mm.q[i].name);
    }
  }
  return DYN_OK;
}

double dyn_mmodel_gravity_potential(const dyn_mmodel *mm, const dyn_mkin *K) {
  double pg = 0;
  for (int s = 0; s < mm->nseg; s++) {
    const dyn_mseg *b = &mm->seg[s];
    if (b->kinematic || b->mass_kg == 0) continue; /* kinematic segments are massless */
    double c[3];
    dyn_xform_point(&K->X_G[s], b->com, c);
    for (int i = 0; i < 3; i++) pg -= b->mass_kg * mm->gravity[i] * c[i];
  }
  return pg;
}

/* Restraint potential: -int_{q_def}^{q} tau_r ds per coordinate along the straight line from
 * the defaults (each restraint depends on its own coordinate only); 5-point Gauss-Legendre on
 * 64 panels. The restraint functions are cubic pieces, integrated to round-off, except in the
 * panel that straddles a range end where a stop switches on: there the rule is second order
 * (6.4e-6 relative on the kick past both stops, tests/model/calc_test.c). */
dyn_status dyn_mmodel_restraint_potential(const dyn_mmodel *mm, const double *q, double *pr) {
  static const double xg[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                               0.5384693101056831, 0.9061798459386640};
  static const double wg[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                               0.4786286704993665, 0.2369268850561891};
  const int nq = mm->nq, npanel = 64;
  double *qt = calloc(2 * (size_t)nq + 2, sizeof(double));
  if (!qt) return DYN_ERR_NOMEM;
  double *tau = qt + nq + 1;
  double sum = 0;
  for (int p = 0; p < npanel; p++) {
    for (int g = 0; g < 5; g++) {
      const double t = (p + 0.5 + 0.5 * xg[g]) / npanel;
      for (int i = 0; i < nq; i++) {
        qt[i] = mm->q[i].default_value + t * (q[i] - mm->q[i].default_value);
      }
      dyn_mmodel_restraints(mm, qt, tau);
      for (int i = 0; i < nq; i++) {
        sum -= tau[i] * (q[i] - mm->q[i].default_value) * 0.5 * wg[g] / npanel;
      }
    }
  }
  free(qt);
  *pr = sum;
  return DYN_OK;
}

void dyn_mkin_host_point(const dyn_mkin *K, int s, const double c[3], double ch[3]) {
  const dyn_xform *XH = &K->X_GH[s];
  double rel[3];
  for (int i = 0; i < 3; i++) rel[i] = c[i] - XH->p[i];
  /* host-frame coordinates of the point: R_GH^T (c - o_H) */
  for (int i = 0; i < 3; i++) {
    ch[i] = XH->R[i] * rel[0] + XH->R[3 + i] * rel[1] + XH->R[6 + i] * rel[2];
  }
}

void dyn_mkin_add_local_velocity(const dyn_mkin *K, int s, const double ch[3], const double *u,
                                 double v[3]) {
  const int nq = K->nq;
  const dyn_xform *XH = &K->X_GH[s];
  for (int j = 0; j < nq; j++) {
    const double *kw = K->kw + ((size_t)s * nq + j) * 3, *kv = K->kv + ((size_t)s * nq + j) * 3;
    const double d[3] = {kw[1] * ch[2] - kw[2] * ch[1] + kv[0],
                         kw[2] * ch[0] - kw[0] * ch[2] + kv[1],
                         kw[0] * ch[1] - kw[1] * ch[0] + kv[2]};
    double dl[3];
    dyn_rot_apply(XH->R, d, dl);
    for (int i = 0; i < 3; i++) v[i] += dl[i] * u[j];
  }
}

void dyn_mmodel_mass_center(const dyn_mmodel *mm, const double *pos, const double *vel,
                            double P_out[3], double V_out[3]) {
  double P[3] = {0, 0, 0}, V[3] = {0, 0, 0}, mt = 0;
  for (int s = 0; s < mm->nseg; s++) {
    const double m = mm->seg[s].mass_kg;
    if (!(m > 0)) continue;
    for (int i = 0; i < 3; i++) {
      P[i] += m * pos[3 * s + i];
      if (vel) V[i] += m * vel[3 * s + i];
    }
    mt += m;
  }
  for (int i = 0; i < 3; i++) {
    P_out[i] = mt > 0 ? P[i] / mt : 0.0;
    if (vel) V_out[i] = mt > 0 ? V[i] / mt : 0.0;
  }
}

void dyn_path_wrap_tangents(const dyn_path *pe, int nwrap, int *wrapping, double *tangent) {
  for (int k = 0; k < nwrap; k++) {
    wrapping[k] = 0;
    for (int c = 0; tangent && c < 6; c++) tangent[6 * k + c] = NAN;
  }
  for (int i = 0; i + 1 < pe->n; i++) {
    const int k = pe->wrapuse[i];
    if (k < 0 || k >= nwrap || pe->wrapuse[i + 1] != k) continue;
    wrapping[k] = 1;
    if (tangent) memcpy(tangent + 6 * k, pe->pts_G + 3 * i, 6 * sizeof(double));
    i++;
  }
}

int dyn_mmodel_has_restraints(const dyn_mmodel *mm) {
  for (int i = 0; i < mm->nq; i++) {
    if (mm->q[i].restraint || mm->q[i].min_restraint || mm->q[i].max_restraint) return 1;
  }
  return 0;
}

int dyn_segment_load_spatial(const dyn_mmodel *mm, const dyn_mkin *K, const dyn_segment_load *L,
                             double moment[3], double force[3]) {
  if (L->segment < 0 || L->segment >= mm->nseg) return -1;
  const dyn_xform *X = &K->X_G[L->segment];
  double pG[3], T[3];
  dyn_xform_point(X, L->point_m, pG);
  dyn_rot_apply(X->R, L->force_N, force);
  dyn_rot_apply(X->R, L->torque_Nm, T);
  const double *o = K->X_GH[L->segment].p;
  const double r[3] = {pG[0] - o[0], pG[1] - o[1], pG[2] - o[2]};
  moment[0] = r[1] * force[2] - r[2] * force[1] + T[0];
  moment[1] = r[2] * force[0] - r[0] * force[2] + T[1];
  moment[2] = r[0] * force[1] - r[1] * force[0] + T[2];
  return mm->seg[L->segment].host;
}

void dyn_mseg_origin_inertia(const dyn_mseg *g, double Io[9]) {
  const double *c = g->com;
  const double cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
  /* parallel axes: I_o = I_com + m (|c|^2 E - c c^T) */
  for (int r = 0; r < 3; r++) {
    for (int k = 0; k < 3; k++) {
      Io[3 * r + k] = g->inertia[3 * r + k] + g->mass_kg * ((r == k ? cc : 0.0) - c[r] * c[k]);
    }
  }
}

int dyn_mjoint_slot(const dyn_mjoint *J, int iq) {
  for (int i = 0; i < J->nq; i++) {
    if (J->q[i] == iq) return i;
  }
  return -1;
}
