/* Accelerometer: the distance the sensor moved since its last reading and
 * its velocity, acceleration and angular acceleration in its own frame
 * (reference §4.1, MORSE's sensors/accelerometer.py), by MORSE's
 * ComputationMode (kinematics.h). The acceleration is the inertial one
 * (no gravity), the derivative of the sensor point's world velocity
 * rotated into the sensor frame, so an offset sensor's centripetal and
 * angular-acceleration terms are in it.
 *
 * Where morsim departs from MORSE (doc/compatibility.md): Position mode
 * works (MORSE's raised AttributeError on its first tick: `self.paw` was
 * never set); the first reading's `distance` is measured from the pose at
 * init, not from the world origin; the velocity is the sensor's point's,
 * not the robot origin's; the angular acceleration is the world one
 * rotated into the sensor frame (MORSE rotated rates already in the
 * sensor frame once more). */
#include <math.h>

#include "components/kinematics.h"

typedef struct accelerometer_state {
  double distance;
  double velocity[3], acceleration[3], angular_acceleration[3];
  char computation_mode[MORSIM__KIN_MODE_SIZE];
  morsim__kin kin;
} accelerometer_state;

static const morsim__field accelerometer_fields[] = {
    MORSIM__F(accelerometer_state, distance, MORSIM__F_DOUBLE, .unit = "m",
              .doc = "distance travelled since the last tick, in meter"),
    MORSIM__F(accelerometer_state, velocity, MORSIM__F_VEC3, .unit = "m/s",
              .doc = "Instantaneous speed in X, Y, Z, in meter sec^-1"),
    MORSIM__F(accelerometer_state, acceleration, MORSIM__F_VEC3, .unit = "m/s^2",
              .doc = "Instantaneous acceleration in X, Y, Z, in meter sec^-2"),
    /* MORSE's doc string, unit and all (it is rad sec^-2) */
    MORSIM__F(accelerometer_state, angular_acceleration, MORSIM__F_VEC3, .unit = "rad/s^2",
              .doc = "Instantaneous acceleration in X, Y, Z, in meter sec^-2"),
};

static const morsim__field accelerometer_props[] = {
    MORSIM__KIN_MODE_PROP(accelerometer_state, computation_mode),
};

static int accelerometer_init(morsim__object *self, morsim__ctx *ctx) {
  accelerometer_state *s = MORSIM__STATE(self, accelerometer_state);
  morsim__kin_start(&s->kin, self, ctx, s->computation_mode);
  return 0;
}

static void accelerometer_tick(morsim__object *self, morsim__ctx *ctx) {
  accelerometer_state *s = MORSIM__STATE(self, accelerometer_state);
  morsim__kin_sample k;
  if (morsim__kin_update(&s->kin, self, ctx, s->computation_mode, &k) != 0) return;
  double d[3] = {k.pose.p[0] - k.prev.p[0], k.pose.p[1] - k.prev.p[1], k.pose.p[2] - k.prev.p[2]};
  s->distance = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (k.has_vel) morsim__rotate_inv(k.pose.R, k.v, s->velocity);
  if (k.has_acc) {
    morsim__rotate_inv(k.pose.R, k.a, s->acceleration);
    morsim__rotate_inv(k.pose.R, k.alpha, s->angular_acceleration);
  }
}

const morsim__type morsim__type_accelerometer = {
    .name = "Accelerometer",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(accelerometer_state),
    MORSIM__FIELDS(accelerometer_fields),
    MORSIM__PROPS(accelerometer_props),
    .frequency = 60.0,
    .init = accelerometer_init,
    .tick = accelerometer_tick,
};
