/* Gyroscope: despite its name, the sensor's absolute orientation in the
 * world frame, as MORSE's sensors/gyroscope.py gives it (reference §4.1):
 * yaw, pitch, roll in radians (Euler XYZ, R = Rz Ry Rx), not rates. */
#include "components/component.h"

typedef struct gyroscope_state {
  double yaw, pitch, roll;
} gyroscope_state;

static const morsim__field gyroscope_fields[] = {
    MORSIM__F(gyroscope_state, yaw, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "rotation around the Z axis of the sensor, in radian"),
    MORSIM__F(gyroscope_state, pitch, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "rotation around the Y axis of the sensor, in radian"),
    MORSIM__F(gyroscope_state, roll, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "rotation around the X axis of the sensor, in radian"),
};

static void gyroscope_tick(morsim__object *self, morsim__ctx *ctx) {
  (void)ctx;
  gyroscope_state *s = MORSIM__STATE(self, gyroscope_state);
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  morsim__xform_to_euler(&t, &s->roll, &s->pitch, &s->yaw);
}

const morsim__type morsim__type_gyroscope = {
    .name = "Gyroscope",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(gyroscope_state),
    MORSIM__FIELDS(gyroscope_fields),
    .frequency = 60.0,
    .tick = gyroscope_tick,
};
