/* Fleets across nodes (doc/cluster.md "Fleets", doc/fleet-streams.md).
 *
 * Every node binds every fleet's two streams (net/fleet.c), on the same
 * ports. The sensor side: while a client here reads fleet f's sensor
 * stream, this node tells the other nodes owning members of f (MSG_WANT,
 * named by the stream, as streams.c does for a component); each of them
 * then publishes, after every tick of its own, a FleetRecords sample with
 * its members' records of that tick (the JSON object of the line's
 * "robots"). Here the line of tick t carries this node's members of t and
 * the others' of their tick t - 1 (in lockstep the tick waits for that
 * sample; free time: the newest one). The command side: a record for
 * another node's member is kept as its actuator's newest command here
 * (world/fleet.c) and, after the tick, the newest of each such member goes
 * to its owner in one MSG_COMMAND per owner and fleet, a fleet command line
 * there (so the owner's warnings and recording are a local line's). */
#include <stdlib.h>
#include <string.h>

#include "cluster/internal.h"
#include "proto/jsonw.h"
#include "world/fleet.h"
#include "world/record.h"

#define SLOTS 2 /* FleetRecords kept per node and fleet: ticks t - 1 and t in lockstep */

typedef struct morsim__cslot {
  int valid;
  uint64_t tick;
  morsim__buf rec;
} morsim__cslot;

struct morsim__cfleet {
  uint64_t nodes;   /* the other nodes owning members (a bit per node) */
  uint64_t readers; /* (owner side) the nodes reading its sensor side */
  uint64_t told;    /* the nodes told that it is read here */
  uint64_t started; /* of those, the nodes whose records have come since */
  double waiting;   /* monotonic s since the tick waits for a node's records (0: not) */
  int said_broken;  /* a node's broken records were logged (once) */
  morsim__cslot slot[MORSIM__CLUSTER_MAX_NODES][SLOTS];
};

static int fleet_index(const morsim_world *w, const morsim__fleet *f) {
  for (int i = 0; i < w->nfleets; i++)
    if (w->fleets[i] == f) return i;
  return -1;
}

static void slots_clear(struct morsim__cfleet *cf, int node) {
  for (int k = 0; k < SLOTS; k++) {
    cf->slot[node][k].valid = 0;
    morsim__buf_free(&cf->slot[node][k].rec);
  }
}

/* ------------------------------------------------------- world hooks */

static int fleet_shared(morsim_world *w, morsim__fleet *f) {
  struct morsim__cluster *c = w->cluster_rt;
  int i = c ? fleet_index(w, f) : -1;
  return i >= 0 && c->fleets[i].readers != 0;
}

static void fleet_share(morsim_world *w, morsim__fleet *f, const char *records, size_t len) {
  struct morsim__cluster *c = w->cluster_rt;
  morsim_dds_FleetRecords s = {0};
  s.node = w->cluster.node;
  s.fleet = f->name;
  s.tick = w->ticks;
  s.records._buffer = (uint8_t *)records;
  s.records._length = s.records._maximum = (uint32_t)len;
  s.records._release = false;
  dds_return_t rc = dds_write(c->w_fleet, &s);
  if (rc < 0)
    morsim__log(w, MORSIM_LOG_WARNING, "cluster: fleet %s's records of tick %llu were not sent: %s", f->name,
                (unsigned long long)w->ticks, dds_strretcode(rc));
}

typedef struct scan_ctx {
  const morsim_world *w;
  morsim__fleet *f;
  int node;
} scan_ctx;

static void take_record(void *ud, const char *key, size_t klen, const char *val, size_t vlen) {
  scan_ctx *t = ud;
  morsim__fleet *f = t->f;
  if (klen == (size_t)-1 || val[0] != '{') return;
  int i = morsim__fleet_member_index(f, key, klen);
  if (i < 0 || t->w->cluster.owner[f->robots[i]->index] != t->node) return; /* not that node's member */
  f->remote_rec[i] = val;
  f->remote_len[i] = vlen;
}

/* The other nodes' members' records for the line of this tick (w->ticks):
 * per node, its newest sample of a tick before this one; in free time, if
 * there is none, its newest. */
