/* The tick driver: when ticks run, for every strategy, on the world's own
 * loop or a host's; and what api/'s run calls need from the loop. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cluster/cluster.h"
#include "morsim/uv.h"
#include "net/net.h"
#include "services/services.h"
#include "world/fleet.h"
#include "world/record.h"

#define QUIT_DRAIN_MS 1000

static void static_closed(uv_handle_t *h) {
  morsim__net *n = h->data;
  n->open_handles--;
}

void morsim__net_handle_closed(uv_handle_t *h) {
  morsim__conn *c = h->data;
  morsim__net *n = c->net;
  n->open_handles--;
  morsim__reqparser_free(&c->in);
  morsim__buf_free(&c->out);
  morsim__line_unref(c->pending);
  free(c->runs);
  free(c);
}

/* ------------------------------------------------------------ io hooks */

static void io_reply(void *ctx, uint64_t conn, const char *line, size_t len) {
  morsim__net *n = ctx;
  if (MORSIM__RECORDING(n->w)) morsim__record_answers(n->w, conn, line, len);
  if (conn & MORSIM__CLUSTER_CONN) { /* a client of another node: back over DDS */
    morsim__cluster_answer(n->w, conn, line, len);
    return;
  }
  if (conn & MORSIM__VIEW_CONN) {
    morsim__view_reply(n, conn, line, len);
    return;
  }
  morsim__conn *c = morsim__conn_get(n, conn);
  if (!c) return; /* gone: the answer has nobody to go to */
  morsim__buf_append(&c->out, line, len);
  if (n->w->in_manual_step) return;
  morsim__conn_flush(c);
  if (c->eof) morsim__conn_close_if_done(c);
}

static int io_stream_wanted(void *ctx, morsim__object *o) {
  morsim__net *n = ctx;
  morsim__stream *s = morsim__object_stream_handle(o);
  return (s && s->nclients > 0) || morsim__view_wants(n, o) || morsim__cluster_stream_wanted(n->w, o);
}

static void io_publish(void *ctx, morsim__object *o, const char *data, size_t len) {
  morsim__net *n = ctx;
  morsim__stream *s = morsim__object_stream_handle(o);
  morsim__view_publish(n, o, data, len);
  morsim__cluster_stream_publish(n->w, o, data, len); /* other nodes' readers */
  morsim__stream_send(s, data, len);
}

/* Fleets (net/fleet.c): the aggregate line goes out as a stream line. */
static int io_fleet_wanted(void *ctx, struct morsim__fleet *f) {
  (void)ctx;
  morsim__stream *s = f->sensor_handle;
  return s && s->nclients > 0;
}

static void io_fleet_publish(void *ctx, struct morsim__fleet *f, const char *data, size_t len) {
  (void)ctx;
  morsim__stream_send(f->sensor_handle, data, len);
}

static void io_retime(void *ctx) { morsim__net_reschedule(ctx); }

static void io_log(void *ctx, int level, const char *msg) { morsim__view_log(ctx, level, msg); }

/* ------------------------------------------------------------- driver
 *
 * One driver for every strategy. Paced worlds (Best Effort, Fixed Simulation
 * Step) have tick k due at pace_base_ns + (k - pace_base_tick) * pace_step_ns;
 * a one-shot timer sleeps until the next one. A world that is behind, or
 * unthrottled, runs from the idle handle instead: with an idle handle active
 * the loop polls its sockets with a zero timeout on every pass, and each
 * pass runs ticks for at most one slice of wall time (at least one tick), so
 * every socket is served between slices whatever the load. The timer is
 * never re-armed with 0 ms: libuv 1.44 runs such a timer again in the same
 * pass (libuv issue 4245), which starved every socket and every signal. */

/* Ticks run back to back for at most this long before sockets are served. */
#define SLICE_NS 4000000ull
/* Best Effort catches up on at most this much wall time after a stall;
 * older ticks are dropped, as MORSE's Best Effort dropped frames. */
#define CATCH_UP_NS 500000000ull
/* Fixed Simulation Step never bursts: lateness beyond this many ticks, or
 * this much wall time if longer (the timer's own lateness, a millisecond or
 * two), moves the schedule instead of being caught up. */
#define FIXED_STEP_SLACK 2
#define FIXED_STEP_SLACK_NS 4000000ull
/* The real-time factor is measured over windows of this much wall time. */
#define RTF_WINDOW_NS 1000000000ull
#define RTF_LOW 0.9

static void on_timer(uv_timer_t *t);
static void on_idle(uv_idle_t *i);

