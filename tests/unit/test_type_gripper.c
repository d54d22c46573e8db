/* Gripper (reference §4.2, MORSE actuators/gripper.py; the scene of
 * MORSE's gripper_testing.py): grab takes the nearest Graspable passive
 * object inside the cone along the gripper's +z (Angle, Distance) and
 * answers its name, not one out of the cone or out of reach nor one
 * without Graspable; the held object moves with the gripper (on a KUKA
 * arm) and falls when released; release answers true, or nothing. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <string.h>

#include "joints_support.h"

static const char *scene =
    "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
    "\"components\": ["
    "{\"name\": \"robot.arm\", \"type\": \"KukaLWR\", \"translate\": [0.5, 0, 0.9], "
    " \"services\": true},"
    "{\"name\": \"robot.arm.gripper\", \"type\": \"Gripper\", \"parent\": \"robot.arm\", "
    " \"translate\": [0.5, 0, 2.18], \"properties\": {\"Angle\": 180.0, \"Distance\": 2.0}, "
    " \"services\": true}]}],"
    "\"objects\": ["
    "{\"name\": \"tape1\", \"shape\": \"box\", \"size\": [0.2, 0.1, 0.05], \"mass\": 0.2, "
    " \"translate\": [2.0, 0, 0.025], \"properties\": {\"Graspable\": true, \"Object\": true}},"
    "{\"name\": \"tape2\", \"shape\": \"box\", \"size\": [0.2, 0.1, 0.05], \"mass\": 0.2, "
    " \"translate\": [6.0, 0, 0.025], \"properties\": {\"Graspable\": true}},"
    "{\"name\": \"plain\", \"shape\": \"box\", \"size\": [0.2, 0.1, 0.05], \"mass\": 0.2, "
    " \"translate\": [1.9, 0.3, 0.025]}]}";

static void setup_gripper(void) {
  joints_start(scene);
  step(30); /* everything settles */
}

static morsim_pose passive_pose(const char *name) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, name, &p), 0);
  return p;
}

START_TEST(test_properties) {
  cJSON *j = us_req_json(w, "g", "g robot.arm.gripper get_configurations");
  const cJSON *c = cJSON_GetObjectItemCaseSensitive(j, "configurations");
  ck_assert_double_eq(us_num(c, "Angle"), 180.0);
  ck_assert_double_eq(us_num(c, "Distance"), 2.0);
  cJSON_Delete(j);
  cJSON *d = joints_data("robot.arm.gripper");
  us_keys_exactly(d, "grab");
  cJSON_Delete(d);
}
END_TEST

START_TEST(test_grab_in_the_cone_only) {
  /* pointing up: tape1 is within 2 m but below the gripper's half-space */
  US_REQ_EQ(w, "a robot.arm.gripper grab", "a SUCCESS\n");
  US_REQ_EQ(w, "b robot.arm.gripper release", "b SUCCESS\n");
  /* the arm horizontal towards +x: the gripper (1.28 m up the arm) at
   * about (1.78, 0, 1.28) points at tape1 (1.3 m off) */
  US_REQ_EQ(w, "c robot.arm set_rotation [\"kuka_2\", -1.57]", "c SUCCESS\n");
  step(2);
  US_REQ_EQ(w, "d robot.arm.gripper grab", "d SUCCESS \"tape1\"\n");
  /* already holding: the same answer */
  US_REQ_EQ(w, "e robot.arm.gripper grab", "e SUCCESS \"tape1\"\n");
}
END_TEST

START_TEST(test_out_of_reach) {
  US_REQ_EQ(w, "c robot.arm set_rotation [\"kuka_2\", -1.57]", "c SUCCESS\n");
  step(2);
  /* tape1 is 1.39 m from the gripper: out of a 1 m reach */
  US_REQ_EQ(w, "p robot.arm.gripper set_property [\"Distance\", 1.0]", "p SUCCESS\n");
  US_REQ_EQ(w, "d robot.arm.gripper grab", "d SUCCESS\n");
  US_REQ_EQ(w, "q robot.arm.gripper set_property [\"Distance\", 1.5]", "q SUCCESS\n");
  US_REQ_EQ(w, "e robot.arm.gripper grab", "e SUCCESS \"tape1\"\n");
}
END_TEST

START_TEST(test_carry_and_drop) {
  US_REQ_EQ(w, "c robot.arm set_rotation [\"kuka_2\", -1.57]", "c SUCCESS\n");
  step(2);
  morsim_pose before = passive_pose("tape1"), g0 = pose_of("robot.arm.gripper");
  ck_assert_double_lt(before.z, 0.1);
  US_REQ_EQ(w, "d robot.arm.gripper grab", "d SUCCESS \"tape1\"\n");
  /* the arm back up: the tape is lifted with the gripper */
  US_REQ_EQ(w, "e robot.arm set_rotation [\"kuka_2\", 0]", "e SUCCESS\n");
  step(60);
  morsim_pose up = passive_pose("tape1"), g1 = pose_of("robot.arm.gripper");
  ck_assert_msg(up.z > 1.5, "tape1 at z = %g", up.z);
  /* it kept its offset from the gripper, turned as the gripper turned
   * (by -1.57 about y): Ry(-1.57) (dx, dz) */
  double dx = before.x - g0.x, dz = before.z - g0.z, c = cos(-1.57), s = sin(-1.57);
  ck_assert_double_eq_tol(up.x - g1.x, c * dx + s * dz, 0.01);
  ck_assert_double_eq_tol(up.z - g1.z, -s * dx + c * dz, 0.01);
  US_REQ_EQ(w, "f robot.arm.gripper release", "f SUCCESS true\n");
  US_REQ_EQ(w, "g robot.arm.gripper release", "g SUCCESS\n");
  step(120);
  morsim_pose down = passive_pose("tape1");
  ck_assert_msg(down.z < 0.1, "tape1 still at z = %g after release", down.z);
}
END_TEST

int main(void) {
  Suite *s = suite_create("type_gripper");
  TCase *tc = tcase_create("gripper");
  tcase_add_checked_fixture(tc, setup_gripper, teardown);
  tcase_add_test(tc, test_properties);
  tcase_add_test(tc, test_grab_in_the_cone_only);
  tcase_add_test(tc, test_out_of_reach);
  tcase_add_test(tc, test_carry_and_drop);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? 1 : 0;
}
