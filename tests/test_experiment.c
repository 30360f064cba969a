/* CUnit suite of the experiment: metrics on known traces, closed-loop determinism, and paint_sim's contract. */
#include <CUnit/CUnit.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/experiment.h"
#include "dacpaint/trace.h"
#include "support/cu_run.h"
#include "support/run_cmd.h"
#include "support/tmpdir.h"

/* The trace golden hash of the short closed-loop run below; update it only for an intended change of behaviour. */
#define GOLDEN_TRACE_HASH 0xd1c5d95eu

static uint32_t fnv1a(uint32_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; ++i) {
        h ^= b[i];
        h *= 16777619u;
    }
    return h;
}

static uint32_t file_hash(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    uint32_t h = 2166136261u;
    unsigned char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0)
        h = fnv1a(h, buf, n);
    fclose(f);
    return h;
}

/* The metrics of a trace under a config, through the config's one mapping to the metrics' def. */
static int metrics_of(const dp_trace_t *t, const dp_config_t *cfg, dp_metrics_t *m)
{
    dp_metrics_def_t def;
    dp_config_map_metrics(cfg, &def);
    return dp_metrics_compute(t, &def, m);
}

static void blank_trace(dp_trace_t *t, size_t n)
{
    CU_ASSERT_FATAL(dp_trace_init(t, n) == 0);
    for (size_t k = 0; k < n; ++k) {
        dp_trace_row_t r;
        memset(&r, 0, sizeof r);
        r.k = (long)k;
        r.inside = 1;
        CU_ASSERT_FATAL(dp_trace_push(t, &r) == 0);
    }
}

