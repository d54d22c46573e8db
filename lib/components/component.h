/*
 * The component framework. A robot, sensor or actuator type is one file
 * that fills one `const morsim__type` table: its data fields (MORSE's
 * `local_data`, with types and defaults), its properties (builder
 * `properties(**kw)`), its services, and its per-tick function. The
 * framework does the rest generically: defaults, encoding, merging stream
 * commands, get_properties/set_property/get_local_data, scheduling.
 *
 * Adding a type means adding a file here and a row in types.h. Table
 * lengths are never typed: MORSIM__FIELDS/PROPS/SERVICES and
 * MORSIM__SERVICE count the arrays they are given.
 */
#ifndef MORSIM_COMPONENTS_COMPONENT_H
#define MORSIM_COMPONENTS_COMPONENT_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "core/buf.h"
#include "core/rng.h"
#include "cxx/geom.h"
#include "morsim/morsim.h"
#include "physics/physics.h"
#include "physics/query.h"
#include "proto/jsonw.h"
#include "proto/params.h"

struct morsim_world;
struct morsim__object;
struct morsim__call;
struct cJSON;

/* The number of elements of array `a`. A pointer does not compile (the
 * bit-field would have a negative width), so a table's count cannot be
 * taken from something that is not the table. */
#define MORSIM__COUNT(a) (sizeof(a) / sizeof((a)[0]) + MORSIM__MUST_BE_ARRAY(a))
#define MORSIM__MUST_BE_ARRAY(a)                                                          \
  (0 * sizeof(struct {                                                                 \
     int not_an_array : __builtin_types_compatible_p(__typeof__(a), __typeof__(&(a)[0])) \
                            ? -1                                                        \
                            : 1;                                                        \
   }))

/* ------------------------------------------------------------- fields */

typedef enum {
  MORSIM__F_DOUBLE = 0, /* double */
  MORSIM__F_INT,        /* long long */
  MORSIM__F_BOOL,       /* int (0/1), JSON true/false */
  MORSIM__F_STRING,     /* char[size], NUL-terminated */
  MORSIM__F_VEC3,       /* double[3], JSON [a, b, c] */
  MORSIM__F_EULER,      /* double[3] roll, pitch, yaw; JSON {"yaw","pitch","roll"} */
  MORSIM__F_QUAT,       /* double[4] x, y, z, w; JSON {"x","y","z","w"} */
  /* Lists and maps: MORSIM__LIST(T, capacity) storage (`n` used of the
   * array `v`), declared with MORSIM__LIST_F. A value with more elements
   * than the capacity is refused. */
  MORSIM__F_NUMBERS,    /* double v[]: JSON [1.0, 2.5], e.g. a scan's range_list */
  MORSIM__F_POINTS,     /* morsim__point v[]: JSON [[x, y, z], ...], e.g. point_list */
  MORSIM__F_NAMED,      /* morsim__named_value v[]: JSON {"name": 1.5, ...}, e.g. near_objects */
  MORSIM__F_RECORDS,    /* a struct v[] described by `record`: JSON [{...}, ...] */
  MORSIM__F__COUNT
} morsim__ftype;

/* Storage of a list or map field: `n` elements used of `v`. */
#define MORSIM__LIST(T, capacity) \
  struct {                        \
    int n;                        \
    T v[capacity];                \
  }

/* One entry of a MORSIM__F_POINTS list. */
typedef double morsim__point[3];

/* One entry of a MORSIM__F_NAMED map. */
typedef struct morsim__named_value {
  char name[64];
  double value;
} morsim__named_value;

struct morsim__object;

/* One entry of a record, of the property list or of a record element,
 * stored at `offset` in the type's state struct (or in the element).
 * Write tables with MORSIM__F / MORSIM__P / MORSIM__LIST_F below, which
 * take the offset, size and capacity from the struct itself. */
