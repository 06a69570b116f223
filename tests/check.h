/* check.h -- the plain-C test macros shared by every test program (STYLE T1).
 * CHECK(c): the condition must hold. CHECK_NEAR(x, ref, abs_tol, rel_tol): |x - ref| <=
 * abs_tol + rel_tol * |ref|; each prints the expression, the values and the tolerance.
 * A test's main returns check_summary(): 0 when every check passed and at least one ran (a
 * program that checked nothing has tested nothing, and fails). */
#ifndef DYN_TESTS_CHECK_H
#define DYN_TESTS_CHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int check_failures_ = 0;
static int check_count_ = 0;

/* Remove a test's temporary directory and everything in it (rm -rf, the path quoted); the
 * status of system(), 0 on success. Callers decide whether a failure is a failed check. */
static inline int check_remove_dir(const char *dir) {
  const size_t n = strlen(dir) + 16;
  char *cmd = (char *)malloc(n);
  if (!cmd) return -1;
  snprintf(cmd, n, "rm -rf '%s'", dir);
  const int rc = system(cmd);
  free(cmd);
  return rc;
}

#define CHECK(c)                                                                           \
  do {                                                                                     \
    check_count_++;                                                                        \
    if (!(c)) {                                                                            \
      check_failures_++;                                                                   \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #c);               \
    }                                                                                      \
  } while (0)

#define CHECK_NEAR(x, ref, abs_tol, rel_tol)                                               \
  do {                                                                                     \
    double cx_ = (double)(x), cr_ = (double)(ref);                                         \
    double ct_ = (double)(abs_tol) + (double)(rel_tol)*fabs(cr_);                          \
    check_count_++;                                                                        \
    if (!(fabs(cx_ - cr_) <= ct_)) {                                                       \
      check_failures_++;                                                                   \
      fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.17g, %s = %.17g, |diff| = %.3g > tol %.3g\n", \
              __FILE__, __LINE__, #x, cx_, #ref, cr_, fabs(cx_ - cr_), ct_);              \
    }                                                                                      \
  } while (0)

#define CHECK_STATUS(expr, expected)                                                       \
  do {                                                                                     \
    int cs_ = (int)(expr);                                                                 \
    check_count_++;                                                                        \
    if (cs_ != (int)(expected)) {                                                          \
      check_failures_++;                                                                   \
      fprintf(stderr, "%s:%d: CHECK_STATUS failed: %s = %d, expected %s = %d\n", __FILE__, \
              __LINE__, #expr, cs_, #expected, (int)(expected));                           \
    }                                                                                      \
  } while (0)

#define CHECK_STR_CONTAINS(hay, needle)                                                    \
  do {                                                                                     \
    const char *ch_ = (hay);                                                               \
    check_count_++;                                                                        \
    if (!ch_ || !strstr(ch_, (needle))) {                                                  \
      check_failures_++;                                                                   \
      fprintf(stderr, "%s:%d: CHECK_STR_CONTAINS failed: \"%s\" does not contain \"%s\"\n", \
              __FILE__, __LINE__, ch_ ? ch_ : "(null)", (needle));                         \
    }                                                                                      \
  } while (0)

static int check_summary(void) {
  printf("%d checks, %d failed\n", check_count_, check_failures_);
  if (check_count_ == 0) {
    fprintf(stderr, "no check ran: a test that checks nothing fails\n");
    return 1;
  }
  return check_failures_ ? 1 : 0;
}

#endif
