/* Helpers shared by the unit tests (static inline only, no state across
 * translation units), and at the end the opt-in fixtures that a test file
 * shares with the per-type files (test_type_<name>.c) its tests moved to. */
#ifndef MORSIM_TESTS_UNIT_SUPPORT_H
#define MORSIM_TESTS_UNIT_SUPPORT_H

#include <check.h>
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "morsim/morsim.h"
#include "proto/jsonin.h"

/* A (pointer, length) view equals a C string, with a readable failure. */
#define US_VIEW_EQ(ptr, len, expected)                                                        \
  do {                                                                                        \
    const char *us_p_ = (ptr);                                                                \
    size_t us_l_ = (len);                                                                     \
    const char *us_e_ = (expected);                                                           \
    ck_assert_msg(us_l_ == strlen(us_e_) && (us_l_ == 0 || memcmp(us_p_, us_e_, us_l_) == 0), \
                  "view '%.*s' (%zu bytes) != '%s'", (int)us_l_, us_p_ ? us_p_ : "", us_l_,   \
                  us_e_);                                                                     \
  } while (0)

/* A view equals `n` bytes (may contain NULs). */
#define US_VIEW_EQN(ptr, len, expected, n)                                        \
  do {                                                                            \
    ck_assert_uint_eq((len), (n));                                                \
    ck_assert_msg(memcmp((ptr), (expected), (n)) == 0, "view bytes differ");      \
  } while (0)

/* Swallows the library's log lines (counted, the last one kept). */
typedef struct us_log {
  int count;
  char last[1024];
} us_log;

static inline void us_log_fn(void *ud, int level, const char *msg) {
  (void)level;
  us_log *l = ud;
  if (!l) return;
  l->count++;
  snprintf(l->last, sizeof l->last, "%s", msg);
}

/* A world that does not print, with an ephemeral service port, optionally
 * with relative time. Not started. */
static inline morsim_world *us_world_new(int relative_time) {
  morsim_world *w = NULL;
  ck_assert_int_eq(morsim_world_new(&w), 0);
  ck_assert_ptr_nonnull(w);
  ck_assert_int_eq(morsim_world_set_log_callback(w, us_log_fn, NULL), 0);
  ck_assert_int_eq(morsim_world_set_service_port(w, 0), 0);
  ck_assert_int_eq(morsim_world_set_relative_time(w, relative_time), 0);
  return w;
}

/* Sends one request line in process; returns the answer (static storage,
 * overwritten by the next call). Fails the test on an API error. */
static inline const char *us_req(morsim_world *w, const char *line) {
  static char answer[1 << 20]; /* a multi-layer scan's record is 100 kB */
  int n = morsim_world_request(w, line, strlen(line), answer, sizeof answer);
  ck_assert_msg(n >= 0, "morsim_world_request(%s) = %d (%s)", line, n, morsim_world_errmsg(w));
  return answer;
}

/* Asserts the answer to `line` is exactly `expected` (with its '\n'). */
#define US_REQ_EQ(w, line, expected)                                                   \
  do {                                                                                 \
    const char *us_a_ = us_req((w), (line));                                           \
    ck_assert_msg(strcmp(us_a_, (expected)) == 0, "request %s\n  got      %s  expected %s", \
                  (line), us_a_, (expected));                                          \
  } while (0)

/* JSON the library wrote, read as Python's json.loads reads it (MORSE's
 * wire carries Infinity, e.g. Orientation's default speed, reference §8
 * item 11, which cJSON_Parse refuses); NULL if it is not. */
static inline cJSON *us_json_loads(const char *text, size_t len) {
  morsim__json_error e;
  return morsim__json_parse(text, len, &e);
}

/* Two JSON trees are equal (cJSON_Compare, whose number comparison says
 * inf differs from inf, or else the same text, which writes both null). */
static inline int us_json_equal(const cJSON *a, const cJSON *b) {
  if (cJSON_Compare(a, b, 1)) return 1;
  char *ta = cJSON_PrintUnformatted(a), *tb = cJSON_PrintUnformatted(b);
  int same = ta && tb && strcmp(ta, tb) == 0;
  cJSON_free(ta);
  cJSON_free(tb);
  return same;
}

