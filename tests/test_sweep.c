/* Tests of parameter studies: dp_config_override, the spec (grid, errors), a point == paint_sim, reruns, gather. */
#include "dacpaint/config.h"
#include "dacpaint/sweep.h"

#include "support/cu_run.h"
#include "support/run_cmd.h"
#include "support/tmpdir.h"

#include <CUnit/CUnit.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* The suite's own folder (tests/support/tmpdir), removed when the suite ends. */
static const char *tmp;

static int suite_init(void)
{
    tmp = dp_test_tmpdir();
    return 0;
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    fputs(text, f);
    fclose(f);
}

/* The config as dp_config_write puts it: two configs are the same when these texts are. */
static char *cfg_text(const dp_config_t *c)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    dp_config_write(c, f);
    fclose(f);
    return buf;
}

static void assert_cfg_equal_yaml(const dp_config_t *c, const char *yaml, int line)
{
    dp_config_t want;
    dp_config_default(&want);
    dp_error_t err;
    int rc = dp_config_load_string(&want, yaml, strlen(yaml), "want", &err);
    if (rc)
        fprintf(stderr, "\n  line %d: %s:%lu:%lu: %s\n", line, err.file, err.line, err.column, err.message);
    CU_ASSERT_EQUAL_FATAL(rc, 0);
    char *a = cfg_text(c), *b = cfg_text(&want);
    if (strcmp(a, b) != 0)
        fprintf(stderr, "\n  line %d: configs differ\n", line);
    CU_ASSERT_STRING_EQUAL(a, b);
    free(a);
    free(b);
}

/* ---- dp_config_override ---- */

static int override1(dp_config_t *c, const char *key, const char *value, unsigned long line, unsigned long col,
                     dp_error_t *err)
{
    dp_config_override_t o = {key, value, strlen(value), line, col, line ? line - 1 : 0, 3};
    return dp_config_override(c, &o, 1, "spec.yaml", err);
}

static void test_override_values(void)
{
    dp_config_t c;
    dp_error_t err;
    dp_config_default(&c);
    CU_ASSERT_EQUAL(override1(&c, "cerebellum.k_noi", "0.5", 0, 0, &err), 0);
    CU_ASSERT_EQUAL(override1(&c, "teacher.delay_on", "[0.2, 0.05]", 0, 0, &err), 0);
    CU_ASSERT_EQUAL(override1(&c, "experiment", "{runs: 3, iterations: 100}", 0, 0, &err), 0);
    /* A block map placed where it stands in its file: its indentation is the file's. */
    CU_ASSERT_EQUAL(override1(&c, "shape", "type: circle\n      size: 0.08", 4, 7, &err), 0);
    assert_cfg_equal_yaml(&c,
                          "cerebellum: {k_noi: 0.5}\nteacher: {delay_on: [0.2, 0.05]}\n"
                          "experiment: {runs: 3, iterations: 100}\nshape: {type: circle, size: 0.08}\n",
                          __LINE__);
    /* Nested keys of a switch given by the base keep the rest of the switch. */
    dp_config_default(&c);
    CU_ASSERT_EQUAL(override1(&c, "experiment.switch", "{at: 50, shape: {type: circle, size: 0.05}}", 0, 0, &err), 0);
    CU_ASSERT_EQUAL(override1(&c, "experiment.switch.shape", "{type: square, size: 0.06}", 0, 0, &err), 0);
    CU_ASSERT_EQUAL(override1(&c, "experiment.switch.at", "70", 0, 0, &err), 0);
    assert_cfg_equal_yaml(&c, "experiment: {switch: {at: 70, shape: {type: square, size: 0.06}}}\n", __LINE__);
    /* Several at once are checked once, at the end: iterations and stop_at together. */
    dp_config_default(&c);
    dp_config_override_t two[2] = {{"experiment.iterations", "100", 3, 0, 0, 0, 0},
                                   {"teacher.stop_at", "80", 2, 0, 0, 0, 0}};
    CU_ASSERT_EQUAL(dp_config_override(&c, two, 2, NULL, &err), 0);
    CU_ASSERT_EQUAL(c.iterations, 100);
    CU_ASSERT_EQUAL(c.stop_at, 80);
}

typedef struct {
    const char *key, *value;
    unsigned long line, col;
    unsigned long want_line, want_col;
    const char *fragment;
} bad_override_t;

static void test_override_errors(void)
{
    static const bad_override_t cases[] = {
        {"cerebellum.k_noi", "2.5", 7, 22, 7, 22, "cerebellum.k_noi: 2.5 is out of range [0, 1.95]"},
        {"cerebellum.k_nio", "0.5", 7, 22, 6, 3, "unknown key 'k_nio' in cerebellum"},
        {"teacher.delay_on", "[0.2, x]", 3, 5, 3, 11, "teacher.delay_on[1]: expected a number"},
        {"experiment.iterations", "[1", 4, 7, 5, 1, "YAML syntax error"},
        {"experiment..x", "1", 4, 7, 3, 3, "is not a key"},
        {"cerebellum.k_noi", "", 4, 7, 4, 7, "expected a number, got an empty value"},
        {"cerebellum.k_noi", "&a 0.5", 4, 7, 4, 7, "anchors"},
        {"experiment.switch.at", "50", 9, 9, 8, 3, "needs 'shape'"},
        /* the final check: stop_at after the last iteration, pointed at the value that set it */
        {"teacher.stop_at", "5000", 9, 20, 9, 20, "teacher.stop_at = 5000 is after the last iteration"},
        {"cerebellum.k_noi", "0.5\n---\n0.6", 2, 5, 3, 1, "one YAML node"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const bad_override_t *t = &cases[i];
        dp_config_t c, before;
        dp_config_default(&c);
        before = c;
        dp_error_t err;
        int rc = override1(&c, t->key, t->value, t->line, t->col, &err);
        CU_ASSERT_EQUAL(rc, -1);
        if (rc != -1)
            continue;
        bool ok = err.line == t->want_line && err.column == t->want_col && strstr(err.message, t->fragment) &&
                  strcmp(err.file, "spec.yaml") == 0;
        if (!ok)
            fprintf(stderr, "\n  case %zu: got %s:%lu:%lu: %s\n", i, err.file, err.line, err.column, err.message);
        CU_ASSERT(ok);
        CU_ASSERT(memcmp(&c, &before, sizeof c) == 0); /* unchanged on error */
    }
}

/* ---- the spec ---- */

static dp_sweep_t *load_spec(const char *name, const char *text, dp_error_t *err)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", tmp, name);
    write_text(path, text);
    return dp_sweep_load(path, err);
}

