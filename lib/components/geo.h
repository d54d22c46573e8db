/*
 * The scene's geodetic frame as components use it (GPS, the coordinate
 * modifiers, and any sensor that needs where the scene is on Earth):
 * MORSE's CoordinateConverter.instance() built from the context's
 * environment properties, through lib/cxx/geodesy.h.
 *
 * MORSE read longitude, latitude, altitude and angle_against_north from
 * Blender game properties, which hold single-precision floats: its origin
 * was the float nearest to what the script gave (longitude 43.6 was
 * 43.59999847, 0.17 m west at the equator), and its published numbers
 * (the ECEF and geodetic modifiers' tests) are computed from that origin.
 * morsim rounds them the same way, so those numbers come out the same.
 *
 * Without longitude and latitude in the environment, MORSE's converter
 * was None and the first use crashed; here the frame is the documented
 * default origin (MORSIM__GEO_DEFAULT_*, cxx/geodesy.h) and the function
 * says so by returning 0.
 */
#ifndef MORSIM_COMPONENTS_GEO_H
#define MORSIM_COMPONENTS_GEO_H

#include <cjson/cJSON.h>
#include <math.h>

#include "components/component.h"
#include "cxx/geodesy.h"

/* Fills `f` from the context's environment: 1 with the scene's origin, 0
 * with the default origin (the scene gave no longitude and latitude). */
static inline int morsim__ctx_geo_frame(const morsim__ctx *ctx, morsim__geo_frame *f) {
  const morsim__geo_origin *g = ctx ? ctx->geo : NULL;
  if (!g || !g->set) {
    morsim__geo_frame_init(f, MORSIM__GEO_DEFAULT_LONGITUDE, MORSIM__GEO_DEFAULT_LATITUDE,
                           MORSIM__GEO_DEFAULT_ALTITUDE, NAN);
    return 0;
  }
  const cJSON *angle =
      ctx->env ? cJSON_GetObjectItemCaseSensitive(ctx->env, "angle_against_north") : NULL;
  morsim__geo_frame_init(f, (double)(float)g->longitude, (double)(float)g->latitude,
                         (double)(float)g->altitude,
                         cJSON_IsNumber(angle) ? (double)(float)g->angle_against_north : NAN);
  return 1;
}

#endif
