/* Waypoint: drives a ground robot to a goal, turning on the spot when the
 * goal is far off its heading (MORSE actuators/waypoint.py, reference §4.2).
 *
 * Obstacle avoidance: MORSE's builder gives every Waypoint two Radar logic
 * sensors, Radar.L and Radar.R, at (0.7, +-0.4, 0.8) on the actuator,
 * looking along its +X with a 5 degree cone 3 m long, evaluated every 21st
 * tick (tick_skip 20) and holding their answer in between. Here each radar
 * is 9 ray casts through the scene (ctx->scene): its axis and 8 rays on
 * the cone's edge, 2.5 degrees off it. A radar fires when one of them hits
 * a robot or a passive object (not the ground, not its own robot) that
 * has none of the game properties listed in `Ignore` (comma-separated).
 * While the robot moves and the goal is farther than the radar's range
 * (distance + tolerance > 3 m), Radar.R firing turns it left, else Radar.L
 * firing turns it right, at half its speed in rad/s; otherwise it steers
 * to the goal. `ObstacleAvoidance` false switches the radars off.
 * Unlike MORSE, the turn away is always speed / 2 (MORSE turned at the
 * heading error's rate, which is 0 when the robot heads straight at its
 * goal, so an obstacle right on the path made it turn hardly at all), and
 * a radar that fires near the goal or at an ignored object leaves the
 * heading control on (MORSE then drove straight on). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "components/component.h"

typedef struct waypoint_state {
  double x, y, z, tolerance, speed;
  /* properties */
  int obstacle_avoidance, free_z, remain_at_destination;
  double angle_tolerance, speed_default;
  char target[64], ignore[128], control_type[16];
  /* internal */
  char status[16];
  int halt; /* stop() was called: command zero speed once, so the robot stops */
  double saved_speed;
  double last_goal[3];
  int radar_l, radar_r; /* the radars' answers, held between evaluations */
  int radar_skip;       /* ticks until the radars look again */
} waypoint_state;

/* MORSE's builder's radars (builder/actuators.py add_lr_radars). */
#define RADAR_X 0.7
#define RADAR_Y 0.4
#define RADAR_Z 0.8
#define RADAR_RANGE 3.0
#define RADAR_HALF_ANGLE (2.5 * M_PI / 180.0)
#define RADAR_TICK_SKIP 20

static const morsim__field waypoint_fields[] = {
    MORSIM__F(waypoint_state, x, MORSIM__F_DOUBLE, .unit = "m",
              .doc = "X coordinate of the destination, in world frame, in meter"),
    MORSIM__F(waypoint_state, y, MORSIM__F_DOUBLE, .unit = "m",
              .doc = "Y coordinate of the destination, in world frame, in meter"),
    MORSIM__F(waypoint_state, z, MORSIM__F_DOUBLE, .unit = "m",
              .doc = "Z coordinate of the destination, in world frame, in meter"),
    MORSIM__F(waypoint_state, tolerance, MORSIM__F_DOUBLE, .def = 0.5, .unit = "m",
              .doc = "Tolerance, in meter, to consider the destination as reached."),
    MORSIM__F(waypoint_state, speed, MORSIM__F_DOUBLE, .def = 1.0, .unit = "m/s",
              .doc = "If the robot is far from the destination, it will move at this speed (m/s)"),
};

/* MORSE's default for Ignore is a list ([]) while a builder value is a
 * string ("Robot,Obstacle"): unset, it reads as MORSE's. */
static void encode_ignore(morsim__jw *jw, const morsim__field *f, const void *base) {
  const char *s = (const char *)base + f->offset;
  if (*s) {
    morsim__jw_string(jw, s);
  } else {
    morsim__jw_array_begin(jw);
    morsim__jw_array_end(jw);
  }
}

/* The doc strings are MORSE's, byte for byte (get_properties shows them),
 * the runs of spaces its backslash-continued Python strings left included. */
