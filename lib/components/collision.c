/* Collision: reports the objects touching the sensor (MORSE
 * sensors/collision.py, reference §4.1).
 *
 * MORSE's builder makes the sensor a small SENSOR physics cube (Blender's
 * 2 m cube at 0.02 scale: 0.04 m a side) and replaces its Always logic
 * sensor by a Collision (touch) sensor filtered on the game property
 * `only_objects_with_property`, so the component runs only while something
 * touches the cube: nothing is published while nothing touches.
 *
 * Here "touching" is a scene query each due tick: every robot or passive
 * object with a collision shape within 0.02 m (half the cube's side, the
 * ball inscribed in MORSE's cube) of the sensor's position, by the exact
 * distance to its shape (morsim__query_radius through ctx->scene). The
 * sensor's own robot does not count (the cube sits on it), nor does the
 * ground (it is no object in morsim), nor zones (they have no shape).
 * With `only_objects_with_property` set, only objects that carry a game
 * property of that name (any value) count, as the BGE touch sensor's
 * property filter. `objects` lists their names, comma-separated, nearest
 * first.
 *
 * Unlike MORSE, the end of a contact is published once (collision false,
 * objects ""); then nothing until the next contact. MORSE never published
 * collision false, so a client could not tell a contact that ended from
 * one that lasts. Ticks with nothing to report skip publishing through
 * morsim__object_skip_publish. */
#include <cjson/cJSON.h>
#include <string.h>

#include "components/component.h"

/* Half the side of MORSE's sensor cube (2 m * 0.02 / 2). */
#define COLLISION_RADIUS 0.02
/* The most objects one contact lists. */
#define COLLISION_MAX 32

typedef struct collision_state {
  int collision;
  char objects[2048];
  /* properties */
  char only_property[128];
  /* internal */
  int touching; /* the last published record reported a contact */
} collision_state;

/* The doc strings are MORSE's, byte for byte (get_properties shows them). */
static const morsim__field collision_fields[] = {
    MORSIM__F(collision_state, collision, MORSIM__F_BOOL,
              .doc = "objects colliding with the current object"),
    MORSIM__F(collision_state, objects, MORSIM__F_STRING, .def_str = "",
              .doc = "A list of colliding objects."),
};

static const morsim__field collision_props[] = {
    MORSIM__P(collision_state, only_property, "only_objects_with_property", MORSIM__F_STRING,
              .def_str = "", .attr = "_collision_property",
              .doc = "Only report collision with objects that have this property, default \"\" "
                     "(all objects)"),
};

/* Does the entity count as touching under the property filter? */
static int counts(const collision_state *s, const morsim__entity *e) {
  if (!e) return 0; /* the ground */
  if (!s->only_property[0]) return 1;
  const struct cJSON *props = morsim__entity_properties(e);
  if (!props) return 0;
  return cJSON_GetObjectItemCaseSensitive(props, s->only_property) != NULL;
}

static void collision_tick(morsim__object *self, morsim__ctx *ctx) {
  collision_state *s = MORSIM__STATE(self, collision_state);
  int n = 0, listed = 0;
  morsim__near near[COLLISION_MAX];
  if (ctx->scene) {
    morsim__xform t;
    morsim__object_world_xform(self, &t);
    void *ignore[1] = {self->robot ? (void *)morsim__object_entity(self->robot) : NULL};
    morsim__query_filter filter = {ignore, ignore[0] ? 1 : 0};
    n = morsim__query_radius(ctx->scene, t.p, COLLISION_RADIUS, &filter, near, COLLISION_MAX);
    if (n > COLLISION_MAX) n = COLLISION_MAX;
    if (n < 0) n = 0;
  }
  char names[sizeof s->objects];
  size_t len = 0;
  names[0] = '\0';
  for (int i = 0; i < n; i++) {
    const morsim__entity *e = near[i].owner;
    if (!counts(s, e)) continue;
    const char *name = morsim__entity_name(e);
    size_t nl = strlen(name);
    if (len + nl + (listed ? 1 : 0) + 1 > sizeof names) break; /* the rest does not fit */
    if (listed) names[len++] = ',';
    memcpy(names + len, name, nl + 1);
    len += nl;
    listed++;
  }
  if (listed) {
    s->collision = 1;
    memcpy(s->objects, names, len + 1);
    s->touching = 1;
  } else if (s->touching) {
    /* the end of the contact, once */
    s->collision = 0;
    s->objects[0] = '\0';
    s->touching = 0;
  } else {
    morsim__object_skip_publish(self);
  }
}

const morsim__type morsim__type_collision = {
    .name = "Collision",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(collision_state),
    MORSIM__FIELDS(collision_fields),
    MORSIM__PROPS(collision_props),
    .frequency = 60.0,
    .tick = collision_tick,
};
