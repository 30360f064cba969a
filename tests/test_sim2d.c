/* Tests of the simulated world: RNG, table shapes and readings, the teacher, the Box2D arm under the Cartesian
 * controller. */
#include <CUnit/CUnit.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/experiment.h"
#include "dacpaint/icub_kin.h"
#include "dacpaint/reactable.h"
#include "dacpaint/rng.h"
#include "dacpaint/shape.h"
#include "dacpaint/sim2d.h"
#include "dacpaint/teacher.h"
#include "support/cu_run.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* ---------------------------------------------------------------- RNG */

static void test_rng_reference_vector(void)
{
    /* pcg32-demo of the reference implementation: pcg32_srandom_r(&rng, 42u, 54u). */
    static const uint32_t expect[6] = {0xa15c02b7u, 0x7b47f409u, 0xba1d3330u, 0x83d2f293u, 0xbfa4784bu, 0xcbed606eu};
    dp_rng_t r;
    dp_rng_seed(&r, 42u, 54u);
    for (int i = 0; i < 6; i++)
        CU_ASSERT_EQUAL(dp_rng_u32(&r), expect[i]);
}

static void test_rng_streams_and_seeds(void)
{
    dp_rng_t a, b, c, d;
    dp_rng_seed(&a, 7u, DP_RNG_STREAM_TEACHER);
    dp_rng_seed(&b, 7u, DP_RNG_STREAM_TEACHER);
    dp_rng_seed(&c, 7u, DP_RNG_STREAM_SENSOR);
    dp_rng_seed(&d, 8u, DP_RNG_STREAM_TEACHER);
    int same_ab = 1, same_ac = 0, same_ad = 0;
    double sxy = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, syy = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; i++) {
        uint32_t va = dp_rng_u32(&a), vb = dp_rng_u32(&b), vc = dp_rng_u32(&c), vd = dp_rng_u32(&d);
        same_ab &= va == vb;
        same_ac += va == vc;
        same_ad += va == vd;
        double x = va / 4294967296.0, y = vc / 4294967296.0;
        sx += x, sy += y, sxy += x * y, sxx += x * x, syy += y * y;
    }
    CU_ASSERT(same_ab);
    CU_ASSERT(same_ac < 5);
    CU_ASSERT(same_ad < 5);
    double cov = sxy / n - (sx / n) * (sy / n);
    double corr = cov / sqrt((sxx / n - (sx / n) * (sx / n)) * (syy / n - (sy / n) * (sy / n)));
    CU_ASSERT(fabs(corr) < 0.01); /* 1/sqrt(n) = 0.0022 */
}

static void test_rng_uniform_moments(void)
{
    dp_rng_t r;
    dp_rng_seed(&r, 12345u, 3u);
    const int n = 1000000;
    double s1 = 0.0, s2 = 0.0, lo = 1.0, hi = 0.0;
    long bins[10] = {0};
    for (int i = 0; i < n; i++) {
        double u = dp_rng_uniform(&r);
        CU_ASSERT_FATAL(u >= 0.0 && u < 1.0);
        s1 += u;
        s2 += u * u;
        lo = fmin(lo, u);
        hi = fmax(hi, u);
        bins[(int)(u * 10.0)]++;
    }
    double mean = s1 / n, var = s2 / n - mean * mean;
    CU_ASSERT(fabs(mean - 0.5) < 0.0015);       /* sd of the mean 0.00029 */
    CU_ASSERT(fabs(var - 1.0 / 12.0) < 0.0008); /* sd 0.000075 */
    CU_ASSERT(lo < 1e-5 && hi > 1.0 - 1e-5);
    double chi2 = 0.0;
    for (int b = 0; b < 10; b++) {
        double e = n / 10.0;
        chi2 += (bins[b] - e) * (bins[b] - e) / e;
    }
    CU_ASSERT(chi2 < 30.0); /* 9 dof: p < 0.0005 above 30 */
}

static void test_rng_normal_moments(void)
{
    dp_rng_t r;
    dp_rng_seed(&r, 999u, 4u);
    const int n = 1000000;
    double s1 = 0.0, s2 = 0.0, s3 = 0.0, s4 = 0.0;
    long within1 = 0;
    for (int i = 0; i < n; i++) {
        double z = dp_rng_normal(&r);
        CU_ASSERT_FATAL(isfinite(z));
        s1 += z, s2 += z * z, s3 += z * z * z, s4 += z * z * z * z;
        within1 += fabs(z) < 1.0;
    }
    double mean = s1 / n, var = s2 / n - mean * mean;
    CU_ASSERT(fabs(mean) < 0.005);        /* sd 0.001 */
    CU_ASSERT(fabs(var - 1.0) < 0.007);   /* sd 0.0014 */
    CU_ASSERT(fabs(s3 / n) < 0.015);      /* skewness, sd 0.0024 */
    CU_ASSERT(fabs(s4 / n - 3.0) < 0.03); /* kurtosis, sd 0.0049 */
    CU_ASSERT(fabs((double)within1 / n - 0.682689) < 0.003);
    dp_rng_seed(&r, 999u, 4u);
    double g = dp_rng_gauss(&r, 2.0, 0.5);
    dp_rng_seed(&r, 999u, 4u);
    CU_ASSERT_DOUBLE_EQUAL(g, 2.0 + 0.5 * dp_rng_normal(&r), 1e-15);
}

/* ---------------------------------------------------------------- shapes */

static dp_shape_def_t poly_cfg(size_t n, const double (*v)[2], int reverse)
{
    dp_shape_def_t c;
    memset(&c, 0, sizeof c);
    c.type = DP_SHAPE_POLYGON;
    c.n_vertices = n;
    for (size_t i = 0; i < n; i++) {
        size_t j = reverse ? n - 1 - i : i;
        c.vertices[i][0] = v[j][0];
        c.vertices[i][1] = v[j][1];
    }
    return c;
}

static dp_shape_def_t simple_cfg(dp_shape_type_t type, double cx, double cy, double size)
{
    dp_shape_def_t c;
    memset(&c, 0, sizeof c);
    c.type = type;
    c.center[0] = cx;
    c.center[1] = cy;
    c.size = size;
    return c;
}

/* Test shapes in workspace coordinates (m). */
static const double k_convex[5][2] = {{-0.05, -0.04}, {0.04, -0.05}, {0.06, 0.01}, {0.01, 0.06}, {-0.06, 0.03}};
/* An arrow-like concave outline with a deep notch. */
static const double k_concave[8][2] = {{-0.06, -0.06}, {0.06, -0.06},  {0.06, 0.06},  {0.0, 0.06},
                                       {0.0, -0.01},   {-0.02, -0.01}, {-0.02, 0.05}, {-0.06, 0.05}};
/* A star: concave at every other vertex. */
static void star(double v[10][2])
{
    for (int i = 0; i < 10; i++) {
        double r = (i % 2) ? 0.02 : 0.06;
        double a = PI / 2 + i * PI / 5;
        v[i][0] = 0.01 + r * cos(a);
        v[i][1] = -0.02 + r * sin(a);
    }
}

/* Winding number of the boundary around p (Sunday's crossing test with orientation): independent of the even-odd rule.
 */
static int winding(const dp_shape_t *s, const double p[2])
{
    int w = 0;
    for (size_t i = 0; i < s->n; i++) {
        const double *a = s->v[i], *b = s->v[(i + 1) % s->n];
        double is_left = (b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1]);
        if (a[1] <= p[1]) {
            if (b[1] > p[1] && is_left > 0)
                w++;
        } else if (b[1] <= p[1] && is_left < 0) {
            w--;
        }
    }
    return w;
}

/* Brute-force distance: dense samples of the boundary (spacing h); true distance lies in [brute - h/2, brute]. */
static double brute_distance(const dp_shape_t *s, const double p[2], double h)
{
    double best = INFINITY;
    if (s->type == DP_SHAPE_CIRCLE) {
        int m = (int)ceil(2 * PI * s->radius / h);
        for (int k = 0; k < m; k++) {
            double a = 2 * PI * k / m;
            double q[2] = {s->center[0] + s->radius * cos(a), s->center[1] + s->radius * sin(a)};
            best = fmin(best, hypot(p[0] - q[0], p[1] - q[1]));
        }
        return best;
    }
    for (size_t i = 0; i < s->n; i++) {
        const double *a = s->v[i], *b = s->v[(i + 1) % s->n];
        double len = hypot(b[0] - a[0], b[1] - a[1]);
        int m = (int)ceil(len / h);
        for (int k = 0; k <= m; k++) {
            double t = (double)k / m;
            double q[2] = {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])};
            best = fmin(best, hypot(p[0] - q[0], p[1] - q[1]));
        }
    }
    return best;
}

