/*
 * The service side of the protocol (MORSE reference §1, §3): dispatching a
 * parsed request to a service, answering it, and keeping async requests
 * until they complete, are preempted or are cancelled. No I/O: answers are
 * appended to a buffer, and later completions go through world->io.reply.
 */
#ifndef MORSIM_SERVICES_SERVICES_H
#define MORSIM_SERVICES_SERVICES_H

#include <stdint.h>

#include "components/component.h"
#include "core/buf.h"
#include "proto/request.h"
#include "world/world.h"

/* An async request in flight. */
typedef struct morsim__pending {
  uint64_t conn;                /* 0 once its connection has gone */
  char *id;                     /* the client's id token (may hold NULs) */
  size_t id_len;
  morsim__object *obj;          /* the component running it, or NULL (time.sleep) */
  const morsim__service *service;
  double alarm;                 /* time.sleep: when it fires (time now scale) */
  int orphan;                   /* its connection closed: the answer is dropped */
  struct morsim__pending *next;
} morsim__pending;

/* A pseudo-component's services (`simulation`, `time`, `communication`). */
typedef struct morsim__builtin {
  const char *name;
  const morsim__service *services;
  int nservices;
} morsim__builtin;

extern const morsim__builtin morsim__svc_simulation;
extern const morsim__builtin morsim__svc_time;
/* distance_and_view (communication.c). */
extern const morsim__builtin morsim__svc_communication;
/* status (cluster.c): this node's view of its cluster (not MORSE's). */
extern const morsim__builtin morsim__svc_cluster;
/* get_properties, set_property, get_configurations, get_local_data. */
extern const morsim__builtin morsim__svc_component;

/* Handles one parsed request from connection `conn` (0 = in process) and
 * appends its answer line, if it has one now, to `out`. */
void morsim__dispatch(morsim_world *w, uint64_t conn, const morsim__request *req, morsim__buf *out);

/* The end of every tick (the world's after_tick hook): fires the
 * time.sleep alarms that are due. */
void morsim__services_after_tick(morsim_world *w);

/* Completes the object's running async request (if any) with `status`
 * (MORSIM__STATUS_*) and an optional JSON result text. Components reach it
 * through their context (morsim__ctx_complete); api/ installs it. */
void morsim__object_complete(morsim_world *w, morsim__object *o, int status, const char *json_result);

/* A connection went away: its sleeps end, its other requests keep running
 * but their answers are dropped. */
void morsim__services_conn_closed(morsim_world *w, uint64_t conn);

/* How many async requests of connection `conn` are still running. */
int morsim__services_pending(const morsim_world *w, uint64_t conn);

/* Frees every pending request (world teardown). */
void morsim__services_free(morsim_world *w);

/* Appends `<id> <STATUS>[ <json>]\n`; a falsy json is left out, as MORSE
 * does (reference §1.4). */
void morsim__answer(morsim__buf *out, const char *id, size_t id_len, int status, const char *json,
                    size_t json_len);
/* The same with a plain-text message JSON-encoded as the payload. */
void morsim__answer_text(morsim__buf *out, const char *id, size_t id_len, int status,
                         const char *text, size_t text_len);

/* The services a component exposes, for `details` (sorted by name). */
int morsim__services_list(const morsim__object *o, const char **names, int max);

#endif
