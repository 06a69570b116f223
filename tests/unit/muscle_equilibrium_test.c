/* muscle_equilibrium_test.c -- src/muscle/equilibrium.c over a dense grid: the 7 muscles of the
 * docs/leg-data.md#model-card, lmt from 0.5 (Ls + L0) to 1.6 (Ls + L0) in steps of
 * 0.005 (Ls + L0), a = 0, 0.01, ..., 1, for model 4 (dynamics passive law and file passive
 * curve) and Thelen 2003. Every solve must return DYN_OK; taut solutions must have a residual
 * below 1e-8 F0 and (cross-check, T4) be rest points of the fibre dynamics; slack / floor
 * fallbacks must satisfy their documented conditions and occur only near lmt = Ls. */
#include <math.h>

#include "check.h"
#include "muscle/muscle.h"
#include "unit/muscle_test_curves.h"

typedef struct grid_stats {
  long n, ntaut, nslack, nfloor, bad_status, bad_res, bad_vel, bad_slack, bad_floor, bad_far;
  double max_res_F0, max_vel;
  int max_iter;
} grid_stats;

static void report_first(const char *what, const char *mus, double lmt, double a, double val) {
  fprintf(stderr, "  first %s: muscle %s lmt = %.10g a = %.2f value = %.3g\n", what, mus, lmt, a,
          val);
}

/* check_dynamics: the solution must be a zero-velocity rest point of dyn_muscle_derivs (true
 * for the model-4 dynamics passive law and for Thelen, not for the file passive curve) */
static void run_grid(const dyn_muscle_params *p0, const char *mus, int check_dynamics,
                     grid_stats *s) {
  dyn_muscle_params p = *p0;
  const double span = p.Ls_m + p.L0_m;
  const double w = p.L0_m * sin(p.alpha0_rad);
  const double lo = fmax(w, p.lm_min_norm * p.L0_m);
  for (int il = 0; il <= 220; il++) {
    double lmt = (0.5 + 0.005 * il) * span;
    for (int ia = 0; ia <= 100; ia++) {
      double a = 0.01 * ia, lm = NAN;
      dyn_muscle_eq_info info;
      dyn_error err;
      dyn_status st = dyn_muscle_calc_equilibrium(&p, lmt, a, &lm, &info, &err);
      s->n++;
      if (st != DYN_OK) {
        if (!s->bad_status++) report_first("failed solve", mus, lmt, a, (double)st);
        continue;
      }
      if (info.iterations > s->max_iter) s->max_iter = info.iterations;
      /* far from slack (lmt >= Ls + 0.5 L0) the tendon is strained by > 0.49 L0/Ls at the
       * floor fibre length and must win: a fallback there would hide a root-finder failure */
      if (info.kind != DYN_EQ_TAUT && lmt >= p.Ls_m + 0.5 * p.L0_m) {
        if (!s->bad_far++) report_first("fallback far from slack", mus, lmt, a, info.kind);
      }
      if (info.kind == DYN_EQ_TAUT) {
        s->ntaut++;
        double res = fabs(info.residual_N) / p.F0_N;
        if (res > s->max_res_F0) s->max_res_F0 = res;
        if (!(res <= 1e-8) || !(lm >= info.lm_lo_m && lm <= info.lm_hi_m)) {
          if (!s->bad_res++) report_first("residual/F0", mus, lmt, a, res);
        }
        if (check_dynamics) {
          double adot, lmdot;
          dyn_muscle_derivs(&p, a, a, lm, lmt, 0.0, &adot, &lmdot, NULL);
          if (fabs(lmdot) > s->max_vel) s->max_vel = fabs(lmdot);
          /* 1e-8 m/s: a residual r <= 1e-12 gives F~_V - A = r / cos(alpha) and, with the
           * model-4 slope dF~_V/dv~ >= d = 0.1 at rest, |lmdot| <= 1e-11 (L0/tau) / cos(alpha)
           * ~ 2e-11 / cos(alpha) m/s; Thelen's slope is similar for a >= a_min. Observed max
           * ~1.5e-9 m/s where the fibre is near its width (small cos(alpha)). */
          if (!(fabs(lmdot) <= 1e-8) || adot != 0.0) {
            if (!s->bad_vel++) report_first("|lmdot| m/s", mus, lmt, a, lmdot);
          }
        }
      } else if (info.kind == DYN_EQ_SLACK) {
        s->nslack++;
        /* documented: tendon slack even at the floor, lm = floor, force 0 */
        if (!(lmt - sqrt(fmax(lo * lo - w * w, 0.0)) <= p.Ls_m) || lm != lo || info.F_N != 0.0) {
          if (!s->bad_slack++) report_first("slack conditions", mus, lmt, a, lm);
        }
      } else {
        s->nfloor++;
        /* documented: the fibre at the floor is stronger than the tendon (residual < 0) */
        if (!(info.residual_N < 0.0) || lm != lo) {
          if (!s->bad_floor++) report_first("floor conditions", mus, lmt, a, info.residual_N);
        }
      }
    }
  }
}

