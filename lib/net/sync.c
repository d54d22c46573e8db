/*
 * The time-sync port (MORSE reference §2.6). While sync clients are
 * connected, a tick runs only when every one of them has released one: a
 * barrier. Unlike MORSE the loop keeps serving every other socket while it
 * waits.
 *
 * MORSE's protocol (the default): any bytes release ticks, one per 2048
 * bytes read, as MORSE's recv(2048) did. MORSE served one sync client at a
 * time (a second one waited in the listen backlog), so a second MORSE-mode
 * client here waits too, unread, and takes over when the first leaves.
 *
 * The lockstep extension (opt in per client by sending "@lockstep\n" first):
 * the server answers "@lockstep <tick> <time>\n"; then each line is empty
 * (one tick) or a count N in [1, 1000000], and once its ticks have run the
 * server answers "<tick> <time>\n" (ticks since start, relative sim time).
 * A bad line is answered "@error <reason>\n" and releases nothing. Every
 * lockstep client is part of the barrier. Acknowledgements owed are kept
 * run-length coded in a ring, so a flood of newlines costs no memory here.
 */
#include <stdlib.h>
#include <string.h>

#include "cxx/numfmt.h"
#include "net/net.h"

#define HANDSHAKE "@lockstep"
#define MORSE_READ 2048
#define MAX_COUNT 1000000

static int gating_client(const morsim__net *n, const morsim__conn *c) {
  return c->lockstep || c == n->morse_sync;
}

int morsim__sync_gating(const morsim__net *n) { return n->morse_sync != NULL || n->nlockstep > 0; }

/* MORSE: each recv(2048) released one tick, whatever it contained. */
static void morse_credit(morsim__conn *c) {
  size_t have = c->in.len - c->in.start;
  c->seen += have;
  c->credit += (have + MORSE_READ - 1) / MORSE_READ;
  c->in.len = c->in.start = c->in.scanned = 0;
}

/* The oldest waiting MORSE-mode client takes the free MORSE slot. */
static void promote(morsim__net *n) {
  if (n->morse_sync) return;
  for (morsim__conn *c = n->sync_clients; c; c = c->next_in_stream) {
    if (!c->waiting) continue;
    c->waiting = 0;
    n->morse_sync = c;
    morsim__log(n->w, MORSIM_LOG_INFO, "the waiting sync client takes over: ticks now wait for its triggers");
    if (c->in.len > c->in.start && c->seen == 0 && !c->read_paused) return; /* undecided yet */
    if (c->in.len > c->in.start) morse_credit(c);
    morsim__conn_resume_reading(c);
    return;
  }
}

void morsim__sync_on_connection(uv_stream_t *server, int status) {
  morsim__net *n = server->data;
  if (status < 0) return;
  morsim__conn *c = morsim__conn_new(n, CONN_SYNC, server);
  if (!c) return;
  /* Kept in connection order: the oldest waiting client is served next. */
  morsim__conn **tail = &n->sync_clients;
  while (*tail) tail = &(*tail)->next_in_stream;
  *tail = c;
  n->nsync++;
  if (!n->morse_sync) {
    n->morse_sync = c;
    morsim__log(n->w, MORSIM_LOG_INFO, "sync client connected: ticks now wait for its triggers");
  } else {
    c->waiting = 1;
    morsim__log(n->w, MORSIM_LOG_INFO,
                "sync client connected while another is served: it waits its turn, as in MORSE "
                "(open it with @lockstep to join a barrier)");
  }
  morsim__net_reschedule(n);
}

void morsim__sync_detach(morsim__conn *c) {
  morsim__net *n = c->net;
  for (morsim__conn **pp = &n->sync_clients; *pp; pp = &(*pp)->next_in_stream) {
    if (*pp == c) {
      *pp = c->next_in_stream;
      n->nsync--;
      break;
    }
  }
  if (c->lockstep) n->nlockstep--;
  c->lockstep = 0;
  c->waiting = 0;
  free(c->runs);
  c->runs = NULL;
  c->nruns = c->capruns = c->run_head = 0;
  if (n->morse_sync == c) {
    n->morse_sync = NULL;
    promote(n);
  }
  morsim__log(n->w, MORSIM_LOG_INFO, "sync client gone%s",
              morsim__sync_gating(n) ? "" : ": the world runs free");
  morsim__net_reschedule(n);
}

static void say(morsim__conn *c, const char *text) {
  morsim__buf_puts(&c->out, text);
}

static void say_clock(morsim__conn *c) {
  morsim_world *w = c->net->w;
  char num[MORSIM__NUMFMT_MAX];
  morsim__numfmt_int((long long)w->ticks, num);
  morsim__buf_puts(&c->out, num);
  morsim__buf_putc(&c->out, ' ');
  morsim__numfmt_double(morsim__world_time(w), num);
  morsim__buf_puts(&c->out, num);
  morsim__buf_putc(&c->out, '\n');
}

