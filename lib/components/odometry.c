/* Odometry (reference §4.1, MORSE's sensors/odometry.py) with MORSE's
 * three abstraction levels, each reported by `details` as the class MORSE
 * instantiates for it:
 *
 *   raw           (RawOdometry)   dS: the 3-D distance between the
 *                                 sensor's successive poses;
 *   differential  (Odometry)      dx, dy, dz, dyaw, dpitch, droll: the
 *                                 differences of successive poses, both
 *                                 expressed in the sensor's frame at init,
 *                                 angles normalised to (-pi, pi];
 *   integrated    (IntegratedOdometry, the default)  x..roll and
 *                                 vx, vy, vz, wz, wy, wx.
 *
 * Integrated, x..roll: MORSE changed their meaning in 2017 (bad1831b,
 * "odometry is given in robot coordinates": the absolute world pose),
 * while its own tests still expect the pose relative to the start. morsim
 * gives, by the scene's (the builder's) property `absolute`, which MORSE
 * has not and get_properties does not list:
 *   false (the default)  the sensor's pose relative to its pose at init,
 *                        in its frame at init (world pose minus start
 *                        pose rotated into the start frame): what MORSE's
 *                        tests and every odometry before 2017 gave;
 *   true                 the sensor's absolute world pose, MORSE HEAD's.
 * v*, w*: as MORSE computes them, the motion since the previous reading in
 * the previous reading's sensor frame (x, y, z and its Euler XYZ angles)
 * per second; divided by the robot time between the readings, which is
 * MORSE's 1/frequency when the frequency divides the tick rate. The
 * previous reading starts as the pose at init, so the first tick's are
 * right (MORSE's were garbage: it differenced from the identity).
 */
#include "components/component.h"

#include <math.h>
#include <string.h>

typedef struct odometry_state {
  double dS;
  double dx, dy, dz, dyaw, dpitch, droll;
  double x, y, z, yaw, pitch, roll, vx, vy, vz, wz, wy, wx;
  int absolute;
  /* not fields */
  morsim__xform origin; /* the sensor's world pose at init */
  morsim__xform prev;   /* and at the previous reading */
  double prev_t;
} odometry_state;

#define RAW MORSIM__LEVELS("raw")
#define DIFF MORSIM__LEVELS("differential")
#define INTEG MORSIM__LEVELS("integrated")

static const morsim__field odometry_fields[] = {
    MORSIM__F(odometry_state, dS, MORSIM__F_DOUBLE, .unit = "m", RAW,
              .doc = "curvilinear distance since last tick"),
    MORSIM__F(odometry_state, dx, MORSIM__F_DOUBLE, .unit = "m", DIFF,
              .doc = "delta of X coordinate of the sensor"),
    MORSIM__F(odometry_state, dy, MORSIM__F_DOUBLE, .unit = "m", DIFF,
              .doc = "delta of Y coordinate of the sensor"),
    MORSIM__F(odometry_state, dz, MORSIM__F_DOUBLE, .unit = "m", DIFF,
              .doc = "delta of Z coordinate of the sensor"),
    MORSIM__F(odometry_state, dyaw, MORSIM__F_DOUBLE, .unit = "rad", DIFF,
              .doc = "delta of rotation angle with respect to the Z axis"),
    MORSIM__F(odometry_state, dpitch, MORSIM__F_DOUBLE, .unit = "rad", DIFF,
              .doc = "delta of rotation angle with respect to the Y axis"),
    MORSIM__F(odometry_state, droll, MORSIM__F_DOUBLE, .unit = "rad", DIFF,
              .doc = "delta of rotation angle with respect to the X axis"),
    MORSIM__F(odometry_state, x, MORSIM__F_DOUBLE, .unit = "m", INTEG,
              .doc = "X coordinate of the sensor"),
    MORSIM__F(odometry_state, y, MORSIM__F_DOUBLE, .unit = "m", INTEG,
              .doc = "Y coordinate of the sensor"),
    MORSIM__F(odometry_state, z, MORSIM__F_DOUBLE, .unit = "m", INTEG,
              .doc = "Z coordinate of the sensor"),
    MORSIM__F(odometry_state, yaw, MORSIM__F_DOUBLE, .unit = "rad", INTEG,
              .doc = "rotation angle with respect to the Z axis"),
    MORSIM__F(odometry_state, pitch, MORSIM__F_DOUBLE, .unit = "rad", INTEG,
              .doc = "rotation angle with respect to the Y axis"),
    MORSIM__F(odometry_state, roll, MORSIM__F_DOUBLE, .unit = "rad", INTEG,
              .doc = "rotation angle with respect to the X axis"),
    MORSIM__F(odometry_state, vx, MORSIM__F_DOUBLE, .unit = "m/s", INTEG,
              .doc = "linear velocity related to the X coordinate of the sensor"),
    MORSIM__F(odometry_state, vy, MORSIM__F_DOUBLE, .unit = "m/s", INTEG,
              .doc = "linear velocity related to the Y coordinate of the sensor"),
    MORSIM__F(odometry_state, vz, MORSIM__F_DOUBLE, .unit = "m/s", INTEG,
              .doc = "linear velocity related to the Z coordinate of the sensor"),
    MORSIM__F(odometry_state, wz, MORSIM__F_DOUBLE, .unit = "rad/s", INTEG,
              .doc = "angular velocity related to the Z coordinate of the sensor"),
    MORSIM__F(odometry_state, wy, MORSIM__F_DOUBLE, .unit = "rad/s", INTEG,
              .doc = "angular velocity related to the Y coordinate of the sensor"),
    MORSIM__F(odometry_state, wx, MORSIM__F_DOUBLE, .unit = "rad/s", INTEG,
              .doc = "angular velocity related to the X coordinate of the sensor"),
};

