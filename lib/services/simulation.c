/* The `simulation` pseudo-component (MORSE reference §2.7, §3.1, §3.2). */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "proto/jsonin.h"
#include "services/services.h"
#include "world/fleet.h"
#include "world/passive.h"

#define REQUEST_MANAGER "morse.middleware.socket_request_manager.SocketRequestManager"
#define DATASTREAM_MANAGER "morse.middleware.socket_datastream.SocketDatastreamManager"
#define MAX_SERVICES 64

static morsim__call_status list_robots(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  morsim_world *w = c->world;
  morsim__jw_array_begin(&c->result);
  for (int i = 0; i < w->nobjects; i++)
    if (w->objects[i]->type->kind == MORSIM_KIND_ROBOT) morsim__jw_string(&c->result, w->objects[i]->name);
  morsim__jw_array_end(&c->result);
  return MORSIM__CALL_DONE;
}

static void service_keys(morsim__jw *jw, const morsim__object *o, const char *list_key,
                         const char *iface_key) {
  if (!o->services) return;
  const char *names[MAX_SERVICES];
  int n = morsim__services_list(o, names, MAX_SERVICES);
  morsim__jw_key(jw, list_key);
  morsim__jw_array_begin(jw);
  for (int i = 0; i < n; i++) morsim__jw_string(jw, names[i]);
  morsim__jw_array_end(jw);
  morsim__jw_key(jw, iface_key);
  morsim__jw_array_begin(jw);
  morsim__jw_string(jw, REQUEST_MANAGER);
  morsim__jw_array_end(jw);
}

/* Every object's children in creation order: those of objects[i] are
 * list[start[i]] .. list[start[i + 1] - 1]. Built in O(n), so that listing
 * a scene is not a scan of all objects per object. With `mounts` 0 a
 * robot's children are all its components (`details`: MORSE's
 * robot.components, every Component_Tag object under it); with 1 they are
 * Blender's: a component mounted on another (the scene's `parent`,
 * ptu.append(camera)) is its mount's child, not the robot's. */
typedef struct children {
  int *start;
  morsim__object **list;
} children;

static const morsim__object *child_of(const morsim__object *o, int mounts) {
  return mounts && o->parent ? o->parent : o->robot;
}

static int children_build(const morsim_world *w, children *c, int mounts) {
  int n = w->nobjects;
  c->start = calloc((size_t)n + 2, sizeof *c->start);
  c->list = malloc(sizeof *c->list * ((size_t)n + 1));
  if (!c->start || !c->list) {
    free(c->start);
    free(c->list);
    return MORSIM_ENOMEM;
  }
  /* Counts at start[r + 2], running sums make start[r + 1] the first slot
   * of r's children, and filling advances it to the first of r + 1's. */
  for (int i = 0; i < n; i++) {
    const morsim__object *up = child_of(w->objects[i], mounts);
    if (up) c->start[up->index + 2]++;
  }
  for (int i = 2; i <= n + 1; i++) c->start[i] += c->start[i - 1];
  for (int i = 0; i < n; i++) {
    morsim__object *o = w->objects[i];
    const morsim__object *up = child_of(o, mounts);
    if (up) c->list[c->start[up->index + 1]++] = o;
  }
  return 0;
}

static void children_free(children *c) {
  free(c->start);
  free(c->list);
}

static morsim__call_status details(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  morsim_world *w = c->world;
  morsim__jw *jw = &c->result;
  children ch;
  if (children_build(w, &ch, 0) < 0) {
    morsim__buf_puts(c->error, "out of memory");
    return MORSIM__CALL_FAILED;
  }
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "robots");
  morsim__jw_array_begin(jw);
  for (int i = 0; i < w->nobjects; i++) {
    morsim__object *r = w->objects[i];
    if (r->type->kind != MORSIM_KIND_ROBOT) continue;
    morsim__jw_object_begin(jw);
    morsim__jw_key(jw, "name");
    morsim__jw_string(jw, r->name);
    morsim__jw_key(jw, "type");
    morsim__jw_string(jw, morsim__object_class_name(r));
    morsim__jw_key(jw, "components");
    morsim__jw_object_begin(jw);
    for (int j = ch.start[r->index]; j < ch.start[r->index + 1]; j++) {
      morsim__object *o = ch.list[j];
      morsim__jw_key(jw, o->name);
      morsim__jw_object_begin(jw);
      morsim__jw_key(jw, "type");
      morsim__jw_string(jw, morsim__object_class_name(o));
      /* note the spelling: `service_interfaces` for components */
      service_keys(jw, o, "services", "service_interfaces");
      if (o->stream) {
        morsim__jw_key(jw, "stream_interfaces");
        morsim__jw_array_begin(jw);
        morsim__jw_array_begin(jw);
        morsim__jw_string(jw, DATASTREAM_MANAGER);
        morsim__jw_string(jw, o->type->kind == MORSIM_KIND_SENSOR ? "OUT" : "IN");
        morsim__jw_array_end(jw);
        morsim__jw_array_end(jw);
      }
      morsim__jw_object_end(jw);
    }
    morsim__jw_object_end(jw);
    /* and `services_interfaces` for robots */
    service_keys(jw, r, "services", "services_interfaces");
    morsim__jw_object_end(jw);
  }
  morsim__jw_array_end(jw);
  morsim__jw_key(jw, "environment");
  morsim__jw_string(jw, w->environment);
  morsim__jw_object_end(jw);
  children_free(&ch);
  return MORSIM__CALL_DONE;
}

