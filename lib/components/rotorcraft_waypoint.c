/* RotorcraftWaypoint: flies a rotorcraft (a Quadrotor) to a 3-D waypoint
 * and heading with forces and torques (MORSE actuators/
 * rotorcraft_waypoint.py, reference §4.2). A cascaded PD: the horizontal
 * position error (and the velocity) becomes a roll/pitch setpoint,
 * saturated at MaxBankAngle; the altitude error becomes thrust on top of
 * the weight mass * 9.81 / (cos roll cos pitch) (that cosine no lower than
 * cos^2 MaxBankAngle); the attitude errors give the torques inertia *
 * (Kp e + Kd de/dt), scaled by thrust / weight. Thrust (along the robot's
 * z) and torques are in the robot's frame, held until the next run.
 *
 * Status "Arrived" when the actuator is within `tolerance` of the goal
 * (3-D; a running goto then completes SUCCESS "Arrived"), otherwise
 * "Transit"; it starts "Arrived" with the goal where the robot is and its
 * yaw, so it hovers there. Without RemainAtDestination an arrived
 * rotorcraft whose goal does not change gets nothing (and falls, as in
 * MORSE). Differences from MORSE (doc/compatibility.md): the goal is taken
 * at init, so a command that arrives before the first tick is kept (MORSE
 * overwrote it on its first tick); a preempted or cancelled goto leaves
 * the goal where the robot is then, so it hovers (MORSE kept flying to the
 * old one); the Target marker object is not moved. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "components/rotorcraft.h"

typedef struct rotorcraft_waypoint_state {
  double x, y, z, yaw, tolerance;
  /* properties */
  double h_pgain, h_dgain, v_pgain, v_dgain, yaw_pgain, yaw_dgain, rp_pgain, rp_dgain;
  double max_bank_angle;
  int remain_at_destination;
  char target[64];
  /* internal */
  char status[16];
  double prev_goal[3];
  double prev_err[3];
} rotorcraft_waypoint_state;

#define ST rotorcraft_waypoint_state

static const morsim__field rotorcraft_waypoint_fields[] = {
    MORSIM__F(ST, x, MORSIM__F_DOUBLE, .unit = "m", .doc = "waypoint x coordinate in meters"),
    MORSIM__F(ST, y, MORSIM__F_DOUBLE, .unit = "m", .doc = "waypoint y coordinate in meters"),
    MORSIM__F(ST, z, MORSIM__F_DOUBLE, .unit = "m", .doc = "waypoint z coordinate in meters"),
    MORSIM__F(ST, yaw, MORSIM__F_DOUBLE, .unit = "rad", .doc = "desired heading angle in radians"),
    MORSIM__F(ST, tolerance, MORSIM__F_DOUBLE, .def = 0.2, .unit = "m",
              .doc = "waypoint tolerance in meters"),
};

/* MORSE's doc strings, byte for byte (get_properties shows them). */
static const morsim__field rotorcraft_waypoint_props[] = {
    MORSIM__P(ST, h_pgain, "HorizontalPgain", MORSIM__F_DOUBLE, .def = 6.0 * M_PI / 180.0,
              .attr = "_h_pgain",
              .doc = "proportional gain for the outer horizontal position [xy] loop"),
    MORSIM__P(ST, h_dgain, "HorizontalDgain", MORSIM__F_DOUBLE, .def = 8.0 * M_PI / 180.0,
              .attr = "_h_dgain",
              .doc = "derivative gain for the outer horizontal position [xy] loop"),
    MORSIM__P(ST, v_pgain, "VerticalPgain", MORSIM__F_DOUBLE, .def = 8, .attr = "_v_pgain",
              .doc = "proportional gain for the altitude loop"),
    MORSIM__P(ST, v_dgain, "VerticalDgain", MORSIM__F_DOUBLE, .def = 8, .attr = "_v_dgain",
              .doc = "derivative gain for the altitude loop"),
    MORSIM__P(ST, yaw_pgain, "YawPgain", MORSIM__F_DOUBLE, .def = 12.0, .attr = "_yaw_pgain",
              .doc = "proportional gain for yaw control of the inner loop"),
    MORSIM__P(ST, yaw_dgain, "YawDgain", MORSIM__F_DOUBLE, .def = 6.0, .attr = "_yaw_dgain",
              .doc = "derivative gain for yaw control of the inner loop"),
    MORSIM__P(ST, rp_pgain, "RollPitchPgain", MORSIM__F_DOUBLE, .def = 9.7, .attr = "_rp_pgain",
              .doc = "proportional gain for roll/pitch control of the inner loop"),
    MORSIM__P(ST, rp_dgain, "RollPitchDgain", MORSIM__F_DOUBLE, .def = 2, .attr = "_rp_dgain",
              .doc = "derivative gain for roll/pitch control of the inner loop"),
    MORSIM__P(ST, max_bank_angle, "MaxBankAngle", MORSIM__F_DOUBLE, .def = 30.0 * M_PI / 180.0,
              .unit = "rad", .attr = "_max_bank_angle",
              .doc = "limit the maximum roll/pitch angle of the robot. This                   "
                     "effectively limits the horizontal acceleration of the robot"),
    MORSIM__P(ST, remain_at_destination, "RemainAtDestination", MORSIM__F_BOOL, .def = 1,
              .attr = "_remain_at_destination",
              .doc = "If true (default), the robot actively attempts to                 remain "
                     "at the waypoint once reached. This is especially                 useful "
                     "for flying robots that would otherwise typically fall."),
    MORSIM__P(ST, target, "Target", MORSIM__F_STRING, .def_str = "wp_target", .attr = "_target",
              .doc = "name of a blender object in the scene. When specified,                   "
                     "this object will be placed at the coordinates given to                   "
                     "the actuator, to indicate the expected destination of                    "
                     "the robot. Make sure that this object has NO_COLLISION"),
};

