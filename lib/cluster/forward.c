/* Requests for another node's components, and their answers.
 *
 * Here (the node the client is connected to), a request for a remote
 * component goes as its line to the owner, remembered by (connection, id)
 * until its answer comes back; a cancel follows the request it cancels.
 * There (the owner), each client connection of another node is a
 * connection id of its own (MORSIM__CLUSTER_CONN | n), so that async
 * requests, preemption and cancel keep MORSE's per-connection rules; it is
 * forgotten once nothing of it is pending. A node that goes fails what was
 * sent to it, naming it, and its connections' requests end here. */
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "cluster/internal.h"
#include "proto/params.h"
#include "services/services.h"

/* ------------------------------------------------------ the client side */

static int fwd_add(struct morsim__cluster *c, uint64_t conn, int node, const char *id, size_t len) {
  if (c->nfwd == c->cap_fwd) {
    int cap = c->cap_fwd ? c->cap_fwd * 2 : 16;
    morsim__fwd *f = realloc(c->fwd, sizeof *f * (size_t)cap);
    if (!f) return MORSIM_ENOMEM;
    c->fwd = f;
    c->cap_fwd = cap;
  }
  char *copy = malloc(len + 1);
  if (!copy) return MORSIM_ENOMEM;
  memcpy(copy, id, len);
  copy[len] = '\0';
  c->fwd[c->nfwd++] = (morsim__fwd){conn, node, copy, len};
  return 0;
}

/* Keeps the order of the rest (answers of one connection stay in order). */
static void fwd_remove(struct morsim__cluster *c, int i) {
  free(c->fwd[i].id);
  memmove(&c->fwd[i], &c->fwd[i + 1], sizeof *c->fwd * (size_t)(c->nfwd - i - 1));
  c->nfwd--;
}

static void fail_line(morsim_world *w, morsim__buf *out, const char *id, size_t id_len, const char *fmt,
                      const char *a, const char *b) {
  morsim__buf msg = MORSIM__BUF_INIT;
  morsim__buf_printf(&msg, fmt, a, b);
  morsim__answer_text(out, id, id_len, MORSIM__STATUS_FAILED, msg.data ? msg.data : "", msg.len);
  morsim__buf_free(&msg);
  (void)w;
}

/* The request again, as a line: id component service [params]. */
static void request_line(morsim__buf *line, const morsim__request *r) {
  morsim__buf_append(line, r->id, r->id_len);
  morsim__buf_putc(line, ' ');
  morsim__buf_append(line, r->component, r->component_len);
  morsim__buf_putc(line, ' ');
  morsim__buf_append(line, r->service, r->service_len);
  if (r->params_len) {
    morsim__buf_putc(line, ' ');
    morsim__buf_append(line, r->params, r->params_len);
  }
  morsim__buf_putc(line, '\n');
}

static int is(const char *s, size_t len, const char *word) {
  return strlen(word) == len && memcmp(s, word, len) == 0;
}

/* What the cluster does with a pseudo-component's service. */
enum { LOCAL = 0, EVERYWHERE, OWNER };
static int scope(const morsim__request *r) {
  /* One scene: ending it, resetting it, freezing it and its time scale
   * are for every node; a robot's position, dynamics, visibility and a
   * component's activity are for its owner. */
  static const char *const everywhere[] = {"quit", "terminate", "reset_objects", "suspend_dynamics",
                                           "restore_dynamics"};
  static const char *const owner[] = {"activate", "deactivate", "set_object_position",
                                      "set_object_dynamics", "set_object_visibility"};
  if (is(r->component, r->component_len, "time"))
    return is(r->service, r->service_len, "set_time_scale") ? EVERYWHERE : LOCAL;
  if (!is(r->component, r->component_len, "simulation")) return LOCAL;
  for (size_t i = 0; i < sizeof everywhere / sizeof everywhere[0]; i++)
    if (is(r->service, r->service_len, everywhere[i])) return EVERYWHERE;
  for (size_t i = 0; i < sizeof owner / sizeof owner[0]; i++)
    if (is(r->service, r->service_len, owner[i])) return OWNER;
  return LOCAL;
}

