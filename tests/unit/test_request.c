/* Unit tests for proto/request: the service-port tokenizer (MORSE reference
 * §1.2, §8 items 1 and 4). MORSE's own behaviour is Python's
 * `line.strip()`, `line.split(None, 1)` and `rest.split(None, 2)`; the
 * expected values below are what those give. */
#include <check.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "proto/request.h"
#include "unit_support.h"

/* ------------------------------------------------------------ helpers */

static morsim__request req;

static void parse(const char *line) { morsim__request_parse_line(line, strlen(line), &req); }
static void parsen(const char *line, size_t n) { morsim__request_parse_line(line, n, &req); }

#define ASSERT_CALL(id_, comp_, svc_, params_)             \
  do {                                                     \
    ck_assert_int_eq(req.kind, MORSIM__REQ_CALL);          \
    US_VIEW_EQ(req.id, req.id_len, id_);                   \
    US_VIEW_EQ(req.component, req.component_len, comp_);   \
    US_VIEW_EQ(req.service, req.service_len, svc_);        \
    US_VIEW_EQ(req.params, req.params_len, params_);       \
  } while (0)

/* A parsed request copied out of the parser's buffer. */
typedef struct creq {
  int kind;
  char id[512], comp[512], svc[512], params[512], error[256];
  size_t id_len, comp_len, svc_len, params_len;
} creq;

static void copy_view(char *dst, size_t *dlen, const char *src, size_t len) {
  ck_assert_uint_lt(len, 512);
  if (len) memcpy(dst, src, len);
  dst[len] = '\0';
  *dlen = len;
}

static void copy_req(creq *c, const morsim__request *r) {
  memset(c, 0, sizeof *c);
  c->kind = r->kind;
  copy_view(c->id, &c->id_len, r->id, r->id_len);
  copy_view(c->comp, &c->comp_len, r->component, r->component_len);
  copy_view(c->svc, &c->svc_len, r->service, r->service_len);
  copy_view(c->params, &c->params_len, r->params, r->params_len);
  snprintf(c->error, sizeof c->error, "%s", r->error ? r->error : "");
}

static void assert_creq_eq(const creq *a, const creq *b, const char *what) {
  ck_assert_msg(a->kind == b->kind, "%s: kind %d != %d (id '%s')", what, a->kind, b->kind, b->id);
  ck_assert_msg(a->id_len == b->id_len && memcmp(a->id, b->id, a->id_len) == 0, "%s: id differs", what);
  ck_assert_msg(a->comp_len == b->comp_len && memcmp(a->comp, b->comp, a->comp_len) == 0,
                "%s: component differs", what);
  ck_assert_msg(a->svc_len == b->svc_len && memcmp(a->svc, b->svc, a->svc_len) == 0,
                "%s: service differs", what);
  ck_assert_msg(a->params_len == b->params_len && memcmp(a->params, b->params, a->params_len) == 0,
                "%s: params differ", what);
  ck_assert_msg(strcmp(a->error, b->error) == 0, "%s: error '%s' != '%s'", what, a->error, b->error);
}

/* Takes every complete request off the parser, then compacts. */
static int drain(morsim__reqparser *p, creq *out, int n, int max) {
  morsim__request r;
  while (morsim__reqparser_next(p, &r)) {
    ck_assert_int_lt(n, max);
    copy_req(&out[n++], &r);
  }
  morsim__reqparser_compact(p);
  return n;
}

/* A stream exercising every row of §1.2. */
static const char STREAM[] =
    "1 robot.motion set_speed [1.0, 0.5]\n"
    "   id1 \t robot.motion \t get_status  \n"
    "2 robot.motion set_speed [1, 2]\r\n"
    "\n"
    "lonely\n"
    "a4 cancel\n"
    "a5   cancel \t\r\n"
    "a6 cancel extra\n"
    "id simulation\n"
    "\xc3\xa9\xe2\x82\xac:{}[]\"' simulation list_robots\n"
    "7 robot.motion nosuch []\n"
    "8 robot.motion set_speed   [1,   2]   \n"
    "9 robot.motion set_speed (1, 2)\n"
    "10 a b \xff\n"
    "16 simulation list_robots\n17 time now\n";

#define MAXREQ 64

/* The reference: each line tokenised on its own. */
static int reference(creq *out) {
  int n = 0;
  const char *s = STREAM, *end = STREAM + sizeof STREAM - 1;
  while (s < end) {
    const char *nl = memchr(s, '\n', (size_t)(end - s));
    ck_assert_ptr_nonnull(nl);
    morsim__request r;
    morsim__request_parse_line(s, (size_t)(nl - s), &r);
    copy_req(&out[n++], &r);
    s = nl + 1;
  }
  return n;
}

