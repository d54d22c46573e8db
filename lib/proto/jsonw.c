/* JSON writer producing Python json.dumps()'s default text (see jsonw.h).
 *
 * Layout of what Python writes, and therefore of what we write:
 *   * separators ", " between items and ": " after keys, no other spaces;
 *   * strings with ensure_ascii=True: `"` and `\` backslash-escaped, \n \r
 *     \t \b \f as such, every other code point outside 0x20..0x7e
 *     (including 0x7f, DEL) as \u00XX / \uXXXX in lowercase hex, code points
 *     above U+FFFF as a surrogate pair;
 *   * floats as repr() (cxx/numfmt.h), with Infinity, -Infinity and NaN.
 * Input strings are UTF-8, or WTF-8: an encoded surrogate (ED A0..BF 80..BF,
 * how morsim carries the lone surrogates of a JSON string) is written as
 * its \udXXX escape. Any other ill-formed sequence becomes one \ufffd per
 * "maximal subpart" (Unicode §3.9, the policy of Python's
 * bytes.decode('utf-8', 'replace')), so the text equals
 * json.dumps(data.decode('utf-8', 'surrogatepass, else replace')).
 *
 * Performance: a value is written with one capacity check on the shared
 * buffer (amortised doubling growth, no other allocation); string bodies
 * are copied in runs found eight bytes at a time.
 *
 * Container state (jw->state[depth - 1]): bit 0 = has items, bit 1 = a key
 * was written and waits for its value, bit 2 = the container is an object.
 * Misuse (a key outside an object, a value in an object without a key, a
 * mismatched or extra end, more than MORSIM__JW_MAX_DEPTH levels, a NULL
 * string) sets jw->error; from then on every call is a no-op. */
#include "proto/jsonw.h"

#include <stdint.h>
#include <string.h>

#include "cxx/numfmt.h"

enum { ST_ITEMS = 1, ST_AFTER_KEY = 2, ST_OBJECT = 4 };

/* ------------------------------------------------------------ buffer use */

/* Makes room for `n` more bytes (plus the NUL) and returns where to write
 * them, or NULL once the buffer is out of memory. Nothing is committed. */
static inline char *room(morsim__buf *b, size_t n) {
  if (!b->oom && b->data && n < b->cap - b->len) return b->data + b->len;
  if (morsim__buf_reserve(b, n)) return NULL;
  return b->data + b->len;
}

static inline void commit(morsim__buf *b, size_t n) {
  b->len += n;
  b->data[b->len] = '\0';
}

/* ------------------------------------------------------------ structure */

/* Validates that a value may come now, records it, and returns the number
 * of separator bytes to write first (0 or 2, for ", "); -1 on misuse. */
static inline int value_prefix(morsim__jw *jw) {
  if (jw->error) return -1;
  if (jw->depth == 0) return 0;
  unsigned char *st = &jw->state[jw->depth - 1];
  if (*st & ST_OBJECT) {
    if (!(*st & ST_AFTER_KEY)) {
      jw->error = 1;
      return -1;
    }
    *st = (unsigned char)(*st & ~ST_AFTER_KEY);
    return 0;
  }
  int sep = (*st & ST_ITEMS) ? 2 : 0;
  *st |= ST_ITEMS;
  return sep;
}

static inline char *put_sep(char *p, int sep) {
  if (sep) {
    p[0] = ',';
    p[1] = ' ';
  }
  return p + sep;
}

/* Writes a short constant token as one value. */
static void put_token(morsim__jw *jw, const char *tok, size_t n) {
  int sep = value_prefix(jw);
  if (sep < 0) return;
  char *p = room(jw->out, n + 2);
  if (!p) return;
  p = put_sep(p, sep);
  memcpy(p, tok, n);
  commit(jw->out, (size_t)sep + n);
}

void morsim__jw_init(morsim__jw *jw, morsim__buf *out) {
  jw->out = out;
  jw->depth = 0;
  jw->error = 0;
  /* state[] needs no clearing: begin() sets each level as it opens. */
}

