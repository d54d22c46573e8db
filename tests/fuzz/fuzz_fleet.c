/*
 * fuzz_fleet: a fleet's command stream (doc/fleet-streams.md), from bytes
 * to the members' actuators, and the fleet's aggregate sensor line.
 *
 * The world: robots r0, r1, r2 (ATRV with a Pose r<i>.pose and a MotionVW
 * r<i>.motion) in fleet "swarm" ("r*", sensor pose, actuator motion), and
 * w0, w1 (ATRV with a Pose and a Waypoint w<i>.wp) in fleet "wps"
 * (["w0", "w1"], sensor pose, actuator wp).
 *
 * Input: the chunking header of fuzz_common.h (15 as the limit: the
 * fleet's own production bound, f->max_line), then arbitrary bytes as a
 * writer of the command stream sends them. Two passes over the same
 * bytes, both into both fleets:
 *
 *  1. per line: the payload framed whole (morsim__reqparser_next_line) and
 *     each line handed to morsim__fleet_command. Checked: a refused line
 *     (-1) takes nothing, counts one rejection and logs one line; a taken
 *     line sets no more commands than it has records, each a JSON object's
 *     bytes, and anything skipped (unknown names, records that are not
 *     objects) is logged; a line that is a JSON object of members to
 *     objects (cJSON) is taken whole.
 *  2. production's path: the header's chunks through feed() or
 *     space()/commit() into a reqparser and morsim__fleet_take_lines (what
 *     net/fleet.c runs on every read), the world ticking after each read
 *     (up to 32 ticks an input). Checked: the fleet's counters (lines,
 *     records, rejections) are those of pass 1, an oversized line is
 *     refused at the same place, no actuator field is NaN, poses stay
 *     finite, the aggregate sensor line of each fleet is one JSON object
 *     {"timestamp", "robots"} with every member's record, and no command
 *     buffer holds more than the input.
 *
 * Ports: only the service port, on port 0. The fleets' own listeners are
 * not bound (the world starts with its fleets hidden from net/ for that
 * moment): the fuzzer calls the world-side functions net/fleet.c calls.
 */
#include <cjson/cJSON.h>
#include <math.h>

#include "components/component.h"
#include "fuzz_common.h"
#include "proto/jsonin.h"
#include "world/fleet.h"

typedef struct logbook {
  unsigned warnings;
  int fleet_lines; /* warnings that name a fleet stream */
} logbook;

static void count_log(void *ud, int level, const char *msg) {
  logbook *b = ud;
  if (level != MORSIM_LOG_WARNING) return;
  b->warnings++;
  if (strncmp(msg, "fleet ", 6) == 0) b->fleet_lines++;
}

static const char *const FLEET_ROBOTS[] = {"r0", "r1", "r2"};
static const char *const WP_ROBOTS[] = {"w0", "w1"};

static morsim_world *fleet_world(logbook *book) {
  morsim_world *w = NULL;
  if (morsim_world_new(&w) < 0) return NULL;
  morsim_world_set_log_callback(w, count_log, book);
  morsim_world_set_service_port(w, 0);
  morsim_world_set_relative_time(w, 1);
  morsim_world_set_time_strategy(w, MORSIM_TIME_FAST);
  char name[32];
  int rc = 0;
  for (int i = 0; i < 3 && rc == 0; i++) {
    rc |= morsim_robot_add(w, "ATRV", FLEET_ROBOTS[i]);
    snprintf(name, sizeof name, "%s.pose", FLEET_ROBOTS[i]);
    rc |= morsim_component_add(w, "Pose", name);
    snprintf(name, sizeof name, "%s.motion", FLEET_ROBOTS[i]);
    rc |= morsim_component_add(w, "MotionVW", name);
  }
  for (int i = 0; i < 2 && rc == 0; i++) {
    rc |= morsim_robot_add(w, "ATRV", WP_ROBOTS[i]);
    snprintf(name, sizeof name, "%s.pose", WP_ROBOTS[i]);
    rc |= morsim_component_add(w, "Pose", name);
    snprintf(name, sizeof name, "%s.wp", WP_ROBOTS[i]);
    rc |= morsim_component_add(w, "Waypoint", name);
  }
  if (rc == 0) rc = morsim__fleet_add(w, "swarm", NULL, 0, "r*", "pose", "motion", 0, 0);
  if (rc == 0) rc = morsim__fleet_add(w, "wps", WP_ROBOTS, 2, NULL, "pose", "wp", 0, 0);
  if (rc == 0) {
    /* No listener for the fleet streams (nothing but the service port is
     * bound by a fuzzer): hidden from net/ while it starts. */
    int nf = w->nfleets;
    w->nfleets = 0;
    rc = morsim_world_start(w);
    w->nfleets = nf;
  }
  if (rc != 0) {
    fprintf(stderr, "fuzz: cannot build the fleet world: %s\n", morsim_world_errmsg(w));
    morsim_world_free(w);
    return NULL;
  }
  return w;
}

