/* bench_record: what recording to MCAP costs a tick (doc/recording.md).
 *
 * 1,000 ATRVs, each with a streamed Pose (60 Hz: a line per robot per tick)
 * and a streamed MotionVW, stepped by hand (morsim_world_step, so that only
 * the tick is timed). Every stream has a reader: the world's io hooks are
 * replaced by ones that say every stream is read and count the lines (the
 * sockets' own cost is left out on both sides, as it is the same with and
 * without a recording). Modes: recording off, on with zstd chunks (the
 * default), on with lz4, on uncompressed. Figures per tick, each the median
 * of `reps` runs of `ticks` ticks: the CPU time of the loop's thread (what
 * the tick costs the world), the CPU time of every thread until the file is
 * finished (the recorder's own thread included: what it costs the machine)
 * and the wall time; and the recording's size.
 *
 *     bench_record [robots=1000] [ticks=300] [reps=5] [dir=/tmp]
 */
#include "bench_util.h"

#include <sys/stat.h>
#include <unistd.h>

#include "morsim/morsim.h"
#include "world/record.h"
#include "world/world.h"

static uint64_t lines;

static int all_wanted(void *ctx, morsim__object *o) {
  (void)ctx;
  (void)o;
  return 1;
}

static void count_line(void *ctx, morsim__object *o, const char *line, size_t len) {
  (void)ctx;
  (void)o;
  (void)line;
  (void)len;
  lines++;
}

static double now_cpu(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static double now_proc(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static double now_wall(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static char *make_scene(int robots) {
  size_t cap = (size_t)robots * 400 + 256, len = 0;
  char *s = malloc(cap);
  if (!s) bu_die("out of memory");
  len += (size_t)snprintf(s + len, cap - len,
                          "{\"morsim_scene\": 1, \"environment\": {\"tick_rate\": 60, "
                          "\"time_strategy\": \"unthrottled\"}, \"robots\": [");
  int side = 1;
  while (side * side < robots) side++;
  for (int i = 0; i < robots; i++)
    len += (size_t)snprintf(
        s + len, cap - len,
        "%s{\"name\": \"r%d\", \"type\": \"ATRV\", \"pose\": [%g, %g, 0.1, 0, 0, 0], "
        "\"components\": [{\"name\": \"r%d.pose\", \"type\": \"Pose\", \"stream\": {\"port\": %d}},"
        " {\"name\": \"r%d.motion\", \"type\": \"MotionVW\", \"stream\": {\"port\": %d}}]}",
        i ? ", " : "", i, (i % side) * 1.5, (i / side) * 1.5, i, 20000 + 2 * i, i, 20001 + 2 * i);
  snprintf(s + len, cap - len, "]}");
  return s;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

typedef struct {
  double cpu, wall; /* per tick, s: the loop's thread */
  double proc;      /* per tick, s: every thread (the writer's too), until the file is finished */
  long long bytes;
  uint64_t messages;
} result;

static result run(const char *scene, const char *path, const char *comp, int ticks) {
  morsim_world *w = NULL;
  if (morsim_world_new(&w)) bu_die("morsim_world_new");
  morsim_world_set_log_level(w, MORSIM_LOG_WARNING);
  morsim_world_set_service_port(w, 0);
  if (morsim_world_load_scene(w, scene, strlen(scene))) bu_die("scene: %s", morsim_world_errmsg(w));
  if (path && morsim_world_record(w, path, comp)) bu_die("record: %s", morsim_world_errmsg(w));
  if (morsim_world_start(w)) bu_die("start: %s", morsim_world_errmsg(w));
  w->io.stream_wanted = all_wanted;
  w->io.publish = count_line;
  /* Every robot driven, in a circle. */
  for (int i = 0; i < w->nobjects; i++) {
    morsim__object *o = w->objects[i];
    if (o->type->kind == MORSIM_KIND_ACTUATOR) {
      static const char cmd[] = "{\"v\": 0.5, \"w\": 0.2}";
      morsim_world_feed_stream(w, o->name, cmd, sizeof cmd - 1);
    }
  }
  morsim_world_step(w, 30); /* warm up */
  double c0 = now_cpu(), w0 = now_wall(), p0 = now_proc();
  morsim_world_step(w, ticks);
  result r = {(now_cpu() - c0) / ticks, (now_wall() - w0) / ticks, 0, 0, 0};
  if (path) r.messages = morsim__mcap_messages(w->record->mcap);
  morsim_world_free(w); /* joins the writer's thread once it has written everything */
  r.proc = (now_proc() - p0) / ticks;
  if (path) {
    struct stat st;
    if (stat(path, &st) == 0) r.bytes = (long long)st.st_size;
    unlink(path);
  }
  return r;
}

int main(int argc, char **argv) {
  int robots = argc > 1 ? atoi(argv[1]) : 1000;
  int ticks = argc > 2 ? atoi(argv[2]) : 300;
  int reps = argc > 3 ? atoi(argv[3]) : 5;
  const char *dir = argc > 4 ? argv[4] : "/tmp";
  if (robots < 1 || ticks < 1 || reps < 1 || reps > 99) bu_die("usage: bench_record [robots] [ticks] [reps] [dir]");
  char *scene = make_scene(robots);
  char path[512];
  snprintf(path, sizeof path, "%s/bench_record_%d.mcap", dir, (int)getpid());
  static const char *const modes[] = {"off", "zstd", "lz4", "none"};
  printf("bench_record: %d robots (Pose + MotionVW streamed, every stream read), %d ticks x %d runs\n",
         robots, ticks, reps);
  printf("%-10s %12s %8s %12s %8s %12s %9s %10s\n", "recording", "loop cpu", "vs off",
         "all threads", "vs off", "wall/tick", "file MB", "messages");
  /* The modes interleaved, run after run, so that the machine's load
   * drifts the same way for all of them. */
  double cpu[4][99], wall[4][99], proc[4][99];
  result last[4];
  memset(last, 0, sizeof last);
  for (int k = 0; k < reps; k++) {
    for (int m = 0; m < 4; m++) {
      lines = 0;
      last[m] = run(scene, m ? path : NULL, m ? modes[m] : NULL, ticks);
      cpu[m][k] = last[m].cpu;
      wall[m][k] = last[m].wall;
      proc[m][k] = last[m].proc;
    }
  }
  double base = 0, pbase = 0;
  for (int m = 0; m < 4; m++) {
    qsort(cpu[m], (size_t)reps, sizeof cpu[m][0], cmp_double);
    qsort(wall[m], (size_t)reps, sizeof wall[m][0], cmp_double);
    qsort(proc[m], (size_t)reps, sizeof proc[m][0], cmp_double);
    double c = cpu[m][reps / 2], wl = wall[m][reps / 2], pc = proc[m][reps / 2];
    if (m == 0) base = c, pbase = pc;
    char rel[32], prel[32];
    if (m) {
      snprintf(rel, sizeof rel, "%+.1f %%", 100.0 * (c - base) / base);
      snprintf(prel, sizeof prel, "%+.1f %%", 100.0 * (pc - pbase) / pbase);
    } else {
      snprintf(rel, sizeof rel, "-");
      snprintf(prel, sizeof prel, "-");
    }
    printf("%-10s %9.3f ms %8s %9.3f ms %8s %9.3f ms %9.1f %10llu\n", modes[m], c * 1e3, rel,
           pc * 1e3, prel, wl * 1e3, (double)last[m].bytes / 1e6,
           (unsigned long long)last[m].messages);
  }
  free(scene);
  return 0;
}
