/* run_forward.c -- the forward half of dyn_run_params: initial state from the params'
 * gencoord lines (docs/formats.md#params-initial-state), muscles from the muscle file, optional
 * applied joint torques from `<q>_torque` kinetics columns; output rows at start + i*step
 * (docs/formats.md#output-motion). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "tools/tools_internal.h"

typedef struct torque_src {
  const dyn_kin *kin;
} torque_src;

static int kin_torque(double t, int nq, const double *q, const double *u, double *tau, void *ud) {
  const dyn_kin *k = ((torque_src *)ud)->kin;
  for (int i = 0; i < nq; i++) {
    tau[i] = k->torque[i].x ? dyn_function_eval(&k->torque[i], t, NULL, NULL) : 0.0;
  }
  return 0;
}

static int kin_loads(double t, int nload, dyn_segment_load *loads, void *ud) {
  const dyn_kin *k = ((torque_src *)ud)->kin;
  (void)nload;
  dyn_kin_eval_loads(k, t, loads);
  return 0;
}

/* knots of the step-interpolated torque and load functions where the value changes (the sim
 * merges duplicates); -1 if out of memory, else the count in *out (malloc'd, Nullable) */
static int kin_step_times(const dyn_kin *k, double **out) {
  size_t n = 0;
  *out = NULL;
  for (int pass = 0; pass < 2; pass++) {
    size_t j = 0;
    for (int i = 0; i < k->nq + 6 * k->nload + k->nmuscle; i++) {
      const int il = i - k->nq, ie = il - 6 * k->nload;
      const dyn_function *f = i < k->nq ? (k->torque ? &k->torque[i] : NULL)
                              : ie < 0  ? &k->ext[il / 6].comp[il % 6]
                                        : (k->exc ? &k->exc[ie] : NULL);
      if (!f || !f->x || f->kind != DYN_FUNC_STEP) continue;
      for (int r = 1; r < f->n; r++) {
        if (f->y[r] == f->y[r - 1]) continue;
        if (pass) (*out)[j] = f->x[r];
        j++;
      }
    }
    if (!pass) {
      n = j;
      if (n == 0) return 0;
      *out = malloc(sizeof **out * n);
      if (!*out) return -1;
    }
  }
  return (int)n;
}

typedef struct both_src {
  torque_src ts;
  dyn_excitation_fn exc;
  void *exc_ud;
  const dyn_muscle_info *info;      /* (nmuscle) for kin_exc */
  const dyn_function *const *own;  /* (nmuscle) muscle-file excitation of time, Nullable */
} both_src;

static int user_exc(double t, int n, double *e, void *ud) {
  both_src *b = ud;
  return b->exc(t, n, e, b->exc_ud);
}

/* kinetics-file excitation columns (docs/formats.md#msl-excitations): a muscle with a column
 * follows it, the others their muscle-file pattern of time (pulse, or excitation function with
 * the step rule 0 before its first knot) */
static int kin_exc(double t, int n, double *e, void *ud) {
  const both_src *b = ud;
  const dyn_kin *k = b->ts.kin;
  for (int im = 0; im < n; im++) {
    const dyn_function *f = &k->exc[im];
    if (f->x) {
      e[im] = dyn_function_eval(f, t, NULL, NULL);
      continue;
    }
    const dyn_muscle_info *mi = &b->info[im];
    const dyn_function *own = b->own[im];
    if (mi->has_pulse) {
      e[im] = t >= mi->onset_s && t < mi->offset_s ? mi->level : 0.0;
    } else if (own) {
      e[im] = dyn_function_eval(own, t, NULL, NULL);
      if (own->kind == DYN_FUNC_STEP && t < own->x[0]) e[im] = 0;
    } else {
      e[im] = 0;
    }
  }
  return 0;
}

/* each muscle's info and its muscle-file excitation as a function of time, for kin_exc; a
 * muscle whose pattern has a gencoord abscissa cannot be mixed with kinetics columns */
