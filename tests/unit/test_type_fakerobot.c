/* FakeRobot (reference §4.4): an Empty with no body, only a parent for
 * stand-alone sensors. Its Pose reads its builder pose (and the sensor's
 * offset on it), its Clock runs, its velocity is zero, a MotionVW on it
 * neither crashes nor moves it, set_object_position moves it and
 * reset_objects puts it back. */
#include <check.h>

#include "robot_support.h"

#define FAKE_POSE "\"pose\": [1, 2, 3, 0, 0, 0.5]"
#define SENSORS                                                                          \
  "{\"name\": \"robot.off\", \"type\": \"Pose\", \"services\": true, \"translate\": [0.5, 0, 0]}," \
  "{\"name\": \"robot.clock\", \"type\": \"Clock\", \"services\": true},"                \
  "{\"name\": \"robot.motion\", \"type\": \"MotionVW\", \"services\": true}"

static cJSON *data_of(morsim_world *w, const char *name) {
  char buf[1024];
  int n = morsim_component_get_data(w, name, buf, sizeof buf);
  ck_assert_int_gt(n, 0);
  cJSON *j = cJSON_ParseWithLength(buf, (size_t)n);
  ck_assert_ptr_nonnull(j);
  return j;
}

START_TEST(test_model_has_no_body) {
  const morsim__robot_model *m = rs_type("FakeRobot")->robot;
  ck_assert_int_eq(m->no_body, 1);
  ck_assert_double_eq(m->rest_z, 0.0);
  ck_assert_int_eq(m->ground_robot, 0);
  ck_assert_ptr_null(m->wheels);
  morsim_world *w = rs_world("FakeRobot", "", "", 0);
  ck_assert_ptr_null(morsim__world_find(w, "robot")->body);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_double_eq(rs_pose(w, "robot").z, 0.0); /* no gravity on an Empty */
  morsim_world_free(w);
}
END_TEST

START_TEST(test_sensors_read_the_builder_pose) {
  morsim_world *w = rs_world("FakeRobot", FAKE_POSE, SENSORS, 0);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  cJSON *j = rs_pose_data(w);
  ck_assert_double_eq_tol(us_num(j, "x"), 1.0, 1e-12);
  ck_assert_double_eq_tol(us_num(j, "y"), 2.0, 1e-12);
  ck_assert_double_eq_tol(us_num(j, "z"), 3.0, 1e-12);
  ck_assert_double_eq_tol(us_num(j, "yaw"), 0.5, 1e-12);
  cJSON_Delete(j);
  /* a sensor 0.5 m ahead on it rides on its pose */
  j = data_of(w, "robot.off");
  ck_assert_double_eq_tol(us_num(j, "x"), 1.0 + 0.5 * cos(0.5), 1e-12);
  ck_assert_double_eq_tol(us_num(j, "y"), 2.0 + 0.5 * sin(0.5), 1e-12);
  ck_assert_double_eq_tol(us_num(j, "yaw"), 0.5, 1e-12);
  cJSON_Delete(j);
  j = data_of(w, "robot.clock");
  ck_assert_double_eq_tol(us_num(j, "timestamp"), 1.0, 1e-9);
  cJSON_Delete(j);
  double lin[3] = {1, 1, 1}, ang[3] = {1, 1, 1};
  morsim__object_velocity(morsim__world_find(w, "robot.off"), lin, ang);
  for (int i = 0; i < 3; i++) {
    ck_assert_double_eq(lin[i], 0.0);
    ck_assert_double_eq(ang[i], 0.0);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_motion_vw_does_nothing) {
  morsim_world *w = rs_world("FakeRobot", FAKE_POSE, SENSORS, 0);
  US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.5]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_double_eq(p.x, 1.0);
  ck_assert_double_eq(p.y, 2.0);
  ck_assert_double_eq_tol(p.yaw, 0.5, 1e-12);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_set_object_position_and_reset) {
  morsim_world *w = rs_world("FakeRobot", FAKE_POSE, SENSORS, 0);
  US_REQ_EQ(w, "1 simulation set_object_position [\"robot\", [5, 6, 7]]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *j = rs_pose_data(w);
  ck_assert_double_eq_tol(us_num(j, "x"), 5.0, 1e-12);
  ck_assert_double_eq_tol(us_num(j, "y"), 6.0, 1e-12);
  ck_assert_double_eq_tol(us_num(j, "z"), 7.0, 1e-12);
  ck_assert_double_eq_tol(us_num(j, "yaw"), 0.5, 1e-12); /* orientation kept */
  cJSON_Delete(j);
  US_REQ_EQ(w, "2 simulation set_object_position [\"robot\", [1e9, 0, 0]]",
            "2 FAILED \"Position of 'robot' out of range: every coordinate must be within 100000 m\"\n");
  ck_assert_ptr_nonnull(strstr(us_req(w, "3 simulation reset_objects"), "3 SUCCESS"));
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_double_eq(p.x, 1.0);
  ck_assert_double_eq(p.y, 2.0);
  ck_assert_double_eq(p.z, 3.0);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_scene_queries_do_not_see_it) {
  morsim_world *w = rs_world("FakeRobot", FAKE_POSE, SENSORS, 0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  /* straight down through its origin: the ground, 3 m below it */
  double from[3] = {1, 2, 10}, down[3] = {0, 0, -1};
  morsim__ray_hit hit;
  ck_assert_int_eq(morsim__query_ray(w->query, from, down, 20.0, NULL, &hit), 1);
  ck_assert_ptr_null(hit.owner);
  ck_assert_int_eq(hit.is_body, 0);
  ck_assert_double_eq_tol(hit.distance, 10.0, 1e-9);
  morsim_world_free(w);
}
END_TEST

static Suite *make_suite(void) {
  Suite *s = suite_create("fakerobot");
  TCase *tc = tcase_create("fakerobot");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_model_has_no_body);
  tcase_add_test(tc, test_sensors_read_the_builder_pose);
  tcase_add_test(tc, test_motion_vw_does_nothing);
  tcase_add_test(tc, test_set_object_position_and_reset);
  tcase_add_test(tc, test_scene_queries_do_not_see_it);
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
