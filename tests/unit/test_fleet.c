/* Unit tests for fleets (world/fleet.c, the "fleets" of a scene,
 * doc/fleet-streams.md): the command-line scanner, the members, the
 * aggregate line (each record byte for byte the component's own stream
 * record) and the command line (each record handed to its actuator). */
#include <arpa/inet.h>
#include <check.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "components/component.h"
#include "proto/jsonw.h"
#include "unit_support.h"
#include "world/fleet.h"
#include "world/world.h"
#include "socket_support.h"

static us_log logs;

/* ------------------------------------------------------------ scanner */

typedef struct seen {
  int n;
  char keys[8][64];
  char vals[8][128];
  size_t klen[8];
} seen;

static void collect(void *ud, const char *key, size_t klen, const char *val, size_t vlen) {
  seen *s = ud;
  if (s->n >= 8) return;
  s->klen[s->n] = klen;
  if (klen != (size_t)-1) snprintf(s->keys[s->n], sizeof s->keys[0], "%.*s", (int)klen, key);
  snprintf(s->vals[s->n], sizeof s->vals[0], "%.*s", (int)vlen, val);
  s->n++;
}

static long scan(const char *text, seen *s, size_t *where) {
  memset(s, 0, sizeof *s);
  char key[32];
  return morsim__fleet_scan(text, strlen(text), key, sizeof key, collect, s, where);
}

START_TEST(scanner_members_and_exact_values) {
  seen s;
  size_t where = 0;
  ck_assert_int_eq(scan(" {\"r0\": {\"v\": 1, \"w\": 0}, \"r7\" :{\"v\":-0.5e1,\"x\":\"}{\\\"\"} ,"
                        "\"a\\\"b\": [1, [2, {}]], \"n\": null, \"t\": 1.5 }\r",
                        &s, &where),
                   5);
  ck_assert_str_eq(s.keys[0], "r0");
  ck_assert_str_eq(s.vals[0], "{\"v\": 1, \"w\": 0}");
  ck_assert_str_eq(s.keys[1], "r7");
  ck_assert_str_eq(s.vals[1], "{\"v\":-0.5e1,\"x\":\"}{\\\"\"}");
  ck_assert_str_eq(s.keys[2], "a\"b"); /* escapes undone */
  ck_assert_str_eq(s.vals[2], "[1, [2, {}]]");
  ck_assert_str_eq(s.vals[3], "null");
  ck_assert_str_eq(s.vals[4], "1.5");
  ck_assert_int_eq(scan("{}", &s, &where), 0);
  ck_assert_int_eq(scan("  { }  ", &s, &where), 0);
  /* A key longer than the buffer, or with \u, is reported as unusable. */
  ck_assert_int_eq(scan("{\"0123456789012345678901234567890123456789\": {}, \"\\u0041\": {}}", &s, &where), 2);
  ck_assert_uint_eq(s.klen[0], (size_t)-1);
  ck_assert_uint_eq(s.klen[1], (size_t)-1);
}
END_TEST

START_TEST(scanner_rejects_what_is_not_an_object) {
  static const struct {
    const char *text;
    size_t where;
  } cases[] = {
      {"", 0},
      {"[1]", 0},
      {"\"r0\"", 0},
      {"{", 1},
      {"{\"r0\"}", 5},
      {"{\"r0\": }", 7},
      {"{\"r0\": {\"v\": 1}", 15},         /* unclosed */
      {"{\"r0\": {}} x", 11},              /* trailing bytes */
      {"{\"r0\": {} \"r1\": {}}", 10},     /* no comma */
      {"{r0: {}}", 1},                     /* bare key */
      {"{\"r0\": {}, }", 11},              /* trailing comma */
      {"{\"r0\": \"abc}", 7},              /* unterminated string */
      {"{\"r\x01\": {}}", 1},              /* control byte in a string */
      {"{\"r0\": {}, \"r1\": xyz}", 17},    /* not a JSON scalar */
      {"{\"r0\": 01}", 7},                  /* nor a leading zero */
      {"{\"r0\": -}", 7},
      {"{\"r0\": 1.}", 7},
      {"{\"r0\": 1e}", 7},
      {"{\"r0\": nan}", 7},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    seen s;
    size_t where = 12345;
    long n = scan(cases[i].text, &s, &where);
    ck_assert_msg(n == -1, "'%s' scanned as %ld members", cases[i].text, n);
    ck_assert_msg(where == cases[i].where, "'%s': error at %zu, expected %zu", cases[i].text, where,
                  cases[i].where);
  }
}
END_TEST

