/* CUnit suite of the reactive layer, its fixed-point maths and generator, and the controller that joins it. */
#include <CUnit/CUnit.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/ctrl.h"
#include "dacpaint/dirzones.h"
#include "dacpaint/reactive.h"
#include "support/cu_run.h"
#include "support/golden.h"

static const double TWO_PI = 6.283185307179586;

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Kolmogorov-Smirnov statistic of sorted samples against a CDF. */
static double ks_stat(double *v, size_t n, double (*cdf)(double))
{
    qsort(v, n, sizeof *v, cmp_double);
    double d = 0;
    for (size_t i = 0; i < n; ++i) {
        double f = cdf(v[i]);
        double lo = f - (double)i / (double)n, hi = (double)(i + 1) / (double)n - f;
        d = fmax(d, fmax(lo, hi));
    }
    return d;
}

static double normal_cdf(double x)
{
    return 0.5 * erfc(-x / sqrt(2.0));
}

static double uniform_angle_cdf(double a)
{
    return (a + 0.5 * TWO_PI) / TWO_PI;
}

static void test_sin_cos(void)
{
    double max_err = 0;
    for (uint64_t a = 0; a < (1ull << 32); a += 65537ull * 3ull) {
        double t = (double)a / 4294967296.0 * TWO_PI;
        max_err = fmax(max_err, fabs(dp_q30_to_double(dp_sin_q30((uint32_t)a)) - sin(t)));
        max_err = fmax(max_err, fabs(dp_q30_to_double(dp_cos_q30((uint32_t)a)) - cos(t)));
    }
    printf("\n    max |sin/cos error| %.3g", max_err);
    CU_ASSERT(max_err <= 2e-8); /* the polynomial and its evaluation: 8.9e-9 measured */
    CU_ASSERT_EQUAL(dp_sin_q30(0), 0);
    CU_ASSERT_EQUAL(dp_sin_q30(0x40000000u), DP_Q30_ONE);
    CU_ASSERT_EQUAL(dp_sin_q30(0x80000000u), 0);
    CU_ASSERT_EQUAL(dp_sin_q30(0xC0000000u), -DP_Q30_ONE);
    CU_ASSERT_EQUAL(dp_cos_q30(0), DP_Q30_ONE);
}

static void test_isqrt(void)
{
    const uint64_t edges[] = {0,
                              1,
                              2,
                              3,
                              4,
                              15,
                              16,
                              17,
                              (1ull << 32) - 1,
                              1ull << 32,
                              UINT64_MAX,
                              (1ull << 62),
                              0xFFFFFFFE00000001ull /* (2^32 - 1)^2 */};
    for (unsigned i = 0; i < sizeof edges / sizeof edges[0]; ++i) {
        uint64_t x = edges[i], r = dp_isqrt_u64(x);
        CU_ASSERT(r * r <= x);
        CU_ASSERT(r == 0xFFFFFFFFull || (r + 1) * (r + 1) > x);
    }
    uint64_t s = 88172645463325252ull;
    for (int n = 0; n < 100000; ++n) {
        s ^= s << 13, s ^= s >> 7, s ^= s << 17;
        uint64_t x = s >> (s & 31), r = dp_isqrt_u64(x);
        CU_ASSERT_FATAL(r * r <= x && (r == 0xFFFFFFFFull || (r + 1) * (r + 1) > x));
    }
}

static void test_generator(void)
{
    dp_crng_t a, b, c;
    dp_crng_seed(&a, 42);
    dp_crng_seed(&b, 42);
    dp_crng_seed(&c, 43);
    int same = 0, diff = 0;
    double mean = 0;
    const int n = 1000000;
    for (int i = 0; i < n; ++i) {
        uint32_t x = dp_crng_next(&a);
        same += x == dp_crng_next(&b);
        diff += x != dp_crng_next(&c);
        mean += x / 4294967296.0;
    }
    CU_ASSERT_EQUAL(same, n);
    CU_ASSERT(diff > n - 10);
    CU_ASSERT(fabs(mean / n - 0.5) < 0.002);
    dp_crng_seed(&a, 0); /* a zero seed still gives a working generator */
    CU_ASSERT(dp_crng_next(&a) != 0 || dp_crng_next(&a) != 0);
}

