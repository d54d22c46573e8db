#include "world/world.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "components/modifier.h"
#include "world/fleet.h"
#include "world/passive.h"
#include "world/record.h"


static const char *level_names[] = {"ERROR", "WARNING", "INFO", "DEBUG"};

void morsim__log(morsim_world *w, int level, const char *fmt, ...) {
  if (!w || level > w->log_level) return;
  char msg[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  if (w->io.log) w->io.log(w->io.ctx, level, msg);
  if (MORSIM__RECORDING(w)) morsim__record_log(w, level, msg);
  if (w->log_fn) {
    w->log_fn(w->log_ud, level, msg);
  } else {
    fprintf(stderr, "[morsim][%s] %s\n", level_names[level < 0 ? 0 : (level > 3 ? 3 : level)], msg);
  }
}

int morsim__world_fail(morsim_world *w, int err, const char *fmt, ...) {
  morsim__buf_clear(&w->errmsg);
  va_list ap;
  va_start(ap, fmt);
  morsim__buf_vprintf(&w->errmsg, fmt, ap);
  va_end(ap);
  return err;
}

void morsim__object_free(morsim__object *o) {
  if (!o) return;
  if (o->type && o->type->kind == MORSIM_KIND_ROBOT && o->state)
    free(((morsim__robot_state *)o->state)->start);
  /* add_object (api/world_api.c) makes the object, its state and its name
   * one block: only those put elsewhere are freed apart. */
  free(o->local); /* its own (a robot's in the world's pool is NULL here) */
  free(o->rng);
  if (!morsim__object_holds(o, o->name)) free(o->name);
  if (!morsim__object_holds(o, o->state)) free(o->state);
  morsim__object_free_modifiers(o);
  if (o->command) morsim__buf_free(o->command);
  free(o->command);
  if (o->cold) cJSON_Delete(o->cold->game_props);
  free(o->cold);
  free(o);
}

/* ------------------------------------------------------- name table */

/* 8 bytes: a table of 300,000 names is 8 MiB, not 16. */
struct morsim__name_slot {
  uint32_t hash; /* the name's hash, its low 32 bits (they pick the slot) */
  uint32_t ref;  /* the object's index in w->objects + 1; 0: free */
};

static morsim__object *slot_object(const morsim_world *w, const struct morsim__name_slot *s) {
  return w->objects[s->ref - 1];
}

/* FNV-1a, then a 64-bit finaliser (splitmix64's) so that the low bits,
 * which pick the slot, depend on every byte. */
static uint64_t name_hash(const char *name, size_t len) {
  uint64_t h = 0xcbf29ce484222325u;
  for (size_t i = 0; i < len; i++) {
    h ^= (unsigned char)name[i];
    h *= 0x100000001b3u;
  }
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9u;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebu;
  h ^= h >> 31;
  return h;
}

/* The slot holding that name, or the free slot where the probe ended;
 * `probes` counts the slots looked at. */
static size_t name_slot(const morsim_world *w, const char *name, size_t len, uint64_t h,
                        int *probes) {
  size_t mask = w->cap_names - 1, i = (size_t)(uint32_t)h & mask; /* as the slot keeps it */
  int n = 1;
  for (;; i = (i + 1) & mask, n++) {
    const struct morsim__name_slot *s = &w->names[i];
    /* `name` may hold NUL bytes (it comes off the wire): lengths first. */
    if (!s->ref) break;
    if (s->hash != (uint32_t)h) continue;
    const char *have = slot_object(w, s)->name;
    if (strlen(have) == len && memcmp(have, name, len) == 0) break;
  }
  if (probes) *probes = n;
  return i;
}

static void name_put(morsim_world *w, morsim__object *o) {
  uint64_t h = name_hash(o->name, strlen(o->name));
  size_t mask = w->cap_names - 1, i = (size_t)(uint32_t)h & mask;
  while (w->names[i].ref) i = (i + 1) & mask;
  w->names[i].hash = (uint32_t)h;
  w->names[i].ref = (uint32_t)o->index + 1;
}

/* Removes `o` and shifts back the entries after it that would otherwise
 * no longer be found (deletion without tombstones). */
static void name_remove(morsim_world *w, const morsim__object *o) {
  size_t len = strlen(o->name);
  size_t mask = w->cap_names - 1, hole = name_slot(w, o->name, len, name_hash(o->name, len), NULL);
  if (w->names[hole].ref != (uint32_t)o->index + 1) return;
  w->names[hole].ref = 0;
  for (size_t j = (hole + 1) & mask; w->names[j].ref; j = (j + 1) & mask) {
    size_t home = (size_t)w->names[j].hash & mask;
    /* j's entry may move to the hole unless its home lies in (hole, j]. */
    int stays = hole <= j ? (hole < home && home <= j) : (hole < home || home <= j);
    if (stays) continue;
    w->names[hole] = w->names[j];
    w->names[j].ref = 0;
    hole = j;
  }
}

/* Room for one more name with at most 60 % of the slots used (a lookup
 * looks at 1.75 slots on average then; 300,000 names fit 2^19 slots, 4 MiB,
 * not 8): doubles and rehashes. */
static int name_reserve(morsim_world *w) {
  if (((size_t)w->nobjects + 1) * 5 <= w->cap_names * 3) return 0;
  size_t cap = w->cap_names ? w->cap_names * 2 : 32;
  struct morsim__name_slot *slots = calloc(cap, sizeof *slots);
  if (!slots) return MORSIM_ENOMEM;
  free(w->names);
  w->names = slots;
  w->cap_names = cap;
  for (int i = 0; i < w->nobjects; i++) name_put(w, w->objects[i]);
  return 0;
}

int morsim__world_add(morsim_world *w, morsim__object *o) {
  if (w->nobjects == w->cap_objects) {
    int cap = w->cap_objects ? w->cap_objects * 2 : 16;
    morsim__object **objs = realloc(w->objects, sizeof *objs * (size_t)cap);
    if (!objs) return MORSIM_ENOMEM;
    w->objects = objs;
    w->cap_objects = cap;
  }
  if (name_reserve(w) < 0) return MORSIM_ENOMEM;
  o->index = w->nobjects;
  w->objects[w->nobjects++] = o;
  name_put(w, o);
  return 0;
}

/* Does `o` have its `local` in the world's pool (a robot with a body,
 * before the build)? */
static int local_pooled(const morsim_world *w, const morsim__object *o) {
  return w->local_pool && o->type->kind == MORSIM_KIND_ROBOT && !o->type->robot->no_body;
}

/* Chunks of 64, 128, ... up to 8,192 poses (768 KiB: a large one is
 * mmap'd and goes back to the system when freed). */
static int local_chunk_size(int k) { return 64 << (k < 7 ? k : 7); }

morsim__xform *morsim__world_local_slot(morsim_world *w) {
  if (!w->nlocal_pool || w->local_pool_used == local_chunk_size(w->nlocal_pool - 1)) {
    morsim__xform **pool = realloc(w->local_pool, ((size_t)w->nlocal_pool + 1) * sizeof *pool);
    if (!pool) return NULL;
    w->local_pool = pool;
    if (!(pool[w->nlocal_pool] = malloc((size_t)local_chunk_size(w->nlocal_pool) * sizeof **pool)))
      return NULL;
    w->nlocal_pool++;
    w->local_pool_used = 0;
  }
  return &w->local_pool[w->nlocal_pool - 1][w->local_pool_used++];
}

void morsim__world_local_pool_free(morsim_world *w) {
  if (!w->local_pool) return;
  for (int i = 0; i < w->nobjects; i++)
    if (local_pooled(w, w->objects[i])) w->objects[i]->local = NULL;
  for (int i = 0; i < w->nlocal_pool; i++) free(w->local_pool[i]);
  free(w->local_pool);
  w->local_pool = NULL;
  w->nlocal_pool = w->local_pool_used = 0;
}

void morsim__world_truncate(morsim_world *w, int n) {
  while (w->nobjects > n) {
    morsim__object *o = w->objects[--w->nobjects];
    name_remove(w, o);
    if (local_pooled(w, o)) o->local = NULL; /* the pool's slot: not freed apart */
    morsim__object_free(o);
  }
  if (w->nobjects == 0) {
    morsim__world_local_pool_free(w);
    free(w->names);
    w->names = NULL;
    w->cap_names = 0;
    free(w->ticked);
    w->ticked = NULL;
    w->nactuators = w->nsensors = 0;
  }
}

morsim__object *morsim__world_findn(const morsim_world *w, const char *name, size_t len) {
  if (!w->cap_names) return NULL;
  const struct morsim__name_slot *s = &w->names[name_slot(w, name, len, name_hash(name, len), NULL)];
  return s->ref ? slot_object(w, s) : NULL;
}

morsim__object *morsim__world_find(const morsim_world *w, const char *name) {
  return morsim__world_findn(w, name, strlen(name));
}

int morsim__world_probes(const morsim_world *w, const char *name, size_t len) {
  int probes = 0;
  if (w->cap_names) name_slot(w, name, len, name_hash(name, len), &probes);
  return probes;
}

/* ------------------------------------------------------------ objects */

int morsim__world_build(morsim_world *w) {
  int assigned = morsim__cluster_assign(w); /* world/cluster.h: who owns what */
  if (assigned < 0) return assigned;
  int robots = 0;
  for (int i = 0; i < w->nobjects; i++) robots += w->objects[i]->type->kind == MORSIM_KIND_ROBOT;
  w->physics = morsim__physics_new(w->gravity, (unsigned long)w->seed, robots + w->npassives);
  if (!w->physics) return morsim__world_fail(w, MORSIM_ENOMEM, "cannot create the physics scene");
  for (int i = 0; i < w->nobjects; i++) {
    morsim__object *o = w->objects[i];
    if (o->type->kind != MORSIM_KIND_ROBOT) continue;
    if (o->type->robot->no_body) { /* FakeRobot: its builder pose is its pose */
      morsim__robot_state *rs = morsim__object_robot_state(o);
      if (!rs->start && !(rs->start = malloc(sizeof *rs->start)))
        return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
      *rs->start = *morsim__object_local(o);
      continue;
    }
    /* The model's shape, the robot's properties (its defaults or the
     * scene's values). */
    const morsim__robot_state *rs = morsim__object_robot_state(o);
    morsim__body_desc desc = o->type->robot->body;
    desc.mass = rs->mass;
    desc.friction = rs->friction;
    desc.no_gravity = rs->no_gravity;
    desc.ground_robot = rs->ground_robot;
    desc.kinematic = rs->kinematic || (w->kinematic && rs->ground_robot);
    /* Another node's robot: a ghost the cluster layer poses, which the
     * scene queries see and nothing here drives; of a dynamic robot, an
     * ODE kinematic body that this node's dynamic robots collide with. */
    desc.ghost = morsim__object_remote(w, o);
    o->body = morsim__physics_add_body(w->physics, &desc, morsim__object_local(o));
    if (!o->body) return morsim__world_fail(w, MORSIM_ENOMEM, "cannot create body for %s", o->name);
    morsim__body_set_owner(o->body, morsim__object_entity(o)); /* what a ray cast reports it hit */
  }
  morsim__world_local_pool_free(w); /* the bodies have their poses */
  /* The tick's lists (kinds are fixed once built). */
  free(w->ticked);
  w->ticked = malloc(((size_t)w->nobjects + 1) * sizeof *w->ticked);
  if (!w->ticked) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  w->nactuators = w->nsensors = 0;
  /* Another node's components tick there, not here. */
  for (int i = 0; i < w->nobjects; i++)
    if (w->objects[i]->type->kind == MORSIM_KIND_ACTUATOR && !morsim__object_remote(w, w->objects[i]))
      w->ticked[w->nactuators++] = w->objects[i];
  for (int i = 0; i < w->nobjects; i++)
    if (w->objects[i]->type->kind == MORSIM_KIND_SENSOR && !morsim__object_remote(w, w->objects[i]))
      w->ticked[w->nactuators + w->nsensors++] = w->objects[i];
  int built = morsim__passives_build(w);
  if (built < 0) return built;
  w->query = morsim__query_new(w->physics, MORSIM__QUERY_DEFAULT);
  if (!w->query) return morsim__world_fail(w, MORSIM_ENOMEM, "cannot create the scene queries");
  morsim__ctx ctx = morsim__world_ctx(w);
  for (int i = 0; i < w->nobjects; i++) {
    morsim__object *o = w->objects[i];
    if (o->rng) morsim__rng_seed(o->rng, w->seed, o->name); /* objects with modifiers */
    if (o->type->init) {
      int rc = o->type->init(o, &ctx);
      if (rc < 0) return morsim__world_fail(w, rc, "component %s failed to initialise", o->name);
    }
  }
  return 0;
}

static int geo_number(morsim_world *w, const cJSON *props, const char *key, double lo, double hi,
                      double *out) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(props, key);
  if (!v) return 0;
  if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble) || v->valuedouble < lo || v->valuedouble > hi)
    return morsim__world_fail(w, MORSIM_ERANGE, "environment property '%s' must be a number from %g to %g",
                              key, lo, hi);
  *out = v->valuedouble;
  return 1;
}