/* Parses the JSON payload of a `<id> SUCCESS <json>\n` answer; the caller
 * deletes it. Fails the test if the answer is not such a line. */
static inline cJSON *us_payload(const char *answer, const char *id) {
  char prefix[256];
  snprintf(prefix, sizeof prefix, "%s SUCCESS ", id);
  size_t pl = strlen(prefix);
  ck_assert_msg(strncmp(answer, prefix, pl) == 0, "answer '%s' is not '%s<json>'", answer, prefix);
  size_t len = strlen(answer);
  ck_assert_msg(len > pl && answer[len - 1] == '\n', "answer '%s' has no payload or newline",
                answer);
  cJSON *j = us_json_loads(answer + pl, len - pl - 1);
  ck_assert_msg(j != NULL, "payload of '%s' is not JSON", answer);
  return j;
}

/* The request's answer payload as JSON. */
static inline cJSON *us_req_json(morsim_world *w, const char *id, const char *line) {
  return us_payload(us_req(w, line), id);
}

/* Checks that `obj` is a JSON object whose keys are exactly the
 * comma-separated `keys` (in any order). */
static inline void us_keys_exactly(const cJSON *obj, const char *keys) {
  ck_assert_msg(cJSON_IsObject(obj), "not an object (expected keys %s)", keys);
  int expected = 0;
  char buf[1024];
  snprintf(buf, sizeof buf, "%s", keys);
  for (char *save = NULL, *k = strtok_r(buf, ",", &save); k; k = strtok_r(NULL, ",", &save)) {
    expected++;
    ck_assert_msg(cJSON_GetObjectItemCaseSensitive(obj, k) != NULL, "key '%s' missing", k);
  }
  ck_assert_msg(cJSON_GetArraySize(obj) == expected, "object has %d keys, expected %d (%s)",
                cJSON_GetArraySize(obj), expected, keys);
}

/* Checks that `arr` is a JSON array of exactly these strings, in order. */
static inline void us_strings_exactly(const cJSON *arr, const char *const *items, int n) {
  ck_assert_msg(cJSON_IsArray(arr), "not an array");
  ck_assert_int_eq(cJSON_GetArraySize(arr), n);
  int i = 0;
  for (const cJSON *e = arr->child; e; e = e->next, i++) {
    ck_assert_msg(cJSON_IsString(e), "item %d is not a string", i);
    ck_assert_str_eq(e->valuestring, items[i]);
  }
}

/* A number field of a JSON object. */
static inline double us_num(const cJSON *obj, const char *key) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
  ck_assert_msg(cJSON_IsNumber(v), "'%s' is not a number", key);
  return v->valuedouble;
}

/* ------------------------------------------------------------------------
 * Fixtures shared by a test file and the per-type files its type-specific
 * tests moved to. Each is opt-in: define its macro before including this
 * header. Their state (a fixture world, captured answers) is static, so one
 * copy per test file, never shared across translation units.
 * ---------------------------------------------------------------------- */

#ifdef US_DRIVE_FIXTURE
#include <math.h>

/* An ATRV `robot` with a Pose and a MotionVW (services on), at `hz` ticks
 * per second (0: the default), started. */
