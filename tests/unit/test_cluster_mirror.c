/* Unit tests for the cluster's exact dead reckoning of kinematic robots
 * (lib/cluster/mirror.c, physics/physics.h, doc/cluster.md "The DDS
 * side"): two nodes in one process on real Cyclone DDS (loopback), as
 * tests/unit/test_cluster.c runs them, both guests on one host uv loop
 * driven pass by pass.
 *
 * The scene: ra (node a, at rest); rb, rc and rw (node b), all kinematic
 * ATRVs; rb and rc with a MotionVW each (services). rb drives a circle;
 * rc drives straight into rw, which is at rest in its way, then backs off.
 * Each world's poses are sampled after every pass by its tick: a's ghost
 * of a b robot at a's tick t is compared with b's robot at b's tick t. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "morsim/uv.h"
#include "physics/kinematic.h"
#include "physics/physics.h"
#include "physics/query.h"
#include "cluster_support.h"
#include "unit_support.h"
#include "world/world.h"

static uv_loop_t loop;
static int domain_id = 1;

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void add_robot(morsim_world *w, const char *name, const char *node, double x, double y) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", name), 0);
  morsim_pose p = {x, y, 0.1, 0, 0, 0};
  ck_assert_int_eq(morsim_object_set_pose(w, name, &p), 0);
  ck_assert_int_eq(morsim_robot_set_node(w, name, node), 0);
  ck_assert_int_eq(morsim_robot_set_kinematic(w, name, 1), 0);
}

static morsim_world *node_world(const char *node) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_time_strategy(w, MORSIM_TIME_UNTHROTTLED), 0);
  add_robot(w, "ra", "a", 0.0, 0.0);
  add_robot(w, "rb", "b", 0.0, 10.0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "rb.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "rb.motion"), 0);
  add_robot(w, "rc", "b", 0.0, -10.0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "rc.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "rc.motion"), 0);
  add_robot(w, "rw", "b", 3.0, -10.0);
  ck_assert_int_eq(morsim_world_set_cluster_node(w, node), 0);
  ck_assert_int_eq(morsim_world_set_cluster_domain(w, domain_id), 0);
  ck_assert_int_eq(morsim_world_set_cluster_time(w, MORSIM_CLUSTER_LOCKSTEP, 0), 0);
  return w;
}

static void pass(void) {
  uv_run(&loop, UV_RUN_NOWAIT);
  usleep(200);
}

static uint64_t ticks(morsim_world *w) { return morsim_world_tick_count(w); }

/* A robot's pose, bit for bit (its body's). */
static morsim__xform xform(morsim_world *w, const char *name) {
  morsim__object *o = morsim__world_find(w, name);
  ck_assert_ptr_nonnull(o);
  ck_assert_ptr_nonnull(o->body);
  morsim__xform x;
  morsim__body_get_xform(o->body, &x);
  return x;
}

#define MAXT 2048
typedef struct hist {
  morsim__xform x[MAXT];
  unsigned char have[MAXT];
} hist;

static void take(hist *h, morsim_world *w, const char *name) {
  uint64_t t = ticks(w);
  if (t >= MAXT) return;
  h->x[t] = xform(w, name);
  h->have[t] = 1;
}

static double b_bytes_sent(morsim_world *b) {
  cJSON *j = us_req_json(b, "cs", "cs cluster status");
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(j, "state_bytes_sent");
  ck_assert(cJSON_IsNumber(v));
  double d = v->valuedouble;
  cJSON_Delete(j);
  return d;
}

/* Passes until both worlds reach tick `until`, sampling `name` on a (the
 * ghost) and b (the owner). */
static void run_to(morsim_world *a, morsim_world *b, const char *name, hist *ha, hist *hb, uint64_t until) {
  double deadline = now_s() + 10.0;
  while (ticks(a) < until || ticks(b) < until) {
    ck_assert_msg(now_s() < deadline, "timed out at ticks %llu/%llu, waiting for %llu",
                  (unsigned long long)ticks(a), (unsigned long long)ticks(b), (unsigned long long)until);
    pass();
    take(ha, a, name);
    take(hb, b, name);
  }
}

