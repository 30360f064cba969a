/* Tests of the renderer: pixels of known scenes, PNG round trip, byte-identical repeats, every figure. */
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/render.h"

#include "support/cu_run.h"
#include "support/run_cmd.h"
#include "support/tmpdir.h"

#include <CUnit/CUnit.h>
#include <errno.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define W 1200
#define H 600
#define PI 3.14159265358979323846

static dp_render_t *R;
static char outdir[256];
static int keep_pictures;

static void out_path(char *buf, size_t len, const char *name)
{
    snprintf(buf, len, "%s/%s", outdir, name);
}

/* ---- a synthetic run: a wandering pen, a teacher who grasps outside the shape, a CR that grows ---- */

static uint64_t rng;
static double uniform(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static double clampd(double v, double lo, double hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}

/* Distance to the boundary of a square or circle, and whether (x, y) is inside. */
static double boundary_distance(const dp_shape_def_t *sh, double x, double y, int *inside)
{
    double dx = x - sh->center[0], dy = y - sh->center[1];
    if (sh->type == DP_SHAPE_CIRCLE) {
        double r = sqrt(dx * dx + dy * dy), R0 = sh->size * 0.5;
        *inside = r < R0;
        return fabs(r - R0);
    }
    double h = sh->size * 0.5, ax = fabs(dx), ay = fabs(dy);
    *inside = ax < h && ay < h;
    if (*inside)
        return fmin(h - ax, h - ay);
    double ox = fmax(ax - h, 0.0), oy = fmax(ay - h, 0.0);
    return sqrt(ox * ox + oy * oy);
}

/* Joint angles that put the pen at workspace (x, y) with the hand pointing forward (planar 3R). */
static void inverse_kinematics(const dp_render_scene_t *s, double x, double y, double q[3])
{
    double wx = x + s->area_origin[0] - s->links[2], wy = y + s->area_origin[1];
    double L1 = s->links[0], L2 = s->links[1];
    double c = clampd((wx * wx + wy * wy - L1 * L1 - L2 * L2) / (2.0 * L1 * L2), -1.0, 1.0);
    q[1] = acos(c);
    q[0] = atan2(wy, wx) - atan2(L2 * sin(q[1]), L1 + L2 * cos(q[1]));
    q[2] = -q[0] - q[1];
}

/* The default experiment's scene (config defaults: area, arm, a 10 cm shape at the centre) with the given type. */
static void default_scene(dp_render_scene_t *s, dp_shape_type_t type)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_config_map_scene(&cfg, s);
    s->shapes[0].type = type;
}

/*
 * n iterations: exploring moves of ~3 cm over 25 iterations, a teacher grasping after 15
 * iterations outside and letting go after 10 inside, going home on the grasp, and (adaptive)
 * a CR that grows with k near the border and sends the pen home by itself.
 */
static void synth_trace(dp_trace_t *t, const dp_render_scene_t *s, long n, int adaptive, long switch_at, uint64_t seed)
{
    CU_ASSERT_EQUAL_FATAL(dp_trace_init(t, (size_t)n), 0);
    rng = seed;
    double px = 0.0, py = 0.0, sx = 0.0, sy = 0.0, gx = 0.0, gy = 0.0;
    long move_left = 0, move_len = 25, out_count = 0, in_count = 0;
    double us_level = 0.0;
    dp_mode_t mode = DP_MODE_EXPLORE;
    for (long k = 0; k < n; ++k) {
        int shape = switch_at >= 0 && k >= switch_at;
        const dp_shape_def_t *sh = &s->shapes[shape];
        if (move_left > 0) {
            double tau = 1.0 - (double)move_left / (double)move_len;
            double m = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
            px = sx + (gx - sx) * m;
            py = sy + (gy - sy) * m;
            --move_left;
        }
        int inside;
        double d = boundary_distance(sh, px, py, &inside);
        if (us_level == 0.0) {
            out_count = inside ? 0 : out_count + 1;
            if (out_count >= 15)
                us_level = 0.85 + 0.1 * uniform();
        } else {
            in_count = inside ? in_count + 1 : 0;
            if (in_count >= 10) {
                us_level = 0.0;
                in_count = 0;
                out_count = 0;
            }
        }
        uint8_t cs = 0;
        for (int i = 0; i < 5; ++i)
            if (d < 0.005 * (i + 1))
                cs = (uint8_t)(cs | (1u << i));
        double lvl = 0.0;
        for (int i = 0; i < 5; ++i)
            lvl += (cs >> i) & 1;
        double cr = adaptive ? clampd((double)k / 1200.0, 0.0, 1.0) * lvl * lvl / 25.0 : 0.0;
        double h = clampd(us_level + cr, 0.0, 1.0);
        int homing = move_left > 0 && mode != DP_MODE_EXPLORE;
        if (h > 0.1 && !homing) {
            mode = us_level > 0.0 ? DP_MODE_HOME_GRASP : DP_MODE_HOME_ANTICIP;
            sx = px;
            sy = py;
            gx = px + h * (s->home[shape][0] - px);
            gy = py + h * (s->home[shape][1] - py);
            move_left = move_len;
        } else if (move_left == 0) {
            mode = DP_MODE_EXPLORE;
            double phi = 2.0 * PI * uniform(), r = 0.03 + 0.01 * (uniform() - 0.5);
            sx = px;
            sy = py;
            gx = clampd(px + r * cos(phi), -0.07, 0.07);
            gy = clampd(py + r * sin(phi), -0.145, 0.145);
            move_left = move_len;
        }
        dp_trace_row_t row;
        memset(&row, 0, sizeof row);
        row.k = k;
        row.x = px;
        row.y = py;
        row.d = d;
        row.inside = inside;
        row.cs = cs;
        row.us = us_level;
        row.cr = cr;
        row.h = h;
        row.mode = mode;
        row.tx = gx;
        row.ty = gy;
        inverse_kinematics(s, px, py, row.q);
        row.shape_index = shape;
        dp_trace_push(t, &row);
    }
}

/* ---- pixel helpers ---- */

static const uint8_t *pixel(const uint8_t *img, int w, int x, int y)
{
    return img + ((size_t)y * (size_t)w + (size_t)x) * 3;
}