/* The record a fleet line is checked against: parsed as the library's
 * reader does (Python's NaN/Infinity taken). 1: a JSON object whose every
 * key is a member's name written plainly (no backslash) and every value an
 * object; 0 otherwise. *nkeys: its number of members (0 if not an object). */
static int plain_member_object(const morsim__fleet *f, const char *line, size_t len, size_t *nkeys) {
  morsim__json_error jerr;
  *nkeys = 0;
  cJSON *v = morsim__json_parse(line, len, &jerr);
  int ok = v && cJSON_IsObject(v);
  if (ok && memchr(line, '\\', len)) ok = 0;
  for (const cJSON *c = ok ? v->child : NULL; c; c = c->next) {
    (*nkeys)++;
    int member = 0;
    for (int i = 0; i < f->nmembers; i++) member |= strcmp(f->robots[i]->name, c->string) == 0;
    if (!member || !cJSON_IsObject(c)) ok = 0;
  }
  cJSON_Delete(v);
  return ok;
}

/* The scanner's values, checked: a scalar is one JSON value as the
 * library's reader takes it; a string or container at least starts and
 * ends as one. */
static void check_value(void *ud, const char *key, size_t klen, const char *val, size_t vlen) {
  (void)ud, (void)key, (void)klen;
  FUZZ_CHECK(vlen > 0, "an empty value");
  char c = val[0], e = val[vlen - 1];
  if (c == '{' || c == '[') {
    FUZZ_CHECK(e == '}' || e == ']', "a container value ends with %c", e);
  } else if (c == '"') {
    FUZZ_CHECK(vlen >= 2 && e == '"', "a string value ends with %c", e);
  } else {
    morsim__json_error jerr;
    cJSON *v = morsim__json_parse(val, vlen, &jerr);
    FUZZ_CHECK(v && !cJSON_IsObject(v) && !cJSON_IsArray(v) && !cJSON_IsString(v),
               "the scanner took '%.*s' as a scalar", (int)(vlen < 80 ? vlen : 80), val);
    cJSON_Delete(v);
  }
}

static void one_line(morsim_world *w, logbook *book, morsim__fleet *f, const char *line, size_t len) {
  for (int i = 0; i < f->nmembers; i++) f->actuators[i]->command_new = 0;
  uint64_t lines0 = f->lines_in, rec0 = f->records_in, rej0 = f->rejected_in;
  int logs0 = book->fleet_lines;
  /* Warnings are rate-limited (fleet.h): one not logged is counted. */
  uint64_t held0[MORSIM__FLEET_WARNS];
  for (int k = 0; k < MORSIM__FLEET_WARNS; k++) held0[k] = f->warn[k].held;
  int rc = morsim__fleet_command(w, f, line, len);
  int set = 0;
  for (int i = 0; i < f->nmembers; i++) {
    const morsim__object *o = f->actuators[i];
    if (!o->command_new) continue;
    set++;
    FUZZ_CHECK(o->command->len >= 2 && o->command->len <= len && o->command->len <= MORSIM__FLEET_RECORD_MAX &&
                   o->command->data[0] == '{',
               "%s: a command of %zu bytes that is not an object's", o->name, o->command->len);
    FUZZ_CHECK(o->command->data[o->command->len - 1] == '}' || o->command->data[o->command->len - 1] == ']',
               "%s: a command that does not end a container", o->name);
  }
  FUZZ_CHECK(f->lines_in == lines0 + 1, "a line not counted");
  size_t nkeys = 0;
  int plain = plain_member_object(f, line, len, &nkeys);
  if (rc < 0) {
    FUZZ_CHECK(rc == -1, "fleet_command returned %d", rc);
    FUZZ_CHECK(set == 0, "a refused line set %d commands", set);
    FUZZ_CHECK(f->records_in == rec0 && f->rejected_in == rej0 + 1, "a refused line's counters");
    int counted = f->warn[MORSIM__FLEET_WARN_LINE].held == held0[MORSIM__FLEET_WARN_LINE] + 1;
    FUZZ_CHECK(book->fleet_lines == logs0 + !counted, "a refused line logged %d lines (counted: %d)",
               book->fleet_lines - logs0, counted);
    /* The scanner is laxer than JSON (values only delimited), never
     * stricter: a JSON object is never refused whole. */
    morsim__json_error jerr;
    cJSON *v = morsim__json_parse(line, len, &jerr);
    int obj = v && cJSON_IsObject(v);
    cJSON_Delete(v);
    FUZZ_CHECK(!obj, "a JSON object was refused whole: %.*s", (int)(len < 200 ? len : 200), line);
    return;
  }
  FUZZ_CHECK(set <= rc, "%d commands set by %d records", set, rc);
  char key[256];
  size_t where = 0;
  long scanned = morsim__fleet_scan(line, len, key, sizeof key, check_value, NULL, &where);
  FUZZ_CHECK(scanned >= rc, "the scanner counts fewer members than were taken");
  FUZZ_CHECK(f->records_in == rec0 + (uint64_t)rc, "records counted");
  if (f->rejected_in > rej0) {
    int counted = 0;
    for (int k = 0; k < MORSIM__FLEET_WARNS; k++) counted |= f->warn[k].held > held0[k];
    FUZZ_CHECK(book->fleet_lines > logs0 || counted, "%llu records skipped, neither logged nor counted",
               (unsigned long long)(f->rejected_in - rej0));
  }
  FUZZ_CHECK(book->fleet_lines - logs0 <= 3, "one line logged %d lines", book->fleet_lines - logs0);
  /* The reader keeps the last of duplicate keys (as json.loads): each
   * distinct member gets a command, every duplicate is taken in turn, so
   * only a shadowed duplicate ({"r1": 5, "r1": {...}}) may be refused. */
  if (plain)
    FUZZ_CHECK((size_t)set == nkeys && (size_t)rc >= nkeys &&
                   f->rejected_in - rej0 <= (uint64_t)scanned - nkeys,
               "a line of %zu member records (%ld scanned) took %d, set %d, refused %llu", nkeys, scanned, rc,
               set, (unsigned long long)(f->rejected_in - rej0));
}