int morsim__world_set_env_properties(morsim_world *w, const cJSON *props) {
  morsim__geo_origin geo = {0, 0, 0, 0, 0};
  cJSON *copy = NULL;
  if (props) {
    int lon, lat, rc;
    if ((lon = geo_number(w, props, "longitude", -180, 180, &geo.longitude)) < 0) return lon;
    if ((lat = geo_number(w, props, "latitude", -90, 90, &geo.latitude)) < 0) return lat;
    if ((rc = geo_number(w, props, "altitude", -1e5, 1e5, &geo.altitude)) < 0) return rc;
    if ((rc = geo_number(w, props, "angle_against_north", -360, 360, &geo.angle_against_north)) < 0)
      return rc;
    geo.set = lon && lat;
    copy = cJSON_Duplicate(props, 1);
    if (!copy) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory for the environment's properties");
  }
  cJSON_Delete(w->env_props);
  w->env_props = copy;
  w->geo = geo;
  return 0;
}

int morsim__world_set_time_strategy(morsim_world *w, int strategy) {
  if (strategy != MORSIM_TIME_REALTIME && strategy != MORSIM_TIME_FAST &&
      strategy != MORSIM_TIME_UNTHROTTLED)
    return MORSIM_EINVAL;
  w->time_strategy = strategy;
  if (w->io.retime) w->io.retime(w->io.ctx);
  return 0;
}

