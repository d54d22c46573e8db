/* Kinematic ground bodies: the model is in kinematic.h. */
#include "physics/kinematic.h"

#include <math.h>
#include <ode/ode.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define MAX_SPEED 1.0e3 /* m/s, as physics.c clamps commands */
#define MAX_SPIN 1.0e2  /* rad/s */
#define BLOCK_BITS 10   /* bodies are allocated 1,024 at a time: stable addresses */
#define BLOCK (1 << BLOCK_BITS)
#define STATIC_CONTACTS 8
#define VERTICAL_NORMAL 0.7

typedef struct kbody {
  unsigned tag; /* MORSIM__KIN_TAG: the first member, as in physics.c's bodies */
  int index;
  morsim__kin_scene *scene;
  void *owner_obj;
  double x, y, z, yaw;
  double c, s;      /* cos and sin of yaw */
  double vx, vy, w; /* body frame, yaw rate */
  /* > 0: drive steps left; -1: kept until changed; 0: at rest (vx, vy, w
   * keep the last drive's velocity: a step that moved it used them);
   * below -1 (a cluster's ghost): kept, after -1 - steps steps skipped */
  int steps;
  /* The step (morsim__kin_scene.nsteps, mod 2^32) it was last moved in
   * other than by its velocity (pushed, posed): morsim__body_motion_state. */
  unsigned touched_step;
  unsigned char dynamics, moved;
  unsigned char shape; /* morsim__shape */
  unsigned char ghost; /* a cluster's ghost (morsim__body_set_ghost_motion): integrated, no contacts */
  float half[3];       /* box half extents; sphere: r; cylinder: r, half length */
  float off[3];        /* the shape's centre in the body frame */
  float radius;        /* the disc around the footprint */
  double mass;
  double sx, sy, sz, syaw; /* the start pose */
  dGeomID geom;            /* for queries, made by the first one */
  unsigned long posed;     /* k->moves when the geom was posed */
  unsigned long moved_at;  /* k->moves after its last move */
} kbody;

typedef struct {
  dGeomID g;
  dReal aabb[6];
  int dynamic; /* a dynamic body's geom: its bounds are read at each use */
} static_rec;

struct morsim__kin_scene {
  morsim__physics *p;
  kbody **blocks;
  int n, nblocks;
  /* The bodies that may move (a drive or a velocity set), a bit per body,
   * and those that moved in the last step, in index order: a step walks
   * these, not every body (a cluster's ghosts and a resting fleet never
   * move). Grown with the blocks. */
  uint64_t *active;
  /* A bit per body that moved in this step and is not a ghost (`moved`
   * && !`ghost`): the contacts read it instead of the body. */
  uint64_t *stepped;
  /* A bit per body pushed by another in this step's contacts: the others
   * are where the grid's node has them. */
  uint64_t *pushed;
  int *moved;
  int nmoved;
  unsigned long moves;
  unsigned long nsteps; /* steps run (morsim__body_motion_state) */
  double max_radius;
  /* The grid: cells `cell` m wide wrapped onto a side x side table (a
   * cell's neighbours are its neighbours in memory), chains through the
   * nodes, which keep the discs' centres and radii as they were when it
   * was built. */
  int *head;
  struct gnode {
    double x, y;
    float r;
    int next;
  } *node;
  size_t nbuckets, side;
  int cap_next;
  double cell;
  /* Static geometry of the collision space (no planes), with bounds. */
  static_rec *statics;
  int nstatics, cap_statics;
  unsigned long seen_static;
  int seen_geoms;
  int statics_valid;
  dGeomID probe[3]; /* one box, sphere, cylinder posed at each robot in turn */
  dSpaceID space;   /* query geoms */
  int n_geoms;                /* bodies [0, n_geoms) have theirs */
  unsigned long posed_moves;  /* k->moves when they were all posed */
  /* The same kind of grid over the query geoms, for radius queries:
   * built when a query follows a move. */
  int *qhead;
  struct gnode *qnode;
  size_t qside;
  double qcell;
  int qcap;
  /* Lazy ghosts (doc/cluster.md, "Lazy ghosts"): a cluster's kinematic
   * ghost that no body of this node can reach before step lz_wake[i] is
   * neither stepped nor in the contact grid; its state is that of step
   * lz_from[i] and it owes the steps since, which lz_catch_up runs (the
   * same arc steps, in order: the bits of eager stepping) at its wake and
   * in every accessor. The bounds are against `own`, a box (x0, x1, y0,
   * y1) holding the disc centres of every body that is not a ghost. */
  uint64_t *lazy, *lazy_mv; /* a bit per body: lazy; lazy and moving */
  unsigned *lz_from, *lz_wake;
  int lz_cap; /* bodies the four arrays cover (0: no ghost yet) */
  int nlazy, nlazy_moving;
  struct lz_ent {
    unsigned wake;
    int index;
  } *heap; /* a min-heap by wake; entries of ghosts woken since are stale */
  int nheap, cap_heap;
  double own[4];
  int own_valid, own_empty;
  double lz_dt;
};

static kbody *K(const morsim__body *b) { return (kbody *)(void *)b; }
static kbody *at(const morsim__kin_scene *k, int i) {
  return &k->blocks[i >> BLOCK_BITS][i & (BLOCK - 1)];
}

static double clampv(double v, double limit) {
  if (fabs(v) <= limit) return v; /* the usual case (NaN and infinities fail it) */
  if (!isfinite(v)) return 0.0;
  return v > 0 ? limit : -limit;
}

