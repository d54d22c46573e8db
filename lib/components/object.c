/* The generic half of every component: defaults, properties, encoding,
 * command merging and scheduling, all driven by the type's tables. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "components/component.h"
#include "proto/jsonin.h"

static void *at(const void *state, const morsim__field *f) {
  return (char *)state + f->offset;
}

static void set_default(void *state, const morsim__field *f) {
  void *p = at(state, f);
  switch (f->type) {
    case MORSIM__F_DOUBLE:
      *(double *)p = f->def;
      break;
    case MORSIM__F_INT:
      *(long long *)p = (long long)f->def;
      break;
    case MORSIM__F_BOOL:
      *(int *)p = f->def != 0;
      break;
    case MORSIM__F_STRING: {
      char *s = p;
      snprintf(s, f->size, "%s", f->def_str ? f->def_str : "");
      break;
    }
    case MORSIM__F_VEC3:
    case MORSIM__F_EULER:
      memset(p, 0, 3 * sizeof(double));
      break;
    case MORSIM__F_QUAT: {
      double *q = p;
      q[0] = q[1] = q[2] = 0;
      q[3] = 1;
      break;
    }
  }
}

void morsim__object_apply_defaults(morsim__object *o) {
  for (int i = 0; i < o->type->nfields; i++) set_default(o->state, &o->type->fields[i]);
  for (int i = 0; i < o->type->nprops; i++) set_default(o->state, &o->type->props[i]);
}

const morsim__field *morsim__object_find_property(const morsim__object *o, const char *name) {
  for (int i = 0; i < o->type->nprops; i++)
    if (strcmp(o->type->props[i].name, name) == 0) return &o->type->props[i];
  return NULL;
}

static int has_range(const morsim__field *f) { return f->min < f->max; }

static int in_range(const morsim__field *f, double v) {
  return !has_range(f) || (v >= f->min && v <= f->max);
}

/* Takes a JSON value into a field if its type fits. 1 taken, 0 refused
 * (the wrong type), -1 refused (a number out of the field's range). */
static int take(void *state, const morsim__field *f, const cJSON *v) {
  void *p = at(state, f);
  switch (f->type) {
    case MORSIM__F_DOUBLE:
      /* Infinity and NaN (1e999 parses to inf) never reach physics. */
      if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble)) return 0;
      if (!in_range(f, v->valuedouble)) return -1;
      *(double *)p = v->valuedouble;
      return 1;
    case MORSIM__F_INT:
      if (!cJSON_IsNumber(v) || v->valuedouble != floor(v->valuedouble) ||
          fabs(v->valuedouble) > 9007199254740992.0)
        return 0;
      if (!in_range(f, v->valuedouble)) return -1;
      *(long long *)p = (long long)v->valuedouble;
      return 1;
    case MORSIM__F_BOOL:
      if (cJSON_IsBool(v)) {
        *(int *)p = cJSON_IsTrue(v);
        return 1;
      }
      if (cJSON_IsNumber(v) && isfinite(v->valuedouble)) {
        *(int *)p = v->valuedouble != 0;
        return 1;
      }
      return 0;
    case MORSIM__F_STRING:
      if (!cJSON_IsString(v) || strlen(v->valuestring) >= f->size) return 0;
      strcpy(p, v->valuestring);
      return 1;
    case MORSIM__F_VEC3: {
      if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 3) return 0;
      double tmp[3];
      int i = 0;
      for (const cJSON *e = v->child; e; e = e->next, i++) {
        if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) return 0;
        tmp[i] = e->valuedouble;
      }
      memcpy(p, tmp, sizeof tmp);
      return 1;
    }
    case MORSIM__F_EULER: {
      if (!cJSON_IsObject(v)) return 0;
      static const char *keys[3] = {"roll", "pitch", "yaw"};
      double *e = p, tmp[3] = {e[0], e[1], e[2]};
      for (int i = 0; i < 3; i++) {
        const cJSON *c = cJSON_GetObjectItemCaseSensitive(v, keys[i]);
        if (!c) continue;
        if (!cJSON_IsNumber(c) || !isfinite(c->valuedouble)) return 0;
        tmp[i] = c->valuedouble;
      }
      memcpy(e, tmp, sizeof tmp);
      return 1;
    }
    case MORSIM__F_QUAT: {
      if (!cJSON_IsObject(v)) return 0;
      static const char *keys[4] = {"x", "y", "z", "w"};
      double *q = p, tmp[4] = {q[0], q[1], q[2], q[3]};
      for (int i = 0; i < 4; i++) {
        const cJSON *c = cJSON_GetObjectItemCaseSensitive(v, keys[i]);
        if (!c) continue;
        if (!cJSON_IsNumber(c) || !isfinite(c->valuedouble)) return 0;
        tmp[i] = c->valuedouble;
      }
      memcpy(q, tmp, sizeof tmp);
      return 1;
    }
  }
  return 0;
}

void morsim__field_set_default(void *state, const morsim__field *f) { set_default(state, f); }

int morsim__field_take(void *state, const morsim__field *f, const cJSON *v) {
  return take(state, f, v);
}

