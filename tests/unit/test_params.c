/* Unit tests for proto/params: decoding a request's JSON parameters and
 * checking them against a service signature (MORSE reference §1.2 step 7,
 * §1.3, §8 items 6-8). Expected texts are MORSE's prefixes followed by what
 * CPython 3 says for the same call (json.loads / TypeError). */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/buf.h"
#include "proto/jsonin.h"
#include "proto/params.h"
#include "unit_support.h"

static morsim__params params;
static morsim__buf err;
static morsim__arg args[MORSIM__MAX_PARAMS];

static void setup(void) {
  memset(&params, 0, sizeof params);
  morsim__buf_free(&err);
}

static void teardown(void) {
  morsim__params_free(&params);
  morsim__buf_free(&err);
}

static const char *errtext(void) { return err.data ? err.data : ""; }

static morsim__params_status parse(const char *text) {
  morsim__params_free(&params);
  morsim__buf_clear(&err);
  return morsim__params_parse(&params, text, strlen(text), &err);
}

static morsim__params_status parsen(const char *text, size_t n) {
  morsim__params_free(&params);
  morsim__buf_clear(&err);
  return morsim__params_parse(&params, text, n, &err);
}

/* The signatures of MORSE services used below. */
static const morsim__param set_speed_spec[] = {
    {"v", MORSIM__P_NUMBER, NULL},
    {"w", MORSIM__P_NUMBER, NULL},
};
static const morsim__param goto_spec[] = {
    {"x", MORSIM__P_NUMBER, NULL},     {"y", MORSIM__P_NUMBER, NULL},
    {"z", MORSIM__P_NUMBER, NULL},     {"tolerance", MORSIM__P_NUMBER, "0.5"},
    {"speed", MORSIM__P_NUMBER, "1.0"},
};
static const morsim__param typed_spec[] = {
    {"s", MORSIM__P_STRING, NULL}, {"i", MORSIM__P_INT, NULL},  {"b", MORSIM__P_BOOL, NULL},
    {"v", MORSIM__P_VEC3, NULL},   {"a", MORSIM__P_ANY, NULL},
};

/* parse + bind in one go, as the dispatcher does */
static morsim__params_status call(const char *text, const char *svc, const morsim__param *spec,
                                  int n) {
  morsim__params_status st = parse(text);
  if (st != MORSIM__PARAMS_OK) return st;
  return morsim__params_bind(&params, svc, spec, n, args, &err);
}

#define ERR_EQ(expected) \
  ck_assert_msg(strcmp(errtext(), (expected)) == 0, "\n  got      '%s'\n  expected '%s'", errtext(), (expected))

#define ERR_PREFIX(prefix)                                                                    \
  ck_assert_msg(strncmp(errtext(), (prefix), strlen(prefix)) == 0, "'%s' does not start with '%s'", \
                errtext(), (prefix))

/* ------------------------------------------------------------ parsing */

START_TEST(test_empty_means_no_parameters) {
  ck_assert_int_eq(parse(""), MORSIM__PARAMS_OK);
  ck_assert_ptr_null(params.root);
  ck_assert_uint_eq(err.len, 0);
}
END_TEST

START_TEST(test_null_means_no_parameters) {
  ck_assert_int_eq(parse("null"), MORSIM__PARAMS_OK);
  ck_assert_ptr_null(params.root);
  ck_assert_uint_eq(err.len, 0);
}
END_TEST

START_TEST(test_list_parameters) {
  ck_assert_int_eq(parse("[]"), MORSIM__PARAMS_OK);
  ck_assert_ptr_nonnull(params.root);
  ck_assert_int_eq(cJSON_GetArraySize(params.root), 0);
  ck_assert_int_eq(parse("[1.0, \"a\", [1, 2], {\"k\": null}, true]"), MORSIM__PARAMS_OK);
  ck_assert_int_eq(cJSON_GetArraySize(params.root), 5);
  ck_assert_int_eq(parse("[1,2]  \t"), MORSIM__PARAMS_OK);
}
END_TEST

START_TEST(test_non_list_parameters_rejected) {
  /* MORSE unpacked dict keys / string characters as arguments and crashed
   * on numbers and true; §8 item 8: reject anything but a list or empty. */
  const char *texts[] = {"{\"v\":1,\"w\":2}", "\"ab\"", "5", "true", "0", "false", "\"\"", "{}", "1.5"};
  for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
    ck_assert_msg(parse(texts[i]) == MORSIM__PARAMS_SYNTAX, "'%s' accepted", texts[i]);
    ck_assert_ptr_null(params.root);
    char prefix[128];
    snprintf(prefix, sizeof prefix,
             "Invalid request syntax: error while parsing the parameters: <%s>. ", texts[i]);
    ERR_PREFIX(prefix);
    ck_assert_uint_gt(err.len, strlen(prefix));
  }
}
END_TEST

START_TEST(test_bad_json_expecting_value) {
  /* [verified] 9 robot.motion set_speed (1, 2) */
  ck_assert_int_eq(parse("(1, 2)"), MORSIM__PARAMS_SYNTAX);
  ERR_EQ("Invalid request syntax: error while parsing the parameters: <(1, 2)>. "
         "Expecting value: line 1 column 1 (char 0)");
  ck_assert_ptr_null(params.root);
}
END_TEST

