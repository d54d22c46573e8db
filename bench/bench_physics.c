/* bench_physics: what one moving body costs per physics step (issue 13,
 * "Cheaper physics per body").
 *
 *   cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release
 *   ninja -C build-bench bench_physics
 *   ./build-bench/bench/bench_physics [N,N,... (100,1000,3000,10000)] [reps (7)] [variants] [peers]
 *
 * The scene, on the physics layer alone (physics/physics.h, no world, no
 * components): the plane ground, N moving ATRV-sized boxes (20 kg,
 * 1.14 x 0.67 x 0.73 m, the ATRV's materials) on a 2.5 m grid, each driven
 * on every 60 Hz step with morsim__body_drive as MotionVW drives a ground
 * robot (v and w in the robot's frame, vz, wx, wy left to the solver) at
 * its own speed, 0.2-1.0 m/s, on a circle of 0.5 m radius (turning left in
 * odd columns, right in even ones): a fleet that never touches itself, so that every moving body
 * carries its four or so ground contacts and nothing else; and N resting
 * boxes on a grid of their own beside them, asleep once settled.
 *
 * Per variant and N: after 1 s of simulated warm-up, `reps` batches of
 * steps (about 0.25 s of CPU each), each timed with the stepping thread's
 * CPU clock (and the process's, which counts ODE's worker threads, and the
 * wall clock); printed are the medians per moving body per step in us, and
 * for the thread CPU min and max. The drive calls are inside the timing
 * (what MotionVW adds per robot). `rest` is the same scene without the
 * moving boxes (the resting ones' cost, in us per moving body for
 * subtraction); `err` is the mean horizontal speed error of the moving
 * bodies at the end, m/s (how well the solver holds the commanded speed).
 *
 * Variants (name: space / solver / threads):
 *   base   hash, QuickStep 30 iterations, no threads (before issue 13)
 *   sap    sweep and prune (x, y, z), QuickStep 30
 *   qt     quadtree sized to the scene, QuickStep 30
 *   it5, it10, it20: hash, QuickStep 5, 10, 20
 *   sap10  sweep and prune, QuickStep 10
 *   qt10   quadtree, QuickStep 10
 *   step   hash, dWorldStep (exact LCP per island)
 *   thr1, thr2: hash, QuickStep 10, ODE's thread pool of 1 and 2 threads
 *   sapthr2 sweep and prune, QuickStep 10, 2 threads
 *   sap7, sap8: sweep and prune, QuickStep 7, 8
 *   def    morsim__physics_new's defaults (what the world uses)
 *   full   the defaults but every ground contact of a driven box with its
 *          friction (morsim__physics_tuning.full_contacts: 12 rows per box
 *          instead of 8; what the library did before it)
 *   def8, def7, def6, full8: the same with 8, 7, 6 QuickStep iterations
 * Every variant but base and full* gives a driven box's ground contacts
 * friction on two diagonal corners only (base is the code before issue 13).
 * A comma-separated list as the third argument picks some.
 *
 * Determinism: for every variant, two fresh scenes of 1,000 moving and
 * 1,000 resting boxes, the same seed, 120 steps: `same bits` says whether
 * every body ended at the same position, bit for bit.
 */
#include "bench_util.h"

#include <math.h>

#include "physics/physics.h"

#define DT (1.0 / 60.0)
#define RADIUS 0.5

/* "peers" as the fourth argument: bench/scale/peers.py's scene instead
 * (N boxes on a 1.5 m grid, all at v 0.5 m/s, w 0.2 rad/s, no resting
 * ones), and the step call timed alone, the drive apart, as peers.py times
 * MuJoCo's mj_step and PyBullet's stepSimulation. */
static int peer_mode;
static double spacing = 2.5;

typedef struct {
  const char *name;
  morsim__space_kind space;
  int iterations; /* -1: the default's */
  int threads;
  int use_default; /* the defaults' space, and their iterations unless `iterations` >= 0 */
  int full;        /* every contact ODE gives with friction (before the row reduction) */
} variant;

