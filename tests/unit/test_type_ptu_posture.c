/* PTUPosture (reference §4.1, MORSE sensors/ptu_posture.py): its record
 * (timestamp, pan, tilt), the PTU it is mounted on read on every tick (a
 * posture mounted on a Pose mounted on the PTU still finds it), and 0 when
 * it is mounted on no PTU. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <string.h>

#include "joints_support.h"

static const char *scene =
    "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
    "\"components\": ["
    "{\"name\": \"robot.ptu\", \"type\": \"PTU\", \"services\": true},"
    "{\"name\": \"robot.ptu.posture\", \"type\": \"PTUPosture\", \"parent\": \"robot.ptu\"},"
    "{\"name\": \"robot.ptu.cam\", \"type\": \"Pose\", \"parent\": \"robot.ptu\"},"
    "{\"name\": \"robot.ptu.cam.posture\", \"type\": \"PTUPosture\", "
    " \"parent\": \"robot.ptu.cam\"},"
    "{\"name\": \"robot.loose\", \"type\": \"PTUPosture\"}]}]}";

static void setup_posture(void) { joints_start(scene); }

START_TEST(test_record) {
  step(1);
  cJSON *d = joints_data("robot.ptu.posture");
  us_keys_exactly(d, "timestamp,pan,tilt");
  ck_assert_ptr_eq(d->child->next, cJSON_GetObjectItemCaseSensitive(d, "pan"));
  ck_assert_double_eq(us_num(d, "pan"), 0.0);
  cJSON_Delete(d);
}
END_TEST

START_TEST(test_follows_the_unit) {
  DISP_EQ(C1, "a robot.ptu set_pan_tilt [0.3, -0.2]", "");
  step(6); /* 1 rad/s: 0.1 rad in 6 ticks */
  ck_assert_double_eq_tol(joints_field("robot.ptu.posture", "pan"), 0.1, 1e-9);
  ck_assert_double_eq_tol(joints_field("robot.ptu.posture", "tilt"), -0.1, 1e-9);
  step_until_captured(1, 600);
  EXPECT_CAPTURED(C1, "a SUCCESS\n");
  /* within the Tolerance (0.01) */
  double pan = joints_field("robot.ptu.posture", "pan");
  ck_assert_double_eq_tol(pan, 0.3, 0.01);
  ck_assert_double_eq_tol(joints_field("robot.ptu.posture", "tilt"), -0.2, 0.01);
  ck_assert_double_eq(joints_field("robot.ptu.cam.posture", "pan"), pan);
  ck_assert_double_eq(joints_field("robot.loose", "pan"), 0.0);
}
END_TEST

int main(void) {
  Suite *s = suite_create("type_ptu_posture");
  TCase *tc = tcase_create("ptu_posture");
  tcase_add_checked_fixture(tc, setup_posture, teardown);
  tcase_add_test(tc, test_record);
  tcase_add_test(tc, test_follows_the_unit);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? 1 : 0;
}