static int is_rgb(const uint8_t *p, uint32_t rgb)
{
    return p[0] == (uint8_t)(rgb >> 16) && p[1] == (uint8_t)(rgb >> 8) && p[2] == (uint8_t)rgb;
}

static int near_rgb(const uint8_t *p, uint32_t rgb, int tol)
{
    return abs(p[0] - (int)(uint8_t)(rgb >> 16)) <= tol && abs(p[1] - (int)(uint8_t)(rgb >> 8)) <= tol &&
           abs(p[2] - (int)(uint8_t)rgb) <= tol;
}

static size_t count_near(const uint8_t *img, int w, int h, uint32_t rgb, int tol)
{
    size_t n = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            n += near_rgb(pixel(img, w, x, y), rgb, tol);
    return n;
}

static int darkness(const uint8_t *p)
{
    return 765 - (p[0] + p[1] + p[2]);
}

/* Reads a PNG back through libpng as 8-bit RGB; the caller frees. */
static uint8_t *read_png(const char *path, int *w, int *h, int *color_type)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    uint8_t *volatile img = NULL;
    png_bytep *volatile rows = NULL;
    if (setjmp(png_jmpbuf(png))) {
        free(img);
        img = NULL;
        goto done;
    }
    png_init_io(png, f);
    png_read_info(png, info);
    *w = (int)png_get_image_width(png, info);
    *h = (int)png_get_image_height(png, info);
    *color_type = png_get_color_type(png, info);
    if (png_get_bit_depth(png, info) != 8 || *color_type != PNG_COLOR_TYPE_RGB)
        goto done;
    img = malloc((size_t)*w * (size_t)*h * 3);
    rows = malloc((size_t)*h * sizeof *rows);
    for (int y = 0; y < *h; ++y)
        rows[y] = img + (size_t)y * (size_t)*w * 3;
    png_read_image(png, rows);
    png_read_end(png, NULL);
done:
    free(rows);
    png_destroy_read_struct(&png, &info, NULL);
    fclose(f);
    return img;
}

/* ---- tests ---- */

static void test_create_sizes(void)
{
    errno = 0;
    CU_ASSERT_PTR_NULL(dp_render_create(32, 600));
    CU_ASSERT_EQUAL(errno, EINVAL);
    CU_ASSERT_PTR_NULL(dp_render_create(1200, 9000));
    CU_ASSERT_EQUAL(dp_render_set_size(R, 10, 10), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(dp_render_error(R), "10 x 10"));
    int w, h;
    dp_render_size(R, &w, &h);
    CU_ASSERT_EQUAL(w, W);
    CU_ASSERT_EQUAL(h, H);
    /* a refused size leaves the renderer working */
    dp_render_scene_t s;
    default_scene(&s, DP_SHAPE_SQUARE);
    CU_ASSERT_EQUAL(dp_render_painting(R, &s, NULL, NULL), 0);
    CU_ASSERT_PTR_NOT_NULL(dp_render_frame(R));
}

/* A straight explore stroke across the area lands on the pixels the transform predicts. */
static void test_known_line(void)
{
    dp_render_scene_t s;
    default_scene(&s, DP_SHAPE_SQUARE);
    s.home[0][0] = -0.05;
    s.home[0][1] = 0.13;
    dp_trace_t t;
    CU_ASSERT_EQUAL_FATAL(dp_trace_init(&t, 241), 0);
    const double x_line = 0.025, y_from = 0.12, y_to = -0.12;
    for (long k = 0; k <= 240; ++k) {
        dp_trace_row_t row;
        memset(&row, 0, sizeof row);
        row.k = k;
        row.x = x_line;
        row.y = y_from + (y_to - y_from) * (double)k / 240.0;
        dp_trace_push(&t, &row);
    }
    dp_render_painting_opts_t o;
    dp_render_painting_opts_default(&o);
    o.show_arm = false;
    CU_ASSERT_EQUAL_FATAL(dp_render_painting_ex(R, &s, &t, &o, NULL), 0);
    const uint8_t *img = dp_render_frame(R);
    CU_ASSERT_PTR_NOT_NULL_FATAL(img);
    dp_render_xform_t xf;
    dp_render_painting_xform(&s, &o, W, H, &xf);
    CU_ASSERT(xf.scale > 2000.0);
    double half = s.stroke_width * 0.5 * xf.scale;
    double cx, cy;
    dp_render_xform_apply(&xf, x_line, 0.0, &cx, &cy);
    int row_c = (int)floor(cy);
    size_t on = 0, off_ok = 0, checked = 0;
    for (double y = 0.115; y >= -0.115; y -= 0.001) {
        if (fabs(fabs(y) - 0.05) < 0.004)
            continue; /* the square's outline is drawn over the stroke there */
        double px, py;
        dp_render_xform_apply(&xf, x_line, y, &px, &py);
        int col = (int)floor(px);
        ++checked;
        on += is_rgb(pixel(img, W, col, row_c), DP_RENDER_RGB_EXPLORE) &&
              is_rgb(pixel(img, W, col, (int)floor(cy - half + 1.5)), DP_RENDER_RGB_EXPLORE) &&
              is_rgb(pixel(img, W, col, (int)floor(cy + half - 1.5)), DP_RENDER_RGB_EXPLORE);
        /* beyond the stroke's edge by 1.5 px: table, never stroke */
        const uint8_t *above = pixel(img, W, col, (int)floor(cy - half - 1.5));
        const uint8_t *below = pixel(img, W, col, (int)floor(cy + half + 1.5));
        off_ok += !near_rgb(above, DP_RENDER_RGB_EXPLORE, 60) && !near_rgb(below, DP_RENDER_RGB_EXPLORE, 60) &&
                  above[0] > 200 && below[0] > 200;
    }
    CU_ASSERT(checked > 150);
    CU_ASSERT_EQUAL(on, checked);
    CU_ASSERT_EQUAL(off_ok, checked);
    /* the stroke ends with a round cap at its last row, not beyond */
    double ex, ey;
    dp_render_xform_apply(&xf, x_line, y_to, &ex, &ey);
    CU_ASSERT(is_rgb(pixel(img, W, (int)floor(ex + half - 1.5), row_c), DP_RENDER_RGB_EXPLORE));
    CU_ASSERT_FALSE(near_rgb(pixel(img, W, (int)floor(ex + half + 1.5), row_c), DP_RENDER_RGB_EXPLORE, 60));
    dp_trace_free(&t);
}

