/* ATRV (reference §4.1): it rests with its origin at z = 0.10 and stays
 * there; a scene's translate adds to that rest height (rotate alone keeps
 * it, pose is absolute, a component's translate is relative to its robot).
 * Moved from test_world.c and test_scene.c. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define US_DRIVE_FIXTURE /* drive_world, pose_data */
#include "unit_support.h"

static int load(morsim_world *w, const char *json) {
  return morsim_world_load_scene(w, json, strlen(json));
}

START_TEST(test_atrv_rests_at_z_0_10) {
  morsim_world *d = drive_world(0);
  ck_assert_int_eq(morsim_world_step(d, 60), 0);
  cJSON *j = pose_data(d);
  double z = us_num(j, "z");
  ck_assert_msg(fabs(z - 0.10) <= 0.002, "ATRV Pose z = %.5f after 1 s, expected 0.10", z);
  ck_assert_double_eq_tol(us_num(j, "x"), 0.0, 0.002);
  ck_assert_double_eq_tol(us_num(j, "roll"), 0.0, 0.01);
  ck_assert_double_eq_tol(us_num(j, "pitch"), 0.0, 0.01);
  ck_assert_double_eq_tol(us_num(j, "timestamp"), 1.0, 1e-9);
  cJSON_Delete(j);
  /* and it stays there */
  ck_assert_int_eq(morsim_world_step(d, 240), 0);
  j = pose_data(d);
  ck_assert_double_eq_tol(us_num(j, "z"), 0.10, 0.002);
  cJSON_Delete(j);
  morsim_world_free(d);
}
END_TEST

START_TEST(test_translate_adds_to_atrv_rest_z) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(load(w, "{\"morsim_scene\": 1, \"robots\": ["
                        "{\"name\": \"up\", \"type\": \"ATRV\", \"translate\": [1, 2, 0.5]},"
                        "{\"name\": \"flat\", \"type\": \"ATRV\", \"translate\": [4, 0, -0.10]},"
                        "{\"name\": \"rot\", \"type\": \"ATRV\", \"rotate\": [0, 0, 1.0]},"
                        "{\"name\": \"abs\", \"type\": \"ATRV\", \"pose\": [-4, 0, 0.5, 0, 0, 0],"
                        " \"components\": [{\"name\": \"abs.p\", \"type\": \"Pose\","
                        " \"translate\": [0.5, 0, 0.2]}]}]}"),
                   0);
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "up", &p), 0);
  ck_assert_double_eq_tol(p.x, 1.0, 1e-12);
  ck_assert_double_eq_tol(p.y, 2.0, 1e-12);
  ck_assert_double_eq_tol(p.z, 0.60, 1e-12); /* 0.10 + 0.5 */
  ck_assert_int_eq(morsim_object_get_pose(w, "flat", &p), 0);
  ck_assert_double_eq_tol(p.z, 0.0, 1e-12); /* MORSE tests' translate(z=-0.10) */
  ck_assert_int_eq(morsim_object_get_pose(w, "rot", &p), 0);
  ck_assert_double_eq_tol(p.z, 0.10, 1e-12); /* rotate alone keeps the rest z */
  ck_assert_double_eq_tol(p.yaw, 1.0, 1e-12);
  ck_assert_int_eq(morsim_object_get_pose(w, "abs", &p), 0);
  ck_assert_double_eq_tol(p.z, 0.5, 1e-12); /* pose is absolute */
  /* a component's translate is relative to its robot, not added to 0.10 */
  ck_assert_int_eq(morsim_object_get_pose(w, "abs.p", &p), 0);
  ck_assert_double_eq_tol(p.x, -3.5, 1e-12);
  ck_assert_double_eq_tol(p.z, 0.7, 1e-12);

  /* after a second of physics the raised robot has fallen to its rest z */
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_int_eq(morsim_object_get_pose(w, "up", &p), 0);
  ck_assert_double_eq_tol(p.z, 0.10, 0.005);
  ck_assert_double_eq_tol(p.x, 1.0, 0.01);
  morsim_world_free(w);
}
END_TEST

static Suite *atrv_suite(void) {
  Suite *s = suite_create("atrv");
  TCase *tc = tcase_create("rest");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_atrv_rests_at_z_0_10);
  tcase_add_test(tc, test_translate_adds_to_atrv_rest_z);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(atrv_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
