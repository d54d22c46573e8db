/* ExternalForce (reference §4.2, MORSE actuators/external_force.py): a
 * world-frame force and torque every tick. MORSE's external_force_testing:
 * two 20 kg ATRVs pushed by 100 N, one against a -30 N wind, which lowers
 * its acceleration by 30 / 20 = 1.5 m/s^2 (4.8 against 3.3 in MORSE); the
 * robots fly with NoGravity here, so nothing but the wind differs. The
 * force is the world's whatever the robot's heading. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"
#include "world/world.h"

static void add_flyer(morsim_world *w, const char *name, double y, double yaw) {
  char c[64];
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", name), 0);
  morsim_pose at = {0, y, 2.0, 0, 0, yaw};
  ck_assert_int_eq(morsim_object_set_pose(w, name, &at), 0);
  ck_assert_int_eq(morsim_object_set_property(w, name, "NoGravity", "true"), 0);
  snprintf(c, sizeof c, "%s.force", name);
  ck_assert_int_eq(morsim_component_add(w, "ForceTorque", c), 0);
  snprintf(c, sizeof c, "%s.wind", name);
  ck_assert_int_eq(morsim_component_add(w, "ExternalForce", c), 0);
}

static void send_line(morsim_world *w, const char *name, const char *json) {
  morsim__object *o = morsim__world_find(w, name);
  ck_assert_ptr_nonnull(o);
  morsim__buf err = MORSIM__BUF_INIT;
  ck_assert_int_gt(morsim__object_merge(o, json, strlen(json), &err), 0);
  morsim__buf_free(&err);
}

static double vx(morsim_world *w, const char *robot) {
  double lin[3], ang[3];
  morsim__body_get_velocity(morsim__world_find(w, robot)->body, lin, ang);
  return lin[0];
}

START_TEST(test_wind_lowers_acceleration) {
  morsim_world *w = us_world_new(1);
  add_flyer(w, "ref", 0.0, 0.0);
  add_flyer(w, "robot", 5.0, 0.0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  send_line(w, "ref.force", "{\"force\": [100.0, 0.0, 0.0]}");
  send_line(w, "robot.force", "{\"force\": [100.0, 0.0, 0.0]}");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  double r1 = vx(w, "ref"), v1 = vx(w, "robot");
  ck_assert_double_eq_tol(r1, v1, 1e-9);
  ck_assert_msg(fabs(r1 - 5.0) < 0.1, "vx %.4f after 1 s at 5 m/s^2", r1);
  send_line(w, "robot.wind", "{\"force\": [-30.0, 0.0, 0.0]}");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  double r2 = vx(w, "ref"), v2 = vx(w, "robot");
  double a_ref = r2 - r1, a = v2 - v1; /* over 1 s */
  /* 1.5 m/s^2, less the ATRV's damping (ln(1 / 0.975) = 0.025 per
   * second) of the 0.75 m/s the wind took off on average */
  ck_assert_msg(fabs((a_ref - a) - 1.5) < 0.025, "acceleration %.4f against %.4f m/s^2: %.4f less",
                a, a_ref, a_ref - a);
  ck_assert_msg(a > 3.0 && a_ref > 4.5, "accelerations %.4f and %.4f", a, a_ref);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_world_frame) {
  /* a robot turned by pi/2 is pushed along world x all the same, and a
   * world torque about z spins it */
  morsim_world *w = us_world_new(1);
  add_flyer(w, "robot", 0.0, M_PI / 2);
  ck_assert_int_eq(morsim_world_start(w), 0);
  send_line(w, "robot.wind", "{\"force\": [20.0, 0.0, 0.0], \"torque\": [0.0, 0.0, -3.0]}");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  double lin[3], ang[3];
  morsim__body_get_velocity(morsim__world_find(w, "robot")->body, lin, ang);
  ck_assert_msg(fabs(lin[0] - 1.0) < 0.03 && fabs(lin[1]) < 1e-6, "v = (%g, %g, %g)", lin[0],
                lin[1], lin[2]);
  ck_assert_msg(ang[2] < -0.1, "w_z = %g", ang[2]);
  char buf[256];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.wind", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "{\"force\": [20.0, 0.0, 0.0], \"torque\": [0.0, 0.0, -3.0]}");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_same_push_at_any_tick_rate) {
  /* The 60 Hz actuator's force lasts until it runs again: in a 120 Hz
   * world it pushes on both ticks of its period, in a 30 Hz one (two
   * physics substeps a tick) on both substeps. 20 N on 20 kg for 1 s. */
  static const double hz[] = {60, 120, 30, 240, 10};
  for (int i = 0; i < 5; i++) {
    morsim_world *w = us_world_new(1);
    ck_assert_int_eq(morsim_world_set_tick_rate(w, hz[i]), 0);
    add_flyer(w, "robot", 0.0, 0.0);
    ck_assert_int_eq(morsim_world_start(w), 0);
    send_line(w, "robot.wind", "{\"force\": [20.0, 0.0, 0.0]}");
    ck_assert_int_eq(morsim_world_step(w, (int)hz[i]), 0);
    double v = vx(w, "robot");
    ck_assert_msg(fabs(v - 1.0) < 0.02, "vx %.4f after 1 s of 1 m/s^2 in a %g Hz world", v, hz[i]);
    /* two actuators' forces add: the ForceTorque against the wind */
    send_line(w, "robot.force", "{\"force\": [-20.0, 0.0, 0.0]}");
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    double v0 = vx(w, "robot");
    ck_assert_int_eq(morsim_world_step(w, (int)hz[i]), 0);
    ck_assert_msg(fabs(vx(w, "robot") - v0) < 0.03, "%g Hz: vx %.4f then %.4f with no net force",
                  hz[i], v0, vx(w, "robot"));
    morsim_world_free(w);
  }
}
END_TEST

static Suite *external_force_suite(void) {
  Suite *s = suite_create("external_force");
  TCase *tc = tcase_create("forces");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_wind_lowers_acceleration);
  tcase_add_test(tc, test_world_frame);
  tcase_add_test(tc, test_same_push_at_any_tick_rate);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(external_force_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