static void test_spec_grid(void)
{
    dp_error_t err;
    dp_sweep_t *s = load_spec("grid.yaml",
                              "# a grid\n"
                              "set:\n"
                              "  experiment: {iterations: 500, runs: 2}\n"
                              "  cerebellum.eta: 0.004\n"
                              "axes:\n"
                              "  cerebellum.k_noi: [0.1, 0.3, 0.9]\n"
                              "  teacher.delay_on:\n"
                              "    - [0.2, 0.05]\n"
                              "    - [0.4, 0.1]\n"
                              "  shape:\n"
                              "    - type: circle\n"
                              "      size: 0.08\n"
                              "    - {type: square, size: 0.1}\n",
                              &err);
    if (!s)
        fprintf(stderr, "\n  %s:%lu:%lu: %s\n", err.file, err.line, err.column, err.message);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s);
    CU_ASSERT_EQUAL(dp_sweep_n_points(s), 12);
    CU_ASSERT_EQUAL(dp_sweep_n_axes(s), 3);
    CU_ASSERT_STRING_EQUAL(dp_sweep_axis_key(s, 1), "teacher.delay_on");
    CU_ASSERT_STRING_EQUAL(dp_sweep_axis_label(s, 1, 0), "0.2;0.05");
    CU_ASSERT_STRING_EQUAL(dp_sweep_axis_label(s, 2, 0), "type=circle;size=0.08");
    double x = 0;
    CU_ASSERT(dp_sweep_axis_number(s, 0, 2, &x) && x == 0.9);
    CU_ASSERT(!dp_sweep_axis_number(s, 1, 0, &x));
    /* The first axis varies slowest: point 7 = k_noi[1], delay_on[1], shape[1]. */
    CU_ASSERT_EQUAL(dp_sweep_point_value(s, 7, 0), 1);
    CU_ASSERT_EQUAL(dp_sweep_point_value(s, 7, 1), 1);
    CU_ASSERT_EQUAL(dp_sweep_point_value(s, 7, 2), 1);
    CU_ASSERT_EQUAL(dp_sweep_point_value(s, 4, 1), 0);
    CU_ASSERT_EQUAL(dp_sweep_point_value(s, 4, 2), 0);
    assert_cfg_equal_yaml(dp_sweep_point_config(s, 7),
                          "experiment: {iterations: 500, runs: 2}\ncerebellum: {eta: 0.004, k_noi: 0.3}\n"
                          "teacher: {delay_on: [0.4, 0.1]}\nshape: {type: square, size: 0.1}\n",
                          __LINE__);
    assert_cfg_equal_yaml(dp_sweep_point_config(s, 0),
                          "experiment: {iterations: 500, runs: 2}\ncerebellum: {eta: 0.004, k_noi: 0.1}\n"
                          "teacher: {delay_on: [0.2, 0.05]}\nshape: {type: circle, size: 0.08}\n",
                          __LINE__);
    dp_sweep_free(s);

    /* base: relative to the spec's folder; no axes is one point. */
    char path[512];
    snprintf(path, sizeof path, "%s/base.yaml", tmp);
    write_text(path, "cerebellum: {k_noi: 0.7}\nexperiment: {runs: 4}\n");
    s = load_spec("based.yaml", "base: base.yaml\nset: {experiment.runs: 2}\n", &err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s);
    CU_ASSERT_EQUAL(dp_sweep_n_points(s), 1);
    assert_cfg_equal_yaml(dp_sweep_point_config(s, 0), "cerebellum: {k_noi: 0.7}\nexperiment: {runs: 2}\n", __LINE__);
    dp_sweep_free(s);
}

typedef struct {
    const char *text;
    unsigned long line, col;
    const char *fragment;
} bad_spec_t;

