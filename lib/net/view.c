/* The live view: a Foxglove WebSocket server (foxglove.websocket.v1,
 * doc/view.md) on the world's own libuv loop, through libwebsockets' libuv
 * event library with the world's loop as a foreign loop. libwebsockets does
 * the HTTP handshake and the framing; this file maps the world onto the
 * protocol:
 *
 * channels    one JSON channel per streamed component (topic = its name,
 *             schema = a JSON Schema of its record from its type's field
 *             table), "/tf" (foxglove.FrameTransforms), "/scene"
 *             (foxglove.SceneUpdate), "/log" (foxglove.Log) and, for the
 *             single-layer LaserScanner family, "<name>/scan"
 *             (foxglove.LaserScan);
 * messages    a stream channel's payload is exactly the stream line's JSON
 *             (without the newline), stamped with the simulated time;
 * publish     a client channel on an actuator's topic feeds its stream:
 *             latest wins, merged on the actuator's next tick;
 * services    simulation, time and every component's services, the
 *             request's JSON payload being the parameters and the response
 *             MORSE's answer ({"status": ..., "result": ...});
 * clock       "/morsim/clock" (morsim.Clock): simulated time, real-time
 *             factor and whether lockstep gates the world, on a wall-clock
 *             timer (a gated world runs no ticks, yet its page must say so);
 * HTTP        a plain GET (no upgrade) gets the browser page
 *             (lib/net/view_page/, embedded at build time): exact paths
 *             only, anything else is a 404.
 *
 * A slow viewer never slows the world: each subscription keeps the newest
 * few messages (a ring; "/log" keeps more), older ones are dropped, the
 * kernel holds a bounded amount (TCP_NOTSENT_LOWAT), and a viewer whose
 * control messages (advertisements, service answers) pile up over
 * VIEW_BUDGET is closed.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "net/net.h"

#ifndef MORSIM_HAVE_VIEW

int morsim__view_start(morsim__net *n) {
  return morsim__world_fail(n->w, MORSIM_ESTATE, "no live view: built without libwebsockets");
}
void morsim__view_close(morsim__net *n) { (void)n; }
void morsim__view_free(morsim__net *n) { (void)n; }
int morsim__view_port(const morsim__net *n) { (void)n; return -1; }
int morsim__view_wants(morsim__net *n, const morsim__object *o) { (void)n; (void)o; return 0; }
void morsim__view_publish(morsim__net *n, morsim__object *o, const char *line, size_t len) {
  (void)n; (void)o; (void)line; (void)len;
}
void morsim__view_after_tick(morsim__net *n) { (void)n; }
void morsim__view_reply(morsim__net *n, uint64_t conn, const char *line, size_t len) {
  (void)n; (void)conn; (void)line; (void)len;
}
void morsim__view_log(morsim__net *n, int level, const char *msg) { (void)n; (void)level; (void)msg; }

#else

#include <cjson/cJSON.h>
#include <dlfcn.h>
#include <libwebsockets.h>
#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdio.h>
#include <sys/socket.h>
#include <unistd.h>

#include "cxx/geom.h"
#include "proto/jsonw.h"
#include "net/view_page.h"
#include "services/services.h"
#include "world/record.h"
#include "world/passive.h"

#define SUBPROTOCOL "foxglove.websocket.v1"
/* A client message (all its fragments) longer than this closes it (1009). */
#define VIEW_MAX_RX (1u << 20)
/* Control messages queued for one viewer beyond this close it. */
#define VIEW_BUDGET (4u << 20)
/* Kernel bytes unsent per viewer (TCP_NOTSENT_LOWAT). */
#define VIEW_LOWAT (64 * 1024)
/* Messages kept per subscription: the newest win. */
#define RING_STREAM 4
#define RING_LOG 256
#define MAX_CLIENT_CHANNELS 256
/* Mesh triangles drawn per passive object at most. */
#define MAX_MESH_TRIANGLES 20000
/* "/tf" and time at about this rate of simulated time, "/scene" at SCENE_HZ. */
#define TF_HZ 30.0
#define SCENE_HZ 2.0
/* "/morsim/clock" every this many wall microseconds. */
#define CLOCK_US 200000
/* The page's files go out in pieces of this size (on the stack). */
#define HTTP_CHUNK 8192

typedef enum { CH_STREAM, CH_TF, CH_SCENE, CH_LOG, CH_SCAN, CH_CLOCK } chan_kind;

typedef struct vchan {
  chan_kind kind;
  morsim__object *o;  /* CH_STREAM, CH_SCAN */
  char *topic;
  const char *schema_name;
  char *schema;
  int nsubs;
} vchan;

typedef struct vservice {
  const char *component; /* an object's name or a builtin's */
  const char *name;
} vservice;

typedef struct vsub {
  int active;
  uint32_t id;
  int head, n, cap;
  morsim__line **ring;
} vsub;

typedef struct vctl {
  struct vctl *next;
  int binary;
  size_t len;
  unsigned char data[]; /* LWS_PRE bytes, then the message */
} vctl;

typedef struct vclient_chan {
  uint32_t id;
  morsim__object *o;
  int twist; /* advertised as a geometry_msgs Twist (Foxglove's Teleop panel) */
} vclient_chan;

typedef struct session {
  struct lws *wsi;
  struct morsim__view *v;
  uint32_t serial;
  int counted;  /* in the world's connection count */
  int closing;
  vsub *subs;   /* one per channel */
  int rr;       /* round robin over channels */
  vctl *ctl_head, *ctl_tail;
  size_t ctl_bytes;
  int time_pending;
  uint64_t time_ns;
  vclient_chan clients[MAX_CLIENT_CHANNELS];
  int nclients;
  morsim__buf rx;
  int rx_binary;
  int rx_over;
  uint64_t dropped;
  struct session *next;
  /* a plain HTTP connection: the page file being sent, and how far */
  const morsim__page_file *http_file;
  size_t http_sent;
} session;

typedef struct morsim__view {
  morsim__net *net;
  struct lws_context *ctx;
  /* closed, its destruction waiting for the loop to close its handles
   * (libwebsockets' libuv support: a second lws_context_destroy, once
   * the loop has run, finishes it and frees the context) */
  struct lws_context *closing_ctx;
  int port;
  vchan *chans;
  int nchans;
  int ch_tf, ch_scene, ch_log, ch_clock;
  lws_sorted_usec_list_t clock_sul;
  int *stream_chan, *scan_chan; /* by object index, -1: none */
  vservice *services;
  int nservices;
  session *sessions;
  uint32_t next_serial;
  morsim__buf scratch;
  int in_log; /* a log line written while handling one */
  int scene_due;  /* someone subscribed to /scene: send all of it */
  int scene_full; /* the /scene being written has the static objects too */
  char session_id[48]; /* this server instance: wall time at start and pid */
} morsim__view;

/* ------------------------------------------------------------- helpers */

static uint64_t sim_ns(const morsim_world *w) {
  double t = morsim__world_now(w);
  return t > 0 ? (uint64_t)llround(t * 1e9) : 0;
}

static void jw_stamp(morsim__jw *jw, uint64_t ns) {
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "sec");
  morsim__jw_int(jw, (long long)(ns / 1000000000ull));
  morsim__jw_key(jw, "nsec");
  morsim__jw_int(jw, (long long)(ns % 1000000000ull));
  morsim__jw_object_end(jw);
}

static void jw_vec3(morsim__jw *jw, double x, double y, double z) {
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "x");
  morsim__jw_double(jw, x);
  morsim__jw_key(jw, "y");
  morsim__jw_double(jw, y);
  morsim__jw_key(jw, "z");
  morsim__jw_double(jw, z);
  morsim__jw_object_end(jw);
}

static void jw_pose(morsim__jw *jw, const morsim__xform *t) {
  double q[4];
  morsim__quat_from_rot(t->R, q);
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "position");
  jw_vec3(jw, t->p[0], t->p[1], t->p[2]);
  morsim__jw_key(jw, "orientation");
  morsim__jw_quat(jw, q);
  morsim__jw_object_end(jw);
}

static void jw_color(morsim__jw *jw, double r, double g, double b, double a) {
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "r");
  morsim__jw_double(jw, r);
  morsim__jw_key(jw, "g");
  morsim__jw_double(jw, g);
  morsim__jw_key(jw, "b");
  morsim__jw_double(jw, b);
  morsim__jw_key(jw, "a");
  morsim__jw_double(jw, a);
  morsim__jw_object_end(jw);
}

static void jw_kv(morsim__jw *jw, const char *k, const char *v) {
  morsim__jw_key(jw, k);
  morsim__jw_string(jw, v);
}

static morsim__line *line_new(const char *data, size_t len) {
  morsim__line *l = malloc(sizeof *l + len);
  if (!l) return NULL;
  l->refs = 1;
  l->len = len;
  memcpy(l->data, data, len);
  return l;
}

/* ------------------------------------------------------- JSON schemas */

static void schema_field(morsim__jw *jw, const morsim__field *f);

static void schema_fields(morsim__jw *jw, const morsim__field *fields, int n, const char *level) {
  morsim__jw_object_begin(jw);
  jw_kv(jw, "type", "object");
  morsim__jw_key(jw, "properties");
  morsim__jw_object_begin(jw);
  for (int i = 0; i < n; i++) {
    if (level && !morsim__field_in_level(&fields[i], level)) continue;
    morsim__jw_key(jw, fields[i].name);
    schema_field(jw, &fields[i]);
  }
  morsim__jw_object_end(jw);
  morsim__jw_object_end(jw);
}

