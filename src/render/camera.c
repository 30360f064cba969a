/* The head camera: pinhole projection of the table, its frame drawn through the renderer, grey levels, calibration. */
#include "dacpaint/camera.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/rng.h"
#include "render_internal.h"

#define PI 3.14159265358979323846
#define RNG_STREAM_CAMERA 7u
/* Reflectances of what the table shows (docs/vision.md, "The picture"): grey levels are these times light, gain. */
#define REFL_TABLE 0.70
#define REFL_INK 0.08
#define REFL_PAINT 0.60
#define REFL_ARM 0.66
#define REFL_MARKER 1.00 /* the calibration's white patch */
#define JOIN_SIDES 10
#define MARKER_SIDES 20
/* The calibration pattern: a grid of dark dots, inset from the area's edges, and two level patches. */
#define CAL_NX 4
#define CAL_NY 5
#define CAL_DOT_R 0.005
#define CAL_INSET 0.015
#define CAL_PATCH 0.016

struct dp_camera {
    dp_camera_def_t def;
    double rot[3][3]; /* rows: image right, image down, optical axis (shoulder frame) */
    dp_render_t *r;
    dp_rng_t rng;
    /* The paint layer: table and paint so far, multisampled like the frame, kept between frames; a frame starts as
     * a copy of it, so a frame draws only the paint added since the last one. */
    unsigned bg_fbo, bg_rbo;
    size_t paint_drawn;                        /* paint points already in the layer */
    const double (*paint_src)[2];              /* the array they came from: another array starts the layer afresh */
    int layer_valid;                           /* 0: the layer is to be drawn afresh */
    double unit[MARKER_SIDES + JOIN_SIDES][2]; /* the unit circle, sampled for markers then joins */
};

static void normalise(double v[3])
{
    const double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    v[0] /= n;
    v[1] /= n;
    v[2] /= n;
}

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* The camera's axes: optical axis toward look_at, image right horizontal, image down completing the frame. */
static void camera_axes(const dp_camera_def_t *d, double rot[3][3])
{
    double f[3] = {d->look_at[0] - d->position[0], d->look_at[1] - d->position[1], d->look_at[2] - d->position[2]};
    normalise(f);
    const double up[3] = {0.0, 0.0, 1.0};
    double r[3], dn[3];
    cross3(f, up, r);
    normalise(r);
    cross3(f, r, dn);
    memcpy(rot[0], r, sizeof r);
    memcpy(rot[1], dn, sizeof dn);
    memcpy(rot[2], f, sizeof f);
}

int dp_camera_project(const dp_camera_def_t *d, const double p[3], double uv[2])
{
    double rot[3][3], c[3];
    camera_axes(d, rot);
    const double q[3] = {p[0] - d->position[0], p[1] - d->position[1], p[2] - d->position[2]};
    for (int i = 0; i < 3; ++i)
        c[i] = rot[i][0] * q[0] + rot[i][1] * q[1] + rot[i][2] * q[2];
    if (c[2] <= 1e-6)
        return -1;
    uv[0] = d->cx + d->fx * c[0] / c[2];
    uv[1] = d->cy + d->fy * c[1] / c[2];
    return 0;
}

static int project_ws(const dp_camera_t *c, const double ws_origin[2], const double ws[2], double z, double uv[2])
{
    const dp_camera_def_t *d = &c->def;
    const double q[3] = {ws[0] + ws_origin[0] - d->position[0], ws[1] + ws_origin[1] - d->position[1],
                         z - d->position[2]};
    double k[3];
    for (int i = 0; i < 3; ++i)
        k[i] = c->rot[i][0] * q[0] + c->rot[i][1] * q[1] + c->rot[i][2] * q[2];
    if (k[2] <= 1e-6)
        return -1;
    uv[0] = d->cx + d->fx * k[0] / k[2];
    uv[1] = d->cy + d->fy * k[1] / k[2];
    return 0;
}

