/* Unit tests for the connection layer (lib/net/conn.c and the service
 * reader's backpressure): the id table and its generations, lookups of
 * stale ids, the connection limit, the memory accounting and the budget's
 * enforcement, the pause and resume thresholds of a client that does not
 * read, TCP_NOTSENT_LOWAT on a stream reader, and what a slow stream reader
 * is charged.
 *
 * Everything runs over real loopback sockets to a world started on port 0
 * and driven by hand (morsim_world_step, morsim_world_poll); stream ports
 * are free ports the OS picked, never MORSE's. */
#include <arpa/inet.h>
#include <check.h>
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "net/net.h"
#include "unit_support.h"
#include "world/world.h"
#include "socket_support.h"

/* ------------------------------------------------------------ helpers */

static us_log logs;

/* A port nothing listens on now (the OS's pick), for stream hints. */
/* An ATRV with a Pose (streamed, services) and a MotionVW (streamed), and a
 * Waypoint with services (its get_properties answer is over 1 KiB). Not
 * started. */
static morsim_world *conn_world(void) {
  morsim_world *w = us_world_new(1);
  memset(&logs, 0, sizeof logs);
  ck_assert_int_eq(morsim_world_set_log_callback(w, us_log_fn, &logs), 0);
  ck_assert_int_eq(morsim_world_set_log_level(w, MORSIM_LOG_WARNING), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add_stream(w, "robot.pose", us_free_port()), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_stream(w, "robot.motion", us_free_port()), 0);
  ck_assert_int_eq(morsim_component_add(w, "Waypoint", "robot.wp"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.wp"), 0);
  return w;
}

static void start(morsim_world *w) {
  ck_assert_msg(morsim_world_start(w) == 0, "start: %s", morsim_world_errmsg(w));
  ck_assert_ptr_nonnull(w->net);
}

/* A client socket connected to `port`, non-blocking; `rcvbuf` > 0 sets its
 * receive buffer first. */
static int connect_to(int port, int rcvbuf) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  ck_assert_int_ge(fd, 0);
  if (rcvbuf > 0) ck_assert_int_eq(setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf), 0);
  struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ck_assert_int_eq(connect(fd, (struct sockaddr *)&a, sizeof a), 0);
  ck_assert_int_eq(fcntl(fd, F_SETFL, O_NONBLOCK), 0);
  return fd;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Polls the world until `cond` holds, for at most 5 s of wall time. */
#define POLL_UNTIL(w, cond)                                                   \
  do {                                                                        \
    double until_ = now_s() + 5.0;                                            \
    while (!(cond)) {                                                         \
      ck_assert_msg(now_s() < until_, "timed out waiting for %s", #cond);     \
      ck_assert_int_eq(morsim_world_poll(w), 0);                              \
      usleep(500);                                                            \
    }                                                                         \
  } while (0)

/* Polls `rounds` times with short sleeps, for what must not happen. */
static void poll_for(morsim_world *w, int rounds) {
  for (int i = 0; i < rounds; i++) {
    ck_assert_int_eq(morsim_world_poll(w), 0);
    usleep(1000);
  }
}

/* The `k`th live connection of `kind`, in slot order (NULL: none). */
static morsim__conn *nth_conn(morsim__net *n, morsim__conn_kind kind, int k) {
  for (int i = 0; i < n->nslots; i++) {
    morsim__conn *c = n->slots[i];
    if (c && !c->closing && c->kind == kind && k-- == 0) return c;
  }
  return NULL;
}

/* Writes all of `data`, polling while the socket is full. 0, or -1 when
 * the world closed the connection meanwhile. */
static int write_all(morsim_world *w, int fd, const char *data, size_t len) {
  double until = now_s() + 5.0;
  while (len) {
    ssize_t k = write(fd, data, len);
    if (k > 0) {
      data += k;
      len -= (size_t)k;
      continue;
    }
    if (k < 0 && (errno == EPIPE || errno == ECONNRESET)) return -1;
    ck_assert_msg(k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK), "write: %s", strerror(errno));
    ck_assert_msg(now_s() < until, "timed out writing");
    ck_assert_int_eq(morsim_world_poll(w), 0);
    usleep(200);
  }
  return 0;
}

/* Reads what the socket has; returns the byte count, 0 on EOF, -1 when
 * nothing is there now. */
static ssize_t read_some(int fd, char *buf, size_t len) {
  ssize_t k = read(fd, buf, len);
  if (k < 0) {
    ck_assert_msg(errno == EAGAIN || errno == EWOULDBLOCK || errno == ECONNRESET, "read: %s",
                  strerror(errno));
    return errno == ECONNRESET ? 0 : -1;
  }
  return k;
}

/* Reads until EOF (polling meanwhile) into buf; returns the bytes read. */
static size_t read_to_eof(morsim_world *w, int fd, char *buf, size_t len) {
  size_t got = 0;
  double until = now_s() + 5.0;
  for (;;) {
    ssize_t k = read_some(fd, buf + got, len - 1 - got);
    if (k == 0) break;
    if (k > 0) {
      got += (size_t)k;
      ck_assert_uint_lt(got, len - 1);
      continue;
    }
    ck_assert_msg(now_s() < until, "timed out waiting for EOF");
    ck_assert_int_eq(morsim_world_poll(w), 0);
    usleep(500);
  }
  buf[got] = '\0';
  return got;
}

/* ----------------------------------------------------------- the table */

START_TEST(test_ids_carry_slot_and_generation) {
  morsim_world *w = conn_world();
  start(w);
  morsim__net *n = w->net;
  int port = morsim_world_service_port(w);

  int a = connect_to(port, 0);
  POLL_UNTIL(w, n->nconns == 1);
  morsim__conn *ca = nth_conn(n, CONN_SERVICE, 0);
  ck_assert_ptr_nonnull(ca);
  uint64_t id_a = ca->id;
  uint32_t slot = (uint32_t)(id_a & 0xffffffffu);
  ck_assert_uint_eq(id_a >> 32, 1); /* generations start at 1: id 0 is no one */
  ck_assert_ptr_eq(n->slots[slot], ca);
  ck_assert_ptr_eq(morsim__conn_get(n, id_a), ca);
  ck_assert_ptr_null(morsim__conn_get(n, 0));
  ck_assert_ptr_null(morsim__conn_get(n, id_a + (1ull << 32))); /* a later generation */
  ck_assert_ptr_null(morsim__conn_get(n, ((uint64_t)1 << 32) | (uint32_t)n->nslots));
  ck_assert_ptr_null(morsim__conn_get(n, ((uint64_t)1 << 32) | 0xffffffffu));
  ck_assert_ptr_null(morsim__conn_get(NULL, id_a));

  /* the client leaves: its id goes stale, the slot's generation moves on */
  close(a);
  POLL_UNTIL(w, n->nconns == 0);
  ck_assert_ptr_null(morsim__conn_get(n, id_a));
  ck_assert_ptr_null(n->slots[slot]);
  ck_assert_uint_eq(n->gens[slot], 2);
  ck_assert_int_eq(n->nfree, 1);

  /* the next client takes the freed slot under the new generation */
  int b = connect_to(port, 0);
  POLL_UNTIL(w, n->nconns == 1);
  morsim__conn *cb = nth_conn(n, CONN_SERVICE, 0);
  ck_assert_ptr_nonnull(cb);
  ck_assert_uint_eq(cb->id, ((uint64_t)2 << 32) | slot);
  ck_assert_ptr_eq(morsim__conn_get(n, cb->id), cb);
  ck_assert_ptr_null(morsim__conn_get(n, id_a)); /* the old id does not reach the new client */
  ck_assert_int_eq(n->nfree, 0);

  /* a connection being closed is gone for lookups at once, before libuv
   * has finished closing it */
  uint64_t id_b = cb->id;
  morsim__conn_close(cb);
  ck_assert_ptr_null(morsim__conn_get(n, id_b));
  ck_assert_int_eq(n->nconns, 0);
  char buf[64];
  ck_assert_uint_eq(read_to_eof(w, b, buf, sizeof buf), 0);
  close(b);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_table_grows_and_reuses_slots) {
  morsim_world *w = conn_world();
  start(w);
  morsim__net *n = w->net;
  int port = morsim_world_service_port(w);
  enum { N = 70 }; /* past the table's first 64 slots */
  int fds[N];
  for (int i = 0; i < N; i++) fds[i] = connect_to(port, 0);
  POLL_UNTIL(w, n->nconns == N);
  ck_assert_int_ge(n->capslots, N);
  uint64_t ids[N];
  for (int i = 0; i < N; i++) {
    morsim__conn *c = nth_conn(n, CONN_SERVICE, i);
    ck_assert_ptr_nonnull(c);
    ids[i] = c->id;
    ck_assert_ptr_eq(morsim__conn_get(n, c->id), c);
    for (int j = 0; j < i; j++) ck_assert_uint_ne(ids[j], ids[i]);
  }
  /* every one answers on its own connection */
  for (int i = 0; i < N; i++) {
    char req[32];
    snprintf(req, sizeof req, "c%d time now\n", i);
    ck_assert_int_eq(write_all(w, fds[i], req, strlen(req)), 0);
  }
  for (int i = 0; i < N; i++) {
    char buf[64], want[16];
    ssize_t k = -1;
    double until = now_s() + 5.0;
    while ((k = read_some(fds[i], buf, sizeof buf - 1)) < 0) {
      ck_assert(now_s() < until);
      ck_assert_int_eq(morsim_world_poll(w), 0);
    }
    buf[k] = '\0';
    snprintf(want, sizeof want, "c%d SUCCESS", i);
    ck_assert_msg(strncmp(buf, want, strlen(want)) == 0, "client %d got '%s'", i, buf);
  }
  for (int i = 0; i < N; i++) close(fds[i]);
  POLL_UNTIL(w, n->nconns == 0);
  ck_assert_int_eq(n->nfree, N);
  for (int i = 0; i < N; i++) ck_assert_ptr_null(morsim__conn_get(n, ids[i]));
  morsim_world_free(w);
}
END_TEST

START_TEST(test_connection_limit) {
  morsim_world *w = conn_world();
  ck_assert_int_eq(morsim_world_set_max_connections(w, 2), 0);
  start(w);
  morsim__net *n = w->net;
  int port = morsim_world_service_port(w);
  int a = connect_to(port, 0), b = connect_to(port, 0);
  POLL_UNTIL(w, n->nconns == 2);
  int c = connect_to(port, 0);
  char buf[256];
  read_to_eof(w, c, buf, sizeof buf);
  ck_assert_str_eq(buf, " FAILED \"Connection refused: the simulator's connection limit is reached\"\n");
  ck_assert_int_eq(n->nconns, 2);
  ck_assert_ptr_nonnull(strstr(logs.last, "limit of 2 connections"));
  /* the slot it was given went back to the free list */
  ck_assert_int_eq(n->nfree, 1);
  /* the two admitted still work, and one leaving makes room */
  ck_assert_int_eq(write_all(w, a, "1 time now\n", 11), 0);
  POLL_UNTIL(w, read_some(a, buf, sizeof buf) > 0);
  close(b);
  POLL_UNTIL(w, n->nconns == 1);
  int d = connect_to(port, 0);
  POLL_UNTIL(w, n->nconns == 2);
  ck_assert_int_eq(write_all(w, d, "2 time now\n", 11), 0);
  ssize_t k;
  POLL_UNTIL(w, (k = read_some(d, buf, sizeof buf - 1)) > 0);
  buf[k] = '\0';
  ck_assert_msg(strncmp(buf, "2 SUCCESS", 9) == 0, "%s", buf);
  close(a);
  close(c);
  close(d);
  morsim_world_free(w);
}
END_TEST

/* --------------------------------------------------- memory accounting */

/* The world's total is the sum of what its connections are charged. */
static void assert_total_is_sum(morsim__net *n) {
  size_t sum = 0;
  for (int i = 0; i < n->nslots; i++)
    if (n->slots[i]) sum += n->slots[i]->charged;
  ck_assert_uint_eq(n->mem_used, sum);
}

START_TEST(test_partial_input_is_charged) {
  morsim_world *w = conn_world();
  start(w);
  morsim__net *n = w->net;
  int s = connect_to(morsim_world_service_port(w), 0);
  int m = connect_to(morsim_world_stream_port(w, "robot.motion"), 0);
  POLL_UNTIL(w, n->nconns == 2);
  morsim__conn *cs = nth_conn(n, CONN_SERVICE, 0), *cm = nth_conn(n, CONN_STREAM, 0);
  ck_assert_ptr_nonnull(cs);
  ck_assert_ptr_nonnull(cm);
  ck_assert_uint_eq(n->mem_used, 0);

  /* an unfinished request and an unfinished stream line are held */
  ck_assert_int_eq(write_all(w, s, "1 time no", 9), 0);
  ck_assert_int_eq(write_all(w, m, "{\"v\": 1.0, ", 11), 0);
  POLL_UNTIL(w, cs->charged == 9 && cm->charged == 11);
  ck_assert_uint_eq(n->mem_used, 20);
  assert_total_is_sum(n);

  /* finished, answered and sent: nothing is held */
  ck_assert_int_eq(write_all(w, s, "w\n", 2), 0);
  ck_assert_int_eq(write_all(w, m, "\"w\": 0.0}\n", 10), 0);
  POLL_UNTIL(w, cs->charged == 0 && cm->charged == 0);
  ck_assert_uint_eq(n->mem_used, 0);
  char buf[64];
  ssize_t k;
  POLL_UNTIL(w, (k = read_some(s, buf, sizeof buf - 1)) > 0);
  buf[k] = '\0';
  ck_assert_msg(strncmp(buf, "1 SUCCESS", 9) == 0, "%s", buf);

  /* a connection that leaves takes its charge with it */
  ck_assert_int_eq(write_all(w, m, "{\"v\"", 4), 0);
  POLL_UNTIL(w, cm->charged == 4);
  ck_assert_uint_eq(n->mem_used, 4);
  close(m);
  POLL_UNTIL(w, n->nconns == 1);
  ck_assert_uint_eq(n->mem_used, 0);
  close(s);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_budget_drops_the_biggest_holder) {
  morsim_world *w = conn_world();
  ck_assert_int_eq(morsim_world_set_memory_budget(w, 1u << 20), 0);
  start(w);
  morsim__net *n = w->net;
  int port = morsim_world_stream_port(w, "robot.motion");
  int big = connect_to(port, 0), small = connect_to(port, 0);
  POLL_UNTIL(w, n->nconns == 2);
  /* two writers' unfinished lines: 400 KiB and then 700 KiB, 1.1 MiB in
   * all, over the 1 MiB budget */
  char *chunk = malloc(700u << 10);
  ck_assert_ptr_nonnull(chunk);
  memset(chunk, ' ', 700u << 10);
  ck_assert_int_eq(write_all(w, small, chunk, 400u << 10), 0);
  POLL_UNTIL(w, n->mem_used == (400u << 10));
  (void)write_all(w, big, chunk, 700u << 10); /* dropped on the way */
  char buf[256];
  ck_assert_uint_eq(read_to_eof(w, big, buf, sizeof buf), 0);
  ck_assert_int_eq(n->nconns, 1);
  ck_assert_ptr_nonnull(strstr(logs.last, "memory budget of 1048576 bytes reached: dropping stream client"));
  /* the other writer keeps its bytes and its connection */
  morsim__conn *left = nth_conn(n, CONN_STREAM, 0);
  ck_assert_ptr_nonnull(left);
  ck_assert_uint_eq(left->charged, 400u << 10);
  ck_assert_uint_eq(n->mem_used, 400u << 10);
  assert_total_is_sum(n);
  ck_assert_int_eq(write_all(w, small, "{\"v\": 0.5, \"w\": 0}\n", 19), 0);
  POLL_UNTIL(w, left->charged == 0);
  ck_assert_uint_eq(n->mem_used, 0);
  free(chunk);
  close(big);
  close(small);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_budget_tells_a_service_client_why) {
  /* 17 service clients each holding 62,000 bytes of an unfinished request:
   * 1,054,000 bytes, one client over the 1 MiB budget */
  enum { N = 17, EACH = 62000 };
  morsim_world *w = conn_world();
  ck_assert_int_eq(morsim_world_set_memory_budget(w, 1u << 20), 0);
  start(w);
  morsim__net *n = w->net;
  int port = morsim_world_service_port(w);
  int fds[N];
  char *chunk = malloc(EACH);
  ck_assert_ptr_nonnull(chunk);
  memcpy(chunk, "1 robot.pose get_properties ", 28);
  memset(chunk + 28, ' ', EACH - 28);
  for (int i = 0; i < N; i++) fds[i] = connect_to(port, 0);
  POLL_UNTIL(w, n->nconns == N);
  for (int i = 0; i < N; i++) (void)write_all(w, fds[i], chunk, EACH);
  POLL_UNTIL(w, n->nconns == N - 1 && n->mem_used == (size_t)(N - 1) * EACH);
  poll_for(w, 20);
  ck_assert_int_eq(n->nconns, N - 1);
  assert_total_is_sum(n);
  /* exactly one was dropped, and it was told why */
  int dropped = -1;
  for (int i = 0; i < N; i++) {
    char buf[256];
    ssize_t k = read_some(fds[i], buf, sizeof buf - 1);
    if (k < 0) continue;
    ck_assert_int_eq(dropped, -1);
    dropped = i;
    buf[k > 0 ? k : 0] = '\0';
    if (k > 0) {
      ck_assert_str_eq(buf, " FAILED \"Connection dropped: the simulator's memory budget is reached\"\n");
      read_to_eof(w, fds[i], buf, sizeof buf);
    }
  }
  ck_assert_int_ge(dropped, 0);
  ck_assert_ptr_nonnull(strstr(logs.last, "dropping service client"));
  /* the others finish their requests and are answered */
  for (int i = 0; i < N; i++) {
    if (i == dropped) continue;
    ck_assert_int_eq(write_all(w, fds[i], "\n", 1), 0);
    char buf[512];
    ssize_t k;
    POLL_UNTIL(w, (k = read_some(fds[i], buf, sizeof buf - 1)) > 0);
    buf[k] = '\0';
    ck_assert_msg(strncmp(buf, "1 SUCCESS {\"properties\": {}}\n", 29) == 0, "%s", buf);
  }
  POLL_UNTIL(w, n->mem_used == 0);
  for (int i = 0; i < N; i++) close(fds[i]);
  free(chunk);
  morsim_world_free(w);
}
END_TEST

/* -------------------------------------------------------- backpressure */

START_TEST(test_client_that_does_not_read_is_paused) {
  morsim_world *w = conn_world();
  start(w);
  morsim__net *n = w->net;
  /* a small receive window, so that answers back up into the world */
  int fd = connect_to(morsim_world_service_port(w), 4096);
  POLL_UNTIL(w, n->nconns == 1);
  morsim__conn *c = nth_conn(n, CONN_SERVICE, 0);
  ck_assert_ptr_nonnull(c);
  uint64_t id = c->id;

  /* requests whose answers are over 1 KiB each, until the world stops
   * reading them (bounded: 64 MiB of answers) */
  static const char req[] = "1 robot.wp get_properties\n";
  long sent = 0;
  size_t queued_at_pause = 0;
  double until = now_s() + 20.0;
  while (!c->read_paused) {
    ck_assert_msg(sent < 64000, "not paused after %ld requests", sent);
    ck_assert_msg(now_s() < until, "timed out before the pause");
    ssize_t k = write(fd, req, sizeof req - 1);
    if (k == (ssize_t)(sizeof req - 1)) {
      sent++;
    } else {
      /* a part written is finished before anything else */
      ck_assert_msg(k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK),
                    "write: %zd (%s)", k, strerror(errno));
      usleep(200);
    }
    ck_assert_int_eq(morsim_world_poll(w), 0);
    ck_assert_msg(morsim__conn_get(n, id) == c, "dropped after %ld requests", sent);
    if (c->read_paused) queued_at_pause = morsim__conn_queued(c);
  }
  if (getenv("TEST_CONN_VERBOSE"))
    fprintf(stderr, "paused after %ld requests with %zu bytes queued\n", sent, queued_at_pause);
  /* paused at MORSIM__PAUSE_OUTPUT of unsent answers (a batch may go a
   * little past it), far below the drop limit */
  ck_assert_uint_ge(queued_at_pause, MORSIM__PAUSE_OUTPUT);
  ck_assert_uint_lt(queued_at_pause, MORSIM__MAX_OUTPUT);
  ck_assert_uint_eq(c->charged, morsim__reqparser_pending(&c->in) + morsim__conn_queued(c));

  /* requests keep coming, but are not read while it is paused */
  size_t pending = morsim__reqparser_pending(&c->in);
  size_t queued = morsim__conn_queued(c);
  for (int i = 0; i < 50; i++) {
    if (write(fd, req, sizeof req - 1) == (ssize_t)(sizeof req - 1)) sent++;
    else break;
  }
  poll_for(w, 30);
  ck_assert_int_eq(c->read_paused, 1);
  ck_assert_uint_eq(morsim__reqparser_pending(&c->in), pending);
  ck_assert_uint_eq(morsim__conn_queued(c), queued);

  /* the client reads: every request is answered, in order, and the world
   * reads it again once it is down to MORSIM__RESUME_OUTPUT */
  static const char answer_start[] = "1 SUCCESS {\"properties\": {\"ObstacleAvoidance\": ";
  char *buf = malloc(1 << 16);
  ck_assert_ptr_nonnull(buf);
  long answers = 0;
  size_t line_len = 0;
  int line_ok = 1;
  until = now_s() + 20.0;
  while (answers < sent) {
    ck_assert_msg(now_s() < until, "%ld of %ld answers", answers, sent);
    ck_assert_int_eq(morsim_world_poll(w), 0);
    ssize_t k = read_some(fd, buf, 1 << 16);
    ck_assert_int_ne(k, 0);
    for (ssize_t i = 0; i < k; i++) {
      if (line_len < sizeof answer_start - 1 && buf[i] != answer_start[line_len]) line_ok = 0;
      line_len++;
      if (buf[i] == '\n') {
        ck_assert_msg(line_ok, "answer %ld is not get_properties' answer", answers);
        answers++;
        line_len = 0;
        line_ok = 1;
      }
    }
  }
  ck_assert_int_eq(answers, sent);
  POLL_UNTIL(w, c->read_paused == 0 && morsim__conn_queued(c) == 0);
  ck_assert_uint_eq(c->charged, 0);
  ck_assert_uint_eq(n->mem_used, 0);
  /* and it is served as before */
  ck_assert_int_eq(write_all(w, fd, "2 time now\n", 11), 0);
  ssize_t k;
  POLL_UNTIL(w, (k = read_some(fd, buf, 255)) > 0);
  buf[k] = '\0';
  ck_assert_msg(strncmp(buf, "2 SUCCESS", 9) == 0, "%s", buf);
  free(buf);
  close(fd);
  morsim_world_free(w);
}
END_TEST

