/* Unit tests for cxx/numfmt (repr() floats) and proto/jsonw (json.dumps
 * text). Expected strings are what CPython 3 writes for the same value:
 * repr(x) for floats and json.dumps(obj) for everything else. */
#include <check.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/buf.h"
#include "cxx/numfmt.h"
#include "proto/jsonw.h"

/* ------------------------------------------------------------ helpers */

static const char *fmt_double(double v) {
  static char out[MORSIM__NUMFMT_MAX];
  size_t n = morsim__numfmt_double(v, out);
  ck_assert_uint_eq(n, strlen(out));
  ck_assert_uint_lt(n, MORSIM__NUMFMT_MAX);
  return out;
}

static double from_bits(uint64_t u) {
  double d;
  memcpy(&d, &u, sizeof d);
  return d;
}

static uint64_t to_bits(double d) {
  uint64_t u;
  memcpy(&u, &d, sizeof u);
  return u;
}

/* A writer on a fresh buffer; the test frees `buf`. */
static morsim__buf buf;
static morsim__jw jw;

static void setup(void) {
  morsim__buf_free(&buf);
  morsim__jw_init(&jw, &buf);
}

static void teardown(void) { morsim__buf_free(&buf); }

static const char *text(void) { return buf.data ? buf.data : ""; }

/* json.dumps of one string given as `len` bytes of (maybe bad) UTF-8. */
static const char *dump_stringn(const char *s, size_t len) {
  morsim__buf_clear(&buf);
  morsim__jw_init(&jw, &buf);
  morsim__jw_stringn(&jw, s, len);
  ck_assert_int_eq(jw.error, 0);
  return text();
}

#define DUMP_LIT(lit) dump_stringn(lit, sizeof(lit) - 1)

/* ------------------------------------------------------------ numbers */

struct num_case {
  double v;
  const char *repr;
};

/* Each pair checked against CPython 3.11's repr(). */
static const struct num_case num_cases[] = {
    {0.1, "0.1"},
    {1e-07, "1e-07"},
    {123456789.0, "123456789.0"},
    {1e16, "1e+16"},
    {0.0, "0.0"},
    {-0.0, "-0.0"},
    {1.0, "1.0"},
    {-1.5, "-1.5"},
    {100.0, "100.0"},
    {0.5, "0.5"},
    {123.456, "123.456"},
    {0.3, "0.3"},
    {0.1 + 0.2, "0.30000000000000004"},
    {1.0 / 3.0, "0.3333333333333333"},
    {2.0 / 3.0, "0.6666666666666666"},
    {1.0 / 60.0, "0.016666666666666666"},
    /* fixed/exponent switch at the small end: decpt <= -4 means exponent */
    {0.001, "0.001"},
    {0.0001, "0.0001"},
    {0.00012345, "0.00012345"},
    {0.00099999, "0.00099999"},
    {1e-05, "1e-05"},
    {1.5e-05, "1.5e-05"},
    {9.999e-05, "9.999e-05"},
    /* ... and at the large end: decpt > 16 means exponent */
    {1e15, "1000000000000000.0"},
    {9999999999999998.0, "9999999999999998.0"},
    {1234567890123456.7, "1234567890123456.8"},
    {1e17, "1e+17"},
    {1.5e16, "1.5e+16"},
    {12345678901234567890.0, "1.2345678901234567e+19"},
    {9007199254740992.0, "9007199254740992.0"}, /* 2**53 */
    {9007199254740994.0, "9007199254740994.0"},
    {9007199254740993.0, "9007199254740992.0"}, /* rounds to 2**53 */
    /* extremes */
    {5e-324, "5e-324"},
    {-5e-324, "-5e-324"},
    {1.7976931348623157e+308, "1.7976931348623157e+308"},
    {-1.7976931348623157e+308, "-1.7976931348623157e+308"},
    {2.2250738585072014e-308, "2.2250738585072014e-308"},
    {-2.2250738585072014e-308, "-2.2250738585072014e-308"},
    {2.225073858507201e-308, "2.225073858507201e-308"}, /* largest subnormal */
    {1e100, "1e+100"},
    {1e-100, "1e-100"},
    {1.5e300, "1.5e+300"},
    {1e22, "1e+22"},
    {1e23, "1e+23"},
    {5e-310, "5e-310"},
    {0.10000000149011612, "0.10000000149011612"}, /* (double)0.1f */
};

