/* A world's place in a cluster: which node owns each object (world/cluster.h,
 * doc/cluster.md "Ownership"). Every node runs this on the same scene and
 * gets the same answer: nothing here depends on the process but its own
 * node's name, which only decides `self` (and adds that node last when the
 * scene does not name it). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "world/cluster.h"
#include "world/world.h"

int morsim__node_name_valid(const char *name) {
  if (!name) return 0;
  size_t n = 0;
  for (; name[n]; n++) {
    char ch = name[n];
    int ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
             ch == '_' || ch == '-';
    if (!ok || n + 1 >= MORSIM__NODE_NAME_MAX) return 0;
  }
  return n > 0;
}

void morsim__cluster_cfg_free(morsim__cluster_cfg *c) {
  if (!c) return;
  for (int i = 0; i < c->nassigns; i++) free(c->assigns[i].robot);
  free(c->assigns);
  c->assigns = NULL;
  c->nassigns = c->cap_assigns = 0;
  free(c->interfaces);
  c->interfaces = NULL;
  free(c->owner);
  c->owner = NULL;
  c->nnodes = 0;
  c->self = 0;
}

/* FNV-1a, 64 bits, over the name's bytes (doc/cluster.md gives it too). */
static uint64_t fnv1a64(const char *s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    h ^= *p;
    h *= 0x100000001b3ull;
  }
  return h;
}

/* The index of node `name` in c->nodes, appending it if new; -1 when there
 * is no room left. */
static int node_index(morsim__cluster_cfg *c, const char *name) {
  for (int i = 0; i < c->nnodes; i++)
    if (strcmp(c->nodes[i], name) == 0) return i;
  if (c->nnodes >= MORSIM__CLUSTER_MAX_NODES) return -1;
  memcpy(c->nodes[c->nnodes], name, strlen(name) + 1);
  return c->nnodes++;
}

/* The rule's node for robot `o` (c->nrule_nodes > 0). */
static int rule_index(const morsim__cluster_cfg *c, const morsim__object *o) {
  uint64_t n = (uint64_t)c->nrule_nodes;
  if (c->rule == MORSIM__RULE_HASH) return (int)(fnv1a64(o->name) % n);
  /* Grid: stripe floor(x / cell), floor-mod the number of nodes. The
   * setters keep |x| <= 1e5 and cell >= 1e-3, so the stripe fits. */
  long long stripe = (long long)floor(morsim__object_local(o)->p[0] / c->cell);
  long long k = stripe % (long long)n;
  return (int)(k < 0 ? k + (long long)n : k);
}

static int too_many(morsim_world *w) {
  return morsim__world_fail(w, MORSIM_EINVAL, "the cluster has more than %d nodes",
                            MORSIM__CLUSTER_MAX_NODES);
}

int morsim__cluster_assign(morsim_world *w) {
  morsim__cluster_cfg *c = &w->cluster;
  if (!c->node[0]) return 0;
  free(c->owner);
  c->owner = NULL;
  c->nnodes = 0;
  c->self = 0;
  size_t n = (size_t)(w->nobjects > 0 ? w->nobjects : 1);
  int16_t *owner = malloc(n * sizeof *owner);
  const char **explicit = calloc(n, sizeof *explicit); /* per object: its explicit node, or NULL */
  if (!owner || !explicit) {
    free(owner);
    free(explicit);
    return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  }
  /* Explicit nodes, in the order set: a later one wins. */
  for (int i = 0; i < c->nassigns; i++) {
    morsim__object *o = morsim__world_find(w, c->assigns[i].robot);
    if (o && o->type->kind == MORSIM_KIND_ROBOT) explicit[o->index] = c->assigns[i].node;
  }
  int rc = 0;
  for (int i = 0; i < c->nrule_nodes; i++) memcpy(c->nodes[i], c->rule_nodes[i], sizeof c->nodes[i]);
  c->nnodes = c->nrule_nodes;
  for (int i = 0; i < w->nobjects && rc == 0; i++) {
    const morsim__object *o = w->objects[i];
    if (o->type->kind != MORSIM_KIND_ROBOT) continue;
    int idx;
    if (explicit[i]) {
      if ((idx = node_index(c, explicit[i])) < 0) rc = too_many(w);
    } else if (c->rule != MORSIM__RULE_NONE && c->nrule_nodes > 0) {
      idx = rule_index(c, o);
    } else {
      idx = -1;
      rc = morsim__world_fail(w, MORSIM_EINVAL,
                              "robot '%s' has no node and the scene gives no cluster rule", o->name);
    }
    owner[i] = (int16_t)idx;
  }
  /* A component belongs to its robot's node (robots come first, but the
   * robot's entry is read by index whatever the order). */
  for (int i = 0; i < w->nobjects && rc == 0; i++) {
    const morsim__object *o = w->objects[i];
    if (o->type->kind != MORSIM_KIND_ROBOT) owner[i] = o->robot ? owner[o->robot->index] : 0;
  }
  if (rc == 0 && (c->self = node_index(c, c->node)) < 0) rc = too_many(w);
  free(explicit);
  if (rc < 0) {
    free(owner);
    c->nnodes = 0;
    c->self = 0;
    return rc;
  }
  c->owner = owner;
  return 0;
}