static const variant variants[] = {
    {"base", MORSIM__SPACE_HASH, 30, 0, 0, 1}, {"sap", MORSIM__SPACE_SAP, 30, 0, 0, 0},
    {"qt", MORSIM__SPACE_QUADTREE, 30, 0, 0, 0}, {"it5", MORSIM__SPACE_HASH, 5, 0, 0, 0},
    {"it10", MORSIM__SPACE_HASH, 10, 0, 0, 0},   {"it20", MORSIM__SPACE_HASH, 20, 0, 0, 0},
    {"sap10", MORSIM__SPACE_SAP, 10, 0, 0, 0},   {"qt10", MORSIM__SPACE_QUADTREE, 10, 0, 0, 0},
    {"step", MORSIM__SPACE_HASH, 0, 0, 0, 0},    {"thr1", MORSIM__SPACE_HASH, 10, 1, 0, 0},
    {"thr2", MORSIM__SPACE_HASH, 10, 2, 0, 0},   {"sapthr2", MORSIM__SPACE_SAP, 10, 2, 0, 0},
    {"sap7", MORSIM__SPACE_SAP, 7, 0, 0, 0},     {"sap8", MORSIM__SPACE_SAP, 8, 0, 0, 0},
    {"def", MORSIM__SPACE_AUTO, -1, 0, 1, 0},    {"full", MORSIM__SPACE_AUTO, -1, 0, 1, 1},
    {"def8", MORSIM__SPACE_AUTO, 8, 0, 1, 0},    {"def7", MORSIM__SPACE_AUTO, 7, 0, 1, 0},
    {"def6", MORSIM__SPACE_AUTO, 6, 0, 1, 0},    {"full8", MORSIM__SPACE_AUTO, 8, 0, 1, 1},
};
#define NVARIANTS (sizeof variants / sizeof variants[0])

typedef struct {
  morsim__physics *p;
  morsim__body **moving;
  double *v, *w; /* commanded, robot frame */
  int n_moving, n_resting;
} scene;

static int side_of(int n) {
  int s = 1;
  while (s * s < n) s++;
  return s;
}

static void make_scene(scene *s, const variant *v, int n_moving, int n_resting) {
  memset(s, 0, sizeof *s);
  s->p = morsim__physics_new(9.81, 1, n_moving + n_resting);
  if (!s->p) bu_die("morsim__physics_new");
  int sm = side_of(n_moving > 0 ? n_moving : 1), sr = side_of(n_resting > 0 ? n_resting : 1);
  if (!v->use_default || v->iterations >= 0 || v->full) {
    morsim__physics_tuning t;
    morsim__physics_get_tuning(s->p, &t);
    if (!v->use_default) t.space = v->space;
    t.full_contacts = v->full;
    int s_all = sm > sr ? sm : sr;
    /* both grids: x in [0, s_all * spacing], y in [0, (sm + sr + 1) * spacing] */
    t.extent[0] = t.extent[1] = (double)(sm + sr + 2) * spacing + (double)s_all * spacing;
    if (v->iterations >= 0) t.iterations = v->iterations;
    t.threads = v->threads;
    if (morsim__physics_tune(s->p, &t) != 0) bu_die("morsim__physics_tune(%s)", v->name);
  }
  morsim__body_desc d = {.mass = 20.0,
                         .shape = MORSIM__SHAPE_BOX,
                         .size = {1.14, 0.67, 0.73},
                         .box_offset = {0.0, 0.0, -0.10 + 0.73 / 2},
                         .friction = 0.5,
                         .lin_damping = 0.025,
                         .ang_damping = 0.18,
                         .ground_robot = 1};
  s->moving = calloc((size_t)n_moving + 1, sizeof *s->moving);
  s->v = calloc((size_t)n_moving + 1, sizeof *s->v);
  s->w = calloc((size_t)n_moving + 1, sizeof *s->w);
  if (!s->moving || !s->v || !s->w) bu_die("out of memory");
  for (int i = 0; i < n_moving; i++) {
    morsim__xform x = {.p = {(i % sm) * spacing, (i / sm) * spacing, 0.1}, .R = {1, 0, 0, 0, 1, 0, 0, 0, 1}};
    if (!(s->moving[i] = morsim__physics_add_body(s->p, &d, &x))) bu_die("add_body");
    s->v[i] = 0.2 + 0.8 * (double)(i % 9) / 8.0;
    /* turning left in odd columns, right in even ones: neighbours' circles
     * stay 0.2 m apart or more */
    s->w[i] = ((i % sm) % 2 ? 1.0 : -1.0) * s->v[i] / RADIUS;
    if (peer_mode) {
      s->v[i] = 0.5;
      s->w[i] = 0.2;
    }
  }
  double y0 = (double)(sm + 1) * spacing;
  for (int i = 0; i < n_resting; i++) {
    morsim__xform x = {.p = {(i % sr) * spacing, y0 + (i / sr) * spacing, 0.1}, .R = {1, 0, 0, 0, 1, 0, 0, 0, 1}};
    if (!morsim__physics_add_body(s->p, &d, &x)) bu_die("add_body");
  }
  s->n_moving = n_moving;
  s->n_resting = n_resting;
}

