/* Velocity: the sensor's linear and angular velocity in its own frame,
 * and its linear velocity in the world frame (reference §4.1, MORSE's
 * sensors/velocity.py), by MORSE's ComputationMode (kinematics.h).
 *
 * Unlike MORSE, the linear velocities are those of the sensor's own point
 * (the robot's plus w x r for a sensor off the robot's origin) in both
 * modes; MORSE's Velocity mode gave the robot origin's. For a sensor at
 * the origin both are the same. Position mode's first tick differences
 * the pose at init (MORSE's measured from a time of 0). */
#include "components/kinematics.h"

typedef struct velocity_state {
  double linear_velocity[3], angular_velocity[3], world_linear_velocity[3];
  char computation_mode[MORSIM__KIN_MODE_SIZE];
  morsim__kin kin;
} velocity_state;

static const morsim__field velocity_fields[] = {
    MORSIM__F(velocity_state, linear_velocity, MORSIM__F_VEC3, .unit = "m/s",
              .doc = "velocity in sensor x, y, z axes (in meter . sec ^ -1)"),
    MORSIM__F(velocity_state, angular_velocity, MORSIM__F_VEC3, .unit = "rad/s",
              .doc = "rates in sensor x, y, z axes (in radian . sec ^ -1)"),
    MORSIM__F(velocity_state, world_linear_velocity, MORSIM__F_VEC3, .unit = "m/s",
              .doc = "velocity in world x, y, z axes (in meter . sec ^ -1)"),
};

static const morsim__field velocity_props[] = {
    MORSIM__KIN_MODE_PROP(velocity_state, computation_mode),
};

static int velocity_init(morsim__object *self, morsim__ctx *ctx) {
  velocity_state *s = MORSIM__STATE(self, velocity_state);
  morsim__kin_start(&s->kin, self, ctx, s->computation_mode);
  return 0;
}

static void velocity_tick(morsim__object *self, morsim__ctx *ctx) {
  velocity_state *s = MORSIM__STATE(self, velocity_state);
  morsim__kin_sample k;
  if (morsim__kin_update(&s->kin, self, ctx, s->computation_mode, &k) != 0) return;
  if (!k.has_vel) return; /* Position mode's very first sample: nothing to difference */
  morsim__rotate_inv(k.pose.R, k.v, s->linear_velocity);
  morsim__rotate_inv(k.pose.R, k.w, s->angular_velocity);
  for (int i = 0; i < 3; i++) s->world_linear_velocity[i] = k.v[i];
}

const morsim__type morsim__type_velocity = {
    .name = "Velocity",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(velocity_state),
    MORSIM__FIELDS(velocity_fields),
    MORSIM__PROPS(velocity_props),
    .frequency = 60.0,
    .init = velocity_init,
    .tick = velocity_tick,
};
