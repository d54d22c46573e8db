/* Barometer: the atmospheric pressure at the sensor by the International
 * Standard Atmosphere (reference 4.1, MORSE's sensors/barometer.py):
 *
 *     p = ReferencePressure * (1 - L dz / T0) ^ (g M / (R L))
 *
 * with dz the sensor's height above its height at init, L = 0.0065 K/m,
 * T0 = 288.15 K, M = 0.0289644 kg/mol, R = 8.31447 J/(mol K) and g the
 * scene's gravity (ctx->gravity). 100 m up: 100129.05 Pa; 1000 m up:
 * 89871.08 Pa. Like MORSE's, only right in the troposphere (below 11 km);
 * from 44.3 km up, where the base turns negative (Python's pow gave MORSE a
 * complex number that could not be sent), the pressure is 0. */
#include <math.h>

#include "components/component.h"

#define BARO_MOLAR_MASS 0.0289644        /* kg / mol */
#define BARO_GAS_CONSTANT 8.31447        /* J / (mol K) */
#define BARO_TEMPERATURE_LAPSE_RATE 0.0065 /* K / m */
#define BARO_SEA_LEVEL_TEMP 288.15       /* K */

typedef struct barometer_state {
  double pressure;
  double ref_p;  /* property */
  double ref_z;  /* the sensor's height at init */
} barometer_state;

static const morsim__field barometer_fields[] = {
    MORSIM__F(barometer_state, pressure, MORSIM__F_DOUBLE, .unit = "Pa", .doc = "Pressure in Pa"),
};

static const morsim__field barometer_props[] = {
    MORSIM__P(barometer_state, ref_p, "ReferencePressure", MORSIM__F_DOUBLE, .def = 101325,
              .unit = "Pa", .attr = "_ref_p", .min = 0, .max = 1e9,
              .doc = "Reference pressue, in Pascal. By default, the standard                   "
                     "pressure at the sea level"),
};

static int barometer_init(morsim__object *self, morsim__ctx *ctx) {
  (void)ctx;
  barometer_state *s = MORSIM__STATE(self, barometer_state);
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  s->ref_z = t.p[2];
  return 0;
}

static void barometer_tick(morsim__object *self, morsim__ctx *ctx) {
  barometer_state *s = MORSIM__STATE(self, barometer_state);
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  double dz = t.p[2] - s->ref_z;
  double inv_exp = ctx->gravity * BARO_MOLAR_MASS / (BARO_GAS_CONSTANT * BARO_TEMPERATURE_LAPSE_RATE);
  double base = 1.0 - BARO_TEMPERATURE_LAPSE_RATE * dz / BARO_SEA_LEVEL_TEMP;
  s->pressure = base > 0.0 ? s->ref_p * pow(base, inv_exp) : 0.0;
}

const morsim__type morsim__type_barometer = {
    .name = "Barometer",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(barometer_state),
    MORSIM__FIELDS(barometer_fields),
    MORSIM__PROPS(barometer_props),
    .frequency = 60.0,
    .init = barometer_init,
    .tick = barometer_tick,
};
