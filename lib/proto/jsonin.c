#include "proto/jsonin.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int is_json_ws(unsigned char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

static int starts(const char *s, const char *end, const char *word) {
  size_t n = strlen(word);
  return (size_t)(end - s) >= n && memcmp(s, word, n) == 0;
}

/* ------------------------------------------------------------------------
 * Python's json.loads, as a validator: the same grammar and the same error
 * message at the same position as CPython's C scanner (Modules/_json.c,
 * json/decoder.py), so that a refused document is answered with the text
 * MORSE gave (`Expecting ',' delimiter: line 1 column 6 (char 5)`). It
 * decides what is valid; cJSON then only builds the tree. */

#define PY_MAX_DEPTH 1000 /* cJSON's nesting limit (Python's: its recursion limit) */

typedef struct pyscan {
  const unsigned char *s;
  size_t len;
  morsim__json_error *err;
} pyscan;

static int py_fail(pyscan *p, size_t at, const char *what) {
  p->err->offset = at;
  p->err->what = what;
  return -1;
}

static size_t py_ws(const pyscan *p, size_t i) {
  while (i < p->len && is_json_ws(p->s[i])) i++;
  return i;
}

static int py_digit(unsigned char c) { return c >= '0' && c <= '9'; }

static int py_hex4(const pyscan *p, size_t at, unsigned *out) {
  unsigned v = 0;
  for (size_t k = at; k < at + 4; k++) {
    unsigned char c = p->s[k];
    int d = py_digit(c) ? c - '0' : (c >= 'a' && c <= 'f') ? c - 'a' + 10 : (c >= 'A' && c <= 'F') ? c - 'A' + 10 : -1;
    if (d < 0) return -1;
    v = v << 4 | (unsigned)d;
  }
  *out = v;
  return 0;
}

/* scanstring_unicode: `i` is just after the opening quote. */
static int py_string(pyscan *p, size_t i, size_t *next) {
  size_t begin = i - 1, len = p->len;
  for (;;) {
    size_t j = i;
    while (j < len && p->s[j] != '"' && p->s[j] != '\\') {
      if (p->s[j] <= 0x1f) return py_fail(p, j, "Invalid control character at");
      j++;
    }
    if (j >= len) return py_fail(p, begin, "Unterminated string starting at");
    if (p->s[j] == '"') {
      *next = j + 1;
      return 0;
    }
    if (++j == len) return py_fail(p, begin, "Unterminated string starting at");
    unsigned char c = p->s[j];
    if (c != 'u') {
      if (!memchr("\"\\/bfnrt", c, 8) || c == 0) return py_fail(p, j - 1, "Invalid \\escape");
      i = j + 1;
      continue;
    }
    size_t end = j + 5; /* after the four digits */
    unsigned u, u2;
    if (end >= len || py_hex4(p, j + 1, &u) < 0) return py_fail(p, j, "Invalid \\uXXXX escape");
    i = end;
    /* a high surrogate takes a following \uXXXX with it, if it is one */
    if (u >= 0xd800 && u <= 0xdbff && end + 6 < len && p->s[end] == '\\' && p->s[end + 1] == 'u') {
      if (py_hex4(p, end + 2, &u2) < 0) return py_fail(p, end + 1, "Invalid \\uXXXX escape");
      if (u2 >= 0xdc00 && u2 <= 0xdfff) i = end + 6;
    }
  }
}

/* _match_number_unicode; a failure is the caller's "Expecting value". */
static int py_number(const pyscan *p, size_t i, size_t *next) {
  size_t end_idx = p->len - 1;
  const unsigned char *s = p->s;
  if (s[i] == '-' && ++i > end_idx) return -1;
  if (s[i] >= '1' && s[i] <= '9') {
    for (i++; i <= end_idx && py_digit(s[i]); i++) continue;
  } else if (s[i] == '0') {
    i++;
  } else {
    return -1;
  }
  if (i < end_idx && s[i] == '.' && py_digit(s[i + 1]))
    for (i += 2; i <= end_idx && py_digit(s[i]); i++) continue;
  if (i < end_idx && (s[i] == 'e' || s[i] == 'E')) {
    size_t e_start = i++;
    if (i < end_idx && (s[i] == '-' || s[i] == '+')) i++;
    while (i <= end_idx && py_digit(s[i])) i++;
    if (!py_digit(s[i - 1])) i = e_start; /* no exponent digits: backtrack */
  }
  *next = i;
  return 0;
}

