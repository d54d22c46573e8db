/* Unit tests for the public world API (include/morsim/morsim.h): defaults,
 * setters and their range checks, naming rules, the catalogue, the state
 * machine around start, determinism, and the error-code helpers. (ATRV's
 * and MotionVW's physics facts, reference §4.1 and §4.2, are in
 * test_type_atrv.c and test_type_motion_vw.c.) */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <uv.h>

#define US_DRIVE_FIXTURE /* drive_world, pose_data: unit_support.h */
#include "unit_support.h"
#include "world/world.h"

static morsim_world *w;

static void setup(void) { w = us_world_new(1); }

static void teardown(void) {
  morsim_world_free(w);
  w = NULL;
}

/* errmsg is non-empty and mentions `needle` (case-insensitive). */
static void errmsg_mentions(const char *needle) {
  const char *m = morsim_world_errmsg(w);
  ck_assert_ptr_nonnull(m);
  ck_assert_msg(*m != '\0', "empty errmsg (expected it to mention '%s')", needle);
  ck_assert_msg(strcasestr(m, needle) != NULL, "errmsg '%s' does not mention '%s'", m, needle);
}

#define CALL_FAILS(expr, code, needle)                                                    \
  do {                                                                                    \
    int rc_ = (expr);                                                                     \
    ck_assert_msg(rc_ == (code), "%s = %d (%s), expected %d (%s)", #expr, rc_,            \
                  morsim_err_name(rc_), (code), morsim_err_name(code));                   \
    if (needle) errmsg_mentions(needle);                                                  \
  } while (0)

/* ------------------------------------------------------------ defaults */

START_TEST(test_defaults) {
  morsim_world *d = NULL;
  ck_assert_int_eq(morsim_world_new(&d), 0);
  /* MORSE's defaults (header: 60 Hz, real time, 127.0.0.1, port 4000,
   * environment "empty", time-sync off on 6000) */
  ck_assert_double_eq(d->tick_rate, 60.0);
  ck_assert_int_eq(d->time_strategy, MORSIM_TIME_REALTIME);
  ck_assert_double_eq(d->time_scale, 1.0);
  ck_assert_str_eq(d->bind_address, "127.0.0.1");
  ck_assert_int_eq(d->service_port_cfg, 4000);
  ck_assert_int_eq(d->time_sync, 0);
  ck_assert_int_eq(d->sync_port_cfg, 6000);
  ck_assert_int_eq(d->relative_time, 0);
  ck_assert_str_eq(d->environment, "empty");
  ck_assert_double_eq(d->gravity, 9.81);
  ck_assert_int_eq(d->max_connections, 4096);
  ck_assert_int_eq(d->started, 0);
  ck_assert_ptr_nonnull(morsim_world_errmsg(d));
  ck_assert_str_eq(morsim_world_errmsg(d), "");
  /* the public queries before start (the port queries fail, saying why) */
  ck_assert_double_eq(morsim_world_time(d), 0.0);
  ck_assert_uint_eq(morsim_world_tick_count(d), 0);
  ck_assert_int_lt(morsim_world_service_port(d), 0);
  ck_assert_int_lt(morsim_world_sync_port(d), 0);
  ck_assert_int_eq(morsim_world_quit_requested(d), 0);
  morsim_world_free(d);
}
END_TEST

START_TEST(test_version) {
  ck_assert_uint_eq(morsim_version(), MORSIM_VERSION_HEX);
  char v[32];
  snprintf(v, sizeof v, "%d.%d.%d", MORSIM_VERSION_MAJOR, MORSIM_VERSION_MINOR,
           MORSIM_VERSION_PATCH);
  ck_assert_str_eq(morsim_version_string(), v);
}
END_TEST

START_TEST(test_free_null_and_new_null) {
  morsim_world_free(NULL);
  ck_assert_int_eq(morsim_world_new(NULL), MORSIM_EINVAL);
  ck_assert_ptr_nonnull(morsim_world_errmsg(NULL));
}
END_TEST

START_TEST(test_null_world_everywhere) {
  morsim_pose p = {0};
  char buf[16];
  ck_assert_int_eq(morsim_world_set_tick_rate(NULL, 60), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_set_time_strategy(NULL, 0), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_set_time_scale(NULL, 1), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_set_bind_address(NULL, "127.0.0.1"), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_set_service_port(NULL, 0), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_set_time_sync(NULL, 1, 0), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_set_relative_time(NULL, 1), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_set_environment(NULL, "empty"), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_set_gravity(NULL, 9.81), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_set_max_connections(NULL, 1), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_set_log_level(NULL, 0), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_set_log_callback(NULL, NULL, NULL), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_robot_add(NULL, "ATRV", "r"), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_component_add(NULL, "Pose", "r.p"), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_object_set_pose(NULL, "r", &p), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_object_set_property(NULL, "r", "mass", "1"), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_component_set_frequency(NULL, "r.p", 10), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_component_set_level(NULL, "r.p", "x"), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_component_add_stream(NULL, "r.p", 0), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_component_add_service(NULL, "r.p"), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_load_scene(NULL, "{}", 2), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_start(NULL), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_step(NULL, 1), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_request(NULL, "1 a b", 5, buf, sizeof buf), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_object_get_pose(NULL, "r", &p), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_component_get_data(NULL, "r.p", buf, sizeof buf), MORSIM_EINVAL);
  ck_assert_int_lt(morsim_world_stream_port(NULL, "r.p"), 0);
  ck_assert_double_eq(morsim_world_time(NULL), 0.0);
  ck_assert_uint_eq(morsim_world_tick_count(NULL), 0);
  ck_assert_int_eq(morsim_world_quit_requested(NULL), 0);
}
END_TEST

