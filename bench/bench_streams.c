/* bench_streams: N streamed robots, as fast as the server can go (issue 13,
 * "a cheaper stream path").
 *
 *   cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release
 *   ninja -C build-bench bench_streams
 *   ./build-bench/bench/bench_streams [robots (1000)] [reps (3)] [seconds (4)] [mode (ab)]
 *
 * mode: "thread" (the server as it runs by default: stream lines written on
 * its sender thread, lib/net/sender.c), "inline" (MORSIM_SENDER_THREAD=0 in
 * the server: the stepping thread writes them, as before issue 13's sender
 * thread), or "ab" (both, back to back in each repetition, so that the two
 * see the same load; ratios thread / inline per repetition, then medians).
 * "batch" compares the sender thread as it runs by default (several ticks'
 * lines per reader in one send, in unthrottled runs) with the same thread
 * woken for every tick (MORSIM_SENDER_BATCH=1, "tick"), back to back the
 * same way: ratios batch / tick.
 *
 * The server is a child process (fork before any thread; the child builds
 * and runs the world with morsim_world_run, so the server's CPU time is the
 * child's alone): N ATRVs r0..r(N-1) on a 1.5 m grid, each with a Pose
 * `rK.pose` and a MotionVW `rK.motion`, both streamed (ports hinted from a
 * probed free block in 20000-29999), unthrottled (ticks back to back at
 * 60 Hz simulated), relative time.
 *
 * The parent (the clients) connects one reader to every Pose stream and one
 * writer to every MotionVW stream. A reader thread counts the lines it
 * receives (epoll over the N sockets); a writer thread sends every robot a
 * `{"v": .., "w": ..}` line each time the readers have received 6 more
 * Pose lines per robot (10 Hz of simulated time whatever the speed; the
 * speeds change with each round, so every line is news for the actuator).
 *
 * Each repetition starts a fresh server, waits until every reader has had a
 * line, warms up for 1 s and measures `seconds`: simulated seconds (from
 * `time now` on the service port) per wall second and per CPU second of
 * the server process (the sum of /proc/PID/task/STAR/schedstat, every
 * thread of the child, in ns), the stepping (main) thread's CPU seconds per
 * simulated second alone, and the share of the Pose lines produced
 * (ticks x N) that reached the readers (the rest were replaced by newer
 * ones, latest wins). Printed per repetition and as medians.
 *
 * The goal (issue 13): 1,000 robots at >= 2.5 simulated s per server CPU s
 * and >= 3.5x real time on this (2-vCPU) machine. The program prints the
 * figures and the goal; the exit status does not depend on it.
 */
#include "bench_util.h"

#include <dirent.h>
#include <sys/epoll.h>
#include <sys/wait.h>

#define SPACING 1.5
#define MAX_ROBOTS 2000

typedef struct {
  int n, base;
  int service_port;
  int pose_ports[MAX_ROBOTS];
  int motion_ports[MAX_ROBOTS];
} st_cfg;

/* ------------------------------------------------------------- server */

static int build(morsim_world *w, st_cfg *c) {
  int side = 1;
  while (side * side < c->n) side++;
  int rc;
  if ((rc = morsim_world_set_service_port(w, c->base)) < 0 ||
      (rc = morsim_world_set_time_strategy(w, MORSIM_TIME_UNTHROTTLED)) < 0 ||
      (rc = morsim_world_set_relative_time(w, 1)) < 0 ||
      (rc = morsim_world_set_max_connections(w, 2 * c->n + 64)) < 0)
    return rc;
  char name[64];
  for (int i = 0; i < c->n; i++) {
    morsim_pose pose = {.x = (i % side) * SPACING, .y = (i / side) * SPACING, .z = 0.1};
    snprintf(name, sizeof name, "r%d", i);
    if ((rc = morsim_robot_add(w, "ATRV", name)) < 0 || (rc = morsim_object_set_pose(w, name, &pose)) < 0)
      return rc;
    snprintf(name, sizeof name, "r%d.pose", i);
    if ((rc = morsim_component_add(w, "Pose", name)) < 0 ||
        (rc = morsim_component_add_stream(w, name, c->base + 1 + i)) < 0)
      return rc;
    snprintf(name, sizeof name, "r%d.motion", i);
    if ((rc = morsim_component_add(w, "MotionVW", name)) < 0 ||
        (rc = morsim_component_add_stream(w, name, c->base + 1 + c->n + i)) < 0)
      return rc;
  }
  return 0;
}

