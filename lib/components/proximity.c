/* Proximity: the tracked objects near the robot (MORSE
 * sensors/proximity.py, builder Proximity; reference §4.1).
 *
 * Every scene object that HAS the game property named by `Track` counts,
 * robots and passive objects alike, except the sensor's own robot; its
 * distance is from the robot's origin (not the sensor's) to the object's
 * origin, and it is listed when that distance is at most `Range`.
 * `near_robots` is the same map (MORSE's deprecated alias, written twice).
 *
 * MORSE's builder gave every robot the game property `Robot_Tag` (so the
 * default Track sees every robot); morsim's robots do not carry it as a
 * free property, so this sensor counts it on every robot.
 *
 * The candidates come from the scene's radius query around the robot's
 * origin (its distance is to an object's nearest shape, never more than
 * the distance to an origin that lies inside the shape), then the origin
 * distance decides. So an object without geometry (a scene object of
 * shape "none", a zone) or whose origin lies outside its own shape farther
 * than Range from it is not seen. Entries are listed nearest first (MORSE's
 * came in Blender's scene order).
 *
 * `Range` defaults to 30.0, what the builder's Proximity() sets and so
 * what every MORSE builder script saw (the class's own default, 100, only
 * applied to a component made without the builder). Frequency 12 Hz, the
 * builder's.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "components/component.h"

/* The most objects the map holds; farther ones beyond it are left out. */
#define PROXIMITY_MAX 128

typedef struct proximity_state {
  MORSIM__LIST(morsim__named_value, PROXIMITY_MAX) near_objects;
  /* properties */
  double range;
  char track[256];
} proximity_state;

static const morsim__field proximity_fields[] = {
    MORSIM__LIST_F(proximity_state, near_objects, MORSIM__F_NAMED, .unit = "m",
                   .doc = "A list of the tracked objects located within the given radius. The "
                          "keys of the dictionary are the object names, and the values are the "
                          "distances (in meters) from the sensor."),
    /* The same map under MORSE's deprecated name. */
    {.name = "near_robots", .type = MORSIM__F_NAMED,
     .offset = offsetof(proximity_state, near_objects.v),
     .count = offsetof(proximity_state, near_objects.n), .size = PROXIMITY_MAX, .unit = "m",
     .doc = "deprecated. Points to near_objects for compatibility reasons."},
};

static const morsim__field proximity_props[] = {
    MORSIM__P(proximity_state, range, "Range", MORSIM__F_DOUBLE, .def = 30.0, .unit = "m",
              .attr = "_range",
              .doc = "The distance, in meters beyond which this sensor is unable to locate "
                     "other robots."),
    MORSIM__P(proximity_state, track, "Track", MORSIM__F_STRING, .def_str = "Robot_Tag",
              .attr = "_tag",
              .doc = "The type of tracked objects. This type is looked for as game property "
                     "of scene objects. You must then add a new game property to the objects "
                     "you want to be detected by the proximity sensor."),
};

static const morsim__param set_range_params[] = {{"range", MORSIM__P_NUMBER, NULL}};
static const morsim__param set_tracked_tag_params[] = {{"tag", MORSIM__P_STRING, NULL}};

static morsim__call_status set_range(morsim__call *call, morsim__object *self,
                                     const morsim__arg *args) {
  (void)call;
  MORSIM__STATE(self, proximity_state)->range = args[0].num; /* float(range) */
  return MORSIM__CALL_DONE;
}

static morsim__call_status set_tracked_tag(morsim__call *call, morsim__object *self,
                                           const morsim__arg *args) {
  proximity_state *s = MORSIM__STATE(self, proximity_state);
  size_t len = strlen(args[0].str);
  if (len >= sizeof s->track) {
    morsim__buf_printf(call->error, "tag is at most %zu bytes long, not %zu",
                       sizeof s->track - 1, len);
    return MORSIM__CALL_FAILED;
  }
  memcpy(s->track, args[0].str, len + 1);
  return MORSIM__CALL_DONE;
}