static int py_word(const pyscan *p, size_t i, const char *w) {
  size_t n = strlen(w);
  return i + n - 1 < p->len && memcmp(p->s + i, w, n) == 0;
}

static int py_value(pyscan *p, size_t i, size_t *next, int depth);

static int py_container(pyscan *p, size_t i, size_t *next, int depth, int object) {
  size_t end_idx = p->len - 1;
  unsigned char close = object ? '}' : ']';
  if (depth > PY_MAX_DEPTH) return py_fail(p, i - 1, "Invalid JSON: nested too deeply at");
  i = py_ws(p, i);
  if (i > end_idx || p->s[i] != close) {
    for (;;) {
      if (object) {
        if (i > end_idx || p->s[i] != '"')
          return py_fail(p, i, "Expecting property name enclosed in double quotes");
        if (py_string(p, i + 1, &i) < 0) return -1;
        i = py_ws(p, i);
        if (i > end_idx || p->s[i] != ':') return py_fail(p, i, "Expecting ':' delimiter");
        i = py_ws(p, i + 1);
      }
      if (py_value(p, i, &i, depth + 1) < 0) return -1;
      i = py_ws(p, i);
      if (i <= end_idx && p->s[i] == close) break;
      if (i > end_idx || p->s[i] != ',') return py_fail(p, i, "Expecting ',' delimiter");
      i = py_ws(p, i + 1);
    }
  }
  *next = i + 1;
  return 0;
}

/* scan_once_unicode */
static int py_value(pyscan *p, size_t i, size_t *next, int depth) {
  if (i >= p->len) return py_fail(p, i, "Expecting value");
  switch (p->s[i]) {
    case '"':
      return py_string(p, i + 1, next);
    case '{':
      return py_container(p, i + 1, next, depth, 1);
    case '[':
      return py_container(p, i + 1, next, depth, 0);
  }
  static const char *const words[] = {"null", "true", "false", "NaN", "Infinity", "-Infinity"};
  for (size_t k = 0; k < sizeof words / sizeof words[0]; k++)
    if (p->s[i] == (unsigned char)words[k][0] && py_word(p, i, words[k])) {
      *next = i + strlen(words[k]);
      return 0;
    }
  if (py_number(p, i, next) < 0) return py_fail(p, i, "Expecting value");
  return 0;
}

/* json.loads(text): a BOM, the value between optional whitespace, nothing after. */
static int python_check(const char *text, size_t len, morsim__json_error *err) {
  pyscan p = {(const unsigned char *)text, len, err};
  if (len >= 3 && memcmp(text, "\xef\xbb\xbf", 3) == 0)
    return py_fail(&p, 0, "Unexpected UTF-8 BOM (decode using utf-8-sig)");
  size_t end;
  if (py_value(&p, py_ws(&p, 0), &end, 0) < 0) return -1;
  end = py_ws(&p, end);
  if (end != len) return py_fail(&p, end, "Extra data");
  return 0;
}

/* One rewritten token: where it is in the input and in cJSON's text. */
typedef struct rewrite {
  size_t in, in_len, out, out_len;
} rewrite;

/* What prepare() learnt besides the text: the rewrites (to map cJSON's
 * error offsets back to the input exactly), which `null` tokens, counted
 * in document order, were a NaN, and which number tokens (NaN and the
 * infinities included) were Python floats. */
typedef struct prepared {
  morsim__buf text;
  morsim__buf rewrites; /* rewrite[] */
  morsim__buf nans;     /* size_t[]: ordinals among the null tokens, ascending */
  size_t nulls;
  morsim__buf floats;   /* size_t[]: ordinals among the number tokens, ascending */
  size_t numbers;
} prepared;