static void schema_numbers(morsim__jw *jw, int n) {
  morsim__jw_object_begin(jw);
  jw_kv(jw, "type", "array");
  morsim__jw_key(jw, "items");
  morsim__jw_object_begin(jw);
  jw_kv(jw, "type", "number");
  morsim__jw_object_end(jw);
  if (n > 0) {
    morsim__jw_key(jw, "minItems");
    morsim__jw_int(jw, n);
    morsim__jw_key(jw, "maxItems");
    morsim__jw_int(jw, n);
  }
  morsim__jw_object_end(jw);
}

static void schema_named(morsim__jw *jw, const char *const *names) {
  morsim__jw_object_begin(jw);
  jw_kv(jw, "type", "object");
  morsim__jw_key(jw, "properties");
  morsim__jw_object_begin(jw);
  for (const char *const *p = names; *p; p++) {
    morsim__jw_key(jw, *p);
    morsim__jw_object_begin(jw);
    jw_kv(jw, "type", "number");
    morsim__jw_object_end(jw);
  }
  morsim__jw_object_end(jw);
  morsim__jw_object_end(jw);
}

static void schema_field(morsim__jw *jw, const morsim__field *f) {
  static const char *const euler[] = {"yaw", "pitch", "roll", NULL};
  static const char *const quat[] = {"x", "y", "z", "w", NULL};
  if (f->encode) { /* a layout of its own: any value */
    morsim__jw_object_begin(jw);
    jw_kv(jw, "description", f->doc ? f->doc : "");
    morsim__jw_object_end(jw);
    return;
  }
  switch (f->type) {
    case MORSIM__F_DOUBLE:
    case MORSIM__F_INT:
    case MORSIM__F_BOOL:
    case MORSIM__F_STRING:
      morsim__jw_object_begin(jw);
      jw_kv(jw, "type", f->type == MORSIM__F_DOUBLE ? "number"
                        : f->type == MORSIM__F_INT  ? "integer"
                        : f->type == MORSIM__F_BOOL ? "boolean"
                                                    : "string");
      jw_kv(jw, "description", f->doc ? f->doc : "");
      morsim__jw_object_end(jw);
      return;
    case MORSIM__F_VEC3:
      schema_numbers(jw, 3);
      return;
    case MORSIM__F_EULER:
      schema_named(jw, euler);
      return;
    case MORSIM__F_QUAT:
      schema_named(jw, quat);
      return;
    case MORSIM__F_NUMBERS:
      schema_numbers(jw, 0);
      return;
    case MORSIM__F_POINTS:
      morsim__jw_object_begin(jw);
      jw_kv(jw, "type", "array");
      morsim__jw_key(jw, "items");
      schema_numbers(jw, 3);
      morsim__jw_object_end(jw);
      return;
    case MORSIM__F_NAMED:
      morsim__jw_object_begin(jw);
      jw_kv(jw, "type", "object");
      morsim__jw_key(jw, "additionalProperties");
      morsim__jw_object_begin(jw);
      jw_kv(jw, "type", "number");
      morsim__jw_object_end(jw);
      morsim__jw_object_end(jw);
      return;
    case MORSIM__F_RECORDS:
      morsim__jw_object_begin(jw);
      jw_kv(jw, "type", "array");
      morsim__jw_key(jw, "items");
      schema_fields(jw, f->record, f->nrecord, NULL);
      morsim__jw_object_end(jw);
      return;
    default:
      morsim__jw_object_begin(jw);
      morsim__jw_object_end(jw);
      return;
  }
}

/* The record of `o` as get_local_data and its stream write it. */
static char *schema_of(const morsim__object *o) {
  morsim__buf b = {0};
  morsim__jw jw;
  morsim__jw_init(&jw, &b);
  morsim__jw_object_begin(&jw);
  jw_kv(&jw, "$schema", "https://json-schema.org/draft/2020-12/schema");
  jw_kv(&jw, "title", o->type->name);
  jw_kv(&jw, "type", "object");
  morsim__jw_key(&jw, "properties");
  morsim__jw_object_begin(&jw);
  if (o->type->kind == MORSIM_KIND_SENSOR) {
    morsim__jw_key(&jw, "timestamp");
    morsim__jw_object_begin(&jw);
    jw_kv(&jw, "type", "number");
    jw_kv(&jw, "description", "number of seconds in simulated time");
    morsim__jw_object_end(&jw);
  }
  for (int i = 0; i < o->type->nfields; i++) {
    const morsim__field *f = &o->type->fields[i];
    if (!morsim__field_in_level(f, o->level)) continue;
    morsim__jw_key(&jw, f->name);
    schema_field(&jw, f);
  }
  morsim__jw_object_end(&jw);
  morsim__jw_object_end(&jw);
  morsim__buf_putc(&b, '\0');
  if (b.oom) {
    morsim__buf_free(&b);
    return NULL;
  }
  return b.data;
}

/* A property's value as a double, or `def` when the type has none. */
static double prop_value(const morsim__object *o, const char *name, double def) {
  for (int i = 0; i < morsim__type_nprops(o->type); i++) {
    const morsim__field *f = morsim__type_prop(o->type, i);
    if (strcmp(f->name, name) != 0) continue;
    const char *p = (const char *)o->state + f->offset;
    if (f->type == MORSIM__F_DOUBLE) return *(const double *)p;
    if (f->type == MORSIM__F_INT) return (double)*(const long long *)p;
    if (f->type == MORSIM__F_BOOL) return (double)*(const int *)p;
    return def;
  }
  return def;
}

/* The LaserScanner family: a range_list and a single-layer arc. */
static int is_scanner(const morsim__object *o) {
  int ranges = 0;
  for (int i = 0; i < o->type->nfields; i++)
    ranges |= strcmp(o->type->fields[i].name, "range_list") == 0 &&
              o->type->fields[i].type == MORSIM__F_NUMBERS;
  return ranges && o->type->kind == MORSIM_KIND_SENSOR &&
         !isnan(prop_value(o, "scan_window", NAN)) && !isnan(prop_value(o, "resolution", NAN)) &&
         prop_value(o, "layers", 1) <= 1;
}

/* --------------------------------------------------------- channels */

static const char tf_schema[] =
    "{\"type\":\"object\",\"title\":\"foxglove.FrameTransforms\",\"properties\":{\"transforms\":"
    "{\"type\":\"array\",\"items\":{\"type\":\"object\",\"properties\":{"
    "\"timestamp\":{\"type\":\"object\",\"properties\":{\"sec\":{\"type\":\"integer\"},\"nsec\":{\"type\":\"integer\"}}},"
    "\"parent_frame_id\":{\"type\":\"string\"},\"child_frame_id\":{\"type\":\"string\"},"
    "\"translation\":{\"type\":\"object\",\"properties\":{\"x\":{\"type\":\"number\"},\"y\":{\"type\":\"number\"},\"z\":{\"type\":\"number\"}}},"
    "\"rotation\":{\"type\":\"object\",\"properties\":{\"x\":{\"type\":\"number\"},\"y\":{\"type\":\"number\"},\"z\":{\"type\":\"number\"},\"w\":{\"type\":\"number\"}}}}}}}}";
static const char scene_schema[] =
    "{\"type\":\"object\",\"title\":\"foxglove.SceneUpdate\",\"properties\":{"
    "\"deletions\":{\"type\":\"array\"},\"entities\":{\"type\":\"array\"}}}";
static const char log_schema[] =
    "{\"type\":\"object\",\"title\":\"foxglove.Log\",\"properties\":{"
    "\"timestamp\":{\"type\":\"object\",\"properties\":{\"sec\":{\"type\":\"integer\"},\"nsec\":{\"type\":\"integer\"}}},"
    "\"level\":{\"type\":\"integer\",\"description\":\"1 debug, 2 info, 3 warning, 4 error, 5 fatal\"},"
    "\"message\":{\"type\":\"string\"},\"name\":{\"type\":\"string\"},\"file\":{\"type\":\"string\"},"
    "\"line\":{\"type\":\"integer\"}}}";
static const char scan_schema[] =
    "{\"type\":\"object\",\"title\":\"foxglove.LaserScan\",\"properties\":{"
    "\"timestamp\":{\"type\":\"object\",\"properties\":{\"sec\":{\"type\":\"integer\"},\"nsec\":{\"type\":\"integer\"}}},"
    "\"frame_id\":{\"type\":\"string\"},\"pose\":{\"type\":\"object\"},"
    "\"start_angle\":{\"type\":\"number\"},\"end_angle\":{\"type\":\"number\"},"
    "\"ranges\":{\"type\":\"array\",\"items\":{\"type\":\"number\"}},"
    "\"intensities\":{\"type\":\"array\",\"items\":{\"type\":\"number\"}}}}";
static const char clock_schema[] =
    "{\"type\":\"object\",\"title\":\"morsim.Clock\",\"properties\":{"
    "\"sim_time\":{\"type\":\"number\",\"description\":\"simulated seconds (Unix time unless relative)\"},"
    "\"ticks\":{\"type\":\"integer\"},\"tick_rate\":{\"type\":\"number\"},"
    "\"time_scale\":{\"type\":\"number\"},"
    "\"real_time_factor\":{\"type\":\"number\",\"description\":\"simulated seconds per wall second over the last second\"},"
    "\"mode\":{\"type\":\"string\",\"description\":\"time mode, as time/mode answers\"},"
    "\"gating\":{\"type\":\"boolean\",\"description\":\"a sync or lockstep client gates the ticks\"},"
    "\"waiting\":{\"type\":\"boolean\",\"description\":\"gated and waiting for a client to release a tick\"}}}";

