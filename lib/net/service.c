/* The service port: requests in, answers out (MORSE reference §1). */
#include "net/net.h"
#include "services/services.h"

void morsim__service_on_connection(uv_stream_t *server, int status) {
  morsim__net *n = server->data;
  if (status < 0) {
    morsim__log(n->w, MORSIM_LOG_WARNING, "service port: accept failed: %s", uv_strerror(status));
    return;
  }
  morsim__conn *c = morsim__conn_new(n, CONN_SERVICE, server);
  if (c) morsim__log(n->w, MORSIM_LOG_DEBUG, "service client %u connected", (unsigned)c->id);
}

void morsim__service_on_read(morsim__conn *c, ssize_t nread) {
  morsim__net *n = c->net;
  morsim__request req;
  /* Every complete request in this read, in order; one write for all. */
  while (!c->closing && morsim__reqparser_next(&c->in, &req)) {
    morsim__dispatch(n->w, c->id, &req, &c->out);
    if (req.kind == MORSIM__REQ_TOO_LONG) {
      morsim__log(n->w, MORSIM_LOG_WARNING,
                  "service client %u sent a line over %d bytes; closing it",
                  (unsigned)c->id, MORSIM__REQ_MAX_LINE);
      uv_read_stop((uv_stream_t *)&c->tcp);
      c->close_after_flush = 1;
      break;
    }
  }
  morsim__reqparser_compact(&c->in);
  morsim__conn_flush(c);
  /* A request may have changed what may tick (quit, time scale, ...). */
  morsim__net_reschedule(n);
}
