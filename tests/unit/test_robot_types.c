/* The robot types' shared checks, one row per robot (reference §4.4): its
 * model's numbers (mass, shape and size, damping, rest height, its bottom
 * on the ground, GroundRobot, wheels), its rest after settling (and, where
 * the row says, a builder translate(z=0.5) falling back there), its
 * get_properties (MORSE's Robot class: NoGravity, GroundRobot; a
 * WheeledRobot's HasSuspension and FixTurningSpeed too) and the builder's
 * wheel names, the wheel speeds MORSE computes over the track it uses, and
 * its motion actuator driving it (v for 2 s is 2 v; a differential drive
 * then turns 1 rad on the spot). What a type does of its own stays in its
 * test_type_<robot>.c (Pioneer3DX's wheel speeds and FixTurningSpeed,
 * Victim's game properties and heal, ...). Numbers and tolerances are the
 * ones the robots' own files had. */
#include <check.h>

#include "aerial_support.h"
#include "components/wheeled.h"

typedef struct robot_row {
  const char *type;
  /* model: mass exact (0: not checked); shape if check_shape; size[k]
   * within size_tol[k] (0: not checked); lin_damping within its tol (tol
   * 0: exact; lin_damping < 0: not checked); rest_z exact */
  double mass;
  int check_shape, shape;
  double size[3], size_tol[3];
  double lin_damping, lin_damping_tol;
  double rest_z;
  int ground_robot;
  /* wheels: radius 0 = none (a body only); else radius and track within
   * wheel_tol */
  double wheel_radius, wheel_track, wheel_tol;
  /* get_properties: its keys in order; FixTurningSpeed's value (wheeled);
   * the builder's wheel names (NULL: not checked) */
  const char *props;
  double fix_turning;
  const char *wheel_fl, *wheel_fr, *wheel_rl, *wheel_rr;
  /* morsim__wheels_speeds over the track used (track_used: what
   * FixTurningSpeed gives; track_real: with FixTurningSpeed 0); 0: not here */
  double track_used, track_real;
  /* rest: yaw stays 0 (1e-9) too; drop: translate [1, 0, 0.5] falls back */
  int yaw_still, drop;
  /* driving: actuator (NULL: not here), by stream line or set_speed, at v
   * m/s for 2 s: x = 2 v within x_tol, y within y_tol; turn: then
   * w = 0.5 rad/s for 2 s turns 1 rad on the spot */
  const char *drive;
  int drive_stream;
  double v, x_tol, y_tol;
  int turn;
} robot_row;

#define GROUND_PROPS "NoGravity,GroundRobot"
#define WHEELED_PROPS "NoGravity,GroundRobot,HasSuspension,FixTurningSpeed"