/* The child: builds the world, sends its ports up the pipe, runs until
 * killed. */
/* threaded: 0 the stepping thread writes, 1 the sender thread (default),
 * 2 the sender thread woken for every tick. */
static void server_main(st_cfg *c, int wfd, int threaded) {
  if (!threaded) setenv("MORSIM_SENDER_THREAD", "0", 1);
  if (threaded == 2) setenv("MORSIM_SENDER_BATCH", "1", 1);
  morsim_world *w = NULL;
  int rc = morsim_world_new(&w);
  if (rc == 0) rc = morsim_world_set_log_level(w, MORSIM_LOG_WARNING);
  if (rc == 0) rc = build(w, c);
  if (rc == 0) rc = morsim_world_start(w);
  if (rc != 0) {
    fprintf(stderr, "server: %s: %s\n", morsim_strerror(rc), w ? morsim_world_errmsg(w) : "");
    _exit(1);
  }
  c->service_port = morsim_world_service_port(w);
  char name[64];
  for (int i = 0; i < c->n; i++) {
    snprintf(name, sizeof name, "r%d.pose", i);
    c->pose_ports[i] = morsim_world_stream_port(w, name);
    snprintf(name, sizeof name, "r%d.motion", i);
    c->motion_ports[i] = morsim_world_stream_port(w, name);
  }
  bu_write_all(wfd, c, sizeof *c);
  close(wfd);
  morsim_world_run(w);
  _exit(0);
}

/* CPU seconds of every thread of process `pid` (schedstat: ns on CPU);
 * *main_s gets the main (stepping) thread's own, if not NULL. */
static double proc_cpu(pid_t pid, double *main_s) {
  char path[96];
  snprintf(path, sizeof path, "/proc/%d/task", (int)pid);
  DIR *d = opendir(path);
  if (!d) return -1;
  double total = 0;
  struct dirent *e;
  while ((e = readdir(d)) != NULL) {
    if (e->d_name[0] == '.') continue;
    char p2[384];
    snprintf(p2, sizeof p2, "/proc/%d/task/%s/schedstat", (int)pid, e->d_name);
    FILE *f = fopen(p2, "r");
    if (!f) continue;
    unsigned long long ns = 0;
    if (fscanf(f, "%llu", &ns) == 1) {
      total += (double)ns * 1e-9;
      if (main_s && atoi(e->d_name) == (int)pid) *main_s = (double)ns * 1e-9;
    }
    fclose(f);
  }
  closedir(d);
  return total;
}

static int proc_threads(pid_t pid) {
  char path[96];
  snprintf(path, sizeof path, "/proc/%d/task", (int)pid);
  DIR *d = opendir(path);
  if (!d) return -1;
  int k = 0;
  struct dirent *e;
  while ((e = readdir(d)) != NULL) k += e->d_name[0] != '.';
  closedir(d);
  return k;
}

/* Like bu_port_range, but a port in TIME_WAIT counts as free (the server
 * binds with SO_REUSEADDR, as libuv does): the previous repetition's ports
 * come back at once. */
static int port_free_reuse(int port) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  struct sockaddr_in a;
  bu_sockaddr(&a, port);
  int ok = bind(fd, (struct sockaddr *)&a, sizeof a) == 0;
  close(fd);
  return ok;
}

