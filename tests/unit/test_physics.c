/* Unit tests for how robots move and stop (lib/physics, the motion
 * actuators), over the C API with morsim_world_step: a robot that is no
 * longer driven (an actuator that stopped commanding) is braked by its
 * friction against the ground, never left to coast, a stopped one sleeps,
 * and the `empty` ground has no edge. And physics/ on its own, without a
 * world: bodies falling and resting on the ground, positions outside the
 * world refused or parked, sleep and what wakes a body, reset, suspension
 * and per-body dynamics, the same seed giving the same bits, the scene's
 * tuning (collision spaces, solvers, ODE's threads) driving alike. The tests
 * about one type (Waypoint's stop and arrival, MotionVW's exact speed and
 * turn) are in test_type_waypoint.c and test_type_motion_vw.c. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#define US_ROBOT_FIXTURE /* robot_world, assert_stops, rates: unit_support.h */
#include "unit_support.h"
#include "world/world.h"

START_TEST(test_undriven_robot_brakes) {
  /* The actuator stops commanding (deactivated): nothing holds the robot
   * but its wheels' friction against the ground. */
  for (int i = 0; i < NRATES; i++) {
    morsim_world *w = robot_world(rates[i], "MotionVW");
    US_REQ_EQ(w, "1 robot.act set_speed [1.0, 0.0]", "1 SUCCESS\n");
    ck_assert_int_eq(morsim_world_step(w, ticks_for(rates[i], 2.0)), 0);
    ck_assert_double_eq_tol(robot_speed(w), 1.0, 1e-3);
    US_REQ_EQ(w, "2 simulation deactivate [\"robot.act\"]", "2 SUCCESS\n");
    assert_stops(w, rates[i], "deactivated MotionVW");
    morsim_world_free(w);
  }
}
END_TEST