static int same_xform(const morsim__xform *x, const morsim__xform *y) {
  return memcmp(x->p, y->p, sizeof x->p) == 0 && memcmp(x->R, y->R, sizeof x->R) == 0;
}

/* Ticks [from, to) sampled on both: how many, and how many differ. */
static void compare(const hist *ha, const hist *hb, uint64_t from, uint64_t to, int *both, int *differ,
                    double *worst) {
  *both = *differ = 0;
  *worst = 0;
  for (uint64_t t = from; t < to && t < MAXT; t++) {
    if (!ha->have[t] || !hb->have[t]) continue;
    (*both)++;
    if (!same_xform(&ha->x[t], &hb->x[t])) {
      (*differ)++;
      double d = hypot(ha->x[t].p[0] - hb->x[t].p[0], ha->x[t].p[1] - hb->x[t].p[1]);
      if (d > *worst) *worst = d;
    }
  }
}

static void start(morsim_world **a, morsim_world **b) {
  ck_assert_int_eq(uv_loop_init(&loop), 0);
  *a = node_world("a");
  *b = node_world("b");
  ck_assert_int_eq(morsim_world_attach(*a, &loop), 0);
  ck_assert_int_eq(morsim_world_attach(*b, &loop), 0);
}

static void stop(morsim_world *a, morsim_world *b) {
  ck_assert_int_eq(morsim_world_detach(a), 0);
  morsim_world_free(a);
  ck_assert_int_eq(morsim_world_detach(b), 0);
  morsim_world_free(b);
  for (int i = 0; i < 100 && uv_run(&loop, UV_RUN_NOWAIT); i++) {
  }
  ck_assert_int_eq(uv_loop_close(&loop), 0);
}

/* rb on a steady circle: a's ghost is b's rb bit for bit at every tick
 * both were sampled at (not a tick behind), while b sends no record of it
 * but the keyframes (every 60 ticks: rb, rc and rw, 76 bytes each); a
 * change of command is corrected within one tick, and exact again after. */
START_TEST(steady_command_ghost_exact_and_free) {
  morsim_world *a, *b;
  start(&a, &b);
  static hist ha, hb;
  memset(&ha, 0, sizeof ha);
  memset(&hb, 0, sizeof hb);
  run_to(a, b, "rb", &ha, &hb, 5);
  US_REQ_EQ(b, "m1 rb.motion set_speed [0.5, 0.2]", "m1 SUCCESS\n");
  uint64_t t0 = ticks(b) + 3;
  run_to(a, b, "rb", &ha, &hb, t0);
  double bytes0 = b_bytes_sent(b);
  uint64_t t1 = t0 + 240;
  run_to(a, b, "rb", &ha, &hb, t1);
  double bytes1 = b_bytes_sent(b);
  int both, differ;
  double worst;
  compare(&ha, &hb, t0, t1, &both, &differ, &worst);
  ck_assert_msg(both >= 60, "only %d ticks sampled on both nodes", both);
  ck_assert_msg(differ == 0, "%d of %d ticks: a's ghost of rb is not b's rb (worst %g m)", differ, both, worst);
  /* It did move: a quarter of the circle and more. */
  morsim__xform g = xform(a, "rb");
  ck_assert_double_gt(hypot(g.p[0], g.p[1] - 10.0), 1.0);
  /* 240 ticks: 4 or 5 keyframes of 3 robots (b sent every tick before:
   * 240 x 56 bytes for rb alone). */
  double sent = bytes1 - bytes0;
  ck_assert_msg(sent <= 5 * 3 * 76, "b sent %g bytes of records in 240 ticks", sent);

  /* A new command: a's ghost is off for at most one tick, by at most that
   * tick's motion, and exact again. */
  US_REQ_EQ(b, "m2 rb.motion set_speed [0.8, -0.3]", "m2 SUCCESS\n");
  uint64_t t2 = ticks(b);
  uint64_t t3 = t2 + 120;
  run_to(a, b, "rb", &ha, &hb, t3);
  compare(&ha, &hb, t2, t3, &both, &differ, &worst);
  ck_assert_int_ge(both, 30);
  ck_assert_msg(differ <= 1, "%d ticks off after a new command", differ);
  ck_assert_double_le(worst, 0.8 / 60.0 + 1e-9);
  compare(&ha, &hb, t2 + 3, t3, &both, &differ, &worst);
  ck_assert_int_eq(differ, 0);
  stop(a, b);
}
END_TEST

