/* Perception core: marker, homographies, the window's ink, its exact distance transform, distance, side and CS. */
#include "dacpaint/vision.h"

#include <string.h>

#include "dacpaint/assert.h"

/* Marker refinement: the centroid is taken again over this many pixels either side of the first estimate. */
#define MARKER_REFINE 6
/* The row scan's distance cap: 255 cells squared is DP_VISION_EDT_FAR. */
#define ROW_CAP 255

/*
 * x / 2^s rounded to nearest (half up) for |x| < 2^62, 0 < s < 62: the bias keeps the shift on a non-negative
 * number (a right shift of a negative one is the implementation's), and is removed exactly afterwards.
 */
static int64_t shr_round_s64(int64_t x, unsigned s)
{
    const uint64_t bias = (uint64_t)1 << 62;
    const uint64_t u = (uint64_t)(x + ((int64_t)1 << (s - 1))) + bias;
    return (int64_t)(u >> s) - (int64_t)(bias >> s);
}

/*
 * n / d, truncated toward zero, for d > 0 and |n| < 2^62: restoring shift-and-subtract, 64 rounds, so that the core
 * calls no division instruction or helper (mk/cross.mk forbids them) and costs the same on every target. Used a
 * few times per frame, never per pixel.
 */
static int64_t div_s64(int64_t n, int64_t d)
{
    DP_ASSERT(d > 0);
    const int neg = n < 0;
    uint64_t un = neg ? (uint64_t)(-n) : (uint64_t)n, q = 0, r = 0;
    const uint64_t ud = (uint64_t)d;
    for (int i = 63; i >= 0; --i) {
        r = (r << 1) | ((un >> i) & 1u);
        if (r >= ud) {
            r -= ud;
            q |= (uint64_t)1 << i;
        }
    }
    return neg ? -(int64_t)q : (int64_t)q;
}