dp_camera_t *dp_camera_create(const dp_camera_def_t *def, dp_error_t *err)
{
    if (dp_camera_def_check(def, err) != 0)
        return NULL;
    dp_camera_t *c = calloc(1, sizeof *c);
    if (!c) {
        dp_error_set(err, "out of memory");
        return NULL;
    }
    c->def = *def;
    camera_axes(def, c->rot);
    dp_rng_seed(&c->rng, def->seed, RNG_STREAM_CAMERA);
    for (int i = 0; i < MARKER_SIDES; ++i) {
        c->unit[i][0] = cos(2.0 * PI * i / MARKER_SIDES);
        c->unit[i][1] = sin(2.0 * PI * i / MARKER_SIDES);
    }
    for (int i = 0; i < JOIN_SIDES; ++i) {
        c->unit[MARKER_SIDES + i][0] = cos(2.0 * PI * i / JOIN_SIDES);
        c->unit[MARKER_SIDES + i][1] = sin(2.0 * PI * i / JOIN_SIDES);
    }
    c->r = dp_render_create(def->width, def->height);
    if (!c->r) {
        dp_error_set(err, "camera: no %d x %d off-screen GL context (OSMesa)", def->width, def->height);
        free(c);
        return NULL;
    }
    glGenRenderbuffers(1, &c->bg_rbo);
    glBindRenderbuffer(GL_RENDERBUFFER, c->bg_rbo);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, c->r->samples, GL_RGBA8, def->width, def->height);
    glGenFramebuffers(1, &c->bg_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, c->bg_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, c->bg_rbo);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE || glGetError() != GL_NO_ERROR) {
        dp_error_set(err, "camera: no multisampled paint layer");
        dp_camera_destroy(c);
        return NULL;
    }
    return c;
}

void dp_camera_release(dp_camera_t *c)
{
    if (c && c->r && c->r->glb)
        dp_glb_release(c->r->glb);
}

void dp_camera_destroy(dp_camera_t *c)
{
    if (!c)
        return;
    if (c->r && c->r->glb && dp_glb_make_current(c->r->glb) == 0) {
        if (c->bg_fbo)
            glDeleteFramebuffers(1, &c->bg_fbo);
        if (c->bg_rbo)
            glDeleteRenderbuffers(1, &c->bg_rbo);
    }
    dp_render_destroy(c->r);
    free(c);
}

/* The reflectance as the canvas's grey colour (light, gain and noise come after, on the read-back). */
static dp_rgba_t refl(double v)
{
    const int g = (int)lround(v * 255.0);
    const uint8_t b = (uint8_t)(g > 255 ? 255 : g);
    return (dp_rgba_t){b, b, b, 255};
}

/* A convex polygon of table points (z over the table) as a fan of triangles; skipped when a point is behind. */
static void fill_convex(dp_camera_t *c, dp_canvas_t *cv, const double ws_origin[2], const double (*pts)[2], int n,
                        double z, dp_rgba_t col)
{
    double uv[64][2];
    if (n > 64)
        n = 64;
    for (int i = 0; i < n; ++i)
        if (project_ws(c, ws_origin, pts[i], z, uv[i]) != 0)
            return;
    for (int i = 1; i + 1 < n; ++i)
        dp_cv_tri(cv, uv[0][0], uv[0][1], uv[i][0], uv[i][1], uv[i + 1][0], uv[i + 1][1], col);
}

/* A disc of radius r as a polygon of `sides` (MARKER_SIDES or JOIN_SIDES, from the camera's unit circle). */
static void fill_disc(dp_camera_t *c, dp_canvas_t *cv, const double ws_origin[2], const double ctr[2], double r,
                      int sides, double z, dp_rgba_t col)
{
    const double(*u)[2] = sides == MARKER_SIDES ? c->unit : c->unit + MARKER_SIDES;
    double pts[MARKER_SIDES][2];
    for (int i = 0; i < sides; ++i) {
        pts[i][0] = ctr[0] + r * u[i][0];
        pts[i][1] = ctr[1] + r * u[i][1];
    }
    fill_convex(c, cv, ws_origin, (const double(*)[2])pts, sides, z, col);
}

