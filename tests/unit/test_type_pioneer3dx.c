/* Pioneer3DX (reference §4.4): MORSE's 9 kg differential-drive robot. Its
 * model's numbers, its rest at z = 0.10 and its get_properties' keys and
 * values are test_robot_types.c's row; here what is its own: FixTurningSpeed
 * listed as MORSE's double _fix_turning, the builder's caster, friction and
 * influence builder-only (not set_property's), MORSE's wheel speeds, and
 * MotionVWDiff driving it: 0.5 m/s for 2 s is 1 m, 0.5 rad/s for 2 s is
 * 1 rad, set_property FixTurningSpeed. */
#include <check.h>

#include "robot_support.h"
#include "components/wheeled.h"

#define DIFF "{\"name\": \"robot.motion\", \"type\": \"MotionVWDiff\", \"services\": true}"

START_TEST(test_properties_as_morse_lists_them) {
  morsim_world *w = rs_world("Pioneer3DX", "", "", 0);
  cJSON *answer;
  const cJSON *props = rs_properties(w, &answer);
  /* PhysicsDifferentialRobot's (the keys and values: test_robot_types.c) */
  const cJSON *fix = cJSON_GetObjectItemCaseSensitive(props, "FixTurningSpeed");
  ck_assert_str_eq(cJSON_GetArrayItem(fix, 1)->valuestring, "double");
  ck_assert_str_eq(cJSON_GetArrayItem(fix, 3)->valuestring, "_fix_turning");
  cJSON_Delete(answer);
  /* the builder's game properties are its own, not set_property's */
  morsim__object *r = morsim__world_find(w, "robot");
  const morsim__wheeled_state *s = (const morsim__wheeled_state *)r->state;
  ck_assert_str_eq(s->caster, "CasterWheel");
  ck_assert_double_eq(s->friction, 0.8);
  ck_assert_double_eq(s->influence, 0.1);
  ck_assert_ptr_nonnull(strstr(us_req(w, "s robot set_property [\"Influence\", 1.0]"), "FAILED"));
  morsim_world_free(w);
}
END_TEST

START_TEST(test_wheel_speeds_are_morses) {
  const morsim__wheels *wh = rs_type("Pioneer3DX")->robot->wheels;
  double l, r;
  /* forward: both wheels -v/R (negative is forward) */
  ck_assert_int_eq(morsim__wheels_speeds(wh, 0.52, 1.0, 0.0, &l, &r), 1);
  ck_assert_double_eq_tol(l, -1.0 / 0.09775, 1e-9);
  ck_assert_double_eq_tol(r, -1.0 / 0.09775, 1e-9);
  /* turning left on the spot over FixTurningSpeed's 0.52 m */
  ck_assert_int_eq(morsim__wheels_speeds(wh, 0.52, 0.0, 1.0, &l, &r), 1);
  ck_assert_double_eq_tol(l, 0.26 / 0.09775, 1e-9);
  ck_assert_double_eq_tol(r, -0.26 / 0.09775, 1e-9);
  double v, om;
  morsim__wheels_body_speed(wh, 0.52, l, r, &v, &om);
  ck_assert_double_eq_tol(v, 0.0, 1e-12);
  ck_assert_double_eq_tol(om, 1.0, 1e-12);
  /* below 0.001 on both: the wheels stop */
  ck_assert_int_eq(morsim__wheels_speeds(wh, 0.52, 0.0009, -0.0009, &l, &r), 0);
  ck_assert_double_eq(l, 0.0);
  ck_assert_double_eq(r, 0.0);
}
END_TEST

START_TEST(test_motion_vw_diff_forward_1m) {
  morsim_world *w = rs_world("Pioneer3DX", "", DIFF, 0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0); /* settled */
  US_REQ_EQ(w, "1 robot.motion set_speed [0.5, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - 1.0) < 0.02, "x = %.4f after 2 s at 0.5 m/s", p.x);
  ck_assert_double_eq_tol(p.y, 0.0, 0.01);
  ck_assert_double_eq_tol(p.yaw, 0.0, 0.01);
  ck_assert_double_eq_tol(p.z, 0.10, 0.005);
  /* the wheels turned at MORSE's speed: -v/R */
  morsim__object *m = morsim__world_find(w, "robot.motion");
  ck_assert_double_eq_tol(((double *)m->state)[2], -0.5 / 0.09775, 1e-9);
  /* stop holds it */
  US_REQ_EQ(w, "2 robot.motion stop", "2 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  morsim_pose q = rs_pose(w, "robot");
  ck_assert_msg(fabs(q.x - p.x) < 0.02, "slid %.4f m after stop", q.x - p.x);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_motion_vw_diff_turn_1rad) {
  morsim_world *w = rs_world("Pioneer3DX", "", DIFF, 0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  US_REQ_EQ(w, "1 robot.motion set_speed [0.0, 0.5]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.yaw - 1.0) < 0.02, "yaw = %.4f after 2 s at 0.5 rad/s", p.yaw);
  ck_assert_double_eq_tol(p.x, 0.0, 0.01);
  ck_assert_double_eq_tol(p.y, 0.0, 0.01);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_set_property_fix_turning_speed) {
  morsim_world *w = rs_world("Pioneer3DX", "", DIFF, 0);
  morsim__object *m = morsim__world_find(w, "robot.motion");
  US_REQ_EQ(w, "1 robot.motion set_speed [0.0, 1.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_double_eq_tol(((double *)m->state)[2], 0.26 / 0.09775, 1e-9); /* over 0.52 m */
  /* 0.0: the real track, as MORSE's PhysicsDifferentialRobot */
  US_REQ_EQ(w, "2 robot set_property [\"FixTurningSpeed\", 0.0]", "2 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_double_eq_tol(((double *)m->state)[2], 0.3412 / 2 / 0.09775, 1e-9);
  /* the robot still turns at the commanded rate */
  ck_assert_int_eq(morsim_world_step(w, 59), 0);
  morsim_pose p0 = rs_pose(w, "robot");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  morsim_pose p1 = rs_pose(w, "robot");
  ck_assert_msg(fabs(p1.yaw - p0.yaw - 1.0) < 0.02, "turned %.4f rad in 1 s at 1 rad/s",
                p1.yaw - p0.yaw);
  /* HasSuspension is taken (and drives as False: MORSE crashed on True) */
  US_REQ_EQ(w, "3 robot set_property [\"HasSuspension\", true]", "3 SUCCESS\n");
  ck_assert_ptr_nonnull(strstr(us_req(w, "4 robot set_property [\"FixTurningSpeed\", -1.0]"),
                               "4 FAILED"));
  morsim_world_free(w);
}
END_TEST

static Suite *pioneer_suite(void) {
  Suite *s = suite_create("pioneer3dx");
  TCase *tc = tcase_create("pioneer3dx");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_properties_as_morse_lists_them);
  tcase_add_test(tc, test_wheel_speeds_are_morses);
  tcase_add_test(tc, test_motion_vw_diff_forward_1m);
  tcase_add_test(tc, test_motion_vw_diff_turn_1rad);
  tcase_add_test(tc, test_set_property_fix_turning_speed);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(pioneer_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
