/* Request dispatch, answers, and the life of async requests. */
#include <stdlib.h>
#include <string.h>

#include "components/modifier.h"
#include "proto/jsonw.h"
#include "proto/params.h"
#include "services/services.h"

static const char *const status_words[] = {"SUCCESS", "FAILED", "PREEMPTED"};

/* The id goes back verbatim, except bytes that would break the line. */
static void put_id(morsim__buf *out, const char *id, size_t len) {
  size_t bad;
  if (morsim__utf8_valid(id, len, &bad)) {
    morsim__buf_append(out, id, len);
    return;
  }
  for (size_t i = 0; i < len; i++) {
    unsigned char c = (unsigned char)id[i];
    morsim__buf_putc(out, c < 0x80 ? (char)c : '?');
  }
}

void morsim__answer(morsim__buf *out, const char *id, size_t id_len, int status, const char *json,
                    size_t json_len) {
  put_id(out, id, id_len);
  morsim__buf_putc(out, ' ');
  morsim__buf_puts(out, status_words[status]);
  if (json && json_len && morsim__json_text_truthy(json, json_len)) {
    morsim__buf_putc(out, ' ');
    morsim__buf_append(out, json, json_len);
  }
  morsim__buf_putc(out, '\n');
}

void morsim__answer_text(morsim__buf *out, const char *id, size_t id_len, int status,
                         const char *text, size_t text_len) {
  put_id(out, id, id_len);
  morsim__buf_putc(out, ' ');
  morsim__buf_puts(out, status_words[status]);
  morsim__buf_putc(out, ' ');
  morsim__jw jw;
  morsim__jw_init(&jw, out);
  morsim__jw_stringn(&jw, text, text_len);
  morsim__buf_putc(out, '\n');
}

/* ---------------------------------------------------------- pending */

static void unlink_pending(morsim_world *w, morsim__pending *p) {
  for (morsim__pending **pp = &w->pending; *pp; pp = &(*pp)->next) {
    if (*pp == p) {
      *pp = p->next;
      return;
    }
  }
}

static void free_pending(morsim__pending *p) {
  free(p->id);
  free(p);
}

/* Answers a finished request through the io hook and forgets it. */
static void finish(morsim_world *w, morsim__pending *p, int status, const char *json) {
  unlink_pending(w, p);
  if (p->obj && p->obj->running == p) p->obj->running = NULL;
  if (!p->orphan && p->conn && w->io.reply) {
    morsim__buf line = MORSIM__BUF_INIT;
    morsim__answer(&line, p->id, p->id_len, status, json, json ? strlen(json) : 0);
    if (!line.oom) w->io.reply(w->io.ctx, p->conn, line.data, line.len);
    morsim__buf_free(&line);
  }
  free_pending(p);
}

void morsim__object_complete(morsim_world *w, morsim__object *o, int status, const char *json) {
  if (o->running) finish(w, o->running, status, json);
}

static void preempt(morsim_world *w, morsim__pending *p) {
  if (p->obj) {
    morsim__ctx ctx = morsim__world_ctx(w);
    if (p->obj->type->interrupt) p->obj->type->interrupt(p->obj, &ctx);
  }
  finish(w, p, MORSIM__STATUS_PREEMPTED, NULL);
}

/* Cancel is keyed by (connection, id), not by id across every client as in
 * MORSE (reference §8 item 9), and it gets no reply of its own. */
static void cancel(morsim_world *w, uint64_t conn, const char *id, size_t id_len) {
  /* Every match, as MORSE walked every pending request with that id. A
   * preemption frees its record, so restart the walk after each one. */
  for (int found = 1; found;) {
    found = 0;
    for (morsim__pending *p = w->pending; p; p = p->next) {
      if (p->conn == conn && !p->orphan && p->id_len == id_len && memcmp(p->id, id, id_len) == 0) {
        preempt(w, p);
        found = 1;
        break;
      }
    }
  }
}

void morsim__services_conn_closed(morsim_world *w, uint64_t conn) {
  morsim__pending *p = w->pending;
  while (p) {
    morsim__pending *next = p->next;
    if (p->conn == conn) {
      if (p->obj) {
        p->orphan = 1; /* the component carries on; nobody hears the end */
      } else {
        unlink_pending(w, p);
        free_pending(p);
      }
    }
    p = next;
  }
}

int morsim__services_pending(const morsim_world *w, uint64_t conn) {
  int n = 0;
  for (const morsim__pending *p = w->pending; p; p = p->next) n += p->conn == conn && !p->orphan;
  return n;
}

void morsim__services_free(morsim_world *w) {
  while (w->pending) {
    morsim__pending *p = w->pending;
    w->pending = p->next;
    if (p->obj && p->obj->running == p) p->obj->running = NULL;
    free_pending(p);
  }
}

