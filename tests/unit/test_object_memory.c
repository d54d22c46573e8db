/* Unit tests for what issue 13's memory and tick work changed underneath
 * the component SDK, none of which a client can see: an object, its state
 * and its name are one block (world.h, morsim__object_holds); a body-less
 * robot keeps its start pose in its robot state; the kept scene texts go
 * once the world has started; morsim__xform_to_euler's level-rotation
 * shortcut gives the general formula's numbers bit for bit, signed zeros
 * included, and so does morsim__xform_compose_identity the product's. */
#include <check.h>
#include <malloc.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "components/component.h"
#include "morsim/morsim.h"
#include "world/record.h"
#include "world/world.h"

/* Blender's Matrix.to_euler('XYZ'), as geom.cc computes it off the
 * shortcut. */
static void reference_euler(const morsim__xform *t, double *roll, double *pitch, double *yaw) {
  const double *R = t->R;
  double cy = hypot(R[0], R[3]);
  if (cy > 16 * 1e-12) {
    *roll = atan2(R[7], R[8]);
    *pitch = atan2(-R[6], cy);
    *yaw = atan2(R[3], R[0]);
  } else {
    *roll = atan2(-R[5], R[4]);
    *pitch = atan2(-R[6], cy);
    *yaw = 0.0;
  }
}

static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

static void check_euler(const morsim__xform *t) {
  double r0, p0, y0, r1, p1, y1;
  reference_euler(t, &r0, &p0, &y0);
  morsim__xform_to_euler(t, &r1, &p1, &y1);
  ck_assert_msg(same_bits(r0, r1) && same_bits(p0, p1) && same_bits(y0, y1),
                "to_euler (%a %a %a) differs from the reference (%a %a %a)", r1, p1, y1, r0, p0, y0);
}

START_TEST(test_euler_level_rotations_bit_for_bit) {
  double p[3] = {1, 2, 3};
  for (int k = -720; k <= 720; k++) {
    morsim__xform t;
    morsim__xform_from_euler(&t, p, 0, 0, k * (M_PI / 360.0));
    check_euler(&t);
    /* the signed zeros a kinematic body's matrix may hold */
    t.R[6] = -0.0;
    t.R[7] = -0.0;
    check_euler(&t);
    t.R[6] = 0.0;
    t.R[7] = -0.0;
    check_euler(&t);
  }
  /* tiny first column: the general formula's gimbal branch */
  morsim__xform g = {{0, 0, 0}, {1e-13, 0, 0, 1e-13, 1, 0, 0, 0, 1}};
  check_euler(&g);
  /* not level: the general way */
  for (int k = 0; k < 50; k++) {
    morsim__xform t;
    morsim__xform_from_euler(&t, p, 0.01 * k, -0.02 * k, 0.3 * k);
    check_euler(&t);
  }
}
END_TEST

START_TEST(test_object_state_and_name_in_one_block) {
  morsim_world *w = NULL;
  ck_assert_int_eq(morsim_world_new(&w), 0);
  morsim_world_set_log_level(w, MORSIM_LOG_ERROR);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "r"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "r.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "r.motion"), 0);
  const char *names[] = {"r", "r.pose", "r.motion"};
  for (int i = 0; i < 3; i++) {
    morsim__object *o = morsim__world_find(w, names[i]);
    ck_assert_ptr_nonnull(o);
    ck_assert_str_eq(o->name, names[i]);
    ck_assert(morsim__object_holds(o, o->name));
    ck_assert(morsim__object_holds(o, o->state));
    ck_assert_ptr_eq(o->state, (char *)o + MORSIM__OBJECT_STATE_AT);
    ck_assert_uint_eq((uintptr_t)o->state % 16, 0);
  }
  /* a pointer elsewhere is not the object's */
  morsim__object *r = morsim__world_find(w, "r");
  char other[4];
  ck_assert(!morsim__object_holds(r, other));
  ck_assert(!morsim__object_holds(r, NULL));
  morsim_world_free(w); /* frees each block once (ASan, valgrind) */
}
END_TEST

