/* B21: RWI's cylindrical B21 platform for human-robot interaction
 * (reference §4.4; robots/b21.py, builder robots/morserobots.py,
 * data/robots/b21.blend).
 *
 * From the .blend: root `b21` at z 0, 6 kg, damping 0.04/0.1; the builder
 * makes it a rigid body with a convex-hull compound whose collision child
 * `b21_collision` is a cylinder 0.534 m across and 0.94 m tall centred
 * 0.47 above the origin (the visual top reaches about 1.41 m but does not
 * collide). So the body is that cylinder, its bottom at the origin: it
 * rests at z = 0. GroundRobot (the builder's GroundRobot class).
 */
#include "components/component.h"

static const morsim__robot_model b21_model = {
    .body =
        {
            .mass = 6.0,
            .shape = MORSIM__SHAPE_CYLINDER,
            .size = {0.5338 / 2, 0.94, 0.0},
            .box_offset = {0.0, 0.0, 0.47},
            .friction = 0.5,
            .lin_damping = 0.04,
            .ang_damping = 0.1,
        },
    .rest_z = 0.0,
    .ground_robot = 1,
};

const morsim__type morsim__type_b21 = {
    .name = "B21",
    .kind = MORSIM_KIND_ROBOT,
    .robot = &b21_model,
};
