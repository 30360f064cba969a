/* The forearm skin's decoder: module sums, the pressure moment about the grasp's centre, its angle and strength. */
#include "dacpaint/skin.h"

#include "dacpaint/assert.h"
#include "skin_modules.h"

/* atan(2^-i) in turns x 2^32, rounded to nearest: the CORDIC's rotation angles. */
static const uint32_t atan_turn[16] = {536870912u, 316933406u, 167458907u, 85004756u, 42667331u, 21354465u,
                                       10679838u,  5340245u,   2670163u,   1335087u,  667544u,   333772u,
                                       166886u,    83443u,     41722u,     20861u};
#define CORDIC_STEPS 16
#define CORDIC_INV_GAIN_U16 39797u       /* 2^16 / Π sqrt(1 + 2^-2i), i < 16, rounded */
#define CORDIC_LIMIT ((uint64_t)1 << 29) /* inputs below this: x grows by at most 1.65, stays below 2^31 */

dp_status_t dp_skin_config_check(const dp_skin_config_t *cfg)
{
    DP_ASSERT(cfg);
    if (cfg->active_min < 1 || cfg->active_min > 2550 || cfg->us_gain_q30 < 1 || cfg->conf_min_q15 < 0 ||
        cfg->conf_min_q15 > 32767 || cfg->modules_min < 1 || cfg->modules_min > DP_SKIN_N_MODULES)
        return DP_E_RANGE;
    return DP_OK;
}

/* The number of significant bits of v (0 for 0): CLZ where the target has it (M3/M4/M7; a libgcc routine on
 * M0+ and RV32IMAC), the same value everywhere. */
static inline unsigned bit_length32(uint32_t v)
{
    return v ? 32u - (unsigned)__builtin_clz(v) : 0u;
}

static inline unsigned bit_length64(uint64_t v)
{
    const uint32_t hi = (uint32_t)(v >> 32);
    return hi ? 32u + bit_length32(hi) : bit_length32((uint32_t)v);
}

/* |v| >> s with v's sign: truncation toward zero, the same on both signs. */
static inline int32_t scale_down(int64_t v, unsigned s)
{
    const uint64_t m = (uint64_t)(v < 0 ? -v : v) >> s;
    return v < 0 ? -(int32_t)m : (int32_t)m;
}

void dp_skin_decode(const dp_skin_config_t *cfg, const dp_skin_frame_t *frame, uint32_t forearm_turn,
                    dp_skin_out_t *out)
{
    DP_ASSERT(cfg && frame && out);
    dp_skin_sums_t sums;
    dp_skin_modules(cfg->active_min, frame, &sums);
    const uint32_t n = sums.n, t = sums.t;
    const int32_t va = sums.va, vl = sums.vl, sva = sums.sva, svl = sums.svl;
    out->n_active = (uint8_t)n;
    if (n == 0) {
        out->us_q30 = 0;
        out->dir_turn = 0;
        out->conf_q15 = 0;
        out->confident = 0;
        return;
    }
    const uint64_t us = (uint64_t)t * cfg->us_gain_q30;
    out->us_q30 = us >= (uint64_t)1 << 30 ? (int32_t)1 << 30 : (int32_t)us;

    /* The moment about the touched modules' centre, n Σ S v - T Σ v, negated: the push points away from it. */
    const int64_t ma = (int64_t)t * va - (int64_t)n * sva;
    const int64_t ml = (int64_t)t * vl - (int64_t)n * svl;
    /* Into [2^28, 2^29) (the OR of both: the larger in [2^27, 2^29)) for the CORDIC's resolution: down by sh
     * (truncating toward zero) or up by up (exact). */
    const uint64_t big = (uint64_t)(ma < 0 ? -ma : ma) | (uint64_t)(ml < 0 ? -ml : ml);
    const unsigned bits = bit_length64(big); /* the prescaled magnitude has 29 bits */
    const unsigned sh = bits > 29u ? bits - 29u : 0u, up = big != 0 && bits < 29u ? 29u - bits : 0u;
    int32_t x = scale_down(ma * ((int64_t)1 << up), sh), y = scale_down(ml * ((int64_t)1 << up), sh);
    uint32_t ang = 0;
    if (x < 0) { /* into the right half-plane: a half turn */
        x = -x;
        y = -y;
        ang = 0x80000000u;
    }
    /* x >= 0 throughout (it only grows), so its shift is a plain one; y's floor(y / 2^i) is y >> i for y > 0 and
       -ceil(-y / 2^i) for y <= 0 (|y| < 2^31): the floor the rotation is defined with, no shift of a negative. */
#pragma GCC unroll 16
    for (unsigned i = 0; i < CORDIC_STEPS; ++i) {
        const uint32_t ux = (uint32_t)x;
        if (y > 0) {
            x += (int32_t)((uint32_t)y >> i);
            y -= (int32_t)(ux >> i);
            ang += atan_turn[i];
        } else {
            x += (int32_t)(((uint32_t)-y + ((1u << i) - 1u)) >> i);
            y += (int32_t)(ux >> i);
            ang -= atan_turn[i];
        }
    }
    out->dir_turn = (ma == 0 && ml == 0) ? 0 : forearm_turn + ang;

    /* conf = |moment| / (n T) in Q15 from Q12 vectors: |m| 2^3 / (n T), with x = K |m| 2^(up - sh). */
    const uint64_t mag = ((uint64_t)(uint32_t)x * CORDIC_INV_GAIN_U16) >> 16;
    const uint64_t num = sh + 3u >= up ? mag << (sh + 3u - up) : mag >> (up - sh - 3u);
    /* n T <= 24 x 61200 < 2^21: both truncated by the same shift so that den 2^15 fits 32 bits (den >= 2^15 then,
       so the relative error stays below 2^-15: at most 1 LSB of the result). */
    const uint32_t den_full = n * t;
    const unsigned dbits = bit_length32(den_full), dsh = dbits > 16u ? dbits - 16u : 0u;
    const uint32_t den = den_full >> dsh;
    const uint64_t num_s = num >> dsh;
    uint32_t q = 0;
    if (num_s >= (uint64_t)den << 15) {
        q = 32767;
    } else {
        uint32_t r = (uint32_t)num_s; /* < den 2^15 <= 2^31 */
#pragma GCC unroll 15
        for (int b = 14; b >= 0; --b) {
            if (r >= den << b) {
                r -= den << b;
                q |= 1u << b;
            }
        }
    }
    out->conf_q15 = (int32_t)q;
    out->confident = (uint8_t)(out->conf_q15 >= cfg->conf_min_q15 && n >= cfg->modules_min);
}
