/* Tests of the config module: defaults, the shipped YAML files, exact round trip, and every kind of bad input. */
#include "dacpaint/config.h"

#include "support/cu_run.h"
#include "support/skip.h"
#include "support/tmpdir.h"

#include <CUnit/CUnit.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- helpers ---- */

static const char *first_diff;

/* Bitwise, field by field: "identical" means the same doubles, not merely equal ones. */
static bool shape_same(const dp_shape_def_t *a, const dp_shape_def_t *b)
{
    return a->type == b->type && memcmp(a->center, b->center, sizeof a->center) == 0 &&
           memcmp(&a->size, &b->size, sizeof a->size) == 0 && a->n_vertices == b->n_vertices &&
           memcmp(a->vertices, b->vertices, sizeof a->vertices) == 0;
}

static bool cfg_same(const dp_config_t *a, const dp_config_t *b)
{
#define SAME(f)                                                                                                        \
    if (memcmp(&a->f, &b->f, sizeof a->f) != 0) {                                                                      \
        first_diff = #f;                                                                                               \
        return false;                                                                                                  \
    }
    SAME(iterations) SAME(runs) SAME(seed) SAME(run_reactive) SAME(run_adaptive) SAME(period);
    SAME(has_switch) SAME(switch_at);
    if (!shape_same(&a->switch_shape, &b->switch_shape)) {
        first_diff = "switch_shape";
        return false;
    }
    SAME(ws_origin) SAME(ws_size) SAME(home);
    if (!shape_same(&a->shape, &b->shape)) {
        first_diff = "shape";
        return false;
    }
    SAME(thresholds) SAME(replicas) SAME(tau_decay) SAME(tau_rise) SAME(eta) SAME(k_noi) SAME(delta);
    SAME(weight_limit) SAME(epsilon) SAME(explore_distance) SAME(explore_scale) SAME(move_time);
    SAME(delay_on) SAME(delay_off) SAME(intensity) SAME(miss_prob) SAME(has_stop) SAME(stop_at);
    SAME(links) SAME(masses) SAME(physics_rate) SAME(kp) SAME(position_noise) SAME(render_size);
#undef SAME
    first_diff = NULL;
    return true;
}

#define ASSERT_CFG_SAME(a, b)                                                                                          \
    do {                                                                                                               \
        bool same_ = cfg_same((a), (b));                                                                               \
        if (!same_)                                                                                                    \
            fprintf(stderr, "\n  configs differ in %s (line %d)\n", first_diff, __LINE__);                             \
        CU_ASSERT(same_);                                                                                              \
    } while (0)

static int load_text(dp_config_t *cfg, const char *yaml, dp_error_t *err)
{
    return dp_config_load_string(cfg, yaml, strlen(yaml), "t.yaml", err);
}

/* Loads yaml on top of the defaults and asserts success. */
static dp_config_t load_ok_at(const char *yaml, int line)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_error_t err;
    int rc = load_text(&cfg, yaml, &err);
    if (rc != 0)
        fprintf(stderr, "\n  line %d: unexpected error %s:%lu:%lu: %s\n", line, err.file, err.line, err.column,
                err.message);
    CU_ASSERT_EQUAL(rc, 0);
    return cfg;
}
#define LOAD_OK(yaml) load_ok_at((yaml), __LINE__)

/* Loads yaml on top of the defaults; asserts the error, its place and a fragment of its message, and an untouched cfg.
 */
static void expect_error_at(const char *yaml, unsigned long line, unsigned long column, const char *fragment,
                            int src_line)
{
    dp_config_t cfg, before;
    dp_config_default(&cfg);
    before = cfg;
    dp_error_t err;
    int rc = load_text(&cfg, yaml, &err);
    bool ok = rc == -1 && err.line == line && err.column == column && strstr(err.message, fragment) != NULL &&
              strcmp(err.file, "t.yaml") == 0;
    if (!ok)
        fprintf(stderr, "\n  line %d: wanted %lu:%lu '%s', got rc %d %s:%lu:%lu: %s\n", src_line, line, column,
                fragment, rc, err.file, err.line, err.column, err.message);
    CU_ASSERT(ok);
    ASSERT_CFG_SAME(&cfg, &before);
}
#define EXPECT_ERROR(yaml, line, column, fragment) expect_error_at((yaml), (line), (column), (fragment), __LINE__)

/* dp_config_write into memory. */
static char *write_text(const dp_config_t *cfg, size_t *len)
{
    char *buf = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    CU_ASSERT_EQUAL(dp_config_write(cfg, f), 0);
    fclose(f);
    if (len)
        *len = n;
    return buf;
}

static void assert_round_trip_at(const dp_config_t *cfg, int line)
{
    size_t n = 0;
    char *text = write_text(cfg, &n);
    dp_config_t back;
    dp_config_default(&back);
    dp_error_t err;
    int rc = dp_config_load_string(&back, text, n, "written.yaml", &err);
    if (rc != 0)
        fprintf(stderr, "\n  line %d: written config does not load: %lu:%lu: %s\n%s", line, err.line, err.column,
                err.message, text);
    CU_ASSERT_EQUAL(rc, 0);
    bool same = cfg_same(cfg, &back);
    if (!same)
        fprintf(stderr, "\n  line %d: round trip differs in %s\n", line, first_diff);
    CU_ASSERT(same);
    /* Written twice, the same bytes. */
    size_t n2 = 0;
    char *again = write_text(&back, &n2);
    CU_ASSERT(n == n2 && memcmp(text, again, n) == 0);
    free(again);
    free(text);
}
#define ASSERT_ROUND_TRIP(cfg) assert_round_trip_at((cfg), __LINE__)

static bool close_rel(double a, double b, double tol)
{
    return fabs(a - b) <= tol * fabs(b);
}

/* ---- defaults and shipped files ---- */

static void test_defaults(void)
{
    dp_config_t c;
    memset(&c, 0xA5, sizeof c);
    dp_config_default(&c);
    CU_ASSERT_EQUAL(c.iterations, 3000);
    CU_ASSERT_EQUAL(c.runs, 10);
    CU_ASSERT_EQUAL(c.seed, 1);
    CU_ASSERT(c.run_reactive && c.run_adaptive);
    CU_ASSERT_EQUAL(c.period, 0.02);
    CU_ASSERT(!c.has_switch);
    CU_ASSERT(!c.has_stop);
    CU_ASSERT(c.ws_origin[0] == 0.235 && c.ws_origin[1] == 0.0);
    CU_ASSERT(c.ws_size[0] == 0.15 && c.ws_size[1] == 0.30);
    CU_ASSERT(c.home[0] == 0.0 && c.home[1] == 0.0);
    CU_ASSERT(c.shape.type == DP_SHAPE_SQUARE && c.shape.size == 0.10 && c.shape.center[0] == 0.0 &&
              c.shape.center[1] == 0.0 && c.shape.n_vertices == 0);
    const double th[5] = {0.005, 0.010, 0.015, 0.020, 0.025};
    CU_ASSERT(memcmp(c.thresholds, th, sizeof th) == 0);
    CU_ASSERT_EQUAL(c.replicas, 10);
    /* Log-spaced from 0.05 to 1.0 s: exact ends, a constant ratio between neighbours. */
    CU_ASSERT_EQUAL(c.tau_decay[0], 0.05);
    CU_ASSERT_EQUAL(c.tau_decay[9], 1.0);
    double q = pow(1.0 / 0.05, 1.0 / 9.0);
    for (int j = 1; j < 10; j++)
        CU_ASSERT(close_rel(c.tau_decay[j] / c.tau_decay[j - 1], q, 1e-12));
    for (int j = 0; j < 10; j++)
        CU_ASSERT_EQUAL(c.tau_rise[j], 0.2 * c.tau_decay[j]);
    for (int j = 10; j < DP_CONFIG_MAX_REPLICAS; j++)
        CU_ASSERT(c.tau_decay[j] == 0.0 && c.tau_rise[j] == 0.0);
    CU_ASSERT(c.eta == 0.002 && c.k_noi == 0.3 && c.delta == 0.3 && c.weight_limit == 1.0);
    CU_ASSERT(c.epsilon == 0.1 && c.explore_distance[0] == 0.3 && c.explore_distance[1] == 0.1);
    CU_ASSERT(c.explore_scale == 0.1 && c.move_time == 0.5);
    CU_ASSERT(c.delay_on[0] == 0.30 && c.delay_on[1] == 0.08 && c.delay_off[0] == 0.20 && c.delay_off[1] == 0.05);
    CU_ASSERT(c.intensity[0] == 0.9 && c.intensity[1] == 0.05 && c.miss_prob == 0.0);
    CU_ASSERT(c.links[0] == 0.152 && c.links[1] == 0.141 && c.links[2] == 0.0625);
    CU_ASSERT(c.masses[0] == 1.10 && c.masses[1] == 0.90 && c.masses[2] == 0.29);
    CU_ASSERT(c.physics_rate == 500.0 && c.kp == 20.0 && c.position_noise == 0.0005);
    CU_ASSERT(c.render_size[0] == 1200 && c.render_size[1] == 600);
    dp_error_t err;
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), 0);
    /* The same bytes every time, whatever was in the struct before. */
    dp_config_t d;
    memset(&d, 0x3C, sizeof d);
    dp_config_default(&d);
    CU_ASSERT(memcmp(&c, &d, sizeof c) == 0);
}

