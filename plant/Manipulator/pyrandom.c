/* pyrandom.c: see pyrandom.h. Each function names the CPython code it ports. */
#include "pyrandom.h"

#include <math.h>

/* libm as CPython calls it (math.sin, cos, log): through read-only volatile pointers, so
   that no compiler folds or replaces the calls (see fmu_src/controller/model.c). sqrt is
   correctly rounded everywhere and is called directly. */
static double (*volatile const libm_sin)(double) = sin;
static double (*volatile const libm_cos)(double) = cos;
static double (*volatile const libm_log)(double) = log;

#define MATRIX_A 0x9908b0dfU
#define UPPER_MASK 0x80000000U
#define LOWER_MASK 0x7fffffffU

/* init_genrand */
static void init_genrand(FxPyRandom *r, uint32_t s)
{
    int mti;
    r->mt[0] = s;
    for (mti = 1; mti < FX_MT_N; mti++)
        r->mt[mti] = 1812433253U * (r->mt[mti - 1] ^ (r->mt[mti - 1] >> 30)) + (uint32_t)mti;
    r->index = FX_MT_N;
}

/* init_by_array */
static void init_by_array(FxPyRandom *r, const uint32_t *key, int key_length)
{
    int i = 1, j = 0, k;
    uint32_t *mt = r->mt;
    init_genrand(r, 19650218U);
    for (k = FX_MT_N > key_length ? FX_MT_N : key_length; k; k--) {
        mt[i] = (mt[i] ^ ((mt[i - 1] ^ (mt[i - 1] >> 30)) * 1664525U)) + key[j] + (uint32_t)j;
        i++;
        j++;
        if (i >= FX_MT_N) { mt[0] = mt[FX_MT_N - 1]; i = 1; }
        if (j >= key_length) j = 0;
    }
    for (k = FX_MT_N - 1; k; k--) {
        mt[i] = (mt[i] ^ ((mt[i - 1] ^ (mt[i - 1] >> 30)) * 1566083941U)) - (uint32_t)i;
        i++;
        if (i >= FX_MT_N) { mt[0] = mt[FX_MT_N - 1]; i = 1; }
    }
    mt[0] = 0x80000000U;        /* MSB is 1, assuring a non-zero initial array */
}

/* genrand_uint32 */
static uint32_t genrand_uint32(FxPyRandom *r)
{
    static const uint32_t mag01[2] = {0x0U, MATRIX_A};
    uint32_t y, *mt = r->mt;
    int kk;
    if (r->index >= FX_MT_N) {
        for (kk = 0; kk < FX_MT_N - 397; kk++) {
            y = (mt[kk] & UPPER_MASK) | (mt[kk + 1] & LOWER_MASK);
            mt[kk] = mt[kk + 397] ^ (y >> 1) ^ mag01[y & 0x1U];
        }
        for (; kk < FX_MT_N - 1; kk++) {
            y = (mt[kk] & UPPER_MASK) | (mt[kk + 1] & LOWER_MASK);
            mt[kk] = mt[kk + (397 - FX_MT_N)] ^ (y >> 1) ^ mag01[y & 0x1U];
        }
        y = (mt[FX_MT_N - 1] & UPPER_MASK) | (mt[0] & LOWER_MASK);
        mt[FX_MT_N - 1] = mt[396] ^ (y >> 1) ^ mag01[y & 0x1U];
        r->index = 0;
    }
    y = mt[r->index++];
    y ^= (y >> 11);
    y ^= (y << 7) & 0x9d2c5680U;
    y ^= (y << 15) & 0xefc60000U;
    y ^= (y >> 18);
    return y;
}

/* random_seed_impl for an int: the 32-bit words of abs(n), least significant first. A seed
   below 2**32 is one word (0 too: CPython passes the key [0]). */
void fx_pyrandom_seed(FxPyRandom *r, uint32_t seed)
{
    uint32_t key[1];
    key[0] = seed;
    init_by_array(r, key, 1);
    r->has_gauss_next = 0;
    r->gauss_next = 0.0;
}

/* _random_Random_random_impl (genrand_res53) */
double fx_pyrandom_random(FxPyRandom *r)
{
    uint32_t a = genrand_uint32(r) >> 5, b = genrand_uint32(r) >> 6;
    return ((double)a * 67108864.0 + (double)b) * (1.0 / 9007199254740992.0);
}

/* Random.gauss: z is the cached value or cos(2 pi x) sqrt(-2 log(1 - y)), and the sine
   partner is cached; returns mu + z*sigma. TWOPI = 2.0*pi as random.py computes it. */
double fx_pyrandom_gauss(FxPyRandom *r, double mu, double sigma)
{
    static const double TWOPI = 2.0 * 3.141592653589793;
    double z, x2pi, g2rad;
    if (r->has_gauss_next) {
        z = r->gauss_next;
        r->has_gauss_next = 0;
    } else {
        x2pi = fx_pyrandom_random(r) * TWOPI;
        g2rad = sqrt(-2.0 * libm_log(1.0 - fx_pyrandom_random(r)));
        z = libm_cos(x2pi) * g2rad;
        r->gauss_next = libm_sin(x2pi) * g2rad;
        r->has_gauss_next = 1;
    }
    return mu + z * sigma;
}
