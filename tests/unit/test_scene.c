/* Unit tests for morsim_world_load_scene (lib/api/scene.c, the format of
 * doc/scene-format.md). */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "unit_support.h"
#include "world/world.h"

static morsim_world *w;

static void setup(void) { w = us_world_new(1); }

static void teardown(void) {
  morsim_world_free(w);
  w = NULL;
}

static int load(const char *json) { return morsim_world_load_scene(w, json, strlen(json)); }

/* Loading fails with `code` and the message mentions every needle. */
static void load_fails(const char *json, int code, const char *needle1, const char *needle2) {
  int rc = load(json);
  ck_assert_msg(rc == code, "load = %d (%s), expected %s for:\n%s", rc, morsim_err_name(rc),
                morsim_err_name(code), json);
  const char *m = morsim_world_errmsg(w);
  ck_assert_msg(m && *m, "no error message for:\n%s", json);
  if (needle1) ck_assert_msg(strstr(m, needle1) != NULL, "message '%s' lacks '%s'", m, needle1);
  if (needle2) ck_assert_msg(strstr(m, needle2) != NULL, "message '%s' lacks '%s'", m, needle2);
}

/* The example of doc/scene-format.md, with ports away from the defaults. */
static const char VALID[] =
    "{\n"
    "  \"morsim_scene\": 1,\n"
    "  \"environment\": {\n"
    "    \"name\": \"empty\",\n"
    "    \"time_strategy\": \"fast\",\n"
    "    \"tick_rate\": 50,\n"
    "    \"time_scale\": 2.0,\n"
    "    \"relative_time\": true,\n"
    "    \"gravity\": 9.5,\n"
    "    \"time_sync\": false,\n"
    "    \"sync_port\": 47391,\n"
    "    \"properties\": {\"longitude\": 43.6, \"latitude\": 1.43, \"altitude\": 135.0}\n"
    "  },\n"
    "  \"robots\": [\n"
    "    {\n"
    "      \"name\": \"robot\",\n"
    "      \"type\": \"ATRV\",\n"
    "      \"translate\": [1.0, 2.0, 0.0],\n"
    "      \"rotate\": [0.0, 0.0, 0.5],\n"
    "      \"properties\": {\"mass\": 25.0},\n"
    "      \"services\": true,\n"
    "      \"components\": [\n"
    "        {\"name\": \"robot.pose\", \"type\": \"Pose\",\n"
    "         \"pose\": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],\n"
    "         \"frequency\": 20, \"level\": null,\n"
    "         \"properties\": {},\n"
    "         \"stream\": {\"port\": 47392},\n"
    "         \"services\": true},\n"
    "        {\"name\": \"robot.motion\", \"type\": \"MotionVW\",\n"
    "         \"properties\": {\"ControlType\": \"Position\"},\n"
    "         \"stream\": null, \"services\": false}\n"
    "      ]\n"
    "    },\n"
    "    {\"name\": \"second\", \"type\": \"ATRV\"}\n"
    "  ]\n"
    "}\n";

