/* Scene files (doc/scene-format.md): one JSON document describing what the
 * builder API would otherwise build call by call. Every key is checked, so
 * a typo is an error naming it rather than a silently ignored setting. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/api_internal.h"
#include "morsim/morsim.h"
#include "api/environments.h"
#include "components/modifier.h"
#include "proto/jsonin.h"
#include "proto/request.h"
#include "world/fleet.h"
#include "world/record.h"
#include "world/passive.h"
#include "world/world.h"

typedef struct loader {
  morsim_world *w;
  char where[160]; /* the object being loaded, for messages */
} loader;

static int bad(loader *L, const char *fmt, const char *detail) {
  char msg[256];
  snprintf(msg, sizeof msg, fmt, detail);
  return morsim__world_fail(L->w, MORSIM_EPARSE, "scene: %s%s%s", L->where, *L->where ? ": " : "", msg);
}

static int only_keys(loader *L, const cJSON *obj, const char *const *allowed) {
  for (const cJSON *k = obj->child; k; k = k->next) {
    int ok = 0;
    for (const char *const *a = allowed; *a; a++)
      if (strcmp(*a, k->string) == 0) ok = 1;
    if (!ok) return bad(L, "unknown key '%s'", k->string);
  }
  return 0;
}

static int get_number(loader *L, const cJSON *obj, const char *key, double *out) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
  if (!v || cJSON_IsNull(v)) return 0;
  if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble)) return bad(L, "'%s' must be a finite number", key);
  *out = v->valuedouble;
  return 1;
}

static int get_bool(loader *L, const cJSON *obj, const char *key, int *out) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
  if (!v || cJSON_IsNull(v)) return 0;
  if (!cJSON_IsBool(v)) return bad(L, "'%s' must be true or false", key);
  *out = cJSON_IsTrue(v);
  return 1;
}

static const char *get_string(loader *L, const cJSON *obj, const char *key, int *rc) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
  *rc = 0;
  if (!v || cJSON_IsNull(v)) return NULL;
  if (!cJSON_IsString(v)) {
    *rc = bad(L, "'%s' must be a string", key);
    return NULL;
  }
  return v->valuestring;
}

static int get_vec(loader *L, const cJSON *obj, const char *key, double *out, int n) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
  if (!v || cJSON_IsNull(v)) return 0;
  if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != n) return bad(L, "'%s' has the wrong shape", key);
  int i = 0;
  for (const cJSON *e = v->child; e; e = e->next, i++) {
    if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) return bad(L, "'%s' must hold finite numbers", key);
    out[i] = e->valuedouble;
  }
  return 1;
}

#define TRY(expr)            \
  do {                       \
    int rc_ = (expr);        \
    if (rc_ < 0) return rc_; \
  } while (0)

static int load_pose(loader *L, const cJSON *obj, const char *name, double base_z) {
  double pose[6] = {0}, tr[3] = {0}, rot[3] = {0};
  int has_pose, has_tr, has_rot;
  TRY(has_pose = get_vec(L, obj, "pose", pose, 6));
  TRY(has_tr = get_vec(L, obj, "translate", tr, 3));
  TRY(has_rot = get_vec(L, obj, "rotate", rot, 3));
  if (has_pose && (has_tr || has_rot)) return bad(L, "give '%s' or translate/rotate, not both", "pose");
  if (!has_pose && !has_tr && !has_rot) return 0;
  morsim_pose p;
  if (has_pose) {
    p = (morsim_pose){pose[0], pose[1], pose[2], pose[3], pose[4], pose[5]};
  } else {
    /* MORSE's builder adds translate() to the model's rest location. */
    p = (morsim_pose){tr[0], tr[1], base_z + tr[2], rot[0], rot[1], rot[2]};
  }
  return morsim_object_set_pose(L->w, name, &p);
}

static int load_properties(loader *L, const cJSON *obj, const char *name) {
  const cJSON *props = cJSON_GetObjectItemCaseSensitive(obj, "properties");
  if (!props || cJSON_IsNull(props)) return 0;
  if (!cJSON_IsObject(props)) return bad(L, "'%s' must be an object", "properties");
  for (const cJSON *p = props->child; p; p = p->next) {
    /* cJSON prints a non-finite number as null: an Infinity (Orientation's
     * speed, as json.dumps writes float('inf')) stays one. */
    int nonfinite = cJSON_IsNumber(p) && !isfinite(p->valuedouble);
    const char *word = isnan(p->valuedouble) ? "NaN" : p->valuedouble > 0 ? "Infinity" : "-Infinity";
    char *text = nonfinite ? strdup(word) : cJSON_PrintUnformatted(p);
    if (!text) return morsim__world_fail(L->w, MORSIM_ENOMEM, "out of memory");
    /* As MORSE's builder: declared names are checked, others kept free. */
    int rc = morsim_object_set_game_property(L->w, name, p->string, text);
    if (nonfinite)
      free(text);
    else
      cJSON_free(text);
    if (rc < 0) return rc;
  }
  return 0;
}

/* The common head of a robot or component entry: an object with a name,
 * a type and only the allowed keys. `what` names it in messages. */
static int entry_head(loader *L, const cJSON *e, const char *what, const char *const *keys,
                      const char **name, const char **type) {
  if (!cJSON_IsObject(e)) return bad(L, "a %s must be an object", what);
  int rc;
  *name = get_string(L, e, "name", &rc);
  TRY(rc);
  *type = get_string(L, e, "type", &rc);
  TRY(rc);
  if (!*name || !*type) return bad(L, "a %s needs a name and a type", what);
  snprintf(L->where, sizeof L->where, "%s %s", what, *name);
  return only_keys(L, e, keys);
}

/* The builder's alter(...) calls, in order: [{"name": "Noise",
 * "properties": {"pos_std": 0.1}}, ...] (components/modifier.h). */
