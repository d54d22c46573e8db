/* Unit tests for the one list of types and the library's description of
 * itself (components/types.h, registry.c, describe.c; morsim_types_json and
 * morsim_type_describe in include/morsim/morsim.h): the JSON parses, holds
 * every registered type with exactly its tables' entries, and carries known
 * defaults; numeric ranges are described and enforced. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "components/component.h"
#include "components/modifier.h"
#include "unit_support.h"

static cJSON *catalogue;

static void setup(void) {
  const char *text = morsim_types_json();
  ck_assert_ptr_nonnull(text);
  catalogue = us_json_loads(text, strlen(text));
  ck_assert_msg(catalogue != NULL, "morsim_types_json() is not JSON: %.200s", text);
}

static void teardown(void) {
  cJSON_Delete(catalogue);
  catalogue = NULL;
}

static const cJSON *item(const cJSON *obj, const char *key) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
  ck_assert_msg(v != NULL, "no key '%s'", key);
  return v;
}

static const cJSON *by_name(const cJSON *array, const char *name) {
  const cJSON *e;
  cJSON_ArrayForEach(e, array) {
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(e, "name");
    if (cJSON_IsString(n) && strcmp(n->valuestring, name) == 0) return e;
  }
  ck_abort_msg("no entry named '%s'", name);
  return NULL;
}

static const cJSON *type_entry(const char *name) { return by_name(item(catalogue, "types"), name); }

static const char *kind_word(morsim_kind k) {
  return k == MORSIM_KIND_ROBOT ? "robot" : k == MORSIM_KIND_SENSOR ? "sensor" : "actuator";
}

START_TEST(test_every_registered_type_in_registry_order) {
  ck_assert_str_eq(item(catalogue, "version")->valuestring, morsim_version_string());
  const cJSON *types = item(catalogue, "types");
  ck_assert_int_eq(cJSON_GetArraySize(types), morsim_type_count());
  ck_assert_int_ge(morsim_type_count(), 4);
  for (int i = 0; i < morsim_type_count(); i++) {
    const cJSON *t = cJSON_GetArrayItem(types, i);
    ck_assert_str_eq(item(t, "name")->valuestring, morsim_type_name(i));
    ck_assert_str_eq(item(t, "kind")->valuestring, kind_word((morsim_kind)morsim_type_kind(i)));
  }
}
END_TEST

/* What the tables hold, entry for entry (sensors' records start with the
 * timestamp the framework adds). */
START_TEST(test_counts_and_names_match_the_tables) {
  for (int i = 0; i < morsim__type_count(); i++) {
    const morsim__type *t = morsim__type_at(i);
    const cJSON *d = type_entry(t->name);
    const cJSON *fields = item(d, "fields"), *props = item(d, "properties"),
                *services = item(d, "services");
    int extra = t->kind == MORSIM_KIND_SENSOR;
    ck_assert_int_eq(cJSON_GetArraySize(fields), t->nfields + extra);
    if (extra) ck_assert_str_eq(item(cJSON_GetArrayItem(fields, 0), "name")->valuestring, "timestamp");
    for (int f = 0; f < t->nfields; f++)
      ck_assert_str_eq(item(cJSON_GetArrayItem(fields, f + extra), "name")->valuestring,
                       t->fields[f].name);
    /* MORSE's properties in order (a robot's own after every robot's);
     * builder-only ones (a robot's mass) are described under "robot" */
    int described = 0;
    for (int p = 0; p < morsim__type_nprops(t); p++) {
      const morsim__field *f = morsim__type_prop(t, p);
      if (f->builder_only) continue;
      ck_assert_str_eq(item(cJSON_GetArrayItem(props, described++), "name")->valuestring, f->name);
    }
    ck_assert_int_eq(cJSON_GetArraySize(props), described);
    ck_assert_int_eq(cJSON_GetArraySize(services), t->nservices);
    for (int s = 0; s < t->nservices; s++) {
      const cJSON *sd = cJSON_GetArrayItem(services, s);
      ck_assert_str_eq(item(sd, "name")->valuestring, t->services[s].name);
      ck_assert_int_eq(cJSON_GetArraySize(item(sd, "params")), t->services[s].nparams);
      ck_assert_int_eq(cJSON_IsTrue(item(sd, "async")), t->services[s].async != 0);
    }
    ck_assert_int_eq(cJSON_GetObjectItemCaseSensitive(d, "robot") != NULL, t->robot != NULL);
    ck_assert_int_eq(cJSON_GetObjectItemCaseSensitive(d, "frequency") != NULL,
                     t->kind != MORSIM_KIND_ROBOT);
  }
}
END_TEST

