/* The host's progress callback (morsim_world_set_progress_callback): a
 * wall-clock timer on the world's loop, unreferenced so that it never keeps
 * a loop alive, reading what the world and its recorder already count. */
#include "net/net.h"
#include "world/record.h"

static void progress_closed(uv_handle_t *h) {
  morsim__net *n = h->data;
  n->open_handles--;
}

static void on_progress(uv_timer_t *t) {
  morsim__net *n = t->data;
  morsim_world *w = n->w;
  if (!w->progress_fn || n->shutting_down) return;
  uint64_t recorded = MORSIM__RECORDING(w) ? morsim__mcap_messages(w->record->mcap) : 0;
  w->progress_fn(w->progress_ud, morsim__world_time(w), w->ticks, w->stats.real_time_factor,
                 recorded);
}

void morsim__progress_start(morsim__net *n) {
  morsim_world *w = n->w;
  if (!w->progress_fn || n->progress_on) return;
  uint64_t ms = (uint64_t)(w->progress_interval * 1000.0 + 0.5);
  if (ms < 10) ms = 10; /* never a zero timeout (libuv 1.44 re-runs those in the same pass) */
  uv_timer_init(n->loop, &n->progress);
  n->progress.data = n;
  uv_unref((uv_handle_t *)&n->progress);
  uv_timer_start(&n->progress, on_progress, ms, ms);
  n->progress_on = 1;
  n->open_handles++;
}

void morsim__progress_close(morsim__net *n) {
  if (!n->progress_on) return;
  n->progress_on = 0;
  uv_close((uv_handle_t *)&n->progress, progress_closed);
}