static void fleet_remote(morsim_world *w, morsim__fleet *f) {
  struct morsim__cluster *c = w->cluster_rt;
  int fi = c && f->remote_rec ? fleet_index(w, f) : -1;
  if (fi < 0) return;
  memset(f->remote_rec, 0, sizeof *f->remote_rec * (size_t)f->nmembers);
  struct morsim__cfleet *cf = &c->fleets[fi];
  int free_time = w->cluster.time_mode == MORSIM_CLUSTER_FREE;
  for (int node = 0; node < w->cluster.nnodes; node++) {
    if (!(cf->nodes & (1ull << node)) || c->peers[node].state != MORSIM__PEER_ALIVE) continue;
    const morsim__cslot *best = NULL, *newest = NULL;
    for (int k = 0; k < SLOTS; k++) {
      const morsim__cslot *s = &cf->slot[node][k];
      if (!s->valid) continue;
      if (!newest || s->tick > newest->tick) newest = s;
      if (s->tick < w->ticks && (!best || s->tick > best->tick)) best = s;
    }
    if (!best && free_time) best = newest;
    if (!best || !best->rec.len) continue;
    char key[256];
    size_t where = 0;
    scan_ctx t = {w, f, node};
    morsim__fleet_scan(best->rec.data, best->rec.len, key, sizeof key, take_record, &t, &where);
  }
}

/* ------------------------------------------------------------ set-up */

int morsim__cfleets_init(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!w->nfleets) return 0;
  c->fleets = calloc((size_t)w->nfleets, sizeof *c->fleets);
  if (!c->fleets) return MORSIM_ENOMEM;
  for (int i = 0; i < w->nfleets; i++) {
    morsim__fleet *f = w->fleets[i];
    struct morsim__cfleet *cf = &c->fleets[i];
    for (int m = 0; m < f->nmembers; m++)
      if (morsim__object_remote(w, f->robots[m])) cf->nodes |= 1ull << w->cluster.owner[f->robots[m]->index];
    if (cf->nodes && f->sensor && !f->remote_rec) {
      f->remote_rec = calloc((size_t)f->nmembers, sizeof *f->remote_rec);
      f->remote_len = calloc((size_t)f->nmembers, sizeof *f->remote_len);
      if (!f->remote_rec || !f->remote_len) return MORSIM_ENOMEM;
    }
  }
  w->fleet_shared = fleet_shared;
  w->fleet_share = fleet_share;
  w->fleet_remote = fleet_remote;
  return 0;
}

void morsim__cfleets_free(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  w->fleet_shared = NULL;
  w->fleet_share = NULL;
  w->fleet_remote = NULL;
  if (!c->fleets) return;
  for (int i = 0; i < w->nfleets; i++) {
    for (int node = 0; node < MORSIM__CLUSTER_MAX_NODES; node++) slots_clear(&c->fleets[i], node);
    if (w->fleets[i]->remote_rec)
      memset(w->fleets[i]->remote_rec, 0, sizeof *w->fleets[i]->remote_rec * (size_t)w->fleets[i]->nmembers);
  }
  free(c->fleets);
  c->fleets = NULL;
}

/* ------------------------------------------------------ what arrives */

/* The end of a JSON string at s[i] == '"' (one past its quote), or 0: no
 * control byte, known escapes (\\u with four hex digits), UTF-8 that
 * Python's decoder takes (a line with anything else is not a JSON text). */
static size_t str_ok(const unsigned char *s, size_t len, size_t i) {
  for (i++; i < len;) {
    unsigned c = s[i];
    if (c == '"') return i + 1;
    if (c < 0x20) return 0;
    if (c == '\\') {
      if (++i >= len) return 0;
      if (s[i] == 'u') {
        for (int k = 1; k <= 4; k++) {
          unsigned h = i + (size_t)k < len ? s[i + (size_t)k] : 0;
          if (!((h >= '0' && h <= '9') || (h >= 'a' && h <= 'f') || (h >= 'A' && h <= 'F'))) return 0;
        }
        i += 5;
      } else if (strchr("\"\\/bfnrt", s[i]) && s[i]) {
        i++;
      } else {
        return 0;
      }
      continue;
    }
    if (c < 0x80) {
      i++;
      continue;
    }
    /* lead byte: how many continuation bytes, and the first one's range */
    size_t n = 0;
    unsigned lo = 0x80, hi = 0xbf;
    if (c >= 0xc2 && c <= 0xdf) n = 1;
    else if (c >= 0xe0 && c <= 0xef) n = 2, lo = c == 0xe0 ? 0xa0 : 0x80, hi = c == 0xed ? 0x9f : 0xbf;
    else if (c >= 0xf0 && c <= 0xf4) n = 3, lo = c == 0xf0 ? 0x90 : 0x80, hi = c == 0xf4 ? 0x8f : 0xbf;
    else return 0;
    if (i + n >= len || s[i + 1] < lo || s[i + 1] > hi) return 0;
    for (size_t k = 2; k <= n; k++)
      if (s[i + k] < 0x80 || s[i + k] > 0xbf) return 0;
    i += n + 1;
  }
  return 0;
}

