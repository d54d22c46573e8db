/*
 * The physics scene: the only user of ODE. A static ground (the `empty`
 * environment: the infinite plane z = 0; MORSE's was a 40 x 40 m box) and
 * rigid bodies on it, stepped at a fixed dt that the caller owns. Physics
 * never reads the wall clock.
 * All calls stay on the world's thread.
 */
#ifndef MORSIM_PHYSICS_PHYSICS_H
#define MORSIM_PHYSICS_PHYSICS_H

#include "cxx/geom.h"

struct dxSpace;
struct dxGeom;

/* Positions stay within +-100 km on every axis: ODE aborts the process on
 * coordinates it cannot bound (1e10 m was enough). */
#define MORSIM__WORLD_LIMIT 1.0e5

typedef struct morsim__physics morsim__physics;
typedef struct morsim__body morsim__body;

/* Shapes of bodies and static geometry. */
typedef enum morsim__shape {
  MORSIM__SHAPE_BOX,      /* size: extents along local x, y, z */
  MORSIM__SHAPE_SPHERE,   /* size[0]: radius */
  MORSIM__SHAPE_CYLINDER, /* size[0]: radius, size[1]: length along local z */
  MORSIM__SHAPE_PLANE,    /* the local plane z = 0, two-sided for rays; size unused */
  MORSIM__SHAPE_MESH      /* static only: triangles (static_desc), size unused */
} morsim__shape;

typedef struct morsim__body_desc {
  double mass;            /* kg, > 0 */
  /* The collision shape: a box (the default, size = its extents), a
   * sphere or a cylinder (sizes as for static geometry; no plane). */
  morsim__shape shape;
  double size[3];         /* m */
  double box_offset[3];   /* the shape's centre relative to the body origin */
  double friction;        /* material friction; contact mu = product with the ground's */
  double lin_damping;     /* Bullet-style: v *= (1 - d)^dt each step */
  double ang_damping;
  int no_gravity;         /* compensate gravity (MORSE's NoGravity) */
  /* With no_gravity, MORSE's own compensation: the body keeps its gravity
   * and only morsim__body_lift (or _cancel_gravity) cancels it, on the
   * ticks an actuator commands it (components/apply.c; the RMax and the
   * Submarine). Without: no_gravity switches its gravity off for good. */
  int lift_only;
  /* A wheeled robot (MORSE's GroundRobot): its wheels grip the ground with
   * the body's own `friction`, so an undriven one brakes (its motors hold
   * the wheels) instead of coasting; other contacts use the product. */
  int ground_robot;
  /* A kinematic ground body (physics/kinematic.h): no ODE body, its drive
   * integrated on the ground plane, discs against each other and its shape
   * against static geometry; every morsim__body_* call works on it. */
  int kinematic;
  /* A cluster's ghost (another node's robot, doc/cluster.md): nothing here
   * moves it but morsim__body_set_ghost_state (and _set_xform, _reset).
   * Without `kinematic`, an ODE body made kinematic (infinite mass: it
   * pushes the bodies it touches and nothing pushes it) whose shape is in
   * ODE's collision space, so that dynamic robots collide with it; no
   * drive, force, lift, gravity or set_dynamics moves it. With
   * `kinematic`, a kinematic body (kinematic.h) as any other. */
  int ghost;
} morsim__body_desc;

/* NULL when out of memory. `gravity` is along -z, m/s^2; `seed` starts the
 * solver's random constraint order (same seed, same steps: same bits). */
morsim__physics *morsim__physics_new(double gravity, unsigned long seed, int expected_bodies);
void morsim__physics_free(morsim__physics *p);

/* Adds a dynamic body whose origin starts at `pose`. */
morsim__body *morsim__physics_add_body(morsim__physics *p, const morsim__body_desc *desc,
                                       const morsim__xform *pose);

/* One fixed step of `dt` seconds. Returns the number of bodies that had to
 * be reset (state not finite) or parked (left the world) (0 normally). */
int morsim__physics_step(morsim__physics *p, double dt);

/* All bodies freeze (suspend_dynamics) or move again (restore_dynamics). */
void morsim__physics_set_suspended(morsim__physics *p, int suspended);
int morsim__physics_suspended(const morsim__physics *p);