static double wrap(double a) {
  if (a > M_PI || a <= -M_PI) a = remainder(a, 2.0 * M_PI);
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

static void yaw_matrix(const kbody *b, double R[9]) {
  double c = b->c, s = b->s;
  R[0] = c, R[1] = -s, R[2] = 0;
  R[3] = s, R[4] = c, R[5] = 0;
  R[6] = 0, R[7] = 0, R[8] = 1;
}

static double yaw_of(const double R[9]) { return atan2(R[3], R[0]); }

static void set_yaw(kbody *b, double yaw) {
  b->yaw = yaw;
  b->c = cos(yaw);
  b->s = sin(yaw);
}

morsim__body *morsim__kin_add(morsim__physics *p, morsim__kin_scene **ks, const morsim__body_desc *d,
                              const morsim__xform *pose) {
  if (!morsim__physics_in_world(pose->p)) return NULL;
  morsim__kin_scene *k = *ks;
  if (!k) {
    k = calloc(1, sizeof *k);
    if (!k) return NULL;
    k->p = p;
    *ks = k;
  }
  if (k->n == k->nblocks * BLOCK) {
    kbody **nb = realloc(k->blocks, (size_t)(k->nblocks + 1) * sizeof *nb);
    if (!nb) return NULL;
    k->blocks = nb;
    size_t cap = (size_t)(k->nblocks + 1) * BLOCK;
    uint64_t *act = realloc(k->active, cap / 64 * sizeof *act);
    if (!act) return NULL;
    k->active = act;
    memset(act + (size_t)k->nblocks * BLOCK / 64, 0, BLOCK / 64 * sizeof *act);
    uint64_t *st = realloc(k->stepped, cap / 64 * sizeof *st);
    if (!st) return NULL;
    k->stepped = st;
    memset(st + (size_t)k->nblocks * BLOCK / 64, 0, BLOCK / 64 * sizeof *st);
    uint64_t *pu = realloc(k->pushed, cap / 64 * sizeof *pu);
    if (!pu) return NULL;
    k->pushed = pu;
    memset(pu + (size_t)k->nblocks * BLOCK / 64, 0, BLOCK / 64 * sizeof *pu);
    int *mv = realloc(k->moved, cap * sizeof *mv);
    if (!mv) return NULL;
    k->moved = mv;
    if (!(nb[k->nblocks] = calloc(BLOCK, sizeof(kbody)))) return NULL;
    k->nblocks++;
  }
  kbody *b = at(k, k->n);
  memset(b, 0, sizeof *b);
  b->tag = MORSIM__KIN_TAG;
  b->index = k->n++;
  b->scene = k;
  b->dynamics = 1;
  /* A cluster's ghost from the start (before its first record), so that
   * the lazy ghosts' box of this node's bodies leaves it out. */
  b->ghost = d->ghost != 0;
  b->mass = d->mass > 0 ? d->mass : 1.0;
  switch (d->shape) {
  case MORSIM__SHAPE_SPHERE:
    b->shape = MORSIM__SHAPE_SPHERE;
    b->half[0] = b->half[1] = b->half[2] = (float)d->size[0];
    break;
  case MORSIM__SHAPE_CYLINDER:
    b->shape = MORSIM__SHAPE_CYLINDER;
    b->half[0] = b->half[1] = (float)d->size[0];
    b->half[2] = (float)(0.5 * d->size[1]);
    break;
  default:
    b->shape = MORSIM__SHAPE_BOX;
    for (int i = 0; i < 3; i++) b->half[i] = (float)(0.5 * d->size[i]);
  }
  for (int i = 0; i < 3; i++) b->off[i] = (float)d->box_offset[i];
  b->radius = b->shape == MORSIM__SHAPE_BOX ? (float)hypot(b->half[0], b->half[1]) : b->half[0];
  if (b->radius > k->max_radius) k->max_radius = b->radius;
  b->sx = b->x = pose->p[0];
  b->sy = b->y = pose->p[1];
  b->sz = b->z = pose->p[2];
  b->syaw = yaw_of(pose->R);
  set_yaw(b, b->syaw);
  b->moved_at = ++k->moves;
  return (morsim__body *)(void *)b;
}

void morsim__kin_free(morsim__kin_scene *k) {
  if (!k) return;
  if (k->space) dSpaceDestroy(k->space); /* and its geoms */
  for (int i = 0; i < 3; i++)
    if (k->probe[i]) dGeomDestroy(k->probe[i]);
  for (int i = 0; i < k->nblocks; i++) free(k->blocks[i]);
  free(k->blocks);
  free(k->active);
  free(k->stepped);
  free(k->pushed);
  free(k->moved);
  free(k->head);
  free(k->node);
  free(k->qhead);
  free(k->qnode);
  free(k->statics);
  free(k->lazy);
  free(k->lazy_mv);
  free(k->lz_from);
  free(k->lz_wake);
  free(k->heap);
  free(k);
}

unsigned long morsim__kin_moves(const morsim__kin_scene *k) { return k ? k->moves : 0; }
int morsim__kin_count(const morsim__kin_scene *k) { return k ? k->n : 0; }
int morsim__kin_lazy_count(const morsim__kin_scene *k) { return k ? k->nlazy : 0; }

/* ------------------------------------------------------------ motion */

/* One step of a constant body-frame velocity (vx, vy) and yaw rate w from
 * the pose (x, y, yaw, c = cos yaw, s = sin yaw). Not inlined: a robot's
 * step and a cluster's prediction of it (morsim__motion_state_advance) are
 * the same machine code, so that they agree to the bit (a compiler may
 * contract a * b + c into one fused operation differently where it
 * inlines). */
__attribute__((noinline)) static void arc(double *x, double *y, double *yaw, double *c, double *s,
                                          double vx, double vy, double w, double dt) {
  double dy = w * dt;
  double s0 = *s, c0 = *c, dx, dyw;
  if (dy == 0) { /* straight */
    dx = (vx * c0 - vy * s0) * dt;
    dyw = (vx * s0 + vy * c0) * dt;
    *x = clampv(*x + dx, MORSIM__WORLD_LIMIT);
    *y = clampv(*y + dyw, MORSIM__WORLD_LIMIT);
    return;
  }
  double y1 = wrap(*yaw + dy), s1 = sin(y1), c1 = cos(y1);
  if (fabs(dy) < 1e-9) { /* straight to second order: along the mean heading */
    double cm = 0.5 * (c0 + c1), sm = 0.5 * (s0 + s1);
    dx = (vx * cm - vy * sm) * dt;
    dyw = (vx * sm + vy * cm) * dt;
  } else { /* the exact arc of a constant body-frame velocity and yaw rate */
    dx = (vx * (s1 - s0) + vy * (c1 - c0)) / w;
    dyw = (vx * (c0 - c1) + vy * (s1 - s0)) / w;
  }
  *x = clampv(*x + dx, MORSIM__WORLD_LIMIT);
  *y = clampv(*y + dyw, MORSIM__WORLD_LIMIT);
  *yaw = y1;
  *c = c1;
  *s = s1;
}

static void integrate(kbody *b, double dt) {
  arc(&b->x, &b->y, &b->yaw, &b->c, &b->s, b->vx, b->vy, b->w, dt);
}

/* The disc's centre. */
static void centre(const kbody *b, double c[2]) {
  c[0] = b->x + b->c * b->off[0] - b->s * b->off[1];
  c[1] = b->y + b->s * b->off[0] + b->c * b->off[1];
}

/* (long)floor(q) without the call, for the cells of centres in the world
 * (|q| far below 2^63, not NaN): the same integer. */
static long cell_of(double q) {
  long t = (long)q; /* towards zero */
  return t - ((double)t > q);
}

static size_t bucket(const morsim__kin_scene *k, long cx, long cy) {
  size_t m = k->side - 1;
  return ((size_t)cy & m) * k->side + ((size_t)cx & m);
}

static int grid_build(morsim__kin_scene *k) {
  size_t side = 8;
  while (side * side < (size_t)(k->n - k->nlazy) * 2) side <<= 1; /* lazy ghosts are not in it */
  if (side != k->side) {
    int *h = malloc(side * side * sizeof *h);
    if (!h) return -1;
    free(k->head);
    k->head = h;
    k->side = side;
    k->nbuckets = side * side;
  }
  if (k->cap_next < k->n) {
    struct gnode *nd = realloc(k->node, (size_t)k->n * sizeof *nd);
    if (!nd) return -1;
    k->node = nd;
    k->cap_next = k->n;
  }
  memset(k->head, 0xff, k->nbuckets * sizeof *k->head); /* -1 */
  k->cell = 2.0 * k->max_radius > 1e-3 ? 2.0 * k->max_radius : 1e-3;
  /* The scene's fields in locals: the stores below may not reload them. */
  const double cell = k->cell;
  int *head = k->head;
  struct gnode *node = k->node;
  /* Lazy ghosts (no body it moves can reach them) are left out. */
  const uint64_t *lazy = k->nlazy ? k->lazy : NULL;
  const int lz_cap = k->lz_cap;
  /* Pushed in reverse, so that chains run in index order. */
  for (int i = k->n - 1; i >= 0; i--) {
    if (lazy && i < lz_cap && (lazy[i >> 6] >> (i & 63) & 1)) continue;
    const kbody *b = at(k, i);
    double c[2];
    centre(b, c);
    struct gnode *g = &node[i];
    g->x = c[0];
    g->y = c[1];
    g->r = b->radius;
    size_t s = bucket(k, cell_of(c[0] / cell), cell_of(c[1] / cell));
    g->next = head[s];
    head[s] = i;
  }
  return 0;
}

static void robot_contacts(morsim__kin_scene *k, kbody *a) {
  double ca[2];
  centre(a, ca);
  /* What every candidate reads, in locals (the pushes' stores would
   * otherwise reload them). */
  const int *head = k->head;
  const struct gnode *node = k->node;
  const uint64_t *stepped = k->stepped;
  uint64_t *pushed = k->pushed;
  const int ai = a->index;
  const float ra = a->radius;
  long cx = cell_of(ca[0] / k->cell), cy = cell_of(ca[1] / k->cell);
  /* The table is at least 8 cells a side: the 9 cells are 9 buckets. */
  for (long dy = -1; dy <= 1; dy++)
    for (long dx = -1; dx <= 1; dx++) {
      size_t s = bucket(k, cx + dx, cy + dy);
      for (int j = head[s]; j >= 0; j = node[j].next) {
        if (j == ai) continue;
        /* A ghost moves on its owner's node: here it is at rest. Body j's
         * index is j; the bit spares loading a body whose pair is done
         * (first: the tests are filters without side effects). */
        int omoved = (int)(stepped[j >> 6] >> (j & 63) & 1);
        if (omoved && j < ai) continue; /* that pair is done */
        /* A quick test on the centres the grid was built with (a moving
         * disc moves less than its radius a step, pushes included). */
        const struct gnode *g = &node[j];
        double qx = ca[0] - g->x, qy = ca[1] - g->y, qr = 2.0 * (ra + g->r);
        if (qx * qx + qy * qy >= qr * qr) continue;
        /* Not pushed in this step: its centre is the node's (the same
         * computation of the same pose), so a test on the node that keeps
         * a margin far above the rounding of either rejects only what the
         * test below rejects, without loading the body. */
        if (!(pushed[j >> 6] >> (j & 63) & 1)) {
          double t = ((double)ra + (double)g->r) * (1.0 + 1e-9) + 1e-6;
          if (qx * qx + qy * qy >= t * t) continue;
        }
        kbody *o = at(k, j);
        double co[2];
        centre(o, co);
        double ex = ca[0] - co[0], ey = ca[1] - co[1], rr = (double)ra + (double)o->radius;
        double d2 = ex * ex + ey * ey;
        if (!(d2 < rr * rr)) continue;
        double d = sqrt(d2), overlap = rr - d;
        if (!(overlap > 0)) continue;
        if (d < 1e-12) { /* on top of each other: apart along x, by index */
          ex = 1.0;
          ey = 0.0;
        } else {
          ex /= d;
          ey /= d;
        }
        double share = omoved ? 0.5 : 1.0;
        a->x += ex * overlap * share;
        a->y += ey * overlap * share;
        ca[0] += ex * overlap * share;
        ca[1] += ey * overlap * share;
        a->touched_step = (unsigned)k->nsteps;
        pushed[ai >> 6] |= 1ull << (ai & 63);
        if (omoved) {
          pushed[j >> 6] |= 1ull << (j & 63);
          o->x -= ex * overlap * share;
          o->y -= ey * overlap * share;
          o->touched_step = (unsigned)k->nsteps;
        }
      }
    }
}

static int refresh_statics(morsim__kin_scene *k) {
  unsigned long sc = morsim__physics_static_changes(k->p);
  dSpaceID space = (dSpaceID)morsim__physics_space(k->p);
  int n = dSpaceGetNumGeoms(space);
  if (k->statics_valid && sc == k->seen_static && n == k->seen_geoms) return 0;
  k->nstatics = 0;
  for (int i = 0; i < n; i++) {
    dGeomID g = dSpaceGetGeom(space, i);
    if (dGeomGetClass(g) == dPlaneClass || !dGeomIsEnabled(g)) continue;
    if (k->nstatics == k->cap_statics) {
      int cap = k->cap_statics ? 2 * k->cap_statics : 16;
      static_rec *ns = realloc(k->statics, (size_t)cap * sizeof *ns);
      if (!ns) return -1;
      k->statics = ns;
      k->cap_statics = cap;
    }
    static_rec *s = &k->statics[k->nstatics++];
    s->g = g;
    s->dynamic = dGeomGetBody(g) != NULL;
    dGeomGetAABB(g, s->aabb);
  }
  k->seen_static = sc;
  k->seen_geoms = n;
  k->statics_valid = 1;
  return 0;
}

static dGeomID probe_for(morsim__kin_scene *k, const kbody *b) {
  int slot = b->shape == MORSIM__SHAPE_SPHERE ? 1 : b->shape == MORSIM__SHAPE_CYLINDER ? 2 : 0;
  if (!k->probe[slot]) {
    k->probe[slot] = slot == 1 ? dCreateSphere(0, 1) : slot == 2 ? dCreateCylinder(0, 1, 1) : dCreateBox(0, 1, 1, 1);
    if (!k->probe[slot]) return NULL;
  }
  dGeomID g = k->probe[slot];
  if (slot == 0) dGeomBoxSetLengths(g, 2 * b->half[0], 2 * b->half[1], 2 * b->half[2]);
  else if (slot == 1) dGeomSphereSetRadius(g, b->half[0]);
  else dGeomCylinderSetParams(g, b->half[0], 2 * b->half[2]);
  return g;
}

/* The shape's world pose (centre, rotation) into an ODE geom. */
static void pose_geom(dGeomID g, const kbody *b) {
  double R[9];
  yaw_matrix(b, R);
  dMatrix3 M;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) M[i * 4 + j] = R[i * 3 + j];
  M[3] = M[7] = M[11] = 0;
  double c[3] = {b->x + R[0] * b->off[0] + R[1] * b->off[1], b->y + R[3] * b->off[0] + R[4] * b->off[1],
                 b->z + b->off[2]};
  dGeomSetPosition(g, c[0], c[1], c[2]);
  dGeomSetRotation(g, M);
}

