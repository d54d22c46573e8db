/* Battery (reference §4.1, MORSE's sensors/battery.py): charge 100 % and
 * "Charged" at start; DischargingRate 0.05 %/s by default; at rate 10 it
 * loses 20 % in 2 s ("Discharging"), floors at 0 (still "Discharging"),
 * and inside a zone of type Charging gains 10 %/s ("Charging") up to 100
 * ("Charged"); a zone of another type does not charge it; the sensor's
 * own position counts, not its robot's. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

/* An ATRV at the origin with a Battery (rate `rate`, mounted `ahead` m in
 * front of the origin); a Charging zone 4 m wide around (10, 0) and a
 * Danger zone around (-10, 0). */
static morsim_world *bat_world(double rate, double ahead) {
  morsim_world *w = us_world_new(1);
  char scene[1024];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"environment\": {\"tick_rate\": 60},"
           " \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", \"translate\": [0, 0, 0.1],"
           "   \"components\": [{\"name\": \"robot.battery\", \"type\": \"Battery\","
           "                     \"translate\": [%.17g, 0, 0], \"services\": true%s}]}],"
           " \"zones\": [{\"name\": \"dock\", \"type\": \"Charging\", \"size\": [4, 4, 2],"
           "              \"translate\": [10, 0, 1]},"
           "             {\"name\": \"field\", \"type\": \"Danger\", \"size\": [4, 4, 2],"
           "              \"translate\": [-10, 0, 1]}]}",
           ahead, rate > 0 ? ", \"properties\": {\"DischargingRate\": RATE}" : "");
  /* the rate in place of RATE */
  char *r = strstr(scene, "RATE");
  if (r) {
    char tail[1024];
    snprintf(tail, sizeof tail, "%s", r + 4);
    snprintf(r, sizeof scene - (size_t)(r - scene), "%.17g%s", rate, tail);
  }
  ck_assert_msg(morsim_world_load_scene(w, scene, strlen(scene)) == 0, "%s", morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

static cJSON *data(morsim_world *w) { return us_req_json(w, "b", "b robot.battery get_local_data"); }

static void move_robot(morsim_world *w, double x) {
  char line[128];
  snprintf(line, sizeof line, "m simulation set_object_position [\"robot\", [%.17g, 0, 0.1]]", x);
  US_REQ_EQ(w, line, "m SUCCESS\n");
}

static void expect(morsim_world *w, double charge, const char *status) {
  cJSON *d = data(w);
  ck_assert_msg(fabs(us_num(d, "charge") - charge) < 1e-6, "charge %.9f, expected %g",
                us_num(d, "charge"), charge);
  ck_assert_str_eq(cJSON_GetObjectItem(d, "status")->valuestring, status);
  cJSON_Delete(d);
}

START_TEST(test_defaults) {
  morsim_world *w = bat_world(0, 0);
  cJSON *d = data(w);
  us_keys_exactly(d, "timestamp,charge,status");
  cJSON_Delete(d);
  expect(w, 100.0, "Charged");
  cJSON *p = us_req_json(w, "p", "p robot.battery get_properties");
  const cJSON *rate = cJSON_GetObjectItem(cJSON_GetObjectItem(p, "properties"), "DischargingRate");
  ck_assert_double_eq(cJSON_GetArrayItem(rate, 0)->valuedouble, 0.05);
  cJSON_Delete(p);
  /* 0.05 %/s: 10 s cost 0.5 % */
  ck_assert_int_eq(morsim_world_step(w, 600), 0);
  expect(w, 99.5, "Discharging");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_rate_ten_loses_twenty_percent_in_two_seconds) {
  morsim_world *w = bat_world(10, 0);
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  expect(w, 80.0, "Discharging");
  /* another zone type does not charge */
  move_robot(w, -10);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  expect(w, 70.0, "Discharging");
  /* a Charging zone does: +10 %/s, then full */
  move_robot(w, 10);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  expect(w, 80.0, "Charging");
  /* 100 reached on the 120th tick is not above it yet (MORSE's `charge >
   * 100`): "Charged" from the next */
  ck_assert_int_eq(morsim_world_step(w, 121), 0);
  expect(w, 100.0, "Charged");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  expect(w, 100.0, "Charged");
  /* out again, down to 0 and no further */
  move_robot(w, 0);
  ck_assert_int_eq(morsim_world_step(w, 60 * 11), 0);
  expect(w, 0.0, "Discharging");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_the_sensors_position_counts) {
  /* the robot's origin at x = 7.5 is outside the dock (8 to 12), the
   * battery 1 m ahead of it is inside */
  morsim_world *w = bat_world(10, 1.0);
  move_robot(w, 7.5);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  cJSON *d = data(w);
  ck_assert_str_eq(cJSON_GetObjectItem(d, "status")->valuestring, "Charged");
  cJSON_Delete(d);
  move_robot(w, 6.5);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  expect(w, 90.0, "Discharging");
  morsim_world_free(w);
}
END_TEST

static Suite *battery_suite(void) {
  Suite *s = suite_create("battery");
  TCase *tc = tcase_create("charge");
  tcase_add_test(tc, test_defaults);
  tcase_add_test(tc, test_rate_ten_loses_twenty_percent_in_two_seconds);
  tcase_add_test(tc, test_the_sensors_position_counts);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(battery_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
