/* Robot states out (this node's robots) and ghosts in (the others'). */
#include <string.h>

#include "cluster/internal.h"

/* One robot's record in NodeState.robots: its object index (the scene is
 * the same on every node: the scene hash says so), its pose, and its
 * velocities. Little-endian, packed: every platform Debian builds morsim
 * for that runs a cluster is. */
typedef struct mirror_record {
  uint32_t index;
  double p[3];
  double R[9];
  float lin[3], ang[3];
} mirror_record;
#define RECORD_SIZE (4 + 12 * 8 + 6 * 4)

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the cluster's robot records are little-endian"
#endif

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
  }
  for (int i = 0; i < w->cluster.nnodes; i++)
    h = fnv(h, w->cluster.nodes[i], strlen(w->cluster.nodes[i]) + 1);
  h = fnv(h, &w->tick_rate, sizeof w->tick_rate);
  return h;
}

void morsim__mirror_pack(morsim_world *w, morsim_dds_NodeState *out) {
  struct morsim__cluster *c = w->cluster_rt;
  morsim__buf_clear(&c->pack);
  for (int i = 0; i < w->nobjects; i++) {
    morsim__object *o = w->objects[i];
    if (o->type->kind != MORSIM_KIND_ROBOT || !o->body || morsim__object_remote(w, o)) continue;
    morsim__xform x;
    double lin[3], ang[3];
    morsim__body_get_xform(o->body, &x);
    morsim__body_get_velocity(o->body, lin, ang);
    unsigned char rec[RECORD_SIZE], *q = rec;
    uint32_t index = (uint32_t)i;
    memcpy(q, &index, 4);
    q += 4;
    memcpy(q, x.p, sizeof x.p);
    q += sizeof x.p;
    memcpy(q, x.R, sizeof x.R);
    q += sizeof x.R;
    for (int k = 0; k < 3; k++, q += 4) {
      float f = (float)lin[k];
      memcpy(q, &f, 4);
    }
    for (int k = 0; k < 3; k++, q += 4) {
      float f = (float)ang[k];
      memcpy(q, &f, 4);
    }
    morsim__buf_append(&c->pack, (const char *)rec, RECORD_SIZE);
  }
  out->robots._buffer = c->pack.oom ? NULL : (uint8_t *)c->pack.data;
  out->robots._length = out->robots._maximum = c->pack.oom ? 0 : (uint32_t)c->pack.len;
  out->robots._release = false;
}

void morsim__mirror_apply(morsim_world *w, int node, const morsim_dds_NodeState *s) {
  const unsigned char *q = s->robots._buffer;
  size_t n = s->robots._length / RECORD_SIZE;
  for (size_t k = 0; k < n; k++, q += RECORD_SIZE) {
    uint32_t index;
    memcpy(&index, q, 4);
    if (index >= (uint32_t)w->nobjects) continue;
    morsim__object *o = w->objects[index];
    /* Only what that node owns, and only ghosts: a node never moves ours. */
    if (o->type->kind != MORSIM_KIND_ROBOT || !o->body || w->cluster.owner[index] != node) continue;
    morsim__xform x;
    memcpy(x.p, q + 4, sizeof x.p);
    memcpy(x.R, q + 4 + sizeof x.p, sizeof x.R);
    if (morsim__body_set_xform(o->body, &x) < 0) continue; /* outside the world: keep the last pose */
  }
}
