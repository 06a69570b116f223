/* simcore_test.c -- src/sim/ (def.c, core.c) without Simbody:
 *  1. defs: the defaults, each refusal of dyn_sim_check_def and dyn_inverse_check_*, the name
 *     tables both ways;
 *  2. discontinuities: the kick_guess pulses' onsets and offsets (read from the muscle info,
 *     levels 0 left out) plus the def's own list, sorted, with near-duplicates merged; the
 *     integration segments of a step around them (end, restart, limit, input clamp);
 *  3. excitations: the file's pulses at times inside and outside them, a callback's values
 *     clamped to [0, 1] and counted, a failing callback;
 *  4. one muscle: vmt = -sum r u by hand enters the muscle model; the Jacobian columns equal
 *     central differences of the muscle model;
 *  5. the initial fibre length balances the muscle (dlm/dt = 0 at vmt = 0);
 *  6. gencoord step excitations as CVODE roots (q - knot by hand) and held pieces;
 *  7. path switches counted; the Jacobian's sparsity pattern by hand; forward-difference
 *     columns of a hand-differentiated function; the initial state from the def. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "model_fixture.h"
#include "sim/sim.h"

static void defs(const struct dyn_model *md) {
  dyn_sim_def d = dyn_sim_def_default();
  dyn_error err;
  CHECK(d.integrator == DYN_INTEGRATOR_CVODE && d.accuracy == 1e-6 && d.muscles == 1);
  CHECK_STATUS(dyn_sim_check_def(md, &d, &err), DYN_OK);
  CHECK_STATUS(dyn_sim_check_def(NULL, &d, &err), DYN_ERR_BAD_ARG);
  d.accuracy = 1;
  CHECK_STATUS(dyn_sim_check_def(md, &d, &err), DYN_ERR_BAD_ARG);
  CHECK_STR_CONTAINS(err.message, "accuracy (1)");
  d = dyn_sim_def_default();
  d.internal_magic = 0;
  CHECK_STATUS(dyn_sim_check_def(md, &d, NULL), DYN_ERR_BAD_ARG);
  for (int i = 0; i < 3; i++) {
    CHECK(dyn_integrator_from_name(dyn_integrator_name((dyn_integrator)i)) == i);
    CHECK(dyn_muscle_law_from_name(dyn_muscle_law_name((dyn_muscle_law)i)) == i);
  }
  CHECK(dyn_integrator_name((dyn_integrator)3) == NULL && dyn_integrator_from_name("rk4") == -1);
  CHECK(strcmp(dyn_muscle_law_name(DYN_MUSCLE_THELEN2003_GAIT2392), "thelen2003-gait2392") == 0);
  CHECK(dyn_muscle_law_from_name(NULL) == -1);

  dyn_inverse_def id = dyn_inverse_def_default();
  double q[2] = {0, 0};
  CHECK(id.include_gravity == 1 && id.reaction_joint == -1);
  CHECK_STATUS(dyn_inverse_check_args(md, &id, 1, q, q, q, 2, q, &err), DYN_OK);
  CHECK_STATUS(dyn_inverse_check_args(md, &id, 1, q, q, q, 3, q, &err), DYN_ERR_BAD_ARG);
  CHECK_STR_CONTAINS(err.message, "nq is 3");
  CHECK_STATUS(dyn_inverse_check_args(md, &id, -1, q, q, q, 2, q, &err), DYN_ERR_BAD_ARG);
  id.nload = 2; /* loads NULL */
  CHECK_STATUS(dyn_inverse_check_args(md, &id, 1, q, q, q, 2, q, &err), DYN_ERR_BAD_ARG);
  id = dyn_inverse_def_default();
  id.reactions = (dyn_reaction *)q;
  id.reaction_joint = md->mm.njoint;
  CHECK_STATUS(dyn_inverse_check_args(md, &id, 1, q, q, q, 2, q, &err), DYN_ERR_BAD_ARG);
  id.internal_magic = 0;
  CHECK_STATUS(dyn_inverse_check_args(md, &id, 1, q, q, q, 2, q, &err), DYN_ERR_BAD_ARG);
  CHECK_STATUS(dyn_inverse_check_frame(md, 4, q, q, q, &err), DYN_OK);
  q[1] = INFINITY;
  CHECK_STATUS(dyn_inverse_check_frame(md, 4, q, q, q, &err), DYN_ERR_BAD_ARG);
  CHECK_STR_CONTAINS(err.message, "frame 4: ");
}

