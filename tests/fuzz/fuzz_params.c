/*
 * fuzz_params: the service parameter decoder and binder against the real
 * signatures of every service morsim has (`simulation`, `time`, the generic
 * component services and each registered type's own).
 *
 * Input: byte 0 picks the service, the rest is the parameter text after
 * `<id> <component> <service> `. Checked: a decoded list binds or fails
 * with exactly one of MORSE's message prefixes (pymorse maps "wrong # of
 * parameters" to TypeError); bound arguments have the declared types
 * (finite numbers, integral ints, 3 finite numbers, strings present);
 * defaults fill the omitted tail; every error text survives the JSON
 * encoding that carries it to the client.
 */
#include <cjson/cJSON.h>
#include <math.h>

#include "components/component.h"
#include "fuzz_common.h"
#include "proto/jsonw.h"
#include "proto/params.h"
#include "services/services.h"

#define MAX_SERVICES 256

static const morsim__service *g_services[MAX_SERVICES];
static int g_nservices;

static void add_all(const morsim__service *s, int n) {
  for (int i = 0; i < n && g_nservices < MAX_SERVICES; i++) g_services[g_nservices++] = &s[i];
}

static void collect(void) {
  if (g_nservices) return;
  add_all(morsim__svc_simulation.services, morsim__svc_simulation.nservices);
  add_all(morsim__svc_time.services, morsim__svc_time.nservices);
  add_all(morsim__svc_component.services, morsim__svc_component.nservices);
  for (int i = 0; i < morsim__type_count(); i++) {
    const morsim__type *t = morsim__type_at(i);
    add_all(t->services, t->nservices);
  }
  FUZZ_CHECK(g_nservices > 0 && g_nservices < MAX_SERVICES, "%d services", g_nservices);
}

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  collect();
  return 0;
}

static int starts_with(const morsim__buf *b, const char *prefix) {
  size_t n = strlen(prefix);
  return b->len >= n && memcmp(b->data, prefix, n) == 0;
}

/* The text goes to the client as a JSON string (ensure_ascii). */
static void check_encodable(const morsim__buf *err) {
  morsim__buf out = MORSIM__BUF_INIT;
  morsim__jw jw;
  morsim__jw_init(&jw, &out);
  morsim__jw_stringn(&jw, err->data ? err->data : "", err->len);
  FUZZ_CHECK(!out.oom && !jw.error && out.len >= 2, "the error text does not encode");
  for (size_t i = 0; i < out.len; i++)
    FUZZ_CHECK((unsigned char)out.data[i] >= 0x20 && (unsigned char)out.data[i] < 0x80,
               "byte %02x in an encoded error", (unsigned char)out.data[i]);
  /* One string as json.loads reads it (\u0000 and lone surrogates
   * included, which a text can carry since issue 16). */
  FUZZ_CHECK(fuzz_json_string_ok(out.data, out.len), "the encoded error is not a JSON string: %s",
             out.data);
  morsim__buf_free(&out);
}

