/* The renderer's drawing layer: primitives as triangles in one preallocated vertex array, drawn by GL in order. */
#include "canvas.h"

#include "font.h"
#include "gl_backend.h" /* the gl* entry points, loaded with the library */

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define DISC_STEP_PX 2.5 /* px of circumference per disc segment: smooth at any radius */
#define DISC_MIN_SEGMENTS 8
#define DISC_MAX_SEGMENTS 128

dp_rgba_t dp_rgb(uint32_t rgb)
{
    return dp_rgba(rgb, 255);
}

dp_rgba_t dp_rgba(uint32_t rgb, uint8_t alpha)
{
    dp_rgba_t c = {(uint8_t)(rgb >> 16), (uint8_t)(rgb >> 8), (uint8_t)rgb, alpha};
    return c;
}

int dp_cv_init(dp_canvas_t *cv, size_t cap_vertices)
{
    memset(cv, 0, sizeof *cv);
    cap_vertices -= cap_vertices % 3;
    cv->v = malloc(cap_vertices * sizeof *cv->v);
    if (!cv->v)
        return -1;
    cv->cap = cap_vertices;
    return 0;
}

void dp_cv_free(dp_canvas_t *cv)
{
    free(cv->v);
    memset(cv, 0, sizeof *cv);
}

void dp_cv_begin(dp_canvas_t *cv, int w, int h, dp_rgba_t background)
{
    cv->w = w;
    cv->h = h;
    cv->n = 0;
    glViewport(0, 0, w, h);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_LIGHTING);
    glDisable(GL_TEXTURE_2D);
    glEnable(GL_MULTISAMPLE);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    /* y down: row 0 of the picture is the top, as it is in the PNG */
    glOrtho(0.0, (double)w, (double)h, 0.0, -1.0, 1.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glClearColor(background.r / 255.0f, background.g / 255.0f, background.b / 255.0f, background.a / 255.0f);
    glClear(GL_COLOR_BUFFER_BIT);
}

void dp_cv_flush(dp_canvas_t *cv)
{
    if (cv->n == 0)
        return;
    glVertexPointer(2, GL_FLOAT, sizeof *cv->v, &cv->v[0].x);
    glColorPointer(4, GL_UNSIGNED_BYTE, sizeof *cv->v, cv->v[0].c);
    glDrawArrays(GL_TRIANGLES, 0, (GLsizei)cv->n);
    /* llvmpipe keeps every queued triangle until the frame is read back: a painting of 2 x 10^5 rows held 341 MB.
     * Finishing each batch bounds that (166 MB) and changes no pixel: GL draws the batches in the same order. */
    glFinish();
    cv->n = 0;
}

void dp_cv_clip(dp_canvas_t *cv, dp_box_t box)
{
    dp_cv_flush(cv);
    int x0 = (int)floor(box.x), x1 = (int)ceil(box.x + box.w);
    int y0 = (int)floor(box.y), y1 = (int)ceil(box.y + box.h);
    /* an empty box (a picture too small for its layout) clips everything away */
    if (x1 < x0)
        x1 = x0;
    if (y1 < y0)
        y1 = y0;
    glEnable(GL_SCISSOR_TEST);
    /* GL counts scissor rows from the bottom */
    glScissor(x0, cv->h - y1, x1 - x0, y1 - y0);
}

void dp_cv_unclip(dp_canvas_t *cv)
{
    dp_cv_flush(cv);
    glDisable(GL_SCISSOR_TEST);
}

static void vertex(dp_cv_vertex_t *v, double x, double y, dp_rgba_t c)
{
    v->x = (float)x;
    v->y = (float)y;
    v->c[0] = c.r;
    v->c[1] = c.g;
    v->c[2] = c.b;
    v->c[3] = c.a;
}

void dp_cv_tri(dp_canvas_t *cv, double x0, double y0, double x1, double y1, double x2, double y2, dp_rgba_t c)
{
    if (cv->n + 3 > cv->cap)
        dp_cv_flush(cv);
    dp_cv_vertex_t *v = cv->v + cv->n;
    vertex(v, x0, y0, c);
    vertex(v + 1, x1, y1, c);
    vertex(v + 2, x2, y2, c);
    cv->n += 3;
}

