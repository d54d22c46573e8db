/* GPS (MORSE's sensors/gps.py, reference §4.1): three levels, each the
 * class MORSE instantiated for it.
 *
 *   simple (GPS, the default)  x, y, z: the sensor's world position.
 *   raw (RawGPS)               longitude, latitude (degrees) and altitude
 *                              (m) of the sensor, WGS-84 from the
 *                              environment's origin (components/geo.h,
 *                              GeographicLib), and velocity [east, north,
 *                              up]: the LTP displacement since the previous
 *                              reading over the time between them ([0, 0, 0]
 *                              on the first).
 *   extended (ExtendedGPS)     raw plus date "DDMMYY" and time "HHMMSS" (UTC)
 *                              of the simulation's clock (MORSE's
 *                              time.gmtime of the simulated time: the Unix
 *                              time at start plus the simulated seconds, or
 *                              1 January 1970 plus them with relative time),
 *                              and heading: the sensor's yaw against
 *                              geographic north, clockwise, in degrees
 *                              [0, 360), or Infinity while the east and north
 *                              speeds are both below 1e-6 m/s (not
 *                              observable without motion), as MORSE.
 *
 * Without longitude and latitude in the environment, MORSE's raw and
 * extended levels crashed on the first tick; here they use the default
 * origin (cxx/geodesy.h: longitude 0, latitude 0, altitude 0) and say so in
 * the log at start. MORSE multiplied the displacement by the sensor's
 * frequency; the time between readings is the same when the frequency
 * divides the simulation's rate and right when it does not.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "components/component.h"
#include "components/geo.h"

typedef struct gps_state {
  double x, y, z;
  double longitude, latitude, altitude;
  double velocity[3];
  char date[8], time[8];
  double heading;
  /* not fields */
  morsim__geo_frame frame;
  double prev_ltp[3], prev_t;
  int has_prev;
} gps_state;

#define SIMPLE MORSIM__LEVELS("simple")
#define RAW MORSIM__LEVELS("raw", "extended")
#define EXTENDED MORSIM__LEVELS("extended")

/* MORSE's date and time default to the integer 0 until the first reading. */
static void encode_int_until_set(morsim__jw *jw, const morsim__field *f, const void *base) {
  const char *s = (const char *)base + f->offset;
  if (s[0] == '\0')
    morsim__jw_int(jw, 0);
  else
    morsim__jw_string(jw, s);
}

static const morsim__field gps_fields[] = {
    MORSIM__F(gps_state, x, MORSIM__F_DOUBLE, SIMPLE, .unit = "m",
              .doc = "x coordinate of the sensor, in world coordinate, in meter"),
    MORSIM__F(gps_state, y, MORSIM__F_DOUBLE, SIMPLE, .unit = "m",
              .doc = "y coordinate of the sensor, in world coordinate, in meter"),
    MORSIM__F(gps_state, z, MORSIM__F_DOUBLE, SIMPLE, .unit = "m",
              .doc = "z coordinate of the sensor, in world coordinate, in meter"),
    MORSIM__F(gps_state, longitude, MORSIM__F_DOUBLE, RAW, .unit = "deg",
              .doc = "longitude in degree [-180\xc2\xb0,180] or [0\xc2\xb0,360\xc2\xb0]"),
    MORSIM__F(gps_state, latitude, MORSIM__F_DOUBLE, RAW, .unit = "deg",
              .doc = "latitude in degree [-90\xc2\xb0,90\xc2\xb0]"),
    MORSIM__F(gps_state, altitude, MORSIM__F_DOUBLE, RAW, .unit = "m",
              .doc = "altitude in m a.s.l."),
    MORSIM__F(gps_state, velocity, MORSIM__F_VEC3, RAW, .unit = "m/s",
              .doc = "Instantaneous speed along East, North, Up in meter sec^-1"),
    MORSIM__F(gps_state, date, MORSIM__F_STRING, EXTENDED, .def_str = "",
              .encode = encode_int_until_set, .doc = "current date in DDMMYY-format"),
    MORSIM__F(gps_state, time, MORSIM__F_STRING, EXTENDED, .def_str = "",
              .encode = encode_int_until_set, .doc = "current time in HHMMSS-format"),
    MORSIM__F(gps_state, heading, MORSIM__F_DOUBLE, EXTENDED, .unit = "deg",
              .doc = "heading in degrees [0\xc2\xb0,360\xc2\xb0] to geographic north"),
};

