/* Fixed-point helpers of the controller core: formats, saturation and rounding by defined arithmetic. */
#ifndef DACPAINT_FIXED_H
#define DACPAINT_FIXED_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Formats (see docs/fixed-point.md):
 *   _q30  int32_t, value = raw / 2^30, range [-2, 2), LSB 9.3e-10. Signals: p, u, CR, US, e, h.
 *   _q28  int32_t, value = raw / 2^28, range [-8, 8), LSB 3.7e-9. Weights.
 *   _q31  int32_t, value = raw / 2^31, range [-1, 1), LSB 4.7e-10. Learning gains (eta, eta*e).
 *   _q29  int32_t, value = raw / 2^29, range [-4, 4), LSB 1.9e-9. The bases' second filter stage.
 *   The filter gains (1 - a) are Q31 too (issue #22: U16 gains were the model's largest error).
 *   _q24  int32_t length, value = raw / 2^24 m, range [-128, 128) m, LSB 0.06 um. Positions, distances.
 *
 * Rounding: every helper that drops bits says whether it truncates (floor) or
 * rounds half up (floor(x + 1/2)). No right shift of a negative number is
 * left to the implementation: negative operands are biased into unsigned
 * range, shifted there, and the bias removed.
 */

/* Inlining where code size or a constant operand depends on it (the core's own hints; nothing else uses them). */
#if defined(__GNUC__)
#define DP_ALWAYS_INLINE inline __attribute__((always_inline))
#define DP_NOINLINE __attribute__((noinline))
#else
#define DP_ALWAYS_INLINE inline
#define DP_NOINLINE
#endif

#define DP_Q30_ONE ((int32_t)1 << 30)
#define DP_Q28_ONE ((int32_t)1 << 28)
#define DP_Q24_ONE ((int32_t)1 << 24)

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

/*
 * floor(x / 2^s) for signed 64-bit x with |x| < 2^62 and 0 < s < 62: the exact division of x - (x mod 2^s),
 * defined C that compilers turn into an arithmetic shift. Always inlined, so that s is the caller's
 * constant: a division by a variable would be a library call (the cross check refuses one in the core).
 */
static DP_ALWAYS_INLINE int64_t dp_asr_floor_s64(int64_t x, unsigned s)
{
    const int64_t d = (int64_t)1 << s;
    return (x - (x & (d - 1))) / d;
}

/* Round half up: floor(x / 2^s + 1/2), |x| < 2^61, 0 < s < 61. */
static DP_ALWAYS_INLINE int64_t dp_asr_round_s64(int64_t x, unsigned s)
{
    return dp_asr_floor_s64(x + ((int64_t)1 << (s - 1)), s);
}

/* Cores whose 32 x 32 -> 64 multiply is a library call (__aeabi_lmul, ~40 instructions on Cortex-M0/M0+). */
#if defined(__ARM_ARCH_6M__) || defined(__ARM_ARCH_8M_BASE__)
#define DP_MUL64_IS_CALL 1 /* ARMv6-M / ARMv8-M baseline: no long multiply instruction */
#else
#define DP_MUL64_IS_CALL 0
#endif

/*
 * The product of the cerebellum's bases loop, named after the Cortex-M4/M7
 * DSP instruction it is (src/cereb/armv7m/cereb_bases_dsp.c uses the
 * instruction, every other build this C, bit for bit the same):
 *
 *   dp_smmulr_s32(a, b) = floor(a b / 2^32 + 1/2)   (SMMULR, SMMLAR: the filter stages and the weight update,
 *                                                    both rounded half up)
 *
 * Floors are exact divisions of a multiple of the divisor, (x - (x mod 2^s)) / 2^s:
 * defined C (no shift of a negative number), which compilers turn into one arithmetic
 * shift. It has a wide form (one 64-bit product: Cortex-M3, RV32IM, x86-64) and a
 * split form from 32-bit products for cores whose 64-bit multiply is a library call
 * (Cortex-M0/M0+, DP_MUL64_IS_CALL), exact over the operands the loop gives it;
 * tests/test_fixed.c holds both to a 128-bit reference.
 */
static inline int32_t dp_floor16_s32(int32_t v)
{
    return (v - (int32_t)((uint32_t)v & 0xFFFFu)) / 65536;
}

static inline int32_t dp_smmulr_s32_wide(int32_t a, int32_t b)
{
    const int64_t x = (int64_t)a * b + ((int64_t)1 << 31); /* |a b| <= 2^62: no overflow */
    return (int32_t)((x - (x & 0xFFFFFFFF)) / ((int64_t)1 << 32));
}

/*
 * The split form for 0 <= b < 2^31 (a Q31 filter gain, or p_{k-D} < 2^29), a = 2^16 ah + al, b = 2^16 bh + bl:
 * a b + 2^31 = 2^32 ah bh + 2^16 (ah bl + al bh + floor(al bl / 2^16) + 2^15) + (al bl mod 2^16), so the
 * result is ah bh + floor(M / 2^16) with M = S + U, S = ah bl (|S| < 2^31) and U = al bh + floor(al bl /
 * 2^16) + 2^15 (0 <= U < 2^31 + 2^16): floor(M / 2^16) = floor(S / 2^16) + floor((U + S mod 2^16) / 2^16),
 * where U + S mod 2^16 < 2^31 + 2^17 fits a uint32. Four 16 x 16 products.
 */
static inline int32_t dp_smmulr_s32_split(int32_t a, int32_t b)
{
    const int32_t ah = dp_floor16_s32(a), bh = (int32_t)((uint32_t)b >> 16);
    const uint32_t al = (uint32_t)a & 0xFFFFu, bl = (uint32_t)b & 0xFFFFu;
    const int32_t s = ah * (int32_t)bl;
    const uint32_t u = al * (uint32_t)bh + ((al * bl) >> 16) + 0x8000u + ((uint32_t)s & 0xFFFFu);
    return ah * bh + dp_floor16_s32(s) + (int32_t)(u >> 16);
}

/* Exact for every a; the split form needs 0 <= b < 2^31. */
static inline int32_t dp_smmulr_s32(int32_t a, int32_t b)
{
    return DP_MUL64_IS_CALL ? dp_smmulr_s32_split(a, b) : dp_smmulr_s32_wide(a, b);
}

#ifdef __cplusplus
}
#endif

#endif
