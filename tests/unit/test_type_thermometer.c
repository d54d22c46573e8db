/* Thermometer (reference 4.1, MORSE's sensors/thermometer.py):
 * DefaultTemperature plus, for each scene object having the FireTag game
 * property (passive objects, shapeless ones too, and robots), its
 * intensity (the property's value if a number, FireTemperature otherwise)
 * times exp(-Alpha d) for d < Range, d from the sensor to the object's
 * origin; the properties as MORSE declared them. */
#include <math.h>
#include <stdlib.h>

#include "air_support.h"

/* A FakeRobot at the origin with Thermometer robot.temp (1 m up, props
 * `props`) and the scene's objects `objects` and extra robots `robots`. */
static morsim_world *thermo_world(const char *props, const char *objects, const char *robots) {
  char scene[4096];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"robots\": ["
           "{\"name\": \"robot\", \"type\": \"FakeRobot\", \"pose\": [0, 0, 0, 0, 0, 0], "
           " \"components\": [{\"name\": \"robot.temp\", \"type\": \"Thermometer\", "
           " \"pose\": [0, 0, 1, 0, 0, 0], \"services\": true, \"properties\": {%s}}]}%s],"
           " \"objects\": [%s]}",
           props, robots, objects);
  morsim_world *w = air_world(scene);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  return w;
}

static double temperature(morsim_world *w) {
  cJSON *d = air_record(w, "robot.temp");
  us_keys_exactly(d, "timestamp,temperature");
  double t = us_num(d, "temperature");
  cJSON_Delete(d);
  return t;
}

START_TEST(test_no_fire) {
  morsim_world *w = thermo_world("", "{\"name\": \"rock\", \"shape\": \"box\", "
                                     "\"size\": [1, 1, 1], \"translate\": [2, 0, 1]}", "");
  ck_assert_double_eq(temperature(w), 15.0);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_fire_sources) {
  /* a Fire box 3 m away (FireTemperature: its value is a string), a
   * shapeless Fire of 500 4 m away, a bool-tagged one 5 m away
   * (FireTemperature: MORSE's type(f) is not int or float) */
  morsim_world *w = thermo_world(
      "",
      "{\"name\": \"fire\", \"shape\": \"box\", \"size\": [0.5, 0.5, 0.5], "
      " \"translate\": [3, 0, 1], \"properties\": {\"Fire\": \"yes\"}},"
      "{\"name\": \"hot\", \"shape\": \"none\", \"translate\": [0, 4, 1], "
      " \"properties\": {\"Fire\": 500}},"
      "{\"name\": \"flag\", \"shape\": \"box\", \"size\": [0.5, 0.5, 0.5], "
      " \"translate\": [0, -5, 1], \"properties\": {\"Fire\": true}}",
      "");
  double want = 15.0 + 200.0 * exp(-0.2 * 3) + 500.0 * exp(-0.2 * 4) + 200.0 * exp(-0.2 * 5);
  ck_assert_double_eq_tol(temperature(w), want, 1e-9);
  /* moving closer to the 500: warmer */
  US_REQ_EQ(w, "1 simulation set_object_position [\"robot\", [0, 3, 0]]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  double d_fire = sqrt(9.0 + 9.0), d_flag = 8.0;
  want = 15.0 + 200.0 * exp(-0.2 * d_fire) + 500.0 * exp(-0.2 * 1) + 200.0 * exp(-0.2 * d_flag);
  ck_assert_double_eq_tol(temperature(w), want, 1e-9);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_properties) {
  /* another tag, default, fire temperature, range and alpha */
  morsim_world *w = thermo_world(
      "\"FireTag\": \"Lava\", \"DefaultTemperature\": -5, \"FireTemperature\": 1000, "
      "\"Range\": 10, \"Alpha\": 0.5",
      "{\"name\": \"fire\", \"shape\": \"box\", \"size\": [0.5, 0.5, 0.5], "
      " \"translate\": [3, 0, 1], \"properties\": {\"Fire\": 1}},"
      "{\"name\": \"lava\", \"shape\": \"box\", \"size\": [0.5, 0.5, 0.5], "
      " \"translate\": [0, 6, 1], \"properties\": {\"Lava\": \"hot\"}},"
      "{\"name\": \"far\", \"shape\": \"box\", \"size\": [0.5, 0.5, 0.5], "
      " \"translate\": [0, -12, 1], \"properties\": {\"Lava\": 1}}",
      "");
  ck_assert_double_eq_tol(temperature(w), -5.0 + 1000.0 * exp(-0.5 * 6), 1e-9);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_robot_source) {
  /* a burning ATRV 2 m away (origin at z 0.1; the sensor at z 1) */
  morsim_world *w = thermo_world("", "",
                                 ",{\"name\": \"torch\", \"type\": \"ATRV\", "
                                 "\"pose\": [2, 0, 0.1, 0, 0, 0], \"properties\": {\"Fire\": 300.5}}");
  double d = sqrt(4.0 + 0.81);
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "torch", &p), 0);
  d = sqrt(p.x * p.x + p.y * p.y + (p.z - 1) * (p.z - 1));
  ck_assert_double_eq_tol(temperature(w), 15.0 + 300.5 * exp(-0.2 * d), 1e-6);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_get_properties) {
  morsim_world *w = thermo_world("", "", "");
  const char *ans = us_req(w, "p robot.temp get_properties");
  /* MORSE's defaults, Range its sys.maxsize as an int */
  ck_assert_ptr_nonnull(strstr(ans, "\"Range\": [9223372036854775807, \"float\""));
  ck_assert_ptr_nonnull(strstr(ans, "\"FireTag\": [\"Fire\", \"string\", "
                                    "\"Tag indicating that an object is a fire source\", \"_tag\"]"));
  ck_assert_ptr_nonnull(strstr(ans, "\"Alpha\": [0.2, \"float\""));
  ck_assert_ptr_nonnull(strstr(ans, "\"DefaultTemperature\": [15.0, \"float\""));
  ck_assert_ptr_nonnull(strstr(ans, "\"FireTemperature\": [200.0, \"float\""));
  morsim_world_free(w);
}
END_TEST

int main(void) {
  Suite *s = suite_create("thermometer");
  TCase *tc = tcase_create("fire");
  tcase_add_test(tc, test_no_fire);
  tcase_add_test(tc, test_fire_sources);
  tcase_add_test(tc, test_properties);
  tcase_add_test(tc, test_robot_source);
  tcase_add_test(tc, test_get_properties);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
