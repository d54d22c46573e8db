/* Unit tests for the cluster layer (lib/cluster/, doc/cluster.md) on real
 * Cyclone DDS, in one process: two or three worlds, each a node of the same
 * scene, all guests on one host uv loop (morsim_world_attach), which the
 * tests drive pass by pass (uv_run NOWAIT) in bounded loops, sampling the
 * worlds between passes.
 *
 * DDS: loopback only, no multicast, unicast discovery (CYCLONEDDS_URI, set
 * before the first world starts). Every DDS domain of this process is one
 * domain on the wire, a private one derived from the pid
 * (ExternalDomainId): worlds on the same domain id meet in process, a
 * world on OTHER_DOMAIN meets them over loopback UDP as another process
 * would; nothing of another test process meets them.
 *
 * The scene: robots ra (node a), rb and rd (node b) and, with three nodes,
 * rc (node c), all kinematic (their poses are exact, and ghosts are
 * kinematic anyway); ra.pose and ra.prox (a Proximity tracking rb); rb.pose
 * and rb.wp (a Waypoint, rb's only motion actuator: a second one would
 * command it too) with services; rd's Pose and MotionVW with streams.
 * Service requests to another node's component go over a real loopback TCP
 * client of a node's service port: the in-process request has no
 * connection to answer later, and is refused. */
#include <arpa/inet.h>
#include <check.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "morsim/uv.h"
#include "physics/physics.h"
#include "cluster_support.h"
#include "unit_support.h"
#include "world/world.h"
#include "socket_support.h"

/* ------------------------------------------------------------ helpers */

static uv_loop_t loop;
/* The worlds' DDS domain in this process; every domain here is the same
 * one on the wire (ExternalDomainId, pid-derived), so that a world on
 * OTHER_DOMAIN meets the others over loopback UDP as another process's
 * would, not in process. */
static int domain_id = 1;
#define OTHER_DOMAIN 2

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Every log line of a world, kept (bounded) to search for. */
typedef struct node_log {
  char text[1 << 16];
  size_t len;
} node_log;
static node_log logs[4];

static void log_fn(void *ud, int level, const char *msg) {
  (void)level;
  node_log *l = ud;
  size_t n = strlen(msg);
  if (l->len + n + 2 > sizeof l->text) return;
  memcpy(l->text + l->len, msg, n);
  l->len += n;
  l->text[l->len++] = '\n';
  l->text[l->len] = '\0';
}

static int logged(int i, const char *needle) { return strstr(logs[i].text, needle) != NULL; }

/* A port nothing listens on now (the OS's pick). */
static int stream_hint; /* a free port, once: the first node's streams bind there, the others above */

static void add_robot(morsim_world *w, const char *name, const char *node, double x) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", name), 0);
  morsim_pose p = {x, 0, 0.1, 0, 0, 0};
  ck_assert_int_eq(morsim_object_set_pose(w, name, &p), 0);
  ck_assert_int_eq(morsim_robot_set_node(w, name, node), 0);
  ck_assert_int_eq(morsim_robot_set_kinematic(w, name, 1), 0);
}

/* Node `node` (log slot `slot`) of the scene with `nnodes` nodes; time
 * mode and skew as given; unthrottled unless the test paces it. Not
 * started. */
static morsim_world *node_world(const char *node, int slot, int nnodes, int mode, int skew) {
  if (!stream_hint) stream_hint = us_free_port();
  morsim_world *w = us_world_new(1);
  memset(&logs[slot], 0, sizeof logs[slot]);
  ck_assert_int_eq(morsim_world_set_log_callback(w, log_fn, &logs[slot]), 0);
  ck_assert_int_eq(morsim_world_set_log_level(w, MORSIM_LOG_INFO), 0);
  ck_assert_int_eq(morsim_world_set_time_strategy(w, MORSIM_TIME_UNTHROTTLED), 0);
  add_robot(w, "ra", "a", 0.0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "ra.pose"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "ra.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Proximity", "ra.prox"), 0);
  ck_assert_int_eq(morsim_object_set_property(w, "ra.prox", "Track", "\"Catch_me\""), 0);
  ck_assert_int_eq(morsim_object_set_property(w, "ra.prox", "Range", "10.0"), 0);
  add_robot(w, "rb", "b", 5.0);
  ck_assert_int_eq(morsim_object_set_game_property(w, "rb", "Catch_me", "true"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "rb.pose"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "rb.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Waypoint", "rb.wp"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "rb.wp"), 0);
  /* rd (b's): streams, its Pose's lines and its MotionVW's commands. */
  add_robot(w, "rd", "b", 20.0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "rd.pose"), 0);
  ck_assert_int_eq(morsim_component_add_stream(w, "rd.pose", stream_hint), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "rd.motion"), 0);
  ck_assert_int_eq(morsim_component_add_stream(w, "rd.motion", stream_hint + 1), 0);
  if (nnodes > 2) add_robot(w, "rc", "c", 10.0);
  ck_assert_int_eq(morsim_world_set_cluster_node(w, node), 0);
  ck_assert_int_eq(morsim_world_set_cluster_domain(w, domain_id), 0);
  ck_assert_int_eq(morsim_world_set_cluster_time(w, mode, skew), 0);
  return w;
}

static void attach(morsim_world *w) {
  int rc = morsim_world_attach(w, &loop);
  ck_assert_msg(rc == 0, "attach = %d: %s", rc, morsim_world_errmsg(w));
}

/* Detaches and frees (the free runs the loop until its handles closed). */
static void drop(morsim_world *w) {
  ck_assert_int_eq(morsim_world_detach(w), 0);
  morsim_world_free(w);
}

static void loop_open(void) { ck_assert_int_eq(uv_loop_init(&loop), 0); }

/* Every world gone: nothing of theirs is left on the host loop. */
static void loop_done(void) {
  for (int i = 0; i < 100 && uv_run(&loop, UV_RUN_NOWAIT); i++) {
  }
  ck_assert_int_eq(uv_loop_close(&loop), 0);
}

/* One pass of the host loop. */
static void pass(void) {
  uv_run(&loop, UV_RUN_NOWAIT);
  usleep(200);
}

static uint64_t ticks(morsim_world *w) { return morsim_world_tick_count(w); }

/* Passes until `cond` holds, failing after `secs` of wall time; `each`
 * runs after every pass (a sampled invariant). */
#define PASS_UNTIL(cond, secs, each)                                         \
  do {                                                                       \
    double until_ = now_s() + (secs);                                        \
    while (!(cond)) {                                                        \
      ck_assert_msg(now_s() < until_, "timed out (%g s) waiting for %s",     \
                    (double)(secs), #cond);                                  \
      pass();                                                                \
      each;                                                                  \
    }                                                                        \
  } while (0)

/* Passes for `secs` of wall time, `each` after every pass. */
#define PASS_FOR(secs, each)                                                 \
  do {                                                                       \
    double until_ = now_s() + (secs);                                        \
    while (now_s() < until_) {                                               \
      pass();                                                                \
      each;                                                                  \
    }                                                                        \
  } while (0)

/* Attaches a and b to the loop and passes until both are at tick n or
 * past it (the two-node cluster has formed). */
static void attach_both(morsim_world *a, morsim_world *b, uint64_t n) {
  attach(a);
  attach(b);
  PASS_UNTIL(ticks(a) >= n && ticks(b) >= n, 5.0, );
}

/* Drops first, then second, then closes the loop: every case's end. */
static void drop_both(morsim_world *first, morsim_world *second) {
  drop(first);
  drop(second);
  loop_done();
}

static long long diff(morsim_world *x, morsim_world *y) {
  return (long long)ticks(x) - (long long)ticks(y);
}

/* A loopback client of a world's service port, non-blocking, its input
 * split into lines. */
typedef struct client {
  int fd;
  char in[1 << 16];
  size_t len;
} client;

static void client_open(client *c, morsim_world *w) {
  int port = morsim_world_service_port(w);
  ck_assert_int_gt(port, 0);
  c->fd = socket(AF_INET, SOCK_STREAM, 0);
  ck_assert_int_ge(c->fd, 0);
  c->len = 0;
  struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ck_assert_int_eq(connect(c->fd, (struct sockaddr *)&a, sizeof a), 0);
  ck_assert_int_eq(fcntl(c->fd, F_SETFL, O_NONBLOCK), 0);
}

static void client_send(client *c, const char *line) {
  size_t n = strlen(line);
  ck_assert_int_eq(write(c->fd, line, n), (ssize_t)n);
}

static void client_read(client *c) {
  ssize_t n = read(c->fd, c->in + c->len, sizeof c->in - 1 - c->len);
  if (n > 0) c->len += (size_t)n;
  c->in[c->len] = '\0';
}

/* The next whole line (with its '\n') into `out`, passing the loop for at
 * most `secs`; 0 when none came. */
static int client_line(client *c, char *out, size_t cap, double secs) {
  double until = now_s() + secs;
  for (;;) {
    client_read(c);
    char *nl = memchr(c->in, '\n', c->len);
    if (nl) {
      size_t n = (size_t)(nl - c->in) + 1;
      ck_assert_uint_lt(n, cap);
      memcpy(out, c->in, n);
      out[n] = '\0';
      memmove(c->in, c->in + n, c->len - n);
      c->len -= n;
      return 1;
    }
    if (now_s() >= until) return 0;
    pass();
  }
}

/* The next line must be exactly `expected`, within 5 s. */
static void expect_line(client *c, const char *expected) {
  char line[8192];
  ck_assert_msg(client_line(c, line, sizeof line, 5.0), "no answer, expected %s", expected);
  ck_assert_msg(strcmp(line, expected) == 0, "got      %s expected %s", line, expected);
}

/* Nothing arrives for `secs`. */
static void expect_silence(client *c, double secs) {
  char line[8192];
  ck_assert_msg(!client_line(c, line, sizeof line, secs), "unexpected line %s", line);
}

static void copy_answer(char *dst, size_t cap, const char *src) {
  size_t n = strlen(src);
  ck_assert_uint_lt(n, cap);
  memcpy(dst, src, n + 1);
}

static double pose_x(morsim_world *w, const char *name) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, name, &p), 0);
  return p.x;
}

