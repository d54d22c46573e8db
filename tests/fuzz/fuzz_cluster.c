/*
 * fuzz_cluster: what another node of a cluster sends this one (lib/cluster/,
 * doc/cluster.md), straight into the layer's receive functions, without
 * DDS traffic: NodeState robot records (morsim__mirror_apply, with the peer
 * tick bookkeeping of cluster.c's take_states and the time gate after it),
 * Messages (requests, answers, closed, want, command: forward.c and
 * streams.c, dispatched by kind as take_messages does) and StreamLines
 * (morsim__streams_line), and fleets across nodes (lib/cluster/fleet.c:
 * FleetRecords samples, MSG_WANT and MSG_COMMAND naming a fleet stream, a
 * local client's fleet command line and reading).
 *
 * The world: nodes "a" (this one) and "b"; robots a0, a1 owned by a and b0,
 * b1 owned by b (ghosts here), each an ATRV with a Pose <r>.pose and a
 * MotionVW <r>.motion (both streamed) and a Waypoint <r>.wp; services on
 * everything; fleets "crew" (a0, a1, b0, b1: pose and motion) and "bees"
 * (b0, b1: pose and wp), their streams hidden from net/ at start as the
 * components' are. Its DDS side really starts (the forward hook and the answers
 * send real samples): on a private domain with a loopback-only Cyclone
 * configuration (CYCLONEDDS_URI, set in LLVMFuzzerInitialize: interface lo,
 * no multicast, no peers), so that the sends go nowhere. Nothing is ever
 * taken from DDS: the harness is the only source of inbound items. The
 * stream ports are not bound (the streams are hidden from net/ while the
 * world starts), only the service port, on port 0.
 *
 * Input: a sequence of up to 128 items, each an opcode byte and its
 * operands (a short input simply ends the sequence; see the readers below):
 *   0 NodeState from b: a tick (selector), an epoch, then robot records,
 *     either raw bytes or built from selectors (object index, kinematic,
 *     level or full form, special doubles: NaN, infinities, the world
 *     limit +- 1, ...),
 *     optionally cut short
 *   1 Message from b: kind (0-7: the six, and unknown ones), conn
 *     (selector: local clients 1-3, 0, remote-connection and view ids,
 *     raw), name (an object's, or raw bytes), text (raw bytes)
 *   2 StreamLine: component (an object's, or raw) and line
 *   3 a local client's request (conn 1-3): id, component, service and
 *     parameters from tables or raw, through morsim__dispatch (the forward
 *     hook for b's components)
 *   4 a local client disconnects (services and cluster, as net/conn.c)
 *   5 node b goes (what peer_gone does) or comes back
 *   6 1-4 ticks (morsim__world_tick: morsim_world_step refuses a node),
 *     each followed by morsim__cluster_after_tick (this node's state out,
 *     command lines and stream interest to b)
 *   7 a FleetRecords sample: node (b, a, unknown), fleet (crew, bees,
 *     unknown), tick (this one, older, newer, huge, raw), records (built
 *     by fleet_json: members' and unknown keys, objects, scalars, nested,
 *     huge, broken, cut short; or raw bytes)
 *   8 a local client's fleet command line (crew or bees, pick_text: with
 *     bit 0x20 of its selector a fleet_json line)
 *   9 which fleets a local client reads (bit 0 crew, bit 1 bees)
 *   (names: pick_name's 0xc6-0xcb are fleet streams, for MSG_WANT and
 *   MSG_COMMAND from b)
 *
 * Checked after every item: every robot's pose (ghosts and ours) finite
 * and within MORSIM__WORLD_LIMIT, rotations finite; a NodeState never
 * moves a robot this node owns; no actuator field NaN; the world ticks;
 * a local client never gets more answers than the requests it sent (an
 * answer from b for nothing pending here is not delivered twice); every
 * request forwarded to b is answered exactly once when b goes (FAILED,
 * naming it); the forwarded-request and remote-connection tables empty
 * once b has gone; a command line from b never larger than what b sent;
 * every fleet line published here (with b's members' records in it) one
 * JSON object {"timestamp": number, "robots": {member: object, ...}} with
 * one to nmembers records.
 * At the end b goes, then the world is freed (LeakSanitizer at exit).
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <unistd.h>

#include "cluster/internal.h"
#include "components/component.h"
#include "fuzz_common.h"
#include "physics/physics.h"
#include "proto/jsonin.h"
#include "services/services.h"
#include "world/fleet.h"

#define VIEW_CONN (1ull << 62) /* net/net.h's MORSIM__VIEW_CONN */
#define NCLIENTS 4             /* local connections 1..3 (0 unused) */

/* ------------------------------------------------------------ input */

typedef struct cursor {
  const uint8_t *p, *end;
} cursor;

static int more(const cursor *c) { return c->p < c->end; }

static unsigned u8(cursor *c) { return c->p < c->end ? *c->p++ : 0; }

static uint64_t raw64(cursor *c) {
  uint64_t v = 0;
  for (int i = 0; i < 8; i++) v |= (uint64_t)u8(c) << (8 * i);
  return v;
}

/* n bytes, or what is left. */
static const uint8_t *take(cursor *c, size_t *n) {
  size_t left = (size_t)(c->end - c->p);
  if (*n > left) *n = left;
  const uint8_t *r = c->p;
  c->p += *n;
  return r;
}

