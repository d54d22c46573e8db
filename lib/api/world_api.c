/* The public world API: creation, configuration, the scene, start, manual
 * stepping and queries. Running on a loop is in net/loop.c. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/time.h>

#include "api/api_internal.h"
#include "api/environments.h"
#include "morsim/morsim.h"
#include "net/net.h"
#include "proto/jsonin.h"
#include "proto/request.h"
#include "services/services.h"
#include "world/fleet.h"
#include "world/passive.h"
#include "world/world.h"
#include "api/record_api.h"
#include "world/record.h"

int morsim_world_new(morsim_world **out) {
  if (!out) return MORSIM_EINVAL;
  morsim_world *w = calloc(1, sizeof *w);
  if (!w) return MORSIM_ENOMEM;
  w->tick_rate = 60.0;
  w->time_strategy = MORSIM_TIME_REALTIME;
  w->time_scale = 1.0;
  strcpy(w->bind_address, "127.0.0.1");
  w->service_port_cfg = 4000;
  w->sync_port_cfg = 6000;
  w->view_port_cfg = -1;
  strcpy(w->environment, "empty");
  w->gravity = 9.81;
  morsim__camera_default(&w->camera);
  w->max_connections = 4096;
  w->memory_budget = MORSIM_DEFAULT_MEMORY_BUDGET;
  w->complete = morsim__object_complete;
  w->after_tick = morsim__services_after_tick;
  w->log_level = MORSIM_LOG_INFO;
  /* Not in a cluster until a node is set (api/cluster_api.c). */
  w->cluster.time_mode = MORSIM_CLUSTER_LOCKSTEP;
  w->cluster.skew = MORSIM_CLUSTER_DEFAULT_SKEW;
  w->cluster.lease = MORSIM_CLUSTER_DEFAULT_LEASE;
  *out = w;
  return 0;
}


void morsim_world_free(morsim_world *w) {
  if (!w) return;
  morsim__net_free(w->net);
  w->net = NULL;
  morsim__record_free(w); /* finishes the recording's file */
  morsim__services_free(w);
  morsim__fleets_truncate(w, 0);
  morsim__world_truncate(w, 0);
  morsim__world_truncate_passives(w, 0);
  free(w->objects);
  morsim__query_free(w->query);
  morsim__physics_free(w->physics);
  morsim__world_set_env_properties(w, NULL);
  morsim__cluster_cfg_free(&w->cluster);
  morsim__buf_free(&w->scratch);
  morsim__buf_free(&w->errmsg);
  free(w);
}

const char *morsim_world_errmsg(const morsim_world *w) {
  if (!w) return "no world";
  return w->errmsg.data ? w->errmsg.data : "";
}

int morsim_world_set_tick_rate(morsim_world *w, double hz) {
  CHECK_CONFIG(w);
  if (!(hz >= 0.1 && hz <= 10000))
    return morsim__world_fail(w, MORSIM_ERANGE, "tick rate must be in [0.1, 10000] Hz, not %g", hz);
  w->tick_rate = hz;
  return 0;
}

int morsim_world_set_time_strategy(morsim_world *w, int strategy) {
  CHECK_WORLD(w);
  if (morsim__world_set_time_strategy(w, strategy) < 0)
    return morsim__world_fail(w, MORSIM_EINVAL, "unknown time strategy %d", strategy);
  return 0;
}

int morsim_world_set_time_scale(morsim_world *w, double scale) {
  CHECK_WORLD(w);
  if (morsim__world_set_time_scale(w, scale) < 0)
    return morsim__world_fail(w, MORSIM_ERANGE, "time scale must be in [0.001, 1000], not %g", scale);
  return 0;
}

int morsim_world_set_bind_address(morsim_world *w, const char *address) {
  CHECK_CONFIG(w);
  if (!address || !*address) return morsim__world_fail(w, MORSIM_EINVAL, "the bind address is empty");
  if (strlen(address) >= sizeof w->bind_address)
    return morsim__world_fail(w, MORSIM_EINVAL, "bind address '%.40s...' is longer than %zu bytes", address,
                              sizeof w->bind_address - 1);
  strcpy(w->bind_address, address);
  return 0;
}

