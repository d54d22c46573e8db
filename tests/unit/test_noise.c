/* The noise modifiers of issue 12 (components/{pose,imu,velocity,
 * odometry}_noise.c): MORSE's Noise on Pose, Odometry, GPS, Gyroscope and
 * IMU with its parameter names and defaults, morsim's Noise on Velocity,
 * and OdometryNoise with reset_noise. Each noisy world is compared with a
 * clean twin (the same scene without the modifier, so the same physics):
 * the difference is the noise, measured over 1,000 readings, drawn from
 * the component's seeded generator. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "components/modifier.h"
#include "unit_support.h"

#define N 1000

/* An ATRV `r` (yaw `yaw`) with component `r.s` of `type` at `level` (NULL:
 * the default) with modifier `mod` and its `params` (mod NULL: none), a
 * MotionVW `r.m`, services on, seeded, started. */
static const char *twin_props = ""; /* the component's "properties" entry, or "" */
static double twin_x;                /* the robot's x */

static morsim_world *twin(const char *type, const char *level, const char *mod,
                          const char *params, uint64_t seed, double yaw) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_seed(w, seed), 0);
  char scene[1024];
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"environment\": {\"properties\": {\"longitude\": 43.6, "
           "\"latitude\": 1.4333, \"altitude\": 135}}, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", "
           "\"pose\": [%.17g, 0, 0.1, 0, 0, %.17g], \"components\": [{\"name\": \"r.s\", "
           "\"type\": \"%s\", \"services\": true%s%s%s%s}, {\"name\": \"r.m\", \"type\": "
           "\"MotionVW\", \"services\": true}]}]}",
           twin_x, yaw, type, level ? ", \"level\": \"" : "", level ? level : "", level ? "\"" : "",
           twin_props);
  int rc = morsim_world_load_scene(w, scene, strlen(scene));
  ck_assert_msg(rc == 0, "load: %s", morsim_world_errmsg(w));
  if (mod) {
    rc = morsim_component_add_modifier(w, "r.s", mod, params);
    ck_assert_msg(rc == 0, "alter(%s, %s): %s", mod, params ? params : "", morsim_world_errmsg(w));
  }
  rc = morsim_world_start(w);
  ck_assert_msg(rc == 0, "start: %s", morsim_world_errmsg(w));
  return w;
}

static cJSON *data(morsim_world *w) {
  static char buf[1 << 16];
  int n = morsim_component_get_data(w, "r.s", buf, sizeof buf);
  ck_assert_msg(n > 0, "get_data: %s", morsim_world_errmsg(w));
  cJSON *j = cJSON_ParseWithLength(buf, (size_t)n);
  ck_assert_ptr_nonnull(j);
  return j;
}

/* A number of the record: key, or key[i] of a vector. */
static double value(const cJSON *rec, const char *key, int i) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(rec, key);
  ck_assert_msg(v != NULL, "no %s", key);
  if (i >= 0) v = cJSON_GetArrayItem(v, i);
  ck_assert_msg(cJSON_IsNumber(v), "%s[%d] is not a number", key, i);
  return v->valuedouble;
}

typedef struct {
  double sum, sum2, max_abs;
  int n;
} stats;

static void add(stats *s, double d) {
  s->sum += d;
  s->sum2 += d * d;
  if (fabs(d) > s->max_abs) s->max_abs = fabs(d);
  s->n++;
}
static double mean(const stats *s) { return s->sum / s->n; }
static double sdev(const stats *s) {
  double m = mean(s);
  return sqrt(s->sum2 / s->n - m * m);
}

/* The noise of `nkeys` numbers (keys[k], index idx[k]) over N ticks. */
static void measure(morsim_world *noisy, morsim_world *clean, const char *const *keys,
                    const int *idx, int nkeys, stats *out) {
  memset(out, 0, sizeof *out * (size_t)nkeys);
  for (int t = 0; t < N; t++) {
    ck_assert_int_eq(morsim_world_step(noisy, 1), 0);
    ck_assert_int_eq(morsim_world_step(clean, 1), 0);
    cJSON *a = data(noisy), *b = data(clean);
    for (int k = 0; k < nkeys; k++)
      add(&out[k], value(a, keys[k], idx[k]) - value(b, keys[k], idx[k]));
    cJSON_Delete(a);
    cJSON_Delete(b);
  }
}

