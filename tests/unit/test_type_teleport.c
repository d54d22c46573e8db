/* Teleport (reference §4.2, MORSE actuators/teleport.py): the target starts
 * at the actuator's pose; translate/rotate add to it; from the next tick on
 * the robot is where the target puts the actuator frame, exactly, and stays
 * there (gravity cancelled, velocity zeroed) while a MotionVW tries to drive
 * it, whichever of the two runs first; simulation deactivate frees the
 * robot, activate pins it again; an actuator mounted off the robot's origin
 * puts its own frame on the target; a stream line sets the whole pose. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"
#include "world/world.h"

/* An ATRV with a Pose, a MotionVW and a Teleport (in that order, or the
 * Teleport before the MotionVW), services on; `z0` above the ground. */
static morsim_world *tp_world(int teleport_first, double z0, const morsim_pose *mount) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  if (z0 > 0) {
    morsim_pose at = {0, 0, z0, 0, 0, 0};
    ck_assert_int_eq(morsim_object_set_pose(w, "robot", &at), 0);
  }
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  if (teleport_first) ck_assert_int_eq(morsim_component_add(w, "Teleport", "robot.teleport"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.motion"), 0);
  if (!teleport_first) ck_assert_int_eq(morsim_component_add(w, "Teleport", "robot.teleport"), 0);
  if (mount) ck_assert_int_eq(morsim_object_set_pose(w, "robot.teleport", mount), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.teleport"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

static morsim_pose pose_of(morsim_world *w, const char *name) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, name, &p), 0);
  return p;
}

#define POSE_EQ(p, ex, ey, ez, eyaw, tol)                                                   \
  ck_assert_msg(fabs((p).x - (ex)) < (tol) && fabs((p).y - (ey)) < (tol) &&                \
                    fabs((p).z - (ez)) < (tol) && fabs((p).yaw - (eyaw)) < (tol),           \
                "pose (%.6f, %.6f, %.6f, yaw %.6f), expected (%g, %g, %g, yaw %g)", (p).x,   \
                (p).y, (p).z, (p).yaw, (double)(ex), (double)(ey), (double)(ez), (double)(eyaw))

START_TEST(test_translate_pins_against_motion) {
  for (int first = 0; first < 2; first++) {
    morsim_world *w = tp_world(first, 0, NULL);
    ck_assert_int_eq(morsim_world_step(w, 30), 0); /* settled at rest */
    morsim_pose p0 = pose_of(w, "robot");
    ck_assert_double_eq_tol(p0.z, 0.10, 0.005);
    US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.5]", "1 SUCCESS\n");
    US_REQ_EQ(w, "2 robot.teleport translate [2.0, 1.0, 0.5]", "2 SUCCESS\n");
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    morsim_pose p = pose_of(w, "robot");
    POSE_EQ(p, p0.x + 2.0, p0.y + 1.0, p0.z + 0.5, 0.0, 1e-9);
    /* held for 2 s in the air, whatever the MotionVW says */
    ck_assert_int_eq(morsim_world_step(w, 120), 0);
    p = pose_of(w, "robot");
    POSE_EQ(p, p0.x + 2.0, p0.y + 1.0, p0.z + 0.5, 0.0, 1e-9);
    ck_assert_double_eq_tol(p.roll, 0.0, 1e-9);
    ck_assert_double_eq_tol(p.pitch, 0.0, 1e-9);
    /* the Pose sensor reads it too */
    p = pose_of(w, "robot.pose");
    POSE_EQ(p, p0.x + 2.0, p0.y + 1.0, p0.z + 0.5, 0.0, 1e-9);
    morsim_world_free(w);
  }
}
END_TEST