static morsim__batch_run *run_at(morsim__conn *c, size_t i) {
  return &c->runs[(c->run_head + i) % c->capruns];
}

static int push_batch(morsim__conn *c, uint64_t ticks) {
  if (c->nruns && run_at(c, c->nruns - 1)->ticks == ticks) {
    run_at(c, c->nruns - 1)->count++;
  } else {
    if (c->nruns == c->capruns) {
      /* Grow the ring, unrolling it so the head is at 0 again. */
      size_t cap = c->capruns ? c->capruns * 2 : 8;
      morsim__batch_run *r = malloc(cap * sizeof *r);
      if (!r) return -1;
      for (size_t i = 0; i < c->nruns; i++) r[i] = *run_at(c, i);
      free(c->runs);
      c->runs = r;
      c->capruns = cap;
      c->run_head = 0;
    }
    c->nruns++;
    *run_at(c, c->nruns - 1) = (morsim__batch_run){ticks, 1};
  }
  c->credit += ticks;
  return 0;
}

static void lockstep_lines(morsim__conn *c) {
  const char *line;
  size_t len;
  int r;
  while ((r = morsim__reqparser_next_line(&c->in, &line, &len)) == 1) {
    while (len && (line[len - 1] == ' ' || line[len - 1] == '\t')) len--;
    while (len && (*line == ' ' || *line == '\t')) line++, len--;
    uint64_t count = 0;
    int ok = len <= 7;
    for (size_t i = 0; ok && i < len; i++) {
      if (line[i] < '0' || line[i] > '9') ok = 0;
      else count = count * 10 + (uint64_t)(line[i] - '0');
    }
    if (len == 0) count = 1;
    if (!ok || count == 0 || count > MAX_COUNT) {
      say(c, "@error expected an empty line or a tick count from 1 to 1000000\n");
      continue;
    }
    if (push_batch(c, count) < 0) say(c, "@error out of memory\n");
  }
  morsim__reqparser_compact(&c->in);
  if (r < 0) morsim__conn_close(c);
}

/* 1: the bytes so far open with the handshake line; 0: they do not (MORSE
 * mode); -1: too few bytes to tell. */
static int handshake(const morsim__conn *c) {
  if (c->seen) return 0;
  size_t have = c->in.len - c->in.start;
  const char *p = c->in.data + c->in.start;
  size_t cmp = have < sizeof HANDSHAKE - 1 ? have : sizeof HANDSHAKE - 1;
  if (memcmp(p, HANDSHAKE, cmp) != 0) return 0;
  if (have < sizeof HANDSHAKE) return -1;
  return p[sizeof HANDSHAKE - 1] == '\n' || p[sizeof HANDSHAKE - 1] == '\r';
}

static void open_lockstep(morsim__conn *c) {
  morsim__net *n = c->net;
  const char *line;
  size_t len;
  morsim__reqparser_next_line(&c->in, &line, &len); /* the handshake itself */
  c->lockstep = 1;
  n->nlockstep++;
  c->waiting = 0;
  if (n->morse_sync == c) {
    n->morse_sync = NULL;
    promote(n);
  }
  say(c, HANDSHAKE " ");
  say_clock(c);
}

void morsim__sync_on_read(morsim__conn *c, ssize_t nread) {
  (void)nread;
  if (!c->lockstep) {
    int h = handshake(c);
    if (h < 0) return; /* wait for the rest of the line */
    if (h == 1) {
      open_lockstep(c);
    } else if (c->waiting) {
      /* Its turn comes when the served client leaves; until then its
       * bytes stay here and the socket is not read. */
      c->seen += c->in.len - c->in.start;
      morsim__conn_pause_reading(c);
      return;
    } else {
      morse_credit(c);
      morsim__net_reschedule(c->net);
      return;
    }
  }
  lockstep_lines(c);
  morsim__conn_flush(c);
  morsim__net_reschedule(c->net);
}

int morsim__sync_ready(morsim__net *n) {
  for (morsim__conn *c = n->sync_clients; c; c = c->next_in_stream)
    if (gating_client(n, c) && c->credit == 0) return 0;
  return 1;
}

void morsim__sync_after_tick(morsim__net *n) {
  for (morsim__conn *c = n->sync_clients; c; c = c->next_in_stream) {
    if (!gating_client(n, c)) continue;
    if (c->credit) c->credit--;
    if (!c->lockstep || !c->nruns) continue;
    morsim__batch_run *first = run_at(c, 0);
    if (c->head_left == 0) c->head_left = first->ticks;
    if (--c->head_left) continue;
    if (--first->count == 0) {
      c->run_head = (c->run_head + 1) % c->capruns;
      c->nruns--;
    }
    say_clock(c);
    morsim__conn_flush(c);
  }
}
