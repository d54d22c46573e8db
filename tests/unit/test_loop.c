/* The three ways to run a world on one design: its own loop (run), a guest
 * on a host's uv_loop_t (attach), and manual steps with non-blocking polls.
 * Each test talks to the world over a real loopback socket. */
#include <arpa/inet.h>
#include <check.h>
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "morsim/morsim.h"
#include "morsim/uv.h"
#include "socket_support.h"

static morsim_world *new_world(void) {
  morsim_world *w = NULL;
  ck_assert_int_eq(morsim_world_new(&w), 0);
  ck_assert_int_eq(morsim_world_set_service_port(w, 0), 0);
  ck_assert_int_eq(morsim_world_set_relative_time(w, 1), 0);
  morsim_world_set_log_level(w, MORSIM_LOG_ERROR);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.pose"), 0);
  return w;
}

/* ------------------------------------------------------------ manual */

START_TEST(manual_step_and_poll) {
  morsim_world *w = new_world();
  ck_assert_int_eq(morsim_world_start(w), 0);
  int port = morsim_world_service_port(w);
  ck_assert_int_gt(port, 0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  ck_assert_uint_eq(morsim_world_tick_count(w), 30);
  ck_assert_double_eq_tol(morsim_world_time(w), 0.5, 1e-12);

  int fd = us_connect(port);
  const char req[] = "7 time now\n";
  ck_assert_int_eq(write(fd, req, sizeof req - 1), (ssize_t)(sizeof req - 1));
  fcntl(fd, F_SETFL, O_NONBLOCK);
  char buf[256];
  ssize_t n = -1;
  /* Nothing moves until the host polls; polling never ticks. */
  for (int i = 0; i < 2000 && n <= 0; i++) {
    ck_assert_int_eq(morsim_world_poll(w), 0);
    n = read(fd, buf, sizeof buf - 1);
    if (n <= 0) usleep(1000);
  }
  ck_assert_int_gt(n, 0);
  buf[n] = '\0';
  ck_assert_str_eq(buf, "7 SUCCESS 0.5\n");
  ck_assert_uint_eq(morsim_world_tick_count(w), 30);
  close(fd);
  morsim_world_free(w);
}
END_TEST

/* Async answers produced during manual steps go out on the next poll. */
START_TEST(manual_async_sleep) {
  morsim_world *w = new_world();
  ck_assert_int_eq(morsim_world_start(w), 0);
  int fd = us_connect(morsim_world_service_port(w));
  const char req[] = "s1 time sleep [0.25]\n";
  ck_assert_int_eq(write(fd, req, sizeof req - 1), (ssize_t)(sizeof req - 1));
  fcntl(fd, F_SETFL, O_NONBLOCK);
  for (int i = 0; i < 200; i++) {
    morsim_world_poll(w); /* reads the request */
    usleep(500);
  }
  char buf[256];
  ck_assert_int_lt(read(fd, buf, sizeof buf), 0); /* nothing yet: no time passed */
  morsim_world_step(w, 14);                        /* 0.2333 s: not yet */
  morsim_world_poll(w);
  usleep(2000);
  ck_assert_int_lt(read(fd, buf, sizeof buf), 0);
  morsim_world_step(w, 1); /* 0.25 s */
  ssize_t n = -1;
  for (int i = 0; i < 2000 && n <= 0; i++) {
    morsim_world_poll(w);
    n = read(fd, buf, sizeof buf - 1);
    if (n <= 0) usleep(1000);
  }
  ck_assert_int_gt(n, 0);
  buf[n] = '\0';
  ck_assert_str_eq(buf, "s1 SUCCESS\n");
  close(fd);
  morsim_world_free(w);
}
END_TEST

/* ------------------------------------------------------------- guest */

typedef struct guest_ctx {
  uv_tcp_t client;
  uv_connect_t connect;
  uv_write_t write;
  uv_timer_t guard;
  char answer[256];
  size_t len;
  int host_timer_fired;
  morsim_world *w;
} guest_ctx;

static void alloc_cb(uv_handle_t *h, size_t s, uv_buf_t *b) {
  guest_ctx *g = h->data;
  *b = uv_buf_init(g->answer + g->len, (unsigned)(sizeof g->answer - 1 - g->len));
}

static void read_cb(uv_stream_t *s, ssize_t n, const uv_buf_t *b) {
  guest_ctx *g = s->data;
  if (n > 0) g->len += (size_t)n;
  if (n < 0 || memchr(g->answer, '\n', g->len)) {
    uv_read_stop(s);
    uv_close((uv_handle_t *)&g->client, NULL);
    uv_close((uv_handle_t *)&g->guard, NULL);
    /* The guest closes its own handles; the host loop then ends by itself. */
    ck_assert_int_eq(morsim_world_detach(g->w), 0);
  }
}

static void write_cb(uv_write_t *r, int status) { ck_assert_int_eq(status, 0); }

static void connect_cb(uv_connect_t *c, int status) {
  guest_ctx *g = c->data;
  ck_assert_int_eq(status, 0);
  static char req[] = "g1 simulation list_robots\n";
  uv_buf_t b = uv_buf_init(req, sizeof req - 1);
  uv_write(&g->write, (uv_stream_t *)&g->client, &b, 1, write_cb);
  uv_read_start((uv_stream_t *)&g->client, alloc_cb, read_cb);
}

static void guard_cb(uv_timer_t *t) {
  guest_ctx *g = t->data;
  g->host_timer_fired = 1;
  ck_abort_msg("the guest world did not answer within 10 s");
}

START_TEST(guest_on_host_loop) {
  uv_loop_t host;
  ck_assert_int_eq(uv_loop_init(&host), 0);
  guest_ctx g;
  memset(&g, 0, sizeof g);
  g.w = new_world();
  morsim_world_set_time_strategy(g.w, MORSIM_TIME_UNTHROTTLED);
  ck_assert_int_eq(morsim_world_attach(g.w, &host), 0);
  ck_assert_int_eq(morsim_world_attach(g.w, &host), MORSIM_ESTATE);
  ck_assert_int_eq(morsim_world_run(g.w), MORSIM_ESTATE);
  ck_assert_int_eq(morsim_world_poll(g.w), MORSIM_ESTATE);

  uv_timer_init(&host, &g.guard);
  g.guard.data = &g;
  uv_timer_start(&g.guard, guard_cb, 10000, 0);
  uv_tcp_init(&host, &g.client);
  g.client.data = &g;
  g.connect.data = &g;
  struct sockaddr_in a;
  uv_ip4_addr("127.0.0.1", morsim_world_service_port(g.w), &a);
  uv_tcp_connect(&g.connect, &g.client, (const struct sockaddr *)&a, connect_cb);

  ck_assert_int_eq(uv_run(&host, UV_RUN_DEFAULT), 0);
  g.answer[g.len] = '\0';
  ck_assert_str_eq(g.answer, "g1 SUCCESS [\"robot\"]\n");
  /* Unthrottled, it ticked on the host's loop while it waited for the client. */
  ck_assert_uint_gt(morsim_world_tick_count(g.w), 0);
  morsim_world_free(g.w);
  ck_assert_int_eq(uv_loop_close(&host), 0);
}
END_TEST

/* --------------------------------------------------------------- run */

static void *runner(void *arg) {
  morsim_world *w = arg;
  intptr_t rc = morsim_world_run(w);
  return (void *)rc;
}

START_TEST(own_loop_quit_and_stop_async) {
  morsim_world *w = new_world();
  morsim_world_set_time_strategy(w, MORSIM_TIME_FAST);
  ck_assert_int_eq(morsim_world_start(w), 0);
  int port = morsim_world_service_port(w);
  pthread_t t;
  pthread_create(&t, NULL, runner, w);
  int fd = us_connect(port);
  const char req[] = "q simulation quit\n";
  ck_assert_int_eq(write(fd, req, sizeof req - 1), (ssize_t)(sizeof req - 1));
  char buf[64];
  ssize_t n = read(fd, buf, sizeof buf - 1);
  ck_assert_int_gt(n, 0);
  buf[n] = '\0';
  ck_assert_str_eq(buf, "q SUCCESS\n");
  void *rc;
  pthread_join(t, &rc);
  ck_assert_int_eq((intptr_t)rc, 0);
  ck_assert_int_eq(morsim_world_quit_requested(w), 1);
  close(fd);
  morsim_world_free(w);

  /* stop_async from another thread stops a running world too. */
  w = new_world();
  ck_assert_int_eq(morsim_world_start(w), 0);
  pthread_create(&t, NULL, runner, w);
  usleep(100000);
  ck_assert_int_eq(morsim_world_stop_async(w), 0);
  pthread_join(t, &rc);
  ck_assert_int_eq((intptr_t)rc, 0);
  ck_assert_int_eq(morsim_world_quit_requested(w), 0);
  ck_assert_uint_gt(morsim_world_tick_count(w), 0); /* real-time pacing ticked */
  morsim_world_free(w);
}
END_TEST

START_TEST(busy_service_port_moves_up_then_fails) {
  /* Take a base port and the ten above it, then ask for the base. Below
   * the ephemeral range (32768-60999), so that no client socket of a test
   * running alongside takes base + 10 between our close() and the start. */
  int fds[11], base = 0;
  for (int attempt = 0; attempt < 50 && !base; attempt++) {
    int candidate = 20000 + (int)((getpid() * 131 + attempt * 37) % 12000);
    int ok = 1;
    for (int i = 0; i < 11; i++) {
      fds[i] = socket(AF_INET, SOCK_STREAM, 0);
      struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)(candidate + i))};
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      if (bind(fds[i], (struct sockaddr *)&a, sizeof a) || listen(fds[i], 1)) {
        for (int j = 0; j <= i; j++) close(fds[j]);
        ok = 0;
        break;
      }
    }
    if (ok) base = candidate;
  }
  ck_assert_int_ne(base, 0);
  morsim_world *w = new_world();
  morsim_world_set_service_port(w, base);
  int rc = morsim_world_start(w);
  ck_assert_int_eq(rc, MORSIM_EPORT);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), "Port busy?"));
  morsim_world_free(w);
  close(fds[10]); /* base + 10 is now free */
  w = new_world();
  morsim_world_set_service_port(w, base);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_service_port(w), base + 10);
  morsim_world_free(w);
  for (int i = 0; i < 10; i++) close(fds[i]);
}
END_TEST

