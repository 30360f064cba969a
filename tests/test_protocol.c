/* CUnit suite of src/protocol: summary.csv's one writer, the protocol runner's results and files, its report. */
#include <CUnit/CUnit.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>

#include "dacpaint/config.h"
#include "dacpaint/file_read.h"
#include "dacpaint/protocol.h"
#include "dacpaint/config_map.h"
#include "dacpaint/render.h"
#include "support/cu_run.h"
#include "support/skip.h"
#include "support/tmpdir.h"

/* The header as docs/interfaces spells it, written out here rather than taken from the library. */
static const char interface_header[] = "condition,run,seed,iterations,us_episodes,us_width_mean,us_width_std,us_frac,"
                                       "us_frac_first,us_frac_last,outside_frac,coverage,spill,anticipations,"
                                       "first_anticipation,rim_coverage"; /* rim_coverage: interfaces.md, issue #23 */

static void small_config(dp_config_t *cfg)
{
    dp_config_default(cfg);
    cfg->iterations = 300;
    cfg->runs = 3;
}

/* The header is the interface's, and the column names are its fields, in order. */
static void test_summary_header(void)
{
    CU_ASSERT_STRING_EQUAL(dp_summary_header(), interface_header);
    char joined[512] = "";
    for (size_t i = 0; i < DP_SUMMARY_N_COLUMNS; ++i) {
        CU_ASSERT_PTR_NOT_NULL_FATAL(dp_summary_column(i));
        strcat(joined, dp_summary_column(i));
        if (i + 1 < DP_SUMMARY_N_COLUMNS)
            strcat(joined, ",");
    }
    CU_ASSERT_STRING_EQUAL(joined, interface_header);
    CU_ASSERT_PTR_NULL(dp_summary_column(DP_SUMMARY_N_COLUMNS));
}

/* A row: the condition's name, run, seed, then every metric at 6 decimals and the counts as integers. */
static void test_summary_row(void)
{
    dp_metrics_t m = {.iterations = 3000, .us_episodes = 12, .us_width_mean = 7.25, .us_width_std = 1.0 / 3.0,
                      .us_frac = 0.5, .us_frac_first = 0.125, .us_frac_last = 0.0625, .outside_frac = 0.1,
                      .coverage = 0.75, .spill = 0.2, .anticipations = 40, .first_anticipation = -1,
                      .rim_coverage = 0.625};
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    CU_ASSERT_FATAL(f != NULL);
    CU_ASSERT_EQUAL(dp_summary_write_row(f, DP_COND_ADAPTIVE, 4, 5, &m), 0);
    fclose(f);
    CU_ASSERT_STRING_EQUAL(text, "adaptive,4,5,3000,12,7.250000,0.333333,0.500000,0.125000,0.062500,0.100000,"
                                 "0.750000,0.200000,40,-1,0.625000\n");
    free(text);
}

static char *summary_text(const dp_protocol_result_t *res)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    CU_ASSERT_FATAL(f != NULL);
    CU_ASSERT_EQUAL(dp_summary_write(f, res), 0);
    fclose(f);
    return text;
}

/* The finished hook: called once per run, with every index. */
typedef struct {
    int calls[8];
} seen_t;

static void on_finished(void *ctx, long index, const dp_run_t *r)
{
    seen_t *s = ctx;
    CU_ASSERT(index >= 0 && index < 8 && r != NULL);
    if (index >= 0 && index < 8)
        __atomic_fetch_add(&s->calls[index], 1, __ATOMIC_RELAXED);
}

/*
 * No file: both conditions, 3 runs each, on 1 and on 3 jobs: the same metrics and summary, the traces kept, the
 * hook called once per run, the last adaptive run's weights and state, the caller's SIGINT handler left alone.
 */