typedef struct {
    const char *name;
    dp_shape_def_t cfg;
} named_shape_t;

static int all_shapes(named_shape_t out[8])
{
    double st[10][2];
    star(st);
    out[0] = (named_shape_t){"square", simple_cfg(DP_SHAPE_SQUARE, 0.01, -0.02, 0.10)};
    out[1] = (named_shape_t){"circle", simple_cfg(DP_SHAPE_CIRCLE, -0.02, 0.03, 0.08)};
    out[2] = (named_shape_t){"convex ccw", poly_cfg(5, k_convex, 0)};
    out[3] = (named_shape_t){"convex cw", poly_cfg(5, k_convex, 1)};
    out[4] = (named_shape_t){"concave ccw", poly_cfg(8, k_concave, 0)};
    out[5] = (named_shape_t){"concave cw", poly_cfg(8, k_concave, 1)};
    out[6] = (named_shape_t){"star ccw", poly_cfg(10, (const double(*)[2])st, 0)};
    out[7] = (named_shape_t){"star cw", poly_cfg(10, (const double(*)[2])st, 1)};
    return 8;
}

static void random_point_near(const dp_shape_t *s, dp_rng_t *r, double p[2])
{
    const double margin = 0.03; /* m beyond the bounding box */
    p[0] = s->lo[0] - margin + (s->hi[0] - s->lo[0] + 2 * margin) * dp_rng_uniform(r);
    p[1] = s->lo[1] - margin + (s->hi[1] - s->lo[1] + 2 * margin) * dp_rng_uniform(r);
}

static void test_shape_distance_brute_force(void)
{
    named_shape_t sh[8];
    int ns = all_shapes(sh);
    dp_rng_t r;
    dp_rng_seed(&r, 2024u, 11u);
    const double h = 2e-6; /* m, boundary sample spacing */
    for (int k = 0; k < ns; k++) {
        dp_shape_t s;
        CU_ASSERT_EQUAL_FATAL(dp_shape_init(&s, &sh[k].cfg), DP_SHAPE_OK);
        double worst = 0.0;
        for (int i = 0; i < 60; i++) {
            double p[2];
            random_point_near(&s, &r, p);
            double d = dp_shape_distance(&s, p);
            double b = brute_distance(&s, p, h);
            CU_ASSERT(d <= b + 1e-12);
            CU_ASSERT(d >= b - 0.5 * h - 1e-12);
            worst = fmax(worst, fabs(d - b));
        }
        /* Points exactly on the boundary are at distance 0. */
        if (s.type != DP_SHAPE_CIRCLE) {
            double m[2] = {0.5 * (s.v[0][0] + s.v[1][0]), 0.5 * (s.v[0][1] + s.v[1][1])};
            CU_ASSERT(dp_shape_distance(&s, m) < 1e-15);
            CU_ASSERT(dp_shape_distance(&s, s.v[2]) == 0.0);
        } else {
            CU_ASSERT_DOUBLE_EQUAL(dp_shape_distance(&s, s.center), s.radius, 1e-15);
        }
        printf("\n    %-12s max |exact - brute| = %.2g m", sh[k].name, worst);
    }
}

static void test_shape_contains_vs_winding(void)
{
    named_shape_t sh[8];
    int ns = all_shapes(sh);
    dp_rng_t r;
    dp_rng_seed(&r, 77u, 12u);
    for (int k = 0; k < ns; k++) {
        dp_shape_t s;
        CU_ASSERT_EQUAL_FATAL(dp_shape_init(&s, &sh[k].cfg), DP_SHAPE_OK);
        int n_in = 0, n_mismatch = 0;
        const int n = 20000;
        for (int i = 0; i < n; i++) {
            double p[2];
            random_point_near(&s, &r, p);
            bool in = dp_shape_contains(&s, p);
            bool ref;
            if (s.type == DP_SHAPE_CIRCLE)
                ref = hypot(p[0] - s.center[0], p[1] - s.center[1]) < s.radius;
            else
                ref = winding(&s, p) != 0;
            n_mismatch += in != ref;
            n_in += in;
            /* Outside the bounding box means outside. */
            if (p[0] < s.lo[0] || p[0] > s.hi[0] || p[1] < s.lo[1] || p[1] > s.hi[1])
                CU_ASSERT(!in);
        }
        CU_ASSERT_EQUAL(n_mismatch, 0);
        /* Monte Carlo area from point-in-shape agrees with the exact area (4 sd). */
        double box = (s.hi[0] - s.lo[0] + 0.06) * (s.hi[1] - s.lo[1] + 0.06);
        double frac = (double)n_in / n, sd = sqrt(frac * (1 - frac) / n);
        CU_ASSERT(fabs(frac * box - dp_shape_area(&s)) < 4 * sd * box);
    }
}

/*
 * Raster rows: dp_shape_row_spans gives, cell for cell, what dp_shape_contains says, on rasters
 * whose cell centres fall exactly on vertices and edges (0.25 mm cells over shapes on a mm grid)
 * and on offset ones; the spans are sorted and disjoint.
 */
static void test_shape_row_spans(void)
{
    named_shape_t sh[8];
    int ns = all_shapes(sh);
    long cells = 0, inside = 0, mismatch = 0;
    for (int k = 0; k < ns; k++) {
        dp_shape_t s;
        CU_ASSERT_EQUAL_FATAL(dp_shape_init(&s, &sh[k].cfg), DP_SHAPE_OK);
        for (int off = 0; off < 3; off++) {
            const double cell = off == 2 ? 0.000317 : 0.00025;
            const double x0 = s.lo[0] - 0.01 + (off == 1 ? 0.0000123 : 0.0), y0 = s.lo[1] - 0.01;
            const long nx = (long)((s.hi[0] - s.lo[0] + 0.02) / cell) + 1;
            const long ny = (long)((s.hi[1] - s.lo[1] + 0.02) / cell) + 1;
            for (long j = 0; j < ny; j++) {
                const double y = y0 + (double)j * cell;
                long sp[2 * DP_SHAPE_MAX_SPANS];
                size_t m = dp_shape_row_spans(&s, y, x0, cell, nx, sp);
                CU_ASSERT(m <= DP_SHAPE_MAX_SPANS);
                for (size_t q = 0; q < m; q++) {
                    CU_ASSERT(sp[2 * q] < sp[2 * q + 1]);
                    CU_ASSERT(q == 0 || sp[2 * q - 1] < sp[2 * q]);
                }
                size_t q = 0;
                for (long i = 0; i < nx; i++) {
                    while (q < m && i >= sp[2 * q + 1])
                        q++;
                    const bool by_span = q < m && i >= sp[2 * q];
                    const double p[2] = {x0 + (double)i * cell, y};
                    const bool in = dp_shape_contains(&s, p);
                    mismatch += by_span != in;
                    inside += in;
                    cells++;
                }
            }
        }
    }
    printf("\n    %ld cells, %ld inside, %ld differ", cells, inside, mismatch);
    CU_ASSERT_EQUAL(mismatch, 0);
    CU_ASSERT(inside > 0);
}

