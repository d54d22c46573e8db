/* Recording a run to MCAP: the per-message half (world/record.h). The file
 * is opened, and its channels made, by api/record_api.c at start. */
#include "world/record.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "world/world.h"

static uint64_t wall_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (uint64_t)ts.tv_sec * 1000000000ull + (uint64_t)ts.tv_nsec;
}

static uint64_t mono_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (uint64_t)ts.tv_sec * 1000000000ull + (uint64_t)ts.tv_nsec;
}

uint64_t morsim__record_log_time(const morsim_world *w) {
  /* ticks * 1e9 / rate without the double's rounding for whole rates. */
  double ns = (double)w->ticks * (1e9 / w->tick_rate);
  return (uint64_t)(ns + 0.5);
}

static void write_msg(morsim_world *w, uint16_t channel, const char *data, size_t len) {
  morsim__record *r = w->record;
  if (channel == MORSIM__MCAP_NO_CHANNEL) return;
  if (morsim__mcap_write(r->mcap, channel, (uint32_t)w->ticks, morsim__record_log_time(w), wall_ns(),
                         data, len) != 0 &&
      !r->failed) {
    r->failed = 1;
    r->in_log = 1; /* this line is not itself recorded */
    morsim__log(w, MORSIM_LOG_ERROR, "recording %s: %s; later messages may be missing", r->path,
                morsim__mcap_error(r->mcap));
    r->in_log = 0;
  }
}

int morsim__record_keep_scene(morsim_world *w, const char *json, size_t len) {
  if (!w->record) {
    w->record = calloc(1, sizeof *w->record);
    if (!w->record) return MORSIM_ENOMEM;
  }
  morsim__record *r = w->record;
  char **scenes = realloc(r->scenes, sizeof *scenes * (size_t)(r->nscenes + 1));
  if (!scenes) return MORSIM_ENOMEM;
  r->scenes = scenes;
  size_t *lens = realloc(r->scene_lens, sizeof *lens * (size_t)(r->nscenes + 1));
  if (!lens) return MORSIM_ENOMEM;
  r->scene_lens = lens;
  char *copy = malloc(len + 1);
  if (!copy) return MORSIM_ENOMEM;
  memcpy(copy, json, len);
  copy[len] = '\0';
  r->scenes[r->nscenes] = copy;
  r->scene_lens[r->nscenes] = len;
  r->nscenes++;
  return 0;
}

void morsim__record_stream(morsim_world *w, const morsim__object *o, const char *line, size_t len) {
  morsim__record *r = w->record;
  if (o->index < 0 || o->index >= r->nchannel) return;
  write_msg(w, r->channel[o->index], line, len);
}

void morsim__record_fleet(morsim_world *w, const struct morsim__fleet *f, int in, const char *line,
                          size_t len) {
  morsim__record *r = w->record;
  for (int i = 0; i < w->nfleets && 2 * i + 1 < r->nfleet_channel; i++)
    if (w->fleets[i] == f) write_msg(w, r->fleet_channel[2 * i + (in ? 1 : 0)], line, len);
}

/* Appends `s` as a JSON string. */
static void put_json_string(morsim__buf *b, const char *s, size_t len) {
  static const char hex[] = "0123456789abcdef";
  morsim__buf_putc(b, '"');
  for (size_t i = 0; i < len; i++) {
    unsigned char c = (unsigned char)s[i];
    if (c == '"' || c == '\\') {
      morsim__buf_putc(b, '\\');
      morsim__buf_putc(b, (char)c);
    } else if (c == '\n') {
      morsim__buf_append(b, "\\n", 2);
    } else if (c == '\r') {
      morsim__buf_append(b, "\\r", 2);
    } else if (c == '\t') {
      morsim__buf_append(b, "\\t", 2);
    } else if (c < 0x20) {
      char e[6] = {'\\', 'u', '0', '0', hex[c >> 4], hex[c & 15]};
      morsim__buf_append(b, e, 6);
    } else {
      morsim__buf_putc(b, (char)c);
    }
  }
  morsim__buf_putc(b, '"');
}

void morsim__record_service(morsim_world *w, int answer, uint64_t conn, const char *line,
                            size_t len) {
  morsim__record *r = w->record;
  morsim__buf *b = &r->tmp;
  morsim__buf_clear(b);
  morsim__buf_printf(b, "{\"conn\": %llu, \"line\": ", (unsigned long long)conn);
  put_json_string(b, line, len);
  morsim__buf_putc(b, '}');
  if (!b->oom) write_msg(w, answer ? r->answer_channel : r->request_channel, b->data, b->len);
}

void morsim__record_answers(morsim_world *w, uint64_t conn, const char *data, size_t len) {
  while (len) {
    const char *nl = memchr(data, '\n', len);
    size_t n = nl ? (size_t)(nl - data) : len;
    morsim__record_service(w, 1, conn, data, n);
    if (!nl) break;
    len -= n + 1;
    data = nl + 1;
  }
}

void morsim__record_log(morsim_world *w, int level, const char *msg) {
  morsim__record *r = w->record;
  if (r->in_log) return;
  r->in_log = 1;
  /* foxglove.Log: levels 1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR. */
  int fl = level <= MORSIM_LOG_ERROR ? 4 : level == MORSIM_LOG_WARNING ? 3 : level == MORSIM_LOG_INFO ? 2 : 1;
  uint64_t t = morsim__record_log_time(w);
  morsim__buf *b = &r->tmp;
  morsim__buf_clear(b);
  morsim__buf_printf(b, "{\"timestamp\": {\"sec\": %llu, \"nsec\": %u}, \"level\": %d, \"message\": ",
                     (unsigned long long)(t / 1000000000ull), (unsigned)(t % 1000000000ull), fl);
  put_json_string(b, msg, strlen(msg));
  morsim__buf_printf(b, ", \"name\": \"morsim\", \"file\": \"\", \"line\": 0}");
  if (!b->oom) write_msg(w, r->log_channel, b->data, b->len);
  r->in_log = 0;
}

void morsim__record_after_tick(morsim_world *w) {
  morsim__record *r = w->record;
  uint64_t now = mono_ns();
  if (now - r->last_flush_ns >= MORSIM__RECORD_FLUSH_NS) {
    r->last_flush_ns = now;
    morsim__mcap_close_chunk(r->mcap);
  }
}

void morsim__record_forget_scenes(morsim_world *w) {
  morsim__record *r = w->record;
  if (!r) return;
  for (int i = 0; i < r->nscenes; i++) free(r->scenes[i]);
  free(r->scenes);
  free(r->scene_lens);
  r->scenes = NULL;
  r->scene_lens = NULL;
  r->nscenes = 0;
}

void morsim__record_free(morsim_world *w) {
  morsim__record *r = w->record;
  if (!r) return;
  if (r->mcap && morsim__mcap_close(r->mcap) != 0)
    morsim__log(w, MORSIM_LOG_ERROR, "recording %s: the file could not be completed", r->path);
  r->mcap = NULL;
  for (int i = 0; i < r->nscenes; i++) free(r->scenes[i]);
  free(r->scenes);
  free(r->scene_lens);
  free(r->channel);
  free(r->fleet_channel);
  free(r->path);
  morsim__buf_free(&r->tmp);
  free(r);
  w->record = NULL;
}