static void test_normal(void)
{
    const size_t n = 1000000;
    double *v = malloc(n * sizeof *v);
    CU_ASSERT_FATAL(v != NULL);
    dp_crng_t r;
    dp_crng_seed(&r, 2024);
    double m = 0, m2 = 0;
    size_t beyond3 = 0, beyond4 = 0;
    for (size_t i = 0; i < n; ++i) {
        v[i] = dp_q24_to_double(dp_normal_q24(&r));
        m += v[i];
        m2 += v[i] * v[i];
        beyond3 += fabs(v[i]) > 3.0;
        beyond4 += fabs(v[i]) > 4.0;
    }
    m /= n;
    double sd = sqrt(m2 / n - m * m);
    double d = ks_stat(v, n, normal_cdf);
    /* P(|z| > 3) = 0.0026998, P(|z| > 4) = 6.334e-5 */
    printf("\n    N(0,1): mean %.5f sd %.5f KS D %.5f (1%% critical %.5f); |z|>3 %zu (exp 2700), |z|>4 %zu (exp 63)", m,
           sd, d, 1.628 / sqrt((double)n), beyond3, beyond4);
    CU_ASSERT(fabs(m) < 0.005);
    CU_ASSERT(fabs(sd - 1.0) < 0.005);
    CU_ASSERT(d < 1.628 / sqrt((double)n));
    CU_ASSERT(fabs(beyond3 / 2699.8 - 1.0) < 0.1);
    CU_ASSERT(beyond4 >= 35 && beyond4 <= 95);
    free(v);
}

/* The reactive config of the default experiment, through the host boundary, with a given area and seed. */
static dp_reactive_config_t rx_config(double half_x, double half_y, uint32_t seed)
{
    dp_reactive_config_t c;
    memset(&c, 0, sizeof c);
    c.epsilon_q30 = dp_q30_from_double_sat(0.1);
    c.rehome_q30 = dp_q30_from_double_sat(0.1);
    c.area_min_q24[0] = dp_q24_from_double_sat(-half_x);
    c.area_min_q24[1] = dp_q24_from_double_sat(-half_y);
    c.area_max_q24[0] = dp_q24_from_double_sat(half_x);
    c.area_max_q24[1] = dp_q24_from_double_sat(half_y);
    c.explore_mean_q24 = dp_q24_from_double_sat(0.3 * 0.1);
    c.explore_std_q24 = dp_q24_from_double_sat(0.1 * 0.1);
    c.move_iterations = 25;
    c.seed = seed;
    return c;
}

/* 10^6 explorations from the centre of a large area: direction uniform, distance N(0.3, 0.1) x 0.1 m. */
static void test_exploration_statistics(void)
{
    dp_reactive_config_t cfg = rx_config(0.9, 0.9, 5);
    dp_reactive_t r;
    CU_ASSERT_FATAL(dp_reactive_init(&r, &cfg) == DP_OK);
    const size_t n = 1000000;
    double *ang = malloc(n * sizeof *ang);
    CU_ASSERT_FATAL(ang != NULL);
    const int32_t x[2] = {0, 0};
    double m = 0, m2 = 0;
    size_t k = 0;
    while (k < n) {
        dp_reactive_out_t out;
        dp_reactive_step(&r, x, 0, 0, &out);
        if (!out.new_target)
            continue;
        double dx = dp_q24_to_double(out.target_q24[0]), dy = dp_q24_to_double(out.target_q24[1]);
        double len = hypot(dx, dy);
        ang[k++] = atan2(dy, dx);
        m += len;
        m2 += len * len;
    }
    m /= n;
    double sd = sqrt(m2 / n - m * m);
    double d = ks_stat(ang, n, uniform_angle_cdf);
    printf("\n    exploration: distance mean %.6f m (0.03) sd %.6f m (0.01); angle KS D %.5f", m, sd, d);
    CU_ASSERT(fabs(m / 0.03 - 1.0) < 0.01);
    CU_ASSERT(fabs(sd / 0.01 - 1.0) < 0.01);
    CU_ASSERT(d < 1.628 / sqrt((double)n));
    CU_ASSERT_EQUAL(r.stats.explore_clipped, 0u);
    free(ang);
}

