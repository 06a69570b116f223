/* state.c -- model-level rules about a state: the muscle parameters of a resolved muscle, the
 * range check of docs/formats.md#jnt-gencoords (leaving a range on a side without a restraint stops
 * a run), the one-line description of a state used in step-failure messages, and where each
 * coordinate and coupled copy sits in the engine's state. */
#include <math.h>
#include <stdio.h>

#include "common/dyn_internal.h"
#include "model/handle.h"  /* dyn_mjoint_slot */
#include "model/model.h"

dyn_muscle_params dyn_mmuscle_params(const dyn_mmuscle *M, dyn_muscle_law law) {
  dyn_muscle_params p = dyn_muscle_params_default(law);
  p.F0_N = M->info.max_force_N;
  p.L0_m = M->info.opt_fiber_length_m;
  p.Ls_m = M->info.tendon_slack_length_m;
  p.alpha0_rad = M->info.pennation_rad;
  p.vmax_L0_per_s = M->info.max_contraction_velocity;
  p.timescale_s = M->info.timescale_s;
  p.c1 = M->info.activation1;
  p.c2 = M->info.activation2;
  p.damping = M->info.damping;
  p.tendon = M->tendon;
  p.active = M->active;
  p.passive = M->passive;
  p.fv = M->fv;
  return p;
}

dyn_status dyn_mmodel_check_ranges(const dyn_mmodel *m, const double *q, double t_s,
                                   dyn_error *err) {
  for (int i = 0; i < m->nq; i++) {
    const dyn_mq *c = &m->q[i];
    if (!isfinite(q[i])) {
      return dyn_error_set(err, DYN_ERR_STEP, NULL, 0, "t = %.6g s: %s is not finite", t_s,
                           c->name);
    }
    const double tol = 1e-9 * (1 + fabs(c->range[1] - c->range[0]));
    const int low = q[i] < c->range[0] - tol && !c->min_restraint && !c->restraint;
    const int high = q[i] > c->range[1] + tol && !c->max_restraint && !c->restraint;
    if (low || high) {
      const double k = c->user_per_si;
      return dyn_error_set(err, DYN_ERR_STEP, NULL, 0,
                           "t = %.6g s: %s = %.6g left its range [%g, %g] (%s) and has no %s "
                           "restraint",
                           t_s, c->name, q[i] * k, c->range[0] * k, c->range[1] * k,
                           c->rotational ? "deg" : "m", low ? "minimum" : "maximum");
    }
  }
  return DYN_OK;
}

void dyn_mmodel_describe_state(const dyn_mmodel *m, const double *q, const double *u, char *buf,
                               size_t n) {
  size_t k = 0;
  if (n > 0) buf[0] = 0;
  for (int i = 0; i < m->nq && k < n; i++) {
    const double c = m->q[i].user_per_si;
    k += (size_t)snprintf(buf + k, n - k, "%s%s = %.6g (rate %.6g)", i ? ", " : "", m->q[i].name,
                          q[i] * c, u[i] * c);
  }
}

void dyn_mmodel_state_index(const dyn_mmodel *m, const int *u0, int *q_uindex, int *copies) {
  int n = 0;
  for (int ij = 0; ij < m->njoint; ij++) {
    const dyn_mjoint *J = &m->joint[ij];
    if (u0[ij] < 0) continue;
    for (int i = 0; i < J->nq; i++) q_uindex[J->q[i]] = u0[ij] + i;
    for (int k = 0; k < J->nshadow; k++, n++) {
      copies[2 * n] = u0[ij] + J->nq + k;
      copies[2 * n + 1] = J->shadow[k];
    }
  }
}

void dyn_mmodel_copy(const dyn_mmodel *m, int k, int *joint, int *slot, int *owner, int *own) {
  int ij = 0;
  while (k >= m->joint[ij].nshadow) k -= m->joint[ij++].nshadow;
  const int iq = m->joint[ij].shadow[k];
  *joint = ij;
  *slot = m->joint[ij].nq + k;
  *owner = m->q[iq].joint;
  *own = dyn_mjoint_slot(&m->joint[*owner], iq);
}
