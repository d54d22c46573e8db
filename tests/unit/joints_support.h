/* The fixture of the jointed types' tests (test_type_ptu.c,
 * test_type_ptu_posture.c, test_type_armature.c, test_type_armature_pose.c,
 * test_type_gripper.c): a world loaded from a scene document (so that
 * "parent" is the scene's), started, with sync requests in process and
 * async ones dispatched from fake connections, their answers captured
 * (unit_support.h's US_DISPATCH_FIXTURE). */
#ifndef MORSIM_TESTS_JOINTS_SUPPORT_H
#define MORSIM_TESTS_JOINTS_SUPPORT_H

#define US_DISPATCH_FIXTURE
#include "unit_support.h"

static inline void joints_start(const char *scene) {
  w = us_world_new(1);
  int rc = morsim_world_load_scene(w, scene, strlen(scene));
  ck_assert_msg(rc == 0, "scene: %s", morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  install_capture(w);
}

/* A component's record as JSON (the caller deletes it). */
static inline cJSON *joints_data(const char *name) {
  char buf[4096];
  int n = morsim_component_get_data(w, name, buf, sizeof buf);
  ck_assert_msg(n > 0, "get_data(%s) = %d", name, n);
  cJSON *j = cJSON_ParseWithLength(buf, (size_t)n);
  ck_assert_ptr_nonnull(j);
  return j;
}

static inline double joints_field(const char *name, const char *field) {
  cJSON *j = joints_data(name);
  double v = us_num(j, field);
  cJSON_Delete(j);
  return v;
}

/* The next captured answer, whatever it is ("" when none). */
static inline const char *joints_next_answer(void) {
  return cap_seen < ncap ? cap[cap_seen++].line : "";
}

#endif
