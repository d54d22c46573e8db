/* The generic half of every component: defaults, properties, encoding,
 * command merging and scheduling, all driven by the type's tables. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "components/component.h"
#include "proto/jsonin.h"

static void *at(const void *base, const morsim__field *f) {
  return (char *)base + f->offset;
}

static int *count_at(const void *base, const morsim__field *f) {
  return (int *)(void *)((char *)base + f->count);
}

static int has_range(const morsim__field *f) { return f->min < f->max; }

static int in_range(const morsim__field *f, double v) {
  return !has_range(f) || (v >= f->min && v <= f->max);
}

/* A finite JSON number in the field's range: 1, 0 (not one), -1 (out of
 * range, *bad = it). Infinity and NaN (1e999 parses to inf) never reach
 * physics: out of a range, or not a number where there is none; only a
 * field marked `infinite` takes +Infinity. */
static int take_number(const morsim__field *f, const cJSON *v, double *out, double *bad) {
  if (!cJSON_IsNumber(v)) return 0;
  if (f->infinite && isinf(v->valuedouble) && v->valuedouble > 0) {
    *out = v->valuedouble;
    return 1;
  }
  if (!isfinite(v->valuedouble) && !has_range(f)) return 0;
  if (!isfinite(v->valuedouble) || !in_range(f, v->valuedouble)) {
    *bad = v->valuedouble;
    return -1;
  }
  *out = v->valuedouble;
  return 1;
}

/* ------------------------------------------------------ scalar types */

static void double_default(void *base, const morsim__field *f) { *(double *)at(base, f) = f->def; }

static int double_take(void *base, const morsim__field *f, const cJSON *v, double *bad) {
  double d;
  int rc = take_number(f, v, &d, bad);
  if (rc == 1) *(double *)at(base, f) = d;
  return rc;
}

static void double_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  morsim__jw_double(jw, *(const double *)at(base, f));
}

static void int_default(void *base, const morsim__field *f) {
  *(long long *)at(base, f) = (long long)f->def;
}

static int int_take(void *base, const morsim__field *f, const cJSON *v, double *bad) {
  if (!cJSON_IsNumber(v) || v->valuedouble != floor(v->valuedouble) ||
      fabs(v->valuedouble) > 9007199254740992.0)
    return 0;
  if (!in_range(f, v->valuedouble)) {
    *bad = v->valuedouble;
    return -1;
  }
  *(long long *)at(base, f) = (long long)v->valuedouble;
  return 1;
}

static void int_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  morsim__jw_int(jw, *(const long long *)at(base, f));
}

static void bool_default(void *base, const morsim__field *f) { *(int *)at(base, f) = f->def != 0; }

/* A boolean is a number in Python (and MORSE's bool() takes any). */
static int bool_take(void *base, const morsim__field *f, const cJSON *v, double *bad) {
  (void)bad;
  if (cJSON_IsBool(v)) {
    *(int *)at(base, f) = cJSON_IsTrue(v);
    return 1;
  }
  if (cJSON_IsNumber(v) && isfinite(v->valuedouble)) {
    *(int *)at(base, f) = v->valuedouble != 0;
    return 1;
  }
  return 0;
}

static void bool_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  morsim__jw_bool(jw, *(const int *)at(base, f) != 0);
}

static void string_default(void *base, const morsim__field *f) {
  if (f->size) snprintf(at(base, f), f->size, "%s", f->def_str ? f->def_str : "");
}

static int string_take(void *base, const morsim__field *f, const cJSON *v, double *bad) {
  if (!cJSON_IsString(v)) return 0;
  size_t len = strlen(v->valuestring);
  if (len >= f->size) {
    *bad = (double)len;
    return -2;
  }
  memcpy(at(base, f), v->valuestring, len + 1);
  return 1;
}

static void string_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  morsim__jw_string(jw, at(base, f));
}

