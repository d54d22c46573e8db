#include "physics/physics.h"
#include "physics/kinematic.h"

#include <math.h>
#include <ode/ode.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#define GROUND_FRICTION 0.5
#define MAX_CONTACTS 8
/* Commands beyond these are not a robot any more; clamping them (and
 * parking bodies that leave the world) keeps ODE's internal checks, which
 * abort the process, from ever firing. */
#define MAX_SPEED 1.0e3 /* m/s */
#define MAX_SPIN 1.0e2  /* rad/s */

struct morsim__body {
  unsigned kind; /* 0; a kinematic body's record (kinematic.c) starts with MORSIM__KIN_TAG */
  morsim__physics *owner;
  dBodyID body;
  dGeomID geom;
  double friction;
  double lin_damping, ang_damping;
  int no_gravity; /* gravity off (NoGravity, unless lift_only) */
  int lift_only;  /* morsim__body_desc.lift_only */
  int ground_robot;
  int dynamics;  /* per-body switch */
  /* Steps left of the last drive command (a motion actuator's, lasting
   * until it runs again): contacts then carry the commanded velocity, as
   * wheels with traction would, so friction limits the drive instead of
   * braking it. In the body's frame, so that a turning robot's drive
   * turns with it. */
  int drive_steps;
  double drive_lin[3], drive_ang[3];
  int lift; /* steps left with the weight cancelled (morsim__body_cancel_gravity, _lift) */
  /* morsim__body_hold_force: forces and torques held for their steps left,
   * one slot per source (an actuator), applied on every substep. */
  struct {
    const void *source;
    double f[3], t[3];
    int steps;
  } held[MORSIM__BODY_FORCE_SOURCES];
  /* It touched static geometry (the ground included) in its last step
   * awake: a drive slips on it (drive_slip). Kept while it sleeps. */
  int on_ground;
  /* A ghost (morsim__body_desc.ghost): kinematic for good, `dynamics` 0
   * (so that no drive, force or lift reaches it), ODE's auto-disable off,
   * at rest and asleep after each step; `ghost_at` is the pose of its last
   * state when `ghost_posed` (nothing else moved it since). */
  int ghost, ghost_posed;
  morsim__xform ghost_at;
  morsim__xform start;
  void *owner_obj; /* the world's object, for queries */
  morsim__body *next;
};

/* Static geometry (and the ground): the data of geoms without a body. */
struct morsim__static {
  morsim__physics *scene;
  dGeomID geom;
  double friction;
  void *owner;
  dTriMeshDataID mesh; /* a mesh's triangles, which ODE does not copy */
  double *mesh_vertices;
  dTriIndex *mesh_indices;
  morsim__static *prev, *next;
};

struct morsim__physics {
  dWorldID world;
  dSpaceID space;
  dGeomID ground;
  morsim__static ground_rec;
  morsim__static *statics;
  unsigned long moves, static_changes;
  dJointGroupID contacts;
  double gravity;
  int suspended;
  unsigned long rand_seed; /* this scene's own stream of ODE's solver RNG */
  morsim__body *bodies;
  morsim__kin_scene *kin; /* kinematic bodies (kinematic.h), NULL until the first */
  morsim__physics_tuning tuning; /* morsim__physics_tune */
  dThreadingImplementationID threading; /* with `pool`, when tuning.threads > 0 */
  dThreadingThreadPoolID pool;
};

static double clamp(double v, double limit) {
  if (!isfinite(v)) return 0.0;
  return v > limit ? limit : (v < -limit ? -limit : v);
}

/* QuickStep's iterations, chosen by bench/bench_physics with the driving
 * tests passing (bench/RESULTS.md, "Physics per body"): 30 before; 5 and
 * 8 fail tests (braking, reset, velocity, the contact waypoint); with two
 * friction corners per driven robot (near_cb) 8 still fails and 9 fails
 * test_physics' reset by 0.18 mm. */
#define DEFAULT_ITERATIONS 10

/* A handful of bodies: testing every pair is cheapest. More: sweep and
 * prune, 1.2-1.4x cheaper per moving body than the hash space from 100 to
 * 3,000 ground robots and 3x at 10,000 (the hash space's cost per body
 * doubles from 1,000 to 10,000; bench/bench_physics). */
static morsim__space_kind default_space(int expected_bodies) {
  return expected_bodies <= 16 ? MORSIM__SPACE_SIMPLE : MORSIM__SPACE_SAP;
}

static dSpaceID create_space(const morsim__physics_tuning *t) {
  switch (t->space) {
  case MORSIM__SPACE_SIMPLE:
    return dSimpleSpaceCreate(0);
  case MORSIM__SPACE_SAP:
    return dSweepAndPruneSpaceCreate(0, dSAP_AXES_XYZ);
  case MORSIM__SPACE_QUADTREE: {
    /* Depth: leaves of about 4 m (a few robots each). */
    double big = t->extent[0] > t->extent[1] ? t->extent[0] : t->extent[1];
    int depth = 1;
    while (depth < 10 && big / (double)(1 << (depth - 1)) > 4.0) depth++;
    dVector3 c = {0, 0, 0, 0}, e = {t->extent[0], t->extent[1], MORSIM__WORLD_LIMIT, 0};
    return dQuadTreeSpaceCreate(0, c, e, depth);
  }
  default:
    return dHashSpaceCreate(0);
  }
}

/* A body call on a kinematic body goes to kinematic.c. */
#define KIND(b) morsim__body_is_kinematic(b)
#define KIN(b, call) \
  do {                 \
    if (KIND(b)) {     \
      call;            \
      return;          \
    }                  \
  } while (0)

static pthread_once_t ode_once = PTHREAD_ONCE_INIT;
static void ode_init(void) { dInitODE2(0); }

static void stop_threads(morsim__physics *p) {
  if (p->pool) {
    dThreadingImplementationShutdownProcessing(p->threading);
    dThreadingFreeThreadPool(p->pool);
  }
  if (p->threading) dThreadingFreeImplementation(p->threading);
  p->pool = NULL;
  p->threading = NULL;
}

