/* Airspeed (reference 4.1, MORSE's sensors/airspeed.py):
 * diff_pressure = 0.5 * 1.225 * vx^2 along the sensor's x, in both
 * ComputationModes: 61.25 Pa at 10 m/s ahead, 0 for a sensor turned
 * across the motion. */
#include <math.h>
#include <stdlib.h>

#include "air_support.h"

static const char *const NAMES[] = {"robot.air", "robot.air_pos", "robot.air_side"};

/* An ATRV with MotionVW and Airspeeds: ahead (Automatic), ahead
 * (Position), turned 90 degrees (Automatic). */
static morsim_world *air_speed_world(void) {
  const char *scene =
      "{\"morsim_scene\": 1, \"robots\": ["
      "{\"name\": \"robot\", \"type\": \"ATRV\", \"pose\": [0, 0, 0.1, 0, 0, 0.4], "
      " \"components\": [{\"name\": \"robot.motion\", \"type\": \"MotionVW\", \"services\": true},"
      " {\"name\": \"robot.air\", \"type\": \"Airspeed\", \"pose\": [0, 0, 0.5, 0, 0, 0], "
      "  \"services\": true},"
      " {\"name\": \"robot.air_pos\", \"type\": \"Airspeed\", \"pose\": [0, 0, 0.5, 0, 0, 0], "
      "  \"services\": true, \"properties\": {\"ComputationMode\": \"Position\"}},"
      " {\"name\": \"robot.air_side\", \"type\": \"Airspeed\", "
      "  \"pose\": [0, 0, 0.5, 0, 0, 1.5707963267948966], \"services\": true}]}]}";
  return air_world(scene);
}

static double dp(morsim_world *w, const char *name) {
  cJSON *d = air_record(w, name);
  us_keys_exactly(d, "timestamp,diff_pressure");
  double v = us_num(d, "diff_pressure");
  cJSON_Delete(d);
  return v;
}

START_TEST(test_ten_metres_a_second) {
  morsim_world *w = air_speed_world();
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  for (int i = 0; i < 3; i++) ck_assert_double_eq_tol(dp(w, NAMES[i]), 0.0, 0.01);
  US_REQ_EQ(w, "1 robot.motion set_speed [10.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_double_eq_tol(dp(w, "robot.air"), 0.5 * 1.225 * 100, 0.5);
  ck_assert_double_eq_tol(dp(w, "robot.air_pos"), 0.5 * 1.225 * 100, 0.5);
  ck_assert_double_eq_tol(dp(w, "robot.air_side"), 0.0, 0.05);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_backwards) {
  /* v^2: the same pressure backwards */
  morsim_world *w = air_speed_world();
  US_REQ_EQ(w, "1 robot.motion set_speed [-2.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_double_eq_tol(dp(w, "robot.air"), 0.5 * 1.225 * 4, 0.05);
  ck_assert_double_eq_tol(dp(w, "robot.air_pos"), 0.5 * 1.225 * 4, 0.05);
  morsim_world_free(w);
}
END_TEST

int main(void) {
  Suite *s = suite_create("airspeed");
  TCase *tc = tcase_create("airspeed");
  tcase_add_test(tc, test_ten_metres_a_second);
  tcase_add_test(tc, test_backwards);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
