/* Unit tests for kinematic ground bodies (lib/physics/kinematic.c, the
 * model in kinematic.h): the exact integration of a drive (straight, an
 * arc, a spin), the drive's end, set_velocity, hold, set_xform and reset;
 * disc against disc (two moving, one at rest), a box against a static box
 * and a static mesh; scene queries seeing a kinematic body (ray, scan,
 * radius, both back-ends); the same inputs giving the same bits. And over
 * the C API: a kinematic robot driven by MotionVW, its Pose and Odometry,
 * selected per robot and for the whole world. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "physics/kinematic.h"
#include "physics/physics.h"
#include "physics/query.h"
#include "unit_support.h"
#include "world/world.h"

#define DT (1.0 / 60.0)

static const morsim__body_desc atrv = {
    .mass = 20.0, .size = {1.14, 0.67, 0.73}, .box_offset = {0, 0, -0.10 + 0.73 / 2},
    .friction = 0.5, .ground_robot = 1, .kinematic = 1};

static morsim__xform at(double x, double y, double z, double yaw) {
  morsim__xform t;
  double p[3] = {x, y, z};
  morsim__xform_from_euler(&t, p, 0, 0, yaw);
  return t;
}

static double yaw_of(const morsim__xform *t) { return atan2(t->R[3], t->R[0]); }

START_TEST(test_straight_and_arc) {
  morsim__physics *p = morsim__physics_new(9.81, 1, 4);
  morsim__xform s = at(1, 2, 0.1, 0);
  morsim__body *b = morsim__physics_add_body(p, &atrv, &s);
  ck_assert_ptr_nonnull(b);
  ck_assert(morsim__body_is_kinematic(b));
  ck_assert(!morsim__body_awake(b));
  /* 1 m/s along x for 2 s: 2 m, z untouched, no gravity. */
  double v[3] = {1, 0, 0}, w[3] = {0, 0, 0};
  for (int i = 0; i < 120; i++) {
    morsim__body_drive(b, v, w, 1);
    morsim__physics_step(p, DT);
  }
  morsim__xform t;
  morsim__body_get_xform(b, &t);
  ck_assert_double_eq_tol(t.p[0], 3.0, 1e-9);
  ck_assert_double_eq_tol(t.p[1], 2.0, 1e-12);
  ck_assert_double_eq_tol(t.p[2], 0.1, 1e-12);
  /* The drive's steps are over: it stops at once, no coasting. */
  morsim__physics_step(p, DT);
  morsim__body_get_xform(b, &t);
  ck_assert_double_eq_tol(t.p[0], 3.0, 1e-9);
  ck_assert(!morsim__body_awake(b));
  /* An arc: v = 1, w = 0.5 for pi s (a half turn of radius 2), with the
   * command in the world frame turning with the robot (as apply_speed
   * rotates the body-frame command each tick). */
  morsim__body_reset(b);
  int n = (int)lround(M_PI / 0.5 / DT); /* 377 ticks ~ 6.283 s, a half circle at w = 0.5 */
  for (int i = 0; i < n; i++) {
    morsim__body_get_xform(b, &t);
    double y = yaw_of(&t), vw[3] = {cos(y), sin(y), 0}, ww[3] = {0, 0, 0.5};
    morsim__body_drive(b, vw, ww, 1);
    morsim__physics_step(p, DT);
  }
  morsim__body_get_xform(b, &t);
  double th = 0.5 * n * DT; /* the angle turned */
  ck_assert_double_eq_tol(t.p[0], 1 + 2 * sin(th), 1e-9);
  ck_assert_double_eq_tol(t.p[1], 2 + 2 * (1 - cos(th)), 1e-9);
  ck_assert_double_eq_tol(remainder(yaw_of(&t) - th, 2 * M_PI), 0, 1e-9);
  /* Velocity read back: world frame. */
  double vw[3] = {0, 1, 0}, ww[3] = {0, 0, 0.25}, lin[3], ang[3];
  morsim__body_drive(b, vw, ww, 3);
  morsim__body_get_velocity(b, lin, ang);
  ck_assert_double_eq_tol(lin[0], 0, 1e-12);
  ck_assert_double_eq_tol(lin[1], 1, 1e-12);
  ck_assert_double_eq_tol(ang[2], 0.25, 1e-12);
  ck_assert(morsim__body_awake(b));
  morsim__body_hold(b, 1);
  morsim__body_get_velocity(b, lin, ang);
  ck_assert_double_eq(lin[1], 0);
  ck_assert(!morsim__body_awake(b));
  /* set_velocity lasts until changed. */
  double sv[3] = {0.5, 0, 0};
  morsim__body_get_xform(b, &t);
  double x0 = t.p[0], y0 = t.p[1];
  morsim__body_set_velocity(b, sv, NULL);
  morsim__physics_step(p, 1.0);
  morsim__physics_step(p, 1.0);
  morsim__body_get_xform(b, &t);
  ck_assert_double_eq_tol(hypot(t.p[0] - x0, t.p[1] - y0), 1.0, 1e-9);
  /* Forces do nothing; mass and inertia are the box's. */
  double f[3] = {1000, 0, 0};
  morsim__body_hold(b, 0);
  morsim__body_add_force(b, f, NULL);
  ck_assert_int_eq(morsim__body_hold_force(b, b, f, NULL, 5), 0);
  morsim__physics_step(p, DT);
  ck_assert(!morsim__body_awake(b));
  ck_assert_double_eq(morsim__body_mass(b), 20.0);
  double I[9];
  morsim__body_inertia(b, I);
  ck_assert_double_eq_tol(I[8], 20.0 / 12 * (1.14 * 1.14 + 0.67 * 0.67), 1e-5);
  /* Teleport and reset. */
  morsim__xform to = at(-5, 4, 0.1, 1.0);
  unsigned long m0 = morsim__physics_moves(p);
  ck_assert_int_eq(morsim__body_set_xform(b, &to), 0);
  ck_assert_uint_gt(morsim__physics_moves(p), m0);
  morsim__body_get_xform(b, &t);
  ck_assert_double_eq_tol(t.p[0], -5, 1e-12);
  ck_assert_double_eq_tol(yaw_of(&t), 1.0, 1e-12);
  morsim__xform far = at(2e5, 0, 0, 0);
  ck_assert_int_eq(morsim__body_set_xform(b, &far), -1);
  morsim__body_drive(b, v, w, 100);
  morsim__body_reset(b);
  morsim__physics_step(p, DT);
  morsim__body_get_xform(b, &t);
  ck_assert_double_eq_tol(t.p[0], 1, 1e-12);
  ck_assert_double_eq_tol(t.p[1], 2, 1e-12);
  ck_assert_double_eq_tol(yaw_of(&t), 0, 1e-12);
  /* Suspended and switched off: nothing moves. */
  morsim__physics_set_suspended(p, 1);
  morsim__body_drive(b, v, w, 100);
  morsim__physics_step(p, DT);
  morsim__physics_set_suspended(p, 0);
  morsim__body_set_dynamics(b, 0);
  morsim__body_drive(b, v, w, 100);
  morsim__physics_step(p, DT);
  morsim__body_get_xform(b, &t);
  ck_assert_double_eq_tol(t.p[0], 1, 1e-12);
  morsim__physics_free(p);
}
END_TEST

