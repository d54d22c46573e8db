/* bench_lockstep: stepping the world from a time-sync client (issue 3).
 *
 * The world runs in process on a thread of its own (bench_util.h's
 * bu_world: created, run and freed there; stopped with
 * morsim_world_stop_async). Scene: one ATRV `robot` with `robot.pose`
 * (Pose) streamed, time sync on at a port picked from a probed free block
 * in 20000-29999, relative time (so that `time now`, the lockstep clock and
 * the Pose timestamps all read ticks / 60). Real-time strategy; while a
 * sync client is connected only its triggers release ticks. The main
 * thread drives it with plain blocking sockets.
 *
 *  lockstep  the "@lockstep" extension (lib/net/sync.c): send "\n", read the
 *            ack "<tick> <time>", read one Pose line from the stream; every
 *            step checks that the Pose timestamp is the ack's time.
 *  MORSE     MORSE's own protocol: send one byte (one tick), read the Pose
 *            line as the signal that the tick ran (no ack).
 *
 * Baselines, measured in the same run with no world running:
 *  ping-pong   the plain TCP ping-pong of bench_service: send "\n", read a
 *              line of the ack's size from a thread with blocking sockets.
 *              The goal (lockstep >= 0.5 of it) is against this one.
 *  two-socket  the same thread answers "\n" with the ack on that socket
 *              and a Pose-sized line on a second socket, as the lockstep
 *              step does (same bytes, same two sockets, no simulator).
 *
 * Repetitions interleave lockstep, ping-pong, MORSE and two-socket, each
 * with a fresh world or connection; figures are medians of steps per
 * second, ratios morsim / baseline (medians of per-repetition ratios).
 *
 * Each series also runs pinned (serving thread and client on one CPU, then
 * on two), because on a VM the placement the scheduler picks moves the
 * unpinned figures more than the code does.
 *
 * Usage: bench_lockstep [reps (5)] [steps per series per rep (8000)]
 */
#include "bench_util.h"

#include <math.h>
#include <poll.h>

typedef struct {
  int base;
  int service_port, sync_port, pose_port;
} ls_cfg;

static int setup(morsim_world *w, void *ud) {
  ls_cfg *c = ud;
  int rc;
  if ((rc = morsim_world_set_service_port(w, c->base)) < 0 ||
      (rc = morsim_world_set_time_sync(w, 1, c->base + 11)) < 0 ||
      (rc = morsim_world_set_relative_time(w, 1)) < 0 ||
      (rc = morsim_robot_add(w, "ATRV", "robot")) < 0 ||
      (rc = morsim_component_add(w, "Pose", "robot.pose")) < 0 ||
      (rc = morsim_component_add_stream(w, "robot.pose", c->base + 12)) < 0)
    return rc;
  return 0;
}

static int started(morsim_world *w, void *ud) {
  ls_cfg *c = ud;
  c->service_port = morsim_world_service_port(w);
  c->sync_port = morsim_world_sync_port(w);
  c->pose_port = morsim_world_stream_port(w, "robot.pose");
  if (c->service_port < 0) return c->service_port;
  if (c->sync_port < 0) return c->sync_port;
  return c->pose_port < 0 ? c->pose_port : 0;
}

/* Is a byte readable on fd within ms milliseconds (or already buffered)? */
static int readable(int fd, const bu_reader *r, int ms) {
  if (r->end > r->start) return 1;
  struct pollfd p = {fd, POLLIN, 0};
  return poll(&p, 1, ms) > 0;
}

static double pose_timestamp(const char *line, size_t len) {
  char tmp[1024];
  if (len >= sizeof tmp) len = sizeof tmp - 1;
  memcpy(tmp, line, len);
  tmp[len] = '\0';
  const char *p = strstr(tmp, "\"timestamp\":");
  return p ? strtod(p + 12, NULL) : NAN;
}

/* Mean line sizes (with '\n') of the last run, for the baselines, and the
 * CPU the serving thread (world or baseline) used per step in the last run. */
static double mean_pose_len, mean_ack_len, last_cpu_per_step;

