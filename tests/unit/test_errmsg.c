/* morsim_world_errmsg for every public function of morsim.h and uv.h that
 * takes a world (the rule is in morsim.h at morsim_world_errmsg): a failing
 * call sets a message naming its problem, a later failure with another
 * cause replaces it, a success clears it. Every check starts from a stale
 * message left by an unrelated failure, so a call that fails with a bare
 * code, or succeeds without clearing, shows. */
#include <arpa/inet.h>
#include <check.h>
#include <math.h>
#include <netinet/in.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "morsim/morsim.h"
#include "morsim/uv.h"
#include "unit_support.h"

#define STALE "stale-message-from-before"

/* Leaves an unrelated failure's message on `w`. */
static void stale(morsim_world *w) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, STALE, &p), MORSIM_ENOENT);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), STALE));
}

/* `call` fails with `code` and the message names `needle`, not the stale one. */
#define FAILS(w, call, code, needle)                                                                \
  do {                                                                                              \
    int rc_ = (call);                                                                               \
    const char *m_ = morsim_world_errmsg(w);                                                        \
    ck_assert_msg(rc_ == (code), "%s = %d (%s), expected %s", #call, rc_, morsim_err_name(rc_),     \
                  morsim_err_name(code));                                                           \
    ck_assert_msg(strstr(m_, STALE) == NULL, "%s kept the previous message '%s'", #call, m_);       \
    ck_assert_msg(strstr(m_, (needle)) != NULL, "%s: message '%s' does not name '%s'", #call, m_,   \
                  (needle));                                                                        \
  } while (0)

/* `call` succeeds (0 or a non-negative count) and leaves no message. */
#define SUCCEEDS(w, call)                                                                        \
  do {                                                                                           \
    int rc_ = (call);                                                                            \
    ck_assert_msg(rc_ >= 0, "%s = %d (%s): %s", #call, rc_, morsim_err_name(rc_),                \
                  morsim_world_errmsg(w));                                                       \
    ck_assert_msg(*morsim_world_errmsg(w) == '\0', "%s succeeded but left the message '%s'", #call, \
                  morsim_world_errmsg(w));                                                       \
  } while (0)

static morsim_world *w;

static void setup(void) {
  w = us_world_new(1);
  morsim_world_set_log_level(w, MORSIM_LOG_ERROR);
}

static void teardown(void) {
  morsim_world_free(w);
  w = NULL;
}

/* A world with a robot, a streamed pose sensor and an actuator, started. */
static morsim_world *started_world(void) {
  morsim_world *s = us_world_new(1);
  morsim_world_set_log_level(s, MORSIM_LOG_ERROR);
  ck_assert_int_eq(morsim_robot_add(s, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(s, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add_stream(s, "robot.pose", 0), 0);
  ck_assert_int_eq(morsim_component_add(s, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_world_start(s), 0);
  return s;
}

/* A listening loopback socket: its port is busy until closed. */
static int busy_port(int *port) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  ck_assert_int_ge(fd, 0);
  struct sockaddr_in a = {.sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
  ck_assert_int_eq(bind(fd, (struct sockaddr *)&a, sizeof a), 0);
  ck_assert_int_eq(listen(fd, 1), 0);
  socklen_t len = sizeof a;
  ck_assert_int_eq(getsockname(fd, (struct sockaddr *)&a, &len), 0);
  *port = ntohs(a.sin_port);
  return fd;
}

static void port_text(char *out, size_t n, int port) { snprintf(out, n, "%d", port); }

/* ------------------------------------------------------- configuration */

START_TEST(test_world_settings) {
  stale(w);
  FAILS(w, morsim_world_set_tick_rate(w, 0), MORSIM_ERANGE, "not 0");
  FAILS(w, morsim_world_set_tick_rate(w, 20000), MORSIM_ERANGE, "not 20000");
  SUCCEEDS(w, morsim_world_set_tick_rate(w, 30));

  stale(w);
  FAILS(w, morsim_world_set_time_strategy(w, 7), MORSIM_EINVAL, "time strategy 7");
  FAILS(w, morsim_world_set_time_strategy(w, -1), MORSIM_EINVAL, "time strategy -1");
  SUCCEEDS(w, morsim_world_set_time_strategy(w, MORSIM_TIME_FAST));

  stale(w);
  FAILS(w, morsim_world_set_time_scale(w, 0), MORSIM_ERANGE, "not 0");
  FAILS(w, morsim_world_set_time_scale(w, 5000), MORSIM_ERANGE, "not 5000");
  SUCCEEDS(w, morsim_world_set_time_scale(w, 2));

  char longname[200];
  memset(longname, 'a', sizeof longname - 1);
  longname[sizeof longname - 1] = '\0';
  stale(w);
  FAILS(w, morsim_world_set_bind_address(w, ""), MORSIM_EINVAL, "bind address is empty");
  FAILS(w, morsim_world_set_bind_address(w, longname), MORSIM_EINVAL, "longer than");
  SUCCEEDS(w, morsim_world_set_bind_address(w, "127.0.0.1"));

  stale(w);
  FAILS(w, morsim_world_set_service_port(w, -1), MORSIM_ERANGE, "port -1");
  FAILS(w, morsim_world_set_service_port(w, 70000), MORSIM_ERANGE, "port 70000");
  SUCCEEDS(w, morsim_world_set_service_port(w, 0));

  stale(w);
  FAILS(w, morsim_world_set_time_sync(w, 1, -1), MORSIM_ERANGE, "port -1");
  FAILS(w, morsim_world_set_time_sync(w, 1, 70000), MORSIM_ERANGE, "port 70000");
  SUCCEEDS(w, morsim_world_set_time_sync(w, 0, 0));

  stale(w);
  FAILS(w, morsim_world_set_environment(w, NULL), MORSIM_EINVAL, "environment name is NULL");
  FAILS(w, morsim_world_set_environment(w, longname), MORSIM_EINVAL, "longer than");
  SUCCEEDS(w, morsim_world_set_environment(w, "empty"));

  stale(w);
  FAILS(w, morsim_world_set_gravity(w, NAN), MORSIM_ERANGE, "gravity nan");
  FAILS(w, morsim_world_set_gravity(w, 2000), MORSIM_ERANGE, "gravity 2000");
  SUCCEEDS(w, morsim_world_set_gravity(w, 9));

  stale(w);
  FAILS(w, morsim_world_set_memory_budget(w, 100), MORSIM_ERANGE, "not 100 bytes");
  FAILS(w, morsim_world_set_memory_budget(w, 0), MORSIM_ERANGE, "not 0 bytes");
  SUCCEEDS(w, morsim_world_set_memory_budget(w, (size_t)2 << 20));

  stale(w);
  FAILS(w, morsim_world_set_max_connections(w, 0), MORSIM_ERANGE, "not 0");
  FAILS(w, morsim_world_set_max_connections(w, -5), MORSIM_ERANGE, "not -5");
  SUCCEEDS(w, morsim_world_set_max_connections(w, 100));

  stale(w);
  FAILS(w, morsim_world_set_log_level(w, 9), MORSIM_EINVAL, "log level 9");
  FAILS(w, morsim_world_set_log_level(w, -1), MORSIM_EINVAL, "log level -1");
  SUCCEEDS(w, morsim_world_set_log_level(w, MORSIM_LOG_ERROR));

  /* these cannot fail before start: a success still clears */
  stale(w);
  SUCCEEDS(w, morsim_world_set_relative_time(w, 1));
  stale(w);
  SUCCEEDS(w, morsim_world_set_seed(w, 7));
  stale(w);
  SUCCEEDS(w, morsim_world_set_log_callback(w, us_log_fn, NULL));
}
END_TEST

START_TEST(test_configuration_after_start_names_the_call) {
  /* Each configuration call on a started world fails with its own name,
   * replacing whatever the previous one said. */
  morsim_world *s = started_world();
  morsim_pose p = {0};
  stale(s);
  FAILS(s, morsim_world_set_tick_rate(s, 30), MORSIM_ESTATE, "morsim_world_set_tick_rate");
  FAILS(s, morsim_world_set_bind_address(s, "127.0.0.1"), MORSIM_ESTATE, "morsim_world_set_bind_address");
  FAILS(s, morsim_world_set_service_port(s, 0), MORSIM_ESTATE, "morsim_world_set_service_port");
  FAILS(s, morsim_world_set_time_sync(s, 0, 0), MORSIM_ESTATE, "morsim_world_set_time_sync");
  FAILS(s, morsim_world_set_relative_time(s, 1), MORSIM_ESTATE, "morsim_world_set_relative_time");
  FAILS(s, morsim_world_set_environment(s, "empty"), MORSIM_ESTATE, "morsim_world_set_environment");
  FAILS(s, morsim_world_set_gravity(s, 9), MORSIM_ESTATE, "morsim_world_set_gravity");
  FAILS(s, morsim_world_set_seed(s, 1), MORSIM_ESTATE, "morsim_world_set_seed");
  FAILS(s, morsim_world_set_memory_budget(s, (size_t)2 << 20), MORSIM_ESTATE, "morsim_world_set_memory_budget");
  FAILS(s, morsim_robot_add(s, "ATRV", "r2"), MORSIM_ESTATE, "morsim_robot_add");
  FAILS(s, morsim_component_add(s, "Pose", "robot.p2"), MORSIM_ESTATE, "morsim_component_add");
  FAILS(s, morsim_object_set_pose(s, "robot", &p), MORSIM_ESTATE, "morsim_object_set_pose");
  FAILS(s, morsim_object_set_property(s, "robot", "mass", "3"), MORSIM_ESTATE, "morsim_object_set_property");
  FAILS(s, morsim_component_set_frequency(s, "robot.pose", 5), MORSIM_ESTATE, "morsim_component_set_frequency");
  FAILS(s, morsim_component_set_level(s, "robot.pose", "x"), MORSIM_ESTATE, "morsim_component_set_level");
  FAILS(s, morsim_component_add_stream(s, "robot.pose", 0), MORSIM_ESTATE, "morsim_component_add_stream");
  FAILS(s, morsim_component_add_service(s, "robot.pose"), MORSIM_ESTATE, "morsim_component_add_service");
  FAILS(s, morsim_world_load_scene(s, "{}", 2), MORSIM_ESTATE, "before starting");
  /* and the calls allowed at any time still succeed and clear it */
  SUCCEEDS(s, morsim_world_set_time_scale(s, 1));
  stale(s);
  SUCCEEDS(s, morsim_world_set_max_connections(s, 10));
  morsim_world_free(s);
}
END_TEST

/* --------------------------------------------------- robots, components */

START_TEST(test_robots_and_components) {
  stale(w);
  FAILS(w, morsim_robot_add(w, NULL, "r"), MORSIM_EINVAL, "NULL");
  FAILS(w, morsim_robot_add(w, "Tank", "r"), MORSIM_ETYPE, "Tank");
  FAILS(w, morsim_robot_add(w, "ATRV", "a.b"), MORSIM_ENAME, "a.b");
  SUCCEEDS(w, morsim_robot_add(w, "ATRV", "robot"));
  stale(w);
  FAILS(w, morsim_robot_add(w, "ATRV", "robot"), MORSIM_EEXIST, "robot");

  stale(w);
  FAILS(w, morsim_component_add(w, "Pose", NULL), MORSIM_EINVAL, "NULL");
  FAILS(w, morsim_component_add(w, "Sonar9", "robot.s"), MORSIM_ETYPE, "Sonar9");
  FAILS(w, morsim_component_add(w, "Pose", "nobody.pose"), MORSIM_ENOENT, "nobody");
  SUCCEEDS(w, morsim_component_add(w, "Pose", "robot.pose"));

  morsim_pose p = {1, 2, 0.1, 0, 0, 0}, bad = {NAN, 0, 0, 0, 0, 0}, far = {1e9, 0, 0, 0, 0, 0};
  stale(w);
  FAILS(w, morsim_object_set_pose(w, "ghost", &p), MORSIM_ENOENT, "ghost");
  FAILS(w, morsim_object_set_pose(w, "robot", NULL), MORSIM_EINVAL, "NULL");
  FAILS(w, morsim_object_set_pose(w, "robot", &bad), MORSIM_EINVAL, "finite");
  FAILS(w, morsim_object_set_pose(w, "robot", &far), MORSIM_ERANGE, "out of range");
  SUCCEEDS(w, morsim_object_set_pose(w, "robot", &p));

  stale(w);
  FAILS(w, morsim_object_set_property(w, "robot", NULL, "1"), MORSIM_EINVAL, "NULL");
  FAILS(w, morsim_object_set_property(w, "robot", "mass", "[1,"), MORSIM_EPARSE, "not JSON");
  FAILS(w, morsim_object_set_property(w, "robot", "colour", "1"), MORSIM_ENOPROP, "colour");
  FAILS(w, morsim_object_set_property(w, "robot", "mass", "NaN"), MORSIM_ERANGE, "mass");
  FAILS(w, morsim_object_set_property(w, "robot.pose", "nope", "1"), MORSIM_ENOPROP, "nope");
  SUCCEEDS(w, morsim_object_set_property(w, "robot", "mass", "30"));

  stale(w);
  FAILS(w, morsim_component_set_frequency(w, "ghost", 5), MORSIM_ENOENT, "ghost");
  FAILS(w, morsim_component_set_frequency(w, "robot.pose", 0), MORSIM_ERANGE, "frequency 0");
  SUCCEEDS(w, morsim_component_set_frequency(w, "robot.pose", 5));

  /* no type of the catalogue has levels yet, so this one cannot succeed */
  stale(w);
  FAILS(w, morsim_component_set_level(w, "robot.pose", NULL), MORSIM_EINVAL, "NULL");
  FAILS(w, morsim_component_set_level(w, "robot.pose", "bogus"), MORSIM_EINVAL, "bogus");
  FAILS(w, morsim_component_set_level(w, "ghost", "raw"), MORSIM_ENOENT, "ghost");

  stale(w);
  FAILS(w, morsim_component_add_stream(w, "robot", 0), MORSIM_EINVAL, "no data stream");
  FAILS(w, morsim_component_add_stream(w, "robot.pose", -1), MORSIM_ERANGE, "port -1");
  SUCCEEDS(w, morsim_component_add_stream(w, "robot.pose", 0));

  stale(w);
  FAILS(w, morsim_component_add_service(w, "ghost"), MORSIM_ENOENT, "ghost");
  FAILS(w, morsim_component_add_service(w, "spectre"), MORSIM_ENOENT, "spectre");
  SUCCEEDS(w, morsim_component_add_service(w, "robot.pose"));
}
END_TEST

START_TEST(test_load_scene) {
  static const char ok[] = "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\"}]}";
  static const char typo[] = "{\"morsim_scene\": 1, \"robotz\": []}";
  stale(w);
  FAILS(w, morsim_world_load_scene(w, NULL, 0), MORSIM_EINVAL, "NULL");
  FAILS(w, morsim_world_load_scene(w, "{", 1), MORSIM_EPARSE, "invalid JSON");
  FAILS(w, morsim_world_load_scene(w, typo, strlen(typo)), MORSIM_EPARSE, "robotz");
  SUCCEEDS(w, morsim_world_load_scene(w, ok, strlen(ok)));
}
END_TEST

/* ---------------------------------------------------------------- run */

START_TEST(test_start_step_run) {
  int port1, port2;
  int fd1 = busy_port(&port1), fd2 = busy_port(&port2);
  char p1[16], p2[16];
  port_text(p1, sizeof p1, port1);
  port_text(p2, sizeof p2, port2);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);

  /* start: a busy time-sync port, then another, then a free one */
  ck_assert_int_eq(morsim_world_set_time_sync(w, 1, port1), 0);
  stale(w);
  FAILS(w, morsim_world_start(w), MORSIM_EPORT, p1);
  ck_assert_int_eq(morsim_world_set_time_sync(w, 1, port2), 0);
  FAILS(w, morsim_world_start(w), MORSIM_EPORT, p2);
  /* step starts the world too: its start failure, then its own */
  FAILS(w, morsim_world_step(w, 1), MORSIM_EPORT, p2);
  FAILS(w, morsim_world_step(w, -1), MORSIM_EINVAL, "negative");
  /* run likewise */
  FAILS(w, morsim_world_run(w), MORSIM_EPORT, p2);
  close(fd2);
  SUCCEEDS(w, morsim_world_start(w));
  stale(w);
  SUCCEEDS(w, morsim_world_start(w)); /* already started: nothing to do, no failure */
  stale(w);
  SUCCEEDS(w, morsim_world_step(w, 2));
  ck_assert_uint_eq(morsim_world_tick_count(w), 2);

  /* stop, then run: returns at once, having succeeded */
  stale(w);
  SUCCEEDS(w, morsim_world_stop(w));
  stale(w);
  SUCCEEDS(w, morsim_world_run(w));
  close(fd1);
}
END_TEST

START_TEST(test_poll_and_stop) {
  stale(w);
  FAILS(w, morsim_world_poll(w), MORSIM_ESTATE, "start the world first");
  FAILS(w, morsim_world_stop(w), MORSIM_EINVAL, "has not started");
  ck_assert_int_eq(morsim_world_start(w), 0);
  stale(w);
  SUCCEEDS(w, morsim_world_poll(w));
  stale(w);
  SUCCEEDS(w, morsim_world_stop(w));
}
END_TEST

START_TEST(test_stop_async_leaves_the_message_alone) {
  /* it may run on another thread, so it never writes the message; stop,
   * its loop-thread twin, keeps the rule */
  stale(w);
  ck_assert_int_eq(morsim_world_stop_async(w), MORSIM_EINVAL);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), STALE));
  FAILS(w, morsim_world_stop(w), MORSIM_EINVAL, "has not started");
  ck_assert_int_eq(morsim_world_start(w), 0);
  stale(w);
  ck_assert_int_eq(morsim_world_stop_async(w), 0);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), STALE));
  SUCCEEDS(w, morsim_world_stop(w));
}
END_TEST