START_TEST(test_modifiers_match_their_tables) {
  const cJSON *mods = item(catalogue, "modifiers");
  ck_assert_int_eq(cJSON_GetArraySize(mods), morsim__modifier_count());
  for (int i = 0; i < morsim__modifier_count(); i++) {
    const morsim__modifier *m = morsim__modifier_at(i);
    const cJSON *d = cJSON_GetArrayItem(mods, i);
    ck_assert_str_eq(item(d, "name")->valuestring, m->name);
    ck_assert_int_eq(cJSON_GetArraySize(item(d, "params")), m->nparams);
    const cJSON *type_name;
    cJSON_ArrayForEach(type_name, item(d, "types")) {
      const morsim__type *t = morsim__type_find(type_name->valuestring);
      ck_assert_msg(t != NULL, "modifier %s applies to unknown type %s", m->name,
                    type_name->valuestring);
      ck_assert(morsim__modifier_applies(m, t));
    }
  }
  /* Each type lists the modifier names that apply to it, once each. */
  for (int i = 0; i < morsim__type_count(); i++) {
    const morsim__type *t = morsim__type_at(i);
    const cJSON *names = item(type_entry(t->name), "modifiers");
    for (int j = 0; j < morsim__modifier_count(); j++) {
      const morsim__modifier *m = morsim__modifier_at(j);
      int listed = 0;
      const cJSON *n;
      cJSON_ArrayForEach(n, names) listed += strcmp(n->valuestring, m->name) == 0;
      if (morsim__modifier_applies(m, t)) ck_assert_int_eq(listed, 1);
    }
  }
  const cJSON *noise = by_name(mods, "Noise");
  const cJSON *pos_std = by_name(item(noise, "params"), "pos_std");
  ck_assert_double_eq(item(pos_std, "default")->valuedouble, 0.05);
  ck_assert_double_eq(cJSON_GetArrayItem(item(pos_std, "range"), 0)->valuedouble, 0.0);
  ck_assert_str_eq(cJSON_GetArrayItem(item(type_entry("Pose"), "modifiers"), 0)->valuestring,
                   "Noise");
}
END_TEST

START_TEST(test_known_defaults_appear_with_their_values) {
  const cJSON *mvw = type_entry("MotionVW");
  const cJSON *ct = by_name(item(mvw, "properties"), "ControlType");
  ck_assert_str_eq(item(ct, "type")->valuestring, "string");
  ck_assert_str_eq(item(ct, "default")->valuestring, "Velocity");
  ck_assert_str_eq(item(ct, "attribute")->valuestring, "_type");
  ck_assert_double_eq(item(mvw, "frequency")->valuedouble, 60.0);
  const cJSON *set_speed = by_name(item(mvw, "services"), "set_speed");
  ck_assert(cJSON_IsFalse(item(set_speed, "async")));
  ck_assert(cJSON_IsNull(item(set_speed, "policy")));
  ck_assert_str_eq(item(cJSON_GetArrayItem(item(set_speed, "params"), 1), "name")->valuestring, "w");

  const cJSON *wp = type_entry("Waypoint");
  const cJSON *props = item(wp, "properties");
  ck_assert(cJSON_IsTrue(item(by_name(props, "ObstacleAvoidance"), "default")));
  ck_assert(cJSON_IsFalse(item(by_name(props, "FreeZ"), "default")));
  ck_assert_double_eq_tol(item(by_name(props, "AngleTolerance"), "default")->valuedouble,
                          10.0 * M_PI / 180.0, 1e-15);
  ck_assert_double_eq(item(by_name(props, "Speed"), "default")->valuedouble, 1.0);
  ck_assert_str_eq(item(by_name(props, "Target"), "default")->valuestring, "");
  ck_assert_int_eq(item(by_name(props, "Target"), "max_length")->valueint, 63);
  ck_assert_double_eq(item(by_name(item(wp, "fields"), "tolerance"), "default")->valuedouble, 0.5);
  const cJSON *go = by_name(item(wp, "services"), "goto");
  ck_assert(cJSON_IsTrue(item(go, "async")));
  ck_assert_str_eq(item(go, "policy")->valuestring, "interruptible");
  const cJSON *tol = by_name(item(go, "params"), "tolerance");
  ck_assert(cJSON_IsFalse(item(tol, "required")));
  ck_assert_double_eq(item(tol, "default")->valuedouble, 0.5);
  ck_assert(cJSON_IsTrue(item(by_name(item(go, "params"), "x"), "required")));

  const cJSON *robot = item(type_entry("ATRV"), "robot");
  ck_assert_double_eq(item(robot, "mass")->valuedouble, 20.0);
  ck_assert_double_eq(item(robot, "rest_height")->valuedouble, 0.10);
  ck_assert(cJSON_IsTrue(item(robot, "ground_robot")));
  ck_assert_int_eq(cJSON_GetArraySize(item(robot, "size")), 3);
}
END_TEST

