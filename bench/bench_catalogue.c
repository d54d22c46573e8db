/* bench_catalogue: what each component type costs per tick, and a scene of
 * 100 ATRVs each carrying Pose, Odometry, Sick and MotionVW.
 *
 * Part 1, per type (every type of the registry, so a new type is measured
 * without touching this file), in process, in `indoors-1/boxes`:
 *   - a sensor or actuator sits on a host robot (an ATRV at the origin
 *     facing the boxes, or the first robot type the component starts on:
 *     MotionVWDiff needs a wheeled one). After each world tick, untimed,
 *     the type's own tick function runs once more and its record is
 *     encoded (the JSON line a stream would carry), timed together, 16
 *     times in a row: the cost of one run of the component, whatever its
 *     frequency.
 *   - a robot is timed as one world tick with that robot alone in the
 *     scene (its physics, resting or driven by nothing).
 * The figure is the median over `ticks` runs (default 10,000) of thread CPU
 * time, in ns, with the 90th percentile beside it.
 *
 * Part 2, the scene: `robots` (default 100) ATRVs on a 10 x 10 grid in
 * `indoors-1/boxes`, each with Pose, Odometry, Sick and MotionVW, every
 * MotionVW driving a circle (v 0.5 m/s, w 0.2 rad/s). The world is stepped
 * in process for `seconds` simulated seconds (default 10) and every sensor
 * record that is due on a tick is encoded, as its stream would send it (the
 * socket writes are bench_fanout's subject). The figure is simulated
 * seconds per CPU second of this process (one core), median of 3 runs.
 *
 * Usage: bench_catalogue [ticks (10000)] [robots (100)] [seconds (10)] */
#define _DEFAULT_SOURCE /* clock_gettime and M_PI under -std=c11 */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "components/component.h"
#include "morsim/morsim.h"
#include "proto/jsonw.h"
#include "world/world.h"

static double clock_ns(clockid_t id) {
  struct timespec ts;
  clock_gettime(id, &ts);
  return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}
static double cpu_ns(void) { return clock_ns(CLOCK_THREAD_CPUTIME_ID); }
static double process_cpu_s(void) { return clock_ns(CLOCK_PROCESS_CPUTIME_ID) * 1e-9; }

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Sorts `v` and returns its q-quantile (0.5: the median). */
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

static morsim_world *new_world(void) {
  morsim_world *w = NULL;
  if (morsim_world_new(&w) != 0) return NULL;
  morsim_world_set_log_callback(w, quiet, NULL);
  morsim_world_set_service_port(w, 0);
  if (morsim_world_set_environment(w, "indoors-1/boxes") != 0) {
    fprintf(stderr, "indoors-1/boxes: %s\n", morsim_world_errmsg(w));
    morsim_world_free(w);
    return NULL;
  }
  return w;
}

/* Facing the boxes (they lie towards -x), clear of them. */
static const morsim_pose host_pose = {.yaw = M_PI};

/* A started world with robot `host` (a robot type) carrying `type` as
 * "robot.c" (or, when `type` is NULL, the robot alone); NULL when that
 * combination does not start. */
static morsim_world *component_world(const char *host, const char *type) {
  morsim_world *w = new_world();
  if (!w) return NULL;
  int rc = morsim_robot_add(w, host, "robot");
  if (rc == 0) rc = morsim_object_set_pose(w, "robot", &host_pose);
  if (rc == 0 && type) rc = morsim_component_add(w, type, "robot.c");
  if (rc == 0) rc = morsim_world_start(w);
  if (rc != 0) {
    morsim_world_free(w);
    return NULL;
  }
  return w;
}

static morsim__object *find_object(morsim_world *w, const char *name) {
  for (int i = 0; i < w->nobjects; i++)
    if (strcmp(w->objects[i]->name, name) == 0) return w->objects[i];
  return NULL;
}

/* A run is timed BATCH times in a row (the clock costs more than many a
 * component), less what reading the clock twice costs (timer_ns, the
 * median of an empty timed region). */
#define BATCH 16
static double timer_ns;