/* A config differing from the defaults in every key (switch and stop excepted: a file cannot unset them). */
static const char every_key_yaml[] = "experiment:\n"
                                     "  iterations: 2000\n"
                                     "  runs: 3\n"
                                     "  seed: 4294967295\n"
                                     "  conditions: [adaptive]\n"
                                     "  period: 0.01\n"
                                     "workspace:\n"
                                     "  origin: [0.24, 0.01]\n"
                                     "  size: [0.14, 0.28]\n"
                                     "  home: [0.01, -0.02]\n"
                                     "shape:\n"
                                     "  vertices: [[-0.04, -0.04], [0.04, -0.04], [0.0, 0.05]]\n" /* before its type */
                                     "  type: polygon\n"
                                     "cerebellum:\n"
                                     "  tau_decay: [0.04, 0.8]\n" /* before replicas */
                                     "  thresholds: [0.004, 0.008, 0.012, 0.016, 0.03]\n"
                                     "  tau_rise_ratio: 0.25\n"
                                     "  replicas: 8\n"
                                     "  eta: 0.003\n"
                                     "  k_noi: 0.25\n"
                                     "  delta: 0.25\n"
                                     "  weight_limit: 2.0\n"
                                     "reactive:\n"
                                     "  epsilon: 0.15\n"
                                     "  explore_distance: [0.4, 0.15]\n"
                                     "  explore_scale: 0.08\n"
                                     "  move_time: 0.4\n"
                                     "teacher:\n"
                                     "  delay_on: [0.25, 0.07]\n"
                                     "  delay_off: [0.15, 0.04]\n"
                                     "  intensity: [0.8, 0.1]\n"
                                     "  miss_prob: 0.05\n"
                                     "arm:\n"
                                     "  links: [0.15, 0.14, 0.06]\n"
                                     "  masses: [1.0, 0.8, 0.3]\n"
                                     "  physics_rate: 1000\n"
                                     "  kp: 25\n"
                                     "sensing:\n"
                                     "  position_noise: 0.001\n"
                                     "render:\n"
                                     "  size: [800, 400]\n";

static void test_default_yaml(void)
{
    dp_config_t def, c;
    dp_config_default(&def);
    dp_config_default(&c);
    dp_error_t err;
    int rc = dp_config_load_file(&c, "configs/default.yaml", &err);
    if (rc)
        fprintf(stderr, "\n  %s:%lu:%lu: %s\n", err.file, err.line, err.column, err.message);
    CU_ASSERT_EQUAL_FATAL(rc, 0);
    ASSERT_CFG_SAME(&c, &def);
    /* Written out in full: loaded over a config that differs in every key, it still gives the defaults. */
    dp_config_t other = LOAD_OK(every_key_yaml);
    CU_ASSERT(!cfg_same(&other, &def));
    CU_ASSERT_EQUAL_FATAL(dp_config_load_file(&other, "configs/default.yaml", &err), 0);
    ASSERT_CFG_SAME(&other, &def);
}

static dp_config_t load_file_ok(const char *path)
{
    dp_config_t c;
    dp_config_default(&c);
    dp_error_t err;
    int rc = dp_config_load_file(&c, path, &err);
    if (rc)
        fprintf(stderr, "\n  %s:%lu:%lu: %s\n", err.file, err.line, err.column, err.message);
    CU_ASSERT_EQUAL(rc, 0);
    return c;
}

static void test_shipped_configs(void)
{
    dp_config_t s = load_file_ok("configs/switch.yaml");
    CU_ASSERT(s.shape.type == DP_SHAPE_CIRCLE && s.shape.size == 0.10);
    CU_ASSERT(s.has_switch && s.switch_at == 325 && s.iterations >= 325);
    CU_ASSERT(s.switch_shape.type == DP_SHAPE_SQUARE && s.switch_shape.size == 0.09);
    /* Another place: the two shapes' boxes do not overlap. */
    double gap_y = (s.switch_shape.center[1] - 0.5 * s.switch_shape.size) - (s.shape.center[1] + 0.5 * s.shape.size);
    CU_ASSERT(gap_y > 0.0);

    dp_config_t e = load_file_ok("configs/extinction.yaml");
    CU_ASSERT(!e.run_reactive && e.run_adaptive);
    CU_ASSERT(e.has_stop && e.stop_at == 1500 && e.iterations == 3000);

    dp_config_t c = load_file_ok("configs/concave.yaml");
    CU_ASSERT(c.shape.type == DP_SHAPE_POLYGON && c.runs == 10 && c.run_reactive && c.run_adaptive);
    /* Concave: the cross products of consecutive edges change sign. */
    int pos = 0, neg = 0;
    double twice_area = 0.0;
    size_t n = c.shape.n_vertices;
    CU_ASSERT_FATAL(n >= 4);
    for (size_t i = 0; i < n; i++) {
        const double *a = c.shape.vertices[i], *b = c.shape.vertices[(i + 1) % n], *d = c.shape.vertices[(i + 2) % n];
        double cr = (b[0] - a[0]) * (d[1] - b[1]) - (b[1] - a[1]) * (d[0] - b[0]);
        pos += cr > 0.0;
        neg += cr < 0.0;
        twice_area += a[0] * b[1] - b[0] * a[1];
    }
    CU_ASSERT(pos > 0 && neg > 0);
    CU_ASSERT(fabs(0.5 * fabs(twice_area) - 0.0124) < 1e-12);
}