static morsim__call_status reset_objects(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  morsim_world *w = c->world;
  /* MORSE resets every object without a parent (passive objects too): its
   * start pose at rest, its dynamics suspended and then restored, so one
   * that set_object_dynamics had switched off moves again. */
  for (int i = 0; i < w->nobjects; i++) {
    morsim__object *o = w->objects[i];
    if (!o->robot && !o->body && o->type->robot && o->type->robot->no_body) {
      const morsim__robot_state *rs = morsim__object_robot_state(o);
      if (rs && rs->start) (void)morsim__object_set_local(o, rs->start);
    }
    if (!w->objects[i]->body) continue;
    morsim__body_set_dynamics(w->objects[i]->body, 1);
    morsim__body_reset(w->objects[i]->body);
  }
  for (int i = 0; i < w->npassives; i++) morsim__passive_reset(w->passives[i]);
  /* the CameraFP is one of them (it has no parent) */
  memcpy(w->camera.p, w->camera.start_p, sizeof w->camera.p);
  memcpy(w->camera.R, w->camera.start_R, sizeof w->camera.R);
  morsim__jw_string(&c->result, "Objects restored to initial position");
  return MORSIM__CALL_DONE;
}

static morsim__call_status quit(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  /* The answer still goes out: the loop stops after flushing it. */
  c->world->quit_requested = 1;
  return MORSIM__CALL_DONE;
}

static morsim__call_status set_active(morsim__call *c, const char *name, int active) {
  morsim__object *o = morsim__world_find(c->world, name);
  if (!o || o->type->kind == MORSIM_KIND_ROBOT) {
    morsim__buf_printf(c->error, "Component '%s' not found. Can't %s", name,
                       active ? "activate" : "deactivate");
    return MORSIM__CALL_FAILED;
  }
  o->active = active;
  return MORSIM__CALL_DONE;
}

static morsim__call_status activate(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  return set_active(c, a[0].str, 1);
}

static morsim__call_status deactivate(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  return set_active(c, a[0].str, 0);
}

static morsim__call_status suspend_dynamics(morsim__call *c, morsim__object *self,
                                            const morsim__arg *a) {
  morsim__physics_set_suspended(c->world->physics, 1);
  morsim__jw_string(&c->result, "Physics is suspended");
  return MORSIM__CALL_DONE;
}

static morsim__call_status restore_dynamics(morsim__call *c, morsim__object *self,
                                            const morsim__arg *a) {
  morsim__physics_set_suspended(c->world->physics, 0);
  morsim__jw_string(&c->result, "Physics is resumed");
  return MORSIM__CALL_DONE;
}

static void pose_entry(morsim__jw *jw, const morsim__xform *t) {
  double q[4];
  morsim__quat_from_rot(t->R, q);
  morsim__jw_vec(jw, t->p, 3);
  morsim__jw_vec(jw, q, 4); /* an array here, not an object (MORSE) */
}

/* MORSE's get_structured_children_of: `{name: [{children...}, [x, y, z],
 * [qx, qy, qz, qw]]}`, its children nested the same way, each pose the
 * world's. A mounted component is under its mount (in Blender under the
 * PTU's TiltBase, the arm's end_effector segment: model parts, which
 * morsim lists no more than a robot's wheels). Depth first with a stack
 * of its own: a scene may chain thousands of mounts. `stack` has room
 * for every object. */
