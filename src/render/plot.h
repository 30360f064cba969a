/* Plot furniture shared by the pictures: data axes with ticks and labels, legends, colour maps, picture scale. */
#ifndef DP_RENDER_PLOT_H
#define DP_RENDER_PLOT_H

#include "canvas.h"

#include <stddef.h>

/* Sizes of text and lines for a picture of w x h: everything grows with the picture. */
typedef struct {
    double u;     /* 1 at 1200 x 600 */
    int fs;       /* font scale of labels */
    int fs_title; /* font scale of titles */
    double pad;   /* px, outer margin */
    double line;  /* px, axis lines and thin strokes */
} dp_theme_t;

void dp_theme_for(dp_theme_t *th, int w, int h);

/* A box of data space [x0, x1] x [y0, y1] drawn in box (y up). */
typedef struct {
    dp_box_t box;
    double x0, x1, y0, y1;
} dp_axes_t;

double dp_ax_px(const dp_axes_t *a, double x);
double dp_ax_py(const dp_axes_t *a, double y);

/* Ticks at multiples of a 1, 2, 2.5 or 5 x 10^k step giving about `target` of them in [lo, hi]. */
size_t dp_nice_ticks(double lo, double hi, int target, double *ticks, size_t max, double *step);
/* The smallest 1, 2, 2.5 or 5 x 10^k that is >= v (v > 0). */
double dp_nice_ceil(double v);
/* A tick value with as many decimals as its step needs; never "-0". */
void dp_format_tick(char *buf, size_t len, double v, double step);

/* Frame, ticks every `xticks`/`yticks` target, tick labels and axis labels (ylabel read upwards). */
void dp_axes_draw(dp_canvas_t *cv, const dp_theme_t *th, const dp_axes_t *a, int xticks, int yticks, const char *xlabel,
                  const char *ylabel);

enum { DP_KEY_LINE, DP_KEY_DASHED, DP_KEY_THICK, DP_KEY_BOX, DP_KEY_RING, DP_KEY_CROSS, DP_KEY_BAND };

typedef struct {
    int kind;
    dp_rgba_t c;
    const char *label;
} dp_legend_item_t;

/*
 * A legend of n items from (x, y): down a column, or (horizontal) along rows that wrap before
 * max_w px (0: never). Returns the box it used.
 */
dp_box_t dp_legend_draw(dp_canvas_t *cv, const dp_theme_t *th, double x, double y, const dp_legend_item_t *items,
                        size_t n, int horizontal, double max_w);
/* The box dp_legend_draw would use, without drawing. */
dp_box_t dp_legend_measure(const dp_theme_t *th, const dp_legend_item_t *items, size_t n, int horizontal, double max_w);

/* Diverging map: t in [-1, 1] from blue through white to red. */
dp_rgba_t dp_diverging(double t);

/* A '+' of half-size h px. */
void dp_draw_cross(dp_canvas_t *cv, double x, double y, double h, double width, dp_rgba_t c);
/* A ring marker with a white halo so that it reads on any stroke colour. */
void dp_draw_grasp_mark(dp_canvas_t *cv, double x, double y, double radius, double width);

#endif
