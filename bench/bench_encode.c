/* bench_encode: the cost of encoding one Pose stream record
 *   {"timestamp": t, "x": .., "y": .., "z": .., "yaw": .., "pitch": .., "roll": ..}\n
 * with morsim's JSON writer (proto/jsonw.h, which writes json.dumps() text),
 * against cJSON_PrintUnformatted of the same record, both with a tree built
 * per record and with one pre-built tree whose numbers are updated in place.
 *
 * The records follow a trajectory (a robot driving a loop at 60 Hz), so
 * every record has different, realistic doubles. Two data sets: doubles as
 * computed, and the same values rounded through float32, as MORSE's Pose
 * sensor produced them (mathutils stores single precision; reference §2.4).
 *
 * Each repetition encodes every record once per method (methods interleaved
 * so that drift hits all alike); the figure is the median over repetitions
 * of ns per record, in thread CPU time (wall-clock time in brackets). It also prints the share of numbers that cJSON prints
 * which do not parse back (strtod) to the same double.
 *
 * Usage: bench_encode [repetitions (default 21)] [records (default 20000)] */
#define _POSIX_C_SOURCE 200809L /* clock_gettime under -std=c11 */

#include <cjson/cJSON.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/buf.h"
#include "proto/jsonw.h"

#define NFIELDS 7
static const char *const field_names[NFIELDS] = {"timestamp", "x",     "y",   "z",
                                                 "yaw",       "pitch", "roll"};

typedef struct {
  double v[NFIELDS];
} pose;

/* Thread CPU time is the headline figure: unlike wall-clock time it does
 * not grow when other processes take turns on the CPU (a shared build
 * machine). Wall-clock medians are printed alongside. */
static double clock_ns(clockid_t id) {
  struct timespec ts;
  clock_gettime(id, &ts);
  return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}
static double cpu_ns(void) { return clock_ns(CLOCK_THREAD_CPUTIME_ID); }
static double wall_ns(void) { return clock_ns(CLOCK_MONOTONIC); }

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, size_t n) {
  qsort(v, n, sizeof *v, cmp_double);
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2.0;
}

/* A robot driving a figure-of-eight with some bumps, sampled at 60 Hz. */
static void make_trajectory(pose *p, size_t n, int as_float32) {
  for (size_t i = 0; i < n; i++) {
    double t = 3.2 + (double)i / 60.0;
    double s = 0.05 * t;
    double x = 12.0 * sin(s) + 0.3 * sin(7.1 * s);
    double y = 6.0 * sin(2.0 * s) - 0.2 * cos(5.3 * s);
    double z = 0.1 + 0.004 * sin(31.0 * s);
    double dx = 12.0 * cos(s) + 2.13 * cos(7.1 * s);
    double dy = 12.0 * cos(2.0 * s) + 1.06 * sin(5.3 * s);
    double yaw = atan2(dy, dx);
    double pitch = 0.02 * sin(13.0 * s);
    double roll = 0.015 * cos(17.0 * s);
    double v[NFIELDS] = {t, x, y, z, yaw, pitch, roll};
    for (int k = 0; k < NFIELDS; k++)
      p[i].v[k] = (as_float32 && k > 0) ? (double)(float)v[k] : v[k];
  }
}

/* ------------------------------------------------------------ encoders */

static size_t encode_morsim(morsim__buf *b, const pose *p) {
  morsim__buf_clear(b);
  morsim__jw jw;
  morsim__jw_init(&jw, b);
  morsim__jw_object_begin(&jw);
  for (int k = 0; k < NFIELDS; k++) {
    morsim__jw_key(&jw, field_names[k]);
    morsim__jw_double(&jw, p->v[k]);
  }
  morsim__jw_object_end(&jw);
  morsim__buf_putc(b, '\n');
  return b->len;
}

