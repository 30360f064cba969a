/* The cerebellum tests' random input (CS bits and US), shared with study/fixed_budget.c: the same stream in both. */
#ifndef DP_TEST_CEREB_INPUT_H
#define DP_TEST_CEREB_INPUT_H

#include <stdint.h>

#include "xorshift32.h"

/* A uniform draw in [0, 1) from the top 24 bits of the next state. */
static inline double dp_test_unif(uint32_t *s)
{
    return (dp_xorshift32(s) >> 8) / 16777216.0;
}

/* Random input: CS bits flip with probability 0.05 each, US is 0 or a held random level. */
static inline void dp_test_input_random(uint32_t *s, uint8_t *cs, double *us)
{
    for (int i = 0; i < 5; ++i)
        if (dp_test_unif(s) < 0.05)
            *cs = (uint8_t)(*cs ^ (1u << i));
    if (dp_test_unif(s) < 0.03)
        *us = dp_test_unif(s) < 0.5 ? 0.0 : dp_test_unif(s);
}

#endif
