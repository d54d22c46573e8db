/*
 * The service-port grammar (MORSE reference §1.2): one request per line,
 *
 *     <id> <component> <service> [<json params>]
 *     <id> cancel
 *
 * Parsing does no I/O: the connection owns a byte buffer that reads append
 * to, and morsim__reqparser_next() takes complete lines off its front. The
 * parser remembers how far it has searched for '\n', so bytes trickling in
 * one at a time cost O(n) overall, and it refuses a line as soon as it grows
 * past the limit, before the newline arrives (Redis's inline-buffer rule).
 */
#ifndef MORSIM_PROTO_REQUEST_H
#define MORSIM_PROTO_REQUEST_H

#include <stddef.h>

/* MORSE's 4096-byte reads could not carry more; we allow 64 KiB a line. */
#define MORSIM__REQ_MAX_LINE (64 * 1024)

typedef enum {
  MORSIM__REQ_CALL = 0,   /* id component service [params] */
  MORSIM__REQ_CANCEL,     /* id cancel */
  MORSIM__REQ_MALFORMED,  /* answer FAILED with `error`, keep the connection */
  MORSIM__REQ_TOO_LONG    /* answer FAILED with `error`, then close */
} morsim__req_kind;

/* Views into the parser's buffer, valid until the next feed or compact. */
typedef struct morsim__request {
  morsim__req_kind kind;
  const char *id;
  size_t id_len;
  const char *component;
  size_t component_len;
  const char *service;
  size_t service_len;
  const char *params; /* stripped; params_len 0 means none */
  size_t params_len;
  const char *error; /* static text for MALFORMED / TOO_LONG */
} morsim__request;

typedef struct morsim__reqparser {
  char *data;
  size_t len;     /* bytes held */
  size_t cap;
  size_t start;   /* first byte not yet parsed */
  size_t scanned; /* bytes after `start` known to hold no '\n' */
  size_t max_line;
  int mapped;     /* `data` is an anonymous mapping (a big buffer), not malloc'd */
} morsim__reqparser;

void morsim__reqparser_init(morsim__reqparser *p, size_t max_line);
void morsim__reqparser_free(morsim__reqparser *p);

/* Space for the next read: at least `suggested` bytes at *out. Returns the
 * room available or 0 when out of memory. Reads then commit their count. */
size_t morsim__reqparser_space(morsim__reqparser *p, size_t suggested, char **out);
void morsim__reqparser_commit(morsim__reqparser *p, size_t n);
/* Copies bytes in (for callers that do not read into the buffer). */
int morsim__reqparser_feed(morsim__reqparser *p, const char *data, size_t n);

/* Takes the next complete line. Returns 1 and fills `out`, or 0 when no
 * complete line is buffered. A TOO_LONG result poisons the parser (every
 * later call returns 0): the caller closes the connection. */
int morsim__reqparser_next(morsim__reqparser *p, morsim__request *out);

/* Raw line framing for stream readers: returns 1 with the next complete
 * line (without '\n' and a trailing '\r'), 0 when none is complete, or -1
 * when a line exceeds the parser's limit (the parser is then poisoned). */
int morsim__reqparser_next_line(morsim__reqparser *p, const char **line, size_t *len);

/* Bytes buffered after the last complete line. */
static inline size_t morsim__reqparser_pending(const morsim__reqparser *p) {
  return p->len - p->start;
}

/* Drops the parsed prefix; call once after a batch of next() calls. */
void morsim__reqparser_compact(morsim__reqparser *p);

/* Tokenises one line (without its '\n') into `out`. Pure; exposed for the
 * in-process request API and for tests. */
void morsim__request_parse_line(const char *line, size_t len, morsim__request *out);

/* 1 if `s` is valid UTF-8 (no overlongs, no surrogates, <= U+10FFFF);
 * otherwise 0 and *bad_at is the offset of the first bad byte. */
int morsim__utf8_valid(const char *s, size_t len, size_t *bad_at);

#endif
