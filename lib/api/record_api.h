/* Recording to MCAP, api/'s half (api/record_api.c): opening the file at
 * start and the public calls. world/record.h writes the messages. */
#ifndef MORSIM_API_RECORD_API_H
#define MORSIM_API_RECORD_API_H

#include "world/world.h"

/* morsim_world_start, before the world is built: opens the file (when a
 * recording was asked for) and writes the scene, the metadata and the
 * service and log channels. 0 or an error (the message says why). */
int morsim__record_open(morsim_world *w);
/* morsim_world_start, once the ports are bound: one channel per stream. */
int morsim__record_streams(morsim_world *w);

#endif
