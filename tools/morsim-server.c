/* morsim-server: serve a scene over MORSE's socket protocol.
 *
 * With no --scene it serves the default scene: robot `robot` (ATRV) at the
 * origin with `robot.pose` (Pose) and `robot.motion` (MotionVW), both with
 * a socket stream and services, in the `empty` environment. */
#include <errno.h>
#include <getopt.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "morsim/morsim.h"

static morsim_world *g_world;

static void on_signal(int sig) {
  (void)sig;
  /* uv_async_send underneath: safe in a signal handler. */
  if (g_world) morsim_world_stop_async(g_world);
}

/* While it records on a terminal, the server keeps a status line on stderr:
 * simulated time, the real-time factor and the messages recorded. Log
 * lines clear it, print, and draw it again. */
typedef struct status_line {
  const char *path;
  char text[160];
  int shown;
} status_line;

static const char *const level_names[] = {"ERROR", "WARNING", "INFO", "DEBUG"};

static void status_draw(status_line *s) {
  if (s->text[0]) fprintf(stderr, "\r\033[K%s", s->text);
  s->shown = s->text[0] != 0;
  fflush(stderr);
}

static void status_log(void *ud, int level, const char *msg) {
  status_line *s = ud;
  if (s->shown) fputs("\r\033[K", stderr);
  fprintf(stderr, "[morsim][%s] %s\n", level_names[level < 0 ? 0 : (level > 3 ? 3 : level)], msg);
  status_draw(s);
}

static void status_progress(void *ud, double sim_time, uint64_t ticks, double rtf,
                            uint64_t recorded) {
  status_line *s = ud;
  (void)ticks;
  snprintf(s->text, sizeof s->text, "recording %.80s: %.1f s simulated, %.2fx real time, %llu messages",
           s->path, sim_time, rtf, (unsigned long long)recorded);
  status_draw(s);
}

static void usage(FILE *f) {
  fprintf(f,
          "usage: morsim-server [options]\n"
          "Serve a simulated scene over MORSE's socket protocol (service port 4000,\n"
          "streams from 60000).\n\n"
          "  --scene FILE        load a scene file (doc/scene-format.md); default: one ATRV\n"
          "                      `robot` with `robot.pose` and `robot.motion`\n"
          "  --port N            first service port to try (default 4000; 0: any)\n"
          "  --bind ADDR         address to bind every port to (default 127.0.0.1)\n"
          "  --fast              MORSE's Fixed Simulation Step: every tick 1/HZ simulated\n"
          "                      seconds, paced to wall time x the time scale\n"
          "  --unthrottled       fixed steps as fast as the CPU allows (not a MORSE mode:\n"
          "                      for batch runs and benchmarks)\n"
          "  --kinematic         every ground robot kinematic: its drive integrated on the\n"
          "                      ground plane, no rigid-body solve (not a MORSE mode)\n"
          "  --time-scale S      simulated seconds per real second (default 1)\n"
          "  --tick-rate HZ      ticks per simulated second (default 60)\n"
          "  --time-sync[=PORT]  enable the time-sync port (default 6000)\n"
          "  --view [PORT]       serve the live view for Foxglove and Lichtblick (Foxglove\n"
          "                      WebSocket protocol, ws://ADDR:PORT; default 8765; 0: any)\n"
          "  --record FILE.mcap  record the run to MCAP: stream lines both ways, service\n"
          "                      requests and answers, log lines, the scene and the seed\n"
          "                      (doc/recording.md; `morsim replay` plays it back)\n"
          "  --record-compression zstd|lz4|none  chunk compression (default zstd)\n"
          "  --relative-time     `time now` starts at 0 instead of the Unix time\n"
          "  --max-connections N refuse connections beyond N across all ports (default 4096)\n"
          "  --memory-budget SIZE  bytes of queued output and partial input for all\n"
          "                      connections together, suffix K, M or G (default 256M);\n"
          "                      beyond it the biggest holders are dropped\n"
          "  --seed N            seed of everything random (physics, noise): the same scene\n"
          "                      and seed give the same run (default 0)\n"
          "  --node NAME         run as node NAME of a cluster (doc/cluster.md): step the\n"
          "                      robots NAME owns, mirror the others; default: not in a\n"
          "                      cluster, the whole scene in this process\n"
          "  --cluster-domain N  the cluster's DDS domain, 0 to 232 (default 0)\n"
          "  --cluster-interface LIST  network interfaces (names or addresses, comma-\n"
          "                      separated) for DDS; default: Cyclone DDS's own choice\n"
          "  --cluster-time lockstep|free[:K]  cluster time: lockstep (default), or free\n"
          "                      running at most K ticks ahead of the slowest node\n"
          "                      (default K 5)\n"
          "  --cluster-lease S   seconds of silence before a node counts as gone (0.1 to\n"
          "                      60, default 1)\n"
          "                      (the --node and --cluster-* options win over the scene's)\n"
          "  --log-level LEVEL   error, warning, info (default) or debug\n"
          "  --help              show this help\n"
          "  --version           show the version\n");
}

