/* bench_util.h: timing, socket and world-thread helpers shared by the
 * network benchmarks (bench_service, bench_lockstep, bench_fanout).
 *
 * Everything is static inline so that each benchmark stays one program.
 * Include this header first: it asks for the GNU feature set (epoll,
 * accept4, pthread_getcpuclockid) before any system header.
 *
 * Sockets are plain blocking BSD sockets on 127.0.0.1 with TCP_NODELAY and
 * a receive timeout, so that a benchmark that loses a message fails with a
 * message instead of hanging. Listening ports come from bu_port_range(),
 * which probes a free block in 20000-29999 (never 4000, 6000 or 60000+,
 * which a real MORSE or another morsim on the machine may be using).
 *
 * A world under test runs on a thread of its own (bu_world): the thread
 * creates, configures, starts, runs and frees it, so that the world belongs
 * to that thread from birth to death; the main thread only calls
 * morsim_world_stop_async().
 */
#ifndef MORSIM_BENCH_UTIL_H
#define MORSIM_BENCH_UTIL_H

#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "morsim/morsim.h"

/* ------------------------------------------------------------- timing */

static inline double bu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* CPU seconds consumed so far by thread `th` (any thread of this process). */
static inline double bu_thread_cpu(pthread_t th) {
  clockid_t id;
  struct timespec ts;
  if (pthread_getcpuclockid(th, &id) != 0 || clock_gettime(id, &ts) != 0) return -1.0;
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* Voluntary context switches of thread `tid` so far (how often it slept
 * and was woken), or -1. */
static inline long bu_thread_wakeups(pid_t tid) {
  char path[64], line[256];
  snprintf(path, sizeof path, "/proc/self/task/%d/status", (int)tid);
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  long v = -1;
  while (fgets(line, sizeof line, f))
    if (sscanf(line, "voluntary_ctxt_switches: %ld", &v) == 1) break;
  fclose(f);
  return v;
}

/* CPU seconds (user + system) of the whole process. */
static inline double bu_process_cpu(void) {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return (double)ru.ru_utime.tv_sec + (double)ru.ru_utime.tv_usec * 1e-6 +
         (double)ru.ru_stime.tv_sec + (double)ru.ru_stime.tv_usec * 1e-6;
}

static inline int bu_cmp_double_(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The median of v[0..n) (sorts a copy; v is left alone). */
static inline double bu_median(const double *v, size_t n) {
  if (n == 0) return 0.0;
  double tmp[256];
  if (n > sizeof tmp / sizeof tmp[0]) n = sizeof tmp / sizeof tmp[0];
  memcpy(tmp, v, n * sizeof *v);
  qsort(tmp, n, sizeof *tmp, bu_cmp_double_);
  return n % 2 ? tmp[n / 2] : (tmp[n / 2 - 1] + tmp[n / 2]) / 2.0;
}

static inline double bu_min(const double *v, size_t n) {
  double m = n ? v[0] : 0.0;
  for (size_t i = 1; i < n; i++)
    if (v[i] < m) m = v[i];
  return m;
}

static inline double bu_max(const double *v, size_t n) {
  double m = n ? v[0] : 0.0;
  for (size_t i = 1; i < n; i++)
    if (v[i] > m) m = v[i];
  return m;
}

__attribute__((noreturn, format(printf, 1, 2))) static inline void bu_die(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("bench: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
  exit(1);
}

/* Every benchmark's first call: ignores SIGPIPE (a peer that closes first
 * must give EPIPE, not kill the process) and prints nproc and the CPU
 * model, for the record. */
static inline void bu_init(void) {
  signal(SIGPIPE, SIG_IGN);
  char model[256] = "unknown";
  FILE *f = fopen("/proc/cpuinfo", "r");
  if (f) {
    char line[512];
    while (fgets(line, sizeof line, f)) {
      if (strncmp(line, "model name", 10) == 0) {
        const char *p = strchr(line, ':');
        if (p) {
          p++;
          while (*p == ' ' || *p == '\t') p++;
          snprintf(model, sizeof model, "%s", p);
          model[strcspn(model, "\n")] = '\0';
        }
        break;
      }
    }
    fclose(f);
  }
  printf("machine: nproc=%ld, cpu=\"%s\", morsim %s\n", sysconf(_SC_NPROCESSORS_ONLN), model,
         morsim_version_string());
}

/* Pins thread `th` to CPU `cpu`, or lets it run anywhere again (cpu < 0). */
static inline void bu_pin(pthread_t th, int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  for (long i = 0; i < n && i < CPU_SETSIZE; i++)
    if (cpu < 0 || i == cpu) CPU_SET((int)i, &set);
  pthread_setaffinity_np(th, sizeof set, &set);
}

/* Raises the soft RLIMIT_NOFILE to at least `want` (up to the hard limit). */
static inline void bu_raise_nofile(rlim_t want) {
  struct rlimit rl;
  if (getrlimit(RLIMIT_NOFILE, &rl) != 0) return;
  if (rl.rlim_cur >= want) return;
  rl.rlim_cur = want < rl.rlim_max ? want : rl.rlim_max;
  setrlimit(RLIMIT_NOFILE, &rl);
  getrlimit(RLIMIT_NOFILE, &rl);
  if (rl.rlim_cur < want)
    bu_die("RLIMIT_NOFILE is %llu, %llu needed", (unsigned long long)rl.rlim_cur,
           (unsigned long long)want);
}

/* ------------------------------------------------------------ sockets */

#define BU_TIMEOUT_S 10 /* a blocking read that waits longer than this fails */

static inline void bu_sockaddr(struct sockaddr_in *a, int port) {
  memset(a, 0, sizeof *a);
  a->sin_family = AF_INET;
  a->sin_port = htons((uint16_t)port);
  a->sin_addr.s_addr = htonl(INADDR_LOOPBACK);
}

static inline void bu_set_opts(int fd) {
  int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  struct timeval tv = {BU_TIMEOUT_S, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

/* Can a listener bind 127.0.0.1:port right now? */
static inline int bu_port_free(int port) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  struct sockaddr_in a;
  bu_sockaddr(&a, port);
  int ok = bind(fd, (struct sockaddr *)&a, sizeof a) == 0;
  close(fd);
  return ok;
}

/* The first port of `count` consecutive free ports in 20000-29999, starting
 * from a place that depends on the pid (so that two benchmarks started
 * together rarely collide). Binding may still race with another process;
 * morsim then moves on to the next free port and logs it. */
static inline int bu_port_range(int count) {
  int span = 10000 - count;
  if (span <= 0) bu_die("bu_port_range: %d ports asked", count);
  int start = (int)(((unsigned)getpid() * 7919u) % (unsigned)span);
  for (int tries = 0; tries < 200; tries++) {
    int base = 20000 + (start + tries * (count + 17)) % span;
    int ok = 1;
    for (int p = base; ok && p < base + count; p++) ok = bu_port_free(p);
    if (ok) return base;
  }
  bu_die("no block of %d free ports in 20000-29999", count);
}

/* A listening socket on 127.0.0.1:port (port from bu_port_range). */
static inline int bu_listen(int port) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) bu_die("socket: %s", strerror(errno));
  int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  struct sockaddr_in a;
  bu_sockaddr(&a, port);
  if (bind(fd, (struct sockaddr *)&a, sizeof a) != 0) bu_die("bind %d: %s", port, strerror(errno));
  if (listen(fd, 1024) != 0) bu_die("listen: %s", strerror(errno));
  return fd;
}

static inline int bu_accept(int lfd) {
  int fd = accept(lfd, NULL, NULL);
  if (fd < 0) bu_die("accept: %s", strerror(errno));
  bu_set_opts(fd);
  return fd;
}

/* A connected blocking socket to 127.0.0.1:port (retries briefly while the
 * listener is not there yet). */
static inline int bu_connect(int port) {
  for (int attempt = 0; attempt < 200; attempt++) {
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0) bu_die("socket: %s", strerror(errno));
    struct sockaddr_in a;
    bu_sockaddr(&a, port);
    if (connect(fd, (struct sockaddr *)&a, sizeof a) == 0) {
      bu_set_opts(fd);
      return fd;
    }
    int e = errno;
    close(fd);
    if (e != ECONNREFUSED && e != EAGAIN) bu_die("connect %d: %s", port, strerror(e));
    usleep(10000);
  }
  bu_die("connect %d: refused for 2 s", port);
}

static inline void bu_write_all(int fd, const void *data, size_t len) {
  const char *p = data;
  while (len) {
    ssize_t n = write(fd, p, len);
    if (n < 0) {
      if (errno == EINTR) continue;
      bu_die("write: %s", strerror(errno));
    }
    p += n;
    len -= (size_t)n;
  }
}

/* A buffered line reader over a blocking socket. */
typedef struct bu_reader {
  int fd;
  size_t start, end;
  char buf[65536];
} bu_reader;

static inline void bu_reader_init(bu_reader *r, int fd) {
  r->fd = fd;
  r->start = r->end = 0;
}

/* The next line (without '\n') at *line / *len, valid until the next call.
 * Dies on EOF, error or timeout: a benchmark must not silently lose data. */
static inline void bu_read_line(bu_reader *r, const char **line, size_t *len) {
  for (;;) {
    char *nl = r->end > r->start ? memchr(r->buf + r->start, '\n', r->end - r->start) : NULL;
    if (nl) {
      *line = r->buf + r->start;
      *len = (size_t)(nl - (r->buf + r->start));
      r->start = (size_t)(nl - r->buf) + 1;
      return;
    }
    if (r->start > 0) {
      memmove(r->buf, r->buf + r->start, r->end - r->start);
      r->end -= r->start;
      r->start = 0;
    }
    if (r->end == sizeof r->buf) bu_die("line over %zu bytes", sizeof r->buf);
    ssize_t n = read(r->fd, r->buf + r->end, sizeof r->buf - r->end);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) bu_die("read: %s", errno == EAGAIN ? "timed out" : strerror(errno));
    if (n == 0) bu_die("read: connection closed");
    r->end += (size_t)n;
  }
}

