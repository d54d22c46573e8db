/* The sender thread (lib/net/sender.c) and the reused stream lines
 * (conn.c: morsim__line_new), issue 13. Real loopback sockets. */
#include <arpa/inet.h>
#include <check.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "morsim/morsim.h"
#include "net/net.h"
#include "world/world.h"
#include "socket_support.h"
#include "unit_support.h"

/* ------------------------------------------------------- reused lines */

START_TEST(a_stream_reuses_its_line) {
  morsim__stream s;
  memset(&s, 0, sizeof s);
  morsim__line *a = morsim__line_new(&s, "abc\n", 4);
  ck_assert_ptr_nonnull(a);
  ck_assert_uint_eq(a->len, 4);
  ck_assert_int_eq(memcmp(a->data, "abc\n", 4), 0);
  /* a second reader's reference: the line stays until both are gone */
  __atomic_add_fetch(&a->refs, 1, __ATOMIC_RELAXED);
  morsim__line_unref(a);
  ck_assert_ptr_null(s.spare);
  morsim__line_unref(a);
  ck_assert_ptr_nonnull(s.spare);
  /* the next line of the stream is the same memory, with the new text */
  morsim__line *b = morsim__line_new(&s, "defgh\n", 6);
  ck_assert_ptr_eq(b, a);
  ck_assert_ptr_null(s.spare);
  ck_assert_uint_eq(b->len, 6);
  ck_assert_int_eq(memcmp(b->data, "defgh\n", 6), 0);
  /* two lines alive at once: the second is a new one */
  morsim__line *c = morsim__line_new(&s, "x\n", 2);
  ck_assert_ptr_ne(c, b);
  morsim__line_unref(b);
  morsim__line_unref(c); /* the spare slot keeps one; the other is freed */
  ck_assert_ptr_nonnull(s.spare);
  /* a line bigger than the spare: the spare goes, a big one comes */
  char big[5000];
  memset(big, 'y', sizeof big);
  morsim__line *d = morsim__line_new(&s, big, sizeof big);
  ck_assert_ptr_nonnull(d);
  ck_assert_uint_eq(d->len, sizeof big);
  ck_assert_int_eq(memcmp(d->data, big, sizeof big), 0);
  morsim__line_unref(d);
  /* ... and is reused for a small one */
  morsim__line *e = morsim__line_new(&s, "z\n", 2);
  ck_assert_ptr_eq(e, d);
  morsim__line_unref(e);
  free(s.spare);
  /* no stream: a plain line, freed by its last reference */
  morsim__line *f = morsim__line_new(NULL, "q\n", 2);
  ck_assert_ptr_nonnull(f);
  morsim__line_unref(f);
  /* a line made with malloc elsewhere (refs = 1) is freed, not pooled */
  morsim__line *g = malloc(sizeof *g + 2);
  g->refs = 1;
  g->len = 2;
  memcpy(g->data, "r\n", 2);
  morsim__line_unref(g);
}
END_TEST

/* ------------------------------------------------------ sender thread */

/* A port the kernel has free now, below 60000 (never 4000, 6000, 60000+). */
/* Reads until `want` whole lines are in buf (or 5 s pass); returns how many. */
static int read_lines(int fd, char *buf, size_t cap, size_t *len, int want) {
  int lines = 0;
  for (size_t i = 0; i < *len; i++) lines += buf[i] == '\n';
  while (lines < want) {
    struct pollfd p = {.fd = fd, .events = POLLIN};
    if (poll(&p, 1, 5000) <= 0) break;
    ssize_t n = read(fd, buf + *len, cap - 1 - *len);
    if (n <= 0) break;
    for (ssize_t i = 0; i < n; i++) lines += buf[*len + (size_t)i] == '\n';
    *len += (size_t)n;
  }
  buf[*len] = '\0';
  return lines;
}

static void *runner(void *arg) {
  morsim_world *w = arg;
  intptr_t rc = morsim_world_run(w);
  return (void *)rc;
}

