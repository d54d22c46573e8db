/* RMax: MORSE's Yamaha RMax helicopter (reference §4.4; robots/rmax.py, the
 * builder's RMax: a rigid body with box bounds and NoGravity), the robot
 * most of MORSE's own sensor tests fly. 1 kg (the blend's default mass),
 * a 2.73 x 0.38 x 0.88 m box standing on its origin (MORSE's root is at
 * z = 0: translate(z = 10) puts it at 10).
 *
 * NoGravity as MORSE had it (the body's lift_only): the body
 * keeps its gravity, and on the ticks where an actuator calls apply_speed
 * or force_pose (MotionVW, MotionXYW, Destination, Waypoint, Orientation,
 * Teleport) its weight is cancelled for as long as that command lasts, and
 * in Position control its velocity is zeroed. An RMax that no such
 * actuator drives falls, as in MORSE; tests put it at z = 10 to 40. */
#include "components/component.h"

static const morsim__robot_model rmax_model = {
    .body =
        {
            .mass = 1.0,
            .size = {2.73, 0.38, 0.88},
            .box_offset = {0.0, 0.0, 0.88 / 2},
            .friction = 0.5,
            .lin_damping = 0.04, /* Blender's defaults */
            .ang_damping = 0.1,
            .no_gravity = 1, /* the builder's NoGravity = True */
            .lift_only = 1,   /* ... compensated as MORSE did */
        },
    .rest_z = 0.0,
};

const morsim__type morsim__type_rmax = {
    .name = "RMax",
    .kind = MORSIM_KIND_ROBOT,
    .robot = &rmax_model,
};
