/* SearchAndRescue: detects victims in a cone ahead and heals them (MORSE
 * sensors/search_and_rescue.py, the ROSACE scenario's sensor; builder
 * sensors.py's SearchAndRescue).
 *
 * MORSE's builder gives the sensor a Radar logic sensor (a cone along the
 * sensor's +X, its opening `Angle` degrees, `Distance` metres long,
 * filtered on the game property `Injured`); every victim the radar reports
 * goes into `victim_dict`. Here the radar is a scene query each due tick:
 * every robot carrying an `Injured` game property (a Victim: victim.c)
 * whose collision shape lies within `Distance` of the sensor (the exact
 * distance to the shape, morsim__query_radius through ctx->scene) and
 * whose origin lies within Angle/2 of the sensor's +X axis; its own robot
 * never counts. As BGE's radar, it sees through walls.
 *
 * The builder's values are the defaults (Heal_range 2.0, Abilities "1,2",
 * 6 Hz: what every MORSE scene got); MORSE's class defaults were 5.0 and
 * "" (which its init could not parse). `heal` (async) heals the nearest
 * victim (by origin distance) when it is closer than Heal_range and needs
 * one of the robot's abilities: after 10 ticks of the sensor the
 * abilities it needed are removed from its `Requirements`, and when none
 * is left its `Severity` becomes 0, as MORSE's _heal_victim does. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "components/component.h"

#define SAR_MAX_VICTIMS 16
#define SAR_MAX_ABILITIES 32
#define SAR_HEAL_TICKS 10 /* MORSE's self._delay */

typedef struct sar_victim {
  double x, y, z;
  char requirements[256]; /* the victim's Requirements, as JSON */
  char severity[64];      /* its Severity, as JSON */
} sar_victim;

typedef struct sar_state {
  /* victim_dict: names (and origin distances) here, the rest in `info` */
  MORSIM__LIST(morsim__named_value, SAR_MAX_VICTIMS) victim_dict;
  sar_victim info[SAR_MAX_VICTIMS];
  /* properties */
  double heal_range;
  char abilities_text[256];
  double angle, distance, freq;
  /* internal */
  long long abilities[SAR_MAX_ABILITIES];
  int nabilities;
  int healing;
  int heal_delay;
  morsim__object *nearest; /* the nearest victim of the last tick, or NULL */
  double nearest_distance;
  double detect_distance;
} sar_state;

/* MORSE's layout: {name: {"coordinate": {"x", "y", "z"}, "requirements":
 * [...], "severity": n}}, in the order found (nearest shape first). */
static void encode_victims(morsim__jw *jw, const morsim__field *f, const void *base) {
  (void)f;
  const sar_state *s = base;
  morsim__jw_object_begin(jw);
  for (int i = 0; i < s->victim_dict.n; i++) {
    const sar_victim *v = &s->info[i];
    morsim__jw_key(jw, s->victim_dict.v[i].name);
    morsim__jw_object_begin(jw);
    morsim__jw_key(jw, "coordinate");
    morsim__jw_object_begin(jw);
    morsim__jw_key(jw, "x");
    morsim__jw_double(jw, v->x);
    morsim__jw_key(jw, "y");
    morsim__jw_double(jw, v->y);
    morsim__jw_key(jw, "z");
    morsim__jw_double(jw, v->z);
    morsim__jw_object_end(jw);
    morsim__jw_key(jw, "requirements");
    morsim__jw_raw(jw, v->requirements, strlen(v->requirements));
    morsim__jw_key(jw, "severity");
    morsim__jw_raw(jw, v->severity, strlen(v->severity));
    morsim__jw_object_end(jw);
  }
  morsim__jw_object_end(jw);
}

static const morsim__field sar_fields[] = {
    MORSIM__LIST_F(sar_state, victim_dict, MORSIM__F_NAMED, .encode = encode_victims,
                   .doc = "A list of entries for each victim detected inside the cone of the "
                          "sensor. Keys are victim name. The value is a dictionnary containing "
                          "the coordinate of the victim, its requirements, and the severity of "
                          "its injuries"),
};

static void abilities_changed(morsim__object *o, const morsim__field *f);

