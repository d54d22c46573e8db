/* bench_laser: what one scan of a Sick (181 rays over 180 degrees, 30 m)
 * costs against MORSE's indoors-1/boxes, in process.
 *
 * The world: indoors-1/boxes (three boxes, two wall planes, the ground), an
 * ATRV at (-4.5, 0) turned towards the boxes with a Sick 0.9 m up on it,
 * stepped 2 s so the boxes settle. Timed, in thread CPU time, each call by
 * itself (the clock read twice is subtracted):
 *   1. the Sick's tick function alone (lib/components/laser_scanner.c: the
 *      181 rays rotated into the world, cast through the scene queries,
 *      hits brought back into the sensor frame), `scans` times with
 *      nothing moving in between: the scan itself;
 *   2. the same tick right after a world step, `scans` / 10 times: the scan
 *      plus bringing the query back-end's copy of the scene up to date
 *      (Embree: the bodies that moved), what a scan in a running world pays;
 *   3. for reference, the query layer's own 2-D scan of the same rays
 *      (morsim__query_scan) on the world's back-end and on ODE's, and the
 *      Sick's tick in the `empty` environment (the ground alone: what the
 *      rays cost whatever they meet).
 * Each figure is the median with the 10th and 90th percentiles.
 *
 * Usage: bench_laser [scans (20000)] */
#define _DEFAULT_SOURCE /* clock_gettime and M_PI under -std=c11 */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "components/component.h"
#include "morsim/morsim.h"
#include "physics/query.h"
#include "world/world.h"

static double cpu_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double quantile(double *v, int n, double q) {
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  int i = (int)floor(q * (n - 1) + 0.5);
  return v[i < 0 ? 0 : i >= n ? n - 1 : i];
}

static void quiet(void *ud, int level, const char *msg) {
  (void)ud;
  (void)level;
  (void)msg;
}

static double timer_ns;

static void measure_timer(void) {
  double v[1001];
  for (int i = 0; i < 1001; i++) {
    double t0 = cpu_ns();
    v[i] = cpu_ns() - t0;
  }
  timer_ns = quantile(v, 1001, 0.5);
}

static void report(const char *what, double *v, int n) {
  printf("| %s | %d | %.0f | %.0f | %.0f |\n", what, n, quantile(v, n, 0.5), quantile(v, n, 0.1),
         quantile(v, n, 0.9));
}

/* The scene above in environment `env`, started and settled; NULL on
 * failure. */
static morsim_world *sick_world(const char *env) {
  morsim_world *w = NULL;
  if (morsim_world_new(&w) != 0) return NULL;
  morsim_world_set_log_callback(w, quiet, NULL);
  morsim_world_set_service_port(w, 0);
  morsim_pose at = {.x = -4.5, .z = 0.1, .yaw = M_PI}, up = {.z = 0.9};
  int rc = morsim_world_set_environment(w, env);
  if (rc == 0) rc = morsim_robot_add(w, "ATRV", "robot");
  if (rc == 0) rc = morsim_object_set_pose(w, "robot", &at);
  if (rc == 0) rc = morsim_component_add(w, "Sick", "robot.sick");
  if (rc == 0) rc = morsim_object_set_pose(w, "robot.sick", &up);
  if (rc == 0) rc = morsim_world_start(w);
  if (rc == 0) rc = morsim_world_step(w, 120);
  if (rc != 0) {
    fprintf(stderr, "bench_laser: cannot set up the scene in %s: %s\n", env,
            morsim_world_errmsg(w));
    morsim_world_free(w);
    return NULL;
  }
  return w;
}

int main(int argc, char **argv) {
  int scans = argc > 1 ? atoi(argv[1]) : 20000;
  if (scans < 10) scans = 10;
  morsim_world *w = sick_world("indoors-1/boxes");
  if (!w) return 1;
  morsim__object *o = morsim__world_find(w, "robot.sick");
  double *v = malloc(sizeof *v * (size_t)scans);
  morsim__ray_hit *hits = malloc(sizeof *hits * 181);
  morsim__query *ode = morsim__query_new(w->physics, MORSIM__QUERY_ODE);
  if (!o || !v || !hits || !ode) {
    fprintf(stderr, "bench_laser: out of memory\n");
    return 1;
  }
  measure_timer();
  morsim__ctx ctx = morsim__world_ctx(w);
  o->type->tick(o, &ctx); /* warm */

  /* what it sees, so that the figures are of a real scan */
  char line[1 << 16];
  int n = morsim_component_get_data(w, "robot.sick", line, sizeof line);
  int nhit = 0;
  for (char *p = strstr(line, "\"range_list\": [") + 15; n > 0 && p && *p != ']';) {
    double r = strtod(p, &p);
    nhit += r < 30.0;
    p += strspn(p, ", ");
  }
  printf("# bench_laser: a Sick (181 rays, 30 m) in indoors-1/boxes, back-end %s\n\n",
         morsim__query_backend_name(morsim__query_backend_of(w->query)));
  printf("%d of 181 rays hit (RedBox ahead, GreenBox, the walls Plane and Plane.001)\n\n", nhit);
  printf("(reading the clock costs %.0f ns, subtracted)\n\n", timer_ns);
  printf("| what | calls | median ns | p10 ns | p90 ns |\n|---|---:|---:|---:|---:|\n");

  for (int i = 0; i < scans; i++) {
    double t0 = cpu_ns();
    o->type->tick(o, &ctx);
    v[i] = cpu_ns() - t0 - timer_ns;
  }
  report("Sick scan (tick function), scene unchanged", v, scans);

  int after = scans / 10;
  for (int i = 0; i < after; i++) {
    morsim_world_step(w, 1);
    ctx = morsim__world_ctx(w);
    double t0 = cpu_ns();
    o->type->tick(o, &ctx);
    v[i] = cpu_ns() - t0 - timer_ns;
  }
  report("Sick scan right after a world step", v, after);

  morsim__xform frame;
  morsim__object_world_xform(o, &frame);
  void *ignore[1] = {morsim__object_entity(o->robot)};
  morsim__query_filter filter = {ignore, 1};
  morsim__query *qs[2] = {w->query, ode};
  for (int b = 0; b < 2; b++) {
    int m = b == 0 ? scans : scans / 10;
    for (int i = 0; i < m; i++) {
      double t0 = cpu_ns();
      morsim__query_scan(qs[b], &frame, -M_PI / 2, M_PI / 180, 181, NULL, 1, 30.0, &filter, hits);
      v[i] = cpu_ns() - t0 - timer_ns;
    }
    char what[96];
    snprintf(what, sizeof what, "morsim__query_scan, same 181 rays, %s",
             morsim__query_backend_name(morsim__query_backend_of(qs[b])));
    report(what, v, m);
  }
  morsim__query_free(ode);

  morsim_world *e = sick_world("empty");
  morsim__object *eo = e ? morsim__world_find(e, "robot.sick") : NULL;
  if (eo) {
    morsim__ctx ectx = morsim__world_ctx(e);
    eo->type->tick(eo, &ectx);
    for (int i = 0; i < scans; i++) {
      double t0 = cpu_ns();
      eo->type->tick(eo, &ectx);
      v[i] = cpu_ns() - t0 - timer_ns;
    }
    report("Sick scan (tick function), `empty` (every ray a miss)", v, scans);
  }
  morsim_world_free(e);
  free(hits);
  free(v);
  morsim_world_free(w);
  return 0;
}