START_TEST(test_valid_scene) {
  ck_assert_int_eq(load(VALID), 0);
  /* environment */
  ck_assert_str_eq(w->environment, "empty");
  ck_assert_int_eq(w->time_strategy, MORSIM_TIME_FAST);
  ck_assert_double_eq(w->tick_rate, 50);
  ck_assert_double_eq(w->time_scale, 2.0);
  ck_assert_int_eq(w->relative_time, 1);
  ck_assert_double_eq(w->gravity, 9.5);
  ck_assert_int_eq(w->time_sync, 0);
  ck_assert_int_eq(w->sync_port_cfg, 47391);
  /* objects, in order */
  ck_assert_int_eq(w->nobjects, 4);
  ck_assert_str_eq(w->objects[0]->name, "robot");
  ck_assert_str_eq(w->objects[1]->name, "robot.pose");
  ck_assert_str_eq(w->objects[2]->name, "robot.motion");
  ck_assert_str_eq(w->objects[3]->name, "second");
  ck_assert_double_eq(morsim__object_robot_state(w->objects[0])->mass, 25.0);
  ck_assert_int_eq(w->objects[0]->services, 1);
  ck_assert_int_eq(w->objects[1]->services, 1);
  ck_assert_int_eq(w->objects[1]->stream, 1);
  ck_assert_int_eq(morsim__object_stream_port_hint(w->objects[1]), 47392);
  ck_assert_double_eq(w->objects[1]->frequency, 20);
  ck_assert_int_eq(w->objects[2]->services, 0);
  ck_assert_int_eq(w->objects[2]->stream, 0);
  ck_assert_int_eq(w->objects[3]->services, 0);
  /* translate/rotate add to the rest pose */
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  ck_assert_double_eq_tol(p.x, 1.0, 1e-12);
  ck_assert_double_eq_tol(p.y, 2.0, 1e-12);
  ck_assert_double_eq_tol(p.z, 0.10, 1e-12);
  ck_assert_double_eq_tol(p.yaw, 0.5, 1e-12);
  ck_assert_int_eq(morsim_object_get_pose(w, "second", &p), 0);
  ck_assert_double_eq_tol(p.z, 0.10, 1e-12);

  /* and it runs: the services answer */
  ck_assert_int_eq(morsim_world_start(w), 0);
  const char *a = us_req(w, "1 robot.motion get_properties");
  ck_assert_msg(strstr(a, "has not been registered") != NULL, "%s", a); /* services false */
  cJSON *c = us_req_json(w, "2", "2 robot get_configurations");
  cJSON_Delete(c);
  US_REQ_EQ(w, "3 time mode", "3 SUCCESS \"Fixed Simulation Step\"\n");
  int port = morsim_world_stream_port(w, "robot.pose");
  ck_assert_int_ge(port, 47392);
  ck_assert_int_eq(morsim_world_step(w, 50), 0);
  ck_assert_double_eq_tol(morsim_world_time(w), 1.0, 1e-12);
}
END_TEST

START_TEST(test_minimal_scene) {
  ck_assert_int_eq(load("{\"morsim_scene\": 1}"), 0);
  ck_assert_int_eq(w->nobjects, 0);
  ck_assert_double_eq(w->tick_rate, 60);
  ck_assert_int_eq(load("{\"morsim_scene\": 1, \"robots\": [], \"environment\": null}"), 0);
  ck_assert_int_eq(load("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\"}]}"),
                   0);
  ck_assert_int_eq(w->nobjects, 1);
}
END_TEST

START_TEST(test_unknown_keys_named) {
  load_fails("{\"morsim_scene\": 1, \"robotz\": []}", MORSIM_EPARSE, "robotz", NULL);
  load_fails("{\"morsim_scene\": 1, \"environment\": {\"tickrate\": 60}}", MORSIM_EPARSE,
             "tickrate", NULL);
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
             "\"colour\": \"red\"}]}",
             MORSIM_EPARSE, "colour", NULL);
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r2\", \"type\": \"ATRV\", "
             "\"components\": [{\"name\": \"r2.p\", \"type\": \"Pose\", \"freq\": 5}]}]}",
             MORSIM_EPARSE, "freq", NULL);
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r3\", \"type\": \"ATRV\", "
             "\"components\": [{\"name\": \"r3.p\", \"type\": \"Pose\", "
             "\"stream\": {\"port\": 0, \"host\": \"x\"}}]}]}",
             MORSIM_EPARSE, "host", NULL);
}
END_TEST

