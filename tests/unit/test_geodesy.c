/* Geodesy (cxx/geodesy.h, components/geo.h): the world <-> LTP, geodetic,
 * ECEF, geocentric and UTM conversions against GeographicLib's own tools
 * (CartConvert, GeoConvert, run separately: the figures below) and
 * against MORSE's published test values, which need its single-precision
 * origin (components/geo.h). */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>

#include "components/geo.h"
#include "cxx/geodesy.h"

#define LON0 43.6
#define LAT0 1.4333
#define ALT0 135.0

/* `CartConvert -r -l 1.4333 43.6 135 -p 9` of "10 8 0.1" (local east,
 * north, up to geodetic) and `CartConvert` of the origin (to ECEF). */
START_TEST(test_exact_origin_matches_cartconvert) {
  morsim__geo_frame f;
  morsim__geo_frame_init(&f, LON0, LAT0, ALT0, NAN);
  ck_assert_double_eq_tol(f.ecef0[0], 4617529.600065, 1e-5);
  ck_assert_double_eq_tol(f.ecef0[1], 4397214.011687, 1e-5);
  ck_assert_double_eq_tol(f.ecef0[2], 158473.288853, 1e-5);
  double w[3] = {10, 8, 0.1}, g[3];
  morsim__geo_world_to_geodetic(&f, w, g);
  ck_assert_double_eq_tol(g[0], 43.60008985755491, 1e-11);
  ck_assert_double_eq_tol(g[1], 1.43337234755906, 1e-11);
  ck_assert_double_eq_tol(g[2], 135.100012887, 1e-6);
  /* CartConvert of that geodetic point: its ECEF */
  double e[3];
  morsim__geo_world_to_ecef(&f, w, e);
  ck_assert_double_eq_tol(e[0], 4617522.6314, 1e-3);
  ck_assert_double_eq_tol(e[1], 4397221.1843, 1e-3);
  ck_assert_double_eq_tol(e[2], 158481.2889, 1e-3);
}
END_TEST

/* Every conversion comes back to where it started. */
START_TEST(test_round_trips) {
  morsim__geo_frame f;
  morsim__geo_frame_init(&f, LON0, LAT0, ALT0, 30.0);
  const double pts[][3] = {{10, 8, 0.1}, {100, 200, 50}, {-1234.5, 678.9, -20}, {0, 0, 0}};
  for (int i = 0; i < 4; i++) {
    double a[3], b[3];
    morsim__geo_world_to_geodetic(&f, pts[i], a);
    morsim__geo_geodetic_to_world(&f, a, b);
    for (int k = 0; k < 3; k++) ck_assert_double_eq_tol(b[k], pts[i][k], 1e-6);
    morsim__geo_world_to_ecef(&f, pts[i], a);
    morsim__geo_ecef_to_world(&f, a, b);
    for (int k = 0; k < 3; k++) ck_assert_double_eq_tol(b[k], pts[i][k], 1e-6);
    morsim__geo_world_to_geocentric(&f, pts[i], a);
    morsim__geo_geocentric_to_world(&f, a, b);
    for (int k = 0; k < 3; k++) ck_assert_double_eq_tol(b[k], pts[i][k], 1e-6);
    morsim__geo_world_to_ltp(&f, pts[i], a);
    morsim__geo_ltp_to_world(&f, a, b);
    for (int k = 0; k < 3; k++) ck_assert_double_eq_tol(b[k], pts[i][k], 1e-12);
  }
}
END_TEST

/* MORSE's angle_against_north: none -> X east; 0 -> X north; 90 -> X east;
 * 180 -> X south. The heading of yaw 0 is then 90, 0, 90, 180 degrees. */
START_TEST(test_angle_against_north) {
  const double angles[] = {NAN, 0, 90, 180};
  const double east[] = {1, 0, 1, 0}, north[] = {0, 1, 0, -1}, heading[] = {90, 0, 90, 180};
  for (int i = 0; i < 4; i++) {
    morsim__geo_frame f;
    morsim__geo_frame_init(&f, LON0, LAT0, ALT0, angles[i]);
    double x[3] = {1, 0, 0}, ltp[3];
    morsim__geo_world_to_ltp(&f, x, ltp);
    ck_assert_double_eq_tol(ltp[0], east[i], 1e-12);
    ck_assert_double_eq_tol(ltp[1], north[i], 1e-12);
    ck_assert_double_eq_tol(ltp[2], 0, 1e-12);
    ck_assert_double_eq_tol(morsim__geo_heading(&f, 0) * 180 / M_PI, heading[i], 1e-9);
  }
  morsim__geo_frame f;
  morsim__geo_frame_init(&f, LON0, LAT0, ALT0, NAN);
  /* yaw pi/2 (facing north) -> 0; yaw pi (west) -> 270; always in [0, 360) */
  ck_assert_double_eq_tol(morsim__geo_heading(&f, M_PI / 2), 0, 1e-12);
  ck_assert_double_eq_tol(morsim__geo_heading(&f, M_PI) * 180 / M_PI, 270, 1e-9);
  for (double yaw = -10; yaw < 10; yaw += 0.37) {
    double h = morsim__geo_heading(&f, yaw);
    ck_assert(h >= 0 && h < 2 * M_PI);
  }
  morsim__geo_frame_init(&f, LON0, LAT0, ALT0, 300); /* MORSE answered >= 2 pi here */
  double h = morsim__geo_heading(&f, -M_PI + 0.01);
  ck_assert(h >= 0 && h < 2 * M_PI);
}
END_TEST

