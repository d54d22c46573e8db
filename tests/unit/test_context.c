/* The component context: per-component noise from the world's seed and
 * the component's name, the environment's properties and geodetic origin,
 * the scene handle, and poses and velocities (issue 10). */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "components/component.h"
#include "unit_support.h"
#include "world/world.h"

static morsim_world *two_robot_world(uint64_t seed, int with_second) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_seed(w, seed), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "a"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "a.pose"), 0);
  /* A generator comes with an object's first modifier (the only code that draws). */
  ck_assert_int_eq(morsim_component_add_modifier(w, "a.pose", "Noise", NULL), 0);
  if (with_second) {
    ck_assert_int_eq(morsim_robot_add(w, "ATRV", "b"), 0);
    ck_assert_int_eq(morsim_component_add(w, "Pose", "b.pose"), 0);
    ck_assert_int_eq(morsim_component_add_modifier(w, "b.pose", "Noise", NULL), 0);
  }
  ck_assert_int_eq(morsim__world_build(w), 0);
  return w;
}

START_TEST(test_rng_is_per_name_and_seed) {
  morsim_world *one = two_robot_world(7, 0), *two = two_robot_world(7, 1), *other = two_robot_world(8, 1);
  morsim__object *a1 = morsim__world_find(one, "a.pose"), *a2 = morsim__world_find(two, "a.pose");
  morsim__object *b2 = morsim__world_find(two, "b.pose"), *a3 = morsim__world_find(other, "a.pose");
  /* Adding robot b changes nothing of a's noise; another name or another
   * seed gives another sequence. */
  int same_b = 1, same_seed = 1;
  for (int i = 0; i < 100; i++) {
    uint64_t x = morsim__rng_next(a1->rng);
    ck_assert_uint_eq(x, morsim__rng_next(a2->rng));
    if (morsim__rng_next(b2->rng) != x) same_b = 0;
    if (morsim__rng_next(a3->rng) != x) same_seed = 0;
  }
  ck_assert(!same_b && !same_seed);
  morsim_world_free(one);
  morsim_world_free(two);
  morsim_world_free(other);
}
END_TEST

START_TEST(test_rng_gauss_and_uniform_moments) {
  morsim__rng r;
  morsim__rng_seed(&r, 42, "robot.imu");
  double sum = 0, sum2 = 0, umin = 1, umax = 0;
  const int n = 200000;
  for (int i = 0; i < n; i++) {
    double g = morsim__rng_gauss(&r, 2.0);
    sum += g;
    sum2 += g * g;
    double u = morsim__rng_uniform(&r);
    ck_assert(u >= 0.0 && u < 1.0);
    if (u < umin) umin = u;
    if (u > umax) umax = u;
  }
  double mean = sum / n, var = sum2 / n - mean * mean;
  /* 200,000 samples: the standard error of the mean is 0.0045 */
  ck_assert_double_lt(fabs(mean), 0.02);
  ck_assert_double_lt(fabs(var - 4.0), 0.08);
  ck_assert_double_lt(umin, 1e-4);
  ck_assert_double_gt(umax, 1 - 1e-4);
}
END_TEST

static const char scene_geo[] =
    "{\"morsim_scene\": 1, \"environment\": {\"properties\": {\"longitude\": 1.433, \"latitude\": "
    "43.56, \"altitude\": 135.0, \"angle_against_north\": 20, \"temperature\": 15}}, "
    "\"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", \"components\": [{\"name\": \"r.pose\", "
    "\"type\": \"Pose\"}]}]}";