/* ------------------------------------------------------------- setters */

START_TEST(test_tick_rate_range) {
  CALL_FAILS(morsim_world_set_tick_rate(w, 0), MORSIM_ERANGE, "tick rate");
  CALL_FAILS(morsim_world_set_tick_rate(w, -60), MORSIM_ERANGE, "tick rate");
  CALL_FAILS(morsim_world_set_tick_rate(w, NAN), MORSIM_ERANGE, "tick rate");
  CALL_FAILS(morsim_world_set_tick_rate(w, INFINITY), MORSIM_ERANGE, "tick rate");
  CALL_FAILS(morsim_world_set_tick_rate(w, 10000.5), MORSIM_ERANGE, "10000");
  ck_assert_double_eq(w->tick_rate, 60.0);
  ck_assert_int_eq(morsim_world_set_tick_rate(w, 10000), 0);
  ck_assert_int_eq(morsim_world_set_tick_rate(w, 0.5), 0);
  ck_assert_double_eq(w->tick_rate, 0.5);
}
END_TEST

START_TEST(test_time_strategy_and_scale_range) {
  CALL_FAILS(morsim_world_set_time_strategy(w, 3), MORSIM_EINVAL, "strategy");
  ck_assert_int_eq(morsim_world_set_time_strategy(w, MORSIM_TIME_UNTHROTTLED), 0);
  CALL_FAILS(morsim_world_set_time_strategy(w, -1), MORSIM_EINVAL, "strategy");
  ck_assert_int_eq(morsim_world_set_time_strategy(w, MORSIM_TIME_FAST), 0);
  ck_assert_int_eq(w->time_strategy, MORSIM_TIME_FAST);
  CALL_FAILS(morsim_world_set_time_scale(w, 0), MORSIM_ERANGE, "time scale");
  CALL_FAILS(morsim_world_set_time_scale(w, -1), MORSIM_ERANGE, "time scale");
  CALL_FAILS(morsim_world_set_time_scale(w, NAN), MORSIM_ERANGE, "time scale");
  CALL_FAILS(morsim_world_set_time_scale(w, 1000.001), MORSIM_ERANGE, "time scale");
  ck_assert_double_eq(w->time_scale, 1.0);
  ck_assert_int_eq(morsim_world_set_time_scale(w, 1000), 0);
  ck_assert_int_eq(morsim_world_set_time_scale(w, 0.001), 0);
}
END_TEST

START_TEST(test_address_port_sync_range) {
  CALL_FAILS(morsim_world_set_bind_address(w, NULL), MORSIM_EINVAL, "address");
  CALL_FAILS(morsim_world_set_bind_address(w, ""), MORSIM_EINVAL, "address");
  char longaddr[200];
  memset(longaddr, '1', sizeof longaddr - 1);
  longaddr[sizeof longaddr - 1] = '\0';
  CALL_FAILS(morsim_world_set_bind_address(w, longaddr), MORSIM_EINVAL, "address");
  ck_assert_str_eq(w->bind_address, "127.0.0.1");
  CALL_FAILS(morsim_world_set_service_port(w, -1), MORSIM_ERANGE, "-1");
  CALL_FAILS(morsim_world_set_service_port(w, 65536), MORSIM_ERANGE, "65536");
  ck_assert_int_eq(morsim_world_set_service_port(w, 65535), 0);
  ck_assert_int_eq(morsim_world_set_service_port(w, 0), 0);
  CALL_FAILS(morsim_world_set_time_sync(w, 1, -1), MORSIM_ERANGE, "-1");
  CALL_FAILS(morsim_world_set_time_sync(w, 1, 70000), MORSIM_ERANGE, "70000");
  ck_assert_int_eq(w->time_sync, 0);
  ck_assert_int_eq(morsim_world_set_time_sync(w, 1, 0), 0); /* 0 keeps 6000 */
  ck_assert_int_eq(w->time_sync, 1);
  ck_assert_int_eq(w->sync_port_cfg, 6000);
  ck_assert_int_eq(morsim_world_set_time_sync(w, 0, 47399), 0);
  ck_assert_int_eq(w->sync_port_cfg, 47399);
}
END_TEST

START_TEST(test_environment_gravity_connections_log) {
  CALL_FAILS(morsim_world_set_environment(w, NULL), MORSIM_EINVAL, "environment");
  char longname[300];
  memset(longname, 'e', sizeof longname - 1);
  longname[sizeof longname - 1] = '\0';
  CALL_FAILS(morsim_world_set_environment(w, longname), MORSIM_EINVAL, "environment");
  ck_assert_int_eq(morsim_world_set_environment(w, "indoors-1/boxes"), 0);
  ck_assert_str_eq(w->environment, "indoors-1/boxes");
  CALL_FAILS(morsim_world_set_gravity(w, NAN), MORSIM_ERANGE, "gravity");
  CALL_FAILS(morsim_world_set_gravity(w, INFINITY), MORSIM_ERANGE, "gravity");
  CALL_FAILS(morsim_world_set_gravity(w, 1e6), MORSIM_ERANGE, "gravity");
  ck_assert_int_eq(morsim_world_set_gravity(w, 0), 0);
  ck_assert_int_eq(morsim_world_set_gravity(w, 3.71), 0);
  CALL_FAILS(morsim_world_set_max_connections(w, 0), MORSIM_ERANGE, "connection");
  CALL_FAILS(morsim_world_set_max_connections(w, -5), MORSIM_ERANGE, "connection");
  ck_assert_int_eq(morsim_world_set_max_connections(w, 1), 0);
  ck_assert_uint_eq(w->memory_budget, MORSIM_DEFAULT_MEMORY_BUDGET);
  CALL_FAILS(morsim_world_set_memory_budget(w, (1u << 20) - 1), MORSIM_ERANGE, "memory budget");
  CALL_FAILS(morsim_world_set_memory_budget(w, 0), MORSIM_ERANGE, "memory budget");
  ck_assert_int_eq(morsim_world_set_memory_budget(w, 1u << 20), 0);
  ck_assert_uint_eq(w->memory_budget, 1u << 20);
  CALL_FAILS(morsim_world_set_log_level(w, -1), MORSIM_EINVAL, "level");
  CALL_FAILS(morsim_world_set_log_level(w, 4), MORSIM_EINVAL, "level");
  ck_assert_int_eq(morsim_world_set_log_level(w, MORSIM_LOG_DEBUG), 0);
}
END_TEST

