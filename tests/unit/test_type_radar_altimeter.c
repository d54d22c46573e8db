/* RadarAltimeter (reference §4.1; MORSE sensors/radar_altimeter.py): one
 * ray from the sensor towards world -Z, whatever its attitude, through its
 * own robot; `z` the distance to what it hits, Infinity (the JSON token
 * MORSE's json.dumps wrote) past MaxRange. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

/* An ATRV `robot` at `robot_pose` ([x, y, z, roll, pitch, yaw] JSON text),
 * NoGravity if `hover`, with a RadarAltimeter `robot.alt` at `sensor_pose`
 * on it and `props`, in a scene of `objects`. Started, stepped `ticks`. */
static morsim_world *alt_world(const char *robot_pose, int hover, const char *sensor_pose,
                               const char *props, const char *objects, int ticks) {
  morsim_world *w = us_world_new(1);
  char scene[4096];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
           "\"pose\": %s, \"properties\": {\"NoGravity\": %s}, \"components\": [{\"name\": "
           "\"robot.alt\", \"type\": \"RadarAltimeter\", \"pose\": %s, \"services\": true, "
           "\"properties\": {%s}}]}], \"objects\": [%s]}",
           robot_pose, hover ? "true" : "false", sensor_pose, props, objects);
  int rc = morsim_world_load_scene(w, scene, strlen(scene));
  ck_assert_msg(rc == 0, "load: %s (%s)", morsim_err_name(rc), morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, ticks), 0);
  return w;
}

static double alt_z(morsim_world *w) {
  char buf[512];
  int n = morsim_component_get_data(w, "robot.alt", buf, sizeof buf);
  ck_assert_int_gt(n, 0);
  /* cJSON does not read json.dumps' Infinity */
  if (strstr(buf, "\"z\": Infinity}")) return INFINITY;
  cJSON *j = cJSON_Parse(buf);
  ck_assert_ptr_nonnull(j);
  us_keys_exactly(j, "timestamp,z");
  double z = us_num(j, "z");
  cJSON_Delete(j);
  return z;
}

static double robot_z(morsim_world *w) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  return p.z;
}

START_TEST(test_height_of_the_sensor_above_the_ground) {
  /* at rest an ATRV's origin is 0.10 above the ground; its body (the
   * sensor is inside it) is not what the ray sees */
  morsim_world *w = alt_world("[0, 0, 0.1, 0, 0, 0]", 0, "[0, 0, 0, 0, 0, 0]", "", "", 30);
  ck_assert_double_eq_tol(alt_z(w), robot_z(w), 1e-9);
  ck_assert_double_eq_tol(alt_z(w), 0.10, 0.002);
  morsim_world_free(w);

  /* 0.3 m ahead, 0.5 m up: the robot at rest is level within 1e-5 rad */
  w = alt_world("[0, 0, 0.1, 0, 0, 0]", 0, "[0.3, 0, 0.5, 0, 0, 0]", "", "", 30);
  ck_assert_double_eq_tol(alt_z(w), robot_z(w) + 0.5, 1e-4);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_held_high_and_past_max_range) {
  morsim_world *w = alt_world("[2, 3, 20, 0, 0, 0]", 1, "[0, 0, 0, 0, 0, 0]", "", "", 1);
  double z = robot_z(w);
  ck_assert_double_eq_tol(z, 20.0, 0.01);
  ck_assert_double_eq_tol(alt_z(w), z, 1e-9);
  morsim_world_free(w);

  /* beyond MaxRange: Infinity, the token json.dumps writes */
  w = alt_world("[2, 3, 20, 0, 0, 0]", 1, "[0, 0, 0, 0, 0, 0]", "\"MaxRange\": 10.0", "", 1);
  ck_assert(isinf(alt_z(w)) && alt_z(w) > 0);
  char buf[512];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.alt", buf, sizeof buf), 0);
  ck_assert_msg(strstr(buf, "\"z\": Infinity") != NULL, "%s", buf);
  const char *a = us_req(w, "1 robot.alt get_local_data");
  ck_assert_msg(strstr(a, "\"z\": Infinity}") != NULL, "%s", a);
  /* MaxRange set at run time applies on the next reading */
  US_REQ_EQ(w, "2 robot.alt set_property [\"MaxRange\", 25.0]", "2 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_double_eq_tol(alt_z(w), robot_z(w), 1e-9);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_world_down_whatever_the_attitude) {
  /* the sensor pitched and rolled on its robot: still the vertical
   * distance to the ground */
  morsim_world *w = alt_world("[0, 0, 10, 0, 0, 0.7]", 1, "[0, 0, 0, 0.4, -0.6, 0]", "", "", 1);
  ck_assert_double_eq_tol(alt_z(w), robot_z(w), 1e-9);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_what_lies_below) {
  /* a 2 m tall box under a robot held at z = 5: 3 m to its top */
  const char *box = "{\"name\": \"box\", \"shape\": \"box\", \"size\": [4, 4, 2], "
                    "\"translate\": [0, 0, 1]}";
  morsim_world *w = alt_world("[0, 0, 5, 0, 0, 0]", 1, "[0, 0, 0, 0, 0, 0]", "", box, 1);
  ck_assert_double_eq_tol(alt_z(w), robot_z(w) - 2.0, 1e-9);
  ck_assert_double_eq_tol(alt_z(w), 3.0, 0.01);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_defaults) {
  morsim_world *w = alt_world("[0, 0, 0.1, 0, 0, 0]", 0, "[0, 0, 0, 0, 0, 0]", "", "", 1);
  cJSON *a = us_req_json(w, "1", "1 robot.alt get_properties");
  const cJSON *mr = cJSON_GetObjectItem(cJSON_GetObjectItem(a, "properties"), "MaxRange");
  ck_assert_double_eq(cJSON_GetArrayItem(mr, 0)->valuedouble, 30.0);
  ck_assert_str_eq(cJSON_GetArrayItem(mr, 2)->valuestring,
                   "Maximum distance to which ground is detected.If nothing is detected, "
                   "return +infinity");
  cJSON_Delete(a);
  morsim_world_free(w);
}
END_TEST

static Suite *alt_suite(void) {
  Suite *s = suite_create("radar_altimeter");
  TCase *tc = tcase_create("ray");
  tcase_add_test(tc, test_height_of_the_sensor_above_the_ground);
  tcase_add_test(tc, test_held_high_and_past_max_range);
  tcase_add_test(tc, test_world_down_whatever_the_attitude);
  tcase_add_test(tc, test_what_lies_below);
  tcase_add_test(tc, test_defaults);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(alt_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
