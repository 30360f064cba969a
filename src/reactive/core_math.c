/* The core's generator, sin/cos, square root and normal deviates: integers only, const coefficients, no state. */
#include "dacpaint/core_math.h"
#include "dacpaint/fixed.h"

#include "dacpaint/assert.h"

/*
 * sin(π t / 2) = t P(t²) on t in [0, 1] and ln(1 + x) = x Q(x) on x in [0, 1): near-minimax polynomials
 * (degree 9 and 9, fitted on Chebyshev nodes), coefficients in Q30. Error of the polynomials 3.7e-9 and
 * 5.9e-9, of their fixed-point evaluation below 1e-8 (tests/test_reactive.c); P's constant term is set so
 * that P(1) is exactly 2^30, which makes sin exact at multiples of π/2. They replace two 129-point tables
 * (1 KiB of flash) at five and nine 64-bit multiplies per call (one call per exploration movement).
 */
static const int32_t sin_poly_q30[5] = {1686629678, -693597960, 85565124, -5017103, 162085};
static const int32_t ln_poly_q30[9] = {1073740993, -536836363, 357409136, -264732228, 198840421,
                                       -135324873, 72168786,   -25113379, 4108630};

#define LN2_Q30 744261118 /* ln 2, Q30 */

/*
 * round(t Σ c_k v^k / 2^30) by Horner, v, t in [0, 2^30] (Q30), every product rounded half up to Q30. The
 * partial sums of both polynomials stay below 2^31, so they are int32 (on Cortex-M0, fewer registers
 * and a smaller frame around the 64-bit multiply calls). One copy for sin and ln, even at -O2.
 */
DP_NOINLINE static int32_t horner_q30(const int32_t *c, unsigned n, int32_t v, int32_t t)
{
    int32_t acc = c[n - 1];
    for (unsigned k = n - 1; k-- > 0;)
        acc = c[k] + (int32_t)dp_asr_round_s64((int64_t)acc * v, 30);
    return (int32_t)dp_asr_round_s64((int64_t)acc * t, 30);
}

static uint32_t rotl32(uint32_t x, unsigned k)
{
    return (x << k) | (x >> (32u - k));
}

/* splitmix32 (the 32-bit variant of splitmix64's finaliser) spreads a seed over the four words. */
static uint32_t splitmix32(uint32_t *z)
{
    uint32_t x = (*z += 0x9E3779B9u);
    x = (x ^ (x >> 16)) * 0x85EBCA6Bu;
    x = (x ^ (x >> 13)) * 0xC2B2AE35u;
    return x ^ (x >> 16);
}

void dp_crng_seed(dp_crng_t *r, uint32_t seed)
{
    uint32_t z = seed;
    for (unsigned i = 0; i < 4; ++i)
        r->s[i] = splitmix32(&z);
    if ((r->s[0] | r->s[1] | r->s[2] | r->s[3]) == 0)
        r->s[0] = 1u; /* the one state xoshiro cannot leave */
}

uint32_t dp_crng_next(dp_crng_t *r)
{
    uint32_t *s = r->s;
    uint32_t result = rotl32(s[1] * 5u, 7) * 9u;
    uint32_t t = s[1] << 9;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl32(s[3], 11);
    return result;
}

/* sin over the first quarter, pos in [0, 2^30] (2^30 = π/2): pos P(pos²), Q30. */
static int32_t sin_quarter(uint32_t pos)
{
    const int32_t z = (int32_t)dp_asr_round_s64((int64_t)pos * pos, 30);
    return horner_q30(sin_poly_q30, 5, z, (int32_t)pos);
}

int32_t dp_sin_q30(uint32_t angle)
{
    uint32_t quadrant = angle >> 30, pos = angle & 0x3FFFFFFFu;
    int32_t v = (quadrant & 1u) ? sin_quarter(0x40000000u - pos) : sin_quarter(pos);
    return (quadrant & 2u) ? -v : v;
}

int32_t dp_cos_q30(uint32_t angle)
{
    return dp_sin_q30(angle + 0x40000000u);
}