static void begin(morsim__jw *jw, char open, unsigned char kind) {
  if (jw->error) return;
  if (jw->depth >= MORSIM__JW_MAX_DEPTH) {
    jw->error = 1;
    return;
  }
  int sep = value_prefix(jw);
  if (sep < 0) return;
  jw->state[jw->depth++] = kind;
  char *p = room(jw->out, 3);
  if (!p) return;
  p = put_sep(p, sep);
  *p = open;
  commit(jw->out, (size_t)sep + 1);
}

static void end(morsim__jw *jw, char close, unsigned char kind) {
  if (jw->error) return;
  if (jw->depth == 0) {
    jw->error = 1;
    return;
  }
  unsigned char st = jw->state[jw->depth - 1];
  if ((st & ST_OBJECT) != kind || (st & ST_AFTER_KEY)) {
    jw->error = 1;
    return;
  }
  jw->depth--;
  char *p = room(jw->out, 1);
  if (!p) return;
  *p = close;
  commit(jw->out, 1);
}

void morsim__jw_object_begin(morsim__jw *jw) { begin(jw, '{', ST_OBJECT); }
void morsim__jw_object_end(morsim__jw *jw) { end(jw, '}', ST_OBJECT); }
void morsim__jw_array_begin(morsim__jw *jw) { begin(jw, '[', 0); }
void morsim__jw_array_end(morsim__jw *jw) { end(jw, ']', 0); }

/* --------------------------------------------------------------- strings */

/* 1 for bytes that cannot be copied as they are: control characters, `"`,
 * `\`, DEL and every non-ASCII byte. */
static const unsigned char needs_escape[256] = {
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, /* 0x00 */
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, /* 0x10 */
    0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, /* 0x20: '"' */
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, /* 0x30 */
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, /* 0x40 */
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, /* 0x50: '\\' */
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, /* 0x60 */
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, /* 0x70: DEL */
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, /* 0x80.. */
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
};

#define ONES UINT64_C(0x0101010101010101)
#define HIGHS UINT64_C(0x8080808080808080)

/* Length of the leading run of bytes that need no escape. */
static inline size_t plain_run(const unsigned char *s, size_t len) {
  size_t i = 0;
  /* Eight bytes at a time: a byte needs escaping if it is < 0x20, has its
   * high bit set, or equals '"', '\\' or 0x7f. */
  while (len - i >= 8) {
    uint64_t w;
    memcpy(&w, s + i, 8);
    uint64_t q = w ^ (ONES * '"');
    uint64_t bs = w ^ (ONES * '\\');
    uint64_t del = w ^ (ONES * 0x7f);
    uint64_t t = (w - ONES * 0x20) | (q - ONES) | (bs - ONES) | (del - ONES) | w;
    /* Below the first byte that needs escaping no subtraction borrows, so
     * that byte sets its high bit in t: x - 0x20 wraps for x < 0x20, and
     * (x ^ c) - 1 wraps for x == c. `| w` flags bytes >= 0x80 (redundant
     * with the subtractions, which flag them too, but kept as the plain
     * statement of intent). Bytes after it may be flagged spuriously
     * through borrows; that only ends the fast scan early, and the exact
     * per-byte check below takes over. */
    if (t & HIGHS) break;
    i += 8;
  }
  while (i < len && !needs_escape[s[i]]) i++;
  return i;
}

static const char hexdig[16] = "0123456789abcdef";

static inline char *put_u(char *p, unsigned cp) {
  p[0] = '\\';
  p[1] = 'u';
  p[2] = hexdig[(cp >> 12) & 15];
  p[3] = hexdig[(cp >> 8) & 15];
  p[4] = hexdig[(cp >> 4) & 15];
  p[5] = hexdig[cp & 15];
  return p + 6;
}

/* Decodes the (possibly ill-formed) UTF-8 sequence at s[0] (a byte >= 0x80)
 * and returns the number of bytes it spans; *cp gets the code point or
 * U+FFFD for a maximal ill-formed subpart. */