static cJSON *cluster_status(morsim_world *w) {
  return us_req_json(w, "cs", "cs cluster status");
}

/* nodes.<node>.state in `cluster status`. */
static void status_state_is(morsim_world *w, const char *node, const char *state) {
  cJSON *j = cluster_status(w);
  const cJSON *n = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(j, "nodes"), node);
  const cJSON *s = cJSON_GetObjectItemCaseSensitive(n, "state");
  ck_assert_msg(cJSON_IsString(s), "no state for node %s", node);
  ck_assert_msg(strcmp(s->valuestring, state) == 0, "node %s is %s, expected %s", node, s->valuestring,
                state);
  cJSON_Delete(j);
}

static void setup(void) { loop_open(); }

/* `time now` of a world, in process. */
static double time_now(morsim_world *w) {
  const char *ans = us_req(w, "t time now");
  ck_assert_msg(strncmp(ans, "t SUCCESS ", 10) == 0, "%s", ans);
  return strtod(ans + 10, NULL);
}

/* ---------------------------------------------------------------- join */

/* No node ticks before every node of the scene is up: a and b wait for c;
 * once c is there all three tick, and in lockstep no two are ever more
 * than a tick apart, sampled after every pass. */
START_TEST(join_waits_for_every_node) {
  morsim_world *a = node_world("a", 0, 3, MORSIM_CLUSTER_LOCKSTEP, 0);
  morsim_world *b = node_world("b", 1, 3, MORSIM_CLUSTER_LOCKSTEP, 0);
  morsim_world *c = node_world("c", 2, 3, MORSIM_CLUSTER_LOCKSTEP, 0);
  /* Unix time: each node's clock starts when it starts, until it joins. */
  ck_assert_int_eq(morsim_world_set_relative_time(a, 0), 0);
  ck_assert_int_eq(morsim_world_set_relative_time(b, 0), 0);
  ck_assert_int_eq(morsim_world_set_relative_time(c, 0), 0);
  attach(a);
  PASS_FOR(0.3, ck_assert_uint_eq(ticks(a), 0));
  status_state_is(a, "b", "unseen");
  attach(b);
  PASS_FOR(0.5, {
    ck_assert_uint_eq(ticks(a), 0);
    ck_assert_uint_eq(ticks(b), 0);
  });
  ck_assert_msg(logged(0, "cluster: waiting for node(s) b, c") || logged(0, "waiting for node(s) c"),
                "a's log: %s", logs[0].text);
  ck_assert_msg(logged(1, "node a is here"), "b's log: %s", logs[1].text);
  status_state_is(a, "b", "alive");
  status_state_is(a, "c", "unseen");
  attach(c);
  PASS_UNTIL(ticks(a) >= 200 && ticks(b) >= 200 && ticks(c) >= 200, 8.0, {
    ck_assert_int_le(llabs(diff(a, b)), 1);
    ck_assert_int_le(llabs(diff(b, c)), 1);
    ck_assert_int_le(llabs(diff(a, c)), 1);
  });
  /* One clock: c started 0.8 s after a, yet `time now` agrees within a
   * tick on every node (the earliest start is everyone's). */
  double now_a = time_now(a), now_b = time_now(b), now_c = time_now(c);
  ck_assert_msg(fabs(now_a - now_b) <= 1.0 / 60 + 1e-6 && fabs(now_a - now_c) <= 1.0 / 60 + 1e-6,
                "time now: a %.6f b %.6f c %.6f", now_a, now_b, now_c);
  ck_assert_str_eq(morsim_robot_node(a, "rc"), "c");
  ck_assert_str_eq(morsim_robot_node(c, "ra"), "a");
  drop(c);
  drop_both(b, a);
}
END_TEST

/* Lockstep holds the fast node to the slow one: a unthrottled, b paced
 * at real time and half speed (30 ticks/s). a never gets more than one
 * tick ahead, and ticks no faster than b. */
