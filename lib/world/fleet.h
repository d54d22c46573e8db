/*
 * Fleets (doc/fleet-streams.md): a morsim extension, off unless a scene
 * declares one. A fleet is a named group of robots with one aggregate
 * sensor stream (one line per tick carrying every member's record of one
 * component, keyed by robot name) and one aggregate command stream (lines
 * keyed by robot name, each member's record handed to one of its
 * actuators as a line of its own stream would be). Members need no
 * per-component stream of their own.
 *
 * The world side, no I/O: the members, encoding the aggregate line (the
 * same writer as the component's own stream: the same bytes) and taking a
 * command line. net/fleet.c owns the sockets and reaches the world through
 * io.fleet_wanted / io.fleet_publish.
 */
#ifndef MORSIM_WORLD_FLEET_H
#define MORSIM_WORLD_FLEET_H

#include <stddef.h>

#include "core/buf.h"
#include "components/component.h"
#include "proto/request.h"

struct morsim_world;

/* A fleet command line may hold this much, plus MORSIM__FLEET_LINE_PER_MEMBER
 * per member; a longer line closes the writer's connection (as a
 * per-component stream's MORSIM__MAX_STREAM_LINE does). */
#define MORSIM__FLEET_LINE_BASE (1u << 20)
#define MORSIM__FLEET_LINE_PER_MEMBER 1024u
/* One member's record may hold at most what a line of the member's own
 * stream may (net/'s MORSIM__MAX_STREAM_LINE); a longer one is skipped
 * (logged). Otherwise every member could keep a command buffer of the
 * whole line bound, which grows with the fleet: 100,000 members x 99 MiB. */
#define MORSIM__FLEET_RECORD_MAX (1u << 20)

/* One kind of command-line warning of a fleet (morsim__fleet_command):
 * at most MORSIM__FLEET_WARN_BURST are logged per simulated second, the
 * rest are counted and the next one logged says how many were not. */
#define MORSIM__FLEET_WARN_BURST 5
typedef struct morsim__fleet_warn {
  uint64_t window; /* the simulated second of the last logged one, + 1 (0: none yet) */
  unsigned logged; /* logged in that second */
  uint64_t held;   /* not logged since the last that was */
} morsim__fleet_warn;
enum { MORSIM__FLEET_WARN_LINE, MORSIM__FLEET_WARN_UNKNOWN, MORSIM__FLEET_WARN_BAD, MORSIM__FLEET_WARN_BIG,
       MORSIM__FLEET_WARN_GONE, MORSIM__FLEET_WARNS };

typedef struct morsim__fleet {
  char *name;
  char *sensor;             /* short component name ("pose"), or NULL */
  char *actuator;           /* short component name ("motion"), or NULL */
  char *sensor_stream;      /* "<fleet>.<sensor>", or NULL */
  char *actuator_stream;    /* "<fleet>.<actuator>", or NULL */
  int sensor_port_hint, actuator_port_hint; /* 0: the next free stream port */
  int sensor_port, actuator_port;           /* bound by net/ at start (0: none) */
  void *sensor_handle, *actuator_handle;    /* owned by net/ */
  int nmembers;
  morsim__object **robots;     /* sorted by name: the record order */
  morsim__object **sensors;    /* members' sensor (NULL without a sensor stream) */
  morsim__object **actuators;  /* members' actuator (NULL without a command stream) */
  size_t max_line;             /* command line bound */
  morsim__buf line;            /* the aggregate line being encoded */
  uint64_t lines_in, records_in, rejected_in; /* command lines, records taken, records skipped */
  morsim__fleet_warn warn[MORSIM__FLEET_WARNS]; /* broken lines, unknown names, not objects, too big,
                                                 * members of a gone node */
  /* Across cluster nodes (lib/cluster/fleet.c, doc/cluster.md "Fleets"):
   * per member, the record its owner sent for the line being encoded (NULL:
   * none; the world's fleet_remote hook sets them just before), and whether
   * a command line set a member of another node's actuator command since
   * the last tick (lib/cluster/ sends those to their owners after it). */
  const char **remote_rec;
  size_t *remote_len;
  int remote_commands;
} morsim__fleet;

