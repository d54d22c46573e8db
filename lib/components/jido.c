/* Jido: LAAS's Jido, built on a Neobotix base (reference §4.4;
 * robots/jido.py, builder robots/morserobots.py, data/robots/jido.blend).
 *
 * From the .blend: root `Jido` (an Empty) at z 0, 1 kg (the file's
 * value), damping 0.04/0.1; the builder makes it dynamic with a
 * convex-hull compound whose child `JidoBase` is the collision shape,
 * 0.707 x 0.66 x 1.618 (x from -0.363 to 0.344, z from 0.050 to 1.668
 * about the origin). The wheels' mesh reaches the ground (z 0.001): the
 * body is JidoBase's box extended down to the origin, so Jido rests where
 * MORSE's starts, at z = 0. GroundRobot. MORSE's robot sets a
 * move_status of "Stop", which no service reads.
 */
#include "components/component.h"

static const morsim__robot_model jido_model = {
    .body =
        {
            .mass = 1.0,
            .size = {0.7072, 0.66, 1.6683},
            .box_offset = {(-0.3628 + 0.3444) / 2, 0.0, 1.6683 / 2},
            .friction = 0.5,
            .lin_damping = 0.04,
            .ang_damping = 0.1,
        },
    .rest_z = 0.0,
    .ground_robot = 1,
};

const morsim__type morsim__type_jido = {
    .name = "Jido",
    .kind = MORSIM_KIND_ROBOT,
    .robot = &jido_model,
};
