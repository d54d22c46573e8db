/*
 * Passive objects and zones: the scene's things that are neither robots
 * nor components (MORSE's PassiveObject and Zone, and the geometry of an
 * environment). A passive object is a box, sphere, cylinder, plane or
 * triangle mesh, or a marker with no shape at all; with a mass (not a mesh
 * or a plane) it is a dynamic body that
 * robots push, without one it is static geometry. A zone is a box-shaped
 * volume that nothing collides with, there for sensors to ask which zones
 * hold a point. Both carry free properties (name -> JSON value: `Object`,
 * `Label`, `Type`, `Obstacle`...) that sensors filter on.
 *
 * Their names share the robots' and components' namespace (the scene
 * loader refuses a clash). Scene queries report a passive object's geoms
 * with the morsim__passive as their owner.
 */
#ifndef MORSIM_WORLD_PASSIVE_H
#define MORSIM_WORLD_PASSIVE_H

#include "components/component.h"
#include "cxx/geom.h"
#include "cxx/objmesh.h"
#include "physics/physics.h"

struct morsim_world;
struct cJSON;

/* No geometry: a pose and properties only (a PassiveObject whose Blender
 * model morsim cannot read). */
#define MORSIM__SHAPE_NONE (-1)

typedef enum morsim__passive_kind {
  MORSIM__PASSIVE_OBJECT = 0,
  MORSIM__PASSIVE_ZONE
} morsim__passive_kind;

typedef struct morsim__passive {
  char *name;
  morsim__passive_entity entity; /* what scene queries report it hit (components/component.h) */
  morsim__passive_kind kind;
  int shape;               /* a morsim__shape or MORSIM__SHAPE_NONE; zones: BOX */
  morsim__mesh mesh;       /* MORSIM__SHAPE_MESH: its triangles (static only), owned */
  double size[3];          /* as morsim__static_desc's; zones: the box's extents */
  double mass;             /* > 0: a dynamic body; 0: static geometry */
  double friction;
  char *zone_type;         /* zones: MORSE's `Type` ("Charging"...) */
  struct cJSON *properties; /* an object, owned; never NULL once created */
  morsim__xform start;     /* the scene's pose: reset_objects goes back to it */
  morsim__xform pose;      /* the pose of what has no body */
  int visible;             /* set_object_visibility (headless: remembered only) */
  int from_environment;    /* made from the environment's data at start */
  morsim__body *body;      /* dynamic objects, once built */
  morsim__static *geom;    /* static objects, once built */
} morsim__passive;

/* A new passive named `name` (copied) at the identity pose, with no
 * properties; NULL when out of memory. */
morsim__passive *morsim__passive_new(const char *name, morsim__passive_kind kind);
void morsim__passive_free(morsim__passive *p);

/* Appends `p` (its name not in use) to the world. MORSIM_ENOMEM and
 * nothing added when out of memory. */
int morsim__world_add_passive(struct morsim_world *w, morsim__passive *p);
/* Frees every passive from index `n` on. */
void morsim__world_truncate_passives(struct morsim_world *w, int n);
/* The passive with exactly this name, or NULL. */
morsim__passive *morsim__world_find_passive(const struct morsim_world *w, const char *name);
/* Is the name a pseudo-component's (simulation, time, communication,
 * cluster)? services/dispatch.c answers those before any object, so no
 * robot, passive or fleet may take one. */
int morsim__world_name_reserved(const char *name);
/* Is the name used by a robot, a component, a passive or a pseudo-
 * component (morsim__world_name_reserved)? */
int morsim__world_name_taken(const struct morsim_world *w, const char *name);

/* Creates the physics of every passive (morsim__world_build calls it). */
int morsim__passives_build(struct morsim_world *w);

/* The world pose now, and a move (-1 and nothing moves when the position
 * is outside the world). Moving a dynamic object wakes it. */
void morsim__passive_get_xform(const morsim__passive *p, morsim__xform *out);
int morsim__passive_set_xform(morsim__passive *p, const morsim__xform *pose);
/* Back to the start pose, at rest, with dynamics on (reset_objects). */
void morsim__passive_reset(morsim__passive *p);
/* Dynamic objects only: physics on or off (set_object_dynamics). */
void morsim__passive_set_dynamics(morsim__passive *p, int enabled);

/* Does the zone hold `point` (boundary included)? */
int morsim__zone_contains(const morsim__passive *zone, const double point[3]);
/* The zones holding `point` (of that `type`, or any when NULL), in scene
 * order: fills at most `max` entries and returns how many there are. */
int morsim__world_zones_at(const struct morsim_world *w, const double point[3], const char *type,
                           morsim__passive **out, int max);

#endif