/* ------------------------------------------------------- tokenisation */

START_TEST(test_basic_call) {
  parse("1 robot.motion set_speed [1.0, 0.5]");
  ASSERT_CALL("1", "robot.motion", "set_speed", "[1.0, 0.5]");
  ck_assert_ptr_null(req.error);
}
END_TEST

START_TEST(test_two_tokens_no_params) {
  parse("2 simulation list_robots");
  ASSERT_CALL("2", "simulation", "list_robots", "");
}
END_TEST

START_TEST(test_strip_spaces_and_tabs) {
  /* [verified] "   id1 \t robot.motion \t get_status  " works in MORSE */
  parse("   id1 \t robot.motion \t get_status  ");
  ASSERT_CALL("id1", "robot.motion", "get_status", "");
  parse("\t\tid2\tsimulation\tdetails\t");
  ASSERT_CALL("id2", "simulation", "details", "");
}
END_TEST

START_TEST(test_crlf) {
  parse("3 robot.motion set_speed [1, 2]\r");
  ASSERT_CALL("3", "robot.motion", "set_speed", "[1, 2]");
  parse("4 simulation list_robots\r");
  ASSERT_CALL("4", "simulation", "list_robots", "");
}
END_TEST

START_TEST(test_vertical_tab_formfeed_are_whitespace) {
  /* Python's str.split() whitespace includes \v and \f */
  parse("5\vsimulation\flist_robots\v");
  ASSERT_CALL("5", "simulation", "list_robots", "");
}
END_TEST

START_TEST(test_ascii_separators_are_whitespace) {
  /* Python's str.split()/strip() also treat \x1c-\x1f (file, group, record
   * and unit separators) as whitespace: '\x1f'.isspace() is True. */
  parse("6\x1fsimulation\x1clist_robots\x1d");
  ASSERT_CALL("6", "simulation", "list_robots", "");
}
END_TEST

START_TEST(test_params_keep_inner_text_stripped) {
  /* rest.split(None, 2): the third token is everything after the service,
   * stripped at both ends, inner whitespace kept */
  parse("8 robot.motion set_speed   [1,   2 , 3]   ");
  ASSERT_CALL("8", "robot.motion", "set_speed", "[1,   2 , 3]");
  parse("9 a b x y\tz");
  ASSERT_CALL("9", "a", "b", "x y\tz");
}
END_TEST

START_TEST(test_one_token_line) {
  /* [verified] "lonely\n" -> lonely FAILED "Malformed request! " */
  parse("lonely");
  ck_assert_int_eq(req.kind, MORSIM__REQ_MALFORMED);
  US_VIEW_EQ(req.id, req.id_len, "lonely");
  ck_assert_str_eq(req.error, "Malformed request! ");
  parse("  lonely \t\r");
  ck_assert_int_eq(req.kind, MORSIM__REQ_MALFORMED);
  US_VIEW_EQ(req.id, req.id_len, "lonely");
  ck_assert_str_eq(req.error, "Malformed request! ");
}
END_TEST

START_TEST(test_empty_line) {
  /* [verified] "\n" -> " FAILED "Malformed request! "" (empty id) */
  parse("");
  ck_assert_int_eq(req.kind, MORSIM__REQ_MALFORMED);
  ck_assert_uint_eq(req.id_len, 0);
  ck_assert_str_eq(req.error, "Malformed request! ");
  parse(" \t \r");
  ck_assert_int_eq(req.kind, MORSIM__REQ_MALFORMED);
  ck_assert_uint_eq(req.id_len, 0);
  ck_assert_str_eq(req.error, "Malformed request! ");
}
END_TEST

START_TEST(test_cancel_forms) {
  parse("a4 cancel");
  ck_assert_int_eq(req.kind, MORSIM__REQ_CANCEL);
  US_VIEW_EQ(req.id, req.id_len, "a4");
  parse("  a5 \t cancel \t\r");
  ck_assert_int_eq(req.kind, MORSIM__REQ_CANCEL);
  US_VIEW_EQ(req.id, req.id_len, "a5");
  parse("cancel cancel");
  ck_assert_int_eq(req.kind, MORSIM__REQ_CANCEL);
  US_VIEW_EQ(req.id, req.id_len, "cancel");
}
END_TEST

