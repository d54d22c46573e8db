/* Hummer: MORSE's car (reference §4.4; robots/hummer.py, the builder's
 * Hummer, a GroundRobot): a 10 kg rigid body with damping 0.4 / 0.0 that
 * MORSE put on Bullet's vehicle wrapper, four wheels of radius 0.5 on
 * 0.3 m suspensions attached at (+-1.3, 1.6, -0.5) (front, steered) and
 * (+-1.3, -2.3, -0.5) (rear), driven by SteerForce.
 *
 * Here the car is one body and SteerForce (steer_force.c) is its vehicle
 * model: the engine and brake forces of the four wheels change its speed
 * along its heading, the front wheels' steering angle turns it as a
 * bicycle of wheelbase 3.9 m does, and its tyres do not slip sideways. The
 * body is a 5.50 x 2.66 x 1.90 m box (MORSE's local bounding box) standing
 * on its origin, which MORSE's root had at z = 0. Its frame is morsim's: x forward, y
 * left. MORSE's Hummer pointed along its local y, its blend rotated by
 * -pi/2 so that it still drove along world x; here it starts at yaw 0,
 * driving along world x (doc/compatibility.md).
 *
 * MORSE's Hummer property `friction` (200, the tyres' grip in Bullet) has
 * no equivalent in this model and is not declared: the body's friction is
 * every robot's builder property (set_friction). */
#include "components/component.h"

static const morsim__robot_model hummer_model = {
    .body =
        {
            .mass = 10.0,
            .size = {5.50, 2.66, 1.90},
            .box_offset = {0.0, 0.0, 1.90 / 2},
            .friction = 0.5,
            .lin_damping = 0.4,
            .ang_damping = 0.0,
        },
    .rest_z = 0.0,
    .ground_robot = 1,
};

const morsim__type morsim__type_hummer = {
    .name = "Hummer",
    .kind = MORSIM_KIND_ROBOT,
    .robot = &hummer_model,
};
