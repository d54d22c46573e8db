/* bench_service: the service port under load (issue 2).
 *
 * The world runs in process on a thread of its own (bench_util.h's
 * bu_world: created, run and freed there; stopped with
 * morsim_world_stop_async), with morsim-server's default scene: robot
 * `robot` (ATRV), `robot.pose` (Pose) and `robot.motion` (MotionVW), both
 * streamed and with services. Ports come from a probed free block in
 * 20000-29999: the service port first (it may move up to 10 ports on), the
 * ping-pong baseline at +11, the two stream port hints at +12 and +13.
 * The benchmark's main thread drives it with plain blocking sockets.
 *
 *  (a) Sequential round trips: "<i> time now\n", wait for the answer, next.
 *      Against a plain TCP ping-pong (a thread with blocking sockets that
 *      answers every line with a line of the same size as morsim's answer),
 *      same request bytes, same count, in the same run. The world runs in
 *      unthrottled (as `morsim-server --unthrottled`, formerly `--fast`), and again in real-time mode.
 *      A control runs the ping-pong while a fast world spins in the process
 *      with no client, to tell CPU contention from the loop's own latency.
 *      References pin the ping-pong's two threads to one CPU, then to two
 *      CPUs: on a VM a wake-up across CPUs costs far more than one on the
 *      same CPU, and a fast world, always running, leaves its client only
 *      the other CPU. The plain (unpinned) ping-pong is what the goal uses.
 *  (b) Pipelined: `pipelined` requests written in 64 KiB writes by one
 *      thread while the main thread reads and counts the answers, on one
 *      connection (fast mode). The ping-pong server takes the same load as
 *      a reference.
 *  (c) Idle CPU: the default scene at 60 Hz in real-time pacing with no
 *      client for `idle` seconds, CPU time of the world's thread measured in
 *      1 s windows (pthread_getcpuclockid), against a thread that only
 *      wakes at 60 Hz (clock_nanosleep) in the same windows.
 *
 * Each repetition makes a fresh world (fast), then the baseline, then a
 * fresh real-time world, so that drift on the shared machine hits all
 * alike and no world spins while the baseline is measured. Figures are
 * medians over repetitions; ratios are morsim / baseline.
 *
 * Usage: bench_service [reps (5)] [round trips (20000)] [pipelined (200000)]
 *                      [idle seconds (5)]
 */
#include "bench_util.h"

typedef struct {
  int base;          /* first port of our block */
  int fast;
  int service_port;  /* bound, filled on the world thread */
} svc_cfg;

static int setup_default(morsim_world *w, void *ud) {
  svc_cfg *c = ud;
  int rc;
  if ((rc = morsim_world_set_service_port(w, c->base)) < 0 ||
      (rc = morsim_world_set_time_strategy(w, c->fast ? MORSIM_TIME_UNTHROTTLED : MORSIM_TIME_REALTIME)) <
          0 ||
      (rc = morsim_robot_add(w, "ATRV", "robot")) < 0 ||
      (rc = morsim_component_add(w, "Pose", "robot.pose")) < 0 ||
      (rc = morsim_component_add(w, "MotionVW", "robot.motion")) < 0 ||
      (rc = morsim_component_add_stream(w, "robot.pose", c->base + 12)) < 0 ||
      (rc = morsim_component_add_stream(w, "robot.motion", c->base + 13)) < 0 ||
      (rc = morsim_component_add_service(w, "robot.pose")) < 0 ||
      (rc = morsim_component_add_service(w, "robot.motion")) < 0)
    return rc;
  return 0;
}

static int started_default(morsim_world *w, void *ud) {
  svc_cfg *c = ud;
  c->service_port = morsim_world_service_port(w);
  return c->service_port < 0 ? c->service_port : 0;
}

/* ------------------------------------------------------- round trips */

/* n sequential "<i> time now" round trips; returns round trips per second.
 * Every answer must start with its id and " SUCCESS". When `ticks` is set
 * it gets the ticks the world ran per round trip, from the simulated times
 * in the first and last answers (`time now` = epoch + ticks / 60). When
 * `cpu` is set it gets the CPU seconds thread `server` used per round trip. */