START_TEST(test_cancel_extra_is_a_call) {
  /* [verified] "id cancel extra" is component `cancel`, service `extra` */
  parse("a6 cancel extra");
  ASSERT_CALL("a6", "cancel", "extra", "");
  parse("a7 cancel extra [1]");
  ASSERT_CALL("a7", "cancel", "extra", "[1]");
}
END_TEST

START_TEST(test_not_quite_cancel) {
  /* Only the exact token `cancel` cancels; anything else alone after the id
   * is a one-token rest, which crashed MORSE and is malformed here. */
  const char *lines[] = {"a8 Cancel", "a8 cancelx", "a8 xcancel", "a8 CANCEL"};
  for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++) {
    parse(lines[i]);
    ck_assert_msg(req.kind == MORSIM__REQ_MALFORMED, "'%s' kind %d", lines[i], req.kind);
    US_VIEW_EQ(req.id, req.id_len, "a8");
    ck_assert_msg(strncmp(req.error, "Malformed request!", 18) == 0, "%s", req.error);
  }
  /* the word cancel alone is a one-token line */
  parse("cancel");
  ck_assert_int_eq(req.kind, MORSIM__REQ_MALFORMED);
  US_VIEW_EQ(req.id, req.id_len, "cancel");
  ck_assert_str_eq(req.error, "Malformed request! ");
}
END_TEST

START_TEST(test_id_and_component_only) {
  /* "id simulation": MORSE's unpack raised ValueError (UNCAUGHT); §8 item 4
   * asks for a FAILED answer with the id. */
  parse("id simulation");
  ck_assert_int_eq(req.kind, MORSIM__REQ_MALFORMED);
  US_VIEW_EQ(req.id, req.id_len, "id");
  ck_assert_ptr_nonnull(req.error);
  ck_assert_msg(strncmp(req.error, "Malformed request!", 18) == 0, "%s", req.error);
  parse("id   simulation   \r");
  ck_assert_int_eq(req.kind, MORSIM__REQ_MALFORMED);
  US_VIEW_EQ(req.id, req.id_len, "id");
}
END_TEST

START_TEST(test_id_any_non_whitespace_run) {
  parse("\xc3\xa9\xe2\x82\xac:{}[]\"'#!/\\ simulation list_robots");
  ASSERT_CALL("\xc3\xa9\xe2\x82\xac:{}[]\"'#!/\\", "simulation", "list_robots", "");
  parse("-1 a b");
  ASSERT_CALL("-1", "a", "b", "");
  /* long ids: nothing enforces MORSE's documented "<80 chars" */
  char line[1200];
  memset(line, 'k', 1000);
  strcpy(line + 1000, " simulation list_robots");
  parse(line);
  ck_assert_int_eq(req.kind, MORSIM__REQ_CALL);
  ck_assert_uint_eq(req.id_len, 1000);
  ck_assert_ptr_eq(req.id, line);
  US_VIEW_EQ(req.component, req.component_len, "simulation");
}
END_TEST

START_TEST(test_nul_bytes_are_ordinary_bytes) {
  /* Python: '\x00' is not whitespace, so it stays inside its token. */
  static const char l1[] = "i\0d simulation list_robots";
  parsen(l1, sizeof l1 - 1);
  ck_assert_int_eq(req.kind, MORSIM__REQ_CALL);
  US_VIEW_EQN(req.id, req.id_len, "i\0d", 3);
  US_VIEW_EQ(req.component, req.component_len, "simulation");
  US_VIEW_EQ(req.service, req.service_len, "list_robots");

  static const char l2[] = "1 robot.motion set_speed [1,\0 2]";
  parsen(l2, sizeof l2 - 1);
  ck_assert_int_eq(req.kind, MORSIM__REQ_CALL);
  US_VIEW_EQN(req.params, req.params_len, "[1,\0 2]", 7);

  /* a trailing NUL is not stripped: it is the parameter text */
  static const char l3[] = "2 simulation list_robots \0";
  parsen(l3, sizeof l3 - 1);
  ck_assert_int_eq(req.kind, MORSIM__REQ_CALL);
  US_VIEW_EQN(req.params, req.params_len, "\0", 1);

  /* a NUL-only id with a component: two tokens, not a cancel */
  static const char l4[] = "\0 cancel";
  parsen(l4, sizeof l4 - 1);
  ck_assert_int_eq(req.kind, MORSIM__REQ_CANCEL);
  US_VIEW_EQN(req.id, req.id_len, "\0", 1);
}
END_TEST

START_TEST(test_views_point_into_the_line) {
  const char *line = "  x comp svc [1]  ";
  parse(line);
  ck_assert_ptr_eq(req.id, line + 2);
  ck_assert_ptr_eq(req.component, line + 4);
  ck_assert_ptr_eq(req.service, line + 9);
  ck_assert_ptr_eq(req.params, line + 13);
}
END_TEST