/* The world's simulated seconds through `time now` on service connection
 * fd (read through r); dies on any other answer. */
static inline double bu_sim_time(int fd, bu_reader *r) {
  bu_write_all(fd, "t time now\n", 11);
  const char *line;
  size_t len;
  bu_read_line(r, &line, &len);
  if (len < 10 || memcmp(line, "t SUCCESS ", 10) != 0) bu_die("time now: %.*s", (int)len, line);
  char num[64];
  size_t nl = len - 10 < sizeof num - 1 ? len - 10 : sizeof num - 1;
  memcpy(num, line + 10, nl);
  num[nl] = '\0';
  return strtod(num, NULL);
}

/* Counts '\n' in data[0..len). */
static inline size_t bu_count_lines(const char *data, size_t len) {
  size_t n = 0;
  const char *p = data, *end = data + len;
  while ((p = memchr(p, '\n', (size_t)(end - p))) != NULL) {
    n++;
    p++;
  }
  return n;
}

/* ------------------------------------------------------ stream readers */

/* Watches fd for reading in epfd, as index k (bu_read_streams' fds[k]). */
static inline void bu_epoll_add(int epfd, int fd, int k) {
  struct epoll_event ev = {.events = EPOLLIN, .data.u32 = (uint32_t)k};
  if (epoll_ctl(epfd, EPOLL_CTL_ADD, fd, &ev) != 0) bu_die("epoll_ctl: %s", strerror(errno));
}