static int load_modifiers(loader *L, const cJSON *c, const char *name) {
  static const char *const keys[] = {"name", "properties", NULL};
  const cJSON *mods = cJSON_GetObjectItemCaseSensitive(c, "modifiers");
  if (!mods || cJSON_IsNull(mods)) return 0;
  if (!cJSON_IsArray(mods)) return bad(L, "'%s' must be a list", "modifiers");
  morsim__object *o = morsim__world_find(L->w, name);
  for (const cJSON *m = mods->child; m; m = m->next) {
    if (!cJSON_IsObject(m)) return bad(L, "a %s must be an object", "modifier");
    TRY(only_keys(L, m, keys));
    int rc;
    const char *mod = get_string(L, m, "name", &rc);
    TRY(rc);
    if (!mod) return bad(L, "a %s needs a name", "modifier");
    const cJSON *params = cJSON_GetObjectItemCaseSensitive(m, "properties");
    morsim__buf err = MORSIM__BUF_INIT;
    rc = morsim__object_add_modifier(o, mod, params, &err);
    if (rc < 0) morsim__world_fail(L->w, rc, "scene: %s: %s", L->where, err.data ? err.data : "");
    morsim__buf_free(&err);
    TRY(rc);
  }
  return 0;
}

/* "parent": the component `name` is mounted on (MORSE's ptu.append(camera)),
 * one given before it on the same robot; the robot's own name means none. */
static int load_parent(loader *L, const cJSON *c, const char *name) {
  int rc;
  const char *parent = get_string(L, c, "parent", &rc);
  TRY(rc);
  if (!parent) return 0;
  morsim__object *o = morsim__world_find(L->w, name);
  morsim__object *p = morsim__world_find(L->w, parent);
  if (p && p == o->robot) return 0;
  if (!p || p == o || p->robot != o->robot)
    return bad(L, "'parent' must name a component given before it on the same robot, not '%s'",
               parent);
  o->parent = p;
  return 0;
}

static int load_component(loader *L, const cJSON *c) {
  static const char *const keys[] = {"name", "type", "parent", "pose", "translate", "rotate",
                                     "frequency", "level", "properties", "stream", "services",
                                     "modifiers", NULL};
  const char *name, *type;
  int rc;
  TRY(entry_head(L, c, "component", keys, &name, &type));
  TRY(morsim_component_add(L->w, type, name));
  TRY(load_parent(L, c, name));
  TRY(load_pose(L, c, name, 0.0));
  double f;
  int has;
  TRY(has = get_number(L, c, "frequency", &f));
  if (has) TRY(morsim_component_set_frequency(L->w, name, f));
  const char *level = get_string(L, c, "level", &rc);
  TRY(rc);
  if (level) TRY(morsim_component_set_level(L->w, name, level));
  TRY(load_properties(L, c, name));
  const cJSON *stream = cJSON_GetObjectItemCaseSensitive(c, "stream");
  if (stream && !cJSON_IsNull(stream)) {
    static const char *const skeys[] = {"port", NULL};
    if (!cJSON_IsObject(stream)) return bad(L, "'%s' must be null or {\"port\": N}", "stream");
    TRY(only_keys(L, stream, skeys));
    double port = 0;
    TRY(get_number(L, stream, "port", &port));
    if (port != floor(port) || port < 0 || port > 65535)
      return bad(L, "'%s' must be an integer from 0 to 65535", "stream.port");
    TRY(morsim_component_add_stream(L->w, name, (int)port));
  }
  int services = 0;
  TRY(get_bool(L, c, "services", &services));
  if (services) TRY(morsim_component_add_service(L->w, name));
  return load_modifiers(L, c, name);
}

static int load_robot(loader *L, const cJSON *r) {
  static const char *const keys[] = {"name", "type", "pose", "translate", "rotate", "properties",
                                     "services", "kinematic", "node", "components", NULL};
  const char *name, *type;
  TRY(entry_head(L, r, "robot", keys, &name, &type));
  TRY(morsim_robot_add(L->w, type, name));
  morsim__object *o = morsim__world_find(L->w, name);
  TRY(load_pose(L, r, name, o->type->robot->rest_z));
  TRY(load_properties(L, r, name));
  int services = 0;
  TRY(get_bool(L, r, "services", &services));
  if (services) TRY(morsim_component_add_service(L->w, name));
  int kinematic = 0;
  TRY(get_bool(L, r, "kinematic", &kinematic));
  if (kinematic) TRY(morsim_robot_set_kinematic(L->w, name, 1));
  int rc;
  const char *node = get_string(L, r, "node", &rc); /* doc/cluster.md */
  TRY(rc);
  if (node && !morsim__node_name_valid(node))
    return bad(L, "'node' must be 1 to 31 bytes of A-Z, a-z, 0-9, '_' and '-', not '%.40s'", node);
  if (node) TRY(morsim_robot_set_node(L->w, name, node));
  const cJSON *comps = cJSON_GetObjectItemCaseSensitive(r, "components");
  if (comps && !cJSON_IsNull(comps)) {
    if (!cJSON_IsArray(comps)) return bad(L, "'%s' must be a list", "components");
    for (const cJSON *c = comps->child; c; c = c->next) TRY(load_component(L, c));
  }
  return 0;
}

/* ------------------------------------------- passive objects and zones */

/* A passive's name: MORSE's Blender names, so dots are allowed
 * ("Plane.001"); never empty, no spaces or control bytes, valid UTF-8, and
 * not used by anything else in the scene. */
static int passive_name(loader *L, const char *name) {
  size_t len = strlen(name), bad_at;
  int ok = len > 0 && len < 128 && morsim__utf8_valid(name, len, &bad_at);
  for (size_t i = 0; ok && i < len; i++) ok = (unsigned char)name[i] > ' ' && name[i] != 0x7f;
  if (!ok) return bad(L, "invalid name '%s': 1 to 127 bytes of UTF-8 without spaces", name);
  if (morsim__world_name_taken(L->w, name)) {
    if (morsim__world_name_reserved(name))
      bad(L, "the name '%s' is reserved for the simulator's own services", name);
    else
      bad(L, "the name '%s' is already in use", name);
    return MORSIM_EEXIST;
  }
  return 0;
}

