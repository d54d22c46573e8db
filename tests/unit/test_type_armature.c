/* Armature with the KUKA LWR arm (reference §4.2, MORSE actuators/
 * armature.py; numbers from MORSE's armature_testing.py): the joints and
 * their limits, set_rotation clamped to them, the prismatic services
 * refused, rotate at a given speed (the time it gives), rotate_joints,
 * trajectory, the IK services refused, and a Pose on the arm following its
 * end effector. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "joints_support.h"

static const char *scene =
    "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
    "\"components\": ["
    "{\"name\": \"robot.arm\", \"type\": \"KukaLWR\", \"services\": true},"
    "{\"name\": \"robot.arm.pose\", \"type\": \"Pose\", \"parent\": \"robot.arm\", "
    " \"translate\": [0, 0, 1.3105]},"
    "{\"name\": \"robot.arm.arm_pose\", \"type\": \"ArmaturePose\", \"parent\": \"robot.arm\", "
    " \"services\": true}]}]}";

static void setup_arm(void) { joints_start(scene); }

static double joint(const char *j) { return joints_field("robot.arm.arm_pose", j); }

START_TEST(test_joints_and_limits) {
  US_REQ_EQ(w, "j robot.arm get_joints",
            "j SUCCESS [\"kuka_1\", \"kuka_2\", \"kuka_3\", \"kuka_4\", \"kuka_5\", \"kuka_6\", "
            "\"kuka_7\"]\n");
  US_REQ_EQ(w, "l robot.arm get_IK_limits [\"kuka_2\"]",
            "l SUCCESS [-2.0943961143493652, 2.0943961143493652]\n");
  US_REQ_EQ(w, "m robot.arm get_IK_limits [\"kuka_1\"]",
            "m SUCCESS [-2.9670610427856445, 2.9670610427856445]\n");
  cJSON *d = us_req_json(w, "d", "d robot.arm get_dofs");
  const cJSON *k1 = cJSON_GetObjectItemCaseSensitive(d, "kuka_1");
  const cJSON *k2 = cJSON_GetObjectItemCaseSensitive(d, "kuka_2");
  ck_assert(cJSON_IsTrue(cJSON_GetArrayItem(k1, 1)) && cJSON_IsFalse(cJSON_GetArrayItem(k1, 2)));
  ck_assert(cJSON_IsTrue(cJSON_GetArrayItem(k2, 2)) && cJSON_IsFalse(cJSON_GetArrayItem(k2, 1)));
  cJSON_Delete(d);
  cJSON *rec = joints_data("robot.arm");
  us_keys_exactly(rec, "kuka_1,kuka_2,kuka_3,kuka_4,kuka_5,kuka_6,kuka_7");
  cJSON_Delete(rec);
}
END_TEST

START_TEST(test_set_rotation_clamped) {
  US_REQ_EQ(w, "a robot.arm set_rotation [\"kuka_2\", 1]", "a SUCCESS\n");
  step(2);
  ck_assert_double_eq_tol(joint("kuka_2"), 1.0, 1e-12);
  US_REQ_EQ(w, "b robot.arm set_rotation [\"kuka_2\", 4000]", "b SUCCESS\n");
  step(2);
  ck_assert_double_eq_tol(joint("kuka_2"), 2.0943961143493652, 1e-12); /* MORSE's test: 2.09 */
  US_REQ_EQ(w, "c robot.arm set_rotation [\"kuka_3\", -4000]", "c SUCCESS\n");
  step(2);
  ck_assert_double_eq_tol(joint("kuka_3"), -2.9670610427856445, 1e-12);
  US_REQ_EQ(w, "p robot.arm set_rotation [\"pipo\", 0]",
            "p FAILED \"Joint <pipo> does not exist in armature robot.arm\"\n");
  US_REQ_EQ(w, "t robot.arm set_translation [\"kuka_2\", 0]",
            "t FAILED \"Joint kuka_2 is not a prismatic joint! Can not set the translation\"\n");
  DISP_EQ(C1, "u robot.arm translate [\"kuka_2\", 0]",
          "u FAILED \"Joint kuka_2 is not a prismatic joint! Can not set the translation\"\n");
}
END_TEST

START_TEST(test_set_rotations) {
  US_REQ_EQ(w, "a robot.arm set_rotations [[1.57, 2.0, 1.0, -1.28, 1.1, -2.0, 1.0, 9]]",
            "a SUCCESS\n");
  step(2);
  const double want[7] = {1.57, 2.0, 1.0, -1.28, 1.1, -2.0, 1.0};
  cJSON *s = us_req_json(w, "s", "s robot.arm.arm_pose get_state");
  for (int i = 0; i < 7; i++) {
    char name[16];
    snprintf(name, sizeof name, "kuka_%d", i + 1);
    ck_assert_double_eq_tol(us_num(s, name), want[i], 1e-12);
    ck_assert_double_eq_tol(joint(name), want[i], 1e-12);
  }
  cJSON_Delete(s);
  const char *a = us_req(w, "b robot.arm set_rotations [[\"x\"]]");
  ck_assert_msg(starts(a, "b FAILED "), "%s", a);
}
END_TEST