typedef struct morsim__field {
  const char *name;     /* JSON key (record) or Blender name (property) */
  morsim__ftype type;
  size_t offset;        /* the value; lists: the first element */
  size_t size;          /* STRING: buffer bytes; lists and maps: capacity (elements) */
  size_t count;         /* lists and maps: where the int count of used elements is */
  double def;           /* numeric / bool default (lists start empty) */
  const char *def_str;  /* STRING default */
  const char *doc;
  /* The unit of a number (SI symbols: "m", "rad", "m/s", "rad/s", "kg",
   * "s"), NULL when it has none; described, never sent on the wire. */
  const char *unit;
  /* Record fields: the abstraction levels the field belongs to (MORSE's
   * add_data(..., level=[...])), NULL-terminated; NULL: every level.
   * MORSIM__LEVELS("raw", "extended") writes one. */
  const char *const *levels;
  const char *attr;     /* properties: MORSE's Python attribute name */
  /* Properties: the type text MORSE's add_property declared, which its
   * get_properties shows, when it is not the Python type's name (MORSE's
   * Destination gave none: ""); NULL: morsim__ftype_name. */
  const char *pytype;
  /* DOUBLE: +Infinity is a value too (MORSE's Orientation `speed`, whose
   * default it is: an infinite speed is instantaneous). NaN and -Infinity
   * are still refused. */
  int infinite;
  /* DOUBLE, INT, and each number of NUMBERS, POINTS and NAMED: the
   * accepted values when min < max (both ends included); a value outside
   * is refused with MORSIM_ERANGE. Both 0: any value. */
  double min, max;
  /* RECORDS: the fields of one element (offsets inside it) and its size. */
  const struct morsim__field *record;
  int nrecord;
  size_t stride;
  /* Optional: MORSE's own layout of the value, when it is not the type's
   * (`base` is the state, or the element, the offset is relative to). */
  void (*encode)(morsim__jw *jw, const struct morsim__field *f, const void *base);
  /* Properties: set by the scene only (the builder's set_mass(), say), not
   * one of MORSE's component properties, so get_properties,
   * get_configurations and set_property do not know it. */
  int builder_only;
  /* Properties: called after set_property changed the value, so that its
   * effect follows (a robot's NoGravity on its body). */
  void (*changed)(struct morsim__object *o, const struct morsim__field *f);
} morsim__field;

/* A field of state struct `st` named after its member, of type `t`; the
 * rest are designated initialisers: .def, .def_str, .doc, .levels, .attr,
 * .min/.max, .encode. The size (a string's buffer) comes from the member.
 *
 *     MORSIM__F(pose_state, x, MORSIM__F_DOUBLE, .doc = "x, in meter"),
 */
#define MORSIM__F(st, member, t, ...)                                                 \
  {.name = #member, .type = (t), .offset = offsetof(st, member),                      \
   .size = sizeof(((st *)0)->member), __VA_ARGS__}
/* A property: its Blender name `bname` for member `member`. */
#define MORSIM__P(st, member, bname, t, ...)                                          \
  {.name = (bname), .type = (t), .offset = offsetof(st, member),                      \
   .size = sizeof(((st *)0)->member), __VA_ARGS__}
/* A list or map field over a MORSIM__LIST member: offset, count and
 * capacity from the member. RECORDS add .record/.nrecord with
 * MORSIM__RECORD(element_fields) and .stride = sizeof(element). */
#define MORSIM__LIST_F(st, member, t, ...)                                            \
  {.name = #member, .type = (t), .offset = offsetof(st, member.v),                    \
   .count = offsetof(st, member.n), .size = MORSIM__COUNT(((st *)0)->member.v),       \
   __VA_ARGS__}
#define MORSIM__RECORD(elem_type, a) \
  .record = (a), .nrecord = (int)MORSIM__COUNT(a), .stride = sizeof(elem_type)
/* The levels a record field belongs to. */
#define MORSIM__LEVELS(...) .levels = (const char *const[]){__VA_ARGS__, NULL}

/* What the framework does with each field type (object.c): one row per
 * type, so a new type is a row there and nothing else. */
typedef struct morsim__ftype_ops {
  const char *name;   /* the Python type (get_properties, describe, messages) */
  const char *expect; /* what a value must be, for messages ("a list of numbers") */
  int ranged;         /* min/max apply (to the value, or to each of its numbers) */
  void (*set_default)(void *base, const morsim__field *f);
  /* 1 taken; 0 the wrong shape; -1 a number out of range (*bad = it);
   * -2 more elements than the capacity (*bad = how many). Nothing is
   * changed unless it returns 1. */
  int (*take)(void *base, const morsim__field *f, const struct cJSON *v, double *bad);
  void (*write)(morsim__jw *jw, const morsim__field *f, const void *base);
} morsim__ftype_ops;

/* The row of `t` (never NULL for a valid type). */
const morsim__ftype_ops *morsim__ftype_ops_of(morsim__ftype t);

/* ----------------------------------------------------------- services */

typedef enum {
  MORSIM__POLICY_NONE = 0,      /* a second request fails ("I do not know what to do") */
  MORSIM__POLICY_INTERRUPTIBLE, /* a second request preempts the running one */
  MORSIM__POLICY_NONINTERRUPTIBLE
} morsim__policy;

/* What a service function returns. */
typedef enum {
  MORSIM__CALL_DONE = 0,    /* answered SUCCESS with whatever it wrote to call->result */
  MORSIM__CALL_FAILED = 1,  /* answered FAILED with call->error as its text */
  MORSIM__CALL_PENDING = 2  /* async: completes later via morsim__ctx_complete */
} morsim__call_status;

typedef morsim__call_status (*morsim__service_fn)(struct morsim__call *call,
                                                  struct morsim__object *self,
                                                  const morsim__arg *args);

