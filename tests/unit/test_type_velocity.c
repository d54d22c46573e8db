/* Velocity (reference §4.1, MORSE's sensors/velocity.py): linear and
 * angular velocity in the sensor frame and the linear velocity in the
 * world frame, in both ComputationModes, which agree; an offset sensor
 * reads its own point's velocity (the lever arm); MORSE's property. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

/* An ATRV `robot` at `at` with a MotionVW and two Velocity sensors at
 * `mount` (NULL: the origin): robot.vel (Automatic: Velocity, the body
 * has physics) and robot.pos (Position). */
static morsim_world *vel_world(const morsim_pose *at, const morsim_pose *mount) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_object_set_pose(w, "robot", at), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Velocity", "robot.vel"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Velocity", "robot.pos"), 0);
  ck_assert_int_eq(morsim_object_set_property(w, "robot.pos", "ComputationMode", "\"Position\""), 0);
  static const char *const names[] = {"robot.vel", "robot.pos"};
  for (int i = 0; i < 2; i++) {
    if (mount) ck_assert_int_eq(morsim_object_set_pose(w, names[i], mount), 0);
    ck_assert_int_eq(morsim_component_add_service(w, names[i]), 0);
  }
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

static cJSON *data(morsim_world *w, const char *name) {
  char line[128];
  snprintf(line, sizeof line, "d %s get_local_data", name);
  return us_req_json(w, "d", line);
}

static double el(const cJSON *d, const char *key, int i) {
  const cJSON *a = cJSON_GetObjectItem(d, key);
  ck_assert_msg(cJSON_IsArray(a) && cJSON_GetArraySize(a) == 3, "%s is not a 3-vector", key);
  return cJSON_GetArrayItem(a, i)->valuedouble;
}

#define VEC_EQ(d, key, ex, ey, ez, tol)                                                        \
  ck_assert_msg(fabs(el(d, key, 0) - (ex)) < (tol) && fabs(el(d, key, 1) - (ey)) < (tol) &&   \
                    fabs(el(d, key, 2) - (ez)) < (tol),                                        \
                "%s = [%.5f, %.5f, %.5f], expected [%g, %g, %g]", key, el(d, key, 0),          \
                el(d, key, 1), el(d, key, 2), (double)(ex), (double)(ey), (double)(ez))

START_TEST(test_record_and_property) {
  morsim_pose at = {0, 0, 0.10, 0, 0, 0};
  morsim_world *w = vel_world(&at, NULL);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *d = data(w, "robot.vel");
  us_keys_exactly(d, "timestamp,linear_velocity,angular_velocity,world_linear_velocity");
  VEC_EQ(d, "linear_velocity", 0, 0, 0, 1e-3);
  cJSON_Delete(d);
  cJSON *p = us_req_json(w, "p", "p robot.vel get_properties");
  const cJSON *cm = cJSON_GetObjectItem(cJSON_GetObjectItem(p, "properties"), "ComputationMode");
  ck_assert_str_eq(cJSON_GetArrayItem(cm, 0)->valuestring, "Automatic");
  cJSON_Delete(p);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_one_metre_per_second_in_both_modes) {
  morsim_pose at = {2, 1, 0.10, 0, 0, 0.7};
  morsim_world *w = vel_world(&at, NULL);
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  static const char *const names[] = {"robot.vel", "robot.pos"};
  for (int i = 0; i < 2; i++) {
    cJSON *d = data(w, names[i]);
    VEC_EQ(d, "linear_velocity", 1.0, 0.0, 0.0, 0.02);
    VEC_EQ(d, "angular_velocity", 0.0, 0.0, 0.0, 0.02);
    VEC_EQ(d, "world_linear_velocity", cos(0.7), sin(0.7), 0.0, 0.02);
    cJSON_Delete(d);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_turning_offset_and_rotated_sensor) {
  /* the sensor 0.5 m ahead, turned +90 degrees on the robot; v = 1,
   * w = 0.5: its point moves at (1, 0.25) in the robot frame, which in
   * the sensor's frame (x = robot's y) is (0.25, -1) */
  morsim_pose at = {0, 0, 0.10, 0, 0, 0};
  morsim_pose mount = {0.5, 0, 0, 0, 0, M_PI / 2};
  morsim_world *w = vel_world(&at, &mount);
  US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.5]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  cJSON *v = data(w, "robot.vel"), *p = data(w, "robot.pos");
  VEC_EQ(v, "linear_velocity", 0.25, -1.0, 0.0, 0.03);
  VEC_EQ(v, "angular_velocity", 0.0, 0.0, 0.5, 0.02);
  /* the two modes agree (finite differences lag half a tick) */
  for (int i = 0; i < 3; i++) {
    ck_assert_double_eq_tol(el(p, "linear_velocity", i), el(v, "linear_velocity", i), 0.03);
    ck_assert_double_eq_tol(el(p, "angular_velocity", i), el(v, "angular_velocity", i), 0.01);
    ck_assert_double_eq_tol(el(p, "world_linear_velocity", i), el(v, "world_linear_velocity", i),
                            0.03);
  }
  cJSON_Delete(v);
  cJSON_Delete(p);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_position_mode_sees_a_teleported_robot_move) {
  /* finite differences of poses: a robot moved 0.5 m in one tick by
   * set_object_position reads 30 m/s on that tick */
  morsim_pose at = {0, 0, 0.10, 0, 0, 0};
  morsim_world *w = vel_world(&at, NULL);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  morsim_pose now;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &now), 0);
  char line[160];
  snprintf(line, sizeof line, "2 simulation set_object_position [\"robot\", [0.5, 0, %.17g]]", now.z);
  US_REQ_EQ(w, line, "2 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *d = data(w, "robot.pos");
  ck_assert_double_eq_tol(el(d, "linear_velocity", 0), 30.0, 0.5);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

static Suite *velocity_suite(void) {
  Suite *s = suite_create("velocity");
  TCase *tc = tcase_create("modes");
  tcase_add_test(tc, test_record_and_property);
  tcase_add_test(tc, test_one_metre_per_second_in_both_modes);
  tcase_add_test(tc, test_turning_offset_and_rotated_sensor);
  tcase_add_test(tc, test_position_mode_sees_a_teleported_robot_move);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(velocity_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
