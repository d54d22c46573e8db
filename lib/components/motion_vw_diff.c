/* MotionVWDiff: linear speed v and angular speed w turned into the speeds
 * of a differential-drive robot's wheels (reference §4.2; MORSE's
 * actuators/v_omega_diff_drive.py and core/wheeled_robot.py's
 * apply_vw_wheels).
 *
 * Every due tick, as MORSE's robot.apply_vw_wheels(v, w): the wheel speeds
 *     w_l = -(v - w track/2) / R,  w_r = -(v + w track/2) / R
 * (track: the robot's FixTurningSpeed when not 0, else its real track; R
 * its wheel radius: components/wheeled.h), or both wheels stopped when |v|
 * and |w| are below 0.001. The robot then moves by what its wheels give:
 * their surface speeds make its forward speed and turn rate, which the
 * body's contacts carry (morsim__body_drive) until the actuator runs
 * again. The wheels only push along the ground: the world's vertical speed
 * and the roll and pitch rates stay physics' (a raised robot falls while
 * driven). Stopped wheels hold the robot (morsim__body_hold), as MORSE's
 * motors held its wheels.
 *
 * MORSE's actuator needs a PhysicsDifferentialRobot and crashed on any
 * other robot (AttributeError: no apply_vw_wheels). morsim refuses it at
 * start with an error that says so (doc/compatibility.md).
 */
#include <math.h>

#include "components/component.h"
#include "components/wheeled.h"

typedef struct motion_vw_diff_state {
  double v, w;
  /* The last wheel speeds set (rad/s), for tests and debugging; not in the
   * record (MORSE's local_data is v and w). */
  double w_left, w_right;
} motion_vw_diff_state;

static const morsim__field motion_vw_diff_fields[] = {
    MORSIM__F(motion_vw_diff_state, v, MORSIM__F_DOUBLE, .unit = "m/s",
              .doc = "linear velocity in x direction (forward movement) (m/s)"),
    MORSIM__F(motion_vw_diff_state, w, MORSIM__F_DOUBLE, .unit = "rad/s",
              .doc = "angular velocity (rad/s)"),
};

static const morsim__param set_speed_params[] = {
    {"v", MORSIM__P_NUMBER, NULL},
    {"w", MORSIM__P_NUMBER, NULL},
};

static morsim__call_status set_speed(morsim__call *call, morsim__object *self,
                                     const morsim__arg *args) {
  (void)call;
  motion_vw_diff_state *s = MORSIM__STATE(self, motion_vw_diff_state);
  s->v = args[0].num;
  s->w = args[1].num;
  return MORSIM__CALL_DONE;
}

static morsim__call_status stop(morsim__call *call, morsim__object *self, const morsim__arg *args) {
  (void)call;
  (void)args;
  motion_vw_diff_state *s = MORSIM__STATE(self, motion_vw_diff_state);
  s->v = s->w = 0.0;
  return MORSIM__CALL_DONE;
}

static const morsim__service motion_vw_diff_services[] = {
    MORSIM__SERVICE("set_speed", set_speed, set_speed_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE_NOARGS("stop", stop),
};

static const morsim__wheels *wheels_of(const morsim__object *robot) {
  return robot && robot->type->robot ? robot->type->robot->wheels : NULL;
}

static int motion_vw_diff_init(morsim__object *self, morsim__ctx *ctx) {
  if (wheels_of(self->robot)) return 0;
  morsim__ctx_log(ctx, MORSIM_LOG_ERROR,
                  "%s: MotionVWDiff drives the wheels of a differential-drive robot (Pioneer3DX, "
                  "SegwayRMP400, PatrolBot); %s is a %s, which has none (use MotionVW)",
                  self->name, self->robot ? self->robot->name : "(no robot)",
                  self->robot ? self->robot->type->name : "(none)");
  return MORSIM_EINVAL;
}

static void motion_vw_diff_tick(morsim__object *self, morsim__ctx *ctx) {
  motion_vw_diff_state *s = MORSIM__STATE(self, motion_vw_diff_state);
  morsim__object *robot = self->robot;
  const morsim__wheels *wh = wheels_of(robot);
  if (!wh || !robot->body) return;
  /* A robot pinned on this tick (Teleport) is not driven. */
  if (morsim__robot_forced(robot, ctx) & MORSIM__FORCED_POSITION) return;
  const morsim__wheeled_state *ws = (const morsim__wheeled_state *)robot->state;
  double track = morsim__wheels_track(wh, ws);
  if (!morsim__wheels_speeds(wh, track, s->v, s->w, &s->w_left, &s->w_right)) {
    morsim__body_hold(robot->body, 1);
    return;
  }
  double v, w;
  morsim__wheels_body_speed(wh, track, s->w_left, s->w_right, &v, &w);
  morsim__xform t;
  morsim__body_get_xform(robot->body, &t);
  double lin[3] = {v, 0, 0}, ang[3] = {0, 0, w}, wl[3], wa[3], cur_lin[3], cur_ang[3];
  morsim__rotate(t.R, lin, wl);
  morsim__rotate(t.R, ang, wa);
  morsim__body_get_velocity(robot->body, cur_lin, cur_ang);
  wl[2] = cur_lin[2];
  wa[0] = cur_ang[0];
  wa[1] = cur_ang[1];
  /* The command lasts until the actuator's next run (as apply_speed's). */
  double ticks = self->frequency > 0 ? 1.0 / (self->frequency * ctx->dt) : 1.0;
  int steps = ticks > 1.0 ? (int)ceil(fmin(ticks, 1e9) - 1e-9) : 1;
  morsim__body_drive(robot->body, wl, wa, steps);
}

const morsim__type morsim__type_motion_vw_diff = {
    .name = "MotionVWDiff",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(motion_vw_diff_state),
    MORSIM__FIELDS(motion_vw_diff_fields),
    MORSIM__SERVICES(motion_vw_diff_services),
    .frequency = 60.0,
    .init = motion_vw_diff_init,
    .tick = motion_vw_diff_tick,
};
