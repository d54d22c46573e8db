/* SegwayRMP400: Segway's four-wheeled RMP 400, MORSE's
 * PhysicsDifferentialRobot whose wheels turn in pairs (reference §4.4;
 * robots/segwayrmp400.py, builder robots/morserobots.py).
 *
 * MORSE's model, data/robots/segwayrmp400.blend, is not readable in the
 * mirror (a bad object in every revision), so the body is a documented
 * approximation (doc/compatibility.md):
 *   - rest height 0.20: MORSE's own tests (testing/robots/segway/
 *     reverse_vw.py, spiral.py) start it with translate(z=0.1) and read a
 *     Pose at z = 0.20 +- 0.03 at rest, and segway_vw.py's Pose 0.1 below
 *     the origin reads 0.10;
 *   - wheel radius 0.20 (the axle at the origin, as on the Pioneer3DX),
 *     track 0.69 m and a 1.12 x 0.76 m footprint: about the real RMP 400;
 *     the builder's FixTurningSpeed 1.16 replaces the track in the wheel
 *     speeds anyway;
 *   - 0.53 m tall (from the ground), 100 kg: of the order of the real base;
 *     Blender's default damping 0.04/0.1 and material friction 0.5.
 * The one collision box spans the footprint from the wheels' bottom (0.20
 * below the origin) to the top.
 *
 * A WheeledRobot: no GroundRobot property. Driven by MotionVWDiff.
 */
#include "components/component.h"
#include "components/wheeled.h"

static const morsim__wheels segway_wheels = {.radius = 0.20, .track = 0.69, .driven = 4};

static const morsim__robot_model segway_model = {
    .body =
        {
            .mass = 100.0,
            .size = {1.12, 0.76, 0.53},
            .box_offset = {0.0, 0.0, -0.20 + 0.53 / 2},
            .friction = 0.5,
            .lin_damping = 0.04,
            .ang_damping = 0.1,
        },
    .rest_z = 0.20,
    .ground_robot = 0,
    .wheels = &segway_wheels,
};

static const morsim__field segway_props[] = {
    MORSIM__WHEELED_PROPS(0, 1.16, 0.1, 0.8, "wheel1", "wheel2", "wheel3", "wheel4", ""),
};

const morsim__type morsim__type_segwayrmp400 = {
    .name = "SegwayRMP400",
    .kind = MORSIM_KIND_ROBOT,
    .state_size = sizeof(morsim__wheeled_state),
    MORSIM__PROPS(segway_props),
    .robot = &segway_model,
};