static void test_spec_errors(void)
{
    static const bad_spec_t cases[] = {
        {"axes:\n  cerebellum.k_noi: [0.1, 2.5]\n", 2, 27, "point 1 (cerebellum.k_noi=2.5): cerebellum.k_noi: 2.5 is"},
        {"axes:\n  cerebellum.k_nio: [0.1]\n", 2, 3, "unknown key 'k_nio' in cerebellum"},
        {"axes:\n  cerebellum.k_noi: 0.1\n", 2, 21, "expected a list of values"},
        {"axes:\n  cerebellum.k_noi: []\n", 2, 21, "the list of values is empty"},
        {"axes:\n  cerebellum.k_noi: [0.1]\n  cerebellum.k_noi: [0.2]\n", 3, 3, "duplicate key 'cerebellum.k_noi'"},
        {"axis:\n  cerebellum.k_noi: [0.1]\n", 1, 1, "unknown key 'axis'"},
        {"axes: [1, 2\n", 2, 1, "YAML syntax error"},
        {"base: missing.yaml\n", 1, 7, "base: "},
        {"set:\n  experiment: {iterations: 100}\naxes:\n  teacher.stop_at: [50, 500]\n", 4, 25,
         "point 1 (teacher.stop_at=500): teacher.stop_at = 500 is after the last iteration"},
        {"set:\n  experiment: {runs: 0}\naxes:\n  cerebellum.k_noi: [0.1]\n", 2, 22, "experiment.runs: 0 is out of"},
        {"axes:\n  shape:\n    - type: circle\n      size: 2\n", 4, 13, "shape.size: 2 is out of range"},
        {"", 1, 1, "empty"},
        {"[1, 2]\n", 1, 1, "must be a map"},
        {"axes:\n  cerebellum.k_noi: *x\n", 2, 21, "aliases"},
        {"keep: all\n", 1, 7, "keep: expected summary or traces"},
        {"axes: {cerebellum.k_noi: [0.1]}\nsample: {method: lhs, points: 4}\nranges: {cerebellum.eta: [0, 1]}\n", 2, 1,
         "a grid (axes:) or a sample"},
        {"sample: {method: lhs, points: 4}\n", 1, 1, "sample: and ranges: go together"},
        {"sample: {method: halton, points: 4}\nranges: {cerebellum.eta: [0, 0.1]}\n", 1, 18, "lhs, random or sobol"},
        {"sample: {method: lhs, points: 2.5}\nranges: {cerebellum.eta: [0, 0.1]}\n", 1, 31, "whole number"},
        {"sample: {method: lhs, points: 4}\nranges:\n  shape.size: [0.05, 0.1]\n", 3, 3, "not a numeric"},
        {"sample: {method: lhs, points: 4}\nranges:\n  teacher.delay_on: [0.1, 0.5]\n", 3, 3, "name one element"},
        {"sample: {method: lhs, points: 4}\nranges:\n  teacher.delay_on[2]: [0.1, 0.5]\n", 3, 3, "has 2 elements"},
        {"sample: {method: lhs, points: 4}\nranges:\n  cerebellum.eta: [0, 0.1, log]\n", 3, 20,
         "log range needs lo > 0"},
        {"sample: {method: lhs, points: 4}\nranges:\n  cerebellum.eta: [0.1, 0.01]\n", 3, 20, "lo must be below hi"},
        {"sample: {method: lhs, points: 4}\nranges:\n  cerebellum.eta: [0.01, 0.1, lin]\n", 3, 31, "only be log"},
        /* A drawn value out of the key's own range: the point, its drawn value, at the range. */
        {"sample: {method: sobol, points: 4, seed: 3}\nranges:\n  cerebellum.k_noi: [1.0, 3.0]\n", 3, 21,
         "cerebellum.k_noi="},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        dp_error_t err;
        dp_sweep_t *s = load_spec("bad.yaml", cases[i].text, &err);
        CU_ASSERT_PTR_NULL(s);
        if (s) {
            dp_sweep_free(s);
            continue;
        }
        bool ok = err.line == cases[i].line && err.column == cases[i].col && strstr(err.message, cases[i].fragment) &&
                  strstr(err.file, "bad.yaml");
        if (!ok)
            fprintf(stderr, "\n  case %zu: got %s:%lu:%lu: %s\n", i, err.file, err.line, err.column, err.message);
        CU_ASSERT(ok);
    }
}

/* ---- running ---- */

typedef struct {
    size_t calls, done, total, skipped, failed;
} seen_t;

static void on_progress(void *ctx, size_t done, size_t total, size_t skipped, size_t failed)
{
    seen_t *s = ctx;
    s->calls++;
    s->done = done;
    s->total = total;
    s->skipped = skipped;
    s->failed = failed;
}

static long long mtime_ns(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return -1;
    return (long long)st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec;
}