START_TEST(test_log_callback_receives_lines) {
  us_log log = {0};
  ck_assert_int_eq(morsim_world_set_log_callback(w, us_log_fn, &log), 0);
  /* below the level: not delivered (an unknown environment warns) */
  ck_assert_int_eq(morsim_world_set_log_level(w, MORSIM_LOG_ERROR), 0);
  ck_assert_int_eq(morsim_world_set_environment(w, "indoors-1/boxes"), 0);
  ck_assert_int_eq(log.count, 0);
  ck_assert_int_eq(morsim_world_set_log_level(w, MORSIM_LOG_WARNING), 0);
  ck_assert_int_eq(morsim_world_set_environment(w, "outdoors"), 0);
  ck_assert_int_eq(log.count, 1);
  ck_assert_ptr_nonnull(strstr(log.last, "outdoors"));
  ck_assert_int_eq(morsim_world_set_log_level(w, MORSIM_LOG_INFO), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  char expected[96];
  snprintf(expected, sizeof expected, "Socket service manager now listening on port %d.",
           morsim_world_service_port(w));
  ck_assert_str_eq(log.last, expected);
}
END_TEST

/* ------------------------------------------------------------- naming */

START_TEST(test_robot_names) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  CALL_FAILS(morsim_robot_add(w, "ATRV", "robot"), MORSIM_EEXIST, "robot");
  CALL_FAILS(morsim_robot_add(w, "ATRV", "a.b"), MORSIM_ENAME, "a.b");
  CALL_FAILS(morsim_robot_add(w, "ATRV", ""), MORSIM_ENAME, NULL);
  CALL_FAILS(morsim_robot_add(w, "ATRV", "a b"), MORSIM_ENAME, "a b");
  CALL_FAILS(morsim_robot_add(w, "ATRV", "tab\there"), MORSIM_ENAME, NULL);
  CALL_FAILS(morsim_robot_add(w, "ATRV", "nl\n"), MORSIM_ENAME, NULL);
  /* the pseudo-components' names are taken */
  CALL_FAILS(morsim_robot_add(w, "ATRV", "simulation"), MORSIM_EEXIST, "simulation");
  CALL_FAILS(morsim_robot_add(w, "ATRV", "time"), MORSIM_EEXIST, "time");
  CALL_FAILS(morsim_robot_add(w, "ATRV", "communication"), MORSIM_EEXIST, "communication");
  CALL_FAILS(morsim_robot_add(w, "Nope", "r2"), MORSIM_ETYPE, "Nope");
  CALL_FAILS(morsim_robot_add(w, "Pose", "r2"), MORSIM_ETYPE, "Pose");
  ck_assert_int_eq(morsim_robot_add(w, NULL, "r2"), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", NULL), MORSIM_EINVAL);
  /* UTF-8 and punctuation are fine */
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "r\xc3\xa9-2_x"), 0);
  ck_assert_int_eq(w->nobjects, 2);
}
END_TEST

START_TEST(test_component_names) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  CALL_FAILS(morsim_component_add(w, "Pose", "robot.pose"), MORSIM_EEXIST, "robot.pose");
  CALL_FAILS(morsim_component_add(w, "Pose", "pose"), MORSIM_ENAME, "pose");
  CALL_FAILS(morsim_component_add(w, "Pose", ".pose"), MORSIM_ENAME, NULL);
  CALL_FAILS(morsim_component_add(w, "Pose", "robot."), MORSIM_ENAME, NULL);
  CALL_FAILS(morsim_component_add(w, "Pose", "robot..pose"), MORSIM_ENAME, NULL);
  CALL_FAILS(morsim_component_add(w, "Pose", "robot.a b"), MORSIM_ENAME, NULL);
  CALL_FAILS(morsim_component_add(w, "Pose", ""), MORSIM_ENAME, NULL);
  CALL_FAILS(morsim_component_add(w, "Pose", "ghost.pose"), MORSIM_ENOENT, "ghost");
  /* a prefix of an existing robot's name is not that robot */
  CALL_FAILS(morsim_component_add(w, "Pose", "rob.pose"), MORSIM_ENOENT, "rob");
  CALL_FAILS(morsim_component_add(w, "Nope", "robot.x"), MORSIM_ETYPE, "Nope");
  CALL_FAILS(morsim_component_add(w, "ATRV", "robot.x"), MORSIM_ETYPE, "ATRV");
  ck_assert_int_eq(morsim_component_add(w, NULL, "robot.x"), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_component_add(w, "Pose", NULL), MORSIM_EINVAL);
  /* deeper names belong to their first segment's robot */
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.arm.pose"), 0);
  ck_assert_int_eq(w->nobjects, 3);
  ck_assert_str_eq(w->objects[2]->robot->name, "robot");
}
END_TEST