static int add_chan(morsim__view *v, chan_kind kind, morsim__object *o, const char *topic,
                    const char *schema_name, const char *schema) {
  vchan *c = &v->chans[v->nchans];
  memset(c, 0, sizeof *c);
  c->kind = kind;
  c->o = o;
  c->topic = strdup(topic);
  c->schema_name = schema_name;
  c->schema = schema ? strdup(schema) : schema_of(o);
  if (!c->topic || !c->schema) {
    free(c->topic);
    free(c->schema);
    return -1;
  }
  return v->nchans++;
}

static int build_channels(morsim__view *v) {
  morsim__net *n = v->net;
  morsim_world *w = n->w;
  v->chans = calloc((size_t)(2 * n->nstreams + 4), sizeof *v->chans);
  v->stream_chan = malloc(sizeof(int) * (size_t)(w->nobjects + 1));
  v->scan_chan = malloc(sizeof(int) * (size_t)(w->nobjects + 1));
  if (!v->chans || !v->stream_chan || !v->scan_chan) return -1;
  for (int i = 0; i < w->nobjects; i++) v->stream_chan[i] = v->scan_chan[i] = -1;
  /* The streams in their (sorted) port order, then the scans, then ours. */
  for (int i = 0; i < n->nstreams; i++) {
    morsim__object *o = n->streams[i].obj;
    int c = add_chan(v, CH_STREAM, o, o->name, o->type->name, NULL);
    if (c < 0) return -1;
    v->stream_chan[o->index] = c;
  }
  char topic[512];
  for (int i = 0; i < n->nstreams; i++) {
    morsim__object *o = n->streams[i].obj;
    if (!is_scanner(o)) continue;
    snprintf(topic, sizeof topic, "%.500s/scan", o->name);
    int c = add_chan(v, CH_SCAN, o, topic, "foxglove.LaserScan", scan_schema);
    if (c < 0) return -1;
    v->scan_chan[o->index] = c;
  }
  if ((v->ch_tf = add_chan(v, CH_TF, NULL, "/tf", "foxglove.FrameTransforms", tf_schema)) < 0 ||
      (v->ch_scene = add_chan(v, CH_SCENE, NULL, "/scene", "foxglove.SceneUpdate", scene_schema)) < 0 ||
      (v->ch_log = add_chan(v, CH_LOG, NULL, "/log", "foxglove.Log", log_schema)) < 0 ||
      (v->ch_clock = add_chan(v, CH_CLOCK, NULL, "/morsim/clock", "morsim.Clock", clock_schema)) < 0)
    return -1;
  return 0;
}

static int build_services(morsim__view *v) {
  morsim_world *w = v->net->w;
  int cap = morsim__svc_simulation.nservices + morsim__svc_time.nservices;
  const char *names[256];
  for (int i = 0; i < w->nobjects; i++)
    if (w->objects[i]->services) cap += morsim__services_list(w->objects[i], names, 256);
  v->services = calloc((size_t)cap + 1, sizeof *v->services);
  if (!v->services) return -1;
  const morsim__builtin *builtins[] = {&morsim__svc_simulation, &morsim__svc_time};
  for (int b = 0; b < 2; b++)
    for (int i = 0; i < builtins[b]->nservices; i++)
      v->services[v->nservices++] = (vservice){builtins[b]->name, builtins[b]->services[i].name};
  for (int i = 0; i < w->nobjects; i++) {
    morsim__object *o = w->objects[i];
    if (!o->services) continue;
    int k = morsim__services_list(o, names, 256);
    for (int j = 0; j < k && v->nservices < cap; j++)
      v->services[v->nservices++] = (vservice){o->name, names[j]};
  }
  return 0;
}

/* ---------------------------------------------------------- sessions */

static void sub_clear(vsub *s) {
  for (int i = 0; i < s->n; i++) morsim__line_unref(s->ring[(s->head + i) % s->cap]);
  s->n = s->head = 0;
}

static void session_free(session *s) {
  if (s->subs)
    for (int i = 0; i < s->v->nchans; i++) {
      sub_clear(&s->subs[i]);
      free(s->subs[i].ring);
      if (s->subs[i].active) s->v->chans[i].nsubs--;
    }
  free(s->subs);
  s->subs = NULL;
  for (vctl *c = s->ctl_head, *next; c; c = next) {
    next = c->next;
    free(c);
  }
  s->ctl_head = s->ctl_tail = NULL;
  s->ctl_bytes = 0;
  morsim__buf_free(&s->rx);
}

/* Queues a control message (JSON text, or binary) in order. */
static void send_ctl(session *s, const void *data, size_t len, int binary) {
  if (s->closing) return;
  if (s->ctl_bytes + len > VIEW_BUDGET) {
    morsim__log(s->v->net->w, MORSIM_LOG_WARNING,
                "view client %u: over %u bytes of messages it does not read; closing it",
                (unsigned)s->serial, VIEW_BUDGET);
    s->closing = 1;
    lws_set_timeout(s->wsi, PENDING_TIMEOUT_USER_OK, LWS_TO_KILL_ASYNC);
    return;
  }
  vctl *c = malloc(sizeof *c + LWS_PRE + len);
  if (!c) return;
  c->next = NULL;
  c->binary = binary;
  c->len = len;
  memcpy(c->data + LWS_PRE, data, len);
  if (s->ctl_tail) s->ctl_tail->next = c;
  else s->ctl_head = c;
  s->ctl_tail = c;
  s->ctl_bytes += len;
  lws_callback_on_writable(s->wsi);
}

static void send_buf(session *s, morsim__buf *b) {
  if (!b->oom) send_ctl(s, b->data, b->len, 0);
}

static void send_status(session *s, int level, const char *msg) {
  morsim__buf b = {0};
  morsim__jw jw;
  morsim__jw_init(&jw, &b);
  morsim__jw_object_begin(&jw);
  jw_kv(&jw, "op", "status");
  morsim__jw_key(&jw, "level");
  morsim__jw_int(&jw, level);
  jw_kv(&jw, "message", msg);
  morsim__jw_object_end(&jw);
  send_buf(s, &b);
  morsim__buf_free(&b);
}

static void push(session *s, int chan, morsim__line *l) {
  vsub *sub = &s->subs[chan];
  if (!sub->active || s->closing) return;
  if (!sub->ring) {
    sub->cap = s->v->chans[chan].kind == CH_LOG ? RING_LOG : RING_STREAM;
    sub->ring = calloc((size_t)sub->cap, sizeof *sub->ring);
    if (!sub->ring) return;
  }
  if (sub->n == sub->cap) { /* the oldest goes */
    morsim__line_unref(sub->ring[sub->head]);
    sub->head = (sub->head + 1) % sub->cap;
    sub->n--;
    s->dropped++;
  }
  l->refs++;
  sub->ring[(sub->head + sub->n) % sub->cap] = l;
  sub->n++;
  lws_callback_on_writable(s->wsi);
}

static void publish_chan(morsim__view *v, int chan, const char *data, size_t len) {
  if (chan < 0 || v->chans[chan].nsubs == 0) return;
  morsim__line *l = line_new(data, len);
  if (!l) return;
  for (session *s = v->sessions; s; s = s->next) push(s, chan, l);
  morsim__line_unref(l);
}

static void send_hello(session *s) {
  morsim__view *v = s->v;
  morsim__buf b = {0};
  morsim__jw jw;
  morsim__jw_init(&jw, &b);
  morsim__jw_object_begin(&jw);
  jw_kv(&jw, "op", "serverInfo");
  char name[64];
  snprintf(name, sizeof name, "morsim %s", morsim_version_string());
  jw_kv(&jw, "name", name);
  morsim__jw_key(&jw, "capabilities");
  morsim__jw_array_begin(&jw);
  morsim__jw_string(&jw, "clientPublish");
  morsim__jw_string(&jw, "services");
  morsim__jw_string(&jw, "time");
  morsim__jw_array_end(&jw);
  morsim__jw_key(&jw, "supportedEncodings");
  morsim__jw_array_begin(&jw);
  morsim__jw_string(&jw, "json");
  morsim__jw_array_end(&jw);
  morsim__jw_key(&jw, "metadata");
  morsim__jw_object_begin(&jw);
  jw_kv(&jw, "environment", v->net->w->environment);
  morsim__jw_object_end(&jw);
  jw_kv(&jw, "sessionId", v->session_id);
  morsim__jw_object_end(&jw);
  send_buf(s, &b);

  morsim__buf_clear(&b);
  morsim__jw_init(&jw, &b);
  morsim__jw_object_begin(&jw);
  jw_kv(&jw, "op", "advertise");
  morsim__jw_key(&jw, "channels");
  morsim__jw_array_begin(&jw);
  for (int i = 0; i < v->nchans; i++) {
    morsim__jw_object_begin(&jw);
    morsim__jw_key(&jw, "id");
    morsim__jw_int(&jw, i + 1);
    jw_kv(&jw, "topic", v->chans[i].topic);
    jw_kv(&jw, "encoding", "json");
    jw_kv(&jw, "schemaName", v->chans[i].schema_name);
    jw_kv(&jw, "schema", v->chans[i].schema);
    jw_kv(&jw, "schemaEncoding", "jsonschema");
    morsim__jw_object_end(&jw);
  }
  morsim__jw_array_end(&jw);
  morsim__jw_object_end(&jw);
  send_buf(s, &b);

  morsim__buf_clear(&b);
  morsim__jw_init(&jw, &b);
  morsim__jw_object_begin(&jw);
  jw_kv(&jw, "op", "advertiseServices");
  morsim__jw_key(&jw, "services");
  morsim__jw_array_begin(&jw);
  char sname[512];
  for (int i = 0; i < v->nservices; i++) {
    morsim__jw_object_begin(&jw);
    morsim__jw_key(&jw, "id");
    morsim__jw_int(&jw, i + 1);
    snprintf(sname, sizeof sname, "%.300s/%.200s", v->services[i].component, v->services[i].name);
    jw_kv(&jw, "name", sname);
    jw_kv(&jw, "type", "morse.service");
    jw_kv(&jw, "requestSchema",
          "{\"description\":\"the service's parameters: a JSON array (or nothing)\",\"type\":\"array\"}");
    jw_kv(&jw, "responseSchema",
          "{\"type\":\"object\",\"properties\":{\"status\":{\"type\":\"string\"},\"result\":{}}}");
    morsim__jw_object_end(&jw);
  }
  morsim__jw_array_end(&jw);
  morsim__jw_object_end(&jw);
  send_buf(s, &b);
  morsim__buf_free(&b);
}

