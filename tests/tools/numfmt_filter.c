/* Test helper for tests/integration/test_numfmt_repr.py: a line filter that
 * runs morsim's number formatter and JSON writer on what Python sends.
 *
 * One request per input line, one answer line per request:
 *   <16 hex digits>         the IEEE-754 bit pattern of a double; answers
 *                           morsim__numfmt_double's text
 *   i <decimal>             a long long; answers morsim__numfmt_int's text
 *   w <token> <token> ...   a JSON writer program; answers the text the
 *                           morsim__jw_* calls produce, or "ERROR" if the
 *                           writer flagged misuse. Tokens:
 *                             {  }  [  ]   object/array begin/end
 *                             k:<hex>      a key, its UTF-8 bytes in hex
 *                             s:<hex>      a string value, bytes in hex
 *                             d:<16 hex>   a double by bit pattern
 *                             i:<decimal>  an integer
 *                             t  f  n      true, false, null
 *                             v:<hex>,...  morsim__jw_vec of doubles
 *                             q:<hex>,<hex>,<hex>,<hex>  morsim__jw_quat
 *                             e:<hex>,<hex>,<hex>        morsim__jw_euler
 *   ? <json text>           answers "1" or "0": morsim__json_text_truthy
 * Anything else answers "BAD". Output is flushed at end of input only, so
 * feed it everything at once (subprocess.run(input=...)). */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/buf.h"
#include "cxx/numfmt.h"
#include "proto/jsonw.h"

static int hexval(int c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/* Parses exactly 16 hex digits at *p into a double; advances *p. */
static int parse_bits(const char **p, double *out) {
  uint64_t u = 0;
  for (int i = 0; i < 16; i++) {
    int h = hexval((unsigned char)(*p)[i]);
    if (h < 0) return -1;
    u = (u << 4) | (uint64_t)h;
  }
  *p += 16;
  memcpy(out, &u, sizeof u);
  return 0;
}

/* Decodes hex bytes at *p up to a space or the end into bytes; returns the
 * byte count or -1. */
static long parse_hexbytes(const char **p, morsim__buf *bytes) {
  morsim__buf_clear(bytes);
  const char *s = *p;
  while (*s && *s != ' ') {
    int hi = hexval((unsigned char)s[0]);
    int lo = hi < 0 ? -1 : hexval((unsigned char)s[1]);
    if (lo < 0) return -1;
    char c = (char)(hi * 16 + lo);
    morsim__buf_append(bytes, &c, 1);
    s += 2;
  }
  *p = s;
  return (long)bytes->len;
}

/* Parses up to `max` comma-separated bit patterns; returns the count. */
static long parse_bits_list(const char **p, double *v, size_t max) {
  size_t n = 0;
  while (**p && **p != ' ') {
    if (n == max || parse_bits(p, &v[n])) return -1;
    n++;
    if (**p == ',') (*p)++;
  }
  return (long)n;
}

static int run_writer(const char *s, morsim__buf *out, morsim__buf *bytes) {
  morsim__jw jw;
  morsim__jw_init(&jw, out);
  double v[64];
  while (*s) {
    while (*s == ' ') s++;
    if (!*s) break;
    char c = *s;
    if (s[1] && s[1] != ' ' && s[1] != ':') return -1;
    switch (c) {
      case '{': morsim__jw_object_begin(&jw); s++; continue;
      case '}': morsim__jw_object_end(&jw); s++; continue;
      case '[': morsim__jw_array_begin(&jw); s++; continue;
      case ']': morsim__jw_array_end(&jw); s++; continue;
      case 't': morsim__jw_bool(&jw, true); s++; continue;
      case 'f': morsim__jw_bool(&jw, false); s++; continue;
      case 'n': morsim__jw_null(&jw); s++; continue;
      default: break;
    }
    if (s[1] != ':') return -1;
    s += 2;
    long n;
    switch (c) {
      case 'k':
      case 's':
        if (parse_hexbytes(&s, bytes) < 0) return -1;
        if (c == 'k')
          morsim__jw_keyn(&jw, bytes->data ? bytes->data : "", bytes->len);
        else
          morsim__jw_stringn(&jw, bytes->data ? bytes->data : "", bytes->len);
        break;
      case 'd':
        if (parse_bits(&s, &v[0])) return -1;
        morsim__jw_double(&jw, v[0]);
        break;
      case 'i': {
        char *end;
        errno = 0;
        long long x = strtoll(s, &end, 10);
        if (end == s || errno) return -1;
        s = end;
        morsim__jw_int(&jw, x);
        break;
      }
      case 'v':
        n = parse_bits_list(&s, v, 64);
        if (n < 0) return -1;
        morsim__jw_vec(&jw, v, (size_t)n);
        break;
      case 'q':
        if (parse_bits_list(&s, v, 4) != 4) return -1;
        morsim__jw_quat(&jw, v);
        break;
      case 'e':
        if (parse_bits_list(&s, v, 3) != 3) return -1;
        morsim__jw_euler(&jw, v[0], v[1], v[2]);
        break;
      default: return -1;
    }
  }
  return jw.error ? 1 : 0;
}

int main(void) {
  static char line[1 << 20];
  static char obuf[1 << 16];
  setvbuf(stdout, obuf, _IOFBF, sizeof obuf);
  morsim__buf out = MORSIM__BUF_INIT;
  morsim__buf bytes = MORSIM__BUF_INIT;
  while (fgets(line, sizeof line, stdin)) {
    size_t n = strlen(line);
    if (n && line[n - 1] == '\n') line[--n] = '\0';
    const char *p = line;
    char num[MORSIM__NUMFMT_MAX];
    double d;
    if (n == 16 && parse_bits(&p, &d) == 0) {
      size_t k = morsim__numfmt_double(d, num);
      if (k != strlen(num) || k >= MORSIM__NUMFMT_MAX) return 2;
      fwrite(num, 1, k, stdout);
    } else if (n > 2 && line[0] == 'i' && line[1] == ' ') {
      char *end;
      errno = 0;
      long long x = strtoll(line + 2, &end, 10);
      if (*end || errno) {
        fputs("BAD", stdout);
      } else {
        size_t k = morsim__numfmt_int(x, num);
        fwrite(num, 1, k, stdout);
      }
    } else if (n >= 1 && line[0] == 'w' && (n == 1 || line[1] == ' ')) {
      morsim__buf_clear(&out);
      int rc = run_writer(line + 1, &out, &bytes);
      if (out.oom) return 3;
      if (rc < 0)
        fputs("BAD", stdout);
      else if (rc > 0)
        fputs("ERROR", stdout);
      else if (out.len)
        fwrite(out.data, 1, out.len, stdout);
    } else if (n >= 2 && line[0] == '?' && line[1] == ' ') {
      fputs(morsim__json_text_truthy(line + 2, n - 2) ? "1" : "0", stdout);
    } else {
      fputs("BAD", stdout);
    }
    fputc('\n', stdout);
  }
  morsim__buf_free(&out);
  morsim__buf_free(&bytes);
  return ferror(stdout) ? 1 : 0;
}