static int port_range(int count) {
  int span = 10000 - count;
  int start = (int)(((unsigned)getpid() * 7919u) % (unsigned)span);
  for (int tries = 0; tries < 200; tries++) {
    int base = 20000 + (start + tries * (count + 17)) % span;
    int ok = 1;
    for (int p = base; ok && p < base + count; p++) ok = port_free_reuse(p);
    if (ok) return base;
  }
  bu_die("no block of %d free ports in 20000-29999", count);
}

/* ------------------------------------------------------------ clients */

typedef struct {
  int *fds;
  int n;
  int epfd;
  int stop;
  unsigned long long lines; /* written by the reader thread only */
  unsigned char *live;
  int nlive;
  pthread_t th;
} st_readers;

static void reader_got(void *ud, int idx, unsigned long long lines) {
  st_readers *r = ud;
  if (lines && !r->live[idx]) {
    r->live[idx] = 1;
    __atomic_store_n(&r->nlive, r->nlive + 1, __ATOMIC_RELAXED);
  }
  __atomic_store_n(&r->lines, r->lines + lines, __ATOMIC_RELAXED);
}

static void *reader_main(void *arg) {
  st_readers *r = arg;
  static char buf[1 << 16];
  bu_read_streams(r->epfd, r->fds, &r->stop, buf, sizeof buf, reader_got, r);
  return NULL;
}

typedef struct {
  int *fds;
  int n;
  int stop;
  unsigned long long rounds;
  const unsigned long long *lines; /* the readers' count of Pose lines */
  pthread_t th;
} st_writers;

static void *writer_main(void *arg) {
  st_writers *wr = arg;
  char line[96];
  while (!__atomic_load_n(&wr->stop, __ATOMIC_RELAXED)) {
    double v = 0.5 + 0.25 * (double)(wr->rounds % 4), w = 0.1 * (double)(wr->rounds % 3) - 0.1;
    int len = snprintf(line, sizeof line, "{\"v\": %.2f, \"w\": %.2f}\n", v, w);
    for (int i = 0; i < wr->n && !__atomic_load_n(&wr->stop, __ATOMIC_RELAXED); i++)
      bu_write_all(wr->fds[i], line, (size_t)len);
    wr->rounds++;
    /* The next round after 6 more Pose lines per robot (10 Hz simulated). */
    unsigned long long next = __atomic_load_n(wr->lines, __ATOMIC_RELAXED) + 6ull * (unsigned)wr->n;
    while (!__atomic_load_n(&wr->stop, __ATOMIC_RELAXED) && __atomic_load_n(wr->lines, __ATOMIC_RELAXED) < next)
      usleep(1000);
  }
  return NULL;
}

/* Simulated seconds through `time now` (relative time). */
static double sim_time(int fd, bu_reader *r) { return bu_sim_time(fd, r); }

typedef struct {
  double rtf, sim_per_cpu, cpu_per_sim, delivered, client_cpu_per_sim;
  double main_cpu_per_sim; /* the stepping thread's share */
  int threads;
} st_result;