/* A band of width wd along a -> b on the table, square ends. */
static void fill_band(dp_camera_t *c, dp_canvas_t *cv, const double ws_origin[2], const double a[2], const double b[2],
                      double wd, double z, dp_rgba_t col)
{
    const double dx = b[0] - a[0], dy = b[1] - a[1], l = sqrt(dx * dx + dy * dy);
    if (!(l > 1e-9))
        return;
    const double nx = -dy / l * wd / 2.0, ny = dx / l * wd / 2.0;
    const double q[4][2] = {
        {a[0] + nx, a[1] + ny}, {b[0] + nx, b[1] + ny}, {b[0] - nx, b[1] - ny}, {a[0] - nx, a[1] - ny}};
    fill_convex(c, cv, ws_origin, q, 4, z, col);
}

/*
 * The read-back to grey. The scene is drawn in grey (r = g = b), the marker in pure red over it, so a pixel's
 * marker coverage is (r - g) / 255 and the grey behind it g / (1 - coverage): the sensor sees the surfaces'
 * reflectance times light and gain, plus the marker's radiance (an LED, brighter than any surface) over its
 * coverage, plus noise of standard deviation `noise` (near-Gaussian), rounded and clipped to 0..255.
 */
static void to_grey(dp_camera_t *c, uint8_t *gray)
{
    const dp_camera_def_t *d = &c->def;
    const uint8_t *rgb = c->r->rgb;
    const size_t n = (size_t)d->width * (size_t)d->height;
    const double k = d->light * d->gain, led = 255.0 * d->marker_radiance * k;
    for (size_t i = 0; i < n; ++i) {
        const double cov = rgb[3 * i] > rgb[3 * i + 1] ? (rgb[3 * i] - rgb[3 * i + 1]) / 255.0 : 0.0;
        double g = k * rgb[3 * i + 1] + led * cov;
        if (d->noise > 0.0) {
            /* Near-Gaussian and cheap: the sum of four uniform bytes, centred, to unit variance (Irwin-Hall). */
            const uint32_t x = dp_rng_u32(&c->rng);
            const int sum = (int)(x & 255u) + (int)((x >> 8) & 255u) + (int)((x >> 16) & 255u) + (int)(x >> 24);
            g += d->noise * (sum - 510) * (1.0 / 147.8);
        }
        gray[i] = (uint8_t)(g <= 0.0 ? 0 : (g >= 255.0 ? 255 : (int)(g + 0.5)));
    }
}

int dp_camera_render(dp_camera_t *c, const dp_camera_scene_t *s, uint8_t *gray)
{
    const dp_camera_def_t *d = &c->def;
    dp_canvas_t *cv = dp_render_begin(c->r);
    if (!cv)
        return -1;
    /* The paint layer: afresh for another paint array or a shorter one, then only the points added since. */
    glBindFramebuffer(GL_FRAMEBUFFER, c->bg_fbo);
    if (!c->layer_valid || s->paint != c->paint_src || s->n_paint < c->paint_drawn) {
        c->layer_valid = 1;
        dp_cv_rect(cv, 0, 0, d->width, d->height, refl(REFL_TABLE));
        c->paint_src = s->paint;
        c->paint_drawn = 0;
    }
    for (size_t i = c->paint_drawn ? c->paint_drawn : 1; i < s->n_paint; ++i)
        if (!isnan(s->paint[i - 1][0]) && !isnan(s->paint[i][0]))
            fill_band(c, cv, s->ws_origin, s->paint[i - 1], s->paint[i], s->paint_width, 0.0, refl(REFL_PAINT));
    c->paint_drawn = s->n_paint > 0 ? s->n_paint : 0;
    dp_cv_flush(cv);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, c->bg_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, c->r->fbo);
    glBlitFramebuffer(0, 0, d->width, d->height, 0, 0, d->width, d->height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, c->r->fbo);
    /* The border's ink over the paint (the table shows it, as the Reactable does), then the marker and the arm. */
    for (size_t i = 0; i < s->n_border; ++i) {
        const double *a = s->border[i], *b = s->border[(i + 1) % s->n_border];
        fill_band(c, cv, s->ws_origin, a, b, d->ink_width, 0.0, refl(REFL_INK));
        fill_disc(c, cv, s->ws_origin, a, d->ink_width / 2.0, JOIN_SIDES, 0.0, refl(REFL_INK));
    }
    fill_disc(c, cv, s->ws_origin, s->pen, d->marker_radius, MARKER_SIDES, 0.0, (dp_rgba_t){255, 0, 0, 255});
    if (s->show_arm) {
        /* The links over the table, in the shoulder frame: to workspace coordinates by the origin. */
        double j[4][2];
        for (int i = 0; i < 4; ++i) {
            j[i][0] = s->joints[i][0] - s->ws_origin[0];
            j[i][1] = s->joints[i][1] - s->ws_origin[1];
        }
        const double hx = j[3][0] - j[2][0], hy = j[3][1] - j[2][1], hl = sqrt(hx * hx + hy * hy);
        double hand_end[2] = {j[2][0], j[2][1]};
        if (hl > d->pen_reach) {
            hand_end[0] = j[3][0] - hx / hl * d->pen_reach;
            hand_end[1] = j[3][1] - hy / hl * d->pen_reach;
        }
        fill_band(c, cv, s->ws_origin, j[0], j[1], d->arm_width[0], d->arm_height, refl(REFL_ARM));
        fill_disc(c, cv, s->ws_origin, j[1], d->arm_width[0] / 2.0, JOIN_SIDES, d->arm_height, refl(REFL_ARM));
        fill_band(c, cv, s->ws_origin, j[1], j[2], d->arm_width[1], d->arm_height, refl(REFL_ARM));
        fill_disc(c, cv, s->ws_origin, j[2], d->arm_width[1] / 2.0, JOIN_SIDES, d->arm_height, refl(REFL_ARM));
        fill_band(c, cv, s->ws_origin, j[2], hand_end, d->arm_width[2], d->arm_height, refl(REFL_ARM));
    }
    if (dp_render_end(c->r, NULL) != 0)
        return -1;
    to_grey(c, gray);
    return 0;
}

