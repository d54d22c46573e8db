/* The public cluster configuration (morsim.h "cluster", doc/cluster.md):
 * checked setters into the world's morsim__cluster_cfg (world/cluster.h)
 * and the owner query. Who owns what is decided at start, by
 * morsim__cluster_assign; the DDS side is lib/cluster/'s. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "api/api_internal.h"
#include "morsim/morsim.h"
#include "world/cluster.h"
#include "world/world.h"

#define NODE_RULES "1 to 31 bytes of A-Z, a-z, 0-9, '_' and '-'"

static int bad_node(morsim_world *w, const char *what, const char *node) {
  return morsim__world_fail(w, MORSIM_EINVAL, "%s: invalid node name '%.40s%s' (%s)", what, node,
                            strlen(node) > 40 ? "..." : "", NODE_RULES);
}

int morsim_world_set_cluster_node(morsim_world *w, const char *node) {
  CHECK_CONFIG(w);
  if (!node || !*node) {
    w->cluster.node[0] = '\0';
    return 0;
  }
  if (!morsim__node_name_valid(node)) return bad_node(w, "cluster node", node);
  memcpy(w->cluster.node, node, strlen(node) + 1);
  return 0;
}

int morsim_world_set_cluster_domain(morsim_world *w, int domain) {
  CHECK_CONFIG(w);
  if (domain < 0 || domain > 232)
    return morsim__world_fail(w, MORSIM_ERANGE, "cluster domain must be from 0 to 232, not %d", domain);
  w->cluster.domain = domain;
  return 0;
}

/* Names or addresses separated by commas: no empty item, no spaces or
 * control bytes (what Cyclone DDS's General/Interfaces list takes). */
#define INTERFACES_MAX 1024

int morsim_world_set_cluster_interfaces(morsim_world *w, const char *interfaces) {
  CHECK_CONFIG(w);
  char *copy = NULL;
  if (interfaces && *interfaces) {
    size_t len = strlen(interfaces);
    int ok = len < INTERFACES_MAX && interfaces[0] != ',' && interfaces[len - 1] != ',';
    for (size_t i = 0; ok && i < len; i++) {
      unsigned char ch = (unsigned char)interfaces[i];
      ok = ch > ' ' && ch < 0x7f && !(ch == ',' && interfaces[i + 1] == ',');
    }
    if (!ok)
      return morsim__world_fail(w, MORSIM_EINVAL,
                                "cluster interfaces '%.60s%s': a comma-separated list of interface "
                                "names or addresses (no spaces, no empty item, under %d bytes)",
                                interfaces, len > 60 ? "..." : "", INTERFACES_MAX);
    if (!(copy = strdup(interfaces))) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  }
  free(w->cluster.interfaces);
  w->cluster.interfaces = copy;
  return 0;
}

int morsim_world_set_cluster_time(morsim_world *w, int mode, int skew) {
  CHECK_CONFIG(w);
  if (mode == MORSIM_CLUSTER_LOCKSTEP) {
    w->cluster.time_mode = mode; /* the skew is free mode's only */
    return 0;
  }
  if (mode != MORSIM_CLUSTER_FREE)
    return morsim__world_fail(w, MORSIM_EINVAL,
                              "unknown cluster time mode %d (MORSIM_CLUSTER_LOCKSTEP or "
                              "MORSIM_CLUSTER_FREE)", mode);
  if (skew < 1 || skew > 100000)
    return morsim__world_fail(w, MORSIM_ERANGE, "cluster skew must be from 1 to 100000 ticks, not %d",
                              skew);
  w->cluster.time_mode = mode;
  w->cluster.skew = skew;
  return 0;
}

int morsim_world_set_cluster_lease(morsim_world *w, double seconds) {
  CHECK_CONFIG(w);
  if (!(seconds >= 0.1 && seconds <= 60))
    return morsim__world_fail(w, MORSIM_ERANGE, "cluster lease must be from 0.1 to 60 s, not %g",
                              seconds);
  w->cluster.lease = seconds;
  return 0;
}

/* The grid's stripe width: from 1 mm (the stripe index of any position in
 * the world then fits easily) to 1000 km. */
#define CELL_MIN 1e-3
#define CELL_MAX 1e6

