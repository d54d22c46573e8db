/* Recording to MCAP (world/record.h): the public calls, and what start
 * writes first (schemas, channels, the scene, the metadata). */
#include "api/record_api.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "api/api_internal.h"
#include "cxx/mcap_writer.h"
#include "net/net.h"
#include "proto/request.h"
#include "services/services.h"
#include "world/fleet.h"
#include "world/record.h"

/* Connection ids given to fed requests: bit 63 set, never a socket's. */
#define FED_CONN (1ull << 63)

static morsim__record *record_of(morsim_world *w) {
  if (!w->record) w->record = calloc(1, sizeof *w->record);
  return w->record;
}

int morsim_world_record(morsim_world *w, const char *path, const char *compression) {
  CHECK_WORLD(w);
  if (w->started) return morsim__world_fail(w, MORSIM_ESTATE, "record: ask before the world starts");
  if (!compression) compression = "zstd";
  if (strcmp(compression, "zstd") && strcmp(compression, "lz4") && strcmp(compression, "none"))
    return morsim__world_fail(w, MORSIM_EINVAL, "record: compression '%s' is not zstd, lz4 or none",
                              compression);
  morsim__record *r = record_of(w);
  if (!r) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  free(r->path);
  r->path = NULL;
  if (!path || !*path) return 0; /* no recording */
  r->path = strdup(path);
  if (!r->path) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  snprintf(r->compression, sizeof r->compression, "%s", strcmp(compression, "none") ? compression : "");
  return 0;
}

int morsim_world_set_start_time(morsim_world *w, double unix_seconds) {
  CHECK_CONFIG(w);
  if (!isfinite(unix_seconds) || unix_seconds <= 0)
    return morsim__world_fail(w, MORSIM_ERANGE, "start time %g: a positive Unix time in seconds", unix_seconds);
  w->epoch = unix_seconds;
  return 0;
}

/* ------------------------------------------------------------- schemas */

static cJSON *schema_of_field(const cJSON *f);

static cJSON *schema_of_items(const cJSON *f) {
  const cJSON *items = cJSON_GetObjectItemCaseSensitive(f, "items");
  const char *it = cJSON_IsString(items) ? items->valuestring : "";
  if (!strcmp(it, "float")) {
    cJSON *s = cJSON_CreateObject();
    cJSON_AddStringToObject(s, "type", "number");
    return s;
  }
  if (!strcmp(it, "vec3")) {
    cJSON *s = cJSON_CreateObject(), *n = cJSON_CreateObject();
    cJSON_AddStringToObject(s, "type", "array");
    cJSON_AddStringToObject(n, "type", "number");
    cJSON_AddItemToObject(s, "items", n);
    cJSON_AddNumberToObject(s, "minItems", 3);
    cJSON_AddNumberToObject(s, "maxItems", 3);
    return s;
  }
  if (!strcmp(it, "record")) {
    cJSON *s = cJSON_CreateObject(), *props = cJSON_AddObjectToObject(s, "properties");
    cJSON_AddStringToObject(s, "type", "object");
    const cJSON *sub;
    cJSON_ArrayForEach(sub, cJSON_GetObjectItemCaseSensitive(f, "record")) {
      const cJSON *name = cJSON_GetObjectItemCaseSensitive(sub, "name");
      if (cJSON_IsString(name)) cJSON_AddItemToObject(props, name->valuestring, schema_of_field(sub));
    }
    return s;
  }
  return cJSON_CreateObject(); /* anything */
}