static session *find_session(morsim__view *v, uint32_t serial) {
  for (session *s = v->sessions; s; s = s->next)
    if (s->serial == serial) return s;
  return NULL;
}

/* ------------------------------------------------------ client input */

static int json_u32(const cJSON *o, const char *key, uint32_t *out) {
  const cJSON *x = cJSON_GetObjectItemCaseSensitive(o, key);
  if (!cJSON_IsNumber(x) || x->valuedouble < 0 || x->valuedouble > 4294967295.0 ||
      x->valuedouble != floor(x->valuedouble))
    return -1;
  *out = (uint32_t)x->valuedouble;
  return 0;
}

static void op_subscribe(session *s, const cJSON *msg) {
  const cJSON *subs = cJSON_GetObjectItemCaseSensitive(msg, "subscriptions");
  if (!cJSON_IsArray(subs)) {
    send_status(s, 2, "subscribe: 'subscriptions' must be an array");
    return;
  }
  const cJSON *e;
  cJSON_ArrayForEach(e, subs) {
    uint32_t id, chan;
    if (json_u32(e, "id", &id) || json_u32(e, "channelId", &chan)) {
      send_status(s, 2, "subscribe: each subscription needs an integer 'id' and 'channelId'");
      continue;
    }
    if (chan < 1 || chan > (uint32_t)s->v->nchans) {
      send_status(s, 2, "subscribe: no such channel");
      continue;
    }
    int dup = 0;
    for (int i = 0; i < s->v->nchans; i++) dup |= s->subs[i].active && s->subs[i].id == id;
    vsub *sub = &s->subs[chan - 1];
    if (dup || sub->active) {
      send_status(s, 2, dup ? "subscribe: the subscription id is in use"
                            : "subscribe: the channel is already subscribed");
      continue;
    }
    sub->active = 1;
    sub->id = id;
    s->v->chans[chan - 1].nsubs++;
    if (s->v->chans[chan - 1].kind == CH_SCENE) s->v->scene_due = 1;
  }
}

static void op_unsubscribe(session *s, const cJSON *msg) {
  const cJSON *ids = cJSON_GetObjectItemCaseSensitive(msg, "subscriptionIds");
  if (!cJSON_IsArray(ids)) {
    send_status(s, 2, "unsubscribe: 'subscriptionIds' must be an array");
    return;
  }
  const cJSON *e;
  cJSON_ArrayForEach(e, ids) {
    if (!cJSON_IsNumber(e)) continue;
    for (int i = 0; i < s->v->nchans; i++) {
      vsub *sub = &s->subs[i];
      if (sub->active && (double)sub->id == e->valuedouble) {
        sub->active = 0;
        sub_clear(sub);
        s->v->chans[i].nsubs--;
      }
    }
  }
}

static void op_client_advertise(session *s, const cJSON *msg) {
  morsim_world *w = s->v->net->w;
  const cJSON *chans = cJSON_GetObjectItemCaseSensitive(msg, "channels");
  if (!cJSON_IsArray(chans)) {
    send_status(s, 2, "advertise: 'channels' must be an array");
    return;
  }
  const cJSON *e;
  char text[600];
  cJSON_ArrayForEach(e, chans) {
    uint32_t id;
    const cJSON *topic = cJSON_GetObjectItemCaseSensitive(e, "topic");
    const cJSON *enc = cJSON_GetObjectItemCaseSensitive(e, "encoding");
    if (json_u32(e, "id", &id) || !cJSON_IsString(topic)) {
      send_status(s, 2, "advertise: each channel needs an integer 'id' and a 'topic'");
      continue;
    }
    morsim__object *o = morsim__world_find(w, topic->valuestring);
    if (!o || o->type->kind != MORSIM_KIND_ACTUATOR || !o->stream) {
      snprintf(text, sizeof text, "advertise: '%.500s' is not a streamed actuator", topic->valuestring);
      send_status(s, 2, text);
      continue;
    }
    if (cJSON_IsString(enc) && strcmp(enc->valuestring, "json") != 0) {
      send_status(s, 2, "advertise: only the json encoding is supported");
      continue;
    }
    int slot = -1;
    for (int i = 0; i < s->nclients; i++)
      if (s->clients[i].id == id) slot = i;
    if (slot < 0) {
      if (s->nclients == MAX_CLIENT_CHANNELS) {
        send_status(s, 2, "advertise: too many client channels");
        continue;
      }
      slot = s->nclients++;
    }
    const cJSON *schema = cJSON_GetObjectItemCaseSensitive(e, "schemaName");
    int twist = cJSON_IsString(schema) && strstr(schema->valuestring, "Twist") != NULL;
    s->clients[slot] = (vclient_chan){id, o, twist};
  }
}

static void op_client_unadvertise(session *s, const cJSON *msg) {
  const cJSON *ids = cJSON_GetObjectItemCaseSensitive(msg, "channelIds"), *e;
  if (!cJSON_IsArray(ids)) {
    send_status(s, 2, "unadvertise: 'channelIds' must be an array");
    return;
  }
  cJSON_ArrayForEach(e, ids) {
    if (!cJSON_IsNumber(e)) continue;
    for (int i = 0; i < s->nclients; i++)
      if ((double)s->clients[i].id == e->valuedouble) s->clients[i--] = s->clients[--s->nclients];
  }
}

static void on_text(session *s, const char *data, size_t len) {
  cJSON *msg = cJSON_ParseWithLength(data, len);
  const cJSON *op = msg ? cJSON_GetObjectItemCaseSensitive(msg, "op") : NULL;
  if (!cJSON_IsString(op)) {
    send_status(s, 2, msg ? "a JSON message needs a string 'op'" : "not valid JSON");
  } else if (strcmp(op->valuestring, "subscribe") == 0) {
    op_subscribe(s, msg);
  } else if (strcmp(op->valuestring, "unsubscribe") == 0) {
    op_unsubscribe(s, msg);
  } else if (strcmp(op->valuestring, "advertise") == 0) {
    op_client_advertise(s, msg);
  } else if (strcmp(op->valuestring, "unadvertise") == 0) {
    op_client_unadvertise(s, msg);
  } else {
    char text[160];
    snprintf(text, sizeof text, "unsupported op '%.100s'", op->valuestring);
    send_status(s, 1, text);
  }
  cJSON_Delete(msg);
}

static int has_field(const morsim__object *o, const char *name) {
  for (int i = 0; i < o->type->nfields; i++)
    if (strcmp(o->type->fields[i].name, name) == 0) return 1;
  return 0;
}

/* A geometry_msgs Twist ({"linear": {"x"...}, "angular": {"z"...}}, what
 * Foxglove's Teleop panel publishes) as the actuator's own record: v and w
 * (MotionVW and its kin), or x, y and w (MotionXYW). 0 when it is not one. */
static int twist_record(const morsim__object *o, const char *data, size_t len, morsim__buf *out) {
  cJSON *t = cJSON_ParseWithLength(data, len);
  const cJSON *lin = cJSON_GetObjectItemCaseSensitive(t, "linear");
  const cJSON *ang = cJSON_GetObjectItemCaseSensitive(t, "angular");
  if (!cJSON_IsObject(lin) || !cJSON_IsObject(ang) || !has_field(o, "w")) {
    cJSON_Delete(t);
    return 0;
  }
  const cJSON *lx = cJSON_GetObjectItemCaseSensitive(lin, "x");
  const cJSON *ly = cJSON_GetObjectItemCaseSensitive(lin, "y");
  const cJSON *az = cJSON_GetObjectItemCaseSensitive(ang, "z");
  double x = cJSON_IsNumber(lx) ? lx->valuedouble : 0, y = cJSON_IsNumber(ly) ? ly->valuedouble : 0;
  double z = cJSON_IsNumber(az) ? az->valuedouble : 0;
  cJSON_Delete(t);
  morsim__jw jw;
  morsim__jw_init(&jw, out);
  morsim__jw_object_begin(&jw);
  if (has_field(o, "v")) {
    morsim__jw_key(&jw, "v");
    morsim__jw_double(&jw, x);
  } else if (has_field(o, "x") && has_field(o, "y")) {
    morsim__jw_key(&jw, "x");
    morsim__jw_double(&jw, x);
    morsim__jw_key(&jw, "y");
    morsim__jw_double(&jw, y);
  } else {
    morsim__buf_clear(out);
    return 0;
  }
  morsim__jw_key(&jw, "w");
  morsim__jw_double(&jw, z);
  morsim__jw_object_end(&jw);
  return !out->oom;
}