START_TEST(test_object_configuration_errors) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  morsim_pose p = {1, 2, 3, 0, 0, 0};
  CALL_FAILS(morsim_object_set_pose(w, "nope", &p), MORSIM_ENOENT, "nope");
  CALL_FAILS(morsim_object_set_pose(w, "robot", NULL), MORSIM_EINVAL, NULL);
  p.yaw = NAN;
  CALL_FAILS(morsim_object_set_pose(w, "robot", &p), MORSIM_EINVAL, "finite");
  p.yaw = 0;
  p.x = INFINITY;
  CALL_FAILS(morsim_object_set_pose(w, "robot", &p), MORSIM_EINVAL, "finite");

  CALL_FAILS(morsim_object_set_property(w, "robot.motion", "Nope", "1"), MORSIM_ENOPROP, "Nope");
  CALL_FAILS(morsim_object_set_property(w, "robot.motion", "ControlType", "5"), MORSIM_EINVAL,
             "ControlType");
  CALL_FAILS(morsim_object_set_property(w, "robot.motion", "ControlType", "not json"),
             MORSIM_EPARSE, "ControlType");
  ck_assert_int_eq(morsim_object_set_property(w, "robot.motion", "ControlType", "\"Position\""), 0);
  CALL_FAILS(morsim_object_set_property(w, "nope", "mass", "1"), MORSIM_ENOENT, "nope");
  CALL_FAILS(morsim_object_set_property(w, "robot", "mass", "0"), MORSIM_ERANGE, "mass");
  CALL_FAILS(morsim_object_set_property(w, "robot", "mass", "-3"), MORSIM_ERANGE, "mass");
  /* masses ODE cannot invert abort the process: refused */
  CALL_FAILS(morsim_object_set_property(w, "robot", "mass", "5e-324"), MORSIM_ERANGE, "mass");
  CALL_FAILS(morsim_object_set_property(w, "robot", "mass", "1e300"), MORSIM_ERANGE, "mass");
  CALL_FAILS(morsim_object_set_property(w, "robot", "mass", "\"heavy\""), MORSIM_EINVAL, "mass");
  CALL_FAILS(morsim_object_set_property(w, "robot", "friction", "-0.1"), MORSIM_ERANGE, "friction");
  CALL_FAILS(morsim_object_set_property(w, "robot", "colour", "1"), MORSIM_ENOPROP, "colour");
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "mass", "30"), 0);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "friction", "0"), 0);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", NULL, "1"), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "mass", NULL), MORSIM_EINVAL);

  CALL_FAILS(morsim_component_set_frequency(w, "robot.pose", 0), MORSIM_ERANGE, "frequency");
  CALL_FAILS(morsim_component_set_frequency(w, "robot.pose", -1), MORSIM_ERANGE, "frequency");
  CALL_FAILS(morsim_component_set_frequency(w, "robot.pose", NAN), MORSIM_ERANGE, "frequency");
  CALL_FAILS(morsim_component_set_frequency(w, "nope.x", 10), MORSIM_ENOENT, "nope.x");
  ck_assert_int_eq(morsim_component_set_frequency(w, "robot.pose", 10), 0);
  CALL_FAILS(morsim_component_set_level(w, "robot.pose", "integrated"), MORSIM_EINVAL,
             "integrated");
  CALL_FAILS(morsim_component_set_level(w, "nope.x", "raw"), MORSIM_ENOENT, "nope.x");

  CALL_FAILS(morsim_component_add_stream(w, "robot", 0), MORSIM_EINVAL, "robot");
  CALL_FAILS(morsim_component_add_stream(w, "robot.pose", -1), MORSIM_ERANGE, "-1");
  CALL_FAILS(morsim_component_add_stream(w, "robot.pose", 65536), MORSIM_ERANGE, "65536");
  CALL_FAILS(morsim_component_add_stream(w, "nope.x", 0), MORSIM_ENOENT, "nope.x");
  CALL_FAILS(morsim_component_add_service(w, "nope.x"), MORSIM_ENOENT, "nope.x");
  ck_assert_int_eq(morsim_component_add_service(w, "robot"), 0);
}
END_TEST

START_TEST(test_configuration_after_start_refused) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_gt(morsim_world_service_port(w), 0);
  /* starting twice is harmless */
  ck_assert_int_eq(morsim_world_start(w), 0);
  morsim_pose p = {0};
  CALL_FAILS(morsim_world_set_tick_rate(w, 30), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_world_set_bind_address(w, "127.0.0.1"), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_world_set_service_port(w, 0), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_world_set_time_sync(w, 1, 0), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_world_set_relative_time(w, 0), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_world_set_environment(w, "x"), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_world_set_gravity(w, 1), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_robot_add(w, "ATRV", "r2"), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_component_add(w, "Pose", "robot.p2"), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_object_set_pose(w, "robot", &p), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_object_set_property(w, "robot", "mass", "1"), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_component_set_frequency(w, "robot.pose", 1), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_component_set_level(w, "robot.pose", "x"), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_component_add_stream(w, "robot.pose", 0), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_component_add_service(w, "robot.pose"), MORSIM_ESTATE, "started");
  CALL_FAILS(morsim_world_load_scene(w, "{\"morsim_scene\": 1}", 19), MORSIM_ESTATE, NULL);
  ck_assert_int_eq(w->nobjects, 2);
  ck_assert_double_eq(w->tick_rate, 60.0);
  /* documented as allowed at any time */
  ck_assert_int_eq(morsim_world_set_time_scale(w, 2), 0);
  ck_assert_int_eq(morsim_world_set_time_strategy(w, MORSIM_TIME_FAST), 0);
  ck_assert_int_eq(morsim_world_set_log_level(w, MORSIM_LOG_ERROR), 0);
  ck_assert_int_eq(morsim_world_set_max_connections(w, 10), 0);
}
END_TEST