/* The darkest pixel across the outline lies within 1 px of the true boundary, all the way round. */
static void check_outline(const dp_render_scene_t *s, size_t samples)
{
    CU_ASSERT_EQUAL_FATAL(dp_render_painting(R, s, NULL, NULL), 0);
    const uint8_t *img = dp_render_frame(R);
    dp_render_xform_t xf;
    dp_render_painting_xform(s, NULL, W, H, &xf);
    const dp_shape_def_t *sh = &s->shapes[0];
    size_t good = 0, tested = 0;
    for (size_t i = 0; i < samples; ++i) {
        double bx, by, nx, ny; /* boundary point and outward normal, workspace */
        double f = (double)i / (double)samples;
        if (sh->type == DP_SHAPE_CIRCLE) {
            double a = 2.0 * PI * f, r = sh->size * 0.5;
            bx = sh->center[0] + r * cos(a);
            by = sh->center[1] + r * sin(a);
            nx = cos(a);
            ny = sin(a);
        } else {
            /* along the four sides, away from the corners */
            double h = sh->size * 0.5, u = -h + 0.1 * h + 1.8 * h * fmod(f * 4.0, 1.0);
            int side = (int)(f * 4.0);
            const double sx[4] = {h, -h, 0, 0}, sy[4] = {0, 0, h, -h};
            bx = sh->center[0] + (side < 2 ? sx[side] : u);
            by = sh->center[1] + (side < 2 ? u : sy[side]);
            nx = side == 0 ? 1.0 : side == 1 ? -1.0 : 0.0;
            ny = side == 2 ? 1.0 : side == 3 ? -1.0 : 0.0;
        }
        double px, py;
        dp_render_xform_apply(&xf, bx, by, &px, &py);
        double snx = -ny, sny = -nx; /* the normal on screen */
        int best = -1;
        double best_off = 0.0;
        for (double off = -4.0; off <= 4.0; off += 0.25) {
            int x = (int)floor(px + off * snx), y = (int)floor(py + off * sny);
            int dk = darkness(pixel(img, W, x, y));
            /* distance of that pixel's centre from the true boundary, along the normal */
            double cdist = (x + 0.5 - px) * snx + (y + 0.5 - py) * sny;
            if (dk > best) {
                best = dk;
                best_off = cdist;
            }
        }
        ++tested;
        good += best > 500 && fabs(best_off) <= 1.0;
    }
    CU_ASSERT_EQUAL(good, tested);
    if (good != tested)
        printf("\n  outline: %zu of %zu samples within 1 px\n", good, tested);
}

static void test_outline_square(void)
{
    dp_render_scene_t s;
    default_scene(&s, DP_SHAPE_SQUARE);
    s.shapes[0].center[0] = 0.01;
    s.shapes[0].center[1] = -0.03;
    check_outline(&s, 400);
}

static void test_outline_circle(void)
{
    dp_render_scene_t s;
    default_scene(&s, DP_SHAPE_CIRCLE);
    s.shapes[0].size = 0.12;
    s.shapes[0].center[1] = 0.05;
    check_outline(&s, 720);
}

/* No trace: the area, the shape and home only; none of the stroke or marker colours anywhere. */
static void test_empty_trace(void)
{
    dp_render_scene_t s;
    default_scene(&s, DP_SHAPE_SQUARE);
    dp_trace_t empty = {0};
    char a[512], b[512];
    out_path(a, sizeof a, "empty_null.png");
    out_path(b, sizeof b, "empty_trace.png");
    CU_ASSERT_EQUAL_FATAL(dp_render_painting(R, &s, NULL, a), 0);
    CU_ASSERT_EQUAL_FATAL(dp_render_painting(R, &s, &empty, b), 0);
    CU_ASSERT(dp_test_files_equal(a, b));
    const uint8_t *img = dp_render_frame(R);
    dp_render_xform_t xf;
    dp_render_painting_xform(&s, NULL, W, H, &xf);
    double px, py;
    dp_render_xform_apply(&xf, 0.02, 0.025, &px, &py);
    CU_ASSERT(is_rgb(pixel(img, W, (int)px + 3, (int)py + 3), DP_RENDER_RGB_AREA));
    /* the area's corner regions outside the shape: only table and grid */
    dp_render_xform_apply(&xf, 0.07, 0.14, &px, &py);
    CU_ASSERT(pixel(img, W, (int)px, (int)py)[0] > 0xD0);
    /* the legend shows the stroke colours: look only inside the area */
    dp_render_xform_apply(&xf, 0.075, 0.15, &px, &py);
    int x0 = (int)px, y0 = (int)py;
    dp_render_xform_apply(&xf, -0.075, -0.15, &px, &py);
    size_t coloured = 0;
    for (int y = y0; y < (int)py; ++y)
        for (int x = x0; x < (int)px; ++x) {
            const uint8_t *p = pixel(img, W, x, y);
            coloured += abs(p[0] - p[1]) > 24 || abs(p[1] - p[2]) > 24 || abs(p[0] - p[2]) > 24;
        }
    CU_ASSERT_EQUAL(coloured, 0);
}

static void test_png_round_trip(void)
{
    dp_render_scene_t s;
    default_scene(&s, DP_SHAPE_CIRCLE);
    dp_trace_t t;
    synth_trace(&t, &s, 800, 1, -1, 7);
    char path[512];
    out_path(path, sizeof path, "round_trip.png");
    CU_ASSERT_EQUAL_FATAL(dp_render_painting(R, &s, &t, path), 0);
    int w = 0, h = 0, ct = -1;
    uint8_t *back = read_png(path, &w, &h, &ct);
    CU_ASSERT_PTR_NOT_NULL_FATAL(back);
    CU_ASSERT_EQUAL(ct, PNG_COLOR_TYPE_RGB);
    CU_ASSERT_EQUAL(w, W);
    CU_ASSERT_EQUAL(h, H);
    CU_ASSERT_EQUAL(memcmp(back, dp_render_frame(R), (size_t)W * H * 3), 0);
    free(back);
    /* no temporary is left beside it */
    char tmp[600];
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    CU_ASSERT_NOT_EQUAL(access(tmp, F_OK), 0);
    dp_trace_free(&t);
}