/* -------------------------------------------------------------- streams */

static int notsent_lowat(morsim__conn *c) {
  uv_os_fd_t fd;
  ck_assert_int_eq(uv_fileno((uv_handle_t *)&c->tcp, &fd), 0);
  int v = 0;
  socklen_t len = sizeof v;
  ck_assert_int_eq(getsockopt(fd, IPPROTO_TCP, TCP_NOTSENT_LOWAT, &v, &len), 0);
  return v;
}

START_TEST(test_stream_reader_gets_notsent_lowat) {
  morsim_world *w = conn_world();
  start(w);
  morsim__net *n = w->net;
  int reader = connect_to(morsim_world_stream_port(w, "robot.pose"), 0);
  int service = connect_to(morsim_world_service_port(w), 0);
  POLL_UNTIL(w, n->nconns == 2);
  morsim__conn *cr = nth_conn(n, CONN_STREAM, 0), *cs = nth_conn(n, CONN_SERVICE, 0);
  ck_assert_ptr_nonnull(cr);
  ck_assert_ptr_nonnull(cs);
  ck_assert_uint_eq(cr->sndbuf, 0); /* set with the first line, from its size */
  int before = notsent_lowat(cr);

  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  char line[1024];
  ssize_t k;
  POLL_UNTIL(w, (k = read_some(reader, line, sizeof line - 1)) > 0);
  line[k] = '\0';
  ck_assert_msg(strncmp(line, "{\"timestamp\": ", 14) == 0, "%s", line);
  /* a Pose record is ~150 bytes: four of them are under the 4 KiB floor */
  ck_assert_uint_eq(cr->sndbuf, 4096);
  ck_assert_int_eq(notsent_lowat(cr), 4096);
  ck_assert_int_ne(before, 4096);
  /* service connections keep the system's default */
  ck_assert_uint_eq(cs->sndbuf, 0);
  ck_assert_int_eq(notsent_lowat(cs), before);
  close(reader);
  close(service);
  morsim_world_free(w);
}
END_TEST

