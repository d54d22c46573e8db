/* The sender thread (issue 13, "a cheaper stream path"): in
 * morsim_world_run, stream lines are written to their readers by a second
 * thread with a uv loop of its own, so the kernel's TCP send path (on
 * loopback also the receiving side's, run in the sender's context) costs
 * the other core, not the stepping thread.
 *
 * What the sender thread does and does not own:
 *  * It writes stream lines, nothing else. The world, its components,
 *    physics, services, reads, accepts and closes stay on the loop thread.
 *  * A reader handed to it gets a `morsim__tx`: a dup() of its socket (so a
 *    socket closed and its number reused on the loop thread is never
 *    written by mistake), the lines waiting for it, and on the sender's
 *    side the line being written and how much of it has gone.
 *  * Latest wins as on the loop thread's path (conn.c), where a line goes
 *    straight into the socket when it has room and otherwise one line is in
 *    flight and the newest waits: while the sender has a reader's socket
 *    full (`blocked`), a new line replaces the waiting one; otherwise lines
 *    queue (up to TX_QUEUE_LINES and TX_QUEUE_BYTES, then the oldest go),
 *    so that a reader that keeps up still gets every line when ticks run
 *    back to back faster than the sender is scheduled (with one robot an
 *    unthrottled world makes 100,000 lines a second, and on a loaded
 *    machine the sender may wait tens of milliseconds for a core: a queue
 *    of 32 lost most of them). TCP_NOTSENT_LOWAT (set by conn.c before
 *    the hand-off) bounds what the kernel holds, so a slow reader costs
 *    neither thread any time and holds two lines here.
 *  * Hand-off: the loop thread queues a reader's line under one mutex and
 *    links the reader into a list of readers with news (once); after each
 *    tick one uv_async_send wakes the sender, which takes the whole list
 *    and writes each reader's waiting lines with one non-blocking sendmsg()
 *    (TX_IOV of them at most in one iovec). A reader whose socket is full gets
 *    a uv_poll_t (writable) on the sender's loop until its line is out.
 *  * Batches (unthrottled runs only): the kernel's send path costs about
 *    the same for one line as for several (on loopback it also wakes the
 *    reader), so while morsim_world_run ticks an unthrottled world the
 *    sender takes the list once per SENDER_BATCH ticks, or once the first
 *    tick it holds is SENDER_HOLD_NS old in wall time, whichever comes
 *    first: each reader then gets several ticks' lines in one sendmsg (8
 *    ticks: 133 ms of simulated time; the wall-time bound only matters
 *    below half real time, where a shorter one would undo the batches on a
 *    loaded machine). No line is dropped for it: a batch is well within
 *    the queue, and a reader whose socket has room takes them all. Paced
 *    worlds, polls, a stopping world and a closing reader go out at once.
 *    For measurements, MORSIM_SENDER_BATCH sets the ticks (1: every tick,
 *    as before) and MORSIM_SENDER_HOLD_MS the wall-time bound.
 *  * The dup()s take at most three quarters of RLIMIT_NOFILE together with
 *    every connection and listener; readers beyond that stay on the loop
 *    thread's path, so new connections are never refused for them.
 *  * A connection closed on the loop thread marks its tx dead and links it
 *    once more; the sender closes its poll handle and its dup()ed socket
 *    and frees it. The loop thread never touches a tx after that.
 *
 * When it runs (morsim__sender_start from morsim__net_run): only in
 * morsim_world_run, never with time sync (lockstep clients must see tick
 * t's lines before tick t+1 is acknowledged, and MORSE-mode sync clients
 * step the world one tick at a time), never on a host's loop
 * (morsim_world_attach) nor for morsim_world_step/poll, and not when the
 * environment variable MORSIM_SENDER_THREAD is "0". Once started it stays
 * until the world's network closes (a later poll still hands lines to it).
 * Readers connected before it started whose libuv queue is not empty stay
 * on the loop thread's path.
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/uio.h>

#include "net/net.h"

/* Lines that may wait for a reader whose socket has room (see above):
 * at most TX_QUEUE_LINES and TX_QUEUE_BYTES, then the oldest go. The
 * arrays start at TX_QUEUE_MIN and grow only while the sender lags. */