START_TEST(test_frictionless_robot_coasts) {
  /* The braking is friction: with none, only damping slows the robot. */
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "friction", "0"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.act"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.act"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  US_REQ_EQ(w, "1 robot.act set_speed [1.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  US_REQ_EQ(w, "2 simulation deactivate [\"robot.act\"]", "2 SUCCESS\n");
  double x0 = robot_x(w);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_msg(robot_x(w) - x0 > 0.9, "a frictionless robot slid only %.3f m in 1 s",
                robot_x(w) - x0);
  morsim_world_free(w);
}
END_TEST

static double robot_z(morsim_world *w) {
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  return p.z;
}

START_TEST(test_body_properties_reach_the_body) {
  /* mass and friction are the robot's properties (set by the scene), and
   * NoGravity holds a robot in the air, from the scene and from
   * set_property at run time, as MORSE's setattr did. */
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot"), 0);
  morsim_pose up = {0, 0, 3.0, 0, 0, 0};
  ck_assert_int_eq(morsim_object_set_pose(w, "robot", &up), 0);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "mass", "35"), 0);
  ck_assert_int_eq(morsim_object_set_property(w, "robot", "NoGravity", "true"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_double_eq(morsim__body_mass(robot_body(w)), 35.0);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_double_eq_tol(robot_z(w), 3.0, 1e-9);
  US_REQ_EQ(w, "1 robot set_property [\"NoGravity\", false]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  ck_assert_msg(robot_z(w) < 2.0, "with gravity the robot is still at z = %.3f", robot_z(w));
  US_REQ_EQ(w, "2 robot set_property [\"NoGravity\", true]", "2 SUCCESS\n");
  double lin[3], ang[3];
  morsim__body_get_velocity(robot_body(w), lin, ang);
  double vz = lin[2];
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  morsim__body_get_velocity(robot_body(w), lin, ang);
  ck_assert_msg(lin[2] >= vz - 1e-9, "still accelerating down: %g then %g m/s", vz, lin[2]);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_stopped_robot_sleeps) {
  /* Stopped, the robot falls asleep: it costs nothing until touched. */
  morsim_world *w = robot_world(60, "Waypoint");
  US_REQ_EQ(w, "1 robot.act setdest [100, 0, 0, 0.5, 1.0]", "1 SUCCESS true\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_int_eq(morsim__body_awake(robot_body(w)), 1);
  US_REQ_EQ(w, "2 robot.act stop", "2 SUCCESS \"Stop\"\n");
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  ck_assert_int_eq(morsim__body_awake(robot_body(w)), 0);
  morsim_world_free(w);
}
END_TEST

/* ------------------------------------------------------------- ground */

START_TEST(test_ten_thousand_robots_fit) {
  /* 10,000 ATRVs 1.5 m apart cover 148.5 x 148.5 m: the ground is a
   * plane, so every one of them rests on it (MORSE's `empty` was a 40 x
   * 40 m box, room for about 1,600). */
  enum { N = 10000, SIDE = 100 };
  morsim_world *w = us_world_new(1);
  for (int i = 0; i < N; i++) {
    char name[16];
    snprintf(name, sizeof name, "r%d", i);
    ck_assert_int_eq(morsim_robot_add(w, "ATRV", name), 0);
    morsim_pose p = {(i % SIDE) * 1.5 - 74.25, (i / SIDE) * 1.5 - 74.25, 0.10, 0, 0, 0};
    ck_assert_int_eq(morsim_object_set_pose(w, name, &p), 0);
  }
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  for (int i = 0; i < N; i++) {
    char name[16];
    snprintf(name, sizeof name, "r%d", i);
    morsim_pose p;
    ck_assert_int_eq(morsim_object_get_pose(w, name, &p), 0);
    ck_assert_msg(fabs(p.z - 0.10) < 0.005, "%s at (%.2f, %.2f) has z = %.4f after 0.5 s", name,
                  p.x, p.y, p.z);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_drive_30_m_straight) {
  morsim_world *w = robot_world(60, "MotionVW");
  US_REQ_EQ(w, "1 robot.act set_speed [2.0, 0.0]", "1 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 15 * 60), 0);
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(w, "robot", &p), 0);
  ck_assert_msg(fabs(p.x - 30.0) < 0.01 && fabs(p.y) < 0.01, "at (%.3f, %.3f)", p.x, p.y);
  ck_assert_msg(fabs(p.z - 0.10) < 0.005, "z = %.4f at x = %.2f: off the ground", p.z, p.x);
  ck_assert_msg(fabs(p.roll) < 0.01 && fabs(p.pitch) < 0.01, "tilted: roll %.3f, pitch %.3f",
                p.roll, p.pitch);
  morsim_world_free(w);
}
END_TEST

/* ------------------------------------------------ physics/ on its own */

/* A scene with gravity `g` and one 1 x 1 x 1 m box of 1 kg at (x, y, z). */
static morsim__physics *box_scene(double g, double x, double y, double z, morsim__body **out) {
  morsim__physics *p = morsim__physics_new(g, 7, 1);
  ck_assert_ptr_nonnull(p);
  morsim__body_desc d = {.mass = 1.0, .shape = MORSIM__SHAPE_BOX, .size = {1, 1, 1},
                         .friction = 0.5};
  morsim__xform at;
  morsim__xform_from_euler(&at, (double[3]){x, y, z}, 0, 0, 0);
  *out = morsim__physics_add_body(p, &d, &at);
  ck_assert_ptr_nonnull(*out);
  return p;
}

static void body_at(const morsim__body *b, double *x, double *y, double *z) {
  morsim__xform t;
  morsim__body_get_xform(b, &t);
  *x = t.p[0];
  *y = t.p[1];
  *z = t.p[2];
}

static void steps(morsim__physics *p, int n, double dt) {
  for (int i = 0; i < n; i++) ck_assert_int_eq(morsim__physics_step(p, dt), 0);
}

START_TEST(test_body_falls_and_rests_on_the_ground) {
  morsim__body *b;
  morsim__physics *p = box_scene(9.81, 0, 0, 5, &b);
  /* free fall, semi-implicit Euler: after n steps z = z0 - g dt^2 n(n+1)/2 */
  const double dt = 1.0 / 60;
  steps(p, 30, dt);
  double x, y, z;
  body_at(b, &x, &y, &z);
  ck_assert_double_eq_tol(z, 5 - 9.81 * dt * dt * 30 * 31 / 2, 1e-9);
  ck_assert_double_eq_tol(x, 0, 1e-12);
  /* then on the plane z = 0, its centre half a metre up, at rest */
  steps(p, 300, dt);
  body_at(b, &x, &y, &z);
  ck_assert_double_eq_tol(z, 0.5, 0.002);
  double lin[3], ang[3];
  morsim__body_get_velocity(b, lin, ang);
  ck_assert_double_lt(fabs(lin[2]), 1e-3);
  morsim__physics_free(p);

  /* without gravity it stays where it was put; so does a NoGravity body
   * under gravity */
  p = box_scene(0, 0, 0, 5, &b);
  steps(p, 60, dt);
  body_at(b, &x, &y, &z);
  ck_assert_double_eq(z, 5);
  morsim__physics_free(p);
  p = morsim__physics_new(9.81, 7, 1);
  morsim__body_desc d = {.mass = 2, .size = {1, 1, 1}, .no_gravity = 1};
  morsim__xform at;
  morsim__xform_from_euler(&at, (double[3]){0, 0, 5}, 0, 0, 0);
  b = morsim__physics_add_body(p, &d, &at);
  ck_assert_ptr_nonnull(b);
  ck_assert_double_eq(morsim__body_mass(b), 2);
  steps(p, 60, dt);
  body_at(b, &x, &y, &z);
  ck_assert_double_eq_tol(z, 5, 1e-9);
  morsim__physics_free(p);
}
END_TEST

START_TEST(test_set_xform_refuses_positions_outside_the_world) {
  const double L = MORSIM__WORLD_LIMIT;
  ck_assert(morsim__physics_in_world((double[3]){L, -L, 0}));
  ck_assert(!morsim__physics_in_world((double[3]){nextafter(L, 2 * L), 0, 0}));
  ck_assert(!morsim__physics_in_world((double[3]){0, 0, -1.5 * L}));
  ck_assert(!morsim__physics_in_world((double[3]){0, NAN, 0}));
  ck_assert(!morsim__physics_in_world((double[3]){INFINITY, 0, 0}));

  morsim__body *b;
  morsim__physics *p = box_scene(9.81, 1, 2, 3, &b);
  morsim__xform t;
  morsim__xform_from_euler(&t, (double[3]){10, 20, 30}, 0, 0, 0.5);
  ck_assert_int_eq(morsim__body_set_xform(b, &t), 0);
  double x, y, z;
  body_at(b, &x, &y, &z);
  ck_assert_double_eq(x, 10);
  ck_assert_double_eq(z, 30);
  /* refused: nothing moves */
  const double bad[][3] = {{2 * L, 0, 1}, {0, -2 * L, 1}, {0, 0, NAN}, {INFINITY, 0, 0}};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    morsim__xform_from_euler(&t, bad[i], 0, 0, 0);
    ck_assert_int_eq(morsim__body_set_xform(b, &t), -1);
    body_at(b, &x, &y, &z);
    ck_assert_double_eq(x, 10);
    ck_assert_double_eq(y, 20);
    ck_assert_double_eq(z, 30);
  }
  /* at the limit is inside */
  morsim__xform_from_euler(&t, (double[3]){L, 0, 1}, 0, 0, 0);
  ck_assert_int_eq(morsim__body_set_xform(b, &t), 0);
  morsim__physics_free(p);
}
END_TEST

START_TEST(test_body_leaving_the_world_is_parked) {
  morsim__body *b;
  morsim__physics *p = morsim__physics_new(0, 7, 1);
  morsim__body_desc d = {.mass = 1, .size = {1, 1, 1}};
  morsim__xform at;
  morsim__xform_from_euler(&at, (double[3]){MORSIM__WORLD_LIMIT - 1, 0, 10}, 0, 0, 0);
  b = morsim__physics_add_body(p, &d, &at);
  /* flung outward (speeds are capped at 1 km/s): out within a step */
  morsim__body_set_velocity(b, (double[3]){1e9, 0, 0}, NULL);
  double lin[3];
  morsim__body_get_velocity(b, lin, NULL);
  ck_assert_double_eq(lin[0], 1e3);
  ck_assert_int_eq(morsim__physics_step(p, 1.0 / 60), 1);
  double x, y, z;
  body_at(b, &x, &y, &z);
  ck_assert_double_eq(x, MORSIM__WORLD_LIMIT);
  morsim__body_get_velocity(b, lin, NULL);
  ck_assert_double_eq(lin[0], 0);
  /* parked: kinematic, and a velocity no longer takes */
  morsim__body_set_velocity(b, (double[3]){-5, 0, 0}, NULL);
  ck_assert_int_eq(morsim__physics_step(p, 1.0 / 60), 0);
  body_at(b, &x, &y, &z);
  ck_assert_double_eq(x, MORSIM__WORLD_LIMIT);
  morsim__physics_free(p);
}
END_TEST

START_TEST(test_body_at_rest_sleeps_and_wakes) {
  morsim__body *b;
  morsim__physics *p = box_scene(9.81, 0, 0, 0.5, &b);
  ck_assert(morsim__body_awake(b));
  int t = 0;
  while (morsim__body_awake(b) && t < 600) {
    ck_assert_int_eq(morsim__physics_step(p, 1.0 / 60), 0);
    t++;
  }
  ck_assert_msg(!morsim__body_awake(b), "still awake after %d steps at rest", t);
  /* asleep, it costs no moves: the queries' copy stays valid */
  unsigned long moves = morsim__physics_moves(p);
  steps(p, 10, 1.0 / 60);
  ck_assert_uint_eq(morsim__physics_moves(p), moves);
  /* holding a sleeping body does not wake it */
  morsim__body_hold(b, 0);
  ck_assert(!morsim__body_awake(b));
  /* a velocity, a force, a teleport each wake it */
  morsim__body_set_velocity(b, (double[3]){0.5, 0, 0}, NULL);
  ck_assert(morsim__body_awake(b));
  ck_assert_int_eq(morsim__physics_step(p, 1.0 / 60), 0);
  ck_assert_uint_gt(morsim__physics_moves(p), moves);
  morsim__physics_free(p);

  p = box_scene(9.81, 0, 0, 0.5, &b);
  for (int i = 0; i < 600 && morsim__body_awake(b); i++) morsim__physics_step(p, 1.0 / 60);
  ck_assert(!morsim__body_awake(b));
  morsim__body_add_force(b, (double[3]){10, 0, 0}, NULL);
  ck_assert(morsim__body_awake(b));
  morsim__physics_free(p);

  p = box_scene(9.81, 0, 0, 0.5, &b);
  for (int i = 0; i < 600 && morsim__body_awake(b); i++) morsim__physics_step(p, 1.0 / 60);
  ck_assert(!morsim__body_awake(b));
  morsim__xform at;
  morsim__xform_from_euler(&at, (double[3]){0, 0, 2}, 0, 0, 0);
  ck_assert_int_eq(morsim__body_set_xform(b, &at), 0);
  ck_assert(morsim__body_awake(b));
  morsim__physics_free(p);
}
END_TEST

START_TEST(test_reset_puts_a_body_back_at_rest) {
  morsim__body *b;
  morsim__physics *p = box_scene(9.81, 1, 2, 0.5, &b);
  morsim__xform start;
  morsim__body_get_xform(b, &start);
  morsim__body_drive(b, (double[3]){1, 0, 0}, (double[3]){0, 0, 0.5}, 1000);
  steps(p, 90, 1.0 / 60);
  double x, y, z;
  body_at(b, &x, &y, &z);
  ck_assert_double_gt(fabs(x - 1) + fabs(y - 2), 0.5); /* it went somewhere */
  morsim__body_reset(b);
  morsim__xform now;
  morsim__body_get_xform(b, &now);
  ck_assert_int_eq(memcmp(now.p, start.p, sizeof now.p), 0);
  for (int i = 0; i < 9; i++) ck_assert_double_eq_tol(now.R[i], start.R[i], 1e-15);
  double lin[3], ang[3];
  morsim__body_get_velocity(b, lin, ang);
  for (int i = 0; i < 3; i++) {
    ck_assert_double_eq(lin[i], 0);
    ck_assert_double_eq(ang[i], 0);
  }
  /* the drive ended with it: it stays */
  steps(p, 60, 1.0 / 60);
  body_at(b, &x, &y, &z);
  ck_assert_double_eq_tol(x, 1, 1e-3);
  ck_assert_double_eq_tol(y, 2, 1e-3);
  morsim__physics_free(p);
}
END_TEST

START_TEST(test_suspended_and_per_body_dynamics) {
  morsim__physics *p = morsim__physics_new(9.81, 7, 2);
  morsim__body_desc d = {.mass = 1, .size = {1, 1, 1}};
  morsim__xform at;
  morsim__xform_from_euler(&at, (double[3]){0, 0, 5}, 0, 0, 0);
  morsim__body *a = morsim__physics_add_body(p, &d, &at);
  morsim__xform_from_euler(&at, (double[3]){5, 0, 5}, 0, 0, 0);
  morsim__body *b = morsim__physics_add_body(p, &d, &at);
  double x, y, za, zb;
  /* suspended, the scene does not step */
  morsim__physics_set_suspended(p, 1);
  ck_assert_int_eq(morsim__physics_suspended(p), 1);
  steps(p, 30, 1.0 / 60);
  body_at(a, &x, &y, &za);
  ck_assert_double_eq(za, 5);
  morsim__physics_set_suspended(p, 0);
  ck_assert_int_eq(morsim__physics_suspended(p), 0);
  /* one body without dynamics hangs where it is while the other falls */
  morsim__body_set_dynamics(b, 0);
  steps(p, 30, 1.0 / 60);
  body_at(a, &x, &y, &za);
  body_at(b, &x, &y, &zb);
  ck_assert_double_lt(za, 4);
  ck_assert_double_eq(zb, 5);
  morsim__body_set_dynamics(b, 1);
  steps(p, 30, 1.0 / 60);
  body_at(b, &x, &y, &zb);
  ck_assert_double_lt(zb, 4.9);
  morsim__physics_free(p);
}
END_TEST

START_TEST(test_same_seed_same_bits) {
  /* two scenes of a few boxes in a heap, stepped alike, give the same bits */
  morsim__xform out[2][4];
  for (int run = 0; run < 2; run++) {
    morsim__physics *p = morsim__physics_new(9.81, 42, 4);
    morsim__body *b[4];
    for (int i = 0; i < 4; i++) {
      morsim__body_desc d = {.mass = 1 + i, .size = {1, 0.8, 0.6}, .friction = 0.5};
      morsim__xform at;
      morsim__xform_from_euler(&at, (double[3]){0.3 * i, 0.2 * i, 0.5 + 0.7 * i}, 0.1 * i, 0, 0.2);
      b[i] = morsim__physics_add_body(p, &d, &at);
    }
    steps(p, 120, 1.0 / 60);
    for (int i = 0; i < 4; i++) morsim__body_get_xform(b[i], &out[run][i]);
    morsim__physics_free(p);
  }
  ck_assert_int_eq(memcmp(out[0], out[1], sizeof out[0]), 0);
}
END_TEST

/* One ATRV-sized box driven at 1 m/s along x for 1 s among 19 resting
 * ones, on a scene tuned as asked: how far it got. */
static double driven_distance(const morsim__physics_tuning *t, int expect_ok) {
  morsim__physics *p = morsim__physics_new(9.81, 5, 20);
  if (t) ck_assert_int_eq(morsim__physics_tune(p, t), expect_ok ? 0 : -1);
  morsim__body_desc d = {.mass = 20, .size = {1.14, 0.67, 0.73}, .box_offset = {0, 0, 0.265},
                         .friction = 0.5, .ground_robot = 1};
  morsim__body *b[20];
  for (int i = 0; i < 20; i++) {
    morsim__xform at;
    morsim__xform_from_euler(&at, (double[3]){(i % 5) * 2.5, (i / 5) * 2.5, 0.1}, 0, 0, 0);
    b[i] = morsim__physics_add_body(p, &d, &at);
    ck_assert_ptr_nonnull(b[i]);
  }
  steps(p, 30, 1.0 / 60);
  double x_start, x0, y, z, x1;
  body_at(b[0], &x_start, &y, &z);
  for (int i = 0; i < 60; i++) {
    morsim__body_drive(b[0], (double[3]){1, 0, 0}, (double[3]){0, 0, 0}, 1);
    ck_assert_int_eq(morsim__physics_step(p, 1.0 / 60), 0);
  }
  body_at(b[0], &x1, &y, &z);
  ck_assert_double_eq_tol(z, 0.1, 0.005); /* on the ground all along */
  body_at(b[19], &x0, &y, &z);
  ck_assert_double_eq_tol(z, 0.1, 0.005);
  morsim__physics_free(p);
  return x1 - x_start;
}

START_TEST(test_tuning_spaces_and_solvers) {
  /* the defaults: every pair for a handful of bodies, sweep and prune
   * above, QuickStep 10 iterations, no threads */
  morsim__physics_tuning t;
  morsim__physics *p = morsim__physics_new(9.81, 1, 4);
  morsim__physics_get_tuning(p, &t);
  ck_assert_int_eq(t.space, MORSIM__SPACE_SIMPLE);
  morsim__physics_free(p);
  p = morsim__physics_new(9.81, 1, 1000);
  morsim__physics_get_tuning(p, &t);
  ck_assert_int_eq(t.space, MORSIM__SPACE_SAP);
  ck_assert_int_eq(t.iterations, 10);
  ck_assert_int_eq(t.threads, 0);
  /* bad values change nothing */
  morsim__physics_tuning bad = t;
  bad.iterations = -1;
  ck_assert_int_eq(morsim__physics_tune(p, &bad), -1);
  bad = t;
  bad.space = MORSIM__SPACE_QUADTREE; /* no extent */
  ck_assert_int_eq(morsim__physics_tune(p, &bad), -1);
  morsim__physics_get_tuning(p, &bad);
  ck_assert_int_eq(bad.space, MORSIM__SPACE_SAP);
  /* out of a quadtree nothing moves (ODE cannot list its geoms) */
  bad.space = MORSIM__SPACE_QUADTREE;
  bad.extent[0] = bad.extent[1] = 100;
  ck_assert_int_eq(morsim__physics_tune(p, &bad), 0);
  bad.space = MORSIM__SPACE_HASH;
  ck_assert_int_eq(morsim__physics_tune(p, &bad), -1);
  morsim__physics_free(p);

  /* every space and solver drives the same: 1 m in 1 s (the body's own
   * order in the near callback, whichever the space gives) */
  const morsim__space_kind spaces[] = {MORSIM__SPACE_SIMPLE, MORSIM__SPACE_HASH, MORSIM__SPACE_SAP,
                                       MORSIM__SPACE_QUADTREE};
  double ref = driven_distance(NULL, 1);
  ck_assert_double_eq_tol(ref, 1.0, 0.02);
  for (int k = 0; k < 4; k++)
    for (int it = 0; it <= 30; it += 10) {
      morsim__physics_tuning u = {.space = spaces[k], .extent = {50, 50}, .iterations = it};
      ck_assert_double_eq_tol(driven_distance(&u, 1), ref, 2e-3);
    }
  /* ODE's thread pool: the same motion */
  morsim__physics_tuning u = {.space = MORSIM__SPACE_SAP, .iterations = 10, .threads = 1};
  ck_assert_double_eq_tol(driven_distance(&u, 1), ref, 2e-3);
}
END_TEST

/* An ATRV-sized box on the ground driven as MotionVW drives it (v, w in
 * its frame) for `n` 60 Hz steps from rest, pushed sideways (world y) by
 * `push` N, on a scene with every contact's friction (full = 1) or two
 * diagonal corners' (the default): where it ends, its yaw rate, its speed
 * and its height. */
static void drive_run(int full, double v, double w, double push, int n, double out[5]) {
  morsim__physics *p = morsim__physics_new(9.81, 3, 1);
  morsim__physics_tuning t;
  morsim__physics_get_tuning(p, &t);
  ck_assert_int_eq(t.full_contacts, 0);
  t.full_contacts = full;
  ck_assert_int_eq(morsim__physics_tune(p, &t), 0);
  morsim__body_desc d = {.mass = 20, .size = {1.14, 0.67, 0.73}, .box_offset = {0, 0, 0.265},
                         .friction = 0.5, .lin_damping = 0.025, .ang_damping = 0.18,
                         .ground_robot = 1};
  morsim__xform at;
  morsim__xform_from_euler(&at, (double[3]){0, 0, 0.1}, 0, 0, 0);
  morsim__body *b = morsim__physics_add_body(p, &d, &at);
  ck_assert_ptr_nonnull(b);
  steps(p, 30, 1.0 / 60);
  for (int i = 0; i < n; i++) {
    morsim__xform x;
    double l[3], a[3];
    morsim__body_get_xform(b, &x);
    morsim__body_get_velocity(b, l, a);
    morsim__body_drive(b, (double[3]){x.R[0] * v, x.R[3] * v, l[2]}, (double[3]){a[0], a[1], x.R[8] * w}, 1);
    if (push != 0) morsim__body_add_force(b, (double[3]){0, push, 0}, NULL);
    ck_assert_int_eq(morsim__physics_step(p, 1.0 / 60), 0);
  }
  double l[3], a[3], z;
  body_at(b, &out[0], &out[1], &z);
  ck_assert_double_eq_tol(z, 0.1, 0.005);
  morsim__body_get_velocity(b, l, a);
  out[2] = a[2];
  out[3] = hypot(l[0], l[1]);
  out[4] = z;
  morsim__physics_free(p);
}

START_TEST(test_driven_robot_friction_on_two_corners) {
  /* A bad value changes nothing. */
  morsim__physics *p = morsim__physics_new(9.81, 1, 1);
  morsim__physics_tuning t;
  morsim__physics_get_tuning(p, &t);
  t.full_contacts = 2;
  ck_assert_int_eq(morsim__physics_tune(p, &t), -1);
  morsim__physics_free(p);
  /* Driving a circle (v 0.5, w 0.2) for 5 s, a tight turn (1.0, 1.5) for
   * 2 s, straight on pushed sideways under the friction bound (80 N, the
   * bound 0.5 x 20 kg x g = 98 N) and over it (150 N; the drive sets the
   * body's velocity every step, so it drifts within steps only) for 1 s:
   * the same motion with two corners' friction as with four's (the
   * friction bound is the same). */
  const double runs[4][5] = {{0.5, 0.2, 0, 300, 1e-3}, {1.0, 1.5, 0, 120, 1e-3},
                             {0.5, 0.0, 80, 60, 1e-3}, {0.5, 0.0, 150, 60, 1e-2}};
  for (int k = 0; k < 4; k++) {
    double two[5], four[5];
    drive_run(0, runs[k][0], runs[k][1], runs[k][2], (int)runs[k][3], two);
    drive_run(1, runs[k][0], runs[k][1], runs[k][2], (int)runs[k][3], four);
    for (int i = 0; i < 5; i++)
      ck_assert_msg(fabs(two[i] - four[i]) < runs[k][4], "run %d, value %d: %.6f with two corners, %.6f with four",
                    k, i, two[i], four[i]);
  }
}
END_TEST

START_TEST(test_mass_friction_and_owner) {
  morsim__body *b;
  morsim__physics *p = box_scene(9.81, 0, 0, 0.5, &b);
  ck_assert_double_eq(morsim__body_mass(b), 1);
  morsim__body_set_mass(b, 3.5);
  ck_assert_double_eq(morsim__body_mass(b), 3.5);
  /* bad masses are ignored */
  morsim__body_set_mass(b, 0);
  morsim__body_set_mass(b, -1);
  morsim__body_set_mass(b, NAN);
  morsim__body_set_mass(b, INFINITY);
  ck_assert_double_eq(morsim__body_mass(b), 3.5);
  ck_assert_ptr_null(morsim__body_owner(b));
  int tag;
  morsim__body_set_owner(b, &tag);
  ck_assert_ptr_eq(morsim__body_owner(b), &tag);
  morsim__physics_free(p);
}
END_TEST

static Suite *physics_suite(void) {
  Suite *s = suite_create("physics");
  TCase *tc = tcase_create("stopping");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_undriven_robot_brakes);
  tcase_add_test(tc, test_frictionless_robot_coasts);
  tcase_add_test(tc, test_body_properties_reach_the_body);
  tcase_add_test(tc, test_stopped_robot_sleeps);
  suite_add_tcase(s, tc);
  TCase *td = tcase_create("driving");
  tcase_set_timeout(td, 60);
  suite_add_tcase(s, td);
  TCase *tg = tcase_create("ground");
  tcase_set_timeout(tg, 120);
  tcase_add_test(tg, test_drive_30_m_straight);
  tcase_add_test(tg, test_ten_thousand_robots_fit);
  suite_add_tcase(s, tg);

  TCase *tb = tcase_create("bodies");
  tcase_add_test(tb, test_body_falls_and_rests_on_the_ground);
  tcase_add_test(tb, test_set_xform_refuses_positions_outside_the_world);
  tcase_add_test(tb, test_body_leaving_the_world_is_parked);
  tcase_add_test(tb, test_body_at_rest_sleeps_and_wakes);
  tcase_add_test(tb, test_reset_puts_a_body_back_at_rest);
  tcase_add_test(tb, test_suspended_and_per_body_dynamics);
  tcase_add_test(tb, test_same_seed_same_bits);
  tcase_add_test(tb, test_mass_friction_and_owner);
  tcase_add_test(tb, test_tuning_spaces_and_solvers);
  tcase_add_test(tb, test_driven_robot_friction_on_two_corners);
  suite_add_tcase(s, tb);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(physics_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
