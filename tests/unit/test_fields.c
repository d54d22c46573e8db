/* Unit tests for the field tables (lib/components/object.c, component.h):
 * the list, map and record field types the catalogue needs (a scan's
 * range_list, point_list, near_objects, a semantic camera's objects)
 * encoded as json.dumps writes them, merged with their type errors and
 * described; abstraction levels per field, on a test-only type (none of
 * today's types has levels in MORSE); a robot's properties (MORSE's
 * NoGravity and GroundRobot, the builder's mass and friction); free game
 * properties. */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "components/component.h"
#include "unit_support.h"
#include "world/world.h"

/* ------------------------------------------------ a test-only type */

typedef struct seen_object {
  char name[32];
  double position[3];
  double orientation[4];
  int visible;
} seen_object;

static const morsim__field seen_fields[] = {
    MORSIM__F(seen_object, name, MORSIM__F_STRING, .doc = "its name"),
    MORSIM__F(seen_object, position, MORSIM__F_VEC3, .doc = "where"),
    MORSIM__F(seen_object, orientation, MORSIM__F_QUAT, .doc = "which way"),
    MORSIM__F(seen_object, visible, MORSIM__F_BOOL, .def = 1, .doc = "seen"),
};

typedef struct gadget_state {
  MORSIM__LIST(double, 8) ranges;
  MORSIM__LIST(morsim__point, 4) points;
  MORSIM__LIST(morsim__named_value, 3) near;
  MORSIM__LIST(seen_object, 2) objects;
  double raw_only, cooked_only, both;
  char label[8];
  char hint[16];
  double gain;
} gadget_state;

/* MORSE's None while unset: a layout of its own. */
static void encode_hint(morsim__jw *jw, const morsim__field *f, const void *base) {
  const char *s = (const char *)base + f->offset;
  if (*s) {
    morsim__jw_string(jw, s);
  } else {
    morsim__jw_null(jw);
  }
}

static const morsim__field gadget_fields[] = {
    MORSIM__LIST_F(gadget_state, ranges, MORSIM__F_NUMBERS, .min = 0, .max = 1e17,
                   .doc = "distances, m"),
    MORSIM__LIST_F(gadget_state, points, MORSIM__F_POINTS, .doc = "hits"),
    MORSIM__LIST_F(gadget_state, near, MORSIM__F_NAMED, .min = 0, .max = 50,
                   .doc = "distance by name"),
    MORSIM__LIST_F(gadget_state, objects, MORSIM__F_RECORDS, MORSIM__RECORD(seen_object, seen_fields),
                   .doc = "what it sees"),
    MORSIM__F(gadget_state, raw_only, MORSIM__F_DOUBLE, MORSIM__LEVELS("raw"), .doc = "raw"),
    MORSIM__F(gadget_state, cooked_only, MORSIM__F_DOUBLE, MORSIM__LEVELS("cooked"),
              .doc = "cooked"),
    MORSIM__F(gadget_state, both, MORSIM__F_DOUBLE, MORSIM__LEVELS("raw", "cooked"),
              .doc = "both"),
    MORSIM__F(gadget_state, label, MORSIM__F_STRING, .def_str = "none", .doc = "a label"),
    MORSIM__F(gadget_state, hint, MORSIM__F_STRING, .encode = encode_hint, .doc = "or None"),
};

static const morsim__field gadget_props[] = {
    MORSIM__P(gadget_state, gain, "Gain", MORSIM__F_DOUBLE, .def = 1.0, .min = 0, .max = 10,
              .attr = "_gain", .doc = "how much"),
};

static const char *const gadget_levels[] = {"raw", "cooked", NULL};

static const morsim__type gadget = {
    .name = "Gadget",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(gadget_state),
    MORSIM__FIELDS(gadget_fields),
    MORSIM__PROPS(gadget_props),
    .frequency = 10.0,
    .levels = gadget_levels,
};

static morsim__object *gadget_new(void) {
  morsim__object *o = calloc(1, sizeof *o);
  ck_assert_ptr_nonnull(o);
  o->name = "robot.gadget";
  o->type = &gadget;
  o->level = gadget.levels[0];
  o->state = calloc(1, sizeof(gadget_state));
  ck_assert_ptr_nonnull(o->state);
  morsim__object_apply_defaults(o);
  return o;
}