static double centre_distance(morsim__body *a, morsim__body *b) {
  morsim__xform ta, tb;
  morsim__body_get_xform(a, &ta);
  morsim__body_get_xform(b, &tb);
  return hypot(ta.p[0] - tb.p[0], ta.p[1] - tb.p[1]);
}

START_TEST(test_disc_contacts) {
  morsim__physics *p = morsim__physics_new(9.81, 1, 4);
  double r = hypot(0.57, 0.335); /* the disc around an ATRV's footprint */
  morsim__xform sa = at(-2, 0, 0.1, 0), sb = at(2, 0, 0.1, M_PI);
  morsim__body *a = morsim__physics_add_body(p, &atrv, &sa), *b = morsim__physics_add_body(p, &atrv, &sb);
  double fa[3] = {1, 0, 0}, fb[3] = {-1, 0, 0}, z[3] = {0, 0, 0};
  /* Head on, both moving: they stop touching, each pushed back by half. */
  for (int i = 0; i < 300; i++) {
    morsim__body_drive(a, fa, z, 1);
    morsim__body_drive(b, fb, z, 1);
    morsim__physics_step(p, DT);
    ck_assert_double_ge(centre_distance(a, b), 2 * r - 1e-6);
  }
  morsim__xform ta, tb;
  morsim__body_get_xform(a, &ta);
  morsim__body_get_xform(b, &tb);
  ck_assert_double_eq_tol(ta.p[0], -r, 1e-6);
  ck_assert_double_eq_tol(tb.p[0], r, 1e-6);
  ck_assert_double_eq_tol(ta.p[1], 0, 1e-12);
  /* Into one at rest: the moving one stops, the other is not pushed. */
  morsim__body_reset(a);
  morsim__body_reset(b);
  for (int i = 0; i < 400; i++) {
    morsim__body_drive(a, fa, z, 1);
    morsim__physics_step(p, DT);
    ck_assert_double_ge(centre_distance(a, b), 2 * r - 1e-6);
  }
  morsim__body_get_xform(a, &ta);
  morsim__body_get_xform(b, &tb);
  ck_assert_double_eq_tol(tb.p[0], 2, 1e-12);
  ck_assert_double_eq_tol(ta.p[0], 2 - 2 * r, 1e-6);
  morsim__physics_free(p);
}
END_TEST