static void count_number(prepared *p, int is_float) {
  if (is_float) morsim__buf_append(&p->floats, &p->numbers, sizeof p->numbers);
  p->numbers++;
}

/* The rewrites are padded with spaces so that a token glued to its
 * neighbour (`1Infinity`, `Infinity1`) stays an error, as in Python, rather
 * than becoming one number. */
static void put_rewrite(prepared *p, size_t in, size_t in_len, const char *with) {
  rewrite r = {in, in_len, p->text.len, strlen(with)};
  morsim__buf_puts(&p->text, with);
  morsim__buf_append(&p->rewrites, &r, sizeof r);
}

/* The value of four hex digits at s, or 0x10000 if they are not. */
static unsigned hex4(const char *s, const char *end) {
  if (end - s < 4) return 0x10000;
  unsigned v = 0;
  for (int k = 0; k < 4; k++) {
    unsigned char c = (unsigned char)s[k];
    int d = py_digit(c) ? c - '0' : (c >= 'a' && c <= 'f') ? c - 'a' + 10 : (c >= 'A' && c <= 'F') ? c - 'A' + 10 : -1;
    if (d < 0) return 0x10000;
    v = v << 4 | (unsigned)d;
  }
  return v;
}

/* One pass: reject what Python rejects, and rewrite Python's non-finite
 * tokens into something cJSON reads: NaN into null (turned back into a NaN
 * number after parsing), the infinities into numbers that overflow, a lone
 * surrogate escape into its WTF-8 bytes. */
static int prepare(const char *text, size_t len, prepared *p, morsim__json_error *err) {
  const char *s = text, *end = text + len;
  morsim__buf *out = &p->text;
  int in_string = 0;
  while (s < end) {
    unsigned char c = (unsigned char)*s;
    if (in_string) {
      if (c == '"') {
        in_string = 0;
      } else if (c == '\\') {
        if (s + 1 < end && s[1] == 'u' && starts(s + 2, end, "0000")) {
          err->offset = (size_t)(s - text);
          err->what = "NUL characters (\\u0000) are not supported in strings";
          return -1;
        }
        unsigned u = s + 1 < end && s[1] == 'u' ? hex4(s + 2, end) : 0x10000;
        unsigned low = end - s >= 12 && s[6] == '\\' && s[7] == 'u' ? hex4(s + 8, end) : 0x10000;
        if (u >= 0xd800 && u <= 0xdbff && low >= 0xdc00 && low <= 0xdfff) {
          morsim__buf_append(out, s, 12); /* a pair: cJSON decodes it */
          s += 12;
          continue;
        }
        if (u >= 0xd800 && u <= 0xdfff) {
          /* A lone surrogate, valid for json.loads but not for cJSON: it
           * becomes its generalized-UTF-8 bytes (WTF-8), which jsonw writes
           * back as this escape. Raw such bytes were refused before (the
           * request must be UTF-8), so they mean this escape only. */
          char wtf8[4] = {(char)(0xe0 | u >> 12), (char)(0x80 | (u >> 6 & 0x3f)),
                          (char)(0x80 | (u & 0x3f)), 0};
          put_rewrite(p, (size_t)(s - text), 6, wtf8);
          s += 6;
          continue;
        }
        if (s + 1 < end) {
          morsim__buf_append(out, s, 2);
          s += 2;
          continue;
        }
      } else if (c < 0x20) {
        err->offset = (size_t)(s - text);
        err->what = "Invalid control character at";
        return -1;
      }
      morsim__buf_putc(out, (char)c);
      s++;
      continue;
    }
    size_t at = (size_t)(s - text);
    if (c == '"') {
      in_string = 1;
    } else if (c < 0x20 && !is_json_ws(c)) {
      err->offset = at;
      err->what = "Expecting value";
      return -1;
    } else if (c == 'n') {
      /* Outside strings only `null` has an n: if cJSON accepts the text,
       * this is a null value. */
      p->nulls++;
    } else if (c == 'N' && starts(s, end, "NaN")) {
      morsim__buf_append(&p->nans, &p->nulls, sizeof p->nulls);
      p->nulls++;
      count_number(p, 1);
      put_rewrite(p, at, 3, " null ");
      s += 3;
      continue;
    } else if (c == 'I' && starts(s, end, "Infinity")) {
      count_number(p, 1);
      put_rewrite(p, at, 8, " 1e999 ");
      s += 8;
      continue;
    } else if (c == '-' && starts(s, end, "-Infinity")) {
      count_number(p, 1);
      put_rewrite(p, at, 9, " -1e999 ");
      s += 9;
      continue;
    } else if (c == '-' || py_digit(c)) {
      /* a number (the grammar was checked): a fraction or an exponent
       * makes it a float for Python, `1.0` rather than `1` when echoed */
      const char *t = s;
      int is_float = 0;
      for (; t < end && memchr("0123456789.eE+-", *t, 15); t++) is_float |= *t == '.' || *t == 'e' || *t == 'E';
      count_number(p, is_float);
      morsim__buf_append(out, s, (size_t)(t - s));
      s = t;
      continue;
    }
    morsim__buf_putc(out, (char)c);
    s++;
  }
  return 0;
}

