/* The cluster's participant, topics and peers; liveliness; cluster time. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cluster/internal.h"

#define WAITING_SAY_EVERY 2.0 /* s between "waiting for node" lines */
#define BATCH 64              /* samples taken per dds_take */

double morsim__cluster_clock(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

int morsim__cluster_node_index(const morsim_world *w, const char *name) {
  for (int i = 0; i < w->cluster.nnodes; i++)
    if (strcmp(w->cluster.nodes[i], name) == 0) return i;
  return -1;
}

const char *morsim__cluster_owner_name(const morsim_world *w, const morsim__object *o) {
  if (!w->cluster.owner) return "";
  return w->cluster.nodes[w->cluster.owner[o->index]];
}

/* --------------------------------------------------------------- setup */

/* The Cyclone configuration: the environment's CYCLONEDDS_URI (files and
 * XML, as Cyclone reads them), then the interfaces asked for, which win. */
static char *domain_config(const morsim_world *w) {
  morsim__buf b = MORSIM__BUF_INIT;
  const char *env = getenv("CYCLONEDDS_URI");
  if (env && *env) morsim__buf_puts(&b, env);
  const char *list = w->cluster.interfaces;
  if (list && *list) {
    if (b.len) morsim__buf_putc(&b, ',');
    morsim__buf_puts(&b, "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>");
    for (const char *p = list; *p;) {
      size_t n = strcspn(p, ",");
      /* An address has a dot or a colon; anything else names an interface.
       * The setter allowed no byte that XML would need escaped. */
      int address = memchr(p, '.', n) || memchr(p, ':', n);
      morsim__buf_printf(&b, "<NetworkInterface %s=\"%.*s\"/>", address ? "address" : "name", (int)n, p);
      p += n;
      if (*p == ',') p++;
    }
    morsim__buf_puts(&b, "</Interfaces></General></Domain></CycloneDDS>");
  }
  if (b.oom) {
    morsim__buf_free(&b);
    return NULL;
  }
  if (!b.len) return NULL;
  return b.data; /* the buffer's NUL-terminated data, ours to free */
}

static void on_data(dds_entity_t reader, void *arg) {
  (void)reader;
  struct morsim__cluster *c = arg;
  c->wake(c->wake_ctx); /* DDS's thread: only the thread-safe wake */
}

static dds_qos_t *qos_reliable(int depth) {
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_ignorelocal(q, DDS_IGNORELOCAL_PARTICIPANT);
  return q;
}

static int dds_fail(morsim_world *w, const char *what, dds_return_t rc) {
  return morsim__world_fail(w, MORSIM_EPORT, "cluster: cannot %s: %s", what, dds_strretcode(rc));
}

int morsim__cluster_start(morsim_world *w, void (*wake)(void *), void *ctx) {
  if (!w->cluster.node[0] || w->cluster_rt) return 0;
  struct morsim__cluster *c = calloc(1, sizeof *c);
  if (!c) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  c->w = w;
  c->wake = wake;
  c->wake_ctx = ctx;
  c->participant = c->t_state = c->t_msg = c->t_line = c->t_fleet = 0;
  w->cluster_rt = c;
  c->scene = morsim__cluster_scene_hash(w);
  w->cluster_status = calloc(1, sizeof *w->cluster_status);
  if (!w->cluster_status) {
    morsim__cluster_stop(w);
    return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  }

  char *config = domain_config(w);
  dds_entity_t domain = dds_create_domain((dds_domainid_t)w->cluster.domain, config);
  free(config);
  /* PRECONDITION_NOT_MET: the domain exists in this process already (a
   * second world, a test): the participant shares it. */
  if (domain < 0 && domain != DDS_RETCODE_PRECONDITION_NOT_MET) {
    morsim__cluster_stop(w);
    return dds_fail(w, "create the DDS domain (check CYCLONEDDS_URI and the interfaces)", domain);
  }
  c->participant = dds_create_participant((dds_domainid_t)w->cluster.domain, NULL, NULL);
  if (c->participant < 0) {
    dds_return_t rc = c->participant;
    c->participant = 0;
    morsim__cluster_stop(w);
    return dds_fail(w, "create the DDS participant", rc);
  }
  c->t_state = dds_create_topic(c->participant, &morsim_dds_NodeState_desc, "morsim_state", NULL, NULL);
  c->t_msg = dds_create_topic(c->participant, &morsim_dds_Message_desc, "morsim_message", NULL, NULL);
  c->t_line = dds_create_topic(c->participant, &morsim_dds_StreamLine_desc, "morsim_stream", NULL, NULL);
  /* Fleets' records (fleet.c): only in a scene with fleets. */
  if (w->nfleets)
    c->t_fleet = dds_create_topic(c->participant, &morsim_dds_FleetRecords_desc, "morsim_fleet", NULL, NULL);
  if (c->t_state < 0 || c->t_msg < 0 || c->t_line < 0 || c->t_fleet < 0) {
    dds_return_t rc = c->t_state < 0 ? c->t_state : c->t_msg < 0 ? c->t_msg : c->t_line < 0 ? c->t_line : c->t_fleet;
    morsim__cluster_stop(w);
    return dds_fail(w, "create the cluster's topics", rc);
  }

  dds_listener_t *l = dds_create_listener(c);
  dds_lset_data_available(l, on_data);

  /* NodeState: reliable, the last few ticks. Liveliness AUTOMATIC: Cyclone's
   * own threads assert it for as long as the process runs and reaches the
   * network, so that a node whose ticks are slow (a big scene on a busy
   * machine) is not taken for gone; a killed node, a lost link or a
   * partition is gone after a lease. (A node whose loop hangs is not gone:
   * lockstep waits for it, as it must.) */
  /* A reader may be up to the skew behind: the history keeps that many
   * states and some, so that no robot's move (sent once) is overwritten
   * before it is read. */
  int depth = 8 + (w->cluster.time_mode == MORSIM_CLUSTER_FREE ? w->cluster.skew : 0);
  if (depth > 1024) depth = 1024; /* beyond that, the 60-tick keyframes make ghosts whole */
  dds_qos_t *q = qos_reliable(depth);
  dds_duration_t lease = (dds_duration_t)(w->cluster.lease * 1e9);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, lease);
  c->w_state = dds_create_writer(c->participant, c->t_state, q, NULL);
  c->r_state = dds_create_reader(c->participant, c->t_state, q, l);
  dds_delete_qos(q);
  /* Messages: reliable; a deep history per receiving node. */
  q = qos_reliable(4096);
  c->w_msg = dds_create_writer(c->participant, c->t_msg, q, NULL);
  c->r_msg = dds_create_reader(c->participant, c->t_msg, q, l);
  dds_delete_qos(q);
  /* Stream lines: best effort, latest wins (as on a stream). */
  q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_ignorelocal(q, DDS_IGNORELOCAL_PARTICIPANT);
  c->w_line = dds_create_writer(c->participant, c->t_line, q, NULL);
  c->r_line = dds_create_reader(c->participant, c->t_line, q, l);
  dds_delete_qos(q);
  /* Fleet records: reliable (a lockstep tick waits for them), the last few
   * per node and fleet; a node is at most a tick ahead in lockstep. */
  if (c->t_fleet) {
    q = qos_reliable(4);
    c->w_fleet = dds_create_writer(c->participant, c->t_fleet, q, NULL);
    c->r_fleet = dds_create_reader(c->participant, c->t_fleet, q, l);
    dds_delete_qos(q);
  }
  dds_delete_listener(l);
  dds_entity_t ents[] = {c->w_state, c->r_state, c->w_msg, c->r_msg, c->w_line, c->r_line, c->w_fleet, c->r_fleet};
  for (size_t i = 0; i < sizeof ents / sizeof ents[0]; i++) {
    if (ents[i] < 0) {
      dds_return_t rc = ents[i];
      morsim__cluster_stop(w);
      return dds_fail(w, "create the cluster's readers and writers", rc);
    }
  }
  int rc = morsim__streams_init(w);
  if (rc == 0) rc = morsim__cfleets_init(w);
  if (rc < 0) {
    morsim__cluster_stop(w);
    return morsim__world_fail(w, rc, "out of memory");
  }
  w->forward = morsim__forward_hook;
  morsim__log(w, MORSIM_LOG_INFO, "cluster: node %s of %d on DDS domain %d, %s time%s", w->cluster.node,
              w->cluster.nnodes, w->cluster.domain,
              w->cluster.time_mode == MORSIM_CLUSTER_FREE ? "free" : "lockstep",
              w->cluster.time_mode == MORSIM_CLUSTER_FREE ? "" : "");
  /* Say at once that this node is here (tick 0, or where it stands). */
  c->last_publish = 0;
  morsim__cluster_poll(w);
  return 0;
}

