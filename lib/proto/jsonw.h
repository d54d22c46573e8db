/* A JSON writer that produces Python json.dumps()'s default text, byte for
 * byte: ", " and ": " separators, ensure_ascii escapes (\uXXXX, surrogate
 * pairs above U+FFFF), repr() floats, and the bare tokens Infinity, -Infinity
 * and NaN (allow_nan=True). MORSE encoded every answer and stream line this
 * way, so clients compare our lines with theirs. No I/O; appends to a buf. */
#ifndef MORSIM_PROTO_JSONW_H
#define MORSIM_PROTO_JSONW_H

#include <stdbool.h>
#include <stddef.h>

#include "core/buf.h"

#define MORSIM__JW_MAX_DEPTH 64

typedef struct morsim__jw {
  morsim__buf *out;
  int depth;
  /* per open container: bit 0 = has items, bit 1 = after key (its value
   * is due), bit 2 = the container is an object (else an array) */
  unsigned char state[MORSIM__JW_MAX_DEPTH];
  /* sticky: nesting too deep, a key outside an object, a value in an object
   * without its key, a mismatched or extra end, or a NULL string. Once set,
   * every call is a no-op, so the buffer holds a truncated text. */
  int error;
} morsim__jw;

/* Starts writing at the end of `out` (which the writer does not own). */
void morsim__jw_init(morsim__jw *jw, morsim__buf *out);

void morsim__jw_object_begin(morsim__jw *jw);
void morsim__jw_object_end(morsim__jw *jw);
void morsim__jw_array_begin(morsim__jw *jw);
void morsim__jw_array_end(morsim__jw *jw);
/* An object key; the next value call writes its value. */
void morsim__jw_key(morsim__jw *jw, const char *key);
void morsim__jw_keyn(morsim__jw *jw, const char *key, size_t len);

void morsim__jw_double(morsim__jw *jw, double v);
void morsim__jw_int(morsim__jw *jw, long long v);
void morsim__jw_bool(morsim__jw *jw, bool v);
void morsim__jw_null(morsim__jw *jw);
void morsim__jw_string(morsim__jw *jw, const char *s);
/* A string of `len` bytes of UTF-8 (or WTF-8: an encoded surrogate is written as
 * its \udXXX escape); other invalid sequences become \ufffd. */
void morsim__jw_stringn(morsim__jw *jw, const char *s, size_t len);
/* Pre-encoded JSON text inserted as one value (the caller vouches for it). */
void morsim__jw_raw(morsim__jw *jw, const char *json, size_t len);

/* Convenience shapes of MORSE's encoder (reference §2.4). */
void morsim__jw_vec(morsim__jw *jw, const double *v, size_t n);          /* [a, b, c] */
void morsim__jw_quat(morsim__jw *jw, const double q[4]);                  /* {"x","y","z","w"}, q = x,y,z,w */
void morsim__jw_euler(morsim__jw *jw, double yaw, double pitch, double roll); /* {"yaw","pitch","roll"} */

/* Python truthiness of one complete JSON value written by this writer
 * (false, 0, 0.0, "", [], {} and null are falsy). MORSE omits falsy service
 * results from answers (reference §1.4). */
bool morsim__json_text_truthy(const char *json, size_t len);

#endif
