/*
 * Scene queries against everything the physics scene holds: its static
 * geometry (physics.h: boxes, spheres, cylinders, planes, triangle meshes,
 * the ground) and its bodies' shapes, as they are after the last step.
 * Ray casts, scans, radius queries and line of sight; components reach
 * them through their context. All calls stay on the world's thread.
 *
 * Two back-ends behind this interface, with the same answers (to 1e-9 m):
 * ODE (a ray geom collided with the scene's space; ODE's own ray colliders,
 * double precision) and Embree 3 (a BVH over the same shapes, packets of
 * 16 rays for scans, every candidate shape intersected exactly in double
 * precision here). Embree is the default where it is built in: 5-9 times
 * faster on scans (bench_raycast; bench/RESULTS.md). Its copy of the scene
 * is brought up to date by the first query after something moved, which
 * costs about 1 us per moving body (75-150 us for 100 robots) and nothing
 * while every body sleeps. ODE's stays as the back-end of builds without
 * Embree (MORSIM_EMBREE=OFF) and as the tests' reference.
 *
 * Ray conventions (those of ODE's rays): directions need not be unit
 * length; a distance is metres along the ray. A ray that starts inside a
 * solid hits where it leaves it. Planes and meshes are surfaces, hit from
 * either side. The normal given with a hit faces the ray
 * (normal . direction <= 0). When shapes are hit at the same distance, a
 * body wins over static geometry and anything over a plane (a robot on the
 * ground seen from below is the robot).
 */
#ifndef MORSIM_PHYSICS_QUERY_H
#define MORSIM_PHYSICS_QUERY_H

#include "physics/physics.h"

typedef struct morsim__query morsim__query;

typedef enum morsim__query_backend {
  MORSIM__QUERY_DEFAULT, /* Embree when built in, else ODE */
  MORSIM__QUERY_ODE,
  MORSIM__QUERY_EMBREE
} morsim__query_backend;

/* Owners that a query looks through (the casting robot and its
 * components, the target of a line of sight). NULL means none. */
typedef struct morsim__query_filter {
  void *const *ignore;
  int n_ignore;
} morsim__query_filter;

typedef struct morsim__ray_hit {
  int hit;           /* 0: nothing within range */
  double distance;   /* along the ray; max_range on a miss */
  double point[3];   /* origin + distance * unit direction */
  double normal[3];  /* unit, facing the ray; zero on a miss */
  void *owner;       /* the geom's owner (NULL if it has none or on a miss) */
  int is_body;       /* the hit geom is a body's box */
} morsim__ray_hit;

typedef struct morsim__near {
  void *owner;
  double distance; /* from the point to the owner's nearest shape; 0 inside */
  int is_body;
} morsim__near;

/* A query engine on `p` (which must outlive it). NULL when out of memory
 * or when the back-end asked for is not built in
 * (morsim__query_have_embree). */
morsim__query *morsim__query_new(morsim__physics *p, morsim__query_backend backend);
void morsim__query_free(morsim__query *q);
morsim__query_backend morsim__query_backend_of(const morsim__query *q);
int morsim__query_have_embree(void);
const char *morsim__query_backend_name(morsim__query_backend b);

/* Brings the back-end's copy of the scene up to date (bodies moved, static
 * geometry changed); every query does it first, so calling it is needed
 * only to pay that cost at a chosen time (once per tick). 0 or
 * MORSIM_ENOMEM. */
int morsim__query_sync(morsim__query *q);

/* The nearest hit along one ray of at most `max_range` m (> 0 and finite).
 * 1 hit, 0 miss, MORSIM_EINVAL for a direction that is zero or not finite,
 * an origin outside the world or a bad range. */
int morsim__query_ray(morsim__query *q, const double origin[3], const double dir[3],
                      double max_range, const morsim__query_filter *filter,
                      morsim__ray_hit *out);

/* `n` rays: origins[3 * i] (or one origin for all when `shared_origin`),
 * dirs[3 * i], out[i]. Returns the number of hits or MORSIM_EINVAL (then
 * `out` is undefined). */
int morsim__query_rays(morsim__query *q, int n, const double *origins, int shared_origin,
                       const double *dirs, double max_range,
                       const morsim__query_filter *filter, morsim__ray_hit *out);

/* A scan from `frame`'s origin: n_pitch layers (pitches in radians about
 * the frame's y, up positive; NULL and 1 for a 2-D scan in the frame's xy
 * plane) of n_yaw rays at yaw_min + k * yaw_step about its z, from its x.
 * out[layer * n_yaw + k]. Returns the number of hits or MORSIM_EINVAL. */
int morsim__query_scan(morsim__query *q, const morsim__xform *frame, double yaw_min,
                       double yaw_step, int n_yaw, const double *pitches, int n_pitch,
                       double max_range, const morsim__query_filter *filter,
                       morsim__ray_hit *out);

/* Every owner with a shape within `radius` m of `point`, by the exact
 * distance from the point to the shape (0 inside it; a plane is a
 * surface), each owner once with its nearest shape, nearest first. Geoms
 * without an owner are not reported. Fills at most `max` entries and
 * returns how many there are (more than `max` when `out` was short), or
 * MORSIM_EINVAL. */
int morsim__query_radius(morsim__query *q, const double point[3], double radius,
                         const morsim__query_filter *filter, morsim__near *out, int max);

/* 1 when nothing lies on the segment from `a` to `b` (a surface exactly at
 * `b` does not count), 0 when something does, MORSIM_EINVAL for points
 * outside the world. */
int morsim__query_line_of_sight(morsim__query *q, const double a[3], const double b[3],
                                const morsim__query_filter *filter);

#endif
