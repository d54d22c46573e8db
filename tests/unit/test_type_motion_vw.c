/* MotionVW (reference §4.2): set_speed drives the ATRV the distance and
 * the turn that v and w give, at 60 Hz and 10 Hz, and exactly at any tick
 * rate; the Pose sensor agrees with the body. Moved from test_world.c and
 * test_physics.c, with their fixtures (unit_support.h). */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define US_DRIVE_FIXTURE /* drive_world, pose_data */
#define US_ROBOT_FIXTURE /* robot_world, ticks_for, robot_x */
#include "unit_support.h"

static void drive_check(double hz, const char *cmd, double seconds, double *x, double *yaw) {
  morsim_world *d = drive_world(hz);
  US_REQ_EQ(d, cmd, "1 SUCCESS\n");
  int ticks = (int)lround(seconds * (hz > 0 ? hz : 60));
  ck_assert_int_eq(morsim_world_step(d, ticks), 0);
  ck_assert_double_eq_tol(morsim_world_time(d), seconds, 1e-9);
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(d, "robot", &p), 0);
  *x = p.x;
  *yaw = p.yaw;
  /* the Pose sensor agrees with the body */
  cJSON *j = pose_data(d);
  ck_assert_double_eq_tol(us_num(j, "x"), p.x, 1e-9);
  ck_assert_double_eq_tol(us_num(j, "yaw"), p.yaw, 1e-9);
  cJSON_Delete(j);
  morsim_world_free(d);
}

START_TEST(test_motion_vw_forward_60hz) {
  double x, yaw;
  drive_check(60, "1 robot.motion set_speed [1.0, 0.0]", 2.0, &x, &yaw);
  ck_assert_msg(fabs(x - 2.0) <= 0.1, "x = %.4f after 2 s at 1 m/s (60 Hz)", x);
  ck_assert_double_eq_tol(yaw, 0.0, 0.01);
}
END_TEST

START_TEST(test_motion_vw_forward_10hz) {
  double x, yaw;
  drive_check(10, "1 robot.motion set_speed [1.0, 0.0]", 2.0, &x, &yaw);
  ck_assert_msg(fabs(x - 2.0) <= 0.1, "x = %.4f after 2 s at 1 m/s (10 Hz)", x);
  ck_assert_double_eq_tol(yaw, 0.0, 0.01);
}
END_TEST

START_TEST(test_motion_vw_turn_60hz) {
  double x, yaw;
  drive_check(60, "1 robot.motion set_speed [0.0, 0.5]", 2.0, &x, &yaw);
  ck_assert_msg(fabs(yaw - 1.0) <= 0.05, "yaw = %.4f after 2 s at 0.5 rad/s (60 Hz)", yaw);
  ck_assert_double_eq_tol(x, 0.0, 0.05);
}
END_TEST

START_TEST(test_motion_vw_turn_10hz) {
  double x, yaw;
  drive_check(10, "1 robot.motion set_speed [0.0, 0.5]", 2.0, &x, &yaw);
  ck_assert_msg(fabs(yaw - 1.0) <= 0.05, "yaw = %.4f after 2 s at 0.5 rad/s (10 Hz)", yaw);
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

/* ControlType is read once at init and again whenever set_property sets
 * it: a 10 Hz MotionVW in a 60 Hz world moves the robot by v/f = 0.1 m on
 * each call in Position mode, and drives it at v (1/60 m a tick) for the
 * six ticks a call lasts in Velocity mode. */
START_TEST(test_control_type_parsed_at_init_and_when_set) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_tick_rate(w, 60), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.act"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.act"), 0);
  ck_assert_int_eq(morsim_component_set_frequency(w, "robot.act", 10), 0);
  ck_assert_int_eq(morsim_object_set_property(w, "robot.act", "ControlType", "\"Position\""), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  double x0 = robot_x(w);
  US_REQ_EQ(w, "1 robot.act set_speed [1.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0); /* the first call */
  double x1 = robot_x(w);
  ck_assert_msg(fabs(x1 - x0 - 0.1) < 1e-3, "Position: moved %.5f m on a call", x1 - x0);
  US_REQ_EQ(w, "2 robot.act set_property [\"ControlType\", \"Velocity\"]", "2 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 11), 0); /* calls on ticks 7 and 13: driven for 6 + 1 ticks */
  double x2 = robot_x(w);
  /* Position mode would have moved it 0.2 m (two calls) */
  ck_assert_msg(x2 - x1 > 0.08 && x2 - x1 < 0.15, "Velocity: moved %.5f m in 11 ticks", x2 - x1);
  morsim_world_free(w);
}
END_TEST

static Suite *motion_vw_suite(void) {
  Suite *s = suite_create("motion_vw");
  TCase *tc = tcase_create("driving");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_motion_vw_forward_60hz);
  tcase_add_test(tc, test_motion_vw_forward_10hz);
  tcase_add_test(tc, test_motion_vw_turn_60hz);
  tcase_add_test(tc, test_motion_vw_turn_10hz);
  tcase_add_test(tc, test_speed_exact_at_any_tick_rate);
  tcase_add_test(tc, test_turn_exact_at_120hz);
  tcase_add_test(tc, test_control_type_parsed_at_init_and_when_set);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(motion_vw_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
