/* PCG32 generator with uniform and Box-Muller normal draws, for the host simulation. */
#include "dacpaint/rng.h"

#include <math.h>

#define DP_PCG_MULT 6364136223846793005ull
#define DP_TWO_PI 6.283185307179586476925287

void dp_rng_seed(dp_rng_t *r, uint32_t seed, uint32_t stream)
{
    /* The reference pcg32_srandom_r sequence: state 0, advance, add the seed, advance. */
    r->state = 0u;
    r->inc = ((uint64_t)stream << 1u) | 1u;
    (void)dp_rng_u32(r);
    r->state += (uint64_t)seed;
    (void)dp_rng_u32(r);
    r->has_spare = 0;
    r->spare = 0.0;
}

uint32_t dp_rng_u32(dp_rng_t *r)
{
    uint64_t old = r->state;
    r->state = old * DP_PCG_MULT + r->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
}

double dp_rng_uniform(dp_rng_t *r)
{
    uint64_t hi = dp_rng_u32(r) >> 5u;                              /* 27 bits */
    uint64_t lo = dp_rng_u32(r) >> 6u;                              /* 26 bits */
    return (double)((hi << 26u) | lo) * (1.0 / 9007199254740992.0); /* 2^-53 */
}

double dp_rng_normal(dp_rng_t *r)
{
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    /* u1 in (0, 1] so that log never sees 0. */
    double u1 = 1.0 - dp_rng_uniform(r);
    double u2 = dp_rng_uniform(r);
    double rad = sqrt(-2.0 * log(u1));
    double ang = DP_TWO_PI * u2;
    r->spare = rad * sin(ang);
    r->has_spare = 1;
    return rad * cos(ang);
}

double dp_rng_gauss(dp_rng_t *r, double mean, double std)
{
    return mean + std * dp_rng_normal(r);
}