static void test_shape_known_points_area_bbox(void)
{
    dp_shape_t s;
    dp_shape_def_t c = simple_cfg(DP_SHAPE_SQUARE, 0.01, -0.02, 0.10);
    CU_ASSERT_EQUAL_FATAL(dp_shape_init(&s, &c), DP_SHAPE_OK);
    CU_ASSERT(dp_shape_contains(&s, (double[2]){0.01, -0.02}));
    CU_ASSERT(dp_shape_contains(&s, (double[2]){0.0599, 0.0299}));
    CU_ASSERT(!dp_shape_contains(&s, (double[2]){0.0601, 0.0}));
    CU_ASSERT(!dp_shape_contains(&s, (double[2]){0.0, -0.0701}));
    CU_ASSERT_DOUBLE_EQUAL(dp_shape_distance(&s, (double[2]){0.01, -0.02}), 0.05, 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(dp_shape_distance(&s, (double[2]){0.09, 0.06}), hypot(0.03, 0.03), 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(dp_shape_area(&s), 0.01, 1e-15);
    double lo[2], hi[2];
    dp_shape_bbox(&s, lo, hi);
    CU_ASSERT_DOUBLE_EQUAL(lo[0], -0.04, 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(lo[1], -0.07, 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(hi[0], 0.06, 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(hi[1], 0.03, 1e-15);

    c = simple_cfg(DP_SHAPE_CIRCLE, -0.02, 0.03, 0.08);
    CU_ASSERT_EQUAL_FATAL(dp_shape_init(&s, &c), DP_SHAPE_OK);
    CU_ASSERT(dp_shape_contains(&s, (double[2]){-0.02 + 0.0399, 0.03}));
    CU_ASSERT(!dp_shape_contains(&s, (double[2]){-0.02 + 0.0401, 0.03}));
    CU_ASSERT(!dp_shape_contains(&s, (double[2]){-0.02 + 0.03, 0.03 + 0.03})); /* 0.0424 from the centre */
    CU_ASSERT_DOUBLE_EQUAL(dp_shape_distance(&s, (double[2]){0.03, 0.03}), 0.01, 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(dp_shape_area(&s), PI * 0.04 * 0.04, 1e-15);
    dp_shape_bbox(&s, lo, hi);
    CU_ASSERT_DOUBLE_EQUAL(lo[0], -0.06, 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(hi[1], 0.07, 1e-15);

    for (int rev = 0; rev < 2; rev++) {
        c = poly_cfg(8, k_concave, rev);
        CU_ASSERT_EQUAL_FATAL(dp_shape_init(&s, &c), DP_SHAPE_OK);
        CU_ASSERT(dp_shape_contains(&s, (double[2]){0.03, 0.0}));    /* right block */
        CU_ASSERT(dp_shape_contains(&s, (double[2]){-0.04, 0.04}));  /* left arm */
        CU_ASSERT(!dp_shape_contains(&s, (double[2]){-0.01, 0.03})); /* in the notch */
        CU_ASSERT(dp_shape_contains(&s, (double[2]){-0.01, -0.03})); /* below the notch */
        CU_ASSERT_DOUBLE_EQUAL(dp_shape_distance(&s, (double[2]){-0.01, 0.03}), 0.01, 1e-15);
        /* 0.12 x 0.12 minus the notch 0.02 x 0.07 and the top-left gap 0.04 x 0.01 */
        CU_ASSERT_DOUBLE_EQUAL(dp_shape_area(&s), 0.0144 - 0.0014 - 0.0004, 1e-15);
        dp_shape_bbox(&s, lo, hi);
        CU_ASSERT_DOUBLE_EQUAL(lo[0], -0.06, 0.0);
        CU_ASSERT_DOUBLE_EQUAL(hi[1], 0.06, 0.0);
    }
    /* A point level with a vertex: the half-open rule counts the vertex once. */
    c = poly_cfg(5, k_convex, 0);
    CU_ASSERT_EQUAL_FATAL(dp_shape_init(&s, &c), DP_SHAPE_OK);
    CU_ASSERT(dp_shape_contains(&s, (double[2]){0.0, 0.01}));
    CU_ASSERT(!dp_shape_contains(&s, (double[2]){0.07, 0.01}));
    CU_ASSERT(!dp_shape_contains(&s, (double[2]){-0.07, 0.03}));
}

static void test_shape_invalid(void)
{
    dp_shape_t s;
    dp_shape_def_t c;
    static const double tri[3][2] = {{0, 0}, {0.05, 0}, {0, 0.05}};
    static const double bowtie[4][2] = {{0, 0}, {0.05, 0.05}, {0.05, 0}, {0, 0.05}};
    static const double repeated[4][2] = {{0, 0}, {0.05, 0}, {0.05, 0}, {0, 0.05}};
    static const double collinear[3][2] = {{0, 0}, {0.02, 0.02}, {0.05, 0.05}};
    static const double spike[5][2] = {{0, 0}, {0.05, 0}, {0.08, 0}, {0.05, 0}, {0, 0.05}};
    static const double foldback[4][2] = {{0, 0}, {0.05, 0}, {0.03, 0}, {0.02, 0.05}};
    static const double touch[6][2] = {{0, 0}, {0.06, 0}, {0.06, 0.06}, {0.03, 0.0}, {0.0, 0.06}, {-0.01, 0.03}};
    static const double overlap[6][2] = {{0, 0}, {0.06, 0}, {0.06, 0.02}, {0.02, 0.02}, {0.04, 0.02}, {0, 0.04}};
    static const double ok_collinear[4][2] = {{0, 0}, {0.03, 0}, {0.06, 0}, {0, 0.05}};

    c = poly_cfg(3, tri, 0);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_OK);
    c = poly_cfg(4, ok_collinear, 0); /* a straight vertex is still a simple polygon */
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_OK);
    c = poly_cfg(2, tri, 0);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_VERTEX_COUNT);
    c = poly_cfg(3, tri, 0);
    c.n_vertices = DP_SHAPE_MAX_VERTICES + 1;
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_VERTEX_COUNT);
    c = poly_cfg(4, bowtie, 0);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_NOT_SIMPLE);
    CU_ASSERT_EQUAL(s.n, 0);
    c = poly_cfg(4, repeated, 0);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_DEGENERATE);
    c = poly_cfg(3, collinear, 0); /* folds back on itself at the far end */
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_NOT_SIMPLE);
    c = poly_cfg(5, spike, 0);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_NOT_SIMPLE);
    c = poly_cfg(4, foldback, 0);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_NOT_SIMPLE);
    c = poly_cfg(6, touch, 0);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_NOT_SIMPLE);
    c = poly_cfg(6, overlap, 0);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_NOT_SIMPLE);
    c = poly_cfg(3, tri, 0);
    c.vertices[1][0] = NAN;
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_NOT_FINITE);
    c = simple_cfg(DP_SHAPE_SQUARE, 0, 0, 0.0);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_SIZE);
    c = simple_cfg(DP_SHAPE_CIRCLE, 0, 0, -0.1);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_SIZE);
    c = simple_cfg(DP_SHAPE_CIRCLE, 0, 0, NAN);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_SIZE);
    c = simple_cfg(DP_SHAPE_SQUARE, INFINITY, 0, 0.1);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_NOT_FINITE);
    c = simple_cfg((dp_shape_type_t)7, 0, 0, 0.1);
    CU_ASSERT_EQUAL(dp_shape_init(&s, &c), DP_SHAPE_ERR_TYPE);
    for (int st = DP_SHAPE_OK; st <= DP_SHAPE_ERR_NOT_SIMPLE; st++)
        CU_ASSERT(strlen(dp_shape_status_message((dp_shape_status_t)st)) > 1);

    /* Random polygons: the simple-polygon check agrees with a brute segment test (proper crossings only,
     * generic random vertices make touching impossible in practice). */
    dp_rng_t r;
    dp_rng_seed(&r, 5u, 13u);
    int n_simple = 0, n_not = 0;
    for (int trial = 0; trial < 2000; trial++) {
        size_t n = 4 + (size_t)(dp_rng_u32(&r) % 5u);
        dp_shape_def_t pc;
        memset(&pc, 0, sizeof pc);
        pc.type = DP_SHAPE_POLYGON;
        pc.n_vertices = n;
        for (size_t i = 0; i < n; i++) {
            pc.vertices[i][0] = 0.1 * dp_rng_uniform(&r);
            pc.vertices[i][1] = 0.1 * dp_rng_uniform(&r);
        }
        int crossing = 0;
        for (size_t i = 0; i < n; i++)
            for (size_t j = i + 2; j < n; j++) {
                if (i == 0 && j == n - 1)
                    continue;
                const double *a = pc.vertices[i], *b = pc.vertices[(i + 1) % n];
                const double *p = pc.vertices[j], *q = pc.vertices[(j + 1) % n];
                double d1 = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
                double d2 = (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]);
                double d3 = (q[0] - p[0]) * (a[1] - p[1]) - (q[1] - p[1]) * (a[0] - p[0]);
                double d4 = (q[0] - p[0]) * (b[1] - p[1]) - (q[1] - p[1]) * (b[0] - p[0]);
                if (((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)))
                    crossing = 1;
            }
        dp_shape_status_t st = dp_shape_init(&s, &pc);
        CU_ASSERT_EQUAL(st, crossing ? DP_SHAPE_ERR_NOT_SIMPLE : DP_SHAPE_OK);
        n_simple += !crossing;
        n_not += crossing;
    }
    CU_ASSERT(n_simple > 100 && n_not > 100);
}