static void test_run_equals_paint_sim(void)
{
    char paint_sim[512], out[512], path[600], cmd[2048];
    dp_error_t why;
    snprintf(paint_sim, sizeof paint_sim, "%s/paint_sim", dp_test_bin());
    snprintf(out, sizeof out, "%s/run", tmp);
    dp_error_t err;
    dp_sweep_t *s = load_spec("run.yaml",
                              "keep: traces\nset:\n  experiment: {iterations: 150, runs: 2, seed: 7}\n"
                              "axes:\n  cerebellum.k_noi: [0.0, 0.9]\n  cerebellum.eta: [0.002, 0.01]\n",
                              &err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s);
    dp_sweep_plan_t plan = {paint_sim, 0};
    seen_t seen = {0};
    dp_sweep_run_t run = {2, on_progress, &seen, NULL};
    int rc = dp_sweep_run_local(s, out, &plan, &run, &why);
    if (rc)
        dp_error_print(stderr, NULL, &why);
    CU_ASSERT_EQUAL_FATAL(rc, 0);
    CU_ASSERT_EQUAL(seen.done, 4);
    CU_ASSERT_EQUAL(seen.skipped, 0);
    CU_ASSERT_EQUAL(seen.failed, 0);
    CU_ASSERT_EQUAL(dp_sweep_gather(s, out, &why), 0);

    /* Point 2 (k_noi 0.9, eta 0.002) against paint_sim on a config written by hand. */
    snprintf(path, sizeof path, "%s/direct.yaml", tmp);
    write_text(path, "experiment: {iterations: 150, runs: 2, seed: 7}\ncerebellum: {k_noi: 0.9, eta: 0.002}\n");
    snprintf(cmd, sizeof cmd, "'%s' --config '%s' --out '%s/direct' --no-render --quiet", paint_sim, path, tmp);
    CU_ASSERT_EQUAL_FATAL(dp_test_sh(cmd, NULL, 0, NULL), 0);
    char a[700], b[700];
    snprintf(a, sizeof a, "%s/direct/summary.csv", tmp);
    dp_sweep_point_dir(s, out, 2, path, sizeof path);
    CU_ASSERT(strstr(path, "/points/0002") != NULL);
    snprintf(b, sizeof b, "%s/summary.csv", path);
    CU_ASSERT(dp_test_files_equal(a, b));
    snprintf(a, sizeof a, "%s/direct/trace_adaptive_1.csv", tmp);
    snprintf(b, sizeof b, "%s/trace_adaptive_1.csv", path);
    CU_ASSERT(dp_test_files_equal(a, b));

    /* sweep.csv: header, then point 2's rows are its summary rows behind the axis values. */
    snprintf(path, sizeof path, "%s/sweep.csv", out);
    FILE *f = fopen(path, "r");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    char line[1024];
    CU_ASSERT_PTR_NOT_NULL(fgets(line, sizeof line, f));
    CU_ASSERT(strncmp(line, "point,cerebellum.k_noi,cerebellum.eta,condition,run,seed,", 57) == 0);
    int rows = 0, point2 = 0;
    while (fgets(line, sizeof line, f)) {
        rows++;
        if (strncmp(line, "2,0.9,0.002,", 12) == 0)
            point2++;
    }
    fclose(f);
    CU_ASSERT_EQUAL(rows, 4 * 2 * 2);
    CU_ASSERT_EQUAL(point2, 4);

    /* A rerun does no work: every point skipped, no file rewritten. */
    char sum0[700];
    dp_sweep_point_dir(s, out, 0, path, sizeof path);
    snprintf(sum0, sizeof sum0, "%s/summary.csv", path);
    long long t0 = mtime_ns(sum0);
    memset(&seen, 0, sizeof seen);
    CU_ASSERT_EQUAL(dp_sweep_run_local(s, out, &plan, &run, &why), 0);
    CU_ASSERT_EQUAL(seen.skipped, 4);
    CU_ASSERT_EQUAL(seen.done, 4);
    CU_ASSERT_EQUAL(seen.calls, 1);
    CU_ASSERT_EQUAL(mtime_ns(sum0), t0);

    /* An interrupted sweep finishes only the rest, with the same result. */
    char sweep_before[700], saved[700];
    snprintf(sweep_before, sizeof sweep_before, "%s/sweep.csv", out);
    snprintf(saved, sizeof saved, "%s/sweep_first.csv", tmp);
    snprintf(cmd, sizeof cmd, "cp '%s' '%s'", sweep_before, saved);
    CU_ASSERT_EQUAL(system(cmd), 0);
    dp_sweep_point_dir(s, out, 3, path, sizeof path);
    snprintf(b, sizeof b, "%s/summary.csv", path);
    CU_ASSERT_EQUAL(remove(b), 0);
    CU_ASSERT(!dp_sweep_point_done(s, out, 3));
    CU_ASSERT_EQUAL(dp_sweep_gather(s, out, &why), -1);
    CU_ASSERT(strstr(why.message, "1 of 4 points are not done") != NULL);
    memset(&seen, 0, sizeof seen);
    CU_ASSERT_EQUAL(dp_sweep_run_local(s, out, &plan, &run, &why), 0);
    CU_ASSERT_EQUAL(seen.skipped, 3);
    CU_ASSERT_EQUAL(seen.done, 4);
    CU_ASSERT_EQUAL(mtime_ns(sum0), t0);
    CU_ASSERT_EQUAL(dp_sweep_gather(s, out, &why), 0);
    CU_ASSERT(dp_test_files_equal(sweep_before, saved));
    dp_sweep_free(s);

    /* Another spec into the same folder is refused: its points' configs differ. */
    s = load_spec("other.yaml",
                  "set:\n  experiment: {iterations: 150, runs: 2, seed: 8}\n"
                  "axes:\n  cerebellum.k_noi: [0.0, 0.9]\n  cerebellum.eta: [0.002, 0.01]\n",
                  &err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s);
    CU_ASSERT_EQUAL(dp_sweep_plan(s, out, &plan, &why), -1);
    CU_ASSERT(strstr(why.message, "holds another config") != NULL);
    CU_ASSERT(strstr(why.file, "config.yaml") != NULL); /* the path is the position, not part of the message */
    dp_sweep_free(s);
}

/* Stops the sweep once the first point is done, as paint_sweep's signal handler would. */
static volatile sig_atomic_t stop_flag;
static void stop_after_first(void *ctx, size_t done, size_t total, size_t skipped, size_t failed)
{
    on_progress(ctx, done, total, skipped, failed);
    if (done >= 1)
        stop_flag = 1;
}

