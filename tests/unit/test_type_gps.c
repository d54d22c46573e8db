/* GPS (reference §4.1, MORSE's sensors/gps.py): the records of the levels
 * simple, raw and extended in MORSE's order and the classes `details`
 * reports for them (GPS, RawGPS, ExtendedGPS); raw's WGS-84 position of an
 * ATRV at (10, 8) with MORSE's test origin (altitude 135.1), its east,
 * north, up velocity ([0, 0, 0] first); extended's date and time of the
 * simulated clock and heading (Infinity at rest, the yaw against north
 * while moving); the default origin when the scene has none. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

/* An ATRV `robot` at (10, 8) yawed `yaw`, with a MotionVW and GPS sensors
 * robot.gps (simple), robot.raw and robot.ext, services on; environment
 * properties `props` (a JSON object text, or NULL for none). */
/* Every log line, one after the other. */
static char logged[8192];
static void keep_log(void *ud, int level, const char *msg) {
  (void)ud;
  (void)level;
  size_t n = strlen(logged);
  snprintf(logged + n, sizeof logged - n, "%s\n", msg);
}

static morsim_world *gps_world(const char *props, double yaw, int keep) {
  morsim_world *w = us_world_new(1);
  logged[0] = '\0';
  if (keep) ck_assert_int_eq(morsim_world_set_log_callback(w, keep_log, NULL), 0);
  char scene[2048];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"environment\": {\"name\": \"empty\"%s%s},"
           " \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", \"translate\": [10, 8, 0],"
           " \"rotate\": [0, 0, %.17g], \"components\": ["
           "{\"name\": \"robot.motion\", \"type\": \"MotionVW\", \"services\": true},"
           "{\"name\": \"robot.gps\", \"type\": \"GPS\", \"services\": true},"
           "{\"name\": \"robot.raw\", \"type\": \"GPS\", \"level\": \"raw\", \"services\": true},"
           "{\"name\": \"robot.ext\", \"type\": \"GPS\", \"level\": \"extended\","
           " \"services\": true}]}]}",
           props ? ", \"properties\": " : "", props ? props : "", yaw);
  ck_assert_msg(morsim_world_load_scene(w, scene, strlen(scene)) == 0, "%s",
                morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

#define MORSE_ORIGIN "{\"longitude\": 43.6, \"latitude\": 1.4333, \"altitude\": 135.0}"

static cJSON *data(morsim_world *w, const char *name) {
  char line[128];
  snprintf(line, sizeof line, "d %s get_local_data", name);
  return us_req_json(w, "d", line);
}

START_TEST(test_levels_records_and_classes) {
  morsim_world *w = gps_world(MORSE_ORIGIN, 0, 0);
  /* before the first reading MORSE's date and time are the integer 0 */
  cJSON *d = data(w, "robot.ext");
  ck_assert(cJSON_IsNumber(cJSON_GetObjectItem(d, "date")));
  ck_assert(cJSON_IsNumber(cJSON_GetObjectItem(d, "time")));
  cJSON_Delete(d);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  const char *a = us_req(w, "1 robot.ext get_local_data");
  const char *keys[] = {"\"timestamp\": ", "\"longitude\": ", "\"latitude\": ",
                        "\"altitude\": ",  "\"velocity\": ",  "\"date\": ",
                        "\"time\": ",      "\"heading\": "};
  const char *at = a;
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
    const char *k = strstr(at, keys[i]);
    ck_assert_msg(k != NULL, "%s missing or out of order in %s", keys[i], a);
    at = k + strlen(keys[i]);
  }
  d = data(w, "robot.gps");
  us_keys_exactly(d, "timestamp,x,y,z");
  cJSON_Delete(d);
  d = data(w, "robot.raw");
  us_keys_exactly(d, "timestamp,longitude,latitude,altitude,velocity");
  cJSON_Delete(d);
  d = data(w, "robot.ext");
  us_keys_exactly(d, "timestamp,longitude,latitude,altitude,velocity,date,time,heading");
  cJSON_Delete(d);
  cJSON *det = us_req_json(w, "1", "1 simulation details");
  const char *text = cJSON_PrintUnformatted(det);
  ck_assert_ptr_nonnull(strstr(text, "\"RawGPS\""));
  ck_assert_ptr_nonnull(strstr(text, "\"ExtendedGPS\""));
  ck_assert_ptr_nonnull(strstr(text, "\"GPS\""));
  cJSON_free((void *)text);
  cJSON_Delete(det);
  morsim_world_free(w);
}
END_TEST

/* MORSE's testing/base/gps_testing.py: simple (10, 8, 0.1); raw latitude
 * 1.4333 and longitude 43.6 within 1e-4 degrees, altitude 135.1 within
 * 0.01; and exactly what `CartConvert -r -l 1.43330001831 43.5999984741
 * 135` gives for the local point (10, 8, z) (MORSE's single-precision
 * origin, components/geo.h). */
