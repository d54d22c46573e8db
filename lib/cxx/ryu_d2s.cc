// Ryu's d2s core (see ryu_d2s.h), after the reference implementation's
// d2d() with 128-bit multiplication (Ryu: Copyright 2018 Ulf Adams,
// Apache License 2.0 or Boost Software License 1.0; debian/copyright);
// only the digits and the decimal exponent, the layout is numfmt.cc's.
// Checked against double-conversion's SHORTEST digits bit for bit
// (51 million doubles: random bits, decimals, k/60, powers of 2 and 10
// and their neighbours, subnormals) and against Python's repr() by
// tests/integration/test_numfmt_repr.py. Platforms without a 128-bit integer
// keep double-conversion.

#include "cxx/ryu_d2s.h"

#include <cstdint>
#include <cstring>

#ifdef __SIZEOF_INT128__

namespace {

#include "cxx/ryu_tables.inc"

typedef unsigned __int128 u128;

constexpr int kMantissaBits = 52;
constexpr int kBias = 1023;
constexpr int kPow5InvBitcount = 125;
constexpr int kPow5Bitcount = 125;

// ceil(log2(5^e)) for 1 <= e <= 3528, and 1 for e = 0.
inline int32_t pow5bits(int32_t e) { return static_cast<int32_t>((static_cast<uint32_t>(e) * 1217359u) >> 19) + 1; }
// floor(log10(2^e)) for 0 <= e <= 1650.
inline uint32_t log10Pow2(int32_t e) { return (static_cast<uint32_t>(e) * 78913u) >> 18; }
// floor(log10(5^e)) for 0 <= e <= 2620.
inline uint32_t log10Pow5(int32_t e) { return (static_cast<uint32_t>(e) * 732923u) >> 20; }

inline uint32_t pow5Factor(uint64_t value) {
  uint32_t count = 0;
  for (;;) {
    uint64_t q = value / 5;
    uint32_t r = static_cast<uint32_t>(value - 5 * q);
    if (r != 0) break;
    value = q;
    ++count;
  }
  return count;
}

inline bool multipleOfPowerOf5(uint64_t value, uint32_t p) { return pow5Factor(value) >= p; }
inline bool multipleOfPowerOf2(uint64_t value, uint32_t p) { return (value & ((1ull << p) - 1)) == 0; }

inline uint64_t mulShift64(uint64_t m, const uint64_t *mul, int32_t j) {
  const u128 b0 = static_cast<u128>(m) * mul[0];
  const u128 b2 = static_cast<u128>(m) * mul[1];
  return static_cast<uint64_t>(((b0 >> 64) + b2) >> (j - 64));
}

// The three bounds 4*m2 (vr), 4*m2 + 2 (vp) and 4*m2 - 1 - mmShift (vm),
// multiplied by mul and shifted right by j.
inline void mulShiftAll64(uint64_t m2, const uint64_t *mul, int32_t j, uint32_t mmShift, uint64_t *vr,
                          uint64_t *vp, uint64_t *vm) {
  *vr = mulShift64(4 * m2, mul, j);
  *vp = mulShift64(4 * m2 + 2, mul, j);
  *vm = mulShift64(4 * m2 - 1 - mmShift, mul, j);
}

// Drops the last decimal digit of all three bounds; vr's is returned.
inline uint32_t removeDigit(uint64_t *vr, uint64_t *vp, uint64_t *vm, int32_t *removed) {
  const uint64_t vrDiv10 = *vr / 10;
  const uint32_t vrMod10 = static_cast<uint32_t>(*vr - 10 * vrDiv10);
  *vr = vrDiv10;
  *vp /= 10;
  *vm /= 10;
  ++*removed;
  return vrMod10;
}

inline int decimalLength17(uint64_t v) {
  int n = 1;
  uint64_t p = 10;
  while (n < 17 && v >= p) {
    ++n;
    p *= 10;
  }
  return n;
}

}  // namespace

extern "C" int morsim__ryu_available(void) { return 1; }

