/* The paper's figures from recorded traces: Fig. 3 (signals and paintings), Fig. 4 (feedback), Fig. 5 (switch),
 * weights. */
#include "painting.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define INK 0x222222u
#define SUBTLE 0x555555u
#define US_ALPHA 150  /* US bars: translucent, so that the CS line shows through */
#define BAND_ALPHA 56 /* fig_feedback: the mean +- s.e. band */
#define N_CS 5

static void panel_label(dp_canvas_t *cv, const dp_theme_t *th, double x, double y, const char *letter,
                        const char *caption)
{
    dp_rgba_t ink = dp_rgb(INK);
    double w = dp_cv_text(cv, x, y, letter, th->fs_title, ink, DP_ALIGN_LEFT, DP_ALIGN_TOP, 0);
    dp_cv_text(cv, x + w + 4.0 * th->fs, y + 7.0 * th->fs_title, caption, th->fs, ink, DP_ALIGN_LEFT, DP_ALIGN_BASELINE,
               0);
}

static double panel_label_height(const dp_theme_t *th)
{
    return 8.0 * th->fs_title + 4.0 * th->fs;
}

/* A painting inside box, without ticks: panel label, area, and a scale bar under it. */
static void compact_painting(dp_canvas_t *cv, const dp_theme_t *th, const dp_render_scene_t *s, const dp_trace_t *t,
                             const dp_render_painting_opts_t *o, dp_box_t box, const char *letter, const char *caption)
{
    panel_label(cv, th, box.x, box.y, letter, caption);
    double top = box.y + panel_label_height(th) + th->pad * 0.5;
    double bar_h = 22.0 * th->fs;
    dp_box_t region = {box.x + th->line, top, box.w - 2.0 * th->line, box.y + box.h - top - bar_h};
    dp_render_xform_t xf;
    dp_painting_fit(s, region, &xf);
    xf.oy -= (region.h - s->area_size[0] * xf.scale) * 0.5;
    dp_painting_draw(cv, th, s, t, o, &xf);
    dp_box_t area = dp_painting_area_box(s, &xf);
    double bar_len_max = area.w * 0.3;
    dp_painting_scale_bar(cv, th, &xf, area.x + area.w - bar_len_max, area.y + area.h + 4.0 * th->fs, bar_len_max);
}