static void scene_entry(morsim__jw *jw, const children *c, morsim__object *root,
                        morsim__object **stack, int *next) {
  int depth = 0;
  stack[0] = root;
  next[0] = c->start[root->index];
  morsim__jw_key(jw, root->name);
  morsim__jw_array_begin(jw);
  morsim__jw_object_begin(jw);
  while (depth >= 0) {
    morsim__object *o = stack[depth];
    if (next[depth] < c->start[o->index + 1]) { /* the next child: open it */
      morsim__object *ch = c->list[next[depth]++];
      stack[++depth] = ch;
      next[depth] = c->start[ch->index];
      morsim__jw_key(jw, ch->name);
      morsim__jw_array_begin(jw);
      morsim__jw_object_begin(jw);
      continue;
    }
    morsim__jw_object_end(jw); /* children done: the pose closes it */
    morsim__xform t;
    morsim__object_world_xform(o, &t);
    pose_entry(jw, &t);
    morsim__jw_array_end(jw);
    depth--;
  }
}

static void passive_entry(morsim__jw *jw, const morsim__passive *p) {
  morsim__jw_key(jw, p->name);
  morsim__jw_array_begin(jw);
  morsim__jw_object_begin(jw);
  morsim__jw_object_end(jw);
  morsim__xform t;
  morsim__passive_get_xform(p, &t);
  pose_entry(jw, &t);
  morsim__jw_array_end(jw);
}

static morsim__call_status get_scene_objects(morsim__call *c, morsim__object *self,
                                             const morsim__arg *a) {
  morsim_world *w = c->world;
  children ch;
  morsim__object **stack = malloc(sizeof *stack * ((size_t)w->nobjects + 1));
  int *next = malloc(sizeof *next * ((size_t)w->nobjects + 1));
  if (!stack || !next || children_build(w, &ch, 1) < 0) {
    free(stack);
    free(next);
    morsim__buf_puts(c->error, "out of memory");
    return MORSIM__CALL_FAILED;
  }
  morsim__jw_object_begin(&c->result);
  for (int i = 0; i < w->nobjects; i++)
    if (!w->objects[i]->robot) scene_entry(&c->result, &ch, w->objects[i], stack, next);
  for (int i = 0; i < w->npassives; i++) passive_entry(&c->result, w->passives[i]);
  morsim__jw_object_end(&c->result);
  children_free(&ch);
  free(stack);
  free(next);
  if (c->result.error) { /* not a truncated text: the writer nests so deep */
    morsim__buf_printf(c->error, "The scene's objects nest deeper than the %d levels of JSON "
                       "morsim writes (a chain of more than %d mounts)",
                       MORSIM__JW_MAX_DEPTH, (MORSIM__JW_MAX_DEPTH - 3) / 2 - 1);
    return MORSIM__CALL_FAILED;
  }
  return MORSIM__CALL_DONE;
}

static const char NOT_IN_SCENE[] = "Object '%s' does not appear in the scene.";

/* What a name stands for in the scene: a robot or component, or a passive
 * object or zone. */
typedef struct scene_thing {
  morsim__object *o;
  morsim__passive *p;
  morsim__camera *cam; /* MORSE's CameraFP is a scene object too */
} scene_thing;

#define CAMERA_FP "CameraFP"

static int find_thing(morsim__call *c, const char *name, scene_thing *t) {
  t->o = morsim__world_find(c->world, name);
  t->p = t->o ? NULL : morsim__world_find_passive(c->world, name);
  t->cam = !t->o && !t->p && strcmp(name, CAMERA_FP) == 0 ? &c->world->camera : NULL;
  if (t->o || t->p || t->cam) return 1;
  morsim__buf_printf(c->error, NOT_IN_SCENE, name);
  return 0;
}

static void thing_xform(const scene_thing *t, morsim__xform *out) {
  if (t->p) morsim__passive_get_xform(t->p, out);
  else morsim__object_world_xform(t->o, out);
}

/* MORSE sets the object's world position (and, if given, its world
 * orientation): a robot or a passive object moves; a component moves
 * relative to its robot, which stays where it is, and a mounted one
 * relative to its mount (BGE kept a child's offset from its parent, the
 * PTU's TiltBase), so that it is where it was put whatever its mount's
 * joints are, and moves with them from there; what is mounted on it
 * moves with it. */
static int mounted_on(const morsim__object *d, const morsim__object *o) {
  /* bounded: a parent is given before its child (api/scene.c), no cycle */
  for (const morsim__object *p = d->parent; p; p = p->parent)
    if (p == o) return 1;
  return 0;
}