static void quad(dp_canvas_t *cv, double x0, double y0, double x1, double y1, double x2, double y2, double x3,
                 double y3, dp_rgba_t c)
{
    dp_cv_tri(cv, x0, y0, x1, y1, x2, y2, c);
    dp_cv_tri(cv, x0, y0, x2, y2, x3, y3, c);
}

void dp_cv_rect(dp_canvas_t *cv, double x, double y, double w, double h, dp_rgba_t c)
{
    quad(cv, x, y, x + w, y, x + w, y + h, x, y + h, c);
}

void dp_cv_frame(dp_canvas_t *cv, double x, double y, double w, double h, double width, dp_rgba_t c)
{
    dp_cv_rect(cv, x, y, w, width, c);
    dp_cv_rect(cv, x, y + h - width, w, width, c);
    dp_cv_rect(cv, x, y + width, width, h - 2 * width, c);
    dp_cv_rect(cv, x + w - width, y + width, width, h - 2 * width, c);
}

void dp_cv_line(dp_canvas_t *cv, double x0, double y0, double x1, double y1, double width, dp_rgba_t c)
{
    double dx = x1 - x0, dy = y1 - y0;
    double len = sqrt(dx * dx + dy * dy);
    if (len <= 0.0)
        return;
    double nx = -dy / len * width * 0.5, ny = dx / len * width * 0.5;
    quad(cv, x0 + nx, y0 + ny, x1 + nx, y1 + ny, x1 - nx, y1 - ny, x0 - nx, y0 - ny, c);
}

static int disc_segments(double radius)
{
    int n = (int)ceil(2.0 * PI * radius / DISC_STEP_PX);
    return n < DISC_MIN_SEGMENTS ? DISC_MIN_SEGMENTS : n > DISC_MAX_SEGMENTS ? DISC_MAX_SEGMENTS : n;
}

void dp_cv_disc(dp_canvas_t *cv, double x, double y, double radius, dp_rgba_t c)
{
    int n = disc_segments(radius);
    double px = x + radius, py = y;
    for (int i = 1; i <= n; ++i) {
        double a = 2.0 * PI * i / n;
        double qx = x + radius * cos(a), qy = y + radius * sin(a);
        dp_cv_tri(cv, x, y, px, py, qx, qy, c);
        px = qx;
        py = qy;
    }
}

void dp_cv_ring(dp_canvas_t *cv, double x, double y, double radius, double width, dp_rgba_t c)
{
    int n = disc_segments(radius);
    double ro = radius + width * 0.5, ri = radius - width * 0.5;
    if (ri < 0.0)
        ri = 0.0;
    for (int i = 0; i < n; ++i) {
        double a0 = 2.0 * PI * i / n, a1 = 2.0 * PI * (i + 1) / n;
        double c0 = cos(a0), s0 = sin(a0), c1 = cos(a1), s1 = sin(a1);
        quad(cv, x + ro * c0, y + ro * s0, x + ro * c1, y + ro * s1, x + ri * c1, y + ri * s1, x + ri * c0, y + ri * s0,
             c);
    }
}

void dp_cv_polyline(dp_canvas_t *cv, const double *xy, size_t n, int closed, double width, dp_rgba_t c)
{
    if (n < 2)
        return;
    size_t segs = closed ? n : n - 1;
    for (size_t i = 0; i < segs; ++i) {
        size_t j = (i + 1) % n;
        dp_cv_line(cv, xy[2 * i], xy[2 * i + 1], xy[2 * j], xy[2 * j + 1], width, c);
    }
    if (c.a == 255 && width > 1.5) {
        size_t first = closed ? 0 : 1, last = closed ? n : n - 1;
        for (size_t i = first; i < last; ++i)
            dp_cv_disc(cv, xy[2 * i], xy[2 * i + 1], width * 0.5, c);
    }
}

