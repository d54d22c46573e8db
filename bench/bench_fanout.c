/* bench_fanout: one world publishing to many stream readers (issue 3).
 *
 * The world runs in process on a thread of its own (bench_util.h's
 * bu_world: created, run and freed there; stopped with
 * morsim_world_stop_async), unthrottled. Scene: one ATRV `robot` with
 * `streams` Pose components robot.p000.. (default 100), each streamed on a
 * port hinted from a probed free block in 20000-29999; relative time.
 * `clients` readers connect to each stream (default 10: 1000 connections,
 * under the world's default limit of 4096; RLIMIT_NOFILE is raised if
 * needed). Reader threads (as many as cores) count the lines they receive
 * with epoll over blocking sockets read when ready.
 *
 * Baseline, in the same run with no world running: the same number of
 * loopback TCP connections, the same reader threads, and one writer thread
 * doing a plain blocking write() of one Pose-sized line to every socket of
 * every "stream", round after round.
 *
 * Each repetition measures `seconds` of delivery (after every connection
 * has received a line and a short warm-up), first from a fresh world, then
 * from the baseline. It prints delivered lines per second, the ratio, and
 * for the world the ticks per second (from `time now` on the service port)
 * and the share of the lines it produced (ticks x connections) that were
 * delivered; the rest were replaced by newer ones (latest wins).
 *
 * Usage: bench_fanout [reps (5)] [seconds (2)] [streams (100)] [clients (10)]
 */
#include "bench_util.h"

#include <sys/epoll.h>

#define MAX_STREAMS 500
#define MAX_READERS 8

/* ----------------------------------------------------------- readers */

typedef struct {
  int epfd;
  int *fds;
  int nfds;
  volatile int stop;
  unsigned long long lines;          /* written by the reader only */
  unsigned long long *per_conn;      /* lines per connection, by index */
  int first;                         /* global index of fds[0] */
  pthread_t th;
} reader;

static void reader_got(void *ud, int k, unsigned long long lines) {
  reader *r = ud;
  /* this thread is the only writer; the main thread reads racily */
  __atomic_store_n(&r->per_conn[k], r->per_conn[k] + lines, __ATOMIC_RELAXED);
  __atomic_store_n(&r->lines, r->lines + lines, __ATOMIC_RELAXED);
}

static void *reader_main(void *arg) {
  reader *r = arg;
  static __thread char buf[1 << 16];
  bu_read_streams(r->epfd, r->fds, &r->stop, buf, sizeof buf, reader_got, r);
  return NULL;
}

typedef struct {
  reader rd[MAX_READERS];
  int nreaders;
  int *fds;
  int nfds;
  unsigned long long *per_conn;
} readers;

/* Spreads fds over nreaders threads (round robin) and starts them. */
static void readers_start(readers *rs, int *fds, int nfds, int nreaders) {
  memset(rs, 0, sizeof *rs);
  rs->nreaders = nreaders;
  rs->fds = fds;
  rs->nfds = nfds;
  rs->per_conn = calloc((size_t)nfds, sizeof *rs->per_conn);
  if (!rs->per_conn) bu_die("out of memory");
  int per = (nfds + nreaders - 1) / nreaders;
  for (int t = 0; t < nreaders; t++) {
    reader *r = &rs->rd[t];
    r->first = t * per;
    r->nfds = nfds - r->first < per ? nfds - r->first : per;
    if (r->nfds < 0) r->nfds = 0;
    r->fds = fds + r->first;
    r->per_conn = rs->per_conn + r->first;
    r->epfd = epoll_create1(0);
    if (r->epfd < 0) bu_die("epoll_create1: %s", strerror(errno));
    for (int k = 0; k < r->nfds; k++) bu_epoll_add(r->epfd, r->fds[k], k);
    if (pthread_create(&r->th, NULL, reader_main, r) != 0) bu_die("pthread_create");
  }
}

static unsigned long long readers_total(readers *rs) {
  unsigned long long s = 0;
  for (int t = 0; t < rs->nreaders; t++) s += __atomic_load_n(&rs->rd[t].lines, __ATOMIC_RELAXED);
  return s;
}

/* Connections that have received at least one line. */
static int readers_live(readers *rs) {
  int n = 0;
  for (int k = 0; k < rs->nfds; k++) n += __atomic_load_n(&rs->per_conn[k], __ATOMIC_RELAXED) > 0;
  return n;
}