START_TEST(test_bad_json_extra_data) {
  ck_assert_int_eq(parse("[1, 2] x"), MORSIM__PARAMS_SYNTAX);
  ERR_EQ("Invalid request syntax: error while parsing the parameters: <[1, 2] x>. "
         "Extra data: line 1 column 8 (char 7)");
  /* Python skips whitespace before reporting where the extra data starts */
  ck_assert_int_eq(parse("[1,2]   x"), MORSIM__PARAMS_SYNTAX);
  ERR_EQ("Invalid request syntax: error while parsing the parameters: <[1,2]   x>. "
         "Extra data: line 1 column 9 (char 8)");
  ck_assert_int_eq(parse("[1, 2] [3]"), MORSIM__PARAMS_SYNTAX);
  ERR_EQ("Invalid request syntax: error while parsing the parameters: <[1, 2] [3]>. "
         "Extra data: line 1 column 8 (char 7)");
  ck_assert_ptr_null(params.root);
}
END_TEST

START_TEST(test_bad_json_positions_count_characters) {
  /* json.loads works on str: positions count code points, not UTF-8 bytes.
   * json.loads('["\u00e9"] x') -> Extra data: line 1 column 7 (char 6) */
  ck_assert_int_eq(parse("[\"\xc3\xa9\"] x"), MORSIM__PARAMS_SYNTAX);
  ERR_EQ("Invalid request syntax: error while parsing the parameters: <[\"\xc3\xa9\"] x>. "
         "Extra data: line 1 column 7 (char 6)");
}
END_TEST

START_TEST(test_bad_json_other_errors) {
  /* after the prefix the explanation is ours (§8 item 6), but it must be a
   * FAILED syntax error with the text quoted, never a crash */
  const char *texts[] = {"[1, 2", "[1,]", "[", "]", "[1 2]", "[\"unterminated]", "{\"a\" 1}",
                         "nul", "[nan]", "[inf]", "'x'"};
  for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
    ck_assert_msg(parse(texts[i]) == MORSIM__PARAMS_SYNTAX, "'%s' accepted", texts[i]);
    char prefix[128];
    snprintf(prefix, sizeof prefix,
             "Invalid request syntax: error while parsing the parameters: <%s>. ", texts[i]);
    ERR_PREFIX(prefix);
    ck_assert_ptr_null(params.root);
  }
}
END_TEST

START_TEST(test_raw_nul_in_string_refused) {
  /* json.loads('["a\x00b"]') -> Invalid control character at: line 1
   * column 4 (char 3). Accepting it silently truncates the C string. */
  static const char t[] = "[\"a\0b\"]";
  morsim__params_status st = parsen(t, sizeof t - 1);
  if (st == MORSIM__PARAMS_OK) {
    ck_assert_int_eq(cJSON_GetArraySize(params.root), 1);
    ck_assert_msg(strcmp(params.root->child->valuestring, "a") != 0,
                  "raw NUL accepted and the string truncated to \"a\"");
  }
  ck_assert_int_eq(st, MORSIM__PARAMS_SYNTAX);
  ERR_PREFIX("Invalid request syntax: error while parsing the parameters: <");
  /* a lone NUL is no value at all */
  ck_assert_int_eq(parsen("\0", 1), MORSIM__PARAMS_SYNTAX);
}
END_TEST

START_TEST(test_nul_is_not_json_whitespace) {
  /* json.loads('[1,\x00 2]') -> Expecting value: line 1 column 4 (char 3):
   * only space, tab, CR and LF separate JSON tokens. */
  static const char t1[] = "[1,\0 2]";
  ck_assert_int_eq(parsen(t1, sizeof t1 - 1), MORSIM__PARAMS_SYNTAX);
  /* The message echoes the parameters, NUL included (JSON-encoded on the
   * wire as \u0000), so search the whole buffer. */
  static const char want[] = "Expecting value: line 1 column 4 (char 3)";
  ck_assert_msg(memmem(err.data, err.len, want, sizeof want - 1) != NULL, "%s", errtext());
}
END_TEST

START_TEST(test_escaped_nul_in_string_not_truncated) {
  /* "\u0000" is valid JSON; the argument is then "a\0b", three characters.
   * A NUL-terminated copy would turn it into "a" and a lookup by that name
   * would find the wrong object, so it has to be refused or kept whole. */
  static const morsim__param spec[] = {{"name", MORSIM__P_STRING, NULL}};
  morsim__params_status st = call("[\"a\\u0000b\"]", "get_stream_port", spec, 1);
  if (st == MORSIM__PARAMS_OK) {
    ck_assert_msg(strcmp(args[0].str, "a") != 0, "string argument truncated at its NUL to \"a\"");
  } else if (st == MORSIM__PARAMS_TYPE) {
    ERR_PREFIX("Socket service manager: wrong parameter type for service get_stream_port. ");
  } else {
    /* morsim refuses \u0000 while parsing, saying why */
    ck_assert_int_eq(st, MORSIM__PARAMS_SYNTAX);
    ck_assert_msg(strstr(errtext(), "NUL characters") != NULL, "%s", errtext());
  }
}
END_TEST

/* json.loads takes a lone surrogate escape; morsim keeps it as the
 * surrogate's WTF-8 bytes (jsonin.h), a pair as its UTF-8 character, and
 * reports errors after one at the input's own offsets. */