static void measure_timer(void) {
  double v[1001];
  for (int i = 0; i < 1001; i++) {
    double t0 = cpu_ns();
    v[i] = cpu_ns() - t0;
  }
  timer_ns = quantile(v, 1001, 0.5);
}

typedef struct {
  double median, p90;
  const char *host;
} cost;

/* One run of a component: its tick and its record's encoding. */
static int time_component(const char *type, int ticks, cost *out) {
  static const char *hosts[16];
  int nhosts = 0;
  hosts[nhosts++] = "ATRV";
  for (int i = 0; i < morsim_type_count() && nhosts < 16; i++)
    if (morsim_type_kind(i) == MORSIM_KIND_ROBOT && strcmp(morsim_type_name(i), "ATRV") != 0)
      hosts[nhosts++] = morsim_type_name(i);
  morsim_world *w = NULL;
  int h;
  for (h = 0; h < nhosts && !w; h++) w = component_world(hosts[h], type);
  if (!w) return -1;
  out->host = hosts[h - 1];
  morsim__object *o = find_object(w, "robot.c");
  double *v = malloc(sizeof *v * (size_t)ticks);
  morsim__buf line = MORSIM__BUF_INIT;
  morsim__jw jw;
  if (!o || !v) {
    free(v);
    morsim_world_free(w);
    return -1;
  }
  morsim_world_step(w, 60); /* settle: the robot comes to rest */
  for (int i = 0; i < ticks; i++) {
    morsim_world_step(w, 1);
    morsim__ctx ctx = morsim__world_ctx(w);
    double t0 = cpu_ns();
    for (int k = 0; k < BATCH; k++) {
      if (o->type->tick) o->type->tick(o, &ctx);
      morsim__buf_clear(&line);
      morsim__jw_init(&jw, &line);
      morsim__object_encode(o, &jw);
    }
    v[i] = (cpu_ns() - t0 - timer_ns) / BATCH;
  }
  out->median = quantile(v, ticks, 0.5);
  out->p90 = quantile(v, ticks, 0.9);
  morsim__buf_free(&line);
  free(v);
  morsim_world_free(w);
  return 0;
}

/* One world tick with the robot alone. */
static int time_robot(const char *type, int ticks, cost *out) {
  morsim_world *w = component_world(type, NULL);
  double *v = malloc(sizeof *v * (size_t)ticks);
  if (!w || !v) {
    free(v);
    morsim_world_free(w);
    return -1;
  }
  out->host = "-";
  morsim_world_step(w, 60);
  for (int i = 0; i < ticks; i++) {
    double t0 = cpu_ns();
    morsim_world_step(w, 1);
    v[i] = cpu_ns() - t0 - timer_ns;
  }
  out->median = quantile(v, ticks, 0.5);
  out->p90 = quantile(v, ticks, 0.9);
  free(v);
  morsim_world_free(w);
  return 0;
}

static const char *kind_name(int k) {
  return k == MORSIM_KIND_ROBOT ? "robot" : k == MORSIM_KIND_SENSOR ? "sensor" : "actuator";
}

static void per_type(int ticks) {
  measure_timer();
  printf("## Per type: one run (ns, thread CPU), %d runs, indoors-1/boxes\n\n", ticks);
  printf("(reading the clock costs %.0f ns, subtracted; components timed %d runs in a row)\n\n",
         timer_ns, BATCH);
  printf("| type | kind | host robot | median ns | p90 ns |\n|---|---|---|---:|---:|\n");
  for (int i = 0; i < morsim_type_count(); i++) {
    const char *name = morsim_type_name(i);
    int kind = morsim_type_kind(i);
    cost c = {0, 0, NULL};
    int rc = kind == MORSIM_KIND_ROBOT ? time_robot(name, ticks, &c)
                                       : time_component(name, ticks, &c);
    if (rc != 0)
      printf("| %s | %s | (does not start on any robot) | - | - |\n", name, kind_name(kind));
    else
      printf("| %s | %s | %s | %.0f | %.0f |\n", name, kind_name(kind), c.host, c.median, c.p90);
    fflush(stdout);
  }
}

/* ------------------------------------------------------------ the scene */