/* What a stream reader does with one read: `lines` whole lines on fds[k]. */
typedef void (*bu_lines_fn)(void *ud, int k, unsigned long long lines);

/* A stream reader thread's loop (bench_fanout, bench_streams): until *stop,
 * reads whatever is ready on the fds watched in epfd (bu_epoll_add) into
 * buf and hands each read's line count to got; a socket closed under it
 * (the end of a run) leaves the set. */
static inline void bu_read_streams(int epfd, const int *fds, const volatile int *stop, char *buf,
                                   size_t cap, bu_lines_fn got, void *ud) {
  struct epoll_event ev[256];
  while (!__atomic_load_n(stop, __ATOMIC_RELAXED)) {
    int n = epoll_wait(epfd, ev, 256, 50);
    for (int i = 0; i < n; i++) {
      int k = (int)ev[i].data.u32;
      ssize_t got_bytes = read(fds[k], buf, cap);
      if (got_bytes <= 0) {
        if (got_bytes < 0 && (errno == EINTR || errno == EAGAIN)) continue;
        epoll_ctl(epfd, EPOLL_CTL_DEL, fds[k], NULL);
        continue;
      }
      got(ud, k, bu_count_lines(buf, (size_t)got_bytes));
    }
  }
}

/* ---------------------------------------------------- ping-pong server */