/* [a, b, c]: all of them or nothing. */
static int take_vec(const cJSON *v, double *out, int n) {
  if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != n) return 0;
  int i = 0;
  for (const cJSON *e = v->child; e; e = e->next, i++) {
    if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) return 0;
    out[i] = e->valuedouble;
  }
  return 1;
}

static void vec3_default(void *base, const morsim__field *f) {
  memset(at(base, f), 0, 3 * sizeof(double));
}

static int vec3_take(void *base, const morsim__field *f, const cJSON *v, double *bad) {
  (void)bad;
  double tmp[3];
  if (!take_vec(v, tmp, 3)) return 0;
  memcpy(at(base, f), tmp, sizeof tmp);
  return 1;
}

static void vec3_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  morsim__jw_vec(jw, at(base, f), 3);
}

/* {"k": number, ...} onto `vals`: keys left out keep their value. */
static int take_keyed(const cJSON *v, const char *const *keys, int n, double *vals) {
  if (!cJSON_IsObject(v)) return 0;
  double tmp[4];
  memcpy(tmp, vals, (size_t)n * sizeof(double));
  for (int i = 0; i < n; i++) {
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(v, keys[i]);
    if (!c) continue;
    if (!cJSON_IsNumber(c) || !isfinite(c->valuedouble)) return 0;
    tmp[i] = c->valuedouble;
  }
  memcpy(vals, tmp, (size_t)n * sizeof(double));
  return 1;
}

static int euler_take(void *base, const morsim__field *f, const cJSON *v, double *bad) {
  (void)bad;
  static const char *const keys[3] = {"roll", "pitch", "yaw"};
  return take_keyed(v, keys, 3, at(base, f));
}

static void euler_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  const double *e = at(base, f);
  morsim__jw_euler(jw, e[2], e[1], e[0]);
}

static void quat_default(void *base, const morsim__field *f) {
  double *q = at(base, f);
  q[0] = q[1] = q[2] = 0;
  q[3] = 1;
}

static int quat_take(void *base, const morsim__field *f, const cJSON *v, double *bad) {
  (void)bad;
  static const char *const keys[4] = {"x", "y", "z", "w"};
  return take_keyed(v, keys, 4, at(base, f));
}

static void quat_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  morsim__jw_quat(jw, at(base, f));
}

/* ----------------------------------------------------- lists and maps */

/* Lists start empty. */
static void list_default(void *base, const morsim__field *f) { *count_at(base, f) = 0; }

/* A list value replaces the whole list, or nothing when any element is
 * refused. Elements are checked before anything is written. */
static int list_length(const morsim__field *f, const cJSON *v, double *bad) {
  int n = cJSON_GetArraySize(v);
  if ((size_t)n > f->size) {
    *bad = n;
    return -2;
  }
  return 1;
}

static int numbers_take(void *base, const morsim__field *f, const cJSON *v, double *bad) {
  if (!cJSON_IsArray(v)) return 0;
  int rc = list_length(f, v, bad);
  if (rc != 1) return rc;
  double d;
  for (const cJSON *e = v->child; e; e = e->next)
    if ((rc = take_number(f, e, &d, bad)) != 1) return rc;
  double *out = at(base, f);
  int i = 0;
  for (const cJSON *e = v->child; e; e = e->next) out[i++] = e->valuedouble;
  *count_at(base, f) = i;
  return 1;
}

static void numbers_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  morsim__jw_vec(jw, at(base, f), (size_t)*count_at(base, f));
}

static int points_take(void *base, const morsim__field *f, const cJSON *v, double *bad) {
  if (!cJSON_IsArray(v)) return 0;
  int rc = list_length(f, v, bad);
  if (rc != 1) return rc;
  double p[3];
  for (const cJSON *e = v->child; e; e = e->next) {
    if (!take_vec(e, p, 3)) return 0;
    for (const cJSON *c = e->child; c; c = c->next)
      if ((rc = take_number(f, c, p, bad)) != 1) return rc;
  }
  double(*out)[3] = at(base, f);
  int i = 0;
  for (const cJSON *e = v->child; e; e = e->next) take_vec(e, out[i++], 3);
  *count_at(base, f) = i;
  return 1;
}