/* rc drives into rw (both b's, rw at rest): b's contact stops it, which
 * its prediction did not know, so b sends rc's record at every tick in
 * contact; a's ghost is never more than a tick's motion off (the
 * correction comes with b's next state; none when b is a tick ahead and
 * its state is in before a's step), and once rc backs off on a steady
 * command, exact again. */
START_TEST(collision_corrected_within_a_tick) {
  morsim_world *a, *b;
  start(&a, &b);
  static hist ha, hb;
  memset(&ha, 0, sizeof ha);
  memset(&hb, 0, sizeof hb);
  run_to(a, b, "rc", &ha, &hb, 5);
  US_REQ_EQ(b, "c1 rc.motion set_speed [1.0, 0.0]", "c1 SUCCESS\n");
  uint64_t t0 = ticks(b);
  /* 3 m to rw, about 1.8 m to contact at 1 m/s: well stuck after 3 s. */
  uint64_t t1 = t0 + 150;
  run_to(a, b, "rc", &ha, &hb, t1);
  /* Stuck against rw: each tick's push is a record (the prediction drove
   * on into rw), 76 bytes. */
  double bytes0 = b_bytes_sent(b);
  uint64_t tb0 = ticks(b);
  run_to(a, b, "rc", &ha, &hb, t1 + 60);
  double pushed = (b_bytes_sent(b) - bytes0) / 76.0;
  uint64_t stuck = ticks(b) - tb0;
  ck_assert_msg(pushed >= (double)stuck, "%g records in %llu ticks in contact", pushed, (unsigned long long)stuck);
  t1 += 60;
  morsim__xform own = xform(b, "rc");
  ck_assert_double_lt(own.p[0], 2.5); /* stopped by rw (without it: 3 m) */
  ck_assert_double_gt(own.p[0], 1.0);
  int both, differ;
  double worst;
  compare(&ha, &hb, t0, t1, &both, &differ, &worst);
  ck_assert_int_ge(both, 60);
  ck_assert_double_le(worst, 1.0 / 60.0 + 1e-9);
  /* Before the contact, exact. */
  compare(&ha, &hb, t0 + 3, t0 + 60, &both, &differ, &worst);
  ck_assert_int_eq(differ, 0);
  /* Backing off: exact again within a tick. */
  US_REQ_EQ(b, "c2 rc.motion set_speed [-0.5, 0.0]", "c2 SUCCESS\n");
  uint64_t t2 = ticks(b);
  run_to(a, b, "rc", &ha, &hb, t2 + 120);
  compare(&ha, &hb, t2 + 3, t2 + 120, &both, &differ, &worst);
  ck_assert_int_ge(both, 30);
  ck_assert_msg(differ == 0, "%d of %d ticks off after backing off (worst %g m)", differ, both, worst);
  stop(a, b);
}
END_TEST

/* ---- lazy ghosts (kinematic.c, doc/cluster.md "Lazy ghosts"), in the
 * physics alone: scene L has a ghost far from its node's bodies (lazy:
 * not stepped until something needs it), scene E the same ghost kept
 * eager by a resting body of the node near its start. Both are stepped
 * alike; every read of L's ghost, a radius query that sees it, and the
 * contact when it reaches the node's moving robot must give E's bits. */
#define LDT (1.0 / 60.0)
static int tag_g, tag_a;

typedef struct lscene {
  morsim__physics *p;
  morsim__body *a, *g, *keeper;
  morsim__query *q;
} lscene;

