/* B21 (reference §4.4): its model's numbers (6 kg, the 0.534 m by 0.94 m collision cylinder, its bottom at the origin),
 * its rest at z = 0 after settling, GroundRobot set (the builder's
 * GroundRobot class) as get_properties shows, and MotionVW driving it
 * (1 m/s for 2 s: 2 m; a GroundRobot keeps its height). */
#include <check.h>

#include "robot_support.h"

#define VW "{\"name\": \"robot.motion\", \"type\": \"MotionVW\", \"services\": true}"

START_TEST(test_model_numbers) {
  const morsim__type *t = rs_type("B21");
  ck_assert_int_eq(t->kind, MORSIM_KIND_ROBOT);
  const morsim__robot_model *m = t->robot;
  ck_assert_double_eq(m->body.mass, 6.0);
  ck_assert_int_eq(m->body.shape, MORSIM__SHAPE_CYLINDER);
  ck_assert_double_eq_tol(m->body.size[0], 0.534 / 2, 1e-3);
  ck_assert_double_eq_tol(m->body.size[1], 0.94, 1e-9);
  ck_assert_double_eq(m->rest_z, 0.0);
  ck_assert_double_eq_tol(rs_model_bottom(m), 0.0, 1e-9); /* it stands on the ground */
  ck_assert_int_eq(m->ground_robot, 1);
  ck_assert_int_eq(m->no_body, 0);
  ck_assert_ptr_null(m->wheels);
}
END_TEST

START_TEST(test_rests_where_it_starts) {
  morsim_world *w = rs_world("B21", "", "", 0);
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  cJSON *j = rs_pose_data(w);
  ck_assert_msg(fabs(us_num(j, "z") - 0.0) < 0.002, "z = %.4f", us_num(j, "z"));
  ck_assert_double_eq_tol(us_num(j, "x"), 0.0, 1e-3);
  ck_assert_double_eq_tol(us_num(j, "pitch"), 0.0, 0.01);
  ck_assert_double_eq_tol(us_num(j, "roll"), 0.0, 0.01);
  cJSON_Delete(j);
  /* a builder translate(z=0.5) drops it back there */
  morsim_world_free(w);
  w = rs_world("B21", "\"translate\": [1, 0, 0.5]", "", 0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").z, 0.0 + 0.5, 1e-12);
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.z - 0.0) < 0.005, "z = %.4f after falling 0.5 m", p.z);
  ck_assert_double_eq_tol(p.x, 1.0, 0.01);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_ground_robot_property) {
  morsim_world *w = rs_world("B21", "", "", 0);
  cJSON *answer;
  const cJSON *props = rs_properties(w, &answer);
  us_keys_exactly(props, "NoGravity,GroundRobot");
  ck_assert(cJSON_IsTrue(rs_prop_value(props, "GroundRobot")));
  ck_assert(cJSON_IsFalse(rs_prop_value(props, "NoGravity")));
  cJSON_Delete(answer);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_motion_vw_drives_it) {
  morsim_world *w = rs_world("B21", "", VW, 0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - 2.0) < 0.02, "x = %.4f after 2 s at 1 m/s", p.x);
  ck_assert_double_eq_tol(p.y, 0.0, 0.01);
  ck_assert_double_eq_tol(p.z, 0.0, 0.005);
  ck_assert_double_eq_tol(p.pitch, 0.0, 0.01);
  morsim_world_free(w);
}
END_TEST

static Suite *make_suite(void) {
  Suite *s = suite_create("b21");
  TCase *tc = tcase_create("b21");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_model_numbers);
  tcase_add_test(tc, test_rests_where_it_starts);
  tcase_add_test(tc, test_ground_robot_property);
  tcase_add_test(tc, test_motion_vw_drives_it);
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
