/*
 * Service parameters: the JSON text after `<id> <component> <service>`,
 * decoded and checked against a service's declared signature *before* the
 * service runs (MORSE reported Python TypeErrors after the fact, reference
 * §1.3 and §8 item 7). The error texts keep MORSE's prefixes, above all
 * "wrong # of parameters", which pymorse turns into a Python TypeError, and
 * follow them with CPython-style explanations.
 */
#ifndef MORSIM_PROTO_PARAMS_H
#define MORSIM_PROTO_PARAMS_H

#include <stddef.h>

#include "core/buf.h"

struct cJSON;

typedef enum {
  MORSIM__P_NUMBER = 0, /* finite JSON number */
  MORSIM__P_INT,        /* integral JSON number */
  MORSIM__P_STRING,
  MORSIM__P_BOOL,
  MORSIM__P_VEC3,       /* list of 3 finite numbers */
  MORSIM__P_ANY         /* any JSON value */
} morsim__ptype;

typedef struct morsim__param {
  const char *name;
  morsim__ptype type;
  /* NULL: required. Otherwise the default as JSON text (e.g. "0.5"). */
  const char *def;
} morsim__param;

#define MORSIM__MAX_PARAMS 8

/* One bound argument. `json` points into the decoded tree (or a default). */
typedef struct morsim__arg {
  const struct cJSON *json;
  double num;        /* NUMBER, INT, BOOL (0/1) */
  const char *str;   /* STRING */
  double vec[3];     /* VEC3 */
  int given;         /* 0 when the default was used */
} morsim__arg;

typedef enum {
  MORSIM__PARAMS_OK = 0,
  MORSIM__PARAMS_SYNTAX,     /* not JSON, or not a list */
  MORSIM__PARAMS_EXPECTED,   /* none given, some required */
  MORSIM__PARAMS_COUNT,      /* wrong number */
  MORSIM__PARAMS_TYPE        /* wrong type */
} morsim__params_status;

/* Decoded parameters of one request; owns the cJSON tree. */
typedef struct morsim__params {
  struct cJSON *root;   /* NULL when no parameters were given */
  struct cJSON *defaults[MORSIM__MAX_PARAMS];
} morsim__params;

/* Parses `text` (may be empty). An empty text or `null` means no
 * parameters; otherwise it must be a JSON list. On error returns
 * MORSIM__PARAMS_SYNTAX and appends MORSE's message ("Invalid request
 * syntax: error while parsing the parameters: <P>. <reason>") to `err`. */
morsim__params_status morsim__params_parse(morsim__params *p, const char *text, size_t len,
                                           morsim__buf *err);

/* Binds the parsed list to `spec` (n entries) for service `service`.
 * Fills args[0..n-1] (defaults for omitted trailing ones). On error appends
 * the full FAILED text to `err`. */
morsim__params_status morsim__params_bind(morsim__params *p, const char *service,
                                          const morsim__param *spec, int n, morsim__arg *args,
                                          morsim__buf *err);

void morsim__params_free(morsim__params *p);

/* The JSON type name used in messages: "number", "str", "list", ... */
const char *morsim__json_type_name(const struct cJSON *v);

#endif