static void test_identical_bytes(void)
{
    dp_render_scene_t s, other;
    default_scene(&s, DP_SHAPE_SQUARE);
    default_scene(&other, DP_SHAPE_CIRCLE);
    dp_trace_t t, u;
    synth_trace(&t, &s, 3000, 1, -1, 11);
    synth_trace(&u, &other, 500, 0, -1, 12);
    char a[512], b[512], c[512], d[512];
    out_path(a, sizeof a, "same_a.png");
    out_path(b, sizeof b, "same_b.png");
    out_path(c, sizeof c, "same_c.png");
    out_path(d, sizeof d, "other.png");
    CU_ASSERT_EQUAL(dp_render_painting(R, &s, &t, a), 0);
    CU_ASSERT_EQUAL(dp_render_painting(R, &other, &u, d), 0);
    CU_ASSERT_EQUAL(dp_render_painting(R, &s, &t, b), 0);
    dp_render_t *fresh = dp_render_create(W, H);
    CU_ASSERT_PTR_NOT_NULL_FATAL(fresh);
    CU_ASSERT_EQUAL(dp_render_painting(fresh, &s, &t, c), 0);
    dp_render_destroy(fresh);
    CU_ASSERT(dp_test_files_equal(a, b));
    CU_ASSERT(dp_test_files_equal(a, c));
    CU_ASSERT_FALSE(dp_test_files_equal(a, d));
    dp_trace_free(&t);
    dp_trace_free(&u);
}

/* Each mode's colour where the pen was in that mode; grasp rings where US rose; the pen dot at the last row. */
static void test_modes_marks_arm(void)
{
    dp_render_scene_t s;
    default_scene(&s, DP_SHAPE_SQUARE);
    dp_trace_t t;
    CU_ASSERT_EQUAL_FATAL(dp_trace_init(&t, 300), 0);
    /* three horizontal strokes, one per mode, a grasp beginning at the start of the second */
    const double xs[3] = {0.05, 0.0, -0.05}, ys[2] = {0.12, 0.06};
    for (long k = 0; k < 300; ++k) {
        int m = (int)(k / 100);
        dp_trace_row_t row;
        memset(&row, 0, sizeof row);
        row.k = k;
        row.x = xs[m];
        row.y = ys[0] + (ys[1] - ys[0]) * (double)(k % 100) / 99.0;
        row.mode = (dp_mode_t)m;
        row.us = m == 1 ? 0.9 : 0.0;
        inverse_kinematics(&s, row.x, row.y, row.q);
        dp_trace_push(&t, &row);
    }
    CU_ASSERT_EQUAL_FATAL(dp_render_painting(R, &s, &t, NULL), 0);
    const uint8_t *img = dp_render_frame(R);
    dp_render_xform_t xf;
    dp_render_painting_xform(&s, NULL, W, H, &xf);
    static const uint32_t colours[3] = {DP_RENDER_RGB_EXPLORE, DP_RENDER_RGB_HOME_GRASP, DP_RENDER_RGB_HOME_ANTICIP};
    double px, py;
    for (int m = 0; m < 3; ++m) {
        dp_render_xform_apply(&xf, xs[m], 0.09, &px, &py);
        CU_ASSERT(is_rgb(pixel(img, W, (int)px, (int)py), colours[m]));
    }
    /* the grasp ring: radius about half the stroke + 2 px, around the row where US rose */
    dp_render_xform_apply(&xf, xs[1], ys[0], &px, &py);
    double radius = s.stroke_width * 0.5 * xf.scale + 2.0;
    size_t ring = 0;
    for (int a = 0; a < 36; ++a) {
        int x = (int)floor(px + radius * cos(a * PI / 18.0)), y = (int)floor(py + radius * sin(a * PI / 18.0));
        ring += near_rgb(pixel(img, W, x, y), DP_RENDER_RGB_GRASP_MARK, 40);
    }
    CU_ASSERT(ring >= 30);
    /* exactly one grasp began: the ring colour appears around one place only */
    dp_render_xform_apply(&xf, xs[0], ys[0], &px, &py);
    CU_ASSERT_FALSE(near_rgb(pixel(img, W, (int)floor(px + radius), (int)floor(py)), DP_RENDER_RGB_GRASP_MARK, 40));
    /* the arm's pen dot (black) sits on the last row's pen position: the kinematics agree */
    dp_render_xform_apply(&xf, xs[2], ys[1], &px, &py);
    const uint8_t *pen = pixel(img, W, (int)floor(px), (int)floor(py));
    CU_ASSERT(pen[0] < 16 && pen[1] < 16 && pen[2] < 16);
    /* without the arm, the same place is stroke */
    dp_render_painting_opts_t o;
    dp_render_painting_opts_default(&o);
    o.show_arm = false;
    CU_ASSERT_EQUAL(dp_render_painting_ex(R, &s, &t, &o, NULL), 0);
    img = dp_render_frame(R);
    CU_ASSERT(is_rgb(pixel(img, W, (int)floor(px), (int)floor(py)), DP_RENDER_RGB_HOME_ANTICIP));
    dp_trace_free(&t);
}

static void test_feedback_stats(void)
{
    /* three runs of 250 rows, windows of 100: US > 0 on rows with (k % 10) < n_i */
    dp_trace_t runs[3];
    const int on[3] = {1, 2, 6};
    for (int i = 0; i < 3; ++i) {
        CU_ASSERT_EQUAL_FATAL(dp_trace_init(&runs[i], 250), 0);
        for (long k = 0; k < 250 - 10 * i; ++k) {
            dp_trace_row_t row;
            memset(&row, 0, sizeof row);
            row.k = k;
            row.us = (k % 10) < on[i] && k >= 100 * i ? 0.5 : 0.0;
            dp_trace_push(&runs[i], &row);
        }
    }
    double mean[8], se[8];
    size_t nw = dp_render_feedback_stats(runs, 3, 100, mean, se, 8);
    CU_ASSERT_EQUAL_FATAL(nw, 2); /* the shortest run has 230 rows */
    const double f[2][3] = {{0.1, 0.0, 0.0}, {0.1, 0.2, 0.0}};
    for (int w = 0; w < 2; ++w) {
        double m = (f[w][0] + f[w][1] + f[w][2]) / 3.0, v = 0.0;
        for (int i = 0; i < 3; ++i)
            v += (f[w][i] - m) * (f[w][i] - m);
        CU_ASSERT_DOUBLE_EQUAL(mean[w], m, 1e-12);
        CU_ASSERT_DOUBLE_EQUAL(se[w], sqrt(v / 2.0 / 3.0), 1e-12);
    }
    CU_ASSERT_EQUAL(dp_render_feedback_stats(runs, 1, 100, mean, se, 1), 1);
    CU_ASSERT_DOUBLE_EQUAL(se[0], 0.0, 0.0);
    CU_ASSERT_EQUAL(dp_render_feedback_stats(runs, 3, 0, mean, se, 8), 0);
    for (int i = 0; i < 3; ++i)
        dp_trace_free(&runs[i]);
}

