/* bench/scale: morsim at scale (issue 13, "Benchmark" and "Start-up and
 * memory at scale").
 *
 * Each row builds N ATRVs, each with a Pose (60 Hz) and a MotionVW, from a
 * generated scene document (robots on a 1.5 m grid in the `empty`
 * environment, its infinite plane; MotionVW driven by its set_speed service
 * at v 0.5 m/s, w 0.2 rad/s, so every robot drives the same circle and the
 * grid moves as one), and runs the world's own loop unthrottled (fixed
 * 1/60 s steps as fast as the CPU allows) on a thread of its own, in a
 * child process of its own (so that every row's memory starts clean):
 *   - "dynamic": ODE rigid bodies (the library's default);
 *   - "kinematic": the same scene with `"kinematic": true` on every robot
 *     (the kinematic ground mode); a library without it refuses the key
 *     and the row prints "n/a (mode not built)";
 *   - "streams": a TCP reader connected to every Pose stream (MORSE's one
 *     port per component), all drained by one epoll thread of this process;
 *   - "fleet" (the kinematic mode's largest N): every robot in one fleet
 *     (doc/fleet-streams.md), its sensor stream swarm.pose read by one
 *     reader, every MotionVW driven by one line of its command stream
 *     swarm.motion instead of set_speed; the Poses every tick or at a
 *     lower frequency (--fleet-hz), and the lines the reader got per
 *     simulated second said, so that a row whose reader lost lines shows.
 * Figures, over a window of `seconds` wall seconds after a warm-up:
 *   - simulated seconds per wall second, and per CPU second of the server
 *     (every thread of the process but this program's own reader and main
 *     threads);
 *   - microseconds per robot per tick: physics (ODE's step, collision
 *     included), components (actuators' and sensors' ticks) and network
 *     (the rest of the server's CPU: encoding and handing over stream
 *     lines, the loop, the sockets; with no reader it is the loop's own
 *     overhead). Physics and components come from the world's opt-in
 *     phase accounting (morsim__stats.phases: monotonic time around the
 *     phases of morsim__world_tick on a thread that never sleeps), network
 *     is the server's CPU less those two;
 *   - resident memory per robot: /proc/self/statm before the scene's
 *     text is made and after morsim_world_start (bodies built, ports bound,
 *     the text freed),
 *     after malloc_trim(0), divided by N.
 * Start-up: morsim-server started on a scene file of N robots (Pose and
 * MotionVW, no streams), the time from fork to the first answer to
 * `simulation list_robots` on its service port.
 *
 * Usage:
 *   scale [--robots 100,1000,10000] [--kinematic-robots 100000] [--seconds 5]
 *         [--modes dynamic,kinematic] [--no-streams-rows] [--fleet-hz 0,6]
 *         [--startup 10000] [--server PATH] [--json FILE]
 * The table goes to stdout; with --json every row is also written to FILE
 * as one JSON object per line (run.sh joins them with the peers'). */
#include "../bench_util.h"

#include <fcntl.h>
#include <malloc.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "world/world.h"

#define TICK_HZ 60

/* ------------------------------------------------------------ helpers */

static long rss_bytes(void) {
  FILE *f = fopen("/proc/self/statm", "r");
  long size = 0, res = 0;
  if (!f) return -1;
  if (fscanf(f, "%ld %ld", &size, &res) != 2) res = -1;
  fclose(f);
  return res < 0 ? -1 : res * sysconf(_SC_PAGESIZE);
}

static double loadavg1(void) {
  double l = -1;
  FILE *f = fopen("/proc/loadavg", "r");
  if (f) {
    if (fscanf(f, "%lf", &l) != 1) l = -1;
    fclose(f);
  }
  return l;
}

/* A growing string. */
typedef struct {
  char *s;
  size_t len, cap;
} sbuf;

__attribute__((format(printf, 2, 3))) static void sb_printf(sbuf *b, const char *fmt, ...) {
  for (;;) {
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(b->s ? b->s + b->len : NULL, b->s ? b->cap - b->len : 0, fmt, ap);
    va_end(ap);
    if (n < 0) bu_die("vsnprintf");
    if (b->s && b->len + (size_t)n < b->cap) {
      b->len += (size_t)n;
      return;
    }
    size_t cap = b->cap ? b->cap * 2 : 4096;
    while (cap < b->len + (size_t)n + 1) cap *= 2;
    char *s = realloc(b->s, cap);
    if (!s) bu_die("out of memory");
    b->s = s;
    b->cap = cap;
  }
}