/* Exploration targets never leave the working area; a clip is counted per clipped axis. */
static void test_exploration_clipped(void)
{
    dp_reactive_config_t cfg = rx_config(0.075, 0.15, 9);
    dp_reactive_t r;
    CU_ASSERT_FATAL(dp_reactive_init(&r, &cfg) == DP_OK);
    int32_t x[2] = {cfg.area_max_q24[0], cfg.area_min_q24[1]}; /* a corner */
    int outside = 0;
    for (int k = 0; k < 100000; ++k) {
        dp_reactive_out_t out;
        dp_reactive_step(&r, x, 0, 0, &out);
        for (int a = 0; a < 2; ++a)
            outside += out.target_q24[a] < cfg.area_min_q24[a] || out.target_q24[a] > cfg.area_max_q24[a];
    }
    CU_ASSERT_EQUAL(outside, 0);
    CU_ASSERT(r.stats.explore_clipped > 0);
}

/* go_home: h = 1 sends the pen home, h = 0.5 halfway; home anywhere in the area. */
static void test_go_home_geometry(void)
{
    dp_reactive_config_t cfg = rx_config(0.075, 0.15, 1);
    cfg.home_q24[0] = dp_q24_from_double_sat(0.02);
    cfg.home_q24[1] = dp_q24_from_double_sat(-0.03);
    const double hx = 0.02, hy = -0.03, px = -0.05, py = 0.1;
    const int32_t x[2] = {dp_q24_from_double_sat(px), dp_q24_from_double_sat(py)};
    const double hs[] = {1.0, 0.5, 0.25};
    for (unsigned i = 0; i < 3; ++i) {
        dp_reactive_t r;
        CU_ASSERT_FATAL(dp_reactive_init(&r, &cfg) == DP_OK);
        dp_reactive_out_t out;
        dp_reactive_step(&r, x, dp_q30_from_double_sat(hs[i]), 0, &out);
        CU_ASSERT(out.new_target && out.mode == DP_RX_HOME && out.cause == DP_RX_CAUSE_GRASP);
        CU_ASSERT_DOUBLE_EQUAL(dp_q24_to_double(out.target_q24[0]), px + hs[i] * (hx - px), 1e-7);
        CU_ASSERT_DOUBLE_EQUAL(dp_q24_to_double(out.target_q24[1]), py + hs[i] * (hy - py), 1e-7);
    }
}

/* Timing rules: a movement lasts move_iterations; go_home interrupts exploration; re-issue on a rise > 0.1. */
static void test_go_home_rules(void)
{
    dp_reactive_config_t cfg = rx_config(0.075, 0.15, 3);
    dp_reactive_t r;
    CU_ASSERT_FATAL(dp_reactive_init(&r, &cfg) == DP_OK);
    const int32_t x[2] = {dp_q24_from_double_sat(0.03), 0};
    dp_reactive_out_t out;
    int issued = 0;
    dp_reactive_step(&r, x, 0, 0, &out); /* k = 0: an exploration starts */
    CU_ASSERT(out.new_target && out.mode == DP_RX_EXPLORE);
    for (int k = 1; k < 25; ++k) {
        dp_reactive_step(&r, x, 0, 0, &out);
        issued += out.new_target;
    }
    CU_ASSERT_EQUAL(issued, 0);
    dp_reactive_step(&r, x, 0, 0, &out); /* k = 25: the next exploration */
    CU_ASSERT(out.new_target && out.mode == DP_RX_EXPLORE);

    /* h <= ε does nothing; h > ε from the CR alone interrupts: an anticipation. */
    dp_reactive_step(&r, x, 0, dp_q30_from_double_sat(0.1), &out);
    CU_ASSERT(!out.new_target);
    dp_reactive_step(&r, x, 0, dp_q30_from_double_sat(0.3), &out);
    CU_ASSERT(out.new_target == 1 && out.mode == DP_RX_HOME && out.cause == DP_RX_CAUSE_ANTICIP);
    CU_ASSERT_EQUAL(r.stats.anticipations, 1u);
    /* A rise of 0.1 or less is not re-issued; of more, it is (and a US makes it a grasp). */
    dp_reactive_step(&r, x, 0, dp_q30_from_double_sat(0.39), &out);
    CU_ASSERT(!out.new_target);
    dp_reactive_step(&r, x, dp_q30_from_double_sat(0.5), 0, &out);
    CU_ASSERT(out.new_target == 2 && out.cause == DP_RX_CAUSE_GRASP);
    CU_ASSERT_EQUAL(r.stats.go_home, 2u);
    /* Exploration waits while the go_home runs, even with h back to 0. */
    issued = 0;
    for (int k = 0; k < 24; ++k) {
        dp_reactive_step(&r, x, 0, 0, &out);
        issued += out.new_target;
        CU_ASSERT_EQUAL(out.mode, DP_RX_HOME);
    }
    CU_ASSERT_EQUAL(issued, 0);
    dp_reactive_step(&r, x, 0, 0, &out);
    CU_ASSERT(out.new_target && out.mode == DP_RX_EXPLORE);
    /* Held grasp: a new go_home each time the previous one ends. */
    for (int k = 0; k < 50; ++k)
        dp_reactive_step(&r, x, DP_Q30_ONE, 0, &out);
    CU_ASSERT_EQUAL(r.stats.go_home, 4u);
    /* h is clamped; the clamp is counted. */
    dp_reactive_step(&r, x, DP_Q30_ONE, DP_Q30_ONE, &out);
    CU_ASSERT_EQUAL(out.h_q30, DP_Q30_ONE);
    CU_ASSERT_EQUAL(r.stats.h_clamp, 1u);
}

