/* Hummer (reference §4.4): a 10 kg GroundRobot car, one box of MORSE's
 * 5.50 x 2.66 x 1.90 m standing on its origin, damping 0.4 / 0.0, x
 * forward (MORSE's pointed along its local y; doc/compatibility.md). It
 * rests at z = 0 at yaw 0; a MotionVW drives it as any ground robot;
 * SteerForce is its vehicle (test_type_steer_force.c). */
#include <check.h>
#include <math.h>

#include "aerial_support.h"

START_TEST(test_body_and_properties) {
  const morsim__type *t = rs_type("Hummer");
  ck_assert_double_eq(t->robot->body.mass, 10.0);
  ck_assert_double_eq(t->robot->body.lin_damping, 0.4);
  ck_assert(t->robot->ground_robot);
  morsim_world *w = rs_world("Hummer", "", "", 0);
  as_run(w, 1.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_double_eq_tol(p.z, 0.0, 0.005);
  ck_assert_double_eq_tol(p.yaw, 0.0, 1e-9);
  cJSON *answer;
  const cJSON *props = rs_properties(w, &answer);
  us_keys_exactly(props, "NoGravity,GroundRobot");
  ck_assert(cJSON_IsTrue(rs_prop_value(props, "GroundRobot")));
  cJSON_Delete(answer);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_motion_vw_drives_it) {
  morsim_world *w = rs_world("Hummer", "", "{\"name\": \"robot.motion\", \"type\": \"MotionVW\"}", 0);
  as_send(w, "robot.motion", "{\"v\": 2.0, \"w\": 0.0}");
  as_run(w, 2.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - 4.0) < 0.1 && fabs(p.y) < 1e-3, "(%.3f, %.6f)", p.x, p.y);
  morsim_world_free(w);
}
END_TEST

static Suite *hummer_suite(void) {
  Suite *s = suite_create("hummer");
  TCase *tc = tcase_create("body");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_body_and_properties);
  tcase_add_test(tc, test_motion_vw_drives_it);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(hummer_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
