/* QUAD2012: MORSE's kinematic quadrotor (reference §4.4; the builder's
 * QUAD2012, blend quadrotor, class quadrotor.Quadrotor, built with
 * set_no_collision), meant for StabilizedQuadrotor, which writes its
 * position and orientation directly every tick.
 *
 * No body, as a FakeRobot (the model's no_body): nothing collides with it,
 * scene queries do not see it, it does not fall; its pose is what
 * StabilizedQuadrotor (or Teleport) forces, which its sensors read.
 * Actuators that drive or push a body (MotionVW, ForceTorque...) do
 * nothing to it, as they could not move MORSE's either. */
#include "components/component.h"

static const morsim__robot_model quad2012_model = {
    .body = {.mass = 1.0, .size = {0.6, 0.6, 0.2}, .friction = 0.5},
    .rest_z = 0.0,
    .no_body = 1,
};

const morsim__type morsim__type_quad2012 = {
    .name = "QUAD2012",
    .kind = MORSIM_KIND_ROBOT,
    .morse_class = "Quadrotor",
    .robot = &quad2012_model,
};
