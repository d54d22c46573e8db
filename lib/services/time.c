/* The `time` pseudo-component (MORSE reference §3.4). */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "proto/params.h"
#include "services/services.h"

static morsim__call_status now(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  morsim__jw_double(&c->result, morsim__world_now(c->world));
  return MORSIM__CALL_DONE;
}

/* What Python's float() makes of a string, as MORSE's sleep did float(time):
 * surrounding whitespace, a sign, digits with an optional point and
 * exponent. (float() also reads inf and nan: an alarm there never fires, so
 * they are refused with the other non-numbers.) */
static int float_of_string(const char *s, double *out) {
  while (*s && strchr(" \t\n\r\f\v", *s)) s++;
  const char *p = s;
  if (*p == '+' || *p == '-') p++;
  size_t digits = 0;
  while (*p >= '0' && *p <= '9') p++, digits++;
  if (*p == '.') {
    p++;
    while (*p >= '0' && *p <= '9') p++, digits++;
  }
  if (!digits) return 0;
  if (*p == 'e' || *p == 'E') {
    p++;
    if (*p == '+' || *p == '-') p++;
    if (!(*p >= '0' && *p <= '9')) return 0;
    while (*p >= '0' && *p <= '9') p++;
  }
  const char *end = p;
  while (*p && strchr(" \t\n\r\f\v", *p)) p++;
  if (*p) return 0;
  char buf[128];
  size_t n = (size_t)(end - s);
  if (n >= sizeof buf) return 0;
  memcpy(buf, s, n);
  buf[n] = '\0';
  *out = strtod(buf, NULL);
  return isfinite(*out);
}

static morsim__call_status sleep_(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  const cJSON *v = a[0].json;
  double t;
  if (cJSON_IsBool(v)) {
    t = cJSON_IsTrue(v);
  } else if (cJSON_IsNumber(v) && isfinite(v->valuedouble)) {
    t = v->valuedouble;
  } else if (!cJSON_IsString(v) || !float_of_string(v->valuestring, &t)) {
    morsim__buf_printf(c->error,
                       "Socket service manager: wrong parameter type for service sleep. sleep() "
                       "argument 'time' must be a finite number or a string of one, not %s%s",
                       morsim__json_type_name(v),
                       cJSON_IsNumber(v) ? " (out of range)" : "");
    return MORSIM__CALL_FAILED;
  }
  /* Per connection and cancellable, unlike MORSE (reference §8 item 9). */
  c->pending->alarm = morsim__world_now(c->world) + t;
  return MORSIM__CALL_PENDING;
}

static morsim__call_status mode(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  morsim__jw_string(&c->result, c->world->time_strategy == MORSIM_TIME_REALTIME ? "Best Effort"
                                                                                : "Fixed Simulation Step");
  return MORSIM__CALL_DONE;
}

static morsim__call_status statistics(morsim__call *c, morsim__object *self, const morsim__arg *a) {
  morsim_world *w = c->world;
  double mean, var;
  morsim__world_tick_stats(w, &mean, &var);
  morsim__jw *jw = &c->result;
  morsim__jw_object_begin(jw);
  if (w->time_strategy != MORSIM_TIME_REALTIME) {
    morsim__jw_key(jw, "mean_time");
    morsim__jw_double(jw, mean);
    morsim__jw_key(jw, "variance_time");
    morsim__jw_double(jw, var);
    /* MORSE: sim time minus wall-clock time; here relative to the start. */
    morsim__jw_key(jw, "diff_real_time");
    morsim__jw_double(jw, morsim__world_time(w) - (double)w->stats.n * mean);
  } else {
    /* Simulated increments are exactly one tick each. */
    double dt = 1.0 / w->tick_rate;
    morsim__jw_key(jw, "mean_time");
    morsim__jw_double(jw, dt);
    morsim__jw_key(jw, "variance_time");
    morsim__jw_double(jw, 0.0);
    /* MORSE's: ticks counted per second, their mean and variance (MORSE
     * divided by zero for its variance while one second was counted) */
    double fps_mean, fps_var;
    morsim__world_fps_stats(w, &fps_mean, &fps_var);
    morsim__jw_key(jw, "mean_frame_by_sec");
    morsim__jw_double(jw, fps_mean);
    morsim__jw_key(jw, "variance_frame_by_sec");
    morsim__jw_double(jw, fps_var);
  }
  /* morsim's own: simulated seconds per wall second over the last second
   * (compare with the time scale to see whether the world keeps up). */
  morsim__jw_key(jw, "real_time_factor");
  morsim__jw_double(jw, w->stats.real_time_factor);
  morsim__jw_object_end(jw);
  return MORSIM__CALL_DONE;
}

static morsim__call_status set_time_scale(morsim__call *c, morsim__object *self,
                                          const morsim__arg *a) {
  if (morsim__world_set_time_scale(c->world, a[0].num) < 0) {
    morsim__buf_printf(c->error, "time scale must be in [0.001, 1000], not %g", a[0].num);
    return MORSIM__CALL_FAILED;
  }
  morsim__jw_bool(&c->result, true);
  return MORSIM__CALL_DONE;
}

/* MORSE names it `time` (time_services.py), and so do its error texts. */
static const morsim__param sleep_params[] = {{"time", MORSIM__P_ANY, NULL}};
static const morsim__param scale_params[] = {{"value", MORSIM__P_NUMBER, NULL}};

static const morsim__service time_services[] = {
    MORSIM__SERVICE_NOARGS("mode", mode),
    MORSIM__SERVICE_NOARGS("now", now),
    MORSIM__SERVICE("set_time_scale", set_time_scale, scale_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE("sleep", sleep_, sleep_params, 1, MORSIM__POLICY_NONE),
    MORSIM__SERVICE_NOARGS("statistics", statistics),
};

const morsim__builtin morsim__svc_time = {.name = "time", MORSIM__SERVICES(time_services)};