void morsim__cluster_stop(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!c) return;
  /* Deleting the participant deletes its writers: the others see this
   * node's instance unregistered at once, not a lease later. */
  if (c->participant > 0) dds_delete(c->participant);
  morsim__forward_free(w);
  morsim__streams_free(w);
  morsim__cfleets_free(w);
  morsim__buf_free(&c->pack);
  free(c->sent);
  free(c);
  free(w->cluster_status);
  w->cluster_status = NULL;
  w->cluster_rt = NULL;
  w->forward = NULL;
}

/* ---------------------------------------------------------- messages */

int morsim__cluster_send(morsim_world *w, int to, uint32_t kind, uint64_t conn, const char *name,
                         const char *text, size_t len) {
  struct morsim__cluster *c = w->cluster_rt;
  morsim_dds_Message m = {0};
  m.to = w->cluster.nodes[to];
  m.from = w->cluster.node;
  m.kind = kind;
  m.conn = conn;
  m.name = (char *)(name ? name : "");
  m.text._buffer = (uint8_t *)text;
  m.text._length = m.text._maximum = (uint32_t)len;
  m.text._release = false;
  dds_return_t rc = dds_write(c->w_msg, &m);
  if (rc >= 0) w->cluster_status->messages_sent++;
  if (rc < 0)
    morsim__log(w, MORSIM_LOG_WARNING, "cluster: a message to node %s was not sent: %s", m.to,
                dds_strretcode(rc));
  return rc < 0 ? rc : 0;
}

