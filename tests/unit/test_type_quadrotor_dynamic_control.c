/* QuadrotorDynamicControl (reference §4.2, MORSE actuators/
 * quadrotor_dynamic_control.py) on a 2 kg Quadrotor: four motors at w
 * rad/s give 4 b w^2 of thrust (b = 9.169e-6 N s^2): w = 731.4 rad/s holds
 * the 19.62 N weight; in '+' speeding up motor 4 and slowing motor 2 rolls
 * it positively (tx = bl (w4^2 - w2^2)); motors 2 and 4 faster than 1 and
 * 3 turn it counter-clockwise (tz = d (w2^2 + w4^2 - w1^2 - w3^2)); an
 * unknown Configuration refuses to start. */
#include <check.h>
#include <math.h>

#include "aerial_support.h"

static morsim_world *quad(const char *props, int rc) {
  char comp[512];
  snprintf(comp, sizeof comp,
           "{\"name\": \"robot.motors\", \"type\": \"QuadrotorDynamicControl\"%s}", props);
  return rs_world("Quadrotor", "\"translate\": [0, 0, 5]", comp, rc);
}

START_TEST(test_hover_and_record) {
  morsim_world *w = quad("", 0);
  char buf[256];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.motors", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "{\"engines\": [0.0, 0.0, 0.0, 0.0]}");
  double hover = sqrt(2.0 * 9.81 / (4 * 9.169e-06));
  snprintf(buf, sizeof buf, "{\"engines\": [%.17g, %.17g, %.17g, %.17g]}", hover, hover, hover, hover);
  as_send(w, "robot.motors", buf);
  as_run(w, 2.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_double_eq_tol(p.z, 5.0, 1e-3);
  ck_assert_double_eq_tol(p.roll, 0.0, 1e-9);
  ck_assert_double_eq_tol(p.yaw, 0.0, 1e-9);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_torques) {
  morsim_world *w = quad("", 0);
  as_send(w, "robot.motors", "{\"engines\": [700.0, 650.0, 700.0, 750.0]}");
  as_run(w, 0.2);
  double v[3], a[3];
  as_velocity(w, v, a);
  /* tx = b l (750^2 - 650^2) = 0.2311 N m over 0.0883 kg m^2: 2.616 rad/s^2
   * for 0.2 s (less the damping); the drag's tz = d (650^2 + 750^2 - 2
   * 700^2) = 0.0012 N m over 0.1633 */
  ck_assert_msg(fabs(a[0] - 0.523) < 0.01 && fabs(a[2] - 0.00147) < 2e-4,
                "w = (%.4f, %.4f, %.5f)", a[0], a[1], a[2]);
  morsim_world_free(w);
  w = quad("", 0);
  as_send(w, "robot.motors", "{\"engines\": [600.0, 800.0, 600.0, 800.0]}");
  as_run(w, 0.5);
  as_velocity(w, v, a);
  ck_assert_msg(a[2] > 0.01 && fabs(a[0]) < 1e-6 && fabs(a[1]) < 1e-6, "w = (%g, %g, %g)", a[0],
                a[1], a[2]);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_bad_configuration) {
  ck_assert_ptr_null(quad(", \"properties\": {\"Configuration\": \"*\"}", MORSIM_EINVAL));
  morsim_world *w = quad(", \"properties\": {\"Configuration\": \"x\"}", 0);
  morsim_world_free(w);
}
END_TEST

static Suite *quadrotor_dynamic_control_suite(void) {
  Suite *s = suite_create("quadrotor_dynamic_control");
  TCase *tc = tcase_create("motors");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_hover_and_record);
  tcase_add_test(tc, test_torques);
  tcase_add_test(tc, test_bad_configuration);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(quadrotor_dynamic_control_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
