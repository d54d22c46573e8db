/* The fleets' aggregate streams (world/fleet.h, doc/fleet-streams.md): one
 * listener per fleet side, bound after the components' streams with the
 * same rules (sorted names, from the stream range or a hint). Readers of
 * the sensor side get whole lines, latest wins, exactly as a component
 * stream's readers; lines sent to the command side go to the world's
 * morsim__fleet_command one by one. */
#include <stdlib.h>
#include <string.h>

#include "net/net.h"
#include "world/fleet.h"

_Static_assert(MORSIM__FLEET_RECORD_MAX == MORSIM__MAX_STREAM_LINE,
               "a fleet member's record is bounded as a line of its own stream");

static void on_connection(uv_stream_t *server, int status) {
  morsim__stream *s = server->data;
  morsim__net *n = s->net;
  morsim__conn *c = morsim__stream_accept(s, server, status);
  if (!c) return;
  if (s->fleet_in) {
    /* A command line carries a record per member: its own bound. */
    c->in.max_line = s->fleet->max_line;
    if (s->nclients > 1)
      morsim__log(n->w, MORSIM_LOG_INFO,
                  "fleet %s: %d writers connected; each member takes the last record it was sent",
                  s->fleet->actuator_stream, s->nclients);
  }
}

typedef struct endpoint {
  const char *name;
  morsim__fleet *f;
  int in;
} endpoint;

static int by_name(const void *a, const void *b) {
  return strcmp(((const endpoint *)a)->name, ((const endpoint *)b)->name);
}

int morsim__fleets_start(morsim__net *n) {
  morsim_world *w = n->w;
  int count = 0;
  for (int i = 0; i < w->nfleets; i++)
    count += (w->fleets[i]->sensor_stream != NULL) + (w->fleets[i]->actuator_stream != NULL);
  if (!count) return 0;
  endpoint *eps = calloc((size_t)count, sizeof *eps);
  n->fleet_streams = calloc((size_t)count, sizeof *n->fleet_streams);
  if (!eps || !n->fleet_streams) {
    free(eps);
    return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory for %d fleet streams", count);
  }
  int k = 0;
  for (int i = 0; i < w->nfleets; i++) {
    morsim__fleet *f = w->fleets[i];
    if (f->sensor_stream) eps[k++] = (endpoint){f->sensor_stream, f, 0};
    if (f->actuator_stream) eps[k++] = (endpoint){f->actuator_stream, f, 1};
  }
  qsort(eps, (size_t)count, sizeof *eps, by_name);
  /* After every automatic component port: adding a fleet never moves a
   * component's stream. */
  int next_auto = MORSIM__FIRST_STREAM_PORT;
  for (int i = 0; i < n->nstreams; i++)
    if (morsim__object_stream_port_hint(n->streams[i].obj) <= 0 && n->streams[i].port >= next_auto)
      next_auto = n->streams[i].port + 1;
  int rc = 0;
  for (int i = 0; i < count; i++) {
    morsim__fleet *f = eps[i].f;
    morsim__stream *s = &n->fleet_streams[n->nfleet_streams];
    s->net = n;
    s->fleet = f;
    s->fleet_in = eps[i].in;
    int hint = eps[i].in ? f->actuator_port_hint : f->sensor_port_hint;
    int first = hint > 0 ? hint : next_auto;
    int err = morsim__net_listen(n, first, MORSIM__STREAM_PORT_TRIES, on_connection, s, &s->server, &s->port);
    if (err) {
      rc = morsim__world_fail(w, MORSIM_EPORT, "no free stream port for fleet stream %s from %d: %s",
                              eps[i].name, first, uv_strerror(err));
      break;
    }
    if (hint <= 0) {
      next_auto = s->port + 1;
    } else if (s->port != hint) {
      morsim__log(w, MORSIM_LOG_WARNING, "fleet stream %s: port %d is busy, using %d", eps[i].name,
                  hint, s->port);
    }
    if (eps[i].in) {
      f->actuator_port = s->port;
      f->actuator_handle = s;
    } else {
      f->sensor_port = s->port;
      f->sensor_handle = s;
    }
    n->nfleet_streams++;
    morsim__log(w, MORSIM_LOG_INFO, "fleet stream %s (%s, %d robots) on port %d", eps[i].name,
                eps[i].in ? "IN" : "OUT", f->nmembers, s->port);
  }
  free(eps);
  return rc;
}

void morsim__fleets_close(morsim__net *n) {
  for (int i = 0; i < n->nfleet_streams; i++) {
    morsim__stream *s = &n->fleet_streams[i];
    morsim__net_close_listener(n, s->server);
    s->server = NULL;
    if (s->fleet_in) {
      s->fleet->actuator_handle = NULL;
      s->fleet->actuator_port = 0;
    } else {
      s->fleet->sensor_handle = NULL;
      s->fleet->sensor_port = 0;
    }
  }
}

void morsim__fleet_on_read(morsim__conn *c) {
  morsim__stream *s = c->stream;
  if (!s->fleet_in) {
    /* Publishers never read: drop what readers send. */
    morsim__reqparser_compact(&c->in);
    c->in.len = c->in.start = c->in.scanned = 0;
    return;
  }
  morsim__fleet *f = s->fleet;
  /* The framing and dispatch are the world's (world/fleet.c), so that the
   * fuzzer (tests/fuzz/fuzz_fleet.c) runs the same code without sockets. */
  if (morsim__fleet_take_lines(c->net->w, f, &c->in) < 0) {
    morsim__log(c->net->w, MORSIM_LOG_WARNING,
                "fleet %s: a command line over %zu bytes; closing that writer", f->actuator_stream,
                f->max_line);
    morsim__conn_close(c);
    return;
  }
  morsim__reqparser_compact(&c->in);
}