static void breaks(const struct dyn_model *md) {
  const double extra[4] = {0.6, 0.6 + 1e-11, NAN, 0.05};
  dyn_sim_def d = dyn_sim_def_default();
  d.discontinuity_s = extra;
  d.ndiscontinuity = 4;
  dyn_simcore c;
  dyn_error err;
  CHECK_STATUS(dyn_simcore_init(&c, md, &d, &err), DYN_OK);
  CHECK(c.nmuscle == md->mm.nmuscle && c.def.discontinuity_s == NULL);
  /* expected: every pulse edge with a nonzero level, 0.6 once, 0.05 */
  double want[64];
  int n = 0;
  want[n++] = 0.6;
  want[n++] = 0.05;
  for (int im = 0; im < md->mm.nmuscle; im++) {
    const dyn_muscle_info *mi = &md->mm.muscle[im].info;
    CHECK(mi->has_pulse);
    if (mi->level != 0 && mi->offset_s > mi->onset_s) {
      want[n++] = mi->onset_s;
      want[n++] = mi->offset_s;
    }
  }
  for (int i = 0; i < c.nbreak; i++) {
    int found = 0;
    for (int k = 0; k < n; k++) found += want[k] == c.breaks[i];
    CHECK(found >= 1);
    if (i) CHECK(c.breaks[i] > c.breaks[i - 1] + 1e-9);
  }
  for (int k = 0; k < n; k++) {
    int found = 0;
    for (int i = 0; i < c.nbreak; i++) found += want[k] == c.breaks[i];
    CHECK(found == 1);
  }
  /* segments: a step inside a gap, a step over a discontinuity, a step after the last one */
  double te, limit;
  int restart;
  dyn_simcore_segment(&c, 0.3, 0.35, &te, &restart, &limit);
  CHECK(te == 0.35 && !restart && limit == 0.6);
  CHECK(c.clamp_t == 0.6 - dyn_sim_break_delta(0.6));
  CHECK(dyn_simcore_input_time(&c, 0.7) == c.clamp_t && dyn_simcore_input_time(&c, 0.3) == 0.3);
  dyn_simcore_segment(&c, 0.55, 0.65, &te, &restart, &limit);
  CHECK(te == 0.6 && restart && limit == 0.6);
  dyn_simcore_segment(&c, 0.6 + 1e-11, 0.65, &te, &restart, &limit); /* 0.6 counts as reached */
  CHECK(te == 0.65 && !restart && isinf(c.clamp_t) && isinf(limit)); /* none left: no restart */
  dyn_simcore_free(&c);
}

static double g_value[16];
static int g_fail;
static int excite(double t, int n, double *e, void *ud) {
  (void)t;
  (void)ud;
  for (int i = 0; i < n; i++) e[i] = g_value[i];
  return g_fail;
}

static void excitations(const struct dyn_model *md) {
  dyn_sim_def d = dyn_sim_def_default();
  dyn_simcore c;
  dyn_error err;
  CHECK_STATUS(dyn_simcore_init(&c, md, &d, &err), DYN_OK);
  const double q[2] = {0, 0};
  for (int k = 0; k < 8; k++) {
    const double t = 0.05 * k + 0.01;
    const double *e = dyn_simcore_excitations(&c, t, q);
    for (int im = 0; im < md->mm.nmuscle; im++) {
      const dyn_muscle_info *mi = &md->mm.muscle[im].info;
      CHECK(e[im] == (t >= mi->onset_s && t < mi->offset_s ? mi->level : 0.0));
    }
  }
  CHECK(c.warnings[DYN_WARN_EXCITATION_CLAMP] == 0);
  dyn_simcore_free(&c);
  d.excitation = excite;
  CHECK_STATUS(dyn_simcore_init(&c, md, &d, &err), DYN_OK);
  const int nm = md->mm.nmuscle;
  for (int i = 0; i < nm; i++) g_value[i] = 0.5;
  g_value[0] = 1.5;
  g_value[1] = -0.2;
  g_value[2] = NAN;
  const double *e = dyn_simcore_excitations(&c, 0.1, q);
  CHECK(e[0] == 1 && e[1] == 0 && e[2] == 0 && e[3] == 0.5);
  CHECK(c.warnings[DYN_WARN_EXCITATION_CLAMP] == 3);
  g_fail = 1;
  CHECK(dyn_simcore_excitations(&c, 0.1, q) == e); /* the same time: the memo, no call */
  CHECK(dyn_simcore_excitations(&c, 0.2, q) == NULL && c.callback_failed);
  g_fail = 0;
  dyn_simcore_free(&c);
}

