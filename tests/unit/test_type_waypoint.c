/* Waypoint (reference §4.4): goto (async, interruptible) arriving,
 * preempted by another goto on any connection, cancelled, refusing bad
 * parameters without disturbing a running goto; setdest; stop, resume and
 * get_status; and the robot stopping when told to stop and on arrival, at
 * several tick rates. Moved from test_dispatch.c and test_physics.c, with
 * their fixtures (unit_support.h). */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define US_ROBOT_FIXTURE    /* robot_world, assert_stops, rates */
#define US_DISPATCH_FIXTURE /* the services world, disp, the capture */
#include "unit_support.h"

/* ------------------------------------------------------------ services */

START_TEST(test_goto_arrives) {
  DISP_EQ(C1, "g1 wpbot.wp goto [3.0, 5.0, 0.1]", "");
  ck_assert_int_eq(npending(), 1);
  step(10);
  US_REQ_EQ(w, "s wpbot.wp get_status", "s SUCCESS \"Transit\"\n");
  int t = step_until_captured(1, 600);
  EXPECT_CAPTURED(C1, "g1 SUCCESS \"Arrived\"\n");
  EXPECT_NOTHING_MORE();
  ck_assert_int_lt(t, 600);
  US_REQ_EQ(w, "s wpbot.wp get_status", "s SUCCESS \"Arrived\"\n");
  morsim_pose p = pose_of("wpbot.wp");
  ck_assert_double_le(hypot(p.x - 3.0, p.y - 5.0), 0.5 + 0.05);
  ck_assert_int_eq(npending(), 0);
  ck_assert_ptr_null(morsim__world_find(w, "wpbot.wp")->running);
  /* it took about (3 - 0.5) m / 1 m/s */
  ck_assert_msg(t > 100 && t < 250, "arrived after %d ticks", t);
}
END_TEST

START_TEST(test_goto_preempts_goto) {
  DISP_EQ(C1, "g1 wpbot.wp goto [10, 5, 0.1]", "");
  step(30);
  /* the running goto is interruptible: the old request answers PREEMPTED
   * (on its own connection) before the new one starts */
  DISP_EQ(C2, "g2 wpbot.wp goto [-2, 5, 0.1]", "");
  EXPECT_CAPTURED(C1, "g1 PREEMPTED\n");
  EXPECT_NOTHING_MORE();
  ck_assert_int_eq(npending(), 1);
  int t = step_until_captured(2, 900);
  ck_assert_int_lt(t, 900);
  EXPECT_CAPTURED(C2, "g2 SUCCESS \"Arrived\"\n");
  EXPECT_NOTHING_MORE();
  morsim_pose p = pose_of("wpbot.wp");
  ck_assert_double_le(hypot(p.x + 2.0, p.y - 5.0), 0.55);
}
END_TEST

START_TEST(test_goto_preempts_on_same_connection) {
  DISP_EQ(C1, "a2 wpbot.wp goto [10, 5, 0.1]", "");
  step(5);
  DISP_EQ(C1, "a3 wpbot.wp goto [1.5, 5, 0.1]", "");
  EXPECT_CAPTURED(C1, "a2 PREEMPTED\n");
  step_until_captured(2, 900);
  EXPECT_CAPTURED(C1, "a3 SUCCESS \"Arrived\"\n");
  EXPECT_NOTHING_MORE();
}
END_TEST

START_TEST(test_goto_parameter_errors_leave_nothing_pending) {
  const char *a = disp(C1, "g1 wpbot.wp goto [1, 2]");
  ck_assert_msg(starts(a, "g1 FAILED \"Socket service manager: wrong # of parameters for service "
                           "goto. goto() missing 1 required positional argument: 'z'\"\n"),
                "%s", a);
  a = disp(C1, "g2 wpbot.wp goto [1, 2, 3, 4, 5, 6]");
  ck_assert_str_eq(a, "g2 FAILED \"Socket service manager: wrong # of parameters for service goto. "
                      "goto() takes from 4 to 6 positional arguments but 7 were given\"\n");
  a = disp(C1, "g3 wpbot.wp goto");
  ck_assert_msg(starts(a, "g3 FAILED \"Socket service manager: parameters expected for service "
                           "goto! "),
                "%s", a);
  ck_assert_int_eq(npending(), 0);
  ck_assert_ptr_null(morsim__world_find(w, "wpbot.wp")->running);
  step(30);
  EXPECT_NOTHING_MORE();
  US_REQ_EQ(w, "s wpbot.wp get_status", "s SUCCESS \"Arrived\"\n");
}
END_TEST

