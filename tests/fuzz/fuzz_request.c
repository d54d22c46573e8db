/*
 * fuzz_request: the service port's tokenizer and everything behind it.
 *
 * Input: the chunking header of fuzz_common.h, then arbitrary bytes as a
 * client would send them. The bytes are parsed twice, once fed whole and
 * once in the header's chunks (the way reads arrive), and both passes must
 * give the same requests: a read may stop anywhere. Every request is then
 * dispatched into a started world (morsim__dispatch, as the service port
 * does, with a connection id so async services run), and each answer is
 * checked: exactly one line per request (none for a cancel or a pending
 * async call), starting with the request's id and a status word, with a
 * JSON payload that is ASCII (ensure_ascii) and parses. Async answers that
 * come later must answer a pending request, at most once each, and none may
 * go to the connection after it closed. The first line also goes through
 * the public morsim_world_request() (into a fresh world).
 */
#include <cjson/cJSON.h>

#include "fuzz_common.h"
#include "proto/jsonin.h"
#include "services/services.h"

typedef struct rec {
  morsim__req_kind kind;
  char *id, *component, *service, *params;
  size_t id_len, component_len, service_len, params_len;
  const char *error;
} rec;

typedef struct recs {
  rec *v;
  size_t n, cap;
} recs;

static char *dup_bytes(const char *s, size_t n) {
  char *d = malloc(n + 1);
  FUZZ_CHECK(d, "out of memory");
  if (n) memcpy(d, s, n);
  d[n] = '\0';
  return d;
}

static int is_ws(unsigned char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }

static void check_token(const char *s, size_t n, int nonempty, const char *what) {
  FUZZ_CHECK(!nonempty || n > 0, "empty %s", what);
  for (size_t i = 0; i < n; i++) FUZZ_CHECK(!is_ws((unsigned char)s[i]), "whitespace in %s", what);
}

static void push(recs *r, const morsim__request *q) {
  if (r->n == r->cap) {
    r->cap = r->cap ? r->cap * 2 : 16;
    r->v = realloc(r->v, sizeof *r->v * r->cap);
    FUZZ_CHECK(r->v, "out of memory");
  }
  check_token(q->id, q->id_len, 0, "id");
  if (q->kind == MORSIM__REQ_CALL) {
    check_token(q->component, q->component_len, 1, "component");
    check_token(q->service, q->service_len, 1, "service");
    if (q->params_len) {
      FUZZ_CHECK(!is_ws((unsigned char)q->params[0]) &&
                     !is_ws((unsigned char)q->params[q->params_len - 1]),
                 "params not stripped");
    }
  }
  if (q->kind == MORSIM__REQ_MALFORMED || q->kind == MORSIM__REQ_TOO_LONG)
    FUZZ_CHECK(q->error && *q->error, "a refused request without an error text");
  rec *e = &r->v[r->n++];
  memset(e, 0, sizeof *e);
  e->kind = q->kind;
  e->id = dup_bytes(q->id ? q->id : "", q->id_len);
  e->id_len = q->id_len;
  e->component = dup_bytes(q->component ? q->component : "", q->component_len);
  e->component_len = q->component_len;
  e->service = dup_bytes(q->service ? q->service : "", q->service_len);
  e->service_len = q->service_len;
  e->params = dup_bytes(q->params ? q->params : "", q->params_len);
  e->params_len = q->params_len;
  e->error = q->error;
}

static void recs_free(recs *r) {
  for (size_t i = 0; i < r->n; i++) {
    free(r->v[i].id);
    free(r->v[i].component);
    free(r->v[i].service);
    free(r->v[i].params);
  }
  free(r->v);
}

static int same_bytes(const char *a, size_t an, const char *b, size_t bn) {
  return an == bn && (an == 0 || memcmp(a, b, an) == 0);
}

static void compare(const recs *a, const recs *b) {
  FUZZ_CHECK(a->n == b->n, "whole input gave %zu requests, chunked %zu", a->n, b->n);
  for (size_t i = 0; i < a->n; i++) {
    const rec *x = &a->v[i], *y = &b->v[i];
    FUZZ_CHECK(x->kind == y->kind, "request %zu: kind %d whole, %d chunked", i, x->kind, y->kind);
    FUZZ_CHECK(same_bytes(x->id, x->id_len, y->id, y->id_len), "request %zu: ids differ", i);
    if (x->kind == MORSIM__REQ_TOO_LONG) continue; /* the texts say whether '\n' had come */
    FUZZ_CHECK(same_bytes(x->component, x->component_len, y->component, y->component_len),
               "request %zu: components differ", i);
    FUZZ_CHECK(same_bytes(x->service, x->service_len, y->service, y->service_len),
               "request %zu: services differ", i);
    FUZZ_CHECK(same_bytes(x->params, x->params_len, y->params, y->params_len),
               "request %zu: params differ", i);
    FUZZ_CHECK((x->error == NULL) == (y->error == NULL) && (!x->error || !strcmp(x->error, y->error)),
               "request %zu: error texts differ", i);
  }
}

/* Parses the payload; chunked when `c` has sizes, as service_on_read does:
 * every complete request of a read, then one compaction. */
