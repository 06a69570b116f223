/* function_test.c -- dyn_function_prepare / eval / copy / free against hand values
 * (docs/formats.md#function-evaluation). References are polynomials evaluated by hand, never our
 * own output:
 *  - FMM SPLINE reproduces a cubic exactly for n >= 4 (its end conditions match the third
 *    derivative of the cubic through the 4 end points, which for cubic data IS the cubic);
 *  - for n = 3 it is the parabola through the 3 points; for n = 2 the line.
 * Tolerances: 1e-11 relative + 1e-12 absolute -- the tridiagonal solve on O(10) values loses a
 * few ulps per knot (~1e-14), so 1e-11 leaves room without hiding a wrong coefficient (a wrong
 * end condition gives errors of order 1e-2 here). */
#include <stdlib.h>

#include "check.h"
#include "dynsim_io.h"

static dyn_function make(dyn_function_kind kind, int n, const double *x, const double *y) {
  dyn_function f;
  memset(&f, 0, sizeof f);
  f.id = -1;
  f.kind = kind;
  f.n = n;
  f.x = malloc((size_t)n * sizeof(double));
  f.y = malloc((size_t)n * sizeof(double));
  memcpy(f.x, x, (size_t)n * sizeof(double));
  memcpy(f.y, y, (size_t)n * sizeof(double));
  return f;
}

/* p(x) = 2 - x + 0.5 x^2 + 0.25 x^3 */
static double p(double x) { return 2 - x + 0.5 * x * x + 0.25 * x * x * x; }
static double dp(double x) { return -1 + x + 0.75 * x * x; }
static double ddp(double x) { return 1 + 1.5 * x; }

static void test_cubic_exact(void) {
  double x[6] = {0.0, 1.0, 2.5, 3.0, 4.5, 6.0}, y[6];
  for (int i = 0; i < 6; i++) y[i] = p(x[i]);
  for (int n = 4; n <= 6; n++) {
    dyn_function f = make(DYN_FUNC_NATURAL_CUBIC, n, x, y);
    CHECK_STATUS(dyn_function_prepare(&f), DYN_OK);
    double xs[] = {0.0, 0.3, 1.0, 1.7, 2.9, x[n - 1] - 0.1, x[n - 1]};
    for (int i = 0; i < 7; i++) {
      double d1, d2;
      double v = dyn_function_eval(&f, xs[i], &d1, &d2);
      CHECK_NEAR(v, p(xs[i]), 1e-12, 1e-11);
      CHECK_NEAR(d1, dp(xs[i]), 1e-12, 1e-11);
      CHECK_NEAR(d2, ddp(xs[i]), 1e-11, 1e-10); /* 2nd derivative: one more difference */
    }
    /* linear extrapolation with the end slope; second derivative 0 outside
     * (docs/formats.md#function-evaluation) */
    double d1, d2;
    double v = dyn_function_eval(&f, -2.0, &d1, &d2);
    CHECK_NEAR(v, p(0) + dp(0) * -2.0, 1e-12, 1e-11); /* = 4 */
    CHECK_NEAR(d1, dp(0), 1e-12, 1e-11);
    CHECK(d2 == 0.0);
    double xe = x[n - 1];
    v = dyn_function_eval(&f, xe + 2.0, &d1, &d2);
    CHECK_NEAR(v, p(xe) + dp(xe) * 2.0, 1e-12, 1e-11);
    CHECK_NEAR(d1, dp(xe), 1e-12, 1e-11);
    CHECK(d2 == 0.0);
    dyn_function_free(&f);
    CHECK(f.x == NULL && f.coef == NULL && f.n == 0);
  }
}

/* non-polynomial data: interpolates the knots and is C2 at interior knots */
static void test_cubic_smooth(void) {
  double x[7] = {-360, -100, -20, 0, 15, 90, 360}, y[7] = {1, 0.3, -2, 0, 4, 4.5, -1};
  dyn_function f = make(DYN_FUNC_NATURAL_CUBIC, 7, x, y);
  CHECK_STATUS(dyn_function_prepare(&f), DYN_OK);
  for (int i = 0; i < 7; i++) CHECK_NEAR(dyn_function_eval(&f, x[i], NULL, NULL), y[i], 1e-12, 1e-12);
  for (int i = 1; i < 6; i++) {
    /* derivatives just left and right of a knot: cubic pieces differ by O(h) there, with
       h = 1e-7 the jump allowed is ~1e-7 * |d3| (d3 < 1e-2 here) -> tol 1e-8 */
    double l1, l2, r1, r2, h = 1e-7;
    dyn_function_eval(&f, x[i] - h, &l1, &l2);
    dyn_function_eval(&f, x[i] + h, &r1, &r2);
    CHECK_NEAR(l1, r1, 1e-8, 0);
    CHECK_NEAR(l2, r2, 1e-8, 0);
  }
  dyn_function_free(&f);
}