/* An offset into cJSON's text, as an offset into the input: inside a
 * rewritten token it is the token's start. */
static size_t input_offset(const prepared *p, size_t out) {
  const rewrite *r = (const rewrite *)(const void *)p->rewrites.data;
  size_t n = p->rewrites.len / sizeof *r;
  size_t in = out;
  for (size_t i = 0; i < n && r[i].out <= out; i++) {
    if (out < r[i].out + r[i].out_len) return r[i].in;
    in = r[i].in + r[i].in_len + (out - r[i].out - r[i].out_len);
  }
  return in;
}

typedef struct entry {
  const char *key;
  size_t index;
  cJSON *item;
} entry;

static int by_key_then_position(const void *a, const void *b) {
  const entry *x = a, *y = b;
  int c = strcmp(x->key, y->key);
  if (c) return c;
  return x->index < y->index ? -1 : x->index > y->index;
}

/* Swaps the values of two members, not their keys or list links. */
static void swap_values(cJSON *a, cJSON *b) {
  cJSON t = *a;
  a->child = b->child;
  a->type = b->type;
  a->valuestring = b->valuestring;
  a->valueint = b->valueint;
  a->valuedouble = b->valuedouble;
  b->child = t.child;
  b->type = t.type;
  b->valuestring = t.valuestring;
  b->valueint = t.valueint;
  b->valuedouble = t.valuedouble;
}

/* Python's dict semantics for a repeated key: the key keeps the place where
 * it first appeared and takes the value it had last. Sorting keeps this
 * O(n log n) for hostile objects with many keys. */
static int drop_repeated_keys(cJSON *obj) {
  size_t n = 0;
  for (const cJSON *c = obj->child; c; c = c->next) n++;
  if (n < 2) return 0;
  entry small[32];
  entry *e = n <= sizeof small / sizeof small[0] ? small : malloc(n * sizeof *e);
  if (!e) return -1;
  size_t i = 0;
  for (cJSON *c = obj->child; c; c = c->next, i++) e[i] = (entry){c->string, i, c};
  qsort(e, n, sizeof *e, by_key_then_position);
  for (size_t first = 0, next; first < n; first = next) {
    for (next = first + 1; next < n && strcmp(e[next].key, e[first].key) == 0; next++) continue;
    if (next - first < 2) continue;
    swap_values(e[first].item, e[next - 1].item);
    for (size_t k = first + 1; k < next; k++) cJSON_Delete(cJSON_DetachItemViaPointer(obj, e[k].item));
  }
  if (e != small) free(e);
  return 0;
}

typedef struct fixup {
  const size_t *nans;
  size_t nnans, next_nan; /* index into nans */
  size_t null_ordinal;    /* null tokens seen so far, in document order */
  const size_t *floats;
  size_t nfloats, next_float; /* index into floats */
  size_t number_ordinal;      /* number tokens seen so far */
} fixup;