/* Feedback episodes, thirds, outside share and anticipations on a hand-made trace. */
static void test_metrics_feedback(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_trace_t t = {0};
    blank_trace(&t, 30);
    for (int k = 2; k < 5; ++k) /* episode of 3, in the first third */
        t.rows[k].us = 0.9;
    for (int k = 22; k < 27; ++k) /* episode of 5, in the last third */
        t.rows[k].us = 0.8;
    t.rows[29].us = 0.5; /* an episode that runs to the end: 1 */
    for (int k = 20; k < 26; ++k)
        t.rows[k].inside = 0;
    t.rows[10].issued = 1;
    t.rows[10].mode = DP_MODE_HOME_ANTICIP;
    t.rows[11].issued = 2; /* a re-issue: not a new anticipation */
    t.rows[11].mode = DP_MODE_HOME_ANTICIP;
    t.rows[15].issued = 1;
    t.rows[15].mode = DP_MODE_HOME_GRASP;
    t.rows[18].issued = 1;
    t.rows[18].mode = DP_MODE_HOME_ANTICIP;
    dp_metrics_t m;
    CU_ASSERT_EQUAL_FATAL(metrics_of(&t, &cfg, &m), 0);
    CU_ASSERT_EQUAL(m.iterations, 30);
    CU_ASSERT_EQUAL(m.us_episodes, 3);
    CU_ASSERT_DOUBLE_EQUAL(m.us_width_mean, 3.0, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(m.us_width_std, 2.0, 1e-12); /* widths 3, 5, 1: sample std 2 */
    CU_ASSERT_DOUBLE_EQUAL(m.us_frac, 9.0 / 30.0, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(m.us_frac_first, 3.0 / 10.0, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(m.us_frac_last, 6.0 / 10.0, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(m.outside_frac, 6.0 / 30.0, 1e-12);
    CU_ASSERT_EQUAL(m.anticipations, 2);
    CU_ASSERT_EQUAL(m.first_anticipation, 10);
    dp_trace_free(&t);

    blank_trace(&t, 9);
    CU_ASSERT_EQUAL_FATAL(metrics_of(&t, &cfg, &m), 0);
    CU_ASSERT_EQUAL(m.us_episodes, 0);
    CU_ASSERT_EQUAL(m.first_anticipation, -1);
    CU_ASSERT_DOUBLE_EQUAL(m.us_width_mean, 0.0, 0.0);
    dp_trace_free(&t);
}

/* Coverage and spill: a straight stroke inside the square, then one outside it. */
static void test_metrics_coverage(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg); /* a 10 cm square at the centre */
    dp_trace_t t = {0};
    blank_trace(&t, 101);
    for (int k = 0; k <= 100; ++k) {
        t.rows[k].x = -0.04 + 0.0008 * k; /* 8 cm along x, inside, off the raster's cell centres */
        t.rows[k].y = 0.0001234;
    }
    dp_metrics_t m;
    CU_ASSERT_EQUAL_FATAL(metrics_of(&t, &cfg, &m), 0);
    double expect = (0.08 * 0.005 + 3.141592653589793 * 0.0025 * 0.0025) / (0.1 * 0.1);
    printf("\n    inside stroke: coverage %.5f (expected %.5f), spill %.5f", m.coverage, expect, m.spill);
    CU_ASSERT(fabs(m.coverage / expect - 1.0) < 0.02);
    CU_ASSERT_DOUBLE_EQUAL(m.spill, 0.0, 1e-12);
    for (int k = 0; k <= 100; ++k) {
        t.rows[k].x = 0.06;
        t.rows[k].y = -0.1 + 0.002 * k; /* outside, parallel to the border at 1 cm */
    }
    CU_ASSERT_EQUAL_FATAL(metrics_of(&t, &cfg, &m), 0);
    CU_ASSERT_DOUBLE_EQUAL(m.coverage, 0.0, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(m.spill, 1.0, 1e-12);
    /* Half in, half out: a stroke along the border. */
    for (int k = 0; k <= 100; ++k) {
        t.rows[k].x = 0.05;
        t.rows[k].y = -0.03 + 0.0006 * k;
    }
    CU_ASSERT_EQUAL_FATAL(metrics_of(&t, &cfg, &m), 0);
    CU_ASSERT(fabs(m.spill - 0.5) < 0.03);
    dp_trace_free(&t);
}

/*
 * The rim's cells as the metrics find them (blocks of cells decided by the distance at their centre, split where
 * they straddle the band) against every inside cell tested here, one by one: the same count on the shipped
 * shapes and on shapes placed off the grid's lines, so that no block decision is ever wrong.
 */
static void test_metrics_rim_cells(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_metrics_def_t def;
    dp_config_map_metrics(&cfg, &def);
    const dp_shape_def_t shapes[] = {
        def.shapes[0], /* the default square */
        {.type = DP_SHAPE_CIRCLE, .center = {0.0013, -0.0207}, .size = 0.11},
        {.type = DP_SHAPE_SQUARE, .center = {0.011, 0.0371}, .size = 0.0633},
        {.type = DP_SHAPE_POLYGON, .n_vertices = 3, .vertices = {{-0.06, -0.05}, {0.0611, -0.047}, {0.0, 0.0707}}},
        {.type = DP_SHAPE_POLYGON,
         .n_vertices = 6,
         .vertices =
             {{-0.05, -0.05}, {0.05, -0.05}, {0.05, -0.01}, {-0.01, -0.01}, {-0.01, 0.06}, {-0.05, 0.06}}}, /* an L */
    };
    for (size_t s = 0; s < sizeof shapes / sizeof shapes[0]; ++s) {
        def.n_shapes = 1;
        def.shapes[0] = shapes[s];
        dp_metrics_acc_t *a = dp_metrics_acc_create(&def, 1);
        CU_ASSERT_FATAL(a != NULL);
        long inside = 0, rim = 0;
        dp_metrics_acc_cells(a, &inside, &rim);
        dp_metrics_acc_destroy(a);
        dp_shape_t sh;
        CU_ASSERT_FATAL(dp_shape_init(&sh, &shapes[s]) == DP_SHAPE_OK);
        const double x0 = -0.5 * def.area_size[0] - DP_STROKE_WIDTH_M, y0 = -0.5 * def.area_size[1] - DP_STROKE_WIDTH_M;
        const long nx = (long)ceil((def.area_size[0] + 2 * DP_STROKE_WIDTH_M) / DP_METRICS_CELL_M) + 1;
        const long ny = (long)ceil((def.area_size[1] + 2 * DP_STROKE_WIDTH_M) / DP_METRICS_CELL_M) + 1;
        long want_inside = 0, want_rim = 0;
        for (long j = 0; j < ny; ++j) {
            long spans[2 * DP_SHAPE_MAX_SPANS];
            const double y = y0 + (double)j * DP_METRICS_CELL_M;
            const size_t m = dp_shape_row_spans(&sh, y, x0, DP_METRICS_CELL_M, nx, spans);
            for (size_t k = 0; k < m; ++k)
                for (long i = spans[2 * k]; i < spans[2 * k + 1]; ++i) {
                    const double c[2] = {x0 + (double)i * DP_METRICS_CELL_M, y};
                    ++want_inside;
                    want_rim += dp_shape_distance(&sh, c) < DP_RIM_BAND_M;
                }
        }
        printf("\n    shape %zu: %ld inside cells, %ld in the rim (cell by cell: %ld, %ld)", s, inside, rim,
               want_inside, want_rim);
        CU_ASSERT(want_rim > 1000);
        CU_ASSERT_EQUAL(inside, want_inside);
        CU_ASSERT_EQUAL(rim, want_rim);
    }
}

/* rim_coverage: a loop 5 mm inside the square's border paints the band from 2.5 to 7.5 mm, half the 1 cm rim. */
static void test_metrics_rim(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_trace_t t = {0};
    blank_trace(&t, 401);
    for (int k = 0; k <= 400; ++k) {
        const int side = k / 100, i = k % 100;
        const double s = -0.045 + 0.0009 * i; /* along one side of the 9 cm square 5 mm inside */
        const double xy[4][2] = {{s, -0.045}, {0.045, s}, {-s, 0.045}, {-0.045, -s}};
        t.rows[k].x = k == 400 ? -0.045 : xy[side][0];
        t.rows[k].y = k == 400 ? -0.045 : xy[side][1];
    }
    dp_metrics_t m;
    CU_ASSERT_EQUAL_FATAL(metrics_of(&t, &cfg, &m), 0);
    const double band = 0.1 * 0.1 - 0.08 * 0.08, painted = 0.095 * 0.095 - 0.085 * 0.085;
    printf("\n    a loop 5 mm inside: rim_coverage %.4f (expected %.4f), coverage %.4f", m.rim_coverage, painted / band,
           m.coverage);
    CU_ASSERT(fabs(m.rim_coverage - painted / band) < 0.02);
    CU_ASSERT(fabs(m.coverage - painted / 0.01) < 0.01);
    /* the centre line alone leaves the rim unpainted */
    for (int k = 0; k <= 400; ++k) {
        t.rows[k].x = -0.03 + 0.00015 * k;
        t.rows[k].y = 0.0;
    }
    CU_ASSERT_EQUAL_FATAL(metrics_of(&t, &cfg, &m), 0);
    CU_ASSERT_DOUBLE_EQUAL(m.rim_coverage, 0.0, 1e-12);
    CU_ASSERT(m.coverage > 0.0);
    dp_trace_free(&t);
}

/*
 * Directional feedback on every shipped config: teacher.push with reactive.response correct (and the microzones)
 * runs both conditions; the same seed gives the same run; the skin's US and the decoded push reach the trace.
 */
static void test_directional_runs(void)
{
    const char *const files[] = {"configs/default.yaml", "configs/concave.yaml", "configs/switch.yaml",
                                 "configs/paper.yaml", "configs/extinction.yaml"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; ++i) {
        dp_config_t cfg;
        dp_config_default(&cfg);
        dp_error_t err;
        CU_ASSERT_FATAL(dp_config_load_file(&cfg, files[i], &err) == 0);
        cfg.iterations = 800;
        if (cfg.has_stop && cfg.stop_at > cfg.iterations)
            cfg.stop_at = cfg.iterations;
        if (cfg.has_switch && cfg.switch_at > cfg.iterations)
            cfg.switch_at = cfg.iterations / 2;
        cfg.push = true;
        cfg.response_correct = true;
        cfg.directional = true;
        for (int c = 0; c < 2; ++c) {
            dp_metrics_t m[2];
            long corrections = 0, confident = 0, grasped = 0;
            for (int rep = 0; rep < 2; ++rep) {
                dp_error_t why;
                dp_run_t *r = dp_run_create(&cfg, (dp_condition_t)c, 5, &why);
                CU_ASSERT_FATAL(r != NULL);
                dp_run_execute(r, NULL, NULL);
                CU_ASSERT_FATAL(dp_run_metrics(r, &m[rep]) == 0);
                const dp_trace_t *t = dp_run_trace(r);
                for (size_t k = 0; rep == 0 && k < t->n; ++k) {
                    grasped += t->rows[k].us > 0.0;
                    confident += t->rows[k].us > 0.0 && t->rows[k].dir_valid;
                    corrections += t->rows[k].issued == 1 && t->rows[k].mode != DP_MODE_EXPLORE;
                }
                CU_ASSERT(dp_run_ctrl(r)->reactive.stats.corrections > 0 || grasped == 0);
                dp_run_destroy(r);
            }
            CU_ASSERT(memcmp(&m[0], &m[1], sizeof m[0]) == 0);
            printf("\n    %s %s: %ld of %ld grasped iterations with a confident push", files[i],
                   c ? "adaptive" : "reactive", confident, grasped);
            CU_ASSERT(confident * 10 >= grasped * 8); /* paper.yaml's weak grasps (g ~ N(0.4, 0.2)): 89 % */
            CU_ASSERT(corrections > 0);
        }
    }
}

static int run_to_csv(const dp_config_t *cfg, dp_condition_t c, uint32_t seed, const char *path, dp_trace_t *copy)
{
    dp_error_t err;
    dp_run_t *r = dp_run_create(cfg, c, seed, &err);
    if (!r)
        return -1;
    dp_run_execute(r, NULL, NULL);
    int rc = dp_trace_write_csv(dp_run_trace(r), path);
    if (copy) {
        const dp_trace_t *t = dp_run_trace(r);
        dp_trace_init(copy, t->n);
        memcpy(copy->rows, t->rows, t->n * sizeof *t->rows);
        copy->n = t->n;
    }
    dp_run_destroy(r);
    return rc;
}

/* A short closed-loop run: a golden hash of its trace, and identical runs give identical files. */
static void test_closed_loop_determinism(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.iterations = 1500;
    char a[1100], b[1100], c[1100];
    dp_test_tmppath(a, sizeof a, "det_a.csv");
    dp_test_tmppath(b, sizeof b, "det_b.csv");
    dp_test_tmppath(c, sizeof c, "det_c.csv");
    CU_ASSERT_FATAL(run_to_csv(&cfg, DP_COND_ADAPTIVE, 7, a, NULL) == 0);
    CU_ASSERT_FATAL(run_to_csv(&cfg, DP_COND_ADAPTIVE, 7, b, NULL) == 0);
    CU_ASSERT_FATAL(run_to_csv(&cfg, DP_COND_ADAPTIVE, 8, c, NULL) == 0);
    uint32_t ha = file_hash(a), hb = file_hash(b), hc = file_hash(c);
    printf("\n    trace hash 0x%08x (golden 0x%08x)", (unsigned)ha, (unsigned)GOLDEN_TRACE_HASH);
    CU_ASSERT_EQUAL(ha, hb);
    CU_ASSERT_NOT_EQUAL(ha, hc);
    CU_ASSERT_EQUAL(ha, GOLDEN_TRACE_HASH);
    remove(a);
    remove(b);
    remove(c);
}

/* Same seed: the reactive and adaptive runs are the same run until the CR first differs from 0. */
static void test_conditions_share_seed(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.iterations = 1200;
    dp_trace_t tr = {0}, ta = {0};
    char pr[1100], pa[1100];
    CU_ASSERT_FATAL(run_to_csv(&cfg, DP_COND_REACTIVE, 3, dp_test_tmppath(pr, sizeof pr, "share_r.csv"), &tr) == 0);
    CU_ASSERT_FATAL(run_to_csv(&cfg, DP_COND_ADAPTIVE, 3, dp_test_tmppath(pa, sizeof pa, "share_a.csv"), &ta) == 0);
    size_t k = 0, same = 0;
    while (k < ta.n && ta.rows[k].cr == 0.0) {
        same += tr.rows[k].x == ta.rows[k].x && tr.rows[k].y == ta.rows[k].y && tr.rows[k].us == ta.rows[k].us;
        ++k;
    }
    printf("\n    identical for the first %zu iterations (CR first > 0 at %zu)", same, k);
    CU_ASSERT(k > 10);
    CU_ASSERT_EQUAL(same, k);
    dp_trace_free(&tr);
    dp_trace_free(&ta);
}

/* The qualitative result in small: adaptive runs get less feedback and anticipate. */
/* The largest CR over iterations [from, to) of a trace. */
static double peak_cr(const dp_trace_t *t, size_t from, size_t to)
{
    double peak = 0;
    for (size_t k = from; k < to && k < t->n; ++k)
        peak = fmax(peak, t->rows[k].cr);
    return peak;
}

/*
 * Learning as the model means it: fewer grasps late in the run and anticipations, with no weight pinned at
 * ±w_max (a cerebellum whose weights run to the limit also avoids the border, by a CR stuck at 1); and once the
 * teacher stops (teacher.stop_at), the CR that is no longer followed by a US extinguishes.
 */
static void test_adaptive_learns(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    double us[2] = {0, 0};
    long ant = 0;
    for (int c = 0; c < 2; ++c)
        for (uint32_t s = 1; s <= 3; ++s) {
            dp_error_t err;
            dp_run_t *r = dp_run_create(&cfg, (dp_condition_t)c, s, &err);
            CU_ASSERT_FATAL(r != NULL);
            dp_run_execute(r, NULL, NULL);
            dp_metrics_t m;
            CU_ASSERT(metrics_of(dp_run_trace(r), &cfg, &m) == 0);
            us[c] += m.us_frac_last;
            if (c == 1) {
                ant += m.anticipations > 0;
                CU_ASSERT_EQUAL(dp_run_ctrl(r)->cereb.stats.w_sat, 0u);
                CU_ASSERT_EQUAL(dp_run_ctrl(r)->cereb.stats.cr_high, 0u);
            } else {
                CU_ASSERT_EQUAL(m.anticipations, 0);
            }
            dp_run_destroy(r);
        }
    printf("\n    us_frac_last: reactive %.4f, adaptive %.4f (3 runs each)", us[0] / 3, us[1] / 3);
    CU_ASSERT(us[1] <= 0.5 * us[0]);
    CU_ASSERT_EQUAL(ant, 3);

    /* Extinction: the teacher stops at 3000; by the last 1000 of 7000 iterations the CR has (nearly) gone. */
    cfg.iterations = 7000;
    cfg.has_stop = true;
    cfg.stop_at = 3000;
    for (uint32_t s = 1; s <= 3; ++s) {
        dp_error_t err;
        dp_run_t *r = dp_run_create(&cfg, DP_COND_ADAPTIVE, s, &err);
        CU_ASSERT_FATAL(r != NULL);
        dp_run_execute(r, NULL, NULL);
        const dp_trace_t *t = dp_run_trace(r);
        const double taught = peak_cr(t, 2000, 3000), after = peak_cr(t, 6000, 7000);
        printf("\n    seed %u: peak CR %.3f before the teacher stops, %.3f 3000 iterations after", (unsigned)s, taught,
               after);
        CU_ASSERT(taught > 0.3);
        CU_ASSERT(after < 0.1 && after < 0.25 * taught);
        CU_ASSERT_EQUAL(dp_run_ctrl(r)->cereb.stats.w_sat, 0u);
        dp_run_destroy(r);
    }
}

static void test_bad_configs(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_error_t err = {{0}, 0, 0, {0}};
    CU_ASSERT_EQUAL(dp_run_check(&cfg, &err), 0);
    cfg.ws_origin[0] = 0.40; /* beyond the arm's reach */
    CU_ASSERT_EQUAL(dp_run_check(&cfg, &err), -1);
    CU_ASSERT(strstr(err.message, "reachable") != NULL);
    dp_config_default(&cfg);
    cfg.tau_rise[0] = 1e-6;
    CU_ASSERT_PTR_NULL(dp_run_create(&cfg, DP_COND_ADAPTIVE, 1, &err));
    CU_ASSERT(strstr(err.message, "tau") != NULL);
    CU_ASSERT_EQUAL(dp_run_check(&cfg, &err), -1);
}

/* ---- paint_sim, as a user runs it ---- */

/* Runs a shell command; its exit status, and the first line of its stderr in line. */
static int sh(const char *cmd, char *line, size_t n)
{
    return dp_test_sh(cmd, line, n, NULL);
}

static void test_paint_sim_bad_usage(void)
{
    char cmd[4096], line[512], never[1100], bad_yaml[1100];
    dp_test_tmppath(never, sizeof never, "never");
    dp_test_tmppath(bad_yaml, sizeof bad_yaml, "bad.yaml");
    const char *bad[] = {"--runs 0",          "--runs x",     "--iterations -3", "--seed 99999999999",
                         "--condition both2", "--frobnicate", "--config",        "--config /nonexistent.yaml"};
    for (unsigned i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --out %s %s", dp_test_bin(), never, bad[i]);
        CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 2);
        CU_ASSERT(strncmp(line, "paint_sim: ", 11) == 0);
    }
    /* A config error names file:line:column. */
    FILE *f = fopen(bad_yaml, "w");
    CU_ASSERT_FATAL(f != NULL);
    fputs("experiment:\n  runs: 2\ncerebellum:\n  eta: lots\n", f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --out %s --config %s", dp_test_bin(), never, bad_yaml);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 2);
    char expect[1200];
    snprintf(expect, sizeof expect, "paint_sim: %s:4:8: ", bad_yaml);
    CU_ASSERT(strncmp(line, expect, strlen(expect)) == 0);
    printf("\n    %s", line);
    struct stat st;
    CU_ASSERT(stat(never, &st) != 0); /* nothing was created */
    remove(bad_yaml);
}

static void test_paint_sim_unwritable(void)
{
    /* A folder under a regular file cannot be made, even by root (ENOTDIR): no system path is needed. */
    char cmd[4096], line[512], file[1100], nowhere[1200];
    FILE *f = fopen(dp_test_tmppath(file, sizeof file, "plain_file"), "w");
    CU_ASSERT_FATAL(f != NULL);
    fclose(f);
    snprintf(nowhere, sizeof nowhere, "%s/out", file);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --out %s", dp_test_bin(), nowhere);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 1);
    CU_ASSERT(strstr(line, "paint_sim: ") == line && strstr(line, "Not a directory") != NULL);
    printf("\n    %s", line);
}

static void test_paint_sim_outputs(void)
{
    char cmd[4096], line[512], dir[1100], other[1100];
    dp_test_tmppath(dir, sizeof dir, "out");
    dp_test_tmppath(other, sizeof other, "other.yaml");
    snprintf(cmd, sizeof cmd,
             "rm -rf %s && %s/paint_sim --quiet --no-render --runs 2 --iterations 400 --out %s --save-weights %s/w.bin",
             dir, dp_test_bin(), dir, dir);
    CU_ASSERT_EQUAL_FATAL(sh(cmd, line, sizeof line), 0);
    const char *files[] = {
        "summary.csv",          "config.yaml", "trace_reactive_0.csv", "trace_reactive_1.csv", "trace_adaptive_0.csv",
        "trace_adaptive_1.csv", "w.bin"};
    char path[1400];
    for (unsigned i = 0; i < sizeof files / sizeof files[0]; ++i) {
        snprintf(path, sizeof path, "%s/%s", dir, files[i]);
        CU_ASSERT(access(path, R_OK) == 0);
    }
    snprintf(path, sizeof path, "%s/summary.csv", dir);
    FILE *f = fopen(path, "r");
    CU_ASSERT_FATAL(f != NULL);
    char header[512];
    CU_ASSERT(fgets(header, sizeof header, f) != NULL);
    CU_ASSERT_STRING_EQUAL(header, "condition,run,seed,iterations,us_episodes,us_width_mean,us_width_std,us_frac,"
                                   "us_frac_first,us_frac_last,outside_frac,coverage,spill,anticipations,"
                                   "first_anticipation,rim_coverage\n");
    int rows = 0;
    while (fgets(header, sizeof header, f))
        ++rows;
    fclose(f);
    CU_ASSERT_EQUAL(rows, 4);
    /* The effective config reads back; a second run from it gives the same summary. */
    uint32_t h1 = file_hash(path);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --config %s/config.yaml --out %s/again", dp_test_bin(),
             dir, dir);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 0);
    snprintf(path, sizeof path, "%s/again/summary.csv", dir);
    CU_ASSERT_EQUAL(file_hash(path), h1);
    /* The saved weights load; a file of another config is refused with exit 2. */
    snprintf(cmd, sizeof cmd,
             "%s/paint_sim --quiet --no-render --runs 1 --iterations 100 --load-weights %s/w.bin --out %s/cont",
             dp_test_bin(), dir, dir);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 0);
    FILE *y = fopen(other, "w");
    CU_ASSERT_FATAL(y != NULL);
    fputs("cerebellum:\n  replicas: 4\n", y);
    fclose(y);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --config %s --load-weights %s/w.bin --out %s/x",
             dp_test_bin(), other, dir, dir);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 2);
    CU_ASSERT(strstr(line, "w.bin") != NULL);
    remove(other);
    /* A dead run's temporary (its pid gone) is removed by the next run; a live process's is kept. */
    char stale[1400], live[1400];
    snprintf(stale, sizeof stale, "%s/summary.csv.tmp.2147483646", dir);
    snprintf(live, sizeof live, "%s/summary.csv.tmp.%ld", dir, (long)getpid());
    FILE *tf = fopen(stale, "w"), *lf = fopen(live, "w");
    CU_ASSERT_FATAL(tf != NULL && lf != NULL);
    fclose(tf);
    fclose(lf);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --runs 1 --iterations 50 --out %s", dp_test_bin(), dir);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 0);
    CU_ASSERT(access(stale, F_OK) != 0);
    CU_ASSERT(access(live, F_OK) == 0);
    remove(live);
    /* No temporary is left behind. */
    snprintf(cmd, sizeof cmd, "ls %s | grep -q tmp", dir);
    CU_ASSERT_NOT_EQUAL(system(cmd), 0);
}

