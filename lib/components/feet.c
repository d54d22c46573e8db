/* MORSE's 'feet' modifier (src/morse/modifiers/feet.py): x, y and z
 * scaled, metres to feet on what a Pose or a GPS measures (MeterToFeet), feet to
 * metres on the goal a Waypoint, a Destination or a Teleport is sent
 * (FeetToMeter). One name, a table per direction, as MORSE's
 * MORSE_MODIFIER_DICT has a class per component. */
#include "components/modifier.h"

#define FEET_PER_METRE 3.2808399 /* MORSE's coefficient */

typedef struct feet_state {
  const morsim__field *axis[3]; /* x, y, z of the record, or NULL */
} feet_state;

static int feet_init(void *state, const morsim__object *o, morsim__buf *err) {
  (void)err;
  feet_state *s = state;
  static const char *const keys[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; i++) s->axis[i] = morsim__record_double_field(o, keys[i]);
  return 0;
}

static void scale(morsim__object *o, const feet_state *s, double k) {
  for (int i = 0; i < 3; i++)
    if (s->axis[i]) *morsim__record_double(o, s->axis[i]) *= k;
}

static void meter_to_feet(morsim__object *o, void *state, const morsim__ctx *ctx) {
  (void)ctx;
  scale(o, state, FEET_PER_METRE);
}

static void feet_to_meter(morsim__object *o, void *state, const morsim__ctx *ctx) {
  (void)ctx;
  scale(o, state, 1 / FEET_PER_METRE);
}

static const char *const sensor_types[] = {"Pose", "GPS", NULL};
static const char *const actuator_types[] = {"Waypoint", "Destination", "Teleport", NULL};

const morsim__modifier morsim__modifier_meter_to_feet = {
    .name = "feet",
    .morse_class = "morse.modifiers.feet.MeterToFeet",
    .doc = "x, y and z converted from metres to feet",
    .types = sensor_types,
    .state_size = sizeof(feet_state),
    .init = feet_init,
    .apply = meter_to_feet,
};

const morsim__modifier morsim__modifier_feet_to_meter = {
    .name = "feet",
    .morse_class = "morse.modifiers.feet.FeetToMeter",
    .doc = "x, y and z given in feet, converted to metres",
    .types = actuator_types,
    .state_size = sizeof(feet_state),
    .init = feet_init,
    .apply = feet_to_meter,
};
