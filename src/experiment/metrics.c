/* The metrics of a run (model.md §3), row by row: feedback episodes, outside share, coverage, spill, anticipations. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/experiment.h"
#include "dacpaint/shape.h"

#define GRID_CELL_M DP_METRICS_CELL_M /* raster cell for coverage and spill: 1/20 of the stroke width */

static double share(long count, long n)
{
    return n > 0 ? (double)count / (double)n : 0.0;
}

typedef struct {
    int nx, ny;
    double x0, y0;    /* workspace coordinates of cell (0, 0)'s centre */
    uint8_t *painted; /* nx * ny, cell (i, j) at i * ny + j: bit 0 painted, bit 1 in the rim (the last shape's grid) */
    /* The shape's cells, row j (fixed y) at spans[span_at[j] .. span_at[j + 1]): pairs [i_lo, i_hi). */
    long *spans;
    size_t *span_at;
    dp_shape_t shape;
} grid_t;

struct dp_metrics_acc {
    long n;       /* rows the run will have: the thirds of the feedback shares depend on it */
    long pushed;  /* rows seen */
    int n_shapes; /* 1, or 2 with a switch */
    /* feedback */
    long us_first, us_last, us_any, outside, episodes, run;
    double sum, sum2;
    /* anticipations */
    long anticipations, first_anticipation;
    /* coverage and spill: cells counted as they are first painted */
    grid_t g[2];
    long painted, spilled, inside_cells, covered, rim_cells, rim_covered;
    double prev_x, prev_y;
    int prev_shape;
};

static int cell_inside(const grid_t *g, int i, int j)
{
    for (size_t k = g->span_at[j]; k < g->span_at[j + 1]; k += 2)
        if (i >= g->spans[k] && i < g->spans[k + 1])
            return 1;
    return 0;
}

/* The grid over the working area plus the stroke's half width on each side, and the shape's cells on it. */
static int grid_init(grid_t *g, const dp_metrics_def_t *def, const dp_shape_def_t *sc)
{
    memset(g, 0, sizeof *g);
    if (dp_shape_init(&g->shape, sc) != DP_SHAPE_OK)
        return -1;
    g->x0 = -0.5 * def->area_size[0] - DP_STROKE_WIDTH_M;
    g->y0 = -0.5 * def->area_size[1] - DP_STROKE_WIDTH_M;
    g->nx = (int)ceil((def->area_size[0] + 2 * DP_STROKE_WIDTH_M) / GRID_CELL_M) + 1;
    g->ny = (int)ceil((def->area_size[1] + 2 * DP_STROKE_WIDTH_M) / GRID_CELL_M) + 1;
    g->painted = calloc((size_t)g->nx * (size_t)g->ny, 1);
    g->span_at = malloc(((size_t)g->ny + 1) * sizeof *g->span_at);
    size_t cap = 4 * (size_t)g->ny, used = 0;
    g->spans = malloc(cap * sizeof *g->spans);
    if (!g->painted || !g->span_at || !g->spans)
        return -1;
    for (int j = 0; j < g->ny; ++j) {
        long row[2 * DP_SHAPE_MAX_SPANS];
        /* the cell centres exactly as the painting computes them: x0 + i * cell, y0 + j * cell */
        size_t m = dp_shape_row_spans(&g->shape, g->y0 + j * GRID_CELL_M, g->x0, GRID_CELL_M, g->nx, row);
        if (used + 2 * m > cap) {
            long *bigger = realloc(g->spans, 2 * (cap + 2 * m) * sizeof *g->spans);
            if (!bigger)
                return -1;
            g->spans = bigger;
            cap = 2 * (cap + 2 * m);
        }
        g->span_at[j] = used;
        memcpy(g->spans + used, row, 2 * m * sizeof *row);
        used += 2 * m;
    }
    g->span_at[g->ny] = used;
    return 0;
}

static void grid_free(grid_t *g)
{
    free(g->painted);
    free(g->spans);
    free(g->span_at);
}