START_TEST(scanner_deep_nesting_is_bounded_by_the_line) {
  /* No recursion: a deep value is delimited by counting. */
  size_t depth = 200000;
  char *t = malloc(depth * 2 + 16);
  size_t k = 0;
  k += (size_t)sprintf(t, "{\"r\": ");
  for (size_t i = 0; i < depth; i++) t[k++] = '[';
  for (size_t i = 0; i < depth; i++) t[k++] = ']';
  t[k++] = '}';
  char key[8];
  seen s;
  memset(&s, 0, sizeof s);
  ck_assert_int_eq(morsim__fleet_scan(t, k, key, sizeof key, collect, &s, NULL), 1);
  ck_assert_int_eq(morsim__fleet_scan(t, k - 2, key, sizeof key, collect, &s, NULL), -1);
  free(t);
}
END_TEST

/* ------------------------------------------------------------- worlds */

static morsim_world *w;

static void setup(void) {
  memset(&logs, 0, sizeof logs);
  w = us_world_new(1);
  morsim_world_set_log_callback(w, us_log_fn, &logs);
}

static void teardown(void) {
  morsim_world_free(w);
  w = NULL;
}

/* n ATRVs r0.. with r<i>.pose (Pose) and r<i>.motion (MotionVW), no
 * streams, then the given fleets text ("" for none). */
static int load_robots(int n, const char *fleets) {
  morsim__buf b = MORSIM__BUF_INIT;
  morsim__buf_puts(&b, "{\"morsim_scene\": 1, \"robots\": [");
  for (int i = 0; i < n; i++)
    morsim__buf_printf(&b,
                       "%s{\"name\": \"r%d\", \"type\": \"ATRV\", \"pose\": [%d, 0, 0.1, 0, 0, 0], "
                       "\"components\": [{\"name\": \"r%d.pose\", \"type\": \"Pose\"}, "
                       "{\"name\": \"r%d.motion\", \"type\": \"MotionVW\"}]}",
                       i ? ", " : "", i, 2 * i, i, i);
  morsim__buf_printf(&b, "]%s%s}", *fleets ? ", \"fleets\": " : "", fleets);
  int rc = morsim_world_load_scene(w, b.data, b.len);
  morsim__buf_free(&b);
  return rc;
}

static void fails(int n, const char *fleets, int code, const char *needle) {
  int rc = load_robots(n, fleets);
  ck_assert_msg(rc == code, "load = %s, expected %s for %s (%s)", morsim_err_name(rc),
                morsim_err_name(code), fleets, morsim_world_errmsg(w));
  ck_assert_msg(strstr(morsim_world_errmsg(w), needle), "message '%s' lacks '%s'",
                morsim_world_errmsg(w), needle);
  ck_assert_int_eq(w->nfleets, 0);
}

