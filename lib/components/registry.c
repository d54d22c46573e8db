/* The registry: built from the one list of types (components/types.h). */
#include <string.h>

#include "components/component.h"

#define MORSIM__TYPE(id) extern const morsim__type morsim__type_##id;
#include "components/types.h"
#undef MORSIM__TYPE

static const morsim__type *const registry[] = {
#define MORSIM__TYPE(id) &morsim__type_##id,
#include "components/types.h"
#undef MORSIM__TYPE
};

#define NTYPES ((int)MORSIM__COUNT(registry))

const morsim__type *morsim__type_find(const char *name) {
  for (int i = 0; i < NTYPES; i++)
    if (strcmp(registry[i]->name, name) == 0) return registry[i];
  return NULL;
}

int morsim__type_count(void) { return NTYPES; }

const morsim__type *morsim__type_at(int i) { return i >= 0 && i < NTYPES ? registry[i] : NULL; }

int morsim_type_count(void) { return NTYPES; }

const char *morsim_type_name(int i) { return i >= 0 && i < NTYPES ? registry[i]->name : NULL; }

int morsim_type_kind(int i) { return i >= 0 && i < NTYPES ? (int)registry[i]->kind : MORSIM_EINVAL; }