START_TEST(test_wrong_types) {
  static const struct {
    const char *json, *key;
  } cases[] = {
      {"{\"morsim_scene\": 1, \"robots\": {}}", "robots"},
      {"{\"morsim_scene\": 1, \"environment\": []}", "environment"},
      {"{\"morsim_scene\": 1, \"environment\": {\"tick_rate\": \"fast\"}}", "tick_rate"},
      {"{\"morsim_scene\": 1, \"environment\": {\"relative_time\": 1}}", "relative_time"},
      {"{\"morsim_scene\": 1, \"environment\": {\"name\": 5}}", "name"},
      {"{\"morsim_scene\": 1, \"environment\": {\"time_strategy\": \"slow\"}}", "slow"},
      {"{\"morsim_scene\": 1, \"environment\": {\"sync_port\": 6000.5}}", "sync_port"},
      {"{\"morsim_scene\": 1, \"environment\": {\"properties\": 3}}", "properties"},
      {"{\"morsim_scene\": 1, \"robots\": [5]}", "robot"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": 5, \"type\": \"ATRV\"}]}", "name"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"type\": \"ATRV\"}]}", "name"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
       "\"translate\": \"x\"}]}",
       "translate"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
       "\"translate\": [1, 2]}]}",
       "translate"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
       "\"rotate\": [1, \"2\", 3]}]}",
       "rotate"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
       "\"services\": \"yes\"}]}",
       "services"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
       "\"components\": 5}]}",
       "components"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
       "\"properties\": []}]}",
       "properties"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
       "\"components\": [{\"name\": \"r.p\", \"type\": \"Pose\", \"frequency\": \"x\"}]}]}",
       "frequency"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
       "\"components\": [{\"name\": \"r.p\", \"type\": \"Pose\", \"stream\": 5}]}]}",
       "stream"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
       "\"components\": [{\"name\": \"r.p\", \"type\": \"Pose\", \"stream\": {\"port\": 1.5}}]}]}",
       "port"},
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
       "\"components\": [{\"name\": \"r.p\", \"type\": \"Pose\", \"pose\": [0, 0, 0]}]}]}",
       "pose"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    /* a fresh world each time: nothing of an earlier case interferes */
    morsim_world_free(w);
    w = us_world_new(1);
    int rc = load(cases[i].json);
    ck_assert_msg(rc < 0, "accepted:\n%s", cases[i].json);
    const char *m = morsim_world_errmsg(w);
    ck_assert_msg(strstr(m, cases[i].key) != NULL, "message '%s' does not name '%s' for\n%s", m,
                  cases[i].key, cases[i].json);
  }
}
END_TEST

START_TEST(test_pose_and_translate_together) {
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
             "\"pose\": [0, 0, 0, 0, 0, 0], \"translate\": [1, 0, 0]}]}",
             MORSIM_EPARSE, "pose", NULL);
  morsim_world_free(w);
  w = us_world_new(1);
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
             "\"components\": [{\"name\": \"r.p\", \"type\": \"Pose\", "
             "\"pose\": [0, 0, 0, 0, 0, 0], \"rotate\": [0, 0, 1]}]}]}",
             MORSIM_EPARSE, "pose", NULL);
}
END_TEST

START_TEST(test_unknown_types) {
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"Segway\"}]}",
             MORSIM_ETYPE, "Segway", NULL);
  morsim_world_free(w);
  w = us_world_new(1);
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
             "\"components\": [{\"name\": \"r.x\", \"type\": \"Laser\"}]}]}",
             MORSIM_ETYPE, "Laser", NULL);
}
END_TEST

START_TEST(test_bad_version) {
  load_fails("{\"morsim_scene\": 2}", MORSIM_EPARSE, "morsim_scene", NULL);
  load_fails("{\"morsim_scene\": \"1\"}", MORSIM_EPARSE, "morsim_scene", NULL);
  load_fails("{\"morsim_scene\": 1.5}", MORSIM_EPARSE, "morsim_scene", NULL);
  load_fails("{\"robots\": []}", MORSIM_EPARSE, "morsim_scene", NULL);
  load_fails("{}", MORSIM_EPARSE, "morsim_scene", NULL);
}
END_TEST