/* pose, or translate/rotate (added to the origin: a passive has no rest
 * pose of its own), into both the start pose and the current one. */
static int passive_pose(loader *L, const cJSON *e, morsim__passive *p) {
  double pose[6] = {0}, tr[3] = {0}, rot[3] = {0};
  int has_pose, has_tr, has_rot;
  TRY(has_pose = get_vec(L, e, "pose", pose, 6));
  TRY(has_tr = get_vec(L, e, "translate", tr, 3));
  TRY(has_rot = get_vec(L, e, "rotate", rot, 3));
  if (has_pose && (has_tr || has_rot)) return bad(L, "give '%s' or translate/rotate, not both", "pose");
  if (!has_pose) {
    memcpy(pose, tr, sizeof tr);
    memcpy(pose + 3, rot, sizeof rot);
  }
  if (!morsim__physics_in_world(pose)) {
    bad(L, "the position is out of range (every coordinate within %s m)", "+-1e5");
    return MORSIM_ERANGE;
  }
  morsim__xform_from_euler(&p->start, pose, pose[3], pose[4], pose[5]);
  p->pose = p->start;
  return 0;
}

/* Free properties: any JSON values, kept as given for sensors to filter on. */
static int passive_properties(loader *L, const cJSON *e, morsim__passive *p) {
  const cJSON *props = cJSON_GetObjectItemCaseSensitive(e, "properties");
  if (!props || cJSON_IsNull(props)) return 0;
  if (!cJSON_IsObject(props)) return bad(L, "'%s' must be an object", "properties");
  cJSON *copy = cJSON_Duplicate(props, 1);
  if (!copy) return morsim__world_fail(L->w, MORSIM_ENOMEM, "out of memory");
  cJSON_Delete(p->properties);
  p->properties = copy;
  return 0;
}

/* Sizes from 1 mm to 100 km: ODE aborts the process on the inertia of a
 * body it cannot invert, which a vanishing size gives. */
#define MIN_SIZE 1e-3

static int positive_number(loader *L, const cJSON *e, const char *key, double *out) {
  int has;
  TRY(has = get_number(L, e, key, out));
  if (!has) return bad(L, "'%s' is missing", key);
  if (!(*out >= MIN_SIZE && *out <= MORSIM__WORLD_LIMIT)) {
    bad(L, "'%s' must be a number from 0.001 to 1e5 (m)", key);
    return MORSIM_ERANGE;
  }
  return 0;
}

static int positive_size(loader *L, const cJSON *e, double size[3]) {
  int has;
  TRY(has = get_vec(L, e, "size", size, 3));
  if (!has) return bad(L, "'%s' is missing", "size");
  for (int i = 0; i < 3; i++)
    if (!(size[i] >= MIN_SIZE && size[i] <= MORSIM__WORLD_LIMIT)) {
      bad(L, "'%s' must hold numbers from 0.001 to 1e5 (m)", "size");
      return MORSIM_ERANGE;
    }
  return 0;
}

/* Meshes beyond this many triangles are refused (a scene file is input). */
#define MAX_MESH_TRIANGLES (1 << 20)

/* A mesh given inline (what the shipped environments hold, tools/blend2env.py):
 * `vertices` [x0, y0, z0, x1, ...] (m, in the object's frame) and `triangles`
 * [a0, b0, c0, a1, ...] (indices into the vertices, from 0). */
static int passive_mesh_inline(loader *L, const cJSON *e, morsim__passive *p) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(e, "vertices");
  const cJSON *t = cJSON_GetObjectItemCaseSensitive(e, "triangles");
  if (!cJSON_IsArray(v) || !cJSON_IsArray(t))
    return bad(L, "'%s' and 'triangles' must both be lists", "vertices");
  int nv = cJSON_GetArraySize(v), nt = cJSON_GetArraySize(t);
  if (nv < 9 || nv % 3 != 0) return bad(L, "'%s' must hold x, y, z of 3 vertices or more", "vertices");
  if (nt < 3 || nt % 3 != 0 || nt / 3 > MAX_MESH_TRIANGLES)
    return bad(L, "'%s' must hold 3 indices per triangle, 1 to 1048576 triangles", "triangles");
  morsim__mesh m = {malloc(sizeof(double) * (size_t)nv), nv / 3, malloc(sizeof(unsigned) * (size_t)nt), nt / 3};
  if (!m.vertices || !m.triangles) {
    morsim__mesh_free(&m);
    return morsim__world_fail(L->w, MORSIM_ENOMEM, "out of memory");
  }
  int i = 0, rc = 0;
  for (const cJSON *x = v->child; x && rc == 0; x = x->next, i++) {
    if (!cJSON_IsNumber(x) || !(fabs(x->valuedouble) <= MORSIM__WORLD_LIMIT))
      rc = bad(L, "'%s' must hold finite numbers within +-1e5 m", "vertices");
    else m.vertices[i] = x->valuedouble;
  }
  i = 0;
  for (const cJSON *x = t->child; x && rc == 0; x = x->next, i++) {
    if (!cJSON_IsNumber(x) || x->valuedouble != floor(x->valuedouble) || x->valuedouble < 0 ||
        x->valuedouble >= m.n_vertices)
      rc = bad(L, "'%s' must hold indices of the vertices (integers from 0)", "triangles");
    else m.triangles[i] = (unsigned)x->valuedouble;
  }
  if (rc < 0) {
    morsim__mesh_free(&m);
    return rc;
  }
  p->mesh = m;
  return 0;
}

/* A mesh: the triangles of the OBJ file `file` (a path, relative to the
 * working directory), scaled by `scale` [x, y, z] (default 1), or given
 * inline. */
