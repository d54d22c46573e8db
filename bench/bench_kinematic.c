/* bench_kinematic: the kinematic ground mode (issue 13; physics/kinematic.h)
 * at N robots, one core, 60 Hz ticks.
 *
 *   1. physics alone (morsim__physics_step on kinematic ATRVs, each driven
 *      every tick by morsim__body_drive at v 0.5 m/s, w 0.2 rad/s, as
 *      MotionVW drives it): microseconds per robot per tick on a 1.5 m grid
 *      (no contacts: every disc has room) and on a 1.2 m grid (every robot
 *      touching its neighbours: pushes on every tick), and the bytes of
 *      resident memory per kinematic body;
 *   2. scene queries: the first query after a tick of motion (making the
 *      query geoms the first time, then posing them and rebuilding the
 *      default back-end's copy of the bodies), per robot;
 *   3. the world (morsim_world_step, in process, no sockets): N ATRVs with
 *      a Pose and a MotionVW, kinematic, driven by set_speed; microseconds
 *      per robot per tick for everything a tick does, and resident memory
 *      per robot (statm before the robots are added and after start), with
 *      the sizes of the structs that hold it.
 *
 * Usage: bench_kinematic [--world-only] [N ...]   (default 10000 100000;
 * --world-only: part 3 alone, for a profile of the world's tick)
 * Prints one table per part; figures in bench/RESULTS.md.
 */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif
#include <malloc.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "components/component.h"
#include "physics/kinematic.h"
#include "physics/physics.h"
#include "physics/query.h"
#include "world/world.h"
#include "morsim/morsim.h"

#define DT (1.0 / 60.0)

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static double rss_bytes(void) {
  malloc_trim(0);
  long pages = 0, res = 0;
  FILE *f = fopen("/proc/self/statm", "r");
  if (!f) return 0;
  if (fscanf(f, "%ld %ld", &pages, &res) != 2) res = 0;
  fclose(f);
  return (double)res * (double)sysconf(_SC_PAGESIZE);
}

static const morsim__body_desc atrv = {.mass = 20.0, .size = {1.14, 0.67, 0.73},
                                       .box_offset = {0, 0, -0.10 + 0.73 / 2}, .friction = 0.5,
                                       .ground_robot = 1, .kinematic = 1};

static void physics_row(int n, double spacing, int ticks) {
  double m0 = rss_bytes();
  morsim__physics *p = morsim__physics_new(9.81, 1, n);
  morsim__body **b = malloc((size_t)n * sizeof *b);
  if (!p || !b) exit(1);
  int side = (int)ceil(sqrt((double)n));
  for (int i = 0; i < n; i++) {
    morsim__xform t;
    double pos[3] = {(i % side) * spacing, (i / side) * spacing, 0.1};
    morsim__xform_from_euler(&t, pos, 0, 0, 0.0);
    b[i] = morsim__physics_add_body(p, &atrv, &t);
  }
  double m1 = rss_bytes();
  double t0 = now();
  for (int k = 0; k < ticks; k++) {
    for (int i = 0; i < n; i++) {
      morsim__xform t;
      morsim__body_get_xform(b[i], &t);
      double v[3] = {0.5 * t.R[0], 0.5 * t.R[3], 0}, w[3] = {0, 0, 0.2};
      morsim__body_drive(b[i], v, w, 1);
    }
    morsim__physics_step(p, DT);
  }
  double t1 = now();
  /* Queries: the first one makes the geoms; then one after each tick. */
  morsim__query *q = morsim__query_new(p, MORSIM__QUERY_DEFAULT);
  double o[3] = {-5, -5, 0.3}, d[3] = {1, 1, 0};
  morsim__ray_hit h;
  double q0 = now();
  morsim__query_ray(q, o, d, 100, NULL, &h);
  double q1 = now();
  int qt = 5;
  double qs = 0;
  for (int k = 0; k < qt; k++) {
    for (int i = 0; i < n; i++) {
      double v[3] = {0.5, 0, 0}, w[3] = {0, 0, 0};
      morsim__body_drive(b[i], v, w, 1);
    }
    morsim__physics_step(p, DT);
    double a = now();
    morsim__query_ray(q, o, d, 100, NULL, &h);
    qs += now() - a;
  }
  double m2 = rss_bytes();
  /* A radius query (Proximity's, Collision's) of 5 m, nothing moving. */
  morsim__near near[64];
  double c[3] = {side * spacing * 0.5, side * spacing * 0.5, 0.3};
  int nq = 20;
  double r0 = now();
  for (int k = 0; k < nq; k++) morsim__query_radius(q, c, 5.0, NULL, near, 64);
  double r1 = now();
  printf("| %d | %.1f m grid%s | %.3f | %.0f | %.3f | %.3f | %.0f | %.0f |\n", n, spacing,
         spacing < 1.32 ? " (touching)" : "", (t1 - t0) / ticks / n * 1e6, (m1 - m0) / n,
         (q1 - q0) / n * 1e6, qs / qt / n * 1e6, (m2 - m1) / n, (r1 - r0) / nq * 1e6);
  morsim__query_free(q);
  morsim__physics_free(p);
  free(b);
}

