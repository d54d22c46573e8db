/* Gripper: grabs the nearest graspable passive object within reach and
 * carries it until released (MORSE actuators/gripper.py, reference §4.2).
 * MORSE's builder gives the gripper a Blender Radar sensor along its +z
 * (gripper.blend), a cone of aperture `Angle` and length `Distance` that
 * sees objects with the game property `Graspable`; here the cone is
 * tested against the objects' origins, and the nearest origin wins, as
 * MORSE's getDistanceTo chose. A grabbed object keeps its pose relative to
 * the gripper (MORSE's setParent), its dynamics suspended, and falls when
 * released. No fingers are simulated, as in MORSE. */
#include <math.h>

#include "components/component.h"

#define GRASP_MAX 64 /* candidates looked at by one grab */

typedef struct gripper_state {
  int grab; /* the record: unused, as in MORSE */
  /* properties */
  double angle, distance;
  /* internal */
  const morsim__entity *held;
  morsim__xform rel; /* the held object in the gripper's frame */
  struct morsim_world *world;
  const morsim__passive_ops *ops;
} gripper_state;

static const morsim__field gripper_fields[] = {
    MORSIM__F(gripper_state, grab, MORSIM__F_BOOL, .doc = "Currently not used"),
};

/* MORSE's doc strings, the spaces of its backslash-continued lines kept. */
static const morsim__field gripper_props[] = {
    MORSIM__P(gripper_state, angle, "Angle", MORSIM__F_DOUBLE, .def = 60.0, .unit = "deg",
              .min = 0.0, .max = 360.0, .attr = "_angle",
              .doc = "Aperture angle of the radar capable to detecting the                   "
                     "graspable objects (in degree)"),
    MORSIM__P(gripper_state, distance, "Distance", MORSIM__F_DOUBLE, .def = 0.5, .unit = "m",
              .min = 0.0, .max = 1e3, .attr = "_distance",
              .doc = "Detection distance in meter. Graspable objects further                  way "
                     "from the gripper than this distance cannot be                   held"),
};

static int gripper_init(morsim__object *self, morsim__ctx *ctx) {
  gripper_state *s = MORSIM__STATE(self, gripper_state);
  s->held = NULL;
  s->world = ctx->world;
  s->ops = ctx->passives;
  return 0;
}

/* The nearest Graspable object whose origin lies inside the cone, or NULL. */
static const morsim__entity *find_object(const morsim__object *self, const gripper_state *s,
                                         const morsim__xform *g) {
  if (!s->ops || !s->ops->within) return NULL;
  const morsim__entity *cand[GRASP_MAX];
  int n = s->ops->within(s->world, g->p, s->distance, "Graspable", cand, GRASP_MAX);
  if (n > GRASP_MAX) n = GRASP_MAX;
  double axis[3] = {g->R[2], g->R[5], g->R[8]}; /* the gripper's +z in the world */
  double half = s->angle * M_PI / 360.0, best_d = INFINITY;
  const morsim__entity *best = NULL;
  for (int i = 0; i < n; i++) {
    morsim__xform t;
    if (s->ops->get_xform(s->world, cand[i], &t) < 0) continue;
    double d[3] = {t.p[0] - g->p[0], t.p[1] - g->p[1], t.p[2] - g->p[2]};
    double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double along = (d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2]);
    /* an origin at the gripper's own is in reach whatever the angle */
    double off = dist > 0 ? acos(fmax(-1.0, fmin(1.0, along / dist))) : 0.0;
    if (off > half) continue;
    if (dist < best_d) {
      best_d = dist;
      best = cand[i];
    }
  }
  return best;
}

static void gripper_tick(morsim__object *self, morsim__ctx *ctx) {
  gripper_state *s = MORSIM__STATE(self, gripper_state);
  if (!s->held || !s->ops) return;
  morsim__xform g, pose;
  morsim__object_world_xform(self, &g);
  morsim__xform_compose(&g, &s->rel, &pose);
  s->ops->carry(s->world, s->held, &pose);
}

static morsim__call_status grab(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  gripper_state *s = MORSIM__STATE(self, gripper_state);
  if (!s->held) {
    morsim__xform g, t;
    morsim__object_world_xform(self, &g);
    const morsim__entity *e = find_object(self, s, &g);
    if (!e || s->ops->get_xform(s->world, e, &t) < 0) return MORSIM__CALL_DONE; /* None */
    morsim__xform_relative(&g, &t, &s->rel);
    s->held = e;
    s->ops->carry(s->world, e, &t);
  }
  morsim__jw_string(&call->result, morsim__entity_name(s->held));
  return MORSIM__CALL_DONE;
}

static morsim__call_status release(morsim__call *call, morsim__object *self,
                                   const morsim__arg *a) {
  gripper_state *s = MORSIM__STATE(self, gripper_state);
  if (!s->held) {
    morsim__jw_bool(&call->result, false);
    return MORSIM__CALL_DONE;
  }
  s->ops->drop(s->world, s->held);
  s->held = NULL;
  morsim__jw_bool(&call->result, true);
  return MORSIM__CALL_DONE;
}

static const morsim__service gripper_services[] = {
    MORSIM__SERVICE_NOARGS("grab", grab),
    MORSIM__SERVICE_NOARGS("release", release),
};

const morsim__type morsim__type_gripper = {
    .name = "Gripper",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(gripper_state),
    MORSIM__FIELDS(gripper_fields),
    MORSIM__PROPS(gripper_props),
    MORSIM__SERVICES(gripper_services),
    .frequency = 60.0,
    .init = gripper_init,
    .tick = gripper_tick,
};