START_TEST(test_attach_detach) {
  uv_loop_t host;
  ck_assert_int_eq(uv_loop_init(&host), 0);
  stale(w);
  FAILS(w, morsim_world_detach(w), MORSIM_ESTATE, "not attached");
  FAILS(w, morsim_world_attach(w, NULL), MORSIM_EINVAL, "NULL");
  SUCCEEDS(w, morsim_world_attach(w, &host));
  stale(w);
  FAILS(w, morsim_world_attach(w, &host), MORSIM_ESTATE, "attach before the world starts");
  FAILS(w, morsim_world_run(w), MORSIM_ESTATE, "attached to a host loop");
  FAILS(w, morsim_world_poll(w), MORSIM_ESTATE, "driven elsewhere");
  FAILS(w, morsim_world_step(w, 1), MORSIM_ESTATE, "drives time");
  SUCCEEDS(w, morsim_world_detach(w));
  morsim_world_free(w);
  w = NULL;
  ck_assert_int_eq(uv_loop_close(&host), 0);

  /* a started world cannot attach */
  morsim_world *s = started_world();
  uv_loop_t other;
  ck_assert_int_eq(uv_loop_init(&other), 0);
  stale(s);
  FAILS(s, morsim_world_attach(s, &other), MORSIM_ESTATE, "attach before the world starts");
  FAILS(s, morsim_world_detach(s), MORSIM_ESTATE, "not attached");
  morsim_world_free(s);
  ck_assert_int_eq(uv_loop_close(&other), 0);
}
END_TEST

