/* JSON input checked the way Python's json.loads (which MORSE and pymorse
 * use) would check it, before cJSON parses it: cJSON is more lenient (it
 * skips any byte <= 0x20 as whitespace, takes raw control characters in
 * strings, and truncates strings at a \u0000 escape). No I/O. */
#ifndef MORSIM_PROTO_JSONIN_H
#define MORSIM_PROTO_JSONIN_H

#include <stddef.h>

#include "core/buf.h"

struct cJSON;

typedef struct morsim__json_error {
  size_t offset;     /* byte offset into the original text */
  const char *what;  /* Python-style reason, e.g. "Expecting value" */
} morsim__json_error;

/* Parses one complete JSON document from `text`: only space, \t, \n and \r
 * between tokens, no raw control characters or \u0000 in strings, nothing
 * but whitespace after the value. Python's extensions NaN, Infinity and
 * -Infinity are accepted wherever json.loads accepts them (as numbers: NaN,
 * +inf and -inf), so that lines MORSE itself wrote parse; whoever needs a
 * finite number checks isfinite(). A key repeated in an object keeps its
 * first place and its last value, as in a Python dict. A lone surrogate
 * escape (`"\ud800"`, valid for json.loads) becomes the surrogate's three
 * generalized-UTF-8 bytes in the string (WTF-8), which the JSON writer
 * (jsonw.h) writes back as the same escape. Returns the tree
 * (free it with cJSON_Delete) or NULL with `err` filled in. */
struct cJSON *morsim__json_parse(const char *text, size_t len, morsim__json_error *err);

/* Set in a parsed number's `type` (above cJSON's own bits) when its text
 * had a fraction or an exponent, or was NaN or an infinity: a float for
 * Python, which echoes `1.0` where it was given `1.0` and `1` for `1`. */
#define MORSIM__JSON_FLOAT_TEXT (1 << 12)
int morsim__json_float_text(const struct cJSON *v);

/* Appends " line L column C (char N)" for a byte offset, counting
 * characters (code points) as Python does. */
void morsim__json_where(morsim__buf *out, const char *text, size_t len, size_t offset);

#endif
