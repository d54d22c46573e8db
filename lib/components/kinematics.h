/*
 * A sensor's own motion, shared by the sensors with MORSE's
 * `ComputationMode` property (reference §4.0): Velocity, Accelerometer,
 * and the IMU, Attitude and Airspeed.
 *
 * MORSE's modes:
 *   "Velocity"   the velocities of the robot's body, read from physics
 *                (morsim__object_velocity), moved to the sensor's point by
 *                the lever arm: v_s = v + w x (p_s - p_robot);
 *   "Position"   finite differences of the sensor's successive world
 *                poses over the robot-time dt (the angular velocity from
 *                the relative rotation's rotation vector, not from Euler
 *                angle differences);
 *   "Automatic"  (MORSE's default) Velocity when the robot has a physics
 *                body, Position otherwise. Any other word is Position, as
 *                MORSE's `else` branch made it.
 * Accelerations are always the differences of successive velocities, so
 * in Velocity mode the offset sensor's centripetal (w x (w x r)) and
 * angular-acceleration (alpha x r) terms are in them without being added
 * separately.
 *
 * Everything here is in the world frame; a sensor rotates what it
 * publishes into its own frame with morsim__rotate_inv(sample.pose.R, ...).
 * The history starts at init (morsim__kin_start), so the first tick
 * already has a velocity (Position) and an acceleration (both modes):
 * MORSE's first samples measured from the world origin or from nothing.
 */
#ifndef MORSIM_COMPONENTS_KINEMATICS_H
#define MORSIM_COMPONENTS_KINEMATICS_H

#include "components/component.h"

/* The size of a ComputationMode property's buffer. */
#define MORSIM__KIN_MODE_SIZE 16

/* The ComputationMode property with MORSE's default and doc string, for a
 * state struct `st` holding `char member[MORSIM__KIN_MODE_SIZE]`. */
#define MORSIM__KIN_MODE_PROP(st, member)                                                     \
  MORSIM__P(st, member, "ComputationMode", MORSIM__F_STRING, .def_str = "Automatic",          \
            .attr = "_type",                                                                  \
            .doc = "Kind of computation, can be one of ['Velocity', 'Position']. Only robot " \
                   "with dynamic and Velocity control can choose Velocity computation. "      \
                   "Default choice is Velocity for robot with physics, and Position for "     \
                   "others")

typedef enum { MORSIM__KIN_VELOCITY = 1, MORSIM__KIN_POSITION = 2 } morsim__kin_mode;

/* The history: keep one in the sensor's state (not a field). */
typedef struct morsim__kin {
  int mode;                /* the resolved mode of the samples kept; 0: none yet */
  int warned;              /* "Velocity" without a body was logged */
  int n;                   /* samples kept (0, 1 or 2 and more) */
  int have_vel;            /* v, w hold the previous sample's velocity */
  double t;                /* robot time of the previous sample */
  morsim__xform pose;      /* the sensor's world pose then */
  double v[3], w[3];       /* its velocities then (world frame) */
} morsim__kin;

/* One sample. `has_vel` and `has_acc` say what is valid; what is not is
 * zero. */
typedef struct morsim__kin_sample {
  morsim__kin_mode mode;
  double dt;               /* seconds since the previous sample (0: none) */
  morsim__xform pose;      /* the sensor's world pose now */
  morsim__xform prev;      /* and at the previous sample (= pose when none) */
  double v[3], w[3];       /* linear velocity of the sensor's point, angular velocity */
  double a[3], alpha[3];   /* their derivatives (no gravity) */
  int has_vel, has_acc;
} morsim__kin_sample;

/* The mode `computation_mode` means for sensor `self` (see above). A
 * "Velocity" asked for without a body gives Position (MORSE logged an
 * error and left the component half initialised; morsim__kin_start and
 * morsim__kin_update log MORSE's error once, through the ctx). */
morsim__kin_mode morsim__kin_resolve(const morsim__object *self, const char *computation_mode);

/* From the sensor's init: the first sample (pose and velocities at start,
 * nothing published). Also what restarts the history. The property keeps
 * the word it was given: MORSE's init overwrote an "Automatic" `_type`
 * with the mode it chose, so its get_properties answered "Velocity" or
 * "Position" there (doc/compatibility.md). */
void morsim__kin_start(morsim__kin *k, const morsim__object *self, const morsim__ctx *ctx,
                       const char *computation_mode);

/* From the sensor's tick: a sample at ctx->now into `out`. Returns 0, or
 * 1 when less than 1e-6 s of robot time passed since the previous sample
 * (MORSE skipped such ticks): `out` then holds the previous sample's
 * pose and no derivatives, and the history is unchanged. A mode changed
 * since the last sample (set_property) restarts the history. */
int morsim__kin_update(morsim__kin *k, const morsim__object *self, const morsim__ctx *ctx,
                       const char *computation_mode, morsim__kin_sample *out);

#endif