void dp_cv_dashed(dp_canvas_t *cv, const double *xy, size_t n, int closed, double width, double dash, double gap,
                  dp_rgba_t c)
{
    if (n < 2 || dash <= 0.0 || gap < 0.0)
        return;
    size_t segs = closed ? n : n - 1;
    double phase = 0.0; /* distance into the current dash + gap period */
    double period = dash + gap;
    for (size_t i = 0; i < segs; ++i) {
        size_t j = (i + 1) % n;
        double x0 = xy[2 * i], y0 = xy[2 * i + 1];
        double dx = xy[2 * j] - x0, dy = xy[2 * j + 1] - y0;
        double len = sqrt(dx * dx + dy * dy);
        double s = 0.0;
        while (s < len) {
            double step;
            if (phase < dash) {
                step = fmin(dash - phase, len - s);
                dp_cv_line(cv, x0 + dx * s / len, y0 + dy * s / len, x0 + dx * (s + step) / len,
                           y0 + dy * (s + step) / len, width, c);
            } else {
                step = fmin(period - phase, len - s);
            }
            s += step;
            phase += step;
            if (phase >= period)
                phase -= period;
        }
    }
}

/* Next code point of UTF-8 text; malformed bytes come out as '?', one byte each. */
static uint32_t next_codepoint(const char **p)
{
    const unsigned char *s = (const unsigned char *)*p;
    uint32_t cp = '?';
    size_t len = 1;
    if (s[0] < 0x80) {
        cp = s[0];
    } else if ((s[0] & 0xE0) == 0xC0 && (s[1] & 0xC0) == 0x80) {
        cp = ((uint32_t)(s[0] & 0x1F) << 6) | (s[1] & 0x3F);
        len = 2;
    } else if ((s[0] & 0xF0) == 0xE0 && (s[1] & 0xC0) == 0x80 && (s[2] & 0xC0) == 0x80) {
        cp = ((uint32_t)(s[0] & 0x0F) << 12) | ((uint32_t)(s[1] & 0x3F) << 6) | (s[2] & 0x3F);
        len = 3;
    }
    *p += len;
    return cp;
}

static size_t count_codepoints(const char *s)
{
    size_t n = 0;
    while (*s) {
        next_codepoint(&s);
        ++n;
    }
    return n;
}

double dp_cv_text_width(const char *s, int scale)
{
    size_t n = count_codepoints(s);
    return n == 0 ? 0.0 : (double)((n * DP_FONT_ADVANCE - 1) * (size_t)scale);
}

double dp_cv_text(dp_canvas_t *cv, double x, double y, const char *s, int scale, dp_rgba_t c, int halign, int valign,
                  int vertical)
{
    double len = dp_cv_text_width(s, scale);
    double along = halign == DP_ALIGN_CENTER ? -len * 0.5 : halign == DP_ALIGN_RIGHT ? -len : 0.0;
    double across = valign == DP_ALIGN_MIDDLE ? -3.5 * scale : valign == DP_ALIGN_BASELINE ? -7.0 * scale : 0.0;
    /* the glyph grid's origin (top left of the first glyph, before turning), on whole pixels */
    double ox, oy;
    if (vertical) {
        ox = floor(x + across + 0.5);
        oy = floor(y - along + 0.5);
    } else {
        ox = floor(x + along + 0.5);
        oy = floor(y + across + 0.5);
    }
    double sc = (double)scale;
    for (int k = 0; *s; ++k) {
        int g = dp_font_glyph(next_codepoint(&s));
        for (int row = 0; row < DP_FONT_H; ++row) {
            /* one rectangle per run of set pixels in the row */
            for (int col = 0; col < DP_FONT_W;) {
                if (!dp_font_pixel(g, col, row)) {
                    ++col;
                    continue;
                }
                int end = col;
                while (end < DP_FONT_W && dp_font_pixel(g, end, row))
                    ++end;
                double a0 = (k * DP_FONT_ADVANCE + col) * sc, a1 = (k * DP_FONT_ADVANCE + end) * sc;
                double b0 = row * sc, b1 = (row + 1) * sc;
                if (vertical)
                    dp_cv_rect(cv, ox + b0, oy - a1, b1 - b0, a1 - a0, c);
                else
                    dp_cv_rect(cv, ox + a0, oy + b0, a1 - a0, b1 - b0, c);
                col = end;
            }
        }
    }
    return len;
}
