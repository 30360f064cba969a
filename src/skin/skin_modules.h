/* The skin decoder's module pass (private): the touched modules' sums, the part a tuned variant replaces. */
#ifndef DP_SKIN_MODULES_H
#define DP_SKIN_MODULES_H

#include <stdint.h>

#include "dacpaint/skin.h"

/* A frame's touched modules (S_m >= active_min): their count, Σ S_m, Σ v_m and Σ S_m v_m (v Q12, skin.h). */
typedef struct {
    uint32_t n, t;
    int32_t va, vl;   /* Σ v_m, Q12: |.| <= 24 x 2^15 */
    int32_t sva, svl; /* Σ S_m v_m, Q12 x pressure units: |.| <= 61200 x 2^15 < 2^31 */
} dp_skin_sums_t;

/*
 * Integer sums, exact: every variant (skin_modules.c; armv7m/skin_modules_dsp.c on Cortex-M4/M7) gives the same
 * values for the same frame, so the decoder's outputs are the same bit for bit.
 */
void dp_skin_modules(uint32_t active_min, const dp_skin_frame_t *frame, dp_skin_sums_t *out);

#endif