START_TEST(test_lone_surrogates_kept_as_wtf8) {
  static const morsim__param spec[] = {{"a", MORSIM__P_STRING, NULL}, {"b", MORSIM__P_STRING, NULL},
                                       {"c", MORSIM__P_STRING, NULL}, {"d", MORSIM__P_STRING, NULL}};
  ck_assert_int_eq(call("[\"\\ud800\", \"x\\uDFFFy\", \"\\ud83d\\ude00\", \"\\ud800\\u0041\\ud800\\ud800\"]",
                        "s", spec, 4), MORSIM__PARAMS_OK);
  ck_assert_str_eq(args[0].str, "\xed\xa0\x80");
  ck_assert_str_eq(args[1].str, "x\xed\xbf\xbfy");
  ck_assert_str_eq(args[2].str, "\xf0\x9f\x98\x80");
  ck_assert_str_eq(args[3].str, "\xed\xa0\x80" "A" "\xed\xa0\x80\xed\xa0\x80");
  /* an error after a rewritten escape: Python's column, in characters */
  ck_assert_int_eq(parse("[\"\\ud800\" 1]"), MORSIM__PARAMS_SYNTAX);
  ck_assert_msg(strstr(errtext(), "Expecting ',' delimiter: line 1 column 11 (char 10)") != NULL, "%s",
                errtext());
  /* a bad escape after a high surrogate is still Python's error */
  ck_assert_int_eq(parse("[\"\\udc00\", \"\\ud800\\u12\"]"), MORSIM__PARAMS_SYNTAX);
  ck_assert_msg(strstr(errtext(), "Invalid \\uXXXX escape: line 1 column 20 (char 19)") != NULL, "%s",
                errtext());
}
END_TEST

/* Which numbers Python reads as floats (a fraction, an exponent, NaN or an
 * infinity), so that an echo writes `1.0` back for `1.0` and `1` for `1`;
 * counted in document order across nesting, strings and repeated keys. */
START_TEST(test_float_text_marked) {
  ck_assert_int_eq(parse("[1, 1.0, 1e0, -2, -0.5, NaN, Infinity, -Infinity, \"9.5\", "
                         "{\"a\": [3, 3.5], \"b\": 4, \"a\": 5.0}, null, 2, 0E1]"),
                   MORSIM__PARAMS_OK);
  static const int want[] = {0, 1, 1, 0, 1, 1, 1, 1, -1, -1, -1, 0, 1};
  int i = 0;
  for (const cJSON *v = params.root->child; v; v = v->next, i++) {
    if (want[i] < 0) continue;
    ck_assert_msg(morsim__json_float_text(v) == want[i], "item %d: float_text %d", i,
                  morsim__json_float_text(v));
    ck_assert(cJSON_IsNumber(v));
  }
  ck_assert_int_eq(i, 13);
  const cJSON *obj = cJSON_GetArrayItem(params.root, 9);
  ck_assert_int_eq(morsim__json_float_text(cJSON_GetObjectItem(obj, "b")), 0);
  ck_assert_int_eq(morsim__json_float_text(cJSON_GetObjectItem(obj, "a")), 1); /* the last a, 5.0 */
  ck_assert_double_eq(cJSON_GetObjectItem(obj, "a")->valuedouble, 5.0);
}
END_TEST

START_TEST(test_nesting_10000_deep_fails_cleanly) {
  size_t depth = 10000;
  char *t = malloc(2 * depth + 1);
  ck_assert_ptr_nonnull(t);
  memset(t, '[', depth);
  memset(t + depth, ']', depth);
  t[2 * depth] = '\0';
  ck_assert_int_eq(parse(t), MORSIM__PARAMS_SYNTAX);
  ERR_PREFIX("Invalid request syntax: error while parsing the parameters: <[[[[");
  /* the quoted text is bounded, not 20 KB */
  ck_assert_uint_lt(err.len, 1024);
  ck_assert_ptr_null(params.root);

  /* unterminated, and objects */
  t[depth] = '\0';
  ck_assert_int_eq(parse(t), MORSIM__PARAMS_SYNTAX);
  free(t);
  morsim__buf b = MORSIM__BUF_INIT;
  for (size_t i = 0; i < depth; i++) morsim__buf_puts(&b, "{\"a\": ");
  morsim__buf_puts(&b, "1");
  for (size_t i = 0; i < depth; i++) morsim__buf_putc(&b, '}');
  ck_assert_int_eq(parse(b.data), MORSIM__PARAMS_SYNTAX);
  morsim__buf_free(&b);
}
END_TEST

START_TEST(test_moderate_nesting_is_fine) {
  /* nesting within reason parses and binds to an ANY parameter */
  size_t depth = 200;
  char *t = malloc(2 * depth + 8);
  ck_assert_ptr_nonnull(t);
  t[0] = '[';
  memset(t + 1, '[', depth);
  memset(t + 1 + depth, ']', depth);
  t[1 + 2 * depth] = ']';
  t[2 + 2 * depth] = '\0';
  static const morsim__param spec[] = {{"a", MORSIM__P_ANY, NULL}};
  ck_assert_int_eq(call(t, "svc", spec, 1), MORSIM__PARAMS_OK);
  ck_assert(cJSON_IsArray(args[0].json));
  free(t);
}
END_TEST

START_TEST(test_long_text_is_truncated_in_message) {
  size_t n = 60000;
  char *t = malloc(n + 1);
  ck_assert_ptr_nonnull(t);
  memset(t, '(', n);
  t[n] = '\0';
  ck_assert_int_eq(parse(t), MORSIM__PARAMS_SYNTAX);
  ERR_PREFIX("Invalid request syntax: error while parsing the parameters: <((((");
  ck_assert_uint_lt(err.len, 1024);
  free(t);
}
END_TEST