START_TEST(scene_fleets_members_sorted) {
  ck_assert_int_eq(load_robots(12, "[{\"name\": \"swarm\", \"robots\": \"r*\", \"sensor\": \"pose\", "
                                   "\"actuator\": \"motion\"}, {\"name\": \"few\", "
                                   "\"robots\": [\"r3\", \"r1\"], \"sensor\": \"pose\"}]"),
                   0);
  ck_assert_int_eq(w->nfleets, 2);
  morsim__fleet *f = w->fleets[0];
  ck_assert_str_eq(f->name, "swarm");
  ck_assert_int_eq(f->nmembers, 12);
  /* Name order (strcmp), the order of every line. */
  ck_assert_str_eq(f->robots[0]->name, "r0");
  ck_assert_str_eq(f->robots[1]->name, "r1");
  ck_assert_str_eq(f->robots[2]->name, "r10");
  ck_assert_str_eq(f->robots[3]->name, "r11");
  ck_assert_str_eq(f->robots[4]->name, "r2");
  ck_assert_str_eq(f->sensors[2]->name, "r10.pose");
  ck_assert_str_eq(f->actuators[2]->name, "r10.motion");
  ck_assert_str_eq(f->sensor_stream, "swarm.pose");
  ck_assert_str_eq(f->actuator_stream, "swarm.motion");
  ck_assert_uint_eq(f->max_line, MORSIM__FLEET_LINE_BASE + 12 * MORSIM__FLEET_LINE_PER_MEMBER);
  morsim__fleet *g = w->fleets[1];
  ck_assert_int_eq(g->nmembers, 2);
  ck_assert_str_eq(g->robots[0]->name, "r1");
  ck_assert_ptr_null(g->actuator_stream);
  int in = -1;
  ck_assert_ptr_eq(morsim__fleet_find_stream(w, "swarm.motion", &in), f);
  ck_assert_int_eq(in, 1);
  ck_assert_ptr_eq(morsim__fleet_find_stream(w, "few.pose", &in), g);
  ck_assert_int_eq(in, 0);
  ck_assert_ptr_null(morsim__fleet_find_stream(w, "few.motion", &in));
  /* No member gets a stream of its own. */
  for (int i = 0; i < w->nobjects; i++) ck_assert_int_eq(w->objects[i]->stream, 0);
}
END_TEST

START_TEST(scene_fleet_errors) {
  fails(2, "[{\"name\": \"s\", \"robots\": [\"r0\", \"r9\"], \"sensor\": \"pose\"}]", MORSIM_ENOENT,
        "no robot named 'r9'");
  fails(2, "[{\"name\": \"s\", \"robots\": [\"r0.pose\"], \"sensor\": \"pose\"}]", MORSIM_ENOENT,
        "no robot named 'r0.pose'");
  fails(2, "[{\"name\": \"s\", \"robots\": \"x*\", \"sensor\": \"pose\"}]", MORSIM_EINVAL,
        "no robot matches");
  fails(2, "[{\"name\": \"s\", \"robots\": \"r*\", \"sensor\": \"odometry\"}]", MORSIM_ENOENT,
        "robot r0 has no sensor 'odometry'");
  fails(2, "[{\"name\": \"s\", \"robots\": \"r*\", \"actuator\": \"pose\"}]", MORSIM_ENOENT,
        "no actuator 'pose'");
  fails(2, "[{\"name\": \"s\", \"robots\": \"r*\"}]", MORSIM_EINVAL, "a sensor, an actuator or both");
  fails(2, "[{\"name\": \"r0\", \"robots\": \"r*\", \"sensor\": \"pose\"}]", MORSIM_EEXIST,
        "an object's");
  fails(2, "[{\"name\": \"simulation\", \"robots\": \"r*\", \"sensor\": \"pose\"}]", MORSIM_EEXIST,
        "an object's");
  fails(2, "[{\"name\": \"a.b\", \"robots\": \"r*\", \"sensor\": \"pose\"}]", MORSIM_ENAME, "no dots");
  /* Bytes that are not UTF-8 (f\xAA2 and f\xBB2 would both be written "f\ufffd2"). */
  fails(2, "[{\"name\": \"f\xaa" "2\", \"robots\": \"r*\", \"sensor\": \"pose\"}]", MORSIM_ENAME, "valid UTF-8");
  fails(2, "[{\"name\": \"s\", \"robots\": \"r*\", \"sensor\": \"p\xc3\"}]", MORSIM_EINVAL, "short component names");
  fails(2, "[{\"name\": \"s\", \"robots\": [\"r0\", \"r0\"], \"sensor\": \"pose\"}]", MORSIM_EINVAL,
        "listed twice");
  fails(2,
        "[{\"name\": \"s\", \"robots\": \"r*\", \"sensor\": \"pose\"}, {\"name\": \"s\", \"robots\": "
        "\"r*\", \"sensor\": \"pose\"}]",
        MORSIM_EEXIST, "already a fleet");
  fails(2, "[{\"name\": \"s\", \"robots\": \"r*\", \"sensor\": \"pose\", \"colour\": 1}]",
        MORSIM_EPARSE, "unknown key 'colour'");
  fails(2, "[{\"name\": \"s\", \"robots\": 3, \"sensor\": \"pose\"}]", MORSIM_EPARSE, "glob");
  fails(2, "[{\"name\": \"s\", \"robots\": \"r*\", \"sensor\": \"pose\", \"sensor_port\": 70000}]",
        MORSIM_EPARSE, "sensor_port");
  /* An entry that is not an object, or a list that is not one, is named
   * as such: not in the context of the robot component loaded before. */
  fails(2, "[5]", MORSIM_EPARSE, "scene: a fleet must be an object");
  ck_assert_ptr_null(strstr(morsim_world_errmsg(w), "component"));
  fails(2, "[{\"name\": \"s\", \"robots\": \"r*\", \"sensor\": \"pose\"}, 5]", MORSIM_EPARSE,
        "scene: a fleet must be an object");
  fails(2, "{\"name\": \"s\"}", MORSIM_EPARSE, "scene: 'fleets' must be a list");
  /* All or nothing: the robots of the failed load went too. */
  ck_assert_int_eq(w->nobjects, 0);
}
END_TEST

