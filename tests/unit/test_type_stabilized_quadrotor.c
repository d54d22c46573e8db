/* StabilizedQuadrotor (reference §4.2, MORSE actuators/
 * stabilized_quadrotor.py) on a QUAD2012 (no body). MORSE's
 * stabilized_quadrirotor_testing: h_c = 10 reaches z = 10 within 0.2 m in
 * 3 s; theta_c = 0.1 accelerates along +x (0.4 m after 1 s, 1.4 m more in
 * the next, then 2 m/s with theta_c back to 0), phi_c = 0.1 along -y; psi_c = 0.1 turns by -0.69 rad per
 * second; set_cons adds psi; stop (broken in MORSE) stops the robot where
 * it is, level, at its altitude. */
#include <check.h>
#include <math.h>

#include "aerial_support.h"

static morsim_world *quad(void) {
  return rs_world("QUAD2012", "",
                  "{\"name\": \"robot.motion\", \"type\": \"StabilizedQuadrotor\", "
                  "\"services\": true}",
                  0);
}

static void cons(morsim_world *w, double theta, double phi, double psi, double h) {
  char line[256];
  snprintf(line, sizeof line, "{\"theta_c\": %.17g, \"phi_c\": %.17g, \"psi_c\": %.17g, \"h_c\": %.17g}",
           theta, phi, psi, h);
  as_send(w, "robot.motion", line);
}

START_TEST(test_altitude_and_theta) {
  morsim_world *w = quad();
  ck_assert_ptr_null(morsim__world_find(w, "robot")->body);
  cons(w, 0, 0, 0, 10);
  as_run(w, 3.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.z - 10) < 0.2 && fabs(p.x) < 0.2 && fabs(p.y) < 0.2,
                "(%.3f, %.3f, %.3f) after 3 s", p.x, p.y, p.z);
  cons(w, 0.1, 0, 0, 10);
  as_run(w, 1.0);
  morsim_pose p1 = rs_pose(w, "robot");
  ck_assert_msg(fabs(p1.x - 0.4) < 0.2 && fabs(p1.z - 10) < 0.2, "x %.3f z %.3f", p1.x, p1.z);
  ck_assert_double_eq_tol(p1.pitch, 0.1, 0.1);
  ck_assert_double_eq_tol(p1.roll, 0.0, 1e-12);
  as_run(w, 1.0);
  morsim_pose p2 = rs_pose(w, "robot");
  ck_assert_msg(fabs(p2.x - 1.8) < 0.2, "x %.3f after 2 s of theta_c", p2.x);
  /* theta_c back to 0: constant speed, 2.0 m/s once the pitch filter has
   * settled (MORSE's test reads 4.0 and 6.2 within 0.2, 2.2 m/s: its
   * wall-clock sleeps ran a little long; the model is the same) */
  cons(w, 0, 0, 0, 10);
  as_run(w, 1.0);
  morsim_pose p3 = rs_pose(w, "robot");
  ck_assert_msg(fabs(p3.x - 3.8) < 0.1, "x %.3f", p3.x);
  ck_assert_double_eq_tol(p3.pitch, 0.0, 0.1);
  as_run(w, 1.0);
  morsim_pose p4 = rs_pose(w, "robot");
  ck_assert_msg(fabs(p4.x - p3.x - 2.0) < 0.05, "%.3f m in the 4th second", p4.x - p3.x);
  ck_assert_double_eq_tol(p4.pitch, 0.0, 1e-3);
  /* stop: no more speed, level, at its altitude */
  US_REQ_EQ(w, "s robot.motion stop", "s SUCCESS\n");
  as_run(w, 0.2);
  morsim_pose a = rs_pose(w, "robot");
  as_run(w, 1.0);
  morsim_pose b = rs_pose(w, "robot");
  ck_assert_msg(fabs(b.x - a.x) < 1e-3 && fabs(b.y - a.y) < 1e-3 && fabs(b.z - 10) < 0.05,
                "moved from (%.3f, %.3f, %.3f) to (%.3f, %.3f, %.3f) after stop", a.x, a.y, a.z,
                b.x, b.y, b.z);
  ck_assert_double_eq_tol(b.pitch, 0.0, 1e-6);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_phi_moves_along_minus_y) {
  morsim_world *w = quad();
  cons(w, 0, 0, 0, 10);
  as_run(w, 3.0);
  cons(w, 0, 0.1, 0, 10);
  as_run(w, 1.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.y + 0.4) < 0.2 && fabs(p.x) < 0.2, "(%.3f, %.3f)", p.x, p.y);
  ck_assert_double_eq_tol(p.roll, 0.1, 0.1);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_psi_and_set_cons) {
  morsim_world *w = quad();
  US_REQ_EQ(w, "c robot.motion set_cons [0.0, 0.0, 0.0, 12.0]", "c SUCCESS\n");
  as_run(w, 3.0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").z, 12.0, 0.2);
  /* psi is added: 0.1 turns by -0.69 rad a second */
  US_REQ_EQ(w, "c robot.motion set_cons [0.0, 0.0, 0.1, 12.0]", "c SUCCESS\n");
  as_run(w, 1.0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").yaw, -0.69, 0.1);
  as_run(w, 1.0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").yaw, -1.38, 0.1);
  /* adding -0.1 brings psi_c back to 0: the yaw stays */
  US_REQ_EQ(w, "c robot.motion set_cons [0.0, 0.0, -0.1, 12.0]", "c SUCCESS\n");
  char buf[256];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.motion", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "{\"theta_c\": 0.0, \"phi_c\": 0.0, \"psi_c\": 0.0, \"h_c\": 12.0}");
  as_run(w, 1.0);
  double y0 = rs_pose(w, "robot").yaw;
  as_run(w, 1.0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").yaw, y0, 0.01);
  ck_assert_double_eq_tol(y0, -1.38, 0.2);
  morsim_world_free(w);
}
END_TEST

static Suite *stabilized_quadrotor_suite(void) {
  Suite *s = suite_create("stabilized_quadrotor");
  TCase *tc = tcase_create("flight");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_altitude_and_theta);
  tcase_add_test(tc, test_phi_moves_along_minus_y);
  tcase_add_test(tc, test_psi_and_set_cons);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(stabilized_quadrotor_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