/* The doc strings are MORSE's, byte for byte (get_properties shows them). */
static const morsim__field sar_props[] = {
    MORSIM__P(sar_state, heal_range, "Heal_range", MORSIM__F_DOUBLE, .def = 2.0, .unit = "m",
              .attr = "_heal_range",
              .doc = "maximum distance from which it is possible to heal a victim. Even if the "
                     "victim can be detected by the sensor, it can\xe2\x80\x99t be healed unless "
                     "its distance from the robot is less than this value."),
    MORSIM__P(sar_state, abilities_text, "Abilities", MORSIM__F_STRING, .def_str = "1,2",
              .attr = "_abilities", .changed = abilities_changed,
              .doc = "represents a list of numbers, separated by comas, that represent the "
                     "equipment capabilities of the robot. This information should be used by "
                     "the operator of the robot to determine if it is capable of helping a "
                     "victim or not."),
    MORSIM__P(sar_state, angle, "Angle", MORSIM__F_DOUBLE, .def = 60.0, .unit = "deg", .min = 0, .max = 360,
              .attr = "_angle",
              .doc = "Aperture angle of the radar capable of detecting the  victims (in "
                     "degree)"),
    MORSIM__P(sar_state, distance, "Distance", MORSIM__F_DOUBLE, .def = 10.0, .unit = "m",
              .min = 0, .max = 1e5, .attr = "_distance",
              .doc = "Detection distance in meter. Victims further way from the gripper than "
                     "this distance will not be detected"),
    MORSIM__P(sar_state, freq, "Freq", MORSIM__F_DOUBLE, .def = 3.0, .attr = "_freq",
              .doc = "change the delay required to heal a victim. This number is expressed as "
                     "the number of tics that are ignored before taking action. A lower number "
                     "will produce a lower delay"),
};

/* "1,2,3" -> 1, 2, 3 (MORSE's [int(x) for x in text.split(',')]); an
 * empty text is no ability. -1 on anything else. */
static int parse_abilities(sar_state *s) {
  s->nabilities = 0;
  const char *p = s->abilities_text;
  while (*p == ' ') p++;
  if (!*p) return 0;
  for (;;) {
    char *end;
    long long v = strtoll(p, &end, 10);
    while (*end == ' ' || *end == '\t') end++;
    if (end == p || (*end != ',' && *end != '\0') || s->nabilities == SAR_MAX_ABILITIES) {
      s->nabilities = 0;
      return -1;
    }
    s->abilities[s->nabilities++] = v;
    if (!*end) return 0;
    p = end + 1;
  }
}

/* set_property('Abilities', ...) takes effect (MORSE kept the string and
 * then iterated over its characters). */
static void abilities_changed(morsim__object *o, const morsim__field *f) {
  (void)f;
  parse_abilities(MORSIM__STATE(o, sar_state));
}

static int sar_init(morsim__object *self, morsim__ctx *ctx) {
  sar_state *s = MORSIM__STATE(self, sar_state);
  /* MORSE's init raised ValueError on such a text: the scene fails */
  if (parse_abilities(s) < 0) return MORSIM_EINVAL;
  s->heal_delay = SAR_HEAL_TICKS;
  s->nearest_distance = 999999;
  s->detect_distance = s->distance;
  return 0;
}

/* A game property's value as JSON text (null when it has none). */
static void property_json(const morsim__object *o, const char *prop, char *out, size_t size) {
  morsim__buf b = MORSIM__BUF_INIT;
  morsim__jw jw;
  morsim__jw_init(&jw, &b);
  if (morsim__object_write_game_property(&jw, o, prop) < 0) morsim__jw_null(&jw);
  if (b.oom || !b.data || b.len + 1 > size) snprintf(out, size, "null");
  else memcpy(out, b.data, b.len + 1);
  morsim__buf_free(&b);
}

/* Completes the heal request with a JSON string message. */
static void complete_text(morsim__ctx *ctx, morsim__object *self, int status, const char *text) {
  morsim__buf b = MORSIM__BUF_INIT;
  morsim__jw jw;
  morsim__jw_init(&jw, &b);
  morsim__jw_string(&jw, text);
  morsim__ctx_complete(ctx, self, status, b.oom ? NULL : b.data);
  morsim__buf_free(&b);
}

