// Shortest round-trip decimal digits of a double (Ryu, Ulf Adams, "Ryu: fast
// float-to-string conversion", PLDI 2018): the same digits as
// double-conversion's SHORTEST mode and David Gay's dtoa mode 0 (the
// shortest string that reads back to the same double; of several, the one
// nearest to the exact value, ties to even digits).
#ifndef MORSIM_CXX_RYU_D2S_H
#define MORSIM_CXX_RYU_D2S_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* 1 if the fast path exists on this platform (a 128-bit integer type). */
int morsim__ryu_available(void);

/* For a finite, non-zero |v|: writes its shortest digits (no sign, no
 * NUL, at most 17) to digits and returns how many; *decpt is where the
 * point goes (v = 0.DIGITS * 10^decpt), as from dtoa. */
int morsim__ryu_digits(double v, char digits[17], int *decpt);

#ifdef __cplusplus
}
#endif

#endif
