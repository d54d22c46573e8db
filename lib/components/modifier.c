/* The modifier framework (modifier.h): the registry built from
 * modifiers.h, parameters from the modifiers' field tables, and each
 * component's chain. */
#include "components/modifier.h"

#include <cjson/cJSON.h>
#include <stdlib.h>
#include <string.h>

#define MORSIM__MODIFIER(id) extern const morsim__modifier morsim__modifier_##id;
#include "components/modifiers.h"
#undef MORSIM__MODIFIER

static const morsim__modifier *const registry[] = {
#define MORSIM__MODIFIER(id) &morsim__modifier_##id,
#include "components/modifiers.h"
#undef MORSIM__MODIFIER
};

#define NMODIFIERS ((int)MORSIM__COUNT(registry))

int morsim__modifier_count(void) { return NMODIFIERS; }

const morsim__modifier *morsim__modifier_at(int i) {
  return i >= 0 && i < NMODIFIERS ? registry[i] : NULL;
}

int morsim__modifier_applies(const morsim__modifier *m, const morsim__type *t) {
  for (const char *const *ty = m->types; ty && *ty; ty++)
    if (strcmp(*ty, t->name) == 0) return 1;
  return 0;
}

/* Has a table before index `i` the same name as table `i`? (Lists name
 * each modifier once.) */
static int name_seen_before(int i) {
  for (int j = 0; j < i; j++)
    if (strcmp(registry[j]->name, registry[i]->name) == 0) return 1;
  return 0;
}

const morsim__modifier *morsim__modifier_find(const char *name, const morsim__type *t,
                                              morsim__buf *err) {
  int named = 0;
  for (int i = 0; i < NMODIFIERS; i++) {
    if (strcmp(registry[i]->name, name) != 0) continue;
    named = 1;
    if (morsim__modifier_applies(registry[i], t)) return registry[i];
  }
  if (named) {
    morsim__buf_printf(err, "modifier '%s' does not apply to %s components (it applies to:", name,
                       t->name);
    for (int i = 0; i < NMODIFIERS; i++)
      if (strcmp(registry[i]->name, name) == 0)
        for (const char *const *ty = registry[i]->types; ty && *ty; ty++)
          morsim__buf_printf(err, " %s", *ty);
    morsim__buf_puts(err, ")");
  } else {
    morsim__buf_printf(err, "unknown modifier '%s' (morsim has:", name);
    for (int i = 0; i < NMODIFIERS; i++)
      if (!name_seen_before(i)) morsim__buf_printf(err, " %s", registry[i]->name);
    morsim__buf_puts(err, ")");
  }
  return NULL;
}

void morsim__modifier_defaults(const morsim__modifier *m, void *state) {
  for (int i = 0; i < m->nparams; i++) morsim__field_set_default(state, &m->params[i]);
}

static const morsim__field *find_param(const morsim__modifier *m, const char *name) {
  for (int i = 0; i < m->nparams; i++)
    if (strcmp(m->params[i].name, name) == 0) return &m->params[i];
  return NULL;
}

/* Sets one parameter: the modifier's own rules first, then the field's. */
static int set_param(const morsim__modifier *m, void *state, const cJSON *p, morsim__buf *err) {
  const morsim__field *f = find_param(m, p->string);
  if (!f) {
    morsim__buf_printf(err, "modifier %s has no parameter '%s' (it has:", m->name, p->string);
    for (int i = 0; i < m->nparams; i++) morsim__buf_printf(err, " %s", m->params[i].name);
    morsim__buf_puts(err, ")");
    return MORSIM_ENOPROP;
  }
  if (m->take_param) {
    int rc = m->take_param(state, f, p, err);
    if (rc != 0) return rc < 0 ? rc : 0;
  }
  int taken = morsim__field_take(state, f, p);
  if (taken > 0) return 0;
  if (taken < 0) {
    morsim__buf_printf(err, "parameter %s of modifier %s must be from %g to %g, not %g", f->name,
                       m->name, f->min, f->max, p->valuedouble);
    return MORSIM_ERANGE;
  }
  morsim__buf_printf(err, "parameter %s of modifier %s must be a %s, not %s", f->name, m->name,
                     morsim__ftype_name(f->type), morsim__json_type_name(p));
  return MORSIM_EINVAL;
}

