/* Unit tests for services/: the dispatcher, the `simulation` and `time`
 * pseudo-components, the generic component services and the life of async
 * requests (MORSE reference §1.3-1.5, §3.1-3.5, §8 items 4, 6-9, 15).
 *
 * Synchronous behaviour goes through the public morsim_world_request() on a
 * started world; async behaviour goes through morsim__dispatch() with fake
 * connection ids, and later answers are caught by a reply hook installed in
 * the world's io table (after start, since net/ installs its own then):
 * the fixture in unit_support.h (US_DISPATCH_FIXTURE), which
 * test_type_waypoint.c shares for Waypoint's own services. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/buf.h"
#include "proto/request.h"
#include "services/services.h"
#define US_DISPATCH_FIXTURE /* the world, the capture and the helpers: unit_support.h */
#include "unit_support.h"
#include "world/world.h"

#define MANAGER "morse.middleware.socket_request_manager.SocketRequestManager"
#define DATASTREAM "morse.middleware.socket_datastream.SocketDatastreamManager"

/* ----------------------------------------------------- status, errors */

START_TEST(test_transcript_1_6) {
  US_REQ_EQ(w, "2 robot.motion set_speed [1.0, 0.5]", "2 SUCCESS\n");
  US_REQ_EQ(w, "7 robot.motion nosuch []",
            "7 FAILED \"The request nosuch has not been registered in Socket service manager\"\n");
  US_REQ_EQ(w, "1 wpbot.wp get_status", "1 SUCCESS \"Arrived\"\n");
}
END_TEST

/* A service whose result nests deeper than the JSON writer allows gets a
 * FAILED answer, not a SUCCESS with the truncated text the writer left. */
static morsim__call_status nest_too_deep(morsim__call *call, morsim__object *self, const morsim__arg *args) {
  (void)self;
  (void)args;
  for (int i = 0; i < MORSIM__JW_MAX_DEPTH + 6; i++) morsim__jw_array_begin(&call->result);
  morsim__jw_int(&call->result, 1);
  for (int i = 0; i < MORSIM__JW_MAX_DEPTH + 6; i++) morsim__jw_array_end(&call->result);
  return MORSIM__CALL_DONE;
}

START_TEST(test_result_nested_too_deeply_fails) {
  static const morsim__service deep[] = {{.name = "deep", .fn = nest_too_deep}};
  morsim__object *pose = morsim__world_find(w, "robot.pose");
  ck_assert_ptr_nonnull(pose);
  morsim__type t = *pose->type;
  t.services = deep;
  t.nservices = 1;
  const morsim__type *was = pose->type;
  pose->type = &t;
  US_REQ_EQ(w, "d robot.pose deep", "d FAILED \"the result could not be encoded as JSON (nested too deeply)\"\n");
  pose->type = was;
  US_REQ_EQ(w, "s robot.motion set_speed [0.0, 0.0]", "s SUCCESS\n"); /* and serving on */
}
END_TEST

START_TEST(test_malformed_answers) {
  US_REQ_EQ(w, "lonely", "lonely FAILED \"Malformed request! \"\n");
  US_REQ_EQ(w, "", " FAILED \"Malformed request! \"\n");
  US_REQ_EQ(w, "   \t", " FAILED \"Malformed request! \"\n");
  /* one-token rest: MORSE crashed; here a FAILED answer with the id */
  const char *a = us_req(w, "id simulation");
  ck_assert_msg(starts(a, "id FAILED \"Malformed request!"), "%s", a);
  ck_assert_int_eq(a[strlen(a) - 1], '\n');
  /* `id cancel extra` is a call to component `cancel` [verified] */
  US_REQ_EQ(w, "a6 cancel extra",
            "a6 FAILED \"The request extra has not been registered in Socket service manager\"\n");
}
END_TEST

START_TEST(test_bad_json_answers) {
  /* [verified] */
  US_REQ_EQ(w, "9 robot.motion set_speed (1, 2)",
            "9 FAILED \"Invalid request syntax: error while parsing the parameters: <(1, 2)>. "
            "Expecting value: line 1 column 1 (char 0)\"\n");
  US_REQ_EQ(w, "10 robot.motion set_speed [1, 2] x",
            "10 FAILED \"Invalid request syntax: error while parsing the parameters: <[1, 2] x>. "
            "Extra data: line 1 column 8 (char 7)\"\n");
  const char *a = us_req(w, "11 robot.motion set_speed {\"v\":1,\"w\":2}");
  ck_assert_msg(starts(a, "11 FAILED \"Invalid request syntax: error while parsing the parameters: "
                           "<{\\\"v\\\":1,\\\"w\\\":2}>. "),
                "%s", a);
}
END_TEST

START_TEST(test_bad_json_reported_before_lookup) {
  /* §1.2 step 7: the parameters are json.loads'ed while the line is
   * tokenised, before the (component, service) lookup, so a bad JSON text
   * is a syntax error even for an unknown service. */
  US_REQ_EQ(w, "9 robot.nope set_speed (1, 2)",
            "9 FAILED \"Invalid request syntax: error while parsing the parameters: <(1, 2)>. "
            "Expecting value: line 1 column 1 (char 0)\"\n");
}
END_TEST

START_TEST(test_arity_answers) {
  US_REQ_EQ(w, "12 robot.motion set_speed",
            "12 FAILED \"Socket service manager: parameters expected for service set_speed! "
            "set_speed() missing 2 required positional arguments: 'v' and 'w'\"\n");
  US_REQ_EQ(w, "13 robot.motion set_speed []",
            "13 FAILED \"Socket service manager: parameters expected for service set_speed! "
            "set_speed() missing 2 required positional arguments: 'v' and 'w'\"\n");
  US_REQ_EQ(w, "14 robot.motion set_speed [1]",
            "14 FAILED \"Socket service manager: wrong # of parameters for service set_speed. "
            "set_speed() missing 1 required positional argument: 'w'\"\n");
  US_REQ_EQ(w, "15 robot.motion set_speed [1, 2, 3]",
            "15 FAILED \"Socket service manager: wrong # of parameters for service set_speed. "
            "set_speed() takes 3 positional arguments but 4 were given\"\n");
  const char *a = us_req(w, "16 robot.motion set_speed [\"a\", 2]");
  ck_assert_msg(starts(a, "16 FAILED \"Socket service manager: wrong parameter type for service "
                           "set_speed. "),
                "%s", a);
  /* §1.3: setdest with 3 of 5 succeeds, with 2 is "wrong # of parameters" */
  a = us_req(w, "17 wpbot.wp setdest [1, 2]");
  ck_assert_msg(starts(a, "17 FAILED \"Socket service manager: wrong # of parameters for service "
                           "setdest. "),
                "%s", a);
  US_REQ_EQ(w, "18 robot.motion stop [1]",
            "18 FAILED \"Socket service manager: wrong # of parameters for service stop. "
            "stop() takes 1 positional argument but 2 were given\"\n");
}
END_TEST

START_TEST(test_unknown_component_and_service) {
  US_REQ_EQ(w, "20 nope foo",
            "20 FAILED \"The request foo has not been registered in Socket service manager\"\n");
  US_REQ_EQ(w, "21 simulation nope",
            "21 FAILED \"The request nope has not been registered in Socket service manager\"\n");
  US_REQ_EQ(w, "22 time nope",
            "22 FAILED \"The request nope has not been registered in Socket service manager\"\n");
  /* tabs and a CR around the tokens are harmless */
  const char *a = us_req(w, "23 robot.motion set_speed\t[0, 0]\r");
  ck_assert_str_eq(a, "23 SUCCESS\n");
}
END_TEST