/* A standard deviation measured over N samples: within 10 % (the sample
 * deviation's own is 2.2 % at N = 1000: 4.5 of them), its mean within
 * 4 standard errors. */
#define ASSERT_SIGMA(st, sigma, what)                                                         \
  do {                                                                                       \
    ck_assert_msg(fabs(sdev(&(st)) - (sigma)) < 0.1 * (sigma), "%s: std %.5f, expected %.5f", \
                  what, sdev(&(st)), (double)(sigma));                                        \
    ck_assert_msg(fabs(mean(&(st))) < 4 * (sigma) / sqrt(N), "%s: mean %.5f", what,           \
                  mean(&(st)));                                                               \
  } while (0)
#define ASSERT_CLEAN(st, what) \
  ck_assert_msg((st).max_abs == 0.0, "%s: noise %.3g where none was asked", what, (st).max_abs)

static const char *const pose_keys[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
static const int scalars[6] = {-1, -1, -1, -1, -1, -1};
#define DEG5 (5 * M_PI / 180)

START_TEST(test_pose_pos_std_0_05_over_1000_samples) {
  morsim_world *n = twin("Pose", NULL, "Noise", "{\"pos_std\": 0.05}", 7, 0),
               *c = twin("Pose", NULL, NULL, NULL, 7, 0);
  stats st[6];
  measure(n, c, pose_keys, scalars, 6, st);
  for (int k = 0; k < 3; k++) ASSERT_SIGMA(st[k], 0.05, pose_keys[k]);
  for (int k = 3; k < 6; k++) ASSERT_SIGMA(st[k], DEG5, pose_keys[k]); /* rot_std's default */
  morsim_world_free(n);
  morsim_world_free(c);
}
END_TEST

START_TEST(test_same_seed_same_numbers_other_seed_others) {
  morsim_world *a = twin("Pose", NULL, "Noise", NULL, 99, 0),
               *b = twin("Pose", NULL, "Noise", NULL, 99, 0),
               *c = twin("Pose", NULL, "Noise", NULL, 100, 0);
  for (int t = 0; t < 50; t++) {
    ck_assert_int_eq(morsim_world_step(a, 1), 0);
    ck_assert_int_eq(morsim_world_step(b, 1), 0);
    ck_assert_int_eq(morsim_world_step(c, 1), 0);
    char ta[512], tb[512], tc[512];
    ck_assert_int_gt(morsim_component_get_data(a, "r.s", ta, sizeof ta), 0);
    ck_assert_int_gt(morsim_component_get_data(b, "r.s", tb, sizeof tb), 0);
    ck_assert_int_gt(morsim_component_get_data(c, "r.s", tc, sizeof tc), 0);
    ck_assert_str_eq(ta, tb);
    ck_assert_str_ne(ta, tc);
  }
  morsim_world_free(a);
  morsim_world_free(b);
  morsim_world_free(c);
}
END_TEST

START_TEST(test_odometry_takes_pose_noise_at_its_integrated_level) {
  morsim_world *n = twin("Odometry", NULL, "PoseNoise", "{\"pos_std\": {\"x\": 0.1}, "
                         "\"rot_std\": 0.02}", 3, 0),
               *c = twin("Odometry", NULL, NULL, NULL, 3, 0);
  stats st[6];
  measure(n, c, pose_keys, scalars, 6, st);
  ASSERT_SIGMA(st[0], 0.1, "x");
  ASSERT_CLEAN(st[1], "y"); /* a dictionary without y, z: none there */
  ASSERT_CLEAN(st[2], "z");
  for (int k = 3; k < 6; k++) ASSERT_SIGMA(st[k], 0.02, pose_keys[k]);
  morsim_world_free(n);
  morsim_world_free(c);
  /* the differential level has no x..yaw: MORSE's `if variable in data` */
  static const char *const dkeys[3] = {"dx", "dy", "dyaw"};
  n = twin("Odometry", "differential", "Noise", NULL, 3, 0);
  c = twin("Odometry", "differential", NULL, NULL, 3, 0);
  measure(n, c, dkeys, scalars, 3, st);
  for (int k = 0; k < 3; k++) ASSERT_CLEAN(st[k], dkeys[k]);
  morsim_world_free(n);
  morsim_world_free(c);
}
END_TEST

START_TEST(test_gyroscope_takes_orientation_noise) {
  static const char *const keys[3] = {"roll", "pitch", "yaw"};
  morsim_world *n = twin("Gyroscope", NULL, "Noise", "{\"rot_std\": 0.03}", 5, 0),
               *c = twin("Gyroscope", NULL, NULL, NULL, 5, 0);
  stats st[3];
  measure(n, c, keys, scalars, 3, st);
  for (int k = 0; k < 3; k++) ASSERT_SIGMA(st[k], 0.03, keys[k]);
  morsim_world_free(n);
  morsim_world_free(c);
  /* _2D: yaw only (pos_std is a parameter too, and there is nothing for it) */
  n = twin("Gyroscope", NULL, "PoseNoise", "{\"_2D\": true, \"pos_std\": 1.0}", 5, 0);
  c = twin("Gyroscope", NULL, NULL, NULL, 5, 0);
  measure(n, c, keys, scalars, 3, st);
  ASSERT_CLEAN(st[0], "roll");
  ASSERT_CLEAN(st[1], "pitch");
  ASSERT_SIGMA(st[2], DEG5, "yaw");
  morsim_world_free(n);
  morsim_world_free(c);
}
END_TEST

START_TEST(test_gps_takes_position_noise_at_its_simple_level) {
  static const char *const keys[3] = {"x", "y", "z"};
  morsim_world *n = twin("GPS", NULL, "Noise", "{\"pos_std\": 0.5, \"_2D\": \"True\"}", 11, 0),
               *c = twin("GPS", NULL, NULL, NULL, 11, 0);
  stats st[3];
  measure(n, c, keys, scalars, 3, st);
  ASSERT_SIGMA(st[0], 0.5, "x");
  ASSERT_SIGMA(st[1], 0.5, "y");
  ASSERT_CLEAN(st[2], "z"); /* _2D (MORSE's tutorial passes the string 'True') */
  morsim_world_free(n);
  morsim_world_free(c);
  /* raw: no x, y, z, so no noise, as MORSE's */
  static const char *const raw[3] = {"longitude", "latitude", "altitude"};
  n = twin("GPS", "raw", "Noise", NULL, 11, 0);
  c = twin("GPS", "raw", NULL, NULL, 11, 0);
  measure(n, c, raw, scalars, 3, st);
  for (int k = 0; k < 3; k++) ASSERT_CLEAN(st[k], raw[k]);
  morsim_world_free(n);
  morsim_world_free(c);
}
END_TEST

START_TEST(test_imu_noise_gyro_and_accel_per_axis) {
  static const char *const keys[6] = {"angular_velocity", "angular_velocity",
                                      "angular_velocity", "linear_acceleration",
                                      "linear_acceleration", "linear_acceleration"};
  static const int idx[6] = {0, 1, 2, 0, 1, 2};
  morsim_world *n = twin("IMU", NULL, "IMUNoise",
                         "{\"gyro_std\": 0.1, \"accel_std\": {\"x\": 0.2, \"z\": 0.3}}", 13, 0),
               *c = twin("IMU", NULL, NULL, NULL, 13, 0);
  stats st[6];
  measure(n, c, keys, idx, 6, st);
  for (int k = 0; k < 3; k++) ASSERT_SIGMA(st[k], 0.1, "angular_velocity");
  ASSERT_SIGMA(st[3], 0.2, "linear_acceleration[0]");
  ASSERT_CLEAN(st[4], "linear_acceleration[1]");
  ASSERT_SIGMA(st[5], 0.3, "linear_acceleration[2]");
  morsim_world_free(n);
  morsim_world_free(c);
  /* 'Noise' is the same modifier, MORSE's defaults 0.5 and 0.5 */
  n = twin("IMU", NULL, "Noise", NULL, 13, 0);
  c = twin("IMU", NULL, NULL, NULL, 13, 0);
  measure(n, c, keys, idx, 6, st);
  for (int k = 0; k < 6; k++) ASSERT_SIGMA(st[k], 0.5, keys[k]);
  morsim_world_free(n);
  morsim_world_free(c);
}
END_TEST

START_TEST(test_velocity_noise_in_the_sensor_and_world_frames) {
  static const char *const keys[9] = {
      "linear_velocity",       "linear_velocity",       "linear_velocity",
      "angular_velocity",      "angular_velocity",      "angular_velocity",
      "world_linear_velocity", "world_linear_velocity", "world_linear_velocity"};
  static const int idx[9] = {0, 1, 2, 0, 1, 2, 0, 1, 2};
  /* the robot turned a quarter round: world x is its -y, world y its x */
  morsim_world *n = twin("Velocity", NULL, "Noise",
                         "{\"linear_std\": 0.2, \"angular_std\": {\"z\": 0.1}}", 17, M_PI / 2),
               *c = twin("Velocity", NULL, NULL, NULL, 17, M_PI / 2);
  stats st[9];
  memset(st, 0, sizeof st);
  for (int t = 0; t < N; t++) {
    ck_assert_int_eq(morsim_world_step(n, 1), 0);
    ck_assert_int_eq(morsim_world_step(c, 1), 0);
    cJSON *a = data(n), *b = data(c);
    double d[9];
    for (int k = 0; k < 9; k++) {
      d[k] = value(a, keys[k], idx[k]) - value(b, keys[k], idx[k]);
      add(&st[k], d[k]);
    }
    /* one velocity: the world noise is the sensor's rotated */
    ck_assert_double_eq_tol(d[6], -d[1], 1e-4); /* the robot settles: a tilt */
    ck_assert_double_eq_tol(d[7], d[0], 1e-4);
    ck_assert_double_eq_tol(d[8], d[2], 1e-4);
    cJSON_Delete(a);
    cJSON_Delete(b);
  }
  for (int k = 0; k < 3; k++) ASSERT_SIGMA(st[k], 0.2, "linear_velocity");
  ASSERT_CLEAN(st[3], "angular_velocity[0]");
  ASSERT_CLEAN(st[4], "angular_velocity[1]");
  ASSERT_SIGMA(st[5], 0.1, "angular_velocity[2]");
  morsim_world_free(n);
  morsim_world_free(c);
}
END_TEST

START_TEST(test_parameters_are_checked) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "r"), 0);
  ck_assert_int_eq(morsim_component_add(w, "IMU", "r.imu"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Odometry", "r.odo"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Velocity", "r.vel"), 0);
  ck_assert_int_eq(morsim_component_add_modifier(w, "r.imu", "IMUNoise", "{\"gyro_std\": -1}"),
                   MORSIM_ERANGE);
  ck_assert_int_eq(
      morsim_component_add_modifier(w, "r.imu", "Noise", "{\"accel_std\": {\"w\": 1}}"),
      MORSIM_EINVAL);
  ck_assert_msg(strstr(morsim_world_errmsg(w), "no axis 'w'"), "%s", morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_component_add_modifier(w, "r.imu", "Noise", "{\"pos_std\": 1}"),
                   MORSIM_ENOPROP);
  ck_assert_int_eq(
      morsim_component_add_modifier(w, "r.odo", "OdometryNoise", "{\"factor_sigma\": -0.1}"),
      MORSIM_ERANGE);
  ck_assert_int_eq(
      morsim_component_add_modifier(w, "r.odo", "OdometryNoise", "{\"gyro_drift\": \"a\"}"),
      MORSIM_EINVAL);
  ck_assert_int_eq(morsim_component_add_modifier(w, "r.vel", "Noise", "{\"gyro_std\": 1}"),
                   MORSIM_ENOPROP);
  ck_assert_int_eq(morsim_component_add_modifier(w, "r.vel", "OdometryNoise", NULL),
                   MORSIM_EINVAL);
  morsim_world_free(w);
  /* the defaults (the catalogue describes the same tables) */
  static const struct {
    const char *mod, *type, *param;
    double def;
  } d[] = {{"Noise", "IMU", "gyro_std", 0.5},
           {"IMUNoise", "IMU", "accel_std", 0.5},
           {"Noise", "GPS", "pos_std", 0.05},
           {"PoseNoise", "Gyroscope", "rot_std", DEG5},
           {"Noise", "Odometry", "pos_std", 0.05},
           {"Noise", "Velocity", "linear_std", 0.5},
           {"Noise", "Velocity", "angular_std", 0.5},
           {"OdometryNoise", "Odometry", "factor", 1.05},
           {"OdometryNoise", "Odometry", "factor_sigma", 0},
           {"OdometryNoise", "Odometry", "gyro_drift", 0},
           {"OdometryNoise", "Odometry", "gyro_drift_sigma", 0}};
  for (size_t i = 0; i < sizeof d / sizeof d[0]; i++) {
    morsim__buf err = MORSIM__BUF_INIT;
    const morsim__modifier *m = morsim__modifier_find(d[i].mod, morsim__type_find(d[i].type), &err);
    ck_assert_msg(m != NULL, "%s", err.data);
    morsim__buf_free(&err);
    int found = 0;
    for (int k = 0; k < m->nparams; k++)
      if (strcmp(m->params[k].name, d[i].param) == 0) {
        ck_assert_double_eq_tol(m->params[k].def, d[i].def, 1e-15);
        found = 1;
      }
    ck_assert_msg(found, "%s on %s has no parameter %s", d[i].mod, d[i].type, d[i].param);
  }
  /* MORSE's class names */
  morsim__buf err = MORSIM__BUF_INIT;
  ck_assert_str_eq(morsim__modifier_find("Noise", morsim__type_find("GPS"), &err)->morse_class,
                   "morse.modifiers.pose_noise.PositionNoiseModifier");
  ck_assert_str_eq(
      morsim__modifier_find("Noise", morsim__type_find("Gyroscope"), &err)->morse_class,
      "morse.modifiers.pose_noise.OrientationNoiseModifier");
  ck_assert_str_eq(morsim__modifier_find("Noise", morsim__type_find("IMU"), &err)->morse_class,
                   "morse.modifiers.imu_noise.IMUNoiseModifier");
  ck_assert_str_eq(
      morsim__modifier_find("OdometryNoise", morsim__type_find("Odometry"), &err)->morse_class,
      "morse.modifiers.odometry_noise.OdometryNoiseModifier");
  ck_assert_ptr_null(morsim__modifier_find("Noise", morsim__type_find("Velocity"), &err)->morse_class);
  morsim__buf_free(&err);
}
END_TEST

