/* Orientation: turns the robot to the goal angles yaw, pitch, roll (MORSE
 * actuators/orientation.py, reference §4.2). With the default infinite
 * `speed` the orientation is forced on every tick (it pins the orientation,
 * as MORSE's force_pose did: zero velocity, the weight cancelled); with a
 * finite one each axis turns at +-speed, or diff * frequency when closer
 * than one call's turn, the short way round through +-pi, as a local
 * angular velocity (or per-call rotation in Position control); axes within
 * `tolerance` get 0. The goal starts at the actuator's orientation.
 *
 * Unlike MORSE: the goal is the actuator's orientation in both modes
 * (MORSE forced the robot's to it at infinite speed and compared the
 * actuator's at finite speed, the same while the actuator is not rotated
 * on its robot), and the last step near the goal keeps its sign (MORSE's
 * took |diff| * frequency, so it turned the wrong way when the goal was
 * just below the current angle); doc/compatibility.md. */
#include <math.h>
#include <string.h>

#include "components/component.h"

typedef struct orientation_state {
  double yaw, pitch, roll;
  /* properties */
  double speed, tolerance;
  char control_type[16];
} orientation_state;

static const morsim__field orientation_fields[] = {
    MORSIM__F(orientation_state, yaw, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "Rotation of the robot around Z axis, in radian"),
    MORSIM__F(orientation_state, pitch, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "Rotation of the robot around Y axis, in radian"),
    MORSIM__F(orientation_state, roll, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "Rotation of the robot around X axis, in radian"),
};

static const morsim__field orientation_props[] = {
    MORSIM__P(orientation_state, speed, "speed", MORSIM__F_DOUBLE, .def = INFINITY,
              .infinite = 1, .unit = "rad/s", .attr = "_speed",
              .doc = "Rotation speed, in radian by sec"),
    MORSIM__P(orientation_state, tolerance, "tolerance", MORSIM__F_DOUBLE, .def = 0.02,
              .unit = "rad", .attr = "_tolerance",
              .doc = "Tolerance in radian to decide if the robot has reached the goal"),
    MORSIM__P(orientation_state, control_type, "ControlType", MORSIM__F_STRING,
              .def_str = "Velocity", .attr = "_type",
              .doc = "Kind of control, can be one of ['Velocity', 'Position']"),
};

static int orientation_init(morsim__object *self, morsim__ctx *ctx) {
  (void)ctx;
  orientation_state *s = MORSIM__STATE(self, orientation_state);
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  morsim__xform_to_euler(&t, &s->roll, &s->pitch, &s->yaw);
  return 0;
}

static void orientation_tick(morsim__object *self, morsim__ctx *ctx) {
  orientation_state *s = MORSIM__STATE(self, orientation_state);
  if (!self->robot) return;
  if (isinf(s->speed) && s->speed > 0) {
    /* The robot's rotation that puts the actuator's at the goal:
     * R_robot = R_goal * R_local^T. */
    static const double origin[3] = {0, 0, 0};
    morsim__xform goal, identity, to_robot, robot;
    morsim__xform_from_euler(&goal, origin, s->roll, s->pitch, s->yaw);
    morsim__xform_identity(&identity);
    morsim__xform_relative(morsim__object_local(self), &identity, &to_robot);
    morsim__xform_compose(&goal, &to_robot, &robot);
    morsim__robot_force_pose(self, ctx, NULL, robot.R);
    return;
  }
  double f = self->frequency > 0 ? self->frequency : 1.0 / ctx->dt;
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  double cur[3], goal[3] = {s->roll, s->pitch, s->yaw}, cmd[3] = {0, 0, 0};
  morsim__xform_to_euler(&t, &cur[0], &cur[1], &cur[2]);
  int position = strcmp(s->control_type, "Position") == 0;
  for (int i = 0; i < 3; i++) {
    double diff = morsim__angle_normalize(goal[i] - cur[i]);
    if (fabs(diff) < s->tolerance) continue;
    cmd[i] = fabs(diff) > s->speed / f ? copysign(s->speed, diff) : diff * f;
    if (position) cmd[i] /= f;
  }
  static const double lin[3] = {0, 0, 0};
  morsim__robot_apply_kind(self, ctx, s->control_type, lin, cmd);
}

const morsim__type morsim__type_orientation = {
    .name = "Orientation",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(orientation_state),
    MORSIM__FIELDS(orientation_fields),
    MORSIM__PROPS(orientation_props),
    .frequency = 60.0,
    .init = orientation_init,
    .tick = orientation_tick,
};
