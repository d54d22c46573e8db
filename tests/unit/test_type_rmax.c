/* RMax (reference §4.4): a 1 kg NoGravity helicopter whose weight is
 * cancelled only on the ticks an actuator calls apply_speed or force_pose
 * (MORSE's rule). Without an actuator it falls (g t^2 / 2 = 4.9 m in 1 s,
 * less Blender's default damping); with MotionVW (Velocity or Position
 * control) or Teleport it holds its altitude; MORSE's rmax_velocity test's
 * first leg (v = 1 m/s for 2 s at z = 10: x = 2, z = 10) and its arc
 * (v = 1, w = -pi/4 for 2 s from there back: (4/pi, -4/pi), yaw -pi/2);
 * a deactivated MotionVW lets it fall again. */
#include <check.h>
#include <math.h>

#include "aerial_support.h"

static morsim_world *rmax(const char *components) {
  return rs_world("RMax", "\"translate\": [0, 0, 10]", components, 0);
}

START_TEST(test_described) {
  const morsim__type *t = rs_type("RMax");
  ck_assert_int_eq(t->kind, MORSIM_KIND_ROBOT);
  ck_assert_double_eq(t->robot->body.mass, 1.0);
  ck_assert(t->robot->body.no_gravity && t->robot->body.lift_only);
  morsim_world *w = rmax("");
  cJSON *answer;
  const cJSON *props = rs_properties(w, &answer);
  us_keys_exactly(props, "NoGravity,GroundRobot");
  ck_assert(cJSON_IsTrue(rs_prop_value(props, "NoGravity")));
  ck_assert(cJSON_IsFalse(rs_prop_value(props, "GroundRobot")));
  cJSON_Delete(answer);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_falls_without_an_actuator) {
  morsim_world *w = rmax("");
  as_run(w, 1.0);
  double z = rs_pose(w, "robot").z;
  /* 10 - 4.9 m, a little less with the damping (0.04 per second) */
  ck_assert_msg(z < 5.3 && z > 5.0, "z = %.3f after falling for 1 s", z);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_motion_vw_holds_altitude) {
  morsim_world *w = rmax("{\"name\": \"robot.motion\", \"type\": \"MotionVW\", \"services\": true}");
  as_run(w, 1.0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").z, 10.0, 1e-6); /* zero speed: hovers */
  as_send(w, "robot.motion", "{\"v\": 1.0, \"w\": 0.0}");
  as_run(w, 2.0);
  as_send(w, "robot.motion", "{\"v\": 0.0, \"w\": 0.0}");
  as_run(w, 0.5);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - 2.0) < 0.05 && fabs(p.y) < 1e-6, "at (%.3f, %.3f)", p.x, p.y);
  ck_assert_double_eq_tol(p.z, 10.0, 0.01);
  ck_assert_double_eq_tol(p.yaw, 0.0, 1e-6);
  /* back, then the arc */
  as_send(w, "robot.motion", "{\"v\": -1.0, \"w\": 0.0}");
  as_run(w, 2.0);
  as_send(w, "robot.motion", "{\"v\": 1.0, \"w\": -0.7853981633974483}");
  as_run(w, 2.0);
  as_send(w, "robot.motion", "{\"v\": 0.0, \"w\": 0.0}");
  as_run(w, 0.2);
  p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - 4 / M_PI) < 0.1 && fabs(p.y + 4 / M_PI) < 0.1, "arc ends at (%.3f, %.3f)",
                p.x, p.y);
  ck_assert_double_eq_tol(p.z, 10.0, 0.02);
  ck_assert_double_eq_tol(p.yaw, -M_PI / 2, 0.05);
  /* deactivated, nothing holds it up any more */
  US_REQ_EQ(w, "d simulation deactivate [\"robot.motion\"]", "d SUCCESS\n");
  as_run(w, 1.0);
  ck_assert_msg(rs_pose(w, "robot").z < 6.0, "z = %.3f a second after the MotionVW stopped",
                rs_pose(w, "robot").z);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_position_control_holds_altitude) {
  morsim_world *w = rmax("{\"name\": \"robot.motion\", \"type\": \"MotionVW\", \"properties\": "
                         "{\"ControlType\": \"Position\"}}");
  as_send(w, "robot.motion", "{\"v\": 1.0, \"w\": 0.0}");
  as_run(w, 2.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_msg(fabs(p.x - 2.0) < 0.05, "x = %.3f", p.x);
  ck_assert_double_eq_tol(p.z, 10.0, 0.01);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_teleport_holds_altitude) {
  morsim_world *w = rmax("{\"name\": \"robot.tp\", \"type\": \"Teleport\", \"services\": true}");
  as_run(w, 1.0);
  ck_assert_double_eq_tol(rs_pose(w, "robot").z, 10.0, 1e-6);
  US_REQ_EQ(w, "t robot.tp translate [5.0, 0.0, 20.0]", "t SUCCESS\n");
  as_run(w, 1.0);
  morsim_pose p = rs_pose(w, "robot");
  ck_assert_double_eq_tol(p.x, 5.0, 1e-6);
  ck_assert_double_eq_tol(p.z, 30.0, 1e-6);
  morsim_world_free(w);
}
END_TEST

/* The compensation lasts as long as the command: a 60 Hz MotionVW holds
 * an RMax at 30, 120 and 240 Hz too. */
START_TEST(test_other_tick_rates) {
  static const double rates[] = {30, 120, 240};
  for (int i = 0; i < 3; i++) {
    morsim_world *w = us_world_new(1);
    ck_assert_int_eq(morsim_world_set_tick_rate(w, rates[i]), 0);
    static const char scene[] =
        "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"RMax\", "
        "\"translate\": [0, 0, 10], \"components\": [{\"name\": \"robot.motion\", "
        "\"type\": \"MotionVW\"}]}]}";
    ck_assert_int_eq(morsim_world_load_scene(w, scene, strlen(scene)), 0);
    ck_assert_int_eq(morsim_world_start(w), 0);
    as_send(w, "robot.motion", "{\"v\": 1.0, \"w\": 0.0}");
    ck_assert_int_eq(morsim_world_step(w, (int)(2 * rates[i])), 0);
    morsim_pose p = rs_pose(w, "robot");
    ck_assert_msg(fabs(p.z - 10) < 1e-3 && fabs(p.x - 2) < 0.05, "%g Hz: x %.4f z %.4f", rates[i],
                  p.x, p.z);
    morsim_world_free(w);
  }
}
END_TEST

static Suite *rmax_suite(void) {
  Suite *s = suite_create("rmax");
  TCase *tc = tcase_create("rmax");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_described);
  tcase_add_test(tc, test_falls_without_an_actuator);
  tcase_add_test(tc, test_motion_vw_holds_altitude);
  tcase_add_test(tc, test_position_control_holds_altitude);
  tcase_add_test(tc, test_teleport_holds_altitude);
  tcase_add_test(tc, test_other_tick_rates);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(rmax_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