static int passive_mesh(loader *L, const cJSON *e, morsim__passive *p) {
  int rc, has;
  const char *file = get_string(L, e, "file", &rc);
  TRY(rc);
  int inline_mesh = cJSON_GetObjectItemCaseSensitive(e, "vertices") ||
                    cJSON_GetObjectItemCaseSensitive(e, "triangles");
  if (inline_mesh && (file || cJSON_GetObjectItemCaseSensitive(e, "scale")))
    return bad(L, "give '%s' (and scale) or vertices and triangles, not both", "file");
  if (inline_mesh) return passive_mesh_inline(L, e, p);
  if (!file) return bad(L, "'%s' is missing (a mesh's Wavefront OBJ file, or vertices and triangles)", "file");
  double scale[3] = {1, 1, 1};
  TRY(has = get_vec(L, e, "scale", scale, 3));
  for (int i = 0; has && i < 3; i++)
    if (!(scale[i] > 0 && scale[i] <= 1e5)) {
      bad(L, "'%s' must hold numbers above 0 and at most 1e5", "scale");
      return MORSIM_ERANGE;
    }
  char err[512];
  if (morsim__mesh_load_obj(file, scale, MAX_MESH_TRIANGLES, &p->mesh, err, sizeof err) < 0) {
    bad(L, "%s", err);
    return MORSIM_ENOENT;
  }
  return 0;
}

/* The shape and the keys that size it: box `size`, sphere `radius`,
 * cylinder `radius` and `length` (along its local z), plane and none
 * nothing. A key of another shape is an error naming it. */
static int passive_shape(loader *L, const cJSON *e, morsim__passive *p) {
  static const struct {
    const char *name;
    int shape;
    const char *keys[3];
  } shapes[] = {{"box", MORSIM__SHAPE_BOX, {"size"}},
                {"sphere", MORSIM__SHAPE_SPHERE, {"radius"}},
                {"cylinder", MORSIM__SHAPE_CYLINDER, {"radius", "length"}},
                {"plane", MORSIM__SHAPE_PLANE, {0}},
                {"mesh", MORSIM__SHAPE_MESH, {0}},
                {"none", MORSIM__SHAPE_NONE, {0}}};
  int rc;
  const char *shape = get_string(L, e, "shape", &rc);
  TRY(rc);
  if (!shape) return bad(L, "'%s' is missing (box, sphere, cylinder, plane, mesh or none)", "shape");
  size_t k = 0;
  while (k < sizeof shapes / sizeof shapes[0] && strcmp(shapes[k].name, shape) != 0) k++;
  if (k == sizeof shapes / sizeof shapes[0])
    return bad(L, "shape '%s' is not box, sphere, cylinder, plane, mesh or none", shape);
  p->shape = shapes[k].shape;
  static const char *const sizing[] = {"size", "radius", "length"};
  for (size_t i = 0; i < 3; i++) {
    int wanted = 0;
    for (size_t j = 0; j < 3 && shapes[k].keys[j]; j++) wanted |= strcmp(shapes[k].keys[j], sizing[i]) == 0;
    if (!wanted && cJSON_GetObjectItemCaseSensitive(e, sizing[i])) {
      char msg[96];
      snprintf(msg, sizeof msg, "'%s' does not size a %s", sizing[i], shape);
      return bad(L, "%s", msg);
    }
  }
  static const char *const mesh_keys[] = {"file", "scale", "vertices", "triangles"};
  if (p->shape != MORSIM__SHAPE_MESH)
    for (size_t i = 0; i < 4; i++)
      if (cJSON_GetObjectItemCaseSensitive(e, mesh_keys[i])) {
        char msg[96];
        snprintf(msg, sizeof msg, "'%s' is for a mesh, not a %s", mesh_keys[i], shape);
        return bad(L, "%s", msg);
      }
  switch (p->shape) {
  case MORSIM__SHAPE_MESH:
    return passive_mesh(L, e, p);
  case MORSIM__SHAPE_BOX:
    return positive_size(L, e, p->size);
  case MORSIM__SHAPE_SPHERE:
    return positive_number(L, e, "radius", &p->size[0]);
  case MORSIM__SHAPE_CYLINDER:
    TRY(positive_number(L, e, "radius", &p->size[0]));
    return positive_number(L, e, "length", &p->size[1]);
  default:
    return 0;
  }
}

static int load_object(loader *L, const cJSON *e) {
  static const char *const keys[] = {"name", "shape", "size", "radius", "length", "file",
                                     "scale", "vertices", "triangles", "mass", "friction", "pose",
                                     "translate", "rotate", "properties", NULL};
  if (!cJSON_IsObject(e)) return bad(L, "an %s must be an object", "object");
  int rc;
  const char *name = get_string(L, e, "name", &rc);
  TRY(rc);
  if (!name) return bad(L, "an %s needs a name", "object");
  snprintf(L->where, sizeof L->where, "object %s", name);
  TRY(only_keys(L, e, keys));
  TRY(passive_name(L, name));
  morsim__passive *p = morsim__passive_new(name, MORSIM__PASSIVE_OBJECT);
  if (!p) return morsim__world_fail(L->w, MORSIM_ENOMEM, "out of memory");
  if ((rc = morsim__world_add_passive(L->w, p)) < 0) {
    morsim__passive_free(p);
    return morsim__world_fail(L->w, rc, "out of memory");
  }
  /* From here on the world owns it: a failure below is undone with the
   * rest of the load. */
  TRY(passive_shape(L, e, p));
  int has;
  TRY(has = get_number(L, e, "mass", &p->mass));
  if (has && !(p->mass == 0 || (p->mass >= 1e-3 && p->mass <= 1e6))) {
    bad(L, "'%s' must be 0 (static) or from 0.001 to 1e6 kg", "mass");
    return MORSIM_ERANGE;
  }
  if (p->mass > 0 && (p->shape == MORSIM__SHAPE_PLANE || p->shape == MORSIM__SHAPE_MESH ||
                      p->shape == MORSIM__SHAPE_NONE))
    return bad(L, "'%s': only a box, a sphere or a cylinder can be dynamic", "mass");
  TRY(has = get_number(L, e, "friction", &p->friction));
  if (has && !(p->friction >= 0 && p->friction <= 1e3)) {
    bad(L, "'%s' must be a number from 0 to 1000", "friction");
    return MORSIM_ERANGE;
  }
  TRY(passive_pose(L, e, p));
  return passive_properties(L, e, p);
}