static void set_status(ST *s, const char *status) {
  snprintf(s->status, sizeof s->status, "%s", status);
}

/* The goal becomes where the robot is, at its yaw. */
static void goal_here(morsim__object *self, ST *s) {
  morsim__xform t;
  morsim__object_world_xform(self->robot ? self->robot : self, &t);
  double roll, pitch, yaw;
  morsim__xform_to_euler(&t, &roll, &pitch, &yaw);
  s->x = t.p[0];
  s->y = t.p[1];
  s->z = t.p[2];
  s->yaw = yaw;
}

static int rotorcraft_waypoint_init(morsim__object *self, morsim__ctx *ctx) {
  (void)ctx;
  ST *s = MORSIM__STATE(self, ST);
  goal_here(self, s);
  s->prev_goal[0] = s->x;
  s->prev_goal[1] = s->y;
  s->prev_goal[2] = s->z;
  set_status(s, "Arrived");
  return 0;
}

static void rotorcraft_waypoint_tick(morsim__object *self, morsim__ctx *ctx) {
  ST *s = MORSIM__STATE(self, ST);
  morsim__object *robot = self->robot;
  if (!robot || !robot->body) return;
  int same = s->x == s->prev_goal[0] && s->y == s->prev_goal[1] && s->z == s->prev_goal[2];
  s->prev_goal[0] = s->x;
  s->prev_goal[1] = s->y;
  s->prev_goal[2] = s->z;
  if (!s->remain_at_destination && strcmp(s->status, "Arrived") == 0 && same) return;

  double roll, pitch, yaw;
  rc_attitude(self, &roll, &pitch, &yaw);
  morsim__xform rt;
  morsim__object_world_xform(robot, &rt);
  double v[3], w[3];
  morsim__object_velocity(robot, v, w);
  const double e[3] = {s->x - rt.p[0], s->y - rt.p[1], s->z - rt.p[2]};

  /* outer loop: a PD on the horizontal position, zero velocity setpoint */
  double cx = s->h_pgain * e[0] - s->h_dgain * v[0];
  double cy = s->h_pgain * e[1] - s->h_dgain * v[1];
  double roll_sp = sin(yaw) * cx - cos(yaw) * cy;
  double pitch_sp = cos(yaw) * cx + sin(yaw) * cy;
  if (fabs(roll_sp) > s->max_bank_angle) roll_sp = copysign(s->max_bank_angle, roll_sp);
  if (fabs(pitch_sp) > s->max_bank_angle) pitch_sp = copysign(s->max_bank_angle, pitch_sp);
  double yaw_sp = rc_normalise(s->yaw);

  /* thrust: the weight, tilt compensated, plus a PD on the altitude */
  double nominal = morsim__body_mass(robot->body) * RC_GRAVITY;
  double limit = cos(s->max_bank_angle) * cos(s->max_bank_angle);
  double comp = fmax(limit, cos(roll) * cos(pitch));
  double thrust = fmax(0.0, nominal / comp + s->v_pgain * e[2] - s->v_dgain * v[2]);

  /* inner loop: a PD on the attitude */
  const double err[3] = {rc_normalise(roll_sp - roll), rc_normalise(pitch_sp - pitch),
                         rc_normalise(yaw_sp - yaw)};
  double f = self->frequency > 0 ? self->frequency : 1.0 / ctx->dt, de[3], I[3], t[3];
  for (int i = 0; i < 3; i++) de[i] = (err[i] - s->prev_err[i]) * f;
  const double kp[3] = {s->rp_pgain, s->rp_pgain, s->yaw_pgain};
  const double kd[3] = {s->rp_dgain, s->rp_dgain, s->yaw_dgain};
  rc_inertia(robot, I);
  rc_pd_torque(I, kp, kd, err, de, t);
  for (int i = 0; i < 3; i++) {
    t[i] *= nominal > 0 ? thrust / nominal : 0.0;
    s->prev_err[i] = err[i];
  }
  const double force[3] = {0.0, 0.0, thrust};
  rc_apply_local(self, ctx, force, t);

  /* arrival: measured from the actuator, as MORSE's getVectTo */
  morsim__xform at;
  morsim__object_world_xform(self, &at);
  double dx = s->x - at.p[0], dy = s->y - at.p[1], dz = s->z - at.p[2];
  if (sqrt(dx * dx + dy * dy + dz * dz) - s->tolerance <= 0) {
    set_status(s, "Arrived");
    if (self->running) morsim__ctx_complete(ctx, self, MORSIM__STATUS_SUCCESS, "\"Arrived\"");
  } else {
    set_status(s, "Transit");
  }
}

