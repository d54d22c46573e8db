/* MotionVWDiff (reference §4.2): MORSE's fields (v, w), services
 * (set_speed, stop) and 60 Hz; on a robot without differential-drive
 * wheels (MORSE crashed) the world does not start and the log says why;
 * on a Pioneer3DX it drives by the wheels (test_type_pioneer3dx.c has the
 * distances), and a raised robot still falls while driven. */
#include <check.h>

#include "robot_support.h"

#define DIFF "{\"name\": \"robot.motion\", \"type\": \"MotionVWDiff\", \"services\": true}"

START_TEST(test_table_is_morses) {
  const morsim__type *t = rs_type("MotionVWDiff");
  ck_assert_int_eq(t->kind, MORSIM_KIND_ACTUATOR);
  ck_assert_int_eq(t->nfields, 2);
  ck_assert_str_eq(t->fields[0].name, "v");
  ck_assert_str_eq(t->fields[1].name, "w");
  ck_assert_str_eq(t->fields[0].doc, "linear velocity in x direction (forward movement) (m/s)");
  ck_assert_str_eq(t->fields[1].doc, "angular velocity (rad/s)");
  ck_assert_int_eq(t->nprops, 0);
  ck_assert_int_eq(t->nservices, 2);
  ck_assert_str_eq(t->services[0].name, "set_speed");
  ck_assert_int_eq(t->services[0].nparams, 2);
  ck_assert_str_eq(t->services[1].name, "stop");
  ck_assert_double_eq(t->frequency, 60.0);
}
END_TEST

static void refused_on(const char *robot_type) {
  morsim_world *w = NULL;
  us_log log = {0};
  ck_assert_int_eq(morsim_world_new(&w), 0);
  ck_assert_int_eq(morsim_world_set_log_callback(w, us_log_fn, &log), 0);
  ck_assert_int_eq(morsim_world_set_service_port(w, 0), 0);
  ck_assert_int_eq(morsim_robot_add(w, robot_type, "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVWDiff", "robot.motion"), 0);
  ck_assert_int_eq(morsim_world_start(w), MORSIM_EINVAL);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), "robot.motion"));
  ck_assert_msg(log.count >= 1 && strstr(log.last, "differential-drive") &&
                    strstr(log.last, robot_type),
                "log: %s", log.last);
  morsim_world_free(w);
}

START_TEST(test_refused_on_a_robot_without_wheels) {
  refused_on("ATRV");
  refused_on("FakeRobot");
  refused_on("B21");
}
END_TEST

START_TEST(test_services) {
  morsim_world *w = rs_world("Pioneer3DX", "", DIFF, 0);
  US_REQ_EQ(w, "1 robot.motion set_speed [0.3, -0.2]", "1 SUCCESS\n");
  morsim__object *m = morsim__world_find(w, "robot.motion");
  ck_assert_double_eq(((double *)m->state)[0], 0.3);
  ck_assert_double_eq(((double *)m->state)[1], -0.2);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  /* w_l = -(v - w t/2) / R over FixTurningSpeed 0.52 */
  ck_assert_double_eq_tol(((double *)m->state)[2], -(0.3 + 0.2 * 0.26) / 0.09775, 1e-9);
  ck_assert_double_eq_tol(((double *)m->state)[3], -(0.3 - 0.2 * 0.26) / 0.09775, 1e-9);
  US_REQ_EQ(w, "2 robot.motion stop", "2 SUCCESS\n");
  ck_assert_double_eq(((double *)m->state)[0], 0.0);
  ck_assert_double_eq(((double *)m->state)[1], 0.0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_double_eq(((double *)m->state)[2], 0.0); /* the wheels stopped */
  morsim_world_free(w);
}
END_TEST

START_TEST(test_a_raised_robot_falls_while_driven) {
  morsim_world *w = rs_world("SegwayRMP400", "\"translate\": [0, 0, 0.1]", DIFF, 0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").z, 0.30, 1e-12);
  US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.z - 0.20) < 0.005, "z = %.4f: the wheels held it up", p.z);
  ck_assert_msg(p.x > 0.9, "x = %.4f", p.x);
  morsim_world_free(w);
}
END_TEST

static Suite *make_suite(void) {
  Suite *s = suite_create("motion_vw_diff");
  TCase *tc = tcase_create("motion_vw_diff");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_table_is_morses);
  tcase_add_test(tc, test_refused_on_a_robot_without_wheels);
  tcase_add_test(tc, test_services);
  tcase_add_test(tc, test_a_raised_robot_falls_while_driven);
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