morsim__physics *morsim__physics_new(double gravity, unsigned long seed, int expected_bodies) {
  pthread_once(&ode_once, ode_init);
  /* Collision needs per-thread data; harmless if already allocated. */
  dAllocateODEDataForThread(dAllocateMaskAll);
  morsim__physics *p = calloc(1, sizeof *p);
  if (!p) return NULL;
  p->gravity = gravity;
  p->rand_seed = seed;
  p->world = dWorldCreate();
  p->tuning.space = default_space(expected_bodies);
  p->tuning.iterations = DEFAULT_ITERATIONS;
  p->space = create_space(&p->tuning);
  p->contacts = dJointGroupCreate(0);
  dWorldSetGravity(p->world, 0, 0, -gravity);
  dWorldSetERP(p->world, 0.8);
  dWorldSetCFM(p->world, 1e-6);
  dWorldSetContactSurfaceLayer(p->world, 0.0005);
  dWorldSetQuickStepNumIterations(p->world, p->tuning.iterations);
  dWorldSetAutoDisableFlag(p->world, 1);
  dWorldSetAutoDisableLinearThreshold(p->world, 0.002);
  dWorldSetAutoDisableAngularThreshold(p->world, 0.002);
  dWorldSetAutoDisableSteps(p->world, 30);
  /* The plane z = 0, without edges (MORSE's `empty` was a 40 x 40 m box a
   * robot could drive off). ODE collides it with every geom, no broad
   * phase needed, and a box against a plane is its cheapest test. */
  p->ground = dCreatePlane(p->space, 0, 0, 1, 0);
  p->ground_rec.scene = p;
  p->ground_rec.geom = p->ground;
  p->ground_rec.friction = GROUND_FRICTION;
  dGeomSetData(p->ground, &p->ground_rec);
  dGeomSetCategoryBits(p->ground, MORSIM__GEOM_STATIC);
  dGeomSetCollideBits(p->ground, MORSIM__GEOM_BODY);
  return p;
}

void morsim__physics_free(morsim__physics *p) {
  if (!p) return;
  morsim__kin_free(p->kin);
  morsim__body *b = p->bodies;
  while (b) {
    morsim__body *next = b->next;
    free(b);
    b = next;
  }
  morsim__static *s = p->statics;
  while (s) {
    morsim__static *next = s->next;
    morsim__static_remove(s);
    s = next;
  }
  dJointGroupDestroy(p->contacts);
  dSpaceDestroy(p->space); /* destroys its geoms */
  dWorldDestroy(p->world);
  stop_threads(p);
  free(p);
}

static void set_ode_pose(dBodyID body, const morsim__xform *t) {
  dMatrix3 R;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) R[i * 4 + j] = t->R[i * 3 + j];
  R[3] = R[7] = R[11] = 0;
  dBodySetPosition(body, t->p[0], t->p[1], t->p[2]);
  dBodySetRotation(body, R);
}

morsim__body *morsim__physics_add_body(morsim__physics *p, const morsim__body_desc *d,
                                       const morsim__xform *pose) {
  if (d->kinematic) return morsim__kin_add(p, &p->kin, d, pose);
  morsim__body *b = calloc(1, sizeof *b);
  if (!b) return NULL;
  b->owner = p;
  b->body = dBodyCreate(p->world);
  switch (d->shape) {
  case MORSIM__SHAPE_SPHERE:
    b->geom = dCreateSphere(p->space, d->size[0]);
    break;
  case MORSIM__SHAPE_CYLINDER:
    b->geom = dCreateCylinder(p->space, d->size[0], d->size[1]);
    break;
  default: /* a body is never a plane: callers check; a box otherwise */
    b->geom = dCreateBox(p->space, d->size[0], d->size[1], d->size[2]);
  }
  dGeomSetBody(b->geom, b->body);
  dGeomSetOffsetPosition(b->geom, d->box_offset[0], d->box_offset[1], d->box_offset[2]);
  dGeomSetData(b->geom, b);
  dGeomSetCategoryBits(b->geom, MORSIM__GEOM_BODY);
  b->friction = d->friction;
  b->lin_damping = d->lin_damping;
  b->ang_damping = d->ang_damping;
  b->lift_only = d->lift_only != 0;
  b->no_gravity = d->no_gravity && !b->lift_only;
  b->ground_robot = d->ground_robot;
  b->dynamics = 1;
  b->start = *pose;
  morsim__body_set_mass(b, d->mass);
  if (b->no_gravity) dBodySetGravityMode(b->body, 0);
  /* Exact rotation integration: fast spins cannot break orthogonality. */
  dBodySetFiniteRotationMode(b->body, 1);
  set_ode_pose(b->body, pose);
  if (d->ghost) {
    b->ghost = 1;
    b->dynamics = 0;
    dBodySetKinematic(b->body); /* after its mass: dBodySetMass makes it dynamic again */
    dBodySetAutoDisableFlag(b->body, 0); /* it sleeps when its state says it is at rest */
    dBodyDisable(b->body);
  }
  b->next = p->bodies;
  p->bodies = b;
  p->moves++;
  return b;
}

void morsim__body_set_mass(morsim__body *b, double mass) {
  KIN(b, morsim__kin_set_mass(b, mass));
  if (!(mass > 0) || !isfinite(mass)) return;
  dMass m;
  /* The shape's inertia about the body origin; the shape offset only
   * shifts where contacts happen, the centre of mass stays at the origin. */
  switch (dGeomGetClass(b->geom)) {
  case dSphereClass:
    dMassSetSphereTotal(&m, mass, dGeomSphereGetRadius(b->geom));
    break;
  case dCylinderClass: {
    dReal r, l;
    dGeomCylinderGetParams(b->geom, &r, &l);
    dMassSetCylinderTotal(&m, mass, 3, r, l); /* 3: the axis is local z */
    break;
  }
  default: {
    dVector3 len;
    dGeomBoxGetLengths(b->geom, len);
    dMassSetBoxTotal(&m, mass, len[0], len[1], len[2]);
  }
  }
  dBodySetMass(b->body, &m);
  if (b->ghost) dBodySetKinematic(b->body); /* keeps the mass for _mass and _inertia */
}

double morsim__body_mass(const morsim__body *b) {
  if (KIND(b)) return morsim__kin_mass(b);
  dMass m;
  dBodyGetMass(b->body, &m);
  return m.mass;
}

void morsim__body_set_friction(morsim__body *b, double friction) {
  if (KIND(b)) return;
  if (friction >= 0 && isfinite(friction)) b->friction = friction;
}

