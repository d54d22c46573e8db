/* SearchAndRescue (MORSE sensors/search_and_rescue.py; MORSE's
 * testing/base/search_and_rescue_testing.py is the model), with a Victim
 * (test_type_victim.c) to find: the sensor sees a victim within Distance and Angle/2 and not behind; heal (async,
 * 10 sensor ticks) removes the robot's abilities from the victim's
 * requirements and zeroes its severity; the services' failures are
 * MORSE's. Async requests go through morsim__dispatch with a fake
 * connection and the world's reply hook, as test_type_waypoint.c does. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/buf.h"
#include "proto/request.h"
#include "services/services.h"
#include "unit_support.h"
#include "world/world.h"

enum { CONN = 2001 };

static char answer[1024];
static int nanswers;
static void (*saved_reply)(void *, uint64_t, const char *, size_t);

static void capture(void *ctx, uint64_t conn, const char *line, size_t len) {
  (void)ctx;
  ck_assert_uint_eq(conn, CONN);
  ck_assert_uint_lt(len, sizeof answer);
  memcpy(answer, line, len);
  answer[len] = '\0';
  nanswers++;
}

/* An ATRV `robot` at (x, 0) facing `yaw` with a SearchAndRescue
 * `robot.sar` (services on, Heal_range 1, Abilities "1,2,3,4,5", Angle 90,
 * Distance 2, as MORSE's test) and a Victim `Victim` at (10, 0) with
 * `victim_props` (a JSON object) and services. Started, its reply hook
 * captured. */