static void static_contacts(morsim__kin_scene *k, kbody *b) {
  dGeomID g = probe_for(k, b);
  if (!g) return;
  pose_geom(g, b);
  dReal box[6];
  dGeomGetAABB(g, box);
  for (int i = 0; i < k->nstatics; i++) {
    static_rec *s = &k->statics[i];
    if (s->dynamic) dGeomGetAABB(s->g, s->aabb); /* it may have moved */
    if (box[0] > s->aabb[1] || box[1] < s->aabb[0] || box[2] > s->aabb[3] || box[3] < s->aabb[2] ||
        box[4] > s->aabb[5] || box[5] < s->aabb[4])
      continue;
    dContactGeom c[STATIC_CONTACTS];
    int n = dCollide(g, s->g, STATIC_CONTACTS, c, sizeof c[0]);
    /* The deepest horizontal push of this shape. */
    double best = 0, px = 0, py = 0;
    for (int m = 0; m < n; m++) {
      double nz = c[m].normal[2];
      if (fabs(nz) > VERTICAL_NORMAL) continue;
      double h = hypot(c[m].normal[0], c[m].normal[1]);
      if (!(h > 1e-9) || !(c[m].depth > best)) continue;
      best = c[m].depth;
      px = c[m].normal[0] / h;
      py = c[m].normal[1] / h;
    }
    if (best > 0) {
      b->x += px * best;
      b->y += py * best;
      b->touched_step = (unsigned)k->nsteps;
      pose_geom(g, b);
      dGeomGetAABB(g, box);
    }
  }
}

