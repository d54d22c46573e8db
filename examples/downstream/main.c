/*
 * A downstream program that uses the installed libmorsim: it builds a
 * one-robot world, steps it by hand for one simulated second (no sockets
 * are served) and asks it a service question in process.
 *
 * Built two ways, see README.md: with CMake (find_package(morsim)) and
 * with pkg-config (the Makefile). Exits 0 only if everything checks out.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <morsim/morsim.h>

#define CHECK(call)                                                             \
  do {                                                                          \
    int rc_ = (call);                                                           \
    if (rc_ < 0) {                                                              \
      fprintf(stderr, "downstream: %s failed: %s (%s): %s\n", #call,            \
              morsim_err_name(rc_), morsim_strerror(rc_),                       \
              w ? morsim_world_errmsg(w) : "-");                                \
      morsim_world_free(w);                                                     \
      return 1;                                                                 \
    }                                                                           \
  } while (0)

int main(void) {
  morsim_world *w = NULL;
  morsim_pose pose;
  char answer[4096];
  int n;

  /* The header we compiled against must match the library we run with. */
  if (morsim_version() != MORSIM_VERSION_HEX) {
    fprintf(stderr, "downstream: header %d.%d.%d but library %s\n", MORSIM_VERSION_MAJOR,
            MORSIM_VERSION_MINOR, MORSIM_VERSION_PATCH, morsim_version_string());
    return 1;
  }

  CHECK(morsim_world_new(&w));
  CHECK(morsim_world_set_service_port(w, 0)); /* any free port */
  CHECK(morsim_world_set_log_level(w, MORSIM_LOG_WARNING));
  CHECK(morsim_robot_add(w, "ATRV", "robot"));
  CHECK(morsim_component_add(w, "Pose", "robot.pose"));
  CHECK(morsim_world_start(w));
  CHECK(morsim_world_step(w, 60)); /* 60 ticks at 60 Hz: one simulated second */
  CHECK(morsim_object_get_pose(w, "robot", &pose));

  n = morsim_world_request(w, "1 simulation list_robots\n", strlen("1 simulation list_robots\n"),
                           answer, sizeof answer);
  CHECK(n);

  printf("morsim %s: %llu ticks, t = %.3f s, robot at (%.2f, %.2f, %.2f)\n",
         morsim_version_string(), (unsigned long long)morsim_world_tick_count(w),
         morsim_world_time(w), pose.x, pose.y, pose.z);
  printf("list_robots -> %.*s", n, answer);

  if (morsim_world_tick_count(w) != 60 || fabs(pose.z - 0.10) > 0.02 ||
      strstr(answer, "\"robot\"") == NULL) {
    fprintf(stderr, "downstream: unexpected state\n");
    morsim_world_free(w);
    return 1;
  }
  morsim_world_free(w);
  puts("downstream: OK");
  return 0;
}