#define TX_QUEUE_MIN 16
#define TX_QUEUE_LINES 2048
#define TX_QUEUE_BYTES (128u << 10)
/* Lines given to one sendmsg (below IOV_MAX, 1024 on Linux). */
#define TX_IOV 256
/* Unthrottled runs: ticks per batch, and the longest a batch waits. */
#define SENDER_BATCH 8
#define SENDER_BATCH_MAX 16
#define SENDER_HOLD_NS 250000000ull

typedef struct morsim__tx {
  uv_poll_t poll; /* sender loop; first: the handle casts back */
  struct morsim__sender *snd;
  int fd;
  /* guarded by snd->mu */
  morsim__line **pending; /* oldest first */
  int npending, cap;
  size_t pending_bytes;
  morsim__line **spare; /* empty: swapped with pending when the sender takes them */
  int spare_cap;
  size_t inflight_bytes; /* what is left of the sender's line in flight (set by the sender) */
  int blocked; /* the socket is full: a new line replaces the waiting ones */
  int dead;
  int queued;
  struct morsim__tx *next;
  /* the sender thread's own */
  struct morsim__tx *snext; /* the list taken in one wake-up */
  int sdead;                /* dead when taken: retired in that wake-up */
  morsim__line *inflight;
  size_t off;
  int poll_init, polling, broken;
} morsim__tx;

typedef struct morsim__sender {
  uv_thread_t th;
  uv_loop_t loop;
  uv_async_t wake;
  uv_timer_t hold;   /* sender loop: a held batch goes when it fires */
  uv_mutex_t mu;
  morsim__tx *dirty; /* guarded by mu */
  int stop;          /* guarded by mu */
  uint64_t kicks;    /* guarded by mu: ticks kicked with lines handed over */
  int batch;         /* guarded by mu: ticks the next batch may hold (1: none) */
  int urgent;        /* guarded by mu: a reader closed, or a poll: take the list now */
  int kick;          /* loop thread only: readers linked since the last wake */
  int batch_ticks;   /* SENDER_BATCH or MORSIM_SENDER_BATCH */
  uint64_t hold_ns;  /* SENDER_HOLD_NS or MORSIM_SENDER_HOLD_MS */
  /* the sender thread's own */
  uint64_t taken;    /* kicks when the list was last taken */
  uint64_t held_ns;  /* uv_hrtime() of the first wake held, 0: none */
  int ntx;           /* loop thread only: readers with a tx (each holds a dup()ed socket) */
  long fd_room;      /* descriptors the tx may take in all (a share of RLIMIT_NOFILE) */
} morsim__sender;

static void free_tx(morsim__tx *tx) {
  morsim__line_unref(tx->inflight);
  for (int i = 0; i < tx->npending; i++) morsim__line_unref(tx->pending[i]);
  if (tx->fd >= 0) close(tx->fd);
  free(tx->pending);
  free(tx->spare);
  free(tx);
}

static void tx_closed(uv_handle_t *h) { free_tx(h->data); }

static void retire(morsim__tx *tx) {
  if (tx->poll_init) {
    uv_close((uv_handle_t *)&tx->poll, tx_closed);
    return;
  }
  free_tx(tx);
}

static void on_writable(uv_poll_t *p, int status, int events);

static void want_writable(morsim__tx *tx, int on) {
  if (on == tx->polling) return;
  if (on && !tx->poll_init) {
    if (uv_poll_init_socket(&tx->snd->loop, &tx->poll, tx->fd) != 0) {
      tx->broken = 1; /* cannot wait for room: stop writing to it */
      return;
    }
    tx->poll.data = tx;
    tx->poll_init = 1;
  }
  if (on) uv_poll_start(&tx->poll, UV_WRITABLE, on_writable);
  else uv_poll_stop(&tx->poll);
  tx->polling = on;
}

