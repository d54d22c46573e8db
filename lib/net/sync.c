/*
 * The time-sync port (MORSE reference §2.6). While sync clients are
 * connected, a tick runs only when every one of them has released one: a
 * barrier. Unlike MORSE the loop keeps serving every other socket while it
 * waits.
 *
 * MORSE's protocol (the default): any bytes release ticks, one per 2048
 * bytes read, as MORSE's recv(2048) did.
 *
 * The lockstep extension (opt in per client by sending "@lockstep\n" first):
 * the server answers "@lockstep <tick> <time>\n"; then each line is empty
 * (one tick) or a count N in [1, 1000000], and once its ticks have run the
 * server answers "<tick> <time>\n" (ticks since start, relative sim time).
 * A bad line is answered "@error <reason>\n" and releases nothing.
 */
#include <stdlib.h>
#include <string.h>

#include "cxx/numfmt.h"
#include "net/net.h"

#define HANDSHAKE "@lockstep"
#define MORSE_READ 2048
#define MAX_COUNT 1000000

void morsim__sync_on_connection(uv_stream_t *server, int status) {
  morsim__net *n = server->data;
  if (status < 0) return;
  morsim__conn *c = morsim__conn_new(n, CONN_SYNC, server);
  if (!c) return;
  c->next_in_stream = n->sync_clients;
  n->sync_clients = c;
  n->nsync++;
  morsim__log(n->w, MORSIM_LOG_INFO, "sync client connected: ticks now wait for its triggers");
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
  free(c->batches);
  c->batches = NULL;
  c->nbatches = 0;
  morsim__log(n->w, MORSIM_LOG_INFO, "sync client gone%s", n->nsync ? "" : ": the world runs free");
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

static int push_batch(morsim__conn *c, uint64_t ticks) {
  if (c->nbatches == c->capbatches) {
    size_t cap = c->capbatches ? c->capbatches * 2 : 8;
    uint64_t *b = realloc(c->batches, cap * sizeof *b);
    if (!b) return -1;
    c->batches = b;
    c->capbatches = cap;
  }
  c->batches[c->nbatches++] = ticks;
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

void morsim__sync_on_read(morsim__conn *c, ssize_t nread) {
  if (!c->lockstep && c->seen < sizeof HANDSHAKE) {
    /* Is this client opening the lockstep extension? Decide once the first
     * bytes either match the handshake line or stop matching it. */
    size_t have = c->in.len - c->in.start;
    const char *p = c->in.data + c->in.start;
    size_t cmp = have < sizeof HANDSHAKE - 1 ? have : sizeof HANDSHAKE - 1;
    if (c->seen == 0 && memcmp(p, HANDSHAKE, cmp) == 0) {
      if (have < sizeof HANDSHAKE) return; /* wait for the rest of the line */
      if (p[sizeof HANDSHAKE - 1] == '\n' || p[sizeof HANDSHAKE - 1] == '\r') {
        const char *line;
        size_t len;
        if (morsim__reqparser_next_line(&c->in, &line, &len) != 1) return;
        c->lockstep = 1;
        say(c, HANDSHAKE " ");
        say_clock(c);
        lockstep_lines(c);
        morsim__conn_flush(c);
        morsim__net_reschedule(c->net);
        return;
      }
    }
  }
  if (c->lockstep) {
    lockstep_lines(c);
    morsim__conn_flush(c);
    morsim__net_reschedule(c->net);
    return;
  }
  /* MORSE: each recv(2048) released one tick, whatever it contained. */
  size_t have = c->in.len - c->in.start;
  c->seen += have;
  c->credit += (have + MORSE_READ - 1) / MORSE_READ;
  c->in.len = c->in.start = c->in.scanned = 0;
  morsim__net_reschedule(c->net);
}

int morsim__sync_ready(morsim__net *n) {
  for (morsim__conn *c = n->sync_clients; c; c = c->next_in_stream)
    if (c->credit == 0) return 0;
  return 1;
}

void morsim__sync_after_tick(morsim__net *n) {
  for (morsim__conn *c = n->sync_clients; c; c = c->next_in_stream) {
    if (c->credit) c->credit--;
    if (c->lockstep && c->nbatches) {
      if (--c->batches[0] == 0) {
        memmove(c->batches, c->batches + 1, (c->nbatches - 1) * sizeof *c->batches);
        c->nbatches--;
        say_clock(c);
        morsim__conn_flush(c);
      }
    }
  }
}