START_TEST(test_numfmt_cases) {
  const struct num_case *c = &num_cases[_i];
  ck_assert_str_eq(fmt_double(c->v), c->repr);
}
END_TEST

START_TEST(test_numfmt_nonfinite) {
  ck_assert_str_eq(fmt_double(INFINITY), "Infinity");
  ck_assert_str_eq(fmt_double(-INFINITY), "-Infinity");
  ck_assert_str_eq(fmt_double(NAN), "NaN");
  /* json.dumps writes NaN whatever its sign or payload */
  ck_assert_str_eq(fmt_double(-NAN), "NaN");
  ck_assert_str_eq(fmt_double(from_bits(UINT64_C(0xfff8000000000001))), "NaN");
  ck_assert_str_eq(fmt_double(from_bits(UINT64_C(0x7ff0000000000001))), "NaN");
}
END_TEST

/* Powers of ten and their neighbours: the text must parse back to the same
 * bits and have the layout the exponent rule asks for. */
START_TEST(test_numfmt_powers_of_ten_roundtrip) {
  char buf10[64];
  for (int e = -323; e <= 308; e++) {
    snprintf(buf10, sizeof buf10, "1e%d", e);
    double p = strtod(buf10, NULL);
    const double around[3] = {nextafter(p, 0.0), p, nextafter(p, INFINITY)};
    for (int k = 0; k < 3; k++) {
      double v = around[k];
      const char *s = fmt_double(v);
      ck_assert_msg(to_bits(strtod(s, NULL)) == to_bits(v), "%s does not round-trip", s);
      bool has_exp = strchr(s, 'e') != NULL;
      /* decpt for p = 10**e is e + 1: exponent iff e + 1 <= -4 || e + 1 > 16 */
      if (k == 1) {
        ck_assert_msg(has_exp == (e + 1 <= -4 || e + 1 > 16), "1e%d -> %s", e, s);
        if (!has_exp) ck_assert_msg(strchr(s, '.') != NULL, "1e%d -> %s lacks '.'", e, s);
      }
    }
  }
}
END_TEST

/* Random bit patterns: every finite output parses back bit for bit and is
 * no longer than 17 significant digits. */
START_TEST(test_numfmt_random_roundtrip) {
  uint64_t x = UINT64_C(0x9e3779b97f4a7c15);
  for (int i = 0; i < 200000; i++) {
    x ^= x << 13; /* xorshift64 */
    x ^= x >> 7;
    x ^= x << 17;
    double v = from_bits(x);
    if (!isfinite(v)) continue;
    const char *s = fmt_double(v);
    ck_assert_msg(to_bits(strtod(s, NULL)) == to_bits(v), "%s does not round-trip", s);
    /* significant digits: the mantissa's digits without leading and
     * trailing zeros */
    char sig[40];
    size_t ns = 0;
    for (const char *q = s; *q && *q != 'e'; q++)
      if ((*q >= '1' && *q <= '9') || (*q == '0' && ns)) sig[ns++] = *q;
    while (ns && sig[ns - 1] == '0') ns--;
    ck_assert_msg(ns >= 1 && ns <= 17, "%s has %zu significant digits", s, ns);
    ck_assert_msg(strchr(s, '.') || strchr(s, 'e'), "%s looks like an int", s);
  }
}
END_TEST