void morsim__body_set_flags(morsim__body *b, int no_gravity, int ground_robot) {
  if (KIND(b)) return;
  b->no_gravity = no_gravity && !b->lift_only;
  b->ground_robot = ground_robot != 0;
  if (b->ghost) return; /* kinematic: gravity does not reach it */
  dBodySetGravityMode(b->body, !b->no_gravity);
  dBodyEnable(b->body);
}

/* Contact friction directions chosen so that the driven body's surface
 * velocity at the contact equals its commanded one (ODE's motion1/2: the
 * velocity of body1 relative to body2 along fdir1/fdir2). */
static void to_world(const dReal *R, const double local[3], double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = R[i * 4] * local[0] + R[i * 4 + 1] * local[1] + R[i * 4 + 2] * local[2];
}

static void set_drive(dContact *c, const morsim__body *b, double sign) {
  const dReal *n = c->geom.normal, *pos = c->geom.pos, *o = dBodyGetPosition(b->body);
  double r[3] = {pos[0] - o[0], pos[1] - o[1], pos[2] - o[2]};
  const dReal *R = dBodyGetRotation(b->body);
  double v[3], w[3];
  to_world(R, b->drive_lin, v);
  to_world(R, b->drive_ang, w);
  double vd[3] = {v[0] + w[1] * r[2] - w[2] * r[1], v[1] + w[2] * r[0] - w[0] * r[2],
                  v[2] + w[0] * r[1] - w[1] * r[0]};
  double t1[3] = {1 - n[0] * n[0], -n[0] * n[1], -n[0] * n[2]};
  double len = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
  if (len < 1e-6) {
    t1[0] = -n[1] * n[0];
    t1[1] = 1 - n[1] * n[1];
    t1[2] = -n[1] * n[2];
    len = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
  }
  for (int k = 0; k < 3; k++) t1[k] /= len;
  double t2[3] = {n[1] * t1[2] - n[2] * t1[1], n[2] * t1[0] - n[0] * t1[2],
                  n[0] * t1[1] - n[1] * t1[0]};
  c->surface.mode |= dContactFDir1 | dContactMotion1 | dContactMotion2;
  c->fdir1[0] = t1[0];
  c->fdir1[1] = t1[1];
  c->fdir1[2] = t1[2];
  c->surface.motion1 = sign * (vd[0] * t1[0] + vd[1] * t1[1] + vd[2] * t1[2]);
  c->surface.motion2 = sign * (vd[0] * t2[0] + vd[1] * t2[1] + vd[2] * t2[2]);
}

/* A face flat on static geometry: 4 contacts with one normal at the
 * corners of a parallelogram (ODE's box on a plane gives the deepest
 * corner, its two neighbours, then the corner opposite the first). The
 * index of contact 0's diagonal partner, or 0 when the contacts are not
 * such a patch. */
static int flat_patch(const dContact *c, int n) {
  if (n != 4) return 0;
  for (int i = 1; i < 4; i++)
    for (int k = 0; k < 3; k++)
      if (fabs(c[i].geom.normal[k] - c[0].geom.normal[k]) > 1e-9) return 0;
  int far = 1;
  double best = -1.0;
  for (int i = 1; i < 4; i++) {
    double d = 0.0;
    for (int k = 0; k < 3; k++) d += (c[i].geom.pos[k] - c[0].geom.pos[k]) * (c[i].geom.pos[k] - c[0].geom.pos[k]);
    if (d > best) {
      best = d;
      far = i;
    }
  }
  int a = far == 1 ? 2 : 1, b = far == 3 ? 2 : 3;
  for (int k = 0; k < 3; k++)
    if (fabs(c[0].geom.pos[k] + c[far].geom.pos[k] - c[a].geom.pos[k] - c[b].geom.pos[k]) > 1e-6) return 0;
  return far;
}

/* Drops the contacts ODE's narrow phase made degenerate: a sphere whose
 * centre is exactly a cylinder's gives a normal of NaN, and one such
 * contact made ODE 0.16 abort in its next step (fuzz_scene: "assertion
 * !bSafeNormalize4Fault failed in dxNormalize4()"). Returns how many are
 * left, packed at the front. */
static int usable_contacts(dContact *c, int n) {
  int k = 0;
  for (int i = 0; i < n; i++) {
    const dContactGeom *g = &c[i].geom;
    double len2 = g->normal[0] * g->normal[0] + g->normal[1] * g->normal[1] + g->normal[2] * g->normal[2];
    int finite = isfinite(g->pos[0]) && isfinite(g->pos[1]) && isfinite(g->pos[2]) && isfinite(g->depth);
    if (!finite || !(len2 > 0.5 && len2 < 2.0)) continue; /* a NaN fails both */
    if (k != i) c[k] = c[i];
    k++;
  }
  return k;
}

static void add_contacts(morsim__physics *p, dGeomID g1, dGeomID g2, morsim__body *m1, morsim__body *m2,
                         double mu);

static void near_cb(void *data, dGeomID g1, dGeomID g2) {
  morsim__physics *p = data;
  dBodyID b1 = dGeomGetBody(g1), b2 = dGeomGetBody(g2);
  /* A body against static geometry: the body first, whichever order the
   * space gives (the hash space gives it so, sweep and prune the other
   * way). ODE's contact joint puts a lone body first anyway (reversing
   * the joint), so set_drive's sign below holds for two bodies only. */
  if (!b1 && b2) {
    dGeomID g = g1;
    g1 = g2;
    g2 = g;
    b1 = b2;
    b2 = NULL;
  }
  if (b1 && b2 && dAreConnectedExcluding(b1, b2, dJointTypeContact)) return;
  /* Nothing awake on either side (a resting robot on the ground): no
   * contact can change anything, so skip the narrow phase. */
  if (!(b1 && dBodyIsEnabled(b1)) && !(b2 && dBodyIsEnabled(b2))) return;
  /* A geom's data is its body, or its static record when it has none. */
  morsim__body *m1 = b1 ? dGeomGetData(g1) : NULL, *m2 = b2 ? dGeomGetData(g2) : NULL;
  /* A ghost (kinematic: nothing moves it) against static geometry or
   * another ghost: no contact could do anything. */
  if (!(m1 && !m1->ghost) && !(m2 && !m2->ghost)) return;
  morsim__static *s1 = b1 ? NULL : dGeomGetData(g1), *s2 = b2 ? NULL : dGeomGetData(g2);
  /* Bullet's friction combine rule, the product of the two materials;
   * but a ground robot's wheels grip the ground with the robot's own
   * friction (held when undriven: it brakes within a fraction of a second
   * instead of sliding on its box). */
  double mu;
  if (g1 == p->ground && m2 && m2->ground_robot) mu = m2->friction;
  else if (g2 == p->ground && m1 && m1->ground_robot) mu = m1->friction;
  else
    mu = (m1 ? m1->friction : s1 ? s1->friction : GROUND_FRICTION) *
         (m2 ? m2->friction : s2 ? s2->friction : GROUND_FRICTION);
  add_contacts(p, g1, g2, m1, m2, mu);
}