static const morsim__service proximity_services[] = {
    MORSIM__SERVICE("set_range", set_range, set_range_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE("set_tracked_tag", set_tracked_tag, set_tracked_tag_params, 0,
                    MORSIM__POLICY_NONE),
};

/* Does the scene object have game property `tag`? */
static int tracked(const morsim__entity *e, const char *tag) {
  const cJSON *props = morsim__entity_properties(e);
  if (props && cJSON_GetObjectItemCaseSensitive(props, tag)) return 1;
  /* MORSE's builder tagged every robot (Robot(): properties(Robot_Tag=True)). */
  return e->kind == MORSIM__ENTITY_OBJECT && strcmp(tag, "Robot_Tag") == 0;
}

/* Where a scene object's origin is: 0, or -1 when it cannot be told. */
static int origin_of(const morsim__ctx *ctx, const morsim__entity *e, double p[3]) {
  morsim__xform t;
  morsim__object *o = morsim__entity_object(e);
  if (o) {
    morsim__object_world_xform(o, &t);
  } else if (!ctx->passives || !ctx->passives->get_xform ||
             ctx->passives->get_xform(ctx->world, e, &t) < 0) {
    return -1;
  }
  memcpy(p, t.p, sizeof t.p);
  return 0;
}

/* The radius query's farthest reach (query.c: four times the world's
 * extent); a larger Range sees everything there is. */
#define PROXIMITY_QUERY_MAX (4.0 * MORSIM__WORLD_LIMIT)

static void proximity_tick(morsim__object *self, morsim__ctx *ctx) {
  proximity_state *s = MORSIM__STATE(self, proximity_state);
  s->near_objects.n = 0;
  morsim__object *robot = self->robot;
  if (!ctx->scene || !robot || !(s->range >= 0)) return;
  morsim__xform rt;
  morsim__object_world_xform(robot, &rt);
  double radius = s->range < PROXIMITY_QUERY_MAX ? s->range : PROXIMITY_QUERY_MAX;
  void *ignore[1] = {morsim__object_entity(robot)};
  morsim__query_filter filter = {ignore, 1};
  morsim__near local[64], *near = local;
  int n = morsim__query_radius(ctx->scene, rt.p, radius, &filter, near, 64);
  if (n > 64) { /* more candidates than the stack holds: ask again with room for all */
    near = malloc((size_t)n * sizeof *near);
    if (!near) return;
    int again = morsim__query_radius(ctx->scene, rt.p, radius, &filter, near, n);
    n = again < n ? again : n;
  }
  for (int i = 0; i < n && s->near_objects.n < PROXIMITY_MAX; i++) {
    const morsim__entity *e = near[i].owner;
    if (!e || e == morsim__object_entity(robot) || !tracked(e, s->track)) continue;
    double p[3];
    if (origin_of(ctx, e, p) < 0) continue;
    double d[3] = {p[0] - rt.p[0], p[1] - rt.p[1], p[2] - rt.p[2]};
    double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(dist <= s->range)) continue;
    morsim__named_value *nv = &s->near_objects.v[s->near_objects.n++];
    snprintf(nv->name, sizeof nv->name, "%s", morsim__entity_name(e));
    nv->value = dist;
  }
  if (near != local) free(near);
  /* nearest first, by the distance reported (stable: ties keep the
   * query's order) */
  morsim__named_value *v = s->near_objects.v;
  for (int i = 1; i < s->near_objects.n; i++) {
    morsim__named_value x = v[i];
    int j = i - 1;
    while (j >= 0 && v[j].value > x.value) {
      v[j + 1] = v[j];
      j--;
    }
    v[j + 1] = x;
  }
}

const morsim__type morsim__type_proximity = {
    .name = "Proximity",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(proximity_state),
    MORSIM__FIELDS(proximity_fields),
    MORSIM__PROPS(proximity_props),
    MORSIM__SERVICES(proximity_services),
    .frequency = 12.0,
    .tick = proximity_tick,
};
