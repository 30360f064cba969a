/* CUnit suite of src/protocol: summary.csv's one writer, the protocol runner's results and files, its report. */
#include <CUnit/CUnit.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dacpaint/config.h"
#include "dacpaint/protocol.h"
#include "support/cu_run.h"
#include "support/tmpdir.h"

/* The header as docs/interfaces spells it, written out here rather than taken from the library. */
static const char interface_header[] = "condition,run,seed,iterations,us_episodes,us_width_mean,us_width_std,us_frac,"
                                       "us_frac_first,us_frac_last,outside_frac,coverage,spill,anticipations,"
                                       "first_anticipation";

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
                      .coverage = 0.75, .spill = 0.2, .anticipations = 40, .first_anticipation = -1};
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    CU_ASSERT_FATAL(f != NULL);
    CU_ASSERT_EQUAL(dp_summary_write_row(f, DP_COND_ADAPTIVE, 4, 5, &m), 0);
    fclose(f);
    CU_ASSERT_STRING_EQUAL(text, "adaptive,4,5,3000,12,7.250000,0.333333,0.500000,0.125000,0.062500,0.100000,"
                                 "0.750000,0.200000,40,-1\n");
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
    return dp_cu_run();
}
