/* The tuned skin module pass against the plain C one on random frames and thresholds (tuned_check_skin.h). */
#include "tuned_check_skin.h"

#include <string.h>

#include "../../src/skin/skin_modules.h"
#include "xorshift32.h"

/* src/skin/skin_modules.c compiled under this name (mk/cross.mk). */
void dp_skin_modules_plain(uint32_t active_min, const dp_skin_frame_t *frame, dp_skin_sums_t *out);

static dp_skin_frame_t frame;

uint32_t dp_tuned_check_skin(int cases, uint32_t *touched)
{
    static const uint32_t edges[] = {1, 2, 40, 1275, 2549, 2550};
    uint32_t rng = 0x9E3779B9u, mismatches = 0, seen = 0;
    for (int k = 0; k < cases; ++k) {
        uint32_t r = dp_xorshift32(&rng);
        const uint32_t amin = (r & 3u) ? 1u + dp_xorshift32(&rng) % 2550u : edges[(r >> 2) % 6u];
        for (unsigned m = 0; m < DP_SKIN_N_MODULES; ++m) {
            const uint32_t kind = dp_xorshift32(&rng) % 5u;
            const uint32_t level = amin / 10u; /* a taxel value that puts the module's sum near the threshold */
            for (unsigned j = 0; j < DP_SKIN_MODULE_POINTS; ++j) {
                const uint32_t x = dp_xorshift32(&rng);
                uint32_t v;
                if (j == DP_SKIN_PAD_A || j == DP_SKIN_PAD_B)
                    v = x & 0xffu;
                else if (kind == 0)
                    v = 0;
                else if (kind == 1)
                    v = x & 0xffu;
                else if (kind == 2)
                    v = 255;
                else
                    v = level + (x & 1u) > 255u ? 255u : level + (x & 1u) + (kind == 4u ? 1u : 0u);
                dp_skin_frame_set(&frame, m * DP_SKIN_MODULE_POINTS + j, (uint8_t)(v > 255u ? 255u : v));
            }
        }
        dp_skin_sums_t plain, tuned;
        memset(&plain, 0, sizeof plain);
        memset(&tuned, 0, sizeof tuned);
        dp_skin_modules_plain(amin, &frame, &plain);
        dp_skin_modules(amin, &frame, &tuned);
        seen += plain.n;
        if (memcmp(&plain, &tuned, sizeof plain) != 0)
            ++mismatches;
    }
    *touched = seen;
    return mismatches;
}
