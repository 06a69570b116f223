/* optimize_static_test.c -- the static-optimization first guess of the excitation search
 * (dyn_optimizer_static, issue 11):
 *  1. where a row is feasible, the activations reproduce the target's inverse-dynamics torque
 *     within 1 %: checked by recomputing sum r F here, independently of optimize_static.c, from
 *     the model's moment arms and musculotendon lengths (dyn_model_calc_muscle_geometry) and the
 *     muscle file's own curves, tendon and fibre in static equilibrium (the force law written
 *     out below from the model-4 equations of docs/model.md#muscle-model-4 and solved by its own
 *     bisection, not the library's muscle code);
 *  2. the inverse of the activation dynamics undoes the forward law at random states;
 *  3. the pulse fits return an exact pulse from its own excitation samples, and from the
 *     activation it makes (integrated here by RK4);
 *  4. a target one muscle cannot make (med_gas alone for the nominal kick): the residual is
 *     reported (large on most rows) and dyn_optimizer_run still returns its best.
 * Target: data/kick.mot (the nominal kick, 101 rows) from data/params_forward.txt. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dynsim_optimize.h"
#include "muscle/muscle.h"
#include "tools/optimize_internal.h"

/* model 4 (docs/model.md#muscle-model-4), written out here: the tendon in static equilibrium with
 * the fibre, F~_T(strain) = cos(alpha) (a fA(l~) fv(v~) + d v~ + e^{8(l~-1)}/e^4), with constant
 * fibre thickness w = L0 sin(alpha0), strain = (lmt - lm cos(alpha) - Ls) / Ls, the fibre speed
 * vmt cos(alpha) in L0 per timescale (the optimizer's stated assumption), the Hill hyperbola
 * fv = (1 + v)/(1 - v/0.15) shortening, (1.4 v + s)/(v + s) lengthening (s = 0.13*0.15/1.15),
 * d v~ alone for v~ <= -1. Solved here by bisection on lm itself (the library bisects on the
 * fibre's projection): returns the tendon force F0 F~_T, N. */
static double fiber_side(const dyn_msl_file *msl, const dyn_msl_muscle *mu, double lm,
                         double vmt, double a, double *ca_out) {
  double L0 = mu->opt_fiber_length_m, w = L0 * sin(mu->pennation_rad);
  double sa = w / lm, ca = sqrt(1 - sa * sa), ln = lm / L0;
  double v = vmt * ca * mu->timescale_s / L0, d = mu->damping;
  double fA = dyn_function_eval(&msl->functions[mu->active_curve], ln, NULL, NULL);
  if (fA < 0) fA = 0;
  double s = 0.13 * 0.15 / 1.15, fv;
  if (v <= -1) fv = 0;
  else if (v < 0) fv = (1 + v) / (1 - v / 0.15);
  else fv = (1.4 * v + s) / (v + s);
  *ca_out = ca;
  return ca * (a * fA * fv + d * v + exp(8 * (ln - 1) - 4));
}

static double equilibrium_force(const dyn_msl_file *msl, const dyn_msl_muscle *mu, double lmt,
                                double vmt, double a) {
  double Ls = mu->tendon_slack_length_m, L0 = mu->opt_fiber_length_m;
  double w = L0 * sin(mu->pennation_rad), x = lmt - Ls;
  if (x <= 0) return 0;
  const dyn_function *tc = &msl->functions[mu->tendon_curve];
  double lo = w * (1 + 1e-12) + 1e-12, hi = sqrt(x * x + w * w), ca;
  for (int it = 0; it < 200; it++) {
    double lm = 0.5 * (lo + hi), fib = fiber_side(msl, mu, lm, vmt, a, &ca);
    double strain = (lmt - lm * ca - Ls) / Ls;
    double fT = strain > 0 ? dyn_function_eval(tc, strain, NULL, NULL) : 0;
    if (fT - fib > 0) lo = lm;
    else hi = lm;
  }
  fiber_side(msl, mu, 0.5 * (lo + hi), vmt, a, &ca);
  double strain = (lmt - 0.5 * (lo + hi) * ca - Ls) / Ls;
  double fT = strain > 0 ? dyn_function_eval(tc, strain, NULL, NULL) : 0;
  return fT > 0 ? fT * mu->max_force_N : 0;
}