static void points_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  const double(*p)[3] = at(base, f);
  morsim__jw_array_begin(jw);
  for (int i = 0; i < *count_at(base, f); i++) morsim__jw_vec(jw, p[i], 3);
  morsim__jw_array_end(jw);
}

static int named_take(void *base, const morsim__field *f, const cJSON *v, double *bad) {
  if (!cJSON_IsObject(v)) return 0;
  int rc = list_length(f, v, bad);
  if (rc != 1) return rc;
  double d;
  for (const cJSON *e = v->child; e; e = e->next) {
    if (strlen(e->string) >= sizeof ((morsim__named_value *)0)->name) return 0;
    if ((rc = take_number(f, e, &d, bad)) != 1) return rc;
  }
  morsim__named_value *out = at(base, f);
  int i = 0;
  for (const cJSON *e = v->child; e; e = e->next, i++) {
    strcpy(out[i].name, e->string);
    out[i].value = e->valuedouble;
  }
  *count_at(base, f) = i;
  return 1;
}

static void named_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  const morsim__named_value *nv = at(base, f);
  morsim__jw_object_begin(jw);
  for (int i = 0; i < *count_at(base, f); i++) {
    morsim__jw_key(jw, nv[i].name);
    morsim__jw_double(jw, nv[i].value);
  }
  morsim__jw_object_end(jw);
}

static char *element(const void *base, const morsim__field *f, int i) {
  return (char *)at(base, f) + (size_t)i * f->stride;
}

/* One record: its fields' defaults, then what the object gives (keys it
 * does not have are ignored, as in a stream line). An element refused for
 * any reason is the wrong shape: the ranges and sizes in messages are the
 * list's. */
static int record_take(void *elem, const morsim__field *f, const cJSON *v, double *bad) {
  if (!cJSON_IsObject(v)) return 0;
  for (int k = 0; k < f->nrecord; k++) morsim__field_set_default(elem, &f->record[k]);
  for (int k = 0; k < f->nrecord; k++) {
    const morsim__field *rf = &f->record[k];
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(v, rf->name);
    if (!c) continue;
    if (morsim__ftype_ops_of(rf->type)->take(elem, rf, c, bad) != 1) return 0;
  }
  return 1;
}

static int records_take(void *base, const morsim__field *f, const cJSON *v, double *bad) {
  if (!cJSON_IsArray(v)) return 0;
  int rc = list_length(f, v, bad);
  if (rc != 1) return rc;
  int n = cJSON_GetArraySize(v);
  /* Built aside, so that a refused element changes nothing. */
  char *tmp = n ? malloc((size_t)n * f->stride) : NULL;
  if (n && !tmp) return 0;
  int i = 0;
  for (const cJSON *e = v->child; e && rc == 1; e = e->next, i++)
    rc = record_take(tmp + (size_t)i * f->stride, f, e, bad);
  if (rc == 1) {
    if (n) memcpy(at(base, f), tmp, (size_t)n * f->stride);
    *count_at(base, f) = n;
  }
  free(tmp);
  return rc;
}

static void records_write(morsim__jw *jw, const morsim__field *f, const void *base) {
  morsim__jw_array_begin(jw);
  for (int i = 0; i < *count_at(base, f); i++) {
    const char *e = element(base, f, i);
    morsim__jw_object_begin(jw);
    for (int k = 0; k < f->nrecord; k++) {
      morsim__jw_key(jw, f->record[k].name);
      morsim__field_write(jw, &f->record[k], e);
    }
    morsim__jw_object_end(jw);
  }
  morsim__jw_array_end(jw);
}