START_TEST(test_raw_position_of_morse_test) {
  morsim_world *w = gps_world(MORSE_ORIGIN, 0, 0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  cJSON *s = data(w, "robot.gps"), *r = data(w, "robot.raw");
  ck_assert_double_eq_tol(us_num(s, "x"), 10.0, 0.02);
  ck_assert_double_eq_tol(us_num(s, "y"), 8.0, 0.02);
  ck_assert_double_eq_tol(us_num(s, "z"), 0.1, 0.02);
  ck_assert_double_eq_tol(us_num(r, "latitude"), 1.4333, 1e-4);
  ck_assert_double_eq_tol(us_num(r, "longitude"), 43.6, 1e-4);
  ck_assert_double_eq_tol(us_num(r, "altitude"), 135.1, 0.01);
  double z = us_num(s, "z");
  if (fabs(us_num(s, "x") - 10) < 1e-6 && fabs(us_num(s, "y") - 8) < 1e-6 && fabs(z - 0.1) < 1e-6) {
    ck_assert_double_eq_tol(us_num(r, "longitude"), 43.60008833167601, 1e-9);
    ck_assert_double_eq_tol(us_num(r, "latitude"), 1.43337236586961, 1e-9);
  }
  ck_assert_double_eq_tol(us_num(r, "altitude"), 135.0 + z, 1e-3);
  /* at rest: no velocity */
  const cJSON *v = cJSON_GetObjectItem(r, "velocity");
  for (int i = 0; i < 3; i++) ck_assert_double_eq_tol(cJSON_GetArrayItem(v, i)->valuedouble, 0, 1e-3);
  cJSON_Delete(s);
  cJSON_Delete(r);
  morsim_world_free(w);
}
END_TEST

/* Driven forward at 1 m/s, yawed 0.5 rad, X east: the velocity is
 * (cos 0.5, sin 0.5, 0) east, north, up and the heading 90 - 28.65
 * degrees; with angle_against_north 0 (X north) it is (-sin 0.5, cos 0.5)
 * and the heading -28.65 + 360. */
START_TEST(test_velocity_and_heading) {
  const char *props[2] = {MORSE_ORIGIN,
                          "{\"longitude\": 43.6, \"latitude\": 1.4333, \"altitude\": 135.0,"
                          " \"angle_against_north\": 0}"};
  const double ve[2] = {cos(0.5), -sin(0.5)}, vn[2] = {sin(0.5), cos(0.5)};
  const double heading[2] = {90 - 0.5 * 180 / M_PI, 360 - 0.5 * 180 / M_PI};
  for (int k = 0; k < 2; k++) {
    morsim_world *w = gps_world(props[k], 0.5, 0);
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    cJSON *r = data(w, "robot.ext");
    const cJSON *v = cJSON_GetObjectItem(r, "velocity");
    for (int i = 0; i < 3; i++) ck_assert_double_eq(cJSON_GetArrayItem(v, i)->valuedouble, 0);
    ck_assert(isinf(us_num(r, "heading"))); /* not observable at rest */
    cJSON_Delete(r);
    US_REQ_EQ(w, "2 robot.motion set_speed [1.0, 0.0]", "2 SUCCESS\n");
    ck_assert_int_eq(morsim_world_step(w, 90), 0);
    r = data(w, "robot.ext");
    v = cJSON_GetObjectItem(r, "velocity");
    ck_assert_double_eq_tol(cJSON_GetArrayItem(v, 0)->valuedouble, ve[k], 0.03);
    ck_assert_double_eq_tol(cJSON_GetArrayItem(v, 1)->valuedouble, vn[k], 0.03);
    ck_assert_double_eq_tol(cJSON_GetArrayItem(v, 2)->valuedouble, 0, 0.03);
    ck_assert_double_eq_tol(us_num(r, "heading"), heading[k], 0.5);
    ck_assert(us_num(r, "heading") >= 0 && us_num(r, "heading") < 360);
    cJSON_Delete(r);
    morsim_world_free(w);
  }
}
END_TEST

/* With relative time the simulated clock starts at the Unix epoch: MORSE's
 * time.gmtime of it gives 1 January 1970, 00:00:00, then 2 s later. */
START_TEST(test_date_and_time_of_the_simulated_clock) {
  morsim_world *w = gps_world(MORSE_ORIGIN, 0, 0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *r = data(w, "robot.ext");
  ck_assert_str_eq(cJSON_GetObjectItem(r, "date")->valuestring, "010170");
  ck_assert_str_eq(cJSON_GetObjectItem(r, "time")->valuestring, "000000");
  cJSON_Delete(r);
  ck_assert_int_eq(morsim_world_step(w, 125), 0);
  r = data(w, "robot.ext");
  ck_assert_str_eq(cJSON_GetObjectItem(r, "time")->valuestring, "000002");
  cJSON_Delete(r);
  morsim_world_free(w);
}
END_TEST

/* No geodetic origin: raw and extended do not crash (MORSE's did) but use
 * the default origin, and say so in the log. */
START_TEST(test_default_origin) {
  morsim_world *w = gps_world(NULL, 0, 1);
  ck_assert_msg(strstr(logged, "robot.raw: the environment has no longitude and latitude; the raw "
                               "GPS uses the default origin") != NULL,
                "%s", logged);
  ck_assert_ptr_null(strstr(logged, "robot.gps:")); /* simple needs no origin */
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  cJSON *r = data(w, "robot.raw");
  /* 10 m east, 8 m north of (0, 0) on the equator */
  ck_assert_double_eq_tol(us_num(r, "longitude"), 10 / 6378137.0 * 180 / M_PI, 1e-7);
  ck_assert_double_eq_tol(us_num(r, "latitude"), 8 / 6335439.327 * 180 / M_PI, 1e-7);
  ck_assert_double_eq_tol(us_num(r, "altitude"), 0.1, 0.02);
  cJSON_Delete(r);
  morsim_world_free(w);
}
END_TEST

static Suite *gps_suite(void) {
  Suite *s = suite_create("gps");
  TCase *tc = tcase_create("levels");
  tcase_add_test(tc, test_levels_records_and_classes);
  tcase_add_test(tc, test_raw_position_of_morse_test);
  tcase_add_test(tc, test_velocity_and_heading);
  tcase_add_test(tc, test_date_and_time_of_the_simulated_clock);
  tcase_add_test(tc, test_default_origin);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(gps_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