/* The scene: n ATRVs on a 1.5 m grid, each with a Pose (streamed from
 * port_base + i when port_base > 0) and a MotionVW with its services.
 * fleet_port > 0: every robot is in the fleet `swarm` (doc/fleet-streams.md),
 * its sensor stream swarm.pose on fleet_port and its command stream
 * swarm.motion on fleet_port + 1, the Poses at pose_hz (0: every tick). */
static char *make_scene(int n, int kinematic, int port_base, int realtime, int fleet_port, double pose_hz) {
  sbuf b = {0};
  sb_printf(&b,
            "{\"morsim_scene\": 1, \"environment\": {\"name\": \"empty\", \"tick_rate\": %d, "
            "\"time_strategy\": \"%s\"}, \"robots\": [",
            TICK_HZ, realtime ? "realtime" : "unthrottled");
  int side = 1;
  while (side * side < n) side++;
  for (int i = 0; i < n; i++) {
    sb_printf(&b, "%s{\"name\": \"r%d\", \"type\": \"ATRV\", \"pose\": [%.2f, %.2f, 0.1, 0, 0, 0]%s, "
                  "\"components\": [{\"name\": \"r%d.pose\", \"type\": \"Pose\"",
              i ? ", " : "", i, (i % side) * 1.5, (i / side) * 1.5,
              kinematic ? ", \"kinematic\": true" : "", i);
    if (port_base > 0) sb_printf(&b, ", \"stream\": {\"port\": %d}", port_base + i);
    if (pose_hz > 0) sb_printf(&b, ", \"frequency\": %g", pose_hz);
    sb_printf(&b, "}, {\"name\": \"r%d.motion\", \"type\": \"MotionVW\", \"services\": true}]}", i);
  }
  sb_printf(&b, "]");
  if (fleet_port > 0)
    sb_printf(&b, ", \"fleets\": [{\"name\": \"swarm\", \"robots\": \"*\", \"sensor\": \"pose\", "
                  "\"actuator\": \"motion\", \"sensor_port\": %d, \"actuator_port\": %d}]",
              fleet_port, fleet_port + 1);
  sb_printf(&b, "}");
  return b.s;
}

/* ---------------------------------------------------------- one row */

/* What a row's robots stream: nothing, every Pose on its own port (MORSE's
 * way), or one fleet of them all (driven over its command stream too). */
enum { STREAMS_NONE, STREAMS_EVERY_POSE, STREAMS_FLEET };

typedef struct {
  int n, kinematic, streams;
  double seconds;
  double pose_hz;        /* STREAMS_FLEET: the Poses' frequency (0: every tick) */
  int fleet_sensor, fleet_command; /* STREAMS_FLEET: the fleet's bound ports */
  /* filled in */
  int ok;
  char why[300];
  double build_s;        /* morsim_world_load_scene + morsim_world_start */
  long rss0, rss1, rss2; /* before the scene, built, after the window */
  int *ports;
  char *scene;
} row_cfg;

static int row_setup(morsim_world *w, void *ud) {
  row_cfg *c = ud;
  morsim_world_set_service_port(w, 0);
  morsim_world_set_max_connections(w, c->n + 64);
  double t0 = bu_now();
  int rc = morsim_world_load_scene(w, c->scene, strlen(c->scene));
  if (rc != 0) {
    snprintf(c->why, sizeof c->why, "%s", morsim_world_errmsg(w));
    return rc;
  }
  w->stats.phases = 1;
  c->build_s = -t0; /* completed in row_started */
  return 0;
}

/* A fleet stream's bound port, through the get_stream_port service. */
static int fleet_port(morsim_world *w, const char *stream) {
  char line[128], answer[256];
  snprintf(line, sizeof line, "p simulation get_stream_port [\"%s\"]", stream);
  if (morsim_world_request(w, line, strlen(line), answer, sizeof answer) < 0 ||
      strncmp(answer, "p SUCCESS ", 10) != 0)
    return -1;
  return atoi(answer + 10);
}