START_TEST(test_numfmt_int) {
  char out[MORSIM__NUMFMT_MAX];
  static const struct {
    long long v;
    const char *s;
  } cases[] = {
      {0, "0"},
      {7, "7"},
      {-1, "-1"},
      {9, "9"},
      {10, "10"},
      {99, "99"},
      {100, "100"},
      {-100, "-100"},
      {1234567890, "1234567890"},
      {LLONG_MAX, "9223372036854775807"},
      {LLONG_MIN, "-9223372036854775808"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    size_t n = morsim__numfmt_int(cases[i].v, out);
    ck_assert_str_eq(out, cases[i].s);
    ck_assert_uint_eq(n, strlen(cases[i].s));
  }
  /* every value of a range against printf */
  char ref[32];
  for (long long v = -20000; v <= 20000; v += 7) {
    morsim__numfmt_int(v * 1000003LL, out);
    snprintf(ref, sizeof ref, "%lld", v * 1000003LL);
    ck_assert_str_eq(out, ref);
  }
}
END_TEST

START_TEST(test_jw_double_and_int_values) {
  morsim__jw_array_begin(&jw);
  morsim__jw_double(&jw, 0.1);
  morsim__jw_double(&jw, 1e-07);
  morsim__jw_double(&jw, 123456789.0);
  morsim__jw_double(&jw, 1e16);
  morsim__jw_double(&jw, INFINITY);
  morsim__jw_double(&jw, -INFINITY);
  morsim__jw_double(&jw, NAN);
  morsim__jw_int(&jw, 100);
  morsim__jw_int(&jw, -3);
  morsim__jw_array_end(&jw);
  ck_assert_int_eq(jw.error, 0);
  ck_assert_str_eq(text(),
                   "[0.1, 1e-07, 123456789.0, 1e+16, Infinity, -Infinity, NaN, 100, -3]");
}
END_TEST

/* ------------------------------------------------------------ strings */

START_TEST(test_jw_string_escapes) {
  ck_assert_str_eq(DUMP_LIT(""), "\"\"");
  ck_assert_str_eq(DUMP_LIT("plain text"), "\"plain text\"");
  ck_assert_str_eq(DUMP_LIT("a\"b"), "\"a\\\"b\"");
  ck_assert_str_eq(DUMP_LIT("a\\b"), "\"a\\\\b\"");
  ck_assert_str_eq(DUMP_LIT("/"), "\"/\""); /* Python does not escape '/' */
  ck_assert_str_eq(DUMP_LIT("\n\r\t\b\f"), "\"\\n\\r\\t\\b\\f\"");
  ck_assert_str_eq(DUMP_LIT("\x01\x1f\x0b\x1b"), "\"\\u0001\\u001f\\u000b\\u001b\"");
  /* json.dumps('\x7f') == '"\\u007f"': DEL is outside ' '..'~' */
  ck_assert_str_eq(DUMP_LIT("\x7f"), "\"\\u007f\"");
  ck_assert_str_eq(DUMP_LIT("~ "), "\"~ \"");
  /* an embedded NUL, only reachable through the length */
  ck_assert_str_eq(dump_stringn("a\0b", 3), "\"a\\u0000b\"");
}
END_TEST

START_TEST(test_jw_string_unicode) {
  ck_assert_str_eq(DUMP_LIT("caf\xc3\xa9"), "\"caf\\u00e9\""); /* é, lowercase hex */
  ck_assert_str_eq(DUMP_LIT("\xc2\x80"), "\"\\u0080\"");
  ck_assert_str_eq(DUMP_LIT("\xe2\x82\xac"), "\"\\u20ac\"");         /* € */
  ck_assert_str_eq(DUMP_LIT("\xef\xbf\xbf"), "\"\\uffff\"");         /* U+FFFF */
  ck_assert_str_eq(DUMP_LIT("\xf0\x9f\x98\x80"), "\"\\ud83d\\ude00\""); /* U+1F600 */
  ck_assert_str_eq(DUMP_LIT("\xf0\x90\x80\x80"), "\"\\ud800\\udc00\""); /* U+10000 */
  ck_assert_str_eq(DUMP_LIT("\xf4\x8f\xbf\xbf"), "\"\\udbff\\udfff\""); /* U+10FFFF */
  ck_assert_str_eq(DUMP_LIT("x\xce\xbb" "y"), "\"x\\u03bby\"");
}
END_TEST

/* An encoded surrogate (WTF-8, how jsonin carries a lone "\ud800") is
 * written as json.dumps writes the lone surrogate: its escape. Only the
 * complete three bytes are; a shorter prefix is ill-formed as below. */
START_TEST(test_jw_string_wtf8_surrogates) {
  ck_assert_str_eq(DUMP_LIT("\xed\xa0\x80"), "\"\\ud800\"");
  ck_assert_str_eq(DUMP_LIT("\xed\xbf\xbf"), "\"\\udfff\"");
  ck_assert_str_eq(DUMP_LIT("a\xed\xb0\x80z"), "\"a\\udc00z\"");
  /* a high then a low, each alone: as json.dumps("\ud83d" "\ude00") */
  ck_assert_str_eq(DUMP_LIT("\xed\xa0\xbd\xed\xb8\x80"), "\"\\ud83d\\ude00\"");
  ck_assert_str_eq(DUMP_LIT("\xed\x9f\xbf"), "\"\\ud7ff\"");                  /* below them */
  ck_assert_str_eq(DUMP_LIT("\xed\xa0"), "\"\\ufffd\\ufffd\"");              /* truncated */
  ck_assert_str_eq(DUMP_LIT("\xed\xa0z"), "\"\\ufffd\\ufffdz\"");
  ck_assert_str_eq(DUMP_LIT("\xed\xa0\xc3\xa9"), "\"\\ufffd\\ufffd\\u00e9\"");
}
END_TEST

/* Expected values are json.dumps(b.decode('utf-8', 'replace')), except for
 * an encoded surrogate (above). */
START_TEST(test_jw_string_invalid_utf8) {
  ck_assert_str_eq(DUMP_LIT("\xff"), "\"\\ufffd\"");
  ck_assert_str_eq(DUMP_LIT("a\x80z"), "\"a\\ufffdz\"");           /* lone continuation */
  ck_assert_str_eq(DUMP_LIT("\xc0\xaf"), "\"\\ufffd\\ufffd\"");    /* overlong '/' */
  ck_assert_str_eq(DUMP_LIT("\xc1\xbf"), "\"\\ufffd\\ufffd\"");
  ck_assert_str_eq(DUMP_LIT("\xe0\x80\x80"), "\"\\ufffd\\ufffd\\ufffd\""); /* overlong */
  ck_assert_str_eq(DUMP_LIT("\xed\xa0"), "\"\\ufffd\\ufffd\""); /* a surrogate's prefix */
  ck_assert_str_eq(DUMP_LIT("\xf4\x90\x80\x80"),
                   "\"\\ufffd\\ufffd\\ufffd\\ufffd\""); /* > U+10FFFF */
  ck_assert_str_eq(DUMP_LIT("\xf5\x80"), "\"\\ufffd\\ufffd\"");
  /* a truncated sequence is one replacement, then decoding resumes */
  ck_assert_str_eq(DUMP_LIT("\xe2\x82"), "\"\\ufffd\"");
  ck_assert_str_eq(DUMP_LIT("\xe2\x82z"), "\"\\ufffdz\"");
  ck_assert_str_eq(DUMP_LIT("\xf0\x9f\x98"), "\"\\ufffd\"");
  ck_assert_str_eq(DUMP_LIT("\xf0\x9f\x98\xc3\xa9"), "\"\\ufffd\\u00e9\"");
  ck_assert_str_eq(DUMP_LIT("\xc3"), "\"\\ufffd\"");
  ck_assert_str_eq(DUMP_LIT("\xc3\xc3\xa9"), "\"\\ufffd\\u00e9\"");
}
END_TEST

/* A special byte at every offset of a long ASCII string, so that the
 * eight-bytes-at-a-time scan is checked at every alignment and position. */
START_TEST(test_jw_string_fast_path_positions) {
  static const struct {
    char c;
    const char *esc;
  } specials[] = {{'"', "\\\""},       {'\\', "\\\\"},     {'\n', "\\n"},
                  {'\x01', "\\u0001"}, {'\x1f', "\\u001f"}, {'\x7f', "\\u007f"},
                  {'\x80', "\\ufffd"}, {'\xff', "\\ufffd"}, {' ', " "},
                  {'~', "~"},          {'!', "!"},          {'#', "#"},
                  {'[', "["},          {']', "]"}};
  char src[64], want[128];
  for (size_t k = 0; k < sizeof specials / sizeof specials[0]; k++) {
    for (size_t len = 1; len <= 40; len++) {
      for (size_t pos = 0; pos < len; pos++) {
        memset(src, 'a' + (int)(len % 26), len);
        src[pos] = specials[k].c;
        size_t w = 0;
        want[w++] = '"';
        memcpy(want + w, src, pos);
        w += pos;
        strcpy(want + w, specials[k].esc);
        w += strlen(specials[k].esc);
        memcpy(want + w, src + pos + 1, len - pos - 1);
        w += len - pos - 1;
        want[w++] = '"';
        want[w] = '\0';
        ck_assert_str_eq(dump_stringn(src, len), want);
      }
    }
  }
}
END_TEST

START_TEST(test_jw_string_long) {
  /* 100000 bytes mixing plain runs and escapes, with buffer growth */
  size_t n = 100000;
  char *src = malloc(n);
  ck_assert_ptr_nonnull(src);
  size_t want_len = 2;
  for (size_t i = 0; i < n; i++) {
    src[i] = (i % 97 == 0) ? '\n' : (char)('a' + i % 26);
    want_len += (i % 97 == 0) ? 2 : 1;
  }
  const char *t = dump_stringn(src, n);
  ck_assert_uint_eq(strlen(t), want_len);
  ck_assert_uint_eq(buf.len, want_len);
  ck_assert_int_eq(t[0], '"');
  ck_assert_int_eq(t[1], '\\');
  ck_assert_int_eq(t[2], 'n');
  ck_assert_int_eq(t[3], 'b');
  ck_assert_int_eq(t[want_len - 1], '"');
  free(src);
}
END_TEST

START_TEST(test_jw_key_escaped) {
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "a\"\xc3\xa9");
  morsim__jw_int(&jw, 1);
  morsim__jw_keyn(&jw, "k\0z", 3);
  morsim__jw_int(&jw, 2);
  morsim__jw_object_end(&jw);
  ck_assert_int_eq(jw.error, 0);
  ck_assert_str_eq(text(), "{\"a\\\"\\u00e9\": 1, \"k\\u0000z\": 2}");
}
END_TEST

