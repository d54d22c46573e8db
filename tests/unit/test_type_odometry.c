/* Odometry (reference §4.1, MORSE's sensors/odometry.py): the three
 * levels' records in MORSE's order and the classes `details` reports for
 * them (RawOdometry, Odometry, IntegratedOdometry); integrated x..roll
 * relative to the sensor's pose at start by default, the absolute world
 * pose with `absolute`; v*, w* in the sensor frame, right from the first
 * tick; differential deltas in the start frame that sum to the integrated
 * pose; raw dS that sums to the path length. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

/* An ATRV `robot` at `at` with a MotionVW and three Odometry sensors
 * (robot.integ, robot.diff, robot.raw at their levels) and a Pose, all at
 * `mount` on it (NULL: the origin); `absolute` for robot.integ. */
static morsim_world *odo_world(const morsim_pose *at, const morsim_pose *mount, int absolute) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_object_set_pose(w, "robot", at), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.motion"), 0);
  static const char *const names[] = {"robot.integ", "robot.diff", "robot.raw", "robot.pose"};
  static const char *const levels[] = {NULL, "differential", "raw", NULL};
  for (int i = 0; i < 4; i++) {
    ck_assert_int_eq(morsim_component_add(w, i == 3 ? "Pose" : "Odometry", names[i]), 0);
    if (levels[i]) ck_assert_int_eq(morsim_component_set_level(w, names[i], levels[i]), 0);
    if (mount) ck_assert_int_eq(morsim_object_set_pose(w, names[i], mount), 0);
    ck_assert_int_eq(morsim_component_add_service(w, names[i]), 0);
  }
  if (absolute) ck_assert_int_eq(morsim_object_set_property(w, "robot.integ", "absolute", "true"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

static cJSON *data(morsim_world *w, const char *name) {
  char line[128];
  snprintf(line, sizeof line, "d %s get_local_data", name);
  return us_req_json(w, "d", line);
}

static const morsim_pose START = {1.0, 2.0, 0.10, 0, 0, 0.5};

START_TEST(test_levels_records_and_classes) {
  morsim_world *w = odo_world(&START, NULL, 0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *d = data(w, "robot.integ");
  us_keys_exactly(d, "timestamp,x,y,z,yaw,pitch,roll,vx,vy,vz,wz,wy,wx");
  cJSON_Delete(d);
  d = data(w, "robot.diff");
  us_keys_exactly(d, "timestamp,dx,dy,dz,dyaw,dpitch,droll");
  cJSON_Delete(d);
  d = data(w, "robot.raw");
  us_keys_exactly(d, "timestamp,dS");
  cJSON_Delete(d);
  /* details: the class MORSE instantiates for each level */
  cJSON *det = us_req_json(w, "1", "1 simulation details");
  const cJSON *comps =
      cJSON_GetObjectItem(cJSON_GetArrayItem(cJSON_GetObjectItem(det, "robots"), 0), "components");
  ck_assert_str_eq(cJSON_GetObjectItem(cJSON_GetObjectItem(comps, "robot.integ"), "type")->valuestring,
                   "IntegratedOdometry");
  ck_assert_str_eq(cJSON_GetObjectItem(cJSON_GetObjectItem(comps, "robot.diff"), "type")->valuestring,
                   "Odometry");
  ck_assert_str_eq(cJSON_GetObjectItem(cJSON_GetObjectItem(comps, "robot.raw"), "type")->valuestring,
                   "RawOdometry");
  cJSON_Delete(det);
  /* `absolute` is the scene's only: MORSE's Odometry has no property */
  US_REQ_EQ(w, "2 robot.integ get_properties", "2 SUCCESS {\"properties\": {}}\n");
  US_REQ_EQ(w, "3 robot.integ set_property [\"absolute\", true]",
            "3 FAILED \"Property absolute does not exist for object robot.integ\"\n");
  morsim_world_free(w);
}
END_TEST

/* Drives an arc for `n` ticks, summing the differential and raw records
 * of every tick. */
typedef struct sums {
  double dx, dy, dyaw, dS;
} sums;

static sums drive(morsim_world *w, const char *cmd, int n) {
  sums s = {0, 0, 0, 0};
  US_REQ_EQ(w, cmd, "1 SUCCESS\n");
  for (int i = 0; i < n; i++) {
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    cJSON *d = data(w, "robot.diff");
    s.dx += us_num(d, "dx");
    s.dy += us_num(d, "dy");
    s.dyaw += us_num(d, "dyaw");
    ck_assert_double_le(fabs(us_num(d, "dyaw")), M_PI);
    cJSON_Delete(d);
    d = data(w, "robot.raw");
    s.dS += us_num(d, "dS");
    cJSON_Delete(d);
  }
  return s;
}

START_TEST(test_integrated_is_start_relative_and_the_levels_agree) {
  /* the sensors 0.4 m ahead of the robot's origin */
  morsim_pose mount = {0.4, 0, 0.2, 0, 0, 0};
  morsim_world *w = odo_world(&START, &mount, 0);
  morsim_pose p0;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot.pose", &p0), 0);
  sums s = drive(w, "1 robot.motion set_speed [1.0, 0.5]", 120);
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot.pose", &p), 0);
  /* start-relative: the world displacement rotated into the start frame */
  double ex = cos(p0.yaw) * (p.x - p0.x) + sin(p0.yaw) * (p.y - p0.y);
  double ey = -sin(p0.yaw) * (p.x - p0.x) + cos(p0.yaw) * (p.y - p0.y);
  double eyaw = remainder(p.yaw - p0.yaw, 2 * M_PI);
  cJSON *d = data(w, "robot.integ");
  ck_assert_double_eq_tol(us_num(d, "x"), ex, 1e-6);
  ck_assert_double_eq_tol(us_num(d, "y"), ey, 1e-6);
  ck_assert_double_eq_tol(us_num(d, "z"), p.z - p0.z, 1e-6);
  ck_assert_double_eq_tol(us_num(d, "yaw"), eyaw, 1e-6);
  /* it really moved: 2 s on an arc of radius 2 turning 1 rad */
  ck_assert_double_gt(hypot(ex, ey), 1.5);
  ck_assert_double_eq_tol(eyaw, 1.0, 0.1);
  /* v*, w* in the sensor frame: along its x at 1 m/s (+ w x 0.4 m sideways) */
  ck_assert_double_eq_tol(us_num(d, "vx"), 1.0, 0.05);
  ck_assert_double_eq_tol(us_num(d, "vy"), 0.5 * 0.4, 0.05);
  ck_assert_double_eq_tol(us_num(d, "wz"), 0.5, 0.02);
  cJSON_Delete(d);
  /* differential sums to it, raw to the path length (1 m/s for 2 s) */
  ck_assert_double_eq_tol(s.dx, ex, 1e-6);
  ck_assert_double_eq_tol(s.dy, ey, 1e-6);
  ck_assert_double_eq_tol(s.dyaw, eyaw, 1e-6);
  ck_assert_double_eq_tol(s.dS, 2.0 * hypot(1.0, 0.2), 0.1);
  ck_assert_double_ge(s.dS, hypot(ex, ey));
  morsim_world_free(w);
}
END_TEST

START_TEST(test_absolute_is_the_world_pose) {
  morsim_world *w = odo_world(&START, NULL, 1);
  drive(w, "1 robot.motion set_speed [1.0, -0.5]", 90);
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot.pose", &p), 0);
  cJSON *d = data(w, "robot.integ");
  ck_assert_double_eq_tol(us_num(d, "x"), p.x, 1e-9);
  ck_assert_double_eq_tol(us_num(d, "y"), p.y, 1e-9);
  ck_assert_double_eq_tol(us_num(d, "z"), p.z, 1e-9);
  ck_assert_double_eq_tol(us_num(d, "yaw"), p.yaw, 1e-9);
  ck_assert_double_eq_tol(us_num(d, "wz"), -0.5, 0.02);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_first_tick_velocity_is_not_garbage) {
  /* MORSE's first integrated tick differenced the world pose against the
   * identity: vx was x * frequency (60 m/s here). morsim's is the motion
   * since the pose at init. */
  morsim_pose far = {10.0, -5.0, 0.10, 0, 0, 1.0};
  morsim_world *w = odo_world(&far, NULL, 1);
  US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *d = data(w, "robot.integ");
  ck_assert_double_eq_tol(us_num(d, "vx"), 1.0, 0.1);
  ck_assert_double_eq_tol(us_num(d, "vy"), 0.0, 0.1);
  ck_assert_double_eq_tol(us_num(d, "wz"), 0.0, 0.05);
  ck_assert_double_eq_tol(us_num(d, "x"), 10.0 + cos(1.0) / 60, 0.01);
  cJSON_Delete(d);
  d = data(w, "robot.raw");
  ck_assert_double_eq_tol(us_num(d, "dS"), 1.0 / 60, 0.002);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_differential_angles_wrap) {
  /* turning across yaw = pi: each dyaw stays small, in (-pi, pi] */
  morsim_pose at = {0, 0, 0.10, 0, 0, 3.0};
  morsim_world *w = odo_world(&at, NULL, 0);
  sums s = drive(w, "1 robot.motion set_speed [0.0, 1.0]", 60);
  ck_assert_double_eq_tol(s.dyaw, 1.0, 0.05);
  cJSON *d = data(w, "robot.integ");
  ck_assert_double_eq_tol(us_num(d, "yaw"), s.dyaw, 1e-6);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

static Suite *odometry_suite(void) {
  Suite *s = suite_create("odometry");
  TCase *tc = tcase_create("levels");
  tcase_add_test(tc, test_levels_records_and_classes);
  tcase_add_test(tc, test_integrated_is_start_relative_and_the_levels_agree);
  tcase_add_test(tc, test_absolute_is_the_world_pose);
  tcase_add_test(tc, test_first_tick_velocity_is_not_garbage);
  tcase_add_test(tc, test_differential_angles_wrap);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(odometry_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
