/* Connections: the id table, reads into each connection's own buffer,
 * bounded writes, and closing. */
#include <stdlib.h>
#include <string.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>

#include "cluster/cluster.h"
#include "net/net.h"
#include "services/services.h"


static int take_slot(morsim__net *n, morsim__conn *c) {
  if (n->nfree) {
    int s = n->free_slots[--n->nfree];
    n->slots[s] = c;
    return s;
  }
  if (n->nslots == n->capslots) {
    int cap = n->capslots ? n->capslots * 2 : 64;
    morsim__conn **slots = realloc(n->slots, sizeof *slots * (size_t)cap);
    if (!slots) return -1;
    n->slots = slots;
    uint32_t *gens = realloc(n->gens, sizeof *gens * (size_t)cap);
    if (!gens) return -1;
    n->gens = gens;
    int *fr = realloc(n->free_slots, sizeof *fr * (size_t)cap);
    if (!fr) return -1;
    n->free_slots = fr;
    for (int i = n->capslots; i < cap; i++) n->gens[i] = 1;
    n->capslots = cap;
  }
  n->slots[n->nslots] = c;
  return n->nslots++;
}

morsim__conn *morsim__conn_get(morsim__net *n, uint64_t id) {
  uint32_t slot = (uint32_t)(id & 0xffffffffu), gen = (uint32_t)(id >> 32);
  if (!n || slot >= (uint32_t)n->nslots || n->gens[slot] != gen) return NULL;
  morsim__conn *c = n->slots[slot];
  return c && !c->closing ? c : NULL;
}

morsim__conn *morsim__conn_new(morsim__net *n, morsim__conn_kind kind, uv_stream_t *server) {
  morsim_world *w = n->w;
  morsim__conn *c = calloc(1, sizeof *c);
  if (!c) return NULL;
  c->net = n;
  c->kind = kind;
  morsim__reqparser_init(&c->in, kind == CONN_STREAM ? MORSIM__MAX_STREAM_LINE : MORSIM__REQ_MAX_LINE);
  uv_tcp_init(n->loop, &c->tcp);
  c->tcp.data = c;
  n->open_handles++;
  if (uv_accept(server, (uv_stream_t *)&c->tcp) != 0) {
    c->closing = 1;
    uv_close((uv_handle_t *)&c->tcp, morsim__net_handle_closed);
    return NULL;
  }
  int slot = take_slot(n, c);
  if (slot < 0 || n->nconns >= w->max_connections) {
    if (slot >= 0) {
      n->slots[slot] = NULL;
      n->free_slots[n->nfree++] = slot;
    }
    morsim__log(w, MORSIM_LOG_WARNING, "refusing a connection: the limit of %d connections is reached",
                w->max_connections);
    if (kind == CONN_SERVICE) {
      static const char msg[] =
          " FAILED \"Connection refused: the simulator's connection limit is reached\"\n";
      uv_buf_t b = uv_buf_init((char *)msg, sizeof msg - 1);
      uv_try_write((uv_stream_t *)&c->tcp, &b, 1);
    }
    c->closing = 1;
    uv_close((uv_handle_t *)&c->tcp, morsim__net_handle_closed);
    return NULL;
  }
  c->id = ((uint64_t)n->gens[slot] << 32) | (uint32_t)slot;
  n->nconns++;
  uv_tcp_nodelay(&c->tcp, 1);
  uv_read_start((uv_stream_t *)&c->tcp, morsim__net_alloc_cb, morsim__conn_on_read);
  return c;
}

void morsim__net_alloc_cb(uv_handle_t *h, size_t suggested, uv_buf_t *buf) {
  morsim__conn *c = h->data;
  char *p = NULL;
  /* Reads land in the connection's own buffer: no copy before parsing. */
  size_t want = c->kind == CONN_SERVICE ? 16384 : 65536;
  size_t room = morsim__reqparser_space(&c->in, want, &p);
  *buf = uv_buf_init(p, (unsigned)(room > 65536 ? 65536 : room));
}

void morsim__conn_pause_reading(morsim__conn *c) {
  if (!c->read_paused && !c->closing) uv_read_stop((uv_stream_t *)&c->tcp);
  c->read_paused = 1;
}

void morsim__conn_resume_reading(morsim__conn *c) {
  if (c->read_paused && !c->closing && !c->eof)
    uv_read_start((uv_stream_t *)&c->tcp, morsim__net_alloc_cb, morsim__conn_on_read);
  c->read_paused = 0;
}