/* The component's own stream record, as run_sensor encodes it. */
static void own_record(const morsim__object *o, morsim__buf *b) {
  morsim__buf_clear(b);
  morsim__jw jw;
  morsim__jw_init(&jw, b);
  morsim__object_encode(o, &jw);
}

START_TEST(aggregate_line_holds_each_stream_record) {
  char fleets[256];
  snprintf(fleets, sizeof fleets,
           "[{\"name\": \"swarm\", \"robots\": \"r*\", \"sensor\": \"pose\", \"actuator\": \"motion\", "
           "\"sensor_port\": %d, \"actuator_port\": %d}]",
           us_free_port(), us_free_port());
  ck_assert_int_eq(load_robots(11, fleets), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  morsim__fleet *f = w->fleets[0];
  ck_assert_int_gt(f->sensor_port, 0);
  ck_assert_int_gt(f->actuator_port, 0);
  char req[64], want[64];
  snprintf(req, sizeof req, "1 simulation get_stream_port [\"swarm.pose\"]");
  snprintf(want, sizeof want, "1 SUCCESS %d\n", f->sensor_port);
  US_REQ_EQ(w, req, want);
  snprintf(req, sizeof req, "2 simulation get_stream_port [\"swarm.motion\"]");
  snprintf(want, sizeof want, "2 SUCCESS %d\n", f->actuator_port);
  US_REQ_EQ(w, req, want);
  /* MORSE's listing is left alone. */
  US_REQ_EQ(w, "3 simulation list_streams", "3 SUCCESS\n"); /* [] is falsy: MORSE omits it */
  US_REQ_EQ(w, "4 simulation get_stream_port [\"swarm\"]", "4 FAILED \"Stream unavailable for component swarm\"\n");

  US_REQ_EQ(w, "5 simulation fleet_robots [\"swarm\"]",
            "5 SUCCESS [\"r0\", \"r1\", \"r10\", \"r2\", \"r3\", \"r4\", \"r5\", \"r6\", \"r7\", \"r8\", \"r9\"]\n");
  US_REQ_EQ(w, "6 simulation fleet_robots [\"none\"]", "6 FAILED \"No fleet named none\"\n");
  snprintf(want, sizeof want, "%d, \"swarm.motion\": %d}}}\n", f->sensor_port, f->actuator_port);
  const char *a = us_req(w, "7 simulation list_fleets");
  ck_assert_msg(strncmp(a, "7 SUCCESS {\"swarm\": {\"robots\": 11, \"sensor\": \"pose\", "
                           "\"actuator\": \"motion\", \"streams\": {\"swarm.pose\": ", 85) == 0 &&
                    strstr(a, want),
                "list_fleets: %s", a);

  ck_assert_int_eq(morsim_world_step(w, 3), 0);
  double now = morsim__world_now(w);
  ck_assert_int_eq(morsim__fleet_encode(f, now), 11);
  ck_assert_int_eq(f->line.data[f->line.len - 1], '\n');
  /* The exact text: the timestamp, then each member's record as its own
   * stream would carry it, in name order. */
  morsim__buf expect = MORSIM__BUF_INIT, rec = MORSIM__BUF_INIT;
  morsim__jw jw;
  morsim__jw_init(&jw, &expect);
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "timestamp");
  morsim__jw_double(&jw, now);
  morsim__jw_key(&jw, "robots");
  morsim__jw_object_begin(&jw);
  static const char *order[] = {"r0", "r1", "r10", "r2", "r3", "r4", "r5", "r6", "r7", "r8", "r9"};
  for (int i = 0; i < 11; i++) {
    char name[16];
    snprintf(name, sizeof name, "%s.pose", order[i]);
    morsim__object *o = morsim__world_find(w, name);
    own_record(o, &rec);
    morsim__jw_key(&jw, order[i]);
    morsim__jw_raw(&jw, rec.data, rec.len);
  }
  morsim__jw_object_end(&jw);
  morsim__jw_object_end(&jw);
  morsim__buf_putc(&expect, '\n');
  US_VIEW_EQ(f->line.data, f->line.len, expect.data);
  /* r10 sits at x = 20: its record says so. */
  cJSON *doc = us_json_loads(f->line.data, f->line.len);
  ck_assert_ptr_nonnull(doc);
  const cJSON *r10 = cJSON_GetObjectItem(cJSON_GetObjectItem(doc, "robots"), "r10");
  ck_assert_double_eq_tol(cJSON_GetObjectItem(r10, "x")->valuedouble, 20.0, 1e-3);
  ck_assert_double_eq_tol(cJSON_GetObjectItem(doc, "timestamp")->valuedouble, 3.0 / 60.0, 1e-12);
  cJSON_Delete(doc);

  /* A deactivated member is left out; a member whose sensor did not run
   * this tick (a lower frequency) is too. */
  morsim__world_find(w, "r3.pose")->active = 0;
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_int_eq(morsim__fleet_encode(f, morsim__world_now(w)), 10);
  ck_assert_ptr_null(strstr(f->line.data, "\"r3\""));
  ck_assert_int_eq(morsim__fleet_encode(f, morsim__world_now(w) + 1.0), 0);
  morsim__buf_free(&expect);
  morsim__buf_free(&rec);
}
END_TEST

