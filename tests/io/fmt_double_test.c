/* fmt_double_test.c -- dyn_fmt_double (src/io/fmt_double.cpp: Dragonbox's shortest digits in
 * glibc's %g layout) gives byte for byte what the writers printed before: glibc's
 * strfromd "%.15g" when that reads back exactly, else "%.17g" (the reference below, written
 * here from glibc alone). Compared on
 *   - edge cases: zeros, subnormals, the extremes, every power of two and of ten with their
 *     neighbours, the %g style switches (1e-5, 1e-4, 1e15, 1e16, 1e17), small integers;
 *   - exact ties at 17 digits (v = n 2^-q whose exact expansion has 18 digits), which glibc
 *     rounds to even (so does Dragonbox's default tie rule; half-up would differ);
 *   - random bit patterns over the whole range and random values of the writers' sizes
 *     (angles, torques, times, short decimals): DYN_FMT_N of each (default 400,000; the
 *     session that wrote this ran 50,000,000 once, see benchmarks/README.md);
 *   - under a comma locale (LC_NUMERIC, when the machine has one), the same bytes with '.'.
 * Any difference fails with the value's bits and both texts. */
#define _GNU_SOURCE
#include <float.h>
#include <locale.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "io/io_internal.h"

static long n_cmp = 0, n_bad = 0, n_ties = 0, n_ties_even = 0;

/* glibc's bytes: the writers' formatter before fmt_double.cpp (C locale) */
static void ref_fmt(char *buf, size_t size, double v) {
  strfromd(buf, size, "%.15g", v);
  if (strtod(buf, NULL) != v) strfromd(buf, size, "%.17g", v);
}

static void cmp1(double v) {
  char a[64], b[64];
  ref_fmt(a, sizeof a, v);
  const size_t nb = dyn_fmt_double(b, sizeof b, v);
  n_cmp++;
  if (strcmp(a, b) != 0 || nb != strlen(b) || nb > DYN_FMT_DOUBLE_MAX) {
    if (n_bad++ < 20) {
      uint64_t bits;
      memcpy(&bits, &v, sizeof bits);
      fprintf(stderr, "bits 0x%016llx: glibc '%s', dyn_fmt_double '%s'\n",
              (unsigned long long)bits, a, b);
    }
  }
}

static void cmp_pm(double v) {
  cmp1(v);
  cmp1(-v);
}

static void cmp_around(double v) { /* v and its two neighbours, both signs */
  cmp_pm(v);
  cmp_pm(nextafter(v, INFINITY));
  cmp_pm(nextafter(v, 0.0));
}