int morsim_world_set_service_port(morsim_world *w, int port) {
  CHECK_CONFIG(w);
  if (port < 0 || port > 65535) return morsim__world_fail(w, MORSIM_ERANGE, "port %d out of range", port);
  w->service_port_cfg = port;
  return 0;
}

int morsim_world_set_time_sync(morsim_world *w, int enabled, int port) {
  CHECK_CONFIG(w);
  if (port < 0 || port > 65535) return morsim__world_fail(w, MORSIM_ERANGE, "port %d out of range", port);
  w->time_sync = enabled != 0;
  if (port) w->sync_port_cfg = port;
  return 0;
}

int morsim_world_set_view_port(morsim_world *w, int port) {
  CHECK_CONFIG(w);
  if (port < -1 || port > 65535) return morsim__world_fail(w, MORSIM_ERANGE, "port %d out of range", port);
#ifndef MORSIM_HAVE_VIEW
  if (port >= 0)
    return morsim__world_fail(w, MORSIM_ESTATE,
                              "no live view: this libmorsim was built without libwebsockets (MORSIM_VIEW)");
#endif
  w->view_port_cfg = port;
  return 0;
}

int morsim_world_set_relative_time(morsim_world *w, int relative) {
  CHECK_CONFIG(w);
  w->relative_time = relative != 0;
  return 0;
}

int morsim_world_set_environment(morsim_world *w, const char *name) {
  CHECK_CONFIG(w);
  if (!name) return morsim__world_fail(w, MORSIM_EINVAL, "environment name is NULL");
  if (strlen(name) >= sizeof w->environment)
    return morsim__world_fail(w, MORSIM_EINVAL, "environment name '%.40s...' is longer than %zu bytes", name,
                              sizeof w->environment - 1);
  switch (morsim__environment_status(name)) {
  case MORSIM__ENV_UNKNOWN:
    /* MORSE's builder: FileNotFoundError("Environment '...' not found"). */
    return morsim__world_fail(w, MORSIM_ENOENT,
                              "Environment '%s' not found: not one of MORSE's environments "
                              "(a file of your own ends in .blend)", name);
  case MORSIM__ENV_NO_DATA:
  case MORSIM__ENV_FILE:
    morsim__log(w, MORSIM_LOG_WARNING,
                "environment '%s' has no geometry in morsim yet: using the 'empty' ground", name);
    break;
  case MORSIM__ENV_DATA:
    break;
  }
  strcpy(w->environment, name);
  return 0;
}

int morsim_world_set_gravity(morsim_world *w, double g) {
  CHECK_CONFIG(w);
  if (!isfinite(g) || fabs(g) > 1000) return morsim__world_fail(w, MORSIM_ERANGE, "gravity %g out of range", g);
  w->gravity = g;
  return 0;
}

int morsim_world_set_seed(morsim_world *w, uint64_t seed) {
  CHECK_CONFIG(w);
  w->seed = seed;
  return 0;
}

int morsim_world_set_kinematic(morsim_world *w, int enabled) {
  CHECK_CONFIG(w);
  w->kinematic = enabled != 0;
  return 0;
}

int morsim_robot_set_kinematic(morsim_world *w, const char *name, int enabled) {
  CHECK_CONFIG(w);
  morsim__object *o = name ? morsim__world_find(w, name) : NULL;
  if (!o || o->type->kind != MORSIM_KIND_ROBOT)
    return morsim__world_fail(w, MORSIM_ENOENT, "no robot '%s'", name ? name : "(null)");
  if (o->type->robot->no_body && enabled)
    return morsim__world_fail(w, MORSIM_EINVAL, "robot '%s' has no body to make kinematic", name);
  morsim__object_robot_state(o)->kinematic = enabled != 0;
  return 0;
}

