/* Unit tests for how robots move and stop (lib/physics, the motion
 * actuators), over the C API with morsim_world_step: a commanded speed is
 * reached exactly at any tick rate, a robot that is no longer driven
 * (Waypoint stop, Waypoint arrival, an actuator that stopped commanding)
 * is stopped or braked by its friction against the ground, never left to
 * coast, and the `empty` ground has no edge. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "unit_support.h"
#include "world/world.h"

/* An ATRV `robot` with a Pose and one actuator `robot.act` of `actuator`
 * type (services on), at `hz` ticks per second. Started. */
static morsim_world *robot_world(double hz, const char *actuator) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_tick_rate(w, hz), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, actuator, "robot.act"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.act"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

static int ticks_for(double hz, double seconds) { return (int)ceil(seconds * hz - 1e-9); }

static morsim__body *robot_body(morsim_world *w) {
  morsim__object *r = morsim__world_find(w, "robot");
  ck_assert_ptr_nonnull(r);
  ck_assert_ptr_nonnull(r->body);
  return r->body;
}

static double robot_x(morsim_world *w) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  return p.x;
}

static double robot_speed(morsim_world *w) {
  double lin[3], ang[3];
  morsim__body_get_velocity(robot_body(w), lin, ang);
  return sqrt(lin[0] * lin[0] + lin[1] * lin[1]) + sqrt(ang[2] * ang[2]);
}

/* From now on nothing drives the robot: 0.2 s later it is where it comes
 * to rest (it does not move over the next second), less than 0.1 m
 * further on. */
static void assert_stops(morsim_world *w, double hz, const char *what) {
  double x0 = robot_x(w);
  ck_assert_int_eq(morsim_world_step(w, ticks_for(hz, 0.2)), 0);
  double x1 = robot_x(w);
  ck_assert_msg(fabs(x1 - x0) < 0.1, "%s at %g Hz: slid %.4f m in 0.2 s", what, hz, x1 - x0);
  ck_assert_int_eq(morsim_world_step(w, ticks_for(hz, 1.0)), 0);
  double x2 = robot_x(w), v = robot_speed(w);
  ck_assert_msg(fabs(x2 - x1) < 1e-4, "%s at %g Hz: still moving after 0.2 s: %.4f m more",
                what, hz, x2 - x1);
  ck_assert_msg(v < 1e-3, "%s at %g Hz: %.4f m/s after 1.2 s", what, hz, v);
}

static const double rates[] = {60, 10, 120};
#define NRATES ((int)(sizeof rates / sizeof rates[0]))

START_TEST(test_waypoint_stop_stops) {
  for (int i = 0; i < NRATES; i++) {
    morsim_world *w = robot_world(rates[i], "Waypoint");
    US_REQ_EQ(w, "1 robot.act setdest [100, 0, 0, 0.5, 1.0]", "1 SUCCESS true\n");
    ck_assert_int_eq(morsim_world_step(w, ticks_for(rates[i], 2.0)), 0);
    ck_assert_msg(robot_x(w) > 1.5, "the Waypoint did not drive (x = %.3f)", robot_x(w));
    US_REQ_EQ(w, "2 robot.act stop", "2 SUCCESS \"Stop\"\n");
    assert_stops(w, rates[i], "Waypoint stop");
    US_REQ_EQ(w, "3 robot.act get_status", "3 SUCCESS \"Stop\"\n");
    /* and resume drives again */
    double x = robot_x(w);
    US_REQ_EQ(w, "4 robot.act resume", "4 SUCCESS \"Transit\"\n");
    ck_assert_int_eq(morsim_world_step(w, ticks_for(rates[i], 1.0)), 0);
    ck_assert_msg(robot_x(w) - x > 0.9, "resume: %.3f m in 1 s", robot_x(w) - x);
    morsim_world_free(w);
  }
}
END_TEST

