/* ATRV: MORSE's 20 kg four-wheeled outdoor robot (reference §4.4). Its
 * wheels are visual only in MORSE, so the body is one rigid box whose
 * bottom sits 0.10 m below the origin: at rest a Pose reads z = 0.10.
 * Its properties are every robot's (components/robot.c): the builder's
 * GroundRobot class makes it a GroundRobot, hence the model's flag. */
#include "components/component.h"

static const morsim__robot_model atrv_model = {
    .body =
        {
            .mass = 20.0,
            .size = {1.14, 0.67, 0.73},
            .box_offset = {0.0, 0.0, -0.10 + 0.73 / 2},
            .friction = 0.5,
            .lin_damping = 0.025,
            .ang_damping = 0.18,
        },
    .rest_z = 0.10,
    .ground_robot = 1,
};

const morsim__type morsim__type_atrv = {
    .name = "ATRV",
    .kind = MORSIM_KIND_ROBOT,
    .robot = &atrv_model,
};
