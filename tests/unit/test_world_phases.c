/* Unit tests for the world's opt-in per-phase accounting (morsim__stats
 * .phases, world.h; bench/scale reads it): off by default and then
 * untouched; when on, every tick adds to physics, components and (for a
 * stream line handed over) streams, the seqlock ends even with the tick
 * recorded, and the phases never add up to more CPU than the thread used.
 * No timing is asserted, only that the counters move and stay consistent. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE /* clock_gettime under -std=c11 */
#endif
#include <check.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include "unit_support.h"
#include "world/world.h"

static uint64_t lines;

static int all_wanted(void *ctx, morsim__object *o) {
  (void)ctx;
  (void)o;
  return 1;
}

static int none_wanted(void *ctx, morsim__object *o) {
  (void)ctx;
  (void)o;
  return 0;
}

static void count_line(void *ctx, morsim__object *o, const char *line, size_t len) {
  (void)ctx;
  (void)o;
  (void)line;
  (void)len;
  lines++;
}

static uint64_t thread_cpu_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static morsim_world *driven_world(int streamed) {
  morsim_world *w = us_world_new(1);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(w, "Pose", "robot.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(w, "robot.motion"), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  /* A stream without a port (none is bound): the io hooks stand for its
   * readers. */
  if (streamed) morsim__world_find(w, "robot.pose")->stream = 1;
  const char *answer = us_req(w, "1 robot.motion set_speed [0.5, 0.2]");
  ck_assert_msg(strstr(answer, "SUCCESS") != NULL, "set_speed: %s", answer);
  return w;
}

START_TEST(test_off_by_default) {
  morsim_world *w = driven_world(0);
  ck_assert_int_eq(w->stats.phases, 0);
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  for (int i = 0; i < 3; i++) ck_assert_uint_eq(w->stats.phase_ns[i], 0);
  ck_assert_uint_eq(w->stats.phase_seq, 0);
  ck_assert_uint_eq(w->stats.phase_tick, 0);
  morsim_world_free(w);
}
END_TEST

START_TEST(test_on_counts_every_phase) {
  morsim_world *w = driven_world(1);
  w->io.stream_wanted = all_wanted; /* as if the Pose stream had a reader */
  w->io.publish = count_line;
  w->stats.phases = 1;
  lines = 0;
  uint64_t ticks0 = morsim_world_tick_count(w), cpu0 = thread_cpu_ns();
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  uint64_t used = thread_cpu_ns() - cpu0;
  ck_assert_uint_eq(lines, 30);
  ck_assert_uint_gt(w->stats.phase_ns[MORSIM__PHASE_PHYSICS], 0);
  ck_assert_uint_gt(w->stats.phase_ns[MORSIM__PHASE_COMPONENTS], 0);
  ck_assert_uint_gt(w->stats.phase_ns[MORSIM__PHASE_STREAMS], 0);
  uint64_t sum = w->stats.phase_ns[0] + w->stats.phase_ns[1] + w->stats.phase_ns[2];
  ck_assert_msg(sum <= used, "phases %llu ns > the thread's %llu ns", (unsigned long long)sum,
                (unsigned long long)used);
  /* Two seqlock steps a tick, even at rest; the last tick recorded. */
  ck_assert_uint_eq(w->stats.phase_seq, 2 * 30);
  ck_assert_uint_eq(w->stats.phase_tick, ticks0 + 30);
  ck_assert_uint_eq(w->stats.phase_tick, morsim_world_tick_count(w));
  ck_assert_uint_gt(w->stats.phase_cpu_ns, cpu0);
  ck_assert_uint_le(w->stats.phase_cpu_ns, thread_cpu_ns());
  morsim_world_free(w);
}
END_TEST

START_TEST(test_no_reader_no_streams_phase) {
  morsim_world *w = driven_world(1); /* streamed, but nobody reads it */
  w->io.stream_wanted = none_wanted;
  w->io.publish = count_line;
  w->stats.phases = 1;
  ck_assert_int_eq(morsim_world_step(w, 10), 0);
  ck_assert_uint_eq(w->stats.phase_ns[MORSIM__PHASE_STREAMS], 0);
  ck_assert_uint_gt(w->stats.phase_ns[MORSIM__PHASE_PHYSICS], 0);
  morsim_world_free(w);
}
END_TEST

static Suite *phases_suite(void) {
  Suite *s = suite_create("world_phases");
  TCase *tc = tcase_create("phases");
  tcase_add_test(tc, test_off_by_default);
  tcase_add_test(tc, test_on_counts_every_phase);
  tcase_add_test(tc, test_no_reader_no_streams_phase);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(phases_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? 1 : 0;
}