/* The plain TCP baseline: a thread with blocking sockets that accepts one
 * connection at a time and, for every '\n' it reads, writes `reply`
 * (prefixed with the request's first word when echo_id is set, as a
 * service answer echoes the request id). All replies owed for one read go
 * out in one write, as morsim answers one read's requests in one write. */
typedef struct bu_pingpong {
  int lfd, port;
  int echo_id;
  char reply[512];
  size_t reply_len;
  pthread_t th;
} bu_pingpong;

static inline void *bu_pingpong_main_(void *arg) {
  bu_pingpong *pp = arg;
  size_t cap = 1 << 20;
  char *in = malloc(65536), *out = malloc(cap);
  if (!in || !out) bu_die("out of memory");
  for (;;) {
    int fd = accept(pp->lfd, NULL, NULL);
    if (fd < 0) break; /* the listener was shut down */
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    size_t have = 0; /* bytes of an incomplete line kept at the front of `in` */
    for (;;) {
      ssize_t n = read(fd, in + have, 65536 - have);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      have += (size_t)n;
      size_t olen = 0, pos = 0;
      char *nl;
      while ((nl = memchr(in + pos, '\n', have - pos)) != NULL) {
        size_t line_len = (size_t)(nl - (in + pos));
        size_t id_len = 0;
        if (pp->echo_id) {
          const char *sp = memchr(in + pos, ' ', line_len);
          id_len = sp ? (size_t)(sp - (in + pos)) : line_len;
        }
        if (olen + id_len + pp->reply_len > cap) {
          bu_write_all(fd, out, olen);
          olen = 0;
        }
        memcpy(out + olen, in + pos, id_len);
        memcpy(out + olen + id_len, pp->reply, pp->reply_len);
        olen += id_len + pp->reply_len;
        pos = (size_t)(nl - in) + 1;
      }
      if (olen) bu_write_all(fd, out, olen);
      memmove(in, in + pos, have - pos);
      have -= pos;
    }
    close(fd);
  }
  free(in);
  free(out);
  return NULL;
}

/* Starts the ping-pong thread on `port`; `reply` is what follows the
 * echoed id (or the whole reply without echo_id), '\n' included. */
static inline void bu_pingpong_start(bu_pingpong *pp, int port, const char *reply,
                                     size_t reply_len, int echo_id) {
  memset(pp, 0, sizeof *pp);
  if (reply_len > sizeof pp->reply) bu_die("ping-pong reply too long");
  memcpy(pp->reply, reply, reply_len);
  pp->reply_len = reply_len;
  pp->echo_id = echo_id;
  pp->port = port;
  pp->lfd = bu_listen(port);
  if (pthread_create(&pp->th, NULL, bu_pingpong_main_, pp) != 0) bu_die("pthread_create");
}