/* Body i may move from the next step on (morsim__kin_step drops it once
 * it is at rest again). */
static void activate(kbody *b) {
  if (b->dynamics && b->steps != 0) b->scene->active[b->index >> 6] |= 1ull << (b->index & 63);
}

/* ------------------------------------------------------ lazy ghosts */

#define LAZY_MIN 4      /* steps: a ghost due sooner than that stays eager */
#define LAZY_PAD 1.0    /* m, and 4 radii: what pushes can move a body in one step */
#define OWN_MARGIN 2.0  /* m around the own bodies' box */
#define LAZY_NEVER 0x3fffffffu

static int is_lazy(const morsim__kin_scene *k, int i) {
  return i < k->lz_cap && (k->lazy[i >> 6] >> (i & 63) & 1);
}

/* The arrays for every body there is room for: -1 when out of memory. */
static int lz_grow(morsim__kin_scene *k) {
  int cap = k->nblocks * BLOCK;
  if (k->lz_cap >= cap) return 0;
  uint64_t *l = realloc(k->lazy, (size_t)cap / 64 * sizeof *l);
  if (!l) return -1;
  k->lazy = l;
  uint64_t *m = realloc(k->lazy_mv, (size_t)cap / 64 * sizeof *m);
  if (!m) return -1;
  k->lazy_mv = m;
  unsigned *f = realloc(k->lz_from, (size_t)cap * sizeof *f);
  if (!f) return -1;
  k->lz_from = f;
  unsigned *w = realloc(k->lz_wake, (size_t)cap * sizeof *w);
  if (!w) return -1;
  k->lz_wake = w;
  memset(l + k->lz_cap / 64, 0, (size_t)(cap - k->lz_cap) / 64 * sizeof *l);
  memset(m + k->lz_cap / 64, 0, (size_t)(cap - k->lz_cap) / 64 * sizeof *m);
  k->lz_cap = cap;
  return 0;
}

/* The steps a lazy ghost owes, up to the state of step `to`: what the
 * steps would have done to it (morsim__kin_step's loop for one body). */
static void lz_catch_up(kbody *b, unsigned to) {
  morsim__kin_scene *k = b->scene;
  int moved = 0;
  for (unsigned t = k->lz_from[b->index]; t != to; t++) {
    if (!b->dynamics || b->steps == 0) break;
    if (b->steps < -1) {
      b->steps++;
      continue;
    }
    integrate(b, k->lz_dt);
    if (b->steps > 0) b->steps--;
    moved = 1;
  }
  k->lz_from[b->index] = to;
  if (moved) b->moved_at = k->moves;
}

/* No longer lazy (its state as it is). */
static void lz_drop(kbody *b) {
  morsim__kin_scene *k = b->scene;
  int i = b->index;
  uint64_t bit = 1ull << (i & 63);
  k->lazy[i >> 6] &= ~bit;
  k->nlazy--;
  if (k->lazy_mv[i >> 6] & bit) k->nlazy_moving--;
  k->lazy_mv[i >> 6] &= ~bit;
}

/* Caught up to the state of step `done` and stepped from then on. */
static void lz_wake_up(kbody *b, unsigned done) {
  lz_catch_up(b, done);
  lz_drop(b);
  activate(b);
}

/* The first step in which a ghost in its state of step `from` may come
 * within reach of a body of this node: its disc's centre moves at most
 * (|v| + |w| |off|) dt a step (the arc's chord is shorter than the arc),
 * and the other bodies' centres stay in the own box. */