static morsim_world *sar_world(double x, double yaw, const char *sar_props,
                               const char *victim_props) {
  char text[4096];
  snprintf(text, sizeof text,
           "{\"morsim_scene\": 1, \"environment\": {\"relative_time\": true},"
           " \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\","
           "  \"pose\": [%.17g, 0, 0.1, 0, 0, %.17g], \"components\": ["
           "   {\"name\": \"robot.sar\", \"type\": \"SearchAndRescue\", \"services\": true,"
           "    \"properties\": %s}]},"
           "  {\"name\": \"Victim\", \"type\": \"Victim\", \"services\": true,"
           "   \"pose\": [10, 0, 0, 0, 0, 0], \"properties\": %s}]}",
           x, yaw,
           sar_props ? sar_props
                     : "{\"Heal_range\": 1.0, \"Abilities\": \"1,2,3,4,5\", \"Angle\": 90.0,"
                       " \"Distance\": 2.0}",
           victim_props ? victim_props : "{}");
  morsim_world *w = us_world_new(1);
  ck_assert_msg(morsim_world_load_scene(w, text, strlen(text)) == 0, "%s", morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  saved_reply = w->io.reply;
  w->io.reply = capture;
  nanswers = 0;
  answer[0] = '\0';
  return w;
}

static void sar_free(morsim_world *w) {
  w->io.reply = saved_reply;
  morsim_world_free(w);
}

/* Dispatches one line on CONN; its immediate answer ("" when none). */
static const char *disp(morsim_world *w, const char *line) {
  static char text[2048];
  morsim__request r;
  morsim__request_parse_line(line, strlen(line), &r);
  morsim__buf out = MORSIM__BUF_INIT;
  morsim__dispatch(w, CONN, &r, &out);
  ck_assert_uint_lt(out.len, sizeof text);
  memcpy(text, out.data ? out.data : "", out.len);
  text[out.len] = '\0';
  morsim__buf_free(&out);
  return text;
}

/* Teleports the robot (a set_object_position) and steps one sensor period. */
static void put_robot(morsim_world *w, double x, double yaw) {
  char req[256];
  snprintf(req, sizeof req,
           "m simulation set_object_position [\"robot\", [%.17g, 0, 0.1], [0, 0, %.17g]]", x, yaw);
  US_REQ_EQ(w, req, "m SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 10), 0); /* 6 Hz: at least one sensor tick */
}

static cJSON *victims(morsim_world *w) {
  cJSON *d = us_req_json(w, "v", "v robot.sar get_local_data");
  us_keys_exactly(d, "timestamp,victim_dict");
  cJSON *v = cJSON_DetachItemFromObject(d, "victim_dict");
  cJSON_Delete(d);
  ck_assert(cJSON_IsObject(v));
  return v;
}

START_TEST(test_defaults_are_the_builders) {
  morsim_world *w = sar_world(0, 0, "{}", NULL);
  cJSON *p = us_req_json(w, "p", "p robot.sar get_properties");
  const cJSON *props = cJSON_GetObjectItem(p, "properties");
  us_keys_exactly(props, "Heal_range,Abilities,Angle,Distance,Freq");
  ck_assert_double_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(props, "Heal_range"), 0)->valuedouble,
                      2.0);
  ck_assert_str_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(props, "Abilities"), 0)->valuestring,
                   "1,2");
  ck_assert_double_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(props, "Angle"), 0)->valuedouble, 60.0);
  ck_assert_double_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(props, "Distance"), 0)->valuedouble,
                      10.0);
  ck_assert_str_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(props, "Heal_range"), 3)->valuestring,
                   "_heal_range");
  cJSON_Delete(p);
  US_REQ_EQ(w, "a robot.sar get_robot_abilities", "a SUCCESS [1, 2]\n");
  /* 6 Hz, as the builder's frequency(6): the first tick, then every 10th */
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *d = us_req_json(w, "v", "v robot.sar get_local_data");
  ck_assert_double_eq_tol(us_num(d, "timestamp"), 1.0 / 60, 1e-9);
  cJSON_Delete(d);
  ck_assert_int_eq(morsim_world_step(w, 9), 0);
  d = us_req_json(w, "v", "v robot.sar get_local_data");
  ck_assert_double_eq_tol(us_num(d, "timestamp"), 1.0 / 60, 1e-9); /* not due yet */
  cJSON_Delete(d);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  d = us_req_json(w, "v", "v robot.sar get_local_data");
  ck_assert_double_eq_tol(us_num(d, "timestamp"), 11.0 / 60, 1e-9);
  cJSON_Delete(d);
  /* Abilities set later take effect */
  US_REQ_EQ(w, "s robot.sar set_property [\"Abilities\", \"7\"]", "s SUCCESS\n");
  US_REQ_EQ(w, "a robot.sar get_robot_abilities", "a SUCCESS [7]\n");
  sar_free(w);
}
END_TEST

