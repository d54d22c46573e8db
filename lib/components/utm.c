/* MORSE's 'UTM' modifier (src/morse/modifiers/utm.py): on what Pose and GPS
 * measure (CoordinatesToUTM) x, y, z plus the offset of the world's origin
 * in UTM, x_offset, y_offset, z_offset; on the goal of Destination and
 * Waypoint (CoordinatesFromUTM; and Teleport's, which MORSE's table left
 * out) minus them.
 *
 * Each offset is looked up as MORSE's AbstractModifier.parameter did: the
 * alter() keyword, then the environment property UTMXOffset (UTMYOffset,
 * UTMZOffset), then the environment property of the keyword's name, then
 * 0. A number or a text holding one, as MORSE's float() took (its
 * documentation passes offsets beyond 10 km as strings, because of
 * Blender).
 *
 * When no offset is given anywhere and the scene has a geodetic origin
 * (longitude, latitude), MORSE's offsets were all 0 and the modifier did
 * nothing; morsim then projects instead (GeographicLib's UTMUPS): x, y are
 * the easting and northing of the point in the UTM zone of the origin (the
 * standard zone, or the `zone` parameter), northings in the origin's
 * hemisphere's convention, and z its height above the ellipsoid. The zone
 * is said in the log when the modifier first runs.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "components/coord_modifier.h"

typedef struct utm_state {
  double offset[3]; /* parameters */
  long long zone;
  int given[3];     /* by alter() */
  morsim__coord_state c;
  int ready, project, northp;
} utm_state;

static const morsim__field utm_params[] = {
    {.name = "x_offset", .type = MORSIM__F_DOUBLE, .offset = offsetof(utm_state, offset[0]),
     .attr = "_x_offset", .unit = "m", .doc = "UTM X Offset"},
    {.name = "y_offset", .type = MORSIM__F_DOUBLE, .offset = offsetof(utm_state, offset[1]),
     .attr = "_y_offset", .unit = "m", .doc = "UTM Y Offset"},
    {.name = "z_offset", .type = MORSIM__F_DOUBLE, .offset = offsetof(utm_state, offset[2]),
     .attr = "_z_offset", .unit = "m", .doc = "UTM Z Offset"},
    {.name = "zone", .type = MORSIM__F_INT, .offset = offsetof(utm_state, zone), .min = 0,
     .max = 60,
     .doc = "morsim: the UTM zone (1-60) of the projection used when no offset is given and the "
            "scene has a geodetic origin; 0 (the default): the origin's standard zone"},
};

static const char *const env_names[3] = {"UTMXOffset", "UTMYOffset", "UTMZOffset"};

/* A number, or a text that is one entirely (MORSE's float()). */
static int number_of(const cJSON *v, double *out) {
  if (cJSON_IsNumber(v) && isfinite(v->valuedouble)) {
    *out = v->valuedouble;
    return 1;
  }
  if (cJSON_IsString(v) && v->valuestring[0]) {
    char *end = NULL;
    double d = strtod(v->valuestring, &end);
    while (end && (*end == ' ' || *end == '\t')) end++;
    if (end && *end == '\0' && isfinite(d)) {
      *out = d;
      return 1;
    }
  }
  return 0;
}

static int axis_of(const morsim__field *f) {
  for (int i = 0; i < 3; i++)
    if (f == &utm_params[i]) return i;
  return -1;
}

static int utm_take(void *state, const morsim__field *f, const cJSON *v, morsim__buf *err) {
  utm_state *s = state;
  int i = axis_of(f);
  if (i < 0) return 0;
  double d;
  if (cJSON_IsString(v)) {
    if (!number_of(v, &d)) {
      morsim__buf_printf(err, "parameter %s of modifier UTM must be a float, not '%s'", f->name,
                         v->valuestring);
      return MORSIM_EINVAL;
    }
    s->offset[i] = d;
    s->given[i] = 1;
    return 1;
  }
  s->given[i] = 1; /* the generic rules take (or refuse) the number */
  return 0;
}

static int utm_init(void *state, const morsim__object *o, morsim__buf *err) {
  (void)err;
  utm_state *s = state;
  morsim__coord_resolve(&s->c, o, morsim__coord_xyz);
  return 0;
}

/* MORSE's parameter(arg, prop, default) for the offsets alter() left out,
 * and whether to project. */
