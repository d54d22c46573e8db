/* PTU: a pan-tilt unit (MORSE actuators/ptu.py, reference §4.2). `pan` and
 * `tilt` are the targets; every tick each axis turns towards its target at
 * `Speed` until it is within `Tolerance`, and whatever is mounted on the
 * unit (morsim__object.parent: a camera, a Pose, PTUPosture) turns with
 * its tilt head, which sits on the pan base as in MORSE's ptu.blend. Pan
 * turns about the unit's z, tilt about the head's y (positive looks down,
 * as MORSE's look_at_point has it). */
#include <math.h>
#include <stdio.h>

#include "components/joints.h"

typedef struct ptu_state {
  double pan, tilt; /* targets (local_data) */
  /* properties */
  double speed, tolerance;
  int manual;
  /* internal */
  double cur_pan, cur_tilt;
  struct morsim_world *world;
  const morsim__passive_ops *ops;
} ptu_state;

/* Where MORSE's TiltBase turns in the unit's frame (ptu.blend: PanBase at
 * z = 0.015 on the unit, TiltBase at (0.01, 0, 0.035) in the unit's frame). */
static const double tilt_pivot[3] = {0.01, 0.0, 0.035};

static const morsim__field ptu_fields[] = {
    MORSIM__F(ptu_state, pan, MORSIM__F_DOUBLE, .unit = "rad", .doc = "Pan value, in radians"),
    MORSIM__F(ptu_state, tilt, MORSIM__F_DOUBLE, .unit = "rad", .doc = "Tilt value, in radians"),
};

/* The builder's values (PTU(): Speed = 1.0, Manual = False, Tolerance =
 * 0.01), which every MORSE scene has; the class default of Tolerance was
 * radians(0.3). */
static const morsim__field ptu_props[] = {
    MORSIM__P(ptu_state, speed, "Speed", MORSIM__F_DOUBLE, .def = 1.0, .unit = "rad/s",
              .min = 0.0, .max = 1e6, .attr = "_speed", .doc = "Rotation speed, in rad/s"),
    MORSIM__P(ptu_state, tolerance, "Tolerance", MORSIM__F_DOUBLE, .def = 0.01, .unit = "rad",
              .min = 0.0, .max = M_PI, .attr = "_tolerance",
              .doc = "(no documentation available yet)"),
    MORSIM__P(ptu_state, manual, "Manual", MORSIM__F_BOOL, .attr = "_is_manual_mode",
              .pytype = "boolean",
              .doc = "If true, the PTU can only move via the keyboard."),
};

void morsim__ptu_pan_tilt(const morsim__object *ptu, double *pan, double *tilt) {
  const ptu_state *s = MORSIM__STATE(ptu, ptu_state);
  *pan = s->cur_pan;
  *tilt = s->cur_tilt;
}

/* MORSE's normalise_angle: into [-pi, pi). */
static double normalise(double a) { return a - 2.0 * M_PI * floor((a + M_PI) / (2.0 * M_PI)); }

/* One tick of an axis: MORSE's rotation_direction (a full step outside the
 * tolerance, none inside), except that the last step stops on the target
 * instead of overshooting it (with a step larger than twice the tolerance
 * MORSE's unit swung around its target for ever). */
static double approach(double cur, double target, double tol, double step) {
  if (cur < target - tol) return cur + fmin(step, target - cur);
  if (cur > target + tol) return cur - fmin(step, cur - target);
  return cur;
}

static int ptu_init(morsim__object *self, morsim__ctx *ctx) {
  ptu_state *s = MORSIM__STATE(self, ptu_state);
  s->cur_pan = s->cur_tilt = 0.0;
  s->world = ctx->world;
  s->ops = ctx->passives;
  return 0;
}

static void ptu_tick(morsim__object *self, morsim__ctx *ctx) {
  ptu_state *s = MORSIM__STATE(self, ptu_state);
  if (s->manual) return; /* the keyboard's: nothing moves headless */
  double f = self->frequency > 0 ? self->frequency : 1.0 / ctx->dt;
  double step = s->speed / f;
  double tp = normalise(s->pan), tt = normalise(s->tilt);
  if (fabs(tp - s->cur_pan) < s->tolerance && fabs(tt - s->cur_tilt) < s->tolerance) {
    if (self->running) morsim__ctx_complete(ctx, self, MORSIM__STATUS_SUCCESS, NULL);
    return;
  }
  s->cur_tilt = approach(s->cur_tilt, tt, s->tolerance, step);
  s->cur_pan = approach(s->cur_pan, tp, s->tolerance, step);
}

/* A preempted or cancelled move stops where the unit is (MORSE's went on
 * to the old target). */
static void ptu_interrupt(morsim__object *self, morsim__ctx *ctx) {
  ptu_state *s = MORSIM__STATE(self, ptu_state);
  s->pan = s->cur_pan;
  s->tilt = s->cur_tilt;
}

