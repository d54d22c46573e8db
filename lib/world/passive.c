#include "world/passive.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "world/world.h"

/* Blender's defaults for a rigid body (Bullet's damping, per second). */
#define PASSIVE_LIN_DAMPING 0.04
#define PASSIVE_ANG_DAMPING 0.1

morsim__passive *morsim__passive_new(const char *name, morsim__passive_kind kind) {
  morsim__passive *p = calloc(1, sizeof *p);
  if (!p) return NULL;
  p->name = strdup(name);
  p->properties = cJSON_CreateObject();
  if (!p->name || !p->properties) {
    morsim__passive_free(p);
    return NULL;
  }
  p->kind = kind;
  p->entity = (morsim__passive_entity){{MORSIM__ENTITY_PASSIVE, NULL}, &p->name, &p->properties};
  p->shape = kind == MORSIM__PASSIVE_ZONE ? MORSIM__SHAPE_BOX : MORSIM__SHAPE_NONE;
  p->friction = 0.5;
  p->visible = 1;
  morsim__xform_identity(&p->start);
  p->pose = p->start;
  return p;
}

void morsim__passive_free(morsim__passive *p) {
  if (!p) return;
  free(p->name);
  free(p->zone_type);
  morsim__mesh_free(&p->mesh);
  cJSON_Delete(p->properties);
  free(p);
}

int morsim__world_add_passive(morsim_world *w, morsim__passive *p) {
  if (w->npassives == w->cap_passives) {
    int cap = w->cap_passives ? w->cap_passives * 2 : 16;
    morsim__passive **list = realloc(w->passives, sizeof *list * (size_t)cap);
    if (!list) return MORSIM_ENOMEM;
    w->passives = list;
    w->cap_passives = cap;
  }
  w->passives[w->npassives++] = p;
  return 0;
}

void morsim__world_truncate_passives(morsim_world *w, int n) {
  while (w->npassives > n) morsim__passive_free(w->passives[--w->npassives]);
  if (w->npassives == 0) {
    free(w->passives);
    w->passives = NULL;
    w->cap_passives = 0;
  }
}

/* A scan: scenes hold tens of passive objects, looked up by services and
 * the loader only, never per tick. */
morsim__passive *morsim__world_find_passive(const morsim_world *w, const char *name) {
  for (int i = 0; i < w->npassives; i++)
    if (strcmp(w->passives[i]->name, name) == 0) return w->passives[i];
  return NULL;
}

int morsim__world_name_reserved(const char *name) {
  return !strcmp(name, "simulation") || !strcmp(name, "time") || !strcmp(name, "communication") ||
         !strcmp(name, "cluster");
}

int morsim__world_name_taken(const morsim_world *w, const char *name) {
  return morsim__world_find(w, name) || morsim__world_find_passive(w, name) ||
         morsim__world_name_reserved(name);
}

static int build_one(morsim_world *w, morsim__passive *p) {
  if (p->kind == MORSIM__PASSIVE_ZONE || p->shape == MORSIM__SHAPE_NONE) return 0;
  if (p->mass > 0) {
    morsim__body_desc d = {.mass = p->mass,
                           .shape = (morsim__shape)p->shape,
                           .size = {p->size[0], p->size[1], p->size[2]},
                           .friction = p->friction,
                           .lin_damping = PASSIVE_LIN_DAMPING,
                           .ang_damping = PASSIVE_ANG_DAMPING};
    p->body = morsim__physics_add_body(w->physics, &d, &p->start);
    if (!p->body) return MORSIM_ENOMEM;
    morsim__body_set_owner(p->body, &p->entity.entity);
    return 0;
  }
  morsim__static_desc d = {.shape = (morsim__shape)p->shape,
                           .size = {p->size[0], p->size[1], p->size[2]},
                           .friction = p->friction,
                           .owner = &p->entity.entity,
                           .vertices = p->mesh.vertices,
                           .n_vertices = p->mesh.n_vertices,
                           .triangles = p->mesh.triangles,
                           .n_triangles = p->mesh.n_triangles};
  p->geom = morsim__physics_add_static(w->physics, &d, &p->start);
  /* The loader checked sizes and pose: only memory can fail here. */
  return p->geom ? 0 : MORSIM_ENOMEM;
}

int morsim__passives_build(morsim_world *w) {
  for (int i = 0; i < w->npassives; i++) {
    morsim__passive *p = w->passives[i];
    p->pose = p->start;
    int rc = build_one(w, p);
    if (rc < 0) return morsim__world_fail(w, rc, "cannot create the geometry of %s", p->name);
  }
  return 0;
}

void morsim__passive_get_xform(const morsim__passive *p, morsim__xform *out) {
  if (p->body) morsim__body_get_xform(p->body, out);
  else if (p->geom) morsim__static_get_xform(p->geom, out);
  else *out = p->pose;
}

int morsim__passive_set_xform(morsim__passive *p, const morsim__xform *pose) {
  if (!morsim__physics_in_world(pose->p)) return -1;
  if (p->body) return morsim__body_set_xform(p->body, pose);
  if (p->geom && morsim__static_set_xform(p->geom, pose) < 0) return -1;
  p->pose = *pose;
  return 0;
}

void morsim__passive_reset(morsim__passive *p) {
  if (p->body) {
    morsim__body_set_dynamics(p->body, 1); /* MORSE restores dynamics too */
    morsim__body_reset(p->body);
  } else {
    morsim__passive_set_xform(p, &p->start);
  }
}