/* The closed loop with its pictures: a 3000-iteration run of each condition, rendered; then re-rendered
 * from the saved traces, byte for byte. */
static void test_paint_sim_pictures(void)
{
    char cmd[4096], line[512], dir[1100];
    dp_test_tmppath(dir, sizeof dir, "pic");
    snprintf(cmd, sizeof cmd, "rm -rf %s && %s/paint_sim --quiet --runs 1 --out %s", dir, dp_test_bin(), dir);
    CU_ASSERT_EQUAL_FATAL(sh(cmd, line, sizeof line), 0);
    const char *pngs[] = {"paint_reactive_0.png", "paint_adaptive_0.png", "fig_trace.png", "fig_feedback.png",
                          "fig_weights.png"};
    char path[1400];
    for (unsigned i = 0; i < sizeof pngs / sizeof pngs[0]; ++i) {
        snprintf(path, sizeof path, "%s/%s", dir, pngs[i]);
        FILE *f = fopen(path, "rb");
        CU_ASSERT_PTR_NOT_NULL_FATAL(f);
        unsigned char sig[8] = {0};
        CU_ASSERT_EQUAL(fread(sig, 1, 8, f), 8u);
        fclose(f);
        CU_ASSERT(memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0);
    }
    snprintf(path, sizeof path, "%s/trace_adaptive_0.csv", dir);
    dp_trace_t t = {0};
    dp_error_t err;
    CU_ASSERT_EQUAL_FATAL(dp_trace_read_csv(&t, path, &err), 0);
    CU_ASSERT_EQUAL(t.n, 3000u);
    dp_trace_free(&t);
    snprintf(cmd, sizeof cmd, "%s/render_trace --out %s/again %s/trace_reactive_0.csv %s/trace_adaptive_0.csv",
             dp_test_bin(), dir, dir, dir);
    CU_ASSERT_EQUAL_FATAL(sh(cmd, line, sizeof line), 0);
    for (unsigned i = 0; i < 4; ++i) {
        char again[1500];
        snprintf(path, sizeof path, "%s/%s", dir, pngs[i]);
        snprintf(again, sizeof again, "%s/again/%s", dir, pngs[i]);
        CU_ASSERT_EQUAL(file_hash(path), file_hash(again));
    }
}