static void test_stop(void)
{
    char paint_sim[512], out[512];
    dp_error_t why;
    snprintf(paint_sim, sizeof paint_sim, "%s/paint_sim", dp_test_bin());
    snprintf(out, sizeof out, "%s/stop", tmp);
    dp_error_t err;
    dp_sweep_t *s = load_spec("stop.yaml",
                              "set: {experiment: {iterations: 100, runs: 1}}\n"
                              "axes: {cerebellum.k_noi: [0.1, 0.2, 0.3]}\n",
                              &err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s);
    dp_sweep_plan_t plan = {paint_sim, 0};
    seen_t seen = {0};
    stop_flag = 0;
    dp_sweep_run_t run = {1, stop_after_first, &seen, &stop_flag};
    CU_ASSERT_EQUAL(dp_sweep_run_local(s, out, &plan, &run, &why), -1);
    CU_ASSERT(strstr(why.message, "stopped with 1 of 3 points done") != NULL);
    CU_ASSERT(dp_sweep_point_done(s, out, 0));
    CU_ASSERT(!dp_sweep_point_done(s, out, 1));
    CU_ASSERT(!dp_sweep_point_done(s, out, 2));
    /* The next run finishes the rest. */
    memset(&seen, 0, sizeof seen);
    dp_sweep_run_t again = {1, on_progress, &seen, NULL};
    CU_ASSERT_EQUAL(dp_sweep_run_local(s, out, &plan, &again, &why), 0);
    CU_ASSERT_EQUAL(seen.skipped, 1);
    CU_ASSERT_EQUAL(seen.done, 3);
    dp_sweep_free(s);
}

static void nap_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    while (nanosleep(&ts, &ts) != 0)
        ;
}

/* 1 when path exists; waits for it up to timeout_s (polling every 2 ms). */
static int wait_for(const char *path, double timeout_s)
{
    for (double t = 0; t < timeout_s; t += 0.002) {
        if (access(path, F_OK) == 0)
            return 1;
        nap_ms(2);
    }
    return access(path, F_OK) == 0;
}

/* 1 when the folder holds a temporary of dp_atomic_open (NAME.tmp.PID): a file being written now. */
static int has_temporary(const char *dir)
{
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "ls '%s' 2>/dev/null | grep -q '\\.tmp\\.[0-9]*$'", dir);
    return system(cmd) == 0;
}

/* argv run in a process group of its own (so that a kill reaches its children too); the group's id, or -1. */
static pid_t spawn_group(char *const argv[])
{
    prctl(PR_SET_CHILD_SUBREAPER, 1);
    pid_t pid = fork();
    if (pid == 0) {
        setpgid(0, 0);
        int null = open("/dev/null", O_WRONLY);
        if (null >= 0) {
            dup2(null, 1);
            dup2(null, 2);
        }
        execv(argv[0], argv);
        _exit(127);
    }
    if (pid > 0)
        setpgid(pid, pid); /* also here: the group exists before the parent signals it */
    return pid;
}

/*
 * SIGKILL to the whole group, and every process of it reaped: the test is their subreaper (spawn_group), so that a
 * killed paint_sim does not linger as a zombie, whose pid would still look alive to the next run's cleanup of
 * temporaries. Bounded: SIGKILL cannot be caught.
 */
static void kill_group(pid_t pgid)
{
    kill(-pgid, SIGKILL);
    int status;
    while (waitpid(-pgid, &status, 0) > 0 || errno == EINTR)
        ;
}

/*
 * paint_sim killed before its last file: blocked writing --save-weights into a FIFO nobody reads (after
 * config.yaml), then SIGKILLed. summary.csv, written last, is not there, so a sweep would redo the point.
 */
static void test_killed_run_not_done(void)
{
    char out[600], fifo[600], cfgp[600], summary[700], config[700];
    snprintf(out, sizeof out, "%s/killed_run", tmp);
    snprintf(fifo, sizeof fifo, "%s/weights.fifo", tmp);
    snprintf(cfgp, sizeof cfgp, "%s/killed_run.yaml", tmp);
    CU_ASSERT_EQUAL_FATAL(mkdir(out, 0777), 0);
    CU_ASSERT_EQUAL_FATAL(mkfifo(fifo, 0600), 0);
    write_text(cfgp, "experiment: {iterations: 200, runs: 1}\n");
    snprintf(summary, sizeof summary, "%s/summary.csv", out);
    snprintf(config, sizeof config, "%s/config.yaml", out);
    char paint_sim[512];
    snprintf(paint_sim, sizeof paint_sim, "%s/paint_sim", dp_test_bin());
    char *argv[] = {paint_sim, "--config", cfgp, "--out", out, "--no-render", "--quiet", "--save-weights", fifo, NULL};
    pid_t pg = spawn_group(argv);
    CU_ASSERT_FATAL(pg > 0);
    const int reached = wait_for(config, 20.0); /* then it opens the FIFO, and waits there for a reader */
    nap_ms(200);
    kill_group(pg);
    CU_ASSERT(reached);
    CU_ASSERT(access(summary, F_OK) != 0);
    dp_config_t c;
    dp_config_default(&c);
    dp_error_t e;
    CU_ASSERT_EQUAL(dp_config_load_file(&c, config, &e), 0); /* what is there is whole */
    CU_ASSERT_EQUAL(c.iterations, 200);
    remove(fifo);
}

/*
 * A real kill: paint_sweep and its paint_sim SIGKILLed while point 1 is being written (its temporaries
 * exist), rerun in the same folder, and the result compared with a fresh sweep's, file by file, byte for
 * byte (jobs.txt and slurm.sh name their folder: compared with it replaced).
 */
