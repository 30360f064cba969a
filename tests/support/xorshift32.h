/* The tests' and firmware's one reproducible PRNG (Marsaglia's xorshift32, shifts 13, 17, 5): no libc rand(). */
#ifndef DP_TEST_XORSHIFT32_H
#define DP_TEST_XORSHIFT32_H

#include <stdint.h>

/* Advances *s (never 0) and returns the new state. */
static inline uint32_t dp_xorshift32(uint32_t *s)
{
    uint32_t x = *s;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return *s = x;
}

#endif
