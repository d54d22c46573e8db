/* Orientation (reference §4.2, MORSE actuators/orientation.py): at the
 * default infinite speed the orientation is forced on the next tick and
 * held; at speed 0.5 yaw 0 -> 3 passes 0.5 after 1 s and arrives within
 * the tolerance; 2.0 from -3 goes the short way through +-pi; close to the
 * goal it does not turn the wrong way (MORSE's |diff| * frequency did);
 * Position control; the goal starts at the current orientation. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"
#include "world/world.h"

static morsim_world *or_world(double yaw0, const char *speed, const char *tolerance,
                              const char *control) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  morsim_pose at = {0, 0, 0.1, 0, 0, yaw0};
  ck_assert_int_eq(morsim_object_set_pose(w, "robot", &at), 0);
  ck_assert_int_eq(morsim_component_add(w, "Orientation", "robot.orientation"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.orientation"), 0);
  if (speed) ck_assert_int_eq(morsim_object_set_property(w, "robot.orientation", "speed", speed), 0);
  if (tolerance)
    ck_assert_int_eq(morsim_object_set_property(w, "robot.orientation", "tolerance", tolerance), 0);
  if (control)
    ck_assert_int_eq(morsim_object_set_property(w, "robot.orientation", "ControlType", control), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

static void send_goal(morsim_world *w, double yaw, double pitch, double roll) {
  char line[160];
  snprintf(line, sizeof line, "{\"yaw\": %.17g, \"pitch\": %.17g, \"roll\": %.17g}", yaw, pitch,
           roll);
  morsim__object *o = morsim__world_find(w, "robot.orientation");
  morsim__buf err = MORSIM__BUF_INIT;
  ck_assert_int_eq(morsim__object_merge(o, line, strlen(line), &err), 3);
  morsim__buf_free(&err);
}

static morsim_pose robot_pose(morsim_world *w) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  return p;
}

START_TEST(test_infinite_speed_forces) {
  morsim_world *w = or_world(0.3, NULL, NULL, NULL);
  char buf[256];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.orientation", buf, sizeof buf), 0);
  cJSON *d = cJSON_Parse(buf);
  us_keys_exactly(d, "yaw,pitch,roll");
  ck_assert_str_eq(d->child->string, "yaw");
  ck_assert_double_eq_tol(us_num(d, "yaw"), 0.3, 1e-9); /* the current orientation */
  cJSON_Delete(d);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  ck_assert_double_eq_tol(robot_pose(w).yaw, 0.3, 1e-9);
  send_goal(w, -2.0, 0.0, 0.0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  morsim_pose p = robot_pose(w);
  ck_assert_msg(fabs(p.yaw + 2.0) < 1e-9, "yaw %.9f after one tick", p.yaw);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  p = robot_pose(w);
  ck_assert_msg(fabs(p.yaw + 2.0) < 1e-9 && fabs(p.z - 0.1) < 0.005, "yaw %.9f z %.4f", p.yaw, p.z);
  /* get_properties shows MORSE's infinite default */
  const char *a = us_req(w, "p robot.orientation get_properties");
  ck_assert_msg(strstr(a, "\"speed\": [Infinity, \"float\", \"Rotation speed, in radian by sec\", "
                          "\"_speed\"]") != NULL,
                "%s", a);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_finite_speed) {
  morsim_world *w = or_world(0.0, "0.5", NULL, NULL);
  send_goal(w, 3.0, 0.0, 0.0);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  double yaw = robot_pose(w).yaw;
  ck_assert_msg(yaw >= 0.49 && yaw < 0.53, "yaw %.4f after 1 s at 0.5 rad/s", yaw);
  ck_assert_int_eq(morsim_world_step(w, 300), 0);
  yaw = robot_pose(w).yaw;
  ck_assert_msg(fabs(yaw - 3.0) <= 0.02 + 0.01, "yaw %.4f after 6 s, goal 3", yaw);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_double_eq_tol(robot_pose(w).yaw, yaw, 0.01); /* there, it stays */
  morsim_world_free(w);
}
END_TEST

