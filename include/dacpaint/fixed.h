/* Fixed-point helpers of the controller core: formats, saturation and rounding by defined arithmetic. */
#ifndef DACPAINT_FIXED_H
#define DACPAINT_FIXED_H

#include <stdint.h>

/*
 * Formats (see docs/fixed-point.md):
 *   _q30  int32_t, value = raw / 2^30, range [-2, 2), LSB 9.3e-10. Signals: p, u, CR, US, e, h.
 *   _q28  int32_t, value = raw / 2^28, range [-8, 8), LSB 3.7e-9. Weights.
 *   _q31  int32_t, value = raw / 2^31, range [-1, 1), LSB 4.7e-10. Learning gains (eta, eta*e).
 *   _u16  uint16_t coefficient, value = raw / 2^16, range [0, 1). Filter gains (1 - a).
 *   _q24  int32_t length, value = raw / 2^24 m, range [-128, 128) m, LSB 0.06 um. Positions, distances.
 *
 * Rounding: every helper that drops bits says whether it truncates (floor) or
 * rounds half up (floor(x + 1/2)). No right shift of a negative number is
 * left to the implementation: negative operands are biased into unsigned
 * range, shifted there, and the bias removed.
 */

#define DP_Q30_ONE ((int32_t)1 << 30)
#define DP_Q28_ONE ((int32_t)1 << 28)
#define DP_Q24_ONE ((int32_t)1 << 24)

/* Saturating 32-bit add: a + b clamped to [INT32_MIN, INT32_MAX]; *sat is incremented on a clamp. */
static inline int32_t dp_add_sat_s32(int32_t a, int32_t b, uint32_t *sat)
{
    int64_t s = (int64_t)a + (int64_t)b;
    if (s > INT32_MAX) {
        ++*sat;
        return INT32_MAX;
    }
    if (s < INT32_MIN) {
        ++*sat;
        return INT32_MIN;
    }
    return (int32_t)s;
}

/* Clamp x to [lo, hi] (lo <= hi); *sat is incremented when x was outside. */
static inline int32_t dp_clamp_s32(int64_t x, int32_t lo, int32_t hi, uint32_t *sat)
{
    if (x < lo) {
        ++*sat;
        return lo;
    }
    if (x > hi) {
        ++*sat;
        return hi;
    }
    return (int32_t)x;
}

/* floor(x / 2^s) for signed 64-bit x with |x| < 2^62 and 0 < s < 62, by biasing into unsigned range. */
static inline int64_t dp_asr_floor_s64(int64_t x, unsigned s)
{
    const uint64_t bias = (uint64_t)1 << 62; /* a multiple of 2^s, so the floor is unchanged */
    return (int64_t)(((uint64_t)x + bias) >> s) - (int64_t)(bias >> s);
}

/* Round half up: floor(x / 2^s + 1/2), |x| < 2^61, 0 < s < 61. */
static inline int64_t dp_asr_round_s64(int64_t x, unsigned s)
{
    return dp_asr_floor_s64(x + ((int64_t)1 << (s - 1)), s);
}

/*
 * floor(x * c / 2^16) for x < 2^32 and a 16-bit coefficient c, exact. Two
 * implementations with the same result: one 32 x 32 -> 64 multiply (one
 * instruction on Cortex-M3/M4/M7, two on RV32IM, one on x86-64), and two
 * 16 x 16 multiplies for cores whose 64-bit multiply is a library call
 * (Cortex-M0/M0+: __aeabi_lmul, ~40 instructions). dp_mulhi_u32_u16 is the
 * one for the target; the tests hold both to a 64-bit reference.
 */
static inline uint32_t dp_mulhi_u32_u16_wide(uint32_t x, uint16_t c)
{
    /* The high word of x (c 2^16): UMULL's high register, RV32 MULHU; no 64-bit shift. */
    return (uint32_t)(((uint64_t)x * ((uint32_t)c << 16)) >> 32);
}

static inline uint32_t dp_mulhi_u32_u16_split(uint32_t x, uint16_t c)
{
    return (x >> 16) * (uint32_t)c + (((x & 0xFFFFu) * (uint32_t)c) >> 16);
}

#if defined(__ARM_ARCH_6M__) || defined(__ARM_ARCH_8M_BASE__)
#define DP_MUL64_IS_CALL 1 /* ARMv6-M / ARMv8-M baseline: no long multiply instruction */
#else
#define DP_MUL64_IS_CALL 0
#endif

static inline uint32_t dp_mulhi_u32_u16(uint32_t x, uint16_t c)
{
    return DP_MUL64_IS_CALL ? dp_mulhi_u32_u16_split(x, c) : dp_mulhi_u32_u16_wide(x, c);
}

/*
 * Saturating Q30 multiply: round_half_up(a * b / 2^30), clamped to int32.
 * Scaling: Q30 x Q30 -> Q60 in 64 bits (exact, |a b| <= 2^62) -> Q30.
 */
static inline int32_t dp_mul_q30_sat(int32_t a, int32_t b, uint32_t *sat)
{
    int64_t p = (int64_t)a * (int64_t)b;
    if (p >= ((int64_t)1 << 61) || p <= -((int64_t)1 << 61)) { /* |result| >= 2^31: saturates */
        ++*sat;
        return p > 0 ? INT32_MAX : INT32_MIN;
    }
    return dp_clamp_s32(dp_asr_round_s64(p, 30), INT32_MIN, INT32_MAX, sat);
}

#endif