static size_t len16(cursor *c) {
  size_t lo = u8(c);
  return lo | (size_t)u8(c) << 8;
}

static const double SPECIAL[] = {0.0,     -0.0,    1.0,     -1.0,    0.5,          3.141592653589793,
                                 1e5,     -1e5,    100001., -100001., 1e300,       -1e300,
                                 INFINITY, -INFINITY, NAN,  5e-324,  1.7976931348623157e308,
                                 1e-300,  2.0,     10.0,    0.1,     -2.5};
#define NSPECIAL (sizeof SPECIAL / sizeof SPECIAL[0])

static double dbl(cursor *c) {
  unsigned s = u8(c);
  if (s == 255) {
    uint64_t bits = raw64(c);
    double d;
    memcpy(&d, &bits, 8);
    return d;
  }
  return SPECIAL[s % NSPECIAL];
}

/* ------------------------------------------------------------ world */

static const char *const ROBOTS[] = {"a0", "a1", "b0", "b1"};
/* Fleets (not objects: the object indexes above stay): "crew" of all four
 * (sensor pose, actuator motion: members on both nodes) and "bees" of b's
 * two (pose and wp: every member remote here). */
static const char *const BEES[] = {"b0", "b1"};
static const char *const FLEETS[] = {"crew", "bees", "nosuch", "crew.pose", ""};
static const char *const PARTS[][2] = {{"pose", "Pose"}, {"motion", "MotionVW"}, {"wp", "Waypoint"}};
static const char *const SERVICES[] = {"get_status",    "set_speed",      "goto",          "stop",
                                       "resume",        "get_properties", "get_local_data", "cancel",
                                       "get_configurations", "setdest", "set_property",  "nosuch"};
static const char *const PARAMS[] = {"",        "[]",        "[1.0, 0.5]", "[1, 2, 0]", "[5, 5, 0, 0.5, 1]",
                                     "[1e999]", "[NaN, 1]",  "[\"x\"]",    "{",         "[1, 2, 3, 4, 5, 6]"};

typedef struct harness {
  morsim_world *w;
  struct morsim__cluster *c;
  int node_b;
  void (*reply)(void *, uint64_t, const char *, size_t);
  void (*publish)(void *, morsim__object *, const char *, size_t);
  /* per local connection */
  uint64_t requests[NCLIENTS];  /* non-cancel requests sent */
  uint64_t answers[NCLIENTS];   /* answer lines it got */
  uint64_t failed_gone[NCLIENTS]; /* FAILED lines naming b as gone */
  unsigned fleet_read;            /* fleets (a bit per index) a local client reads */
  uint64_t fleet_lines;           /* fleet lines published here */
} harness;

static harness *g_h; /* for the io hooks */

static unsigned count_lines(const char *s, size_t n) {
  unsigned k = 0;
  for (size_t i = 0; i < n; i++) k += s[i] == '\n';
  return k;
}

static void h_reply(void *ctx, uint64_t conn, const char *line, size_t len) {
  harness *h = g_h;
  if (conn > 0 && conn < NCLIENTS) {
    h->answers[conn] += count_lines(line, len) ? count_lines(line, len) : 1;
    if (memmem(line, len, "node b is gone", 14)) h->failed_gone[conn]++;
  }
  h->reply(ctx, conn, line, len);
}

static void h_publish(void *ctx, morsim__object *o, const char *data, size_t len) {
  harness *h = g_h;
  /* What arrives for the readers here: whole lines of b's streamed objects. */
  if (morsim__object_remote(h->w, o))
    FUZZ_CHECK(o->stream && len && data[len - 1] == '\n', "%s: a stream line that is not whole", o->name);
  h->publish(ctx, o, data, len);
}

/* A local client reads fleet f's sensor stream (net/loop.c's hook). */
static int h_fleet_wanted(void *ctx, morsim__fleet *f) {
  (void)ctx;
  harness *h = g_h;
  for (int i = 0; i < h->w->nfleets && i < 32; i++)
    if (h->w->fleets[i] == f) return (h->fleet_read >> i) & 1;
  return 0;
}

/* Every fleet line published here, with the other node's members'
 * records in it: one JSON object {"timestamp": number, "robots": {member:
 * object, ...}} (as the library's reader takes it) and a '\n'. */
static void h_fleet_publish(void *ctx, morsim__fleet *f, const char *line, size_t len) {
  (void)ctx;
  harness *h = g_h;
  h->fleet_lines++;
  FUZZ_CHECK(len && line[len - 1] == '\n', "fleet %s: a line that is not whole", f->name);
  morsim__json_error jerr;
  cJSON *v = morsim__json_parse(line, len - 1, &jerr);
  FUZZ_CHECK(v && cJSON_IsObject(v), "fleet %s: a line that is not a JSON object: %.*s", f->name,
             (int)(len < 300 ? len : 300), line);
  const cJSON *ts = cJSON_GetObjectItemCaseSensitive(v, "timestamp");
  const cJSON *robots = cJSON_GetObjectItemCaseSensitive(v, "robots");
  FUZZ_CHECK(cJSON_IsNumber(ts) && cJSON_IsObject(robots), "fleet %s: no timestamp or robots", f->name);
  int n = 0;
  for (const cJSON *r = robots->child; r; r = r->next, n++) {
    int member = 0;
    for (int i = 0; i < f->nmembers; i++) member |= strcmp(f->robots[i]->name, r->string) == 0;
    FUZZ_CHECK(member && cJSON_IsObject(r), "fleet %s: record %s is not a member's object", f->name, r->string);
  }
  FUZZ_CHECK(n >= 1 && n <= f->nmembers, "fleet %s: %d records for %d members", f->name, n, f->nmembers);
  cJSON_Delete(v);
}

