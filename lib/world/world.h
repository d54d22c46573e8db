/*
 * The world: configuration, the objects (robots and components), the
 * physics scene, simulated time and the tick. It does no I/O itself; the
 * net layer installs `io` hooks to carry answers and stream lines, and the
 * services layer keeps pending async requests on it.
 */
#ifndef MORSIM_WORLD_WORLD_H
#define MORSIM_WORLD_WORLD_H

#include <stdint.h>

#include "components/component.h"
#include "core/buf.h"
#include "morsim/morsim.h"
#include "physics/physics.h"
#include "proto/request.h"
#include "world/camera.h"
#include "world/cluster.h"

struct morsim__net;
struct morsim__pending;
struct morsim__fleet;
struct morsim__cluster;

/* What the world needs from whoever carries its bytes (net/). */
typedef struct morsim__io {
  void *ctx;
  /* One complete answer line for connection `conn` (dropped if gone). */
  void (*reply)(void *ctx, uint64_t conn, const char *line, size_t len);
  /* Does the component's stream have readers worth encoding for? */
  int (*stream_wanted)(void *ctx, morsim__object *o);
  /* One encoded stream line (with '\n') for every reader of `o`. */
  void (*publish)(void *ctx, morsim__object *o, const char *line, size_t len);
  /* The time strategy or scale changed: plan the next ticks anew. */
  void (*retime)(void *ctx);
  /* Every log line the world emits (the live view's foxglove.Log); may be NULL. */
  void (*log)(void *ctx, int level, const char *msg);
  /* Fleets (world/fleet.h): does the fleet's aggregate sensor stream have
   * readers, and its line (with '\n') for each of them. May be NULL. */
  int (*fleet_wanted)(void *ctx, struct morsim__fleet *f);
  void (*fleet_publish)(void *ctx, struct morsim__fleet *f, const char *line, size_t len);
} morsim__io;

/* Tick statistics for `time statistics`. */
typedef struct morsim__stats {
  uint64_t n;
  double mean, m2;       /* real seconds between ticks (Welford) */
  double last_wall;      /* monotonic seconds of the previous tick */
  /* Simulated seconds per wall second over the last window (net/ measures
   * it while it drives the world; 0 until the first window closes). */
  double real_time_factor;
  /* MORSE's frames per second (core/morse_time.py, Best Effort): ticks
   * counted in windows of a little over one wall second, and the mean and
   * variance of those counts (Welford) */
  double fps_window_start;
  uint64_t fps_frames, fps_n;
  double fps_mean, fps_m2;
  /* Opt-in per-phase accounting (bench/scale), off unless `phases` is set:
   * the thread CPU nanoseconds the ticks spent running actuators and
   * sensors (MORSIM__PHASE_COMPONENTS, their stream lines' encoding and
   * hand-over excluded), stepping physics (_PHYSICS) and encoding and
   * handing over stream lines (_STREAMS: the sensor phase's CPU times the
   * share of its monotonic time spent on them and on fleets' lines,
   * `stream_wall_ns` being this tick's). `phase_cpu_ns` is the thread's CPU clock when tick
   * `phase_tick`'s accounting ended; another thread reads them all
   * consistently while `phase_seq` is even and unchanged (a seqlock). Costs
   * four thread CPU clock reads a tick and two monotonic ones per stream
   * line. */
  int phases;
  uint64_t phase_ns[3], stream_wall_ns, phase_seq, phase_tick, phase_cpu_ns;
} morsim__stats;
enum { MORSIM__PHASE_PHYSICS, MORSIM__PHASE_COMPONENTS, MORSIM__PHASE_STREAMS };

struct morsim_world {
  /* configuration */
  double tick_rate;
  int time_strategy;
  double time_scale;
  char bind_address[64];
  int service_port_cfg;
  int time_sync;
  int sync_port_cfg;
  int view_port_cfg;      /* the Foxglove WebSocket view (net/view.c): -1 off, 0 any port */
  int relative_time;
  char environment[128];
  struct cJSON *env_props;  /* the environment's properties from the scene, or NULL */
  morsim__geo_origin geo;   /* read from them */
  double gravity;
  morsim__camera camera;    /* MORSE's CameraFP (world/camera.h) */
  int max_connections;
  size_t memory_budget;  /* bytes of queued output + partial input, all connections */
  uint64_t seed;
  int kinematic;  /* morsim_world_set_kinematic: every ground robot is kinematic */
  morsim__cluster_cfg cluster; /* world/cluster.h: this node and who owns what */
  int log_level;
  morsim_log_fn log_fn;
  void *log_ud;
  morsim_progress_fn progress_fn; /* net/progress.c calls it on a wall-clock timer */
  void *progress_ud;
  double progress_interval;       /* s */