START_TEST(test_static_box_and_mesh) {
  morsim__physics *p = morsim__physics_new(9.81, 1, 4);
  /* A wall: a 0.2 m thick box across x = 3 (its face at x = 2.9). */
  morsim__static_desc wall = {.shape = MORSIM__SHAPE_BOX, .size = {0.2, 10, 2}, .friction = 0.5};
  morsim__xform wp = at(3, 0, 1, 0);
  ck_assert_ptr_nonnull(morsim__physics_add_static(p, &wall, &wp));
  morsim__xform s = at(0, 0, 0.1, 0);
  morsim__body *b = morsim__physics_add_body(p, &atrv, &s);
  double v[3] = {1, 0, 0}, z[3] = {0, 0, 0};
  for (int i = 0; i < 400; i++) {
    morsim__body_drive(b, v, z, 1);
    morsim__physics_step(p, DT);
  }
  morsim__xform t;
  morsim__body_get_xform(b, &t);
  /* Its front face (x + 0.57) against the wall's, not through it. */
  ck_assert_double_eq_tol(t.p[0] + 0.57, 2.9, 1e-6);
  ck_assert_double_eq_tol(t.p[1], 0, 1e-9);
  /* Along the wall, sliding: it still moves in y. */
  double vy[3] = {1, 1, 0};
  for (int i = 0; i < 60; i++) {
    morsim__body_drive(b, vy, z, 1);
    morsim__physics_step(p, DT);
  }
  morsim__body_get_xform(b, &t);
  ck_assert_double_le(t.p[0] + 0.57, 2.9 + 1e-6);
  ck_assert_double_gt(t.p[1], 0.9);
  /* A mesh wall (two triangles in the plane y = -3) stops it too. */
  double verts[] = {-5, -3, 0, 5, -3, 0, 5, -3, 2, -5, -3, 2};
  unsigned tris[] = {0, 1, 2, 0, 2, 3};
  morsim__static_desc mesh = {.shape = MORSIM__SHAPE_MESH, .vertices = verts, .n_vertices = 4,
                              .triangles = tris, .n_triangles = 2};
  morsim__xform o = at(0, 0, 0, 0);
  ck_assert_ptr_nonnull(morsim__physics_add_static(p, &mesh, &o));
  morsim__body_reset(b);
  double down[3] = {0, -1, 0};
  for (int i = 0; i < 400; i++) {
    morsim__body_drive(b, down, z, 1);
    morsim__physics_step(p, DT);
  }
  morsim__body_get_xform(b, &t);
  ck_assert_double_gt(t.p[1] - 0.335, -3.0 - 0.05);
  ck_assert_double_lt(t.p[1], -2.0);
  morsim__physics_free(p);
}
END_TEST