static void test_sweep_killed_resumes(void)
{
    char spec[600], fresh[600], killed[600], p0[700], p1[700], cmd[4096];
    snprintf(spec, sizeof spec, "%s/kill.yaml", tmp);
    write_text(
        spec,
        "keep: traces\nset: {experiment: {iterations: 1500, runs: 1}}\naxes: {cerebellum.k_noi: [0.1, 0.2, 0.3]}\n");
    snprintf(fresh, sizeof fresh, "%s/kill_fresh", tmp);
    snprintf(killed, sizeof killed, "%s/kill_resumed", tmp);
    char paint_sweep[512];
    snprintf(paint_sweep, sizeof paint_sweep, "%s/paint_sweep", dp_test_bin());
    snprintf(cmd, sizeof cmd, "'%s' --spec '%s' --out '%s' --jobs 1 --quiet", paint_sweep, spec, fresh);
    CU_ASSERT_EQUAL_FATAL(dp_test_sh(cmd, NULL, 0, NULL), 0);

    char *argv[] = {paint_sweep, "--spec", spec, "--out", killed, "--jobs", "1", "--quiet", NULL};
    pid_t pg = spawn_group(argv);
    CU_ASSERT_FATAL(pg > 0);
    snprintf(p0, sizeof p0, "%s/points/0000/summary.csv", killed);
    snprintf(p1, sizeof p1, "%s/points/0001", killed);
    int mid = wait_for(p0, 30.0);
    for (double t = 0; mid && !has_temporary(p1) && t < 30.0; t += 0.002)
        nap_ms(2);
    mid = mid && has_temporary(p1);
    kill_group(pg);
    CU_ASSERT_FATAL(mid); /* killed in the middle of point 1 */
    snprintf(cmd, sizeof cmd, "%s/summary.csv", p1);
    CU_ASSERT(access(cmd, F_OK) != 0);

    snprintf(cmd, sizeof cmd, "'%s' --spec '%s' --out '%s' --jobs 1 --quiet", paint_sweep, spec, killed);
    CU_ASSERT_EQUAL_FATAL(dp_test_sh(cmd, NULL, 0, NULL), 0);
    /* The same files, the same bytes; no temporary left. */
    snprintf(cmd, sizeof cmd,
             "cd '%s' && find . -type f | sort > ../kill_fresh.list && cd '%s' && find . -type f | sort > "
             "../kill_resumed.list && cmp ../kill_fresh.list ../kill_resumed.list && "
             "while read -r f; do case $f in ./jobs.txt|./slurm.sh) "
             "sed 's|%s|DIR|g' '%s'/$f > ../a.txt; sed 's|%s|DIR|g' $f > ../b.txt; cmp ../a.txt ../b.txt ;; "
             "*) cmp '%s'/$f $f ;; esac >&2 || exit 1; done < ../kill_fresh.list",
             fresh, killed, fresh, fresh, killed, fresh);
    char line[512] = "";
    const int same = dp_test_sh(cmd, line, sizeof line, NULL) == 0;
    if (!same)
        printf("\n    differs: %s", line);
    CU_ASSERT(same);
}

static void test_plan_files(void)
{
    char paint_sim[512], out[512], path[700];
    dp_error_t why;
    snprintf(paint_sim, sizeof paint_sim, "%s/paint_sim", dp_test_bin());
    snprintf(out, sizeof out, "%s/plan", tmp);
    dp_error_t err;
    dp_sweep_t *s = load_spec("plan.yaml", "axes:\n  cerebellum.k_noi: [0.1, 0.2, 0.3, 0.4, 0.5]\n", &err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s);
    dp_sweep_plan_t plan = {paint_sim, 2};
    CU_ASSERT_EQUAL_FATAL(dp_sweep_plan(s, out, &plan, &why), 0);
    snprintf(path, sizeof path, "%s/jobs.txt", out);
    FILE *f = fopen(path, "r");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    char line[4096];
    int n = 0;
    while (fgets(line, sizeof line, f)) {
        n++;
        CU_ASSERT(strncmp(line, "test -f '/", 10) == 0);
        CU_ASSERT(strstr(line, "/paint_sim' --config '/") != NULL);
        /* More than one point: summaries only by default. */
        CU_ASSERT(strstr(line, " --no-render --quiet --jobs 1 --trace none\n") != NULL);
    }
    fclose(f);
    CU_ASSERT_EQUAL(n, 5);
    CU_ASSERT_EQUAL(dp_sweep_keep(s), DP_SWEEP_KEEP_SUMMARY);
    CU_ASSERT(!dp_sweep_keep_given(s));
    snprintf(path, sizeof path, "%s/slurm.sh", out);
    f = fopen(path, "r");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    int array = 0;
    while (fgets(line, sizeof line, f))
        array += strcmp(line, "#SBATCH --array=0-2\n") == 0; /* 5 points in chunks of 2 */
    fclose(f);
    CU_ASSERT_EQUAL(array, 1);
    /* The point's config.yaml is the merged config. */
    dp_sweep_point_dir(s, out, 4, path, sizeof path);
    strcat(path, "/config.yaml");
    dp_config_t c;
    dp_config_default(&c);
    CU_ASSERT_EQUAL(dp_config_load_file(&c, path, &err), 0);
    CU_ASSERT_EQUAL(c.k_noi, 0.5);
    CU_ASSERT(!dp_sweep_point_done(s, out, 1));
    dp_sweep_free(s);
}

/* ---- sampling ---- */

static double label_number(const dp_sweep_t *s, size_t axis, size_t point)
{
    return strtod(dp_sweep_axis_label(s, axis, dp_sweep_point_value(s, point, axis)), NULL);
}

/* Each of the n equal strata of [0, 1) holds exactly one of the n values t[p]. */
static bool stratified(const double *t, size_t n)
{
    int hit[256] = {0};
    for (size_t p = 0; p < n; p++) {
        if (!(t[p] >= 0 && t[p] < 1))
            return false;
        hit[(size_t)(t[p] * (double)n)]++;
    }
    for (size_t k = 0; k < n; k++)
        if (hit[k] != 1)
            return false;
    return true;
}

