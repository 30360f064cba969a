/* The skin decoder's golden stream: integer-only synthetic frames, the same on the host and on the boards. */
#include "golden_skin.h"

const dp_skin_config_t dp_golden_skin_config = {
    .active_min = 40,
    .us_gain_q30 = 46603,
    .conf_min_q15 = 4915,
    .modules_min = 12,
};

static uint32_t next(uint32_t *s)
{
    uint32_t x = *s;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return *s = x;
}

static uint32_t fnv1a_u32(uint32_t h, uint32_t v)
{
    for (unsigned i = 0; i < 4; ++i) {
        h ^= (v >> (8u * i)) & 0xFFu;
        h *= 16777619u;
    }
    return h;
}

/* Kind 6's split: module m's side of a line through the layout's centre, in one of eight directions turning with
   f (the sign of ca a + cl l, the module's whitened vector, ca and cl in {-1, 0, 1}). */
static int split_side(unsigned m, unsigned f)
{
    static const signed char dirs[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
    const unsigned k = (f / 8u) % 8u;
    return dirs[k][0] * dp_skin_module_q12[m][0] + dirs[k][1] * dp_skin_module_q12[m][1] > 0;
}

void dp_golden_skin_frame(unsigned f, uint32_t *rng, dp_skin_frame_t *frame, uint32_t *turn)
{
    const unsigned kind = f % 8u;
    const unsigned hot = next(rng) % DP_SKIN_N_MODULES;
    for (unsigned i = 0; i < DP_SKIN_N_POINTS; ++i) {
        const unsigned m = i / DP_SKIN_MODULE_POINTS, j = i % DP_SKIN_MODULE_POINTS;
        const uint32_t r = next(rng);
        unsigned v = 0;
        if (j == DP_SKIN_PAD_A || j == DP_SKIN_PAD_B)
            v = r & 0xffu;
        else if (kind == 1)
            v = (r & 0xffu) < 8u ? (r >> 8) & 15u : 0u;
        else if (kind >= 2 && kind <= 5)
            v = 60u + ((m * 7u + f) % DP_SKIN_N_MODULES) * 4u + ((r >> 8) & 7u);
        else if (kind == 6) /* a hard grasp on one side, the other side at the touch threshold: |M| >= 2^31 */
            v = split_side(m, f) ? 255u : 4u;
        else if (kind == 7)
            v = m == hot ? 90u + ((r >> 8) & 31u) : 0u;
        dp_skin_frame_set(frame, i, (uint8_t)v);
    }
    *turn = next(rng);
}

uint32_t dp_golden_skin_hash(unsigned frames)
{
    static dp_skin_frame_t frame;
    uint32_t rng = 2463534242u, h = 2166136261u;
    for (unsigned f = 0; f < frames; ++f) {
        uint32_t turn;
        dp_golden_skin_frame(f, &rng, &frame, &turn);
        dp_skin_out_t out;
        dp_skin_decode(&dp_golden_skin_config, &frame, turn, &out);
        h = fnv1a_u32(h, (uint32_t)out.us_q30);
        h = fnv1a_u32(h, out.dir_turn);
        h = fnv1a_u32(h, (uint32_t)out.conf_q15);
        h = fnv1a_u32(h, (uint32_t)out.confident | ((uint32_t)out.n_active << 8));
    }
    return h;
}
