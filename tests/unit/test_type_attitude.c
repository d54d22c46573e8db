/* Attitude (reference 4.1, MORSE's sensors/attitude.py): the sensor's
 * orientation as {"yaw", "pitch", "roll"} and its rates in its own frame,
 * in both ComputationModes; UseAngleAgainstNorth gives minus the compass
 * heading (MORSE's normalise_angle(-angle_against_geographic_north)). */
#include <math.h>
#include <stdlib.h>

#include "air_support.h"

static const char *const NAMES[] = {"robot.att", "robot.att_pos"};

/* An ATRV yawed `yaw` with MotionVW and two Attitudes mounted at `mount`
 * (Automatic and Position), their extra properties `props`, the
 * environment's properties `env`. */
static morsim_world *att_world(double yaw, const char *mount, const char *props,
                               const char *env) {
  char scene[4096];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"environment\": {\"properties\": {%s}}, \"robots\": ["
           "{\"name\": \"robot\", \"type\": \"ATRV\", \"pose\": [0, 0, 0.1, 0, 0, %.17g], "
           " \"components\": [{\"name\": \"robot.motion\", \"type\": \"MotionVW\", "
           " \"services\": true},"
           " {\"name\": \"robot.att\", \"type\": \"Attitude\", \"pose\": [%s], \"services\": true,"
           "  \"properties\": {%s}},"
           " {\"name\": \"robot.att_pos\", \"type\": \"Attitude\", \"pose\": [%s], "
           "  \"services\": true, \"properties\": {\"ComputationMode\": \"Position\"%s%s}}]}]}",
           env, yaw, mount, props, mount, *props ? ", " : "", props);
  return air_world(scene);
}

static double rot(const cJSON *d, const char *angle) {
  const cJSON *r = cJSON_GetObjectItemCaseSensitive(d, "rotation");
  ck_assert(cJSON_IsObject(r));
  us_keys_exactly(r, "yaw,pitch,roll");
  return us_num(r, angle);
}

START_TEST(test_rotated_robot) {
  morsim_world *w = att_world(1.2, "0, 0, 0.3, 0.1, 0.2, 0", "", "");
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  morsim_pose s;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot.att", &s), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = air_record(w, NAMES[i]);
    us_keys_exactly(d, "timestamp,rotation,angular_velocity");
    ck_assert_double_eq_tol(rot(d, "yaw"), s.yaw, 1e-9);
    ck_assert_double_eq_tol(rot(d, "pitch"), s.pitch, 1e-9);
    ck_assert_double_eq_tol(rot(d, "roll"), s.roll, 1e-9);
    ck_assert_double_eq_tol(rot(d, "pitch"), 0.2, 1e-3);
    ck_assert_double_eq_tol(rot(d, "roll"), 0.1, 1e-3);
    cJSON_Delete(d);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_turning_rates) {
  /* a sensor pitched 90 degrees: the robot's yaw rate is about its x */
  morsim_world *w = att_world(0.0, "0, 0, 0.3, 0, -1.5707963267948966, 0", "", "");
  US_REQ_EQ(w, "1 robot.motion set_speed [0.0, 0.5]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = air_record(w, NAMES[i]);
    ck_assert_double_eq_tol(air_at(d, "angular_velocity", 0), 0.5, 0.01);
    ck_assert_double_eq_tol(air_at(d, "angular_velocity", 1), 0.0, 0.01);
    ck_assert_double_eq_tol(air_at(d, "angular_velocity", 2), 0.0, 0.01);
    cJSON_Delete(d);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_angle_against_north) {
  /* angle_against_north 30 degrees (X 30 degrees east of north), robot
   * yaw 0.5: heading = pi/2 - (yaw - angle_east), angle_east = 30 deg -
   * 90 deg; yaw' = normalise(-heading) = yaw - 30 degrees */
  const char *env =
      "\"longitude\": 1.4333, \"latitude\": 43.6, \"altitude\": 135, \"angle_against_north\": 30";
  morsim_world *w = att_world(0.5, "0, 0, 0.3, 0, 0, 0", "\"UseAngleAgainstNorth\": true", env);
  ck_assert_int_eq(morsim_world_step(w, 5), 0);
  morsim_pose s;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot.att", &s), 0);
  for (int i = 0; i < 2; i++) {
    cJSON *d = air_record(w, NAMES[i]);
    ck_assert_double_eq_tol(rot(d, "yaw"), s.yaw - M_PI / 6, 1e-9);
    ck_assert_double_eq_tol(rot(d, "yaw"), 0.5 - M_PI / 6, 1e-3);
    cJSON_Delete(d);
  }
  morsim_world_free(w);
  /* no angle_against_north: the world's X is east, yaw - pi/2, wrapped
   * into [-pi, pi) */
  w = att_world(-2.0, "0, 0, 0.3, 0, 0, 0", "\"UseAngleAgainstNorth\": true",
                "\"longitude\": 1.4333, \"latitude\": 43.6");
  ck_assert_int_eq(morsim_world_step(w, 5), 0);
  ck_assert_int_eq(morsim_object_get_pose(w, "robot.att", &s), 0);
  cJSON *d = air_record(w, "robot.att");
  ck_assert_double_eq_tol(rot(d, "yaw"), s.yaw - M_PI / 2 + 2 * M_PI, 1e-9);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

int main(void) {
  Suite *s = suite_create("attitude");
  TCase *tc = tcase_create("attitude");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_rotated_robot);
  tcase_add_test(tc, test_turning_rates);
  tcase_add_test(tc, test_angle_against_north);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
