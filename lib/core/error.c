/* morsim_strerror / morsim_err_name: morsim's table first, then the OS's.
 * libuv's codes on Unix are negated errno values, so libc describes them. */
#include <errno.h>
#include <string.h>

#include "morsim/morsim.h"

const char *morsim_strerror(int err) {
  switch (err) {
#define XX(name, code, text) \
  case code:                 \
    return text;
    MORSIM_ERRNO_MAP(XX)
#undef XX
    case 0:
      return "success";
    case -4095: /* UV_EOF, libuv's own code */
      return "end of file";
    default:
      return err < 0 ? strerror(-err) : "unknown error";
  }
}

static const char *os_err_name(int e) {
  switch (e) {
#define OS(n) \
  case n:     \
    return #n;
    OS(EADDRINUSE) OS(EADDRNOTAVAIL) OS(EACCES) OS(ECONNRESET) OS(ECONNREFUSED) OS(EPIPE)
    OS(EINVAL) OS(ENOMEM) OS(EMFILE) OS(ENFILE) OS(ENOENT) OS(EAGAIN) OS(ETIMEDOUT) OS(EBADF)
    OS(ENOTCONN) OS(ECANCELED)
#undef OS
    default:
      return "UNKNOWN";
  }
}

const char *morsim_err_name(int err) {
  switch (err) {
#define XX(name, code, text) \
  case code:                 \
    return "MORSIM_" #name;
    MORSIM_ERRNO_MAP(XX)
#undef XX
    case 0:
      return "OK";
    case -4095:
      return "EOF";
    default:
      return os_err_name(-err);
  }
}

unsigned morsim_version(void) { return MORSIM_VERSION_HEX; }

const char *morsim_version_string(void) {
#define MORSIM_STR2_(x) #x
#define MORSIM_STR_(x) MORSIM_STR2_(x)
  return MORSIM_STR_(MORSIM_VERSION_MAJOR) "." MORSIM_STR_(MORSIM_VERSION_MINOR) "." MORSIM_STR_(
      MORSIM_VERSION_PATCH);
}