static double motion_v(const char *name) {
  morsim__object *o = morsim__world_find(w, name);
  morsim__buf b = MORSIM__BUF_INIT;
  own_record(o, &b);
  cJSON *doc = us_json_loads(b.data, b.len);
  double v = cJSON_GetObjectItem(doc, "v")->valuedouble;
  cJSON_Delete(doc);
  morsim__buf_free(&b);
  return v;
}

START_TEST(command_line_drives_members_by_name) {
  ck_assert_int_eq(load_robots(5, "[{\"name\": \"swarm\", \"robots\": \"r*\", \"actuator\": \"motion\"}]"),
                   0);
  morsim__fleet *f = w->fleets[0];
  ck_assert_ptr_null(f->sensor_stream);
  /* Not started: the command path needs no sockets. */
  const char *line = "{\"r1\": {\"v\": 1.5, \"w\": 0.25}, \"r3\": {\"v\": -2}, \"r1\": {\"v\": 0.75}}";
  ck_assert_int_eq(morsim__fleet_command(w, f, line, strlen(line)), 3);
  morsim__object *r1 = morsim__world_find(w, "r1.motion");
  ck_assert(r1->command_new);
  /* Latest wins per member, and the record is handed over as sent. */
  US_VIEW_EQ(r1->command->data, r1->command->len, "{\"v\": 0.75}");
  US_VIEW_EQ(morsim__world_find(w, "r3.motion")->command->data, morsim__world_find(w, "r3.motion")->command->len,
             "{\"v\": -2}");
  ck_assert(!morsim__world_find(w, "r0.motion")->command_new);

  /* Unknown names and records that are not objects are skipped, logged once. */
  logs.count = 0;
  line = "{\"r9\": {\"v\": 1}, \"zz\": {}, \"r2\": [1], \"r4\": {\"v\": 3}}";
  ck_assert_int_eq(morsim__fleet_command(w, f, line, strlen(line)), 1);
  ck_assert_int_eq(logs.count, 2);
  ck_assert_ptr_nonnull(strstr(logs.last, "not JSON objects"));
  ck_assert(!morsim__world_find(w, "r2.motion")->command_new);
  ck_assert(morsim__world_find(w, "r4.motion")->command_new);
  /* A broken line takes nothing, even the records before the break. */
  morsim__world_find(w, "r0.motion")->command_new = 0;
  logs.count = 0;
  line = "{\"r0\": {\"v\": 9}, \"r1\" {}}";
  ck_assert_int_eq(morsim__fleet_command(w, f, line, strlen(line)), -1);
  ck_assert_int_eq(logs.count, 1);
  ck_assert_ptr_nonnull(strstr(logs.last, "command line skipped"));
  ck_assert(!morsim__world_find(w, "r0.motion")->command_new);
  ck_assert_uint_eq(f->records_in, 4);

  /* Merged on the actuator's next tick as its own stream line would be. */
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_double_eq_tol(motion_v("r1.motion"), 0.75, 1e-12);
  ck_assert_double_eq_tol(motion_v("r3.motion"), -2.0, 1e-12);
  ck_assert_double_eq_tol(motion_v("r4.motion"), 3.0, 1e-12);
  ck_assert_double_eq_tol(motion_v("r0.motion"), 0.0, 1e-12);
}
END_TEST