START_TEST(test_bodyless_robot_start_in_its_state) {
  morsim_world *w = NULL;
  ck_assert_int_eq(morsim_world_new(&w), 0);
  morsim_world_set_log_level(w, MORSIM_LOG_ERROR);
  morsim_world_set_service_port(w, 0);
  ck_assert_int_eq(morsim_robot_add(w, "FakeRobot", "fake"), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "atrv"), 0);
  morsim_pose pose = {.x = 3, .y = -2, .z = 1, .yaw = 0.5};
  ck_assert_int_eq(morsim_object_set_pose(w, "fake", &pose), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  morsim__object *fake = morsim__world_find(w, "fake"), *atrv = morsim__world_find(w, "atrv");
  const morsim__robot_state *fs = morsim__object_robot_state(fake);
  ck_assert_ptr_nonnull(fs->start);
  ck_assert(memcmp(fs->start, fake->local, sizeof *fake->local) == 0);
  ck_assert_double_eq(fs->start->p[0], 3);
  ck_assert_ptr_null(morsim__object_robot_state(atrv)->start); /* a body keeps its own */
  ck_assert_ptr_null(atrv->local); /* the pool's slot, freed by the build */
  ck_assert_ptr_null(w->local_pool);
  /* reset_objects puts the builder pose back */
  fake->local->p[0] = 7;
  char ans[256];
  const char *req = "1 simulation reset_objects";
  ck_assert_int_ge(morsim_world_request(w, req, strlen(req), ans, sizeof ans), 0);
  ck_assert_double_eq(fake->local->p[0], 3);
  morsim_world_free(w);
}
END_TEST

/* Issue 13's "under 1 KiB per kinematic robot with two components": the
 * three blocks of an ATRV with a Pose and a MotionVW, named as bench/scale
 * names its 100,000 robots, are 224 + 224 + 208 B of malloc (656; they
 * were 352 + 240 + 224 with 160-byte objects, a 96-byte `local` and a
 * 32-byte entity in every robot's state). Upper bounds, so that growing
 * any of them fails here (ASan's usable size is the size asked for). */