static int load_zone(loader *L, const cJSON *e) {
  static const char *const keys[] = {"name", "type", "size", "pose", "translate", "rotate",
                                     "properties", NULL};
  if (!cJSON_IsObject(e)) return bad(L, "a %s must be an object", "zone");
  int rc;
  const char *name = get_string(L, e, "name", &rc);
  TRY(rc);
  const char *type = get_string(L, e, "type", &rc);
  TRY(rc);
  if (!name || !type) return bad(L, "a %s needs a name and a type", "zone");
  snprintf(L->where, sizeof L->where, "zone %s", name);
  TRY(only_keys(L, e, keys));
  TRY(passive_name(L, name));
  morsim__passive *p = morsim__passive_new(name, MORSIM__PASSIVE_ZONE);
  if (!p) return morsim__world_fail(L->w, MORSIM_ENOMEM, "out of memory");
  if ((rc = morsim__world_add_passive(L->w, p)) < 0) {
    morsim__passive_free(p);
    return morsim__world_fail(L->w, rc, "out of memory");
  }
  p->zone_type = strdup(type);
  if (!p->zone_type) return morsim__world_fail(L->w, MORSIM_ENOMEM, "out of memory");
  /* MORSE's Zone is a 2 m cube scaled by `size`; here size is the extents. */
  p->size[0] = p->size[1] = p->size[2] = 2.0;
  if (cJSON_GetObjectItemCaseSensitive(e, "size")) TRY(positive_size(L, e, p->size));
  TRY(passive_pose(L, e, p));
  TRY(passive_properties(L, e, p));
  /* The game properties MORSE's builder gives every zone. */
  cJSON_DeleteItemFromObjectCaseSensitive(p->properties, "Zone_Tag");
  cJSON_DeleteItemFromObjectCaseSensitive(p->properties, "Type");
  if (!cJSON_AddTrueToObject(p->properties, "Zone_Tag") ||
      !cJSON_AddStringToObject(p->properties, "Type", type))
    return morsim__world_fail(L->w, MORSIM_ENOMEM, "out of memory");
  return 0;
}

/* A list of entries, each loaded by `fn`. */
static int load_list(loader *L, const cJSON *root, const char *key, int (*fn)(loader *, const cJSON *)) {
  const cJSON *list = cJSON_GetObjectItemCaseSensitive(root, key);
  if (!list || cJSON_IsNull(list)) return 0;
  /* Each entry names its own context once it has a name: none before
   * (not the previous entry's or section's). */
  L->where[0] = '\0';
  if (!cJSON_IsArray(list)) return bad(L, "'%s' must be a list", key);
  for (const cJSON *e = list->child; e; e = e->next) {
    L->where[0] = '\0';
    TRY(fn(L, e));
  }
  return 0;
}

/* MORSE's CameraFP as the builder's Environment placed it (set_camera_*);
 * what is not given keeps MORSE's default (world/camera.h). */
static int load_camera(loader *L, const cJSON *cam) {
  static const char *const keys[] = {"location", "rotation", "clip_start", "clip_end",
                                     "focal_length", NULL};
  snprintf(L->where, sizeof L->where, "environment.camera");
  if (!cJSON_IsObject(cam)) return bad(L, "'%s' must be an object", "camera");
  TRY(only_keys(L, cam, keys));
  morsim__camera c = L->w->camera;
  double p[3], e[3];
  int has;
  TRY(has = get_vec(L, cam, "location", p, 3));
  if (has) {
    memcpy(c.p, p, sizeof p);
    memcpy(c.start_p, p, sizeof p);
  }
  TRY(has = get_vec(L, cam, "rotation", e, 3));
  if (has) {
    morsim__camera_euler_to_R(e, c.R);
    memcpy(c.start_R, c.R, sizeof c.R);
  }
  TRY(get_number(L, cam, "clip_start", &c.near));
  TRY(get_number(L, cam, "clip_end", &c.far));
  TRY(get_number(L, cam, "focal_length", &c.lens));
  if (!(c.near > 0)) return bad(L, "'%s' must be positive", "clip_start");
  if (!(c.far > c.near)) return bad(L, "'%s' must be greater than clip_start", "clip_end");
  if (!(c.lens > 0)) return bad(L, "'%s' must be positive", "focal_length");
  L->w->camera = c;
  return 0;
}

