/* MORSE's 'geodetic' modifier (src/morse/modifiers/geodetic.py): x, y, z
 * from the world to geodetic: longitude (deg), latitude (deg), height (m)
 * on what Pose and GPS measure (CoordinatesToGeodetic), and back to the
 * world on the goal of Destination, Waypoint and Teleport
 * (CoordinatesFromGeodetic), through the scene's geodetic frame
 * (components/geo.h: GeographicLib, the environment's longitude, latitude,
 * altitude and angle_against_north; without them the default origin, where
 * MORSE crashed).
 */
#include "components/coord_modifier.h"

static int xyz_init(void *state, const morsim__object *o, morsim__buf *err) {
  (void)err;
  morsim__coord_resolve(state, o, morsim__coord_xyz);
  return 0;
}

static void to_geodetic(morsim__object *o, void *state, const morsim__ctx *ctx) {
  double v[3], out[3];
  if (!morsim__coord_get(o, state, v)) return;
  morsim__geo_world_to_geodetic(morsim__coord_frame(state, o, "geodetic", ctx), v, out);
  morsim__coord_set(o, state, out);
}

static void from_geodetic(morsim__object *o, void *state, const morsim__ctx *ctx) {
  double v[3], out[3];
  if (!morsim__coord_get(o, state, v)) return;
  morsim__geo_geodetic_to_world(morsim__coord_frame(state, o, "geodetic", ctx), v, out);
  morsim__coord_set(o, state, out);
}

const morsim__modifier morsim__modifier_geodetic_to = {
    .name = "geodetic",
    .morse_class = "morse.modifiers.geodetic.CoordinatesToGeodetic",
    .doc = "x, y, z from the world to geodetic: longitude (deg), latitude (deg), height (m)",
    .types = MORSIM__COORD_OUTPUT_TYPES,
    .state_size = sizeof(morsim__coord_state),
    .init = xyz_init,
    .apply = to_geodetic,
};

const morsim__modifier morsim__modifier_geodetic_from = {
    .name = "geodetic",
    .morse_class = "morse.modifiers.geodetic.CoordinatesFromGeodetic",
    .doc = "x, y, z given as longitude (deg), latitude (deg), height (m), converted to the world",
    .types = MORSIM__COORD_INPUT_TYPES,
    .state_size = sizeof(morsim__coord_state),
    .init = xyz_init,
    .apply = from_geodetic,
};
