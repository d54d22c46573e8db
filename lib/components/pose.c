/* Pose: the world pose of the sensor (reference §4.1). */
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
