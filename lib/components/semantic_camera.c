/* SemanticCamera (MORSE sensors/semantic_camera.py, its base
 * sensors/camera.py and the builder's VideoCamera; reference §4.1): the
 * tagged objects the camera sees, with their names and poses. No image is
 * rendered; what MORSE decided with Blender's frustum test and a ray cast
 * is decided with the same tests through the scene queries.
 *
 * The sensor's frame is MORSE's camera Empty's: x right, y down, z
 * forward (the optical axis). MORSE's builder made it so by pre-rotating
 * the Empty to the Euler angles (pi/2, pi, pi/2), which morsim's builder
 * does too (a scene file gives a camera's `rotate` as that Empty's Euler
 * angles: [1.5708, 3.1416, 1.5708] looks along the robot's +X), and by
 * permuting rotate()'s arguments (x -> z, y -> x, z -> y).
 *
 * Tracked objects are chosen once, at init: the scene's passive objects
 * and robots whose `Type` property equals `tag`, or that have a property
 * named `tag` whose value is truthy (Python's bool(): not false, 0, "",
 * null, [] or {}); passive objects first in scene order, then robots in
 * theirs. The camera's own robot is not tracked (the camera sits inside
 * it). Every tick, a tracked object is visible when
 *   - its bounding box (its shape's axis-aligned box in its own frame, a
 *     robot's that of its collision box, moved to its position, its
 *     rotation ignored as MORSE's was) is not
 *     fully outside the camera's frustum: BGE's boxInsideFrustum, OUTSIDE
 *     when the eight corners are all outside one of the six planes. The
 *     frustum is Blender's with a 32 mm sensor fitted to the larger image
 *     side: tan(half horizontal FOV) = 16 / cam_focal for a wide or square
 *     image (cam_focal 35: 49.13 degrees), the vertical one in proportion
 *     to cam_height / cam_width; cam_fov (degrees), when given, replaces
 *     the focal length, as in MORSE; clipped at cam_near and cam_far;
 *   - and, unless `noocclusion`, a ray from the camera's origin to the
 *     object's origin, through the camera's own robot, first hits the
 *     object itself (MORSE's rayCastTo). When the ray reaches the origin
 *     without hitting anything (an object without a shape) it is seen.
 *
 * Each visible object gives name (its `Label` property if it is a string,
 * else its name), description (`Description`, or ""), type (`Type`, or
 * ""), position [x, y, z] and orientation {x, y, z, w} (w >= 0): in the
 * world, or with `relative` in the camera frame (camera^-1 * object).
 * Objects are listed in the scene's order.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "components/component.h"

/* The most tracked (and so visible) objects; more are left out (logged). */
#define SEMCAM_MAX 128

typedef struct semcam_object {
  char name[64];
  char description[128];
  char type[64];
  double position[3];
  double orientation[4];
} semcam_object;

typedef struct semcam_state {
  MORSIM__LIST(semcam_object, SEMCAM_MAX) visible_objects;
  /* properties */
  long long cam_width, cam_height;
  double cam_focal, cam_fov, cam_near, cam_far;
  int vertical_flip, retrieve_depth, retrieve_zbuffer;
  int relative, noocclusion;
  char tag[64];
  /* tracked at init */
  const morsim__entity *tracked[SEMCAM_MAX];
  int ntracked;
} semcam_state;

static const morsim__field semcam_object_fields[] = {
    MORSIM__F(semcam_object, name, MORSIM__F_STRING,
              .doc = "the name of the object (its Label property, or its name)"),
    MORSIM__F(semcam_object, description, MORSIM__F_STRING,
              .doc = "its Description property, or \"\""),
    MORSIM__F(semcam_object, type, MORSIM__F_STRING, .doc = "the type of the object"),
    MORSIM__F(semcam_object, position, MORSIM__F_VEC3, .unit = "m",
              .doc = "the position of the object, in meter, in the blender frame"),
    MORSIM__F(semcam_object, orientation, MORSIM__F_QUAT,
              .doc = "the orientation of the object, in the blender frame"),
};

static const morsim__field semcam_fields[] = {
    MORSIM__LIST_F(semcam_state, visible_objects, MORSIM__F_RECORDS,
                   MORSIM__RECORD(semcam_object, semcam_object_fields),
                   .doc = "A list containing the different objects visible by the camera.      "
                          "       Each object is represented by a dictionary composed of: \n   "
                          "             - **name** (String): the name of the object \n         "
                          "       - **type** (String): the type of the object \n               "
                          " - **position** (vec3<float>): the position of the                  "
                          " object, in meter, in the blender frame       \n                - "
                          "**orientation** (quaternion): the orientation of the                "
                          "   object, in the blender frame"),
};