/* ------------------------------------------------------ OdometryNoise */

static void drive(morsim_world *w, double v, double omega) {
  char line[128];
  snprintf(line, sizeof line, "1 r.m set_speed [%.17g, %.17g]", v, omega);
  ck_assert_str_eq(us_req(w, line), "1 SUCCESS\n");
}

START_TEST(test_odometry_noise_scale_factor) {
  morsim_world *n = twin("Odometry", NULL, "OdometryNoise", NULL, 1, 0), /* factor 1.05 */
      *c = twin("Odometry", NULL, NULL, NULL, 1, 0);
  drive(n, 1.0, 0.0);
  drive(c, 1.0, 0.0);
  ck_assert_int_eq(morsim_world_step(n, 120), 0);
  ck_assert_int_eq(morsim_world_step(c, 120), 0);
  cJSON *a = data(n), *b = data(c);
  double xc = value(b, "x", -1);
  ck_assert_msg(xc > 1.5, "the robot drove %g m", xc);
  /* every step scaled by 1.05: the distance too */
  ck_assert_double_eq_tol(value(a, "x", -1), 1.05 * xc, 1e-9);
  ck_assert_double_eq_tol(value(a, "y", -1), 1.05 * value(b, "y", -1), 1e-9);
  ck_assert_double_eq_tol(value(a, "yaw", -1), value(b, "yaw", -1), 1e-12);
  /* the velocity is the noisy step times the frequency (MORSE divided) */
  ck_assert_double_eq_tol(value(a, "vx", -1), 1.05 * value(b, "vx", -1), 1e-6);
  ck_assert_double_eq_tol(value(b, "vx", -1), 1.0, 0.05);
  cJSON_Delete(a);
  cJSON_Delete(b);
  /* reset_noise (a service of the component): the error is gone, then grows again */
  ck_assert_str_eq(us_req(n, "2 r.s reset_noise"), "2 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(n, 1), 0);
  ck_assert_int_eq(morsim_world_step(c, 1), 0);
  a = data(n);
  b = data(c);
  double step = 1.0 / 60; /* about one reading's travel at 1 m/s */
  double err = value(a, "x", -1) - value(b, "x", -1);
  ck_assert_msg(err > 0 && err < 0.06 * step, "after reset_noise the error is %g m", err);
  cJSON_Delete(a);
  cJSON_Delete(b);
  /* the service is listed by details */
  cJSON *d = us_req_json(n, "3", "3 simulation details");
  const char *text = cJSON_PrintUnformatted(d);
  ck_assert_msg(strstr(text, "\"reset_noise\""), "%s", text);
  free((void *)text);
  cJSON_Delete(d);
  morsim_world_free(n);
  morsim_world_free(c);
}
END_TEST

START_TEST(test_odometry_noise_gyro_drift) {
  morsim_world *n = twin("Odometry", NULL, "OdometryNoise",
                         "{\"factor\": 1.0, \"gyro_drift\": 0.001}", 1, 0),
               *c = twin("Odometry", NULL, NULL, NULL, 1, 0);
  drive(n, 1.0, 0.0);
  drive(c, 1.0, 0.0);
  ck_assert_int_eq(morsim_world_step(n, 60), 0);
  ck_assert_int_eq(morsim_world_step(c, 60), 0);
  cJSON *a = data(n), *b = data(c);
  /* 60 readings (the first at start) drift 0.001 rad each */
  double drift = value(a, "yaw", -1) - value(b, "yaw", -1);
  ck_assert_double_eq_tol(drift, 60 * 0.001, 1e-9);
  /* the drifted heading bends the path: y < 0 for a straight drive along x */
  ck_assert_msg(value(a, "y", -1) < -0.01, "y %g", value(a, "y", -1));
  ck_assert_double_eq_tol(value(a, "wz", -1) - value(b, "wz", -1), 0.001 * 60, 1e-6);
  cJSON_Delete(a);
  cJSON_Delete(b);
  ck_assert_str_eq(us_req(n, "2 r.s reset_noise"), "2 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(n, 1), 0);
  ck_assert_int_eq(morsim_world_step(c, 1), 0);
  a = data(n);
  b = data(c);
  ck_assert_double_eq_tol(value(a, "yaw", -1) - value(b, "yaw", -1), 0.001, 1e-9);
  cJSON_Delete(a);
  cJSON_Delete(b);
  morsim_world_free(n);
  morsim_world_free(c);
}
END_TEST

START_TEST(test_odometry_noise_on_absolute_odometry) {
  /* odometry.c's `absolute`: the world pose, from x = 2; its first
   * reading has no step before it */
  twin_props = ", \"properties\": {\"absolute\": true}";
  twin_x = 2.0;
  morsim_world *n = twin("Odometry", NULL, "OdometryNoise", NULL, 1, 0),
               *c = twin("Odometry", NULL, NULL, NULL, 1, 0);
  twin_props = "";
  twin_x = 0.0;
  drive(n, 1.0, 0.0);
  drive(c, 1.0, 0.0);
  ck_assert_int_eq(morsim_world_step(n, 120), 0);
  ck_assert_int_eq(morsim_world_step(c, 120), 0);
  cJSON *a = data(n), *b = data(c);
  double xc = value(b, "x", -1);
  ck_assert_msg(xc > 3.5, "x %g", xc);
  ck_assert_double_eq_tol(value(a, "x", -1) - 2.0, 1.05 * (xc - 2.0), 0.05 * 1.0 / 60 + 1e-6);
  cJSON_Delete(a);
  cJSON_Delete(b);
  morsim_world_free(n);
  morsim_world_free(c);
}
END_TEST

START_TEST(test_odometry_noise_raw_and_differential) {
  morsim_world *n = twin("Odometry", "raw", "OdometryNoise", "{\"factor\": 1.2}", 1, 0),
               *c = twin("Odometry", "raw", NULL, NULL, 1, 0);
  drive(n, 1.0, 0.0);
  drive(c, 1.0, 0.0);
  ck_assert_int_eq(morsim_world_step(n, 60), 0);
  ck_assert_int_eq(morsim_world_step(c, 60), 0);
  cJSON *a = data(n), *b = data(c);
  ck_assert_double_eq_tol(value(a, "dS", -1), 1.2 * value(b, "dS", -1), 1e-12);
  ck_assert_double_eq_tol(value(b, "dS", -1), 1.0 / 60, 2e-3);
  cJSON_Delete(a);
  cJSON_Delete(b);
  morsim_world_free(n);
  morsim_world_free(c);
  n = twin("Odometry", "differential", "OdometryNoise", "{\"factor\": 0.9, \"gyro_drift\": 0.01}",
           1, 0);
  c = twin("Odometry", "differential", NULL, NULL, 1, 0);
  drive(n, 1.0, 0.0);
  drive(c, 1.0, 0.0);
  ck_assert_int_eq(morsim_world_step(n, 30), 0);
  ck_assert_int_eq(morsim_world_step(c, 30), 0);
  a = data(n);
  b = data(c);
  /* 30 readings: the step rotated by the accumulated drift, scaled */
  double dr = 30 * 0.01, dx = value(b, "dx", -1), dy = value(b, "dy", -1);
  ck_assert_double_eq_tol(value(a, "dx", -1), 0.9 * (dx * cos(dr) + dy * sin(dr)), 1e-12);
  ck_assert_double_eq_tol(value(a, "dy", -1), 0.9 * (dy * cos(dr) - dx * sin(dr)), 1e-12);
  ck_assert_double_eq_tol(value(a, "dyaw", -1), value(b, "dyaw", -1) + 0.01, 1e-12);
  cJSON_Delete(a);
  cJSON_Delete(b);
  morsim_world_free(n);
  morsim_world_free(c);
}
END_TEST

int main(void) {
  Suite *s = suite_create("noise");
  TCase *tc = tcase_create("noise");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_pose_pos_std_0_05_over_1000_samples);
  tcase_add_test(tc, test_same_seed_same_numbers_other_seed_others);
  tcase_add_test(tc, test_odometry_takes_pose_noise_at_its_integrated_level);
  tcase_add_test(tc, test_gyroscope_takes_orientation_noise);
  tcase_add_test(tc, test_gps_takes_position_noise_at_its_simple_level);
  tcase_add_test(tc, test_imu_noise_gyro_and_accel_per_axis);
  tcase_add_test(tc, test_velocity_noise_in_the_sensor_and_world_frames);
  tcase_add_test(tc, test_parameters_are_checked);
  tcase_add_test(tc, test_odometry_noise_scale_factor);
  tcase_add_test(tc, test_odometry_noise_gyro_drift);
  tcase_add_test(tc, test_odometry_noise_on_absolute_odometry);
  tcase_add_test(tc, test_odometry_noise_raw_and_differential);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
