/* Gyroscope (reference §4.1, MORSE's sensors/gyroscope.py): despite its
 * name, the sensor's absolute world orientation, yaw, pitch, roll in
 * radians (Euler XYZ, R = Rz Ry Rx), not rates. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

static morsim_world *gyro_world(const morsim_pose *at, const morsim_pose *mount) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_object_set_pose(w, "robot", at), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Gyroscope", "robot.gyro"), 0);
  if (mount) ck_assert_int_eq(morsim_object_set_pose(w, "robot.gyro", mount), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.gyro"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

START_TEST(test_reads_the_yaw_of_a_rotated_robot) {
  morsim_pose at = {3, -1, 0.10, 0, 0, 1.2};
  morsim_world *w = gyro_world(&at, NULL);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  cJSON *d = us_req_json(w, "g", "g robot.gyro get_local_data");
  us_keys_exactly(d, "timestamp,yaw,pitch,roll");
  ck_assert_double_eq_tol(us_num(d, "yaw"), 1.2, 1e-3);
  ck_assert_double_eq_tol(us_num(d, "pitch"), 0.0, 1e-3);
  ck_assert_double_eq_tol(us_num(d, "roll"), 0.0, 1e-3);
  cJSON_Delete(d);
  /* turning at 0.5 rad/s for 1 s: an orientation, not a rate */
  US_REQ_EQ(w, "1 robot.motion set_speed [0.0, 0.5]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  d = us_req_json(w, "g", "g robot.gyro get_local_data");
  ck_assert_double_eq_tol(us_num(d, "yaw"), 1.7, 0.03);
  morsim_pose robot;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &robot), 0);
  ck_assert_double_eq_tol(us_num(d, "yaw"), robot.yaw, 1e-9);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_the_sensors_own_orientation) {
  /* mounted pitched 0.3 and rolled 0.2 on a robot yawed -2.5 */
  morsim_pose at = {0, 0, 0.10, 0, 0, -2.5};
  morsim_pose mount = {0.2, 0, 0.3, 0.2, 0.3, 0};
  morsim_world *w = gyro_world(&at, &mount);
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  cJSON *d = us_req_json(w, "g", "g robot.gyro get_local_data");
  ck_assert_double_eq_tol(us_num(d, "yaw"), -2.5, 1e-3);
  ck_assert_double_eq_tol(us_num(d, "pitch"), 0.3, 1e-3);
  ck_assert_double_eq_tol(us_num(d, "roll"), 0.2, 1e-3);
  morsim_pose s;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot.gyro", &s), 0);
  ck_assert_double_eq(us_num(d, "yaw"), s.yaw);
  ck_assert_double_eq(us_num(d, "pitch"), s.pitch);
  ck_assert_double_eq(us_num(d, "roll"), s.roll);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

static Suite *gyroscope_suite(void) {
  Suite *s = suite_create("gyroscope");
  TCase *tc = tcase_create("orientation");
  tcase_add_test(tc, test_reads_the_yaw_of_a_rotated_robot);
  tcase_add_test(tc, test_the_sensors_own_orientation);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(gyroscope_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