extern "C" int morsim__ryu_digits(double v, char digits[17], int *decpt) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  const uint64_t ieeeMantissa = bits & ((1ull << kMantissaBits) - 1);
  const uint32_t ieeeExponent = static_cast<uint32_t>((bits >> kMantissaBits) & 0x7ffu);

  int32_t e2;
  uint64_t m2;
  if (ieeeExponent == 0) {
    e2 = 1 - kBias - kMantissaBits - 2;
    m2 = ieeeMantissa;
  } else {
    e2 = static_cast<int32_t>(ieeeExponent) - kBias - kMantissaBits - 2;
    m2 = (1ull << kMantissaBits) | ieeeMantissa;
  }
  const bool acceptBounds = (m2 & 1) == 0;

  const uint64_t mv = 4 * m2;
  const uint32_t mmShift = ieeeMantissa != 0 || ieeeExponent <= 1;

  uint64_t vr, vp, vm;
  int32_t e10;
  bool vmIsTrailingZeros = false;
  bool vrIsTrailingZeros = false;
  if (e2 >= 0) {
    const uint32_t q = log10Pow2(e2) - (e2 > 3);
    e10 = static_cast<int32_t>(q);
    const int32_t k = kPow5InvBitcount + pow5bits(static_cast<int32_t>(q)) - 1;
    const int32_t i = -e2 + static_cast<int32_t>(q) + k;
    mulShiftAll64(m2, kPow5InvSplit[q], i, mmShift, &vr, &vp, &vm);
    if (q <= 21) {
      const uint32_t mvMod5 = static_cast<uint32_t>(mv - 5 * (mv / 5));
      if (mvMod5 == 0) {
        vrIsTrailingZeros = multipleOfPowerOf5(mv, q);
      } else if (acceptBounds) {
        vmIsTrailingZeros = multipleOfPowerOf5(mv - 1 - mmShift, q);
      } else {
        vp -= multipleOfPowerOf5(mv + 2, q);
      }
    }
  } else {
    const uint32_t q = log10Pow5(-e2) - (-e2 > 1);
    e10 = static_cast<int32_t>(q) + e2;
    const int32_t i = -e2 - static_cast<int32_t>(q);
    const int32_t k = pow5bits(i) - kPow5Bitcount;
    const int32_t j = static_cast<int32_t>(q) - k;
    mulShiftAll64(m2, kPow5Split[i], j, mmShift, &vr, &vp, &vm);
    if (q <= 1) {
      vrIsTrailingZeros = true;
      if (acceptBounds) {
        vmIsTrailingZeros = mmShift == 1;
      } else {
        --vp;
      }
    } else if (q < 63) {
      vrIsTrailingZeros = multipleOfPowerOf2(mv, q);
    }
  }

  int32_t removed = 0;
  uint8_t lastRemovedDigit = 0;
  uint64_t output;
  if (vmIsTrailingZeros || vrIsTrailingZeros) {
    while (vp / 10 > vm / 10) {
      vmIsTrailingZeros &= vm % 10 == 0;
      vrIsTrailingZeros &= lastRemovedDigit == 0;
      lastRemovedDigit = static_cast<uint8_t>(removeDigit(&vr, &vp, &vm, &removed));
    }
    if (vmIsTrailingZeros) {
      while (vm % 10 == 0) {
        vrIsTrailingZeros &= lastRemovedDigit == 0;
        lastRemovedDigit = static_cast<uint8_t>(removeDigit(&vr, &vp, &vm, &removed));
      }
    }
    if (vrIsTrailingZeros && lastRemovedDigit == 5 && vr % 2 == 0) lastRemovedDigit = 4; /* ties to even */
    output = vr + ((vr == vm && (!acceptBounds || !vmIsTrailingZeros)) || lastRemovedDigit >= 5);
  } else {
    bool roundUp = false;
    const uint64_t vpDiv100 = vp / 100;
    const uint64_t vmDiv100 = vm / 100;
    if (vpDiv100 > vmDiv100) {
      const uint64_t vrDiv100 = vr / 100;
      const uint32_t vrMod100 = static_cast<uint32_t>(vr - 100 * vrDiv100);
      roundUp = vrMod100 >= 50;
      vr = vrDiv100;
      vp = vpDiv100;
      vm = vmDiv100;
      removed += 2;
    }
    while (vp / 10 > vm / 10) roundUp = removeDigit(&vr, &vp, &vm, &removed) >= 5;
    output = vr + (vr == vm || roundUp);
  }
  const int32_t exp = e10 + removed;

  int n = decimalLength17(output);
  for (int d = n - 1; d >= 0; d--) {
    digits[d] = static_cast<char>('0' + output % 10);
    output /= 10;
  }
  *decpt = exp + n;
  return n;
}

#else

extern "C" int morsim__ryu_available(void) { return 0; }
extern "C" int morsim__ryu_digits(double v, char digits[17], int *decpt) {
  (void)v;
  (void)digits;
  *decpt = 0;
  return 0;
}

#endif