static void check_stats(const char *label, const grid_stats *s) {
  printf("%-24s solves %ld taut %ld slack %ld floor %ld max|res|/F0 %.2e max|lmdot| %.2e m/s "
         "max evals %d\n",
         label, s->n, s->ntaut, s->nslack, s->nfloor, s->max_res_F0, s->max_vel, s->max_iter);
  CHECK(s->bad_status == 0);
  CHECK(s->bad_res == 0);
  CHECK(s->bad_vel == 0);
  CHECK(s->bad_slack == 0);
  CHECK(s->bad_floor == 0);
  CHECK(s->bad_far == 0);
  /* the grid reaches lmt < Ls for some muscles, but most points must be genuine roots */
  CHECK(s->ntaut > s->n / 2);
}

static void test_grids(const mtc_curves *c) {
  grid_stats s4 = {0}, sf = {0}, st = {0};
  for (int i = 0; i < MTC_NMUSCLE; i++) {
    dyn_muscle_params p = mtc_params(DYN_MUSCLE_SIMM4, &MTC_MUSCLES[i], c);
    run_grid(&p, MTC_MUSCLES[i].name, 1, &s4);
    p.eq_file_passive = 1;
    run_grid(&p, MTC_MUSCLES[i].name, 0, &sf);
    dyn_muscle_params t = mtc_params(DYN_MUSCLE_THELEN2003, &MTC_MUSCLES[i], NULL);
    run_grid(&t, MTC_MUSCLES[i].name, 1, &st);
  }
  check_stats("model 4", &s4);
  check_stats("model 4, file passive", &sf);
  check_stats("Thelen 2003", &st);
}

/* hand case: alpha0 = 0, linear tendon fT = 40 strain, a = 0, model-4 passive. At the root
 * 40 (lmt - lm - Ls)/Ls = e^{8(lm/L0 - 1) - 4}; take lm = 1.5 L0 (passive = 1): then
 * lmt = 1.5 L0 + Ls (1 + 1/40). The solver must return lm = 1.5 L0 (to 1e-12 m: the residual
 * slope is ~ 40/Ls + 8/L0 per m, so 1e-12 F0 of residual is < 1e-13 m). */
static void test_hand_case(const mtc_curves *c) {
  const double lin[] = {0.0, 0.0, 1.0, 40.0};
  dyn_function ten = mtc_make(DYN_FUNC_LINEAR, lin, 2);
  dyn_muscle_params p = mtc_params(DYN_MUSCLE_SIMM4, &MTC_MUSCLES[3], c); /* glut_max, 0 deg */
  p.tendon = &ten;
  double lmt = 1.5 * p.L0_m + p.Ls_m * (1.0 + 1.0 / 40.0), lm;
  dyn_muscle_eq_info info;
  CHECK_STATUS(dyn_muscle_calc_equilibrium(&p, lmt, 0.0, &lm, &info, NULL), DYN_OK);
  CHECK(info.kind == DYN_EQ_TAUT);
  CHECK_NEAR(lm, 1.5 * p.L0_m, 1e-12, 0.0);
  CHECK_NEAR(info.F_N, p.F0_N, 1e-8, 0.0);
  dyn_function_free(&ten);
}

static void test_errors(const mtc_curves *c) {
  dyn_muscle_params p = mtc_params(DYN_MUSCLE_SIMM4, &MTC_MUSCLES[0], c);
  dyn_error err;
  double lm = -1.0;
  CHECK_STATUS(dyn_muscle_calc_equilibrium(&p, 0.4, 1.5, &lm, NULL, &err), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(err.message, "expected activation in [0, 1], found 1.5");
  CHECK_STATUS(dyn_muscle_calc_equilibrium(&p, 0.4, -0.1, &lm, NULL, &err), DYN_ERR_VALUE);
  CHECK_STATUS(dyn_muscle_calc_equilibrium(&p, 0.4, NAN, &lm, NULL, &err), DYN_ERR_VALUE);
  CHECK_STATUS(dyn_muscle_calc_equilibrium(&p, INFINITY, 0.5, &lm, NULL, &err), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(err.message, "finite musculotendon length");
  CHECK(lm == -1.0); /* untouched on error */
  CHECK_STATUS(dyn_muscle_calc_equilibrium(&p, 0.4, 0.5, NULL, NULL, &err), DYN_ERR_BAD_ARG);
  dyn_muscle_params q = p;
  q.Ls_m = -0.1;
  CHECK_STATUS(dyn_muscle_calc_equilibrium(&q, 0.4, 0.5, &lm, NULL, &err), DYN_ERR_VALUE);
  CHECK_STR_CONTAINS(err.message, "tendon_slack_length");
  /* lmt shorter than Ls: documented slack fallback, not an error */
  dyn_muscle_eq_info info;
  CHECK_STATUS(dyn_muscle_calc_equilibrium(&p, 0.2, 0.5, &lm, &info, &err), DYN_OK);
  CHECK(info.kind == DYN_EQ_SLACK);
  CHECK(info.F_N == 0.0);
}

int main(void) {
  mtc_curves c = mtc_simm_curves();
  test_hand_case(&c);
  test_errors(&c);
  test_grids(&c);
  mtc_free_curves(&c);
  return check_summary();
}