static const robot_row ROWS[] = {
    /* B21: 6 kg, the 0.534 m by 0.94 m collision cylinder, its bottom at the origin */
    {.type = "B21",
     .mass = 6.0,
     .check_shape = 1,
     .shape = MORSIM__SHAPE_CYLINDER,
     .size = {0.534 / 2, 0.94, 0},
     .size_tol = {1e-3, 1e-9, 0},
     .lin_damping = -1,
     .rest_z = 0.0,
     .ground_robot = 1,
     .props = GROUND_PROPS,
     .drop = 1,
     .drive = "MotionVW",
     .v = 1.0,
     .x_tol = 0.02,
     .y_tol = 0.01},
    /* Jido: 1 kg, JidoBase's box (0.707 x 0.66, 1.668 m tall) */
    {.type = "Jido",
     .mass = 1.0,
     .check_shape = 1,
     .shape = MORSIM__SHAPE_BOX,
     .size = {0.707, 0.66, 1.668},
     .size_tol = {1e-3, 1e-3, 1e-3},
     .lin_damping = -1,
     .rest_z = 0.0,
     .ground_robot = 1,
     .props = GROUND_PROPS,
     .drop = 1,
     .drive = "MotionVW",
     .v = 1.0,
     .x_tol = 0.02,
     .y_tol = 0.01},
    /* Morsy: 15 kg, the morsy_bb box (0.787 x 1.115, 1.696 m tall), damping 0.493 */
    {.type = "Morsy",
     .mass = 15.0,
     .check_shape = 1,
     .shape = MORSIM__SHAPE_BOX,
     .size = {0.787, 1.115, 1.696},
     .size_tol = {1e-3, 1e-3, 1e-3},
     .lin_damping = 0.493,
     .lin_damping_tol = 1e-9,
     .rest_z = 0.0,
     .ground_robot = 1,
     .props = GROUND_PROPS,
     .drop = 1,
     .drive = "MotionVW",
     .v = 1.0,
     .x_tol = 0.02,
     .y_tol = 0.01},
    /* Hummer: a 10 kg GroundRobot car, damping 0.4; at rest at yaw 0; a
     * MotionVW's stream drives it as any ground robot (2 m/s: 4 m) */
    {.type = "Hummer",
     .mass = 10.0,
     .lin_damping = 0.4,
     .lin_damping_tol = 0,
     .rest_z = 0.0,
     .ground_robot = 1,
     .props = GROUND_PROPS,
     .yaw_still = 1,
     .drive = "MotionVW",
     .drive_stream = 1,
     .v = 2.0,
     .x_tol = 0.1,
     .y_tol = 1e-3},
    /* Victim: a ground robot resting on its bottom; get_properties lists the
     * Robot class's only (its game properties are not add_property ones) */
    {.type = "Victim",
     .lin_damping = -1,
     .rest_z = 0.0,
     .ground_robot = 1,
     .props = GROUND_PROPS},
    /* PatrolBot, from its .blend: 1 kg, wheel radius 0.0909, track 0.408,
     * resting at z = 0.17; no FixTurningSpeed (0: the real track) */
    {.type = "PatrolBot",
     .mass = 1.0,
     .lin_damping = -1,
     .rest_z = 0.17,
     .ground_robot = 0,
     .wheel_radius = 0.0909,
     .wheel_track = 0.408,
     .wheel_tol = 1e-9,
     .props = WHEELED_PROPS,
     .fix_turning = 0.0,
     .wheel_fl = "Wheel_L",
     .wheel_fr = "Wheel_R",
     .wheel_rl = "None",
     .wheel_rr = "None",
     .track_used = 0.408,
     .track_real = 0.408,
     .drive = "MotionVWDiff",
     .v = 1.0,
     .x_tol = 0.03,
     .y_tol = 0.01,
     .turn = 1},
    /* SegwayRMP400, a documented approximation (its .blend is unreadable):
     * 100 kg, wheel radius 0.20, track 0.69, resting at z = 0.20 as MORSE's
     * own tests read it; FixTurningSpeed 1.16 and four wheels */
    {.type = "SegwayRMP400",
     .mass = 100.0,
     .lin_damping = -1,
     .rest_z = 0.2,
     .ground_robot = 0,
     .wheel_radius = 0.2,
     .wheel_track = 0.69,
     .wheel_tol = 1e-9,
     .props = WHEELED_PROPS,
     .fix_turning = 1.16,
     .wheel_fl = "wheel1",
     .wheel_fr = "wheel2",
     .wheel_rl = "wheel3",
     .wheel_rr = "wheel4",
     .track_used = 1.16,
     .track_real = 0.69,
     .drive = "MotionVWDiff",
     .v = 1.0,
     .x_tol = 0.03,
     .y_tol = 0.01,
     .turn = 1},
    /* Pioneer3DX: MORSE's 9 kg differential-drive robot at rest at z = 0.10,
     * FixTurningSpeed 0.52 (its driving: test_type_pioneer3dx.c) */
    {.type = "Pioneer3DX",
     .mass = 9.0,
     .size = {0.456, 0.367, 0},
     .size_tol = {1e-3, 1e-3, 0},
     .lin_damping = -1,
     .rest_z = 0.10,
     .ground_robot = 0,
     .wheel_radius = 0.0977,
     .wheel_track = 0.341,
     .wheel_tol = 1e-3,
     .props = WHEELED_PROPS,
     .fix_turning = 0.52,
     .wheel_fl = "Wheel_L",
     .wheel_fr = "Wheel_R",
     .wheel_rl = "None",
     .wheel_rr = "None"},
};
#define NROWS ((int)(sizeof ROWS / sizeof ROWS[0]))

