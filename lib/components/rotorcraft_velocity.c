/* RotorcraftVelocity: flies a rotorcraft (a Quadrotor) at a commanded
 * velocity and yaw rate with forces and torques (MORSE actuators/
 * rotorcraft_velocity.py, reference §4.2). (vx, vy, vz) is in the frame
 * turned by the robot's yaw only; a PD on the horizontal velocity (its
 * error and the measured acceleration) gives the roll/pitch setpoint,
 * saturated at MaxBankAngle; the thrust is the weight, tilt compensated,
 * plus VerticalPgain times the vertical velocity error; the yaw setpoint is
 * the previous yaw minus vyaw / frequency (MORSE's sign); the torques are
 * inertia * (Kp e + Kd de/dt), scaled by thrust / weight, all in the
 * robot's frame, held until the next run. MaxVelocity is declared and,
 * as in MORSE, unused.
 *
 * setvel works (doc/compatibility.md): MORSE's read an attribute that does
 * not exist and always failed. Here it answers false, changing nothing,
 * when the robot's velocity (in the command's frame) is already within
 * `tolerance` of (vx, vy, vz); otherwise it sets the command and answers
 * true. The yaw the first tick holds is the robot's at init (MORSE's
 * started from 0, turning a robot that did not start at yaw 0). */
#include <math.h>

#include "components/rotorcraft.h"

typedef struct rotorcraft_velocity_state {
  double vx, vy, vz, vyaw, tolerance;
  /* properties */
  double h_pgain, h_dgain, v_pgain, v_dgain, yaw_pgain, yaw_dgain, rp_pgain, rp_dgain;
  double max_bank_angle, max_velocity;
  /* internal */
  double prev_vel[3], prev_err[3], prev_yaw;
} rotorcraft_velocity_state;

#define ST rotorcraft_velocity_state

static const morsim__field rotorcraft_velocity_fields[] = {
    MORSIM__F(ST, vx, MORSIM__F_DOUBLE, .unit = "m/s", .doc = "desired x velocity in m/s"),
    MORSIM__F(ST, vy, MORSIM__F_DOUBLE, .unit = "m/s", .doc = "desired y velocity in m/s"),
    MORSIM__F(ST, vz, MORSIM__F_DOUBLE, .unit = "m/s", .doc = "desired z velocity in m/s"),
    MORSIM__F(ST, vyaw, MORSIM__F_DOUBLE, .unit = "rad/s", .doc = "desired yaw rate radians/s"),
    MORSIM__F(ST, tolerance, MORSIM__F_DOUBLE, .def = 0.2, .unit = "m/s",
              .doc = "velocity tolerance in m/s"),
};

/* MORSE's doc strings, byte for byte (get_properties shows them). */
static const morsim__field rotorcraft_velocity_props[] = {
    MORSIM__P(ST, h_pgain, "HorizontalPgain", MORSIM__F_DOUBLE, .def = 0.2, .attr = "_h_pgain",
              .doc = "proportional gain for the outer horizontal velocity [xy] loop"),
    MORSIM__P(ST, h_dgain, "HorizontalDgain", MORSIM__F_DOUBLE, .def = 0.8, .attr = "_h_dgain",
              .doc = "derivative gain for the outer horizontal velocity[xy] loop"),
    MORSIM__P(ST, v_pgain, "VerticalPgain", MORSIM__F_DOUBLE, .def = 8, .attr = "_v_pgain",
              .doc = "proportional gain for the vertical velocity loop"),
    MORSIM__P(ST, v_dgain, "VerticalDgain", MORSIM__F_DOUBLE, .def = 2, .attr = "_v_dgain",
              .doc = "derivative gain for the vertical velocity loop"),
    MORSIM__P(ST, yaw_pgain, "YawPgain", MORSIM__F_DOUBLE, .def = 12.0, .attr = "_yaw_pgain",
              .doc = "proportional gain for yaw control of the inner loop"),
    MORSIM__P(ST, yaw_dgain, "YawDgain", MORSIM__F_DOUBLE, .def = 8.0, .attr = "_yaw_dgain",
              .doc = "derivative gain for yaw control of the inner loop"),
    MORSIM__P(ST, rp_pgain, "RollPitchPgain", MORSIM__F_DOUBLE, .def = 9.7, .attr = "_rp_pgain",
              .doc = "proportional gain for roll/pitch control of the inner loop"),
    MORSIM__P(ST, rp_dgain, "RollPitchDgain", MORSIM__F_DOUBLE, .def = 2, .attr = "_rp_dgain",
              .doc = "derivative gain for roll/pitch control of the inner loop"),
    MORSIM__P(ST, max_bank_angle, "MaxBankAngle", MORSIM__F_DOUBLE, .def = 30.0 * M_PI / 180.0,
              .unit = "rad", .attr = "_max_bank_angle",
              .doc = "limit the maximum roll/pitch angle of the robot. This                   "
                     "effectively limits the horizontal acceleration of the robot"),
    MORSIM__P(ST, max_velocity, "MaxVelocity", MORSIM__F_DOUBLE, .def = 2, .unit = "m/s",
              .attr = "_max_velocity", .doc = "limit the maximum velocity of the robot."),
};

static int rotorcraft_velocity_init(morsim__object *self, morsim__ctx *ctx) {
  (void)ctx;
  ST *s = MORSIM__STATE(self, ST);
  double roll, pitch;
  rc_attitude(self, &roll, &pitch, &s->prev_yaw);
  return 0;
}

