/* Magnetometer: the Earth's magnetic field at the sensor (reference 4.1,
 * MORSE's sensors/magnetometer.py), x north, y east, z down in nT, from
 * the World Magnetic Model 2015 that MORSE shipped (WMM.COF), evaluated
 * through GeographicLib (cxx/magnetic.h) at the sensor's geodetic position
 * (magnetometer.h).
 *
 * `date` is the decimal year of the model's time (MORSE's test sets
 * 2015.0). Unset (MORSE's None, which get_properties shows as null) it is
 * today's date at init, as MORSE's datetime.date.today() (in UTC here).
 * Without a geodetic origin the scene sits at the default origin
 * (magnetometer.h) instead of MORSE's crash. */
#include "components/magnetometer.h"

#include <math.h>
#include <string.h>
#include <time.h>

#include "cxx/magnetic.h"

typedef struct magnetometer_state {
  double x, y, z;
  double date; /* property; NaN: MORSE's None (today) */
  double year; /* the date in use, fixed at init */
} magnetometer_state;

static const morsim__field magnetometer_fields[] = {
    MORSIM__F(magnetometer_state, x, MORSIM__F_DOUBLE, .unit = "nT",
              .doc = "Northern component of the magnetic field vector, in nT"),
    MORSIM__F(magnetometer_state, y, MORSIM__F_DOUBLE, .unit = "nT",
              .doc = "Eastern component of the magnetic field vector, in nT"),
    MORSIM__F(magnetometer_state, z, MORSIM__F_DOUBLE, .unit = "nT",
              .doc = "Downward component of the magnetic field vector, in nT"),
};

/* MORSE's None default: null while unset. */
static void date_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  double v;
  memcpy(&v, (const char *)base + f->offset, sizeof v);
  if (isnan(v))
    morsim__jw_null(jw);
  else
    morsim__jw_double(jw, v);
}

static const morsim__field magnetometer_props[] = {
    MORSIM__P(magnetometer_state, date, "date", MORSIM__F_DOUBLE, .def = NAN, .attr = "date",
              .encode = date_write, .min = -1e4, .max = 1e4,
              .doc = "the date used to adjust             for magnetic field. If not precised, "
                     "consider the today             date"),
};

double morsim__magneto_today(void) {
  time_t now = time(NULL);
  struct tm tm;
  memset(&tm, 0, sizeof tm);
  if (now == (time_t)-1 || !gmtime_r(&now, &tm)) return MORSIM__WMM_EPOCH;
  return morsim__wmm_decimal_date(tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday);
}

void morsim__magneto_compute(const morsim__geo_frame *f, double decimal_year,
                             const morsim__xform *pose, double out[3]) {
  double geo[3], ned[3];
  morsim__geo_world_to_geodetic(f, pose->p, geo);
  morsim__wmm_field(decimal_year, geo[0], geo[1], geo[2], ned);
  morsim__rotate_inv(pose->R, ned, out);
}

static int magnetometer_init(morsim__object *self, morsim__ctx *ctx) {
  magnetometer_state *s = MORSIM__STATE(self, magnetometer_state);
  s->year = isnan(s->date) ? morsim__magneto_today() : s->date;
  morsim__geo_frame f;
  if (!morsim__ctx_geo_frame(ctx, &f))
    morsim__ctx_log(ctx, MORSIM_LOG_WARNING,
                    "%s: the environment has no longitude and latitude: the magnetic field is "
                    "the one at longitude 0, latitude 0, altitude 0",
                    self->name);
  return 0;
}

static void magnetometer_tick(morsim__object *self, morsim__ctx *ctx) {
  magnetometer_state *s = MORSIM__STATE(self, magnetometer_state);
  /* set_property('date', ...) takes effect (MORSE's driver kept its own) */
  double year = isnan(s->date) ? s->year : s->date;
  morsim__geo_frame f;
  morsim__ctx_geo_frame(ctx, &f);
  morsim__xform pose;
  morsim__object_world_xform(self, &pose);
  double b[3];
  morsim__magneto_compute(&f, year, &pose, b);
  s->x = b[0];
  s->y = b[1];
  s->z = b[2];
}

const morsim__type morsim__type_magnetometer = {
    .name = "Magnetometer",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(magnetometer_state),
    MORSIM__FIELDS(magnetometer_fields),
    MORSIM__PROPS(magnetometer_props),
    .frequency = 60.0,
    .init = magnetometer_init,
    .tick = magnetometer_tick,
};
