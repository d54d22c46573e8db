/* LaserScanner and its presets Sick, Hokuyo, SickLDMRS, Infrared (reference
 * §4.1; MORSE sensors/laserscanner.py and builder/sensors.py's
 * create_laser_arc): the number and order of the rays (index 0 the
 * rightmost, at -scan_window/2), hits in the sensor frame at the distance
 * the geometry gives, misses as [0.0, 0.0, 0.0] and laser_range, the
 * layers of a SickLDMRS with their vertical angles and even-layer offset,
 * the rssi level, the presets' defaults and the class `details` reports. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

#define DEG (M_PI / 180.0)

/* A 1 x 1 x 2 m static box whose near face is the plane x = 3, y from
 * -0.5 to 0.5, z from 0 to 2; and a 40 m wide one whose face is x = 3. */
#define BOX "{\"name\": \"box\", \"shape\": \"box\", \"size\": [1, 1, 2], \"translate\": [3.5, 0, 1]}"
#define WALL "{\"name\": \"wall\", \"shape\": \"box\", \"size\": [1, 40, 10], \"translate\": [3.5, 0, 5]}"

/* An ATRV `robot` at the origin facing +X, with a scanner `robot.laser`
 * of `type` 0.9 m above its origin (so 1.0 m above the ground), its
 * `props` (a JSON object's inside, may be empty), services on, in a scene
 * holding `objects` (a JSON list's inside). Started and stepped once (a
 * sensor's first tick always runs). */
static morsim_world *laser_world(const char *type, const char *props, const char *objects,
                                 const char *level) {
  morsim_world *w = us_world_new(1);
  char scene[4096];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
           "\"pose\": [0, 0, 0.1, 0, 0, 0], \"components\": [{\"name\": \"robot.laser\", "
           "\"type\": \"%s\", \"pose\": [0, 0, 0.9, 0, 0, 0], \"services\": true, %s%s%s"
           "\"properties\": {%s}}]}], \"objects\": [%s]}",
           type, level ? "\"level\": \"" : "", level ? level : "", level ? "\", " : "", props,
           objects);
  int rc = morsim_world_load_scene(w, scene, strlen(scene));
  ck_assert_msg(rc == 0, "load: %s (%s)", morsim_err_name(rc), morsim_world_errmsg(w));
  rc = morsim_world_start(w);
  ck_assert_msg(rc == 0, "start: %s (%s)", morsim_err_name(rc), morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  return w;
}

static char *record_text(morsim_world *w) {
  size_t cap = 1 << 20;
  char *buf = malloc(cap);
  ck_assert_ptr_nonnull(buf);
  int n = morsim_component_get_data(w, "robot.laser", buf, cap);
  ck_assert_msg(n > 0, "get_data: %s", morsim_err_name(n));
  return buf;
}

static cJSON *record(morsim_world *w) {
  char *t = record_text(w);
  cJSON *j = cJSON_Parse(t);
  free(t);
  ck_assert_ptr_nonnull(j);
  return j;
}

static const cJSON *list(const cJSON *rec, const char *key) {
  const cJSON *l = cJSON_GetObjectItemCaseSensitive(rec, key);
  ck_assert_msg(cJSON_IsArray(l), "%s is not a list", key);
  return l;
}

static double range_at(const cJSON *rec, int i) {
  const cJSON *v = cJSON_GetArrayItem(list(rec, "range_list"), i);
  ck_assert_ptr_nonnull(v);
  return v->valuedouble;
}

static void point_at(const cJSON *rec, int i, double p[3]) {
  const cJSON *v = cJSON_GetArrayItem(list(rec, "point_list"), i);
  ck_assert_msg(cJSON_IsArray(v) && cJSON_GetArraySize(v) == 3, "point %d is not [x, y, z]", i);
  for (int k = 0; k < 3; k++) p[k] = cJSON_GetArrayItem(v, k)->valuedouble;
}

static void assert_miss(const cJSON *rec, int i, double laser_range) {
  double p[3];
  point_at(rec, i, p);
  ck_assert_msg(p[0] == 0.0 && p[1] == 0.0 && p[2] == 0.0, "ray %d: point [%g, %g, %g], a miss "
                "expected", i, p[0], p[1], p[2]);
  ck_assert_double_eq(range_at(rec, i), laser_range);
}