static void test_reactive_rejects(void)
{
    dp_reactive_t r;
    dp_reactive_config_t cfg = rx_config(0.075, 0.15, 1);
    cfg.move_iterations = 0;
    CU_ASSERT_EQUAL(dp_reactive_init(&r, &cfg), DP_E_RANGE);
    cfg = rx_config(0.075, 0.15, 1);
    cfg.home_q24[0] = dp_q24_from_double_sat(0.2);
    CU_ASSERT_EQUAL(dp_reactive_init(&r, &cfg), DP_E_RANGE);
    cfg = rx_config(0.075, 0.15, 1);
    cfg.epsilon_q30 = DP_Q30_ONE;
    CU_ASSERT_EQUAL(dp_reactive_init(&r, &cfg), DP_E_RANGE);
    cfg = rx_config(0.075, 0.15, 1);
    cfg.area_min_q24[0] = cfg.area_max_q24[0] + 1;
    CU_ASSERT_EQUAL(dp_reactive_init(&r, &cfg), DP_E_RANGE);
}

/* The controller: the same seed gives the same sequence; the reactive condition has CR = 0. */
static void run_ctrl(int adaptive, uint32_t seed, int32_t *targets, int n)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_cereb_config_t cc;
    CU_ASSERT_FATAL(dp_config_map_cereb(&cfg, &cc, NULL) == DP_OK);
    static dp_cereb_storage_t storage;
    dp_cereb_mem_t mem = dp_cereb_storage_mem(&storage);
    dp_reactive_config_t rc;
    CU_ASSERT_FATAL(dp_config_map_reactive(&cfg, seed, &rc, NULL) == DP_OK);
    static dp_ctrl_t c;
    CU_ASSERT_FATAL(dp_ctrl_init(&c, &cc, mem, &rc, adaptive) == DP_OK);
    int32_t x[2] = {0, 0};
    int cr_nonzero = 0;
    for (int k = 0; k < n; ++k) {
        /* The pen follows its target halfway each step; distance = to a 10 cm square's border. */
        dp_ctrl_in_t in = {{x[0], x[1]}, 0, 0, {0, 0, 0}, 0, 0};
        double px = dp_q24_to_double(x[0]), py = dp_q24_to_double(x[1]);
        double d = fabs(fmax(fabs(px), fabs(py)) - 0.05);
        in.d_q24 = dp_q24_from_double_sat(d);
        in.us_q30 = fmax(fabs(px), fabs(py)) > 0.05 ? dp_q30_from_double_sat(0.9) : 0;
        dp_ctrl_out_t out;
        dp_ctrl_step(&c, &in, &out);
        cr_nonzero += out.cr_q30 != 0;
        for (int a = 0; a < 2; ++a) {
            x[a] += (out.target_q24[a] - x[a]) / 8;
            targets[2 * k + a] = out.target_q24[a];
        }
    }
    if (!adaptive)
        CU_ASSERT_EQUAL(cr_nonzero, 0);
    if (adaptive)
        CU_ASSERT(cr_nonzero > 0);
}

static void test_ctrl_determinism(void)
{
    enum { N = 5000 };
    static int32_t a[2 * N], b[2 * N], c[2 * N];
    run_ctrl(1, 11, a, N);
    run_ctrl(1, 11, b, N);
    run_ctrl(1, 12, c, N);
    CU_ASSERT_EQUAL(memcmp(a, b, sizeof a), 0);
    CU_ASSERT_NOT_EQUAL(memcmp(a, c, sizeof a), 0);
    run_ctrl(0, 11, c, N);
}