static int row_started(morsim_world *w, void *ud) {
  row_cfg *c = ud;
  c->build_s += bu_now();
  free(c->scene);
  c->scene = NULL;
  malloc_trim(0);
  c->rss1 = rss_bytes();
  if (c->streams == STREAMS_FLEET) { /* driven over the fleet's command stream (run_row) */
    c->fleet_sensor = fleet_port(w, "swarm.pose");
    c->fleet_command = fleet_port(w, "swarm.motion");
    if (c->fleet_sensor <= 0 || c->fleet_command <= 0) {
      snprintf(c->why, sizeof c->why, "the fleet's streams have no ports");
      return MORSIM_EINVAL;
    }
    return 0;
  }
  for (int i = 0; i < c->n; i++) {
    char line[128], answer[256];
    snprintf(line, sizeof line, "%d r%d.motion set_speed [0.5, 0.2]", i, i);
    if (morsim_world_request(w, line, strlen(line), answer, sizeof answer) < 0 ||
        !strstr(answer, "SUCCESS")) {
      snprintf(c->why, sizeof c->why, "set_speed: %s", answer);
      return MORSIM_EINVAL;
    }
    if (c->streams == STREAMS_EVERY_POSE) {
      char name[64];
      snprintf(name, sizeof name, "r%d.pose", i);
      c->ports[i] = morsim_world_stream_port(w, name);
    }
  }
  return 0;
}

/* The readers: one epoll thread draining every Pose stream. */
typedef struct {
  int *fds, n, ep, stop;
  uint64_t bytes, lines;
  pthread_t th;
} readers;

static void *readers_main(void *arg) {
  readers *r = arg;
  static char buf[1 << 16];
  struct epoll_event ev[256];
  while (!__atomic_load_n(&r->stop, __ATOMIC_RELAXED)) {
    int k = epoll_wait(r->ep, ev, 256, 50);
    for (int i = 0; i < k; i++) {
      ssize_t got = read(ev[i].data.fd, buf, sizeof buf);
      if (got > 0) {
        __atomic_fetch_add(&r->bytes, (uint64_t)got, __ATOMIC_RELAXED);
        __atomic_fetch_add(&r->lines, bu_count_lines(buf, (size_t)got), __ATOMIC_RELAXED);
      } else if (got == 0) {
        epoll_ctl(r->ep, EPOLL_CTL_DEL, ev[i].data.fd, NULL);
      }
    }
  }
  return NULL;
}

typedef struct {
  uint64_t ticks, phase[3];
  double wall, world, others, readers;
} snap;

/* The world's tick count, phase totals and its thread's CPU at the end of
 * the last tick, read consistently (morsim__stats' seqlock); the CPU of
 * every other server thread (the process's less the world thread's, the
 * readers' and this one's) as of now. */
static void take(snap *s, bu_world *bw, readers *rd) {
  morsim__stats *st = &bw->w->stats;
  uint64_t cpu_ns;
  for (;;) {
    uint64_t s1 = __atomic_load_n(&st->phase_seq, __ATOMIC_ACQUIRE);
    if (s1 & 1) continue;
    for (int i = 0; i < 3; i++) s->phase[i] = __atomic_load_n(&st->phase_ns[i], __ATOMIC_RELAXED);
    s->ticks = __atomic_load_n(&st->phase_tick, __ATOMIC_RELAXED);
    cpu_ns = __atomic_load_n(&st->phase_cpu_ns, __ATOMIC_RELAXED);
    __atomic_thread_fence(__ATOMIC_ACQUIRE);
    if (__atomic_load_n(&st->phase_seq, __ATOMIC_RELAXED) == s1) break;
  }
  s->wall = bu_now();
  s->world = (double)cpu_ns * 1e-9;
  s->readers = rd ? bu_thread_cpu(rd->th) : 0.0;
  s->others = bu_process_cpu() - bu_thread_cpu(bw->th) - s->readers - bu_thread_cpu(pthread_self());
}

