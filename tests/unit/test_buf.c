/* Unit tests for the byte buffers: lib/core/buf.c (the string builder every
 * layer shares: append, printf, consume, reserve, the sticky oom flag, free)
 * and the request parser's read buffer in lib/proto/request.c (growth,
 * compaction, the big-buffer mapping and its release after a long line). */
#include <check.h>
#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "core/buf.h"
#include "proto/request.h"
#include "unit_support.h"

/* The buffer holds exactly `text` (NUL-terminated, within its capacity). */
#define BUF_IS(b, text)                                                     \
  do {                                                                      \
    ck_assert_ptr_nonnull((b).data);                                        \
    US_VIEW_EQN((b).data, (b).len, (text), strlen(text));                   \
    ck_assert_msg((b).data[(b).len] == '\0', "not NUL-terminated");         \
    ck_assert_uint_lt((b).len, (b).cap);                                    \
  } while (0)

/* ------------------------------------------------------------ morsim__buf */

START_TEST(test_append_and_terminate) {
  morsim__buf b = MORSIM__BUF_INIT;
  morsim__buf_append(&b, "abc", 3);
  BUF_IS(b, "abc");
  morsim__buf_append(&b, "", 0);
  BUF_IS(b, "abc");
  morsim__buf_puts(&b, "de");
  morsim__buf_putc(&b, 'f');
  BUF_IS(b, "abcdef");
  /* NUL bytes are ordinary bytes */
  morsim__buf_append(&b, "g\0h", 3);
  US_VIEW_EQN(b.data, b.len, "abcdefg\0h", 9);
  ck_assert_int_eq(b.oom, 0);
  morsim__buf_free(&b);
}
END_TEST

START_TEST(test_empty_append_still_gives_a_string) {
  /* callers print data of a buffer they appended nothing to */
  morsim__buf b = MORSIM__BUF_INIT;
  morsim__buf_append(&b, NULL, 0);
  BUF_IS(b, "");
  morsim__buf_free(&b);
}
END_TEST

START_TEST(test_growth_keeps_content) {
  morsim__buf b = MORSIM__BUF_INIT;
  char expected[20001];
  for (int i = 0; i < 20000; i++) {
    expected[i] = (char)('a' + i % 26);
    /* putc on its fast path until the buffer is full, then through append */
    morsim__buf_putc(&b, expected[i]);
    ck_assert_uint_lt(b.len, b.cap);
  }
  expected[20000] = '\0';
  BUF_IS(b, expected);
  /* capacity doubles from 64: a power-of-two multiple of it, not much
   * more than needed */
  ck_assert_uint_eq(b.cap % 64, 0);
  ck_assert_uint_eq((b.cap / 64) & (b.cap / 64 - 1), 0);
  ck_assert_uint_le(b.cap, 2 * (b.len + 1));
  morsim__buf_free(&b);
}
END_TEST

static void vprintf_into(morsim__buf *b, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  morsim__buf_vprintf(b, fmt, ap);
  va_end(ap);
}

START_TEST(test_printf_short_and_long) {
  morsim__buf b = MORSIM__BUF_INIT;
  morsim__buf_printf(&b, "%d %s %.3f", 42, "x", 1.5);
  BUF_IS(b, "42 x 1.500");
  /* longer than the 256-byte stack buffer: formatted again in place */
  char big[1001];
  memset(big, 'q', 1000);
  big[1000] = '\0';
  morsim__buf_printf(&b, "[%s]", big);
  ck_assert_uint_eq(b.len, 10 + 1002);
  ck_assert_int_eq(memcmp(b.data, "42 x 1.500[", 11), 0);
  ck_assert_int_eq(memcmp(b.data + 11, big, 1000), 0);
  ck_assert_str_eq(b.data + 1011, "]");
  /* exactly at the stack buffer's edge: 255 and 256 bytes */
  morsim__buf_clear(&b);
  big[255] = '\0';
  morsim__buf_printf(&b, "%s", big);
  ck_assert_uint_eq(b.len, 255);
  big[255] = 'q';
  big[256] = '\0';
  morsim__buf_printf(&b, "%s", big);
  ck_assert_uint_eq(b.len, 511);
  ck_assert_uint_eq(strlen(b.data), 511);
  /* the va_list entry point */
  morsim__buf_clear(&b);
  vprintf_into(&b, "%s-%u", "v", 7u);
  BUF_IS(b, "v-7");
  morsim__buf_free(&b);
}
END_TEST