int morsim_world_set_memory_budget(morsim_world *w, size_t bytes) {
  CHECK_CONFIG(w);
  if (bytes < ((size_t)1 << 20))
    return morsim__world_fail(w, MORSIM_ERANGE, "the memory budget must be at least 1 MiB, not %zu bytes",
                              bytes);
  w->memory_budget = bytes;
  return 0;
}

int morsim_world_set_max_connections(morsim_world *w, int max) {
  CHECK_WORLD(w);
  if (max < 1) return morsim__world_fail(w, MORSIM_ERANGE, "connection limit must be positive, not %d", max);
  w->max_connections = max;
  return 0;
}

int morsim_world_set_log_level(morsim_world *w, int level) {
  CHECK_WORLD(w);
  if (level < MORSIM_LOG_ERROR || level > MORSIM_LOG_DEBUG)
    return morsim__world_fail(w, MORSIM_EINVAL, "unknown log level %d", level);
  w->log_level = level;
  return 0;
}

int morsim_world_set_log_callback(morsim_world *w, morsim_log_fn fn, void *userdata) {
  CHECK_WORLD(w);
  w->log_fn = fn;
  w->log_ud = userdata;
  return 0;
}

int morsim_world_set_progress_callback(morsim_world *w, double interval, morsim_progress_fn fn,
                                       void *userdata) {
  CHECK_CONFIG(w);
  if (fn && !(interval >= 0.01 && interval <= 86400.0))
    return morsim__world_fail(w, MORSIM_EINVAL, "progress interval %g s is not within 0.01-86400", interval);
  w->progress_fn = fn;
  w->progress_ud = userdata;
  w->progress_interval = interval;
  return 0;
}

/* -------------------------------------------------------------- scene */

/* Names travel in requests and JSON: printable, no spaces, valid UTF-8. */
static int valid_segment(const char *s, size_t len) {
  size_t bad;
  if (len == 0 || !morsim__utf8_valid(s, len, &bad)) return 0;
  for (size_t i = 0; i < len; i++) {
    unsigned char c = (unsigned char)s[i];
    if (c <= ' ' || c == 0x7f) return 0;
  }
  return 1;
}

static int add_object(morsim_world *w, const morsim__type *type, const char *name, morsim__object *robot) {
  /* One block: the object, its state (a robot's starts with what every
   * robot has, its properties), its name (world.h). */
  size_t state_size = morsim__object_state_size(type), name_size = strlen(name) + 1;
  morsim__object *o = calloc(1, MORSIM__OBJECT_STATE_AT + state_size + name_size);
  if (!o) return MORSIM_ENOMEM;
  char *state = (char *)o + MORSIM__OBJECT_STATE_AT;
  o->state = state_size ? state : NULL;
  o->name = memcpy(state + state_size, name, name_size);
  o->type = type;
  o->robot = robot;
  o->active = 1;
  o->frequency = type->frequency;
  o->level = type->levels ? type->levels[0] : NULL;
  if (type->kind == MORSIM_KIND_ROBOT) {
    /* Its builder pose: a bodied robot's in the world's pool until the
     * build, a body-less one's its own; components': NULL, the identity. */
    morsim__robot_state *rs = o->state;
    o->local = type->robot->no_body ? malloc(sizeof *o->local) : morsim__world_local_slot(w);
    if (!o->local) {
      free(o);
      return MORSIM_ENOMEM;
    }
    morsim__xform_identity(o->local);
    o->local->p[2] = type->robot->rest_z;
    rs->entity = (morsim__entity){MORSIM__ENTITY_OBJECT, o};
  }
  morsim__object_apply_defaults(o);
  int rc = morsim__world_add(w, o);
  if (rc < 0) {
    if (type->kind == MORSIM_KIND_ROBOT && !type->robot->no_body) o->local = NULL; /* the pool's */
    morsim__object_free(o);
  }
  return rc;
}

