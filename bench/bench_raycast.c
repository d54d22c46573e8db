/* bench_raycast: scene queries (lib/physics/query.h), ODE's rays against
 * Embree 3, on one scene of 100 static boxes (fixed seed) on the ground
 * plane, in a 40 x 40 m square:
 *   * a 2-D scan: 181 rays over 180 degrees, 30 m range (a SICK's);
 *   * a 3-D scan: 16 layers (-15 to +15 degrees) x 1,800 rays over 360
 *     degrees, 100 m range (a Velodyne's);
 *   * the same scan cast as single rays (rtcIntersect1 for Embree);
 *   * the cost of keeping the back-end's scene current when 100 robots
 *     move every tick (a physics step, then the sync alone).
 * Figures are medians of BENCH_REPS batches (default 15) of timed calls.
 *
 *   bench_raycast [reps]
 */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE /* M_PI, clock_gettime */
#endif
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "physics/physics.h"
#include "physics/query.h"

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static double urand(unsigned long *s) {
  *s = *s * 6364136223846793005UL + 1442695040888963407UL;
  return (double)(*s >> 11) / 9007199254740992.0;
}

static morsim__xform pose_at(double x, double y, double z, double yaw) {
  morsim__xform t;
  double p[3] = {x, y, z};
  morsim__xform_from_euler(&t, p, 0, 0, yaw);
  return t;
}

static char owners[100];

/* 100 boxes 0.2-2 m wide, up to 2 m tall, turned at random, none within
 * 2 m of the scanner at the centre. */
static void add_boxes(morsim__physics *p) {
  unsigned long seed = 20261215;
  int placed = 0;
  while (placed < 100) {
    double x = 40 * urand(&seed) - 20, y = 40 * urand(&seed) - 20;
    double sx = 0.2 + 1.8 * urand(&seed), sy = 0.2 + 1.8 * urand(&seed), sz = 0.5 + 1.5 * urand(&seed);
    double yaw = 6.283185307179586 * urand(&seed);
    if (x * x + y * y < 4) continue;
    morsim__static_desc d = {.shape = MORSIM__SHAPE_BOX, .size = {sx, sy, sz}, .friction = 0.5,
                             .owner = &owners[placed]};
    morsim__xform at = pose_at(x, y, sz / 2, yaw);
    if (!morsim__physics_add_static(p, &d, &at)) {
      fprintf(stderr, "bench_raycast: cannot add a box\n");
      exit(1);
    }
    placed++;
  }
}

typedef struct scan_spec {
  int n_yaw, n_pitch;
  double yaw_min, yaw_step, range;
  double pitches[16];
} scan_spec;

/* Median time of one call, from `reps` batches of `per_batch` calls. */
static double time_scan(morsim__query *q, const scan_spec *s, const morsim__xform *frame,
                        morsim__ray_hit *out, int reps, int per_batch, int single_rays,
                        int *hits) {
  double t[64];
  const double *pitches = s->n_pitch > 1 ? s->pitches : NULL;
  int n = s->n_yaw * s->n_pitch;
  double *dirs = NULL;
  if (single_rays) {
    dirs = malloc(3 * (size_t)n * sizeof *dirs);
    for (int l = 0; l < s->n_pitch; l++)
      for (int k = 0; k < s->n_yaw; k++) {
        double pitch = s->n_pitch > 1 ? s->pitches[l] : 0, yaw = s->yaw_min + k * s->yaw_step;
        double local[3] = {cos(pitch) * cos(yaw), cos(pitch) * sin(yaw), sin(pitch)};
        morsim__rotate(frame->R, local, dirs + 3 * ((size_t)l * s->n_yaw + k));
      }
  }
  for (int r = 0; r < reps; r++) {
    double t0 = now();
    for (int b = 0; b < per_batch; b++) {
      if (single_rays) {
        int h = 0;
        for (int i = 0; i < n; i++) h += morsim__query_ray(q, frame->p, dirs + 3 * i, s->range, NULL, &out[i]);
        *hits = h;
      } else {
        *hits = morsim__query_scan(q, frame, s->yaw_min, s->yaw_step, s->n_yaw, pitches, s->n_pitch,
                                   s->range, NULL, out);
      }
    }
    t[r] = (now() - t0) / per_batch;
  }
  free(dirs);
  return median(t, reps);
}

/* A tick with 100 robots driving in circles: the physics step, then the
 * query's sync (what a sensor's first query after the step pays). */
