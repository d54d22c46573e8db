/* Morsy: the MORSE project's mascot, for teaching and examples (reference
 * §4.4; robots/morsy.py, builder robots/morserobots.py,
 * data/robots/morsy.blend).
 *
 * From the .blend: root `morsy` at z 0, 15 kg, damping 0.493/0.658; the
 * builder makes it a rigid body with a convex-hull compound, the mesh
 * NO_COLLISION and the child `morsy_bb`, a box 0.787 x 1.115 x 1.682
 * centred 0.855 above the origin, the collision shape (the root's sphere
 * radius, set to 0.08, is inside that box's footprint). The box's bottom
 * sits 0.014 above the origin in the file; morsim's reaches down to the
 * origin, so that Morsy rests where MORSE's starts, at z = 0, as a robot
 * standing on the ground. GroundRobot.
 */
#include "components/component.h"

static const morsim__robot_model morsy_model = {
    .body =
        {
            .mass = 15.0,
            .size = {0.7867, 1.1154, 0.8553 + 1.6819 / 2},
            .box_offset = {0.0, 0.0, (0.8553 + 1.6819 / 2) / 2},
            .friction = 0.5,
            .lin_damping = 0.493,
            .ang_damping = 0.658,
        },
    .rest_z = 0.0,
    .ground_robot = 1,
};

const morsim__type morsim__type_morsy = {
    .name = "Morsy",
    .kind = MORSIM_KIND_ROBOT,
    .robot = &morsy_model,
};