static void test_run_in_memory(void)
{
    dp_config_t cfg;
    small_config(&cfg);
    dp_protocol_def_t d;
    dp_protocol_def_default(&d);
    CU_ASSERT(d.traces == 1 && d.render == 1 && d.signals == 1 && d.jobs == 0 && d.out_dir == NULL);
    d.keep_traces = 1;
    d.signals = 0;
    seen_t seen;
    memset(&seen, 0, sizeof seen);
    d.finished = on_finished;
    d.finished_ctx = &seen;
    struct sigaction before, after;
    sigaction(SIGINT, NULL, &before);
    dp_protocol_result_t one, three;
    dp_error_t err;
    d.jobs = 1;
    CU_ASSERT_EQUAL_FATAL(dp_protocol_run(&cfg, &d, &one, &err), 0);
    d.jobs = 3;
    CU_ASSERT_EQUAL_FATAL(dp_protocol_run(&cfg, &d, &three, &err), 0);
    sigaction(SIGINT, NULL, &after);
    CU_ASSERT(before.sa_handler == after.sa_handler);
    for (int i = 0; i < 6; ++i)
        CU_ASSERT_EQUAL(seen.calls[i], 2);
    CU_ASSERT_EQUAL(one.n_conditions, 2);
    CU_ASSERT(one.conditions[0] == DP_COND_REACTIVE && one.conditions[1] == DP_COND_ADAPTIVE);
    CU_ASSERT(one.runs == 3 && one.iterations == 300 && one.seed == cfg.seed && one.signal == 0);
    CU_ASSERT_PTR_NOT_NULL_FATAL(one.traces);
    for (int i = 0; i < 6; ++i) {
        CU_ASSERT_EQUAL(one.traces[i].n, 300u);
        CU_ASSERT_EQUAL(one.metrics[i].iterations, 300);
        CU_ASSERT(memcmp(&one.metrics[i], &three.metrics[i], sizeof one.metrics[i]) == 0);
    }
    CU_ASSERT(one.n_weights > 0 && one.n_weights == three.n_weights);
    CU_ASSERT(memcmp(one.weights, three.weights, one.n_weights * sizeof one.weights[0]) == 0);
    CU_ASSERT(one.state_len > 0 && one.state_len == three.state_len);
    CU_ASSERT(one.state && three.state && memcmp(one.state, three.state, one.state_len) == 0);
    char *a = summary_text(&one), *b = summary_text(&three);
    CU_ASSERT_STRING_EQUAL(a, b);
    CU_ASSERT(strncmp(a, interface_header, strlen(interface_header)) == 0);
    CU_ASSERT_PTR_NOT_NULL(strstr(a, "\nreactive,0,"));
    CU_ASSERT_PTR_NOT_NULL(strstr(a, "\nadaptive,2,"));
    free(a);
    free(b);
    dp_protocol_result_free(&one);
    dp_protocol_result_free(&three);
    CU_ASSERT_PTR_NULL(one.metrics);
}

static int file_equals(const char *path, const char *text)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return strcmp(buf, text) == 0;
}

/* Into a folder without pictures: the traces, summary.csv (the result's), config.yaml and the saved state. */
static void test_run_into_folder(void)
{
    dp_config_t cfg;
    small_config(&cfg);
    cfg.runs = 2;
    cfg.run_reactive = 0;
    char dir[512], path[700];
    dp_error_t err;
    dp_test_tmpsub(dir, sizeof dir, "out");
    snprintf(path, sizeof path, "%s/deep/er", dir);
    CU_ASSERT_EQUAL_FATAL(dp_protocol_prepare_dir(path, &err), 0);
    dp_protocol_def_t d;
    dp_protocol_def_default(&d);
    d.out_dir = path;
    d.render = 0;
    d.signals = 0;
    char state_path[800];
    snprintf(state_path, sizeof state_path, "%s/weights.bin", dir);
    d.save_state = state_path;
    dp_protocol_result_t res;
    CU_ASSERT_EQUAL_FATAL(dp_protocol_run(&cfg, &d, &res, &err), 0);
    CU_ASSERT_PTR_NULL(res.traces); /* nothing kept without pictures */
    char file[900];
    struct stat st;
    for (int run = 0; run < 2; ++run) {
        snprintf(file, sizeof file, "%s/trace_adaptive_%d.csv", path, run);
        CU_ASSERT(stat(file, &st) == 0 && st.st_size > 0);
    }
    snprintf(file, sizeof file, "%s/trace_reactive_0.csv", path);
    CU_ASSERT(stat(file, &st) != 0);
    char *text = summary_text(&res);
    snprintf(file, sizeof file, "%s/summary.csv", path);
    CU_ASSERT(file_equals(file, text));
    free(text);
    snprintf(file, sizeof file, "%s/config.yaml", path);
    CU_ASSERT(stat(file, &st) == 0 && st.st_size > 0);
    CU_ASSERT(stat(state_path, &st) == 0 && (size_t)st.st_size == res.state_len);

    /* The saved state loads back (dp_protocol_check), and a truncated one is refused with its name. */
    d.state = res.state;
    d.state_len = res.state_len;
    d.state_name = state_path;
    CU_ASSERT_EQUAL(dp_protocol_check(&cfg, &d, &err), 0);
    d.state_len = 5;
    CU_ASSERT_EQUAL(dp_protocol_check(&cfg, &d, &err), -1);
    CU_ASSERT(strstr(err.message, state_path) == err.message && strstr(err.message, "not a saved cerebellum") != NULL);
    dp_protocol_result_free(&res);

    /* Only the reactive condition and a state to save: refused, after the other files. */
    cfg.run_reactive = 1;
    cfg.run_adaptive = 0;
    d.state = NULL;
    CU_ASSERT_EQUAL(dp_protocol_run(&cfg, &d, &res, &err), -1);
    CU_ASSERT_STRING_EQUAL(err.message, "--save-weights: no adaptive run to save");
    dp_protocol_result_free(&res);
}