/* Without the sender thread (a hand-stepped, attached or time-synced
 * world), the loop thread holds a slow reader's line in flight and its
 * newest line waiting: both are charged to the reader, and given back as it
 * reads. Before, the waiting line was not counted and the one in flight only
 * from its first write's end. */
START_TEST(test_stream_readers_are_charged_for_their_lines) {
  morsim_world *w = conn_world();
  start(w);
  morsim__net *n = w->net;
  int port = morsim_world_stream_port(w, "robot.pose");
  int r[2] = {connect_to(port, 4096), connect_to(port, 4096)};
  POLL_UNTIL(w, n->nconns == 2);
  morsim__conn *c[2] = {nth_conn(n, CONN_STREAM, 0), nth_conn(n, CONN_STREAM, 1)};
  ck_assert_ptr_nonnull(c[0]);
  ck_assert_ptr_nonnull(c[1]);
  ck_assert_ptr_null(n->sender);

  /* neither reads: ticks until both have a line in flight and one waiting */
  int steps = 0;
  double until = now_s() + 20.0;
  while (!(c[0]->inflight && c[0]->pending && c[1]->inflight && c[1]->pending)) {
    ck_assert_msg(steps < 200000 && now_s() < until, "no line waiting after %d ticks", steps);
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    ck_assert_int_eq(morsim_world_poll(w), 0);
    steps++;
  }
  ck_assert_int_eq(morsim_world_step(w, 1), 0); /* a newer line replaces the waiting one */
  for (int i = 0; i < 2; i++) {
    ck_assert_uint_gt(morsim__conn_queued(c[i]), 0);
    ck_assert_uint_eq(c[i]->charged, morsim__conn_queued(c[i]) + c[i]->pending->len);
  }
  assert_total_is_sum(n);

  /* they read: what they were charged goes back to nothing */
  char buf[4096];
  until = now_s() + 10.0;
  while (c[0]->charged || c[1]->charged || c[0]->pending || c[1]->pending) {
    ck_assert_msg(now_s() < until, "still charged %zu and %zu", c[0]->charged, c[1]->charged);
    for (int i = 0; i < 2; i++)
      while (read_some(r[i], buf, sizeof buf) > 0) {
      }
    ck_assert_int_eq(morsim_world_poll(w), 0);
    usleep(200);
  }
  ck_assert_uint_eq(n->mem_used, 0);
  close(r[0]);
  close(r[1]);
  morsim_world_free(w);
}
END_TEST

