/* What MORSE's rotorcraft controllers share (actuators/rotorcraft_*.py,
 * reference §4.2): the attitude of the actuator, the robot's inertia and
 * mass from its body, the PD torque law, and forces and torques given in
 * the robot's frame (Blender's applyForce(f, True)) held until the
 * actuator runs again. Static helpers of RotorcraftWaypoint,
 * RotorcraftVelocity and RotorcraftAttitude; no state of their own. */
#ifndef MORSIM_COMPONENTS_ROTORCRAFT_H
#define MORSIM_COMPONENTS_ROTORCRAFT_H

#include <math.h>

#include "components/component.h"

/* MORSE's normalise_angle: into (-pi, pi]. */
static inline double rc_normalise(double a) {
  if (!isfinite(a)) return 0.0;
  a = fmod(a, 2.0 * M_PI);
  if (a > M_PI) a -= 2.0 * M_PI;
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

/* The actuator's world roll, pitch, yaw (its position_3d). */
static inline void rc_attitude(const morsim__object *self, double *roll, double *pitch,
                               double *yaw) {
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  morsim__xform_to_euler(&t, roll, pitch, yaw);
}

/* The diagonal of the robot body's inertia tensor (Bullet's localInertia:
 * [ix, iy, iz], kg m^2); zeros without a body. */
static inline void rc_inertia(const morsim__object *robot, double I[3]) {
  I[0] = I[1] = I[2] = 0.0;
  if (!robot || !robot->body) return;
  double full[9];
  morsim__body_inertia(robot->body, full);
  I[0] = full[0];
  I[1] = full[4];
  I[2] = full[8];
}

/* torque_i = inertia_i (kp_i e_i + kd_i de_i). */
static inline void rc_pd_torque(const double I[3], const double kp[3], const double kd[3],
                                const double e[3], const double de[3], double t[3]) {
  for (int i = 0; i < 3; i++) t[i] = I[i] * (kp[i] * e[i] + kd[i] * de[i]);
}

/* A force and a torque in the robot's own frame, held on its body until
 * the actuator runs again (morsim__robot_apply_force, world frame). */
static inline void rc_apply_local(morsim__object *self, const morsim__ctx *ctx,
                                  const double f[3], const double t[3]) {
  morsim__object *robot = self->robot;
  if (!robot || !robot->body) return;
  morsim__xform r;
  morsim__object_world_xform(robot, &r);
  double fw[3], tw[3];
  morsim__rotate(r.R, f, fw);
  morsim__rotate(r.R, t, tw);
  morsim__robot_apply_force(self, ctx, fw, tw);
}

/* MORSE's waypoint controller takes the weight as mass * 9.81 (the
 * velocity one as mass * |gravity|: ctx->gravity, this in a bare
 * context). */
#define RC_GRAVITY 9.81

#endif
