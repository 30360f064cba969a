/* Sampled sweeps: unit-cube points by Latin hypercube, plain random or Sobol, from the spec's seed, and their values.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/num.h"
#include "dacpaint/rng.h"
#include "sweep_internal.h"

/* The sweep's own PCG32 stream: a seed gives the same points here as on any other machine (integer arithmetic). */
#define SAMPLE_STREAM 0x53574550u /* "SWEP" */

#define SOBOL_BITS 32
#define SOBOL_MAX_DEGREE 6 /* of the primitive polynomials of dimensions 2..16 */

/*
 * Sobol direction numbers of dimensions 2..16 (dimension 1 is van der Corput): degree s, coefficients a,
 * initial m_1..m_s, as published by S. Joe and F. Y. Kuo, "Constructing Sobol sequences with better
 * two-dimensional projections", SIAM J. Sci. Comput. 30 (2008) 2635-2654, file new-joe-kuo-6.21201.
 */
static const struct {
    unsigned s, a;
    unsigned m[SOBOL_MAX_DEGREE];
} joe_kuo[DP_SWEEP_MAX_RANGES - 1] = {
    {1, 0, {1}},
    {2, 1, {1, 3}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},
    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
    {5, 11, {1, 1, 5, 1, 1}},
    {5, 13, {1, 1, 1, 3, 11}},
    {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}},
    {6, 13, {1, 1, 1, 15, 21, 21}},
    {6, 16, {1, 3, 1, 13, 27, 49}},
};

/* Direction numbers v[k] (k = 0..31, bit 31-k set first) of dimension d (0-based), Bratley and Fox's recurrence. */
static void sobol_directions(size_t d, uint32_t v[SOBOL_BITS])
{
    if (d == 0) {
        for (unsigned k = 0; k < SOBOL_BITS; k++)
            v[k] = 1u << (SOBOL_BITS - 1 - k);
        return;
    }
    unsigned s = joe_kuo[d - 1].s, a = joe_kuo[d - 1].a;
    for (unsigned k = 0; k < s && k < SOBOL_MAX_DEGREE; k++)
        v[k] = (uint32_t)joe_kuo[d - 1].m[k] << (SOBOL_BITS - 1 - k);
    for (unsigned k = s; k < SOBOL_BITS; k++) {
        uint32_t x = v[k - s] ^ (v[k - s] >> s);
        for (unsigned j = 1; j < s; j++)
            if ((a >> (s - 1 - j)) & 1u)
                x ^= v[k - j];
        v[k] = x;
    }
}

/* A uniform integer in [0, n) without modulo bias. */
static uint32_t below(dp_rng_t *r, uint32_t n)
{
    uint32_t limit = UINT32_MAX - UINT32_MAX % n;
    uint32_t x;
    do
        x = dp_rng_u32(r);
    while (x >= limit);
    return x % n;
}

int dp_sweep_unit_points(dp_sweep_method_t method, size_t n, size_t dims, uint32_t seed, double *u)
{
    if (n == 0 || dims == 0 || dims > DP_SWEEP_MAX_RANGES || n > DP_SWEEP_MAX_POINTS)
        return -1;
    dp_rng_t r;
    dp_rng_seed(&r, seed, SAMPLE_STREAM);
    if (method == DP_SWEEP_RANDOM) {
        for (size_t p = 0; p < n; p++)
            for (size_t d = 0; d < dims; d++)
                u[p * dims + d] = dp_rng_uniform(&r);
        return 0;
    }
    if (method == DP_SWEEP_LHS) {
        /* Per dimension a random permutation of the n strata (Fisher-Yates), a uniform place inside each. */
        uint32_t *perm = malloc(n * sizeof *perm);
        if (!perm)
            return -1;
        for (size_t d = 0; d < dims; d++) {
            for (size_t p = 0; p < n; p++)
                perm[p] = (uint32_t)p;
            for (size_t p = n; p-- > 1;) {
                uint32_t j = below(&r, (uint32_t)(p + 1)), t = perm[p];
                perm[p] = perm[j];
                perm[j] = t;
            }
            for (size_t p = 0; p < n; p++)
                u[p * dims + d] = ((double)perm[p] + dp_rng_uniform(&r)) / (double)n;
        }
        free(perm);
        return 0;
    }
    if (method == DP_SWEEP_SOBOL) {
        /*
         * Gray-code order from index 0, each dimension XOR-ed with a random 32-bit shift (a digital shift:
         * every 2^k consecutive points from the start still fall one in each of 2^k equal intervals
         * per dimension, and the seed picks the shift).
         */
        for (size_t d = 0; d < dims; d++) {
            uint32_t v[SOBOL_BITS], x = dp_rng_u32(&r);
            sobol_directions(d, v);
            for (size_t p = 0; p < n; p++) {
                u[p * dims + d] = (double)x / 4294967296.0;
                unsigned c = 0; /* the lowest zero bit of p */
                while ((p >> c) & 1u)
                    c++;
                x ^= v[c];
            }
        }
        return 0;
    }
    return -1;
}

/*
 * The value of a range at unit coordinate t in [0, 1), as text: linear lo + t (hi - lo) or, with log,
 * lo (hi/lo)^t; an integer or boolean key takes the integer of the cell t falls in among round(lo)..round(hi)
 * (each equally likely; log: cells equal in log). Reals are written with 6 significant digits, so that the
 * last bits of exp/log (libm, not the same everywhere) never show; a value rounded out of the range is the bound.
 */
void dp_sweep_range_value(const dp_sweep_range_t *rg, double t, char *buf, size_t cap)
{
    if (rg->kind == DP_CONFIG_NUM_REAL) {
        double x = rg->log ? rg->lo * exp(t * log(rg->hi / rg->lo)) : rg->lo + t * (rg->hi - rg->lo);
        snprintf(buf, cap, "%.6g", x);
        double back;
        if (dp_num_parse_double(buf, strlen(buf), &back) != DP_NUM_OK || back < rg->lo)
            snprintf(buf, cap, "%.17g", rg->lo);
        else if (back > rg->hi)
            snprintf(buf, cap, "%.17g", rg->hi);
        return;
    }
    double a = floor(rg->lo + 0.5), b = floor(rg->hi + 0.5), k;
    if (rg->log) {
        /* Cells [a - 0.5, b + 0.5] cut evenly in log, then rounded. */
        double lo = a - 0.5 > 0.5 ? a - 0.5 : 0.5;
        k = floor(lo * exp(t * log((b + 0.5) / lo)) + 0.5);
    } else {
        k = a + floor(t * (b - a + 1.0));
    }
    if (k < a)
        k = a;
    if (k > b)
        k = b;
    if (rg->kind == DP_CONFIG_NUM_BOOL)
        snprintf(buf, cap, "%s", k != 0.0 ? "true" : "false");
    else
        snprintf(buf, cap, "%.0f", k);
}
