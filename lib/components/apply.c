/* The rest of MORSE's Robot.apply_speed and Robot.force_pose (core/robot.py,
 * reference 4.2), for the motion actuators: the Position kind (the robot
 * moved by per-call amounts), the choice by ControlType, and force_pose
 * (Teleport, Orientation at infinite speed); forces held until the
 * actuator runs again (ForceTorque, ExternalForce, Drag). The Velocity kind
 * is morsim__robot_apply_speed (object.c). component.h documents each. */
#include <math.h>
#include <string.h>

#include "components/component.h"

int morsim__robot_forced(const morsim__object *robot, const morsim__ctx *ctx) {
  const morsim__robot_state *rs = robot ? morsim__object_robot_state(robot) : NULL;
  if (!rs || rs->forced_tick != ctx->tick + 1) return 0;
  return rs->forced;
}

void morsim__robot_apply_move(morsim__object *self, const morsim__ctx *ctx, const double dlin[3],
                              const double dang[3]) {
  morsim__object *robot = self->robot;
  if (!robot) return;
  if (morsim__robot_forced(robot, ctx) & MORSIM__FORCED_POSITION) return; /* pinned */
  morsim__xform t, step, out;
  morsim__object_world_xform(robot, &t);
  /* applyMovement(lin, local) then applyRotation(ang, local): the step is
   * a translation in the robot's frame followed by its rotation. */
  morsim__xform_from_euler(&step, dlin, dang[0], dang[1], dang[2]);
  morsim__xform_compose(&t, &step, &out);
  if (!robot->body) {
    if (morsim__physics_in_world(out.p)) (void)morsim__object_set_local(robot, &out);
    return;
  }
  morsim__body_set_xform(robot->body, &out);
  const morsim__robot_state *rs = morsim__object_robot_state(robot);
  if (rs->no_gravity) {
    static const double zero[3] = {0, 0, 0};
    morsim__body_set_velocity(robot->body, zero, NULL);
    /* MORSE's compensation, until the actuator's next run (a lift_only
     * body: the RMax, the Submarine; physics.h) */
    if (robot->type->robot->body.lift_only) {
      double ticks = self->frequency > 0 ? 1.0 / (self->frequency * ctx->dt) : 1.0;
      morsim__body_lift(robot->body, ticks > 1.0 ? (int)ceil(fmin(ticks, 1e9) - 1e-9) : 1);
    }
  }
}

void morsim__robot_apply_kind(morsim__object *self, const morsim__ctx *ctx, const char *kind,
                              const double lin[3], const double ang[3]) {
  if (kind && strcmp(kind, "Position") == 0)
    morsim__robot_apply_move(self, ctx, lin, ang);
  else
    morsim__robot_apply_speed(self, ctx, lin, ang);
}

int morsim__robot_force_pose(morsim__object *self, const morsim__ctx *ctx, const double p[3],
                             const double R[9]) {
  morsim__object *robot = self->robot;
  if (!robot) return 0;
  morsim__robot_state *rs = morsim__object_robot_state(robot);
  /* The first actuator to force a part of the pose on a tick holds it:
   * a second Teleport on the robot waits until the first is deactivated
   * (MORSE's feet_testing has two). */
  int already = morsim__robot_forced(robot, ctx);
  if (already & MORSIM__FORCED_POSITION) p = NULL;
  if (already & MORSIM__FORCED_ROTATION) R = NULL;
  if (!p && !R) return 0;
  morsim__xform t;
  morsim__object_world_xform(robot, &t);
  if (p) memcpy(t.p, p, sizeof t.p);
  if (R) memcpy(t.R, R, sizeof t.R);
  if (!morsim__physics_in_world(t.p)) return -1;
  if (robot->body) {
    morsim__body_set_xform(robot->body, &t); /* wakes it */
    /* MORSE: worldLinearVelocity = 0, suspendDynamics, the pose,
     * restoreDynamics, and -gravity for the step. The spin goes too, and
     * any drive ends: a robot forced on every tick stays exactly put. */
    morsim__body_hold(robot->body, 0);
    morsim__body_cancel_gravity(robot->body);
  } else {
    (void)morsim__object_set_local(robot, &t);
  }
  uint64_t now = ctx->tick + 1;
  int what = (p ? MORSIM__FORCED_POSITION : 0) | (R ? MORSIM__FORCED_ROTATION : 0);
  rs->forced = rs->forced_tick == now ? rs->forced | what : what;
  rs->forced_tick = now;
  return 0;
}

void morsim__robot_apply_force(morsim__object *self, const morsim__ctx *ctx, const double f[3],
                               const double t[3]) {
  morsim__object *robot = self->robot;
  if (!robot || !robot->body) return;
  /* Held until the actuator runs again, as a drive is (apply_speed). */
  double ticks = self->frequency > 0 ? 1.0 / (self->frequency * ctx->dt) : 1.0;
  int steps = ticks > 1.0 ? (int)ceil(fmin(ticks, 1e9) - 1e-9) : 1;
  morsim__body_hold_force(robot->body, self, f, t, steps);
}
