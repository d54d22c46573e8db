/* Quadrotor: MORSE's dynamic quadrotor (reference §4.4; the builder's
 * Quadrotor, blend quadrotor_dynamic, class quadrotor_dynamic.Quadrotor):
 * a 2 kg rigid body, a 0.70 x 0.70 x 0.20 m box standing on its origin, with its
 * gravity: what ForceTorque, QuadrotorDynamicControl and the Rotorcraft*
 * controllers fly. Its inertia is the box's (morsim__body_inertia:
 * 0.088, 0.088, 0.163 kg m^2), which the controllers' torques scale by. */
#include "components/component.h"

static const morsim__robot_model quadrotor_model = {
    .body =
        {
            .mass = 2.0,
            .size = {0.70, 0.70, 0.20},
            .box_offset = {0.0, 0.0, 0.20 / 2},
            .friction = 0.5,
            .lin_damping = 0.04, /* Blender's defaults */
            .ang_damping = 0.1,
        },
    .rest_z = 0.0,
};

const morsim__type morsim__type_quadrotor = {
    .name = "Quadrotor",
    .kind = MORSIM_KIND_ROBOT,
    .morse_class = "Quadrotor",
    .robot = &quadrotor_model,
};
