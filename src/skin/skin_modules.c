/* The skin decoder's module pass in plain C: per module the sum of its 10 taxels, and the touched modules' sums. */
#include "skin_modules.h"

#define PAD_MASK 0xff00ffffu /* words 1 and 2 of a module: byte 2 is a thermal pad (points 6 and 10) */

/* The 10 taxels of module m: two 16-bit lanes per word sum 6 bytes each (<= 1530), folded at the end. */
static inline uint32_t module_sum(const uint32_t *w)
{
    const uint32_t lanes = 0x00ff00ffu;
    const uint32_t w1 = w[1] & PAD_MASK, w2 = w[2] & PAD_MASK;
    const uint32_t s = (w[0] & lanes) + ((w[0] >> 8) & lanes) + (w1 & lanes) + ((w1 >> 8) & lanes) + (w2 & lanes) +
                       ((w2 >> 8) & lanes);
    return (s & 0xffffu) + (s >> 16);
}

void dp_skin_modules(uint32_t active_min, const dp_skin_frame_t *frame, dp_skin_sums_t *out)
{
    uint32_t n = 0, t = 0;
    int32_t va = 0, vl = 0, sva = 0, svl = 0;
    for (unsigned m = 0; m < DP_SKIN_N_MODULES; ++m) {
        const uint32_t s = module_sum(&frame->w[3 * m]);
        if (s < active_min)
            continue;
        const int32_t a = dp_skin_module_q12[m][0], l = dp_skin_module_q12[m][1];
        ++n;
        t += s;
        va += a;
        vl += l;
        sva += (int32_t)s * a;
        svl += (int32_t)s * l;
    }
    out->n = n;
    out->t = t;
    out->va = va;
    out->vl = vl;
    out->sva = sva;
    out->svl = svl;
}