/*
 * A streamed run (no trace kept, the CSV written as it goes) gives the same file as a kept trace
 * written whole, and its on-the-fly metrics equal dp_metrics_compute's, field for field, bit for bit.
 * With the switch config, so that both shapes' rasters are used.
 */
static void test_streamed_run_equals_kept(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.iterations = 900;
    for (int sw = 0; sw < 2; ++sw) {
        if (sw) {
            cfg.has_switch = true;
            cfg.switch_at = 300;
            cfg.switch_shape = cfg.shape;
            cfg.switch_shape.type = DP_SHAPE_CIRCLE;
            cfg.switch_shape.center[0] = 0.02;
            cfg.switch_shape.center[1] = -0.03;
            cfg.switch_shape.size = 0.09;
        }
        char dir[400];
        dp_test_tmpsub(dir, sizeof dir, "stream");
        char streamed[600], whole[600];
        dp_error_t err;
        snprintf(streamed, sizeof streamed, "%s/streamed.csv", dir);
        snprintf(whole, sizeof whole, "%s/whole.csv", dir);
        dp_run_opts_t o;
        dp_run_opts_default(&o);
        o.keep_trace = 0;
        o.trace_path = streamed;
        dp_run_t *a = dp_run_create_ex(&cfg, DP_COND_ADAPTIVE, 11, &o, &err);
        dp_run_t *b = dp_run_create(&cfg, DP_COND_ADAPTIVE, 11, &err);
        CU_ASSERT_FATAL(a != NULL && b != NULL);
        dp_metrics_t ma, mb, mc;
        CU_ASSERT_EQUAL(dp_run_metrics(a, &ma), -1); /* not over yet */
        dp_run_execute(a, NULL, NULL);
        dp_run_execute(b, NULL, NULL);
        CU_ASSERT_EQUAL(dp_run_trace(a)->n, 0u);
        CU_ASSERT_EQUAL(dp_run_trace(b)->n, 900u);
        char tmpname[700];
        snprintf(tmpname, sizeof tmpname, "%s/streamed.csv.tmp.%ld", dir, (long)getpid());
        CU_ASSERT(access(tmpname, F_OK) == 0);  /* the rows are in the temporary, */
        CU_ASSERT(access(streamed, F_OK) != 0); /* the file appears only at the end */
        CU_ASSERT_EQUAL(dp_run_finish(a), 0);
        CU_ASSERT(access(tmpname, F_OK) != 0);
        CU_ASSERT_EQUAL(dp_trace_write_csv(dp_run_trace(b), whole), 0);
        CU_ASSERT(dp_test_files_equal(streamed, whole));
        CU_ASSERT_EQUAL(dp_run_metrics(a, &ma), 0);
        CU_ASSERT_EQUAL(dp_run_metrics(b, &mb), 0);
        CU_ASSERT_EQUAL(metrics_of(dp_run_trace(b), &cfg, &mc), 0);
        CU_ASSERT(memcmp(&ma, &mc, sizeof ma) == 0);
        CU_ASSERT(memcmp(&mb, &mc, sizeof mb) == 0);
        printf("\n    %s: coverage %.4f spill %.4f, streamed file = whole file", sw ? "switch" : "square", mc.coverage,
               mc.spill);
        dp_run_destroy(a);
        dp_run_destroy(b);
        /* destroyed before dp_run_finish: the temporary goes, no file appears */
        char cut[600];
        snprintf(cut, sizeof cut, "%s/cut.csv", dir);
        o.trace_path = cut;
        a = dp_run_create_ex(&cfg, DP_COND_REACTIVE, 3, &o, &err);
        CU_ASSERT_FATAL(a != NULL);
        for (int k = 0; k < 50; ++k)
            dp_run_step(a);
        dp_run_destroy(a);
        CU_ASSERT(access(cut, F_OK) != 0);
        remove(streamed);
        remove(whole);
        CU_ASSERT_EQUAL(rmdir(dir), 0); /* nothing else was left in the folder */
    }
}