/* ---------------------------------------------------------- UTF-8 */

typedef struct utf8_case {
  const char *bytes;
  size_t bad_at; /* SIZE_MAX: valid */
  const char *what;
} utf8_case;

static const utf8_case utf8_cases[] = {
    {"plain ascii", SIZE_MAX, "ascii"},
    {"\xc2\x80", SIZE_MAX, "U+0080"},
    {"\xdf\xbf", SIZE_MAX, "U+07FF"},
    {"\xe0\xa0\x80", SIZE_MAX, "U+0800"},
    {"\xe2\x82\xac", SIZE_MAX, "euro"},
    {"\xed\x9f\xbf", SIZE_MAX, "U+D7FF"},
    {"\xee\x80\x80", SIZE_MAX, "U+E000"},
    {"\xef\xbf\xbf", SIZE_MAX, "U+FFFF"},
    {"\xf0\x90\x80\x80", SIZE_MAX, "U+10000"},
    {"\xf4\x8f\xbf\xbf", SIZE_MAX, "U+10FFFF"},
    {"ab\xc0\x80", 2, "overlong NUL (C0 80)"},
    {"\xc1\xbf", 0, "overlong 2-byte (C1 BF)"},
    {"x\xe0\x80\x80", 1, "overlong 3-byte (E0 80 80)"},
    {"\xe0\x9f\xbf", 0, "overlong 3-byte U+07FF"},
    {"\xf0\x80\x80\x80", 0, "overlong 4-byte"},
    {"\xf0\x8f\xbf\xbf", 0, "overlong 4-byte U+FFFF"},
    {"\xed\xa0\x80", 0, "surrogate U+D800"},
    {"ok\xed\xbf\xbf", 2, "surrogate U+DFFF"},
    {"\xed\xa0\xbd\xed\xb8\x80", 0, "CESU-8 surrogate pair"},
    {"\xf4\x90\x80\x80", 0, "U+110000"},
    {"\xf5\x80\x80\x80", 0, "lead F5"},
    {"\xff", 0, "byte FF"},
    {"\xfe", 0, "byte FE"},
    {"\x80", 0, "lone continuation"},
    {"abc\xbf", 3, "lone continuation after ascii"},
    {"\xe2\x82", 0, "truncated 3-byte at end"},
    {"\xe2\x82x", 0, "truncated 3-byte before ascii"},
    {"\xf0\x90\x80", 0, "truncated 4-byte at end"},
    {"\xc3", 0, "truncated 2-byte at end"},
    {"\xe2\x82\xac\xe2", 3, "good then truncated"},
};

START_TEST(test_utf8_validation) {
  for (size_t i = 0; i < sizeof utf8_cases / sizeof utf8_cases[0]; i++) {
    const utf8_case *c = &utf8_cases[i];
    size_t bad = 12345;
    int ok = morsim__utf8_valid(c->bytes, strlen(c->bytes), &bad);
    if (c->bad_at == SIZE_MAX) {
      ck_assert_msg(ok == 1, "%s: reported invalid at %zu", c->what, bad);
    } else {
      ck_assert_msg(ok == 0, "%s: reported valid", c->what);
      ck_assert_msg(bad == c->bad_at, "%s: bad_at %zu, expected %zu", c->what, bad, c->bad_at);
    }
  }
  /* NULs are valid UTF-8 (U+0000) and a NULL bad_at is allowed */
  ck_assert_int_eq(morsim__utf8_valid("a\0b", 3, NULL), 1);
  ck_assert_int_eq(morsim__utf8_valid("\xff", 1, NULL), 0);
  ck_assert_int_eq(morsim__utf8_valid("", 0, NULL), 1);
}
END_TEST