/* ------------------------------------------------------------- peers */

static void peer_gone(morsim_world *w, int i) {
  struct morsim__cluster *c = w->cluster_rt;
  if (c->peers[i].state != MORSIM__PEER_ALIVE) return;
  c->peers[i].state = MORSIM__PEER_GONE;
  w->cluster_status->state[i] = MORSIM__NODE_GONE;
  morsim__log(w, MORSIM_LOG_WARNING,
              "cluster: node %s is gone (silent for its %g s lease, or left) at its tick %llu: its "
              "robots stop where they are and requests to them fail",
              w->cluster.nodes[i], w->cluster.lease, (unsigned long long)c->peers[i].tick);
  morsim__forward_node_gone(w, i);
  morsim__streams_node_gone(w, i);
  morsim__cfleets_node_gone(w, i);
  morsim__mirror_node_gone(w, i);
}

static void take_states(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  void *samples[BATCH];
  dds_sample_info_t infos[BATCH];
  for (;;) {
    memset(samples, 0, sizeof samples);
    int n = dds_take(c->r_state, samples, infos, BATCH, BATCH);
    if (n <= 0) break;
    for (int k = 0; k < n; k++) {
      const morsim_dds_NodeState *s = samples[k];
      if (!infos[k].valid_data) {
        /* The instance's writer lost its liveliness or went away. */
        if (infos[k].instance_state == DDS_IST_ALIVE) continue;
        for (int i = 0; i < w->cluster.nnodes; i++)
          if (i != w->cluster.self && c->peers[i].instance == infos[k].instance_handle) peer_gone(w, i);
        continue;
      }
      int i = morsim__cluster_node_index(w, s->node);
      if (i < 0 || i == w->cluster.self) continue; /* not of this scene, or a namesake of ours */
      morsim__peer *p = &c->peers[i];
      if (s->scene != c->scene) {
        if (!p->wrong_scene)
          morsim__log(w, MORSIM_LOG_ERROR, "cluster: node %s runs another scene: ignored", s->node);
        p->wrong_scene = 1;
        continue;
      }
      p->instance = infos[k].instance_handle;
      if (p->state != MORSIM__PEER_ALIVE) {
        if (p->state == MORSIM__PEER_GONE)
          morsim__log(w, MORSIM_LOG_WARNING, "cluster: node %s is back, at tick %llu", s->node,
                      (unsigned long long)s->tick);
        else
          morsim__log(w, MORSIM_LOG_INFO, "cluster: node %s is here, at tick %llu", s->node,
                      (unsigned long long)s->tick);
        p->state = MORSIM__PEER_ALIVE;
        p->tick = 0;
        c->keyframe_now = 1; /* it has none of our robots yet: all of them in the next state */
      }
      /* A restarted node counts from where it joins: its ticks only grow. */
      if (s->tick >= p->tick || p->state != MORSIM__PEER_ALIVE) p->tick = s->tick;
      p->epoch = s->epoch;
      morsim__mirror_apply(w, i, s);
      morsim__cluster_status *st = w->cluster_status;
      st->state[i] = MORSIM__NODE_ALIVE;
      st->tick[i] = p->tick;
      st->state_samples_received++;
      st->state_bytes_received += s->robots._length;
      /* Write to ghosts posed, on the writer's and this node's wall clocks. */
      double latency = (double)(dds_time() - infos[k].source_timestamp) * 1e-9;
      st->latency[st->latency_samples++ % MORSIM__LATENCY_RING] = latency;
      if (latency > st->latency_worst) st->latency_worst = latency;
    }
    dds_return_loan(c->r_state, samples, n);
    if (n < BATCH) break;
  }
}

