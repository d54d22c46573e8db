/* What the cluster layer's files share (cluster.h says what each does). */
#ifndef MORSIM_CLUSTER_INTERNAL_H
#define MORSIM_CLUSTER_INTERNAL_H

#include <dds/dds.h>

#include "cluster/cluster.h"
#include "morsim_cluster.h" /* idlc's output */

typedef enum { MORSIM__PEER_UNSEEN = 0, MORSIM__PEER_ALIVE, MORSIM__PEER_GONE } morsim__peer_state;

typedef struct morsim__peer {
  int state;                     /* morsim__peer_state */
  uint64_t tick;                 /* the last tick it said it finished */
  double epoch;
  dds_instance_handle_t instance; /* its NodeState instance at our reader */
  int wrong_scene;               /* it runs another scene: said once, then ignored */
} morsim__peer;

/* A request sent to another node, until its answer comes back. */
typedef struct morsim__fwd {
  uint64_t conn;   /* the client's connection here */
  int node;        /* where it went */
  char *id;        /* the client's id (answers and cancels are matched by it) */
  size_t id_len;
} morsim__fwd;

/* A client connection of another node, as a connection id here. */
typedef struct morsim__rconn {
  int node;
  uint64_t conn;   /* its id on that node */
  uint64_t local;  /* MORSIM__CLUSTER_CONN | n */
} morsim__rconn;

struct morsim__cluster {
  morsim_world *w;
  void (*wake)(void *);
  void *wake_ctx;
  dds_entity_t participant, t_state, t_msg, t_line;
  dds_entity_t r_state, w_state, r_msg, w_msg, r_line, w_line;
  morsim__peer peers[MORSIM__CLUSTER_MAX_NODES]; /* by cfg.nodes index (self unused) */
  uint64_t scene;                                /* morsim__cluster_scene_hash */
  int joined;                                    /* the first tick may run */
  double last_publish;                           /* monotonic s */
  double waiting_said;                           /* monotonic s of the last "waiting for" line */
  morsim__buf pack;                              /* mirror.c's records */
  struct morsim__mirror *sent;                   /* mirror.c: per own robot (own_robots' order) */
  uint64_t keyframe_tick;                        /* mirror.c: the last state with every robot */
  int keyframe_now;                              /* mirror.c: a node came: every robot next state */
  /* forward.c */
  morsim__fwd *fwd;
  int nfwd, cap_fwd;
  morsim__rconn *rconns;
  int nrconns, cap_rconns;
  uint64_t next_rconn;
  int in_broadcast;                              /* running another node's broadcast: not sent on */
  /* streams.c: per object index, which nodes read its stream (a bit per
   * node), for objects owned here; and, for remote streamed objects, whether
   * we told the owner that we read it. */
  uint64_t *readers;
  unsigned char *told;
  /* What the per-tick work walks (streams_init): the robots with a body
   * this node owns, and the streamed components of the other nodes. */
  int *own_robots, nown_robots;
  int *remote_streams, nremote_streams;
  /* fleet.c: the fleets' topic, and per fleet (w->fleets' order) who reads
   * it and the other nodes' records kept for its lines. */
  dds_entity_t t_fleet, r_fleet, w_fleet;
  struct morsim__cfleet *fleets;
};

static inline struct morsim__cluster *morsim__cl(const morsim_world *w) { return w->cluster_rt; }

double morsim__cluster_clock(void);
/* Index of node `name` in cfg.nodes, or -1. */
int morsim__cluster_node_index(const morsim_world *w, const char *name);
/* Sends a message to node `to` (cfg.nodes index); 0 or a DDS error (logged). */
int morsim__cluster_send(morsim_world *w, int to, uint32_t kind, uint64_t conn, const char *name,
                         const char *text, size_t len);

/* mirror.c */
void morsim__mirror_pack(morsim_world *w, morsim_dds_NodeState *out);
void morsim__mirror_apply(morsim_world *w, int node, const morsim_dds_NodeState *s);
/* Node `node` is gone: its ghosts stop. */
void morsim__mirror_node_gone(morsim_world *w, int node);
uint64_t morsim__cluster_scene_hash(const morsim_world *w);

/* forward.c */
int morsim__forward_hook(morsim_world *w, uint64_t conn, const morsim__request *r,
                         morsim__object *obj, morsim__buf *out);
void morsim__forward_receive(morsim_world *w, int from, const morsim_dds_Message *m);
void morsim__forward_node_gone(morsim_world *w, int node);
void morsim__forward_free(morsim_world *w);

/* streams.c */
void morsim__streams_receive(morsim_world *w, int from, const morsim_dds_Message *m);
void morsim__streams_line(morsim_world *w, const morsim_dds_StreamLine *l);
void morsim__streams_after_tick(morsim_world *w);
void morsim__streams_node_gone(morsim_world *w, int node);
int morsim__streams_init(morsim_world *w);
void morsim__streams_free(morsim_world *w);

/* fleet.c: fleets across nodes (installs the world's fleet_* hooks). */
int morsim__cfleets_init(morsim_world *w);
void morsim__cfleets_free(morsim_world *w);
/* A node's FleetRecords sample. One whose tick is more than FAR_AHEAD
 * beyond the node's newest state's is refused (logged once a fleet): no
 * node runs that far ahead of its own states, and kept it would stay the
 * newest for good. */
#define MORSIM__CFLEET_FAR_AHEAD (1u << 20)
void morsim__cfleets_records(morsim_world *w, const morsim_dds_FleetRecords *s);
/* The newest tick of the records kept from `node` for fleet `fi`: 1, or
 * 0 when none is kept (fuzz_cluster's invariant). */
int morsim__cfleets_newest(const morsim_world *w, int fi, int node, uint64_t *tick);
/* A MSG_WANT or MSG_COMMAND naming a fleet's stream: 1 when taken. */
int morsim__cfleets_receive(morsim_world *w, int from, const morsim_dds_Message *m);
void morsim__cfleets_node_gone(morsim_world *w, int node);
void morsim__cfleets_after_tick(morsim_world *w);
/* Lockstep: may the next tick run, as far as the fleets' records go? */
int morsim__cfleets_ready(morsim_world *w);

#endif