/* A 3000-iteration run through the painting and every figure: PNGs of the right size and content. */
static void check_png(const char *path, int w, int h)
{
    int pw = 0, ph = 0, ct = -1;
    uint8_t *img = read_png(path, &pw, &ph, &ct);
    CU_ASSERT_PTR_NOT_NULL(img);
    CU_ASSERT_EQUAL(pw, w);
    CU_ASSERT_EQUAL(ph, h);
    free(img);
}

static void test_all_pictures(void)
{
    enum { RUNS = 4, N = 3000 };
    dp_render_scene_t s;
    default_scene(&s, DP_SHAPE_SQUARE);
    dp_trace_t reactive[RUNS], adaptive[RUNS];
    for (int i = 0; i < RUNS; ++i) {
        synth_trace(&reactive[i], &s, N, 0, -1, 100 + (uint64_t)i);
        synth_trace(&adaptive[i], &s, N, 1, -1, 100 + (uint64_t)i);
    }
    char path[512];
    const uint8_t *img;

    out_path(path, sizeof path, "paint_adaptive_0.png");
    dp_render_painting_opts_t o;
    dp_render_painting_opts_default(&o);
    o.title = "Painting: adaptive run 0 (synthetic trace)";
    CU_ASSERT_EQUAL(dp_render_painting_ex(R, &s, &adaptive[0], &o, path), 0);
    check_png(path, W, H);
    img = dp_render_frame(R);
    CU_ASSERT(count_near(img, W, H, DP_RENDER_RGB_EXPLORE, 0) > 20000);
    CU_ASSERT(count_near(img, W, H, DP_RENDER_RGB_HOME_GRASP, 0) > 1000);
    CU_ASSERT(count_near(img, W, H, DP_RENDER_RGB_HOME_ANTICIP, 0) > 1000);
    out_path(path, sizeof path, "paint_reactive_0.png");
    CU_ASSERT_EQUAL(dp_render_painting(R, &s, &reactive[0], path), 0);
    img = dp_render_frame(R);
    CU_ASSERT(count_near(img, W, H, DP_RENDER_RGB_HOME_ANTICIP, 0) < 400); /* the legend's key only */
    CU_ASSERT(count_near(img, W, H, DP_RENDER_RGB_GRASP_MARK, 20) > 400);

    CU_ASSERT_EQUAL_FATAL(dp_render_set_size(R, 1600, 1000), 0);
    out_path(path, sizeof path, "fig_trace.png");
    CU_ASSERT_EQUAL(dp_render_fig_trace(R, &s, &reactive[0], &adaptive[0], path), 0);
    check_png(path, 1600, 1000);
    img = dp_render_frame(R);
    CU_ASSERT(count_near(img, 1600, 1000, DP_RENDER_RGB_CR, 0) > 2000);
    CU_ASSERT(count_near(img, 1600, 1000, DP_RENDER_RGB_CS, 0) > 2000);
    CU_ASSERT(count_near(img, 1600, 1000, DP_RENDER_RGB_HOME_GRASP, 0) > 1000);
    CU_ASSERT_EQUAL(dp_render_fig_trace(R, &s, NULL, NULL, NULL), -1);
    /* one condition only: one row, no CR */
    out_path(path, sizeof path, "fig_trace_reactive.png");
    CU_ASSERT_EQUAL(dp_render_fig_trace(R, &s, &reactive[0], NULL, path), 0);
    CU_ASSERT(count_near(dp_render_frame(R), 1600, 1000, DP_RENDER_RGB_CR, 0) < 800); /* the two legend keys only */
    /* at the default size too */
    CU_ASSERT_EQUAL_FATAL(dp_render_set_size(R, W, H), 0);
    out_path(path, sizeof path, "fig_trace_small.png");
    CU_ASSERT_EQUAL(dp_render_fig_trace(R, &s, &reactive[0], &adaptive[0], path), 0);
    check_png(path, W, H);

    CU_ASSERT_EQUAL_FATAL(dp_render_set_size(R, W, H), 0);
    out_path(path, sizeof path, "fig_feedback.png");
    CU_ASSERT_EQUAL(dp_render_fig_feedback(R, reactive, RUNS, adaptive, RUNS, 100, path), 0);
    check_png(path, W, H);
    img = dp_render_frame(R);
    CU_ASSERT(count_near(img, W, H, DP_RENDER_RGB_REACTIVE, 0) > 1000);
    CU_ASSERT(count_near(img, W, H, DP_RENDER_RGB_ADAPTIVE, 0) > 1000);
    CU_ASSERT_EQUAL(dp_render_fig_feedback(R, reactive, RUNS, adaptive, RUNS, 0, NULL), -1);
    /* the runs' compact record (hits per window) draws the same picture as their traces */
    {
        uint8_t *want = malloc((size_t)W * H * 3);
        CU_ASSERT_PTR_NOT_NULL_FATAL(want);
        memcpy(want, img, (size_t)W * H * 3);
        static uint32_t hits[2 * RUNS][N / 100];
        dp_render_hits_t runs[2 * RUNS];
        for (int i = 0; i < 2 * RUNS; ++i) {
            const dp_trace_t *t = i < RUNS ? &reactive[i] : &adaptive[i - RUNS];
            runs[i].hits = hits[i];
            runs[i].n_windows = dp_render_feedback_hits(t, 100, hits[i], N / 100);
            CU_ASSERT_EQUAL(runs[i].n_windows, (size_t)N / 100);
            uint32_t direct = 0;
            for (size_t k = 100; k < 200; ++k)
                direct += t->rows[k].us > 0.0;
            CU_ASSERT_EQUAL(hits[i][1], direct);
        }
        CU_ASSERT_EQUAL(dp_render_fig_feedback_hits(R, runs, RUNS, runs + RUNS, RUNS, 100, NULL), 0);
        CU_ASSERT_EQUAL(memcmp(dp_render_frame(R), want, (size_t)W * H * 3), 0);
        hits[RUNS][5] += 7; /* one window of one adaptive run changed: the picture changes */
        CU_ASSERT_EQUAL(dp_render_fig_feedback_hits(R, runs, RUNS, runs + RUNS, RUNS, 100, NULL), 0);
        CU_ASSERT_NOT_EQUAL(memcmp(dp_render_frame(R), want, (size_t)W * H * 3), 0);
        free(want);
    }

    dp_render_scene_t sw = s;
    sw.n_shapes = 2;
    sw.shapes[0].type = DP_SHAPE_CIRCLE;
    sw.shapes[0].size = 0.09;
    sw.shapes[1].type = DP_SHAPE_SQUARE;
    sw.shapes[1].center[1] = 0.04;
    sw.shapes[1].size = 0.08;
    sw.home[1][1] = 0.04;
    dp_trace_t st;
    synth_trace(&st, &sw, N, 1, 325, 5);
    CU_ASSERT_EQUAL_FATAL(dp_render_set_size(R, 1600, 700), 0);
    out_path(path, sizeof path, "fig_switch.png");
    CU_ASSERT_EQUAL(dp_render_fig_switch(R, &sw, &st, path), 0);
    check_png(path, 1600, 700);
    CU_ASSERT_EQUAL(dp_render_fig_switch(R, &s, &st, NULL), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(dp_render_error(R), "not 2"));
    dp_trace_free(&st);

    CU_ASSERT_EQUAL_FATAL(dp_render_set_size(R, W, H), 0);
    double w[5 * 10], thr[5], tau[10];
    for (int i = 0; i < 5; ++i)
        thr[i] = 0.005 * (i + 1);
    for (int j = 0; j < 10; ++j)
        tau[j] = 0.05 * pow(20.0, j / 9.0);
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 10; ++j)
            w[i * 10 + j] = 0.8 * sin(0.7 * i + 0.5 * j) * (i < 3 ? 1.0 : -0.5);
    out_path(path, sizeof path, "fig_weights.png");
    CU_ASSERT_EQUAL(dp_render_fig_weights(R, w, thr, 5, tau, 10, 1.0, path), 0);
    check_png(path, W, H);
    w[3] = NAN;
    CU_ASSERT_EQUAL(dp_render_fig_weights(R, w, thr, 5, tau, 10, 1.0, NULL), -1);

    for (int i = 0; i < RUNS; ++i) {
        dp_trace_free(&reactive[i]);
        dp_trace_free(&adaptive[i]);
    }
}