/* A dynamic (ODE) body against a kinematic robot: stopped by it as by a
 * wall, the robot not pushed; one dropped on it rests on its top; a
 * kinematic robot driven into the dynamic body is stopped too. */
START_TEST(test_dynamic_meets_kinematic) {
  morsim__physics *p = morsim__physics_new(9.81, 1, 4);
  morsim__body_desc dyn = atrv;
  dyn.kinematic = 0;
  morsim__xform sk = at(3, 0, 0.1, 0), sd = at(0, 0, 0.1, 0);
  morsim__body *k = morsim__physics_add_body(p, &atrv, &sk);
  morsim__body *d = morsim__physics_add_body(p, &dyn, &sd);
  ck_assert(morsim__body_is_kinematic(k) && !morsim__body_is_kinematic(d));
  double v[3] = {1, 0, 0}, z[3] = {0, 0, 0};
  for (int i = 0; i < 300; i++) { /* 5 s at 1 m/s: 3.9 m past the robot's far face */
    morsim__body_drive(d, v, z, 1);
    morsim__physics_step(p, DT);
  }
  morsim__xform tk, td;
  morsim__body_get_xform(k, &tk);
  morsim__body_get_xform(d, &td);
  ck_assert_double_eq_tol(tk.p[0], 3, 1e-12); /* not pushed */
  ck_assert_double_eq_tol(tk.p[1], 0, 1e-12);
  /* Its front face (x + 0.57) at the robot's back face (3 - 0.57), within
   * the contacts' softness; before, it drove through to x = 5. */
  ck_assert_double_lt(td.p[0] + 0.57, 3 - 0.57 + 0.02);
  ck_assert_double_gt(td.p[0] + 0.57, 3 - 0.57 - 0.10);
  /* A box dropped on the robot rests on its top (z = 0.1 - 0.10 + 0.73). */
  morsim__body_desc crate = {.mass = 2.0, .size = {0.3, 0.3, 0.3}, .friction = 0.5};
  morsim__xform sc = at(3, 0, 1.5, 0);
  morsim__body *c = morsim__physics_add_body(p, &crate, &sc);
  for (int i = 0; i < 180; i++) morsim__physics_step(p, DT);
  morsim__xform tc;
  morsim__body_get_xform(c, &tc);
  ck_assert_double_eq_tol(tc.p[2], 0.73 + 0.15, 0.02);
  /* The kinematic robot driven back into the dynamic one: stopped by it. */
  double back[3] = {-1, 0, 0};
  for (int i = 0; i < 120; i++) {
    morsim__body_drive(k, back, z, 1);
    morsim__physics_step(p, DT);
  }
  morsim__body_get_xform(k, &tk);
  morsim__body_get_xform(d, &td);
  ck_assert_double_gt(tk.p[0] - 0.57, td.p[0] + 0.57 - 0.02);
  /* A cluster's ghost of a kinematic robot (moving, lazy or not) stops it
   * as well: d driven along y at 1 m/s behind one heading the same way at
   * 0.2 m/s. */
  morsim__body_desc gd = atrv;
  gd.ghost = 1;
  morsim__xform sg = at(td.p[0], 4, 0.1, M_PI / 2);
  morsim__body *g = morsim__physics_add_body(p, &gd, &sg);
  morsim__motion_state st = {.p = {td.p[0], 4, 0.1}, .yaw = M_PI / 2, .c = cos(M_PI / 2), .s = 1,
                             .v = {0.2, 0, 0}};
  ck_assert_int_eq(morsim__body_set_ghost_motion(g, &st, 0, DT), 0);
  double up[3] = {0, 1, 0};
  for (int i = 0; i < 480; i++) { /* 8 s: the ghost ends at y = 5.6 */
    morsim__body_drive(d, up, z, 1);
    morsim__physics_step(p, DT);
  }
  morsim__xform tg;
  morsim__body_get_xform(g, &tg);
  morsim__body_get_xform(d, &td);
  ck_assert_double_eq_tol(tg.p[1], 4 + 8 * 0.2, 1e-6); /* the ghost as its motion says */
  /* d's side face (y + 0.335) at the ghost's back face (y - 0.57). */
  ck_assert_double_lt(td.p[1] + 0.335, tg.p[1] - 0.57 + 0.02);
  ck_assert_double_gt(td.p[1] + 0.335, tg.p[1] - 0.57 - 0.10);
  morsim__physics_free(p);
}
END_TEST