/* |got - want| < tol, said with the row's type. */
#define NEAR(r, what, got, want, tol)                                                        \
  do {                                                                                       \
    double got_ = (got), want_ = (want), tol_ = (tol);                                       \
    ck_assert_msg(fabs(got_ - want_) < tol_, "%s: %s = %.6f, expected %.6f within %g",       \
                  (r)->type, what, got_, want_, tol_);                                       \
  } while (0)

START_TEST(test_model_numbers) {
  const robot_row *r = &ROWS[_i];
  const morsim__type *t = rs_type(r->type);
  ck_assert_int_eq(t->kind, MORSIM_KIND_ROBOT);
  const morsim__robot_model *m = t->robot;
  ck_assert_ptr_nonnull(m);
  if (r->mass > 0) ck_assert_double_eq(m->body.mass, r->mass);
  if (r->check_shape) ck_assert_int_eq(m->body.shape, r->shape);
  for (int k = 0; k < 3; k++)
    if (r->size_tol[k] > 0) NEAR(r, "size", m->body.size[k], r->size[k], r->size_tol[k]);
  if (r->lin_damping >= 0) {
    if (r->lin_damping_tol > 0)
      NEAR(r, "lin_damping", m->body.lin_damping, r->lin_damping, r->lin_damping_tol);
    else
      ck_assert_double_eq(m->body.lin_damping, r->lin_damping);
  }
  ck_assert_double_eq(m->rest_z, r->rest_z);
  NEAR(r, "bottom", rs_model_bottom(m), 0.0, 1e-9); /* it stands on the ground */
  ck_assert_int_eq(m->ground_robot, r->ground_robot);
  ck_assert_int_eq(m->no_body, 0);
  if (r->wheel_radius > 0) {
    ck_assert_ptr_nonnull(m->wheels);
    NEAR(r, "wheel radius", m->wheels->radius, r->wheel_radius, r->wheel_tol);
    NEAR(r, "track", m->wheels->track, r->wheel_track, r->wheel_tol);
  } else {
    ck_assert_ptr_null(m->wheels);
  }
}
END_TEST

START_TEST(test_rests_at_its_height) {
  const robot_row *r = &ROWS[_i];
  morsim_world *w = rs_world(r->type, "", "", 0);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  morsim_pose p = rs_pose(w, "robot");
  NEAR(r, "z after 1 s", p.z, r->rest_z, 0.005);
  if (r->yaw_still) NEAR(r, "yaw after 1 s", p.yaw, 0.0, 1e-9);
  ck_assert_int_eq(morsim_world_step(w, 60), 0);
  cJSON *j = rs_pose_data(w);
  NEAR(r, "z", us_num(j, "z"), r->rest_z, 0.002);
  NEAR(r, "x", us_num(j, "x"), 0.0, 1e-3);
  NEAR(r, "pitch", us_num(j, "pitch"), 0.0, 0.01);
  NEAR(r, "roll", us_num(j, "roll"), 0.0, 0.01);
  cJSON_Delete(j);
  morsim_world_free(w);
  if (!r->drop) return;
  /* a builder translate(z=0.5) drops it back there */
  w = rs_world(r->type, "\"translate\": [1, 0, 0.5]", "", 0);
  NEAR(r, "z raised", rs_pose(w, "robot").z, r->rest_z + 0.5, 1e-12);
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  p = rs_pose(w, "robot");
  NEAR(r, "z after falling 0.5 m", p.z, r->rest_z, 0.005);
  NEAR(r, "x after falling", p.x, 1.0, 0.01);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_properties) {
  const robot_row *r = &ROWS[_i];
  morsim_world *w = rs_world(r->type, "", "", 0);
  cJSON *answer;
  const cJSON *props = rs_properties(w, &answer);
  us_keys_exactly(props, r->props);
  const cJSON *ground = rs_prop_value(props, "GroundRobot");
  ck_assert_msg(r->ground_robot ? cJSON_IsTrue(ground) : cJSON_IsFalse(ground),
                "%s: GroundRobot is not %d", r->type, r->ground_robot);
  ck_assert(cJSON_IsFalse(rs_prop_value(props, "NoGravity")));
  if (r->wheel_radius > 0) {
    ck_assert(cJSON_IsFalse(rs_prop_value(props, "HasSuspension")));
    ck_assert_double_eq(rs_prop_value(props, "FixTurningSpeed")->valuedouble, r->fix_turning);
  }
  cJSON_Delete(answer);
  if (r->wheel_fl) {
    /* the builder's wheel names (game properties, not set_property's) */
    const morsim__wheeled_state *s =
        (const morsim__wheeled_state *)morsim__world_find(w, "robot")->state;
    ck_assert_str_eq(s->wheel_fl, r->wheel_fl);
    ck_assert_str_eq(s->wheel_fr, r->wheel_fr);
    ck_assert_str_eq(s->wheel_rl, r->wheel_rl);
    ck_assert_str_eq(s->wheel_rr, r->wheel_rr);
  }
  morsim_world_free(w);
}
END_TEST

