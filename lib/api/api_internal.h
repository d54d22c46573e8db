/* What every public call in lib/api/ starts with (internal to api/). */
#ifndef MORSIM_API_API_INTERNAL_H
#define MORSIM_API_API_INTERNAL_H

#include "morsim/morsim.h"
#include "world/world.h"

/* Every public call on a world starts with a clean message: a failure
 * then sets its own, a success leaves none (morsim.h, morsim_world_errmsg). */
#define CHECK_WORLD(w)               \
  do {                               \
    if (!(w)) return MORSIM_EINVAL;  \
    morsim__buf_clear(&(w)->errmsg); \
  } while (0)
/* A configuration call also fails once the world has started. */
#define CHECK_CONFIG(w)                                                                 \
  do {                                                                                  \
    CHECK_WORLD(w);                                                                     \
    if ((w)->started)                                                                   \
      return morsim__world_fail((w), MORSIM_ESTATE, "the world has started: %s is for " \
                                                    "configuration", __func__);         \
  } while (0)

#endif