static void test_every_key(void)
{
    dp_config_t c = LOAD_OK(every_key_yaml);
    CU_ASSERT(c.iterations == 2000 && c.runs == 3 && c.seed == 4294967295UL);
    CU_ASSERT(!c.run_reactive && c.run_adaptive && c.period == 0.01);
    CU_ASSERT(c.ws_origin[0] == 0.24 && c.ws_origin[1] == 0.01 && c.ws_size[0] == 0.14 && c.ws_size[1] == 0.28);
    CU_ASSERT(c.home[0] == 0.01 && c.home[1] == -0.02);
    CU_ASSERT(c.shape.type == DP_SHAPE_POLYGON && c.shape.n_vertices == 3);
    CU_ASSERT(c.shape.vertices[0][0] == -0.04 && c.shape.vertices[2][1] == 0.05);
    CU_ASSERT(c.thresholds[0] == 0.004 && c.thresholds[4] == 0.03);
    CU_ASSERT_EQUAL(c.replicas, 8);
    CU_ASSERT(c.tau_decay[0] == 0.04 && c.tau_decay[7] == 0.8);
    double q = pow(0.8 / 0.04, 1.0 / 7.0);
    for (int j = 1; j < 8; j++)
        CU_ASSERT(close_rel(c.tau_decay[j] / c.tau_decay[j - 1], q, 1e-12));
    for (int j = 0; j < 8; j++)
        CU_ASSERT_EQUAL(c.tau_rise[j], 0.25 * c.tau_decay[j]);
    for (int j = 8; j < DP_CONFIG_MAX_REPLICAS; j++)
        CU_ASSERT(c.tau_decay[j] == 0.0 && c.tau_rise[j] == 0.0);
    CU_ASSERT(c.eta == 0.003 && c.k_noi == 0.25 && c.delta == 0.25 && c.weight_limit == 2.0);
    CU_ASSERT(c.epsilon == 0.15 && c.explore_distance[0] == 0.4 && c.explore_distance[1] == 0.15);
    CU_ASSERT(c.explore_scale == 0.08 && c.move_time == 0.4);
    CU_ASSERT(c.delay_on[0] == 0.25 && c.delay_on[1] == 0.07 && c.delay_off[0] == 0.15 && c.delay_off[1] == 0.04);
    CU_ASSERT(c.intensity[0] == 0.8 && c.intensity[1] == 0.1 && c.miss_prob == 0.05);
    CU_ASSERT(c.links[0] == 0.15 && c.links[2] == 0.06 && c.masses[0] == 1.0 && c.masses[2] == 0.3);
    CU_ASSERT(c.physics_rate == 1000.0 && c.kp == 25.0 && c.position_noise == 0.001);
    CU_ASSERT(c.render_size[0] == 800 && c.render_size[1] == 400);

    /* The optional parts, and a shape whose type comes last. */
    dp_config_t s = LOAD_OK("experiment:\n"
                            "  switch:\n"
                            "    shape: {size: 0.05, center: [0.01, -0.02], type: circle}\n"
                            "    at: 700\n"
                            "teacher: {stop_at: 1800}\n");
    CU_ASSERT(s.has_switch && s.switch_at == 700 && s.switch_shape.type == DP_SHAPE_CIRCLE);
    CU_ASSERT(s.switch_shape.size == 0.05 && s.switch_shape.center[0] == 0.01 && s.switch_shape.center[1] == -0.02);
    CU_ASSERT(s.has_stop && s.stop_at == 1800);
    /* Keys not given keep what was there: a square only resized keeps its centre. */
    dp_config_t r = LOAD_OK("shape: {size: 0.04}\n");
    CU_ASSERT(r.shape.type == DP_SHAPE_SQUARE && r.shape.size == 0.04 && r.shape.center[0] == 0.0);
    /* Quoted keys and quoted names are plain strings to YAML. */
    dp_config_t qk = LOAD_OK("\"experiment\": {'conditions': [\"reactive\"]}\n");
    CU_ASSERT(qk.run_reactive && !qk.run_adaptive);
}

static void test_round_trip(void)
{
    dp_config_t d;
    dp_config_default(&d);
    ASSERT_ROUND_TRIP(&d);
    dp_config_t every = LOAD_OK(every_key_yaml);
    ASSERT_ROUND_TRIP(&every);
    dp_config_t files[3];
    files[0] = load_file_ok("configs/switch.yaml");
    files[1] = load_file_ok("configs/extinction.yaml");
    files[2] = load_file_ok("configs/concave.yaml");
    for (int i = 0; i < 3; i++)
        ASSERT_ROUND_TRIP(&files[i]);
    /* replicas 2: the written pair is the two values, not a range, even when decreasing. */
    dp_config_t two = LOAD_OK("cerebellum: {replicas: 2, tau_decay: [1.0, 0.05], tau_rise: [0.3, 0.01]}\n");
    CU_ASSERT(two.tau_decay[0] == 1.0 && two.tau_decay[1] == 0.05 && two.tau_rise[1] == 0.01);
    ASSERT_ROUND_TRIP(&two);
    dp_config_t one = LOAD_OK("cerebellum: {replicas: 1}\n");
    ASSERT_ROUND_TRIP(&one);

    /* Built in C, with doubles that need all 17 digits. */
    dp_config_t c;
    dp_config_default(&c);
    c.period = 1.0 / 60.0;
    c.physics_rate = 600.0;
    c.eta = 0.1 + 0.2;
    c.k_noi = 1.0 / 3.0;
    c.weight_limit = nextafter(1.0, 2.0);
    c.thresholds[0] = 1e-7;
    c.thresholds[1] = 5e-324;
    c.home[1] = -0.0;
    c.replicas = 12;
    for (int j = 0; j < 12; j++) {
        c.tau_decay[j] = 0.05 + 0.07 * j + 1e-13 * j;
        c.tau_rise[j] = c.tau_decay[j] / 7.0;
    }
    c.seed = 0;
    c.has_switch = true;
    c.switch_at = 1234;
    c.has_stop = true;
    c.stop_at = 3000;
    c.switch_shape = files[2].shape;
    c.switch_shape.vertices[3][0] = -0.01 - 1e-15;
    c.has_switch_home = true; /* the concave shape's notch holds the area's centre */
    c.switch_home[0] = -0.03 + 1e-16;
    c.switch_home[1] = 0.001;
    c.render_size[0] = 4096;
    c.render_size[1] = 64;
    dp_error_t err;
    int rc = dp_config_check(&c, &err);
    if (rc)
        fprintf(stderr, "\n  C config: %s\n", err.message);
    CU_ASSERT_EQUAL(rc, 0);
    ASSERT_ROUND_TRIP(&c);
}

static void test_write_contents(void)
{
    dp_config_t c = load_file_ok("configs/switch.yaml");
    char *text = write_text(&c, NULL);
    /* Every key is written, lists explicit. */
    const char *keys[] = {"iterations:",
                          "runs:",
                          "seed:",
                          "conditions: [reactive, adaptive]",
                          "period:",
                          "switch:",
                          "at: 325",
                          "origin:",
                          "size:",
                          "home:",
                          "shape:",
                          "type: circle",
                          "type: square",
                          "center:",
                          "thresholds:",
                          "replicas: 10",
                          "tau_decay: [0.05, ",
                          "tau_rise: [",
                          "eta:",
                          "k_noi:",
                          "delta:",
                          "weight_limit:",
                          "epsilon:",
                          "explore_distance:",
                          "explore_scale:",
                          "move_time:",
                          "delay_on:",
                          "delay_off:",
                          "intensity:",
                          "miss_prob:",
                          "links:",
                          "masses:",
                          "physics_rate: 500",
                          "kp:",
                          "position_noise: 0.0005",
                          "size: [1200, 600]"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        bool found = strstr(text, keys[i]) != NULL;
        if (!found)
            fprintf(stderr, "\n  written config lacks '%s'\n", keys[i]);
        CU_ASSERT(found);
    }
    CU_ASSERT_PTR_NULL(strstr(text, "stop_at")); /* absent when has_stop is false */
    CU_ASSERT_PTR_NULL(strstr(text, "tau_rise_ratio"));
    free(text);
    /* A number that cannot be read back is refused. */
    c.kp = NAN;
    char *buf = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    CU_ASSERT_EQUAL(dp_config_write(&c, f), -1);
    fclose(f);
    free(buf);
}

