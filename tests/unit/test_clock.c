/* Clock (reference §4.1): a record of `timestamp` only, the robot's time.
 * The type that shows what adding a sensor takes: lib/components/clock.c,
 * one row in lib/components/types.h, and this file. */
#include <check.h>
#include <cjson/cJSON.h>
#include <string.h>

#include "unit_support.h"

static morsim_world *clock_world(double hz) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Clock", "robot.clock"), 0);
  if (hz > 0) ck_assert_int_eq(morsim_component_set_frequency(w, "robot.clock", hz), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.clock"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

START_TEST(test_clock_is_registered_as_a_sensor) {
  int found = 0;
  for (int i = 0; i < morsim_type_count(); i++)
    if (strcmp(morsim_type_name(i), "Clock") == 0) {
      found = 1;
      ck_assert_int_eq(morsim_type_kind(i), MORSIM_KIND_SENSOR);
    }
  ck_assert(found);
  /* It describes itself like every type: a sensor with no field of its own. */
  const char *text = morsim_types_json();
  cJSON *all = us_json_loads(text, strlen(text)); /* Orientation's default is Infinity */
  ck_assert_ptr_nonnull(all);
  const cJSON *types = cJSON_GetObjectItemCaseSensitive(all, "types"), *t;
  int described = 0;
  cJSON_ArrayForEach(t, types) {
    const cJSON *name = cJSON_GetObjectItemCaseSensitive(t, "name");
    if (cJSON_IsString(name) && strcmp(name->valuestring, "Clock") == 0) described = 1;
  }
  ck_assert(described);
  cJSON_Delete(all);
}
END_TEST

START_TEST(test_record_is_the_timestamp_only) {
  morsim_world *w = clock_world(0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  char buf[256];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.clock", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "{\"timestamp\": 0.5}");
  US_REQ_EQ(w, "c robot.clock get_local_data", "c SUCCESS {\"timestamp\": 0.5}\n");
  US_REQ_EQ(w, "p robot.clock get_properties", "p SUCCESS {\"properties\": {}}\n");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_frequency_sets_when_the_time_is_read) {
  morsim_world *w = clock_world(10);
  char buf[256];
  /* At 10 Hz in a 60 Hz world the record changes every sixth tick. */
  ck_assert_int_eq(morsim_world_step(w, 7), 0);
  ck_assert_int_gt(morsim_component_get_data(w, "robot.clock", buf, sizeof buf), 0);
  cJSON *d = cJSON_Parse(buf);
  double t7 = cJSON_GetObjectItemCaseSensitive(d, "timestamp")->valuedouble;
  cJSON_Delete(d);
  ck_assert_int_eq(morsim_world_step(w, 4), 0);
  ck_assert_int_gt(morsim_component_get_data(w, "robot.clock", buf, sizeof buf), 0);
  d = cJSON_Parse(buf);
  ck_assert_double_eq(cJSON_GetObjectItemCaseSensitive(d, "timestamp")->valuedouble, t7);
  cJSON_Delete(d);
  ck_assert_int_eq(morsim_world_step(w, 2), 0);
  ck_assert_int_gt(morsim_component_get_data(w, "robot.clock", buf, sizeof buf), 0);
  d = cJSON_Parse(buf);
  ck_assert_double_eq_tol(cJSON_GetObjectItemCaseSensitive(d, "timestamp")->valuedouble, t7 + 0.1, 1e-12);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

int main(void) {
  Suite *s = suite_create("clock");
  TCase *tc = tcase_create("clock");
  tcase_add_test(tc, test_clock_is_registered_as_a_sensor);
  tcase_add_test(tc, test_record_is_the_timestamp_only);
  tcase_add_test(tc, test_frequency_sets_when_the_time_is_read);
  suite_add_tcase(s, tc);
  SRunner *r = srunner_create(s);
  srunner_run_all(r, CK_NORMAL);
  int failed = srunner_ntests_failed(r);
  srunner_free(r);
  return failed ? 1 : 0;
}
