/* IMU (reference 4.1, MORSE's sensors/imu.py): angular velocity and
 * linear acceleration including gravity in the sensor frame, in both
 * ComputationModes: +9.81 on z at rest (the scene's gravity), the rate of
 * a turning robot, a mounted sensor's own frame (gravity along its axes),
 * an offset sensor's centripetal term; magnetic_field is the
 * Magnetometer's model on today's date, at the default origin without a
 * geodetic one (MORSE crashed). */
#include <math.h>
#include <stdlib.h>

#include "air_support.h"
#include "cxx/geodesy.h"
#include "cxx/magnetic.h"

static const char *const NAMES[] = {"robot.imu", "robot.imu_pos"};

/* An ATRV at rest with MotionVW robot.motion and two IMUs at `mount`
 * (robot.imu Automatic, robot.imu_pos Position), environment `env`. */
static morsim_world *imu_world(const char *env, const char *mount) {
  char scene[4096];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"environment\": {%s}, \"robots\": ["
           "{\"name\": \"robot\", \"type\": \"ATRV\", \"pose\": [0, 0, 0.1, 0, 0, 0], "
           " \"components\": [{\"name\": \"robot.motion\", \"type\": \"MotionVW\", "
           " \"services\": true},"
           " {\"name\": \"robot.imu\", \"type\": \"IMU\", \"pose\": [%s], \"services\": true},"
           " {\"name\": \"robot.imu_pos\", \"type\": \"IMU\", \"pose\": [%s], \"services\": true,"
           "  \"properties\": {\"ComputationMode\": \"Position\"}}]}]}",
           env, mount, mount);
  return air_world(scene);
}

START_TEST(test_gravity_at_rest) {
  morsim_world *w = imu_world("", "0, 0, 0.3, 0, 0, 0");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = air_record(w, NAMES[i]);
    us_keys_exactly(d, "timestamp,angular_velocity,linear_acceleration,magnetic_field");
    ck_assert_double_eq_tol(air_at(d, "linear_acceleration", 0), 0.0, 0.05);
    ck_assert_double_eq_tol(air_at(d, "linear_acceleration", 1), 0.0, 0.05);
    ck_assert_double_eq_tol(air_at(d, "linear_acceleration", 2), 9.81, 0.05);
    for (int k = 0; k < 3; k++) ck_assert_double_eq_tol(air_at(d, "angular_velocity", k), 0, 0.01);
    cJSON_Delete(d);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_the_scenes_gravity) {
  morsim_world *w = imu_world("\"gravity\": 1.62", "0, 0, 0.3, 0, 0, 0");
  ck_assert_int_eq(morsim_world_step(w, 90), 0);
  cJSON *d = air_record(w, "robot.imu");
  ck_assert_double_eq_tol(air_at(d, "linear_acceleration", 2), 1.62, 0.05);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_mounted_frame) {
  /* pitched 90 degrees (its x down): gravity's reaction along its -x */
  morsim_world *w = imu_world("", "0, 0, 0.3, 0, 1.5707963267948966, 0");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = air_record(w, NAMES[i]);
    ck_assert_double_eq_tol(air_at(d, "linear_acceleration", 0), -9.81, 0.05);
    ck_assert_double_eq_tol(air_at(d, "linear_acceleration", 2), 0.0, 0.05);
    cJSON_Delete(d);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_rate_of_a_turning_robot) {
  morsim_world *w = imu_world("", "0, 0, 0.3, 0, 0, 0");
  US_REQ_EQ(w, "1 robot.motion set_speed [0.0, 0.5]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = air_record(w, NAMES[i]);
    ck_assert_double_eq_tol(air_at(d, "angular_velocity", 2), 0.5, 0.01);
    ck_assert_double_eq_tol(air_at(d, "angular_velocity", 0), 0.0, 0.01);
    ck_assert_double_eq_tol(air_at(d, "linear_acceleration", 2), 9.81, 0.1);
    cJSON_Delete(d);
  }
  /* a sensor yawed 90 degrees on the robot still turns about its z */
  morsim_world_free(w);
}
END_TEST

START_TEST(test_offset_sensor_centripetal) {
  /* 0.5 m ahead of the axis, turning at 1 rad/s: w^2 r = 0.5 m/s^2
   * towards the centre (its -x), gravity on z */
  morsim_world *w = imu_world("", "0.5, 0, 0, 0, 0, 0");
  US_REQ_EQ(w, "1 robot.motion set_speed [0.0, 1.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = air_record(w, NAMES[i]);
    ck_assert_double_eq_tol(air_at(d, "linear_acceleration", 0), -0.5, 0.05);
    ck_assert_double_eq_tol(air_at(d, "linear_acceleration", 1), 0.0, 0.05);
    ck_assert_double_eq_tol(air_at(d, "linear_acceleration", 2), 9.81, 0.1);
    ck_assert_double_eq_tol(air_at(d, "angular_velocity", 2), 1.0, 0.02);
    cJSON_Delete(d);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_magnetic_field) {
  /* the Magnetometer's model at the sensor, today's date */
  morsim_world *w = imu_world(
      "\"properties\": {\"longitude\": 120, \"latitude\": 0, \"altitude\": 0}",
      "0, 0, 0.3, 0, 0, 0");
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  cJSON *d = air_record(w, "robot.imu");
  morsim_pose s;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot.imu", &s), 0);
  morsim__geo_frame f;
  morsim__geo_frame_init(&f, 120, 0, 0, NAN);
  double p[3] = {s.x, s.y, s.z}, geo[3], want[3];
  morsim__geo_world_to_geodetic(&f, p, geo);
  ck_assert_int_eq(morsim__wmm_field(2015.0, geo[0], geo[1], geo[2], want), 0);
  /* within the secular change since 2015 (tens of nT a year) */
  for (int k = 0; k < 3; k++)
    ck_assert_double_eq_tol(air_at(d, "magnetic_field", k), want[k], 2000.0);
  ck_assert_double_gt(air_at(d, "magnetic_field", 0), 30000.0);
  ck_assert_double_lt(air_at(d, "magnetic_field", 2), -5000.0);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_default_origin) {
  morsim_world *w = imu_world("", "0, 0, 0.3, 0, 0, 0");
  ck_assert_int_eq(morsim_world_step(w, 2), 0);
  cJSON *d = air_record(w, "robot.imu");
  double want[3];
  ck_assert_int_eq(morsim__wmm_field(2015.0, 0, 0, 0.4, want), 0);
  for (int k = 0; k < 3; k++)
    ck_assert_double_eq_tol(air_at(d, "magnetic_field", k), want[k], 2000.0);
  ck_assert_double_gt(air_at(d, "magnetic_field", 0), 20000.0);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

int main(void) {
  Suite *s = suite_create("imu");
  TCase *tc = tcase_create("imu");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_gravity_at_rest);
  tcase_add_test(tc, test_the_scenes_gravity);
  tcase_add_test(tc, test_mounted_frame);
  tcase_add_test(tc, test_rate_of_a_turning_robot);
  tcase_add_test(tc, test_offset_sensor_centripetal);
  tcase_add_test(tc, test_magnetic_field);
  tcase_add_test(tc, test_default_origin);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