/* The contact joints between g1 and g2 (b1 = m1's body, or a geom of
 * static geometry or a kinematic robot: g2 with m2 NULL), mu the pair's
 * friction. */
static void add_contacts(morsim__physics *p, dGeomID g1, dGeomID g2, morsim__body *m1, morsim__body *m2,
                         double mu) {
  dBodyID b1 = m1 ? m1->body : NULL, b2 = m2 ? m2->body : NULL;
  dContact c[MAX_CONTACTS];
  int n = usable_contacts(c, dCollide(g1, g2, MAX_CONTACTS, &c[0].geom, sizeof(dContact)));
  /* Exactly one driven side: its contacts move with the commanded speed. */
  morsim__body *drv = NULL;
  double sign = 1.0;
  int d1 = m1 && m1->drive_steps > 0, d2 = m2 && m2->drive_steps > 0;
  if (d1 && !d2) drv = m1;
  if (d2 && !d1) {
    drv = m2;
    sign = -1.0;
  }
  if (n > 0 && m1 && !b2) m1->on_ground = 1;
  if (n > 0 && m2 && !b1) m2->on_ground = 1;
  /* A driven body's face flat on static geometry (a robot driving on the
   * ground): only two diagonal corners carry friction, at twice the
   * coefficient. With the friction pyramid a contact's bound is mu times
   * its own normal force, and the two diagonals of a parallelogram carry
   * the same share of any load that varies linearly over it (pitching,
   * rolling), so the total bound is the same, and two points fix the
   * drive's planar motion: 8 constraint rows instead of 12, most of the
   * solver's cost per moving robot (bench/RESULTS.md, "Physics per body").
   * Not when undriven: braking saturates friction, which two corners
   * reach more slowly in QuickStep's 10 iterations (an ATRV from 1 m/s at
   * 120 Hz slid 0.102 m instead of 0.097, over test_physics' 0.1). */
  int diag = !p->tuning.full_contacts && drv && b1 && !b2 ? flat_patch(c, n) : 0;
  for (int i = 0; i < n; i++) {
    /* Approx1: mu is a coefficient scaling the normal force. */
    c[i].surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c[i].surface.mu = !diag ? mu : (i == 0 || i == diag) ? 2.0 * mu : 0.0;
    c[i].surface.soft_erp = 0.8;
    c[i].surface.soft_cfm = 1e-5;
    if (drv && c[i].surface.mu > 0) set_drive(&c[i], drv, sign);
    dJointID j = dJointCreateContact(p->world, p->contacts, &c[i]);
    dJointAttach(j, b1, b2);
  }
}

/* Dynamic bodies against kinematic robots (kinematic.h): ODE's space does
 * not hold kinematic robots, so each awake dynamic body (not a ghost) is
 * tested here against those near it, through the query geoms and their
 * grid (posed once a step, lazy ghosts caught up: paid only by a scene
 * with both awake). A kinematic robot is a wall to it, as static geometry
 * is: the contacts do not move the robot, whose own step already stopped
 * it at the body (static_contacts in kinematic.c). */
static void kin_pair_cb(void *data, dGeomID g, dGeomID kin_geom) {
  morsim__body *m = dGeomGetData(g);
  add_contacts(data, g, kin_geom, m, NULL, m->friction * GROUND_FRICTION);
}

static void kin_contacts(morsim__physics *p) {
  if (!p->kin || morsim__kin_count(p->kin) == 0) return;
  dSpaceID kin_space = NULL;
  for (morsim__body *b = p->bodies; b; b = b->next) {
    if (b->ghost || !b->dynamics || !dBodyIsEnabled(b->body)) continue;
    if (!kin_space && !(kin_space = morsim__kin_query_space(p->kin))) return; /* out of memory */
    dReal box[6];
    dGeomGetAABB(b->geom, box);
    double c[3] = {(box[0] + box[1]) / 2, (box[2] + box[3]) / 2, (box[4] + box[5]) / 2};
    double r = hypot(box[1] - box[0], box[3] - box[2]) / 2;
    if (morsim__kin_query_near(p->kin, c, r, p, kin_pair_cb, b->geom) == 0) continue;
    /* No grid (out of memory): every kinematic robot, in its order. */
    for (int i = 0, n = dSpaceGetNumGeoms(kin_space); i < n; i++) kin_pair_cb(p, b->geom, dSpaceGetGeom(kin_space, i));
  }
}

static int finite3(const dReal *v) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

/* The solver stays stable and contacts stay soft-but-firm up to this step;
 * slower tick rates substep. */
#define MAX_SUBSTEP (1.0 / 60.0)

static void substep(morsim__physics *p, double dt) {
  for (morsim__body *b = p->bodies; b; b = b->next) {
    if (!b->dynamics || !dBodyIsEnabled(b->body)) continue;
    const dReal *v = dBodyGetLinearVel(b->body), *w = dBodyGetAngularVel(b->body);
    double kl = pow(1.0 - b->lin_damping, dt), ka = pow(1.0 - b->ang_damping, dt);
    dBodySetLinearVel(b->body, v[0] * kl, v[1] * kl, v[2] * kl);
    dBodySetAngularVel(b->body, w[0] * ka, w[1] * ka, w[2] * ka);
    if (b->lift && !b->no_gravity) {
      dMass m;
      dBodyGetMass(b->body, &m);
      dBodyAddForce(b->body, 0, 0, m.mass * p->gravity);
    }
    for (int k = 0; k < MORSIM__BODY_FORCE_SOURCES; k++)
      if (b->held[k].steps > 0) {
        dBodyAddForce(b->body, b->held[k].f[0], b->held[k].f[1], b->held[k].f[2]);
        dBodyAddTorque(b->body, b->held[k].t[0], b->held[k].t[1], b->held[k].t[2]);
      }
  }
  dSpaceCollide(p->space, p, near_cb);
  kin_contacts(p);
  if (p->tuning.iterations > 0) dWorldQuickStep(p->world, dt);
  else dWorldStep(p->world, dt);
  dJointGroupEmpty(p->contacts);
}