START_TEST(test_consume) {
  morsim__buf b = MORSIM__BUF_INIT;
  morsim__buf_puts(&b, "hello world");
  morsim__buf_consume(&b, 0);
  BUF_IS(b, "hello world");
  morsim__buf_consume(&b, 6);
  BUF_IS(b, "world");
  size_t cap = b.cap;
  morsim__buf_consume(&b, 5); /* all of it */
  BUF_IS(b, "");
  ck_assert_uint_eq(b.cap, cap); /* keeps its memory for the next batch */
  morsim__buf_puts(&b, "abc");
  morsim__buf_consume(&b, 99); /* more than held */
  BUF_IS(b, "");
  morsim__buf_free(&b);
  /* on a buffer that never held anything */
  morsim__buf e = MORSIM__BUF_INIT;
  morsim__buf_consume(&e, 3);
  ck_assert_ptr_null(e.data);
  ck_assert_uint_eq(e.len, 0);
}
END_TEST

START_TEST(test_reserve) {
  morsim__buf b = MORSIM__BUF_INIT;
  ck_assert_int_eq(morsim__buf_reserve(&b, 1000), 0);
  ck_assert_uint_ge(b.cap, 1001);
  ck_assert_uint_eq(b.len, 0);
  /* appends within the reservation do not move the data */
  char *at = b.data;
  for (int i = 0; i < 1000; i++) morsim__buf_putc(&b, 'r');
  ck_assert_ptr_eq(b.data, at);
  ck_assert_uint_eq(b.len, 1000);
  /* a reservation already met changes nothing */
  size_t cap = b.cap;
  ck_assert_int_eq(morsim__buf_reserve(&b, b.cap - b.len - 1), 0);
  ck_assert_uint_eq(b.cap, cap);
  morsim__buf_free(&b);
}
END_TEST

START_TEST(test_oom_is_sticky) {
  morsim__buf b = MORSIM__BUF_INIT;
  morsim__buf_puts(&b, "kept");
  /* a size that cannot be had (and whose doubling would overflow) */
  ck_assert_int_eq(morsim__buf_reserve(&b, SIZE_MAX - 8), MORSIM_ENOMEM);
  ck_assert_int_eq(b.oom, 1);
  BUF_IS(b, "kept");
  /* later writes are no-ops, even small ones that would fit */
  morsim__buf_puts(&b, "x");
  morsim__buf_putc(&b, 'y');
  morsim__buf_printf(&b, "%d", 1);
  morsim__buf_append(&b, "z", 1);
  ck_assert_int_eq(morsim__buf_reserve(&b, 1), MORSIM_ENOMEM);
  ck_assert_int_eq(b.oom, 1);
  /* putc's fast path would have room: it must still refuse */
  ck_assert_uint_gt(b.cap, b.len + 1);
  BUF_IS(b, "kept");
  /* free clears the flag: the buffer is usable again */
  morsim__buf_free(&b);
  ck_assert_int_eq(b.oom, 0);
  morsim__buf_puts(&b, "again");
  BUF_IS(b, "again");
  morsim__buf_free(&b);
}
END_TEST

START_TEST(test_free_and_clear) {
  morsim__buf b = MORSIM__BUF_INIT;
  morsim__buf_free(&b); /* never allocated */
  morsim__buf_puts(&b, "abc");
  morsim__buf_clear(&b);
  BUF_IS(b, "");
  morsim__buf_free(&b);
  ck_assert_ptr_null(b.data);
  ck_assert_uint_eq(b.len, 0);
  ck_assert_uint_eq(b.cap, 0);
  morsim__buf_free(&b); /* twice */
  morsim__buf_clear(&b); /* on nothing */
  ck_assert_ptr_null(b.data);
}
END_TEST

/* --------------------------------------------- the parser's read buffer */

/* 1 while the page holding `addr` is mapped in this process. */
static int mapped(const void *addr) {
  long page = sysconf(_SC_PAGESIZE);
  void *start = (void *)((uintptr_t)addr & ~((uintptr_t)page - 1));
  unsigned char vec[1];
  if (mincore(start, (size_t)page, vec) == 0) return 1;
  /* ENOMEM: nothing is mapped there */
  ck_assert_int_eq(errno, ENOMEM);
  return 0;
}

static void feed_bytes(morsim__reqparser *p, char c, size_t n) {
  char chunk[4096];
  memset(chunk, c, sizeof chunk);
  while (n) {
    size_t k = n < sizeof chunk ? n : sizeof chunk;
    ck_assert_int_eq(morsim__reqparser_feed(p, chunk, k), 0);
    n -= k;
  }
}

