/* Fleets, the world side (world/fleet.h, doc/fleet-streams.md). */
#include "world/fleet.h"

#include <fnmatch.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "proto/jsonw.h"
#include "proto/request.h"
#include "world/passive.h"
#include "world/record.h"
#include "world/world.h"

static char *dup_or_null(const char *s) { return s ? strdup(s) : NULL; }

static char *join(const char *a, const char *b) {
  size_t la = strlen(a), lb = strlen(b);
  char *s = malloc(la + lb + 2);
  if (!s) return NULL;
  memcpy(s, a, la);
  s[la] = '.';
  memcpy(s + la + 1, b, lb + 1);
  return s;
}

static void fleet_free(morsim__fleet *f) {
  if (!f) return;
  free(f->name);
  free(f->sensor);
  free(f->actuator);
  free(f->sensor_stream);
  free(f->actuator_stream);
  free(f->robots);
  free(f->sensors);
  free(f->actuators);
  free(f->remote_rec);
  free(f->remote_len);
  morsim__buf_free(&f->line);
  free(f);
}

void morsim__fleets_truncate(morsim_world *w, int n) {
  while (w->nfleets > n) fleet_free(w->fleets[--w->nfleets]);
  if (w->nfleets == 0) {
    free(w->fleets);
    w->fleets = NULL;
    w->cap_fleets = 0;
  }
}

static int by_name(const void *a, const void *b) {
  const morsim__object *x = *(morsim__object *const *)a, *y = *(morsim__object *const *)b;
  return strcmp(x->name, y->name);
}

/* Names go into requests and JSON keys: two names that differ only in
 * bytes that are not UTF-8 would be written as the same key (U+FFFD). */
static int name_ok(const char *s) {
  if (!s || !*s) return 0;
  for (const unsigned char *p = (const unsigned char *)s; *p; p++)
    if (*p <= ' ' || *p == '.' || *p == '"' || *p == '\\' || *p == 0x7f) return 0;
  size_t bad_at;
  return morsim__utf8_valid(s, strlen(s), &bad_at);
}

/* The member's component `short_name` of that kind, or NULL. */
static morsim__object *member_part(morsim_world *w, morsim__object *robot, const char *short_name,
                                   morsim_kind kind) {
  char *full = join(robot->name, short_name);
  if (!full) return NULL;
  morsim__object *o = morsim__world_find(w, full);
  free(full);
  return o && o->robot == robot && o->type->kind == kind ? o : NULL;
}

morsim__fleet *morsim__fleet_find_stream(const morsim_world *w, const char *name, int *in) {
  for (int i = 0; i < w->nfleets; i++) {
    morsim__fleet *f = w->fleets[i];
    if (f->sensor_stream && strcmp(f->sensor_stream, name) == 0) {
      if (in) *in = 0;
      return f;
    }
    if (f->actuator_stream && strcmp(f->actuator_stream, name) == 0) {
      if (in) *in = 1;
      return f;
    }
  }
  return NULL;
}

static int fail_fleet(morsim_world *w, morsim__fleet *f, int err, const char *fmt, const char *a,
                      const char *b) {
  morsim__world_fail(w, err, fmt, a, b);
  fleet_free(f);
  return err;
}