int morsim__physics_step(morsim__physics *p, double dt) {
  if (p->suspended) return 0;
  morsim__kin_step(p->kin, dt);
  /* Bodies asleep before the step do not move in it: queries keep their
   * copy of the scene. */
  for (morsim__body *b = p->bodies; b; b = b->next)
    if (dBodyIsEnabled(b->body)) {
      p->moves++;
      break;
    }
  for (morsim__body *b = p->bodies; b; b = b->next)
    if (dBodyIsEnabled(b->body)) b->on_ground = 0; /* near_cb sets it again */
  int n = (int)ceil(dt / MAX_SUBSTEP - 1e-9);
  if (n < 1) n = 1;
  /* QuickStep shuffles constraints with ODE's process-wide RNG: give each
   * scene its own sequence so that identical runs give identical bits. */
  dRandSetSeed(p->rand_seed);
  for (int i = 0; i < n; i++) substep(p, dt / n);
  p->rand_seed = dRandGetSeed();
  int trouble = 0;
  for (morsim__body *b = p->bodies; b; b = b->next) {
    if (b->drive_steps > 0) b->drive_steps--;
    if (b->lift > 0) b->lift--;
    for (int k = 0; k < MORSIM__BODY_FORCE_SOURCES; k++)
      if (b->held[k].steps > 0) b->held[k].steps--;
    /* A ghost sleeps again (its state or a contact of an awake body woke
     * it): it costs nothing, and only its next state moves it. */
    if (b->ghost && dBodyIsEnabled(b->body)) {
      dBodySetLinearVel(b->body, 0, 0, 0);
      dBodySetAngularVel(b->body, 0, 0, 0);
      dBodyDisable(b->body);
    }
    const dReal *pos = dBodyGetPosition(b->body);
    if (!finite3(pos) || !finite3(dBodyGetLinearVel(b->body)) ||
        !finite3(dBodyGetAngularVel(b->body))) {
      morsim__body_reset(b);
      trouble++;
    } else if (fabs(pos[0]) > MORSIM__WORLD_LIMIT || fabs(pos[1]) > MORSIM__WORLD_LIMIT ||
               fabs(pos[2]) > MORSIM__WORLD_LIMIT) {
      /* Left the world (fell off the ground for minutes, or was flung):
       * parked where it is, at rest and kinematic. */
      dBodySetPosition(b->body, clamp(pos[0], MORSIM__WORLD_LIMIT), clamp(pos[1], MORSIM__WORLD_LIMIT),
                       clamp(pos[2], MORSIM__WORLD_LIMIT));
      morsim__body_set_dynamics(b, 0);
      trouble++;
    }
  }
  return trouble;
}

void morsim__physics_set_suspended(morsim__physics *p, int suspended) {
  p->suspended = suspended != 0;
}

int morsim__physics_suspended(const morsim__physics *p) { return p->suspended; }

void morsim__body_get_xform(const morsim__body *b, morsim__xform *out) {
  KIN(b, morsim__kin_get_xform(b, out));
  const dReal *pos = dBodyGetPosition(b->body);
  const dReal *R = dBodyGetRotation(b->body);
  for (int i = 0; i < 3; i++) {
    out->p[i] = pos[i];
    for (int j = 0; j < 3; j++) out->R[i * 3 + j] = R[i * 4 + j];
  }
}

int morsim__body_set_xform(morsim__body *b, const morsim__xform *pose) {
  if (KIND(b)) return morsim__kin_set_xform(b, pose);
  if (!morsim__physics_in_world(pose->p)) return -1;
  set_ode_pose(b->body, pose);
  dBodyEnable(b->body);
  b->ghost_posed = 0;
  b->owner->moves++;
  return 0;
}

int morsim__body_set_ghost_state(morsim__body *b, const morsim__xform *pose, const double lin[3],
                                 const double ang[3]) {
  if (KIND(b)) return morsim__kin_set_xform(b, pose);
  if (!b->ghost) {
    if (morsim__body_set_xform(b, pose) < 0) return -1;
    morsim__body_set_velocity(b, lin, ang);
    return 0;
  }
  if (!morsim__physics_in_world(pose->p)) return -1;
  /* Where it already is (a keyframe of a parked robot): it stays asleep,
   * and queries keep their copy of the scene. */
  if (b->ghost_posed && memcmp(&b->ghost_at, pose, sizeof *pose) == 0) return 0;
  /* Posed at rest, not moved on by the state's velocity (physics.h). */
  set_ode_pose(b->body, pose);
  dBodySetLinearVel(b->body, 0, 0, 0);
  dBodySetAngularVel(b->body, 0, 0, 0);
  b->ghost_at = *pose;
  b->ghost_posed = 1;
  /* Awake for the next step at least: a body it was posed into feels it. */
  dBodyEnable(b->body);
  b->owner->moves++;
  return 0;
}

int morsim__physics_in_world(const double p[3]) {
  for (int i = 0; i < 3; i++)
    if (!isfinite(p[i]) || fabs(p[i]) > MORSIM__WORLD_LIMIT) return 0;
  return 1;
}

int morsim__body_awake(const morsim__body *b) {
  if (KIND(b)) return morsim__kin_awake(b);
  return dBodyIsEnabled(b->body) != 0;
}

void morsim__body_get_velocity(const morsim__body *b, double lin[3], double ang[3]) {
  KIN(b, morsim__kin_get_velocity(b, lin, ang));
  const dReal *v = dBodyGetLinearVel(b->body), *w = dBodyGetAngularVel(b->body);
  for (int i = 0; i < 3; i++) {
    if (lin) lin[i] = v[i];
    if (ang) ang[i] = w[i];
  }
}