/* In document order (the order of the tokens prepare() counted): NaNs back
 * into numbers, floats marked, then repeated keys dropped. Depth is bounded
 * by cJSON's nesting limit. */
static int finish(cJSON *v, fixup *f) {
  if (cJSON_IsNull(v)) {
    if (f->next_nan < f->nnans && f->nans[f->next_nan] == f->null_ordinal) {
      v->type = cJSON_Number;
      v->valuedouble = NAN;
      v->valueint = 0;
      f->next_nan++;
    }
    f->null_ordinal++;
  }
  if (cJSON_IsNumber(v)) {
    if (f->next_float < f->nfloats && f->floats[f->next_float] == f->number_ordinal) {
      v->type |= MORSIM__JSON_FLOAT_TEXT;
      f->next_float++;
    }
    f->number_ordinal++;
    return 0;
  }
  if (cJSON_IsNull(v)) return 0;
  for (cJSON *c = v->child; c; c = c->next)
    if (finish(c, f) < 0) return -1;
  return cJSON_IsObject(v) ? drop_repeated_keys(v) : 0;
}

static void prepared_free(prepared *p) {
  morsim__buf_free(&p->text);
  morsim__buf_free(&p->rewrites);
  morsim__buf_free(&p->nans);
  morsim__buf_free(&p->floats);
}

static cJSON *fail(prepared *p, cJSON *root, morsim__json_error *err, size_t offset, const char *what) {
  cJSON_Delete(root);
  prepared_free(p);
  err->offset = offset;
  err->what = what;
  return NULL;
}

cJSON *morsim__json_parse(const char *text, size_t len, morsim__json_error *err) {
  prepared p = {MORSIM__BUF_INIT, MORSIM__BUF_INIT, MORSIM__BUF_INIT, 0, MORSIM__BUF_INIT, 0};
  err->offset = 0;
  err->what = NULL;
  if (python_check(text, len, err) < 0) return NULL;
  if (prepare(text, len, &p, err) < 0) {
    prepared_free(&p);
    return NULL;
  }
  if (p.text.oom || p.rewrites.oom || p.nans.oom || p.floats.oom) return fail(&p, NULL, err, 0, "out of memory");
  const char *data = p.text.data ? p.text.data : "";
  const char *end = NULL;
  cJSON *root = cJSON_ParseWithLengthOpts(data, p.text.len, &end, 0);
  size_t off = end && end >= data ? (size_t)(end - data) : 0;
  if (off > p.text.len) off = p.text.len;
  if (!root) return fail(&p, NULL, err, input_offset(&p, off), off == 0 ? "Expecting value" : "Invalid JSON");
  while (off < p.text.len && is_json_ws((unsigned char)data[off])) off++;
  if (off < p.text.len) return fail(&p, root, err, input_offset(&p, off), "Extra data");
  fixup f = {(const size_t *)(const void *)p.nans.data, p.nans.len / sizeof(size_t), 0, 0,
             (const size_t *)(const void *)p.floats.data, p.floats.len / sizeof(size_t), 0, 0};
  if (finish(root, &f) < 0) return fail(&p, root, err, 0, "out of memory");
  prepared_free(&p);
  return root;
}
int morsim__json_float_text(const cJSON *v) { return (v->type & MORSIM__JSON_FLOAT_TEXT) != 0; }

void morsim__json_where(morsim__buf *out, const char *text, size_t len, size_t offset) {
  size_t line = 1, col = 1, chars = 0;
  if (offset > len) offset = len;
  for (size_t i = 0; i < offset; i++) {
    unsigned char c = (unsigned char)text[i];
    if ((c & 0xc0) == 0x80) continue; /* continuation bytes are not characters */
    chars++;
    if (c == '\n') {
      line++;
      col = 1;
    } else {
      col++;
    }
  }
  morsim__buf_printf(out, "line %zu column %zu (char %zu)", line, col, chars);
}