START_TEST(test_short_way_round) {
  morsim_world *w = or_world(-3.0, "0.5", NULL, NULL);
  send_goal(w, 2.0, 0.0, 0.0);
  /* 2 - (-3) = 5 rad one way, 2 pi - 5 = 1.28 rad the other, through -pi */
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  double yaw = robot_pose(w).yaw;
  ck_assert_msg(yaw < -3.2 || yaw > 3.0, "yaw %.4f after 0.5 s: not turning through -pi", yaw);
  ck_assert_int_eq(morsim_world_step(w, 150), 0);
  yaw = robot_pose(w).yaw;
  ck_assert_msg(fabs(yaw - 2.0) <= 0.03, "yaw %.4f after 3 s, goal 2 (1.28 rad at 0.5 rad/s)", yaw);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_close_below_goal_keeps_its_sign) {
  /* The goal just below the current yaw, a tolerance below one call's
   * turn: MORSE turned the wrong way (|diff| * frequency); here it settles
   * monotonically. */
  morsim_world *w = or_world(0.0, "0.5", "0.001", NULL);
  send_goal(w, -0.1, 0.0, 0.0);
  double last = 0.0;
  for (int i = 0; i < 60; i++) {
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    double yaw = robot_pose(w).yaw;
    ck_assert_msg(yaw <= last + 1e-4, "tick %d: yaw went up from %.5f to %.5f", i, last, yaw);
    last = yaw;
  }
  ck_assert_msg(fabs(last + 0.1) < 0.002, "yaw %.5f after 1 s, goal -0.1", last);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_position_control) {
  morsim_world *w = or_world(0.0, "0.5", NULL, "\"Position\"");
  send_goal(w, 1.0, 0.0, 0.0);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  double yaw = robot_pose(w).yaw;
  ck_assert_msg(fabs(yaw - 0.5) < 0.02, "yaw %.4f after 1 s at 0.5 rad/s (Position)", yaw);
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  ck_assert_double_eq_tol(robot_pose(w).yaw, 1.0, 0.03);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_speed_back_to_infinite) {
  /* set_property takes Infinity for speed (its default), as MORSE's
   * setattr did: the orientation is forced again from the next tick */
  morsim_world *w = or_world(0.0, "0.5", NULL, NULL);
  send_goal(w, 2.0, 0.0, 0.0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  ck_assert_double_eq_tol(robot_pose(w).yaw, 0.25, 0.02);
  US_REQ_EQ(w, "1 robot.orientation set_property [\"speed\", Infinity]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_double_eq_tol(robot_pose(w).yaw, 2.0, 1e-9);
  const char *a = us_req(w, "2 robot.orientation get_properties");
  ck_assert_msg(strstr(a, "\"speed\": [Infinity,") != NULL, "%s", a);
  /* NaN and -Infinity are not speeds */
  a = us_req(w, "3 robot.orientation set_property [\"speed\", NaN]");
  ck_assert_msg(strncmp(a, "3 FAILED", 8) == 0, "%s", a);
  a = us_req(w, "4 robot.orientation set_property [\"speed\", -Infinity]");
  ck_assert_msg(strncmp(a, "4 FAILED", 8) == 0, "%s", a);
  morsim_world_free(w);
  /* and a scene may give it */
  w = or_world(0.0, "Infinity", NULL, NULL);
  send_goal(w, -1.0, 0.0, 0.0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_double_eq_tol(robot_pose(w).yaw, -1.0, 1e-9);
  morsim_world_free(w);
}
END_TEST

static Suite *orientation_suite(void) {
  Suite *s = suite_create("orientation");
  TCase *tc = tcase_create("turning");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_infinite_speed_forces);
  tcase_add_test(tc, test_finite_speed);
  tcase_add_test(tc, test_short_way_round);
  tcase_add_test(tc, test_close_below_goal_keeps_its_sign);
  tcase_add_test(tc, test_position_control);
  tcase_add_test(tc, test_speed_back_to_infinite);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(orientation_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