static const morsim__field waypoint_props[] = {
    MORSIM__P(waypoint_state, obstacle_avoidance, "ObstacleAvoidance", MORSIM__F_BOOL, .def = 1,
              .attr = "_obstacle_avoidance",
              .doc = "if true (default), will activate obstacle avoidance if the radars are "
                     "present"),
    MORSIM__P(waypoint_state, free_z, "FreeZ", MORSIM__F_BOOL, .attr = "_free_z",
              .doc = "if false (default), the robot is only controlled on 'X' and heading; if "
                     "true, 'Z' is also controlled (for aerial or submarine robots)"),
    MORSIM__P(waypoint_state, angle_tolerance, "AngleTolerance", MORSIM__F_DOUBLE, .unit = "rad",
              .def = 10.0 * M_PI / 180.0, .attr = "_angle_tolerance",
              .doc = "Tolerance in radian regarding the final heading of the robot"),
    MORSIM__P(waypoint_state, speed_default, "Speed", MORSIM__F_DOUBLE, .def = 1.0, .unit = "m/s",
              .attr = "_speed", .doc = "movement speed for the robot, given in m/s"),
    MORSIM__P(waypoint_state, target, "Target", MORSIM__F_STRING, .def_str = "",
              .attr = "_target",
              .doc = "name of a blender object in the scene. When specified, this             "
                     "object will be placed at the coordinates given to the             actuator, "
                     "to indicate the expected destination of the             robot"),
    MORSIM__P(waypoint_state, ignore, "Ignore", MORSIM__F_STRING, .def_str = "",
              .attr = "_ignore", .encode = encode_ignore,
              .doc = "List of property names. If the object detected by the             radars "
                     "has any of these properties defined, it will be             ignored by the "
                     "obstacle avoidance, and will not make the             robot change its "
                     "trajectory. Useful when trying to move             close to an object of "
                     "a certain kind"),
    MORSIM__P(waypoint_state, control_type, "ControlType", MORSIM__F_STRING,
              .def_str = "Velocity", .attr = "_type",
              .doc = "Kind of control, can be one of ['Velocity', 'Position']"),
    MORSIM__P(waypoint_state, remain_at_destination, "RemainAtDestination", MORSIM__F_BOOL,
              .attr = "_remain_at_destination",
              .doc = "If true (default: false), the robot actively attempts to                 "
                     "remain at the waypoint once reached. This is especially                 "
                     "useful for flying robots that would otherwise typically fall."),
};

static void set_status(waypoint_state *s, const char *status) {
  snprintf(s->status, sizeof s->status, "%s", status);
}

/* The goal becomes where the actuator is now. */
static void goal_here(morsim__object *self, waypoint_state *s) {
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  s->x = t.p[0];
  s->y = t.p[1];
  s->z = t.p[2];
}

static int waypoint_init(morsim__object *self, morsim__ctx *ctx) {
  waypoint_state *s = MORSIM__STATE(self, waypoint_state);
  goal_here(self, s);
  s->speed = s->speed_default;
  s->last_goal[0] = s->x;
  s->last_goal[1] = s->y;
  s->last_goal[2] = s->z;
  set_status(s, "Arrived");
  return 0;
}

static double distance_to(const morsim__object *self, const waypoint_state *s, int three_d) {
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  double dx = s->x - t.p[0], dy = s->y - t.p[1], dz = three_d ? s->z - t.p[2] : 0;
  return sqrt(dx * dx + dy * dy + dz * dz);
}

/* Does the entity carry one of the comma-separated property names? */
static int ignored(const waypoint_state *s, const morsim__entity *e) {
  const struct cJSON *props = morsim__entity_properties(e);
  if (!props || !s->ignore[0]) return 0;
  const char *p = s->ignore;
  while (*p) {
    const char *end = strchr(p, ',');
    size_t len = end ? (size_t)(end - p) : strlen(p);
    char name[sizeof s->ignore];
    memcpy(name, p, len);
    name[len] = '\0';
    if (len && cJSON_GetObjectItemCaseSensitive(props, name)) return 1;
    p += len + (end ? 1 : 0);
  }
  return 0;
}