/* Marks every cell whose centre lies within radius of the segment a-b (a capsule: round caps); counts new cells. */
static void paint_segment(dp_metrics_acc_t *acc, int s, const double a[2], const double b[2], double radius)
{
    grid_t *g = &acc->g[s];
    double lo[2] = {fmin(a[0], b[0]) - radius, fmin(a[1], b[1]) - radius};
    double hi[2] = {fmax(a[0], b[0]) + radius, fmax(a[1], b[1]) + radius};
    int i0 = (int)floor((lo[0] - g->x0) / GRID_CELL_M), i1 = (int)ceil((hi[0] - g->x0) / GRID_CELL_M);
    int j0 = (int)floor((lo[1] - g->y0) / GRID_CELL_M), j1 = (int)ceil((hi[1] - g->y0) / GRID_CELL_M);
    i0 = i0 < 0 ? 0 : i0;
    j0 = j0 < 0 ? 0 : j0;
    i1 = i1 >= g->nx ? g->nx - 1 : i1;
    j1 = j1 >= g->ny ? g->ny - 1 : j1;
    const double dx = b[0] - a[0], dy = b[1] - a[1], len2 = dx * dx + dy * dy, r2 = radius * radius;
    const int last = acc->n_shapes - 1;
    for (int i = i0; i <= i1; ++i)
        for (int j = j0; j <= j1; ++j) {
            uint8_t *cell = &g->painted[(size_t)i * (size_t)g->ny + (size_t)j];
            if (*cell & 1u)
                continue;
            double px = g->x0 + i * GRID_CELL_M - a[0], py = g->y0 + j * GRID_CELL_M - a[1];
            double t = len2 > 0 ? (px * dx + py * dy) / len2 : 0.0;
            t = t < 0 ? 0 : (t > 1 ? 1 : t);
            double ex = px - t * dx, ey = py - t * dy;
            if (ex * ex + ey * ey <= r2) {
                const int in = cell_inside(g, i, j);
                ++acc->painted;
                acc->spilled += !in;
                acc->covered += s == last && in;
                acc->rim_covered += s == last && (*cell & 2u);
                *cell |= 1u;
            }
        }
}

/*
 * The rim (summary.csv's rim_coverage): the inside cells whose centre lies within DP_RIM_BAND_M of the border, by
 * dp_shape_distance. The distance to the border is 1-Lipschitz, so a square block of cells whose centre lies at d
 * holds no rim cell when d - r >= band and only rim cells (of those inside) when d + r < band, r the block's
 * half-diagonal; only the blocks that straddle the band's inner edge are split, down to single cells, where the test
 * is the per-cell one. The same cells as testing every inside cell (tests/test_experiment.c checks it on five
 * shapes), with about 40 times fewer distances on the default square: the per-cell test took most of a short run's
 * set-up. RIM_SLACK_M keeps d's rounding (< 1e-15 m) out of the block decisions.
 */
#define RIM_BLOCK 64     /* cells on a side of the first blocks (16 mm) */
#define RIM_SLACK_M 1e-9 /* m */

/* Marks the inside cells of the block's rows j0 .. j1 - 1 and columns i0 .. i1 - 1 as rim; their count. */
static long mark_rim_block(grid_t *g, int i0, int i1, int j0, int j1)
{
    long n = 0;
    for (int j = j0; j < j1; ++j)
        for (size_t k = g->span_at[j]; k < g->span_at[j + 1]; k += 2) {
            const long lo = g->spans[k] > i0 ? g->spans[k] : i0, hi = g->spans[k + 1] < i1 ? g->spans[k + 1] : i1;
            for (long i = lo; i < hi; ++i)
                g->painted[(size_t)i * (size_t)g->ny + (size_t)j] = 2u;
            n += hi > lo ? hi - lo : 0;
        }
    return n;
}

/* The rim's cells of the block of size x size cells at (i0, j0) (clipped to the grid): marked, and their count. */
static long mark_rim(grid_t *g, int i0, int j0, int size)
{
    const int i1 = i0 + size < g->nx ? i0 + size : g->nx, j1 = j0 + size < g->ny ? j0 + size : g->ny;
    if (i0 >= i1 || j0 >= j1)
        return 0;
    if (size == 1) {
        const double c[2] = {g->x0 + (double)i0 * GRID_CELL_M, g->y0 + j0 * GRID_CELL_M};
        if (!cell_inside(g, i0, j0) || !(dp_shape_distance(&g->shape, c) < DP_RIM_BAND_M))
            return 0;
        g->painted[(size_t)i0 * (size_t)g->ny + (size_t)j0] = 2u;
        return 1;
    }
    const double half = 0.5 * (size - 1) * GRID_CELL_M;
    const double c[2] = {g->x0 + (double)i0 * GRID_CELL_M + half, g->y0 + j0 * GRID_CELL_M + half};
    const double d = dp_shape_distance(&g->shape, c), r = half * 1.4142135623730951;
    if (d - r >= DP_RIM_BAND_M + RIM_SLACK_M)
        return 0;
    if (d + r < DP_RIM_BAND_M - RIM_SLACK_M)
        return mark_rim_block(g, i0, i1, j0, j1);
    const int h = size / 2;
    return mark_rim(g, i0, j0, h) + mark_rim(g, i0 + h, j0, h) + mark_rim(g, i0, j0 + h, h) +
           mark_rim(g, i0 + h, j0 + h, h);
}

