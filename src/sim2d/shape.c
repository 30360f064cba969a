/* Table shapes: validation of a description, point-in-shape, distance to the boundary, noisy pen reading. */
#include "dacpaint/shape.h"

#include "dacpaint/assert.h"

#include <math.h>
#include <string.h>

#define DP_PI 3.14159265358979323846

/* Twice the signed area of triangle (a, b, c): > 0 when a, b, c turn counter-clockwise. */
static double orient(const double a[2], const double b[2], const double c[2])
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

static int sign_of(double x)
{
    return (x > 0.0) - (x < 0.0);
}

/* c lies in the bounding box of segment ab (used once c is known to be collinear with ab). */
static bool in_box(const double a[2], const double b[2], const double c[2])
{
    return fmin(a[0], b[0]) <= c[0] && c[0] <= fmax(a[0], b[0]) && fmin(a[1], b[1]) <= c[1] && c[1] <= fmax(a[1], b[1]);
}

/* Closed segments ab and cd share at least one point (crossing, touching or overlapping). */
static bool segments_meet(const double a[2], const double b[2], const double c[2], const double d[2])
{
    int o1 = sign_of(orient(a, b, c));
    int o2 = sign_of(orient(a, b, d));
    int o3 = sign_of(orient(c, d, a));
    int o4 = sign_of(orient(c, d, b));
    if (o1 != o2 && o3 != o4 && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0)
        return true;
    return (o1 == 0 && in_box(a, b, c)) || (o2 == 0 && in_box(a, b, d)) || (o3 == 0 && in_box(c, d, a)) ||
           (o4 == 0 && in_box(c, d, b));
}

static void finish_polygon(dp_shape_t *s)
{
    double twice = 0.0;
    s->lo[0] = s->hi[0] = s->v[0][0];
    s->lo[1] = s->hi[1] = s->v[0][1];
    s->center[0] = s->center[1] = 0.0;
    for (size_t i = 0; i < s->n; i++) {
        const double *a = s->v[i];
        const double *b = s->v[(i + 1) % s->n];
        twice += a[0] * b[1] - b[0] * a[1];
        s->lo[0] = fmin(s->lo[0], a[0]);
        s->lo[1] = fmin(s->lo[1], a[1]);
        s->hi[0] = fmax(s->hi[0], a[0]);
        s->hi[1] = fmax(s->hi[1], a[1]);
        s->center[0] += a[0];
        s->center[1] += a[1];
    }
    s->center[0] /= (double)s->n;
    s->center[1] /= (double)s->n;
    s->area = 0.5 * fabs(twice);
}

static dp_shape_status_t check_polygon(const dp_shape_t *s)
{
    size_t n = s->n;
    for (size_t i = 0; i < n; i++) {
        const double *a = s->v[i];
        const double *b = s->v[(i + 1) % n];
        if (a[0] == b[0] && a[1] == b[1])
            return DP_SHAPE_ERR_DEGENERATE;
    }
    for (size_t i = 0; i < n; i++) {
        const double *a = s->v[i];
        const double *b = s->v[(i + 1) % n];
        /* Adjacent edge (b, c): only a fold-back (c on the ray from b towards a) makes them meet twice. */
        const double *c = s->v[(i + 2) % n];
        double cr = orient(a, b, c);
        double dot = (a[0] - b[0]) * (c[0] - b[0]) + (a[1] - b[1]) * (c[1] - b[1]);
        if (cr == 0.0 && dot > 0.0)
            return DP_SHAPE_ERR_NOT_SIMPLE;
        /* Non-adjacent edges must not meet at all. */
        for (size_t j = i + 2; j < n; j++) {
            if (i == 0 && j == n - 1)
                continue; /* edge n-1 ends where edge 0 starts */
            if (segments_meet(a, b, s->v[j], s->v[(j + 1) % n]))
                return DP_SHAPE_ERR_NOT_SIMPLE;
        }
    }
    /* A simple polygon has positive area; this catches slivers whose orientation tests rounded to 0. */
    double w = s->hi[0] - s->lo[0], h = s->hi[1] - s->lo[1];
    if (!(s->area > 1e-12 * w * h))
        return DP_SHAPE_ERR_DEGENERATE;
    return DP_SHAPE_OK;
}