int morsim__fleet_add(morsim_world *w, const char *name, const char *const *robots, int n,
                      const char *pattern, const char *sensor, const char *actuator,
                      int sensor_port, int actuator_port) {
  if (w->started) return morsim__world_fail(w, MORSIM_ESTATE, "add fleets before starting");
  if (!name_ok(name))
    return morsim__world_fail(w, MORSIM_ENAME,
                              "fleet '%s': a fleet name is valid UTF-8, not empty, and has no dots, spaces, "
                              "quotes or backslashes", name ? name : "");
  if (!sensor && !actuator)
    return morsim__world_fail(w, MORSIM_EINVAL, "fleet %s: give a sensor, an actuator or both", name);
  if ((sensor && !name_ok(sensor)) || (actuator && !name_ok(actuator)))
    return morsim__world_fail(w, MORSIM_EINVAL,
                              "fleet %s: sensor and actuator are short component names ('pose')", name);
  if (sensor_port < 0 || sensor_port > 65535 || actuator_port < 0 || actuator_port > 65535)
    return morsim__world_fail(w, MORSIM_ERANGE, "fleet %s: a port is from 0 to 65535", name);
  for (int i = 0; i < w->nfleets; i++)
    if (strcmp(w->fleets[i]->name, name) == 0)
      return morsim__world_fail(w, MORSIM_EEXIST, "fleet %s: there is already a fleet of that name", name);
  if (morsim__world_name_taken(w, name))
    return morsim__world_fail(w, MORSIM_EEXIST, "fleet %s: the name is an object's", name);

  morsim__fleet *f = calloc(1, sizeof *f);
  if (!f) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  f->name = strdup(name);
  f->sensor = dup_or_null(sensor);
  f->actuator = dup_or_null(actuator);
  f->sensor_stream = sensor ? join(name, sensor) : NULL;
  f->actuator_stream = actuator ? join(name, actuator) : NULL;
  f->sensor_port_hint = sensor_port;
  f->actuator_port_hint = actuator_port;
  if (!f->name || (sensor && (!f->sensor || !f->sensor_stream)) ||
      (actuator && (!f->actuator || !f->actuator_stream)))
    return fail_fleet(w, f, MORSIM_ENOMEM, "out of memory%s%s", "", "");
  const char *streams[2] = {f->sensor_stream, f->actuator_stream};
  for (int k = 0; k < 2; k++)
    if (streams[k] && (morsim__world_name_taken(w, streams[k]) || morsim__fleet_find_stream(w, streams[k], NULL)))
      return fail_fleet(w, f, MORSIM_EEXIST, "fleet %s: the stream name %s is taken", name, streams[k]);

  /* Members: the names given, or every robot the pattern matches. */
  int cap = pattern ? 0 : n;
  if (pattern)
    for (int i = 0; i < w->nobjects; i++)
      cap += w->objects[i]->type->kind == MORSIM_KIND_ROBOT &&
             fnmatch(pattern, w->objects[i]->name, 0) == 0;
  if (cap == 0)
    return fail_fleet(w, f, MORSIM_EINVAL, "fleet %s: no robot %s", name,
                      pattern ? "matches the pattern" : "given");
  f->robots = calloc((size_t)cap, sizeof *f->robots);
  f->sensors = sensor ? calloc((size_t)cap, sizeof *f->sensors) : NULL;
  f->actuators = actuator ? calloc((size_t)cap, sizeof *f->actuators) : NULL;
  if (!f->robots || (sensor && !f->sensors) || (actuator && !f->actuators))
    return fail_fleet(w, f, MORSIM_ENOMEM, "out of memory for fleet %s%s", name, "");
  if (pattern) {
    for (int i = 0; i < w->nobjects; i++)
      if (w->objects[i]->type->kind == MORSIM_KIND_ROBOT && fnmatch(pattern, w->objects[i]->name, 0) == 0)
        f->robots[f->nmembers++] = w->objects[i];
  } else {
    for (int i = 0; i < n; i++) {
      morsim__object *r = robots[i] ? morsim__world_find(w, robots[i]) : NULL;
      if (!r || r->type->kind != MORSIM_KIND_ROBOT)
        return fail_fleet(w, f, MORSIM_ENOENT, "fleet %s: no robot named '%s'", name,
                          robots[i] ? robots[i] : "(null)");
      f->robots[f->nmembers++] = r;
    }
  }
  qsort(f->robots, (size_t)f->nmembers, sizeof *f->robots, by_name);
  for (int i = 0; i < f->nmembers; i++) {
    morsim__object *r = f->robots[i];
    if (i > 0 && f->robots[i - 1] == r)
      return fail_fleet(w, f, MORSIM_EINVAL, "fleet %s: robot %s is listed twice", name, r->name);
    if (sensor && !(f->sensors[i] = member_part(w, r, sensor, MORSIM_KIND_SENSOR))) {
      morsim__world_fail(w, MORSIM_ENOENT, "fleet %s: robot %s has no sensor '%s'", name, r->name, sensor);
      fleet_free(f);
      return MORSIM_ENOENT;
    }
    if (actuator && !(f->actuators[i] = member_part(w, r, actuator, MORSIM_KIND_ACTUATOR))) {
      morsim__world_fail(w, MORSIM_ENOENT, "fleet %s: robot %s has no actuator '%s'", name, r->name,
                         actuator);
      fleet_free(f);
      return MORSIM_ENOENT;
    }
  }
  f->max_line = MORSIM__FLEET_LINE_BASE + (size_t)f->nmembers * MORSIM__FLEET_LINE_PER_MEMBER;

  if (w->nfleets == w->cap_fleets) {
    int c = w->cap_fleets ? w->cap_fleets * 2 : 4;
    morsim__fleet **fl = realloc(w->fleets, sizeof *fl * (size_t)c);
    if (!fl) return fail_fleet(w, f, MORSIM_ENOMEM, "out of memory%s%s", "", "");
    w->fleets = fl;
    w->cap_fleets = c;
  }
  w->fleets[w->nfleets++] = f;
  return 0;
}

