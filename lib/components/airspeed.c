/* Airspeed: the differential pressure of a pitot tube along the sensor's
 * x axis (reference 4.1, MORSE's sensors/airspeed.py):
 * diff_pressure = 0.5 * 1.225 * vx^2, with vx the sensor point's speed
 * along its own x, by MORSE's ComputationMode (kinematics.h). As MORSE's,
 * only right below Mach 1, in still air.
 *
 * Where morsim departs from MORSE (doc/compatibility.md): vx is along the
 * sensor's x in both modes (MORSE's Position mode took the world frame's x
 * of the velocity), and the velocity is the sensor point's (MORSE's
 * Velocity mode took the robot origin's). */
#include "components/kinematics.h"

#define AIR_DENSITY 1.225 /* kg / m^3 */

typedef struct airspeed_state {
  double diff_pressure;
  char computation_mode[MORSIM__KIN_MODE_SIZE];
  morsim__kin kin;
} airspeed_state;

static const morsim__field airspeed_fields[] = {
    MORSIM__F(airspeed_state, diff_pressure, MORSIM__F_DOUBLE, .unit = "Pa",
              .doc = "Diff pressure in Pa"),
};

static const morsim__field airspeed_props[] = {
    MORSIM__KIN_MODE_PROP(airspeed_state, computation_mode),
};

static int airspeed_init(morsim__object *self, morsim__ctx *ctx) {
  airspeed_state *s = MORSIM__STATE(self, airspeed_state);
  morsim__kin_start(&s->kin, self, ctx, s->computation_mode);
  return 0;
}

static void airspeed_tick(morsim__object *self, morsim__ctx *ctx) {
  airspeed_state *s = MORSIM__STATE(self, airspeed_state);
  morsim__kin_sample k;
  if (morsim__kin_update(&s->kin, self, ctx, s->computation_mode, &k) != 0) return;
  if (!k.has_vel) return;
  double v[3];
  morsim__rotate_inv(k.pose.R, k.v, v);
  s->diff_pressure = 0.5 * AIR_DENSITY * v[0] * v[0];
}

const morsim__type morsim__type_airspeed = {
    .name = "Airspeed",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(airspeed_state),
    MORSIM__FIELDS(airspeed_fields),
    MORSIM__PROPS(airspeed_props),
    .frequency = 60.0,
    .init = airspeed_init,
    .tick = airspeed_tick,
};
