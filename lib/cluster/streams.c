/* Streams across nodes.
 *
 * Every node binds a stream port for every streamed component of the scene
 * (net/), so `get_stream_port` answers the same way everywhere. For another
 * node's sensor, this node tells the owner while some client here reads
 * the stream (MSG_WANT), and the owner then publishes that sensor's lines
 * as StreamLine samples, which are written to the readers here. For another
 * node's actuator, the command lines clients write here go to the owner
 * (MSG_COMMAND), where they are the actuator's input as if written there:
 * latest wins. */
#include <stdlib.h>
#include <string.h>

#include "cluster/internal.h"

int morsim__streams_init(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  size_t n = w->nobjects ? (size_t)w->nobjects : 1;
  c->readers = calloc(n, sizeof *c->readers);
  c->told = calloc(n, 1);
  c->own_robots = malloc(n * sizeof *c->own_robots);
  c->remote_streams = malloc(n * sizeof *c->remote_streams);
  if (!c->readers || !c->told || !c->own_robots || !c->remote_streams) return MORSIM_ENOMEM;
  c->nown_robots = c->nremote_streams = 0;
  for (int i = 0; i < w->nobjects; i++) {
    const morsim__object *o = w->objects[i];
    int remote = morsim__object_remote(w, o);
    if (o->type->kind == MORSIM_KIND_ROBOT && o->body && !remote) c->own_robots[c->nown_robots++] = i;
    if (o->stream && remote) c->remote_streams[c->nremote_streams++] = i;
  }
  return 0;
}

void morsim__streams_free(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  free(c->readers);
  free(c->told);
  free(c->own_robots);
  free(c->remote_streams);
  c->readers = NULL;
  c->told = NULL;
  c->own_robots = c->remote_streams = NULL;
}

int morsim__cluster_stream_wanted(morsim_world *w, const morsim__object *o) {
  struct morsim__cluster *c = w->cluster_rt;
  return c && c->readers && c->readers[o->index] != 0;
}

void morsim__cluster_stream_publish(morsim_world *w, const morsim__object *o, const char *line,
                                    size_t len) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!morsim__cluster_stream_wanted(w, o)) return;
  morsim_dds_StreamLine s = {0};
  s.component = o->name;
  s.tick = w->ticks;
  s.line._buffer = (uint8_t *)line;
  s.line._length = s.line._maximum = (uint32_t)len;
  s.line._release = false;
  dds_write(c->w_line, &s); /* best effort: a lost line is a line a slow reader misses */
}

/* A line of another node's sensor: for the readers here. */
void morsim__streams_line(morsim_world *w, const morsim_dds_StreamLine *l) {
  morsim__object *o = morsim__world_find(w, l->component);
  if (!o || !o->stream || !morsim__object_remote(w, o) || !w->io.publish) return;
  if (!l->line._length || l->line._buffer[l->line._length - 1] != '\n') return; /* not a whole line */
  w->io.publish(w->io.ctx, o, (const char *)l->line._buffer, l->line._length);
}

void morsim__streams_receive(morsim_world *w, int from, const morsim_dds_Message *m) {
  struct morsim__cluster *c = w->cluster_rt;
  morsim__object *o = morsim__world_find(w, m->name);
  if (!o && morsim__cfleets_receive(w, from, m)) return; /* a fleet's stream (fleet.c) */
  /* Only for what this node owns and streams. */
  if (!o || !o->stream || morsim__object_remote(w, o)) return;
  if (m->kind == MORSIM__MSG_WANT) {
    if (m->conn) c->readers[o->index] |= 1ull << from;
    else c->readers[o->index] &= ~(1ull << from);
  } else if (m->kind == MORSIM__MSG_COMMAND && o->type->kind == MORSIM_KIND_ACTUATOR) {
    morsim__buf *cmd = morsim__object_command(o);
    if (!cmd) return; /* out of memory */
    morsim__buf_clear(cmd);
    morsim__buf_append(cmd, (const char *)m->text._buffer, m->text._length);
    o->command_new = 1; /* merged on its next tick, as a line from its own stream */
  }
}

void morsim__streams_after_tick(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  for (int k = 0; k < c->nremote_streams; k++) {
    int i = c->remote_streams[k];
    morsim__object *o = w->objects[i];
    int owner = w->cluster.owner[i];
    if (c->peers[owner].state != MORSIM__PEER_ALIVE) continue;
    if (o->type->kind == MORSIM_KIND_ACTUATOR) {
      if (!o->command_new) continue;
      o->command_new = 0;
      morsim__cluster_send(w, owner, MORSIM__MSG_COMMAND, 0, o->name, o->command->data, o->command->len);
    } else {
      int want = w->io.stream_wanted && w->io.stream_wanted(w->io.ctx, o);
      if (want == c->told[i]) continue;
      if (morsim__cluster_send(w, owner, MORSIM__MSG_WANT, (uint64_t)want, o->name, "", 0) == 0)
        c->told[i] = (unsigned char)want;
    }
  }
}

void morsim__streams_node_gone(morsim_world *w, int node) {
  struct morsim__cluster *c = w->cluster_rt;
  for (int i = 0; i < w->nobjects; i++) {
    c->readers[i] &= ~(1ull << node);
    if (w->cluster.owner[i] == node) c->told[i] = 0; /* said again when it comes back */
  }
}
