/*
 * fuzz_scene: the scene file loader (morsim_world_load_scene), then start
 * and a few ticks of whatever it accepted.
 *
 * Input: the scene file's bytes. Checked: the loader either accepts or
 * fails with a negative code and a message; an accepted scene starts (the
 * service port on port 0), ticks, answers `simulation details` with one
 * well-formed line, and frees cleanly.
 *
 * Ports: only the service port is bound, and on port 0. The scene's stream
 * ports and sync port are switched off after loading (o->stream = 0,
 * time_sync = 0) and the fleets' streams are not bound: a fuzzer binding
 * whatever port a random scene names would take ports other programs on
 * the machine use.
 */
#include <cjson/cJSON.h>
#include <math.h>

#include "fuzz_common.h"
#include "proto/jsonin.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  morsim_world *w = NULL;
  FUZZ_CHECK(morsim_world_new(&w) == 0 && w, "no world");
  morsim_world_set_log_callback(w, fuzz_quiet_log, NULL);
  int rc = morsim_world_load_scene(w, (const char *)data, size);
  if (rc < 0) {
    FUZZ_CHECK(*morsim_world_errmsg(w), "a refused scene without a message (rc %d)", rc);
    FUZZ_CHECK(rc == MORSIM_EPARSE || rc == MORSIM_EINVAL || rc == MORSIM_ERANGE ||
                   rc == MORSIM_ENOENT || rc == MORSIM_EEXIST || rc == MORSIM_ETYPE ||
                   rc == MORSIM_ENAME || rc == MORSIM_ENOPROP,
               "unexpected error %d (%s): %s", rc, morsim_err_name(rc), morsim_world_errmsg(w));
    morsim_world_free(w);
    return 0;
  }
  FUZZ_CHECK(rc == 0, "load returned %d", rc);
  for (int i = 0; i < w->nobjects; i++) w->objects[i]->stream = 0;
  w->time_sync = 0;
  w->service_port_cfg = 0;
  /* Fleet streams (doc/fleet-streams.md) would bind ports too: the fleets
   * are hidden from net/ while the world starts (they stay loaded, tick
   * and are listed; fuzz_fleet.c does the same). */
  int nfleets = w->nfleets;
  w->nfleets = 0;
  rc = morsim_world_start(w);
  w->nfleets = nfleets;
  FUZZ_CHECK(rc == 0, "an accepted scene did not start: %s (%s)", morsim_world_errmsg(w),
             morsim_err_name(rc));
  FUZZ_CHECK(morsim_world_step(w, 3) == 0, "step: %s", morsim_world_errmsg(w));
  FUZZ_CHECK(morsim_world_tick_count(w) == 3, "ticks: %llu", (unsigned long long)morsim_world_tick_count(w));

  static char answer[1 << 20];
  static const char req[] = "1 simulation details";
  int n = morsim_world_request(w, req, sizeof req - 1, answer, sizeof answer);
  FUZZ_CHECK(n > 0 || n == MORSIM_ESHORT, "details: %d", n);
  if (n > 0) {
    FUZZ_CHECK(strncmp(answer, "1 SUCCESS ", 10) == 0 && answer[n - 1] == '\n', "details: %s", answer);
    FUZZ_CHECK(memchr(answer, '\n', (size_t)n - 1) == NULL, "a newline inside details");
    morsim__json_error jerr; /* as json.loads reads it (surrogate escapes, Infinity) */
    cJSON *v = morsim__json_parse(answer + 10, (size_t)n - 11, &jerr);
    FUZZ_CHECK(v && cJSON_IsObject(v), "details is not a JSON object: %s", answer);
    cJSON_Delete(v);
  }
  static const char fleets[] = "3 simulation list_fleets";
  n = morsim_world_request(w, fleets, sizeof fleets - 1, answer, sizeof answer);
  FUZZ_CHECK(n > 0 || n == MORSIM_ESHORT, "list_fleets: %d", n);
  if (n > 0) { /* {} without fleets: MORSE's answer of an empty result, "3 SUCCESS" */
    FUZZ_CHECK(strncmp(answer, "3 SUCCESS", 9) == 0 && answer[n - 1] == '\n', "list_fleets: %s", answer);
    if (n > 11) {
      morsim__json_error jerr;
      cJSON *v = morsim__json_parse(answer + 10, (size_t)n - 11, &jerr);
      FUZZ_CHECK(v && cJSON_IsObject(v) && cJSON_GetArraySize(v) == w->nfleets, "list_fleets: %s", answer);
      cJSON_Delete(v);
    }
  }
  static const char objs[] = "2 simulation get_scene_objects";
  n = morsim_world_request(w, objs, sizeof objs - 1, answer, sizeof answer);
  FUZZ_CHECK(n > 0 || n == MORSIM_ESHORT, "get_scene_objects: %d", n);
  morsim_world_free(w);
  return 0;
}