/* --------------------------------------------------------------- output */

int morsim__fleet_encode(morsim__fleet *f, double now) {
  morsim__buf_clear(&f->line);
  morsim__jw jw;
  morsim__jw_init(&jw, &f->line);
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "timestamp");
  morsim__jw_double(&jw, now);
  morsim__jw_key(&jw, "robots");
  morsim__jw_object_begin(&jw);
  int count = 0;
  for (int i = 0; i < f->nmembers; i++) {
    const morsim__object *o = f->sensors[i];
    /* Published on this tick: due, active, and not skipped (run_sensor
     * sets the timestamp to now and puts the old one back on a skip). */
    if (f->remote_rec && f->remote_rec[i]) { /* another node's member: its owner's bytes */
      morsim__jw_key(&jw, f->robots[i]->name);
      morsim__jw_raw(&jw, f->remote_rec[i], f->remote_len[i]);
      count++;
      continue;
    }
    if (!o->active || o->timestamp != now) continue;
    morsim__jw_key(&jw, f->robots[i]->name);
    morsim__object_encode(o, &jw);
    count++;
  }
  morsim__jw_object_end(&jw);
  morsim__jw_object_end(&jw);
  morsim__buf_putc(&f->line, '\n');
  if (jw.error || f->line.oom) return -1;
  return count;
}

int morsim__fleet_encode_own(const morsim_world *w, const morsim__fleet *f, double now, morsim__buf *out) {
  morsim__buf_clear(out);
  morsim__jw jw;
  morsim__jw_init(&jw, out);
  morsim__jw_object_begin(&jw);
  int count = 0;
  for (int i = 0; i < f->nmembers; i++) {
    const morsim__object *o = f->sensors[i];
    if (morsim__object_remote(w, o) || !o->active || o->timestamp != now) continue;
    morsim__jw_key(&jw, f->robots[i]->name);
    morsim__object_encode(o, &jw);
    count++;
  }
  morsim__jw_object_end(&jw);
  if (jw.error || out->oom) return -1;
  return count;
}

void morsim__fleets_publish(morsim_world *w, double now) {
  int io = w->io.fleet_wanted && w->io.fleet_publish, recording = MORSIM__RECORDING(w);
  int shared = w->fleet_shared && w->fleet_share;
  if (!io && !recording && !shared) return;
  for (int i = 0; i < w->nfleets; i++) {
    morsim__fleet *f = w->fleets[i];
    if (!f->sensor) continue;
    /* Another node reads it: this node's members' records, for it (sent
     * even when empty: that node's line waits for this tick's). */
    if (shared && w->fleet_shared(w, f) && morsim__fleet_encode_own(w, f, now, &w->scratch) >= 0)
      w->fleet_share(w, f, w->scratch.data, w->scratch.len);
    /* A recording keeps every line, read or not (as a component's stream). */
    int wanted = io && w->io.fleet_wanted(w->io.ctx, f);
    if (!wanted && !recording) continue;
    if (w->fleet_remote) w->fleet_remote(w, f); /* the other nodes' members' records */
    if (morsim__fleet_encode(f, now) > 0) {
      if (recording) morsim__record_fleet(w, f, 0, f->line.data, f->line.len - 1);
      if (wanted) w->io.fleet_publish(w->io.ctx, f, f->line.data, f->line.len);
    }
    /* A one-off huge line does not stay allocated for ever. */
    if (f->line.cap > (64u << 20) && f->line.cap > 4 * f->line.len) morsim__buf_free(&f->line);
  }
}

/* ---------------------------------------------------------------- input */