static void muscle(const struct dyn_model *md) {
  dyn_sim_def d = dyn_sim_def_default();
  d.excitation = excite;
  dyn_simcore c;
  dyn_error err;
  CHECK_STATUS(dyn_simcore_init(&c, md, &d, &err), DYN_OK);
  for (int i = 0; i < md->mm.nmuscle; i++) g_value[i] = 0.6;
  const double q[2] = {0.2, 0.9}, u[2] = {2.0, -3.0}, r[2] = {0.04, -0.03};
  const int im = 0;
  const dyn_muscle_params *p = &c.params[im];
  const double lmt = p->L0_m + p->Ls_m, a = 0.4, lm = p->L0_m;
  dyn_muscle_eval out;
  CHECK_STATUS(dyn_simcore_muscle(&c, im, 0.1, q, u, r, lmt, a, lm, &out), DYN_OK);
  const double vmt = -(0.04 * 2.0 + -0.03 * -3.0); /* -sum r u by hand */
  double adot, lmdot;
  const double F = dyn_muscle_derivs(p, 0.6, a, lm, lmt, vmt, &adot, &lmdot, NULL);
  CHECK(out.F == F && out.adot == adot && out.lmdot == lmdot && out.e == 0.6 && out.lmt == lmt);
  CHECK(F > 0);
  double J[6];
  dyn_simcore_muscle_jacobian(&c, im, 0.6, r, u, lmt, a, lm, J);
  for (int col = 0; col < 2; col++) {
    const double h = col ? 1e-6 * p->L0_m : 1e-6;
    double ap, lp, am, lmm;
    const double Fp = col ? dyn_muscle_derivs(p, 0.6, a, lm + h, lmt, vmt, &ap, &lp, NULL)
                          : dyn_muscle_derivs(p, 0.6, a + h, lm, lmt, vmt, &ap, &lp, NULL);
    const double Fm = col ? dyn_muscle_derivs(p, 0.6, a, lm - h, lmt, vmt, &am, &lmm, NULL)
                          : dyn_muscle_derivs(p, 0.6, a - h, lm, lmt, vmt, &am, &lmm, NULL);
    const double ref[3] = {(ap - am) / (2 * h), (lp - lmm) / (2 * h), (Fp - Fm) / (2 * h)};
    /* forward differences with h ~1.5e-8 x scale: error ~h f'' / 2 + eps f / h, ~1e-6 of
     * the column's scale; 1e-5 relative plus 1e-5 of that scale absolute */
    for (int k = 0; k < 3; k++) CHECK_NEAR(J[3 * col + k], ref[k], 1e-5 * (1 + fabs(ref[k])), 1e-5);
  }
  g_fail = 1;
  CHECK_STATUS(dyn_simcore_muscle(&c, im, 0.3, q, u, r, lmt, a, lm, &out), DYN_ERR_CALLBACK);
  g_fail = 0;
  dyn_simcore_free(&c);
}