static size_t encode_cjson_build(const pose *p) {
  cJSON *o = cJSON_CreateObject();
  for (int k = 0; k < NFIELDS; k++) cJSON_AddNumberToObject(o, field_names[k], p->v[k]);
  char *s = cJSON_PrintUnformatted(o);
  size_t n = s ? strlen(s) : 0;
  cJSON_free(s);
  cJSON_Delete(o);
  return n;
}

static size_t encode_cjson_prebuilt(cJSON *const items[NFIELDS], cJSON *root, const pose *p) {
  for (int k = 0; k < NFIELDS; k++) cJSON_SetNumberValue(items[k], p->v[k]);
  char *s = cJSON_PrintUnformatted(root);
  size_t n = s ? strlen(s) : 0;
  cJSON_free(s);
  return n;
}

/* ------------------------------------------------------- round-tripping */

/* Parses the NFIELDS numbers of one printed record (each after a ':') and
 * counts those that are not bit-identical to the record's values. */
static int count_non_roundtrip(const char *line, const pose *p, int *parsed) {
  int bad = 0, k = 0;
  for (const char *q = strchr(line, ':'); q && k < NFIELDS; q = strchr(q, ':'), k++) {
    q++;
    while (*q == ' ') q++;
    char *end;
    double d = strtod(q, &end);
    if (end == q || memcmp(&d, &p->v[k], sizeof d) != 0) bad++;
    q = end;
  }
  *parsed = k;
  return bad + (NFIELDS - k);
}

static void cpu_name(char *out, size_t n) {
  snprintf(out, n, "unknown CPU");
  FILE *f = fopen("/proc/cpuinfo", "r");
  if (!f) return;
  char line[256];
  while (fgets(line, sizeof line, f)) {
    if (strncmp(line, "model name", 10) == 0) {
      const char *c = strchr(line, ':');
      if (c) {
        c++;
        while (*c == ' ') c++;
        snprintf(out, n, "%s", c);
        out[strcspn(out, "\n")] = '\0';
      }
      break;
    }
  }
  fclose(f);
}