/* The failure for a name morsim__world_name_taken refuses. */
static int name_in_use(morsim_world *w, const char *name) {
  if (morsim__world_name_reserved(name))
    return morsim__world_fail(w, MORSIM_EEXIST,
                              "the name '%s' is reserved: the simulator's own '%s' services answer to it",
                              name, name);
  return morsim__world_fail(w, MORSIM_EEXIST, "the name '%s' is already in use", name);
}

int morsim_robot_add(morsim_world *w, const char *type, const char *name) {
  CHECK_CONFIG(w);
  if (!type || !name) return morsim__world_fail(w, MORSIM_EINVAL, "robot type or name is NULL");
  const morsim__type *t = morsim__type_find(type);
  if (!t) return morsim__world_fail(w, MORSIM_ETYPE, "unknown robot type '%s'", type);
  if (t->kind != MORSIM_KIND_ROBOT)
    return morsim__world_fail(w, MORSIM_ETYPE, "'%s' is not a robot type", type);
  if (!valid_segment(name, strlen(name)) || strchr(name, '.'))
    return morsim__world_fail(w, MORSIM_ENAME, "Invalid robot name: '%s'. Dots, spaces and invalid UTF-8 are not allowed.", name);
  if (morsim__world_name_taken(w, name)) return name_in_use(w, name);
  int rc = add_object(w, t, name, NULL);
  return rc ? morsim__world_fail(w, rc, "out of memory") : 0;
}

int morsim_component_add(morsim_world *w, const char *type, const char *name) {
  CHECK_CONFIG(w);
  if (!type || !name) return morsim__world_fail(w, MORSIM_EINVAL, "component type or name is NULL");
  const morsim__type *t = morsim__type_find(type);
  if (!t) return morsim__world_fail(w, MORSIM_ETYPE, "unknown component type '%s'", type);
  if (t->kind == MORSIM_KIND_ROBOT)
    return morsim__world_fail(w, MORSIM_ETYPE, "'%s' is a robot type: use morsim_robot_add", type);
  const char *dot = strchr(name, '.');
  if (!dot || !valid_segment(name, strlen(name)) || dot == name || dot[1] == '\0' ||
      name[strlen(name) - 1] == '.' || strstr(name, ".."))
    return morsim__world_fail(w, MORSIM_ENAME,
                              "Invalid component name: '%s'. Expected '<robot>.<name>'.", name);
  morsim__object *robot = morsim__world_findn(w, name, (size_t)(dot - name));
  if (!robot || robot->type->kind != MORSIM_KIND_ROBOT)
    return morsim__world_fail(w, MORSIM_ENOENT, "no robot '%.*s' for component '%s'",
                              (int)(dot - name), name, name);
  if (morsim__world_name_taken(w, name)) return name_in_use(w, name);
  int rc = add_object(w, t, name, robot);
  return rc ? morsim__world_fail(w, rc, "out of memory") : 0;
}

static morsim__object *need_object(morsim_world *w, const char *name) {
  morsim__object *o = name ? morsim__world_find(w, name) : NULL;
  if (!o) morsim__world_fail(w, MORSIM_ENOENT, "no robot or component named '%s'", name ? name : "(null)");
  return o;
}

static int finite_pose(const morsim_pose *p) {
  return isfinite(p->x) && isfinite(p->y) && isfinite(p->z) && isfinite(p->roll) &&
         isfinite(p->pitch) && isfinite(p->yaw);
}

