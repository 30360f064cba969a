/* Plot furniture shared by the pictures: axes, ticks, labels, legends, the diverging colour map. */
#include "plot.h"

#include "dacpaint/render.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define INK 0x222222u      /* text and axes */
#define TICK_INK 0x555555u /* tick labels */

void dp_theme_for(dp_theme_t *th, int w, int h)
{
    double u = fmin(w / 1200.0, h / 600.0);
    th->u = u;
    th->fs = (int)lround(2.0 * u);
    if (th->fs < 1)
        th->fs = 1;
    th->fs_title = (int)lround(3.0 * u);
    if (th->fs_title < 1)
        th->fs_title = 1;
    th->pad = fmax(4.0, 12.0 * u);
    th->line = fmax(1.0, 1.5 * u);
}

double dp_ax_px(const dp_axes_t *a, double x)
{
    return a->box.x + (x - a->x0) / (a->x1 - a->x0) * a->box.w;
}

double dp_ax_py(const dp_axes_t *a, double y)
{
    return a->box.y + a->box.h - (y - a->y0) / (a->y1 - a->y0) * a->box.h;
}

size_t dp_nice_ticks(double lo, double hi, int target, double *ticks, size_t max, double *step)
{
    if (!(hi > lo) || target < 1) {
        *step = 1.0;
        return 0;
    }
    double raw = (hi - lo) / target;
    double mag = pow(10.0, floor(log10(raw)));
    static const double mult[] = {1.0, 2.0, 2.5, 5.0, 10.0};
    double s = mag * 10.0;
    for (size_t i = 0; i < sizeof mult / sizeof mult[0]; ++i) {
        if (mult[i] * mag >= raw * 0.999) {
            s = mult[i] * mag;
            break;
        }
    }
    *step = s;
    size_t n = 0;
    /* integer multiples, so that ticks are exact decimals and 0 is exactly 0 */
    for (double k = ceil(lo / s - 1e-9); k * s <= hi + s * 1e-9 && n < max; k += 1.0)
        ticks[n++] = k * s;
    return n;
}

double dp_nice_ceil(double v)
{
    static const double mult[] = {1.0, 2.0, 2.5, 5.0, 10.0};
    double mag = pow(10.0, floor(log10(v)));
    for (size_t i = 0; i < sizeof mult / sizeof mult[0]; ++i)
        if (mult[i] * mag >= v * (1.0 - 1e-12))
            return mult[i] * mag;
    return 10.0 * mag;
}

void dp_format_tick(char *buf, size_t len, double v, double step)
{
    int decimals = 0;
    while (decimals < 6 && fabs(step * pow(10.0, decimals) - round(step * pow(10.0, decimals))) > 1e-6)
        ++decimals;
    if (fabs(v) < step * 1e-6)
        v = 0.0;
    snprintf(buf, len, "%.*f", decimals, v);
}

void dp_axes_draw(dp_canvas_t *cv, const dp_theme_t *th, const dp_axes_t *a, int xticks, int yticks, const char *xlabel,
                  const char *ylabel)
{
    dp_rgba_t ink = dp_rgb(INK), tick_ink = dp_rgb(TICK_INK);
    double lw = th->line, tl = 4.0 * th->fs;
    const dp_box_t *b = &a->box;
    dp_cv_frame(cv, b->x - lw, b->y - lw, b->w + 2 * lw, b->h + 2 * lw, lw, ink);
    double ticks[64], step;
    char label[32];
    size_t n = dp_nice_ticks(fmin(a->x0, a->x1), fmax(a->x0, a->x1), xticks, ticks, 64, &step);
    double bottom = b->y + b->h + lw;
    for (size_t i = 0; i < n; ++i) {
        double x = dp_ax_px(a, ticks[i]);
        dp_cv_line(cv, x, bottom, x, bottom + tl, lw, ink);
        dp_format_tick(label, sizeof label, ticks[i], step);
        dp_cv_text(cv, x, bottom + tl + 2.0 * th->fs, label, th->fs, tick_ink, DP_ALIGN_CENTER, DP_ALIGN_TOP, 0);
    }
    double widest = 0.0;
    n = dp_nice_ticks(fmin(a->y0, a->y1), fmax(a->y0, a->y1), yticks, ticks, 64, &step);
    double left = b->x - lw;
    for (size_t i = 0; i < n; ++i) {
        double y = dp_ax_py(a, ticks[i]);
        dp_cv_line(cv, left - tl, y, left, y, lw, ink);
        dp_format_tick(label, sizeof label, ticks[i], step);
        double wdt =
            dp_cv_text(cv, left - tl - 2.0 * th->fs, y, label, th->fs, tick_ink, DP_ALIGN_RIGHT, DP_ALIGN_MIDDLE, 0);
        widest = fmax(widest, wdt);
    }
    if (xlabel)
        dp_cv_text(cv, b->x + b->w * 0.5, bottom + tl + 13.0 * th->fs, xlabel, th->fs, ink, DP_ALIGN_CENTER,
                   DP_ALIGN_TOP, 0);
    if (ylabel)
        dp_cv_text(cv, left - tl - 5.0 * th->fs - widest - 8.0 * th->fs, b->y + b->h * 0.5, ylabel, th->fs, ink,
                   DP_ALIGN_CENTER, DP_ALIGN_TOP, 1);
}

