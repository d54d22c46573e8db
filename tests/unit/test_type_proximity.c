/* Proximity (reference §4.1; MORSE sensors/proximity.py, builder
 * Proximity): the scene objects having the game property `Track` within
 * `Range` of the robot's origin, by the distance between origins, the
 * robot itself excluded; near_robots the same map; set_range and
 * set_tracked_tag; the builder's Range 30 and 12 Hz. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

/* `robot` at the origin carrying Proximity `robot.prox` (at 1 m ahead of
 * its origin, which must not matter), with `props`; ATRVs `near` at
 * (5, 0) with Catch_me, `plain` at (0, 3) without, `far` at (40, 0) with
 * Catch_me; a static box `crate` at (0, -2, 0.5) with Catch_me and one
 * `rock` at (-1, 0, 0.5) without. Started and stepped once. */
static morsim_world *prox_world(const char *props) {
  morsim_world *w = us_world_new(1);
  char scene[4096];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"robots\": ["
           "{\"name\": \"robot\", \"type\": \"ATRV\", \"pose\": [0, 0, 0.1, 0, 0, 0], "
           " \"properties\": {\"Catch_me\": true}, \"components\": [{\"name\": \"robot.prox\", "
           " \"type\": \"Proximity\", \"pose\": [1, 0, 0, 0, 0, 0], \"services\": true, "
           " \"properties\": {%s}}]},"
           "{\"name\": \"near\", \"type\": \"ATRV\", \"pose\": [5, 0, 0.1, 0, 0, 0], "
           " \"properties\": {\"Catch_me\": 1}},"
           "{\"name\": \"plain\", \"type\": \"ATRV\", \"pose\": [0, 3, 0.1, 0, 0, 0]},"
           "{\"name\": \"far\", \"type\": \"ATRV\", \"pose\": [40, 0, 0.1, 0, 0, 0], "
           " \"properties\": {\"Catch_me\": \"yes\"}}],"
           "\"objects\": ["
           "{\"name\": \"crate\", \"shape\": \"box\", \"size\": [0.5, 0.5, 1], "
           " \"translate\": [0, -2, 0.5], \"properties\": {\"Catch_me\": false}},"
           "{\"name\": \"rock\", \"shape\": \"box\", \"size\": [0.5, 0.5, 1], "
           " \"translate\": [-1, 0, 0.5]}]}",
           props);
  int rc = morsim_world_load_scene(w, scene, strlen(scene));
  ck_assert_msg(rc == 0, "load: %s (%s)", morsim_err_name(rc), morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  return w;
}

static cJSON *record(morsim_world *w) {
  char buf[8192];
  int n = morsim_component_get_data(w, "robot.prox", buf, sizeof buf);
  ck_assert_int_gt(n, 0);
  cJSON *j = cJSON_Parse(buf);
  ck_assert_ptr_nonnull(j);
  us_keys_exactly(j, "timestamp,near_objects,near_robots");
  /* the alias is the same map */
  ck_assert(cJSON_Compare(cJSON_GetObjectItem(j, "near_objects"),
                          cJSON_GetObjectItem(j, "near_robots"), 1));
  return j;
}

/* The distance between the origins of robot and `name` now. */
static double origin_distance(morsim_world *w, const char *name) {
  morsim_pose a, b;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &a), 0);
  ck_assert_int_eq(morsim_object_get_pose(w, name, &b), 0);
  return sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
}

/* near_objects holds exactly `keys` (comma-separated, "" none), each at
 * its origin distance. */
static void expect_near(morsim_world *w, const char *keys) {
  cJSON *j = record(w);
  const cJSON *near = cJSON_GetObjectItem(j, "near_objects");
  if (*keys) {
    us_keys_exactly(near, keys);
  } else {
    ck_assert_int_eq(cJSON_GetArraySize(near), 0);
  }
  const cJSON *e;
  cJSON_ArrayForEach(e, near) {
    double want = origin_distance(w, e->string);
    ck_assert_msg(fabs(e->valuedouble - want) < 1e-9, "%s at %.9f, its origin at %.9f",
                  e->string, e->valuedouble, want);
  }
  cJSON_Delete(j);
}