/* ------------------------------------------------------------ binding */

START_TEST(test_bind_none_given_parameters_expected) {
  ck_assert_int_eq(call("", "set_speed", set_speed_spec, 2), MORSIM__PARAMS_EXPECTED);
  ERR_EQ("Socket service manager: parameters expected for service set_speed! "
         "set_speed() missing 2 required positional arguments: 'v' and 'w'");
  /* [] and null are falsy: MORSE called method() with no arguments too */
  ck_assert_int_eq(call("[]", "set_speed", set_speed_spec, 2), MORSIM__PARAMS_EXPECTED);
  ERR_EQ("Socket service manager: parameters expected for service set_speed! "
         "set_speed() missing 2 required positional arguments: 'v' and 'w'");
  ck_assert_int_eq(call("null", "set_speed", set_speed_spec, 2), MORSIM__PARAMS_EXPECTED);
  ERR_PREFIX("Socket service manager: parameters expected for service set_speed! ");
}
END_TEST

START_TEST(test_bind_none_given_one_and_three_missing) {
  static const morsim__param one[] = {{"t", MORSIM__P_NUMBER, NULL}};
  ck_assert_int_eq(call("", "sleep", one, 1), MORSIM__PARAMS_EXPECTED);
  ERR_EQ("Socket service manager: parameters expected for service sleep! "
         "sleep() missing 1 required positional argument: 't'");
  ck_assert_int_eq(call("", "goto", goto_spec, 5), MORSIM__PARAMS_EXPECTED);
  ERR_EQ("Socket service manager: parameters expected for service goto! "
         "goto() missing 3 required positional arguments: 'x', 'y', and 'z'");
}
END_TEST

START_TEST(test_bind_too_few) {
  /* [verified] set_speed() missing 1 required positional argument: 'w' */
  ck_assert_int_eq(call("[1]", "set_speed", set_speed_spec, 2), MORSIM__PARAMS_COUNT);
  ERR_EQ("Socket service manager: wrong # of parameters for service set_speed. "
         "set_speed() missing 1 required positional argument: 'w'");
  /* setdest with 2 of its 3 required [verified: "wrong # of parameters"] */
  ck_assert_int_eq(call("[1, 2]", "setdest", goto_spec, 5), MORSIM__PARAMS_COUNT);
  ERR_EQ("Socket service manager: wrong # of parameters for service setdest. "
         "setdest() missing 1 required positional argument: 'z'");
  ck_assert_int_eq(call("[1]", "goto", goto_spec, 5), MORSIM__PARAMS_COUNT);
  ERR_EQ("Socket service manager: wrong # of parameters for service goto. "
         "goto() missing 2 required positional arguments: 'y' and 'z'");
}
END_TEST

START_TEST(test_bind_too_many_fixed_arity) {
  /* [verified] set_speed() takes 3 positional arguments but 4 were given */
  ck_assert_int_eq(call("[1, 2, 3]", "set_speed", set_speed_spec, 2), MORSIM__PARAMS_COUNT);
  ERR_EQ("Socket service manager: wrong # of parameters for service set_speed. "
         "set_speed() takes 3 positional arguments but 4 were given");
  /* no parameters at all: CPython's singular */
  ck_assert_int_eq(call("[1]", "stop", NULL, 0), MORSIM__PARAMS_COUNT);
  ERR_EQ("Socket service manager: wrong # of parameters for service stop. "
         "stop() takes 1 positional argument but 2 were given");
  ck_assert_int_eq(call("[1, 2]", "stop", NULL, 0), MORSIM__PARAMS_COUNT);
  ERR_EQ("Socket service manager: wrong # of parameters for service stop. "
         "stop() takes 1 positional argument but 3 were given");
}
END_TEST

START_TEST(test_bind_too_many_with_optionals) {
  /* [verified] goto() takes from 4 to 6 positional arguments but 7 were
   * given: 3 required + 2 optional, called with 6 */
  ck_assert_int_eq(call("[1, 2, 3, 4, 5, 6]", "goto", goto_spec, 5), MORSIM__PARAMS_COUNT);
  ERR_EQ("Socket service manager: wrong # of parameters for service goto. "
         "goto() takes from 4 to 6 positional arguments but 7 were given");
  /* the substring pymorse maps to TypeError */
  ck_assert_ptr_nonnull(strstr(errtext(), "wrong # of parameters"));
}
END_TEST

START_TEST(test_bind_no_parameter_service) {
  ck_assert_int_eq(call("", "stop", NULL, 0), MORSIM__PARAMS_OK);
  ck_assert_int_eq(call("[]", "stop", NULL, 0), MORSIM__PARAMS_OK);
  ck_assert_int_eq(call("null", "stop", NULL, 0), MORSIM__PARAMS_OK);
  ck_assert_uint_eq(err.len, 0);
}
END_TEST

