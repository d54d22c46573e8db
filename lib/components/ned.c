/* MORSE's 'NED' modifier (src/morse/modifiers/ned.py): the world's east,
 * north, up to north, east, down and back. On what Pose and GPS measure,
 * and on the goal of Destination, Waypoint and Teleport, x and y are
 * swapped and z negated (CoordinatesToNED / CoordinatesFromNED, the same
 * map both ways); on a Gyroscope's and an Orientation's yaw, pitch, roll,
 * MORSE's AnglesToNED (yaw <- roll, pitch <- -pitch, roll <- pi/2 - yaw)
 * and AnglesFromNED (its inverse), with MORSE's names, which are not the
 * axes' (MORSE's mapping, kept as it is: a yaw of 0 reads roll pi/2). */
#include <math.h>

#include "components/coord_modifier.h"

static int xyz_init(void *state, const morsim__object *o, morsim__buf *err) {
  (void)err;
  morsim__coord_resolve(state, o, morsim__coord_xyz);
  return 0;
}

static int ypr_init(void *state, const morsim__object *o, morsim__buf *err) {
  (void)err;
  morsim__coord_resolve(state, o, morsim__coord_ypr);
  return 0;
}

static void coordinates_ned(morsim__object *o, void *state, const morsim__ctx *ctx) {
  (void)ctx;
  double v[3];
  if (!morsim__coord_get(o, state, v)) return;
  double out[3] = {v[1], v[0], -v[2]};
  morsim__coord_set(o, state, out);
}

/* v = {yaw, pitch, roll} */
static void angles_to_ned(morsim__object *o, void *state, const morsim__ctx *ctx) {
  (void)ctx;
  double v[3];
  if (!morsim__coord_get(o, state, v)) return;
  double out[3] = {v[2], -v[1], M_PI / 2 - v[0]};
  morsim__coord_set(o, state, out);
}

static void angles_from_ned(morsim__object *o, void *state, const morsim__ctx *ctx) {
  (void)ctx;
  double v[3];
  if (!morsim__coord_get(o, state, v)) return;
  double out[3] = {M_PI / 2 - v[2], -v[1], v[0]};
  morsim__coord_set(o, state, out);
}

const morsim__modifier morsim__modifier_ned_to = {
    .name = "NED",
    .morse_class = "morse.modifiers.ned.CoordinatesToNED",
    .doc = "x, y, z from east, north, up to north, east, down (x and y swapped, z negated)",
    .types = MORSIM__COORD_OUTPUT_TYPES,
    .state_size = sizeof(morsim__coord_state),
    .init = xyz_init,
    .apply = coordinates_ned,
};

const morsim__modifier morsim__modifier_ned_from = {
    .name = "NED",
    .morse_class = "morse.modifiers.ned.CoordinatesFromNED",
    .doc = "x, y, z given in north, east, down, converted to east, north, up",
    .types = MORSIM__COORD_INPUT_TYPES,
    .state_size = sizeof(morsim__coord_state),
    .init = xyz_init,
    .apply = coordinates_ned,
};

const morsim__modifier morsim__modifier_ned_angles_to = {
    .name = "NED",
    .morse_class = "morse.modifiers.ned.AnglesToNED",
    .doc = "yaw, pitch, roll to NED (MORSE's AnglesToNED: yaw <- roll, pitch <- -pitch, "
           "roll <- pi/2 - yaw)",
    .types = (const char *const[]){"Gyroscope", NULL},
    .state_size = sizeof(morsim__coord_state),
    .init = ypr_init,
    .apply = angles_to_ned,
};

const morsim__modifier morsim__modifier_ned_angles_from = {
    .name = "NED",
    .morse_class = "morse.modifiers.ned.AnglesFromNED",
    .doc = "yaw, pitch, roll given in NED (MORSE's AnglesFromNED: yaw <- pi/2 - roll, "
           "pitch <- -pitch, roll <- yaw)",
    .types = (const char *const[]){"Orientation", NULL},
    .state_size = sizeof(morsim__coord_state),
    .init = ypr_init,
    .apply = angles_from_ned,
};