START_TEST(record_over_a_members_stream_bound_is_skipped) {
  ck_assert_int_eq(load_robots(3, "[{\"name\": \"swarm\", \"robots\": \"r*\", \"actuator\": \"motion\"}]"),
                   0);
  morsim__fleet *f = w->fleets[0];
  /* r0's record is one byte over what its own stream takes; the line is
   * within the fleet's bound (1 MiB + 3 KiB). */
  morsim__buf line = MORSIM__BUF_INIT;
  const char *head = "{\"r0\": {\"v\": 1, \"p\": \"";
  const char *tail = "\"}, \"r1\": {\"v\": 2}}";
  size_t pad = MORSIM__FLEET_RECORD_MAX + 1 - (strlen("{\"v\": 1, \"p\": \"") + strlen("\"}"));
  morsim__buf_append(&line, head, strlen(head));
  for (size_t i = 0; i < pad; i++) morsim__buf_putc(&line, 'x');
  morsim__buf_append(&line, tail, strlen(tail));
  ck_assert_uint_le(line.len, f->max_line);
  logs.count = 0;
  ck_assert_int_eq(morsim__fleet_command(w, f, line.data, line.len), 1);
  ck_assert_int_eq(logs.count, 1);
  ck_assert_ptr_nonnull(strstr(logs.last, "1 record(s) over 1048576 bytes skipped (first: robot 'r0')"));
  ck_assert(!morsim__world_find(w, "r0.motion")->command_new);
  ck_assert(morsim__world_find(w, "r1.motion")->command_new);
  ck_assert_uint_eq(f->rejected_in, 1);
  /* At the bound exactly, it is taken. */
  morsim__buf_clear(&line);
  morsim__buf_append(&line, head, strlen(head));
  for (size_t i = 0; i + 1 < pad; i++) morsim__buf_putc(&line, 'x');
  morsim__buf_append(&line, tail, strlen(tail));
  ck_assert_int_eq(morsim__fleet_command(w, f, line.data, line.len), 2);
  ck_assert_uint_eq(morsim__world_find(w, "r0.motion")->command->len, MORSIM__FLEET_RECORD_MAX);
  morsim__buf_free(&line);
}
END_TEST

/* A writer sending garbage cannot flood the log: per kind of warning, at
 * most MORSIM__FLEET_WARN_BURST lines per simulated second, the next one
 * after that saying how many were not logged; the stream keeps working. */
