/* Drag (reference §4.2, MORSE actuators/drag.py): -sign(v) v^2 c on each
 * axis of the robot's frame, from the robot's velocity. MORSE's
 * drag_testing pushes two ATRVs with 100 N, one with DragCoeffX = 1: the
 * dragged one is slower by what that force gives (integrated here tick by
 * tick, with the ATRV's damping, which both share). Its properties, with
 * MORSE's run-together type text. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"
#include "world/world.h"

static void add_flyer(morsim_world *w, const char *name, double x, double yaw, int drag) {
  char c[64];
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", name), 0);
  morsim_pose at = {x, 0, 2.0, 0, 0, yaw};
  ck_assert_int_eq(morsim_object_set_pose(w, name, &at), 0);
  ck_assert_int_eq(morsim_object_set_property(w, name, "NoGravity", "true"), 0);
  snprintf(c, sizeof c, "%s.force", name);
  ck_assert_int_eq(morsim_component_add(w, "ForceTorque", c), 0);
  if (drag) {
    snprintf(c, sizeof c, "%s.drag", name);
    ck_assert_int_eq(morsim_component_add(w, "Drag", c), 0);
    ck_assert_int_eq(morsim_component_add_service(w, c), 0);
    ck_assert_int_eq(morsim_object_set_property(w, c, "DragCoeffX", "1.0"), 0);
  }
}

static void send_line(morsim_world *w, const char *name, const char *json) {
  morsim__object *o = morsim__world_find(w, name);
  morsim__buf err = MORSIM__BUF_INIT;
  ck_assert_int_gt(morsim__object_merge(o, json, strlen(json), &err), 0);
  morsim__buf_free(&err);
}

static void velocity(morsim_world *w, const char *robot, double lin[3]) {
  double ang[3];
  morsim__body_get_velocity(morsim__world_find(w, robot)->body, lin, ang);
}

START_TEST(test_drag_slows) {
  /* side by side, 5 m apart, both heading along world y (yaw pi/2): the
   * drag is along the robot's own x all the same */
  morsim_world *w = us_world_new(1);
  add_flyer(w, "ref", 0.0, M_PI / 2, 0);
  add_flyer(w, "robot", 5.0, M_PI / 2, 1);
  ck_assert_int_eq(morsim_world_start(w), 0);
  send_line(w, "ref.force", "{\"force\": [100.0, 0.0, 0.0]}");
  send_line(w, "robot.force", "{\"force\": [100.0, 0.0, 0.0]}");
  /* the model: per tick v += (F - c v|v|) / m dt after the damping
   * (1 - 0.025)^dt, the drag from the velocity at the tick's start */
  const double dt = 1.0 / 60, m = 20.0, k = pow(1.0 - 0.025, dt);
  double vm = 0.0, vr = 0.0;
  for (int i = 0; i < 120; i++) {
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    vm = vm * k + (100.0 - vm * fabs(vm)) / m * dt;
    vr = vr * k + 100.0 / m * dt;
  }
  double ref[3], v[3];
  velocity(w, "ref", ref);
  velocity(w, "robot", v);
  ck_assert_msg(fabs(ref[1] - vr) < 1e-6, "reference: %.5f m/s, model %.5f", ref[1], vr);
  ck_assert_msg(fabs(v[1] - vm) < 1e-3, "dragged: %.5f m/s, model %.5f", v[1], vm);
  ck_assert_msg(ref[1] - v[1] > 2.0, "drag took only %.4f m/s off in 2 s", ref[1] - v[1]);
  ck_assert_double_eq_tol(v[0], 0.0, 1e-6);
  /* MORSE's figure for the dragged robot after 2 s, within its test's
   * delta: 7.5 m/s (its reference, 10 m/s, did not show the damping its
   * 4.8 m/s^2 acceleration did; here the reference is at 9.75) */
  ck_assert_msg(fabs(v[1] - 7.5) < 0.2, "%.3f m/s after 2 s", v[1]);
  /* the force stops: the drag brakes the robot, the reference coasts */
  send_line(w, "ref.force", "{\"force\": [0.0, 0.0, 0.0]}");
  send_line(w, "robot.force", "{\"force\": [0.0, 0.0, 0.0]}");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  double v2[3];
  velocity(w, "robot", v2);
  ck_assert_msg(v2[1] < v[1] - 1.0, "%.4f m/s a second after %.4f", v2[1], v[1]);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_properties) {
  morsim_world *w = us_world_new(1);
  add_flyer(w, "robot", 0.0, 0.0, 1);
  ck_assert_int_eq(morsim_world_start(w), 0);
  cJSON *props = us_req_json(w, "p", "p robot.drag get_properties");
  const cJSON *pr = cJSON_GetObjectItem(props, "properties");
  us_keys_exactly(pr, "DragCoeffX,DragCoeffY,DragCoeffZ");
  ck_assert_str_eq(pr->child->string, "DragCoeffX");
  const cJSON *y = cJSON_GetObjectItem(pr, "DragCoeffY");
  ck_assert_double_eq(cJSON_GetArrayItem(y, 0)->valuedouble, 0.09);
  ck_assert_str_eq(cJSON_GetArrayItem(y, 1)->valuestring,
                   "floatAn aggregated value to scale the drag force on Y robot axis");
  ck_assert_str_eq(cJSON_GetArrayItem(y, 2)->valuestring, "(no documentation available yet)");
  ck_assert_str_eq(cJSON_GetArrayItem(y, 3)->valuestring, "_drag_coeff_y");
  ck_assert_double_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(pr, "DragCoeffX"), 0)->valuedouble, 1.0);
  ck_assert_double_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(pr, "DragCoeffZ"), 0)->valuedouble, 0.5);
  cJSON_Delete(props);
  char buf[64];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.drag", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "{}");
  morsim_world_free(w);
}
END_TEST

static Suite *drag_suite(void) {
  Suite *s = suite_create("drag");
  TCase *tc = tcase_create("drag");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_drag_slows);
  tcase_add_test(tc, test_properties);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(drag_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