/* Adds a fleet: `robots` are the member names (n of them), or, with
 * pattern != NULL, every robot whose name matches that fnmatch(3) glob.
 * sensor / actuator are short component names (at least one given); every
 * member must have them. Returns 0 or a MORSIM_E* code with the world's
 * error message set. Before start. */
int morsim__fleet_add(struct morsim_world *w, const char *name, const char *const *robots, int n,
                      const char *pattern, const char *sensor, const char *actuator,
                      int sensor_port, int actuator_port);
/* Drops fleets from index `n` on (a failed scene load, teardown). */
void morsim__fleets_truncate(struct morsim_world *w, int n);
/* The fleet stream with that name ("swarm.pose"): its fleet and 1 for the
 * command (IN) side, 0 for the sensor (OUT) side; NULL if none. */
morsim__fleet *morsim__fleet_find_stream(const struct morsim_world *w, const char *name, int *in);
/* The index in f->robots (sorted by name) of the member named by the `len`
 * bytes at `name`, or -1. */
int morsim__fleet_member_index(const morsim__fleet *f, const char *name, size_t len);

/* End of a tick's sensors: each fleet whose sensor stream is wanted gets
 * one line, {"timestamp": now, "robots": {"r0": record, ...}}, with the
 * members whose sensor published this tick, in name order (no line when
 * none did). */
void morsim__fleets_publish(struct morsim_world *w, double now);
/* Encodes fleet f's line into f->line (with its '\n'); returns the number
 * of records in it: the members that published on this tick here, and the
 * other nodes' members whose f->remote_rec is set. */
int morsim__fleet_encode(morsim__fleet *f, double now);
/* In a cluster: this node's own members' records of this tick only, as
 * the JSON object {"r1": {...}, ...} (no '\n'), into `out`; the number of
 * records, or -1 when out of memory. */
int morsim__fleet_encode_own(const struct morsim_world *w, const morsim__fleet *f, double now,
                             morsim__buf *out);

/* One command line: {"r0": {"v": 1, "w": 0}, "r7": {...}}. Each member's
 * record becomes its actuator's newest command (latest wins, merged on its
 * next tick as a stream line). Unknown names and records that are not
 * objects are skipped; what was skipped is logged once per line, at most
 * MORSIM__FLEET_WARN_BURST lines of each kind per simulated second (a
 * writer sending garbage cannot flood the log; the next logged one counts
 * those that were not). Returns the number of records taken, or -1 when
 * the line is not a JSON object (logged so). */
int morsim__fleet_command(struct morsim_world *w, morsim__fleet *f, const char *line, size_t len);

/* The command side's reader (net/fleet.c's on_read, and the fuzzer
 * tests/fuzz/fuzz_fleet.c): every complete line buffered in p goes to
 * morsim__fleet_command in order (empty lines skipped). Returns 0, or -1
 * when a line is over p's bound (the caller closes that writer). */
int morsim__fleet_take_lines(struct morsim_world *w, morsim__fleet *f, morsim__reqparser *p);

/* The scanner behind it (tests): calls fn for each top-level member of a
 * JSON object, with the key (its escapes undone in `key`, at most
 * `keycap` bytes; longer keys or \u escapes give klen = (size_t)-1) and the
 * exact text of its value. Returns the number of members, or -1 with
 * *where set to the offset of the first byte that is not valid here. The
 * values are only delimited (strings, brackets), not checked. */
typedef void (*morsim__fleet_member_fn)(void *ud, const char *key, size_t klen, const char *val,
                                        size_t vlen);
long morsim__fleet_scan(const char *s, size_t len, char *key, size_t keycap,
                        morsim__fleet_member_fn fn, void *ud, size_t *where);

#endif