/* One field of a type description as a JSON Schema. */
static cJSON *schema_of_field(const cJSON *f) {
  const cJSON *t = cJSON_GetObjectItemCaseSensitive(f, "type");
  const cJSON *doc = cJSON_GetObjectItemCaseSensitive(f, "doc");
  const cJSON *unit = cJSON_GetObjectItemCaseSensitive(f, "unit");
  const char *type = cJSON_IsString(t) ? t->valuestring : "";
  cJSON *s;
  if (!strcmp(type, "list")) {
    s = cJSON_CreateObject();
    cJSON_AddStringToObject(s, "type", "array");
    cJSON_AddItemToObject(s, "items", schema_of_items(f));
  } else if (!strcmp(type, "dict")) {
    s = cJSON_CreateObject();
    cJSON_AddStringToObject(s, "type", "object");
    cJSON_AddItemToObject(s, "additionalProperties", schema_of_items(f));
  } else {
    s = cJSON_CreateObject();
    const char *js = !strcmp(type, "float")    ? "number"
                     : !strcmp(type, "int")    ? "integer"
                     : !strcmp(type, "bool")   ? "boolean"
                     : !strcmp(type, "string") ? "string"
                                               : NULL;
    if (js) cJSON_AddStringToObject(s, "type", js);
  }
  char desc[1200];
  desc[0] = '\0';
  if (cJSON_IsString(doc)) snprintf(desc, sizeof desc, "%.1000s", doc->valuestring);
  if (cJSON_IsString(unit)) {
    size_t n = strlen(desc);
    snprintf(desc + n, sizeof desc - n, "%s(%.40s)", n ? " " : "", unit->valuestring);
  }
  if (desc[0]) cJSON_AddStringToObject(s, "description", desc);
  return s;
}

/* The JSON Schema of a type's record (its stream lines), from its
 * description (morsim_type_describe): NULL when out of memory. */
static char *type_schema(const morsim__type *type) {
  int index = -1;
  for (int i = 0; i < morsim_type_count(); i++)
    if (!strcmp(morsim_type_name(i), type->name)) index = i;
  if (index < 0) return NULL;
  int len = morsim_type_describe(index, NULL, 0);
  if (len < 0) return NULL;
  char *text = malloc((size_t)len + 1);
  if (!text) return NULL;
  morsim_type_describe(index, text, (size_t)len + 1);
  cJSON *desc = cJSON_Parse(text);
  free(text);
  if (!desc) return NULL;
  cJSON *s = cJSON_CreateObject();
  cJSON_AddStringToObject(s, "$schema", "https://json-schema.org/draft/2020-12/schema");
  char title[160];
  snprintf(title, sizeof title, "morsim.%.140s", type->name);
  cJSON_AddStringToObject(s, "title", title);
  cJSON_AddStringToObject(s, "type", "object");
  cJSON *props = cJSON_AddObjectToObject(s, "properties");
  const cJSON *f;
  cJSON_ArrayForEach(f, cJSON_GetObjectItemCaseSensitive(desc, "fields")) {
    const cJSON *name = cJSON_GetObjectItemCaseSensitive(f, "name");
    if (cJSON_IsString(name)) cJSON_AddItemToObject(props, name->valuestring, schema_of_field(f));
  }
  char *out = cJSON_PrintUnformatted(s);
  cJSON_Delete(s);
  cJSON_Delete(desc);
  return out;
}

static const char service_line_schema[] =
    "{\"$schema\": \"https://json-schema.org/draft/2020-12/schema\", \"title\": \"morsim.ServiceLine\", "
    "\"type\": \"object\", \"properties\": {"
    "\"conn\": {\"type\": \"integer\", \"description\": \"the service connection's id\"}, "
    "\"line\": {\"type\": \"string\", \"description\": \"the request or answer line, without its newline\"}}}";

static const char log_schema[] =
    "{\"$schema\": \"https://json-schema.org/draft/2020-12/schema\", \"title\": \"foxglove.Log\", "
    "\"type\": \"object\", \"properties\": {"
    "\"timestamp\": {\"type\": \"object\", \"properties\": {\"sec\": {\"type\": \"integer\"}, "
    "\"nsec\": {\"type\": \"integer\"}}}, "
    "\"level\": {\"type\": \"integer\", \"description\": \"1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR, 5 FATAL\"}, "
    "\"message\": {\"type\": \"string\"}, \"name\": {\"type\": \"string\"}, "
    "\"file\": {\"type\": \"string\"}, \"line\": {\"type\": \"integer\"}}}";

static const char *strategy_name(int s) {
  return s == MORSIM_TIME_FAST ? "fast" : s == MORSIM_TIME_UNTHROTTLED ? "unthrottled" : "realtime";
}

static int fail_open(morsim_world *w, const char *what) {
  morsim__record *r = w->record;
  int rc = morsim__world_fail(w, MORSIM_EINVAL, "record %s: %s", r->path, what);
  morsim__mcap_close(r->mcap);
  r->mcap = NULL;
  return rc;
}

