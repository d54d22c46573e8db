/* Environments as data: MORSE's environment names, and the scene fragments
 * (lib/api/environments/<name>.json, embedded in the library at build
 * time so that it needs no data directory) of those morsim has geometry
 * for. */
#ifndef MORSIM_API_ENVIRONMENTS_H
#define MORSIM_API_ENVIRONMENTS_H

struct morsim_world;

typedef enum morsim__env_status {
  MORSIM__ENV_UNKNOWN = 0, /* not a name MORSE shipped: an error, as in MORSE */
  MORSIM__ENV_DATA,        /* morsim has its geometry */
  MORSIM__ENV_NO_DATA,     /* MORSE shipped it, morsim has no geometry yet: the empty ground */
  MORSIM__ENV_FILE         /* a .blend file of the user's own: the empty ground */
} morsim__env_status;

morsim__env_status morsim__environment_status(const char *name);

/* The scene fragment of an environment with data (a JSON text with
 * `morsim_scene`, `objects` and `zones`), or NULL. */
const char *morsim__environment_data(const char *name);

/* Adds the world's environment's objects to the world (api/scene.c; at
 * start, before the physics is built). All or nothing. */
int morsim__scene_add_environment(struct morsim_world *w);

/* Generated from lib/api/environments/ (cmake/embed_environments.cmake). */
typedef struct morsim__env_fragment {
  const char *name; /* e.g. "indoors-1/boxes" */
  const char *json;
} morsim__env_fragment;
extern const morsim__env_fragment morsim__env_fragments[];
extern const int morsim__env_fragment_count;

#endif