static double key_width(const dp_theme_t *th)
{
    return 18.0 * th->fs;
}

static double item_width(const dp_theme_t *th, const dp_legend_item_t *it)
{
    return key_width(th) + 4.0 * th->fs + dp_cv_text_width(it->label, th->fs);
}

/* Lays the legend out, drawing it when cv is not NULL. */
static dp_box_t legend_layout(dp_canvas_t *cv, const dp_theme_t *th, double x, double y, const dp_legend_item_t *items,
                              size_t n, int horizontal, double max_w)
{
    double row = 12.0 * th->fs, kw = key_width(th), gap = 10.0 * th->fs;
    double cx = x, cy = y, right = x;
    for (size_t i = 0; i < n; ++i) {
        const dp_legend_item_t *it = &items[i];
        double iw = item_width(th, it);
        if (horizontal && max_w > 0.0 && cx > x && cx + iw > x + max_w) {
            cx = x;
            cy += row;
        }
        right = fmax(right, cx + iw);
        if (cv) {
            double my = cy + row * 0.5;
            switch (it->kind) {
            case DP_KEY_LINE:
                dp_cv_line(cv, cx, my, cx + kw, my, fmax(1.5, 1.5 * th->fs), it->c);
                break;
            case DP_KEY_DASHED: {
                double lw = fmax(1.5, 1.5 * th->fs), path[4] = {cx, my, cx + kw, my};
                dp_cv_dashed(cv, path, 2, 0, lw, 4.0 * lw, 2.5 * lw, it->c);
                break;
            }
            case DP_KEY_THICK:
                dp_cv_line(cv, cx, my, cx + kw, my, 4.0 * th->fs, it->c);
                break;
            case DP_KEY_BOX:
                dp_cv_rect(cv, cx + kw * 0.15, cy + row * 0.15, kw * 0.7, row * 0.7, it->c);
                break;
            case DP_KEY_BAND: {
                dp_rgba_t band = it->c;
                band.a = 64;
                dp_cv_rect(cv, cx, my - 3.0 * th->fs, kw, 6.0 * th->fs, band);
                dp_cv_line(cv, cx, my, cx + kw, my, fmax(1.5, 1.5 * th->fs), it->c);
                break;
            }
            case DP_KEY_RING:
                dp_draw_grasp_mark(cv, cx + kw * 0.5, my, 3.0 * th->fs, 1.0 * th->fs);
                break;
            case DP_KEY_CROSS:
                dp_draw_cross(cv, cx + kw * 0.5, my, 3.5 * th->fs, fmax(1.0, 0.8 * th->fs), it->c);
                break;
            default:
                break;
            }
            dp_cv_text(cv, cx + kw + 4.0 * th->fs, my, it->label, th->fs, dp_rgb(INK), DP_ALIGN_LEFT, DP_ALIGN_MIDDLE,
                       0);
        }
        if (horizontal)
            cx += iw + gap;
        else
            cy += row;
    }
    double h = n == 0 ? 0.0 : horizontal ? cy + row - y : cy - y;
    dp_box_t b = {x, y, right - x, h};
    return b;
}

dp_box_t dp_legend_draw(dp_canvas_t *cv, const dp_theme_t *th, double x, double y, const dp_legend_item_t *items,
                        size_t n, int horizontal, double max_w)
{
    return legend_layout(cv, th, x, y, items, n, horizontal, max_w);
}

dp_box_t dp_legend_measure(const dp_theme_t *th, const dp_legend_item_t *items, size_t n, int horizontal, double max_w)
{
    return legend_layout(NULL, th, 0.0, 0.0, items, n, horizontal, max_w);
}

dp_rgba_t dp_diverging(double t)
{
    /* ColorBrewer RdBu, 7 classes, negative blue to positive red */
    static const uint32_t anchors[] = {0x2166AC, 0x67A9CF, 0xD1E5F0, 0xF7F7F7, 0xFDDBC7, 0xEF8A62, 0xB2182B};
    const int n = (int)(sizeof anchors / sizeof anchors[0]);
    if (!(t >= -1.0))
        t = -1.0;
    if (t > 1.0)
        t = 1.0;
    double s = (t + 1.0) * 0.5 * (n - 1);
    int i = (int)floor(s);
    if (i >= n - 1)
        i = n - 2;
    double f = s - i;
    dp_rgba_t a = dp_rgb(anchors[i]), b = dp_rgb(anchors[i + 1]);
    dp_rgba_t c = {(uint8_t)lround(a.r + (b.r - a.r) * f), (uint8_t)lround(a.g + (b.g - a.g) * f),
                   (uint8_t)lround(a.b + (b.b - a.b) * f), 255};
    return c;
}

void dp_draw_cross(dp_canvas_t *cv, double x, double y, double h, double width, dp_rgba_t c)
{
    dp_cv_line(cv, x - h, y, x + h, y, width, c);
    dp_cv_line(cv, x, y - h, x, y + h, width, c);
}

void dp_draw_grasp_mark(dp_canvas_t *cv, double x, double y, double radius, double width)
{
    dp_cv_ring(cv, x, y, radius, width + 2.0 * fmax(1.0, width * 0.6), dp_rgb(0xFFFFFF));
    dp_cv_ring(cv, x, y, radius, width, dp_rgb(DP_RENDER_RGB_GRASP_MARK));
}
