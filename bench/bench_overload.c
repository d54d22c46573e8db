/* bench_overload: a world that cannot keep its pace (issue 9).
 *
 *   cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release
 *   ninja -C build-bench bench_overload
 *   ./build-bench/bench/bench_overload [tick rate Hz (4000)] [requests per case (200)]
 *
 * The scene is the integration tests' robots_scene: N ATRVs on a 1.5 m grid,
 * each with a MotionVW and a Pose (no streams, no services). A tick's budget
 * is 1 / tick rate (time scale 1). The program first sizes three worlds by
 * measuring one tick's cost with morsim_world_step (in process, no I/O,
 * after the robots have settled) and scaling the robot count until the
 * cost is within 15 % of the target: 0.5x the budget (the baseline, which
 * keeps up), 2x and 10x. A high tick rate keeps the 10x world to a few
 * thousand robots; each world's own tick cost is measured again, on its
 * thread, before it runs, and printed.
 *
 * Each world then runs on a thread of its own (bench_util.h's bu_world),
 * paced to real time, first in Best Effort (the default) and then in Fixed
 * Simulation Step, and the main thread sends `requests` sequential
 * `time now` requests 10 ms apart on the service port, after 1 s of
 * settling. Printed per world:
 *  * the real-time factor achieved: simulated seconds (from the first and
 *    last answers) per wall second, next to the ideal min(1, budget / tick
 *    cost), and the `real_time_factor` that `time statistics` reports;
 *  * `time now` latency, median and worst, and the median's ratio to the
 *    baseline world's.
 * A world that starves its sockets makes the first read time out (10 s)
 * and the program stop with a message.
 */
#include "bench_util.h"

#include <math.h>

#define SPACING 1.5

typedef struct {
  int port;
  int nrobots;
  double rate;
  int strategy;
  int service_port;  /* bound, filled on the world thread */
  double tick_cost;  /* seconds per tick, measured on the world thread */
} ovl_cfg;

static int add_robots(morsim_world *w, int n) {
  int side = 1;
  while (side * side < n) side++;
  char name[64];
  int rc = 0;
  for (int i = 0; i < n && rc == 0; i++) {
    morsim_pose pose = {.x = (i % side) * SPACING, .y = (i / side) * SPACING, .z = 0.1};
    snprintf(name, sizeof name, "r%d", i);
    if ((rc = morsim_robot_add(w, "ATRV", name)) < 0 || (rc = morsim_object_set_pose(w, name, &pose)) < 0)
      break;
    snprintf(name, sizeof name, "r%d.motion", i);
    if ((rc = morsim_component_add(w, "MotionVW", name)) < 0) break;
    snprintf(name, sizeof name, "r%d.pose", i);
    rc = morsim_component_add(w, "Pose", name);
  }
  return rc < 0 ? rc : 0;
}

static int setup(morsim_world *w, void *ud) {
  ovl_cfg *c = ud;
  int rc;
  if ((rc = morsim_world_set_service_port(w, c->port)) < 0 ||
      (rc = morsim_world_set_tick_rate(w, c->rate)) < 0 ||
      (rc = morsim_world_set_time_strategy(w, c->strategy)) < 0 ||
      (rc = morsim_world_set_relative_time(w, 1)) < 0)
    return rc;
  return add_robots(w, c->nrobots);
}

/* Seconds per tick, the median of 5 batches of morsim_world_step of about
 * 40 ms each, after a quarter of a simulated second for the robots to come
 * to rest (a resting robot sleeps after 30 quiet steps; one past the
 * ground's edge falls, and costs more). */
static double step_cost(morsim_world *w, double rate) {
  int warm = (int)(0.25 * rate);
  double t0 = bu_now();
  int rc = morsim_world_step(w, warm < 30 ? 30 : warm);
  double per = (bu_now() - t0) / (warm < 30 ? 30 : warm);
  int n = (int)(0.04 / per);
  if (n < 5) n = 5;
  double batch[5];
  for (int i = 0; rc == 0 && i < 5; i++) {
    t0 = bu_now();
    rc = morsim_world_step(w, n);
    batch[i] = (bu_now() - t0) / n;
  }
  if (rc != 0) bu_die("morsim_world_step: %s", morsim_world_errmsg(w));
  return bu_median(batch, 5);
}

static int started(morsim_world *w, void *ud) {
  ovl_cfg *c = ud;
  c->service_port = morsim_world_service_port(w);
  if (c->service_port < 0) return c->service_port;
  c->tick_cost = step_cost(w, c->rate);
  return 0;
}

/* One world of n robots built, stepped and freed on this thread. */
static double calibrate(int port, double rate, int n) {
  ovl_cfg c = {.port = port, .nrobots = n, .rate = rate, .strategy = MORSIM_TIME_REALTIME};
  morsim_world *w = NULL;
  int rc = morsim_world_new(&w);
  if (rc == 0) rc = morsim_world_set_log_level(w, MORSIM_LOG_WARNING);
  if (rc == 0) rc = setup(w, &c);
  if (rc == 0) rc = morsim_world_start(w);
  if (rc != 0) bu_die("calibration world: %s", morsim_world_errmsg(w));
  double cost = step_cost(w, rate);
  morsim_world_free(w);
  return cost;
}

/* "<id> SUCCESS <number>": the number, or dies. */
static double answer_number(const char *line, size_t len, const char *id) {
  size_t idlen = strlen(id);
  if (len < idlen + 9 || memcmp(line, id, idlen) != 0 || memcmp(line + idlen, " SUCCESS ", 9) != 0)
    bu_die("unexpected answer to %s: %.*s", id, (int)len, line);
  char num[64];
  size_t nl = len - idlen - 9;
  if (nl >= sizeof num) nl = sizeof num - 1;
  memcpy(num, line + idlen + 9, nl);
  num[nl] = '\0';
  return strtod(num, NULL);
}

