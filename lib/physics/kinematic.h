/*
 * Kinematic ground bodies (physics.h: morsim__body_desc.kinematic), for
 * fleets and swarms: no ODE body and no rigid-body solve. Private to the
 * physics layer: physics.c hands every morsim__body_* call on such a body
 * to the functions below, so that components, which only use the body
 * API, work unchanged on them.
 *
 * The model (kinematic.c):
 * - state: x, y, yaw on the ground plane and z as placed; roll and pitch
 *   are zero (a kinematic robot stays level). Gravity, forces, torques,
 *   lifts, mass and friction change nothing (the mass is kept for
 *   morsim__body_mass / _inertia).
 * - motion: the body-frame planar velocity (vx, vy) and the yaw rate w of
 *   the last morsim__body_drive (or _drive_local, whose body-frame command
 *   is kept as given: motion actuators through morsim__robot_apply_speed),
 *   integrated exactly along the arc each
 *   step (a robot driven at v, w for t seconds ends where the unicycle
 *   model says, to rounding) for the drive's steps; then it stops (no
 *   inertia, no coasting). morsim__body_set_velocity sets a velocity kept
 *   until the next command; _hold stops it; the vertical components of a
 *   command and the rates about x and y are dropped.
 * - contacts, resolved after every robot moved, in index order
 *   (deterministic):
 *   1. kinematic against kinematic, as discs (the circle around the
 *      shape's footprint, so that shapes never overlap) found through a
 *      uniform grid (cells two radii wide, wrapped onto a table of about
 *      2N cells so that neighbouring cells are neighbours in memory): a moving
 *      robot overlapping another is moved back out along the line between
 *      centres, both by half the overlap when both moved this step, all of
 *      it when the other one is at rest (robots do not push each other);
 *   2. a moving robot against static geometry (physics.h's boxes, spheres,
 *      cylinders, meshes; not planes, not the ground) and dynamic (ODE)
 *      bodies, with its real shape at its yaw, through ODE's narrow phase:
 *      moved out along each contact's horizontal normal by its depth
 *      (contacts whose normal is mostly vertical, |n_z| > 0.7, are
 *      ignored: no climbing). A dynamic body stops a kinematic robot as a
 *      wall does and is not pushed by it;
 *   3. (in physics.c's ODE step) each awake dynamic body against the
 *      kinematic bodies near it, through their query geoms below: ODE
 *      contacts against them as against static geometry, so a kinematic
 *      robot is a wall to a dynamic body and is not moved by it.
 * - scene queries: every kinematic body gets an ODE geom of its shape in a
 *   space of its own, made by the first query and posed when a query
 *   follows a move (morsim__kin_query_space), so that a swarm without
 *   range sensors pays for neither. Radius queries take their candidates
 *   from a grid of those geoms (morsim__kin_query_near), not from every
 *   geom as ODE's collide2 on a hash space does.
 */
#ifndef MORSIM_PHYSICS_KINEMATIC_H
#define MORSIM_PHYSICS_KINEMATIC_H

#include "physics/physics.h"

/* The first member of both body records: 0 for an ODE body (physics.c),
 * this for a kinematic one. */
#define MORSIM__KIN_TAG 0x4b494e31u

typedef struct morsim__kin_scene morsim__kin_scene;

static inline int morsim__body_is_kinematic(const morsim__body *b) {
  return *(const unsigned *)(const void *)b == MORSIM__KIN_TAG;
}

/* A kinematic body in *ks (made on first use). NULL when out of memory. */
morsim__body *morsim__kin_add(morsim__physics *p, morsim__kin_scene **ks,
                              const morsim__body_desc *d, const morsim__xform *pose);
void morsim__kin_free(morsim__kin_scene *k);
/* One step (the caller skips it while the scene is suspended). */
int morsim__kin_step(morsim__kin_scene *k, double dt);
/* Goes up whenever a kinematic body moved (added to physics_moves). */
unsigned long morsim__kin_moves(const morsim__kin_scene *k);
int morsim__kin_count(const morsim__kin_scene *k);
/* The cluster's ghosts that are lazy now (kinematic.c: far from every
 * body of this node, not stepped until something needs them). */
int morsim__kin_lazy_count(const morsim__kin_scene *k);
/* The space holding the bodies' query geoms, made and posed now; NULL
 * when out of memory. */
struct dxSpace *morsim__kin_query_space(morsim__kin_scene *k);
/* Radius queries: fn(data, probe, geom) for each of those geoms whose
 * disc (in the plane) comes within r of p, in a fixed order, through a
 * grid made with the geoms' poses. -1 (nothing called) when there is no
 * such grid (out of memory, or the space not brought up to date since a
 * move): the caller then tests every geom. */
int morsim__kin_query_near(morsim__kin_scene *k, const double p[3], double r, void *data,
                           void (*fn)(void *, struct dxGeom *, struct dxGeom *),
                           struct dxGeom *probe);
/* The owner of one of those geoms. */
void *morsim__kin_geom_owner(struct dxGeom *g);

/* The body API (physics.h), for kinematic bodies. */
void morsim__kin_get_xform(const morsim__body *b, morsim__xform *out);
int morsim__kin_set_xform(morsim__body *b, const morsim__xform *pose);
int morsim__kin_awake(const morsim__body *b);
void morsim__kin_get_velocity(const morsim__body *b, double lin[3], double ang[3]);
void morsim__kin_set_velocity(morsim__body *b, const double lin[3], const double ang[3]);
void morsim__kin_drive(morsim__body *b, const double lin[3], const double ang[3], int steps);
void morsim__kin_hold(morsim__body *b);
void morsim__kin_reset(morsim__body *b);
void morsim__kin_set_dynamics(morsim__body *b, int enabled);
void morsim__kin_set_mass(morsim__body *b, double mass);
double morsim__kin_mass(const morsim__body *b);
void morsim__kin_inertia(const morsim__body *b, double I[9]);
void morsim__kin_set_owner(morsim__body *b, void *owner);
void *morsim__kin_owner(const morsim__body *b);

/* Category bit of the query geoms (physics.h's MORSIM__GEOM_*). */
#define MORSIM__GEOM_KIN 4u

#endif