/* ------------------------------------------------------------ queries */

START_TEST(test_ports) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_stream(w, "robot.pose", 0), 0);
  stale(w);
  FAILS(w, morsim_world_service_port(w), MORSIM_ESTATE, "not started");
  FAILS(w, morsim_world_sync_port(w), MORSIM_ESTATE, "time sync is off");
  ck_assert_int_eq(morsim_world_set_time_sync(w, 1, 0), 0);
  FAILS(w, morsim_world_sync_port(w), MORSIM_ESTATE, "not started");
  FAILS(w, morsim_world_stream_port(w, NULL), MORSIM_EINVAL, "NULL");
  FAILS(w, morsim_world_stream_port(w, "ghost"), MORSIM_ENOENT, "ghost");
  FAILS(w, morsim_world_stream_port(w, "robot.motion"), MORSIM_ESTATE, "robot.motion has no data stream");
  FAILS(w, morsim_world_stream_port(w, "robot.pose"), MORSIM_ESTATE, "not started");
  int sync_port;
  int fd = busy_port(&sync_port);
  close(fd); /* free a moment ago: the sync port needs a number */
  ck_assert_int_eq(morsim_world_set_time_sync(w, 1, sync_port), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  stale(w);
  SUCCEEDS(w, morsim_world_service_port(w));
  stale(w);
  SUCCEEDS(w, morsim_world_sync_port(w));
  stale(w);
  SUCCEEDS(w, morsim_world_stream_port(w, "robot.pose"));
}
END_TEST

