/* The service port: requests in, answers out (MORSE reference §1). */
#include "net/net.h"
#include "services/services.h"
#include "world/record.h"

void morsim__service_on_connection(uv_stream_t *server, int status) {
  morsim__net *n = server->data;
  if (status < 0) {
    morsim__log(n->w, MORSIM_LOG_WARNING, "service port: accept failed: %s", uv_strerror(status));
    return;
  }
  morsim__conn *c = morsim__conn_new(n, CONN_SERVICE, server);
  if (c) morsim__log(n->w, MORSIM_LOG_DEBUG, "service client %u connected", (unsigned)c->id);
}

/* The request line just taken off the parser (from `start`), as it came. */
static void record_request(morsim_world *w, morsim__conn *c, size_t start) {
  const char *line = c->in.data + start;
  size_t len = c->in.start > start ? c->in.start - start : 0;
  while (len && (line[len - 1] == '\n' || line[len - 1] == '\r')) len--;
  morsim__record_service(w, 0, c->id, line, len);
}

void morsim__service_on_read(morsim__conn *c, ssize_t nread) {
  (void)nread;
  morsim__net *n = c->net;
  morsim__request req;
  /* Every complete request buffered, in order, one write per batch of
   * answers; a client with MORSIM__PAUSE_OUTPUT bytes of answers still
   * queued is not served further (nor read) until it reads them. */
  for (;;) {
    int full = 0, too_long = 0;
    while (!c->closing) {
      if (c->out.len >= MORSIM__PAUSE_OUTPUT) {
        full = 1;
        break;
      }
      size_t line0 = c->in.start;
      if (!morsim__reqparser_next(&c->in, &req)) break;
      if (MORSIM__RECORDING(n->w)) {
        /* The request, and its own answer (answers of earlier requests that
         * it preempts go through io_reply, which records them). */
        record_request(n->w, c, line0);
        morsim__buf answer = MORSIM__BUF_INIT;
        morsim__dispatch(n->w, c->id, &req, &answer);
        if (answer.len) {
          morsim__record_answers(n->w, c->id, answer.data, answer.len);
          morsim__buf_append(&c->out, answer.data, answer.len);
        }
        morsim__buf_free(&answer);
      } else {
        morsim__dispatch(n->w, c->id, &req, &c->out);
      }
      if (req.kind == MORSIM__REQ_TOO_LONG) {
        morsim__log(n->w, MORSIM_LOG_WARNING, "service client %u sent a line over %d bytes; closing it",
                    (unsigned)c->id, MORSIM__REQ_MAX_LINE);
        morsim__conn_pause_reading(c);
        c->close_after_flush = 1;
        too_long = 1;
        break;
      }
    }
    if (c->closing) break;
    morsim__conn_flush(c);
    if (c->closing || too_long) break;
    if (morsim__conn_queued(c) >= MORSIM__PAUSE_OUTPUT) {
      morsim__conn_pause_reading(c); /* backpressure */
      break;
    }
    if (!full) break; /* every complete request is answered */
  }
  morsim__reqparser_compact(&c->in);
  /* A request may have changed what may tick (quit, time scale, ...). */
  morsim__net_reschedule(n);
}

void morsim__service_resume(morsim__conn *c) {
  morsim__service_on_read(c, 0);
  if (!c->closing && !c->close_after_flush && morsim__conn_queued(c) < MORSIM__PAUSE_OUTPUT)
    morsim__conn_resume_reading(c);
}