static void readers_stop(readers *rs) {
  for (int t = 0; t < rs->nreaders; t++) rs->rd[t].stop = 1;
  for (int t = 0; t < rs->nreaders; t++) {
    pthread_join(rs->rd[t].th, NULL);
    close(rs->rd[t].epfd);
  }
}

/* Closes with a reset: 1000 connections per run leave no TIME_WAIT. */
static void close_rst(int fd) {
  struct linger lg = {1, 0};
  setsockopt(fd, SOL_SOCKET, SO_LINGER, &lg, sizeof lg);
  close(fd);
}

/* ------------------------------------------------------------- world */

typedef struct {
  int base, nstreams;
  int service_port;
  int ports[MAX_STREAMS];
} fan_cfg;

static void stream_name(char *buf, size_t len, int i) { snprintf(buf, len, "robot.p%03d", i); }

static int setup(morsim_world *w, void *ud) {
  fan_cfg *c = ud;
  int rc;
  if ((rc = morsim_world_set_service_port(w, c->base)) < 0 ||
      (rc = morsim_world_set_time_strategy(w, MORSIM_TIME_UNTHROTTLED)) < 0 ||
      (rc = morsim_world_set_relative_time(w, 1)) < 0 ||
      (rc = morsim_robot_add(w, "ATRV", "robot")) < 0)
    return rc;
  for (int i = 0; i < c->nstreams; i++) {
    char name[32];
    stream_name(name, sizeof name, i);
    if ((rc = morsim_component_add(w, "Pose", name)) < 0 ||
        (rc = morsim_component_add_stream(w, name, c->base + 12 + i)) < 0)
      return rc;
  }
  return 0;
}

static int started(morsim_world *w, void *ud) {
  fan_cfg *c = ud;
  c->service_port = morsim_world_service_port(w);
  if (c->service_port < 0) return c->service_port;
  for (int i = 0; i < c->nstreams; i++) {
    char name[32];
    stream_name(name, sizeof name, i);
    c->ports[i] = morsim_world_stream_port(w, name);
    if (c->ports[i] < 0) return c->ports[i];
  }
  return 0;
}

/* The world's tick count through `time now` (relative time: ticks / 60). */
static double world_ticks(int fd, bu_reader *r) { return bu_sim_time(fd, r) * 60.0; }

typedef struct {
  double rate, ticks_per_s, delivered_share, min_conn, max_conn;
  double cpu_per_line; /* CPU seconds of the sending thread per delivered line */
} fan_result;

/* Waits until every connection has had a line (or dies after 10 s). */
static void wait_live(readers *rs, const char *what) {
  double t0 = bu_now();
  while (readers_live(rs) < rs->nfds) {
    if (bu_now() - t0 > 10) bu_die("%s: %d of %d connections got a line in 10 s", what,
                                   readers_live(rs), rs->nfds);
    usleep(10000);
  }
}

/* After a warm-up, counts the lines delivered in `seconds`: the rate, and
 * the slowest and fastest connection's rate. With a service connection
 * (sfd >= 0) also the world's ticks per second over the same window. */
static void measure(readers *rs, double seconds, double *rate, double *mn, double *mx, int sfd,
                    bu_reader *sr, double *tps, pthread_t sender, double *cpu_per_line) {
  usleep(300000); /* warm-up */
  unsigned long long *snap = malloc((size_t)rs->nfds * sizeof *snap);
  if (!snap) bu_die("out of memory");
  for (int k = 0; k < rs->nfds; k++) snap[k] = __atomic_load_n(&rs->per_conn[k], __ATOMIC_RELAXED);
  double ticks0 = sfd >= 0 ? world_ticks(sfd, sr) : 0;
  unsigned long long c0 = readers_total(rs);
  double cpu0 = bu_thread_cpu(sender);
  double t0 = bu_now();
  usleep((useconds_t)(seconds * 1e6));
  unsigned long long c1 = readers_total(rs);
  double cpu1 = bu_thread_cpu(sender);
  double t1 = bu_now();
  *cpu_per_line = c1 > c0 ? (cpu1 - cpu0) / (double)(c1 - c0) : 0;
  if (sfd >= 0) *tps = (world_ticks(sfd, sr) - ticks0) / (t1 - t0);
  unsigned long long lo = ~0ull, hi = 0;
  for (int k = 0; k < rs->nfds; k++) {
    unsigned long long d = __atomic_load_n(&rs->per_conn[k], __ATOMIC_RELAXED) - snap[k];
    if (d < lo) lo = d;
    if (d > hi) hi = d;
  }
  free(snap);
  *rate = (double)(c1 - c0) / (t1 - t0);
  *mn = (double)lo / (t1 - t0);
  *mx = (double)hi / (t1 - t0);
}