START_TEST(test_wheel_speeds_over_the_track_used) {
  const robot_row *r = &ROWS[_i];
  const morsim__wheels *wh = rs_type(r->type)->robot->wheels;
  ck_assert_ptr_nonnull(wh);
  morsim__wheeled_state s = {.fix_turning = r->fix_turning};
  double track = morsim__wheels_track(wh, &s);
  ck_assert_double_eq(track, r->track_used);
  double left, right;
  ck_assert_int_eq(morsim__wheels_speeds(wh, track, 0.5, 0.5, &left, &right), 1);
  NEAR(r, "left wheel", left, -(0.5 - track / 2 * 0.5) / r->wheel_radius, 1e-12);
  NEAR(r, "right wheel", right, -(0.5 + track / 2 * 0.5) / r->wheel_radius, 1e-12);
  s.fix_turning = 0.0; /* the real track */
  ck_assert_double_eq(morsim__wheels_track(wh, &s), r->track_real);
}
END_TEST

START_TEST(test_drive) {
  const robot_row *r = &ROWS[_i];
  char motion[160];
  snprintf(motion, sizeof motion,
           "{\"name\": \"robot.motion\", \"type\": \"%s\", \"services\": true}", r->drive);
  morsim_world *w = rs_world(r->type, "", motion, 0);
  ck_assert_int_eq(morsim_world_step(w, 30), 0); /* settled */
  char cmd[96];
  if (r->drive_stream) {
    snprintf(cmd, sizeof cmd, "{\"v\": %.3f, \"w\": 0.0}", r->v);
    as_send(w, "robot.motion", cmd);
  } else {
    snprintf(cmd, sizeof cmd, "1 robot.motion set_speed [%.3f, 0.0]", r->v);
    US_REQ_EQ(w, cmd, "1 SUCCESS\n");
  }
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  morsim_pose p = rs_pose(w, "robot");
  NEAR(r, "x after 2 s", p.x, 2 * r->v, r->x_tol);
  NEAR(r, "y after 2 s", p.y, 0.0, r->y_tol);
  NEAR(r, "z driving", p.z, r->rest_z, 0.005); /* a ground robot keeps its height */
  NEAR(r, "pitch driving", p.pitch, 0.0, 0.01);
  if (r->turn) {
    US_REQ_EQ(w, "2 robot.motion set_speed [0.0, 0.5]", "2 SUCCESS\n");
    ck_assert_int_eq(morsim_world_step(w, 120), 0);
    morsim_pose q = rs_pose(w, "robot");
    NEAR(r, "yaw after 2 s at 0.5 rad/s", q.yaw, 1.0, 0.03);
    NEAR(r, "x turning on the spot", q.x, p.x, 0.03);
  }
  morsim_world_free(w);
}
END_TEST

static Suite *make_suite(void) {
  Suite *s = suite_create("robot_types");
  TCase *tc = tcase_create("robot_types");
  tcase_set_timeout(tc, 120);
  tcase_add_loop_test(tc, test_model_numbers, 0, NROWS);
  tcase_add_loop_test(tc, test_rests_at_its_height, 0, NROWS);
  tcase_add_loop_test(tc, test_properties, 0, NROWS);
  for (int i = 0; i < NROWS; i++) {
    if (ROWS[i].track_used > 0)
      tcase_add_loop_test(tc, test_wheel_speeds_over_the_track_used, i, i + 1);
    if (ROWS[i].drive) tcase_add_loop_test(tc, test_drive, i, i + 1);
  }
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(make_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
