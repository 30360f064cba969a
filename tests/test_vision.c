/* CUnit suite of the perception: distance transform, homographies, segmentation, and CS on rendered frames. */
#include <CUnit/CUnit.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/camera.h"
#include "dacpaint/rng.h"
#include "dacpaint/vision.h"
#include "support/cu_run.h"
#include "support/golden_vision.h"

static uint16_t grid[DP_VISION_MAX_W * DP_VISION_MAX_H], ref[DP_VISION_MAX_W * DP_VISION_MAX_H];
static dp_vision_line_t line;

/* Brute force: every cell against every feature. */
static void edt_brute(const uint16_t *in, int w, int h, uint16_t *out)
{
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
            long best = 65535;
            for (int rr = 0; rr < h; ++rr)
                for (int cc = 0; cc < w; ++cc)
                    if (in[rr * w + cc] == 0) {
                        const long d = (long)(rr - r) * (rr - r) + (long)(cc - c) * (cc - c);
                        if (d < best)
                            best = d;
                    }
            out[r * w + c] = (uint16_t)best;
        }
}

static void test_edt_exact(void)
{
    dp_rng_t rng;
    dp_rng_seed(&rng, 7, 99);
    const int sizes[][2] = {{1, 1}, {1, 9}, {9, 1}, {7, 5}, {65, 65}, {40, 23}, {160, 120}};
    const double dens[] = {0.0005, 0.01, 0.2, 0.7};
    int cases = 0, wrong = 0;
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; ++s)
        for (size_t k = 0; k < sizeof dens / sizeof dens[0]; ++k) {
            const int w = sizes[s][0], h = sizes[s][1];
            if (w * h > 5000 && k > 1)
                continue; /* the brute force is quadratic */
            int features = 0;
            for (int i = 0; i < w * h; ++i) {
                grid[i] = dp_rng_uniform(&rng) < dens[k] ? 0 : (uint16_t)DP_VISION_EDT_FAR;
                features += grid[i] == 0;
            }
            if (!features)
                grid[(w * h) / 2] = 0;
            edt_brute(grid, w, h, ref);
            dp_vision_edt_u16(grid, w, h, &line);
            ++cases;
            for (int i = 0; i < w * h; ++i)
                wrong += grid[i] != ref[i];
        }
    CU_ASSERT_EQUAL(wrong, 0);
    CU_ASSERT(cases >= 20);
    /* No feature at all: every cell reads at least DP_VISION_EDT_FAR. */
    for (int i = 0; i < 30 * 20; ++i)
        grid[i] = 1;
    dp_vision_edt_u16(grid, 30, 20, &line);
    int low = 0;
    for (int i = 0; i < 30 * 20; ++i)
        low += grid[i] < DP_VISION_EDT_FAR;
    CU_ASSERT_EQUAL(low, 0);
}

static void test_isqrt(void)
{
    int bad = 0;
    for (uint32_t x = 0; x < 200000; ++x) {
        const uint32_t r = dp_vision_isqrt_u32(x);
        bad += !((uint64_t)r * r <= x && (uint64_t)(r + 1) * (r + 1) > x);
    }
    const uint32_t big[] = {0xffffffffu, 0xfffe0001u, 0xfffe0000u, 1u << 31};
    for (size_t i = 0; i < 4; ++i) {
        const uint64_t r = dp_vision_isqrt_u32(big[i]);
        bad += !(r * r <= big[i] && (r + 1) * (r + 1) > big[i]);
    }
    CU_ASSERT_EQUAL(bad, 0);
}

static const double ws_origin[2] = {0.235, 0.0};

static void default_config(dp_vision_config_t *c)
{
    dp_camera_def_t d;
    dp_camera_def_default(&d);
    double g[9];
    dp_camera_homography(&d, ws_origin, g);
    *c = dp_golden_vision_config;
    CU_ASSERT_FATAL(dp_camera_fill_homographies(g, c) == 0);
}