void morsim__body_get_xform(const morsim__body *b, morsim__xform *out);
/* -1 (and nothing moves) when the position is outside the world. */
int morsim__body_set_xform(morsim__body *b, const morsim__xform *pose);
/* Is `p` finite and within MORSIM__WORLD_LIMIT on every axis? */
int morsim__physics_in_world(const double p[3]);
/* 0 while ODE has put the body to sleep (at rest, costing nothing). */
int morsim__body_awake(const morsim__body *b);
/* World-frame linear and angular velocity. */
void morsim__body_get_velocity(const morsim__body *b, double lin[3], double ang[3]);
void morsim__body_set_velocity(morsim__body *b, const double lin[3], const double ang[3]);
/* Like set_velocity, and for the next `steps` steps (until the actuator
 * commands again) the body's contacts carry that velocity, in the body's
 * own frame (a wheeled drive with traction, limited by friction), instead
 * of braking it. Motion actuators use this. On the ground, a body whose
 * friction is above the default material's 0.5 slips, keeping a part of
 * its horizontal command (MORSE's set_friction: 1.4 m instead of 2.0 at
 * friction 5; physics.c, drive_slip). */
void morsim__body_drive(morsim__body *b, const double lin[3], const double ang[3], int steps);
/* For a kinematic-mode body (kinematic.c), a drive given in the body's
 * own frame: it keeps the command's (lin[0], lin[1]) and ang[2] as they
 * are, which is what _drive with the command rotated into the world gives
 * in exact arithmetic, without the round trip's rounding (which made the
 * kept velocity depend on the tick's yaw in its last bits). -1 (nothing
 * done) for an ODE body: the caller rotates and calls _drive. */
int morsim__body_drive_local(morsim__body *b, const double lin[3], const double ang[3], int steps);
/* A kinematic-mode body's pose as it keeps it (it is level): its position
 * and the cosine and sine of its yaw, the rotation _get_xform gives being
 * [c -s 0; s c 0; 0 0 1]. -1 for an ODE body. */
int morsim__body_level_pose(const morsim__body *b, double p[3], double *c, double *s);
/* Stops the body's motion (keeping its vertical speed if asked) and ends
 * any drive, without waking it if it sleeps: what a zero speed command
 * does. */
void morsim__body_hold(morsim__body *b, int keep_vertical);
/* World-frame force (N) and torque (N m) for the next step only. */
void morsim__body_add_force(morsim__body *b, const double force[3], const double torque[3]);
/* Gravity cancelled on the body for the next step only, every substep of
 * it included (MORSE's applyForce(-gravity) in force_pose and in a
 * NoGravity robot's apply_speed); nothing for a NoGravity body, whose
 * gravity is off anyway. */
void morsim__body_cancel_gravity(morsim__body *b);
/* The same for the next `steps` steps (at least one; a longer lift already
 * running is kept): MORSE's NoGravity compensation lasting until the
 * actuator that commanded it runs again (components/apply.c). It wakes the
 * body, so that it falls when nothing lifts it any more. */
void morsim__body_lift(morsim__body *b, int steps);
/* The body's inertia tensor about its centre of mass (its origin), in its
 * own frame, kg m^2, row-major: the shape's, for its mass (a box's
 * m/12 (y^2 + z^2), ... on the diagonal), what Bullet's localInertia gave
 * MORSE's rotorcraft controllers. */
void morsim__body_inertia(const morsim__body *b, double I[9]);
/* A world-frame force (N) and torque (N m) held on the body for the next
 * `steps` steps (at least one), on every substep of them, replacing what
 * `source` held before: an actuator's force lasting until it runs again
 * (ForceTorque, ExternalForce, Drag), so that a 60 Hz actuator in a 120 Hz
 * world pushes on every tick. Forces of different sources add; a zero
 * force and torque releases the source's. Up to MORSIM__BODY_FORCE_SOURCES
 * sources at once: -1 (nothing held) for one more; 0 otherwise. Reset,
 * and dynamics switched off, release them all. */
#define MORSIM__BODY_FORCE_SOURCES 8
int morsim__body_hold_force(morsim__body *b, const void *source, const double force[3],
                            const double torque[3], int steps);
