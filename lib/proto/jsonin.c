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

/* One rewritten token: where it is in the input and in cJSON's text. */
typedef struct rewrite {
  size_t in, in_len, out, out_len;
} rewrite;

/* What prepare() learnt besides the text: the rewrites (to map cJSON's
 * error offsets back to the input exactly) and which `null` tokens, counted
 * in document order, were a NaN. */
typedef struct prepared {
  morsim__buf text;
  morsim__buf rewrites; /* rewrite[] */
  morsim__buf nans;     /* size_t[]: ordinals among the null tokens, ascending */
  size_t nulls;
} prepared;

/* The rewrites are padded with spaces so that a token glued to its
 * neighbour (`1Infinity`, `Infinity1`) stays an error, as in Python, rather
 * than becoming one number. */
static void put_rewrite(prepared *p, size_t in, size_t in_len, const char *with) {
  rewrite r = {in, in_len, p->text.len, strlen(with)};
  morsim__buf_puts(&p->text, with);
  morsim__buf_append(&p->rewrites, &r, sizeof r);
}

/* One pass: reject what Python rejects, and rewrite Python's non-finite
 * tokens into something cJSON reads: NaN into null (turned back into a NaN
 * number after parsing), the infinities into numbers that overflow. */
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
      put_rewrite(p, at, 3, " null ");
      s += 3;
      continue;
    } else if (c == 'I' && starts(s, end, "Infinity")) {
      put_rewrite(p, at, 8, " 1e999 ");
      s += 8;
      continue;
    } else if (c == '-' && starts(s, end, "-Infinity")) {
      put_rewrite(p, at, 9, " -1e999 ");
      s += 9;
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
} fixup;

/* In document order (the order of the tokens prepare() counted): NaNs back
 * into numbers, then repeated keys dropped. Depth is bounded by cJSON's
 * nesting limit. */
static int finish(cJSON *v, fixup *f) {
  if (cJSON_IsNull(v)) {
    if (f->next_nan < f->nnans && f->nans[f->next_nan] == f->null_ordinal) {
      v->type = cJSON_Number;
      v->valuedouble = NAN;
      v->valueint = 0;
      f->next_nan++;
    }
    f->null_ordinal++;
    return 0;
  }
  for (cJSON *c = v->child; c; c = c->next)
    if (finish(c, f) < 0) return -1;
  return cJSON_IsObject(v) ? drop_repeated_keys(v) : 0;
}

static void prepared_free(prepared *p) {
  morsim__buf_free(&p->text);
  morsim__buf_free(&p->rewrites);
  morsim__buf_free(&p->nans);
}

static cJSON *fail(prepared *p, cJSON *root, morsim__json_error *err, size_t offset, const char *what) {
  cJSON_Delete(root);
  prepared_free(p);
  err->offset = offset;
  err->what = what;
  return NULL;
}

cJSON *morsim__json_parse(const char *text, size_t len, morsim__json_error *err) {
  prepared p = {MORSIM__BUF_INIT, MORSIM__BUF_INIT, MORSIM__BUF_INIT, 0};
  err->offset = 0;
  err->what = NULL;
  if (prepare(text, len, &p, err) < 0) {
    prepared_free(&p);
    return NULL;
  }
  if (p.text.oom || p.rewrites.oom || p.nans.oom) return fail(&p, NULL, err, 0, "out of memory");
  const char *data = p.text.data ? p.text.data : "";
  const char *end = NULL;
  cJSON *root = cJSON_ParseWithLengthOpts(data, p.text.len, &end, 0);
  size_t off = end && end >= data ? (size_t)(end - data) : 0;
  if (off > p.text.len) off = p.text.len;
  if (!root) return fail(&p, NULL, err, input_offset(&p, off), off == 0 ? "Expecting value" : "Invalid JSON");
  while (off < p.text.len && is_json_ws((unsigned char)data[off])) off++;
  if (off < p.text.len) return fail(&p, root, err, input_offset(&p, off), "Extra data");
  fixup f = {(const size_t *)(const void *)p.nans.data, p.nans.len / sizeof(size_t), 0, 0};
  if (finish(root, &f) < 0) return fail(&p, root, err, 0, "out of memory");
  prepared_free(&p);
  return root;
}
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