static size_t ws(const unsigned char *s, size_t len, size_t i) {
  while (i < len && (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r')) i++;
  return i;
}

/* 1 when s[0..len) is one JSON value (with the NaN and Infinity of
 * Python's json, as the fleet scanner's scalars), containers at most
 * MORSIM__JW_MAX_DEPTH deep (the writer's bound: deeper is no
 * component's record). The fleet scanner matches a container's brackets
 * only: a command's record is its actuator's reader's to check, but a
 * node's sensor records go into the lines here as they are. */
static int value_ok(const char *text, size_t len) {
  const unsigned char *s = (const unsigned char *)text;
  char stack[MORSIM__JW_MAX_DEPTH]; /* '{' or '[' per open container */
  int depth = 0;
  size_t i = ws(s, len, 0);
  for (;;) {
    /* a value at s[i] */
    if (i >= len) return 0;
    if (s[i] == '{' || s[i] == '[') {
      if (depth == MORSIM__JW_MAX_DEPTH) return 0;
      stack[depth++] = (char)s[i];
      i = ws(s, len, i + 1);
      if (i < len && s[i] == (stack[depth - 1] == '{' ? '}' : ']')) {
        depth--;
        i++;
        goto after;
      }
      if (stack[depth - 1] == '[') continue;
      goto key;
    }
    if (s[i] == '"') {
      i = str_ok(s, len, i);
      if (!i) return 0;
    } else {
      static const char *const words[] = {"true", "false", "null", "NaN", "Infinity", "-Infinity"};
      size_t start = i, w = 0;
      for (; w < sizeof words / sizeof *words; w++) {
        size_t n = strlen(words[w]);
        if (len - i >= n && memcmp(s + i, words[w], n) == 0) {
          i += n;
          break;
        }
      }
      if (w == sizeof words / sizeof *words) { /* a number */
        if (i < len && s[i] == '-') i++;
        if (i < len && s[i] == '0') i++;
        else if (i < len && s[i] >= '1' && s[i] <= '9')
          while (i < len && s[i] >= '0' && s[i] <= '9') i++;
        else return 0;
        if (i < len && s[i] == '.') {
          if (++i >= len || s[i] < '0' || s[i] > '9') return 0;
          while (i < len && s[i] >= '0' && s[i] <= '9') i++;
        }
        if (i < len && (s[i] == 'e' || s[i] == 'E')) {
          if (++i < len && (s[i] == '+' || s[i] == '-')) i++;
          if (i >= len || s[i] < '0' || s[i] > '9') return 0;
          while (i < len && s[i] >= '0' && s[i] <= '9') i++;
        }
      }
      if (i == start) return 0;
    }
  after:
    /* after a value: the end, a comma or a container's close */
    for (;;) {
      i = ws(s, len, i);
      if (!depth) return i == len;
      if (i >= len) return 0;
      char open = stack[depth - 1];
      if (s[i] == (open == '{' ? '}' : ']')) {
        depth--;
        i++;
        continue;
      }
      if (s[i] != ',') return 0;
      i = ws(s, len, i + 1);
      if (open == '[') break; /* the next value */
      goto key;
    }
    continue;
  key:
    /* an object's "key": at s[i] */
    if (i >= len || s[i] != '"') return 0;
    i = str_ok(s, len, i);
    if (!i) return 0;
    i = ws(s, len, i);
    if (i >= len || s[i] != ':') return 0;
    i = ws(s, len, i + 1);
  }
}

/* Every value of a node's records one JSON value (value_ok); *ud counts
 * those that are not. */
static void check_record(void *ud, const char *key, size_t klen, const char *val, size_t vlen) {
  (void)key, (void)klen;
  if (!value_ok(val, vlen)) ++*(int *)ud;
}

void morsim__cfleets_records(morsim_world *w, const morsim_dds_FleetRecords *s) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!c->fleets) return;
  int node = morsim__cluster_node_index(w, s->node);
  if (node < 0 || node == w->cluster.self || c->peers[node].wrong_scene ||
      c->peers[node].state != MORSIM__PEER_ALIVE)
    return;
  int fi = -1;
  for (int i = 0; i < w->nfleets; i++)
    if (strcmp(w->fleets[i]->name, s->fleet) == 0) fi = i;
  if (fi < 0) return;
  struct morsim__cfleet *cf = &c->fleets[fi];
  if (!(cf->told & (1ull << node))) return; /* not read here (any more) */
  /* A tick far beyond the node's own newest state's is no tick it ran (a
   * broken or hostile peer): kept, it would stay the newest for good,
   * answer every lockstep wait and, in free time, fill every line. The
   * two topics' samples come in any order, hence the allowance. */
  if (s->tick > c->peers[node].tick && s->tick - c->peers[node].tick > MORSIM__CFLEET_FAR_AHEAD) {
    if (!cf->said_broken)
      morsim__log(w, MORSIM_LOG_WARNING, "cluster: fleet %s: node %s sent records of tick %llu, at tick %llu: "
                  "ignored", s->fleet, s->node, (unsigned long long)s->tick,
                  (unsigned long long)c->peers[node].tick);
    cf->said_broken = 1;
    return;
  }
  /* Replace the oldest (or an empty) slot. */
  morsim__cslot *slot = &cf->slot[node][0];
  for (int k = 0; k < SLOTS; k++) {
    morsim__cslot *x = &cf->slot[node][k];
    if (!x->valid) {
      slot = x;
      break;
    }
    if (x->tick < slot->tick) slot = x;
  }
  if (slot->valid && slot->tick > s->tick) return; /* older than both kept */
  /* Only a JSON object of names to values (the owner's encoder's): what is
   * not would make the lines here broken ones. */
  char key[256];
  size_t where = 0;
  int broken = 0; /* values that are not JSON (the scanner matches a container's brackets only) */
  if (morsim__fleet_scan((const char *)s->records._buffer, s->records._length, key, sizeof key, check_record,
                         &broken, &where) < 0 || broken) {
    if (!cf->said_broken) {
      if (broken)
        morsim__log(w, MORSIM_LOG_WARNING, "cluster: fleet %s: node %s sent records with %d values that are "
                    "not JSON: ignored", s->fleet, s->node, broken);
      else
        morsim__log(w, MORSIM_LOG_WARNING, "cluster: fleet %s: node %s sent records that are not a JSON object "
                    "(at byte %zu): ignored", s->fleet, s->node, where);
    }
    cf->said_broken = 1;
    return;
  }
  morsim__buf_clear(&slot->rec);
  morsim__buf_append(&slot->rec, (const char *)s->records._buffer, s->records._length);
  slot->valid = !slot->rec.oom;
  slot->tick = s->tick;
  cf->started |= 1ull << node;
}

