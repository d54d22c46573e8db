/* Destination (reference §4.2, MORSE actuators/destination.py): straight
 * to the goal at Speed without turning, status "Transit" then "Stop"
 * within Tolerance; correct in any heading (MORSE applied the world
 * direction as a local velocity: a robot turned by pi/2 went elsewhere);
 * Position control; the goal starts at the actuator; MORSE's properties. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"
#include "world/world.h"

static morsim_world *dest_world(double yaw, const char *control, const char *speed) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  morsim_pose at = {0, 0, 0.1, 0, 0, yaw};
  ck_assert_int_eq(morsim_object_set_pose(w, "robot", &at), 0);
  ck_assert_int_eq(morsim_component_add(w, "Destination", "robot.dest"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.dest"), 0);
  if (control) ck_assert_int_eq(morsim_object_set_property(w, "robot.dest", "ControlType", control), 0);
  if (speed) ck_assert_int_eq(morsim_object_set_property(w, "robot.dest", "Speed", speed), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

static void send_goal(morsim_world *w, double x, double y, double z) {
  char line[128];
  snprintf(line, sizeof line, "{\"x\": %.17g, \"y\": %.17g, \"z\": %.17g}", x, y, z);
  morsim__object *o = morsim__world_find(w, "robot.dest");
  morsim__buf err = MORSIM__BUF_INIT;
  ck_assert_int_eq(morsim__object_merge(o, line, strlen(line), &err), 3);
  morsim__buf_free(&err);
}

static morsim_pose robot_pose(morsim_world *w) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  return p;
}

static const char *status(morsim_world *w) {
  static char s[64];
  const char *a = us_req(w, "s robot.dest get_status");
  ck_assert_msg(sscanf(a, "s SUCCESS \"%63[^\"]\"", s) == 1, "%s", a);
  return s;
}

/* Steps until the status is "Stop" (at most `max` ticks): the ticks taken. */
static int run_to_stop(morsim_world *w, int max) {
  for (int t = 1; t <= max; t++) {
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    if (strcmp(status(w), "Stop") == 0) return t;
  }
  return -1;
}

static void reaches_5_3(const char *control) {
  static const double yaws[] = {M_PI / 2, 0.0, -2.5, M_PI};
  for (int i = 0; i < 4; i++) {
    morsim_world *w = dest_world(yaws[i], control, NULL);
    ck_assert_str_eq(status(w), "Stop");
    send_goal(w, 5.0, 3.0, 0.1);
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    ck_assert_str_eq(status(w), "Transit");
    int t = run_to_stop(w, 600);
    morsim_pose p = robot_pose(w);
    /* sqrt(34) - 0.5 m at 5 m/s: a little over one second */
    ck_assert_msg(t > 0 && t < 90, "%s, yaw %g: no Stop after %d ticks, at (%.3f, %.3f)",
                  control ? control : "Velocity", yaws[i], t, p.x, p.y);
    double d = hypot(p.x - 5.0, p.y - 3.0);
    ck_assert_msg(d <= 0.5 + 0.02, "%s, yaw %g: stopped at (%.3f, %.3f), %.3f m from the goal",
                  control ? control : "Velocity", yaws[i], p.x, p.y, d);
    /* straight there: on the line from the start, without turning */
    ck_assert_msg(fabs(p.x * 3.0 - p.y * 5.0) < 0.1, "off the line: (%.3f, %.3f)", p.x, p.y);
    ck_assert_double_eq_tol(morsim__angle_normalize(p.yaw - yaws[i]), 0.0, 0.01);
    /* and it stays stopped */
    ck_assert_int_eq(morsim_world_step(w, 60), 0);
    morsim_pose q = robot_pose(w);
    ck_assert_msg(hypot(q.x - p.x, q.y - p.y) < 0.1, "moved on from (%.3f, %.3f) to (%.3f, %.3f)",
                  p.x, p.y, q.x, q.y);
    ck_assert_str_eq(status(w), "Stop");
    morsim_world_free(w);
  }
}

START_TEST(test_reaches_goal_in_any_heading) { reaches_5_3(NULL); }
END_TEST

START_TEST(test_position_control_in_any_heading) { reaches_5_3("\"Position\""); }
END_TEST

START_TEST(test_speed) {
  /* MORSE's destination_testing: 2 m/s for 3 s covers 6 m */
  morsim_world *w = dest_world(0.7, NULL, "2.0");
  send_goal(w, -10.0, 0.0, 0.1);
  ck_assert_int_eq(morsim_world_step(w, 180), 0);
  morsim_pose p = robot_pose(w);
  ck_assert_msg(fabs(p.x + 6.0) < 0.1 && fabs(p.y) < 0.05, "(%.3f, %.3f) after 3 s at 2 m/s", p.x,
                p.y);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_goal_starts_here_and_properties) {
  morsim_world *w = dest_world(0, NULL, NULL);
  char buf[256];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.dest", buf, sizeof buf), 0);
  cJSON *d = cJSON_Parse(buf);
  us_keys_exactly(d, "x,y,z");
  ck_assert_double_eq_tol(us_num(d, "z"), 0.1, 1e-9);
  cJSON_Delete(d);
  /* not asked to move: nothing moves */
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_str_eq(status(w), "Stop");
  cJSON *props = us_req_json(w, "p", "p robot.dest get_properties");
  const cJSON *pr = cJSON_GetObjectItem(props, "properties");
  us_keys_exactly(pr, "Tolerance,Speed,ControlType,RemainAtDestination");
  const cJSON *tol = cJSON_GetObjectItem(pr, "Tolerance");
  ck_assert_double_eq(cJSON_GetArrayItem(tol, 0)->valuedouble, 0.5);
  ck_assert_str_eq(cJSON_GetArrayItem(tol, 1)->valuestring, ""); /* MORSE declared no type */
  ck_assert_str_eq(cJSON_GetArrayItem(tol, 2)->valuestring, "(no documentation available yet)");
  ck_assert_str_eq(cJSON_GetArrayItem(tol, 3)->valuestring, "_tolerance");
  ck_assert_double_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(pr, "Speed"), 0)->valuedouble, 5.0);
  const cJSON *rad = cJSON_GetObjectItem(pr, "RemainAtDestination");
  ck_assert(cJSON_IsFalse(cJSON_GetArrayItem(rad, 0)));
  ck_assert_str_eq(cJSON_GetArrayItem(rad, 1)->valuestring, "bool");
  cJSON_Delete(props);
  morsim_world_free(w);
}
END_TEST

static Suite *destination_suite(void) {
  Suite *s = suite_create("destination");
  TCase *tc = tcase_create("moving");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_reaches_goal_in_any_heading);
  tcase_add_test(tc, test_position_control_in_any_heading);
  tcase_add_test(tc, test_speed);
  tcase_add_test(tc, test_goal_starts_here_and_properties);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(destination_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