static void test_reactable_noise(void)
{
    dp_shape_t s;
    dp_shape_def_t c = simple_cfg(DP_SHAPE_SQUARE, 0.0, 0.0, 0.10);
    CU_ASSERT_EQUAL_FATAL(dp_shape_init(&s, &c), DP_SHAPE_OK);
    dp_rng_t r;
    dp_rng_seed(&r, 1u, DP_RNG_STREAM_SENSOR);
    const double truth[2] = {0.049, -0.01};
    const double noise = 0.0005;
    const int n = 200000;
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    long in = 0;
    for (int i = 0; i < n; i++) {
        dp_reactable_reading_t rd;
        dp_reactable_read(&s, truth, noise, &r, &rd);
        double dx = rd.xy[0] - truth[0], dy = rd.xy[1] - truth[1];
        sx += dx, sy += dy, sxx += dx * dx, syy += dy * dy, sxy += dx * dy;
        CU_ASSERT_EQUAL(rd.d, dp_shape_distance(&s, rd.xy));
        CU_ASSERT_EQUAL(rd.inside, dp_shape_contains(&s, rd.xy));
        in += rd.inside;
    }
    CU_ASSERT(fabs(sx / n) < 5e-6 && fabs(sy / n) < 5e-6); /* sd of the mean 1.1e-6 m */
    CU_ASSERT(fabs(sqrt(sxx / n) / noise - 1.0) < 0.01);
    CU_ASSERT(fabs(sqrt(syy / n) / noise - 1.0) < 0.01);
    CU_ASSERT(fabs(sxy / n) / (noise * noise) < 0.01);
    /* 1 mm from the right edge: P(measured inside) = Phi(2) = 0.977. */
    CU_ASSERT(fabs((double)in / n - 0.97725) < 0.003);

    double m[2];
    dp_reactable_measure(truth, 0.0, &r, m);
    CU_ASSERT(m[0] == truth[0] && m[1] == truth[1]);
    /* The stream advances by the same draws whatever the noise. */
    dp_rng_t a, b;
    dp_rng_seed(&a, 3u, DP_RNG_STREAM_SENSOR);
    dp_rng_seed(&b, 3u, DP_RNG_STREAM_SENSOR);
    dp_reactable_measure(truth, 0.0, &a, m);
    dp_reactable_measure(truth, 0.002, &b, m);
    CU_ASSERT_EQUAL(dp_rng_u32(&a), dp_rng_u32(&b));
}

/* ---------------------------------------------------------------- teacher */

static dp_teacher_params_t teacher_params(void)
{
    dp_teacher_params_t p;
    dp_teacher_params_default(&p);
    return p;
}

/* One step of a teacher that watches only the side of the border (the step model reads nothing else). */
static double step_side(dp_teacher_t *t, bool inside)
{
    const dp_teacher_obs_t o = {inside, {0.0, 0.0}, {0.0, 0.0}};
    return dp_teacher_step(t, &o);
}

/* Feeds `n` samples of one side; returns the index of the first sample whose US differs from `from`, or -1. */
static long feed(dp_teacher_t *t, bool inside, long n, int want_grasp_change, double *us_last)
{
    for (long i = 0; i < n; i++) {
        bool before = dp_teacher_grasping(t);
        double us = step_side(t, inside);
        if (us_last)
            *us_last = us;
        if (us > 0.0)
            CU_ASSERT(dp_teacher_grasping(t));
        if (want_grasp_change && dp_teacher_grasping(t) != before)
            return i;
    }
    return -1;
}

static void test_teacher_exact_sequences(void)
{
    dp_teacher_params_t p = teacher_params();
    p.delay_on[1] = 0.0;  /* r_on = 0.30 s = 15 samples */
    p.delay_off[1] = 0.0; /* r_off = 0.20 s = 10 samples */
    p.intensity[1] = 0.0;
    dp_rng_t r;
    dp_rng_seed(&r, 1u, DP_RNG_STREAM_TEACHER);
    dp_teacher_t t;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    double us = -1;
    CU_ASSERT_EQUAL(feed(&t, true, 10, 1, &us), -1);
    CU_ASSERT_EQUAL(us, 0.0);
    /* An excursion of 15 samples (0.28 s after the crossing sample) gives no grasp. */
    CU_ASSERT_EQUAL(feed(&t, false, 15, 1, &us), -1);
    CU_ASSERT_EQUAL(feed(&t, true, 1, 1, &us), -1);
    /* Next excursion: US = 0 on samples 0..14, US = g from sample 15 on. */
    CU_ASSERT_EQUAL(feed(&t, false, 40, 1, &us), 15);
    CU_ASSERT_EQUAL(us, 0.9);
    CU_ASSERT_EQUAL(feed(&t, false, 30, 1, &us), -1);
    CU_ASSERT_EQUAL(us, 0.9);
    /* Back inside for 5 samples, out for 3: the release is cancelled and the grasp goes on. */
    CU_ASSERT_EQUAL(feed(&t, true, 5, 1, &us), -1);
    CU_ASSERT_EQUAL(feed(&t, false, 3, 1, &us), -1);
    CU_ASSERT_EQUAL(us, 0.9);
    /* Inside again: US = g on samples 0..9, 0 from sample 10. */
    CU_ASSERT_EQUAL(feed(&t, true, 30, 1, &us), 10);
    CU_ASSERT_EQUAL(us, 0.0);
    CU_ASSERT_EQUAL(feed(&t, true, 30, 1, &us), -1);
    /* Two excursions split by one inside sample do not add up. */
    CU_ASSERT_EQUAL(feed(&t, false, 10, 1, NULL), -1);
    CU_ASSERT_EQUAL(feed(&t, true, 1, 1, NULL), -1);
    CU_ASSERT_EQUAL(feed(&t, false, 10, 1, NULL), -1);
    CU_ASSERT_EQUAL(feed(&t, true, 1, 1, NULL), -1);
    dp_teacher_stats_t st = dp_teacher_stats(&t);
    CU_ASSERT_EQUAL(st.crossings, 4);
    CU_ASSERT_EQUAL(st.grasps, 1);
    CU_ASSERT_EQUAL(st.releases, 1);
    CU_ASSERT_EQUAL(st.misses, 0);

    /* Starting outside: the first sample is the crossing. */
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT_EQUAL(feed(&t, false, 40, 1, NULL), 15);

    /* Minimums: r_on below 0.1 s becomes 0.1 s (5 samples), r_off below 0.05 s becomes 0.05 s (2 samples at 25 ms). */
    p.delay_on[0] = 0.01;
    p.delay_off[0] = -0.3;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT_EQUAL(feed(&t, false, 40, 1, NULL), 5);
    CU_ASSERT_EQUAL(feed(&t, true, 40, 1, NULL), 3); /* 0.05 s / 0.02 s = 2.5 rounds to 3 */
    p.period = 0.025;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT_EQUAL(feed(&t, false, 40, 1, NULL), 4);
    CU_ASSERT_EQUAL(feed(&t, true, 40, 1, NULL), 2);

    /* Intensity clipped to [0, 1]. */
    p = teacher_params();
    p.intensity[0] = 1.7, p.intensity[1] = 0.0;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    feed(&t, false, 40, 0, &us);
    CU_ASSERT_EQUAL(us, 1.0);
    p.intensity[0] = -0.2;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    feed(&t, false, 40, 0, &us);
    CU_ASSERT_EQUAL(us, 0.0); /* a grasp of zero intensity: grasping, but US = 0 */
}

static void test_teacher_stop(void)
{
    dp_teacher_params_t p = teacher_params();
    p.has_stop = true;
    p.stop_at = 100;
    dp_rng_t r;
    dp_rng_seed(&r, 2u, DP_RNG_STREAM_TEACHER);
    dp_teacher_t t;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    double us_first = 0.0;
    for (long k = 0; k < 100; k++)
        us_first = fmax(us_first, step_side(&t, k < 20));
    CU_ASSERT(us_first > 0.0);
    CU_ASSERT(dp_teacher_grasping(&t));
    for (long k = 100; k < 400; k++)
        CU_ASSERT_EQUAL(step_side(&t, (k / 40) % 2 == 0), 0.0);
    CU_ASSERT(!dp_teacher_grasping(&t));

    p.has_stop = false;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT(feed(&t, false, 100, 1, NULL) > 0);
    CU_ASSERT(dp_teacher_grasping(&t));
    dp_teacher_stop(&t);
    for (long k = 0; k < 300; k++)
        CU_ASSERT_EQUAL(step_side(&t, (k / 40) % 2 == 0), 0.0);
}

