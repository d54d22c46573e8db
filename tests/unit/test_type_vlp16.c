/* VLP16_180 (MORSE's builder VLP16_180, three depth cameras over 180
 * degrees keeping 16 rows): morsim's ray-cast point lists, 16 layers from
 * +15 to -15 degrees 2 apart, 900 rays each from -90 degrees at 0.2, 20 m (MORSE's depth cameras' far clipping), 10 Hz. */
#include "scanner_support.h"

/* -90 + 900 * 0.2 added up in doubles (MORSE's while loop) overshoots
 * +90: 900 rays, the last at +89.8 degrees */
#define PER_LAYER 900

START_TEST(test_sixteen_layers_over_180_degrees) {
  morsim_world *w = scanner_world("VLP16_180", WALL);
  cJSON *rec = scanner_record(w);
  us_keys_exactly(rec, "timestamp,point_list,range_list");
  ck_assert_int_eq(scanner_nrays(rec), 16 * PER_LAYER);
  for (int layer = 0; layer < 16; layer++) {
    double v = (15.0 - 2.0 * layer) * DEG;
    /* straight ahead (index 450 of its layer): the wall at x = 3, along
     * MORSE's arc vertex (cos a, sin a, sin v) */
    double p[3] = {3.0, 0.0, 3.0 * sin(v)};
    scanner_assert_point(rec, layer * PER_LAYER + 450, p, 1e-4);
    /* 30 degrees left (index 600): y = 3 tan 30 */
    double a = 30.0 * DEG;
    double q[3] = {3.0, 3.0 * tan(a), 3.0 * sin(v) / cos(a)};
    scanner_assert_point(rec, layer * PER_LAYER + 600, q, 1e-4);
    /* -90 and +90 degrees run along the wall: nothing within 20 m, but the
     * lowest layers reach the ground 1 m below */
    if (layer < 8) {
      scanner_assert_miss(rec, layer * PER_LAYER, 20.0);
      scanner_assert_miss(rec, layer * PER_LAYER + PER_LAYER - 1, 20.0);
    }
  }
  /* the lowest layer's rightmost ray, (0, -1, -sin 15), meets the ground */
  double s15 = sin(15.0 * DEG);
  double g[3] = {0.0, -1.0 / s15, -1.0};
  scanner_assert_point(rec, 15 * PER_LAYER, g, 2e-3);
  cJSON_Delete(rec);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_defaults_class_and_frequency) {
  morsim_world *w = scanner_world("VLP16_180", "");
  ck_assert_double_eq(scanner_prop(w, "laser_range"), 20.0);
  ck_assert_double_eq(scanner_prop(w, "resolution"), 0.2);
  ck_assert_double_eq(scanner_prop(w, "scan_window"), 180.0);
  ck_assert_double_eq(scanner_prop(w, "layers"), 16);
  ck_assert_double_eq(scanner_prop(w, "layer_separation"), 2.0);
  ck_assert_double_eq(scanner_prop(w, "layer_offset"), 0.0);
  scanner_assert_class(w, "DepthCameraAggregator");
  morsim_world_free(w);
  ck_assert_double_eq(scanner_frequency("VLP16_180"), 10.0);
}
END_TEST

int main(void) {
  Suite *s = suite_create("vlp16");
  TCase *tc = tcase_create("scan");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_sixteen_layers_over_180_degrees);
  tcase_add_test(tc, test_defaults_class_and_frequency);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