/* A controller backend in the same process, built as a board builds its controller: config and state image in, state
 * back. */
typedef struct {
    dp_ctrl_t ctrl;
    dp_cereb_storage_t mem;
    uint8_t image[4096];
    long steps, fail_at; /* fail_at >= 0: the step with that index fails */
    int homes;
} loop_backend_t;

static int loop_start(void *ctx, const dp_ctrl_t *c, dp_error_t *err)
{
    loop_backend_t *b = ctx;
    const size_t len = dp_cereb_save(&c->cereb, b->image, sizeof b->image);
    if (dp_ctrl_init(&b->ctrl, &c->cereb.cfg, dp_cereb_storage_mem(&b->mem), &c->reactive.cfg, c->adaptive) != DP_OK ||
        dp_cereb_load(&b->ctrl.cereb, b->image, len) != DP_OK) {
        return dp_error_set(err, "loop: start refused");
    }
    return 0;
}

static int loop_step(void *ctx, const dp_ctrl_in_t *in, const int32_t *home, dp_ctrl_out_t *out, dp_error_t *err)
{
    loop_backend_t *b = ctx;
    if (b->steps == b->fail_at) {
        return dp_error_set(err, "loop: step %ld failed on purpose", b->steps);
    }
    if (home) {
        (void)dp_reactive_set_home(&b->ctrl.reactive, home);
        ++b->homes;
    }
    dp_ctrl_step(&b->ctrl, in, out);
    ++b->steps;
    return 0;
}