static void test_tau_forms(void)
{
    dp_config_t def;
    dp_config_default(&def);
    /* The key order does not matter. */
    dp_config_t a = LOAD_OK("cerebellum:\n  tau_decay: [0.1, 2.0]\n  replicas: 5\n");
    dp_config_t b = LOAD_OK("cerebellum:\n  replicas: 5\n  tau_decay: [0.1, 2.0]\n");
    ASSERT_CFG_SAME(&a, &b);
    CU_ASSERT(a.tau_decay[0] == 0.1 && a.tau_decay[4] == 2.0 && a.tau_decay[5] == 0.0);
    CU_ASSERT(a.tau_rise[4] == 0.2 * 2.0);
    /* An explicit list of `replicas` values, and tau_rise as a list. */
    dp_config_t e = LOAD_OK("cerebellum:\n  tau_rise: [0.01, 0.02, 0.03]\n  tau_decay: [0.3, 0.1, 0.2]\n"
                            "  replicas: 3\n");
    CU_ASSERT(e.tau_decay[0] == 0.3 && e.tau_decay[1] == 0.1 && e.tau_decay[2] == 0.2 && e.tau_decay[3] == 0.0);
    CU_ASSERT(e.tau_rise[0] == 0.01 && e.tau_rise[2] == 0.03 && e.tau_rise[3] == 0.0);
    /* replicas alone: the default range and ratio over the new count. */
    dp_config_t r = LOAD_OK("cerebellum: {replicas: 20}\n");
    CU_ASSERT(r.tau_decay[0] == 0.05 && r.tau_decay[19] == 1.0 && r.tau_rise[19] == 0.2);
    CU_ASSERT(close_rel(r.tau_decay[1] / r.tau_decay[0], pow(20.0, 1.0 / 19.0), 1e-12));
    /* The default replicas given explicitly changes nothing. */
    dp_config_t same = LOAD_OK("cerebellum: {replicas: 10, tau_decay: [0.05, 1.0], tau_rise_ratio: 0.2}\n");
    ASSERT_CFG_SAME(&same, &def);
    /* Only the ratio: tau_rise follows the current tau_decay. */
    dp_config_t q = LOAD_OK("cerebellum: {tau_rise_ratio: 0.5}\n");
    CU_ASSERT(q.tau_decay[3] == def.tau_decay[3] && q.tau_rise[3] == 0.5 * def.tau_decay[3]);
    /* replicas 1 with a range takes its low end. */
    dp_config_t one = LOAD_OK("cerebellum: {tau_decay: [0.1, 0.5], replicas: 1}\n");
    CU_ASSERT(one.tau_decay[0] == 0.1 && one.tau_decay[1] == 0.0 && one.tau_rise[0] == 0.2 * 0.1);
}

static void test_empty_document(void)
{
    /* Decision: no document, or an empty one, changes nothing (every key is optional). */
    dp_config_t def;
    dp_config_default(&def);
    const char *empties[] = {"",       "\n\n",      "# only a comment\n   # and another\n", "---\n", "--- ~\n",
                             "null\n", "---\n...\n"};
    for (size_t i = 0; i < sizeof empties / sizeof empties[0]; i++) {
        dp_config_t c = LOAD_OK(empties[i]);
        ASSERT_CFG_SAME(&c, &def);
    }
    dp_config_t c;
    dp_config_default(&c);
    dp_error_t err;
    CU_ASSERT_EQUAL(dp_config_load_string(&c, NULL, 0, "null.yaml", &err), 0);
    ASSERT_CFG_SAME(&c, &def);
    /* An empty file on disk too. */
    CU_ASSERT_EQUAL(dp_config_load_file(&c, "tests/data/config/empty.yaml", &err), 0);
    ASSERT_CFG_SAME(&c, &def);
    /* But an empty section is an error: `experiment:` with nothing under it is likely a mistake. */
    EXPECT_ERROR("experiment:\nshape:\n  size: 0.05\n", 1, 12, "experiment: expected a map, got an empty value");
}

/* ---- bad input, each with its place ---- */

static void test_unknown_key(void)
{
    EXPECT_ERROR("experiment:\n  runs: 2\nfoo: 1\n", 3, 1, "unknown section 'foo'");
    EXPECT_ERROR("experiment:\n  runs: 2\n  iteratons: 5\n", 3, 3, "unknown key 'iteratons' in experiment");
    EXPECT_ERROR("shape: {type: square, radius: 0.1}\n", 1, 23, "unknown key 'radius' in shape");
    EXPECT_ERROR("experiment:\n  switch:\n    at: 1\n    when: 2\n", 4, 5, "unknown key 'when' in experiment.switch");
    EXPECT_ERROR("Experiment: {}\n", 1, 1, "unknown section 'Experiment'");
    EXPECT_ERROR("experiment:\n  [a, b]: 1\n", 2, 3, "keys must be names");
}

static void test_duplicate_key(void)
{
    EXPECT_ERROR("experiment:\n  runs: 2\n  period: 0.02\n  runs: 3\n", 4, 3,
                 "duplicate key 'runs' in experiment (first given at line 2)");
    EXPECT_ERROR("render: {size: [800, 400]}\nsensing: {}\nrender: {}\n", 3, 1,
                 "duplicate key 'render' (first given at line 1)");
    EXPECT_ERROR("shape: {type: circle, size: 0.1, type: square}\n", 1, 34, "duplicate key 'type' in shape");
}

static void test_alias_anchor_tag(void)
{
    EXPECT_ERROR("experiment:\n  runs: *r\n", 2, 9, "aliases (*r) are not allowed");
    EXPECT_ERROR("experiment: &e\n  runs: 2\n", 1, 13, "anchors (&e) are not allowed");
    EXPECT_ERROR("experiment:\n  runs: &n 2\n  iterations: *n\n", 2, 9, "anchors (&n)");
    /* The billion laughs stop at their first anchor. */
    EXPECT_ERROR("a: &a [x, x]\nb: &b [*a, *a]\nc: [*b, *b]\n", 1, 1, "unknown section 'a'");
    EXPECT_ERROR("experiment: {conditions: [&a reactive, *a]}\n", 1, 27, "anchors (&a)");
    EXPECT_ERROR("experiment:\n  runs: !!int 2\n", 2, 9, "tags (tag:yaml.org,2002:int) are not allowed");
}

static void test_wrong_type(void)
{
    EXPECT_ERROR("experiment:\n  runs: abc\n", 2, 9,
                 "experiment.runs: expected an integer (decimal digits only), got 'abc'");
    EXPECT_ERROR("experiment:\n  runs: \"3\"\n", 2, 9, "expected an integer, got the quoted string \"3\"");
    EXPECT_ERROR("experiment:\n  iterations: 3000.5\n", 2, 15,
                 "expected an integer (decimal digits only), got '3000.5'");
    EXPECT_ERROR("experiment:\n  iterations: 3e3\n", 2, 15, "got '3e3'");
    EXPECT_ERROR("experiment:\n  iterations: 0x10\n", 2, 15, "got '0x10'");
    EXPECT_ERROR("experiment:\n  iterations: 010\n", 2, 15, "got '010'");
    EXPECT_ERROR("cerebellum:\n  eta: [0.1]\n", 2, 8, "cerebellum.eta: expected a number, got a list");
    EXPECT_ERROR("cerebellum:\n  eta: {a: 1}\n", 2, 8, "expected a number, got a map");
    EXPECT_ERROR("cerebellum:\n  eta:\n", 2, 7, "expected a number, got an empty value");
    EXPECT_ERROR("cerebellum:\n  eta: .inf\n", 2, 8, "expected a number, got '.inf'");
    EXPECT_ERROR("cerebellum:\n  eta: 1,5\n", 2, 8, "expected a number, got '1,5'");
    EXPECT_ERROR("cerebellum:\n  eta: true\n", 2, 8, "got 'true'");
    EXPECT_ERROR("workspace:\n  size: {depth: 0.1}\n", 2, 9, "workspace.size: expected a list, got a map");
    EXPECT_ERROR("workspace:\n  size: 0.1\n", 2, 9, "workspace.size: expected a list, got '0.1'");
    EXPECT_ERROR("workspace:\n  size: [0.1, x]\n", 2, 15, "workspace.size[1]: expected a number, got 'x'");
    EXPECT_ERROR("experiment: 5\n", 1, 13, "experiment: expected a map, got '5'");
    EXPECT_ERROR("- experiment\n", 1, 1, "the document must be a map of sections");
    EXPECT_ERROR("just words\n", 1, 1, "the document must be a map");
    EXPECT_ERROR("experiment:\n  conditions: reactive\n", 2, 15, "expected a list of conditions");
    EXPECT_ERROR("experiment:\n  conditions: [[reactive]]\n", 2, 16,
                 "experiment.conditions[0]: expected a name, got a list");
    EXPECT_ERROR("shape: {type: [square]}\n", 1, 15, "shape.type: expected a name, got a list");
    EXPECT_ERROR("shape: {type: polygon, vertices: [0.1, 0.2, 0.3]}\n", 1, 35,
                 "shape.vertices[0]: expected an [x, y] point, got '0.1'");
    EXPECT_ERROR("render:\n  size: [800.5, 600]\n", 2, 10, "render.size[0]: expected an integer");
}

