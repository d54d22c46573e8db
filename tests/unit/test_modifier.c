/* Modifiers (components/modifier.h): the registry, parameters with their
 * defaults and ranges, clear errors for unknown names, the chain order,
 * sensors' and actuators' hooks, MORSE's Noise on a Pose and its 'feet'
 * (issue 10). */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "components/modifier.h"
#include "unit_support.h"
#include "world/world.h"

/* A world with robot r and a Pose r.pose, not built. */
static morsim_world *pose_world(uint64_t seed) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_seed(w, seed), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "r"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "r.pose"), 0);
  return w;
}

static double field(const morsim__object *o, const char *name) {
  for (int i = 0; i < o->type->nfields; i++)
    if (strcmp(o->type->fields[i].name, name) == 0)
      return *(const double *)((const char *)o->state + o->type->fields[i].offset);
  ck_abort_msg("no field %s", name);
  return 0;
}

static const char *const pose_keys[6] = {"x", "y", "z", "roll", "pitch", "yaw"};

/* One tick of two worlds that differ only in their modifiers: the noise of
 * each pose field is the difference. */
static void tick_both(morsim_world *noisy, morsim_world *clean, double diff[6]) {
  morsim__world_tick(noisy);
  morsim__world_tick(clean);
  const morsim__object *a = morsim__world_find(noisy, "r.pose"), *b = morsim__world_find(clean, "r.pose");
  for (int k = 0; k < 6; k++) diff[k] = field(a, pose_keys[k]) - field(b, pose_keys[k]);
}

#define ADD_OK(w, params) ck_assert_int_eq(morsim_component_add_modifier(w, "r.pose", "Noise", params), 0)

#define ADD_FAILS(w, comp, mod, params, code, needle)                                         \
  do {                                                                                        \
    ck_assert_int_eq(morsim_component_add_modifier(w, comp, mod, params), code);              \
    ck_assert_msg(strstr(morsim_world_errmsg(w), needle), "message '%s' lacks '%s'",          \
                  morsim_world_errmsg(w), needle);                                            \
  } while (0)

START_TEST(test_registry_has_noise_for_pose_only) {
  ck_assert_int_ge(morsim__modifier_count(), 1);
  ck_assert_ptr_null(morsim__modifier_at(morsim__modifier_count()));
  ck_assert_ptr_null(morsim__modifier_at(-1));
  morsim__buf err = MORSIM__BUF_INIT;
  const morsim__modifier *m = morsim__modifier_find("Noise", morsim__type_find("Pose"), &err);
  ck_assert_ptr_nonnull(m);
  ck_assert_str_eq(m->name, "Noise");
  ck_assert(morsim__modifier_applies(m, morsim__type_find("Pose")));
  ck_assert(!morsim__modifier_applies(m, morsim__type_find("MotionVW")));
  ck_assert_ptr_null(morsim__modifier_find("Noise", morsim__type_find("Waypoint"), &err));
  ck_assert_msg(strstr(err.data, "does not apply to Waypoint") && strstr(err.data, "Pose"), "%s",
                err.data);
  /* one name, a table per type: 'feet' is MeterToFeet on a Pose, FeetToMeter on a Waypoint */
  const morsim__modifier *out = morsim__modifier_find("feet", morsim__type_find("Pose"), &err),
                         *in = morsim__modifier_find("feet", morsim__type_find("Waypoint"), &err);
  ck_assert(out && in && out != in);
  ck_assert_str_eq(out->morse_class, "morse.modifiers.feet.MeterToFeet");
  ck_assert_str_eq(in->morse_class, "morse.modifiers.feet.FeetToMeter");
  morsim__buf_clear(&err);
  ck_assert_ptr_null(morsim__modifier_find("feet", morsim__type_find("MotionVW"), &err));
  ck_assert_msg(strstr(err.data, "(it applies to: Pose GPS Waypoint Destination Teleport)"), "%s",
                err.data);
  morsim__buf_clear(&err);
  ck_assert_ptr_null(morsim__modifier_find("Compass", morsim__type_find("Pose"), &err));
  /* each name once */
  ck_assert_msg(strstr(err.data, "(morsim has: Noise PoseNoise IMUNoise OdometryNoise feet NED ECEF geodetic geocentric UTM)"), "%s", err.data);
  /* MORSE's other name for Noise on a Pose */
  const morsim__modifier *alias = morsim__modifier_find("PoseNoise", morsim__type_find("Pose"), &err);
  ck_assert(alias && alias != m && alias->apply == m->apply && alias->nparams == m->nparams);
  morsim__buf_free(&err);
}
END_TEST