/* Writes what the reader has, whole lines only, until the socket is full:
 * the rest of the line in flight and every waiting line, TX_IOV lines per
 * sendmsg. The waiting lines are taken by swapping the two arrays, so the
 * loop thread appends to the other one meanwhile. */
static void pump(morsim__tx *tx) {
  morsim__sender *snd = tx->snd;
  struct iovec iov[TX_IOV + 1];
  for (;;) {
    uv_mutex_lock(&snd->mu);
    morsim__line **batch = tx->pending;
    int nb = tx->npending, bcap = tx->cap;
    tx->pending = tx->spare;
    tx->cap = tx->spare_cap;
    tx->spare = batch;
    tx->spare_cap = bcap;
    tx->npending = 0;
    tx->pending_bytes = 0;
    uv_mutex_unlock(&snd->mu);
    if (tx->broken) {
      morsim__line_unref(tx->inflight);
      tx->inflight = NULL;
      for (int i = 0; i < nb; i++) morsim__line_unref(batch[i]);
      if (tx->inflight_bytes) {
        uv_mutex_lock(&snd->mu);
        tx->inflight_bytes = 0;
        uv_mutex_unlock(&snd->mu);
      }
      want_writable(tx, 0);
      return;
    }
    if (nb == 0 && !tx->inflight) break;
    int next = 0; /* first line of batch not yet sent nor in flight */
    int full = 0;
    while (!tx->broken && (tx->inflight || next < nb)) {
      int niov = 0;
      if (tx->inflight)
        iov[niov++] = (struct iovec){tx->inflight->data + tx->off, tx->inflight->len - tx->off};
      int upto = next + TX_IOV < nb ? next + TX_IOV : nb;
      for (int i = next; i < upto; i++) iov[niov++] = (struct iovec){batch[i]->data, batch[i]->len};
      struct msghdr msg;
      memset(&msg, 0, sizeof msg);
      msg.msg_iov = iov;
      msg.msg_iovlen = (size_t)niov;
      ssize_t k = sendmsg(tx->fd, &msg, MSG_DONTWAIT | MSG_NOSIGNAL);
      if (k < 0) {
        if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) k = 0;
        else tx->broken = 1; /* the loop thread sees the reset on its read side and closes */
      }
      if (tx->broken) break;
      /* Lines wholly sent go; the first one cut is in flight. */
      size_t left = (size_t)k;
      if (tx->inflight) {
        size_t rest = tx->inflight->len - tx->off;
        if (left >= rest) {
          left -= rest;
          morsim__line_unref(tx->inflight);
          tx->inflight = NULL;
        } else {
          tx->off += left;
          left = 0;
        }
      }
      while (!tx->inflight && next < upto) {
        morsim__line *l = batch[next];
        if (left >= l->len) {
          left -= l->len;
          morsim__line_unref(l);
          next++;
        } else if (left > 0) {
          tx->inflight = l;
          tx->off = left;
          left = 0;
          next++;
        } else {
          break; /* not started: whole, it may wait */
        }
      }
      if (tx->inflight || next < upto) {
        full = 1;
        break;
      }
    }
    if (tx->broken) {
      for (int i = next; i < nb; i++) morsim__line_unref(batch[i]);
      continue; /* drops the line in flight and whatever came meanwhile */
    }
    if (!full) continue; /* all out: news may have come */
    /* The socket is full: latest wins from now on. Of the lines not
     * started only the newest may wait (the newest that came meanwhile
     * if any). */
    uv_mutex_lock(&snd->mu);
    tx->blocked = 1;
    tx->inflight_bytes = tx->inflight ? tx->inflight->len - tx->off : 0;
    if (tx->npending > 1) {
      for (int i = 0; i < tx->npending - 1; i++) morsim__line_unref(tx->pending[i]);
      tx->pending[0] = tx->pending[tx->npending - 1];
      tx->npending = 1;
      tx->pending_bytes = tx->pending[0]->len;
    }
    if (next < nb) {
      if (tx->npending == 0) { /* cap >= TX_QUEUE_MIN: both arrays start there */
        tx->pending[tx->npending++] = batch[nb - 1];
        tx->pending_bytes = batch[nb - 1]->len;
        nb--;
      }
      for (int i = next; i < nb; i++) morsim__line_unref(batch[i]);
    }
    uv_mutex_unlock(&snd->mu);
    want_writable(tx, 1);
    return;
  }
  /* Only this thread sets them: the reads need no lock. */
  if (tx->blocked || tx->inflight_bytes) {
    uv_mutex_lock(&snd->mu);
    tx->blocked = 0;
    tx->inflight_bytes = 0;
    uv_mutex_unlock(&snd->mu);
  }
  want_writable(tx, 0);
}

