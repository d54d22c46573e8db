/* SemanticCamera (MORSE sensors/semantic_camera.py): which tagged objects
 * it sees by Blender's frustum (a 32 mm sensor, cam_focal 35: tan of half
 * the horizontal field 16/35, the vertical one in proportion to the
 * image) and by the occlusion ray, and the poses it reports, world and
 * relative (x right, y down, z forward). The camera is at (0, 0, 1) on a
 * robot at the origin facing +X, at MORSE's pre-rotation (pi/2, pi, pi/2). */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

#define PRE "[1.5707963267948966, 3.141592653589793, 1.5707963267948966]"

/* A small tagged box named `name` at (x, y, z). */
static void tagged(char *out, size_t n, const char *name, double x, double y, double z,
                   const char *props) {
  snprintf(out, n,
           "{\"name\": \"%s\", \"shape\": \"box\", \"size\": [0.02, 0.02, 0.02], \"translate\": "
           "[%.17g, %.17g, %.17g], \"properties\": {%s}}",
           name, x, y, z, props ? props : "\"Object\": true");
}

static morsim_world *camera_world(const char *cam_props, const char *objects) {
  morsim_world *w = us_world_new(1);
  static char scene[1 << 14];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
           "\"pose\": [0, 0, 0.1, 0, 0, 0], \"components\": [{\"name\": \"robot.cam\", "
           "\"type\": \"SemanticCamera\", \"translate\": [0, 0, 0.9], \"rotate\": " PRE ", "
           "\"services\": true, \"properties\": {%s}}]}], \"objects\": [%s]}",
           cam_props, objects);
  int rc = morsim_world_load_scene(w, scene, strlen(scene));
  ck_assert_msg(rc == 0, "load: %s (%s)", morsim_err_name(rc), morsim_world_errmsg(w));
  rc = morsim_world_start(w);
  ck_assert_msg(rc == 0, "start: %s (%s)", morsim_err_name(rc), morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  return w;
}

static cJSON *visible(morsim_world *w) {
  static char buf[1 << 16];
  int n = morsim_component_get_data(w, "robot.cam", buf, sizeof buf);
  ck_assert_int_gt(n, 0);
  cJSON *rec = cJSON_ParseWithLength(buf, (size_t)n);
  ck_assert_ptr_nonnull(rec);
  us_keys_exactly(rec, "timestamp,visible_objects");
  cJSON *v = cJSON_DetachItemFromObject(rec, "visible_objects");
  cJSON_Delete(rec);
  return v;
}

/* The names seen, comma-separated. */
static void assert_seen(morsim_world *w, const char *names) {
  cJSON *v = visible(w);
  char got[512] = "";
  const cJSON *o;
  cJSON_ArrayForEach(o, v) {
    if (got[0]) strcat(got, ",");
    strcat(got, cJSON_GetObjectItem(o, "name")->valuestring);
  }
  ck_assert_str_eq(got, names);
  cJSON_Delete(v);
}

#define HALF_TAN (16.0 / 35.0)