static inline void bu_pingpong_stop(bu_pingpong *pp) {
  shutdown(pp->lfd, SHUT_RDWR); /* wakes the accept() */
  pthread_join(pp->th, NULL);
  close(pp->lfd);
}

/* --------------------------------------------------------- world thread */

/* A world on a thread of its own. `setup` configures the new world (before
 * morsim_world_start); `started`, if set, runs on the world thread right
 * after start (to read bound ports). Both return 0 or a negative error. */
typedef struct bu_world {
  int (*setup)(morsim_world *w, void *ud);
  int (*started)(morsim_world *w, void *ud);
  void *ud;
  morsim_world *w; /* only for morsim_world_stop_async from other threads */
  pthread_t th;
  pid_t tid;       /* the world thread's kernel id, for /proc/self/task/<tid> */
  pthread_mutex_t mu;
  pthread_cond_t cv;
  int state; /* 0 starting, 1 running, -1 failed */
  int rc;
  char errmsg[512];
  /* after the run, read by the main thread once joined */
  uint64_t ticks;
  double run_s; /* wall seconds inside morsim_world_run */
  int run_rc;
} bu_world;

static inline void bu_world_signal_(bu_world *bw, int state) {
  pthread_mutex_lock(&bw->mu);
  bw->state = state;
  pthread_cond_broadcast(&bw->cv);
  pthread_mutex_unlock(&bw->mu);
}

static inline void *bu_world_main_(void *arg) {
  bu_world *bw = arg;
  bw->tid = gettid();
  morsim_world *w = NULL;
  int rc = morsim_world_new(&w);
  if (rc == 0) rc = morsim_world_set_log_level(w, MORSIM_LOG_WARNING);
  if (rc == 0) rc = bw->setup(w, bw->ud);
  if (rc == 0) rc = morsim_world_start(w);
  if (rc == 0 && bw->started) rc = bw->started(w, bw->ud);
  if (rc != 0) {
    bw->rc = rc;
    snprintf(bw->errmsg, sizeof bw->errmsg, "%s: %s", morsim_strerror(rc),
             w ? morsim_world_errmsg(w) : "");
    morsim_world_free(w);
    bu_world_signal_(bw, -1);
    return NULL;
  }
  bw->w = w;
  bu_world_signal_(bw, 1);
  double t0 = bu_now();
  bw->run_rc = morsim_world_run(w);
  bw->run_s = bu_now() - t0;
  bw->ticks = morsim_world_tick_count(w);
  morsim_world_free(w);
  return NULL;
}

/* Starts the world thread and waits until the world's ports are bound. */
static inline void bu_world_start(bu_world *bw, int (*setup)(morsim_world *, void *),
                                   int (*started)(morsim_world *, void *), void *ud) {
  memset(bw, 0, sizeof *bw);
  bw->setup = setup;
  bw->started = started;
  bw->ud = ud;
  pthread_mutex_init(&bw->mu, NULL);
  pthread_cond_init(&bw->cv, NULL);
  if (pthread_create(&bw->th, NULL, bu_world_main_, bw) != 0) bu_die("pthread_create");
  pthread_mutex_lock(&bw->mu);
  while (bw->state == 0) pthread_cond_wait(&bw->cv, &bw->mu);
  int state = bw->state;
  pthread_mutex_unlock(&bw->mu);
  if (state < 0) {
    pthread_join(bw->th, NULL);
    bu_die("world: %s", bw->errmsg);
  }
}

/* Stops the world (from any thread), waits for its thread; bw->ticks and
 * bw->run_s then hold the ticks it ran and the wall time it ran for. */
static inline void bu_world_stop(bu_world *bw) {
  morsim_world_stop_async(bw->w);
  pthread_join(bw->th, NULL);
  pthread_mutex_destroy(&bw->mu);
  pthread_cond_destroy(&bw->cv);
  if (bw->run_rc != 0) bu_die("morsim_world_run returned %d", bw->run_rc);
}

#endif
