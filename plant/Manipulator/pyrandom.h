/* pyrandom.h: CPython's random.Random in C, as far as the plant's measurement noise uses it:
   seeding with a whole number (random.Random(int(seed))), random() and gauss().

   A port of Modules/_randommodule.c (MT19937, init_by_array, genrand_res53) and of
   Lib/random.py's Random.gauss (Box-Muller with its cached second value), so that the
   C plant draws exactly the numbers the Python plant draws. State: a plain struct without
   pointers (an FMU state is a copy of it). */
#ifndef FXSMC_PYRANDOM_H
#define FXSMC_PYRANDOM_H

#include <stdint.h>

#define FX_MT_N 624

typedef struct {
    uint32_t mt[FX_MT_N];
    int index;                  /* next word of mt to temper (N: regenerate first) */
    int has_gauss_next;         /* Random.gauss_next is not None */
    double gauss_next;
} FxPyRandom;

/* random.Random(seed) for a whole number 0 <= seed < 2**32 (Random.seed: init_by_array
   with the 32-bit words of abs(seed), [0] for 0; gauss_next = None). */
void fx_pyrandom_seed(FxPyRandom *r, uint32_t seed);

/* Random.random(): a 53-bit double in [0, 1) from two 32-bit draws. */
double fx_pyrandom_random(FxPyRandom *r);

/* Random.gauss(mu, sigma). */
double fx_pyrandom_gauss(FxPyRandom *r, double mu, double sigma);

#endif