void morsim__body_set_velocity(morsim__body *b, const double lin[3], const double ang[3]) {
  KIN(b, morsim__kin_set_velocity(b, lin, ang));
  if (!b->dynamics || b->owner->suspended) return;
  if (lin) dBodySetLinearVel(b->body, clamp(lin[0], MAX_SPEED), clamp(lin[1], MAX_SPEED), clamp(lin[2], MAX_SPEED));
  if (ang) dBodySetAngularVel(b->body, clamp(ang[0], MAX_SPIN), clamp(ang[1], MAX_SPIN), clamp(ang[2], MAX_SPIN));
  dBodyEnable(b->body);
}

static void to_body(const dReal *R, const dReal *world, double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = R[i] * world[0] + R[4 + i] * world[1] + R[8 + i] * world[2];
}

/* What a drive keeps of its command on the ground, by the body's friction
 * (the builder's set_friction). MORSE set the commanded velocity on a body
 * that slid on the ground, whose friction braked it within each step: its
 * tests drive an ATRV at 1 m/s for 2 s to 2.0 m with friction 0 and with
 * the default material's 0.5, and to 1.4 m with friction 5 (reference
 * 4.4). Here a body that touches static geometry keeps all of its
 * horizontal command (and its turn rate about the vertical) up to
 * DRIVE_GRIP, and 1 / (1 + (f - DRIVE_GRIP) / DRIVE_SLIP) of it above:
 * 0.7 at friction 5, 0.5 at 11, a tenth at 95. In the air, all of it. */
#define DRIVE_GRIP 0.5
#define DRIVE_SLIP 10.5
static double drive_slip(const morsim__body *b) {
  if (!b->on_ground || !(b->friction > DRIVE_GRIP)) return 1.0;
  return 1.0 / (1.0 + (b->friction - DRIVE_GRIP) / DRIVE_SLIP);
}

void morsim__body_drive(morsim__body *b, const double lin[3], const double ang[3], int steps) {
  KIN(b, morsim__kin_drive(b, lin, ang, steps));
  if (!b->dynamics || b->owner->suspended) return;
  double k = drive_slip(b);
  double l[3] = {lin[0] * k, lin[1] * k, lin[2]}, a[3] = {ang[0], ang[1], ang[2] * k};
  morsim__body_set_velocity(b, l, a);
  const dReal *R = dBodyGetRotation(b->body);
  to_body(R, dBodyGetLinearVel(b->body), b->drive_lin);
  to_body(R, dBodyGetAngularVel(b->body), b->drive_ang);
  b->drive_steps = steps > 1 ? steps : 1;
}

void morsim__body_hold(morsim__body *b, int keep_vertical) {
  KIN(b, morsim__kin_hold(b));
  b->drive_steps = 0;
  if (!b->dynamics || b->owner->suspended || !dBodyIsEnabled(b->body)) return;
  const dReal *v = dBodyGetLinearVel(b->body);
  /* Unlike drive, this does not wake the body: a robot told to stand still
   * falls asleep and costs nothing until something touches it. */
  dBodySetLinearVel(b->body, 0, 0, keep_vertical ? v[2] : 0);
  dBodySetAngularVel(b->body, 0, 0, 0);
}

void morsim__body_add_force(morsim__body *b, const double f[3], const double t[3]) {
  if (KIND(b)) return;
  if (!b->dynamics || b->owner->suspended) return;
  if (f) dBodyAddForce(b->body, clamp(f[0], 1e7), clamp(f[1], 1e7), clamp(f[2], 1e7));
  if (t) dBodyAddTorque(b->body, clamp(t[0], 1e7), clamp(t[1], 1e7), clamp(t[2], 1e7));
  dBodyEnable(b->body);
}

static void release_forces(morsim__body *b) {
  for (int k = 0; k < MORSIM__BODY_FORCE_SOURCES; k++) b->held[k].steps = 0;
  b->lift = 0;
}

int morsim__body_hold_force(morsim__body *b, const void *source, const double f[3],
                            const double t[3], int steps) {
  if (KIND(b)) return 0; /* nothing pushes a kinematic body */
  if (!b->dynamics || b->owner->suspended) return 0;
  int slot = -1, unused = -1;
  for (int k = 0; k < MORSIM__BODY_FORCE_SOURCES && slot < 0; k++) {
    if (b->held[k].steps > 0 && b->held[k].source == source) slot = k;
    else if (b->held[k].steps <= 0 && unused < 0) unused = k;
  }
  if (slot < 0) slot = unused;
  if (slot < 0) return -1;
  int any = 0;
  for (int i = 0; i < 3; i++) {
    b->held[slot].f[i] = f ? clamp(f[i], 1e7) : 0.0;
    b->held[slot].t[i] = t ? clamp(t[i], 1e7) : 0.0;
    any |= b->held[slot].f[i] != 0 || b->held[slot].t[i] != 0;
  }
  b->held[slot].source = source;
  b->held[slot].steps = any ? (steps > 1 ? steps : 1) : 0;
  if (any) dBodyEnable(b->body);
  return 0;
}

void morsim__body_cancel_gravity(morsim__body *b) {
  if (KIND(b)) return;
  if (!b->dynamics || b->owner->suspended) return;
  if (b->lift < 1) b->lift = 1;
}

void morsim__body_lift(morsim__body *b, int steps) {
  if (KIND(b)) return;
  if (!b->dynamics || b->owner->suspended) return;
  if (steps < 1) steps = 1;
  if (b->lift < steps) b->lift = steps;
  /* awake, so that it falls once nothing lifts it any more */
  dBodyEnable(b->body);
}

void morsim__body_inertia(const morsim__body *b, double I[9]) {
  KIN(b, morsim__kin_inertia(b, I));
  dMass m;
  dBodyGetMass(b->body, &m);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) I[i * 3 + j] = m.I[i * 4 + j];
}

void morsim__body_reset(morsim__body *b) {
  KIN(b, morsim__kin_reset(b));
  b->drive_steps = 0;
  b->ghost_posed = 0; /* at its start, until its owner's next state */
  release_forces(b);
  b->owner->moves++;
  set_ode_pose(b->body, &b->start);
  dBodySetLinearVel(b->body, 0, 0, 0);
  dBodySetAngularVel(b->body, 0, 0, 0);
  dBodySetForce(b->body, 0, 0, 0);
  dBodySetTorque(b->body, 0, 0, 0);
  dBodyEnable(b->body);
}

