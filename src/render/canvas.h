/* The renderer's drawing layer: triangles batched in pixel coordinates (origin top left, y down), lines, discs, text.
 */
#ifndef DP_RENDER_CANVAS_H
#define DP_RENDER_CANVAS_H

#include <stddef.h>
#include <stdint.h>

typedef struct {
    uint8_t r, g, b, a;
} dp_rgba_t;

/* An axis-aligned box in pixels. */
typedef struct {
    double x, y, w, h;
} dp_box_t;

typedef struct {
    float x, y;
    uint8_t c[4];
} dp_cv_vertex_t;

/*
 * Every primitive becomes triangles appended to one vertex array, drawn in order (later on top)
 * when the array is full, when the clip box changes and at the end of a picture. The array is
 * allocated once, at creation; drawing never allocates.
 */
typedef struct {
    dp_cv_vertex_t *v;
    size_t n, cap; /* vertices used, vertices allocated (a multiple of 3) */
    int w, h;      /* px, the picture */
} dp_canvas_t;

enum { DP_ALIGN_LEFT = 0, DP_ALIGN_CENTER = 1, DP_ALIGN_RIGHT = 2 };
enum { DP_ALIGN_TOP = 0, DP_ALIGN_MIDDLE = 1, DP_ALIGN_BASELINE = 2 };

/* 0xRRGGBB and an alpha 0..255 as a colour. */
dp_rgba_t dp_rgb(uint32_t rgb);
dp_rgba_t dp_rgba(uint32_t rgb, uint8_t alpha);

int dp_cv_init(dp_canvas_t *cv, size_t cap_vertices);
void dp_cv_free(dp_canvas_t *cv);
/* Sets up GL for a w x h picture on the bound framebuffer and clears it to background. */
void dp_cv_begin(dp_canvas_t *cv, int w, int h, dp_rgba_t background);
void dp_cv_flush(dp_canvas_t *cv);
/* Later primitives show only inside box (until dp_cv_unclip). */
void dp_cv_clip(dp_canvas_t *cv, dp_box_t box);
void dp_cv_unclip(dp_canvas_t *cv);

void dp_cv_tri(dp_canvas_t *cv, double x0, double y0, double x1, double y1, double x2, double y2, dp_rgba_t c);
void dp_cv_rect(dp_canvas_t *cv, double x, double y, double w, double h, dp_rgba_t c);
/* The outline of a box, width px, inside the box. */
void dp_cv_frame(dp_canvas_t *cv, double x, double y, double w, double h, double width, dp_rgba_t c);
/* A segment width px wide with square ends at the points (no caps). */
void dp_cv_line(dp_canvas_t *cv, double x0, double y0, double x1, double y1, double width, dp_rgba_t c);
void dp_cv_disc(dp_canvas_t *cv, double x, double y, double radius, dp_rgba_t c);
void dp_cv_ring(dp_canvas_t *cv, double x, double y, double radius, double width, dp_rgba_t c);
/*
 * n points xy[2i], xy[2i+1]; closed joins the last to the first. Opaque lines get round joins
 * (a disc of the line's width at every point); translucent ones none, to blend each pixel once.
 */
void dp_cv_polyline(dp_canvas_t *cv, const double *xy, size_t n, int closed, double width, dp_rgba_t c);
/* The same path in dashes of dash px separated by gap px. */
void dp_cv_dashed(dp_canvas_t *cv, const double *xy, size_t n, int closed, double width, double dash, double gap,
                  dp_rgba_t c);

/*
 * UTF-8 text in the built-in font, every font pixel scale x scale px, snapped to whole pixels.
 * halign: x is the left end, centre or right end; valign: y is the top, the middle of the capitals
 * or the baseline. vertical turns the text 90 degrees anticlockwise (read upwards); then halign
 * runs along the text (upwards from y) and valign across it (x is the tops of the glyphs, ...).
 * Returns the text's length in px.
 */
double dp_cv_text(dp_canvas_t *cv, double x, double y, const char *s, int scale, dp_rgba_t c, int halign, int valign,
                  int vertical);
double dp_cv_text_width(const char *s, int scale);

#endif
