/*
 * A small, fast, reproducible random generator (xoshiro256**, seeded with
 * splitmix64), one per component: seeded from the world's seed and the
 * component's name, so adding a component never changes another one's
 * noise, and the same scene and seed give the same numbers on every run
 * and every machine.
 */
#ifndef MORSIM_CORE_RNG_H
#define MORSIM_CORE_RNG_H

#include <math.h>
#include <stdint.h>

typedef struct morsim__rng {
  uint64_t s[4];
  double spare; /* the second normal deviate of a pair */
  int has_spare;
} morsim__rng;

static inline uint64_t morsim__splitmix64(uint64_t *x) {
  uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/* FNV-1a of a name: the per-component part of the seed. */
static inline uint64_t morsim__name_hash64(const char *name) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (const unsigned char *p = (const unsigned char *)name; *p; p++) h = (h ^ *p) * 0x100000001b3ull;
  return h;
}

static inline void morsim__rng_seed(morsim__rng *r, uint64_t world_seed, const char *name) {
  uint64_t x = world_seed ^ morsim__name_hash64(name);
  for (int i = 0; i < 4; i++) r->s[i] = morsim__splitmix64(&x);
  r->has_spare = 0;
}

static inline uint64_t morsim__rng_next(morsim__rng *r) {
  uint64_t *s = r->s;
  uint64_t v = s[1] * 5;
  uint64_t result = ((v << 7) | (v >> 57)) * 9;
  uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = (s[3] << 45) | (s[3] >> 19);
  return result;
}

/* Uniform in [0, 1). */
static inline double morsim__rng_uniform(morsim__rng *r) {
  return (double)(morsim__rng_next(r) >> 11) * 0x1.0p-53;
}

/* Normal with mean 0 and standard deviation `sigma` (Marsaglia's polar
 * method: no table, exact in distribution). */
static inline double morsim__rng_gauss(morsim__rng *r, double sigma) {
  if (r->has_spare) {
    r->has_spare = 0;
    return r->spare * sigma;
  }
  double u, v, q;
  do {
    u = 2.0 * morsim__rng_uniform(r) - 1.0;
    v = 2.0 * morsim__rng_uniform(r) - 1.0;
    q = u * u + v * v;
  } while (q >= 1.0 || q == 0.0);
  double f = sqrt(-2.0 * log(q) / q);
  r->spare = v * f;
  r->has_spare = 1;
  return u * f * sigma;
}

#endif