static dyn_status own_excitations(const dyn_model *m, const char *params, const char *msl,
                                  dyn_muscle_info **info, const dyn_function ***own,
                                  dyn_error *err) {
  const int nm = dyn_model_nmuscle(m);
  *info = calloc((size_t)nm + 1, sizeof **info);
  *own = calloc((size_t)nm + 1, sizeof **own);
  if (!*info || !*own) return dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
  for (int im = 0; im < nm; im++) {
    dyn_model_get_muscle_info(m, im, &(*info)[im]);
    int gencoord = 0;
    (*own)[im] = dyn_model_muscle_excitation(m, im, &gencoord);
    if (gencoord) {
      /* the refusal names the muscle file's line of that excitation function when it is known */
      const int line = msl && (*own)[im] ? (*own)[im]->line : 0;
      return dyn_error_set(err, DYN_ERR_UNSUPPORTED, line > 0 ? msl : params, line,
                           "muscle \"%s\": its excitation is a function of a gencoord; the "
                           "kinetics file's excitation columns can only be combined with "
                           "excitations of time", dyn_model_muscle_name(m, im));
    }
  }
  return DYN_OK;
}

/* lm0 (nm, m) from dyn_run_apply_inits onto sim s: NaN entries (muscles without a
   fibre-length line) keep the sim's current, equilibrium, fibre length; lm0 is not changed */
dyn_status dyn_run_set_fiber_inits(dyn_sim *s, const double *lm0, int nm) {
  double *lm = malloc(((size_t)nm + 1) * sizeof *lm);
  dyn_muscle_state *ms = calloc((size_t)nm + 1, sizeof *ms);
  dyn_status st = lm && ms ? dyn_sim_get_muscle_states(s, ms, nm) : DYN_ERR_NOMEM;
  for (int im = 0; st == DYN_OK && im < nm; im++) lm[im] = isnan(lm0[im]) ? ms[im].lm : lm0[im];
  if (st == DYN_OK) st = dyn_sim_set_fiber_length(s, lm, nm);
  free(lm);
  free(ms);
  return st;
}

/* params' `<name> <numbers>` lines -> initial q, u (SI) and muscle states */
dyn_status dyn_run_apply_inits(const dyn_model *m, const dyn_params *p, double *q, double *u,
                              double *a0, int *has_a0, double *lm0, int *has_lm0, dyn_error *err) {
  /* a muscle without a fibre-length line keeps its equilibrium length: NaN marks it here and
     dyn_run_set_fiber_inits fills it from the sim */
  for (int im = 0; im < dyn_model_nmuscle(m); im++) lm0[im] = NAN;
  for (int k = 0; k < p->ninit; k++) {
    const dyn_params_init *in = &p->inits[k];
    int iq = dyn_model_find_q(m, in->name);
    int im = dyn_model_find_muscle(m, in->name);
    int is = dyn_model_find_segment(m, in->name);
    if (is >= 0 && (in->kind == 1 || in->kind == 2)) {
      return dyn_error_set(err, DYN_ERR_UNSUPPORTED, p->path, in->line,
                           "\"%s %s\": overriding segment inertial properties from params is not "
                           "supported; edit the joint file", in->name,
                           in->kind == 1 ? "mass" : "inertia");
    }
    if (iq >= 0) {
      if (in->nv != 2) {
        return dyn_error_set(err, DYN_ERR_VALUE, p->path, in->line,
                             "gencoord \"%s\": expected \"<value> <velocity>\", found %d "
                             "number(s)", in->name, in->nv);
      }
      dyn_q_info qi;
      dyn_model_get_q_info(m, iq, &qi);
      q[iq] = in->v[0] / qi.user_per_si;
      u[iq] = in->v[1] / qi.user_per_si;
    } else if (im >= 0) {
      /* model 4 states in model order: activation, then fiber length
       * (docs/formats.md#params-initial-state) */
      if (in->nv >= 1) {
        a0[im] = in->v[0];
        *has_a0 = 1;
      }
      if (in->nv >= 2) {
        lm0[im] = in->v[1];
        *has_lm0 = 1;
      }
    } else {
      return dyn_error_set(err, DYN_ERR_UNDEFINED, p->path, in->line,
                           "Unknown string (%s) found in params file: not a keyword, segment, "
                           "gencoord or muscle of the model", in->name);
    }
  }
  return DYN_OK;
}