static void on_writable(uv_poll_t *p, int status, int events) {
  (void)events;
  morsim__tx *tx = p->data;
  if (status < 0) tx->broken = 1;
  pump(tx);
}

static void sender_closed(uv_handle_t *h) { (void)h; }

static void take_list(morsim__sender *snd);

static void on_hold(uv_timer_t *t) { take_list(t->data); }

static void on_wake(uv_async_t *a) {
  morsim__sender *snd = a->data;
  uv_mutex_lock(&snd->mu);
  int hold = !snd->stop && !snd->urgent && snd->batch > 1 && snd->kicks - snd->taken < (uint64_t)snd->batch;
  uv_mutex_unlock(&snd->mu);
  if (hold) {
    uint64_t now = uv_hrtime();
    if (!snd->held_ns) snd->held_ns = now;
    uint64_t age = now - snd->held_ns;
    if (age < snd->hold_ns) {
      if (!uv_is_active((uv_handle_t *)&snd->hold)) {
        uv_update_time(&snd->loop);
        uv_timer_start(&snd->hold, on_hold, (snd->hold_ns - age + 999999) / 1000000, 0);
      }
      return;
    }
  }
  take_list(snd);
}

/* Takes the readers with news and writes each one's lines. */
static void take_list(morsim__sender *snd) {
  uv_timer_stop(&snd->hold);
  snd->held_ns = 0;
  uv_mutex_lock(&snd->mu);
  morsim__tx *list = snd->dirty;
  snd->dirty = NULL;
  snd->taken = snd->kicks;
  snd->urgent = 0;
  int stop = snd->stop;
  /* The loop thread may link a reader again as soon as the lock is free:
   * the list taken here goes through snext, and a reader that dies after
   * this point is linked again and retired on the next wake-up. */
  for (morsim__tx *t = list; t; t = t->next) {
    t->queued = 0;
    t->snext = t->next;
    t->sdead = t->dead;
  }
  uv_mutex_unlock(&snd->mu);
  while (list) {
    morsim__tx *t = list;
    list = t->snext;
    if (t->sdead) {
      /* What it still holds (a batch) goes out first if the socket takes
       * it now: the dup() keeps it open, so a world that quits or closes
       * still gives its readers its last ticks' lines before the FIN. */
      pump(t);
      retire(t);
    } else {
      pump(t);
    }
  }
  if (stop) {
    uv_close((uv_handle_t *)&snd->wake, sender_closed);
    uv_close((uv_handle_t *)&snd->hold, sender_closed);
  }
}

static void sender_main(void *arg) {
  morsim__sender *snd = arg;
  uv_run(&snd->loop, UV_RUN_DEFAULT);
}