  /* objects, in creation order; robots before their components */
  morsim__object **objects;
  int nobjects, cap_objects;
  /* Robots' builder poses until the build: a robot with a body has its
   * `local` in these chunks (api/world_api.c, morsim__world_local_slot),
   * which the build frees once the bodies have their poses (issue 13: 96
   * B less in every robot); NULL once built. */
  morsim__xform **local_pool;
  int nlocal_pool, local_pool_used;
  /* Name -> object (world.c): open addressing with linear probing, a power
   * of two of slots, at most 60 % of them used. */
  struct morsim__name_slot *names;
  size_t cap_names;
  /* Passive objects and zones (world/passive.h), in scene order. */
  struct morsim__passive **passives;
  int npassives, cap_passives;
  /* The actuators and the sensors, in creation order, listed by
   * morsim__world_build: a tick walks these, not every object. */
  morsim__object **ticked;
  int nactuators, nsensors; /* ticked[0, nactuators), then the sensors */
  /* Fleets (world/fleet.h, a morsim extension), in scene order. */
  struct morsim__fleet **fleets;
  int nfleets, cap_fleets;

  /* state */
  int started;
  int quit_requested;
  int in_manual_step;    /* morsim_world_step: no I/O */
  double epoch;          /* Unix time at start, 0 with relative time */
  uint64_t ticks;
  morsim__physics *physics;
  struct morsim__query *query; /* scene queries on `physics` (the components' ctx.scene) */
  morsim__stats stats;
  struct morsim__pending *pending; /* services/: async requests in flight */
  morsim__buf scratch;   /* per-tick encode buffer */
  morsim__buf errmsg;
  morsim__io io;
  morsim__complete_fn complete; /* services/' completion of async requests (api/ wires it) */
  void (*after_tick)(struct morsim_world *w); /* services/' alarms, end of every tick (api/ wires it) */
  struct morsim__net *net;
  struct morsim__record *record; /* world/record.h: MCAP recording, or NULL */
  struct morsim__cluster *cluster_rt; /* lib/cluster/: the DDS side of a clustered world, or NULL */
  morsim__cluster_status *cluster_status; /* kept by lib/cluster/ while it runs, or NULL */
  /* services/' hook for requests that may concern other nodes (lib/cluster/
   * installs it): a call to a remote component `obj` is sent to its owner; a
   * cancel (obj NULL) follows its request; a call to a pseudo-component (obj
   * NULL) may go to the owner of the robot it names, or to every node as
   * well. Returns 1 when it took the request (the answer comes later
   * through io.reply, or is in `out` now), 0 when it is handled here too. */
  int (*forward)(struct morsim_world *w, uint64_t conn, const morsim__request *r,
                 morsim__object *obj, morsim__buf *out);
  /* Fleets across nodes (lib/cluster/fleet.c installs them, NULL outside a
   * cluster): does another node read fleet f's sensor side (then this
   * node's members' records of the tick go to fleet_share, as
   * morsim__fleet_encode_own writes them), and fleet_remote sets
   * f->remote_rec for the line of this tick. */
  int (*fleet_shared)(struct morsim_world *w, struct morsim__fleet *f);
  void (*fleet_share)(struct morsim_world *w, struct morsim__fleet *f, const char *records, size_t len);
  void (*fleet_remote)(struct morsim_world *w, struct morsim__fleet *f);
  void *attach_loop;     /* the host's uv_loop_t while morsim_world_attach starts */
};

typedef struct morsim_world morsim_world;

/* Simulated seconds since start; `time now` adds the epoch. */
static inline double morsim__world_time(const morsim_world *w) {
  return (double)w->ticks / w->tick_rate;
}
static inline double morsim__world_now(const morsim_world *w) {
  return w->epoch + morsim__world_time(w);
}

/* The context handed to components for the current tick. */
/* The passive objects' hooks of every context (passive.c). */
extern const morsim__passive_ops morsim__world_passive_ops;

/* The components' zones hook (morsim__ctx.zones_at, passive.c). */
int morsim__world_zones_hook(const morsim_world *w, const double point[3], const char *type);

/* The components' log hook (morsim__ctx.log). */
static inline void morsim__world_log_hook(struct morsim_world *w, int level, const char *msg) {
  morsim__log(w, level, "%s", msg);
}