START_TEST(test_error_text_is_json_encoded) {
  /* the text after FAILED is json.dumps'ed: quotes escaped, non-ASCII as
   * \uXXXX (ensure_ascii) */
  US_REQ_EQ(w, "24 robot.motion no\"pe",
            "24 FAILED \"The request no\\\"pe has not been registered in Socket service manager\"\n");
  US_REQ_EQ(w, "25 robot.motion \xc3\xa9t\xc3\xa9",
            "25 FAILED \"The request \\u00e9t\\u00e9 has not been registered in Socket service "
            "manager\"\n");
}
END_TEST

START_TEST(test_long_service_name_in_message) {
  /* The message names the service as given, however long. */
  char name[301], line[400], expected[600];
  memset(name, 's', 300);
  name[300] = '\0';
  snprintf(line, sizeof line, "26 robot.motion %s", name);
  snprintf(expected, sizeof expected,
           "26 FAILED \"The request %s has not been registered in Socket service manager\"\n", name);
  US_REQ_EQ(w, line, expected);
}
END_TEST

START_TEST(test_invalid_utf8_request_answered) {
  /* MORSE crashed on UnicodeDecodeError (§8 item 4): FAILED, still ASCII */
  const char *a = us_req(w, "27 simulation set_log_level [\"robot\", \"\xff\"]");
  ck_assert_msg(starts(a, "27 FAILED \"Malformed request!"), "%s", a);
  for (const char *c = a; *c; c++) ck_assert_msg((unsigned char)*c < 0x80, "non-ASCII answer byte");
  /* a bad id comes back without breaking the line or the encoding */
  a = us_req(w, "\xff\xfe simulation list_robots");
  ck_assert_msg(strstr(a, " FAILED \"Malformed request!") != NULL, "%s", a);
  for (const char *c = a; *c; c++) ck_assert_msg((unsigned char)*c < 0x80, "non-ASCII answer byte");
  ck_assert_int_eq(strchr(a, '\n') - a, (long)strlen(a) - 1);
}
END_TEST

START_TEST(test_in_process_cancel_has_no_answer) {
  char buf[64];
  memset(buf, 'x', sizeof buf);
  int n = morsim_world_request(w, "a1 cancel", 9, buf, sizeof buf);
  ck_assert_int_eq(n, 0);
  ck_assert_int_eq(buf[0], '\0');
}
END_TEST

START_TEST(test_in_process_request_takes_one_line) {
  const char *line = "30 simulation list_robots\n31 simulation quit\n";
  char buf[256];
  int n = morsim_world_request(w, line, strlen(line), buf, sizeof buf);
  ck_assert_int_gt(n, 0);
  ck_assert_msg(starts(buf, "30 SUCCESS ["), "%s", buf);
  ck_assert_int_eq(morsim_world_quit_requested(w), 0);
}
END_TEST

START_TEST(test_in_process_async_refused) {
  const char *a = us_req(w, "t1 time sleep [0.5]");
  ck_assert_msg(starts(a, "t1 FAILED \""), "%s", a);
  a = us_req(w, "g1 wpbot.wp goto [3, 5, 0.1]");
  ck_assert_msg(starts(a, "g1 FAILED \""), "%s", a);
  ck_assert_int_eq(npending(), 0);
  ck_assert_ptr_null(morsim__world_find(w, "wpbot.wp")->running);
}
END_TEST

/* ------------------------------------------------------ falsy results */

START_TEST(test_falsy_results_bare_success) {
  US_REQ_EQ(w, "1 robot.motion set_speed [0, 0]", "1 SUCCESS\n");
  US_REQ_EQ(w, "2 robot.motion stop", "2 SUCCESS\n");
  /* relative time at t = 0: now is 0.0, which is falsy */
  US_REQ_EQ(w, "3 time now", "3 SUCCESS\n");
  US_REQ_EQ(w, "4 simulation set_object_dynamics [\"robot\", false]", "4 SUCCESS\n");
  US_REQ_EQ(w, "5 simulation set_object_dynamics [\"robot\", true]", "5 SUCCESS true\n");
  US_REQ_EQ(w, "6 simulation set_object_visibility [\"robot\", false, false]", "6 SUCCESS\n");
  US_REQ_EQ(w, "7 simulation set_object_visibility [\"robot\", true, false]", "7 SUCCESS true\n");
  US_REQ_EQ(w, "8 simulation set_log_level [\"robot\", \"INFO\"]", "8 SUCCESS\n");
  US_REQ_EQ(w, "9 simulation deactivate [\"robot.pose\"]", "9 SUCCESS\n");
  US_REQ_EQ(w, "10 simulation activate [\"robot.pose\"]", "10 SUCCESS\n");
  US_REQ_EQ(w, "11 robot.motion set_property [\"ControlType\", \"Velocity\"]", "11 SUCCESS\n");
  US_REQ_EQ(w, "12 simulation set_object_position [\"robot\", [0, 0, 0.1]]", "12 SUCCESS\n");
  /* setdest already within tolerance returns false */
  US_REQ_EQ(w, "13 wpbot.wp setdest [0, 5, 0.1]", "13 SUCCESS\n");
  US_REQ_EQ(w, "14 simulation quit", "14 SUCCESS\n");
  ck_assert_int_eq(morsim_world_quit_requested(w), 1);
}
END_TEST

START_TEST(test_empty_lists_are_bare_success) {
  /* a world without streams: [] and {} are falsy */
  morsim_world *w2 = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w2, "ATRV", "r"), 0);
  ck_assert_int_eq(morsim_world_start(w2), 0);
  US_REQ_EQ(w2, "1 simulation list_streams", "1 SUCCESS\n");
  US_REQ_EQ(w2, "2 simulation get_all_stream_ports", "2 SUCCESS\n");
  US_REQ_EQ(w2, "3 simulation list_robots", "3 SUCCESS [\"r\"]\n");
  morsim_world_free(w2);
  /* and an empty world has no robots */
  w2 = us_world_new(1);
  ck_assert_int_eq(morsim_world_start(w2), 0);
  US_REQ_EQ(w2, "4 simulation list_robots", "4 SUCCESS\n");
  morsim_world_free(w2);
}
END_TEST

/* ------------------------------------------------------------ details */

static const cJSON *get(const cJSON *o, const char *k) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
  ck_assert_msg(v != NULL, "key '%s' missing", k);
  return v;
}

static void check_iface(const cJSON *arr, const char *cls) {
  const char *items[] = {cls};
  us_strings_exactly(arr, items, 1);
}