static const char *const gps_levels[] = {"simple", "raw", "extended", NULL};
static const char *const gps_level_classes[] = {"GPS", "RawGPS", "ExtendedGPS", NULL};

static const char *level_of(const morsim__object *self) {
  return self->level ? self->level : gps_levels[0];
}

static int gps_init(morsim__object *self, morsim__ctx *ctx) {
  gps_state *s = MORSIM__STATE(self, gps_state);
  int scene_origin = morsim__ctx_geo_frame(ctx, &s->frame);
  if (!scene_origin && strcmp(level_of(self), "simple") != 0)
    morsim__ctx_log(ctx, MORSIM_LOG_WARNING,
                    "%s: the environment has no longitude and latitude; the %s GPS uses the "
                    "default origin (longitude %g, latitude %g, altitude %g)",
                    self->name, level_of(self), MORSIM__GEO_DEFAULT_LONGITUDE,
                    MORSIM__GEO_DEFAULT_LATITUDE, MORSIM__GEO_DEFAULT_ALTITUDE);
  s->has_prev = 0;
  return 0;
}

static void gps_tick(morsim__object *self, morsim__ctx *ctx) {
  gps_state *s = MORSIM__STATE(self, gps_state);
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  const char *level = level_of(self);
  if (strcmp(level, "simple") == 0) {
    s->x = t.p[0];
    s->y = t.p[1];
    s->z = t.p[2];
    return;
  }
  double ltp[3], geo[3];
  morsim__geo_world_to_ltp(&s->frame, t.p, ltp);
  double dt = ctx->now - s->prev_t;
  if (s->has_prev && dt > 0)
    for (int i = 0; i < 3; i++) s->velocity[i] = (ltp[i] - s->prev_ltp[i]) / dt;
  memcpy(s->prev_ltp, ltp, sizeof ltp);
  s->prev_t = ctx->now;
  s->has_prev = 1;
  morsim__geo_world_to_geodetic(&s->frame, t.p, geo);
  s->longitude = geo[0];
  s->latitude = geo[1];
  s->altitude = geo[2];
  if (strcmp(level, "extended") != 0) return;

  time_t secs = (time_t)floor(ctx->now);
  struct tm tm;
  if (gmtime_r(&secs, &tm)) { /* MORSE's strftime("%d%m%y"), ("%H%M%S") */
    if (strftime(s->date, sizeof s->date, "%d%m%y", &tm) == 0) s->date[0] = '\0';
    if (strftime(s->time, sizeof s->time, "%H%M%S", &tm) == 0) s->time[0] = '\0';
  }
  if (fabs(s->velocity[0]) < 1e-6 && fabs(s->velocity[1]) < 1e-6) {
    s->heading = INFINITY;
  } else {
    double roll, pitch, yaw;
    morsim__xform_to_euler(&t, &roll, &pitch, &yaw);
    s->heading = morsim__geo_heading(&s->frame, yaw) * 180.0 / M_PI;
    if (s->heading >= 360.0) s->heading = 0.0; /* the rounding of a heading just below 2 pi */
  }
}

const morsim__type morsim__type_gps = {
    .name = "GPS",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(gps_state),
    MORSIM__FIELDS(gps_fields),
    .frequency = 60.0,
    .levels = gps_levels,
    .level_classes = gps_level_classes,
    .init = gps_init,
    .tick = gps_tick,
};