static void test_teacher_invalid(void)
{
    dp_rng_t r;
    dp_rng_seed(&r, 1u, 1u);
    dp_teacher_t t;
    dp_teacher_params_t p = teacher_params();
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT_NOT_EQUAL(dp_teacher_init(&t, &p, NULL), DP_OK);
    p.period = 0.0;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_E_RANGE);
    p = teacher_params();
    p.delay_on[1] = -0.01;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_E_RANGE);
    p = teacher_params();
    p.miss_prob = 1.5;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_E_RANGE);
    p = teacher_params();
    p.intensity[0] = NAN;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_E_NOTFINITE);
    p = teacher_params();
    p.has_stop = true;
    p.stop_at = -1;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_E_RANGE);

    dp_config_t cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.period = 0.01;
    cfg.delay_on[0] = 0.4, cfg.delay_on[1] = 0.1;
    cfg.delay_off[0] = 0.3, cfg.delay_off[1] = 0.02;
    cfg.intensity[0] = 0.8, cfg.intensity[1] = 0.1;
    cfg.miss_prob = 0.25;
    cfg.has_stop = true;
    cfg.stop_at = 500;
    dp_config_map_teacher(&cfg, &p);
    CU_ASSERT(p.period == 0.01 && p.delay_on[0] == 0.4 && p.delay_on[1] == 0.1 && p.delay_off[0] == 0.3 &&
              p.delay_off[1] == 0.02 && p.intensity[0] == 0.8 && p.intensity[1] == 0.1 && p.miss_prob == 0.25 &&
              p.has_stop && p.stop_at == 500);
    CU_ASSERT(p.model == DP_TEACHER_STEP && p.rise == 0.0 && p.comply_speed == 0.0 && !p.commit);
    cfg.teacher_model = DP_CONFIG_TEACHER_PERSON;
    cfg.teacher_rise = 0.3;
    cfg.comply_speed = 0.05;
    cfg.teacher_commit = true;
    dp_config_map_teacher(&cfg, &p);
    CU_ASSERT(p.model == DP_TEACHER_PERSON && p.rise == 0.3 && p.comply_speed == 0.05 && p.commit);
}

typedef struct {
    double on_s1, on_s2, on_min; /* grasp delays, s */
    double off_s1, off_s2, off_min;
    double g_s1, g_s2, g_min, g_max;
    long n_grasp, n_excursions, n_release;
} teacher_sample_t;

/* Many excursions of a fixed length: outside for out_len samples (or until the grasp), then inside until release. */
static teacher_sample_t run_teacher(const dp_teacher_params_t *p, uint32_t seed, long excursions, long out_len)
{
    teacher_sample_t s;
    memset(&s, 0, sizeof s);
    s.on_min = s.off_min = s.g_min = INFINITY;
    s.g_max = -INFINITY;
    dp_rng_t r;
    dp_rng_seed(&r, seed, DP_RNG_STREAM_TEACHER);
    dp_teacher_t t;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, p, &r), DP_OK);
    for (long e = 0; e < excursions; e++) {
        long i;
        double us = 0.0;
        for (i = 0; i < out_len; i++) {
            us = step_side(&t, false);
            if (us > 0.0)
                break;
        }
        s.n_excursions++;
        if (i < out_len) {
            double d = i * p->period;
            s.on_s1 += d, s.on_s2 += d * d, s.on_min = fmin(s.on_min, d);
            s.g_s1 += us, s.g_s2 += us * us, s.g_min = fmin(s.g_min, us), s.g_max = fmax(s.g_max, us);
            s.n_grasp++;
            for (i = 0; step_side(&t, true) > 0.0; i++) {
            }
            double d2 = i * p->period;
            s.off_s1 += d2, s.off_s2 += d2 * d2, s.off_min = fmin(s.off_min, d2);
            s.n_release++;
        } else {
            step_side(&t, true);
        }
    }
    return s;
}

static void mean_std(double s1, double s2, long n, double *mean, double *std)
{
    *mean = s1 / n;
    *std = sqrt(fmax(s2 / n - *mean * *mean, 0.0) * n / (n - 1));
}

static void test_teacher_statistics(void)
{
    dp_teacher_params_t p = teacher_params();
    const long n = 20000;
    teacher_sample_t s = run_teacher(&p, 42u, n, 1000);
    CU_ASSERT_EQUAL(s.n_grasp, n);
    CU_ASSERT_EQUAL(s.n_release, n);
    double m, sd;
    mean_std(s.on_s1, s.on_s2, s.n_grasp, &m, &sd);
    printf("\n    r_on  %.4f +- %.4f s (min %.3f)", m, sd, s.on_min);
    CU_ASSERT(fabs(m / 0.30 - 1.0) < 0.01);
    CU_ASSERT(fabs(sd / 0.08 - 1.0) < 0.03);
    CU_ASSERT(s.on_min >= 0.10 - 1e-12);
    mean_std(s.off_s1, s.off_s2, s.n_release, &m, &sd);
    printf("\n    r_off %.4f +- %.4f s (min %.3f)", m, sd, s.off_min);
    CU_ASSERT(fabs(m / 0.20 - 1.0) < 0.01);
    CU_ASSERT(fabs(sd / 0.05 - 1.0) < 0.03);
    CU_ASSERT(s.off_min >= 0.06 - 1e-12); /* 0.05 s rounds to 3 samples of 0.02 s */
    mean_std(s.g_s1, s.g_s2, s.n_grasp, &m, &sd);
    printf("\n    g     %.4f +- %.4f in [%.3f, %.3f]", m, sd, s.g_min, s.g_max);
    CU_ASSERT(fabs(m - 0.9) < 0.002);
    CU_ASSERT(fabs(sd / 0.05 - 1.0) < 0.03);
    CU_ASSERT(s.g_min >= 0.0 && s.g_max <= 1.0);

    /* The minimum delays bind: a mean near them makes many grasps wait exactly the minimum, none less. */
    p.delay_on[0] = 0.10, p.delay_on[1] = 0.05;
    p.delay_off[0] = 0.05, p.delay_off[1] = 0.05;
    p.intensity[0] = 0.97, p.intensity[1] = 0.1;
    s = run_teacher(&p, 43u, 5000, 1000);
    CU_ASSERT(s.on_min >= 0.10 - 1e-12 && s.on_min <= 0.10 + 1e-12);
    CU_ASSERT(s.off_min >= 0.06 - 1e-12 && s.off_min <= 0.06 + 1e-12);
    /* E[max(X, 0.1)] with X ~ N(0.1, 0.05) = 0.1 + 0.05 phi(0) = 0.11995 */
    mean_std(s.on_s1, s.on_s2, s.n_grasp, &m, &sd);
    CU_ASSERT(fabs(m - 0.11995) < 0.003);
    CU_ASSERT(s.g_max == 1.0 && s.g_min >= 0.0);

    /* miss_prob 0.3: about 30 % of long excursions give no grasp. */
    p = teacher_params();
    p.miss_prob = 0.3;
    s = run_teacher(&p, 44u, n, 100);
    double miss = 1.0 - (double)s.n_grasp / s.n_excursions;
    printf("\n    missed %.4f of %ld excursions", miss, s.n_excursions);
    CU_ASSERT(fabs(miss - 0.3) < 0.015); /* sd 0.0032 */
    /* The grasps that do happen keep their delay distribution. */
    mean_std(s.on_s1, s.on_s2, s.n_grasp, &m, &sd);
    CU_ASSERT(fabs(m / 0.30 - 1.0) < 0.015);
}

static void test_teacher_deterministic(void)
{
    dp_teacher_params_t p = teacher_params();
    p.miss_prob = 0.2;
    dp_rng_t r1, r2;
    dp_rng_seed(&r1, 9u, DP_RNG_STREAM_TEACHER);
    dp_rng_seed(&r2, 9u, DP_RNG_STREAM_TEACHER);
    dp_teacher_t a, b;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&a, &p, &r1), DP_OK);
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&b, &p, &r2), DP_OK);
    dp_rng_t drive;
    dp_rng_seed(&drive, 1u, 99u);
    int same = 1;
    long nonzero = 0;
    for (long k = 0; k < 50000; k++) {
        bool in = dp_rng_uniform(&drive) < 0.9 ? (k / 30) % 2 == 0 : (k / 7) % 2 == 0;
        double ua = step_side(&a, in), ub = step_side(&b, in);
        same &= memcmp(&ua, &ub, sizeof ua) == 0;
        nonzero += ua > 0.0;
    }
    CU_ASSERT(same);
    CU_ASSERT(nonzero > 1000);
}