/* The object a request's first parameter names, or NULL. */
static morsim__object *named(morsim_world *w, const morsim__request *r) {
  morsim__params p;
  morsim__buf err = MORSIM__BUF_INIT;
  morsim__object *o = NULL;
  if (morsim__params_parse(&p, r->params, r->params_len, &err) == MORSIM__PARAMS_OK && p.root) {
    const cJSON *first = cJSON_GetArrayItem(p.root, 0);
    if (cJSON_IsString(first)) o = morsim__world_find(w, first->valuestring);
  }
  morsim__params_free(&p);
  morsim__buf_free(&err);
  return o;
}

static int forward_to(morsim_world *w, uint64_t conn, const morsim__request *r, morsim__object *obj,
                      morsim__buf *out);

int morsim__forward_hook(morsim_world *w, uint64_t conn, const morsim__request *r, morsim__object *obj,
                         morsim__buf *out) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!c || c->in_broadcast) return 0;
  if (!obj && r->kind == MORSIM__REQ_CALL) {
    switch (scope(r)) {
      case EVERYWHERE: {
        /* Every other node runs it too (its answer stays there); this one
         * runs and answers it as usual. */
        morsim__buf line = MORSIM__BUF_INIT;
        request_line(&line, r);
        for (int i = 0; i < w->cluster.nnodes && !line.oom; i++)
          if (i != w->cluster.self && c->peers[i].state == MORSIM__PEER_ALIVE)
            morsim__cluster_send(w, i, MORSIM__MSG_BROADCAST, 0, NULL, line.data, line.len);
        morsim__buf_free(&line);
        return 0;
      }
      case OWNER: {
        morsim__object *o = named(w, r);
        if (!o || !morsim__object_remote(w, o)) return 0;
        return forward_to(w, conn, r, o, out);
      }
      default:
        return 0;
    }
  }
  if (!obj) { /* a cancel: it goes wherever that request went */
    int sent = 0;
    for (int i = 0; i < c->nfwd; i++) {
      const morsim__fwd *f = &c->fwd[i];
      if (f->conn != conn || f->id_len != r->id_len || memcmp(f->id, r->id, r->id_len) != 0) continue;
      morsim__buf line = MORSIM__BUF_INIT;
      morsim__buf_append(&line, r->id, r->id_len);
      morsim__buf_puts(&line, " cancel\n");
      if (!line.oom) morsim__cluster_send(w, f->node, MORSIM__MSG_REQUEST, conn, NULL, line.data, line.len);
      morsim__buf_free(&line);
      sent = 1;
      break; /* one message: the owner cancels every match */
    }
    return sent;
  }
  return forward_to(w, conn, r, obj, out);
}

static int forward_to(morsim_world *w, uint64_t conn, const morsim__request *r, morsim__object *obj,
                      morsim__buf *out) {
  struct morsim__cluster *c = w->cluster_rt;
  int node = w->cluster.owner[obj->index];
  const char *owner = w->cluster.nodes[node];
  if (conn == 0) {
    fail_line(w, out, r->id, r->id_len, "%s runs on node %s: an in-process request cannot be forwarded",
              obj->name, owner);
    return 1;
  }
  if (conn & MORSIM__CLUSTER_CONN) { /* never relayed: the nodes disagree about who owns it */
    fail_line(w, out, r->id, r->id_len, "%s belongs to node %s here: the nodes' scenes disagree on its owner",
              obj->name, owner);
    return 1;
  }
  if (c->peers[node].state != MORSIM__PEER_ALIVE) {
    fail_line(w, out, r->id, r->id_len,
              c->peers[node].state == MORSIM__PEER_GONE ? "%s belongs to node %s, which is gone"
                                                        : "%s belongs to node %s, which has not joined yet",
              obj->name, owner);
    return 1;
  }
  morsim__buf line = MORSIM__BUF_INIT;
  request_line(&line, r);
  if (line.oom || fwd_add(c, conn, node, r->id, r->id_len) < 0) {
    morsim__buf_free(&line);
    fail_line(w, out, r->id, r->id_len, "%s%s: out of memory", "", "cluster");
    return 1;
  }
  if (morsim__cluster_send(w, node, MORSIM__MSG_REQUEST, conn, NULL, line.data, line.len) < 0) {
    fwd_remove(c, c->nfwd - 1);
    fail_line(w, out, r->id, r->id_len, "%s: the request could not be sent to node %s", obj->name, owner);
  }
  morsim__buf_free(&line);
  return 1;
}

