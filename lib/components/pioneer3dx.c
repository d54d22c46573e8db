/* Pioneer3DX: MobileRobots' Pioneer 3-DX, MORSE's PhysicsDifferentialRobot
 * with two driven wheels and a caster (reference §4.4; robots/pioneer3dx.py,
 * builder robots/morserobots.py, data/robots/pioneer3dx.blend).
 *
 * From the .blend: root `Pioneer` at z 0.10, 9 kg, box bounds, damping
 * 0.04/0.1, mesh 0.456 x 0.367 x 0.181 (z from -0.032 to 0.149 about the
 * origin); wheels Wheel_L/Wheel_R at (0.045, +-0.171, 0.100) with radius
 * 0.0977 ((0.1955 + 0.1955) / 4, MORSE's formula), so the real track is
 * 0.341 m; the builder's FixTurningSpeed 0.52 replaces it in the wheel
 * speeds. The wheels (1 kg each in the file) and the caster are not bodies
 * of their own: the one collision box spans the chassis' footprint from
 * 0.10 below the origin (where the wheels touch the ground, within the
 * 3 mm that Bullet's contact margins took up in MORSE) to the chassis top,
 * so the robot rests where MORSE's starts, at z = 0.10.
 *
 * A WheeledRobot: no GroundRobot property (MORSE's builder class skips
 * GroundRobot's __init__). Driven by MotionVWDiff (components/wheeled.h).
 */
#include "components/component.h"
#include "components/wheeled.h"

static const morsim__wheels pioneer_wheels = {.radius = 0.09775, .track = 0.3412, .driven = 2};

static const morsim__robot_model pioneer_model = {
    .body =
        {
            .mass = 9.0,
            .size = {0.4556, 0.3673, 0.10 + 0.149},
            .box_offset = {0.0, 0.0, (-0.10 + 0.149) / 2},
            .friction = 0.5,
            .lin_damping = 0.04,
            .ang_damping = 0.1,
        },
    .rest_z = 0.10,
    .ground_robot = 0,
    .wheels = &pioneer_wheels,
};

static const morsim__field pioneer_props[] = {
    MORSIM__WHEELED_PROPS(0, 0.52, 0.1, 0.8, "Wheel_L", "Wheel_R", "None", "None", "CasterWheel"),
};

const morsim__type morsim__type_pioneer3dx = {
    .name = "Pioneer3DX",
    .kind = MORSIM_KIND_ROBOT,
    .state_size = sizeof(morsim__wheeled_state),
    MORSIM__PROPS(pioneer_props),
    .robot = &pioneer_model,
};