/* Radar.L (side +1) or Radar.R (side -1): does it see an obstacle? */
static int radar_fires(const morsim__object *self, const morsim__ctx *ctx,
                       const waypoint_state *s, const morsim__xform *t, int side) {
  const double local[3] = {RADAR_X, side * RADAR_Y, RADAR_Z};
  double origin[3], dirs[9 * 3];
  morsim__rotate(t->R, local, origin);
  for (int i = 0; i < 3; i++) origin[i] += t->p[i];
  const double c = cos(RADAR_HALF_ANGLE), sn = sin(RADAR_HALF_ANGLE);
  for (int k = 0; k < 9; k++) {
    double phi = (k - 1) * M_PI / 4.0;
    double d[3] = {1.0, 0.0, 0.0};
    if (k > 0) {
      d[0] = c;
      d[1] = sn * cos(phi);
      d[2] = sn * sin(phi);
    }
    morsim__rotate(t->R, d, dirs + 3 * k);
  }
  void *ignore[1] = {self->robot ? (void *)morsim__object_entity(self->robot) : NULL};
  morsim__query_filter filter = {ignore, ignore[0] ? 1 : 0};
  morsim__ray_hit hits[9];
  if (morsim__query_rays(ctx->scene, 9, origin, 1, dirs, RADAR_RANGE, &filter, hits) <= 0) return 0;
  for (int k = 0; k < 9; k++)
    if (hits[k].hit && hits[k].owner && !ignored(s, hits[k].owner)) return 1;
  return 0;
}

/* The radars look every RADAR_TICK_SKIP + 1 ticks, as MORSE's did. */
static void update_radars(const morsim__object *self, const morsim__ctx *ctx, waypoint_state *s,
                          const morsim__xform *t) {
  if (!s->obstacle_avoidance || !ctx->scene) {
    s->radar_l = s->radar_r = 0;
    return;
  }
  if (s->radar_skip > 0) {
    s->radar_skip--;
    return;
  }
  s->radar_skip = RADAR_TICK_SKIP;
  s->radar_l = radar_fires(self, ctx, s, t, +1);
  s->radar_r = radar_fires(self, ctx, s, t, -1);
}

static void waypoint_tick(morsim__object *self, morsim__ctx *ctx) {
  waypoint_state *s = MORSIM__STATE(self, waypoint_state);
  morsim__object *robot = self->robot;
  if (!robot || !robot->body) return;
  static const double zero[3] = {0, 0, 0};
  /* MORSE's stop only stops commanding, which left the robot to coast;
   * here it stops, as on arrival. */
  if (s->halt) {
    s->halt = 0;
    morsim__robot_apply_speed(self, ctx, zero, zero);
  }
  int changed = s->x != s->last_goal[0] || s->y != s->last_goal[1] || s->z != s->last_goal[2];
  s->last_goal[0] = s->x;
  s->last_goal[1] = s->y;
  s->last_goal[2] = s->z;
  if (!s->remain_at_destination && strcmp(s->status, "Arrived") == 0 && !changed) return;

  double dist = distance_to(self, s, s->free_z);
  if (dist - s->tolerance <= 0) {
    morsim__robot_apply_speed(self, ctx, zero, zero);
    set_status(s, "Arrived");
    if (self->running) morsim__ctx_complete(ctx, self, MORSIM__STATUS_SUCCESS, "\"Arrived\"");
    return;
  }
  if (s->speed == 0) return; /* how stop() holds the robot */
  if (strcmp(s->status, "Stop") != 0) set_status(s, "Transit");

  morsim__xform t;
  morsim__object_world_xform(self, &t);
  double goal[3] = {s->x - t.p[0], s->y - t.p[1], s->z - t.p[2]}, local[3];
  morsim__rotate_inv(t.R, goal, local);
  double angle = atan2(local[1], local[0]); /* heading error, the short way */
  double dt = self->frequency > 0 ? 1.0 / self->frequency : ctx->dt;

  double v = s->speed;
  if (dist < s->speed * dt) v = dist / dt;
  double w = 0.0;
  if (fabs(angle) >= s->angle_tolerance) {
    double rate = s->speed / 2.0;
    w = fabs(angle) / dt / 2.0 < rate ? angle / dt / 2.0 : copysign(rate, angle);
  }
  if (fabs(angle) >= 60.0 * M_PI / 180.0) v = 0.0; /* turn on the spot */
  update_radars(self, ctx, s, &t);
  /* obstacle avoidance, only while moving and far from the goal */
  if (v != 0 && dist + s->tolerance > RADAR_RANGE) {
    if (s->radar_r) w = s->speed / 2.0;       /* obstacle on the right: turn left */
    else if (s->radar_l) w = -s->speed / 2.0; /* on the left: turn right */
  }

  double lin[3] = {v, 0, 0}, ang[3] = {0, 0, w};
  if (s->free_z) {
    double n = sqrt(local[0] * local[0] + local[1] * local[1] + local[2] * local[2]);
    if (n > 0) {
      lin[0] = fabs(v * local[0] / n);
      lin[2] = v * local[2] / n;
    }
  }
  morsim__robot_apply_speed(self, ctx, lin, ang);
}