int morsim__cfleets_newest(const morsim_world *w, int fi, int node, uint64_t *tick) {
  const struct morsim__cluster *c = w->cluster_rt;
  if (!c || !c->fleets || fi < 0 || fi >= w->nfleets || node < 0 || node >= w->cluster.nnodes) return 0;
  int any = 0;
  for (int k = 0; k < SLOTS; k++) {
    const morsim__cslot *x = &c->fleets[fi].slot[node][k];
    if (x->valid && (!any || x->tick > *tick)) *tick = x->tick;
    any |= x->valid;
  }
  return any;
}

/* MSG_WANT / MSG_COMMAND naming a fleet stream; 0 when `name` is none. */
int morsim__cfleets_receive(morsim_world *w, int from, const morsim_dds_Message *m) {
  struct morsim__cluster *c = w->cluster_rt;
  int in = 0;
  morsim__fleet *f = morsim__fleet_find_stream(w, m->name, &in);
  int fi = f && c->fleets ? fleet_index(w, f) : -1;
  if (fi < 0) return 0;
  if (m->kind == MORSIM__MSG_WANT && !in) {
    if (m->conn) c->fleets[fi].readers |= 1ull << from;
    else c->fleets[fi].readers &= ~(1ull << from);
  } else if (m->kind == MORSIM__MSG_COMMAND && in) {
    /* The newest records of this node's members, from a line another
     * node's client wrote: a command line here. */
    morsim__fleet_command(w, f, (const char *)m->text._buffer, m->text._length);
  }
  return 1;
}

