/* Helpers of the robot types' unit tests (test_robot_types.c, test_type_<robot>.c and
 * test_type_motion_vw_diff.c): a started world of one robot from a scene
 * document, its Pose, its get_properties. Static inline only. */
#ifndef MORSIM_TESTS_ROBOT_SUPPORT_H
#define MORSIM_TESTS_ROBOT_SUPPORT_H

#include <math.h>

#include "unit_support.h"

#include "components/component.h"
#include "world/world.h"

/* A world (60 Hz, relative time) of one robot `robot` of `type` with a
 * Pose `robot.pose` at its origin, services on everything, and the robot's
 * extra scene keys `extra` (JSON members after the type, e.g.
 * `"properties": {"friction": 5}`, or "") and extra components
 * `components` (JSON objects after the Pose's, or ""). Started: 0 expected
 * from morsim_world_start unless `start_rc` says otherwise (the world is
 * then freed and NULL returned). */
static inline morsim_world *rs_world(const char *type, const char *extra, const char *components,
                                     int start_rc) {
  morsim_world *w = us_world_new(1);
  char scene[4096];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"%s\", "
           "\"services\": true%s%s, \"components\": [{\"name\": \"robot.pose\", \"type\": "
           "\"Pose\", \"services\": true}%s%s]}]}",
           type, *extra ? ", " : "", extra, *components ? ", " : "", components);
  ck_assert_msg(morsim_world_load_scene(w, scene, strlen(scene)) == 0, "scene %s: %s", scene,
                morsim_world_errmsg(w));
  int rc = morsim_world_start(w);
  ck_assert_msg(rc == start_rc, "start = %d (%s), expected %d", rc, morsim_world_errmsg(w),
                start_rc);
  if (rc != 0) {
    morsim_world_free(w);
    return NULL;
  }
  return w;
}

/* The robot's pose (the API's view). */
static inline morsim_pose rs_pose(morsim_world *w, const char *name) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, name, &p), 0);
  return p;
}

/* robot.pose's record, after it ran; the caller deletes it. */
static inline cJSON *rs_pose_data(morsim_world *w) {
  char buf[1024];
  int n = morsim_component_get_data(w, "robot.pose", buf, sizeof buf);
  ck_assert_int_gt(n, 0);
  cJSON *j = cJSON_ParseWithLength(buf, (size_t)n);
  ck_assert_ptr_nonnull(j);
  return j;
}

/* `robot get_properties`'s "properties" object; the caller deletes the
 * whole answer (*answer). */
static inline const cJSON *rs_properties(morsim_world *w, cJSON **answer) {
  *answer = us_req_json(w, "p", "p robot get_properties");
  const cJSON *props = cJSON_GetObjectItemCaseSensitive(*answer, "properties");
  ck_assert_msg(cJSON_IsObject(props), "no properties object");
  return props;
}

/* The value of property `name` in a get_properties answer (NULL: absent). */
static inline const cJSON *rs_prop_value(const cJSON *props, const char *name) {
  const cJSON *e = cJSON_GetObjectItemCaseSensitive(props, name);
  return e ? cJSON_GetArrayItem(e, 0) : NULL;
}

/* The registered type `name` (fails when it is not). */
static inline const morsim__type *rs_type(const char *name) {
  const morsim__type *t = morsim__type_find(name);
  ck_assert_msg(t != NULL, "type %s is not registered", name);
  return t;
}

/* A robot's body's world z of its lowest point at rest, from its model:
 * the origin at rest_z minus how far the shape reaches below it. */
static inline double rs_model_bottom(const morsim__robot_model *m) {
  double half = m->body.shape == MORSIM__SHAPE_CYLINDER ? m->body.size[1] / 2
                                                          : m->body.size[2] / 2;
  return m->rest_z + m->body.box_offset[2] - half;
}

#endif
