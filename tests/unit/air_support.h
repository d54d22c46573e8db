/* Shared by the air-sensor tests (test_type_{imu,magnetometer,barometer,
 * thermometer,attitude,airspeed}.c): a scene from JSON text, a sensor's
 * record. */
#ifndef MORSIM_TESTS_UNIT_AIR_SUPPORT_H
#define MORSIM_TESTS_UNIT_AIR_SUPPORT_H

#include <check.h>
#include <cjson/cJSON.h>
#include <stdio.h>
#include <string.h>

#include "unit_support.h"

/* A world loaded from `scene` (JSON), started. */
static inline morsim_world *air_world(const char *scene) {
  morsim_world *w = us_world_new(1);
  int rc = morsim_world_load_scene(w, scene, strlen(scene));
  ck_assert_msg(rc == 0, "load: %s (%s)", morsim_err_name(rc), morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

/* The record of component `name` (parsed; the caller frees it). */
static inline cJSON *air_record(morsim_world *w, const char *name) {
  static char buf[16384];
  int n = morsim_component_get_data(w, name, buf, sizeof buf);
  ck_assert_msg(n > 0, "get_data %s: %d", name, n);
  cJSON *j = cJSON_Parse(buf);
  ck_assert_ptr_nonnull(j);
  return j;
}

/* Element `i` of the array `key` of `obj`. */
static inline double air_at(const cJSON *obj, const char *key, int i) {
  const cJSON *a = cJSON_GetObjectItemCaseSensitive(obj, key);
  ck_assert_msg(cJSON_IsArray(a) && cJSON_GetArraySize(a) > i, "%s is not an array", key);
  const cJSON *v = cJSON_GetArrayItem(a, i);
  ck_assert(cJSON_IsNumber(v));
  return v->valuedouble;
}

#endif
