/* QuadrotorDynamicControl: the speeds of a quadrotor's four motors (rad/s)
 * to the force and torque they make (MORSE actuators/
 * quadrotor_dynamic_control.py, after "Backstepping and Sliding-mode
 * Techniques Applied to an Indoor Micro Quadrotor" and "Control of Complex
 * Maneuvers for a Quadrotor UAV using Geometric Methods on SE(3)"): with
 * b the thrust factor, d the drag factor, l the lever and w_i^2 the
 * squared speeds, [thrust, tx, ty, tz] = M [w_1^2 .. w_4^2], where in the
 * '+' configuration M = [[b, b, b, b], [0, -bl, 0, bl], [bl, 0, -bl, 0],
 * [-d, d, -d, d]] and in the 'x' one the arms are turned by 45 degrees.
 * Propellers 1 and 3 turn clockwise, 2 and 4 counter-clockwise. The thrust
 * is along the robot's z, all in the robot's frame, held until the next
 * run. A Configuration other than '+' or 'x' is refused at start (MORSE
 * logged it and then failed on every tick). */
#include <math.h>
#include <string.h>

#include "components/rotorcraft.h"

typedef struct quadrotor_dynamic_control_state {
  MORSIM__LIST(double, 4) engines;
  /* properties */
  double thrust_factor, drag_factor, lever;
  char configuration[8];
  /* internal: the mixing matrix */
  double m[4][4];
} quadrotor_dynamic_control_state;

#define ST quadrotor_dynamic_control_state

static const morsim__field quadrotor_dynamic_control_fields[] = {
    MORSIM__LIST_F(ST, engines, MORSIM__F_NUMBERS, .unit = "rad/s",
                   .doc = "speed of each engines, in rad/s"),
};

/* MORSE's add_property calls for Lever and Configuration gave their doc
 * as the type argument (no type given): get_properties shows that text
 * as the type, and no doc. */
static const morsim__field quadrotor_dynamic_control_props[] = {
    MORSIM__P(ST, thrust_factor, "ThrustFactor", MORSIM__F_DOUBLE, .def = 9.169e-06,
              .unit = "N s^2", .attr = "_thrust_factor", .doc = "thrust factor, in Ns\xc2\xb2"),
    MORSIM__P(ST, drag_factor, "DragFactor", MORSIM__F_DOUBLE, .def = 2.4e-07, .unit = "N m s",
              .attr = "_drag_factor", .doc = "drag factor in Nms"),
    MORSIM__P(ST, lever, "Lever", MORSIM__F_DOUBLE, .def = 0.18, .unit = "m", .attr = "_lever",
              .pytype = "distance between center of             mass and propeller, in m",
              .doc = ""),
    MORSIM__P(ST, configuration, "Configuration", MORSIM__F_STRING, .def_str = "+",
              .attr = "_configuration",
              .pytype = "A character between ['+', 'x'], '+' denoting a configuration where the "
                        "drone X-axis follows the front axle, while 'x' denoting a configuration "
                        "where the X-axis of the drone is between the two front arm of the drone",
              .doc = ""),
};

static int quadrotor_dynamic_control_init(morsim__object *self, morsim__ctx *ctx) {
  ST *s = MORSIM__STATE(self, ST);
  s->engines.n = 4;
  for (int i = 0; i < 4; i++) s->engines.v[i] = 0.0;
  double b = s->thrust_factor, d = s->drag_factor, bl = b * s->lever, q = bl * sqrt(2.0) / 2.0;
  if (strcmp(s->configuration, "+") == 0) {
    const double m[4][4] = {{b, b, b, b}, {0.0, -bl, 0.0, bl}, {bl, 0.0, -bl, 0.0},
                            {-d, d, -d, d}};
    memcpy(s->m, m, sizeof m);
  } else if (strcmp(s->configuration, "x") == 0) {
    const double m[4][4] = {{b, b, b, b}, {q, -q, -q, q}, {-q, -q, q, q}, {-d, d, -d, d}};
    memcpy(s->m, m, sizeof m);
  } else {
    morsim__ctx_log(ctx, MORSIM_LOG_ERROR,
                    "%s: Invalid configuration %s (Configuration is '+' or 'x')", self->name,
                    s->configuration);
    return MORSIM_EINVAL;
  }
  return 0;
}

static void quadrotor_dynamic_control_tick(morsim__object *self, morsim__ctx *ctx) {
  ST *s = MORSIM__STATE(self, ST);
  double sq[4] = {0, 0, 0, 0}, out[4] = {0, 0, 0, 0};
  for (int i = 0; i < s->engines.n && i < 4; i++) sq[i] = s->engines.v[i] * s->engines.v[i];
  for (int r = 0; r < 4; r++)
    for (int c = 0; c < 4; c++) out[r] += s->m[r][c] * sq[c];
  const double force[3] = {0.0, 0.0, out[0]}, torque[3] = {out[1], out[2], out[3]};
  rc_apply_local(self, ctx, force, torque);
}

const morsim__type morsim__type_quadrotor_dynamic_control = {
    .name = "QuadrotorDynamicControl",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(ST),
    MORSIM__FIELDS(quadrotor_dynamic_control_fields),
    MORSIM__PROPS(quadrotor_dynamic_control_props),
    .frequency = 60.0,
    .init = quadrotor_dynamic_control_init,
    .tick = quadrotor_dynamic_control_tick,
};