static uint32_t le32(const unsigned char *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void put_le32(unsigned char *p, uint32_t v) {
  for (int i = 0; i < 4; i++) p[i] = (unsigned char)(v >> (8 * i));
}

static void put_le64(unsigned char *p, uint64_t v) {
  for (int i = 0; i < 8; i++) p[i] = (unsigned char)(v >> (8 * i));
}

/* A serviceCallResponse carrying MORSE's answer line `<id> STATUS [json]`. */
static void send_answer(session *s, uint32_t service, uint32_t call, const char *line, size_t len) {
  while (len && (line[len - 1] == '\n' || line[len - 1] == '\r')) len--;
  const char *sp = memchr(line, ' ', len);
  const char *status = sp ? sp + 1 : line + len;
  const char *end = line + len;
  const char *sp2 = memchr(status, ' ', (size_t)(end - status));
  size_t status_len = (size_t)((sp2 ? sp2 : end) - status);
  morsim__buf b = {0};
  unsigned char head[17];
  head[0] = 0x03;
  put_le32(head + 1, service);
  put_le32(head + 5, call);
  put_le32(head + 9, 4);
  memcpy(head + 13, "json", 4);
  morsim__buf_append(&b, head, sizeof head);
  morsim__jw jw;
  morsim__jw_init(&jw, &b);
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "status");
  morsim__jw_stringn(&jw, status, status_len);
  morsim__jw_key(&jw, "result");
  if (sp2 && sp2 + 1 < end) morsim__jw_raw(&jw, sp2 + 1, (size_t)(end - sp2 - 1));
  else morsim__jw_null(&jw);
  morsim__jw_object_end(&jw);
  if (!b.oom) send_ctl(s, b.data, b.len, 1);
  morsim__buf_free(&b);
}

static void service_call(session *s, const unsigned char *p, size_t len) {
  morsim__view *v = s->v;
  if (len < 13 || 13 + (size_t)le32(p + 9) > len) {
    send_status(s, 2, "serviceCallRequest: truncated");
    return;
  }
  uint32_t service = le32(p + 1), call = le32(p + 5), enc_len = le32(p + 9);
  const char *payload = (const char *)p + 13 + enc_len;
  size_t plen = len - 13 - enc_len;
  if (enc_len != 4 || memcmp(p + 13, "json", 4) != 0) {
    send_status(s, 2, "serviceCallRequest: only the json encoding is supported");
    return;
  }
  if (service < 1 || service > (uint32_t)v->nservices) {
    send_status(s, 2, "serviceCallRequest: no such service");
    return;
  }
  const vservice *svc = &v->services[service - 1];
  /* The parameters: the payload as MORSE's request line carries them. */
  cJSON *params = plen ? cJSON_ParseWithLength(payload, plen) : NULL;
  if (plen && !params) {
    char id[48];
    int k = snprintf(id, sizeof id, "v%u.%u FAILED \"the payload is not valid JSON\"", service, call);
    send_answer(s, service, call, id, (size_t)k);
    return;
  }
  int none = !params || cJSON_IsNull(params) ||
             (cJSON_IsObject(params) && !params->child);
  cJSON_Delete(params);
  morsim__buf line = {0};
  morsim__buf_printf(&line, "v%u.%u %s %s", service, call, svc->component, svc->name);
  if (!none) {
    morsim__buf_putc(&line, ' ');
    morsim__buf_append(&line, payload, plen);
  }
  /* One line: newlines inside JSON are whitespace. */
  for (size_t i = 0; i < line.len; i++)
    if (line.data[i] == '\n' || line.data[i] == '\r') line.data[i] = ' ';
  if (line.oom) {
    morsim__buf_free(&line);
    return;
  }
  morsim__request req;
  morsim__request_parse_line(line.data, line.len, &req);
  morsim__buf out = {0};
  morsim_world *w = v->net->w;
  uint64_t conn = MORSIM__VIEW_CONN | s->serial;
  /* Recorded like the service port's: the request as a MORSE line, and its
   * answer (later async answers go through io_reply, which records them). */
  if (MORSIM__RECORDING(w)) morsim__record_service(w, 0, conn, line.data, line.len);
  morsim__dispatch(w, conn, &req, &out);
  if (out.len && MORSIM__RECORDING(w)) morsim__record_answers(w, conn, out.data, out.len);
  if (out.len) send_answer(s, service, call, out.data, out.len);
  morsim__buf_free(&out);
  morsim__buf_free(&line);
  morsim__net_reschedule(v->net); /* a request may change what may tick */
}

static void on_binary(session *s, const unsigned char *p, size_t len) {
  if (len < 1) {
    send_status(s, 2, "an empty binary message");
    return;
  }
  if (p[0] == 0x01) {
    if (len < 5) {
      send_status(s, 2, "clientMessageData: truncated");
      return;
    }
    uint32_t id = le32(p + 1);
    for (int i = 0; i < s->nclients; i++) {
      if (s->clients[i].id != id) continue;
      morsim__object *o = s->clients[i].o;
      /* As a stream line: latest wins, merged on the actuator's next tick. */
      morsim__buf *cmd = morsim__object_command(o);
      if (!cmd) return; /* out of memory */
      morsim__buf_clear(cmd);
      if (!s->clients[i].twist || !twist_record(o, (const char *)p + 5, len - 5, cmd)) {
        morsim__buf_clear(cmd);
        morsim__buf_append(cmd, p + 5, len - 5);
      }
      o->command_new = 1;
      /* Recorded as the line its stream would have carried. */
      if (MORSIM__RECORDING(s->v->net->w))
        morsim__record_stream(s->v->net->w, o, cmd->data, cmd->len);
      return;
    }
    send_status(s, 2, "clientMessageData: the channel is not advertised");
  } else if (p[0] == 0x02) {
    service_call(s, p, len);
  } else {
    char text[64];
    snprintf(text, sizeof text, "unknown binary opcode 0x%02x", p[0]);
    send_status(s, 2, text);
  }
}

/* ---------------------------------------------------------- writing */

static void set_lowat(struct lws *wsi) {
  int fd = (int)lws_get_socket_fd(wsi), v = VIEW_LOWAT;
  if (fd >= 0) setsockopt(fd, IPPROTO_TCP, TCP_NOTSENT_LOWAT, &v, sizeof v);
}

/* One message per writable callback: control first, then time, then the
 * subscriptions in turn. Returns -1 to close. */
static int write_one(session *s) {
  morsim__view *v = s->v;
  if (s->ctl_head) {
    vctl *c = s->ctl_head;
    s->ctl_head = c->next;
    if (!s->ctl_head) s->ctl_tail = NULL;
    s->ctl_bytes -= c->len;
    int r = lws_write(s->wsi, c->data + LWS_PRE, c->len, c->binary ? LWS_WRITE_BINARY : LWS_WRITE_TEXT);
    free(c);
    return r < 0 ? -1 : 0;
  }
  if (s->time_pending) {
    unsigned char b[LWS_PRE + 9];
    b[LWS_PRE] = 0x02;
    put_le64(b + LWS_PRE + 1, s->time_ns);
    s->time_pending = 0;
    return lws_write(s->wsi, b + LWS_PRE, 9, LWS_WRITE_BINARY) < 0 ? -1 : 0;
  }
  for (int k = 0; k < v->nchans; k++) {
    int i = (s->rr + k) % v->nchans;
    vsub *sub = &s->subs[i];
    if (!sub->n) continue;
    morsim__line *l = sub->ring[sub->head];
    sub->head = (sub->head + 1) % sub->cap;
    sub->n--;
    s->rr = i + 1;
    morsim__buf *b = &v->scratch;
    morsim__buf_clear(b);
    if (morsim__buf_reserve(b, LWS_PRE + 13 + l->len) != 0) {
      morsim__line_unref(l);
      return 0;
    }
    /* The first 8 bytes of the line are its simulated timestamp. */
    unsigned char *p = (unsigned char *)b->data + LWS_PRE;
    uint64_t ns;
    memcpy(&ns, l->data, sizeof ns);
    p[0] = 0x01;
    put_le32(p + 1, sub->id);
    put_le64(p + 5, ns);
    memcpy(p + 13, l->data + sizeof ns, l->len - sizeof ns);
    size_t total = 13 + l->len - sizeof ns;
    morsim__line_unref(l);
    return lws_write(s->wsi, p, total, LWS_WRITE_BINARY) < 0 ? -1 : 0;
  }
  return 0;
}

static int has_output(const session *s) {
  if (s->ctl_head || s->time_pending) return 1;
  for (int i = 0; i < s->v->nchans; i++)
    if (s->subs[i].n) return 1;
  return 0;
}

