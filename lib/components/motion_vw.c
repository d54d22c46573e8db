/* MotionVW: linear speed v along the robot's X and angular speed w about
 * its Z, re-applied every tick until replaced (reference §4.2). */
#include <string.h>

#include "components/component.h"

typedef struct motion_vw_state {
  double v, w;
  char control_type[16];
  int position; /* control_type is "Position": parsed at init and when set */
} motion_vw_state;

static void control_type_changed(morsim__object *o, const morsim__field *f) {
  motion_vw_state *s = MORSIM__STATE(o, motion_vw_state);
  s->position = strcmp(s->control_type, "Position") == 0;
}

static const morsim__field motion_vw_fields[] = {
    MORSIM__F(motion_vw_state, v, MORSIM__F_DOUBLE, .unit = "m/s",
              .doc = "linear velocity in x direction (forward movement) (m/s)"),
    MORSIM__F(motion_vw_state, w, MORSIM__F_DOUBLE, .unit = "rad/s", .doc = "angular velocity (rad/s)"),
};

static const morsim__field motion_vw_props[] = {
    MORSIM__P(motion_vw_state, control_type, "ControlType", MORSIM__F_STRING,
              .def_str = "Velocity", .attr = "_type",
              .doc = "Kind of control, can be one of ['Velocity', 'Position']",
              .changed = control_type_changed),
};

static const morsim__param set_speed_params[] = {
    {"v", MORSIM__P_NUMBER, NULL},
    {"w", MORSIM__P_NUMBER, NULL},
};

static morsim__call_status set_speed(morsim__call *call, morsim__object *self,
                                     const morsim__arg *args) {
  motion_vw_state *s = MORSIM__STATE(self, motion_vw_state);
  s->v = args[0].num;
  s->w = args[1].num;
  return MORSIM__CALL_DONE;
}

static morsim__call_status stop(morsim__call *call, morsim__object *self, const morsim__arg *args) {
  motion_vw_state *s = MORSIM__STATE(self, motion_vw_state);
  s->v = s->w = 0.0;
  return MORSIM__CALL_DONE;
}

static const morsim__service motion_vw_services[] = {
    MORSIM__SERVICE("set_speed", set_speed, set_speed_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE_NOARGS("stop", stop),
};

static int motion_vw_init(morsim__object *self, morsim__ctx *ctx) {
  control_type_changed(self, NULL);
  return 0;
}

static void motion_vw_tick(morsim__object *self, morsim__ctx *ctx) {
  motion_vw_state *s = MORSIM__STATE(self, motion_vw_state);
  double lin[3] = {s->v, 0, 0}, ang[3] = {0, 0, s->w};
  /* morsim__robot_apply_kind's choice, with the ControlType parsed once. */
  if (s->position) {
    /* Position control moves the robot by v/f and w/f each call. */
    double f = self->frequency > 0 ? self->frequency : 1.0 / ctx->dt;
    lin[0] /= f;
    ang[2] /= f;
    morsim__robot_apply_move(self, ctx, lin, ang);
  } else {
    morsim__robot_apply_speed(self, ctx, lin, ang);
  }
}

const morsim__type morsim__type_motion_vw = {
    .name = "MotionVW",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(motion_vw_state),
    MORSIM__FIELDS(motion_vw_fields),
    MORSIM__PROPS(motion_vw_props),
    MORSIM__SERVICES(motion_vw_services),
    .frequency = 60.0,
    .init = motion_vw_init,
    .tick = motion_vw_tick,
};
