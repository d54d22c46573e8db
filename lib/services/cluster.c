/* The `cluster` pseudo-component (not MORSE's; doc/cluster.md): what this
 * node knows of the cluster it is part of. */
#include <stdlib.h>
#include <string.h>

#include "services/services.h"

static const char *const state_names[] = {"unseen", "alive", "gone"};

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static morsim__call_status status(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  (void)self;
  (void)a;
  morsim_world *w = c->world;
  const morsim__cluster_status *st = w->cluster_status;
  if (!w->cluster.node[0] || !st) {
    morsim__buf_puts(c->error, "this simulation is not part of a cluster (morsim-server --node)");
    return MORSIM__CALL_FAILED;
  }
  morsim__jw *jw = &c->result;
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "node");
  morsim__jw_string(jw, w->cluster.node);
  morsim__jw_key(jw, "time");
  morsim__jw_string(jw, w->cluster.time_mode == MORSIM_CLUSTER_FREE ? "free" : "lockstep");
  morsim__jw_key(jw, "skew");
  morsim__jw_int(jw, w->cluster.skew);
  morsim__jw_key(jw, "lease");
  morsim__jw_double(jw, w->cluster.lease);
  morsim__jw_key(jw, "tick");
  morsim__jw_int(jw, (long long)w->ticks);
  morsim__jw_key(jw, "nodes");
  morsim__jw_object_begin(jw);
  for (int i = 0; i < w->cluster.nnodes; i++) {
    int robots = 0;
    for (int k = 0; k < w->nobjects; k++)
      robots += w->objects[k]->type->kind == MORSIM_KIND_ROBOT && w->cluster.owner[k] == i;
    morsim__jw_key(jw, w->cluster.nodes[i]);
    morsim__jw_object_begin(jw);
    morsim__jw_key(jw, "state");
    morsim__jw_string(jw, i == w->cluster.self ? "self" : state_names[st->state[i] % 3]);
    morsim__jw_key(jw, "tick");
    morsim__jw_int(jw, (long long)(i == w->cluster.self ? w->ticks : st->tick[i]));
    morsim__jw_key(jw, "robots");
    morsim__jw_int(jw, robots);
    morsim__jw_object_end(jw);
  }
  morsim__jw_object_end(jw);
  /* The median of the recent latencies, the worst of all. */
  size_t n = st->latency_samples < MORSIM__LATENCY_RING ? (size_t)st->latency_samples : MORSIM__LATENCY_RING;
  double median = 0;
  if (n) {
    double *copy = malloc(n * sizeof *copy);
    if (copy) {
      memcpy(copy, st->latency, n * sizeof *copy);
      qsort(copy, n, sizeof *copy, cmp_double);
      median = n % 2 ? copy[n / 2] : 0.5 * (copy[n / 2 - 1] + copy[n / 2]);
      free(copy);
    }
  }
  morsim__jw_key(jw, "mirror_latency");
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "median");
  morsim__jw_double(jw, median);
  morsim__jw_key(jw, "worst");
  morsim__jw_double(jw, st->latency_worst);
  morsim__jw_key(jw, "samples");
  morsim__jw_int(jw, (long long)st->latency_samples);
  morsim__jw_object_end(jw);
  const struct {
    const char *key;
    uint64_t v;
  } counters[] = {{"state_samples_sent", st->state_samples_sent},
                  {"state_bytes_sent", st->state_bytes_sent},
                  {"state_samples_received", st->state_samples_received},
                  {"state_bytes_received", st->state_bytes_received},
                  {"messages_sent", st->messages_sent},
                  {"messages_received", st->messages_received},
                  {"held_ticks", st->held_ticks}};
  for (size_t i = 0; i < sizeof counters / sizeof counters[0]; i++) {
    morsim__jw_key(jw, counters[i].key);
    morsim__jw_int(jw, (long long)counters[i].v);
  }
  morsim__jw_object_end(jw);
  return MORSIM__CALL_DONE;
}

static const morsim__service cluster_services[] = {
    MORSIM__SERVICE_NOARGS("status", status),
};

const morsim__builtin morsim__svc_cluster = {.name = "cluster", MORSIM__SERVICES(cluster_services)};