static inline size_t decode_utf8(const unsigned char *s, size_t len, unsigned *cp) {
  unsigned c = s[0];
  /* A surrogate's three bytes (generalized UTF-8, as WTF-8 carries the lone
   * surrogates a JSON string may hold, see jsonin.h) are that code point,
   * which put_u writes as \udXXX, as json.dumps writes a lone surrogate.
   * Anything short of the three bytes is ill-formed as below. */
  if (c == 0xed && len >= 3 && s[1] >= 0xa0 && s[1] <= 0xbf && s[2] >= 0x80 && s[2] <= 0xbf) {
    *cp = 0xd000u | ((unsigned)(s[1] & 0x3f) << 6) | (s[2] & 0x3fu);
    return 3;
  }
  unsigned lo = 0x80, hi = 0xbf;
  size_t need;
  unsigned v;
  if (c >= 0xc2 && c <= 0xdf) {
    need = 1;
    v = c & 0x1f;
  } else if (c >= 0xe0 && c <= 0xef) {
    need = 2;
    v = c & 0x0f;
    if (c == 0xe0) lo = 0xa0;      /* no overlongs */
    else if (c == 0xed) hi = 0x9f; /* no surrogates */
  } else if (c >= 0xf0 && c <= 0xf4) {
    need = 3;
    v = c & 0x07;
    if (c == 0xf0) lo = 0x90;      /* no overlongs */
    else if (c == 0xf4) hi = 0x8f; /* nothing above U+10FFFF */
  } else {
    *cp = 0xfffd; /* a stray continuation byte, C0, C1 or F5..FF */
    return 1;
  }
  size_t i = 1;
  for (; i <= need; i++) {
    if (i >= len) break;
    unsigned b = s[i];
    if (b < lo || b > hi) break;
    lo = 0x80;
    hi = 0xbf;
    v = (v << 6) | (b & 0x3f);
  }
  if (i <= need) {
    *cp = 0xfffd; /* truncated or interrupted: the valid prefix is one error */
    return i;
  }
  *cp = v;
  return need + 1;
}

/* Appends `"escaped s"` at offset `o` of the buffer (past b->len, nothing
 * committed yet) and returns the new end offset, or 0 on out-of-memory.
 * The caller has reserved at least o - b->len + len + 2 bytes. */
static size_t put_string_at(morsim__buf *b, size_t o, const unsigned char *s, size_t len) {
  b->data[o++] = '"';
  size_t i = 0;
  for (;;) {
    size_t run = plain_run(s + i, len - i);
    memcpy(b->data + o, s + i, run);
    o += run;
    i += run;
    if (i == len) break;
    /* The escape of one input character is at most 12 bytes; keep room
     * for the rest of the input and the closing quote too. */
    size_t want = (o - b->len) + 12 + (len - i) + 1;
    if (want >= b->cap - b->len && morsim__buf_reserve(b, want)) return 0;
    char *p = b->data + o;
    unsigned c = s[i];
    if (c < 0x80) {
      *p++ = '\\';
      switch (c) {
        case '"': *p++ = '"'; break;
        case '\\': *p++ = '\\'; break;
        case '\n': *p++ = 'n'; break;
        case '\r': *p++ = 'r'; break;
        case '\t': *p++ = 't'; break;
        case '\b': *p++ = 'b'; break;
        case '\f': *p++ = 'f'; break;
        default: p = put_u(p - 1, c); break;
      }
      i++;
    } else {
      unsigned cp;
      i += decode_utf8(s + i, len - i, &cp);
      if (cp >= 0x10000) {
        cp -= 0x10000;
        p = put_u(p, 0xd800 | (cp >> 10));
        p = put_u(p, 0xdc00 | (cp & 0x3ff));
      } else {
        p = put_u(p, cp);
      }
    }
    o = (size_t)(p - b->data);
  }
  b->data[o++] = '"';
  return o;
}

/* Writes `sep` bytes of separator, the quoted string, then `suffix`
 * (": " after a key, nothing after a value). */
static void put_string(morsim__jw *jw, int sep, const char *s, size_t len, const char *suffix,
                       size_t suffix_len) {
  morsim__buf *b = jw->out;
  if (len > ((size_t)-1) / 4) { /* keeps the size sums below from wrapping */
    b->oom = 1;
    return;
  }
  char *p = room(b, (size_t)sep + len + 2 + suffix_len);
  if (!p) return;
  char *start = p;
  p = put_sep(p, sep);
  if (len <= 32) {
    /* Short strings (keys, names): copy and check in one pass, no call
     * to memcpy; on the first byte that needs escaping fall through to
     * the general path, which rewrites from the start. */
    const unsigned char *u = (const unsigned char *)s;
    size_t i = 0;
    *p++ = '"';
    for (; i < len; i++) {
      if (needs_escape[u[i]]) break;
      p[i] = (char)u[i];
    }
    if (i == len) {
      p += len;
      *p++ = '"';
      for (size_t k = 0; k < suffix_len; k++) *p++ = suffix[k];
      commit(b, (size_t)(p - start));
      return;
    }
  }
  size_t o = put_string_at(b, b->len + (size_t)sep, (const unsigned char *)s, len);
  if (!o) return;
  if (suffix_len) {
    if (suffix_len >= b->cap - o && morsim__buf_reserve(b, (o - b->len) + suffix_len)) return;
    memcpy(b->data + o, suffix, suffix_len);
    o += suffix_len;
  }
  commit(b, o - b->len);
}