int morsim_object_set_pose(morsim_world *w, const char *name, const morsim_pose *pose) {
  CHECK_CONFIG(w);
  morsim__passive *passive = name ? morsim__world_find_passive(w, name) : NULL;
  morsim__object *o = passive ? NULL : need_object(w, name);
  if (!o && !passive) return MORSIM_ENOENT;
  if (!pose) return morsim__world_fail(w, MORSIM_EINVAL, "pose of %s is NULL", name);
  if (!finite_pose(pose)) return morsim__world_fail(w, MORSIM_EINVAL, "pose of %s must be finite", name);
  double at[3] = {pose->x, pose->y, pose->z};
  if (!morsim__physics_in_world(at))
    return morsim__world_fail(w, MORSIM_ERANGE, "position of %s out of range (+-%g m)", name,
                              MORSIM__WORLD_LIMIT);
  double p[3] = {pose->x, pose->y, pose->z};
  if (passive) { /* its start pose: reset_objects goes back to it */
    morsim__xform_from_euler(&passive->start, p, pose->roll, pose->pitch, pose->yaw);
    passive->pose = passive->start;
    return 0;
  }
  morsim__xform local;
  morsim__xform_from_euler(&local, p, pose->roll, pose->pitch, pose->yaw);
  if (morsim__object_set_local(o, &local) < 0) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  return 0;
}

/* Parses a property's JSON text, or fails naming it. */
static cJSON *property_value(morsim_world *w, const char *prop, const char *json_value) {
  morsim__json_error jerr;
  cJSON *v = morsim__json_parse(json_value, strlen(json_value), &jerr);
  if (!v)
    morsim__world_fail(w, MORSIM_EPARSE, "property %s: '%s' is not JSON (%s)", prop, json_value,
                       jerr.what);
  return v;
}

/* A declared property (the type's table, a robot's included), as the
 * scene sets it: builder-only ones (a robot's mass) too. */
static int configure_property(morsim_world *w, morsim__object *o, const char *prop,
                              const cJSON *v) {
  morsim__buf err = MORSIM__BUF_INIT;
  int rc = morsim__object_configure_property(o, prop, v, &err);
  if (rc) morsim__world_fail(w, rc, "%s", err.data ? err.data : "");
  morsim__buf_free(&err);
  return rc;
}

/* The object and the parsed value of a property call: 0 with both set
 * (free *v), or an error with the world's message saying why. */
static int property_call(morsim_world *w, const char *name, const char *prop, const char *json_value,
                         morsim__object **o, cJSON **v) {
  *v = NULL;
  *o = need_object(w, name);
  if (!*o) return MORSIM_ENOENT;
  if (!prop || !json_value)
    return morsim__world_fail(w, MORSIM_EINVAL, "property name or value of %s is NULL", name);
  *v = property_value(w, prop, json_value);
  return *v ? 0 : MORSIM_EPARSE;
}

int morsim_object_set_property(morsim_world *w, const char *name, const char *prop,
                               const char *json_value) {
  CHECK_CONFIG(w);
  morsim__object *o = NULL;
  cJSON *v = NULL;
  int rc = property_call(w, name, prop, json_value, &o, &v);
  if (rc) return rc;
  rc = configure_property(w, o, prop, v);
  cJSON_Delete(v);
  return rc;
}

int morsim_object_set_game_property(morsim_world *w, const char *name, const char *prop,
                                    const char *json_value) {
  CHECK_CONFIG(w);
  morsim__object *o = NULL;
  cJSON *v = NULL;
  int rc = property_call(w, name, prop, json_value, &o, &v);
  if (rc) return rc;
  if (morsim__object_find_property(o, prop)) {
    rc = configure_property(w, o, prop, v); /* MORSE reads it at init */
  } else {
    rc = morsim__object_set_game_property(o, prop, v);
    if (rc) morsim__world_fail(w, rc, "out of memory");
  }
  cJSON_Delete(v);
  return rc;
}