static double roundtrips(int fd, int first_id, int n, double *ticks, pthread_t server,
                         double *cpu) {
  static bu_reader r;
  bu_reader_init(&r, fd);
  char req[64];
  double t_first = 0, t_last = 0;
  double cpu0 = cpu ? bu_thread_cpu(server) : 0;
  double t0 = bu_now();
  for (int i = 0; i < n; i++) {
    int len = snprintf(req, sizeof req, "%d time now\n", first_id + i);
    bu_write_all(fd, req, (size_t)len);
    const char *line;
    size_t llen;
    bu_read_line(&r, &line, &llen);
    int idlen = len - 10; /* "<id>" before " time now\n" */
    if (llen < (size_t)idlen + 8 || memcmp(line, req, (size_t)idlen) != 0 ||
        memcmp(line + idlen, " SUCCESS", 8) != 0)
      bu_die("unexpected answer to %.*s: %.*s", len - 1, req, (int)llen, line);
    if (ticks && (i == 0 || i == n - 1)) {
      char num[64];
      size_t nl = llen - (size_t)idlen - 8;
      if (nl >= sizeof num) nl = sizeof num - 1;
      memcpy(num, line + idlen + 8, nl);
      num[nl] = '\0';
      double t = strtod(num, NULL);
      if (i == 0) t_first = t;
      else t_last = t;
    }
  }
  double rate = n / (bu_now() - t0);
  if (cpu) *cpu = (bu_thread_cpu(server) - cpu0) / n;
  if (ticks) *ticks = n > 1 ? (t_last - t_first) * 60.0 / (n - 1) : 0.0;
  return rate;
}

/* --------------------------------------------------------- pipelined */

typedef struct {
  int fd;
  const char *data;
  size_t len;
} writer_arg;

static void *writer_main(void *arg) {
  writer_arg *a = arg;
  for (size_t off = 0; off < a->len;) {
    size_t chunk = a->len - off < 65536 ? a->len - off : 65536;
    bu_write_all(a->fd, a->data + off, chunk);
    off += chunk;
  }
  return NULL;
}

/* "0 time now\n" .. "<n-1> time now\n" in one buffer. */
static char *make_requests(int n, size_t *len) {
  size_t cap = (size_t)n * 24, off = 0;
  char *buf = malloc(cap);
  if (!buf) bu_die("out of memory");
  for (int i = 0; i < n; i++) off += (size_t)snprintf(buf + off, cap - off, "%d time now\n", i);
  *len = off;
  return buf;
}

/* Sends every request from a writer thread, counts answers here; returns
 * requests per second (first write to last answer). */
static double pipelined(int fd, const char *reqs, size_t reqs_len, int n) {
  static char buf[1 << 16];
  writer_arg wa = {fd, reqs, reqs_len};
  pthread_t th;
  double t0 = bu_now();
  if (pthread_create(&th, NULL, writer_main, &wa) != 0) bu_die("pthread_create");
  long lines = 0;
  char last[128] = "";
  size_t lastlen = 0;
  while (lines < n) {
    ssize_t got = read(fd, buf, sizeof buf);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0)
      bu_die("pipelined: read after %ld answers: %s", lines, got ? strerror(errno) : "EOF");
    lines += (long)bu_count_lines(buf, (size_t)got);
    size_t keep = (size_t)got < sizeof last ? (size_t)got : sizeof last;
    memcpy(last, buf + got - keep, keep);
    lastlen = keep;
  }
  double dt = bu_now() - t0;
  pthread_join(th, NULL);
  if (lines != n) bu_die("pipelined: %ld answers for %d requests", lines, n);
  /* The last answer must be the last request's. */
  char want[32];
  int wl = snprintf(want, sizeof want, "\n%d SUCCESS", n - 1);
  if (lastlen < (size_t)wl || !memmem(last, lastlen, want, (size_t)wl))
    bu_die("pipelined: the last answer is not %d's", n - 1);
  return n / dt;
}

/* -------------------------------------------------------------- idle */

static volatile int ticker_stop;
static volatile pid_t ticker_tid;