START_TEST(test_unknown_names_and_bad_values_are_refused_by_name) {
  morsim_world *w = pose_world(1);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "r.motion"), 0);
  ADD_FAILS(w, "r.pose", "Compass", NULL, MORSIM_EINVAL, "unknown modifier 'Compass'");
  ADD_FAILS(w, "r.motion", "Noise", NULL, MORSIM_EINVAL, "does not apply to MotionVW");
  ADD_FAILS(w, "r", "Noise", NULL, MORSIM_EINVAL, "does not apply to ATRV");
  ADD_FAILS(w, "r.nope", "Noise", NULL, MORSIM_ENOENT, "r.nope");
  ADD_FAILS(w, "r.pose", "Noise", "{\"pos_sd\": 1}", MORSIM_ENOPROP, "no parameter 'pos_sd'");
  ADD_FAILS(w, "r.pose", "Noise", "{\"pos_std\": -0.1}", MORSIM_ERANGE, "pos_std");
  ADD_FAILS(w, "r.pose", "Noise", "{\"rot_std\": 7}", MORSIM_ERANGE, "rot_std");
  ADD_FAILS(w, "r.pose", "Noise", "{\"pos_std\": \"big\"}", MORSIM_EINVAL, "must be a float, not str");
  ADD_FAILS(w, "r.pose", "Noise", "{\"pos_std\": {\"w\": 1}}", MORSIM_EINVAL, "no axis 'w'");
  ADD_FAILS(w, "r.pose", "Noise", "{\"rot_std\": {\"yaw\": -1}}", MORSIM_ERANGE, "rot_std['yaw']");
  ADD_FAILS(w, "r.pose", "Noise", "{\"_2D\": [1]}", MORSIM_EINVAL, "_2D");
  ADD_FAILS(w, "r.pose", "Noise", "[0.1]", MORSIM_EINVAL, "must be an object");
  ADD_FAILS(w, "r.pose", "Noise", "{", MORSIM_EPARSE, "not JSON");
  /* A refused modifier is not half added. */
  ck_assert_int_eq(morsim__world_find(w, "r.pose")->nmodifiers, 0);
  ADD_OK(w, NULL);
  ADD_OK(w, "{\"pos_std\": 0.2, \"_2D\": true}");
  ck_assert_int_eq(morsim__world_find(w, "r.pose")->nmodifiers, 2);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ADD_FAILS(w, "r.pose", "Noise", NULL, MORSIM_ESTATE, "configuration");
  morsim_world_free(w);
}
END_TEST

/* Standard deviations of the noise over `n` ticks. */
static void noise_std(const char *params, int n, double sd[6]) {
  morsim_world *noisy = pose_world(42), *clean = pose_world(42);
  if (params) ADD_OK(noisy, params);
  ck_assert_int_eq(morsim__world_build(noisy), 0);
  ck_assert_int_eq(morsim__world_build(clean), 0);
  double sum[6] = {0}, sum2[6] = {0}, d[6];
  for (int i = 0; i < n; i++) {
    tick_both(noisy, clean, d);
    for (int k = 0; k < 6; k++) sum[k] += d[k], sum2[k] += d[k] * d[k];
  }
  for (int k = 0; k < 6; k++) {
    double mean = sum[k] / n;
    sd[k] = sqrt(sum2[k] / n - mean * mean);
    /* unbiased: the mean is within 4 standard errors of 0 */
    ck_assert_msg(fabs(mean) <= 4 * sd[k] / sqrt(n) + 1e-12, "%s: mean %g", pose_keys[k], mean);
  }
  morsim_world_free(noisy);
  morsim_world_free(clean);
}

