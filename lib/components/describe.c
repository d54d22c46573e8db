/* The library describes itself: every registered type as JSON, written
 * from the same tables the framework runs on (morsim_types_json,
 * morsim_type_describe in include/morsim/morsim.h). Python derives its
 * builder classes from this text, and doc/components.md is generated from
 * it, so neither can drift from the C tables. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "components/component.h"
#include "components/modifier.h"

static const char *kind_name(morsim_kind k) {
  switch (k) {
    case MORSIM_KIND_ROBOT:
      return "robot";
    case MORSIM_KIND_SENSOR:
      return "sensor";
    case MORSIM_KIND_ACTUATOR:
      return "actuator";
  }
  return "?";
}

/* Parameter types in the words of the field types (morsim__ftype_name),
 * with "vec3" for the one list whose length is checked. */
static const char *param_type_name(morsim__ptype t) {
  switch (t) {
    case MORSIM__P_NUMBER:
      return "float";
    case MORSIM__P_INT:
      return "int";
    case MORSIM__P_STRING:
      return "string";
    case MORSIM__P_BOOL:
      return "bool";
    case MORSIM__P_VEC3:
      return "vec3";
    case MORSIM__P_ANY:
      return "any";
  }
  return "?";
}

static const char *policy_name(const morsim__service *s) {
  if (!s->async) return NULL;
  switch (s->policy) {
    case MORSIM__POLICY_NONE:
      return "none";
    case MORSIM__POLICY_INTERRUPTIBLE:
      return "interruptible";
    case MORSIM__POLICY_NONINTERRUPTIBLE:
      return "noninterruptible";
  }
  return "?";
}

static void key_string(morsim__jw *jw, const char *key, const char *value) {
  morsim__jw_key(jw, key);
  if (value) {
    morsim__jw_string(jw, value);
  } else {
    morsim__jw_null(jw);
  }
}

static int ranged(const morsim__field *f) { return morsim__ftype_ops_of(f->type)->ranged; }

/* What a list holds and how many at most (lists, maps and records). */
static void write_shape(morsim__jw *jw, const morsim__field *f) {
  static const char *const items[MORSIM__F__COUNT] = {
      [MORSIM__F_NUMBERS] = "float",
      [MORSIM__F_POINTS] = "vec3",
      [MORSIM__F_NAMED] = "float",
      [MORSIM__F_RECORDS] = "record",
  };
  if ((unsigned)f->type >= MORSIM__F__COUNT || !items[f->type]) return;
  key_string(jw, "items", items[f->type]);
  morsim__jw_key(jw, "max_items");
  morsim__jw_int(jw, (long long)f->size);
}

static void write_range(morsim__jw *jw, const char *key, double min, double max) {
  double r[2] = {min, max};
  morsim__jw_key(jw, key);
  morsim__jw_vec(jw, r, 2);
}

/* One field or property: what get_properties and the builder need. The
 * default is the value a fresh component holds (`defaults`). */
static void write_field(morsim__jw *jw, const morsim__field *f, const void *defaults,
                        int is_property);

/* A record element's fields, each with its default. */
static void write_record(morsim__jw *jw, const morsim__field *f) {
  void *elem = calloc(1, f->stride ? f->stride : 1);
  morsim__jw_key(jw, "record");
  morsim__jw_array_begin(jw);
  for (int i = 0; elem && i < f->nrecord; i++) {
    morsim__field_set_default(elem, &f->record[i]);
    write_field(jw, &f->record[i], elem, 0);
  }
  morsim__jw_array_end(jw);
  free(elem);
}

static void write_field(morsim__jw *jw, const morsim__field *f, const void *defaults,
                        int is_property) {
  morsim__jw_object_begin(jw);
  key_string(jw, "name", f->name);
  key_string(jw, "type", morsim__ftype_name(f->type));
  morsim__jw_key(jw, "default");
  morsim__field_write(jw, f, defaults);
  key_string(jw, "doc", f->doc ? f->doc : "");
  key_string(jw, "unit", f->unit);
  if (is_property) {
    key_string(jw, "attribute", f->attr ? f->attr : f->name);
    /* What MORSE's get_properties shows as the type, when it is not
     * `type` (morsim__field.pytype); absent otherwise. */
    if (f->pytype) key_string(jw, "morse_type", f->pytype);
    /* +Infinity is a value (morsim__field.infinite); absent otherwise. */
    if (f->infinite) {
      morsim__jw_key(jw, "infinite");
      morsim__jw_bool(jw, true);
    }
  } else {
    /* "level": null for every level, else the names joined by ", ";
     * "levels": the names ([] for every level). */
    char joined[256] = "";
    for (const char *const *l = f->levels; l && *l; l++)
      snprintf(joined + strlen(joined), sizeof joined - strlen(joined), "%s%s",
               l == f->levels ? "" : ", ", *l);
    key_string(jw, "level", f->levels ? joined : NULL);
    morsim__jw_key(jw, "levels");
    morsim__jw_array_begin(jw);
    for (const char *const *l = f->levels; l && *l; l++) morsim__jw_string(jw, *l);
    morsim__jw_array_end(jw);
  }
  write_shape(jw, f);
  if (f->type == MORSIM__F_RECORDS) write_record(jw, f);
  if (ranged(f) && f->min < f->max) write_range(jw, "range", f->min, f->max);
  if (f->type == MORSIM__F_STRING) {
    morsim__jw_key(jw, "max_length"); /* bytes, the NUL excluded */
    morsim__jw_int(jw, f->size > 0 ? (long long)f->size - 1 : 0);
  }
  morsim__jw_object_end(jw);
}

