// fmt_double.cpp -- dyn_fmt_double: the writers' number text (docs/formats.md#output-motion) from
// the shortest round-trip digits of Dragonbox (Debian libdragonbox-dev, header only: Junekey
// Jeon's exact shortest binary-to-decimal algorithm), laid out the way glibc's %.15g / %.17g
// lay them out. The bytes are those strfromd gave (tests/io/fmt_double_test.c compares both on
// millions of doubles) at a small share of the instructions, and no locale is ever consulted.
//
// What strfromd gave: "%.15g" when that reads back exactly, else "%.17g".
//  - %.15g reads back iff the shortest round-trip digit string has at most 15 digits, and then
//    its digits are the shortest ones: 15-digit decimals lie more than two ulps apart (relative
//    spacing >= 1e-15 > 2 * 2^-52 for normal numbers), so at most one of them lies within the
//    value's rounding interval, and it is both the correctly rounded %.15g and the padded
//    shortest string.
//  - %.17g is the value correctly rounded to 17 digits, an exact tie rounded to even. When the
//    shortest string has 17 digits it is that: Dragonbox returns, of the shortest strings, the
//    one closest to the value, and its default tie rule (binary_to_decimal_rounding to_even)
//    is glibc's. Every 17-digit neighbour reads back, so none is excluded. A tie needs the exact
//    value to have 18 significant digits (1 + 2^-17 = 1.00000762939453125 is one); the test
//    builds tens of thousands of them.
//    When the shortest has 16 digits (a third of the inverse run's numbers), the 17th is not in
//    it: round17 rounds the exact value itself, in integers (below), or, outside the range
//    where those fit (|v| below about 1e-10 or from 1e17 on), strfromd does.
#include <dragonbox/dragonbox.h>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>

extern "C" {
#include "common/dyn_internal.h"
#include "io/io_internal.h"
}