static int load_environment(loader *L, const cJSON *e) {
  static const char *const keys[] = {"name", "time_strategy", "tick_rate", "time_scale",
                                     "relative_time", "gravity", "time_sync", "sync_port",
                                     "properties", "camera", "kinematic", NULL};
  snprintf(L->where, sizeof L->where, "environment");
  if (!cJSON_IsObject(e)) return bad(L, "'%s' must be an object", "environment");
  TRY(only_keys(L, e, keys));
  int rc, has, flag = 0; /* set before use whenever `has`: gcc -O3 cannot see it */
  double v;
  const char *name = get_string(L, e, "name", &rc);
  TRY(rc);
  if (name) TRY(morsim_world_set_environment(L->w, name));
  const char *strategy = get_string(L, e, "time_strategy", &rc);
  TRY(rc);
  if (strategy) {
    if (strcmp(strategy, "realtime") == 0) TRY(morsim_world_set_time_strategy(L->w, MORSIM_TIME_REALTIME));
    else if (strcmp(strategy, "fast") == 0) TRY(morsim_world_set_time_strategy(L->w, MORSIM_TIME_FAST));
    else if (strcmp(strategy, "unthrottled") == 0)
      TRY(morsim_world_set_time_strategy(L->w, MORSIM_TIME_UNTHROTTLED));
    else return bad(L, "time_strategy '%s' is not \"realtime\", \"fast\" or \"unthrottled\"", strategy);
  }
  TRY(has = get_number(L, e, "tick_rate", &v));
  if (has) TRY(morsim_world_set_tick_rate(L->w, v));
  TRY(has = get_number(L, e, "time_scale", &v));
  if (has) TRY(morsim_world_set_time_scale(L->w, v));
  TRY(has = get_bool(L, e, "relative_time", &flag));
  if (has) TRY(morsim_world_set_relative_time(L->w, flag));
  TRY(has = get_number(L, e, "gravity", &v));
  if (has) TRY(morsim_world_set_gravity(L->w, v));
  TRY(has = get_bool(L, e, "kinematic", &flag));
  if (has) TRY(morsim_world_set_kinematic(L->w, flag));
  int sync = L->w->time_sync;
  double port = 0;
  TRY(get_bool(L, e, "time_sync", &sync));
  TRY(get_number(L, e, "sync_port", &port));
  if (port != floor(port) || port < 0 || port > 65535)
    return bad(L, "'%s' must be an integer from 0 to 65535", "sync_port");
  TRY(morsim_world_set_time_sync(L->w, sync, (int)port));
  const cJSON *props = cJSON_GetObjectItemCaseSensitive(e, "properties");
  if (props && !cJSON_IsNull(props) && !cJSON_IsObject(props))
    return bad(L, "'%s' must be an object", "properties");
  /* Geodetic origin and friends: kept for the components that need them. */
  if (cJSON_IsObject(props) && morsim__world_set_env_properties(L->w, props) < 0)
    return bad(L, "%s", morsim_world_errmsg(L->w));
  const cJSON *cam = cJSON_GetObjectItemCaseSensitive(e, "camera");
  if (cam && !cJSON_IsNull(cam)) TRY(load_camera(L, cam));
  return 0;
}

/* ------------------------------------------------------------ cluster */

/* A setter's failure in the loader's words ("scene: cluster: ..."). */
static int cluster_fail(loader *L, int rc) {
  char msg[512];
  snprintf(msg, sizeof msg, "%s", morsim_world_errmsg(L->w));
  return morsim__world_fail(L->w, rc, "scene: %s: %s", L->where, msg);
}

static int whole_number(loader *L, const cJSON *e, const char *key, double lo, double hi, int *out) {
  double v = 0;
  int has;
  TRY(has = get_number(L, e, key, &v));
  if (!has) return 0;
  if (v != floor(v) || v < lo || v > hi) {
    char what[96];
    snprintf(what, sizeof what, "%s' must be an integer from %.0f to %.0f", key, lo, hi);
    return bad(L, "'%s", what);
  }
  *out = (int)v;
  return 1;
}

/* {"nodes": ["a", "b"], "rule": "hash" | "grid", "cell": 10.0, "time":
 * "lockstep" | "free", "skew": 5, "lease": 1.0, "domain": 0}, all optional
 * (doc/cluster.md). It configures the cluster; a world that is not a node
 * (no morsim_world_set_cluster_node) runs the whole scene anyway. */
static int load_cluster(loader *L, const cJSON *e) {
  static const char *const keys[] = {"nodes", "rule", "cell", "time", "skew", "lease", "domain", NULL};
  snprintf(L->where, sizeof L->where, "cluster");
  if (!cJSON_IsObject(e)) return bad(L, "'%s' must be an object", "cluster");
  TRY(only_keys(L, e, keys));
  int rc, has;
  const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(e, "nodes");
  morsim__buf list = MORSIM__BUF_INIT;
  if (nodes && !cJSON_IsNull(nodes)) {
    if (!cJSON_IsArray(nodes)) return bad(L, "'%s' must be a list of node names", "nodes");
    for (const cJSON *n = nodes->child; n; n = n->next) {
      if (!cJSON_IsString(n) || !n->valuestring[0] || strchr(n->valuestring, ',')) {
        morsim__buf_free(&list);
        return bad(L, "'%s' must be a list of node names", "nodes");
      }
      if (n != nodes->child) morsim__buf_puts(&list, ",");
      morsim__buf_puts(&list, n->valuestring);
    }
  }
  const char *rule = get_string(L, e, "rule", &rc);
  if (rc < 0) {
    morsim__buf_free(&list);
    return rc;
  }
  double cell = 0;
  if ((has = get_number(L, e, "cell", &cell)) < 0) {
    morsim__buf_free(&list);
    return has;
  }
  if (rule && strcmp(rule, "grid") != 0 && strcmp(rule, "hash") != 0) rc = bad(L, "'rule' must be \"hash\" or \"grid\", not '%.40s'", rule);
  else if (rule && strcmp(rule, "grid") == 0 && !has) rc = bad(L, "'%s' is missing: the grid's stripe width (m)", "cell");
  else if (has && !(rule && strcmp(rule, "grid") == 0)) rc = bad(L, "'%s' is for \"rule\": \"grid\" only", "cell");
  else if (rule && !list.len) rc = bad(L, "'%s' needs 'nodes' to choose from", "rule");
  else if (list.len || rule) {
    rc = morsim_world_set_cluster_rule(L->w, list.data, rule, cell);
    if (rc < 0) rc = cluster_fail(L, rc);
  }
  morsim__buf_free(&list);
  TRY(rc);
  const char *time = get_string(L, e, "time", &rc);
  TRY(rc);
  int skew = MORSIM_CLUSTER_DEFAULT_SKEW;
  TRY(has = whole_number(L, e, "skew", 1, 100000, &skew));
  int mode = MORSIM_CLUSTER_LOCKSTEP;
  if (time && strcmp(time, "free") == 0) mode = MORSIM_CLUSTER_FREE;
  else if (time && strcmp(time, "lockstep") != 0)
    return bad(L, "'time' must be \"lockstep\" or \"free\", not '%.40s'", time);
  if (has && mode != MORSIM_CLUSTER_FREE) return bad(L, "'%s' is for \"time\": \"free\" only", "skew");
  if (time && (rc = morsim_world_set_cluster_time(L->w, mode, skew)) < 0) return cluster_fail(L, rc);
  double lease = 0;
  TRY(has = get_number(L, e, "lease", &lease));
  if (has && (rc = morsim_world_set_cluster_lease(L->w, lease)) < 0) return cluster_fail(L, rc);
  int domain = 0;
  TRY(has = whole_number(L, e, "domain", 0, 232, &domain));
  if (has && (rc = morsim_world_set_cluster_domain(L->w, domain)) < 0) return cluster_fail(L, rc);
  return 0;
}