static int fail(morsim_world *w, int rc, const char *what);

/* A bad command-line option: say which, free the world, exit status 1. */
static int bad_option(morsim_world *w, int rc, const char *what) {
  fail(w, rc, what);
  morsim_world_free(w);
  return 1;
}

static int fail(morsim_world *w, int rc, const char *what) {
  fprintf(stderr, "morsim-server: %s: %s (%s)\n", what, w ? morsim_world_errmsg(w) : "",
          morsim_strerror(rc));
  return 1;
}

static int parse_double(const char *s, double *out) {
  char *end;
  errno = 0;
  *out = strtod(s, &end);
  return errno == 0 && end != s && *end == '\0';
}

/* A port number: an integer from 0 to 65535 (checked before any cast). */
static int parse_port(const char *s, int *out) {
  double v;
  if (!parse_double(s, &v) || !(v >= 0 && v <= 65535) || v != (double)(long)v) return 0;
  *out = (int)v;
  return 1;
}

static int load_scene_file(morsim_world *w, const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "morsim-server: cannot open %s: %s\n", path, strerror(errno));
    return -1;
  }
  char *data = NULL;
  size_t len = 0, cap = 0;
  for (;;) {
    if (len == cap) {
      cap = cap ? cap * 2 : 65536;
      if (cap > (64u << 20)) {
        fprintf(stderr, "morsim-server: %s is larger than 64 MiB\n", path);
        free(data);
        fclose(f);
        return -1;
      }
      char *d = realloc(data, cap);
      if (!d) {
        free(data);
        fclose(f);
        return -1;
      }
      data = d;
    }
    size_t n = fread(data + len, 1, cap - len, f);
    len += n;
    if (n == 0) break;
  }
  fclose(f);
  int rc = morsim_world_load_scene(w, data, len);
  free(data);
  if (rc < 0) return fail(w, rc, path), -1;
  return 0;
}

/* A seed: decimal digits only, at most 2^64 - 1. */
static int parse_seed(const char *s, uint64_t *out) {
  if (!*s || strspn(s, "0123456789") != strlen(s)) return 0;
  char *end;
  errno = 0;
  unsigned long long v = strtoull(s, &end, 10);
  if (errno || *end) return 0;
  *out = (uint64_t)v;
  return 1;
}

/* A byte count with an optional K, M or G suffix (powers of 1024). */
static int parse_size(const char *s, size_t *out) {
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (errno || end == s) return 0;
  double mult = 1;
  if (*end == 'K' || *end == 'k') mult = 1024.0, end++;
  else if (*end == 'M' || *end == 'm') mult = 1024.0 * 1024, end++;
  else if (*end == 'G' || *end == 'g') mult = 1024.0 * 1024 * 1024, end++;
  if (*end != '\0' || !(v >= 0)) return 0;
  v *= mult;
  if (!(v <= (double)(SIZE_MAX / 2))) return 0;
  *out = (size_t)v;
  return 1;
}

