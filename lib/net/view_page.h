/* The browser page of the live view (doc/view.md, "The browser page"):
 * the files of lib/net/view_page/, embedded into the library at build time
 * by cmake/embed_view_page.cmake, served over plain HTTP on the view's port
 * by lib/net/view.c. */
#ifndef MORSIM_NET_VIEW_PAGE_H
#define MORSIM_NET_VIEW_PAGE_H

#include <stddef.h>

typedef struct morsim__page_file {
  const char *path;         /* "/index.html": a URL path, matched exactly */
  const char *content_type; /* from the file name's extension */
  const unsigned char *data;
  size_t len;
} morsim__page_file;

extern const morsim__page_file morsim__view_page_files[];
extern const int morsim__view_page_file_count;

#endif
