/* MORSE's OdometryNoiseModifier (src/morse/modifiers/odometry_noise.py):
 * an error of the odometer's scale factor and a gyroscope drift, which
 * accumulate as a real odometry's do. MORSE's builder has no name for it
 * (alter(classpath='morse.modifiers.odometry_noise.OdometryNoiseModifier',
 * ...)); morsim's is 'OdometryNoise', and the builder maps that classpath
 * to it. Parameters as MORSE's: factor (1.05), factor_sigma (0),
 * gyro_drift (0, rad per reading) and gyro_drift_sigma (0). Every reading
 * draws factor ~ N(factor, factor_sigma) and drift ~ N(gyro_drift,
 * gyro_drift_sigma) from the component's generator:
 *
 *   raw           dS *= factor;
 *   differential  (dx, dy) = factor * R(-drift_yaw) (dx, dy), where
 *                 drift_yaw accumulates the drifts; dyaw += drift;
 *   integrated    x, y, yaw get the accumulated errors: x += drift_x,
 *                 y += drift_y, yaw += drift_yaw, where drift_x/y sum the
 *                 differences between the noisy and the true steps; vx, vy
 *                 and wz are the noisy step in the previous noisy frame,
 *                 per second.
 *
 * MORSE's integrated vx, vy, wz were the *true* world steps divided by the
 * frequency (real_dx / freq): neither noisy nor a velocity. morsim
 * multiplies (the step times the frequency, a velocity in m/s) and uses
 * the noisy step, in the previous reading's noisy frame as the sensor's
 * own vx, vy (doc/compatibility.md). With factor 1 and no drift the
 * record is the sensor's own.
 *
 * The integrated steps are taken from the sensor's x, y, yaw as the
 * modifier receives them, so put it first in the chain (before a Noise);
 * the first step from the sensor's start pose (0 for its relative pose;
 * with odometry.c's `absolute`, the first reading has no step).
 *
 * The service reset_noise() (the component needs a service interface)
 * zeroes the accumulated errors, as a loop closure would. */
#include <math.h>
#include <string.h>

#include "components/modifier.h"
#include "components/noise.h"

typedef struct odometry_noise_state {
  double factor, factor_sigma, gyro_drift, gyro_drift_sigma; /* parameters */
  double drift_x, drift_y, drift_yaw;
  /* integrated: the true pose of the previous reading */
  double prev_x, prev_y, prev_yaw;
  int has_prev;
  const morsim__field *dS, *dx, *dy, *dyaw, *x, *y, *yaw, *vx, *vy, *wz;
} odometry_noise_state;

static const morsim__field odometry_noise_params[] = {
    {.name = "factor", .type = MORSIM__F_DOUBLE,
     .offset = offsetof(odometry_noise_state, factor), .def = 1.05, .attr = "_factor",
     .min = -1e3, .max = 1e3,
     .doc = "scale factor error of the odometer: the distances travelled are multiplied by it"},
    {.name = "factor_sigma", .type = MORSIM__F_DOUBLE,
     .offset = offsetof(odometry_noise_state, factor_sigma), .def = 0, .attr = "_factor_sigma",
     .min = 0, .max = 1e3, .doc = "standard deviation of the scale factor, drawn every reading"},
    {.name = "gyro_drift", .type = MORSIM__F_DOUBLE,
     .offset = offsetof(odometry_noise_state, gyro_drift), .def = 0, .attr = "_gyro_drift",
     .min = -10, .max = 10, .unit = "rad",
     .doc = "drift of the gyroscope (rad by tick), accumulated on the heading"},
    {.name = "gyro_drift_sigma", .type = MORSIM__F_DOUBLE,
     .offset = offsetof(odometry_noise_state, gyro_drift_sigma), .def = 0,
     .attr = "_gyro_drift_sigma", .min = 0, .max = 10, .unit = "rad",
     .doc = "standard deviation of the gyroscope drift, drawn every reading"},
};

static int odometry_noise_init(void *state, const morsim__object *o, morsim__buf *err) {
  (void)err;
  odometry_noise_state *s = state;
#define RESOLVE(name) s->name = morsim__record_double_field(o, #name)
  RESOLVE(dS);
  RESOLVE(dx);
  RESOLVE(dy);
  RESOLVE(dyaw);
  RESOLVE(x);
  RESOLVE(y);
  RESOLVE(yaw);
  RESOLVE(vx);
  RESOLVE(vy);
  RESOLVE(wz);
#undef RESOLVE
  return 0;
}

static double *rec(morsim__object *o, const morsim__field *f) {
  return morsim__noise_has(o, f) ? morsim__record_double(o, f) : NULL;
}

