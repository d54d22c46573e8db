/* ArmaturePose (reference §4.1, MORSE sensors/armature_pose.py; numbers
 * from MORSE's armature_pose_testing.py): 7 joints and the timestamp in
 * the record, get_joints, get_state, get_joint, the bone lengths of
 * get_joints_length, and FAILED answers when mounted on no armature. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <string.h>

#include "joints_support.h"

static const char *scene =
    "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
    "\"components\": ["
    "{\"name\": \"robot.arm\", \"type\": \"KukaLWR\", \"translate\": [0, 0, 0.9], "
    " \"services\": true},"
    "{\"name\": \"robot.arm.arm_pose\", \"type\": \"ArmaturePose\", \"parent\": \"robot.arm\", "
    " \"services\": true},"
    "{\"name\": \"robot.loose\", \"type\": \"ArmaturePose\", \"services\": true}]}]}";

static void setup_pose(void) { joints_start(scene); }

START_TEST(test_stream_record) {
  step(1);
  cJSON *d = joints_data("robot.arm.arm_pose");
  us_keys_exactly(d, "timestamp,kuka_1,kuka_2,kuka_3,kuka_4,kuka_5,kuka_6,kuka_7");
  cJSON_Delete(d);
  US_REQ_EQ(w, "a robot.arm set_rotation [\"kuka_2\", 1]", "a SUCCESS\n");
  step(1);
  d = joints_data("robot.arm.arm_pose");
  ck_assert_double_eq(us_num(d, "kuka_2"), 1.0);
  ck_assert_double_eq(us_num(d, "kuka_1"), 0.0);
  ck_assert_double_eq(us_num(d, "kuka_7"), 0.0);
  cJSON_Delete(d);
}
END_TEST

START_TEST(test_services) {
  US_REQ_EQ(w, "j robot.arm.arm_pose get_joints",
            "j SUCCESS [\"kuka_1\", \"kuka_2\", \"kuka_3\", \"kuka_4\", \"kuka_5\", \"kuka_6\", "
            "\"kuka_7\"]\n");
  cJSON *l = us_req_json(w, "l", "l robot.arm.arm_pose get_joints_length");
  const double want[7] = {0.31, 0.20, 0.20, 0.20, 0.19, 0.08, 0.13}; /* MORSE's test, 0.02 */
  const char *names[7] = {"kuka_1", "kuka_2", "kuka_3", "kuka_4", "kuka_5", "kuka_6", "kuka_7"};
  double sum = 0;
  for (int i = 0; i < 7; i++) {
    ck_assert_double_eq_tol(us_num(l, names[i]), want[i], 0.005);
    sum += us_num(l, names[i]);
  }
  ck_assert_double_eq_tol(sum, 1.3105, 1e-6);
  cJSON_Delete(l);
  US_REQ_EQ(w, "a robot.arm set_rotations [[1.57, 2.0, 1.0, -1.28, 1.1, -2.0, 1.0]]",
            "a SUCCESS\n");
  cJSON *s = us_req_json(w, "s", "s robot.arm.arm_pose get_state");
  ck_assert_double_eq(us_num(s, "kuka_4"), -1.28);
  ck_assert_double_eq(us_num(s, "kuka_6"), -2.0);
  cJSON_Delete(s);
  US_REQ_EQ(w, "g robot.arm.arm_pose get_joint [\"kuka_5\"]", "g SUCCESS 1.1\n");
  US_REQ_EQ(w, "h robot.arm.arm_pose get_joint [\"pipo\"]",
            "h FAILED \"Joint <pipo> does not exist in armature robot.arm\"\n");
  US_REQ_EQ(w, "n robot.loose get_state",
            "n FAILED \"Could not find parent armature from armature sensor <robot.loose>!\"\n");
}
END_TEST

int main(void) {
  Suite *s = suite_create("type_armature_pose");
  TCase *tc = tcase_create("armature_pose");
  tcase_add_checked_fixture(tc, setup_pose, teardown);
  tcase_add_test(tc, test_stream_record);
  tcase_add_test(tc, test_services);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? 1 : 0;
}