/* BGE moved an object's children with it: what is mounted on `o`
 * (directly or on what is) keeps its pose relative to `o`, each at-rest
 * pose in the robot moved by o's move, after * before^-1. */
static int carry_mounted(const morsim_world *w, const morsim__object *o,
                         const morsim__xform *before, const morsim__xform *after) {
  morsim__xform id, inv, delta;
  morsim__xform_identity(&id);
  morsim__xform_relative(before, &id, &inv);
  morsim__xform_compose(after, &inv, &delta);
  for (int i = 0; i < w->nobjects; i++) {
    morsim__object *d = w->objects[i];
    if (d == o || d->robot != o->robot || !mounted_on(d, o)) continue;
    morsim__xform moved;
    morsim__xform_compose(&delta, morsim__object_local(d), &moved);
    if (morsim__object_set_local(d, &moved) < 0) return -2;
  }
  return 0;
}

static int move_thing(const morsim_world *w, const scene_thing *t, const morsim__xform *to) {
  if (t->p) return morsim__passive_set_xform(t->p, to);
  if (!t->o->robot && !t->o->body) { /* FakeRobot: no body, its pose is its own */
    if (!morsim__physics_in_world(to->p)) return -1;
    return morsim__object_set_local(t->o, to) < 0 ? -2 : 0;
  }
  if (!t->o->robot) return morsim__body_set_xform(t->o->body, to);
  if (!morsim__physics_in_world(to->p)) return -1;
  morsim__xform rel;
  if (t->o->parent) {
    /* world = robot * mounts * local: the new local is local * world^-1 * to */
    morsim__xform now, step;
    morsim__object_world_xform(t->o, &now);
    morsim__xform_relative(&now, to, &step);
    morsim__xform_compose(morsim__object_local(t->o), &step, &rel);
  } else {
    morsim__xform robot;
    morsim__object_world_xform(t->o->robot, &robot);
    morsim__xform_relative(&robot, to, &rel);
  }
  const morsim__xform before = *morsim__object_local(t->o);
  if (morsim__object_set_local(t->o, &rel) < 0) return -2; /* out of memory */
  return carry_mounted(w, t->o, &before, &rel);
}

static morsim__call_status set_object_position(morsim__call *c, morsim__object *self,
                                               const morsim__arg *a) {
  scene_thing thing;
  if (!find_thing(c, a[0].str, &thing)) return MORSIM__CALL_FAILED;
  if (thing.o && !thing.o->robot && !thing.o->body && !thing.o->type->robot->no_body) {
    morsim__buf_printf(c->error, "Object '%s' has no body to move.", a[0].str);
    return MORSIM__CALL_FAILED;
  }
  morsim__xform t;
  if (!thing.cam) thing_xform(&thing, &t);
  memcpy(t.p, a[1].vec, sizeof t.p);
  const cJSON *orient = a[2].json;
  double e[3];
  int has_orient = orient && !cJSON_IsNull(orient);
  if (has_orient) {
    int i = 0;
    if (!cJSON_IsArray(orient) || cJSON_GetArraySize(orient) != 3) goto bad;
    for (const cJSON *v = orient->child; v; v = v->next, i++) {
      if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble)) goto bad;
      e[i] = v->valuedouble;
    }
  }
  if (thing.cam) { /* no physics: anywhere finite, Blender's Euler XYZ */
    memcpy(thing.cam->p, a[1].vec, sizeof thing.cam->p);
    if (has_orient) morsim__camera_euler_to_R(e, thing.cam->R);
    return MORSIM__CALL_DONE;
  }
  if (has_orient) {
    double p[3];
    memcpy(p, t.p, sizeof p);
    morsim__xform_from_euler(&t, p, e[0], e[1], e[2]);
  }
  int moved = move_thing(c->world, &thing, &t);
  if (moved == -2) {
    morsim__buf_puts(c->error, "out of memory");
    return MORSIM__CALL_FAILED;
  }
  if (moved < 0) {
    morsim__buf_printf(c->error, "Position of '%s' out of range: every coordinate must be within "
                       "%g m", a[0].str, MORSIM__WORLD_LIMIT);
    return MORSIM__CALL_FAILED;
  }
  return MORSIM__CALL_DONE;
bad:
  morsim__buf_puts(c->error, "Socket service manager: wrong parameter type for service "
                             "set_object_position. orientation must be null or [roll, pitch, yaw]");
  return MORSIM__CALL_FAILED;
}

/* MORSE answers with the argument as it was given: `1` echoes 1, not true,
 * and `1.0` echoes 1.0. */