int morsim__record_open(morsim_world *w) {
  morsim__record *r = w->record;
  if (!r || !r->path || r->mcap) return 0;
  char err[256];
  r->mcap = morsim__mcap_open(r->path, r->compression, 0, err, sizeof err);
  if (!r->mcap) return morsim__world_fail(w, MORSIM_EINVAL, "record %s: %s", r->path, err);
  uint16_t line_schema = morsim__mcap_schema(r->mcap, "morsim.ServiceLine", "jsonschema",
                                             service_line_schema, sizeof service_line_schema - 1);
  uint16_t log_s = morsim__mcap_schema(r->mcap, "foxglove.Log", "jsonschema", log_schema,
                                       sizeof log_schema - 1);
  if (!line_schema || !log_s) return fail_open(w, morsim__mcap_error(r->mcap));
  r->request_channel = morsim__mcap_channel(r->mcap, "/morsim/service/request", "json", line_schema, NULL);
  r->answer_channel = morsim__mcap_channel(r->mcap, "/morsim/service/answer", "json", line_schema, NULL);
  r->log_channel = morsim__mcap_channel(r->mcap, "/morsim/log", "json", log_s, NULL);
  if (r->request_channel == MORSIM__MCAP_NO_CHANNEL || r->answer_channel == MORSIM__MCAP_NO_CHANNEL ||
      r->log_channel == MORSIM__MCAP_NO_CHANNEL)
    return fail_open(w, morsim__mcap_error(r->mcap));

  /* What a re-simulation needs besides the scene and the inputs. */
  char seed[32], start[40], rate[40], scale[40], gravity[40], port[16], scenes[16];
  snprintf(seed, sizeof seed, "%llu", (unsigned long long)w->seed);
  snprintf(start, sizeof start, "%.17g", w->epoch);
  snprintf(rate, sizeof rate, "%.17g", w->tick_rate);
  snprintf(scale, sizeof scale, "%.17g", w->time_scale);
  snprintf(gravity, sizeof gravity, "%.17g", w->gravity);
  snprintf(port, sizeof port, "%d", w->service_port_cfg);
  snprintf(scenes, sizeof scenes, "%d", r->nscenes);
  const char *kv[] = {"version", morsim_version_string(),
                      "mcap_library", morsim__mcap_library_version(),
                      "seed", seed,
                      "start_time", start,
                      "relative_time", w->relative_time ? "true" : "false",
                      "tick_rate", rate,
                      "time_strategy", strategy_name(w->time_strategy),
                      "time_scale", scale,
                      "time_sync", w->time_sync ? "true" : "false",
                      "gravity", gravity,
                      "environment", w->environment,
                      "bind_address", w->bind_address,
                      "service_port", port,
                      "scenes", scenes,
                      NULL};
  if (morsim__mcap_metadata(r->mcap, "morsim", kv) != 0) return fail_open(w, morsim__mcap_error(r->mcap));
  for (int i = 0; i < r->nscenes; i++) {
    char name[32];
    if (i == 0) snprintf(name, sizeof name, "scene.json");
    else snprintf(name, sizeof name, "scene-%d.json", i + 1);
    if (morsim__mcap_attach(r->mcap, name, "application/json", r->scenes[i], r->scene_lens[i], 0) != 0)
      return fail_open(w, morsim__mcap_error(r->mcap));
  }
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  r->last_flush_ns = (uint64_t)ts.tv_sec * 1000000000ull + (uint64_t)ts.tv_nsec;
  return 0;
}

/* A fleet stream's schema: its members' records (their type's schema)
 * keyed by robot name, under "robots" with the line's timestamp for the
 * sensor side, at the top for the command side. 0 on failure. */
static uint16_t fleet_schema(morsim__record *r, const morsim__type *type, int in) {
  char *member = type_schema(type);
  cJSON *m = member ? cJSON_Parse(member) : NULL;
  free(member);
  if (!m) return 0;
  cJSON_DeleteItemFromObjectCaseSensitive(m, "$schema");
  cJSON *s = cJSON_CreateObject();
  char title[200];
  snprintf(title, sizeof title, "morsim.%s.%.140s", in ? "FleetCommand" : "Fleet", type->name);
  cJSON_AddStringToObject(s, "$schema", "https://json-schema.org/draft/2020-12/schema");
  cJSON_AddStringToObject(s, "title", title);
  cJSON_AddStringToObject(s, "type", "object");
  if (in) {
    cJSON_AddItemToObject(s, "additionalProperties", m);
  } else {
    cJSON *props = cJSON_AddObjectToObject(s, "properties");
    cJSON *ts = cJSON_AddObjectToObject(props, "timestamp");
    cJSON_AddStringToObject(ts, "type", "number");
    cJSON *robots = cJSON_AddObjectToObject(props, "robots");
    cJSON_AddStringToObject(robots, "type", "object");
    cJSON_AddItemToObject(robots, "additionalProperties", m);
  }
  char *text = cJSON_PrintUnformatted(s);
  cJSON_Delete(s);
  uint16_t id = text ? morsim__mcap_schema(r->mcap, title, "jsonschema", text, strlen(text)) : 0;
  free(text);
  return id;
}