static morsim_world *cluster_world(void) {
  morsim_world *w = NULL;
  if (morsim_world_new(&w) < 0) return NULL;
  morsim_world_set_log_callback(w, fuzz_quiet_log, NULL);
  morsim_world_set_service_port(w, 0);
  morsim_world_set_relative_time(w, 1);
  morsim_world_set_time_strategy(w, MORSIM_TIME_FAST);
  int rc = morsim_world_set_cluster_node(w, "a");
  if (rc == 0) rc = morsim_world_set_cluster_rule(w, "a,b", NULL, 0);
  if (rc == 0) rc = morsim_world_set_cluster_domain(w, 200 + (int)(getpid() % 33));
  char name[32];
  for (int i = 0; i < 4 && rc == 0; i++) {
    rc |= morsim_robot_add(w, "ATRV", ROBOTS[i]);
    rc |= morsim_robot_set_node(w, ROBOTS[i], i < 2 ? "a" : "b");
    rc |= morsim_component_add_service(w, ROBOTS[i]);
    for (int k = 0; k < 3; k++) {
      snprintf(name, sizeof name, "%s.%s", ROBOTS[i], PARTS[k][0]);
      rc |= morsim_component_add(w, PARTS[k][1], name);
      rc |= morsim_component_add_service(w, name);
      if (k < 2) rc |= morsim_component_add_stream(w, name, 0);
    }
  }
  if (rc == 0) rc = morsim__fleet_add(w, "crew", NULL, 0, "*", "pose", "motion", 0, 0);
  if (rc == 0) rc = morsim__fleet_add(w, "bees", BEES, 2, NULL, "pose", "wp", 0, 0);
  if (rc == 0) {
    /* No stream listeners (nothing but the service port is bound by a
     * fuzzer): the streams, and the fleets' streams, are hidden from net/
     * while it starts (lib/cluster/ still sees the fleets). */
    int streamed[64] = {0};
    char *fleet_streams[4][2];
    for (int i = 0; i < w->nobjects && i < 64; i++) {
      streamed[i] = w->objects[i]->stream;
      w->objects[i]->stream = 0;
    }
    for (int i = 0; i < w->nfleets && i < 4; i++) {
      fleet_streams[i][0] = w->fleets[i]->sensor_stream;
      fleet_streams[i][1] = w->fleets[i]->actuator_stream;
      w->fleets[i]->sensor_stream = w->fleets[i]->actuator_stream = NULL;
    }
    rc = morsim_world_start(w);
    for (int i = 0; i < w->nobjects && i < 64; i++) w->objects[i]->stream = streamed[i];
    for (int i = 0; i < w->nfleets && i < 4; i++) {
      w->fleets[i]->sensor_stream = fleet_streams[i][0];
      w->fleets[i]->actuator_stream = fleet_streams[i][1];
    }
  }
  if (rc != 0 || !w->cluster_rt || w->nfleets != 2 || !w->cluster_rt->fleets) {
    fprintf(stderr, "fuzz: cannot start the cluster world: %s\n", morsim_world_errmsg(w));
    morsim_world_free(w);
    return NULL;
  }
  return w;
}

/* b is here: what take_states does on its first state. */
static void b_alive(harness *h) {
  h->c->peers[h->node_b].state = MORSIM__PEER_ALIVE;
  h->w->cluster_status->state[h->node_b] = MORSIM__NODE_ALIVE;
}

/* b has gone: what cluster.c's peer_gone does. Every request forwarded to
 * it gets its one FAILED answer. */
static void b_gone(harness *h) {
  struct morsim__cluster *c = h->c;
  if (c->peers[h->node_b].state != MORSIM__PEER_ALIVE) return;
  uint64_t pending[NCLIENTS] = {0}, before[NCLIENTS];
  for (int i = 0; i < c->nfwd; i++) {
    FUZZ_CHECK(c->fwd[i].node == h->node_b && c->fwd[i].conn > 0 && c->fwd[i].conn < NCLIENTS,
               "a forwarded request of conn %llu to node %d", (unsigned long long)c->fwd[i].conn,
               c->fwd[i].node);
    pending[c->fwd[i].conn]++;
  }
  memcpy(before, h->failed_gone, sizeof before);
  c->peers[h->node_b].state = MORSIM__PEER_GONE;
  h->w->cluster_status->state[h->node_b] = MORSIM__NODE_GONE;
  morsim__forward_node_gone(h->w, h->node_b);
  morsim__streams_node_gone(h->w, h->node_b);
  morsim__cfleets_node_gone(h->w, h->node_b);
  morsim__mirror_node_gone(h->w, h->node_b);
  FUZZ_CHECK(c->nfwd == 0, "%d forwarded requests left after b went", c->nfwd);
  FUZZ_CHECK(c->nrconns == 0, "%d of b's connections left after b went", c->nrconns);
  for (int k = 1; k < NCLIENTS; k++)
    FUZZ_CHECK(h->failed_gone[k] - before[k] == pending[k], "conn %d: %llu requests pending at b, %llu FAILED",
               k, (unsigned long long)pending[k], (unsigned long long)(h->failed_gone[k] - before[k]));
  for (int i = 0; i < h->w->nobjects; i++)
    FUZZ_CHECK(!(c->readers[i] & (1ull << h->node_b)), "b still reads %s", h->w->objects[i]->name);
}

