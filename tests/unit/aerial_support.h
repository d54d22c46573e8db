/* Helpers of the aerial and vehicle types' unit tests (test_type_rmax.c,
 * test_type_quadrotor.c, test_type_rotorcraft_*.c, ...): a stream line
 * into an actuator, the robot's velocity. Static inline only. */
#ifndef MORSIM_TESTS_AERIAL_SUPPORT_H
#define MORSIM_TESTS_AERIAL_SUPPORT_H

#include "robot_support.h"

/* One stream line into component `name` (MORSE's publish). */
static inline void as_send(morsim_world *w, const char *name, const char *json) {
  morsim__object *o = morsim__world_find(w, name);
  ck_assert_ptr_nonnull(o);
  morsim__buf err = MORSIM__BUF_INIT;
  ck_assert_msg(morsim__object_merge(o, json, strlen(json), &err) > 0, "line %s not taken", json);
  morsim__buf_free(&err);
}

/* The robot's world velocity. */
static inline void as_velocity(morsim_world *w, double lin[3], double ang[3]) {
  morsim__object *o = morsim__world_find(w, "robot");
  ck_assert_ptr_nonnull(o);
  morsim__object_velocity(o, lin, ang);
}

/* Runs `seconds` of simulated time at 60 Hz. */
static inline void as_run(morsim_world *w, double seconds) {
  ck_assert_int_eq(morsim_world_step(w, (int)(seconds * 60.0 + 0.5)), 0);
}

#endif