/* Two channels per fleet (world/fleet.h): its sensor and command streams,
 * each only if the fleet has that side. */
static int record_fleets(morsim_world *w) {
  morsim__record *r = w->record;
  free(r->fleet_channel);
  r->nfleet_channel = 0;
  r->fleet_channel = malloc(sizeof *r->fleet_channel * (size_t)(2 * w->nfleets + 1));
  if (!r->fleet_channel) return fail_open(w, "out of memory");
  for (int i = 0; i < w->nfleets; i++) {
    morsim__fleet *f = w->fleets[i];
    for (int in = 0; in < 2; in++) {
      uint16_t *ch = &r->fleet_channel[2 * i + in];
      *ch = MORSIM__MCAP_NO_CHANNEL;
      const char *stream = in ? f->actuator_stream : f->sensor_stream;
      morsim__object *const *members = in ? f->actuators : f->sensors;
      if (!stream || !members || f->nmembers < 1) continue;
      uint16_t schema = fleet_schema(r, members[0]->type, in);
      if (!schema) return fail_open(w, "cannot write a fleet's schema");
      char topic[300], port[16];
      snprintf(topic, sizeof topic, "/%.290s", stream);
      snprintf(port, sizeof port, "%d", in ? f->actuator_port : f->sensor_port);
      const char *meta[] = {"component", stream, "type", "fleet", "fleet", f->name,
                            "direction", in ? "in" : "out", "port", port, NULL};
      *ch = morsim__mcap_channel(r->mcap, topic, "json", schema, meta);
      if (*ch == MORSIM__MCAP_NO_CHANNEL) return fail_open(w, morsim__mcap_error(r->mcap));
    }
  }
  r->nfleet_channel = 2 * w->nfleets;
  return 0;
}

int morsim__record_streams(morsim_world *w) {
  morsim__record *r = w->record;
  if (!r || !r->mcap) return 0;
  free(r->channel);
  r->nchannel = 0;
  r->channel = malloc(sizeof *r->channel * (size_t)(w->nobjects ? w->nobjects : 1));
  if (!r->channel) return fail_open(w, "out of memory");
  r->nchannel = w->nobjects;
  /* One schema per type, made on first use. */
  const morsim__type **types = calloc((size_t)(w->nobjects ? w->nobjects : 1), sizeof *types);
  uint16_t *ids = calloc((size_t)(w->nobjects ? w->nobjects : 1), sizeof *ids);
  int ntypes = 0, rc = 0;
  if (!types || !ids) rc = fail_open(w, "out of memory");
  for (int i = 0; !rc && i < w->nobjects; i++) {
    morsim__object *o = w->objects[i];
    r->channel[i] = MORSIM__MCAP_NO_CHANNEL;
    if (!o->stream) continue;
    uint16_t schema = 0;
    for (int k = 0; k < ntypes; k++)
      if (types[k] == o->type) schema = ids[k];
    if (!schema) {
      char *text = type_schema(o->type);
      char name[160];
      snprintf(name, sizeof name, "morsim.%.140s", o->type->name);
      if (text) schema = morsim__mcap_schema(r->mcap, name, "jsonschema", text, strlen(text));
      free(text);
      if (!schema) {
        rc = fail_open(w, "cannot write a type's schema");
        break;
      }
      types[ntypes] = o->type;
      ids[ntypes++] = schema;
    }
    char topic[300], port[16];
    snprintf(topic, sizeof topic, "/%.290s", o->name);
    snprintf(port, sizeof port, "%d", morsim__object_stream_port(o));
    const char *meta[] = {"component", o->name, "type", o->type->name,
                          "direction", o->type->kind == MORSIM_KIND_SENSOR ? "out" : "in",
                          "port", port, NULL};
    r->channel[i] = morsim__mcap_channel(r->mcap, topic, "json", schema, meta);
    if (r->channel[i] == MORSIM__MCAP_NO_CHANNEL) rc = fail_open(w, morsim__mcap_error(r->mcap));
  }
  free(types);
  free(ids);
  if (!rc) rc = record_fleets(w);
  if (!rc) {
    /* The ports bound (replay serves the same ones). */
    char service[16], sync[16];
    snprintf(service, sizeof service, "%d", w->net ? w->net->service_port : -1);
    snprintf(sync, sizeof sync, "%d", w->net && w->net->sync ? w->net->sync_port : -1);
    const char *kv[] = {"service_port", service, "sync_port", sync, NULL};
    if (morsim__mcap_metadata(r->mcap, "morsim.ports", kv) != 0)
      rc = fail_open(w, morsim__mcap_error(r->mcap));
  }
  if (!rc) morsim__log(w, MORSIM_LOG_INFO, "recording to %s", r->path);
  return rc;
}

