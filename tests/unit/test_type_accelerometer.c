/* Accelerometer (reference §4.1, MORSE's sensors/accelerometer.py): the
 * distance since the last reading, velocity, acceleration (no gravity)
 * and angular acceleration in the sensor frame, in both ComputationModes
 * (MORSE's Position mode crashed); the step of a speed command is seen on
 * its tick (> 50 m/s^2), 1 m/s reads distance 1/60 per tick; the first
 * reading's distance is from the pose at init, not from the world origin
 * (MORSE's bug); an offset sensor on a turning robot reads the
 * centripetal acceleration. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

static const char *const NAMES[] = {"robot.vel", "robot.pos"};

/* An ATRV at `at` with a MotionVW and two Accelerometers at `mount`:
 * robot.vel (Automatic: Velocity) and robot.pos (Position). */
static morsim_world *acc_world(const morsim_pose *at, const morsim_pose *mount) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_object_set_pose(w, "robot", at), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.motion"), 0);
  for (int i = 0; i < 2; i++) {
    ck_assert_int_eq(morsim_component_add(w, "Accelerometer", NAMES[i]), 0);
    if (mount) ck_assert_int_eq(morsim_object_set_pose(w, NAMES[i], mount), 0);
    ck_assert_int_eq(morsim_component_add_service(w, NAMES[i]), 0);
  }
  ck_assert_int_eq(morsim_object_set_property(w, "robot.pos", "ComputationMode", "\"Position\""), 0);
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

START_TEST(test_first_reading_in_both_modes) {
  /* far from the world origin: MORSE's first distance was ~11 m here, and
   * its Position mode raised AttributeError */
  morsim_pose at = {10, 5, 0.10, 0, 0, 0.3};
  morsim_world *w = acc_world(&at, NULL);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = data(w, NAMES[i]);
    us_keys_exactly(d, "timestamp,distance,velocity,acceleration,angular_acceleration");
    ck_assert_double_lt(us_num(d, "distance"), 0.01);
    ck_assert_double_gt(us_num(d, "timestamp"), 0.0);
    cJSON_Delete(d);
  }
  cJSON *p = us_req_json(w, "p", "p robot.pos get_properties");
  const cJSON *cm = cJSON_GetObjectItem(cJSON_GetObjectItem(p, "properties"), "ComputationMode");
  ck_assert_str_eq(cJSON_GetArrayItem(cm, 0)->valuestring, "Position");
  cJSON_Delete(p);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_the_step_of_a_speed_command) {
  morsim_pose at = {0, 0, 0.10, 0, 0, 0};
  morsim_world *w = acc_world(&at, NULL);
  ck_assert_int_eq(morsim_world_step(w, 30), 0); /* at rest */
  for (int i = 0; i < 2; i++) {
    cJSON *d = data(w, NAMES[i]);
    ck_assert_double_lt(fabs(el(d, "acceleration", 0)), 0.5);
    ck_assert_double_lt(us_num(d, "distance"), 1e-3);
    cJSON_Delete(d);
  }
  US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = data(w, NAMES[i]);
    ck_assert_msg(el(d, "acceleration", 0) > 50.0, "%s: acceleration %g on the step's tick",
                  NAMES[i], el(d, "acceleration", 0));
    cJSON_Delete(d);
  }
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = data(w, NAMES[i]);
    ck_assert_double_eq_tol(us_num(d, "distance"), 1.0 / 60, 5e-4);
    ck_assert_double_eq_tol(el(d, "velocity", 0), 1.0, 0.02);
    ck_assert_double_lt(fabs(el(d, "acceleration", 0)), 1.0);
    cJSON_Delete(d);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_centripetal_acceleration_of_an_offset_sensor) {
  /* turning on the spot at 1 rad/s, a sensor 0.5 m ahead of the axis
   * reads w^2 r = 0.5 m/s^2 towards the centre (its -x) and moves at
   * 0.5 m/s along its y */
  morsim_pose at = {0, 0, 0.10, 0, 0, 0};
  morsim_pose mount = {0.5, 0, 0, 0, 0, 0};
  morsim_world *w = acc_world(&at, &mount);
  US_REQ_EQ(w, "1 robot.motion set_speed [0.0, 1.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = data(w, NAMES[i]);
    ck_assert_double_eq_tol(el(d, "velocity", 1), 0.5, 0.02);
    ck_assert_double_eq_tol(el(d, "acceleration", 0), -0.5, 0.05);
    ck_assert_double_eq_tol(el(d, "acceleration", 1), 0.0, 0.05);
    ck_assert_double_eq_tol(us_num(d, "distance"), 0.5 / 60, 5e-4);
    cJSON_Delete(d);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_angular_acceleration) {
  /* w from 0 to 1 rad/s in one tick: ~60 rad/s^2 about z on that tick */
  morsim_pose at = {0, 0, 0.10, 0, 0, 0};
  morsim_world *w = acc_world(&at, NULL);
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  US_REQ_EQ(w, "1 robot.motion set_speed [0.0, 1.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = data(w, NAMES[i]);
    ck_assert_msg(el(d, "angular_acceleration", 2) > 50.0, "%s: %g", NAMES[i],
                  el(d, "angular_acceleration", 2));
    cJSON_Delete(d);
  }
  morsim_world_free(w);
}
END_TEST

static Suite *accelerometer_suite(void) {
  Suite *s = suite_create("accelerometer");
  TCase *tc = tcase_create("modes");
  tcase_add_test(tc, test_first_reading_in_both_modes);
  tcase_add_test(tc, test_the_step_of_a_speed_command);
  tcase_add_test(tc, test_centripetal_acceleration_of_an_offset_sensor);
  tcase_add_test(tc, test_angular_acceleration);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(accelerometer_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
