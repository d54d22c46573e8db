/* Attitude: the sensor's orientation and its angular velocity in its own
 * frame (reference 4.1, MORSE's sensors/attitude.py), by MORSE's
 * ComputationMode (kinematics.h). `rotation` is the world orientation's
 * Euler angles (XYZ), sent as {"yaw", "pitch", "roll"} as MORSE's
 * mathutils.Euler was (MORSE's add_data default [0, 0, 0] was a list until
 * the first tick; morsim sends the dict from the start).
 *
 * With `UseAngleAgainstNorth` the yaw is MORSE's
 * normalise_angle(-angle_against_geographic_north(...)): minus the compass
 * heading, in [-pi, pi). Without a geodetic origin MORSE had no converter
 * and crashed; morsim uses the default origin's frame (the world's X axis
 * east, magnetometer.h), so the yaw is then yaw - pi/2.
 *
 * Where morsim departs from MORSE (doc/compatibility.md): Position mode's
 * rates are the relative rotation's rotation vector over the robot-time
 * dt (MORSE's differenced Euler angles times the frequency, wrong across
 * the +-pi wrap and for combined rotations). */
#include <math.h>

#include "components/kinematics.h"
#include "components/magnetometer.h"

typedef struct attitude_state {
  double rotation[3]; /* roll, pitch, yaw */
  double angular_velocity[3];
  int use_north;
  char computation_mode[MORSIM__KIN_MODE_SIZE];
  morsim__kin kin;
} attitude_state;

static const morsim__field attitude_fields[] = {
    MORSIM__F(attitude_state, rotation, MORSIM__F_EULER, .unit = "rad",
              .doc = "rotation of the sensor, in radian"),
    MORSIM__F(attitude_state, angular_velocity, MORSIM__F_VEC3, .unit = "rad/s",
              .doc = "rates in the sensors axis x, y, z axes (in radian . sec ^ -1)"),
};

static const morsim__field attitude_props[] = {
    MORSIM__P(attitude_state, use_north, "UseAngleAgainstNorth", MORSIM__F_BOOL, .def = 0,
              .attr = "_use_angle_against_north",
              .doc = "If set to true, return the absolute yaw against North. The whole geodetic "
                     "coordinates (longitude, latitude, altitude, angle_against_north) must be "
                     "configured. Otherwise, return the yaw against the Blender coordinates"),
    MORSIM__KIN_MODE_PROP(attitude_state, computation_mode),
};

static int attitude_init(morsim__object *self, morsim__ctx *ctx) {
  attitude_state *s = MORSIM__STATE(self, attitude_state);
  morsim__kin_start(&s->kin, self, ctx, s->computation_mode);
  morsim__geo_frame f;
  if (s->use_north && !morsim__ctx_geo_frame(ctx, &f))
    morsim__ctx_log(ctx, MORSIM_LOG_WARNING,
                    "%s: UseAngleAgainstNorth without longitude and latitude in the environment: "
                    "the world's X axis is taken as east",
                    self->name);
  return 0;
}

/* MORSE's normalise_angle: ((a + pi) % 2 pi) - pi, Python's modulo. */
static double normalise_angle(double a) {
  double m = fmod(a + M_PI, 2 * M_PI);
  if (m < 0) m += 2 * M_PI;
  return m - M_PI;
}

static void attitude_tick(morsim__object *self, morsim__ctx *ctx) {
  attitude_state *s = MORSIM__STATE(self, attitude_state);
  morsim__kin_sample k;
  if (morsim__kin_update(&s->kin, self, ctx, s->computation_mode, &k) != 0) return;
  morsim__xform_to_euler(&k.pose, &s->rotation[0], &s->rotation[1], &s->rotation[2]);
  if (s->use_north) {
    morsim__geo_frame f;
    morsim__ctx_geo_frame(ctx, &f);
    s->rotation[2] = normalise_angle(-morsim__geo_heading(&f, s->rotation[2]));
  }
  if (k.has_vel) morsim__rotate_inv(k.pose.R, k.w, s->angular_velocity);
}

const morsim__type morsim__type_attitude = {
    .name = "Attitude",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(attitude_state),
    MORSIM__FIELDS(attitude_fields),
    MORSIM__PROPS(attitude_props),
    .frequency = 60.0,
    .init = attitude_init,
    .tick = attitude_tick,
};