START_TEST(test_queries_see_kinematic) {
  for (int be = 0; be < 2; be++) {
    morsim__query_backend backend = be ? MORSIM__QUERY_EMBREE : MORSIM__QUERY_ODE;
    if (backend == MORSIM__QUERY_EMBREE && !morsim__query_have_embree()) continue;
    morsim__physics *p = morsim__physics_new(9.81, 1, 4);
    int owner = 7;
    morsim__xform s = at(5, 0, 0.1, 0);
    morsim__body *b = morsim__physics_add_body(p, &atrv, &s);
    morsim__body_set_owner(b, &owner);
    morsim__query *q = morsim__query_new(p, backend);
    ck_assert_ptr_nonnull(q);
    double o[3] = {0, 0, 0.3}, d[3] = {1, 0, 0};
    morsim__ray_hit h;
    ck_assert_int_eq(morsim__query_ray(q, o, d, 20, NULL, &h), 1);
    ck_assert_ptr_eq(h.owner, &owner);
    ck_assert_int_eq(h.is_body, 1);
    ck_assert_double_eq_tol(h.distance, 5 - 0.57, 1e-6);
    /* It moves: the next query sees it where it is. */
    double v[3] = {1, 0, 0}, z[3] = {0, 0, 0};
    for (int i = 0; i < 60; i++) {
      morsim__body_drive(b, v, z, 1);
      morsim__physics_step(p, DT);
    }
    ck_assert_int_eq(morsim__query_ray(q, o, d, 20, NULL, &h), 1);
    ck_assert_double_eq_tol(h.distance, 6 - 0.57, 1e-6);
    void *ign[] = {&owner};
    morsim__query_filter f = {ign, 1};
    ck_assert_int_eq(morsim__query_ray(q, o, d, 20, &f, &h), 0);
    morsim__near near[4];
    double pt[3] = {6, 1, 0.3};
    ck_assert_int_ge(morsim__query_radius(q, pt, 1.0, NULL, near, 4), 1);
    int found = 0;
    for (int i = 0; i < 4 && !found; i++) found = near[i].owner == &owner;
    ck_assert(found);
    morsim__xform frame = at(0, 0, 0.3, 0);
    morsim__ray_hit scan[181];
    ck_assert_int_ge(morsim__query_scan(q, &frame, -M_PI / 2, M_PI / 180, 181, NULL, 1, 30, NULL, scan), 1);
    ck_assert_ptr_eq(scan[90].owner, &owner);
    morsim__query_free(q);
    morsim__physics_free(p);
  }
}
END_TEST

/* 200 robots in a ring driven to the centre, crowding: the same run twice
 * gives the same bits, and no two discs overlap by more than a little. */