/* ------------------------------------------------- the browser page */

/* The page file at URL path `path` ("/" is index.html): exact matches in
 * the embedded table only, so no path can name anything else. */
static const morsim__page_file *page_file(const char *path) {
  if (!path) return NULL;
  if (strcmp(path, "/") == 0) path = "/index.html";
  for (int i = 0; i < morsim__view_page_file_count; i++)
    if (strcmp(morsim__view_page_files[i].path, path) == 0) return &morsim__view_page_files[i];
  return NULL;
}

static const unsigned char not_found_text[] = "not found\n";
static const morsim__page_file not_found = {"", "text/plain; charset=utf-8", not_found_text,
                                            sizeof not_found_text - 1};

/* A plain HTTP request (no upgrade): GET or HEAD of a page file, else 404
 * (405 for other methods, then the connection closes). The body goes out
 * from the writeable callback. */
static int http_request(session *s, struct lws *wsi, const char *path) {
  int get = lws_hdr_total_length(wsi, WSI_TOKEN_GET_URI) > 0;
  int head = !get && lws_hdr_total_length(wsi, WSI_TOKEN_HEAD_URI) > 0;
  if (!get && !head) {
    lws_return_http_status(wsi, HTTP_STATUS_METHOD_NOT_ALLOWED, NULL);
    return -1;
  }
  const morsim__page_file *f = page_file(path);
  unsigned status = f ? HTTP_STATUS_OK : HTTP_STATUS_NOT_FOUND;
  if (!f) f = &not_found;
  unsigned char buf[LWS_PRE + 1024], *start = buf + LWS_PRE, *p = start, *end = buf + sizeof buf - 1;
  static const char nocache[] = "no-cache", nosniff[] = "nosniff";
  if (lws_add_http_common_headers(wsi, status, f->content_type, f->len, &p, end) ||
      lws_add_http_header_by_name(wsi, (const unsigned char *)"cache-control:",
                                  (const unsigned char *)nocache, (int)strlen(nocache), &p, end) ||
      lws_add_http_header_by_name(wsi, (const unsigned char *)"x-content-type-options:",
                                  (const unsigned char *)nosniff, (int)strlen(nosniff), &p, end) ||
      lws_finalize_write_http_header(wsi, start, &p, end))
    return -1;
  if (head || f->len == 0) return lws_http_transaction_completed(wsi) ? -1 : 0;
  s->http_file = f;
  s->http_sent = 0;
  lws_callback_on_writable(wsi);
  return 0;
}

/* The next piece of the file being sent; the last one ends the transaction. */
static int http_write(session *s, struct lws *wsi) {
  unsigned char out[LWS_PRE + HTTP_CHUNK];
  const morsim__page_file *f = s->http_file;
  size_t left = f->len - s->http_sent, k = left > HTTP_CHUNK ? HTTP_CHUNK : left;
  int final = k == left;
  memcpy(out + LWS_PRE, f->data + s->http_sent, k);
  if (lws_write(wsi, out + LWS_PRE, k, final ? LWS_WRITE_HTTP_FINAL : LWS_WRITE_HTTP) != (int)k)
    return -1;
  s->http_sent += k;
  if (!final) {
    lws_callback_on_writable(wsi);
    return 0;
  }
  s->http_file = NULL;
  s->http_sent = 0;
  return lws_http_transaction_completed(wsi) ? -1 : 0;
}

/* ---------------------------------------------------- the lws callback */

static int callback(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in,
                    size_t len) {
  session *s = user;
  struct lws_context *cx = lws_get_context(wsi);
  morsim__view *v = cx ? lws_context_user(cx) : NULL;
  switch (reason) {
    case LWS_CALLBACK_FILTER_PROTOCOL_CONNECTION:
      if (!v || !v->net || v->net->shutting_down) return 1;
      if (v->net->nconns >= v->net->w->max_connections) {
        morsim__log(v->net->w, MORSIM_LOG_WARNING,
                    "refusing a view connection: the limit of %d connections is reached",
                    v->net->w->max_connections);
        return 1;
      }
      return 0;
    case LWS_CALLBACK_ESTABLISHED: {
      if (!v) return -1;
      memset(s, 0, sizeof *s);
      s->wsi = wsi;
      s->v = v;
      s->serial = ++v->next_serial;
      s->subs = calloc((size_t)v->nchans, sizeof *s->subs);
      if (!s->subs) return -1;
      s->counted = 1;
      v->net->nconns++;
      s->next = v->sessions;
      v->sessions = s;
      set_lowat(wsi);
      morsim__log(v->net->w, MORSIM_LOG_DEBUG, "view client %u connected", (unsigned)s->serial);
      send_hello(s);
      return 0;
    }
    case LWS_CALLBACK_CLOSED:
      if (!s || !s->v) return 0;
      for (session **pp = &v->sessions; *pp; pp = &(*pp)->next)
        if (*pp == s) {
          *pp = s->next;
          break;
        }
      if (s->counted) v->net->nconns--;
      s->counted = 0;
      morsim__log(v->net->w, MORSIM_LOG_DEBUG, "view client %u left (%llu messages dropped for it)",
                  (unsigned)s->serial, (unsigned long long)s->dropped);
      morsim__services_conn_closed(v->net->w, MORSIM__VIEW_CONN | s->serial);
      session_free(s);
      s->v = NULL;
      return 0;
    case LWS_CALLBACK_RECEIVE: {
      if (!s || !s->v || s->closing) return s && s->closing ? -1 : 0;
      if (lws_is_first_fragment(wsi)) {
        morsim__buf_clear(&s->rx);
        s->rx_binary = lws_frame_is_binary(wsi);
        s->rx_over = 0;
      }
      if (s->rx.len + len > VIEW_MAX_RX) {
        morsim__log(v->net->w, MORSIM_LOG_WARNING,
                    "view client %u: a message over %u bytes; closing it", (unsigned)s->serial,
                    VIEW_MAX_RX);
        lws_close_reason(wsi, LWS_CLOSE_STATUS_MESSAGE_TOO_LARGE, (unsigned char *)"too large", 9);
        return -1;
      }
      morsim__buf_append(&s->rx, in, len);
      if (s->rx.oom) return -1;
      if (!lws_is_final_fragment(wsi) || lws_remaining_packet_payload(wsi)) return 0;
      if (s->rx_binary) on_binary(s, (const unsigned char *)s->rx.data, s->rx.len);
      else on_text(s, s->rx.data, s->rx.len);
      if (s->rx.cap > 65536) morsim__buf_free(&s->rx);
      else morsim__buf_clear(&s->rx);
      return s->closing ? -1 : 0;
    }
    case LWS_CALLBACK_SERVER_WRITEABLE:
      if (!s || !s->v) return 0;
      if (s->closing) return -1;
      if (write_one(s) < 0) return -1;
      if (has_output(s)) lws_callback_on_writable(wsi);
      return 0;
    /* Plain HTTP (no upgrade): the browser page. */
    case LWS_CALLBACK_HTTP:
      if (!s || !v || !v->net || v->net->shutting_down) return -1;
      return http_request(s, wsi, in);
    case LWS_CALLBACK_HTTP_WRITEABLE:
      if (!s || !s->http_file) break;
      return http_write(s, wsi);
    default:
      break;
  }
  return lws_callback_http_dummy(wsi, reason, user, in, len);
}

static const struct lws_protocols protocols[] = {
    {SUBPROTOCOL, callback, sizeof(session), 65536, 0, NULL, 0},
    {NULL, NULL, 0, 0, 0, NULL, 0},
};

/* ------------------------------------------------------- world hooks */

int morsim__view_wants(morsim__net *n, const morsim__object *o) {
  morsim__view *v = n->view;
  if (!v || !v->sessions) return 0;
  int c = v->stream_chan[o->index], k = v->scan_chan[o->index];
  return (c >= 0 && v->chans[c].nsubs) || (k >= 0 && v->chans[k].nsubs);
}

/* A line's payload for the rings: its timestamp (8 bytes), then the JSON. */
static void publish_stamped(morsim__view *v, int chan, const char *json, size_t len) {
  if (chan < 0 || v->chans[chan].nsubs == 0) return;
  morsim__buf *b = &v->scratch;
  morsim__buf_clear(b);
  uint64_t ns = sim_ns(v->net->w);
  morsim__buf_append(b, &ns, sizeof ns);
  morsim__buf_append(b, json, len);
  if (!b->oom) publish_chan(v, chan, b->data, b->len);
}

