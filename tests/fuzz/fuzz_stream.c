/*
 * fuzz_stream: an actuator's data stream, from bytes to the robot.
 *
 * Input: the chunking header of fuzz_common.h, then arbitrary bytes as a
 * stream writer would send them. The line framing
 * (morsim__reqparser_next_line, 1 MiB lines in production) runs on the
 * whole input and on the header's chunks and must give the same lines and
 * refuse an oversized one at the same place. As the stream reader does,
 * the newest non-empty line of each read wins; it is merged
 * (morsim__object_merge) into a MotionVW and a Waypoint, and the world
 * ticks (up to 32 times an input) so that both actuators act on what was
 * merged; the Waypoint also gets it through the tick's own command path. Checked: a refused
 * line (-1) leaves the record untouched and says why; a taken line never
 * puts NaN into a field; no more keys are taken than the line has; the
 * world keeps ticking.
 */
#include <cjson/cJSON.h>
#include <math.h>

#include "components/component.h"
#include "fuzz_common.h"
#include "net/net.h"
#include "proto/jsonin.h"

typedef struct lines {
  char **v;
  size_t *len;
  size_t n, cap;
  long poisoned_at; /* index of the line that was refused, or -1 */
} lines;

static void lines_push(lines *l, const char *s, size_t n) {
  if (l->n == l->cap) {
    l->cap = l->cap ? l->cap * 2 : 16;
    l->v = realloc(l->v, sizeof *l->v * l->cap);
    l->len = realloc(l->len, sizeof *l->len * l->cap);
    FUZZ_CHECK(l->v && l->len, "out of memory");
  }
  char *d = malloc(n + 1);
  FUZZ_CHECK(d, "out of memory");
  if (n) memcpy(d, s, n);
  d[n] = '\0';
  l->v[l->n] = d;
  l->len[l->n++] = n;
}

static void lines_free(lines *l) {
  for (size_t i = 0; i < l->n; i++) free(l->v[i]);
  free(l->v);
  free(l->len);
}

/* Keys of the line as the library's own JSON reader sees them (it takes
 * Python's NaN/Infinity, which cJSON alone refuses). */
static size_t count_keys(const char *s, size_t n) {
  morsim__json_error jerr;
  cJSON *v = morsim__json_parse(s, n, &jerr);
  size_t k = 0;
  if (v && cJSON_IsObject(v))
    for (const cJSON *c = v->child; c; c = c->next) k++;
  cJSON_Delete(v);
  return k;
}

static void merge_one(morsim__object *o, const char *line, size_t len) {
  size_t sz = o->type->state_size;
  unsigned char *before = malloc(sz ? sz : 1);
  FUZZ_CHECK(before, "out of memory");
  memcpy(before, o->state, sz);
  morsim__buf err = MORSIM__BUF_INIT;
  int taken = morsim__object_merge(o, line, len, &err);
  if (taken < 0) {
    FUZZ_CHECK(taken == -1, "merge returned %d", taken);
    FUZZ_CHECK(err.len > 0, "a refused line without a reason");
    FUZZ_CHECK(memcmp(before, o->state, sz) == 0, "a refused line changed %s", o->name);
  } else {
    FUZZ_CHECK((size_t)taken <= count_keys(line, len), "%s took %d keys", o->name, taken);
    if (taken == 0 && err.len == 0)
      FUZZ_CHECK(memcmp(before, o->state, sz) == 0, "nothing taken but %s changed", o->name);
  }
  for (int i = 0; i < o->type->nfields; i++) {
    const morsim__field *f = &o->type->fields[i];
    if (f->type == MORSIM__F_DOUBLE) {
      double d;
      memcpy(&d, (const char *)o->state + f->offset, sizeof d);
      FUZZ_CHECK(!isnan(d), "%s.%s is NaN", o->name, f->name);
    }
  }
  morsim__buf_free(&err);
  free(before);
}

/* Frames the payload; when `act` is set, acts on each read's newest line
 * the way morsim__stream_on_read and the tick do. */