static morsim__body *lbody(morsim__physics *p, double x, double y, double yaw) {
  morsim__body_desc d = {.mass = 10, .shape = MORSIM__SHAPE_BOX, .size = {1.0, 0.8, 0.5},
                         .friction = 0.5, .ground_robot = 1, .kinematic = 1};
  morsim__xform x0;
  const double c = cos(yaw), s = sin(yaw);
  const double R[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
  memcpy(x0.R, R, sizeof R);
  x0.p[0] = x, x0.p[1] = y, x0.p[2] = 0.25;
  morsim__body *b = morsim__physics_add_body(p, &d, &x0);
  ck_assert_ptr_nonnull(b);
  return b;
}

static morsim__motion_state lstate(double x, double y, double yaw, double v, double w) {
  morsim__motion_state st = {{x, y, 0.25}, yaw, cos(yaw), sin(yaw), {v, 0.0, w}};
  return st;
}

/* A (the node's robot) drives +x from the origin; G (the ghost) comes
 * from x = 60 the other way on a wide arc, held `lag` steps first; the
 * keeper rests at (60, 4) in E, at (-60, 4) in L (the same body, index
 * and motion: only where it rests differs). */
static void lscene_make(lscene *s, int eager, long lag) {
  s->p = morsim__physics_new(9.81, 1, 8);
  ck_assert_ptr_nonnull(s->p);
  s->a = lbody(s->p, 0.0, 0.0, 0.0);
  s->g = lbody(s->p, 60.0, 0.3, M_PI);
  s->keeper = lbody(s->p, eager ? 60.0 : -60.0, 4.0, 0.0);
  morsim__body_set_owner(s->a, &tag_a);
  morsim__body_set_owner(s->g, &tag_g);
  const double lin[3] = {0.5, 0, 0}, ang[3] = {0, 0, 0};
  morsim__body_set_velocity(s->a, lin, ang);
  morsim__motion_state st = lstate(60.0, 0.3, M_PI - 0.01, 1.0, 0.0004);
  ck_assert_int_eq(morsim__body_set_ghost_motion(s->g, &st, lag, LDT), 0);
  s->q = morsim__query_new(s->p, MORSIM__QUERY_ODE);
  ck_assert_ptr_nonnull(s->q);
}

static void lscene_free(lscene *s) {
  morsim__query_free(s->q);
  morsim__physics_free(s->p);
}

static int lazies(const lscene *s) { return morsim__kin_lazy_count(morsim__physics_kin(s->p)); }

static void same_pose(morsim__body *x, morsim__body *y, const char *what, int step) {
  morsim__xform a, b;
  morsim__body_get_xform(x, &a);
  morsim__body_get_xform(y, &b);
  ck_assert_msg(memcmp(a.p, b.p, sizeof a.p) == 0 && memcmp(a.R, b.R, sizeof a.R) == 0,
                "%s at step %d: (%.17g, %.17g) against (%.17g, %.17g)", what, step, a.p[0], a.p[1], b.p[0],
                b.p[1]);
}

START_TEST(lazy_ghost_equals_eager) {
  static lscene e, l;
  long lag = _i; /* 0, and a state 2 ticks ahead of this node (held) */
  lscene_make(&e, 1, lag);
  lscene_make(&l, 0, lag);
  ck_assert_int_eq(lazies(&e), 0);
  ck_assert_int_eq(lazies(&l), 1);
  int pushed_at = -1, woke_at = -1;
  for (int step = 1; step <= 3000; step++) {
    morsim__physics_step(e.p, LDT);
    morsim__physics_step(l.p, LDT);
    ck_assert_int_eq(lazies(&e), 0);
    if (woke_at < 0 && lazies(&l) == 0) woke_at = step;
    /* A, the node's own robot, bit for bit at every step. */
    same_pose(e.a, l.a, "the node's robot", step);
    morsim__xform xa;
    morsim__body_get_xform(l.a, &xa);
    if (pushed_at < 0 && fabs(xa.p[1]) > 1e-6) pushed_at = step;
    if (step == 600) { /* a read of the lazy ghost's pose: caught up, still lazy */
      same_pose(e.g, l.g, "the ghost's pose", step);
      ck_assert_int_eq(lazies(&l), 1);
      double le[3], ae[3], ll[3], al[3];
      morsim__body_get_velocity(e.g, le, ae);
      morsim__body_get_velocity(l.g, ll, al);
      ck_assert(memcmp(le, ll, sizeof le) == 0 && memcmp(ae, al, sizeof ae) == 0);
    }
    if (step == 900) { /* a proximity query that sees it */
      morsim__xform xg;
      morsim__body_get_xform(e.g, &xg);
      const double pt[3] = {xg.p[0] - 3.0, xg.p[1] + 1.0, 0.25};
      morsim__near ne[4], nl[4];
      int n1 = morsim__query_radius(e.q, pt, 6.0, NULL, ne, 4);
      int n2 = morsim__query_radius(l.q, pt, 6.0, NULL, nl, 4);
      ck_assert_int_eq(n1, n2);
      int seen = 0;
      for (int i = 0; i < n1 && i < 4; i++) {
        ck_assert_ptr_eq(ne[i].owner, nl[i].owner);
        ck_assert_msg(ne[i].distance == nl[i].distance, "%.17g against %.17g", ne[i].distance, nl[i].distance);
        seen |= nl[i].owner == &tag_g;
      }
      ck_assert_msg(seen, "the query does not see the ghost");
      ck_assert_int_eq(lazies(&l), 1);
    }
  }
  /* It woke (was stepped) before it reached A, and A was pushed by it. */
  ck_assert_msg(woke_at > 900 && woke_at < 2300, "woke at step %d", woke_at);
  ck_assert_msg(pushed_at > woke_at, "pushed at step %d, woke at %d", pushed_at, woke_at);
  same_pose(e.g, l.g, "the ghost after the contact", 3000);
  lscene_free(&e);
  lscene_free(&l);
}
END_TEST

/* A record applied to a lazy ghost replaces its state (no catch-up), and
 * mutators on it (hold) work on its current state. */
START_TEST(lazy_ghost_new_record_and_hold) {
  static lscene e, l;
  lscene_make(&e, 1, 0);
  lscene_make(&l, 0, 0);
  for (int step = 1; step <= 400; step++) {
    morsim__physics_step(e.p, LDT);
    morsim__physics_step(l.p, LDT);
  }
  ck_assert_int_eq(lazies(&l), 1);
  morsim__motion_state st = lstate(70.0, -2.0, 2.0, 0.7, -0.3);
  ck_assert_int_eq(morsim__body_set_ghost_motion(e.g, &st, -3, LDT), 0);
  ck_assert_int_eq(morsim__body_set_ghost_motion(l.g, &st, -3, LDT), 0);
  ck_assert_int_eq(lazies(&l), 1);
  for (int step = 401; step <= 700; step++) {
    morsim__physics_step(e.p, LDT);
    morsim__physics_step(l.p, LDT);
  }
  same_pose(e.g, l.g, "the ghost after a new record", 700);
  morsim__body_hold(e.g, 0);
  morsim__body_hold(l.g, 0);
  ck_assert_int_eq(lazies(&l), 0);
  for (int step = 701; step <= 720; step++) {
    morsim__physics_step(e.p, LDT);
    morsim__physics_step(l.p, LDT);
  }
  same_pose(e.g, l.g, "the ghost held", 720);
  lscene_free(&e);
  lscene_free(&l);
}
END_TEST

static Suite *suite(void) {
  Suite *s = suite_create("cluster_mirror");
  TCase *t = tcase_create("dds");
  tcase_set_timeout(t, 30);
  tcase_add_test(t, steady_command_ghost_exact_and_free);
  tcase_add_test(t, collision_corrected_within_a_tick);
  suite_add_tcase(s, t);
  TCase *lz = tcase_create("lazy");
  tcase_add_loop_test(lz, lazy_ghost_equals_eager, 0, 3);
  tcase_add_test(lz, lazy_ghost_new_record_and_hold);
  suite_add_tcase(s, lz);
  return s;
}

int main(void) {
  us_cluster_private_domain(117); /* not test_cluster's domain */
  SRunner *r = srunner_create(suite());
  srunner_run_all(r, CK_NORMAL);
  int failed = srunner_ntests_failed(r);
  srunner_free(r);
  return failed ? 1 : 0;
}