const uint8_t *dp_camera_rgb(const dp_camera_t *c)
{
    return c->r->rgb;
}

/* The pattern's dots, row-major over X then Y: dot (ix, iy) is point ix * CAL_NY + iy. */
size_t dp_camera_calibration_points(const double lo[2], const double hi[2], double (*pts)[2], size_t cap)
{
    size_t n = 0;
    for (int ix = 0; ix < CAL_NX; ++ix)
        for (int iy = 0; iy < CAL_NY; ++iy) {
            if (n < cap) {
                pts[n][0] = lo[0] + CAL_INSET + (hi[0] - lo[0] - 2 * CAL_INSET) * ix / (CAL_NX - 1);
                pts[n][1] = lo[1] + CAL_INSET + (hi[1] - lo[1] - 2 * CAL_INSET) * iy / (CAL_NY - 1);
            }
            ++n;
        }
    return n;
}

/* The level patches: an ink square and a marker-white square, between the middle dots. */
static void patch_centres(const double lo[2], const double hi[2], double ink[2], double white[2])
{
    const double mx = 0.5 * (lo[0] + hi[0]), my = 0.5 * (lo[1] + hi[1]);
    const double gy = (hi[1] - lo[1] - 2 * CAL_INSET) / (CAL_NY - 1);
    ink[0] = white[0] = mx;
    ink[1] = my - 0.5 * gy;
    white[1] = my + 0.5 * gy;
}

int dp_camera_render_calibration(dp_camera_t *c, const double ws_origin[2], const double lo[2], const double hi[2],
                                 uint8_t *gray)
{
    const dp_camera_def_t *d = &c->def;
    dp_canvas_t *cv = dp_render_begin(c->r);
    if (!cv)
        return -1;
    c->layer_valid = 0; /* the paint layer is not this frame's: the next scene draws it afresh */
    c->paint_drawn = 0;
    dp_cv_rect(cv, 0, 0, d->width, d->height, refl(REFL_TABLE));
    double pts[CAL_NX * CAL_NY][2], ink[2], white[2];
    const size_t n = dp_camera_calibration_points(lo, hi, pts, CAL_NX * CAL_NY);
    for (size_t i = 0; i < n; ++i)
        fill_disc(c, cv, ws_origin, pts[i], CAL_DOT_R, MARKER_SIDES, 0.0, refl(REFL_INK));
    patch_centres(lo, hi, ink, white);
    const double h = CAL_PATCH / 2;
    const double qi[4][2] = {
        {ink[0] - h, ink[1] - h}, {ink[0] + h, ink[1] - h}, {ink[0] + h, ink[1] + h}, {ink[0] - h, ink[1] + h}};
    const double qw[4][2] = {{white[0] - h, white[1] - h},
                             {white[0] + h, white[1] - h},
                             {white[0] + h, white[1] + h},
                             {white[0] - h, white[1] + h}};
    fill_convex(c, cv, ws_origin, qi, 4, 0.0, refl(REFL_INK));
    fill_convex(c, cv, ws_origin, qw, 4, 0.0, refl(REFL_MARKER));
    if (dp_render_end(c->r, NULL) != 0)
        return -1;
    to_grey(c, gray);
    return 0;
}