static inline morsim__ctx morsim__world_ctx(const morsim_world *w) {
  morsim__ctx ctx = {(morsim_world *)w, morsim__world_now(w), 1.0 / w->tick_rate, w->ticks,
                     w->complete, w->query, &w->geo, w->env_props, &morsim__world_passive_ops,
                     morsim__world_zones_hook, morsim__world_log_hook, w->gravity};
  return ctx;
}

/* Sets the world's error message; returns `err` for tail calls. */
int morsim__world_fail(morsim_world *w, int err, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Time configuration, allowed at any time (the `time` services change it
 * while the world runs). MORSIM_EINVAL / MORSIM_ERANGE without a message:
 * callers say what was wrong in their own words. */
int morsim__world_set_time_strategy(morsim_world *w, int strategy);
int morsim__world_set_time_scale(morsim_world *w, double scale);
#define MORSIM__TIME_SCALE_MIN 0.001
#define MORSIM__TIME_SCALE_MAX 1000.0

/* Keeps a copy of the environment's properties (a JSON object, or NULL to
 * forget them) and reads the geodetic origin from them. MORSIM_ERANGE when
 * longitude, latitude, altitude or angle_against_north is not a finite
 * number in range (the message says which), MORSIM_ENOMEM. */
int morsim__world_set_env_properties(morsim_world *w, const struct cJSON *props);

/* An object owned by another node of the cluster (world/cluster.h). */
static inline int morsim__object_remote(const morsim_world *w, const morsim__object *o) {
  return w->cluster.owner && w->cluster.owner[o->index] != w->cluster.self;
}

/* The state a type's objects get: a robot's is at least a
 * morsim__robot_state. */
static inline size_t morsim__object_state_size(const morsim__type *t) {
  if (t->kind == MORSIM_KIND_ROBOT && t->state_size < sizeof(morsim__robot_state))
    return sizeof(morsim__robot_state);
  return t->state_size;
}
/* api/world_api.c makes an object, its state and its name one block, in
 * that order (the state at this offset): no malloc header and rounding
 * for each of them. */
#define MORSIM__OBJECT_STATE_AT ((sizeof(morsim__object) + 15) & ~(size_t)15)
/* Is `p` (its state or its name) inside `o`'s own block? */
static inline int morsim__object_holds(const morsim__object *o, const void *p) {
  const char *state = (const char *)o + MORSIM__OBJECT_STATE_AT;
  return p && o->type &&
         ((const char *)p == state || (const char *)p == state + morsim__object_state_size(o->type));
}
/* Frees one object (not yet built into physics). */
void morsim__object_free(morsim__object *o);
/* Appends `o` (its name not in use yet) to the objects and the name table,
 * setting o->index. MORSIM_ENOMEM (and nothing added) when out of memory. */
int morsim__world_add(morsim_world *w, morsim__object *o);
/* Drops every object from index `n` on (a failed scene load, teardown);
 * at 0 the name table's memory goes too. */
void morsim__world_truncate(morsim_world *w, int n);

/* The object with exactly this name (`len` bytes, which may hold NULs:
 * such a name matches nothing), or NULL. Constant time on average. */
morsim__object *morsim__world_find(const morsim_world *w, const char *name);
morsim__object *morsim__world_findn(const morsim_world *w, const char *name, size_t len);
/* How many slots a lookup of that name looks at (tests: lookups stay
 * short however many objects there are). */
int morsim__world_probes(const morsim_world *w, const char *name, size_t len);

/* Builds physics bodies and runs component init (morsim_world_start's
 * simulation half; net binds the ports). */
int morsim__world_build(morsim_world *w);
/* A slot of the pool above for a robot's `local` (NULL when out of
 * memory), and the pool freed: every robot with a body gets a NULL
 * `local` (nothing reads it once its body is built). */
morsim__xform *morsim__world_local_slot(morsim_world *w);
void morsim__world_local_pool_free(morsim_world *w);

/* The whole tick: actuators, physics, clock, sensors, then the after_tick
 * hook (services/' alarms). No I/O beyond the io hooks. Every way of
 * running calls this and only this. */
void morsim__world_tick(morsim_world *w);

/* Mean and variance of the real seconds between recent ticks. */
void morsim__world_tick_stats(const morsim_world *w, double *mean, double *variance);
/* The mean and variance of the ticks counted per wall second (0 and 0
 * before a window has closed; the variance 0 with one window). */
void morsim__world_fps_stats(const morsim_world *w, double *mean, double *variance);

#endif