/* The described mass and friction ranges are the ones a robot enforces. */
START_TEST(test_numbers_carry_their_units) {
  const cJSON *pose = item(type_entry("Pose"), "fields");
  ck_assert_str_eq(item(by_name(pose, "timestamp"), "unit")->valuestring, "s");
  ck_assert_str_eq(item(by_name(pose, "x"), "unit")->valuestring, "m");
  ck_assert_str_eq(item(by_name(pose, "yaw"), "unit")->valuestring, "rad");
  const cJSON *mvw = type_entry("MotionVW");
  ck_assert_str_eq(item(by_name(item(mvw, "fields"), "w"), "unit")->valuestring, "rad/s");
  /* A string has no unit: null, not a missing key. */
  ck_assert(cJSON_IsNull(item(by_name(item(mvw, "properties"), "ControlType"), "unit")));
  const cJSON *wp = item(type_entry("Waypoint"), "properties");
  ck_assert_str_eq(item(by_name(wp, "Speed"), "unit")->valuestring, "m/s");
  ck_assert_str_eq(item(by_name(wp, "AngleTolerance"), "unit")->valuestring, "rad");
}
END_TEST

START_TEST(test_robot_body_ranges_are_the_enforced_ones) {
  const cJSON *robot = item(type_entry("ATRV"), "robot");
  static const char *const props[] = {"mass", "friction"};
  static const char *const keys[] = {"mass_range", "friction_range"};
  for (int i = 0; i < 2; i++) {
    const cJSON *r = item(robot, keys[i]);
    double lo = cJSON_GetArrayItem(r, 0)->valuedouble, hi = cJSON_GetArrayItem(r, 1)->valuedouble;
    ck_assert_double_lt(lo, hi);
    morsim_world *w = us_world_new(1);
    ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
    char text[64];
    double ok[2] = {lo, hi}, bad[2] = {lo - fmax(1e-9, fabs(lo) * 1e-9), hi * (1 + 1e-9)};
    for (int k = 0; k < 2; k++) {
      snprintf(text, sizeof text, "%.17g", ok[k]);
      ck_assert_msg(morsim_object_set_property(w, "robot", props[i], text) == 0, "%s = %s refused",
                    props[i], text);
      snprintf(text, sizeof text, "%.17g", bad[k]);
      ck_assert_msg(morsim_object_set_property(w, "robot", props[i], text) == MORSIM_ERANGE,
                    "%s = %s accepted", props[i], text);
    }
    morsim_world_free(w);
  }
}
END_TEST

START_TEST(test_describe_one_type_is_the_catalogue_entry) {
  for (int i = 0; i < morsim_type_count(); i++) {
    int need = morsim_type_describe(i, NULL, 0);
    ck_assert_int_gt(need, 0);
    char *buf = malloc((size_t)need + 1);
    ck_assert_int_eq(morsim_type_describe(i, buf, (size_t)need + 1), need);
    ck_assert_int_eq((int)strlen(buf), need);
    cJSON *one = us_json_loads(buf, strlen(buf));
    ck_assert_ptr_nonnull(one);
    ck_assert(us_json_equal(one, cJSON_GetArrayItem(item(catalogue, "types"), i)));
    cJSON_Delete(one);
    /* No room for the NUL: too short, and nothing promised in buf. */
    ck_assert_int_eq(morsim_type_describe(i, buf, (size_t)need), MORSIM_ESHORT);
    free(buf);
  }
  char small[8];
  ck_assert_int_eq(morsim_type_describe(-1, small, sizeof small), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_type_describe(morsim_type_count(), small, sizeof small), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_type_describe(0, NULL, 5), MORSIM_EINVAL);
  /* Static storage, built once. */
  ck_assert_ptr_eq(morsim_types_json(), morsim_types_json());
}
END_TEST

/* ------------------------------------------------------------- ranges */