/* CS level, US bars and (when any is non-zero) CR over the iterations of t. */
static void signal_panel(dp_canvas_t *cv, const dp_theme_t *th, const dp_trace_t *t, dp_box_t box, const char *letter,
                         const char *caption)
{
    panel_label(cv, th, box.x, box.y, letter, caption);
    double left = 28.0 * th->fs, bottom = 30.0 * th->fs;
    double top = box.y + panel_label_height(th) + th->pad * 0.5;
    dp_axes_t ax = {{box.x + left, top, box.w - left - th->pad, box.y + box.h - bottom - top}, 0.0, 1.0, 0.0, 1.08};
    if (t->n > 0) {
        ax.x0 = (double)t->rows[0].k;
        ax.x1 = (double)t->rows[t->n - 1].k + 1.0;
    }
    dp_rgba_t us_c = dp_rgba(DP_RENDER_RGB_US, US_ALPHA), cs_c = dp_rgb(DP_RENDER_RGB_CS),
              cr_c = dp_rgb(DP_RENDER_RGB_CR);
    double y0 = dp_ax_py(&ax, 0.0);
    /* US: one bar per run of rows with the same non-zero US, a row covering [k, k + 1) */
    for (size_t i = 0; i < t->n;) {
        double us = t->rows[i].us;
        size_t j = i + 1;
        while (j < t->n && t->rows[j].us == us && t->rows[j].k == t->rows[j - 1].k + 1)
            ++j;
        if (us > 0.0) {
            double xa = dp_ax_px(&ax, (double)t->rows[i].k), xb = dp_ax_px(&ax, (double)t->rows[j - 1].k + 1.0);
            double ya = dp_ax_py(&ax, us);
            dp_cv_rect(cv, xa, ya, fmax(xb - xa, 1.0), y0 - ya, us_c);
        }
        i = j;
    }
    /* CS level: a step line, value held over [k, k + 1) */
    double lw = fmax(1.0, 1.2 * th->u);
    for (size_t i = 0; i < t->n; ++i) {
        int c = 0;
        for (int b = 0; b < N_CS; ++b)
            c += (t->rows[i].cs >> b) & 1;
        double lvl = c / (double)N_CS;
        double xa = dp_ax_px(&ax, (double)t->rows[i].k), xb = dp_ax_px(&ax, (double)t->rows[i].k + 1.0);
        double y = dp_ax_py(&ax, lvl);
        dp_cv_line(cv, xa, y, xb, y, lw, cs_c);
        if (i + 1 < t->n) {
            int c2 = 0;
            for (int b = 0; b < N_CS; ++b)
                c2 += (t->rows[i + 1].cs >> b) & 1;
            if (c2 != c)
                dp_cv_line(cv, xb, y, xb, dp_ax_py(&ax, c2 / (double)N_CS), lw, cs_c);
        }
    }
    int any_cr = 0;
    for (size_t i = 0; i < t->n && !any_cr; ++i)
        any_cr = t->rows[i].cr > 0.0;
    if (any_cr) {
        double crw = fmax(1.0, 1.6 * th->u);
        for (size_t i = 1; i < t->n; ++i)
            dp_cv_line(cv, dp_ax_px(&ax, t->rows[i - 1].k + 0.5), dp_ax_py(&ax, t->rows[i - 1].cr),
                       dp_ax_px(&ax, t->rows[i].k + 0.5), dp_ax_py(&ax, t->rows[i].cr), crw, cr_c);
    }
    dp_axes_draw(cv, th, &ax, 10, 2, "iteration", "level");
}

static int has_cr(const dp_trace_t *t)
{
    for (size_t i = 0; i < t->n; ++i)
        if (t->rows[i].cr > 0.0)
            return 1;
    return 0;
}