START_TEST(test_pose_and_data) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  morsim_pose p;
  char buf[4096];
  stale(w);
  FAILS(w, morsim_object_get_pose(w, "ghost", &p), MORSIM_ENOENT, "ghost");
  FAILS(w, morsim_object_get_pose(w, "robot", NULL), MORSIM_EINVAL, "NULL");
  SUCCEEDS(w, morsim_object_get_pose(w, "robot", &p));

  stale(w);
  FAILS(w, morsim_component_get_data(w, "ghost", buf, sizeof buf), MORSIM_ENOENT, "ghost");
  FAILS(w, morsim_component_get_data(w, "robot.pose", buf, 4), MORSIM_ESHORT, "does not fit in 4 bytes");
  FAILS(w, morsim_component_get_data(w, "robot.pose", NULL, 0), MORSIM_ESHORT, "does not fit in 0 bytes");
  SUCCEEDS(w, morsim_component_get_data(w, "robot.pose", buf, sizeof buf));
}
END_TEST

START_TEST(test_request) {
  char buf[4096];
  stale(w);
  FAILS(w, morsim_world_request(w, "1 time now", 10, buf, sizeof buf), MORSIM_ESTATE, "start the world first");
  FAILS(w, morsim_world_request(w, NULL, 0, buf, sizeof buf), MORSIM_EINVAL, "request line is NULL");
  FAILS(w, morsim_world_request(w, "1 time now", 10, NULL, 5), MORSIM_EINVAL, "answer buffer is NULL");
  ck_assert_int_eq(morsim_world_start(w), 0);
  stale(w);
  FAILS(w, morsim_world_request(w, "1 time now", 10, buf, 4), MORSIM_ESHORT, "does not fit in 4 bytes");
  SUCCEEDS(w, morsim_world_request(w, "1 time now", 10, buf, sizeof buf));
  /* a request that fails inside is a FAILED answer, not a failed call,
   * even when the service calls a public function that fails */
  stale(w);
  SUCCEEDS(w, morsim_world_request(w, "2 time set_time_scale [0]", 25, buf, sizeof buf));
  ck_assert_ptr_nonnull(strstr(buf, "2 FAILED"));
}
END_TEST