static int has_requirement(const cJSON *req, long long ability) {
  const cJSON *e;
  cJSON_ArrayForEach(e, req) {
    if (cJSON_IsNumber(e) && e->valuedouble == (double)ability) return 1;
  }
  return 0;
}

/* MORSE's _heal_victim, on the nearest victim of this tick. */
static void heal_victim(morsim__object *self, morsim__ctx *ctx, sar_state *s) {
  char msg[256];
  morsim__object *victim = s->nearest;
  if (!(s->nearest_distance < s->heal_range)) {
    s->healing = 0;
    s->heal_delay = SAR_HEAL_TICKS;
    snprintf(msg, sizeof msg, "No victim within range (%.2f m)", s->heal_range);
    complete_text(ctx, self, MORSIM__STATUS_FAILED, msg);
    return;
  }
  const cJSON *req = morsim__object_game_property(victim, "Requirements");
  /* Whether this robot can help this victim, asked anew for each victim
   * (MORSE's flag, once set, stayed set for every later victim). */
  int capable = 0;
  for (int i = 0; i < s->nabilities && !capable; i++) capable = has_requirement(req, s->abilities[i]);
  if (!capable) {
    s->healing = 0;
    complete_text(ctx, self, MORSIM__STATUS_FAILED, "Not equipped of helping victim");
    return;
  }
  if (--s->heal_delay > 0) return;
  /* Each ability the victim needed is removed from its needs (the first
   * occurrence, as list.remove). */
  cJSON *left = cJSON_Duplicate(req, 1);
  if (!left) return; /* out of memory: try again on the next tick */
  for (int i = 0; i < s->nabilities; i++) {
    int k = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, left) {
      if (cJSON_IsNumber(e) && e->valuedouble == (double)s->abilities[i]) break;
      k++;
    }
    if (e) cJSON_DeleteItemFromArray(left, k);
  }
  int empty = cJSON_GetArraySize(left) == 0;
  int rc = morsim__object_set_game_property(victim, "Requirements", left);
  cJSON_Delete(left);
  if (rc == 0 && empty) {
    cJSON *zero = cJSON_CreateNumber(0);
    rc = zero ? morsim__object_set_game_property(victim, "Severity", zero) : MORSIM_ENOMEM;
    cJSON_Delete(zero);
  }
  if (rc < 0) return; /* out of memory: try again on the next tick */
  s->healing = 0;
  s->heal_delay = SAR_HEAL_TICKS;
  snprintf(msg, sizeof msg, empty ? "Victim '%s' healed" : "Victim '%s' partially healed",
           victim->name);
  complete_text(ctx, self, MORSIM__STATUS_SUCCESS, msg);
}