static void test_out_of_range(void)
{
    EXPECT_ERROR("experiment:\n  period: 0.5\n", 2, 11, "experiment.period: 0.5 is out of range [0.001, 0.1]");
    EXPECT_ERROR("experiment:\n  iterations: 0\n", 2, 15, "0 is out of range [1, 100000000]");
    EXPECT_ERROR("experiment:\n  seed: -1\n", 2, 9, "experiment.seed: -1 is out of range [0, 4294967295]");
    EXPECT_ERROR("experiment:\n  seed: 4294967296\n", 2, 9, "4294967296 is out of range");
    EXPECT_ERROR("experiment:\n  runs: 99999999999999999999999\n", 2, 9, "is out of range [1, 10000]");
    EXPECT_ERROR("cerebellum:\n  replicas: 33\n", 2, 13, "cerebellum.replicas: 33 is out of range [1, 32]");
    EXPECT_ERROR("reactive:\n  epsilon: 1\n", 2, 12, "reactive.epsilon: 1 is out of range [0, 1)");
    EXPECT_ERROR("reactive:\n  epsilon: 1e400\n", 2, 12, "1e400 is out of range");
    EXPECT_ERROR("workspace:\n  size: [0.15, 0.7]\n", 2, 16, "workspace.size[1]: 0.7 is out of range (0, 0.5]");
    EXPECT_ERROR("render:\n  size: [1200, 32]\n", 2, 16, "render.size[1]: 32 is out of range [64, 4096]");
    /* The documented maximum (docs/config.md: a 4096 x 4096 picture peaks at about 1 GB) */
    EXPECT_ERROR("render:\n  size: [4097, 600]\n", 2, 10, "render.size[0]: 4097 is out of range [64, 4096]");
    EXPECT_ERROR("render:\n  size: [1200, 8192]\n", 2, 16, "render.size[1]: 8192 is out of range [64, 4096]");
    EXPECT_ERROR("cerebellum:\n  weight_limit: 8\n", 2, 17, "(0, 7.99]");
    EXPECT_ERROR("arm:\n  masses: [1, 0, 1]\n", 2, 15, "arm.masses[1]: 0 is out of range (0, 100]");
    EXPECT_ERROR("teacher:\n  intensity: [1.5, 0.1]\n", 2, 15, "teacher.intensity[0]: 1.5 is out of range [0, 1]");
    EXPECT_ERROR("shape: {size: 0}\n", 1, 15, "shape.size: 0 is out of range (0, 1]");
    EXPECT_ERROR("shape: {center: [0, -2]}\n", 1, 21, "shape.center[1]: -2 is out of range [-1, 1]");
    EXPECT_ERROR("cerebellum:\n  tau_decay: [0.05, 2000]\n", 2, 21,
                 "cerebellum.tau_decay[1]: 2000 is out of range (0, 1000]");
    EXPECT_ERROR("cerebellum:\n  tau_rise_ratio: 1.5\n", 2, 19,
                 "cerebellum.tau_rise_ratio: 1.5 is out of range (0, 1]");
    EXPECT_ERROR("experiment:\n  switch: {at: -5, shape: {}}\n", 2, 16, "experiment.switch.at: -5 is out of range");
    EXPECT_ERROR("teacher:\n  stop_at: -1\n", 2, 12, "teacher.stop_at: -1 is out of range [0, 100000000]");
}

static void test_list_length(void)
{
    EXPECT_ERROR("cerebellum:\n  thresholds: [0.005, 0.01, 0.015, 0.02]\n", 2, 15,
                 "cerebellum.thresholds: expected 5 values, got 4");
    EXPECT_ERROR("arm:\n  links: [0.1, 0.1, 0.1, 0.1]\n", 2, 10, "arm.links: expected 3 values, got 4");
    EXPECT_ERROR("workspace:\n  home: []\n", 2, 9, "workspace.home: expected 2 values, got 0");
    EXPECT_ERROR("shape: {center: [0, 0, 0]}\n", 1, 17, "shape.center: expected 2 values, got 3");
    EXPECT_ERROR("shape: {type: polygon, vertices: [[0, 0], [0.01, 0, 0], [0, 0.01]]}\n", 1, 43,
                 "shape.vertices[1]: expected 2 values, got 3");
    EXPECT_ERROR("cerebellum:\n  tau_decay: []\n", 2, 3,
                 "cerebellum.tau_decay: expected [lo, hi] or 1 to 32 values, got 0");
    /* Past the end a wrong type is still named as such. */
    EXPECT_ERROR("arm:\n  links: [0.1, 0.1, 0.1, abc]\n", 2, 26, "arm.links[3]: expected a number, got 'abc'");
}

static void test_two_documents(void)
{
    EXPECT_ERROR("experiment: {runs: 2}\n---\nexperiment: {runs: 3}\n", 2, 1, "only one YAML document");
    EXPECT_ERROR("---\nexperiment: {runs: 2}\n...\n---\n", 4, 1, "only one YAML document");
}

static void test_syntax_error(void)
{
    EXPECT_ERROR("workspace:\n  size: [0.1, 0.2\n", 3, 1, "YAML syntax error");
    EXPECT_ERROR("experiment:\n  runs: 2\n period: 0.02\n", 3, 2, "YAML syntax error");
    EXPECT_ERROR("experiment:\n  runs: 2\n  runs 3\n", 4, 1, "YAML syntax error");
    EXPECT_ERROR("shape: {type: \"circle}\n", 2, 1, "YAML syntax error");
    EXPECT_ERROR("experiment:\n\trun: 2\n", 2, 1, "YAML syntax error");
    /* The reader's errors carry a byte offset, turned into a line and column here. */
    EXPECT_ERROR("experiment:\n  runs: 2\n  seed: \xff\n", 3, 9, "invalid input");
}

static void test_polygon_errors(void)
{
    /* A bow tie: edges 0 and 2 cross. */
    EXPECT_ERROR("shape:\n  type: polygon\n  vertices: [[-0.03, -0.03], [0.03, 0.03], [0.03, -0.03], [-0.03, 0.03]]\n",
                 3, 3, "shape.vertices: polygon is not simple");
    /* A vertex touching a non-adjacent edge. */
    EXPECT_ERROR("shape:\n  type: polygon\n  vertices:\n    - [0, 0]\n    - [0.04, 0]\n    - [0.04, 0.04]\n"
                 "    - [0.02, 0]\n    - [0, 0.04]\n",
                 3, 3, "not simple");
    EXPECT_ERROR("shape:\n  type: polygon\n  vertices: [[0, 0], [0.01, 0]]\n", 3, 13,
                 "shape.vertices: a polygon needs 3 to 64 vertices, got 2");
    {
        char buf[4096] = "shape:\n  type: polygon\n  vertices: [";
        for (int i = 0; i < 65; i++) {
            char v[64];
            double a = 2.0 * 3.14159265358979 * i / 65.0;
            snprintf(v, sizeof v, "%s[%.6f, %.6f]", i ? ", " : "", 0.05 * cos(a), 0.05 * sin(a));
            strcat(buf, v);
        }
        strcat(buf, "]\n");
        EXPECT_ERROR(buf, 3, 13, "needs 3 to 64 vertices, got 65");
    }
    EXPECT_ERROR("shape:\n  type: polygon\n  vertices: [[0, 0], [0.01, 0], [0.02, 0]]\n", 3, 3,
                 "shape.vertices: polygon");
    EXPECT_ERROR("shape:\n  type: polygon\n  vertices: [[0, 0], [0.01, 0], [0.01, 0], [0, 0.01]]\n", 3, 3,
                 "repeated vertices");
    EXPECT_ERROR("shape:\n  type: polygon\n", 2, 3, "shape: a polygon needs 'vertices'");
    EXPECT_ERROR("shape: {type: polygon, size: 0.1, vertices: [[0, 0], [0.01, 0], [0, 0.01]]}\n", 1, 24,
                 "shape.size: a polygon is given by its vertices only");
    EXPECT_ERROR("shape:\n  vertices: [[0, 0], [0.01, 0], [0, 0.01]]\n", 2, 3,
                 "shape.vertices: only a polygon has vertices (this is a square)");
    EXPECT_ERROR("shape: {type: hexagon}\n", 1, 15, "unknown shape type 'hexagon'");
    /* Either orientation is fine. */
    dp_config_t cw = LOAD_OK("shape: {type: polygon, vertices: [[0, 0], [0, 0.03], [0.03, 0.03], [0.03, 0]]}\n");
    dp_config_t ccw = LOAD_OK("shape: {type: polygon, vertices: [[0, 0], [0.03, 0], [0.03, 0.03], [0, 0.03]]}\n");
    CU_ASSERT(cw.shape.n_vertices == 4 && ccw.shape.n_vertices == 4);
}

