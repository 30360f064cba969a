/* fig_context: the share of time outside the shape over the run, with and without the contextual layer. */
#include "painting.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define SUBTLE 0x555555u
#define BAND_ALPHA 56
#define MARK_RGB 0x777777u /* the teacher's departure and the switch */

static int is_outside(const dp_trace_row_t *row)
{
    return !row->inside;
}

size_t dp_render_outside_stats(const dp_trace_t *runs, size_t n_runs, long window, double *mean, double *se,
                               size_t max_windows)
{
    return dp_render_window_share(runs, n_runs, window, is_outside, mean, se, max_windows);
}

/* A vertical mark at iteration k with its label at the top. */
static void mark(dp_canvas_t *cv, const dp_theme_t *th, const dp_axes_t *ax, long k, const char *label)
{
    if (k < ax->x0 || k > ax->x1)
        return;
    double x = dp_ax_px(ax, (double)k), path[4] = {x, ax->box.y, x, ax->box.y + ax->box.h};
    double lw = fmax(1.0, 1.5 * th->u);
    dp_cv_dashed(cv, path, 2, 0, lw, 5.0 * lw, 3.0 * lw, dp_rgb(MARK_RGB));
    dp_cv_text(cv, x + 3.0 * th->fs, ax->box.y + 3.0 * th->fs, label, th->fs, dp_rgb(SUBTLE), DP_ALIGN_LEFT,
               DP_ALIGN_TOP, 0);
}

/* One condition: the mean +- s.e. band and the mean line, a point per window at its centre. */
static void series(dp_canvas_t *cv, const dp_theme_t *th, const dp_axes_t *ax, const double *mean, const double *se,
                   size_t nw, long window, uint32_t rgb)
{
    dp_rgba_t band = dp_rgba(rgb, BAND_ALPHA), line = dp_rgb(rgb);
    double px = 0.0, plo = 0.0, phi = 0.0, py = 0.0, lw = fmax(1.5, 2.2 * th->u);
    for (size_t w = 0; w < nw; ++w) {
        double x = dp_ax_px(ax, ((double)w + 0.5) * (double)window);
        double lo = dp_ax_py(ax, fmax(0.0, mean[w] - se[w])), hi = dp_ax_py(ax, fmin(1.0, mean[w] + se[w]));
        double y = dp_ax_py(ax, mean[w]);
        if (w > 0) {
            dp_cv_tri(cv, px, plo, x, lo, x, hi, band);
            dp_cv_tri(cv, px, plo, x, hi, px, phi, band);
            dp_cv_line(cv, px, py, x, y, lw, line);
        }
        px = x;
        plo = lo;
        phi = hi;
        py = y;
    }
}

int dp_render_fig_context(dp_render_t *r, const dp_trace_t *with, size_t n_with, const dp_trace_t *without,
                          size_t n_without, long window, long stop_at, long switch_at, const char *png_path)
{
    if (window <= 0)
        return dp_render_fail(r, "fig_context: window %ld is not positive", window);
    if (n_with == 0 || n_without == 0)
        return dp_render_fail(r, "fig_context: runs with and without the layer are both needed");
    size_t longest = 0;
    for (size_t i = 0; i < n_with; ++i)
        longest = with[i].n > longest ? with[i].n : longest;
    size_t max_w = longest / (size_t)window + 1;
    double *buf = malloc(4 * max_w * sizeof *buf);
    if (!buf)
        return dp_render_fail(r, "fig_context: out of memory");
    double *mean[2] = {buf, buf + max_w}, *se[2] = {buf + 2 * max_w, buf + 3 * max_w};
    size_t nw[2] = {dp_render_outside_stats(without, n_without, window, mean[0], se[0], max_w),
                    dp_render_outside_stats(with, n_with, window, mean[1], se[1], max_w)};
    dp_canvas_t *cv = dp_render_begin(r);
    if (!cv) {
        free(buf);
        return -1;
    }
    dp_theme_t th;
    dp_theme_for(&th, r->w, r->h);
    char text[160];
    snprintf(text, sizeof text, "adaptive runs, share of iterations outside per %ld: mean \xc2\xb1 s.e. over runs",
             window);
    char lab[2][64];
    snprintf(lab[0], sizeof lab[0], "without the layer (%zu runs)", n_without);
    snprintf(lab[1], sizeof lab[1], "with the layer (%zu runs)", n_with);
    dp_legend_item_t items[2] = {{DP_KEY_BAND, DP_RGBA_OF(DP_RENDER_RGB_NO_CONTEXT), lab[0]},
                                 {DP_KEY_BAND, DP_RGBA_OF(DP_RENDER_RGB_CONTEXT), lab[1]}};
    size_t most = nw[0] > nw[1] ? nw[0] : nw[1];
    dp_axes_t ax;
    dp_two_band_layout(cv, &th, r->w, r->h, "Time outside the shape, with and without the contextual layer", text,
                       items, most ? (double)most * (double)window : 1.0, 1.0, &ax);
    if (stop_at >= 0)
        mark(cv, &th, &ax, stop_at, "teacher leaves");
    if (switch_at >= 0)
        mark(cv, &th, &ax, switch_at, "shape switches");
    series(cv, &th, &ax, mean[0], se[0], nw[0], window, DP_RENDER_RGB_NO_CONTEXT);
    series(cv, &th, &ax, mean[1], se[1], nw[1], window, DP_RENDER_RGB_CONTEXT);
    dp_axes_draw(cv, &th, &ax, 10, 5, "iteration", "outside (share of iterations)");
    free(buf);
    return dp_render_end(r, png_path);
}
