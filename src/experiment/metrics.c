/* The metrics of a run (model.md §3), from its trace: feedback episodes, outside share, coverage, spill, anticipations.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/experiment.h"
#include "dacpaint/shape.h"

#define GRID_CELL_M 0.00025 /* raster cell for coverage and spill, m: 1/20 of the stroke width */

static double share(long count, long n)
{
    return n > 0 ? (double)count / (double)n : 0.0;
}

static void feedback_metrics(const dp_trace_t *t, dp_metrics_t *m)
{
    const long n = (long)t->n;
    long third = n / 3, us_first = 0, us_last = 0, us_any = 0, outside = 0;
    long episodes = 0, run = 0;
    double sum = 0, sum2 = 0;
    for (long k = 0; k < n; ++k) {
        const dp_trace_row_t *r = &t->rows[k];
        int on = r->us > 0.0;
        us_any += on;
        us_first += on && k < third;
        us_last += on && k >= n - third;
        outside += !r->inside;
        if (on)
            ++run;
        if (run > 0 && (!on || k == n - 1)) {
            ++episodes;
            sum += (double)run;
            sum2 += (double)run * (double)run;
            run = 0;
        }
    }
    m->iterations = n;
    m->us_episodes = episodes;
    m->us_width_mean = episodes > 0 ? sum / (double)episodes : 0.0;
    m->us_width_std =
        episodes > 1 ? sqrt(fmax(0.0, (sum2 - sum * sum / (double)episodes) / (double)(episodes - 1))) : 0.0;
    m->us_frac = share(us_any, n);
    m->us_frac_first = share(us_first, third);
    m->us_frac_last = share(us_last, third);
    m->outside_frac = share(outside, n);
}

/* Fresh go_home movements by the CR alone: rows that issued a new movement (not a re-issue) going home by anticipation.
 */
static void anticipation_metrics(const dp_trace_t *t, dp_metrics_t *m)
{
    m->anticipations = 0;
    m->first_anticipation = -1;
    for (size_t k = 0; k < t->n; ++k) {
        const dp_trace_row_t *r = &t->rows[k];
        if (r->issued == 1 && r->mode == DP_MODE_HOME_ANTICIP) {
            if (m->first_anticipation < 0)
                m->first_anticipation = r->k;
            ++m->anticipations;
        }
    }
}

typedef struct {
    int nx, ny;
    double x0, y0; /* workspace coordinates of cell (0, 0)'s centre */
    uint8_t *painted;
} grid_t;

/* Marks every cell whose centre lies within radius of the segment a-b (a capsule: round caps). */
static void paint_segment(grid_t *g, const double a[2], const double b[2], double radius)
{
    double lo[2] = {fmin(a[0], b[0]) - radius, fmin(a[1], b[1]) - radius};
    double hi[2] = {fmax(a[0], b[0]) + radius, fmax(a[1], b[1]) + radius};
    int i0 = (int)floor((lo[0] - g->x0) / GRID_CELL_M), i1 = (int)ceil((hi[0] - g->x0) / GRID_CELL_M);
    int j0 = (int)floor((lo[1] - g->y0) / GRID_CELL_M), j1 = (int)ceil((hi[1] - g->y0) / GRID_CELL_M);
    i0 = i0 < 0 ? 0 : i0;
    j0 = j0 < 0 ? 0 : j0;
    i1 = i1 >= g->nx ? g->nx - 1 : i1;
    j1 = j1 >= g->ny ? g->ny - 1 : j1;
    const double dx = b[0] - a[0], dy = b[1] - a[1], len2 = dx * dx + dy * dy, r2 = radius * radius;
    for (int i = i0; i <= i1; ++i)
        for (int j = j0; j <= j1; ++j) {
            double px = g->x0 + i * GRID_CELL_M - a[0], py = g->y0 + j * GRID_CELL_M - a[1];
            double s = len2 > 0 ? (px * dx + py * dy) / len2 : 0.0;
            s = s < 0 ? 0 : (s > 1 ? 1 : s);
            double ex = px - s * dx, ey = py - s * dy;
            if (ex * ex + ey * ey <= r2)
                g->painted[(size_t)i * (size_t)g->ny + (size_t)j] = 1;
        }
}

static int coverage_metrics(const dp_trace_t *t, const dp_config_t *cfg, dp_metrics_t *m)
{
    const int n_shapes = cfg->has_switch ? 2 : 1;
    dp_shape_t shape[2];
    if (dp_shape_init(&shape[0], &cfg->shape) != DP_SHAPE_OK)
        return -1;
    if (n_shapes == 2 && dp_shape_init(&shape[1], &cfg->switch_shape) != DP_SHAPE_OK)
        return -1;
    grid_t g[2];
    memset(g, 0, sizeof g);
    int status = 0;
    for (int s = 0; s < n_shapes; ++s) {
        /* The grid spans the working area plus the stroke's half width on each side. */
        g[s].x0 = -0.5 * cfg->ws_size[0] - DP_STROKE_WIDTH_M;
        g[s].y0 = -0.5 * cfg->ws_size[1] - DP_STROKE_WIDTH_M;
        g[s].nx = (int)ceil((cfg->ws_size[0] + 2 * DP_STROKE_WIDTH_M) / GRID_CELL_M) + 1;
        g[s].ny = (int)ceil((cfg->ws_size[1] + 2 * DP_STROKE_WIDTH_M) / GRID_CELL_M) + 1;
        g[s].painted = calloc((size_t)g[s].nx * (size_t)g[s].ny, 1);
        if (!g[s].painted)
            status = -1;
    }
    if (status == 0) {
        for (size_t k = 0; k < t->n; ++k) {
            const dp_trace_row_t *r = &t->rows[k];
            const dp_trace_row_t *p = k > 0 && t->rows[k - 1].shape_index == r->shape_index ? &t->rows[k - 1] : r;
            const int s = r->shape_index > 0 && n_shapes == 2 ? 1 : 0;
            const double a[2] = {p->x, p->y}, b[2] = {r->x, r->y};
            paint_segment(&g[s], a, b, 0.5 * DP_STROKE_WIDTH_M);
        }
        long painted = 0, spilled = 0, inside_cells = 0, covered = 0;
        const int last = n_shapes - 1;
        for (int s = 0; s < n_shapes; ++s)
            for (int i = 0; i < g[s].nx; ++i)
                for (int j = 0; j < g[s].ny; ++j) {
                    const double c[2] = {g[s].x0 + i * GRID_CELL_M, g[s].y0 + j * GRID_CELL_M};
                    const int in = dp_shape_contains(&shape[s], c);
                    const int on = g[s].painted[(size_t)i * (size_t)g[s].ny + (size_t)j];
                    painted += on;
                    spilled += on && !in;
                    if (s == last) {
                        inside_cells += in;
                        covered += on && in;
                    }
                }
        m->coverage = share(covered, inside_cells);
        m->spill = share(spilled, painted);
    }
    for (int s = 0; s < n_shapes; ++s)
        free(g[s].painted);
    return status;
}

int dp_metrics_compute(const dp_trace_t *t, const dp_config_t *cfg, dp_metrics_t *m)
{
    memset(m, 0, sizeof *m);
    feedback_metrics(t, m);
    anticipation_metrics(t, m);
    return coverage_metrics(t, cfg, m);
}