static void take_messages(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  void *samples[BATCH];
  dds_sample_info_t infos[BATCH];
  for (;;) {
    memset(samples, 0, sizeof samples);
    int n = dds_take(c->r_msg, samples, infos, BATCH, BATCH);
    if (n <= 0) break;
    for (int k = 0; k < n; k++) {
      const morsim_dds_Message *m = samples[k];
      if (!infos[k].valid_data || strcmp(m->to, w->cluster.node) != 0) continue;
      int from = morsim__cluster_node_index(w, m->from);
      /* A node of another scene is not heard; but a namesake of another
       * scene (a stray process with the same node name on this domain)
       * must not silence the live node of ours. */
      if (from < 0 || from == w->cluster.self ||
          (c->peers[from].wrong_scene && c->peers[from].state != MORSIM__PEER_ALIVE))
        continue;
      w->cluster_status->messages_received++;
      switch (m->kind) {
        case MORSIM__MSG_REQUEST:
        case MORSIM__MSG_ANSWER:
        case MORSIM__MSG_CLOSED:
        case MORSIM__MSG_BROADCAST:
          morsim__forward_receive(w, from, m);
          break;
        case MORSIM__MSG_WANT:
        case MORSIM__MSG_COMMAND:
          morsim__streams_receive(w, from, m);
          break;
        default:
          break; /* a newer node's kind: nothing to do with it here */
      }
    }
    dds_return_loan(c->r_msg, samples, n);
    if (n < BATCH) break;
  }
}

static void take_lines(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  void *samples[BATCH];
  dds_sample_info_t infos[BATCH];
  for (;;) {
    memset(samples, 0, sizeof samples);
    int n = dds_take(c->r_line, samples, infos, BATCH, BATCH);
    if (n <= 0) break;
    for (int k = 0; k < n; k++)
      if (infos[k].valid_data) morsim__streams_line(w, samples[k]);
    dds_return_loan(c->r_line, samples, n);
    if (n < BATCH) break;
  }
}

static void take_fleets(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!c->r_fleet) return;
  void *samples[BATCH];
  dds_sample_info_t infos[BATCH];
  for (;;) {
    memset(samples, 0, sizeof samples);
    int n = dds_take(c->r_fleet, samples, infos, BATCH, BATCH);
    if (n <= 0) break;
    for (int k = 0; k < n; k++)
      if (infos[k].valid_data) morsim__cfleets_records(w, samples[k]);
    dds_return_loan(c->r_fleet, samples, n);
    if (n < BATCH) break;
  }
}

/* This node's state: after each tick, and while it does not tick, every
 * quarter lease (how joining nodes find where it stands). */
