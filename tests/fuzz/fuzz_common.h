/*
 * Shared by the fuzz targets: a quiet world with the scene the targets
 * exercise, invariant checks that abort (assert() is compiled out in
 * RelWithDebInfo builds), and the chunking header that the tokenizer and
 * stream targets read from the front of their input.
 *
 * Nothing here binds a port other than the service port with port 0 (the
 * OS picks a free one on 127.0.0.1): no stream ports, no sync port, so a
 * fuzzing run never collides with other servers on the machine.
 */
#ifndef MORSIM_TESTS_FUZZ_COMMON_H
#define MORSIM_TESTS_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "morsim/morsim.h"
#include "proto/request.h"
#include "world/world.h"

#define FUZZ_CHECK(cond, ...)                                              \
  do {                                                                     \
    if (!(cond)) {                                                         \
      fprintf(stderr, "fuzz invariant failed at %s:%d: %s\n  ", __FILE__, \
              __LINE__, #cond);                                            \
      fprintf(stderr, __VA_ARGS__);                                        \
      fputc('\n', stderr);                                                 \
      abort();                                                             \
    }                                                                      \
  } while (0)

/* 1 when `s` is one JSON string as json.loads reads it and as the JSON
 * writer (ensure_ascii) writes it: quotes, printable ASCII, and the escapes
 * \" \\ \/ \b \f \n \r \t \uXXXX (any code unit: Python takes \u0000 and
 * lone surrogates, which neither cJSON nor the library's reader keeps). */
static inline int fuzz_json_string_ok(const char *s, size_t n) {
  if (n < 2 || s[0] != '"' || s[n - 1] != '"') return 0;
  for (size_t i = 1; i < n - 1; i++) {
    unsigned char c = (unsigned char)s[i];
    if (c < 0x20 || c >= 0x7f || c == '"') return 0;
    if (c != '\\') continue;
    if (++i >= n - 1) return 0;
    if (strchr("\"\\/bfnrt", s[i])) continue;
    if (s[i] != 'u' || i + 4 >= n - 1) return 0;
    for (int k = 1; k <= 4; k++)
      if (!strchr("0123456789abcdefABCDEF", s[i + k])) return 0;
    i += 4;
  }
  return 1;
}

static inline void fuzz_quiet_log(void *ud, int level, const char *msg) {
  (void)ud;
  (void)level;
  (void)msg;
}

/* A world configured like morsim-server's default scene plus a Waypoint
 * robot, relative time, fast mode, log lines swallowed. `start`: bind the
 * service port (port 0) and build physics. Returns NULL on failure (which
 * the targets treat as a finding: it must not fail). */
static inline morsim_world *fuzz_world_new(int start) {
  morsim_world *w = NULL;
  if (morsim_world_new(&w) < 0) return NULL;
  morsim_world_set_log_callback(w, fuzz_quiet_log, NULL);
  morsim_world_set_service_port(w, 0);
  morsim_world_set_relative_time(w, 1);
  morsim_world_set_time_strategy(w, MORSIM_TIME_FAST);
  if (morsim_robot_add(w, "ATRV", "robot") < 0 ||
      morsim_component_add(w, "Pose", "robot.pose") < 0 ||
      morsim_component_add(w, "MotionVW", "robot.motion") < 0 ||
      morsim_component_add_service(w, "robot.pose") < 0 ||
      morsim_component_add_service(w, "robot.motion") < 0 ||
      morsim_robot_add(w, "ATRV", "robi") < 0 ||
      morsim_component_add(w, "Waypoint", "robi.wp") < 0 ||
      morsim_component_add_service(w, "robi.wp") < 0 ||
      morsim_component_add_service(w, "robi") < 0) {
    fprintf(stderr, "fuzz: cannot build the scene: %s\n", morsim_world_errmsg(w));
    morsim_world_free(w);
    return NULL;
  }
  if (start && morsim_world_start(w) < 0) {
    fprintf(stderr, "fuzz: cannot start the world: %s\n", morsim_world_errmsg(w));
    morsim_world_free(w);
    return NULL;
  }
  return w;
}

/* The chunking header: byte 0 says how many chunk-size bytes follow
 * (bits 0-2, 0 = everything in one chunk), how the bytes reach the parser
 * (bit 3: 0 feed() copies, 1 space()+commit() as libuv reads do) and the
 * line limit (bits 4-7: 15 = the production limit `dflt_limit`, otherwise
 * 256 + 128 * v bytes, small enough for inputs to cross it). */
typedef struct fuzz_chunks {
  size_t sizes[7];
  size_t nsizes;
  int use_space;
  size_t max_line;
  const uint8_t *payload;
  size_t payload_len;
} fuzz_chunks;

static inline int fuzz_chunks_parse(const uint8_t *data, size_t size, size_t dflt_limit, fuzz_chunks *c) {
  memset(c, 0, sizeof *c);
  if (size < 1) return -1;
  size_t k = data[0] & 7;
  if (size < 1 + k) return -1;
  c->nsizes = k;
  for (size_t i = 0; i < k; i++) c->sizes[i] = (size_t)data[1 + i] + 1;
  c->use_space = (data[0] >> 3) & 1;
  unsigned v = data[0] >> 4;
  c->max_line = v == 15 ? dflt_limit : 256 + 128 * (size_t)v;
  c->payload = data + 1 + k;
  c->payload_len = size - 1 - k;
  return 0;
}

/* Appends `n` bytes to the parser the way the header says. */
static inline void fuzz_feed(morsim__reqparser *p, const fuzz_chunks *c, const uint8_t *bytes, size_t n) {
  if (!c->use_space) {
    FUZZ_CHECK(morsim__reqparser_feed(p, (const char *)bytes, n) == 0, "feed failed (%zu bytes)", n);
    return;
  }
  char *dst = NULL;
  size_t room = morsim__reqparser_space(p, n ? n : 1, &dst);
  FUZZ_CHECK(room >= n && dst, "space() gave %zu bytes for %zu", room, n);
  memcpy(dst, bytes, n);
  morsim__reqparser_commit(p, n);
}

#endif