START_TEST(test_not_a_scene) {
  load_fails("[]", MORSIM_EPARSE, "object", NULL);
  load_fails("not json", MORSIM_EPARSE, "JSON", NULL);
  load_fails("{\"morsim_scene\": 1", MORSIM_EPARSE, "JSON", NULL);
  load_fails("", MORSIM_EPARSE, NULL, NULL);
  ck_assert_int_eq(morsim_world_load_scene(w, NULL, 0), MORSIM_EINVAL);
  /* the length bounds the text: what follows is not read */
  const char *t = "{\"morsim_scene\": 1}XXXX";
  ck_assert_int_eq(morsim_world_load_scene(w, t, 19), 0);
}
END_TEST

START_TEST(test_trailing_garbage_refused) {
  /* one JSON document: text after it is an error, not silently dropped */
  load_fails("{\"morsim_scene\": 1} {\"robots\": 5}", MORSIM_EPARSE, NULL, NULL);
  ck_assert_int_eq(w->nobjects, 0);
}
END_TEST

START_TEST(test_world_errors_propagate) {
  /* errors of the underlying calls come back with their code and text */
  load_fails("{\"morsim_scene\": 1, \"environment\": {\"tick_rate\": 0}}", MORSIM_ERANGE, NULL,
             NULL);
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"a.b\", \"type\": \"ATRV\"}]}",
             MORSIM_ENAME, "a.b", NULL);
  /* a declared property is checked (a name it does not declare is a free
   * game property: test_fields.c) */
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
             "\"properties\": {\"mass\": \"heavy\"}}]}",
             MORSIM_EINVAL, "mass", NULL);
  morsim_world_free(w);
  w = us_world_new(1);
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
             "\"components\": [{\"name\": \"other.p\", \"type\": \"Pose\"}]}]}",
             MORSIM_ENOENT, "other", NULL);
  morsim_world_free(w);
  w = us_world_new(1);
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\"}, "
             "{\"name\": \"r\", \"type\": \"ATRV\"}]}",
             MORSIM_EEXIST, "r", NULL);
}
END_TEST

START_TEST(test_failed_load_keeps_nothing) {
  /* header: on error nothing is kept half-built if the world had no robots
   * before. The first robot is fine, the second has a typo. */
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r1\", \"type\": \"ATRV\", "
             "\"components\": [{\"name\": \"r1.p\", \"type\": \"Pose\"}]}, "
             "{\"name\": \"r2\", \"type\": \"ATRV\", \"colour\": 1}]}",
             MORSIM_EPARSE, "colour", NULL);
  ck_assert_msg(w->nobjects == 0, "%d objects kept after a failed load", w->nobjects);
  /* so the corrected scene loads on the same world */
  ck_assert_int_eq(load("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r1\", \"type\": \"ATRV\"}, "
                        "{\"name\": \"r2\", \"type\": \"ATRV\"}]}"),
                   0);
}
END_TEST

/* MORSE's CameraFP: the builder's defaults, or what environment.camera
 * sets; a failed load keeps the camera of before. */