START_TEST(test_details_structure) {
  const char *a = us_req(w, "d simulation details");
  /* Python's json.dumps separators */
  ck_assert_msg(strstr(a, "{\"robots\": [{") != NULL, "%s", a);
  cJSON *d = us_payload(a, "d");
  us_keys_exactly(d, "robots,environment");
  ck_assert_str_eq(get(d, "environment")->valuestring, "empty");
  const cJSON *robots = get(d, "robots");
  ck_assert_int_eq(cJSON_GetArraySize(robots), 3);

  /* robot: has services, so `services` and `services_interfaces` (sic) */
  const cJSON *r = cJSON_GetArrayItem(robots, 0);
  us_keys_exactly(r, "name,type,components,services,services_interfaces");
  ck_assert_str_eq(get(r, "name")->valuestring, "robot");
  ck_assert_str_eq(get(r, "type")->valuestring, "ATRV");
  const char *robot_svcs[] = {"get_configurations", "get_properties", "set_property"};
  us_strings_exactly(get(r, "services"), robot_svcs, 3);
  check_iface(get(r, "services_interfaces"), MANAGER);

  const cJSON *comps = get(r, "components");
  us_keys_exactly(comps, "robot.pose,robot.motion,robot.bare");
  /* components: `service_interfaces` (no s), stream_interfaces pairs */
  const cJSON *pose = get(comps, "robot.pose");
  us_keys_exactly(pose, "type,services,service_interfaces,stream_interfaces");
  ck_assert_str_eq(get(pose, "type")->valuestring, "Pose");
  const char *pose_svcs[] = {"get_configurations", "get_local_data", "get_properties",
                             "set_property"};
  us_strings_exactly(get(pose, "services"), pose_svcs, 4);
  check_iface(get(pose, "service_interfaces"), MANAGER);
  const cJSON *si = get(pose, "stream_interfaces");
  ck_assert_int_eq(cJSON_GetArraySize(si), 1);
  const char *out_pair[] = {DATASTREAM, "OUT"};
  us_strings_exactly(cJSON_GetArrayItem(si, 0), out_pair, 2);

  const cJSON *motion = get(comps, "robot.motion");
  us_keys_exactly(motion, "type,services,service_interfaces,stream_interfaces");
  ck_assert_str_eq(get(motion, "type")->valuestring, "MotionVW");
  const char *motion_svcs[] = {"get_configurations", "get_properties", "set_property",
                               "set_speed", "stop"};
  us_strings_exactly(get(motion, "services"), motion_svcs, 5);
  check_iface(get(motion, "service_interfaces"), MANAGER);
  const char *in_pair[] = {DATASTREAM, "IN"};
  us_strings_exactly(cJSON_GetArrayItem(get(motion, "stream_interfaces"), 0), in_pair, 2);

  /* no service, no stream: only its type */
  const cJSON *bare = get(comps, "robot.bare");
  us_keys_exactly(bare, "type");
  ck_assert_str_eq(get(bare, "type")->valuestring, "Pose");

  /* wpbot: no robot services, so neither key */
  const cJSON *wp = cJSON_GetArrayItem(robots, 1);
  us_keys_exactly(wp, "name,type,components");
  ck_assert_str_eq(get(wp, "name")->valuestring, "wpbot");
  const cJSON *wpc = get(get(wp, "components"), "wpbot.wp");
  us_keys_exactly(wpc, "type,services,service_interfaces");
  ck_assert_str_eq(get(wpc, "type")->valuestring, "Waypoint");
  /* the list of pymorse's own test (§3.2) */
  const char *wp_svcs[] = {"get_configurations", "get_properties", "get_status", "goto",
                           "resume", "set_property", "setdest", "stop"};
  us_strings_exactly(get(wpc, "services"), wp_svcs, 8);

  const cJSON *other = cJSON_GetArrayItem(robots, 2);
  us_keys_exactly(other, "name,type,components");
  us_keys_exactly(get(get(other, "components"), "other.motion"), "type");
  cJSON_Delete(d);

  /* the same text on every call (deterministic order) */
  char *first = strdup(us_req(w, "d simulation details")); /* us_req's buffer is reused */
  ck_assert_ptr_nonnull(first);
  ck_assert_str_eq(us_req(w, "d simulation details"), first);
  free(first);
}
END_TEST

START_TEST(test_details_services_are_callable) {
  /* every service `details` lists answers (none is "not registered") */
  cJSON *d = us_req_json(w, "d", "d simulation details");
  const cJSON *robots = get(d, "robots");
  for (const cJSON *r = robots->child; r; r = r->next) {
    for (const cJSON *c = get(r, "components")->child; c; c = c->next) {
      const cJSON *svcs = cJSON_GetObjectItemCaseSensitive(c, "services");
      for (const cJSON *s = svcs ? svcs->child : NULL; s; s = s->next) {
        char line[256];
        snprintf(line, sizeof line, "x %s %s", c->string, s->valuestring);
        const char *a = us_req(w, line);
        ck_assert_msg(strstr(a, "has not been registered") == NULL, "%s -> %s", line, a);
      }
    }
  }
  cJSON_Delete(d);
}
END_TEST

/* ---------------------------------------------------- simulation misc */

START_TEST(test_list_robots) {
  cJSON *l = us_req_json(w, "l", "l simulation list_robots");
  ck_assert(cJSON_IsArray(l));
  ck_assert_int_eq(cJSON_GetArraySize(l), 3);
  int seen[3] = {0};
  const char *names[3] = {"robot", "wpbot", "other"};
  for (const cJSON *e = l->child; e; e = e->next)
    for (int i = 0; i < 3; i++)
      if (cJSON_IsString(e) && strcmp(e->valuestring, names[i]) == 0) seen[i]++;
  ck_assert(seen[0] == 1 && seen[1] == 1 && seen[2] == 1);
  cJSON_Delete(l);
}
END_TEST

START_TEST(test_stream_ports) {
  int pp = morsim_world_stream_port(w, "robot.pose");
  int mp = morsim_world_stream_port(w, "robot.motion");
  ck_assert_int_gt(pp, 0);
  ck_assert_int_gt(mp, 0);
  ck_assert_int_ne(pp, mp);
  char expected[64];
  snprintf(expected, sizeof expected, "1 SUCCESS %d\n", pp);
  US_REQ_EQ(w, "1 simulation get_stream_port [\"robot.pose\"]", expected);
  snprintf(expected, sizeof expected, "2 SUCCESS %d\n", mp);
  US_REQ_EQ(w, "2 simulation get_stream_port [\"robot.motion\"]", expected);

  US_REQ_EQ(w, "3 simulation get_stream_port [\"x\"]",
            "3 FAILED \"Stream unavailable for component x\"\n");
  US_REQ_EQ(w, "4 simulation get_stream_port [\"robot.bare\"]",
            "4 FAILED \"Stream unavailable for component robot.bare\"\n");
  US_REQ_EQ(w, "5 simulation get_stream_port [\"robot\"]",
            "5 FAILED \"Stream unavailable for component robot\"\n");
  const char *a = us_req(w, "6 simulation get_stream_port");
  ck_assert_msg(starts(a, "6 FAILED \"Socket service manager: parameters expected for service "
                           "get_stream_port! "),
                "%s", a);

  cJSON *all = us_req_json(w, "7", "7 simulation get_all_stream_ports");
  us_keys_exactly(all, "robot.pose,robot.motion");
  ck_assert_int_eq((int)us_num(all, "robot.pose"), pp);
  ck_assert_int_eq((int)us_num(all, "robot.motion"), mp);
  cJSON_Delete(all);

  US_REQ_EQ(w, "8 simulation list_streams", "8 SUCCESS [\"robot.motion\", \"robot.pose\"]\n");
}
END_TEST

START_TEST(test_deactivated_actuator_stops_acting) {
  US_REQ_EQ(w, "1 simulation deactivate [\"robot.motion\"]", "1 SUCCESS\n");
  US_REQ_EQ(w, "2 robot.motion set_speed [1.0, 0]", "2 SUCCESS\n");
  step(60);
  morsim_pose p = pose_of("robot");
  ck_assert_msg(fabs(p.x) < 0.01, "deactivated MotionVW moved the robot to x = %g", p.x);
  US_REQ_EQ(w, "3 simulation activate [\"robot.motion\"]", "3 SUCCESS\n");
  step(60);
  p = pose_of("robot");
  ck_assert_msg(p.x > 0.8 && p.x < 1.2, "re-activated MotionVW: x = %g after 1 s at 1 m/s", p.x);
}
END_TEST