/* Runs one row in this (child) process; writes its JSON to `out`. */
static void run_row(row_cfg *c, FILE *out) {
  int port_base = 0, fleet_base = 0;
  readers rd = {0};
  if (c->streams == STREAMS_EVERY_POSE) {
    bu_raise_nofile((rlim_t)c->n * 3 + 256);
    port_base = bu_port_range(c->n);
    c->ports = calloc((size_t)c->n, sizeof *c->ports);
  } else if (c->streams == STREAMS_FLEET) {
    fleet_base = bu_port_range(2);
  }
  /* Before the scene's text (about 215 B a robot, freed once started):
   * measured after it, the text's pages would be taken off the world's. */
  c->rss0 = rss_bytes();
  c->scene = make_scene(c->n, c->kinematic, port_base, 0, fleet_base, c->pose_hz);
  bu_world bw;
  memset(&bw, 0, sizeof bw);
  bw.setup = row_setup;
  bw.started = row_started;
  bw.ud = c;
  pthread_mutex_init(&bw.mu, NULL);
  pthread_cond_init(&bw.cv, NULL);
  if (pthread_create(&bw.th, NULL, bu_world_main_, &bw) != 0) bu_die("pthread_create");
  pthread_mutex_lock(&bw.mu);
  while (bw.state == 0) pthread_cond_wait(&bw.cv, &bw.mu);
  int state = bw.state;
  pthread_mutex_unlock(&bw.mu);
  if (state < 0) {
    pthread_join(bw.th, NULL);
    const char *msg = c->why[0] ? c->why : bw.errmsg;
    int unbuilt = c->kinematic && strstr(msg, "kinematic");
    fprintf(out, "{\"n\": %d, \"kinematic\": %d, \"streams\": %d, \"pose_hz\": %g, \"ok\": 0, \"why\": \"%s\"}\n",
            c->n, c->kinematic, c->streams, c->pose_hz, unbuilt ? "n/a (mode not built)" : "failed");
    if (!unbuilt) fprintf(stderr, "scale: row failed: %s\n", msg);
    return;
  }
  int command_fd = -1;
  if (c->streams) {
    rd.n = c->streams == STREAMS_FLEET ? 1 : c->n;
    rd.fds = calloc((size_t)rd.n, sizeof *rd.fds);
    rd.ep = epoll_create1(0);
    for (int i = 0; i < rd.n; i++) {
      rd.fds[i] = bu_connect(c->streams == STREAMS_FLEET ? c->fleet_sensor : c->ports[i]);
      struct epoll_event ev = {.events = EPOLLIN, .data.fd = rd.fds[i]};
      epoll_ctl(rd.ep, EPOLL_CTL_ADD, rd.fds[i], &ev);
    }
    if (pthread_create(&rd.th, NULL, readers_main, &rd) != 0) bu_die("pthread_create");
  }
  if (c->streams == STREAMS_FLEET) {
    /* Every robot's command in one line of the fleet's command stream (the
     * same speeds set_speed gives the other rows), sent once: MotionVW
     * keeps a command until the next. */
    sbuf cmd = {0};
    for (int i = 0; i < c->n; i++) sb_printf(&cmd, "%s\"r%d\": {\"v\": 0.5, \"w\": 0.2}", i ? ", " : "{", i);
    sb_printf(&cmd, "}\n");
    command_fd = bu_connect(c->fleet_command);
    bu_write_all(command_fd, cmd.s, cmd.len);
    free(cmd.s);
  }
  /* Warm-up: every reader served at least once, 30 ticks at least. */
  uint64_t t_start = __atomic_load_n(&bw.w->ticks, __ATOMIC_RELAXED);
  double warm_end = bu_now() + 30.0;
  while (bu_now() < warm_end) {
    uint64_t t = __atomic_load_n(&bw.w->ticks, __ATOMIC_RELAXED);
    if (t >= t_start + 30 && (!c->streams || __atomic_load_n(&rd.lines, __ATOMIC_RELAXED) >= (uint64_t)rd.n)) break;
    usleep(20000);
  }
  snap a, b;
  uint64_t lines0 = __atomic_load_n(&rd.lines, __ATOMIC_RELAXED);
  uint64_t bytes0 = __atomic_load_n(&rd.bytes, __ATOMIC_RELAXED);
  take(&a, &bw, c->streams ? &rd : NULL);
  /* At least `seconds` and at least 20 ticks. */
  double until = a.wall + c->seconds;
  for (;;) {
    usleep(50000);
    if (bu_now() >= until && __atomic_load_n(&bw.w->ticks, __ATOMIC_RELAXED) >= a.ticks + 20) break;
  }
  take(&b, &bw, c->streams ? &rd : NULL);
  malloc_trim(0);
  c->rss2 = rss_bytes();
  uint64_t lines = __atomic_load_n(&rd.lines, __ATOMIC_RELAXED) - lines0;
  uint64_t bytes1 = __atomic_load_n(&rd.bytes, __ATOMIC_RELAXED);
  bu_world_stop(&bw);
  if (c->streams) {
    __atomic_store_n(&rd.stop, 1, __ATOMIC_RELAXED);
    pthread_join(rd.th, NULL);
    for (int i = 0; i < rd.n; i++) close(rd.fds[i]);
    close(rd.ep);
  }
  if (command_fd >= 0) close(command_fd);
  double ticks = (double)(b.ticks - a.ticks), wall = b.wall - a.wall;
  double server_cpu = (b.world - a.world) + (b.others - a.others);
  double sim = ticks / TICK_HZ;
  double per = 1e6 / (ticks * c->n); /* s -> us per robot per tick */
  double phys = (double)(b.phase[MORSIM__PHASE_PHYSICS] - a.phase[MORSIM__PHASE_PHYSICS]) * 1e-9;
  double comp = (double)(b.phase[MORSIM__PHASE_COMPONENTS] - a.phase[MORSIM__PHASE_COMPONENTS]) * 1e-9;
  double strm = (double)(b.phase[MORSIM__PHASE_STREAMS] - a.phase[MORSIM__PHASE_STREAMS]) * 1e-9;
  fprintf(out,
          "{\"n\": %d, \"kinematic\": %d, \"streams\": %d, \"pose_hz\": %g, \"ok\": 1, \"ticks\": %.0f, "
          "\"wall_s\": %.3f, \"server_cpu_s\": %.3f, \"world_thread_cpu_s\": %.3f, "
          "\"reader_cpu_s\": %.3f, \"sim_per_wall\": %.3f, \"sim_per_cpu\": %.3f, "
          "\"us_physics\": %.3f, \"us_components\": %.3f, \"us_network\": %.3f, "
          "\"us_stream_lines\": %.3f, \"us_total\": %.3f, \"lines_read\": %llu, "
          "\"lines_per_sim_s\": %.2f, \"bytes_per_line\": %.0f, "
          "\"rss_per_robot\": %.0f, \"rss_run_per_robot\": %.0f, \"build_s\": %.3f, \"load\": %.2f}\n",
          c->n, c->kinematic, c->streams, c->pose_hz, ticks, wall, server_cpu, b.world - a.world,
          b.readers - a.readers, sim / wall, sim / server_cpu, phys * per, comp * per,
          (server_cpu - phys - comp) * per, strm * per, server_cpu * per,
          (unsigned long long)lines, lines / sim, lines ? (double)(bytes1 - bytes0) / (double)lines : 0.0,
          (double)(c->rss1 - c->rss0) / c->n,
          (double)(c->rss2 - c->rss0) / c->n, c->build_s, loadavg1());
}

