/*
 * What MORSE's coordinate modifiers (src/morse/modifiers/{ned,ecef,
 * geodetic,geocentric,utm}.py) share: the record's x, y, z (or yaw, pitch,
 * roll) resolved when the modifier is attached, and the scene's geodetic
 * frame (components/geo.h), built on the first run, where the context is.
 *
 * The component types follow MORSE's MORSE_MODIFIER_DICT (builder/data.py):
 * outputs of Pose and GPS, inputs of Destination, Waypoint and Teleport.
 * A record without one of the fields (GPS at its raw level has no x, y, z)
 * is left as it is, where MORSE logged a warning.
 */
#ifndef MORSIM_COMPONENTS_COORD_MODIFIER_H
#define MORSIM_COMPONENTS_COORD_MODIFIER_H

#include "components/geo.h"
#include "components/modifier.h"

typedef struct morsim__coord_state {
  const morsim__field *f[3]; /* x, y, z (or yaw, pitch, roll) of the record, or NULL */
  morsim__geo_frame frame;
  int frame_ready;
} morsim__coord_state;

static const char *const morsim__coord_xyz[3] = {"x", "y", "z"};
static const char *const morsim__coord_ypr[3] = {"yaw", "pitch", "roll"};

static inline void morsim__coord_resolve(morsim__coord_state *s, const morsim__object *o,
                                         const char *const keys[3]) {
  for (int i = 0; i < 3; i++) s->f[i] = morsim__record_double_field(o, keys[i]);
}

/* The three values, or 0 when the record lacks one of them. */
static inline int morsim__coord_get(morsim__object *o, const morsim__coord_state *s, double v[3]) {
  for (int i = 0; i < 3; i++) {
    if (!s->f[i]) return 0;
    v[i] = *morsim__record_double(o, s->f[i]);
  }
  return 1;
}

static inline void morsim__coord_set(morsim__object *o, const morsim__coord_state *s,
                                     const double v[3]) {
  for (int i = 0; i < 3; i++) *morsim__record_double(o, s->f[i]) = v[i];
}

/* The scene's frame, built once; without a geodetic origin the default
 * origin, said once in the log (MORSE's converter was None: it crashed). */
static inline const morsim__geo_frame *morsim__coord_frame(morsim__coord_state *s,
                                                           const morsim__object *o,
                                                           const char *modifier,
                                                           const morsim__ctx *ctx) {
  if (!s->frame_ready) {
    s->frame_ready = 1;
    if (!morsim__ctx_geo_frame(ctx, &s->frame))
      morsim__ctx_log(ctx, MORSIM_LOG_WARNING,
                      "%s: the environment has no longitude and latitude; the %s modifier uses "
                      "the default origin (longitude %g, latitude %g, altitude %g)",
                      o->name, modifier, MORSIM__GEO_DEFAULT_LONGITUDE,
                      MORSIM__GEO_DEFAULT_LATITUDE, MORSIM__GEO_DEFAULT_ALTITUDE);
  }
  return &s->frame;
}

/* Builds the two tables of a modifier whose output and input directions
 * are functions to_fn / from_fn over morsim__coord_state: `id_to` for Pose
 * and GPS, `id_from` for the actuators. */
#define MORSIM__COORD_OUTPUT_TYPES \
  (const char *const[]) { "Pose", "GPS", NULL }
#define MORSIM__COORD_INPUT_TYPES \
  (const char *const[]) { "Destination", "Waypoint", "Teleport", NULL }

#endif