/* ---------------------------------------------------------------- arm */

static uint64_t fnv1a(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

static dp_arm2d_def_t arm_def_kin(const dp_kin_arm_t *kin, const double q0[3])
{
    dp_arm2d_def_t d;
    dp_arm2d_def_default(&d);
    for (int i = 0; i < 3; i++) {
        d.links[i] = kin->links[i];
        d.q_min[i] = kin->q_min[i];
        d.q_max[i] = kin->q_max[i];
        d.q0[i] = q0[i];
    }
    return d;
}

static void test_arm_def(void)
{
    dp_arm2d_def_t d;
    dp_arm2d_def_default(&d);
    CU_ASSERT_EQUAL(dp_arm2d_def_check(&d), DP_ARM2D_OK);
    CU_ASSERT_EQUAL(d.substeps, 10);
    dp_kin_arm_t kin;
    dp_kin_arm_default(&kin);
    for (int i = 0; i < 3; i++) {
        CU_ASSERT_DOUBLE_EQUAL(d.q_min[i], kin.q_min[i], 1e-15);
        CU_ASSERT_DOUBLE_EQUAL(d.q_max[i], kin.q_max[i], 1e-15);
        CU_ASSERT_DOUBLE_EQUAL(d.links[i], kin.links[i], 1e-15);
    }
    CU_ASSERT_DOUBLE_EQUAL(d.q_min[1], 5.5 * DEG, 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(d.q_max[1], 106.0 * DEG, 1e-15);
    dp_arm2d_def_t b = d;
    b.q0[1] = 2.0 * DEG;
    CU_ASSERT_EQUAL(dp_arm2d_def_check(&b), DP_ARM2D_ERR_POSE);
    CU_ASSERT_PTR_NULL(dp_arm2d_create(&b));
    b = d;
    b.masses[2] = 0.0;
    CU_ASSERT_EQUAL(dp_arm2d_def_check(&b), DP_ARM2D_ERR_GEOMETRY);
    b = d;
    b.q_min[0] = 1.0, b.q_max[0] = 0.5;
    CU_ASSERT_EQUAL(dp_arm2d_def_check(&b), DP_ARM2D_ERR_LIMITS);
    b = d;
    b.max_torque[1] = -1.0;
    CU_ASSERT_EQUAL(dp_arm2d_def_check(&b), DP_ARM2D_ERR_SERVO);
    b = d;
    b.substeps = 0;
    CU_ASSERT_EQUAL(dp_arm2d_def_check(&b), DP_ARM2D_ERR_SUBSTEPS);
    for (int st = DP_ARM2D_OK; st <= DP_ARM2D_ERR_NOMEM; st++)
        CU_ASSERT(strlen(dp_arm2d_status_message((dp_arm2d_status_t)st)) > 1);

    dp_config_t cfg;
    memset(&cfg, 0, sizeof cfg);
    const double links[3] = {0.15, 0.14, 0.06}, masses[3] = {1.0, 0.8, 0.3};
    memcpy(cfg.links, links, sizeof links);
    memcpy(cfg.masses, masses, sizeof masses);
    cfg.kp = 25.0;
    cfg.period = 0.02;
    cfg.physics_rate = 1000.0;
    CU_ASSERT_EQUAL(dp_config_map_arm2d(&cfg, &b), DP_ARM2D_OK);
    CU_ASSERT_EQUAL(b.substeps, 20);
    CU_ASSERT(b.kp == 25.0 && b.period == 0.02 && b.links[1] == 0.14 && b.masses[2] == 0.3);
    cfg.physics_rate = 510.0;
    CU_ASSERT_EQUAL(dp_config_map_arm2d(&cfg, &b), DP_ARM2D_ERR_SUBSTEPS);

    /* The built-in configuration gives the model's arm: 500 Hz physics, 10 substeps of 2 ms. */
    dp_config_default(&cfg);
    CU_ASSERT_EQUAL(dp_config_map_arm2d(&cfg, &b), DP_ARM2D_OK);
    CU_ASSERT_EQUAL(b.substeps, 10);
    CU_ASSERT(b.links[0] == 0.152 && b.masses[0] == 1.10 && b.kp == 20.0);
    dp_teacher_params_t tp;
    dp_config_map_teacher(&cfg, &tp);
    dp_rng_t r;
    dp_rng_seed(&r, 1u, DP_RNG_STREAM_TEACHER);
    dp_teacher_t t;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &tp, &r), DP_OK);
    CU_ASSERT(tp.delay_on[0] == 0.30 && tp.delay_off[1] == 0.05 && tp.miss_prob == 0.0 && !tp.has_stop);
}

/*
 * The physics-steps rule has one definition (dp_arm2d_substeps): the config check, the config map
 * and the arm accept and refuse the same periods. 1000, 1001 and 2000 steps per period (the last the
 * most docs/config.md allows: 20000 Hz x 0.1 s) pass everywhere; 1000.5 and 2001 fail everywhere.
 */
static void test_arm_physics_steps_rule(void)
{
    static const struct {
        double rate, period;
        int steps; /* 0: refused */
    } cases[] = {{10000.0, 0.1, 1000}, {10010.0, 0.1, 1001}, {20000.0, 0.1, 2000},
                 {10005.0, 0.1, 0},    {20010.0, 0.1, 0},    {500.0, 0.02, 10}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        CU_ASSERT_EQUAL(dp_arm2d_substeps(cases[i].rate, cases[i].period), cases[i].steps);
        dp_config_t cfg;
        dp_config_default(&cfg);
        cfg.period = cases[i].period;
        cfg.physics_rate = cases[i].rate;
        dp_arm2d_def_t def;
        dp_arm2d_status_t as = dp_config_map_arm2d(&cfg, &def);
        CU_ASSERT_EQUAL(as, cases[i].steps ? DP_ARM2D_OK : DP_ARM2D_ERR_SUBSTEPS);
        CU_ASSERT_EQUAL(def.substeps, cases[i].steps);
        dp_error_t err;
        int rc = dp_config_check(&cfg, &err);
        if (cases[i].rate <= 20000.0) {
            CU_ASSERT_EQUAL(rc, cases[i].steps ? 0 : -1);
            if (rc != (cases[i].steps ? 0 : -1))
                fprintf(stderr, "rate %g period %g: %s\n", cases[i].rate, cases[i].period, err.message);
            if (!cases[i].steps)
                CU_ASSERT_PTR_NOT_NULL(strstr(err.message, DP_ARM2D_SUBSTEPS_RULE));
        }
    }
    CU_ASSERT_STRING_EQUAL(dp_arm2d_status_message(DP_ARM2D_ERR_SUBSTEPS), DP_ARM2D_SUBSTEPS_RULE);
    /* The arm runs at the largest rate: 2000 Box2D steps in one period. */
    dp_arm2d_def_t d;
    dp_arm2d_def_default(&d);
    d.period = 0.1;
    d.substeps = DP_ARM2D_MAX_SUBSTEPS;
    dp_arm2d_t *arm = dp_arm2d_create(&d);
    CU_ASSERT_PTR_NOT_NULL_FATAL(arm);
    const double zero[3] = {0, 0, 0};
    dp_arm2d_step(arm, d.q0, zero);
    CU_ASSERT_EQUAL(dp_arm2d_stats(arm).substeps, DP_ARM2D_MAX_SUBSTEPS);
    dp_arm2d_destroy(arm);
}