typedef struct morsim__service {
  const char *name;
  morsim__service_fn fn;
  const morsim__param *params;
  int nparams;
  int async;
  morsim__policy policy; /* async only */
} morsim__service;

/* A service taking the parameters of array `params` (counted, not typed). */
#define MORSIM__SERVICE(svc_name, svc_fn, svc_params, is_async, svc_policy) \
  {svc_name, svc_fn, svc_params, (int)MORSIM__COUNT(svc_params), is_async, svc_policy}
/* A synchronous service without parameters. */
#define MORSIM__SERVICE_NOARGS(svc_name, svc_fn) \
  {svc_name, svc_fn, NULL, 0, 0, MORSIM__POLICY_NONE}

/* MORSE's status words (src/morse/core/status.py). */
enum { MORSIM__STATUS_SUCCESS = 0, MORSIM__STATUS_FAILED = 1, MORSIM__STATUS_PREEMPTED = 2 };

/* A service call in progress: where its result and error text go. */
typedef struct morsim__call {
  struct morsim_world *world;
  uint64_t conn;                   /* the requesting connection (0: in process) */
  struct morsim__pending *pending; /* async services: this request */
  morsim__jw result;   /* write the SUCCESS payload here (nothing: bare SUCCESS) */
  morsim__buf *error;  /* FAILED text (plain, the dispatcher JSON-encodes it) */
} morsim__call;

/* -------------------------------------------------------------- types */

/* The rigid body of a robot type. Its mass, friction, no_gravity and
 * ground_robot are the defaults of the robot's properties (mass,
 * friction, NoGravity, GroundRobot: morsim__robot_props); the world builds
 * the body from the properties' values. */
typedef struct morsim__robot_model {
  morsim__body_desc body;
  double rest_z;     /* where the origin rests on the ground (Pose reads this) */
  int ground_robot;  /* MORSE's GroundRobot: keeps its vertical speed under apply_speed */
  /* No body at all (FakeRobot, an Empty in MORSE): no collision, no
   * physics. Its pose is its builder pose (morsim__object_local), which
   * only set_object_position moves; actuators that drive or force a body
   * do nothing to it. `body` is then unused. */
  int no_body;
  /* MORSE's PhysicsDifferentialRobot (Pioneer3DX, SegwayRMP400,
   * PatrolBot): the wheel geometry that MotionVWDiff drives
   * (components/wheeled.h); NULL for robots without driven wheels. */
  const struct morsim__wheels *wheels;
} morsim__robot_model;

/* What every robot's body takes as its "mass" (kg) and "friction"
 * properties (the builder's set_mass, set_friction), both ends included:
 * ODE aborts the process on masses it cannot invert (5e-324 and 1e300 kg
 * were enough). The catalogue describes them (describe.c). */
#define MORSIM__ROBOT_MASS_MIN 1e-3
#define MORSIM__ROBOT_MASS_MAX 1e6
#define MORSIM__ROBOT_FRICTION_MIN 0.0
#define MORSIM__ROBOT_FRICTION_MAX 1e3

/* What a scene query reports it hit (morsim__ray_hit.owner,
 * morsim__near.owner): every robot (in its morsim__robot_state; see
 * morsim__object_entity) and every passive
 * object or zone (world/'s morsim__passive) carries one, and physics owns
 * their geoms through it. Sensors read the hit's name and free properties
 * (`Object`, `Label`, `Obstacle`, ...) from it whatever it is; the ground
 * has no entity (NULL). */
typedef enum { MORSIM__ENTITY_OBJECT = 1, MORSIM__ENTITY_PASSIVE = 2 } morsim__entity_kind;

typedef struct morsim__entity {
  morsim__entity_kind kind;
  struct morsim__object *object;    /* MORSIM__ENTITY_OBJECT: the robot; else NULL */
} morsim__entity;

/* A passive object's or zone's entity (world/passive.h): the owner's name
 * and free properties fields, which a robot's entity takes from its
 * object (16 bytes in every robot, not 32). */
typedef struct morsim__passive_entity {
  morsim__entity entity;
  char *const *name;               /* the owner's own name field */
  struct cJSON *const *properties; /* the owner's free properties (an object, or NULL) */
} morsim__passive_entity;

struct morsim__object;
static inline const char *morsim__object_name_(const struct morsim__object *o);
static inline const struct cJSON *morsim__object_game_props_(const struct morsim__object *o);

static inline const char *morsim__entity_name(const morsim__entity *e) {
  if (e->kind == MORSIM__ENTITY_OBJECT) return morsim__object_name_(e->object);
  return *((const morsim__passive_entity *)e)->name;
}
/* Free properties: a JSON object, or NULL when there are none. */
static inline const struct cJSON *morsim__entity_properties(const morsim__entity *e) {
  if (e->kind == MORSIM__ENTITY_OBJECT) return morsim__object_game_props_(e->object);
  return *((const morsim__passive_entity *)e)->properties;
}

