/* Robot states out (this node's robots) and ghosts in (the others'). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cluster/internal.h"

/* The robots' records in NodeState.robots, packed, little-endian (every
 * platform Debian builds morsim for that runs a cluster is). A record
 * starts with the robot's object index (the scene is the same on every
 * node: the scene hash says so) in the low 30 bits; the top two bits say
 * which of three forms follows:
 * - kinematic (bit 30 set), for a robot whose body is kinematic on its
 *   owner: position (3 doubles), yaw, its cosine and sine (3 doubles, as
 *   the body keeps them), and the body-frame velocity (vx, vy) and yaw
 *   rate its last step moved it by (3 doubles): 76 bytes;
 * - full (bits clear), an ODE robot: position (3 doubles), rotation matrix
 *   (9 doubles), linear and angular velocity (3 + 3 floats): 124 bytes;
 * - level (bit 31 set), an ODE robot that is upright with a rotation about
 *   z only: position (3 doubles), the rotation's cos and sin of the yaw
 *   (R[0] and R[3], 2 doubles), the planar velocity and the yaw rate (3
 *   floats): 56 bytes.
 * Kinematic robots are dead-reckoned, exactly: a ghost is stepped on with
 * its record's velocity by the same code that steps a kinematic robot
 * (physics/physics.h, morsim__body_set_ghost_motion), and the owner runs the same
 * prediction from the last record it sent, sending a robot's record only
 * when its state after a tick differs from the prediction in any bit (a
 * new command, a contact push, a pose set): a robot on a steady command
 * costs nothing, and its ghost is where it is, not a tick behind. An ODE
 * robot's record is sent whenever it moved. Every KEYFRAME_TICKS, and at
 * the next state after a node came (or came back), all of them are sent,
 * so that a node that missed a state (or joined late) is whole again. */
#define FULL_SIZE (4 + 12 * 8 + 6 * 4)
#define LEVEL_SIZE (4 + 5 * 8 + 3 * 4)
#define KIN_SIZE (4 + 9 * 8)
#define LEVEL_BIT 0x80000000u
#define KIN_BIT 0x40000000u
#define INDEX_MASK 0x3fffffffu
#define KEYFRAME_TICKS 60
/* The records' version, in the scene hash: a node of another build's
 * records is "another scene", not misread. */
#define RECORDS_VERSION "morsim records 2: kinematic dead reckoning"
/* How far a ghost's state is stepped on to this node's tick (free time). */
#define MAX_LAG 1024

/* What the owner keeps per own robot: the state its ghosts have. */
struct morsim__mirror {
  morsim__motion_state st; /* kinematic: the last state sent, stepped on with its velocity */
  morsim__xform x;      /* ODE: the pose last sent */
  unsigned long step;   /* kinematic: the kinematic scene's step of `st` */
  int valid;
};

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the cluster's robot records are little-endian"
#endif

static unsigned char *put(unsigned char *q, const void *v, size_t n) {
  memcpy(q, v, n);
  return q + n;
}

static unsigned char *put_f(unsigned char *q, double v) {
  float f = (float)v;
  return put(q, &f, 4);
}

static double get_f(const unsigned char *q) {
  float f;
  memcpy(&f, q, 4);
  return f;
}

static int level(const double R[9]) {
  return R[2] == 0 && R[5] == 0 && R[6] == 0 && R[7] == 0 && R[8] == 1;
}

static uint64_t fnv(uint64_t h, const void *data, size_t n) {
  const unsigned char *p = data;
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 0x100000001b3u;
  }
  return h;
}

uint64_t morsim__cluster_scene_hash(const morsim_world *w) {
  uint64_t h = 0xcbf29ce484222325u;
  for (int i = 0; i < w->nobjects; i++) {
    const morsim__object *o = w->objects[i];
    h = fnv(h, o->name, strlen(o->name) + 1);
    h = fnv(h, o->type->name, strlen(o->type->name) + 1);
    /* and its owner: nodes that disagree would each leave it to the other */
    if (w->cluster.owner) h = fnv(h, &w->cluster.owner[i], sizeof w->cluster.owner[i]);
  }
  for (int i = 0; i < w->cluster.nnodes; i++)
    h = fnv(h, w->cluster.nodes[i], strlen(w->cluster.nodes[i]) + 1);
  h = fnv(h, &w->tick_rate, sizeof w->tick_rate);
  h = fnv(h, RECORDS_VERSION, sizeof RECORDS_VERSION);
  return h;
}