/* Pixels of colour rgb (exact) within columns [x0, x1): their count and bounding box. */
typedef struct {
    long n;
    int x0, y0, x1, y1; /* inclusive */
} blob_t;
static blob_t find_colour(const uint8_t *img, int w, int h, uint32_t rgb, int x0, int x1)
{
    blob_t b = {0, w, h, -1, -1};
    for (int y = 0; y < h; ++y)
        for (int x = x0; x < x1; ++x)
            if (near_rgb(pixel(img, w, x, y), rgb, 0)) {
                ++b.n;
                b.x0 = x < b.x0 ? x : b.x0;
                b.y0 = y < b.y0 ? y : b.y0;
                b.x1 = x > b.x1 ? x : b.x1;
                b.y1 = y > b.y1 ? y : b.y1;
            }
    return b;
}

/* A trace row by hand: the pen at (x, y) in mode m, on shape si. */
static void hand_row(dp_trace_t *t, long k, double x, double y, dp_mode_t m, int si)
{
    dp_trace_row_t r;
    memset(&r, 0, sizeof r);
    r.k = k;
    r.x = x;
    r.y = y;
    r.d = 0.01;
    r.inside = 1;
    r.mode = m;
    r.us = m == DP_MODE_HOME_GRASP ? 0.9 : 0.0;
    r.shape_index = si;
    CU_ASSERT_FATAL(dp_trace_push(t, &r) == 0);
}

/*
 * fig_switch read back from its PNG: panel A (left) paints the rows of the first shape, panel B (right) those
 * after the switch. Before it the pen only explores, after it only goes home on grasps: below the legend, the
 * exploring colour is in A only, the grasp colour in B only, each as the circle the pen drew.
 */
static void test_fig_switch_content(void)
{
    dp_render_scene_t sw;
    default_scene(&sw, DP_SHAPE_SQUARE);
    sw.n_shapes = 2;
    sw.shapes[1].center[1] = 0.04;
    sw.shapes[1].size = 0.08;
    sw.home[1][1] = 0.04;
    dp_trace_t t;
    CU_ASSERT_FATAL(dp_trace_init(&t, 2000) == 0);
    for (long k = 0; k < 2000; ++k) {
        const int after = k >= 1000;
        const double a = 0.02 * (double)k, r = 0.025;
        hand_row(&t, k, r * cos(a), (after ? 0.04 : 0.0) + r * sin(a), after ? DP_MODE_HOME_GRASP : DP_MODE_EXPLORE,
                 after);
    }
    enum { FW = 1600, FH = 700 };
    CU_ASSERT_EQUAL_FATAL(dp_render_set_size(R, FW, FH), 0);
    char path[512];
    out_path(path, sizeof path, "fig_switch_content.png");
    CU_ASSERT_EQUAL_FATAL(dp_render_fig_switch(R, &sw, &t, path), 0);
    int w = 0, h = 0, ct = -1;
    uint8_t *img = read_png(path, &w, &h, &ct);
    CU_ASSERT_PTR_NOT_NULL_FATAL(img);
    CU_ASSERT_FATAL(w == FW && h == FH);
    /* Below the title and the legend (their keys hold both colours): the two panels. */
    const int top = h / 7, ph = h - top;
    const uint8_t *panels = img + (size_t)top * (size_t)w * 3u;
    const blob_t ea = find_colour(panels, w, ph, DP_RENDER_RGB_EXPLORE, 0, w / 2),
                 eb = find_colour(panels, w, ph, DP_RENDER_RGB_EXPLORE, w / 2, w),
                 ga = find_colour(panels, w, ph, DP_RENDER_RGB_HOME_GRASP, 0, w / 2),
                 gb = find_colour(panels, w, ph, DP_RENDER_RGB_HOME_GRASP, w / 2, w);
    printf("\n    exploring px: A %ld, B %ld; grasp px: A %ld, B %ld", ea.n, eb.n, ga.n, gb.n);
    CU_ASSERT(ea.n > 3000 && eb.n == 0);
    CU_ASSERT(gb.n > 3000 && ga.n == 0);
    /* The circle of the pen: as wide as high in each panel, and B's centred in B's half. */
    CU_ASSERT(abs((ea.x1 - ea.x0) - (ea.y1 - ea.y0)) < 8);
    CU_ASSERT(gb.x0 > w / 2 && (gb.x0 + gb.x1) / 2 > w / 2 + w / 8 && (gb.x0 + gb.x1) / 2 < w - w / 8);
    free(img);
    dp_trace_free(&t);
    CU_ASSERT_EQUAL(dp_render_set_size(R, W, H), 0);
}