START_TEST(test_deactivated_sensor_stops_updating) {
  step(3);
  char before[512], after[512];
  ck_assert_int_gt(morsim_component_get_data(w, "robot.pose", before, sizeof before), 0);
  US_REQ_EQ(w, "1 simulation deactivate [\"robot.pose\"]", "1 SUCCESS\n");
  step(30);
  ck_assert_int_gt(morsim_component_get_data(w, "robot.pose", after, sizeof after), 0);
  ck_assert_str_eq(after, before);
  US_REQ_EQ(w, "2 simulation activate [\"robot.pose\"]", "2 SUCCESS\n");
  step(1);
  ck_assert_int_gt(morsim_component_get_data(w, "robot.pose", after, sizeof after), 0);
  ck_assert_str_ne(after, before);
}
END_TEST

START_TEST(test_activate_unknown) {
  US_REQ_EQ(w, "1 simulation activate [\"nope\"]",
            "1 FAILED \"Component 'nope' not found. Can't activate\"\n");
  US_REQ_EQ(w, "2 simulation deactivate [\"nope\"]",
            "2 FAILED \"Component 'nope' not found. Can't deactivate\"\n");
  /* robots are not in MORSE's componentDict */
  US_REQ_EQ(w, "3 simulation activate [\"robot\"]",
            "3 FAILED \"Component 'robot' not found. Can't activate\"\n");
  const char *a = us_req(w, "4 simulation activate");
  ck_assert_msg(starts(a, "4 FAILED \"Socket service manager: parameters expected for service "
                           "activate! "),
                "%s", a);
}
END_TEST

START_TEST(test_reset_objects) {
  US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.5]", "1 SUCCESS\n");
  step(60);
  morsim_pose p = pose_of("robot");
  ck_assert_double_gt(p.x, 0.5);
  US_REQ_EQ(w, "2 simulation reset_objects", "2 SUCCESS \"Objects restored to initial position\"\n");
  p = pose_of("robot");
  ck_assert_double_eq_tol(p.x, 0.0, 1e-9);
  ck_assert_double_eq_tol(p.y, 0.0, 1e-9);
  ck_assert_double_eq_tol(p.z, 0.10, 1e-9);
  ck_assert_double_eq_tol(p.yaw, 0.0, 1e-9);
  p = pose_of("wpbot");
  ck_assert_double_eq_tol(p.y, 5.0, 1e-9);
  /* velocities were zeroed: with the command stopped it stays put */
  US_REQ_EQ(w, "3 robot.motion stop", "3 SUCCESS\n");
  step(30);
  p = pose_of("robot");
  ck_assert_double_lt(fabs(p.x), 0.02);
}
END_TEST

START_TEST(test_suspend_restore_dynamics) {
  US_REQ_EQ(w, "1 simulation suspend_dynamics", "1 SUCCESS \"Physics is suspended\"\n");
  US_REQ_EQ(w, "2 robot.motion set_speed [1.0, 0]", "2 SUCCESS\n");
  morsim_pose p0 = pose_of("robot");
  step(60);
  morsim_pose p1 = pose_of("robot");
  ck_assert_double_eq(p1.x, p0.x);
  ck_assert_double_eq(p1.z, p0.z);
  US_REQ_EQ(w, "3 simulation restore_dynamics", "3 SUCCESS \"Physics is resumed\"\n");
  step(60);
  p1 = pose_of("robot");
  ck_assert_double_gt(p1.x, p0.x + 0.5);
}
END_TEST

static void check_scene_entry(const cJSON *e, const char *name, double x, double y, double z) {
  ck_assert_msg(cJSON_IsArray(e) && cJSON_GetArraySize(e) == 3, "%s: not [children, pos, quat]",
                name);
  ck_assert(cJSON_IsObject(cJSON_GetArrayItem(e, 0)));
  const cJSON *pos = cJSON_GetArrayItem(e, 1), *q = cJSON_GetArrayItem(e, 2);
  ck_assert_msg(cJSON_IsArray(pos) && cJSON_GetArraySize(pos) == 3, "%s: position", name);
  ck_assert_msg(cJSON_IsArray(q) && cJSON_GetArraySize(q) == 4, "%s: quaternion array", name);
  ck_assert_double_eq_tol(cJSON_GetArrayItem(pos, 0)->valuedouble, x, 0.01);
  ck_assert_double_eq_tol(cJSON_GetArrayItem(pos, 1)->valuedouble, y, 0.01);
  ck_assert_double_eq_tol(cJSON_GetArrayItem(pos, 2)->valuedouble, z, 0.01);
  /* identity orientation as [qx, qy, qz, qw] */
  ck_assert_double_eq_tol(cJSON_GetArrayItem(q, 0)->valuedouble, 0, 1e-6);
  ck_assert_double_eq_tol(cJSON_GetArrayItem(q, 1)->valuedouble, 0, 1e-6);
  ck_assert_double_eq_tol(cJSON_GetArrayItem(q, 2)->valuedouble, 0, 1e-6);
  ck_assert_double_eq_tol(fabs(cJSON_GetArrayItem(q, 3)->valuedouble), 1, 1e-6);
}

START_TEST(test_get_scene_objects_shape) {
  cJSON *s = us_req_json(w, "s", "s simulation get_scene_objects");
  us_keys_exactly(s, "robot,wpbot,other");
  const cJSON *r = get(s, "robot");
  check_scene_entry(r, "robot", 0, 0, 0.10);
  const cJSON *kids = cJSON_GetArrayItem(r, 0);
  us_keys_exactly(kids, "robot.pose,robot.motion,robot.bare");
  for (const cJSON *k = kids->child; k; k = k->next) {
    check_scene_entry(k, k->string, 0, 0, 0.10);
    us_keys_exactly(cJSON_GetArrayItem(k, 0), "");
  }
  check_scene_entry(get(s, "wpbot"), "wpbot", 0, 5, 0.10);
  check_scene_entry(get(s, "other"), "other", 0, -5, 0.10);
  cJSON_Delete(s);
}
END_TEST

START_TEST(test_set_object_position) {
  US_REQ_EQ(w, "1 simulation set_object_position [\"robot\", [1, 2, 0.1]]", "1 SUCCESS\n");
  morsim_pose p = pose_of("robot");
  ck_assert_double_eq_tol(p.x, 1, 1e-9);
  ck_assert_double_eq_tol(p.y, 2, 1e-9);
  ck_assert_double_eq_tol(p.z, 0.1, 1e-9);
  US_REQ_EQ(w, "2 simulation set_object_position [\"robot\", [3, 4, 0.1], [0, 0, 1.0]]",
            "2 SUCCESS\n");
  p = pose_of("robot");
  ck_assert_double_eq_tol(p.x, 3, 1e-9);
  ck_assert_double_eq_tol(p.yaw, 1.0, 1e-9);
  ck_assert_double_eq_tol(p.roll, 0.0, 1e-9);
  US_REQ_EQ(w, "3 simulation set_object_position [\"nope\", [0, 0, 0]]",
            "3 FAILED \"Object 'nope' does not appear in the scene.\"\n");
  const char *a = us_req(w, "4 simulation set_object_position [\"robot\", [0, 0]]");
  ck_assert_msg(starts(a, "4 FAILED \"Socket service manager: wrong parameter type for service "
                           "set_object_position. "),
                "%s", a);
  a = us_req(w, "5 simulation set_object_position [\"robot\", [0, 0, 0], [0, 0]]");
  ck_assert_msg(starts(a, "5 FAILED \"Socket service manager: wrong parameter type"),
                "%s", a);
  /* the failed calls did not move it */
  p = pose_of("robot");
  ck_assert_double_eq_tol(p.x, 3, 1e-9);
  US_REQ_EQ(w, "6 simulation set_object_dynamics [\"nope\", true]",
            "6 FAILED \"Object 'nope' does not appear in the scene.\"\n");
  US_REQ_EQ(w, "7 simulation set_object_visibility [\"nope\", true, true]",
            "7 FAILED \"Object 'nope' does not appear in the scene.\"\n");
}
END_TEST