int dp_render_fig_trace(dp_render_t *r, const dp_render_scene_t *scene, const dp_trace_t *reactive,
                        const dp_trace_t *adaptive, const char *png_path)
{
    const dp_trace_t *given[2] = {reactive, adaptive};
    static const char *const names[2] = {"reactive", "adaptive"};
    const dp_trace_t *runs[2];
    const char *run_names[2];
    int n_rows = 0;
    for (int i = 0; i < 2; ++i) {
        if (given[i]) {
            runs[n_rows] = given[i];
            run_names[n_rows++] = names[i];
        }
    }
    if (n_rows == 0)
        return dp_render_fail(r, "fig_trace: no trace");
    dp_canvas_t *cv = dp_render_begin(r);
    if (!cv)
        return -1;
    dp_theme_t th;
    /* the figure has up to four panels: size text by the panel, not by the whole picture */
    dp_theme_for(&th, r->w * 3 / 4, r->h * 3 / 4);
    dp_rgba_t ink = dp_rgb(INK);
    double y = th.pad;
    dp_cv_text(cv, th.pad, y,
               n_rows == 2 ? "Reactive (A, B) and adaptive (C, D) runs: signals over the iterations, and paintings"
               : n_rows == 1 && reactive ? "A reactive run: signals over the iterations, and its painting"
                                         : "An adaptive run: signals over the iterations, and its painting",
               th.fs_title, ink, DP_ALIGN_LEFT, DP_ALIGN_TOP, 0);
    y += 8.0 * th.fs_title + th.pad;
    static const dp_legend_item_t signals[] = {
        {DP_KEY_LINE, DP_RGBA_OF(DP_RENDER_RGB_CS), "CS: thresholds crossed / 5"},
        {DP_KEY_BOX, DP_RGBA_OF(DP_RENDER_RGB_US), "US: grasp"},
        {DP_KEY_LINE, DP_RGBA_OF(DP_RENDER_RGB_CR), "CR: cerebellum output"},
    };
    static const dp_legend_item_t strokes[] = {
        {DP_KEY_THICK, DP_RGBA_OF(DP_RENDER_RGB_EXPLORE), "exploring"},
        {DP_KEY_THICK, DP_RGBA_OF(DP_RENDER_RGB_HOME_GRASP), "home: grasp"},
        {DP_KEY_THICK, DP_RGBA_OF(DP_RENDER_RGB_HOME_ANTICIP), "home: anticipated"},
        {DP_KEY_RING, DP_RGBA_OF(DP_RENDER_RGB_GRASP_MARK), "grasp begins"},
    };
    double split = r->w * 0.6;
    dp_box_t a = dp_legend_draw(cv, &th, th.pad + 28.0 * th.fs, y, signals, 3, 1, split - 28.0 * th.fs);
    dp_box_t b = dp_legend_draw(cv, &th, split + th.pad, y, strokes, 4, 1, r->w - split - 2.0 * th.pad);
    y += fmax(a.h, b.h) + th.pad;
    double row_h = (r->h - y - th.pad) / 2.0;
    if (n_rows == 1)
        row_h = fmin(row_h * 2.0, (r->w - split) * 0.75);
    static const char *const letters[4] = {"A", "B", "C", "D"};
    dp_render_painting_opts_t o;
    dp_render_painting_opts_default(&o);
    for (int i = 0; i < n_rows; ++i) {
        char caption[96];
        dp_box_t left = {th.pad, y + i * row_h, split - 2.0 * th.pad, row_h - th.pad};
        snprintf(caption, sizeof caption, "%s: CS, US%s over the iterations", run_names[i],
                 has_cr(runs[i]) ? " and CR" : "");
        signal_panel(cv, &th, runs[i], left, letters[2 * i], caption);
        dp_box_t right = {split + th.pad, y + i * row_h, r->w - split - 2.0 * th.pad, row_h - th.pad};
        snprintf(caption, sizeof caption, "%s: painting", run_names[i]);
        compact_painting(cv, &th, scene, runs[i], &o, right, letters[2 * i + 1], caption);
    }
    return dp_render_end(r, png_path);
}

void dp_two_band_layout(dp_canvas_t *cv, const dp_theme_t *th, int w, int h, const char *title, const char *subtitle,
                        const dp_legend_item_t items[2], double x_max, double y_max, dp_axes_t *ax)
{
    dp_cv_text(cv, th->pad, th->pad, title, th->fs_title, dp_rgb(INK), DP_ALIGN_LEFT, DP_ALIGN_TOP, 0);
    double y = th->pad + 8.0 * th->fs_title + th->pad * 0.7;
    dp_cv_text(cv, th->pad, y, subtitle, th->fs, dp_rgb(SUBTLE), DP_ALIGN_LEFT, DP_ALIGN_TOP, 0);
    y += 10.0 * th->fs + th->pad;
    double left = 48.0 * th->fs;
    dp_legend_draw(cv, th, left, y, items, 2, 1, 0.0);
    y += 12.0 * th->fs + th->pad;
    dp_axes_t a = {{left, y, w - left - 2.0 * th->pad, h - y - 32.0 * th->fs}, 0.0, x_max, 0.0, y_max};
    /* light horizontal guides at the y ticks */
    double ticks[32], step;
    size_t nt = dp_nice_ticks(0.0, y_max, 5, ticks, 32, &step);
    for (size_t i = 1; i < nt; ++i)
        dp_cv_line(cv, a.box.x, dp_ax_py(&a, ticks[i]), a.box.x + a.box.w, dp_ax_py(&a, ticks[i]), 1.0,
                   dp_rgb(0xE6E6E6));
    *ax = a;
}