int main(int argc, char **argv) {
  int reps = argc > 1 ? atoi(argv[1]) : 21;
  long nrec = argc > 2 ? atol(argv[2]) : 20000;
  if (reps < 1 || nrec < 1) {
    fprintf(stderr, "usage: %s [repetitions >= 1] [records >= 1]\n", argv[0]);
    return 2;
  }

  printf("command:");
  for (int i = 0; i < argc; i++) printf(" %s", argv[i]);
  printf("\n");
  char cpu[128];
  cpu_name(cpu, sizeof cpu);
  printf("machine: %s; compiler: %s%s; cJSON %s\n", cpu,
#ifdef __VERSION__
         "gcc/clang " __VERSION__,
#else
         "unknown",
#endif
#ifdef __OPTIMIZE__
         " (optimised)",
#else
         " (NOT optimised: figures are meaningless)",
#endif
         cJSON_Version());
  char load[64] = "?";
  FILE *lf = fopen("/proc/loadavg", "r");
  if (lf) {
    if (!fgets(load, sizeof load, lf)) snprintf(load, sizeof load, "?");
    load[strcspn(load, "\n")] = '\0';
    fclose(lf);
  }
  printf("load average at start: %s (other work on the machine inflates all figures)\n", load);
  printf("records: %ld per repetition, %d repetitions, median ns per record\n\n", nrec, reps);

  pose *recs = malloc((size_t)nrec * sizeof *recs);
  /* [method][0 = CPU, 1 = wall][repetition] */
  double *t[3][2];
  for (int m = 0; m < 3; m++)
    for (int c = 0; c < 2; c++) {
      t[m][c] = malloc((size_t)reps * sizeof(double));
      if (!t[m][c]) return 1;
    }
  if (!recs) return 1;

  morsim__buf b = MORSIM__BUF_INIT;
  cJSON *root = cJSON_CreateObject();
  cJSON *items[NFIELDS];
  for (int k = 0; k < NFIELDS; k++) items[k] = cJSON_AddNumberToObject(root, field_names[k], 0.0);

  static const char *const set_names[2] = {"doubles (trajectory as computed)",
                                           "float32-rounded (as MORSE's mathutils gives)"};
  for (int set = 0; set < 2; set++) {
    make_trajectory(recs, (size_t)nrec, set);
    size_t sum = 0;
    /* warm-up: one pass of each */
    for (long i = 0; i < nrec; i++) {
      sum += encode_morsim(&b, &recs[i]);
      sum += encode_cjson_build(&recs[i]);
      sum += encode_cjson_prebuilt(items, root, &recs[i]);
    }
    for (int r = 0; r < reps; r++) {
      for (int m = 0; m < 3; m++) {
        double c0 = cpu_ns(), w0 = wall_ns();
        if (m == 0)
          for (long i = 0; i < nrec; i++) sum += encode_morsim(&b, &recs[i]);
        else if (m == 1)
          for (long i = 0; i < nrec; i++) sum += encode_cjson_build(&recs[i]);
        else
          for (long i = 0; i < nrec; i++) sum += encode_cjson_prebuilt(items, root, &recs[i]);
        double c1 = cpu_ns(), w1 = wall_ns();
        t[m][0][r] = (c1 - c0) / (double)nrec;
        t[m][1][r] = (w1 - w0) / (double)nrec;
      }
    }
    double med[3][2];
    for (int m = 0; m < 3; m++)
      for (int c = 0; c < 2; c++) med[m][c] = median(t[m][c], (size_t)reps);
    double mm = med[0][0], mb = med[1][0], mp = med[2][0];

    /* round-trip check on the same records */
    long bad_cj = 0, bad_ms = 0, total = 0;
    int parsed;
    for (long i = 0; i < nrec; i++) {
      cJSON_SetNumberValue(items[0], 0.0);
      for (int k = 0; k < NFIELDS; k++) cJSON_SetNumberValue(items[k], recs[i].v[k]);
      char *s = cJSON_PrintUnformatted(root);
      bad_cj += s ? count_non_roundtrip(s, &recs[i], &parsed) : NFIELDS;
      cJSON_free(s);
      encode_morsim(&b, &recs[i]);
      bad_ms += count_non_roundtrip(b.data, &recs[i], &parsed);
      total += NFIELDS;
    }

    printf("== data set: %s\n", set_names[set]);
    encode_morsim(&b, &recs[nrec / 2]);
    printf("  morsim line: %s", b.data);
    {
      for (int k = 0; k < NFIELDS; k++) cJSON_SetNumberValue(items[k], recs[nrec / 2].v[k]);
      char *s = cJSON_PrintUnformatted(root);
      printf("  cJSON line:  %s\n", s ? s : "(null)");
      cJSON_free(s);
    }
    printf("  %-42s %8s %16s\n", "median ns per record", "CPU", "(wall)   ratio");
    printf("  %-42s %8.1f %9.1f\n", "morsim__jw_* (json.dumps text)", mm, med[0][1]);
    printf("  %-42s %8.1f %9.1f  %5.2fx morsim\n", "cJSON build tree + PrintUnformatted", mb,
           med[1][1], mb / mm);
    printf("  %-42s %8.1f %9.1f  %5.2fx morsim\n", "cJSON pre-built tree + PrintUnformatted", mp,
           med[2][1], mp / mm);
    printf("  numbers not round-tripping: cJSON %ld of %ld (%.2f%%), morsim %ld of %ld (%.2f%%)\n",
           bad_cj, total, 100.0 * (double)bad_cj / (double)total, bad_ms, total,
           100.0 * (double)bad_ms / (double)total);
    printf("  (checksum %zu)\n\n", sum);
  }

  cJSON_Delete(root);
  morsim__buf_free(&b);
  free(recs);
  for (int m = 0; m < 3; m++)
    for (int c = 0; c < 2; c++) free(t[m][c]);
  return 0;
}