#define SAMPLE_SPEC(method, points, seed)                                                                              \
    "set:\n  teacher.delay_on: [0.4, 0.07]\n"                                                                          \
    "sample: {method: " method ", points: " points ", seed: " seed "}\n"                                               \
    "ranges:\n"                                                                                                        \
    "  cerebellum.k_noi: [0.1, 1.5]\n"                                                                                 \
    "  cerebellum.eta: [0.0005, 0.05, log]\n"                                                                          \
    "  cerebellum.replicas: [2, 9]\n"                                                                                  \
    "  teacher.commit: [0, 1]\n"                                                                                       \
    "  teacher.delay_on[0]: [0.1, 0.5]\n"

static void test_sample_lhs(void)
{
    dp_error_t err;
    dp_sweep_t *s = load_spec("lhs.yaml", SAMPLE_SPEC("lhs", "16", "11"), &err);
    if (!s)
        fprintf(stderr, "\n  %s:%lu:%lu: %s\n", err.file, err.line, err.column, err.message);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s);
    CU_ASSERT_EQUAL(dp_sweep_method(s), DP_SWEEP_LHS);
    CU_ASSERT_EQUAL_FATAL(dp_sweep_n_points(s), 16);
    CU_ASSERT_EQUAL_FATAL(dp_sweep_n_axes(s), 5);
    CU_ASSERT_STRING_EQUAL(dp_sweep_axis_key(s, 4), "teacher.delay_on[0]");
    double lin[16], lg[16], dl[16];
    int per_integer[10] = {0}, trues = 0;
    for (size_t p = 0; p < 16; p++) {
        const dp_config_t *c = dp_sweep_point_config(s, p);
        double k = label_number(s, 0, p), eta = label_number(s, 1, p), r = label_number(s, 2, p);
        /* The merged config holds the drawn values. */
        CU_ASSERT_EQUAL(c->k_noi, k);
        CU_ASSERT_EQUAL(c->eta, eta);
        CU_ASSERT_EQUAL(c->replicas, (int)r);
        CU_ASSERT_EQUAL(c->delay_on[0], label_number(s, 4, p));
        CU_ASSERT_EQUAL(c->delay_on[1], 0.07); /* the element not sampled keeps set's value */
        CU_ASSERT(k >= 0.1 && k <= 1.5 && eta >= 0.0005 && eta <= 0.05);
        /* An integer key gets integers, each of 2..9 equally often (16 strata over 8 cells: twice). */
        CU_ASSERT(r == (double)(int)r && r >= 2 && r <= 9);
        if (r >= 2 && r <= 9)
            per_integer[(int)r]++;
        const char *b = dp_sweep_axis_label(s, 3, p);
        CU_ASSERT(strcmp(b, "true") == 0 || strcmp(b, "false") == 0);
        trues += strcmp(b, "true") == 0;
        CU_ASSERT_EQUAL(c->teacher_commit, strcmp(b, "true") == 0);
        /* Every dimension's marginal is stratified: linear in k_noi and delay_on[0], in log for eta. */
        lin[p] = (k - 0.1) / 1.4;
        lg[p] = log(eta / 0.0005) / log(100.0);
        dl[p] = (label_number(s, 4, p) - 0.1) / 0.4;
    }
    CU_ASSERT(stratified(lin, 16));
    CU_ASSERT(stratified(lg, 16));
    CU_ASSERT(stratified(dl, 16));
    for (int r = 2; r <= 9; r++)
        CU_ASSERT_EQUAL(per_integer[r], 2);
    CU_ASSERT_EQUAL(trues, 8);

    /* Reproducible from the seed: the same labels again; another seed, other points. */
    dp_sweep_t *again = load_spec("lhs.yaml", SAMPLE_SPEC("lhs", "16", "11"), &err);
    dp_sweep_t *other = load_spec("lhs.yaml", SAMPLE_SPEC("lhs", "16", "12"), &err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(again);
    CU_ASSERT_PTR_NOT_NULL_FATAL(other);
    int same = 0, differ = 0;
    for (size_t p = 0; p < 16; p++)
        for (size_t a = 0; a < 5; a++) {
            same += strcmp(dp_sweep_axis_label(s, a, p), dp_sweep_axis_label(again, a, p)) == 0;
            differ += strcmp(dp_sweep_axis_label(s, a, p), dp_sweep_axis_label(other, a, p)) != 0;
        }
    CU_ASSERT_EQUAL(same, 80);
    CU_ASSERT(differ > 40);
    /* The values of seed 11 themselves (PCG32 and the transform are integer and IEEE arithmetic: any machine). */
    CU_ASSERT_STRING_EQUAL(dp_sweep_axis_label(s, 0, 0), "0.52474");
    CU_ASSERT_STRING_EQUAL(dp_sweep_axis_label(s, 1, 0), "0.00757702");
    CU_ASSERT_STRING_EQUAL(dp_sweep_axis_label(s, 4, 15), "0.300276");
    dp_sweep_free(again);
    dp_sweep_free(other);
    dp_sweep_free(s);
}