static int loop_finish(void *ctx, dp_ctrl_t *c, dp_error_t *err)
{
    loop_backend_t *b = ctx;
    const size_t len = dp_cereb_save(&b->ctrl.cereb, b->image, sizeof b->image);
    if (dp_cereb_load(&c->cereb, b->image, len) != DP_OK) {
        return dp_error_set(err, "loop: finish refused");
    }
    return 0;
}

/* The experiment's controller seam: a backend's commands make the same run; its failure stops the run cleanly. */
static void test_backend_seam(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.iterations = 700;
    cfg.has_switch = true; /* the home moves: the backend is told */
    cfg.switch_at = 300;
    cfg.switch_shape = cfg.shape;
    static loop_backend_t lb;
    memset(&lb, 0, sizeof lb);
    lb.fail_at = -1;
    const dp_ctrl_backend_t be = {&lb, loop_start, loop_step, loop_finish};
    dp_run_opts_t o;
    dp_run_opts_default(&o);
    dp_error_t err;
    dp_run_t *a = dp_run_create(&cfg, DP_COND_ADAPTIVE, 5, &err);
    o.backend = &be;
    dp_run_t *b = dp_run_create_ex(&cfg, DP_COND_ADAPTIVE, 5, &o, &err);
    CU_ASSERT_FATAL(a && b);
    dp_run_execute(a, NULL, NULL);
    dp_run_execute(b, NULL, NULL);
    CU_ASSERT_PTR_NULL(dp_run_error(b));
    CU_ASSERT_EQUAL(lb.steps, 700);
    CU_ASSERT_EQUAL(lb.homes, 1);
    const dp_trace_t *ta = dp_run_trace(a), *tb = dp_run_trace(b);
    CU_ASSERT_EQUAL_FATAL(ta->n, tb->n);
    CU_ASSERT_EQUAL(memcmp(ta->rows, tb->rows, ta->n * sizeof *ta->rows), 0);
    /* The learned state the run keeps is the backend's: the same bytes as the in-process run's. */
    uint8_t sa[4096], sb[4096];
    const size_t na = dp_run_save_cereb(a, sa, sizeof sa), nb = dp_run_save_cereb(b, sb, sizeof sb);
    CU_ASSERT(na > 0 && na == nb && memcmp(sa, sb, na) == 0);
    dp_run_destroy(a);
    dp_run_destroy(b);

    memset(&lb, 0, sizeof lb);
    lb.fail_at = 50;
    b = dp_run_create_ex(&cfg, DP_COND_ADAPTIVE, 5, &o, &err);
    CU_ASSERT_FATAL(b != NULL);
    int rc = 0;
    long k = 0;
    while ((rc = dp_run_step(b)) == 0)
        ++k;
    CU_ASSERT_EQUAL(rc, -1);
    CU_ASSERT_EQUAL(k, 50);
    CU_ASSERT_EQUAL(dp_run_step(b), -1); /* it stays stopped */
    CU_ASSERT_PTR_NOT_NULL_FATAL(dp_run_error(b));
    CU_ASSERT_STRING_EQUAL(dp_run_error(b)->message, "loop: step 50 failed on purpose");
    CU_ASSERT_STRING_EQUAL(dp_run_error(b)->file, "");
    dp_metrics_t m;
    CU_ASSERT_EQUAL(dp_run_metrics(b, &m), -1);
    dp_run_destroy(b);
}