/* The tilt head's motion: Rz(pan) * [pivot] Ry(tilt) [pivot^-1]. */
static void ptu_child_xform(const morsim__object *self, morsim__xform *out) {
  const ptu_state *s = MORSIM__STATE(self, ptu_state);
  static const double zero[3] = {0, 0, 0};
  morsim__xform pan, tilt, to_pivot, from_pivot, a, b;
  morsim__xform_from_euler(&pan, zero, 0.0, 0.0, s->cur_pan);
  morsim__xform_from_euler(&tilt, zero, 0.0, s->cur_tilt, 0.0);
  const double back[3] = {-tilt_pivot[0], -tilt_pivot[1], -tilt_pivot[2]};
  morsim__xform_from_euler(&to_pivot, tilt_pivot, 0.0, 0.0, 0.0);
  morsim__xform_from_euler(&from_pivot, back, 0.0, 0.0, 0.0);
  morsim__xform_compose(&pan, &to_pivot, &a);
  morsim__xform_compose(&a, &tilt, &b);
  morsim__xform_compose(&b, &from_pivot, out);
}

/* Aims at a world point: pan and tilt of the direction from the unit, in
 * the unit's own frame (MORSE subtracted the robot's yaw and added its
 * pitch, right only for a unit mounted level and straight on its robot). */
static morsim__call_status aim(morsim__call *call, morsim__object *self, const double goal[3]) {
  ptu_state *s = MORSIM__STATE(self, ptu_state);
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  double d[3] = {goal[0] - t.p[0], goal[1] - t.p[1], goal[2] - t.p[2]}, l[3];
  morsim__rotate_inv(t.R, d, l);
  double horiz = hypot(l[0], l[1]);
  if (horiz == 0.0 && l[2] == 0.0) {
    morsim__buf_puts(call->error, "the point to look at is where the PTU is");
    return MORSIM__CALL_FAILED;
  }
  s->pan = atan2(l[1], l[0]);
  s->tilt = -atan2(l[2], horiz);
  return MORSIM__CALL_PENDING;
}

static const morsim__param pan_tilt_params[] = {
    {"pan", MORSIM__P_NUMBER, NULL},
    {"tilt", MORSIM__P_NUMBER, NULL},
};

static morsim__call_status set_pan_tilt(morsim__call *call, morsim__object *self,
                                        const morsim__arg *a) {
  ptu_state *s = MORSIM__STATE(self, ptu_state);
  s->pan = a[0].num;
  s->tilt = a[1].num;
  return MORSIM__CALL_PENDING;
}

static morsim__call_status get_pan_tilt(morsim__call *call, morsim__object *self,
                                        const morsim__arg *a) {
  const ptu_state *s = MORSIM__STATE(self, ptu_state);
  double v[2] = {s->cur_pan, s->cur_tilt};
  morsim__jw_vec(&call->result, v, 2);
  return MORSIM__CALL_DONE;
}

static const morsim__param point_params[] = {
    {"x", MORSIM__P_NUMBER, NULL},
    {"y", MORSIM__P_NUMBER, NULL},
    {"z", MORSIM__P_NUMBER, NULL},
};

static morsim__call_status look_at_point(morsim__call *call, morsim__object *self,
                                         const morsim__arg *a) {
  double goal[3] = {a[0].num, a[1].num, a[2].num};
  return aim(call, self, goal);
}

static const morsim__param object_params[] = {
    {"obj_name", MORSIM__P_STRING, NULL},
};

static morsim__call_status look_at_object(morsim__call *call, morsim__object *self,
                                          const morsim__arg *a) {
  ptu_state *s = MORSIM__STATE(self, ptu_state);
  morsim__xform t;
  if (!s->ops || !s->ops->find || s->ops->find(s->world, a[0].str, &t) < 0) {
    /* MORSE logged this and left the request unanswered */
    morsim__buf_printf(call->error, "Object '%s' not found in scene. Can not look at it",
                       a[0].str);
    return MORSIM__CALL_FAILED;
  }
  return aim(call, self, t.p);
}

static const morsim__service ptu_services[] = {
    MORSIM__SERVICE("set_pan_tilt", set_pan_tilt, pan_tilt_params, 1,
                    MORSIM__POLICY_INTERRUPTIBLE),
    MORSIM__SERVICE_NOARGS("get_pan_tilt", get_pan_tilt),
    MORSIM__SERVICE("look_at_point", look_at_point, point_params, 1,
                    MORSIM__POLICY_INTERRUPTIBLE),
    MORSIM__SERVICE("look_at_object", look_at_object, object_params, 1,
                    MORSIM__POLICY_INTERRUPTIBLE),
};

const morsim__type morsim__type_ptu = {
    .name = "PTU",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(ptu_state),
    MORSIM__FIELDS(ptu_fields),
    MORSIM__PROPS(ptu_props),
    MORSIM__SERVICES(ptu_services),
    .frequency = 60.0,
    .init = ptu_init,
    .tick = ptu_tick,
    .interrupt = ptu_interrupt,
    .child_xform = ptu_child_xform,
};
