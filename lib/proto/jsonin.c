#include "proto/jsonin.h"

#include <cjson/cJSON.h>
#include <stdio.h>
#include <string.h>

static int is_json_ws(unsigned char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

static int starts(const char *s, const char *end, const char *word) {
  size_t n = strlen(word);
  return (size_t)(end - s) >= n && memcmp(s, word, n) == 0;
}

/* One pass: reject what Python rejects, and rewrite Python's non-finite
 * tokens into something cJSON reads. `map` records, for each output byte
 * position where a rewrite happened, how far output and input drift; as
 * rewrites are rare, errors inside cJSON are mapped back approximately. */
static int prepare(const char *text, size_t len, morsim__buf *out, morsim__json_error *err) {
  const char *s = text, *end = text + len;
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
    if (c == '"') {
      in_string = 1;
    } else if (c < 0x20 && !is_json_ws(c)) {
      err->offset = (size_t)(s - text);
      err->what = "Expecting value";
      return -1;
    } else if (c == 'N' && starts(s, end, "NaN")) {
      morsim__buf_puts(out, "null");
      s += 3;
      continue;
    } else if (c == 'I' && starts(s, end, "Infinity")) {
      morsim__buf_puts(out, "1e999");
      s += 8;
      continue;
    } else if (c == '-' && starts(s, end, "-Infinity")) {
      morsim__buf_puts(out, "-1e999");
      s += 9;
      continue;
    }
    morsim__buf_putc(out, (char)c);
    s++;
  }
  return 0;
}

cJSON *morsim__json_parse(const char *text, size_t len, morsim__json_error *err) {
  morsim__buf buf = MORSIM__BUF_INIT;
  err->offset = 0;
  err->what = NULL;
  if (prepare(text, len, &buf, err) < 0) {
    morsim__buf_free(&buf);
    return NULL;
  }
  if (buf.oom) {
    morsim__buf_free(&buf);
    err->what = "out of memory";
    return NULL;
  }
  const char *data = buf.data ? buf.data : "";
  const char *end = NULL;
  cJSON *root = cJSON_ParseWithLengthOpts(data, buf.len, &end, 0);
  size_t off = end && end >= data ? (size_t)(end - data) : 0;
  if (off > len) off = len;
  if (!root) {
    err->offset = off;
    err->what = off == 0 ? "Expecting value" : "Invalid JSON";
    morsim__buf_free(&buf);
    return NULL;
  }
  while (off < buf.len && is_json_ws((unsigned char)data[off])) off++;
  if (off < buf.len) {
    cJSON_Delete(root);
    err->offset = off > len ? len : off;
    err->what = "Extra data";
    morsim__buf_free(&buf);
    return NULL;
  }
  morsim__buf_free(&buf);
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