/* Placement of the serving thread (world or baseline server) and of this
 * client thread: 0 as the scheduler likes, 1 both on CPU 0, 2 server on
 * CPU 0 and client on CPU 1. On a VM a wake-up across CPUs costs several
 * times one on the same CPU, so unpinned figures swing with placement;
 * pinned ones compare like with like. */
static int g_place;

static void place(pthread_t server) {
  if (g_place == 0) return;
  bu_pin(server, 0);
  bu_pin(pthread_self(), g_place == 1 ? 0 : 1);
}

static void unplace(pthread_t server) {
  if (g_place == 0) return;
  bu_pin(server, -1);
  bu_pin(pthread_self(), -1);
}

/* One world, one sync client. lockstep != 0: the extension; else MORSE's
 * protocol. Returns steps per second over `steps` steps. */
static double run_world(int base, int lockstep, int steps) {
  ls_cfg cfg = {.base = base};
  bu_world bw;
  bu_world_start(&bw, setup, started, &cfg);
  place(bw.th);
  static bu_reader sr, pr;
  int sfd = bu_connect(cfg.sync_port);
  bu_reader_init(&sr, sfd);
  const char *line;
  size_t len;
  if (lockstep) {
    bu_write_all(sfd, "@lockstep\n", 10);
    bu_read_line(&sr, &line, &len);
    if (len < 10 || memcmp(line, "@lockstep ", 10) != 0)
      bu_die("handshake answered: %.*s", (int)len, line);
  }
  /* From here on ticks wait for us. The stream reader is attached once a
   * tick's Pose line reaches it (its accept may lag its connect). */
  int pfd = bu_connect(cfg.pose_port);
  bu_reader_init(&pr, pfd);
  int primed = 0;
  for (int i = 0; i < 200 && !primed; i++) {
    bu_write_all(sfd, lockstep ? "\n" : "x", 1);
    if (lockstep) bu_read_line(&sr, &line, &len);
    if (readable(pfd, &pr, lockstep ? 20 : 50)) primed = 1;
  }
  if (!primed) bu_die("no Pose line after 200 ticks");
  /* Drain: wait until no line is outstanding. */
  while (readable(pfd, &pr, 50)) bu_read_line(&pr, &line, &len);

  size_t pose_bytes = 0, ack_bytes = 0;
  double cpu0 = bu_thread_cpu(bw.th);
  double t0 = bu_now();
  for (int i = 0; i < steps; i++) {
    if (lockstep) {
      bu_write_all(sfd, "\n", 1);
      bu_read_line(&sr, &line, &len);
      const char *sp = memchr(line, ' ', len);
      if (!sp) bu_die("ack without a time: %.*s", (int)len, line);
      double ack_t = strtod(sp + 1, NULL);
      ack_bytes += len + 1;
      bu_read_line(&pr, &line, &len);
      double ts = pose_timestamp(line, len);
      if (!(fabs(ts - ack_t) < 1e-6))
        bu_die("step %d: Pose timestamp %.9g is not the ack's time %.9g", i, ts, ack_t);
    } else {
      bu_write_all(sfd, "x", 1);
      bu_read_line(&pr, &line, &len);
    }
    pose_bytes += len + 1;
  }
  double rate = steps / (bu_now() - t0);
  last_cpu_per_step = (bu_thread_cpu(bw.th) - cpu0) / steps;
  mean_pose_len = (double)pose_bytes / steps;
  mean_ack_len = (double)ack_bytes / steps;
  close(pfd);
  close(sfd);
  unplace(bw.th);
  bu_world_stop(&bw);
  return rate;
}

/* ------------------------------------------------------- baselines */

static double run_pingpong(int port, pthread_t server, int steps) {
  static bu_reader r;
  place(server);
  int fd = bu_connect(port);
  bu_reader_init(&r, fd);
  const char *line;
  size_t len;
  for (int i = 0; i < 100; i++) {
    bu_write_all(fd, "\n", 1);
    bu_read_line(&r, &line, &len);
  }
  double cpu0 = bu_thread_cpu(server);
  double t0 = bu_now();
  for (int i = 0; i < steps; i++) {
    bu_write_all(fd, "\n", 1);
    bu_read_line(&r, &line, &len);
  }
  double rate = steps / (bu_now() - t0);
  last_cpu_per_step = (bu_thread_cpu(server) - cpu0) / steps;
  close(fd);
  unplace(server);
  return rate;
}