START_TEST(test_environment_camera) {
  ck_assert_double_eq(w->camera.p[0], 5.0);
  ck_assert_double_eq(w->camera.p[1], -5.0);
  ck_assert_double_eq(w->camera.far, 100.0);
  ck_assert_double_eq(w->camera.lens, 20.0);
  double R[9];
  morsim__camera_euler_to_R((const double[3]){0.7854, 0.0, 0.7854}, R);
  ck_assert_mem_eq(w->camera.R, R, sizeof R);
  load_fails("{\"morsim_scene\": 1, \"environment\": {\"camera\": {\"location\": [1, 2]}}}",
             MORSIM_EPARSE, "environment.camera", "'location' has the wrong shape");
  load_fails("{\"morsim_scene\": 1, \"environment\": {\"camera\": {\"clip_start\": 0}}}",
             MORSIM_EPARSE, "'clip_start' must be positive", NULL);
  load_fails("{\"morsim_scene\": 1, \"environment\": {\"camera\": {\"clip_end\": 0.05}}}",
             MORSIM_EPARSE, "'clip_end' must be greater than clip_start", NULL);
  load_fails("{\"morsim_scene\": 1, \"environment\": {\"camera\": {\"lens\": 50}}}",
             MORSIM_EPARSE, "unknown key 'lens'", NULL);
  /* a good camera, then a failing robot: nothing of the scene is kept */
  load_fails("{\"morsim_scene\": 1, \"environment\": {\"camera\": {\"location\": [1, 2, 3]}}, "
             "\"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", \"colour\": 1}]}",
             MORSIM_EPARSE, "colour", NULL);
  ck_assert_double_eq(w->camera.p[0], 5.0);
  ck_assert_int_eq(load("{\"morsim_scene\": 1, \"environment\": {\"camera\": {"
                        "\"location\": [1, 2, 3], \"rotation\": [0, 0, 1.5], \"clip_start\": 0.5, "
                        "\"clip_end\": 250, \"focal_length\": 35}}}"),
                   0);
  ck_assert_double_eq(w->camera.p[2], 3.0);
  ck_assert_double_eq(w->camera.start_p[2], 3.0);
  morsim__camera_euler_to_R((const double[3]){0.0, 0.0, 1.5}, R);
  ck_assert_mem_eq(w->camera.R, R, sizeof R);
  ck_assert_mem_eq(w->camera.start_R, R, sizeof R);
  ck_assert_double_eq(w->camera.near, 0.5);
  ck_assert_double_eq(w->camera.far, 250.0);
  ck_assert_double_eq(w->camera.lens, 35.0);
  double m[16];
  morsim__camera_projection(&w->camera, m);
  ck_assert_double_eq_tol(m[0], 35.0 / 16.0, 1e-12);            /* 2 lens / sensor width */
  ck_assert_double_eq_tol(m[5], 35.0 / 16.0 * 4.0 / 3.0, 1e-12); /* times the 4:3 aspect */
  ck_assert_double_eq(m[14], -1.0);
}
END_TEST

START_TEST(test_after_start_refused) {
  ck_assert_int_eq(morsim_world_start(w), 0);
  load_fails("{\"morsim_scene\": 1}", MORSIM_ESTATE, NULL, NULL);
}
END_TEST

START_TEST(test_nan_is_a_non_finite_number) {
  /* json.loads reads NaN; the scene then refuses it as it refuses Infinity,
   * naming the key (it was a bogus "Extra data" before) */
  load_fails("{\"morsim_scene\": 1, \"environment\": {\"gravity\": NaN}}", MORSIM_EPARSE,
             "'gravity' must be a finite number", NULL);
  load_fails("{\"morsim_scene\": 1, \"environment\": {\"gravity\": Infinity}}", MORSIM_EPARSE,
             "'gravity' must be a finite number", NULL);
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
             "\"pose\": [0, 0, NaN, 0, 0, 0]}]}",
             MORSIM_EPARSE, "'pose' must hold finite numbers", NULL);
  ck_assert_int_eq(w->nobjects, 0);
}
END_TEST

START_TEST(test_repeated_keys_last_wins) {
  /* as json.loads: a repeated key takes its last value, at every level */
  ck_assert_int_eq(load("{\"morsim_scene\": 1, \"environment\": {\"tick_rate\": 30, "
                        "\"tick_rate\": 120},"
                        " \"robots\": [{\"name\": \"first\", \"type\": \"ATRV\"}],"
                        " \"robots\": [{\"name\": \"a\", \"name\": \"b\", \"type\": \"ATRV\"}]}"),
                   0);
  ck_assert_double_eq(w->tick_rate, 120);
  ck_assert_int_eq(w->nobjects, 1);
  ck_assert_ptr_nonnull(morsim__world_find(w, "b"));
  /* a bad first value does not matter once a later one replaces it */
  morsim_world_free(w);
  w = us_world_new(1);
  ck_assert_int_eq(load("{\"morsim_scene\": 1, \"environment\": {\"gravity\": \"x\", "
                        "\"gravity\": 3.5}}"),
                   0);
  ck_assert_double_eq(w->gravity, 3.5);
}
END_TEST