static int default_scene(morsim_world *w) {
  int rc;
  if ((rc = morsim_robot_add(w, "ATRV", "robot")) < 0 ||
      (rc = morsim_component_add(w, "Pose", "robot.pose")) < 0 ||
      (rc = morsim_component_add(w, "MotionVW", "robot.motion")) < 0 ||
      (rc = morsim_component_add_stream(w, "robot.pose", 0)) < 0 ||
      (rc = morsim_component_add_stream(w, "robot.motion", 0)) < 0 ||
      (rc = morsim_component_add_service(w, "robot.pose")) < 0 ||
      (rc = morsim_component_add_service(w, "robot.motion")) < 0)
    return fail(w, rc, "default scene"), -1;
  return 0;
}

/* The same scene as a scene document: a recording keeps its scene text
 * (the attachment a re-simulation loads), so --record without --scene
 * loads this instead of building the scene call by call. */
static const char default_scene_json[] =
    "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", "
    "\"components\": ["
    "{\"name\": \"robot.pose\", \"type\": \"Pose\", \"stream\": {\"port\": 0}, \"services\": true}, "
    "{\"name\": \"robot.motion\", \"type\": \"MotionVW\", \"stream\": {\"port\": 0}, "
    "\"services\": true}]}]}";

/* The cluster options (doc/cluster.md): kept while the options are read,
 * applied after the scene so that they win over its "cluster" block. */
typedef struct cluster_opts {
  const char *node, *domain, *interfaces, *time, *lease;
} cluster_opts;

/* "lockstep", "free" or "free:K". */
static int parse_cluster_time(const char *s, int *mode, int *skew) {
  *skew = MORSIM_CLUSTER_DEFAULT_SKEW;
  if (strcmp(s, "lockstep") == 0) {
    *mode = MORSIM_CLUSTER_LOCKSTEP;
    return 1;
  }
  if (strncmp(s, "free", 4) != 0 || (s[4] != '\0' && s[4] != ':')) return 0;
  *mode = MORSIM_CLUSTER_FREE;
  if (s[4] == '\0') return 1;
  double v;
  if (!parse_double(s + 5, &v) || !(v >= 1 && v <= 100000) || v != (double)(long)v) return 0;
  *skew = (int)v;
  return 1;
}

static int apply_cluster_opts(morsim_world *w, const cluster_opts *c) {
  int rc, mode, skew;
  double v;
  if (c->node && (rc = morsim_world_set_cluster_node(w, c->node)) < 0) return fail(w, rc, "--node"), -1;
  if (c->domain) {
    if (!parse_double(c->domain, &v) || v != (double)(long)v || !(v >= 0 && v <= 232))
      return fail(w, MORSIM_ERANGE, "--cluster-domain: an integer from 0 to 232"), -1;
    if ((rc = morsim_world_set_cluster_domain(w, (int)v)) < 0) return fail(w, rc, "--cluster-domain"), -1;
  }
  if (c->interfaces && (rc = morsim_world_set_cluster_interfaces(w, c->interfaces)) < 0)
    return fail(w, rc, "--cluster-interface"), -1;
  if (c->time) {
    if (!parse_cluster_time(c->time, &mode, &skew))
      return fail(w, MORSIM_EINVAL, "--cluster-time: lockstep, free or free:K (K from 1 to 100000)"), -1;
    if ((rc = morsim_world_set_cluster_time(w, mode, skew)) < 0) return fail(w, rc, "--cluster-time"), -1;
  }
  if (c->lease) {
    if (!parse_double(c->lease, &v)) return fail(w, MORSIM_EINVAL, "--cluster-lease: seconds"), -1;
    if ((rc = morsim_world_set_cluster_lease(w, v)) < 0) return fail(w, rc, "--cluster-lease"), -1;
  }
  return 0;
}

static int default_scene_document(morsim_world *w) {
  int rc = morsim_world_load_scene(w, default_scene_json, sizeof default_scene_json - 1);
  if (rc < 0) return fail(w, rc, "default scene"), -1;
  return 0;
}