int morsim_object_get_game_property(morsim_world *w, const char *name, const char *prop,
                                    char *buf, size_t len) {
  CHECK_WORLD(w);
  morsim__object *o = need_object(w, name);
  if (!o) return MORSIM_ENOENT;
  if (!prop) return morsim__world_fail(w, MORSIM_EINVAL, "property name of %s is NULL", name);
  morsim__buf out = MORSIM__BUF_INIT;
  morsim__jw jw;
  morsim__jw_init(&jw, &out);
  if (morsim__object_write_game_property(&jw, o, prop) < 0) {
    morsim__buf_free(&out);
    return morsim__world_fail(w, MORSIM_ENOPROP, "%s has no game property %s", name, prop);
  }
  int rc = out.oom || jw.error || !out.data ? morsim__world_fail(w, MORSIM_ENOMEM, "out of memory")
                                            : (int)out.len;
  if (rc >= 0) {
    if (!buf) {
      if (len) rc = morsim__world_fail(w, MORSIM_EINVAL, "buffer is NULL");
    } else if (len > out.len) {
      memcpy(buf, out.data, out.len + 1);
    } else {
      rc = morsim__world_fail(w, MORSIM_ESHORT, "game property %s of %s needs %zu bytes", prop,
                              name, out.len + 1);
    }
  }
  morsim__buf_free(&out);
  return rc;
}

int morsim_component_set_frequency(morsim_world *w, const char *name, double hz) {
  CHECK_CONFIG(w);
  morsim__object *o = need_object(w, name);
  if (!o) return MORSIM_ENOENT;
  if (!(hz > 0 && hz <= 1e6)) return morsim__world_fail(w, MORSIM_ERANGE, "frequency %g out of range", hz);
  o->frequency = hz;
  return 0;
}

int morsim_component_set_level(morsim_world *w, const char *name, const char *level) {
  CHECK_CONFIG(w);
  morsim__object *o = need_object(w, name);
  if (!o) return MORSIM_ENOENT;
  if (!level) return morsim__world_fail(w, MORSIM_EINVAL, "level of %s is NULL", name);
  for (const char *const *l = o->type->levels; l && *l; l++) {
    if (strcmp(*l, level) == 0) {
      o->level = *l;
      return 0;
    }
  }
  return morsim__world_fail(w, MORSIM_EINVAL, "%s (%s) has no abstraction level '%s'", name,
                            o->type->name, level);
}

int morsim_component_add_stream(morsim_world *w, const char *name, int port_hint) {
  CHECK_CONFIG(w);
  morsim__object *o = need_object(w, name);
  if (!o) return MORSIM_ENOENT;
  if (o->type->kind == MORSIM_KIND_ROBOT)
    return morsim__world_fail(w, MORSIM_EINVAL, "robots have no data stream ('%s')", name);
  if (port_hint < 0 || port_hint > 65535)
    return morsim__world_fail(w, MORSIM_ERANGE, "port %d out of range", port_hint);
  morsim__object_cold *cold = morsim__object_cold_make(o);
  if (!cold) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  o->stream = 1;
  cold->stream_port_hint = port_hint;
  return 0;
}

int morsim_component_add_service(morsim_world *w, const char *name) {
  CHECK_CONFIG(w);
  morsim__object *o = need_object(w, name);
  if (!o) return MORSIM_ENOENT;
  o->services = 1;
  return 0;
}

/* ---------------------------------------------------------------- run */

int morsim_world_start(morsim_world *w) {
  CHECK_WORLD(w);
  if (w->started) return 0;
  if (w->relative_time) {
    w->epoch = 0;
  } else if (w->epoch <= 0) { /* unless morsim_world_set_start_time gave one */
    struct timeval tv;
    gettimeofday(&tv, NULL);
    w->epoch = (double)tv.tv_sec + tv.tv_usec * 1e-6;
  }
  int scene_passives = w->npassives;
  int rc = morsim__record_open(w);
  if (!rc) rc = morsim__scene_add_environment(w);
  if (!rc) rc = morsim__world_build(w);
  if (!rc) rc = morsim__net_start(w, w->attach_loop);
  if (!rc) rc = morsim__record_streams(w);
  if (rc) {
    /* Leave nothing bound or built behind a failed start, so that a later
     * start (once the port is free, say) builds afresh. */
    morsim__world_truncate_passives(w, scene_passives);
    for (int i = 0; i < w->npassives; i++) {
      w->passives[i]->body = NULL;
      w->passives[i]->geom = NULL;
    }
    morsim__net_free(w->net);
    w->net = NULL;
    for (int i = 0; i < w->nobjects; i++) w->objects[i]->body = NULL;
    morsim__query_free(w->query);
    w->query = NULL;
    morsim__physics_free(w->physics);
    w->physics = NULL;
    return rc;
  }
  /* Nothing reads the scene texts after a start (morsim_world_record is
   * refused from now on, the recording has them attached). */
  morsim__record_forget_scenes(w);
  w->started = 1;
  return 0;
}

