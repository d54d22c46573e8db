/* IMU: the sensor's angular velocity and its linear acceleration including
 * gravity, both in its own frame, and the magnetic field (reference 4.1,
 * MORSE's sensors/imu.py), by MORSE's ComputationMode (kinematics.h).
 *
 * The acceleration is the derivative of the sensor point's world velocity
 * minus gravity, rotated into the sensor frame: +9.81 on z at rest. For a
 * sensor off the robot's origin the centripetal (w x (w x r)) and angular
 * acceleration (alpha x r) terms are in it (kinematics.h: the derivative of
 * v + w x r), in both modes; MORSE added them in Velocity mode only, and
 * only beyond 1 cm. The magnetic field is the Magnetometer's
 * (magnetometer.h) on today's date, as MORSE's MagnetoDriver() without a
 * date.
 *
 * Where morsim departs from MORSE (doc/compatibility.md): without a
 * geodetic origin the field is the default origin's (MORSE's first tick
 * crashed); the rates and accelerations are those of kinematics.h (the
 * history starts at init, Position mode's rates from rotation vectors).
 */
#include "components/kinematics.h"
#include "components/magnetometer.h"

typedef struct imu_state {
  double angular_velocity[3], linear_acceleration[3], magnetic_field[3];
  char computation_mode[MORSIM__KIN_MODE_SIZE];
  morsim__kin kin;
  double year; /* the magnetic model's date, fixed at init */
} imu_state;

static const morsim__field imu_fields[] = {
    MORSIM__F(imu_state, angular_velocity, MORSIM__F_VEC3, .unit = "rad/s",
              .doc = "rates in IMU x, y, z axes (in radian . sec ^ -1)"),
    MORSIM__F(imu_state, linear_acceleration, MORSIM__F_VEC3, .unit = "m/s^2",
              .doc = "acceleration in IMU x, y, z axes (in m . sec ^ -2)"),
    MORSIM__F(imu_state, magnetic_field, MORSIM__F_VEC3, .unit = "nT",
              .doc = "magnetic field along x, y, z axes (in nT)"),
};

static const morsim__field imu_props[] = {
    MORSIM__KIN_MODE_PROP(imu_state, computation_mode),
};

static int imu_init(morsim__object *self, morsim__ctx *ctx) {
  imu_state *s = MORSIM__STATE(self, imu_state);
  morsim__kin_start(&s->kin, self, ctx, s->computation_mode);
  s->year = morsim__magneto_today();
  morsim__geo_frame f;
  if (!morsim__ctx_geo_frame(ctx, &f))
    morsim__ctx_log(ctx, MORSIM_LOG_WARNING,
                    "%s: the environment has no longitude and latitude: the magnetic field is "
                    "the one at longitude 0, latitude 0, altitude 0",
                    self->name);
  return 0;
}

static void imu_tick(morsim__object *self, morsim__ctx *ctx) {
  imu_state *s = MORSIM__STATE(self, imu_state);
  morsim__kin_sample k;
  if (morsim__kin_update(&s->kin, self, ctx, s->computation_mode, &k) != 0) return;
  if (k.has_vel) morsim__rotate_inv(k.pose.R, k.w, s->angular_velocity);
  /* what an accelerometer feels: a - g, with g = (0, 0, -gravity) */
  double a[3] = {0.0, 0.0, ctx->gravity};
  if (k.has_acc)
    for (int i = 0; i < 3; i++) a[i] += k.a[i];
  morsim__rotate_inv(k.pose.R, a, s->linear_acceleration);
  morsim__geo_frame f;
  morsim__ctx_geo_frame(ctx, &f);
  morsim__magneto_compute(&f, s->year, &k.pose, s->magnetic_field);
}

const morsim__type morsim__type_imu = {
    .name = "IMU",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(imu_state),
    MORSIM__FIELDS(imu_fields),
    MORSIM__PROPS(imu_props),
    .frequency = 60.0,
    .init = imu_init,
    .tick = imu_tick,
};