/* The kept traces are bounded when pictures are asked for; without pictures nothing is kept, nothing refused. */
static void test_check_kept_rows(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    cfg.runs = 10000;
    cfg.iterations = 100000;
    dp_protocol_def_t d;
    dp_protocol_def_default(&d);
    d.out_dir = "unused";
    dp_error_t err;
    CU_ASSERT_EQUAL(dp_protocol_check(&cfg, &d, &err), -1);
    CU_ASSERT_PTR_NOT_NULL(strstr(err.message, "2000000000 trace rows to keep for the pictures"));
    d.render = 0;
    CU_ASSERT_EQUAL(dp_protocol_check(&cfg, &d, &err), 0);
}

/* The report: a line per condition with the five means, each starting with the program's name. */
static void test_report(void)
{
    dp_protocol_result_t res;
    memset(&res, 0, sizeof res);
    dp_metrics_t m[4] = {{.us_frac_first = 0.1, .us_frac_last = 0.3, .coverage = 0.5},
                         {.us_frac_first = 0.3, .us_frac_last = 0.5, .coverage = 0.7},
                         {.anticipations = 40, .spill = 0.25},
                         {.anticipations = 50, .spill = 0.75}};
    res.n_conditions = 2;
    res.conditions[0] = DP_COND_REACTIVE;
    res.conditions[1] = DP_COND_ADAPTIVE;
    res.runs = 2;
    res.iterations = 3000;
    res.metrics = m;
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    CU_ASSERT_FATAL(f != NULL);
    dp_protocol_report(f, "prog", &res);
    fclose(f);
    printf("\n%s", text);
    CU_ASSERT(strstr(text, "prog: 2 runs per condition, 3000 iterations each") == text);
    const char *rx = strstr(text, "prog:   reactive  0.200 ± 0.141        0.400 ± 0.141        0.0 ± 0.0            "
                                  "0.600 ± 0.141        0.000 ± 0.000\n");
    const char *ad = strstr(text, "prog:   adaptive  0.000 ± 0.000        0.000 ± 0.000        45.0 ± 7.1           "
                                  "0.000 ± 0.000        0.500 ± 0.354\n");
    CU_ASSERT(rx != NULL && ad != NULL && rx < ad);
    free(text);
}

/* The folder's entries that are neither "." nor "..". */
static int entries(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d)) != NULL;)
        n += strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0;
    if (d)
        closedir(d);
    return n;
}

/*
 * Pictures drawn as the runs finish (one renderer taken in turn, PNGs staged then committed): with 1 job and with 3,
 * each file whole and no temporary left, and the bytes those of the same runs' whole traces drawn at the end (the
 * figures' records: hits per window, run 0's traces). Without a renderer: dp_test_skip.
 */