int morsim_world_step(morsim_world *w, int n) {
  CHECK_WORLD(w);
  if (n < 0) return morsim__world_fail(w, MORSIM_EINVAL, "negative step count");
  /* A node's ticks are the cluster's (lockstep or bounded skew, its state
   * published after each): a hand step would bypass both. */
  if (w->cluster.node[0])
    return morsim__world_fail(w, MORSIM_ESTATE,
                              "this world is node %s of a cluster: its time is the cluster's, "
                              "run it (morsim_world_run or attach) instead of stepping it",
                              w->cluster.node);
  if (!w->started) {
    int rc = morsim_world_start(w);
    if (rc) return rc;
  }
  if (w->net && (w->net->running || w->net->driving))
    return morsim__world_fail(w, MORSIM_ESTATE, "the world's loop drives time already");
  w->in_manual_step = 1;
  for (int i = 0; i < n; i++) morsim__world_tick(w);
  w->in_manual_step = 0;
  morsim__buf_clear(&w->errmsg); /* only this call's own failures count */
  return 0;
}

int morsim_world_quit_requested(const morsim_world *w) { return w ? w->quit_requested : 0; }

double morsim_world_time(const morsim_world *w) { return w ? morsim__world_time(w) : 0.0; }

uint64_t morsim_world_tick_count(const morsim_world *w) { return w ? w->ticks : 0; }

/* The port queries take a const world yet keep the rule on its message:
 * the message is the library's bookkeeping, not the world's state (and a
 * world is always the library's own allocation, never const-defined). */
static morsim_world *for_message(const morsim_world *w) { return (morsim_world *)w; }

int morsim_world_service_port(const morsim_world *cw) {
  morsim_world *w = for_message(cw);
  CHECK_WORLD(w);
  if (!w->net || !w->net->service)
    return morsim__world_fail(w, MORSIM_ESTATE, "no service port: the world has not started");
  return w->net->service_port;
}

int morsim_world_sync_port(const morsim_world *cw) {
  morsim_world *w = for_message(cw);
  CHECK_WORLD(w);
  if (!w->time_sync) return morsim__world_fail(w, MORSIM_ESTATE, "no time-sync port: time sync is off");
  if (!w->net || !w->net->sync)
    return morsim__world_fail(w, MORSIM_ESTATE, "no time-sync port: the world has not started");
  return w->net->sync_port;
}

int morsim_world_view_port(const morsim_world *cw) {
  morsim_world *w = for_message(cw);
  CHECK_WORLD(w);
  if (w->view_port_cfg < 0) return morsim__world_fail(w, MORSIM_ESTATE, "no live view: it is off");
  if (!w->net || morsim__view_port(w->net) < 0)
    return morsim__world_fail(w, MORSIM_ESTATE, "no live view port: the world has not started");
  return morsim__view_port(w->net);
}

int morsim_world_stream_port(const morsim_world *cw, const char *name) {
  morsim_world *w = for_message(cw);
  CHECK_WORLD(w);
  if (!name) return morsim__world_fail(w, MORSIM_EINVAL, "component name is NULL");
  morsim__object *o = need_object(w, name);
  if (!o) return MORSIM_ENOENT;
  if (!o->stream)
    return morsim__world_fail(w, MORSIM_ESTATE, "%s has no data stream (morsim_component_add_stream)", name);
  if (morsim__object_stream_port(o) <= 0)
    return morsim__world_fail(w, MORSIM_ESTATE, "no stream port for %s: the world has not started", name);
  return morsim__object_stream_port(o);
}