void morsim__body_set_dynamics(morsim__body *b, int enabled) {
  KIN(b, morsim__kin_set_dynamics(b, enabled));
  if (b->ghost) {
    /* Its owner's dynamics are its owner's (set_object_dynamics goes
     * there; reset_objects runs everywhere): a ghost stays kinematic. */
    return;
  }
  b->dynamics = enabled != 0;
  b->drive_steps = 0;
  release_forces(b);
  if (b->dynamics) {
    dBodySetDynamic(b->body);
    dBodyEnable(b->body);
  } else {
    dBodySetLinearVel(b->body, 0, 0, 0);
    dBodySetAngularVel(b->body, 0, 0, 0);
    dBodySetKinematic(b->body);
  }
}

void morsim__body_set_owner(morsim__body *b, void *owner) {
  KIN(b, morsim__kin_set_owner(b, owner));
  b->owner_obj = owner;
}
void *morsim__body_owner(const morsim__body *b) {
  return KIND(b) ? morsim__kin_owner(b) : b->owner_obj;
}

static int positive(double v) { return isfinite(v) && v > 0; }

static void set_geom_pose(dGeomID g, const morsim__xform *t) {
  dMatrix3 R;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) R[i * 4 + j] = t->R[i * 3 + j];
  R[3] = R[7] = R[11] = 0;
  dGeomSetPosition(g, t->p[0], t->p[1], t->p[2]);
  dGeomSetRotation(g, R);
}

/* ODE's planes are not placeable: a*x + b*y + c*z = d from the pose. */
static void set_plane_pose(dGeomID g, const morsim__xform *t) {
  double n[3] = {t->R[2], t->R[5], t->R[8]};
  dGeomPlaneSetParams(g, n[0], n[1], n[2], n[0] * t->p[0] + n[1] * t->p[1] + n[2] * t->p[2]);
}

static void free_mesh(morsim__static *s) {
  if (s->mesh) dGeomTriMeshDataDestroy(s->mesh);
  free(s->mesh_vertices);
  free(s->mesh_indices);
}

/* A mesh geom on copies of the description's triangles; NULL when they
 * are bad (an index out of range, a coordinate not finite or beyond the
 * world) or out of memory. */
static dGeomID create_mesh(morsim__physics *p, const morsim__static_desc *d, morsim__static *s) {
  if (!d->vertices || !d->triangles || d->n_vertices < 3 || d->n_triangles < 1 ||
      d->n_vertices > (1 << 24) || d->n_triangles > (1 << 24))
    return NULL;
  for (int i = 0; i < 3 * d->n_vertices; i++)
    if (!isfinite(d->vertices[i]) || fabs(d->vertices[i]) > MORSIM__WORLD_LIMIT) return NULL;
  for (int i = 0; i < 3 * d->n_triangles; i++)
    if (d->triangles[i] >= (unsigned)d->n_vertices) return NULL;
  s->mesh_vertices = malloc(3 * (size_t)d->n_vertices * sizeof *s->mesh_vertices);
  s->mesh_indices = malloc(3 * (size_t)d->n_triangles * sizeof *s->mesh_indices);
  s->mesh = dGeomTriMeshDataCreate();
  if (!s->mesh_vertices || !s->mesh_indices || !s->mesh) {
    free_mesh(s);
    return NULL;
  }
  memcpy(s->mesh_vertices, d->vertices, 3 * (size_t)d->n_vertices * sizeof *s->mesh_vertices);
  for (int i = 0; i < 3 * d->n_triangles; i++) s->mesh_indices[i] = d->triangles[i];
  dGeomTriMeshDataBuildDouble(s->mesh, s->mesh_vertices, 3 * sizeof(double), d->n_vertices,
                              s->mesh_indices, 3 * d->n_triangles, 3 * sizeof(dTriIndex));
  dGeomID g = dCreateTriMesh(p->space, s->mesh, NULL, NULL, NULL);
  if (!g) free_mesh(s);
  return g;
}

morsim__static *morsim__physics_add_static(morsim__physics *p, const morsim__static_desc *d,
                                           const morsim__xform *pose) {
  if (!d || !pose || !morsim__physics_in_world(pose->p)) return NULL;
  if (!(d->friction >= 0) || !isfinite(d->friction)) return NULL;
  dGeomID g;
  switch (d->shape) {
  case MORSIM__SHAPE_BOX:
    if (!positive(d->size[0]) || !positive(d->size[1]) || !positive(d->size[2])) return NULL;
    g = dCreateBox(p->space, d->size[0], d->size[1], d->size[2]);
    break;
  case MORSIM__SHAPE_SPHERE:
    if (!positive(d->size[0])) return NULL;
    g = dCreateSphere(p->space, d->size[0]);
    break;
  case MORSIM__SHAPE_CYLINDER:
    if (!positive(d->size[0]) || !positive(d->size[1])) return NULL;
    g = dCreateCylinder(p->space, d->size[0], d->size[1]);
    break;
  case MORSIM__SHAPE_PLANE:
    g = dCreatePlane(p->space, 0, 0, 1, 0);
    break;
  case MORSIM__SHAPE_MESH:
    g = NULL; /* below, once the triangles are checked and copied */
    break;
  default:
    return NULL;
  }
  morsim__static *s = calloc(1, sizeof *s);
  if (!s) {
    if (g) dGeomDestroy(g);
    return NULL;
  }
  if (d->shape == MORSIM__SHAPE_MESH && !(g = create_mesh(p, d, s))) {
    free(s);
    return NULL;
  }
  s->scene = p;
  s->geom = g;
  s->friction = d->friction;
  s->owner = d->owner;
  dGeomSetData(g, s);
  dGeomSetCategoryBits(g, MORSIM__GEOM_STATIC);
  dGeomSetCollideBits(g, MORSIM__GEOM_BODY);
  if (d->shape == MORSIM__SHAPE_PLANE) set_plane_pose(g, pose);
  else set_geom_pose(g, pose);
  s->next = p->statics;
  if (p->statics) p->statics->prev = s;
  p->statics = s;
  p->static_changes++;
  p->moves++;
  return s;
}

void morsim__static_remove(morsim__static *s) {
  if (!s) return;
  morsim__physics *p = s->scene;
  if (s->prev) s->prev->next = s->next;
  else p->statics = s->next;
  if (s->next) s->next->prev = s->prev;
  dGeomDestroy(s->geom);
  free_mesh(s);
  p->static_changes++;
  p->moves++;
  free(s);
}