/* ------------------------------------------------------------ structure */

START_TEST(test_jw_nesting_and_separators) {
  /* json.dumps({"a": [1, 2.5, {}], "b": [], "c": {"d": None, "e": True,
   *             "f": False, "g": [[]], "h": "s"}}) */
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "a");
  morsim__jw_array_begin(&jw);
  morsim__jw_int(&jw, 1);
  morsim__jw_double(&jw, 2.5);
  morsim__jw_object_begin(&jw);
  morsim__jw_object_end(&jw);
  morsim__jw_array_end(&jw);
  morsim__jw_key(&jw, "b");
  morsim__jw_array_begin(&jw);
  morsim__jw_array_end(&jw);
  morsim__jw_key(&jw, "c");
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "d");
  morsim__jw_null(&jw);
  morsim__jw_key(&jw, "e");
  morsim__jw_bool(&jw, true);
  morsim__jw_key(&jw, "f");
  morsim__jw_bool(&jw, false);
  morsim__jw_key(&jw, "g");
  morsim__jw_array_begin(&jw);
  morsim__jw_array_begin(&jw);
  morsim__jw_array_end(&jw);
  morsim__jw_array_end(&jw);
  morsim__jw_key(&jw, "h");
  morsim__jw_string(&jw, "s");
  morsim__jw_object_end(&jw);
  morsim__jw_object_end(&jw);
  ck_assert_int_eq(jw.error, 0);
  ck_assert_int_eq(jw.depth, 0);
  ck_assert_str_eq(text(),
                   "{\"a\": [1, 2.5, {}], \"b\": [], \"c\": {\"d\": null, \"e\": true, "
                   "\"f\": false, \"g\": [[]], \"h\": \"s\"}}");
}
END_TEST