/* The two-socket server: accepts a control and a data connection; for
 * every '\n' on the control socket it writes `ack` there and `pose` on the
 * data socket (data first, as morsim's tick publishes before it acks). */
typedef struct {
  int lfd;
  char ack[128], pose[1024];
  size_t ack_len, pose_len;
  pthread_t th;
} twosock;

static void *twosock_main(void *arg) {
  twosock *t = arg;
  char in[4096];
  for (;;) {
    int cfd = accept(t->lfd, NULL, NULL);
    if (cfd < 0) break;
    int dfd = accept(t->lfd, NULL, NULL);
    if (dfd < 0) {
      close(cfd);
      break;
    }
    int one = 1;
    setsockopt(cfd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    setsockopt(dfd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    for (;;) {
      ssize_t n = read(cfd, in, sizeof in);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      for (size_t k = bu_count_lines(in, (size_t)n); k; k--) {
        bu_write_all(dfd, t->pose, t->pose_len);
        bu_write_all(cfd, t->ack, t->ack_len);
      }
    }
    close(cfd);
    close(dfd);
  }
  return NULL;
}

static double run_twosock(int port, pthread_t server, int steps) {
  static bu_reader cr, dr;
  place(server);
  int cfd = bu_connect(port);
  int dfd = bu_connect(port); /* accepted second: the data socket */
  bu_reader_init(&cr, cfd);
  bu_reader_init(&dr, dfd);
  const char *line;
  size_t len;
  for (int i = 0; i < 100; i++) {
    bu_write_all(cfd, "\n", 1);
    bu_read_line(&cr, &line, &len);
    bu_read_line(&dr, &line, &len);
  }
  double cpu0 = bu_thread_cpu(server);
  double t0 = bu_now();
  for (int i = 0; i < steps; i++) {
    bu_write_all(cfd, "\n", 1);
    bu_read_line(&cr, &line, &len);
    bu_read_line(&dr, &line, &len);
  }
  double rate = steps / (bu_now() - t0);
  last_cpu_per_step = (bu_thread_cpu(server) - cpu0) / steps;
  close(cfd);
  close(dfd);
  unplace(server);
  return rate;
}

/* ------------------------------------------------------------- main */

/* The median over repetitions of a[k] / b[k]. */
static double ratio_median(const double *a, const double *b, size_t n) {
  double r[256];
  if (n > 256) n = 256;
  for (size_t k = 0; k < n; k++) r[k] = a[k] / b[k];
  return bu_median(r, n);
}

#define MAX_REPS 100

int main(int argc, char **argv) {
  int reps = argc > 1 ? atoi(argv[1]) : 5;
  int steps = argc > 2 ? atoi(argv[2]) : 8000;
  if (reps < 1 || reps > MAX_REPS || steps < 1)
    bu_die("usage: bench_lockstep [reps <= 100] [steps per rep]");

  bu_init();
  int base = bu_port_range(16);
  printf("ports: %d-%d (service, ping-pong +13, two-socket +14, sync +11, pose stream +12)\n",
         base, base + 15);
  printf("reps=%d steps=%d\n\n", reps, steps);
  fflush(stdout);

  /* One short lockstep run gives the baselines their line sizes. */
  run_world(base, 1, 2000);
  char ack[128];
  size_t ack_len = (size_t)(mean_ack_len + 0.5);
  /* "<tick> <time>\n" of the same length: pad the tick number. */
  if (ack_len < 6 || ack_len >= sizeof ack) bu_die("odd ack length %zu", ack_len);
  memset(ack, '7', ack_len);
  ack[ack_len - 5] = ' ';
  ack[ack_len - 1] = '\n';
  twosock ts;
  memset(&ts, 0, sizeof ts);
  memcpy(ts.ack, ack, ack_len);
  ts.ack_len = ack_len;
  size_t pose_len = (size_t)(mean_pose_len + 0.5);
  ts.pose_len = pose_len < sizeof ts.pose ? pose_len : sizeof ts.pose;
  memset(ts.pose, 'p', ts.pose_len);
  ts.pose[ts.pose_len - 1] = '\n';
  printf("mean line sizes over 2000 lockstep steps: ack %zu bytes, Pose %zu bytes (with '\\n')\n\n",
         ack_len, ts.pose_len);

  bu_pingpong pp;
  bu_pingpong_start(&pp, base + 13, ack, ack_len, 0);
  ts.lfd = bu_listen(base + 14);
  if (pthread_create(&ts.th, NULL, twosock_main, &ts) != 0) bu_die("pthread_create");

  /* [placement][series][rep]: steps per second and serving-thread CPU us per step */
  enum { LS, MO, PB, TB, NS };
  static const char *const series[NS] = {"lockstep", "MORSE", "ping-pong", "two-socket"};
  static const char *const places[3] = {"unpinned", "1 CPU", "2 CPUs"};
  static double rate[3][NS][MAX_REPS], cpu[3][NS][MAX_REPS];
  int nplaces = sysconf(_SC_NPROCESSORS_ONLN) >= 2 ? 3 : 1;
  for (int k = 0; k < reps; k++) {
    printf("rep %d steps/s:", k);
    for (g_place = 0; g_place < nplaces; g_place++) {
      int p = g_place;
      rate[p][LS][k] = run_world(base, 1, steps);
      cpu[p][LS][k] = last_cpu_per_step * 1e6;
      rate[p][PB][k] = run_pingpong(pp.port, pp.th, steps);
      cpu[p][PB][k] = last_cpu_per_step * 1e6;
      rate[p][MO][k] = run_world(base, 0, steps);
      cpu[p][MO][k] = last_cpu_per_step * 1e6;
      rate[p][TB][k] = run_twosock(base + 14, ts.th, steps);
      cpu[p][TB][k] = last_cpu_per_step * 1e6;
      printf("%s %s:", p ? ";" : "", places[p]);
      for (int i = 0; i < NS; i++) printf(" %s %.0f", series[i], rate[p][i][k]);
    }
    printf("\n");
    fflush(stdout);
  }
  g_place = 0;
  bu_pingpong_stop(&pp);
  shutdown(ts.lfd, SHUT_RDWR);
  pthread_join(ts.th, NULL);
  close(ts.lfd);

  size_t n = (size_t)reps;
  printf("\nsteps per second, median of %d reps of %d steps; ratios are medians of per-rep ratios\n",
         reps, steps);
  for (int p = 0; p < nplaces; p++) {
    double r_ls = ratio_median(rate[p][LS], rate[p][PB], n);
    double r_mo = ratio_median(rate[p][MO], rate[p][PB], n);
    printf("  %s%s\n", places[p], p == 0 ? " (the goal's figures)" : p == 1 ? " (world/server and client on CPU 0)"
                                                               : " (world/server on CPU 0, client on CPU 1)");
    printf("    ping-pong baseline        %8.0f /s (%5.1f us per step), server CPU %4.1f us/step\n",
           bu_median(rate[p][PB], n), 1e6 / bu_median(rate[p][PB], n), bu_median(cpu[p][PB], n));
    printf("    two-socket baseline       %8.0f /s (%5.1f us per step), server CPU %4.1f us/step\n",
           bu_median(rate[p][TB], n), 1e6 / bu_median(rate[p][TB], n), bu_median(cpu[p][TB], n));
    printf("    lockstep (ack + Pose)     %8.0f /s (%5.1f us per step), world  CPU %4.1f us/step;"
           " vs ping-pong %.2f, vs two-socket %.2f%s\n",
           bu_median(rate[p][LS], n), 1e6 / bu_median(rate[p][LS], n), bu_median(cpu[p][LS], n), r_ls,
           ratio_median(rate[p][LS], rate[p][TB], n),
           p == 0 ? (r_ls >= 0.5 ? "  goal >= 0.5 of ping-pong: met" : "  goal >= 0.5 of ping-pong: NOT met") : "");
    printf("    MORSE (1 byte, Pose only) %8.0f /s (%5.1f us per step), world  CPU %4.1f us/step;"
           " vs ping-pong %.2f, vs two-socket %.2f\n",
           bu_median(rate[p][MO], n), 1e6 / bu_median(rate[p][MO], n), bu_median(cpu[p][MO], n), r_mo,
           ratio_median(rate[p][MO], rate[p][TB], n));
  }
  return 0;
}