static void echo_flag(morsim__jw *jw, const cJSON *v) {
  if (cJSON_IsBool(v)) {
    morsim__jw_bool(jw, cJSON_IsTrue(v));
  } else if (!morsim__json_float_text(v) && v->valuedouble == floor(v->valuedouble) &&
             fabs(v->valuedouble) < 9007199254740992.0) {
    morsim__jw_int(jw, (long long)v->valuedouble);
  } else {
    morsim__jw_double(jw, v->valuedouble);
  }
}

static morsim__call_status set_object_dynamics(morsim__call *c, morsim__object *self,
                                               const morsim__arg *a) {
  scene_thing thing;
  if (!find_thing(c, a[0].str, &thing)) return MORSIM__CALL_FAILED;
  if (thing.p) {
    morsim__passive_set_dynamics(thing.p, a[1].num != 0); /* static geometry: nothing to do */
  } else if (thing.o) { /* the CameraFP has no dynamics */
    morsim__object *robot = thing.o->robot ? thing.o->robot : thing.o;
    if (robot->body) morsim__body_set_dynamics(robot->body, a[1].num != 0);
  }
  echo_flag(&c->result, a[1].json);
  return MORSIM__CALL_DONE;
}

static morsim__call_status set_object_visibility(morsim__call *c, morsim__object *self,
                                                 const morsim__arg *a) {
  /* Headless: nothing is drawn, but the object must exist; a passive
   * object remembers it for the sensors that will look. */
  scene_thing thing;
  if (!find_thing(c, a[0].str, &thing)) return MORSIM__CALL_FAILED;
  /* BGE's setVisible takes integers (booleans) only: a float (1.0 too) is
   * refused, with the text its argument parser gave MORSE. */
  for (int i = 1; i <= 2; i++) {
    const cJSON *v = a[i].json;
    if (cJSON_IsNumber(v) && (morsim__json_float_text(v) || v->valuedouble != floor(v->valuedouble))) {
      morsim__buf_puts(c->error, "Socket service manager: wrong parameter type for service "
                                 "set_object_visibility. integer argument expected, got float");
      return MORSIM__CALL_FAILED;
    }
  }
  if (thing.p) thing.p->visible = a[1].num != 0;
  echo_flag(&c->result, a[1].json);
  return MORSIM__CALL_DONE;
}

/* ---- MORSE's CameraFP (world/camera.h; supervision_services.py) ---- */

static void put_matrix(morsim__jw *jw, const double m[16]) {
  morsim__jw_array_begin(jw);
  for (int i = 0; i < 4; i++) morsim__jw_vec(jw, m + 4 * i, 4);
  morsim__jw_array_end(jw);
}

/* A 4x4 list of lists of numbers (booleans count, as Python's do) into m;
 * MORSE's text otherwise, for any shape (Blender refused other sizes with
 * it; morsim also for what mathutils refused as a TypeError). */
static int get_matrix(morsim__call *c, const cJSON *v, double m[16]) {
  int i = 0;
  if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 4) goto bad;
  for (const cJSON *row = v->child; row; row = row->next) {
    if (!cJSON_IsArray(row) || cJSON_GetArraySize(row) != 4) goto bad;
    for (const cJSON *e = row->child; e; e = e->next, i++) {
      if (cJSON_IsBool(e)) m[i] = cJSON_IsTrue(e);
      else if (cJSON_IsNumber(e) && isfinite(e->valuedouble)) m[i] = e->valuedouble;
      else goto bad;
    }
  }
  return 1;
bad:
  morsim__buf_puts(c->error, "The Matrix must be 4x4 [[float]]");
  return 0;
}

/* MORSE returns the matrix it was given, as given. */
static void echo_matrix(morsim__jw *jw, const cJSON *v) {
  morsim__jw_array_begin(jw);
  for (const cJSON *row = v->child; row; row = row->next) {
    morsim__jw_array_begin(jw);
    for (const cJSON *e = row->child; e; e = e->next) echo_flag(jw, e);
    morsim__jw_array_end(jw);
  }
  morsim__jw_array_end(jw);
}

static morsim__call_status set_camarafp_far_clip(morsim__call *c, morsim__object *self,
                                                 const morsim__arg *a) {
  /* MORSE: `if far_clip > 0`, else it answers 0 (a bare SUCCESS) */
  if (a[0].num > 0) {
    c->world->camera.far = a[0].num;
    c->world->camera.proj_set = 0; /* the game engine computes it anew */
    echo_flag(&c->result, a[0].json);
  } else {
    morsim__jw_int(&c->result, 0);
  }
  return MORSIM__CALL_DONE;
}

