/* What every robot has, whatever its type: MORSE's Robot properties
 * (core/robot.py) and the body settings the builder's set_mass() and
 * set_friction() give, in one property table ahead of the type's own
 * (morsim__type_prop). Their defaults come from the type's robot model;
 * the world builds the body from their values. */
#include "components/component.h"

/* After set_property (MORSE's setattr): the body follows at once, as
 * MORSE's next apply_speed did. */
static void flags_changed(morsim__object *o, const morsim__field *f) {
  (void)f;
  const morsim__robot_state *rs = morsim__object_robot_state(o);
  if (rs && o->body) morsim__body_set_flags(o->body, rs->no_gravity, rs->ground_robot);
}

/* The doc strings are MORSE's, byte for byte (get_properties shows them),
 * the runs of spaces its backslash-continued Python strings left included.
 * The body's ranges are MORSIM__ROBOT_* (component.h says why). */
const morsim__field morsim__robot_props[] = {
    MORSIM__P(morsim__robot_state, no_gravity, "NoGravity", MORSIM__F_BOOL,
              .attr = "_no_gravity", .changed = flags_changed,
              .doc = "Indicate if we want to consider the gravity for this                 robot "
                     "If true, the behaviour is less realistic as the                 simulator "
                     "will automatically compensate it. This setting                 is useful "
                     "for non-realistic model flying or submarine                 robot "),
    MORSIM__P(morsim__robot_state, ground_robot, "GroundRobot", MORSIM__F_BOOL,
              .attr = "_is_ground_robot", .changed = flags_changed,
              .doc = "Indicate if the robot is a ground robot, i.e.                   basically "
                     "if it has no way to control its position on the                   Z axis, "
                     "nor this X and Y rotation axis"),
    MORSIM__P(morsim__robot_state, mass, "mass", MORSIM__F_DOUBLE, .unit = "kg",
              .min = MORSIM__ROBOT_MASS_MIN, .max = MORSIM__ROBOT_MASS_MAX,
              .builder_only = 1, .attr = "mass",
              .doc = "mass of the robot's body, in kg (the builder's set_mass())"),
    MORSIM__P(morsim__robot_state, friction, "friction", MORSIM__F_DOUBLE,
              .min = MORSIM__ROBOT_FRICTION_MIN, .max = MORSIM__ROBOT_FRICTION_MAX,
              .builder_only = 1, .attr = "friction",
              .doc = "friction of the robot's body against the ground (the builder's "
                     "set_friction())"),
};

const int morsim__robot_nprops = (int)MORSIM__COUNT(morsim__robot_props);