static uint64_t tick_ns(const morsim__net *n) {
  double ns = 1e9 / (n->w->tick_rate * n->w->time_scale);
  return (uint64_t)(ns < 1 ? 1 : ns);
}

/* Restarts the schedule: tick (ticks + 1) is due at `first_due`. */
static void anchor(morsim__net *n, uint64_t first_due) {
  n->pace_base_ns = first_due;
  n->pace_base_tick = n->w->ticks;
  n->pace_step_ns = tick_ns(n);
  n->pace_scale = n->w->time_scale;
  n->paced = 1;
}

static uint64_t next_due(const morsim__net *n) {
  return n->pace_base_ns + (n->w->ticks - n->pace_base_tick) * n->pace_step_ns;
}

static int stopping(const morsim__net *n) { return n->w->quit_requested || n->async_stop; }

static int gated(const morsim__net *n) { return n->w->time_sync && morsim__sync_gating(n); }

/* Closes a real-time-factor window when one is due; in paced modes, says
 * once when the world falls behind and once when it keeps up again. */
static void measure(morsim__net *n, uint64_t now) {
  morsim_world *w = n->w;
  if (n->rtf_wall0 == 0) {
    n->rtf_wall0 = now;
    n->rtf_tick0 = w->ticks;
    return;
  }
  uint64_t span = now - n->rtf_wall0;
  if (span < RTF_WINDOW_NS) return;
  double rtf = (double)(w->ticks - n->rtf_tick0) / w->tick_rate / ((double)span * 1e-9);
  w->stats.real_time_factor = rtf;
  n->rtf_wall0 = now;
  n->rtf_tick0 = w->ticks;
  if (w->time_strategy == MORSIM_TIME_UNTHROTTLED || gated(n)) return;
  if (!n->behind_warned && rtf < RTF_LOW * w->time_scale) {
    n->behind_warned = 1;
    morsim__log(w, MORSIM_LOG_WARNING,
                "falling behind real time: %.3g simulated seconds per second where %g are asked; "
                "ticking as fast as possible, sockets are still served between ticks",
                rtf, w->time_scale);
  } else if (n->behind_warned && rtf >= RTF_LOW * w->time_scale) {
    n->behind_warned = 0;
    morsim__log(w, MORSIM_LOG_WARNING, "keeping up with real time again: %.3g simulated seconds per second",
                rtf);
  }
}

/* The measurement restarts when what it compares against changes. */
static void restart_window(morsim__net *n) { n->rtf_wall0 = 0; }

/* Does the cluster's time hold the next tick (lib/cluster/)? It polls DDS
 * first; a held loop sleeps until DDS wakes it. A hold longer than two
 * ticks re-anchors real-time pacing (a join moves the tick count, and a
 * long wait is not to be caught up in a burst). */
static int held(morsim__net *n) {
  if (!n->cluster_on) return 0;
  morsim__cluster_poll(n->w);
  int hold = !morsim__cluster_ready(n->w);
  uint64_t now = uv_hrtime();
  if (hold && !n->held) {
    n->held = 1;
    n->held_since = now;
    if (n->w->cluster_status) n->w->cluster_status->held_ticks++;
  } else if (!hold && n->held) {
    n->held = 0;
    if (now - n->held_since > 2 * tick_ns(n) && n->paced) {
      n->paced = 0;
      restart_window(n);
    }
  }
  return hold;
}

void morsim__net_tick(morsim__net *n) {
  morsim__world_tick(n->w);
  if (n->nsync) morsim__sync_after_tick(n);
  if (n->cluster_on) morsim__cluster_after_tick(n->w); /* this node's state, to the others */
  if (n->view) morsim__view_after_tick(n);
  if (n->sender) morsim__sender_kick(n); /* this tick's lines go out on the sender thread */
  morsim__net_check_budget(n);
}

static void on_drain(uv_timer_t *t) {
  morsim__net *n = t->data;
  /* Quit: stop once every answer has left, or after a bounded wait. */
  int busy = 0;
  for (int i = 0; i < n->nslots; i++) {
    morsim__conn *c = n->slots[i];
    if (c && c->kind == CONN_SERVICE && (c->out.len || uv_stream_get_write_queue_size((uv_stream_t *)&c->tcp)))
      busy = 1;
  }
  if (!busy || ++n->stop_flag > QUIT_DRAIN_MS / 10) {
    if (n->running) uv_stop(n->loop);
    return;
  }
  uv_timer_start(&n->timer, on_drain, 10, 0);
}

/* Sleeps until the next due tick, or runs from the idle handle if it is
 * due already. Never a 0 ms timer. */