static inline morsim_world *drive_world(double hz) {
  morsim_world *d = us_world_new(1);
  if (hz > 0) ck_assert_int_eq(morsim_world_set_tick_rate(d, hz), 0);
  ck_assert_int_eq(morsim_robot_add(d, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(d, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add(d, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(d, "robot.motion"), 0);
  ck_assert_int_eq(morsim_world_start(d), 0);
  return d;
}

/* robot.pose's record; the caller deletes it. */
static inline cJSON *pose_data(morsim_world *d) {
  char buf[512];
  int n = morsim_component_get_data(d, "robot.pose", buf, sizeof buf);
  ck_assert_int_gt(n, 0);
  cJSON *j = cJSON_ParseWithLength(buf, (size_t)n);
  ck_assert_ptr_nonnull(j);
  return j;
}
#endif /* US_DRIVE_FIXTURE */

#ifdef US_ROBOT_FIXTURE
#include <math.h>

#include "world/world.h"

/* An ATRV `robot` with a Pose and one actuator `robot.act` of `actuator`
 * type (services on), at `hz` ticks per second. Started. */
static inline morsim_world *robot_world(double hz, const char *actuator) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_tick_rate(w, hz), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, actuator, "robot.act"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.act"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  return w;
}

static inline int ticks_for(double hz, double seconds) { return (int)ceil(seconds * hz - 1e-9); }

static inline morsim__body *robot_body(morsim_world *w) {
  morsim__object *r = morsim__world_find(w, "robot");
  ck_assert_ptr_nonnull(r);
  ck_assert_ptr_nonnull(r->body);
  return r->body;
}

static inline double robot_x(morsim_world *w) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  return p.x;
}

static inline double robot_speed(morsim_world *w) {
  double lin[3], ang[3];
  morsim__body_get_velocity(robot_body(w), lin, ang);
  return sqrt(lin[0] * lin[0] + lin[1] * lin[1]) + sqrt(ang[2] * ang[2]);
}

/* From now on nothing drives the robot: 0.2 s later it is where it comes
 * to rest (it does not move over the next second), less than 0.1 m
 * further on. */
static inline void assert_stops(morsim_world *w, double hz, const char *what) {
  double x0 = robot_x(w);
  ck_assert_int_eq(morsim_world_step(w, ticks_for(hz, 0.2)), 0);
  double x1 = robot_x(w);
  ck_assert_msg(fabs(x1 - x0) < 0.1, "%s at %g Hz: slid %.4f m in 0.2 s", what, hz, x1 - x0);
  ck_assert_int_eq(morsim_world_step(w, ticks_for(hz, 1.0)), 0);
  double x2 = robot_x(w), v = robot_speed(w);
  ck_assert_msg(fabs(x2 - x1) < 1e-4, "%s at %g Hz: still moving after 0.2 s: %.4f m more",
                what, hz, x2 - x1);
  ck_assert_msg(v < 1e-3, "%s at %g Hz: %.4f m/s after 1.2 s", what, hz, v);
}

static const double rates[] = {60, 10, 120};
#define NRATES ((int)(sizeof rates / sizeof rates[0]))
#endif /* US_ROBOT_FIXTURE */

#ifdef US_DISPATCH_FIXTURE
/* The services fixture (tests/unit/test_dispatch.c and the per-type files
 * of the types it drives): a started world of three robots, synchronous
 * requests through morsim_world_request(), async ones through
 * morsim__dispatch() with fake connection ids, and later answers caught by
 * a reply hook installed in the world's io table (after start, since net/
 * installs its own then). */
#include <stdint.h>

#include "core/buf.h"
#include "proto/request.h"
#include "services/services.h"
#include "world/world.h"

/* Stream port hints for the fixture (away from MORSE's 60000). */
#define POSE_PORT 47311
#define MOTION_PORT 47312

enum { C1 = 1001, C2 = 1002, C3 = 1003 };

typedef struct captured {
  uint64_t conn;
  char line[512];
} captured;

static captured cap[256];
static int ncap;
static void (*saved_reply)(void *, uint64_t, const char *, size_t);

static inline void capture_reply(void *ctx, uint64_t conn, const char *line, size_t len) {
  (void)ctx;
  ck_assert_int_lt(ncap, 256);
  cap[ncap].conn = conn;
  ck_assert_uint_lt(len, sizeof cap[ncap].line);
  memcpy(cap[ncap].line, line, len);
  cap[ncap].line[len] = '\0';
  ncap++;
}

/* Asserts the next captured answer. */
static int cap_seen;
#define EXPECT_CAPTURED(c, text)                                                           \
  do {                                                                                     \
    ck_assert_msg(cap_seen < ncap, "no answer captured, expected '%s' for %d", (text), (c)); \
    ck_assert_msg(cap[cap_seen].conn == (uint64_t)(c) && strcmp(cap[cap_seen].line, (text)) == 0, \
                  "captured '%s' for %llu, expected '%s' for %d", cap[cap_seen].line,       \
                  (unsigned long long)cap[cap_seen].conn, (text), (c));                     \
    cap_seen++;                                                                            \
  } while (0)

#define EXPECT_NOTHING_MORE() \
  ck_assert_msg(cap_seen == ncap, "unexpected answer '%s'", cap_seen < ncap ? cap[cap_seen].line : "")

static morsim_world *w;

static inline void build(morsim_world *wd) {
  morsim_pose p;
  ck_assert_int_eq(morsim_robot_add(wd, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add_service(wd, "robot"), 0);
  ck_assert_int_eq(morsim_component_add(wd, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add_stream(wd, "robot.pose", POSE_PORT), 0);
  ck_assert_int_eq(morsim_component_add_service(wd, "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add(wd, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_stream(wd, "robot.motion", MOTION_PORT), 0);
  ck_assert_int_eq(morsim_component_add_service(wd, "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add(wd, "Pose", "robot.bare"), 0);

  ck_assert_int_eq(morsim_robot_add(wd, "ATRV", "wpbot"), 0);
  p = (morsim_pose){0, 5, 0.10, 0, 0, 0};
  ck_assert_int_eq(morsim_object_set_pose(wd, "wpbot", &p), 0);
  ck_assert_int_eq(morsim_component_add(wd, "Waypoint", "wpbot.wp"), 0);
  ck_assert_int_eq(morsim_component_add_service(wd, "wpbot.wp"), 0);

  ck_assert_int_eq(morsim_robot_add(wd, "ATRV", "other"), 0);
  p = (morsim_pose){0, -5, 0.10, 0, 0, 0};
  ck_assert_int_eq(morsim_object_set_pose(wd, "other", &p), 0);
  ck_assert_int_eq(morsim_component_add(wd, "MotionVW", "other.motion"), 0);
}

static inline void install_capture(morsim_world *wd) {
  saved_reply = wd->io.reply;
  wd->io.reply = capture_reply;
  ncap = cap_seen = 0;
}

static inline void setup(void) {
  w = us_world_new(1);
  build(w);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_ptr_nonnull(w->io.reply); /* net/ installed its hook */
  install_capture(w);
}

static inline void teardown(void) {
  if (w) {
    w->io.reply = saved_reply;
    morsim_world_free(w);
    w = NULL;
  }
}

/* Dispatches one line from connection `conn`; returns its immediate answer
 * ("" when none). Static storage. */
static inline const char *disp(uint64_t conn, const char *line) {
  static char text[4096];
  morsim__request r;
  morsim__request_parse_line(line, strlen(line), &r);
  morsim__buf out = MORSIM__BUF_INIT;
  morsim__dispatch(w, conn, &r, &out);
  ck_assert_uint_lt(out.len, sizeof text);
  memcpy(text, out.data ? out.data : "", out.len);
  text[out.len] = '\0';
  morsim__buf_free(&out);
  return text;
}

#define DISP_EQ(conn, line, expected)                                                      \
  do {                                                                                     \
    const char *d_ = disp((conn), (line));                                                 \
    ck_assert_msg(strcmp(d_, (expected)) == 0, "%s\n  got      '%s'\n  expected '%s'", (line), d_, \
                  (expected));                                                             \
  } while (0)

static inline int starts(const char *s, const char *prefix) {
  return strncmp(s, prefix, strlen(prefix)) == 0;
}

static inline void step(int n) { ck_assert_int_eq(morsim_world_step(w, n), 0); }

static inline morsim_pose pose_of(const char *name) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, name, &p), 0);
  return p;
}

static inline int npending(void) {
  int n = 0;
  for (morsim__pending *p = w->pending; p; p = p->next) n++;
  return n;
}

/* Steps until `count` answers are captured or `max_ticks` pass; returns the
 * ticks stepped. */
static inline int step_until_captured(int count, int max_ticks) {
  int t = 0;
  while (ncap < count && t < max_ticks) {
    step(1);
    t++;
  }
  return t;
}
#endif /* US_DISPATCH_FIXTURE */

#endif