START_TEST(lockstep_holds_the_fast_node) {
  morsim_world *a = node_world("a", 0, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  morsim_world *b = node_world("b", 1, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  ck_assert_int_eq(morsim_world_set_time_strategy(b, MORSIM_TIME_REALTIME), 0);
  ck_assert_int_eq(morsim_world_set_time_scale(b, 0.5), 0);
  attach(a);
  attach(b);
  double t0 = now_s();
  int ahead = 0;
  PASS_UNTIL(ticks(a) >= 45, 6.0, {
    long long d = diff(a, b);
    ck_assert_msg(llabs(d) <= 1, "a at %llu, b at %llu", (unsigned long long)ticks(a),
                  (unsigned long long)ticks(b));
    ahead += d == 1;
  });
  /* 45 ticks at b's 30 a second: a took about as long as b (1.5 s); were it
   * free it would have taken milliseconds. Generous: at least 1 s. */
  ck_assert_msg(now_s() - t0 > 1.0, "a ran 45 ticks in %g s", now_s() - t0);
  ck_assert_int_gt(ahead, 0); /* a did run ahead of b by its one tick */
  cJSON *st = cluster_status(a);
  const cJSON *held = cJSON_GetObjectItemCaseSensitive(st, "held_ticks");
  /* It waited for b: a hold for most of b's ticks (not all are seen:
   * a's check may come after b's tick in the same pass). */
  ck_assert_msg(cJSON_IsNumber(held) && held->valuedouble >= 20, "held_ticks %g",
                cJSON_IsNumber(held) ? held->valuedouble : -1.0);
  cJSON_Delete(st);
  drop_both(a, b);
}
END_TEST

/* A lockstep time-sync client of port `port` (doc: the "@lockstep"
 * extension): once its handshake is answered the world ticks only when it
 * releases ticks. */
static void sync_open(client *c, int port) {
  c->fd = socket(AF_INET, SOCK_STREAM, 0);
  ck_assert_int_ge(c->fd, 0);
  c->len = 0;
  struct sockaddr_in sa = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ck_assert_int_eq(connect(c->fd, (struct sockaddr *)&sa, sizeof sa), 0);
  ck_assert_int_eq(fcntl(c->fd, F_SETFL, O_NONBLOCK), 0);
  client_send(c, "@lockstep\n");
  char line[256];
  ck_assert(client_line(c, line, sizeof line, 5.0));
  ck_assert_msg(strncmp(line, "@lockstep ", 10) == 0, "%s", line);
}

/* A time-sync client on one node gates the whole lockstep cluster: b's
 * released ticks are a's too, one for one. */
START_TEST(lockstep_gated_by_one_nodes_sync) {
  morsim_world *a = node_world("a", 0, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  morsim_world *b = node_world("b", 1, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  int sync_port = us_free_port();
  ck_assert_int_eq(morsim_world_set_time_sync(b, 1, sync_port), 0);
  attach(a);
  attach(b);
  client sync;
  sync_open(&sync, sync_port);
  uint64_t b0 = ticks(b);
  PASS_FOR(0.3, {
    ck_assert_uint_eq(ticks(b), b0);
    ck_assert_uint_le(ticks(a), b0 + 1);
  });
  ck_assert_uint_eq(ticks(a), b0 + 1);
  char line[256];
  client_send(&sync, "10\n");
  ck_assert(client_line(&sync, line, sizeof line, 5.0));
  PASS_UNTIL(ticks(a) == b0 + 11, 5.0, ck_assert_int_le(llabs(diff(a, b)), 1));
  PASS_FOR(0.2, {
    ck_assert_uint_eq(ticks(b), b0 + 10);
    ck_assert_uint_eq(ticks(a), b0 + 11);
  });
  close(sync.fd);
  /* The client gone, nothing gates: both run on, in lockstep. */
  PASS_UNTIL(ticks(b) >= b0 + 100, 5.0, ck_assert_int_le(llabs(diff(a, b)), 1));
  drop_both(a, b);
}
END_TEST

static void skew_ok(morsim_world *a, morsim_world *b, int k) {
  ck_assert_msg(llabs(diff(a, b)) <= k, "a at %llu, b at %llu: more than %d apart",
                (unsigned long long)ticks(a), (unsigned long long)ticks(b), k);
}

/* Free running with skew 3: b is held by a lockstep time-sync client
 * (it ticks only when the test releases ticks); a, unthrottled, runs
 * ahead to exactly b + 3 and waits there, and follows each released
 * tick of b by one. */
START_TEST(free_mode_bounded_skew) {
  morsim_world *a = node_world("a", 0, 2, MORSIM_CLUSTER_FREE, 3);
  morsim_world *b = node_world("b", 1, 2, MORSIM_CLUSTER_FREE, 3);
  int sync_port = us_free_port();
  ck_assert_int_eq(morsim_world_set_time_sync(b, 1, sync_port), 0);
  attach(a);
  attach(b);
  client sync;
  sync_open(&sync, sync_port);
  char line[256];
  uint64_t b0 = ticks(b);
#define SKEW_OK skew_ok(a, b, 3)
  PASS_UNTIL(ticks(a) == b0 + 3, 5.0, SKEW_OK);
  /* a waits there while b does not tick. */
  PASS_FOR(0.3, {
    SKEW_OK;
    ck_assert_uint_eq(ticks(b), b0);
    ck_assert_uint_eq(ticks(a), b0 + 3);
  });
  for (int k = 1; k <= 5; k++) {
    client_send(&sync, "\n"); /* one tick of b */
    ck_assert(client_line(&sync, line, sizeof line, 5.0));
    PASS_UNTIL(ticks(a) == b0 + (uint64_t)k + 3, 5.0, SKEW_OK);
    PASS_FOR(0.05, {
      SKEW_OK;
      ck_assert_uint_eq(ticks(b), b0 + (uint64_t)k);
    });
    ck_assert_uint_eq(ticks(a), b0 + (uint64_t)k + 3);
  }
  /* 100 ticks released at once: b runs them, a stays within 3. */
  client_send(&sync, "100\n");
  PASS_UNTIL(ticks(b) == b0 + 105 && ticks(a) == b0 + 108, 8.0, SKEW_OK);
#undef SKEW_OK
  close(sync.fd);
  drop_both(a, b);
}
END_TEST

/* -------------------------------------------------------------- mirror */

typedef struct hist {
  double x[4096];
  uint64_t n; /* b's poses of rb by b's tick, [0, n) */
} hist;

/* b's pose of rb at its current tick, into its history. */
static void hist_take(hist *h, morsim_world *b) {
  uint64_t t = ticks(b);
  ck_assert_uint_lt(t, 4096);
  while (h->n <= t) h->x[h->n++] = NAN;
  h->x[t] = pose_x(b, "rb");
}

/* a's ghost of rb is b's own pose of one of b's ticks a-1 .. b (a's tick
 * k runs only after b's k-1 is in), exactly; or, dead-reckoned (rb is
 * kinematic: mirror.c), within a tick's motion (the Waypoint's 0.5 m/s) of
 * one: b's pose of a tick b has not run yet, or a prediction that b's
 * next state corrects. */
static void ghost_fresh(const hist *h, morsim_world *a, morsim_world *b) {
  double g = pose_x(a, "rb");
  uint64_t ta = ticks(a), tb = ticks(b);
  for (uint64_t k = ta ? ta - 1 : 0; k <= tb && k < h->n; k++)
    if (h->x[k] == g || fabs(h->x[k] - g) <= 0.5 / 60 + 1e-9) return;
  ck_assert_msg(0, "a's ghost of rb at x = %.9f (a at tick %llu) is not b's rb of ticks %llu..%llu", g,
                (unsigned long long)ta, (unsigned long long)(ta ? ta - 1 : 0), (unsigned long long)tb);
}

/* A robot b owns, moved on b (set_object_position through b's API, then
 * driven by its Waypoint) is at b's pose on a within a tick; a's own robot
 * is never moved by b (b's ghost of it displaced, b's in-process request
 * to move it refused). */
START_TEST(mirror_follows_the_owner) {
  morsim_world *a = node_world("a", 0, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  morsim_world *b = node_world("b", 1, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  attach_both(a, b, 10);
  ck_assert_double_eq_tol(pose_x(a, "rb"), 5.0, 1e-12);
  /* Teleported on b: a's ghost there by a's next tick but one. */
  US_REQ_EQ(b, "m1 simulation set_object_position [\"rb\", [7.25, 1.5, 0.1]]", "m1 SUCCESS\n");
  uint64_t t = ticks(b);
  PASS_UNTIL(ticks(a) >= t + 2, 5.0, );
  morsim_pose pa, pb;
  ck_assert_int_eq(morsim_object_get_pose(a, "rb", &pa), 0);
  ck_assert_int_eq(morsim_object_get_pose(b, "rb", &pb), 0);
  ck_assert_double_eq_tol(pb.x, 7.25, 1e-9);
  ck_assert_double_eq_tol(pb.y, 1.5, 1e-9);
  ck_assert_double_eq(pa.x, pb.x);
  ck_assert_double_eq(pa.y, pb.y);
  ck_assert_double_eq_tol(pa.yaw, pb.yaw, 1e-12);
  /* a's sensors see the ghost there (a's Proximity, from a's next tick). */
  t = ticks(a);
  PASS_UNTIL(ticks(a) >= t + 2, 5.0, );
  char rec[1024];
  ck_assert_int_gt(morsim_component_get_data(a, "ra.prox", rec, sizeof rec), 0);
  cJSON *prox = us_json_loads(rec, strlen(rec));
  ck_assert_ptr_nonnull(prox);
  const cJSON *near =
      cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(prox, "near_objects"), "rb");
  ck_assert_msg(cJSON_IsNumber(near), "ra.prox: %s", rec);
  ck_assert_double_eq_tol(near->valuedouble, hypot(7.25, 1.5), 1e-6);
  cJSON_Delete(prox);
  /* Driven on b: every pass, a's ghost is b's pose of a tick a-1..b. */
  static hist h;
  h.n = 0;
  hist_take(&h, b);
  US_REQ_EQ(b, "m2 rb.wp setdest [40.0, 1.5, 0.1, 0.5, 1.0]", "m2 SUCCESS true\n");
  uint64_t t0 = ticks(b);
  PASS_UNTIL(ticks(b) >= t0 + 120, 6.0, {
    hist_take(&h, b);
    ghost_fresh(&h, a, b);
  });
  ck_assert_double_gt(pose_x(a, "rb"), 7.25 + 1.5); /* it did move, by about 2 m */
  /* a's robot: b's ghost of it displaced by hand, and b asked in process
   * to move it. a's ra stays at x = 0 and b's ghost returns there. */
  ck_assert_int_eq(morsim_object_get_pose(a, "ra", &pa), 0);
  ck_assert_double_eq_tol(pa.x, 0.0, 1e-12);
  const char *ans = us_req(b, "m3 simulation set_object_position [\"ra\", [-3.0, 0.0, 0.1]]");
  ck_assert_msg(strncmp(ans, "m3 FAILED ", 10) == 0 && strstr(ans, "node a"), "%s", ans);
  t = ticks(a);
  PASS_UNTIL(ticks(a) >= t + 70, 5.0, ck_assert_double_eq_tol(pose_x(a, "ra"), 0.0, 1e-12));
  ck_assert_double_eq_tol(pose_x(b, "ra"), 0.0, 1e-12);
  /* b's ghost of ra displaced by hand (as a bug in b could): b never
   * publishes it, so a's ra stays; a's next full state (every 60 ticks,
   * ra does not move) puts b's ghost back. */
  morsim__object *ghost = morsim__world_find(b, "ra");
  ck_assert_ptr_nonnull(ghost);
  ck_assert_ptr_nonnull(ghost->body);
  morsim__xform gx;
  morsim__body_get_xform(ghost->body, &gx);
  gx.p[0] = -3.0;
  ck_assert_int_eq(morsim__body_set_xform(ghost->body, &gx), 0);
  ck_assert_double_eq_tol(pose_x(b, "ra"), -3.0, 1e-12);
  t = ticks(b);
  PASS_UNTIL(pose_x(b, "ra") == 0.0, 5.0, {
    ck_assert_double_eq_tol(pose_x(a, "ra"), 0.0, 1e-12);
    ck_assert_uint_le(ticks(b), t + 62);
  });
  drop_both(a, b);
}
END_TEST

/* ----------------------------------------------------- ghost collisions */

/* Two dynamic (ODE) ATRVs facing +x: da (node a) at x = 0 with a MotionVW
 * and a Collision sensor at the middle of its front face, db (node b) at
 * x = 3 with a MotionVW; and ka, a's kinematic ATRV at (3, -3) facing +y
 * (db's side) with a MotionVW; all with services. A ghost of a dynamic
 * robot is an ODE kinematic body (physics.h, morsim__body_desc.ghost):
 * this node's robots collide with it and it is not pushed. Not a cluster
 * node when `node` is NULL (the same scene in one process). */
#define ATRV_LENGTH 1.14
static morsim_world *ghost_scene(const char *node, int slot) {
  morsim_world *w = us_world_new(1);
  memset(&logs[slot], 0, sizeof logs[slot]);
  ck_assert_int_eq(morsim_world_set_log_callback(w, log_fn, &logs[slot]), 0);
  ck_assert_int_eq(morsim_world_set_time_strategy(w, MORSIM_TIME_UNTHROTTLED), 0);
  const char *names[2] = {"da", "db"}, *nodes[2] = {"a", "b"};
  for (int i = 0; i < 2; i++) {
    char c[32];
    ck_assert_int_eq(morsim_robot_add(w, "ATRV", names[i]), 0);
    morsim_pose p = {3.0 * i, 0, 0.1, 0, 0, 0};
    ck_assert_int_eq(morsim_object_set_pose(w, names[i], &p), 0);
    ck_assert_int_eq(morsim_robot_set_node(w, names[i], nodes[i]), 0);
    snprintf(c, sizeof c, "%s.motion", names[i]);
    ck_assert_int_eq(morsim_component_add(w, "MotionVW", c), 0);
    ck_assert_int_eq(morsim_component_add_service(w, c), 0);
  }
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "ka"), 0);
  morsim_pose kp = {3.0, -3.0, 0.1, 0, 0, M_PI / 2};
  ck_assert_int_eq(morsim_object_set_pose(w, "ka", &kp), 0);
  ck_assert_int_eq(morsim_robot_set_node(w, "ka", "a"), 0);
  ck_assert_int_eq(morsim_robot_set_kinematic(w, "ka", 1), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "ka.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "ka.motion"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Collision", "da.coll"), 0);
  morsim_pose front = {ATRV_LENGTH / 2 + 0.005, 0, 0.3, 0, 0, 0};
  ck_assert_int_eq(morsim_object_set_pose(w, "da.coll", &front), 0);
  if (node) {
    ck_assert_int_eq(morsim_world_set_cluster_node(w, node), 0);
    ck_assert_int_eq(morsim_world_set_cluster_domain(w, domain_id), 0);
    ck_assert_int_eq(morsim_world_set_cluster_time(w, MORSIM_CLUSTER_LOCKSTEP, 0), 0);
  }
  return w;
}

/* da's front face, x. */
static double front_x(morsim_world *w) { return pose_x(w, "da") + ATRV_LENGTH / 2; }

/* The Collision sensor's last record names `what` (NULL: reports none). */
static void collision_is(morsim_world *w, const char *what) {
  char rec[1024];
  ck_assert_int_gt(morsim_component_get_data(w, "da.coll", rec, sizeof rec), 0);
  cJSON *j = us_json_loads(rec, strlen(rec));
  ck_assert_ptr_nonnull(j);
  const cJSON *hit = cJSON_GetObjectItemCaseSensitive(j, "collision");
  const cJSON *objs = cJSON_GetObjectItemCaseSensitive(j, "objects");
  ck_assert_msg(cJSON_IsBool(hit) && cJSON_IsString(objs), "da.coll: %s", rec);
  if (what) {
    ck_assert_msg(cJSON_IsTrue(hit) && strcmp(objs->valuestring, what) == 0, "da.coll: %s", rec);
  } else {
    ck_assert_msg(!cJSON_IsTrue(hit), "da.coll: %s", rec);
  }
  cJSON_Delete(j);
}

/* a's dynamic da driven at 1 m/s into b's dynamic db, at rest 1.86 m
 * ahead: on a, db's ghost stops it (its front face never goes more than
 * 1 cm into the ghost, less than a tick's travel, sampled after every
 * pass, for 4 s of simulated time), a's Collision sensor reports db, and db hardly moves on b. The
 * same scene in one process: da pushes db (20 kg each) at about 0.5 m/s
 * and goes about a metre further. After reset_objects (run on every node)
 * the ghost still stops da. */
START_TEST(ghost_stops_a_dynamic_robot) {
  /* In one process first: how far the same drive takes da. */
  morsim_world *one = ghost_scene(NULL, 2);
  ck_assert_int_eq(morsim_world_start(one), 0);
  ck_assert_int_eq(morsim_world_step(one, 10), 0);
  US_REQ_EQ(one, "s da.motion set_speed [1.0, 0.0]", "s SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(one, 240), 0);
  double alone = front_x(one);
  morsim_world_free(one);

  morsim_world *a = ghost_scene("a", 0);
  morsim_world *b = ghost_scene("b", 1);
  attach_both(a, b, 10);
  double ghost_back = pose_x(a, "db") - ATRV_LENGTH / 2; /* db's rear face on a */
  ck_assert_double_eq_tol(ghost_back, 3.0 - ATRV_LENGTH / 2, 1e-3);
  collision_is(a, NULL);
  for (int round = 0; round < 2; round++) {
    US_REQ_EQ(a, "s da.motion set_speed [1.0, 0.0]", "s SUCCESS\n");
    uint64_t t0 = ticks(a);
    double most = -1e9;
    PASS_UNTIL(ticks(a) >= t0 + 240, 8.0, {
      double f = front_x(a);
      if (f > most) most = f;
      double back = pose_x(a, "db") - ATRV_LENGTH / 2;
      ck_assert_msg(f < back + 0.01, "round %d: da's front at %.4f, db's ghost's back at %.4f", round, f,
                    back);
    });
    /* It got there, and stays pressed against the ghost. */
    ck_assert_double_gt(front_x(a), ghost_back - 0.01);
    collision_is(a, "db");
    /* b's db held: on b, da's ghost touches it where a stopped da, and
     * pushes it no further than that contact's depth each tick (a creep
     * of about 3 mm/s); a's ghost where b has it. */
    ck_assert_double_eq_tol(pose_x(b, "db"), 3.0, 0.03);
    ck_assert_double_eq_tol(pose_x(a, "db"), pose_x(b, "db"), 1e-3);
    /* In one process da went further: it pushed db. */
    ck_assert_msg(alone > most + 0.2, "alone: front at %.4f, against the ghost at most %.4f", alone, most);
    if (round == 0) { /* everything back to its start, on both nodes */
      US_REQ_EQ(a, "s da.motion set_speed [0.0, 0.0]", "s SUCCESS\n");
      client cl;
      client_open(&cl, a);
      client_send(&cl, "r simulation reset_objects\n");
      expect_line(&cl, "r SUCCESS \"Objects restored to initial position\"\n");
      close(cl.fd);
      uint64_t t = ticks(a);
      PASS_UNTIL(ticks(a) >= t + 10 && ticks(b) >= t + 10, 5.0, );
      ck_assert_double_lt(front_x(a), 1.0);
    }
  }
  drop_both(a, b);
}
END_TEST

/* a's kinematic ka driven at 1 m/s into the side of b's dynamic db: on a,
 * db's ghost (an ODE body) stops it as db itself does in one process
 * (kinematic.h: a kinematic robot is moved out of ODE bodies), within a
 * centimetre, and db does not move on b (nothing of a kinematic robot's
 * reaches ODE, there as here). */
START_TEST(ghost_stops_a_kinematic_robot) {
  morsim_world *one = ghost_scene(NULL, 2);
  ck_assert_int_eq(morsim_world_start(one), 0);
  ck_assert_int_eq(morsim_world_step(one, 10), 0);
  US_REQ_EQ(one, "s ka.motion set_speed [1.0, 0.0]", "s SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(one, 240), 0);
  morsim_pose alone;
  ck_assert_int_eq(morsim_object_get_pose(one, "ka", &alone), 0);
  morsim_world_free(one);
  /* db's side at y = -0.335, ka's front 0.57 ahead of it */
  ck_assert_double_eq_tol(alone.y, -0.335 - ATRV_LENGTH / 2, 0.01);

  morsim_world *a = ghost_scene("a", 0);
  morsim_world *b = ghost_scene("b", 1);
  attach(a);
  attach(b);
  PASS_UNTIL(ticks(a) >= 10 && ticks(b) >= 10, 5.0, );
  US_REQ_EQ(a, "s ka.motion set_speed [1.0, 0.0]", "s SUCCESS\n");
  uint64_t t0 = ticks(a);
  PASS_UNTIL(ticks(a) >= t0 + 240, 8.0, {
    morsim_pose k;
    ck_assert_int_eq(morsim_object_get_pose(a, "ka", &k), 0);
    ck_assert_msg(k.y < -0.335 - ATRV_LENGTH / 2 + 0.01, "ka at y = %.4f", k.y);
  });
  morsim_pose k;
  ck_assert_int_eq(morsim_object_get_pose(a, "ka", &k), 0);
  ck_assert_double_eq_tol(k.y, alone.y, 0.01);
  ck_assert_double_eq_tol(k.x, 3.0, 0.01);
  ck_assert_double_eq_tol(pose_x(b, "db"), 3.0, 1e-3);
  drop(a);
  drop(b);
  loop_done();
}
END_TEST

/* b drives its db (MotionVW, then a turn): on a, db's ghost is within
 * a tick's travel of b's db after every pass, yaw included; a's client
 * moves db (set_object_position, forwarded to b): b's db moves, and a's
 * ghost follows it from b's state, never elsewhere. */
START_TEST(ghost_moves_with_its_owner) {
  morsim_world *a = ghost_scene("a", 0);
  morsim_world *b = ghost_scene("b", 1);
  attach_both(a, b, 10);
  US_REQ_EQ(b, "s db.motion set_speed [0.5, 0.2]", "s SUCCESS\n");
  uint64_t t0 = ticks(b);
  double tol = 3 * 0.5 / 60 + 2e-3;
  PASS_UNTIL(ticks(b) >= t0 + 120, 6.0, {
    morsim_pose pa;
    morsim_pose pb;
    ck_assert_int_eq(morsim_object_get_pose(a, "db", &pa), 0);
    ck_assert_int_eq(morsim_object_get_pose(b, "db", &pb), 0);
    ck_assert_msg(hypot(pa.x - pb.x, pa.y - pb.y) < tol && fabs(pa.yaw - pb.yaw) < 3 * 0.2 / 60 + 2e-3,
                  "a's ghost of db at (%.4f, %.4f, %.4f), b's db at (%.4f, %.4f, %.4f)", pa.x, pa.y, pa.yaw,
                  pb.x, pb.y, pb.yaw);
  });
  ck_assert_double_gt(pose_x(a, "db"), 3.0 + 0.5); /* it did move, about 1 m */
  US_REQ_EQ(b, "s db.motion set_speed [0.0, 0.0]", "s SUCCESS\n");
  /* Teleported by a's client: b does it, a's ghost follows b. */
  client cl;
  client_open(&cl, a);
  client_send(&cl, "m simulation set_object_position [\"db\", [8.0, 2.0, 0.1]]\n");
  expect_line(&cl, "m SUCCESS\n");
  close(cl.fd);
  /* b's x of db by b's tick: a's ghost is always one of the last few. */
  static double hx[4096];
  uint64_t t = ticks(a), from = ticks(b);
  ck_assert_uint_lt(from + 64, 4096);
  for (uint64_t k = 0; k < 4096; k++) hx[k] = NAN;
  PASS_UNTIL(ticks(a) >= t + 30, 5.0, {
    uint64_t tb = ticks(b);
    hx[tb] = pose_x(b, "db");
    double xa = pose_x(a, "db");
    int seen = 0;
    for (uint64_t k = tb >= from + 3 ? tb - 3 : from; k <= tb && !seen; k++) seen = fabs(hx[k] - xa) < tol;
    ck_assert_msg(seen || tb < from + 2, "a's ghost of db at x = %.4f, b's db at %.4f (b's tick %llu)", xa,
                  hx[tb], (unsigned long long)tb);
  });
  ck_assert_double_eq_tol(pose_x(b, "db"), 8.0, 0.02);
  ck_assert_double_eq_tol(pose_x(a, "db"), pose_x(b, "db"), 1e-3);
  drop_both(a, b);
}
END_TEST

/* ---------------------------------------------------------- forwarding */

/* A client of a asks b's components: answered as b answers them itself,
 * the ids intact; an async goto is preempted by a second one and the
 * second cancelled, stopping b's robot on b. */
START_TEST(requests_forwarded_to_the_owner) {
  morsim_world *a = node_world("a", 0, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  morsim_world *b = node_world("b", 1, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  attach_both(a, b, 5);
  client c;
  client_open(&c, a);
  /* Sync: the same answer as b's own (in process on b). */
  char want[8192];
  copy_answer(want, sizeof want, us_req(b, "f1 rb.wp get_properties"));
  ck_assert_msg(strncmp(want, "f1 SUCCESS {", 12) == 0, "%s", want);
  client_send(&c, "f1 rb.wp get_properties\n");
  expect_line(&c, want);
  copy_answer(want, sizeof want, us_req(b, "f2 rb.wp setdest [\"far\"]"));
  ck_assert_msg(strncmp(want, "f2 FAILED ", 10) == 0, "%s", want);
  client_send(&c, "f2 rb.wp setdest [\"far\"]\n");
  expect_line(&c, want);
  /* Its data: b's pose, x = 5. */
  client_send(&c, "f3 rb.pose get_local_data\n");
  char line[8192];
  ck_assert(client_line(&c, line, sizeof line, 5.0));
  cJSON *j = us_payload(line, "f3");
  ck_assert_double_eq_tol(cJSON_GetObjectItemCaseSensitive(j, "x")->valuedouble, 5.0, 1e-9);
  cJSON_Delete(j);
  /* Pipelined, local and forwarded: each answer with its id, the
   * forwarded ones in the order asked. (Not MORSE's order: a's own answer,
   * p2, comes at once, before p1's is back from b.) */
  client_send(&c, "p1 rb.wp get_status\np2 ra.pose get_local_data\np3 rb.wp get_status\n");
  int got[3] = {0, 0, 0}, order = 0;
  for (int k = 0; k < 3; k++) {
    ck_assert(client_line(&c, line, sizeof line, 5.0));
    if (strncmp(line, "p2 SUCCESS {", 12) == 0) {
      got[1]++;
    } else if (strcmp(line, "p1 SUCCESS \"Arrived\"\n") == 0) {
      got[0]++;
      ck_assert_int_eq(order++, 0);
    } else {
      ck_assert_msg(strcmp(line, "p3 SUCCESS \"Arrived\"\n") == 0, "%s", line);
      got[2]++;
      ck_assert_int_eq(order++, 1);
    }
  }
  ck_assert(got[0] == 1 && got[1] == 1 && got[2] == 1);
  /* Async: g1 runs on b... */
  client_send(&c, "g1 rb.wp goto [40.0, 0.0, 0.0, 0.5, 1.0]\n");
  PASS_UNTIL(strcmp(us_req(b, "s rb.wp get_status"), "s SUCCESS \"Transit\"\n") == 0, 5.0, );
  expect_silence(&c, 0.1);
  /* A builtin service under the same id is that, not a cancel of g1: it
   * is answered here, and g1 runs on. */
  client_send(&c, "g1 simulation list_robots\n");
  expect_line(&c, "g1 SUCCESS [\"ra\", \"rb\", \"rd\"]\n");
  PASS_FOR(0.1, );
  US_REQ_EQ(b, "s rb.wp get_status", "s SUCCESS \"Transit\"\n");
  /* ...is preempted by g2 from the same client (MORSE's interruptible
   * service)... */
  client_send(&c, "g2 rb.wp goto [40.0, 10.0, 0.0, 0.5, 1.0]\n");
  expect_line(&c, "g1 PREEMPTED\n");
  PASS_FOR(0.2, );
  /* ...and g2 cancelled from a: b's robot stops where it is. */
  client_send(&c, "g2 cancel\n");
  expect_line(&c, "g2 PREEMPTED\n");
  PASS_FOR(0.1, );
  double x = pose_x(b, "rb");
  uint64_t t = ticks(b);
  PASS_UNTIL(ticks(b) >= t + 30, 5.0, );
  ck_assert_double_eq(pose_x(b, "rb"), x);
  ck_assert_double_gt(x, 5.0);
  expect_silence(&c, 0.1);
  /* A simulation service about b's robot, asked on a: b runs it (its
   * answer back on a), and a's ghost follows. */
  client_send(&c, "o1 simulation set_object_position [\"rb\", [6.0, -2.0, 0.1]]\n");
  expect_line(&c, "o1 SUCCESS\n");
  ck_assert_double_eq_tol(pose_x(b, "rb"), 6.0, 1e-9);
  PASS_UNTIL(pose_x(a, "rb") == pose_x(b, "rb"), 2.0, );
  /* In process, a cannot wait for b's answer: refused, naming b. */
  const char *ans = us_req(a, "i1 rb.wp get_status");
  ck_assert_msg(strncmp(ans, "i1 FAILED ", 10) == 0 && strstr(ans, "node b"), "%s", ans);
  close(c.fd);
  PASS_FOR(0.05, );
  drop_both(a, b);
}
END_TEST

/* ------------------------------------------------------------- streams */

/* A client of a world's stream port for component `name`. */
static void stream_open(client *c, morsim_world *w, const char *name) {
  int port = morsim_world_stream_port(w, name);
  ck_assert_msg(port > 0, "%s: %s", name, morsim_world_errmsg(w));
  c->fd = socket(AF_INET, SOCK_STREAM, 0);
  ck_assert_int_ge(c->fd, 0);
  c->len = 0;
  struct sockaddr_in sa = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ck_assert_int_eq(connect(c->fd, (struct sockaddr *)&sa, sizeof sa), 0);
  ck_assert_int_eq(fcntl(c->fd, F_SETFL, O_NONBLOCK), 0);
}

/* b's Pose stream read on a: every line a gives is one of b's own lines
 * (its stream read on b at the same time); a command line written to b's
 * MotionVW stream on a drives b's robot (and a's ghost of it). */
START_TEST(streams_through_another_node) {
  morsim_world *a = node_world("a", 0, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  morsim_world *b = node_world("b", 1, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  attach(a);
  attach(b);
  /* Every node binds every stream: a and b each have a port for rd.pose. */
  ck_assert_int_ne(morsim_world_stream_port(a, "rd.pose"), morsim_world_stream_port(b, "rd.pose"));
  PASS_UNTIL(ticks(a) >= 5 && ticks(b) >= 5, 5.0, );
  client sb, sa;
  stream_open(&sb, b, "rd.pose");
  stream_open(&sa, a, "rd.pose");
  /* rd moves on b (its stream written on a, below): lines differ by tick. */
  client cmd;
  stream_open(&cmd, a, "rd.motion");
  client_send(&cmd, "{\"v\": 1.0, \"w\": 0.0}\n");
  static char blines[400][256];
  int nb = 0, na = 0, matched = 0;
  char line[512];
  double until = now_s() + 6.0;
  while (na < 60 && now_s() < until) {
    while (nb < 400 && client_line(&sb, blines[nb], sizeof blines[0], 0)) nb++;
    if (!client_line(&sa, line, sizeof line, 0)) {
      pass();
      continue;
    }
    na++;
    /* b's own line of that tick may come a pass later: read b a bit more. */
    int found = 0;
    double t = now_s() + 1.0;
    for (;;) {
      while (nb < 400 && client_line(&sb, blines[nb], sizeof blines[0], 0)) nb++;
      for (int k = 0; k < nb && !found; k++) found = strcmp(blines[k], line) == 0;
      if (found || now_s() >= t) break;
      pass();
    }
    ck_assert_msg(found, "a's line of rd.pose is none of b's: %s", line);
    matched++;
  }
  ck_assert_int_ge(matched, 60);
  /* The command went through: rd moved on b, and a's ghost follows. */
  double xb = pose_x(b, "rd");
  ck_assert_double_gt(xb, 20.2);
  PASS_UNTIL(pose_x(a, "rd") > 20.2, 2.0, );
  close(cmd.fd);
  close(sa.fd);
  close(sb.fd);
  PASS_FOR(0.05, );
  drop_both(a, b);
}
END_TEST

/* A fleet over both nodes (ra of a, rd of b; doc/cluster.md "Fleets
 * across nodes"): its sensor stream on a carries both members, rd's record
 * of b's tick before the line's (lockstep) and byte for byte b's own; its
 * command stream on a drives rd on b; b gone: a's line has ra only, and a
 * record for rd is refused naming b. */
static morsim_world *fleet_node(const char *node, int slot) {
  morsim_world *w = node_world(node, slot, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  ck_assert_int_eq(morsim_world_set_tick_rate(w, 50), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "ra.motion"), 0);
  char scene[512];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"fleets\": [{\"name\": \"swarm\", \"robots\": [\"rd\", \"ra\"], "
           "\"sensor\": \"pose\", \"actuator\": \"motion\", \"sensor_port\": %d, \"actuator_port\": %d}]}",
           stream_hint + 10, stream_hint + 20);
  int rc = morsim_world_load_scene(w, scene, strlen(scene));
  ck_assert_msg(rc == 0, "load: %s", morsim_world_errmsg(w));
  return w;
}

/* The record of `robot` in a fleet line, as its exact text, into out. */
static int fleet_record(const char *line, const char *robot, char *out, size_t cap) {
  char key[64];
  snprintf(key, sizeof key, "\"%s\":", robot);
  const char *p = strstr(line, key);
  if (!p) return 0;
  p += strlen(key);
  while (*p == ' ') p++;
  const char *e = strchr(p, '}'); /* a Pose record has no nested object */
  ck_assert_ptr_nonnull(e);
  size_t n = (size_t)(e - p) + 1;
  ck_assert_uint_lt(n, cap);
  memcpy(out, p, n);
  out[n] = '\0';
  return 1;
}

static double record_time(const char *rec) {
  const char *t = strstr(rec, "\"timestamp\":");
  ck_assert_ptr_nonnull(t);
  return strtod(t + 12, NULL);
}

/* A fleet stream's client (its port from get_stream_port). */
static void fleet_open(client *c, morsim_world *w, const char *name) {
  char req[128];
  snprintf(req, sizeof req, "p simulation get_stream_port [\"%s\"]", name);
  const char *ans = us_req(w, req);
  ck_assert_msg(strncmp(ans, "p SUCCESS ", 10) == 0, "%s", ans);
  int port = atoi(ans + 10);
  ck_assert_int_gt(port, 0);
  c->fd = socket(AF_INET, SOCK_STREAM, 0);
  ck_assert_int_ge(c->fd, 0);
  c->len = 0;
  struct sockaddr_in sa = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ck_assert_int_eq(connect(c->fd, (struct sockaddr *)&sa, sizeof sa), 0);
  ck_assert_int_eq(fcntl(c->fd, F_SETFL, O_NONBLOCK), 0);
}

START_TEST(fleet_spans_nodes) {
  morsim_world *a = fleet_node("a", 0);
  morsim_world *b = fleet_node("b", 1);
  attach_both(a, b, 5);
  client fa, fb, cmd;
  fleet_open(&fa, a, "swarm.pose");
  fleet_open(&fb, b, "swarm.pose");
  fleet_open(&cmd, a, "swarm.motion");
  client_send(&cmd, "{\"rd\": {\"v\": 1.0, \"w\": 0.0}, \"ra\": {\"v\": 0.5, \"w\": 0.0}}\n");
  static char blines[600][1024];
  int nb = 0, full = 0, matched = 0;
  char line[1024], rec[512], rec_b[512];
  double first_rd = -1, last_rd = -1, until = now_s() + 8.0;
  while (full < 80 && now_s() < until) {
    while (nb < 600 && client_line(&fb, blines[nb], sizeof blines[0], 0)) nb++;
    if (!client_line(&fa, line, sizeof line, 0)) {
      pass();
      continue;
    }
    const char *ts = strstr(line, "{\"timestamp\":");
    ck_assert_ptr_nonnull(ts);
    double t = strtod(ts + 13, NULL);
    ck_assert_msg(fleet_record(line, "ra", rec, sizeof rec), "no ra in %s", line);
    ck_assert_double_eq_tol(record_time(rec), t, 1e-9); /* a's own: of a's tick */
    if (!fleet_record(line, "rd", rec, sizeof rec)) {
      ck_assert_msg(full == 0, "rd left out of a line after it came: %s", line);
      continue; /* b has not had a's interest yet */
    }
    full++;
    /* b's member: of b's tick before a's line, exactly. */
    ck_assert_msg(fabs(record_time(rec) - (t - 0.02)) < 1e-9, "rd's record is not a tick old: %s", line);
    double x = strtod(strstr(rec, "\"x\":") + 4, NULL);
    if (first_rd < 0) first_rd = x;
    last_rd = x;
    /* And it is b's own record of that tick, byte for byte. */
    double tb = now_s() + 1.0;
    int found = 0;
    for (;;) {
      while (nb < 600 && client_line(&fb, blines[nb], sizeof blines[0], 0)) nb++;
      for (int k = nb - 1; k >= 0 && !found; k--) {
        const char *bt = strstr(blines[k], "{\"timestamp\":");
        if (!bt || fabs(strtod(bt + 13, NULL) - record_time(rec)) > 1e-9) continue;
        ck_assert(fleet_record(blines[k], "rd", rec_b, sizeof rec_b));
        ck_assert_str_eq(rec, rec_b);
        found = 1;
      }
      if (found || now_s() >= tb || nb >= 600) break;
      pass();
    }
    matched += found;
  }
  ck_assert_int_ge(full, 80);
  ck_assert_int_ge(matched, 10); /* b's reader loses lines (latest wins): some */
  ck_assert_double_gt(last_rd, first_rd + 0.5); /* driven through a */
  ck_assert_double_gt(pose_x(b, "rd"), 20.5);
  ck_assert_double_gt(pose_x(b, "ra"), 0.2); /* a's ghost of it too */
  /* A record that is not an object: refused on a, as on one node. */
  client_send(&cmd, "{\"rd\": 7}\n");
  PASS_UNTIL(logged(0, "fleet swarm.motion: 1 record(s) that are not JSON objects skipped (first: robot 'rd')"),
             5.0, );
  /* b gone: a's lines go on with ra only; records for rd are refused. */
  close(fb.fd);
  drop(b);
  b = NULL;
  PASS_UNTIL(logged(0, "cluster: node b is gone"), 5.0, );
  PASS_FOR(0.1, while (client_line(&fa, line, sizeof line, 0)) {});
  int after = 0;
  until = now_s() + 5.0;
  while (after < 20 && now_s() < until) {
    if (!client_line(&fa, line, sizeof line, 0)) {
      pass();
      continue;
    }
    ck_assert_msg(!strstr(line, "\"rd\""), "a gone node's member in %s", line);
    ck_assert_msg(strstr(line, "\"ra\""), "no ra in %s", line);
    after++;
  }
  ck_assert_int_ge(after, 20);
  client_send(&cmd, "{\"rd\": {\"v\": 1.0, \"w\": 0.0}, \"ra\": {\"v\": 0.0, \"w\": 0.0}}\n");
  PASS_UNTIL(logged(0, "fleet swarm.motion: 1 record(s) for robots of node b, which is gone, skipped "
                       "(first: robot 'rd')"),
             5.0, );
  close(cmd.fd);
  close(fa.fd);
  PASS_FOR(0.05, );
  drop(a);
  loop_done();
}
END_TEST

/* -------------------------------------------------------------- faults */

/* b leaves (its world freed): a notices at once, fails what it had sent
 * there naming b, answers FAILED naming b for b's robot, keeps ticking
 * alone with b's ghost where last seen; a new b joins at a's tick, and
 * lockstep holds again. */
START_TEST(node_leaves_and_rejoins) {
  morsim_world *a = node_world("a", 0, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  morsim_world *b = node_world("b", 1, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  attach_both(a, b, 10);
  status_state_is(a, "b", "alive");
  client c;
  client_open(&c, a);
  client_send(&c, "g1 rb.wp goto [40.0, 0.0, 0.0, 0.5, 1.0]\n");
  PASS_UNTIL(strcmp(us_req(b, "s rb.wp get_status"), "s SUCCESS \"Transit\"\n") == 0, 5.0, );
  PASS_FOR(0.2, );
  drop(b);
  b = NULL;
  expect_line(&c, "g1 FAILED \"node b is gone: the request's outcome is unknown\"\n");
  ck_assert_msg(logged(0, "cluster: node b is gone"), "a's log: %s", logs[0].text);
  status_state_is(a, "b", "gone");
  ck_assert_str_eq(morsim_robot_node(a, "rb"), "b");
  double ghost = pose_x(a, "rb");
  ck_assert_double_gt(ghost, 5.0); /* b's robot moved before it left */
  uint64_t t = ticks(a);
  PASS_UNTIL(ticks(a) >= t + 60, 5.0, );
  ck_assert_double_eq(pose_x(a, "rb"), ghost);
  client_send(&c, "h1 rb.wp get_status\n");
  expect_line(&c, "h1 FAILED \"rb.wp belongs to node b, which is gone\"\n");
  client_send(&c, "h2 ra.pose get_configurations\n");
  char line[4096];
  ck_assert(client_line(&c, line, sizeof line, 5.0));
  ck_assert_msg(strncmp(line, "h2 SUCCESS ", 11) == 0, "%s", line);
  /* b again: it joins at a's tick (not 0) and lockstep resumes. */
  b = node_world("b", 1, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  uint64_t at = ticks(a);
  attach(b);
  PASS_UNTIL(ticks(b) > at, 5.0, );
  ck_assert_msg(logged(1, "cluster: joining at tick"), "b's log: %s", logs[1].text);
  PASS_UNTIL(logged(0, "cluster: node b is back"), 5.0, );
  PASS_FOR(0.5, ck_assert_int_le(llabs(diff(a, b)), 1));
  ck_assert_uint_gt(ticks(b), at + 10);
  status_state_is(a, "b", "alive");
  /* b's robot is back at its start, and a sees it there. */
  PASS_UNTIL(pose_x(a, "rb") == 5.0, 2.0, );
  client_send(&c, "h3 rb.wp get_status\n");
  expect_line(&c, "h3 SUCCESS \"Arrived\"\n");
  close(c.fd);
  PASS_FOR(0.05, );
  drop_both(b, a);
}
END_TEST

/* b's loop stalls (a second host loop, not run: b neither ticks nor
 * publishes) for five leases: b is not gone (Cyclone's own threads keep
 * its liveliness, cluster.c: a slow or hung node is waited for, only a
 * vanished one is gone), so a waits a tick ahead of it all along; b's loop
 * runs again and both go on in lockstep. b meets a over loopback UDP (its
 * own DDS domain in this process, the same one on the wire). */
/* A pass of a second loop too; 0, to go in front of a condition. */
static int also(uv_loop_t *l) {
  uv_run(l, UV_RUN_NOWAIT);
  return 0;
}

START_TEST(stalled_node_is_waited_for) {
  uv_loop_t other;
  ck_assert_int_eq(uv_loop_init(&other), 0);
  morsim_world *a = node_world("a", 0, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  morsim_world *b = node_world("b", 1, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  ck_assert_int_eq(morsim_world_set_cluster_lease(a, 0.3), 0);
  ck_assert_int_eq(morsim_world_set_cluster_lease(b, 0.3), 0);
  ck_assert_int_eq(morsim_world_set_cluster_domain(b, OTHER_DOMAIN), 0);
  attach(a);
  int rc = morsim_world_attach(b, &other);
  ck_assert_msg(rc == 0, "attach = %d: %s", rc, morsim_world_errmsg(b));
  PASS_UNTIL(also(&other) || (ticks(a) >= 30 && ticks(b) >= 30), 8.0,
             ck_assert_int_le(llabs(diff(a, b)), 1));
  uint64_t tb = ticks(b);
  PASS_FOR(1.5, {
    ck_assert_uint_eq(ticks(b), tb);
    ck_assert_uint_le(ticks(a), tb + 1);
  });
  ck_assert_uint_eq(ticks(a), tb + 1);
  ck_assert_msg(!logged(0, "node b is gone"), "a's log: %s", logs[0].text);
  status_state_is(a, "b", "alive");
  PASS_UNTIL(also(&other) || ticks(b) >= tb + 100, 5.0, ck_assert_int_le(llabs(diff(a, b)), 1));
  ck_assert_msg(!logged(0, "node b is gone"), "a's log: %s", logs[0].text);
  drop(b);
  drop(a);
  ck_assert_int_eq(uv_loop_close(&other), 0);
  loop_done();
}
END_TEST

/* -------------------------------------------------------------- status */

START_TEST(cluster_status_service) {
  morsim_world *a = node_world("a", 0, 2, MORSIM_CLUSTER_FREE, 4);
  morsim_world *b = node_world("b", 1, 2, MORSIM_CLUSTER_FREE, 4);
  attach_both(a, b, 20);
  cJSON *j = cluster_status(a);
  us_keys_exactly(j, "node,time,skew,lease,tick,nodes,mirror_latency,state_samples_sent,state_bytes_sent,"
                     "state_samples_received,state_bytes_received,messages_sent,messages_received,"
                     "held_ticks");
  ck_assert_str_eq(cJSON_GetObjectItemCaseSensitive(j, "node")->valuestring, "a");
  ck_assert_str_eq(cJSON_GetObjectItemCaseSensitive(j, "time")->valuestring, "free");
  ck_assert_int_eq(cJSON_GetObjectItemCaseSensitive(j, "skew")->valueint, 4);
  ck_assert_double_eq(cJSON_GetObjectItemCaseSensitive(j, "lease")->valuedouble, 1.0);
  ck_assert_double_eq(cJSON_GetObjectItemCaseSensitive(j, "tick")->valuedouble, (double)ticks(a));
  const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(j, "nodes");
  us_keys_exactly(nodes, "a,b");
  const cJSON *na = cJSON_GetObjectItemCaseSensitive(nodes, "a");
  const cJSON *nb = cJSON_GetObjectItemCaseSensitive(nodes, "b");
  ck_assert_str_eq(cJSON_GetObjectItemCaseSensitive(na, "state")->valuestring, "self");
  ck_assert_str_eq(cJSON_GetObjectItemCaseSensitive(nb, "state")->valuestring, "alive");
  ck_assert_int_eq(cJSON_GetObjectItemCaseSensitive(na, "robots")->valueint, 1);
  ck_assert_int_eq(cJSON_GetObjectItemCaseSensitive(nb, "robots")->valueint, 2);
  /* b's tick as a last heard it: within the skew of a's. */
  double tb = cJSON_GetObjectItemCaseSensitive(nb, "tick")->valuedouble;
  ck_assert(tb >= (double)ticks(a) - 4 && tb <= (double)ticks(b));
  const cJSON *lat = cJSON_GetObjectItemCaseSensitive(j, "mirror_latency");
  ck_assert(cJSON_GetObjectItemCaseSensitive(lat, "samples")->valuedouble >= 10);
  ck_assert(cJSON_GetObjectItemCaseSensitive(lat, "worst")->valuedouble >= 0);
  ck_assert(cJSON_GetObjectItemCaseSensitive(j, "state_samples_sent")->valuedouble >= 20);
  ck_assert(cJSON_GetObjectItemCaseSensitive(j, "state_samples_received")->valuedouble >= 10);
  cJSON_Delete(j);
  /* Over a socket too. */
  client c;
  client_open(&c, b);
  client_send(&c, "s2 cluster status\n");
  char line[8192];
  ck_assert(client_line(&c, line, sizeof line, 5.0));
  j = us_payload(line, "s2");
  ck_assert_str_eq(cJSON_GetObjectItemCaseSensitive(j, "node")->valuestring, "b");
  cJSON_Delete(j);
  close(c.fd);
  PASS_FOR(0.05, );
  drop_both(a, b);
}
END_TEST

/* A world that is not a node answers FAILED, and runs the cluster scene
 * whole (no DDS): every robot is its own. */
START_TEST(status_outside_a_cluster) {
  morsim_world *w = us_world_new(1);
  add_robot(w, "ra", "a", 0.0);
  add_robot(w, "rb", "b", 5.0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "rb.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "rb.motion"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  US_REQ_EQ(w, "s cluster status",
            "s FAILED \"this simulation is not part of a cluster (morsim-server --node)\"\n");
  ck_assert_str_eq(morsim_robot_node(w, "rb"), "");
  US_REQ_EQ(w, "m rb.motion set_speed [1.0, 0.0]", "m SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_double_eq_tol(pose_x(w, "rb"), 6.0, 1e-9);
  morsim_world_free(w);
  loop_done();
}
END_TEST

/* ------------------------------------------------------ step and poll */

/* A node's time is the cluster's: stepping it by hand would tick it with
 * no lockstep and no state published, so morsim_world_step refuses, before
 * start (nothing is started) and after; polling (which never ticks)
 * works. */
START_TEST(step_refused_on_a_node) {
  morsim_world *a = node_world("a", 0, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  int rc = morsim_world_step(a, 1);
  ck_assert_int_eq(rc, MORSIM_ESTATE);
  ck_assert_msg(strstr(morsim_world_errmsg(a), "cluster"), "%s", morsim_world_errmsg(a));
  ck_assert_int_lt(morsim_world_service_port(a), 0); /* not started by the failed step */
  ck_assert_int_eq(morsim_world_start(a), 0);
  ck_assert_int_eq(morsim_world_step(a, 5), MORSIM_ESTATE);
  ck_assert_msg(strstr(morsim_world_errmsg(a), "node a"), "%s", morsim_world_errmsg(a));
  ck_assert_uint_eq(ticks(a), 0);
  ck_assert_int_eq(morsim_world_step(a, 0), MORSIM_ESTATE);
  for (int i = 0; i < 20; i++) {
    ck_assert_int_eq(morsim_world_poll(a), 0);
    usleep(1000);
  }
  ck_assert_uint_eq(ticks(a), 0);
  /* Attached, it is refused too (the loop drives time). */
  morsim_world *b = node_world("b", 1, 2, MORSIM_CLUSTER_LOCKSTEP, 0);
  attach(b);
  ck_assert_int_eq(morsim_world_step(b, 1), MORSIM_ESTATE);
  ck_assert_int_eq(morsim_world_poll(b), MORSIM_ESTATE);
  drop(b);
  morsim_world_free(a);
  loop_done();
}
END_TEST

static Suite *suite(void) {
  Suite *s = suite_create("cluster");
  TCase *t = tcase_create("dds");
  tcase_add_checked_fixture(t, setup, NULL);
  tcase_set_timeout(t, 12);
  tcase_add_test(t, join_waits_for_every_node);
  tcase_add_test(t, lockstep_holds_the_fast_node);
  tcase_add_test(t, lockstep_gated_by_one_nodes_sync);
  tcase_add_test(t, free_mode_bounded_skew);
  tcase_add_test(t, mirror_follows_the_owner);
  tcase_add_test(t, ghost_stops_a_dynamic_robot);
  tcase_add_test(t, ghost_moves_with_its_owner);
  tcase_add_test(t, ghost_stops_a_kinematic_robot);
  tcase_add_test(t, requests_forwarded_to_the_owner);
  tcase_add_test(t, streams_through_another_node);
  tcase_add_test(t, fleet_spans_nodes);
  tcase_add_test(t, node_leaves_and_rejoins);
  tcase_add_test(t, stalled_node_is_waited_for);
  tcase_add_test(t, cluster_status_service);
  tcase_add_test(t, status_outside_a_cluster);
  tcase_add_test(t, step_refused_on_a_node);
  suite_add_tcase(s, t);
  return s;
}

int main(void) {
  us_cluster_private_domain(0); /* before the first world starts DDS */
  SRunner *r = srunner_create(suite());
  srunner_run_all(r, CK_NORMAL);
  int failed = srunner_ntests_failed(r);
  srunner_free(r);
  return failed ? 1 : 0;
}
