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
 * moves their low bits; and kind 6 of the stream (every point at 255 before, a moment of zero) became a hard grasp
 * on one side, so that the moment's more-than-32-bit path runs on every target. Before: 0xb46cc51c.
 */
#define DP_GOLDEN_SKIN_HASH 0x7b400a60u

/* The decoder's default config (coeffs.h's mapping of the default skin), as a firmware image holds it. */
extern const dp_skin_config_t dp_golden_skin_config;

/*
 * Frame f of the stream, from the generator state *rng: by f mod 8 an empty frame, sparse noise, four grasps
 * whose pressure runs across the modules in a direction that turns with f (with per-taxel jitter), a hard grasp
 * on one side of a line that turns with f (every taxel 255, pads included) with the other side's modules exactly at
 * the touch threshold (4 per taxel: S = active_min; the moment then needs more than 32 bits), one module pressed;
 * thermal pads random elsewhere. *turn: the forearm's angle.
 */
void dp_golden_skin_frame(unsigned f, uint32_t *rng, dp_skin_frame_t *frame, uint32_t *turn);

/* FNV-1a of every output of DP_GOLDEN_SKIN_FRAMES frames, each decoded with dp_golden_skin_config. */
uint32_t dp_golden_skin_hash(unsigned frames);

#endif