static void parse(const fuzz_chunks *c, int chunked, recs *out) {
  morsim__reqparser p;
  morsim__reqparser_init(&p, c->max_line);
  size_t off = 0, k = 0;
  morsim__request q;
  do {
    size_t n = c->payload_len - off;
    if (chunked && c->nsizes) {
      size_t want = c->sizes[k++ % c->nsizes];
      if (want < n) n = want;
    }
    fuzz_feed(&p, c, c->payload + off, n);
    off += n;
    while (morsim__reqparser_next(&p, &q)) {
      push(out, &q);
      if (q.kind == MORSIM__REQ_TOO_LONG) {
        /* Poisoned: nothing more comes out of it. */
        FUZZ_CHECK(!morsim__reqparser_next(&p, &q), "a poisoned parser gave another request");
        break;
      }
    }
    morsim__reqparser_compact(&p);
    FUZZ_CHECK(p.start == 0 && p.len <= p.cap, "compaction left start %zu", p.start);
  } while (off < c->payload_len);
  morsim__reqparser_free(&p);
}

/* --------------------------------------------------------- answers */

static const char *const statuses[] = {"SUCCESS", "FAILED", "PREEMPTED"};

/* Checks one answer line (with its '\n'); returns the status index. */
static int check_answer(const char *line, size_t len, const char *id, size_t id_len) {
  FUZZ_CHECK(len > 0 && line[len - 1] == '\n', "an answer without its newline");
  FUZZ_CHECK(memchr(line, '\n', len - 1) == NULL, "a newline inside an answer: %.*s", (int)len, line);
  size_t bad;
  size_t pos = 0;
  if (morsim__utf8_valid(id, id_len, &bad)) {
    FUZZ_CHECK(len > id_len && memcmp(line, id, id_len) == 0, "the answer does not start with the id");
    pos = id_len;
  } else {
    /* Non-UTF-8 ids come back with the bad bytes replaced, same length. */
    FUZZ_CHECK(len > id_len, "short answer for a non-UTF-8 id");
    pos = id_len;
  }
  FUZZ_CHECK(line[pos] == ' ', "no space after the id");
  pos++;
  int status = -1;
  for (int s = 0; s < 3; s++) {
    size_t n = strlen(statuses[s]);
    if (len - pos >= n && memcmp(line + pos, statuses[s], n) == 0 &&
        (line[pos + n] == '\n' || line[pos + n] == ' ')) {
      status = s;
      pos += n;
      break;
    }
  }
  FUZZ_CHECK(status >= 0, "no status word: %.*s", (int)len, line);
  if (line[pos] == '\n') {
    FUZZ_CHECK(status != MORSIM__STATUS_FAILED, "FAILED without a message");
    return status;
  }
  pos++; /* the single space */
  const char *json = line + pos;
  size_t jlen = len - 1 - pos;
  FUZZ_CHECK(jlen > 0, "a space but no payload");
  for (size_t i = 0; i < jlen; i++)
    FUZZ_CHECK((unsigned char)json[i] < 0x80 && (unsigned char)json[i] >= 0x20,
               "non-ASCII or control byte %02x in a payload", (unsigned char)json[i]);
  if (status == MORSIM__STATUS_FAILED) {
    FUZZ_CHECK(fuzz_json_string_ok(json, jlen), "a FAILED text that is not a JSON string: %.*s",
               (int)jlen, json);
    return status;
  }
  /* A result, read as a MORSE client's json.loads would: cJSON (it keeps
   * \u0000), else the library's reader (Infinity/NaN, lone surrogate
   * escapes); trailing bytes are an error for both. */
  const char *end = NULL;
  cJSON *v = cJSON_ParseWithLengthOpts(json, jlen, &end, 0);
  if (v && end != json + jlen) {
    cJSON_Delete(v);
    v = NULL;
  }
  if (!v) {
    morsim__json_error jerr;
    v = morsim__json_parse(json, jlen, &jerr);
  }
  FUZZ_CHECK(v, "payload is not JSON: %.*s", (int)jlen, json);
  cJSON_Delete(v);
  return status;
}

/* Async answers through the world's io hook. */
typedef struct replies {
  uint64_t conn;
  int closed;
  recs *pending; /* ids of pending requests (kind CALL) */
  unsigned *answered;
  size_t count;
} replies;

static replies g_replies;

static void on_reply(void *ctx, uint64_t conn, const char *line, size_t len) {
  (void)ctx;
  replies *r = &g_replies;
  FUZZ_CHECK(conn == r->conn, "an answer for connection %llu", (unsigned long long)conn);
  FUZZ_CHECK(!r->closed, "an answer after the connection closed: %.*s", (int)len, line);
  /* Whose answer is it? The first pending request with that id not yet
   * answered. */
  const char *sp = memchr(line, ' ', len);
  FUZZ_CHECK(sp, "an async answer without a space");
  size_t id_len = (size_t)(sp - line);
  size_t i;
  for (i = 0; i < r->pending->n; i++) {
    const rec *e = &r->pending->v[i];
    if (!r->answered[i] && e->id_len == id_len && memcmp(e->id, line, id_len) == 0) break;
  }
  FUZZ_CHECK(i < r->pending->n, "an async answer for no pending request: %.*s", (int)len, line);
  int st = check_answer(line, len, r->pending->v[i].id, r->pending->v[i].id_len);
  FUZZ_CHECK(st != MORSIM__STATUS_FAILED, "an async request failed after it was accepted");
  r->answered[i]++;
  r->count++;
}