int morsim__static_set_xform(morsim__static *s, const morsim__xform *pose) {
  if (!morsim__physics_in_world(pose->p)) return -1;
  if (dGeomGetClass(s->geom) == dPlaneClass) set_plane_pose(s->geom, pose);
  else set_geom_pose(s->geom, pose);
  /* Bodies resting against it must notice. */
  for (morsim__body *b = s->scene->bodies; b; b = b->next)
    if (b->dynamics) dBodyEnable(b->body);
  s->scene->static_changes++;
  s->scene->moves++;
  return 0;
}

void morsim__static_get_xform(const morsim__static *s, morsim__xform *out) {
  if (dGeomGetClass(s->geom) == dPlaneClass) {
    /* A plane has no pose of its own: its point nearest the origin, and a
     * frame whose z is the normal. */
    dVector4 q;
    dGeomPlaneGetParams(s->geom, q);
    double n[3] = {q[0], q[1], q[2]};
    double a[3] = {fabs(n[0]) < 0.9 ? 1 : 0, fabs(n[0]) < 0.9 ? 0 : 1, 0};
    double d = a[0] * n[0] + a[1] * n[1];
    double x[3] = {a[0] - d * n[0], a[1] - d * n[1], -d * n[2]};
    double l = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    for (int i = 0; i < 3; i++) x[i] /= l;
    double y[3] = {n[1] * x[2] - n[2] * x[1], n[2] * x[0] - n[0] * x[2], n[0] * x[1] - n[1] * x[0]};
    for (int i = 0; i < 3; i++) {
      out->p[i] = q[3] * n[i];
      out->R[i * 3] = x[i];
      out->R[i * 3 + 1] = y[i];
      out->R[i * 3 + 2] = n[i];
    }
    return;
  }
  const dReal *pos = dGeomGetPosition(s->geom), *R = dGeomGetRotation(s->geom);
  for (int i = 0; i < 3; i++) {
    out->p[i] = pos[i];
    for (int j = 0; j < 3; j++) out->R[i * 3 + j] = R[i * 4 + j];
  }
}

void *morsim__static_owner(const morsim__static *s) { return s->owner; }

void morsim__physics_set_ground_owner(morsim__physics *p, void *owner) { p->ground_rec.owner = owner; }

struct dxSpace *morsim__physics_space(const morsim__physics *p) { return p->space; }
unsigned long morsim__physics_moves(const morsim__physics *p) { return p->moves + morsim__kin_moves(p->kin); }
struct dxSpace *morsim__physics_kin_space(morsim__physics *p) {
  return p->kin ? morsim__kin_query_space(p->kin) : NULL;
}
morsim__kin_scene *morsim__physics_kin(const morsim__physics *p) { return p->kin; }
unsigned long morsim__physics_static_changes(const morsim__physics *p) { return p->static_changes; }

void *morsim__physics_geom_owner(struct dxGeom *g, int *is_body) {
  if (dGeomGetCategoryBits(g) == MORSIM__GEOM_KIN) {
    if (is_body) *is_body = 1;
    return morsim__kin_geom_owner(g);
  }
  int body = dGeomGetBody(g) != NULL;
  if (is_body) *is_body = body;
  if (body) return ((morsim__body *)dGeomGetData(g))->owner_obj;
  morsim__static *s = dGeomGetData(g);
  return s ? s->owner : NULL;
}

void morsim__physics_get_tuning(const morsim__physics *p, morsim__physics_tuning *out) {
  *out = p->tuning;
}

int morsim__physics_tune(morsim__physics *p, const morsim__physics_tuning *t) {
  if (t->iterations < 0 || t->iterations > 10000 || t->threads < 0 || t->threads > 64 ||
      t->full_contacts < 0 || t->full_contacts > 1)
    return -1;
  morsim__physics_tuning want = *t;
  if (want.space == MORSIM__SPACE_AUTO) {
    int n = 0;
    for (morsim__body *b = p->bodies; b; b = b->next) n++;
    want.space = default_space(n);
  }
  if (want.space == MORSIM__SPACE_QUADTREE &&
      !(positive(want.extent[0]) && positive(want.extent[1]) &&
        want.extent[0] <= MORSIM__WORLD_LIMIT && want.extent[1] <= MORSIM__WORLD_LIMIT))
    return -1;
  if (want.space != p->tuning.space || want.space == MORSIM__SPACE_QUADTREE) {
    dSpaceID to = create_space(&want);
    int n = dSpaceGetNumGeoms(p->space);
    dGeomID *gs = n ? malloc((size_t)n * sizeof *gs) : NULL;
    if (!to || (n && !gs)) {
      if (to) dSpaceDestroy(to);
      free(gs);
      return -1;
    }
    /* ODE's quadtree cannot list its geoms: nothing moves out of one. */
    if (p->tuning.space == MORSIM__SPACE_QUADTREE) {
      dSpaceDestroy(to);
      free(gs);
      return -1;
    }
    for (int i = 0; i < n; i++) gs[i] = dSpaceGetGeom(p->space, i);
    for (int i = 0; i < n; i++) {
      dSpaceRemove(p->space, gs[i]);
      dSpaceAdd(to, gs[i]);
    }
    free(gs);
    dSpaceDestroy(p->space);
    p->space = to;
    p->moves++;
    p->static_changes++;
  }
  if (want.threads != p->tuning.threads) {
    dWorldSetStepThreadingImplementation(p->world, NULL, NULL);
    stop_threads(p);
    if (want.threads > 0) {
      p->threading = dThreadingAllocateMultiThreadedImplementation();
      p->pool = p->threading ? dThreadingAllocateThreadPool((unsigned)want.threads, 0,
                                                            dAllocateMaskAll, NULL)
                             : NULL;
      if (!p->pool) {
        stop_threads(p);
        want.threads = 0;
        p->tuning = want;
        return -1;
      }
      dThreadingThreadPoolServeMultiThreadedImplementation(p->pool, p->threading);
      dWorldSetStepIslandsProcessingMaxThreadCount(p->world, (unsigned)want.threads);
      dWorldSetStepThreadingImplementation(p->world, dThreadingImplementationGetFunctions(p->threading),
                                           p->threading);
    }
  }
  if (want.iterations > 0) dWorldSetQuickStepNumIterations(p->world, want.iterations);
  p->tuning = want;
  return 0;
}