typedef struct {
  int nrobots;
  double cost, multiple;
  double rtf, ideal, server_rtf;
  double lat_median, lat_worst;
} ovl_result;

#define MAX_REQ 256

static ovl_result run_case(int port, double rate, int strategy, int nrobots, int nreq) {
  ovl_cfg cfg = {.port = port, .nrobots = nrobots, .rate = rate, .strategy = strategy};
  bu_world bw;
  bu_world_start(&bw, setup, started, &cfg);
  int fd = bu_connect(cfg.service_port);
  bu_reader *r = malloc(sizeof *r);
  if (!r) bu_die("out of memory");
  bu_reader_init(r, fd);
  usleep(1000000); /* let the driver settle into its overload state */
  double lat[MAX_REQ], sim_first = 0, sim_last = 0, wall_first = 0, wall_last = 0;
  char req[64], id[32];
  const char *line;
  size_t len;
  for (int i = 0; i < nreq; i++) {
    snprintf(id, sizeof id, "%d", i);
    int n = snprintf(req, sizeof req, "%s time now\n", id);
    double t0 = bu_now();
    bu_write_all(fd, req, (size_t)n);
    bu_read_line(r, &line, &len);
    double t1 = bu_now();
    double sim = answer_number(line, len, id);
    lat[i] = t1 - t0;
    if (i == 0) sim_first = sim, wall_first = (t0 + t1) / 2;
    sim_last = sim, wall_last = (t0 + t1) / 2;
    usleep(10000);
  }
  bu_write_all(fd, "st time statistics\n", 19);
  bu_read_line(r, &line, &len);
  double server_rtf = -1;
  const char *key = memmem(line, len, "\"real_time_factor\": ", 20);
  if (key) server_rtf = strtod(key + 20, NULL);
  close(fd);
  free(r);
  bu_world_stop(&bw);
  double budget = 1.0 / rate;
  ovl_result res = {.nrobots = nrobots, .cost = cfg.tick_cost, .multiple = cfg.tick_cost / budget,
                    .rtf = (sim_last - sim_first) / (wall_last - wall_first),
                    .ideal = cfg.tick_cost > budget ? budget / cfg.tick_cost : 1.0,
                    .server_rtf = server_rtf, .lat_median = bu_median(lat, (size_t)nreq),
                    .lat_worst = bu_max(lat, (size_t)nreq)};
  return res;
}

int main(int argc, char **argv) {
  double rate = argc > 1 ? atof(argv[1]) : 4000;
  int nreq = argc > 2 ? atoi(argv[2]) : 200;
  if (rate < 10 || rate > 10000 || nreq < 2 || nreq > MAX_REQ)
    bu_die("usage: bench_overload [tick rate Hz, 10-10000 (4000)] [requests per case <= %d (200)]",
           MAX_REQ);
  bu_init();
  int port = bu_port_range(12);
  double budget = 1.0 / rate;
  printf("ports: %d-%d (service)\n", port, port + 11);
  printf("tick rate %.0f Hz: budget %.1f us per tick; %d `time now` per case, 10 ms apart\n", rate,
         budget * 1e6, nreq);
  fflush(stdout);

  /* Resting robots sleep and cost little, robots past the ground's edge
   * fall and cost more: size each world by measuring, not by a formula. */
  static const double multiples[] = {0.5, 2, 10};
  int robots[3];
  int n = 100;
  for (int k = 0; k < 3; k++) {
    double target = multiples[k] * budget, cost = 0;
    for (int tries = 0; tries < 8; tries++) {
      cost = calibrate(port, rate, n);
      if (getenv("BENCH_VERBOSE")) fprintf(stderr, "  try %d robots: %.0f us\n", n, cost * 1e6);
      if (cost > 0.85 * target && cost < 1.15 * target) break;
      /* The cost grows a little faster than the count: damp the step. */
      double next = n * pow(target / cost, 0.8);
      n = next < 1 ? 1 : next > 200000 ? 200000 : (int)(next + 0.5);
    }
    robots[k] = n;
    printf("sizing (morsim_world_step): %5d robots, %7.0f us per tick = %5.2fx the budget "
           "(target %.1fx)\n", n, cost * 1e6, cost / budget, multiples[k]);
    fflush(stdout);
  }
  printf("\n");

  static const int strategies[] = {MORSIM_TIME_REALTIME, MORSIM_TIME_FAST};
  static const char *const strategy_names[] = {"Best Effort", "Fixed Simulation Step (paced)"};
  for (int s = 0; s < 2; s++) {
    printf("%s, time scale 1\n", strategy_names[s]);
    printf("  %-6s %7s %10s %8s  %-22s %10s  %-26s\n", "target", "robots", "tick cost", "x budget",
           "sim s per wall s", "server rtf", "time now median / worst");
    double base_median = 0;
    for (int k = 0; k < 3; k++) {
      ovl_result res = run_case(port, rate, strategies[s], robots[k], nreq);
      if (k == 0) base_median = res.lat_median;
      char rtf[32] = "absent";
      if (res.server_rtf >= 0) snprintf(rtf, sizeof rtf, "%.3f", res.server_rtf);
      printf("  %4.1fx  %7d %8.0f us %7.2fx  %.3f (ideal %.3f, %3.0f %%) %10s  %7.0f / %7.0f us (%.1fx)\n",
             multiples[k], res.nrobots, res.cost * 1e6, res.multiple, res.rtf, res.ideal,
             100 * res.rtf / res.ideal, rtf, res.lat_median * 1e6, res.lat_worst * 1e6,
             res.lat_median / base_median);
      fflush(stdout);
    }
    printf("\n");
  }
  return 0;
}