/* Table -> image -> table in the core's formats, and the image point against the camera's own projection. */
static void test_homography_round_trip(void)
{
    dp_vision_config_t c;
    default_config(&c);
    /* The golden stream's constants are the default camera's. */
    CU_ASSERT_EQUAL(memcmp(c.h_q30, dp_golden_vision_config.h_q30, sizeof c.h_q30), 0);
    CU_ASSERT_EQUAL(memcmp(c.g_num_q16, dp_golden_vision_config.g_num_q16, sizeof c.g_num_q16), 0);
    dp_camera_def_t d;
    dp_camera_def_default(&d);
    double worst_m = 0, worst_px = 0;
    for (double x = -0.075; x <= 0.0751; x += 0.015)
        for (double y = -0.15; y <= 0.1501; y += 0.025) {
            const int32_t p[2] = {(int32_t)lround(x * 16777216.0), (int32_t)lround(y * 16777216.0)};
            int32_t uv[2], back[2];
            CU_ASSERT_FATAL(dp_vision_table_to_image(&c, p, uv) == DP_OK);
            CU_ASSERT_FATAL(dp_vision_image_to_table(&c, uv, back) == DP_OK);
            worst_m = fmax(worst_m, hypot(back[0] - p[0], back[1] - p[1]) / 16777216.0);
            double uvd[2];
            const double p3[3] = {x + ws_origin[0], y + ws_origin[1], 0.0};
            CU_ASSERT_FATAL(dp_camera_project(&d, p3, uvd) == 0);
            worst_px = fmax(worst_px, hypot(uv[0] / 256.0 - uvd[0], uv[1] / 256.0 - uvd[1]));
        }
    printf("\n    round trip %.3g mm, image point %.3g px", 1e3 * worst_m, worst_px);
    CU_ASSERT(worst_m < 5e-5); /* the Q8 image point: 1/256 px, about 15 um on the table */
    CU_ASSERT(worst_px < 0.01);
    const int32_t behind[2] = {-(int32_t)(2.0 * 16777216.0), 0};
    int32_t uv[2];
    CU_ASSERT_EQUAL(dp_vision_table_to_image(&c, behind, uv), DP_E_RANGE);
}

/*
 * A frame drawn in software through the true homography: table 178, a straight ink band (X = x_line, 3 mm wide)
 * and the marker (an LED of 3 mm radius) at the pen, each pixel the mean of 4 x 4 subsamples; no noise.
 */
static void synth_frame(const dp_vision_config_t *c, double x_line, const double pen[2], uint8_t *img)
{
    double h[9];
    dp_camera_config_h(c, h);
    for (int r = 0; r < c->height; ++r)
        for (int col = 0; col < c->width; ++col) {
            double acc = 0;
            for (int s = 0; s < 16; ++s) {
                const double u = col - 0.375 + 0.25 * (s % 4), v = r - 0.375 + 0.25 * (s / 4);
                const double w = h[6] * u + h[7] * v + 1;
                const double X = (h[0] * u + h[1] * v + h[2]) / w, Y = (h[3] * u + h[4] * v + h[5]) / w;
                double g = 178;
                if (fabs(X - x_line) <= 0.0015)
                    g = 20;
                if (hypot(X - pen[0], Y - pen[1]) <= 0.003)
                    g = 3 * 255; /* the LED: three times a white surface */
                acc += g;
            }
            img[r * c->width + col] = (uint8_t)lround(fmin(255.0, acc / 16));
        }
}

static void test_segmentation_synthetic(void)
{
    dp_vision_config_t c;
    default_config(&c);
    static uint8_t img[DP_VISION_MAX_W * DP_VISION_MAX_H];
    static dp_vision_work_t work;
    dp_vision_t v;
    CU_ASSERT_FATAL(dp_vision_init(&v, &c) == DP_OK);
    double worst_pen = 0, worst_d = 0, worst_near = 0;
    int n = 0;
    for (double off = -0.028; off <= 0.0281; off += 0.004) {
        const double pen[2] = {0.01 + off, 0.03};
        synth_frame(&c, 0.01, pen, img);
        dp_vision_out_t o;
        dp_vision_step(&v, img, &work, &o);
        CU_ASSERT_FATAL(o.seen == 1);
        worst_pen = fmax(worst_pen, hypot(o.pen_q24[0] / 16777216.0 - pen[0], o.pen_q24[1] / 16777216.0 - pen[1]));
        /* Beyond what the LED hides (6.5 mm + a cell + the half width): the ink's own distance; nearer, the band's
         * middle. */
        const double e = fabs(o.d_q24 / 16777216.0 - fabs(off));
        if (fabs(off) >= 0.0095)
            worst_d = fmax(worst_d, e);
        else
            worst_near = fmax(worst_near, e);
        ++n;
    }
    printf("\n    %d frames: pen within %.2f mm, distance within %.2f mm (%.2f mm where the LED hides the ink)", n,
           1e3 * worst_pen, 1e3 * worst_d, 1e3 * worst_near);
    CU_ASSERT(worst_pen < 0.0016);  /* the marker covers 2 to 5 pixels of 3.5 mm: a third of a pixel */
    CU_ASSERT(worst_d < 0.0025);    /* measured 2.0 mm: the ink's edge within a pixel (3.5 mm) */
    CU_ASSERT(worst_near < 0.0045); /* at most half the hidden band (6.5 + 1.5 mm), and a pixel's share */
    /* Nothing bright: the pen is not seen, the last answer is held. */
    memset(img, 178, sizeof img);
    dp_vision_out_t held;
    dp_vision_step(&v, img, &work, &held);
    CU_ASSERT_EQUAL(held.seen, 0);
    CU_ASSERT_EQUAL(held.d_q24, v.last.d_q24);
    CU_ASSERT_EQUAL(v.unseen, 1u);
}