static void publish_scan(morsim__view *v, morsim__object *o, int chan, const char *line, size_t len) {
  cJSON *rec = cJSON_ParseWithLength(line, len);
  const cJSON *ranges = rec ? cJSON_GetObjectItemCaseSensitive(rec, "range_list") : NULL;
  if (!cJSON_IsArray(ranges)) {
    cJSON_Delete(rec);
    return;
  }
  const cJSON *rem = cJSON_GetObjectItemCaseSensitive(rec, "remission_list"), *e;
  double window = prop_value(o, "scan_window", 0) * M_PI / 180.0;
  double res = prop_value(o, "resolution", 1) * M_PI / 180.0;
  int count = cJSON_GetArraySize(ranges);
  morsim__buf body = {0};
  morsim__jw jw;
  morsim__jw_init(&jw, &body);
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "timestamp");
  jw_stamp(&jw, sim_ns(v->net->w));
  jw_kv(&jw, "frame_id", o->name);
  morsim__jw_key(&jw, "pose");
  morsim__xform id;
  morsim__xform_identity(&id);
  jw_pose(&jw, &id);
  morsim__jw_key(&jw, "start_angle");
  morsim__jw_double(&jw, -window / 2);
  morsim__jw_key(&jw, "end_angle");
  morsim__jw_double(&jw, -window / 2 + res * (count > 1 ? count - 1 : 0));
  morsim__jw_key(&jw, "ranges");
  morsim__jw_array_begin(&jw);
  cJSON_ArrayForEach(e, ranges) morsim__jw_double(&jw, cJSON_IsNumber(e) ? e->valuedouble : 0);
  morsim__jw_array_end(&jw);
  morsim__jw_key(&jw, "intensities");
  morsim__jw_array_begin(&jw);
  if (cJSON_IsArray(rem))
    cJSON_ArrayForEach(e, rem) morsim__jw_double(&jw, cJSON_IsNumber(e) ? e->valuedouble : 0);
  morsim__jw_array_end(&jw);
  morsim__jw_object_end(&jw);
  if (!body.oom) publish_stamped(v, chan, body.data, body.len);
  morsim__buf_free(&body);
  cJSON_Delete(rec);
}

void morsim__view_publish(morsim__net *n, morsim__object *o, const char *line, size_t len) {
  morsim__view *v = n->view;
  if (!v) return;
  if (len && line[len - 1] == '\n') len--;
  publish_stamped(v, v->stream_chan[o->index], line, len);
  int k = v->scan_chan[o->index];
  if (k >= 0 && v->chans[k].nsubs) publish_scan(v, o, k, line, len);
}

static void write_tf(morsim__view *v, morsim__jw *jw, uint64_t ns) {
  morsim_world *w = v->net->w;
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "transforms");
  morsim__jw_array_begin(jw);
  for (int i = 0; i < w->nobjects; i++) {
    morsim__object *o = w->objects[i];
    morsim__xform t, rt, rel;
    morsim__object_world_xform(o, &t);
    const char *parent = "world";
    if (o->robot) {
      morsim__object_world_xform(o->robot, &rt);
      morsim__xform_relative(&rt, &t, &rel);
      t = rel;
      parent = o->robot->name;
    }
    double q[4];
    morsim__quat_from_rot(t.R, q);
    morsim__jw_object_begin(jw);
    morsim__jw_key(jw, "timestamp");
    jw_stamp(jw, ns);
    jw_kv(jw, "parent_frame_id", parent);
    jw_kv(jw, "child_frame_id", o->name);
    morsim__jw_key(jw, "translation");
    jw_vec3(jw, t.p[0], t.p[1], t.p[2]);
    morsim__jw_key(jw, "rotation");
    morsim__jw_quat(jw, q);
    morsim__jw_object_end(jw);
  }
  morsim__jw_array_end(jw);
  morsim__jw_object_end(jw);
}

static void entity_begin(morsim__jw *jw, uint64_t ns, const char *frame, const char *id, int locked) {
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "timestamp");
  jw_stamp(jw, ns);
  jw_kv(jw, "frame_id", frame);
  jw_kv(jw, "id", id);
  morsim__jw_key(jw, "lifetime");
  jw_stamp(jw, 0);
  morsim__jw_key(jw, "frame_locked");
  morsim__jw_bool(jw, locked);
  morsim__jw_key(jw, "metadata");
  morsim__jw_array_begin(jw);
  morsim__jw_array_end(jw);
}

static void empty_arrays(morsim__jw *jw, const char *const *keys) {
  for (const char *const *k = keys; *k; k++) {
    morsim__jw_key(jw, *k);
    morsim__jw_array_begin(jw);
    morsim__jw_array_end(jw);
  }
}

/* One primitive of `shape` at `pose` (cubes, spheres, cylinders, triangles). */
static void write_shape(morsim__jw *jw, int shape, const double size[3], const morsim__xform *pose,
                        const morsim__mesh *mesh, const double rgba[4]) {
  static const char *const all[] = {"arrows", "cubes", "spheres", "cylinders", "lines",
                                    "triangles", "texts", "models", NULL};
  const char *mine = shape == MORSIM__SHAPE_SPHERE     ? "spheres"
                     : shape == MORSIM__SHAPE_CYLINDER ? "cylinders"
                     : shape == MORSIM__SHAPE_MESH     ? "triangles"
                                                       : "cubes";
  for (const char *const *k = all; *k; k++) {
    morsim__jw_key(jw, *k);
    morsim__jw_array_begin(jw);
    if (strcmp(*k, mine) == 0) {
      morsim__jw_object_begin(jw);
      morsim__jw_key(jw, "pose");
      jw_pose(jw, pose);
      if (shape == MORSIM__SHAPE_MESH) {
        morsim__jw_key(jw, "points");
        morsim__jw_array_begin(jw);
        int nt = mesh && mesh->n_triangles < MAX_MESH_TRIANGLES ? mesh->n_triangles
                                                                : (mesh ? MAX_MESH_TRIANGLES : 0);
        for (int t = 0; t < nt; t++)
          for (int c = 0; c < 3; c++) {
            const double *p = mesh->vertices + 3 * mesh->triangles[3 * t + c];
            jw_vec3(jw, p[0], p[1], p[2]);
          }
        morsim__jw_array_end(jw);
        morsim__jw_key(jw, "color");
        jw_color(jw, rgba[0], rgba[1], rgba[2], rgba[3]);
        empty_arrays(jw, (const char *const[]){"colors", "indices", NULL});
      } else {
        morsim__jw_key(jw, "size");
        if (shape == MORSIM__SHAPE_SPHERE)
          jw_vec3(jw, 2 * size[0], 2 * size[0], 2 * size[0]);
        else if (shape == MORSIM__SHAPE_CYLINDER)
          jw_vec3(jw, 2 * size[0], 2 * size[0], size[1]);
        else
          jw_vec3(jw, size[0], size[1], size[2]);
        if (shape == MORSIM__SHAPE_CYLINDER) {
          morsim__jw_key(jw, "bottom_scale");
          morsim__jw_double(jw, 1);
          morsim__jw_key(jw, "top_scale");
          morsim__jw_double(jw, 1);
        }
        morsim__jw_key(jw, "color");
        jw_color(jw, rgba[0], rgba[1], rgba[2], rgba[3]);
      }
      morsim__jw_object_end(jw);
    }
    morsim__jw_array_end(jw);
  }
}

static void write_scene(morsim__view *v, morsim__jw *jw, uint64_t ns) {
  static const double robot_rgba[4] = {0.2, 0.45, 0.9, 0.8}, static_rgba[4] = {0.6, 0.6, 0.6, 1},
                      dynamic_rgba[4] = {0.85, 0.6, 0.2, 1};
  morsim_world *w = v->net->w;
  morsim__jw_object_begin(jw);
  empty_arrays(jw, (const char *const[]){"deletions", NULL});
  morsim__jw_key(jw, "entities");
  morsim__jw_array_begin(jw);
  for (int i = 0; i < w->nobjects; i++) {
    morsim__object *o = w->objects[i];
    const morsim__robot_model *m = o->type->robot;
    if (o->robot || !m || m->no_body) continue;
    entity_begin(jw, ns, o->name, o->name, 1);
    morsim__xform at;
    morsim__xform_identity(&at);
    memcpy(at.p, m->body.box_offset, sizeof at.p);
    write_shape(jw, m->body.shape, m->body.size, &at, NULL, robot_rgba);
    morsim__jw_object_end(jw);
  }
  for (int i = 0; i < w->npassives; i++) {
    morsim__passive *p = w->passives[i];
    if (p->kind != MORSIM__PASSIVE_OBJECT || p->shape == MORSIM__SHAPE_NONE ||
        p->shape == MORSIM__SHAPE_PLANE || !p->visible || (p->mass <= 0 && !v->scene_full))
      continue;
    morsim__xform at;
    morsim__passive_get_xform(p, &at);
    entity_begin(jw, ns, "world", p->name, 0);
    write_shape(jw, p->shape, p->size, &at, &p->mesh, p->mass > 0 ? dynamic_rgba : static_rgba);
    morsim__jw_object_end(jw);
  }
  morsim__jw_array_end(jw);
  morsim__jw_object_end(jw);
}

static void publish_json(morsim__view *v, int chan, uint64_t ns,
                         void (*fn)(morsim__view *, morsim__jw *, uint64_t)) {
  morsim__buf b = {0};
  morsim__buf_append(&b, &ns, sizeof ns);
  morsim__jw jw;
  morsim__jw_init(&jw, &b);
  fn(v, &jw, ns);
  if (!b.oom) publish_chan(v, chan, b.data, b.len);
  morsim__buf_free(&b);
}