/* A ghost (morsim__body_desc.ghost) posed at `pose`, its owner's state,
 * whose world-frame linear and angular velocity are `lin` and `ang`
 * (NULL: at rest). An ODE ghost is posed at rest, asleep (awake for the
 * step after a new pose, and while an awake body touches it): given the
 * state's velocity, it went on by v dt into a body that its owner had
 * just been stopped by (the other node's ghost of it), launching it at
 * the full drive speed with its infinite mass, and the two nodes' robots
 * then moved together at that speed (an ATRV driven at 1 m/s into another
 * pushed it at 1 m/s; in one process 0.5 m/s; at rest it holds it to a
 * creep of about 3 mm/s: tests/unit/test_cluster.c). A kinematic ghost
 * is posed only. -1 (and nothing moves) when the position is outside the
 * world. On a body that is not a ghost: _set_xform and _set_velocity. */
int morsim__body_set_ghost_state(morsim__body *b, const morsim__xform *pose, const double lin[3],
                                 const double ang[3]);
/* For a cluster's mirror (lib/cluster/mirror.c, doc/cluster.md): exact
 * dead reckoning of kinematic-mode robots (kinematic.c implements these). A robot's state is its pose and the
 * body-frame velocity (vx, vy) and yaw rate its last step integrated it
 * with; stepping that state on with the same velocity
 * (morsim__motion_state_advance) is the very computation a step does, to the
 * bit, so that a ghost stepped here is where its owner's robot is on its
 * node for as long as the owner's velocity stays the same and no contact
 * pushes it. */
typedef struct morsim__motion_state {
  double p[3];
  double yaw, c, s; /* c and s: the cosine and sine of yaw, as the body keeps them */
  double v[3];      /* vx, vy (body frame), yaw rate */
} morsim__motion_state;

/* A kinematic body's state (its velocity 0 when the last step did not
 * move it); `*step` the number of steps its scene has run, `*pure` 1 when
 * its last step (step `*step`) moved it by its velocity only and nothing
 * else moved it since the step before (no contact push, no pose set), so
 * that the state is the previous one advanced once with this velocity.
 * -1 for an ODE body. */
int morsim__body_motion_state(const morsim__body *b, morsim__motion_state *out, unsigned long *step, int *pure);
/* One step of `dt` of a state (nothing when its velocity is 0). */
void morsim__motion_state_advance(morsim__motion_state *st, double dt);
/* Makes a kinematic body a ghost (from then on its steps move it by its
 * velocity without contacts of its own, and this node's robots are pushed
 * out of it as out of a robot at rest) in state `st`, its velocity kept
 * until the next state. `lag` is the state's tick minus this node's: a
 * state ahead of this node is held that many steps, one behind is
 * advanced now. -1 (nothing changes) for an ODE body or a state that is
 * not finite or outside the world. */
int morsim__body_set_ghost_motion(morsim__body *b, const morsim__motion_state *st, long lag, double dt);

/* Back to the start pose at rest (reset_objects). */
void morsim__body_reset(morsim__body *b);
/* Per-body dynamics on/off (set_object_dynamics). */
void morsim__body_set_dynamics(morsim__body *b, int enabled);
void morsim__body_set_mass(morsim__body *b, double mass);
void morsim__body_set_friction(morsim__body *b, double friction);
/* MORSE's NoGravity and GroundRobot, changed after the body was made (as
 * in its morsim__body_desc; lift_only stays as made). */
void morsim__body_set_flags(morsim__body *b, int no_gravity, int ground_robot);
double morsim__body_mass(const morsim__body *b);


/* ---- how the scene is solved: the broad phase, the solver and ODE's
 * threads. morsim__physics_new picks the defaults that bench/bench_physics
 * measured best (bench/RESULTS.md, "Physics per body"); the benchmark
 * calls this to compare the others. */
typedef enum morsim__space_kind {
  MORSIM__SPACE_AUTO,     /* by the expected body count, as morsim__physics_new does */
  MORSIM__SPACE_SIMPLE,   /* every pair */
  MORSIM__SPACE_HASH,     /* ODE's multi-resolution hash */
  MORSIM__SPACE_SAP,      /* sweep and prune, along x then y */
  MORSIM__SPACE_QUADTREE  /* a quadtree over `extent` (benchmark only: ODE cannot
                             list its geoms, which queries need) */
} morsim__space_kind;

