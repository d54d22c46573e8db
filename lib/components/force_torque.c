/* ForceTorque: a force and a torque on the robot, every tick (MORSE
 * actuators/force_torque.py, reference §4.2). With RobotFrame the inputs
 * are in the robot's frame; otherwise (the default) in the actuator's:
 * rotated into the robot's frame, plus the lever-arm torque of the force
 * applied at the actuator's position (loc x force). Applied at the robot's
 * centre of mass until it runs again (morsim__robot_apply_force). */
#include "components/component.h"

typedef struct force_torque_state {
  double force[3], torque[3];
  int robot_frame;
} force_torque_state;

static const morsim__field force_torque_fields[] = {
    MORSIM__F(force_torque_state, force, MORSIM__F_VEC3, .unit = "N",
              .doc = "force along x, y, z"),
    MORSIM__F(force_torque_state, torque, MORSIM__F_VEC3, .unit = "N m",
              .doc = "torque around x, y, z"),
};

static const morsim__field force_torque_props[] = {
    MORSIM__P(force_torque_state, robot_frame, "RobotFrame", MORSIM__F_BOOL,
              .attr = "_robot_frame",
              .doc = "If set to true the inputs are applied in the Robot coordinate frame "
                     "instead of the actuator frame."),
};

static void force_torque_tick(morsim__object *self, morsim__ctx *ctx) {
  force_torque_state *s = MORSIM__STATE(self, force_torque_state);
  morsim__object *robot = self->robot;
  if (!robot || !robot->body) return;
  double f[3], t[3];
  if (s->robot_frame) {
    for (int i = 0; i < 3; i++) {
      f[i] = s->force[i];
      t[i] = s->torque[i];
    }
  } else {
    /* The actuator in the robot's frame is its `local` pose. */
    const morsim__xform *l = morsim__object_local(self);
    morsim__rotate(l->R, s->force, f);
    morsim__rotate(l->R, s->torque, t);
    t[0] += l->p[1] * f[2] - l->p[2] * f[1];
    t[1] += l->p[2] * f[0] - l->p[0] * f[2];
    t[2] += l->p[0] * f[1] - l->p[1] * f[0];
  }
  morsim__xform r;
  morsim__object_world_xform(robot, &r);
  double fw[3], tw[3];
  morsim__rotate(r.R, f, fw);
  morsim__rotate(r.R, t, tw);
  morsim__robot_apply_force(self, ctx, fw, tw);
}

const morsim__type morsim__type_force_torque = {
    .name = "ForceTorque",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(force_torque_state),
    MORSIM__FIELDS(force_torque_fields),
    MORSIM__PROPS(force_torque_props),
    .frequency = 60.0,
    .tick = force_torque_tick,
};