START_TEST(test_kinematic_robot_blocks) {
  ck_assert_uint_le(sizeof(morsim__object), 144);
  ck_assert_uint_le(sizeof(morsim__robot_state), 64);
  ck_assert_uint_le(sizeof(morsim__entity), 16);
  morsim_world *w = NULL;
  ck_assert_int_eq(morsim_world_new(&w), 0);
  morsim_world_set_log_level(w, MORSIM_LOG_ERROR);
  morsim_world_set_service_port(w, 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "r12345"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "r12345.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "r12345.motion"), 0);
  morsim_pose pose = {.x = 3, .y = -2, .z = 0.1, .yaw = 0.5};
  ck_assert_int_eq(morsim_object_set_pose(w, "r12345", &pose), 0);
  morsim__object *r = morsim__world_find(w, "r12345"), *p = morsim__world_find(w, "r12345.pose"),
                 *m = morsim__world_find(w, "r12345.motion");
  ck_assert_ptr_nonnull(r->local); /* in the pool until the build */
  ck_assert_ptr_nonnull(w->local_pool);
  ck_assert_uint_le(malloc_usable_size(r), 224 - 8);
  ck_assert_uint_le(malloc_usable_size(p), 224 - 8);
  ck_assert_uint_le(malloc_usable_size(m), 208 - 8);
  /* none of the rarely used parts */
  ck_assert_ptr_null(r->cold);
  ck_assert_ptr_null(p->cold);
  ck_assert_ptr_null(m->cold);
  ck_assert_int_eq(morsim_world_set_kinematic(w, 1), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_ptr_null(r->local);
  ck_assert_ptr_null(w->local_pool);
  /* the body took the builder pose */
  morsim_pose got;
  ck_assert_int_eq(morsim_object_get_pose(w, "r12345", &got), 0);
  ck_assert_double_eq(got.x, 3);
  ck_assert_double_eq(got.y, -2);
  ck_assert_double_eq_tol(got.yaw, 0.5, 1e-12);
  /* what a scene query reports: the robot, its name, its free properties */
  const morsim__entity *e = morsim__object_entity(r);
  ck_assert_ptr_eq(morsim__entity_object(e), r);
  ck_assert_str_eq(morsim__entity_name(e), "r12345");
  ck_assert_ptr_null(morsim__entity_properties(e));
  morsim_world_free(w);
}
END_TEST

START_TEST(test_scene_texts_forgotten_after_start) {
  morsim_world *w = NULL;
  ck_assert_int_eq(morsim_world_new(&w), 0);
  morsim_world_set_log_level(w, MORSIM_LOG_ERROR);
  morsim_world_set_service_port(w, 0);
  const char *scene = "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", \"components\": "
                      "[{\"name\": \"r.pose\", \"type\": \"Pose\"}]}]}";
  ck_assert_int_eq(morsim_world_load_scene(w, scene, strlen(scene)), 0);
  ck_assert_ptr_nonnull(w->record);
  ck_assert_int_eq(w->record->nscenes, 1); /* kept: a recording may still be asked for */
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(w->record->nscenes, 0);
  ck_assert_ptr_null(w->record->scenes);
  ck_assert_ptr_nonnull(morsim__world_find(w, "r.pose"));
  morsim_world_free(w);
}
END_TEST

/* morsim__xform_compose_identity against morsim__xform_compose with the
 * identity, bit for bit: random rotations and positions, and elements
 * drawn from the values whose sums with zeros are tricky (signed zeros,
 * ones, tiny and huge numbers). */
START_TEST(test_compose_identity_bit_for_bit) {
  static const double special[] = {0.0, -0.0, 1.0, -1.0, 0x1p-1074, -0x1p-1074, 1e300, -1e300, 0.5, -0.25};
  const int nspecial = (int)(sizeof special / sizeof special[0]);
  morsim__xform id;
  morsim__xform_identity(&id);
  uint64_t x = 12345;
  for (int n = 0; n < 200000; n++) {
    morsim__xform a, want, got;
    if (n % 2) {
      double p[3] = {0, 0, 0};
      morsim__xform_from_euler(&a, p, (n % 7) * 0.3, (n % 5) * -0.2, n * 0.001);
    }
    for (int i = 0; i < 12; i++) {
      x = x * 6364136223846793005ull + 1442695040888963407ull;
      double *v = i < 3 ? &a.p[i] : &a.R[i - 3];
      if (n % 2 == 0 || (x >> 60) < 6) *v = special[(x >> 33) % (uint64_t)nspecial];
    }
    morsim__xform_compose(&a, &id, &want);
    ck_assert_int_eq(morsim__xform_compose_identity(&a, &got), 1);
    ck_assert_msg(memcmp(&want, &got, sizeof want) == 0, "case %d differs", n);
  }
  morsim__xform a = id;
  a.R[4] = NAN;
  morsim__xform out;
  ck_assert_int_eq(morsim__xform_compose_identity(&a, &out), 0);
}
END_TEST

static Suite *object_memory_suite(void) {
  Suite *s = suite_create("object_memory");
  TCase *tc = tcase_create("core");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_euler_level_rotations_bit_for_bit);
  tcase_add_test(tc, test_compose_identity_bit_for_bit);
  tcase_add_test(tc, test_object_state_and_name_in_one_block);
  tcase_add_test(tc, test_bodyless_robot_start_in_its_state);
  tcase_add_test(tc, test_scene_texts_forgotten_after_start);
  tcase_add_test(tc, test_kinematic_robot_blocks);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(object_memory_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