START_TEST(test_request_api_errors) {
  char buf[256];
  /* before start */
  CALL_FAILS(morsim_world_request(w, "1 time now", 10, buf, sizeof buf), MORSIM_ESTATE, NULL);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_request(w, NULL, 0, buf, sizeof buf), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_request(w, "1 time now", 10, NULL, 10), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_request(w, "1 time now", 10, buf, 1), MORSIM_ESHORT);
  /* too small for the answer: ESHORT, and the request ran all the same */
  ck_assert_int_eq(morsim_world_request(w, "1 simulation quit", 17, buf, 5), MORSIM_ESHORT);
  ck_assert_int_eq(morsim_world_quit_requested(w), 1);
  /* exactly enough room for answer + NUL */
  int n = morsim_world_request(w, "1 time mode", 11, buf, sizeof buf);
  ck_assert_int_eq(n, (int)strlen("1 SUCCESS \"Best Effort\"\n"));
  ck_assert_int_eq(morsim_world_request(w, "1 time mode", 11, buf, (size_t)n + 1), n);
  ck_assert_str_eq(buf, "1 SUCCESS \"Best Effort\"\n");
  ck_assert_int_eq(morsim_world_request(w, "1 time mode", 11, buf, (size_t)n), MORSIM_ESHORT);
  /* a request longer than 64 KiB is refused with a FAILED answer */
  size_t big = 70000;
  char *line = malloc(big);
  ck_assert_ptr_nonnull(line);
  memcpy(line, "big time now [", 14);
  memset(line + 14, '1', big - 14);
  n = morsim_world_request(w, line, big, buf, sizeof buf);
  ck_assert_int_gt(n, 0);
  ck_assert_msg(strncmp(buf, "big FAILED \"Malformed request!", 30) == 0, "%s", buf);
  free(line);
}
END_TEST

START_TEST(test_queries_errors) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  morsim_pose p;
  CALL_FAILS(morsim_object_get_pose(w, "nope", &p), MORSIM_ENOENT, "nope");
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", NULL), MORSIM_EINVAL);
  /* before start: the configured pose (ATRV rest z = 0.10) */
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  ck_assert_double_eq_tol(p.z, 0.10, 1e-12);
  ck_assert_int_eq(morsim_object_get_pose(w, "robot.pose", &p), 0);
  ck_assert_double_eq_tol(p.z, 0.10, 1e-12);
  char buf[8];
  ck_assert_int_eq(morsim_component_get_data(w, "robot.pose", buf, sizeof buf), MORSIM_ESHORT);
  ck_assert_int_eq(morsim_component_get_data(w, "robot.pose", NULL, 0), MORSIM_ESHORT);
  CALL_FAILS(morsim_component_get_data(w, "nope", buf, sizeof buf), MORSIM_ENOENT, "nope");
  ck_assert_int_eq(morsim_world_stream_port(w, "nope"), MORSIM_ENOENT);
  ck_assert_int_lt(morsim_world_stream_port(w, "robot.pose"), 0); /* no stream */
  ck_assert_int_eq(morsim_world_stream_port(w, NULL), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_world_step(w, -1), MORSIM_EINVAL);
}
END_TEST

START_TEST(test_step_starts_and_counts) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_world_step(w, 0), 0);
  ck_assert_int_eq(w->started, 1); /* step starts the world */
  ck_assert_int_eq(morsim_world_step(w, 90), 0);
  ck_assert_uint_eq(morsim_world_tick_count(w), 90);
  ck_assert_double_eq_tol(morsim_world_time(w), 1.5, 1e-12);
}
END_TEST

/* ----------------------------------------------------------- catalogue */

START_TEST(test_type_catalogue) {
  int n = morsim_type_count();
  ck_assert_int_ge(n, 4);
  struct {
    const char *name;
    int kind;
    int found;
  } want[] = {{"ATRV", MORSIM_KIND_ROBOT, 0},
              {"Pose", MORSIM_KIND_SENSOR, 0},
              {"MotionVW", MORSIM_KIND_ACTUATOR, 0},
              {"Waypoint", MORSIM_KIND_ACTUATOR, 0}};
  for (int i = 0; i < n; i++) {
    const char *name = morsim_type_name(i);
    ck_assert_ptr_nonnull(name);
    int kind = morsim_type_kind(i);
    ck_assert_msg(kind == MORSIM_KIND_ROBOT || kind == MORSIM_KIND_SENSOR ||
                      kind == MORSIM_KIND_ACTUATOR,
                  "%s has kind %d", name, kind);
    for (int j = 0; j < i; j++) ck_assert_str_ne(morsim_type_name(j), name);
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
      if (strcmp(want[k].name, name) == 0) {
        ck_assert_int_eq(kind, want[k].kind);
        want[k].found++;
      }
    }
  }
  for (size_t k = 0; k < sizeof want / sizeof want[0]; k++)
    ck_assert_msg(want[k].found == 1, "%s not in the catalogue", want[k].name);
  ck_assert_ptr_null(morsim_type_name(-1));
  ck_assert_ptr_null(morsim_type_name(n));
  ck_assert_int_lt(morsim_type_kind(-1), 0);
  ck_assert_int_lt(morsim_type_kind(n), 0);
}
END_TEST

/* --------------------------------------------------------- determinism */

static void run_script(morsim_world *d, int phase) {
  /* a fixed command sequence, interleavable one phase at a time */
  switch (phase) {
    case 0:
      US_REQ_EQ(d, "1 robot.motion set_speed [1.0, 0.3]", "1 SUCCESS\n");
      break;
    case 1:
      US_REQ_EQ(d, "1 robot.motion set_speed [-0.5, -0.7]", "1 SUCCESS\n");
      break;
    case 2:
      US_REQ_EQ(d, "1 robot.motion stop", "1 SUCCESS\n");
      break;
  }
  ck_assert_int_eq(morsim_world_step(d, 70), 0);
}

