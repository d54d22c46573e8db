/* Collision (reference §4.1): publishes while something touches the sensor
 * (a shape within 0.02 m of it), the names of what touches, filtered on a
 * game property; nothing while nothing touches; and, unlike MORSE, the end
 * of a contact once. The stream is watched through the world's publish
 * hook, so "nothing published" is counted, not guessed. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"
#include "world/world.h"

/* ------------------------------------------------- the publish hook */

static int npublished;
static char last_line[4096];
static void *saved_ctx;
static int (*saved_wanted)(void *, morsim__object *);
static void (*saved_publish)(void *, morsim__object *, const char *, size_t);

static int wanted(void *ctx, morsim__object *o) {
  (void)ctx;
  return strcmp(o->name, "robot.collision") == 0;
}

static void publish(void *ctx, morsim__object *o, const char *line, size_t len) {
  (void)ctx;
  (void)o;
  npublished++;
  ck_assert_uint_lt(len, sizeof last_line);
  memcpy(last_line, line, len);
  last_line[len] = '\0';
}

static void hook(morsim_world *w) {
  saved_ctx = w->io.ctx;
  saved_wanted = w->io.stream_wanted;
  saved_publish = w->io.publish;
  w->io.stream_wanted = wanted;
  w->io.publish = publish;
  npublished = 0;
  last_line[0] = '\0';
}

static void unhook_free(morsim_world *w) {
  w->io.ctx = saved_ctx;
  w->io.stream_wanted = saved_wanted;
  w->io.publish = saved_publish;
  morsim_world_free(w);
}

/* The last published line, parsed; the caller deletes it. */
static cJSON *last_record(void) {
  cJSON *j = cJSON_Parse(last_line);
  ck_assert_msg(j != NULL, "published line is not JSON: %s", last_line);
  return j;
}

/* An ATRV `robot` at the origin (at rest, z = 0.10) with a Collision
 * `robot.collision` 0.60 m ahead and 0.2 m up (its front face is at
 * x = 0.57), streamed, services on; `objects` is a JSON array of passive
 * objects, `filter` the only_objects_with_property (NULL: none). Started
 * and hooked. */
