/* The core's random numbers and the little maths the reactive layer needs: integer only, bit-exact on every target. */
#ifndef DACPAINT_CORE_MATH_H
#define DACPAINT_CORE_MATH_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* xoshiro128**: 32-bit operations only, period 2^128 - 1; seeded from 32 bits through splitmix32. */
typedef struct {
    uint32_t s[4];
} dp_crng_t;

void dp_crng_seed(dp_crng_t *r, uint32_t seed);
uint32_t dp_crng_next(dp_crng_t *r);

/*
 * sin and cos of a turn fraction: angle = raw / 2^32 turns (so a uniform
 * 32-bit draw is a uniform angle in [0, 2π)). Result Q30. A degree-9
 * polynomial over the quarter wave: |error| <= 2e-8 (measured bound in
 * docs/fixed-point.md). Exact at multiples of π/2.
 */
int32_t dp_sin_q30(uint32_t angle);
int32_t dp_cos_q30(uint32_t angle);

/*
 * A standard normal deviate N(0, 1) in Q24, by Box-Muller from two 32-bit
 * draws: sqrt(-2 ln u1) cos(2π u2), u1 = (r1 + 1) / 2^32 in (0, 1]. ln by a
 * degree-9 polynomial on [1, 2), the square root exactly (integer). |z| <= 6.67 (the tail beyond has probability
 * 3e-11).
 */
int32_t dp_normal_q24(dp_crng_t *r);

/* floor(sqrt(x)) for a 64-bit x, by the bitwise method (no division). */
uint32_t dp_isqrt_u64(uint64_t x);

/*
 * The polar form of (x, y), Q30 each with |x|, |y| <= 1: the magnitude (Q30, truncated, saturated at 2^31 - 1)
 * and, in *turn, the angle (turns x 2^32, counter-clockwise from +x; 0 for (0, 0)). A 16-step CORDIC on the
 * values halved (no overflow): |angle error| < 2^-15 turn, |magnitude error| < 2^-14.
 */
int32_t dp_polar_q30(int32_t x_q30, int32_t y_q30, uint32_t *turn);

#ifdef __cplusplus
}
#endif

#endif