/* The first member of every robot type's state: what MORSE's Robot class
 * (core/robot.py) and the builder's set_mass()/set_friction() set. */
typedef struct morsim__robot_state {
  int no_gravity;   /* NoGravity: gravity compensated */
  int ground_robot; /* GroundRobot: no control of z, roll and pitch */
  double mass;      /* kg */
  double friction;  /* against the ground */
  /* Not properties: set by morsim__robot_force_pose, the tick it forced
   * the robot's pose on (ctx->tick + 1; 0: never) and what it forced
   * (MORSIM__FORCED_*), so that a speed command of the same tick does
   * not move a pinned robot, whichever actuator runs first. */
  uint64_t forced_tick;
  int forced;
  /* Not a property either: a kinematic body (physics/kinematic.h), set by
   * morsim_robot_set_kinematic (the scene's "kinematic", the builder's
   * set_kinematic()) before the world is built. */
  int kinematic;
  /* Robots without a body (morsim__robot_model.no_body): the builder pose,
   * which reset_objects puts back (a body keeps its own start); made by
   * the build, freed with the object; NULL for every other robot. */
  morsim__xform *start;
  /* (The robot's `local`, its builder pose, is not here: a robot with a
   * body has it in the world's pool until the build, which frees it, then
   * NULL; one without a body in its own allocation: morsim__object.local.) */
  /* What scene queries report (morsim__object_entity): robots only, so
   * not in every object. */
  morsim__entity entity;
} morsim__robot_state;

/* Every robot's properties, before its type's own (MORSE's class order:
 * Robot's first): NoGravity and GroundRobot as MORSE's Robot has them,
 * then mass and friction, set by the builder only. */
extern const morsim__field morsim__robot_props[];
extern const int morsim__robot_nprops;

/* Completes an object's running async request (if any) with `status`
 * (MORSIM__STATUS_*) and an optional JSON result text. */
typedef void (*morsim__complete_fn)(struct morsim_world *w, struct morsim__object *o, int status,
                                    const char *json_result);

/* Where the scene is on Earth: MORSE's environment properties longitude,
 * latitude (degrees), altitude (metres) and angle_against_north (degrees),
 * for GPS, IMU and magnetometer-style sensors. */
typedef struct morsim__geo_origin {
  int set;           /* the scene gave longitude and latitude */
  double longitude, latitude, altitude, angle_against_north;
} morsim__geo_origin;

/* Passive objects (world/passive.h) as a component may handle them: the
 * Gripper carries one. Installed by world/ (ctx->passives); each function
 * takes the entity a scene query reported and answers -1, doing nothing,
 * for one that is not a passive object (a robot, a zone). */
struct morsim__entity;
typedef struct morsim__passive_ops {
  /* Its world pose now. */
  int (*get_xform)(struct morsim_world *w, const struct morsim__entity *e, morsim__xform *out);
  /* Carried: put at `pose` with its dynamics suspended (it neither falls
   * nor is pushed) until dropped; called again on every tick it moves.
   * -1 also when `pose` is outside the world. */
  int (*carry)(struct morsim_world *w, const struct morsim__entity *e, const morsim__xform *pose);
  /* Let go where it is: dynamics back on, at rest (a dynamic one falls). */
  int (*drop)(struct morsim_world *w, const struct morsim__entity *e);
  /* The world pose of whatever the scene has by that exact name: a robot,
   * a component, a passive object or a zone (MORSE's scene.objects[name]).
   * 0, or -1 when there is none. */
  int (*find)(struct morsim_world *w, const char *name, morsim__xform *out);
  /* The passive objects (not zones) that have the free property `prop`
   * (NULL: every one) and whose origin is within `radius` m of `point`
   * (INFINITY: anywhere), shapeless ones included, in scene order: fills
   * at most `max` and returns how many there are. */
  int (*within)(struct morsim_world *w, const double point[3], double radius, const char *prop,
                const struct morsim__entity **out, int max);
  /* The axis-aligned box of its shape in its own frame, relative to its
   * origin (MORSE's objectdata(name).bound_box: a box's half extents, a
   * sphere's radius, a cylinder's radius and half length, a mesh's
   * vertices' extremes; a shapeless one or a plane: the origin). 0, or -1
   * for an entity that is not a passive object. */
  int (*bounds)(struct morsim_world *w, const struct morsim__entity *e, double lo[3],
                double hi[3]);
} morsim__passive_ops;

/* Everything a component's init, tick and service functions may use, and
 * nothing else: time, its async completion, the scene to query, where the
 * scene is on Earth. Its own and its robot's pose and velocities come from
 * morsim__object_world_xform / morsim__object_velocity, its noise from
 * its own `rng`. */