static void assert_near(double got, double want, const char *what) {
  /* 4,000 samples: the standard error of a standard deviation is 1.1% */
  ck_assert_msg(fabs(got - want) <= 0.06 * want, "%s: std %g, expected %g", what, got, want);
}

START_TEST(test_noise_statistics_with_a_fixed_seed) {
  double sd[6];
  noise_std("{\"pos_std\": 0.1, \"rot_std\": 0.02}", 4000, sd);
  for (int k = 0; k < 3; k++) assert_near(sd[k], 0.1, pose_keys[k]);
  for (int k = 3; k < 6; k++) assert_near(sd[k], 0.02, pose_keys[k]);
  /* MORSE's defaults: 0.05 m and 5 degrees */
  noise_std("{}", 4000, sd);
  for (int k = 0; k < 3; k++) assert_near(sd[k], 0.05, pose_keys[k]);
  for (int k = 3; k < 6; k++) assert_near(sd[k], 5 * M_PI / 180, pose_keys[k]);
  /* _2D: x, y and yaw only; MORSE's bool() of a string */
  noise_std("{\"pos_std\": 0.1, \"rot_std\": 0.02, \"_2D\": \"True\"}", 4000, sd);
  assert_near(sd[0], 0.1, "x");
  assert_near(sd[1], 0.1, "y");
  assert_near(sd[5], 0.02, "yaw");
  ck_assert_double_eq(sd[2], 0);
  ck_assert_double_eq(sd[3], 0);
  ck_assert_double_eq(sd[4], 0);
  /* MORSE's dictionaries: an axis left out gets no noise */
  noise_std("{\"pos_std\": {\"y\": 0.3}, \"rot_std\": {\"roll\": 0.01, \"yaw\": 0.04}}", 4000, sd);
  ck_assert_double_eq(sd[0], 0);
  assert_near(sd[1], 0.3, "y");
  ck_assert_double_eq(sd[2], 0);
  assert_near(sd[3], 0.01, "roll");
  ck_assert_double_eq(sd[4], 0);
  assert_near(sd[5], 0.04, "yaw");
}
END_TEST

/* The chain runs in the order given: position-only noise then
 * rotation-only noise draws x, y, z then roll, pitch, yaw from the
 * component's generator; the other order draws the angles first. */
static void chain_matches_draws(const char *first, const char *second, const int order[6]) {
  morsim_world *noisy = pose_world(9), *clean = pose_world(9);
  ADD_OK(noisy, first);
  ADD_OK(noisy, second);
  ck_assert_int_eq(morsim__world_build(noisy), 0);
  ck_assert_int_eq(morsim__world_build(clean), 0);
  morsim__rng ref;
  morsim__rng_seed(&ref, 9, "r.pose");
  for (int tick = 0; tick < 5; tick++) {
    double d[6], want[6];
    tick_both(noisy, clean, d);
    for (int i = 0; i < 6; i++) want[order[i]] = morsim__rng_gauss(&ref, order[i] < 3 ? 0.5 : 0.25);
    for (int k = 0; k < 6; k++)
      ck_assert_msg(fabs(d[k] - want[k]) < 1e-9, "tick %d %s: %.17g, expected %.17g", tick,
                    pose_keys[k], d[k], want[k]);
  }
  morsim_world_free(noisy);
  morsim_world_free(clean);
}

START_TEST(test_chain_runs_in_the_order_given) {
  static const char pos[] = "{\"pos_std\": 0.5, \"rot_std\": 0}",
                    rot[] = "{\"pos_std\": 0, \"rot_std\": 0.25}";
  static const int pos_first[6] = {0, 1, 2, 3, 4, 5}, rot_first[6] = {3, 4, 5, 0, 1, 2};
  chain_matches_draws(pos, rot, pos_first);
  chain_matches_draws(rot, pos, rot_first);
}
END_TEST

