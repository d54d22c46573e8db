/* The shipped environments (lib/api/environments/, from MORSE's .blend
 * files by tools/blend2env.py): what a start costs in each (parsing the
 * embedded data, building the objects' physics and the query back-end's
 * copy), against `empty` as the baseline in the same run, and what a ray
 * costs against their geometry (a ring of 360 horizontal rays from 1 m
 * above the origin, each back-end). Medians; prints a Markdown table.
 *
 *   bench_environments [runs]   (default 21)
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "api/environments.h"
#include "morsim/morsim.h"
#include "physics/query.h"
#include "world/passive.h"
#include "world/world.h"

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp);
  return v[n / 2];
}

static void quiet(void *user, int level, const char *msg) {
  (void)user;
  (void)level;
  (void)msg;
}

static morsim_world *world_in(const char *env) {
  morsim_world *w = NULL;
  if (morsim_world_new(&w) != 0 || morsim_world_set_log_callback(w, quiet, NULL) != 0 ||
      morsim_world_set_service_port(w, 0) != 0 || morsim_world_set_environment(w, env) != 0) {
    fprintf(stderr, "%s: %s\n", env, w ? morsim_world_errmsg(w) : "out of memory");
    exit(1);
  }
  return w;
}

/* ns per ray of a 360-ray ring, median of `runs` rings; hits in *hits. */
static double ring_cost(morsim_world *w, morsim__query_backend b, int runs, int *hits) {
  morsim__query *q = morsim__query_new(w->physics, b);
  if (!q) return -1;
  double origin[3] = {0, 0, 1}, dirs[360 * 3];
  for (int k = 0; k < 360; k++) {
    double a = k * 3.14159265358979323846 / 180;
    dirs[3 * k] = cos(a);
    dirs[3 * k + 1] = sin(a);
    dirs[3 * k + 2] = 0;
  }
  morsim__ray_hit out[360];
  double *t = malloc(sizeof(double) * (size_t)runs);
  morsim__query_sync(q);
  for (int r = 0; r < runs; r++) {
    double t0 = now();
    *hits = morsim__query_rays(q, 360, origin, 1, dirs, 30, NULL, out);
    t[r] = (now() - t0) / 360 * 1e9;
  }
  double m = median(t, runs);
  free(t);
  morsim__query_free(q);
  return m;
}

int main(int argc, char **argv) {
  int runs = argc > 1 ? atoi(argv[1]) : 21;
  if (runs < 1) runs = 1;
  double *t = malloc(sizeof(double) * (size_t)runs);
  printf("## Environments (bench_environments, %d runs, medians)\n\n", runs);
  printf("| environment | data (bytes) | objects | triangles | start (ms) | vs empty (ms) | ray, %s (ns) | ray, ODE (ns) | ring hits |\n",
         morsim__query_have_embree() ? "Embree" : "default");
  printf("|---|---|---|---|---|---|---|---|---|\n");
  double base = 0;
  /* `empty` first: the baseline */
  int order[64], n = 0;
  for (int i = 0; i < morsim__env_fragment_count && n < 64; i++)
    if (strcmp(morsim__env_fragments[i].name, "empty") == 0) order[n++] = i;
  for (int i = 0; i < morsim__env_fragment_count && n < 64; i++)
    if (strcmp(morsim__env_fragments[i].name, "empty") != 0) order[n++] = i;
  for (int j = 0; j < n; j++) {
    const char *env = morsim__env_fragments[order[j]].name;
    for (int r = 0; r < runs; r++) {
      morsim_world *w = world_in(env);
      double t0 = now();
      if (morsim_world_start(w) != 0) {
        fprintf(stderr, "%s: %s\n", env, morsim_world_errmsg(w));
        return 1;
      }
      t[r] = (now() - t0) * 1e3;
      morsim_world_free(w);
    }
    double start = median(t, runs);
    if (j == 0) base = start;
    morsim_world *w = world_in(env);
    morsim_world_start(w);
    int tris = 0;
    for (int i = 0; i < w->npassives; i++) tris += w->passives[i]->mesh.n_triangles;
    int hits = 0, hits_ode = 0;
    double fast = ring_cost(w, MORSIM__QUERY_DEFAULT, runs * 10, &hits);
    double ode = ring_cost(w, MORSIM__QUERY_ODE, runs * 10, &hits_ode);
    printf("| %s | %zu | %d | %d | %.2f | %+.2f | %.0f | %.0f | %d%s |\n", env,
           strlen(morsim__env_fragments[order[j]].json), w->npassives, tris, start, start - base, fast,
           ode, hits, hits == hits_ode ? "" : " (ODE differs)");
    morsim_world_free(w);
  }
  free(t);
  return 0;
}