static dp_reactive_t rx_with(uint8_t response)
{
    dp_reactive_config_t c = dp_golden_reactive_config;
    c.response = response;
    c.correct_q24 = 503316; /* 3 cm */
    dp_reactive_t r;
    CU_ASSERT_FATAL(dp_reactive_init(&r, &c) == DP_OK);
    return r;
}

/* correct: a grasp with a confident direction moves the pen along it by back + h x 3 cm; without one, home. */
static void test_corrective_primitive(void)
{
    const int32_t x[2] = {838861, 335544}; /* (5, 2) cm */
    const int32_t h = 805306368;           /* 0.75 */
    dp_reactive_out_t out;
    dp_reactive_t r = rx_with(DP_RX_RESPONSE_CORRECT);
    const dp_rx_dir_t west = {0x80000000u, 1, 167772}; /* -x, confident, 1 cm back in first */
    dp_reactive_step_dir(&r, x, h, 0, &west, &out);
    CU_ASSERT_EQUAL(out.mode, DP_RX_CORRECT);
    CU_ASSERT_EQUAL(out.new_target, 1);
    /* 1 cm + 0.75 x 3 cm = 3.25 cm along -x */
    CU_ASSERT(abs(out.target_q24[0] - (838861 - 545260)) <= 2);
    CU_ASSERT(abs(out.target_q24[1] - 335544) <= 2);
    CU_ASSERT_EQUAL(r.stats.corrections, 1);
    /* a diagonal: cos, sin of 1/8 turn */
    r = rx_with(DP_RX_RESPONSE_CORRECT);
    const dp_rx_dir_t ne = {0x20000000u, 1, 0};
    dp_reactive_step_dir(&r, x, DP_Q30_ONE, 0, &ne, &out);
    const double d = 0.03 / sqrt(2.0) * (1 << 24);
    CU_ASSERT(fabs(out.target_q24[0] - 838861 - d) <= 2 && fabs(out.target_q24[1] - 335544 - d) <= 2);
    /* not confident: a go_home, exactly what response home issues */
    r = rx_with(DP_RX_RESPONSE_CORRECT);
    dp_reactive_t home = rx_with(DP_RX_RESPONSE_HOME);
    const dp_rx_dir_t vague = {0x80000000u, 0, 0};
    dp_reactive_out_t o2;
    dp_reactive_step_dir(&r, x, h, 0, &vague, &out);
    dp_reactive_step_dir(&home, x, h, 0, &west, &o2);
    CU_ASSERT_EQUAL(out.mode, DP_RX_HOME);
    CU_ASSERT_EQUAL(o2.mode, DP_RX_HOME);
    CU_ASSERT(out.target_q24[0] == o2.target_q24[0] && out.target_q24[1] == o2.target_q24[1]);
    /* a correction runs like a go_home: re-issued when h rises by more than 0.1, no exploration meanwhile */
    r = rx_with(DP_RX_RESPONSE_CORRECT);
    dp_reactive_step_dir(&r, x, 536870912, 0, &west, &out);
    dp_reactive_step_dir(&r, x, 536870912 + 53687091, 0, &west, &out);
    CU_ASSERT_EQUAL(out.new_target, 0);
    dp_reactive_step_dir(&r, x, 536870912 + 161061274, 0, &west, &out);
    CU_ASSERT_EQUAL(out.new_target, 2);
    CU_ASSERT_EQUAL(out.mode, DP_RX_CORRECT);
    /* the area clips a correction */
    r = rx_with(DP_RX_RESPONSE_CORRECT);
    const int32_t edge[2] = {1200000, 0};
    const dp_rx_dir_t east = {0, 1, 0};
    dp_reactive_step_dir(&r, edge, DP_Q30_ONE, 0, &east, &out);
    CU_ASSERT_EQUAL(out.target_q24[0], dp_golden_reactive_config.area_max_q24[0]);
    dp_reactive_config_t bad = dp_golden_reactive_config;
    bad.response = 2;
    CU_ASSERT_EQUAL(dp_reactive_init(&r, &bad), DP_E_RANGE);
}

