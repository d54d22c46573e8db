/* The tick driver and the public entry points that need the loop: run,
 * attach/detach, poll, stop. One design for the three ways to run. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "morsim/uv.h"
#include "net/net.h"
#include "services/services.h"

/* Real-time pacing catches up on at most this much simulated time per
 * timer callback; a longer stall drops its backlog (as MORSE's Best Effort
 * drops frames) rather than running a burst that would stall I/O. */
#define MAX_CATCH_UP_S 0.5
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
  free(c->batches);
  free(c);
}

/* ------------------------------------------------------------ io hooks */

static void io_reply(void *ctx, uint64_t conn, const char *line, size_t len) {
  morsim__net *n = ctx;
  morsim__conn *c = morsim__conn_get(n, conn);
  if (!c) return; /* gone: the answer has nobody to go to */
  morsim__buf_append(&c->out, line, len);
  if (n->w->in_manual_step) return;
  morsim__conn_flush(c);
  if (c->eof) morsim__conn_close_if_done(c);
}

static int io_stream_wanted(void *ctx, morsim__object *o) {
  morsim__stream *s = o->stream_handle;
  return s && s->nclients > 0;
}

static void io_publish(void *ctx, morsim__object *o, const char *data, size_t len) {
  morsim__stream *s = o->stream_handle;
  morsim__line *line = malloc(sizeof *line + len);
  if (!line) return;
  line->refs = 1;
  line->len = len;
  memcpy(line->data, data, len);
  for (morsim__conn *c = s->clients; c; c = c->next_in_stream) morsim__conn_write_line(c, line);
  morsim__line_unref(line);
}

/* ------------------------------------------------------------- driver */

static void on_timer(uv_timer_t *t);
static void on_idle(uv_idle_t *i);

static uint64_t tick_ns(const morsim__net *n) {
  double ns = 1e9 / (n->w->tick_rate * n->w->time_scale);
  return (uint64_t)(ns < 1 ? 1 : ns);
}

static void reset_pace(morsim__net *n) {
  n->pace_base_ns = uv_hrtime();
  n->pace_base_tick = n->w->ticks;
  n->pace_scale = n->w->time_scale;
}

void morsim__net_tick(morsim__net *n) {
  morsim__services_tick(n->w);
  if (n->nsync) morsim__sync_after_tick(n);
}

static int gated(const morsim__net *n) { return n->w->time_sync && n->nsync > 0; }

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

void morsim__net_reschedule(morsim__net *n) {
  morsim_world *w = n->w;
  if (!n->driving || n->shutting_down) return;
  if (w->quit_requested || n->async_stop) {
    if (uv_is_active((uv_handle_t *)&n->idle)) uv_idle_stop(&n->idle);
    if (n->stop_flag == 0) {
      n->stop_flag = 1;
      uv_timer_stop(&n->timer);
      if (n->running) uv_timer_start(&n->timer, on_drain, 0, 0);
    }
    return;
  }
  if (gated(n)) {
    uv_timer_stop(&n->timer);
    if (morsim__sync_ready(n)) uv_idle_start(&n->idle, on_idle);
    else uv_idle_stop(&n->idle);
    n->pace_base_ns = 0; /* re-anchor real-time pacing when freed */
    return;
  }
  if (w->time_strategy == MORSIM_TIME_FAST) {
    uv_timer_stop(&n->timer);
    uv_idle_start(&n->idle, on_idle);
    n->pace_base_ns = 0;
    return;
  }
  uv_idle_stop(&n->idle);
  if (n->pace_base_ns == 0 || n->pace_scale != w->time_scale) reset_pace(n);
  if (!uv_is_active((uv_handle_t *)&n->timer)) uv_timer_start(&n->timer, on_timer, 0, 0);
}

static void on_idle(uv_idle_t *i) {
  morsim__net *n = i->data;
  if (n->w->quit_requested || n->async_stop || (gated(n) && !morsim__sync_ready(n))) {
    morsim__net_reschedule(n);
    return;
  }
  morsim__net_tick(n);
  if (n->w->quit_requested || gated(n)) morsim__net_reschedule(n);
}

static void on_timer(uv_timer_t *t) {
  morsim__net *n = t->data;
  morsim_world *w = n->w;
  if (gated(n) || w->time_strategy == MORSIM_TIME_FAST || w->quit_requested) {
    morsim__net_reschedule(n);
    return;
  }
  if (n->pace_base_ns == 0 || n->pace_scale != w->time_scale) reset_pace(n);
  uint64_t now = uv_hrtime(), step = tick_ns(n);
  uint64_t due = n->pace_base_tick + (now - n->pace_base_ns) / step + 1;
  int ran = 0, max_ran = (int)(w->tick_rate * MAX_CATCH_UP_S);
  if (max_ran < 10) max_ran = 10;
  while (w->ticks < due && ran < max_ran && !w->quit_requested && !gated(n)) {
    morsim__net_tick(n);
    ran++;
  }
  if (w->ticks < due) {
    /* Too far behind: drop the backlog, as Best Effort drops frames. */
    reset_pace(n);
  }
  if (w->quit_requested || gated(n)) {
    morsim__net_reschedule(n);
    return;
  }
  uint64_t next = n->pace_base_ns + (w->ticks - n->pace_base_tick) * step;
  now = uv_hrtime();
  uint64_t wait_ms = next > now ? (next - now + 999999) / 1000000 : 0;
  uv_timer_start(&n->timer, on_timer, wait_ms, 0);
}