static void gadget_free(morsim__object *o) {
  if (o->cold) cJSON_Delete(o->cold->game_props);
  free(o->cold);
  free(o->state);
  free(o);
}

/* The record as get_local_data and the stream write it. */
static const char *encoded(const morsim__object *o) {
  static char text[2048];
  morsim__buf out = MORSIM__BUF_INIT;
  morsim__jw jw;
  morsim__jw_init(&jw, &out);
  morsim__object_encode(o, &jw);
  ck_assert(!out.oom && !jw.error);
  snprintf(text, sizeof text, "%s", out.data);
  morsim__buf_free(&out);
  return text;
}

/* Merges one line; returns the number of keys taken, the messages in `err`. */
static int merge(morsim__object *o, const char *line, char *err, size_t errlen) {
  morsim__buf e = MORSIM__BUF_INIT;
  int n = morsim__object_merge(o, line, strlen(line), &e);
  snprintf(err, errlen, "%s", e.data ? e.data : "");
  morsim__buf_free(&e);
  return n;
}

/* ------------------------------------------------------------ tests */

START_TEST(test_new_field_types_start_empty) {
  morsim__object *o = gadget_new();
  /* json.dumps({"timestamp": 0.0, "ranges": [], ...}) */
  ck_assert_str_eq(encoded(o), "{\"timestamp\": 0.0, \"ranges\": [], \"points\": [], \"near\": {}, "
                               "\"objects\": [], \"raw_only\": 0.0, \"both\": 0.0, "
                               "\"label\": \"none\", \"hint\": null}");
  gadget_free(o);
}
END_TEST

START_TEST(test_new_field_types_encode_as_json_dumps) {
  morsim__object *o = gadget_new();
  char err[512];
  ck_assert_int_eq(
      merge(o,
            "{\"ranges\": [1.0, 0.1, 1e-05, 1e16, -0.0, 123456789.125], "
            "\"points\": [[0, -1.5, 2], [1e-7, 0, 3]], "
            "\"near\": {\"robot2\": 4.5, \"Caf\\u00e9\": 0.25}, "
            "\"objects\": [{\"name\": \"BlueBox\", \"position\": [1, 2, 0.5]}], "
            "\"hint\": \"\"}",
            err, sizeof err),
      5);
  ck_assert_str_eq(err, "");
  /* what Python's json.dumps writes for the same values (the record's
   * left-out orientation and visible keep their defaults) */
  ck_assert_str_eq(encoded(o),
                   "{\"timestamp\": 0.0, \"ranges\": [1.0, 0.1, 1e-05, 1e+16, -0.0, 123456789.125], "
                   "\"points\": [[0.0, -1.5, 2.0], [1e-07, 0.0, 3.0]], "
                   "\"near\": {\"robot2\": 4.5, \"Caf\\u00e9\": 0.25}, "
                   "\"objects\": [{\"name\": \"BlueBox\", \"position\": [1.0, 2.0, 0.5], "
                   "\"orientation\": {\"x\": 0.0, \"y\": 0.0, \"z\": 0.0, \"w\": 1.0}, "
                   "\"visible\": true}], \"raw_only\": 0.0, \"both\": 0.0, \"label\": \"none\", "
                   "\"hint\": null}");
  /* a shorter list replaces a longer one */
  ck_assert_int_eq(merge(o, "{\"ranges\": [7], \"objects\": []}", err, sizeof err), 2);
  ck_assert_ptr_nonnull(strstr(encoded(o), "\"ranges\": [7.0], "));
  ck_assert_ptr_nonnull(strstr(encoded(o), "\"objects\": [], "));
  gadget_free(o);
}
END_TEST