static void free_scene(scene *s) {
  morsim__physics_free(s->p);
  free(s->moving);
  free(s->v);
  free(s->w);
}

/* morsim__robot_apply_speed for a ground robot (components/object.c). */
static void drive(scene *s) {
  for (int i = 0; i < s->n_moving; i++) {
    morsim__body *b = s->moving[i];
    morsim__xform t;
    morsim__body_get_xform(b, &t);
    double cur[3], cur_ang[3];
    morsim__body_get_velocity(b, cur, cur_ang);
    double wl[3] = {t.R[0] * s->v[i], t.R[3] * s->v[i], cur[2]};
    double wa[3] = {cur_ang[0], cur_ang[1], t.R[8] * s->w[i]};
    morsim__body_drive(b, wl, wa, 1);
  }
}

static void step(scene *s) {
  drive(s);
  morsim__physics_step(s->p, DT);
}

/* The moving bodies' lowest z at the end: about 0.1 on the ground (a
 * space that missed the ground would let them fall). */
static double lowest_z(const scene *s) {
  double z = INFINITY;
  for (int i = 0; i < s->n_moving; i++) {
    morsim__xform t;
    morsim__body_get_xform(s->moving[i], &t);
    if (t.p[2] < z) z = t.p[2];
  }
  return s->n_moving ? z : 0.0;
}

static double speed_error(const scene *s) {
  double e = 0;
  for (int i = 0; i < s->n_moving; i++) {
    double l[3], a[3];
    morsim__body_get_velocity(s->moving[i], l, a);
    e += fabs(hypot(l[0], l[1]) - s->v[i]);
  }
  return s->n_moving ? e / s->n_moving : 0.0;
}

typedef struct {
  double thread_us, thread_min, thread_max, proc_us, wall_us, err, z;
} result;

/* Per moving body (or per body when there are none) per step, medians. */
static result measure(const variant *v, int n_moving, int n_resting, int reps) {
  scene s;
  make_scene(&s, v, n_moving, n_resting);
  for (int i = 0; i < 60; i++) step(&s);
  int per = n_moving > 0 ? n_moving : n_resting;
  /* steps per batch: about 0.25 s at 5 us per moving body */
  int steps = (int)(0.25 / (5e-6 * (n_moving + 0.1 * n_resting)));
  if (steps < 3) steps = 3;
  if (steps > 400) steps = 400;
  double th[64], pr[64], wa[64];
  if (reps > 64) reps = 64;
  pthread_t self = pthread_self();
  for (int r = 0; r < reps; r++) {
    double t0 = bu_thread_cpu(self), p0 = bu_process_cpu(), w0 = bu_now();
    double apart_t = 0, apart_p = 0, apart_w = 0; /* peer mode: the drive, not counted */
    for (int i = 0; i < steps; i++) {
      if (peer_mode) {
        double a = bu_thread_cpu(self), b = bu_process_cpu(), c = bu_now();
        drive(&s);
        apart_t += bu_thread_cpu(self) - a;
        apart_p += bu_process_cpu() - b;
        apart_w += bu_now() - c;
        morsim__physics_step(s.p, DT);
      } else {
        step(&s);
      }
    }
    double t1 = bu_thread_cpu(self) - apart_t, p1 = bu_process_cpu() - apart_p, w1 = bu_now() - apart_w;
    th[r] = (t1 - t0) / steps / per * 1e6;
    pr[r] = (p1 - p0) / steps / per * 1e6;
    wa[r] = (w1 - w0) / steps / per * 1e6;
  }
  result res = {bu_median(th, (size_t)reps), bu_min(th, (size_t)reps), bu_max(th, (size_t)reps),
                bu_median(pr, (size_t)reps), bu_median(wa, (size_t)reps), speed_error(&s), lowest_z(&s)};
  free_scene(&s);
  return res;
}

