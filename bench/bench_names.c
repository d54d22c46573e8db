/* bench_names: what name lookups cost as a scene grows (issue 9 item 11).
 *
 * For scenes of N ATRVs r0 .. r<N-1>, each with a MotionVW r<i>.motion and
 * a Pose r<i>.pose (the scene of the integration tests' robots_scene), it
 * measures, in process and without sockets:
 *   - load: morsim_world_load_scene of the whole scene text;
 *   - set_speed first / last: one `r0.motion set_speed [1.0, 0.0]` and one
 *     `r<N-1>.motion set_speed ...` through morsim_world_request (the
 *     request path: tokenizer, name lookup, parameter checks, the
 *     service), per request;
 *   - get_scene_objects and details: one answer each.
 * Each figure is the median over the repetitions, in wall-clock time.
 * It uses the public API only, so the same source can be built against an
 * older library for a before/after comparison.
 *
 * Usage: bench_names [repetitions (default 5)] [N ...] (default 1000 3000 10000 20000) */
#define _POSIX_C_SOURCE 200809L /* clock_gettime under -std=c11 */

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "morsim/morsim.h"

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2.0;
}

static void quiet(void *ud, int level, const char *msg) {
  (void)ud;
  (void)level;
  (void)msg;
}

static void die(const char *what, morsim_world *w) {
  fprintf(stderr, "bench_names: %s failed: %s\n", what, w ? morsim_world_errmsg(w) : "");
  exit(1);
}

/* The scene text for n robots on a 1.5 m grid. The caller frees it. */
static char *scene_text(int n, size_t *len) {
  size_t cap = 256 + (size_t)n * 320, used = 0;
  char *s = malloc(cap);
  if (!s) die("malloc", NULL);
  int side = 1;
  while (side * side < n) side++;
  used += (size_t)snprintf(s + used, cap - used, "{\"morsim_scene\": 1, \"robots\": [");
  for (int i = 0; i < n; i++)
    used += (size_t)snprintf(s + used, cap - used,
                             "%s{\"name\": \"r%d\", \"type\": \"ATRV\", \"pose\": [%g, %g, 0.1, 0, 0, 0], "
                             "\"components\": [{\"name\": \"r%d.motion\", \"type\": \"MotionVW\", "
                             "\"services\": true}, {\"name\": \"r%d.pose\", \"type\": \"Pose\", "
                             "\"services\": true}]}",
                             i ? ", " : "", i, (i % side) * 1.5, (i / side) * 1.5, i, i);
  used += (size_t)snprintf(s + used, cap - used, "]}");
  *len = used;
  return s;
}

static morsim_world *new_world(void) {
  morsim_world *w = NULL;
  if (morsim_world_new(&w) < 0) die("morsim_world_new", NULL);
  morsim_world_set_log_callback(w, quiet, NULL);
  morsim_world_set_service_port(w, 0);
  morsim_world_set_relative_time(w, 1);
  return w;
}

/* Seconds per request of `line`, over `count` requests. */
static double per_request(morsim_world *w, const char *line, int count, char *answer, size_t cap) {
  double t0 = now_s();
  for (int i = 0; i < count; i++)
    if (morsim_world_request(w, line, strlen(line), answer, cap) < 0) die(line, w);
  return (now_s() - t0) / count;
}

int main(int argc, char **argv) {
  int reps = argc > 1 ? atoi(argv[1]) : 5;
  if (reps < 1) reps = 1;
  int sizes[16], nsizes = 0;
  for (int i = 2; i < argc && nsizes < 16; i++) sizes[nsizes++] = atoi(argv[i]);
  if (!nsizes) {
    static const int dflt[] = {1000, 3000, 10000, 20000};
    for (int i = 0; i < 4; i++) sizes[nsizes++] = dflt[i];
  }
  size_t cap = 64u << 20;
  char *answer = malloc(cap);
  double *load = malloc(sizeof(double) * (size_t)reps), *first = malloc(sizeof(double) * (size_t)reps),
         *last = malloc(sizeof(double) * (size_t)reps), *scene = malloc(sizeof(double) * (size_t)reps),
         *details = malloc(sizeof(double) * (size_t)reps);
  if (!answer || !load || !first || !last || !scene || !details) die("malloc", NULL);
  printf("%8s %12s %14s %14s %18s %12s\n", "robots", "load", "set_speed r0", "set_speed last",
         "get_scene_objects", "details");
  for (int k = 0; k < nsizes; k++) {
    int n = sizes[k];
    size_t len;
    char *text = scene_text(n, &len);
    char last_line[64];
    snprintf(last_line, sizeof last_line, "1 r%d.motion set_speed [1.0, 0.0]", n - 1);
    for (int r = 0; r < reps; r++) {
      morsim_world *w = new_world();
      double t0 = now_s();
      if (morsim_world_load_scene(w, text, len) < 0) die("load", w);
      load[r] = now_s() - t0;
      if (morsim_world_start(w) < 0) die("start", w);
      first[r] = per_request(w, "1 r0.motion set_speed [1.0, 0.0]", 2000, answer, cap);
      last[r] = per_request(w, last_line, 2000, answer, cap);
      scene[r] = per_request(w, "1 simulation get_scene_objects", 1, answer, cap);
      details[r] = per_request(w, "1 simulation details", 1, answer, cap);
      morsim_world_free(w);
    }
    printf("%8d %9.1f ms %11.2f us %11.2f us %15.1f ms %9.1f ms\n", n, median(load, reps) * 1e3,
           median(first, reps) * 1e6, median(last, reps) * 1e6, median(scene, reps) * 1e3,
           median(details, reps) * 1e3);
    fflush(stdout);
    free(text);
  }
  free(answer);
  free(load);
  free(first);
  free(last);
  free(scene);
  free(details);
  return 0;
}
