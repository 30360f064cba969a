/* Host-side seeded random numbers (PCG32): reproducible, independent streams for the teacher and the sensor. */
#ifndef DACPAINT_RNG_H
#define DACPAINT_RNG_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * PCG32 (O'Neill, XSH-RR output of a 64-bit LCG). The stream id picks the LCG increment, so two
 * generators with the same seed and different streams give unrelated sequences. The core has its
 * own generator; this one is for the host world only.
 */
typedef struct {
    uint64_t state;
    uint64_t inc;  /* odd; from the stream id */
    int has_spare; /* Box-Muller makes normals in pairs; the second waits here */
    double spare;
} dp_rng_t;

/* Stream ids the simulation uses; any other 32-bit value is a valid stream as well. */
#define DP_RNG_STREAM_TEACHER 1u
#define DP_RNG_STREAM_SENSOR 2u
#define DP_RNG_STREAM_SKIN 3u  /* the forearm skin: dead taxels, drift, noise */
#define DP_RNG_STREAM_PUSH 4u  /* the teacher's push direction errors */

void dp_rng_seed(dp_rng_t *r, uint32_t seed, uint32_t stream);
uint32_t dp_rng_u32(dp_rng_t *r);
/* Uniform in [0, 1), 53 random bits (two 32-bit outputs). */
double dp_rng_uniform(dp_rng_t *r);
/* Standard normal, Box-Muller: one pair of uniforms gives two normals, the second kept for the next call. */
double dp_rng_normal(dp_rng_t *r);
/* mean + std * N(0, 1). */
double dp_rng_gauss(dp_rng_t *r, double mean, double std);

#ifdef __cplusplus
}
#endif

#endif
