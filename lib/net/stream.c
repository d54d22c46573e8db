/* One TCP listener per streamed component (MORSE reference §2): sensors
 * publish one JSON line per due tick to every reader, actuators take the
 * newest complete line any writer sent. */
#include <stdlib.h>
#include <string.h>

#include "net/net.h"
#include "world/record.h"

morsim__conn *morsim__stream_accept(morsim__stream *s, uv_stream_t *server, int status) {
  if (status < 0) return NULL;
  morsim__conn *c = morsim__conn_new(s->net, CONN_STREAM, server);
  if (!c) return NULL;
  c->stream = s;
  c->next_in_stream = s->clients;
  s->clients = c;
  s->nclients++;
  return c;
}

void morsim__stream_send(morsim__stream *s, const char *data, size_t len) {
  if (!s || !s->nclients) return;
  morsim__line *line = morsim__line_new(s, data, len);
  if (!line) return;
  for (morsim__conn *c = s->clients; c; c = c->next_in_stream) morsim__conn_write_line(c, line);
  morsim__line_unref(line);
}

static void on_connection(uv_stream_t *server, int status) {
  morsim__stream *s = server->data;
  morsim__net *n = s->net;
  if (!morsim__stream_accept(s, server, status)) return;
  if (s->obj->type->kind == MORSIM_KIND_ACTUATOR && s->nclients > 1)
    morsim__log(n->w, MORSIM_LOG_INFO, "%s: %d writers connected; the last complete line wins",
                s->obj->name, s->nclients);
}

static int by_name(const void *a, const void *b) {
  const morsim__object *x = *(morsim__object *const *)a, *y = *(morsim__object *const *)b;
  return strcmp(x->name, y->name);
}

int morsim__streams_start(morsim__net *n) {
  morsim_world *w = n->w;
  int count = 0;
  for (int i = 0; i < w->nobjects; i++) count += w->objects[i]->stream != 0;
  if (!count) return 0;
  morsim__object **objs = malloc(sizeof *objs * (size_t)count);
  n->streams = calloc((size_t)count, sizeof *n->streams);
  if (!objs || !n->streams) {
    free(objs);
    return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory for %d streams", count);
  }
  int k = 0;
  for (int i = 0; i < w->nobjects; i++)
    if (w->objects[i]->stream) objs[k++] = w->objects[i];
  /* Sorted names give the same ports on every run (MORSE's depended on
   * dict order, reference §8 item 10). */
  qsort(objs, (size_t)count, sizeof *objs, by_name);
  int next_auto = MORSIM__FIRST_STREAM_PORT;
  int rc = 0;
  for (int i = 0; i < count; i++) {
    morsim__object *o = objs[i];
    morsim__stream *s = &n->streams[n->nstreams];
    s->net = n;
    s->obj = o;
    morsim__object_cold *cold = morsim__object_cold_make(o);
    if (!cold) {
      rc = morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
      break;
    }
    int first = cold->stream_port_hint > 0 ? cold->stream_port_hint : next_auto;
    int err = morsim__net_listen(n, first, MORSIM__STREAM_PORT_TRIES, on_connection, s, &s->server, &s->port);
    if (err) {
      rc = morsim__world_fail(w, MORSIM_EPORT, "no free stream port for %s from %d: %s", o->name,
                              first, uv_strerror(err));
      break;
    }
    if (cold->stream_port_hint <= 0) {
      next_auto = s->port + 1;
    } else if (s->port != cold->stream_port_hint) {
      morsim__log(w, MORSIM_LOG_WARNING, "%s: port %d is busy, using %d", o->name,
                  cold->stream_port_hint, s->port);
    }
    cold->stream_port = s->port;
    cold->stream_handle = s;
    n->nstreams++;
    morsim__log(w, MORSIM_LOG_INFO, "stream %s (%s) on port %d", o->name,
                o->type->kind == MORSIM_KIND_SENSOR ? "OUT" : "IN", s->port);
  }
  free(objs);
  return rc;
}

void morsim__stream_detach(morsim__conn *c) {
  morsim__stream *s = c->stream;
  if (!s) return;
  for (morsim__conn **pp = &s->clients; *pp; pp = &(*pp)->next_in_stream) {
    if (*pp == c) {
      *pp = c->next_in_stream;
      s->nclients--;
      break;
    }
  }
  c->stream = NULL;
  morsim__line_unref(c->pending);
  c->pending = NULL;
}

void morsim__stream_on_read(morsim__conn *c, ssize_t nread) {
  morsim__stream *s = c->stream;
  if (!s) return;
  if (s->fleet) {
    morsim__fleet_on_read(c); /* net/fleet.c */
    return;
  }
  morsim__object *o = s->obj;
  if (o->type->kind != MORSIM_KIND_ACTUATOR) {
    /* Publishers never read: drop what readers send. */
    morsim__reqparser_compact(&c->in);
    c->in.len = c->in.start = c->in.scanned = 0;
    return;
  }
  const char *line, *newest = NULL;
  size_t len, newest_len = 0, lines = 0;
  int r;
  while ((r = morsim__reqparser_next_line(&c->in, &line, &len)) == 1) {
    if (len == 0) continue;
    if (MORSIM__RECORDING(c->net->w)) morsim__record_stream(c->net->w, o, line, len);
    newest = line;
    newest_len = len;
    lines++;
  }
  if (newest) {
    /* Latest wins (MORSE's rule); the actuator merges it on its next tick. */
    morsim__buf *cmd = morsim__object_command(o);
    if (cmd) { /* out of memory: the line is lost */
      morsim__buf_clear(cmd);
      morsim__buf_append(cmd, newest, newest_len);
      o->command_new = 1;
    }
    if (lines > 1)
      morsim__log(c->net->w, MORSIM_LOG_DEBUG, "%s: %zu lines in one read, kept the newest",
                  o->name, lines);
  }
  if (r < 0) {
    morsim__log(c->net->w, MORSIM_LOG_WARNING,
                "%s: a stream line over %u bytes; closing that writer", o->name,
                MORSIM__MAX_STREAM_LINE);
    morsim__conn_close(c);
    return;
  }
  morsim__reqparser_compact(&c->in);
}