static void test_polar(void)
{
    double worst_a = 0, worst_m = 0;
    for (int k = 0; k < 720; ++k) {
        const double a = 6.283185307179586 * k / 720.0, m = 0.05 + 0.9 * (k % 7) / 6.0;
        const int32_t x = (int32_t)lround(m * cos(a) * (1 << 30)), y = (int32_t)lround(m * sin(a) * (1 << 30));
        uint32_t turn;
        const int32_t mag = dp_polar_q30(x, y, &turn);
        double da = fmod(turn / 4294967296.0 - a / 6.283185307179586 + 2.5, 1.0) - 0.5;
        worst_a = fmax(worst_a, fabs(da));
        worst_m = fmax(worst_m, fabs(mag / 1073741824.0 - m));
    }
    printf("\n    dp_polar_q30: angle within %.2g turn, magnitude within %.2g\n", worst_a, worst_m);
    CU_ASSERT(worst_a < 1.0 / 32768);
    CU_ASSERT(worst_m < 1.0 / 16384);
    uint32_t t = 7;
    CU_ASSERT_EQUAL(dp_polar_q30(0, 0, &t), 0);
    CU_ASSERT_EQUAL(t, 0u);
}

/*
 * Directional learning: the border lies to +x (outward normal +x) and the teacher pushes -x after the pen came
 * within 5 mm; the -x zone (2) learns in that sector only. Then the same approach with no grasp gives a CR that
 * points -x before the border; approaches in another sector (border to +y), never taught, give none.
 */
static void test_dirzones_learn(void)
{
    static dp_dirzones_t z;
    static dp_dirzones_storage_t mem;
    CU_ASSERT_FATAL(dp_dirzones_init(&z, &dp_golden_cereb_config, &mem) == DP_OK);
    const int32_t cm = 167772; /* 1 cm, Q24 */
    int32_t cr;
    dp_rx_dir_t dir;
    uint8_t cs;
    const dp_rx_dir_t push_west = {0x80000000u, 1, 0};
    for (int trial = 0; trial < 60; ++trial) {
        /* 60 iterations approaching from 4 cm to 0.4 cm, a grasp for the last 10, then 40 quiet iterations far away */
        for (int k = 0; k < 60; ++k) {
            const int32_t d = 4 * cm - k * (cm / 17);
            const int32_t us = k >= 50 ? 966367642 : 0;
            dp_dirzones_step(&z, d, 0u, us, &push_west, &cr, &dir, &cs);
        }
        for (int k = 0; k < 40; ++k)
            dp_dirzones_step(&z, 6 * cm, 0u, 0, &push_west, &cr, &dir, &cs);
    }
    int32_t peak = 0;
    uint32_t at_peak = 0;
    for (int k = 0; k < 50; ++k) { /* the approach alone, no grasp */
        dp_dirzones_step(&z, 4 * cm - k * (cm / 17), 0u, 0, &push_west, &cr, &dir, &cs);
        if (cr > peak) {
            peak = cr;
            at_peak = dir.turn;
        }
    }
    const double off = fabs(fmod(at_peak / 4294967296.0 - 0.5 + 2.5, 1.0) - 0.5);
    printf("\n    dirzones: CR %.2f before the border, %.1f deg from -x; zones -x %.2f +x %.2f\n", peak / 1073741824.0,
           360 * off, z.cr_q30[2] / 1073741824.0, z.cr_q30[0] / 1073741824.0);
    CU_ASSERT(peak > 107374182); /* above ε = 0.1: the correction is issued */
    CU_ASSERT(360 * off < 5.0);
    CU_ASSERT(z.cr_q30[0] == 0 && z.cr_q30[1] == 0 && z.cr_q30[3] == 0);
    /* the untaught sector (border toward +y) */
    for (int k = 0; k < 80; ++k)
        dp_dirzones_step(&z, 6 * cm, 0u, 0, &push_west, &cr, &dir, &cs);
    int32_t other = 0;
    for (int k = 0; k < 50; ++k) {
        dp_dirzones_step(&z, 4 * cm - k * (cm / 17), 0x40000000u, 0, &push_west, &cr, &dir, &cs);
        other = cr > other ? cr : other;
    }
    CU_ASSERT_EQUAL(other, 0);
    /* a grasp without a confident push teaches nothing */
    static dp_dirzones_t z2;
    CU_ASSERT_FATAL(dp_dirzones_init(&z2, &dp_golden_cereb_config, &mem) == DP_OK);
    const dp_rx_dir_t vague = {0x80000000u, 0, 0};
    for (int k = 0; k < 2000; ++k)
        dp_dirzones_step(&z2, (k % 60) < 50 ? cm : 6 * cm, 0u, (k % 60) >= 50 ? 966367642 : 0, &vague, &cr, &dir, &cs);
    CU_ASSERT_EQUAL(cr, 0);
}