static void assert_same_pose(morsim_world *a, morsim_world *b) {
  morsim_pose pa, pb;
  ck_assert_int_eq(morsim_object_get_pose(a, "robot", &pa), 0);
  ck_assert_int_eq(morsim_object_get_pose(b, "robot", &pb), 0);
  ck_assert_msg(memcmp(&pa, &pb, sizeof pa) == 0,
                "poses differ: (%.17g %.17g %.17g %.17g) vs (%.17g %.17g %.17g %.17g)", pa.x,
                pa.y, pa.z, pa.yaw, pb.x, pb.y, pb.z, pb.yaw);
  char da[512], db[512];
  ck_assert_int_gt(morsim_component_get_data(a, "robot.pose", da, sizeof da), 0);
  ck_assert_int_gt(morsim_component_get_data(b, "robot.pose", db, sizeof db), 0);
  ck_assert_str_eq(da, db);
}

START_TEST(test_determinism_sequential) {
  morsim_world *a = drive_world(60);
  for (int ph = 0; ph < 3; ph++) run_script(a, ph);
  morsim_world *b = drive_world(60);
  for (int ph = 0; ph < 3; ph++) run_script(b, ph);
  assert_same_pose(a, b);
  morsim_world_free(a);
  morsim_world_free(b);
}
END_TEST

START_TEST(test_determinism_interleaved) {
  morsim_world *a = drive_world(60);
  morsim_world *b = drive_world(60);
  for (int ph = 0; ph < 3; ph++) {
    run_script(a, ph);
    run_script(b, ph);
  }
  assert_same_pose(a, b);
  morsim_world_free(a);
  morsim_world_free(b);
}
END_TEST

START_TEST(test_determinism_after_other_world) {
  /* a world's run must not depend on what other worlds in the process did
   * before it */
  morsim_world *a = drive_world(60);
  for (int ph = 0; ph < 3; ph++) run_script(a, ph);
  morsim_world *noise = drive_world(60);
  US_REQ_EQ(noise, "1 robot.motion set_speed [2.0, 1.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(noise, 333), 0);
  morsim_world_free(noise);
  morsim_world *b = drive_world(60);
  for (int ph = 0; ph < 3; ph++) run_script(b, ph);
  assert_same_pose(a, b);
  morsim_world_free(a);
  morsim_world_free(b);
}
END_TEST

/* -------------------------------------------------------------- errors */

START_TEST(test_own_error_codes) {
  struct {
    int code;
    const char *name;
  } codes[] = {
#define XX(n, c, t) {c, "MORSIM_" #n},
      MORSIM_ERRNO_MAP(XX)
#undef XX
  };
  for (size_t i = 0; i < sizeof codes / sizeof codes[0]; i++) {
    ck_assert_int_lt(codes[i].code, 0);
    ck_assert_str_eq(morsim_err_name(codes[i].code), codes[i].name);
    const char *t = morsim_strerror(codes[i].code);
    ck_assert_ptr_nonnull(t);
    ck_assert_msg(*t && strncmp(t, "Unknown", 7) != 0, "%s: '%s'", codes[i].name, t);
    for (size_t j = 0; j < i; j++) ck_assert_str_ne(morsim_strerror(codes[j].code), t);
  }
  ck_assert_str_eq(morsim_strerror(MORSIM_ENOENT), "no such robot, component or object");
  ck_assert_str_eq(morsim_err_name(MORSIM_ESHORT), "MORSIM_ESHORT");
  ck_assert_ptr_nonnull(morsim_strerror(0));
  ck_assert_ptr_nonnull(morsim_err_name(0));
  /* far from the errno range that libuv uses */
  ck_assert_int_lt(MORSIM_EINVAL, -4096);
}
END_TEST

START_TEST(test_uv_error_codes) {
  /* libuv codes pass through: their names and texts are libuv's */
  const int uv_codes[] = {UV_EADDRINUSE, UV_EADDRNOTAVAIL, UV_EACCES,  UV_ECONNRESET,
                          UV_ECONNREFUSED, UV_EPIPE,       UV_EINVAL,  UV_ENOMEM,
                          UV_EMFILE,     UV_ENOENT,        UV_EAGAIN,  UV_ETIMEDOUT,
                          UV_EBADF,      UV_ENOTCONN,      UV_ECANCELED};
  for (size_t i = 0; i < sizeof uv_codes / sizeof uv_codes[0]; i++) {
    int e = uv_codes[i];
    ck_assert_str_eq(morsim_err_name(e), uv_err_name(e));
    /* the text may be libc's wording of the same errno, but a real one */
    const char *t = morsim_strerror(e);
    ck_assert_ptr_nonnull(t);
    ck_assert_msg(*t && strncasecmp(t, "unknown", 7) != 0, "%s: '%s'", uv_err_name(e), t);
  }
  /* never NULL, whatever the code */
  const int odd[] = {-1234567, 1, 42, -4095, UV_EOF, -99999, 40001};
  for (size_t i = 0; i < sizeof odd / sizeof odd[0]; i++) {
    ck_assert_ptr_nonnull(morsim_strerror(odd[i]));
    ck_assert_ptr_nonnull(morsim_err_name(odd[i]));
  }
}
END_TEST

START_TEST(test_eof_error_code) {
  /* UV_EOF is what a libuv read reports at end of stream; the header
   * promises the symbolic name for libuv codes */
  ck_assert_str_eq(morsim_err_name(UV_EOF), uv_err_name(UV_EOF));
  const char *t = morsim_strerror(UV_EOF);
  ck_assert_msg(strncasecmp(t, "unknown", 7) != 0, "UV_EOF: '%s'", t);
}
END_TEST

START_TEST(test_port_busy_error) {
  /* the service port range busy: MORSIM_EPORT naming the ports */
  morsim_world *a = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_service_port(a, 47380), 0);
  ck_assert_int_eq(morsim_world_start(a), 0);
  int pa = morsim_world_service_port(a);
  ck_assert_int_ge(pa, 47380);
  morsim_world *held[11];
  int nheld = 0;
  /* fill 47380..47390 so that a world asking for 47380 finds none */
  for (int port = 47380; port <= 47390; port++) {
    if (port == pa) continue;
    morsim_world *h = us_world_new(1);
    ck_assert_int_eq(morsim_world_set_service_port(h, port), 0);
    ck_assert_int_eq(morsim_world_start(h), 0);
    held[nheld++] = h;
  }
  int all_ours = 1;
  for (int i = 0; i < nheld; i++)
    if (morsim_world_service_port(held[i]) > 47390) all_ours = 0;
  morsim_world *b = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_service_port(b, 47380), 0);
  int rc = morsim_world_start(b);
  if (all_ours) {
    ck_assert_int_eq(rc, MORSIM_EPORT);
    ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(b), "47380"));
    ck_assert_int_lt(morsim_world_service_port(b), 0);
  }
  morsim_world_free(b);
  for (int i = 0; i < nheld; i++) morsim_world_free(held[i]);
  morsim_world_free(a);
}
END_TEST

