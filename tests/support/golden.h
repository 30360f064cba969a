/* The golden-vector stream: a deterministic synthetic input for the core, run on the host and on every target. */
#ifndef DP_TEST_GOLDEN_H
#define DP_TEST_GOLDEN_H

#include <stdint.h>

#include "dacpaint/cereb.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DP_GOLDEN_ITERATIONS 10000
/* The committed hash: the host computes it in tests/test_cereb.c, every target under QEMU in make test. */
#define DP_GOLDEN_CEREB_HASH 0x428bc535u

/* The default config (model.md §2) in the core's formats, as a firmware image holds it (no host conversion). */
extern const dp_cereb_config_t dp_golden_cereb_config;

/*
 * Runs a fresh cerebellum with learning on over `iterations` steps of the
 * synthetic stream (a wandering distance, a US that follows 15 iterations
 * under 5 mm) and returns the FNV-1a hash of every CR_k and e_k, then of the
 * final weights. Freestanding: no libc, no heap (state in a static buffer).
 */
uint32_t dp_golden_cereb_hash(int iterations);

#ifdef __cplusplus
}
#endif

#endif
