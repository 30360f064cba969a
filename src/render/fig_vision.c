/* fig_vision: one camera frame as the core perceives it: the ink found, the pen, the image's and the window's
 * distances. */
#include "render_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dacpaint/vision.h"

#define PANEL_GAP 16.0

/* A heat colour for t in [0, 1]: dark blue -> yellow. */
static dp_rgba_t heat(double t)
{
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    const double r = fmin(1.0, 1.8 * t), g = fmin(1.0, fmax(0.0, 1.6 * t - 0.3)), b = 0.45 * (1.0 - t) + 0.1;
    return (dp_rgba_t){(uint8_t)(255 * r), (uint8_t)(255 * g), (uint8_t)(255 * b), 255};
}

int dp_render_fig_vision(dp_render_t *r, const dp_vision_config_t *cfg, const uint8_t *frame, const char *png_path)
{
    const int w = cfg->width, h = cfg->height;
    dp_vision_t v;
    if (dp_vision_init(&v, cfg) != DP_OK)
        return dp_render_fail(r, "fig_vision: the perception config is refused");
    dp_vision_work_t *work = malloc(sizeof *work);
    uint16_t *field = malloc(sizeof(uint16_t) * (size_t)w * (size_t)h);
    dp_vision_line_t *line = malloc(sizeof *line);
    if (!work || !field || !line) {
        free(work);
        free(field);
        free(line);
        return dp_render_fail(r, "fig_vision: out of memory");
    }
    dp_vision_out_t o;
    dp_vision_step(&v, frame, work, &o);
    /* The whole image's distance to the ink (pixels), for the middle panel: the core's transform on it. */
    for (int i = 0; i < w * h; ++i)
        field[i] = frame[i] < cfg->ink_max ? 0 : (uint16_t)DP_VISION_EDT_FAR;
    dp_vision_edt_u16(field, w, h, line);

    dp_canvas_t *cv = dp_render_begin(r);
    if (!cv) {
        free(work);
        free(field);
        free(line);
        return -1;
    }
    const double top = 40.0, pw = (r->w - 4 * PANEL_GAP) / 3.0, s = fmin(pw / w, (r->h - top - 40.0) / h);
    const double x0 = PANEL_GAP, x1 = 2 * PANEL_GAP + pw, x2 = 3 * PANEL_GAP + 2 * pw;
    dp_cv_text(cv, PANEL_GAP, 12, "frame: ink found (red), pen (cross)", 1, dp_rgb(0x222222), DP_ALIGN_LEFT,
               DP_ALIGN_TOP, 0);
    dp_cv_text(cv, x1, 12, "distance to the ink in the image (px)", 1, dp_rgb(0x222222), DP_ALIGN_LEFT, DP_ALIGN_TOP,
               0);
    dp_cv_text(cv, x2, 12, "window on the table (1 mm cells), nearest ink", 1, dp_rgb(0x222222), DP_ALIGN_LEFT,
               DP_ALIGN_TOP, 0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const uint8_t g = frame[y * w + x];
            const dp_rgba_t c = g < cfg->ink_max ? (dp_rgba_t){220, 40, 40, 255} : (dp_rgba_t){g, g, g, 255};
            dp_cv_rect(cv, x0 + x * s, top + y * s, s, s, c);
            const double dpx = sqrt((double)field[y * w + x]);
            dp_cv_rect(cv, x1 + x * s, top + y * s, s, s, heat(dpx / 30.0));
        }
    const double cell = fmin(pw, r->h - top - 40.0) / DP_VISION_ROI;
    for (int a = 0; a < DP_VISION_ROI; ++a)
        for (int b = 0; b < DP_VISION_ROI; ++b) {
            const double dc = sqrt((double)work->field[a * DP_VISION_ROI + b]);
            /* row a is table X (away from the robot: up), column b table Y (left: left) */
            dp_cv_rect(cv, x2 + (DP_VISION_ROI - 1 - b) * cell, top + (DP_VISION_ROI - 1 - a) * cell, cell, cell,
                       work->field[a * DP_VISION_ROI + b] == 0 ? dp_rgb(0xdc2828) : heat(dc / 32.0));
        }
    char label[160];
    if (o.seen) {
        const double pu = o.pen_px_q8[0] / 256.0, pv = o.pen_px_q8[1] / 256.0, arm = 4.0 * s;
        for (int k = 0; k < 2; ++k) {
            const double bx = k ? x1 : x0;
            dp_cv_line(cv, bx + (pu + 0.5) * s - arm, top + (pv + 0.5) * s, bx + (pu + 0.5) * s + arm,
                       top + (pv + 0.5) * s, 2, dp_rgb(0x00c0ff));
            dp_cv_line(cv, bx + (pu + 0.5) * s, top + (pv + 0.5) * s - arm, bx + (pu + 0.5) * s,
                       top + (pv + 0.5) * s + arm, 2, dp_rgb(0x00c0ff));
        }
        const double cx = x2 + (DP_VISION_ROI_HALF + 0.5) * cell, cy = top + (DP_VISION_ROI_HALF + 0.5) * cell;
        dp_cv_ring(cv, cx, cy, sqrt((double)o.edge_d2) * cell, 2, dp_rgb(0x00c0ff));
        snprintf(label, sizeof label, "pen seen at (%.1f, %.1f) mm, %s; d_seen %.1f mm, CS %d%d%d%d%d",
                 1e3 * o.pen_q24[0] / 16777216.0, 1e3 * o.pen_q24[1] / 16777216.0,
                 o.side_known ? (o.sd_q24 > 0 ? "inside" : "outside") : "side unsure", 1e3 * o.d_q24 / 16777216.0,
                 o.cs & 1, (o.cs >> 1) & 1, (o.cs >> 2) & 1, (o.cs >> 3) & 1, (o.cs >> 4) & 1);
    } else {
        snprintf(label, sizeof label, "pen not seen in this frame (occluded or out of view): the last value is held");
    }
    dp_cv_text(cv, PANEL_GAP, r->h - 24, label, 2, dp_rgb(0x222222), DP_ALIGN_LEFT, DP_ALIGN_TOP, 0);
    free(work);
    free(field);
    free(line);
    return dp_render_end(r, png_path);
}