int morsim__object_add_modifier(morsim__object *o, const char *name, const cJSON *params,
                                morsim__buf *err) {
  const morsim__modifier *m = morsim__modifier_find(name, o->type, err);
  if (!m) return MORSIM_EINVAL;
  if (params && !cJSON_IsNull(params) && !cJSON_IsObject(params)) {
    morsim__buf_printf(err, "the parameters of modifier %s must be an object, not %s", name,
                       morsim__json_type_name(params));
    return MORSIM_EINVAL;
  }
  /* The object's noise generator comes with its first modifier (seeded
   * from its name here, from the world's seed and its name by the build). */
  if (!o->rng && (o->rng = malloc(sizeof *o->rng))) morsim__rng_seed(o->rng, 0, o->name ? o->name : "");
  void *state = o->rng ? calloc(1, m->state_size ? m->state_size : 1) : NULL;
  morsim__modifier_inst *chain =
      state ? realloc(o->modifiers, sizeof *chain * ((size_t)o->nmodifiers + 1)) : NULL;
  if (!chain) {
    free(state);
    morsim__buf_puts(err, "out of memory");
    return MORSIM_ENOMEM;
  }
  o->modifiers = chain;
  morsim__modifier_defaults(m, state);
  int rc = 0;
  for (const cJSON *p = params ? params->child : NULL; p && rc == 0; p = p->next)
    rc = set_param(m, state, p, err);
  if (rc == 0 && m->init) rc = m->init(state, o, err);
  if (rc < 0) {
    free(state);
    return rc;
  }
  chain[o->nmodifiers++] = (morsim__modifier_inst){m, state};
  return 0;
}

const morsim__field *morsim__record_double_field(const morsim__object *o, const char *name) {
  for (int i = 0; i < o->type->nfields; i++) {
    const morsim__field *f = &o->type->fields[i];
    if (f->type == MORSIM__F_DOUBLE && strcmp(f->name, name) == 0) return f;
  }
  return NULL;
}

void *morsim__object_modifier_state(const morsim__object *o, const morsim__modifier *m) {
  for (int i = 0; i < o->nmodifiers; i++)
    if (o->modifiers[i].mod == m) return o->modifiers[i].state;
  return NULL;
}

const morsim__service *morsim__object_modifier_service(const morsim__object *o, const char *name,
                                                       size_t len) {
  for (int i = 0;; i++) {
    const morsim__service *s = morsim__object_modifier_service_at(o, i);
    if (!s) return NULL;
    if (strlen(s->name) == len && memcmp(s->name, name, len) == 0) return s;
  }
}

const morsim__service *morsim__object_modifier_service_at(const morsim__object *o, int i) {
  for (int k = 0; k < o->nmodifiers && i >= 0; k++) {
    const morsim__modifier *m = o->modifiers[k].mod;
    /* a modifier attached twice adds its services once */
    int again = 0;
    for (int j = 0; j < k; j++) again |= o->modifiers[j].mod == m;
    if (again) continue;
    if (i < m->nservices) return &m->services[i];
    i -= m->nservices;
  }
  return NULL;
}

void morsim__object_modify(morsim__object *o, const morsim__ctx *ctx) {
  for (int i = 0; i < o->nmodifiers; i++)
    o->modifiers[i].mod->apply(o, o->modifiers[i].state, ctx);
}

void morsim__object_free_modifiers(morsim__object *o) {
  for (int i = 0; i < o->nmodifiers; i++) free(o->modifiers[i].state);
  free(o->modifiers);
  o->modifiers = NULL;
  o->nmodifiers = 0;
}