dp_metrics_acc_t *dp_metrics_acc_create(const dp_metrics_def_t *def, long n_rows)
{
    dp_metrics_acc_t *a = calloc(1, sizeof *a);
    if (!a)
        return NULL;
    a->n = n_rows;
    a->n_shapes = def->n_shapes == 2 ? 2 : 1;
    a->first_anticipation = -1;
    a->prev_shape = -1;
    if (grid_init(&a->g[0], def, &def->shapes[0]) != 0 ||
        (a->n_shapes == 2 && grid_init(&a->g[1], def, &def->shapes[1]) != 0)) {
        dp_metrics_acc_destroy(a);
        return NULL;
    }
    grid_t *g = &a->g[a->n_shapes - 1];
    for (int j = 0; j < g->ny; ++j)
        for (size_t k = g->span_at[j]; k < g->span_at[j + 1]; k += 2)
            a->inside_cells += g->spans[k + 1] - g->spans[k];
    for (int i = 0; i < g->nx; i += RIM_BLOCK)
        for (int j = 0; j < g->ny; j += RIM_BLOCK)
            a->rim_cells += mark_rim(g, i, j, RIM_BLOCK);
    return a;
}

void dp_metrics_acc_cells(const dp_metrics_acc_t *a, long *inside, long *rim)
{
    *inside = a->inside_cells;
    *rim = a->rim_cells;
}

void dp_metrics_acc_destroy(dp_metrics_acc_t *a)
{
    if (!a)
        return;
    grid_free(&a->g[0]);
    grid_free(&a->g[1]);
    free(a);
}

void dp_metrics_acc_push(dp_metrics_acc_t *a, const dp_trace_row_t *r)
{
    const long k = a->pushed++, third = a->n / 3;
    const int on = r->us > 0.0;
    a->us_any += on;
    a->us_first += on && k < third;
    a->us_last += on && k >= a->n - third;
    a->outside += !r->inside;
    if (on) {
        ++a->run;
    } else if (a->run > 0) {
        ++a->episodes;
        a->sum += (double)a->run;
        a->sum2 += (double)a->run * (double)a->run;
        a->run = 0;
    }
    if (r->issued == 1 && r->mode == DP_MODE_HOME_ANTICIP) {
        if (a->first_anticipation < 0)
            a->first_anticipation = r->k;
        ++a->anticipations;
    }
    /* the stroke from the previous row while the same shape was shown (a dot at the first row of a shape) */
    const int s = r->shape_index > 0 && a->n_shapes == 2 ? 1 : 0;
    const double p[2] = {r->shape_index == a->prev_shape ? a->prev_x : r->x,
                         r->shape_index == a->prev_shape ? a->prev_y : r->y};
    const double q[2] = {r->x, r->y};
    paint_segment(a, s, p, q, 0.5 * DP_STROKE_WIDTH_M);
    a->prev_x = r->x;
    a->prev_y = r->y;
    a->prev_shape = r->shape_index;
}

int dp_metrics_acc_result(const dp_metrics_acc_t *a, dp_metrics_t *m)
{
    memset(m, 0, sizeof *m);
    if (a->pushed != a->n)
        return -1;
    long episodes = a->episodes;
    double sum = a->sum, sum2 = a->sum2;
    if (a->run > 0) { /* an episode still open at the last row ends there */
        ++episodes;
        sum += (double)a->run;
        sum2 += (double)a->run * (double)a->run;
    }
    const long n = a->n, third = n / 3;
    m->iterations = n;
    m->us_episodes = episodes;
    m->us_width_mean = episodes > 0 ? sum / (double)episodes : 0.0;
    m->us_width_std =
        episodes > 1 ? sqrt(fmax(0.0, (sum2 - sum * sum / (double)episodes) / (double)(episodes - 1))) : 0.0;
    m->us_frac = share(a->us_any, n);
    m->us_frac_first = share(a->us_first, third);
    m->us_frac_last = share(a->us_last, third);
    m->outside_frac = share(a->outside, n);
    m->anticipations = a->anticipations;
    m->first_anticipation = a->first_anticipation;
    m->coverage = share(a->covered, a->inside_cells);
    m->spill = share(a->spilled, a->painted);
    m->rim_coverage = share(a->rim_covered, a->rim_cells);
    return 0;
}

int dp_metrics_compute(const dp_trace_t *t, const dp_metrics_def_t *def, dp_metrics_t *m)
{
    memset(m, 0, sizeof *m);
    dp_metrics_acc_t *a = dp_metrics_acc_create(def, (long)t->n);
    if (!a)
        return -1;
    for (size_t k = 0; k < t->n; ++k)
        dp_metrics_acc_push(a, &t->rows[k]);
    int rc = dp_metrics_acc_result(a, m);
    dp_metrics_acc_destroy(a);
    return rc;
}
