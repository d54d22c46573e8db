/* The coordinate modifiers (reference §4.3; MORSE's modifiers/ned.py,
 * ecef.py, geodetic.py, geocentric.py, utm.py): MORSE's published values
 * for an ATRV at (10, 8) (z 0.1) with longitude 43.6, latitude 1.4333,
 * altitude 135 (testing/base/ecef_testing.py, geodetic_testing.py) on a
 * Pose and a GPS; Teleport inputs converted back; NED both ways and on
 * angles; UTM with MORSE's parameter lookup order (alter() keyword,
 * UTMXOffset, the keyword's name, 0) and GeographicLib's projection
 * (`GeoConvert -u` of the same point) when no offset is given. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "components/modifier.h"
#include "unit_support.h"
#include "world/world.h"

#define MORSE_ORIGIN "{\"longitude\": 43.6, \"latitude\": 1.4333, \"altitude\": 135.0}"

static char logged[8192];
static void keep_log(void *ud, int level, const char *msg) {
  (void)ud;
  (void)level;
  size_t n = strlen(logged);
  snprintf(logged + n, sizeof logged - n, "%s\n", msg);
}

/* An ATRV `robot` at (10, 8) with the components `components` (a JSON
 * list's inner text), environment properties `props` (or NULL); started. */
static morsim_world *scene(const char *props, const char *components) {
  morsim_world *w = us_world_new(1);
  logged[0] = '\0';
  ck_assert_int_eq(morsim_world_set_log_callback(w, keep_log, NULL), 0);
  static char text[8192];
  snprintf(text, sizeof text,
           "{\"morsim_scene\": 1, \"environment\": {\"name\": \"empty\"%s%s},"
           " \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", \"translate\": [10, 8, 0],"
           " \"components\": [%s]}]}",
           props ? ", \"properties\": " : "", props ? props : "", components);
  ck_assert_msg(morsim_world_load_scene(w, text, strlen(text)) == 0, "%s",
                morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

static cJSON *data(morsim_world *w, const char *name) {
  char line[128];
  snprintf(line, sizeof line, "d %s get_local_data", name);
  return us_req_json(w, "d", line);
}

/* A stream line into actuator `name`, then `ticks` ticks. */
static void send(morsim_world *w, const char *name, const char *line, int ticks) {
  morsim__object *o = morsim__world_find(w, name);
  ck_assert_ptr_nonnull(o);
  morsim__buf_clear(morsim__object_command(o));
  morsim__buf_puts(morsim__object_command(o), line);
  o->command_new = 1;
  ck_assert_int_eq(morsim_world_step(w, ticks), 0);
}

#define COMP(name, type, mods) \
  "{\"name\": \"" name "\", \"type\": \"" type "\", \"services\": true, \"modifiers\": " mods "}"

START_TEST(test_ecef_morse_values) {
  morsim_world *w = scene(MORSE_ORIGIN, COMP("robot.pose", "Pose", "[{\"name\": \"ECEF\"}]") ","
                                        COMP("robot.gps", "GPS", "[{\"name\": \"ECEF\"}]") ","
                                        COMP("robot.plain", "Pose", "[]"));
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  const char *names[2] = {"robot.pose", "robot.gps"};
  for (int i = 0; i < 2; i++) {
    cJSON *d = data(w, names[i]);
    ck_assert_double_eq_tol(us_num(d, "x"), 4617522.748, 0.01);
    ck_assert_double_eq_tol(us_num(d, "y"), 4397221.061, 0.01);
    ck_assert_double_eq_tol(us_num(d, "z"), 158481.297, 0.01);
    cJSON_Delete(d);
  }
  cJSON *d = data(w, "robot.plain"); /* the unmodified Pose: the world */
  ck_assert_double_eq_tol(us_num(d, "x"), 10.0, 1e-3);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_geodetic_and_geocentric_morse_values) {
  morsim_world *w = scene(MORSE_ORIGIN, COMP("robot.geo", "Pose", "[{\"name\": \"geodetic\"}]") ","
                                        COMP("robot.gc", "GPS", "[{\"name\": \"geocentric\"}]"));
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  cJSON *d = data(w, "robot.geo");
  ck_assert_double_eq_tol(us_num(d, "x"), 43.6000883, 2e-7);
  ck_assert_double_eq_tol(us_num(d, "y"), 1.433372470, 2e-7);
  ck_assert_double_eq_tol(us_num(d, "z"), 135.1, 0.01);
  cJSON_Delete(d);
  /* geocentric: MORSE's ecef_to_geocentric of the ECEF values above */
  const double e[3] = {4617522.748, 4397221.061, 158481.297};
  double r = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  d = data(w, "robot.gc");
  ck_assert_double_eq_tol(us_num(d, "x"), atan2(e[1], e[0]) * 180 / M_PI, 2e-7);
  ck_assert_double_eq_tol(us_num(d, "y"), atan2(e[2], hypot(e[0], e[1])) * 180 / M_PI, 2e-7);
  ck_assert_double_eq_tol(us_num(d, "z"), r, 0.01);
  /* a geocentric latitude is below the geodetic one north of the equator */
  ck_assert_double_lt(us_num(d, "y"), 1.433372470);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

/* ecef_testing.py / geodetic_testing.py: a Teleport with the modifier sent
 * MORSE's values puts the robot back at (10, 8, 0.1). */
START_TEST(test_teleport_inputs_converted_back) {
  static const struct {
    const char *mod, *line;
  } cases[] = {
      {"ECEF", "{\"x\": 4617522.748, \"y\": 4397221.061, \"z\": 158481.296875, \"yaw\": 0.0, "
               "\"pitch\": 0.0, \"roll\": 0.0}"},
      {"geodetic", "{\"x\": 43.6000883, \"y\": 1.433372470, \"z\": 135.1, \"yaw\": 0.0, "
                   "\"pitch\": 0.0, \"roll\": 0.0}"},
      {"NED", "{\"x\": 8.0, \"y\": 10.0, \"z\": -0.1, \"yaw\": 0.0, \"pitch\": 0.0, "
              "\"roll\": 0.0}"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    char comps[512];
    snprintf(comps, sizeof comps,
             "{\"name\": \"robot.tp\", \"type\": \"Teleport\", \"modifiers\": [{\"name\": \"%s\"}]}",
             cases[i].mod);
    morsim_world *w = scene(MORSE_ORIGIN, comps);
    send(w, "robot.tp", cases[i].line, 3);
    morsim_pose p;
    ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
    ck_assert_msg(fabs(p.x - 10) < 0.02 && fabs(p.y - 8) < 0.02 && fabs(p.z - 0.1) < 0.02,
                  "%s: robot at (%g, %g, %g)", cases[i].mod, p.x, p.y, p.z);
    morsim_world_free(w);
  }
}
END_TEST

/* NED: a Pose reads (y, x, -z); a Gyroscope's angles go through MORSE's
 * AnglesToNED; an Orientation's through AnglesFromNED, its inverse. */
START_TEST(test_ned) {
  morsim_world *w = scene(NULL, COMP("robot.pose", "Pose", "[{\"name\": \"NED\"}]") ","
                                COMP("robot.plain", "Pose", "[]") ","
                                COMP("robot.gyro", "Gyroscope", "[{\"name\": \"NED\"}]") ","
                                COMP("robot.gyro0", "Gyroscope", "[]"));
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  cJSON *n = data(w, "robot.pose"), *p = data(w, "robot.plain");
  ck_assert_double_eq(us_num(n, "x"), us_num(p, "y"));
  ck_assert_double_eq(us_num(n, "y"), us_num(p, "x"));
  ck_assert_double_eq(us_num(n, "z"), -us_num(p, "z"));
  ck_assert_double_eq(us_num(n, "yaw"), us_num(p, "yaw")); /* MORSE: coordinates only */
  cJSON_Delete(n);
  cJSON_Delete(p);
  n = data(w, "robot.gyro");
  p = data(w, "robot.gyro0");
  ck_assert_double_eq(us_num(n, "yaw"), us_num(p, "roll"));
  ck_assert_double_eq(us_num(n, "pitch"), -us_num(p, "pitch"));
  ck_assert_double_eq_tol(us_num(n, "roll"), M_PI / 2 - us_num(p, "yaw"), 1e-12);
  cJSON_Delete(n);
  cJSON_Delete(p);
  ck_assert_ptr_null(strstr(logged, "default origin")); /* NED needs none */
  morsim_world_free(w);

  /* AnglesFromNED undoes AnglesToNED on an Orientation's goal */
  w = scene(NULL, "{\"name\": \"robot.or\", \"type\": \"Orientation\", \"modifiers\": "
                  "[{\"name\": \"NED\"}]}");
  morsim__object *o = morsim__world_find(w, "robot.or");
  const morsim__field *fy = morsim__record_double_field(o, "yaw"),
                      *fp = morsim__record_double_field(o, "pitch"),
                      *fr = morsim__record_double_field(o, "roll");
  /* ENU (yaw 0.3, pitch 0.1, roll -0.2) in MORSE's NED: yaw -0.2, pitch -0.1, roll pi/2 - 0.3 */
  char line[256];
  snprintf(line, sizeof line, "{\"yaw\": -0.2, \"pitch\": -0.1, \"roll\": %.17g}", M_PI / 2 - 0.3);
  o->command_new = 0;
  morsim__buf_clear(morsim__object_command(o));
  morsim__buf_puts(morsim__object_command(o), line);
  o->command_new = 1;
  morsim__world_tick(w);
  ck_assert_double_eq_tol(*morsim__record_double(o, fy), 0.3, 1e-12);
  ck_assert_double_eq_tol(*morsim__record_double(o, fp), 0.1, 1e-12);
  ck_assert_double_eq_tol(*morsim__record_double(o, fr), -0.2, 1e-12);
  morsim_world_free(w);
}
END_TEST

/* MORSE's lookup order: alter()'s keyword (a number or a text), then the
 * environment's UTMYOffset (a text, as MORSE's documentation passes large
 * offsets), then the keyword's own name in the environment, then 0. */
START_TEST(test_utm_offsets) {
  morsim_world *w =
      scene("{\"UTMXOffset\": 5, \"UTMYOffset\": \"4800000.5\", \"z_offset\": 3}",
            COMP("robot.pose", "Pose", "[{\"name\": \"UTM\", \"properties\": {\"x_offset\": "
                                       "\"350000.25\"}}]") ","
            COMP("robot.plain", "Pose", "[]") ","
            "{\"name\": \"robot.wp\", \"type\": \"Waypoint\", \"modifiers\": [{\"name\": \"UTM\","
            " \"properties\": {\"x_offset\": 350000.25}}]}");
  ck_assert_int_eq(morsim_world_step(w, 5), 0);
  cJSON *u = data(w, "robot.pose"), *p = data(w, "robot.plain");
  ck_assert_double_eq_tol(us_num(u, "x"), us_num(p, "x") + 350000.25, 1e-6);
  ck_assert_double_eq_tol(us_num(u, "y"), us_num(p, "y") + 4800000.5, 1e-6);
  ck_assert_double_eq_tol(us_num(u, "z"), us_num(p, "z") + 3, 1e-6);
  cJSON_Delete(u);
  cJSON_Delete(p);
  send(w, "robot.wp", "{\"x\": 350010.25, \"y\": 4800002.5, \"z\": 3.0, \"speed\": 1}", 1);
  morsim__object *wp = morsim__world_find(w, "robot.wp");
  ck_assert_double_eq_tol(*morsim__record_double(wp, morsim__record_double_field(wp, "x")), 10,
                          1e-9);
  ck_assert_double_eq_tol(*morsim__record_double(wp, morsim__record_double_field(wp, "y")), 2,
                          1e-9);
  ck_assert_double_eq_tol(*morsim__record_double(wp, morsim__record_double_field(wp, "z")), 0,
                          1e-9);
  morsim_world_free(w);

  /* a text that is not a number is refused when the modifier is added */
  w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "r"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "r.pose"), 0);
  ck_assert_int_eq(morsim_component_add_modifier(w, "r.pose", "UTM", "{\"x_offset\": \"east\"}"),
                   MORSIM_EINVAL);
  ck_assert_int_eq(morsim_component_add_modifier(w, "r.pose", "UTM", "{\"zone\": 61}"),
                   MORSIM_ERANGE);
  morsim_world_free(w);
}
END_TEST

/* No offset anywhere and a geodetic origin: GeographicLib's projection.
 * `echo "1.43337236586961 43.60008833167601" | GeoConvert -u -p 4` (the
 * point (10, 8) of MORSE's single-precision origin) -> 38n 344257.7170
 * 158478.6460; the height is the geodetic one (135.1). A Waypoint sent
 * that point goes back to (10, 8). */
START_TEST(test_utm_projection) {
  morsim_world *w = scene(MORSE_ORIGIN,
                          COMP("robot.pose", "Pose", "[{\"name\": \"UTM\"}]") ","
                          COMP("robot.z38", "GPS", "[{\"name\": \"UTM\", \"properties\": "
                                                   "{\"zone\": 38}}]") ","
                          "{\"name\": \"robot.wp\", \"type\": \"Waypoint\", \"modifiers\": "
                          "[{\"name\": \"UTM\"}]}");
  ck_assert_ptr_null(strstr(logged, "UTM zone")); /* said when it first runs */
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  ck_assert_msg(strstr(logged, "robot.pose: UTM zone 38N") != NULL, "%s", logged);
  cJSON *p = data(w, "robot.pose"), *g = data(w, "robot.z38");
  ck_assert_double_eq_tol(us_num(p, "x"), 344257.7170, 0.005);
  ck_assert_double_eq_tol(us_num(p, "y"), 158478.6460, 0.005);
  ck_assert_double_eq_tol(us_num(p, "z"), 135.1, 0.01);
  ck_assert_double_eq(us_num(g, "x"), us_num(p, "x"));
  ck_assert_double_eq(us_num(g, "y"), us_num(p, "y"));
  cJSON_Delete(p);
  cJSON_Delete(g);
  send(w, "robot.wp", "{\"x\": 344257.7170, \"y\": 158478.6460, \"z\": 135.1, \"speed\": 1}", 1);
  morsim__object *wp = morsim__world_find(w, "robot.wp");
  ck_assert_double_eq_tol(*morsim__record_double(wp, morsim__record_double_field(wp, "x")), 10,
                          0.005);
  ck_assert_double_eq_tol(*morsim__record_double(wp, morsim__record_double_field(wp, "y")), 8,
                          0.005);
  ck_assert_double_eq_tol(*morsim__record_double(wp, morsim__record_double_field(wp, "z")), 0.1,
                          0.005);
  morsim_world_free(w);
}
END_TEST

/* Without an origin the geodetic modifiers use the default one (MORSE's
 * converter was None: the first tick crashed), and say so once. */
START_TEST(test_default_origin) {
  morsim_world *w = scene(NULL, COMP("robot.pose", "Pose", "[{\"name\": \"ECEF\"}]"));
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  cJSON *d = data(w, "robot.pose");
  /* on the equator at Greenwich: ECEF x is the radius plus the height, y east, z north */
  ck_assert_double_eq_tol(us_num(d, "x"), 6378137.0 + 0.1, 0.02);
  ck_assert_double_eq_tol(us_num(d, "y"), 10, 1e-3);
  ck_assert_double_eq_tol(us_num(d, "z"), 8, 1e-3);
  cJSON_Delete(d);
  const char *first = strstr(logged, "the ECEF modifier uses the default origin");
  ck_assert_ptr_nonnull(first);
  ck_assert_ptr_null(strstr(first + 1, "the ECEF modifier uses the default origin"));
  morsim_world_free(w);
}
END_TEST

/* MORSE's table: the types each direction applies to. */
START_TEST(test_types) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "r"), 0);
  static const struct {
    const char *type, *mod;
    int ok;
  } cases[] = {
      {"Pose", "ECEF", 1},          {"GPS", "geodetic", 1},       {"Teleport", "geocentric", 1},
      {"Destination", "UTM", 1},    {"Waypoint", "NED", 1},       {"Gyroscope", "NED", 1},
      {"Orientation", "NED", 1},    {"Gyroscope", "ECEF", 0},     {"Orientation", "UTM", 0},
      {"MotionVW", "geodetic", 0},  {"Teleport", "UTM", 1},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    char name[64];
    snprintf(name, sizeof name, "r.c%zu", i);
    ck_assert_int_eq(morsim_component_add(w, cases[i].type, name), 0);
    int rc = morsim_component_add_modifier(w, name, cases[i].mod, NULL);
    ck_assert_msg((rc == 0) == cases[i].ok, "%s on %s: %d (%s)", cases[i].mod, cases[i].type, rc,
                  morsim_world_errmsg(w));
  }
  morsim_world_free(w);
}
END_TEST

static Suite *coord_suite(void) {
  Suite *s = suite_create("coord_modifiers");
  TCase *tc = tcase_create("modifiers");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_ecef_morse_values);
  tcase_add_test(tc, test_geodetic_and_geocentric_morse_values);
  tcase_add_test(tc, test_teleport_inputs_converted_back);
  tcase_add_test(tc, test_ned);
  tcase_add_test(tc, test_utm_offsets);
  tcase_add_test(tc, test_utm_projection);
  tcase_add_test(tc, test_default_origin);
  tcase_add_test(tc, test_types);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(coord_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