static const morsim__ftype_ops ftype_ops[MORSIM__F__COUNT] = {
    [MORSIM__F_DOUBLE] = {"float", "a float", 1, double_default, double_take, double_write},
    [MORSIM__F_INT] = {"int", "an int", 1, int_default, int_take, int_write},
    [MORSIM__F_BOOL] = {"bool", "a bool", 0, bool_default, bool_take, bool_write},
    [MORSIM__F_STRING] = {"string", "a string", 0, string_default, string_take, string_write},
    [MORSIM__F_VEC3] = {"list", "a list of 3 numbers", 0, vec3_default, vec3_take, vec3_write},
    [MORSIM__F_EULER] = {"dict", "a dict of roll, pitch, yaw", 0, vec3_default, euler_take,
                         euler_write},
    [MORSIM__F_QUAT] = {"dict", "a dict of x, y, z, w", 0, quat_default, quat_take, quat_write},
    [MORSIM__F_NUMBERS] = {"list", "a list of numbers", 1, list_default, numbers_take,
                           numbers_write},
    [MORSIM__F_POINTS] = {"list", "a list of [x, y, z]", 1, list_default, points_take,
                          points_write},
    [MORSIM__F_NAMED] = {"dict", "a dict of names to numbers", 1, list_default, named_take,
                         named_write},
    [MORSIM__F_RECORDS] = {"list", "a list of records", 0, list_default, records_take,
                           records_write},
};

const morsim__ftype_ops *morsim__ftype_ops_of(morsim__ftype t) {
  return (unsigned)t < MORSIM__F__COUNT ? &ftype_ops[t] : &ftype_ops[MORSIM__F_DOUBLE];
}

const char *morsim__ftype_name(morsim__ftype t) {
  return (unsigned)t < MORSIM__F__COUNT ? ftype_ops[t].name : "?";
}

void morsim__field_set_default(void *state, const morsim__field *f) {
  morsim__ftype_ops_of(f->type)->set_default(state, f);
}

int morsim__field_take(void *state, const morsim__field *f, const cJSON *v) {
  double bad = 0;
  return morsim__ftype_ops_of(f->type)->take(state, f, v, &bad);
}

int morsim__field_parse(void *state, const morsim__field *f, const cJSON *v, morsim__buf *err) {
  const morsim__ftype_ops *ops = morsim__ftype_ops_of(f->type);
  double bad = 0;
  int rc = ops->take(state, f, v, &bad);
  if (rc == 1) return 0;
  if (rc == -1) {
    morsim__buf_printf(err, "must be from %g to %g, not %g", f->min, f->max, bad);
    return MORSIM_ERANGE;
  }
  if (rc == -2 && f->type == MORSIM__F_STRING) {
    morsim__buf_printf(err, "is at most %zu bytes long, not %.0f", f->size ? f->size - 1 : 0, bad);
    return MORSIM_ERANGE;
  }
  if (rc == -2) {
    morsim__buf_printf(err, "holds at most %zu elements, not %.0f", f->size, bad);
    return MORSIM_ERANGE;
  }
  morsim__buf_printf(err, "must be %s, not %s", ops->expect, morsim__json_type_name(v));
  return MORSIM_EINVAL;
}

void morsim__field_write(morsim__jw *jw, const morsim__field *f, const void *state) {
  if (f->encode) {
    f->encode(jw, f, state);
  } else {
    morsim__ftype_ops_of(f->type)->write(jw, f, state);
  }
}

int morsim__field_in_level(const morsim__field *f, const char *level) {
  if (!f->levels) return 1;
  for (const char *const *l = f->levels; *l; l++)
    if (level && strcmp(*l, level) == 0) return 1;
  return 0;
}

/* ------------------------------------------------------- properties */

int morsim__type_nprops(const morsim__type *t) {
  return (t->kind == MORSIM_KIND_ROBOT ? morsim__robot_nprops : 0) + t->nprops;
}

const morsim__field *morsim__type_prop(const morsim__type *t, int i) {
  if (t->kind == MORSIM_KIND_ROBOT) {
    if (i < morsim__robot_nprops) return &morsim__robot_props[i];
    i -= morsim__robot_nprops;
  }
  return i >= 0 && i < t->nprops ? &t->props[i] : NULL;
}

