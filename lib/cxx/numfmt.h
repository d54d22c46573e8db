/* Shortest round-trip number text, exactly as Python's repr() and
 * json.dumps() write it (MORSE's wire format). C interface to C++ code
 * (double-conversion) so that no C++ leaks into the C layers. */
#ifndef MORSIM_CXX_NUMFMT_H
#define MORSIM_CXX_NUMFMT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Room for any double's text (e.g. "-2.2250738585072014e-308") plus NUL. */
#define MORSIM__NUMFMT_MAX 32

/* Writes `v` as Python's json.dumps does (repr of a float, with
 * `Infinity`, `-Infinity` and `NaN` for non-finite values) into `out`,
 * NUL-terminated, and returns its length. Examples: 0.1 -> "0.1",
 * 1e-07 -> "1e-07", 123456789.0 -> "123456789.0", 1e16 -> "1e+16",
 * -0.0 -> "-0.0". */
size_t morsim__numfmt_double(double v, char out[MORSIM__NUMFMT_MAX]);

/* Writes an integer in decimal; returns its length. */
size_t morsim__numfmt_int(long long v, char out[MORSIM__NUMFMT_MAX]);

#ifdef __cplusplus
}
#endif

#endif
