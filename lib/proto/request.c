#include "proto/request.h"

#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

/* Python's str.strip()/split() whitespace, restricted to ASCII: space,
 * \t \n \v \f \r and the separators 0x1c-0x1f. */
static inline int is_ws(unsigned char c) {
  return c == ' ' || (c >= '\t' && c <= '\r') || (c >= 0x1c && c <= 0x1f);
}

void morsim__reqparser_init(morsim__reqparser *p, size_t max_line) {
  memset(p, 0, sizeof *p);
  p->max_line = max_line ? max_line : MORSIM__REQ_MAX_LINE;
}

/* Buffers this big are mapped on their own, so that their memory goes back
 * to the system as soon as they shrink or close: glibc would keep them in
 * its heap (it raises its mmap threshold after the first such free), and a
 * thousand writers each dropped with a 1 MiB partial line would leave the
 * process that much bigger. */
#define MAP_FROM (256u << 10)

static void release(morsim__reqparser *p) {
  if (p->mapped) munmap(p->data, p->cap);
  else free(p->data);
  p->data = NULL;
  p->cap = 0;
  p->mapped = 0;
}

static int resize(morsim__reqparser *p, size_t cap) {
  if (cap < MAP_FROM && !p->mapped) {
    char *d = realloc(p->data, cap);
    if (!d) return -1;
    p->data = d;
  } else if (p->mapped) {
    /* Linux moves the pages, not the bytes: no copy, and no fault again on
     * what was already touched (a thousand 1 MiB lines growing by doubling
     * spent most of their time in page faults and copies). */
    char *d = mremap(p->data, p->cap, cap, MREMAP_MAYMOVE);
    if (d == MAP_FAILED) return -1;
    p->data = d;
  } else {
    char *d = mmap(NULL, cap, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (d == MAP_FAILED) return -1;
    if (p->len) memcpy(d, p->data, p->len);
    release(p);
    p->data = d;
    p->mapped = 1;
  }
  p->cap = cap;
  return 0;
}

void morsim__reqparser_free(morsim__reqparser *p) {
  release(p);
  memset(p, 0, sizeof *p);
}

size_t morsim__reqparser_space(morsim__reqparser *p, size_t suggested, char **out) {
  if (p->cap - p->len < suggested) {
    /* Compact first: parsed bytes at the front are dead. */
    morsim__reqparser_compact(p);
    if (p->cap - p->len < suggested) {
      size_t cap = p->cap ? p->cap : 4096;
      while (cap - p->len < suggested) cap *= 2;
      if (resize(p, cap) < 0) return 0;
    }
  }
  *out = p->data + p->len;
  return p->cap - p->len;
}

void morsim__reqparser_commit(morsim__reqparser *p, size_t n) { p->len += n; }

int morsim__reqparser_feed(morsim__reqparser *p, const char *data, size_t n) {
  char *dst;
  if (n && morsim__reqparser_space(p, n, &dst) < n) return -1;
  if (n) memcpy(dst, data, n);
  p->len += n;
  return 0;
}

/* An empty buffer bigger than this goes back to the allocator: one long
 * line must not keep its memory for the connection's lifetime. */
#define KEEP_EMPTY_CAP (256u << 10)

void morsim__reqparser_compact(morsim__reqparser *p) {
  if (!p->data) return;
  if (p->start) {
    memmove(p->data, p->data + p->start, p->len - p->start);
    p->len -= p->start;
    p->start = 0;
  }
  if (p->len == 0 && p->cap > KEEP_EMPTY_CAP) {
    release(p);
    p->scanned = 0;
  }
}

/* Takes the next complete line off the buffer: 1 with the line, 0 when it
 * is not complete yet, -1 when it is (or is growing) past the limit, with
 * `line`/`len` then giving its first bytes (at most 256), and the parser
 * poisoned. */
static int take_line(morsim__reqparser *p, const char **line, size_t *len) {
  const char *base = p->data + p->start;
  size_t avail = p->len - p->start;
  const char *nl = avail > p->scanned ? memchr(base + p->scanned, '\n', avail - p->scanned) : NULL;
  size_t n = nl ? (size_t)(nl - base) : avail;
  if (!nl) p->scanned = avail;
  if (n > p->max_line) {
    /* Refused before the newline arrives (Redis's inline-buffer rule). */
    p->max_line = 0;
    *line = base;
    *len = n < 256 ? n : 256;
    return -1;
  }
  if (!nl) return 0;
  p->start += n + 1;
  p->scanned = 0;
  *line = base;
  *len = n;
  return 1;
}

int morsim__reqparser_next(morsim__reqparser *p, morsim__request *out) {
  if (p->max_line == 0 || !p->data) return 0; /* poisoned, or nothing fed yet */
  const char *line;
  size_t len;
  int r = take_line(p, &line, &len);
  if (r == 0) return 0;
  morsim__request_parse_line(line, len, out);
  if (r < 0) {
    /* Answer with whatever id the line started with, then close. */
    out->kind = MORSIM__REQ_TOO_LONG;
    out->error = "Malformed request! line longer than 65536 bytes; closing";
  }
  return 1;
}

int morsim__reqparser_next_line(morsim__reqparser *p, const char **line, size_t *len) {
  if (p->max_line == 0) return -1;
  if (!p->data) return 0;
  int r = take_line(p, line, len);
  if (r == 1 && *len && (*line)[*len - 1] == '\r') (*len)--;
  return r;
}

/* Advances over one whitespace-delimited token; returns its end. */
static const char *token_end(const char *s, const char *end) {
  while (s < end && !is_ws((unsigned char)*s)) s++;
  return s;
}

static const char *skip_ws(const char *s, const char *end) {
  while (s < end && is_ws((unsigned char)*s)) s++;
  return s;
}

void morsim__request_parse_line(const char *line, size_t len, morsim__request *out) {
  memset(out, 0, sizeof *out);
  const char *s = line, *end = line + len;
  /* strip() */
  s = skip_ws(s, end);
  while (end > s && is_ws((unsigned char)end[-1])) end--;

  const char *id_end = token_end(s, end);
  out->id = s;
  out->id_len = (size_t)(id_end - s);
  const char *rest = skip_ws(id_end, end);
  if (rest == end) {
    /* MORSE: fewer than two tokens; the id is the whole stripped line. */
    out->kind = MORSIM__REQ_MALFORMED;
    out->error = "Malformed request! ";
    return;
  }

  size_t bad;
  if (!morsim__utf8_valid(line, len, &bad)) {
    out->kind = MORSIM__REQ_MALFORMED;
    out->error = "Malformed request! the request is not valid UTF-8";
    return;
  }

  const char *comp_end = token_end(rest, end);
  out->component = rest;
  out->component_len = (size_t)(comp_end - rest);
  const char *svc = skip_ws(comp_end, end);
  if (svc == end) {
    if (out->component_len == 6 && memcmp(rest, "cancel", 6) == 0) {
      out->kind = MORSIM__REQ_CANCEL;
      return;
    }
    /* MORSE crashed here (one value unpacked into three names). */
    out->kind = MORSIM__REQ_MALFORMED;
    out->error = "Malformed request! expected '<id> <component> <service> [<json list>]'";
    return;
  }
  const char *svc_end = token_end(svc, end);
  out->service = svc;
  out->service_len = (size_t)(svc_end - svc);
  const char *params = skip_ws(svc_end, end);
  out->params = params;
  out->params_len = (size_t)(end - params);
  out->kind = MORSIM__REQ_CALL;
}

int morsim__utf8_valid(const char *str, size_t len, size_t *bad_at) {
  const unsigned char *s = (const unsigned char *)str;
  size_t i = 0;
  while (i < len) {
    unsigned char c = s[i];
    if (c < 0x80) {
      i++;
      continue;
    }
    size_t n;
    unsigned cp;
    if (c >= 0xc2 && c <= 0xdf) {
      n = 1;
      cp = c & 0x1f;
    } else if (c >= 0xe0 && c <= 0xef) {
      n = 2;
      cp = c & 0x0f;
    } else if (c >= 0xf0 && c <= 0xf4) {
      n = 3;
      cp = c & 0x07;
    } else {
      goto bad;
    }
    if (len - i <= n) goto bad;
    for (size_t k = 1; k <= n; k++) {
      if ((s[i + k] & 0xc0) != 0x80) goto bad;
      cp = (cp << 6) | (s[i + k] & 0x3f);
    }
    if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10ffff)) ||
        (cp >= 0xd800 && cp <= 0xdfff))
      goto bad;
    i += n + 1;
  }
  return 1;
bad:
  if (bad_at) *bad_at = i;
  return 0;
}