/* Camera's properties (sensors/camera.py) with the builder's VideoCamera
 * values (cam_focal 35), then SemanticCamera's. */
static const morsim__field semcam_props[] = {
    MORSIM__P(semcam_state, cam_width, "cam_width", MORSIM__F_INT, .def = 256,
              .attr = "image_width", .min = 1, .max = 65536, .doc = "image width, in pixels"),
    MORSIM__P(semcam_state, cam_height, "cam_height", MORSIM__F_INT, .def = 256,
              .attr = "image_height", .min = 1, .max = 65536, .doc = "image height, in pixels"),
    MORSIM__P(semcam_state, cam_focal, "cam_focal", MORSIM__F_DOUBLE, .def = 35.0,
              .attr = "image_focal", .unit = "mm", .min = 1e-3, .max = 1e4,
              .doc = "focal length of the camera (Blender's 32 mm sensor)"),
    MORSIM__P(semcam_state, cam_fov, "cam_fov", MORSIM__F_DOUBLE, .def = 0.0,
              .attr = "image_fov", .unit = "deg", .min = 0.0, .max = 179.0,
              .doc = "field of view in degrees, which supersedes cam_focal; 0 (MORSE's None): "
                     "from cam_focal"),
    MORSIM__P(semcam_state, cam_near, "cam_near", MORSIM__F_DOUBLE, .def = 0.1,
              .attr = "near_clipping", .unit = "m", .min = 0.0, .max = 1e6,
              .doc = "near clipping distance"),
    MORSIM__P(semcam_state, cam_far, "cam_far", MORSIM__F_DOUBLE, .def = 100.0,
              .attr = "far_clipping", .unit = "m", .min = 0.0, .max = 1e6,
              .doc = "far clipping distance"),
    MORSIM__P(semcam_state, vertical_flip, "Vertical_Flip", MORSIM__F_BOOL, .def = 1,
              .attr = "vertical_flip", .doc = "flip the image vertically (no image here)"),
    MORSIM__P(semcam_state, retrieve_depth, "retrieve_depth", MORSIM__F_BOOL, .def = 0,
              .attr = "retrieve_depth", .doc = "retrieve the depth buffer (no image here)"),
    MORSIM__P(semcam_state, retrieve_zbuffer, "retrieve_zbuffer", MORSIM__F_BOOL, .def = 0,
              .attr = "retrieve_zbuffer", .doc = "retrieve the z buffer (no image here)"),
    MORSIM__P(semcam_state, relative, "relative", MORSIM__F_BOOL, .def = 0, .attr = "relative",
              .doc = "Return object position relatively to the sensor frame."),
    MORSIM__P(semcam_state, noocclusion, "noocclusion", MORSIM__F_BOOL, .def = 0,
              .attr = "noocclusion",
              .doc = "Do not check for objects possibly hiding each others (faster but less "
                     "realistic behaviour)"),
    MORSIM__P(semcam_state, tag, "tag", MORSIM__F_STRING, .def_str = "Object", .attr = "tag",
              .doc = "The type of detected objects. This type is looked for as a game property "
                     "of scene objects or as their 'Type' property. You must then add fix this "
                     "property to the objects you want to be detected by the semantic camera."),
};

/* Python's bool() of a property value. */
static int truthy(const cJSON *v) {
  if (!v || cJSON_IsNull(v) || cJSON_IsFalse(v)) return 0;
  if (cJSON_IsNumber(v)) return v->valuedouble != 0.0;
  if (cJSON_IsString(v)) return v->valuestring[0] != '\0';
  if (cJSON_IsArray(v) || cJSON_IsObject(v)) return v->child != NULL;
  return 1;
}

static int is_tagged(const morsim__entity *e, const char *tag) {
  const cJSON *props = morsim__entity_properties(e);
  if (!props) return 0;
  const cJSON *type = cJSON_GetObjectItemCaseSensitive(props, "Type");
  if (cJSON_IsString(type) && strcmp(type->valuestring, tag) == 0) return 1;
  return truthy(cJSON_GetObjectItemCaseSensitive(props, tag));
}

/* Robots, through the scene's radius query (every owner with a shape),
 * back in their scene order. */