START_TEST(test_default_track_sees_every_robot_in_range) {
  /* Track "Robot_Tag", which MORSE's builder gave every robot; Range 30:
   * near and plain, not far (40 m) nor the robot itself, no object */
  morsim_world *w = prox_world("");
  expect_near(w, "near,plain");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_tracked_property_robots_and_objects) {
  /* every scene object that HAS the property counts, whatever its value */
  morsim_world *w = prox_world("\"Track\": \"Catch_me\"");
  expect_near(w, "near,crate");
  cJSON *j = record(w);
  const cJSON *near = cJSON_GetObjectItem(j, "near_objects");
  /* from the robot's origin (0, 0, 0.1), not the sensor's (1, 0, 0.1) */
  ck_assert_double_eq_tol(cJSON_GetObjectItem(near, "near")->valuedouble, 5.0, 1e-3);
  ck_assert_double_eq_tol(cJSON_GetObjectItem(near, "crate")->valuedouble,
                          sqrt(4.0 + 0.4 * 0.4), 1e-3);
  /* nearest first */
  ck_assert_str_eq(near->child->string, "crate");
  cJSON_Delete(j);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_range_bounds_by_origin_distance) {
  /* the crate's nearest face is 1.75 m away, its origin 2.04 m: Range 1.9
   * leaves it out, 2.1 takes it */
  morsim_world *w = prox_world("\"Track\": \"Catch_me\", \"Range\": 1.9");
  expect_near(w, "");
  morsim_world_free(w);
  w = prox_world("\"Track\": \"Catch_me\", \"Range\": 2.1");
  expect_near(w, "crate");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_services_change_range_and_tag) {
  morsim_world *w = prox_world("\"Track\": \"Catch_me\"");
  expect_near(w, "near,crate");
  US_REQ_EQ(w, "1 robot.prox set_range [50]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 5), 0); /* 12 Hz in 60: every fifth tick */
  expect_near(w, "near,crate,far");
  /* stored as a float */
  cJSON *a = us_req_json(w, "2", "2 robot.prox get_properties");
  const cJSON *r = cJSON_GetArrayItem(
      cJSON_GetObjectItem(cJSON_GetObjectItem(a, "properties"), "Range"), 0);
  ck_assert_double_eq(r->valuedouble, 50.0);
  cJSON_Delete(a);
  ck_assert_msg(strstr(us_req(w, "3 robot.prox get_properties"), "\"Range\": [50.0, ") != NULL,
                "%s", us_req(w, "3 robot.prox get_properties"));
  US_REQ_EQ(w, "4 robot.prox set_tracked_tag [\"Robot_Tag\"]", "4 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 5), 0);
  expect_near(w, "near,plain,far");
  US_REQ_EQ(w, "5 robot.prox set_tracked_tag [\"Nobody\"]", "5 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 5), 0);
  expect_near(w, "");
  /* MORSE's arity and type errors */
  const char *bad = us_req(w, "6 robot.prox set_range");
  ck_assert_msg(strncmp(bad, "6 FAILED ", 9) == 0, "%s", bad);
  bad = us_req(w, "7 robot.prox set_tracked_tag [1]");
  ck_assert_msg(strncmp(bad, "7 FAILED ", 9) == 0, "%s", bad);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_builder_defaults) {
  morsim_world *w = prox_world("");
  const char *a = us_req(w, "1 robot.prox get_properties");
  ck_assert_msg(strstr(a, "\"Range\": [30.0, \"float\", ") != NULL, "%s", a);
  ck_assert_msg(strstr(a, "\"Track\": [\"Robot_Tag\", \"string\", ") != NULL, "%s", a);
  morsim_world_free(w);
  int index = -1;
  for (int k = 0; k < morsim_type_count(); k++)
    if (strcmp(morsim_type_name(k), "Proximity") == 0) index = k;
  ck_assert_int_ge(index, 0);
  char buf[1 << 14];
  ck_assert_int_gt(morsim_type_describe(index, buf, sizeof buf), 0);
  cJSON *d = cJSON_Parse(buf);
  ck_assert_double_eq(cJSON_GetObjectItem(d, "frequency")->valuedouble, 12.0);
  cJSON_Delete(d);
}
END_TEST

static Suite *prox_suite(void) {
  Suite *s = suite_create("proximity");
  TCase *tc = tcase_create("near");
  tcase_add_test(tc, test_default_track_sees_every_robot_in_range);
  tcase_add_test(tc, test_tracked_property_robots_and_objects);
  tcase_add_test(tc, test_range_bounds_by_origin_distance);
  tcase_add_test(tc, test_services_change_range_and_tag);
  tcase_add_test(tc, test_builder_defaults);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(prox_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