/* Forks, runs the row in the child, returns its JSON line (malloc'd). */
static char *row_in_child(int n, int kinematic, int streams, double pose_hz, double seconds) {
  row_cfg c;
  memset(&c, 0, sizeof c);
  c.n = n;
  c.kinematic = kinematic;
  c.streams = streams;
  c.pose_hz = pose_hz;
  c.seconds = seconds;
  if (getenv("SCALE_NO_FORK")) { /* in this process (for a debugger or perf) */
    char *text = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&text, &len);
    run_row(&c, out);
    fclose(out);
    return text;
  }
  int fd[2];
  if (pipe(fd) != 0) bu_die("pipe");
  fflush(stdout);
  pid_t pid = fork();
  if (pid < 0) bu_die("fork");
  if (pid == 0) {
    close(fd[0]);
    FILE *out = fdopen(fd[1], "w");
    run_row(&c, out);
    fclose(out);
    _exit(0);
  }
  close(fd[1]);
  sbuf b = {0};
  sb_printf(&b, "%s", "");
  char chunk[4096];
  ssize_t got;
  while ((got = read(fd[0], chunk, sizeof chunk)) > 0) sb_printf(&b, "%.*s", (int)got, chunk);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (b.len == 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    b.len = 0;
    sb_printf(&b,
              "{\"n\": %d, \"kinematic\": %d, \"streams\": %d, \"pose_hz\": %g, \"ok\": 0, "
              "\"why\": \"failed (child status %d)\"}\n",
              n, kinematic, streams, pose_hz, status);
  }
  return b.s;
}