static morsim__call_status set_camarafp_position(morsim__call *c, morsim__object *self,
                                                 const morsim__arg *a) {
  memcpy(c->world->camera.p, a[0].vec, sizeof c->world->camera.p);
  morsim__jw_array_begin(&c->result);
  for (const cJSON *e = a[0].json->child; e; e = e->next) echo_flag(&c->result, e);
  morsim__jw_array_end(&c->result);
  return MORSIM__CALL_DONE;
}

static morsim__call_status get_camarafp_position(morsim__call *c, morsim__object *self,
                                                 const morsim__arg *a) {
  morsim__jw_vec(&c->result, c->world->camera.p, 3);
  return MORSIM__CALL_DONE;
}

static morsim__call_status get_camarafp_transform(morsim__call *c, morsim__object *self,
                                                  const morsim__arg *a) {
  double m[16];
  morsim__camera_transform(&c->world->camera, m);
  put_matrix(&c->result, m);
  return MORSIM__CALL_DONE;
}

static morsim__call_status set_camarafp_transform(morsim__call *c, morsim__object *self,
                                                  const morsim__arg *a) {
  double m[16];
  if (!get_matrix(c, a[0].json, m)) return MORSIM__CALL_FAILED;
  /* The position is the last column, the orientation the 3x3 block as
   * given; the bottom row means nothing for a pose. */
  morsim__camera *cam = &c->world->camera;
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) cam->R[3 * i + j] = m[4 * i + j];
    cam->p[i] = m[4 * i + 3];
  }
  echo_matrix(&c->result, a[0].json);
  return MORSIM__CALL_DONE;
}

static morsim__call_status set_camarafp_projection_matrix(morsim__call *c, morsim__object *self,
                                                          const morsim__arg *a) {
  double m[16];
  if (!get_matrix(c, a[0].json, m)) return MORSIM__CALL_FAILED;
  memcpy(c->world->camera.proj, m, sizeof m);
  c->world->camera.proj_set = 1;
  echo_matrix(&c->result, a[0].json);
  return MORSIM__CALL_DONE;
}

static morsim__call_status get_camarafp_projection_matrix(morsim__call *c, morsim__object *self,
                                                          const morsim__arg *a) {
  double m[16];
  morsim__camera_projection(&c->world->camera, m);
  put_matrix(&c->result, m);
  return MORSIM__CALL_DONE;
}

static morsim__call_status set_log_level(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  /* Python logging's level names, as MORSE passed them to setLevel. */
  static const struct {
    const char *name;
    int level;
  } names[] = {{"CRITICAL", MORSIM_LOG_ERROR}, {"FATAL", MORSIM_LOG_ERROR},
               {"ERROR", MORSIM_LOG_ERROR},    {"WARNING", MORSIM_LOG_WARNING},
               {"WARN", MORSIM_LOG_WARNING},   {"INFO", MORSIM_LOG_INFO},
               {"DEBUG", MORSIM_LOG_DEBUG},    {"NOTSET", MORSIM_LOG_DEBUG}};
  const cJSON *v = a[1].json;
  int level = -1;
  if (cJSON_IsString(v)) {
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
      if (strcmp(v->valuestring, names[i].name) == 0) level = names[i].level;
    if (level < 0) {
      morsim__buf_printf(c->error, "Unknown level: '%s'", v->valuestring);
      return MORSIM__CALL_FAILED;
    }
  } else if (cJSON_IsBool(v) ||
             (cJSON_IsNumber(v) && !morsim__json_float_text(v) && v->valuedouble == floor(v->valuedouble) &&
              fabs(v->valuedouble) < 1e15)) {
    /* setLevel takes any integer (a bool is one, 30.0 is not): Python's numeric levels */
    double n = cJSON_IsBool(v) ? cJSON_IsTrue(v) : v->valuedouble;
    level = n >= 40 ? MORSIM_LOG_ERROR : n >= 30 ? MORSIM_LOG_WARNING : n >= 20 ? MORSIM_LOG_INFO
                                                                              : MORSIM_LOG_DEBUG;
  } else {
    /* Python's TypeError, which MORSE reported as a parameter type error */
    morsim__buf_puts(c->error, "Socket service manager: wrong parameter type for service "
                               "set_log_level. Level not an integer or a valid string: ");
    if (cJSON_IsNull(v)) {
      morsim__buf_puts(c->error, "None");
    } else if (cJSON_IsNumber(v)) {
      morsim__jw jw;
      morsim__jw_init(&jw, c->error);
      morsim__jw_double(&jw, v->valuedouble);
    } else {
      morsim__buf_puts(c->error, cJSON_IsArray(v) ? "a list" : "a dict");
    }
    return MORSIM__CALL_FAILED;
  }
  /* One logger per world: the level applies to every component. */
  c->world->log_level = level;
  return MORSIM__CALL_DONE;
}