/* ------------------------------------------------------------- fleets */

static int fleet_port(loader *L, const cJSON *e, const char *key, int *out) {
  double port = 0;
  TRY(get_number(L, e, key, &port));
  if (port != floor(port) || port < 0 || port > 65535)
    return bad(L, "'%s' must be an integer from 0 to 65535", key);
  *out = (int)port;
  return 0;
}

/* {"name": "swarm", "robots": ["r0", ...] or "r*", "sensor": "pose",
 * "actuator": "motion", "sensor_port": N, "actuator_port": N}: a morsim
 * extension (world/fleet.h, doc/fleet-streams.md). After the robots. */
static int load_fleet(loader *L, const cJSON *e) {
  static const char *const keys[] = {"name", "robots", "sensor", "actuator", "sensor_port",
                                     "actuator_port", NULL};
  if (!cJSON_IsObject(e)) return bad(L, "a %s must be an object", "fleet");
  int rc;
  const char *name = get_string(L, e, "name", &rc);
  TRY(rc);
  if (!name) return bad(L, "a %s needs a name", "fleet");
  snprintf(L->where, sizeof L->where, "fleet %s", name);
  TRY(only_keys(L, e, keys));
  const char *sensor = get_string(L, e, "sensor", &rc);
  TRY(rc);
  const char *actuator = get_string(L, e, "actuator", &rc);
  TRY(rc);
  int sport = 0, aport = 0;
  TRY(fleet_port(L, e, "sensor_port", &sport));
  TRY(fleet_port(L, e, "actuator_port", &aport));
  const cJSON *robots = cJSON_GetObjectItemCaseSensitive(e, "robots");
  const char *pattern = NULL;
  const char **names = NULL;
  int n = 0;
  if (cJSON_IsString(robots)) {
    pattern = robots->valuestring;
  } else if (cJSON_IsArray(robots)) {
    n = cJSON_GetArraySize(robots);
    names = calloc((size_t)(n ? n : 1), sizeof *names);
    if (!names) return morsim__world_fail(L->w, MORSIM_ENOMEM, "out of memory");
    int i = 0;
    for (const cJSON *r = robots->child; r; r = r->next, i++) {
      if (!cJSON_IsString(r)) {
        free(names);
        return bad(L, "'%s' must hold robot names", "robots");
      }
      names[i] = r->valuestring;
    }
  } else {
    return bad(L, "'%s' must be a list of robot names or a glob pattern (\"r*\")", "robots");
  }
  rc = morsim__fleet_add(L->w, name, names, n, pattern, sensor, actuator, sport, aport);
  free(names);
  if (rc < 0) {
    char msg[512];
    snprintf(msg, sizeof msg, "%s", morsim_world_errmsg(L->w));
    morsim__world_fail(L->w, rc, "scene: %s", msg);
  }
  return rc;
}

/* The environment's objects come at start: a scene that takes one of
 * their names would load and then fail to start, so it fails here. */
static int environment_names_free(loader *L) {
  const char *json = morsim__environment_data(L->w->environment);
  if (!json) return 0;
  cJSON *root = cJSON_Parse(json);
  if (!root) return morsim__world_fail(L->w, MORSIM_ENOMEM, "out of memory");
  int rc = 0;
  static const char *const sections[] = {"objects", "zones"};
  for (int i = 0; i < 2 && rc == 0; i++) {
    const cJSON *list = cJSON_GetObjectItemCaseSensitive(root, sections[i]);
    for (const cJSON *e = list ? list->child : NULL; e && rc == 0; e = e->next) {
      const cJSON *name = cJSON_GetObjectItemCaseSensitive(e, "name");
      if (cJSON_IsString(name) && morsim__world_name_taken(L->w, name->valuestring))
        rc = morsim__world_fail(L->w, MORSIM_EEXIST,
                                "scene: the name '%s' is already in use by the environment %s",
                                name->valuestring, L->w->environment);
    }
  }
  cJSON_Delete(root);
  return rc;
}

/* The configuration a scene may change, kept to undo a failed load. */
typedef struct snapshot {
  int nobjects, npassives, nfleets, time_strategy, relative_time, time_sync, sync_port;
  double tick_rate, time_scale, gravity;
  morsim__camera camera;
  char environment[sizeof ((morsim_world *)0)->environment];
  cJSON *env_props; /* a copy */
  morsim__cluster_cfg cluster; /* the scalars and the rule; assigns from nassigns on are the load's */
} snapshot;

static void take_snapshot(const morsim_world *w, snapshot *s) {
  s->nobjects = w->nobjects;
  s->npassives = w->npassives;
  s->nfleets = w->nfleets;
  s->time_strategy = w->time_strategy;
  s->relative_time = w->relative_time;
  s->time_sync = w->time_sync;
  s->sync_port = w->sync_port_cfg;
  s->tick_rate = w->tick_rate;
  s->time_scale = w->time_scale;
  s->gravity = w->gravity;
  s->camera = w->camera;
  memcpy(s->environment, w->environment, sizeof s->environment);
  s->env_props = w->env_props ? cJSON_Duplicate(w->env_props, 1) : NULL;
  s->cluster = w->cluster;
}

/* What a scene sets of the cluster, back as it was (the node and the
 * interfaces are not the scene's). */
static void restore_cluster(morsim__cluster_cfg *c, const morsim__cluster_cfg *s) {
  for (int i = s->nassigns; i < c->nassigns; i++) free(c->assigns[i].robot);
  if (c->nassigns > s->nassigns) c->nassigns = s->nassigns;
  memcpy(c->rule_nodes, s->rule_nodes, sizeof c->rule_nodes);
  c->nrule_nodes = s->nrule_nodes;
  c->rule = s->rule;
  c->cell = s->cell;
  c->time_mode = s->time_mode;
  c->skew = s->skew;
  c->lease = s->lease;
  c->domain = s->domain;
}