int morsim_object_get_pose(morsim_world *w, const char *name, morsim_pose *out) {
  CHECK_WORLD(w);
  morsim__passive *p = name ? morsim__world_find_passive(w, name) : NULL;
  morsim__object *o = p ? NULL : need_object(w, name);
  if (!o && !p) return MORSIM_ENOENT;
  if (!out) return morsim__world_fail(w, MORSIM_EINVAL, "pose output for %s is NULL", name);
  morsim__xform t;
  if (p) {
    morsim__passive_get_xform(p, &t);
  } else if (o->body || (o->robot && o->robot->body)) {
    morsim__object_world_xform(o, &t);
  } else if (o->robot) {
    morsim__xform_compose(morsim__object_local(o->robot), morsim__object_local(o), &t);
  } else {
    t = *morsim__object_local(o);
  }
  out->x = t.p[0];
  out->y = t.p[1];
  out->z = t.p[2];
  morsim__xform_to_euler(&t, &out->roll, &out->pitch, &out->yaw);
  return 0;
}

int morsim_world_request(morsim_world *w, const char *line, size_t line_len, char *buf, size_t len) {
  CHECK_WORLD(w);
  if (!line) return morsim__world_fail(w, MORSIM_EINVAL, "request line is NULL");
  if (!buf && len) return morsim__world_fail(w, MORSIM_EINVAL, "answer buffer is NULL but len is %zu", len);
  if (!w->started) return morsim__world_fail(w, MORSIM_ESTATE, "start the world first");
  morsim__request req;
  /* One line only: anything after a newline is ignored. */
  const char *nl = memchr(line, '\n', line_len);
  size_t n = nl ? (size_t)(nl - line) : line_len;
  if (n > MORSIM__REQ_MAX_LINE) {
    morsim__request_parse_line(line, 256, &req);
    req.kind = MORSIM__REQ_TOO_LONG;
    req.error = "Malformed request! line longer than 65536 bytes";
  } else {
    morsim__request_parse_line(line, n, &req);
  }
  morsim__buf out = MORSIM__BUF_INIT;
  morsim__dispatch(w, 0, &req, &out);
  /* A service that failed inside (its FAILED answer is the result) is not
   * this call's failure. */
  morsim__buf_clear(&w->errmsg);
  int rc;
  if (out.oom) {
    rc = morsim__world_fail(w, MORSIM_ENOMEM, "out of memory for the answer");
  } else if (out.len + 1 > len || out.len > (size_t)0x7fffffff) {
    rc = morsim__world_fail(w, MORSIM_ESHORT, "the answer (%zu bytes and a NUL) does not fit in %zu bytes",
                            out.len, len);
  } else {
    memcpy(buf, out.data ? out.data : "", out.len);
    buf[out.len] = '\0';
    rc = (int)out.len;
  }
  morsim__buf_free(&out);
  return rc;
}

int morsim_component_get_data(morsim_world *w, const char *name, char *buf, size_t len) {
  CHECK_WORLD(w);
  morsim__object *o = need_object(w, name);
  if (!o) return MORSIM_ENOENT;
  morsim__buf out = MORSIM__BUF_INIT;
  morsim__jw jw;
  morsim__jw_init(&jw, &out);
  morsim__object_encode(o, &jw);
  int rc;
  if (out.oom) rc = morsim__world_fail(w, MORSIM_ENOMEM, "out of memory for the record of %s", name);
  else if (!buf || out.len + 1 > len)
    rc = morsim__world_fail(w, MORSIM_ESHORT, "the record of %s (%zu bytes and a NUL) does not fit in %zu bytes",
                            name, out.len, buf ? len : 0);
  else {
    memcpy(buf, out.data, out.len + 1);
    rc = (int)out.len;
  }
  morsim__buf_free(&out);
  return rc;
}