START_TEST(test_detection_by_distance_and_angle) {
  morsim_world *w = sar_world(0, 0, NULL, NULL);
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  cJSON *v = victims(w);
  ck_assert_int_eq(cJSON_GetArraySize(v), 0); /* 10 m away, Distance 2 */
  cJSON_Delete(v);
  US_REQ_EQ(w, "a robot.sar get_robot_abilities", "a SUCCESS [1, 2, 3, 4, 5]\n");
  US_REQ_EQ(w, "s robot.sar get_victim_severity", "s FAILED \"No victim within range (2.00 m)\"\n");
  US_REQ_EQ(w, "s robot.sar get_victim_requirements",
            "s FAILED \"No victim within range (2.00 m)\"\n");

  /* 2 m from the victim's origin, 1.75 m from its body: seen */
  put_robot(w, 8.0, 0);
  v = victims(w);
  ck_assert_int_eq(cJSON_GetArraySize(v), 1);
  const cJSON *e = cJSON_GetObjectItem(v, "Victim");
  ck_assert_ptr_nonnull(e);
  us_keys_exactly(e, "coordinate,requirements,severity");
  const cJSON *c = cJSON_GetObjectItem(e, "coordinate");
  us_keys_exactly(c, "x,y,z");
  ck_assert_double_eq_tol(us_num(c, "x"), 10.0, 1e-3);
  ck_assert_double_eq_tol(us_num(c, "y"), 0.0, 1e-3);
  ck_assert_double_eq_tol(us_num(c, "z"), 0.0, 5e-3);
  char *text = cJSON_PrintUnformatted(cJSON_GetObjectItem(e, "requirements"));
  ck_assert_str_eq(text, "[1,2,3]");
  free(text);
  ck_assert_double_eq(us_num(e, "severity"), 10);
  cJSON_Delete(v);
  US_REQ_EQ(w, "s robot.sar get_victim_severity", "s SUCCESS 10\n");
  US_REQ_EQ(w, "s robot.sar get_victim_requirements", "s SUCCESS [1, 2, 3]\n");
  /* too far to heal (Heal_range 1) */
  ck_assert_str_eq(disp(w, "h robot.sar heal"), "");
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  ck_assert_int_eq(nanswers, 1);
  ck_assert_str_eq(answer, "h FAILED \"No victim within range (1.00 m)\"\n");

  /* turned round: behind the sensor, not seen */
  put_robot(w, 8.0, M_PI);
  v = victims(w);
  ck_assert_int_eq(cJSON_GetArraySize(v), 0);
  cJSON_Delete(v);
  US_REQ_EQ(w, "s robot.sar get_victim_severity", "s FAILED \"No victim within range (2.00 m)\"\n");
  ck_assert_str_eq(disp(w, "h2 robot.sar heal"), "");
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  ck_assert_int_eq(nanswers, 2);
  ck_assert_str_eq(answer, "h2 FAILED \"No victim within range (2.00 m)\"\n");

  /* at 50 degrees off the axis (Angle 90: 45 each side): not seen; at 40: seen */
  put_robot(w, 8.5, 50.0 * M_PI / 180);
  v = victims(w);
  ck_assert_int_eq(cJSON_GetArraySize(v), 0);
  cJSON_Delete(v);
  put_robot(w, 8.5, 40.0 * M_PI / 180);
  v = victims(w);
  ck_assert_int_eq(cJSON_GetArraySize(v), 1);
  cJSON_Delete(v);
  /* beyond Distance of its body: not seen */
  put_robot(w, 7.6, 0);
  v = victims(w);
  ck_assert_int_eq(cJSON_GetArraySize(v), 0);
  cJSON_Delete(v);
  sar_free(w);
}
END_TEST

START_TEST(test_heal_in_ten_sensor_ticks) {
  morsim_world *w = sar_world(9.2, 0, NULL, NULL);
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  cJSON *v = victims(w);
  ck_assert_int_eq(cJSON_GetArraySize(v), 1);
  cJSON_Delete(v);
  ck_assert_str_eq(disp(w, "h robot.sar heal"), "");
  /* a second heal while one runs fails, as MORSE's (no policy) */
  const char *a = disp(w, "h2 robot.sar heal");
  ck_assert_str_eq(a, "h2 FAILED \"A service (heal) is already running. I do not know what to "
                      "do.\"\n");
  /* 10 sensor ticks at 6 Hz: 1.67 s (100 ticks at 60 Hz), not before */
  int t = 0;
  while (nanswers == 0 && t < 200) {
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    t++;
  }
  ck_assert_int_eq(nanswers, 1);
  ck_assert_str_eq(answer, "h SUCCESS \"Victim 'Victim' healed\"\n");
  ck_assert_msg(t > 85 && t <= 101, "healed after %d ticks", t);
  char buf[64];
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Requirements", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "[]");
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Severity", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "0");
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  v = victims(w);
  const cJSON *e = cJSON_GetObjectItem(v, "Victim");
  ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(e, "requirements")), 0);
  ck_assert_double_eq(us_num(e, "severity"), 0);
  cJSON_Delete(v);
  sar_free(w);
}
END_TEST