/* morsim_world_run on a thread of its own for about `us` microseconds. */
static void run_for(morsim_world *w, useconds_t us) {
  pthread_t t;
  pthread_create(&t, NULL, runner, w);
  usleep(us);
  ck_assert_int_eq(morsim_world_stop_async(w), 0);
  void *rc;
  pthread_join(t, &rc);
  ck_assert_int_eq((intptr_t)rc, 0);
}

/* Lines go out on the sender thread in morsim_world_run; after the run,
 * a polled world still gets its manual steps' lines to the same reader
 * (handed to the sender, which lives until the world is freed), whole and
 * in order, and nothing during a step itself. */
START_TEST(run_then_poll_keeps_the_reader) {
  unsetenv("MORSIM_SENDER_THREAD");
  morsim_world *w = NULL;
  ck_assert_int_eq(morsim_world_new(&w), 0);
  morsim_world_set_log_level(w, MORSIM_LOG_ERROR);
  ck_assert_int_eq(morsim_world_set_service_port(w, us_free_port()), 0);
  ck_assert_int_eq(morsim_world_set_relative_time(w, 1), 0);
  ck_assert_int_eq(morsim_world_set_time_strategy(w, MORSIM_TIME_FAST), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add_stream(w, "robot.pose", us_free_port()), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  int port = morsim_world_stream_port(w, "robot.pose");
  ck_assert_int_gt(port, 0);
  ck_assert_int_lt(port, 60000);
  pthread_t t;
  pthread_create(&t, NULL, runner, w);
  int fd = us_connect(port);
  static char buf[1 << 16];
  size_t len = 0;
  ck_assert_int_ge(read_lines(fd, buf, sizeof buf, &len, 5), 5);
  ck_assert_ptr_nonnull(w->net->sender); /* the run used the sender thread */
  ck_assert_int_eq(morsim_world_stop_async(w), 0);
  void *rc;
  pthread_join(t, &rc);
  ck_assert_int_eq((intptr_t)rc, 0);
  ck_assert_ptr_nonnull(w->net->sender);
  /* drain what the run sent */
  usleep(100000);
  len = 0;
  read_lines(fd, buf, sizeof buf, &len, 0);
  for (;;) {
    struct pollfd p = {.fd = fd, .events = POLLIN};
    if (poll(&p, 1, 200) <= 0) break;
    ssize_t n = read(fd, buf, sizeof buf - 1);
    if (n <= 0) break;
  }
  /* manual steps: nothing leaves during the step, everything at the poll */
  double t0 = morsim_world_time(w);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  struct pollfd p = {.fd = fd, .events = POLLIN};
  ck_assert_int_eq(poll(&p, 1, 100), 0);
  ck_assert_int_eq(morsim_world_poll(w), 0);
  len = 0;
  ck_assert_int_eq(read_lines(fd, buf, sizeof buf, &len, 1), 1);
  ck_assert_int_eq(buf[len - 1], '\n');
  double ts = strtod(strstr(buf, "\"timestamp\": ") + 13, NULL);
  ck_assert_double_eq_tol(ts, t0 + 1.0 / 60.0, 1e-9);
  for (int k = 2; k <= 4; k++) {
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    ck_assert_int_eq(morsim_world_poll(w), 0);
    len = 0;
    ck_assert_int_eq(read_lines(fd, buf, sizeof buf, &len, 1), 1);
    ts = strtod(strstr(buf, "\"timestamp\": ") + 13, NULL);
    ck_assert_double_eq_tol(ts, t0 + k / 60.0, 1e-9);
  }
  close(fd);
  morsim_world_free(w);
}
END_TEST

/* The lines the sender thread holds for a reader count in the world's
 * memory budget: a reader that never reads holds its newest line and the
 * rest of the one in flight there (its libuv queue is empty), which is
 * what it is charged, and over the budget it is the one dropped. */
START_TEST(sender_held_lines_count_in_the_budget) {
  unsetenv("MORSIM_SENDER_THREAD");
  static us_log logs;
  memset(&logs, 0, sizeof logs);
  morsim_world *w = NULL;
  ck_assert_int_eq(morsim_world_new(&w), 0);
  morsim_world_set_log_callback(w, us_log_fn, &logs);
  morsim_world_set_log_level(w, MORSIM_LOG_WARNING);
  ck_assert_int_eq(morsim_world_set_service_port(w, us_free_port()), 0);
  ck_assert_int_eq(morsim_world_set_time_strategy(w, MORSIM_TIME_FAST), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add_stream(w, "robot.pose", us_free_port()), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  morsim__net *n = w->net;
  /* A reader with a small receive buffer that never reads. */
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  int rcv = 4096;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcv, sizeof rcv);
  struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)morsim_world_stream_port(w, "robot.pose"))};
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ck_assert_int_eq(connect(fd, (struct sockaddr *)&a, sizeof a), 0);
  /* Runs until the sender holds lines for it (its socket is full). */
  morsim__conn *c = NULL;
  for (int round = 0; round < 100 && !(c && c->tx && morsim__sender_held(c) > 0); round++) {
    run_for(w, 50000);
    c = NULL;
    for (int i = 0; i < n->nslots; i++)
      if (n->slots[i] && n->slots[i]->kind == CONN_STREAM) c = n->slots[i];
  }
  ck_assert_ptr_nonnull(c);
  ck_assert_ptr_nonnull(c->tx);
  size_t held = morsim__sender_held(c);
  ck_assert_uint_gt(held, 0);
  ck_assert_uint_eq(uv_stream_get_write_queue_size((uv_stream_t *)&c->tcp), 0);
  morsim__conn_account(c);
  ck_assert_uint_ge(c->charged, held);
  size_t sum = 0;
  for (int i = 0; i < n->nslots; i++)
    if (n->slots[i]) sum += n->slots[i]->charged;
  ck_assert_uint_eq(n->mem_used, sum);
  /* Within the budget: kept. Over it: dropped, saying so. */
  int before = n->nconns;
  morsim__net_check_budget(n);
  ck_assert_int_eq(n->nconns, before);
  size_t charged = c->charged;
  w->memory_budget = sum - 1; /* white box: the setter is for before start */
  morsim__net_check_budget(n);
  ck_assert_int_eq(n->nconns, before - 1);
  ck_assert_msg(strstr(logs.last, "reached: dropping stream client"), "%s", logs.last);
  ck_assert_uint_eq(n->mem_used, sum - charged);
  close(fd);
  morsim_world_free(w);
}
END_TEST