static int same_state(const morsim__motion_state *a, const morsim__motion_state *b) {
  return a->p[0] == b->p[0] && a->p[1] == b->p[1] && a->p[2] == b->p[2] && a->yaw == b->yaw && a->c == b->c &&
         a->s == b->s && a->v[0] == b->v[0] && a->v[1] == b->v[1] && a->v[2] == b->v[2];
}

/* Does a ghost stepped on from the last record have `now`? */
static int predicted(const struct morsim__mirror *m, const morsim__motion_state *now, unsigned long step, int pure,
                     double dt) {
  if (!m->valid) return 0;
  unsigned long d = step - m->step;
  /* One step by the same velocity from the state sent (or predicted):
   * the prediction is this state, without computing it again. */
  if (d == 1 && pure && now->v[0] == m->st.v[0] && now->v[1] == m->st.v[1] && now->v[2] == m->st.v[2])
    return 1;
  if (d > MAX_LAG) return 0;
  morsim__motion_state p = m->st;
  for (unsigned long n = 0; n < d; n++) morsim__motion_state_advance(&p, dt);
  return same_state(&p, now);
}

void morsim__mirror_pack(morsim_world *w, morsim_dds_NodeState *out) {
  struct morsim__cluster *c = w->cluster_rt;
  morsim__buf_clear(&c->pack);
  int fresh = !c->sent && c->nown_robots;
  if (fresh) c->sent = calloc((size_t)c->nown_robots, sizeof *c->sent);
  int keyframe = fresh || !c->sent || c->keyframe_now || w->ticks >= c->keyframe_tick + KEYFRAME_TICKS ||
                 w->ticks < c->keyframe_tick;
  if (keyframe) c->keyframe_tick = w->ticks;
  c->keyframe_now = 0;
  double dt = 1.0 / w->tick_rate;
  for (int k = 0; k < c->nown_robots; k++) {
    int i = c->own_robots[k];
    morsim__object *o = w->objects[i];
    struct morsim__mirror *m = c->sent ? &c->sent[k] : NULL;
    unsigned char rec[FULL_SIZE], *q = rec;
    morsim__motion_state st;
    unsigned long step;
    int pure;
    if (morsim__body_motion_state(o->body, &st, &step, &pure) == 0) {
      int same = m && !keyframe && predicted(m, &st, step, pure, dt);
      if (m) {
        m->st = st;
        m->step = step;
        m->valid = 1;
      }
      if (same) continue; /* its ghosts are there already */
      uint32_t index = (uint32_t)i | KIN_BIT;
      q = put(q, &index, 4);
      q = put(q, st.p, sizeof st.p);
      q = put(q, &st.yaw, 8);
      q = put(q, &st.c, 8);
      q = put(q, &st.s, 8);
      q = put(q, st.v, sizeof st.v);
      morsim__buf_append(&c->pack, (const char *)rec, (size_t)(q - rec));
      continue;
    }
    morsim__xform x;
    morsim__body_get_xform(o->body, &x);
    if (m && !keyframe && m->valid && memcmp(&m->x, &x, sizeof x) == 0) continue; /* it has not moved */
    if (m) {
      m->x = x;
      m->valid = 1;
    }
    double lin[3], ang[3];
    morsim__body_get_velocity(o->body, lin, ang);
    uint32_t index = (uint32_t)i;
    if (level(x.R)) {
      index |= LEVEL_BIT;
      q = put(q, &index, 4);
      q = put(q, x.p, sizeof x.p);
      q = put(q, &x.R[0], 8);
      q = put(q, &x.R[3], 8);
      q = put_f(put_f(put_f(q, lin[0]), lin[1]), ang[2]);
    } else {
      q = put(q, &index, 4);
      q = put(q, x.p, sizeof x.p);
      q = put(q, x.R, sizeof x.R);
      for (int j = 0; j < 3; j++) q = put_f(q, lin[j]);
      for (int j = 0; j < 3; j++) q = put_f(q, ang[j]);
    }
    morsim__buf_append(&c->pack, (const char *)rec, (size_t)(q - rec));
  }
  out->robots._buffer = c->pack.oom ? NULL : (uint8_t *)c->pack.data;
  out->robots._length = out->robots._maximum = c->pack.oom ? 0 : (uint32_t)c->pack.len;
  out->robots._release = false;
}