static void check_actuators(const morsim__fleet *f) {
  for (int m = 0; m < f->nmembers; m++) {
    const morsim__object *o = f->actuators[m];
    for (int i = 0; i < o->type->nfields; i++) {
      const morsim__field *fd = &o->type->fields[i];
      if (fd->type != MORSIM__F_DOUBLE) continue;
      double d;
      memcpy(&d, (const char *)o->state + fd->offset, sizeof d);
      FUZZ_CHECK(!isnan(d), "%s.%s is NaN", o->name, fd->name);
    }
  }
}

/* The fleet's aggregate sensor line as the sensor stream would send it
 * after this tick: one JSON object, every member present (their Poses
 * publish on every tick). */
static void check_sensor_line(morsim_world *w, morsim__fleet *f) {
  (void)w;
  const morsim__object *s0 = f->sensors[0];
  int n = morsim__fleet_encode(f, s0->timestamp);
  FUZZ_CHECK(n == f->nmembers, "fleet %s line has %d of %d members", f->name, n, f->nmembers);
  FUZZ_CHECK(f->line.len > 1 && f->line.data[f->line.len - 1] == '\n' &&
                 memchr(f->line.data, '\n', f->line.len - 1) == NULL,
             "fleet %s: not one line", f->name);
  morsim__json_error jerr;
  cJSON *v = morsim__json_parse(f->line.data, f->line.len - 1, &jerr);
  FUZZ_CHECK(v && cJSON_IsObject(v), "fleet %s line is not a JSON object: %s", f->name, f->line.data);
  const cJSON *robots = cJSON_GetObjectItemCaseSensitive(v, "robots");
  FUZZ_CHECK(cJSON_IsNumber(cJSON_GetObjectItemCaseSensitive(v, "timestamp")) && cJSON_IsObject(robots),
             "fleet %s line: %s", f->name, f->line.data);
  for (int i = 0; i < f->nmembers; i++) {
    const cJSON *r = cJSON_GetObjectItemCaseSensitive(robots, f->robots[i]->name);
    FUZZ_CHECK(cJSON_IsObject(r), "fleet %s line without %s", f->name, f->robots[i]->name);
    for (const cJSON *c = r->child; c; c = c->next)
      if (cJSON_IsNumber(c)) FUZZ_CHECK(isfinite(c->valuedouble), "%s.%s not finite", f->robots[i]->name, c->string);
  }
  cJSON_Delete(v);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fuzz_chunks c;
  if (fuzz_chunks_parse(data, size, 0, &c) < 0) return 0;
  logbook book = {0, 0};
  morsim_world *w = fleet_world(&book);
  FUZZ_CHECK(w, "no world");
  morsim__fleet *fleets[2] = {w->fleets[0], w->fleets[1]};
  if (!c.max_line) c.max_line = fleets[0]->max_line; /* 15: production's bound */

  /* Pass 1: line by line. */
  long refused_at[2] = {-1, -1};
  uint64_t counts[2][3];
  for (int k = 0; k < 2; k++) {
    morsim__reqparser p;
    morsim__reqparser_init(&p, c.max_line);
    FUZZ_CHECK(morsim__reqparser_feed(&p, (const char *)c.payload, c.payload_len) == 0, "feed");
    const char *line;
    size_t len;
    int r;
    long nlines = 0;
    while ((r = morsim__reqparser_next_line(&p, &line, &len)) == 1) {
      FUZZ_CHECK(len <= c.max_line, "a line of %zu bytes passed a %zu limit", len, c.max_line);
      nlines++;
      if (len) one_line(w, &book, fleets[k], line, len);
    }
    if (r < 0) refused_at[k] = nlines;
    morsim__reqparser_free(&p);
    counts[k][0] = fleets[k]->lines_in;
    counts[k][1] = fleets[k]->records_in;
    counts[k][2] = fleets[k]->rejected_in;
    fleets[k]->lines_in = fleets[k]->records_in = fleets[k]->rejected_in = 0;
  }

  /* Pass 2: production's path, in the header's chunks, ticking. */
  morsim__reqparser p[2];
  int refused[2] = {0, 0};
  for (int k = 0; k < 2; k++) morsim__reqparser_init(&p[k], c.max_line);
  size_t off = 0, chunk = 0;
  int ticks_left = 32;
  do {
    size_t n = c.payload_len - off;
    if (c.nsizes) {
      size_t want = c.sizes[chunk++ % c.nsizes];
      if (want < n) n = want;
    }
    for (int k = 0; k < 2; k++) {
      if (refused[k]) continue;
      fuzz_feed(&p[k], &c, c.payload + off, n);
      if (morsim__fleet_take_lines(w, fleets[k], &p[k]) < 0) {
        refused[k] = 1; /* net/fleet.c closes that writer */
        continue;
      }
      morsim__reqparser_compact(&p[k]);
    }
    off += n;
    if (ticks_left > 0) {
      ticks_left--;
      uint64_t t = morsim_world_tick_count(w);
      FUZZ_CHECK(morsim_world_step(w, 1) == 0, "step failed: %s", morsim_world_errmsg(w));
      FUZZ_CHECK(morsim_world_tick_count(w) == t + 1, "the world did not tick");
      for (int k = 0; k < 2; k++) check_actuators(fleets[k]);
    }
  } while (off < c.payload_len && !(refused[0] && refused[1]));
  for (int k = 0; k < 2; k++) morsim__reqparser_free(&p[k]);

  FUZZ_CHECK(morsim_world_step(w, 2) == 0, "step failed: %s", morsim_world_errmsg(w));
  for (int k = 0; k < 2; k++) {
    morsim__fleet *f = fleets[k];
    FUZZ_CHECK((refused_at[k] >= 0) == refused[k], "fleet %s: refused whole %ld, chunked %d", f->name,
               refused_at[k], refused[k]);
    FUZZ_CHECK(f->lines_in == counts[k][0] && f->records_in == counts[k][1] && f->rejected_in == counts[k][2],
               "fleet %s: chunked counters %llu/%llu/%llu, line by line %llu/%llu/%llu", f->name,
               (unsigned long long)f->lines_in, (unsigned long long)f->records_in,
               (unsigned long long)f->rejected_in, (unsigned long long)counts[k][0],
               (unsigned long long)counts[k][1], (unsigned long long)counts[k][2]);
    check_actuators(f);
    check_sensor_line(w, f);
    for (int i = 0; i < f->nmembers; i++) {
      size_t held = f->actuators[i]->command ? f->actuators[i]->command->len : 0;
      FUZZ_CHECK(held <= c.payload_len, "%s holds %zu bytes of %zu", f->actuators[i]->name, held,
                 c.payload_len);
      morsim_pose pose;
      FUZZ_CHECK(morsim_object_get_pose(w, f->robots[i]->name, &pose) == 0, "no pose");
      FUZZ_CHECK(isfinite(pose.x) && isfinite(pose.y) && isfinite(pose.z), "%s pose not finite: %g %g %g",
                 f->robots[i]->name, pose.x, pose.y, pose.z);
    }
  }
  morsim_world_free(w);
  return 0;
}
