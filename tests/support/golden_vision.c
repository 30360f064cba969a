/* The perception's golden stream: synthetic frames in integers, dp_vision_step over them, one FNV-1a hash. */
#include "golden_vision.h"

#define W 160
#define H 120

const dp_vision_config_t dp_golden_vision_config = {
    .width = W,
    .height = H,
    .ink_max = 99,
    .marker_min = 216,
    .marker_low = 197,
    .marker_min_pixels = 1,
    .cell_q24 = 16777,           /* 1 mm */
    .ink_half_width_q24 = 25166, /* 1.5 mm */
    .marker_hide_q24 = 109051,   /* 6.5 mm */
    .threshold_q24 = {83886, 167772, 251658, 335544, 419430},
    .h_q30 = {-2340683, -8049662, 665039244, -6064498, 3106887, 297267780, 0, 12213189},
    .g_num_q16 = {344208, -19589163, 5210112, -7608409, 2936579, 3899392},
    .g_den_q24 = {22154554, -8550880},
};

static uint32_t fnv1a_u32(uint32_t h, uint32_t v)
{
    for (int i = 0; i < 4; ++i, v >>= 8)
        h = (h ^ (v & 0xffu)) * 16777619u;
    return h;
}

void dp_golden_vision_frame(int i, uint8_t *img)
{
    /* The ring: centre (80, 64) px, semi-axes 34 and 18 px, 1.25 px thick, in 1/4 px subsamples (Q2). */
    const int32_t cu = 80 * 4, cv = 64 * 4, au = 34 * 4, av = 18 * 4;
    /* The marker walks from inside the ring across it: u from 92 to 117.5 px (Q8), v fixed at 62.25. */
    const int32_t pu = (92 << 8) + i * 557, pv = (62 << 8) + 64;
    const int has_marker = i != DP_GOLDEN_VISION_FRAMES - 3;
    uint32_t lcg = 12345u + (uint32_t)i;
    for (int r = 0; r < H; ++r)
        for (int c = 0; c < W; ++c) {
            int ink = 0, mark = 0;
            for (int sy = 0; sy < 4; ++sy)
                for (int sx = 0; sx < 4; ++sx) {
                    const int32_t u = 4 * c + sx - 2 + 1, v = 4 * r + sy - 2 + 1; /* subsample centres, Q2 */
                    /* (du / au)^2 + (dv / av)^2 in Q16 without division: scaled by au^2 av^2. */
                    const int64_t du = u - cu, dv = v - cv;
                    const int64_t e = du * du * av * av + dv * dv * au * au, one = (int64_t)au * au * av * av;
                    /* inside the band between 0.93 and 1.07 of the ellipse's size (squared: 0.865 .. 1.145) */
                    ink += (e * 1000 >= one * 865 && e * 1000 <= one * 1145);
                    const int64_t mu = (int64_t)u * 64 - pu, mv = (int64_t)v * 64 - pv; /* Q8 */
                    mark += has_marker && (mu * mu + mv * mv <= (int64_t)410 * 410);
                }
            lcg = lcg * 1664525u + 1013904223u;
            const int32_t noise = (int32_t)(lcg >> 29) - 4; /* -4..3 */
            int32_t g = (178 * (16 - ink - mark) + 20 * ink + 255 * mark) / 16 + noise;
            img[r * W + c] = (uint8_t)(g < 0 ? 0 : (g > 255 ? 255 : g));
        }
}

uint32_t dp_golden_vision_hash(uint8_t *img, dp_vision_work_t *work)
{
    dp_vision_t v;
    if (dp_vision_init(&v, &dp_golden_vision_config) != DP_OK)
        return 0;
    uint32_t h = 2166136261u;
    for (int i = 0; i < DP_GOLDEN_VISION_FRAMES; ++i) {
        dp_golden_vision_frame(i, img);
        dp_vision_out_t o;
        dp_vision_step(&v, img, work, &o);
        const uint32_t f[] = {(uint32_t)o.d_q24,
                              (uint32_t)o.sd_q24,
                              (uint32_t)o.pen_q24[0],
                              (uint32_t)o.pen_q24[1],
                              (uint32_t)o.pen_px_q8[0],
                              (uint32_t)o.pen_px_q8[1],
                              o.edge_d2,
                              o.marker_pixels,
                              o.cs,
                              o.seen,
                              o.side_known};
        for (unsigned k = 0; k < sizeof f / sizeof f[0]; ++k)
            h = fnv1a_u32(h, f[k]);
    }
    for (int k = 0; k < DP_VISION_ROI_CELLS; ++k)
        h = fnv1a_u32(h, work->field[k]);
    return fnv1a_u32(h, v.unseen);
}