static void test_parabola_line(void) {
  /* q(x) = 1 + 2x - 3x^2 through 3 points -> the parabola itself */
  double x[3] = {0, 1, 3}, y[3] = {1, 0, -20};
  dyn_function f = make(DYN_FUNC_NATURAL_CUBIC, 3, x, y);
  CHECK_STATUS(dyn_function_prepare(&f), DYN_OK);
  double d1, d2;
  double v = dyn_function_eval(&f, 2.0, &d1, &d2);
  CHECK_NEAR(v, 1 + 4 - 12, 1e-12, 1e-11);
  CHECK_NEAR(d1, 2 - 12, 1e-12, 1e-11);
  CHECK_NEAR(d2, -6, 1e-12, 1e-11);
  dyn_function_free(&f);

  /* two points: the line; the identity function of a SIMM gencoord */
  double xl[2] = {-360, 360};
  f = make(DYN_FUNC_NATURAL_CUBIC, 2, xl, xl);
  CHECK_STATUS(dyn_function_prepare(&f), DYN_OK);
  v = dyn_function_eval(&f, 37.5, &d1, &d2);
  CHECK_NEAR(v, 37.5, 1e-13, 1e-13);
  CHECK_NEAR(d1, 1.0, 1e-15, 0);
  CHECK(d2 == 0.0);
  CHECK_NEAR(dyn_function_eval(&f, 400, NULL, NULL), 400, 1e-12, 1e-13);
  dyn_function_free(&f);
}

static void test_linear(void) {
  double x[3] = {0, 1, 3}, y[3] = {0, 2, 0};
  dyn_function f = make(DYN_FUNC_LINEAR, 3, x, y);
  CHECK_STATUS(dyn_function_prepare(&f), DYN_OK);
  double d1, d2;
  /* exact binary fractions: == is safe, but CHECK_NEAR with 1e-15 documents intent */
  CHECK_NEAR(dyn_function_eval(&f, 0.5, &d1, &d2), 1.0, 1e-15, 0);
  CHECK_NEAR(d1, 2.0, 1e-15, 0);
  CHECK(d2 == 0.0);
  CHECK_NEAR(dyn_function_eval(&f, 2.0, &d1, NULL), 1.0, 1e-15, 0);
  CHECK_NEAR(d1, -1.0, 1e-15, 0);
  CHECK_NEAR(dyn_function_eval(&f, -1.0, &d1, NULL), -2.0, 1e-15, 0); /* first slope */
  CHECK_NEAR(dyn_function_eval(&f, 4.0, &d1, NULL), -1.0, 1e-15, 0);  /* last slope */
  CHECK_NEAR(d1, -1.0, 1e-15, 0);
  dyn_function_free(&f);
}

static void test_step(void) {
  double x[3] = {0, 1, 2}, y[3] = {1, 2, 3};
  dyn_function f = make(DYN_FUNC_STEP, 3, x, y);
  CHECK_STATUS(dyn_function_prepare(&f), DYN_OK);
  double d1 = 9, d2 = 9;
  CHECK(dyn_function_eval(&f, -1, &d1, &d2) == 1.0); /* y0 below for data functions */
  CHECK(d1 == 0.0 && d2 == 0.0);
  CHECK(dyn_function_eval(&f, 0.0, NULL, NULL) == 1.0);
  CHECK(dyn_function_eval(&f, 0.5, NULL, NULL) == 1.0);
  CHECK(dyn_function_eval(&f, 1.0, NULL, NULL) == 2.0);
  CHECK(dyn_function_eval(&f, 1.0 - 1e-14, NULL, NULL) == 2.0); /* round-off allowance */
  CHECK(dyn_function_eval(&f, 1.0 - 1e-6, NULL, NULL) == 1.0);
  CHECK(dyn_function_eval(&f, 5.0, NULL, NULL) == 3.0);
  f.step_zero_below = 1; /* excitations: 0 before the first point
                            (docs/formats.md#msl-excitations) */
  CHECK(dyn_function_eval(&f, -1, NULL, NULL) == 0.0);
  CHECK(dyn_function_eval(&f, 0.0, NULL, NULL) == 1.0);
  dyn_function g;
  CHECK_STATUS(dyn_function_copy(&g, &f), DYN_OK);
  CHECK(g.x != f.x && g.n == 3 && g.step_zero_below == 1 && g.x[2] == 2 && g.y[1] == 2);
  CHECK(dyn_function_eval(&g, 1.5, NULL, NULL) == 2.0);
  dyn_function_free(&f);
  dyn_function_free(&g);
  dyn_function_free(NULL);
}