static fan_result run_world(int base, int nstreams, int nclients, int nreaders, double seconds) {
  static fan_cfg cfg;
  memset(&cfg, 0, sizeof cfg);
  cfg.base = base;
  cfg.nstreams = nstreams;
  bu_world bw;
  bu_world_start(&bw, setup, started, &cfg);
  int nfds = nstreams * nclients;
  int *fds = malloc((size_t)nfds * sizeof *fds);
  if (!fds) bu_die("out of memory");
  for (int s = 0; s < nstreams; s++)
    for (int c = 0; c < nclients; c++) fds[s * nclients + c] = bu_connect(cfg.ports[s]);
  int sfd = bu_connect(cfg.service_port);
  bu_reader *sr = malloc(sizeof *sr);
  if (!sr) bu_die("out of memory");
  bu_reader_init(sr, sfd);
  readers rs;
  readers_start(&rs, fds, nfds, nreaders);
  wait_live(&rs, "morsim");

  fan_result res = {0};
  measure(&rs, seconds, &res.rate, &res.min_conn, &res.max_conn, sfd, sr, &res.ticks_per_s, bw.th,
          &res.cpu_per_line);
  res.delivered_share = res.rate / (res.ticks_per_s * nfds);
  bu_world_stop(&bw); /* closes every stream: the readers see EOF */
  readers_stop(&rs);
  for (int k = 0; k < nfds; k++) close_rst(fds[k]);
  close(sfd);
  free(sr);
  free(rs.per_conn);
  free(fds);
  return res;
}

/* ---------------------------------------------------------- baseline */

typedef struct {
  int *fds;
  int nstreams, nclients;
  const char *line;
  size_t len;
  volatile int stop;
  unsigned long long rounds;
} writer;

static void *writer_main(void *arg) {
  writer *w = arg;
  while (!w->stop) {
    for (int s = 0; s < w->nstreams; s++)
      for (int c = 0; c < w->nclients; c++) {
        int fd = w->fds[s * w->nclients + c];
        ssize_t n = write(fd, w->line, w->len);
        if (n != (ssize_t)w->len) {
          if (w->stop) return NULL;
          if (n > 0) bu_write_all(fd, w->line + n, w->len - (size_t)n);
          else if (errno == EINTR || errno == EAGAIN) continue; /* send timeout: reader gone */
          else bu_die("baseline write: %s", strerror(errno));
        }
      }
    w->rounds++;
  }
  return NULL;
}

static fan_result run_baseline(int port, int nstreams, int nclients, int nreaders, double seconds,
                               const char *line, size_t len) {
  int nfds = nstreams * nclients;
  int *fds = malloc((size_t)nfds * sizeof *fds), *sfds = malloc((size_t)nfds * sizeof *sfds);
  if (!fds || !sfds) bu_die("out of memory");
  int lfd = bu_listen(port);
  for (int k = 0; k < nfds; k++) {
    fds[k] = bu_connect(port);
    sfds[k] = bu_accept(lfd);
  }
  close(lfd);
  readers rs;
  readers_start(&rs, fds, nfds, nreaders);
  writer w = {sfds, nstreams, nclients, line, len, 0, 0};
  pthread_t th;
  if (pthread_create(&th, NULL, writer_main, &w) != 0) bu_die("pthread_create");
  wait_live(&rs, "baseline");
  fan_result res = {0};
  measure(&rs, seconds, &res.rate, &res.min_conn, &res.max_conn, -1, NULL, NULL, th,
          &res.cpu_per_line);
  w.stop = 1;
  /* Unblock a writer stuck in a full socket: shut the readers' side. */
  readers_stop(&rs);
  for (int k = 0; k < nfds; k++) shutdown(sfds[k], SHUT_RDWR);
  pthread_join(th, NULL);
  for (int k = 0; k < nfds; k++) {
    close_rst(fds[k]);
    close(sfds[k]);
  }
  free(rs.per_conn);
  free(fds);
  free(sfds);
  return res;
}

/* A Pose line as the world writes it (a fresh world, get_data). */
static size_t sample_line(int base, char *buf, size_t cap) {
  morsim_world *w;
  fan_cfg c;
  memset(&c, 0, sizeof c);
  c.base = base;
  c.nstreams = 1;
  if (morsim_world_new(&w) != 0) bu_die("morsim_world_new");
  morsim_world_set_log_level(w, MORSIM_LOG_ERROR);
  if (setup(w, &c) != 0 || morsim_world_start(w) != 0)
    bu_die("sample world: %s", morsim_world_errmsg(w));
  morsim_world_step(w, 600); /* ten simulated seconds: realistic digits */
  int n = morsim_component_get_data(w, "robot.p000", buf, cap - 1);
  morsim_world_free(w);
  if (n <= 0) bu_die("get_data: %d", n);
  buf[n] = '\n';
  return (size_t)n + 1;
}