static void equilibrium(fixture *x, const struct dyn_model *md) {
  dyn_sim_def d = dyn_sim_def_default();
  dyn_simcore c;
  dyn_error err;
  CHECK_STATUS(dyn_simcore_init(&c, md, &d, &err), DYN_OK);
  const double q[2] = {0.1, 0.8};
  int taut = 0;
  for (int im = 0; im < md->mm.nmuscle; im++) {
    const double lmt = length(x, im, q);
    double lm = NAN, adot, lmdot;
    const long clamps = c.warnings[DYN_WARN_FIBER_CLAMP];
    CHECK_STATUS(dyn_simcore_equilibrate(&c, im, lmt, 0.3, &lm), DYN_OK);
    dyn_muscle_derivs(&c.params[im], 0.3, 0.3, lm, lmt, 0, &adot, &lmdot, NULL);
    /* in equilibrium the fibre does not move at vmt = 0: measured |dlm/dt| <= 3.3e-13 m/s
     * over the kick muscles (the root is solved to round-off); 1e-10 m/s */
    if (c.warnings[DYN_WARN_FIBER_CLAMP] == clamps) {
      CHECK_NEAR(lmdot, 0, 1e-10, 0);
      taut++;
    }
  }
  CHECK(taut == md->mm.nmuscle); /* every kick muscle is taut at this pose */
  dyn_simcore_path_points(&c, 0, 4);
  dyn_simcore_path_points(&c, 0, 4);
  CHECK(c.warnings[DYN_WARN_PATH_SWITCH] == 0);
  dyn_simcore_path_points(&c, 0, 3);
  CHECK(c.warnings[DYN_WARN_PATH_SWITCH] == 1);
  dyn_simcore_free(&c);
}

/* f(y) = (y0 y1, sin y1, exp(y0) + y2^2): the Jacobian by hand */
static int fxy(double t, const double *y, double *f, void *ud) {
  (void)t;
  if (ud && y[0] > 5) return 7;
  f[0] = y[0] * y[1];
  f[1] = sin(y[1]);
  f[2] = exp(y[0]) + y[2] * y[2];
  return 0;
}

static void fd_columns(void) {
  const double y[3] = {0.5, 2.0, -3.0};
  double fy[3], J[9];
  for (int k = 0; k < 9; k++) J[k] = 99;
  fxy(0, y, fy, NULL);
  CHECK(dyn_sim_fd_columns(fxy, NULL, 0, y, fy, 3, 2, J) == 0);
  const double ref[6] = {y[1], 0, exp(y[0]), y[0], cos(y[1]), 0}; /* columns 0 and 1 */
  /* forward differences, h = 1.5e-8 max(1, |y|): truncation h f''/2 ~ 3e-8, round-off
   * eps f / h ~ 1e-8 */
  for (int k = 0; k < 6; k++) CHECK_NEAR(J[k], ref[k], 1e-7, 0);
  CHECK(J[6] == 99 && J[8] == 99); /* column 2 not asked for */
  const double big[3] = {5.0 - 1e-9, 0, 0}; /* y0 + h > 5: f fails, its code returned */
  fxy(0, big, fy, NULL);
  CHECK(dyn_sim_fd_columns(fxy, (void *)1, 0, big, fy, 3, 3, J) == 7);
}

static void initial_state(const struct dyn_model *md) {
  dyn_sim_def d = dyn_sim_def_default();
  dyn_simcore c;
  dyn_error err;
  const double q0[2] = {0.3, -0.2}, u0[2] = {1, 2};
  double q[2], u[2];
  CHECK_STATUS(dyn_simcore_init(&c, md, &d, &err), DYN_OK);
  dyn_simcore_initial_state(&c, q, u);
  CHECK(q[0] == md->mm.q[0].default_value && q[1] == md->mm.q[1].default_value);
  CHECK(u[0] == 0 && u[1] == 0);
  c.def.q0 = q0;
  c.def.u0 = u0;
  dyn_simcore_initial_state(&c, q, u);
  CHECK(q[0] == 0.3 && q[1] == -0.2 && u[0] == 1 && u[1] == 2);
  dyn_simcore_free(&c);
}

/* spin_q.msl: m_q's excitation is 0.8 for 5 <= q1 < 6.2 deg, 0.3 up to 20 deg, 0 above: three
 * jumps, three CVODE roots q1 (deg) - knot; the Simbody integrators get none */
