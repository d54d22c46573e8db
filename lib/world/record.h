/*
 * Recording a run to MCAP (lib/cxx/mcap_writer.h): what the world and the
 * net layer hand the recorder, and what it keeps.
 *
 * Every message is stamped with simulated time (its log time, in ns: the
 * ticks run so far over the tick rate) and the tick number (its MCAP
 * `sequence`, the low 32 bits); its publish time is the wall clock (ns since
 * the Unix epoch). Channels (api/record_api.c opens them at start):
 *   - one per streamed component, topic "/<name>", schema "morsim.<Type>"
 *     (a JSON Schema from the type's description), each message one stream
 *     line exactly as it went out (sensors) or came in (actuators), without
 *     its newline; metadata "component", "type", "direction" (out / in),
 *     "port";
 *   - "/morsim/service/request" and "/morsim/service/answer": each message
 *     {"conn": <connection id>, "line": "<the line without newline>"};
 *   - "/morsim/log": foxglove.Log messages for the log lines at the world's
 *     level;
 *   - one per fleet stream (world/fleet.h), topic "/<fleet>.<component>",
 *     schema "morsim.Fleet.<Type>" (sensor lines) or "morsim.FleetCommand.
 *     <Type>" (command lines), each message one aggregate line as it went
 *     out or came in; metadata as a component's, with "type" "fleet" and
 *     "fleet" the fleet's name.
 * The scene text(s) given to morsim_world_load_scene are attachments
 * ("scene.json", then "scene-2.json" ...), and the metadata record "morsim"
 * holds the seed, the start time and the configuration a re-simulation
 * needs (bindings/python/morsim/replay.py reads it back).
 *
 * Chunks are closed at least every MORSIM__RECORD_FLUSH_NS of wall time
 * (and when full), so a file cut short is readable up to its last chunk.
 */
#ifndef MORSIM_WORLD_RECORD_H
#define MORSIM_WORLD_RECORD_H

#include <stddef.h>
#include <stdint.h>

#include "core/buf.h"
#include "cxx/mcap_writer.h"

struct morsim_world;
struct morsim__object;

#define MORSIM__RECORD_FLUSH_NS 500000000ull

typedef struct morsim__record {
  /* asked for (morsim_world_record) */
  char *path;
  char compression[8];
  /* the scene texts loaded so far, kept for the attachment */
  char **scenes;
  size_t *scene_lens;
  int nscenes;
  /* open while recording */
  morsim__mcap *mcap;
  uint16_t *channel;     /* by object index; MORSIM__MCAP_NO_CHANNEL for none */
  int nchannel;
  uint16_t *fleet_channel; /* 2 per fleet, by fleet index: its sensor stream, its command stream */
  int nfleet_channel;
  uint16_t request_channel, answer_channel, log_channel;
  uint64_t last_flush_ns; /* monotonic */
  int failed;             /* a write failed once (logged once) */
  int in_log;             /* recording a log line (no recursion) */
  morsim__buf tmp;
} morsim__record;

/* Recording now? (`w` a morsim_world *: world.h's `record`.) */
#define MORSIM__RECORDING(w) ((w)->record && (w)->record->mcap)

/* Keeps a copy of a scene text (morsim_world_load_scene), creating the
 * record if needed. 0, or MORSIM_ENOMEM. */
int morsim__record_keep_scene(struct morsim_world *w, const char *json, size_t len);

/* A stream line (without its newline) that went out of a sensor's stream
 * or came into an actuator's. */
void morsim__record_stream(struct morsim_world *w, const struct morsim__object *o,
                           const char *line, size_t len);
/* An aggregate line (without its newline) that went out of fleet `f`'s
 * sensor stream (in = 0) or came into its command stream (in = 1). */
struct morsim__fleet;
void morsim__record_fleet(struct morsim_world *w, const struct morsim__fleet *f, int in,
                          const char *line, size_t len);
/* A service request (answer = 0) or answer line (answer = 1, without
 * newline) of connection `conn`. */
void morsim__record_service(struct morsim_world *w, int answer, uint64_t conn, const char *line,
                            size_t len);
/* Every answer line in `data` (one or more lines, each ending in '\n'). */
void morsim__record_answers(struct morsim_world *w, uint64_t conn, const char *data, size_t len);
/* A log line at `level` (morsim_log_level). */
void morsim__record_log(struct morsim_world *w, int level, const char *msg);
/* End of a tick: closes the open chunk when it is due. */
void morsim__record_after_tick(struct morsim_world *w);
/* Simulated time of the world now, ns. */
uint64_t morsim__record_log_time(const struct morsim_world *w);

/* Once the world has started (the recording, if any, holds them as
 * attachments): the kept scene texts are freed, about 200 bytes per robot
 * of a scene file. */
void morsim__record_forget_scenes(struct morsim_world *w);

/* Finishes the file (if one is open) and frees everything. */
void morsim__record_free(struct morsim_world *w);

#endif