void morsim__conn_on_read(uv_stream_t *s, ssize_t nread, const uv_buf_t *buf) {
  (void)buf;
  morsim__conn *c = s->data;
  if (nread == 0) return; /* EAGAIN */
  if (nread < 0) {
    /* A half-closed service client still gets every answer it is owed,
     * async ones included; anything else closes at once. */
    if (nread == UV_EOF && c->kind == CONN_SERVICE) {
      uv_read_stop(s);
      c->eof = 1;
      morsim__conn_close_if_done(c);
      return;
    }
    morsim__conn_close(c);
    return;
  }
  if (c->closing) return;
  morsim__reqparser_commit(&c->in, (size_t)nread);
  switch (c->kind) {
    case CONN_SERVICE:
      morsim__service_on_read(c, nread);
      break;
    case CONN_STREAM:
      morsim__stream_on_read(c, nread);
      break;
    case CONN_SYNC:
      morsim__sync_on_read(c, nread);
      break;
  }
  morsim__conn_account(c);
  morsim__net_check_budget(c->net);
}

/* ------------------------------------------------------- memory budget */

size_t morsim__conn_queued(morsim__conn *c) {
  return c->out.len + uv_stream_get_write_queue_size((uv_stream_t *)&c->tcp);
}

/* What the connection holds: its partial input, its queued output (a
 * stream reader's line in flight included), a stream reader's waiting line,
 * and its lines handed to the sender thread (as of the last hand-off:
 * morsim__net_check_budget asks the sender again before it drops anyone).
 * A waiting line may be shared with other readers of its stream: each is
 * charged for it, since each keeps it alive. */
static size_t holding(morsim__conn *c) {
  return morsim__reqparser_pending(&c->in) + morsim__conn_queued(c) + c->tx_held +
         (c->pending ? c->pending->len : 0);
}

static const char *kind_name(morsim__conn_kind k) {
  return k == CONN_SERVICE ? "service" : k == CONN_STREAM ? "stream" : "time-sync";
}

/* Drops the biggest holders until the world is within its budget. Rare,
 * so a scan of the table is fine. Called from top-level callbacks only
 * (end of a read, of a write, of a tick): a connection dropped here is not
 * in the middle of parsing or answering. */
static void enforce_budget(morsim__net *n) {
  size_t budget = n->w->memory_budget;
  n->enforcing = 1;
  while (n->mem_used > budget) {
    morsim__conn *worst = NULL;
    for (int i = 0; i < n->nslots; i++) {
      morsim__conn *c = n->slots[i];
      if (c && !c->closing && (!worst || c->charged > worst->charged)) worst = c;
    }
    if (!worst || worst->charged == 0) break;
    morsim__log(n->w, MORSIM_LOG_WARNING,
                "memory budget of %zu bytes reached: dropping %s client %u, which holds %zu bytes",
                budget, kind_name(worst->kind), (unsigned)(worst->id & 0xffffffffu), worst->charged);
    if (worst->kind == CONN_SERVICE) {
      static const char msg[] = " FAILED \"Connection dropped: the simulator's memory budget is reached\"\n";
      uv_buf_t b = uv_buf_init((char *)msg, sizeof msg - 1);
      if (uv_stream_get_write_queue_size((uv_stream_t *)&worst->tcp) == 0)
        uv_try_write((uv_stream_t *)&worst->tcp, &b, 1);
    }
    morsim__conn_close(worst);
    /* Its input goes now, not in the close callback, so that connections
     * dropped in one pass do not add up until the next. Safe here: this
     * runs only from top-level callbacks, when nothing points into it. */
    morsim__reqparser_free(&worst->in);
  }
  n->enforcing = 0;
}

void morsim__net_check_budget(morsim__net *n) {
  if (n->mem_used <= n->w->memory_budget || n->enforcing) return;
  if (n->sender) /* the sender may have written lines since they were counted */
    for (int i = 0; i < n->nslots; i++) {
      morsim__conn *c = n->slots[i];
      if (c && c->tx) {
        morsim__sender_held(c);
        morsim__conn_account(c);
      }
    }
  if (n->mem_used > n->w->memory_budget) enforce_budget(n);
}