static void test_arm_initial_pose(void)
{
    dp_kin_arm_t kin;
    dp_kin_arm_default(&kin);
    const double q0[3] = {-0.6, 1.2, 0.3};
    dp_arm2d_def_t d = arm_def_kin(&kin, q0);
    dp_arm2d_t *arm = dp_arm2d_create(&d);
    CU_ASSERT_PTR_NOT_NULL_FATAL(arm);
    double q[3], tip[2], fk[2], pts[4][2];
    dp_arm2d_get_q(arm, q);
    for (int i = 0; i < 3; i++)
        CU_ASSERT_DOUBLE_EQUAL(q[i], q0[i], 1e-6); /* Box2D keeps angles in float */
    dp_arm2d_tip(arm, tip);
    dp_kin_fk(&kin, q0, fk);
    CU_ASSERT(hypot(tip[0] - fk[0], tip[1] - fk[1]) < 1e-6);
    dp_arm2d_points(arm, pts);
    CU_ASSERT(pts[0][0] == 0.0 && pts[0][1] == 0.0);
    CU_ASSERT_DOUBLE_EQUAL(hypot(pts[1][0], pts[1][1]), kin.links[0], 1e-6);
    CU_ASSERT_DOUBLE_EQUAL(hypot(pts[2][0] - pts[1][0], pts[2][1] - pts[1][1]), kin.links[1], 1e-6);
    CU_ASSERT_DOUBLE_EQUAL(hypot(pts[3][0] - pts[2][0], pts[3][1] - pts[2][1]), kin.links[2], 1e-6);
    /* Held at rest, it stays there. */
    const double zero[3] = {0, 0, 0};
    for (int k = 0; k < 100; k++)
        dp_arm2d_step(arm, q0, zero);
    dp_arm2d_tip(arm, tip);
    CU_ASSERT(hypot(tip[0] - fk[0], tip[1] - fk[1]) < 1e-6);
    dp_arm2d_destroy(arm);
}

typedef struct {
    double err_moving, err_rest, err_q;
    double limit_excess; /* rad beyond the joint limits, worst */
    double max_qdot_ref; /* rad/s, fastest joint reference from the controller */
    uint64_t hash;
    dp_arm2d_stats_t stats;
    long steps;
} track_result_t;

/*
 * One random target sequence through the kinematics module's minimum-jerk controller into the arm.
 * Targets uniform in the working area; each path runs to its end and rests `rest` iterations, or, when
 * interrupt > 0, is replaced by the next target after `interrupt` iterations. The tip is compared with
 * the path point of the same iteration.
 */
static track_result_t track(uint32_t seed, int n_targets, int interrupt)
{
    track_result_t res;
    memset(&res, 0, sizeof res);
    res.hash = 1469598103934665603ull;
    const double origin[2] = {0.235, 0.0}, size[2] = {0.15, 0.30};
    const double dt = 0.02, move_time = 0.5;
    const int rest = 15;
    dp_kin_arm_t kin;
    dp_kin_arm_default(&kin);
    double q0[3], home[2] = {0.235, 0.0};
    CU_ASSERT_EQUAL_FATAL(dp_kin_ik(&kin, home, 0.0, q0), DP_KIN_OK);
    dp_arm2d_def_t d = arm_def_kin(&kin, q0);
    dp_arm2d_t *arm = dp_arm2d_create(&d);
    CU_ASSERT_PTR_NOT_NULL_FATAL(arm);
    dp_mjc_t mjc;
    CU_ASSERT_EQUAL_FATAL(dp_mjc_init(&mjc, &kin, origin, size, move_time, q0), DP_OK);
    dp_rng_t r;
    dp_rng_seed(&r, seed, 21u);
    for (int k = 0; k < n_targets; k++) {
        double target[2] = {(dp_rng_uniform(&r) - 0.5) * size[0], (dp_rng_uniform(&r) - 0.5) * size[1]};
        CU_ASSERT_EQUAL(dp_mjc_set_target(&mjc, target), DP_KIN_OK);
        int n = interrupt > 0 ? interrupt : 25 + rest;
        for (int i = 0; i < n; i++) {
            dp_mjc_out_t out;
            dp_mjc_step(&mjc, dt, &out);
            CU_ASSERT_EQUAL(out.ik, DP_KIN_OK);
            dp_arm2d_step(arm, out.q_ref, out.qdot_ref);
            res.steps++;
            double q[3], tip[2], want[2];
            dp_arm2d_get_q(arm, q);
            dp_arm2d_tip(arm, tip);
            dp_kin_ws_to_shoulder(origin, out.pos, want);
            double e = hypot(tip[0] - want[0], tip[1] - want[1]);
            if (i < 25)
                res.err_moving = fmax(res.err_moving, e);
            else
                res.err_rest = fmax(res.err_rest, e);
            for (int j = 0; j < 3; j++) {
                res.err_q = fmax(res.err_q, fabs(q[j] - out.q_ref[j]));
                res.limit_excess = fmax(res.limit_excess, fmax(kin.q_min[j] - q[j], q[j] - kin.q_max[j]));
                res.max_qdot_ref = fmax(res.max_qdot_ref, fabs(out.qdot_ref[j]));
            }
            res.hash = fnv1a(res.hash, q, sizeof q);
        }
    }
    res.stats = dp_arm2d_stats(arm);
    dp_arm2d_destroy(arm);
    return res;
}

/* Box2D corrects a limit only beyond its 2 deg slop; its velocity solver keeps the bodies much closer. */
#define LIMIT_TOL_TRACK (0.5 * DEG)

static void test_arm_tracks_min_jerk(void)
{
    double worst_move = 0, worst_rest = 0, worst_q = 0, worst_lim = 0, fastest = 0, peak[3] = {0, 0, 0};
    long sat = 0;
    for (uint32_t seed = 1; seed <= 12; seed++) {
        track_result_t t = track(seed, 12, 0);
        CU_ASSERT(t.err_moving <= 0.002);
        CU_ASSERT(t.err_rest <= 0.0005);
        CU_ASSERT(t.limit_excess <= LIMIT_TOL_TRACK);
        for (int j = 0; j < 3; j++) {
            peak[j] = fmax(peak[j], t.stats.peak_torque[j]);
            sat += t.stats.saturated[j];
        }
        worst_move = fmax(worst_move, t.err_moving);
        worst_rest = fmax(worst_rest, t.err_rest);
        worst_q = fmax(worst_q, t.err_q);
        worst_lim = fmax(worst_lim, t.limit_excess);
        fastest = fmax(fastest, t.max_qdot_ref);
    }
    printf("\n    tip error moving %.3f mm, at rest %.4f mm, joint %.2g rad, limits passed by %.3f deg"
           "\n    fastest joint reference %.1f rad/s; peak torque %.2f %.2f %.3f N m, saturated substeps %ld",
           worst_move * 1e3, worst_rest * 1e3, worst_q, worst_lim / DEG, fastest, peak[0], peak[1], peak[2], sat);
}

static void test_arm_interrupted_paths(void)
{
    /* The reactive layer interrupts movements: a new path starts at rest from the current path point. */
    double worst = 0, worst_lim = 0;
    long sat = 0;
    for (uint32_t seed = 20; seed <= 25; seed++) {
        track_result_t t = track(seed, 20, 9);
        CU_ASSERT(t.limit_excess <= LIMIT_TOL_TRACK);
        CU_ASSERT(t.err_moving <= 0.003);
        worst = fmax(worst, t.err_moving);
        worst_lim = fmax(worst_lim, t.limit_excess);
        sat += t.stats.saturated[0] + t.stats.saturated[1] + t.stats.saturated[2];
    }
    printf("\n    interrupted every 9 iterations: tip error %.3f mm, limits passed by %.3f deg, saturated substeps %ld",
           worst * 1e3, worst_lim / DEG, sat);
}

static void test_arm_deterministic(void)
{
    track_result_t a = track(3, 8, 0);
    track_result_t b = track(3, 8, 0);
    CU_ASSERT_EQUAL(a.hash, b.hash);
    CU_ASSERT(a.steps == b.steps && a.steps > 0);
    track_result_t c = track(4, 8, 0);
    CU_ASSERT_NOT_EQUAL(a.hash, c.hash);

    /* Joint-space reference only, every number given here: the golden hash of this Box2D build. */
    dp_arm2d_def_t d;
    dp_arm2d_def_default(&d);
    const double q_min[3] = {-100 * DEG, 5.5 * DEG, -100 * DEG}, q_max[3] = {100 * DEG, 106 * DEG, 100 * DEG};
    const double q0[3] = {-45 * DEG, 90 * DEG, -45 * DEG}, links[3] = {0.152, 0.141, 0.0625};
    for (int i = 0; i < 3; i++) {
        d.q_min[i] = q_min[i], d.q_max[i] = q_max[i], d.q0[i] = q0[i], d.links[i] = links[i];
    }
    dp_arm2d_t *arm = dp_arm2d_create(&d);
    CU_ASSERT_PTR_NOT_NULL_FATAL(arm);
    uint64_t h = 1469598103934665603ull;
    for (int k = 0; k < 500; k++) {
        double t = k * d.period, qr[3], qd[3];
        for (int i = 0; i < 3; i++) {
            double w = 2.0 + i;
            qr[i] = d.q0[i] + 0.3 * sin(w * t);
            qd[i] = 0.3 * w * cos(w * t);
        }
        dp_arm2d_step(arm, qr, qd);
        double q[3];
        dp_arm2d_get_q(arm, q);
        h = fnv1a(h, q, sizeof q);
    }
    dp_arm2d_destroy(arm);
    printf("\n    joint-space run hash %016llx", (unsigned long long)h);
    /* Golden for Box2D 2.4.1 (Debian 12) and -ffp-contract=off, normal and sanitizer builds alike. A change
     * means the arm's physics changed: find out why before updating it. */
    CU_ASSERT_EQUAL(h, 0x8246abb087bf0895ull);
}

