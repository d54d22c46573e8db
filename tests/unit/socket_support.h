/* Loopback socket helpers shared by the unit tests that talk to a started
 * world over TCP (static inline only; each test binary is one translation
 * unit, so the memory of handed-out ports is per process, as it must be). */
#ifndef MORSIM_TESTS_SOCKET_SUPPORT_H
#define MORSIM_TESTS_SOCKET_SUPPORT_H

#include <arpa/inet.h>
#include <check.h>
#include <netinet/in.h>
#include <stdint.h>
#include <sys/socket.h>
#include <unistd.h>

/* A port that was free on 127.0.0.1 a moment ago: never one of MORSE's
 * defaults (4000-4010, 6000, 60000 and up), and never one this process was
 * given before. The kernel's port 0 picks at random, so two calls (a
 * service port, then a time-sync port) could otherwise return the same
 * port once the probe socket is closed; a CI run saw exactly that. */
static inline int us_free_port(void) {
  static int given[256]; /* the last 256, a ring */
  static unsigned ngiven;
  for (;;) {
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    ck_assert_int_ge(fd, 0);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = 0};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ck_assert_int_eq(bind(fd, (struct sockaddr *)&a, sizeof a), 0);
    socklen_t len = sizeof a;
    ck_assert_int_eq(getsockname(fd, (struct sockaddr *)&a, &len), 0);
    close(fd);
    int p = ntohs(a.sin_port), seen = 0;
    for (unsigned i = 0; i < ngiven && i < 256 && !seen; i++) seen = given[i] == p;
    if (seen || p >= 60000 || p == 6000 || (p >= 4000 && p <= 4010)) continue;
    given[ngiven++ % 256] = p;
    return p;
  }
}

/* A blocking client socket connected to 127.0.0.1:`port`. */
static inline int us_connect(int port) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  ck_assert_int_ge(fd, 0);
  struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ck_assert_int_eq(connect(fd, (struct sockaddr *)&a, sizeof a), 0);
  return fd;
}

#endif