void morsim__conn_account(morsim__conn *c) {
  if (c->closing) return;
  morsim__net *n = c->net;
  size_t now = holding(c);
  n->mem_used = n->mem_used - c->charged + now;
  c->charged = now;
}

typedef struct write_req {
  uv_write_t req;
  morsim__conn *conn;
  char *data;          /* owned answer bytes, or NULL */
  morsim__line *line;  /* a shared stream line, or NULL */
} write_req;

static void kick_stream(morsim__conn *c);

static void on_write(uv_write_t *req, int status) {
  write_req *wr = (write_req *)req;
  morsim__conn *c = wr->conn;
  int answers = wr->data != NULL;
  free(wr->data);
  if (answers) c->out_writing = 0;
  if (wr->line) {
    if (c->inflight == wr->line) c->inflight = NULL;
    morsim__line_unref(wr->line);
  }
  free(wr);
  if (status < 0) {
    morsim__conn_close(c);
    return;
  }
  if (c->closing) return;
  if (c->kind == CONN_STREAM) kick_stream(c);
  if (answers && c->out.len) {
    morsim__conn_flush(c); /* what came while this write was out */
    if (c->closing) return;
  }
  if (c->kind == CONN_SERVICE && c->read_paused && morsim__conn_queued(c) <= MORSIM__RESUME_OUTPUT) {
    /* Caught up: run what it had sent meanwhile, then read again. */
    morsim__service_resume(c);
    if (c->closing) return;
  }
  morsim__conn_account(c);
  morsim__net_check_budget(c->net);
  if (c->closing) return;
  if (c->close_after_flush && !c->out.len && !uv_stream_get_write_queue_size((uv_stream_t *)&c->tcp))
    morsim__conn_close(c);
}

void morsim__conn_close_if_done(morsim__conn *c) {
  if (c->closing || !c->eof) return;
  if (morsim__services_pending(c->net->w, c->id)) return;
  c->close_after_flush = 1;
  morsim__conn_flush(c);
}

void morsim__conn_flush(morsim__conn *c) {
  if (c->closing) return;
  if (c->out.len == 0) {
    if (c->close_after_flush && !uv_stream_get_write_queue_size((uv_stream_t *)&c->tcp))
      morsim__conn_close(c);
    return;
  }
  uv_stream_t *s = (uv_stream_t *)&c->tcp;
  if (uv_stream_get_write_queue_size(s) + c->out.len > MORSIM__MAX_OUTPUT) {
    morsim__log(c->net->w, MORSIM_LOG_WARNING,
                "dropping service client %llu: over %u bytes of answers it does not read",
                (unsigned long long)(c->id & 0xffffffffu), MORSIM__MAX_OUTPUT);
    morsim__conn_close(c);
    return;
  }
  if (c->out_writing) {
    /* One answer write at a time: a write per flush would cost a request
     * and a buffer per answer (a 20-byte answer held 200 bytes), none of
     * it counted in the budget. on_write sends what gathers here. */
    morsim__conn_account(c);
    return;
  }
  uv_buf_t b = uv_buf_init(c->out.data, (unsigned)c->out.len);
  int n = uv_try_write(s, &b, 1);
  if (n == (int)c->out.len) {
    if (c->out.cap > MORSIM__PAUSE_OUTPUT) morsim__buf_free(&c->out); /* a one-off big answer */
    else morsim__buf_clear(&c->out);
  } else {
    write_req *wr = calloc(1, sizeof *wr);
    if (!wr) {
      morsim__conn_close(c);
      return;
    }
    size_t done = n > 0 ? (size_t)n : 0;
    /* Hand the buffer over instead of copying it. */
    if (done) morsim__buf_consume(&c->out, done);
    wr->conn = c;
    wr->data = c->out.data;
    b = uv_buf_init(c->out.data, (unsigned)c->out.len);
    c->out.data = NULL;
    c->out.len = c->out.cap = 0;
    if (uv_write(&wr->req, s, &b, 1, on_write) != 0) {
      free(wr->data);
      free(wr);
      morsim__conn_close(c);
      return;
    }
    c->out_writing = 1;
  }
  if (c->close_after_flush && !uv_stream_get_write_queue_size(s)) morsim__conn_close(c);
  else morsim__conn_account(c);
}

/* A line from morsim__line_new sits behind this header, and its refs carry
 * LINE_POOLED: the last reference puts it in its stream's spare slot (the
 * previous spare, if any, is freed). Lines made elsewhere are plain
 * malloc'd lines (refs without the bit) and are freed. */