static void sar_tick(morsim__object *self, morsim__ctx *ctx) {
  sar_state *s = MORSIM__STATE(self, sar_state);
  s->victim_dict.n = 0;
  s->nearest = NULL;
  s->nearest_distance = 999999;
  s->detect_distance = s->distance;
  int found = 0;
  if (ctx->scene && s->distance > 0) {
    morsim__xform t;
    morsim__object_world_xform(self, &t);
    morsim__near local_near[64], *near = local_near;
    void *ignore[1] = {self->robot ? (void *)morsim__object_entity(self->robot) : NULL};
    morsim__query_filter filter = {ignore, ignore[0] ? 1 : 0};
    int n = morsim__query_radius(ctx->scene, t.p, s->distance, &filter, near, 64);
    if (n > 64) { /* a furnished environment: every shape in reach, victims among them */
      morsim__near *all = malloc(sizeof *all * (size_t)n);
      int got = all ? morsim__query_radius(ctx->scene, t.p, s->distance, &filter, all, n) : -1;
      if (got > 0) {
        near = all;
        if (got < n) n = got;
      } else {
        free(all);
        n = 64;
      }
    }
    double cos_half = cos(s->angle * M_PI / 360.0);
    for (int i = 0; i < n; i++) {
      morsim__object *v = morsim__entity_object(near[i].owner);
      if (!v || v == self->robot || !morsim__object_game_property(v, "Injured")) continue;
      morsim__xform vt;
      morsim__object_world_xform(v, &vt);
      double d[3] = {vt.p[0] - t.p[0], vt.p[1] - t.p[1], vt.p[2] - t.p[2]}, local[3];
      double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      morsim__rotate_inv(t.R, d, local);
      /* inside the cone: within Angle/2 of +X (the origin itself counts) */
      if (dist > 0 && local[0] < dist * cos_half) continue;
      found = 1;
      if (s->victim_dict.n < SAR_MAX_VICTIMS) {
        int k = s->victim_dict.n++;
        snprintf(s->victim_dict.v[k].name, sizeof s->victim_dict.v[k].name, "%s", v->name);
        s->victim_dict.v[k].value = dist;
        sar_victim *info = &s->info[k];
        info->x = vt.p[0];
        info->y = vt.p[1];
        info->z = vt.p[2];
        property_json(v, "Requirements", info->requirements, sizeof info->requirements);
        property_json(v, "Severity", info->severity, sizeof info->severity);
      }
      if (dist < s->nearest_distance) {
        s->nearest = v;
        s->nearest_distance = dist;
      }
    }
    if (near != local_near) free(near);
  }
  if (found) {
    if (s->healing) heal_victim(self, ctx, s);
  } else if (s->healing) {
    char msg[128];
    s->healing = 0;
    snprintf(msg, sizeof msg, "No victim within range (%.2f m)", s->detect_distance);
    complete_text(ctx, self, MORSIM__STATUS_FAILED, msg);
  }
}

static void sar_interrupt(morsim__object *self, morsim__ctx *ctx) {
  (void)ctx;
  sar_state *s = MORSIM__STATE(self, sar_state);
  s->healing = 0;
  s->heal_delay = SAR_HEAL_TICKS;
}

static morsim__call_status heal(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  MORSIM__STATE(self, sar_state)->healing = 1;
  return MORSIM__CALL_PENDING;
}

static morsim__call_status get_robot_abilities(morsim__call *call, morsim__object *self,
                                               const morsim__arg *a) {
  const sar_state *s = MORSIM__STATE(self, sar_state);
  morsim__jw_array_begin(&call->result);
  for (int i = 0; i < s->nabilities; i++) morsim__jw_int(&call->result, s->abilities[i]);
  morsim__jw_array_end(&call->result);
  return MORSIM__CALL_DONE;
}

/* The nearest victim's game property `prop`, or MORSE's failure. */
static morsim__call_status nearest_property(morsim__call *call, morsim__object *self,
                                            const char *prop) {
  const sar_state *s = MORSIM__STATE(self, sar_state);
  if (!s->nearest) {
    morsim__buf_printf(call->error, "No victim within range (%.2f m)", s->detect_distance);
    return MORSIM__CALL_FAILED;
  }
  if (morsim__object_write_game_property(&call->result, s->nearest, prop) < 0)
    morsim__jw_null(&call->result);
  return MORSIM__CALL_DONE;
}

static morsim__call_status get_victim_requirements(morsim__call *call, morsim__object *self,
                                                   const morsim__arg *a) {
  return nearest_property(call, self, "Requirements");
}

static morsim__call_status get_victim_severity(morsim__call *call, morsim__object *self,
                                               const morsim__arg *a) {
  return nearest_property(call, self, "Severity");
}

static const morsim__service sar_services[] = {
    {"heal", heal, NULL, 0, 1, MORSIM__POLICY_NONE},
    MORSIM__SERVICE_NOARGS("get_robot_abilities", get_robot_abilities),
    MORSIM__SERVICE_NOARGS("get_victim_requirements", get_victim_requirements),
    MORSIM__SERVICE_NOARGS("get_victim_severity", get_victim_severity),
};

const morsim__type morsim__type_search_and_rescue = {
    .name = "SearchAndRescue",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(sar_state),
    MORSIM__FIELDS(sar_fields),
    MORSIM__PROPS(sar_props),
    MORSIM__SERVICES(sar_services),
    .frequency = 6.0,
    .init = sar_init,
    .tick = sar_tick,
    .interrupt = sar_interrupt,
};
