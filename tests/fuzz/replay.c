/*
 * replay: runs files through a fuzz target's LLVMFuzzerTestOneInput without
 * libFuzzer, so that the ordinary test suite (and any build, sanitized or
 * not) exercises the corpora. Linked once per target.
 *
 *     replay_<target> [-n] DIR_OR_FILE...
 *
 * Directories are read one level deep, in name order; hidden files are
 * skipped. Each input runs in a child process of its own (-n: all in this
 * process, for a debugger), so that one crashing input does not hide the
 * others: every failing input is named, with how its child ended, and a
 * sanitizer's report (or LeakSanitizer's, at the child's exit) fails that
 * input. Exit status 0 when every input passed, 1 if any failed or could
 * not be read, 2 on bad usage.
 */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif
#include <dirent.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv) __attribute__((weak));

static int g_fork = 1;
static size_t g_failed;

static int run_one(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    perror(path);
    return -1;
  }
  size_t cap = 4096, len = 0;
  uint8_t *buf = malloc(cap);
  for (;;) {
    if (!buf) {
      fclose(f);
      fprintf(stderr, "%s: out of memory\n", path);
      return -1;
    }
    size_t n = fread(buf + len, 1, cap - len, f);
    len += n;
    if (len < cap) break;
    uint8_t *b = realloc(buf, cap * 2);
    if (!b) free(buf);
    buf = b;
    cap *= 2;
  }
  int err = ferror(f);
  fclose(f);
  if (err) {
    fprintf(stderr, "%s: read error\n", path);
    free(buf);
    return -1;
  }
  /* An exact-size copy, so that ASan sees reads past the input's end. */
  uint8_t *exact = malloc(len ? len : 1);
  if (!exact) {
    free(buf);
    return -1;
  }
  memcpy(exact, buf, len);
  free(buf);
  LLVMFuzzerTestOneInput(exact, len);
  free(exact);
  return 0;
}

/* -1: unreadable, 0: passed, 1: the input failed. */
static int run_file(const char *path) {
  if (!g_fork) return run_one(path);
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) {
    perror("fork");
    return -1;
  }
  /* exit(), not _exit(): LeakSanitizer checks at exit. */
  if (pid == 0) exit(run_one(path) < 0 ? 3 : 0);
  int status;
  while (waitpid(pid, &status, 0) < 0) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return 0;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 3) return -1;
  if (WIFSIGNALED(status))
    fprintf(stderr, "FAILED %s: killed by signal %d\n", path, WTERMSIG(status));
  else
    fprintf(stderr, "FAILED %s: exit status %d\n", path, WEXITSTATUS(status));
  g_failed++;
  return 1;
}

static int by_name(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

static int run_dir(const char *dir, size_t *count) {
  DIR *d = opendir(dir);
  if (!d) {
    perror(dir);
    return -1;
  }
  char **names = NULL;
  size_t n = 0, cap = 0;
  struct dirent *e;
  while ((e = readdir(d))) {
    if (e->d_name[0] == '.') continue;
    if (n == cap) {
      cap = cap ? cap * 2 : 64;
      char **nn = realloc(names, sizeof *names * cap);
      if (!nn) break;
      names = nn;
    }
    names[n++] = strdup(e->d_name);
  }
  closedir(d);
  if (n) qsort(names, n, sizeof *names, by_name);
  int rc = 0;
  for (size_t i = 0; i < n; i++) {
    if (!names[i]) continue;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, names[i]);
    struct stat st;
    if (stat(path, &st) == 0 && S_ISREG(st.st_mode)) {
      if (run_file(path) < 0) rc = -1;
      else (*count)++;
    }
    free(names[i]);
  }
  free(names);
  return rc;
}

int main(int argc, char **argv) {
  int first = 1;
  if (argc > 1 && strcmp(argv[1], "-n") == 0) {
    g_fork = 0;
    first = 2;
  }
  if (argc <= first) {
    fprintf(stderr, "usage: %s [-n] DIR_OR_FILE...\n", argv[0]);
    return 2;
  }
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  size_t count = 0;
  int rc = 0;
  for (int i = first; i < argc; i++) {
    struct stat st;
    if (stat(argv[i], &st) != 0) {
      perror(argv[i]);
      rc = 1;
    } else if (S_ISDIR(st.st_mode)) {
      if (run_dir(argv[i], &count) < 0) rc = 1;
    } else if (run_file(argv[i]) < 0) {
      rc = 1;
    } else {
      count++;
    }
  }
  printf("%s: %zu input(s) replayed, %zu failed\n", argv[0], count, g_failed);
  if (g_failed) rc = 1;
  if (count == 0) {
    fprintf(stderr, "%s: no inputs found\n", argv[0]);
    rc = 1;
  }
  return rc;
}