START_TEST(test_refused_values_change_nothing_and_say_why) {
  morsim__object *o = gadget_new();
  char err[512];
  ck_assert_int_eq(merge(o, "{\"ranges\": [1, 2], \"near\": {\"a\": 1}}", err, sizeof err), 2);
  const gadget_state *s = o->state;
  static const struct {
    const char *line, *says;
  } bad[] = {
      {"{\"ranges\": 5}", "'ranges' must be a list of numbers, not int (ignored)"},
      {"{\"ranges\": [1, \"x\"]}", "'ranges' must be a list of numbers, not list (ignored)"},
      {"{\"ranges\": [1, 1e18]}", "'ranges' must be from 0 to 1e+17, not 1e+18 (ignored)"},
      {"{\"ranges\": [1, 2, 3, 4, 5, 6, 7, 8, 9]}", "'ranges' holds at most 8 elements, not 9 (ignored)"},
      {"{\"ranges\": [1, NaN]}", "'ranges' must be from 0 to 1e+17, not nan (ignored)"},
      {"{\"points\": [[1, 2]]}", "'points' must be a list of [x, y, z], not list (ignored)"},
      {"{\"points\": [1, 2, 3]}", "'points' must be a list of [x, y, z], not list (ignored)"},
      {"{\"near\": [\"a\"]}", "'near' must be a dict of names to numbers, not list (ignored)"},
      {"{\"near\": {\"a\": true, \"b\": \"far\"}}", "'near' must be a dict of names to numbers, not dict (ignored)"},
      {"{\"near\": {\"a\": 51}}", "'near' must be from 0 to 50, not 51 (ignored)"},
      {"{\"near\": {\"a\": 1, \"b\": 2, \"c\": 3, \"d\": 4}}", "'near' holds at most 3 elements, not 4 (ignored)"},
      {"{\"objects\": {\"name\": \"x\"}}", "'objects' must be a list of records, not dict (ignored)"},
      {"{\"objects\": [{\"name\": 5}]}", "'objects' must be a list of records, not list (ignored)"},
      {"{\"objects\": [{\"position\": [1, 2]}]}", "'objects' must be a list of records, not list (ignored)"},
      {"{\"objects\": [{\"name\": \"0123456789012345678901234567890123\"}]}", "'objects' must be a list of records, not list (ignored)"},
      {"{\"label\": \"too long!\"}", "'label' is at most 7 bytes long, not 9 (ignored)"},
      {"{\"label\": 3}", "'label' must be a string, not int (ignored)"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    ck_assert_int_eq(merge(o, bad[i].line, err, sizeof err), 0);
    ck_assert_msg(strcmp(err, bad[i].says) == 0, "%s: said '%s', expected '%s'", bad[i].line, err,
                  bad[i].says);
    /* the earlier values are intact */
    ck_assert_int_eq(s->ranges.n, 2);
    ck_assert_double_eq(s->ranges.v[1], 2.0);
    ck_assert_int_eq(s->near.n, 1);
    ck_assert_int_eq(s->objects.n, 0);
    ck_assert_str_eq(s->label, "none");
  }
  /* one refused key does not stop the others; messages are joined */
  ck_assert_int_eq(merge(o, "{\"label\": 3, \"ranges\": [], \"near\": 1}", err, sizeof err), 1);
  ck_assert_str_eq(err, "'label' must be a string, not int (ignored); "
                        "'near' must be a dict of names to numbers, not int (ignored)");
  ck_assert_int_eq(s->ranges.n, 0);
  gadget_free(o);
}
END_TEST

START_TEST(test_a_string_field_made_with_the_macro_takes_values) {
  /* The old macro left a string's size 0, so it refused every value. */
  morsim__object *o = gadget_new();
  char err[256];
  ck_assert_int_eq(merge(o, "{\"label\": \"1234567\"}", err, sizeof err), 1);
  ck_assert_str_eq(((gadget_state *)o->state)->label, "1234567");
  ck_assert_uint_eq(gadget_fields[7].size, 8);
  gadget_free(o);
}
END_TEST

START_TEST(test_levels_choose_the_fields) {
  morsim__object *o = gadget_new();
  char err[256];
  /* the default level is the first: raw_only and both */
  ck_assert_ptr_nonnull(strstr(encoded(o), "\"raw_only\": 0.0, \"both\": 0.0,"));
  ck_assert_ptr_null(strstr(encoded(o), "cooked_only"));
  ck_assert_int_eq(merge(o, "{\"raw_only\": 1, \"cooked_only\": 2, \"both\": 3}", err, sizeof err),
                   2);
  o->level = "cooked";
  ck_assert_ptr_nonnull(strstr(encoded(o), "\"objects\": [], \"cooked_only\": 0.0, \"both\": 3.0,"));
  ck_assert_ptr_null(strstr(encoded(o), "raw_only"));
  /* a field of another level is not merged, as MORSE does not create it */
  ck_assert_int_eq(merge(o, "{\"raw_only\": 5, \"cooked_only\": 6}", err, sizeof err), 1);
  ck_assert_double_eq(((gadget_state *)o->state)->raw_only, 1.0);
  ck_assert_double_eq(((gadget_state *)o->state)->cooked_only, 6.0);
  ck_assert(morsim__field_in_level(&gadget_fields[6], "raw"));
  ck_assert(morsim__field_in_level(&gadget_fields[6], "cooked"));
  ck_assert(!morsim__field_in_level(&gadget_fields[5], "raw"));
  ck_assert(morsim__field_in_level(&gadget_fields[0], "anything"));
  gadget_free(o);
}
END_TEST

static const cJSON *get(const cJSON *o, const char *k) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
  ck_assert_msg(v != NULL, "no key '%s'", k);
  return v;
}