START_TEST(test_goto_bad_params_do_not_preempt) {
  /* a refused request must not interrupt the running one */
  DISP_EQ(C1, "g1 wpbot.wp goto [3, 5, 0.1]", "");
  step(5);
  const char *a = disp(C2, "g2 wpbot.wp goto [1]");
  ck_assert_msg(starts(a, "g2 FAILED "), "%s", a);
  EXPECT_NOTHING_MORE();
  step_until_captured(1, 600);
  EXPECT_CAPTURED(C1, "g1 SUCCESS \"Arrived\"\n");
}
END_TEST

START_TEST(test_cancel_goto) {
  DISP_EQ(C1, "g1 wpbot.wp goto [10, 5, 0.1]", "");
  step(60);
  morsim_pose before = pose_of("wpbot");
  ck_assert_double_gt(before.x, 0.3);
  DISP_EQ(C1, "g1 cancel", "");
  EXPECT_CAPTURED(C1, "g1 PREEMPTED\n");
  EXPECT_NOTHING_MORE();
  ck_assert_int_eq(npending(), 0);
  DISP_EQ(C1, "g1 cancel", "");
  step(120);
  EXPECT_NOTHING_MORE();
  /* interrupt() set the goal to where it was, with speed 0: it stopped */
  morsim_pose after = pose_of("wpbot");
  ck_assert_msg(after.x - before.x < 0.3, "kept going after cancel: %g -> %g", before.x, after.x);
  const char *a = us_req(w, "s wpbot.wp get_status");
  ck_assert_msg(strcmp(a, "s SUCCESS \"Transit\"\n") != 0, "still in transit after cancel");
}
END_TEST

START_TEST(test_cancel_goto_from_other_connection_ignored) {
  DISP_EQ(C1, "g1 wpbot.wp goto [2.5, 5, 0.1]", "");
  step(10);
  DISP_EQ(C2, "g1 cancel", "");
  EXPECT_NOTHING_MORE();
  step_until_captured(1, 600);
  EXPECT_CAPTURED(C1, "g1 SUCCESS \"Arrived\"\n");
}
END_TEST

START_TEST(test_setdest) {
  US_REQ_EQ(w, "s1 wpbot.wp setdest [0, 5, 0.1]", "s1 SUCCESS\n");
  US_REQ_EQ(w, "s wpbot.wp get_status", "s SUCCESS \"Arrived\"\n");
  US_REQ_EQ(w, "s2 wpbot.wp setdest [2.5, 5, 0.1]", "s2 SUCCESS true\n");
  US_REQ_EQ(w, "s wpbot.wp get_status", "s SUCCESS \"Transit\"\n");
  /* with tolerance and speed */
  US_REQ_EQ(w, "s3 wpbot.wp setdest [2.5, 5, 0.1, 0.3, 2.0]", "s3 SUCCESS true\n");
  step(240);
  US_REQ_EQ(w, "s wpbot.wp get_status", "s SUCCESS \"Arrived\"\n");
  morsim_pose p = pose_of("wpbot.wp");
  ck_assert_double_le(hypot(p.x - 2.5, p.y - 5.0), 0.35);
  /* a goal within tolerance in 3-D returns false */
  US_REQ_EQ(w, "s4 wpbot.wp setdest [2.6, 5, 0.1]", "s4 SUCCESS\n");
}
END_TEST

START_TEST(test_stop_resume_get_status) {
  DISP_EQ(C1, "g1 wpbot.wp goto [4, 5, 0.1]", "");
  step(30);
  US_REQ_EQ(w, "1 wpbot.wp stop", "1 SUCCESS \"Stop\"\n");
  US_REQ_EQ(w, "2 wpbot.wp get_status", "2 SUCCESS \"Stop\"\n");
  step(30); /* let it coast to rest */
  morsim_pose p0 = pose_of("wpbot");
  step(120);
  morsim_pose p1 = pose_of("wpbot");
  /* MORSE test: after stop() a running goto stays running */
  EXPECT_NOTHING_MORE();
  ck_assert_int_eq(npending(), 1);
  ck_assert_msg(fabs(p1.x - p0.x) < 0.05, "moved while stopped: %g -> %g", p0.x, p1.x);
  US_REQ_EQ(w, "2 wpbot.wp get_status", "2 SUCCESS \"Stop\"\n");
  US_REQ_EQ(w, "3 wpbot.wp resume", "3 SUCCESS \"Transit\"\n");
  US_REQ_EQ(w, "4 wpbot.wp get_status", "4 SUCCESS \"Transit\"\n");
  /* ... and after resume() it completes */
  int t = step_until_captured(1, 600);
  ck_assert_int_lt(t, 600);
  EXPECT_CAPTURED(C1, "g1 SUCCESS \"Arrived\"\n");
  US_REQ_EQ(w, "5 wpbot.wp get_status", "5 SUCCESS \"Arrived\"\n");
}
END_TEST

