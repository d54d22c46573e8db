/* Thermometer: the temperature at the sensor from the fire sources of the
 * scene (reference 4.1, MORSE's sensors/thermometer.py):
 *
 *     T = DefaultTemperature + sum over sources of I * exp(-Alpha * d)
 *
 * over the scene objects that have the game property named by `FireTag`
 * (passive objects and robots) whose origin is closer than `Range` to the
 * sensor (d, m). I is that property's value when it is a number (not a
 * bool: MORSE tested type(f) == int or float), FireTemperature otherwise.
 *
 * Passive objects come from ctx->passives (shapeless ones included),
 * robots from the scene's radius query (so a robot without a body, a
 * FakeRobot, is not seen as a source). Sources farther than the query's
 * reach (4 times the world's extent) are left out: exp(-0.2 * 4e5) is 0. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "components/component.h"

/* The farthest a source is looked for (query.c's reach). */
#define THERMO_REACH (4.0 * MORSIM__WORLD_LIMIT)
#define THERMO_MAXSIZE 9223372036854775807.0 /* MORSE's default Range: sys.maxsize */

typedef struct thermometer_state {
  double temperature;
  char tag[256];
  double zero, fire, range, alpha;
} thermometer_state;

static const morsim__field thermometer_fields[] = {
    MORSIM__F(thermometer_state, temperature, MORSIM__F_DOUBLE, .unit = "degC",
              .doc = "Temperature in Celsius"),
};

/* MORSE's default Range is the int sys.maxsize: written as that int. */
static void range_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  double v;
  memcpy(&v, (const char *)base + f->offset, sizeof v);
  if (v == THERMO_MAXSIZE)
    morsim__jw_raw(jw, "9223372036854775807", 19);
  else
    morsim__jw_double(jw, v);
}

static const morsim__field thermometer_props[] = {
    MORSIM__P(thermometer_state, tag, "FireTag", MORSIM__F_STRING, .def_str = "Fire",
              .attr = "_tag", .doc = "Tag indicating that an object is a fire source"),
    MORSIM__P(thermometer_state, zero, "DefaultTemperature", MORSIM__F_DOUBLE, .def = 15.0,
              .unit = "degC", .attr = "_zero",
              .doc = "Default temperature: returned by the sensor when no source is detected"),
    MORSIM__P(thermometer_state, fire, "FireTemperature", MORSIM__F_DOUBLE, .def = 200.0,
              .unit = "degC", .attr = "_fire",
              .doc = "Temperature of fire sources. Can be overriden by objects using the FireTag "
                     "property"),
    MORSIM__P(thermometer_state, range, "Range", MORSIM__F_DOUBLE, .def = THERMO_MAXSIZE,
              .unit = "m", .attr = "_range", .encode = range_write,
              .doc = "Maximum distance to which fire sources are detected"),
    MORSIM__P(thermometer_state, alpha, "Alpha", MORSIM__F_DOUBLE, .def = 0.2, .unit = "1/m",
              .attr = "_alpha", .doc = "Attenuation coefficient alpha"),
};

/* A source's intensity: its tag's value if a number, else FireTemperature. */
static double intensity(const thermometer_state *s, const cJSON *props) {
  const cJSON *v = props ? cJSON_GetObjectItemCaseSensitive(props, s->tag) : NULL;
  return v && cJSON_IsNumber(v) ? v->valuedouble : s->fire;
}

static double contribution(const thermometer_state *s, const double at[3], const double p[3],
                           const cJSON *props) {
  double d[3] = {p[0] - at[0], p[1] - at[1], p[2] - at[2]};
  double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(dist < s->range)) return 0.0;
  return intensity(s, props) * exp(-s->alpha * dist);
}

static void passives_sum(thermometer_state *s, const morsim__ctx *ctx, const double at[3],
                         double radius, double *temp) {
  if (!ctx->passives || !ctx->passives->within || !ctx->passives->get_xform) return;
  const morsim__entity *local[64], **found = local;
  int n = ctx->passives->within(ctx->world, at, radius, s->tag, found, 64);
  if (n > 64) {
    found = malloc((size_t)n * sizeof *found);
    if (!found) return;
    int again = ctx->passives->within(ctx->world, at, radius, s->tag, found, n);
    n = again < n ? again : n;
  }
  for (int i = 0; i < n; i++) {
    morsim__xform t;
    if (ctx->passives->get_xform(ctx->world, found[i], &t) < 0) continue;
    *temp += contribution(s, at, t.p, morsim__entity_properties(found[i]));
  }
  if (found != local) free(found);
}

static void robots_sum(thermometer_state *s, const morsim__ctx *ctx, const double at[3],
                       double radius, double *temp) {
  if (!ctx->scene) return;
  morsim__near local[64], *near = local;
  int n = morsim__query_radius(ctx->scene, at, radius, NULL, near, 64);
  if (n > 64) {
    near = malloc((size_t)n * sizeof *near);
    if (!near) return;
    int again = morsim__query_radius(ctx->scene, at, radius, NULL, near, n);
    n = again < n ? again : n;
  }
  for (int i = 0; i < n; i++) {
    morsim__object *o = morsim__entity_object(near[i].owner);
    if (!o || o->robot) continue; /* passive ones are counted above */
    const cJSON *props = morsim__entity_properties(morsim__object_entity(o));
    if (!props || !cJSON_GetObjectItemCaseSensitive(props, s->tag)) continue;
    morsim__xform t;
    morsim__object_world_xform(o, &t);
    *temp += contribution(s, at, t.p, props);
  }
  if (near != local) free(near);
}

static void thermometer_tick(morsim__object *self, morsim__ctx *ctx) {
  thermometer_state *s = MORSIM__STATE(self, thermometer_state);
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  double temp = s->zero;
  double radius = s->range < THERMO_REACH ? s->range : THERMO_REACH;
  if (radius >= 0) {
    passives_sum(s, ctx, t.p, radius, &temp);
    robots_sum(s, ctx, t.p, radius, &temp);
  }
  s->temperature = temp;
}

const morsim__type morsim__type_thermometer = {
    .name = "Thermometer",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(thermometer_state),
    MORSIM__FIELDS(thermometer_fields),
    MORSIM__PROPS(thermometer_props),
    .frequency = 60.0,
    .tick = thermometer_tick,
};