static void arm(morsim__net *n, uint64_t now) {
  uint64_t due = next_due(n);
  if (due <= now) {
    uv_timer_stop(&n->timer);
    uv_idle_start(&n->idle, on_idle);
    return;
  }
  uv_idle_stop(&n->idle);
  uv_update_time(n->loop); /* the timer counts from the loop's cached time */
  uv_timer_start(&n->timer, on_timer, (due - now + 999999) / 1000000, 0);
}

void morsim__net_reschedule(morsim__net *n) {
  morsim_world *w = n->w;
  if (!n->driving || n->shutting_down) return;
  if (stopping(n)) {
    if (uv_is_active((uv_handle_t *)&n->idle)) uv_idle_stop(&n->idle);
    if (n->stop_flag == 0) {
      n->stop_flag = 1;
      uv_timer_stop(&n->timer);
      if (n->running) uv_timer_start(&n->timer, on_drain, 1, 0);
    }
    return;
  }
  if (held(n)) { /* the cluster's wake or timer reschedules */
    uv_timer_stop(&n->timer);
    uv_idle_stop(&n->idle);
    return;
  }
  if (gated(n)) {
    uv_timer_stop(&n->timer);
    if (morsim__sync_ready(n)) uv_idle_start(&n->idle, on_idle);
    else uv_idle_stop(&n->idle);
    if (n->paced) restart_window(n);
    n->paced = 0; /* re-anchor real-time pacing when freed */
    return;
  }
  if (w->time_strategy == MORSIM_TIME_UNTHROTTLED) {
    uv_timer_stop(&n->timer);
    uv_idle_start(&n->idle, on_idle);
    if (n->paced) restart_window(n);
    n->paced = 0;
    return;
  }
  uint64_t now = uv_hrtime();
  if (!n->paced) {
    anchor(n, now);
    restart_window(n);
    uv_timer_stop(&n->timer);
  } else if (n->pace_scale != w->time_scale) {
    /* A new time scale applies from the next tick: it comes at its old
     * time or one new step from now, whichever is sooner. */
    uint64_t old_next = next_due(n), soon = now + tick_ns(n);
    anchor(n, old_next < soon ? old_next : soon);
    restart_window(n);
    uv_timer_stop(&n->timer);
  }
  if (uv_is_active((uv_handle_t *)&n->idle) || uv_is_active((uv_handle_t *)&n->timer)) return;
  arm(n, now);
}

/* Paced ticks: runs what is due, for one slice at most, then sleeps or
 * comes back after the loop has served the sockets. */
static void pump(morsim__net *n) {
  morsim_world *w = n->w;
  uint64_t start = uv_hrtime(), now = start;
  if (!n->paced || n->pace_scale != w->time_scale) {
    morsim__net_reschedule(n);
    return;
  }
  uint64_t due = next_due(n);
  if (due < now) {
    uint64_t limit = CATCH_UP_NS;
    if (w->time_strategy == MORSIM_TIME_FAST) {
      limit = FIXED_STEP_SLACK * n->pace_step_ns;
      if (limit < FIXED_STEP_SLACK_NS) limit = FIXED_STEP_SLACK_NS;
    }
    if (now - due > limit) anchor(n, now - limit);
  }
  while (next_due(n) <= now && !stopping(n) && !gated(n) && !held(n)) {
    morsim__net_tick(n);
    now = uv_hrtime();
    if (now - start >= SLICE_NS) break;
  }
  measure(n, now);
  if (stopping(n) || gated(n) || n->held) {
    morsim__net_reschedule(n);
    return;
  }
  arm(n, now);
}

static void on_idle(uv_idle_t *i) {
  morsim__net *n = i->data;
  morsim_world *w = n->w;
  if (stopping(n) || held(n)) {
    morsim__net_reschedule(n);
    return;
  }
  if (gated(n)) {
    /* Released ticks, one a pass: the sync clients see each one. */
    if (!morsim__sync_ready(n)) {
      morsim__net_reschedule(n);
      return;
    }
    morsim__net_tick(n);
    measure(n, uv_hrtime());
    if (stopping(n) || !gated(n) || !morsim__sync_ready(n)) morsim__net_reschedule(n);
    return;
  }
  if (w->time_strategy == MORSIM_TIME_UNTHROTTLED) {
    morsim__net_tick(n);
    measure(n, uv_hrtime());
    if (stopping(n) || gated(n)) morsim__net_reschedule(n);
    return;
  }
  pump(n);
}