/* paint_sim --hil: a target that is none of the three kinds, and a config the boards cannot run. */
static void test_paint_sim_hil_refusals(void)
{
    char cmd[4096], line[512], never[1100];
    dp_test_tmppath(never, sizeof never, "never_hil");
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --out %s --hil qemu:z80", dp_test_bin(), never);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 1);
    CU_ASSERT(strstr(line, "qemu:z80: not one of qemu:m4, qemu:m0, qemu:rv32") != NULL);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --out %s --hil /nonexistent/tty", dp_test_bin(), never);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 1);
    CU_ASSERT(strncmp(line, "paint_sim: --hil /nonexistent/tty: ", 35) == 0);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --out %s --hil /dev/null", dp_test_bin(), never);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 1);
    CU_ASSERT(strstr(line, "not a serial port") != NULL);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --out %s --hil qemu:m4 --baud x", dp_test_bin(), never);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 2);
    char ctx[1100];
    dp_test_tmppath(ctx, sizeof ctx, "context.yaml");
    FILE *f = fopen(ctx, "w");
    CU_ASSERT_FATAL(f != NULL);
    fputs("context:\n  enabled: true\n", f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --out %s --hil qemu:m4 --config %s", dp_test_bin(),
             never, ctx);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 2);
    CU_ASSERT(strstr(line, "no contextual layer") != NULL);
    printf("\n    %s", line);
    struct stat st;
    CU_ASSERT(stat(never, &st) != 0); /* nothing was created */
    remove(ctx);
}