/* MORSE's published values (testing/base/ecef_testing.py,
 * geodetic_testing.py): an ATRV at (10, 8) (z 0.1) and teleported to
 * (100, 200, 50), longitude 43.6, latitude 1.4333, altitude 135, read
 * through the context's frame (the origin as Blender's floats held it). */
START_TEST(test_morse_published_values) {
  cJSON *env = cJSON_Parse("{\"longitude\": 43.6, \"latitude\": 1.4333, \"altitude\": 135.0}");
  morsim__geo_origin geo = {1, LON0, LAT0, ALT0, 0};
  morsim__ctx ctx = {0};
  ctx.geo = &geo;
  ctx.env = env;
  morsim__geo_frame f;
  ck_assert_int_eq(morsim__ctx_geo_frame(&ctx, &f), 1);
  double w1[3] = {10, 8, 0.1}, w2[3] = {100, 200, 50}, e[3], g[3];
  morsim__geo_world_to_ecef(&f, w1, e);
  ck_assert_double_eq_tol(e[0], 4617522.748, 0.01);
  ck_assert_double_eq_tol(e[1], 4397221.061, 0.01);
  ck_assert_double_eq_tol(e[2], 158481.296875, 0.01);
  morsim__geo_world_to_ecef(&f, w2, e);
  ck_assert_double_eq_tol(e[0], 4617493.329, 0.01);
  ck_assert_double_eq_tol(e[1], 4397317.326, 0.01);
  ck_assert_double_eq_tol(e[2], 158674.47893, 0.01);
  morsim__geo_world_to_geodetic(&f, w1, g);
  ck_assert_double_eq_tol(g[0], 43.6000883, 2e-7);
  ck_assert_double_eq_tol(g[1], 1.433372470, 2e-7);
  ck_assert_double_eq_tol(g[2], 135.1, 0.01);
  morsim__geo_world_to_geodetic(&f, w2, g);
  ck_assert_double_eq_tol(g[0], 43.6008970, 2e-7);
  ck_assert_double_eq_tol(g[1], 1.43510869, 2e-7);
  ck_assert_double_eq_tol(g[2], 185.0039, 0.01);
  cJSON_Delete(env);
}
END_TEST

START_TEST(test_default_origin) {
  morsim__geo_origin geo = {0, 0, 0, 0, 0};
  morsim__ctx ctx = {0};
  ctx.geo = &geo;
  morsim__geo_frame f;
  ck_assert_int_eq(morsim__ctx_geo_frame(&ctx, &f), 0);
  double w[3] = {0, 0, 10}, g[3];
  morsim__geo_world_to_geodetic(&f, w, g);
  ck_assert_double_eq_tol(g[0], MORSIM__GEO_DEFAULT_LONGITUDE, 1e-12);
  ck_assert_double_eq_tol(g[1], MORSIM__GEO_DEFAULT_LATITUDE, 1e-12);
  ck_assert_double_eq_tol(g[2], MORSIM__GEO_DEFAULT_ALTITUDE + 10, 1e-6);
  ck_assert_int_eq(morsim__ctx_geo_frame(NULL, &f), 0);
}
END_TEST

/* `echo "1.4333 43.6" | GeoConvert -u -p 3` -> 38n 344247.883 158470.651 */
START_TEST(test_utm_matches_geoconvert) {
  ck_assert_int_eq(morsim__geo_utm_zone(LON0, LAT0), 38);
  int north = -1;
  double e = 0, n = 0;
  ck_assert_int_eq(morsim__geo_utm_forward(LON0, LAT0, 38, &north, &e, &n), 0);
  ck_assert_int_eq(north, 1);
  ck_assert_double_eq_tol(e, 344247.883, 1e-3);
  ck_assert_double_eq_tol(n, 158470.651, 1e-3);
  double lon = 0, lat = 0;
  ck_assert_int_eq(morsim__geo_utm_reverse(38, 1, e, n, &lon, &lat), 0);
  ck_assert_double_eq_tol(lon, LON0, 1e-9);
  ck_assert_double_eq_tol(lat, LAT0, 1e-9);
  /* refused, not thrown: a zone far from the point, a latitude past the pole */
  ck_assert_int_eq(morsim__geo_utm_forward(LON0, LAT0, 5, &north, &e, &n), -1);
  ck_assert_int_eq(morsim__geo_utm_zone(0, 95), -1);
  ck_assert_int_eq(morsim__geo_utm_reverse(38, 1, 1e9, 1e9, &lon, &lat), -1);
  ck_assert_int_eq(morsim__geo_utm_zone(0, 89.5), 0); /* UPS */
}
END_TEST

static Suite *geodesy_suite(void) {
  Suite *s = suite_create("geodesy");
  TCase *tc = tcase_create("frames");
  tcase_add_test(tc, test_exact_origin_matches_cartconvert);
  tcase_add_test(tc, test_round_trips);
  tcase_add_test(tc, test_angle_against_north);
  tcase_add_test(tc, test_morse_published_values);
  tcase_add_test(tc, test_default_origin);
  tcase_add_test(tc, test_utm_matches_geoconvert);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(geodesy_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
