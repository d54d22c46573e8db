/* PatrolBot: MobileRobots' Research PatrolBot, MORSE's
 * PhysicsDifferentialRobot with two driven wheels and casters (reference
 * §4.4; robots/patrolbot.py, builder robots/morserobots.py,
 * data/robots/patrolbot.blend).
 *
 * From the .blend: root `PatrolBot` at z 0.17, 1 kg (the file's value),
 * box bounds, damping 0.04/0.1, mesh 0.58 x 0.48 x 0.35 (x from -0.293 to
 * 0.287, y from -0.241 to 0.239, z from -0.141 to 0.207 about the origin);
 * wheels Wheel_L/Wheel_R at (0.000, +0.203, 0.090) and (0.001, -0.205,
 * 0.090) with radius 0.0909 ((0.1818 + 0.1818) / 4), so the track is
 * 0.408 m; the builder sets no FixTurningSpeed (0.0: the real track). The
 * one collision box spans the chassis' footprint from 0.17 below the
 * origin (where the wheels touch the ground) to the chassis top: it rests
 * where MORSE's starts, at z = 0.17.
 *
 * A WheeledRobot: no GroundRobot property. Driven by MotionVWDiff
 * (components/wheeled.h), as MORSE's PhysicsDifferentialRobot is.
 */
#include "components/component.h"
#include "components/wheeled.h"

static const morsim__wheels patrolbot_wheels = {.radius = 0.0909, .track = 0.4080, .driven = 2};

static const morsim__robot_model patrolbot_model = {
    .body =
        {
            .mass = 1.0,
            .size = {0.5800, 0.4803, 0.17 + 0.2069},
            .box_offset = {(-0.2930 + 0.2870) / 2, (-0.2412 + 0.2391) / 2, (-0.17 + 0.2069) / 2},
            .friction = 0.5,
            .lin_damping = 0.04,
            .ang_damping = 0.1,
        },
    .rest_z = 0.17,
    .ground_robot = 0,
    .wheels = &patrolbot_wheels,
};

static const morsim__field patrolbot_props[] = {
    MORSIM__WHEELED_PROPS(0, 0.0, 0.1, 0.8, "Wheel_L", "Wheel_R", "None", "None", "CasterWheel"),
};

const morsim__type morsim__type_patrolbot = {
    .name = "PatrolBot",
    .kind = MORSIM_KIND_ROBOT,
    .state_size = sizeof(morsim__wheeled_state),
    MORSIM__PROPS(patrolbot_props),
    .robot = &patrolbot_model,
};
