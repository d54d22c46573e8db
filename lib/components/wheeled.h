/*
 * MORSE's wheeled robots (core/wheeled_robot.py: PhysicsWheelRobot and
 * PhysicsDifferentialRobot; builder WheeledRobot): Pioneer3DX,
 * SegwayRMP400 and PatrolBot. What they share: their properties, the
 * geometry of their driven wheels (a robot model's `wheels`), and MORSE's
 * wheel-speed rule, which MotionVWDiff (motion_vw_diff.c) drives them by.
 *
 * MORSE's wheels were rigid bodies on 6-DoF joints whose motors got the
 * wheel speeds. morsim keeps one body per robot (its collision box reaches
 * down to the wheels' bottom) and drives it by what its wheels give: the
 * wheels' surface speeds make the body's forward speed and turn rate, which
 * the body's contacts carry (morsim__body_drive, a drive with traction).
 */
#ifndef MORSIM_COMPONENTS_WHEELED_H
#define MORSIM_COMPONENTS_WHEELED_H

#include "components/component.h"

/* The driven wheels of a robot model, in its .blend (or, for the
 * SegwayRMP400 whose file is unreadable, its documented approximation). */
typedef struct morsim__wheels {
  /* m: MORSE's get_wheel_radius, (dimensions x + dimensions y) / 4 of the
   * first driven wheel found. */
  double radius;
  /* m: MORSE's get_track_width, the distance from the front-left to the
   * front-right wheel; FixTurningSpeed replaces it when not 0. */
  double track;
  int driven; /* 2 (FL, FR) or 4 (FL, FR, RL, RR; a side's pair turns alike) */
} morsim__wheels;

/* A wheeled robot's state: every robot's, then PhysicsWheelRobot's and
 * PhysicsDifferentialRobot's properties, then the builder's game
 * properties that MORSE's WheeledRobot sets (and its code never reads
 * but through the wheel names). */
typedef struct morsim__wheeled_state {
  morsim__robot_state robot;
  int has_suspension; /* HasSuspension */
  double fix_turning; /* FixTurningSpeed, m (0: the real track) */
  double influence;   /* Influence (unused by MORSE) */
  double friction;    /* Friction (unused by MORSE; not the body's `friction`) */
  char wheel_fl[32], wheel_fr[32], wheel_rl[32], wheel_rr[32], caster[32];
} morsim__wheeled_state;

/* The property table of a wheeled robot type, with its builder's
 * defaults: MORSE's HasSuspension and FixTurningSpeed (get_properties
 * lists them; doc strings byte for byte), then the game properties the
 * builder sets, builder-only (MORSE's get_properties does not list them).
 *
 *     static const morsim__field pioneer_props[] = {
 *         MORSIM__WHEELED_PROPS(0, 0.52, 0.1, 0.8, "Wheel_L", "Wheel_R", "None", "None",
 *                               "CasterWheel")};
 */