static void *ticker_main(void *arg) {
  /* Baseline: wake at 60 Hz on an absolute schedule and do nothing. */
  ticker_tid = gettid();
  struct timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (!ticker_stop) {
    next.tv_nsec += 1000000000L / 60;
    if (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      next.tv_sec++;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
  }
  return NULL;
}

static void idle_cpu(svc_cfg *cfg, int idle_s) {
  bu_world bw;
  cfg->fast = 0;
  ticker_stop = 0;
  pthread_t ticker;
  if (pthread_create(&ticker, NULL, ticker_main, NULL) != 0) bu_die("pthread_create");
  bu_world_start(&bw, setup_default, started_default, cfg);
  usleep(200000); /* let start-up work settle */
  while (!ticker_tid) usleep(1000);
  double win_w[30], win_t[30], win_p[30], wake_w[30], wake_t[30];
  double t_begin = bu_now();
  double w0 = bu_thread_cpu(bw.th), b0 = bu_thread_cpu(ticker), p0 = bu_process_cpu();
  double t0 = bu_now();
  long ww0 = bu_thread_wakeups(bw.tid), wt0 = bu_thread_wakeups(ticker_tid);
  for (int i = 0; i < idle_s; i++) {
    usleep(1000000);
    double w1 = bu_thread_cpu(bw.th), b1 = bu_thread_cpu(ticker), p1 = bu_process_cpu();
    double t1 = bu_now();
    long ww1 = bu_thread_wakeups(bw.tid), wt1 = bu_thread_wakeups(ticker_tid);
    win_w[i] = 100.0 * (w1 - w0) / (t1 - t0);
    win_t[i] = 100.0 * (b1 - b0) / (t1 - t0);
    win_p[i] = 100.0 * (p1 - p0) / (t1 - t0);
    wake_w[i] = (double)(ww1 - ww0) / (t1 - t0);
    wake_t[i] = (double)(wt1 - wt0) / (t1 - t0);
    w0 = w1, b0 = b1, p0 = p1, t0 = t1, ww0 = ww1, wt0 = wt1;
  }
  double wall = bu_now() - t_begin;
  double world_cpu_total = 0;
  for (int i = 0; i < idle_s; i++) world_cpu_total += win_w[i] / 100.0;
  bu_world_stop(&bw);
  ticker_stop = 1;
  pthread_join(ticker, NULL);
  size_t ni = (size_t)idle_s;
  printf("(c) idle default scene, 60 Hz real-time, no client, %d x 1 s windows (median)\n", idle_s);
  printf("    world thread            %6.3f %% of one core (windows %.3f-%.3f), %.0f wakeups/s"
         "  goal < 1 %%: %s\n",
         bu_median(win_w, ni), bu_min(win_w, ni), bu_max(win_w, ni), bu_median(wake_w, ni),
         bu_median(win_w, ni) < 1.0 ? "met" : "NOT met");
  printf("    60 Hz sleep-only thread %6.3f %% of one core, %.0f wakeups/s (baseline);"
         " world / baseline %.1f\n",
         bu_median(win_t, ni), bu_median(wake_t, ni), bu_median(win_w, ni) / bu_median(win_t, ni));
  printf("    whole process           %6.3f %% (world + baseline thread + this sleeping thread)\n",
         bu_median(win_p, ni));
  printf("    %.1f us of world CPU per 60 Hz tick\n", 1e6 * world_cpu_total / (wall * 60.0));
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
  int nrt = argc > 2 ? atoi(argv[2]) : 20000;
  int npipe = argc > 3 ? atoi(argv[3]) : 200000;
  int idle_s = argc > 4 ? atoi(argv[4]) : 5;
  if (reps < 1 || reps > MAX_REPS || nrt < 2 || npipe < 1 || idle_s < 1 || idle_s > 30)
    bu_die("usage: bench_service [reps <= 100] [round trips] [pipelined] [idle seconds <= 30]");

  bu_init();
  int base = bu_port_range(16);
  printf("ports: %d-%d (service, ping-pong, stream hints)\n", base, base + 15);
  printf("reps=%d round_trips=%d pipelined=%d idle=%ds\n\n", reps, nrt, npipe, idle_s);
  fflush(stdout);

  size_t reqs_len;
  char *reqs = make_requests(npipe, &reqs_len);

  /* A sample answer gives the baseline its reply size. */
  svc_cfg cfg = {.base = base, .fast = 1};
  bu_world bw;
  bu_world_start(&bw, setup_default, started_default, &cfg);
  int fd = bu_connect(cfg.service_port);
  bu_write_all(fd, "0 time now\n", 11);
  bu_reader *r = malloc(sizeof *r);
  if (!r) bu_die("out of memory");
  bu_reader_init(r, fd);
  const char *line;
  size_t llen;
  bu_read_line(r, &line, &llen);
  char suffix[256];
  int slen = snprintf(suffix, sizeof suffix, "%.*s\n", (int)llen - 1, line + 1);
  printf("sample answer: %.*s (%zu bytes with '\\n')\n\n", (int)llen, line, llen + 1);
  close(fd);
  free(r);
  bu_world_stop(&bw);

  bu_pingpong pp;
  bu_pingpong_start(&pp, base + 11, suffix, (size_t)slen, 1);
  int pinning = sysconf(_SC_NPROCESSORS_ONLN) >= 2;

  /* Round trips per second, by series; [k] is repetition k. */
  enum {
    PP,        /* ping-pong, unpinned: the goal's baseline */
    FAST,      /* morsim fast mode, unpinned */
    REAL,      /* morsim real-time mode, unpinned */
    PP_1CPU,   /* ping-pong, both threads on CPU 0 */
    REAL_1CPU, /* morsim real-time, world and client on CPU 0 */
    PP_2CPU,   /* ping-pong, server on CPU 0, client on CPU 1 */
    REAL_2CPU, /* morsim real-time, world on CPU 0, client on CPU 1 */
    FAST_2CPU, /* morsim fast, world on CPU 0, client on CPU 1 */
    SPIN,      /* ping-pong, unpinned, beside a fast world with no client */
    NSERIES
  };
  static const char *const names[NSERIES] = {
      "ping-pong", "fast", "real-time", "ping-pong 1 CPU", "real-time 1 CPU",
      "ping-pong 2 CPUs", "real-time 2 CPUs", "fast 2 CPUs", "ping-pong beside spinning world"};
  static double rt[NSERIES][MAX_REPS];
  double pipe_m[MAX_REPS], pipe_b[MAX_REPS], tpr_fast[MAX_REPS];
  double cpu_pp[MAX_REPS], cpu_real[MAX_REPS];
  int warm = nrt / 20 + 2;
  pthread_t self = pthread_self();

  for (int k = 0; k < reps; k++) {
    /* morsim, fast mode */
    cfg.fast = 1;
    bu_world_start(&bw, setup_default, started_default, &cfg);
    fd = bu_connect(cfg.service_port);
    roundtrips(fd, 0, warm, NULL, 0, NULL);
    rt[FAST][k] = roundtrips(fd, warm, nrt, &tpr_fast[k], 0, NULL);
    close(fd);
    fd = bu_connect(cfg.service_port);
    pipe_m[k] = pipelined(fd, reqs, reqs_len, npipe);
    close(fd);
    if (pinning) {
      bu_pin(bw.th, 0);
      bu_pin(self, 1);
      fd = bu_connect(cfg.service_port);
      roundtrips(fd, 0, warm, NULL, 0, NULL);
      rt[FAST_2CPU][k] = roundtrips(fd, warm, nrt, NULL, 0, NULL);
      close(fd);
      bu_pin(bw.th, -1);
      bu_pin(self, -1);
    }
    /* control: the ping-pong while this fast world spins with no client */
    fd = bu_connect(pp.port);
    roundtrips(fd, 0, warm, NULL, 0, NULL);
    rt[SPIN][k] = roundtrips(fd, warm, nrt, NULL, 0, NULL);
    close(fd);
    bu_world_stop(&bw);

    /* baseline, no world running */
    fd = bu_connect(pp.port);
    roundtrips(fd, 0, warm, NULL, 0, NULL);
    rt[PP][k] = roundtrips(fd, warm, nrt, NULL, pp.th, &cpu_pp[k]);
    close(fd);
    fd = bu_connect(pp.port);
    pipe_b[k] = pipelined(fd, reqs, reqs_len, npipe);
    close(fd);
    for (int cpus = 1; pinning && cpus <= 2; cpus++) {
      bu_pin(pp.th, 0);
      bu_pin(self, cpus - 1);
      fd = bu_connect(pp.port);
      roundtrips(fd, 0, warm, NULL, 0, NULL);
      rt[cpus == 1 ? PP_1CPU : PP_2CPU][k] = roundtrips(fd, warm, nrt, NULL, 0, NULL);
      close(fd);
      bu_pin(pp.th, -1);
      bu_pin(self, -1);
    }

    /* morsim, real-time mode */
    cfg.fast = 0;
    bu_world_start(&bw, setup_default, started_default, &cfg);
    fd = bu_connect(cfg.service_port);
    roundtrips(fd, 0, warm, NULL, 0, NULL);
    rt[REAL][k] = roundtrips(fd, warm, nrt, NULL, bw.th, &cpu_real[k]);
    close(fd);
    for (int cpus = 1; pinning && cpus <= 2; cpus++) {
      bu_pin(bw.th, 0);
      bu_pin(self, cpus - 1);
      fd = bu_connect(cfg.service_port);
      roundtrips(fd, 0, warm, NULL, 0, NULL);
      rt[cpus == 1 ? REAL_1CPU : REAL_2CPU][k] = roundtrips(fd, warm, nrt, NULL, 0, NULL);
      close(fd);
      bu_pin(bw.th, -1);
      bu_pin(self, -1);
    }
    bu_world_stop(&bw);

    printf("rep %d round trips/s:", k);
    for (int i = 0; i < NSERIES; i++)
      if (pinning || (i != PP_1CPU && i != REAL_1CPU && i != PP_2CPU && i != REAL_2CPU && i != FAST_2CPU))
        printf("%s %s %.0f", i ? "," : "", names[i], rt[i][k]);
    printf(" | fast: %.2f ticks per round trip | pipelined req/s: morsim %.0f, ping-pong %.0f\n",
           tpr_fast[k], pipe_m[k], pipe_b[k]);
    fflush(stdout);
  }
  bu_pingpong_stop(&pp);
  free(reqs);

  size_t n = (size_t)reps;
  double ratio[MAX_REPS];
#define RATIO(a, b) ratio_median(rt[a], rt[b], n)
  double r_fast = RATIO(FAST, PP), r_real = RATIO(REAL, PP);
  printf("\n(a) sequential `time now` round trips (%d per series per rep, median of %d reps;"
         " ratios: median of per-rep ratios)\n", nrt, reps);
  printf("    ping-pong baseline      %8.0f /s (%5.1f us)\n", bu_median(rt[PP], n),
         1e6 / bu_median(rt[PP], n));
  printf("    morsim fast mode        %8.0f /s (%5.1f us)  ratio %.2f  goal >= 0.70: %s\n",
         bu_median(rt[FAST], n), 1e6 / bu_median(rt[FAST], n), r_fast,
         r_fast >= 0.7 ? "met" : "NOT met");
  printf("      (%.2f ticks per round trip: an answer waits for the tick in progress)\n",
         bu_median(tpr_fast, n));
  printf("    morsim real-time mode   %8.0f /s (%5.1f us)  ratio %.2f  goal >= 0.70: %s\n",
         bu_median(rt[REAL], n), 1e6 / bu_median(rt[REAL], n), r_real,
         r_real >= 0.7 ? "met" : "NOT met");
  for (int k = 0; k < reps; k++) cpu_pp[k] *= 1e6, cpu_real[k] *= 1e6;
  printf("      server-thread CPU per round trip: world %.1f us, ping-pong thread %.1f us\n",
         bu_median(cpu_real, n), bu_median(cpu_pp, n));
  if (pinning) {
    printf("    pinned, same placement for both (server on CPU 0):\n");
    printf("      client on CPU 0: ping-pong %8.0f /s (%5.1f us), real-time %8.0f /s (%5.1f us),"
           " ratio %.2f\n",
           bu_median(rt[PP_1CPU], n), 1e6 / bu_median(rt[PP_1CPU], n), bu_median(rt[REAL_1CPU], n),
           1e6 / bu_median(rt[REAL_1CPU], n), RATIO(REAL_1CPU, PP_1CPU));
    printf("      client on CPU 1: ping-pong %8.0f /s (%5.1f us), real-time %8.0f /s (%5.1f us),"
           " ratio %.2f; fast %8.0f /s (%5.1f us), ratio %.2f\n",
           bu_median(rt[PP_2CPU], n), 1e6 / bu_median(rt[PP_2CPU], n), bu_median(rt[REAL_2CPU], n),
           1e6 / bu_median(rt[REAL_2CPU], n), RATIO(REAL_2CPU, PP_2CPU), bu_median(rt[FAST_2CPU], n),
           1e6 / bu_median(rt[FAST_2CPU], n), RATIO(FAST_2CPU, PP_2CPU));
  }
  printf("    control: ping-pong beside a fast world spinning with no client %8.0f /s, ratio %.2f\n",
         bu_median(rt[SPIN], n), RATIO(SPIN, PP));
  for (int k = 0; k < reps; k++) ratio[k] = pipe_m[k] / pipe_b[k];
  printf("(b) pipelined `time now`, %d requests on one connection, fast mode (median of %d)\n",
         npipe, reps);
  printf("    morsim                  %10.0f req/s  goal >= 300000: %s\n", bu_median(pipe_m, n),
         bu_median(pipe_m, n) >= 300000 ? "met" : "NOT met");
  printf("    ping-pong (reference)   %10.0f req/s  ratio %.2f\n", bu_median(pipe_b, n),
         bu_median(ratio, n));
  fflush(stdout);

  idle_cpu(&cfg, idle_s);
  return 0;
}
