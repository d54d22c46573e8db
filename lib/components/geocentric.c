/* MORSE's 'geocentric' modifier (src/morse/modifiers/geocentric.py): x, y,
 * z from the world to geocentric: longitude (deg), geocentric latitude
 * (deg), radius (m) on what Pose and GPS measure (CoordinatesToGeocentric),
 * and back to the world on the goal of Destination, Waypoint and Teleport
 * (CoordinatesFromGeocentric), through the scene's geodetic frame
 * (components/geo.h: GeographicLib, the environment's longitude, latitude,
 * altitude and angle_against_north; without them the default origin, where
 * MORSE crashed). MORSE's input direction turned the LTP the wrong way
 * (blender_to_ltp where it meant ltp_to_blender), which only mattered with
 * an angle_against_north: here it is the exact inverse of the output
 * direction.
 */
#include "components/coord_modifier.h"

static int xyz_init(void *state, const morsim__object *o, morsim__buf *err) {
  (void)err;
  morsim__coord_resolve(state, o, morsim__coord_xyz);
  return 0;
}

static void to_geocentric(morsim__object *o, void *state, const morsim__ctx *ctx) {
  double v[3], out[3];
  if (!morsim__coord_get(o, state, v)) return;
  morsim__geo_world_to_geocentric(morsim__coord_frame(state, o, "geocentric", ctx), v, out);
  morsim__coord_set(o, state, out);
}

static void from_geocentric(morsim__object *o, void *state, const morsim__ctx *ctx) {
  double v[3], out[3];
  if (!morsim__coord_get(o, state, v)) return;
  morsim__geo_geocentric_to_world(morsim__coord_frame(state, o, "geocentric", ctx), v, out);
  morsim__coord_set(o, state, out);
}

const morsim__modifier morsim__modifier_geocentric_to = {
    .name = "geocentric",
    .morse_class = "morse.modifiers.geocentric.CoordinatesToGeocentric",
    .doc = "x, y, z from the world to geocentric: longitude (deg), geocentric latitude (deg), radius (m)",
    .types = MORSIM__COORD_OUTPUT_TYPES,
    .state_size = sizeof(morsim__coord_state),
    .init = xyz_init,
    .apply = to_geocentric,
};

const morsim__modifier morsim__modifier_geocentric_from = {
    .name = "geocentric",
    .morse_class = "morse.modifiers.geocentric.CoordinatesFromGeocentric",
    .doc = "x, y, z given as longitude (deg), geocentric latitude (deg), radius (m), converted to the world",
    .types = MORSIM__COORD_INPUT_TYPES,
    .state_size = sizeof(morsim__coord_state),
    .init = xyz_init,
    .apply = from_geocentric,
};