static void track_robots(morsim__object *self, morsim__ctx *ctx, semcam_state *s) {
  if (!ctx->scene) return;
  static const double origin[3] = {0, 0, 0};
  const double reach = 4.0 * MORSIM__WORLD_LIMIT;
  int n = morsim__query_radius(ctx->scene, origin, reach, NULL, NULL, 0);
  if (n <= 0) return;
  morsim__near *near = malloc(sizeof *near * (size_t)n);
  if (!near) return;
  int got = morsim__query_radius(ctx->scene, origin, reach, NULL, near, n);
  n = got < n ? got : n;
  int first = s->ntracked;
  for (int i = 0; i < n && s->ntracked < SEMCAM_MAX; i++) {
    morsim__object *o = morsim__entity_object(near[i].owner);
    if (!o || o->robot || o == self->robot) continue;
    if (!is_tagged(morsim__object_entity(o), s->tag)) continue;
    /* scene (registry) order: insertion by index */
    int k = s->ntracked++;
    while (k > first && morsim__entity_object(s->tracked[k - 1])->index > o->index) {
      s->tracked[k] = s->tracked[k - 1];
      k--;
    }
    s->tracked[k] = morsim__object_entity(o);
    morsim__ctx_log(ctx, MORSIM_LOG_INFO, "%s: tracking %s", self->name, o->name);
  }
  free(near);
}

static int semcam_init(morsim__object *self, morsim__ctx *ctx) {
  semcam_state *s = MORSIM__STATE(self, semcam_state);
  s->ntracked = 0;
  s->visible_objects.n = 0;
  static const double origin[3] = {0, 0, 0};
  int n = ctx->passives && ctx->passives->within
              ? ctx->passives->within(ctx->world, origin, INFINITY, NULL, NULL, 0)
              : 0;
  const morsim__entity **all = n > 0 ? malloc(sizeof *all * (size_t)n) : NULL;
  if (n > 0 && !all) return MORSIM_ENOMEM;
  if (n > 0) n = ctx->passives->within(ctx->world, origin, INFINITY, NULL, all, n);
  for (int i = 0; i < n; i++) {
    if (!is_tagged(all[i], s->tag)) continue;
    if (s->ntracked == SEMCAM_MAX) {
      morsim__ctx_log(ctx, MORSIM_LOG_WARNING,
                      "%s: more than %d objects are tagged %s; %s and the next are not tracked",
                      self->name, SEMCAM_MAX, s->tag, morsim__entity_name(all[i]));
      break;
    }
    s->tracked[s->ntracked++] = all[i];
    morsim__ctx_log(ctx, MORSIM_LOG_INFO, "%s: tracking %s", self->name,
                    morsim__entity_name(all[i]));
  }
  free(all);
  track_robots(self, ctx, s);
  return 0;
}

/* The frustum's tangents: right (x) and down (y) per metre forward. */
static void frustum(const semcam_state *s, double *tx, double *ty) {
  double w = (double)s->cam_width, h = (double)s->cam_height;
  double t = s->cam_fov > 0 ? tan(s->cam_fov * M_PI / 360.0) : 16.0 / s->cam_focal;
  if (w >= h) {
    *tx = t;
    *ty = t * h / w;
  } else {
    *ty = t;
    *tx = t * w / h;
  }
}

/* BGE's boxInsideFrustum != OUTSIDE: not all eight corners (camera frame)
 * outside one plane. */
static int box_in_frustum(const semcam_state *s, const morsim__xform *cam, const double lo[3],
                          const double hi[3]) {
  double tx, ty;
  frustum(s, &tx, &ty);
  double c[8][3];
  for (int k = 0; k < 8; k++) {
    double wpt[3] = {k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]};
    double d[3] = {wpt[0] - cam->p[0], wpt[1] - cam->p[1], wpt[2] - cam->p[2]};
    morsim__rotate_inv(cam->R, d, c[k]);
  }
  for (int plane = 0; plane < 6; plane++) {
    int out = 0;
    for (int k = 0; k < 8; k++) {
      const double *p = c[k];
      double v; /* > 0: outside */
      switch (plane) {
        case 0: v = s->cam_near - p[2]; break;
        case 1: v = p[2] - s->cam_far; break;
        case 2: v = p[0] - tx * p[2]; break;
        case 3: v = -p[0] - tx * p[2]; break;
        case 4: v = p[1] - ty * p[2]; break;
        default: v = -p[1] - ty * p[2]; break;
      }
      out += v > 0;
    }
    if (out == 8) return 0;
  }
  return 1;
}

