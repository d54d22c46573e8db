/* A growable byte buffer: the one string builder every layer shares. */
#ifndef MORSIM_CORE_BUF_H
#define MORSIM_CORE_BUF_H

#include <stdarg.h>
#include <stddef.h>

typedef struct morsim__buf {
  char *data; /* NUL-terminated when non-NULL */
  size_t len;
  size_t cap;
  int oom; /* sticky: set once an allocation failed; later appends are no-ops */
} morsim__buf;

#define MORSIM__BUF_INIT {NULL, 0, 0, 0}

void morsim__buf_free(morsim__buf *b);
/* Makes room for `extra` more bytes (plus a NUL). 0 or MORSIM_ENOMEM. */
int morsim__buf_reserve(morsim__buf *b, size_t extra);
void morsim__buf_append(morsim__buf *b, const void *data, size_t len);
void morsim__buf_puts(morsim__buf *b, const char *s);
void morsim__buf_putc(morsim__buf *b, char c);
void morsim__buf_printf(morsim__buf *b, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
void morsim__buf_vprintf(morsim__buf *b, const char *fmt, va_list ap);
/* Drops the first `n` bytes (compaction after a batch of parsed input). */
void morsim__buf_consume(morsim__buf *b, size_t n);
static inline void morsim__buf_clear(morsim__buf *b) {
  b->len = 0;
  if (b->data) b->data[0] = '\0';
}

#endif
