/* What test_type_velodyne_ray_cast.c and test_type_vlp16.c share: a robot
 * with one scanner `robot.laser` 1.0 m above the ground in front of a wall,
 * and readers of its record. */
#ifndef MORSIM_TESTS_SCANNER_SUPPORT_H
#define MORSIM_TESTS_SCANNER_SUPPORT_H

#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"

#define DEG (M_PI / 180.0)

/* A 40 m wide wall whose face is the plane x = 3. */
#define WALL "{\"name\": \"wall\", \"shape\": \"box\", \"size\": [1, 40, 10], \"translate\": [3.5, 0, 5]}"

/* An ATRV at the origin facing +X, scanner `type` 0.9 m above its origin
 * (1.0 m above the ground), started and stepped once. */
static inline morsim_world *scanner_world(const char *type, const char *objects) {
  morsim_world *w = us_world_new(1);
  char scene[2048];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
           "\"pose\": [0, 0, 0.1, 0, 0, 0], \"components\": [{\"name\": \"robot.laser\", "
           "\"type\": \"%s\", \"pose\": [0, 0, 0.9, 0, 0, 0], \"services\": true, "
           "\"properties\": {}}]}], \"objects\": [%s]}",
           type, objects);
  int rc = morsim_world_load_scene(w, scene, strlen(scene));
  ck_assert_msg(rc == 0, "load: %s (%s)", morsim_err_name(rc), morsim_world_errmsg(w));
  rc = morsim_world_start(w);
  ck_assert_msg(rc == 0, "start: %s (%s)", morsim_err_name(rc), morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  return w;
}

static inline cJSON *scanner_record(morsim_world *w) {
  size_t cap = 8u << 20;
  char *buf = malloc(cap);
  ck_assert_ptr_nonnull(buf);
  int n = morsim_component_get_data(w, "robot.laser", buf, cap);
  ck_assert_msg(n > 0, "get_data: %s", morsim_err_name(n));
  cJSON *j = cJSON_Parse(buf);
  free(buf);
  ck_assert_ptr_nonnull(j);
  return j;
}

static inline int scanner_nrays(const cJSON *rec) {
  int n = cJSON_GetArraySize(cJSON_GetObjectItem(rec, "range_list"));
  ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(rec, "point_list")), n);
  return n;
}

static inline double scanner_range(const cJSON *rec, int i) {
  const cJSON *v = cJSON_GetArrayItem(cJSON_GetObjectItem(rec, "range_list"), i);
  ck_assert_ptr_nonnull(v);
  return v->valuedouble;
}

static inline void scanner_point(const cJSON *rec, int i, double p[3]) {
  const cJSON *v = cJSON_GetArrayItem(cJSON_GetObjectItem(rec, "point_list"), i);
  ck_assert_msg(cJSON_IsArray(v) && cJSON_GetArraySize(v) == 3, "point %d is not [x, y, z]", i);
  for (int k = 0; k < 3; k++) p[k] = cJSON_GetArrayItem(v, k)->valuedouble;
}

/* Ray i hit at `want` (sensor frame) within `tol`, at its distance. */
static inline void scanner_assert_point(const cJSON *rec, int i, const double want[3],
                                        double tol) {
  double p[3];
  scanner_point(rec, i, p);
  for (int k = 0; k < 3; k++)
    ck_assert_msg(fabs(p[k] - want[k]) < tol,
                  "ray %d: point [%.9f, %.9f, %.9f], expected [%.9f, %.9f, %.9f]", i, p[0], p[1],
                  p[2], want[0], want[1], want[2]);
  double d = sqrt(want[0] * want[0] + want[1] * want[1] + want[2] * want[2]);
  ck_assert_double_eq_tol(scanner_range(rec, i), d, tol);
}

static inline void scanner_assert_miss(const cJSON *rec, int i, double laser_range) {
  double p[3];
  scanner_point(rec, i, p);
  ck_assert_msg(p[0] == 0.0 && p[1] == 0.0 && p[2] == 0.0, "ray %d: [%g, %g, %g], a miss expected",
                i, p[0], p[1], p[2]);
  ck_assert_double_eq(scanner_range(rec, i), laser_range);
}

/* A property's value from get_properties. */
static inline double scanner_prop(morsim_world *w, const char *name) {
  cJSON *a = us_req_json(w, "1", "1 robot.laser get_properties");
  const cJSON *v =
      cJSON_GetArrayItem(cJSON_GetObjectItem(cJSON_GetObjectItem(a, "properties"), name), 0);
  ck_assert_msg(v != NULL, "no property %s", name);
  double d = cJSON_IsBool(v) ? cJSON_IsTrue(v) : v->valuedouble;
  cJSON_Delete(a);
  return d;
}

/* The class `details` reports for robot.laser. */
static inline void scanner_assert_class(morsim_world *w, const char *cls) {
  cJSON *d = us_req_json(w, "1", "1 simulation details");
  const cJSON *c = cJSON_GetObjectItem(
      cJSON_GetObjectItem(cJSON_GetArrayItem(cJSON_GetObjectItem(d, "robots"), 0), "components"),
      "robot.laser");
  ck_assert_str_eq(cJSON_GetObjectItem(c, "type")->valuestring, cls);
  cJSON_Delete(d);
}

/* The type's described frequency. */
static inline double scanner_frequency(const char *type) {
  char buf[1 << 16];
  for (int k = 0; k < morsim_type_count(); k++) {
    if (strcmp(morsim_type_name(k), type) != 0) continue;
    ck_assert_int_gt(morsim_type_describe(k, buf, sizeof buf), 0);
    cJSON *d = cJSON_Parse(buf);
    ck_assert_ptr_nonnull(d);
    double hz = cJSON_GetObjectItem(d, "frequency")->valuedouble;
    cJSON_Delete(d);
    return hz;
  }
  ck_abort_msg("no type %s", type);
  return 0;
}

#endif
