/* Noise on an IMU: MORSE's IMUNoiseModifier (src/morse/modifiers/
 * imu_noise.py), what alter('Noise') or alter('IMUNoise') gives an IMU.
 * Gaussian noise of standard deviation gyro_std on each axis of
 * angular_velocity and accel_std on each axis of linear_acceleration,
 * added to the value (random.gauss(value, std)), in MORSE's order: for
 * x, y, z, the rate then the acceleration. Either deviation is a number
 * for every axis or MORSE's dictionary {x, y, z} (an axis left out gets
 * none). No bias is modelled, as in MORSE. The draws come from the
 * component's generator (seeded: MORSE's were not). */
#include <cjson/cJSON.h>
#include <math.h>
#include <string.h>

#include "components/modifier.h"
#include "components/noise.h"

typedef struct imu_noise_state {
  double gyro_std, accel_std; /* parameters */
  double gyro_axis[3], accel_axis[3];
  int gyro_per_axis, accel_per_axis;
  const morsim__field *gyro_field, *accel_field; /* resolved when attached */
} imu_noise_state;

static const char *const xyz_keys[3] = {"x", "y", "z"};

static const morsim__field imu_noise_params[] = {
    {.name = "gyro_std", .type = MORSIM__F_DOUBLE, .offset = offsetof(imu_noise_state, gyro_std),
     .def = 0.5, .attr = "_gyro_std_dev", .min = 0.0, .max = 1e3, .unit = "rad/s",
     .doc = "Standard deviation for noise applied to angular velocities as dictionary with "
            "x,y,z as floats (or one float for every axis)"},
    {.name = "accel_std", .type = MORSIM__F_DOUBLE,
     .offset = offsetof(imu_noise_state, accel_std), .def = 0.5, .attr = "_accel_std_dev",
     .min = 0.0, .max = 1e4, .unit = "m/s^2",
     .doc = "Standard deviation for noise applied to linear accelerations as dictionary with "
            "x,y,z as floats (or one float for every axis)"},
};

static int imu_noise_take(void *state, const morsim__field *f, const cJSON *v, morsim__buf *err) {
  imu_noise_state *s = state;
  int gyro = strcmp(f->name, "gyro_std") == 0;
  if (cJSON_IsObject(v)) {
    int rc = morsim__noise_take_axes("Noise", f, v, xyz_keys, gyro ? s->gyro_axis : s->accel_axis,
                                     err);
    if (rc > 0) *(gyro ? &s->gyro_per_axis : &s->accel_per_axis) = 1;
    return rc;
  }
  if (cJSON_IsNumber(v)) *(gyro ? &s->gyro_per_axis : &s->accel_per_axis) = 0;
  return 0;
}

static int imu_noise_init(void *state, const morsim__object *o, morsim__buf *err) {
  (void)err;
  imu_noise_state *s = state;
  for (int i = 0; i < 3; i++) {
    if (!s->gyro_per_axis) s->gyro_axis[i] = s->gyro_std;
    if (!s->accel_per_axis) s->accel_axis[i] = s->accel_std;
  }
  s->gyro_field = morsim__noise_field(o, "angular_velocity", MORSIM__F_VEC3);
  s->accel_field = morsim__noise_field(o, "linear_acceleration", MORSIM__F_VEC3);
  return 0;
}

static void imu_noise_apply(morsim__object *o, void *state, const morsim__ctx *ctx) {
  (void)ctx;
  const imu_noise_state *s = state;
  double *gyro = morsim__noise_has(o, s->gyro_field)
                     ? (double *)((char *)o->state + s->gyro_field->offset)
                     : NULL;
  double *accel = morsim__noise_has(o, s->accel_field)
                      ? (double *)((char *)o->state + s->accel_field->offset)
                      : NULL;
  for (int i = 0; i < 3; i++) {
    if (gyro) morsim__noise_add(o, &gyro[i], s->gyro_axis[i]);
    if (accel) morsim__noise_add(o, &accel[i], s->accel_axis[i]);
  }
}

static const char *const imu_noise_types[] = {"IMU", NULL};

#define IMU_NOISE_TABLE(builder_name)                                                        \
  {                                                                                          \
      .name = builder_name,                                                                  \
      .morse_class = "morse.modifiers.imu_noise.IMUNoiseModifier",                           \
      .doc = "Gaussian noise on an IMU: gyro_std on angular_velocity and accel_std on "      \
             "linear_acceleration",                                                          \
      .types = imu_noise_types,                                                              \
      .state_size = sizeof(imu_noise_state),                                                 \
      MORSIM__PARAMS(imu_noise_params),                                                      \
      .take_param = imu_noise_take,                                                          \
      .init = imu_noise_init,                                                                \
      .apply = imu_noise_apply,                                                              \
  }

const morsim__modifier morsim__modifier_imu_noise = IMU_NOISE_TABLE("Noise");
const morsim__modifier morsim__modifier_imu_noise_alias = IMU_NOISE_TABLE("IMUNoise");