static const cJSON *named(const cJSON *list, const char *name) {
  const cJSON *e;
  cJSON_ArrayForEach(e, list) if (strcmp(get(e, "name")->valuestring, name) == 0) return e;
  ck_abort_msg("no entry named %s", name);
  return NULL;
}

START_TEST(test_describe_the_new_types) {
  morsim__buf out = MORSIM__BUF_INIT;
  morsim__jw jw;
  morsim__jw_init(&jw, &out);
  ck_assert_int_eq(morsim__type_describe_json(&jw, &gadget), 0);
  cJSON *d = cJSON_Parse(out.data);
  morsim__buf_free(&out);
  ck_assert_ptr_nonnull(d);
  const cJSON *fields = get(d, "fields");
  const cJSON *ranges = named(fields, "ranges");
  ck_assert_str_eq(get(ranges, "type")->valuestring, "list");
  ck_assert_str_eq(get(ranges, "items")->valuestring, "float");
  ck_assert_int_eq(get(ranges, "max_items")->valueint, 8);
  ck_assert_int_eq(cJSON_GetArraySize(get(ranges, "default")), 0);
  ck_assert_double_eq(cJSON_GetArrayItem(get(ranges, "range"), 1)->valuedouble, 1e17);
  ck_assert_str_eq(get(named(fields, "points"), "items")->valuestring, "vec3");
  const cJSON *near = named(fields, "near");
  ck_assert_str_eq(get(near, "type")->valuestring, "dict");
  ck_assert(cJSON_IsObject(get(near, "default")));
  const cJSON *objects = named(fields, "objects");
  ck_assert_str_eq(get(objects, "items")->valuestring, "record");
  const cJSON *record = get(objects, "record");
  ck_assert_int_eq(cJSON_GetArraySize(record), 4);
  ck_assert_str_eq(get(named(record, "orientation"), "type")->valuestring, "dict");
  ck_assert(cJSON_IsTrue(get(named(record, "visible"), "default")));
  ck_assert_int_eq(get(named(record, "name"), "max_length")->valueint, 31);
  /* levels per field */
  ck_assert(cJSON_IsNull(get(ranges, "level")));
  ck_assert_int_eq(cJSON_GetArraySize(get(ranges, "levels")), 0);
  ck_assert_str_eq(get(named(fields, "raw_only"), "level")->valuestring, "raw");
  const cJSON *both = named(fields, "both");
  ck_assert_str_eq(get(both, "level")->valuestring, "raw, cooked");
  ck_assert_str_eq(cJSON_GetArrayItem(get(both, "levels"), 1)->valuestring, "cooked");
  ck_assert_str_eq(get(d, "default_level")->valuestring, "raw");
  /* a field with its own encoder describes its default with it */
  ck_assert(cJSON_IsNull(get(named(fields, "hint"), "default")));
  ck_assert_str_eq(get(named(get(d, "properties"), "Gain"), "attribute")->valuestring, "_gain");
  cJSON_Delete(d);
}
END_TEST