START_TEST(test_getters_that_cannot_fail_leave_it) {
  /* time, tick count and quit flag cannot fail: the message stays, so it
   * can be printed next to them; the port getters can, and keep the rule */
  stale(w);
  (void)morsim_world_time(w);
  (void)morsim_world_tick_count(w);
  (void)morsim_world_quit_requested(w);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), STALE));
  FAILS(w, morsim_world_service_port(w), MORSIM_ESTATE, "not started");
  ck_assert_str_eq(morsim_world_errmsg(NULL), "no world");
}
END_TEST

static Suite *errmsg_suite(void) {
  Suite *s = suite_create("errmsg");
  TCase *tc = tcase_create("api");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, test_world_settings);
  tcase_add_test(tc, test_configuration_after_start_names_the_call);
  tcase_add_test(tc, test_robots_and_components);
  tcase_add_test(tc, test_load_scene);
  tcase_add_test(tc, test_start_step_run);
  tcase_add_test(tc, test_poll_and_stop);
  tcase_add_test(tc, test_stop_async_leaves_the_message_alone);
  tcase_add_test(tc, test_attach_detach);
  tcase_add_test(tc, test_ports);
  tcase_add_test(tc, test_pose_and_data);
  tcase_add_test(tc, test_request);
  tcase_add_test(tc, test_getters_that_cannot_fail_leave_it);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(errmsg_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