static void on_timer(uv_timer_t *t) {
  morsim__net *n = t->data;
  if (stopping(n) || gated(n) || n->w->time_strategy == MORSIM_TIME_UNTHROTTLED) {
    morsim__net_reschedule(n);
    return;
  }
  pump(n);
}

static void on_wake(uv_async_t *a) {
  morsim__net *n = a->data;
  morsim__net_reschedule(n);
}

/* DDS has samples (from its threads, through cluster_wake), or the
 * cluster timer fired: take them, then see whether ticks may run. */
static void on_cluster(uv_async_t *a) {
  morsim__net *n = a->data;
  morsim__cluster_poll(n->w);
  if (n->held || !n->driving) morsim__net_reschedule(n);
}

static void on_cluster_timer(uv_timer_t *t) {
  morsim__net *n = t->data;
  morsim__cluster_poll(n->w);
  if (n->held || !n->driving) morsim__net_reschedule(n);
}

static void cluster_wake(void *ctx) {
  morsim__net *n = ctx;
  uv_async_send(&n->cluster_wake);
}

void morsim__net_drive(morsim__net *n) {
  /* A stop requested before the loop started still counts: async_stop is
   * only cleared once a run has honoured it. */
  n->driving = 1;
  n->stop_flag = 0;
  n->paced = 0;
  restart_window(n);
  morsim__progress_start(n);
  morsim__net_reschedule(n);
}

/* -------------------------------------------------------- start/close */

int morsim__net_start(morsim_world *w, uv_loop_t *loop) {
  morsim__net *n = calloc(1, sizeof *n);
  if (!n) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  n->w = w;
  w->net = n;
  if (loop) {
    n->loop = loop;
    n->attached = 1;
  } else {
    int err = uv_loop_init(&n->own_loop);
    if (err) return morsim__world_fail(w, err, "cannot create an event loop: %s", uv_strerror(err));
    n->own_loop_init = 1;
    n->loop = &n->own_loop;
  }
  uv_timer_init(n->loop, &n->timer);
  uv_idle_init(n->loop, &n->idle);
  uv_async_init(n->loop, &n->wake, on_wake);
  n->timer.data = n->idle.data = n->wake.data = n;
  n->open_handles += 3;
  if (n->attached) uv_unref((uv_handle_t *)&n->wake); /* never keep the host loop alive */

  w->io.ctx = n;
  w->io.reply = io_reply;
  w->io.stream_wanted = io_stream_wanted;
  w->io.publish = io_publish;
  w->io.retime = io_retime;
  w->io.fleet_wanted = io_fleet_wanted;
  w->io.fleet_publish = io_fleet_publish;

  if (strcmp(w->bind_address, "127.0.0.1") != 0 && strcmp(w->bind_address, "::1") != 0 &&
      strcmp(w->bind_address, "localhost") != 0)
    morsim__log(w, MORSIM_LOG_WARNING,
                "binding %s: every client that can reach it controls the simulation (no authentication)",
                w->bind_address);

  int first = w->service_port_cfg, tries = first ? 11 : 1;
  int err = morsim__net_listen(n, first, tries, morsim__service_on_connection, n, &n->service,
                               &n->service_port);
  if (err) {
    if (first)
      return morsim__world_fail(w, MORSIM_EPORT, "Couldn't bind the socket server! Port busy? (tried %s:%d-%d: %s)",
                                w->bind_address, first, first + tries - 1, uv_strerror(err));
    return morsim__world_fail(w, MORSIM_EPORT, "Couldn't bind the socket server on %s: %s",
                              w->bind_address, uv_strerror(err));
  }
  morsim__log(w, MORSIM_LOG_INFO, "Socket service manager now listening on port %d.", n->service_port);

  int rc = morsim__streams_start(n);
  if (rc) return rc;
  rc = morsim__fleets_start(n);
  if (rc) return rc;

  if (w->time_sync) {
    err = morsim__net_listen(n, w->sync_port_cfg, 1, morsim__sync_on_connection, n, &n->sync,
                             &n->sync_port);
    if (err)
      return morsim__world_fail(w, MORSIM_EPORT, "cannot bind the time-sync port %s:%d: %s",
                                w->bind_address, w->sync_port_cfg, uv_strerror(err));
    morsim__log(w, MORSIM_LOG_INFO, "time-sync port listening on %d", n->sync_port);
  }
  if (w->view_port_cfg >= 0) {
    rc = morsim__view_start(n);
    if (rc) return rc;
    w->io.log = io_log;
  }
  if (w->cluster.node[0]) {
    uv_async_init(n->loop, &n->cluster_wake, on_cluster);
    uv_timer_init(n->loop, &n->cluster_timer);
    n->cluster_wake.data = n->cluster_timer.data = n;
    n->open_handles += 2;
    n->cluster_on = 1;
    if (n->attached) {
      uv_unref((uv_handle_t *)&n->cluster_wake);
      uv_unref((uv_handle_t *)&n->cluster_timer);
    }
    rc = morsim__cluster_start(w, cluster_wake, n);
    if (rc) return rc;
    /* A quarter lease: the liveliness is asserted well within it. */
    uint64_t every = (uint64_t)(w->cluster.lease * 250.0);
    uv_timer_start(&n->cluster_timer, on_cluster_timer, every ? every : 1, every ? every : 1);
  }
  return 0;
}