/* GCV kind: coef filled elsewhere; eval uses them to degree 5. f(x) = x^5, Taylor at x_k:
   coef_j = C(5, j) x_k^(5-j). */
static void test_quintic_coef(void) {
  double x[6] = {0, 1, 2, 3, 4, 5}, y[6];
  for (int i = 0; i < 6; i++) y[i] = pow(x[i], 5);
  dyn_function f = make(DYN_FUNC_GCV, 6, x, y);
  CHECK_STATUS(dyn_function_prepare(&f), DYN_OK);
  f.coef = calloc(36, sizeof(double));
  const double binom[6] = {1, 5, 10, 10, 5, 1};
  for (int k = 0; k < 6; k++) {
    for (int j = 0; j <= 5; j++) f.coef[6 * k + j] = binom[j] * pow(x[k], 5 - j);
  }
  double d1, d2;
  double v = dyn_function_eval(&f, 1.5, &d1, &d2);
  CHECK_NEAR(v, 7.59375, 1e-12, 1e-12);
  CHECK_NEAR(d1, 5 * pow(1.5, 4), 1e-12, 1e-12);
  CHECK_NEAR(d2, 20 * pow(1.5, 3), 1e-12, 1e-12);
  /* above: end slope 5*5^4 = 3125 from the last interval's polynomial */
  v = dyn_function_eval(&f, 6.0, &d1, NULL);
  CHECK_NEAR(v, 3125 + 3125 * 1.0, 1e-9, 1e-12);
  CHECK_NEAR(d1, 3125, 1e-9, 1e-12);
  dyn_function_free(&f);
  /* GCV needs n >= 6 */
  f = make(DYN_FUNC_GCV, 5, x, y);
  CHECK_STATUS(dyn_function_prepare(&f), DYN_ERR_VALUE);
  dyn_function_free(&f);
}

static void test_bad(void) {
  double x[3] = {0, 1, 1}, y[3] = {0, 1, 2};
  dyn_function f = make(DYN_FUNC_NATURAL_CUBIC, 1, x, y);
  CHECK_STATUS(dyn_function_prepare(&f), DYN_ERR_VALUE); /* n < 2 */
  dyn_function_free(&f);
  f = make(DYN_FUNC_NATURAL_CUBIC, 3, x, y);
  CHECK_STATUS(dyn_function_prepare(&f), DYN_ERR_VALUE); /* repeated x */
  dyn_function_free(&f);
  double xd[3] = {0, 2, 1};
  f = make(DYN_FUNC_LINEAR, 3, xd, y);
  CHECK_STATUS(dyn_function_prepare(&f), DYN_ERR_VALUE); /* decreasing x */
  dyn_function_free(&f);
  double yn[3] = {0, NAN, 1}, xg[3] = {0, 1, 2};
  f = make(DYN_FUNC_STEP, 3, xg, yn);
  CHECK_STATUS(dyn_function_prepare(&f), DYN_ERR_VALUE); /* not finite */
  dyn_function_free(&f);
  CHECK_STATUS(dyn_function_prepare(NULL), DYN_ERR_VALUE);
  CHECK(isnan(dyn_function_eval(NULL, 0, NULL, NULL)));
}

int main(void) {
  test_cubic_exact();
  test_cubic_smooth();
  test_parabola_line();
  test_linear();
  test_step();
  test_quintic_coef();
  test_bad();
  return check_summary();
}