/*
 * fig_weights read back from its PNG: all weights 0 but w(threshold 1, tau 2) = +1 and w(threshold 3, tau 8) = -1,
 * which are the palette's two ends (RdBu: +1 0xB2182B, -1 0x2166AC, written here). Each end's colour fills one
 * cell (the colour bar at the right also shows both: it is left out); rows are thresholds, columns time constants:
 * the -1 cell lies 6 cells right of and 2 cells below the +1 cell.
 */
static void test_fig_weights_content(void)
{
    double wv[5 * 10] = {0}, thr[5], tau[10];
    for (int i = 0; i < 5; ++i)
        thr[i] = 0.005 * (i + 1);
    for (int j = 0; j < 10; ++j)
        tau[j] = 0.05 * pow(20.0, j / 9.0);
    wv[1 * 10 + 2] = 1.0;
    wv[3 * 10 + 8] = -1.0;
    CU_ASSERT_EQUAL_FATAL(dp_render_set_size(R, W, H), 0);
    char path[512];
    out_path(path, sizeof path, "fig_weights_content.png");
    CU_ASSERT_EQUAL_FATAL(dp_render_fig_weights(R, wv, thr, 5, tau, 10, 1.0, path), 0);
    int w = 0, h = 0, ct = -1;
    uint8_t *img = read_png(path, &w, &h, &ct);
    CU_ASSERT_PTR_NOT_NULL_FATAL(img);
    CU_ASSERT_FATAL(w == W && h == H);
    /* The colour bar, right of the grid (in the last sixth of the width here), is left out. */
    const int grid_x1 = w * 85 / 100;
    const blob_t pos = find_colour(img, w, h, 0xB2182B, 0, grid_x1), neg = find_colour(img, w, h, 0x2166AC, 0, grid_x1);
    const int cw = pos.x1 - pos.x0 + 1, ch = pos.y1 - pos.y0 + 1;
    printf("\n    +1 cell %dx%d at (%d, %d), %ld px; -1 cell %dx%d at (%d, %d), %ld px", cw, ch, pos.x0, pos.y0, pos.n,
           neg.x1 - neg.x0 + 1, neg.y1 - neg.y0 + 1, neg.x0, neg.y0, neg.n);
    CU_ASSERT(cw > 10 && ch > 10);
    CU_ASSERT(pos.n >= (long)cw * ch * 3 / 4); /* a filled rectangle (with its value written on it) */
    CU_ASSERT(abs((neg.x1 - neg.x0 + 1) - cw) <= 2 && abs((neg.y1 - neg.y0 + 1) - ch) <= 2);
    const double dx = (double)(neg.x0 - pos.x0) / cw, dy = (double)(neg.y0 - pos.y0) / ch;
    CU_ASSERT(fabs(dx - 6.0) < 0.3 && fabs(dy - 2.0) < 0.3);
    /* The zero weights are the palette's middle, 0xF7F7F7: the corner of the cell left of the +1 one. */
    CU_ASSERT(near_rgb(pixel(img, w, pos.x0 - 5, pos.y0 + 5), 0xF7F7F7, 0));
    free(img);
}

/* Every picture at the smallest size and at odd shapes: drawn, no failure, frame of that size. */
static void test_odd_sizes(void)
{
    dp_render_scene_t s;
    default_scene(&s, DP_SHAPE_CIRCLE);
    s.n_shapes = 2;
    s.shapes[1] = s.shapes[0];
    dp_trace_t t;
    synth_trace(&t, &s, 600, 1, 300, 3);
    double w[10] = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7, -0.8, 0.9, -1.0}, thr[5] = {0.005, 0.01, 0.015, 0.02, 0.025},
           tau[2] = {0.05, 1.0};
    static const int sizes[][2] = {{64, 64}, {2000, 100}, {100, 1500}};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; ++i) {
        CU_ASSERT_EQUAL_FATAL(dp_render_set_size(R, sizes[i][0], sizes[i][1]), 0);
        CU_ASSERT_EQUAL(dp_render_painting(R, &s, &t, NULL), 0);
        CU_ASSERT_STRING_EQUAL(dp_render_error(R), "");
        CU_ASSERT_EQUAL(dp_render_fig_trace(R, &s, &t, &t, NULL), 0);
        CU_ASSERT_EQUAL(dp_render_fig_feedback(R, &t, 1, &t, 1, 100, NULL), 0);
        CU_ASSERT_EQUAL(dp_render_fig_switch(R, &s, &t, NULL), 0);
        CU_ASSERT_EQUAL(dp_render_fig_weights(R, w, thr, 5, tau, 2, 0.0, NULL), 0);
        int fw, fh;
        dp_render_size(R, &fw, &fh);
        CU_ASSERT(fw == sizes[i][0] && fh == sizes[i][1]);
    }
    CU_ASSERT_EQUAL(dp_render_set_size(R, W, H), 0);
    dp_trace_free(&t);
}