typedef struct morsim__physics_tuning {
  morsim__space_kind space;
  double extent[2];   /* QUADTREE: half-sizes in x and y about the origin, m */
  int iterations;     /* QuickStep iterations (> 0), or 0 for dWorldStep (exact LCP) */
  int threads;        /* ODE worker threads for island stepping; 0: none (the default) */
  /* A driven body's face flat on static geometry (a robot's box on the
   * ground: 4 contacts at a parallelogram's corners): 0 (the default)
   * gives friction to two diagonal corners only, at twice the friction
   * coefficient, the same total friction bound (the two diagonals carry
   * the same share of any load that varies linearly over the face) with 8
   * constraint rows instead of 12; 1 gives every contact ODE's 3 rows, as
   * before. Undriven bodies always get every contact's friction. */
  int full_contacts;
} morsim__physics_tuning;

/* The scene's current settings. */
void morsim__physics_get_tuning(const morsim__physics *p, morsim__physics_tuning *out);
/* Changes them; geoms move to the new space in their order. -1 (nothing
 * changed) on a bad value or out of memory. */
int morsim__physics_tune(morsim__physics *p, const morsim__physics_tuning *t);

/* The body's owner (the world's object), reported by scene queries. */
void morsim__body_set_owner(morsim__body *b, void *owner);
void *morsim__body_owner(const morsim__body *b);

/* ---- static geometry: fixed shapes that bodies collide with and scene
 * queries (physics/query.h) hit. */

typedef struct morsim__static_desc {
  morsim__shape shape;
  double size[3];  /* m, finite and > 0 where used */
  double friction; /* material friction, >= 0; contact mu = product with the body's */
  void *owner;     /* reported by queries; never dereferenced by physics */
  /* MORSIM__SHAPE_MESH: triangles (3 indices into `vertices` each) over
   * vertices (x, y, z each) in the pose's frame; copied. A surface: rays
   * hit either side. */
  const double *vertices;
  int n_vertices;
  const unsigned *triangles;
  int n_triangles;
} morsim__static_desc;

typedef struct morsim__static morsim__static;

/* A static shape at `pose` (centred on it; a cylinder's axis and a plane's
 * normal are the pose's local z). NULL on a bad description or pose (sizes
 * not finite and positive, position outside the world) or out of memory.
 * Freed with the scene or by morsim__static_remove. */
morsim__static *morsim__physics_add_static(morsim__physics *p, const morsim__static_desc *desc,
                                           const morsim__xform *pose);
void morsim__static_remove(morsim__static *s);
/* -1 (and nothing moves) when the position is outside the world. */
int morsim__static_set_xform(morsim__static *s, const morsim__xform *pose);
void morsim__static_get_xform(const morsim__static *s, morsim__xform *out);
void *morsim__static_owner(const morsim__static *s);
/* The `empty` ground's owner for queries (NULL until set). */
void morsim__physics_set_ground_owner(morsim__physics *p, void *owner);

/* ---- for physics/query.c only: the ODE side of the scene. */
struct dxSpace *morsim__physics_space(const morsim__physics *p);
/* The kinematic bodies' query geoms (physics/kinematic.h), posed now; NULL
 * when there are none. Their geoms' owner comes from geom_owner too. */
struct dxSpace *morsim__physics_kin_space(morsim__physics *p);
/* The kinematic bodies themselves (physics/kinematic.h), NULL when none. */
struct morsim__kin_scene *morsim__physics_kin(const morsim__physics *p);
/* Goes up whenever a body may have moved (a step, a teleport, a reset, a
 * new body) and whenever static geometry changes; the second counts
 * static changes only. Queries rebuild their caches when these move. */
unsigned long morsim__physics_moves(const morsim__physics *p);
unsigned long morsim__physics_static_changes(const morsim__physics *p);
/* The owner of a geom of this scene; *is_body tells a body's box from
 * static geometry. */
void *morsim__physics_geom_owner(struct dxGeom *g, int *is_body);
/* Category bits of the scene's geoms (ODE's collide bits: static geometry
 * only collides with bodies). */
#define MORSIM__GEOM_BODY 1u
#define MORSIM__GEOM_STATIC 2u

#endif