/* The zones' gate: an excursion left unanswered closes it (learning off, home once); the next US opens it. */
static void test_dirzones_gate(void)
{
    static dp_dirzones_t z;
    static dp_dirzones_storage_t mem;
    CU_ASSERT_FATAL(dp_dirzones_init(&z, &dp_golden_cereb_config, &mem) == DP_OK);
    z.absence_iterations = 1500;
    z.seen_iterations = 25;
    int32_t cr;
    dp_rx_dir_t dir;
    uint8_t cs;
    const dp_rx_dir_t push = {0, 1, 0};
    dp_dirzones_step_seen(&z, 0, 0u, DP_Q30_ONE, &push, 1, &cr, &dir, &cs); /* a grasp */
    int recalls = 0;
    for (int k = 0; k < 24; ++k) {
        dp_dirzones_step_seen(&z, 0, 0u, 0, &push, 1, &cr, &dir, &cs);
        recalls += z.recall;
    }
    CU_ASSERT(z.absent == 0 && recalls == 0 && z.cell[1][2].learning == 1);
    dp_dirzones_step_seen(&z, 0, 0u, 0, &push, 1, &cr, &dir, &cs);
    CU_ASSERT(z.absent == 1 && z.recall == 1 && z.cell[1][2].learning == 0 && z.retrievals == 1);
    dp_dirzones_step_seen(&z, 0, 0u, DP_Q30_ONE, &push, 1, &cr, &dir, &cs);
    CU_ASSERT(z.absent == 0 && z.cell[1][2].learning == 1);
}

/* The controller joins the zones: a CR alone corrects along the learned direction; a grasp follows its push. */
static void test_ctrl_directional(void)
{
    static dp_ctrl_t c;
    static dp_cereb_storage_t cm;
    static dp_dirzones_t z;
    static dp_dirzones_storage_t zm;
    dp_reactive_config_t rc = dp_golden_reactive_config;
    rc.response = DP_RX_RESPONSE_CORRECT;
    rc.correct_q24 = 503316;
    CU_ASSERT_FATAL(dp_ctrl_init(&c, &dp_golden_cereb_config, dp_cereb_storage_mem(&cm), &rc, 1) == DP_OK);
    CU_ASSERT_FATAL(dp_dirzones_init(&z, &dp_golden_cereb_config, &zm) == DP_OK);
    c.dirzones = &z;
    dp_ctrl_in_t in = {{0, 0}, 167772 * 3, DP_Q30_ONE, {0x40000000u, 1, 0}, 0u, 0};
    dp_ctrl_out_t out;
    dp_ctrl_step_directional(&c, &in, &out);
    CU_ASSERT_EQUAL(out.mode, DP_RX_CORRECT);
    CU_ASSERT(out.dir.valid && out.dir.turn == 0x40000000u);
    CU_ASSERT_EQUAL(out.dir.back_q24, in.d_q24);         /* outside: back in first */
    CU_ASSERT(abs(out.target_q24[1] - 6 * 167772) <= 2); /* 3 cm back + 3 cm */
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("reactive", NULL, NULL);
    CU_add_test(s, "fixed-point sin and cos", test_sin_cos);
    CU_add_test(s, "integer square root", test_isqrt);
    CU_add_test(s, "generator: seeded, reproducible", test_generator);
    CU_add_test(s, "normal deviate against N(0,1): KS, moments, tails", test_normal);
    CU_add_test(s, "exploration statistics over 10^6 movements", test_exploration_statistics);
    CU_add_test(s, "exploration clipped to the area", test_exploration_clipped);
    CU_add_test(s, "go_home geometry", test_go_home_geometry);
    CU_add_test(s, "go_home, re-issue and exploration timing", test_go_home_rules);
    CU_add_test(s, "init rejects bad configs", test_reactive_rejects);
    CU_add_test(s, "controller: determinism and conditions", test_ctrl_determinism);
    CU_add_test(s, "corrective primitive", test_corrective_primitive);
    CU_add_test(s, "dp_polar_q30 against atan2 and hypot", test_polar);
    CU_add_test(s, "direction-tuned microzones learn the direction", test_dirzones_learn);
    CU_add_test(s, "controller with the microzones", test_ctrl_directional);
    CU_add_test(s, "the microzones' contextual gate", test_dirzones_gate);
    return dp_cu_run();
}
