/* PTU (reference §4.2, MORSE actuators/ptu.py): the builder's properties,
 * set_pan_tilt at the Speed limit (the time the speed gives, the angle
 * exactly), get_pan_tilt, look_at_point and look_at_object (pan = atan2,
 * tilt down positive), preemption, stream input, and what is mounted on
 * the unit turning with it (component parenting). */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "joints_support.h"

static const char *scene =
    "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
    "\"components\": ["
    "{\"name\": \"robot.ptu\", \"type\": \"PTU\", \"translate\": [0.2, 0, 1.44], "
    " \"properties\": {\"Speed\": 0.5}, \"services\": true},"
    "{\"name\": \"robot.ptu.posture\", \"type\": \"PTUPosture\", \"parent\": \"robot.ptu\", "
    " \"translate\": [0.2, 0, 1.44]},"
    "{\"name\": \"robot.ptu.pose\", \"type\": \"Pose\", \"parent\": \"robot.ptu\", "
    " \"translate\": [0.2, 0, 1.44]},"
    "{\"name\": \"robot.base\", \"type\": \"Pose\", \"translate\": [0.2, 0, 1.44]}]}],"
    "\"objects\": [{\"name\": \"chair\", \"shape\": \"none\", \"translate\": [0.2, 3, 0.01]}]}";

static void setup_ptu(void) { joints_start(scene); }

/* Runs an async request to its answer; returns the ticks it took. */
static int run(const char *line) {
  DISP_EQ(C1, line, "");
  int before = ncap;
  int t = step_until_captured(before + 1, 2000);
  ck_assert_int_gt(ncap, before);
  return t;
}

static void pan_tilt(double *pan, double *tilt) {
  cJSON *j = us_req_json(w, "p", "p robot.ptu get_pan_tilt");
  ck_assert_int_eq(cJSON_GetArraySize(j), 2);
  *pan = cJSON_GetArrayItem(j, 0)->valuedouble;
  *tilt = cJSON_GetArrayItem(j, 1)->valuedouble;
  cJSON_Delete(j);
}

START_TEST(test_properties) {
  cJSON *j = us_req_json(w, "g", "g robot.ptu get_configurations");
  const cJSON *c = cJSON_GetObjectItemCaseSensitive(j, "configurations");
  ck_assert_double_eq(us_num(c, "Speed"), 0.5);
  ck_assert_double_eq(us_num(c, "Tolerance"), 0.01);
  ck_assert(cJSON_IsFalse(cJSON_GetObjectItemCaseSensitive(c, "Manual")));
  cJSON_Delete(j);
  cJSON *d = joints_data("robot.ptu");
  us_keys_exactly(d, "pan,tilt");
  cJSON_Delete(d);
}
END_TEST

START_TEST(test_set_pan_tilt_at_speed) {
  int t = run("a robot.ptu set_pan_tilt [0.5, -0.25]");
  EXPECT_CAPTURED(C1, "a SUCCESS\n");
  /* 0.5 rad at 0.5 rad/s: one second, 60 ticks, plus the tick that sees it */
  ck_assert_msg(t >= 60 && t <= 62, "took %d ticks", t);
  /* stopped within the Tolerance (0.01) of the target, as MORSE's unit */
  double pan, tilt;
  pan_tilt(&pan, &tilt);
  ck_assert_double_eq_tol(pan, 0.5, 0.01);
  ck_assert_double_eq_tol(tilt, -0.25, 0.01);
  ck_assert_double_eq(joints_field("robot.ptu.posture", "pan"), pan);
  ck_assert_double_eq(joints_field("robot.ptu.posture", "tilt"), tilt);
}
END_TEST

START_TEST(test_half_way) {
  DISP_EQ(C1, "a robot.ptu set_pan_tilt [1.0, 0.0]", "");
  step(30); /* half a second at 0.5 rad/s */
  ck_assert_double_eq_tol(joints_field("robot.ptu.posture", "pan"), 0.25, 0.01);
  ck_assert_int_eq(ncap, 0);
}
END_TEST