/* --------------------------------------------------------- invariants */

static void check_world(harness *h) {
  morsim_world *w = h->w;
  for (int i = 0; i < w->nobjects; i++) {
    const morsim__object *o = w->objects[i];
    if (o->type->kind == MORSIM_KIND_ROBOT && o->body) {
      morsim__xform x;
      morsim__body_get_xform(o->body, &x);
      FUZZ_CHECK(morsim__physics_in_world(x.p), "%s at %g %g %g", o->name, x.p[0], x.p[1], x.p[2]);
      for (int k = 0; k < 9; k++) FUZZ_CHECK(isfinite(x.R[k]), "%s: rotation R[%d] = %g", o->name, k, x.R[k]);
      morsim_pose pose;
      FUZZ_CHECK(morsim_object_get_pose(w, o->name, &pose) == 0, "no pose for %s", o->name);
      FUZZ_CHECK(isfinite(pose.yaw) && isfinite(pose.pitch) && isfinite(pose.roll), "%s: angles %g %g %g",
                 o->name, pose.yaw, pose.pitch, pose.roll);
    }
    if (o->type->kind == MORSIM_KIND_ACTUATOR && !morsim__object_remote(w, o)) {
      for (int f = 0; f < o->type->nfields; f++) {
        const morsim__field *fd = &o->type->fields[f];
        if (fd->type != MORSIM__F_DOUBLE) continue;
        double d;
        memcpy(&d, (const char *)o->state + fd->offset, sizeof d);
        FUZZ_CHECK(!isnan(d), "%s.%s is NaN", o->name, fd->name);
      }
    }
  }
  for (int k = 1; k < NCLIENTS; k++)
    FUZZ_CHECK(h->answers[k] <= h->requests[k], "conn %d got %llu answers for %llu requests", k,
               (unsigned long long)h->answers[k], (unsigned long long)h->requests[k]);
  FUZZ_CHECK(h->c->nfwd >= 0 && h->c->nrconns >= 0, "negative table sizes");
  /* No fleet keeps b's records of a tick b is far from (fleet.c: one would
   * stay the newest for good). */
  uint64_t at = h->c->peers[h->node_b].tick, newest;
  for (int f = 0; f < w->nfleets; f++)
    if (morsim__cfleets_newest(w, f, h->node_b, &newest))
      FUZZ_CHECK(newest <= at || newest - at <= MORSIM__CFLEET_FAR_AHEAD,
                 "fleet %s keeps b's records of tick %llu, b at tick %llu", w->fleets[f]->name,
                 (unsigned long long)newest, (unsigned long long)at);
}

/* ------------------------------------------------------------- items */