static void roots(void) {
  fixture x;
  if (!load(&x, "tests/unit/fixtures/spin.jnt", "tests/unit/fixtures/spin_q.msl")) return;
  struct dyn_model md = fixture_handle(&x);
  dyn_sim_def d = dyn_sim_def_default();
  dyn_simcore c;
  dyn_error err;
  CHECK_STATUS(dyn_simcore_init(&c, &md, &d, &err), DYN_OK);
  CHECK(c.nroot == 3 && c.nbreak == 0);
  const double kDeg = 3.14159265358979323846 / 180, q[1] = {10 * kDeg};
  double g[3];
  dyn_simcore_roots(&c, q, g);
  /* q1 in degrees through user_per_si: 1e-12 deg of round-off */
  CHECK_NEAR(g[0], 10 - 5.0, 1e-12, 0);
  CHECK_NEAR(g[1], 10 - 6.2, 1e-12, 0);
  CHECK_NEAR(g[2], 10 - 20.0, 1e-12, 0);
  int im = -1;
  for (int k = 0; k < md.mm.nmuscle; k++) {
    if (md.mm.muscle[k].excitation_iq >= 0) im = k;
  }
  CHECK(im == c.root_m[0] && im >= 0);
  if (im < 0) return;
  /* held on the piece of q = 10 deg: 0.3 even at 5.5 deg, until the next lock */
  dyn_simcore_lock_pieces(&c, q, NULL);
  const double q55[1] = {5.5 * kDeg};
  CHECK(dyn_simcore_excitations(&c, 0.1, q55)[im] == 0.3);
  /* a root at the 6.2 knot falling: held just below it, on the 0.8 piece */
  const int dirs[3] = {0, -1, 0};
  dyn_simcore_lock_pieces(&c, q, dirs);
  CHECK(c.lock_x[im] == 6.2 - dyn_sim_break_delta(6.2));
  CHECK(dyn_simcore_excitations(&c, 0.2, q)[im] == 0.8);
  dyn_simcore_free(&c);
  d.integrator = DYN_INTEGRATOR_RK_MERSON;
  CHECK_STATUS(dyn_simcore_init(&c, &md, &d, &err), DYN_OK);
  CHECK(c.nroot == 0);
  dyn_simcore_free(&c);
  unload(&x);
}

static void pattern(void) {
  /* 2 q, 2 u, muscles at 4 and 6: columns 0..3 full (8 rows), 4..7 rows 2, 3 and the muscle's */
  const int first[2] = {4, 6};
  int colptr[9], rowind[64];
  dyn_sim_jacobian_pattern(8, 2, 2, first, 2, NULL, colptr, rowind);
  for (int col = 0; col < 4; col++) CHECK(colptr[col + 1] - colptr[col] == 8);
  for (int col = 4; col < 8; col++) {
    const int *r = rowind + colptr[col];
    const int own = col < 6 ? 4 : 6;
    CHECK(colptr[col + 1] - colptr[col] == 4);
    CHECK(r[0] == 2 && r[1] == 3 && r[2] == own && r[3] == own + 1);
  }
  CHECK(colptr[8] == 48);
  /* muscle 0 depends on mobility 1 only, muscle 1 on mobility 0 only: column q0 (and u0) has
   * the q, u rows and muscle 1's two, column q1 (and u1) muscle 0's; muscle columns as above */
  const char dep[4] = {0, 1, 1, 0};
  dyn_sim_jacobian_pattern(8, 2, 2, first, 2, dep, colptr, rowind);
  for (int col = 0; col < 4; col++) {
    const int *r = rowind + colptr[col];
    const int own = col % 2 == 0 ? 6 : 4;
    CHECK(colptr[col + 1] - colptr[col] == 6);
    CHECK(r[0] == 0 && r[1] == 1 && r[2] == 2 && r[3] == 3 && r[4] == own && r[5] == own + 1);
  }
  CHECK(colptr[8] == 40);
}

int main(void) {
  fixture x;
  if (load(&x, "models/kick/kick.jnt", "data/kick_guess.msl")) {
    struct dyn_model md = fixture_handle(&x);
    defs(&md);
    breaks(&md);
    excitations(&md);
    muscle(&md);
    equilibrium(&x, &md);
    initial_state(&md);
    unload(&x);
  }
  pattern();
  fd_columns();
  roots();
  return check_summary();
}