void morsim__services_after_tick(morsim_world *w) {
  /* MORSE's time_isafter: fires once the alarm is less than half a tick
   * away. Unlike MORSE, an alarm at exactly 0.0 fires too. */
  double now = morsim__world_now(w), half = 0.5 / w->tick_rate;
  morsim__pending *p = w->pending;
  while (p) {
    morsim__pending *next = p->next;
    if (!p->obj && p->alarm - now < half) finish(w, p, MORSIM__STATUS_SUCCESS, NULL);
    p = next;
  }
}

/* ---------------------------------------------------------- dispatch */

/* Tokens are byte runs that may hold NULs: compare lengths first. */
static const morsim__service *find_in(const morsim__service *s, int n, const char *name, size_t len) {
  for (int i = 0; i < n; i++)
    if (strlen(s[i].name) == len && memcmp(s[i].name, name, len) == 0) return &s[i];
  return NULL;
}

static int is_builtin(const morsim__builtin *b, const char *name, size_t len) {
  return strlen(b->name) == len && memcmp(b->name, name, len) == 0;
}

/* The component-only generic service get_local_data is for sensors. */
static const morsim__service *find_service(morsim_world *w, const morsim__request *r,
                                           morsim__object **obj) {
  *obj = NULL;
  if (is_builtin(&morsim__svc_simulation, r->component, r->component_len))
    return find_in(morsim__svc_simulation.services, morsim__svc_simulation.nservices, r->service,
                   r->service_len);
  if (is_builtin(&morsim__svc_time, r->component, r->component_len))
    return find_in(morsim__svc_time.services, morsim__svc_time.nservices, r->service,
                   r->service_len);
  if (is_builtin(&morsim__svc_cluster, r->component, r->component_len))
    return find_in(morsim__svc_cluster.services, morsim__svc_cluster.nservices, r->service,
                   r->service_len);
  if (is_builtin(&morsim__svc_communication, r->component, r->component_len))
    return find_in(morsim__svc_communication.services, morsim__svc_communication.nservices,
                   r->service, r->service_len);
  morsim__object *o = morsim__world_findn(w, r->component, r->component_len);
  if (!o || !o->services) return NULL;
  *obj = o;
  const morsim__service *s = find_in(o->type->services, o->type->nservices, r->service, r->service_len);
  if (s) return s;
  /* services a modifier added (OdometryNoise's reset_noise) */
  s = morsim__object_modifier_service(o, r->service, r->service_len);
  if (s) return s;
  s = find_in(morsim__svc_component.services, morsim__svc_component.nservices, r->service,
              r->service_len);
  if (s && strcmp(s->name, "get_local_data") == 0 && o->type->kind != MORSIM_KIND_SENSOR) return NULL;
  return s;
}

int morsim__services_list(const morsim__object *o, const char **names, int max) {
  int n = 0;
  for (int i = 0; i < o->type->nservices && n < max; i++) names[n++] = o->type->services[i].name;
  for (int i = 0; morsim__object_modifier_service_at(o, i) && n < max; i++) {
    const char *m = morsim__object_modifier_service_at(o, i)->name;
    if (!find_in(o->type->services, o->type->nservices, m, strlen(m))) names[n++] = m;
  }
  for (int i = 0; i < morsim__svc_component.nservices && n < max; i++) {
    const char *g = morsim__svc_component.services[i].name;
    if (strcmp(g, "get_local_data") == 0 && o->type->kind != MORSIM_KIND_SENSOR) continue;
    if (find_in(o->type->services, o->type->nservices, g, strlen(g))) continue;
    names[n++] = g;
  }
  /* sorted, so that `details` is the same on every run */
  for (int i = 1; i < n; i++)
    for (int j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; j--) {
      const char *t = names[j];
      names[j] = names[j - 1];
      names[j - 1] = t;
    }
  return n;
}

static void fail(morsim__buf *out, const morsim__request *r, const char *text, size_t len) {
  morsim__answer_text(out, r->id, r->id_len, MORSIM__STATUS_FAILED, text, len);
}

/* A second async request on a busy component, by MORSE's rules (§1.5). */
static int resolve_conflict(morsim_world *w, morsim__pending *running, const morsim__request *r,
                            morsim__buf *out) {
  morsim__buf msg = MORSIM__BUF_INIT;
  switch (running->service->policy) {
    case MORSIM__POLICY_INTERRUPTIBLE:
      preempt(w, running);
      return 0;
    case MORSIM__POLICY_NONINTERRUPTIBLE:
      morsim__buf_printf(&msg, "A non-interruptible service (%s) is already running",
                         running->service->name);
      break;
    case MORSIM__POLICY_NONE:
      morsim__buf_printf(&msg, "A service (%s) is already running. I do not know what to do.",
                         running->service->name);
      break;
  }
  fail(out, r, msg.data, msg.len);
  morsim__buf_free(&msg);
  return -1;
}