/* --------------------------------------------------------------- names */

/* A robot's name for the name-table tests. */
static const char *rname(char *buf, size_t size, const char *prefix, int i) {
  snprintf(buf, size, "%s%d", prefix, i);
  return buf;
}

/* Every object is found under its own name and no other, and a lookup
 * looks at few slots however many names there are (a linear scan would
 * look at half of them on average). */
static void assert_table(morsim_world *d) {
  long total = 0;
  int worst = 0;
  for (int i = 0; i < d->nobjects; i++) {
    morsim__object *o = d->objects[i];
    ck_assert_int_eq(o->index, i);
    ck_assert_ptr_eq(morsim__world_find(d, o->name), o);
    int probes = morsim__world_probes(d, o->name, strlen(o->name));
    total += probes;
    if (probes > worst) worst = probes;
  }
  if (d->nobjects) {
    double mean = (double)total / d->nobjects;
    ck_assert_msg(mean < 2.0 && worst <= 40, "%d names: %.2f slots per lookup on average, %d at worst",
                  d->nobjects, mean, worst);
  }
}

START_TEST(test_find_after_many_inserts) {
  char name[32];
  for (int i = 0; i < 5000; i++) {
    ck_assert_int_eq(morsim_robot_add(w, "ATRV", rname(name, sizeof name, "r", i)), 0);
    if (i % 3 == 0) {
      snprintf(name, sizeof name, "r%d.pose", i);
      ck_assert_int_eq(morsim_component_add(w, "Pose", name), 0);
    }
  }
  ck_assert_int_eq(w->nobjects, 5000 + 1667);
  assert_table(w);
  /* near misses find nothing */
  static const char *const missing[] = {"r5000", "r", "r0.", "r1.pose", "r0.pose2", "R0", "r00", ""};
  for (size_t i = 0; i < sizeof missing / sizeof missing[0]; i++)
    ck_assert_msg(morsim__world_find(w, missing[i]) == NULL, "'%s' found", missing[i]);
  /* and a missing name's probe ends soon too */
  ck_assert_int_le(morsim__world_probes(w, "r5000", 5), 40);
  /* a name in use stays refused */
  CALL_FAILS(morsim_robot_add(w, "ATRV", "r4999"), MORSIM_EEXIST, "in use");
  CALL_FAILS(morsim_component_add(w, "Pose", "r3.pose"), MORSIM_EEXIST, "in use");
}
END_TEST

START_TEST(test_findn_takes_lengths) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  morsim__object *robot = morsim__world_find(w, "robot"), *pose = morsim__world_find(w, "robot.pose");
  ck_assert_ptr_nonnull(robot);
  ck_assert_ptr_nonnull(pose);
  ck_assert_ptr_eq(morsim__world_findn(w, "robot.pose", 5), robot);
  ck_assert_ptr_eq(morsim__world_findn(w, "robot.pose", 10), pose);
  ck_assert_ptr_eq(morsim__world_findn(w, "robotXYZ", 5), robot);
  ck_assert_ptr_null(morsim__world_findn(w, "robot.pose", 4));
  ck_assert_ptr_null(morsim__world_findn(w, "robot.pose", 6));
  ck_assert_ptr_null(morsim__world_findn(w, "robot.pose", 0));
  /* NUL bytes come off the wire: they are part of the name, never an end */
  ck_assert_ptr_null(morsim__world_findn(w, "robot\0", 6));
  ck_assert_ptr_null(morsim__world_findn(w, "robot\0pose", 10));
  ck_assert_ptr_null(morsim__world_findn(w, "robot.pose\0", 11));
}
END_TEST