/* Solves the n x n system a x = b in place (partial pivoting); 0, or -1 when singular. */
static int solve(double *a, double *b, int n)
{
    for (int k = 0; k < n; ++k) {
        int p = k;
        for (int i = k + 1; i < n; ++i)
            if (fabs(a[i * n + k]) > fabs(a[p * n + k]))
                p = i;
        if (fabs(a[p * n + k]) < 1e-300)
            return -1;
        if (p != k) {
            for (int j = 0; j < n; ++j) {
                const double t = a[k * n + j];
                a[k * n + j] = a[p * n + j];
                a[p * n + j] = t;
            }
            const double t = b[k];
            b[k] = b[p];
            b[p] = t;
        }
        for (int i = k + 1; i < n; ++i) {
            const double f = a[i * n + k] / a[k * n + k];
            for (int j = k; j < n; ++j)
                a[i * n + j] -= f * a[k * n + j];
            b[i] -= f * b[k];
        }
    }
    for (int k = n - 1; k >= 0; --k) {
        double s = b[k];
        for (int j = k + 1; j < n; ++j)
            s -= a[k * n + j] * b[j];
        b[k] = s / a[k * n + k];
    }
    return 0;
}

/* Least squares of the homography p -> q (h22 = 1) over n pairs, each side normalised (centroid, scale) first. */
static int fit_homography(const double (*p)[2], const double (*q)[2], size_t n, double h[9])
{
    double mp[2] = {0, 0}, mq[2] = {0, 0}, sp = 0, sq = 0;
    for (size_t i = 0; i < n; ++i)
        for (int a = 0; a < 2; ++a) {
            mp[a] += p[i][a] / (double)n;
            mq[a] += q[i][a] / (double)n;
        }
    for (size_t i = 0; i < n; ++i) {
        sp += hypot(p[i][0] - mp[0], p[i][1] - mp[1]) / (double)n;
        sq += hypot(q[i][0] - mq[0], q[i][1] - mq[1]) / (double)n;
    }
    const double kp = sqrt(2.0) / sp, kq = sqrt(2.0) / sq;
    double ata[64] = {0}, atb[8] = {0};
    for (size_t i = 0; i < n; ++i) {
        const double x = (p[i][0] - mp[0]) * kp, y = (p[i][1] - mp[1]) * kp;
        const double X = (q[i][0] - mq[0]) * kq, Y = (q[i][1] - mq[1]) * kq;
        const double r1[8] = {x, y, 1, 0, 0, 0, -x * X, -y * X}, r2[8] = {0, 0, 0, x, y, 1, -x * Y, -y * Y};
        for (int a = 0; a < 8; ++a) {
            atb[a] += r1[a] * X + r2[a] * Y;
            for (int b = 0; b < 8; ++b)
                ata[a * 8 + b] += r1[a] * r1[b] + r2[a] * r2[b];
        }
    }
    if (solve(ata, atb, 8) != 0)
        return -1;
    /* Undo the normalisations: H = Tq^-1 Hn Tp. */
    const double hn[9] = {atb[0], atb[1], atb[2], atb[3], atb[4], atb[5], atb[6], atb[7], 1.0};
    const double tp[9] = {kp, 0, -kp * mp[0], 0, kp, -kp * mp[1], 0, 0, 1};
    const double tqi[9] = {1 / kq, 0, mq[0], 0, 1 / kq, mq[1], 0, 0, 1};
    double t[9], r[9];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            t[i * 3 + j] = 0;
            for (int k = 0; k < 3; ++k)
                t[i * 3 + j] += hn[i * 3 + k] * tp[k * 3 + j];
        }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            r[i * 3 + j] = 0;
            for (int k = 0; k < 3; ++k)
                r[i * 3 + j] += tqi[i * 3 + k] * t[k * 3 + j];
        }
    for (int i = 0; i < 9; ++i)
        h[i] = r[i] / r[8];
    return 0;
}