START_TEST(test_set_log_level) {
  US_REQ_EQ(w, "1 simulation set_log_level [\"robot\", \"X\"]", "1 FAILED \"Unknown level: 'X'\"\n");
  US_REQ_EQ(w, "2 simulation set_log_level [\"robot\", \"DEBUG\"]", "2 SUCCESS\n");
  ck_assert_int_eq(w->log_level, MORSIM_LOG_DEBUG);
  US_REQ_EQ(w, "3 simulation set_log_level [\"robot\", \"ERROR\"]", "3 SUCCESS\n");
  ck_assert_int_eq(w->log_level, MORSIM_LOG_ERROR);
  const char *a = us_req(w, "4 simulation set_log_level [\"robot\"]");
  ck_assert_msg(starts(a, "4 FAILED \"Socket service manager: wrong # of parameters for service "
                           "set_log_level. "),
                "%s", a);
}
END_TEST

START_TEST(test_set_log_level_python_level_names) {
  /* logging.Logger.setLevel() also knows WARN, FATAL and NOTSET */
  US_REQ_EQ(w, "1 simulation set_log_level [\"robot\", \"WARN\"]", "1 SUCCESS\n");
  US_REQ_EQ(w, "2 simulation set_log_level [\"robot\", \"FATAL\"]", "2 SUCCESS\n");
  US_REQ_EQ(w, "3 simulation set_log_level [\"robot\", \"NOTSET\"]", "3 SUCCESS\n");
}
END_TEST

/* ----------------------------------------------------------------- time */

START_TEST(test_time_now_relative) {
  US_REQ_EQ(w, "1 time now", "1 SUCCESS\n");
  step(30);
  US_REQ_EQ(w, "2 time now", "2 SUCCESS 0.5\n");
  step(30);
  US_REQ_EQ(w, "3 time now", "3 SUCCESS 1.0\n");
}
END_TEST

START_TEST(test_time_now_epoch) {
  morsim_world *w2 = us_world_new(0);
  double before = (double)time(NULL);
  ck_assert_int_eq(morsim_world_start(w2), 0);
  cJSON *n = us_req_json(w2, "1", "1 time now");
  ck_assert(cJSON_IsNumber(n));
  ck_assert_double_ge(n->valuedouble, before - 1);
  /* time() reads the coarse clock, which may lag gettimeofday (the
   * epoch's) across a second boundary: one more second of slack. */
  ck_assert_double_le(n->valuedouble, (double)time(NULL) + 2);
  double t0 = n->valuedouble;
  cJSON_Delete(n);
  /* it advances with simulated time, not with the wall clock */
  ck_assert_int_eq(morsim_world_step(w2, 120), 0);
  n = us_req_json(w2, "2", "2 time now");
  ck_assert_double_eq_tol(n->valuedouble - t0, 2.0, 1e-6);
  cJSON_Delete(n);
  morsim_world_free(w2);
}
END_TEST

START_TEST(test_time_mode_and_statistics) {
  US_REQ_EQ(w, "1 time mode", "1 SUCCESS \"Best Effort\"\n");
  step(5);
  cJSON *s = us_req_json(w, "2", "2 time statistics");
  us_keys_exactly(s, "mean_time,variance_time,mean_frame_by_sec,variance_frame_by_sec,real_time_factor");
  ck_assert_double_eq_tol(us_num(s, "mean_time"), 1.0 / 60, 1e-12);
  cJSON_Delete(s);

  ck_assert_int_eq(morsim_world_set_time_strategy(w, MORSIM_TIME_FAST), 0);
  US_REQ_EQ(w, "3 time mode", "3 SUCCESS \"Fixed Simulation Step\"\n");
  step(5);
  s = us_req_json(w, "4", "4 time statistics");
  us_keys_exactly(s, "mean_time,variance_time,diff_real_time,real_time_factor");
  ck_assert_double_ge(us_num(s, "mean_time"), 0);
  ck_assert_double_ge(us_num(s, "variance_time"), 0);
  cJSON_Delete(s);
}
END_TEST

START_TEST(test_set_time_scale) {
  US_REQ_EQ(w, "1 time set_time_scale [2.0]", "1 SUCCESS true\n");
  ck_assert_double_eq(w->time_scale, 2.0);
  US_REQ_EQ(w, "2 time set_time_scale [0.5]", "2 SUCCESS true\n");
  ck_assert_double_eq(w->time_scale, 0.5);
  const char *a = us_req(w, "3 time set_time_scale [0]");
  ck_assert_msg(starts(a, "3 FAILED \""), "%s", a);
  a = us_req(w, "4 time set_time_scale [-1]");
  ck_assert_msg(starts(a, "4 FAILED \""), "%s", a);
  ck_assert_double_eq(w->time_scale, 0.5);
  a = us_req(w, "5 time set_time_scale");
  ck_assert_msg(starts(a, "5 FAILED \"Socket service manager: parameters expected for service "
                           "set_time_scale! "),
                "%s", a);
}
END_TEST

/* ---------------------------------------------------------------- sleep */

START_TEST(test_sleep_completes_after_sim_time) {
  DISP_EQ(C1, "t1 time sleep [0.5]", "");
  ck_assert_int_eq(npending(), 1);
  step(29); /* 0.483 s: more than half a tick early */
  ck_assert_int_eq(ncap, 0);
  step(1); /* 0.5 s */
  EXPECT_CAPTURED(C1, "t1 SUCCESS\n");
  EXPECT_NOTHING_MORE();
  ck_assert_int_eq(npending(), 0);
  step(60);
  EXPECT_NOTHING_MORE();
}
END_TEST

START_TEST(test_sleep_zero_fires) {
  /* MORSE never fired an alarm at exactly 0.0 (§3.4 bug) */
  DISP_EQ(C1, "t0 time sleep [0]", "");
  step(1);
  EXPECT_CAPTURED(C1, "t0 SUCCESS\n");
  EXPECT_NOTHING_MORE();
}
END_TEST

START_TEST(test_second_sleep_same_connection_fails) {
  DISP_EQ(C1, "t1 time sleep [0.5]", "");
  DISP_EQ(C1, "t2 time sleep [0.1]",
          "t2 FAILED \"A service (sleep) is already running. I do not know what to do.\"\n");
  /* another connection may sleep at the same time (§8 item 9) */
  DISP_EQ(C2, "t3 time sleep [0.25]", "");
  step(15);
  EXPECT_CAPTURED(C2, "t3 SUCCESS\n");
  EXPECT_NOTHING_MORE();
  step(15);
  EXPECT_CAPTURED(C1, "t1 SUCCESS\n");
  EXPECT_NOTHING_MORE();
  /* and once it has finished the first connection may sleep again */
  DISP_EQ(C1, "t4 time sleep [0.1]", "");
  step(6);
  EXPECT_CAPTURED(C1, "t4 SUCCESS\n");
}
END_TEST