static void test_tau_errors(void)
{
    EXPECT_ERROR("cerebellum:\n  tau_decay: [0.05, 0.1, 0.2]\n", 2, 3,
                 "cerebellum.tau_decay: 3 values but cerebellum.replicas is 10");
    /* The length is judged against replicas given later in the file. */
    EXPECT_ERROR("cerebellum:\n  tau_decay: [0.05, 0.1, 0.2]\n  replicas: 4\n", 2, 3,
                 "3 values but cerebellum.replicas is 4 (give [lo, hi] or 4 values)");
    EXPECT_ERROR("cerebellum:\n  tau_decay: [1.0, 0.05]\n", 2, 3, "the range [1, 0.05] must have lo <= hi");
    EXPECT_ERROR("cerebellum:\n  tau_rise: [0.01, 0.02]\n  replicas: 3\n", 2, 3,
                 "cerebellum.tau_rise: 2 values but cerebellum.replicas is 3");
    EXPECT_ERROR("cerebellum:\n  tau_rise_ratio: 0.2\n  eta: 0.002\n  tau_rise: [0.01]\n", 4, 3,
                 "give either cerebellum.tau_rise or cerebellum.tau_rise_ratio, not both (the other is at line 2)");
    EXPECT_ERROR("cerebellum:\n  tau_rise: [0.01]\n  tau_rise_ratio: 0.2\n", 3, 3, "not both");
}

static void test_conditions_and_switch_errors(void)
{
    EXPECT_ERROR("experiment:\n  conditions: []\n", 2, 15, "experiment.conditions: needs at least one condition");
    EXPECT_ERROR("experiment:\n  conditions: [reactive, adaptive, reactive]\n", 2, 36,
                 "experiment.conditions[2]: 'reactive' is listed twice");
    EXPECT_ERROR("experiment:\n  conditions: [reflexive]\n", 2, 16, "unknown condition 'reflexive'");
    EXPECT_ERROR("experiment:\n  switch: {at: 10}\n", 2, 11, "experiment.switch: needs 'shape'");
    EXPECT_ERROR("experiment:\n  switch: {shape: {type: circle}}\n", 2, 11, "experiment.switch: needs 'at'");
    EXPECT_ERROR("experiment:\n  switch: 325\n", 2, 11, "experiment.switch: expected a map, got '325'");
}

static void test_cross_field(void)
{
    /* Each error points at the key that decides it, wherever it is in the file. */
    EXPECT_ERROR("experiment:\n  switch:\n    at: 400\n    shape: {type: circle}\n  iterations: 300\n", 3, 5,
                 "experiment.switch.at = 400 is after the last iteration (experiment.iterations = 300)");
    EXPECT_ERROR("experiment:\n  iterations: 1000\nteacher:\n  stop_at: 1001\n", 4, 3,
                 "teacher.stop_at = 1001 is after the last iteration");
    EXPECT_ERROR("workspace:\n  home: [0.1, 0.0]\n", 2, 3, "workspace.home = [0.1, 0] lies outside the working area");
    EXPECT_ERROR("workspace:\n  size: [0.05, 0.3]\n", 2, 3, "shape: the square of size 0.1 m");
    EXPECT_ERROR("shape:\n  center: [0.05, 0.0]\n", 2, 3,
                 "shape: the square of size 0.1 m at [0.05, 0] reaches outside");
    EXPECT_ERROR("shape: {type: circle, size: 0.16}\n", 1, 23, "shape: the circle of size 0.16 m");
    EXPECT_ERROR("shape:\n  type: polygon\n  vertices:\n    - [0, 0]\n    - [0.07, 0]\n    - [0.08, 0.05]\n", 6, 7,
                 "shape.vertices[2] = [0.08, 0.05] lies outside the working area");
    EXPECT_ERROR("experiment:\n  switch:\n    at: 10\n    shape: {type: square, center: [0.0, 0.12]}\n", 4, 27,
                 "experiment.switch.shape: the square");
    EXPECT_ERROR("arm:\n  physics_rate: 510\n", 2, 3,
                 "arm.physics_rate * experiment.period = 10.2 physics steps per iteration");
    EXPECT_ERROR("arm:\n  physics_rate: 20\n", 2, 3, "= 0.4 physics steps");
    EXPECT_ERROR("cerebellum:\n  delta: 2.5\n", 2, 3,
                 "cerebellum.delta = 2.5 s is 125 periods; the core holds at most 100");
    /* A default that the period makes wrong: the error points at the period. */
    EXPECT_ERROR("experiment:\n  period: 0.002\n", 2, 3, "cerebellum.delta = 0.3 s is 150 periods");
    EXPECT_ERROR("experiment:\n  period: 0.1\nreactive:\n  move_time: 0.05\n", 4, 3,
                 "reactive.move_time = 0.05 s is shorter than one period (0.1 s)");
    EXPECT_ERROR("cerebellum:\n  tau_decay: [0.001, 1.0]\n", 2, 3,
                 "cerebellum.tau_decay[0] = 0.001 s is outside [period/10, 1000 period] = [0.002, 20] s");
    EXPECT_ERROR("cerebellum:\n  tau_decay: [0.05, 30]\n", 2, 3, "cerebellum.tau_decay[9] = 30 s");
    EXPECT_ERROR("cerebellum:\n  replicas: 3\n  tau_decay: [0.05, 0.001, 1.0]\n", 3, 21,
                 "cerebellum.tau_decay[1] = 0.001 s");
    EXPECT_ERROR("cerebellum:\n  tau_rise_ratio: 0.01\n", 2, 3, "cerebellum.tau_rise[0] = 0.0005 s is outside");
    /* Edges are inside: a square filling the whole depth, tau at 1000 periods. */
    dp_config_t edge =
        LOAD_OK("shape: {size: 0.15}\nworkspace: {home: [0.07, -0.07]}\n"
                "experiment: {period: 0.001}\narm: {physics_rate: 1000}\ncerebellum: {delta: 0.1, tau_rise_ratio: 1}\n"
                "reactive: {move_time: 0.001}\n");
    CU_ASSERT(edge.shape.size == 0.15 && edge.tau_decay[9] == 1.0);
}

static void test_cross_field_no_location(void)
{
    /* iterations alone breaks nothing until a switch or stop comes after it. */
    dp_config_t c = LOAD_OK("experiment:\n  iterations: 100\n");
    CU_ASSERT_EQUAL(c.iterations, 100);
    EXPECT_ERROR("teacher: {stop_at: 50}\nexperiment: {iterations: 40}\n", 1, 11, "teacher.stop_at = 50");
}