static st_result run_once(int n, double seconds, int threaded) {
  static st_cfg cfg;
  memset(&cfg, 0, sizeof cfg);
  cfg.n = n;
  cfg.base = port_range(2 * n + 1);
  int pfd[2];
  if (pipe(pfd) != 0) bu_die("pipe: %s", strerror(errno));
  fflush(stdout);
  pid_t pid = fork();
  if (pid < 0) bu_die("fork: %s", strerror(errno));
  if (pid == 0) {
    close(pfd[0]);
    server_main(&cfg, pfd[1], threaded);
  }
  close(pfd[1]);
  size_t got = 0;
  while (got < sizeof cfg) {
    ssize_t k = read(pfd[0], (char *)&cfg + got, sizeof cfg - got);
    if (k <= 0) bu_die("server did not start");
    got += (size_t)k;
  }
  close(pfd[0]);

  st_readers rd = {.n = n};
  st_writers wr = {.n = n, .lines = &rd.lines};
  rd.fds = calloc((size_t)n, sizeof *rd.fds);
  rd.live = calloc((size_t)n, 1);
  wr.fds = calloc((size_t)n, sizeof *wr.fds);
  if (!rd.fds || !rd.live || !wr.fds) bu_die("out of memory");
  rd.epfd = epoll_create1(0);
  for (int i = 0; i < n; i++) {
    rd.fds[i] = bu_connect(cfg.pose_ports[i]);
    bu_epoll_add(rd.epfd, rd.fds[i], i);
    wr.fds[i] = bu_connect(cfg.motion_ports[i]);
  }
  int sfd = bu_connect(cfg.service_port);
  static bu_reader sr;
  bu_reader_init(&sr, sfd);
  if (pthread_create(&rd.th, NULL, reader_main, &rd) != 0 ||
      pthread_create(&wr.th, NULL, writer_main, &wr) != 0)
    bu_die("pthread_create");
  double t0 = bu_now();
  while (__atomic_load_n(&rd.nlive, __ATOMIC_RELAXED) < n) {
    if (bu_now() - t0 > 20) bu_die("only %d of %d readers got a line in 20 s", rd.nlive, n);
    usleep(10000);
  }
  usleep(1000000); /* warm-up */

  double m0 = 0, m1 = 0;
  double s0 = sim_time(sfd, &sr), c0 = proc_cpu(pid, &m0), w0 = bu_now(), cl0 = bu_process_cpu();
  unsigned long long l0 = __atomic_load_n(&rd.lines, __ATOMIC_RELAXED);
  usleep((useconds_t)(seconds * 1e6));
  double s1 = sim_time(sfd, &sr), c1 = proc_cpu(pid, &m1), w1 = bu_now(), cl1 = bu_process_cpu();
  unsigned long long l1 = __atomic_load_n(&rd.lines, __ATOMIC_RELAXED);
  st_result res;
  res.threads = proc_threads(pid);

  __atomic_store_n(&rd.stop, 1, __ATOMIC_RELAXED);
  __atomic_store_n(&wr.stop, 1, __ATOMIC_RELAXED);
  pthread_join(wr.th, NULL);
  pthread_join(rd.th, NULL);
  /* Reset, not FIN: thousands of client sockets in TIME_WAIT would hold
   * ephemeral ports for a minute, and other programs' port probes on this
   * shared machine would find no free block. */
  struct linger lg = {1, 0};
  for (int i = 0; i < n; i++) {
    setsockopt(rd.fds[i], SOL_SOCKET, SO_LINGER, &lg, sizeof lg);
    setsockopt(wr.fds[i], SOL_SOCKET, SO_LINGER, &lg, sizeof lg);
    close(rd.fds[i]);
    close(wr.fds[i]);
  }
  setsockopt(sfd, SOL_SOCKET, SO_LINGER, &lg, sizeof lg);
  close(sfd);
  kill(pid, SIGKILL);
  waitpid(pid, NULL, 0);
  close(rd.epfd);
  free(rd.fds);
  free(rd.live);
  free(wr.fds);

  double sim = s1 - s0;
  if (sim <= 0) bu_die("no simulated time passed");
  res.rtf = sim / (w1 - w0);
  res.cpu_per_sim = (c1 - c0) / sim;
  res.sim_per_cpu = sim / (c1 - c0);
  res.delivered = (double)(l1 - l0) / (sim * 60.0 * n);
  res.client_cpu_per_sim = (cl1 - cl0) / sim;
  res.main_cpu_per_sim = (m1 - m0) / sim;
  return res;
}

typedef struct {
  double rtf[50], spc[50], cps[50], del[50], cli[50], mcp[50];
} st_series;

static void print_row(const char *label, int r, const st_result *x) {
  printf("%-7s %-4d %9.2fx %12.2f %12.3f %12.3f %9.0f%% %14.3f %8d\n", label, r, x->rtf, x->sim_per_cpu,
         x->cpu_per_sim, x->main_cpu_per_sim, 100 * x->delivered, x->client_cpu_per_sim, x->threads);
  fflush(stdout);
}