uint32_t dp_vision_isqrt_u32(uint32_t x)
{
    /* Bit by bit, 16 rounds: exact floor(sqrt(x)). */
    uint32_t r = 0, bit = (uint32_t)1 << 30;
    while (bit > x)
        bit >>= 2;
    while (bit) {
        if (x >= r + bit) {
            x -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return r;
}

uint8_t dp_vision_cs(const dp_vision_config_t *cfg, int32_t d_q24)
{
    uint8_t cs = 0;
    if (d_q24 < 0)
        d_q24 = 0;
    for (unsigned i = 0; i < DP_VISION_N_CS; ++i)
        if (d_q24 < cfg->threshold_q24[i])
            cs = (uint8_t)(cs | (1u << i));
    return cs;
}

dp_status_t dp_vision_init(dp_vision_t *v, const dp_vision_config_t *cfg)
{
    if (cfg->width < 8 || cfg->width > DP_VISION_MAX_W || cfg->height < 8 || cfg->height > DP_VISION_MAX_H)
        return DP_E_RANGE;
    if (cfg->ink_max < 1 || cfg->ink_max > 254 || cfg->marker_min <= cfg->ink_max || cfg->marker_min_pixels < 1 ||
        cfg->marker_low > cfg->marker_min || cfg->marker_low <= cfg->ink_max)
        return DP_E_RANGE;
    if (cfg->cell_q24 < ((int32_t)1 << 14) || cfg->cell_q24 > ((int32_t)1 << 18) || cfg->ink_half_width_q24 < 0 ||
        cfg->ink_half_width_q24 > DP_VISION_D_FAR_Q24 || cfg->marker_hide_q24 < 0 ||
        cfg->marker_hide_q24 > DP_VISION_D_FAR_Q24)
        return DP_E_RANGE;
    for (unsigned i = 0; i < DP_VISION_N_CS; ++i)
        if (cfg->threshold_q24[i] < 0)
            return DP_E_RANGE;
    memset(v, 0, sizeof *v);
    v->cfg = *cfg;
    v->last.d_q24 = DP_VISION_D_FAR_Q24;
    v->last.sd_q24 = -DP_VISION_D_FAR_Q24;
    v->side = -1;
    return DP_OK;
}

dp_status_t dp_vision_image_to_table(const dp_vision_config_t *cfg, const int32_t px_q8[2], int32_t xy_q24[2])
{
    const int32_t *h = cfg->h_q30;
    /* Q30 x Q8 -> Q38; |u|, |v| < 2^16 px and |h| < 2 keep each sum below 2^56. */
    const int64_t den = (int64_t)h[6] * px_q8[0] + (int64_t)h[7] * px_q8[1] + ((int64_t)1 << 38);
    if (den <= 0)
        return DP_E_RANGE;
    for (int a = 0; a < 2; ++a) {
        const int64_t num =
            (int64_t)h[3 * a] * px_q8[0] + (int64_t)h[3 * a + 1] * px_q8[1] + (int64_t)h[3 * a + 2] * 256;
        /* X = num / den in Q24: num Q38 taken to Q32 (rounded), times 2^16 over den taken to Q24 (rounded). */
        const int64_t n32 = shr_round_s64(num, 6), d24 = shr_round_s64(den, 14);
        if (d24 <= 0 || n32 > ((int64_t)1 << 46) || n32 < -((int64_t)1 << 46))
            return DP_E_RANGE;
        const int64_t x = div_s64(n32 * 65536, d24); /* truncated toward zero: 2^-24 m, far below a pixel */
        if (x > INT32_MAX || x < INT32_MIN)
            return DP_E_RANGE;
        xy_q24[a] = (int32_t)x;
    }
    return DP_OK;
}

/* G's numerators and denominator at a table point: u w and v w in Q20 px, w in Q20 (1 at the table's origin). */
static void g_eval(const dp_vision_config_t *cfg, int32_t x_q24, int32_t y_q24, int64_t nw[3])
{
    const int32_t *g = cfg->g_num_q16;
    /* Q16 x Q24 = Q40 -> Q20; Q24 x Q24 = Q48 -> Q20; both rounded half up. */
    for (int a = 0; a < 2; ++a)
        nw[a] =
            shr_round_s64((int64_t)g[3 * a] * x_q24 + (int64_t)g[3 * a + 1] * y_q24, 20) + (int64_t)g[3 * a + 2] * 16;
    nw[2] =
        shr_round_s64((int64_t)cfg->g_den_q24[0] * x_q24 + (int64_t)cfg->g_den_q24[1] * y_q24, 28) + ((int64_t)1 << 20);
}

dp_status_t dp_vision_table_to_image(const dp_vision_config_t *cfg, const int32_t xy_q24[2], int32_t px_q8[2])
{
    int64_t nw[3];
    g_eval(cfg, xy_q24[0], xy_q24[1], nw);
    if (nw[2] <= 0)
        return DP_E_RANGE;
    for (int a = 0; a < 2; ++a) {
        const int64_t p = div_s64(nw[a] * 256, nw[2]);
        if (p > INT32_MAX || p < INT32_MIN)
            return DP_E_RANGE;
        px_q8[a] = (int32_t)p;
    }
    return DP_OK;
}

/*
 * One line's lower envelope: out[q * stride] = min over i of f[i] + (q - i)^2 (n values), clamped to 65535.
 * The intersection of the parabolas of q and v is s = zn / zd with zd = 2 (q - v) > 0; zn < 2^17 and zd <= 2 * 160
 * keep every cross product below 2^27.
 */
static void edt_line(dp_vision_line_t *L, int n, uint16_t *out, int stride)
{
    const uint16_t *f = L->f;
    int16_t *v = L->v, *zd = L->zd;
    int32_t *zn = L->zn; /* zn[i] / zd[i]: where parabola i takes over from i - 1 (i >= 1) */
    int m = 1;           /* parabolas in the envelope */
    v[0] = 0;
    for (int q = 1; q < n; ++q) {
        const int32_t fq = (int32_t)f[q] + q * q;
        int32_t sn;
        int16_t sd;
        for (;;) {
            const int vk = v[m - 1];
            sn = fq - ((int32_t)f[vk] + vk * vk);
            sd = (int16_t)(2 * (q - vk));
            /* The last parabola owns nothing when the new one takes over before it does: s <= z[m-1]. */
            if (m == 1 || sn * zd[m - 1] > zn[m - 1] * sd)
                break;
            --m;
        }
        v[m] = (int16_t)q;
        zn[m] = sn;
        zd[m] = sd;
        ++m;
    }
    int k = 0;
    for (int q = 0; q < n; ++q) {
        while (k + 1 < m && zn[k + 1] < q * zd[k + 1])
            ++k;
        const int32_t dq = q - v[k];
        const int32_t d = dq * dq + (int32_t)f[v[k]];
        out[q * stride] = (uint16_t)(d > 65535 ? 65535 : d);
    }
}

void dp_vision_edt_u16(uint16_t *field, int w, int h, dp_vision_line_t *line)
{
    DP_ASSERT(w >= 1 && h >= 1 && w <= DP_VISION_MAX_W && h <= DP_VISION_MAX_W);
    /* Rows: the distance to the nearest feature along the row (capped at ROW_CAP), squared. */
    for (int r = 0; r < h; ++r) {
        uint16_t *row = field + r * w;
        int32_t d = ROW_CAP;
        for (int c = 0; c < w; ++c) {
            d = row[c] == 0 ? 0 : (d < ROW_CAP ? d + 1 : ROW_CAP);
            row[c] = (uint16_t)d;
        }
        d = ROW_CAP;
        for (int c = w - 1; c >= 0; --c) {
            d = row[c] == 0 ? 0 : (d < ROW_CAP ? d + 1 : ROW_CAP);
            if (d > (int32_t)row[c])
                d = row[c];
            row[c] = (uint16_t)(d * d);
        }
    }
    /* Columns: the envelope of the rows' squared distances. */
    for (int c = 0; c < w; ++c) {
        for (int r = 0; r < h; ++r)
            line->f[r] = field[r * w + c];
        edt_line(line, h, field + c, w);
    }
}

/*
 * The marker: the centroid of the pixels at or above marker_min, weighted by how far above they are (sub-pixel),
 * first over the whole image; then again within MARKER_REFINE pixels of the first estimate (a stray bright pixel
 * far away moves the first, not the second), there weighing every pixel above marker_low by p - marker_low, so that
 * the pixels the small marker only partly covers place it too. 0 when fewer than marker_min_pixels are found.
 */
static int find_marker(const dp_vision_config_t *cfg, const uint8_t *img, int32_t px_q8[2], uint16_t *count)
{
    const int w = cfg->width, h = cfg->height;
    const uint32_t thr = cfg->marker_min;
    uint32_t n = 0, sw = 0, su = 0, sv = 0;
    for (int r = 0; r < h; ++r) {
        const uint8_t *row = img + r * w;
        for (int c = 0; c < w; ++c)
            if (row[c] >= thr) {
                const uint32_t wt = (uint32_t)row[c] - thr + 1;
                ++n;
                sw += wt;
                su += wt * (uint32_t)c; /* < 19200 * 256 * 160 < 2^30 */
                sv += wt * (uint32_t)r;
            }
    }
    if (n < cfg->marker_min_pixels)
        return 0;
    const int c0 = (int)div_s64((int64_t)su + (sw >> 1), sw), r0 = (int)div_s64((int64_t)sv + (sw >> 1), sw);
    const int ca = c0 > MARKER_REFINE ? c0 - MARKER_REFINE : 0,
              cb = c0 + MARKER_REFINE < w ? c0 + MARKER_REFINE : w - 1;
    const int ra = r0 > MARKER_REFINE ? r0 - MARKER_REFINE : 0,
              rb = r0 + MARKER_REFINE < h ? r0 + MARKER_REFINE : h - 1;
    n = sw = su = sv = 0;
    const uint32_t low = cfg->marker_low;
    for (int r = ra; r <= rb; ++r)
        for (int c = ca; c <= cb; ++c) {
            const uint32_t p = img[r * w + c];
            if (p > low) {
                const uint32_t wt = p - low;
                n += p >= thr;
                sw += wt;
                su += wt * (uint32_t)c;
                sv += wt * (uint32_t)r;
            }
        }
    *count = (uint16_t)n;
    if (n < cfg->marker_min_pixels)
        return 0;
    /* Q8 centroid, rounded half up. */
    px_q8[0] = (int32_t)div_s64((int64_t)su * 256 + (sw >> 1), sw);
    px_q8[1] = (int32_t)div_s64((int64_t)sv * 256 + (sw >> 1), sw);
    return 1;
}

/*
 * The window: cell (a, b) is the table point pen + ((a - HALF) s, (b - HALF) s); its grey level is the image's
 * bilinear sample there, Q16 (4 pixels x Q8 x Q8 weights); below ink_max it is ink (0), else far. Cells whose
 * sample falls outside the image are far too (counted in *outside). The image point of a cell is G linearised at
 * the pen: u = u0 + (a - HALF) du_a + (b - HALF) du_b, in Q16 pixels, so a cell costs additions and one sample.
 * Linearising drops G's second-order term, (dw/w)^2 of the offset in pixels: for the iCub's view, w changes by
 * under 10 % across the window, so under 1 % of 15 px, 0.15 px (docs/vision.md, "Cost and error").
 * 0 when the pen maps behind the camera or so far that the window's pixels leave the Q16 range.
 */
static int sample_window(const dp_vision_config_t *cfg, const uint8_t *img, const int32_t pen_q24[2], uint16_t *field,
                         uint32_t *outside)
{
    const int64_t s = cfg->cell_q24;
    int64_t nw[3];
    g_eval(cfg, pen_q24[0], pen_q24[1], nw); /* u w, v w (Q20 px), w (Q20) at the pen */
    const int64_t w = nw[2];
    if (w <= ((int64_t)1 << 18) || w >= ((int64_t)1 << 22))
        return 0;
    int32_t u0[2], du_a[2], du_b[2];
    const int64_t dwa = shr_round_s64(cfg->g_den_q24[0] * s, 28), dwb = shr_round_s64(cfg->g_den_q24[1] * s, 28);
    for (int i = 0; i < 2; ++i) {
        const int64_t n = nw[i];
        if (n > ((int64_t)1 << 30) || n < -((int64_t)1 << 30))
            return 0;
        /* u = n / w in Q16; its change per cell (n' w - n w') / w^2, n' and w' the Q20 changes per cell. */
        const int64_t na = shr_round_s64(cfg->g_num_q16[3 * i] * s, 20),
                      nb = shr_round_s64(cfg->g_num_q16[3 * i + 1] * s, 20);
        const int64_t w2 = shr_round_s64(w * w, 16);
        u0[i] = (int32_t)div_s64(n * 65536, w);
        du_a[i] = (int32_t)div_s64(na * w - n * dwa, w2);
        du_b[i] = (int32_t)div_s64(nb * w - n * dwb, w2);
    }
    const int32_t lim_u = (int32_t)(cfg->width - 1) << 16, lim_v = (int32_t)(cfg->height - 1) << 16;
    const int32_t stride = cfg->width;
    const uint32_t thr_q16 = (uint32_t)cfg->ink_max << 16;
    int32_t ru = u0[0] - DP_VISION_ROI_HALF * (du_a[0] + du_b[0]);
    int32_t rv = u0[1] - DP_VISION_ROI_HALF * (du_a[1] + du_b[1]);
    uint32_t out = 0;
    for (int a = 0; a < DP_VISION_ROI; ++a, ru += du_a[0], rv += du_a[1]) {
        int32_t pu = ru, pv = rv;
        uint16_t *cell = field + a * DP_VISION_ROI;
        for (int b = 0; b < DP_VISION_ROI; ++b, pu += du_b[0], pv += du_b[1]) {
            if (pu < 0 || pv < 0 || pu >= lim_u || pv >= lim_v) {
                cell[b] = (uint16_t)DP_VISION_EDT_FAR;
                ++out;
                continue;
            }
            const uint32_t uu = (uint32_t)pu, vv = (uint32_t)pv;
            const uint32_t fu = (uu >> 8) & 255u, fv = (vv >> 8) & 255u;
            const uint8_t *p = img + (vv >> 16) * (uint32_t)stride + (uu >> 16);
            const uint32_t top = p[0] * (256u - fu) + p[1] * fu;
            const uint32_t bot = p[stride] * (256u - fu) + p[stride + 1] * fu;
            const uint32_t g = top * (256u - fv) + bot * fv; /* Q16 grey, < 2^24 */
            cell[b] = g < thr_q16 ? 0 : (uint16_t)DP_VISION_EDT_FAR;
        }
    }
    *outside = out;
    return 1;
}

/*
 * The side: ink crossings along the pen's image row, to the left and to the right of the marker (a crossing is
 * an entry into a run of pixels below ink_max). An odd count is inside a closed border. +1 or -1 when both sides
 * agree, 0 when they do not (the arm hides a crossing, or the row leaves the border's view).
 */
static int row_side(const dp_vision_config_t *cfg, const uint8_t *img, const int32_t px_q8[2])
{
    const int w = cfg->width;
    const int r = (int)(((uint32_t)px_q8[1] + 128u) >> 8), c0 = (int)(((uint32_t)px_q8[0] + 128u) >> 8);
    if (r < 0 || r >= cfg->height || c0 < 0 || c0 >= w)
        return 0;
    const uint8_t *row = img + r * w;
    const uint8_t ink = cfg->ink_max;
    unsigned left = 0, right = 0;
    int in = 0;
    for (int c = c0; c >= 0; --c) {
        const int now = row[c] < ink;
        left += (unsigned)(now && !in);
        in = now;
    }
    in = 0;
    for (int c = c0; c < w; ++c) {
        const int now = row[c] < ink;
        right += (unsigned)(now && !in);
        in = now;
    }
    if ((left & 1u) != (right & 1u))
        return 0;
    return (left & 1u) ? 1 : -1;
}

void dp_vision_step(dp_vision_t *v, const uint8_t *img, dp_vision_work_t *work, dp_vision_out_t *out)
{
    const dp_vision_config_t *cfg = &v->cfg;
    dp_vision_out_t o = v->last;
    ++v->frames;
    o.seen = 0;
    o.side_known = 0;
    int32_t px[2], pen[2];
    uint32_t outside = 0;
    uint16_t count = 0;
    const int found = find_marker(cfg, img, px, &count);
    o.marker_pixels = count;
    if (!found || dp_vision_image_to_table(cfg, px, pen) != DP_OK || pen[0] > (INT32_MAX / 2) ||
        pen[0] < -(INT32_MAX / 2) || pen[1] > (INT32_MAX / 2) || pen[1] < -(INT32_MAX / 2) ||
        !sample_window(cfg, img, pen, work->field, &outside)) {
        ++v->unseen;
        *out = o;
        v->last = o;
        return;
    }
    dp_vision_edt_u16(work->field, DP_VISION_ROI, DP_VISION_ROI, &work->line);
    const uint32_t d2 = work->field[DP_VISION_ROI_HALF * DP_VISION_ROI + DP_VISION_ROI_HALF];
    int32_t d;
    if (d2 >= DP_VISION_EDT_FAR) {
        d = DP_VISION_D_FAR_Q24; /* no ink within the window: farther than every threshold */
    } else if (d2 == 0) {
        d = (int32_t)((uint32_t)cfg->ink_half_width_q24 >> 1); /* on the ink: within its half width, the middle */
    } else {
        /* Centre to the nearest ink cell's centre, Q8 cells (d2 < 2^16), in m; the ink's edge half a cell nearer. */
        const uint64_t dq8 = dp_vision_isqrt_u32(d2 << 16);
        const int64_t edge =
            (int64_t)((dq8 * (uint64_t)cfg->cell_q24 + 128u) >> 8) - (int64_t)((uint32_t)cfg->cell_q24 >> 1);
        int64_t dd = edge + cfg->ink_half_width_q24;
        /*
         * The nearest ink at the edge of what the LED hides: the line runs under it, the pen is anywhere from on it
         * to the hidden radius plus the half width away; the middle of that is the estimate (docs/vision.md).
         */
        if (cfg->marker_hide_q24 > 0 && edge <= (int64_t)cfg->marker_hide_q24 + cfg->cell_q24)
            dd = (int64_t)(((uint64_t)cfg->marker_hide_q24 + (uint64_t)cfg->ink_half_width_q24) >> 1);
        d = (int32_t)(dd < 0 ? 0 : (dd > DP_VISION_D_FAR_Q24 ? DP_VISION_D_FAR_Q24 : dd));
    }
    const int side = row_side(cfg, img, px);
    if (side != 0)
        v->side = (int8_t)side;
    o.side_known = (uint8_t)(side != 0);
    o.d_q24 = d;
    o.sd_q24 = v->side > 0 ? d : -d;
    o.pen_q24[0] = pen[0];
    o.pen_q24[1] = pen[1];
    o.pen_px_q8[0] = px[0];
    o.pen_px_q8[1] = px[1];
    o.edge_d2 = d2;
    o.cs = dp_vision_cs(cfg, d);
    o.seen = 1;
    v->saturations += outside != 0; /* a window partly out of view: counted, the ink there unknown */
    *out = o;
    v->last = o;
}