const char *morsim__object_class_name(const morsim__object *o) {
  const morsim__type *t = o->type;
  if (t->level_classes && t->levels && o->level)
    for (int i = 0; t->levels[i]; i++)
      if (t->levels[i] == o->level || strcmp(t->levels[i], o->level) == 0)
        return t->level_classes[i] ? t->level_classes[i] : t->morse_class ? t->morse_class : t->name;
  return t->morse_class ? t->morse_class : t->name;
}

morsim__robot_state *morsim__object_robot_state(const morsim__object *o) {
  return o->type->kind == MORSIM_KIND_ROBOT ? o->state : NULL;
}

morsim__buf *morsim__object_command(morsim__object *o) {
  if (!o->command && (o->command = malloc(sizeof *o->command)))
    *o->command = (morsim__buf)MORSIM__BUF_INIT;
  return o->command;
}

const morsim__xform morsim__object_identity = {{0, 0, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1}};

int morsim__object_set_local(morsim__object *o, const morsim__xform *t) {
  if (!o->local) {
    if (memcmp(t, &morsim__object_identity, sizeof *t) == 0) return 0;
    if (!(o->local = malloc(sizeof *o->local))) return MORSIM_ENOMEM;
  }
  memmove(o->local, t, sizeof *t);
  return 0;
}

void morsim__object_apply_defaults(morsim__object *o) {
  const morsim__type *t = o->type;
  for (int i = 0; i < t->nfields; i++) morsim__field_set_default(o->state, &t->fields[i]);
  for (int i = 0; i < morsim__type_nprops(t); i++)
    morsim__field_set_default(o->state, morsim__type_prop(t, i));
  morsim__robot_state *rs = morsim__object_robot_state(o);
  if (rs && t->robot) {
    /* The robot's model gives its properties' defaults. */
    rs->mass = t->robot->body.mass;
    rs->friction = t->robot->body.friction;
    rs->no_gravity = t->robot->body.no_gravity != 0;
    rs->ground_robot = t->robot->ground_robot != 0;
  }
}

const morsim__field *morsim__object_find_property(const morsim__object *o, const char *name) {
  for (int i = 0; i < morsim__type_nprops(o->type); i++) {
    const morsim__field *f = morsim__type_prop(o->type, i);
    if (strcmp(f->name, name) == 0) return f;
  }
  return NULL;
}

static int set_property(morsim__object *o, const char *prop, const cJSON *value, morsim__buf *err,
                        int builder) {
  const morsim__field *f = morsim__object_find_property(o, prop);
  if (!f || (f->builder_only && !builder)) {
    morsim__buf_printf(err, "Property %s does not exist for object %s", prop, o->name);
    return MORSIM_ENOPROP;
  }
  size_t mark = err->len;
  morsim__buf_printf(err, "Property %s of %s ", prop, o->name);
  int rc = morsim__field_parse(o->state, f, value, err);
  if (rc < 0) return rc;
  err->len = mark; /* taken: nothing to say */
  if (err->data) err->data[mark] = '\0';
  if (f->changed) f->changed(o, f);
  return 0;
}

int morsim__object_set_property(morsim__object *o, const char *prop, const cJSON *value,
                                morsim__buf *err) {
  return set_property(o, prop, value, err, 0);
}

int morsim__object_configure_property(morsim__object *o, const char *prop, const cJSON *value,
                                      morsim__buf *err) {
  return set_property(o, prop, value, err, 1);
}

morsim__object_cold *morsim__object_cold_make(morsim__object *o) {
  if (!o->cold) o->cold = calloc(1, sizeof *o->cold);
  return o->cold;
}

