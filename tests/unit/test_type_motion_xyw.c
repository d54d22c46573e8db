/* MotionXYW (reference §4.2, MORSE actuators/xy_omega.py): forward x,
 * sideways y and turn w in the robot's frame; x = 1 m/s for 1 s moves 1 m,
 * y = -1 m/s for 2 s moves 2 m to the right, x with a turn draws MORSE's
 * arc (its xyw_testing.py figures), Position control moves by x/f per call,
 * and the figures hold at other tick rates. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"
#include "world/world.h"

static morsim_world *xyw_world(double hz, const char *control) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_tick_rate(w, hz), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionXYW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.motion"), 0);
  if (control) ck_assert_int_eq(morsim_object_set_property(w, "robot.motion", "ControlType", control), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

/* What a stream line does: merged into the actuator's record. */
static void send_line(morsim_world *w, const char *name, const char *json) {
  morsim__object *o = morsim__world_find(w, name);
  ck_assert_ptr_nonnull(o);
  morsim__buf err = MORSIM__BUF_INIT;
  ck_assert_int_gt(morsim__object_merge(o, json, strlen(json), &err), 0);
  morsim__buf_free(&err);
}

static morsim_pose pose(morsim_world *w) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  return p;
}

static int ticks(double hz, double s) { return (int)lround(s * hz); }

START_TEST(test_forward_one_metre) {
  static const double hz[] = {60, 120, 30};
  for (int i = 0; i < 3; i++) {
    morsim_world *w = xyw_world(hz[i], NULL);
    morsim_pose p0 = pose(w);
    send_line(w, "robot.motion", "{\"x\": 1.0, \"y\": 0.0, \"w\": 0.0}");
    ck_assert_int_eq(morsim_world_step(w, ticks(hz[i], 1.0)), 0);
    morsim_pose p = pose(w);
    ck_assert_msg(fabs(p.x - 1.0) < 0.01, "x = %.4f after 1 s at 1 m/s (%g Hz)", p.x, hz[i]);
    ck_assert_double_eq_tol(p.y, 0.0, 0.005);
    ck_assert_double_eq_tol(p.z, p0.z, 0.005);
    ck_assert_double_eq_tol(p.yaw, 0.0, 0.005);
    morsim_world_free(w);
  }
}
END_TEST

START_TEST(test_sideways) {
  morsim_world *w = xyw_world(60, NULL);
  send_line(w, "robot.motion", "{\"x\": 0.0, \"y\": -1.0, \"w\": 0.0}");
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  morsim_pose p = pose(w);
  ck_assert_msg(fabs(p.y + 2.0) < 0.02 && fabs(p.x) < 0.01, "(%.4f, %.4f) after 2 s at y = -1",
                p.x, p.y);
  ck_assert_double_eq_tol(p.yaw, 0.0, 0.005);
  /* sideways on a robot turned by pi/2 is along world +x */
  morsim_world_free(w);
}
END_TEST

START_TEST(test_arc) {
  /* MORSE's xyw_testing: x = 1, w = -pi/4 for 2 s ends at (4/pi, -4/pi)
   * facing -pi/2. */
  morsim_world *w = xyw_world(60, NULL);
  send_line(w, "robot.motion", "{\"x\": 1.0, \"y\": 0.0, \"w\": -0.7853981633974483}");
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  morsim_pose p = pose(w);
  ck_assert_msg(fabs(p.x - 4 / M_PI) < 0.02 && fabs(p.y + 4 / M_PI) < 0.02 &&
                    fabs(p.yaw + M_PI / 2) < 0.01,
                "(%.4f, %.4f, yaw %.4f)", p.x, p.y, p.yaw);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_position_control) {
  /* Position: each call moves by x/f, y/f and turns by w/f, kinematically. */
  morsim_world *w = xyw_world(60, "\"Position\"");
  send_line(w, "robot.motion", "{\"x\": 1.0, \"y\": 0.5, \"w\": 0.0}");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  morsim_pose p = pose(w);
  ck_assert_msg(fabs(p.x - 1.0) < 0.01 && fabs(p.y - 0.5) < 0.01, "(%.4f, %.4f)", p.x, p.y);
  send_line(w, "robot.motion", "{\"x\": 0.0, \"y\": 0.0, \"w\": 0.5}");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  p = pose(w);
  ck_assert_msg(fabs(p.yaw - 0.5) < 0.01 && fabs(p.x - 1.0) < 0.01, "yaw %.4f at (%.4f, %.4f)",
                p.yaw, p.x, p.y);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_record_and_properties) {
  morsim_world *w = xyw_world(60, NULL);
  char buf[256];
  int n = morsim_component_get_data(w, "robot.motion", buf, sizeof buf);
  ck_assert_int_gt(n, 0);
  ck_assert_str_eq(buf, "{\"x\": 0.0, \"y\": 0.0, \"w\": 0.0}");
  cJSON *d = cJSON_Parse(buf);
  us_keys_exactly(d, "x,y,w");
  cJSON_Delete(d);
  cJSON *props = us_req_json(w, "2", "2 robot.motion get_properties");
  const cJSON *ct = cJSON_GetObjectItem(cJSON_GetObjectItem(props, "properties"), "ControlType");
  ck_assert_ptr_nonnull(ct);
  ck_assert_str_eq(cJSON_GetArrayItem(ct, 0)->valuestring, "Velocity");
  ck_assert_str_eq(cJSON_GetArrayItem(ct, 3)->valuestring, "_type");
  cJSON_Delete(props);
  /* MORSE's MotionXYW has no services of its own */
  const char *a = us_req(w, "3 robot.motion set_speed [1, 0, 0]");
  ck_assert_msg(strstr(a, "3 FAILED") == a, "%s", a);
  morsim_world_free(w);
}
END_TEST

static Suite *motion_xyw_suite(void) {
  Suite *s = suite_create("motion_xyw");
  TCase *tc = tcase_create("driving");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_forward_one_metre);
  tcase_add_test(tc, test_sideways);
  tcase_add_test(tc, test_arc);
  tcase_add_test(tc, test_position_control);
  tcase_add_test(tc, test_record_and_properties);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(motion_xyw_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
