/* FakeRobot: MORSE's virtual robot, a Blender Empty with no collision and
 * no physics whose only purpose is to carry stand-alone sensors (motion
 * capture, fixed cameras...), reference §4.4; robots/fakerobot.py, the
 * builder's FakeRobot (set_no_collision).
 *
 * No body (the model's no_body): nothing collides with it and scene
 * queries do not see it; its pose is its builder pose, which
 * set_object_position moves and reset_objects puts back. Its sensors read
 * it (a Pose reads the builder pose, velocities are zero); actuators that
 * drive or push a body (MotionVW, ForceTorque...) have nothing to act on
 * and do nothing. Its mass and friction properties are accepted and
 * unused (MORSE: "the object must have a physics controller for the mass
 * to be applied").
 */
#include "components/component.h"

static const morsim__robot_model fakerobot_model = {
    .body = {.mass = 1.0, .friction = 0.5},
    .rest_z = 0.0,
    .ground_robot = 0,
    .no_body = 1,
};

const morsim__type morsim__type_fakerobot = {
    .name = "FakeRobot",
    .kind = MORSIM_KIND_ROBOT,
    .robot = &fakerobot_model,
};