START_TEST(test_end_effector_carries_pose) {
  /* MORSE's test_object_attach: the Pose at the tip (z = 1.3105 above the
   * arm) reads (1, 0, 0.3105) and pitch 90 degrees with kuka_2 at -90 */
  morsim_pose base = pose_of("robot.arm");
  morsim_pose p = pose_of("robot.arm.pose");
  ck_assert_double_eq_tol(p.z - base.z, 1.3105, 1e-9);
  US_REQ_EQ(w, "a robot.arm set_rotation [\"kuka_2\", -1.5707963267948966]", "a SUCCESS\n");
  step(2);
  cJSON *d = joints_data("robot.arm.pose");
  ck_assert_double_eq_tol(us_num(d, "x") - base.x, 1.0, 1e-4);
  ck_assert_double_eq_tol(us_num(d, "y") - base.y, 0.0, 1e-4);
  ck_assert_double_eq_tol(us_num(d, "z") - base.z, 0.3105, 1e-4);
  ck_assert_double_eq_tol(us_num(d, "pitch"), M_PI / 2, 1e-4);
  cJSON_Delete(d);
  /* kuka_1 turns everything above it about the vertical */
  US_REQ_EQ(w, "b robot.arm set_rotation [\"kuka_1\", 1.5707963267948966]", "b SUCCESS\n");
  step(2);
  d = joints_data("robot.arm.pose");
  ck_assert_double_eq_tol(us_num(d, "x") - base.x, 0.0, 1e-4);
  ck_assert_double_eq_tol(us_num(d, "y") - base.y, 1.0, 1e-4);
  ck_assert_double_eq_tol(us_num(d, "z") - base.z, 0.3105, 1e-4);
  cJSON_Delete(d);
}
END_TEST

START_TEST(test_rotate_at_speed) {
  /* MORSE's test_motion_services: rotate kuka_2 to 1 at 0.5 rad/s is half
   * way after 1 s and done after 2 s */
  DISP_EQ(C1, "r robot.arm rotate [\"kuka_2\", 1, 0.5]", "");
  step(60);
  ck_assert_int_eq(ncap, 0);
  ck_assert_double_eq_tol(joint("kuka_2"), 0.5, 0.02);
  int t = step_until_captured(1, 600);
  EXPECT_CAPTURED(C1, "r SUCCESS\n");
  ck_assert_msg(t >= 55 && t <= 62, "took %d more ticks", t);
  ck_assert_double_eq_tol(joint("kuka_2"), 1.0, 0.01);
  /* the default speed, RotationSpeed 0.8 rad/s, and clamping */
  DISP_EQ(C1, "s robot.arm rotate [\"kuka_2\", 4000]", "");
  t = step_until_captured(2, 600);
  EXPECT_CAPTURED(C1, "s SUCCESS\n");
  ck_assert_double_eq_tol(joint("kuka_2"), 2.0943961143493652, 0.01);
  ck_assert_msg(fabs(t - 60 * (2.0943961143493652 - 1.0) / 0.8) <= 3, "took %d ticks", t);
  DISP_EQ(C1, "p robot.arm rotate [\"pipo\", 0]",
          "p FAILED \"Joint <pipo> does not exist in armature robot.arm\"\n");
}
END_TEST

START_TEST(test_rotate_joints) {
  double k4 = joint("kuka_4");
  DISP_EQ(C1, "r robot.arm rotate_joints [{\"kuka_2\": 0.5, \"kuka_3\": 0.2}]", "");
  step_until_captured(1, 600);
  EXPECT_CAPTURED(C1, "r SUCCESS\n");
  ck_assert_double_eq_tol(joint("kuka_2"), 0.5, 0.01);
  ck_assert_double_eq_tol(joint("kuka_3"), 0.2, 0.01);
  ck_assert_double_eq_tol(joint("kuka_4"), k4, 1e-12);
}
END_TEST

START_TEST(test_trajectory) {
  DISP_EQ(C1, "a robot.arm trajectory [{\"points\": [{\"position\": [0, 1.57], "
              "\"time_from_start\": 1.0}]}]",
          "a FAILED \"Error: invalid trajectory: key 'positions' was expected.\"\n");
  DISP_EQ(C1, "b robot.arm trajectory [{\"points\": ["
              "{\"positions\": [0, 1.0, 0, 0, 0, 0, 0], \"time_from_start\": 1.0},"
              "{\"positions\": [0, 1.57, 0, -1.57, 0, 1.57, 0], \"time_from_start\": 4.0}]}]",
          "");
  step(62);
  ck_assert_double_eq_tol(joint("kuka_2"), 1.0, 0.05);
  step(180);
  ck_assert_double_eq_tol(joint("kuka_2"), 1.57, 0.05);
  ck_assert_double_eq_tol(joint("kuka_4"), -1.57, 0.05);
  ck_assert_double_eq_tol(joint("kuka_6"), 1.57, 0.05);
  step_until_captured(1, 60);
  EXPECT_CAPTURED(C1, "b SUCCESS\n");
}
END_TEST

START_TEST(test_no_ik) {
  US_REQ_EQ(w, "l robot.arm list_IK_targets", "l SUCCESS\n");
  const char *a = us_req(w, "p robot.arm place_IK_target [\"ik_target.robot.arm.kuka_7\", [1, 0, 0]]");
  ck_assert_msg(starts(a, "p FAILED ") && strstr(a, "inverse kinematics"), "%s", a);
}
END_TEST

int main(void) {
  Suite *s = suite_create("type_armature");
  TCase *tc = tcase_create("armature");
  tcase_add_checked_fixture(tc, setup_arm, teardown);
  tcase_add_test(tc, test_joints_and_limits);
  tcase_add_test(tc, test_set_rotation_clamped);
  tcase_add_test(tc, test_set_rotations);
  tcase_add_test(tc, test_end_effector_carries_pose);
  tcase_add_test(tc, test_rotate_at_speed);
  tcase_add_test(tc, test_rotate_joints);
  tcase_add_test(tc, test_trajectory);
  tcase_add_test(tc, test_no_ik);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? 1 : 0;
}
