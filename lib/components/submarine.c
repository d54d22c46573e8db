/* Submarine: MORSE's submarine (reference §4.4; robots/submarine.py, the
 * builder's Submarine: a rigid body with convex-hull bounds and
 * NoGravity). 1 kg, a 6.05 x 1.20 x 1.31 m box standing on its origin (MORSE's
 * docstring says "no mass / NoCollision", which is outdated).
 *
 * NoGravity as MORSE had it, as the RMax's (rmax.c): its weight is
 * cancelled on the ticks an actuator calls apply_speed or force_pose
 * (Destination, MotionVW, Waypoint, Teleport...), so a driven submarine
 * stays at its depth and an undriven one sinks. There is no water: no
 * buoyancy and no drag beyond the body's damping. */
#include "components/component.h"

static const morsim__robot_model submarine_model = {
    .body =
        {
            .mass = 1.0,
            .size = {6.05, 1.20, 1.31},
            .box_offset = {0.0, 0.0, 1.31 / 2},
            .friction = 0.5,
            .lin_damping = 0.04, /* Blender's defaults */
            .ang_damping = 0.1,
            .no_gravity = 1, /* the builder's NoGravity = True */
            .lift_only = 1,   /* ... compensated as MORSE did */
        },
    .rest_z = 0.0,
};

const morsim__type morsim__type_submarine = {
    .name = "Submarine",
    .kind = MORSIM_KIND_ROBOT,
    .robot = &submarine_model,
};
