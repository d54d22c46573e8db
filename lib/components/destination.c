/* Destination: moves the robot in a straight line towards a point, without
 * turning, at `Speed` until it is within `Tolerance` (MORSE
 * actuators/destination.py, reference §4.2): holonomic motion for tests and
 * for flying or omnidirectional robots. The goal is a world point, measured
 * from the actuator (3-D distance); status "Transit" while moving, "Stop"
 * there (MORSE's robot move_status).
 *
 * MORSE applied the world direction as the robot's local velocity, which is
 * right only while the robot's yaw (and roll and pitch) are 0; here the
 * direction is turned into the robot's frame, so it heads for the goal in
 * any attitude (doc/compatibility.md). A step never overshoots the goal.
 * MORSE's Destination has no services; get_status (the move_status a
 * Waypoint's get_status read in MORSE) is morsim's. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "components/component.h"

typedef struct destination_state {
  double x, y, z;
  /* properties */
  double tolerance, speed;
  char control_type[16];
  int remain_at_destination;
  /* internal */
  double previous[3];
  char status[16];
} destination_state;

static const morsim__field destination_fields[] = {
    MORSIM__F(destination_state, x, MORSIM__F_DOUBLE, .unit = "m",
              .doc = "X coordinate of the destination"),
    MORSIM__F(destination_state, y, MORSIM__F_DOUBLE, .unit = "m",
              .doc = "Y coordinate of the destination"),
    MORSIM__F(destination_state, z, MORSIM__F_DOUBLE, .unit = "m",
              .doc = "Z coordinate of the destination"),
};

/* MORSE declared Tolerance and Speed without a type or a doc string: its
 * get_properties shows "" and add_property's default doc. */
static const morsim__field destination_props[] = {
    MORSIM__P(destination_state, tolerance, "Tolerance", MORSIM__F_DOUBLE, .def = 0.5,
              .unit = "m", .attr = "_tolerance", .pytype = "",
              .doc = "(no documentation available yet)"),
    MORSIM__P(destination_state, speed, "Speed", MORSIM__F_DOUBLE, .def = 5.0, .unit = "m/s",
              .attr = "_speed", .pytype = "", .doc = "(no documentation available yet)"),
    MORSIM__P(destination_state, control_type, "ControlType", MORSIM__F_STRING,
              .def_str = "Velocity", .attr = "_type",
              .doc = "Kind of control, can be one of ['Velocity', 'Position']"),
    MORSIM__P(destination_state, remain_at_destination, "RemainAtDestination", MORSIM__F_BOOL,
              .attr = "_remain_at_destination",
              .doc = "If true (default: false), the robot actively attempts to                 "
                     "remain at the destination once reached. This is especially                 "
                     "useful for flying robots that would otherwise typically fall."),
};

static void set_status(destination_state *s, const char *status) {
  snprintf(s->status, sizeof s->status, "%s", status);
}

static int destination_init(morsim__object *self, morsim__ctx *ctx) {
  (void)ctx;
  destination_state *s = MORSIM__STATE(self, destination_state);
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  s->x = s->previous[0] = t.p[0];
  s->y = s->previous[1] = t.p[1];
  s->z = s->previous[2] = t.p[2];
  set_status(s, "Stop"); /* MORSE's Robot starts with move_status "Stop" */
  return 0;
}

static void destination_tick(morsim__object *self, morsim__ctx *ctx) {
  destination_state *s = MORSIM__STATE(self, destination_state);
  if (!self->robot) return;
  int same = s->x == s->previous[0] && s->y == s->previous[1] && s->z == s->previous[2];
  s->previous[0] = s->x;
  s->previous[1] = s->y;
  s->previous[2] = s->z;
  /* Nothing to do: not asked to hold the goal, there, and no new goal. */
  if (!s->remain_at_destination && strcmp(s->status, "Stop") == 0 && same) return;

  morsim__xform me, robot;
  morsim__object_world_xform(self, &me);
  morsim__object_world_xform(self->robot, &robot);
  double d[3] = {s->x - me.p[0], s->y - me.p[1], s->z - me.p[2]};
  double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  double world[3] = {0, 0, 0}, lin[3] = {0, 0, 0};
  static const double ang[3] = {0, 0, 0};
  double f = self->frequency > 0 ? self->frequency : 1.0 / ctx->dt;
  int position = strcmp(s->control_type, "Position") == 0;
  if (dist > s->tolerance) {
    set_status(s, "Transit");
    double v = s->speed;
    if (v > dist * f) v = dist * f; /* the last step lands on the goal */
    for (int i = 0; i < 3; i++) world[i] = d[i] / dist * v / (position ? f : 1.0);
    morsim__rotate_inv(robot.R, world, lin);
  } else {
    set_status(s, "Stop");
  }
  morsim__robot_apply_kind(self, ctx, s->control_type, lin, ang);
}

static morsim__call_status get_status(morsim__call *call, morsim__object *self,
                                      const morsim__arg *a) {
  (void)a;
  morsim__jw_string(&call->result, MORSIM__STATE(self, destination_state)->status);
  return MORSIM__CALL_DONE;
}

static const morsim__service destination_services[] = {
    MORSIM__SERVICE_NOARGS("get_status", get_status),
};

const morsim__type morsim__type_destination = {
    .name = "Destination",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(destination_state),
    MORSIM__FIELDS(destination_fields),
    MORSIM__PROPS(destination_props),
    MORSIM__SERVICES(destination_services),
    .frequency = 60.0,
    .init = destination_init,
    .tick = destination_tick,
};