const char *dp_shape_type_name(dp_shape_type_t type)
{
    switch (type) {
    case DP_SHAPE_SQUARE:
        return "square";
    case DP_SHAPE_CIRCLE:
        return "circle";
    case DP_SHAPE_POLYGON:
        return "polygon";
    }
    return NULL;
}

int dp_shape_type_parse(const char *name, dp_shape_type_t *type)
{
    static const dp_shape_type_t all[] = {DP_SHAPE_SQUARE, DP_SHAPE_CIRCLE, DP_SHAPE_POLYGON};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        if (strcmp(name, dp_shape_type_name(all[i])) == 0) {
            *type = all[i];
            return 0;
        }
    return -1;
}

dp_shape_status_t dp_shape_init(dp_shape_t *s, const dp_shape_def_t *def)
{
    DP_ASSERT(s != NULL && def != NULL);
    memset(s, 0, sizeof *s);
    s->type = def->type;
    dp_shape_status_t st = DP_SHAPE_OK;
    switch (def->type) {
    case DP_SHAPE_SQUARE:
    case DP_SHAPE_CIRCLE:
        if (!isfinite(def->center[0]) || !isfinite(def->center[1]))
            st = DP_SHAPE_ERR_NOT_FINITE;
        else if (!isfinite(def->size) || !(def->size > 0.0))
            st = DP_SHAPE_ERR_SIZE;
        break;
    case DP_SHAPE_POLYGON:
        if (def->n_vertices < 3 || def->n_vertices > DP_SHAPE_MAX_VERTICES) {
            st = DP_SHAPE_ERR_VERTEX_COUNT;
            break;
        }
        for (size_t i = 0; i < def->n_vertices; i++)
            if (!isfinite(def->vertices[i][0]) || !isfinite(def->vertices[i][1]))
                st = DP_SHAPE_ERR_NOT_FINITE;
        break;
    default:
        st = DP_SHAPE_ERR_TYPE;
        break;
    }
    if (st != DP_SHAPE_OK)
        return st;

    if (def->type == DP_SHAPE_CIRCLE) {
        s->center[0] = def->center[0];
        s->center[1] = def->center[1];
        s->radius = 0.5 * def->size;
        s->area = DP_PI * s->radius * s->radius;
        s->lo[0] = s->center[0] - s->radius;
        s->lo[1] = s->center[1] - s->radius;
        s->hi[0] = s->center[0] + s->radius;
        s->hi[1] = s->center[1] + s->radius;
        return DP_SHAPE_OK;
    }
    if (def->type == DP_SHAPE_SQUARE) {
        double h = 0.5 * def->size;
        static const double corner[4][2] = {{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}};
        s->n = 4;
        for (size_t i = 0; i < 4; i++) {
            s->v[i][0] = def->center[0] + h * corner[i][0];
            s->v[i][1] = def->center[1] + h * corner[i][1];
        }
        finish_polygon(s);
        /* The mean of the corners may differ from the given centre in the last bit; keep the given one. */
        s->center[0] = def->center[0];
        s->center[1] = def->center[1];
        return DP_SHAPE_OK;
    }
    s->n = def->n_vertices;
    memcpy(s->v, def->vertices, s->n * sizeof s->v[0]);
    finish_polygon(s);
    st = check_polygon(s);
    if (st != DP_SHAPE_OK) {
        memset(s, 0, sizeof *s);
        s->type = def->type;
    }
    return st;
}