static void write_service(morsim__jw *jw, const morsim__service *s) {
  morsim__jw_object_begin(jw);
  key_string(jw, "name", s->name);
  morsim__jw_key(jw, "async");
  morsim__jw_bool(jw, s->async != 0);
  key_string(jw, "policy", policy_name(s));
  morsim__jw_key(jw, "params");
  morsim__jw_array_begin(jw);
  for (int i = 0; i < s->nparams; i++) {
    const morsim__param *p = &s->params[i];
    morsim__jw_object_begin(jw);
    key_string(jw, "name", p->name);
    key_string(jw, "type", param_type_name(p->type));
    morsim__jw_key(jw, "required");
    morsim__jw_bool(jw, p->def == NULL);
    morsim__jw_key(jw, "default");
    if (p->def) {
      morsim__jw_raw(jw, p->def, strlen(p->def)); /* JSON text by contract */
    } else {
      morsim__jw_null(jw);
    }
    morsim__jw_object_end(jw);
  }
  morsim__jw_array_end(jw);
  morsim__jw_object_end(jw);
}

static void write_robot(morsim__jw *jw, const morsim__robot_model *m) {
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "mass");
  morsim__jw_double(jw, m->body.mass);
  write_range(jw, "mass_range", MORSIM__ROBOT_MASS_MIN, MORSIM__ROBOT_MASS_MAX);
  morsim__jw_key(jw, "friction");
  morsim__jw_double(jw, m->body.friction);
  write_range(jw, "friction_range", MORSIM__ROBOT_FRICTION_MIN, MORSIM__ROBOT_FRICTION_MAX);
  morsim__jw_key(jw, "size");
  morsim__jw_vec(jw, m->body.size, 3);
  morsim__jw_key(jw, "rest_height");
  morsim__jw_double(jw, m->rest_z);
  morsim__jw_key(jw, "ground_robot");
  morsim__jw_bool(jw, m->ground_robot != 0);
  morsim__jw_key(jw, "no_gravity");
  morsim__jw_bool(jw, m->body.no_gravity != 0);
  /* a FakeRobot has no body; a PhysicsDifferentialRobot has driven wheels */
  morsim__jw_key(jw, "body");
  morsim__jw_bool(jw, !m->no_body);
  morsim__jw_key(jw, "wheeled");
  morsim__jw_bool(jw, m->wheels != NULL);
  morsim__jw_object_end(jw);
}

int morsim__type_describe_json(morsim__jw *jw, const morsim__type *t) {
  morsim__object fresh = {.type = t};
  size_t state_size = t->state_size;
  if (t->kind == MORSIM_KIND_ROBOT && state_size < sizeof(morsim__robot_state))
    state_size = sizeof(morsim__robot_state);
  fresh.state = calloc(1, state_size ? state_size : 1);
  if (!fresh.state) return MORSIM_ENOMEM;
  morsim__object_apply_defaults(&fresh);

  morsim__jw_object_begin(jw);
  key_string(jw, "name", t->name);
  key_string(jw, "kind", kind_name(t->kind));
  if (t->kind != MORSIM_KIND_ROBOT) {
    morsim__jw_key(jw, "frequency");
    morsim__jw_double(jw, t->frequency);
  }
  morsim__jw_key(jw, "levels");
  morsim__jw_array_begin(jw);
  for (const char *const *l = t->levels; l && *l; l++) morsim__jw_string(jw, *l);
  morsim__jw_array_end(jw);
  key_string(jw, "default_level", t->levels ? t->levels[0] : NULL);
  /* What `details` reports for an instance: MORSE's class, per level. */
  key_string(jw, "morse_class", t->morse_class ? t->morse_class : t->name);
  morsim__jw_key(jw, "level_classes");
  morsim__jw_object_begin(jw);
  for (int i = 0; t->level_classes && t->levels && t->levels[i]; i++)
    if (t->level_classes[i]) {
      morsim__jw_key(jw, t->levels[i]);
      morsim__jw_string(jw, t->level_classes[i]);
    }
  morsim__jw_object_end(jw);

  /* The record as get_local_data writes it: sensors start with the
   * timestamp the framework adds (morsim__object_encode). */
  morsim__jw_key(jw, "fields");
  morsim__jw_array_begin(jw);
  if (t->kind == MORSIM_KIND_SENSOR) {
    static const morsim__field timestamp = {
        .name = "timestamp", .type = MORSIM__F_DOUBLE, .doc = "number of seconds in simulated time",
        .unit = "s"};
    static const double zero = 0.0;
    write_field(jw, &timestamp, &zero, 0);
  }
  for (int i = 0; i < t->nfields; i++) write_field(jw, &t->fields[i], fresh.state, 0);
  morsim__jw_array_end(jw);

  morsim__jw_key(jw, "properties");
  morsim__jw_array_begin(jw);
  /* MORSE's properties, in its order. Builder-only ones are not among
   * them (a robot's mass and friction: its "robot" entry). */
  for (int i = 0; i < morsim__type_nprops(t); i++)
    if (!morsim__type_prop(t, i)->builder_only)
      write_field(jw, morsim__type_prop(t, i), fresh.state, 1);
  morsim__jw_array_end(jw);

  morsim__jw_key(jw, "services");
  morsim__jw_array_begin(jw);
  for (int i = 0; i < t->nservices; i++) write_service(jw, &t->services[i]);
  morsim__jw_array_end(jw);

  /* What alter() accepts on this type: each name once (several tables may
   * share a name, one per type). */
  morsim__jw_key(jw, "modifiers");
  morsim__jw_array_begin(jw);
  for (int i = 0; i < morsim__modifier_count(); i++) {
    const morsim__modifier *m = morsim__modifier_at(i);
    if (!morsim__modifier_applies(m, t)) continue;
    int seen = 0;
    for (int j = 0; j < i && !seen; j++)
      seen = morsim__modifier_applies(morsim__modifier_at(j), t) &&
             strcmp(morsim__modifier_at(j)->name, m->name) == 0;
    if (!seen) morsim__jw_string(jw, m->name);
  }
  morsim__jw_array_end(jw);

  if (t->robot) {
    morsim__jw_key(jw, "robot");
    write_robot(jw, t->robot);
  }
  morsim__jw_object_end(jw);
  free(fresh.state);
  return 0;
}