static void publish(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  morsim_dds_NodeState s = {0};
  s.node = w->cluster.node;
  s.tick = w->ticks;
  s.scene = c->scene;
  s.epoch = w->epoch;
  morsim__mirror_pack(w, &s);
  dds_return_t rc = dds_write(c->w_state, &s);
  if (rc >= 0) {
    w->cluster_status->state_samples_sent++;
    w->cluster_status->state_bytes_sent += s.robots._length;
  }
  if (rc < 0)
    morsim__log(w, MORSIM_LOG_WARNING, "cluster: this node's state for tick %llu was not sent: %s",
                (unsigned long long)w->ticks, dds_strretcode(rc));
  c->last_publish = morsim__cluster_clock();
}

void morsim__cluster_poll(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!c) return;
  take_states(w);
  take_messages(w);
  take_lines(w);
  take_fleets(w);
  if (morsim__cluster_clock() - c->last_publish >= w->cluster.lease / 4) publish(w);
}

/* ---------------------------------------------------------------- time */

static void say_waiting(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  double now = morsim__cluster_clock();
  if (now - c->waiting_said < WAITING_SAY_EVERY) return;
  c->waiting_said = now;
  morsim__buf b = MORSIM__BUF_INIT;
  for (int i = 0; i < w->cluster.nnodes; i++)
    if (i != w->cluster.self && c->peers[i].state == MORSIM__PEER_UNSEEN)
      morsim__buf_printf(&b, "%s%s", b.len ? ", " : "", w->cluster.nodes[i]);
  morsim__log(w, MORSIM_LOG_INFO, "cluster: waiting for node(s) %s on DDS domain %d", b.data ? b.data : "",
              w->cluster.domain);
  morsim__buf_free(&b);
}

/* Before the first tick: every node of the scene has been heard from; a
 * node that comes late (or comes back) starts at the cluster's tick and
 * everyone keeps the earliest epoch, so that `time now` agrees. */
static int join(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  uint64_t tick = UINT64_MAX;
  double epoch = w->epoch;
  for (int i = 0; i < w->cluster.nnodes; i++) {
    if (i == w->cluster.self) continue;
    const morsim__peer *p = &c->peers[i];
    if (p->state == MORSIM__PEER_UNSEEN) {
      say_waiting(w);
      return 0;
    }
    if (p->state != MORSIM__PEER_ALIVE) continue;
    if (p->tick < tick) tick = p->tick;
    if (!w->relative_time && p->epoch > 0 && p->epoch < epoch) epoch = p->epoch;
  }
  /* At a cluster's start the others may be a tick (free: up to the skew)
   * ahead already: that is normal. Further ahead, the cluster has been
   * running without this node: it starts where they are. */
  uint64_t slack = w->cluster.time_mode == MORSIM_CLUSTER_FREE ? (uint64_t)w->cluster.skew : 1;
  if (tick != UINT64_MAX && tick > w->ticks && tick - w->ticks > slack) {
    morsim__log(w, MORSIM_LOG_INFO, "cluster: joining at tick %llu", (unsigned long long)tick);
    w->ticks = tick;
  }
  w->epoch = epoch;
  c->joined = 1;
  publish(w); /* where this node stands now */
  return 1;
}

int morsim__cluster_ready(morsim_world *w) {
  struct morsim__cluster *c = w->cluster_rt;
  if (!c) return 1;
  if (!c->joined && !join(w)) return 0;
  for (int i = 0; i < w->cluster.nnodes; i++) {
    const morsim__peer *p = &c->peers[i];
    if (i == w->cluster.self || p->state != MORSIM__PEER_ALIVE) continue;
    if (w->cluster.time_mode == MORSIM_CLUSTER_FREE) {
      if (w->ticks > p->tick && w->ticks - p->tick >= (uint64_t)w->cluster.skew) return 0;
    } else if (p->tick < w->ticks) {
      return 0;
    }
  }
  return morsim__cfleets_ready(w); /* lockstep: the fleets' records of the last tick */
}

void morsim__cluster_after_tick(morsim_world *w) {
  if (!w->cluster_rt) return;
  /* The fleets' commands for other nodes first: sent before this tick's
   * state, they are taken there before the tick that state lets run. */
  morsim__cfleets_after_tick(w);
  publish(w);
  morsim__streams_after_tick(w);
}
