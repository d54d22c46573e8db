/* Pose: the world pose of the sensor (reference §4.1). */
#include <math.h>

#include "components/component.h"

typedef struct pose_state {
  double x, y, z, yaw, pitch, roll;
} pose_state;

static const morsim__field pose_fields[] = {
    MORSIM__F(pose_state, x, MORSIM__F_DOUBLE, .unit = "m", .doc = "x coordinate of the sensor, in world coordinate, in meter"),
    MORSIM__F(pose_state, y, MORSIM__F_DOUBLE, .unit = "m", .doc = "y coordinate of the sensor, in world coordinate, in meter"),
    MORSIM__F(pose_state, z, MORSIM__F_DOUBLE, .unit = "m", .doc = "z coordinate of the sensor, in world coordinate, in meter"),
    MORSIM__F(pose_state, yaw, MORSIM__F_DOUBLE, .unit = "rad", .doc = "rotation around the Z axis of the sensor, in radian"),
    MORSIM__F(pose_state, pitch, MORSIM__F_DOUBLE, .unit = "rad", .doc = "rotation around the Y axis of the sensor, in radian"),
    MORSIM__F(pose_state, roll, MORSIM__F_DOUBLE, .unit = "rad", .doc = "rotation around the X axis of the sensor, in radian"),
};

static void pose_tick(morsim__object *self, morsim__ctx *ctx) {
  pose_state *s = MORSIM__STATE(self, pose_state);
  /* At the origin of a kinematic-mode robot (level: [c -s 0; s c 0; 0 0
   * 1]): what morsim__object_world_xform's compose_identity and then
   * morsim__xform_to_euler's level case give, bit for bit, without the
   * matrices. Each output there is the body's number plus a sum of +-0
   * products that is +0 (a row holds a +0 times 0.0), so x + 0.0 (which
   * makes a -0 +0); roll is R(2,1), +0, and pitch -R(2,0), -0. A c and s
   * both tiny (a malformed ghost state) take the general path. */
  morsim__object *robot = self->robot;
  double p[3], c, sn;
  if (!self->local && !self->parent && robot && robot->body &&
      morsim__body_level_pose(robot->body, p, &c, &sn) == 0 && (fabs(c) > 16 * 1e-12 || fabs(sn) > 16 * 1e-12)) {
    s->x = p[0] + 0.0;
    s->y = p[1] + 0.0;
    s->z = p[2] + 0.0;
    s->roll = 0.0;
    s->pitch = -0.0;
    s->yaw = atan2(sn + 0.0, c + 0.0);
    return;
  }
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  s->x = t.p[0];
  s->y = t.p[1];
  s->z = t.p[2];
  morsim__xform_to_euler(&t, &s->roll, &s->pitch, &s->yaw);
}

const morsim__type morsim__type_pose = {
    .name = "Pose",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(pose_state),
    MORSIM__FIELDS(pose_fields),
    .frequency = 60.0,
    .tick = pose_tick,
};