static void test_sample_sobol_random(void)
{
    dp_error_t err;
    dp_sweep_t *s = load_spec("sobol.yaml", SAMPLE_SPEC("sobol", "32", "5"), &err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s);
    CU_ASSERT_EQUAL(dp_sweep_method(s), DP_SWEEP_SOBOL);
    /* Sobol: the first 2^k points fall one in each of 2^k equal intervals of every dimension. */
    double lin[32], lg[32], dl[32];
    for (size_t p = 0; p < 32; p++) {
        lin[p] = (label_number(s, 0, p) - 0.1) / 1.4;
        lg[p] = log(label_number(s, 1, p) / 0.0005) / log(100.0);
        dl[p] = (label_number(s, 4, p) - 0.1) / 0.4;
    }
    CU_ASSERT(stratified(lin, 32) && stratified(lin, 16) && stratified(lin, 8));
    CU_ASSERT(stratified(lg, 32) && stratified(lg, 4));
    CU_ASSERT(stratified(dl, 32) && stratified(dl, 16));
    /* The first two dimensions together are a (0, 5, 2)-net: every box 2^-a by 2^-(5-a) holds one point. */
    for (int a = 0; a <= 5; a++) {
        int box[32] = {0};
        bool one_each = true;
        for (size_t p = 0; p < 32; p++)
            box[(int)(lin[p] * (1 << a)) * (1 << (5 - a)) + (int)(lg[p] * (1 << (5 - a)))]++;
        for (int b = 0; b < 32; b++)
            one_each = one_each && box[b] == 1;
        CU_ASSERT(one_each);
    }
    dp_sweep_free(s);

    s = load_spec("random.yaml", SAMPLE_SPEC("random", "200", "5"), &err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s);
    CU_ASSERT_EQUAL(dp_sweep_method(s), DP_SWEEP_RANDOM);
    int below_mid = 0, below_gmean = 0;
    for (size_t p = 0; p < 200; p++) {
        double k = label_number(s, 0, p), eta = label_number(s, 1, p);
        CU_ASSERT(k >= 0.1 && k <= 1.5 && eta >= 0.0005 && eta <= 0.05);
        below_mid += k < 0.8;
        below_gmean += eta < 0.005; /* log-uniform: half below the geometric mean, 0.5 % below the arithmetic */
    }
    CU_ASSERT(below_mid > 70 && below_mid < 130);
    CU_ASSERT(below_gmean > 70 && below_gmean < 130);
    dp_sweep_free(s);
}

/* A sampled sweep runs and gathers as a grid does: sweep.csv has the drawn values; summaries only. */
static void test_sample_run(void)
{
    char paint_sim[512], out[512], path[700];
    dp_error_t why;
    snprintf(paint_sim, sizeof paint_sim, "%s/paint_sim", dp_test_bin());
    snprintf(out, sizeof out, "%s/sampled", tmp);
    dp_error_t err;
    dp_sweep_t *s = load_spec("sampled.yaml",
                              "set: {experiment: {iterations: 60, runs: 1}}\n"
                              "sample: {method: lhs, points: 3, seed: 2}\n"
                              "ranges: {cerebellum.k_noi: [0.1, 1.0], cerebellum.replicas: [3, 8]}\n",
                              &err);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s);
    dp_sweep_plan_t plan = {paint_sim, 0};
    dp_sweep_run_t run = {2, NULL, NULL, NULL};
    CU_ASSERT_EQUAL_FATAL(dp_sweep_run_local(s, out, &plan, &run, &why), 0);
    CU_ASSERT_EQUAL_FATAL(dp_sweep_gather(s, out, &why), 0);
    dp_sweep_point_dir(s, out, 1, path, sizeof path);
    strcat(path, "/trace_adaptive_0.csv");
    CU_ASSERT(access(path, F_OK) != 0); /* keep: summary by default */
    snprintf(path, sizeof path, "%s/sweep.csv", out);
    FILE *f = fopen(path, "r");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    char line[1024], want[256];
    CU_ASSERT_PTR_NOT_NULL(fgets(line, sizeof line, f));
    CU_ASSERT(strncmp(line, "point,cerebellum.k_noi,cerebellum.replicas,condition,", 53) == 0);
    int found = 0;
    snprintf(want, sizeof want, "2,%s,%s,", dp_sweep_axis_label(s, 0, 2), dp_sweep_axis_label(s, 1, 2));
    while (fgets(line, sizeof line, f))
        found += strncmp(line, want, strlen(want)) == 0;
    fclose(f);
    CU_ASSERT_EQUAL(found, 2); /* two conditions, one run */
    dp_sweep_free(s);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite o = CU_add_suite("dp_config_override", NULL, NULL);
    CU_add_test(o, "values at dotted keys, nested maps, several at once", test_override_values);
    CU_add_test(o, "errors at their place in the file", test_override_errors);
    CU_pSuite s = CU_add_suite("sweep", suite_init, NULL);
    CU_add_test(s, "spec: grid order, labels, merged configs", test_spec_grid);
    CU_add_test(s, "spec: errors with FILE:LINE:COLUMN, point and key", test_spec_errors);
    CU_add_test(s, "plan: jobs.txt, slurm.sh, the points' configs", test_plan_files);
    CU_add_test(s, "a point == paint_sim; rerun does no work; interrupted sweep finishes", test_run_equals_paint_sim);
    CU_add_test(s, "a stopped sweep ends its points and finishes on the next run", test_stop);
    CU_add_test(s, "paint_sim killed before its last file: the point is not done", test_killed_run_not_done);
    CU_add_test(s, "sweep SIGKILLed mid-point, rerun: the same bytes as a fresh sweep", test_sweep_killed_resumes);
    CU_add_test(s, "sample lhs: within ranges, stratified marginals, integers, log, reproducible", test_sample_lhs);
    CU_add_test(s, "sample sobol and random: stratified, within ranges, log-uniform", test_sample_sobol_random);
    CU_add_test(s, "a sampled sweep runs and gathers the drawn values", test_sample_run);
    return dp_cu_run();
}