START_TEST(test_bind_values_and_defaults) {
  ck_assert_int_eq(call("[1.5, -0.25]", "set_speed", set_speed_spec, 2), MORSIM__PARAMS_OK);
  ck_assert_double_eq(args[0].num, 1.5);
  ck_assert_double_eq(args[1].num, -0.25);
  ck_assert_int_eq(args[0].given, 1);
  ck_assert_int_eq(args[1].given, 1);

  /* [verified] setdest/goto with 3 arguments succeed: defaults fill in */
  ck_assert_int_eq(call("[1, 2, 3]", "goto", goto_spec, 5), MORSIM__PARAMS_OK);
  ck_assert_double_eq(args[2].num, 3);
  ck_assert_double_eq(args[3].num, 0.5);
  ck_assert_double_eq(args[4].num, 1.0);
  ck_assert_int_eq(args[3].given, 0);
  ck_assert_int_eq(args[4].given, 0);

  ck_assert_int_eq(call("[1, 2, 3, 0.25]", "goto", goto_spec, 5), MORSIM__PARAMS_OK);
  ck_assert_double_eq(args[3].num, 0.25);
  ck_assert_int_eq(args[3].given, 1);
  ck_assert_double_eq(args[4].num, 1.0);
  ck_assert_int_eq(args[4].given, 0);

  ck_assert_int_eq(call("[1, 2, 3, 0.25, 2]", "goto", goto_spec, 5), MORSIM__PARAMS_OK);
  ck_assert_double_eq(args[4].num, 2.0);
}
END_TEST

START_TEST(test_bind_types_accepted) {
  ck_assert_int_eq(call("[\"name\", 3, true, [1, 2.5, -3], {\"k\": [null]}]", "svc", typed_spec, 5),
                   MORSIM__PARAMS_OK);
  ck_assert_str_eq(args[0].str, "name");
  ck_assert_double_eq(args[1].num, 3);
  ck_assert_double_eq(args[2].num, 1);
  ck_assert_double_eq(args[3].vec[0], 1);
  ck_assert_double_eq(args[3].vec[1], 2.5);
  ck_assert_double_eq(args[3].vec[2], -3);
  ck_assert(cJSON_IsObject(args[4].json));
  /* a bool parameter takes false and numbers as truth values, like Python */
  ck_assert_int_eq(call("[\"\", -7, false, [0, 0, 0], null]", "svc", typed_spec, 5),
                   MORSIM__PARAMS_OK);
  ck_assert_str_eq(args[0].str, "");
  ck_assert_double_eq(args[2].num, 0);
  ck_assert(cJSON_IsNull(args[4].json));
  ck_assert_int_eq(call("[\"\", 0, 2, [0, 0, 0], 1]", "svc", typed_spec, 5), MORSIM__PARAMS_OK);
  ck_assert_double_eq(args[2].num, 1);
}
END_TEST

typedef struct type_case {
  const char *text;
  const char *arg; /* the argument named in the message */
} type_case;

START_TEST(test_bind_type_errors) {
  static const type_case cases[] = {
      {"[5, 3, true, [1, 2, 3], 0]", "s"},
      {"[null, 3, true, [1, 2, 3], 0]", "s"},
      {"[\"x\", 1.5, true, [1, 2, 3], 0]", "i"},
      {"[\"x\", \"3\", true, [1, 2, 3], 0]", "i"},
      {"[\"x\", 3, \"yes\", [1, 2, 3], 0]", "b"},
      {"[\"x\", 3, null, [1, 2, 3], 0]", "b"},
      {"[\"x\", 3, true, [1, 2], 0]", "v"},
      {"[\"x\", 3, true, [1, 2, 3, 4], 0]", "v"},
      {"[\"x\", 3, true, [1, \"2\", 3], 0]", "v"},
      {"[\"x\", 3, true, {\"x\": 1}, 0]", "v"},
      {"[\"x\", 3, true, [1, 2, 1e999], 0]", "v"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    ck_assert_msg(call(cases[i].text, "svc", typed_spec, 5) == MORSIM__PARAMS_TYPE, "%s accepted",
                  cases[i].text);
    ERR_PREFIX("Socket service manager: wrong parameter type for service svc. ");
    char arg[32];
    snprintf(arg, sizeof arg, "'%s'", cases[i].arg);
    ck_assert_msg(strstr(errtext(), arg) != NULL, "%s: message '%s' does not name %s",
                  cases[i].text, errtext(), arg);
  }
  /* set_speed with a string, CPython's type name in the explanation */
  ck_assert_int_eq(call("[\"fast\", 0]", "set_speed", set_speed_spec, 2), MORSIM__PARAMS_TYPE);
  ERR_PREFIX("Socket service manager: wrong parameter type for service set_speed. ");
  ck_assert_ptr_nonnull(strstr(errtext(), "str"));
}
END_TEST

START_TEST(test_bind_count_checked_before_types) {
  /* both wrong: the count is reported (what pymorse maps to TypeError) */
  ck_assert_int_eq(call("[\"a\", \"b\", \"c\"]", "set_speed", set_speed_spec, 2),
                   MORSIM__PARAMS_COUNT);
  ERR_PREFIX("Socket service manager: wrong # of parameters for service set_speed. ");
}
END_TEST

START_TEST(test_non_finite_numbers_rejected) {
  /* json.loads("1e999") is float('inf'): a finite-number parameter refuses
   * it with the type prefix, whatever the sign */
  const char *texts[] = {"[1e999, 0]", "[-1e999, 0]", "[0, 1e400]"};
  for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
    ck_assert_msg(call(texts[i], "set_speed", set_speed_spec, 2) == MORSIM__PARAMS_TYPE,
                  "%s accepted", texts[i]);
    ERR_PREFIX("Socket service manager: wrong parameter type for service set_speed. ");
  }
  /* and a non-finite int */
  static const morsim__param ints[] = {{"n", MORSIM__P_INT, NULL}};
  ck_assert_int_eq(call("[1e999]", "svc", ints, 1), MORSIM__PARAMS_TYPE);
  /* ANY passes it through as the number it is */
  static const morsim__param any[] = {{"a", MORSIM__P_ANY, NULL}};
  ck_assert_int_eq(call("[1e999]", "svc", any, 1), MORSIM__PARAMS_OK);
  ck_assert(isinf(args[0].json->valuedouble));
}
END_TEST

