/* Barometer (reference 4.1, MORSE's sensors/barometer.py): the ISA
 * pressure from the sensor's height above its height at init, MORSE's
 * verified figures (100 m: 100129.05 Pa, 1000 m: 89871.08 Pa), its
 * ReferencePressure, the scene's gravity in the exponent. */
#include <math.h>
#include <stdlib.h>

#include "air_support.h"

static morsim_world *baro_world(const char *env, const char *props) {
  char scene[2048];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"environment\": {%s}, \"robots\": ["
           "{\"name\": \"robot\", \"type\": \"FakeRobot\", \"pose\": [0, 0, 50, 0, 0, 0], "
           " \"components\": [{\"name\": \"robot.baro\", \"type\": \"Barometer\", "
           " \"pose\": [0, 0, 0.3, 0, 0, 0], \"services\": true, \"properties\": {%s}}]}]}",
           env, props);
  return air_world(scene);
}

static double pressure(morsim_world *w) {
  cJSON *d = air_record(w, "robot.baro");
  us_keys_exactly(d, "timestamp,pressure");
  double p = us_num(d, "pressure");
  cJSON_Delete(d);
  return p;
}

static void move_to(morsim_world *w, double z) {
  char line[128];
  snprintf(line, sizeof line, "1 simulation set_object_position [\"robot\", [3, 4, %.17g]]", z);
  US_REQ_EQ(w, line, "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
}

START_TEST(test_pressure_against_height) {
  morsim_world *w = baro_world("", "");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  /* at its start height: the reference pressure, wherever that is */
  ck_assert_double_eq_tol(pressure(w), 101325.0, 1e-9);
  move_to(w, 150);
  ck_assert_double_eq_tol(pressure(w), 100129.05, 0.005);
  move_to(w, 1050);
  ck_assert_double_eq_tol(pressure(w), 89871.08, 0.005);
  /* below the start: more */
  move_to(w, 40);
  double p = pressure(w);
  ck_assert_double_eq_tol(p, 101325.0 * pow(1 + 0.0065 * 10 / 288.15, 9.81 * 0.0289644 / (8.31447 * 0.0065)), 1e-6);
  ck_assert_double_gt(p, 101325.0);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_reference_pressure_and_gravity) {
  morsim_world *w = baro_world("\"gravity\": 3.71", "\"ReferencePressure\": 600");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_double_eq_tol(pressure(w), 600.0, 1e-9);
  move_to(w, 150);
  double want = 600.0 * pow(1 - 0.0065 * 100 / 288.15, 3.71 * 0.0289644 / (8.31447 * 0.0065));
  ck_assert_double_eq_tol(pressure(w), want, 1e-9);
  cJSON *d = us_req_json(w, "p", "p robot.baro get_properties");
  const cJSON *rp = cJSON_GetObjectItem(cJSON_GetObjectItem(d, "properties"), "ReferencePressure");
  ck_assert_double_eq(cJSON_GetArrayItem(rp, 0)->valuedouble, 600.0);
  ck_assert_str_eq(cJSON_GetArrayItem(rp, 1)->valuestring, "float");
  ck_assert_str_eq(cJSON_GetArrayItem(rp, 3)->valuestring, "_ref_p");
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_above_the_model) {
  /* 50 km up the ISA base is negative: 0, not NaN */
  morsim_world *w = baro_world("", "");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  move_to(w, 50050);
  ck_assert_double_eq(pressure(w), 0.0);
  morsim_world_free(w);
}
END_TEST

int main(void) {
  Suite *s = suite_create("barometer");
  TCase *tc = tcase_create("isa");
  tcase_add_test(tc, test_pressure_against_height);
  tcase_add_test(tc, test_reference_pressure_and_gravity);
  tcase_add_test(tc, test_above_the_model);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