START_TEST(test_jw_verified_stream_line) {
  /* The publisher line recorded from MORSE (reference §2.3). */
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "timestamp");
  morsim__jw_double(&jw, 0.0);
  morsim__jw_key(&jw, "x");
  morsim__jw_double(&jw, 1.5);
  morsim__jw_key(&jw, "y");
  morsim__jw_double(&jw, 1e-07);
  morsim__jw_key(&jw, "z");
  morsim__jw_double(&jw, INFINITY);
  morsim__jw_key(&jw, "big");
  morsim__jw_double(&jw, 123456789.0);
  morsim__jw_key(&jw, "i");
  morsim__jw_int(&jw, 100);
  morsim__jw_key(&jw, "b");
  morsim__jw_bool(&jw, true);
  morsim__jw_key(&jw, "n");
  morsim__jw_null(&jw);
  morsim__jw_key(&jw, "lst");
  morsim__jw_array_begin(&jw);
  morsim__jw_double(&jw, 0.1);
  morsim__jw_int(&jw, 2);
  morsim__jw_array_end(&jw);
  morsim__jw_object_end(&jw);
  morsim__buf_putc(&buf, '\n');
  ck_assert_int_eq(jw.error, 0);
  ck_assert_str_eq(text(),
                   "{\"timestamp\": 0.0, \"x\": 1.5, \"y\": 1e-07, \"z\": Infinity, "
                   "\"big\": 123456789.0, \"i\": 100, \"b\": true, \"n\": null, "
                   "\"lst\": [0.1, 2]}\n");
}
END_TEST

