#include "core/buf.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "morsim/morsim.h"

void morsim__buf_free(morsim__buf *b) {
  free(b->data);
  b->data = NULL;
  b->len = b->cap = 0;
  b->oom = 0;
}

int morsim__buf_reserve(morsim__buf *b, size_t extra) {
  if (b->oom) return MORSIM_ENOMEM;
  if (extra > ((size_t)-1) / 2 - b->len) goto fail;
  size_t need = b->len + extra + 1;
  if (need <= b->cap) return 0;
  size_t cap = b->cap ? b->cap : 64;
  while (cap < need) cap *= 2;
  char *p = realloc(b->data, cap);
  if (!p) goto fail;
  b->data = p;
  b->cap = cap;
  return 0;
fail:
  b->oom = 1;
  return MORSIM_ENOMEM;
}

void morsim__buf_append(morsim__buf *b, const void *data, size_t len) {
  if (morsim__buf_reserve(b, len)) return;
  if (len) memcpy(b->data + b->len, data, len);
  b->len += len;
  b->data[b->len] = '\0';
}

void morsim__buf_puts(morsim__buf *b, const char *s) { morsim__buf_append(b, s, strlen(s)); }

void morsim__buf_putc(morsim__buf *b, char c) {
  /* The fast path too must honour a sticky oom: a failed buffer stays as it
   * was when the failure happened. */
  if (!b->oom && b->len + 1 < b->cap) {
    b->data[b->len++] = c;
    b->data[b->len] = '\0';
    return;
  }
  morsim__buf_append(b, &c, 1);
}

void morsim__buf_vprintf(morsim__buf *b, const char *fmt, va_list ap) {
  va_list ap2;
  va_copy(ap2, ap);
  char small[256];
  int n = vsnprintf(small, sizeof small, fmt, ap);
  if (n < 0) {
    va_end(ap2);
    return;
  }
  if ((size_t)n < sizeof small) {
    morsim__buf_append(b, small, (size_t)n);
  } else if (morsim__buf_reserve(b, (size_t)n) == 0) {
    vsnprintf(b->data + b->len, (size_t)n + 1, fmt, ap2);
    b->len += (size_t)n;
  }
  va_end(ap2);
}

void morsim__buf_printf(morsim__buf *b, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  morsim__buf_vprintf(b, fmt, ap);
  va_end(ap);
}

void morsim__buf_consume(morsim__buf *b, size_t n) {
  if (n >= b->len) {
    morsim__buf_clear(b);
    return;
  }
  memmove(b->data, b->data + n, b->len - n);
  b->len -= n;
  b->data[b->len] = '\0';
}