int morsim__sender_start(morsim__net *n) {
  morsim_world *w = n->w;
  if (n->sender || n->attached || w->time_sync || n->nstreams + n->nfleet_streams == 0) return 0;
  const char *env = getenv("MORSIM_SENDER_THREAD");
  if (env && strcmp(env, "0") == 0) return 0;
  morsim__sender *snd = calloc(1, sizeof *snd);
  if (!snd) return 0; /* the loop thread writes, as without it */
  if (uv_loop_init(&snd->loop) != 0) {
    free(snd);
    return 0;
  }
  struct rlimit rl;
  snd->fd_room = getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY ? (long)rl.rlim_cur : 1L << 20;
  snd->fd_room = snd->fd_room / 4 * 3; /* a quarter stays for accepts whatever the readers */
  snd->batch_ticks = SENDER_BATCH;
  const char *batch = getenv("MORSIM_SENDER_BATCH");
  if (batch && *batch) {
    int b = atoi(batch);
    snd->batch_ticks = b < 1 ? 1 : b > SENDER_BATCH_MAX ? SENDER_BATCH_MAX : b;
  }
  snd->hold_ns = SENDER_HOLD_NS;
  const char *hold = getenv("MORSIM_SENDER_HOLD_MS");
  if (hold && *hold && atof(hold) >= 0) snd->hold_ns = (uint64_t)(atof(hold) * 1e6);
  if (snd->hold_ns > 1000000000ull) snd->hold_ns = 1000000000ull;
  snd->batch = 1;
  uv_mutex_init(&snd->mu);
  uv_async_init(&snd->loop, &snd->wake, on_wake);
  snd->wake.data = snd;
  uv_timer_init(&snd->loop, &snd->hold);
  snd->hold.data = snd;
  if (uv_thread_create(&snd->th, sender_main, snd) != 0) {
    uv_close((uv_handle_t *)&snd->wake, sender_closed);
    uv_close((uv_handle_t *)&snd->hold, sender_closed);
    uv_run(&snd->loop, UV_RUN_DEFAULT);
    uv_loop_close(&snd->loop);
    uv_mutex_destroy(&snd->mu);
    free(snd);
    return 0;
  }
  n->sender = snd;
  return 1;
}

void morsim__sender_stop(morsim__net *n) {
  morsim__sender *snd = n->sender;
  if (!snd) return;
  /* Every connection is closed by now: their tx are dead and linked. */
  uv_mutex_lock(&snd->mu);
  snd->stop = 1;
  uv_mutex_unlock(&snd->mu);
  uv_async_send(&snd->wake);
  uv_thread_join(&snd->th);
  uv_loop_close(&snd->loop);
  uv_mutex_destroy(&snd->mu);
  free(snd);
  n->sender = NULL;
}

/* Links tx into the list of readers with news; snd->mu held. */
static void link_tx(morsim__sender *snd, morsim__tx *tx) {
  if (tx->queued) return;
  tx->queued = 1;
  tx->next = snd->dirty;
  snd->dirty = tx;
  snd->kick = 1;
}