/* The rows of window w (window rows each) of t for which holds is true. */
static uint32_t window_hits(const dp_trace_t *t, size_t w, long window, int (*holds)(const dp_trace_row_t *))
{
    uint32_t n = 0;
    for (size_t k = w * (size_t)window; k < (w + 1) * (size_t)window; ++k)
        n += holds(&t->rows[k]) != 0;
    return n;
}

/* A window's mean across n_runs runs and its standard error, from the sum and the sum of squares of the shares. */
static void window_mean_se(double sum, double sum2, size_t n_runs, double *mean, double *se)
{
    const double m = sum / (double)n_runs;
    *mean = m;
    const double var = n_runs > 1 ? (sum2 - (double)n_runs * m * m) / (double)(n_runs - 1) : 0.0;
    *se = var > 0.0 ? sqrt(var / (double)n_runs) : 0.0;
}

size_t dp_render_window_share(const dp_trace_t *runs, size_t n_runs, long window, int (*holds)(const dp_trace_row_t *),
                              double *mean, double *se, size_t max_windows)
{
    if (n_runs == 0 || window <= 0)
        return 0;
    size_t shortest = runs[0].n;
    for (size_t i = 1; i < n_runs; ++i)
        if (runs[i].n < shortest)
            shortest = runs[i].n;
    size_t nw = shortest / (size_t)window;
    if (nw > max_windows)
        nw = max_windows;
    for (size_t w = 0; w < nw; ++w) {
        double sum = 0.0, sum2 = 0.0;
        for (size_t i = 0; i < n_runs; ++i) {
            double f = (double)window_hits(&runs[i], w, window, holds) / (double)window;
            sum += f;
            sum2 += f * f;
        }
        window_mean_se(sum, sum2, n_runs, &mean[w], &se[w]);
    }
    return nw;
}

static int has_feedback(const dp_trace_row_t *row)
{
    return row->us > 0.0;
}

size_t dp_render_feedback_stats(const dp_trace_t *runs, size_t n_runs, long window, double *mean, double *se,
                                size_t max_windows)
{
    return dp_render_window_share(runs, n_runs, window, has_feedback, mean, se, max_windows);
}

size_t dp_render_feedback_hits(const dp_trace_t *t, long window, uint32_t *hits, size_t max_windows)
{
    if (window <= 0)
        return 0;
    size_t nw = t->n / (size_t)window;
    if (nw > max_windows)
        nw = max_windows;
    for (size_t w = 0; w < nw; ++w)
        hits[w] = window_hits(t, w, window, has_feedback);
    return nw;
}

/* dp_render_window_share's numbers from the runs' hits, in the same order of operations (the same doubles). */
static size_t share_of_hits(const dp_render_hits_t *runs, size_t n_runs, long window, double *mean, double *se,
                            size_t max_windows)
{
    if (n_runs == 0 || window <= 0)
        return 0;
    size_t nw = runs[0].n_windows;
    for (size_t i = 1; i < n_runs; ++i)
        if (runs[i].n_windows < nw)
            nw = runs[i].n_windows;
    if (nw > max_windows)
        nw = max_windows;
    for (size_t w = 0; w < nw; ++w) {
        double sum = 0.0, sum2 = 0.0;
        for (size_t i = 0; i < n_runs; ++i) {
            double f = (double)runs[i].hits[w] / (double)window;
            sum += f;
            sum2 += f * f;
        }
        window_mean_se(sum, sum2, n_runs, &mean[w], &se[w]);
    }
    return nw;
}

