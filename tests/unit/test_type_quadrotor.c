/* Quadrotor (reference §4.4): a 2 kg dynamic body with its gravity, a
 * 0.70 x 0.70 x 0.20 box standing on its origin; its inertia is the box's
 * (morsim__body_inertia: m (y^2 + z^2) / 12 = 0.0883, 0.0883, 0.1633).
 * It falls without an actuator and rests on the ground at z = 0; a
 * ForceTorque of 2 * 9.81 N up holds it in the air; 24 N lifts it at
 * 2.19 m/s^2. */
#include <check.h>
#include <math.h>

#include "aerial_support.h"

START_TEST(test_body) {
  morsim_world *w = rs_world("Quadrotor", "\"translate\": [0, 0, 2]", "", 0);
  morsim__object *o = morsim__world_find(w, "robot");
  ck_assert_double_eq(morsim__body_mass(o->body), 2.0);
  double I[9];
  morsim__body_inertia(o->body, I);
  ck_assert_double_eq_tol(I[0], 2.0 * (0.49 + 0.04) / 12, 1e-12);
  ck_assert_double_eq_tol(I[4], 2.0 * (0.49 + 0.04) / 12, 1e-12);
  ck_assert_double_eq_tol(I[8], 2.0 * (0.49 + 0.49) / 12, 1e-12);
  ck_assert_double_eq_tol(I[1], 0.0, 1e-15);
  as_run(w, 2.0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").z, 0.0, 0.01);
  cJSON *answer;
  const cJSON *props = rs_properties(w, &answer);
  us_keys_exactly(props, "NoGravity,GroundRobot");
  ck_assert(cJSON_IsFalse(rs_prop_value(props, "NoGravity")));
  cJSON_Delete(answer);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_force_torque_holds_and_lifts) {
  morsim_world *w = rs_world("Quadrotor", "\"translate\": [0, 0, 2]",
                             "{\"name\": \"robot.ft\", \"type\": \"ForceTorque\"}", 0);
  as_send(w, "robot.ft", "{\"force\": [0.0, 0.0, 19.62]}");
  as_run(w, 1.0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").z, 2.0, 1e-3);
  as_send(w, "robot.ft", "{\"force\": [0.0, 0.0, 24.0]}");
  as_run(w, 1.0);
  double z = rs_pose(w, "robot").z;
  /* (24 - 19.62) / 2 = 2.19 m/s^2 for 1 s: 1.095 m, less the damping */
  ck_assert_msg(fabs(z - 2.0 - 1.095) < 0.03, "rose %.3f m", z - 2.0);
  morsim_world_free(w);
}
END_TEST

static Suite *quadrotor_suite(void) {
  Suite *s = suite_create("quadrotor");
  TCase *tc = tcase_create("body");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_body);
  tcase_add_test(tc, test_force_torque_holds_and_lifts);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(quadrotor_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