static void resolve(utm_state *s, const morsim__object *o, const morsim__ctx *ctx) {
  s->ready = 1;
  int any = 0;
  for (int i = 0; i < 3; i++) {
    if (!s->given[i] && ctx->env) {
      double d;
      if (number_of(cJSON_GetObjectItemCaseSensitive(ctx->env, env_names[i]), &d) ||
          number_of(cJSON_GetObjectItemCaseSensitive(ctx->env, utm_params[i].name), &d)) {
        s->offset[i] = d;
        s->given[i] = 1;
      }
    }
    any |= s->given[i];
  }
  if (any || !ctx->geo || !ctx->geo->set) {
    morsim__ctx_log(ctx, MORSIM_LOG_INFO, "%s: UTM reference point is (%.17g,%.17g,%.17g)",
                    o->name, s->offset[0], s->offset[1], s->offset[2]);
    return;
  }
  morsim__ctx_geo_frame(ctx, &s->c.frame);
  s->c.frame_ready = 1;
  int zone = s->zone ? (int)s->zone
                     : morsim__geo_utm_zone(s->c.frame.longitude, s->c.frame.latitude);
  double e, n;
  if (zone < 0 || morsim__geo_utm_forward(s->c.frame.longitude, s->c.frame.latitude, zone,
                                          &s->northp, &e, &n) < 0) {
    morsim__ctx_log(ctx, MORSIM_LOG_WARNING,
                    "%s: the geodetic origin cannot be projected in UTM zone %d: the UTM "
                    "modifier's offsets are 0",
                    o->name, zone);
    return;
  }
  s->zone = zone;
  s->project = 1;
  morsim__ctx_log(ctx, MORSIM_LOG_INFO,
                  "%s: UTM zone %d%s (GeographicLib's projection of the geodetic origin: "
                  "easting %.3f, northing %.3f)",
                  o->name, zone, s->northp ? "N" : "S", e, n);
}

static void to_utm(morsim__object *o, void *state, const morsim__ctx *ctx) {
  utm_state *s = state;
  double v[3];
  if (!morsim__coord_get(o, &s->c, v)) return;
  if (!s->ready) resolve(s, o, ctx);
  if (s->project) {
    double g[3], e, n;
    int np;
    morsim__geo_world_to_geodetic(&s->c.frame, v, g);
    if (morsim__geo_utm_forward(g[0], g[1], (int)s->zone, &np, &e, &n) < 0) return;
    double out[3] = {e, n + (np - s->northp) * 1e7, g[2]};
    morsim__coord_set(o, &s->c, out);
    return;
  }
  for (int i = 0; i < 3; i++) v[i] += s->offset[i];
  morsim__coord_set(o, &s->c, v);
}

static void from_utm(morsim__object *o, void *state, const morsim__ctx *ctx) {
  utm_state *s = state;
  double v[3];
  if (!morsim__coord_get(o, &s->c, v)) return;
  if (!s->ready) resolve(s, o, ctx);
  if (s->project) {
    double g[3] = {0, 0, v[2]}, out[3];
    if (morsim__geo_utm_reverse((int)s->zone, s->northp, v[0], v[1], &g[0], &g[1]) < 0) return;
    morsim__geo_geodetic_to_world(&s->c.frame, g, out);
    morsim__coord_set(o, &s->c, out);
    return;
  }
  for (int i = 0; i < 3; i++) v[i] -= s->offset[i];
  morsim__coord_set(o, &s->c, v);
}

const morsim__modifier morsim__modifier_utm_to = {
    .name = "UTM",
    .morse_class = "morse.modifiers.utm.CoordinatesToUTM",
    .doc = "x, y, z plus the UTM offsets of the world's origin (or, with none given and a "
           "geodetic origin, GeographicLib's UTM easting, northing and height)",
    .types = MORSIM__COORD_OUTPUT_TYPES,
    .state_size = sizeof(utm_state),
    MORSIM__PARAMS(utm_params),
    .take_param = utm_take,
    .init = utm_init,
    .apply = to_utm,
};

const morsim__modifier morsim__modifier_utm_from = {
    .name = "UTM",
    .morse_class = "morse.modifiers.utm.CoordinatesFromUTM",
    .doc = "x, y, z given in UTM, converted to the world (the offsets subtracted, or "
           "GeographicLib's inverse projection)",
    .types = MORSIM__COORD_INPUT_TYPES,
    .state_size = sizeof(utm_state),
    MORSIM__PARAMS(utm_params),
    .take_param = utm_take,
    .init = utm_init,
    .apply = from_utm,
};
