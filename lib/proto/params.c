#include "proto/params.h"

#include "proto/jsonin.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <string.h>

static const char PREFIX[] = "Socket service manager: ";

const char *morsim__json_type_name(const cJSON *v) {
  /* Python's names, since the messages imitate CPython's TypeError texts. */
  if (!v) return "nothing";
  if (cJSON_IsNumber(v) && morsim__json_float_text(v)) return "float"; /* 2.0, 1e3 */
  if (cJSON_IsNumber(v))
    return isfinite(v->valuedouble) && v->valuedouble == floor(v->valuedouble) &&
                   fabs(v->valuedouble) < 1e16
               ? "int"
               : "float";
  if (cJSON_IsString(v)) return "str";
  if (cJSON_IsBool(v)) return "bool";
  if (cJSON_IsNull(v)) return "NoneType";
  if (cJSON_IsArray(v)) return "list";
  if (cJSON_IsObject(v)) return "dict";
  return "unknown";
}

static void syntax_prefix(morsim__buf *err, const char *text, size_t len) {
  morsim__buf_puts(err, "Invalid request syntax: error while parsing the parameters: <");
  morsim__buf_append(err, text, len > 200 ? 200 : len);
  if (len > 200) morsim__buf_puts(err, "...");
  morsim__buf_puts(err, ">. ");
}

morsim__params_status morsim__params_parse(morsim__params *p, const char *text, size_t len,
                                           morsim__buf *err) {
  memset(p, 0, sizeof *p);
  if (len == 0) return MORSIM__PARAMS_OK;
  morsim__json_error jerr;
  cJSON *root = morsim__json_parse(text, len, &jerr);
  if (!root) {
    syntax_prefix(err, text, len);
    morsim__buf_printf(err, "%s: ", jerr.what);
    morsim__json_where(err, text, len, jerr.offset);
    return MORSIM__PARAMS_SYNTAX;
  }
  if (cJSON_IsNull(root)) {
    cJSON_Delete(root);
    return MORSIM__PARAMS_OK;
  }
  if (!cJSON_IsArray(root)) {
    /* MORSE unpacked dict keys or string characters as arguments, or
     * crashed on numbers (reference §8 item 8). */
    syntax_prefix(err, text, len);
    morsim__buf_printf(err, "Parameters must be a JSON list, not %s", morsim__json_type_name(root));
    cJSON_Delete(root);
    return MORSIM__PARAMS_SYNTAX;
  }
  p->root = root;
  return MORSIM__PARAMS_OK;
}

void morsim__params_free(morsim__params *p) {
  cJSON_Delete(p->root);
  for (int i = 0; i < MORSIM__MAX_PARAMS; i++) cJSON_Delete(p->defaults[i]);
  memset(p, 0, sizeof *p);
}

/* "'a'", "'a' and 'b'", "'a', 'b', and 'c'" as CPython lists missing names. */
static void name_list(morsim__buf *err, const morsim__param *spec, int from, int to) {
  int n = to - from;
  for (int i = from; i < to; i++) {
    if (i > from) morsim__buf_puts(err, n == 2 ? " and " : (i == to - 1 ? ", and " : ", "));
    morsim__buf_printf(err, "'%s'", spec[i].name);
  }
}

static const char *type_word(morsim__ptype t) {
  switch (t) {
    case MORSIM__P_NUMBER:
      return "a finite number";
    case MORSIM__P_INT:
      return "an integer";
    case MORSIM__P_STRING:
      return "a string";
    case MORSIM__P_BOOL:
      return "a boolean";
    case MORSIM__P_VEC3:
      return "a list of 3 finite numbers";
    case MORSIM__P_ANY:
      return "any value";
  }
  return "?";
}

/* A finite number, or a boolean as 0 or 1: Python's bool is an int, and
 * MORSE's services did arithmetic on whatever they were given. */
static int as_number(const cJSON *v, double *out) {
  if (cJSON_IsBool(v)) {
    *out = cJSON_IsTrue(v);
    return 1;
  }
  if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble)) return 0;
  *out = v->valuedouble;
  return 1;
}

