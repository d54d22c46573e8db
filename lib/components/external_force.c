/* ExternalForce: a force and a torque from the environment (wind, a
 * current), in the world frame, every tick (MORSE
 * actuators/external_force.py, reference §4.2). Applied at the robot's
 * centre of mass until it runs again (morsim__robot_apply_force). */
#include "components/component.h"

typedef struct external_force_state {
  double force[3], torque[3];
} external_force_state;

static const morsim__field external_force_fields[] = {
    MORSIM__F(external_force_state, force, MORSIM__F_VEC3, .unit = "N",
              .doc = "force along x, y, z"),
    MORSIM__F(external_force_state, torque, MORSIM__F_VEC3, .unit = "N m",
              .doc = "torque around x, y, z"),
};

static void external_force_tick(morsim__object *self, morsim__ctx *ctx) {
  external_force_state *s = MORSIM__STATE(self, external_force_state);
  if (!self->robot || !self->robot->body) return;
  morsim__robot_apply_force(self, ctx, s->force, s->torque);
}

const morsim__type morsim__type_external_force = {
    .name = "ExternalForce",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(external_force_state),
    MORSIM__FIELDS(external_force_fields),
    .frequency = 60.0,
    .tick = external_force_tick,
};