typedef struct morsim__ctx {
  struct morsim_world *world; /* opaque here: for the framework's calls */
  double now;    /* the robot time written to `timestamp` */
  double dt;     /* one tick, seconds */
  uint64_t tick; /* ticks run so far */
  /* Installed by whoever owns pending requests (services/): components
   * reach it through the context, never by calling up a layer. */
  morsim__complete_fn complete;
  /* Scene queries (physics/query.h): ray casts and scans, radius queries,
   * line of sight, against robots, passive objects and the ground. A hit's
   * owner is the morsim__object of a robot (or a passive object's record);
   * the ground's is NULL. NULL before the world is built. */
  morsim__query *scene;
  const morsim__geo_origin *geo;
  /* The environment's properties as the scene gave them (a JSON object),
   * or NULL. */
  const struct cJSON *env;
  /* Passive objects, to move or carry (see above); NULL in a bare context. */
  const morsim__passive_ops *passives;
  /* Zones (world/passive.h, MORSE's Zone): how many of the scene's zones
   * of type `type` (NULL: of any type) hold the world point `point`,
   * boundary included. Installed by world/; NULL in a bare context (then
   * no zone holds anything). Call it through morsim__ctx_zones_at. */
  int (*zones_at)(const struct morsim_world *w, const double point[3], const char *type);
  /* The world's log (its callback or stderr, at its log level), installed
   * by world/; NULL in a bare context (silent). Components log through
   * morsim__ctx_log: morsim__log is world/'s, a call up a layer. */
  void (*log)(struct morsim_world *w, int level, const char *msg);
  /* The scene's gravity, m/s^2 along -z (MORSE's blenderapi.gravity(),
   * 9.81 unless the scene sets another): the IMU adds it to its
   * acceleration, the Barometer's exponent uses it. 0 in a bare context. */
  double gravity;
} morsim__ctx;