static unsigned lz_wake_of(const morsim__kin_scene *k, const kbody *b, unsigned from) {
  if (k->own_empty) return from + LAZY_NEVER;
  double c[2];
  centre(b, c);
  double dx = c[0] < k->own[0] ? k->own[0] - c[0] : c[0] > k->own[1] ? c[0] - k->own[1] : 0;
  double dy = c[1] < k->own[2] ? k->own[2] - c[1] : c[1] > k->own[3] ? c[1] - k->own[3] : 0;
  double room = hypot(dx, dy) - ((double)b->radius + 5.0 * k->max_radius + LAZY_PAD);
  if (!(room > 0)) return from;
  if (!b->dynamics || b->steps == 0) return from + LAZY_NEVER;
  double sp = ((hypot(b->vx, b->vy) + fabs(b->w) * hypot(b->off[0], b->off[1])) * k->lz_dt) * (1.0 + 1e-6) + 1e-9;
  double n = floor(room / sp);
  return from + (n < LAZY_NEVER ? (unsigned)n : LAZY_NEVER) + 1;
}

static void lz_sift_up(morsim__kin_scene *k, int i, struct lz_ent e) {
  unsigned base = (unsigned)k->nsteps;
  while (i > 0 && (int)(k->heap[(i - 1) / 2].wake - base) > (int)(e.wake - base)) {
    k->heap[i] = k->heap[(i - 1) / 2];
    i = (i - 1) / 2;
  }
  k->heap[i] = e;
}

/* Waits for step `wake` (the ghost's state is of step `done` or before). */
static void lz_push(morsim__kin_scene *k, unsigned wake, int index, unsigned done) {
  if (k->nheap == k->cap_heap && k->nheap > 2 * k->nlazy + 256) {
    /* Mostly stale (ghosts woken or given a record since): the rest kept,
     * heaped again in place (entry j is read before slot j is written). */
    int n = 0;
    for (int j = 0; j < k->nheap; j++) {
      struct lz_ent e = k->heap[j];
      if (is_lazy(k, e.index) && k->lz_wake[e.index] == e.wake) k->heap[n++] = e;
    }
    for (int j = 0; j < n; j++) lz_sift_up(k, j, k->heap[j]);
    k->nheap = n;
  }
  if (k->nheap == k->cap_heap) {
    int cap = k->cap_heap ? 2 * k->cap_heap : 256;
    struct lz_ent *h = realloc(k->heap, (size_t)cap * sizeof *h);
    if (!h) { /* cannot wait for it: stepped from now on */
      lz_wake_up(at(k, index), done);
      return;
    }
    k->heap = h;
    k->cap_heap = cap;
  }
  struct lz_ent e = {wake, index};
  lz_sift_up(k, k->nheap++, e);
}

static struct lz_ent lz_pop(morsim__kin_scene *k) {
  struct lz_ent top = k->heap[0], last = k->heap[--k->nheap];
  unsigned base = (unsigned)k->nsteps;
  int i = 0;
  for (;;) {
    int c = 2 * i + 1;
    if (c >= k->nheap) break;
    if (c + 1 < k->nheap && (int)(k->heap[c + 1].wake - base) < (int)(k->heap[c].wake - base)) c++;
    if ((int)(k->heap[c].wake - base) >= (int)(last.wake - base)) break;
    k->heap[i] = k->heap[c];
    i = c;
  }
  if (k->nheap) k->heap[i] = last;
  return top;
}

static void lz_own_box(morsim__kin_scene *k, unsigned done);

/* A ghost in its state of step `done` made lazy when it is far enough
 * (it is not stepped in step done + 1 then). */
static void lz_consider(kbody *b, unsigned done) {
  morsim__kin_scene *k = b->scene;
  if (!b->ghost || is_lazy(k, b->index) || lz_grow(k) < 0) return;
  if (!k->own_valid) lz_own_box(k, done);
  unsigned wake = lz_wake_of(k, b, done);
  if ((int)(wake - done) <= LAZY_MIN) return;
  int i = b->index;
  uint64_t bit = 1ull << (i & 63);
  k->lazy[i >> 6] |= bit;
  k->nlazy++;
  if (b->dynamics && b->steps != 0) {
    k->lazy_mv[i >> 6] |= bit;
    k->nlazy_moving++;
  }
  k->active[i >> 6] &= ~bit;
  k->lz_from[i] = done;
  k->lz_wake[i] = wake;
  lz_push(k, wake, i, done);
}

/* The box of the disc centres of every body that is not a ghost, and
 * every lazy ghost's wake against it; those that the new box makes due
 * are caught up to step `done` and stepped from then on. */
static void lz_own_box(morsim__kin_scene *k, unsigned done) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (int i = 0; i < k->n; i++) {
    const kbody *b = at(k, i);
    if (b->ghost) continue;
    double c[2];
    centre(b, c);
    x0 = c[0] < x0 ? c[0] : x0;
    x1 = c[0] > x1 ? c[0] : x1;
    y0 = c[1] < y0 ? c[1] : y0;
    y1 = c[1] > y1 ? c[1] : y1;
  }
  k->own_empty = !(x0 <= x1);
  double m = OWN_MARGIN + 0.05 * (x1 - x0 > y1 - y0 ? x1 - x0 : y1 - y0);
  k->own[0] = x0 - m;
  k->own[1] = x1 + m;
  k->own[2] = y0 - m;
  k->own[3] = y1 + m;
  k->own_valid = 1;
  k->nheap = 0;
  for (int wd = 0; wd * 64 < k->lz_cap; wd++)
    for (uint64_t bits = k->lazy[wd]; bits; bits &= bits - 1) {
      int i = wd * 64 + __builtin_ctzll(bits);
      kbody *b = at(k, i);
      unsigned wake = lz_wake_of(k, b, k->lz_from[i]); /* its fields: the state of lz_from */
      if ((int)(wake - done) <= 1) {
        lz_wake_up(b, done);
      } else {
        k->lz_wake[i] = wake;
        lz_push(k, wake, i, done);
      }
    }
}

/* Is a body that is not a ghost, in its pose now, inside the own box? */
static int in_own_box(const morsim__kin_scene *k, const kbody *b) {
  double c[2];
  centre(b, c);
  return !k->own_empty && c[0] >= k->own[0] && c[0] <= k->own[1] && c[1] >= k->own[2] && c[1] <= k->own[3];
}

/* At the start of step k->nsteps: the ghosts due in it, caught up and
 * stepped (or lazy again, with a later wake, when they are still far). */
static void lz_step_start(morsim__kin_scene *k, double dt) {
  unsigned done = (unsigned)(k->nsteps - 1);
  if (dt != k->lz_dt) { /* the steps owed were of the old dt */
    for (int wd = 0; wd * 64 < k->lz_cap; wd++)
      while (k->lazy[wd]) lz_wake_up(at(k, wd * 64 + __builtin_ctzll(k->lazy[wd])), done);
    k->nheap = 0;
    k->lz_dt = dt;
    return;
  }
  if (!k->own_valid) lz_own_box(k, done);
  while (k->nheap && (int)(k->heap[0].wake - (unsigned)k->nsteps) <= 0) {
    struct lz_ent e = lz_pop(k);
    if (!is_lazy(k, e.index) || k->lz_wake[e.index] != e.wake) continue; /* stale */
    kbody *b = at(k, e.index);
    lz_catch_up(b, done);
    unsigned wake = lz_wake_of(k, b, done);
    if ((int)(wake - done) > LAZY_MIN) {
      k->lz_wake[e.index] = wake;
      lz_push(k, wake, e.index, done);
    } else {
      lz_drop(b);
      activate(b);
    }
  }
}

