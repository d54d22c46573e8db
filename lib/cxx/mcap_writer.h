/* MCAP files for the C layers: the MCAP C++ library's writer
 * (third_party/mcap, header-only) behind a C interface.
 *
 * One writer per file. morsim__mcap_write only copies the message into a
 * queue: a thread of the writer's own writes it, compresses the chunks and
 * flushes the file, so the caller (the world's loop) never waits for them.
 * The queue holds at most 64 MiB; beyond that a write fails (-1, the
 * message dropped and counted) instead of blocking. Messages go into chunks (compressed with zstd or
 * lz4, or not at all); every time a chunk is full, or the owner closes it
 * early (morsim__mcap_close_chunk), the chunk is written and the file
 * flushed to the kernel, so a file cut short (a crash) is readable up to
 * its last complete chunk. morsim__mcap_close writes the summary (indexes,
 * statistics) and the footer.
 *
 * Nothing here throws or aborts: failures return -1 and keep a message. */
#ifndef MORSIM_CXX_MCAP_WRITER_H
#define MORSIM_CXX_MCAP_WRITER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct morsim__mcap morsim__mcap;

/* Creates (truncates) `path`. `compression` is "zstd", "lz4" or "" (none);
 * `chunk_size` the uncompressed bytes of a chunk (0: the library's 768 KiB).
 * NULL on failure, with the reason in `err` (when err_len > 0). */
morsim__mcap *morsim__mcap_open(const char *path, const char *compression, uint64_t chunk_size,
                                char *err, size_t err_len);

/* A schema (encoding "jsonschema" for JSON channels): its id (> 0), 0 on failure. */
uint16_t morsim__mcap_schema(morsim__mcap *m, const char *name, const char *encoding,
                             const char *data, size_t len);
/* A channel on `topic` with messages in `encoding` ("json") of `schema`;
 * `meta` holds key, value pairs and ends with NULL (or is NULL). Its id,
 * or 0xffff on failure (0 is a valid channel id). */
#define MORSIM__MCAP_NO_CHANNEL 0xffffu
uint16_t morsim__mcap_channel(morsim__mcap *m, const char *topic, const char *encoding,
                              uint16_t schema, const char *const *meta);

/* One message: `sequence` is the owner's counter, `log_time` and
 * `publish_time` nanoseconds. 0, or -1. */
int morsim__mcap_write(morsim__mcap *m, uint16_t channel, uint32_t sequence, uint64_t log_time,
                       uint64_t publish_time, const void *data, size_t len);
/* An attachment (a file carried along, e.g. "scene.json"). 0, or -1. */
int morsim__mcap_attach(morsim__mcap *m, const char *name, const char *media_type,
                        const void *data, size_t len, uint64_t log_time);
/* A metadata record `name` of key, value pairs (NULL-terminated). 0, or -1. */
int morsim__mcap_metadata(morsim__mcap *m, const char *name, const char *const *kv);

/* Writes the open chunk (if any) and flushes the file, after what is queued. */
void morsim__mcap_close_chunk(morsim__mcap *m);
/* Messages queued so far, and messages dropped (the queue was full). */
uint64_t morsim__mcap_messages(const morsim__mcap *m);
uint64_t morsim__mcap_dropped(const morsim__mcap *m);
/* The first failure's message ("" when none); valid until the next call. */
const char *morsim__mcap_error(morsim__mcap *m);
/* Finishes the file (summary and footer) and frees the writer. NULL is a
 * no-op. 0, or -1 when the file could not be completed. */
int morsim__mcap_close(morsim__mcap *m);

/* The vendored library's version ("2.1.3"). */
const char *morsim__mcap_library_version(void);

#ifdef __cplusplus
}
#endif

#endif
