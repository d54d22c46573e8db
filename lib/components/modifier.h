/*
 * Modifiers (MORSE's `alter(...)`): transforms of a component's record,
 * applied to a sensor's record after its tick and before it is encoded
 * (MORSE's output modifiers), and to an actuator's record after a stream
 * line was merged into it and before its tick (input modifiers, which
 * MORSE runs only when something was received).
 *
 * A modifier is one file that fills one `const morsim__modifier` table:
 * its name as MORSE's builder spells it, the component types it applies
 * to, its parameters (fields with defaults and ranges, set from alter()'s
 * keyword arguments or the scene file) and its apply function. Adding one
 * is that file plus a row in modifiers.h. A component holds a chain of
 * them, run in the order they were given.
 */
#ifndef MORSIM_COMPONENTS_MODIFIER_H
#define MORSIM_COMPONENTS_MODIFIER_H

#include "components/component.h"

struct cJSON;

typedef struct morsim__modifier {
  const char *name;        /* alter('Noise'): MORSE's builder name */
  const char *morse_class; /* MORSE's implementation, for documentation */
  const char *doc;
  /* The component types (MORSE class names) it applies to, NULL-terminated.
   * Several tables may share a name for different types, as MORSE's
   * MORSE_MODIFIER_DICT maps 'Noise' to a class per component. */
  const char *const *types;
  size_t state_size;         /* the modifier's state: its parameters first */
  const morsim__field *params; /* `attr`: MORSE's attribute name */
  int nparams;
  /* Optional: takes a parameter value the generic field rules would refuse
   * (MORSE's per-axis dictionaries). 1 taken, 0 not handled here (the
   * generic rules decide), or a negative error with `err` set. */
  int (*take_param)(void *state, const morsim__field *f, const struct cJSON *v, morsim__buf *err);
  /* Optional: once, after the parameters, when it is attached to `o`
   * (resolve record fields, derive values). A negative error with `err`. */
  int (*init)(void *state, const morsim__object *o, morsim__buf *err);
  /* Changes `o`'s record in place. Noise comes from o->rng. */
  void (*apply)(morsim__object *o, void *state, const morsim__ctx *ctx);
  /* Optional: services the modifier adds to its component (MORSE's
   * do_service_registration from a modifier, OdometryNoise's
   * reset_noise), answered as the type's own are when the component has a
   * service interface (the type's own win on a name both have). A service
   * function finds its state with morsim__object_modifier_state. */
  const morsim__service *services;
  int nservices;
} morsim__modifier;

#define MORSIM__PARAMS(a) .params = (a), .nparams = (int)MORSIM__COUNT(a)

/* One modifier attached to a component. */
typedef struct morsim__modifier_inst {
  const morsim__modifier *mod;
  void *state;
} morsim__modifier_inst;

/* The registry (modifiers.h), by index; NULL past the end. */
int morsim__modifier_count(void);
const morsim__modifier *morsim__modifier_at(int i);
/* Does `m` apply to components of type `t`? */
int morsim__modifier_applies(const morsim__modifier *m, const morsim__type *t);
/* The modifier called `name` for components of type `t`, or NULL with the
 * reason in `err` (no modifier of that name; or one that does not apply
 * to `t`, naming the types it applies to). */
const morsim__modifier *morsim__modifier_find(const char *name, const morsim__type *t,
                                              morsim__buf *err);
/* Writes the parameters' defaults into a fresh state. */
void morsim__modifier_defaults(const morsim__modifier *m, void *state);

/* A modifier's view of the record: the DOUBLE field `name` of `o`'s type
 * (MORSE's `self.data[name]`), or NULL when the record has none; and where
 * its value is in `o`'s state. */
const morsim__field *morsim__record_double_field(const morsim__object *o, const char *name);
static inline double *morsim__record_double(morsim__object *o, const morsim__field *f) {
  return (double *)((char *)o->state + f->offset);
}

/* Appends modifier `name` with parameters `params` (a JSON object, or
 * NULL for all defaults) to `o`'s chain. Unknown modifier: MORSIM_EINVAL;
 * unknown parameter: MORSIM_ENOPROP; a value of the wrong type:
 * MORSIM_EINVAL; out of range: MORSIM_ERANGE; each with `err` naming it.
 * Nothing is added on error. */
int morsim__object_add_modifier(morsim__object *o, const char *name, const struct cJSON *params,
                                morsim__buf *err);
/* The state of the first modifier `m` in `o`'s chain, or NULL. */
void *morsim__object_modifier_state(const morsim__object *o, const morsim__modifier *m);
/* The service called `name` (`len` bytes) that one of `o`'s modifiers
 * adds, or NULL; and the i-th of all of them (NULL past the end), for
 * listing. */
const morsim__service *morsim__object_modifier_service(const morsim__object *o, const char *name,
                                                       size_t len);
const morsim__service *morsim__object_modifier_service_at(const morsim__object *o, int i);
/* Runs `o`'s chain in order (no-op without modifiers). */
void morsim__object_modify(morsim__object *o, const morsim__ctx *ctx);
/* Frees `o`'s chain. */
void morsim__object_free_modifiers(morsim__object *o);

#endif