int main(void) {
  dyn_error err;
  dyn_optimizer *o = dyn_optimizer_create("data/params_forward.txt", "data/kick.mot", NULL, &err);
  CHECK(o != NULL);
  if (!o) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return check_summary();
  }
  dyn_optimize_static so;
  CHECK_STATUS(dyn_optimizer_static(o, &so, &err), DYN_OK);
  const dyn_model *m = dyn_optimizer_model(o);
  const int nq = dyn_optimizer_nq(o), nm = dyn_model_nmuscle(m), n = so.nframe;
  CHECK(n == 101 && so.nmuscle == 3 && so.ncoord == 2);
  dyn_msl_file msl;
  CHECK_STATUS(dyn_msl_read("data/kick_guess.msl", &msl, &err), DYN_OK);
  /* kinematics at the rows: the target angles and the slopes of natural cubic splines through
     them (the optimizer's stated interpolation); other gencoords: none in the kick */
  CHECK(nq == 2);
  int iq[2] = {dyn_model_find_q(m, "hip_flexion"), dyn_model_find_q(m, "knee_flexion")};
  dyn_motion mot;
  CHECK_STATUS(dyn_motion_read("data/kick.mot", &mot, &err), DYN_OK);
  double *qd[2];
  double *qq[2];
  for (int c = 0; c < 2; c++) {
    int col = dyn_motion_find_column(&mot, c ? "knee_flexion" : "hip_flexion");
    double *t = malloc(sizeof(double) * n), *y = malloc(sizeof(double) * n);
    qd[c] = malloc(sizeof(double) * n);
    qq[c] = malloc(sizeof(double) * n);
    for (int r = 0; r < n; r++) {
      t[r] = mot.data[(size_t)r * mot.ncol];
      y[r] = mot.data[(size_t)r * mot.ncol + col] * M_PI / 180;
    }
    dyn_function f;
    memset(&f, 0, sizeof f);
    f.id = -1;
    f.kind = DYN_FUNC_NATURAL_CUBIC;
    f.n = n;
    f.x = t;
    f.y = y;
    CHECK_STATUS(dyn_function_prepare(&f), DYN_OK);
    for (int r = 0; r < n; r++) {
      double d1;
      qq[c][r] = dyn_function_eval(&f, t[r], &d1, NULL);
      qd[c][r] = d1;
    }
    free(f.coef);
    free(t);
    free(y);
  }
  const char *names[3] = {"rect_fem", "glut_max2", "med_gas"};
  int nfeas = 0, nchecked = 0;
  double worst = 0;
  for (int r = 0; r < n; r++) {
    double q[2], u[2], lmt[16], ra[32];
    for (int c = 0; c < 2; c++) {
      q[iq[c]] = qq[c][r];
      u[iq[c]] = qd[c][r];
    }
    CHECK_STATUS(dyn_model_calc_muscle_geometry(m, q, nq, lmt, nm, ra, &err), DYN_OK);
    double sum[2] = {0, 0};
    for (int im = 0; im < nm; im++) {
      const char *mn = dyn_model_muscle_name(m, im);
      const dyn_msl_muscle *mu = &msl.muscles[dyn_msl_find_muscle(&msl, mn)];
      double a = 0; /* muscles not optimized: kick_guess.msl has no excitation for them */
      for (int j = 0; j < 3; j++) {
        if (!strcmp(mn, names[j])) a = so.activation[(size_t)r * 3 + j];
      }
      double vmt = -(ra[im * nq + 0] * u[0] + ra[im * nq + 1] * u[1]);
      double F = equilibrium_force(&msl, mu, lmt[im], vmt, a);
      for (int c = 0; c < 2; c++) sum[c] += ra[im * nq + iq[c]] * F;
    }
    for (int j = 0; j < 3; j++) {
      double a = so.activation[(size_t)r * 3 + j];
      CHECK(a >= 0 && a <= 1);
    }
    if (!so.feasible[r]) continue;
    nfeas++;
    for (int c = 0; c < 2; c++) {
      double tau = so.tau_Nm[(size_t)r * 2 + c];
      /* issue 11's 1 %, with a 0.01 N m floor where tau itself is near zero */
      double rel = fabs(sum[c] - tau) / fmax(fabs(tau), 1.0);
      if (rel > worst) worst = rel;
      CHECK(fabs(sum[c] - tau) <= 0.01 * fabs(tau) + 0.01);
      nchecked++;
    }
  }
  printf("static optimization, nominal kick: %d of %d rows feasible; worst |sum r F - tau| / "
         "max(|tau|, 1 N m) = %.2e; largest residual %.2f N m\n", nfeas, n, worst,
         so.max_residual_Nm);
  /* a good part of the kick can be made by the three muscles: the nominal kick drives rect_fem
     and med_gas at level 1, so rows near saturation are infeasible (residuals of a few N m,
     reported); the check above needs feasible rows to mean something */
  CHECK(nfeas >= n / 3);
  CHECK(nchecked == 2 * nfeas);
  /* the residual is tau - other - musc by definition, and the infeasible rows have one */
  for (int r = 0; r < n; r++) {
    for (int c = 0; c < 2; c++) {
      size_t k = (size_t)r * 2 + c;
      CHECK(fabs(so.residual_Nm[k] - (so.tau_Nm[k] - so.other_Nm[k] - so.musc_Nm[k])) <= 1e-9);
    }
  }
  /* excitations in [0, 1], pulses inside the span with onset <= offset */
  for (int j = 0; j < 3; j++) {
    CHECK(so.x[3 * j] >= 0 && so.x[3 * j] <= so.x[3 * j + 1] && so.x[3 * j + 1] <= 1.0);
    CHECK(so.x[3 * j + 2] >= 0 && so.x[3 * j + 2] <= 1);
  }
  dyn_optimize_static_free(&so);
  dyn_motion_free(&mot);
  for (int c = 0; c < 2; c++) {
    free(qd[c]);
    free(qq[c]);
  }

  /* 2. inverse activation dynamics against the forward law at seeded random states */
  uint64_t s = 12345;
  double worst_e = 0;
  for (int k = 0; k < 2000; k++) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    double e = (double)(s >> 11) * 0x1.0p-53;
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    double a = (double)(s >> 11) * 0x1.0p-53;
    double adot = dyn_muscle_simm4_activation_deriv(e, a, 7.667, 1.459854, 0.1);
    double e2 = dyn_opt_invert_activation(a, adot, 7.667, 1.459854, 0.1);
    if (fabs(e2 - e) > worst_e) worst_e = fabs(e2 - e);
  }
  CHECK(worst_e <= 1e-12); /* a quadratic root and a linear solve: round-off */

  /* 3. an exact pulse from its own samples */
  double t[50], e[50], x[3];
  for (int k = 0; k < 50; k++) {
    t[k] = 0.02 * k;
    e[k] = (t[k] >= 0.2 - 1e-12 && t[k] < 0.6 - 1e-12) ? 0.7 : 0.0;
  }
  dyn_opt_fit_pulse(t, e, 50, 1, 1.0, x);
  CHECK(fabs(x[0] - 0.2) < 1e-12 && fabs(x[1] - 0.6) < 1e-12 && fabs(x[2] - 0.7) < 1e-12);
  /* ... and through the activation it makes: a(t) of the pulse 0.2 .. 0.6 s at 0.7 from the
     forward law integrated here by RK4 at 0.1 ms (independent of the fit's closed form), sampled
     every 20 ms; the fit's grids are the rows and 0.02 in level, so it must return the pulse
     exactly (to the integration error, far below a grid step) */
  double act[50], av = 0;
  for (int k = 0; k < 50; k++) {
    act[k] = av;
    for (int m2 = 0; m2 < 200; m2++) {
      double tt = 0.02 * k + 1e-4 * m2, h = 1e-4;
      double ee = (tt >= 0.2 - 1e-12 && tt < 0.6 - 1e-12) ? 0.7 : 0.0;
      double k1 = dyn_muscle_simm4_activation_deriv(ee, av, 7.667, 1.459854, 0.1);
      double k2 = dyn_muscle_simm4_activation_deriv(ee, av + 0.5 * h * k1, 7.667, 1.459854, 0.1);
      double k3 = dyn_muscle_simm4_activation_deriv(ee, av + 0.5 * h * k2, 7.667, 1.459854, 0.1);
      double k4 = dyn_muscle_simm4_activation_deriv(ee, av + h * k3, 7.667, 1.459854, 0.1);
      av += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  }
  dyn_opt_fit_pulse_activation(t, act, 50, 1, 1.0, 0.0, 7.667, 1.459854, 0.1, x);
  CHECK(fabs(x[0] - 0.2) < 1e-12 && fabs(x[1] - 0.6) < 1e-12 && fabs(x[2] - 0.7) < 1e-9);
  dyn_optimizer_destroy(o);

  /* 4. med_gas alone cannot make the nominal kick's hip torques: residual reported, the
     search still returns its best */
  const char *one[1] = {"med_gas"};
  dyn_optimize_def d = dyn_optimize_def_default();
  d.muscles = one;
  d.nmuscle = 1;
  d.max_evals = 40;
  d.threads = 2;
  o = dyn_optimizer_create("data/params_forward.txt", "data/kick.mot", &d, &err);
  CHECK(o != NULL);
  if (o) {
    CHECK_STATUS(dyn_optimizer_static(o, &so, &err), DYN_OK);
    CHECK(so.nfeasible < so.nframe / 2);
    CHECK(so.max_residual_Nm > 10); /* the nominal kick's hip needs tens of N m */
    dyn_optimize_static_free(&so);
    dyn_optimize_result res;
    CHECK_STATUS(dyn_optimizer_run(o, NULL, &res, &err), DYN_OK);
    CHECK(res.has_static && res.static_max_residual_Nm > 10);
    CHECK(isfinite(res.best.rms_deg) && res.best.rms_deg > 0.5);
    CHECK(res.best.rms_deg <= res.static_eval.rms_deg + 0.05); /* never worse than the guess */
    dyn_optimize_result_free(&res);
    dyn_optimizer_destroy(o);
  }
  dyn_msl_free(&msl);
  return check_summary();
}
