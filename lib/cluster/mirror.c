/* Robot states out (this node's robots) and ghosts in (the others'). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cluster/internal.h"

/* The robots' records in NodeState.robots, packed, little-endian (every
 * platform Debian builds morsim for that runs a cluster is). A record
 * starts with the robot's object index (the scene is the same on every
 * node: the scene hash says so); its top bit says which of two forms
 * follows:
 * - full (bit clear): position (3 doubles), rotation matrix (9 doubles),
 *   linear and angular velocity (3 + 3 floats): 124 bytes;
 * - level (bit set), for a robot that is upright with a rotation about z
 *   only, as kinematic robots always are: position (3 doubles), the
 *   rotation's cos and sin of the yaw (R[0] and R[3], 2 doubles: no
 *   trigonometry either side), the planar velocity and the yaw rate (3
 *   floats): 56 bytes.
 * Only robots that moved since the last state are sent, and every
 * KEYFRAME_TICKS all of them, so that a node that missed a state (or
 * joined late) is whole again within that many ticks. */
#define FULL_SIZE (4 + 12 * 8 + 6 * 4)
#define LEVEL_SIZE (4 + 5 * 8 + 3 * 4)
#define LEVEL_BIT 0x80000000u
#define KEYFRAME_TICKS 60

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the cluster's robot records are little-endian"
#endif

static unsigned char *put(unsigned char *q, const void *v, size_t n) {
  memcpy(q, v, n);
  return q + n;
}

static unsigned char *put_f(unsigned char *q, double v) {
  float f = (float)v;
  return put(q, &f, 4);
}

static int level(const double R[9]) {
  return R[2] == 0 && R[5] == 0 && R[6] == 0 && R[7] == 0 && R[8] == 1;
}

static uint64_t fnv(uint64_t h, const void *data, size_t n) {
  const unsigned char *p = data;
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 0x100000001b3u;
  }
  return h;
}

uint64_t morsim__cluster_scene_hash(const morsim_world *w) {
  uint64_t h = 0xcbf29ce484222325u;
  for (int i = 0; i < w->nobjects; i++) {
    const morsim__object *o = w->objects[i];
    h = fnv(h, o->name, strlen(o->name) + 1);
    h = fnv(h, o->type->name, strlen(o->type->name) + 1);
    /* and its owner: nodes that disagree would each leave it to the other */
    if (w->cluster.owner) h = fnv(h, &w->cluster.owner[i], sizeof w->cluster.owner[i]);
  }
  for (int i = 0; i < w->cluster.nnodes; i++)
    h = fnv(h, w->cluster.nodes[i], strlen(w->cluster.nodes[i]) + 1);
  h = fnv(h, &w->tick_rate, sizeof w->tick_rate);
  return h;
}

void morsim__mirror_pack(morsim_world *w, morsim_dds_NodeState *out) {
  struct morsim__cluster *c = w->cluster_rt;
  morsim__buf_clear(&c->pack);
  if (!c->sent && w->nobjects) c->sent = calloc((size_t)w->nobjects, sizeof *c->sent);
  int keyframe = !c->sent || w->ticks >= c->keyframe_tick + KEYFRAME_TICKS || w->ticks < c->keyframe_tick;
  if (keyframe) c->keyframe_tick = w->ticks;
  for (int k = 0; k < c->nown_robots; k++) {
    int i = c->own_robots[k];
    morsim__object *o = w->objects[i];
    morsim__xform x;
    morsim__body_get_xform(o->body, &x);
    if (!keyframe && memcmp(&c->sent[i], &x, sizeof x) == 0) continue; /* it has not moved */
    if (c->sent) c->sent[i] = x;
    double lin[3], ang[3];
    morsim__body_get_velocity(o->body, lin, ang);
    unsigned char rec[FULL_SIZE], *q = rec;
    uint32_t index = (uint32_t)i;
    if (level(x.R)) {
      index |= LEVEL_BIT;
      q = put(q, &index, 4);
      q = put(q, x.p, sizeof x.p);
      q = put(q, &x.R[0], 8);
      q = put(q, &x.R[3], 8);
      q = put_f(put_f(put_f(q, lin[0]), lin[1]), ang[2]);
    } else {
      q = put(q, &index, 4);
      q = put(q, x.p, sizeof x.p);
      q = put(q, x.R, sizeof x.R);
      for (int j = 0; j < 3; j++) q = put_f(q, lin[j]);
      for (int j = 0; j < 3; j++) q = put_f(q, ang[j]);
    }
    morsim__buf_append(&c->pack, (const char *)rec, (size_t)(q - rec));
  }
  out->robots._buffer = c->pack.oom ? NULL : (uint8_t *)c->pack.data;
  out->robots._length = out->robots._maximum = c->pack.oom ? 0 : (uint32_t)c->pack.len;
  out->robots._release = false;
}

void morsim__mirror_apply(morsim_world *w, int node, const morsim_dds_NodeState *s) {
  const unsigned char *q = s->robots._buffer;
  if (!q) return; /* an empty sequence (no robot moved): DDS gives no buffer */
  const unsigned char *end = q + s->robots._length;
  while (end - q >= 4) {
    uint32_t index;
    memcpy(&index, q, 4);
    size_t size = index & LEVEL_BIT ? LEVEL_SIZE : FULL_SIZE;
    if ((size_t)(end - q) < size) break; /* a cut record: the rest is not ours to guess */
    const unsigned char *r = q + 4;
    q += size;
    int is_level = (index & LEVEL_BIT) != 0;
    index &= ~LEVEL_BIT;
    if (index >= (uint32_t)w->nobjects) continue;
    morsim__object *o = w->objects[index];
    /* Only what that node owns, and only ghosts: a node never moves ours. */
    if (o->type->kind != MORSIM_KIND_ROBOT || !o->body || w->cluster.owner[index] != node) continue;
    morsim__xform x;
    memcpy(x.p, r, sizeof x.p);
    if (is_level) {
      double cy, sy;
      memcpy(&cy, r + sizeof x.p, 8);
      memcpy(&sy, r + sizeof x.p + 8, 8);
      const double R[9] = {cy, -sy, 0, sy, cy, 0, 0, 0, 1};
      memcpy(x.R, R, sizeof R);
    } else {
      memcpy(x.R, r + sizeof x.p, sizeof x.R);
    }
    int finite = 1;
    for (int j = 0; j < 3; j++) finite &= isfinite(x.p[j]);
    for (int j = 0; j < 9; j++) finite &= isfinite(x.R[j]);
    if (!finite) continue;
    if (morsim__body_set_xform(o->body, &x) < 0) continue; /* outside the world: keep the last pose */
  }
}