START_TEST(test_jw_appends_to_existing_buffer) {
  morsim__buf_puts(&buf, "req1 SUCCESS ");
  morsim__jw_init(&jw, &buf);
  morsim__jw_array_begin(&jw);
  morsim__jw_string(&jw, "x");
  morsim__jw_array_end(&jw);
  ck_assert_str_eq(text(), "req1 SUCCESS [\"x\"]");
  ck_assert_uint_eq(buf.len, strlen("req1 SUCCESS [\"x\"]"));
}
END_TEST

START_TEST(test_jw_raw) {
  morsim__jw_array_begin(&jw);
  morsim__jw_raw(&jw, "{\"a\": 1}", 8);
  morsim__jw_raw(&jw, "[]", 2);
  morsim__jw_array_end(&jw);
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "k");
  morsim__jw_raw(&jw, "true", 4);
  morsim__jw_object_end(&jw);
  ck_assert_int_eq(jw.error, 0);
  ck_assert_str_eq(text(), "[{\"a\": 1}, []]{\"k\": true}");
}
END_TEST

/* ------------------------------------------------------------ shapes */

START_TEST(test_jw_shapes) {
  const double v3[3] = {1.0, -0.5, 1e-07};
  const double q[4] = {0.0, 0.1, -0.0, 1.0};
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "position");
  morsim__jw_vec(&jw, v3, 3);
  morsim__jw_key(&jw, "orientation");
  morsim__jw_quat(&jw, q);
  morsim__jw_key(&jw, "rotation");
  morsim__jw_euler(&jw, 1.5707963267948966, 0.0, -3.141592653589793);
  morsim__jw_key(&jw, "empty");
  morsim__jw_vec(&jw, NULL, 0);
  morsim__jw_key(&jw, "after");
  morsim__jw_int(&jw, 1);
  morsim__jw_object_end(&jw);
  ck_assert_int_eq(jw.error, 0);
  ck_assert_str_eq(text(),
                   "{\"position\": [1.0, -0.5, 1e-07], "
                   "\"orientation\": {\"x\": 0.0, \"y\": 0.1, \"z\": -0.0, \"w\": 1.0}, "
                   "\"rotation\": {\"yaw\": 1.5707963267948966, \"pitch\": 0.0, "
                   "\"roll\": -3.141592653589793}, \"empty\": [], \"after\": 1}");
}
END_TEST

START_TEST(test_jw_shapes_in_array) {
  const double v2[2] = {2.0, 3.0};
  const double q[4] = {0.0, 0.0, 0.0, 1.0};
  morsim__jw_array_begin(&jw);
  morsim__jw_vec(&jw, v2, 2);
  morsim__jw_quat(&jw, q);
  morsim__jw_euler(&jw, 0.0, 0.0, 0.0);
  morsim__jw_array_end(&jw);
  ck_assert_int_eq(jw.error, 0);
  ck_assert_str_eq(text(),
                   "[[2.0, 3.0], {\"x\": 0.0, \"y\": 0.0, \"z\": 0.0, \"w\": 1.0}, "
                   "{\"yaw\": 0.0, \"pitch\": 0.0, \"roll\": 0.0}]");
}
END_TEST