/* Ray i hit the plane x = `x` (sensor frame) along (cos a, sin a, sin v),
 * within 1e-4 m: the robot settling on the ground tilts the sensor by a
 * few microradians. */
static void assert_on_plane(const cJSON *rec, int i, double x, double a_deg, double v_deg) {
  double a = a_deg * DEG, v = v_deg * DEG, p[3];
  point_at(rec, i, p);
  double want[3] = {x, x * tan(a), x * sin(v) / cos(a)};
  for (int k = 0; k < 3; k++)
    ck_assert_msg(fabs(p[k] - want[k]) < 1e-4, "ray %d (a %g, v %g): point [%.9f, %.9f, %.9f], "
                  "expected [%.9f, %.9f, %.9f]", i, a_deg, v_deg, p[0], p[1], p[2], want[0],
                  want[1], want[2]);
  double d = sqrt(want[0] * want[0] + want[1] * want[1] + want[2] * want[2]);
  ck_assert_double_eq_tol(range_at(rec, i), d, 1e-4);
}

static int nrays(const cJSON *rec) {
  int n = cJSON_GetArraySize(list(rec, "range_list"));
  ck_assert_int_eq(cJSON_GetArraySize(list(rec, "point_list")), n);
  return n;
}

START_TEST(test_sick_box_ahead_at_index_90) {
  morsim_world *w = laser_world("Sick", "", BOX, NULL);
  cJSON *rec = record(w);
  us_keys_exactly(rec, "timestamp,point_list,range_list");
  ck_assert_int_eq(nrays(rec), 181);
  /* straight ahead: the box's face 3 m away, on the sensor's axis */
  assert_on_plane(rec, 90, 3.0, 0.0, 0.0);
  ck_assert_double_eq_tol(range_at(rec, 90), 3.0, 1e-4);
  /* index 85 is 5 degrees to the right (-y), 95 5 degrees to the left */
  assert_on_plane(rec, 85, 3.0, -5.0, 0.0);
  assert_on_plane(rec, 95, 3.0, 5.0, 0.0);
  double p[3];
  point_at(rec, 85, p);
  ck_assert_double_lt(p[1], 0.0);
  /* the box is 1 m wide: |3 tan a| <= 0.5 up to 9.46 degrees */
  for (int i = 81; i <= 99; i++) assert_on_plane(rec, i, 3.0, i - 90.0, 0.0);
  for (int i = 0; i <= 80; i++) assert_miss(rec, i, 30.0);
  for (int i = 100; i <= 180; i++) assert_miss(rec, i, 30.0);
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_miss_text_is_morse_s) {
  morsim_world *w = laser_world("Sick", "", BOX, NULL);
  char *t = record_text(w);
  /* a miss: [0.0, 0.0, 0.0] and laser_range as a float */
  ck_assert_msg(strstr(t, "\"point_list\": [[0.0, 0.0, 0.0], ") != NULL, "%.200s", t);
  ck_assert_msg(strstr(t, "\"range_list\": [30.0, 30.0, ") != NULL, "%.200s", t);
  free(t);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_rightmost_first_on_a_turned_robot) {
  /* a wall on the robot's right only (-y): the first rays see it, the last
   * do not; the robot turned round sees it in the last
   * ones (the points stay in the sensor frame) */
  const char *right = "{\"name\": \"w\", \"shape\": \"box\", \"size\": [40, 1, 4], "
                      "\"translate\": [0, -2.5, 2]}";
  morsim_world *w = laser_world("Sick", "", right, NULL);
  cJSON *rec = record(w);
  double p[3];
  point_at(rec, 0, p); /* -90 degrees: straight at the wall, 2 m to the right */
  ck_assert_double_eq_tol(p[0], 0.0, 1e-4);
  ck_assert_double_eq_tol(p[1], -2.0, 1e-4);
  ck_assert_double_eq_tol(range_at(rec, 0), 2.0, 1e-4);
  assert_miss(rec, 180, 30.0);
  cJSON_Delete(rec);
  morsim_world_free(w);

  w = laser_world("Sick", "", right, NULL);
  US_REQ_EQ(w, "1 simulation set_object_position [\"robot\", [0, 0, 0.1], [0, 0, 3.141592653589793]]",
            "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 7), 0); /* 10 Hz in a 60 Hz world: the next scan */
  rec = record(w);
  point_at(rec, 180, p); /* +90 degrees, towards world -y once turned round */
  ck_assert_double_eq_tol(p[0], 0.0, 1e-3);
  ck_assert_double_eq_tol(p[1], 2.0, 1e-3);
  assert_miss(rec, 0, 30.0);
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_own_robot_is_not_seen) {
  /* mounted inside its ATRV (0.3 m above the origin), the rays still go
   * through the robot's body to the box */
  morsim_world *w = us_world_new(1);
  const char *scene =
      "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", \"pose\": "
      "[0, 0, 0.1, 0, 0, 0], \"components\": [{\"name\": \"robot.laser\", \"type\": \"Sick\", "
      "\"pose\": [0, 0, 0.3, 0, 0, 0]}]}], \"objects\": [" BOX "]}";
  ck_assert_int_eq(morsim_world_load_scene(w, scene, strlen(scene)), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *rec = record(w);
  assert_on_plane(rec, 90, 3.0, 0.0, 0.0);
  assert_miss(rec, 0, 30.0);
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_laser_range_limits_and_applies_at_once) {
  morsim_world *w = laser_world("Sick", "\"laser_range\": 2.5", BOX, NULL);
  cJSON *rec = record(w);
  assert_miss(rec, 90, 2.5); /* the box is 3 m away */
  cJSON_Delete(rec);
  US_REQ_EQ(w, "1 robot.laser set_property [\"laser_range\", 10.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 6), 0);
  rec = record(w);
  assert_on_plane(rec, 90, 3.0, 0.0, 0.0);
  assert_miss(rec, 0, 10.0);
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_ray_counts_of_the_presets) {
  static const struct {
    const char *type;
    int rays;
  } presets[] = {{"LaserScanner", 181}, {"Sick", 181}, {"Hokuyo", 1081},
                 {"SickLDMRS", 4 * 401}, {"Infrared", 21}};
  for (size_t i = 0; i < sizeof presets / sizeof presets[0]; i++) {
    morsim_world *w = laser_world(presets[i].type, "", WALL, NULL);
    cJSON *rec = record(w);
    ck_assert_msg(nrays(rec) == presets[i].rays, "%s: %d rays, expected %d", presets[i].type,
                  nrays(rec), presets[i].rays);
    cJSON_Delete(rec);
    morsim_world_free(w);
  }
}
END_TEST

START_TEST(test_hokuyo_geometry) {
  /* 270 degrees at 0.25: index 0 at -135, index 540 straight ahead */
  morsim_world *w = laser_world("Hokuyo", "", WALL, NULL);
  cJSON *rec = record(w);
  assert_on_plane(rec, 540, 3.0, 0.0, 0.0);
  assert_on_plane(rec, 540 - 100, 3.0, -25.0, 0.0);
  assert_on_plane(rec, 540 + 4, 3.0, 1.0, 0.0);
  assert_miss(rec, 0, 30.0); /* -135 degrees: behind, nothing there */
  assert_miss(rec, 1080, 30.0);
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_sick_ldmrs_layers) {
  /* 4 layers of 401 rays (100 degrees at 0.25); vertical angles 1.2, 0.4,
   * -0.4, -1.2 degrees; layers 0 and 2 shifted by 0.125 degrees */
  morsim_world *w = laser_world("SickLDMRS", "", WALL, NULL);
  cJSON *rec = record(w);
  ck_assert_int_eq(nrays(rec), 1604);
  static const double v[4] = {1.2, 0.4, -0.4, -1.2};
  for (int layer = 0; layer < 4; layer++) {
    double shift = layer % 2 == 0 ? 0.125 : 0.0;
    int base = layer * 401;
    assert_on_plane(rec, base, 3.0, -50.0 + shift, v[layer]);
    assert_on_plane(rec, base + 200, 3.0, 0.0 + shift, v[layer]);
    assert_on_plane(rec, base + 400, 3.0, 50.0 + shift, v[layer]);
  }
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_layers_shape_the_arc_only_when_all_three_are_given) {
  /* create_laser_arc reads layers, layer_separation and layer_offset
   * together: one missing, the arc is one flat layer without offset */
  morsim_world *w = laser_world("LaserScanner", "\"layers\": 3", WALL, NULL);
  cJSON *rec = record(w);
  ck_assert_int_eq(nrays(rec), 181);
  assert_on_plane(rec, 90, 3.0, 0.0, 0.0);
  cJSON_Delete(rec);
  morsim_world_free(w);

  w = laser_world("LaserScanner",
                  "\"layers\": 3, \"layer_separation\": 2.0, \"layer_offset\": 0.5, "
                  "\"scan_window\": 90, \"resolution\": 5",
                  WALL, NULL);
  rec = record(w);
  ck_assert_int_eq(nrays(rec), 3 * 19);
  /* layer 0: v = 2, shifted; layer 1: v = 0; layer 2: v = -2, shifted */
  assert_on_plane(rec, 0, 3.0, -45.0 + 0.5, 2.0);
  assert_on_plane(rec, 19 + 9, 3.0, 0.0, 0.0);
  assert_on_plane(rec, 38 + 18, 3.0, 45.0 + 0.5, -2.0);
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_resolution_accumulates_as_morse_s_loop) {
  /* 10 degrees at 0.1: 0.1 added 100 times from -5.0 overshoots 5.0 by
   * rounding, so MORSE's while loop made 100 rays, not 101 */
  double a = -5.0;
  int n = 0;
  while (a <= 5.0) {
    n++;
    a = a + 0.1;
  }
  morsim_world *w =
      laser_world("LaserScanner", "\"scan_window\": 10.0, \"resolution\": 0.1", WALL, NULL);
  cJSON *rec = record(w);
  ck_assert_int_eq(nrays(rec), n);
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_too_many_rays_fail_the_start) {
  morsim_world *w = us_world_new(1);
  const char *scene =
      "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
      "\"components\": [{\"name\": \"robot.laser\", \"type\": \"Sick\", \"properties\": "
      "{\"scan_window\": 360.0, \"resolution\": 0.01}}]}]}";
  ck_assert_int_eq(morsim_world_load_scene(w, scene, strlen(scene)), 0);
  ck_assert_int_eq(morsim_world_start(w), MORSIM_ERANGE);
  ck_assert_msg(strstr(morsim_world_errmsg(w), "robot.laser") != NULL, "%s",
                morsim_world_errmsg(w));
  morsim_world_free(w);
}
END_TEST

START_TEST(test_rssi_level) {
  morsim_world *w = laser_world("Sick", "", BOX, "rssi");
  char *t = record_text(w);
  cJSON *rec = cJSON_Parse(t);
  us_keys_exactly(rec, "timestamp,point_list,range_list,remission_list");
  const cJSON *rem = list(rec, "remission_list");
  ck_assert_int_eq(cJSON_GetArraySize(rem), 181);
  ck_assert_double_eq(cJSON_GetArrayItem(rem, 90)->valuedouble, 0.5);
  ck_assert_double_eq(cJSON_GetArrayItem(rem, 0)->valuedouble, 0.0);
  /* a miss is MORSE's int 0, a hit a float */
  ck_assert_msg(strstr(t, "\"remission_list\": [0, 0, ") != NULL, "%s", strstr(t, "remission"));
  ck_assert_msg(strstr(t, "0, 0.5, 0.5, ") != NULL, "%s", strstr(t, "remission"));
  cJSON_Delete(rec);
  free(t);
  /* details reports the class MORSE instantiated */
  cJSON *d = us_req_json(w, "1", "1 simulation details");
  const cJSON *c = cJSON_GetObjectItem(
      cJSON_GetObjectItem(cJSON_GetArrayItem(cJSON_GetObjectItem(d, "robots"), 0), "components"),
      "robot.laser");
  ck_assert_str_eq(cJSON_GetObjectItem(c, "type")->valuestring, "RSSILaserScanner");
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_presets_are_laser_scanners_in_details) {
  static const char *const types[] = {"LaserScanner", "Sick", "Hokuyo", "SickLDMRS", "Infrared"};
  for (size_t i = 0; i < sizeof types / sizeof types[0]; i++) {
    morsim_world *w = laser_world(types[i], "", "", NULL);
    cJSON *d = us_req_json(w, "1", "1 simulation details");
    const cJSON *c = cJSON_GetObjectItem(
        cJSON_GetObjectItem(cJSON_GetArrayItem(cJSON_GetObjectItem(d, "robots"), 0),
                            "components"),
        "robot.laser");
    ck_assert_str_eq(cJSON_GetObjectItem(c, "type")->valuestring, "LaserScanner");
    cJSON_Delete(d);
    morsim_world_free(w);
  }
}
END_TEST

/* A property's value from get_properties. */
static double prop_num(morsim_world *w, const char *name) {
  cJSON *a = us_req_json(w, "1", "1 robot.laser get_properties");
  const cJSON *v = cJSON_GetArrayItem(
      cJSON_GetObjectItem(cJSON_GetObjectItem(a, "properties"), name), 0);
  ck_assert_msg(v != NULL, "no property %s", name);
  double d = cJSON_IsBool(v) ? cJSON_IsTrue(v) : v->valuedouble;
  cJSON_Delete(a);
  return d;
}

START_TEST(test_preset_defaults_and_frequencies) {
  static const struct {
    const char *type;
    double range, res, window, visible, layers, hz;
  } p[] = {{"LaserScanner", 30, 1, 180, 0, 1, 60}, {"Sick", 30, 1, 180, 0, 1, 10},
           {"Hokuyo", 30, 0.25, 270, 0, 1, 10},    {"SickLDMRS", 30, 0.25, 100, 0, 4, 4},
           {"Infrared", 2, 1, 20, 1, 1, 10}};
  for (size_t i = 0; i < sizeof p / sizeof p[0]; i++) {
    morsim_world *w = laser_world(p[i].type, "", "", NULL);
    ck_assert_double_eq(prop_num(w, "laser_range"), p[i].range);
    ck_assert_double_eq(prop_num(w, "resolution"), p[i].res);
    ck_assert_double_eq(prop_num(w, "scan_window"), p[i].window);
    ck_assert_double_eq(prop_num(w, "Visible_arc"), p[i].visible);
    ck_assert_double_eq(prop_num(w, "layers"), p[i].layers);
    ck_assert_double_eq(prop_num(w, "layer_separation"), 0.8);
    ck_assert_double_eq(prop_num(w, "layer_offset"), 0.125);
    morsim_world_free(w);
    char buf[1 << 16];
    int index = -1;
    for (int k = 0; k < morsim_type_count(); k++)
      if (strcmp(morsim_type_name(k), p[i].type) == 0) index = k;
    ck_assert_int_ge(index, 0);
    int n = morsim_type_describe(index, buf, sizeof buf);
    ck_assert_int_gt(n, 0);
    cJSON *d = cJSON_Parse(buf);
    ck_assert_ptr_nonnull(d);
    ck_assert_double_eq(cJSON_GetObjectItem(d, "frequency")->valuedouble, p[i].hz);
    ck_assert_str_eq(cJSON_GetObjectItem(d, "morse_class")->valuestring, "LaserScanner");
    cJSON_Delete(d);
  }
}
END_TEST

START_TEST(test_scans_at_its_frequency) {
  /* a Sick at 10 Hz in a 60 Hz world: a new scan every sixth tick */
  morsim_world *w = laser_world("Sick", "", BOX, NULL);
  cJSON *rec = record(w);
  double t0 = us_num(rec, "timestamp");
  cJSON_Delete(rec);
  ck_assert_int_eq(morsim_world_step(w, 5), 0);
  rec = record(w);
  ck_assert_double_eq(us_num(rec, "timestamp"), t0);
  cJSON_Delete(rec);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  rec = record(w);
  ck_assert_double_eq_tol(us_num(rec, "timestamp") - t0, 0.1, 1e-9);
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

static Suite *laser_suite(void) {
  Suite *s = suite_create("laser_scanner");
  TCase *tc = tcase_create("scan");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_sick_box_ahead_at_index_90);
  tcase_add_test(tc, test_miss_text_is_morse_s);
  tcase_add_test(tc, test_rightmost_first_on_a_turned_robot);
  tcase_add_test(tc, test_own_robot_is_not_seen);
  tcase_add_test(tc, test_laser_range_limits_and_applies_at_once);
  tcase_add_test(tc, test_ray_counts_of_the_presets);
  tcase_add_test(tc, test_hokuyo_geometry);
  tcase_add_test(tc, test_sick_ldmrs_layers);
  tcase_add_test(tc, test_layers_shape_the_arc_only_when_all_three_are_given);
  tcase_add_test(tc, test_resolution_accumulates_as_morse_s_loop);
  tcase_add_test(tc, test_too_many_rays_fail_the_start);
  tcase_add_test(tc, test_rssi_level);
  tcase_add_test(tc, test_presets_are_laser_scanners_in_details);
  tcase_add_test(tc, test_preset_defaults_and_frequencies);
  tcase_add_test(tc, test_scans_at_its_frequency);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(laser_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