static uint64_t rng_state = 0x9e3779b97f4a7c15ULL;
static uint64_t rng(void) { /* splitmix64 */
  uint64_t z = (rng_state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
static double unif(void) { return (double)(rng() >> 11) * 0x1p-53; } /* [0, 1) */

int main(void) {
  const char *ns = getenv("DYN_FMT_N");
  const long N = ns ? atol(ns) : 400000L;

  /* edge cases */
  cmp_pm(0.0);
  cmp_around(DBL_MIN);
  cmp_around(DBL_MAX);
  cmp_around(0x1p-1074);
  cmp_pm(nextafter(0x1p-1074, 1.0));
  cmp_pm(nextafter(DBL_MIN, 0.0)); /* largest subnormal */
  for (int e = -1074; e <= 1023; e++) cmp_around(ldexp(1.0, e));
  for (int e = -323; e <= 308; e++) {
    char s[32];
    snprintf(s, sizeof s, "1e%d", e);
    cmp_around(strtod(s, NULL));
    snprintf(s, sizeof s, "9.999999999999999e%d", e);
    cmp_around(strtod(s, NULL));
    snprintf(s, sizeof s, "5e%d", e);
    cmp_around(strtod(s, NULL));
  }
  for (int i = 0; i <= 100000; i++) cmp_pm((double)i);
  for (int i = 0; i <= 100000; i++) cmp_pm(i * 0.01); /* the writers' time columns */
  for (int i = 0; i <= 100000; i++) cmp_pm(i / 1000.0);
  for (int d = 1; d <= 17; d++) { /* 0.999..9 and 9.99..9 of every length, both roundings */
    char s[64];
    snprintf(s, sizeof s, "0.%.*s", d, "99999999999999999999");
    cmp_around(strtod(s, NULL));
    snprintf(s, sizeof s, "9.%.*se15", d, "99999999999999999999");
    cmp_around(strtod(s, NULL));
  }
  cmp_pm(1.0 / 3.0);
  cmp_pm(2.0 / 3.0);
  cmp_pm(0.1);
  cmp_pm(0.1 + 0.2);

  /* ties at 17 digits: |v| = n 2^-q, n odd, n 5^q in [1e17, 1e18) */
  for (int q = 1; q <= 25; q++) {
    unsigned __int128 p5 = 1;
    for (int i = 0; i < q; i++) p5 *= 5;
    const unsigned __int128 lo = (unsigned __int128)100000000000000000ULL;
    uint64_t nmin = (uint64_t)((lo + p5 - 1) / p5), nmax = (uint64_t)((lo * 10 - 1) / p5);
    if (nmax >= (1ULL << 53)) nmax = (1ULL << 53) - 1;
    if (nmin > nmax) continue;
    for (int k = 0; k < 4000; k++) {
      uint64_t n = nmin + rng() % (nmax - nmin + 1);
      n |= 1;
      if (n > nmax) n -= 2;
      const double v = ldexp((double)n, -q);
      char s15[64];
      strfromd(s15, sizeof s15, "%.15g", v);
      if (strtod(s15, NULL) == v) continue; /* short: the %.15g path, no tie at 17 */
      n_ties++;
      /* the 17th digit: glibc kept it (even) or raised it from odd */
      unsigned __int128 D = (unsigned __int128)n * p5;
      if ((uint64_t)(D / 10) % 2 == 0) n_ties_even++;
      cmp_pm(v);
    }
  }
  printf("ties at 17 digits compared: %ld (%ld of them round down to even)\n", n_ties,
         n_ties_even);
  CHECK(n_ties > 1000);     /* the tie path was exercised ... */
  CHECK(n_ties_even > 100); /* ... including where half-up would differ from glibc */

  /* random bit patterns over the whole range (NaN and infinities left out) */
  for (long i = 0; i < N; i++) {
    uint64_t bits = rng();
    double v;
    memcpy(&v, &bits, sizeof v);
    if (!isfinite(v)) continue;
    cmp1(v);
  }
  /* values of the writers' sizes: angles, velocities, torques, forces */
  for (long i = 0; i < N; i++) {
    const double scale = pow(10.0, -6.0 + 12.0 * unif());
    cmp1((2.0 * unif() - 1.0) * scale);
  }
  /* short decimals (parameters read from text, multiples of a step) */
  for (long i = 0; i < N / 4; i++) {
    const int dec = (int)(rng() % 10);
    const double v = (double)((int64_t)(rng() % 2000001) - 1000000) / pow(10.0, dec);
    cmp1(v);
  }
  printf("doubles compared with glibc: %ld, different: %ld\n", n_cmp, n_bad);
  CHECK(n_bad == 0);

  /* non-finite values keep glibc's words */
  {
    char a[64], b[64];
    const double nf[] = {INFINITY, -INFINITY, NAN, -NAN};
    for (int i = 0; i < 4; i++) {
      ref_fmt(a, sizeof a, nf[i]);
      dyn_fmt_double(b, sizeof b, nf[i]);
      CHECK(strcmp(a, b) == 0);
    }
  }
  /* a small buffer is cut and terminated, as strfromd does */
  {
    char b[8];
    CHECK(dyn_fmt_double(b, sizeof b, -1.2345678901234567) == 7);
    CHECK(strcmp(b, "-1.2345") == 0);
  }

  /* locale-proof: the bytes of the C locale under a comma locale */
  const char *comma[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "fr_FR.utf8", "nl_NL.UTF-8"};
  int have = 0;
  for (size_t i = 0; i < sizeof comma / sizeof *comma && !have; i++) {
    have = setlocale(LC_NUMERIC, comma[i]) != NULL;
  }
  if (have) {
    char c[64];
    strfromd(c, sizeof c, "%.3f", 1.5);
    CHECK(strchr(c, ',') != NULL); /* the locale does use a comma */
    const double vs[] = {1.5, -0.1, 123456.789, 1e-7, 2.0 / 3.0};
    setlocale(LC_NUMERIC, "C");
    char ref[5][64];
    for (int i = 0; i < 5; i++) ref_fmt(ref[i], sizeof ref[i], vs[i]);
    for (size_t i = 0; i < sizeof comma / sizeof *comma; i++) {
      if (setlocale(LC_NUMERIC, comma[i])) break;
    }
    for (int i = 0; i < 5; i++) {
      char b[64];
      dyn_fmt_double(b, sizeof b, vs[i]);
      CHECK(strcmp(b, ref[i]) == 0);
    }
    setlocale(LC_NUMERIC, "C");
  } else {
    printf("no comma locale installed: the locale part was not run (fmt_double.cpp consults "
           "none)\n");
  }
  return check_summary();
}