static void item_state(harness *h, cursor *in) {
  morsim_world *w = h->w;
  morsim_dds_NodeState s = {0};
  s.node = (char *)"b";
  s.scene = h->c->scene;
  unsigned t = u8(in);
  switch (t % 6) {
    case 0: s.tick = w->ticks; break;
    case 1: s.tick = w->ticks + 1 + t / 6; break;
    case 2: s.tick = t / 6; break;
    case 3: s.tick = UINT64_MAX - t / 6; break;
    case 4: s.tick = (uint64_t)1 << 63; break;
    default: s.tick = raw64(in); break;
  }
  s.epoch = dbl(in);
  morsim__buf blob = MORSIM__BUF_INIT;
  unsigned mode = u8(in);
  if (mode & 1) { /* raw bytes */
    size_t n = len16(in) % 2048;
    const uint8_t *b = take(in, &n);
    morsim__buf_append(&blob, (const char *)b, n);
  } else { /* records from selectors */
    int nrec = 1 + (int)(mode >> 1) % 8;
    for (int r = 0; r < nrec && more(in); r++) {
      unsigned sel = u8(in);
      /* Selector: 0x80 level, 0x80 with 0x20 kinematic, else full; 0x40 a
       * raw index (whose own top bits then pick the form). */
      int is_kin = (sel & 0xa0) == 0xa0;
      uint32_t index = (uint32_t)(sel & (is_kin ? 0x1f : 0x3f)) % (uint32_t)(w->nobjects + 2);
      int is_level = (sel & 0x80) != 0 && !is_kin;
      if (sel & 0x40) {
        index = (uint32_t)raw64(in);
        is_kin = (index & 0x40000000u) != 0;
        is_level = !is_kin && (index & 0x80000000u) != 0;
      } else if (is_kin) {
        index |= 0x40000000u;
      } else if (is_level) {
        index |= 0x80000000u;
      }
      morsim__buf_append(&blob, (const char *)&index, 4);
      /* mirror.c's forms: kinematic (position, yaw, its cos and sin; the
       * body-frame velocity and yaw rate, all doubles), level (position,
       * cos and sin of the yaw; planar velocity and yaw rate) or full
       * (position, rotation; velocities). */
      int ndouble = is_kin ? 9 : is_level ? 5 : 12, nfloat = is_kin ? 0 : is_level ? 3 : 6;
      for (int k = 0; k < ndouble; k++) {
        double d = dbl(in);
        morsim__buf_append(&blob, (const char *)&d, 8);
      }
      for (int k = 0; k < nfloat; k++) {
        float f = (float)dbl(in);
        morsim__buf_append(&blob, (const char *)&f, 4);
      }
    }
    unsigned cut = u8(in);
    if (cut & 0x80 && blob.len) blob.len -= (cut & 0x7f) % (blob.len + 1);
  }
  FUZZ_CHECK(!blob.oom, "out of memory");
  /* An exact-size copy (ASan sees reads past it); DDS gives NULL for an
   * empty sequence. */
  uint8_t *bytes = blob.len ? malloc(blob.len) : NULL;
  if (blob.len) memcpy(bytes, blob.data, blob.len);
  morsim__buf_free(&blob);
  s.robots._buffer = bytes;
  s.robots._length = s.robots._maximum = (uint32_t)(bytes ? blob.len : 0);

  /* What take_states does with a state of the right scene. */
  morsim__peer *p = &h->c->peers[h->node_b];
  if (p->state != MORSIM__PEER_ALIVE) {
    b_alive(h);
    p->tick = 0;
  }
  if (s.tick >= p->tick) p->tick = s.tick;
  p->epoch = s.epoch;
  morsim__xform ours[8];
  int nours = 0;
  for (int i = 0; i < w->nobjects && nours < 8; i++) {
    morsim__object *o = w->objects[i];
    if (o->type->kind == MORSIM_KIND_ROBOT && o->body && !morsim__object_remote(w, o))
      morsim__body_get_xform(o->body, &ours[nours++]);
  }
  morsim__mirror_apply(w, h->node_b, &s);
  nours = 0;
  for (int i = 0; i < w->nobjects && nours < 8; i++) {
    morsim__object *o = w->objects[i];
    if (o->type->kind != MORSIM_KIND_ROBOT || !o->body || morsim__object_remote(w, o)) continue;
    morsim__xform x;
    morsim__body_get_xform(o->body, &x);
    FUZZ_CHECK(memcmp(&x, &ours[nours++], sizeof x) == 0, "b's state moved our %s", o->name);
  }
  free(bytes);
  h->w->cluster_status->tick[h->node_b] = p->tick;
  /* The time gate after it (joins on the first call). Its answer is not
   * checked: a peer's tick is whatever b says. */
  (void)morsim__cluster_ready(w);
}

/* A name: one of the objects', a few others, or raw bytes (NUL-free, as a
 * DDS string). Returns a malloc'd string. */
static char *pick_name(harness *h, cursor *in) {
  unsigned s = u8(in);
  const char *fixed = NULL;
  if (s < 0xc0) {
    fixed = h->w->objects[s % (unsigned)h->w->nobjects]->name;
  } else if (s < 0xd0) {
    static const char *const OTHER[] = {"",          "simulation", "time",        "a0.",
                                        "b0.pose.x", "B0.POSE",    "crew.pose",   "crew.motion",
                                        "bees.pose", "bees.wp",    "crew.wp",     "crew"};
    fixed = OTHER[s % 12];
  }
  if (fixed) return strdup(fixed);
  size_t n = u8(in) % 64;
  const uint8_t *b = take(in, &n);
  char *r = malloc(n + 1);
  for (size_t i = 0; i < n; i++) r[i] = b[i] ? (char)b[i] : '?';
  r[n] = '\0';
  return r;
}

/* A double as JSON text: finite ones in full, else as Python writes them
 * (NaN, Infinity: the library's reader takes them) or as C does (nan,
 * inf: JSON nobody takes). */
static void json_number(morsim__buf *b, double d, unsigned style) {
  if (isfinite(d)) morsim__buf_printf(b, "%.17g", d);
  else if (style & 1) morsim__buf_puts(b, isnan(d) ? "NaN" : d > 0 ? "Infinity" : "-Infinity");
  else morsim__buf_printf(b, "%g", d);
}

/* Fleet records, {"b0": {...}, ...}, built from selectors: a count, then
 * per record a key (a member's, unknown, empty, escaped, long) and a
 * value (a command's or a pose's object, a scalar, an array, an empty or
 * deeply nested object, a huge one), then a cut (a byte: 0x80 cuts the
 * text short) and a trailer (nothing, a newline, garbage, a second
 * object). Appends to b. */
