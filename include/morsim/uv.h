/*
 * Optional: run a morsim world as a guest on a host's libuv loop.
 * Include this only if the host itself uses libuv; it is the one public
 * header that names a libuv type.
 */
#ifndef MORSIM_UV_H
#define MORSIM_UV_H

#include <uv.h>

#include "morsim/morsim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Starts the world (if not yet started) on the host's `loop`: its sockets
 * and tick timer become handles of that loop, and the host's uv_run()
 * drives everything. The world never stops or closes the host loop.
 * Fails with MORSIM_ESTATE if the world already runs on another loop. */
MORSIM_EXTERN int morsim_world_attach(morsim_world *w, uv_loop_t *loop);

/* Closes the world's handles on the host loop. They finish closing during
 * the host's next loop iteration; free the world only after that (or call
 * morsim_world_free, which runs the host loop with UV_RUN_NOWAIT until the
 * world's own handles are closed). */
MORSIM_EXTERN int morsim_world_detach(morsim_world *w);

#ifdef __cplusplus
}
#endif

#endif /* MORSIM_UV_H */