/* ------------------------------------------------ robots' properties */

static morsim_world *robot_world(void) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.motion"), 0);
  return w;
}

START_TEST(test_robot_properties_are_morse_robot_ones) {
  morsim_world *w = robot_world();
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "mass", "30"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  /* MORSE's Robot properties only, in its order: mass and friction are
   * the builder's and not MORSE properties */
  cJSON *p = us_req_json(w, "1", "1 robot get_properties");
  const cJSON *props = get(p, "properties");
  ck_assert_int_eq(cJSON_GetArraySize(props), 2);
  ck_assert_str_eq(props->child->string, "NoGravity");
  ck_assert_str_eq(props->child->next->string, "GroundRobot");
  const cJSON *ground = get(props, "GroundRobot");
  ck_assert(cJSON_IsTrue(cJSON_GetArrayItem(ground, 0))); /* the ATRV is a GroundRobot */
  ck_assert_str_eq(cJSON_GetArrayItem(ground, 1)->valuestring, "bool");
  ck_assert_str_eq(cJSON_GetArrayItem(ground, 3)->valuestring, "_is_ground_robot");
  ck_assert_str_eq(cJSON_GetArrayItem(get(props, "NoGravity"), 3)->valuestring, "_no_gravity");
  cJSON_Delete(p);
  US_REQ_EQ(w, "2 robot set_property [\"mass\", 5]",
            "2 FAILED \"Property mass does not exist for object robot\"\n");
  US_REQ_EQ(w, "3 robot set_property [\"GroundRobot\", \"yes\"]",
            "3 FAILED \"Property GroundRobot of robot must be a bool, not str\"\n");
  US_REQ_EQ(w, "4 robot set_property [\"GroundRobot\", false]", "4 SUCCESS\n");
  ck_assert(!morsim__object_robot_state(morsim__world_find(w, "robot"))->ground_robot);
  /* the mass the scene gave is the body's */
  ck_assert_double_eq(morsim__body_mass(morsim__world_find(w, "robot")->body), 30.0);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_robot_body_properties_keep_their_ranges) {
  morsim_world *w = robot_world();
  us_log log = {0};
  morsim_world_set_log_callback(w, us_log_fn, &log);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "mass", "1e-4"), MORSIM_ERANGE);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), "must be from 0.001 to 1e+06, not 0.0001"));
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "friction", "1001"), MORSIM_ERANGE);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "mass", "Infinity"), MORSIM_ERANGE);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "NoGravity", "[]"), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "friction", "2.5"), 0);
  ck_assert_double_eq(morsim__object_robot_state(morsim__world_find(w, "robot"))->friction, 2.5);
  morsim_world_free(w);
}
END_TEST

/* ------------------------------------------------- free game properties */