void morsim__jw_keyn(morsim__jw *jw, const char *key, size_t len) {
  if (jw->error) return;
  if (jw->depth == 0 || !key) {
    jw->error = 1;
    return;
  }
  unsigned char *st = &jw->state[jw->depth - 1];
  if (!(*st & ST_OBJECT) || (*st & ST_AFTER_KEY)) {
    jw->error = 1;
    return;
  }
  int sep = (*st & ST_ITEMS) ? 2 : 0;
  *st |= ST_ITEMS | ST_AFTER_KEY;
  put_string(jw, sep, key, len, ": ", 2);
}

void morsim__jw_key(morsim__jw *jw, const char *key) {
  if (!key) {
    jw->error = 1;
    return;
  }
  morsim__jw_keyn(jw, key, strlen(key));
}

void morsim__jw_stringn(morsim__jw *jw, const char *s, size_t len) {
  if (!s && !jw->error) jw->error = 1;
  int sep = value_prefix(jw);
  if (sep < 0) return;
  put_string(jw, sep, s, len, NULL, 0);
}

void morsim__jw_string(morsim__jw *jw, const char *s) {
  if (!s) {
    jw->error = 1;
    return;
  }
  morsim__jw_stringn(jw, s, strlen(s));
}

/* --------------------------------------------------------------- scalars */

void morsim__jw_double(morsim__jw *jw, double v) {
  int sep = value_prefix(jw);
  if (sep < 0) return;
  char *p = room(jw->out, 2 + MORSIM__NUMFMT_MAX);
  if (!p) return;
  p = put_sep(p, sep);
  commit(jw->out, (size_t)sep + morsim__numfmt_double(v, p));
}

void morsim__jw_int(morsim__jw *jw, long long v) {
  int sep = value_prefix(jw);
  if (sep < 0) return;
  char *p = room(jw->out, 2 + MORSIM__NUMFMT_MAX);
  if (!p) return;
  p = put_sep(p, sep);
  commit(jw->out, (size_t)sep + morsim__numfmt_int(v, p));
}

void morsim__jw_bool(morsim__jw *jw, bool v) {
  if (v)
    put_token(jw, "true", 4);
  else
    put_token(jw, "false", 5);
}

void morsim__jw_null(morsim__jw *jw) { put_token(jw, "null", 4); }

void morsim__jw_raw(morsim__jw *jw, const char *json, size_t len) {
  if (!json && len && !jw->error) jw->error = 1;
  int sep = value_prefix(jw);
  if (sep < 0) return;
  if (len > ((size_t)-1) / 4) {
    jw->out->oom = 1;
    return;
  }
  char *p = room(jw->out, (size_t)sep + len);
  if (!p) return;
  p = put_sep(p, sep);
  if (len) memcpy(p, json, len);
  commit(jw->out, (size_t)sep + len);
}

/* ---------------------------------------------------------------- shapes */

void morsim__jw_vec(morsim__jw *jw, const double *v, size_t n) {
  if (!v && n && !jw->error) jw->error = 1;
  int sep = value_prefix(jw);
  if (sep < 0) return;
  morsim__buf *b = jw->out;
  char *p = room(b, 3);
  if (!p) return;
  p = put_sep(p, sep);
  *p = '[';
  commit(b, (size_t)sep + 1);
  for (size_t i = 0; i < n; i++) {
    p = room(b, 2 + MORSIM__NUMFMT_MAX + 1);
    if (!p) return;
    p = put_sep(p, i ? 2 : 0);
    commit(b, (i ? 2 : 0) + morsim__numfmt_double(v[i], p));
  }
  p = room(b, 1);
  if (!p) return;
  *p = ']';
  commit(b, 1);
}