void morsim__view_after_tick(morsim__net *n) {
  morsim__view *v = n->view;
  if (!v || !v->sessions) return;
  morsim_world *w = n->w;
  uint64_t every = (uint64_t)llround(w->tick_rate / TF_HZ);
  uint64_t scene_every = (uint64_t)llround(w->tick_rate / SCENE_HZ);
  if (every < 1) every = 1;
  if (scene_every < 1) scene_every = 1;
  uint64_t ns = sim_ns(w);
  if (w->ticks % every == 0) {
    for (session *s = v->sessions; s; s = s->next) {
      s->time_pending = 1;
      s->time_ns = ns;
      lws_callback_on_writable(s->wsi);
    }
    if (v->chans[v->ch_tf].nsubs) publish_json(v, v->ch_tf, ns, write_tf);
  }
  if (v->chans[v->ch_scene].nsubs && (v->scene_due || w->ticks % scene_every == 0)) {
    /* Static objects never move: they go out when someone subscribes (the
     * viewer keeps entities until they are replaced); the periodic updates
     * carry the robots and the dynamic objects. */
    v->scene_full = v->scene_due;
    v->scene_due = 0;
    publish_json(v, v->ch_scene, ns, write_scene);
  }
}

static void write_clock(morsim__view *v, morsim__jw *jw, uint64_t ns) {
  (void)ns;
  morsim_world *w = v->net->w;
  int gating = morsim__sync_gating(v->net);
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "sim_time");
  morsim__jw_double(jw, morsim__world_now(w));
  morsim__jw_key(jw, "ticks");
  morsim__jw_int(jw, (long long)w->ticks);
  morsim__jw_key(jw, "tick_rate");
  morsim__jw_double(jw, w->tick_rate);
  morsim__jw_key(jw, "time_scale");
  morsim__jw_double(jw, w->time_scale);
  morsim__jw_key(jw, "real_time_factor");
  morsim__jw_double(jw, w->stats.real_time_factor);
  jw_kv(jw, "mode", w->time_strategy == MORSIM_TIME_REALTIME ? "Best Effort" : "Fixed Simulation Step");
  morsim__jw_key(jw, "gating");
  morsim__jw_bool(jw, gating);
  morsim__jw_key(jw, "waiting");
  morsim__jw_bool(jw, gating && !morsim__sync_ready(v->net));
  morsim__jw_object_end(jw);
}

/* On the wall clock, not the ticks: a gated world runs none. */
static void clock_due(lws_sorted_usec_list_t *sul) {
  morsim__view *v = lws_container_of(sul, morsim__view, clock_sul);
  if (!v->ctx) return;
  if (v->chans[v->ch_clock].nsubs) publish_json(v, v->ch_clock, sim_ns(v->net->w), write_clock);
  lws_sul_schedule(v->ctx, 0, &v->clock_sul, clock_due, CLOCK_US);
}

void morsim__view_log(morsim__net *n, int level, const char *msg) {
  morsim__view *v = n->view;
  if (!v || v->in_log || v->chans[v->ch_log].nsubs == 0) return;
  static const int levels[] = {4, 3, 2, 1}; /* error, warning, info, debug */
  v->in_log = 1;
  uint64_t ns = sim_ns(n->w);
  morsim__buf b = {0};
  morsim__buf_append(&b, &ns, sizeof ns);
  morsim__jw jw;
  morsim__jw_init(&jw, &b);
  morsim__jw_object_begin(&jw);
  morsim__jw_key(&jw, "timestamp");
  jw_stamp(&jw, ns);
  morsim__jw_key(&jw, "level");
  morsim__jw_int(&jw, levels[level < 0 ? 0 : level > 3 ? 3 : level]);
  jw_kv(&jw, "message", msg);
  jw_kv(&jw, "name", "morsim");
  jw_kv(&jw, "file", "");
  morsim__jw_key(&jw, "line");
  morsim__jw_int(&jw, 0);
  morsim__jw_object_end(&jw);
  if (!b.oom) publish_chan(v, v->ch_log, b.data, b.len);
  morsim__buf_free(&b);
  v->in_log = 0;
}

void morsim__view_reply(morsim__net *n, uint64_t conn, const char *line, size_t len) {
  morsim__view *v = n->view;
  if (!v) return;
  session *s = find_session(v, (uint32_t)(conn & 0xffffffffu));
  unsigned service = 0, call = 0;
  if (!s || sscanf(line, "v%u.%u ", &service, &call) != 2) return;
  send_answer(s, service, call, line, len);
}

/* ------------------------------------------------------ start / close */

int morsim__view_port(const morsim__net *n) { return n && n->view ? n->view->port : -1; }

/* 0 if `port` can be bound on `address` now (as libwebsockets binds it:
 * SO_REUSEADDR), else a libuv error. libwebsockets 4.1 survives a busy
 * port badly: its context comes up without its vhost, and destroying it
 * leaves close callbacks that touch freed memory. So it is asked only for
 * a port that was free a moment ago. */
static int port_free(const char *address, int port) {
  struct sockaddr_in addr;
  int err = uv_ip4_addr(address, port, &addr);
  if (err) return err;
  int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0), one = 1;
  if (fd < 0) return UV_EMFILE;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  err = bind(fd, (const struct sockaddr *)&addr, sizeof addr) == 0 ? 0 : UV_EADDRINUSE;
  close(fd);
  return err;
}

int morsim__view_start(morsim__net *n) {
  morsim_world *w = n->w;
  morsim__view *v = calloc(1, sizeof *v);
  if (!v) return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory for the live view");
  v->net = n;
  v->port = -1;
  n->view = v;
  uv_timeval64_t now = {0, 0};
  uv_gettimeofday(&now);
  snprintf(v->session_id, sizeof v->session_id, "%lld.%06d-%d", (long long)now.tv_sec,
           (int)now.tv_usec, (int)uv_os_getpid());
  if (build_channels(v) || build_services(v))
    return morsim__world_fail(w, MORSIM_ENOMEM, "out of memory for the live view");
  lws_set_log_level(getenv("MORSIM_LWS_DEBUG") ? LLL_ERR | LLL_WARN | LLL_NOTICE : 0, NULL);
  /* libwebsockets loads its libuv support as a plugin and unloads it when
   * the context is destroyed, while the loop may still hold the plugin's
   * close callbacks (a context that failed to bind, a host loop that runs
   * them later): loaded once more, never unloaded, it stays mapped. */
  static void *evlib;
  if (!evlib) evlib = dlopen("libwebsockets-evlib_uv.so", RTLD_NOW | RTLD_NODELETE);
  const char *iface = strcmp(w->bind_address, "localhost") == 0 ? "127.0.0.1" : w->bind_address;
  int err = port_free(iface, w->view_port_cfg);
  if (err)
    return morsim__world_fail(w, MORSIM_EPORT, "cannot bind the live view port %s:%d: %s",
                              w->bind_address, w->view_port_cfg, uv_strerror(err));
  struct lws_context_creation_info info;
  memset(&info, 0, sizeof info);
  void *loops[1] = {n->loop};
  info.port = w->view_port_cfg;
  info.iface = iface;
  info.protocols = protocols;
  info.options = LWS_SERVER_OPTION_LIBUV | LWS_SERVER_OPTION_VALIDATE_UTF8 |
                 LWS_SERVER_OPTION_DISABLE_IPV6;
  info.foreign_loops = loops;
  info.user = v;
  info.fd_limit_per_thread = (unsigned)(w->max_connections + 16 > 64 ? w->max_connections + 16 : 64);
  info.timeout_secs = 10;
  v->ctx = lws_create_context(&info);
  if (!v->ctx)
    return morsim__world_fail(w, MORSIM_EPORT, "cannot open the live view on %s:%d (port busy?)",
                              w->bind_address, w->view_port_cfg);
  /* A port in use leaves the context without its vhost (libwebsockets
   * logs "Failed to create default vhost" and carries on). */
  struct lws_vhost *vh = lws_get_vhost_by_name(v->ctx, "default");
  v->port = vh ? lws_get_vhost_listen_port(vh) : -1;
  if (v->port < 0) {
    lws_context_destroy(v->ctx);
    v->ctx = NULL;
    return morsim__world_fail(w, MORSIM_EPORT, "cannot bind the live view port %s:%d (port busy?)",
                              w->bind_address, w->view_port_cfg);
  }
  lws_sul_schedule(v->ctx, 0, &v->clock_sul, clock_due, CLOCK_US);
  morsim__log(w, MORSIM_LOG_INFO,
              "live view (Foxglove WebSocket) on ws://%s:%d: %d channels, %d services", w->bind_address,
              v->port, v->nchans, v->nservices);
  morsim__log(w, MORSIM_LOG_INFO, "live view page on http://%s:%d/", w->bind_address, v->port);
  return 0;
}

void morsim__view_close(morsim__net *n) {
  morsim__view *v = n->view;
  if (!v || !v->ctx) return;
  struct lws_context *cx = v->ctx;
  lws_sul_cancel(&v->clock_sul);
  v->ctx = NULL;
  v->closing_ctx = cx;
  lws_context_destroy(cx);
  /* Sessions not closed through CLOSED (none expected): freed here. */
  while (v->sessions) {
    session *s = v->sessions;
    v->sessions = s->next;
    if (s->counted) n->nconns--;
    session_free(s);
    s->v = NULL;
  }
}

void morsim__view_free(morsim__net *n) {
  morsim__view *v = n->view;
  if (!v) return;
  morsim__view_close(n);
  if (v->closing_ctx) lws_context_destroy(v->closing_ctx);
  v->closing_ctx = NULL;
  for (int i = 0; i < v->nchans; i++) {
    free(v->chans[i].topic);
    free(v->chans[i].schema);
  }
  free(v->chans);
  free(v->stream_chan);
  free(v->scan_chan);
  free(v->services);
  morsim__buf_free(&v->scratch);
  free(v);
  n->view = NULL;
}

#endif