const char *morsim__ftype_name(morsim__ftype t) {
  switch (t) {
    case MORSIM__F_DOUBLE:
      return "float";
    case MORSIM__F_INT:
      return "int";
    case MORSIM__F_BOOL:
      return "bool";
    case MORSIM__F_STRING:
      return "string";
    case MORSIM__F_VEC3:
      return "list";
    case MORSIM__F_EULER:
    case MORSIM__F_QUAT:
      return "dict";
  }
  return "?";
}

int morsim__object_set_property(morsim__object *o, const char *prop, const cJSON *value,
                                morsim__buf *err) {
  const morsim__field *f = morsim__object_find_property(o, prop);
  if (!f) {
    morsim__buf_printf(err, "Property %s does not exist for object %s", prop, o->name);
    return MORSIM_ENOPROP;
  }
  int taken = take(o->state, f, value);
  if (taken < 0) {
    morsim__buf_printf(err, "Property %s of %s must be from %g to %g, not %g", prop, o->name,
                       f->min, f->max, value->valuedouble);
    return MORSIM_ERANGE;
  }
  if (!taken) {
    morsim__buf_printf(err, "Property %s of %s must be a %s, not %s", prop, o->name,
                       morsim__ftype_name(f->type), morsim__json_type_name(value));
    return MORSIM_EINVAL;
  }
  return 0;
}

void morsim__field_write(morsim__jw *jw, const morsim__field *f, const void *state) {
  const void *p = at(state, f);
  switch (f->type) {
    case MORSIM__F_DOUBLE:
      morsim__jw_double(jw, *(const double *)p);
      break;
    case MORSIM__F_INT:
      morsim__jw_int(jw, *(const long long *)p);
      break;
    case MORSIM__F_BOOL:
      morsim__jw_bool(jw, *(const int *)p != 0);
      break;
    case MORSIM__F_STRING:
      morsim__jw_string(jw, p);
      break;
    case MORSIM__F_VEC3:
      morsim__jw_vec(jw, p, 3);
      break;
    case MORSIM__F_EULER: {
      const double *e = p;
      morsim__jw_euler(jw, e[2], e[1], e[0]);
      break;
    }
    case MORSIM__F_QUAT:
      morsim__jw_quat(jw, p);
      break;
  }
}

static int level_matches(const morsim__object *o, const morsim__field *f) {
  return f->level == NULL || (o->level && strcmp(o->level, f->level) == 0);
}

void morsim__object_encode(const morsim__object *o, morsim__jw *jw) {
  morsim__jw_object_begin(jw);
  if (o->type->kind == MORSIM_KIND_SENSOR) {
    morsim__jw_key(jw, "timestamp");
    morsim__jw_double(jw, o->timestamp);
  }
  for (int i = 0; i < o->type->nfields; i++) {
    const morsim__field *f = &o->type->fields[i];
    if (!level_matches(o, f)) continue;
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
    for (int i = 0; i < o->type->nfields; i++) {
      if (level_matches(o, &o->type->fields[i]) &&
          strcmp(o->type->fields[i].name, item->string) == 0) {
        f = &o->type->fields[i];
        break;
      }
    }
    if (!f) continue; /* unknown keys are ignored, as documented */
    int ok = take(o->state, f, item);
    if (ok > 0) {
      taken++;
      continue;
    }
    if (err->len) morsim__buf_puts(err, "; ");
    if (ok < 0) {
      morsim__buf_printf(err, "'%s' must be from %g to %g, not %g (ignored)", f->name, f->min,
                         f->max, item->valuedouble);
    } else {
      morsim__buf_printf(err, "'%s' must be a %s, not %s (ignored)", f->name,
                         morsim__ftype_name(f->type), morsim__json_type_name(item));
    }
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

void morsim__object_world_xform(const morsim__object *o, morsim__xform *out) {
  if (o->body) {
    morsim__body_get_xform(o->body, out);
    return;
  }
  if (o->robot && o->robot->body) {
    morsim__xform r;
    morsim__body_get_xform(o->robot->body, &r);
    morsim__xform_compose(&r, &o->local, out);
    return;
  }
  *out = o->local;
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
  /* MORSE's GroundRobot property when the type has it (set_property
   * changes it), otherwise the robot model's */
  const morsim__field *gp = morsim__object_find_property(robot, "GroundRobot");
  int ground = gp && gp->type == MORSIM__F_BOOL && robot->state
                   ? *(const int *)(const void *)((const char *)robot->state + gp->offset) != 0
                   : robot->type->robot && robot->type->robot->ground_robot;
  if (lin[0] == 0 && lin[1] == 0 && lin[2] == 0 && ang[0] == 0 && ang[1] == 0 && ang[2] == 0) {
    morsim__body_hold(robot->body, ground);
    return;
  }
  morsim__xform t;
  morsim__body_get_xform(robot->body, &t);
  double wl[3], wa[3], cur[3];
  morsim__rotate(t.R, lin, wl);
  morsim__rotate(t.R, ang, wa);
  if (ground) {
    morsim__body_get_velocity(robot->body, cur, NULL);
    wl[2] = cur[2];
  }
  /* The command lasts until the actuator's next run: a 60 Hz actuator in a
   * 120 Hz world drives on every tick, not every other one. */
  double ticks = self->frequency > 0 ? 1.0 / (self->frequency * ctx->dt) : 1.0;
  int steps = ticks > 1.0 ? (int)ceil(fmin(ticks, 1e9) - 1e-9) : 1;
  morsim__body_drive(robot->body, wl, wa, steps);
}