START_TEST(test_names_that_collide) {
  /* Names whose first slot is already taken (found by asking how long a
   * lookup of the missing name takes) are stored further on, and found. */
  char name[32];
  for (int i = 0; i < 400; i++) ck_assert_int_eq(morsim_robot_add(w, "ATRV", rname(name, sizeof name, "a", i)), 0);
  int base = w->nobjects, colliding = 0;
  for (int i = 0; colliding < 60 && i < 100000; i++) {
    rname(name, sizeof name, "c", i);
    if (morsim__world_probes(w, name, strlen(name)) < 3) continue;
    ck_assert_int_eq(morsim_robot_add(w, "ATRV", name), 0);
    ck_assert_int_ge(morsim__world_probes(w, name, strlen(name)), 2);
    colliding++;
  }
  ck_assert_int_eq(colliding, 60);
  assert_table(w);
  /* dropping the newest ones keeps the older ones of their clusters */
  morsim__world_truncate(w, base + 30);
  ck_assert_int_eq(w->nobjects, base + 30);
  assert_table(w);
  for (int i = 0; i < 100000; i++) {
    rname(name, sizeof name, "c", i);
    morsim__object *o = morsim__world_find(w, name);
    if (o) ck_assert_int_lt(o->index, base + 30);
  }
  morsim__world_truncate(w, base);
  assert_table(w);
  for (int i = 0; i < 400; i++) ck_assert_ptr_nonnull(morsim__world_find(w, rname(name, sizeof name, "a", i)));
}
END_TEST

START_TEST(test_truncate_forgets_names) {
  char name[32];
  for (int i = 0; i < 300; i++) ck_assert_int_eq(morsim_robot_add(w, "ATRV", rname(name, sizeof name, "r", i)), 0);
  morsim__world_truncate(w, 100);
  assert_table(w);
  for (int i = 0; i < 300; i++) {
    morsim__object *o = morsim__world_find(w, rname(name, sizeof name, "r", i));
    ck_assert_msg((o != NULL) == (i < 100), "r%d %s after truncating to 100", i, o ? "found" : "lost");
  }
  /* the names are free again */
  for (int i = 100; i < 300; i++) ck_assert_int_eq(morsim_robot_add(w, "ATRV", rname(name, sizeof name, "r", i)), 0);
  assert_table(w);
  morsim__world_truncate(w, 0);
  ck_assert_ptr_null(morsim__world_find(w, "r0"));
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "r0"), 0);
  ck_assert_ptr_nonnull(morsim__world_find(w, "r0"));
}
END_TEST

START_TEST(test_failed_scene_load_forgets_its_names) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "kept"), 0);
  /* 200 robots, then a typo: the load is undone */
  morsim__buf scene = MORSIM__BUF_INIT;
  morsim__buf_puts(&scene, "{\"morsim_scene\": 1, \"robots\": [");
  for (int i = 0; i < 200; i++)
    morsim__buf_printf(&scene, "{\"name\": \"s%d\", \"type\": \"ATRV\", \"components\": "
                               "[{\"name\": \"s%d.pose\", \"type\": \"Pose\"}]}, ", i, i);
  morsim__buf_puts(&scene, "{\"name\": \"bad\", \"type\": \"ATRV\", \"colour\": 1}]}");
  ck_assert_int_eq(morsim_world_load_scene(w, scene.data, scene.len), MORSIM_EPARSE);
  ck_assert_int_eq(w->nobjects, 1);
  assert_table(w);
  ck_assert_ptr_null(morsim__world_find(w, "s0"));
  ck_assert_ptr_null(morsim__world_find(w, "s199.pose"));
  /* the same scene without the typo loads */
  scene.len -= strlen("{\"name\": \"bad\", \"type\": \"ATRV\", \"colour\": 1}]}") + 2;
  morsim__buf_puts(&scene, "]}");
  ck_assert_int_eq(morsim_world_load_scene(w, scene.data, scene.len), 0);
  ck_assert_int_eq(w->nobjects, 401);
  assert_table(w);
  morsim__buf_free(&scene);
}
END_TEST

static Suite *world_suite(void) {
  Suite *s = suite_create("world");
  TCase *tc = tcase_create("api");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, test_defaults);
  tcase_add_test(tc, test_version);
  tcase_add_test(tc, test_free_null_and_new_null);
  tcase_add_test(tc, test_null_world_everywhere);
  tcase_add_test(tc, test_tick_rate_range);
  tcase_add_test(tc, test_time_strategy_and_scale_range);
  tcase_add_test(tc, test_address_port_sync_range);
  tcase_add_test(tc, test_environment_gravity_connections_log);
  tcase_add_test(tc, test_log_callback_receives_lines);
  tcase_add_test(tc, test_robot_names);
  tcase_add_test(tc, test_component_names);
  tcase_add_test(tc, test_object_configuration_errors);
  tcase_add_test(tc, test_configuration_after_start_refused);
  tcase_add_test(tc, test_request_api_errors);
  tcase_add_test(tc, test_queries_errors);
  tcase_add_test(tc, test_step_starts_and_counts);
  tcase_add_test(tc, test_type_catalogue);
  suite_add_tcase(s, tc);

  TCase *tp = tcase_create("physics");
  tcase_set_timeout(tp, 60);
  tcase_add_test(tp, test_determinism_sequential);
  tcase_add_test(tp, test_determinism_interleaved);
  tcase_add_test(tp, test_determinism_after_other_world);
  suite_add_tcase(s, tp);

  TCase *tn = tcase_create("names");
  tcase_add_checked_fixture(tn, setup, teardown);
  tcase_set_timeout(tn, 60);
  tcase_add_test(tn, test_find_after_many_inserts);
  tcase_add_test(tn, test_findn_takes_lengths);
  tcase_add_test(tn, test_names_that_collide);
  tcase_add_test(tn, test_truncate_forgets_names);
  tcase_add_test(tn, test_failed_scene_load_forgets_its_names);
  suite_add_tcase(s, tn);

  TCase *te = tcase_create("errors");
  tcase_add_test(te, test_own_error_codes);
  tcase_add_test(te, test_uv_error_codes);
  tcase_add_test(te, test_eof_error_code);
  tcase_add_test(te, test_port_busy_error);
  suite_add_tcase(s, te);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(world_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