/* An answer from node `from` for our connection `conn`: delivered only
 * for a request still pending there (one answer per request: not one that
 * already failed because the node went, nor a stray or forged one for a
 * connection that sent it nothing). */
static void answer_in(morsim_world *w, int from, uint64_t conn, const char *text, size_t len) {
  struct morsim__cluster *c = w->cluster_rt;
  for (int i = 0; i < c->nfwd; i++) {
    const morsim__fwd *f = &c->fwd[i];
    if (f->conn == conn && f->node == from && len > f->id_len && text[f->id_len] == ' ' &&
        memcmp(text, f->id, f->id_len) == 0) {
      fwd_remove(c, i);
      if (w->io.reply) w->io.reply(w->io.ctx, conn, text, len);
      return;
    }
  }
}

void morsim__cluster_conn_closed(morsim_world *w, uint64_t conn) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!c) return;
  uint64_t told = 0; /* a bit per node already told */
  for (int i = 0; i < c->nfwd;) {
    morsim__fwd *f = &c->fwd[i];
    if (f->conn != conn) {
      i++;
      continue;
    }
    if (!(told & (1ull << f->node)) && c->peers[f->node].state == MORSIM__PEER_ALIVE)
      morsim__cluster_send(w, f->node, MORSIM__MSG_CLOSED, conn, NULL, "", 0);
    told |= 1ull << f->node;
    fwd_remove(c, i);
  }
}

/* ------------------------------------------------------- the owner side */

static morsim__rconn *rconn_find(struct morsim__cluster *c, int node, uint64_t conn) {
  for (int i = 0; i < c->nrconns; i++)
    if (c->rconns[i].node == node && c->rconns[i].conn == conn) return &c->rconns[i];
  return NULL;
}

static morsim__rconn *rconn_by_local(struct morsim__cluster *c, uint64_t local) {
  for (int i = 0; i < c->nrconns; i++)
    if (c->rconns[i].local == local) return &c->rconns[i];
  return NULL;
}

static morsim__rconn *rconn_get(struct morsim__cluster *c, int node, uint64_t conn) {
  morsim__rconn *rc = rconn_find(c, node, conn);
  if (rc) return rc;
  if (c->nrconns == c->cap_rconns) {
    int cap = c->cap_rconns ? c->cap_rconns * 2 : 16;
    morsim__rconn *a = realloc(c->rconns, sizeof *a * (size_t)cap);
    if (!a) return NULL;
    c->rconns = a;
    c->cap_rconns = cap;
  }
  rc = &c->rconns[c->nrconns++];
  *rc = (morsim__rconn){node, conn, MORSIM__CLUSTER_CONN | ++c->next_rconn};
  return rc;
}

/* Forgets a remote connection with nothing pending here. */
static void rconn_settle(morsim_world *w, morsim__rconn *rc) {
  struct morsim__cluster *c = w->cluster_rt;
  if (morsim__services_pending(w, rc->local) > 0) return;
  *rc = c->rconns[--c->nrconns];
}

static void request_in(morsim_world *w, int from, uint64_t conn, const char *text, size_t len) {
  struct morsim__cluster *c = w->cluster_rt;
  morsim__rconn *rc = rconn_get(c, from, conn);
  morsim__buf out = MORSIM__BUF_INIT;
  if (!rc) {
    morsim__log(w, MORSIM_LOG_WARNING, "cluster: out of memory for a request from node %s",
                w->cluster.nodes[from]);
    return;
  }
  uint64_t local = rc->local;
  morsim__reqparser p;
  morsim__reqparser_init(&p, MORSIM__REQ_MAX_LINE);
  morsim__request req;
  if (morsim__reqparser_feed(&p, text, len) == 0 && morsim__reqparser_next(&p, &req) == 1)
    morsim__dispatch(w, local, &req, &out);
  morsim__reqparser_free(&p);
  if (out.len && !out.oom)
    morsim__cluster_send(w, from, MORSIM__MSG_ANSWER, conn, NULL, out.data, out.len);
  morsim__buf_free(&out);
  rc = rconn_by_local(c, local); /* the table may have moved */
  if (rc) {
    rconn_settle(w, rc);
  } else if (morsim__services_pending(w, local) > 0) {
    /* An answer during the dispatch (the request it preempted: finished
     * before this one is pending) forgot the connection: keep it, or this
     * request's answer and cancel would find nobody. */
    rc = rconn_get(c, from, conn);
    if (rc) rc->local = local;
  }
}