/* -------------------------------------------------------------- physics */

START_TEST(test_waypoint_stop_stops) {
  for (int i = 0; i < NRATES; i++) {
    morsim_world *rw = robot_world(rates[i], "Waypoint");
    US_REQ_EQ(rw, "1 robot.act setdest [100, 0, 0, 0.5, 1.0]", "1 SUCCESS true\n");
    ck_assert_int_eq(morsim_world_step(rw, ticks_for(rates[i], 2.0)), 0);
    ck_assert_msg(robot_x(rw) > 1.5, "the Waypoint did not drive (x = %.3f)", robot_x(rw));
    US_REQ_EQ(rw, "2 robot.act stop", "2 SUCCESS \"Stop\"\n");
    assert_stops(rw, rates[i], "Waypoint stop");
    US_REQ_EQ(rw, "3 robot.act get_status", "3 SUCCESS \"Stop\"\n");
    /* and resume drives again */
    double x = robot_x(rw);
    US_REQ_EQ(rw, "4 robot.act resume", "4 SUCCESS \"Transit\"\n");
    ck_assert_int_eq(morsim_world_step(rw, ticks_for(rates[i], 1.0)), 0);
    ck_assert_msg(robot_x(rw) - x > 0.9, "resume: %.3f m in 1 s", robot_x(rw) - x);
    morsim_world_free(rw);
  }
}
END_TEST

START_TEST(test_waypoint_arrival_stops) {
  for (int i = 0; i < NRATES; i++) {
    morsim_world *rw = robot_world(rates[i], "Waypoint");
    US_REQ_EQ(rw, "1 robot.act setdest [3, 0, 0, 0.5, 1.0]", "1 SUCCESS true\n");
    int n = 0;
    while (strcmp(us_req(rw, "2 robot.act get_status"), "2 SUCCESS \"Arrived\"\n") != 0) {
      ck_assert_msg(++n < ticks_for(rates[i], 10.0), "never arrived (x = %.3f)", robot_x(rw));
      ck_assert_int_eq(morsim_world_step(rw, 1), 0);
    }
    /* within tolerance, up to two ticks late (float rounding at the edge;
     * the Waypoint plans at 60 Hz whatever the tick rate) */
    double x = robot_x(rw);
    ck_assert_msg(x >= 2.5 && x <= 2.5 + 2.0 / rates[i], "arrived at x = %.4f", x);
    assert_stops(rw, rates[i], "Waypoint arrival");
    morsim_world_free(rw);
  }
}
END_TEST

static Suite *waypoint_suite(void) {
  Suite *s = suite_create("waypoint");
  TCase *tw = tcase_create("waypoint");
  tcase_add_checked_fixture(tw, setup, teardown);
  tcase_set_timeout(tw, 60);
  tcase_add_test(tw, test_goto_arrives);
  tcase_add_test(tw, test_goto_preempts_goto);
  tcase_add_test(tw, test_goto_preempts_on_same_connection);
  tcase_add_test(tw, test_goto_parameter_errors_leave_nothing_pending);
  tcase_add_test(tw, test_goto_bad_params_do_not_preempt);
  tcase_add_test(tw, test_cancel_goto);
  tcase_add_test(tw, test_cancel_goto_from_other_connection_ignored);
  tcase_add_test(tw, test_setdest);
  tcase_add_test(tw, test_stop_resume_get_status);
  suite_add_tcase(s, tw);
  TCase *tp = tcase_create("stopping");
  tcase_set_timeout(tp, 60);
  tcase_add_test(tp, test_waypoint_stop_stops);
  tcase_add_test(tp, test_waypoint_arrival_stops);
  suite_add_tcase(s, tp);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(waypoint_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