/* Streamed components in name order: the same on every run. */
static int streamed(morsim_world *w, morsim__object **out, int max) {
  int n = 0;
  for (int i = 0; i < w->nobjects && n < max; i++)
    if (w->objects[i]->stream) out[n++] = w->objects[i];
  for (int i = 1; i < n; i++)
    for (int j = i; j > 0 && strcmp(out[j - 1]->name, out[j]->name) > 0; j--) {
      morsim__object *t = out[j];
      out[j] = out[j - 1];
      out[j - 1] = t;
    }
  return n;
}

static morsim__call_status list_streams(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  morsim_world *w = c->world;
  morsim__object **s = malloc(sizeof *s * (size_t)(w->nobjects + 1));
  if (!s) return MORSIM__CALL_FAILED;
  int n = streamed(w, s, w->nobjects);
  morsim__jw_array_begin(&c->result);
  for (int i = 0; i < n; i++) morsim__jw_string(&c->result, s[i]->name);
  morsim__jw_array_end(&c->result);
  free(s);
  return MORSIM__CALL_DONE;
}

static morsim__call_status get_stream_port(morsim__call *c, morsim__object *self,
                                           const morsim__arg *a) {
  morsim__object *o = morsim__world_find(c->world, a[0].str);
  if (!o) { /* a fleet's aggregate stream (world/fleet.h, a morsim extension) */
    int in = 0;
    morsim__fleet *f = morsim__fleet_find_stream(c->world, a[0].str, &in);
    int port = f ? (in ? f->actuator_port : f->sensor_port) : 0;
    if (port > 0) {
      morsim__jw_int(&c->result, port);
      return MORSIM__CALL_DONE;
    }
  }
  if (!o || !o->stream || morsim__object_stream_port(o) <= 0) {
    morsim__buf_printf(c->error, "Stream unavailable for component %s", a[0].str);
    return MORSIM__CALL_FAILED;
  }
  morsim__jw_int(&c->result, morsim__object_stream_port(o));
  return MORSIM__CALL_DONE;
}

static morsim__call_status get_all_stream_ports(morsim__call *c, morsim__object *self,
                                                const morsim__arg *a) {
  morsim_world *w = c->world;
  morsim__object **s = malloc(sizeof *s * (size_t)(w->nobjects + 1));
  if (!s) return MORSIM__CALL_FAILED;
  int n = streamed(w, s, w->nobjects);
  morsim__jw_object_begin(&c->result);
  for (int i = 0; i < n; i++) {
    if (morsim__object_stream_port(s[i]) <= 0) continue;
    morsim__jw_key(&c->result, s[i]->name);
    morsim__jw_int(&c->result, morsim__object_stream_port(s[i]));
  }
  morsim__jw_object_end(&c->result);
  free(s);
  return MORSIM__CALL_DONE;
}

/* A morsim extension (doc/fleet-streams.md): every fleet, {name: {"robots":
 * count, "sensor": short name or null, "actuator": ..., "streams": {stream
 * name: port}}}. MORSE clients never ask for it. */
static morsim__call_status list_fleets(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  (void)self, (void)a;
  morsim_world *w = c->world;
  morsim__jw *jw = &c->result;
  morsim__jw_object_begin(jw);
  for (int i = 0; i < w->nfleets; i++) {
    const morsim__fleet *f = w->fleets[i];
    morsim__jw_key(jw, f->name);
    morsim__jw_object_begin(jw);
    morsim__jw_key(jw, "robots");
    morsim__jw_int(jw, f->nmembers);
    morsim__jw_key(jw, "sensor");
    if (f->sensor) morsim__jw_string(jw, f->sensor);
    else morsim__jw_null(jw);
    morsim__jw_key(jw, "actuator");
    if (f->actuator) morsim__jw_string(jw, f->actuator);
    else morsim__jw_null(jw);
    morsim__jw_key(jw, "streams");
    morsim__jw_object_begin(jw);
    if (f->sensor_stream) {
      morsim__jw_key(jw, f->sensor_stream);
      morsim__jw_int(jw, f->sensor_port);
    }
    if (f->actuator_stream) {
      morsim__jw_key(jw, f->actuator_stream);
      morsim__jw_int(jw, f->actuator_port);
    }
    morsim__jw_object_end(jw);
    morsim__jw_object_end(jw);
  }
  morsim__jw_object_end(jw);
  return MORSIM__CALL_DONE;
}