static void waypoint_interrupt(morsim__object *self, morsim__ctx *ctx) {
  waypoint_state *s = MORSIM__STATE(self, waypoint_state);
  goal_here(self, s);
  s->speed = 0.0;
}

static const morsim__param dest_params[] = {
    {"x", MORSIM__P_NUMBER, NULL},
    {"y", MORSIM__P_NUMBER, NULL},
    {"z", MORSIM__P_NUMBER, NULL},
    {"tolerance", MORSIM__P_NUMBER, "0.5"},
    {"speed", MORSIM__P_NUMBER, "1.0"},
};

static void set_goal(waypoint_state *s, const morsim__arg *a) {
  s->x = a[0].num;
  s->y = a[1].num;
  s->z = a[2].num;
  s->tolerance = a[3].num;
  s->speed = a[4].num;
  set_status(s, "Transit");
}

static morsim__call_status setdest(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  waypoint_state *s = MORSIM__STATE(self, waypoint_state);
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  double dx = a[0].num - t.p[0], dy = a[1].num - t.p[1], dz = a[2].num - t.p[2];
  if (sqrt(dx * dx + dy * dy + dz * dz) - a[3].num <= 0) {
    morsim__jw_bool(&call->result, false);
    return MORSIM__CALL_DONE;
  }
  set_goal(s, a);
  morsim__jw_bool(&call->result, true);
  return MORSIM__CALL_DONE;
}

static morsim__call_status go_to(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  set_goal(MORSIM__STATE(self, waypoint_state), a);
  return MORSIM__CALL_PENDING;
}

static morsim__call_status stop(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  waypoint_state *s = MORSIM__STATE(self, waypoint_state);
  if (s->speed != 0) s->saved_speed = s->speed;
  s->speed = 0.0;
  s->halt = 1;
  set_status(s, "Stop");
  morsim__jw_string(&call->result, s->status);
  return MORSIM__CALL_DONE;
}

static morsim__call_status resume(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  waypoint_state *s = MORSIM__STATE(self, waypoint_state);
  if (s->saved_speed != 0) s->speed = s->saved_speed;
  s->halt = 0;
  set_status(s, "Transit");
  morsim__jw_string(&call->result, s->status);
  return MORSIM__CALL_DONE;
}

static morsim__call_status get_status(morsim__call *call, morsim__object *self,
                                      const morsim__arg *a) {
  morsim__jw_string(&call->result, MORSIM__STATE(self, waypoint_state)->status);
  return MORSIM__CALL_DONE;
}

static const morsim__service waypoint_services[] = {
    MORSIM__SERVICE("setdest", setdest, dest_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE("goto", go_to, dest_params, 1, MORSIM__POLICY_INTERRUPTIBLE),
    MORSIM__SERVICE_NOARGS("stop", stop),
    MORSIM__SERVICE_NOARGS("resume", resume),
    MORSIM__SERVICE_NOARGS("get_status", get_status),
};

const morsim__type morsim__type_waypoint = {
    .name = "Waypoint",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(waypoint_state),
    MORSIM__FIELDS(waypoint_fields),
    MORSIM__PROPS(waypoint_props),
    MORSIM__SERVICES(waypoint_services),
    .frequency = 60.0,
    .init = waypoint_init,
    .tick = waypoint_tick,
    .interrupt = waypoint_interrupt,
};