/* Logs one line (MORSIM_LOG_*) through the context's hook, if any. */
static inline void morsim__ctx_log(const morsim__ctx *ctx, int level, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static inline void morsim__ctx_log(const morsim__ctx *ctx, int level, const char *fmt, ...) {
  if (!ctx || !ctx->log) return;
  char msg[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  ctx->log(ctx->world, level, msg);
}

/* MORSE's in_zones(type=...) for a point: how many zones hold it (0 when
 * the context has no zones hook). Battery's Charging zones. */
static inline int morsim__ctx_zones_at(const morsim__ctx *ctx, const double point[3],
                                       const char *type) {
  return ctx->zones_at ? ctx->zones_at(ctx->world, point, type) : 0;
}

/* Completes `self`'s running async request, as MORSE's completed(). */
static inline void morsim__ctx_complete(const morsim__ctx *ctx, struct morsim__object *self,
                                        int status, const char *json_result) {
  if (ctx->complete) ctx->complete(ctx->world, self, status, json_result);
}

typedef struct morsim__type {
  const char *name;        /* MORSE class name, reported by `details` */
  morsim_kind kind;
  size_t state_size;       /* the type's state struct */
  const morsim__field *fields;
  int nfields;
  const morsim__field *props;
  int nprops;
  const morsim__service *services;
  int nservices;
  double frequency;                 /* default Hz (sensors/actuators) */
  const char *const *levels;        /* NULL-terminated, first = default; or NULL */
  /* The Python class MORSE instantiates, which `details` reports, when it
   * is not `name`: a builder preset (Sick is a LaserScanner) or a level
   * (Odometry's integrated level is an IntegratedOdometry). `morse_class`
   * NULL: `name`; `level_classes` parallel to `levels` (an entry NULL, or
   * the array NULL: `morse_class`). morsim__object_class_name reads them. */
  const char *morse_class;
  const char *const *level_classes;
  const morsim__robot_model *robot; /* robots only */
  /* After defaults and properties are applied, before the first tick. */
  int (*init)(struct morsim__object *self, morsim__ctx *ctx);
  /* Once per due tick. Sensors fill their record; actuators act. */
  void (*tick)(struct morsim__object *self, morsim__ctx *ctx);
  /* Preempt or cancel: stop what the running async service was doing.
   * The framework then answers the request PREEMPTED. */
  void (*interrupt)(struct morsim__object *self, morsim__ctx *ctx);
  /* Optional, for a type that other components are mounted on (a PTU's
   * tilt head, an armature's end effector): where that mount is now
   * relative to where it is at rest, in the type's own frame (identity at
   * rest). A component whose `parent` is one of this type moves with it:
   * morsim__object_world_xform composes it in. */
  void (*child_xform)(const struct morsim__object *self, morsim__xform *out);
} morsim__type;

/* Designated initializers of a table and its count, from one array:
 * `MORSIM__FIELDS(pose_fields)` in a morsim__type. MORSIM__SERVICES also
 * fills the services/nservices pair of services/' builtins. */
#define MORSIM__FIELDS(a) .fields = (a), .nfields = (int)MORSIM__COUNT(a)
#define MORSIM__PROPS(a) .props = (a), .nprops = (int)MORSIM__COUNT(a)
#define MORSIM__SERVICES(a) .services = (a), .nservices = (int)MORSIM__COUNT(a)

/* ------------------------------------------------------------ objects */

struct morsim__pending;

/* A robot or component instance inside a world. */
typedef struct morsim__object {
  /* What every tick reads first, in the object's first 64 bytes (a tick
   * of 100,000 robots walks 300,000 objects: one cache line each, not
   * five). The flags are bytes: the object is 144 bytes (see
   * morsim__object_cold). */
  const morsim__type *type;
  void *state;                     /* the type's state struct (robots: morsim__robot_state first) */
  struct morsim__object *robot;    /* owning robot; NULL for robots */
  morsim__body *body;              /* robots */
  double frequency;
  uint64_t first_tick;
  unsigned char active;            /* simulation activate/deactivate */
  unsigned char has_run;
  /* Sensors: set to 1 by the framework before each due tick. A tick that
   * clears it (morsim__object_skip_publish) has produced no record: that
   * tick runs no modifiers, streams nothing and leaves `timestamp` and
   * get_local_data as they were (MORSE's components that run only while a
   * logic brick fires, such as Collision's touch sensor). */
  unsigned char publish;
  unsigned char command_new;       /* actuators: `command` holds a new line */
  unsigned char stream;            /* has a socket stream */
  unsigned char services;          /* add_service('socket') */
  int nmodifiers;
  int index;                       /* in world->objects */
  /* A sensor's tick also reads these and `local`: the next 32 bytes. */
  double timestamp;                /* sensors: the record's first field */
  /* alter(...): the modifier chain, in the order given (modifier.h). */
  struct morsim__modifier_inst *modifiers;
  /* The component this one is mounted on (MORSE's ptu.append(camera),
   * arm.append(gripper)), of the same robot, or NULL: on the robot itself.
   * `local` stays the pose in the robot at rest; the parent's type's
   * child_xform moves it. Set by the scene ("parent"), before the build. */
  struct morsim__object *parent;
  /* Robots: the builder pose (a bodied robot's in the world's pool until
   * the build, NULL after it: its body has its pose; a body-less robot's
   * its own, its live pose); components: the pose in the robot, NULL while
   * it is the identity (no 96 bytes in every object). Read it with
   * morsim__object_local, write it with morsim__object_set_local. */
  morsim__xform *local;
  /* The rest, read by services, streams and scene queries. */
  char *name;                      /* fully qualified */
  const char *level;               /* one of type->levels, or NULL */
  struct morsim__pending *running; /* the one async request of MORSE's model */
  /* What only a streamed object or one with free properties has (its
   * stream's port and handle, its game properties): made by the first
   * write (morsim__object_cold_make), NULL before; read it through the
   * accessors below. */
  struct morsim__object_cold *cold;
  /* This object's noise (world seed + its name): made with its first
   * modifier (the only code that draws), seeded by the build; NULL
   * without. */
  morsim__rng *rng;
  /* Actuator input: the newest complete line from the stream (latest
   * wins), `command_new` set; made by the first line
   * (morsim__object_command), NULL before. */
  morsim__buf *command;
} morsim__object;

/* An object's rarely present parts (morsim__object.cold): 144-byte objects,
 * not 160, so that with its state and name a Pose or a MotionVW takes one
 * 16-byte step of malloc's fewer. */
typedef struct morsim__object_cold {
  int stream_port_hint;
  int stream_port;     /* bound port, set by net/ at start */
  void *stream_handle; /* owned by net/ */
  /* Free game properties (the builder's properties(Obstacle=True) on a
   * name the type does not declare): a JSON object, owned; NULL if none. */
  struct cJSON *game_props;
} morsim__object_cold;

/* `o->cold`, made (zeroed) if it is not yet; NULL when out of memory. */
morsim__object_cold *morsim__object_cold_make(morsim__object *o);
static inline int morsim__object_stream_port_hint(const morsim__object *o) {
  return o->cold ? o->cold->stream_port_hint : 0;
}
static inline int morsim__object_stream_port(const morsim__object *o) {
  return o->cold ? o->cold->stream_port : 0;
}
static inline void *morsim__object_stream_handle(const morsim__object *o) {
  return o->cold ? o->cold->stream_handle : NULL;
}
static inline const struct cJSON *morsim__object_game_props_(const morsim__object *o) {
  return o->cold ? o->cold->game_props : NULL;
}
static inline const char *morsim__object_name_(const morsim__object *o) { return o->name; }

#define MORSIM__STATE(obj, T) ((T *)(obj)->state)

/* An actuator's `command` buffer, made on first use (a sensor's too: its
 * stream's lines are dropped before they get here); NULL when out of
 * memory. */
morsim__buf *morsim__object_command(morsim__object *o);

/* The identity pose, what a NULL `local` stands for. */
extern const morsim__xform morsim__object_identity;
/* An object's `local` (never NULL). */
static inline const morsim__xform *morsim__object_local(const morsim__object *o) {
  return o->local ? o->local : &morsim__object_identity;
}
/* Sets it: allocated once it is not the identity (bit for bit); a robot
 * made by the API has one until the build. 0, or MORSIM_ENOMEM (nothing
 * changed; never for a robot made by the API before the build). */
int morsim__object_set_local(morsim__object *o, const morsim__xform *t);

/* From a sensor's tick: this tick publishes nothing (see `publish`). */
static inline void morsim__object_skip_publish(morsim__object *o) { o->publish = 0; }

/* The robot an entity belongs to, or NULL for a passive one. */
static inline morsim__object *morsim__entity_object(const morsim__entity *e) {
  if (!e || e->kind != MORSIM__ENTITY_OBJECT) return NULL;
  return e->object;
}
/* A robot's entity (in its state), NULL for a component. */
static inline morsim__entity *morsim__object_entity(const morsim__object *o) {
  if (!o->state || o->type->kind != MORSIM_KIND_ROBOT) return NULL;
  return &((morsim__robot_state *)o->state)->entity;
}

/* --------------------------------------------------------- framework */

/* The registry (registry.c). NULL when unknown. */
const morsim__type *morsim__type_find(const char *name);
int morsim__type_count(void);
const morsim__type *morsim__type_at(int i);
/* Writes type `t`'s description (one element of morsim_types_json's
 * "types", describe.c). 0, or MORSIM_ENOMEM (the writer holds a truncated
 * text). */
int morsim__type_describe_json(morsim__jw *jw, const morsim__type *t);

/* A type's properties in MORSE's order: a robot's morsim__robot_props,
 * then the type's own table. */
int morsim__type_nprops(const morsim__type *t);
const morsim__field *morsim__type_prop(const morsim__type *t, int i);

/* Applies field and property defaults into a fresh state (a robot's from
 * its model). A robot's state is at least a morsim__robot_state. */
void morsim__object_apply_defaults(morsim__object *o);
/* Sets a property by Blender name from a JSON value; errors go to `err`:
 * MORSIM_ENOPROP (no such property, in MORSE's words), MORSIM_EINVAL (the
 * wrong type), MORSIM_ERANGE (out of range, too many elements). The
 * set_property service's: builder-only properties are unknown to it.
 * morsim__object_configure_property is the scene's and the API's, which
 * reaches them too. */
int morsim__object_set_property(morsim__object *o, const char *prop, const struct cJSON *value,
                                morsim__buf *err);
int morsim__object_configure_property(morsim__object *o, const char *prop,
                                      const struct cJSON *value, morsim__buf *err);
const morsim__field *morsim__object_find_property(const morsim__object *o, const char *name);
/* A free game property: kept as given (a copy), replacing one of that
 * name. 0 or MORSIM_ENOMEM. */
int morsim__object_set_game_property(morsim__object *o, const char *prop,
                                     const struct cJSON *value);
/* A free game property's value, or NULL when `o` has none of that name
 * (what sensors filter on: Obstacle, Catch_me...). */
const struct cJSON *morsim__object_game_property(const morsim__object *o, const char *prop);
/* Writes it as json.dumps would: 0, or MORSIM_ENOPROP when there is none. */
int morsim__object_write_game_property(morsim__jw *jw, const morsim__object *o, const char *prop);
/* A robot's state (NULL for components). */
morsim__robot_state *morsim__object_robot_state(const morsim__object *o);
/* The Python type name of a field type ("float", "int", "bool", "string",
 * "list", "dict"), as get_properties reports it and messages use it. */
const char *morsim__ftype_name(morsim__ftype t);
/* A field's default into `state`, and a JSON value into it if its type
 * fits: 1 taken, 0 refused (the wrong type), -1 refused (a number out of
 * the field's range), -2 (too many elements). For tables other than a
 * type's (modifier.h). */
void morsim__field_set_default(void *state, const morsim__field *f);
int morsim__field_take(void *state, const morsim__field *f, const struct cJSON *v);
/* Takes a JSON value into a field; on refusal appends why ("must be a
 * float, not string", "must be from 0 to 1, not 2", "holds at most 8
 * elements, not 9") to `err` and returns MORSIM_EINVAL or MORSIM_ERANGE. */
int morsim__field_parse(void *state, const morsim__field *f, const struct cJSON *v,
                        morsim__buf *err);
/* Writes a field's or property's value as JSON (its own encoder if it has
 * one). */
void morsim__field_write(morsim__jw *jw, const morsim__field *f, const void *state);
/* Is the record field `f` part of abstraction level `level` (NULL: the
 * type has no levels)? */
int morsim__field_in_level(const morsim__field *f, const char *level);

/* The class MORSE would have instantiated for `o` (its type's
 * morse_class, or its level's): what `simulation details` reports. */
const char *morsim__object_class_name(const morsim__object *o);

/* The record (`local_data`) in MORSE's order: timestamp first for sensors. */
void morsim__object_encode(const morsim__object *o, morsim__jw *jw);
/* Merges one JSON line into an actuator's record: known keys of the right
 * type are taken, unknown keys ignored. Returns the number of keys taken,
 * or -1 when the line is not a JSON object (`err` says why). */
int morsim__object_merge(morsim__object *o, const char *line, size_t len, morsim__buf *err);

/* Is the component due on tick `tick` (its frequency against the world's
 * tick rate, drift-free)? */
int morsim__object_due(morsim__object *o, uint64_t tick, double tick_rate);

/* World pose of a robot (its body) or of a component: robot * mounts *
 * local, where each parent up the chain whose type has a child_xform adds
 * its motion (parent.local * child_xform * parent.local^-1). */
void morsim__object_world_xform(const morsim__object *o, morsim__xform *out);
/* morsim__xform_compose(a, identity, out) bit for bit, without the
 * product (what the world pose of a component at its robot's origin
 * takes); 0 (nothing written) when `a` is not finite. */
int morsim__xform_compose_identity(const morsim__xform *a, morsim__xform *out);
/* Linear and angular velocity in the world frame of a robot, or of a
 * component's robot (zero before the world is built). */
void morsim__object_velocity(const morsim__object *o, double lin[3], double ang[3]);

/* MORSE's apply_speed in Velocity mode, from actuator `self` to its robot:
 * the robot's velocity set in its own frame until the actuator runs again;
 * a ground robot keeps the vertical speed physics gave it. Zero stops the
 * robot. */
void morsim__robot_apply_speed(morsim__object *self, const morsim__ctx *ctx, const double lin[3],
                               const double ang[3]);

/* The rest of MORSE's apply_speed and force_pose (core/robot.py,
 * reference 4.2), shared by MotionVW, MotionXYW, Destination,
 * Orientation and Teleport (components/apply.c).
 *
 * MORSE's Position kind: the robot is moved kinematically by the given
 * per-call amounts in its own frame (the caller divides its speeds by its
 * frequency), the translation first, then the rotation (Euler XYZ, roll
 * about x, pitch about y, yaw about z); a NoGravity robot's linear
 * velocity is zeroed, as MORSE's was. */
void morsim__robot_apply_move(morsim__object *self, const morsim__ctx *ctx, const double dlin[3],
                              const double dang[3]);
/* apply_speed(kind, lin, ang) with MORSE's ControlType string: "Position"
 * is morsim__robot_apply_move (lin and ang already per call), anything
 * else the Velocity kind (morsim__robot_apply_speed). */
void morsim__robot_apply_kind(morsim__object *self, const morsim__ctx *ctx, const char *kind,
                              const double lin[3], const double ang[3]);
/* MORSE's force_pose(position, rotation): the robot's world position
 * and/or rotation (row-major 3x3) set (NULL: kept), its velocity zeroed,
 * any drive ended and, for a dynamic body, its weight cancelled for the
 * next step, so a robot forced on every tick is pinned where it is put.
 * A speed command of the same tick (apply_speed, apply_move, whichever
 * actuator runs first) does not move a robot whose position was forced,
 * and the first actuator to force the position (the rotation) on a tick
 * holds it: a later force_pose of that tick leaves that part alone.
 * A robot without a body gets its pose (its `local`) set. Returns 0, or
 * -1 when the position is outside the world (nothing moves). */
enum { MORSIM__FORCED_POSITION = 1, MORSIM__FORCED_ROTATION = 2 };
int morsim__robot_force_pose(morsim__object *self, const morsim__ctx *ctx, const double p[3],
                             const double R[9]);
/* What morsim__robot_force_pose forced on `robot` in the current tick
 * (MORSIM__FORCED_* bits; 0: nothing). */
int morsim__robot_forced(const morsim__object *robot, const morsim__ctx *ctx);
/* A world-frame force (N) and torque (N m) on `self`'s robot, at its
 * centre of mass, from now until the actuator runs again (every tick of a
 * world faster than its frequency, every substep of a slower one),
 * replacing what `self` applied before and adding to other actuators'
 * (physics: morsim__body_hold_force). Nothing on a robot without a body. */
void morsim__robot_apply_force(morsim__object *self, const morsim__ctx *ctx, const double f[3],
                               const double t[3]);


/* The world's log (implemented by world/). Components log through
 * morsim__ctx_log: a call from components/ fails the layer check. */
void morsim__log(struct morsim_world *w, int level, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