START_TEST(test_sleep_parameter_errors) {
  const char *a = disp(C1, "t1 time sleep");
  ck_assert_msg(starts(a, "t1 FAILED \"Socket service manager: parameters expected for service "
                           "sleep! "),
                "%s", a);
  a = disp(C1, "t2 time sleep [\"x\"]");
  ck_assert_msg(starts(a, "t2 FAILED \"Socket service manager: wrong parameter type"),
                "%s", a);
  a = disp(C1, "t3 time sleep [1, 2]");
  ck_assert_msg(starts(a, "t3 FAILED \"Socket service manager: wrong # of parameters"),
                "%s", a);
  ck_assert_int_eq(npending(), 0);
  /* the failures left nothing running: a sleep now works */
  DISP_EQ(C1, "t4 time sleep [0.1]", "");
}
END_TEST

/* sleep does float(time) in MORSE: a numeric string (or a bool) is a time */
START_TEST(test_sleep_takes_what_float_takes) {
  DISP_EQ(C1, "t1 time sleep [\" 0.05 \"]", "");
  DISP_EQ(C2, "t2 time sleep [true]", "");
  step(2);
  EXPECT_NOTHING_MORE();
  step(4);
  EXPECT_CAPTURED(C1, "t1 SUCCESS\n");
  step(60);
  EXPECT_CAPTURED(C2, "t2 SUCCESS\n");
  ck_assert_int_eq(npending(), 0);
  static const struct {
    const char *params, *type;
  } bad[] = {{"[\"soon\"]", "str"}, {"[\"1e\"]", "str"},  {"[\"inf\"]", "str"},
             {"[\"0x10\"]", "str"}, {"[\"\"]", "str"}, {"[null]", "NoneType"}};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    char req[64], want[256];
    snprintf(req, sizeof req, "t3 time sleep %s", bad[i].params);
    snprintf(want, sizeof want,
             "t3 FAILED \"Socket service manager: wrong parameter type for service sleep. sleep() "
             "argument 'time' must be a finite number or a string of one, not %s\"\n",
             bad[i].type);
    DISP_EQ(C1, req, want);
  }
  ck_assert_int_eq(npending(), 0);
}
END_TEST

START_TEST(test_cancel_sleep) {
  DISP_EQ(C1, "t1 time sleep [1.0]", "");
  step(10);
  DISP_EQ(C1, "t1 cancel", ""); /* no answer of its own */
  EXPECT_CAPTURED(C1, "t1 PREEMPTED\n");
  EXPECT_NOTHING_MORE();
  ck_assert_int_eq(npending(), 0);
  /* a second cancel is ignored */
  DISP_EQ(C1, "t1 cancel", "");
  step(90);
  EXPECT_NOTHING_MORE();
}
END_TEST

START_TEST(test_cancel_unknown_id_ignored) {
  DISP_EQ(C1, "zz cancel", "");
  DISP_EQ(C1, "t1 time sleep [0.1]", "");
  DISP_EQ(C1, "t2 cancel", "");
  step(6);
  EXPECT_CAPTURED(C1, "t1 SUCCESS\n");
  EXPECT_NOTHING_MORE();
}
END_TEST

START_TEST(test_cancel_other_connections_id_does_nothing) {
  /* two clients both number from 0: one must not cancel the other's */
  DISP_EQ(C1, "0 time sleep [0.5]", "");
  DISP_EQ(C2, "0 cancel", "");
  EXPECT_NOTHING_MORE();
  ck_assert_int_eq(npending(), 1);
  step(30);
  EXPECT_CAPTURED(C1, "0 SUCCESS\n");
  EXPECT_NOTHING_MORE();
}
END_TEST

START_TEST(test_cancel_is_keyed_by_connection_and_id) {
  /* the same id on two connections: each cancel reaches only its own */
  DISP_EQ(C1, "7 time sleep [0.5]", "");
  DISP_EQ(C2, "7 time sleep [0.5]", "");
  DISP_EQ(C2, "7 cancel", "");
  EXPECT_CAPTURED(C2, "7 PREEMPTED\n");
  EXPECT_NOTHING_MORE();
  step(30);
  EXPECT_CAPTURED(C1, "7 SUCCESS\n");
  EXPECT_NOTHING_MORE();
}
END_TEST

START_TEST(test_cancel_id_used_twice_on_one_connection) {
  /* MORSE cancels every pending request with that id (§1.5); keyed on
   * (connection, id) that still means both of this connection's. */
  DISP_EQ(C1, "d1 time sleep [1.0]", "");
  DISP_EQ(C1, "d1 wpbot.wp goto [8, 5, 0.1]", "");
  ck_assert_int_eq(npending(), 2);
  DISP_EQ(C1, "d1 cancel", "");
  ck_assert_int_eq(ncap, 2);
  ck_assert_str_eq(cap[0].line, "d1 PREEMPTED\n");
  ck_assert_str_eq(cap[1].line, "d1 PREEMPTED\n");
  ck_assert_int_eq(npending(), 0);
}
END_TEST

/* ------------------------------------------------- component services */

START_TEST(test_get_properties) {
  cJSON *p = us_req_json(w, "1", "1 robot.motion get_properties");
  us_keys_exactly(p, "properties");
  const cJSON *props = get(p, "properties");
  us_keys_exactly(props, "ControlType");
  const cJSON *ct = get(props, "ControlType");
  ck_assert(cJSON_IsArray(ct));
  ck_assert_int_eq(cJSON_GetArraySize(ct), 4);
  ck_assert_str_eq(cJSON_GetArrayItem(ct, 0)->valuestring, "Velocity");
  ck_assert_str_eq(cJSON_GetArrayItem(ct, 1)->valuestring, "string");
  ck_assert(cJSON_IsString(cJSON_GetArrayItem(ct, 2)));
  ck_assert_str_eq(cJSON_GetArrayItem(ct, 3)->valuestring, "_type");
  cJSON_Delete(p);

  /* a component without properties still answers (a non-empty dict) */
  US_REQ_EQ(w, "2 robot.pose get_properties", "2 SUCCESS {\"properties\": {}}\n");

  /* Waypoint: every property with its Python attribute */
  p = us_req_json(w, "3", "3 wpbot.wp get_properties");
  props = get(p, "properties");
  us_keys_exactly(props, "ObstacleAvoidance,FreeZ,AngleTolerance,Speed,Target,Ignore,ControlType,"
                         "RemainAtDestination");
  ck_assert_double_eq(cJSON_GetArrayItem(get(props, "Speed"), 0)->valuedouble, 1.0);
  ck_assert_str_eq(cJSON_GetArrayItem(get(props, "Speed"), 3)->valuestring, "_speed");
  cJSON_Delete(p);
}
END_TEST

/* ------------------------------------ MORSE's own answers (issue 16) */

/* What MORSE's code answers (tests/conformance runs it): the argument echoed
 * as given, integer log levels, `time` as sleep's parameter name. */