/* --jobs 1, 2 and 3 write the same bytes; --trace none writes no trace and the same summary. */
static void test_paint_sim_jobs(void)
{
    char dir[400];
    dp_test_tmpsub(dir, sizeof dir, "jobs");
    char cmd[2048], line[512];
    for (int j = 1; j <= 3; ++j) {
        snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --runs 3 --iterations 600 --jobs %d --out %s/j%d",
                 dp_test_bin(), j, dir, j);
        CU_ASSERT_EQUAL_FATAL(sh(cmd, line, sizeof line), 0);
    }
    const char *files[] = {"summary.csv",          "config.yaml",          "trace_reactive_0.csv",
                           "trace_reactive_2.csv", "trace_adaptive_0.csv", "trace_adaptive_2.csv"};
    for (unsigned i = 0; i < sizeof files / sizeof files[0]; ++i)
        for (int j = 2; j <= 3; ++j) {
            char a[700], b[700];
            snprintf(a, sizeof a, "%s/j1/%s", dir, files[i]);
            snprintf(b, sizeof b, "%s/j%d/%s", dir, j, files[i]);
            CU_ASSERT(dp_test_files_equal(a, b));
        }
    snprintf(cmd, sizeof cmd, "%s/paint_sim --quiet --no-render --runs 3 --iterations 600 --trace none --out %s/none",
             dp_test_bin(), dir);
    CU_ASSERT_EQUAL_FATAL(sh(cmd, line, sizeof line), 0);
    char a[700], b[700];
    snprintf(a, sizeof a, "%s/j1/summary.csv", dir);
    snprintf(b, sizeof b, "%s/none/summary.csv", dir);
    CU_ASSERT(dp_test_files_equal(a, b));
    snprintf(cmd, sizeof cmd, "ls %s/none | grep -q trace_", dir);
    CU_ASSERT_NOT_EQUAL(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --jobs 0 --out %s/x", dp_test_bin(), dir);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 2);
    snprintf(cmd, sizeof cmd, "%s/paint_sim --trace xml --out %s/x", dp_test_bin(), dir);
    CU_ASSERT_EQUAL(sh(cmd, line, sizeof line), 2);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CU_ASSERT_EQUAL(system(cmd), 0);
}

/* SIGINT in the middle of the runs: every job stops, exit 130, no temporary and no partial file left. */
static void test_paint_sim_interrupted(void)
{
    char dir[400];
    dp_test_tmpsub(dir, sizeof dir, "int");
    char cmd[2048], line[512];
    /* the shell waits until the first temporaries exist, then interrupts */
    snprintf(cmd, sizeof cmd,
             "%s/paint_sim --quiet --no-render --runs 4 --iterations 400000 --jobs 2 --out %s/o & p=$!; "
             "i=0; until ls %s/o 2>/dev/null | grep -q tmp || [ $i -gt 300 ]; do sleep 0.1; i=$((i+1)); done; "
             "sleep 0.5; kill -INT $p; wait $p",
             dp_test_bin(), dir, dir);
    int rc = sh(cmd, line, sizeof line);
    CU_ASSERT_EQUAL(rc, 130);
    CU_ASSERT(strstr(line, "interrupted by signal") != NULL);
    snprintf(cmd, sizeof cmd, "ls -A %s/o | grep -q .", dir);
    CU_ASSERT_NOT_EQUAL(system(cmd), 0); /* nothing: no run had finished, nothing else is written */
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CU_ASSERT_EQUAL(system(cmd), 0);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("experiment", NULL, NULL);
    CU_add_test(s, "metrics: feedback, thirds, anticipations", test_metrics_feedback);
    CU_add_test(s, "metrics: coverage and spill", test_metrics_coverage);
    CU_add_test(s, "metrics: rim_coverage", test_metrics_rim);
    CU_add_test(s, "metrics: the rim's cells by blocks equal the cell-by-cell test, five shapes",
                test_metrics_rim_cells);
    CU_add_test(s, "directional feedback runs on every shipped config", test_directional_runs);
    CU_add_test(s, "closed loop: golden hash, identical runs", test_closed_loop_determinism);
    CU_add_test(s, "controller backend seam: same run, clean stop on failure", test_backend_seam);
    CU_add_test(s, "paint_sim --hil: bad targets refused with one line", test_paint_sim_hil_refusals);
    CU_add_test(s, "reactive and adaptive share the seed", test_conditions_share_seed);
    CU_add_test(s, "adaptive runs learn without saturating, and extinguish once the teacher stops",
                test_adaptive_learns);
    CU_add_test(s, "configs that cannot run are refused", test_bad_configs);
    CU_add_test(s, "paint_sim: bad usage exits 2 with one line", test_paint_sim_bad_usage);
    CU_add_test(s, "paint_sim: unwritable output folder", test_paint_sim_unwritable);
    CU_add_test(s, "paint_sim: outputs, config round trip, weights", test_paint_sim_outputs);
    CU_add_test(s, "paint_sim: pictures of a 3000-iteration run, re-rendered identically", test_paint_sim_pictures);
    CU_add_test(s, "streamed run: same file and metrics as a kept trace", test_streamed_run_equals_kept);
    CU_add_test(s, "paint_sim: --jobs 1, 2, 3 give the same bytes; --trace none", test_paint_sim_jobs);
    CU_add_test(s, "paint_sim: SIGINT stops every job, no partial file", test_paint_sim_interrupted);
    return dp_cu_run();
}