static void on_wake(uv_async_t *a) {
  morsim__net *n = a->data;
  morsim__net_reschedule(n);
}

void morsim__net_drive(morsim__net *n) {
  /* A stop requested before the loop started still counts: async_stop is
   * only cleared once a run has honoured it. */
  n->driving = 1;
  n->stop_flag = 0;
  n->pace_base_ns = 0;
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

  if (w->time_sync) {
    err = morsim__net_listen(n, w->sync_port_cfg, 1, morsim__sync_on_connection, n, &n->sync,
                             &n->sync_port);
    if (err)
      return morsim__world_fail(w, MORSIM_EPORT, "cannot bind the time-sync port %s:%d: %s",
                                w->bind_address, w->sync_port_cfg, uv_strerror(err));
    morsim__log(w, MORSIM_LOG_INFO, "time-sync port listening on %d", n->sync_port);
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
    n->streams[i].obj->stream_handle = NULL;
  }
  morsim__net_close_listener(n, n->service);
  morsim__net_close_listener(n, n->sync);
  n->service = n->sync = NULL;
  uv_close((uv_handle_t *)&n->timer, static_closed);
  uv_close((uv_handle_t *)&n->idle, static_closed);
  uv_close((uv_handle_t *)&n->wake, static_closed);
  n->w->io.reply = NULL;
  n->w->io.stream_wanted = NULL;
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
  free(n->streams);
  free(n);
}

/* -------------------------------------------------------- public API */

static morsim__net *net_of(morsim_world *w) { return w ? w->net : NULL; }

int morsim_world_run(morsim_world *w) {
  if (!w) return MORSIM_EINVAL;
  morsim__buf_clear(&w->errmsg);
  if (!w->started) {
    int rc = morsim_world_start(w);
    if (rc) return rc;
  }
  morsim__net *n = net_of(w);
  if (n->attached) return morsim__world_fail(w, MORSIM_ESTATE, "the world is attached to a host loop");
  if (n->running) return morsim__world_fail(w, MORSIM_ESTATE, "the world is already running");
  n->running = 1;
  morsim__net_drive(n);
  uv_run(n->loop, UV_RUN_DEFAULT);
  n->running = 0;
  n->driving = 0;
  n->async_stop = 0; /* honoured */
  uv_idle_stop(&n->idle);
  uv_timer_stop(&n->timer);
  morsim__buf_clear(&w->errmsg); /* what services failed at while running is not this call's failure */
  return 0;
}

int morsim_world_attach(morsim_world *w, uv_loop_t *loop) {
  if (!w) return MORSIM_EINVAL;
  morsim__buf_clear(&w->errmsg);
  if (!loop) return morsim__world_fail(w, MORSIM_EINVAL, "attach: the host loop is NULL");
  if (w->started) return morsim__world_fail(w, MORSIM_ESTATE, "attach before the world starts");
  w->attach_loop = loop;
  int rc = morsim_world_start(w);
  w->attach_loop = NULL;
  if (rc) return rc;
  morsim__net_drive(net_of(w));
  return 0;
}

int morsim_world_detach(morsim_world *w) {
  if (!w) return MORSIM_EINVAL;
  morsim__buf_clear(&w->errmsg);
  morsim__net *n = net_of(w);
  if (!n || !n->attached) return morsim__world_fail(w, MORSIM_ESTATE, "detach: the world is not attached to a host loop");
  morsim__net_close(n);
  return 0;
}

int morsim_world_poll(morsim_world *w) {
  if (!w) return MORSIM_EINVAL;
  morsim__buf_clear(&w->errmsg);
  morsim__net *n = net_of(w);
  if (!n) return morsim__world_fail(w, MORSIM_ESTATE, "start the world first");
  if (n->attached || n->running)
    return morsim__world_fail(w, MORSIM_ESTATE, "the loop is driven elsewhere");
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
  uv_run(n->loop, UV_RUN_NOWAIT);
  morsim__buf_clear(&w->errmsg); /* what services failed at meanwhile is not this call's failure */
  return 0;
}

int morsim_world_stop(morsim_world *w) {
  if (!w) return MORSIM_EINVAL;
  morsim__buf_clear(&w->errmsg);
  morsim__net *n = net_of(w);
  if (!n) return morsim__world_fail(w, MORSIM_EINVAL, "stop: the world has not started");
  n->async_stop = 1;
  morsim__net_reschedule(n);
  return 0;
}

int morsim_world_stop_async(morsim_world *w) {
  morsim__net *n = net_of(w);
  if (!n) return MORSIM_EINVAL;
  n->async_stop = 1;
  return uv_async_send(&n->wake);
}