uint32_t dp_isqrt_u64(uint64_t x)
{
    uint64_t root = 0, bit = (uint64_t)1 << 62;
    while (bit > x)
        bit >>= 2;
    while (bit != 0) {
        if (x >= root + bit) {
            x -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)root;
}

/*
 * -ln(n / 2^32) for n in [1, 2^32], Q24. n = m 2^e with m in [1, 2): the
 * result is (32 - e) ln 2 - ln m, ln m = x Q(x) with x = m - 1 taken to 23
 * bits (error below 1.2e-7 from that rounding, 1e-8 from the polynomial).
 */
static int64_t neg_ln_q24(uint64_t n)
{
    unsigned e = 0;
    while ((n >> (e + 1)) != 0)
        ++e;
    /* The mantissa's fraction with 23 bits: (n / 2^e - 1) * 2^23, then Q30. */
    uint32_t frac23 = e >= 23 ? (uint32_t)((n >> (e - 23)) & 0x7FFFFFu) : (uint32_t)((n << (23 - e)) & 0x7FFFFFu);
    const int32_t x = (int32_t)(frac23 << 7);
    const int32_t ln_m_q30 = horner_q30(ln_poly_q30, 9, x, x);                     /* in [0, ln 2) */
    uint64_t v_q30 = (uint64_t)(32u - e) * (uint64_t)LN2_Q30 - (uint64_t)ln_m_q30; /* >= 0: ln m < ln 2 */
    return (int64_t)((v_q30 + (1u << 5)) >> 6);
}

int32_t dp_normal_q24(dp_crng_t *r)
{
    uint64_t n = (uint64_t)dp_crng_next(r) + 1u;
    uint32_t angle = dp_crng_next(r);
    int64_t two_l_q24 = 2 * neg_ln_q24(n);                         /* -2 ln u1 <= 44.4 */
    uint32_t radius_q24 = dp_isqrt_u64((uint64_t)two_l_q24 << 24); /* sqrt in Q24: sqrt(x 2^24 2^24) */
    return (int32_t)dp_asr_round_s64((int64_t)radius_q24 * dp_cos_q30(angle), 30);
}

/* atan(2^-i) in turns x 2^32, rounded to nearest: the CORDIC's rotation angles. */
static const uint32_t cordic_turn[16] = {536870912u, 316933406u, 167458907u, 85004756u, 42667331u, 21354465u,
                                         10679838u,  5340245u,   2670163u,   1335087u,  667544u,   333772u,
                                         166886u,    83443u,     41722u,     20861u};

/* floor(v / 2^s) for a signed v: biased into unsigned range, shifted, unbiased (defined arithmetic). */
static int32_t asr32(int32_t v, unsigned s)
{
    return (int32_t)((((uint32_t)v ^ 0x80000000u) >> s) - (0x80000000u >> s));
}

int32_t dp_polar_q30(int32_t x_q30, int32_t y_q30, uint32_t *turn)
{
    /* Halved (Q29), so that x K <= 2^29 sqrt(2) 1.65 < 2^31. */
    int32_t x = asr32(x_q30, 1), y = asr32(y_q30, 1);
    uint32_t ang = 0;
    if (x == 0 && y == 0) {
        *turn = 0;
        return 0;
    }
    if (x < 0) {
        x = -x;
        y = -y;
        ang = 0x80000000u;
    }
    for (unsigned i = 0; i < 16; ++i) {
        const int32_t dx = asr32(y, i), dy = asr32(x, i);
        if (y > 0) {
            x += dx;
            y -= dy;
            ang += cordic_turn[i];
        } else {
            x -= dx;
            y += dy;
            ang -= cordic_turn[i];
        }
    }
    *turn = ang;
    /* x = K |v| / 2: |v| = x 2 / K, with 2^16 / K = 39797 (rounded), truncated. */
    const uint64_t m = ((uint64_t)(uint32_t)x * 39797u) >> 15;
    return m > 0x7fffffffu ? 0x7fffffff : (int32_t)m;
}