/* ------------------------------------------------------------ misuse */

START_TEST(test_jw_error_key_outside_object) {
  morsim__jw_key(&jw, "a");
  ck_assert_int_ne(jw.error, 0);
  morsim__jw_int(&jw, 1); /* no-op after an error */
  ck_assert_str_eq(text(), "");

  setup();
  morsim__jw_array_begin(&jw);
  morsim__jw_key(&jw, "a");
  ck_assert_int_ne(jw.error, 0);
  ck_assert_str_eq(text(), "[");
}
END_TEST

START_TEST(test_jw_error_value_without_key) {
  morsim__jw_object_begin(&jw);
  morsim__jw_int(&jw, 1);
  ck_assert_int_ne(jw.error, 0);
  ck_assert_str_eq(text(), "{");

  setup();
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "a");
  morsim__jw_key(&jw, "b"); /* key after key */
  ck_assert_int_ne(jw.error, 0);

  setup();
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "a");
  morsim__jw_object_end(&jw); /* dangling key */
  ck_assert_int_ne(jw.error, 0);
}
END_TEST

START_TEST(test_jw_error_mismatched_end) {
  morsim__jw_object_begin(&jw);
  morsim__jw_array_end(&jw);
  ck_assert_int_ne(jw.error, 0);

  setup();
  morsim__jw_array_begin(&jw);
  morsim__jw_object_end(&jw);
  ck_assert_int_ne(jw.error, 0);

  setup();
  morsim__jw_array_end(&jw);
  ck_assert_int_ne(jw.error, 0);

  setup();
  morsim__jw_key(&jw, NULL);
  ck_assert_int_ne(jw.error, 0);

  setup();
  morsim__jw_array_begin(&jw);
  morsim__jw_string(&jw, NULL);
  ck_assert_int_ne(jw.error, 0);
}
END_TEST

START_TEST(test_jw_depth_limit) {
  for (int i = 0; i < MORSIM__JW_MAX_DEPTH; i++) morsim__jw_array_begin(&jw);
  ck_assert_int_eq(jw.error, 0);
  ck_assert_int_eq(jw.depth, MORSIM__JW_MAX_DEPTH);
  for (int i = 0; i < MORSIM__JW_MAX_DEPTH; i++) morsim__jw_array_end(&jw);
  ck_assert_int_eq(jw.error, 0);
  ck_assert_uint_eq(buf.len, 2 * MORSIM__JW_MAX_DEPTH);

  setup();
  for (int i = 0; i <= MORSIM__JW_MAX_DEPTH; i++) morsim__jw_array_begin(&jw);
  ck_assert_int_ne(jw.error, 0);
  ck_assert_uint_eq(buf.len, MORSIM__JW_MAX_DEPTH);
}
END_TEST

/* ------------------------------------------------------------ truthiness */

#define TRUTHY(lit) morsim__json_text_truthy(lit, sizeof(lit) - 1)

START_TEST(test_truthy_falsy_values) {
  ck_assert(!TRUTHY("false"));
  ck_assert(!TRUTHY("null"));
  ck_assert(!TRUTHY("0"));
  ck_assert(!TRUTHY("-0"));
  ck_assert(!TRUTHY("0.0"));
  ck_assert(!TRUTHY("-0.0"));
  ck_assert(!TRUTHY("0e+10"));
  ck_assert(!TRUTHY("\"\""));
  ck_assert(!TRUTHY("[]"));
  ck_assert(!TRUTHY("{}"));
  ck_assert(!TRUTHY("[ ]"));
  ck_assert(!TRUTHY(" {}\n"));
  ck_assert(!TRUTHY(""));
  ck_assert(!morsim__json_text_truthy(NULL, 0));
}
END_TEST