/* A number from a flat JSON line (ours), or NAN. */
static double jnum(const char *j, const char *key) {
  char pat[64];
  snprintf(pat, sizeof pat, "\"%s\": ", key);
  const char *p = strstr(j, pat);
  return p ? strtod(p + strlen(pat), NULL) : NAN;
}

static void jstr(const char *j, const char *key, char *out, size_t cap) {
  char pat[64];
  snprintf(pat, sizeof pat, "\"%s\": \"", key);
  const char *p = strstr(j, pat);
  out[0] = '\0';
  if (!p) return;
  p += strlen(pat);
  const char *e = strchr(p, '"');
  snprintf(out, cap, "%.*s", e ? (int)(e - p) : 0, p);
}

static void print_row(const char *j) {
  int n = (int)jnum(j, "n"), kin = (int)jnum(j, "kinematic"), st = (int)jnum(j, "streams");
  char what[96];
  if (st == STREAMS_FLEET) {
    double hz = jnum(j, "pose_hz");
    if (hz > 0) snprintf(what, sizeof what, "one fleet (Poses at %g Hz) and its commands", hz);
    else snprintf(what, sizeof what, "one fleet (Poses every tick) and its commands");
  } else {
    snprintf(what, sizeof what, "%s", st ? "every Pose" : "none");
  }
  printf("| %d | %s | %s | ", n, kin ? "kinematic" : "dynamic", what);
  if (jnum(j, "ok") != 1) {
    char why[200];
    jstr(j, "why", why, sizeof why);
    printf("%s | | | | | | | |\n", why);
    return;
  }
  if (st == STREAMS_FLEET) /* what the reader got: were the lines delivered? */
    printf("%.2f (%.1f lines of %.1f MB per sim s read) | ", jnum(j, "sim_per_wall"), jnum(j, "lines_per_sim_s"),
           jnum(j, "bytes_per_line") * 1e-6);
  else
    printf("%.2f | ", jnum(j, "sim_per_wall"));
  printf("%.2f | %.2f | %.2f | %.2f | %.2f | %.0f / %.0f | %.2f |\n",
         jnum(j, "sim_per_cpu"), jnum(j, "us_physics"), jnum(j, "us_components"),
         jnum(j, "us_network"), jnum(j, "us_total"), jnum(j, "rss_per_robot"),
         jnum(j, "rss_run_per_robot"), jnum(j, "load"));
  fflush(stdout);
}

/* ------------------------------------------------------------ start-up */

/* One start: seconds from fork to the port accepting a connection
 * (*bound) and to the answer; the robots listed and the server's RSS. */