/* After the step's motion, before its contacts: a moved body outside the
 * own box makes a new box (and wakes the ghosts it brings within reach). */
static void lz_check_moved(morsim__kin_scene *k) {
  if (!k->own_valid) return;
  for (int j = 0; j < k->nmoved; j++) {
    const kbody *b = at(k, k->moved[j]);
    if (!b->ghost && !in_own_box(k, b)) {
      if (k->nlazy) lz_own_box(k, (unsigned)k->nsteps);
      else k->own_valid = 0;
      return;
    }
  }
}

/* Accessors: a lazy ghost brought to the scene's step (still lazy). */
static kbody *fresh(const morsim__body *body) {
  kbody *b = K(body);
  if (is_lazy(b->scene, b->index)) lz_catch_up(b, (unsigned)b->scene->nsteps);
  return b;
}

/* ... and stepped from now on, before its state is changed. */
static kbody *eager(morsim__body *body) {
  kbody *b = K(body);
  if (is_lazy(b->scene, b->index)) lz_wake_up(b, (unsigned)b->scene->nsteps);
  return b;
}

int morsim__kin_step(morsim__kin_scene *k, double dt) {
  if (!k || k->n == 0) return 0;
  k->nsteps++;
  if (k->lz_cap) { /* a cluster's ghosts: those due now, stepped */
    if (k->nlazy) lz_step_start(k, dt);
    else k->lz_dt = dt;
  }
  for (int j = 0; j < k->nmoved; j++) at(k, k->moved[j])->moved = 0;
  if (k->nmoved) {
    size_t words = ((size_t)k->n + 63) / 64;
    memset(k->stepped, 0, words * sizeof *k->stepped);
    memset(k->pushed, 0, words * sizeof *k->pushed);
  }
  k->nmoved = 0;
  /* Index order, as every loop over the bodies: the contacts' outcome
   * depends on it, and it is the same on every run. */
  for (int wd = 0; wd * 64 < k->n; wd++) {
    for (uint64_t bits = k->active[wd]; bits; bits &= bits - 1) {
      int i = wd * 64 + __builtin_ctzll(bits);
      kbody *b = at(k, i);
      if (!b->dynamics || b->steps == 0) {
        k->active[wd] &= ~(1ull << (i & 63));
        continue;
      }
      if (b->steps < -1) { /* a ghost posed a step ahead of this node */
        b->steps++;
        continue;
      }
      integrate(b, dt);
      if (b->steps > 0) b->steps--;
      if (b->steps == 0) k->active[wd] &= ~(1ull << (i & 63));
      b->moved = 1;
      if (!b->ghost) k->stepped[wd] |= 1ull << (i & 63);
      k->moved[k->nmoved++] = i;
    }
  }
  if (!k->nmoved) {
    if (k->nlazy_moving) k->moves++; /* lazy ghosts moved, without a step */
    return 0;
  }
  k->moves++;
  if (k->lz_cap) lz_check_moved(k);
  int grid = k->n > 1 && grid_build(k) == 0;
  int statics = refresh_statics(k) == 0 && k->nstatics > 0;
  /* A ghost's contacts are its owner's (cluster: doc/cluster.md). */
  if (grid)
    for (int j = 0; j < k->nmoved; j++)
      if (!at(k, k->moved[j])->ghost) robot_contacts(k, at(k, k->moved[j]));
  for (int j = 0; j < k->nmoved; j++) {
    kbody *b = at(k, k->moved[j]);
    if (statics && !b->ghost) static_contacts(k, b);
    b->moved_at = k->moves;
  }
  return 0;
}

/* ----------------------------------------------------------- queries */

struct dxSpace *morsim__kin_query_space(morsim__kin_scene *k) {
  if (!k) return NULL;
  /* Nothing moved since the last query: every geom is where it should be
   * (ray and radius queries ask once per call). */
  if (k->space && k->n_geoms == k->n && k->posed_moves == k->moves) return k->space;
  /* Every geom posed where its body is now: lazy ghosts caught up. */
  for (int wd = 0; k->nlazy && wd * 64 < k->lz_cap; wd++)
    for (uint64_t bits = k->lazy[wd]; bits; bits &= bits - 1) lz_catch_up(at(k, wd * 64 + __builtin_ctzll(bits)), (unsigned)k->nsteps);
  if (!k->space) {
    k->space = dHashSpaceCreate(0);
    if (!k->space) return NULL;
    dSpaceSetCleanup(k->space, 1);
  }
  for (int i = 0; i < k->n; i++) {
    kbody *b = at(k, i);
    if (!b->geom) {
      if (b->shape == MORSIM__SHAPE_SPHERE) b->geom = dCreateSphere(k->space, b->half[0]);
      else if (b->shape == MORSIM__SHAPE_CYLINDER) b->geom = dCreateCylinder(k->space, b->half[0], 2 * b->half[2]);
      else b->geom = dCreateBox(k->space, 2 * b->half[0], 2 * b->half[1], 2 * b->half[2]);
      if (!b->geom) return NULL;
      dGeomSetData(b->geom, b);
      dGeomSetCategoryBits(b->geom, MORSIM__GEOM_KIN);
      dGeomSetCollideBits(b->geom, 0);
      b->posed = 0;
    }
    if (b->posed < b->moved_at || !b->posed) {
      pose_geom(b->geom, b);
      b->posed = k->moves ? k->moves : 1;
    }
  }
  /* The radius queries' grid (no grid: they test every geom). */
  size_t side = 8;
  while (side * side < (size_t)k->n * 2) side <<= 1;
  if (side != k->qside) {
    free(k->qhead);
    k->qhead = malloc(side * side * sizeof *k->qhead);
    k->qside = k->qhead ? side : 0;
  }
  if (k->qcap < k->n) {
    struct gnode *nd = realloc(k->qnode, (size_t)k->n * sizeof *nd);
    if (nd) {
      k->qnode = nd;
      k->qcap = k->n;
    }
  }
  if (k->qhead && k->qcap >= k->n) {
    k->qcell = 2.0 * k->max_radius > 1e-3 ? 2.0 * k->max_radius : 1e-3;
    memset(k->qhead, 0xff, k->qside * k->qside * sizeof *k->qhead);
    size_t m = k->qside - 1;
    for (int i = k->n - 1; i >= 0; i--) {
      const kbody *b = at(k, i);
      double c[2];
      centre(b, c);
      struct gnode *g = &k->qnode[i];
      g->x = c[0];
      g->y = c[1];
      g->r = b->radius;
      size_t q = ((size_t)(long)floor(c[1] / k->qcell) & m) * k->qside +
                 ((size_t)(long)floor(c[0] / k->qcell) & m);
      g->next = k->qhead[q];
      k->qhead[q] = i;
    }
  } else {
    k->qside = 0;
  }
  k->n_geoms = k->n;
  k->posed_moves = k->moves;
  return k->space;
}