static morsim_world *fleet_world(int robots) {
  morsim_world *w = new_world();
  if (!w) return NULL;
  static const char *const parts[][2] = {
      {"Pose", "pose"}, {"Odometry", "odometry"}, {"Sick", "sick"}, {"MotionVW", "motion"}};
  int side = (int)ceil(sqrt((double)robots));
  for (int r = 0; r < robots; r++) {
    char name[64], child[96];
    snprintf(name, sizeof name, "robot%d", r);
    /* A grid 2 m apart, east of the boxes and clear of the walls. */
    morsim_pose at = {.x = 2.0 + 2.0 * (r % side), .y = -9.0 + 2.0 * (r / side)};
    if (morsim_robot_add(w, "ATRV", name) != 0 || morsim_object_set_pose(w, name, &at) != 0)
      goto fail;
    for (size_t k = 0; k < sizeof parts / sizeof parts[0]; k++) {
      snprintf(child, sizeof child, "%s.%s", name, parts[k][1]);
      if (morsim_component_add(w, parts[k][0], child) != 0) goto fail;
    }
    snprintf(child, sizeof child, "%s.motion", name);
    if (morsim_component_add_service(w, child) != 0) goto fail;
  }
  if (morsim_world_start(w) != 0) goto fail;
  for (int r = 0; r < robots; r++) {
    char line[128], answer[256];
    snprintf(line, sizeof line, "%d robot%d.motion set_speed [0.5, 0.2]", r, r);
    if (morsim_world_request(w, line, strlen(line), answer, sizeof answer) < 0 ||
        !strstr(answer, "SUCCESS"))
      goto fail;
  }
  return w;
fail:
  fprintf(stderr, "fleet scene: %s\n", morsim_world_errmsg(w));
  morsim_world_free(w);
  return NULL;
}

/* Simulated seconds per CPU second for one run; -1 on failure. */
static double fleet_run(int robots, double seconds, long *lines) {
  morsim_world *w = fleet_world(robots);
  if (!w) return -1;
  int hz = 60, ticks = (int)ceil(seconds * hz);
  morsim__buf line = MORSIM__BUF_INIT;
  morsim__jw jw;
  *lines = 0;
  double t0 = process_cpu_s();
  for (int t = 0; t < ticks; t++) {
    morsim_world_step(w, 1);
    /* Every sensor that ran this tick has this tick's timestamp. */
    double now = morsim__world_ctx(w).now;
    for (int i = 0; i < w->nobjects; i++) {
      morsim__object *o = w->objects[i];
      if (o->type->kind != MORSIM_KIND_SENSOR || o->timestamp != now) continue;
      morsim__buf_clear(&line);
      morsim__jw_init(&jw, &line);
      morsim__object_encode(o, &jw);
      (*lines)++;
    }
  }
  double cpu = process_cpu_s() - t0;
  morsim__buf_free(&line);
  morsim_world_free(w);
  return cpu > 0 ? (double)ticks / hz / cpu : -1;
}

static void scene(int robots, double seconds) {
  printf("\n## Scene: %d ATRVs with Pose, Odometry, Sick, MotionVW in indoors-1/boxes\n\n", robots);
  double r[3];
  long lines = 0;
  for (int i = 0; i < 3; i++) {
    r[i] = fleet_run(robots, seconds, &lines);
    if (r[i] < 0) {
      printf("the scene does not start (see above)\n");
      return;
    }
  }
  double med = quantile(r, 3, 0.5);
  printf("%.0f simulated seconds, %ld records encoded per run: %.2f simulated s per CPU s "
         "(median of 3; runs %.2f %.2f %.2f)\n",
         seconds, lines, med, r[0], r[1], r[2]);
}

int main(int argc, char **argv) {
  int ticks = argc > 1 ? atoi(argv[1]) : 10000;
  int robots = argc > 2 ? atoi(argv[2]) : 100;
  double seconds = argc > 3 ? atof(argv[3]) : 10.0;
  if (ticks < 1 || robots < 1 || !(seconds > 0)) {
    fprintf(stderr, "usage: bench_catalogue [ticks] [robots] [seconds]\n");
    return 2;
  }
  per_type(ticks);
  scene(robots, seconds);
  return 0;
}
