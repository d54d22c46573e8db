/* The public run calls: run on the world's own loop, attach to a host's,
 * poll for hand-stepped worlds, stop. They start the world when needed and
 * hand the loop work to net/. */
#include "api/api_internal.h"
#include "morsim/morsim.h"
#include "morsim/uv.h"
#include "net/net.h"
#include "world/world.h"

static morsim__net *net_of(morsim_world *w) { return w ? w->net : NULL; }

int morsim_world_run(morsim_world *w) {
  CHECK_WORLD(w);
  if (!w->started) {
    int rc = morsim_world_start(w);
    if (rc) return rc;
  }
  morsim__net *n = net_of(w);
  if (n->attached) return morsim__world_fail(w, MORSIM_ESTATE, "the world is attached to a host loop");
  if (n->running) return morsim__world_fail(w, MORSIM_ESTATE, "the world is already running");
  morsim__net_run(n);
  morsim__buf_clear(&w->errmsg); /* what services failed at while running is not this call's failure */
  return 0;
}

int morsim_world_attach(morsim_world *w, uv_loop_t *loop) {
  CHECK_WORLD(w);
  if (!loop) return morsim__world_fail(w, MORSIM_EINVAL, "attach: the host loop is NULL");
  if (w->started) return morsim__world_fail(w, MORSIM_ESTATE, "attach before the world starts");
  w->attach_loop = loop;
  int rc = morsim_world_start(w);
  w->attach_loop = NULL;
  if (rc) return rc;
  morsim__net_drive(net_of(w));
  return 0;
}

int morsim_world_detach(morsim_world *w) {
  CHECK_WORLD(w);
  morsim__net *n = net_of(w);
  if (!n || !n->attached)
    return morsim__world_fail(w, MORSIM_ESTATE, "detach: the world is not attached to a host loop");
  morsim__net_close(n);
  return 0;
}

int morsim_world_poll(morsim_world *w) {
  CHECK_WORLD(w);
  morsim__net *n = net_of(w);
  if (!n) return morsim__world_fail(w, MORSIM_ESTATE, "start the world first");
  if (n->attached || n->running)
    return morsim__world_fail(w, MORSIM_ESTATE, "the loop is driven elsewhere");
  morsim__net_poll(n);
  morsim__buf_clear(&w->errmsg); /* what services failed at meanwhile is not this call's failure */
  return 0;
}

int morsim_world_stop(morsim_world *w) {
  CHECK_WORLD(w);
  morsim__net *n = net_of(w);
  if (!n) return morsim__world_fail(w, MORSIM_EINVAL, "stop: the world has not started");
  morsim__net_stop(n);
  return 0;
}

int morsim_world_stop_async(morsim_world *w) {
  /* Any thread: never touches the error message. */
  morsim__net *n = net_of(w);
  if (!n) return MORSIM_EINVAL;
  return morsim__net_stop_async(n);
}