static void check_arg(const morsim__service *svc, int i, const morsim__arg *a) {
  const morsim__param *p = &svc->params[i];
  FUZZ_CHECK(a->json, "%s argument %d bound to nothing", svc->name, i);
  switch (p->type) {
    case MORSIM__P_NUMBER:
      /* Python's bool is an int: true and false are numbers as MORSE took them. */
      FUZZ_CHECK(isfinite(a->num) && (cJSON_IsNumber(a->json) || cJSON_IsBool(a->json)),
                 "%s %s not a finite number", svc->name, p->name);
      break;
    case MORSIM__P_INT:
      FUZZ_CHECK(isfinite(a->num) && a->num == floor(a->num), "%s %s not an integer", svc->name, p->name);
      break;
    case MORSIM__P_STRING:
      FUZZ_CHECK(a->str && cJSON_IsString(a->json) && a->str == a->json->valuestring,
                 "%s %s not a string", svc->name, p->name);
      break;
    case MORSIM__P_BOOL:
      FUZZ_CHECK(a->num == 0 || a->num == 1, "%s %s bool is %g", svc->name, p->name, a->num);
      break;
    case MORSIM__P_VEC3:
      for (int k = 0; k < 3; k++)
        FUZZ_CHECK(isfinite(a->vec[k]), "%s %s[%d] not finite", svc->name, p->name, k);
      FUZZ_CHECK(cJSON_IsArray(a->json) && cJSON_GetArraySize(a->json) == 3, "%s %s not 3 long",
                 svc->name, p->name);
      break;
    case MORSIM__P_ANY:
      break;
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  collect();
  if (size < 1) return 0;
  const morsim__service *svc = g_services[data[0] % g_nservices];
  const char *text = (const char *)data + 1;
  size_t len = size - 1;

  morsim__params p;
  morsim__buf err = MORSIM__BUF_INIT;
  morsim__params_status st = morsim__params_parse(&p, text, len, &err);
  if (st != MORSIM__PARAMS_OK) {
    FUZZ_CHECK(st == MORSIM__PARAMS_SYNTAX, "parse returned %d", st);
    FUZZ_CHECK(p.root == NULL, "a failed parse kept a tree");
    FUZZ_CHECK(starts_with(&err, "Invalid request syntax: error while parsing the parameters: <"),
               "syntax error text: %s", err.data ? err.data : "(none)");
    check_encodable(&err);
    morsim__params_free(&p);
    morsim__buf_free(&err);
    return 0;
  }
  FUZZ_CHECK(err.len == 0, "a successful parse wrote an error: %s", err.data);
  FUZZ_CHECK(p.root == NULL || cJSON_IsArray(p.root), "parameters that are not a list were accepted");
  int given = p.root ? cJSON_GetArraySize(p.root) : 0;

  morsim__arg args[MORSIM__MAX_PARAMS];
  FUZZ_CHECK(svc->nparams <= MORSIM__MAX_PARAMS, "%s has %d parameters", svc->name, svc->nparams);
  st = morsim__params_bind(&p, svc->name, svc->params, svc->nparams, args, &err);
  int required = 0;
  while (required < svc->nparams && svc->params[required].def == NULL) required++;
  switch (st) {
    case MORSIM__PARAMS_OK:
      FUZZ_CHECK(err.len == 0, "bind succeeded with an error: %s", err.data);
      FUZZ_CHECK(given >= required && given <= svc->nparams, "%s bound %d arguments (needs %d..%d)",
                 svc->name, given, required, svc->nparams);
      for (int i = 0; i < svc->nparams; i++) {
        FUZZ_CHECK(args[i].given == (i < given), "%s argument %d given=%d", svc->name, i, args[i].given);
        check_arg(svc, i, &args[i]);
      }
      break;
    case MORSIM__PARAMS_EXPECTED:
      FUZZ_CHECK(given == 0 && required > 0, "EXPECTED with %d given", given);
      FUZZ_CHECK(starts_with(&err, "Socket service manager: parameters expected for service "),
                 "%s", err.data);
      break;
    case MORSIM__PARAMS_COUNT:
      FUZZ_CHECK(given < required || given > svc->nparams, "COUNT with %d given", given);
      FUZZ_CHECK(starts_with(&err, "Socket service manager: wrong # of parameters for service "),
                 "%s", err.data);
      break;
    case MORSIM__PARAMS_TYPE:
      FUZZ_CHECK(given >= required && given <= svc->nparams, "TYPE with %d given", given);
      FUZZ_CHECK(starts_with(&err, "Socket service manager: wrong parameter type for service "),
                 "%s", err.data);
      FUZZ_CHECK(!strstr(err.data, "internal error"), "%s", err.data);
      break;
    default:
      FUZZ_CHECK(0, "bind returned %d", st);
  }
  if (st != MORSIM__PARAMS_OK) check_encodable(&err);
  morsim__params_free(&p);
  morsim__buf_free(&err);
  return 0;
}