static void keep(st_series *s, int r, const st_result *x) {
  s->rtf[r] = x->rtf;
  s->spc[r] = x->sim_per_cpu;
  s->cps[r] = x->cpu_per_sim;
  s->del[r] = x->delivered;
  s->cli[r] = x->client_cpu_per_sim;
  s->mcp[r] = x->main_cpu_per_sim;
}

static void print_median(const char *label, const st_series *s, size_t k) {
  printf("%-7s %-4s %9.2fx %12.2f %12.3f %12.3f %9.0f%% %14.3f\n", label, "med", bu_median(s->rtf, k),
         bu_median(s->spc, k), bu_median(s->cps, k), bu_median(s->mcp, k), 100 * bu_median(s->del, k),
         bu_median(s->cli, k));
}

int main(int argc, char **argv) {
  bu_init();
  int n = argc > 1 ? atoi(argv[1]) : 1000;
  int reps = argc > 2 ? atoi(argv[2]) : 3;
  double seconds = argc > 3 ? atof(argv[3]) : 4.0;
  const char *mode = argc > 4 ? argv[4] : "ab";
  int batch = strcmp(mode, "batch") == 0;
  int do_thread = strcmp(mode, "inline") != 0, do_inline = strcmp(mode, "thread") != 0;
  /* the B side: inline, or (batch) the sender thread woken every tick */
  const char *la = batch ? "batch" : "thread", *lb = batch ? "tick" : "inline";
  if (n < 1 || n > MAX_ROBOTS || reps < 1 || reps > 50 || seconds <= 0 ||
      (strcmp(mode, "ab") && strcmp(mode, "thread") && strcmp(mode, "inline") && !batch)) {
    fprintf(stderr, "usage: bench_streams [robots 1-%d (1000)] [reps (3)] [seconds (4)] [ab|thread|inline|batch]\n",
            MAX_ROBOTS);
    return 2;
  }
  bu_raise_nofile((rlim_t)(4 * n + 256));
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) < 0) load[0] = -1;
  printf("%d ATRVs, each with a streamed Pose (1 reader) and a streamed MotionVW (1 writer, a line "
         "per 6 Pose lines); unthrottled; %d reps x %.1f s; load average %.2f at start\n",
         n, reps, seconds, load[0]);
  printf("%-7s %-4s %10s %12s %12s %12s %10s %14s %8s\n", "server", "rep", "sim s/wall", "sim s/CPU s",
         "CPU s/sim s", "step thr/sim", "delivered", "client CPU/sim", "threads");
  static st_series th, in;
  double r_rtf[50], r_spc[50];
  for (int r = 0; r < reps; r++) {
    st_result a = {0}, b = {0};
    if (do_thread) {
      a = run_once(n, seconds, 1);
      keep(&th, r, &a);
      print_row(la, r + 1, &a);
    }
    if (do_inline) {
      b = run_once(n, seconds, batch ? 2 : 0);
      keep(&in, r, &b);
      print_row(lb, r + 1, &b);
    }
    if (do_thread && do_inline) {
      r_rtf[r] = a.rtf / b.rtf;
      r_spc[r] = a.sim_per_cpu / b.sim_per_cpu;
    }
  }
  size_t k = (size_t)reps;
  if (do_thread) print_median(la, &th, k);
  if (do_inline) print_median(lb, &in, k);
  if (do_thread && do_inline)
    printf("ratio %s / %s (median of per-rep ratios): wall %.2f, per CPU s %.2f\n", la, lb,
           bu_median(r_rtf, k), bu_median(r_spc, k));
  const st_series *g = do_thread ? &th : &in;
  if (getloadavg(load, 3) < 0) load[0] = -1;
  printf("load average %.2f at the end\n", load[0]);
  printf("goal (issue 13: 1,000 robots; this run %d, %s): >= 3.5x real time: %s; >= 2.5 sim s per server "
         "CPU s: %s\n",
         n, do_thread ? la : lb, bu_median(g->rtf, k) >= 3.5 ? "met" : "NOT met",
         bu_median(g->spc, k) >= 2.5 ? "met" : "NOT met");
  return 0;
}
