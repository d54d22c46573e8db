/* Helpers shared by the unit tests (static inline only, no state across
 * translation units). */
#ifndef MORSIM_TESTS_UNIT_SUPPORT_H
#define MORSIM_TESTS_UNIT_SUPPORT_H

#include <check.h>
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "morsim/morsim.h"

/* A (pointer, length) view equals a C string, with a readable failure. */
#define US_VIEW_EQ(ptr, len, expected)                                                        \
  do {                                                                                        \
    const char *us_p_ = (ptr);                                                                \
    size_t us_l_ = (len);                                                                     \
    const char *us_e_ = (expected);                                                           \
    ck_assert_msg(us_l_ == strlen(us_e_) && (us_l_ == 0 || memcmp(us_p_, us_e_, us_l_) == 0), \
                  "view '%.*s' (%zu bytes) != '%s'", (int)us_l_, us_p_ ? us_p_ : "", us_l_,   \
                  us_e_);                                                                     \
  } while (0)

/* A view equals `n` bytes (may contain NULs). */
#define US_VIEW_EQN(ptr, len, expected, n)                                        \
  do {                                                                            \
    ck_assert_uint_eq((len), (n));                                                \
    ck_assert_msg(memcmp((ptr), (expected), (n)) == 0, "view bytes differ");      \
  } while (0)

/* Swallows the library's log lines (counted, the last one kept). */
typedef struct us_log {
  int count;
  char last[1024];
} us_log;

static inline void us_log_fn(void *ud, int level, const char *msg) {
  (void)level;
  us_log *l = ud;
  if (!l) return;
  l->count++;
  snprintf(l->last, sizeof l->last, "%s", msg);
}

/* A world that does not print, with an ephemeral service port, optionally
 * with relative time. Not started. */
static inline morsim_world *us_world_new(int relative_time) {
  morsim_world *w = NULL;
  ck_assert_int_eq(morsim_world_new(&w), 0);
  ck_assert_ptr_nonnull(w);
  ck_assert_int_eq(morsim_world_set_log_callback(w, us_log_fn, NULL), 0);
  ck_assert_int_eq(morsim_world_set_service_port(w, 0), 0);
  ck_assert_int_eq(morsim_world_set_relative_time(w, relative_time), 0);
  return w;
}

/* Sends one request line in process; returns the answer (static storage,
 * overwritten by the next call). Fails the test on an API error. */
static inline const char *us_req(morsim_world *w, const char *line) {
  static char answer[1 << 16];
  int n = morsim_world_request(w, line, strlen(line), answer, sizeof answer);
  ck_assert_msg(n >= 0, "morsim_world_request(%s) = %d (%s)", line, n, morsim_world_errmsg(w));
  return answer;
}

/* Asserts the answer to `line` is exactly `expected` (with its '\n'). */
#define US_REQ_EQ(w, line, expected)                                                   \
  do {                                                                                 \
    const char *us_a_ = us_req((w), (line));                                           \
    ck_assert_msg(strcmp(us_a_, (expected)) == 0, "request %s\n  got      %s  expected %s", \
                  (line), us_a_, (expected));                                          \
  } while (0)

/* Parses the JSON payload of a `<id> SUCCESS <json>\n` answer; the caller
 * deletes it. Fails the test if the answer is not such a line. */
static inline cJSON *us_payload(const char *answer, const char *id) {
  char prefix[256];
  snprintf(prefix, sizeof prefix, "%s SUCCESS ", id);
  size_t pl = strlen(prefix);
  ck_assert_msg(strncmp(answer, prefix, pl) == 0, "answer '%s' is not '%s<json>'", answer, prefix);
  size_t len = strlen(answer);
  ck_assert_msg(len > pl && answer[len - 1] == '\n', "answer '%s' has no payload or newline",
                answer);
  cJSON *j = cJSON_ParseWithLength(answer + pl, len - pl - 1);
  ck_assert_msg(j != NULL, "payload of '%s' is not JSON", answer);
  return j;
}

/* The request's answer payload as JSON. */
static inline cJSON *us_req_json(morsim_world *w, const char *id, const char *line) {
  return us_payload(us_req(w, line), id);
}

/* Checks that `obj` is a JSON object whose keys are exactly the
 * comma-separated `keys` (in any order). */
static inline void us_keys_exactly(const cJSON *obj, const char *keys) {
  ck_assert_msg(cJSON_IsObject(obj), "not an object (expected keys %s)", keys);
  int expected = 0;
  char buf[1024];
  snprintf(buf, sizeof buf, "%s", keys);
  for (char *save = NULL, *k = strtok_r(buf, ",", &save); k; k = strtok_r(NULL, ",", &save)) {
    expected++;
    ck_assert_msg(cJSON_GetObjectItemCaseSensitive(obj, k) != NULL, "key '%s' missing", k);
  }
  ck_assert_msg(cJSON_GetArraySize(obj) == expected, "object has %d keys, expected %d (%s)",
                cJSON_GetArraySize(obj), expected, keys);
}

/* Checks that `arr` is a JSON array of exactly these strings, in order. */
static inline void us_strings_exactly(const cJSON *arr, const char *const *items, int n) {
  ck_assert_msg(cJSON_IsArray(arr), "not an array");
  ck_assert_int_eq(cJSON_GetArraySize(arr), n);
  int i = 0;
  for (const cJSON *e = arr->child; e; e = e->next, i++) {
    ck_assert_msg(cJSON_IsString(e), "item %d is not a string", i);
    ck_assert_str_eq(e->valuestring, items[i]);
  }
}

/* A number field of a JSON object. */
static inline double us_num(const cJSON *obj, const char *key) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
  ck_assert_msg(cJSON_IsNumber(v), "'%s' is not a number", key);
  return v->valuedouble;
}

#endif