/* The default camera on the square: calibration from its pattern, then CS from frames against the geometry. */
static void test_rendered_frames(void)
{
    dp_error_t err;
    dp_camera_def_t d;
    dp_camera_def_default(&d);
    dp_camera_t *cam = dp_camera_create(&d, &err);
    CU_ASSERT_FATAL(cam != NULL);
    static uint8_t img[DP_VISION_MAX_W * DP_VISION_MAX_H];
    const double lo[2] = {-0.075, -0.15}, hi[2] = {0.075, 0.15};
    CU_ASSERT_FATAL(dp_camera_render_calibration(cam, ws_origin, lo, hi, img) == 0);
    dp_vision_config_t c;
    double rms = -1;
    const int32_t thr[5] = {83886, 167772, 251658, 335544, 419430};
    const int rc = dp_camera_calibrate(&d, ws_origin, img, lo, hi, thr, &c, &rms, &err);
    if (rc != 0)
        printf("\n    %s", err.message);
    CU_ASSERT_FATAL(rc == 0);
    printf("\n    calibration residual %.3f px, ink below %d, marker from %d", rms, c.ink_max, c.marker_min);
    CU_ASSERT(rms < 0.3);
    dp_vision_t v;
    CU_ASSERT_FATAL(dp_vision_init(&v, &c) == DP_OK);
    static dp_vision_work_t work;
    /* The square of the default config, side 0.1 m, and pens along a line across its right edge. */
    const double sq[4][2] = {{-0.05, -0.05}, {0.05, -0.05}, {0.05, 0.05}, {-0.05, 0.05}};
    dp_camera_scene_t s;
    memset(&s, 0, sizeof s);
    s.ws_origin[0] = ws_origin[0];
    s.border = sq;
    s.n_border = 4;
    int agree = 0, n = 0;
    double errs[64];
    for (int i = 0; i < 30; ++i) {
        const double y = -0.05 + 0.03 * (i - 15) / 15.0 + 0.0003 * i;
        s.pen[0] = 0.01 - 0.001 * i;
        s.pen[1] = y;
        CU_ASSERT_FATAL(dp_camera_render(cam, &s, img) == 0);
        dp_vision_out_t o;
        dp_vision_step(&v, img, &work, &o);
        CU_ASSERT(o.seen == 1);
        const double dtrue = fabs(y + 0.05);
        uint8_t cs = 0;
        for (int k = 0; k < 5; ++k)
            cs = (uint8_t)(cs | ((dtrue < thr[k] / 16777216.0) << k));
        agree += cs == o.cs;
        errs[n++] = fabs(o.d_q24 / 16777216.0 - dtrue);
    }
    double med = 0;
    for (int i = 0; i < n; ++i) {
        int below = 0;
        for (int j = 0; j < n; ++j)
            below += errs[j] < errs[i];
        if (below == n / 2)
            med = errs[i];
    }
    printf("\n    %d frames: CS agree on %d, median error %.2f mm", n, agree, 1e3 * med);
    /* Pens 2.3 mm apart across every threshold: a mm of error flips the bit next to one (measured 24 of 30). */
    CU_ASSERT(agree >= (3 * n) / 4);
    CU_ASSERT(med < 0.0015);
    dp_camera_destroy(cam);
}

static void test_golden(void)
{
    static uint8_t img[DP_VISION_MAX_W * DP_VISION_MAX_H];
    static dp_vision_work_t work;
    const uint32_t h = dp_golden_vision_hash(img, &work);
    printf("\n    golden stream 0x%08x", (unsigned)h);
    CU_ASSERT_EQUAL(h, DP_GOLDEN_VISION_HASH);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("vision", NULL, NULL);
    CU_add_test(s, "distance transform equals the brute force on random grids", test_edt_exact);
    CU_add_test(s, "integer square root is exact", test_isqrt);
    CU_add_test(s, "homographies: table -> image -> table, against the camera's projection",
                test_homography_round_trip);
    CU_add_test(s, "segmentation and distance on a synthetic frame; unseen pen holds", test_segmentation_synthetic);
    CU_add_test(s, "calibration and CS agreement on OSMesa frames of the square", test_rendered_frames);
    CU_add_test(s, "golden stream hash (the firmware's)", test_golden);
    return dp_cu_run();
}