static void test_check_in_c(void)
{
    dp_config_t c;
    dp_error_t err;
    /* Configs built in C: the same checks, no file or line to point at. */
    dp_config_default(&c);
    c.has_switch = true;
    c.switch_at = 5000;
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), -1);
    CU_ASSERT(err.line == 0 && err.column == 0 && err.file[0] == '\0');
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "experiment.switch.at = 5000 is after the last iteration"));

    dp_config_default(&c);
    c.eta = NAN;
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "cerebellum.eta: nan is out of range"));

    dp_config_default(&c);
    c.run_reactive = c.run_adaptive = false;
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "no condition"));

    dp_config_default(&c);
    c.shape.type = (dp_shape_type_t)7;
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "shape.type: unknown shape type 7"));

    dp_config_default(&c);
    c.shape.type = DP_SHAPE_POLYGON;
    c.shape.n_vertices = 4;
    const double bow[4][2] = {{-0.03, -0.03}, {0.03, 0.03}, {0.03, -0.03}, {-0.03, 0.03}};
    memcpy(c.shape.vertices, bow, sizeof bow);
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "not simple"));

    dp_config_default(&c);
    c.replicas = 11; /* tau_decay[10] is 0 */
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "cerebellum.tau_decay[10]: 0 is out of range (0, 1000]"));

    dp_config_default(&c);
    c.physics_rate = 500.0 + 1e-6;
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), -1);
    c.physics_rate = 500.0 + 1e-9; /* within the tolerance */
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), 0);

    /* A NULL error record is allowed. */
    dp_config_default(&c);
    c.runs = 0;
    CU_ASSERT_EQUAL(dp_config_check(&c, NULL), -1);
    CU_ASSERT_EQUAL(dp_config_load_string(&c, "x: 1", 4, "n", NULL), -1);
}

static void test_files(void)
{
    dp_config_t c, def;
    dp_config_default(&c);
    dp_config_default(&def);
    dp_error_t err;
    CU_ASSERT_EQUAL(dp_config_load_file(&c, "tests/data/config/does_not_exist.yaml", &err), -1);
    CU_ASSERT_STRING_EQUAL(err.file, "tests/data/config/does_not_exist.yaml");
    CU_ASSERT_EQUAL(err.line, 0);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "cannot open"));
    CU_ASSERT_EQUAL(dp_config_load_file(&c, "tests/data/config", &err), -1); /* a directory */
    CU_ASSERT_STRING_EQUAL(err.file, "tests/data/config");
    /* An error from a file names the file. */
    CU_ASSERT_EQUAL(dp_config_load_file(&c, "tests/data/config/bad_range.yaml", &err), -1);
    CU_ASSERT_STRING_EQUAL(err.file, "tests/data/config/bad_range.yaml");
    CU_ASSERT(err.line == 4 && err.column == 11);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "experiment.period: 0.2 is out of range"));
    ASSERT_CFG_SAME(&c, &def);
}

/* ---- numbers and locale ---- */

static void test_number_syntax(void)
{
    dp_config_t c =
        LOAD_OK("experiment: {runs: +7, seed: 0}\n"
                "cerebellum: {eta: .25, k_noi: 1., delta: 25e-2, thresholds: [1E-3, 0.01, -0.0, 0, 5e-1]}\n");
    CU_ASSERT(c.runs == 7 && c.seed == 0 && c.eta == 0.25 && c.k_noi == 1.0 && c.delta == 0.25);
    CU_ASSERT(c.thresholds[0] == 0.001 && c.thresholds[2] == 0.0 && signbit(c.thresholds[2]) && c.thresholds[4] == 0.5);
    /* A double key takes an integer-looking value. */
    dp_config_t p = LOAD_OK("arm: {physics_rate: 1000, kp: 7}\n");
    CU_ASSERT(p.physics_rate == 1000.0 && p.kp == 7.0);
    /* Correctly rounded: the nearest double, as a C compiler reads the literal. */
    dp_config_t r = LOAD_OK("cerebellum: {k_noi: 0.30000000000000004, eta: 0.0020000000000000001}\n");
    CU_ASSERT(r.k_noi == 0.30000000000000004 && r.eta == 0.002);
    EXPECT_ERROR("cerebellum: {eta: 1_000}\n", 1, 19, "got '1_000'");
    EXPECT_ERROR("cerebellum: {eta: 0.1e}\n", 1, 19, "got '0.1e'");
    EXPECT_ERROR("cerebellum: {eta: 00.1}\n", 1, 19, "got '00.1'");
    EXPECT_ERROR("cerebellum: {eta: +}\n", 1, 19, "got '+'");
    EXPECT_ERROR("cerebellum: {eta: .}\n", 1, 19, "got '.'");
    EXPECT_ERROR("cerebellum: {eta: 0x1p-3}\n", 1, 19, "got '0x1p-3'");
    EXPECT_ERROR("cerebellum: {eta: nan}\n", 1, 19, "got 'nan'");
    EXPECT_ERROR("experiment: {runs: 1e1}\n", 1, 20, "expected an integer (decimal digits only), got '1e1'");
    EXPECT_ERROR("experiment: {runs: 9223372036854775808}\n", 1, 20, "is out of range");
    EXPECT_ERROR("experiment: {runs: -9223372036854775809}\n", 1, 20, "is out of range");
}

/*
 * A locale whose decimal point is a comma: the system's, or one built for the test with localedef into its own
 * folder (LOCPATH) from the locale sources of Debian's `locales` package (scripts/deps.sh, the test set).
 */
static char locale_dir[256];
static bool set_comma_locale(void)
{
    if (setlocale(LC_NUMERIC, "de_DE.UTF-8"))
        return true;
    dp_test_tmpsub(locale_dir, sizeof locale_dir, "locale");
    char cmd[600];
    snprintf(cmd, sizeof cmd, "localedef -i de_DE -f UTF-8 '%s/de_DE.UTF-8' >/dev/null 2>&1", locale_dir);
    if (system(cmd) == -1)
        return false;
    setenv("LOCPATH", locale_dir, 1);
    return setlocale(LC_NUMERIC, "de_DE.UTF-8") != NULL;
}

static void test_locale(void)
{
    if (!set_comma_locale()) {
        dp_test_skip("no de_DE.UTF-8 locale and localedef could not build one (Debian: locales): locale case not run");
        return;
    }
    /* The locale is in force: the C library now reads a comma. */
    CU_ASSERT_EQUAL(strtod("0,5", NULL), 0.5);
    CU_ASSERT_STRING_EQUAL(localeconv()->decimal_point, ",");

    dp_config_t c = LOAD_OK("experiment: {period: 0.025}\narm: {physics_rate: 400}\nreactive: {move_time: 0.75}\n");
    CU_ASSERT(c.period == 0.025 && c.move_time == 0.75 && c.physics_rate == 400.0);
    EXPECT_ERROR("experiment:\n  period: 0,025\n", 2, 11, "expected a number, got '0,025'");
    EXPECT_ERROR("experiment: {period: 0.5}\n", 1, 22, "out of range [0.001, 0.1]");
    dp_config_t def;
    dp_config_default(&def);
    dp_config_t f = load_file_ok("configs/default.yaml");
    ASSERT_CFG_SAME(&f, &def);
    char *text = write_text(&c, NULL);
    CU_ASSERT_PTR_NOT_NULL(strstr(text, "period: 0.025"));
    CU_ASSERT_PTR_NULL(strstr(text, "0,025"));
    free(text);
    ASSERT_ROUND_TRIP(&c);
    dp_error_t err;
    c.eta = 0.75;
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "0.75 is out of range [0, 0.5]"));
    /* The program's locale is left as it was. */
    CU_ASSERT_STRING_EQUAL(localeconv()->decimal_point, ",");

    setlocale(LC_NUMERIC, "C");
    if (locale_dir[0]) {
        unsetenv("LOCPATH");
        char cmd[600];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", locale_dir);
        CU_ASSERT_EQUAL(system(cmd), 0);
    }
}