static size_t skip_ws(const char *s, size_t len, size_t i) {
  while (i < len && (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r')) i++;
  return i;
}

/* The end of the string starting at s[i] == '"' (one past its closing
 * quote), or 0. */
static size_t string_end(const char *s, size_t len, size_t i) {
  for (i++; i < len; i++) {
    if (s[i] == '\\') {
      i++;
      continue;
    }
    if (s[i] == '"') return i + 1;
    if ((unsigned char)s[i] < 0x20) return 0;
  }
  return 0;
}

/* 1 when s[0..n) is a JSON scalar: a number, true, false, null, or the
 * NaN, Infinity and -Infinity Python's json writes (and the library's
 * reader takes). */
static int scalar_ok(const char *s, size_t n) {
  static const char *const words[] = {"true", "false", "null", "NaN", "Infinity", "-Infinity"};
  for (size_t k = 0; k < sizeof words / sizeof *words; k++)
    if (n == strlen(words[k]) && memcmp(s, words[k], n) == 0) return 1;
  size_t i = 0;
  if (i < n && s[i] == '-') i++;
  if (i < n && s[i] == '0') {
    i++;
  } else {
    if (i >= n || s[i] < '1' || s[i] > '9') return 0;
    while (i < n && s[i] >= '0' && s[i] <= '9') i++;
  }
  if (i < n && s[i] == '.') {
    if (++i >= n || s[i] < '0' || s[i] > '9') return 0;
    while (i < n && s[i] >= '0' && s[i] <= '9') i++;
  }
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    i++;
    if (i < n && (s[i] == '+' || s[i] == '-')) i++;
    if (i >= n || s[i] < '0' || s[i] > '9') return 0;
    while (i < n && s[i] >= '0' && s[i] <= '9') i++;
  }
  return i == n;
}

/* The end of the value starting at s[i] (one past it), or 0. Containers
 * are matched by counting brackets outside strings (no recursion: any
 * depth is bounded by the line; what is inside is the actuator's reader's
 * to check). Scalars run to the next delimiter and must be JSON's: a
 * line with `"r1": xyz` is not a JSON object and is skipped whole. */
static size_t value_end(const char *s, size_t len, size_t i) {
  if (i >= len) return 0;
  if (s[i] == '"') return string_end(s, len, i);
  if (s[i] == '{' || s[i] == '[') {
    size_t depth = 0;
    for (; i < len; i++) {
      char c = s[i];
      if (c == '"') {
        size_t e = string_end(s, len, i);
        if (!e) return 0;
        i = e - 1;
      } else if (c == '{' || c == '[') {
        depth++;
      } else if (c == '}' || c == ']') {
        if (--depth == 0) return i + 1;
      }
    }
    return 0;
  }
  size_t start = i;
  while (i < len && s[i] != ',' && s[i] != '}' && s[i] != ']' && s[i] != ' ' && s[i] != '\t' &&
         s[i] != '\n' && s[i] != '\r' && s[i] != '"' && s[i] != '{' && s[i] != '[' && s[i] != ':')
    i++;
  return i > start && scalar_ok(s + start, i - start) ? i : 0;
}

/* Undoes a key's escapes into key[0..cap); (size_t)-1 if it does not fit
 * or uses \u (robot names are plain text). */
static size_t unescape_key(const char *s, size_t len, char *key, size_t cap) {
  size_t k = 0;
  for (size_t i = 0; i < len; i++) {
    char c = s[i];
    if (c == '\\') {
      if (++i >= len) return (size_t)-1;
      switch (s[i]) {
        case '"': c = '"'; break;
        case '\\': c = '\\'; break;
        case '/': c = '/'; break;
        case 'b': c = '\b'; break;
        case 'f': c = '\f'; break;
        case 'n': c = '\n'; break;
        case 'r': c = '\r'; break;
        case 't': c = '\t'; break;
        default: return (size_t)-1;
      }
    }
    if (k >= cap) return (size_t)-1;
    key[k++] = c;
  }
  return k;
}

long morsim__fleet_scan(const char *s, size_t len, char *key, size_t keycap,
                        morsim__fleet_member_fn fn, void *ud, size_t *where) {
  size_t i = skip_ws(s, len, 0);
  long count = 0;
  if (i >= len || s[i] != '{') goto bad;
  i = skip_ws(s, len, i + 1);
  if (i < len && s[i] == '}') {
    i = skip_ws(s, len, i + 1);
    if (i != len) goto bad;
    return 0;
  }
  for (;;) {
    if (i >= len || s[i] != '"') goto bad;
    size_t kend = string_end(s, len, i);
    if (!kend) goto bad;
    size_t klen = unescape_key(s + i + 1, kend - i - 2, key, keycap);
    i = skip_ws(s, len, kend);
    if (i >= len || s[i] != ':') goto bad;
    i = skip_ws(s, len, i + 1);
    size_t vend = value_end(s, len, i);
    if (!vend) goto bad;
    fn(ud, key, klen, s + i, vend - i);
    count++;
    i = skip_ws(s, len, vend);
    if (i < len && s[i] == ',') {
      i = skip_ws(s, len, i + 1);
      continue;
    }
    if (i < len && s[i] == '}') break;
    goto bad;
  }
  i = skip_ws(s, len, i + 1);
  if (i != len) goto bad;
  return count;
bad:
  if (where) *where = i;
  return -1;
}

typedef struct name_key {
  const char *s;
  size_t n;
} name_key;

static int member_cmp(const void *k, const void *e) {
  const name_key *key = k;
  const char *name = (*(morsim__object *const *)e)->name;
  size_t nl = strlen(name);
  int c = memcmp(key->s, name, key->n < nl ? key->n : nl);
  if (c) return c;
  return key->n < nl ? -1 : key->n > nl ? 1 : 0;
}

int morsim__fleet_member_index(const morsim__fleet *f, const char *name, size_t len) {
  name_key k = {name, len};
  morsim__object *const *hit = bsearch(&k, f->robots, (size_t)f->nmembers, sizeof *f->robots, member_cmp);
  return hit ? (int)(hit - f->robots) : -1;
}

typedef struct take_ctx {
  morsim_world *w;
  morsim__fleet *f;
  int taken;
  int unknown, bad, big, gone;
  char first_unknown[64];
  char first_bad[64];
  char first_big[64];
  char first_gone[64];
  const char *gone_node; /* the node of the first record refused for it */
  int gone_unseen;       /* that node has not joined yet (else it is gone) */
} take_ctx;

static void note(char *dst, size_t cap, const char *s, size_t n) {
  if (dst[0]) return;
  size_t k = 0;
  for (size_t i = 0; i < n && k + 1 < cap; i++)
    dst[k++] = (s[i] >= ' ' && s[i] < 0x7f) ? s[i] : '?';
  dst[k] = 0;
  if (!k) snprintf(dst, cap, "%s", "(empty)");
}

static void take_member(void *ud, const char *key, size_t klen, const char *val, size_t vlen) {
  take_ctx *t = ud;
  morsim__fleet *f = t->f;
  int at = klen != (size_t)-1 ? morsim__fleet_member_index(f, key, klen) : -1;
  if (at < 0) {
    t->unknown++;
    note(t->first_unknown, sizeof t->first_unknown, key, klen == (size_t)-1 ? 0 : klen);
    return;
  }
  morsim__object *o = f->actuators[at];
  if (val[0] != '{') {
    t->bad++;
    note(t->first_bad, sizeof t->first_bad, key, klen);
    return;
  }
  if (vlen > MORSIM__FLEET_RECORD_MAX) { /* more than its own stream would take */
    t->big++;
    note(t->first_big, sizeof t->first_big, key, klen);
    return;
  }
  int remote = morsim__object_remote(t->w, o);
  if (remote) {
    /* Another node's member: its owner takes it (lib/cluster/ sends the
     * newest record of each such member after the tick); not when the
     * owner is gone. */
    const morsim_world *w = t->w;
    int node = w->cluster.owner[o->index];
    if (!w->cluster_status || w->cluster_status->state[node] != MORSIM__NODE_ALIVE) {
      t->gone++;
      if (!t->gone_node) {
        t->gone_node = w->cluster.nodes[node];
        t->gone_unseen = !w->cluster_status || w->cluster_status->state[node] == MORSIM__NODE_UNSEEN;
      }
      note(t->first_gone, sizeof t->first_gone, key, klen);
      return;
    }
  }
  /* As a line of the actuator's own stream: the newest wins and is merged
   * (and checked, with its own log line) on the actuator's next tick. */
  morsim__buf *cmd = morsim__object_command(o);
  if (!cmd) return; /* out of memory */
  morsim__buf_clear(cmd);
  morsim__buf_append(cmd, val, vlen);
  o->command_new = 1;
  if (remote) f->remote_commands = 1;
  t->taken++;
}

static void ignore_member(void *ud, const char *key, size_t klen, const char *val, size_t vlen) {
  (void)ud, (void)key, (void)klen, (void)val, (void)vlen;
}

/* Whether this warning of kind `q` is logged (morsim__fleet_warn); if so,
 * `more` says how many like it were not since the last that was. */
static int warn_due(const morsim_world *w, morsim__fleet_warn *q, char *more, size_t cap) {
  uint64_t per = w->tick_rate >= 1 ? (uint64_t)(w->tick_rate + 0.5) : 1;
  uint64_t second = w->ticks / per + 1;
  if (second != q->window) {
    q->window = second;
    q->logged = 0;
  }
  if (q->logged >= MORSIM__FLEET_WARN_BURST) {
    q->held++;
    return 0;
  }
  q->logged++;
  more[0] = 0;
  if (q->held)
    snprintf(more, cap, " (%llu more like it since the last logged were not logged)", (unsigned long long)q->held);
  else if (q->logged == MORSIM__FLEET_WARN_BURST)
    snprintf(more, cap, " (no more like it this simulated second: counted, not logged)");
  q->held = 0;
  return 1;
}

int morsim__fleet_command(morsim_world *w, morsim__fleet *f, const char *line, size_t len) {
  if (!f->actuator) return 0;
  take_ctx t;
  memset(&t, 0, sizeof t);
  t.w = w;
  t.f = f;
  char key[256];
  size_t where = 0;
  f->lines_in++;
  /* Recorded whole, as it came (a re-simulation feeds the same line). */
  if (MORSIM__RECORDING(w)) morsim__record_fleet(w, f, 1, line, len);
  /* The whole line is checked first: a broken line takes nothing. */
  long n = morsim__fleet_scan(line, len, key, sizeof key, ignore_member, NULL, &where);
  char more[80];
  if (n < 0) {
    if (warn_due(w, &f->warn[MORSIM__FLEET_WARN_LINE], more, sizeof more))
      morsim__log(w, MORSIM_LOG_WARNING,
                  "fleet %s: command line skipped: not a JSON object of robot names to records "
                  "(at byte %zu of %zu)%s",
                  f->actuator_stream, where, len, more);
    f->rejected_in++;
    return -1;
  }
  morsim__fleet_scan(line, len, key, sizeof key, take_member, &t, &where);
  f->records_in += (uint64_t)t.taken;
  f->rejected_in += (uint64_t)(t.unknown + t.bad + t.big + t.gone);
  if (t.unknown && warn_due(w, &f->warn[MORSIM__FLEET_WARN_UNKNOWN], more, sizeof more))
    morsim__log(w, MORSIM_LOG_WARNING,
                "fleet %s: %d record(s) for robots not in the fleet skipped (first: '%s')%s",
                f->actuator_stream, t.unknown, t.first_unknown, more);
  if (t.bad && warn_due(w, &f->warn[MORSIM__FLEET_WARN_BAD], more, sizeof more))
    morsim__log(w, MORSIM_LOG_WARNING,
                "fleet %s: %d record(s) that are not JSON objects skipped (first: robot '%s')%s",
                f->actuator_stream, t.bad, t.first_bad, more);
  if (t.big && warn_due(w, &f->warn[MORSIM__FLEET_WARN_BIG], more, sizeof more))
    morsim__log(w, MORSIM_LOG_WARNING, "fleet %s: %d record(s) over %u bytes skipped (first: robot '%s')%s",
                f->actuator_stream, t.big, MORSIM__FLEET_RECORD_MAX, t.first_big, more);
  if (t.gone && warn_due(w, &f->warn[MORSIM__FLEET_WARN_GONE], more, sizeof more))
    morsim__log(w, MORSIM_LOG_WARNING,
                "fleet %s: %d record(s) for robots of node %s, which %s, skipped (first: robot '%s')%s",
                f->actuator_stream, t.gone, t.gone_node, t.gone_unseen ? "has not joined yet" : "is gone",
                t.first_gone, more);
  return t.taken;
}

int morsim__fleet_take_lines(morsim_world *w, morsim__fleet *f, morsim__reqparser *p) {
  const char *line;
  size_t len;
  int r;
  /* Every line counts (each member keeps the last record it was sent), so
   * none is skipped for a newer one as on a component's stream. */
  while ((r = morsim__reqparser_next_line(p, &line, &len)) == 1) {
    if (len == 0) continue;
    morsim__fleet_command(w, f, line, len);
  }
  return r < 0 ? -1 : 0;
}