static void test_arm_joint_limits(void)
{
    /* References swing well beyond every limit and back (up to 5 rad/s); the bodies stop at the limits. */
    dp_kin_arm_t kin;
    dp_kin_arm_default(&kin);
    const double q0[3] = {0.0, 60.0 * DEG, 0.0};
    dp_arm2d_def_t d = arm_def_kin(&kin, q0);
    dp_arm2d_t *arm = dp_arm2d_create(&d);
    CU_ASSERT_PTR_NOT_NULL_FATAL(arm);
    const double tol = 1.0 * DEG; /* half of Box2D's angular slop: hitting a stop at 5 rad/s passes it by ~0.7 deg */
    double lo_seen[3] = {10, 10, 10}, hi_seen[3] = {-10, -10, -10};
    const double amp[3] = {150.0 * DEG, 80.0 * DEG, 150.0 * DEG};
    for (int k = 0; k < 600; k++) {
        double t = k * d.period, t0 = (k - 1) * d.period, qr[3], qd[3];
        for (int i = 0; i < 3; i++) {
            double w = 2.0 * PI / (3.0 + i);
            qr[i] = q0[i] + amp[i] * sin(w * t);
            qd[i] = (qr[i] - (q0[i] + amp[i] * sin(w * t0))) / d.period;
        }
        dp_arm2d_step(arm, qr, qd);
        double q[3];
        dp_arm2d_get_q(arm, q);
        for (int i = 0; i < 3; i++) {
            CU_ASSERT(q[i] >= kin.q_min[i] - tol && q[i] <= kin.q_max[i] + tol);
            lo_seen[i] = fmin(lo_seen[i], q[i]);
            hi_seen[i] = fmax(hi_seen[i], q[i]);
        }
    }
    for (int i = 0; i < 3; i++) {
        /* Each limit was reached and held. */
        CU_ASSERT(lo_seen[i] < kin.q_min[i] + 0.01 * DEG);
        CU_ASSERT(hi_seen[i] > kin.q_max[i] - 0.01 * DEG);
        printf("\n    joint %d: [%.3f, %.3f] deg seen, limits [%.1f, %.1f]", i, lo_seen[i] / DEG, hi_seen[i] / DEG,
               kin.q_min[i] / DEG, kin.q_max[i] / DEG);
    }
    dp_arm2d_destroy(arm);

    /* A slow push: a reference held 20 deg beyond each limit leaves the joint on the limit. */
    arm = dp_arm2d_create(&d);
    CU_ASSERT_PTR_NOT_NULL_FATAL(arm);
    const double beyond[3] = {kin.q_max[0] + 20 * DEG, kin.q_min[1] - 20 * DEG, kin.q_max[2] + 20 * DEG};
    double q[3], prev[3];
    dp_arm2d_get_q(arm, prev);
    for (int k = 1; k <= 200; k++) {
        double qr[3], qd[3];
        for (int i = 0; i < 3; i++) {
            double s = fmin(k / 100.0, 1.0);
            qr[i] = q0[i] + s * (beyond[i] - q0[i]);
            qd[i] = k <= 100 ? (beyond[i] - q0[i]) / (100.0 * d.period) : 0.0;
        }
        dp_arm2d_step(arm, qr, qd);
    }
    dp_arm2d_get_q(arm, q);
    CU_ASSERT_DOUBLE_EQUAL(q[0], kin.q_max[0], 0.1 * DEG);
    CU_ASSERT_DOUBLE_EQUAL(q[1], kin.q_min[1], 0.1 * DEG);
    CU_ASSERT_DOUBLE_EQUAL(q[2], kin.q_max[2], 0.1 * DEG);
    dp_arm2d_destroy(arm);
}

static void test_arm_wrist_inertia(void)
{
    /*
     * Proximal joints held, the wrist motor at its (small) torque bound: the wrist accelerates at tau / I with
     * the rod's inertia about the wrist joint, m L^2 / 12 + m (L / 2)^2 = m L^2 / 3 (4 times the central one).
     */
    dp_arm2d_def_t d;
    dp_arm2d_def_default(&d);
    d.q0[0] = 0.0, d.q0[1] = 60.0 * DEG, d.q0[2] = 0.0;
    d.max_torque[2] = 0.005; /* N m */
    dp_arm2d_t *arm = dp_arm2d_create(&d);
    CU_ASSERT_PTR_NOT_NULL_FATAL(arm);
    const double target[3] = {d.q0[0], d.q0[1], d.q0[2] + 60.0 * DEG}, zero[3] = {0, 0, 0};
    const int steps = 5;
    for (int k = 0; k < steps; k++)
        dp_arm2d_step(arm, target, zero);
    double qd[3];
    dp_arm2d_get_qdot(arm, qd);
    double I = d.masses[2] * d.links[2] * d.links[2] / 3.0;
    /* The first substep still sees the previous reference (q0): no command, no torque. */
    const long pushed = steps * d.substeps - 1;
    double expect = d.max_torque[2] / I * pushed * (d.period / d.substeps);
    printf("\n    wrist speed after %.2f s at %.3f N m: %.4f rad/s, tau t / (m L^2 / 3) = %.4f rad/s", steps * d.period,
           d.max_torque[2], qd[2], expect);
    CU_ASSERT(fabs(qd[2] / expect - 1.0) < 0.005);
    CU_ASSERT(fabs(qd[0]) < 0.01 * expect && fabs(qd[1]) < 0.01 * expect);
    dp_arm2d_stats_t st = dp_arm2d_stats(arm);
    CU_ASSERT_EQUAL(st.saturated[2], pushed);
    dp_arm2d_destroy(arm);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("sim2d", NULL, NULL);
    if (!s)
        return 1;
    CU_add_test(s, "rng: reference PCG32 vector", test_rng_reference_vector);
    CU_add_test(s, "rng: streams and seeds", test_rng_streams_and_seeds);
    CU_add_test(s, "rng: uniform moments", test_rng_uniform_moments);
    CU_add_test(s, "rng: normal moments", test_rng_normal_moments);
    CU_add_test(s, "shape: distance vs brute force", test_shape_distance_brute_force);
    CU_add_test(s, "shape: point-in-shape vs winding number", test_shape_contains_vs_winding);
    CU_add_test(s, "shape: raster row spans equal point-in-shape cell by cell", test_shape_row_spans);
    CU_add_test(s, "shape: known points, area, bounding box", test_shape_known_points_area_bbox);
    CU_add_test(s, "shape: invalid descriptions rejected", test_shape_invalid);
    CU_add_test(s, "reactable: measurement noise", test_reactable_noise);
    CU_add_test(s, "teacher: exact sequences", test_teacher_exact_sequences);
    CU_add_test(s, "teacher: stop", test_teacher_stop);
    CU_add_test(s, "teacher: invalid parameters", test_teacher_invalid);
    CU_add_test(s, "teacher: delay, intensity, miss statistics", test_teacher_statistics);
    CU_add_test(s, "teacher: deterministic", test_teacher_deterministic);
    CU_add_test(s, "arm: definition checks", test_arm_def);
    CU_add_test(s, "arm: one physics-steps rule", test_arm_physics_steps_rule);
    CU_add_test(s, "arm: initial pose", test_arm_initial_pose);
    CU_add_test(s, "arm: tracks minimum-jerk paths", test_arm_tracks_min_jerk);
    CU_add_test(s, "arm: interrupted paths", test_arm_interrupted_paths);
    CU_add_test(s, "arm: deterministic", test_arm_deterministic);
    CU_add_test(s, "arm: joint limits", test_arm_joint_limits);
    CU_add_test(s, "arm: wrist rod inertia", test_arm_wrist_inertia);
    return dp_cu_run();
}