static Suite *conn_suite(void) {
  Suite *s = suite_create("conn");
  TCase *tt = tcase_create("table");
  tcase_set_timeout(tt, 60);
  tcase_add_test(tt, test_ids_carry_slot_and_generation);
  tcase_add_test(tt, test_table_grows_and_reuses_slots);
  tcase_add_test(tt, test_connection_limit);
  suite_add_tcase(s, tt);
  TCase *tm = tcase_create("memory");
  tcase_set_timeout(tm, 60);
  tcase_add_test(tm, test_partial_input_is_charged);
  tcase_add_test(tm, test_budget_drops_the_biggest_holder);
  tcase_add_test(tm, test_budget_tells_a_service_client_why);
  tcase_add_test(tm, test_client_that_does_not_read_is_paused);
  suite_add_tcase(s, tm);
  TCase *ts = tcase_create("stream");
  tcase_add_test(ts, test_stream_reader_gets_notsent_lowat);
  tcase_add_test(ts, test_stream_readers_are_charged_for_their_lines);
  suite_add_tcase(s, ts);
  return s;
}

int main(void) {
  /* a host's duty (the library leaves signals alone): writes to a peer that
   * left fail with EPIPE instead of killing the process */
  signal(SIGPIPE, SIG_IGN);
  SRunner *sr = srunner_create(conn_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