START_TEST(broken_command_lines_are_logged_at_a_bounded_rate) {
  ck_assert_int_eq(load_robots(3, "[{\"name\": \"swarm\", \"robots\": \"r*\", \"actuator\": \"motion\"}]"),
                   0);
  morsim__fleet *f = w->fleets[0];
  f->actuator_port_hint = us_free_port();
  ck_assert_int_eq(morsim_world_start(w), 0);
  logs.count = 0;
  for (int i = 0; i < 1000; i++) ck_assert_int_eq(morsim__fleet_command(w, f, "x", 1), -1);
  ck_assert_int_eq(logs.count, MORSIM__FLEET_WARN_BURST);
  ck_assert_ptr_nonnull(strstr(logs.last, "command line skipped"));
  ck_assert_ptr_nonnull(strstr(logs.last, "no more like it this simulated second"));
  ck_assert_uint_eq(f->rejected_in, 1000);
  /* Other kinds have their own count: an unknown name is still logged. */
  const char *unknown = "{\"nobody\": {\"v\": 1}}";
  ck_assert_int_eq(morsim__fleet_command(w, f, unknown, strlen(unknown)), 0);
  ck_assert_int_eq(logs.count, MORSIM__FLEET_WARN_BURST + 1);
  ck_assert_ptr_nonnull(strstr(logs.last, "not in the fleet"));
  /* The stream still drives the fleet. */
  const char *good = "{\"r1\": {\"v\": 1.25}}";
  ck_assert_int_eq(morsim__fleet_command(w, f, good, strlen(good)), 1);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_double_eq_tol(motion_v("r1.motion"), 1.25, 1e-12);
  /* Within the same simulated second: still quiet. */
  ck_assert_int_eq(morsim__fleet_command(w, f, "y", 1), -1);
  ck_assert_int_eq(logs.count, MORSIM__FLEET_WARN_BURST + 1);
  /* A simulated second later, the next one is logged with what was not. */
  ck_assert_int_eq(morsim_world_step(w, (int)(w->tick_rate + 0.5)), 0);
  ck_assert_int_eq(morsim__fleet_command(w, f, "z", 1), -1);
  ck_assert_int_eq(logs.count, MORSIM__FLEET_WARN_BURST + 2);
  ck_assert_msg(strstr(logs.last, "(996 more like it since the last logged were not logged)"), "%s", logs.last);
  ck_assert_uint_eq(f->rejected_in, 1000 + 1 + 1 + 1);
}
END_TEST

START_TEST(feed_stream_takes_a_fleet_command_line) {
  ck_assert_int_eq(load_robots(3, "[{\"name\": \"swarm\", \"robots\": \"r*\", \"sensor\": \"pose\", "
                                  "\"actuator\": \"motion\", \"sensor_port\": 0}]"),
                   0);
  /* A hand-stepped world: no sockets needed to drive the fleet. */
  w->fleets[0]->sensor_port_hint = us_free_port();
  w->fleets[0]->actuator_port_hint = us_free_port();
  ck_assert_int_eq(morsim_world_start(w), 0);
  const char *line = "{\"r2\": {\"v\": 0.5, \"w\": 0.1}}\n";
  ck_assert_int_eq(morsim_world_feed_stream(w, "swarm.motion", line, strlen(line)), 0);
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_double_eq_tol(motion_v("r2.motion"), 0.5, 1e-12);
  ck_assert_int_eq(morsim_world_feed_stream(w, "swarm.motion", "nope", 4), MORSIM_EPARSE);
  /* The sensor side is not an input. */
  ck_assert_int_eq(morsim_world_feed_stream(w, "swarm.pose", "{}", 2), MORSIM_ENOENT);
}
END_TEST

int main(void) {
  Suite *s = suite_create("fleet");
  TCase *t = tcase_create("scanner");
  tcase_add_test(t, scanner_members_and_exact_values);
  tcase_add_test(t, scanner_rejects_what_is_not_an_object);
  tcase_add_test(t, scanner_deep_nesting_is_bounded_by_the_line);
  suite_add_tcase(s, t);
  t = tcase_create("world");
  tcase_add_checked_fixture(t, setup, teardown);
  tcase_add_test(t, scene_fleets_members_sorted);
  tcase_add_test(t, scene_fleet_errors);
  tcase_add_test(t, aggregate_line_holds_each_stream_record);
  tcase_add_test(t, command_line_drives_members_by_name);
  tcase_add_test(t, record_over_a_members_stream_bound_is_skipped);
  tcase_add_test(t, feed_stream_takes_a_fleet_command_line);
  tcase_add_test(t, broken_command_lines_are_logged_at_a_bounded_rate);
  suite_add_tcase(s, t);
  SRunner *r = srunner_create(s);
  srunner_run_all(r, CK_NORMAL);
  int failed = srunner_ntests_failed(r);
  srunner_free(r);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