namespace {

const uint64_t kPow10[20] = {1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL, 1000000ULL,
                             10000000ULL, 100000000ULL, 1000000000ULL, 10000000000ULL,
                             100000000000ULL, 1000000000000ULL, 10000000000000ULL,
                             100000000000000ULL, 1000000000000000ULL, 10000000000000000ULL,
                             100000000000000000ULL, 1000000000000000000ULL,
                             10000000000000000000ULL};
const uint64_t kPow5[28] = {  // 5^t < 2^63 for t <= 27
    1ULL, 5ULL, 25ULL, 125ULL, 625ULL, 3125ULL, 15625ULL, 78125ULL, 390625ULL, 1953125ULL,
    9765625ULL, 48828125ULL, 244140625ULL, 1220703125ULL, 6103515625ULL, 30517578125ULL,
    152587890625ULL, 762939453125ULL, 3814697265625ULL, 19073486328125ULL, 95367431640625ULL,
    476837158203125ULL, 2384185791015625ULL, 11920928955078125ULL, 59604644775390625ULL,
    298023223876953125ULL, 1490116119384765625ULL, 7450580596923828125ULL};

const char kPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

// the 8 decimal digits of n < 10^8, leading zeros kept, into d[0..8): y = n 2^32 / 10^6 in 32.32
// fixed point, from above by at most 1 + 4.5e-6 n < 450 units of its last bit (the constant is
// ceil(2^48 / 10^6)), below the 2^32 / 10^6 that would spoil the last pair, so the integer part
// is the first pair and each multiplication of the fraction by 100 brings the next pair into it.
// Checked for every n < 10^8 by a scratch program (benchmarks/README.md, s6-inverse);
// tests/io/fmt_double_test.c compares the whole formatter with glibc.
inline void put2(unsigned r, char *d) { memcpy(d, kPairs + 2 * r, 2); }  // r < 100
inline void put8(uint32_t n, char *d) {
  uint64_t y = (((uint64_t)n * UINT64_C(281474977)) >> 16) + 1;
  put2((unsigned)(y >> 32), d);
  y = (y & 0xffffffffu) * 100;
  put2((unsigned)(y >> 32), d + 2);
  y = (y & 0xffffffffu) * 100;
  put2((unsigned)(y >> 32), d + 4);
  y = (y & 0xffffffffu) * 100;
  put2((unsigned)(y >> 32), d + 6);
}

// the decimal digits of n > 0 into d[0..len), written in 8-digit groups from the right, so up
// to 7 bytes before d get the top group's leading zeros (the caller's d has 8 spare bytes
// before it); returns len
int put_digits(uint64_t n, char *d) {
  // digit count from the bit length: floor(bits * log10(2)) is the count or one less
  const int t = ((64 - __builtin_clzll(n)) * 1233) >> 12;
  const int len = t + (t < 20 && n >= kPow10[t]);
  char *p = d + len;
  for (; n >= 100000000u; n /= 100000000u) put8((uint32_t)(n % 100000000u), p -= 8);
  if (n < 100) {
    put2((unsigned)n, p - 2);  // a 1-digit top group puts its leading zero at d[-1]
  } else {
    put8((uint32_t)n, p - 8);
  }
  return len;
}

// Lay out digits d[0..len) (no trailing zeros; value 0.d * 10^point) as %.<prec>g does
// (C11 7.21.6.1: exponent X = point - 1; style e if X < -4 or X >= prec, else f; trailing
// zeros and a bare point removed). d and out hold 48 bytes: runs of digits are copied 20 bytes
// at a time (a fixed size, no call) and the pointer moved by the run's length.
int layout(char *out, bool neg, const char *d, int len, int point, int prec) {
  char *p = out;
  if (neg) *p++ = '-';
  const int X = point - 1;
  if (X < -4 || X >= prec) {
    *p++ = d[0];
    if (len > 1) {
      *p++ = '.';
      memcpy(p, d + 1, 20);
      p += len - 1;
    }
    *p++ = 'e';
    *p++ = X < 0 ? '-' : '+';
    int ax = X < 0 ? -X : X;
    if (ax >= 100) *p++ = (char)('0' + ax / 100);
    *p++ = (char)('0' + ax / 10 % 10);
    *p++ = (char)('0' + ax % 10);
  } else if (X >= 0) {
    const int ni = X + 1;  // digits before the point (at most 17)
    memcpy(p, d, 20);
    for (int i = len; i < ni; i++) p[i] = '0';
    p += ni;
    if (len > ni) {
      *p++ = '.';
      memcpy(p, d + ni, 20);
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

// The 17 significant digits of av > 0 correctly rounded, half to even, into d (no trailing
// zeros; *len, *point as for layout) when av * 10^t fits the exact integer arithmetic below,
// t = 17 - point10, where point10 is the decimal point of av's shortest string. With av = m 2^e
// (m the 53-bit significand): av 10^t = m 5^t 2^(e+t), m 5^t < 2^53 5^27 < 2^116, and the
// rounding is a right shift with the bits shifted out compared with one half. d holds the 16
// shortest digits s16 on entry: when N = 10 s16 + (0..9), only the 17th digit is new. Returns 0
// when t is outside [0, 27] (the caller then asks strfromd).
int round17(double av, uint64_t s16, int point10, char *d, int *len, int *point) {
  const int t = 17 - point10;
  if (t < 0 || t > 27) return 0;
  uint64_t bits;
  memcpy(&bits, &av, sizeof bits);
  const uint64_t m = (bits & ((UINT64_C(1) << 52) - 1)) | (UINT64_C(1) << 52);  // normal only
  const int e = (int)(bits >> 52 & 0x7ff) - 1075;
  const unsigned __int128 P = (unsigned __int128)m * kPow5[t];
  const int k = e + t;  // av 10^t = P 2^k
  unsigned __int128 N;
  if (k >= 0) {
    if (k > 10) return 0;  // cannot happen for 16-digit values; keep the shift in range
    N = P << k;
  } else {
    const int sh = -k;
    if (sh > 120) return 0;
    N = P >> sh;
    const unsigned __int128 rem = P - (N << sh), half = (unsigned __int128)1 << (sh - 1);
    if (rem > half || (rem == half && (N & 1))) N++;
  }
  const uint64_t lo = UINT64_C(10000000000000000), hi = UINT64_C(100000000000000000);
  if (N < lo || N >= hi) return 0;  // not 17 digits: leave it to strfromd
  if (N >= s16 * 10 && N - s16 * 10 < 10) {
    d[16] = (char)('0' + (int)(N - s16 * 10));
  } else {
    put_digits((uint64_t)N, d);
  }
  int l = 17;
  while (l > 1 && d[l - 1] == '0') l--;
  *len = l;
  *point = point10;
  return 1;
}

}  // namespace

extern "C" size_t dyn_fmt_double(char *buf, size_t size, double v) {
  if (!std::isfinite(v) || (v != 0 && std::fabs(v) < DBL_MIN)) {
    // non-finite values (no writer passes them) and subnormals, whose ulp is a larger share of
    // the value than the argument above allows: strfromd itself, as before
    dyn_fmt_number(buf, size, "%.15g", v);
    if (dyn_strtod(buf, nullptr) != v) dyn_fmt_number(buf, size, "%.17g", v);
    return size ? strlen(buf) : 0;
  }
  char dbuf[56] = {}, *const d = dbuf + 8, out[48];  // d: 8 spare bytes before, 48 from it
  const bool neg = std::signbit(v);  // -0 prints as "-0", as printf does
  int len = 1, point = 1, prec = 15;
  if (v == 0) {
    d[0] = '0';
  } else {
    const auto r = jkj::dragonbox::to_decimal(std::fabs(v));  // no trailing zeros
    len = put_digits(r.significand, d);
    point = r.exponent + len;  // v = 0.d * 10^point
    if (len > 15) {
      prec = 17;
      if (len == 16 && !round17(std::fabs(v), r.significand, point, d, &len, &point)) {
        dyn_fmt_number(buf, size, "%.17g", v);
        return size ? strlen(buf) : 0;
      }
    }
  }
  const int n = layout(out, neg, d, len, point, prec);  // at most 24 characters
  if (size == 0) return 0;
  const size_t k = (size_t)n < size - 1 ? (size_t)n : size - 1;
  memcpy(buf, out, k);
  buf[k] = '\0';
  return k;
}