START_TEST(test_twenty_thousand_robots) {
  /* Loading is linear in the scene (names are hashed), and the answers
   * that list the scene are right at that size. */
  enum { N = 20000, SIDE = 142 };
  morsim__buf scene = MORSIM__BUF_INIT;
  morsim__buf_puts(&scene, "{\"morsim_scene\": 1, \"robots\": [");
  for (int i = 0; i < N; i++)
    morsim__buf_printf(&scene,
                       "%s{\"name\": \"r%d\", \"type\": \"ATRV\", \"pose\": [%d, %d, 0.1, 0, 0, 0], "
                       "\"components\": [{\"name\": \"r%d.motion\", \"type\": \"MotionVW\", "
                       "\"services\": true}, {\"name\": \"r%d.pose\", \"type\": \"Pose\"}]}",
                       i ? ", " : "", i, 2 * (i % SIDE), 2 * (i / SIDE), i, i);
  morsim__buf_puts(&scene, "]}");
  ck_assert_int_eq(morsim_world_load_scene(w, scene.data, scene.len), 0);
  morsim__buf_free(&scene);
  ck_assert_int_eq(w->nobjects, 3 * N);
  /* every name is a short lookup, not a scan */
  long probes = 0;
  for (int i = 0; i < w->nobjects; i++) {
    const char *name = w->objects[i]->name;
    ck_assert_ptr_eq(morsim__world_find(w, name), w->objects[i]);
    int p = morsim__world_probes(w, name, strlen(name));
    ck_assert_int_le(p, 40);
    probes += p;
  }
  ck_assert_msg(probes < 2L * w->nobjects, "%ld probes for %d names", probes, w->nobjects);
  ck_assert_int_eq(morsim_world_start(w), 0);

  /* the last robot answers like the first */
  static char answer[256];
  const char *last = "1 r19999.motion set_speed [1.0, 0.0]";
  ck_assert_int_gt(morsim_world_request(w, last, strlen(last), answer, sizeof answer), 0);
  ck_assert_str_eq(answer, "1 SUCCESS\n");

  size_t cap = 64u << 20;
  char *big = malloc(cap);
  ck_assert_ptr_nonnull(big);
  const char *req = "s simulation get_scene_objects";
  int n = morsim_world_request(w, req, strlen(req), big, cap);
  ck_assert_int_gt(n, 0);
  cJSON *objs = us_payload(big, "s");
  ck_assert_int_eq(cJSON_GetArraySize(objs), N);
  int i = 0;
  for (const cJSON *r = objs->child; r; r = r->next, i++) {
    char name[32], motion[40], pose[40];
    snprintf(name, sizeof name, "r%d", i);
    snprintf(motion, sizeof motion, "r%d.motion", i);
    snprintf(pose, sizeof pose, "r%d.pose", i);
    ck_assert_str_eq(r->string, name);
    /* [{children}, [x, y, z], [qx, qy, qz, qw]] */
    ck_assert_int_eq(cJSON_GetArraySize(r), 3);
    const cJSON *kids = cJSON_GetArrayItem(r, 0), *pos = cJSON_GetArrayItem(r, 1);
    ck_assert_int_eq(cJSON_GetArraySize(kids), 2);
    ck_assert_str_eq(kids->child->string, motion);
    ck_assert_str_eq(kids->child->next->string, pose);
    ck_assert_double_eq_tol(cJSON_GetArrayItem(pos, 0)->valuedouble, 2 * (i % SIDE), 1e-9);
    ck_assert_double_eq_tol(cJSON_GetArrayItem(pos, 1)->valuedouble, 2 * (i / SIDE), 1e-9);
  }
  ck_assert_int_eq(i, N);
  cJSON_Delete(objs);

  req = "d simulation details";
  n = morsim_world_request(w, req, strlen(req), big, cap);
  ck_assert_int_gt(n, 0);
  cJSON *d = us_payload(big, "d");
  const cJSON *robots = cJSON_GetObjectItemCaseSensitive(d, "robots");
  ck_assert_int_eq(cJSON_GetArraySize(robots), N);
  const cJSON *r_last = cJSON_GetArrayItem(robots, N - 1);
  ck_assert_str_eq(cJSON_GetObjectItemCaseSensitive(r_last, "name")->valuestring, "r19999");
  const cJSON *comps = cJSON_GetObjectItemCaseSensitive(r_last, "components");
  ck_assert_int_eq(cJSON_GetArraySize(comps), 2);
  ck_assert_ptr_nonnull(cJSON_GetObjectItemCaseSensitive(comps, "r19999.motion"));
  ck_assert_ptr_nonnull(cJSON_GetObjectItemCaseSensitive(comps, "r19999.pose"));
  cJSON_Delete(d);
  free(big);
}
END_TEST

