/* RotorcraftAttitude: roll, pitch, yaw (or yaw rate) and collective thrust
 * commands for a rotorcraft (a Quadrotor), as from an RC transmitter
 * (MORSE actuators/rotorcraft_attitude.py, reference §4.2). Angles are in
 * aerospace NED convention: roll as the robot's, pitch and yaw negated.
 * While thrust > 0: with YawRateControl the yaw input is a rate integrated
 * into the yaw setpoint, otherwise the setpoint itself; the torques are
 * inertia * (Kp e + Kd de/dt) times thrust (back in the robot's frame:
 * the pitch and yaw torques negated), the force ThrustFactor * thrust (or
 * thrust^2 without LinearThrust) along the robot's z; with thrust <= 0
 * nothing is applied. UseAngleAgainstNorth measures the yaw against
 * geographic north (the environment's angle_against_north); a scene
 * without a geodetic origin measures it against its x axis and says so
 * once (MORSE crashed). */
#include <math.h>

#include "components/rotorcraft.h"

typedef struct rotorcraft_attitude_state {
  double roll, pitch, yaw, thrust;
  /* properties */
  double rp_pgain, rp_dgain, yaw_pgain, yaw_dgain, thrust_factor;
  int linear_thrust, yaw_rate_control, use_angle_against_north;
  /* internal */
  double yaw_setpoint, prev_err[3];
} rotorcraft_attitude_state;

#define ST rotorcraft_attitude_state

static const morsim__field rotorcraft_attitude_fields[] = {
    MORSIM__F(ST, roll, MORSIM__F_DOUBLE, .unit = "rad", .doc = "roll angle in radians"),
    MORSIM__F(ST, pitch, MORSIM__F_DOUBLE, .unit = "rad", .doc = "pitch angle in radians"),
    MORSIM__F(ST, yaw, MORSIM__F_DOUBLE,
              .doc = "If YawRateControl yaw rate in radians/sec, otherwise yaw angle in radian"),
    MORSIM__F(ST, thrust, MORSIM__F_DOUBLE, .doc = "collective thrust: 0 .. 1 (= 0 .. 100%)"),
};

/* MORSE's doc strings, byte for byte. YawPgain's add_property lost a comma
 * in MORSE, so its type text is the doc glued to "float" and it has no
 * doc: get_properties shows that. */
static const morsim__field rotorcraft_attitude_props[] = {
    MORSIM__P(ST, rp_pgain, "RollPitchPgain", MORSIM__F_DOUBLE, .def = 100.0,
              .attr = "_rp_pgain", .doc = "proportional gain for roll/pitch control"),
    MORSIM__P(ST, rp_dgain, "RollPitchDgain", MORSIM__F_DOUBLE, .def = 20.0,
              .attr = "_rp_dgain", .doc = "derivative gain for roll/pitch control"),
    MORSIM__P(ST, yaw_pgain, "YawPgain", MORSIM__F_DOUBLE, .def = 16.0, .attr = "_yaw_pgain",
              .pytype = "floatproportional gain for yaw control", .doc = ""),
    MORSIM__P(ST, yaw_dgain, "YawDgain", MORSIM__F_DOUBLE, .def = 4.0, .attr = "_yaw_dgain",
              .doc = "derivative gain for yaw control"),
    MORSIM__P(ST, thrust_factor, "ThrustFactor", MORSIM__F_DOUBLE, .def = 40.0, .unit = "N",
              .attr = "_thrust_factor",
              .doc = "multiplication factor for applied thrust force in N"),
    MORSIM__P(ST, linear_thrust, "LinearThrust", MORSIM__F_BOOL, .def = 1,
              .attr = "_linear_thrust",
              .doc = "If set to true, the force thrust is linear w.r.t. the collective thrust "
                     "input (Force = ThrustFactor*thrust). If set to false, the force thrust is "
                     "quadratic w.r.t. the collective thrust input (Force = "
                     "ThrustFactor*thrust^2)"),
    MORSIM__P(ST, yaw_rate_control, "YawRateControl", MORSIM__F_BOOL, .def = 1,
              .attr = "_yaw_rate_control",
              .doc = "If set to true, the robot is controlled in YawRate, otherwise yaw is "
                     "considered directly as the order"),
    MORSIM__P(ST, use_angle_against_north, "UseAngleAgainstNorth", MORSIM__F_BOOL,
              .attr = "_use_angle_against_north",
              .doc = "If set to true, return the absolute yaw against North. The whole geodetic "
                     "coordinates (longitude, latitude, altitude, angle_against_north) must be "
                     "configured. Otherwise, return the yaw against the Blender coordinates"),
};

static int rotorcraft_attitude_init(morsim__object *self, morsim__ctx *ctx) {
  ST *s = MORSIM__STATE(self, ST);
  if (s->use_angle_against_north && !(ctx->geo && ctx->geo->set))
    morsim__ctx_log(ctx, MORSIM_LOG_WARNING,
                    "%s: UseAngleAgainstNorth without the environment's longitude and latitude: "
                    "the yaw is measured against the scene's x axis (angle_against_north 0)",
                    self->name);
  return 0;
}

static void rotorcraft_attitude_tick(morsim__object *self, morsim__ctx *ctx) {
  ST *s = MORSIM__STATE(self, ST);
  morsim__object *robot = self->robot;
  if (!robot || !robot->body) return;
  double force[3] = {0, 0, 0}, torque[3] = {0, 0, 0};
  if (s->thrust > 0) {
    double f = self->frequency > 0 ? self->frequency : 1.0 / ctx->dt;
    if (s->yaw_rate_control)
      s->yaw_setpoint = rc_normalise(s->yaw_setpoint + s->yaw / f);
    else
      s->yaw_setpoint = rc_normalise(s->yaw);
    double roll, pitch, yaw;
    rc_attitude(self, &roll, &pitch, &yaw);
    /* NED: pitch and yaw negated */
    double ned_pitch = -pitch, ned_yaw = -yaw;
    if (s->use_angle_against_north) {
      double north = ctx->geo && ctx->geo->set ? ctx->geo->angle_against_north * M_PI / 180.0 : 0;
      ned_yaw = -rc_normalise(yaw - north);
    }
    const double err[3] = {s->roll - roll, s->pitch - ned_pitch,
                           rc_normalise(s->yaw_setpoint - ned_yaw)};
    double de[3], I[3], t[3];
    for (int i = 0; i < 3; i++) de[i] = (err[i] - s->prev_err[i]) * f;
    const double kp[3] = {s->rp_pgain, s->rp_pgain, s->yaw_pgain};
    const double kd[3] = {s->rp_dgain, s->rp_dgain, s->yaw_dgain};
    rc_inertia(robot, I);
    rc_pd_torque(I, kp, kd, err, de, t);
    torque[0] = t[0] * s->thrust;
    torque[1] = -t[1] * s->thrust;
    torque[2] = -t[2] * s->thrust;
    force[2] = s->thrust_factor * s->thrust * (s->linear_thrust ? 1.0 : s->thrust);
    for (int i = 0; i < 3; i++) s->prev_err[i] = err[i];
  }
  rc_apply_local(self, ctx, force, torque);
}

const morsim__type morsim__type_rotorcraft_attitude = {
    .name = "RotorcraftAttitude",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(ST),
    MORSIM__FIELDS(rotorcraft_attitude_fields),
    MORSIM__PROPS(rotorcraft_attitude_props),
    .frequency = 60.0,
    .init = rotorcraft_attitude_init,
    .tick = rotorcraft_attitude_tick,
};
