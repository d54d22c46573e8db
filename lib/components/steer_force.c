/* SteerForce: steering angle, engine force and brake for the Hummer (MORSE
 * actuators/steer_force.py, reference §4.2). MORSE handed them to Bullet's
 * vehicle: steering to the front wheels 0 and 1, the engine force times
 * 0.4 on each of the four wheels (negative = forward), braking times 0.1
 * at the front and 1.3 at the rear. Here this actuator is the Hummer's
 * vehicle model on its one body (hummer.c):
 *
 *   forward speed u (the body's, along its x), each run of dt = 1/frequency:
 *     u += dt (-4 * 0.4 force) / mass            engine, on 4 wheels
 *     u *= (1 - damping)^dt                       the body's linear damping
 *     |u| -= (2 * 0.1 + 2 * 1.3) brake / mass     brakes, down to 0
 *   yaw rate = u tan(steer) / 3.9, at most 0.64 / |u|
 *
 * Bullet's brake is an impulse per step (N s), not a force, so braking
 * stops the car within a few ticks, as MORSE's did. The yaw rate is a
 * bicycle's of the Hummer's wheelbase until the tyres' grip, 0.64 m/s^2 of
 * lateral acceleration, limits it: Bullet's tyres slipped, and that figure
 * gives MORSE's steer_force_testing turn (steer -1, force -10 for 10 s:
 * -2.46 rad). The speed is commanded through apply_speed (a GroundRobot:
 * its vertical speed stays physics'), so the car does not slide sideways.
 * With this model MORSE's straight runs come out within its test's
 * tolerances (3 s at force -20 then the brake: 9.3 m, MORSE 8.5 +- 1;
 * 3 s more at -40: 27.6 m, MORSE 28 +- 1). A positive steer turns left
 * (counter-clockwise seen from above). It needs a Hummer: on another robot
 * it fails at start, saying so (MORSE failed on its first tick). */
#include <math.h>

#include "components/component.h"

extern const morsim__type morsim__type_hummer;

/* MORSE's factors (steer_force.py) and the Hummer's wheelbase
 * (hummer.py: front axle 1.6 m ahead of the centre, rear 2.3 m behind). */
#define ENGINE_FACTOR 0.4
#define BRAKE_FRONT 0.1
#define BRAKE_REAR 1.3
#define WHEELBASE (1.6 + 2.3)
#define GRIP 0.64 /* m/s^2 of lateral acceleration */

typedef struct steer_force_state {
  double steer, force, brake;
} steer_force_state;

/* MORSE's doc strings, byte for byte. */
static const morsim__field steer_force_fields[] = {
    MORSIM__F(steer_force_state, steer, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "Angle of the wheels with respect to the vehicle                      (in "
                     "radian)"),
    MORSIM__F(steer_force_state, force, MORSIM__F_DOUBLE, .unit = "N",
              .doc = "The force applied to the traction wheels.                        A negative "
                     "force will make the vehicle move forward.                        A positive "
                     "force will make it go backwards."),
    MORSIM__F(steer_force_state, brake, MORSIM__F_DOUBLE, .unit = "N",
              .doc = "The force applied to the brake.                       It opposes to the "
                     "force."),
};

static int steer_force_init(morsim__object *self, morsim__ctx *ctx) {
  if (self->robot && self->robot->type == &morsim__type_hummer) return 0;
  morsim__ctx_log(ctx, MORSIM_LOG_ERROR,
                  "%s: SteerForce drives the wheels of a Hummer (its vehicle); %s is a %s, which "
                  "has none (use MotionVW, or a Hummer)",
                  self->name, self->robot ? self->robot->name : "(no robot)",
                  self->robot ? self->robot->type->name : "(none)");
  return MORSIM_EINVAL;
}

static void steer_force_tick(morsim__object *self, morsim__ctx *ctx) {
  steer_force_state *s = MORSIM__STATE(self, steer_force_state);
  morsim__object *robot = self->robot;
  if (!robot || !robot->body) return;
  double dt = self->frequency > 0 ? 1.0 / self->frequency : ctx->dt;
  double mass = morsim__body_mass(robot->body);
  morsim__xform t;
  morsim__object_world_xform(robot, &t);
  double v[3], w[3], local[3];
  morsim__object_velocity(robot, v, w);
  morsim__rotate_inv(t.R, v, local);
  double u = local[0];
  if (!isfinite(s->force) || !isfinite(s->brake) || !isfinite(s->steer)) return;
  u += dt * (-4.0 * ENGINE_FACTOR * s->force) / mass;
  double damping = robot->type->robot->body.lin_damping;
  if (damping > 0 && damping < 1) u *= pow(1.0 - damping, dt);
  double brake = (2.0 * BRAKE_FRONT + 2.0 * BRAKE_REAR) * fabs(s->brake) / mass;
  u = fabs(u) <= brake ? 0.0 : u - copysign(brake, u);
  double steer = fmax(-1.5, fmin(1.5, s->steer)); /* short of a right angle */
  double yaw_rate = u * tan(steer) / WHEELBASE;
  if (fabs(u) > 0 && fabs(yaw_rate) > GRIP / fabs(u)) yaw_rate = copysign(GRIP / fabs(u), yaw_rate);
  const double lin[3] = {u, 0.0, 0.0}, ang[3] = {0.0, 0.0, yaw_rate};
  morsim__robot_apply_speed(self, ctx, lin, ang);
}

const morsim__type morsim__type_steer_force = {
    .name = "SteerForce",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(steer_force_state),
    MORSIM__FIELDS(steer_force_fields),
    .frequency = 60.0,
    .init = steer_force_init,
    .tick = steer_force_tick,
};
