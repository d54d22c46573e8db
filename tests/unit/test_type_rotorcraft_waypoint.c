/* RotorcraftWaypoint (reference §4.2, MORSE actuators/
 * rotorcraft_waypoint.py): a cascaded PD flying a 2 kg Quadrotor. MORSE's
 * rotorcraft_waypoint_testing: from (-1.24, 1.70, 1.81) it reaches
 * (10, 5, 10) at yaw 1 within 0.5 m and 0.05 rad in 10 s by stream (goto,
 * async, is tested over the sockets: tests/integration/test_aerial.py); it
 * hovers where it starts; setdest answers false within tolerance, else
 * flies there; get_status; without RemainAtDestination an arrived one
 * falls; its properties and its goal at start. */
#include <check.h>
#include <math.h>

#include "aerial_support.h"

#define WP "{\"name\": \"robot.motion\", \"type\": \"RotorcraftWaypoint\", \"services\": true%s}"

static morsim_world *quad(const char *props) {
  char comp[512];
  snprintf(comp, sizeof comp, WP, props);
  return rs_world("Quadrotor", "\"translate\": [-1.24, 1.70, 1.81]", comp, 0);
}

START_TEST(test_hovers_where_it_starts) {
  morsim_world *w = quad("");
  as_run(w, 5.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x + 1.24) < 0.01 && fabs(p.y - 1.70) < 0.01 && fabs(p.z - 1.81) < 0.01,
                "drifted to (%.3f, %.3f, %.3f)", p.x, p.y, p.z);
  US_REQ_EQ(w, "s robot.motion get_status", "s SUCCESS \"Arrived\"\n");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_reaches_the_waypoint_by_stream) {
  morsim_world *w = quad("");
  as_send(w, "robot.motion", "{\"x\": 10.0, \"y\": 5.0, \"z\": 10.0, \"tolerance\": 0.5, \"yaw\": 1.0}");
  as_run(w, 1.0);
  US_REQ_EQ(w, "s robot.motion get_status", "s SUCCESS \"Transit\"\n");
  as_run(w, 9.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - 10) < 0.5 && fabs(p.y - 5) < 0.5 && fabs(p.z - 10) < 0.5,
                "at (%.3f, %.3f, %.3f) after 10 s", p.x, p.y, p.z);
  ck_assert_msg(fabs(p.yaw - 1.0) < 0.05, "yaw %.4f", p.yaw);
  US_REQ_EQ(w, "s robot.motion get_status", "s SUCCESS \"Arrived\"\n");
  morsim_world_free(w);
}
END_TEST

START_TEST(test_setdest) {
  morsim_world *w = quad("");
  US_REQ_EQ(w, "a robot.motion setdest [-1.2, 1.7, 1.8, 0.0]", "a SUCCESS\n");
  US_REQ_EQ(w, "b robot.motion setdest [0.0, 0.0, 5.0, 0.0]", "b SUCCESS true\n");
  US_REQ_EQ(w, "s robot.motion get_status", "s SUCCESS \"Transit\"\n");
  as_run(w, 8.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(hypot(hypot(p.x, p.y), p.z - 5) < 0.2, "at (%.3f, %.3f, %.3f)", p.x, p.y, p.z);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_no_remain_falls) {
  morsim_world *w = quad(", \"properties\": {\"RemainAtDestination\": false}");
  as_run(w, 0.4);
  /* 1.81 - g 0.4^2 / 2 = 1.03 */
  ck_assert_msg(fabs(rs_pose(w, "robot").z - 1.03) < 0.05, "z = %.3f: an arrived one gets no thrust",
                rs_pose(w, "robot").z);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_properties) {
  morsim_world *w = quad("");
  cJSON *answer = us_req_json(w, "p", "p robot.motion get_properties");
  const cJSON *props = cJSON_GetObjectItemCaseSensitive(answer, "properties");
  us_keys_exactly(props, "HorizontalPgain,HorizontalDgain,VerticalPgain,VerticalDgain,YawPgain,"
                         "YawDgain,RollPitchPgain,RollPitchDgain,MaxBankAngle,"
                         "RemainAtDestination,Target");
  ck_assert_double_eq_tol(rs_prop_value(props, "HorizontalPgain")->valuedouble, M_PI / 30, 1e-12);
  ck_assert_double_eq_tol(rs_prop_value(props, "MaxBankAngle")->valuedouble, M_PI / 6, 1e-12);
  ck_assert_str_eq(rs_prop_value(props, "Target")->valuestring, "wp_target");
  cJSON_Delete(answer);
  /* the goal starts where the robot is */
  char buf[512];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.motion", buf, sizeof buf), 0);
  cJSON *d = cJSON_Parse(buf);
  ck_assert_double_eq_tol(cJSON_GetObjectItem(d, "x")->valuedouble, -1.24, 1e-9);
  ck_assert_double_eq_tol(cJSON_GetObjectItem(d, "z")->valuedouble, 1.81, 1e-9);
  ck_assert_double_eq(cJSON_GetObjectItem(d, "tolerance")->valuedouble, 0.2);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

/* The same flight at other tick rates: the actuator runs at 60 Hz, its
 * force and torque held until it runs again (every tick at 120 and 240 Hz;
 * at 30 Hz it runs on every tick, at the tick's rate). */
START_TEST(test_other_tick_rates) {
  static const double rates[] = {30, 120, 240};
  for (int i = 0; i < 3; i++) {
    morsim_world *w = us_world_new(1);
    ck_assert_int_eq(morsim_world_set_tick_rate(w, rates[i]), 0);
    static const char scene[] =
        "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"Quadrotor\", "
        "\"translate\": [-1.24, 1.70, 1.81], \"components\": [{\"name\": \"robot.motion\", "
        "\"type\": \"RotorcraftWaypoint\"}]}]}";
    ck_assert_int_eq(morsim_world_load_scene(w, scene, strlen(scene)), 0);
    ck_assert_int_eq(morsim_world_start(w), 0);
    as_send(w, "robot.motion", "{\"x\": 10.0, \"y\": 5.0, \"z\": 10.0, \"yaw\": 1.0}");
    ck_assert_int_eq(morsim_world_step(w, (int)(10 * rates[i])), 0);
    morsim_pose p = rs_pose(w, "robot");
    ck_assert_msg(fabs(p.x - 10) < 0.1 && fabs(p.y - 5) < 0.1 && fabs(p.z - 10) < 0.1 &&
                      fabs(p.yaw - 1) < 0.01,
                  "%g Hz: (%.3f, %.3f, %.3f) yaw %.4f", rates[i], p.x, p.y, p.z, p.yaw);
    morsim_world_free(w);
  }
}
END_TEST

static Suite *rotorcraft_waypoint_suite(void) {
  Suite *s = suite_create("rotorcraft_waypoint");
  TCase *tc = tcase_create("flight");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_hovers_where_it_starts);
  tcase_add_test(tc, test_reaches_the_waypoint_by_stream);
  tcase_add_test(tc, test_setdest);
  tcase_add_test(tc, test_no_remain_falls);
  tcase_add_test(tc, test_properties);
  tcase_add_test(tc, test_other_tick_rates);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(rotorcraft_waypoint_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