typedef struct ranged_state {
  double gain;
  long long count;
  double free_value;
} ranged_state;

static const morsim__field ranged_fields[] = {
    {.name = "gain", .type = MORSIM__F_DOUBLE, .offset = offsetof(ranged_state, gain), .def = 1.0,
     .doc = "gain", .min = 0.0, .max = 10.0},
    {.name = "free_value", .type = MORSIM__F_DOUBLE, .offset = offsetof(ranged_state, free_value)},
};
static const morsim__field ranged_props[] = {
    {.name = "Count", .type = MORSIM__F_INT, .offset = offsetof(ranged_state, count), .def = 3,
     .min = 1, .max = 5, .attr = "_count"},
};
static const morsim__type ranged_type = {
    .name = "Ranged",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(ranged_state),
    MORSIM__FIELDS(ranged_fields),
    MORSIM__PROPS(ranged_props),
    .frequency = 10.0,
};

START_TEST(test_ranges_are_enforced_and_described) {
  ranged_state st;
  morsim__object o = {.name = "robot.ranged", .type = &ranged_type, .state = &st};
  morsim__object_apply_defaults(&o);
  ck_assert_int_eq(st.count, 3);
  morsim__buf err = MORSIM__BUF_INIT;
  cJSON *v = cJSON_CreateNumber(6);
  ck_assert_int_eq(morsim__object_set_property(&o, "Count", v, &err), MORSIM_ERANGE);
  ck_assert_ptr_nonnull(strstr(err.data, "must be from 1 to 5, not 6"));
  ck_assert_int_eq(st.count, 3);
  cJSON_SetNumberValue(v, 5);
  ck_assert_int_eq(morsim__object_set_property(&o, "Count", v, &err), 0);
  ck_assert_int_eq(st.count, 5);
  cJSON_Delete(v);

  morsim__buf_clear(&err);
  const char line[] = "{\"gain\": 10.5, \"free_value\": -1e9}";
  ck_assert_int_eq(morsim__object_merge(&o, line, sizeof line - 1, &err), 1);
  ck_assert_double_eq(st.gain, 1.0);
  ck_assert_double_eq(st.free_value, -1e9);
  ck_assert_ptr_nonnull(strstr(err.data, "'gain' must be from 0 to 10, not 10.5 (ignored)"));
  morsim__buf_clear(&err);
  const char edge[] = "{\"gain\": 10}";
  ck_assert_int_eq(morsim__object_merge(&o, edge, sizeof edge - 1, &err), 1);
  ck_assert_double_eq(st.gain, 10.0);
  morsim__buf_free(&err);

  morsim__buf out = MORSIM__BUF_INIT;
  morsim__jw jw;
  morsim__jw_init(&jw, &out);
  ck_assert_int_eq(morsim__type_describe_json(&jw, &ranged_type), 0);
  cJSON *d = cJSON_Parse(out.data);
  ck_assert_ptr_nonnull(d);
  const cJSON *gain = by_name(item(d, "fields"), "gain");
  ck_assert_double_eq(cJSON_GetArrayItem(item(gain, "range"), 0)->valuedouble, 0.0);
  ck_assert_double_eq(cJSON_GetArrayItem(item(gain, "range"), 1)->valuedouble, 10.0);
  ck_assert_ptr_null(cJSON_GetObjectItemCaseSensitive(by_name(item(d, "fields"), "free_value"),
                                                      "range"));
  const cJSON *count = by_name(item(d, "properties"), "Count");
  ck_assert_int_eq(item(count, "default")->valueint, 3);
  ck_assert_int_eq(cJSON_GetArrayItem(item(count, "range"), 1)->valueint, 5);
  ck_assert_str_eq(item(count, "attribute")->valuestring, "_count");
  cJSON_Delete(d);
  morsim__buf_free(&out);
}
END_TEST

static Suite *types_suite(void) {
  Suite *s = suite_create("types");
  TCase *tc = tcase_create("describe");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, test_every_registered_type_in_registry_order);
  tcase_add_test(tc, test_counts_and_names_match_the_tables);
  tcase_add_test(tc, test_modifiers_match_their_tables);
  tcase_add_test(tc, test_known_defaults_appear_with_their_values);
  tcase_add_test(tc, test_numbers_carry_their_units);
  tcase_add_test(tc, test_robot_body_ranges_are_the_enforced_ones);
  tcase_add_test(tc, test_describe_one_type_is_the_catalogue_entry);
  tcase_add_test(tc, test_ranges_are_enforced_and_described);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(types_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