#define LINE_POOLED (1 << 30)
#define LINE_MIN_CAP 256
typedef struct line_hdr {
  morsim__stream *home;
  size_t cap;
} line_hdr;
#define LINE_OF(h) ((morsim__line *)((char *)(h) + sizeof(line_hdr)))
#define HDR_OF(l) ((line_hdr *)((char *)(l) - sizeof(line_hdr)))

void morsim__line_unref(morsim__line *l) {
  if (!l) return;
  int r = __atomic_sub_fetch(&l->refs, 1, __ATOMIC_ACQ_REL);
  if ((r & ~LINE_POOLED) != 0) return;
  if (!(r & LINE_POOLED)) {
    free(l);
    return;
  }
  line_hdr *h = HDR_OF(l);
  free(__atomic_exchange_n(&h->home->spare, (void *)h, __ATOMIC_ACQ_REL));
}

morsim__line *morsim__line_new(morsim__stream *s, const char *data, size_t len) {
  if (!s) { /* a plain line, freed by its last reference like any malloc'd one */
    morsim__line *l = malloc(sizeof *l + len);
    if (!l) return NULL;
    l->refs = 1;
    l->len = len;
    memcpy(l->data, data, len);
    return l;
  }
  line_hdr *h = __atomic_exchange_n(&s->spare, NULL, __ATOMIC_ACQ_REL);
  if (h && h->cap < len) {
    free(h);
    h = NULL;
  }
  if (!h) {
    size_t cap = len < LINE_MIN_CAP ? LINE_MIN_CAP : len;
    h = malloc(sizeof *h + sizeof(morsim__line) + cap);
    if (!h) return NULL;
    h->home = s;
    h->cap = cap;
  }
  morsim__line *l = LINE_OF(h);
  l->refs = 1 | LINE_POOLED;
  l->len = len;
  memcpy(l->data, data, len);
  return l;
}

/* A few records of unsent data in the kernel and no more: its own
 * buffering (megabytes on loopback) would otherwise serve a reader that
 * paused lines minutes of simulated time old. TCP_NOTSENT_LOWAT bounds
 * exactly that (the socket stops being writable beyond it) and, unlike a
 * small SO_SNDBUF, leaves alone data already sent and waiting for a
 * (delayed) ACK, so a reader that keeps up loses nothing in a burst. */
static void size_send_buffer(morsim__conn *c, size_t record) {
  size_t want = record * MORSIM__STREAM_SNDBUF_RECORDS;
  if (want < 4096) want = 4096;
  if (want > (4u << 20)) want = 4u << 20;
  if (want <= c->sndbuf) return;
  uv_os_fd_t fd;
  int v = (int)want;
  if (uv_fileno((uv_handle_t *)&c->tcp, &fd) == 0 &&
      setsockopt(fd, IPPROTO_TCP, TCP_NOTSENT_LOWAT, &v, sizeof v) == 0)
    c->sndbuf = want;
}

static void start_line(morsim__conn *c, morsim__line *line) {
  uv_stream_t *s = (uv_stream_t *)&c->tcp;
  size_t off = 0;
  size_send_buffer(c, line->len);
  if (uv_stream_get_write_queue_size(s) == 0) {
    /* Straight into the socket when it has room: a reader that keeps up
     * gets every line, even when several ticks run back to back. */
    uv_buf_t b = uv_buf_init(line->data, (unsigned)line->len);
    int n = uv_try_write(s, &b, 1);
    if (n == (int)line->len) {
      morsim__line_unref(line);
      return;
    }
    if (n < 0 && n != UV_EAGAIN) {
      morsim__line_unref(line);
      morsim__conn_close(c);
      return;
    }
    if (n > 0) off = (size_t)n;
  }
  write_req *wr = calloc(1, sizeof *wr);
  if (!wr) {
    morsim__line_unref(line);
    morsim__conn_close(c); /* a partial line must not be followed by another */
    return;
  }
  wr->conn = c;
  wr->line = line; /* the reference moves to the request */
  c->inflight = line;
  uv_buf_t b = uv_buf_init(line->data + off, (unsigned)(line->len - off));
  if (uv_write(&wr->req, (uv_stream_t *)&c->tcp, &b, 1, on_write) != 0) {
    c->inflight = NULL;
    morsim__line_unref(line);
    free(wr);
    morsim__conn_close(c);
  }
}

