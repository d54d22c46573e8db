/* set_friction on a driven robot (reference 4.4: MORSE's friction test,
 * friction 0 -> 2.0 m, friction 5 -> 1.4 m after 2 s at 1 m/s): the drive
 * on the ground keeps all of its command up to the default friction 0.5
 * and 1 / (1 + (f - 0.5) / 10.5) of it above (physics.c, drive_slip), at
 * any tick rate; in the air a drive keeps all of it. */
#include <check.h>
#include <math.h>

#include "unit_support.h"

/* x after 2 s of MotionVW at 1 m/s from rest, an ATRV of `friction` at
 * `hz` ticks per second, on the ground or flying (NoGravity at z = 2). */
static double distance(double hz, double friction, int flying) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_tick_rate(w, hz), 0);
  char scene[1024];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
           "%s\"properties\": {\"friction\": %.17g%s}, \"components\": [{\"name\": "
           "\"robot.motion\", \"type\": \"MotionVW\", \"services\": true}]}]}",
           flying ? "\"pose\": [0, 0, 2, 0, 0, 0], " : "", friction,
           flying ? ", \"NoGravity\": true" : "");
  ck_assert_msg(morsim_world_load_scene(w, scene, strlen(scene)) == 0, "%s",
                morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, (int)lround(hz / 2)), 0); /* settled */
  morsim_pose p0, p1;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p0), 0);
  US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, (int)lround(2 * hz)), 0);
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p1), 0);
  morsim_world_free(w);
  return p1.x - p0.x;
}

START_TEST(test_morses_figures) {
  double d0 = distance(60, 0.0, 0), d05 = distance(60, 0.5, 0), d5 = distance(60, 5.0, 0);
  ck_assert_msg(fabs(d0 - 2.0) < 0.01, "friction 0: %.4f m", d0);
  ck_assert_msg(fabs(d05 - 2.0) < 0.01, "friction 0.5: %.4f m", d05);
  ck_assert_msg(fabs(d5 - 1.4) < 0.02, "friction 5: %.4f m", d5);
}
END_TEST

START_TEST(test_the_law_above_the_default) {
  static const double f[] = {1.0, 11.0, 95.0};
  for (int i = 0; i < 3; i++) {
    double expect = 2.0 / (1.0 + (f[i] - 0.5) / 10.5), d = distance(60, f[i], 0);
    ck_assert_msg(fabs(d - expect) < 0.02, "friction %g: %.4f m, expected %.4f", f[i], d, expect);
  }
}
END_TEST

START_TEST(test_any_tick_rate) {
  static const double hz[] = {10, 120};
  for (int i = 0; i < 2; i++) {
    double d = distance(hz[i], 5.0, 0);
    ck_assert_msg(fabs(d - 1.4) < 0.02, "friction 5 at %g Hz: %.4f m", hz[i], d);
  }
}
END_TEST

START_TEST(test_no_slip_in_the_air) {
  double d = distance(60, 5.0, 1);
  ck_assert_msg(fabs(d - 2.0) < 0.01, "a flying robot of friction 5: %.4f m", d);
}
END_TEST

static Suite *friction_suite(void) {
  Suite *s = suite_create("friction");
  TCase *tc = tcase_create("drive");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_morses_figures);
  tcase_add_test(tc, test_the_law_above_the_default);
  tcase_add_test(tc, test_any_tick_rate);
  tcase_add_test(tc, test_no_slip_in_the_air);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(friction_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