/* The teacher's model keys (docs/config.md, teacher): values, round trip, FILE:LINE:COLUMN errors. */
static void test_teacher_model_keys(void)
{
    dp_config_t c = LOAD_OK("teacher:\n  model: person\n  rise: 0.3\n  comply_speed: 0.05\n  commit: true\n");
    CU_ASSERT(c.teacher_model == DP_CONFIG_TEACHER_PERSON && c.teacher_rise == 0.3 && c.comply_speed == 0.05);
    CU_ASSERT(c.teacher_commit);
    ASSERT_ROUND_TRIP(&c);
    dp_config_t d = LOAD_OK("teacher: {model: step, commit: false}\n");
    CU_ASSERT(d.teacher_model == DP_CONFIG_TEACHER_STEP && !d.teacher_commit);
    dp_config_t p = load_file_ok("configs/paper.yaml");
    CU_ASSERT(p.teacher_model == DP_CONFIG_TEACHER_PERSON && p.teacher_commit && p.runs == 10 && p.iterations == 3000);
    CU_ASSERT(p.shape.type == DP_SHAPE_SQUARE && p.shape.size == 0.10);

    dp_config_t si = LOAD_OK("teacher: {insist: 2.5}\narm: {smooth_retarget: true}\n");
    CU_ASSERT(si.insist == 2.5 && si.smooth_retarget);
    ASSERT_ROUND_TRIP(&si);
    EXPECT_ERROR("teacher:\n  insist: 11\n", 2, 11, "teacher.insist: 11 is out of range [0, 10]");
    EXPECT_ERROR("arm:\n  smooth_retarget: 1\n", 2, 20, "arm.smooth_retarget: expected true or false, got '1'");
    EXPECT_ERROR("teacher:\n  model: human\n", 2, 10, "teacher.model: unknown model 'human' (step or person)");
    EXPECT_ERROR("teacher:\n  model: [person]\n", 2, 10, "teacher.model: expected a name, got a list");
    EXPECT_ERROR("teacher:\n  commit: yes\n", 2, 11, "teacher.commit: expected true or false, got 'yes'");
    EXPECT_ERROR("teacher:\n  commit: \"true\"\n", 2, 11, "teacher.commit: expected true or false");
    EXPECT_ERROR("teacher:\n  rise: -0.1\n", 2, 9, "teacher.rise: -0.1 is out of range [0, 10]");
    EXPECT_ERROR("teacher:\n  comply_speed: 11\n", 2, 17, "teacher.comply_speed: 11 is out of range [0, 10]");
    EXPECT_ERROR("teacher:\n  model: person\n  model: step\n", 3, 3, "model");

    dp_error_t err;
    dp_config_default(&c);
    c.teacher_model = (dp_config_teacher_model_t)5;
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "teacher.model: unknown model 5"));
    dp_config_default(&c);
    c.teacher_rise = NAN;
    CU_ASSERT_EQUAL(dp_config_check(&c, &err), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "teacher.rise: nan is out of range"));
}

static void test_robustness(void)
{
    /* Deep nesting stops at the first node of the wrong kind, without recursion. */
    size_t depth = 100000;
    char *deep = malloc(depth + 32);
    CU_ASSERT_PTR_NOT_NULL_FATAL(deep);
    strcpy(deep, "experiment: ");
    memset(deep + 12, '[', depth);
    deep[12 + depth] = '\0';
    EXPECT_ERROR(deep, 1, 13, "experiment: expected a map, got a list");
    free(deep);
    /* Text with a NUL inside is not cut short silently. */
    dp_config_t c;
    dp_config_default(&c);
    dp_error_t err;
    const char nul[] = "experiment: {runs: 2}\n\0runs: 3\n";
    CU_ASSERT_EQUAL(dp_config_load_string(&c, nul, sizeof nul - 1, "nul.yaml", &err), -1);
    CU_ASSERT(err.line == 2 && err.column == 1);
    /* Only the first len bytes are read. */
    const char part[] = "experiment: {runs: 2}\nbogus: 1\n";
    CU_ASSERT_EQUAL(dp_config_load_string(&c, part, 22, "part.yaml", &err), 0);
    CU_ASSERT_EQUAL(c.runs, 2);
}

/* cs.source and the camera keys (issue #24): read, checked with positions, written only with the camera. */
static void test_camera_keys(void)
{
    dp_config_t c;
    dp_config_default(&c);
    dp_error_t err;
    CU_ASSERT_EQUAL(c.cs_source, DP_CONFIG_CS_GEOMETRY);
    CU_ASSERT_EQUAL_FATAL(load_text(&c, "cs:\n  source: camera\ncamera:\n  noise: 6\n  size: [120, 90]\n", &err), 0);
    CU_ASSERT_EQUAL(c.cs_source, DP_CONFIG_CS_CAMERA);
    CU_ASSERT_DOUBLE_EQUAL(c.camera_noise, 6.0, 0.0);
    CU_ASSERT_EQUAL(c.camera_size[0], 120);
    EXPECT_ERROR("cs:\n  source: eyes\n", 2, 11, "unknown source 'eyes'");
    EXPECT_ERROR("camera:\n  size: [160, 200]\n", 2, 15, "camera.size");
    EXPECT_ERROR("camera:\n  noise: -1\n", 2, 10, "camera.noise");
    EXPECT_ERROR("camera:\n  position: [0, 0, 0.01]\n", 2, 3, "camera.position"); /* a cross check: at the key */
    /* The default writes no cs or camera section; the camera writes both, and they read back. */
    char *text = NULL;
    size_t n = 0;
    dp_config_t d;
    dp_config_default(&d);
    FILE *f = open_memstream(&text, &n);
    CU_ASSERT_FATAL(f != NULL);
    CU_ASSERT_EQUAL(dp_config_write(&d, f), 0);
    fclose(f);
    CU_ASSERT_PTR_NULL(strstr(text, "camera:"));
    CU_ASSERT_PTR_NULL(strstr(text, "\ncs:"));
    free(text);
    f = open_memstream(&text, &n);
    CU_ASSERT_FATAL(f != NULL);
    CU_ASSERT_EQUAL(dp_config_write(&c, f), 0);
    fclose(f);
    CU_ASSERT_PTR_NOT_NULL(strstr(text, "  source: camera"));
    dp_config_t back;
    dp_config_default(&back);
    CU_ASSERT_EQUAL(dp_config_load_string(&back, text, n, "written.yaml", &err), 0);
    CU_ASSERT_EQUAL(back.cs_source, DP_CONFIG_CS_CAMERA);
    CU_ASSERT_EQUAL(back.camera_size[1], 90);
    free(text);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("config", NULL, NULL);
    if (!s)
        return 1;
    CU_add_test(s, "defaults", test_defaults);
    CU_add_test(s, "configs/default.yaml is the default", test_default_yaml);
    CU_add_test(s, "switch, extinction and concave configs", test_shipped_configs);
    CU_add_test(s, "a config with every key", test_every_key);
    CU_add_test(s, "write then load gives the identical struct", test_round_trip);
    CU_add_test(s, "write writes every key", test_write_contents);
    CU_add_test(s, "tau_decay and tau_rise forms, any key order", test_tau_forms);
    CU_add_test(s, "empty document means defaults", test_empty_document);
    CU_add_test(s, "unknown keys", test_unknown_key);
    CU_add_test(s, "duplicate keys", test_duplicate_key);
    CU_add_test(s, "aliases, anchors, tags", test_alias_anchor_tag);
    CU_add_test(s, "wrong types", test_wrong_type);
    CU_add_test(s, "out of range", test_out_of_range);
    CU_add_test(s, "wrong list lengths", test_list_length);
    CU_add_test(s, "two documents", test_two_documents);
    CU_add_test(s, "syntax errors", test_syntax_error);
    CU_add_test(s, "polygon errors", test_polygon_errors);
    CU_add_test(s, "tau errors", test_tau_errors);
    CU_add_test(s, "conditions and switch errors", test_conditions_and_switch_errors);
    CU_add_test(s, "cross-field errors point at their key", test_cross_field);
    CU_add_test(s, "cross-field errors, key order", test_cross_field_no_location);
    CU_add_test(s, "dp_config_check on configs built in C", test_check_in_c);
    CU_add_test(s, "files: missing, directory, error location", test_files);
    CU_add_test(s, "number syntax", test_number_syntax);
    CU_add_test(s, "independent of LC_NUMERIC", test_locale);
    CU_add_test(s, "deep nesting, NUL, length", test_robustness);
    CU_add_test(s, "teacher model keys", test_teacher_model_keys);
    CU_add_test(s, "cs.source and camera keys", test_camera_keys);
    return dp_cu_run();
}
