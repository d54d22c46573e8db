/*
 * The network layer: the only user of libuv. It owns every socket of a
 * world (service port, one listener per streamed component, the sync port),
 * the tick driver that paces the world, and the connection table.
 *
 * Connections are addressed by a 64-bit id (slot | generation << 32), so a
 * late answer for a closed connection finds nothing instead of a freed
 * handle.
 */
#ifndef MORSIM_NET_NET_H
#define MORSIM_NET_NET_H

#include <stdint.h>
#include <uv.h>

#include "core/buf.h"
#include "proto/request.h"
#include "world/world.h"

/* A service client may have this much unsent output before it is dropped. */
#define MORSIM__MAX_OUTPUT (8u << 20)
/* A service client with this much unsent output is not read (nor are its
 * buffered requests run) until it is down to MORSIM__RESUME_OUTPUT: a client
 * that pipelines without reading holds a bounded amount of memory. */
#define MORSIM__PAUSE_OUTPUT (256u << 10)
#define MORSIM__RESUME_OUTPUT (64u << 10)
/* A stream reader's kernel send queue holds about this many unsent records. */
#define MORSIM__STREAM_SNDBUF_RECORDS 4
/* Stream command lines longer than this close the writer's connection. */
#define MORSIM__MAX_STREAM_LINE (1u << 20)

typedef enum { CONN_SERVICE = 0, CONN_STREAM, CONN_SYNC } morsim__conn_kind;

/* A refcounted encoded stream line shared by every reader of a stream.
 * refs changes atomically (the sender thread drops references too); a line
 * from morsim__line_new goes back to its stream's spare slot when the last
 * reference goes, so a stream reuses its lines instead of allocating. */
typedef struct morsim__line {
  int refs;
  size_t len;
  char data[];
} morsim__line;

struct morsim__stream;

/* `count` consecutive lockstep lines of `ticks` ticks each, each owed an
 * acknowledgement: a flood of newlines is one entry, not one per line. */
typedef struct morsim__batch_run {
  uint64_t ticks;
  uint64_t count;
} morsim__batch_run;

typedef struct morsim__conn {
  uv_tcp_t tcp; /* first: handles cast back to their connection */
  struct morsim__net *net;
  morsim__conn_kind kind;
  uint64_t id;
  int closing;
  int close_after_flush;
  int eof;                        /* the peer half-closed: answer what is owed, then close */
  int read_paused;                /* reading stopped (backpressure, or a waiting sync client) */
  size_t charged;                 /* bytes counted against the world's memory budget */
  size_t sndbuf;                  /* TCP_NOTSENT_LOWAT set for a stream reader (0: not yet) */
  morsim__reqparser in;
  morsim__buf out;                /* service answers not yet handed to libuv */
  int out_writing;                /* answers handed to libuv and not yet written: later ones
                                   * wait in `out` for that write's end (one write at a time) */
  struct morsim__stream *stream;  /* CONN_STREAM */
  morsim__line *inflight;         /* stream line being written */
  morsim__line *pending;          /* newest line waiting (latest wins; counted in the budget) */
  uint64_t dropped;               /* stream lines replaced before they went out */
  struct morsim__tx *tx;          /* a stream reader the sender thread writes to (sender.c) */
  size_t tx_held;                 /* bytes of lines the sender holds for it, as of the last
                                   * hand-off or morsim__sender_held (counted in the budget) */
  /* CONN_SYNC */
  int lockstep;
  int waiting;                    /* a second MORSE-mode client: not read until the first leaves */
  uint64_t credit;                /* ticks this client has released */
  struct morsim__batch_run *runs; /* lockstep: acknowledged batches, run-length coded, a ring */
  size_t run_head, nruns, capruns;
  uint64_t head_left;             /* ticks left in the first batch (0: not started) */
  size_t seen;                    /* bytes seen, for the handshake check */
  struct morsim__conn *next_in_stream;
} morsim__conn;

typedef struct morsim__stream {
  uv_tcp_t *server;
  struct morsim__net *net;
  morsim__object *obj;            /* NULL for a fleet's stream */
  int port;
  morsim__conn *clients;
  int nclients;
  struct morsim__fleet *fleet;    /* a fleet's aggregate stream (net/fleet.c), or NULL */
  void *spare;                    /* a line to reuse (conn.c: morsim__line_new), atomic */
  int fleet_in;                   /* 1: its command side, 0: its sensor side */
} morsim__stream;