START_TEST(test_answers_as_morse_code_gives_them) {
  US_REQ_EQ(w, "1 simulation set_object_visibility [\"robot\", 1, 0]", "1 SUCCESS 1\n");
  US_REQ_EQ(w, "2 simulation set_object_dynamics [\"robot\", 1]", "2 SUCCESS 1\n");
  US_REQ_EQ(w, "3 simulation set_object_visibility [\"robot\", 2.5, true]",
            "3 FAILED \"Socket service manager: wrong parameter type for service "
            "set_object_visibility. integer argument expected, got float\"\n");
  US_REQ_EQ(w, "4 simulation set_object_visibility [\"nope\", 2.5, true]",
            "4 FAILED \"Object 'nope' does not appear in the scene.\"\n");
  US_REQ_EQ(w, "5 simulation set_log_level [\"robot\", 30]", "5 SUCCESS\n");
  US_REQ_EQ(w, "6 simulation set_log_level [\"robot\", null]",
            "6 FAILED \"Socket service manager: wrong parameter type for service set_log_level. "
            "Level not an integer or a valid string: None\"\n");
  US_REQ_EQ(w, "7 simulation set_log_level [\"robot\", 1.5]",
            "7 FAILED \"Socket service manager: wrong parameter type for service set_log_level. "
            "Level not an integer or a valid string: 1.5\"\n");
  US_REQ_EQ(w, "8 simulation set_log_level [\"robot\", \"INFO\"]", "8 SUCCESS\n");
  US_REQ_EQ(w, "9 time sleep",
            "9 FAILED \"Socket service manager: parameters expected for service sleep! sleep() "
            "missing 1 required positional argument: 'time'\"\n");
  /* a boolean is a number (Python's bool is an int) */
  US_REQ_EQ(w, "11 robot.motion set_speed [true, false]", "11 SUCCESS\n");
  US_REQ_EQ(w, "12 wpbot.wp setdest [0, 5, true, 0.5, false]", "12 SUCCESS true\n");
  US_REQ_EQ(w, "13 robot.motion set_speed [\"1\", 0]",
            "13 FAILED \"Socket service manager: wrong parameter type for service set_speed. "
            "set_speed() argument 'v' must be a finite number, not str\"\n");
  /* a robot's properties are MORSE's Robot ones (an ATRV is a GroundRobot) */
  US_REQ_EQ(w, "14 robot get_properties",
            "14 SUCCESS {\"properties\": {\"NoGravity\": [false, \"bool\", \"Indicate if we want to "
            "consider the gravity for this                 robot If true, the behaviour is less "
            "realistic as the                 simulator will automatically compensate it. This "
            "setting                 is useful for non-realistic model flying or submarine        "
            "         robot \", \"_no_gravity\"], \"GroundRobot\": [true, \"bool\", \"Indicate if the "
            "robot is a ground robot, i.e.                   basically if it has no way to control "
            "its position on the                   Z axis, nor this X and Y rotation axis\", "
            "\"_is_ground_robot\"]}}\n");
  US_REQ_EQ(w, "15 robot set_property [\"GroundRobot\", false]", "15 SUCCESS\n");
  US_REQ_EQ(w, "16 robot set_property [\"GroundRobot\", true]", "16 SUCCESS\n");
  /* MORSE's doc strings, continuation spaces included */
  cJSON *p = us_req_json(w, "10", "10 wpbot.wp get_properties");
  const cJSON *speed = get(get(p, "properties"), "Speed");
  ck_assert_str_eq(cJSON_GetArrayItem(speed, 2)->valuestring,
                   "movement speed for the robot, given in m/s");
  const cJSON *target = get(get(p, "properties"), "Target");
  ck_assert_str_eq(cJSON_GetArrayItem(target, 2)->valuestring,
                   "name of a blender object in the scene. When specified, this             "
                   "object will be placed at the coordinates given to the             actuator, "
                   "to indicate the expected destination of the             robot");
  cJSON_Delete(p);
}
END_TEST

START_TEST(test_set_property) {
  US_REQ_EQ(w, "1 robot.motion set_property [\"ControlType\", \"Position\"]", "1 SUCCESS\n");
  cJSON *p = us_req_json(w, "2", "2 robot.motion get_properties");
  ck_assert_str_eq(cJSON_GetArrayItem(get(get(p, "properties"), "ControlType"), 0)->valuestring,
                   "Position");
  cJSON_Delete(p);
  US_REQ_EQ(w, "3 robot.motion set_property [\"Nope\", 1]",
            "3 FAILED \"Property Nope does not exist for object robot.motion\"\n");
  const char *a = us_req(w, "4 robot.motion set_property [\"ControlType\", 5]");
  ck_assert_msg(starts(a, "4 FAILED \""), "%s", a);
  a = us_req(w, "5 robot.motion set_property [\"ControlType\"]");
  ck_assert_msg(starts(a, "5 FAILED \"Socket service manager: wrong # of parameters for service "
                           "set_property. "),
                "%s", a);
  /* the refused value did not replace the good one */
  p = us_req_json(w, "6", "6 robot.motion get_properties");
  ck_assert_str_eq(cJSON_GetArrayItem(get(get(p, "properties"), "ControlType"), 0)->valuestring,
                   "Position");
  cJSON_Delete(p);
}
END_TEST

START_TEST(test_get_configurations) {
  cJSON *c = us_req_json(w, "1", "1 robot.motion get_configurations");
  us_keys_exactly(c, "configurations");
  const cJSON *cfg = get(c, "configurations");
  us_keys_exactly(cfg, "ControlType,object_to_robot");
  ck_assert_str_eq(get(cfg, "ControlType")->valuestring, "Velocity");
  const cJSON *o2r = get(cfg, "object_to_robot");
  us_keys_exactly(o2r, "rotation,translation");
  const cJSON *rot = get(o2r, "rotation");
  ck_assert_int_eq(cJSON_GetArraySize(rot), 3);
  for (int i = 0; i < 3; i++) {
    const cJSON *row = cJSON_GetArrayItem(rot, i);
    ck_assert_int_eq(cJSON_GetArraySize(row), 3);
    for (int j = 0; j < 3; j++)
      ck_assert_double_eq_tol(cJSON_GetArrayItem(row, j)->valuedouble, i == j ? 1 : 0, 1e-12);
  }
  ck_assert_int_eq(cJSON_GetArraySize(get(o2r, "translation")), 3);
  cJSON_Delete(c);
  /* MORSE crashed on robots (§8 item 14): here the identity */
  c = us_req_json(w, "2", "2 robot get_configurations");
  us_keys_exactly(get(c, "configurations"), "NoGravity,GroundRobot,object_to_robot");
  cJSON_Delete(c);
}
END_TEST

START_TEST(test_get_local_data_sensors_only) {
  step(1);
  const char *a = us_req(w, "1 robot.pose get_local_data");
  ck_assert_msg(starts(a, "1 SUCCESS {\"timestamp\": "), "%s", a);
  cJSON *d = us_payload(a, "1");
  us_keys_exactly(d, "timestamp,x,y,z,yaw,pitch,roll");
  ck_assert_double_eq_tol(us_num(d, "timestamp"), 1.0 / 60, 1e-12);
  ck_assert_double_eq_tol(us_num(d, "z"), 0.10, 0.01);
  cJSON_Delete(d);
  US_REQ_EQ(w, "2 robot.motion get_local_data",
            "2 FAILED \"The request get_local_data has not been registered in Socket service manager\"\n");
  US_REQ_EQ(w, "3 robot get_local_data",
            "3 FAILED \"The request get_local_data has not been registered in Socket service manager\"\n");
  US_REQ_EQ(w, "4 wpbot.wp get_local_data",
            "4 FAILED \"The request get_local_data has not been registered in Socket service manager\"\n");
}
END_TEST

