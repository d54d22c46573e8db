/* Victim (MORSE robots/victim.py, builder robots/morserobots.py): a
 * ground robot carrying MORSE's builder game properties (Victim_Tag,
 * Requirements made a list of integers at init, Injured, Severity 10) that
 * a scene may override, with its own heal service (Severity one less per
 * call, Injured false at 0) that simulation details lists. Its rest on the
 * ground and its get_properties (the Robot class's only: the game
 * properties are not add_property ones) are test_robot_types.c's row.
 * SearchAndRescue's tests (test_type_search_and_rescue.c) heal it through
 * the sensor. */
#include <check.h>
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

/* A Victim `Victim` at (10, 0) with free properties `props` (a JSON
 * object), services on. Started. */
static morsim_world *victim_world(const char *props) {
  char text[1024];
  snprintf(text, sizeof text,
           "{\"morsim_scene\": 1, \"environment\": {\"relative_time\": true},"
           " \"robots\": [{\"name\": \"Victim\", \"type\": \"Victim\", \"services\": true,"
           "  \"pose\": [10, 0, 0, 0, 0, 0], \"properties\": %s}]}",
           props);
  morsim_world *w = us_world_new(1);
  ck_assert_msg(morsim_world_load_scene(w, text, strlen(text)) == 0, "%s", morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

START_TEST(test_victim_game_properties) {
  morsim_world *w = victim_world("{}");
  char buf[128];
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Victim_Tag", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "true");
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Requirements", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "[1, 2, 3]"); /* MORSE's init made the text a list */
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Injured", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "true");
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Severity", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "10");
  /* its own heal service: one step less severe, at 0 no longer injured */
  US_REQ_EQ(w, "h Victim heal", "h SUCCESS\n");
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Severity", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "9");
  for (int i = 0; i < 12; i++) US_REQ_EQ(w, "h Victim heal", "h SUCCESS\n");
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Severity", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "0");
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Injured", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "false");
  morsim_world_free(w);
  /* the scene's values win; a text requirement list is parsed */
  w = victim_world("{\"Severity\": 3, \"Requirements\": \"4, 5\"}");
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Requirements", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "[4, 5]");
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Severity", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "3");
  morsim_world_free(w);
  /* requirements that are not integers: the scene does not start (MORSE's
   * init raised ValueError) */
  const char *bad = "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"v\", \"type\": \"Victim\","
                    " \"properties\": {\"Requirements\": \"1,x\"}}]}";
  w = us_world_new(1);
  ck_assert_int_eq(morsim_world_load_scene(w, bad, strlen(bad)), 0);
  ck_assert_int_lt(morsim_world_start(w), 0);
  morsim_world_free(w);
}
END_TEST


START_TEST(test_details_list_heal) {
  morsim_world *w = victim_world("{}");
  cJSON *d = us_req_json(w, "d", "d simulation details");
  const cJSON *r = cJSON_GetArrayItem(cJSON_GetObjectItem(d, "robots"), 0);
  ck_assert_str_eq(cJSON_GetObjectItem(r, "type")->valuestring, "Victim");
  const cJSON *svcs = cJSON_GetObjectItem(r, "services");
  int heal = 0;
  const cJSON *e;
  cJSON_ArrayForEach(e, svcs) heal += strcmp(e->valuestring, "heal") == 0;
  ck_assert_int_eq(heal, 1);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

static Suite *victim_suite(void) {
  Suite *s = suite_create("type_victim");
  TCase *tc = tcase_create("victim");
  tcase_add_test(tc, test_victim_game_properties);
  tcase_add_test(tc, test_details_list_heal);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(victim_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
