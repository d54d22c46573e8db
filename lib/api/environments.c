#include "api/environments.h"

#include <stddef.h>
#include <string.h>

#include "morsim/morsim.h"

/* Every environment in MORSE 1.4's data/environments (without `.blend`),
 * as Environment(name) finds them. */
static const char *const morse_environments[] = {
    "apartment",
    "empty",
    "human_tut/tutorial_scene",
    "indoors-1/boxes",
    "indoors-1/indoor-1",
    "laas/grande_salle",
    "land-1/buildings_1",
    "land-1/buildings_2",
    "land-1/rosace_1",
    "land-1/trees",
    "outdoors",
    "sandbox",
    "tum_kitchen/tum_kitchen",
    "water-1/deep_water",
    "water-1/water_scene",
};

const char *morsim__environment_data(const char *name) {
  for (int i = 0; i < morsim__env_fragment_count; i++)
    if (strcmp(morsim__env_fragments[i].name, name) == 0) return morsim__env_fragments[i].json;
  return NULL;
}

morsim__env_status morsim__environment_status(const char *name) {
  if (morsim__environment_data(name)) return MORSIM__ENV_DATA;
  for (size_t i = 0; i < sizeof morse_environments / sizeof morse_environments[0]; i++)
    if (strcmp(morse_environments[i], name) == 0) return MORSIM__ENV_NO_DATA;
  /* MORSE takes a path ending in .blend as a file of the user's own. */
  size_t len = strlen(name);
  if (len > 6 && strcmp(name + len - 6, ".blend") == 0) return MORSIM__ENV_FILE;
  return MORSIM__ENV_UNKNOWN;
}

const char *morsim_environment_json(const char *name) {
  return name ? morsim__environment_data(name) : NULL;
}
