/* Teleport: on every tick the robot is put so that the actuator's frame is
 * at the target pose x, y, z, yaw, pitch, roll (world frame, MORSE's Euler
 * XYZ), with zero velocity (MORSE actuators/teleport.py, reference §4.2).
 * So an active Teleport pins its robot; `simulation deactivate` frees it
 * and `activate` pins it again at the stored target. The target starts at
 * the actuator's pose; translate and rotate add to it. It works on any
 * robot, a robot without a body included (its pose is set).
 *
 * A speed command of the same tick (a MotionVW, a Waypoint) does not move
 * the pinned robot, whichever runs first (morsim__robot_force_pose); in
 * MORSE the robot drifted by one tick's motion when the other actuator ran
 * after the Teleport. */
#include "components/component.h"

typedef struct teleport_state {
  double x, y, z, yaw, pitch, roll;
} teleport_state;

static const morsim__field teleport_fields[] = {
    MORSIM__F(teleport_state, x, MORSIM__F_DOUBLE, .unit = "m",
              .doc = "X coordinate of the destination, in meter"),
    MORSIM__F(teleport_state, y, MORSIM__F_DOUBLE, .unit = "m",
              .doc = "Y coordinate of the destination, in meter"),
    MORSIM__F(teleport_state, z, MORSIM__F_DOUBLE, .unit = "m",
              .doc = "Z coordinate of the destination, in meter"),
    MORSIM__F(teleport_state, yaw, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "Rotation of the robot around Z axis, in radian"),
    MORSIM__F(teleport_state, pitch, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "Rotation of the robot around Y axis, in radian"),
    MORSIM__F(teleport_state, roll, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "Rotation of the robot around X axis, in radian"),
};

static int teleport_init(morsim__object *self, morsim__ctx *ctx) {
  (void)ctx;
  teleport_state *s = MORSIM__STATE(self, teleport_state);
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  s->x = t.p[0];
  s->y = t.p[1];
  s->z = t.p[2];
  morsim__xform_to_euler(&t, &s->roll, &s->pitch, &s->yaw);
  return 0;
}

static void teleport_tick(morsim__object *self, morsim__ctx *ctx) {
  teleport_state *s = MORSIM__STATE(self, teleport_state);
  if (!self->robot) return;
  /* robot = world->actuator * actuator->robot, the latter the inverse of
   * the actuator's fixed pose in its robot. */
  morsim__xform target, identity, to_robot, robot;
  double p[3] = {s->x, s->y, s->z};
  morsim__xform_from_euler(&target, p, s->roll, s->pitch, s->yaw);
  morsim__xform_identity(&identity);
  morsim__xform_relative(morsim__object_local(self), &identity, &to_robot);
  morsim__xform_compose(&target, &to_robot, &robot);
  /* A target outside the world (+-100 km) leaves the robot where it is. */
  morsim__robot_force_pose(self, ctx, robot.p, robot.R);
}

static const morsim__param translate_params[] = {
    {"x", MORSIM__P_NUMBER, NULL},
    {"y", MORSIM__P_NUMBER, "0.0"},
    {"z", MORSIM__P_NUMBER, "0.0"},
};

static const morsim__param rotate_params[] = {
    {"roll", MORSIM__P_NUMBER, NULL},
    {"pitch", MORSIM__P_NUMBER, "0.0"},
    {"yaw", MORSIM__P_NUMBER, "0.0"},
};

/* translate(x, y=0.0, z=0.0): a relative displacement of the target. */
static morsim__call_status translate(morsim__call *call, morsim__object *self,
                                     const morsim__arg *a) {
  (void)call;
  teleport_state *s = MORSIM__STATE(self, teleport_state);
  s->x += a[0].num;
  s->y += a[1].num;
  s->z += a[2].num;
  return MORSIM__CALL_DONE;
}

/* rotate(roll, pitch=0.0, yaw=0.0): a relative rotation of the target. */
static morsim__call_status rotate(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  (void)call;
  teleport_state *s = MORSIM__STATE(self, teleport_state);
  s->roll += a[0].num;
  s->pitch += a[1].num;
  s->yaw += a[2].num;
  return MORSIM__CALL_DONE;
}

static const morsim__service teleport_services[] = {
    MORSIM__SERVICE("translate", translate, translate_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE("rotate", rotate, rotate_params, 0, MORSIM__POLICY_NONE),
};

const morsim__type morsim__type_teleport = {
    .name = "Teleport",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(teleport_state),
    MORSIM__FIELDS(teleport_fields),
    MORSIM__SERVICES(teleport_services),
    .frequency = 60.0,
    .init = teleport_init,
    .tick = teleport_tick,
};