START_TEST(test_invalid_utf8_request_is_malformed) {
  /* MORSE's decode raised UnicodeDecodeError (UNCAUGHT, §8 item 4): here
   * the request is answered FAILED and the parser carries on. */
  for (size_t i = 0; i < sizeof utf8_cases / sizeof utf8_cases[0]; i++) {
    const utf8_case *c = &utf8_cases[i];
    char line[128];
    snprintf(line, sizeof line, "u1 simulation set_log_level [\"x\", \"%s\"]", c->bytes);
    parse(line);
    if (c->bad_at == SIZE_MAX) {
      ck_assert_msg(req.kind == MORSIM__REQ_CALL, "%s: kind %d", c->what, req.kind);
    } else {
      ck_assert_msg(req.kind == MORSIM__REQ_MALFORMED, "%s: kind %d", c->what, req.kind);
      US_VIEW_EQ(req.id, req.id_len, "u1");
      ck_assert_msg(strncmp(req.error, "Malformed request!", 18) == 0, "%s", req.error);
    }
  }
  /* bad bytes in the id or in the component name too */
  parse("\xff\xfe simulation list_robots");
  ck_assert_int_eq(req.kind, MORSIM__REQ_MALFORMED);
  parse("u2 simul\xc0\x80tion list_robots");
  ck_assert_int_eq(req.kind, MORSIM__REQ_MALFORMED);
  US_VIEW_EQ(req.id, req.id_len, "u2");
  /* and a one-token invalid line is still malformed */
  parse("\xed\xa0\x80");
  ck_assert_int_eq(req.kind, MORSIM__REQ_MALFORMED);
}
END_TEST

/* --------------------------------------------------------- incremental */

START_TEST(test_several_requests_in_one_feed) {
  morsim__reqparser p;
  morsim__reqparser_init(&p, 0);
  static char big[100 * 32];
  size_t len = 0;
  for (int i = 0; i < 100; i++)
    len += (size_t)snprintf(big + len, sizeof big - len, "%d simulation list_robots\n", i);
  ck_assert_int_eq(morsim__reqparser_feed(&p, big, len), 0);
  morsim__request r;
  for (int i = 0; i < 100; i++) {
    ck_assert_int_eq(morsim__reqparser_next(&p, &r), 1);
    char id[16];
    snprintf(id, sizeof id, "%d", i);
    ck_assert_int_eq(r.kind, MORSIM__REQ_CALL);
    US_VIEW_EQ(r.id, r.id_len, id);
    US_VIEW_EQ(r.service, r.service_len, "list_robots");
  }
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 0);
  ck_assert_uint_eq(morsim__reqparser_pending(&p), 0);
  morsim__reqparser_free(&p);
}
END_TEST

START_TEST(test_stream_in_one_feed_matches_reference) {
  creq ref[MAXREQ], got[MAXREQ];
  int nref = reference(ref);
  ck_assert_int_eq(nref, 16);
  morsim__reqparser p;
  morsim__reqparser_init(&p, 0);
  ck_assert_int_eq(morsim__reqparser_feed(&p, STREAM, sizeof STREAM - 1), 0);
  int n = drain(&p, got, 0, MAXREQ);
  ck_assert_int_eq(n, nref);
  for (int i = 0; i < n; i++) assert_creq_eq(&got[i], &ref[i], "one feed");
  morsim__reqparser_free(&p);

  /* spot checks of the reference itself, so that it cannot drift */
  ck_assert_int_eq(ref[3].kind, MORSIM__REQ_MALFORMED); /* empty line */
  ck_assert_uint_eq(ref[3].id_len, 0);
  ck_assert_int_eq(ref[5].kind, MORSIM__REQ_CANCEL);
  ck_assert_int_eq(ref[6].kind, MORSIM__REQ_CANCEL);
  ck_assert_int_eq(ref[7].kind, MORSIM__REQ_CALL);
  ck_assert_int_eq(ref[13].kind, MORSIM__REQ_MALFORMED); /* invalid UTF-8 */
  ck_assert_str_eq(ref[15].id, "17");
}
END_TEST

START_TEST(test_every_split_offset_same_parse) {
  creq ref[MAXREQ], got[MAXREQ];
  int nref = reference(ref);
  size_t len = sizeof STREAM - 1;
  for (size_t k = 0; k <= len; k++) {
    morsim__reqparser p;
    morsim__reqparser_init(&p, 0);
    ck_assert_int_eq(morsim__reqparser_feed(&p, STREAM, k), 0);
    int n = drain(&p, got, 0, MAXREQ);
    ck_assert_int_eq(morsim__reqparser_feed(&p, STREAM + k, len - k), 0);
    n = drain(&p, got, n, MAXREQ);
    ck_assert_msg(n == nref, "split at %zu: %d requests, expected %d", k, n, nref);
    char what[64];
    snprintf(what, sizeof what, "split at %zu", k);
    for (int i = 0; i < n; i++) assert_creq_eq(&got[i], &ref[i], what);
    ck_assert_uint_eq(morsim__reqparser_pending(&p), 0);
    morsim__reqparser_free(&p);
  }
}
END_TEST