static void fleet_json(cursor *in, morsim__buf *b) {
  static const char *const KEYS[] = {"a0", "a1", "b0", "b1", "zz", "", "b\\u0030", "\\\"b0", "b0 ", "B0",
                                     "a0.motion"};
  unsigned mode = u8(in);
  int nrec = (int)(mode % 8);
  size_t start = b->len;
  morsim__buf_putc(b, '{');
  for (int r = 0; r < nrec && more(in); r++) {
    unsigned k = u8(in), v = u8(in);
    if (r) morsim__buf_puts(b, (mode & 0x40) ? " ," : ", ");
    if (k >= 0xf0) { /* a long key */
      morsim__buf_putc(b, '"');
      for (unsigned i = 0; i < 300u * (k & 15); i++) morsim__buf_putc(b, 'b');
      morsim__buf_putc(b, '"');
    } else {
      morsim__buf_printf(b, "\"%s\"", KEYS[k % 11]);
    }
    morsim__buf_puts(b, (mode & 0x80) ? " : " : ": ");
    switch (v % 12) {
      case 0: case 1: /* a MotionVW command */
        morsim__buf_puts(b, "{\"v\": ");
        json_number(b, dbl(in), v >> 4);
        morsim__buf_puts(b, ", \"w\": ");
        json_number(b, dbl(in), v >> 5);
        morsim__buf_putc(b, '}');
        break;
      case 2: /* a Pose record */
        morsim__buf_puts(b, "{\"timestamp\": 1.5, \"x\": ");
        json_number(b, dbl(in), v >> 4);
        morsim__buf_puts(b, ", \"y\": 2, \"z\": 0, \"yaw\": 0, \"pitch\": 0, \"roll\": 0}");
        break;
      case 3: /* a Waypoint command */
        morsim__buf_puts(b, "{\"x\": 5, \"y\": 5, \"z\": 0, \"tolerance\": 0.5, \"speed\": ");
        json_number(b, dbl(in), v >> 4);
        morsim__buf_putc(b, '}');
        break;
      case 4: json_number(b, dbl(in), v >> 4); break;
      case 5: morsim__buf_puts(b, (v & 16) ? "\"str\\\"ing\"" : "[1, {\"v\": 2}]"); break;
      case 6: morsim__buf_puts(b, (v & 16) ? "{}" : "null"); break;
      case 7: { /* nested */
        unsigned depth = 1 + (v >> 4) * 40;
        for (unsigned i = 0; i < depth; i++) morsim__buf_puts(b, "{\"a\": ");
        morsim__buf_putc(b, '1');
        for (unsigned i = 0; i < depth; i++) morsim__buf_putc(b, '}');
        break;
      }
      case 8: { /* huge: up to 2 MiB, over MORSIM__FLEET_RECORD_MAX */
        size_t n = ((size_t)(v >> 4) + 1) << 17;
        morsim__buf_puts(b, "{\"v\": 1, \"pad\": \"");
        for (size_t i = 0; i < n; i++) morsim__buf_putc(b, 'p');
        morsim__buf_puts(b, "\"}");
        break;
      }
      case 9: morsim__buf_puts(b, (v & 16) ? "{\"v\": 1, \"w\": }" : "{\"v\" 1}"); break; /* broken */
      case 10: morsim__buf_puts(b, (v & 16) ? "{\"v\": 1, \"v\": 2}" : "{\"v\": \"\\u0000\"}"); break;
      default: morsim__buf_puts(b, "{\"v\": 0.5, \"w\": -0.25}"); break;
    }
  }
  morsim__buf_putc(b, '}');
  unsigned cut = u8(in);
  if ((cut & 0x80) && b->len > start) b->len -= (cut & 0x7f) % (b->len - start + 1);
  switch (u8(in) % 5) {
    case 1: morsim__buf_putc(b, '\n'); break;
    case 2: morsim__buf_puts(b, " x"); break;
    case 3: morsim__buf_puts(b, " {\"b0\": {}}"); break;
    case 4: morsim__buf_putc(b, '\0'); break;
    default: break;
  }
}

static uint64_t pick_conn(cursor *in) {
  unsigned s = u8(in);
  switch (s % 10) {
    case 0: return 0;
    case 1: case 2: case 3: return s % 10;
    case 4: return MORSIM__CLUSTER_CONN | 1;
    case 5: return MORSIM__CLUSTER_CONN | (s >> 4);
    case 6: return VIEW_CONN | 1;
    case 7: return UINT64_MAX;
    case 8: return s >> 4;
    default: return raw64(in);
  }
}

