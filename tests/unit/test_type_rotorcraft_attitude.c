/* RotorcraftAttitude (reference §4.2, MORSE actuators/
 * rotorcraft_attitude.py) on a 2 kg Quadrotor: nothing is applied while
 * thrust <= 0 (it falls); thrust 0.4905 (x 40 N = its weight) holds it;
 * NED signs: a pitch command of +0.1 tilts the nose up (the robot's pitch
 * -0.1) and a yaw rate of +0.5 turns it clockwise (its yaw goes
 * negative); LinearThrust false squares the thrust; YawPgain's type text
 * is MORSE's. */
#include <check.h>
#include <math.h>

#include "aerial_support.h"

static morsim_world *quad(const char *props) {
  char comp[512];
  snprintf(comp, sizeof comp,
           "{\"name\": \"robot.motion\", \"type\": \"RotorcraftAttitude\", \"services\": "
           "true%s}",
           props);
  return rs_world("Quadrotor", "\"translate\": [0, 0, 5]", comp, 0);
}

START_TEST(test_thrust) {
  morsim_world *w = quad("");
  as_run(w, 0.5);
  ck_assert_msg(rs_pose(w, "robot").z < 4.0, "no thrust, yet z %.3f", rs_pose(w, "robot").z);
  morsim_world_free(w);
  w = quad("");
  as_send(w, "robot.motion", "{\"thrust\": 0.4905}");
  as_run(w, 2.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_double_eq_tol(p.z, 5.0, 1e-3);
  ck_assert_double_eq_tol(p.yaw, 0.0, 1e-6);
  morsim_world_free(w);
  /* squared: 0.7004^2 * 40 = 19.62 N */
  w = quad(", \"properties\": {\"LinearThrust\": false}");
  as_send(w, "robot.motion", "{\"thrust\": 0.70036}");
  as_run(w, 2.0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").z, 5.0, 1e-3);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_ned_signs) {
  morsim_world *w = quad("");
  as_send(w, "robot.motion", "{\"thrust\": 0.4905, \"pitch\": 0.1}");
  as_run(w, 1.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.pitch + 0.1) < 0.01, "pitch %.4f for an NED pitch of 0.1", p.pitch);
  ck_assert_double_eq_tol(p.roll, 0.0, 1e-6);
  morsim_world_free(w);
  w = quad("");
  as_send(w, "robot.motion", "{\"thrust\": 0.4905, \"roll\": 0.1}");
  as_run(w, 1.0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").roll, 0.1, 0.01);
  morsim_world_free(w);
  w = quad("");
  as_send(w, "robot.motion", "{\"thrust\": 0.4905, \"yaw\": 0.5}");
  as_run(w, 2.0);
  double yaw = rs_pose(w, "robot").yaw;
  ck_assert_msg(yaw < -0.6 && yaw > -1.1, "yaw %.3f after 2 s at an NED rate of 0.5", yaw);
  morsim_world_free(w);
  /* YawRateControl false: the yaw is the order */
  w = quad(", \"properties\": {\"YawRateControl\": false}");
  as_send(w, "robot.motion", "{\"thrust\": 0.4905, \"yaw\": 0.5}");
  as_run(w, 3.0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").yaw, -0.5, 0.01);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_properties) {
  morsim_world *w = quad("");
  cJSON *answer = us_req_json(w, "p", "p robot.motion get_properties");
  const cJSON *props = cJSON_GetObjectItemCaseSensitive(answer, "properties");
  us_keys_exactly(props, "RollPitchPgain,RollPitchDgain,YawPgain,YawDgain,ThrustFactor,"
                         "LinearThrust,YawRateControl,UseAngleAgainstNorth");
  const cJSON *yp = cJSON_GetObjectItemCaseSensitive(props, "YawPgain");
  ck_assert_str_eq(cJSON_GetArrayItem(yp, 1)->valuestring, "floatproportional gain for yaw control");
  ck_assert_double_eq(cJSON_GetArrayItem(yp, 0)->valuedouble, 16.0);
  cJSON_Delete(answer);
  morsim_world_free(w);
}
END_TEST

static Suite *rotorcraft_attitude_suite(void) {
  Suite *s = suite_create("rotorcraft_attitude");
  TCase *tc = tcase_create("flight");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_thrust);
  tcase_add_test(tc, test_ned_signs);
  tcase_add_test(tc, test_properties);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(rotorcraft_attitude_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