START_TEST(test_every_pair_of_split_offsets_same_parse) {
  /* three pieces, with the space/commit API for the middle one */
  creq ref[MAXREQ], got[MAXREQ];
  int nref = reference(ref);
  size_t len = sizeof STREAM - 1;
  for (size_t a = 0; a <= len; a += 3) {
    for (size_t b = a; b <= len; b += 5) {
      morsim__reqparser p;
      morsim__reqparser_init(&p, 0);
      ck_assert_int_eq(morsim__reqparser_feed(&p, STREAM, a), 0);
      int n = drain(&p, got, 0, MAXREQ);
      char *dst;
      size_t room = morsim__reqparser_space(&p, b - a ? b - a : 1, &dst);
      ck_assert_uint_ge(room, b - a);
      memcpy(dst, STREAM + a, b - a);
      morsim__reqparser_commit(&p, b - a);
      n = drain(&p, got, n, MAXREQ);
      ck_assert_int_eq(morsim__reqparser_feed(&p, STREAM + b, len - b), 0);
      n = drain(&p, got, n, MAXREQ);
      ck_assert_msg(n == nref, "split at %zu,%zu: %d requests", a, b, n);
      for (int i = 0; i < n; i++) assert_creq_eq(&got[i], &ref[i], "two splits");
      morsim__reqparser_free(&p);
    }
  }
}
END_TEST

START_TEST(test_one_byte_at_a_time) {
  creq ref[MAXREQ], got[MAXREQ];
  int nref = reference(ref);
  size_t len = sizeof STREAM - 1;
  morsim__reqparser p;
  morsim__reqparser_init(&p, 0);
  int n = 0;
  for (size_t i = 0; i < len; i++) {
    ck_assert_int_eq(morsim__reqparser_feed(&p, STREAM + i, 1), 0);
    int before = n;
    n = drain(&p, got, n, MAXREQ);
    /* a request completes exactly when its '\n' arrives */
    ck_assert_int_eq(n - before, STREAM[i] == '\n' ? 1 : 0);
  }
  ck_assert_int_eq(n, nref);
  for (int i = 0; i < n; i++) assert_creq_eq(&got[i], &ref[i], "byte at a time");
  morsim__reqparser_free(&p);
}
END_TEST

START_TEST(test_one_byte_at_a_time_without_compaction) {
  /* next() called after every byte without compacting in between: the
   * parser must still find each line once (its scan position survives) */
  creq ref[MAXREQ], got[MAXREQ];
  int nref = reference(ref);
  size_t len = sizeof STREAM - 1;
  morsim__reqparser p;
  morsim__reqparser_init(&p, 0);
  int n = 0;
  morsim__request r;
  for (size_t i = 0; i < len; i++) {
    ck_assert_int_eq(morsim__reqparser_feed(&p, STREAM + i, 1), 0);
    while (morsim__reqparser_next(&p, &r)) copy_req(&got[n++], &r);
  }
  ck_assert_int_eq(n, nref);
  for (int i = 0; i < n; i++) assert_creq_eq(&got[i], &ref[i], "no compaction");
  morsim__reqparser_free(&p);
}
END_TEST

START_TEST(test_pending_tail) {
  morsim__reqparser p;
  morsim__reqparser_init(&p, 0);
  morsim__request r;
  ck_assert_int_eq(morsim__reqparser_feed(&p, "1 a b\n2 c", 9), 0);
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 1);
  US_VIEW_EQ(r.id, r.id_len, "1");
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 0);
  ck_assert_uint_eq(morsim__reqparser_pending(&p), 3);
  morsim__reqparser_compact(&p);
  ck_assert_uint_eq(morsim__reqparser_pending(&p), 3);
  ck_assert_int_eq(morsim__reqparser_feed(&p, " d\n", 3), 0);
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 1);
  ck_assert_int_eq(r.kind, MORSIM__REQ_CALL);
  US_VIEW_EQ(r.id, r.id_len, "2");
  US_VIEW_EQ(r.component, r.component_len, "c");
  US_VIEW_EQ(r.service, r.service_len, "d");
  ck_assert_uint_eq(morsim__reqparser_pending(&p), 0);
  morsim__reqparser_free(&p);
}
END_TEST

/* ------------------------------------------------------------ limits */