START_TEST(test_partial_heal_and_not_equipped) {
  /* abilities 1,2 against requirements 1,2,3: partially healed, 3 left */
  morsim_world *w = sar_world(9.2, 0, "{\"Heal_range\": 1.0, \"Abilities\": \"1,2\"}", NULL);
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  ck_assert_str_eq(disp(w, "h robot.sar heal"), "");
  ck_assert_int_eq(morsim_world_step(w, 110), 0);
  ck_assert_int_eq(nanswers, 1);
  ck_assert_str_eq(answer, "h SUCCESS \"Victim 'Victim' partially healed\"\n");
  char buf[64];
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Requirements", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "[3]");
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Severity", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "10");
  /* again: nothing it can do now (MORSE's flag would have stayed set and
   * "partially healed" it again) */
  ck_assert_str_eq(disp(w, "h2 robot.sar heal"), "");
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  ck_assert_int_eq(nanswers, 2);
  ck_assert_str_eq(answer, "h2 FAILED \"Not equipped of helping victim\"\n");
  sar_free(w);
}
END_TEST

START_TEST(test_heal_cancelled) {
  morsim_world *w = sar_world(9.2, 0, NULL, NULL);
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  ck_assert_str_eq(disp(w, "h robot.sar heal"), "");
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  ck_assert_str_eq(disp(w, "h cancel"), "");
  ck_assert_int_eq(nanswers, 1);
  ck_assert_str_eq(answer, "h PREEMPTED\n");
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  ck_assert_int_eq(nanswers, 1);
  char buf[64];
  ck_assert_int_gt(morsim_object_get_game_property(w, "Victim", "Requirements", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "[1, 2, 3]"); /* untouched */
  sar_free(w);
}
END_TEST

START_TEST(test_victim_among_many_shapes) {
  /* 100 small posts above the robot, nearer to the sensor (about 1 m) than
   * the victim's body (1.75 m): it is still seen
   * (the scene query is not cut at a fixed number of shapes) */
  size_t size = 64 * 1024, len = 0;
  char *text = malloc(size);
  ck_assert_ptr_nonnull(text);
  len += (size_t)snprintf(text + len, size - len,
                          "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\","
                          " \"pose\": [8, 0, 0.1, 0, 0, 0], \"components\": [{\"name\": \"robot.sar\","
                          " \"type\": \"SearchAndRescue\", \"services\": true, \"properties\": {\"Angle\":"
                          " 90.0, \"Distance\": 2.0}}]}, {\"name\": \"Victim\", \"type\": \"Victim\","
                          " \"pose\": [10, 0, 0, 0, 0, 0]}], \"objects\": [");
  for (int i = 0; i < 100; i++)
    len += (size_t)snprintf(text + len, size - len,
                            "%s{\"name\": \"post%d\", \"shape\": \"box\", \"size\": [0.02, 0.02, 0.02],"
                            " \"translate\": [%.3f, %.3f, 1.0]}",
                            i ? ", " : "", i, 7.5 + 0.01 * (i % 10), -0.5 + 0.1 * (i / 10));
  len += (size_t)snprintf(text + len, size - len, "]}");
  ck_assert_uint_lt(len, size);
  morsim_world *w = us_world_new(1);
  ck_assert_msg(morsim_world_load_scene(w, text, len) == 0, "%s", morsim_world_errmsg(w));
  free(text);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *v = victims(w);
  ck_assert_int_eq(cJSON_GetArraySize(v), 1);
  ck_assert_ptr_nonnull(cJSON_GetObjectItem(v, "Victim"));
  cJSON_Delete(v);
  morsim_world_free(w);
}
END_TEST

static Suite *sar_suite(void) {
  Suite *s = suite_create("type_search_and_rescue");
  TCase *tc = tcase_create("sar");
  tcase_add_test(tc, test_defaults_are_the_builders);
  tcase_add_test(tc, test_detection_by_distance_and_angle);
  tcase_add_test(tc, test_heal_in_ten_sensor_ticks);
  tcase_add_test(tc, test_partial_heal_and_not_equipped);
  tcase_add_test(tc, test_heal_cancelled);
  tcase_add_test(tc, test_victim_among_many_shapes);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(sar_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
