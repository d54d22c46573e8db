/* QUAD2012 (reference §4.4): MORSE's kinematic quadrotor, no collision:
 * no body here; it does not fall, scene queries do not see it, its Pose
 * reads its builder pose, a Teleport moves it, a MotionVW cannot. */
#include <check.h>
#include <math.h>

#include "aerial_support.h"

START_TEST(test_no_body) {
  morsim_world *w = rs_world("QUAD2012", "\"translate\": [1, 2, 5]",
                             "{\"name\": \"robot.tp\", \"type\": \"Teleport\", \"services\": "
                             "true}, {\"name\": \"robot.motion\", \"type\": \"MotionVW\"}",
                             0);
  morsim__object *o = morsim__world_find(w, "robot");
  ck_assert_ptr_null(o->body);
  as_send(w, "robot.motion", "{\"v\": 1.0, \"w\": 0.0}");
  as_run(w, 1.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(p.x == 1 && p.y == 2 && p.z == 5, "(%g, %g, %g)", p.x, p.y, p.z);
  cJSON *d = rs_pose_data(w);
  ck_assert_double_eq(cJSON_GetObjectItem(d, "z")->valuedouble, 5.0);
  cJSON_Delete(d);
  US_REQ_EQ(w, "t robot.tp translate [0.0, 0.0, 3.0]", "t SUCCESS\n");
  as_run(w, 0.1);
  ck_assert_double_eq_tol(rs_pose(w, "robot").z, 8.0, 1e-9);
  /* a ray straight down through it hits the ground */
  const double o3[3] = {1, 2, 20}, down[3] = {0, 0, -1};
  morsim__ray_hit hit;
  ck_assert_int_eq(morsim__query_ray(w->query, o3, down, 100.0, NULL, &hit), 1);
  ck_assert_ptr_null(hit.owner);
  ck_assert_double_eq_tol(hit.distance, 20.0, 1e-6);
  morsim_world_free(w);
}
END_TEST

static Suite *quad2012_suite(void) {
  Suite *s = suite_create("quad2012");
  TCase *tc = tcase_create("kinematic");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_no_body);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(quad2012_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
