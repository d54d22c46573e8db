/* The World Magnetic Model 2015 through GeographicLib (cxx/magnetic.h):
 * NOAA's published test values for WMM-2015 (the WMM2015 report's table
 * of test values, which MORSE's testing/base/magnetometer_testing.py
 * checks too), to its 0.1 nT rounding, and MORSE's _decimal_date. */
#include <check.h>
#include <math.h>
#include <stdlib.h>

#include "cxx/magnetic.h"

typedef struct wmm_case {
  double year, height_km, lat, lon, x, y, z;
} wmm_case;

/* NOAA's WMM2015 test values: date, height above the ellipsoid (km),
 * latitude, longitude, then X (north), Y (east), Z (down) in nT. */
static const wmm_case noaa[] = {
    {2015.0, 0, 80, 0, 6627.1, -445.9, 54432.3},
    {2015.0, 0, 0, 120, 39518.2, 392.9, -11252.4},
    {2015.0, 0, -80, 240, 5797.3, 15761.1, -52919.1},
    {2015.0, 100, 80, 0, 6314.3, -471.6, 52269.8},
    {2015.0, 100, 0, 120, 37535.6, 364.4, -10773.4},
    {2015.0, 100, -80, 240, 5613.1, 14791.5, -50378.6},
    {2017.5, 0, 80, 0, 6599.4, -317.1, 54459.2},
    {2017.5, 0, 0, 120, 39571.4, 222.5, -11030.1},
    {2017.5, 0, -80, 240, 5873.8, 15781.4, -52687.9},
    {2017.5, 100, 80, 0, 6290.5, -348.5, 52292.7},
    {2017.5, 100, 0, 120, 37585.5, 209.5, -10564.2},
    {2017.5, 100, -80, 240, 5683.5, 14808.8, -50163.0},
};

START_TEST(test_noaa_test_values) {
  const wmm_case *c = &noaa[_i];
  double ned[3] = {0, 0, 0};
  ck_assert_int_eq(morsim__wmm_field(c->year, c->lon, c->lat, c->height_km * 1000.0, ned), 0);
  /* the table is rounded to 0.1 nT */
  ck_assert_double_eq_tol(ned[0], c->x, 0.051);
  ck_assert_double_eq_tol(ned[1], c->y, 0.051);
  ck_assert_double_eq_tol(ned[2], c->z, 0.051);
}
END_TEST

START_TEST(test_longitude_wraps) {
  /* 240 E is 120 W */
  double a[3], b[3];
  ck_assert_int_eq(morsim__wmm_field(2015.0, 240, -80, 0, a), 0);
  ck_assert_int_eq(morsim__wmm_field(2015.0, -120, -80, 0, b), 0);
  for (int i = 0; i < 3; i++) ck_assert_double_eq_tol(a[i], b[i], 1e-6);
}
END_TEST

START_TEST(test_refuses_bad_input) {
  double ned[3] = {1, 1, 1};
  ck_assert_int_eq(morsim__wmm_field(2015.0, 0, 91, 0, ned), -1);
  ck_assert_double_eq(ned[0], 0.0);
  ck_assert_int_eq(morsim__wmm_field(NAN, 0, 0, 0, ned), -1);
  ck_assert_int_eq(morsim__wmm_field(2015.0, INFINITY, 0, 0, ned), -1);
  ck_assert_int_eq(morsim__wmm_field(2015.0, 0, 0, NAN, ned), -1);
}
END_TEST

START_TEST(test_decimal_date) {
  /* MORSE's _decimal_date */
  ck_assert_double_eq(morsim__wmm_decimal_date(2015, 1, 1), 2015.0);
  ck_assert_double_eq_tol(morsim__wmm_decimal_date(2015, 7, 2), 2015.0 + 182.0 / 365.0, 1e-12);
  ck_assert_double_eq_tol(morsim__wmm_decimal_date(2016, 3, 1), 2016.0 + 60.0 / 366.0, 1e-12);
  ck_assert_double_eq_tol(morsim__wmm_decimal_date(2100, 3, 1), 2100.0 + 59.0 / 365.0, 1e-12);
  ck_assert_double_eq_tol(morsim__wmm_decimal_date(2000, 12, 31), 2000.0 + 365.0 / 366.0, 1e-12);
  ck_assert_str_eq(morsim__wmm_name(), "WMM-2015");
}
END_TEST

int main(void) {
  Suite *s = suite_create("magnetic");
  TCase *tc = tcase_create("wmm2015");
  tcase_add_loop_test(tc, test_noaa_test_values, 0, (int)(sizeof noaa / sizeof noaa[0]));
  tcase_add_test(tc, test_longitude_wraps);
  tcase_add_test(tc, test_refuses_bad_input);
  tcase_add_test(tc, test_decimal_date);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