#define MORSIM__WHEELED_PROPS(susp, fix, infl, fric, fl, fr, rl, rr, cast)                       \
  MORSIM__P(morsim__wheeled_state, has_suspension, "HasSuspension", MORSIM__F_BOOL,             \
            .def = (susp), .attr = "_has_suspension",                                           \
            .doc = "Determine if the underlaying robot has suspension,                   i.e. " \
                   "wheels can move independently of the body of the                   robot"), \
      MORSIM__P(morsim__wheeled_state, fix_turning, "FixTurningSpeed", MORSIM__F_DOUBLE,        \
                .def = (fix), .unit = "m", .min = 0.0, .max = 1e3, .attr = "_fix_turning",      \
                .pytype = "double",                                                             \
                .doc = "Overwrite the value of the distance between wheels in the "             \
                       "computations of the wheel speeds. This effectively changes the "        \
                       "turning speed of the robot, and can be used to compensate for the "     \
                       "slip of the wheels while turning. If the value 0.0 is used, the real "  \
                       "distance between wheels is used."),                                     \
      MORSIM__P(morsim__wheeled_state, influence, "Influence", MORSIM__F_DOUBLE, .def = (infl), \
                .builder_only = 1, .attr = "Influence",                                         \
                .doc = "the builder's game property Influence (MORSE's code never reads it)"),  \
      MORSIM__P(morsim__wheeled_state, friction, "Friction", MORSIM__F_DOUBLE, .def = (fric),   \
                .builder_only = 1, .attr = "Friction",                                          \
                .doc = "the builder's game property Friction (MORSE's code never reads it; "    \
                       "set_friction() sets the body's friction)"),                             \
      MORSIM__P(morsim__wheeled_state, wheel_fl, "WheelFLName", MORSIM__F_STRING,               \
                .def_str = (fl), .builder_only = 1, .attr = "WheelFLName",                      \
                .doc = "name of the front left wheel"),                                         \
      MORSIM__P(morsim__wheeled_state, wheel_fr, "WheelFRName", MORSIM__F_STRING,               \
                .def_str = (fr), .builder_only = 1, .attr = "WheelFRName",                      \
                .doc = "name of the front right wheel"),                                        \
      MORSIM__P(morsim__wheeled_state, wheel_rl, "WheelRLName", MORSIM__F_STRING,               \
                .def_str = (rl), .builder_only = 1, .attr = "WheelRLName",                      \
                .doc = "name of the rear left wheel (\"None\": none)"),                         \
      MORSIM__P(morsim__wheeled_state, wheel_rr, "WheelRRName", MORSIM__F_STRING,               \
                .def_str = (rr), .builder_only = 1, .attr = "WheelRRName",                      \
                .doc = "name of the rear right wheel (\"None\": none)"),                        \
      MORSIM__P(morsim__wheeled_state, caster, "CasterWheelName", MORSIM__F_STRING,             \
                .def_str = (cast), .builder_only = 1, .attr = "CasterWheelName",                \
                .doc = "name of the free caster wheel (\"None\" or \"\": none)")

/* The track MORSE computes the wheel speeds with: FixTurningSpeed when it
 * is not 0, otherwise the real one. */
static inline double morsim__wheels_track(const morsim__wheels *wh,
                                          const morsim__wheeled_state *s) {
  return s->fix_turning != 0.0 ? s->fix_turning : wh->track;
}

/* MORSE's apply_vw_wheels: the left and right wheels' angular speeds
 * (rad/s; negative is forward, the wheels' local Z pointing left)
 *     w_l = -(v - track/2 * w) / radius,  w_r = -(v + track/2 * w) / radius,
 * or both 0 (the wheels stopped) when |v| and |w| are below 0.001. Returns
 * 1 when the wheels turn, 0 when they are stopped. */
static inline int morsim__wheels_speeds(const morsim__wheels *wh, double track, double v,
                                        double w, double *w_left, double *w_right) {
  if (__builtin_fabs(v) < 0.001 && __builtin_fabs(w) < 0.001) {
    *w_left = *w_right = 0.0;
    return 0;
  }
  *w_left = -1.0 * (v - (track / 2.0) * w) / wh->radius;
  *w_right = -1.0 * (v + (track / 2.0) * w) / wh->radius;
  return 1;
}

/* What the wheels give the body: its forward speed (m/s) and turn rate
 * (rad/s) from the wheels' angular speeds, over the track the speeds were
 * computed with. MORSE's FixTurningSpeed compensates its wheels' slip
 * while turning; morsim's drive does not slip, so the body turns at the
 * commanded w (MORSE's tests expect it: yaw = w t). */
static inline void morsim__wheels_body_speed(const morsim__wheels *wh, double track,
                                             double w_left, double w_right, double *v,
                                             double *w) {
  double v_l = -w_left * wh->radius, v_r = -w_right * wh->radius;
  *v = (v_l + v_r) / 2.0;
  *w = track > 0 ? (v_r - v_l) / track : 0.0;
}

#endif