START_TEST(test_parser_grows_by_doubling) {
  morsim__reqparser p;
  morsim__reqparser_init(&p, 0);
  ck_assert_uint_eq(p.max_line, MORSIM__REQ_MAX_LINE);
  ck_assert_ptr_null(p.data);
  ck_assert_int_eq(morsim__reqparser_feed(&p, "1 a b", 5), 0);
  ck_assert_uint_eq(p.cap, 4096);
  ck_assert_int_eq(p.mapped, 0);
  feed_bytes(&p, 'x', 10000);
  ck_assert_uint_eq(p.len, 10005);
  ck_assert_uint_eq(p.cap, 16384);
  ck_assert_int_eq(p.mapped, 0);
  ck_assert_int_eq(memcmp(p.data, "1 a bxxx", 8), 0);
  ck_assert_int_eq(p.data[10004], 'x');
  /* space() gives at least what was asked, right after the held bytes */
  char *dst;
  size_t room = morsim__reqparser_space(&p, 100000, &dst);
  ck_assert_uint_ge(room, 100000);
  ck_assert_ptr_eq(dst, p.data + p.len);
  ck_assert_int_eq(memcmp(p.data, "1 a bxxx", 8), 0);
  morsim__reqparser_free(&p);
  ck_assert_ptr_null(p.data);
  ck_assert_uint_eq(p.cap, 0);
}
END_TEST

START_TEST(test_parser_compacts_before_growing) {
  morsim__reqparser p;
  morsim__reqparser_init(&p, 0);
  /* 4000 bytes of complete lines and a partial one */
  for (int i = 0; i < 400; i++) ck_assert_int_eq(morsim__reqparser_feed(&p, "1 c s [1]\n", 10), 0);
  ck_assert_int_eq(morsim__reqparser_feed(&p, "2 c t", 5), 0);
  ck_assert_uint_eq(p.cap, 4096);
  morsim__request r;
  for (int i = 0; i < 400; i++) {
    ck_assert_int_eq(morsim__reqparser_next(&p, &r), 1);
    ck_assert_int_eq(r.kind, MORSIM__REQ_CALL);
  }
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 0);
  ck_assert_uint_eq(morsim__reqparser_pending(&p), 5);
  /* asking for more room than is left after the tail drops the parsed
   * lines instead of growing */
  char *dst;
  size_t room = morsim__reqparser_space(&p, 2000, &dst);
  ck_assert_uint_eq(p.cap, 4096);
  ck_assert_uint_eq(p.start, 0);
  ck_assert_uint_eq(p.len, 5);
  ck_assert_uint_eq(room, 4096 - 5);
  memcpy(dst, " [2]\n", 5);
  morsim__reqparser_commit(&p, 5);
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 1);
  US_VIEW_EQ(r.id, r.id_len, "2");
  US_VIEW_EQ(r.service, r.service_len, "t");
  US_VIEW_EQ(r.params, r.params_len, "[2]");
  /* compact() after the batch leaves an empty, still allocated buffer */
  morsim__reqparser_compact(&p);
  ck_assert_uint_eq(p.len, 0);
  ck_assert_uint_eq(p.start, 0);
  ck_assert_ptr_nonnull(p.data);
  ck_assert_uint_eq(p.cap, 4096);
  morsim__reqparser_free(&p);
}
END_TEST