START_TEST(test_limit_detected_before_newline) {
  morsim__reqparser p;
  morsim__reqparser_init(&p, 0);
  morsim__request r;
  ck_assert_int_eq(morsim__reqparser_feed(&p, "big simulation list_robots ", 27), 0);
  char chunk[4096];
  memset(chunk, 'x', sizeof chunk);
  size_t fed = 27;
  int got = 0;
  while (fed < 3 * MORSIM__REQ_MAX_LINE) {
    ck_assert_int_eq(morsim__reqparser_feed(&p, chunk, sizeof chunk), 0);
    fed += sizeof chunk;
    got = morsim__reqparser_next(&p, &r);
    if (fed <= MORSIM__REQ_MAX_LINE) {
      ck_assert_msg(got == 0, "refused at %zu bytes, within the limit", fed);
    } else {
      /* the first read that takes the line over 64 KiB is refused, with no
       * newline in sight */
      ck_assert_msg(got == 1, "not refused at %zu bytes", fed);
      break;
    }
  }
  ck_assert_int_eq(got, 1);
  ck_assert_uint_lt(fed, MORSIM__REQ_MAX_LINE + sizeof chunk + 1);
  ck_assert_int_eq(r.kind, MORSIM__REQ_TOO_LONG);
  US_VIEW_EQ(r.id, r.id_len, "big");
  ck_assert_ptr_nonnull(r.error);
  ck_assert_msg(strncmp(r.error, "Malformed request!", 18) == 0, "%s", r.error);
  /* poisoned: nothing more comes out, not even complete requests */
  ck_assert_int_eq(morsim__reqparser_feed(&p, "\n1 simulation list_robots\n", 26), 0);
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 0);
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 0);
  morsim__reqparser_free(&p);
}
END_TEST

START_TEST(test_limit_exact_boundary) {
  /* a line of exactly 64 KiB (without its '\n') is accepted */
  size_t n = MORSIM__REQ_MAX_LINE;
  char *line = malloc(n + 2);
  ck_assert_ptr_nonnull(line);
  memcpy(line, "ok a b [", 8);
  memset(line + 8, '1', n - 9);
  line[n - 1] = ']';
  line[n] = '\n';
  morsim__reqparser p;
  morsim__reqparser_init(&p, 0);
  morsim__request r;
  /* all of it but the newline: still waiting, not refused */
  ck_assert_int_eq(morsim__reqparser_feed(&p, line, n), 0);
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 0);
  ck_assert_int_eq(morsim__reqparser_feed(&p, line + n, 1), 0);
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 1);
  ck_assert_int_eq(r.kind, MORSIM__REQ_CALL);
  US_VIEW_EQ(r.id, r.id_len, "ok");
  ck_assert_uint_eq(r.params_len, n - 7);
  morsim__reqparser_free(&p);
  free(line);
}
END_TEST

START_TEST(test_limit_one_over_with_newline_in_same_feed) {
  size_t n = MORSIM__REQ_MAX_LINE + 1;
  char *buf = malloc(n + 32);
  ck_assert_ptr_nonnull(buf);
  memcpy(buf, "over a b ", 9);
  memset(buf + 9, 'y', n - 9);
  memcpy(buf + n, "\n1 simulation list_robots\n", 26);
  morsim__reqparser p;
  morsim__reqparser_init(&p, 0);
  morsim__request r;
  ck_assert_int_eq(morsim__reqparser_feed(&p, buf, n + 26), 0);
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 1);
  ck_assert_int_eq(r.kind, MORSIM__REQ_TOO_LONG);
  US_VIEW_EQ(r.id, r.id_len, "over");
  ck_assert_msg(strncmp(r.error, "Malformed request!", 18) == 0, "%s", r.error);
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 0);
  morsim__reqparser_free(&p);
  free(buf);
}
END_TEST

START_TEST(test_small_limit_too_long_line) {
  /* a parser with a small limit: the refused line's id is still taken from
   * the line itself, and the following bytes are never parsed */
  morsim__reqparser p;
  morsim__reqparser_init(&p, 16);
  morsim__request r;
  static const char data[] = "abcdefghijklmnopqrstu b c\n1 simulation list_robots\n";
  ck_assert_int_eq(morsim__reqparser_feed(&p, data, sizeof data - 1), 0);
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 1);
  ck_assert_int_eq(r.kind, MORSIM__REQ_TOO_LONG);
  US_VIEW_EQ(r.id, r.id_len, "abcdefghijklmnopqrstu");
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 0);
  morsim__reqparser_free(&p);
}
END_TEST