static double gauss(morsim__object *o, double mean, double sigma) {
  return mean + (sigma > 0 ? morsim__rng_gauss(o->rng, sigma) : 0.0);
}

static void odometry_noise_apply(morsim__object *o, void *state, const morsim__ctx *ctx) {
  (void)ctx;
  odometry_noise_state *s = state;
  double *dS = rec(o, s->dS);
  if (dS) { /* raw */
    *dS *= gauss(o, s->factor, s->factor_sigma);
    return;
  }
  double *x = rec(o, s->x), *y = rec(o, s->y), *yaw = rec(o, s->yaw);
  double *dx = rec(o, s->dx), *dy = rec(o, s->dy), *dyaw = rec(o, s->dyaw);
  int integrated = x && y && yaw;
  if (!integrated && !(dx && dy && dyaw)) return;
  double factor = gauss(o, s->factor, s->factor_sigma);
  double drift = gauss(o, s->gyro_drift, s->gyro_drift_sigma);
  double prev_drift_yaw = s->drift_yaw;
  s->drift_yaw += drift;
  double real_dx, real_dy, real_dyaw;
  if (integrated) {
    if (!s->has_prev) {
      /* the pose the sensor started from: the origin of its relative
       * pose, or (odometry.c's `absolute`) the first reading's */
      const morsim__field *abs = morsim__object_find_property(o, "absolute");
      int absolute = abs && abs->type == MORSIM__F_BOOL && *(int *)((char *)o->state + abs->offset);
      s->prev_x = absolute ? *x : 0.0;
      s->prev_y = absolute ? *y : 0.0;
      s->prev_yaw = absolute ? *yaw : 0.0;
      s->has_prev = 1;
    }
    real_dx = *x - s->prev_x;
    real_dy = *y - s->prev_y;
    real_dyaw = morsim__angle_normalize(*yaw - s->prev_yaw);
  } else {
    real_dx = *dx;
    real_dy = *dy;
    real_dyaw = *dyaw;
  }
  double c = cos(s->drift_yaw), sn = sin(s->drift_yaw);
  double ndx = factor * (real_dx * c + real_dy * sn);
  double ndy = factor * (real_dy * c - real_dx * sn);
  s->drift_x += ndx - real_dx;
  s->drift_y += ndy - real_dy;
  if (!integrated) {
    *dx = ndx;
    *dy = ndy;
    *dyaw += drift;
    return;
  }
  /* the noisy previous heading, before this reading's drift */
  double pyaw = s->prev_yaw + prev_drift_yaw;
  s->prev_x = *x;
  s->prev_y = *y;
  s->prev_yaw = *yaw;
  *x += s->drift_x;
  *y += s->drift_y;
  *yaw += s->drift_yaw;
  double freq = o->frequency > 0 ? o->frequency : 0;
  double *vx = rec(o, s->vx), *vy = rec(o, s->vy), *wz = rec(o, s->wz);
  if (vx) *vx = (cos(pyaw) * ndx + sin(pyaw) * ndy) * freq;
  if (vy) *vy = (-sin(pyaw) * ndx + cos(pyaw) * ndy) * freq;
  if (wz) *wz = (real_dyaw + drift) * freq;
}

extern const morsim__modifier morsim__modifier_odometry_noise;

static morsim__call_status reset_noise(morsim__call *call, morsim__object *self,
                                       const morsim__arg *args) {
  (void)call;
  (void)args;
  for (int i = 0; i < self->nmodifiers; i++) {
    if (self->modifiers[i].mod != &morsim__modifier_odometry_noise) continue;
    odometry_noise_state *s = self->modifiers[i].state;
    s->drift_x = s->drift_y = s->drift_yaw = 0.0;
  }
  return MORSIM__CALL_DONE;
}

static const morsim__service odometry_noise_services[] = {
    MORSIM__SERVICE_NOARGS("reset_noise", reset_noise),
};

static const char *const odometry_noise_types[] = {"Odometry", NULL};

const morsim__modifier morsim__modifier_odometry_noise = {
    .name = "OdometryNoise",
    .morse_class = "morse.modifiers.odometry_noise.OdometryNoiseModifier",
    .doc = "Odometry errors that accumulate: a scale factor on the distances travelled and a "
           "gyroscope drift on the heading; the service reset_noise() zeroes them",
    .types = odometry_noise_types,
    .state_size = sizeof(odometry_noise_state),
    MORSIM__PARAMS(odometry_noise_params),
    .init = odometry_noise_init,
    .apply = odometry_noise_apply,
    MORSIM__SERVICES(odometry_noise_services),
};