static void world_row(int n, int ticks) {
  double m0 = rss_bytes();
  morsim_world *w = NULL;
  if (morsim_world_new(&w) < 0) exit(1);
  morsim_world_set_log_level(w, MORSIM_LOG_ERROR);
  morsim_world_set_service_port(w, 0);
  morsim_world_set_relative_time(w, 1);
  morsim_world_set_kinematic(w, 1);
  int side = (int)ceil(sqrt((double)n));
  char name[64];
  for (int i = 0; i < n; i++) {
    snprintf(name, sizeof name, "r%d", i);
    if (morsim_robot_add(w, "ATRV", name) < 0) exit(1);
    morsim_pose pose = {.x = (i % side) * 1.5, .y = (i / side) * 1.5, .z = 0.1};
    morsim_object_set_pose(w, name, &pose);
    snprintf(name, sizeof name, "r%d.pose", i);
    morsim_component_add(w, "Pose", name);
    snprintf(name, sizeof name, "r%d.motion", i);
    morsim_component_add(w, "MotionVW", name);
    morsim_component_add_service(w, name);
  }
  if (morsim_world_start(w) < 0) {
    fprintf(stderr, "start: %s\n", morsim_world_errmsg(w));
    exit(1);
  }
  double m1 = rss_bytes();
  char line[128], ans[256];
  for (int i = 0; i < n; i++) {
    int len = snprintf(line, sizeof line, "1 r%d.motion set_speed [0.5, 0.2]", i);
    morsim_world_request(w, line, (size_t)len, ans, sizeof ans);
  }
  morsim_world_step(w, 1);
  double t0 = now();
  morsim_world_step(w, ticks);
  double t1 = now();
  double per = (t1 - t0) / ticks / n * 1e6;
  printf("| %d | %.3f | %.2f | %.0f |\n", n, per, 1.0 / (per * 1e-6 * n * 60.0), (m1 - m0) / n);
  morsim_world_free(w);
}

int main(int argc, char **argv) {
  int ns[8] = {10000, 100000}, nn = 2, world_only = 0;
  int first = 1;
  if (argc > 1 && strcmp(argv[1], "--world-only") == 0) world_only = first = 2;
  if (argc > first) {
    nn = 0;
    for (int i = first; i < argc && nn < 8; i++) ns[nn++] = atoi(argv[i]);
  }
  printf("bench_kinematic: one core, 60 Hz ticks, thread CPU time\n\n");
  if (!world_only) printf("Physics alone (kinematic ATRVs, each driven every tick):\n\n");
  if (!world_only)
    printf("| N | layout | us / robot / tick | RSS B / body | first query us / robot | query after a tick us / robot | RSS B / robot for queries | one 5 m radius query us |\n"
           "|---:|---|---:|---:|---:|---:|---:|---:|\n");
  for (int i = 0; i < nn && !world_only; i++) {
    int ticks = ns[i] >= 100000 ? 60 : 300;
    physics_row(ns[i], 1.5, ticks);
    physics_row(ns[i], 1.2, ticks);
  }
  printf("\nThe world (Pose + MotionVW per robot, kinematic, morsim_world_step, no sockets):\n\n");
  printf("| N | us / robot / tick | sim s / CPU s | RSS B / robot |\n|---:|---:|---:|---:|\n");
  for (int i = 0; i < nn; i++) world_row(ns[i], ns[i] >= 100000 ? 60 : 300);
  printf("\nsizeof: morsim__object %zu, morsim__robot_state %zu, Pose state %zu, MotionVW state %zu,"
         " morsim__xform %zu, morsim__rng %zu, morsim__buf %zu\n",
         sizeof(morsim__object), sizeof(morsim__robot_state), morsim__type_find("Pose")->state_size,
         morsim__type_find("MotionVW")->state_size, sizeof(morsim__xform), sizeof(morsim__rng),
         sizeof(morsim__buf));
  return 0;
}
