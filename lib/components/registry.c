/* Every component type morsim knows. One line per type. */
#include <string.h>

#include "components/component.h"

extern const morsim__type morsim__type_atrv;
extern const morsim__type morsim__type_pose;
extern const morsim__type morsim__type_motion_vw;
extern const morsim__type morsim__type_waypoint;

static const morsim__type *const registry[] = {
    &morsim__type_atrv,
    &morsim__type_pose,
    &morsim__type_motion_vw,
    &morsim__type_waypoint,
};

#define NTYPES ((int)(sizeof registry / sizeof registry[0]))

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