dyn_status dyn_run_forward(dyn_run_ctx *c, dyn_run_result *res, dyn_error *err) {
  const dyn_model *m = c->m;
  const dyn_params *p = c->p;
  const int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m);
  double *q = calloc((size_t)nq + 1, sizeof(double)), *u = calloc((size_t)nq + 1, sizeof(double));
  double *qd = calloc((size_t)nq + 1, sizeof(double)), *tau = calloc((size_t)nq + 1, sizeof(double));
  double *a0 = calloc((size_t)nm + 1, sizeof(double)), *lm0 = calloc((size_t)nm + 1, sizeof(double));
  dyn_muscle_state *ms = calloc((size_t)nm + 1, sizeof *ms);
  double *r = calloc((size_t)nm * nq + 1, sizeof(double));
  dyn_table t;
  memset(&t, 0, sizeof t);
  dyn_sim *s = NULL;
  dyn_reaction *reac = NULL;
  double *mpart = NULL;
  dyn_muscle_info *minfo = NULL;
  const dyn_function **mown = NULL;
  dyn_status st = DYN_OK;
  if (!q || !u || !qd || !tau || !a0 || !lm0 || !ms || !r) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  for (int i = 0; i < nq; i++) {
    dyn_q_info qi;
    dyn_model_get_q_info(m, i, &qi);
    q[i] = qi.default_value;
    u[i] = 0;
  }
  int has_a0 = 0, has_lm0 = 0;
  st = dyn_run_apply_inits(m, p, q, u, a0, &has_a0, lm0, &has_lm0, err);
  if (st) goto done;
  for (int i = 0; c->torque_span && i < nq; i++) {
    if (c->has_state0[i]) {
      q[i] = c->q0_torque[i];
      u[i] = c->u0_torque[i];
    }
  }

  dyn_sim_def sd = dyn_sim_def_default();
  int integ = c->def->integrator >= 0 ? c->def->integrator
                                      : (p->integrator ? dyn_integrator_from_name(p->integrator) : 0);
  sd.integrator = integ < 0 ? DYN_INTEGRATOR_CVODE : (dyn_integrator)integ;
  sd.accuracy = c->def->tolerance > 0 ? c->def->tolerance : (p->tolerance > 0 ? p->tolerance : 1e-6);
  /* the reporting interval bounds the internal step so no excitation pulse is stepped over */
  sd.max_step_s = p->step_size_s;
  sd.q0 = q;
  sd.u0 = u;
  sd.a0 = has_a0 ? a0 : NULL;
  sd.t0_s = c->torque_span ? c->kin.t0 : p->start_time_s;
  sd.muscles = nm > 0;
  {
    int eq = c->def->equilibrium >= 0 ? c->def->equilibrium : p->equilibrium;
    sd.equilibrium = eq == DYN_EQUILIBRIUM_PIPELINE ? DYN_EQUILIBRIUM_PIPELINE
                                                     : DYN_EQUILIBRIUM_MODEL;
  }
  dyn_muscle_law *laws = NULL;
  if (c->def->muscle_law >= 0 && nm > 0) {
    laws = malloc(sizeof *laws * (size_t)nm);
    if (!laws) {
      st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
      goto done;
    }
    for (int im = 0; im < nm; im++) laws[im] = (dyn_muscle_law)c->def->muscle_law;
    sd.muscle_law = laws;
  }
  both_src src = {{&c->kin}, c->def->excitation, c->def->user_data, NULL, NULL};
  if (c->kin.ntorque > 0) sd.torque = kin_torque;
  if (c->kin.nload > 0) {
    sd.load = kin_loads;
    sd.nload = c->kin.nload;
  }
  if (c->def->excitation) {
    sd.excitation = user_exc;
  } else if (c->kin.nexc > 0 && nm > 0) {
    st = own_excitations(m, c->params_path, c->p->muscle_file, &minfo, &mown, err);
    if (st != DYN_OK) goto done;
    src.info = minfo;
    src.own = (const dyn_function *const *)mown;
    sd.excitation = kin_exc;
  }
  sd.user_data = &src;
  /* the rows of step-interpolated kinetics torques and loads are jumps of the applied forces:
     the integrator stops at each (dyn_sim_def.discontinuity_s) */
  double *jumps = NULL;
  int njump = kin_step_times(&c->kin, &jumps);
  if (njump < 0) {
    free(laws);
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  sd.discontinuity_s = jumps;
  sd.ndiscontinuity = njump;
  s = dyn_sim_create(m, &sd, err);
  free(jumps);
  free(laws);
  laws = NULL;
  if (!s) {
    st = err ? err->code : DYN_ERR_STEP;
    goto done;
  }
  if (has_lm0 && (st = dyn_run_set_fiber_inits(s, lm0, nm)) != DYN_OK) goto done;

  /* columns (docs/formats.md#output-motion order) */
  dyn_table_add_column(&t, "time");
  if (p->output_gencoord_values) {
    for (int i = 0; i < nq; i++) dyn_table_add_column(&t, "%s", dyn_model_q_name(m, i));
    for (int i = 0; i < nq; i++) dyn_table_add_column(&t, "%s_vel", dyn_model_q_name(m, i));
    for (int i = 0; i < nq; i++) dyn_table_add_column(&t, "%s_acc", dyn_model_q_name(m, i));
  }
#define mname(im) dyn_model_muscle_name(m, im)
  if (p->output_muscle_activations) for (int im = 0; im < nm; im++) dyn_table_add_column(&t, "%s", mname(im));
  if (p->output_muscle_lengths) for (int im = 0; im < nm; im++) dyn_table_add_column(&t, "%s_len", mname(im));
  if (p->output_muscle_fiber_lengths) for (int im = 0; im < nm; im++) dyn_table_add_column(&t, "%s_fib_len", mname(im));
  if (p->output_muscle_fiber_velocities) for (int im = 0; im < nm; im++) dyn_table_add_column(&t, "%s_fib_vel", mname(im));
  if (p->output_muscle_forces) for (int im = 0; im < nm; im++) dyn_table_add_column(&t, "%s_frc", mname(im));
  if (c->kin.ntorque > 0) {
    for (int i = 0; i < nq; i++) dyn_table_add_column(&t, "%s_torque", dyn_model_q_name(m, i));
  }
  if (p->output_muscle_moment_arms) {
    for (int im = 0; im < nm; im++)
      for (int i = 0; i < nq; i++) dyn_table_add_column(&t, "%s_ma_%s", mname(im), dyn_model_q_name(m, i));
  }
  if (p->output_muscle_joint_torques) {
    for (int im = 0; im < nm; im++)
      for (int i = 0; i < nq; i++) dyn_table_add_column(&t, "%s_torque_%s", mname(im), dyn_model_q_name(m, i));
  }
  if (p->output_total_muscle_joint_torques) {
    for (int i = 0; i < nq; i++) dyn_table_add_column(&t, "%s_musc_torque", dyn_model_q_name(m, i));
  }

  if (p->output_joint_reaction_forces) dyn_reaction_columns(&t, m, c->kin.nload > 0);
  dyn_extra_columns(&t, m, p);
  if ((st = dyn_table_check(&t, err)) != DYN_OK) goto done;
  const int nj = dyn_model_njoint(m);
  reac = calloc((size_t)nj + 1, sizeof *reac);
  mpart = calloc((size_t)nj * nm * 3 + 1, sizeof(double));
  if (!reac || !mpart) {
    st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
    goto done;
  }
  const double start = c->torque_span ? c->kin.t0 : p->start_time_s;
  const double end = c->torque_span ? c->kin.t1 : p->end_time_s;
  const double step = p->step_size_s;
  const int n = dyn_run_row_count(start, end, step);
  for (int row = 0; row < n; row++) {
    double tr = dyn_run_row_time(start, end, step, row, n);
    if ((st = dyn_run_report(c, n > 1 ? (double)row / (n - 1) : 1.0, "forward", err)) != DYN_OK) {
      goto done;
    }
    if (row > 0) {
      st = dyn_sim_step(s, tr - dyn_sim_time_s(s));
      if (st) {
        dyn_error_copy(err, dyn_sim_error(s));
        goto done;
      }
    }
    double *out = dyn_table_new_row(&t);
    if (!out) {
      st = dyn_error_set(err, DYN_ERR_NOMEM, NULL, 0, "out of memory");
      goto done;
    }
    dyn_sim_get_q(s, q, nq);
    dyn_sim_get_u(s, u, nq);
    if ((st = dyn_sim_get_udot(s, qd, nq)) != DYN_OK) {
      dyn_error_copy(err, dyn_sim_error(s));
      goto done;
    }
    if (nm > 0) {
      dyn_sim_get_muscle_states(s, ms, nm);
      dyn_sim_get_moment_arms(s, r, nm, nq);
    }
    int k = 0;
    out[k++] = tr;
    if (p->output_gencoord_values) {
      for (int j = 0; j < 3; j++) {
        const double *v = j == 0 ? q : j == 1 ? u : qd;
        for (int i = 0; i < nq; i++) {
          dyn_q_info qi;
          dyn_model_get_q_info(m, i, &qi);
          out[k++] = v[i] * qi.user_per_si;
        }
      }
    }
    if (p->output_muscle_activations) for (int im = 0; im < nm; im++) out[k++] = ms[im].a;
    if (p->output_muscle_lengths) for (int im = 0; im < nm; im++) out[k++] = ms[im].lmt;
    if (p->output_muscle_fiber_lengths) for (int im = 0; im < nm; im++) out[k++] = ms[im].lm;
    if (p->output_muscle_fiber_velocities) for (int im = 0; im < nm; im++) out[k++] = ms[im].vm;
    if (p->output_muscle_forces) for (int im = 0; im < nm; im++) out[k++] = ms[im].F;
    if (c->kin.ntorque > 0) {
      kin_torque(tr, nq, q, u, tau, &src.ts);
      for (int i = 0; i < nq; i++) out[k++] = tau[i]; /* the applied kinetics torques */
    }
    if (p->output_muscle_moment_arms) for (int j = 0; j < nm * nq; j++) out[k++] = r[j];
    if (p->output_muscle_joint_torques) for (int j = 0; j < nm * nq; j++) out[k++] = r[j] * ms[j / nq].F;
    if (p->output_total_muscle_joint_torques) {
      for (int i = 0; i < nq; i++) {
        double sum = 0;
        for (int im = 0; im < nm; im++) sum += r[im * nq + i] * ms[im].F;
        out[k++] = sum;
      }
    }
    if (p->output_joint_reaction_forces || p->output_joint_reaction_torques) {
      for (int ij = 0; ij < nj; ij++) {
        if ((st = dyn_sim_calc_reaction(s, ij, &reac[ij], nm ? mpart + (size_t)ij * nm * 3 : NULL, nm)) != DYN_OK) {
          dyn_error_copy(err, dyn_sim_error(s));
          goto done;
        }
      }
      if (p->output_joint_reaction_forces) {
        k += dyn_reaction_fill(out + k, m, reac, nm ? mpart : NULL, c->kin.nload > 0);
      }
    }
    const int ke = dyn_extra_fill(out + k, m, p, q, u, reac, err);
    if (ke < 0) {
      st = err ? err->code : DYN_ERR_INTERNAL;
      goto done;
    }
    k += ke;
  }
  res->rhs_evaluations = dyn_sim_rhs_count(s);
  dyn_table_to_motion(&t, &res->motion);
  res->nrow = n;
  if ((st = dyn_run_report(c, 1.0, "writing", err)) != DYN_OK) goto done;
  st = dyn_run_write_outputs(c, res, step, err);
done:
#undef mname
  free(minfo);
  free(mown);
  free(q);
  free(u);
  free(qd);
  free(tau);
  free(reac);
  free(mpart);
  dyn_sim_destroy(s);
  dyn_table_free(&t);
  free(a0);
  free(lm0);
  free(ms);
  free(r);
  return st;
}