static int same_bits(const variant *v) {
  double *pos[2];
  int n = 1000;
  for (int k = 0; k < 2; k++) {
    scene s;
    make_scene(&s, v, n, n);
    for (int i = 0; i < 120; i++) step(&s);
    pos[k] = malloc((size_t)n * 3 * sizeof(double));
    if (!pos[k]) bu_die("out of memory");
    for (int i = 0; i < n; i++) {
      morsim__xform t;
      morsim__body_get_xform(s.moving[i], &t);
      memcpy(pos[k] + 3 * i, t.p, sizeof t.p);
    }
    free_scene(&s);
  }
  int same = memcmp(pos[0], pos[1], (size_t)n * 3 * sizeof(double)) == 0;
  free(pos[0]);
  free(pos[1]);
  return same;
}

static int picked(const char *list, const char *name) {
  if (!list) return 1;
  size_t len = strlen(name);
  for (const char *p = list; *p;) {
    const char *e = strchr(p, ',');
    size_t l = e ? (size_t)(e - p) : strlen(p);
    if (l == len && strncmp(p, name, len) == 0) return 1;
    if (!e) break;
    p = e + 1;
  }
  return 0;
}

int main(int argc, char **argv) {
  bu_init();
  int ns[16], nn = 0;
  const char *list = argc > 1 ? argv[1] : "100,1000,3000,10000";
  for (const char *p = list; *p && nn < 16;) {
    ns[nn++] = atoi(p);
    const char *e = strchr(p, ',');
    if (!e) break;
    p = e + 1;
  }
  int reps = argc > 2 ? atoi(argv[2]) : 7;
  if (reps < 1) reps = 1;
  const char *which = argc > 3 ? argv[3] : NULL;
  peer_mode = argc > 4 && strcmp(argv[4], "peers") == 0;
  if (peer_mode) spacing = 1.5;
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) < 0) load[0] = -1;
  morsim__physics *probe = morsim__physics_new(9.81, 1, 1000);
  morsim__physics_tuning dt;
  morsim__physics_get_tuning(probe, &dt);
  morsim__physics_free(probe);
  printf("load average at start: %.2f %.2f %.2f; reps %d; defaults at 1,000 bodies: space %d, "
         "iterations %d, threads %d\n",
         load[0], load[1], load[2], reps, (int)dt.space, dt.iterations, dt.threads);
  if (peer_mode)
    printf("bench/scale/peers.py's scene: N boxes on a 1.5 m grid at v 0.5, w 0.2, the step call "
           "alone\n");
  printf("us per moving body per 60 Hz step (N moving + N resting), medians of %d batches\n", reps);
  printf("%-6s %6s %9s %9s %9s %9s %9s %8s %7s %8s\n", "var", "N", "thread", "min", "max", "process",
         "wall", "err m/s", "min z", "/base");
  for (int k = 0; k < nn; k++) {
    int n = ns[k];
    double base = 0;
    for (size_t vi = 0; vi < NVARIANTS; vi++) {
      const variant *v = &variants[vi];
      if (!picked(which, v->name) && vi != 0) continue;
      result r = measure(v, n, peer_mode ? 0 : n, reps);
      if (vi == 0) base = r.thread_us;
      printf("%-6s %6d %9.3f %9.3f %9.3f %9.3f %9.3f %8.4f %7.3f %8.3f\n", v->name, n, r.thread_us,
             r.thread_min, r.thread_max, r.proc_us, r.wall_us, r.err, r.z,
             base > 0 ? r.thread_us / base : 0.0);
      fflush(stdout);
    }
    if (peer_mode) continue;
    variant rest = variants[0];
    rest.name = "rest";
    result r = measure(&rest, 0, n, reps);
    printf("%-6s %6d %9.3f %9.3f %9.3f %9.3f %9.3f   (N resting only, us per resting body)\n", "rest",
           n, r.thread_us, r.thread_min, r.thread_max, r.proc_us, r.wall_us);
    fflush(stdout);
  }
  if (peer_mode) return 0;
  printf("determinism (1,000 + 1,000 boxes, 120 steps, twice from scratch):");
  for (size_t vi = 0; vi < NVARIANTS; vi++)
    if (picked(which, variants[vi].name) || vi == 0)
      printf(" %s %s;", variants[vi].name, same_bits(&variants[vi]) ? "same bits" : "DIFFERENT");
  printf("\n");
  return 0;
}