int morsim__object_set_game_property(morsim__object *o, const char *prop, const cJSON *value) {
  morsim__object_cold *c = morsim__object_cold_make(o);
  if (!c) return MORSIM_ENOMEM;
  if (!c->game_props && !(c->game_props = cJSON_CreateObject())) return MORSIM_ENOMEM;
  cJSON *copy = cJSON_Duplicate(value, 1);
  if (!copy) return MORSIM_ENOMEM;
  if (cJSON_GetObjectItemCaseSensitive(c->game_props, prop)) {
    cJSON_ReplaceItemInObjectCaseSensitive(c->game_props, prop, copy);
  } else if (!cJSON_AddItemToObject(c->game_props, prop, copy)) {
    cJSON_Delete(copy);
    return MORSIM_ENOMEM;
  }
  return 0;
}

const cJSON *morsim__object_game_property(const morsim__object *o, const char *prop) {
  const cJSON *props = morsim__object_game_props_(o);
  return props ? cJSON_GetObjectItemCaseSensitive(props, prop) : NULL;
}

/* A JSON value as json.dumps writes it (integral numbers as ints, as
 * Python kept them). */
static void write_json(morsim__jw *jw, const cJSON *v) {
  if (cJSON_IsBool(v)) {
    morsim__jw_bool(jw, cJSON_IsTrue(v));
  } else if (cJSON_IsNumber(v)) {
    double d = v->valuedouble;
    if (d == floor(d) && fabs(d) <= 9007199254740992.0) {
      morsim__jw_int(jw, (long long)d);
    } else {
      morsim__jw_double(jw, d);
    }
  } else if (cJSON_IsString(v)) {
    morsim__jw_string(jw, v->valuestring);
  } else if (cJSON_IsArray(v) || cJSON_IsObject(v)) {
    int obj = cJSON_IsObject(v);
    if (obj) {
      morsim__jw_object_begin(jw);
    } else {
      morsim__jw_array_begin(jw);
    }
    for (const cJSON *c = v->child; c; c = c->next) {
      if (obj) morsim__jw_key(jw, c->string);
      write_json(jw, c);
    }
    if (obj) {
      morsim__jw_object_end(jw);
    } else {
      morsim__jw_array_end(jw);
    }
  } else {
    morsim__jw_null(jw);
  }
}

int morsim__object_write_game_property(morsim__jw *jw, const morsim__object *o, const char *prop) {
  const cJSON *v = morsim__object_game_property(o, prop);
  if (!v) return MORSIM_ENOPROP;
  write_json(jw, v);
  return 0;
}

/* ------------------------------------------------------------ record */

void morsim__object_encode(const morsim__object *o, morsim__jw *jw) {
  morsim__jw_object_begin(jw);
  if (o->type->kind == MORSIM_KIND_SENSOR) {
    morsim__jw_key(jw, "timestamp");
    morsim__jw_double(jw, o->timestamp);
  }
  for (int i = 0; i < o->type->nfields; i++) {
    const morsim__field *f = &o->type->fields[i];
    if (!morsim__field_in_level(f, o->level)) continue;
    morsim__jw_key(jw, f->name);
    morsim__field_write(jw, f, o->state);
  }
  morsim__jw_object_end(jw);
}

int morsim__object_merge(morsim__object *o, const char *line, size_t len, morsim__buf *err) {
  morsim__json_error jerr;
  cJSON *root = morsim__json_parse(line, len, &jerr);
  if (!root) {
    morsim__buf_printf(err, "invalid JSON: %s: ", jerr.what);
    morsim__json_where(err, line, len, jerr.offset);
    return -1;
  }
  if (!cJSON_IsObject(root)) {
    morsim__buf_printf(err, "expected a JSON object, not %s", morsim__json_type_name(root));
    cJSON_Delete(root);
    return -1;
  }
  int taken = 0;
  for (const cJSON *item = root->child; item; item = item->next) {
    const morsim__field *f = NULL;
    for (int i = 0; i < o->type->nfields && !f; i++) {
      if (morsim__field_in_level(&o->type->fields[i], o->level) &&
          strcmp(o->type->fields[i].name, item->string) == 0)
        f = &o->type->fields[i];
    }
    if (!f) continue; /* unknown keys are ignored, as documented */
    size_t mark = err->len;
    if (mark) morsim__buf_puts(err, "; ");
    morsim__buf_printf(err, "'%s' ", f->name);
    if (morsim__field_parse(o->state, f, item, err) == 0) {
      err->len = mark; /* taken: nothing to say */
      if (err->data) err->data[mark] = '\0';
      taken++;
      continue;
    }
    morsim__buf_puts(err, " (ignored)");
  }
  cJSON_Delete(root);
  return taken;
}