void morsim__net_close(morsim__net *n) {
  if (!n || n->shutting_down) return;
  n->shutting_down = 1;
  n->driving = 0;
  for (int i = 0; i < n->nslots; i++)
    if (n->slots[i]) morsim__conn_close(n->slots[i]);
  for (int i = 0; i < n->nstreams; i++) {
    morsim__net_close_listener(n, n->streams[i].server);
    n->streams[i].server = NULL;
    if (n->streams[i].obj->cold) n->streams[i].obj->cold->stream_handle = NULL;
  }
  morsim__fleets_close(n);
  if (n->cluster_on) {
    /* DDS first: once it is stopped, its threads wake nothing. */
    morsim__cluster_stop(n->w);
    uv_close((uv_handle_t *)&n->cluster_wake, static_closed);
    uv_close((uv_handle_t *)&n->cluster_timer, static_closed);
    n->cluster_on = 0;
  }
  morsim__sender_stop(n); /* after every connection's close: it retires their writers */
  morsim__net_close_listener(n, n->service);
  morsim__net_close_listener(n, n->sync);
  n->w->io.log = NULL;
  morsim__view_close(n);
  morsim__progress_close(n);
  n->service = n->sync = NULL;
  uv_close((uv_handle_t *)&n->timer, static_closed);
  uv_close((uv_handle_t *)&n->idle, static_closed);
  uv_close((uv_handle_t *)&n->wake, static_closed);
  n->w->io.reply = NULL;
  n->w->io.stream_wanted = NULL;
  n->w->io.fleet_wanted = NULL;
  n->w->io.retime = NULL;
}

void morsim__net_free(morsim__net *n) {
  if (!n) return;
  morsim__net_close(n);
  /* Our handles finish closing on the next loop iterations. */
  while (n->open_handles > 0 && uv_run(n->loop, UV_RUN_NOWAIT)) {
  }
  if (n->own_loop_init) {
    uv_run(n->loop, UV_RUN_DEFAULT);
    uv_loop_close(n->loop);
  }
  free(n->slots);
  free(n->gens);
  free(n->free_slots);
  morsim__view_free(n);
  /* Every line is back by now (connections closed, sender joined): the
   * spare slots hold the last reused line of each stream. */
  for (int i = 0; i < n->nstreams; i++) free(n->streams[i].spare);
  for (int i = 0; i < n->nfleet_streams; i++) free(n->fleet_streams[i].spare);
  free(n->streams);
  free(n->fleet_streams);
  free(n);
}

/* ------------------------------------------- what api/'s run calls use */

void morsim__net_run(morsim__net *n) {
  n->running = 1;
  morsim__sender_start(n); /* stream lines are written on a second thread (sender.c) */
  morsim__net_drive(n);
  uv_run(n->loop, UV_RUN_DEFAULT);
  n->running = 0;
  n->driving = 0;
  n->async_stop = 0; /* honoured */
  uv_idle_stop(&n->idle);
  uv_timer_stop(&n->timer);
}

void morsim__net_poll(morsim__net *n) {
  /* What manual steps queued goes out now. */
  for (int i = 0; i < n->nslots; i++) {
    morsim__conn *c = n->slots[i];
    if (!c) continue;
    if (c->kind == CONN_STREAM && c->pending && !c->inflight) {
      morsim__line *l = c->pending;
      c->pending = NULL;
      morsim__conn_write_line(c, l);
      morsim__line_unref(l);
    }
    if (c->out.len) morsim__conn_flush(c);
  }
  morsim__sender_kick(n);
  uv_run(n->loop, UV_RUN_NOWAIT);
}

void morsim__net_stop(morsim__net *n) {
  n->async_stop = 1;
  morsim__net_reschedule(n);
}

int morsim__net_stop_async(morsim__net *n) {
  n->async_stop = 1;
  return uv_async_send(&n->wake);
}