START_TEST(test_waypoint_arrival_stops) {
  for (int i = 0; i < NRATES; i++) {
    morsim_world *w = robot_world(rates[i], "Waypoint");
    US_REQ_EQ(w, "1 robot.act setdest [3, 0, 0, 0.5, 1.0]", "1 SUCCESS true\n");
    int n = 0;
    while (strcmp(us_req(w, "2 robot.act get_status"), "2 SUCCESS \"Arrived\"\n") != 0) {
      ck_assert_msg(++n < ticks_for(rates[i], 10.0), "never arrived (x = %.3f)", robot_x(w));
      ck_assert_int_eq(morsim_world_step(w, 1), 0);
    }
    /* within tolerance, up to two ticks late (float rounding at the edge;
     * the Waypoint plans at 60 Hz whatever the tick rate) */
    double x = robot_x(w);
    ck_assert_msg(x >= 2.5 && x <= 2.5 + 2.0 / rates[i], "arrived at x = %.4f", x);
    assert_stops(w, rates[i], "Waypoint arrival");
    morsim_world_free(w);
  }
}
END_TEST

START_TEST(test_undriven_robot_brakes) {
  /* The actuator stops commanding (deactivated): nothing holds the robot
   * but its wheels' friction against the ground. */
  for (int i = 0; i < NRATES; i++) {
    morsim_world *w = robot_world(rates[i], "MotionVW");
    US_REQ_EQ(w, "1 robot.act set_speed [1.0, 0.0]", "1 SUCCESS\n");
    ck_assert_int_eq(morsim_world_step(w, ticks_for(rates[i], 2.0)), 0);
    ck_assert_double_eq_tol(robot_speed(w), 1.0, 1e-3);
    US_REQ_EQ(w, "2 simulation deactivate [\"robot.act\"]", "2 SUCCESS\n");
    assert_stops(w, rates[i], "deactivated MotionVW");
    morsim_world_free(w);
  }
}
END_TEST

