/* Magnetometer (reference 4.1, MORSE's sensors/magnetometer.py): the
 * WMM-2015 field at the sensor's geodetic position, x north, y east,
 * z down in nT, against NOAA's test values (MORSE's magnetometer_testing
 * ones among them); the position goes world -> LTP -> geodetic; the
 * sensor's rotation multiplies the vector (R^T v, as MORSE's); `date`
 * (MORSE's None, shown as null, is today); no geodetic origin: the
 * default origin, not a crash. */
#include <math.h>
#include <stdlib.h>

#include "air_support.h"
#include "cxx/geodesy.h"
#include "cxx/geom.h"
#include "cxx/magnetic.h"

/* A FakeRobot at `robot_pose` carrying Magnetometer robot.mag at
 * `mag_pose`, the environment's properties `env` and the sensor's
 * `props`. Stepped once. */
static morsim_world *mag_world(const char *env, const char *robot_pose, const char *mag_pose,
                               const char *props) {
  char scene[2048];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"environment\": {\"properties\": {%s}}, \"robots\": ["
           "{\"name\": \"robot\", \"type\": \"FakeRobot\", \"pose\": [%s], "
           " \"components\": [{\"name\": \"robot.mag\", \"type\": \"Magnetometer\", "
           " \"pose\": [%s], \"services\": true, \"properties\": {%s}}]}]}",
           env, robot_pose, mag_pose, props);
  morsim_world *w = air_world(scene);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  return w;
}

static void field(morsim_world *w, double b[3]) {
  cJSON *d = air_record(w, "robot.mag");
  us_keys_exactly(d, "timestamp,x,y,z");
  b[0] = us_num(d, "x");
  b[1] = us_num(d, "y");
  b[2] = us_num(d, "z");
  cJSON_Delete(d);
}

typedef struct mag_case {
  const char *env;
  double x, y, z;
} mag_case;

/* NOAA's WMM2015 test values as scene origins (date 2015.0): MORSE's
 * test's four points. */
static const mag_case noaa[] = {
    {"\"longitude\": 0, \"latitude\": 80, \"altitude\": 0", 6627.1, -445.9, 54432.3},
    {"\"longitude\": 120, \"latitude\": 0, \"altitude\": 0", 39518.2, 392.9, -11252.4},
    {"\"longitude\": -120, \"latitude\": -80, \"altitude\": 0", 5797.3, 15761.1, -52919.1},
    {"\"longitude\": 0, \"latitude\": 80, \"altitude\": 100000", 6314.3, -471.6, 52269.8},
};