const char *dp_shape_status_message(dp_shape_status_t status)
{
    switch (status) {
    case DP_SHAPE_OK:
        return "ok";
    case DP_SHAPE_ERR_TYPE:
        return "unknown shape type";
    case DP_SHAPE_ERR_SIZE:
        return "shape size must be a positive number";
    case DP_SHAPE_ERR_NOT_FINITE:
        return "shape coordinates must be finite numbers";
    case DP_SHAPE_ERR_VERTEX_COUNT:
        return "polygon needs 3 to 64 vertices";
    case DP_SHAPE_ERR_DEGENERATE:
        return "polygon has repeated vertices or zero area";
    case DP_SHAPE_ERR_NOT_SIMPLE:
        return "polygon is not simple (edges cross, touch or overlap)";
    }
    return "unknown shape status";
}

bool dp_shape_contains(const dp_shape_t *s, const double p[2])
{
    DP_ASSERT(s->type == DP_SHAPE_CIRCLE || s->n >= 3); /* built by a successful dp_shape_init */
    if (s->type == DP_SHAPE_CIRCLE) {
        double dx = p[0] - s->center[0], dy = p[1] - s->center[1];
        return dx * dx + dy * dy < s->radius * s->radius;
    }
    bool in = false;
    for (size_t i = 0, j = s->n - 1; i < s->n; j = i++) {
        const double *a = s->v[i], *b = s->v[j];
        /* Half-open in y: an edge counts when p's horizontal line crosses it, upper end excluded. */
        if ((a[1] > p[1]) != (b[1] > p[1])) {
            double x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if (p[0] < x)
                in = !in;
        }
    }
    return in;
}

double dp_shape_distance(const dp_shape_t *s, const double p[2])
{
    DP_ASSERT(s->type == DP_SHAPE_CIRCLE || s->n >= 3);
    if (s->type == DP_SHAPE_CIRCLE)
        return fabs(hypot(p[0] - s->center[0], p[1] - s->center[1]) - s->radius);
    double best = INFINITY;
    for (size_t i = 0; i < s->n; i++) {
        const double *a = s->v[i];
        const double *b = s->v[(i + 1) % s->n];
        double ex = b[0] - a[0], ey = b[1] - a[1];
        double px = p[0] - a[0], py = p[1] - a[1];
        double t = (px * ex + py * ey) / (ex * ex + ey * ey); /* edges have non-zero length */
        t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
        double dx = px - t * ex, dy = py - t * ey;
        double d2 = dx * dx + dy * dy;
        if (d2 < best)
            best = d2;
    }
    return sqrt(best);
}

double dp_shape_outward(const dp_shape_t *s, const double p[2], double out[2])
{
    DP_ASSERT(s->type == DP_SHAPE_CIRCLE || s->n >= 3);
    double q[2];
    if (s->type == DP_SHAPE_CIRCLE) {
        const double r = hypot(p[0] - s->center[0], p[1] - s->center[1]);
        const double ux = r > 0.0 ? (p[0] - s->center[0]) / r : 1.0, uy = r > 0.0 ? (p[1] - s->center[1]) / r : 0.0;
        out[0] = ux;
        out[1] = uy;
        return fabs(r - s->radius);
    }
    double best = INFINITY;
    q[0] = p[0];
    q[1] = p[1];
    for (size_t i = 0; i < s->n; i++) {
        const double *a = s->v[i];
        const double *b = s->v[(i + 1) % s->n];
        double ex = b[0] - a[0], ey = b[1] - a[1];
        double px = p[0] - a[0], py = p[1] - a[1];
        double t = (px * ex + py * ey) / (ex * ex + ey * ey);
        t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
        double dx = px - t * ex, dy = py - t * ey;
        double d2 = dx * dx + dy * dy;
        if (d2 < best) {
            best = d2;
            q[0] = a[0] + t * ex;
            q[1] = a[1] + t * ey;
        }
    }
    const double d = sqrt(best);
    double v[2] = {q[0] - p[0], q[1] - p[1]};
    if (!dp_shape_contains(s, p)) {
        v[0] = -v[0];
        v[1] = -v[1];
    }
    if (!(d > 0.0)) {
        v[0] = p[0] - s->center[0];
        v[1] = p[1] - s->center[1];
    }
    const double n = hypot(v[0], v[1]);
    out[0] = n > 0.0 ? v[0] / n : 1.0;
    out[1] = n > 0.0 ? v[1] / n : 0.0;
    return d;
}