void morsim__mirror_apply(morsim_world *w, int node, const morsim_dds_NodeState *s) {
  const unsigned char *q = s->robots._buffer;
  if (!q) return; /* an empty sequence (no robot moved): DDS gives no buffer */
  const unsigned char *end = q + s->robots._length;
  /* The records are the owner's robots after its tick s->tick; this node
   * has run w->ticks and steps its ghosts on from here. */
  long lag = s->tick > w->ticks ? (s->tick - w->ticks > MAX_LAG ? MAX_LAG : (long)(s->tick - w->ticks))
                                : (w->ticks - s->tick > MAX_LAG ? -MAX_LAG : -(long)(w->ticks - s->tick));
  double dt = 1.0 / w->tick_rate;
  while (end - q >= 4) {
    uint32_t index;
    memcpy(&index, q, 4);
    int form = index & KIN_BIT ? 2 : index & LEVEL_BIT ? 1 : 0;
    size_t size = form == 2 ? KIN_SIZE : form == 1 ? LEVEL_SIZE : FULL_SIZE;
    if ((size_t)(end - q) < size) break; /* a cut record: the rest is not ours to guess */
    const unsigned char *r = q + 4;
    q += size;
    index &= INDEX_MASK;
    if (index >= (uint32_t)w->nobjects) continue;
    morsim__object *o = w->objects[index];
    /* Only what that node owns, and only ghosts: a node never moves ours. */
    if (o->type->kind != MORSIM_KIND_ROBOT || !o->body || w->cluster.owner[index] != node) continue;
    morsim__xform x;
    double lin[3] = {0, 0, 0}, ang[3] = {0, 0, 0};
    memcpy(x.p, r, sizeof x.p);
    if (form == 2) {
      morsim__motion_state st;
      memcpy(st.p, r, sizeof st.p);
      memcpy(&st.yaw, r + 24, 8);
      memcpy(&st.c, r + 32, 8);
      memcpy(&st.s, r + 40, 8);
      memcpy(st.v, r + 48, sizeof st.v);
      int finite = isfinite(st.yaw) && fabs(st.c) <= 1 && fabs(st.s) <= 1;
      for (int j = 0; j < 3; j++) finite &= isfinite(st.p[j]) && isfinite(st.v[j]);
      if (!finite) continue;
      if (morsim__body_set_ghost_motion(o->body, &st, lag, dt) == 0) continue;
      /* Not a kinematic ghost here (an ODE one): posed with the velocity
       * in the world frame, which ODE moves it by (not exactly the arc:
       * the next record or keyframe puts it right). */
      const double R[9] = {st.c, -st.s, 0, st.s, st.c, 0, 0, 0, 1};
      memcpy(x.R, R, sizeof R);
      lin[0] = st.c * st.v[0] - st.s * st.v[1];
      lin[1] = st.s * st.v[0] + st.c * st.v[1];
      ang[2] = st.v[2];
    } else if (form == 1) {
      double cy, sy;
      memcpy(&cy, r + sizeof x.p, 8);
      memcpy(&sy, r + sizeof x.p + 8, 8);
      const double R[9] = {cy, -sy, 0, sy, cy, 0, 0, 0, 1};
      memcpy(x.R, R, sizeof R);
      lin[0] = get_f(r + 40);
      lin[1] = get_f(r + 44);
      ang[2] = get_f(r + 48);
    } else {
      memcpy(x.R, r + sizeof x.p, sizeof x.R);
      for (int j = 0; j < 3; j++) {
        lin[j] = get_f(r + 96 + 4 * j);
        ang[j] = get_f(r + 108 + 4 * j);
      }
    }
    int finite = 1;
    for (int j = 0; j < 3; j++) finite &= isfinite(x.p[j]) && isfinite(lin[j]) && isfinite(ang[j]);
    for (int j = 0; j < 9; j++) finite &= isfinite(x.R[j]);
    if (!finite) continue;
    /* physics.h: an ODE ghost moves on by the velocity; a kinematic one
     * (of an ODE robot) is posed. Outside the world: the last pose kept. */
    if (morsim__body_set_ghost_state(o->body, &x, lin, ang) < 0) continue;
  }
}

void morsim__mirror_node_gone(morsim_world *w, int node) {
  /* Its ghosts stop where they are: at most a tick (lockstep; free: the
   * skew) beyond its last state, which they were stepped on from. */
  for (int i = 0; i < w->nobjects; i++) {
    morsim__object *o = w->objects[i];
    if (o->type->kind != MORSIM_KIND_ROBOT || !o->body || w->cluster.owner[i] != node) continue;
    morsim__motion_state st;
    unsigned long step;
    int pure;
    if (morsim__body_motion_state(o->body, &st, &step, &pure) == 0) {
      morsim__body_hold(o->body, 0);
    } else {
      morsim__xform x;
      morsim__body_get_xform(o->body, &x);
      morsim__body_set_ghost_state(o->body, &x, NULL, NULL);
    }
  }
}
