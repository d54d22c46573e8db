/* VelodyneRayCast (MORSE's LaserScannerRotationZ; builder VelodyneRayCast):
 * 64 rays of a vertical 31.5 degree arc at 0.5, turned down by the
 * builder's 12 degrees (from -27.75 to +3.75 degrees), 50 m; the sensor
 * turns by 0.01745 rad about its own z after every scan, its points in the
 * frame it had for that scan. */
#include "scanner_support.h"

#define TURN 0.01745

/* Ray k's elevation, radians. */
static double elevation(int k) { return (-15.75 + 0.5 * k - 12.0) * DEG; }

START_TEST(test_vertical_arc_against_a_wall_and_the_ground) {
  morsim_world *w = scanner_world("VelodyneRayCast", WALL);
  cJSON *rec = scanner_record(w);
  us_keys_exactly(rec, "timestamp,point_list,range_list");
  ck_assert_int_eq(scanner_nrays(rec), 64);
  /* the lowest ray, 27.75 degrees down, meets the ground 1 m below */
  double e = elevation(0);
  double g[3] = {-1.0 / tan(e), 0.0, -1.0};
  scanner_assert_point(rec, 0, g, 1e-4);
  ck_assert_double_eq_tol(scanner_range(rec, 0), 1.0 / sin(-e), 1e-4);
  /* above 18.43 degrees down the wall at x = 3 comes first */
  for (int k = 0; k < 64; k++) {
    e = elevation(k);
    if (tan(-e) > 1.0 / 3.0 + 1e-3) continue;
    double p[3] = {3.0, 0.0, 3.0 * tan(e)};
    scanner_assert_point(rec, k, p, 1e-4);
  }
  /* the top ray, 3.75 degrees up */
  ck_assert_double_eq_tol(scanner_range(rec, 63), 3.0 / cos(elevation(63)), 1e-4);
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_turns_by_0_01745_rad_per_scan) {
  morsim_world *w = scanner_world("VelodyneRayCast", WALL);
  cJSON_Delete(scanner_record(w));
  /* scan 2 looks 0.01745 rad round: the wall is further along each ray */
  ck_assert_int_eq(morsim_world_step(w, 1), 0);
  cJSON *rec = scanner_record(w);
  double e = elevation(63), r = 3.0 / (cos(e) * cos(TURN));
  double p[3] = {r * cos(e), 0.0, r * sin(e)}; /* in the turned frame: still on its x-z plane */
  scanner_assert_point(rec, 63, p, 1e-4);
  cJSON_Delete(rec);
  /* after 90 turns (1.5705 rad) it looks along +y, along the wall: nothing */
  ck_assert_int_eq(morsim_world_step(w, 89), 0);
  rec = scanner_record(w);
  scanner_assert_miss(rec, 63, 50.0);
  /* 24 degrees down reaches the ground whatever the heading (within the
   * 0.5 mm the robot has settled by) */
  e = elevation(7);
  ck_assert_double_eq_tol(scanner_range(rec, 7), 1.0 / sin(-e), 2e-3);
  cJSON_Delete(rec);
  /* after 360 scans it has turned 6.282 rad: the wall again, 0.0012 rad short */
  ck_assert_int_eq(morsim_world_step(w, 270), 0);
  rec = scanner_record(w);
  double spin = fmod(360 * TURN, 2 * M_PI);
  e = elevation(63);
  ck_assert_double_eq_tol(scanner_range(rec, 63), 3.0 / (cos(e) * cos(spin)), 1e-4);
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_defaults_class_and_frequency) {
  morsim_world *w = scanner_world("VelodyneRayCast", "");
  ck_assert_double_eq(scanner_prop(w, "laser_range"), 50.0);
  ck_assert_double_eq(scanner_prop(w, "resolution"), 0.5);
  ck_assert_double_eq(scanner_prop(w, "scan_window"), 31.5);
  ck_assert_double_eq(scanner_prop(w, "Visible_arc"), 1);
  ck_assert_double_eq(scanner_prop(w, "layers"), 1);
  scanner_assert_class(w, "LaserScannerRotationZ");
  morsim_world_free(w);
  ck_assert_double_eq(scanner_frequency("VelodyneRayCast"), 60.0);
}
END_TEST

int main(void) {
  Suite *s = suite_create("velodyne_ray_cast");
  TCase *tc = tcase_create("scan");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_vertical_arc_against_a_wall_and_the_ground);
  tcase_add_test(tc, test_turns_by_0_01745_rad_per_scan);
  tcase_add_test(tc, test_defaults_class_and_frequency);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