typedef struct morsim__net {
  morsim_world *w;
  uv_loop_t own_loop;
  uv_loop_t *loop;
  int own_loop_init;
  int attached;      /* guest on a host loop */
  int driving;       /* the tick driver runs (run or attach) */
  int running;       /* inside morsim_world_run */
  int shutting_down;
  int open_handles;  /* handles of ours not yet closed */

  uv_tcp_t *service;
  int service_port;
  uv_tcp_t *sync;
  int sync_port;

  uv_timer_t timer;  /* real-time pacing, and the quit drain */
  uv_idle_t idle;    /* fast mode and lockstep bursts */
  uv_async_t wake;   /* morsim_world_stop_async */
  int stop_flag;     /* set by stop requests, read on the loop thread */
  volatile int async_stop;

  /* Pacing: tick (pace_base_tick + 1 + k) is due at pace_base_ns + k * pace_step_ns. */
  int paced;                /* the schedule is anchored */
  uint64_t pace_base_ns;
  uint64_t pace_base_tick;
  uint64_t pace_step_ns;
  double pace_scale;        /* the time scale the step was computed for */
  /* The real-time factor's current window, and whether we said we are behind. */
  uint64_t rtf_wall0, rtf_tick0;
  int behind_warned;

  morsim__conn **slots;
  uint32_t *gens;
  int nslots, capslots;
  int *free_slots;
  int nfree;
  int nconns;
  size_t mem_used;   /* queued output + partial input of every connection */
  int enforcing;     /* inside the memory-budget check */

  morsim__stream *streams;
  int nstreams;
  morsim__stream *fleet_streams; /* net/fleet.c */
  int nfleet_streams;
  morsim__conn *sync_clients;
  int nsync;
  int nlockstep;             /* sync clients that opened the lockstep extension */
  morsim__conn *morse_sync;  /* the one MORSE-mode sync client served (MORSE's accept()) */
  struct morsim__view *view; /* the live view (view.c), or NULL */
  struct morsim__sender *sender; /* the sender thread (sender.c), or NULL */
  uv_timer_t progress;       /* the host's progress callback (progress.c) */
  int progress_on;
  /* The cluster (lib/cluster/): DDS's threads wake the loop through
   * cluster_wake; cluster_timer polls it and keeps its liveliness. */
  uv_async_t cluster_wake;
  uv_timer_t cluster_timer;
  int cluster_on;
  int held;                  /* the cluster's time holds the next tick */
  uint64_t held_since;       /* uv_hrtime() when it started to */
} morsim__net;

/* Binds every port on `loop` (NULL: the world's own loop) and installs the
 * world's io hooks. The tick driver is started separately. */
int morsim__net_start(morsim_world *w, uv_loop_t *loop);
/* Starts pacing ticks (run or attach). */
void morsim__net_drive(morsim__net *n);
/* Runs the world's own loop until quit or stop (morsim_world_run). */
void morsim__net_run(morsim__net *n);
/* Sends what manual steps queued, then services every socket once without
 * blocking (morsim_world_poll). */
void morsim__net_poll(morsim__net *n);
/* Stop at the end of the current loop iteration; the async form is safe
 * from any thread. */
void morsim__net_stop(morsim__net *n);
int morsim__net_stop_async(morsim__net *n);
/* Closes every handle; returns once they are all closed if the loop is
 * ours (host loops finish closing on their own next iterations). */
void morsim__net_close(morsim__net *n);
void morsim__net_free(morsim__net *n);

/* conn.c */
morsim__conn *morsim__conn_new(morsim__net *n, morsim__conn_kind kind, uv_stream_t *server);
morsim__conn *morsim__conn_get(morsim__net *n, uint64_t id);
void morsim__conn_close(morsim__conn *c);
/* Closes a half-closed service connection once nothing is owed to it. */
void morsim__conn_close_if_done(morsim__conn *c);
/* Hands buffered answers to libuv; drops the client if it lags too far. */
void morsim__conn_flush(morsim__conn *c);
/* Bytes of output queued for the connection (ours and libuv's). */
size_t morsim__conn_queued(morsim__conn *c);
/* Recounts what the connection holds against the world's memory budget. */
void morsim__conn_account(morsim__conn *c);
/* Over budget, drops the biggest holders. Top-level callbacks only. */
void morsim__net_check_budget(morsim__net *n);
void morsim__conn_pause_reading(morsim__conn *c);
void morsim__conn_resume_reading(morsim__conn *c);
void morsim__conn_on_read(uv_stream_t *s, ssize_t nread, const uv_buf_t *buf);
void morsim__conn_write_line(morsim__conn *c, morsim__line *line);
void morsim__line_unref(morsim__line *l);
/* A line holding a copy of data[0..len), one reference; reused from the
 * stream's spare slot when it fits (s may be NULL: plain malloc). */
morsim__line *morsim__line_new(morsim__stream *s, const char *data, size_t len);
void morsim__net_alloc_cb(uv_handle_t *h, size_t suggested, uv_buf_t *buf);
/* Binds and listens on the first free port of [first, first + tries)
 * (first == 0: any port). *out is a heap handle with `data` set. */
int morsim__net_listen(morsim__net *n, int first, int tries, uv_connection_cb cb, void *data,
                       uv_tcp_t **out, int *bound);