static void time_moving(morsim__query_backend backend, int reps, double *step_us, double *sync_us,
                        double *scan_us) {
  morsim__physics *p = morsim__physics_new(9.81, 1, 200);
  add_boxes(p);
  morsim__body *bodies[100];
  unsigned long seed = 7;
  for (int i = 0; i < 100; i++) {
    morsim__body_desc d = {.mass = 10, .size = {0.8, 0.6, 0.5}, .friction = 0.5, .ground_robot = 1};
    morsim__xform at = pose_at(40 * urand(&seed) - 20, 40 * urand(&seed) - 20, 0.25, 6.28 * urand(&seed));
    bodies[i] = morsim__physics_add_body(p, &d, &at);
  }
  morsim__query *q = morsim__query_new(p, backend);
  morsim__ray_hit out[181];
  morsim__xform frame = pose_at(0, 0, 0.4, 0);
  double ts[64], tq[64], tc[64];
  for (int r = 0; r < reps; r++) {
    double step = 0, sync = 0, scan = 0;
    const int ticks = 60;
    for (int k = 0; k < ticks; k++) {
      double v[3] = {1, 0, 0}, w[3] = {0, 0, 0.5};
      for (int i = 0; i < 100; i++) morsim__body_drive(bodies[i], v, w, 1);
      double t0 = now();
      morsim__physics_step(p, 1.0 / 60);
      double t1 = now();
      morsim__query_sync(q);
      double t2 = now();
      morsim__query_scan(q, &frame, -M_PI / 2, M_PI / 180, 181, NULL, 1, 30, NULL, out);
      double t3 = now();
      step += t1 - t0;
      sync += t2 - t1;
      scan += t3 - t2;
    }
    ts[r] = step / ticks * 1e6;
    tq[r] = sync / ticks * 1e6;
    tc[r] = scan / ticks * 1e6;
  }
  *step_us = median(ts, reps);
  *sync_us = median(tq, reps);
  *scan_us = median(tc, reps);
  morsim__query_free(q);
  morsim__physics_free(p);
}

int main(int argc, char **argv) {
  int reps = argc > 1 ? atoi(argv[1]) : 15;
  const char *env = getenv("BENCH_REPS");
  if (argc <= 1 && env) reps = atoi(env);
  if (reps < 1) reps = 1;
  if (reps > 64) reps = 64;

  morsim__physics *p = morsim__physics_new(9.81, 1, 200);
  add_boxes(p);
  scan_spec s2 = {.n_yaw = 181, .n_pitch = 1, .yaw_min = -M_PI / 2, .yaw_step = M_PI / 180, .range = 30};
  scan_spec s3 = {.n_yaw = 1800, .n_pitch = 16, .yaw_min = -M_PI, .yaw_step = 2 * M_PI / 1800, .range = 100};
  for (int l = 0; l < 16; l++) s3.pitches[l] = (-15.0 + 2.0 * l) * M_PI / 180;
  morsim__ray_hit *out = malloc(sizeof *out * 1800 * 16);
  morsim__xform frame = pose_at(0, 0, 0.4, 0), frame3 = pose_at(0, 0, 1.0, 0);

  morsim__query_backend which[2] = {MORSIM__QUERY_ODE, MORSIM__QUERY_EMBREE};
  int n_backends = morsim__query_have_embree() ? 2 : 1;
  printf("bench_raycast: 100 boxes on the ground plane, medians of %d batches\n\n", reps);
  printf("| back-end | 2-D scan, 181 rays | as single rays | 3-D scan, 16 x 1,800 rays | as single rays | rays/s (3-D scan) | hits 2-D / 3-D |\n");
  printf("|---|---|---|---|---|---|---|\n");
  for (int b = 0; b < n_backends; b++) {
    morsim__query *q = morsim__query_new(p, which[b]);
    morsim__query_sync(q);
    int h2 = 0, h2s = 0, h3 = 0, h3s = 0;
    double t2 = time_scan(q, &s2, &frame, out, reps, 200, 0, &h2);
    double t2s = time_scan(q, &s2, &frame, out, reps, 200, 1, &h2s);
    double t3 = time_scan(q, &s3, &frame3, out, reps, which[b] == MORSIM__QUERY_ODE ? 1 : 5, 0, &h3);
    double t3s = time_scan(q, &s3, &frame3, out, reps, 1, 1, &h3s);
    if (h3s != h3 || h2s != h2) printf("(single rays found %d and %d hits, the scans %d and %d)\n", h2s, h3s, h2, h3);
    printf("| %s | %.1f µs | %.1f µs | %.2f ms | %.2f ms | %.2f M | %d / %d |\n",
           morsim__query_backend_name(which[b]), t2 * 1e6, t2s * 1e6, t3 * 1e3, t3s * 1e3, 28800 / t3 / 1e6, h2, h3);
    morsim__query_free(q);
  }
  printf("\n100 robots driving (physics step at 60 Hz), then the sync and one 2-D scan, per tick:\n\n");
  printf("| back-end | physics step | sync | 2-D scan after it |\n|---|---|---|---|\n");
  for (int b = 0; b < n_backends; b++) {
    double step, sync, scan;
    time_moving(which[b], reps < 5 ? reps : 5, &step, &sync, &scan);
    printf("| %s | %.1f µs | %.1f µs | %.1f µs |\n", morsim__query_backend_name(which[b]), step, sync, scan);
  }
  free(out);
  morsim__physics_free(p);
  return 0;
}