static int check_type(const cJSON *v, morsim__ptype t, morsim__arg *a) {
  a->json = v;
  switch (t) {
    case MORSIM__P_NUMBER:
      return as_number(v, &a->num);
    case MORSIM__P_INT:
      if (!as_number(v, &a->num) || a->num != floor(a->num) || fabs(a->num) > 9007199254740992.0)
        return 0;
      return 1;
    case MORSIM__P_STRING:
      if (!cJSON_IsString(v)) return 0;
      a->str = v->valuestring;
      return 1;
    case MORSIM__P_BOOL:
      /* Python accepts ints as truth values too; so do we. */
      if (cJSON_IsBool(v)) {
        a->num = cJSON_IsTrue(v);
        return 1;
      }
      if (cJSON_IsNumber(v) && isfinite(v->valuedouble)) {
        a->num = v->valuedouble != 0;
        return 1;
      }
      return 0;
    case MORSIM__P_VEC3: {
      if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 3) return 0;
      int i = 0;
      for (const cJSON *e = v->child; e; e = e->next, i++)
        if (!as_number(e, &a->vec[i])) return 0;
      return 1;
    }
    case MORSIM__P_ANY:
      return 1;
  }
  return 0;
}

morsim__params_status morsim__params_bind(morsim__params *p, const char *service,
                                          const morsim__param *spec, int n, morsim__arg *args,
                                          morsim__buf *err) {
  int required = 0;
  while (required < n && spec[required].def == NULL) required++;
  int given = p->root ? cJSON_GetArraySize(p->root) : 0;

  if (given == 0 && required > 0) {
    morsim__buf_printf(err, "%sparameters expected for service %s! %s() missing %d required "
                       "positional argument%s: ",
                       PREFIX, service, service, required, required == 1 ? "" : "s");
    name_list(err, spec, 0, required);
    return MORSIM__PARAMS_EXPECTED;
  }
  if (given < required || given > n) {
    morsim__buf_printf(err, "%swrong # of parameters for service %s. ", PREFIX, service);
    if (given < required) {
      morsim__buf_printf(err, "%s() missing %d required positional argument%s: ", service,
                         required - given, required - given == 1 ? "" : "s");
      name_list(err, spec, given, required);
    } else if (required == n) {
      /* CPython counts `self`. */
      morsim__buf_printf(err, "%s() takes %d positional argument%s but %d were given", service,
                         n + 1, n + 1 == 1 ? "" : "s", given + 1);
    } else {
      morsim__buf_printf(err, "%s() takes from %d to %d positional arguments but %d were given",
                         service, required + 1, n + 1, given + 1);
    }
    return MORSIM__PARAMS_COUNT;
  }

  const cJSON *v = p->root ? p->root->child : NULL;
  for (int i = 0; i < n; i++) {
    morsim__arg *a = &args[i];
    memset(a, 0, sizeof *a);
    if (v) {
      a->given = 1;
      if (!check_type(v, spec[i].type, a)) {
        morsim__buf_printf(err,
                           "%swrong parameter type for service %s. %s() argument '%s' must be "
                           "%s, not %s",
                           PREFIX, service, service, spec[i].name, type_word(spec[i].type),
                           morsim__json_type_name(v));
        if (cJSON_IsNumber(v) && !isfinite(v->valuedouble))
          morsim__buf_puts(err, " (out of range)");
        return MORSIM__PARAMS_TYPE;
      }
      v = v->next;
    } else {
      cJSON *d = cJSON_Parse(spec[i].def);
      p->defaults[i] = d;
      if (!d || !check_type(d, spec[i].type, a)) {
        /* A broken default is a bug in a component table, not bad input. */
        morsim__buf_printf(err, "internal error: bad default for %s() argument '%s'", service,
                           spec[i].name);
        return MORSIM__PARAMS_TYPE;
      }
    }
  }
  return MORSIM__PARAMS_OK;
}