/* ------------------------------------------------------------- main */

#define MAX_REPS 20

int main(int argc, char **argv) {
  int reps = argc > 1 ? atoi(argv[1]) : 5;
  double seconds = argc > 2 ? atof(argv[2]) : 2.0;
  int nstreams = argc > 3 ? atoi(argv[3]) : 100;
  int nclients = argc > 4 ? atoi(argv[4]) : 10;
  if (reps < 1 || reps > MAX_REPS || seconds <= 0 || seconds > 10 || nstreams < 1 ||
      nstreams > MAX_STREAMS || nclients < 1 || nstreams * nclients > 3000)
    bu_die("usage: bench_fanout [reps <= 20] [seconds <= 10] [streams <= 500] [clients], "
           "streams x clients <= 3000");
  int nconn = nstreams * nclients;
  bu_raise_nofile((rlim_t)(2 * nconn + nstreams + 256));
  int nreaders = (int)sysconf(_SC_NPROCESSORS_ONLN);
  if (nreaders < 1) nreaders = 1;
  if (nreaders > MAX_READERS) nreaders = MAX_READERS;

  bu_init();
  int base = bu_port_range(12 + nstreams + 8);
  printf("ports: %d-%d (service, baseline +11, streams from +12)\n", base, base + 12 + nstreams + 7);
  printf("reps=%d seconds=%.1f streams=%d clients/stream=%d connections=%d reader threads=%d\n",
         reps, seconds, nstreams, nclients, nconn, nreaders);

  char line[1024];
  size_t len = sample_line(base, line, sizeof line);
  printf("line: %zu bytes with '\\n': %.*s\n\n", len, (int)len - 1, line);
  fflush(stdout);

  double mr[MAX_REPS], br[MAX_REPS], ratio[MAX_REPS], tps[MAX_REPS], share[MAX_REPS];
  double mc[MAX_REPS], bc[MAX_REPS], cratio[MAX_REPS];
  for (int k = 0; k < reps; k++) {
    fan_result m = run_world(base, nstreams, nclients, nreaders, seconds);
    fan_result b = run_baseline(base + 11, nstreams, nclients, nreaders, seconds, line, len);
    mr[k] = m.rate;
    br[k] = b.rate;
    ratio[k] = m.rate / b.rate;
    tps[k] = m.ticks_per_s;
    share[k] = m.delivered_share;
    mc[k] = m.cpu_per_line * 1e6;
    bc[k] = b.cpu_per_line * 1e6;
    cratio[k] = mc[k] / bc[k];
    printf("rep %d: lines/s morsim %.0f (%.0f ticks/s, %.0f%% of produced lines delivered, "
           "per connection %.0f-%.0f/s, world thread %.2f us CPU per line) | write() loop %.0f "
           "(per connection %.0f-%.0f/s, writer %.2f us CPU per line)\n",
           k, m.rate, m.ticks_per_s, 100 * m.delivered_share, m.min_conn, m.max_conn, mc[k], b.rate,
           b.min_conn, b.max_conn, bc[k]);
    fflush(stdout);
  }
  size_t n = (size_t)reps;
  printf("\ndelivered lines per second, %d connections, median of %d reps of %.1f s\n", nconn,
         reps, seconds);
  printf("  write() loop baseline  %10.0f /s (%.2f MB/s)\n", bu_median(br, n),
         bu_median(br, n) * (double)len / 1e6);
  printf("  morsim fast mode       %10.0f /s (%.2f MB/s)  ratio %.2f (per-rep %.2f-%.2f)\n",
         bu_median(mr, n), bu_median(mr, n) * (double)len / 1e6, bu_median(ratio, n),
         bu_min(ratio, n), bu_max(ratio, n));
  printf("  morsim ticks/s %.0f; %.0f%% of the lines produced (ticks x connections) delivered\n",
         bu_median(tps, n), 100 * bu_median(share, n));
  printf("  CPU of the sending thread per delivered line: world %.2f us, write() loop %.2f us,"
         " ratio %.2f\n",
         bu_median(mc, n), bu_median(bc, n), bu_median(cratio, n));
  return 0;
}