/* MORSE's rayCastTo(obj) in [obj] + obj.children. */
static int unoccluded(morsim__object *self, morsim__ctx *ctx, const morsim__xform *cam,
                      const morsim__entity *e, const double target[3]) {
  double d[3] = {target[0] - cam->p[0], target[1] - cam->p[1], target[2] - cam->p[2]};
  double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(dist > 1e-9)) return 1; /* the camera is at its origin */
  if (!ctx->scene) return 1;
  void *ignore[1] = {self->robot ? (void *)morsim__object_entity(self->robot) : NULL};
  morsim__query_filter filter = {ignore, ignore[0] ? 1 : 0};
  morsim__ray_hit hit;
  int rc = morsim__query_ray(ctx->scene, cam->p, d, dist * (1 + 1e-9) + 1e-6, &filter, &hit);
  if (rc < 0) return 0;
  if (rc == 0 || !hit.hit) return 1; /* nothing on the way: a shapeless object */
  return hit.owner == (const void *)e;
}

static void copy_string_prop(const cJSON *props, const char *key, const char *fallback, char *out,
                             size_t size) {
  const cJSON *v = props ? cJSON_GetObjectItemCaseSensitive(props, key) : NULL;
  snprintf(out, size, "%s", cJSON_IsString(v) ? v->valuestring : fallback);
}

/* A robot's collision shape's axis-aligned box in its own frame. */
static void robot_bounds(const morsim__object *robot, double lo[3], double hi[3]) {
  const morsim__robot_model *m = robot->type->robot;
  double h[3] = {0, 0, 0}, c[3] = {0, 0, 0};
  if (m && !m->no_body) {
    const morsim__body_desc *b = &m->body;
    switch (b->shape) {
      case MORSIM__SHAPE_SPHERE: h[0] = h[1] = h[2] = b->size[0]; break;
      case MORSIM__SHAPE_CYLINDER:
        h[0] = h[1] = b->size[0];
        h[2] = b->size[1] / 2;
        break;
      default:
        for (int k = 0; k < 3; k++) h[k] = b->size[k] / 2;
        break;
    }
    for (int k = 0; k < 3; k++) c[k] = b->box_offset[k];
  }
  for (int k = 0; k < 3; k++) {
    lo[k] = c[k] - h[k];
    hi[k] = c[k] + h[k];
  }
}

static void semcam_tick(morsim__object *self, morsim__ctx *ctx) {
  semcam_state *s = MORSIM__STATE(self, semcam_state);
  s->visible_objects.n = 0;
  morsim__xform cam;
  morsim__object_world_xform(self, &cam);
  for (int i = 0; i < s->ntracked; i++) {
    const morsim__entity *e = s->tracked[i];
    morsim__xform t;
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    const morsim__object *robot = morsim__entity_object(e);
    if (robot) {
      morsim__object_world_xform(robot, &t);
      robot_bounds(robot, lo, hi);
    } else {
      if (!ctx->passives || ctx->passives->get_xform(ctx->world, e, &t) != 0) continue;
      if (ctx->passives->bounds) ctx->passives->bounds(ctx->world, e, lo, hi);
    }
    for (int k = 0; k < 3; k++) {
      lo[k] += t.p[k];
      hi[k] += t.p[k];
    }
    if (!box_in_frustum(s, &cam, lo, hi)) continue;
    if (!s->noocclusion && !unoccluded(self, ctx, &cam, e, t.p)) continue;
    semcam_object *v = &s->visible_objects.v[s->visible_objects.n++];
    const cJSON *props = morsim__entity_properties(e);
    copy_string_prop(props, "Label", morsim__entity_name(e), v->name, sizeof v->name);
    copy_string_prop(props, "Description", "", v->description, sizeof v->description);
    copy_string_prop(props, "Type", "", v->type, sizeof v->type);
    morsim__xform pose = t;
    if (s->relative) morsim__xform_relative(&cam, &t, &pose);
    memcpy(v->position, pose.p, sizeof v->position);
    morsim__quat_from_rot(pose.R, v->orientation);
    if (v->orientation[3] < 0) /* the one of q and -q with w >= 0, as mathutils gave */
      for (int k = 0; k < 4; k++) v->orientation[k] = -v->orientation[k];
  }
}

const morsim__type morsim__type_semantic_camera = {
    .name = "SemanticCamera",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(semcam_state),
    MORSIM__FIELDS(semcam_fields),
    MORSIM__PROPS(semcam_props),
    .frequency = 20.0,
    .init = semcam_init,
    .tick = semcam_tick,
};
