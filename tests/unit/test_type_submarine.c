/* Submarine (reference §4.4): 1 kg, NoGravity as MORSE had it (like the
 * RMax). MORSE's submarine_testing drove it with a Destination at 2 m/s:
 * 6 m along x in 3 s at its depth, 9.7 m (tolerance 0.3) after 5 s, then
 * along y and down to the next depth. The ground plane of morsim's scenes
 * is at z = 0 everywhere, so here it runs 20 m up instead of 20 m down.
 * Undriven, it sinks. */
#include <check.h>
#include <math.h>

#include "aerial_support.h"

#define DEST                                                                              \
  "{\"name\": \"robot.destination\", \"type\": \"Destination\", \"properties\": "        \
  "{\"Speed\": 2.0, \"Tolerance\": 0.3, \"RemainAtDestination\": true}}"

START_TEST(test_destination_at_depth) {
  morsim_world *w = rs_world("Submarine", "\"translate\": [0, 200, 20]", DEST, 0);
  ck_assert(rs_type("Submarine")->robot->body.lift_only);
  as_run(w, 1.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x) < 0.02 && fabs(p.y - 200) < 0.02 && fabs(p.z - 20) < 0.01,
                "(%.3f, %.3f, %.3f) at rest", p.x, p.y, p.z);
  as_send(w, "robot.destination", "{\"x\": 10.0, \"y\": 200.0, \"z\": 20.0}");
  as_run(w, 3.0);
  p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - 6.0) < 0.1 && fabs(p.z - 20) < 0.1 && fabs(p.y - 200) < 0.02,
                "(%.3f, %.3f, %.3f) after 3 s", p.x, p.y, p.z);
  ck_assert_double_eq_tol(p.yaw, 0.0, 0.02);
  ck_assert_double_eq_tol(p.pitch, 0.0, 0.02);
  as_run(w, 2.0);
  p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - 9.7) < 0.1 && fabs(p.z - 20) < 0.1, "x %.3f z %.3f after 5 s", p.x,
                p.z);
  as_send(w, "robot.destination", "{\"x\": 9.7, \"y\": 200.0, \"z\": 10.0}");
  as_run(w, 6.0);
  p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.z - 10.3) < 0.3 && fabs(p.x - 9.7) < 0.05, "x %.3f z %.3f", p.x, p.z);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_sinks_undriven) {
  morsim_world *w = rs_world("Submarine", "\"translate\": [0, 0, 20]", "", 0);
  as_run(w, 1.0);
  ck_assert_msg(rs_pose(w, "robot").z < 15.5, "z %.3f", rs_pose(w, "robot").z);
  morsim_world_free(w);
}
END_TEST

static Suite *submarine_suite(void) {
  Suite *s = suite_create("submarine");
  TCase *tc = tcase_create("depth");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_destination_at_depth);
  tcase_add_test(tc, test_sinks_undriven);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(submarine_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