START_TEST(test_non_finite_number_type_name) {
  /* The explanation imitates CPython's TypeError, which would call 1e999 a
   * float (type(json.loads("1e999")) is float), never an int. */
  ck_assert_int_eq(call("[1e999, 0]", "set_speed", set_speed_spec, 2), MORSIM__PARAMS_TYPE);
  ck_assert_msg(strstr(errtext(), "not int") == NULL, "1e999 called an int: %s", errtext());
  ck_assert_msg(strstr(errtext(), "float") != NULL, "1e999 not called a float: %s", errtext());
}
END_TEST

START_TEST(test_json_type_names) {
  /* Python's names for what json.loads returns */
  struct {
    const char *json, *name;
  } cases[] = {{"1", "int"},     {"-3", "int"},    {"1.5", "float"}, {"\"s\"", "str"},
               {"true", "bool"}, {"null", "NoneType"}, {"[]", "list"}, {"{}", "dict"}};
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    cJSON *v = cJSON_Parse(cases[i].json);
    ck_assert_ptr_nonnull(v);
    ck_assert_msg(strcmp(morsim__json_type_name(v), cases[i].name) == 0, "%s: %s, expected %s",
                  cases[i].json, morsim__json_type_name(v), cases[i].name);
    cJSON_Delete(v);
  }
  ck_assert_str_eq(morsim__json_type_name(NULL), "nothing");
}
END_TEST

START_TEST(test_json_type_name_of_integral_float_literals) {
  /* 2.0 and 1e3 are floats in Python too: the parser marks how a number
   * was written (morsim__json_float_text) */
  const char *texts[] = {"[2.0]", "[1e3]", "[-0.0]", "[2]", "[-0]"};
  const char *names[] = {"float", "float", "float", "int", "int"};
  for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
    ck_assert_int_eq(parse(texts[i]), MORSIM__PARAMS_OK);
    ck_assert_str_eq(morsim__json_type_name(params.root->child), names[i]);
  }
}
END_TEST

START_TEST(test_json_type_name_of_float_literals) {
  /* Non-integral and non-finite numbers are Python floats, however they
   * were parsed. */
  const char *floats[] = {"2.5", "-1e-3", "1e999", "-1e999", "1e300"};
  for (size_t i = 0; i < sizeof floats / sizeof floats[0]; i++) {
    cJSON *v = cJSON_Parse(floats[i]);
    ck_assert_ptr_nonnull(v);
    const char *name = morsim__json_type_name(v); /* static storage */
    cJSON_Delete(v);
    ck_assert_msg(strcmp(name, "float") == 0, "%s: %s, expected float", floats[i], name);
  }
}
END_TEST

START_TEST(test_free_is_idempotent) {
  ck_assert_int_eq(call("[1, 2, 3]", "goto", goto_spec, 5), MORSIM__PARAMS_OK);
  morsim__params_free(&params);
  ck_assert_ptr_null(params.root);
  morsim__params_free(&params);
}
END_TEST

/* ------------------------------------------------------------ jsonin */

/* json.loads's result through the library's reader, or NULL with `jerr`. */
static morsim__json_error jerr;
static cJSON *json(const char *text) { return morsim__json_parse(text, strlen(text), &jerr); }

static int is_nan(const cJSON *v) { return cJSON_IsNumber(v) && isnan(v->valuedouble); }

START_TEST(test_nan_accepted_where_python_accepts_it) {
  /* json.loads('NaN') is float('nan'), anywhere a value may stand */
  cJSON *v = json("NaN");
  ck_assert_msg(v != NULL, "NaN refused: %s at %zu", jerr.what, jerr.offset);
  ck_assert(is_nan(v));
  cJSON_Delete(v);
  v = json("{\"v\": 1, \"w\": NaN}");
  ck_assert_msg(v != NULL, "refused: %s at %zu", jerr.what, jerr.offset);
  ck_assert(is_nan(cJSON_GetObjectItemCaseSensitive(v, "w")));
  ck_assert_double_eq(cJSON_GetObjectItemCaseSensitive(v, "v")->valuedouble, 1);
  cJSON_Delete(v);
  v = json(" [NaN,Infinity , -Infinity]\n");
  ck_assert_ptr_nonnull(v);
  ck_assert(is_nan(cJSON_GetArrayItem(v, 0)));
  ck_assert(isinf(cJSON_GetArrayItem(v, 1)->valuedouble) && cJSON_GetArrayItem(v, 1)->valuedouble > 0);
  ck_assert(isinf(cJSON_GetArrayItem(v, 2)->valuedouble) && cJSON_GetArrayItem(v, 2)->valuedouble < 0);
  cJSON_Delete(v);
}
END_TEST

