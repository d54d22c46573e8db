/* SteerForce (reference §4.2, MORSE actuators/steer_force.py) driving the
 * Hummer, its vehicle model (steer_force.c). MORSE's steer_force_testing,
 * leg by leg: force -20 (negative = forward) for 3 s then brake 10 for
 * 1 s ends 8.5 +- 1 m ahead; -40 for 3 s and the brake, 28 +- 1 m; +10
 * (backwards) for 11 s and the brake, back at the start +- 1.5 m; steer -1
 * at force -10 for 10 s turns right by 2.46 +- 0.2 rad. The brake stops
 * the car; without force it slows (damping 0.4). On an ATRV it refuses to
 * start. */
#include <check.h>
#include <math.h>

#include "aerial_support.h"

static void drive(morsim_world *w, double steer, double force, double brake, double seconds) {
  char line[160];
  snprintf(line, sizeof line, "{\"steer\": %.17g, \"force\": %.17g, \"brake\": %.17g}", steer,
           force, brake);
  as_send(w, "robot.steer_force", line);
  as_run(w, seconds);
}

static morsim_world *hummer(void) {
  return rs_world("Hummer", "", "{\"name\": \"robot.steer_force\", \"type\": \"SteerForce\"}", 0);
}

START_TEST(test_morse_legs) {
  morsim_world *w = hummer();
  as_run(w, 0.5);
  morsim_pose p0 = rs_pose(w, "robot");
  ck_assert_double_eq_tol(p0.z, 0.0, 0.01); /* resting on its box */
  drive(w, 0.0, -20.0, 0.0, 3.0);
  double v[3], a[3];
  as_velocity(w, v, a);
  ck_assert_msg(v[0] > 4.5 && v[0] < 5.2, "%.3f m/s after 3 s at force -20", v[0]);
  drive(w, 0.0, 0.0, 10.0, 1.0);
  as_velocity(w, v, a);
  ck_assert_double_eq_tol(hypot(v[0], v[1]), 0.0, 1e-6);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - p0.x - 8.5) < 1.0 && fabs(p.y - p0.y) < 1.0, "leg 1 at (%.3f, %.3f)",
                p.x, p.y);
  drive(w, 0.0, -40.0, 0.0, 3.0);
  drive(w, 0.0, 0.0, 10.0, 2.0);
  p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - p0.x - 28.0) < 1.0 && fabs(p.y - p0.y) < 1.5, "leg 2 at (%.3f, %.3f)",
                p.x, p.y);
  drive(w, 0.0, 10.0, 0.0, 11.0);
  drive(w, 0.0, 0.0, 10.0, 2.0);
  p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - p0.x) < 1.5 && fabs(p.y - p0.y) < 1.0, "back at (%.3f, %.3f)", p.x,
                p.y);
  double yaw0 = p.yaw, y0 = p.y;
  drive(w, -1.0, -10.0, 0.0, 10.0);
  drive(w, 0.0, 0.0, 10.0, 2.0);
  p = rs_pose(w, "robot");
  double turned = atan2(sin(p.yaw - yaw0), cos(p.yaw - yaw0));
  /* -2.46 rad is past -pi/2... and short of -pi: it came round to the right */
  ck_assert_msg(fabs(turned + 2.46) < 0.2, "turned by %.3f rad", turned);
  ck_assert_msg(p.y < y0 - 5, "y %.3f: not turning right", p.y);
  ck_assert_double_eq_tol(p.roll, 0.0, 0.01);
  ck_assert_double_eq_tol(p.pitch, 0.0, 0.01);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_coasts_and_turns_left) {
  morsim_world *w = hummer();
  drive(w, 0.0, -20.0, 0.0, 2.0);
  double v[3], a[3], v2[3];
  as_velocity(w, v, a);
  drive(w, 0.0, 0.0, 0.0, 1.0);
  as_velocity(w, v2, a);
  /* damping 0.4: (1 - 0.4)^1 */
  ck_assert_msg(fabs(v2[0] / v[0] - 0.6) < 0.02, "coasting from %.3f to %.3f m/s", v[0], v2[0]);
  drive(w, 0.3, 0.0, 0.0, 1.0);
  as_velocity(w, v, a);
  ck_assert_msg(a[2] > 0.05, "yaw rate %.3f with steer 0.3", a[2]);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_refuses_another_robot) {
  morsim_world *w = us_world_new(1);
  us_log log = {0};
  ck_assert_int_eq(morsim_world_set_log_callback(w, us_log_fn, &log), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "SteerForce", "robot.steer_force"), 0);
  ck_assert_int_eq(morsim_world_start(w), MORSIM_EINVAL);
  ck_assert_msg(strstr(log.last, "Hummer") && strstr(log.last, "ATRV"), "log: %s", log.last);
  morsim_world_free(w);
}
END_TEST

static Suite *steer_force_suite(void) {
  Suite *s = suite_create("steer_force");
  TCase *tc = tcase_create("drive");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_morse_legs);
  tcase_add_test(tc, test_coasts_and_turns_left);
  tcase_add_test(tc, test_refuses_another_robot);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(steer_force_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