START_TEST(test_truthy_truthy_values) {
  ck_assert(TRUTHY("true"));
  ck_assert(TRUTHY("1"));
  ck_assert(TRUTHY("-1"));
  ck_assert(TRUTHY("0.1"));
  ck_assert(TRUTHY("1e-07"));
  ck_assert(TRUTHY("5e-324"));
  ck_assert(TRUTHY("10"));
  ck_assert(TRUTHY("100.0"));
  ck_assert(TRUTHY("NaN")); /* bool(float('nan')) is True */
  ck_assert(TRUTHY("Infinity"));
  ck_assert(TRUTHY("-Infinity"));
  ck_assert(TRUTHY("\" \""));
  ck_assert(TRUTHY("\"\\u0000\""));
  ck_assert(TRUTHY("\"false\""));
  ck_assert(TRUTHY("[0]"));
  ck_assert(TRUTHY("[[]]"));
  ck_assert(TRUTHY("{\"a\": null}"));
  ck_assert(TRUTHY("[false]"));
  /* only the given length counts */
  ck_assert(!morsim__json_text_truthy("0.0, 1", 3));
  ck_assert(morsim__json_text_truthy("1.0", 3));
}
END_TEST

START_TEST(test_truthy_of_writer_output) {
  /* zero doubles and ints as the writer emits them are falsy, others not */
  const double zeros[2] = {0.0, -0.0};
  for (int i = 0; i < 2; i++) {
    setup();
    morsim__jw_double(&jw, zeros[i]);
    ck_assert_msg(!morsim__json_text_truthy(buf.data, buf.len), "%s", text());
  }
  setup();
  morsim__jw_int(&jw, 0);
  ck_assert(!morsim__json_text_truthy(buf.data, buf.len));
  setup();
  morsim__jw_double(&jw, 1e-300);
  ck_assert(morsim__json_text_truthy(buf.data, buf.len));
  setup();
  morsim__jw_stringn(&jw, "", 0);
  ck_assert(!morsim__json_text_truthy(buf.data, buf.len));
  setup();
  morsim__jw_vec(&jw, zeros, 2);
  ck_assert(morsim__json_text_truthy(buf.data, buf.len));
}
END_TEST

/* ------------------------------------------------------------ runner */

static Suite *jsonw_suite(void) {
  Suite *s = suite_create("jsonw");

  TCase *tn = tcase_create("numfmt");
  tcase_add_loop_test(tn, test_numfmt_cases, 0, (int)(sizeof num_cases / sizeof num_cases[0]));
  tcase_add_test(tn, test_numfmt_nonfinite);
  tcase_add_test(tn, test_numfmt_powers_of_ten_roundtrip);
  tcase_add_test(tn, test_numfmt_random_roundtrip);
  tcase_add_test(tn, test_numfmt_int);
  tcase_set_timeout(tn, 60);
  suite_add_tcase(s, tn);

  TCase *tw = tcase_create("writer");
  tcase_add_checked_fixture(tw, setup, teardown);
  tcase_add_test(tw, test_jw_double_and_int_values);
  tcase_add_test(tw, test_jw_string_escapes);
  tcase_add_test(tw, test_jw_string_unicode);
  tcase_add_test(tw, test_jw_string_invalid_utf8);
  tcase_add_test(tw, test_jw_string_wtf8_surrogates);
  tcase_add_test(tw, test_jw_string_fast_path_positions);
  tcase_add_test(tw, test_jw_string_long);
  tcase_add_test(tw, test_jw_key_escaped);
  tcase_add_test(tw, test_jw_nesting_and_separators);
  tcase_add_test(tw, test_jw_verified_stream_line);
  tcase_add_test(tw, test_jw_appends_to_existing_buffer);
  tcase_add_test(tw, test_jw_raw);
  tcase_add_test(tw, test_jw_shapes);
  tcase_add_test(tw, test_jw_shapes_in_array);
  tcase_add_test(tw, test_jw_error_key_outside_object);
  tcase_add_test(tw, test_jw_error_value_without_key);
  tcase_add_test(tw, test_jw_error_mismatched_end);
  tcase_add_test(tw, test_jw_depth_limit);
  suite_add_tcase(s, tw);

  TCase *tt = tcase_create("truthy");
  tcase_add_checked_fixture(tt, setup, teardown);
  tcase_add_test(tt, test_truthy_falsy_values);
  tcase_add_test(tt, test_truthy_truthy_values);
  tcase_add_test(tt, test_truthy_of_writer_output);
  suite_add_tcase(s, tt);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(jsonw_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