static void dispatch_all(const recs *reqs) {
  morsim_world *w = fuzz_world_new(1);
  FUZZ_CHECK(w, "the world did not start");
  recs pending = {0};
  memset(&g_replies, 0, sizeof g_replies);
  g_replies.conn = 0x100000001ull;
  g_replies.pending = &pending;
  g_replies.answered = calloc(reqs->n + 1, sizeof *g_replies.answered);
  FUZZ_CHECK(g_replies.answered, "out of memory");
  w->io.reply = on_reply;

  morsim__buf out = MORSIM__BUF_INIT;
  for (size_t i = 0; i < reqs->n; i++) {
    const rec *e = &reqs->v[i];
    morsim__request q = {e->kind,        e->id,      e->id_len,     e->component,
                         e->component_len, e->service, e->service_len, e->params,
                         e->params_len,  e->error};
    if (q.kind != MORSIM__REQ_CALL) q.component = q.service = q.params = NULL;
    size_t before = out.len;
    morsim__dispatch(w, g_replies.conn, &q, &out);
    FUZZ_CHECK(!out.oom, "out of memory in dispatch");
    size_t n = out.len - before;
    if (q.kind == MORSIM__REQ_CANCEL) {
      FUZZ_CHECK(n == 0, "a cancel was answered: %.*s", (int)n, out.data + before);
    } else if (n == 0) {
      FUZZ_CHECK(q.kind == MORSIM__REQ_CALL, "a refused request got no answer");
      push(&pending, &q); /* an async request now running */
    } else {
      int st = check_answer(out.data + before, n, e->id, e->id_len);
      if (q.kind != MORSIM__REQ_CALL)
        FUZZ_CHECK(st == MORSIM__STATUS_FAILED, "a malformed request did not fail");
    }
    if (q.kind == MORSIM__REQ_TOO_LONG) break; /* the server closes the connection */
    /* Keep the output small: nothing reads it here. */
    if (out.len > 65536) morsim__buf_clear(&out);
  }
  /* Time passes: sleeps fire, gotos move; then the client goes away. */
  FUZZ_CHECK(morsim_world_step(w, 3) == 0, "step failed: %s", morsim_world_errmsg(w));
  morsim__services_conn_closed(w, g_replies.conn);
  g_replies.closed = 1;
  FUZZ_CHECK(morsim_world_step(w, 3) == 0, "step failed: %s", morsim_world_errmsg(w));
  for (size_t i = 0; i < pending.n; i++)
    FUZZ_CHECK(g_replies.answered[i] <= 1, "request %zu answered %u times", i, g_replies.answered[i]);

  morsim__buf_free(&out);
  morsim_world_free(w);
  recs_free(&pending);
  free(g_replies.answered);
  g_replies.answered = NULL;
}

/* The public in-process entry point, on the first line of the payload. */
static void public_request(const fuzz_chunks *c) {
  morsim_world *w = fuzz_world_new(1);
  FUZZ_CHECK(w, "the world did not start");
  char small[8], big[4096];
  const char *line = (const char *)c->payload;
  const char *nl = memchr(line, '\n', c->payload_len);
  size_t n = nl ? (size_t)(nl - line) : c->payload_len;
  morsim__request q;
  morsim__request_parse_line(line, n > MORSIM__REQ_MAX_LINE ? 256 : n, &q);
  int rc = morsim_world_request(w, line, c->payload_len, big, sizeof big);
  if (q.kind == MORSIM__REQ_CANCEL && n <= MORSIM__REQ_MAX_LINE) {
    FUZZ_CHECK(rc == 0, "a cancel through morsim_world_request returned %d", rc);
  } else {
    FUZZ_CHECK(rc == MORSIM_ESHORT || (rc > 0 && (size_t)rc < sizeof big && big[rc] == '\0'),
               "morsim_world_request returned %d", rc);
    if (rc > 0) check_answer(big, (size_t)rc, q.id, q.id_len);
  }
  rc = morsim_world_request(w, line, c->payload_len, small, sizeof small);
  FUZZ_CHECK(rc == MORSIM_ESHORT || (rc >= 0 && (size_t)rc < sizeof small), "short buffer: %d", rc);
  morsim_world_free(w);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fuzz_chunks c;
  if (fuzz_chunks_parse(data, size, MORSIM__REQ_MAX_LINE, &c) < 0) return 0;
  recs whole = {0}, chunked = {0};
  parse(&c, 0, &whole);
  parse(&c, 1, &chunked);
  compare(&whole, &chunked);
  dispatch_all(&chunked);
  if (c.payload_len) public_request(&c);
  recs_free(&whole);
  recs_free(&chunked);
  return 0;
}