static void crowd(double *out) {
  morsim__physics *p = morsim__physics_new(9.81, 3, 200);
  morsim__body *b[200];
  for (int i = 0; i < 200; i++) {
    double a = 2 * M_PI * i / 200;
    morsim__xform s = at(20 * cos(a), 20 * sin(a), 0.1, a + M_PI);
    b[i] = morsim__physics_add_body(p, &atrv, &s);
  }
  for (int k = 0; k < 1200; k++) {
    for (int i = 0; i < 200; i++) {
      morsim__xform t;
      morsim__body_get_xform(b[i], &t);
      double y = yaw_of(&t), v[3] = {cos(y), sin(y), 0}, w[3] = {0, 0, 0.1 * (i % 3 - 1)};
      morsim__body_drive(b[i], v, w, 1);
    }
    morsim__physics_step(p, DT);
  }
  for (int i = 0; i < 200; i++) {
    morsim__xform t;
    morsim__body_get_xform(b[i], &t);
    out[3 * i] = t.p[0];
    out[3 * i + 1] = t.p[1];
    out[3 * i + 2] = yaw_of(&t);
  }
  double worst = 0, r = hypot(0.57, 0.335);
  for (int i = 0; i < 200; i++)
    for (int j = i + 1; j < 200; j++) {
      double o = 2 * r - hypot(out[3 * i] - out[3 * j], out[3 * i + 1] - out[3 * j + 1]);
      if (o > worst) worst = o;
    }
  out[600] = worst;
  morsim__physics_free(p);
}

START_TEST(test_determinism_and_crowding) {
  static double a[601], b[601];
  crowd(a);
  crowd(b);
  ck_assert_int_eq(memcmp(a, b, sizeof a), 0);
  /* One pass of pushes a step: a crowd leaves small overlaps (documented);
   * they stay well below a robot's size. */
  ck_assert_double_lt(a[600], 0.25);
}
END_TEST



/* Radius queries through the kinematic grid: the same robots as the
 * shapes' exact distances say, before and after the crowd moved, and a
 * radius wider than the grid's table finds every robot once. */
START_TEST(test_radius_through_the_grid) {
  morsim__physics *p = morsim__physics_new(9.81, 1, 400);
  static int owners[400];
  morsim__body *b[400];
  for (int i = 0; i < 400; i++) {
    morsim__xform s = at((i % 20) * 1.5, (i / 20) * 1.5, 0.1, 0);
    b[i] = morsim__physics_add_body(p, &atrv, &s);
    morsim__body_set_owner(b[i], &owners[i]);
  }
  morsim__query *q = morsim__query_new(p, MORSIM__QUERY_DEFAULT);
  static morsim__near near[512];
  double c[3] = {15, 15, 0.3}; /* robot 210's origin */
  ck_assert_int_eq(morsim__query_radius(q, c, 2.0, NULL, near, 512), 9);
  ck_assert_ptr_eq(near[0].owner, &owners[210]);
  ck_assert_int_eq(morsim__query_radius(q, c, 1000.0, NULL, near, 512), 400);
  /* everyone 10 m along x */
  double v[3] = {1, 0, 0}, z[3] = {0, 0, 0};
  for (int k = 0; k < 600; k++) {
    for (int i = 0; i < 400; i++) morsim__body_drive(b[i], v, z, 1);
    morsim__physics_step(p, DT);
  }
  /* columns now at x = 13, 14.5, 16 (three rows each within 2 m) and 17.5
   * (its box 1.93 m off along x: the middle row only) */
  ck_assert_int_eq(morsim__query_radius(q, c, 2.0, NULL, near, 512), 10);
  ck_assert_ptr_eq(near[0].owner, &owners[203]); /* the one at (14.5, 15) */
  morsim__query_free(q);
  morsim__physics_free(p);
}
END_TEST

/* ------------------------------------------------ over the C API */

static const char *scene_text =
    "{\"morsim_scene\": 1, \"environment\": {\"name\": \"empty\", \"relative_time\": true},"
    " \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", \"kinematic\": true,"
    "  \"components\": [{\"name\": \"robot.pose\", \"type\": \"Pose\"},"
    "   {\"name\": \"robot.odo\", \"type\": \"Odometry\"},"
    "   {\"name\": \"robot.motion\", \"type\": \"MotionVW\", \"services\": true}]},"
    "  {\"name\": \"other\", \"type\": \"ATRV\", \"translate\": [0, 5, 0]}]}";

static double num_at(morsim_world *w, const char *comp, const char *key) {
  static char buf[4096];
  int n = morsim_component_get_data(w, comp, buf, sizeof buf);
  ck_assert_int_gt(n, 0);
  cJSON *j = cJSON_ParseWithLength(buf, (size_t)n);
  ck_assert_ptr_nonnull(j);
  double v = us_num(j, key);
  cJSON_Delete(j);
  return v;
}