/* Noise then feet scales the noise; feet then Noise does not: the chain
 * is applied in the order given, each on the previous one's output. */
static void feet_and_noise(int feet_first) {
  morsim_world *noisy = pose_world(3), *clean = pose_world(3);
  if (feet_first) ck_assert_int_eq(morsim_component_add_modifier(noisy, "r.pose", "feet", NULL), 0);
  ADD_OK(noisy, "{\"pos_std\": 0.5, \"rot_std\": 0}");
  if (!feet_first) ck_assert_int_eq(morsim_component_add_modifier(noisy, "r.pose", "feet", NULL), 0);
  ck_assert_int_eq(morsim__world_build(noisy), 0);
  ck_assert_int_eq(morsim__world_build(clean), 0);
  morsim__rng ref;
  morsim__rng_seed(&ref, 3, "r.pose");
  const double k = 3.2808399;
  for (int tick = 0; tick < 5; tick++) {
    morsim__world_tick(noisy);
    morsim__world_tick(clean);
    const morsim__object *a = morsim__world_find(noisy, "r.pose"), *b = morsim__world_find(clean, "r.pose");
    for (int i = 0; i < 3; i++) {
      double g = morsim__rng_gauss(&ref, 0.5), v = field(b, pose_keys[i]);
      double want = feet_first ? v * k + g : (v + g) * k;
      ck_assert_msg(fabs(field(a, pose_keys[i]) - want) < 1e-9, "%s: %.17g, expected %.17g",
                    pose_keys[i], field(a, pose_keys[i]), want);
    }
    for (int i = 3; i < 6; i++) ck_assert_double_eq(field(a, pose_keys[i]), field(b, pose_keys[i]));
  }
  morsim_world_free(noisy);
  morsim_world_free(clean);
}

START_TEST(test_chain_of_two_modifiers_in_either_order) {
  feet_and_noise(0);
  feet_and_noise(1);
}
END_TEST

/* An actuator's modifiers run on what a stream line brought, once, before
 * its tick (MORSE's input modifiers, only when something was received). */
START_TEST(test_actuator_modifiers_run_on_received_input) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "r"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Waypoint", "r.wp"), 0);
  ck_assert_int_eq(morsim_component_add_modifier(w, "r.wp", "feet", NULL), 0);
  ADD_FAILS(w, "r.wp", "feet", "{\"coeff\": 2}", MORSIM_ENOPROP, "no parameter 'coeff'");
  ck_assert_int_eq(morsim__world_build(w), 0);
  morsim__object *wp = morsim__world_find(w, "r.wp");
  static const char line[] = "{\"x\": 32.808399, \"y\": -6.5616798, \"z\": 0, \"speed\": 2}";
  morsim__buf_puts(morsim__object_command(wp), line);
  wp->command_new = 1;
  morsim__world_tick(w);
  ck_assert_double_lt(fabs(field(wp, "x") - 10.0), 1e-9);
  ck_assert_double_lt(fabs(field(wp, "y") + 2.0), 1e-9);
  ck_assert_double_eq(field(wp, "speed"), 2.0); /* not a coordinate */
  /* nothing received: nothing converted again */
  for (int i = 0; i < 3; i++) morsim__world_tick(w);
  ck_assert_double_lt(fabs(field(wp, "x") - 10.0), 1e-9);
  /* a line that is not JSON is dropped: the goal stays as it was */
  morsim__buf_clear(morsim__object_command(wp));
  morsim__buf_puts(morsim__object_command(wp), "{nope");
  wp->command_new = 1;
  morsim__world_tick(w);
  ck_assert_double_lt(fabs(field(wp, "x") - 10.0), 1e-9);
  morsim_world_free(w);
}
END_TEST