/* A reader gets whole lines only, at most one in flight and the newest one
 * waiting: a slow reader loses old lines, never the loop's time. */
static void kick_stream(morsim__conn *c) {
  if (c->closing || c->inflight || !c->pending || c->net->w->in_manual_step) return;
  morsim__line *l = c->pending;
  c->pending = NULL;
  start_line(c, l);
}

void morsim__conn_write_line(morsim__conn *c, morsim__line *line) {
  if (c->closing) return;
  if (c->net->sender && !c->net->w->in_manual_step) {
    /* The sender thread writes it (sender.c); the kernel's bound is set
     * here, on the loop thread, before the hand-off. */
    size_send_buffer(c, line->len);
    if (morsim__sender_write_line(c, line)) {
      morsim__conn_account(c); /* what the sender now holds for it (c->tx_held) */
      return;
    }
  }
  __atomic_add_fetch(&line->refs, 1, __ATOMIC_RELAXED);
  if (c->pending) {
    morsim__line_unref(c->pending);
    c->dropped++;
  }
  c->pending = line;
  kick_stream(c);
  morsim__conn_account(c); /* the line in flight or waiting (checked at the tick's end) */
}

void morsim__conn_close(morsim__conn *c) {
  if (c->closing) return;
  morsim__net *n = c->net;
  c->closing = 1;
  n->mem_used -= c->charged;
  c->charged = 0;

  uint32_t slot = (uint32_t)(c->id & 0xffffffffu);
  if (c->id && slot < (uint32_t)n->nslots && n->slots[slot] == c) {
    n->slots[slot] = NULL;
    n->gens[slot]++;
    n->free_slots[n->nfree++] = (int)slot;
    n->nconns--;
  }
  switch (c->kind) {
    case CONN_SERVICE:
      morsim__services_conn_closed(n->w, c->id);
      morsim__cluster_conn_closed(n->w, c->id); /* what it sent to other nodes */
      break;
    case CONN_STREAM:
      morsim__sender_detach(c);
      morsim__stream_detach(c);
      break;
    case CONN_SYNC:
      morsim__sync_detach(c);
      break;
  }
  uv_close((uv_handle_t *)&c->tcp, morsim__net_handle_closed);
}

static void listener_closed(uv_handle_t *h) { free(h); }

void morsim__net_close_listener(morsim__net *n, uv_tcp_t *tcp) {
  if (!tcp) return;
  n->open_handles--; /* counted as closed now: its memory is freed by libuv's callback */
  uv_close((uv_handle_t *)tcp, listener_closed);
}

int morsim__net_listen(morsim__net *n, int first, int tries, uv_connection_cb cb, void *data,
                       uv_tcp_t **out, int *bound) {
  int err = 0;
  *out = NULL;
  for (int i = 0; i < tries; i++) {
    int port = first ? first + i : 0;
    if (port > 65535) break;
    struct sockaddr_storage addr;
    memset(&addr, 0, sizeof addr);
    err = uv_ip4_addr(n->w->bind_address, port, (struct sockaddr_in *)&addr);
    if (err) err = uv_ip6_addr(n->w->bind_address, port, (struct sockaddr_in6 *)&addr);
    if (err) return err;
    uv_tcp_t *tcp = malloc(sizeof *tcp);
    if (!tcp) return UV_ENOMEM;
    uv_tcp_init(n->loop, tcp);
    tcp->data = data;
    err = uv_tcp_bind(tcp, (const struct sockaddr *)&addr, 0);
    if (!err) err = uv_listen((uv_stream_t *)tcp, 511, cb);
    if (!err) {
      struct sockaddr_storage got;
      int len = sizeof got;
      uv_tcp_getsockname(tcp, (struct sockaddr *)&got, &len);
      *bound = got.ss_family == AF_INET6 ? ntohs(((struct sockaddr_in6 *)&got)->sin6_port)
                                         : ntohs(((struct sockaddr_in *)&got)->sin_port);
      n->open_handles++;
      *out = tcp;
      return 0;
    }
    /* Closing is asynchronous: the handle frees itself when it is done. */
    uv_close((uv_handle_t *)tcp, listener_closed);
    if (err != UV_EADDRINUSE && err != UV_EACCES) return err;
  }
  return err ? err : UV_EADDRINUSE;
}