void morsim__passive_set_dynamics(morsim__passive *p, int enabled) {
  if (p->body) morsim__body_set_dynamics(p->body, enabled);
}

int morsim__zone_contains(const morsim__passive *zone, const double point[3]) {
  double d[3] = {point[0] - zone->pose.p[0], point[1] - zone->pose.p[1], point[2] - zone->pose.p[2]};
  double local[3];
  morsim__rotate_inv(zone->pose.R, d, local);
  for (int i = 0; i < 3; i++)
    if (!(fabs(local[i]) <= zone->size[i] / 2)) return 0;
  return 1;
}

int morsim__world_zones_at(const morsim_world *w, const double point[3], const char *type,
                           morsim__passive **out, int max) {
  int n = 0;
  for (int i = 0; i < w->npassives; i++) {
    morsim__passive *z = w->passives[i];
    if (z->kind != MORSIM__PASSIVE_ZONE) continue;
    if (type && strcmp(z->zone_type ? z->zone_type : "", type) != 0) continue;
    if (!morsim__zone_contains(z, point)) continue;
    if (n < max) out[n] = z;
    n++;
  }
  return n;
}

int morsim__world_zones_hook(const morsim_world *w, const double point[3], const char *type) {
  return morsim__world_zones_at(w, point, type, NULL, 0);
}

/* ------------------------------------------- the components' passive hooks */

/* The passive object an entity names, or NULL (a robot, a zone). */
static morsim__passive *entity_passive(const morsim__entity *e) {
  if (!e || e->kind != MORSIM__ENTITY_PASSIVE) return NULL;
  morsim__passive *p = (morsim__passive *)((char *)e - offsetof(morsim__passive, entity));
  return p->kind == MORSIM__PASSIVE_OBJECT ? p : NULL;
}

static int ops_get_xform(morsim_world *w, const morsim__entity *e, morsim__xform *out) {
  (void)w;
  morsim__passive *p = entity_passive(e);
  if (!p) return -1;
  morsim__passive_get_xform(p, out);
  return 0;
}

static int ops_carry(morsim_world *w, const morsim__entity *e, const morsim__xform *pose) {
  (void)w;
  morsim__passive *p = entity_passive(e);
  if (!p) return -1;
  if (p->body) morsim__body_set_dynamics(p->body, 0); /* kinematic: pushes, is not pushed */
  return morsim__passive_set_xform(p, pose);
}

static int ops_drop(morsim_world *w, const morsim__entity *e) {
  (void)w;
  morsim__passive *p = entity_passive(e);
  if (!p) return -1;
  if (p->body) morsim__body_set_dynamics(p->body, 1);
  return 0;
}

static int ops_find(morsim_world *w, const char *name, morsim__xform *out) {
  const morsim__object *o = morsim__world_find(w, name);
  if (o) {
    morsim__object_world_xform(o, out);
    return 0;
  }
  const morsim__passive *p = morsim__world_find_passive(w, name);
  if (!p) return -1;
  morsim__passive_get_xform(p, out);
  return 0;
}

static int ops_within(morsim_world *w, const double point[3], double radius, const char *prop,
                      const morsim__entity **out, int max) {
  int n = 0;
  for (int i = 0; i < w->npassives; i++) {
    morsim__passive *p = w->passives[i];
    if (p->kind != MORSIM__PASSIVE_OBJECT) continue;
    if (prop && !cJSON_GetObjectItemCaseSensitive(p->properties, prop)) continue;
    morsim__xform t;
    morsim__passive_get_xform(p, &t);
    double d[3] = {t.p[0] - point[0], t.p[1] - point[1], t.p[2] - point[2]};
    if (!(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) <= radius)) continue;
    if (n < max) out[n] = &p->entity.entity;
    n++;
  }
  return n;
}

static int ops_bounds(morsim_world *w, const morsim__entity *e, double lo[3], double hi[3]) {
  (void)w;
  const morsim__passive *p = entity_passive(e);
  if (!p) return -1;
  double h[3] = {0, 0, 0};
  switch (p->shape) {
    case MORSIM__SHAPE_BOX:
      for (int i = 0; i < 3; i++) h[i] = p->size[i] / 2;
      break;
    case MORSIM__SHAPE_SPHERE:
      h[0] = h[1] = h[2] = p->size[0];
      break;
    case MORSIM__SHAPE_CYLINDER:
      h[0] = h[1] = p->size[0];
      h[2] = p->size[1] / 2;
      break;
    case MORSIM__SHAPE_MESH:
      if (p->mesh.n_vertices > 0) {
        for (int i = 0; i < 3; i++) lo[i] = hi[i] = p->mesh.vertices[i];
        for (int v = 1; v < p->mesh.n_vertices; v++)
          for (int i = 0; i < 3; i++) {
            double x = p->mesh.vertices[3 * v + i];
            if (x < lo[i]) lo[i] = x;
            if (x > hi[i]) hi[i] = x;
          }
        return 0;
      }
      break;
    default: /* a plane, no shape: its origin */
      break;
  }
  for (int i = 0; i < 3; i++) {
    lo[i] = -h[i];
    hi[i] = h[i];
  }
  return 0;
}

const morsim__passive_ops morsim__world_passive_ops = {ops_get_xform, ops_carry, ops_drop,
                                                       ops_find, ops_within, ops_bounds};