void morsim__cfleets_node_gone(morsim_world *w, int node) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!c->fleets) return;
  uint64_t bit = 1ull << node;
  for (int i = 0; i < w->nfleets; i++) {
    struct morsim__cfleet *cf = &c->fleets[i];
    cf->readers &= ~bit;
    cf->told &= ~bit; /* told again when it comes back */
    cf->started &= ~bit;
    slots_clear(cf, node); /* its members leave the line */
  }
}

/* -------------------------------------------------------- after a tick */

static int read_here(morsim_world *w, morsim__fleet *f) {
  return f->sensor && ((w->io.fleet_wanted && w->io.fleet_wanted(w->io.ctx, f)) || MORSIM__RECORDING(w));
}

void morsim__cfleets_after_tick(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!c->fleets) return;
  morsim__buf batch = MORSIM__BUF_INIT;
  for (int i = 0; i < w->nfleets; i++) {
    morsim__fleet *f = w->fleets[i];
    struct morsim__cfleet *cf = &c->fleets[i];
    if (!cf->nodes) continue;
    /* The sensor side: tell the members' owners whether it is read here. */
    int want = read_here(w, f);
    for (int node = 0; node < w->cluster.nnodes; node++) {
      uint64_t bit = 1ull << node;
      if (!(cf->nodes & bit) || c->peers[node].state != MORSIM__PEER_ALIVE) continue;
      if (want == !!(cf->told & bit)) continue;
      if (morsim__cluster_send(w, node, MORSIM__MSG_WANT, (uint64_t)want, f->sensor_stream, "", 0) < 0)
        continue;
      if (want) {
        cf->told |= bit;
      } else {
        cf->told &= ~bit;
        slots_clear(cf, node);
      }
      cf->started &= ~bit;
    }
    /* The command side: the newest record of each other node's member. */
    if (!f->remote_commands) continue;
    f->remote_commands = 0;
    for (int node = 0; node < w->cluster.nnodes; node++) {
      if (!(cf->nodes & (1ull << node))) continue;
      int alive = c->peers[node].state == MORSIM__PEER_ALIVE;
      morsim__buf_clear(&batch);
      morsim__jw jw;
      morsim__jw_init(&jw, &batch);
      morsim__jw_object_begin(&jw);
      int n = 0;
      for (int m = 0; m < f->nmembers; m++) {
        morsim__object *o = f->actuators[m];
        if (!o->command_new || w->cluster.owner[o->index] != node) continue;
        o->command_new = 0;
        if (!alive || !o->command) continue;
        morsim__jw_key(&jw, f->robots[m]->name);
        morsim__jw_raw(&jw, o->command->data, o->command->len);
        n++;
      }
      morsim__jw_object_end(&jw);
      if (n && !jw.error && !batch.oom)
        morsim__cluster_send(w, node, MORSIM__MSG_COMMAND, 0, f->actuator_stream, batch.data, batch.len);
    }
  }
  morsim__buf_free(&batch);
}

/* Lockstep: the next tick (w->ticks + 1) waits for the records of tick
 * w->ticks of every node it reads a fleet from. A node that should send
 * and has not for a lease is asked again (its WANT may have been lost to
 * a restart in between), and the tick goes on meanwhile. */
int morsim__cfleets_ready(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!c->fleets || w->cluster.time_mode == MORSIM_CLUSTER_FREE) return 1;
  for (int i = 0; i < w->nfleets; i++) {
    struct morsim__cfleet *cf = &c->fleets[i];
    uint64_t wait = cf->told & cf->started;
    int ready = 1;
    for (int node = 0; wait && node < w->cluster.nnodes; node++) {
      if (!(wait & (1ull << node)) || c->peers[node].state != MORSIM__PEER_ALIVE) continue;
      int have = 0;
      for (int k = 0; k < SLOTS; k++)
        have |= cf->slot[node][k].valid && cf->slot[node][k].tick >= w->ticks;
      if (have) continue;
      double now = morsim__cluster_clock();
      if (!cf->waiting) cf->waiting = now;
      if (now - cf->waiting > w->cluster.lease) {
        morsim__log(w, MORSIM_LOG_WARNING,
                    "cluster: fleet %s: no records from node %s for %g s; asking again",
                    w->fleets[i]->name, w->cluster.nodes[node], w->cluster.lease);
        cf->told &= ~(1ull << node);
        cf->started &= ~(1ull << node);
        cf->waiting = 0;
        continue;
      }
      ready = 0;
    }
    if (!ready) return 0;
    cf->waiting = 0;
  }
  return 1;
}