static void apply_h(const double h[9], const double p[2], double q[2])
{
    const double w = h[6] * p[0] + h[7] * p[1] + h[8];
    q[0] = (h[0] * p[0] + h[1] * p[1] + h[2]) / w;
    q[1] = (h[3] * p[0] + h[4] * p[1] + h[5]) / w;
}

static void invert3(const double m[9], double r[9])
{
    const double det =
        m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
    r[0] = (m[4] * m[8] - m[5] * m[7]) / det;
    r[1] = (m[2] * m[7] - m[1] * m[8]) / det;
    r[2] = (m[1] * m[5] - m[2] * m[4]) / det;
    r[3] = (m[5] * m[6] - m[3] * m[8]) / det;
    r[4] = (m[0] * m[8] - m[2] * m[6]) / det;
    r[5] = (m[2] * m[3] - m[0] * m[5]) / det;
    r[6] = (m[3] * m[7] - m[4] * m[6]) / det;
    r[7] = (m[1] * m[6] - m[0] * m[7]) / det;
    r[8] = (m[0] * m[4] - m[1] * m[3]) / det;
    for (int i = 0; i < 9; ++i)
        r[i] /= r[8] == 0 ? 1 : r[8];
}

static int q_fit(double v, double scale, int32_t *out)
{
    const double x = v * scale;
    if (!(fabs(x) < 2147483647.0))
        return -1;
    *out = (int32_t)lround(x);
    return 0;
}

typedef struct {
    double u, v;
} blob_t;

/* Dark blobs (4-connected, below thr) of at least 2 pixels: their darkness-weighted centroids, at most cap. */
static size_t find_blobs(const uint8_t *g, int w, int h, int thr, blob_t *out, size_t cap, int *too_many)
{
    uint8_t *seen = calloc((size_t)w * (size_t)h, 1);
    int *stack = malloc(sizeof(int) * (size_t)w * (size_t)h);
    size_t n = 0;
    *too_many = 0;
    if (!seen || !stack) {
        free(seen);
        free(stack);
        return 0;
    }
    for (int i = 0; i < w * h; ++i) {
        if (seen[i] || g[i] >= thr)
            continue;
        int top = 0, count = 0;
        double sw = 0, su = 0, sv = 0;
        stack[top++] = i;
        seen[i] = 1;
        while (top) {
            const int k = stack[--top], x = k % w, y = k / w;
            const double wt = thr - g[k];
            sw += wt;
            su += wt * x;
            sv += wt * y;
            ++count;
            const int nb[4] = {x > 0 ? k - 1 : -1, x + 1 < w ? k + 1 : -1, y > 0 ? k - w : -1, y + 1 < h ? k + w : -1};
            for (int j = 0; j < 4; ++j)
                if (nb[j] >= 0 && !seen[nb[j]] && g[nb[j]] < thr) {
                    seen[nb[j]] = 1;
                    stack[top++] = nb[j];
                }
        }
        if (count < 2)
            continue;
        if (n < cap)
            out[n] = (blob_t){su / sw, sv / sw};
        else
            *too_many = 1;
        ++n;
    }
    free(seen);
    free(stack);
    return n < cap ? n : cap;
}

/* The median grey level in a square of half side r px around an image point. */
static double patch_level(const uint8_t *g, int w, int h, const double uv[2], int r)
{
    int hist[256] = {0}, n = 0;
    const int cu = (int)lround(uv[0]), cv = (int)lround(uv[1]);
    for (int y = cv - r; y <= cv + r; ++y)
        for (int x = cu - r; x <= cu + r; ++x)
            if (x >= 0 && y >= 0 && x < w && y < h) {
                ++hist[g[y * w + x]];
                ++n;
            }
    for (int i = 0, acc = 0; i < 256; ++i)
        if ((acc += hist[i]) * 2 >= n)
            return i;
    return 0;
}