START_TEST(test_horizontal_field_of_view_edge) {
  /* 10 m ahead, 0.2 degrees inside and outside the edge on each side */
  double in = 10 * tan(atan(HALF_TAN) - 0.2 * M_PI / 180),
         out = 10 * tan(atan(HALF_TAN) + 0.2 * M_PI / 180);
  char o[4][256], all[1200];
  tagged(o[0], 256, "right_in", 10, -in, 1, NULL);
  tagged(o[1], 256, "right_out", 10, -out, 1, NULL);
  tagged(o[2], 256, "left_in", 10, in, 1, NULL);
  tagged(o[3], 256, "left_out", 10, out, 1, NULL);
  snprintf(all, sizeof all, "%s, %s, %s, %s", o[0], o[1], o[2], o[3]);
  morsim_world *w = camera_world("", all);
  assert_seen(w, "right_in,left_in");
  morsim_world_free(w);
  /* cam_focal 25 widens it: all four */
  w = camera_world("\"cam_focal\": 25.0", all);
  assert_seen(w, "right_in,right_out,left_in,left_out");
  morsim_world_free(w);
  /* cam_fov supersedes the focal length: 30 degrees sees none of them */
  w = camera_world("\"cam_focal\": 25.0, \"cam_fov\": 30.0", all);
  assert_seen(w, "");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_vertical_field_follows_the_image_shape) {
  /* 512 x 256: vertically tan = 16/35 / 2; 10 m ahead, 1 m above the camera
   * is inside (tan 0.1 < 0.2286), 3 m above (0.3) only for a square image */
  char o[2][256], all[600];
  tagged(o[0], 256, "low", 10, 0, 2, NULL);
  tagged(o[1], 256, "high", 10, 0, 4, NULL);
  snprintf(all, sizeof all, "%s, %s", o[0], o[1]);
  morsim_world *w = camera_world("\"cam_width\": 512, \"cam_height\": 256", all);
  assert_seen(w, "low");
  morsim_world_free(w);
  w = camera_world("", all);
  assert_seen(w, "low,high");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_clipping_and_behind) {
  char o[4][256], all[1200];
  tagged(o[0], 256, "too_near", 0.05, 0.02, 1, NULL); /* off the others' rays */
  tagged(o[1], 256, "near", 0.5, -0.2, 1, NULL); /* off the first one's line */
  tagged(o[2], 256, "far", 150, -5, 1, NULL);
  tagged(o[3], 256, "behind", -5, 0, 1, NULL);
  snprintf(all, sizeof all, "%s, %s, %s, %s", o[0], o[1], o[2], o[3]);
  morsim_world *w = camera_world("", all);
  assert_seen(w, "near"); /* cam_near 0.1, cam_far 100 */
  morsim_world_free(w);
  w = camera_world("\"cam_far\": 200.0, \"cam_near\": 0.01", all);
  assert_seen(w, "too_near,near,far");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_a_box_partly_in_view_is_seen) {
  /* a 4 m wide box centred 4 m outside the left edge at 10 m: its near
   * right corner is inside */
  char all[256];
  double edge = 10 * HALF_TAN;
  snprintf(all, sizeof all,
           "{\"name\": \"wide\", \"shape\": \"box\", \"size\": [0.2, 4, 0.2], \"translate\": "
           "[10, %.17g, 1], \"properties\": {\"Object\": 1}}",
           edge + 1.9);
  morsim_world *w = camera_world("\"noocclusion\": true", all);
  assert_seen(w, "wide");
  morsim_world_free(w);
  /* with the occlusion test too: its centre is outside the field of view,
   * but nothing lies before it, so the ray to it hits it first */
  w = camera_world("", all);
  assert_seen(w, "wide");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_occlusion_and_tags) {
  char o[5][256], all[1500];
  tagged(o[0], 256, "behind_wall", 6, 0, 1, NULL);
  snprintf(o[1], 256,
           "{\"name\": \"wall\", \"shape\": \"box\", \"size\": [0.1, 1, 3], \"translate\": [3, 0, "
           "1.5], \"properties\": {}}");
  tagged(o[2], 256, "typed", 6, 1.5, 1, "\"Type\": \"Object\", \"Label\": 7");
  tagged(o[3], 256, "false_tag", 6, -1.5, 1, "\"Object\": false");
  tagged(o[4], 256, "labelled", 6, -2.0, 1,
         "\"Object\": \"yes\", \"Label\": \"L\", \"Description\": \"D\", \"Type\": \"T\"");
  snprintf(all, sizeof all, "%s, %s, %s, %s, %s", o[0], o[1], o[2], o[3], o[4]);
  morsim_world *w = camera_world("", all);
  /* a Label that is not a string: the name */
  assert_seen(w, "typed,L");
  cJSON *v = visible(w);
  const cJSON *l = cJSON_GetArrayItem(v, 1);
  ck_assert_str_eq(cJSON_GetObjectItem(l, "name")->valuestring, "L");
  ck_assert_str_eq(cJSON_GetObjectItem(l, "description")->valuestring, "D");
  ck_assert_str_eq(cJSON_GetObjectItem(l, "type")->valuestring, "T");
  ck_assert_str_eq(cJSON_GetObjectItem(cJSON_GetArrayItem(v, 0), "type")->valuestring, "Object");
  cJSON_Delete(v);
  ck_assert_str_eq(us_req(w, "1 robot.cam set_property [\"noocclusion\", true]"), "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 3), 0);
  assert_seen(w, "behind_wall,typed,L");
  morsim_world_free(w);
  /* tag "T": Type == T or a truthy property T */
  w = camera_world("\"tag\": \"T\"", all);
  assert_seen(w, "L");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_world_and_relative_poses) {
  char all[512];
  snprintf(all, sizeof all,
           "{\"name\": \"box\", \"shape\": \"box\", \"size\": [0.2, 0.2, 0.2], \"pose\": [5, -1, "
           "1.5, 0, 0, 0.5], \"properties\": {\"Object\": true}}");
  morsim_world *w = camera_world("", all);
  cJSON *v = visible(w);
  const cJSON *o = cJSON_GetArrayItem(v, 0);
  const cJSON *p = cJSON_GetObjectItem(o, "position"), *q = cJSON_GetObjectItem(o, "orientation");
  ck_assert_double_eq_tol(cJSON_GetArrayItem(p, 0)->valuedouble, 5, 1e-9);
  ck_assert_double_eq_tol(cJSON_GetArrayItem(p, 1)->valuedouble, -1, 1e-9);
  ck_assert_double_eq_tol(cJSON_GetArrayItem(p, 2)->valuedouble, 1.5, 1e-9);
  /* yaw 0.5 about z: (0, 0, sin 0.25, cos 0.25) */
  ck_assert_double_eq_tol(cJSON_GetObjectItem(q, "z")->valuedouble, sin(0.25), 1e-9);
  ck_assert_double_eq_tol(cJSON_GetObjectItem(q, "w")->valuedouble, cos(0.25), 1e-9);
  cJSON_Delete(v);
  /* relative: 1 m right (x), 0.5 m up (y = -0.5), 5 m ahead (z), within the
   * 1e-4 the robot settles by */
  ck_assert_str_eq(us_req(w, "1 robot.cam set_property [\"relative\", true]"), "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 3), 0);
  v = visible(w);
  o = cJSON_GetArrayItem(v, 0);
  p = cJSON_GetObjectItem(o, "position");
  ck_assert_double_eq_tol(cJSON_GetArrayItem(p, 0)->valuedouble, 1.0, 1e-3);
  ck_assert_double_eq_tol(cJSON_GetArrayItem(p, 1)->valuedouble, -0.5, 1e-3);
  ck_assert_double_eq_tol(cJSON_GetArrayItem(p, 2)->valuedouble, 5.0, 1e-3);
  q = cJSON_GetObjectItem(o, "orientation");
  ck_assert(cJSON_GetObjectItem(q, "w")->valuedouble >= 0);
  cJSON_Delete(v);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_tagged_robots_are_tracked_but_not_its_own) {
  morsim_world *w = us_world_new(1);
  const char *scene =
      "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
      "\"pose\": [0, 0, 0.1, 0, 0, 0], \"properties\": {\"Object\": true}, \"components\": "
      "[{\"name\": \"robot.cam\", \"type\": \"SemanticCamera\", \"services\": true, \"translate\": [0, 0, 0.9], "
      "\"rotate\": " PRE "}]}, {\"name\": \"target\", \"type\": \"ATRV\", \"pose\": [6, 1, "
      "0.1, 0, 0, 0], \"properties\": {\"Object\": true, \"Label\": \"the target\"}}, "
      "{\"name\": \"hidden\", \"type\": \"ATRV\", \"pose\": [6, -1.5, 0.1, 0, 0, 0], "
      "\"properties\": {\"Type\": \"Object\"}}, {\"name\": \"plain\", \"type\": "
      "\"ATRV\", \"pose\": [8, 0, 0.1, 0, 0, 0]}], \"objects\": [{\"name\": \"wall\", "
      "\"shape\": \"box\", \"size\": [0.1, 1, 3], \"translate\": [3, -0.75, 1.5]}]}";
  ck_assert_int_eq(morsim_world_load_scene(w, scene, strlen(scene)), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  assert_seen(w, "the target");
  cJSON *v = visible(w);
  const cJSON *p = cJSON_GetObjectItem(cJSON_GetArrayItem(v, 0), "position");
  ck_assert_double_eq_tol(cJSON_GetArrayItem(p, 0)->valuedouble, 6.0, 1e-3);
  ck_assert_double_eq_tol(cJSON_GetArrayItem(p, 1)->valuedouble, 1.0, 1e-3);
  cJSON_Delete(v);
  ck_assert_str_eq(us_req(w, "1 robot.cam set_property [\"noocclusion\", true]"), "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 3), 0);
  assert_seen(w, "the target,hidden");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_properties_and_frequency) {
  morsim_world *w = camera_world("", "");
  cJSON *a = us_req_json(w, "1", "1 robot.cam get_properties");
  const cJSON *props = cJSON_GetObjectItem(a, "properties");
  static const char *const names[] = {"cam_width", "cam_height", "cam_focal", "cam_fov",
                                      "cam_near", "cam_far", "Vertical_Flip", "retrieve_depth",
                                      "retrieve_zbuffer", "relative", "noocclusion", "tag"};
  int i = 0;
  const cJSON *p;
  cJSON_ArrayForEach(p, props) {
    ck_assert_int_lt(i, 12);
    ck_assert_str_eq(p->string, names[i]);
    i++;
  }
  ck_assert_int_eq(i, 12);
  ck_assert_double_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(props, "cam_focal"), 0)->valuedouble,
                      35.0);
  ck_assert_double_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(props, "cam_width"), 0)->valuedouble,
                      256);
  ck_assert_str_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(props, "tag"), 0)->valuestring,
                   "Object");
  cJSON_Delete(a);
  /* 20 Hz in a 60 Hz world: a new reading every third tick */
  char b1[256], b2[256];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.cam", b1, sizeof b1), 0);
  ck_assert_int_eq(morsim_world_step(w, 3), 0);
  ck_assert_int_gt(morsim_component_get_data(w, "robot.cam", b2, sizeof b2), 0);
  cJSON *r1 = cJSON_Parse(b1), *r2 = cJSON_Parse(b2);
  ck_assert_double_eq_tol(us_num(r2, "timestamp") - us_num(r1, "timestamp"), 0.05, 1e-9);
  cJSON_Delete(r1);
  cJSON_Delete(r2);
  morsim_world_free(w);
}
END_TEST

int main(void) {
  Suite *s = suite_create("semantic_camera");
  TCase *tc = tcase_create("camera");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_horizontal_field_of_view_edge);
  tcase_add_test(tc, test_vertical_field_follows_the_image_shape);
  tcase_add_test(tc, test_clipping_and_behind);
  tcase_add_test(tc, test_a_box_partly_in_view_is_seen);
  tcase_add_test(tc, test_occlusion_and_tags);
  tcase_add_test(tc, test_world_and_relative_poses);
  tcase_add_test(tc, test_tagged_robots_are_tracked_but_not_its_own);
  tcase_add_test(tc, test_properties_and_frequency);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