/* ------------------------------------------------------------- feeding */

int morsim_world_feed_stream(morsim_world *w, const char *name, const char *line, size_t len) {
  CHECK_WORLD(w);
  if (!name || !line) return morsim__world_fail(w, MORSIM_EINVAL, "feed: NULL name or line");
  if (!w->started) return morsim__world_fail(w, MORSIM_ESTATE, "feed: start the world first");
  morsim__object *o = morsim__world_find(w, name);
  int in = 0;
  morsim__fleet *f = o ? NULL : morsim__fleet_find_stream(w, name, &in);
  if (f && in) { /* a fleet's command stream (world/fleet.h): each member's record */
    while (len && (line[len - 1] == '\n' || line[len - 1] == '\r')) len--;
    if (len > f->max_line)
      return morsim__world_fail(w, MORSIM_ERANGE, "feed: a fleet command line over %zu bytes", f->max_line);
    if (!len) return 0;
    if (morsim__fleet_command(w, f, line, len) < 0)
      return morsim__world_fail(w, MORSIM_EPARSE, "feed: %s: not a JSON object of robot names to records",
                                name);
    return 0;
  }
  if (!o) return morsim__world_fail(w, MORSIM_ENOENT, "no robot or component named '%s'", name);
  if (o->type->kind != MORSIM_KIND_ACTUATOR)
    return morsim__world_fail(w, MORSIM_EINVAL, "feed: '%s' is not an actuator", name);
  while (len && (line[len - 1] == '\n' || line[len - 1] == '\r')) len--;
  if (len > MORSIM__MAX_STREAM_LINE)
    return morsim__world_fail(w, MORSIM_ERANGE, "feed: a stream line over %u bytes", MORSIM__MAX_STREAM_LINE);
  if (!len) return 0; /* empty lines are skipped, as on a stream */
  if (MORSIM__RECORDING(w)) morsim__record_stream(w, o, line, len);
  morsim__buf *cmd = morsim__object_command(o);
  if (!cmd) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  morsim__buf_clear(cmd);
  morsim__buf_append(cmd, line, len);
  if (cmd->oom) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  o->command_new = 1;
  return 0;
}

int morsim_world_feed_request(morsim_world *w, uint64_t conn, const char *line, size_t len) {
  CHECK_WORLD(w);
  if (!line) return morsim__world_fail(w, MORSIM_EINVAL, "feed: NULL line");
  if (!w->started) return morsim__world_fail(w, MORSIM_ESTATE, "feed: start the world first");
  while (len && (line[len - 1] == '\n' || line[len - 1] == '\r')) len--;
  if (len > MORSIM__REQ_MAX_LINE)
    return morsim__world_fail(w, MORSIM_ERANGE, "feed: a request over %d bytes", MORSIM__REQ_MAX_LINE);
  uint64_t id = FED_CONN | (conn & ~FED_CONN);
  morsim__request req;
  morsim__request_parse_line(line, len, &req);
  morsim__buf out = MORSIM__BUF_INIT;
  int recording = MORSIM__RECORDING(w);
  if (recording) morsim__record_service(w, 0, id, line, len);
  morsim__dispatch(w, id, &req, &out);
  if (recording && out.len) morsim__record_answers(w, id, out.data, out.len);
  int oom = out.oom;
  morsim__buf_free(&out);
  if (oom) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory");
  return 0;
}