int main(int argc, char **argv) {
  enum { O_PORT = 1000, O_BIND, O_FAST, O_SCALE, O_RATE, O_SYNC, O_REL, O_LOG, O_SCENE, O_HELP, O_VERSION,
         O_MAXCONN, O_UNTHROTTLED, O_KINEMATIC, O_BUDGET, O_SEED, O_VIEW, O_RECORD, O_RECORD_COMP,
         O_NODE, O_CL_DOMAIN, O_CL_IFACE, O_CL_TIME, O_CL_LEASE };
  static const struct option opts[] = {
      {"port", required_argument, 0, O_PORT},        {"bind", required_argument, 0, O_BIND},
      {"fast", no_argument, 0, O_FAST},              {"time-scale", required_argument, 0, O_SCALE},
      {"tick-rate", required_argument, 0, O_RATE},   {"time-sync", optional_argument, 0, O_SYNC},
      {"relative-time", no_argument, 0, O_REL},      {"log-level", required_argument, 0, O_LOG},
      {"scene", required_argument, 0, O_SCENE},      {"help", no_argument, 0, O_HELP},
      {"version", no_argument, 0, O_VERSION},        {"max-connections", required_argument, 0, O_MAXCONN},
      {"unthrottled", no_argument, 0, O_UNTHROTTLED},  {"kinematic", no_argument, 0, O_KINEMATIC},  {"memory-budget", required_argument, 0, O_BUDGET},
      {"seed", required_argument, 0, O_SEED},        {"view", optional_argument, 0, O_VIEW},
      {"record", required_argument, 0, O_RECORD},
      {"record-compression", required_argument, 0, O_RECORD_COMP},
      {"node", required_argument, 0, O_NODE},        {"cluster-domain", required_argument, 0, O_CL_DOMAIN},
      {"cluster-interface", required_argument, 0, O_CL_IFACE},
      {"cluster-time", required_argument, 0, O_CL_TIME},
      {"cluster-lease", required_argument, 0, O_CL_LEASE},
      {0, 0, 0, 0}};
  morsim_world *w = NULL;
  int rc = morsim_world_new(&w);
  if (rc < 0) return fail(NULL, rc, "cannot create a world");
  const char *scene = NULL, *record = NULL, *record_comp = NULL;
  cluster_opts cluster = {0};
  int opt, port;
  double v;
  while ((opt = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
    switch (opt) {
      case O_PORT:
        if (!parse_port(optarg, &port) || (rc = morsim_world_set_service_port(w, port)) < 0)
          return bad_option(w, rc ? rc : MORSIM_EINVAL, "--port");
        break;
      case O_BIND:
        if ((rc = morsim_world_set_bind_address(w, optarg)) < 0) return bad_option(w, rc, "--bind");
        break;
      case O_FAST:
        morsim_world_set_time_strategy(w, MORSIM_TIME_FAST);
        break;
      case O_KINEMATIC:
        morsim_world_set_kinematic(w, 1);
        break;
      case O_UNTHROTTLED:
        morsim_world_set_time_strategy(w, MORSIM_TIME_UNTHROTTLED);
        break;
      case O_BUDGET: {
        size_t bytes;
        if (!parse_size(optarg, &bytes) || (rc = morsim_world_set_memory_budget(w, bytes)) < 0)
          return bad_option(w, rc ? rc : MORSIM_EINVAL, "--memory-budget");
        break;
      }
      case O_SEED: {
        uint64_t seed;
        if (!parse_seed(optarg, &seed)) return bad_option(w, MORSIM_EINVAL, "--seed");
        morsim_world_set_seed(w, seed);
        break;
      }
      case O_SCALE:
        if (!parse_double(optarg, &v) || (rc = morsim_world_set_time_scale(w, v)) < 0)
          return bad_option(w, rc ? rc : MORSIM_EINVAL, "--time-scale");
        break;
      case O_RATE:
        if (!parse_double(optarg, &v) || (rc = morsim_world_set_tick_rate(w, v)) < 0)
          return bad_option(w, rc ? rc : MORSIM_EINVAL, "--tick-rate");
        break;
      case O_SYNC:
        port = 0;
        if (optarg && !parse_port(optarg, &port)) return bad_option(w, MORSIM_EINVAL, "--time-sync");
        if ((rc = morsim_world_set_time_sync(w, 1, port)) < 0) return bad_option(w, rc, "--time-sync");
        break;
      case O_VIEW:
        /* --view, --view=PORT or --view PORT */
        port = 8765;
        if (!optarg && optind < argc && argv[optind][0] >= '0' && argv[optind][0] <= '9')
          optarg = argv[optind++];
        if (optarg && !parse_port(optarg, &port)) return bad_option(w, MORSIM_EINVAL, "--view");
        if ((rc = morsim_world_set_view_port(w, port)) < 0) return bad_option(w, rc, "--view");
        break;
      case O_RECORD:
        record = optarg;
        break;
      case O_RECORD_COMP:
        record_comp = optarg;
        break;
      case O_REL:
        morsim_world_set_relative_time(w, 1);
        break;
      case O_MAXCONN:
        if (!parse_double(optarg, &v) || !(v >= 1 && v <= 1e6) || v != (double)(long)v ||
            (rc = morsim_world_set_max_connections(w, (int)v)) < 0)
          return bad_option(w, rc ? rc : MORSIM_EINVAL, "--max-connections");
        break;
      case O_LOG: {
        static const char *const names[] = {"error", "warning", "info", "debug"};
        int level = -1;
        for (int i = 0; i < 4; i++)
          if (strcmp(optarg, names[i]) == 0) level = i;
        if (level < 0) {
          fprintf(stderr, "morsim-server: unknown log level '%s'\n", optarg);
          morsim_world_free(w);
          return 2;
        }
        morsim_world_set_log_level(w, level);
        break;
      }
      case O_SCENE:
        scene = optarg;
        break;
      case O_NODE:
        cluster.node = optarg;
        break;
      case O_CL_DOMAIN:
        cluster.domain = optarg;
        break;
      case O_CL_IFACE:
        cluster.interfaces = optarg;
        break;
      case O_CL_TIME:
        cluster.time = optarg;
        break;
      case O_CL_LEASE:
        cluster.lease = optarg;
        break;
      case O_HELP:
      case 'h':
        usage(stdout);
        morsim_world_free(w);
        return 0;
      case O_VERSION:
        printf("morsim-server %s\n", morsim_version_string());
        morsim_world_free(w);
        return 0;
      default:
        usage(stderr);
        morsim_world_free(w);
        return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "morsim-server: unexpected argument '%s'\n", argv[optind]);
    usage(stderr);
    morsim_world_free(w);
    return 2;
  }
  if ((scene ? load_scene_file(w, scene) : record ? default_scene_document(w) : default_scene(w)) < 0) {
    morsim_world_free(w);
    return 1;
  }
  if (apply_cluster_opts(w, &cluster) < 0) {
    morsim_world_free(w);
    return 1;
  }
  if ((record || record_comp) && (rc = morsim_world_record(w, record, record_comp)) < 0)
    return bad_option(w, rc, "--record");
  static status_line status;
  if (record && isatty(STDERR_FILENO)) {
    status.path = record;
    morsim_world_set_log_callback(w, status_log, &status);
    morsim_world_set_progress_callback(w, 1.0, status_progress, &status);
  }
  if ((rc = morsim_world_start(w)) < 0) {
    fail(w, rc, "cannot start");
    morsim_world_free(w);
    return 1;
  }
  g_world = w;
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  signal(SIGPIPE, SIG_IGN);
  rc = morsim_world_run(w);
  g_world = NULL;
  if (status.shown) fputs("\n", stderr);
  status.shown = 0;
  int quit = morsim_world_quit_requested(w);
  fprintf(stderr, "[morsim][INFO] %s after %llu ticks (%.3f s simulated)\n",
          quit ? "quit requested" : "stopped by signal",
          (unsigned long long)morsim_world_tick_count(w), morsim_world_time(w));
  morsim_world_free(w);
  return rc < 0 ? 1 : 0;
}