static void rotorcraft_waypoint_interrupt(morsim__object *self, morsim__ctx *ctx) {
  (void)ctx;
  goal_here(self, MORSIM__STATE(self, ST));
}

static const morsim__param dest_params[] = {
    {"x", MORSIM__P_NUMBER, NULL},
    {"y", MORSIM__P_NUMBER, NULL},
    {"z", MORSIM__P_NUMBER, NULL},
    {"yaw", MORSIM__P_NUMBER, NULL},
    {"tolerance", MORSIM__P_NUMBER, "0.2"},
};

static void set_goal(ST *s, const morsim__arg *a) {
  s->x = a[0].num;
  s->y = a[1].num;
  s->z = a[2].num;
  s->yaw = a[3].num;
  s->tolerance = a[4].num;
  set_status(s, "Transit");
}

/* setdest(x, y, z, yaw, tolerance=0.2): false, and nothing set, when the
 * robot is already within tolerance (3-D); otherwise the new goal, true. */
static morsim__call_status setdest(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  ST *s = MORSIM__STATE(self, ST);
  morsim__xform t;
  morsim__object_world_xform(self->robot ? self->robot : self, &t);
  double dx = a[0].num - t.p[0], dy = a[1].num - t.p[1], dz = a[2].num - t.p[2];
  if (sqrt(dx * dx + dy * dy + dz * dz) - a[4].num <= 0) {
    morsim__jw_bool(&call->result, false);
    return MORSIM__CALL_DONE;
  }
  set_goal(s, a);
  morsim__jw_bool(&call->result, true);
  return MORSIM__CALL_DONE;
}

/* goto(x, y, z, yaw, tolerance=0.2): async, answers SUCCESS "Arrived". */
static morsim__call_status go_to(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  (void)call;
  set_goal(MORSIM__STATE(self, ST), a);
  return MORSIM__CALL_PENDING;
}

static morsim__call_status get_status(morsim__call *call, morsim__object *self,
                                      const morsim__arg *a) {
  (void)a;
  morsim__jw_string(&call->result, MORSIM__STATE(self, ST)->status);
  return MORSIM__CALL_DONE;
}

static const morsim__service rotorcraft_waypoint_services[] = {
    MORSIM__SERVICE("setdest", setdest, dest_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE("goto", go_to, dest_params, 1, MORSIM__POLICY_INTERRUPTIBLE),
    MORSIM__SERVICE_NOARGS("get_status", get_status),
};

const morsim__type morsim__type_rotorcraft_waypoint = {
    .name = "RotorcraftWaypoint",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(ST),
    MORSIM__FIELDS(rotorcraft_waypoint_fields),
    MORSIM__PROPS(rotorcraft_waypoint_props),
    MORSIM__SERVICES(rotorcraft_waypoint_services),
    .frequency = 60.0,
    .init = rotorcraft_waypoint_init,
    .tick = rotorcraft_waypoint_tick,
    .interrupt = rotorcraft_waypoint_interrupt,
};