START_TEST(test_frictionless_robot_coasts) {
  /* The braking is friction: with none, only damping slows the robot. */
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "friction", "0"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.act"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.act"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  US_REQ_EQ(w, "1 robot.act set_speed [1.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  US_REQ_EQ(w, "2 simulation deactivate [\"robot.act\"]", "2 SUCCESS\n");
  double x0 = robot_x(w);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_msg(robot_x(w) - x0 > 0.9, "a frictionless robot slid only %.3f m in 1 s",
                robot_x(w) - x0);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_stopped_robot_sleeps) {
  /* Stopped, the robot falls asleep: it costs nothing until touched. */
  morsim_world *w = robot_world(60, "Waypoint");
  US_REQ_EQ(w, "1 robot.act setdest [100, 0, 0, 0.5, 1.0]", "1 SUCCESS true\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_int_eq(morsim__body_awake(robot_body(w)), 1);
  US_REQ_EQ(w, "2 robot.act stop", "2 SUCCESS \"Stop\"\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_int_eq(morsim__body_awake(robot_body(w)), 0);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_speed_exact_at_any_tick_rate) {
  /* MotionVW runs at 60 Hz; above that its command lasts until it runs
   * again, so the robot is driven on every tick. */
  static const double hz[] = {10, 30, 50, 60, 100, 120, 240};
  for (size_t i = 0; i < sizeof hz / sizeof hz[0]; i++) {
    morsim_world *w = robot_world(hz[i], "MotionVW");
    US_REQ_EQ(w, "1 robot.act set_speed [1.0, 0.0]", "1 SUCCESS\n");
    ck_assert_int_eq(morsim_world_step(w, ticks_for(hz[i], 2.0)), 0);
    ck_assert_msg(fabs(robot_x(w) - 2.0) < 1e-3, "x = %.5f after 2 s at 1 m/s (%g Hz)",
                  robot_x(w), hz[i]);
    morsim_world_free(w);
  }
}
END_TEST

START_TEST(test_turn_exact_at_120hz) {
  morsim_world *w = robot_world(120, "MotionVW");
  US_REQ_EQ(w, "1 robot.act set_speed [1.0, 0.5]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 240), 0);
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  /* an arc of radius 2 m through 1 rad */
  ck_assert_msg(fabs(p.yaw - 1.0) < 0.01, "yaw = %.4f", p.yaw);
  ck_assert_msg(fabs(p.x - 2 * sin(1.0)) < 0.01 && fabs(p.y - 2 * (1 - cos(1.0))) < 0.01,
                "(%.4f, %.4f), expected (%.4f, %.4f)", p.x, p.y, 2 * sin(1.0), 2 * (1 - cos(1.0)));
  morsim_world_free(w);
}
END_TEST

/* ------------------------------------------------------------- ground */

START_TEST(test_ten_thousand_robots_fit) {
  /* 10,000 ATRVs 1.5 m apart cover 148.5 x 148.5 m: the ground is a
   * plane, so every one of them rests on it (MORSE's `empty` was a 40 x
   * 40 m box, room for about 1,600). */
  enum { N = 10000, SIDE = 100 };
  morsim_world *w = us_world_new(1);
  for (int i = 0; i < N; i++) {
    char name[16];
    snprintf(name, sizeof name, "r%d", i);
    ck_assert_int_eq(morsim_robot_add(w, "ATRV", name), 0);
    morsim_pose p = {(i % SIDE) * 1.5 - 74.25, (i / SIDE) * 1.5 - 74.25, 0.10, 0, 0, 0};
    ck_assert_int_eq(morsim_object_set_pose(w, name, &p), 0);
  }
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  for (int i = 0; i < N; i++) {
    char name[16];
    snprintf(name, sizeof name, "r%d", i);
    morsim_pose p;
    ck_assert_int_eq(morsim_object_get_pose(w, name, &p), 0);
    ck_assert_msg(fabs(p.z - 0.10) < 0.005, "%s at (%.2f, %.2f) has z = %.4f after 0.5 s", name,
                  p.x, p.y, p.z);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_drive_30_m_straight) {
  morsim_world *w = robot_world(60, "MotionVW");
  US_REQ_EQ(w, "1 robot.act set_speed [2.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 15 * 60), 0);
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  ck_assert_msg(fabs(p.x - 30.0) < 0.01 && fabs(p.y) < 0.01, "at (%.3f, %.3f)", p.x, p.y);
  ck_assert_msg(fabs(p.z - 0.10) < 0.005, "z = %.4f at x = %.2f: off the ground", p.z, p.x);
  ck_assert_msg(fabs(p.roll) < 0.01 && fabs(p.pitch) < 0.01, "tilted: roll %.3f, pitch %.3f",
                p.roll, p.pitch);
  morsim_world_free(w);
}
END_TEST

static Suite *physics_suite(void) {
  Suite *s = suite_create("physics");
  TCase *tc = tcase_create("stopping");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_waypoint_stop_stops);
  tcase_add_test(tc, test_waypoint_arrival_stops);
  tcase_add_test(tc, test_undriven_robot_brakes);
  tcase_add_test(tc, test_frictionless_robot_coasts);
  tcase_add_test(tc, test_stopped_robot_sleeps);
  suite_add_tcase(s, tc);
  TCase *td = tcase_create("driving");
  tcase_set_timeout(td, 60);
  tcase_add_test(td, test_speed_exact_at_any_tick_rate);
  tcase_add_test(td, test_turn_exact_at_120hz);
  suite_add_tcase(s, td);
  TCase *tg = tcase_create("ground");
  tcase_set_timeout(tg, 120);
  tcase_add_test(tg, test_drive_30_m_straight);
  tcase_add_test(tg, test_ten_thousand_robots_fit);
  suite_add_tcase(s, tg);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(physics_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
