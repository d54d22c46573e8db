/*
 * The cluster layer (doc/cluster.md): one scene over several processes, on
 * Cyclone DDS. The only user of DDS, and no libuv: net/ drives it from its
 * loop (poll, the time gate, after every tick) and gives it a thread-safe
 * wake function, which DDS's listener threads call when samples arrive.
 *
 * Three topics (morsim_cluster.idl), and a fourth in a scene with fleets:
 * - NodeState, keyed by node: after every tick, the tick and the states of
 *   the robots the node owns. It is the lockstep token (a node that
 *   published t has finished t), the mirror (the other nodes pose their
 *   ghosts from it) and the liveliness (AUTOMATIC, a lease of cfg.lease
 *   seconds: a node whose process or link is lost is gone).
 * - Message, keyed by the receiving node: forwarded requests and their
 *   answers, closed connections, stream interest and actuator command lines.
 * - StreamLine, keyed by component: the owner's stream lines for the nodes
 *   whose clients read that stream.
 * - FleetRecords, keyed by node and fleet: after every tick, the records of
 *   a fleet's members the node owns, while another node reads the fleet.
 *
 * Split by concern: cluster.c (participant, topics, peers, liveliness,
 * time), mirror.c (robot states out and ghosts in), forward.c (requests
 * and answers), streams.c (stream lines and command lines), fleet.c
 * (fleets' records and command lines across nodes).
 */
#ifndef MORSIM_CLUSTER_CLUSTER_H
#define MORSIM_CLUSTER_CLUSTER_H

#include <stdint.h>

#include "core/buf.h"
#include "proto/request.h"
#include "world/world.h"

/* Message kinds. */
enum {
  MORSIM__MSG_REQUEST = 1, /* text: a request line from connection `conn` of the sender */
  MORSIM__MSG_ANSWER,      /* text: an answer line for the receiver's connection `conn` */
  MORSIM__MSG_CLOSED,      /* the sender's connection `conn` has closed */
  MORSIM__MSG_WANT,        /* `name`'s stream is read (conn 1) or no longer read (conn 0) at the sender */
  MORSIM__MSG_COMMAND,     /* text: a command line for actuator `name`, from a stream at the sender */
  MORSIM__MSG_BROADCAST    /* text: a request for every node (quit, reset_objects...): run, not answered */
};

/* Connection ids of requests that came from another node (answers go back
 * over DDS): never a slot of net/'s connection table, nor a viewer's. */
#define MORSIM__CLUSTER_CONN (1ull << 61)

/* Starts the world's DDS side, after morsim__world_build and before net/
 * binds its ports: the participant, topics, readers and writers, and the
 * peers' table. `wake(ctx)` must be safe from any thread. A no-op (0) for
 * a world that is not in a cluster. MORSIM_EPORT with a message when DDS
 * cannot start. Installs the world's `forward` hook. */
int morsim__cluster_start(morsim_world *w, void (*wake)(void *ctx), void *ctx);
/* Leaves the cluster: the writers go (the others see this node gone at
 * once) and everything is freed. Safe when not started. */
void morsim__cluster_stop(morsim_world *w);

/* Takes what arrived: robot states (ghosts posed), messages (requests run,
 * answers delivered), stream lines; notices nodes that have gone or come
 * back; keeps this node's liveliness while it does not tick. Cheap when
 * nothing arrived. From the loop thread: after a wake, before every tick
 * and on a timer (every cfg.lease / 4 at most). */
void morsim__cluster_poll(morsim_world *w);
/* May the next tick (w->ticks + 1) run now, by the cluster's time? While
 * it returns 0 the caller waits for a wake. Also joins: before the first
 * tick it waits for every node of the scene and starts at the cluster's
 * current tick. */
int morsim__cluster_ready(morsim_world *w);
/* After every tick: publishes this node's state, and forwards the command
 * lines clients wrote to remote actuators' streams here. */
void morsim__cluster_after_tick(morsim_world *w);

/* net/'s io hooks for what is not local: an answer for a connection id
 * with MORSIM__CLUSTER_CONN; a client's connection that closed. */
void morsim__cluster_answer(morsim_world *w, uint64_t conn, const char *line, size_t len);
void morsim__cluster_conn_closed(morsim_world *w, uint64_t conn);

/* Streams (streams.c). Does another node read component `o`'s stream (so
 * its lines must be encoded here)? Its line, for them. */
int morsim__cluster_stream_wanted(morsim_world *w, const morsim__object *o);
void morsim__cluster_stream_publish(morsim_world *w, const morsim__object *o, const char *line,
                                    size_t len);

/* The node owning `o` (its robot's), for messages. */
const char *morsim__cluster_owner_name(const morsim_world *w, const morsim__object *o);

#endif