START_TEST(test_noaa_values_at_the_origin) {
  const mag_case *c = &noaa[_i];
  morsim_world *w = mag_world(c->env, "0, 0, 0, 0, 0, 0", "0, 0, 0, 0, 0, 0", "\"date\": 2015.0");
  double b[3];
  field(w, b);
  ck_assert_double_eq_tol(b[0], c->x, 0.051);
  ck_assert_double_eq_tol(b[1], c->y, 0.051);
  ck_assert_double_eq_tol(b[2], c->z, 0.051);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_the_sensors_position_on_earth) {
  /* MORSE's test environment; the sensor 2 km north-east and 300 m up
   * (robot plus mount): the field of its geodetic position */
  const char *env = "\"longitude\": 43.6, \"latitude\": 1.4333, \"altitude\": 135.0";
  morsim_world *w = mag_world(env, "1500, 2000, 250, 0, 0, 0", "0, 0, 50, 0, 0, 0",
                              "\"date\": 2017.5");
  double b[3];
  field(w, b);
  morsim__geo_frame f;
  /* MORSE's origin: single-precision game properties (components/geo.h) */
  morsim__geo_frame_init(&f, (double)43.6f, (double)1.4333f, 135.0, NAN);
  double p[3] = {1500, 2000, 300}, geo[3], want[3];
  morsim__geo_world_to_geodetic(&f, p, geo);
  ck_assert_double_gt(geo[1], 1.4333 + 0.017); /* north of the origin */
  ck_assert_int_eq(morsim__wmm_field(2017.5, geo[0], geo[1], geo[2], want), 0);
  for (int i = 0; i < 3; i++) ck_assert_double_eq_tol(b[i], want[i], 1e-6);
  /* and not the origin's */
  double at_origin[3];
  ck_assert_int_eq(morsim__wmm_field(2017.5, 43.6, 1.4333, 135.0, at_origin), 0);
  ck_assert_double_gt(fabs(b[2] - at_origin[2]), 1.0);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_rotated_sensor) {
  /* MORSE's mag_field * rotation_matrix: R^T v on the (north, east, down)
   * vector, the sensor yawed 0.7 and pitched 0.2 on a robot yawed 0.3 */
  morsim_world *w = mag_world(noaa[0].env, "0, 0, 0, 0, 0, 0.3", "0, 0, 0, 0, 0.2, 0.7",
                              "\"date\": 2015.0");
  double b[3];
  field(w, b);
  morsim_pose s;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot.mag", &s), 0);
  morsim__xform t;
  double p[3] = {0, 0, 0};
  morsim__xform_from_euler(&t, p, s.roll, s.pitch, s.yaw);
  double v[3], want[3];
  ck_assert_int_eq(morsim__wmm_field(2015.0, 0, 80, 0, v), 0);
  morsim__rotate_inv(t.R, v, want);
  for (int i = 0; i < 3; i++) ck_assert_double_eq_tol(b[i], want[i], 1e-6);
  ck_assert_double_gt(fabs(b[0] - 6627.1), 100.0);
  /* the magnitude is the field's */
  ck_assert_double_eq_tol(sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]),
                          sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), 1e-6);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_date) {
  morsim_world *w = mag_world(noaa[0].env, "0, 0, 0, 0, 0, 0", "0, 0, 0, 0, 0, 0", "");
  /* MORSE's None until given */
  cJSON *d = us_req_json(w, "p", "p robot.mag get_properties");
  const cJSON *date = cJSON_GetObjectItem(cJSON_GetObjectItem(d, "properties"), "date");
  ck_assert(cJSON_IsNull(cJSON_GetArrayItem(date, 0)));
  ck_assert_str_eq(cJSON_GetArrayItem(date, 1)->valuestring, "float");
  ck_assert_str_eq(cJSON_GetArrayItem(date, 3)->valuestring, "date");
  cJSON_Delete(d);
  /* today's field (the date read at init: compare with today's, which may
   * have turned over since, so within a day's secular change) */
  double b[3], today[3];
  field(w, b);
  ck_assert_int_eq(morsim__wmm_field(morsim__wmm_decimal_date(2015, 1, 1), 0, 80, 0, today), 0);
  ck_assert_double_gt(fabs(b[0] - today[0]), 1.0); /* not 2015.0's */
  /* set_property takes effect */
  US_REQ_EQ(w, "s robot.mag set_property [\"date\", 2017.5]", "s SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  field(w, b);
  ck_assert_double_eq_tol(b[0], 6599.4, 0.051);
  ck_assert_double_eq_tol(b[1], -317.1, 0.051);
  ck_assert_double_eq_tol(b[2], 54459.2, 0.051);
  morsim_world_free(w);
}
END_TEST

/* Counts the log lines that name the default origin. */
static void origin_log(void *ud, int level, const char *msg) {
  if (level == MORSIM_LOG_WARNING && strstr(msg, "longitude 0, latitude 0")) ++*(int *)ud;
}

START_TEST(test_default_origin) {
  /* no longitude/latitude: MORSE crashed; morsim's default origin
   * (longitude 0, latitude 0, altitude 0), and a warning */
  morsim_world *w = us_world_new(1);
  int warned = 0;
  ck_assert_int_eq(morsim_world_set_log_callback(w, origin_log, &warned), 0);
  const char *scene =
      "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"FakeRobot\", "
      "\"pose\": [0, 0, 0, 0, 0, 0], \"components\": [{\"name\": \"robot.mag\", "
      "\"type\": \"Magnetometer\", \"properties\": {\"date\": 2016.0}}]}]}";
  ck_assert_int_eq(morsim_world_load_scene(w, scene, strlen(scene)), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, 2), 0);
  ck_assert_int_eq(warned, 1); /* once, at init */
  double b[3], want[3];
  field(w, b);
  ck_assert_int_eq(morsim__wmm_field(2016.0, MORSIM__GEO_DEFAULT_LONGITUDE,
                                     MORSIM__GEO_DEFAULT_LATITUDE, MORSIM__GEO_DEFAULT_ALTITUDE,
                                     want), 0);
  for (int i = 0; i < 3; i++) ck_assert_double_eq_tol(b[i], want[i], 1e-6);
  ck_assert_double_gt(b[0], 20000.0); /* the equator's northward field */
  morsim_world_free(w);
}
END_TEST

int main(void) {
  Suite *s = suite_create("magnetometer");
  TCase *tc = tcase_create("wmm");
  tcase_add_loop_test(tc, test_noaa_values_at_the_origin, 0, (int)(sizeof noaa / sizeof noaa[0]));
  tcase_add_test(tc, test_the_sensors_position_on_earth);
  tcase_add_test(tc, test_rotated_sensor);
  tcase_add_test(tc, test_date);
  tcase_add_test(tc, test_default_origin);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