/* MORSIM_SENDER_THREAD=0, and time sync: no sender thread. */
START_TEST(no_sender_when_turned_off_or_synced) {
  for (int variant = 0; variant < 2; variant++) {
    if (variant == 0) setenv("MORSIM_SENDER_THREAD", "0", 1);
    else unsetenv("MORSIM_SENDER_THREAD");
    morsim_world *w = NULL;
    ck_assert_int_eq(morsim_world_new(&w), 0);
    morsim_world_set_log_level(w, MORSIM_LOG_ERROR);
    ck_assert_int_eq(morsim_world_set_service_port(w, us_free_port()), 0);
    ck_assert_int_eq(morsim_world_set_time_strategy(w, MORSIM_TIME_FAST), 0);
    if (variant == 1) ck_assert_int_eq(morsim_world_set_time_sync(w, 1, us_free_port()), 0);
    ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
    ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
    ck_assert_int_eq(morsim_component_add_stream(w, "robot.pose", us_free_port()), 0);
    ck_assert_int_eq(morsim_world_start(w), 0);
    run_for(w, 100000);
    ck_assert_ptr_null(w->net->sender);
    morsim_world_free(w);
  }
  unsetenv("MORSIM_SENDER_THREAD");
}
END_TEST

int main(void) {
  Suite *s = suite_create("sender");
  TCase *tc = tcase_create("sender");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, a_stream_reuses_its_line);
  tcase_add_test(tc, run_then_poll_keeps_the_reader);
  tcase_add_test(tc, no_sender_when_turned_off_or_synced);
  tcase_add_test(tc, sender_held_lines_count_in_the_budget);
  suite_add_tcase(s, tc);
  SRunner *r = srunner_create(s);
  srunner_run_all(r, CK_NORMAL);
  int failed = srunner_ntests_failed(r);
  srunner_free(r);
  return failed ? 1 : 0;
}