static void test_write_errors(void)
{
    dp_render_scene_t s;
    default_scene(&s, DP_SHAPE_SQUARE);
    CU_ASSERT_EQUAL(dp_render_painting(R, &s, NULL, "/nonexistent-dir/p.png"), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(dp_render_error(R), "/nonexistent-dir/p.png"));
    /* the frame was still drawn */
    CU_ASSERT_PTR_NOT_NULL(dp_render_frame(R));
    dp_render_painting_opts_t o;
    dp_render_painting_opts_default(&o);
    o.shape_index = 1;
    CU_ASSERT_EQUAL(dp_render_painting_ex(R, &s, NULL, &o, NULL), -1);
}

/* 1 when libOSMesa is mapped into this process (/proc/self/maps names every mapped file). */
static int osmesa_mapped(void)
{
    FILE *f = fopen("/proc/self/maps", "r");
    if (!f)
        return -1;
    char line[1024];
    int found = 0;
    while (!found && fgets(line, sizeof line, f))
        found = strstr(line, "libOSMesa") != NULL;
    fclose(f);
    return found;
}

static int mapped_before_create = -1, mapped_after_create = -1;

/* The library is opened by the first renderer, not by the program's start (gl_osmesa.c). */
static void test_lazy_library(void)
{
    printf("\n    libOSMesa mapped: %d before the first renderer, %d after", mapped_before_create, mapped_after_create);
    CU_ASSERT_EQUAL(mapped_before_create, 0);
    CU_ASSERT_EQUAL(mapped_after_create, 1);
}

/* Without a loadable libOSMesa, paint_sim says so in one line and writes no picture; --no-render still works. */
static void test_missing_library(void)
{
    char fake[256], out[256], cmd[1400], line[256] = "";
    dp_test_tmpsub(fake, sizeof fake, "fake_lib");
    dp_test_tmpsub(out, sizeof out, "no_lib_out");
    /* Empty files under those names come first in the search path: dlopen finds them and refuses them. */
    static const char *const names[] = {"libOSMesa.so.8", "libOSMesa.so.6"};
    for (size_t i = 0; i < 2; ++i) {
        char p[400];
        snprintf(p, sizeof p, "%s/%s", fake, names[i]);
        FILE *f = fopen(p, "w");
        CU_ASSERT_PTR_NOT_NULL_FATAL(f);
        fclose(f);
    }
    snprintf(cmd, sizeof cmd, "LD_LIBRARY_PATH=%s %s/paint_sim --quiet --runs 1 --iterations 20 --out %s", fake,
             dp_test_bin(), out);
    int n_lines = 0;
    CU_ASSERT_EQUAL(dp_test_sh(cmd, line, sizeof line, &n_lines), 1);
    CU_ASSERT_EQUAL(n_lines, 1);
    CU_ASSERT_STRING_EQUAL(line, "paint_sim: the off-screen renderer could not start (use --no-render)\n");
    char png[400];
    snprintf(png, sizeof png, "%s/paint_adaptive_0.png", out);
    CU_ASSERT_NOT_EQUAL(access(png, F_OK), 0);
    snprintf(cmd, sizeof cmd, "LD_LIBRARY_PATH=%s %s/paint_sim --quiet --no-render --runs 1 --iterations 20 --out %s",
             fake, dp_test_bin(), out);
    CU_ASSERT_EQUAL(dp_test_sh(cmd, line, sizeof line, NULL), 0);
}

static void remove_outputs(void)
{
    static const char *const names[] = {"empty_null.png",
                                        "empty_trace.png",
                                        "round_trip.png",
                                        "same_a.png",
                                        "same_b.png",
                                        "same_c.png",
                                        "other.png",
                                        "paint_adaptive_0.png",
                                        "paint_reactive_0.png",
                                        "fig_trace.png",
                                        "fig_trace_reactive.png",
                                        "fig_trace_small.png",
                                        "fig_feedback.png",
                                        "fig_switch.png",
                                        "fig_weights.png"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        char p[512];
        out_path(p, sizeof p, names[i]);
        remove(p);
    }
    rmdir(outdir);
}

int main(void)
{
    const char *keep = getenv("DP_TEST_RENDER_OUT");
    if (keep && *keep) {
        snprintf(outdir, sizeof outdir, "%s", keep);
        mkdir(outdir, 0777);
        keep_pictures = 1;
    } else {
        dp_test_tmpsub(outdir, sizeof outdir, "render");
    }
    mapped_before_create = osmesa_mapped();
    R = dp_render_create(W, H);
    mapped_after_create = osmesa_mapped();
    if (!R) {
        fprintf(stderr, "test_render: no renderer: %s\n", strerror(errno));
        return 1;
    }
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("render", NULL, NULL);
    CU_add_test(s, "sizes: refused ones leave the renderer working", test_create_sizes);
    CU_add_test(s, "a known line lands on the expected pixels", test_known_line);
    CU_add_test(s, "square outline within 1 px of the boundary", test_outline_square);
    CU_add_test(s, "circle outline within 1 px of the boundary", test_outline_circle);
    CU_add_test(s, "empty trace: area and shape only", test_empty_trace);
    CU_add_test(s, "PNG round trip through libpng", test_png_round_trip);
    CU_add_test(s, "same trace, same bytes (also after other pictures, new renderer)", test_identical_bytes);
    CU_add_test(s, "mode colours, grasp rings, the arm's pen on the last row", test_modes_marks_arm);
    CU_add_test(s, "feedback stats: mean and standard error", test_feedback_stats);
    CU_add_test(s, "3000 iterations: painting and every figure", test_all_pictures);
    CU_add_test(s, "fig_switch: each panel paints its own shape's rows, in their mode's colour (PNG read back)",
                test_fig_switch_content);
    CU_add_test(s, "fig_weights: each weight's colour in its own cell (PNG read back)", test_fig_weights_content);
    CU_add_test(s, "tiny and odd picture sizes", test_odd_sizes);
    CU_add_test(s, "write errors and bad options", test_write_errors);
    CU_add_test(s, "libOSMesa is opened by the first renderer, not at start", test_lazy_library);
    CU_add_test(s, "no loadable libOSMesa: paint_sim's one-line error, --no-render works", test_missing_library);
    int rc = dp_cu_run();
    dp_render_destroy(R);
    if (!keep_pictures)
        remove_outputs();
    return rc;
}