START_TEST(test_nan_and_null_kept_apart) {
  /* NaN is a number and null is None, wherever they are mixed */
  cJSON *v = json("[null, NaN, {\"a\": null, \"b\": NaN, \"c\": [null]}, NaN, null, \"NaN\"]");
  ck_assert_ptr_nonnull(v);
  ck_assert(cJSON_IsNull(cJSON_GetArrayItem(v, 0)));
  ck_assert(is_nan(cJSON_GetArrayItem(v, 1)));
  const cJSON *o = cJSON_GetArrayItem(v, 2);
  ck_assert(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(o, "a")));
  ck_assert(is_nan(cJSON_GetObjectItemCaseSensitive(o, "b")));
  ck_assert(cJSON_IsNull(cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(o, "c"), 0)));
  ck_assert(is_nan(cJSON_GetArrayItem(v, 3)));
  ck_assert(cJSON_IsNull(cJSON_GetArrayItem(v, 4)));
  ck_assert_str_eq(cJSON_GetArrayItem(v, 5)->valuestring, "NaN"); /* a string stays one */
  cJSON_Delete(v);
}
END_TEST

START_TEST(test_nan_refused_where_python_refuses_it) {
  /* json.loads: Expecting value / ',' delimiter / property name, at these
   * characters (a token glued to a neighbour does not become a number) */
  struct {
    const char *text;
    size_t offset;
  } cases[] = {{"[-NaN]", 1},      {"[nan]", 1},       {"[NaNa]", 4}, {"{NaN: 1}", 1},
               {"[1NaN]", 2},      {"[1Infinity]", 2}, {"[Infinity1]", 9},
               {"[NaN,]", 5},      {"+Infinity", 0}};
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    cJSON *v = json(cases[i].text);
    ck_assert_msg(v == NULL, "'%s' accepted", cases[i].text);
    ck_assert_msg(jerr.offset == cases[i].offset, "'%s': error at %zu, Python says %zu", cases[i].text,
                  jerr.offset, cases[i].offset);
  }
}
END_TEST

START_TEST(test_nan_extra_data_positions) {
  /* The rewrite of NaN is longer than NaN: positions are still Python's.
   * json.loads('[NaN] x') -> Extra data: line 1 column 7 (char 6) */
  ck_assert_int_eq(parse("[NaN] x"), MORSIM__PARAMS_SYNTAX);
  ERR_EQ("Invalid request syntax: error while parsing the parameters: <[NaN] x>. "
         "Extra data: line 1 column 7 (char 6)");
  ck_assert_int_eq(parse("[Infinity, -Infinity] x"), MORSIM__PARAMS_SYNTAX);
  ERR_EQ("Invalid request syntax: error while parsing the parameters: <[Infinity, -Infinity] x>. "
         "Extra data: line 1 column 23 (char 22)");
  ck_assert_int_eq(parse("[1, 2] NaN"), MORSIM__PARAMS_SYNTAX);
  ERR_EQ("Invalid request syntax: error while parsing the parameters: <[1, 2] NaN>. "
         "Extra data: line 1 column 8 (char 7)");
  ck_assert_int_eq(parse("[\"\xc3\xa9\", NaN] x"), MORSIM__PARAMS_SYNTAX);
  ERR_EQ("Invalid request syntax: error while parsing the parameters: <[\"\xc3\xa9\", NaN] x>. "
         "Extra data: line 1 column 12 (char 11)");
}
END_TEST

START_TEST(test_repeated_keys_last_wins) {
  /* json.loads('{"a": 1, "b": 2, "a": 3}') == {'a': 3, 'b': 2}: the key
   * keeps its first place and its last value, at every depth */
  cJSON *v = json("[{\"a\": 1, \"b\": 2, \"a\": {\"x\": 1, \"x\": [1, 2]}, \"c\": 0, \"b\": \"s\"}]");
  ck_assert_ptr_nonnull(v);
  const cJSON *o = v->child;
  ck_assert_int_eq(cJSON_GetArraySize(o), 3);
  const cJSON *a = o->child, *b = a->next, *c = b->next;
  ck_assert_str_eq(a->string, "a");
  ck_assert_str_eq(b->string, "b");
  ck_assert_str_eq(c->string, "c");
  ck_assert_str_eq(b->valuestring, "s");
  ck_assert_int_eq(cJSON_GetArraySize(a), 1);
  ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(a, "x")), 2);
  ck_assert_ptr_eq(c->next, NULL);
  ck_assert_ptr_eq(o->child->prev, c); /* cJSON's last-item link still right */
  cJSON_Delete(v);
  /* a repeated key whose last value is not finite: that value, as Python */
  v = json("{\"w\": 1, \"w\": NaN}");
  ck_assert_int_eq(cJSON_GetArraySize(v), 1);
  ck_assert(is_nan(v->child));
  cJSON_Delete(v);
}
END_TEST

START_TEST(test_many_repeated_keys) {
  /* 5,000 members, 3 distinct keys: each keeps its last value */
  morsim__buf t = MORSIM__BUF_INIT;
  morsim__buf_putc(&t, '{');
  for (int i = 0; i < 5000; i++) morsim__buf_printf(&t, "%s\"k%d\": %d", i ? ", " : "", i % 3, i);
  morsim__buf_putc(&t, '}');
  cJSON *v = morsim__json_parse(t.data, t.len, &jerr);
  morsim__buf_free(&t);
  ck_assert_ptr_nonnull(v);
  ck_assert_int_eq(cJSON_GetArraySize(v), 3);
  ck_assert_str_eq(v->child->string, "k0");
  ck_assert_double_eq(cJSON_GetObjectItemCaseSensitive(v, "k0")->valuedouble, 4998);
  ck_assert_double_eq(cJSON_GetObjectItemCaseSensitive(v, "k1")->valuedouble, 4999);
  ck_assert_double_eq(cJSON_GetObjectItemCaseSensitive(v, "k2")->valuedouble, 4997);
  cJSON_Delete(v);
}
END_TEST