/* Text: raw bytes, or a request/answer line built from the tables. */
static uint8_t *pick_text(harness *h, cursor *in, size_t *len) {
  unsigned s = u8(in);
  morsim__buf b = MORSIM__BUF_INIT;
  if (s & 1) {
    size_t n = len16(in) % 4096;
    if (s & 2) n = n * 64; /* a huge one, of repeated bytes */
    size_t have = n > 4096 ? 1 : n;
    const uint8_t *r = take(in, &have);
    if (n > 4096) {
      char *big = malloc(n);
      FUZZ_CHECK(big, "out of memory");
      memset(big, have ? r[0] : 'x', n);
      morsim__buf_append(&b, big, n);
      free(big);
    } else {
      morsim__buf_append(&b, (const char *)r, have);
    }
  } else if (s & 0x20) { /* a fleet command line, or records */
    fleet_json(in, &b);
    if (s & 0x40) morsim__buf_putc(&b, '\n');
  } else {
    unsigned id = u8(in);
    morsim__buf_printf(&b, "%u", id % 16);
    if (s & 2) { /* an answer line */
      static const char *const ST[] = {" SUCCESS", " FAILED \"x\"", " PREEMPTED", " SUCCESS [1, 2]", ""};
      morsim__buf_puts(&b, ST[(s >> 2) % 5]);
    } else {
      char *name = pick_name(h, in);
      unsigned sv = u8(in), pr = u8(in);
      morsim__buf_printf(&b, " %s %s", name, (s & 4) ? "cancel" : SERVICES[sv % 12]);
      if (!(s & 4) && PARAMS[pr % 10][0]) morsim__buf_printf(&b, " %s", PARAMS[pr % 10]);
      free(name);
      if (s & 4) { /* "<id> cancel" */
        morsim__buf_clear(&b);
        morsim__buf_printf(&b, "%u cancel", id % 16);
      }
    }
    if (!(s & 8)) morsim__buf_putc(&b, '\n');
    if (s & 16 && b.len) { /* two lines */
      char *again = strdup(b.data);
      morsim__buf_puts(&b, again);
      free(again);
    }
  }
  FUZZ_CHECK(!b.oom, "out of memory");
  *len = b.len;
  uint8_t *t = b.len ? malloc(b.len) : NULL;
  if (t) memcpy(t, b.data, b.len);
  morsim__buf_free(&b);
  return t;
}

static void item_message(harness *h, cursor *in) {
  morsim_world *w = h->w;
  morsim_dds_Message m = {0};
  m.to = (char *)"a";
  m.from = (char *)"b";
  m.kind = u8(in) % 8;
  m.conn = pick_conn(in);
  char *name = pick_name(h, in);
  m.name = name;
  size_t len = 0;
  uint8_t *text = pick_text(h, in, &len);
  m.text._buffer = text;
  m.text._length = m.text._maximum = (uint32_t)len;
  morsim__object *target = morsim__world_find(w, name);
  size_t cmd_before = target && target->command ? target->command->len : 0;
  int cmd_new = target ? target->command_new : 0;
  switch (m.kind) {
    case MORSIM__MSG_REQUEST:
    case MORSIM__MSG_ANSWER:
    case MORSIM__MSG_CLOSED:
    case MORSIM__MSG_BROADCAST:
      morsim__forward_receive(w, h->node_b, &m);
      break;
    case MORSIM__MSG_WANT:
    case MORSIM__MSG_COMMAND:
      morsim__streams_receive(w, h->node_b, &m);
      break;
    default:
      break;
  }
  /* Only a command line changes an actuator's input, only one of ours
   * that has a stream, and to exactly what b sent. */
  size_t cmd_after = target && target->command ? target->command->len : 0;
  int changed = target && (target->command_new != cmd_new || cmd_after != cmd_before);
  if (changed && m.kind != MORSIM__MSG_REQUEST)
    FUZZ_CHECK(m.kind == MORSIM__MSG_COMMAND && target->type->kind == MORSIM_KIND_ACTUATOR &&
                   !morsim__object_remote(w, target) && target->stream && cmd_after == len,
               "message kind %u changed %s's input to %zu bytes (%zu sent)", (unsigned)m.kind, name,
               cmd_after, len);
  free(text);
  free(name);
}

static void item_line(harness *h, cursor *in) {
  morsim_dds_StreamLine l = {0};
  char *name = pick_name(h, in);
  l.component = name;
  l.tick = raw64(in);
  size_t len = 0;
  uint8_t *text = pick_text(h, in, &len);
  l.line._buffer = text;
  l.line._length = l.line._maximum = (uint32_t)len;
  morsim__streams_line(h->w, &l);
  free(text);
  free(name);
}

static void item_request(harness *h, cursor *in) {
  morsim_world *w = h->w;
  uint64_t conn = 1 + u8(in) % (NCLIENTS - 1);
  size_t len = 0;
  uint8_t *text = pick_text(h, in, &len);
  morsim__reqparser p;
  morsim__reqparser_init(&p, MORSIM__REQ_MAX_LINE);
  morsim__request req;
  if (morsim__reqparser_feed(&p, (const char *)text, len) == 0) {
    while (morsim__reqparser_next(&p, &req) == 1) {
      int cancel = req.kind == MORSIM__REQ_CANCEL;
      if (!cancel) h->requests[conn]++;
      morsim__object *o = req.kind == MORSIM__REQ_CALL ? morsim__world_findn(w, req.component, req.component_len) : NULL;
      int remote = o && morsim__object_remote(w, o);
      int nfwd = h->c->nfwd;
      uint64_t sent = w->cluster_status->messages_sent;
      morsim__buf out = MORSIM__BUF_INIT;
      morsim__dispatch(w, conn, &req, &out);
      unsigned lines = count_lines(out.data ? out.data : "", out.len);
      if (remote) {
        int forwarded = h->c->nfwd == nfwd + 1;
        FUZZ_CHECK((forwarded && lines == 0 && w->cluster_status->messages_sent == sent + 1) ||
                       (h->c->nfwd == nfwd && lines == 1),
                   "a request for b's %s: %d forwarded, %u lines", o->name, h->c->nfwd - nfwd, lines);
      }
      if (cancel) FUZZ_CHECK(h->c->nfwd == nfwd, "a cancel was remembered as a request");
      if (out.len) h_reply(w->io.ctx, conn, out.data, out.len);
      morsim__buf_free(&out);
    }
  }
  morsim__reqparser_free(&p);
  free(text);
}