/* Writes {"<k0>": v0, "<k1>": v1, ...} where heads[i] is the text before
 * value i (`{"x": `, `, "y": `, ...); all keys are plain ASCII. */
static void put_fixed_object(morsim__jw *jw, const char *const *heads, const size_t *head_lens,
                             const double *vals, size_t n) {
  int sep = value_prefix(jw);
  if (sep < 0) return;
  morsim__buf *b = jw->out;
  size_t need = 2 + 1;
  for (size_t i = 0; i < n; i++) need += head_lens[i] + MORSIM__NUMFMT_MAX;
  char *p0 = room(b, need);
  if (!p0) return;
  char *p = put_sep(p0, sep);
  for (size_t i = 0; i < n; i++) {
    memcpy(p, heads[i], head_lens[i]);
    p += head_lens[i];
    p += morsim__numfmt_double(vals[i], p);
  }
  *p++ = '}';
  commit(b, (size_t)(p - p0));
}

#define LIT(s) s, sizeof(s) - 1

void morsim__jw_quat(morsim__jw *jw, const double q[4]) {
  static const char *const heads[4] = {"{\"x\": ", ", \"y\": ", ", \"z\": ", ", \"w\": "};
  static const size_t lens[4] = {6, 7, 7, 7};
  if (!q) {
    jw->error = 1;
    return;
  }
  put_fixed_object(jw, heads, lens, q, 4);
}

void morsim__jw_euler(morsim__jw *jw, double yaw, double pitch, double roll) {
  static const char *const heads[3] = {"{\"yaw\": ", ", \"pitch\": ", ", \"roll\": "};
  static const size_t lens[3] = {8, 11, 10};
  const double vals[3] = {yaw, pitch, roll};
  put_fixed_object(jw, heads, lens, vals, 3);
}

/* ------------------------------------------------------------ truthiness */

static bool is_ws(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

/* True if t[0..n) is a JSON number whose value is zero: an optional '-',
 * then digits with an optional fraction and exponent, every mantissa digit
 * being '0' ("0", "-0", "0.0", "-0.0", "0e+10"). */
static bool is_zero_number(const char *t, size_t n) {
  size_t i = 0;
  if (i < n && t[i] == '-') i++;
  size_t digits = 0;
  while (i < n && t[i] >= '0' && t[i] <= '9') {
    if (t[i] != '0') return false;
    i++;
    digits++;
  }
  if (!digits) return false;
  if (i < n && t[i] == '.') {
    i++;
    size_t frac = 0;
    while (i < n && t[i] >= '0' && t[i] <= '9') {
      if (t[i] != '0') return false;
      i++;
      frac++;
    }
    if (!frac) return false;
  }
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    i++;
    if (i < n && (t[i] == '+' || t[i] == '-')) i++;
    size_t exp = 0;
    while (i < n && t[i] >= '0' && t[i] <= '9') {
      i++;
      exp++;
    }
    if (!exp) return false;
  }
  return i == n;
}

/* True if t[0..n) is an opening bracket, optional whitespace, then the
 * matching closing bracket. */
static bool is_empty_container(const char *t, size_t n, char open, char close) {
  if (n < 2 || t[0] != open || t[n - 1] != close) return false;
  for (size_t i = 1; i + 1 < n; i++)
    if (!is_ws(t[i])) return false;
  return true;
}

bool morsim__json_text_truthy(const char *json, size_t len) {
  if (!json) return false;
  while (len && is_ws(json[0])) {
    json++;
    len--;
  }
  while (len && is_ws(json[len - 1])) len--;
  if (len == 0) return false; /* no value at all */
  switch (json[0]) {
    case 'f': return !(len == 5 && memcmp(json, "false", 5) == 0);
    case 'n': return !(len == 4 && memcmp(json, "null", 4) == 0);
    case '"': return !(len == 2 && json[1] == '"');
    case '[': return !is_empty_container(json, len, '[', ']');
    case '{': return !is_empty_container(json, len, '{', '}');
    case '-':
    case '0': return !is_zero_number(json, len);
    default: return true; /* true, non-zero numbers, NaN, Infinity, ... */
  }
}