static void test_pictures_any_jobs(void)
{
    dp_config_t cfg;
    small_config(&cfg);
    char dir[2][512];
    dp_error_t err;
    static const char *const names[] = {"paint_reactive_0.png", "paint_reactive_2.png", "paint_adaptive_1.png",
                                        "fig_trace.png", "fig_feedback.png", "fig_weights.png"};
    for (int j = 0; j < 2; ++j) {
        dp_test_tmpsub(dir[j], sizeof dir[j], j ? "pic3" : "pic1");
        CU_ASSERT_EQUAL_FATAL(dp_protocol_prepare_dir(dir[j], &err), 0);
        dp_protocol_def_t d;
        dp_protocol_def_default(&d);
        d.out_dir = dir[j];
        d.traces = 0;
        d.signals = 0;
        d.jobs = j ? 3 : 1;
        dp_protocol_result_t res;
        int rc = dp_protocol_run(&cfg, &d, &res, &err);
        dp_protocol_result_free(&res);
        if (rc != 0 && strstr(err.message, "renderer could not start")) {
            dp_test_skip("protocol pictures: %s", err.message);
            return;
        }
        CU_ASSERT_EQUAL_FATAL(rc, 0);
        CU_ASSERT_PTR_NULL(res.traces);
        /* summary.csv, config.yaml, 6 paintings, fig_trace, fig_feedback, fig_weights: nothing else */
        CU_ASSERT_EQUAL(entries(dir[j]), 11);
    }
    /* The reference: the same runs' whole traces (kept in memory), drawn as dp_render_figures and
     * dp_render_painting draw them, into dir[1] over the protocol's files. */
    dp_protocol_def_t d;
    dp_protocol_def_default(&d);
    d.keep_traces = 1;
    d.signals = 0;
    dp_protocol_result_t res;
    CU_ASSERT_EQUAL_FATAL(dp_protocol_run(&cfg, &d, &res, &err), 0);
    dp_render_t *rr = dp_render_create(cfg.render_size[0], cfg.render_size[1]);
    CU_ASSERT_PTR_NOT_NULL_FATAL(rr);
    dp_render_scene_t scene;
    dp_config_map_scene(&cfg, &scene);
    char path[700];
    snprintf(path, sizeof path, "%s/paint_adaptive_1.png", dir[1]);
    CU_ASSERT_EQUAL(dp_render_painting(rr, &scene, &res.traces[(size_t)cfg.runs + 1], path), 0);
    CU_ASSERT_EQUAL(dp_render_figures(rr, &scene, cfg.render_size[0], cfg.render_size[1], res.traces, (size_t)cfg.runs,
                                      res.traces + cfg.runs, (size_t)cfg.runs, dir[1]), 0);
    dp_render_destroy(rr);
    dp_protocol_result_free(&res);
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        char a[700], b[700];
        snprintf(a, sizeof a, "%s/%s", dir[0], names[i]);
        snprintf(b, sizeof b, "%s/%s", dir[1], names[i]);
        size_t na = 0, nb = 0;
        char *x = dp_file_read_all(a, 1u << 24, &na), *y = dp_file_read_all(b, 1u << 24, &nb);
        CU_ASSERT_PTR_NOT_NULL(x);
        CU_ASSERT(x && y && na > 1000 && na == nb && memcmp(x, y, na) == 0);
        free(x);
        free(y);
    }
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("protocol", NULL, NULL);
    CU_add_test(s, "summary.csv header: the interface's, column by column", test_summary_header);
    CU_add_test(s, "summary.csv row: every field, 6 decimals", test_summary_row);
    CU_add_test(s, "in memory: 1 and 3 jobs give the same results; hook once per run", test_run_in_memory);
    CU_add_test(s, "into a folder: traces, summary, config, state; refusals", test_run_into_folder);
    CU_add_test(s, "kept traces bounded only with pictures", test_check_kept_rows);
    CU_add_test(s, "the report: one line per condition, mean ± sd", test_report);
    CU_add_test(s, "pictures as the runs finish: same bytes with 1 and 3 jobs, no temporary", test_pictures_any_jobs);
    return dp_cu_run();
}