START_TEST(test_components_added_later_are_listed_with_their_robot) {
  /* A robot's components need not follow it: the listings group them by
   * robot, in the order they were added. */
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "a"), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "b"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "b.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "a.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "b.motion"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  cJSON *objs = us_req_json(w, "s", "s simulation get_scene_objects");
  const cJSON *a = cJSON_GetObjectItemCaseSensitive(objs, "a");
  const cJSON *b = cJSON_GetObjectItemCaseSensitive(objs, "b");
  ck_assert_ptr_nonnull(a);
  ck_assert_ptr_nonnull(b);
  const cJSON *ak = cJSON_GetArrayItem(a, 0), *bk = cJSON_GetArrayItem(b, 0);
  ck_assert_int_eq(cJSON_GetArraySize(ak), 1);
  ck_assert_str_eq(ak->child->string, "a.pose");
  ck_assert_int_eq(cJSON_GetArraySize(bk), 2);
  ck_assert_str_eq(bk->child->string, "b.pose");
  ck_assert_str_eq(bk->child->next->string, "b.motion");
  /* a component has no children of its own */
  ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetArrayItem(bk->child, 0)), 0);
  cJSON_Delete(objs);
  cJSON *d = us_req_json(w, "d", "d simulation details");
  const cJSON *robots = cJSON_GetObjectItemCaseSensitive(d, "robots");
  const cJSON *bc = cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(robots, 1), "components");
  ck_assert_int_eq(cJSON_GetArraySize(bc), 2);
  ck_assert_str_eq(bc->child->string, "b.pose");
  ck_assert_str_eq(bc->child->next->string, "b.motion");
  cJSON_Delete(d);
}
END_TEST

static Suite *scene_suite(void) {
  Suite *s = suite_create("scene");
  TCase *tc = tcase_create("load");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, test_valid_scene);
  tcase_add_test(tc, test_minimal_scene);
  tcase_add_test(tc, test_unknown_keys_named);
  tcase_add_test(tc, test_wrong_types);
  tcase_add_test(tc, test_pose_and_translate_together);
  tcase_add_test(tc, test_unknown_types);
  tcase_add_test(tc, test_bad_version);
  tcase_add_test(tc, test_not_a_scene);
  tcase_add_test(tc, test_trailing_garbage_refused);
  tcase_add_test(tc, test_world_errors_propagate);
  tcase_add_test(tc, test_failed_load_keeps_nothing);
  tcase_add_test(tc, test_after_start_refused);
  tcase_add_test(tc, test_nan_is_a_non_finite_number);
  tcase_add_test(tc, test_repeated_keys_last_wins);
  tcase_add_test(tc, test_components_added_later_are_listed_with_their_robot);
  tcase_add_test(tc, test_environment_camera);
  suite_add_tcase(s, tc);
  TCase *tl = tcase_create("large");
  tcase_add_checked_fixture(tl, setup, teardown);
  tcase_set_timeout(tl, 120);
  tcase_add_test(tl, test_twenty_thousand_robots);
  suite_add_tcase(s, tl);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(scene_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