START_TEST(test_parser_big_buffer_is_mapped_and_released) {
  morsim__reqparser p;
  morsim__reqparser_init(&p, 1 << 20);
  feed_bytes(&p, 'L', 100 << 10);
  /* under 256 KiB: the heap's */
  ck_assert_int_eq(p.mapped, 0);
  ck_assert_uint_eq(p.cap, 128u << 10);
  feed_bytes(&p, 'L', 200 << 10);
  /* from 256 KiB: a mapping of its own, the bytes carried over */
  ck_assert_int_eq(p.mapped, 1);
  ck_assert_uint_eq(p.cap, 512u << 10);
  ck_assert_uint_eq(p.len, 300u << 10);
  ck_assert_int_eq(p.data[0], 'L');
  ck_assert_int_eq(p.data[p.len - 1], 'L');
  /* growing a mapping maps anew and unmaps the old one */
  char *old = p.data;
  feed_bytes(&p, 'L', 300 << 10);
  ck_assert_int_eq(p.mapped, 1);
  ck_assert_uint_eq(p.cap, 1024u << 10);
  ck_assert_ptr_ne(p.data, old);
  ck_assert_int_eq(mapped(old), 0);
  ck_assert_int_eq(p.data[(300u << 10)], 'L');

  /* the long line ends; once it is parsed the mapping goes back */
  ck_assert_int_eq(morsim__reqparser_feed(&p, "\n", 1), 0);
  const char *line;
  size_t len;
  ck_assert_int_eq(morsim__reqparser_next_line(&p, &line, &len), 1);
  ck_assert_uint_eq(len, 600u << 10);
  old = p.data;
  ck_assert_int_eq(mapped(old), 1);
  morsim__reqparser_compact(&p);
  ck_assert_ptr_null(p.data);
  ck_assert_uint_eq(p.cap, 0);
  ck_assert_int_eq(p.mapped, 0);
  ck_assert_int_eq(mapped(old), 0);
  /* and the next short line is back on the heap */
  ck_assert_int_eq(morsim__reqparser_feed(&p, "1 c s\n", 6), 0);
  ck_assert_uint_eq(p.cap, 4096);
  ck_assert_int_eq(p.mapped, 0);
  morsim__request r;
  ck_assert_int_eq(morsim__reqparser_next(&p, &r), 1);
  ck_assert_int_eq(r.kind, MORSIM__REQ_CALL);
  morsim__reqparser_free(&p);
}
END_TEST

START_TEST(test_parser_mapping_kept_while_a_tail_remains) {
  /* a buffer is released only when empty: a partial line after the long
   * one keeps it (and its bytes) */
  morsim__reqparser p;
  morsim__reqparser_init(&p, 1 << 20);
  feed_bytes(&p, 'L', 300 << 10);
  ck_assert_int_eq(p.mapped, 1);
  ck_assert_int_eq(morsim__reqparser_feed(&p, "\n1 c", 4), 0);
  const char *line;
  size_t len;
  ck_assert_int_eq(morsim__reqparser_next_line(&p, &line, &len), 1);
  ck_assert_int_eq(morsim__reqparser_next_line(&p, &line, &len), 0);
  morsim__reqparser_compact(&p);
  ck_assert_int_eq(p.mapped, 1);
  ck_assert_uint_eq(p.len, 3);
  ck_assert_int_eq(memcmp(p.data, "1 c", 3), 0);
  /* freeing unmaps it */
  char *old = p.data;
  morsim__reqparser_free(&p);
  ck_assert_int_eq(mapped(old), 0);
  ck_assert_ptr_null(p.data);
  ck_assert_int_eq(p.mapped, 0);
}
END_TEST

START_TEST(test_parser_small_buffer_kept_when_empty) {
  /* a buffer up to 256 KiB (the first mapped size) stays for the next
   * reads */
  morsim__reqparser p;
  morsim__reqparser_init(&p, 1 << 20);
  feed_bytes(&p, 'x', 200 << 10);
  ck_assert_int_eq(morsim__reqparser_feed(&p, "\n", 1), 0);
  const char *line;
  size_t len;
  ck_assert_int_eq(morsim__reqparser_next_line(&p, &line, &len), 1);
  ck_assert_uint_eq(p.cap, 256u << 10);
  morsim__reqparser_compact(&p);
  ck_assert_ptr_nonnull(p.data);
  ck_assert_uint_eq(p.cap, 256u << 10);
  ck_assert_uint_eq(p.len, 0);
  morsim__reqparser_free(&p);
}
END_TEST

static Suite *buf_suite(void) {
  Suite *s = suite_create("buf");
  TCase *tb = tcase_create("buf");
  tcase_add_test(tb, test_append_and_terminate);
  tcase_add_test(tb, test_empty_append_still_gives_a_string);
  tcase_add_test(tb, test_growth_keeps_content);
  tcase_add_test(tb, test_printf_short_and_long);
  tcase_add_test(tb, test_consume);
  tcase_add_test(tb, test_reserve);
  tcase_add_test(tb, test_oom_is_sticky);
  tcase_add_test(tb, test_free_and_clear);
  suite_add_tcase(s, tb);
  TCase *tp = tcase_create("parser");
  tcase_add_test(tp, test_parser_grows_by_doubling);
  tcase_add_test(tp, test_parser_compacts_before_growing);
  tcase_add_test(tp, test_parser_big_buffer_is_mapped_and_released);
  tcase_add_test(tp, test_parser_mapping_kept_while_a_tail_remains);
  tcase_add_test(tp, test_parser_small_buffer_kept_when_empty);
  suite_add_tcase(s, tp);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(buf_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