int morsim__kin_query_near(morsim__kin_scene *k, const double p[3], double r, void *data,
                           void (*fn)(void *, struct dxGeom *, struct dxGeom *),
                           struct dxGeom *probe) {
  if (!k || !k->space || !k->qside || k->n_geoms != k->n || k->posed_moves != k->moves) return -1;
  double reach = r + k->max_radius;
  long x0 = (long)floor((p[0] - reach) / k->qcell), x1 = (long)floor((p[0] + reach) / k->qcell);
  long y0 = (long)floor((p[1] - reach) / k->qcell), y1 = (long)floor((p[1] + reach) / k->qcell);
  long side = (long)k->qside;
  /* A range as wide as the table visits each bucket once. */
  if (x1 - x0 + 1 >= side) x0 = 0, x1 = side - 1;
  if (y1 - y0 + 1 >= side) y0 = 0, y1 = side - 1;
  size_t m = k->qside - 1;
  for (long cy = y0; cy <= y1; cy++)
    for (long cx = x0; cx <= x1; cx++)
      for (int j = k->qhead[((size_t)cy & m) * k->qside + ((size_t)cx & m)]; j >= 0; j = k->qnode[j].next) {
        const struct gnode *g = &k->qnode[j];
        double dx = g->x - p[0], dy = g->y - p[1], lim = r + g->r;
        if (dx * dx + dy * dy > lim * lim) continue;
        fn(data, probe, at(k, j)->geom);
      }
  return 0;
}

void *morsim__kin_geom_owner(struct dxGeom *g) {
  const kbody *b = dGeomGetData(g);
  return b ? b->owner_obj : NULL;
}

/* ------------------------------------------------------- the body API */

void morsim__kin_get_xform(const morsim__body *body, morsim__xform *out) {
  const kbody *b = fresh(body);
  yaw_matrix(b, out->R);
  out->p[0] = b->x;
  out->p[1] = b->y;
  out->p[2] = b->z;
}

/* Moved other than by its step: before the next step, or in it. */
static void touched(kbody *b) {
  b->moved_at = ++b->scene->moves;
  b->touched_step = (unsigned)(b->scene->nsteps + 1);
}

int morsim__kin_set_xform(morsim__body *body, const morsim__xform *pose) {
  if (!morsim__physics_in_world(pose->p)) return -1;
  kbody *b = eager(body);
  b->x = pose->p[0];
  b->y = pose->p[1];
  b->z = pose->p[2];
  /* Its own yaw's rotation (a pose read and written back, a ghost posed
   * at the same heading): no atan2, and the yaw kept to the bit. */
  if (!(pose->R[0] == b->c && pose->R[3] == b->s && pose->R[8] == 1)) set_yaw(b, yaw_of(pose->R));
  touched(b);
  return 0;
}

int morsim__kin_awake(const morsim__body *body) {
  const kbody *b = fresh(body);
  return b->dynamics && b->steps != 0;
}

void morsim__kin_get_velocity(const morsim__body *body, double lin[3], double ang[3]) {
  const kbody *b = fresh(body);
  double c = b->c, s = b->s, on = b->dynamics && b->steps != 0;
  if (lin) {
    lin[0] = on * (c * b->vx - s * b->vy);
    lin[1] = on * (s * b->vx + c * b->vy);
    lin[2] = 0;
  }
  if (ang) {
    ang[0] = ang[1] = 0;
    ang[2] = on * b->w;
  }
}

static int can_move(const kbody *b) { return b->dynamics && !morsim__physics_suspended(b->scene->p); }

/* Does the body-frame (bx, by) give the world-frame (vx, vy) at heading
 * (c, s), computed as an actuator rotates a body-frame command (and as
 * morsim__kin_get_velocity gives it)? */
static int gives(double c, double s, double bx, double by, double vx, double vy) {
  return c * bx - s * by == vx && s * bx + c * by == vy;
}

/* A world-frame command into the body frame, planar. A command that the
 * body's last velocity gives exactly keeps it: an actuator repeating a
 * body-frame command through its world-frame rotation (motion_vw_diff at
 * every tick; morsim__robot_apply_speed's actuators, MotionVW among them,
 * give theirs in the body frame: morsim__body_drive_local) then drives at exactly the same velocity every step, which a
 * cluster's prediction of the robot relies on (doc/cluster.md).
 * Otherwise the inverse rotation, or its neighbour (one unit in the last
 * place either way) that gives the command exactly: the actuator's own
 * body-frame command, which then stays. A part not given (NULL) is kept
 * while the body moves, 0 at rest. */
static void command(kbody *b, const double lin[3], const double ang[3]) {
  double c = b->c, s = b->s, ox = b->vx, oy = b->vy;
  if (b->steps == 0) b->vx = b->vy = b->w = 0;
  if (lin) {
    double vx = clampv(lin[0], MAX_SPEED), vy = clampv(lin[1], MAX_SPEED);
    if (gives(c, s, ox, oy, vx, vy)) {
      b->vx = ox;
      b->vy = oy;
    } else {
      double bx = c * vx + s * vy, by = -s * vx + c * vy;
      if (!gives(c, s, bx, by, vx, vy) && isfinite(bx) && isfinite(by)) {
        const double xs[3] = {bx, nextafter(bx, INFINITY), nextafter(bx, -INFINITY)};
        const double ys[3] = {by, nextafter(by, INFINITY), nextafter(by, -INFINITY)};
        for (int n = 1; n < 9; n++)
          if (gives(c, s, xs[n % 3], ys[n / 3], vx, vy)) {
            bx = xs[n % 3];
            by = ys[n / 3];
            break;
          }
      }
      b->vx = bx;
      b->vy = by;
    }
  }
  if (ang) b->w = clampv(ang[2], MAX_SPIN);
}