void morsim__net_close_listener(morsim__net *n, uv_tcp_t *tcp);

/* service.c, stream.c, sync.c */
void morsim__service_on_connection(uv_stream_t *server, int status);
void morsim__service_on_read(morsim__conn *c, ssize_t nread);
/* Runs the requests a paused client sent meanwhile and reads it again. */
void morsim__service_resume(morsim__conn *c);
int morsim__streams_start(morsim__net *n);
/* Stream ports are counted up from here (MORSE's rule), trying this many. */
#define MORSIM__FIRST_STREAM_PORT 60000
#define MORSIM__STREAM_PORT_TRIES 1000
/* A new connection on stream `s`'s listener, added to its clients (NULL:
 * refused or out of memory). Components' and fleets' streams alike. */
morsim__conn *morsim__stream_accept(morsim__stream *s, uv_stream_t *server, int status);
/* One copy of data[0..len), in a line the stream reuses (its spare slot,
 * freed by morsim__net_free), written to every reader of s (s may be NULL). */
void morsim__stream_send(morsim__stream *s, const char *data, size_t len);
void morsim__stream_on_read(morsim__conn *c, ssize_t nread);
void morsim__streams_flush(morsim__net *n);
void morsim__stream_detach(morsim__conn *c);
/* fleet.c: the fleets' aggregate streams (world/fleet.h), bound after the
 * components' streams on the same port rules; their connections are
 * CONN_STREAM connections of a morsim__stream whose `fleet` is set. */
int morsim__fleets_start(morsim__net *n);
void morsim__fleet_on_read(morsim__conn *c);
void morsim__fleets_close(morsim__net *n);
void morsim__sync_on_connection(uv_stream_t *server, int status);
void morsim__sync_on_read(morsim__conn *c, ssize_t nread);
void morsim__sync_detach(morsim__conn *c);
/* 1 while some sync client gates the world: every lockstep client, and the
 * first MORSE-mode one (later MORSE-mode clients wait, as in MORSE's
 * listen backlog). */
int morsim__sync_gating(const morsim__net *n);
/* 1 when a tick may run now (every gating client has released one). */
int morsim__sync_ready(morsim__net *n);
/* Consumes one tick of credit from every sync client; acknowledges
 * lockstep lines whose ticks have all run. */
void morsim__sync_after_tick(morsim__net *n);

/* sender.c: the sender thread that writes stream lines in morsim_world_run
 * (see there for when it runs). start: from morsim__net_run, 1 if it runs;
 * stop: from morsim__net_close, after every connection is closed.
 * write_line: 1 if the sender took the line (its own reference), 0 if the
 * loop thread must write it. kick: after a tick, wakes the sender if lines
 * were handed over. */
int morsim__sender_start(morsim__net *n);
void morsim__sender_stop(morsim__net *n);
int morsim__sender_write_line(morsim__conn *c, morsim__line *line);
void morsim__sender_detach(morsim__conn *c);
/* Bytes of lines the sender holds for c (waiting, and the rest of the one
 * in flight; not those of a batch it is sending right now), also kept in
 * c->tx_held. Loop thread. */
size_t morsim__sender_held(morsim__conn *c);
void morsim__sender_kick(morsim__net *n);

/* view.c: the live view, a Foxglove WebSocket server (libwebsockets on
 * this loop). Its viewers' service requests use connection ids with
 * MORSIM__VIEW_CONN set (never a slot of the connection table); their
 * answers come back through morsim__view_reply. */
#define MORSIM__VIEW_CONN (1ull << 62)
int morsim__view_start(morsim__net *n);
/* The progress callback's timer, if the world has one (progress.c). */
void morsim__progress_start(morsim__net *n);
void morsim__progress_close(morsim__net *n);
void morsim__view_close(morsim__net *n);
void morsim__view_free(morsim__net *n);
/* The bound port, or -1. */
int morsim__view_port(const morsim__net *n);
/* 1 while a viewer subscribes to the component's channels. */
int morsim__view_wants(morsim__net *n, const morsim__object *o);
void morsim__view_publish(morsim__net *n, morsim__object *o, const char *line, size_t len);
/* After every driven tick: "/tf", "/scene" and time when due. */
void morsim__view_after_tick(morsim__net *n);
void morsim__view_reply(morsim__net *n, uint64_t conn, const char *line, size_t len);
void morsim__view_log(morsim__net *n, int level, const char *msg);

/* loop.c */
/* Runs one tick with its service side and flushes what it produced. */
void morsim__net_tick(morsim__net *n);
/* Re-evaluates whether ticks may run (a sync trigger arrived, a sync client
 * left, the strategy changed). */
void morsim__net_reschedule(morsim__net *n);
void morsim__net_handle_closed(uv_handle_t *h);

#endif