static morsim_world *collision_world(const char *objects, const char *filter) {
  char text[4096];
  char props[256] = "{}";
  if (filter) snprintf(props, sizeof props, "{\"only_objects_with_property\": \"%s\"}", filter);
  snprintf(text, sizeof text,
           "{\"morsim_scene\": 1, \"environment\": {\"relative_time\": true},"
           " \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\","
           " \"pose\": [0, 0, 0.1, 0, 0, 0], \"components\": ["
           "  {\"name\": \"robot.collision\", \"type\": \"Collision\","
           "   \"pose\": [0.6, 0, 0.2, 0, 0, 0], \"properties\": %s,"
           "   \"stream\": {\"port\": 0}, \"services\": true}]}],"
           " \"objects\": %s}",
           props, objects);
  morsim_world *w = us_world_new(1);
  ck_assert_msg(morsim_world_load_scene(w, text, strlen(text)) == 0, "%s: %s", text,
                morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  hook(w);
  return w;
}

/* A static 1 m cube named `name` whose -x face is at x = face (the sensor
 * sits at x = 0.60, z = 0.30), with free properties `props`. */
static void cube(char *out, size_t size, const char *name, double face, const char *props) {
  snprintf(out, size,
           "{\"name\": \"%s\", \"shape\": \"box\", \"size\": [1, 1, 1],"
           " \"translate\": [%.17g, 0, 0.5], \"properties\": %s}",
           name, face + 0.5, props);
}

static void move_robot(morsim_world *w, double x) {
  char req[256];
  snprintf(req, sizeof req, "m simulation set_object_position [\"robot\", [%.17g, 0, 0.1]]", x);
  US_REQ_EQ(w, req, "m SUCCESS\n");
}

START_TEST(test_record_layout_and_defaults) {
  morsim_world *w = collision_world("[]", NULL);
  cJSON *d = us_req_json(w, "1", "1 robot.collision get_local_data");
  us_keys_exactly(d, "timestamp,collision,objects");
  ck_assert(cJSON_IsFalse(cJSON_GetObjectItem(d, "collision")));
  ck_assert_str_eq(cJSON_GetObjectItem(d, "objects")->valuestring, "");
  cJSON_Delete(d);
  cJSON *p = us_req_json(w, "2", "2 robot.collision get_properties");
  const cJSON *prop = cJSON_GetObjectItem(cJSON_GetObjectItem(p, "properties"),
                                          "only_objects_with_property");
  ck_assert_ptr_nonnull(prop);
  ck_assert_str_eq(cJSON_GetArrayItem(prop, 0)->valuestring, "");
  ck_assert_str_eq(cJSON_GetArrayItem(prop, 1)->valuestring, "string");
  ck_assert_str_eq(cJSON_GetArrayItem(prop, 3)->valuestring, "_collision_property");
  cJSON_Delete(p);
  unhook_free(w);
}
END_TEST

START_TEST(test_nothing_published_without_contact) {
  char box[256], objs[512];
  cube(box, sizeof box, "wall", 3.0, "{\"obstacle\": 1}");
  snprintf(objs, sizeof objs, "[%s]", box);
  morsim_world *w = collision_world(objs, NULL);
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  ck_assert_int_eq(npublished, 0);
  /* and get_local_data still holds the defaults, with no new timestamp */
  cJSON *d = us_req_json(w, "1", "1 robot.collision get_local_data");
  ck_assert_double_eq(us_num(d, "timestamp"), 0.0);
  ck_assert(cJSON_IsFalse(cJSON_GetObjectItem(d, "collision")));
  cJSON_Delete(d);
  unhook_free(w);
}
END_TEST

START_TEST(test_contact_then_its_end_once) {
  char box[256], objs[512];
  /* the face 0.01 m ahead of the sensor: within its 0.02 m */
  cube(box, sizeof box, "wall", 0.61, "{\"obstacle\": 1}");
  snprintf(objs, sizeof objs, "[%s]", box);
  morsim_world *w = collision_world(objs, "obstacle");
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  ck_assert_int_eq(npublished, 10); /* every tick while touching (60 Hz) */
  cJSON *r = last_record();
  ck_assert(cJSON_IsTrue(cJSON_GetObjectItem(r, "collision")));
  ck_assert_str_eq(cJSON_GetObjectItem(r, "objects")->valuestring, "wall");
  ck_assert_double_eq_tol(us_num(r, "timestamp"), 10.0 / 60, 1e-9);
  cJSON_Delete(r);
  /* backed off 1 m: the end of the contact once, then nothing */
  move_robot(w, -1.0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_int_eq(npublished, 11);
  r = last_record();
  ck_assert(cJSON_IsFalse(cJSON_GetObjectItem(r, "collision")));
  ck_assert_str_eq(cJSON_GetObjectItem(r, "objects")->valuestring, "");
  cJSON_Delete(r);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_int_eq(npublished, 11);
  /* get_local_data shows the end too, stamped when it was published */
  cJSON *d = us_req_json(w, "1", "1 robot.collision get_local_data");
  ck_assert(cJSON_IsFalse(cJSON_GetObjectItem(d, "collision")));
  ck_assert_double_eq_tol(us_num(d, "timestamp"), 11.0 / 60, 1e-9);
  cJSON_Delete(d);
  /* and a new contact is reported again */
  move_robot(w, 0.0);
  ck_assert_int_eq(morsim_world_step(w, 2), 0);
  ck_assert_int_eq(npublished, 13);
  unhook_free(w);
}
END_TEST

START_TEST(test_property_filter) {
  char a[256], b[256], objs[600];
  /* touching, but without the property */
  cube(a, sizeof a, "plain", 0.61, "{\"Label\": \"x\"}");
  snprintf(objs, sizeof objs, "[%s]", a);
  morsim_world *w = collision_world(objs, "obstacle");
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  ck_assert_int_eq(npublished, 0);
  unhook_free(w);
  /* no filter: every object counts */
  w = collision_world(objs, NULL);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_int_eq(npublished, 1);
  cJSON *r = last_record();
  ck_assert_str_eq(cJSON_GetObjectItem(r, "objects")->valuestring, "plain");
  cJSON_Delete(r);
  unhook_free(w);
  /* two touching, one matching: only it is named; a property of any
   * value matches (false too, as BGE's filter asks for the property) */
  cube(a, sizeof a, "plain", 0.61, "{}");
  /* a thin post 0.015 m from the sensor, clear of the robot's body */
  snprintf(b, sizeof b,
           "{\"name\": \"post\", \"shape\": \"cylinder\", \"radius\": 0.01, \"length\": 1,"
           " \"translate\": [0.6, 0.025, 0.5], \"properties\": {\"obstacle\": false}}");
  snprintf(objs, sizeof objs, "[%s, %s]", a, b);
  w = collision_world(objs, "obstacle");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_int_eq(npublished, 1);
  r = last_record();
  ck_assert_str_eq(cJSON_GetObjectItem(r, "objects")->valuestring, "post");
  cJSON_Delete(r);
  unhook_free(w);
  /* both listed, comma-separated, nearest first, without a filter */
  w = collision_world(objs, NULL);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  r = last_record();
  ck_assert_str_eq(cJSON_GetObjectItem(r, "objects")->valuestring, "plain,post");
  cJSON_Delete(r);
  unhook_free(w);
}
END_TEST

START_TEST(test_reach_is_two_centimetres) {
  char box[256], objs[512];
  cube(box, sizeof box, "wall", 0.625, "{}"); /* 0.025 m ahead: out of reach */
  snprintf(objs, sizeof objs, "[%s]", box);
  morsim_world *w = collision_world(objs, NULL);
  ck_assert_int_eq(morsim_world_step(w, 5), 0);
  ck_assert_int_eq(npublished, 0);
  unhook_free(w);
  cube(box, sizeof box, "wall", 0.615, "{}"); /* 0.015 m: touching */
  snprintf(objs, sizeof objs, "[%s]", box);
  w = collision_world(objs, NULL);
  ck_assert_int_eq(morsim_world_step(w, 5), 0);
  ck_assert_int_eq(npublished, 5);
  unhook_free(w);
}
END_TEST

START_TEST(test_own_robot_and_other_robots) {
  /* a sensor inside its own robot's box reports nothing; another robot
   * touching it is reported by name, and filtered by its game property */
  const char *text =
      "{\"morsim_scene\": 1, \"environment\": {\"relative_time\": true},"
      " \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", \"pose\": [0, 0, 0.1, 0, 0, 0],"
      "  \"components\": [{\"name\": \"robot.collision\", \"type\": \"Collision\","
      "   \"pose\": [0.6, 0, 0.2, 0, 0, 0], \"properties\": {\"only_objects_with_property\":"
      "   \"obstacle\"}, \"stream\": {\"port\": 0}},"
      "   {\"name\": \"robot.inside\", \"type\": \"Collision\", \"pose\": [0, 0, 0.2, 0, 0, 0],"
      "    \"services\": true}]},"
      "  {\"name\": \"dala\", \"type\": \"ATRV\", \"pose\": [1.18, 0, 0.1, 0, 0, 0],"
      "   \"properties\": {\"obstacle\": 1}}]}";
  morsim_world *w = us_world_new(1);
  ck_assert_msg(morsim_world_load_scene(w, text, strlen(text)) == 0, "%s", morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  hook(w);
  ck_assert_int_eq(morsim_world_step(w, 3), 0);
  ck_assert_int_eq(npublished, 3);
  cJSON *r = last_record();
  ck_assert_str_eq(cJSON_GetObjectItem(r, "objects")->valuestring, "dala");
  cJSON_Delete(r);
  cJSON *d = us_req_json(w, "1", "1 robot.inside get_local_data");
  ck_assert(cJSON_IsFalse(cJSON_GetObjectItem(d, "collision")));
  ck_assert_double_eq(us_num(d, "timestamp"), 0.0); /* never ran a record */
  cJSON_Delete(d);
  unhook_free(w);
}
END_TEST

static Suite *collision_suite(void) {
  Suite *s = suite_create("type_collision");
  TCase *tc = tcase_create("collision");
  tcase_add_test(tc, test_record_layout_and_defaults);
  tcase_add_test(tc, test_nothing_published_without_contact);
  tcase_add_test(tc, test_contact_then_its_end_once);
  tcase_add_test(tc, test_property_filter);
  tcase_add_test(tc, test_reach_is_two_centimetres);
  tcase_add_test(tc, test_own_robot_and_other_robots);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(collision_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