/* A FleetRecords sample (what cluster.c's take_fleets hands fleet.c): a
 * node (b, this one, an unknown one), a fleet (ours, unknown, a stream's
 * name), a tick (as a NodeState's), records (built or raw bytes). */
static void item_fleet_records(harness *h, cursor *in) {
  morsim_world *w = h->w;
  static const char *const NODES[] = {"b", "b", "a", "c", ""};
  morsim_dds_FleetRecords s = {0};
  unsigned sel = u8(in);
  s.node = (char *)NODES[sel % 5];
  s.fleet = (char *)FLEETS[(sel / 5) % 5];
  unsigned t = u8(in);
  switch (t % 5) {
    case 0: s.tick = w->ticks; break;
    case 1: s.tick = w->ticks > t / 5 ? w->ticks - t / 5 : 0; break; /* older, out of order */
    case 2: s.tick = w->ticks + 1 + t / 5; break;
    case 3: s.tick = UINT64_MAX - t / 5; break;
    default: s.tick = raw64(in); break;
  }
  morsim__buf b = MORSIM__BUF_INIT;
  if (sel & 0x80) {
    size_t n = len16(in) % 4096;
    const uint8_t *r = take(in, &n);
    morsim__buf_append(&b, (const char *)r, n);
  } else {
    fleet_json(in, &b);
  }
  FUZZ_CHECK(!b.oom, "out of memory");
  uint8_t *bytes = b.len ? malloc(b.len) : NULL; /* exact size, for ASan */
  if (b.len) memcpy(bytes, b.data, b.len);
  s.records._buffer = bytes;
  s.records._length = s.records._maximum = (uint32_t)(bytes ? b.len : 0);
  morsim__buf_free(&b);
  morsim__cfleets_records(w, &s);
  free(bytes);
}

/* A local client's fleet command line (net/fleet.c's morsim__fleet_command):
 * the records for b's members go to b after the next tick. */
static void item_fleet_command(harness *h, cursor *in) {
  morsim__fleet *f = h->w->fleets[u8(in) % 2];
  size_t len = 0;
  uint8_t *text = pick_text(h, in, &len);
  (void)morsim__fleet_command(h->w, f, (const char *)(text ? (char *)text : ""), len);
  free(text);
}

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc, (void)argv;
  /* Loopback only, no multicast and no peers: this process's participant
   * discovers nobody, and nobody discovers it. */
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>"
         "</Interfaces><AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>none</ParticipantIndex></Discovery></Domain></CycloneDDS>",
         1);
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  harness h;
  memset(&h, 0, sizeof h);
  h.w = cluster_world();
  FUZZ_CHECK(h.w, "no world");
  g_h = &h;
  h.c = h.w->cluster_rt;
  h.node_b = morsim__cluster_node_index(h.w, "b");
  FUZZ_CHECK(h.node_b == 1 && h.w->cluster.self == 0, "nodes");
  h.reply = h.w->io.reply;
  h.publish = h.w->io.publish;
  h.w->io.reply = h_reply;
  h.w->io.publish = h_publish;
  h.w->io.fleet_wanted = h_fleet_wanted;
  h.w->io.fleet_publish = h_fleet_publish;
  b_alive(&h);

  cursor in = {data, data + size};
  int items = 0;
  while (more(&in) && items++ < 128) {
    unsigned op = u8(&in) % 10;
    switch (op) {
      case 0: item_state(&h, &in); break;
      case 1: item_message(&h, &in); break;
      case 2: item_line(&h, &in); break;
      case 3: item_request(&h, &in); break;
      case 4: {
        uint64_t conn = 1 + u8(&in) % (NCLIENTS - 1);
        morsim__services_conn_closed(h.w, conn);
        morsim__cluster_conn_closed(h.w, conn);
        for (int i = 0; i < h.c->nfwd; i++)
          FUZZ_CHECK(h.c->fwd[i].conn != conn, "a closed connection's request still pending");
        break;
      }
      case 5:
        if (h.c->peers[h.node_b].state == MORSIM__PEER_ALIVE) b_gone(&h);
        else b_alive(&h);
        break;
      case 7: item_fleet_records(&h, &in); break;
      case 8: item_fleet_command(&h, &in); break;
      case 9: h.fleet_read = u8(&in) & 3; break;
      case 6: {
        int n = 1 + (int)(u8(&in) % 4);
        for (int k = 0; k < n; k++) {
          uint64_t t = morsim_world_tick_count(h.w);
          /* What net/loop.c's tick does for a node (morsim_world_step
           * refuses a cluster's world): the tick, then its state out. */
          h.w->in_manual_step = 1;
          morsim__world_tick(h.w);
          h.w->in_manual_step = 0;
          FUZZ_CHECK(morsim_world_tick_count(h.w) == t + 1, "the world did not tick");
          morsim__cluster_after_tick(h.w);
        }
        break;
      }
    }
    check_world(&h);
  }
  b_alive(&h);
  b_gone(&h);
  check_world(&h);
  morsim_world_free(h.w);
  g_h = NULL;
  return 0;
}