int morsim_type_describe(int index, char *buf, size_t len) {
  const morsim__type *t = morsim__type_at(index);
  if (!t) return MORSIM_EINVAL;
  morsim__buf out = MORSIM__BUF_INIT;
  morsim__jw jw;
  morsim__jw_init(&jw, &out);
  int rc = morsim__type_describe_json(&jw, t);
  if (rc == 0 && (out.oom || jw.error || !out.data)) rc = MORSIM_ENOMEM;
  if (rc == 0 && out.len > (size_t)0x7fffffff) rc = MORSIM_ENOMEM;
  if (rc == 0) {
    rc = (int)out.len;
    if (!buf) {
      if (len) rc = MORSIM_EINVAL; /* (NULL, 0) only asks for the length */
    } else if (len > out.len) {
      memcpy(buf, out.data, out.len + 1);
    } else {
      rc = MORSIM_ESHORT;
    }
  }
  morsim__buf_free(&out);
  return rc;
}

/* One modifier table: its names, the types it applies to, its parameters
 * with their defaults. */
static int write_modifier(morsim__jw *jw, const morsim__modifier *m) {
  void *defaults = calloc(1, m->state_size ? m->state_size : 1);
  if (!defaults) return MORSIM_ENOMEM;
  morsim__modifier_defaults(m, defaults);
  morsim__jw_object_begin(jw);
  key_string(jw, "name", m->name);
  key_string(jw, "morse_class", m->morse_class);
  key_string(jw, "doc", m->doc ? m->doc : "");
  morsim__jw_key(jw, "types");
  morsim__jw_array_begin(jw);
  for (const char *const *t = m->types; t && *t; t++) morsim__jw_string(jw, *t);
  morsim__jw_array_end(jw);
  morsim__jw_key(jw, "params");
  morsim__jw_array_begin(jw);
  for (int i = 0; i < m->nparams; i++) write_field(jw, &m->params[i], defaults, 1);
  morsim__jw_array_end(jw);
  morsim__jw_object_end(jw);
  free(defaults);
  return 0;
}

/* The whole catalogue, built once. */
static pthread_once_t catalogue_once = PTHREAD_ONCE_INIT;
static char *catalogue_text;

static void build_catalogue(void) {
  morsim__buf out = MORSIM__BUF_INIT;
  morsim__jw jw;
  morsim__jw_init(&jw, &out);
  morsim__jw_object_begin(&jw);
  key_string(&jw, "version", morsim_version_string());
  morsim__jw_key(&jw, "types");
  morsim__jw_array_begin(&jw);
  int rc = 0;
  for (int i = 0; i < morsim__type_count() && rc == 0; i++)
    rc = morsim__type_describe_json(&jw, morsim__type_at(i));
  morsim__jw_array_end(&jw);
  morsim__jw_key(&jw, "modifiers");
  morsim__jw_array_begin(&jw);
  for (int i = 0; i < morsim__modifier_count() && rc == 0; i++)
    rc = write_modifier(&jw, morsim__modifier_at(i));
  morsim__jw_array_end(&jw);
  morsim__jw_object_end(&jw);
  if (rc == 0 && !out.oom && !jw.error && out.data) {
    catalogue_text = out.data; /* kept for the life of the process */
    return;
  }
  morsim__buf_free(&out);
}

const char *morsim_types_json(void) {
  pthread_once(&catalogue_once, build_catalogue);
  return catalogue_text;
}
