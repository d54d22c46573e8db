/*
 * What the noise modifiers share (pose_noise.c, imu_noise.c,
 * velocity_noise.c, odometry_noise.c): MORSE's per-axis dictionary form
 * of a standard deviation ({"x": .., "y": ..}: an axis left out gets no
 * noise), a record's vector field by name, and whether a record field is
 * part of the component's level (MORSE's `if variable in self.data`).
 * Every draw comes from the component's own generator (o->rng).
 */
#ifndef MORSIM_COMPONENTS_NOISE_H
#define MORSIM_COMPONENTS_NOISE_H

#include <cjson/cJSON.h>
#include <math.h>
#include <string.h>

#include "components/modifier.h"

/* Takes MORSE's dictionary form of parameter `f` into out[3], keyed by
 * keys[0..2]: 1 taken, or a negative error with `err` set (an unknown
 * axis, a value that is not a number or is out of f's range). */
static inline int morsim__noise_take_axes(const char *mod, const morsim__field *f, const cJSON *v,
                                          const char *const keys[3], double out[3],
                                          morsim__buf *err) {
  double axes[3] = {0, 0, 0};
  for (const cJSON *c = v->child; c; c = c->next) {
    int k = 0;
    while (k < 3 && strcmp(keys[k], c->string) != 0) k++;
    if (k == 3) {
      morsim__buf_printf(err, "%s: %s has no axis '%s' (it has %s, %s, %s)", mod, f->name,
                         c->string, keys[0], keys[1], keys[2]);
      return MORSIM_EINVAL;
    }
    if (!cJSON_IsNumber(c) || !isfinite(c->valuedouble)) {
      morsim__buf_printf(err, "%s: %s['%s'] must be a float, not %s", mod, f->name, c->string,
                         morsim__json_type_name(c));
      return MORSIM_EINVAL;
    }
    if (c->valuedouble < f->min || c->valuedouble > f->max) {
      morsim__buf_printf(err, "%s: %s['%s'] must be from %g to %g, not %g", mod, f->name,
                         c->string, f->min, f->max, c->valuedouble);
      return MORSIM_ERANGE;
    }
    axes[k] = c->valuedouble;
  }
  memcpy(out, axes, sizeof axes);
  return 1;
}

/* The record field `name` of type `t` of `o`'s type, or NULL. */
static inline const morsim__field *morsim__noise_field(const morsim__object *o, const char *name,
                                                       morsim__ftype t) {
  for (int i = 0; i < o->type->nfields; i++) {
    const morsim__field *f = &o->type->fields[i];
    if (f->type == t && strcmp(f->name, name) == 0) return f;
  }
  return NULL;
}

/* Is `f` (non-NULL) in `o`'s record at its level (its type's default
 * level when none was chosen)? */
static inline int morsim__noise_has(const morsim__object *o, const morsim__field *f) {
  if (!f) return 0;
  const char *level = o->level;
  if (!level && o->type->levels) level = o->type->levels[0];
  return morsim__field_in_level(f, level);
}

/* Adds N(0, sigma) to *v (nothing when sigma is 0: no draw either, as
 * MORSE's dictionaries without that axis). */
static inline void morsim__noise_add(morsim__object *o, double *v, double sigma) {
  if (sigma > 0) *v += morsim__rng_gauss(o->rng, sigma);
}

#endif