static double startup_once(const char *server, const char *path, int *listed, long *rss,
                           double *bound) {
  int port = bu_port_range(1);
  char port_s[16];
  snprintf(port_s, sizeof port_s, "%d", port);
  static char answer[1 << 20];
  answer[0] = '\0';
  double t0 = bu_now();
  pid_t pid = fork();
  if (pid < 0) bu_die("fork");
  if (pid == 0) {
    int dn = open("/dev/null", O_WRONLY);
    if (dn >= 0) dup2(dn, 2);
    execl(server, server, "--scene", path, "--port", port_s, "--log-level", "warning", (char *)NULL);
    _exit(127);
  }
  double took = -1;
  *bound = -1;
  while (bu_now() - t0 < 60) {
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a;
    bu_sockaddr(&a, port);
    if (fd >= 0 && connect(fd, (struct sockaddr *)&a, sizeof a) == 0) {
      *bound = bu_now() - t0;
      bu_set_opts(fd);
      static const char req[] = "1 simulation list_robots\n";
      bu_write_all(fd, req, sizeof req - 1);
      size_t len = 0;
      while (len + 1 < sizeof answer) {
        ssize_t got = read(fd, answer + len, sizeof answer - 1 - len);
        if (got <= 0) break;
        len += (size_t)got;
        if (memchr(answer, '\n', len)) break;
      }
      answer[len] = '\0';
      close(fd);
      if (memchr(answer, '\n', len)) took = bu_now() - t0;
      break;
    }
    if (fd >= 0) close(fd);
    int status;
    if (waitpid(pid, &status, WNOHANG) == pid) break;
    usleep(1000);
  }
  *listed = 0;
  for (const char *p = answer; (p = strstr(p, "\"r")) != NULL; p++) (*listed)++;
  *rss = -1;
  char statm[64];
  snprintf(statm, sizeof statm, "/proc/%d/statm", (int)pid);
  FILE *sf = fopen(statm, "r");
  if (sf) {
    long size;
    if (fscanf(sf, "%ld %ld", &size, rss) == 2) *rss *= sysconf(_SC_PAGESIZE);
    fclose(sf);
  }
  kill(pid, SIGTERM);
  waitpid(pid, NULL, 0);
  return took;
}

static void startup(const char *server, int n, int kinematic, FILE *json) {
  char path[128];
  snprintf(path, sizeof path, "/tmp/morsim-scale-%d.json", (int)getpid());
  char *scene = make_scene(n, kinematic, 0, 1, 0, 0);
  FILE *f = fopen(path, "w");
  if (!f) bu_die("%s: %s", path, strerror(errno));
  fputs(scene, f);
  fclose(f);
  free(scene);
  enum { RUNS = 5 };
  double took[RUNS], bound[RUNS];
  int listed = 0, ok = 1;
  long rss = -1;
  for (int i = 0; i < RUNS; i++) {
    took[i] = startup_once(server, path, &listed, &rss, &bound[i]);
    if (took[i] < 0 || listed != n) ok = 0;
  }
  unlink(path);
  double med = bu_median(took, RUNS), medb = bu_median(bound, RUNS);
  printf("\nStart-up (%d runs): morsim-server --scene FILE (%d %s ATRVs with Pose and MotionVW, "
         "no streams), realtime, from fork to the first `simulation list_robots` answer on its "
         "service port: median %.3f s (min %.3f, max %.3f; the port accepting after a median "
         "%.3f s); %d robots listed; server RSS then %.1f MiB; goal under 1 s: %s\n",
         RUNS, n, kinematic ? "kinematic" : "dynamic", med, bu_min(took, RUNS), bu_max(took, RUNS), medb, listed, rss / 1048576.0,
         ok && med < 1.0 ? "met" : "NOT met");
  if (json)
    fprintf(json,
            "{\"startup_robots\": %d, \"kinematic\": %d, \"startup_s\": %.3f, \"startup_min_s\": %.3f, "
            "\"startup_max_s\": %.3f, \"bound_s\": %.3f, \"listed\": %d, \"server_rss\": %ld, "
            "\"ok\": %d}\n",
            n, kinematic, ok ? med : -1.0, bu_min(took, RUNS), bu_max(took, RUNS), medb, listed, rss, ok);
}

/* ---------------------------------------------------------------- main */

static int parse_list(const char *s, int *out, int max) {
  int k = 0;
  while (*s && k < max) {
    out[k++] = atoi(s);
    const char *c = strchr(s, ',');
    if (!c) break;
    s = c + 1;
  }
  return k;
}