static void frame(const fuzz_chunks *c, int chunked, lines *out, morsim_world *w) {
  morsim__reqparser p;
  morsim__reqparser_init(&p, c->max_line);
  out->poisoned_at = -1;
  morsim__object *motion = w ? morsim__world_find(w, "robot.motion") : NULL;
  morsim__object *wp = w ? morsim__world_find(w, "robi.wp") : NULL;
  size_t off = 0, k = 0;
  int ticks_left = 32; /* a tick costs more than a merge: bound them per input */
  do {
    size_t n = c->payload_len - off;
    if (chunked && c->nsizes) {
      size_t want = c->sizes[k++ % c->nsizes];
      if (want < n) n = want;
    }
    fuzz_feed(&p, c, c->payload + off, n);
    off += n;
    const char *line, *newest = NULL;
    size_t len, newest_len = 0;
    int r;
    while ((r = morsim__reqparser_next_line(&p, &line, &len)) == 1) {
      FUZZ_CHECK(memchr(line, '\n', len) == NULL, "a newline inside a framed line");
      FUZZ_CHECK(len <= c->max_line, "a line of %zu bytes passed a %zu limit", len, c->max_line);
      lines_push(out, line, len);
      if (len == 0) continue;
      newest = line;
      newest_len = len;
    }
    if (newest && w) {
      merge_one(motion, newest, newest_len);
      merge_one(wp, newest, newest_len);
      /* And through the world's own path: the command slot, then a tick. */
      if (ticks_left > 0) {
        ticks_left--;
        morsim__buf_clear(morsim__object_command(wp));
        morsim__buf_append(morsim__object_command(wp), newest, newest_len);
        wp->command_new = 1;
        uint64_t t = morsim_world_tick_count(w);
        FUZZ_CHECK(morsim_world_step(w, 1) == 0, "step failed: %s", morsim_world_errmsg(w));
        FUZZ_CHECK(morsim_world_tick_count(w) == t + 1, "the world did not tick");
        FUZZ_CHECK(!wp->command_new, "the command was not consumed");
      }
    }
    if (r < 0) {
      out->poisoned_at = (long)out->n;
      FUZZ_CHECK(morsim__reqparser_next_line(&p, &line, &len) == -1, "poison wore off");
      break;
    }
    morsim__reqparser_compact(&p);
  } while (off < c->payload_len);
  morsim__reqparser_free(&p);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fuzz_chunks c;
  if (fuzz_chunks_parse(data, size, MORSIM__MAX_STREAM_LINE, &c) < 0) return 0;
  lines whole = {0}, chunked = {0};
  frame(&c, 0, &whole, NULL);

  morsim_world *w = fuzz_world_new(0);
  FUZZ_CHECK(w, "no world");
  /* Odd payloads drive MotionVW in Position mode (it moves the body by
   * hand instead of setting velocities). */
  if (c.payload_len & 1)
    FUZZ_CHECK(morsim_object_set_property(w, "robot.motion", "ControlType", "\"Position\"") == 0,
               "%s", morsim_world_errmsg(w));
  FUZZ_CHECK(morsim_world_start(w) == 0, "start: %s", morsim_world_errmsg(w));
  frame(&c, 1, &chunked, w);
  FUZZ_CHECK(morsim_world_step(w, 2) == 0, "step failed: %s", morsim_world_errmsg(w));
  morsim_pose pose;
  FUZZ_CHECK(morsim_object_get_pose(w, "robot", &pose) == 0, "no pose");
  FUZZ_CHECK(isfinite(pose.x) && isfinite(pose.y) && isfinite(pose.z), "robot pose not finite: %g %g %g",
             pose.x, pose.y, pose.z);
  morsim_world_free(w);

  FUZZ_CHECK(whole.n == chunked.n, "whole input framed %zu lines, chunked %zu", whole.n, chunked.n);
  FUZZ_CHECK(whole.poisoned_at == chunked.poisoned_at, "refused at line %ld whole, %ld chunked",
             whole.poisoned_at, chunked.poisoned_at);
  for (size_t i = 0; i < whole.n; i++)
    FUZZ_CHECK(whole.len[i] == chunked.len[i] && memcmp(whole.v[i], chunked.v[i], whole.len[i]) == 0,
               "line %zu differs", i);
  lines_free(&whole);
  lines_free(&chunked);
  return 0;
}