START_TEST(test_world_scene_selection_and_drive) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_load_scene(w, scene_text, strlen(scene_text)), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  morsim__object *r = morsim__world_find(w, "robot"), *o = morsim__world_find(w, "other");
  ck_assert(morsim__body_is_kinematic(r->body));
  ck_assert(!morsim__body_is_kinematic(o->body)); /* per robot */
  /* MotionVW at v = 1, w = 0.5 for 2 s: the arc's end, exactly. */
  US_REQ_EQ(w, "1 robot.motion set_speed [1.0, 0.5]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  double th = 0.5 * 2.0, R = 2.0;
  ck_assert_double_eq_tol(num_at(w, "robot.pose", "x"), R * sin(th), 1e-9);
  ck_assert_double_eq_tol(num_at(w, "robot.pose", "y"), R * (1 - cos(th)), 1e-9);
  ck_assert_double_eq_tol(num_at(w, "robot.pose", "z"), 0.10, 1e-12);
  ck_assert_double_eq_tol(num_at(w, "robot.pose", "yaw"), th, 1e-9);
  /* Odometry (integrated from the pose differences) agrees with Pose. */
  ck_assert_double_eq_tol(num_at(w, "robot.odo", "x"), R * sin(th), 1e-6);
  ck_assert_double_eq_tol(num_at(w, "robot.odo", "y"), R * (1 - cos(th)), 1e-6);
  ck_assert_double_eq_tol(num_at(w, "robot.odo", "yaw"), th, 1e-6);
  /* from successive poses: the chord of each tick's arc */
  ck_assert_double_eq_tol(num_at(w, "robot.odo", "vx"), 1.0, 1e-4);
  /* A zero command stops it at once; reset_objects puts it back. */
  US_REQ_EQ(w, "2 robot.motion set_speed [0.0, 0.0]", "2 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 2), 0);
  double x = num_at(w, "robot.pose", "x");
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  ck_assert_double_eq(num_at(w, "robot.pose", "x"), x);
  US_REQ_EQ(w, "3 simulation reset_objects", "3 SUCCESS \"Objects restored to initial position\"\n");
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  ck_assert_double_eq_tol(num_at(w, "robot.pose", "x"), 0, 1e-12);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_world_wide_selection) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_kinematic(w, 1), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_robot_add(w, "FakeRobot", "fake"), 0);
  ck_assert_int_eq(morsim_robot_set_kinematic(w, "fake", 1), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_robot_set_kinematic(w, "nobody", 1), MORSIM_ENOENT);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert(morsim__body_is_kinematic(morsim__world_find(w, "robot")->body));
  ck_assert_int_eq(morsim_world_set_kinematic(w, 0), MORSIM_ESTATE);
  morsim_world_free(w);
  /* A bad value in the scene file is an error naming the key. */
  morsim_world *b = us_world_new(1);
  const char *bad = "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", \"kinematic\": 1}]}";
  ck_assert_int_lt(morsim_world_load_scene(b, bad, strlen(bad)), 0);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(b), "kinematic"));
  morsim_world_free(b);
}
END_TEST

static Suite *kinematic_suite(void) {
  Suite *s = suite_create("kinematic");
  TCase *tc = tcase_create("physics");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_straight_and_arc);
  tcase_add_test(tc, test_disc_contacts);
  tcase_add_test(tc, test_static_box_and_mesh);
  tcase_add_test(tc, test_dynamic_meets_kinematic);
  tcase_add_test(tc, test_queries_see_kinematic);
  tcase_add_test(tc, test_determinism_and_crowding);
  tcase_add_test(tc, test_radius_through_the_grid);
  suite_add_tcase(s, tc);
  TCase *tw = tcase_create("world");
  tcase_set_timeout(tw, 60);
  tcase_add_test(tw, test_world_scene_selection_and_drive);
  tcase_add_test(tw, test_world_wide_selection);
  suite_add_tcase(s, tw);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(kinematic_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