START_TEST(test_free_game_properties_round_trip) {
  morsim_world *w = robot_world();
  ck_assert_int_eq(morsim_object_set_game_property(w, "robot", "Obstacle", "true"), 0);
  ck_assert_int_eq(morsim_object_set_game_property(w, "robot", "Catch_me", "\"yes\""), 0);
  ck_assert_int_eq(
      morsim_object_set_game_property(w, "robot.motion", "Label", "{\"a\": [1, 2.5, null]}"), 0);
  /* a declared name is the declared property, checked */
  ck_assert_int_eq(morsim_object_set_game_property(w, "robot.motion", "ControlType", "5"),
                   MORSIM_EINVAL);
  ck_assert_int_eq(morsim_object_set_game_property(w, "robot", "mass", "25"), 0);
  ck_assert_int_eq(morsim_object_set_game_property(w, "robot", "Obstacle", "false"), 0);
  ck_assert_int_eq(morsim_object_set_game_property(w, "robot", "bad", "[1,"), MORSIM_EPARSE);
  ck_assert_int_eq(morsim_object_set_game_property(w, "nobody", "x", "1"), MORSIM_ENOENT);
  ck_assert_int_eq(morsim_world_start(w), 0);

  char buf[64];
  ck_assert_int_eq(morsim_object_get_game_property(w, "robot", "Obstacle", buf, sizeof buf), 5);
  ck_assert_str_eq(buf, "false");
  ck_assert_int_eq(morsim_object_get_game_property(w, "robot", "Catch_me", buf, sizeof buf), 5);
  ck_assert_str_eq(buf, "\"yes\"");
  ck_assert_int_eq(morsim_object_get_game_property(w, "robot.motion", "Label", NULL, 0), 21);
  ck_assert_int_eq(morsim_object_get_game_property(w, "robot.motion", "Label", buf, 21),
                   MORSIM_ESHORT);
  ck_assert_int_eq(morsim_object_get_game_property(w, "robot.motion", "Label", buf, sizeof buf), 21);
  ck_assert_str_eq(buf, "{\"a\": [1, 2.5, null]}");
  ck_assert_int_eq(morsim_object_get_game_property(w, "robot", "mass", buf, sizeof buf),
                   MORSIM_ENOPROP);
  ck_assert_int_eq(morsim_object_get_game_property(w, "robot", "colour", buf, sizeof buf),
                   MORSIM_ENOPROP);
  ck_assert_double_eq(morsim__object_robot_state(morsim__world_find(w, "robot"))->mass, 25.0);
  ck_assert(cJSON_IsFalse(morsim__object_game_property(morsim__world_find(w, "robot"), "Obstacle")));
  /* MORSE's get_properties lists declared properties only */
  US_REQ_EQ(w, "1 robot set_property [\"Obstacle\", true]",
            "1 FAILED \"Property Obstacle does not exist for object robot\"\n");
  cJSON *p = us_req_json(w, "2", "2 robot.motion get_properties");
  ck_assert_ptr_null(cJSON_GetObjectItemCaseSensitive(get(p, "properties"), "Label"));
  cJSON_Delete(p);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_scene_properties_are_morse_builder_properties) {
  morsim_world *w = us_world_new(1);
  const char *scene =
      "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
      "\"properties\": {\"Obstacle\": true, \"GroundRobot\": false, \"mass\": 12}, "
      "\"components\": [{\"name\": \"r.m\", \"type\": \"MotionVW\", "
      "\"properties\": {\"ControlType\": \"Position\", \"Catch_me\": 1}}]}]}";
  ck_assert_int_eq(morsim_world_load_scene(w, scene, strlen(scene)), 0);
  morsim__object *r = morsim__world_find(w, "r");
  ck_assert(cJSON_IsTrue(morsim__object_game_property(r, "Obstacle")));
  ck_assert_ptr_null(morsim__object_game_property(r, "GroundRobot"));
  ck_assert(!morsim__object_robot_state(r)->ground_robot);
  ck_assert_double_eq(morsim__object_robot_state(r)->mass, 12.0);
  ck_assert_double_eq(morsim__object_game_property(morsim__world_find(w, "r.m"), "Catch_me")
                          ->valuedouble, 1.0);
  morsim_world_free(w);
}
END_TEST

static Suite *fields_suite(void) {
  Suite *s = suite_create("fields");
  TCase *tc = tcase_create("types");
  tcase_add_test(tc, test_new_field_types_start_empty);
  tcase_add_test(tc, test_new_field_types_encode_as_json_dumps);
  tcase_add_test(tc, test_refused_values_change_nothing_and_say_why);
  tcase_add_test(tc, test_a_string_field_made_with_the_macro_takes_values);
  tcase_add_test(tc, test_levels_choose_the_fields);
  tcase_add_test(tc, test_describe_the_new_types);
  suite_add_tcase(s, tc);
  tc = tcase_create("properties");
  tcase_add_test(tc, test_robot_properties_are_morse_robot_ones);
  tcase_add_test(tc, test_robot_body_properties_keep_their_ranges);
  tcase_add_test(tc, test_free_game_properties_round_trip);
  tcase_add_test(tc, test_scene_properties_are_morse_builder_properties);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(fields_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
