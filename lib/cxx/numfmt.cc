// Shortest round-trip number text in CPython's repr() style (see numfmt.h).
//
// The digits come from double-conversion's shortest mode (Grisu3 with a
// bignum fallback, so always the shortest correctly rounded digit string,
// the same one David Gay's dtoa mode 0 gives CPython). The layout follows
// CPython's format_float_short() for repr (mode 'r', float_repr_style
// 'short', flag Py_DTSF_ADD_DOT_0):
//   * with `decpt` such that v = 0.DIGITS * 10**decpt, exponent notation is
//     used iff decpt <= -4 or decpt > 16;
//   * exponent notation: first digit, then "." and the other digits if any,
//     then "e", the sign and at least two exponent digits ("1e-07",
//     "1.5e+300");
//   * fixed notation: leading "0." and zeros when decpt <= 0, trailing zeros
//     and ".0" when the value is integral ("123456789.0", "0.0", "-0.0").
// Non-finite values are written as json.dumps writes them: "Infinity",
// "-Infinity" and "NaN" (never "-NaN": json.dumps ignores a NaN's sign).
//
// No exceptions, no allocation, no locale.

#include "cxx/numfmt.h"
#include "cxx/ryu_d2s.h"

#include <double-conversion/double-to-string.h>

#include <cmath>
#include <cstring>

namespace {

using double_conversion::DoubleToStringConverter;

// Copies a string literal of known length (including its NUL).
template <size_t N>
size_t put_literal(char *out, const char (&lit)[N]) {
  std::memcpy(out, lit, N);
  return N - 1;
}

}  // namespace

extern "C" size_t morsim__numfmt_double(double v, char out[MORSIM__NUMFMT_MAX]) {
  if (!std::isfinite(v)) {
    if (std::isnan(v)) return put_literal(out, "NaN");
    return std::signbit(v) ? put_literal(out, "-Infinity") : put_literal(out, "Infinity");
  }

  char digits[DoubleToStringConverter::kBase10MaximalLength + 1];
  bool sign = false;
  int ndigits = 0;
  int decpt = 0;
  if (v != 0 && morsim__ryu_available()) {
    // The same digits, about 2.4x faster (cxx/ryu_d2s.cc; issue 13).
    sign = std::signbit(v);
    ndigits = morsim__ryu_digits(v, digits, &decpt);
  } else {
    DoubleToStringConverter::DoubleToAscii(v, DoubleToStringConverter::SHORTEST, 0, digits,
                                           static_cast<int>(sizeof digits), &sign, &ndigits,
                                           &decpt);
  }
  // Zero comes back as "0" with decpt 1 (as from dtoa); keep that shape.
  if (ndigits == 0) {
    digits[0] = '0';
    ndigits = 1;
    decpt = 1;
  }

  char *p = out;
  if (sign) *p++ = '-';

  if (decpt <= -4 || decpt > 16) {
    // d[.ddd]e(+|-)XX
    *p++ = digits[0];
    if (ndigits > 1) {
      *p++ = '.';
      std::memcpy(p, digits + 1, static_cast<size_t>(ndigits - 1));
      p += ndigits - 1;
    }
    int e = decpt - 1;
    *p++ = 'e';
    if (e < 0) {
      *p++ = '-';
      e = -e;
    } else {
      *p++ = '+';
    }
    // |e| <= 324: two or three digits.
    if (e >= 100) {
      *p++ = static_cast<char>('0' + e / 100);
      e %= 100;
    }
    *p++ = static_cast<char>('0' + e / 10);
    *p++ = static_cast<char>('0' + e % 10);
  } else if (decpt <= 0) {
    // 0.000ddd (decpt is -3..0)
    *p++ = '0';
    *p++ = '.';
    for (int i = decpt; i < 0; i++) *p++ = '0';
    std::memcpy(p, digits, static_cast<size_t>(ndigits));
    p += ndigits;
  } else if (decpt >= ndigits) {
    // ddd000.0 (decpt is at most 16)
    std::memcpy(p, digits, static_cast<size_t>(ndigits));
    p += ndigits;
    for (int i = ndigits; i < decpt; i++) *p++ = '0';
    *p++ = '.';
    *p++ = '0';
  } else {
    // ddd.ddd
    std::memcpy(p, digits, static_cast<size_t>(decpt));
    p += decpt;
    *p++ = '.';
    std::memcpy(p, digits + decpt, static_cast<size_t>(ndigits - decpt));
    p += ndigits - decpt;
  }
  *p = '\0';
  return static_cast<size_t>(p - out);
}

extern "C" size_t morsim__numfmt_int(long long v, char out[MORSIM__NUMFMT_MAX]) {
  // Two digits at a time from a table, written backwards into a scratch
  // area, then moved to the front. Works for LLONG_MIN via unsigned math.
  static const char pairs[201] =
      "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
      "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
      "8081828384858687888990919293949596979899";
  char tmp[24];
  char *end = tmp + sizeof tmp;
  char *p = end;
  unsigned long long u =
      v < 0 ? 0ULL - static_cast<unsigned long long>(v) : static_cast<unsigned long long>(v);
  while (u >= 100) {
    unsigned idx = static_cast<unsigned>(u % 100) * 2;
    u /= 100;
    p -= 2;
    p[0] = pairs[idx];
    p[1] = pairs[idx + 1];
  }
  if (u >= 10) {
    unsigned idx = static_cast<unsigned>(u) * 2;
    p -= 2;
    p[0] = pairs[idx];
    p[1] = pairs[idx + 1];
  } else {
    *--p = static_cast<char>('0' + u);
  }
  if (v < 0) *--p = '-';
  size_t n = static_cast<size_t>(end - p);
  std::memcpy(out, p, n);
  out[n] = '\0';
  return n;
}