int morsim__object_due(morsim__object *o, uint64_t tick, double tick_rate) {
  if (!o->has_run) {
    o->has_run = 1;
    o->first_tick = tick;
    return 1;
  }
  double f = o->frequency;
  if (!(f > 0) || f >= tick_rate) return 1;
  /* Runs when the count of whole periods elapsed since its first call goes
   * up: exact in ticks, so no drift whatever the ratio. */
  uint64_t i = tick - o->first_tick;
  return (uint64_t)floor((double)i * f / tick_rate) != (uint64_t)floor((double)(i - 1) * f / tick_rate);
}

/* What the mounts of `o` (its parent chain) do to it, in the robot's
 * frame: identity when it sits on the robot or every mount is at rest. */
static void mount_xform(const morsim__object *o, morsim__xform *out) {
  morsim__xform_identity(out);
  /* bounded: a chain longer than the world's objects would be a cycle */
  int depth = 0;
  for (const morsim__object *p = o->parent; p && depth < 64; p = p->parent, depth++) {
    if (!p->type->child_xform) continue;
    morsim__xform m, id, at_rest_inv, a, b, moved;
    p->type->child_xform(p, &m);
    /* p.local * m * p.local^-1, then the mounts below p apply after */
    morsim__xform_identity(&id);
    morsim__xform_relative(morsim__object_local(p), &id, &at_rest_inv);
    morsim__xform_compose(morsim__object_local(p), &m, &a);
    morsim__xform_compose(&a, &at_rest_inv, &b);
    morsim__xform_compose(&b, out, &moved);
    *out = moved;
  }
}

/* morsim__xform_compose(a, identity, out), the same bits without the
 * matrix product: each element of the product is one element of `a`
 * (times 1, exact) plus the row's others times +0 (for `p`: a's position
 * plus a's row times +0). A finite x plus zeros is x when x is not zero,
 * and a sum of zeros is -0 only when every term is, so these sums give
 * the same bits in whatever order they are added (FMA or not: every
 * product is exact). A non-finite `a` (x * 0 is NaN) is left to the
 * product. */
int morsim__xform_compose_identity(const morsim__xform *a, morsim__xform *out) {
  const double *R = a->R, *p = a->p;
  /* Unrolled: a Pose computes this on every tick. */
  double z0 = R[0] * 0.0, z1 = R[1] * 0.0, z2 = R[2] * 0.0;
  double z3 = R[3] * 0.0, z4 = R[4] * 0.0, z5 = R[5] * 0.0;
  double z6 = R[6] * 0.0, z7 = R[7] * 0.0, z8 = R[8] * 0.0;
  double all = ((z0 + z1) + (z2 + z3)) + ((z4 + z5) + (z6 + z7)) + (z8 + (p[0] + p[1] + p[2]) * 0.0);
  if (!(all == 0.0)) return 0; /* NaN: something is not finite */
  out->R[0] = R[0] + (z1 + z2);
  out->R[1] = R[1] + (z0 + z2);
  out->R[2] = R[2] + (z0 + z1);
  out->R[3] = R[3] + (z4 + z5);
  out->R[4] = R[4] + (z3 + z5);
  out->R[5] = R[5] + (z3 + z4);
  out->R[6] = R[6] + (z7 + z8);
  out->R[7] = R[7] + (z6 + z8);
  out->R[8] = R[8] + (z6 + z7);
  out->p[0] = p[0] + (z0 + z1 + z2);
  out->p[1] = p[1] + (z3 + z4 + z5);
  out->p[2] = p[2] + (z6 + z7 + z8);
  return 1;
}