int morsim__sender_write_line(morsim__conn *c, morsim__line *line) {
  morsim__sender *snd = c->net->sender;
  if (!snd) return 0;
  if (!c->tx) {
    /* Only a reader with nothing queued on the loop thread's path. */
    if (c->inflight || c->pending || uv_stream_get_write_queue_size((uv_stream_t *)&c->tcp)) return 0;
    /* The dup()s must not take the descriptors new connections need: a
     * reader beyond the room stays on the loop thread's path. */
    morsim__net *n = c->net;
    if ((long)n->nconns + snd->ntx + n->nstreams + n->nfleet_streams + 32 > snd->fd_room) return 0;
    uv_os_fd_t fd;
    if (uv_fileno((uv_handle_t *)&c->tcp, &fd) != 0) return 0;
    morsim__tx *tx = calloc(1, sizeof *tx);
    if (!tx) return 0;
    tx->fd = -1;
    tx->pending = malloc(sizeof *tx->pending * TX_QUEUE_MIN);
    tx->spare = malloc(sizeof *tx->spare * TX_QUEUE_MIN);
    tx->cap = tx->spare_cap = TX_QUEUE_MIN;
    if (tx->pending && tx->spare) tx->fd = dup(fd);
    if (tx->fd < 0) {
      free_tx(tx);
      return 0;
    }
    tx->snd = snd;
    c->tx = tx;
    snd->ntx++;
  }
  morsim__tx *tx = c->tx;
  uint64_t dropped = 0;
  __atomic_add_fetch(&line->refs, 1, __ATOMIC_RELAXED);
  uv_mutex_lock(&snd->mu);
  int drop = 0; /* the oldest lines that go */
  if (tx->blocked) { /* latest wins: it replaces what waits */
    drop = tx->npending;
  } else {
    size_t bytes = tx->pending_bytes + line->len;
    while (drop < tx->npending && (tx->npending - drop >= TX_QUEUE_LINES || bytes > TX_QUEUE_BYTES))
      bytes -= tx->pending[drop++]->len;
    if (tx->npending - drop == tx->cap) {
      int cap = tx->cap * 2;
      morsim__line **p = realloc(tx->pending, sizeof *p * (size_t)cap);
      if (p) {
        tx->pending = p;
        tx->cap = cap;
      } else {
        drop++; /* no room to grow: the oldest goes */
      }
    }
  }
  if (drop) {
    for (int i = 0; i < drop; i++) {
      tx->pending_bytes -= tx->pending[i]->len;
      morsim__line_unref(tx->pending[i]);
    }
    tx->npending -= drop;
    memmove(tx->pending, tx->pending + drop, sizeof *tx->pending * (size_t)tx->npending);
    dropped = (uint64_t)drop;
  }
  tx->pending[tx->npending++] = line;
  tx->pending_bytes += line->len;
  c->tx_held = tx->pending_bytes + tx->inflight_bytes;
  link_tx(snd, tx);
  uv_mutex_unlock(&snd->mu);
  c->dropped += dropped;
  return 1;
}

size_t morsim__sender_held(morsim__conn *c) {
  morsim__tx *tx = c->tx;
  if (!tx) return c->tx_held = 0;
  uv_mutex_lock(&tx->snd->mu);
  c->tx_held = tx->pending_bytes + tx->inflight_bytes;
  uv_mutex_unlock(&tx->snd->mu);
  return c->tx_held;
}

void morsim__sender_detach(morsim__conn *c) {
  morsim__tx *tx = c->tx;
  if (!tx) return;
  morsim__sender *snd = tx->snd;
  c->tx = NULL;
  c->tx_held = 0;
  snd->ntx--;
  uv_mutex_lock(&snd->mu);
  tx->dead = 1;
  link_tx(snd, tx);
  snd->urgent = 1; /* its socket closes now, not a batch later */
  uv_mutex_unlock(&snd->mu);
  uv_async_send(&snd->wake);
}

void morsim__sender_kick(morsim__net *n) {
  morsim__sender *snd = n->sender;
  if (!snd) return;
  morsim_world *w = n->w;
  /* Batches only while the run ticks an unthrottled world (see above). */
  int batch = n->running && n->driving && w->time_strategy == MORSIM_TIME_UNTHROTTLED &&
                      !w->quit_requested && !n->async_stop && !w->in_manual_step
                  ? snd->batch_ticks
                  : 1;
  uv_mutex_lock(&snd->mu);
  int news = snd->dirty != NULL;
  if (news) snd->kicks++;
  snd->batch = batch;
  if (batch == 1) snd->urgent = 1;
  uv_mutex_unlock(&snd->mu);
  if (!news && !snd->kick) return;
  snd->kick = 0;
  uv_async_send(&snd->wake);
}
