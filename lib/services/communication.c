/* The `communication` pseudo-component (MORSE services/
 * communication_services.py, reference §3.3). */
#include <math.h>

#include "physics/query.h"
#include "services/services.h"

/* A robot by name (MORSE's robotDict: robots only, not their components). */
static morsim__object *robot_named(morsim__call *c, const char *name) {
  morsim__object *o = morsim__world_find(c->world, name);
  if (o && o->type->kind == MORSIM_KIND_ROBOT) return o;
  /* MORSE's text, trailing space included */
  morsim__buf_printf(c->error, "%s does not exist in the simulation ", name);
  return NULL;
}

/* [distance, visible]: the 3-D distance between the two robots' origins,
 * and whether a ray from robot1's origin towards robot2's origin, as long
 * as that distance, hits robot2 first (MORSE's rayCastTo, which looks
 * through the robot casting it). The ray goes through the world's scene
 * queries, so walls, furniture, passive objects and other robots in
 * between hide robot2; a robot without a body (FakeRobot) is never seen,
 * as MORSE's ray never hit an Empty. */
static morsim__call_status distance_and_view(morsim__call *c, morsim__object *self,
                                             const morsim__arg *a) {
  (void)self;
  morsim__object *r1 = robot_named(c, a[0].str);
  if (!r1) return MORSIM__CALL_FAILED;
  morsim__object *r2 = robot_named(c, a[1].str);
  if (!r2) return MORSIM__CALL_FAILED;
  morsim__xform t1, t2;
  morsim__object_world_xform(r1, &t1);
  morsim__object_world_xform(r2, &t2);
  double d[3] = {t2.p[0] - t1.p[0], t2.p[1] - t1.p[1], t2.p[2] - t1.p[2]};
  double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  int visible = 0;
  if (c->world->query && dist > 0 && r2->body) {
    void *ignore[1] = {morsim__object_entity(r1)};
    morsim__query_filter filter = {ignore, 1};
    morsim__ray_hit hit;
    if (morsim__query_ray(c->world->query, t1.p, d, dist, &filter, &hit) == 1)
      visible = hit.owner == (void *)morsim__object_entity(r2);
  }
  morsim__jw_array_begin(&c->result);
  morsim__jw_double(&c->result, dist);
  morsim__jw_bool(&c->result, visible);
  morsim__jw_array_end(&c->result);
  return MORSIM__CALL_DONE;
}

static const morsim__param robots_params[] = {
    {"robot1", MORSIM__P_STRING, NULL},
    {"robot2", MORSIM__P_STRING, NULL},
};

static const morsim__service communication_services[] = {
    MORSIM__SERVICE("distance_and_view", distance_and_view, robots_params, 0, MORSIM__POLICY_NONE),
};

const morsim__builtin morsim__svc_communication = {.name = "communication",
                                                   MORSIM__SERVICES(communication_services)};
