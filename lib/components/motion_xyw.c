/* MotionXYW: forward speed x and sideways speed y in the robot's frame and
 * angular speed w about its Z, re-applied every tick until replaced (MORSE
 * actuators/xy_omega.py, reference §4.2): MotionVW with a lateral speed.
 * ControlType Position moves the robot by x/f, y/f and w/f on each call. */
#include <string.h>

#include "components/component.h"

typedef struct motion_xyw_state {
  double x, y, w;
  char control_type[16];
} motion_xyw_state;

static const morsim__field motion_xyw_fields[] = {
    MORSIM__F(motion_xyw_state, x, MORSIM__F_DOUBLE, .unit = "m/s",
              .doc = "linear velocity in x direction (forward movement) (m/s)"),
    MORSIM__F(motion_xyw_state, y, MORSIM__F_DOUBLE, .unit = "m/s",
              .doc = "linear velocity in y direction (sidewards movement) (m/s)"),
    MORSIM__F(motion_xyw_state, w, MORSIM__F_DOUBLE, .unit = "rad/s",
              .doc = "angular velocity (rad/s)"),
};

static const morsim__field motion_xyw_props[] = {
    MORSIM__P(motion_xyw_state, control_type, "ControlType", MORSIM__F_STRING,
              .def_str = "Velocity", .attr = "_type",
              .doc = "Kind of control, can be one of ['Velocity', 'Position']"),
};

static void motion_xyw_tick(morsim__object *self, morsim__ctx *ctx) {
  motion_xyw_state *s = MORSIM__STATE(self, motion_xyw_state);
  double lin[3] = {s->x, s->y, 0}, ang[3] = {0, 0, s->w};
  if (strcmp(s->control_type, "Position") == 0) {
    double f = self->frequency > 0 ? self->frequency : 1.0 / ctx->dt;
    lin[0] /= f;
    lin[1] /= f;
    ang[2] /= f;
  }
  morsim__robot_apply_kind(self, ctx, s->control_type, lin, ang);
}

const morsim__type morsim__type_motion_xyw = {
    .name = "MotionXYW",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(motion_xyw_state),
    MORSIM__FIELDS(motion_xyw_fields),
    MORSIM__PROPS(motion_xyw_props),
    .frequency = 60.0,
    .tick = motion_xyw_tick,
};
