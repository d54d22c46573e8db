/* Noise on a Velocity sensor: alter('Noise') on a Velocity. MORSE has no
 * modifier for this sensor (its MORSE_MODIFIER_DICT maps 'Noise' to IMU,
 * Odometry, Pose, GPS and Gyroscope only), so this one is morsim's, built
 * as MORSE's IMUNoiseModifier is: Gaussian noise of standard deviation
 * linear_std on each axis of linear_velocity and angular_std on each axis
 * of angular_velocity (sensor frame), each a number for every axis or a
 * dictionary {x, y, z} (an axis left out gets none), defaults 0.5 as the
 * IMU's. world_linear_velocity gets the same linear noise rotated into the
 * world frame, so the two velocities stay one velocity. The draws come
 * from the component's generator. */
#include <cjson/cJSON.h>
#include <math.h>
#include <string.h>

#include "components/modifier.h"
#include "components/noise.h"

typedef struct velocity_noise_state {
  double linear_std, angular_std; /* parameters */
  double lin_axis[3], ang_axis[3];
  int lin_per_axis, ang_per_axis;
  const morsim__field *lin_field, *ang_field, *world_field; /* resolved when attached */
} velocity_noise_state;

static const char *const xyz_keys[3] = {"x", "y", "z"};

static const morsim__field velocity_noise_params[] = {
    {.name = "linear_std", .type = MORSIM__F_DOUBLE,
     .offset = offsetof(velocity_noise_state, linear_std), .def = 0.5, .attr = "_linear_std_dev",
     .min = 0.0, .max = 1e3, .unit = "m/s",
     .doc = "Standard deviation for noise applied to linear velocities as dictionary with "
            "x,y,z as floats (or one float for every axis)"},
    {.name = "angular_std", .type = MORSIM__F_DOUBLE,
     .offset = offsetof(velocity_noise_state, angular_std), .def = 0.5,
     .attr = "_angular_std_dev", .min = 0.0, .max = 1e3, .unit = "rad/s",
     .doc = "Standard deviation for noise applied to angular velocities as dictionary with "
            "x,y,z as floats (or one float for every axis)"},
};

static int velocity_noise_take(void *state, const morsim__field *f, const cJSON *v,
                               morsim__buf *err) {
  velocity_noise_state *s = state;
  int lin = strcmp(f->name, "linear_std") == 0;
  if (cJSON_IsObject(v)) {
    int rc = morsim__noise_take_axes("Noise", f, v, xyz_keys, lin ? s->lin_axis : s->ang_axis,
                                     err);
    if (rc > 0) *(lin ? &s->lin_per_axis : &s->ang_per_axis) = 1;
    return rc;
  }
  if (cJSON_IsNumber(v)) *(lin ? &s->lin_per_axis : &s->ang_per_axis) = 0;
  return 0;
}

static int velocity_noise_init(void *state, const morsim__object *o, morsim__buf *err) {
  (void)err;
  velocity_noise_state *s = state;
  for (int i = 0; i < 3; i++) {
    if (!s->lin_per_axis) s->lin_axis[i] = s->linear_std;
    if (!s->ang_per_axis) s->ang_axis[i] = s->angular_std;
  }
  s->lin_field = morsim__noise_field(o, "linear_velocity", MORSIM__F_VEC3);
  s->ang_field = morsim__noise_field(o, "angular_velocity", MORSIM__F_VEC3);
  s->world_field = morsim__noise_field(o, "world_linear_velocity", MORSIM__F_VEC3);
  return 0;
}

static double *vec(morsim__object *o, const morsim__field *f) {
  return morsim__noise_has(o, f) ? (double *)((char *)o->state + f->offset) : NULL;
}

static void velocity_noise_apply(morsim__object *o, void *state, const morsim__ctx *ctx) {
  (void)ctx;
  const velocity_noise_state *s = state;
  double *lin = vec(o, s->lin_field), *ang = vec(o, s->ang_field), *world = vec(o, s->world_field);
  double dl[3] = {0, 0, 0};
  for (int i = 0; i < 3; i++) {
    morsim__noise_add(o, &dl[i], s->lin_axis[i]);
    if (lin) lin[i] += dl[i];
    if (ang) morsim__noise_add(o, &ang[i], s->ang_axis[i]);
  }
  if (world) {
    morsim__xform x;
    double dw[3];
    morsim__object_world_xform(o, &x);
    morsim__rotate(x.R, dl, dw);
    for (int i = 0; i < 3; i++) world[i] += dw[i];
  }
}

static const char *const velocity_noise_types[] = {"Velocity", NULL};

const morsim__modifier morsim__modifier_velocity_noise = {
    .name = "Noise",
    .morse_class = NULL,
    .doc = "Gaussian noise on a Velocity sensor (morsim's; MORSE has none): linear_std on "
           "linear_velocity (and, rotated, world_linear_velocity) and angular_std on "
           "angular_velocity",
    .types = velocity_noise_types,
    .state_size = sizeof(velocity_noise_state),
    MORSIM__PARAMS(velocity_noise_params),
    .take_param = velocity_noise_take,
    .init = velocity_noise_init,
    .apply = velocity_noise_apply,
};