START_TEST(test_nan_parameter_refused_as_infinity_is) {
  /* a NaN where a finite number is needed: the type error Infinity gets */
  ck_assert_int_eq(call("[Infinity, 0]", "set_speed", set_speed_spec, 2), MORSIM__PARAMS_TYPE);
  char inf_msg[512];
  snprintf(inf_msg, sizeof inf_msg, "%s", errtext());
  ck_assert_int_eq(call("[NaN, 0]", "set_speed", set_speed_spec, 2), MORSIM__PARAMS_TYPE);
  ERR_EQ(inf_msg);
  ERR_EQ("Socket service manager: wrong parameter type for service set_speed. set_speed() "
         "argument 'v' must be a finite number, not float (out of range)");
  /* for every typed parameter */
  static const morsim__param one_int[] = {{"n", MORSIM__P_INT, NULL}};
  static const morsim__param one_bool[] = {{"b", MORSIM__P_BOOL, NULL}};
  static const morsim__param one_vec[] = {{"v", MORSIM__P_VEC3, NULL}};
  ck_assert_int_eq(call("[NaN]", "svc", one_int, 1), MORSIM__PARAMS_TYPE);
  ck_assert_int_eq(call("[NaN]", "svc", one_bool, 1), MORSIM__PARAMS_TYPE);
  ck_assert_int_eq(call("[[0, NaN, 0]]", "svc", one_vec, 1), MORSIM__PARAMS_TYPE);
  /* ANY passes it through as the number it is */
  static const morsim__param any[] = {{"a", MORSIM__P_ANY, NULL}};
  ck_assert_int_eq(call("[NaN]", "svc", any, 1), MORSIM__PARAMS_OK);
  ck_assert(is_nan(args[0].json));
  /* a bare NaN is a float, not a list of parameters (nor "no parameters") */
  ck_assert_int_eq(parse("NaN"), MORSIM__PARAMS_SYNTAX);
  ERR_EQ("Invalid request syntax: error while parsing the parameters: <NaN>. "
         "Parameters must be a JSON list, not float");
}
END_TEST

static Suite *params_suite(void) {
  Suite *s = suite_create("params");
  TCase *tp = tcase_create("parse");
  tcase_add_checked_fixture(tp, setup, teardown);
  tcase_add_test(tp, test_empty_means_no_parameters);
  tcase_add_test(tp, test_null_means_no_parameters);
  tcase_add_test(tp, test_list_parameters);
  tcase_add_test(tp, test_non_list_parameters_rejected);
  tcase_add_test(tp, test_bad_json_expecting_value);
  tcase_add_test(tp, test_bad_json_extra_data);
  tcase_add_test(tp, test_bad_json_positions_count_characters);
  tcase_add_test(tp, test_bad_json_other_errors);
  tcase_add_test(tp, test_raw_nul_in_string_refused);
  tcase_add_test(tp, test_nul_is_not_json_whitespace);
  tcase_add_test(tp, test_escaped_nul_in_string_not_truncated);
  tcase_add_test(tp, test_nesting_10000_deep_fails_cleanly);
  tcase_add_test(tp, test_moderate_nesting_is_fine);
  tcase_add_test(tp, test_long_text_is_truncated_in_message);
  suite_add_tcase(s, tp);

  TCase *tb = tcase_create("bind");
  tcase_add_checked_fixture(tb, setup, teardown);
  tcase_add_test(tb, test_bind_none_given_parameters_expected);
  tcase_add_test(tb, test_bind_none_given_one_and_three_missing);
  tcase_add_test(tb, test_bind_too_few);
  tcase_add_test(tb, test_bind_too_many_fixed_arity);
  tcase_add_test(tb, test_bind_too_many_with_optionals);
  tcase_add_test(tb, test_bind_no_parameter_service);
  tcase_add_test(tb, test_bind_values_and_defaults);
  tcase_add_test(tb, test_bind_types_accepted);
  tcase_add_test(tb, test_bind_type_errors);
  tcase_add_test(tb, test_bind_count_checked_before_types);
  tcase_add_test(tb, test_non_finite_numbers_rejected);
  tcase_add_test(tb, test_non_finite_number_type_name);
  tcase_add_test(tb, test_json_type_names);
  tcase_add_test(tb, test_json_type_name_of_float_literals);
  tcase_add_test(tb, test_free_is_idempotent);
  suite_add_tcase(s, tb);

  TCase *tj = tcase_create("jsonin");
  tcase_add_checked_fixture(tj, setup, teardown);
  tcase_add_test(tj, test_nan_accepted_where_python_accepts_it);
  tcase_add_test(tj, test_nan_and_null_kept_apart);
  tcase_add_test(tj, test_nan_refused_where_python_refuses_it);
  tcase_add_test(tj, test_nan_extra_data_positions);
  tcase_add_test(tj, test_repeated_keys_last_wins);
  tcase_add_test(tj, test_many_repeated_keys);
  tcase_add_test(tj, test_nan_parameter_refused_as_infinity_is);
  tcase_add_test(tj, test_lone_surrogates_kept_as_wtf8);
  tcase_add_test(tj, test_float_text_marked);
  tcase_add_test(tj, test_json_type_name_of_integral_float_literals);
  suite_add_tcase(s, tj);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(params_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
