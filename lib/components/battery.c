/* Battery (reference §4.1, MORSE's sensors/battery.py): a charge in
 * percent that falls by DischargingRate per second of robot time, and
 * rises at that rate while the sensor is inside a zone of type
 * "Charging" (world/passive.h, asked through the ctx's zones hook),
 * clamped to [0, 100]; `status` is "Discharging" outside such a zone
 * ("Discharging" still at 0 %), "Charging" inside one and "Charged" once
 * it is full there. Independent of what the robot does, as MORSE's. */
#include "components/component.h"

typedef struct battery_state {
  double charge;
  char status[16];
  double rate;
  double last_t; /* robot time of the previous reading (not a field) */
} battery_state;

static const morsim__field battery_fields[] = {
    MORSIM__F(battery_state, charge, MORSIM__F_DOUBLE, .def = 100.0, .unit = "%",
              .doc = "Initial battery level, in percent"),
    MORSIM__F(battery_state, status, MORSIM__F_STRING, .def_str = "Charged",
              .doc = "Charging Status"),
};

static const morsim__field battery_props[] = {
    MORSIM__P(battery_state, rate, "DischargingRate", MORSIM__F_DOUBLE, .def = 0.05,
              .unit = "%/s", .attr = "_discharging_rate",
              .doc = "Battery discharging rate, in percent per seconds"),
};

static int battery_init(morsim__object *self, morsim__ctx *ctx) {
  MORSIM__STATE(self, battery_state)->last_t = ctx->now;
  return 0;
}

static void set_status(battery_state *s, const char *status) {
  size_t i = 0;
  for (; status[i] && i + 1 < sizeof s->status; i++) s->status[i] = status[i];
  s->status[i] = '\0';
}

static void battery_tick(morsim__object *self, morsim__ctx *ctx) {
  battery_state *s = MORSIM__STATE(self, battery_state);
  double dt = ctx->now - s->last_t;
  s->last_t = ctx->now;
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  double charge = s->charge;
  if (morsim__ctx_zones_at(ctx, t.p, "Charging") > 0) {
    charge += dt * s->rate;
    set_status(s, "Charging");
    if (charge > 100.0) {
      charge = 100.0;
      set_status(s, "Charged");
    }
  } else {
    charge -= dt * s->rate;
    set_status(s, "Discharging");
    if (charge < 0.0) charge = 0.0;
  }
  s->charge = charge;
}

const morsim__type morsim__type_battery = {
    .name = "Battery",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(battery_state),
    MORSIM__FIELDS(battery_fields),
    MORSIM__PROPS(battery_props),
    .frequency = 60.0,
    .init = battery_init,
    .tick = battery_tick,
};
