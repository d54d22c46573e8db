/* RadarAltimeter: the distance to what lies below the sensor (MORSE
 * sensors/radar_altimeter.py; reference §4.1).
 *
 * One ray from the sensor's origin towards world -Z (whatever the sensor's
 * attitude), through everything but the sensor's own robot, up to
 * MaxRange metres: `z` is the distance to the hit, or +infinity when
 * nothing is hit (written as MORSE's json.dumps wrote float('inf'): the
 * token Infinity). A MaxRange that is not positive sees nothing.
 */
#include <math.h>

#include "components/component.h"

typedef struct radar_altimeter_state {
  double z;
  /* properties */
  double max_range;
} radar_altimeter_state;

static const morsim__field radar_altimeter_fields[] = {
    MORSIM__F(radar_altimeter_state, z, MORSIM__F_DOUBLE, .unit = "m",
              .doc = "Distance to \"ground\""),
};

static const morsim__field radar_altimeter_props[] = {
    MORSIM__P(radar_altimeter_state, max_range, "MaxRange", MORSIM__F_DOUBLE, .def = 30.0,
              .unit = "m", .attr = "_max_range",
              .doc = "Maximum distance to which ground is detected.If nothing is detected, "
                     "return +infinity"),
};

/* The longest ray the scene queries cast (query.c: four times the world's
 * extent). */
#define RADAR_CAST_MAX (4.0 * MORSIM__WORLD_LIMIT)

static void radar_altimeter_tick(morsim__object *self, morsim__ctx *ctx) {
  radar_altimeter_state *s = MORSIM__STATE(self, radar_altimeter_state);
  s->z = INFINITY;
  if (!ctx->scene || !(s->max_range > 0)) return;
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  static const double down[3] = {0.0, 0.0, -1.0};
  void *ignore[1] = {self->robot ? (void *)morsim__object_entity(self->robot) : NULL};
  morsim__query_filter filter = {ignore, ignore[0] ? 1 : 0};
  double cast = s->max_range < RADAR_CAST_MAX ? s->max_range : RADAR_CAST_MAX;
  morsim__ray_hit hit;
  if (morsim__query_ray(ctx->scene, t.p, down, cast, &filter, &hit) == 1) s->z = hit.distance;
}

const morsim__type morsim__type_radar_altimeter = {
    .name = "RadarAltimeter",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(radar_altimeter_state),
    MORSIM__FIELDS(radar_altimeter_fields),
    MORSIM__PROPS(radar_altimeter_props),
    .frequency = 60.0,
    .tick = radar_altimeter_tick,
};