/* ----------------------------------------------------------- progress */

typedef struct progress_seen {
  morsim_world *w;
  int calls;
  double last_time;
  uint64_t last_ticks;
  int backwards;
} progress_seen;

static void on_progress(void *ud, double sim_time, uint64_t ticks, double rtf, uint64_t recorded) {
  progress_seen *p = ud;
  if (sim_time < p->last_time || ticks < p->last_ticks || rtf < 0 || recorded != 0) p->backwards++;
  ck_assert_double_eq_tol(sim_time, (double)ticks / 60.0, 1e-9);
  p->last_time = sim_time;
  p->last_ticks = ticks;
  if (++p->calls == 5) morsim_world_stop(p->w); /* on the loop thread, between ticks */
}

START_TEST(progress_callback_on_the_loop) {
  morsim_world *w = new_world();
  progress_seen seen = {w, 0, 0, 0, 0};
  ck_assert_int_eq(morsim_world_set_progress_callback(w, 0.001, on_progress, &seen), MORSIM_EINVAL);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), "interval"));
  ck_assert_int_eq(morsim_world_set_progress_callback(w, 0.02, on_progress, &seen), 0);
  morsim_world_set_time_strategy(w, MORSIM_TIME_FAST);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_set_progress_callback(w, 0.02, on_progress, &seen), MORSIM_ESTATE);
  ck_assert_int_eq(morsim_world_run(w), 0);
  ck_assert_int_eq(seen.calls, 5);
  ck_assert_int_eq(seen.backwards, 0);
  ck_assert_uint_gt(seen.last_ticks, 0);
  morsim_world_free(w);

  /* Never called in manual steps: there is no loop running it. */
  w = new_world();
  seen = (progress_seen){w, 0, 0, 0, 0};
  ck_assert_int_eq(morsim_world_set_progress_callback(w, 0.01, on_progress, &seen), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  usleep(30000);
  ck_assert_int_eq(morsim_world_poll(w), 0);
  ck_assert_int_eq(seen.calls, 0);
  morsim_world_free(w);
}
END_TEST

int main(void) {
  Suite *s = suite_create("loop");
  TCase *tc = tcase_create("loop");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, manual_step_and_poll);
  tcase_add_test(tc, manual_async_sleep);
  tcase_add_test(tc, guest_on_host_loop);
  tcase_add_test(tc, own_loop_quit_and_stop_async);
  tcase_add_test(tc, busy_service_port_moves_up_then_fails);
  tcase_add_test(tc, progress_callback_on_the_loop);
  suite_add_tcase(s, tc);
  SRunner *r = srunner_create(s);
  srunner_run_all(r, CK_NORMAL);
  int failed = srunner_ntests_failed(r);
  srunner_free(r);
  return failed ? 1 : 0;
}