int dp_camera_calibrate(const dp_camera_def_t *def, const double ws_origin[2], const uint8_t *gray, const double lo[2],
                        const double hi[2], const int32_t threshold_q24[DP_VISION_N_CS], dp_vision_config_t *out,
                        double *rms_px, dp_error_t *err)
{
    const int w = def->width, h = def->height;
    /* The table's level: the histogram's mode (most of the frame is bare table). */
    int hist[256] = {0};
    for (int i = 0; i < w * h; ++i)
        ++hist[gray[i]];
    int mode = 0;
    for (int i = 1; i < 256; ++i)
        if (hist[i] > hist[mode])
            mode = i;
    enum { N = CAL_NX * CAL_NY };
    blob_t b[N + 4];
    int too_many = 0;
    const size_t nb = find_blobs(gray, w, h, mode / 2, b, N + 4, &too_many);
    /* The dots and the ink patch: N + 1 blobs; the patch is the largest, found as the one nearest the middle row. */
    if (nb != N + 1 || too_many) {
        dp_error_set(err, "camera calibration: %zu dark blobs found, %d expected (pattern out of view?)", nb, N + 1);
        return -1;
    }
    /*
     * Which dot is which: each blob goes to the nearest of the pattern's points as the camera's nominal pose
     * (def) predicts them, the ink patch among them; every point must get exactly one blob, within half the
     * smallest spacing of the predictions. The fit then replaces the nominal pose by what the image shows.
     */
    double pts[N + 1][2], img[N][2], tab[N][2], pred[N + 1][2], white_at[2];
    dp_camera_calibration_points(lo, hi, pts, N);
    patch_centres(lo, hi, pts[N], white_at);
    double g0[9];
    dp_camera_homography(def, ws_origin, g0);
    for (int i = 0; i <= N; ++i)
        apply_h(g0, pts[i], pred[i]);
    double spacing = 1e300;
    for (int i = 0; i <= N; ++i)
        for (int j = i + 1; j <= N; ++j)
            spacing = fmin(spacing, hypot(pred[i][0] - pred[j][0], pred[i][1] - pred[j][1]));
    int owner[N + 1];
    for (int i = 0; i <= N; ++i)
        owner[i] = -1;
    for (size_t k = 0; k < nb; ++k) {
        int best = 0;
        for (int i = 1; i <= N; ++i)
            if (hypot(b[k].u - pred[i][0], b[k].v - pred[i][1]) < hypot(b[k].u - pred[best][0], b[k].v - pred[best][1]))
                best = i;
        if (owner[best] >= 0 || hypot(b[k].u - pred[best][0], b[k].v - pred[best][1]) > 0.5 * spacing) {
            dp_error_set(err, "camera calibration: a dot is not where the camera's nominal pose puts one");
            return -1;
        }
        owner[best] = (int)k;
    }
    size_t nd = 0;
    for (int i = 0; i < N; ++i, ++nd) {
        img[nd][0] = b[owner[i]].u;
        img[nd][1] = b[owner[i]].v;
        tab[nd][0] = pts[i][0];
        tab[nd][1] = pts[i][1];
    }
    double hm[9], g[9];
    if (nd != N || fit_homography((const double(*)[2])img, (const double(*)[2])tab, nd, hm) != 0) {
        dp_error_set(err, "camera calibration: the dots do not give a homography");
        return -1;
    }
    invert3(hm, g);
    double ss = 0;
    for (size_t i = 0; i < nd; ++i) {
        double uv[2];
        apply_h(g, tab[i], uv);
        ss += (uv[0] - img[i][0]) * (uv[0] - img[i][0]) + (uv[1] - img[i][1]) * (uv[1] - img[i][1]);
    }
    *rms_px = sqrt(ss / (double)nd);
    /* The levels, sampled at the patches through the fitted map. */
    double pi[2], pw[2], ui[2], uw[2];
    patch_centres(lo, hi, pi, pw);
    apply_h(g, pi, ui);
    apply_h(g, pw, uw);
    const double ink = patch_level(gray, w, h, ui, 1), white = patch_level(gray, w, h, uw, 1), table = mode;
    if (!(white > table + 10 && table > ink + 20)) {
        dp_error_set(err, "camera calibration: levels ink %.0f, table %.0f, white %.0f do not separate", ink, table,
                     white);
        return -1;
    }
    memset(out, 0, sizeof *out);
    out->width = (uint16_t)w;
    out->height = (uint16_t)h;
    out->ink_max = (uint8_t)lround(table - 0.35 * (table - ink)); /* a thin line straddling two pixels stays found */
    out->marker_min = (uint8_t)lround(0.5 * (table + white));
    out->marker_low = (uint8_t)lround(table + 0.25 * (white - table));
    out->marker_min_pixels = 1;
    out->cell_q24 = (int32_t)lround(0.001 * 16777216.0);
    /*
     * The ink as the window sees it: thresholded at 30 % of the contrast, a line thinner than a pixel looks wider
     * by the blur, measured at 0.45 px on each side (docs/vision.md); the pixel's size on the table at the area's
     * middle, from the fitted map, turns that into metres.
     */
    const double mid[2] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])};
    double mid_px[2], q0[2], q1[2], q2[2];
    apply_h(g, mid, mid_px);
    apply_h(hm, mid_px, q0);
    apply_h(hm, (double[2]){mid_px[0] + 1.0, mid_px[1]}, q1);
    apply_h(hm, (double[2]){mid_px[0], mid_px[1] + 1.0}, q2);
    const double px_m = sqrt(fabs((q1[0] - q0[0]) * (q2[1] - q0[1]) - (q1[1] - q0[1]) * (q2[0] - q0[0])));
    out->ink_half_width_q24 = (int32_t)lround((0.5 * def->ink_width + 0.45 * px_m) * 16777216.0);
    /* The LED saturates the pixels it touches: it hides the ink within its radius and half a pixel more (typical). */
    out->marker_hide_q24 = (int32_t)lround((def->marker_radius + 0.5 * px_m) * 16777216.0);
    memcpy(out->threshold_q24, threshold_q24, sizeof out->threshold_q24);
    const int bad = dp_camera_fill_homographies(g, out);
    if (bad) {
        dp_error_set(err, "camera calibration: the homography does not fit the core's formats");
        return -1;
    }
    return 0;
}