int morsim__world_set_time_scale(morsim_world *w, double scale) {
  if (!(scale >= MORSIM__TIME_SCALE_MIN && scale <= MORSIM__TIME_SCALE_MAX)) return MORSIM_ERANGE;
  w->time_scale = scale;
  if (w->io.retime) w->io.retime(w->io.ctx);
  return 0;
}

static double monotonic_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static uint64_t phase_clock(clockid_t id) {
  struct timespec ts;
  clock_gettime(id, &ts);
  return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static void record_stats(morsim__stats *s) {
  double now = monotonic_seconds();
  if (s->last_wall > 0) {
    double dt = now - s->last_wall;
    s->n++;
    double d = dt - s->mean;
    s->mean += d / (double)s->n;
    s->m2 += d * (dt - s->mean);
  }
  s->last_wall = now;
  /* MORSE's count, as morse_time.py keeps it: a window opens on a tick, the
   * ticks are counted until one comes more than a second after the opening,
   * that count is a sample, and the next tick opens the next window. */
  if (s->fps_frames == 0) {
    s->fps_window_start = now;
    s->fps_frames = 1;
  } else if (now - s->fps_window_start > 1.0) {
    double x = (double)s->fps_frames, d = x - s->fps_mean;
    s->fps_n++;
    s->fps_mean += d / (double)s->fps_n;
    s->fps_m2 += d * (x - s->fps_mean);
    s->fps_frames = 0;
  } else {
    s->fps_frames++;
  }
}

static void run_actuator(morsim_world *w, morsim__object *o, morsim__ctx *ctx) {
  if (o->command_new) {
    o->command_new = 0;
    morsim__buf err = MORSIM__BUF_INIT;
    int taken = morsim__object_merge(o, o->command->data, o->command->len, &err);
    if (taken < 0)
      morsim__log(w, MORSIM_LOG_WARNING, "%s: stream message dropped: %s", o->name, err.data);
    else if (err.len)
      morsim__log(w, MORSIM_LOG_WARNING, "%s: stream message: %s", o->name, err.data);
    morsim__buf_free(&err);
    /* Input modifiers, as MORSE's: only on what was just received. */
    if (taken >= 0) morsim__object_modify(o, ctx);
  }
  if (o->type->tick) o->type->tick(o, ctx);
}

static void run_sensor(morsim_world *w, morsim__object *o, morsim__ctx *ctx) {
  double last = o->timestamp;
  o->timestamp = ctx->now;
  o->publish = 1;
  if (o->type->tick) o->type->tick(o, ctx);
  if (!o->publish) { /* no record this tick (morsim__object_skip_publish) */
    o->timestamp = last;
    return;
  }
  /* Output modifiers change the record itself: get_local_data sees it too. */
  if (o->nmodifiers) morsim__object_modify(o, ctx);
  int wanted = o->stream && w->io.stream_wanted && w->io.stream_wanted(w->io.ctx, o);
  /* A recording takes every line of every stream, read or not. */
  int recorded = o->stream && MORSIM__RECORDING(w);
  if (wanted || recorded) {
    uint64_t t0 = w->stats.phases ? phase_clock(CLOCK_MONOTONIC) : 0;
    /* Encoded once, whatever the number of readers. */
    morsim__buf_clear(&w->scratch);
    morsim__jw jw;
    morsim__jw_init(&jw, &w->scratch);
    morsim__object_encode(o, &jw);
    morsim__buf_putc(&w->scratch, '\n');
    if (!w->scratch.oom) {
      if (recorded) morsim__record_stream(w, o, w->scratch.data, w->scratch.len - 1);
      if (wanted) w->io.publish(w->io.ctx, o, w->scratch.data, w->scratch.len);
    }
    if (w->stats.phases) w->stats.stream_wall_ns += phase_clock(CLOCK_MONOTONIC) - t0;
  }
}

/* A tick of 100,000 robots walks 300,000 objects, each a few cache misses
 * (the object, its state, its robot's object, state and body): fetch them
 * a few iterations ahead so that they arrive while earlier ones run.
 * Prefetches never fault; objects are add_object's blocks (world.h). */
static inline void prefetch_ahead(morsim__object *const *list, int i, int n, int sensors) {
  if (i + 8 < n) {
    const char *o = (const char *)list[i + 8];
    __builtin_prefetch(o);
    if (sensors) __builtin_prefetch(o + 64); /* timestamp, modifiers, parent, local */
    __builtin_prefetch(o + MORSIM__OBJECT_STATE_AT);
    __builtin_prefetch(o + MORSIM__OBJECT_STATE_AT + 40);
  }
  if (i + 4 < n) {
    const char *r = (const char *)list[i + 4]->robot;
    if (r) {
      __builtin_prefetch(r);
      __builtin_prefetch(r + MORSIM__OBJECT_STATE_AT + 24); /* forced_tick */
    }
  }
  if (i + 2 < n) {
    const morsim__object *r = list[i + 2]->robot;
    if (r && r->body) {
      __builtin_prefetch(r->body);
      __builtin_prefetch((const char *)r->body + 64);
    }
  }
}

/* morsim__object_due without the call for what runs on every tick (ran
 * before, at the tick rate or faster, or without a frequency). */
static inline int due(morsim__object *o, uint64_t tick, double tick_rate) {
  if (o->has_run && !(o->frequency > 0 && o->frequency < tick_rate)) return 1;
  return morsim__object_due(o, tick, tick_rate);
}

void morsim__world_tick(morsim_world *w) {
  morsim__ctx ctx = morsim__world_ctx(w);
  double dt = ctx.dt;
  int phases = w->stats.phases;
  uint64_t t0 = phases ? phase_clock(CLOCK_THREAD_CPUTIME_ID) : 0;

  for (int i = 0; i < w->nactuators; i++) {
    prefetch_ahead(w->ticked, i, w->nactuators, 0);
    morsim__object *o = w->ticked[i];
    if (o->active && due(o, w->ticks, w->tick_rate)) run_actuator(w, o, &ctx);
  }

  uint64_t t1 = phases ? phase_clock(CLOCK_THREAD_CPUTIME_ID) : 0;
  int reset = morsim__physics_step(w->physics, dt);
  uint64_t t2 = phases ? phase_clock(CLOCK_THREAD_CPUTIME_ID) : 0;
  uint64_t w2 = phases ? phase_clock(CLOCK_MONOTONIC) : 0;
  w->stats.stream_wall_ns = 0;
  if (reset)
    morsim__log(w, MORSIM_LOG_WARNING,
                "physics: %d body(ies) reset (state not finite) or parked (left the %g m world)",
                reset, MORSIM__WORLD_LIMIT);
  w->ticks++;

  ctx.now = morsim__world_now(w);
  ctx.tick = w->ticks;
  for (int i = 0; i < w->nsensors; i++) {
    prefetch_ahead(w->ticked + w->nactuators, i, w->nsensors, 1);
    morsim__object *o = w->ticked[w->nactuators + i];
    if (o->active && due(o, w->ticks, w->tick_rate)) run_sensor(w, o, &ctx);
  }
  if (w->nfleets) {
    uint64_t f0 = phases ? phase_clock(CLOCK_MONOTONIC) : 0;
    morsim__fleets_publish(w, ctx.now); /* world/fleet.h */
    if (phases) w->stats.stream_wall_ns += phase_clock(CLOCK_MONOTONIC) - f0; /* a stream line too */
  }
  if (phases) {
    uint64_t t3 = phase_clock(CLOCK_THREAD_CPUTIME_ID), sensors = t3 - t2;
    uint64_t wall = phase_clock(CLOCK_MONOTONIC) - w2;
    double share = wall ? (double)w->stats.stream_wall_ns / (double)wall : 0.0;
    uint64_t streams = (uint64_t)((double)sensors * (share < 1.0 ? share : 1.0));
    __atomic_store_n(&w->stats.phase_seq, w->stats.phase_seq + 1, __ATOMIC_RELAXED);
    __atomic_thread_fence(__ATOMIC_RELEASE);
    w->stats.phase_ns[MORSIM__PHASE_PHYSICS] += t2 - t1;
    w->stats.phase_ns[MORSIM__PHASE_COMPONENTS] += (t1 - t0) + sensors - streams;
    w->stats.phase_ns[MORSIM__PHASE_STREAMS] += streams;
    w->stats.phase_tick = w->ticks;
    w->stats.phase_cpu_ns = t3;
    __atomic_store_n(&w->stats.phase_seq, w->stats.phase_seq + 1, __ATOMIC_RELEASE);
  }
  if (w->after_tick) w->after_tick(w);
  if (MORSIM__RECORDING(w)) morsim__record_after_tick(w);

  record_stats(&w->stats);
}

/* Mean and variance of the real time between ticks. */
void morsim__world_fps_stats(const morsim_world *w, double *mean, double *variance) {
  *mean = w->stats.fps_n ? w->stats.fps_mean : 0.0;
  *variance = w->stats.fps_n > 1 ? w->stats.fps_m2 / (double)(w->stats.fps_n - 1) : 0.0;
}

void morsim__world_tick_stats(const morsim_world *w, double *mean, double *variance) {
  *mean = w->stats.n ? w->stats.mean : 0.0;
  *variance = w->stats.n > 1 ? w->stats.m2 / (double)(w->stats.n - 1) : 0.0;
}