void morsim__object_world_xform(const morsim__object *o, morsim__xform *out) {
  if (o->body) {
    morsim__body_get_xform(o->body, out);
    return;
  }
  /* A component at its robot's origin (most of them: Pose, the motion
   * actuators): the robot's pose, as composing with the identity gives it. */
  if (!o->local && !o->parent && o->robot && o->robot->body) {
    morsim__xform r;
    morsim__body_get_xform(o->robot->body, &r);
    if (morsim__xform_compose_identity(&r, out)) return;
    morsim__xform_compose(&r, &morsim__object_identity, out);
    return;
  }
  morsim__xform local = *morsim__object_local(o);
  if (o->parent) {
    morsim__xform mount;
    mount_xform(o, &mount);
    morsim__xform_compose(&mount, morsim__object_local(o), &local);
  }
  if (o->robot && o->robot->body) {
    morsim__xform r;
    morsim__body_get_xform(o->robot->body, &r);
    morsim__xform_compose(&r, &local, out);
    return;
  }
  /* A robot without a body (FakeRobot, or before the world is built) is
   * at its builder pose, and its components ride on it. */
  if (o->robot) {
    morsim__xform_compose(morsim__object_local(o->robot), &local, out);
    return;
  }
  *out = local;
}

void morsim__object_velocity(const morsim__object *o, double lin[3], double ang[3]) {
  const morsim__body *b = o->body ? o->body : o->robot ? o->robot->body : NULL;
  if (b) {
    morsim__body_get_velocity(b, lin, ang);
    return;
  }
  for (int i = 0; i < 3; i++) lin[i] = ang[i] = 0;
}

void morsim__robot_apply_speed(morsim__object *self, const morsim__ctx *ctx, const double lin[3],
                               const double ang[3]) {
  morsim__object *robot = self->robot;
  if (!robot || !robot->body) return;
  /* A robot pinned on this tick (Teleport) is not driven. */
  if (morsim__robot_forced(robot, ctx) & MORSIM__FORCED_POSITION) return;
  const morsim__robot_state *rs = morsim__object_robot_state(robot);
  int ground = rs->ground_robot;
  /* The command lasts until the actuator's next run: a 60 Hz actuator in a
   * 120 Hz world drives on every tick, not every other one. */
  double ticks = self->frequency > 0 ? 1.0 / (self->frequency * ctx->dt) : 1.0;
  int steps = ticks > 1.0 ? (int)ceil(fmin(ticks, 1e9) - 1e-9) : 1;
  /* MORSE's NoGravity compensation, for as long as the command lasts
   * (a lift_only body: the RMax, the Submarine; physics.h). */
  if (rs->no_gravity && robot->type->robot->body.lift_only) morsim__body_lift(robot->body, steps);
  if (lin[0] == 0 && lin[1] == 0 && lin[2] == 0 && ang[0] == 0 && ang[1] == 0 && ang[2] == 0) {
    morsim__body_hold(robot->body, ground);
    return;
  }
  /* A kinematic-mode body takes the body-frame command as it is. */
  if (morsim__body_drive_local(robot->body, lin, ang, steps) == 0) return;
  morsim__xform t;
  morsim__body_get_xform(robot->body, &t);
  double wl[3], wa[3], cur[3];
  morsim__rotate(t.R, lin, wl);
  morsim__rotate(t.R, ang, wa);
  if (ground) {
    /* MORSE: a ground robot cannot command its world vz, wx and wy. */
    double cur_ang[3];
    morsim__body_get_velocity(robot->body, cur, cur_ang);
    wl[2] = cur[2];
    wa[0] = cur_ang[0];
    wa[1] = cur_ang[1];
  }
  morsim__body_drive(robot->body, wl, wa, steps);
}