START_TEST(test_mounted_pose_turns) {
  run("a robot.ptu set_pan_tilt [1.0, 0.3]");
  double pan, tilt;
  pan_tilt(&pan, &tilt);
  ck_assert_double_eq_tol(pan, 1.0, 0.01);
  ck_assert_double_eq_tol(tilt, 0.3, 0.01);
  cJSON *p = joints_data("robot.ptu.pose"), *b = joints_data("robot.base");
  /* (the ATRV itself rests tilted by some 1e-5 rad) */
  ck_assert_double_eq_tol(us_num(p, "yaw") - us_num(b, "yaw"), pan, 1e-4);
  ck_assert_double_eq_tol(us_num(p, "pitch") - us_num(b, "pitch"), tilt, 1e-4);
  ck_assert_double_eq_tol(us_num(b, "yaw"), 0.0, 1e-4);
  /* it turned about the tilt pivot (0.01, 0, 0.035) of the unit: the
   * origin moved by Rz(pan) (pivot - Ry(tilt) pivot) */
  double px = 0.01, pz = 0.035, c = cos(tilt), s = sin(tilt);
  double ox = px - (c * px + s * pz), oz = pz - (-s * px + c * pz);
  ck_assert_double_eq_tol(us_num(p, "x") - us_num(b, "x"), cos(pan) * ox, 1e-4);
  ck_assert_double_eq_tol(us_num(p, "y") - us_num(b, "y"), sin(pan) * ox, 1e-4);
  ck_assert_double_eq_tol(us_num(p, "z") - us_num(b, "z"), oz, 1e-4);
  cJSON_Delete(p);
  cJSON_Delete(b);
}
END_TEST

START_TEST(test_look_at_point) {
  morsim_pose base = pose_of("robot.base");
  char line[256];
  snprintf(line, sizeof line, "l robot.ptu look_at_point [%.17g, %.17g, %.17g]", base.x, base.y + 1,
           base.z);
  run(line);
  EXPECT_CAPTURED(C1, "l SUCCESS\n");
  double pan, tilt;
  pan_tilt(&pan, &tilt);
  ck_assert_double_eq_tol(pan, M_PI / 2, 0.01);
  ck_assert_double_eq_tol(tilt, 0.0, 0.01);
  /* 1 m ahead, 1 m left, 1 m down: pan atan2(1, 1), tilt atan2(1, sqrt 2) */
  snprintf(line, sizeof line, "m robot.ptu look_at_point [%.17g, %.17g, %.17g]", base.x + 1,
           base.y + 1, base.z - 1);
  run(line);
  EXPECT_CAPTURED(C1, "m SUCCESS\n");
  pan_tilt(&pan, &tilt);
  ck_assert_double_eq_tol(pan, M_PI / 4, 0.01);
  ck_assert_double_eq_tol(tilt, atan2(1.0, sqrt(2.0)), 0.01);
}
END_TEST

START_TEST(test_look_at_object) {
  run("o robot.ptu look_at_object [\"chair\"]");
  EXPECT_CAPTURED(C1, "o SUCCESS\n");
  double pan, tilt;
  pan_tilt(&pan, &tilt);
  morsim_pose base = pose_of("robot.base");
  ck_assert_double_eq_tol(pan, M_PI / 2, 0.01);
  ck_assert_double_eq_tol(tilt, atan2(base.z - 0.01, 3.0), 0.01); /* MORSE's test: 0.466 */
  DISP_EQ(C1, "n robot.ptu look_at_object [\"nothing\"]",
          "n FAILED \"Object 'nothing' not found in scene. Can not look at it\"\n");
}
END_TEST

START_TEST(test_preempt) {
  DISP_EQ(C1, "a robot.ptu set_pan_tilt [1.0, 0.0]", "");
  step(10);
  DISP_EQ(C2, "b robot.ptu set_pan_tilt [-0.2, 0.0]", "");
  EXPECT_CAPTURED(C1, "a PREEMPTED\n");
  step_until_captured(2, 600);
  EXPECT_CAPTURED(C2, "b SUCCESS\n");
  EXPECT_NOTHING_MORE();
  ck_assert_double_eq_tol(joints_field("robot.ptu.posture", "pan"), -0.2, 0.01);
}
END_TEST

START_TEST(test_stream_target) {
  morsim__object *o = morsim__world_find(w, "robot.ptu");
  morsim__buf err = MORSIM__BUF_INIT;
  const char *line = "{\"pan\": -0.4, \"tilt\": 0.1}";
  ck_assert_int_eq(morsim__object_merge(o, line, strlen(line), &err), 2);
  morsim__buf_free(&err);
  step(120);
  ck_assert_double_eq_tol(joints_field("robot.ptu.posture", "pan"), -0.4, 0.01);
  ck_assert_double_eq_tol(joints_field("robot.ptu.posture", "tilt"), 0.1, 0.01);
}
END_TEST

