/* Pose (reference §4.1): the world pose of the *sensor* object, which is
 * its robot's origin unless translated or rotated on it; x, y, z in metres
 * and yaw, pitch, roll in radians after the timestamp, in MORSE's order;
 * read at the sensor's frequency. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "components/component.h"
#include "unit_support.h"
#include "world/world.h"

/* An ATRV `robot` at `robot_pose` with a Pose `robot.pose` at `local` on
 * it (NULL: at its origin), services on. Started. */
static morsim_world *pose_world(const morsim_pose *robot_pose, const morsim_pose *local,
                                double hz) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  if (robot_pose) ck_assert_int_eq(morsim_object_set_pose(w, "robot", robot_pose), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  if (local) ck_assert_int_eq(morsim_object_set_pose(w, "robot.pose", local), 0);
  if (hz > 0) ck_assert_int_eq(morsim_component_set_frequency(w, "robot.pose", hz), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.pose"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

static cJSON *record(morsim_world *w) {
  char buf[512];
  int n = morsim_component_get_data(w, "robot.pose", buf, sizeof buf);
  ck_assert_int_gt(n, 0);
  cJSON *j = cJSON_ParseWithLength(buf, (size_t)n);
  ck_assert_ptr_nonnull(j);
  return j;
}

START_TEST(test_record_layout) {
  morsim_world *w = pose_world(NULL, NULL, 0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  const char *a = us_req(w, "1 robot.pose get_local_data");
  /* MORSE's order: timestamp, then x, y, z, yaw, pitch, roll */
  const char *keys[] = {"\"timestamp\": ", "\"x\": ", "\"y\": ", "\"z\": ",
                        "\"yaw\": ", "\"pitch\": ", "\"roll\": "};
  const char *at = a;
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
    const char *k = strstr(at, keys[i]);
    ck_assert_msg(k != NULL, "%s missing or out of order in %s", keys[i], a);
    at = k + strlen(keys[i]);
  }
  cJSON *d = us_payload(a, "1");
  us_keys_exactly(d, "timestamp,x,y,z,yaw,pitch,roll");
  ck_assert_double_eq_tol(us_num(d, "timestamp"), 1.0 / 60, 1e-12);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_robot_origin_when_not_moved_on_it) {
  morsim_pose at = {1.0, -2.0, 0.10, 0, 0, 0.5};
  morsim_world *w = pose_world(&at, NULL, 0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  morsim_pose robot;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &robot), 0);
  cJSON *d = record(w);
  ck_assert_double_eq(us_num(d, "x"), robot.x);
  ck_assert_double_eq(us_num(d, "y"), robot.y);
  ck_assert_double_eq(us_num(d, "z"), robot.z);
  ck_assert_double_eq(us_num(d, "yaw"), robot.yaw);
  ck_assert_double_eq(us_num(d, "pitch"), robot.pitch);
  ck_assert_double_eq(us_num(d, "roll"), robot.roll);
  /* an ATRV reads z = 0.10 at rest (the reference's [test]) */
  ck_assert_double_eq_tol(us_num(d, "z"), 0.10, 0.002);
  ck_assert_double_eq_tol(us_num(d, "yaw"), 0.5, 1e-3);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_sensor_translated_and_rotated_on_its_robot) {
  /* robot yawed 0.5 rad; the sensor 0.5 m ahead and 0.2 m up on it,
   * turned a further 0.3 rad and pitched 0.2 rad */
  morsim_pose at = {1.0, 2.0, 0.10, 0, 0, 0.5};
  morsim_pose local = {0.5, 0, 0.2, 0, 0.2, 0.3};
  morsim_world *w = pose_world(&at, &local, 0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  morsim_pose robot, sensor;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &robot), 0);
  ck_assert_int_eq(morsim_object_get_pose(w, "robot.pose", &sensor), 0);
  cJSON *d = record(w);
  /* the sensor's own pose, not its robot's */
  ck_assert_double_eq_tol(us_num(d, "x"), robot.x + 0.5 * cos(robot.yaw), 1e-3);
  ck_assert_double_eq_tol(us_num(d, "y"), robot.y + 0.5 * sin(robot.yaw), 1e-3);
  ck_assert_double_eq_tol(us_num(d, "z"), robot.z + 0.2, 1e-3);
  ck_assert_double_eq_tol(us_num(d, "yaw"), robot.yaw + 0.3, 1e-3);
  ck_assert_double_eq_tol(us_num(d, "pitch"), 0.2, 1e-3);
  ck_assert_double_eq_tol(us_num(d, "roll"), 0.0, 1e-3);
  /* and what morsim_object_get_pose says of the sensor, to the bit */
  ck_assert_double_eq(us_num(d, "x"), sensor.x);
  ck_assert_double_eq(us_num(d, "y"), sensor.y);
  ck_assert_double_eq(us_num(d, "z"), sensor.z);
  ck_assert_double_eq(us_num(d, "yaw"), sensor.yaw);
  ck_assert_double_eq(us_num(d, "pitch"), sensor.pitch);
  ck_assert_double_eq(us_num(d, "roll"), sensor.roll);
  cJSON_Delete(d);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_read_at_its_frequency) {
  /* at 10 Hz in a 60 Hz world the record changes every sixth tick, and
   * between readings keeps the time and place of the last one */
  morsim_pose at = {0, 0, 0.10, 0, 0, 0};
  morsim_world *w = pose_world(&at, NULL, 10);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *first = record(w);
  double t0 = us_num(first, "timestamp");
  cJSON_Delete(first);
  /* move the robot between readings: the record does not follow at once */
  US_REQ_EQ(w, "1 simulation set_object_position [\"robot\", [3, 0, 0.1]]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *d = record(w);
  ck_assert_double_eq(us_num(d, "timestamp"), t0);
  ck_assert_double_lt(us_num(d, "x"), 1.0);
  cJSON_Delete(d);
  int ticks = 1;
  double x = 0;
  while (ticks < 12) {
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    ticks++;
    d = record(w);
    x = us_num(d, "x");
    double t = us_num(d, "timestamp");
    cJSON_Delete(d);
    if (t != t0) {
      ck_assert_double_eq_tol(t - t0, 0.1, 1e-9);
      break;
    }
  }
  ck_assert_int_le(ticks, 7);
  ck_assert_double_eq_tol(x, 3.0, 1e-3);
  morsim_world_free(w);
}
END_TEST

/* At a kinematic robot's origin, Pose reads the body's level pose
 * (pose.c): the same bits as the general path, the robot's pose composed
 * with the identity and then to_euler, signed zeros included (robots at
 * yaw -0 driven straight and turning, one at rest at pi, turning through
 * both signs). */
START_TEST(test_kinematic_fast_path_same_bits) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_kinematic(w, 1), 0);
  static const double yaws[] = {-0.0, 0.0, M_PI, -0.0, 3.0, M_PI, 1e-300, -2.5e-17};
  static const char *cmds[] = {"[0.7, -0.3]", "[0.0, 1.1]", "[-1.0, 0.2]", "[0.5, 0.0]",
                               "[2.0, -2.0]", "[0.0, 0.0]", "[1.0, 1e-12]", "[-0.3, -1e-10]"};
  enum { N = sizeof yaws / sizeof yaws[0] };
  char name[32], line[96];
  for (int i = 0; i < N; i++) {
    snprintf(name, sizeof name, "r%d", i);
    ck_assert_int_eq(morsim_robot_add(w, "ATRV", name), 0);
    morsim_pose at = {-40.0 + 10.0 * i, i % 2 ? -0.0 : 3.0 * i, 0.1, 0, 0, yaws[i]};
    ck_assert_int_eq(morsim_object_set_pose(w, name, &at), 0);
    snprintf(name, sizeof name, "r%d.pose", i);
    ck_assert_int_eq(morsim_component_add(w, "Pose", name), 0);
    snprintf(name, sizeof name, "r%d.motion", i);
    ck_assert_int_eq(morsim_component_add(w, "MotionVW", name), 0);
    ck_assert_int_eq(morsim_component_add_service(w, name), 0);
  }
  ck_assert_int_eq(morsim_world_start(w), 0);
  /* The builder's yaw -0 is a +0 sine; a rotation whose sine is -0 (a pose
   * set from a matrix) keeps yaw -0 and sine -0 in the body. */
  morsim__object *r3 = morsim__world_find(w, "r3");
  ck_assert_ptr_nonnull(r3);
  morsim__xform x3, turned;
  morsim__body_get_xform(r3->body, &x3);
  morsim__xform_from_euler(&turned, x3.p, 0, 0, 1.0);
  ck_assert_int_eq(morsim__body_set_xform(r3->body, &turned), 0); /* a sine that is not +-0 */
  x3.R[1] = 0.0;
  x3.R[3] = -0.0;
  ck_assert_int_eq(morsim__body_set_xform(r3->body, &x3), 0);
  for (int i = 0; i < N; i++) {
    snprintf(line, sizeof line, "1 r%d.motion set_speed %s", i, cmds[i]);
    us_req(w, line);
  }
  for (int tick = 0; tick < 240; tick++) {
    ck_assert_int_eq(morsim_world_step(w, 1), 0);
    for (int i = 0; i < N; i++) {
      snprintf(name, sizeof name, "r%d.pose", i);
      morsim__object *o = morsim__world_find(w, name);
      ck_assert_ptr_nonnull(o);
      const double *st = (const double *)o->state; /* x, y, z, yaw, pitch, roll */
      morsim__xform t;
      morsim__object_world_xform(o, &t);
      double want[6] = {t.p[0], t.p[1], t.p[2], 0, 0, 0};
      morsim__xform_to_euler(&t, &want[5], &want[4], &want[3]);
      ck_assert_msg(memcmp(st, want, sizeof want) == 0, "tick %d robot %d: %a %a %a %a %a %a", tick, i,
                    st[0], st[1], st[2], st[3], st[4], st[5]);
    }
  }
  morsim_world_free(w);
}
END_TEST

static Suite *pose_suite(void) {
  Suite *s = suite_create("pose");
  TCase *tc = tcase_create("record");
  tcase_add_test(tc, test_record_layout);
  tcase_add_test(tc, test_robot_origin_when_not_moved_on_it);
  tcase_add_test(tc, test_sensor_translated_and_rotated_on_its_robot);
  tcase_add_test(tc, test_read_at_its_frequency);
  tcase_add_test(tc, test_kinematic_fast_path_same_bits);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(pose_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