int dp_render_fig_feedback(dp_render_t *r, const dp_trace_t *reactive, size_t n_reactive, const dp_trace_t *adaptive,
                           size_t n_adaptive, long window, const char *png_path)
{
    if (window <= 0)
        return dp_render_fail(r, "fig_feedback: window %ld is not positive", window);
    const dp_trace_t *sets[2] = {reactive, adaptive};
    size_t counts[2] = {n_reactive, n_adaptive}, total = 0;
    for (int c = 0; c < 2; ++c)
        for (size_t i = 0; i < counts[c]; ++i)
            total += sets[c][i].n / (size_t)window;
    dp_render_hits_t *runs = malloc((n_reactive + n_adaptive + 1) * sizeof *runs);
    uint32_t *hits = malloc((total + 1) * sizeof *hits);
    if (!runs || !hits) {
        free(runs);
        free(hits);
        return dp_render_fail(r, "fig_feedback: out of memory");
    }
    size_t used = 0, n = 0;
    for (int c = 0; c < 2; ++c)
        for (size_t i = 0; i < counts[c]; ++i, ++n) {
            runs[n].hits = hits + used;
            runs[n].n_windows = dp_render_feedback_hits(&sets[c][i], window, hits + used, total - used);
            used += runs[n].n_windows;
        }
    int rc = dp_render_fig_feedback_hits(r, runs, n_reactive, runs + n_reactive, n_adaptive, window, png_path);
    free(runs);
    free(hits);
    return rc;
}

int dp_render_fig_feedback_hits(dp_render_t *r, const dp_render_hits_t *reactive, size_t n_reactive,
                                const dp_render_hits_t *adaptive, size_t n_adaptive, long window, const char *png_path)
{
    if (window <= 0)
        return dp_render_fail(r, "fig_feedback: window %ld is not positive", window);
    if (n_reactive + n_adaptive == 0)
        return dp_render_fail(r, "fig_feedback: no runs");
    const dp_render_hits_t *sets[2] = {reactive, adaptive};
    size_t counts[2] = {n_reactive, n_adaptive};
    size_t longest = 0;
    for (int c = 0; c < 2; ++c)
        for (size_t i = 0; i < counts[c]; ++i)
            if (sets[c][i].n_windows > longest)
                longest = sets[c][i].n_windows;
    size_t max_w = longest + 1;
    double *buf = malloc(4 * max_w * sizeof *buf);
    if (!buf)
        return dp_render_fail(r, "fig_feedback: out of memory");
    double *mean[2] = {buf, buf + max_w}, *se[2] = {buf + 2 * max_w, buf + 3 * max_w};
    size_t nw[2];
    double top = 0.0;
    for (int c = 0; c < 2; ++c) {
        nw[c] = counts[c] ? share_of_hits(sets[c], counts[c], window, mean[c], se[c], max_w) : 0;
        for (size_t w = 0; w < nw[c]; ++w)
            top = fmax(top, mean[c][w] + se[c][w]);
    }
    dp_canvas_t *cv = dp_render_begin(r);
    if (!cv) {
        free(buf);
        return -1;
    }
    dp_theme_t th;
    dp_theme_for(&th, r->w, r->h);
    char text[160];
    snprintf(text, sizeof text,
             "share of iterations with US > 0 in windows of %ld iterations: mean \xc2\xb1 standard error over runs",
             window);
    char lab[2][48];
    snprintf(lab[0], sizeof lab[0], "reactive (%zu runs)", n_reactive);
    snprintf(lab[1], sizeof lab[1], "adaptive (%zu runs)", n_adaptive);
    dp_legend_item_t items[2] = {{DP_KEY_BAND, DP_RGBA_OF(DP_RENDER_RGB_REACTIVE), lab[0]},
                                 {DP_KEY_BAND, DP_RGBA_OF(DP_RENDER_RGB_ADAPTIVE), lab[1]}};
    size_t most = nw[0] > nw[1] ? nw[0] : nw[1];
    double ymax = top > 0.0 ? fmin(1.0, top * 1.15) : 1.0;
    dp_axes_t ax;
    dp_two_band_layout(cv, &th, r->w, r->h, "Feedback over time, reactive and adaptive", text, items,
                       most ? (double)most * (double)window : 1.0, ymax, &ax);
    static const uint32_t colours[2] = {DP_RENDER_RGB_REACTIVE, DP_RENDER_RGB_ADAPTIVE};
    for (int c = 0; c < 2; ++c) {
        dp_rgba_t band = dp_rgba(colours[c], BAND_ALPHA), line = dp_rgb(colours[c]);
        double bx = 0.0, blo = 0.0, bhi = 0.0; /* the previous window's band edge */
        for (size_t w = 0; w < nw[c]; ++w) {
            double x = dp_ax_px(&ax, ((double)w + 0.5) * (double)window);
            double l = dp_ax_py(&ax, fmax(0.0, mean[c][w] - se[c][w])), h = dp_ax_py(&ax, mean[c][w] + se[c][w]);
            if (w > 0) {
                dp_cv_tri(cv, bx, blo, x, l, x, h, band);
                dp_cv_tri(cv, bx, blo, x, h, bx, bhi, band);
            }
            bx = x;
            blo = l;
            bhi = h;
        }
        double prev_x = 0.0, prev_y = 0.0, lw = fmax(1.5, 2.2 * th.u);
        for (size_t w = 0; w < nw[c]; ++w) {
            double x = dp_ax_px(&ax, ((double)w + 0.5) * (double)window), yy = dp_ax_py(&ax, mean[c][w]);
            if (w > 0)
                dp_cv_line(cv, prev_x, prev_y, x, yy, lw, line);
            prev_x = x;
            prev_y = yy;
        }
        for (size_t w = 0; w < nw[c]; ++w)
            dp_cv_disc(cv, dp_ax_px(&ax, ((double)w + 0.5) * (double)window), dp_ax_py(&ax, mean[c][w]), 2.2 * lw,
                       line);
    }
    dp_axes_draw(cv, &th, &ax, 10, 5, "iteration", "feedback (share with US > 0)");
    free(buf);
    return dp_render_end(r, png_path);
}