START_TEST(test_small_limit_too_long_line_at_buffer_end) {
  /* The same with the refused line at the very end of the parser's buffer:
   * tokenising it must read only its own bytes (run under valgrind or ASan
   * to see an over-read past the allocation). */
  morsim__reqparser p;
  morsim__reqparser_init(&p, 16);
  morsim__request r;
  int n = 0;
  for (int i = 0; i < 678; i++) ck_assert_int_eq(morsim__reqparser_feed(&p, "1 a b\n", 6), 0);
  while (morsim__reqparser_next(&p, &r)) n++;
  ck_assert_int_eq(n, 678);
  ck_assert_int_eq(morsim__reqparser_feed(&p, "abcdefghijklmnopqrstu\n", 22), 0);
  ck_assert_uint_le(p.len, p.cap);
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 1);
  ck_assert_int_eq(r.kind, MORSIM__REQ_TOO_LONG);
  US_VIEW_EQ(r.id, r.id_len, "abcdefghijklmnopqrstu");
  /* every view lies inside the bytes that were fed */
  ck_assert_msg(r.id + r.id_len <= p.data + p.len, "id view runs past the buffered bytes");
  ck_assert_msg(r.component_len == 0 || r.component + r.component_len <= p.data + p.len,
                "component view runs past the buffered bytes");
  ck_assert_msg(r.params_len == 0 || r.params + r.params_len <= p.data + p.len,
                "params view runs past the buffered bytes");
  morsim__reqparser_free(&p);
}
END_TEST

START_TEST(test_limit_counts_only_the_current_line) {
  /* many short lines adding up to far more than 64 KiB are fine */
  morsim__reqparser p;
  morsim__reqparser_init(&p, 0);
  morsim__request r;
  const char *line = "1 simulation list_robots\n";
  size_t total = 0;
  int count = 0;
  while (total < 3 * MORSIM__REQ_MAX_LINE) {
    ck_assert_int_eq(morsim__reqparser_feed(&p, line, strlen(line)), 0);
    total += strlen(line);
    if (total % 7 == 0) {
      while (morsim__reqparser_next(&p, &r)) {
        ck_assert_int_eq(r.kind, MORSIM__REQ_CALL);
        count++;
      }
    }
  }
  while (morsim__reqparser_next(&p, &r)) {
    ck_assert_int_eq(r.kind, MORSIM__REQ_CALL);
    count++;
  }
  ck_assert_uint_eq((size_t)count, total / strlen(line));
  morsim__reqparser_free(&p);
}
END_TEST

static Suite *request_suite(void) {
  Suite *s = suite_create("request");
  TCase *tt = tcase_create("tokenise");
  tcase_add_test(tt, test_basic_call);
  tcase_add_test(tt, test_two_tokens_no_params);
  tcase_add_test(tt, test_strip_spaces_and_tabs);
  tcase_add_test(tt, test_crlf);
  tcase_add_test(tt, test_vertical_tab_formfeed_are_whitespace);
  tcase_add_test(tt, test_ascii_separators_are_whitespace);
  tcase_add_test(tt, test_params_keep_inner_text_stripped);
  tcase_add_test(tt, test_one_token_line);
  tcase_add_test(tt, test_empty_line);
  tcase_add_test(tt, test_cancel_forms);
  tcase_add_test(tt, test_cancel_extra_is_a_call);
  tcase_add_test(tt, test_not_quite_cancel);
  tcase_add_test(tt, test_id_and_component_only);
  tcase_add_test(tt, test_id_any_non_whitespace_run);
  tcase_add_test(tt, test_nul_bytes_are_ordinary_bytes);
  tcase_add_test(tt, test_views_point_into_the_line);
  suite_add_tcase(s, tt);

  TCase *tu = tcase_create("utf8");
  tcase_add_test(tu, test_utf8_validation);
  tcase_add_test(tu, test_invalid_utf8_request_is_malformed);
  suite_add_tcase(s, tu);

  TCase *ti = tcase_create("incremental");
  tcase_set_timeout(ti, 60);
  tcase_add_test(ti, test_several_requests_in_one_feed);
  tcase_add_test(ti, test_stream_in_one_feed_matches_reference);
  tcase_add_test(ti, test_every_split_offset_same_parse);
  tcase_add_test(ti, test_every_pair_of_split_offsets_same_parse);
  tcase_add_test(ti, test_one_byte_at_a_time);
  tcase_add_test(ti, test_one_byte_at_a_time_without_compaction);
  tcase_add_test(ti, test_pending_tail);
  suite_add_tcase(s, ti);

  TCase *tl = tcase_create("limits");
  tcase_add_test(tl, test_limit_detected_before_newline);
  tcase_add_test(tl, test_limit_exact_boundary);
  tcase_add_test(tl, test_limit_one_over_with_newline_in_same_feed);
  tcase_add_test(tl, test_small_limit_too_long_line);
  tcase_add_test(tl, test_small_limit_too_long_line_at_buffer_end);
  tcase_add_test(tl, test_limit_counts_only_the_current_line);
  suite_add_tcase(s, tl);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(request_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
