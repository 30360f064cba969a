/* The skin decoder's golden stream: synthetic frames decoded on the host and on every target (freestanding). */
#ifndef DP_TEST_GOLDEN_SKIN_H
#define DP_TEST_GOLDEN_SKIN_H

#include <stdint.h>

#include "dacpaint/skin.h"

#define DP_GOLDEN_SKIN_FRAMES 2000
/*
 * The committed hash of dp_golden_skin_hash(DP_GOLDEN_SKIN_FRAMES): the host (tests/test_skin.c), every target.
 * Changed deliberately (branch decoder, issue #23's decoding target): the direction and the confidence now come from
 * chord tables (1/d, atan, sqrt(1 + r^2); docs/skin.md) instead of the CORDIC and the restoring division, which
 * moves their low bits; US, n_active and the empty frames are unchanged. Before: 0xb46cc51c.
 */
#define DP_GOLDEN_SKIN_HASH 0x90af620eu

/* The decoder's default config (coeffs.h's mapping of the default skin), as a firmware image holds it. */
extern const dp_skin_config_t dp_golden_skin_config;

/*
 * Frame f of the stream, from the generator state *rng: by f mod 8 an empty frame, sparse noise, four grasps
 * whose pressure runs across the modules in a direction that turns with f (with per-taxel jitter), every point
 * at 255 (pads included), one module pressed; thermal pads random throughout. *turn: the forearm's angle.
 */
void dp_golden_skin_frame(unsigned f, uint32_t *rng, dp_skin_frame_t *frame, uint32_t *turn);

/* FNV-1a of every output of DP_GOLDEN_SKIN_FRAMES frames, each decoded with dp_golden_skin_config. */
uint32_t dp_golden_skin_hash(unsigned frames);

#endif