START_TEST(test_environment_properties_reach_the_context) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_load_scene(w, scene_geo, strlen(scene_geo)), 0);
  ck_assert_int_eq(morsim__world_build(w), 0);
  morsim__ctx ctx = morsim__world_ctx(w);
  ck_assert_ptr_nonnull(ctx.scene);
  ck_assert_int_eq(ctx.geo->set, 1);
  ck_assert_double_eq(ctx.geo->longitude, 1.433);
  ck_assert_double_eq(ctx.geo->latitude, 43.56);
  ck_assert_double_eq(ctx.geo->altitude, 135.0);
  ck_assert_double_eq(ctx.geo->angle_against_north, 20);
  ck_assert_ptr_nonnull(ctx.env);
  /* Properties morsim does not read are kept as given. */
  const cJSON *t = cJSON_GetObjectItemCaseSensitive(ctx.env, "temperature");
  ck_assert(cJSON_IsNumber(t) && t->valuedouble == 15);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_bad_origin_is_refused_and_the_load_undone) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_load_scene(w, scene_geo, strlen(scene_geo)), 0);
  static const char bad[] =
      "{\"morsim_scene\": 1, \"environment\": {\"properties\": {\"longitude\": 3, \"latitude\": 91}}}";
  ck_assert_int_eq(morsim_world_load_scene(w, bad, strlen(bad)), MORSIM_EPARSE);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), "latitude"));
  /* All or nothing: the first scene's origin is still there. */
  ck_assert_int_eq(w->geo.set, 1);
  ck_assert_double_eq(w->geo.latitude, 43.56);
  static const char no_geo[] = "{\"morsim_scene\": 1, \"environment\": {\"properties\": {\"altitude\": 3}}}";
  ck_assert_int_eq(morsim_world_load_scene(w, no_geo, strlen(no_geo)), 0);
  ck_assert_int_eq(w->geo.set, 0); /* no longitude/latitude: no origin */
  ck_assert_double_eq(w->geo.altitude, 3);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_velocity_of_a_driven_robot_and_its_component) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "r"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "r.motion"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "r.pose"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "r.motion"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  double lin[3], ang[3];
  morsim__object *pose = morsim__world_find(w, "r.pose");
  morsim__object_velocity(pose, lin, ang);
  ck_assert_double_lt(fabs(lin[0]) + fabs(ang[2]), 1e-6);
  US_REQ_EQ(w, "s r.motion set_speed [1.0, 0.5]", "s SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  morsim__object_velocity(pose, lin, ang);
  ck_assert_double_lt(fabs(hypot(lin[0], lin[1]) - 1.0), 1e-3);
  ck_assert_double_lt(fabs(ang[2] - 0.5), 1e-3);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_scene_queries_see_robots_by_their_object) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "r"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "r.pose"), 0);
  ck_assert_int_eq(morsim_object_set_game_property(w, "r", "Obstacle", "true"), 0);
  ck_assert_int_eq(morsim__world_build(w), 0);
  morsim__ctx ctx = morsim__world_ctx(w);
  ck_assert_ptr_nonnull(ctx.scene);
  morsim__object *robot = morsim__world_find(w, "r"), *pose = morsim__world_find(w, "r.pose");
  const double down[3] = {0, 0, -1}, above[3] = {0, 0, 5}, aside[3] = {10, 0, 5};
  morsim__ray_hit hit;
  ck_assert_int_eq(morsim__query_ray(ctx.scene, above, down, 20, NULL, &hit), 1);
  ck_assert_ptr_eq(hit.owner, morsim__object_entity(robot));
  ck_assert_ptr_eq(morsim__entity_object(hit.owner), robot);
  ck_assert_str_eq(morsim__entity_name(hit.owner), "r");
  /* and the free properties sensors filter on */
  const cJSON *obstacle = cJSON_GetObjectItemCaseSensitive(morsim__entity_properties(hit.owner), "Obstacle");
  ck_assert(cJSON_IsTrue(obstacle));
  ck_assert_int_eq(hit.is_body, 1);
  /* Beside the robot the ray meets the ground, which has no owner. */
  ck_assert_int_eq(morsim__query_ray(ctx.scene, aside, down, 20, NULL, &hit), 1);
  ck_assert_ptr_null(hit.owner);
  ck_assert_double_lt(fabs(hit.distance - 5.0), 1e-9);
  /* A sensor looks through its own robot. */
  void *self[] = {morsim__object_entity(robot)};
  morsim__query_filter mine = {self, 1};
  ck_assert_int_eq(morsim__query_ray(ctx.scene, above, down, 20, &mine, &hit), 1);
  ck_assert_ptr_null(hit.owner);
  (void)pose;
  morsim_world_free(w);
}
END_TEST

int main(void) {
  Suite *s = suite_create("context");
  TCase *tc = tcase_create("context");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_rng_is_per_name_and_seed);
  tcase_add_test(tc, test_rng_gauss_and_uniform_moments);
  tcase_add_test(tc, test_environment_properties_reach_the_context);
  tcase_add_test(tc, test_bad_origin_is_refused_and_the_load_undone);
  tcase_add_test(tc, test_velocity_of_a_driven_robot_and_its_component);
  tcase_add_test(tc, test_scene_queries_see_robots_by_their_object);
  suite_add_tcase(s, tc);
  SRunner *r = srunner_create(s);
  srunner_run_all(r, CK_NORMAL);
  int failed = srunner_ntests_failed(r);
  srunner_free(r);
  return failed ? 1 : 0;
}