void morsim__cluster_answer(morsim_world *w, uint64_t local, const char *line, size_t len) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!c) return;
  morsim__rconn *rc = rconn_by_local(c, local);
  if (!rc) return; /* its node is gone: nobody to answer */
  if (c->peers[rc->node].state == MORSIM__PEER_ALIVE)
    morsim__cluster_send(w, rc->node, MORSIM__MSG_ANSWER, rc->conn, NULL, line, len);
  rconn_settle(w, rc);
}

static void closed_in(morsim_world *w, int from, uint64_t conn) {
  struct morsim__cluster *c = w->cluster_rt;
  morsim__rconn *rc = rconn_find(c, from, conn);
  if (!rc) return;
  uint64_t local = rc->local;
  *rc = c->rconns[--c->nrconns];
  morsim__services_conn_closed(w, local);
}

/* A service another node's client asked of the whole cluster: run here
 * as an in-process request (its answer is that node's to give). */
static void broadcast_in(morsim_world *w, const char *text, size_t len) {
  struct morsim__cluster *c = w->cluster_rt;
  morsim__reqparser p;
  morsim__reqparser_init(&p, MORSIM__REQ_MAX_LINE);
  morsim__request req;
  morsim__buf out = MORSIM__BUF_INIT;
  if (morsim__reqparser_feed(&p, text, len) == 0 && morsim__reqparser_next(&p, &req) == 1 &&
      req.kind == MORSIM__REQ_CALL) {
    c->in_broadcast = 1;
    morsim__dispatch(w, 0, &req, &out);
    c->in_broadcast = 0;
  }
  morsim__reqparser_free(&p);
  morsim__buf_free(&out);
}

void morsim__forward_receive(morsim_world *w, int from, const morsim_dds_Message *m) {
  const char *text = (const char *)m->text._buffer;
  size_t len = m->text._length;
  switch (m->kind) {
    case MORSIM__MSG_BROADCAST:
      broadcast_in(w, text, len);
      break;
    case MORSIM__MSG_REQUEST:
      request_in(w, from, m->conn, text, len);
      break;
    case MORSIM__MSG_ANSWER:
      answer_in(w, from, m->conn, text, len);
      break;
    case MORSIM__MSG_CLOSED:
      closed_in(w, from, m->conn);
      break;
  }
}

void morsim__forward_node_gone(morsim_world *w, int node) {
  struct morsim__cluster *c = w->cluster_rt;
  /* What we sent there fails, naming the node. */
  for (int i = 0; i < c->nfwd;) {
    morsim__fwd f = c->fwd[i];
    if (f.node != node) {
      i++;
      continue;
    }
    morsim__buf line = MORSIM__BUF_INIT;
    fail_line(w, &line, f.id, f.id_len, "node %s is gone%s: the request's outcome is unknown",
              w->cluster.nodes[node], "");
    c->fwd[i].id = NULL; /* fwd_remove frees it: keep f.id alive for the line */
    fwd_remove(c, i);
    if (!line.oom && w->io.reply) w->io.reply(w->io.ctx, f.conn, line.data, line.len);
    morsim__buf_free(&line);
    free(f.id);
  }
  /* Its clients' requests here end as if they had disconnected. */
  for (int i = 0; i < c->nrconns;) {
    if (c->rconns[i].node != node) {
      i++;
      continue;
    }
    uint64_t local = c->rconns[i].local;
    c->rconns[i] = c->rconns[--c->nrconns];
    morsim__services_conn_closed(w, local);
  }
}

void morsim__forward_free(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  for (int i = 0; i < c->nfwd; i++) free(c->fwd[i].id);
  free(c->fwd);
  free(c->rconns);
  c->fwd = NULL;
  c->rconns = NULL;
  c->nfwd = c->nrconns = 0;
}