/* The first i in [0, n] with x0 + i dx >= x (n when none): x0 + i dx never decreases with i. */
static long first_at_or_after(double x0, double dx, long n, double x)
{
    long lo = 0, hi = n;
    while (lo < hi) {
        long mid = lo + (hi - lo) / 2;
        if (x0 + (double)mid * dx >= x)
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo;
}

/* The first i in [lo, hi) where pred flips from want, pred monotone on the range: (i -> inside circle) */
static long circle_flip(const dp_shape_t *s, double dy2, double x0, double dx, long lo, long hi, bool want)
{
    while (lo < hi) {
        long mid = lo + (hi - lo) / 2;
        double ex = x0 + (double)mid * dx - s->center[0];
        bool in = ex * ex + dy2 < s->radius * s->radius;
        if (in == want)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

size_t dp_shape_row_spans(const dp_shape_t *s, double y, double x0, double dx, long n,
                          long spans[2 * DP_SHAPE_MAX_SPANS])
{
    DP_ASSERT(s->type == DP_SHAPE_CIRCLE || s->n >= 3);
    DP_ASSERT(dx > 0.0 && n >= 0);
    if (s->type == DP_SHAPE_CIRCLE) {
        /* dp_shape_contains: ex^2 + dy^2 < r^2, ex = x - cx growing with i: true on one interval around ex = 0 */
        const double dy = y - s->center[1], dy2 = dy * dy;
        const long mid = first_at_or_after(x0, dx, n, s->center[0]); /* ex < 0 before, >= 0 from here */
        const long lo = circle_flip(s, dy2, x0, dx, 0, mid, false);  /* left part: outside, then inside */
        const long hi = circle_flip(s, dy2, x0, dx, mid, n, true);   /* right part: inside, then outside */
        if (lo >= hi)
            return 0;
        spans[0] = lo;
        spans[1] = hi;
        return 1;
    }
    /* dp_shape_contains toggles once per edge crossed with x < crossing: inside where an odd number of cuts lie above i
     */
    long cut[DP_SHAPE_MAX_VERTICES];
    size_t m = 0;
    for (size_t i = 0, j = s->n - 1; i < s->n; j = i++) {
        const double *a = s->v[i], *b = s->v[j];
        if ((a[1] > y) != (b[1] > y)) {
            double x = a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            long c = first_at_or_after(x0, dx, n, x); /* cells i < c have x0 + i dx < x */
            size_t k = m++;
            while (k > 0 && cut[k - 1] > c) {
                cut[k] = cut[k - 1];
                --k;
            }
            cut[k] = c;
        }
    }
    /* cells below cut[m-1] and at or above cut[m-2] are crossed once, and so on downwards */
    long tmp[2 * DP_SHAPE_MAX_SPANS];
    size_t nspans = 0;
    for (size_t top = m; top > 0; top = top >= 2 ? top - 2 : 0) {
        long hi = cut[top - 1], lo = top >= 2 ? cut[top - 2] : 0;
        if (lo < hi) {
            tmp[2 * nspans] = lo;
            tmp[2 * nspans + 1] = hi;
            ++nspans;
        }
        if (top < 2)
            break;
    }
    size_t out = 0;
    for (size_t k = nspans; k-- > 0;) { /* found from the top: ascending order, touching spans joined */
        if (out > 0 && spans[2 * out - 1] == tmp[2 * k]) {
            spans[2 * out - 1] = tmp[2 * k + 1];
        } else {
            spans[2 * out] = tmp[2 * k];
            spans[2 * out + 1] = tmp[2 * k + 1];
            ++out;
        }
    }
    return out;
}

double dp_shape_area(const dp_shape_t *s)
{
    return s->area;
}

void dp_shape_bbox(const dp_shape_t *s, double lo[2], double hi[2])
{
    lo[0] = s->lo[0];
    lo[1] = s->lo[1];
    hi[0] = s->hi[0];
    hi[1] = s->hi[1];
}