/* The record a sensor streams and get_local_data returns, after `n` ticks. */
static void record_after(uint64_t seed, int noise, int n, char *out, size_t len) {
  morsim_world *w = pose_world(seed);
  if (noise) ADD_OK(w, "{\"pos_std\": 0.1, \"rot_std\": 0.1}");
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_int_eq(morsim_world_step(w, n), 0);
  ck_assert_int_gt(morsim_component_get_data(w, "r.pose", out, len), 0);
  morsim_world_free(w);
}

START_TEST(test_same_seed_same_record_other_seed_other_record) {
  char a[512], b[512], c[512], clean[512];
  record_after(5, 1, 30, a, sizeof a);
  record_after(5, 1, 30, b, sizeof b);
  record_after(6, 1, 30, c, sizeof c);
  record_after(5, 0, 30, clean, sizeof clean);
  ck_assert_str_eq(a, b);
  ck_assert_str_ne(a, c);
  ck_assert_str_ne(a, clean); /* the noise is in what get_local_data returns */
}
END_TEST

static const char scene_fmt[] =
    "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", \"components\": "
    "[{\"name\": \"r.pose\", \"type\": \"Pose\", \"modifiers\": %s}]}]}";

static int load(morsim_world *w, const char *modifiers) {
  char text[1024];
  snprintf(text, sizeof text, scene_fmt, modifiers);
  return morsim_world_load_scene(w, text, strlen(text));
}

START_TEST(test_scene_modifiers_key) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(load(w, "[{\"name\": \"Noise\", \"properties\": {\"pos_std\": 0.1}}, "
                           "{\"name\": \"Noise\"}]"),
                   0);
  ck_assert_int_eq(morsim__world_find(w, "r.pose")->nmodifiers, 2);
  morsim_world_free(w);

  static const struct {
    const char *mods;
    int code;
    const char *needle;
  } bad[] = {
      {"[{\"name\": \"Nois\"}]", MORSIM_EINVAL, "unknown modifier 'Nois'"},
      {"[{\"name\": \"Noise\", \"properties\": {\"rot_sd\": 1}}]", MORSIM_ENOPROP, "rot_sd"},
      {"[{\"name\": \"Noise\", \"direction\": \"OUT\"}]", MORSIM_EPARSE, "unknown key 'direction'"},
      {"[{\"properties\": {}}]", MORSIM_EPARSE, "needs a name"},
      {"{\"name\": \"Noise\"}", MORSIM_EPARSE, "'modifiers' must be a list"},
      {"[\"Noise\"]", MORSIM_EPARSE, "must be an object"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    w = us_world_new(1);
    ck_assert_int_eq(load(w, bad[i].mods), bad[i].code);
    ck_assert_msg(strstr(morsim_world_errmsg(w), bad[i].needle) &&
                      strstr(morsim_world_errmsg(w), "r.pose"),
                  "%s: '%s'", bad[i].mods, morsim_world_errmsg(w));
    ck_assert_ptr_null(morsim__world_find(w, "r.pose")); /* all or nothing */
    morsim_world_free(w);
  }
}
END_TEST

int main(void) {
  Suite *s = suite_create("modifier");
  TCase *tc = tcase_create("modifier");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_registry_has_noise_for_pose_only);
  tcase_add_test(tc, test_unknown_names_and_bad_values_are_refused_by_name);
  tcase_add_test(tc, test_noise_statistics_with_a_fixed_seed);
  tcase_add_test(tc, test_chain_runs_in_the_order_given);
  tcase_add_test(tc, test_chain_of_two_modifiers_in_either_order);
  tcase_add_test(tc, test_actuator_modifiers_run_on_received_input);
  tcase_add_test(tc, test_same_seed_same_record_other_seed_other_record);
  tcase_add_test(tc, test_scene_modifiers_key);
  suite_add_tcase(s, tc);
  SRunner *r = srunner_create(s);
  srunner_run_all(r, CK_NORMAL);
  int failed = srunner_ntests_failed(r);
  srunner_free(r);
  return failed ? 1 : 0;
}
