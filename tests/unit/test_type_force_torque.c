/* ForceTorque (reference §4.2, MORSE actuators/force_torque.py): a force
 * and torque on the robot every tick. 20 N up lifts a 20 kg NoGravity ATRV
 * by a = 1 m/s^2 (0.5 m in 1 s) off the ground; RobotFrame applies the
 * inputs in the robot's frame; by default they are in the actuator's,
 * rotated into the robot's, plus the lever-arm torque of a force applied
 * off the robot's origin. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"
#include "world/world.h"

/* A NoGravity ATRV (20 kg) at height z with a ForceTorque mounted at
 * `mount` (NULL: the origin), turned by yaw. */
static morsim_world *ft_world(double z, double yaw, const morsim_pose *mount, int robot_frame) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  morsim_pose at = {0, 0, z, 0, 0, yaw};
  ck_assert_int_eq(morsim_object_set_pose(w, "robot", &at), 0);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "NoGravity", "true"), 0);
  ck_assert_int_eq(morsim_component_add(w, "ForceTorque", "robot.force"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.force"), 0);
  if (mount) ck_assert_int_eq(morsim_object_set_pose(w, "robot.force", mount), 0);
  if (robot_frame)
    ck_assert_int_eq(morsim_object_set_property(w, "robot.force", "RobotFrame", "true"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

static void send_line(morsim_world *w, const char *name, const char *json) {
  morsim__object *o = morsim__world_find(w, name);
  ck_assert_ptr_nonnull(o);
  morsim__buf err = MORSIM__BUF_INIT;
  ck_assert_int_gt(morsim__object_merge(o, json, strlen(json), &err), 0);
  morsim__buf_free(&err);
}

static morsim_pose robot_pose(morsim_world *w) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  return p;
}

static void velocity(morsim_world *w, double lin[3], double ang[3]) {
  morsim__body_get_velocity(morsim__world_find(w, "robot")->body, lin, ang);
}

START_TEST(test_lifts_a_no_gravity_robot) {
  morsim_world *w = ft_world(0.1, 0.0, NULL, 0); /* resting on the ground */
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  double z0 = robot_pose(w).z;
  ck_assert_double_eq_tol(z0, 0.1, 0.005);
  send_line(w, "robot.force", "{\"force\": [0.0, 0.0, 20.0]}");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  double z = robot_pose(w).z, lin[3], ang[3];
  velocity(w, lin, ang);
  /* 1 m/s^2 for 1 s, less the ATRV's damping (0.025 per second) */
  ck_assert_msg(fabs(z - z0 - 0.5) < 0.02, "rose %.4f m in 1 s at 1 m/s^2", z - z0);
  ck_assert_msg(fabs(lin[2] - 1.0) < 0.03, "vz %.4f after 1 s", lin[2]);
  /* without a force it keeps its speed (no gravity), less the damping */
  send_line(w, "robot.force", "{\"force\": [0.0, 0.0, 0.0]}");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  velocity(w, lin, ang);
  ck_assert_msg(lin[2] > 0.95 && lin[2] < 1.0, "vz %.4f a second after the force stopped", lin[2]);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_torque_turns) {
  /* a torque about z turns the robot the positive way */
  morsim_world *w = ft_world(3.0, 0.0, NULL, 0);
  send_line(w, "robot.force", "{\"torque\": [0.0, 0.0, 2.0]}");
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  double lin[3], ang[3];
  velocity(w, lin, ang);
  ck_assert_msg(ang[2] > 0.1 && fabs(ang[0]) < 1e-6 && fabs(ang[1]) < 1e-6, "w = (%g, %g, %g)",
                ang[0], ang[1], ang[2]);
  ck_assert_double_eq_tol(hypot(lin[0], lin[1]), 0.0, 1e-9);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_robot_frame) {
  /* RobotFrame: x along the robot's x, which points along world +y */
  morsim_world *w = ft_world(3.0, M_PI / 2, NULL, 1);
  send_line(w, "robot.force", "{\"force\": [20.0, 0.0, 0.0]}");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  double lin[3], ang[3];
  velocity(w, lin, ang);
  ck_assert_msg(fabs(lin[0]) < 1e-6 && fabs(lin[1] - 1.0) < 0.03, "v = (%g, %g, %g)", lin[0],
                lin[1], lin[2]);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_actuator_frame_and_lever_arm) {
  /* The actuator 1 m ahead of the origin, turned by pi/2: its x is the
   * robot's y. A force along it is a push along the robot's y applied
   * 1 m ahead: the robot moves along y and spins positively about z
   * (loc x force = (1, 0, 0) x (0, 20, 0) = (0, 0, 20)). */
  morsim_pose mount = {1.0, 0.0, 0.0, 0.0, 0.0, M_PI / 2};
  morsim_world *w = ft_world(3.0, 0.0, &mount, 0);
  send_line(w, "robot.force", "{\"force\": [20.0, 0.0, 0.0]}");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  double lin[3], ang[3];
  velocity(w, lin, ang);
  ck_assert_msg(lin[1] > 0 && fabs(lin[1] - 1.0 / 60) < 1e-3 && fabs(lin[0]) < 1e-6,
                "v = (%g, %g, %g) after one tick", lin[0], lin[1], lin[2]);
  ck_assert_msg(ang[2] > 0, "w_z = %g: no lever-arm torque", ang[2]);
  /* the same force with RobotFrame: along the robot's x, no torque */
  morsim_world_free(w);
  w = ft_world(3.0, 0.0, &mount, 1);
  send_line(w, "robot.force", "{\"force\": [20.0, 0.0, 0.0]}");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  velocity(w, lin, ang);
  ck_assert_msg(fabs(lin[0] - 1.0 / 60) < 1e-3 && fabs(lin[1]) < 1e-6 && fabs(ang[2]) < 1e-9,
                "v = (%g, %g, %g), w_z = %g", lin[0], lin[1], lin[2], ang[2]);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_record_and_properties) {
  morsim_world *w = ft_world(3.0, 0.0, NULL, 0);
  char buf[256];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.force", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "{\"force\": [0.0, 0.0, 0.0], \"torque\": [0.0, 0.0, 0.0]}");
  const char *a = us_req(w, "p robot.force get_properties");
  ck_assert_str_eq(a, "p SUCCESS {\"properties\": {\"RobotFrame\": [false, \"bool\", \"If set to "
                      "true the inputs are applied in the Robot coordinate frame instead of the "
                      "actuator frame.\", \"_robot_frame\"]}}\n");
  morsim_world_free(w);
}
END_TEST

static Suite *force_torque_suite(void) {
  Suite *s = suite_create("force_torque");
  TCase *tc = tcase_create("forces");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_lifts_a_no_gravity_robot);
  tcase_add_test(tc, test_torque_turns);
  tcase_add_test(tc, test_robot_frame);
  tcase_add_test(tc, test_actuator_frame_and_lever_arm);
  tcase_add_test(tc, test_record_and_properties);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(force_torque_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