static morsim__pending *sleep_of(morsim_world *w, uint64_t conn) {
  for (morsim__pending *p = w->pending; p; p = p->next)
    if (!p->obj && p->conn == conn) return p;
  return NULL;
}

static void call(morsim_world *w, uint64_t conn, const morsim__request *r, morsim__buf *out) {
  morsim__buf err = MORSIM__BUF_INIT;
  morsim__params params;
  morsim__arg args[MORSIM__MAX_PARAMS];
  morsim__object *obj;
  const morsim__service *svc = NULL;

  /* MORSE's order: the parameters are parsed with the request, before the
   * service is looked up. */
  if (morsim__params_parse(&params, r->params, r->params_len, &err) != MORSIM__PARAMS_OK) {
    fail(out, r, err.data, err.len);
    goto done;
  }
  svc = find_service(w, r, &obj);
  if (!svc) {
    morsim__buf_puts(&err, "The request ");
    morsim__buf_append(&err, r->service, r->service_len);
    morsim__buf_puts(&err, " has not been registered in Socket service manager");
    fail(out, r, err.data, err.len);
    goto done;
  }
  /* Another node's component: its owner binds, runs and answers it. A
   * simulation or time service may concern the whole cluster, or one
   * robot of another node: the hook says (lib/cluster/forward.c). */
  if (w->forward && ((obj && morsim__object_remote(w, obj)) || !obj) && w->forward(w, conn, r, obj, out))
    goto done;
  if (morsim__params_bind(&params, svc->name, svc->params, svc->nparams, args, &err) !=
      MORSIM__PARAMS_OK) {
    fail(out, r, err.data, err.len);
    goto done;
  }

  morsim__pending *p = NULL;
  if (svc->async) {
    if (conn == 0) {
      morsim__buf_printf(&err, "%s is asynchronous and needs a socket connection", svc->name);
      fail(out, r, err.data, err.len);
      goto done;
    }
    morsim__pending *running = obj ? obj->running : sleep_of(w, conn);
    if (running && resolve_conflict(w, running, r, out) < 0) goto done;
    p = calloc(1, sizeof *p);
    if (p) p->id = malloc(r->id_len + 1);
    if (!p || !p->id) {
      if (p) free(p);
      fail(out, r, "out of memory", 13);
      goto done;
    }
    memcpy(p->id, r->id, r->id_len);
    p->id[r->id_len] = '\0';
    p->id_len = r->id_len;
    p->conn = conn;
    p->obj = obj;
    p->service = svc;
    p->next = w->pending;
    w->pending = p;
    if (obj) obj->running = p;
  }

  morsim__buf result = MORSIM__BUF_INIT;
  morsim__call c = {.world = w, .conn = conn, .pending = p, .error = &err};
  morsim__jw_init(&c.result, &result);
  morsim__call_status st = svc->fn(&c, obj, args);
  if (st == MORSIM__CALL_PENDING && p) {
    morsim__buf_free(&result);
    goto done;
  }
  if (p) {
    /* Finished at once: it no longer blocks the component. */
    unlink_pending(w, p);
    if (obj && obj->running == p) obj->running = NULL;
    free_pending(p);
  }
  if (st == MORSIM__CALL_FAILED) {
    fail(out, r, err.data ? err.data : "", err.len);
  } else if (result.oom) {
    fail(out, r, "out of memory while encoding the result", 39);
  } else if (c.result.error) {
    /* The writer stopped mid-text (nesting over MORSIM__JW_MAX_DEPTH, or a
     * service's misuse): a truncated SUCCESS would be worse than none. */
    static const char why[] = "the result could not be encoded as JSON (nested too deeply)";
    fail(out, r, why, sizeof why - 1);
  } else {
    morsim__answer(out, r->id, r->id_len, MORSIM__STATUS_SUCCESS, result.data, result.len);
  }
  morsim__buf_free(&result);
done:
  morsim__params_free(&params);
  morsim__buf_free(&err);
}

void morsim__dispatch(morsim_world *w, uint64_t conn, const morsim__request *r, morsim__buf *out) {
  switch (r->kind) {
    case MORSIM__REQ_CALL:
      call(w, conn, r, out);
      break;
    case MORSIM__REQ_CANCEL:
      /* A request forwarded to another node is cancelled there. */
      if (w->forward && w->forward(w, conn, r, NULL, out)) break;
      cancel(w, conn, r->id, r->id_len);
      break;
    case MORSIM__REQ_MALFORMED:
    case MORSIM__REQ_TOO_LONG:
      morsim__answer_text(out, r->id, r->id_len, MORSIM__STATUS_FAILED, r->error, strlen(r->error));
      break;
  }
}