START_TEST(test_components_without_services) {
  US_REQ_EQ(w, "1 other.motion set_speed [1, 0]",
            "1 FAILED \"The request set_speed has not been registered in Socket service manager\"\n");
  US_REQ_EQ(w, "2 other.motion get_properties",
            "2 FAILED \"The request get_properties has not been registered in Socket service manager\"\n");
  US_REQ_EQ(w, "3 robot.bare get_local_data",
            "3 FAILED \"The request get_local_data has not been registered in Socket service manager\"\n");
  US_REQ_EQ(w, "4 wpbot get_properties",
            "4 FAILED \"The request get_properties has not been registered in Socket service manager\"\n");
  /* and the refused call did nothing */
  step(60);
  morsim_pose p = pose_of("other");
  ck_assert_double_lt(fabs(p.x), 0.01);
}
END_TEST

/* --------------------------------------------------- closed connection */

START_TEST(test_connection_closed_with_pending) {
  DISP_EQ(C1, "t1 time sleep [0.5]", "");
  DISP_EQ(C1, "g1 wpbot.wp goto [2.5, 5, 0.1]", "");
  DISP_EQ(C2, "t2 time sleep [0.5]", "");
  ck_assert_int_eq(npending(), 3);
  morsim__services_conn_closed(w, C1);
  /* its sleep is gone at once; its goto carries on unheard */
  ck_assert_int_eq(npending(), 2);
  step(30);
  EXPECT_CAPTURED(C2, "t2 SUCCESS\n");
  EXPECT_NOTHING_MORE();
  step(480);
  EXPECT_NOTHING_MORE();
  /* the goto did complete (the robot got there) and was freed */
  morsim_pose p = pose_of("wpbot.wp");
  ck_assert_double_le(hypot(p.x - 2.5, p.y - 5.0), 0.55);
  ck_assert_int_eq(npending(), 0);
  ck_assert_ptr_null(morsim__world_find(w, "wpbot.wp")->running);
  /* a cancel from the dead connection's id space reaches nothing */
  DISP_EQ(C1, "g1 cancel", "");
  EXPECT_NOTHING_MORE();
}
END_TEST

START_TEST(test_connection_closed_then_new_goto_preempts_silently) {
  DISP_EQ(C1, "g1 wpbot.wp goto [8, 5, 0.1]", "");
  step(5);
  morsim__services_conn_closed(w, C1);
  DISP_EQ(C2, "g2 wpbot.wp goto [1.5, 5, 0.1]", "");
  EXPECT_NOTHING_MORE(); /* the orphan's PREEMPTED goes nowhere */
  ck_assert_int_eq(npending(), 1);
  step_until_captured(1, 600);
  EXPECT_CAPTURED(C2, "g2 SUCCESS \"Arrived\"\n");
  EXPECT_NOTHING_MORE();
  ck_assert_int_eq(npending(), 0);
}
END_TEST

START_TEST(test_world_free_with_pending) {
  /* freeing the world with requests in flight answers nothing and leaks
   * nothing (run under valgrind/ASan for the second half) */
  DISP_EQ(C1, "t1 time sleep [5]", "");
  DISP_EQ(C2, "g1 wpbot.wp goto [8, 5, 0.1]", "");
  step(2);
  w->io.reply = saved_reply;
  morsim_world_free(w);
  w = NULL;
  ck_assert_int_eq(ncap, 0);
}
END_TEST

static Suite *dispatch_suite(void) {
  Suite *s = suite_create("dispatch");
  TCase *te = tcase_create("errors");
  tcase_add_checked_fixture(te, setup, teardown);
  tcase_add_test(te, test_transcript_1_6);
  tcase_add_test(te, test_malformed_answers);
  tcase_add_test(te, test_result_nested_too_deeply_fails);
  tcase_add_test(te, test_bad_json_answers);
  tcase_add_test(te, test_bad_json_reported_before_lookup);
  tcase_add_test(te, test_arity_answers);
  tcase_add_test(te, test_unknown_component_and_service);
  tcase_add_test(te, test_error_text_is_json_encoded);
  tcase_add_test(te, test_long_service_name_in_message);
  tcase_add_test(te, test_invalid_utf8_request_answered);
  tcase_add_test(te, test_in_process_cancel_has_no_answer);
  tcase_add_test(te, test_in_process_request_takes_one_line);
  tcase_add_test(te, test_in_process_async_refused);
  tcase_add_test(te, test_falsy_results_bare_success);
  tcase_add_test(te, test_answers_as_morse_code_gives_them);
  tcase_add_test(te, test_sleep_takes_what_float_takes);
  tcase_add_test(te, test_empty_lists_are_bare_success);
  suite_add_tcase(s, te);

  TCase *ts = tcase_create("simulation");
  tcase_add_checked_fixture(ts, setup, teardown);
  tcase_set_timeout(ts, 60);
  tcase_add_test(ts, test_details_structure);
  tcase_add_test(ts, test_details_services_are_callable);
  tcase_add_test(ts, test_list_robots);
  tcase_add_test(ts, test_stream_ports);
  tcase_add_test(ts, test_deactivated_actuator_stops_acting);
  tcase_add_test(ts, test_deactivated_sensor_stops_updating);
  tcase_add_test(ts, test_activate_unknown);
  tcase_add_test(ts, test_reset_objects);
  tcase_add_test(ts, test_suspend_restore_dynamics);
  tcase_add_test(ts, test_get_scene_objects_shape);
  tcase_add_test(ts, test_set_object_position);
  tcase_add_test(ts, test_set_log_level);
  tcase_add_test(ts, test_set_log_level_python_level_names);
  suite_add_tcase(s, ts);

  TCase *tt = tcase_create("time");
  tcase_add_checked_fixture(tt, setup, teardown);
  tcase_add_test(tt, test_time_now_relative);
  tcase_add_test(tt, test_time_now_epoch);
  tcase_add_test(tt, test_time_mode_and_statistics);
  tcase_add_test(tt, test_set_time_scale);
  tcase_add_test(tt, test_sleep_completes_after_sim_time);
  tcase_add_test(tt, test_sleep_zero_fires);
  tcase_add_test(tt, test_second_sleep_same_connection_fails);
  tcase_add_test(tt, test_sleep_parameter_errors);
  tcase_add_test(tt, test_cancel_sleep);
  tcase_add_test(tt, test_cancel_unknown_id_ignored);
  tcase_add_test(tt, test_cancel_other_connections_id_does_nothing);
  tcase_add_test(tt, test_cancel_is_keyed_by_connection_and_id);
  tcase_add_test(tt, test_cancel_id_used_twice_on_one_connection);
  suite_add_tcase(s, tt);

  TCase *tc = tcase_create("component");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, test_get_properties);
  tcase_add_test(tc, test_set_property);
  tcase_add_test(tc, test_get_configurations);
  tcase_add_test(tc, test_get_local_data_sensors_only);
  tcase_add_test(tc, test_components_without_services);
  suite_add_tcase(s, tc);

  TCase *tx = tcase_create("closed");
  tcase_add_checked_fixture(tx, setup, teardown);
  tcase_set_timeout(tx, 60);
  tcase_add_test(tx, test_connection_closed_with_pending);
  tcase_add_test(tx, test_connection_closed_then_new_goto_preempts_silently);
  tcase_add_test(tx, test_world_free_with_pending);
  suite_add_tcase(s, tx);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(dispatch_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