/* The fleet's members in record order (the order of every aggregate line). */
static morsim__call_status fleet_robots(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  (void)self;
  morsim_world *w = c->world;
  for (int i = 0; i < w->nfleets; i++) {
    const morsim__fleet *f = w->fleets[i];
    if (strcmp(f->name, a[0].str) != 0) continue;
    morsim__jw_array_begin(&c->result);
    for (int k = 0; k < f->nmembers; k++) morsim__jw_string(&c->result, f->robots[k]->name);
    morsim__jw_array_end(&c->result);
    return MORSIM__CALL_DONE;
  }
  morsim__buf_printf(c->error, "No fleet named %s", a[0].str);
  return MORSIM__CALL_FAILED;
}

static const morsim__param name_param[] = {{"component_name", MORSIM__P_STRING, NULL}};
static const morsim__param fleet_param[] = {{"fleet", MORSIM__P_STRING, NULL}};
static const morsim__param stream_param[] = {{"name", MORSIM__P_STRING, NULL}};
static const morsim__param position_params[] = {
    {"object_name", MORSIM__P_STRING, NULL},
    {"position", MORSIM__P_VEC3, NULL},
    {"orientation", MORSIM__P_ANY, "null"},
};
static const morsim__param dynamics_params[] = {
    {"object_name", MORSIM__P_STRING, NULL},
    {"state", MORSIM__P_BOOL, NULL},
};
static const morsim__param visibility_params[] = {
    {"object_name", MORSIM__P_STRING, NULL},
    {"visible", MORSIM__P_BOOL, NULL},
    {"do_children", MORSIM__P_BOOL, NULL},
};
static const morsim__param far_clip_param[] = {{"far_clip", MORSIM__P_NUMBER, NULL}};
static const morsim__param camera_position_param[] = {{"position", MORSIM__P_VEC3, NULL}};
static const morsim__param transform_param[] = {{"transform", MORSIM__P_ANY, NULL}};
static const morsim__param projection_param[] = {{"projection_matrix", MORSIM__P_ANY, NULL}};
static const morsim__param log_params[] = {
    {"component", MORSIM__P_STRING, NULL},
    {"level", MORSIM__P_ANY, NULL},
};

#define SYNC(name, fn, params) MORSIM__SERVICE(name, fn, params, 0, MORSIM__POLICY_NONE)
#define SYNC0(name, fn) MORSIM__SERVICE_NOARGS(name, fn)

static const morsim__service simulation_services[] = {
    SYNC("activate", activate, name_param),
    SYNC("deactivate", deactivate, name_param),
    SYNC0("details", details),
    SYNC("fleet_robots", fleet_robots, fleet_param),
    SYNC0("get_all_stream_ports", get_all_stream_ports),
    SYNC0("get_camarafp_position", get_camarafp_position),
    SYNC0("get_camarafp_projection_matrix", get_camarafp_projection_matrix),
    SYNC0("get_camarafp_transform", get_camarafp_transform),
    SYNC0("get_scene_objects", get_scene_objects),
    SYNC("get_stream_port", get_stream_port, stream_param),
    SYNC0("list_fleets", list_fleets),
    SYNC0("list_robots", list_robots),
    SYNC0("list_streams", list_streams),
    SYNC0("quit", quit),
    SYNC0("reset_objects", reset_objects),
    SYNC0("restore_dynamics", restore_dynamics),
    SYNC("set_camarafp_far_clip", set_camarafp_far_clip, far_clip_param),
    SYNC("set_camarafp_position", set_camarafp_position, camera_position_param),
    SYNC("set_camarafp_projection_matrix", set_camarafp_projection_matrix, projection_param),
    SYNC("set_camarafp_transform", set_camarafp_transform, transform_param),
    SYNC("set_log_level", set_log_level, log_params),
    SYNC("set_object_dynamics", set_object_dynamics, dynamics_params),
    SYNC("set_object_position", set_object_position, position_params),
    SYNC("set_object_visibility", set_object_visibility, visibility_params),
    SYNC0("suspend_dynamics", suspend_dynamics),
    SYNC0("terminate", quit),
};

const morsim__builtin morsim__svc_simulation = {.name = "simulation",
                                                MORSIM__SERVICES(simulation_services)};