static void rotorcraft_velocity_tick(morsim__object *self, morsim__ctx *ctx) {
  ST *s = MORSIM__STATE(self, ST);
  morsim__object *robot = self->robot;
  if (!robot || !robot->body) return;
  double roll, pitch, yaw;
  rc_attitude(self, &roll, &pitch, &yaw);
  double f = self->frequency > 0 ? self->frequency : 1.0 / ctx->dt;

  /* the setpoint turned by the yaw into the world */
  const double sp[3] = {cos(yaw) * s->vx - sin(yaw) * s->vy, sin(yaw) * s->vx + cos(yaw) * s->vy,
                        s->vz};
  double v[3], w[3];
  morsim__object_velocity(robot, v, w);
  double ve[3], ae[3];
  for (int i = 0; i < 3; i++) {
    ve[i] = sp[i] - v[i];
    ae[i] = -(v[i] - s->prev_vel[i]) * f;
  }
  double cx = s->h_pgain * ve[0] + s->h_dgain * ae[0];
  double cy = s->h_pgain * ve[1] + s->h_dgain * ae[1];
  double roll_sp = sin(yaw) * cx - cos(yaw) * cy;
  double pitch_sp = cos(yaw) * cx + sin(yaw) * cy;
  double yaw_sp = rc_normalise(s->prev_yaw - s->vyaw / f);
  if (fabs(roll_sp) > s->max_bank_angle) roll_sp = copysign(s->max_bank_angle, roll_sp);
  if (fabs(pitch_sp) > s->max_bank_angle) pitch_sp = copysign(s->max_bank_angle, pitch_sp);

  /* MORSE: mass * |gravity()|, the scene's */
  double g = ctx->gravity > 0 ? ctx->gravity : RC_GRAVITY;
  double nominal = morsim__body_mass(robot->body) * g;
  double limit = cos(s->max_bank_angle) * cos(s->max_bank_angle);
  double comp = fmax(limit, cos(roll) * cos(pitch));
  double thrust = fmax(0.0, nominal / comp + s->v_pgain * ve[2]);

  const double err[3] = {rc_normalise(roll_sp - roll), rc_normalise(pitch_sp - pitch),
                         rc_normalise(yaw_sp - yaw)};
  double de[3], I[3], t[3];
  for (int i = 0; i < 3; i++) de[i] = (err[i] - s->prev_err[i]) * f;
  const double kp[3] = {s->rp_pgain, s->rp_pgain, s->yaw_pgain};
  const double kd[3] = {s->rp_dgain, s->rp_dgain, s->yaw_dgain};
  rc_inertia(robot, I);
  rc_pd_torque(I, kp, kd, err, de, t);
  for (int i = 0; i < 3; i++) {
    t[i] *= nominal > 0 ? thrust / nominal : 0.0;
    s->prev_err[i] = err[i];
    s->prev_vel[i] = v[i];
  }
  s->prev_yaw = yaw;
  const double force[3] = {0.0, 0.0, thrust};
  rc_apply_local(self, ctx, force, t);
}

static const morsim__param setvel_params[] = {
    {"vx", MORSIM__P_NUMBER, NULL},
    {"vy", MORSIM__P_NUMBER, NULL},
    {"vz", MORSIM__P_NUMBER, NULL},
    {"vyaw", MORSIM__P_NUMBER, NULL},
    {"tolerance", MORSIM__P_NUMBER, "0.1"},
};

/* setvel(vx, vy, vz, vyaw, tolerance=0.1): see the top of the file. */
static morsim__call_status setvel(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  ST *s = MORSIM__STATE(self, ST);
  double roll, pitch, yaw, v[3] = {0, 0, 0}, w[3];
  rc_attitude(self, &roll, &pitch, &yaw);
  if (self->robot) morsim__object_velocity(self->robot, v, w);
  /* the robot's velocity in the command's frame (turned by -yaw) */
  const double cur[3] = {cos(yaw) * v[0] + sin(yaw) * v[1], -sin(yaw) * v[0] + cos(yaw) * v[1],
                         v[2]};
  double d2 = 0;
  for (int i = 0; i < 3; i++) d2 += (a[i].num - cur[i]) * (a[i].num - cur[i]);
  if (sqrt(d2) - a[4].num <= 0) {
    morsim__jw_bool(&call->result, false);
    return MORSIM__CALL_DONE;
  }
  s->vx = a[0].num;
  s->vy = a[1].num;
  s->vz = a[2].num;
  s->vyaw = a[3].num;
  s->tolerance = a[4].num;
  morsim__jw_bool(&call->result, true);
  return MORSIM__CALL_DONE;
}

static const morsim__service rotorcraft_velocity_services[] = {
    MORSIM__SERVICE("setvel", setvel, setvel_params, 0, MORSIM__POLICY_NONE),
};

const morsim__type morsim__type_rotorcraft_velocity = {
    .name = "RotorcraftVelocity",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(ST),
    MORSIM__FIELDS(rotorcraft_velocity_fields),
    MORSIM__PROPS(rotorcraft_velocity_props),
    MORSIM__SERVICES(rotorcraft_velocity_services),
    .frequency = 60.0,
    .init = rotorcraft_velocity_init,
    .tick = rotorcraft_velocity_tick,
};
