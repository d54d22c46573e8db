/* ATRV: MORSE's 20 kg four-wheeled outdoor robot (reference §4.4). Its
 * wheels are visual only in MORSE, so the body is one rigid box whose
 * bottom sits 0.10 m below the origin: at rest a Pose reads z = 0.10. */
#include <stddef.h>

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

/* MORSE's Robot properties (core/robot.py), as get_properties shows them:
 * the doc strings are MORSE's, continuation spaces included. The builder's
 * GroundRobot class sets GroundRobot for the ATRV. GroundRobot decides
 * apply_speed, as in MORSE; NoGravity is reported only (an ATRV's body
 * has gravity; the robot model decides). */
typedef struct atrv_state {
  int no_gravity, ground_robot;
} atrv_state;

static const morsim__field atrv_props[] = {
    {.name = "NoGravity", .type = MORSIM__F_BOOL, .offset = offsetof(atrv_state, no_gravity),
     .def = 0,
     .doc = "Indicate if we want to consider the gravity for this                 robot If true, the "
            "behaviour is less realistic as the                 simulator will automatically "
            "compensate it. This setting                 is useful for non-realistic model flying "
            "or submarine                 robot ",
     .attr = "_no_gravity"},
    {.name = "GroundRobot", .type = MORSIM__F_BOOL, .offset = offsetof(atrv_state, ground_robot),
     .def = 1,
     .doc = "Indicate if the robot is a ground robot, i.e.                   basically if it has no "
            "way to control its position on the                   Z axis, nor this X and Y "
            "rotation axis",
     .attr = "_is_ground_robot"},
};

const morsim__type morsim__type_atrv = {
    .name = "ATRV",
    .kind = MORSIM_KIND_ROBOT,
    .state_size = sizeof(atrv_state),
    MORSIM__PROPS(atrv_props),
    .robot = &atrv_model,
};