/* First and last k of the rows of one shape, or 0 when it has none. */
static int shape_span(const dp_trace_t *t, int shape_index, long *k0, long *k1)
{
    int found = 0;
    for (size_t i = 0; i < t->n; ++i) {
        if (t->rows[i].shape_index != shape_index)
            continue;
        if (!found)
            *k0 = t->rows[i].k;
        *k1 = t->rows[i].k;
        found = 1;
    }
    return found;
}

int dp_render_fig_switch(dp_render_t *r, const dp_render_scene_t *scene, const dp_trace_t *t, const char *png_path)
{
    if (scene->n_shapes != 2)
        return dp_render_fail(r, "fig_switch: the scene has %zu shape(s), not 2", scene->n_shapes);
    if (!t)
        return dp_render_fail(r, "fig_switch: no trace");
    dp_canvas_t *cv = dp_render_begin(r);
    if (!cv)
        return -1;
    dp_theme_t th;
    /* two panels side by side: size text by the panel's width */
    dp_theme_for(&th, r->w * 3 / 4, r->w * 3 / 8);
    dp_rgba_t ink = dp_rgb(INK);
    dp_cv_text(cv, th.pad, th.pad, "Shape switch: the painting before (A) and after (B) the shape changes", th.fs_title,
               ink, DP_ALIGN_LEFT, DP_ALIGN_TOP, 0);
    double y = th.pad + 8.0 * th.fs_title + th.pad;
    static const dp_legend_item_t strokes[] = {
        {DP_KEY_THICK, DP_RGBA_OF(DP_RENDER_RGB_EXPLORE), "exploring"},
        {DP_KEY_THICK, DP_RGBA_OF(DP_RENDER_RGB_HOME_GRASP), "home: grasp (US)"},
        {DP_KEY_THICK, DP_RGBA_OF(DP_RENDER_RGB_HOME_ANTICIP), "home: anticipated (CR)"},
        {DP_KEY_RING, DP_RGBA_OF(DP_RENDER_RGB_GRASP_MARK), "grasp begins"},
    };
    dp_box_t lg = dp_legend_draw(cv, &th, th.pad, y, strokes, 4, 1, r->w - 2.0 * th.pad);
    y += lg.h + th.pad;
    double col_w = (r->w - th.pad) / 2.0;
    static const char *const letters[2] = {"A", "B"};
    static const char *const when[2] = {"before the switch", "after the switch"};
    for (int i = 0; i < 2; ++i) {
        char caption[128];
        long k0 = 0, k1 = 0;
        if (shape_span(t, i, &k0, &k1))
            snprintf(caption, sizeof caption, "%s: %s, iterations %ld-%ld", when[i], dp_shape_type_name(scene->shapes[i].type),
                     k0, k1);
        else
            snprintf(caption, sizeof caption, "%s: %s, no iterations", when[i], dp_shape_type_name(scene->shapes[i].type));
        dp_render_painting_opts_t o;
        dp_render_painting_opts_default(&o);
        o.shape_index = i;
        dp_box_t box = {th.pad + i * col_w, y, col_w - th.pad, r->h - y - th.pad};
        compact_painting(cv, &th, scene, t, &o, box, letters[i], caption);
    }
    return dp_render_end(r, png_path);
}