START_TEST(test_parent_checked) {
  morsim_world *x = us_world_new(1);
  const char *bad =
      "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", \"components\": ["
      "{\"name\": \"r.posture\", \"type\": \"PTUPosture\", \"parent\": \"r.ptu\"}]}]}";
  ck_assert_int_lt(morsim_world_load_scene(x, bad, strlen(bad)), 0);
  ck_assert_msg(strstr(morsim_world_errmsg(x), "'parent' must name a component") != NULL, "%s",
                morsim_world_errmsg(x));
  morsim_world_free(x);
}
END_TEST

/* Mounts compose: a Pose on a PTU on the KUKA arm's end effector turns
 * with the arm's joints first, then with the unit's pan. */
static const char *arm_scene =
    "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
    "\"components\": ["
    "{\"name\": \"robot.arm\", \"type\": \"KukaLWR\", \"translate\": [0.5, 0, 0.9], "
    " \"services\": true},"
    "{\"name\": \"robot.arm.ptu\", \"type\": \"PTU\", \"parent\": \"robot.arm\", "
    " \"translate\": [0.5, 0, 2.2105], \"services\": true},"
    "{\"name\": \"robot.arm.ptu.cam\", \"type\": \"Pose\", \"parent\": \"robot.arm.ptu\", "
    " \"translate\": [0.5, 0, 2.2105]}]}]}";

START_TEST(test_nested_mounts) {
  teardown();
  joints_start(arm_scene);
  morsim_pose arm = pose_of("robot.arm");
  /* kuka_2 at -90 degrees lays the arm along +x, kuka_1 at 0.5 turns it
   * about the vertical: the tip is 1 m from kuka_2's pivot */
  US_REQ_EQ(w, "a robot.arm set_rotations [[0.5, -1.5707963267948966]]", "a SUCCESS\n");
  DISP_EQ(C1, "p robot.arm.ptu set_pan_tilt [0.3, 0.0]", "");
  step_until_captured(1, 600);
  EXPECT_CAPTURED(C1, "p SUCCESS\n");
  cJSON *pt = us_req_json(w, "g", "g robot.arm.ptu get_pan_tilt");
  double pan = cJSON_GetArrayItem(pt, 0)->valuedouble;
  cJSON_Delete(pt);
  ck_assert_double_eq_tol(pan, 0.3, 0.01);
  cJSON *c = joints_data("robot.arm.ptu.cam");
  ck_assert_double_eq_tol(us_num(c, "x") - arm.x, cos(0.5) * 1.0, 0.01);
  ck_assert_double_eq_tol(us_num(c, "y") - arm.y, sin(0.5) * 1.0, 0.01);
  ck_assert_double_eq_tol(us_num(c, "z") - arm.z, 0.3105, 0.01);
  /* the unit's z now points along the arm: R = Rz(0.5) Ry(pi/2) Rz(pan),
   * whose R[2][0] is -cos(pan), so pitch = asin(cos(pan)) */
  ck_assert_double_eq_tol(us_num(c, "pitch"), asin(cos(pan)), 1e-3);
  cJSON_Delete(c);
  /* with the arm upright again the pan is a yaw on top of kuka_1's */
  US_REQ_EQ(w, "b robot.arm set_rotations [[0.5, 0.0]]", "b SUCCESS\n");
  step(1);
  c = joints_data("robot.arm.ptu.cam");
  ck_assert_double_eq_tol(us_num(c, "yaw"), 0.5 + pan, 1e-3);
  ck_assert_double_eq_tol(us_num(c, "x") - arm.x, 0.0, 0.01);
  ck_assert_double_eq_tol(us_num(c, "z") - arm.z, 1.3105, 0.01);
  cJSON_Delete(c);
}
END_TEST

int main(void) {
  Suite *s = suite_create("type_ptu");
  TCase *tc = tcase_create("ptu");
  tcase_add_checked_fixture(tc, setup_ptu, teardown);
  tcase_add_test(tc, test_properties);
  tcase_add_test(tc, test_set_pan_tilt_at_speed);
  tcase_add_test(tc, test_half_way);
  tcase_add_test(tc, test_mounted_pose_turns);
  tcase_add_test(tc, test_look_at_point);
  tcase_add_test(tc, test_look_at_object);
  tcase_add_test(tc, test_preempt);
  tcase_add_test(tc, test_stream_target);
  tcase_add_test(tc, test_parent_checked);
  tcase_add_test(tc, test_nested_mounts);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? 1 : 0;
}
