/*
 * A world's place in a cluster (doc/cluster.md): its own node, the scene's
 * nodes and which robot each owns. Configuration and ownership only: the
 * cluster layer (lib/cluster/) does the talking over DDS.
 *
 * Ownership is fixed at start (morsim__cluster_assign, from
 * morsim__world_build): a robot's explicit node if it has one, else the
 * rule's choice. A robot's components belong to its robot's node. Objects
 * of other nodes are "remote": their robots become kinematic ghosts whose
 * poses the cluster layer sets, and their components never tick here.
 */
#ifndef MORSIM_WORLD_CLUSTER_H
#define MORSIM_WORLD_CLUSTER_H

#include <stdint.h>

#define MORSIM__CLUSTER_MAX_NODES 64
#define MORSIM__NODE_NAME_MAX 32 /* with the NUL */

typedef enum { MORSIM__RULE_NONE = 0, MORSIM__RULE_HASH, MORSIM__RULE_GRID } morsim__cluster_rule;

typedef struct morsim__node_assign {
  char *robot; /* owned */
  char node[MORSIM__NODE_NAME_MAX];
} morsim__node_assign;

typedef struct morsim__cluster_cfg {
  char node[MORSIM__NODE_NAME_MAX]; /* this process's node; "" when not in a cluster */
  int domain;
  char *interfaces;                 /* owned, or NULL */
  int time_mode;                    /* morsim_cluster_time */
  int skew;                         /* ticks, MORSIM_CLUSTER_FREE */
  double lease;                     /* seconds */
  /* The rule's nodes, in the order given (morsim_world_set_cluster_rule). */
  char rule_nodes[MORSIM__CLUSTER_MAX_NODES][MORSIM__NODE_NAME_MAX];
  int nrule_nodes;
  int rule;                         /* morsim__cluster_rule */
  double cell;                      /* MORSIM__RULE_GRID: stripe width, metres */
  morsim__node_assign *assigns;     /* explicit nodes, in the order set; a later one wins */
  int nassigns, cap_assigns;

  /* Filled by morsim__cluster_assign: */
  /* Every node of the scene: the rule's nodes, then the explicit ones not
   * among them in order of first appearance, then this node if it is in
   * neither (it then owns nothing but still takes part). */
  char nodes[MORSIM__CLUSTER_MAX_NODES][MORSIM__NODE_NAME_MAX];
  int nnodes;
  int self;                         /* this node's index in nodes */
  int16_t *owner;                   /* per object index: its owner's index in nodes; NULL outside a cluster */
} morsim__cluster_cfg;

/* What the cluster layer knows of the cluster, for `cluster status`
 * (services/cluster.c); lib/cluster/ keeps it up to date. */
enum { MORSIM__NODE_UNSEEN = 0, MORSIM__NODE_ALIVE, MORSIM__NODE_GONE };
#define MORSIM__LATENCY_RING 1024
typedef struct morsim__cluster_status {
  int state[MORSIM__CLUSTER_MAX_NODES];      /* MORSIM__NODE_*, by cfg.nodes index */
  uint64_t tick[MORSIM__CLUSTER_MAX_NODES];  /* the last tick each said it finished */
  /* Mirror latency: wall seconds from a state's write at its owner to its
   * ghosts posed here (DDS's source timestamp; one clock only on one
   * machine), the last MORSIM__LATENCY_RING of them and the worst. */
  double latency[MORSIM__LATENCY_RING];
  uint64_t latency_samples;
  double latency_worst;
  uint64_t state_samples_sent, state_bytes_sent;         /* robots' records, payload bytes */
  uint64_t state_samples_received, state_bytes_received;
  uint64_t messages_sent, messages_received;
  uint64_t held_ticks;                      /* ticks that waited for the cluster's time */
} morsim__cluster_status;

struct morsim_world;
struct morsim__object;

/* Ownership of every object, at the start of a clustered world (a no-op
 * when cfg.node is ""). MORSIM_EINVAL with the world's message when a
 * robot has no node and there is no rule, or the scene names more than
 * MORSIM__CLUSTER_MAX_NODES nodes; MORSIM_ENOMEM. */
int morsim__cluster_assign(struct morsim_world *w);
/* Frees what the configuration owns (world teardown). */
void morsim__cluster_cfg_free(morsim__cluster_cfg *c);
/* 1 when the name is a valid node name. */
int morsim__node_name_valid(const char *name);

#endif