int dp_render_fig_weights(dp_render_t *r, const double *w, const double *thresholds, size_t n_thresholds,
                          const double *tau_decay, size_t n_tau, double w_limit, const char *png_path)
{
    if (!w || !thresholds || !tau_decay || n_thresholds == 0 || n_tau == 0)
        return dp_render_fail(r, "fig_weights: no weights");
    for (size_t i = 0; i < n_thresholds * n_tau; ++i)
        if (!isfinite(w[i]))
            return dp_render_fail(r, "fig_weights: weight %zu is not finite", i);
    /* the colours span the weights there are, not the limit they could reach: +-(largest |w|, rounded up) */
    double largest = 0.0;
    for (size_t i = 0; i < n_thresholds * n_tau; ++i)
        largest = fmax(largest, fabs(w[i]));
    double lim = largest > 0.0 ? dp_nice_ceil(largest) : 1.0;
    if (w_limit > 0.0 && lim > w_limit)
        lim = w_limit;
    dp_canvas_t *cv = dp_render_begin(r);
    if (!cv)
        return -1;
    dp_theme_t th;
    dp_theme_for(&th, r->w, r->h);
    dp_rgba_t ink = dp_rgb(INK);
    dp_cv_text(cv, th.pad, th.pad, "Learned weights: one per CS threshold and basis time constant", th.fs_title, ink,
               DP_ALIGN_LEFT, DP_ALIGN_TOP, 0);
    double top = th.pad + 8.0 * th.fs_title + 2.0 * th.pad;
    char label[32];
    double left = th.pad + 12.0 * th.fs + dp_cv_text_width("0.025 m", th.fs) + 6.0 * th.fs;
    double bar_w = 14.0 * th.fs, bar_gap = 10.0 * th.fs, bar_labels = dp_cv_text_width("-0.00", th.fs) + 8.0 * th.fs;
    double right = r->w - th.pad - bar_labels - bar_w - bar_gap;
    double bottom = r->h - th.pad - 26.0 * th.fs;
    dp_box_t grid = {left, top, right - left, bottom - top};
    double cw = grid.w / (double)n_tau, ch = grid.h / (double)n_thresholds;
    for (size_t i = 0; i < n_thresholds; ++i) {
        for (size_t j = 0; j < n_tau; ++j) {
            double v = w[i * n_tau + j];
            dp_rgba_t c = dp_diverging(v / lim);
            double x = grid.x + j * cw, y = grid.y + i * ch;
            dp_cv_rect(cv, x, y, cw, ch, c);
            int decimals = lim < 0.2 ? 3 : 2; /* two significant digits of the largest */
            snprintf(label, sizeof label, "%.*f", decimals, fabs(v) < 0.5 * pow(10.0, -decimals) ? 0.0 : v);
            if (dp_cv_text_width(label, th.fs) + 4.0 * th.fs < cw && 10.0 * th.fs < ch) {
                double lum = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
                dp_cv_text(cv, x + cw * 0.5, y + ch * 0.5, label, th.fs, dp_rgb(lum < 128.0 ? 0xFFFFFF : INK),
                           DP_ALIGN_CENTER, DP_ALIGN_MIDDLE, 0);
            }
        }
        snprintf(label, sizeof label, "%.3g cm", thresholds[i] * 100.0);
        dp_cv_text(cv, grid.x - 4.0 * th.fs, grid.y + (i + 0.5) * ch, label, th.fs, ink, DP_ALIGN_RIGHT,
                   DP_ALIGN_MIDDLE, 0);
    }
    dp_cv_frame(cv, grid.x - 1.0, grid.y - 1.0, grid.w + 2.0, grid.h + 2.0, 1.0, dp_rgb(0x888888));
    /* column labels, skipped when they would overlap */
    double label_w = dp_cv_text_width("0.000", th.fs) + 4.0 * th.fs;
    size_t every = (size_t)ceil(label_w / cw);
    if (every < 1)
        every = 1;
    for (size_t j = 0; j < n_tau; j += every) {
        snprintf(label, sizeof label, "%.3g", tau_decay[j]);
        dp_cv_text(cv, grid.x + (j + 0.5) * cw, grid.y + grid.h + 4.0 * th.fs, label, th.fs, ink, DP_ALIGN_CENTER,
                   DP_ALIGN_TOP, 0);
    }
    dp_cv_text(cv, grid.x + grid.w * 0.5, grid.y + grid.h + 15.0 * th.fs,
               "\xcf\x84 decay of the basis (s), slow \xe2\x86\x92", th.fs, ink, DP_ALIGN_CENTER, DP_ALIGN_TOP, 0);
    dp_cv_text(cv, th.pad, grid.y + grid.h * 0.5, "CS threshold \xce\xb8", th.fs, ink, DP_ALIGN_CENTER, DP_ALIGN_TOP,
               1);
    /* colour bar: +lim at the top */
    double bx = right + bar_gap, steps = 128.0;
    dp_cv_text(cv, bx + bar_w * 0.5, grid.y - 3.0 * th.fs, "w", th.fs, ink, DP_ALIGN_CENTER, DP_ALIGN_BASELINE, 0);
    for (int k = 0; k < (int)steps; ++k) {
        double t0 = 1.0 - 2.0 * k / steps;
        dp_cv_rect(cv, bx, grid.y + grid.h * k / steps, bar_w, grid.h / steps + 0.5, dp_diverging(t0 - 1.0 / steps));
    }
    dp_cv_frame(cv, bx - 1.0, grid.y - 1.0, bar_w + 2.0, grid.h + 2.0, 1.0, dp_rgb(0x888888));
    double ticks[16], step;
    size_t nt = dp_nice_ticks(-lim, lim, 4, ticks, 16, &step);
    for (size_t i = 0; i < nt; ++i) {
        double y = grid.y + grid.h * (lim - ticks[i]) / (2.0 * lim);
        dp_cv_line(cv, bx + bar_w, y, bx + bar_w + 4.0 * th.fs, y, 1.0, ink);
        dp_format_tick(label, sizeof label, ticks[i], step);
        dp_cv_text(cv, bx + bar_w + 6.0 * th.fs, y, label, th.fs, ink, DP_ALIGN_LEFT, DP_ALIGN_MIDDLE, 0);
    }
    return dp_render_end(r, png_path);
}