void morsim__kin_set_velocity(morsim__body *body, const double lin[3], const double ang[3]) {
  kbody *b = eager(body);
  if (!can_move(b)) return;
  command(b, lin, ang);
  b->steps = (b->vx != 0 || b->vy != 0 || b->w != 0) ? -1 : 0;
  activate(b);
}

void morsim__kin_drive(morsim__body *body, const double lin[3], const double ang[3], int steps) {
  kbody *b = eager(body);
  if (!can_move(b)) return;
  command(b, lin, ang);
  b->steps = (b->vx != 0 || b->vy != 0 || b->w != 0) ? (steps > 1 ? steps : 1) : 0;
  activate(b);
}

/* physics.h: the command in the body's frame is what the body keeps (a
 * level body's yaw rate is the command's about z; its vertical parts and
 * rates about x and y are dropped, as a world-frame command's are). */
int morsim__body_drive_local(morsim__body *body, const double lin[3], const double ang[3], int steps) {
  if (!morsim__body_is_kinematic(body)) return -1;
  kbody *b = eager(body);
  if (!can_move(b)) return 0;
  b->vx = clampv(lin[0], MAX_SPEED);
  b->vy = clampv(lin[1], MAX_SPEED);
  b->w = clampv(ang[2], MAX_SPIN);
  b->steps = (b->vx != 0 || b->vy != 0 || b->w != 0) ? (steps > 1 ? steps : 1) : 0;
  activate(b);
  return 0;
}

int morsim__body_level_pose(const morsim__body *body, double p[3], double *c, double *s) {
  if (!morsim__body_is_kinematic(body)) return -1;
  const kbody *b = fresh(body);
  p[0] = b->x;
  p[1] = b->y;
  p[2] = b->z;
  *c = b->c;
  *s = b->s;
  return 0;
}

void morsim__kin_hold(morsim__body *body) {
  kbody *b = eager(body);
  b->vx = b->vy = b->w = 0;
  b->steps = 0;
}

void morsim__kin_reset(morsim__body *body) {
  kbody *b = eager(body);
  b->x = b->sx;
  b->y = b->sy;
  b->z = b->sz;
  set_yaw(b, b->syaw);
  morsim__kin_hold(body);
  touched(b);
}

void morsim__kin_set_dynamics(morsim__body *body, int enabled) {
  kbody *b = eager(body);
  b->dynamics = enabled != 0;
  morsim__kin_hold(body);
}

void morsim__kin_set_mass(morsim__body *body, double mass) {
  if (mass > 0 && isfinite(mass)) K(body)->mass = mass;
}

double morsim__kin_mass(const morsim__body *body) { return K(body)->mass; }

void morsim__kin_inertia(const morsim__body *body, double I[9]) {
  const kbody *b = K(body);
  double m = b->mass, x = 2.0 * b->half[0], y = 2.0 * b->half[1], z = 2.0 * b->half[2];
  for (int i = 0; i < 9; i++) I[i] = 0;
  if (b->shape == MORSIM__SHAPE_SPHERE) {
    I[0] = I[4] = I[8] = 0.4 * m * b->half[0] * b->half[0];
  } else if (b->shape == MORSIM__SHAPE_CYLINDER) {
    double r2 = (double)b->half[0] * b->half[0], l = z;
    I[0] = I[4] = m * (0.25 * r2 + l * l / 12.0);
    I[8] = 0.5 * m * r2;
  } else {
    I[0] = m / 12.0 * (y * y + z * z);
    I[4] = m / 12.0 * (x * x + z * z);
    I[8] = m / 12.0 * (x * x + y * y);
  }
}

void morsim__kin_set_owner(morsim__body *body, void *owner) { K(body)->owner_obj = owner; }
void *morsim__kin_owner(const morsim__body *body) { return K(body)->owner_obj; }

/* ------------------------------------------------ a cluster's mirror */

int morsim__body_motion_state(const morsim__body *body, morsim__motion_state *out, unsigned long *step, int *pure) {
  if (!morsim__body_is_kinematic(body)) return -1;
  const kbody *b = fresh(body);
  const morsim__kin_scene *k = b->scene;
  out->p[0] = b->x;
  out->p[1] = b->y;
  out->p[2] = b->z;
  out->yaw = b->yaw;
  out->c = b->c;
  out->s = b->s;
  /* Moved in the last step (the flag lasts until the next): by vx, vy, w. */
  int stepped = b->moved && !b->ghost;
  out->v[0] = stepped ? b->vx : 0.0;
  out->v[1] = stepped ? b->vy : 0.0;
  out->v[2] = stepped ? b->w : 0.0;
  *step = k->nsteps;
  *pure = stepped && b->touched_step != (unsigned)k->nsteps && b->touched_step != (unsigned)(k->nsteps + 1);
  return 0;
}

void morsim__motion_state_advance(morsim__motion_state *st, double dt) {
  if (st->v[0] == 0 && st->v[1] == 0 && st->v[2] == 0) return; /* at rest: not stepped either */
  arc(&st->p[0], &st->p[1], &st->yaw, &st->c, &st->s, st->v[0], st->v[1], st->v[2], dt);
}

int morsim__body_set_ghost_motion(morsim__body *body, const morsim__motion_state *st, long lag, double dt) {
  if (!morsim__body_is_kinematic(body)) return -1;
  if (!morsim__physics_in_world(st->p) || !isfinite(st->yaw) || !(fabs(st->c) <= 1) || !(fabs(st->s) <= 1))
    return -1;
  kbody *b = K(body);
  /* The record replaces the state: whatever a lazy ghost owed is moot. */
  if (is_lazy(b->scene, b->index)) lz_drop(b);
  if (b->scene->lz_dt == 0) b->scene->lz_dt = dt;
  morsim__motion_state now = *st;
  for (int i = 0; i < 3; i++) now.v[i] = clampv(now.v[i], i < 2 ? MAX_SPEED : MAX_SPIN);
  /* A state of a tick this node has passed already: on to this tick. */
  for (long n = lag; n < 0; n++) morsim__motion_state_advance(&now, dt);
  b->ghost = 1;
  b->x = now.p[0];
  b->y = now.p[1];
  b->z = now.p[2];
  b->yaw = now.yaw;
  b->c = now.c;
  b->s = now.s;
  b->vx = now.v[0];
  b->vy = now.v[1];
  b->w = now.v[2];
  b->steps = (b->vx != 0 || b->vy != 0 || b->w != 0) ? (lag > 0 ? -1 - (int)lag : -1) : 0;
  if (b->steps) b->scene->active[b->index >> 6] |= 1ull << (b->index & 63);
  touched(b);
  lz_consider(b, (unsigned)b->scene->nsteps); /* far from this node's bodies: not stepped until needed */
  return 0;
}
