/* A shape on the table: its def, point-in-shape, exact distance to the boundary, area, bounding box. */
#ifndef DACPAINT_SHAPE_H
#define DACPAINT_SHAPE_H

#include <stdbool.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DP_SHAPE_MAX_VERTICES 64 /* polygon vertices */

typedef enum { DP_SHAPE_SQUARE = 0, DP_SHAPE_CIRCLE = 1, DP_SHAPE_POLYGON = 2 } dp_shape_type_t;

/* The name a file gives the type ("square", "circle", "polygon"); NULL for a value outside the enum. */
const char *dp_shape_type_name(dp_shape_type_t type);
/* The type of a name; -1 when name is none of them. */
int dp_shape_type_parse(const char *name, dp_shape_type_t *type);

/* A shape on the table, in workspace coordinates (m): what dp_shape_init builds from. */
typedef struct {
    dp_shape_type_t type;                      /* default square */
    double center[2];                          /* m, default [0, 0]; square and circle */
    double size;                               /* m, square: side, circle: diameter; default 0.10; (0, 1] */
    size_t n_vertices;                         /* polygon: 3..DP_SHAPE_MAX_VERTICES */
    double vertices[DP_SHAPE_MAX_VERTICES][2]; /* m, polygon: simple, either orientation */
} dp_shape_def_t;

/* Why a shape description was refused. DP_SHAPE_OK is 0; every refusal is non-zero. */
typedef enum {
    DP_SHAPE_OK = 0,
    DP_SHAPE_ERR_TYPE,         /* type is not square, circle or polygon */
    DP_SHAPE_ERR_SIZE,         /* square or circle: size not finite or <= 0 */
    DP_SHAPE_ERR_NOT_FINITE,   /* a centre or vertex coordinate is NaN or infinite */
    DP_SHAPE_ERR_VERTEX_COUNT, /* polygon: fewer than 3 or more than DP_SHAPE_MAX_VERTICES vertices */
    DP_SHAPE_ERR_DEGENERATE,   /* polygon: two consecutive vertices equal, or (numerically) zero area */
    DP_SHAPE_ERR_NOT_SIMPLE    /* polygon: two edges cross, touch, or fold back on each other */
} dp_shape_status_t;

/*
 * A shape ready for queries, in the coordinates of its description (workspace, m). A square is
 * kept as its 4-vertex polygon, so squares and polygons share one code path; a circle keeps centre
 * and radius. Plain data: copy it freely.
 */
typedef struct {
    dp_shape_type_t type;
    double center[2];                   /* m; square and circle; polygon: mean of the vertices */
    double radius;                      /* m; circle only */
    size_t n;                           /* boundary vertices: square 4, polygon n, circle 0 */
    double v[DP_SHAPE_MAX_VERTICES][2]; /* m; in the order given (either orientation) */
    double area;                        /* m^2 */
    double lo[2], hi[2];                /* m; axis-aligned bounding box */
} dp_shape_t;

/* Builds *s from a description; on a refusal *s is left zeroed with type as given. */
dp_shape_status_t dp_shape_init(dp_shape_t *s, const dp_shape_def_t *def);
/* A short English phrase for a status ("polygon edges cross", ...); never NULL. */
const char *dp_shape_status_message(dp_shape_status_t status);

/*
 * Point in shape. Polygons: even-odd crossing rule with half-open edges, so either orientation
 * and concave outlines work, and a point on an edge shared by two tiles of a partition belongs to
 * exactly one. Circle: |p - c| < r. A point exactly on the boundary may go either way (measure zero).
 */
bool dp_shape_contains(const dp_shape_t *s, const double p[2]);
/* Unsigned distance (m) from p to the nearest boundary point: min over edges of the point-segment
 * distance; circle: | |p - c| - r |. */
double dp_shape_distance(const dp_shape_t *s, const double p[2]);
/*
 * The outward normal at the boundary point nearest p, as a unit vector in out: from p to that point when p is
 * inside, from it to p when outside (so the same on both sides of the border). The nearest point is the one
 * dp_shape_distance measures (the first edge of the smallest distance); at distance 0 the direction from the
 * shape's centre to p, and +x when p is the centre. Returns the distance.
 */
double dp_shape_outward(const dp_shape_t *s, const double p[2], double out[2]);
/*
 * One row of a raster: the i in [0, n) for which dp_shape_contains(s, {x0 + i * dx, y}) holds
 * (the x computed exactly so, dx > 0), as sorted, disjoint, non-touching half-open spans [lo, hi) written to
 * spans[2 m], spans[2 m + 1]. The same answer cell by cell, bit for bit, at the cost of one
 * crossing per edge and a binary search: the coverage raster's per-shape precomputation.
 * Returns the number of spans m (at most DP_SHAPE_MAX_SPANS, enough for any valid shape).
 */
#define DP_SHAPE_MAX_SPANS (DP_SHAPE_MAX_VERTICES / 2 + 1)
size_t dp_shape_row_spans(const dp_shape_t *s, double y, double x0, double dx, long n,
                          long spans[2 * DP_SHAPE_MAX_SPANS]);
double dp_shape_area(const dp_shape_t *s);                           /* m^2 */
void dp_shape_bbox(const dp_shape_t *s, double lo[2], double hi[2]); /* m */

#ifdef __cplusplus
}
#endif

#endif
