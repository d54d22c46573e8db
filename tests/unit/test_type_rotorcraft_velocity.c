/* RotorcraftVelocity (reference §4.2, MORSE actuators/
 * rotorcraft_velocity.py) on a 2 kg Quadrotor: it hovers at zero command;
 * setvel (broken in MORSE) sets the command and answers true, and bare
 * SUCCESS (false) when the velocity is already there; the Quadrotor
 * reaches (1.0, 0.5, 0.2) m/s within 0.1 m/s in 15 s (MORSE's gains: a
 * time constant of about 4.5 s horizontally), at yaw 0; the same command
 * at yaw pi/2 flies along the robot's heading; vyaw 0.5 turns it the
 * negative way (MORSE's sign). */
#include <check.h>
#include <math.h>

#include "aerial_support.h"

static morsim_world *quad(double yaw) {
  char extra[128];
  snprintf(extra, sizeof extra, "\"translate\": [0, 0, 5], \"rotate\": [0, 0, %.17g]", yaw);
  return rs_world("Quadrotor", extra,
                  "{\"name\": \"robot.motion\", \"type\": \"RotorcraftVelocity\", "
                  "\"services\": true}",
                  0);
}

START_TEST(test_hovers) {
  morsim_world *w = quad(0);
  as_run(w, 3.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x) < 1e-3 && fabs(p.y) < 1e-3 && fabs(p.z - 5) < 0.01, "(%g, %g, %g)", p.x,
                p.y, p.z);
  US_REQ_EQ(w, "v robot.motion setvel [0.0, 0.0, 0.0, 0.0]", "v SUCCESS\n");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_setvel_reaches_the_velocity) {
  morsim_world *w = quad(0);
  US_REQ_EQ(w, "v robot.motion setvel [1.0, 0.5, 0.2, 0.0]", "v SUCCESS true\n");
  as_run(w, 15.0);
  double v[3], a[3];
  as_velocity(w, v, a);
  ck_assert_msg(fabs(v[0] - 1.0) < 0.1 && fabs(v[1] - 0.5) < 0.1 && fabs(v[2] - 0.2) < 0.02,
                "v = (%.3f, %.3f, %.3f) after 15 s", v[0], v[1], v[2]);
  ck_assert_double_eq_tol(rs_pose(w, "robot").yaw, 0.0, 0.01);
  /* there within 0.2 m/s: false, nothing changes */
  US_REQ_EQ(w, "v robot.motion setvel [1.0, 0.5, 0.2, 0.0, 0.2]", "v SUCCESS\n");
  char buf[256];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.motion", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "{\"vx\": 1.0, \"vy\": 0.5, \"vz\": 0.2, \"vyaw\": 0.0, \"tolerance\": 0.1}");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_command_turns_with_yaw) {
  morsim_world *w = quad(M_PI / 2);
  as_send(w, "robot.motion", "{\"vx\": 1.0}");
  as_run(w, 15.0);
  double v[3], a[3];
  as_velocity(w, v, a);
  ck_assert_msg(fabs(v[0]) < 0.1 && fabs(v[1] - 1.0) < 0.1, "v = (%.3f, %.3f, %.3f)", v[0], v[1],
                v[2]);
  ck_assert_double_eq_tol(rs_pose(w, "robot").yaw, M_PI / 2, 0.01);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_vyaw_turns_negatively) {
  morsim_world *w = quad(0);
  as_send(w, "robot.motion", "{\"vyaw\": 0.5}");
  as_run(w, 2.0);
  double y1 = rs_pose(w, "robot").yaw;
  as_run(w, 2.0);
  double y2 = rs_pose(w, "robot").yaw;
  ck_assert_msg(y1 < -0.1 && y2 < y1 - 0.3, "yaw %.3f then %.3f", y1, y2);
  ck_assert_double_eq_tol(rs_pose(w, "robot").z, 5.0, 0.05);
  morsim_world_free(w);
}
END_TEST

static Suite *rotorcraft_velocity_suite(void) {
  Suite *s = suite_create("rotorcraft_velocity");
  TCase *tc = tcase_create("flight");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_hovers);
  tcase_add_test(tc, test_setvel_reaches_the_velocity);
  tcase_add_test(tc, test_command_turns_with_yaw);
  tcase_add_test(tc, test_vyaw_turns_negatively);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(rotorcraft_velocity_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