START_TEST(test_deactivate_frees_activate_pins) {
  morsim_world *w = tp_world(0, 0, NULL);
  US_REQ_EQ(w, "1 robot.teleport translate [1.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  morsim_pose p = pose_of(w, "robot");
  POSE_EQ(p, 1.0, 0.0, 0.10, 0.0, 0.005);
  US_REQ_EQ(w, "2 simulation deactivate [\"robot.teleport\"]", "2 SUCCESS\n");
  US_REQ_EQ(w, "3 robot.motion set_speed [1.0, 0.0]", "3 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  p = pose_of(w, "robot");
  ck_assert_msg(fabs(p.x - 2.0) < 0.02, "free: x = %.4f after 1 s at 1 m/s", p.x);
  ck_assert_double_eq_tol(p.z, 0.10, 0.005);
  /* activated again, it pins the robot at the stored target at once */
  US_REQ_EQ(w, "4 simulation activate [\"robot.teleport\"]", "4 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  morsim_pose q = pose_of(w, "robot");
  ck_assert_double_eq_tol(q.x, 1.0, 1e-9);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  q = pose_of(w, "robot");
  ck_assert_double_eq_tol(q.x, 1.0, 1e-9);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_rotate_and_stream_pose) {
  morsim_world *w = tp_world(0, 5.0, NULL);
  /* in the air from the start: the target is where it was put */
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  morsim_pose p = pose_of(w, "robot");
  POSE_EQ(p, 0.0, 0.0, 5.0, 0.0, 1e-9);
  US_REQ_EQ(w, "1 robot.teleport rotate [0.0, 0.0, 1.0]", "1 SUCCESS\n");
  US_REQ_EQ(w, "2 robot.teleport rotate [0.25, 0.5]", "2 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  p = pose_of(w, "robot");
  ck_assert_msg(fabs(p.yaw - 1.0) < 1e-9 && fabs(p.pitch - 0.5) < 1e-9 && fabs(p.roll - 0.25) < 1e-9,
                "yaw %.6f pitch %.6f roll %.6f", p.yaw, p.pitch, p.roll);
  /* a stream line (MORSE's send_pose) replaces the whole target */
  morsim__object *o = morsim__world_find(w, "robot.teleport");
  const char *line = "{\"x\": -3.0, \"y\": 4.0, \"z\": 12.5, \"yaw\": -2.0, \"pitch\": 0.0, \"roll\": 0.0}";
  morsim__buf err = MORSIM__BUF_INIT;
  ck_assert_int_eq(morsim__object_merge(o, line, strlen(line), &err), 6);
  morsim__buf_free(&err);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  p = pose_of(w, "robot");
  POSE_EQ(p, -3.0, 4.0, 12.5, -2.0, 1e-9);
  char buf[512];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.teleport", buf, sizeof buf), 0);
  ck_assert_str_eq(buf, "{\"x\": -3.0, \"y\": 4.0, \"z\": 12.5, \"yaw\": -2.0, \"pitch\": 0.0, "
                        "\"roll\": 0.0}");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_mounted_off_origin) {
  /* The actuator 1 m ahead of the robot's origin, turned by pi/2: its own
   * frame goes to the target; the robot follows from there. */
  morsim_pose mount = {1.0, 0.0, 0.0, 0.0, 0.0, M_PI / 2};
  morsim_world *w = tp_world(0, 3.0, &mount);
  ck_assert_int_eq(morsim_world_step(w, 5), 0);
  morsim_pose p = pose_of(w, "robot");
  POSE_EQ(p, 0.0, 0.0, 3.0, 0.0, 1e-9); /* the target started at the actuator */
  morsim_pose a = pose_of(w, "robot.teleport");
  POSE_EQ(a, 1.0, 0.0, 3.0, M_PI / 2, 1e-9);
  US_REQ_EQ(w, "1 robot.teleport rotate [0, 0, 1.5707963267948966]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  a = pose_of(w, "robot.teleport");
  ck_assert_msg(fabs(a.x - 1.0) < 1e-9 && fabs(a.y) < 1e-9 && fabs(fabs(a.yaw) - M_PI) < 1e-9,
                "actuator at (%.6f, %.6f, yaw %.6f)", a.x, a.y, a.yaw);
  p = pose_of(w, "robot");
  POSE_EQ(p, 1.0, -1.0, 3.0, M_PI / 2, 1e-9);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_target_starts_at_the_actuator) {
  morsim_world *w = tp_world(0, 0, NULL);
  char buf[512];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.teleport", buf, sizeof buf), 0);
  cJSON *d = cJSON_Parse(buf);
  us_keys_exactly(d, "x,y,z,yaw,pitch,roll");
  ck_assert_double_eq_tol(us_num(d, "z"), 0.10, 1e-6);
  ck_assert_str_eq(d->child->string, "x");
  cJSON_Delete(d);
  /* MORSE's parameter rules */
  const char *a = us_req(w, "1 robot.teleport translate");
  ck_assert_msg(strstr(a, "1 FAILED") == a, "%s", a);
  a = us_req(w, "2 robot.teleport translate [1, 2, 3, 4]");
  ck_assert_msg(strstr(a, "wrong # of parameters") != NULL, "%s", a);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_robot_without_a_body) {
  /* A FakeRobot (MORSE's Empty, no physics): the Teleport sets its pose,
   * its components ride on it; the motion actuators do not crash on it. */
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "FakeRobot", "fake"), 0);
  morsim_pose at = {1.0, 2.0, 3.0, 0, 0, 0};
  ck_assert_int_eq(morsim_object_set_pose(w, "fake", &at), 0);
  static const char *const types[] = {"Pose", "Teleport", "MotionXYW", "Destination",
                                      "Orientation", "ForceTorque", "ExternalForce", "Drag"};
  static const char *const names[] = {"fake.pose", "fake.tp", "fake.xyw", "fake.dest",
                                      "fake.orient", "fake.ft", "fake.ef", "fake.drag"};
  for (int i = 0; i < 8; i++) {
    ck_assert_int_eq(morsim_component_add(w, types[i], names[i]), 0);
    ck_assert_int_eq(morsim_component_add_service(w, names[i]), 0);
  }
  /* (at its default infinite speed the Orientation would pin the yaw) */
  ck_assert_int_eq(morsim_object_set_property(w, "fake.orient", "speed", "0.5"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  morsim_pose p = pose_of(w, "fake.pose");
  POSE_EQ(p, 1.0, 2.0, 3.0, 0.0, 1e-9);
  US_REQ_EQ(w, "1 fake.tp translate [1.0, -1.0, 2.0]", "1 SUCCESS\n");
  US_REQ_EQ(w, "2 fake.tp rotate [0.0, 0.0, 0.5]", "2 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  p = pose_of(w, "fake.pose");
  POSE_EQ(p, 2.0, 1.0, 5.0, 0.5, 1e-9);
  p = pose_of(w, "fake");
  POSE_EQ(p, 2.0, 1.0, 5.0, 0.5, 1e-9);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_feet_testing) {
  /* MORSE's feet_testing: two Teleports on one robot, the second with
   * alter('feet'). The first holds the robot while both are active; once
   * it is deactivated the second takes over, its goal given in feet. */
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  morsim_pose at = {10.0, 8.0, 0.1, 0, 0, 0};
  ck_assert_int_eq(morsim_object_set_pose(w, "robot", &at), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose_mod"), 0);
  ck_assert_int_eq(morsim_component_add_modifier(w, "robot.pose_mod", "feet", NULL), 0);
  ck_assert_int_eq(morsim_component_add(w, "Teleport", "robot.teleport"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Teleport", "robot.teleport_mod"), 0);
  ck_assert_int_eq(morsim_component_add_modifier(w, "robot.teleport_mod", "feet", NULL), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, 5), 0);
  char buf[512];
  /* what a stream line does: merged, then the input modifiers */
  morsim__object *tp = morsim__world_find(w, "robot.teleport");
  const char *line = "{\"x\": 100.0, \"y\": 200.0, \"z\": 50.0, \"yaw\": 0.0, \"pitch\": 0.0, "
                     "\"roll\": 0.0}";
  morsim__buf_clear(morsim__object_command(tp));
  morsim__buf_append(morsim__object_command(tp), line, strlen(line));
  tp->command_new = 1;
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  morsim_pose p = pose_of(w, "robot.pose");
  POSE_EQ(p, 100.0, 200.0, 50.0, 0.0, 1e-9);
  ck_assert_int_gt(morsim_component_get_data(w, "robot.pose_mod", buf, sizeof buf), 0);
  cJSON *d = cJSON_Parse(buf);
  ck_assert_double_eq_tol(us_num(d, "x"), 328.084, 0.001);
  ck_assert_double_eq_tol(us_num(d, "z"), 164.042, 0.001);
  cJSON_Delete(d);
  US_REQ_EQ(w, "1 simulation deactivate [\"robot.teleport\"]", "1 SUCCESS\n");
  morsim__object *tm = morsim__world_find(w, "robot.teleport_mod");
  line = "{\"x\": 32.8084, \"y\": 26.246, \"z\": 0.3280, \"yaw\": 0.0, \"pitch\": 0.0, "
         "\"roll\": 0.0}";
  morsim__buf_clear(morsim__object_command(tm));
  morsim__buf_append(morsim__object_command(tm), line, strlen(line));
  tm->command_new = 1;
  ck_assert_int_eq(morsim_world_step(w, 2), 0);
  p = pose_of(w, "robot.pose");
  POSE_EQ(p, 10.0, 8.0, 0.1, 0.0, 1e-3); /* 26.246 ft is 7.99978 m */
  morsim_world_free(w);
}
END_TEST

static Suite *teleport_suite(void) {
  Suite *s = suite_create("teleport");
  TCase *tc = tcase_create("pinning");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_translate_pins_against_motion);
  tcase_add_test(tc, test_deactivate_frees_activate_pins);
  tcase_add_test(tc, test_rotate_and_stream_pose);
  tcase_add_test(tc, test_mounted_off_origin);
  tcase_add_test(tc, test_target_starts_at_the_actuator);
  tcase_add_test(tc, test_robot_without_a_body);
  tcase_add_test(tc, test_feet_testing);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(teleport_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