static void restore(morsim_world *w, const snapshot *s) {
  morsim__fleets_truncate(w, s->nfleets); /* before the objects its members are */
  morsim__world_truncate(w, s->nobjects);
  morsim__world_truncate_passives(w, s->npassives);
  w->time_strategy = s->time_strategy;
  w->relative_time = s->relative_time;
  w->time_sync = s->time_sync;
  w->sync_port_cfg = s->sync_port;
  w->tick_rate = s->tick_rate;
  w->time_scale = s->time_scale;
  w->gravity = s->gravity;
  w->camera = s->camera;
  memcpy(w->environment, s->environment, sizeof s->environment);
  restore_cluster(&w->cluster, &s->cluster);
  char msg[512];
  snprintf(msg, sizeof msg, "%s", morsim_world_errmsg(w)); /* the load's error is the one to keep */
  morsim__world_set_env_properties(w, s->env_props);
  morsim__buf_clear(&w->errmsg);
  morsim__buf_puts(&w->errmsg, msg);
}

static int load(morsim_world *w, const char *json, size_t len);

int morsim_world_load_scene(morsim_world *w, const char *json, size_t len) {
  CHECK_WORLD(w);
  if (!json) return morsim__world_fail(w, MORSIM_EINVAL, "scene: the text is NULL");
  if (w->started) return morsim__world_fail(w, MORSIM_ESTATE, "load the scene before starting");
  snapshot s;
  take_snapshot(w, &s);
  int rc = load(w, json, len);
  /* Kept for a recording's attachment (world/record.h). */
  if (rc >= 0 && morsim__record_keep_scene(w, json, len) != 0)
    rc = morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  if (rc < 0) restore(w, &s); /* all or nothing */
  cJSON_Delete(s.env_props);
  return rc;
}

static int load(morsim_world *w, const char *json, size_t len) {
  loader L = {.w = w, .where = ""};
  morsim__json_error jerr;
  cJSON *root = morsim__json_parse(json, len, &jerr);
  if (!root) {
    morsim__buf where = MORSIM__BUF_INIT;
    morsim__json_where(&where, json, len, jerr.offset);
    int rc = morsim__world_fail(w, MORSIM_EPARSE, "scene: invalid JSON: %s: %s", jerr.what,
                                where.data ? where.data : "");
    morsim__buf_free(&where);
    return rc;
  }
  int rc = 0;
  static const char *const keys[] = {"morsim_scene", "environment", "robots", "objects", "zones",
                                     "fleets", "cluster", NULL};
  if (!cJSON_IsObject(root)) {
    rc = bad(&L, "the scene must be a JSON %s", "object");
    goto out;
  }
  if ((rc = only_keys(&L, root, keys)) < 0) goto out;
  const cJSON *version = cJSON_GetObjectItemCaseSensitive(root, "morsim_scene");
  if (!cJSON_IsNumber(version) || version->valuedouble != 1) {
    rc = bad(&L, "'%s' must be 1 (the format version)", "morsim_scene");
    goto out;
  }
  const cJSON *env = cJSON_GetObjectItemCaseSensitive(root, "environment");
  if (env && !cJSON_IsNull(env) && (rc = load_environment(&L, env)) < 0) goto out;
  const cJSON *cluster = cJSON_GetObjectItemCaseSensitive(root, "cluster");
  if (cluster && !cJSON_IsNull(cluster) && (rc = load_cluster(&L, cluster)) < 0) goto out;
  const cJSON *robots = cJSON_GetObjectItemCaseSensitive(root, "robots");
  if (robots && !cJSON_IsNull(robots)) {
    if (!cJSON_IsArray(robots)) {
      rc = bad(&L, "'%s' must be a list", "robots");
      goto out;
    }
    for (const cJSON *r = robots->child; r; r = r->next)
      if ((rc = load_robot(&L, r)) < 0) goto out;
  }
  if ((rc = load_list(&L, root, "objects", load_object)) < 0) goto out;
  if ((rc = load_list(&L, root, "zones", load_zone)) < 0) goto out;
  if ((rc = load_list(&L, root, "fleets", load_fleet)) < 0) goto out;
  rc = environment_names_free(&L);
out:
  cJSON_Delete(root);
  return rc < 0 ? rc : 0;
}

/* The environment's own objects (lib/api/environments/), added at start so
 * that the scene's choice of environment is the last word. All or
 * nothing; the objects are marked as the environment's. */
int morsim__scene_add_environment(morsim_world *w) {
  const char *json = morsim__environment_data(w->environment);
  if (!json) return 0;
  int first = w->npassives;
  loader L = {.w = w, .where = ""};
  morsim__json_error jerr;
  cJSON *root = morsim__json_parse(json, strlen(json), &jerr);
  int rc;
  static const char *const keys[] = {"morsim_scene", "objects", "zones", NULL};
  /* A fragment is built into the library: it failing to load is a bug,
   * but a name clash with the scene's own objects is not. */
  if (!root) {
    rc = morsim__world_fail(w, MORSIM_EPARSE, "environment %s: invalid data (%s)", w->environment, jerr.what);
    goto out;
  }
  if ((rc = only_keys(&L, root, keys)) < 0) goto out;
  if ((rc = load_list(&L, root, "objects", load_object)) < 0) goto out;
  if ((rc = load_list(&L, root, "zones", load_zone)) < 0) goto out;
  for (int i = first; i < w->npassives; i++) w->passives[i]->from_environment = 1;
out:
  cJSON_Delete(root);
  if (rc < 0) {
    char msg[512];
    snprintf(msg, sizeof msg, "environment %s: %s", w->environment, morsim_world_errmsg(w));
    morsim__world_truncate_passives(w, first);
    morsim__world_fail(w, rc, "%s", msg);
  }
  return rc < 0 ? rc : 0;
}