static const morsim__field odometry_props[] = {
    /* morsim's, set by the scene or the builder's properties(absolute=True)
     * only: MORSE's Odometry has no property, so get_properties,
     * get_configurations and set_property do not know it (see above) */
    MORSIM__P(odometry_state, absolute, "absolute", MORSIM__F_BOOL, .def = 0, .attr = "_absolute",
              .builder_only = 1,
              .doc = "integrated level: x, y, z, yaw, pitch, roll are the absolute world pose "
                     "(MORSE since 2017) instead of the pose relative to the sensor's pose at "
                     "start (the default, which MORSE's tests expect)"),
};

/* MORSE's order of levels is raw, differential, integrated; the first
 * here is the default. */
static const char *const odometry_levels[] = {"integrated", "raw", "differential", NULL};
static const char *const odometry_level_classes[] = {"IntegratedOdometry", "RawOdometry",
                                                     "Odometry", NULL};

static int odometry_init(morsim__object *self, morsim__ctx *ctx) {
  odometry_state *s = MORSIM__STATE(self, odometry_state);
  morsim__object_world_xform(self, &s->origin);
  s->prev = s->origin;
  s->prev_t = ctx->now;
  return 0;
}

static void euler(const morsim__xform *t, double *yaw, double *pitch, double *roll) {
  morsim__xform_to_euler(t, roll, pitch, yaw);
}

static void odometry_tick(morsim__object *self, morsim__ctx *ctx) {
  odometry_state *s = MORSIM__STATE(self, odometry_state);
  morsim__xform now, cur, prev;
  morsim__object_world_xform(self, &now);
  /* both in the frame at init, as MORSE's current_pos and previous_pos */
  morsim__xform_relative(&s->origin, &now, &cur);
  morsim__xform_relative(&s->origin, &s->prev, &prev);
  const char *level = self->level ? self->level : odometry_levels[0];
  if (strcmp(level, "raw") == 0) {
    double d[3] = {cur.p[0] - prev.p[0], cur.p[1] - prev.p[1], cur.p[2] - prev.p[2]};
    s->dS = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  } else if (strcmp(level, "differential") == 0) {
    double cy, cp, cr, py, pp, pr;
    euler(&cur, &cy, &cp, &cr);
    euler(&prev, &py, &pp, &pr);
    s->dx = cur.p[0] - prev.p[0];
    s->dy = cur.p[1] - prev.p[1];
    s->dz = cur.p[2] - prev.p[2];
    s->dyaw = morsim__angle_normalize(cy - py);
    s->dpitch = morsim__angle_normalize(cp - pp);
    s->droll = morsim__angle_normalize(cr - pr);
  } else { /* integrated */
    const morsim__xform *pose = s->absolute ? &now : &cur;
    s->x = pose->p[0];
    s->y = pose->p[1];
    s->z = pose->p[2];
    euler(pose, &s->yaw, &s->pitch, &s->roll);
    double dt = ctx->now - s->prev_t;
    if (dt > 0) {
      morsim__xform delta;
      double dyaw, dpitch, droll;
      morsim__xform_relative(&s->prev, &now, &delta);
      euler(&delta, &dyaw, &dpitch, &droll);
      s->vx = delta.p[0] / dt;
      s->vy = delta.p[1] / dt;
      s->vz = delta.p[2] / dt;
      s->wz = dyaw / dt;
      s->wy = dpitch / dt;
      s->wx = droll / dt;
    }
  }
  s->prev = now;
  s->prev_t = ctx->now;
}

const morsim__type morsim__type_odometry = {
    .name = "Odometry",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(odometry_state),
    MORSIM__FIELDS(odometry_fields),
    MORSIM__PROPS(odometry_props),
    .frequency = 60.0,
    .levels = odometry_levels,
    .level_classes = odometry_level_classes,
    .init = odometry_init,
    .tick = odometry_tick,
};