int morsim_world_set_cluster_rule(morsim_world *w, const char *nodes, const char *rule, double cell) {
  CHECK_CONFIG(w);
  int r;
  if (!rule) r = MORSIM__RULE_NONE;
  else if (strcmp(rule, "hash") == 0) r = MORSIM__RULE_HASH;
  else if (strcmp(rule, "grid") == 0) r = MORSIM__RULE_GRID;
  else
    return morsim__world_fail(w, MORSIM_EINVAL, "unknown cluster rule '%.40s' (\"hash\" or \"grid\")", rule);
  if (r == MORSIM__RULE_GRID && !(cell >= CELL_MIN && cell <= CELL_MAX))
    return morsim__world_fail(w, MORSIM_ERANGE, "the grid's cell must be from 0.001 to 1e6 m, not %g", cell);
  /* Parse into a copy: a bad list changes nothing. */
  char parsed[MORSIM__CLUSTER_MAX_NODES][MORSIM__NODE_NAME_MAX];
  int n = 0;
  const char *p = nodes ? nodes : "";
  while (*p) {
    const char *end = strchr(p, ',');
    size_t len = end ? (size_t)(end - p) : strlen(p);
    char name[MORSIM__NODE_NAME_MAX + 1];
    size_t keep = len < sizeof name - 1 ? len : sizeof name - 1;
    memcpy(name, p, keep);
    name[keep] = '\0';
    if (len >= MORSIM__NODE_NAME_MAX || !morsim__node_name_valid(name))
      return morsim__world_fail(w, MORSIM_EINVAL, "cluster nodes '%.60s': invalid node name '%s%s' (%s)",
                                nodes, name, len > keep ? "..." : "", NODE_RULES);
    for (int i = 0; i < n; i++)
      if (strcmp(parsed[i], name) == 0)
        return morsim__world_fail(w, MORSIM_EINVAL, "cluster nodes: '%s' is given twice", name);
    if (n == MORSIM__CLUSTER_MAX_NODES)
      return morsim__world_fail(w, MORSIM_EINVAL, "cluster nodes: more than %d", MORSIM__CLUSTER_MAX_NODES);
    memcpy(parsed[n++], name, keep + 1);
    if (!end) break;
    p = end + 1;
    if (!*p) /* a trailing comma */
      return morsim__world_fail(w, MORSIM_EINVAL, "cluster nodes '%.60s': an empty name", nodes);
  }
  if (r != MORSIM__RULE_NONE && n == 0)
    return morsim__world_fail(w, MORSIM_EINVAL, "the cluster rule '%s' needs nodes to choose from", rule);
  memcpy(w->cluster.rule_nodes, parsed, sizeof parsed[0] * (size_t)n);
  w->cluster.nrule_nodes = n;
  w->cluster.rule = r;
  w->cluster.cell = r == MORSIM__RULE_GRID ? cell : 0;
  return 0;
}

int morsim_robot_set_node(morsim_world *w, const char *name, const char *node) {
  CHECK_CONFIG(w);
  morsim__object *o = name ? morsim__world_find(w, name) : NULL;
  if (!o || o->type->kind != MORSIM_KIND_ROBOT)
    return morsim__world_fail(w, MORSIM_ENOENT, "no robot '%s'", name ? name : "(null)");
  if (!morsim__node_name_valid(node)) return bad_node(w, name, node ? node : "(null)");
  morsim__cluster_cfg *c = &w->cluster;
  if (c->nassigns == c->cap_assigns) {
    int cap = c->cap_assigns ? 2 * c->cap_assigns : 16;
    morsim__node_assign *grown = realloc(c->assigns, (size_t)cap * sizeof *grown);
    if (!grown) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
    c->assigns = grown;
    c->cap_assigns = cap;
  }
  morsim__node_assign *a = &c->assigns[c->nassigns];
  if (!(a->robot = strdup(name))) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  memcpy(a->node, node, strlen(node) + 1);
  c->nassigns++;
  return 0;
}

const char *morsim_robot_node(morsim_world *w, const char *name) {
  if (!w) return NULL;
  morsim__buf_clear(&w->errmsg);
  morsim__object *o = name ? morsim__world_find(w, name) : NULL;
  if (!o || o->type->kind != MORSIM_KIND_ROBOT) {
    morsim__world_fail(w, MORSIM_ENOENT, "no robot '%s'", name ? name : "(null)");
    return NULL;
  }
  if (!w->started) {
    morsim__world_fail(w, MORSIM_ESTATE, "robot '%s' has no node before the world starts", name);
    return NULL;
  }
  if (!w->cluster.owner) return "";
  return w->cluster.nodes[w->cluster.owner[o->index]];
}
