// fmt_double.cpp -- dyn_fmt_double: the writers' number text (docs/formats.md#numbers) from
// the digits of Debian's double-conversion (Google's exact dtoa: Grisu with a bignum fallback),
// laid out the way glibc's %.15g / %.17g lay them out. The bytes are those strfromd gave
// (tests/io/fmt_double_test.c compares both on millions of doubles); it costs about a
// twentieth of the instructions, and no locale is ever consulted.
//
// What strfromd gave: "%.15g" when that reads back exactly, else "%.17g".
//  - %.15g reads back iff the shortest round-trip digit string has at most 15 digits, and then
//    its digits are the shortest ones: 15-digit decimals lie more than two ulps apart (relative
//    spacing >= 1e-15 > 2 * 2^-52 for normal numbers), so at most one of them lies within the value's rounding
//    interval, and it is both the correctly rounded %.15g and the padded shortest string.
//  - %.17g is the value correctly rounded to 17 digits. glibc rounds an exact tie to even;
//    double-conversion's PRECISION mode rounds it away from zero. A tie needs the exact binary
//    value to have exactly 18 significant decimal digits: with |v| = n 2^e, n odd, that is
//    e < 0 and n 5^-e in [1e17, 1e18) (the exact expansion is n 5^-e times 10^e). That case is
//    detected and rounded to even here (1 + 2^-17 = 1.00000762939453125 is one).
#include <double-conversion/double-to-string.h>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>

extern "C" {
#include "common/dyn_internal.h"
#include "io/io_internal.h"
}

namespace {

using double_conversion::DoubleToStringConverter;

// Lay out digits d[0..len) (no trailing zeros; value 0.d * 10^point) as %.<prec>g does
// (C11 7.21.6.1: exponent X = point - 1; style e if X < -4 or X >= prec, else f; trailing
// zeros and a bare point removed).
int layout(char *out, bool neg, const char *d, int len, int point, int prec) {
  char *p = out;
  if (neg) *p++ = '-';
  const int X = point - 1;
  if (X < -4 || X >= prec) {
    *p++ = d[0];
    if (len > 1) {
      *p++ = '.';
      memcpy(p, d + 1, (size_t)(len - 1));
      p += len - 1;
    }
    *p++ = 'e';
    *p++ = X < 0 ? '-' : '+';
    int ax = X < 0 ? -X : X;
    if (ax >= 100) *p++ = (char)('0' + ax / 100);
    *p++ = (char)('0' + ax / 10 % 10);
    *p++ = (char)('0' + ax % 10);
  } else if (X >= 0) {
    const int ni = X + 1;  // digits before the point
    for (int i = 0; i < ni; i++) *p++ = i < len ? d[i] : '0';
    if (len > ni) {
      *p++ = '.';
      memcpy(p, d + ni, (size_t)(len - ni));
      p += len - ni;
    }
  } else {
    *p++ = '0';
    *p++ = '.';
    for (int i = 0; i < -point; i++) *p++ = '0';
    memcpy(p, d, (size_t)len);
    p += len;
  }
  *p = '\0';
  return (int)(p - out);
}

int strip_zeros(const char *d, int len) {
  while (len > 1 && d[len - 1] == '0') len--;
  return len;
}

// The tie of |v| at 17 digits (see the top): returns 1 and the 17 digits rounded to even.
int tie17(double av, char *d, int *len, int *point) {
  uint64_t bits;
  memcpy(&bits, &av, sizeof bits);
  const int be = (int)(bits >> 52 & 0x7ff);
  uint64_t n = bits & ((UINT64_C(1) << 52) - 1);
  int e;
  if (be == 0) {
    e = -1074;  // subnormal: no tie (q > 25), but keep the arithmetic right
  } else {
    n |= UINT64_C(1) << 52;
    e = be - 1075;
  }
  if (n == 0) return 0;
  while (!(n & 1)) {
    n >>= 1;
    e++;
  }
  if (e >= 0 || -e > 25) return 0;  // 5^26 > 1e18: n 5^q cannot have 18 digits
  unsigned __int128 D = n;
  for (int i = 0; i < -e; i++) D *= 5;
  const unsigned __int128 lo = (unsigned __int128)100000000000000000ULL;  // 1e17
  if (D < lo || D >= lo * 10) return 0;
  uint64_t a = (uint64_t)(D / 10);  // 17 digits; the dropped digit is the 5 of the tie
  if (a & 1) a++;                  // to even (a odd, so a + 1 < 1e17 still has 17 digits)
  for (int i = 16; i >= 0; i--, a /= 10) d[i] = (char)('0' + a % 10);
  *len = strip_zeros(d, 17);
  *point = 18 + e;  // v = D 10^e and D has 18 digits
  return 1;
}

}  // namespace

extern "C" void dyn_fmt_double(char *buf, size_t size, double v) {
  if (!std::isfinite(v) || (v != 0 && std::fabs(v) < DBL_MIN)) {
    // non-finite values (no writer passes them) and subnormals, whose ulp is a larger share of
    // the value than the argument above allows: strfromd itself, as before
    dyn_fmt_number(buf, size, "%.15g", v);
    if (dyn_strtod(buf, nullptr) != v) dyn_fmt_number(buf, size, "%.17g", v);
    return;
  }
  char d[DoubleToStringConverter::kBase10MaximalLength + 2];
  char out[40];
  bool neg;
  int len, point;
  DoubleToStringConverter::DoubleToAscii(v, DoubleToStringConverter::SHORTEST, 0, d, sizeof d,
                                         &neg, &len, &point);
  neg = std::signbit(v);  // -0 prints as "-0", as printf does
  int prec = 15;
  if (len > 15) {
    prec = 17;
    // 17 shortest digits are the closest 17-digit string, i.e. the correctly rounded one
    // (ties aside); 16 need the 17th digit from PRECISION mode
    if (!tie17(std::fabs(v), d, &len, &point) && len == 16) {
      DoubleToStringConverter::DoubleToAscii(v, DoubleToStringConverter::PRECISION, 17, d,
                                             sizeof d, &neg, &len, &point);
      len = strip_zeros(d, len);
    }
  }
  const int n = layout(out, neg, d, len, point, prec);  // at most 24 characters
  if (size == 0) return;
  const size_t k = (size_t)n < size - 1 ? (size_t)n : size - 1;
  memcpy(buf, out, k);
  buf[k] = '\0';
}