void dp_camera_homography(const dp_camera_def_t *d, const double ws_origin[2], double g[9])
{
    double rot[3][3];
    camera_axes(d, rot);
    const double rows[3][3] = {{d->fx * rot[0][0] + d->cx * rot[2][0], d->fx * rot[0][1] + d->cx * rot[2][1],
                                d->fx * rot[0][2] + d->cx * rot[2][2]},
                               {d->fy * rot[1][0] + d->cy * rot[2][0], d->fy * rot[1][1] + d->cy * rot[2][1],
                                d->fy * rot[1][2] + d->cy * rot[2][2]},
                               {rot[2][0], rot[2][1], rot[2][2]}};
    const double off[3] = {ws_origin[0] - d->position[0], ws_origin[1] - d->position[1], -d->position[2]};
    double m[9];
    for (int i = 0; i < 3; ++i) {
        m[3 * i] = rows[i][0];
        m[3 * i + 1] = rows[i][1];
        m[3 * i + 2] = rows[i][0] * off[0] + rows[i][1] * off[1] + rows[i][2] * off[2];
    }
    for (int i = 0; i < 9; ++i)
        g[i] = m[i] / m[8];
}

int dp_camera_fill_homographies(const double g[9], dp_vision_config_t *out)
{
    double hm[9];
    invert3(g, hm);
    int bad = 0;
    for (int i = 0; i < 8; ++i)
        bad |= q_fit(hm[i], 1073741824.0, &out->h_q30[i]);
    for (int i = 0; i < 6; ++i)
        bad |= q_fit(g[i], 65536.0, &out->g_num_q16[i]);
    bad |= q_fit(g[6], 16777216.0, &out->g_den_q24[0]);
    bad |= q_fit(g[7], 16777216.0, &out->g_den_q24[1]);
    return bad ? -1 : 0;
}

void dp_camera_config_h(const dp_vision_config_t *cfg, double h[9])
{
    for (int i = 0; i < 8; ++i)
        h[i] = cfg->h_q30[i] / 1073741824.0;
    h[8] = 1.0;
}