int main(int argc, char **argv) {
  int sizes[8] = {100, 1000, 10000}, nsizes = 3, kin_extra = 100000, startup_n = 10000;
  int do_dyn = 1, do_kin = 1, stream_rows = 1;
  /* The fleet rows (kinematic, the largest N): the Poses' frequencies. */
  double fleet_hz[8] = {0, 6};
  int nfleet = 2;
  double seconds = 5.0;
  const char *json_path = NULL;
  char server[4096] = "";
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(a, "--robots") && v) nsizes = parse_list(argv[++i], sizes, 8);
    else if (!strcmp(a, "--kinematic-robots") && v) kin_extra = atoi(argv[++i]);
    else if (!strcmp(a, "--seconds") && v) seconds = atof(argv[++i]);
    else if (!strcmp(a, "--startup") && v) startup_n = atoi(argv[++i]);
    else if (!strcmp(a, "--server") && v) snprintf(server, sizeof server, "%s", argv[++i]);
    else if (!strcmp(a, "--json") && v) json_path = argv[++i];
    else if (!strcmp(a, "--no-streams-rows")) stream_rows = 0;
    else if (!strcmp(a, "--fleet-hz") && v) {
      nfleet = 0;
      for (const char *q = argv[++i]; *q && nfleet < 8;) {
        fleet_hz[nfleet++] = atof(q);
        q = strchr(q, ',');
        if (!q) break;
        q++;
      }
    }
    else if (!strcmp(a, "--modes") && v) {
      do_dyn = strstr(v, "dynamic") != NULL;
      do_kin = strstr(v, "kinematic") != NULL;
      i++;
    } else {
      fprintf(stderr, "usage: scale [--robots 100,1000,10000] [--kinematic-robots 100000] "
                      "[--seconds 5] [--modes dynamic,kinematic] [--no-streams-rows] "
                      "[--fleet-hz 0,6 (the fleet rows' Pose rates, 0: every tick; \"\": none)] "
                      "[--startup N (0: skip)] [--server PATH] [--json FILE]\n");
      return 2;
    }
  }
  if (!server[0]) { /* beside this program: <build>/bench/scale -> <build>/tools/morsim-server */
    char self[4000];
    ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
    if (len > 0) {
      self[len] = '\0';
      char *slash = strrchr(self, '/');
      if (slash) *slash = '\0';
      snprintf(server, sizeof server, "%s/../tools/morsim-server", self);
    }
  }
  bu_init();
  FILE *json = json_path ? fopen(json_path, "w") : NULL;
  if (json_path && !json) bu_die("%s: %s", json_path, strerror(errno));
  printf("load average at start: %.2f; window %.1f s per row, unthrottled, %d Hz\n\n", loadavg1(),
         seconds, TICK_HZ);
  printf("| N | mode | streamed readers | sim s / wall s | sim s / CPU s | us physics | "
         "us components | us network | us total (CPU) | RSS B / robot (built / after the run) | load |\n"
         "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int mode = 0; mode < 2; mode++) {
    if ((mode == 0 && !do_dyn) || (mode == 1 && !do_kin)) continue;
    int list[9], nl = 0;
    for (int i = 0; i < nsizes; i++) list[nl++] = sizes[i];
    if (mode == 1 && kin_extra > 0) list[nl++] = kin_extra;
    int kin_missing = 0;
    for (int i = 0; i < nl; i++) {
      for (int st = 0; st <= stream_rows; st++) {
        if (kin_missing) {
          printf("| %d | kinematic | %s | n/a (mode not built) | | | | | | | |\n", list[i],
                 st ? "every Pose" : "none");
          continue;
        }
        if (st && list[i] > 5000) {
          printf("| %d | %s | every Pose | n/a (%d per-component ports: more than the 20000-29999 "
                 "block the bench may use, and than MORSE's port rule allows) | | | | | | | |\n",
                 list[i], mode ? "kinematic" : "dynamic", list[i]);
          continue;
        }
        char *j = row_in_child(list[i], mode, st, 0, seconds);
        if (strstr(j, "mode not built")) kin_missing = 1;
        print_row(j);
        if (json) {
          fputs(j, json);
          fflush(json);
        }
        free(j);
      }
      /* The kinematic mode's largest N observed and driven as one fleet. */
      for (int f = 0; mode == 1 && !kin_missing && stream_rows && i == nl - 1 && f < nfleet; f++) {
        char *j = row_in_child(list[i], mode, STREAMS_FLEET, fleet_hz[f], seconds);
        print_row(j);
        if (json) {
          fputs(j, json);
          fflush(json);
        }
        free(j);
      }
    }
  }
  if (startup_n > 0) {
    if (do_dyn) startup(server, startup_n, 0, json);
    if (do_kin) startup(server, startup_n, 1, json);
  }
  if (json) fclose(json);
  return 0;
}
