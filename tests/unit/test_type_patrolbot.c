/* PatrolBot (reference §4.4), a WheeledRobot driven by MotionVWDiff:
 * from its .blend: 1 kg, wheel radius 0.0909, track 0.408, resting at z = 0.17; no FixTurningSpeed (0: the real track). Its properties as MORSE lists them (no GroundRobot), and driving:
 * v = 1 m/s for 2 s is 2 m; w = 0.5 rad/s for 2 s is 1 rad, with the
 * wheel speeds MORSE computes over the track it uses. */
#include <check.h>

#include "robot_support.h"
#include "components/wheeled.h"

#define DIFF "{\"name\": \"robot.motion\", \"type\": \"MotionVWDiff\", \"services\": true}"

START_TEST(test_model_numbers) {
  const morsim__robot_model *m = rs_type("PatrolBot")->robot;
  ck_assert_double_eq(m->body.mass, 1.0);
  ck_assert_double_eq(m->rest_z, 0.17);
  ck_assert_double_eq_tol(rs_model_bottom(m), 0.0, 1e-9);
  ck_assert_int_eq(m->ground_robot, 0);
  ck_assert_ptr_nonnull(m->wheels);
  ck_assert_double_eq_tol(m->wheels->radius, 0.0909, 1e-9);
  ck_assert_double_eq_tol(m->wheels->track, 0.408, 1e-9);
}
END_TEST

START_TEST(test_rests_at_its_height) {
  morsim_world *w = rs_world("PatrolBot", "", "", 0);
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  cJSON *j = rs_pose_data(w);
  ck_assert_msg(fabs(us_num(j, "z") - 0.17) < 0.002, "z = %.4f", us_num(j, "z"));
  ck_assert_double_eq_tol(us_num(j, "pitch"), 0.0, 0.01);
  cJSON_Delete(j);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_properties) {
  morsim_world *w = rs_world("PatrolBot", "", "", 0);
  cJSON *answer;
  const cJSON *props = rs_properties(w, &answer);
  us_keys_exactly(props, "NoGravity,GroundRobot,HasSuspension,FixTurningSpeed");
  ck_assert(cJSON_IsFalse(rs_prop_value(props, "GroundRobot")));
  ck_assert(cJSON_IsFalse(rs_prop_value(props, "HasSuspension")));
  ck_assert_double_eq(rs_prop_value(props, "FixTurningSpeed")->valuedouble, 0.0);
  cJSON_Delete(answer);
  morsim__object *r = morsim__world_find(w, "robot");
  const morsim__wheeled_state *s = (const morsim__wheeled_state *)r->state;
  ck_assert_str_eq(s->wheel_fl, "Wheel_L");
  ck_assert_str_eq(s->wheel_fr, "Wheel_R");
  ck_assert_str_eq(s->wheel_rl, "None");
  ck_assert_str_eq(s->wheel_rr, "None");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_wheel_speeds_over_the_track_used) {
  const morsim__wheels *wh = rs_type("PatrolBot")->robot->wheels;
  morsim__wheeled_state s = {.fix_turning = 0.0};
  double track = morsim__wheels_track(wh, &s);
  ck_assert_double_eq(track, 0.408);
  double l, r;
  ck_assert_int_eq(morsim__wheels_speeds(wh, track, 0.5, 0.5, &l, &r), 1);
  ck_assert_double_eq_tol(l, -(0.5 - track / 2 * 0.5) / 0.0909, 1e-12);
  ck_assert_double_eq_tol(r, -(0.5 + track / 2 * 0.5) / 0.0909, 1e-12);
  s.fix_turning = 0.0; /* the real track */
  ck_assert_double_eq(morsim__wheels_track(wh, &s), 0.408);
}
END_TEST

START_TEST(test_drive_forward_and_turn) {
  morsim_world *w = rs_world("PatrolBot", "", DIFF, 0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - 2.0) < 0.03, "x = %.4f after 2 s at 1 m/s", p.x);
  ck_assert_double_eq_tol(p.y, 0.0, 0.01);
  ck_assert_double_eq_tol(p.z, 0.17, 0.005);
  US_REQ_EQ(w, "2 robot.motion set_speed [0.0, 0.5]", "2 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  morsim_pose q = rs_pose(w, "robot");
  ck_assert_msg(fabs(q.yaw - 1.0) < 0.03, "yaw = %.4f after 2 s at 0.5 rad/s", q.yaw);
  ck_assert_msg(fabs(q.x - p.x) < 0.03, "turning on the spot moved x by %.4f", q.x - p.x);
  morsim_world_free(w);
}
END_TEST

static Suite *make_suite(void) {
  Suite *s = suite_create("patrolbot");
  TCase *tc = tcase_create("patrolbot");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_model_numbers);
  tcase_add_test(tc, test_rests_at_its_height);
  tcase_add_test(tc, test_properties);
  tcase_add_test(tc, test_wheel_speeds_over_the_track_used);
  tcase_add_test(tc, test_drive_forward_and_turn);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(make_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
